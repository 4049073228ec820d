# Shared set-up of the compare scripts (sourced, not run): installs LIGGGHTS
# and GNU time from Debian if missing, checks mpirun for NP > 1, makes the
# work directory, builds soilbin, and defines the functions that write the
# cases' inputs with soilbin's generator and run the decks under bench/.
# In: ROOT, NP, WORK_PREFIX. Out: WORK (exported), BIN, and the functions
# peer_params, settle_lattice, blade_inputs and run_peer.
if ! command -v liggghts >/dev/null 2>&1; then
  echo "installing liggghts ..." >&2
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liggghts >/dev/null
fi
[ -x /usr/bin/time ] || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq time >/dev/null
if [ "$NP" -gt 1 ] && ! command -v mpirun >/dev/null 2>&1; then
  echo "mpirun not found (LIGGGHTS with NP > 1 needs Open MPI)" >&2; exit 2
fi
WORK=$(mktemp -d "${TMPDIR:-/tmp}/$WORK_PREFIX.XXXXXX")
export WORK
mkdir -p "$WORK/data" "$WORK/runs"
echo "work dir: $WORK" >&2
(cd "$ROOT" && cargo build --release -p soilbin >&2)
BIN="${CARGO_TARGET_DIR:-$ROOT/target}/release/soilbin"

# peer_params VARIANT: the variant's derived parameters (G, E, DT, ETSUJI, ...)
# as shell variables, and a copy in $WORK/params.txt for the summaries.
peer_params() {
  "$BIN" bench case params "$1" > "$WORK/params.txt"
  eval "$(cat "$WORK/params.txt")"
}

# settle_lattice NX NY NZ: writes $WORK/data/lattice_NXxNYxNZ.data (the file
# `bench settle` builds in memory) and sets DATA, LX, LY, LZ, N.
settle_lattice() {
  DATA="$WORK/data/lattice_$1x$2x$3.data"
  "$BIN" bench case lattice "$1" "$2" "$3" "$DATA" > "$DATA.info"
  eval "$(cat "$DATA.info")"
}

# blade_inputs: copies the shipped bed to $WORK/data/bed.data, writes the
# blade STL beside it, and sets DATA, STL, LX, LY, LZ, the blade origin BX0
# BY0 BZ0 and the slot SX0 SX1 SY0 SY1 SZ0: bed top = max(z + R) to six
# decimals, BY0 = LY/2 - 0.1 and BZ0 = top - 0.15 m to six decimals, slot =
# blade + 10.5 mm (the numbers `bench blade` places its blade by).
blade_inputs() {
  DATA="$WORK/data/bed.data"; STL="$WORK/data/blade.stl"
  cp "$ROOT/bench/data/bed.data" "$DATA"
  "$BIN" bench case stl "$STL"
  eval "$(python3 - "$DATA" <<'PY'
import sys
box, top, atoms = {}, float("-inf"), False
for line in open(sys.argv[1]).read().splitlines()[1:]:
    f = line.split()
    if atoms and len(f) >= 7:
        top = max(top, float(f[6]) + float(f[2]) / 2)
    elif len(f) == 4 and f[3] in ("xhi", "yhi", "zhi"):
        box[f[3][0]] = f[1]
    elif f[:1] == ["Atoms"]:
        atoms = True
top = float(f"{top:.6f}")
bx0, by0 = 0.15, float(f"{float(box['y']) / 2 - 0.1:.6f}")
bz0 = float(f"{top - 0.15:.6f}")
r = 0.0105
print(f"LX={box['x']} LY={box['y']} LZ={box['z']} ZTOP={top:.6f} BX0={bx0} BY0={by0:.6f} BZ0={bz0:.6f}")
print(f"SX0={bx0 - r} SX1={bx0 + 0.03 + r} SY0={by0 - r} SY1={by0 + 0.2 + r} SZ0={bz0 - r}")
PY
)"
}

busy_jiffies() { awk '/^cpu /{print $2+$3+$4+$7+$8+$9}' /proc/stat; }

# run_peer CODE CASE NP ID [STEPS]: one run of bench/CODE/in.CASE (CODE
# liggghts or lammps, CASE settle or blade) on the inputs set by peer_params
# and settle_lattice / blade_inputs, under /usr/bin/time -v, with NP MPI ranks.
# Log, time and the blade force series go to $WORK/runs/ID/, the summary
# (bench/peer-log.py) to $WORK/ID.json.
run_peer() {
  local code=$1 case=$2 np=$3 id=$4 steps=${5:-}
  local bin=liggghts run="$WORK/runs/$id"
  [ "$code" = lammps ] && bin=lmp
  if [ -z "$steps" ]; then
    if [ "$case" = blade ]; then steps=2400; else steps=2000; fi
  fi
  local launch=()
  [ "$np" -gt 1 ] && launch=(mpirun --allow-run-as-root -np "$np" --bind-to core)
  local v=(-var datafile "$DATA" -var lx "$LX" -var ly "$LY" -var lz "$LZ" -var dt "$DT"
           -var nsteps "$steps" -var E "$E" -var nu "$NU" -var mus "$MUS" -var mur "$MUR"
           -var coh "$COH" -var thermo_every $((steps / 4 > 0 ? steps / 4 : 1)))
  if [ "$code" = liggghts ]; then
    v+=(-var erest "$EREST" -var ksjkr "$KSJKR")
  else
    v+=(-var etsuji "$ETSUJI" -var xgt "$XGT" -var kroll "$KROLL" -var groll "$GROLL" -var gjkr "$GAMMAJKR")
  fi
  if [ "$case" = blade ]; then
    v+=(-var bx0 "$BX0" -var by0 "$BY0" -var bz0 "$BZ0" -var vblade 0.83 -var forcefile "$run/blade_force.txt"
        -var fevery 10 -var sx0 "$SX0" -var sx1 "$SX1" -var sy0 "$SY0" -var sy1 "$SY1" -var sz0 "$SZ0")
    [ "$code" = liggghts ] && v+=(-var stl "$STL")
  fi
  rm -rf "$run"; mkdir -p "$run"
  local busy0 busy1 rc=0
  busy0=$(busy_jiffies)
  (cd "$run" && /usr/bin/time -v -o time.txt "${launch[@]}" "$bin" -in "$ROOT/bench/$code/in.$case" \
     -log log.txt -nocite "${v[@]}" > screen.txt 2>&1) || rc=$?
  busy1=$(busy_jiffies)
  if [ $rc -ne 0 ]; then
    echo "$code $case failed (rc=$rc), see $run/screen.txt" >&2; tail -5 "$run/screen.txt" >&2; exit $rc
  fi
  python3 "$ROOT/bench/peer-log.py" "$run/log.txt" "$run/time.txt" "$busy0" "$busy1" > "$WORK/$id.json"
}
