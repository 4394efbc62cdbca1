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
udp_in() { ip netns exec "$ns" awk '/^Udp:/ { if (++n == 2) print $2 }' /proc/net/snmp; }
"$build/tools/cefc" sim "$repo/scenarios/paper.yaml" --out "$tmp/sim" --no-figures -q
before=$(udp_in)
CEFC_AGENT="$build/agent/cefc-agent" CEFC_PLANT="$build/plant/cefc-plant" \
  timeout 120 ip netns exec "$ns" "$build/tools/cefc" run "$repo/scenarios/paper.yaml" \
  --out "$tmp/run" --mode lockstep --domain 7 --no-figures -q
after=$(udp_in)
steps=$(jq -r .steps "$tmp/run/plant.json")
[ "$steps" = 8000 ] || { echo "FAIL: $steps steps, expected 8000"; exit 1; }
per_step=$(awk -v a="$before" -v b="$after" -v s="$steps" 'BEGIN { printf "%.3f", (b - a) / s }')
echo "datagrams received: $((after - before)) over $steps steps = $per_step per step"
fail=0
awk -v p="$per_step" 'BEGIN { exit !(p < 6.5) }' || { echo "FAIL: $per_step datagrams per step (budget 6.5)"; fail=1; }
for i in 1 2; do
  j="$tmp/run/agent_$i.json"
  pred=$(jq -r .predicted_states "$j")
  miss=$(jq -r .events.prediction_misses "$j")
  echo "agent $i: predicted_states $pred, prediction_misses $miss"
  [ "$pred" = $((steps - 1)) ] || { echo "FAIL: agent $i sent $pred states early, expected $((steps - 1))"; fail=1; }
  [ "$miss" = 0 ] || { echo "FAIL: agent $i: $miss prediction misses"; fail=1; }
done
cmp -s "$tmp/sim/trajectory.csv" "$tmp/run/trajectory.csv" || { echo "FAIL: trajectory differs from cefc sim"; fail=1; }
# The swerve plant: the agents' models (core::RobotBody with its wheels) hold as well.
sw=(--set plant.model=swerve --set time.duration=20)
"$build/tools/cefc" sim "$repo/scenarios/paper.yaml" "${sw[@]}" --out "$tmp/swsim" --no-figures -q
CEFC_AGENT="$build/agent/cefc-agent" CEFC_PLANT="$build/plant/cefc-plant" \
  timeout 120 ip netns exec "$ns" "$build/tools/cefc" run "$repo/scenarios/paper.yaml" "${sw[@]}" \
  --out "$tmp/swrun" --mode lockstep --domain 7 --no-figures -q
for i in 1 2; do
  r=$(jq -r '"\(.predicted_states) \(.events.prediction_misses)"' "$tmp/swrun/agent_$i.json")
  echo "swerve agent $i: predicted_states, prediction_misses = $r"
  [ "$r" = "1999 0" ] || { echo "FAIL: swerve agent $i: $r, expected 1999 0"; fail=1; }
done
cmp -s "$tmp/swsim/trajectory.csv" "$tmp/swrun/trajectory.csv" || { echo "FAIL: swerve trajectory differs from cefc sim"; fail=1; }
[ "$fail" = 0 ] && echo "PASS"
exit "$fail"
