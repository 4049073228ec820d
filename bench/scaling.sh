#!/usr/bin/env bash
# soilbin's two-thread speed-up against the machine's own scaling, measured in
# the same minutes: per round, one one-thread run alone (T1), two one-thread
# runs side by side (the machine's scaling M = their summed throughput / T1)
# and one two-thread run (T2). Prints every round and the medians of T2/T1,
# M and (T2/T1)/M, the fraction of the machine's scaling that soilbin's second
# thread reaches (issue target: >= 0.95). No peer code is needed.
#
# usage: bench/scaling.sh [CASE] [ROUNDS] [STEPS]
#   CASE settle (the peers' settle-100k soft lattice, default), coh (the same
#   with JKR) or tillage (the default tillage scenario; its bed is built into
#   out/beds the first time, not timed); ROUNDS >= 1 (default 3);
#   STEPS: steps per run (default: settle/coh 1000, tillage 1000)
# env: CARGO_TARGET_DIR
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
CASE=${1:-settle}; ROUNDS=${2:-3}; STEPS=${3:-1000}
[ "$ROUNDS" -ge 1 ] 2>/dev/null || { echo "ROUNDS must be an integer >= 1" >&2; exit 2; }
case $CASE in
  settle) RUN=(bench settle --particles 100000 --variant soft) ;;
  coh) RUN=(bench settle --particles 100000 --variant coh) ;;
  tillage) RUN=(bench tillage) ;;
  *) echo "CASE must be settle|coh|tillage" >&2; exit 2 ;;
esac
(cd "$ROOT" && cargo build --release -p soilbin >&2)
BIN="${CARGO_TARGET_DIR:-$ROOT/target}/release/soilbin"
WORK=$(mktemp -d "${TMPDIR:-/tmp}/soilbin-scaling.XXXXXX")
echo "work dir: $WORK" >&2
# the tillage bed is cached under the working directory: build it once, untimed
cd "$ROOT"
if [ "$CASE" = tillage ]; then
  "$BIN" bench tillage --steps 1 --json > /dev/null
fi
run() { "$BIN" "${RUN[@]}" --steps "$STEPS" --threads "$1" --json > "$2" 2> "$2.log"; }
for k in $(seq 1 "$ROUNDS"); do
  echo "round $k/$ROUNDS: one thread alone, two side by side, two threads ..." >&2
  run 1 "$WORK/alone_$k.json"
  run 1 "$WORK/side_a_$k.json" & run 1 "$WORK/side_b_$k.json" & wait
  run 2 "$WORK/two_$k.json"
done
python3 - "$WORK" "$ROUNDS" "$CASE" <<'PY'
import json, statistics, sys
work, rounds, case = sys.argv[1], int(sys.argv[2]), sys.argv[3]
ps = lambda f: json.load(open(f"{work}/{f}.json"))["particle_steps_per_s"]
print(f"{'round':>5} {'T1 ps/s':>11} {'side by side':>12} {'T2 ps/s':>11} {'M':>6} {'T2/T1':>6} {'fraction':>8}")
rows = []
for k in range(1, rounds + 1):
    t1, a, b, t2 = ps(f"alone_{k}"), ps(f"side_a_{k}"), ps(f"side_b_{k}"), ps(f"two_{k}")
    m, s = (a + b) / t1, t2 / t1
    rows.append((m, s, s / m))
    print(f"{k:>5} {t1:>11.4e} {a + b:>12.4e} {t2:>11.4e} {m:>6.3f} {s:>6.3f} {s / m:>8.3f}")
med = [statistics.median(r[i] for r in rows) for i in range(3)]
first = json.load(open(f"{work}/alone_1.json"))
print(f"case: {case}; particles: {first['particles']}; steps: {first['steps']}")
print(f"medians: machine scaling M {med[0]:.3f}, soilbin T2/T1 {med[1]:.3f}, fraction {med[2]:.3f}")
PY
