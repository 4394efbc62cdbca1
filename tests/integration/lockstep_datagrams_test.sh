#!/usr/bin/env bash
# The lockstep protocol's datagram budget (docs/design.md, "One lockstep step k"): a
# `cefc run --mode lockstep` of the paper scenario (n = 2, 8000 steps) inside a network
# namespace of its own, so the namespace's UDP counters (/proc/net/snmp) count this run's
# datagrams only. A step is one round trip with the plant: 2 poses, 2 commands, 2 states
# (sent with the commands) and robot 0's states 6 to a datagram = 6.17 per step, plus
# discovery; the protocol with states sent after the pose (a third hop) took 7.0.
# Asserts: fewer than 6.5 datagrams per step received, every agent sent its states early
# (predicted_states = steps - 1, no prediction miss) and the trajectory equals
# `cefc sim`'s; the same with the swerve plant (20 s). Root only (network namespaces), else skipped (77).
#   lockstep_datagrams_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
repo=$(cd "$(dirname "$0")/../.." && pwd)
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root (network namespaces)"; exit 77; }
ns="cefcdg$$"
ip netns add "$ns" 2> /dev/null || { echo "SKIP: cannot create network namespaces"; exit 77; }
tmp=$(mktemp -d)
trap 'ip netns del "$ns" 2> /dev/null || true; rm -rf "$tmp"' EXIT
ip netns exec "$ns" ip link set lo up
command -v jq > /dev/null || { echo "SKIP: jq is not installed (deploy/install-deps.sh)"; exit 77; }
udp_in() { ip netns exec "$ns" awk '/^Udp:/ { if (++n == 2) print $2 }' /proc/net/snmp; }
fail=0
# run NAME [--set ...]: `cefc sim` and a lockstep `cefc run` in the namespace, into $tmp/NAME*
run() {
  local name=$1; shift
  "$build/tools/cefc" sim "$repo/scenarios/paper.yaml" "$@" --out "$tmp/${name}sim" --no-figures -q
  CEFC_AGENT="$build/agent_dds/cefc-agent" CEFC_PLANT="$build/plant/cefc-plant" \
    timeout 120 ip netns exec "$ns" "$build/tools/cefc" run "$repo/scenarios/paper.yaml" "$@" \
    --out "$tmp/$name" --mode lockstep --domain 7 --no-figures -q
}
# check NAME: every agent sent all its states but s_i(0) early, no miss; rows = cefc sim's
check() {
  local name=$1 steps i pred miss
  steps=$(jq -r .steps "$tmp/$name/plant.json")
  for i in 1 2; do
    pred=$(jq -r .predicted_states "$tmp/$name/agent_$i.json")
    miss=$(jq -r .events.prediction_misses "$tmp/$name/agent_$i.json")
    echo "$name agent $i: predicted_states $pred, prediction_misses $miss ($steps steps)"
    [ "$pred" = $((steps - 1)) ] || { echo "FAIL: $name agent $i sent $pred states early, expected $((steps - 1))"; fail=1; }
    [ "$miss" = 0 ] || { echo "FAIL: $name agent $i: $miss prediction misses"; fail=1; }
  done
  cmp -s "$tmp/${name}sim/trajectory.csv" "$tmp/$name/trajectory.csv" \
    || { echo "FAIL: $name trajectory differs from cefc sim"; fail=1; }
}
before=$(udp_in)
run ideal
after=$(udp_in)
steps=$(jq -r .steps "$tmp/ideal/plant.json")
[ "$steps" = 8000 ] || { echo "FAIL: $steps steps, expected 8000"; exit 1; }
per_step=$(awk -v a="$before" -v b="$after" -v s="$steps" 'BEGIN { printf "%.3f", (b - a) / s }')
echo "datagrams received: $((after - before)) over $steps steps = $per_step per step"
awk -v p="$per_step" 'BEGIN { exit !(p < 6.5) }' || { echo "FAIL: $per_step datagrams per step (budget 6.5)"; fail=1; }
check ideal
# The swerve plant: the agents' models (core::RobotBody with its wheels) hold as well.
run swerve --set plant.model=swerve --set time.duration=20
check swerve
[ "$fail" = 0 ] && echo "PASS"
exit "$fail"
