#!/bin/bash
# deploy/slurm/study-merge.sbatch: the whole study from its N shards.
#
#   sbatch --dependency=afterok:ARRAY_JOB study-merge.sbatch CEFC OUT N [merge options...]
#
# Runs `CEFC study merge --out OUT OUT/shards/1 ... OUT/shards/N`: OUT/runs.csv (every
# run, in the study's order), report and figures, as one `cefc study` would have made
# them. It refuses shards of another study, overlapping shards or a missing one.
#SBATCH --job-name=cefc-study-merge
#SBATCH --ntasks=1
set -euo pipefail
[ $# -ge 3 ] || { echo "usage: sbatch $0 CEFC OUT N [options]" >&2; exit 2; }
cefc=$1 out=$2 n=$3
shift 3
shards=()
for ((k = 1; k <= n; k++)); do shards+=("$out/shards/$k"); done
exec "$cefc" study merge --out "$out" "$@" "${shards[@]}"
