#!/usr/bin/env bash
# Run LIGGGHTS and soilbin alternately on the peers' `blade` case (the shipped
# settled bed bench/data/bed.data, the 0.03 x 0.2 x 0.4 m box blade that
# `soilbin bench case stl` writes, at 0.15 m depth, the 185 spheres of its
# start slot deleted, +0.83 m/s in x for 2400 steps; LIGGGHTS from
# bench/liggghts/in.blade) and print each throughput (particle-steps/s from
# each code's own loop timer), the median ratio, and the mean blade Fx over the
# reference window t in [0.3, 0.738) s for soilbin, LIGGGHTS (this run) and
# LAMMPS (a measured constant, below), with the sanity band check.
#
# usage: bench/compare-blade.sh [PAIRS] [NP]
#   PAIRS: run pairs (default 3; PAIRS=1 for a quick try), NP: LIGGGHTS ranks = soilbin threads (default 1)
# env: PAIRS, NP (same as the arguments), STEPS (override the step count, both codes),
#      CARGO_TARGET_DIR, TMPDIR (work dir parent), ROLLING (soilbin: liggghts, the case's cdt law and the default, or edem),
#      EDEM_RUN (1, the default: one extra soilbin run with --rolling edem, whose force is printed for information; 0: skip)
# Installs LIGGGHTS (`apt-get install -y liggghts`) and GNU time if they are missing.
set -euo pipefail
ROOT="$(cd "$(dirname "$0")/.." && pwd)"
PAIRS=${1:-${PAIRS:-3}}; NP=${2:-${NP:-1}}
[ "$PAIRS" -ge 1 ] 2>/dev/null || { echo "PAIRS must be an integer >= 1" >&2; exit 2; }
[ "$NP" -ge 1 ] 2>/dev/null || { echo "NP must be an integer >= 1" >&2; exit 2; }
WORK_PREFIX=soilbin-compare-blade
# shellcheck source=bench/peers-common.sh
source "$ROOT/bench/peers-common.sh"
peer_params soft
blade_inputs
SB_STEPS=()
[ -n "${STEPS:-}" ] && SB_STEPS=(--steps "$STEPS")
# fail before the first LIGGGHTS run if soilbin cannot set the case up
"$BIN" bench blade --steps 0 --data "$DATA" --stl "$STL" --json > /dev/null \
  || { echo "soilbin cannot set up the blade case (see the error above)" >&2; exit 1; }
uptime >&2

for k in $(seq 1 "$PAIRS"); do
  echo "pair $k/$PAIRS: liggghts ..." >&2
  run_peer liggghts blade "$NP" "liggghts_r$k" "${STEPS:-}"
  # soilbin reads the same bed and STL files as LIGGGHTS
  echo "pair $k/$PAIRS: soilbin ..." >&2
  "$BIN" bench blade --threads "$NP" --data "$DATA" --stl "$STL" \
    --rolling "${ROLLING:-liggghts}" --force-csv "$WORK/soilbin_r$k.force.csv" "${SB_STEPS[@]}" \
    --timings --json > "$WORK/soilbin_r$k.json" 2> "$WORK/soilbin_r$k.log"
done
# one more soilbin run with EDEM's own law (lever R_i ~ 2 R*, static regime solved exactly), which is
# not the case's law: its force is printed for information, outside the ratio and the band check
EDEM_JSON=""
if [ "${ROLLING:-liggghts}" != edem ] && [ "${EDEM_RUN:-1}" = 1 ]; then
  echo "soilbin with --rolling edem (information) ..." >&2
  "$BIN" bench blade --threads "$NP" --data "$DATA" --stl "$STL" \
    --rolling edem "${SB_STEPS[@]}" --json > "$WORK/soilbin_edem.json" 2> "$WORK/soilbin_edem.log"
  EDEM_JSON="$WORK/soilbin_edem.json"
fi

python3 - "$WORK" "$PAIRS" "$NP" "$EDEM_JSON" <<'PY'
import json, statistics, sys
work, pairs, np_ = sys.argv[1], int(sys.argv[2]), sys.argv[3]
LO, HI = 0.3, 0.738               # the reference window (lo <= t < hi)
# Measured fact, not rerun here: LAMMPS 29 Sep 2021 update 2 (Debian 12 package
# 20220106.git7586adbb6a+ds1-2+b2), 1 rank, bench/lammps/in.blade on this bed, run on
# 2026-12-12 on the project's 2-core development VM: mean Fx over [0.3, 0.738) s = -188 N
# (two serial repeats, bit-identical force series). LIGGGHTS-PUBLIC 3.8.0 gave -227 N there.
LAMMPS_FX_N = -188.0
params = dict(l.split("=", 1) for l in open(f"{work}/params.txt").read().split())
lig = [json.load(open(f"{work}/liggghts_r{k}.json")) for k in range(1, pairs + 1)]

def lig_series(k):
    path = f"{work}/runs/liggghts_r{k}/blade_force.txt"
    return [list(map(float, l.split())) for l in open(path) if l.strip() and l[0] != "#"]

def window_fx(rows):
    """Mean Fx of a LIGGGHTS blade_force.txt (t Fx Fy Fz) over the window."""
    sel = [r[1] for r in rows if LO <= r[0] < HI]
    return statistics.mean(sel) if sel else float("nan")

