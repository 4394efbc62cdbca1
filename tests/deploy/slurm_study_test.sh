#!/usr/bin/env bash
# deploy/slurm/ on a real single-node Slurm cluster (tests/rig/slurm_rig.sh: munged,
# slurmctld and slurmd under a temporary directory, free ports, no cgroups): the 24-run
# study of tests/cli/shard_study.yaml submitted with submit-study.sh --shards 3 --wait
# (an array job of 3 tasks, one shard each, and the merge job that waits for them with
# --dependency=afterok); Slurm ran and completed every array task and the merge job;
# each shard holds its 8 runs; the merged runs.csv equals the unsharded `cefc study` row
# for row (every column but wall_ms), with report.md and the figures. Then a resubmission
# after a lost row resumes that shard (1 run) and merges again to the same rows; and a
# distributed (lockstep) study of 2 runs in 2 shards equals its unsharded rows. Root
# only, else skipped (77). Bounded: each submission under `timeout`, the daemons stopped
# by pid and the temporary directories removed by the trap.
#   slurm_study_test.sh CEFC
set -euo pipefail
cefc=$(realpath "$1")
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/tests/rig/slurm_rig.sh"
slurm_require
fail() { echo "FAIL: $*"; exit 1; }
tmp=$(mktemp -d -p /var/tmp cefc-slurm-test.XXXXXX)
trap 'slurm_down; rm -rf "$tmp"' EXIT
t0=$SECONDS
slurm_up
echo "slurm: node idle after $((SECONDS - t0)) s"
study=$repo/tests/cli/shard_study.yaml   # 24 runs
same() { /usr/bin/python3 "$repo/tests/cli/same_runs.py" "$@"; }
"$cefc" study "$study" --out "$tmp/whole" --jobs 1 --no-figures --quiet
submit() {  # submit OUT OPTIONS...: the study through Slurm into OUT, waiting for the merge (at most 240 s)
  local rc=0 out=$1; shift
  timeout 240 "$repo/deploy/slurm/submit-study.sh" --cefc "$cefc" --wait "$@" "$out" > "$tmp/submit.out" 2>&1 || rc=$?
  cat "$tmp/submit.out"
  if [ "$rc" -ne 0 ]; then
    tail -n 20 "$out"/merge.log "$out"/shards/slurm-*.log 2> /dev/null || true
    fail "submit-study.sh --wait failed (exit $rc)"
  fi
  array=$(sed -n 's/.*array job \([0-9]*\) .*/\1/p' "$tmp/submit.out")
  merge=$(sed -n 's/.*merge job \([0-9]*\);.*/\1/p' "$tmp/submit.out")
  [ -n "$array" ] && [ -n "$merge" ] || fail "no job ids in submit-study.sh's output"
}
t1=$SECONDS
submit "$tmp/out" --shards 3 "$study"
echo "slurm: array of 3 shards + merge in $((SECONDS - t1)) s"
# Slurm ran them: three array tasks and the merge job, each COMPLETED (MinJobAge keeps
# their records), the merge job after the array (afterok).
states=$(scontrol -o show job "$array" | grep -o 'JobState=[A-Z]*' | sort | uniq -c | tr -s ' ')
[ "$states" = " 3 JobState=COMPLETED" ] || fail "array job $array: $states"
scontrol -o show job "$merge" | grep -q 'JobState=COMPLETED' || fail "merge job $merge: $(scontrol -o show job "$merge")"
for k in 1 2 3; do
  [ "$(tail -n +2 "$tmp/out/shards/$k/runs.csv" | wc -l)" -eq 8 ] || fail "shard $k: not 8 runs"
  grep -q "\"shard\": $k," "$tmp/out/shards/$k/shard.json" || fail "shard $k: shard.json"
done
same "$tmp/out/runs.csv" "$tmp/whole/runs.csv" || fail "merged (Slurm) != whole"
[ -s "$tmp/out/report.md" ] || fail "no report.md"
ls "$tmp"/out/figures/*.png > /dev/null 2>&1 || fail "no figures ($(tail -n 5 "$tmp/out/figures/plot.log" 2> /dev/null))"
grep -q "3 shards, 24 of 24 runs" "$tmp/out/merge.log" || { cat "$tmp/out/merge.log"; fail "merge log"; }
# A shard lost its last row: the same submission resumes it (1 run again) and merges.
head -n -1 "$tmp/out/shards/2/runs.csv" > "$tmp/x" && mv "$tmp/x" "$tmp/out/shards/2/runs.csv"
rm "$tmp/out/runs.csv"
kept=$(md5sum "$tmp"/out/shards/{1,3}/runs.csv)
submit "$tmp/out" --shards 3 "$study"
[ "$(md5sum "$tmp"/out/shards/{1,3}/runs.csv)" = "$kept" ] || fail "the resubmission ran shards 1 and 3 again"
[ "$(tail -n +2 "$tmp/out/shards/2/runs.csv" | wc -l)" -eq 8 ] || fail "shard 2 not resumed to 8 runs"
same "$tmp/out/runs.csv" "$tmp/whole/runs.csv" || fail "merged after the resubmission != whole"
# A distributed study (each run a lockstep `cefc run`: cefc-plant and the agents over
# loopback DDS inside the array task) in 2 shards: the same rows as unsharded.
printf 'base: %s\nset: {time.duration: 2}\ngrid:\n  law.q: [1, 5]\n' "$repo/scenarios/paper.yaml" > "$tmp/d.yaml"
"$cefc" study "$tmp/d.yaml" --distributed lockstep --out "$tmp/dwhole" --no-figures --quiet
submit "$tmp/dout" --shards 2 --distributed lockstep "$tmp/d.yaml"
same "$tmp/dout/runs.csv" "$tmp/dwhole/runs.csv" || fail "distributed, merged (Slurm) != whole"
[ "$(find "$tmp/dout/runs" -name summary.json | wc -l)" -eq 2 ] || fail "distributed: the runs' directories not merged"
echo "OK: a study through Slurm (3 array tasks + a dependent merge) equals the unsharded run, row for row; resubmitted, it resumed and merged again; a distributed (lockstep) study too"
