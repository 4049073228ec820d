#!/usr/bin/env bash
# Run soilbin and LIGGGHTS alternately on the peers' `settle` case (the same
# lattice data file, written by `soilbin bench case lattice`; the same box,
# dt = 0.2 T_R and step count; LIGGGHTS from bench/liggghts/in.settle) and
# print each throughput (particle-steps per second from each code's own loop
# timer), the median ratio, dt and the particle-particle contact count at the
# end for both.
#
# usage: bench/compare-peers.sh [SIZE] [PAIRS] [VARIANT] [NP]
#   SIZE 20k|100k|400k (default 100k), PAIRS >= 1 (default 3),
#   VARIANT soft|stiff|coh (default soft), NP: LIGGGHTS ranks = soilbin threads (default 1)
# env: STEPS (override the step count, both codes), CARGO_TARGET_DIR, TMPDIR (work dir parent),
#      ROLLING (soilbin's rolling model: liggghts = LIGGGHTS cdt, the case's law and the default; edem = EDEM standard)
# Installs LIGGGHTS (`apt-get install -y liggghts`) and GNU time if they are missing.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
SIZE=${1:-100k}; PAIRS=${2:-3}; VARIANT=${3:-soft}; NP=${4:-1}
case $SIZE in
  20k)  NX=28;  NY=28;  N=20000 ;;
  100k) NX=64;  NY=64;  N=100000 ;;
  400k) NX=128; NY=128; N=400000 ;;
  *) echo "SIZE must be 20k|100k|400k" >&2; exit 2 ;;
esac
case $VARIANT in soft|stiff|coh) ;; *) echo "VARIANT must be soft|stiff|coh" >&2; exit 2 ;; esac
[ "$PAIRS" -ge 1 ] 2>/dev/null || { echo "PAIRS must be an integer >= 1" >&2; exit 2; }
[ "$NP" -ge 1 ] 2>/dev/null || { echo "NP must be an integer >= 1" >&2; exit 2; }
WORK_PREFIX=soilbin-compare
# shellcheck source=bench/peers-common.sh
source "$ROOT/bench/peers-common.sh"
peer_params "$VARIANT"
settle_lattice "$NX" "$NY" 25
SB_STEPS=()
[ -n "${STEPS:-}" ] && SB_STEPS=(--steps "$STEPS")

for k in $(seq 1 "$PAIRS"); do
  echo "pair $k/$PAIRS: liggghts ..." >&2
  run_peer liggghts settle "$NP" "liggghts_r$k" "${STEPS:-}"
  echo "pair $k/$PAIRS: soilbin ..." >&2
  "$BIN" bench settle --particles "$N" --variant "$VARIANT" --threads "$NP" --data "$DATA" --rolling "${ROLLING:-liggghts}" \
    "${SB_STEPS[@]}" --timings --json > "$WORK/soilbin_r$k.json" 2> "$WORK/soilbin_r$k.log"
done

python3 - "$WORK" "$PAIRS" "$NP" <<'PY'
import json, statistics, sys
work, pairs, np_ = sys.argv[1], int(sys.argv[2]), sys.argv[3]
params = dict(l.split("=", 1) for l in open(f"{work}/params.txt").read().split())
print(f"{'pair':>4} {'liggghts ps/s':>14} {'soilbin ps/s':>14} {'ratio':>7} "
      f"{'lig contacts':>12} {'sb contacts':>12} {'lig RSS MiB':>11} {'sb RSS MiB':>10} {'foreign cpu s':>13}")
ratios = []
for k in range(1, pairs + 1):
    l = json.load(open(f"{work}/liggghts_r{k}.json"))
    s = json.load(open(f"{work}/soilbin_r{k}.json"))
    lps, sps = l["ps_per_s_loop"], s["particle_steps_per_s"]
    ratios.append(sps / lps)
    print(f"{k:>4} {lps:>14.4e} {sps:>14.4e} {sps/lps:>7.3f} {l['contacts_end']:>12.0f} {s['contacts_end']:>12} "
          f"{l['maxrss_mib']:>11.1f} {s['peak_rss_mib']:>10.1f} {l['foreign_cpu_s']:>13.1f}")
s = json.load(open(f"{work}/soilbin_r1.json"))
lc, sc = json.load(open(f"{work}/liggghts_r{pairs}.json"))["contacts_end"], s["contacts_end"]
print(f"threads/ranks: {np_}; particles: {s['particles']}; steps: {s['steps']}; soilbin rolling model: {s.get('rolling')}")
print(f"dt: soilbin {s['dt_s']:.6e} s, liggghts {float(params['DT']):.6e} s")
print(f"contacts at end: liggghts {lc:.0f}, soilbin {sc} ({100*(sc-lc)/lc:+.2f} %)")
print(f"median throughput ratio soilbin/liggghts: {statistics.median(ratios):.3f}")
PY
