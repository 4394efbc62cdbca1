#!/bin/bash
# deploy/slurm/study-array.sbatch: one shard of a `cefc study` per array task.
#
#   sbatch --array=1-N study-array.sbatch CEFC STUDY.yaml OUT N [cefc study options...]
#
# Task K (SLURM_ARRAY_TASK_ID, 1..N) runs `CEFC study STUDY.yaml --shard K/N --out
# OUT/shards/K --no-figures --quiet [options]`: the K-th of N deterministic slices of the
# study's runs (every run in exactly one shard). A task started again (a requeue, or
# the same submission after a failure) resumes: the runs already in its runs.csv are
# skipped. OUT must be on a file system every node sees. submit-study.sh submits this
# array and the merge job (study-merge.sbatch) that depends on it.
#SBATCH --job-name=cefc-study
#SBATCH --ntasks=1
set -euo pipefail
[ $# -ge 4 ] || { echo "usage: sbatch --array=1-N $0 CEFC STUDY OUT N [options]" >&2; exit 2; }
cefc=$1 study=$2 out=$3 n=$4
shift 4
k=${SLURM_ARRAY_TASK_ID:?"not an array task (sbatch --array=1-$n)"}
mkdir -p "$out/shards"
exec "$cefc" study "$study" --shard "$k/$n" --out "$out/shards/$k" --no-figures --quiet "$@"
