# Shared set-up of the compare scripts (sourced, not run): checks the peers
# directory, installs LIGGGHTS and GNU time from Debian if missing, checks
# mpirun for NP > 1, makes the work directory and builds soilbin.
# In: ROOT, PEERS, NP, WORK_PREFIX. Out: WORK, RESULTS (exported), BIN.
[ -f "$PEERS/run.sh" ] || { echo "peers scripts not found at $PEERS (set SOILBIN_PEERS)" >&2; exit 2; }
if ! command -v liggghts >/dev/null 2>&1; then
  echo "installing liggghts ..." >&2
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq liggghts >/dev/null
fi
[ -x /usr/bin/time ] || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq time >/dev/null
if [ "$NP" -gt 1 ] && ! command -v mpirun >/dev/null 2>&1; then
  echo "mpirun not found (LIGGGHTS with NP > 1 needs Open MPI)" >&2; exit 2
fi
WORK=$(mktemp -d "${TMPDIR:-/tmp}/$WORK_PREFIX.XXXXXX")
export WORK RESULTS="$WORK/results.csv"
echo "work dir: $WORK" >&2
(cd "$ROOT" && cargo build --release -p soilbin >&2)
BIN="${CARGO_TARGET_DIR:-$ROOT/target}/release/soilbin"