print(f"{'pair':>4} {'liggghts ps/s':>14} {'soilbin ps/s':>14} {'ratio':>7} {'cpu ratio':>9} {'lig Fx N':>9} {'sb Fx N':>9} "
      f"{'lig RSS MiB':>11} {'sb RSS MiB':>10} {'lig loop s':>10} {'sb loop s':>9} {'lig cpu s':>9} {'sb cpu s':>8} {'foreign cpu s':>13}")
ratios, cpu_ratios, lig_fx, sb_fx = [], [], [], []
for k in range(1, pairs + 1):
    l = lig[k - 1]
    s = json.load(open(f"{work}/soilbin_r{k}.json"))
    lps, sps = l["ps_per_s_loop"], s["particle_steps_per_s"]
    lf = window_fx(lig_series(k))
    sf = s["mean_fx_window_n"] if s["mean_fx_window_n"] is not None else float("nan")
    # CPU time: LIGGGHTS user+sys of the whole process (includes ~0.5 s of start-up), soilbin the loop's
    lcpu = l["user_s"] + l["sys_s"]
    scpu = s.get("loop_cpu_s") or float("nan")
    cr = (lcpu / scpu) if scpu > 0 else float("nan")
    ratios.append(sps / lps); cpu_ratios.append(cr); lig_fx.append(lf); sb_fx.append(sf)
    print(f"{k:>4} {lps:>14.4e} {sps:>14.4e} {sps/lps:>7.3f} {cr:>9.3f} {lf:>9.1f} {sf:>9.1f} "
          f"{l['maxrss_mib']:>11.1f} {s['peak_rss_mib']:>10.1f} {l['loop_s']:>10.2f} {s['wall_s']:>9.2f} "
          f"{lcpu:>9.2f} {scpu:>8.2f} {l['foreign_cpu_s']:>13.1f}")
s = json.load(open(f"{work}/soilbin_r1.json"))
print(f"threads/ranks: {np_}; particles: liggghts {lig[0]['atoms']}, soilbin {s['particles']} "
      f"({s['particles_deleted']} deleted of {s['bed_particles']}); steps: {s['steps']}; "
      f"soilbin {s['soilbin_version']}, rolling model: {s['rolling']}")
print(f"dt: soilbin {s['dt_s']:.6e} s, liggghts {float(params['DT']):.6e} s")
print(f"median throughput ratio soilbin/liggghts: {statistics.median(ratios):.3f} (loop wall time); "
      f"{statistics.median(cpu_ratios):.3f} (CPU time, less sensitive to other tenants)")
sb, lg = statistics.median(sb_fx), statistics.median(lig_fx)
lo_band = min(abs(lg), abs(LAMMPS_FX_N)) * 0.9
hi_band = max(abs(lg), abs(LAMMPS_FX_N)) * 1.1
inside = lo_band <= abs(sb) <= hi_band
print(f"mean blade Fx over t in [{LO}, {HI}) s (median over pairs): soilbin {sb:.1f} N, "
      f"liggghts {lg:.1f} N (this run), lammps {LAMMPS_FX_N:.1f} N (measured 2026-12-12)")
print(f"band [min, max] of the references widened by 10 %: {lo_band:.1f} .. {hi_band:.1f} N of drag; "
      f"soilbin {abs(sb):.1f} N: {'inside' if inside else 'OUTSIDE'}")
if len(sys.argv) > 4 and sys.argv[4]:
    e = json.load(open(sys.argv[4]))
    ef = e["mean_fx_window_n"] if e["mean_fx_window_n"] is not None else float("nan")
    print(f"information: soilbin with EDEM's rolling law (--rolling edem, lever R_i, not the case's law): "
          f"Fx {ef:.1f} N ({'inside' if lo_band <= abs(ef) <= hi_band else 'outside'} the band), "
          f"{e['particle_steps_per_s']:.4e} ps/s")
ls = lig_series(1)
ljump = max(abs(b[1] - a[1]) for a, b in zip(ls, ls[1:]))
print(f"blade sanity (pair 1): soilbin: spheres inside the blade (max over samples) {s['particles_inside_blade_max']}, "
      f"Fx range {s['fx_min_n']:.1f} .. {s['fx_max_n']:.1f} N, largest jump between 10-step samples "
      f"{s['fx_max_jump_between_samples_n']:.1f} N; liggghts: Fx range {min(r[1] for r in ls):.1f} .. "
      f"{max(r[1] for r in ls):.1f} N, largest jump {ljump:.1f} N")
for name, win in (("t=0.1-0.3s", s["readme_windows"][0]), ("t=0.5-0.74s", s["readme_windows"][1])):
    lsel = [r for r in ls if win["t_lo_s"] <= r[0] < win["t_hi_s"]]
    f = lambda v: "n/a" if v is None else f"{v:.1f}"
    print(f"peers' force table windows, {name}: soilbin Fx {f(win['mean_fx_n'])} Fz {f(win['mean_fz_n'])} N; "
          f"liggghts Fx {statistics.mean(r[1] for r in lsel):.1f} Fz {statistics.mean(r[3] for r in lsel):.1f} N")
PY
