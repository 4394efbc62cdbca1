#!/usr/bin/env bash
# deploy/experiments/latency_loss.sh: a latency x loss grid as a `cefc study`, so it
# reports the same metrics, report.md and figures as every other study (docs/reference/study.md).
# It writes OUT/study.yaml (the grid: netem.delay x netem.loss x seed on the scenario)
# and runs `cefc study OUT/study.yaml --out OUT --distributed MODE`:
#   --mode realtime (default): each cell is a realtime `cefc run --net packet`: the plant
#     and the agents in network namespaces behind cefc-netem, which delays and drops real
#     IP packets per the spec "delay D loss L" (root, /dev/net/tun; every namespace is
#     removed when the run ends);
#   --mode lockstep: each cell is a lockstep `cefc run` with the sample-level model of
#     the same spec (no root).
#
#   latency_loss.sh --build DIR [--out DIR] [--scenario FILE] [--delays "0 20 50"]
#                   [--losses "0 10"] [--duration S] [--mode realtime|lockstep]
#                   [--seeds "1"] [--no-figure]
#
# Results in OUT (cefc study): runs.csv (a row per cell and seed: formation time, leader
# IAE, converged, samples_sent/delivered = packets over every link, ...), report.md,
# figures/ and runs/<hash>/ (each cell's full `cefc run` results and logs). A second
# invocation with the same OUT skips the cells already in runs.csv.
set -euo pipefail
prog=latency_loss.sh
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
die() { echo "$prog: $*" >&2; exit 2; }

build="" out=./latency-loss-$(date +%Y%m%d-%H%M%S) scenario="$repo/scenarios/paper.yaml"
delays="0 20 50" losses="0 10" duration=30 mode=realtime seeds=1 figures=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    --delays) delays=$2; shift 2 ;;
    --losses) losses=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --seeds) seeds=$2; shift 2 ;;
    --no-figure) figures=(--no-figures); shift ;;
    *) die "unknown argument $1 (see --help)" ;;
  esac
done
[ -n "$build" ] || die "--build DIR (the CMake build tree with cefc, cefc-agent, cefc-plant, cefc-netem)"
cefc=$(cd "$build" && pwd)/tools/cefc
[ -x "$cefc" ] || die "$cefc: not built"
[ -r "$scenario" ] || die "--scenario $scenario: cannot read it"
case "$mode" in
  realtime) distributed=packet ;;
  lockstep) distributed=lockstep ;;
  *) die "--mode $mode (allowed: realtime, lockstep)" ;;
esac
number='^[0-9]+([.][0-9]+)?$'
list() {  # list PREFIX UNIT VALUES...: a YAML list of netem fragments, "" for 0
  local prefix=$1 unit=$2 v items=() ; shift 2
  for v in "$@"; do
    [[ $v =~ $number ]] || die "$prefix value \"$v\" (allowed: a number >= 0)"
    if [[ $v =~ ^0+([.]0+)?$ ]]; then items+=('""'); else items+=("\"$prefix $v$unit\""); fi
  done
  local IFS=,; echo "[${items[*]}]"
}
# shellcheck disable=SC2086  # the lists are words
{
  echo "# Written by deploy/experiments/latency_loss.sh --mode $mode"
  echo "title: Latency x loss ($mode, $([ "$mode" = realtime ] && echo 'packets through cefc-netem' || echo 'sample-level model'))"
  echo "base: $(cd "$(dirname "$scenario")" && pwd)/$(basename "$scenario")"
  echo "set: {time.duration: $duration}"
  echo "grid:"
  echo "  netem.delay: $(list delay ms $delays)"
  echo "  netem.loss: $(list loss % $losses)"
  echo "  seed: [$(echo $seeds | tr ' ' ',')]"
} > "$(mkdir -p "$out" && cd "$out" && pwd)/study.yaml"
exec "$cefc" study "$out/study.yaml" --out "$out" --distributed "$distributed" "${figures[@]+"${figures[@]}"}"
