#!/bin/sh
# A 1000-run in-process study of the paper scenario with impairment (4 laws x 5 delays x
# 5 loss models x 10 seeds, every run 8000 steps with 3 impaired links), timed end to end:
#   bench/study_bench.sh [CEFC] [JOBS]     (default build-study/tools/cefc, nproc)
# Prints the wall and CPU time of `cefc study` (no figures). Target: < 10 s on 2 cores.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
cefc=${1:-$root/build-study/tools/cefc}
jobs=${2:-$(nproc)}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat > "$dir/study.yaml" <<YAML
base: $root/scenarios/paper.yaml
set: {fallback.silent_after: 100}
cases:
  - {name: baseline, set: {law.name: baseline}}
  - {name: coupled-q1, set: {law.name: coupled, law.q: 1}}
  - {name: coupled-q5, set: {law.name: coupled, law.q: 5}}
  - {name: adaptive-kd50, set: {law.name: adaptive, law.kd: 50}}
grid:
  netem.delay: ["delay 10ms", "delay 20ms 5ms", "delay 50ms", "delay 100ms 20ms distribution normal", "delay 200ms"]
  netem.loss: ["", "loss 5%", "loss 20%", "loss gemodel 5% 20%", "duplicate 2% reorder 10%"]
  seed: [1, 2, 3, 4, 5, 6, 7, 8, 9, 10]
YAML
/usr/bin/time -f "wall %e s, user %U s, sys %S s, max RSS %M kB" \
  "$cefc" study "$dir/study.yaml" --out "$dir/out" --jobs "$jobs" --no-figures -q
rows=$(($(wc -l < "$dir/out/runs.csv") - 1))
echo "runs: $rows (jobs $jobs, $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg))"
