#!/usr/bin/python3
# A distributed run's merged trajectory.csv equals `cefc sim`'s row for row, bit for bit
# (the CSVs print doubles in the shortest form that reads back to the same bits): the
# check every deployment test ends with (launch_netns, container_run, container_compose).
#   same_rows.py RUN_CSV SIM_CSV T0 T1 ROBOTS NAME OK_PREFIX OK_SUFFIX
# T0, T1: wall clock [s] around the run; ROBOTS: robots in the rows (for the step count);
# NAME: what made RUN_CSV, in messages ("distributed", "compose", "containers").
# Prints "<OK_PREFIX>: N rows (ROBOTS robots x S steps) equal to cefc sim, bit for bit;
# <OK_SUFFIX>W s wall" and exits 0; on a difference prints "FAIL: ..." and exits 1 (a
# different header: AssertionError, exit 1).
import sys

run_csv, sim_csv, t0, t1, robots, name, ok_prefix, ok_suffix = sys.argv[1:9]
dist, sim = (open(p).read().splitlines() for p in (run_csv, sim_csv))
assert dist[0] == sim[0], (dist[0], sim[0])
if len(dist) != len(sim):
    sys.exit(f"FAIL: rows: {name} {len(dist) - 1}, sim {len(sim) - 1}")
for j, (a, b) in enumerate(zip(dist, sim)):
    if a != b:
        sys.exit(f"FAIL: row {j} differs:\n  {name} {a}\n  {'sim'.ljust(len(name))} {b}")
wall = float(t1) - float(t0)
n = int(robots)
print(f"{ok_prefix}: {len(sim) - 1} rows ({n} robots x {(len(sim) - 1) // n} steps) equal to cefc sim, "
      f"bit for bit; {ok_suffix}{wall:.1f} s wall")
