#!/usr/bin/env python3
"""Summarise one LIGGGHTS or LAMMPS run as JSON on stdout.

usage: peer-log.py LOG TIME BUSY0 BUSY1
  LOG    the code's log file (-log)
  TIME   GNU `/usr/bin/time -v -o` output of the run
  BUSY0/1 machine-wide busy CPU jiffies (/proc/stat) before and after the run

Fields: atoms, steps, loop_s (the code's own timer for the time-stepping loop),
ps_per_s_loop (atoms x steps / loop_s), wall_s, user_s, sys_s, maxrss_mib (the
largest single process), the breakdown pair_s neigh_s comm_s output_s modify_s
other_s, contacts_end (v_ncontacts of the last thermo row), neigh_builds, and
foreign_cpu_s: CPU time other tenants used during the run (busy time minus this
run's user + sys), near 0 for a clean measurement.
"""
import json
import re
import sys

CLOCK_TICKS = 100.0


def last_loop(text):
    runs = list(re.finditer(
        r"Loop time of (\S+) on \d+ (?:procs|threads) for (\d+) steps with (\d+) atoms", text))
    if not runs:
        sys.exit("no 'Loop time' line in the log: did the run finish?")
    return runs[-1]


def breakdown(tail):
    out = {}
    for key in ("Pair", "Neigh", "Comm", "Output", "Modify", "Other"):
        # LAMMPS: "Pair | min | avg | max | %varavg | %total" (Other: only avg)
        m = re.search(r"^%s\s*\|\s*[\d.eE+-]*\s*\|\s*([\d.eE+-]+)" % key, tail, re.M)
        if not m:
            # LIGGGHTS: "Pair  time (%) = 0.19 (61.9)", with Output spelled Outpt
            name = "Outpt" if key == "Output" else key
            m = re.search(r"^%s\s+time \(%%\) = ([\d.eE+-]+)" % name, tail, re.M)
        out[key.lower() + "_s"] = float(m.group(1)) if m else None
    return out


def contacts_end(head):
    headers = list(re.finditer(r"^\s*Step\s.*$", head, re.M))
    if not headers:
        return None
    cols = headers[-1].group(0).split()
    rows = [l.split() for l in head[headers[-1].end():].splitlines()]
    rows = [r for r in rows if len(r) == len(cols) and r[0].isdigit()]
    # LAMMPS heads the column v_ncontacts, LIGGGHTS cuts it to ncontact
    for name in ("v_ncontacts", "ncontacts", "ncontact"):
        if name in cols and rows:
            return float(rows[-1][cols.index(name)])
    return None


def gnu_time(text, label):
    m = re.search(re.escape(label) + r".*?: ([\d:.]+)", text)
    return m.group(1)


def main(log, time_file, busy0, busy1):
    text = open(log).read()
    tm = open(time_file).read()
    loop = last_loop(text)
    loop_s, steps, atoms = float(loop.group(1)), int(loop.group(2)), int(loop.group(3))
    tail = text[loop.end():]
    wall = 0.0
    for part in gnu_time(tm, "Elapsed (wall clock) time").split(":"):
        wall = wall * 60 + float(part)
    user = float(gnu_time(tm, "User time (seconds)"))
    sys_ = float(gnu_time(tm, "System time (seconds)"))
    rss_kib = int(gnu_time(tm, "Maximum resident set size (kbytes)"))
    builds = re.search(r"Neighbor list builds = (\d+)", tail)
    out = {
        "atoms": atoms,
        "steps": steps,
        "loop_s": loop_s,
        "ps_per_s_loop": atoms * steps / loop_s,
        "wall_s": wall,
        "user_s": user,
        "sys_s": sys_,
        "maxrss_mib": rss_kib / 1024.0,
        **breakdown(tail),
        "contacts_end": contacts_end(text[:loop.start()]),
        "neigh_builds": int(builds.group(1)) if builds else None,
        "foreign_cpu_s": (int(busy1) - int(busy0)) / CLOCK_TICKS - user - sys_,
    }
    print(json.dumps(out, indent=1))


if __name__ == "__main__":
    if len(sys.argv) != 5:
        sys.exit(__doc__)
    main(*sys.argv[1:])
