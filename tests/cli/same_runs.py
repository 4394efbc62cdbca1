#!/usr/bin/python3
# Two study runs.csv files are equal row for row, in order, in every column but wall_ms
# (a run's own wall time): the check of a merged sharded study against the whole one
# (tests/cli/study_shard_test.sh, tests/deploy/slurm_study_test.sh).
#   same_runs.py MERGED_CSV WHOLE_CSV
# Prints "N runs, M columns equal" and exits 0; else names the first differing row (or
# the row counts) and exits 1.
import csv
import sys


def rows(path):
    r = list(csv.reader(open(path, newline="")))
    w = r[0].index("wall_ms")
    return [x[:w] + x[w + 1:] for x in r]


a, b = rows(sys.argv[1]), rows(sys.argv[2])
for i, (x, y) in enumerate(zip(a, b)):
    if x != y:
        sys.exit(f"row {i} differs:\n  {sys.argv[1]}: {x}\n  {sys.argv[2]}: {y}")
if len(a) != len(b):
    sys.exit(f"{sys.argv[1]}: {len(a) - 1} runs, {sys.argv[2]}: {len(b) - 1}")
if len(a) < 2:
    sys.exit(f"{sys.argv[1]}: no runs")
print(f"{len(a) - 1} runs, {len(a[0])} columns equal (wall_ms aside)")
