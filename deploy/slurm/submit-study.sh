#!/usr/bin/env bash
# deploy/slurm/submit-study.sh: a `cefc study` over a Slurm cluster, in N shards.
#
#   submit-study.sh [options] STUDY.yaml OUT
#
# Submits an array job of N tasks (study-array.sbatch: task K runs shard K/N into
# OUT/shards/K) and a merge job (study-merge.sbatch) that starts once every task ended
# well (--dependency=afterok), writing OUT/runs.csv, the report and the figures of the
# whole study. OUT must be on a file system every node sees (made absolute here).
# Prints the two job ids. Resubmitting the same command after a failure resumes: each
# shard skips the runs already in its runs.csv.
#
# Options:
#   --shards N          number of shards = array tasks (default 4)
#   --cefc PATH         cefc on the compute nodes (default: `cefc` on their PATH)
#   --jobs J            parallel runs inside each task (cefc study --jobs; default 1,
#                       so a task uses the one CPU Slurm gives it by default)
#   --distributed M     lockstep|realtime|packet: each run as a `cefc run` child
#   --sbatch-opt OPT    extra sbatch option for both jobs (repeatable), e.g.
#                       --sbatch-opt --partition=short --sbatch-opt --time=30
#   --wait              wait for the merge job; exit 0 only if it ended well
# Exit: 0 submitted (with --wait: merged); 1 sbatch failed or (--wait) a job failed;
# 2 bad usage.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
die() { echo "submit-study.sh: $*" >&2; exit 2; }
shards=4 cefc=cefc jobs=1 distributed="" wait=0 sb=() pos=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    --shards) shards=$2; shift 2 ;;
    --cefc) cefc=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    --distributed) distributed=$2; shift 2 ;;
    --sbatch-opt) sb+=("$2"); shift 2 ;;
    --wait) wait=1; shift ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) pos+=("$1"); shift ;;
  esac
done
[ ${#pos[@]} -eq 2 ] || die "expected STUDY.yaml and OUT (see --help)"
study=$(realpath "${pos[0]}") out=${pos[1]}
[ -r "$study" ] || die "study ${pos[0]}: cannot read"
[[ "$shards" =~ ^[1-9][0-9]*$ ]] || die "--shards $shards (an integer >= 1)"
[[ "$jobs" =~ ^[1-9][0-9]*$ ]] || die "--jobs $jobs (an integer >= 1)"
case "$distributed" in ""|lockstep|realtime|packet) ;; *) die "--distributed $distributed (lockstep, realtime, packet)" ;; esac
command -v sbatch > /dev/null || die "sbatch not found (a Slurm client, and SLURM_CONF if not the default)"
mkdir -p "$out/shards"
out=$(cd "$out" && pwd)
extra=(--jobs "$jobs")
[ -z "$distributed" ] || extra+=(--distributed "$distributed")
array=$(sbatch --parsable "${sb[@]+"${sb[@]}"}" --array=1-"$shards" --output="$out/shards/slurm-%a.log" \
          "$here/study-array.sbatch" "$cefc" "$study" "$out" "$shards" "${extra[@]}") \
  || { echo "submit-study.sh: sbatch of the array failed" >&2; exit 1; }
array=${array%%;*}
merge_args=(--parsable "${sb[@]+"${sb[@]}"}" --dependency=afterok:"$array" --kill-on-invalid-dep=yes
            --output="$out/merge.log")
[ "$wait" -eq 0 ] || merge_args+=(--wait)
rc=0
merge=$(sbatch "${merge_args[@]}" "$here/study-merge.sbatch" "$cefc" "$out" "$shards") || rc=$?
echo "submit-study.sh: array job $array ($shards shards), merge job ${merge%%;*}; results in $out"
if [ "$rc" -ne 0 ]; then
  echo "submit-study.sh: the merge job failed or never ran (exit $rc): see $out/merge.log and $out/shards/slurm-*.log" >&2
  exit 1
fi
