#!/bin/sh
# Lockstep step time of `cefc run --mode lockstep` at n = 2 against a ddsperf ping-pong
# round trip on the same generated Cyclone config, in one invocation:
#   bench/lockstep_rtt.sh [BUILD] [REPEATS]       (default build-bench, 5)
# Each repeat, alternating so both see the same load:
#   1. ddsperf pong + ddsperf ping (free-running, listener: ddsperf's default) for 4 s on
#      `cefc-dds-config --domain 225 --participants 4` (the config `cefc run` writes for
#      n = 2: plant + 2 agents + cefc wait-ready), loopback; the round trip = 2x ddsperf's
#      printed 50% (ddsperf prints half the round trip), median over the seconds after the
#      first (matching);
#   2. the same with waitset triggering (`ping waitset` / `pong waitset`), as the plant and
#      the agents wait;
#   3. `cefc run scenarios/paper.yaml --mode lockstep --no-figures` (n = 2, 8000 steps),
#      domain 226: step = plant.json run_time_s / steps, and plant.json lockstep_profile
#      (per step: plant publish; pose published -> the last command's agent stamp; that
#      stamp -> taken by the plant; the whole step; p50 [us]).
# CEFC_BENCH_BASE = another build (e.g. a copy of main's binaries): each repeat also runs
# its `cefc run` (domain 227), so before and after are compared in one invocation.
# Prints per repeat and, at the end, the medians over the repeats and the ratio
# step / RTT (listener and waitset) with the load average; "BENCH <key> <value>" lines.
# Domains 225-227 (outside the tests' 0..99 and Linux's ephemeral-port range).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
. "$root/bench/lib.sh"
bench_init lockstep_rtt.sh "${1:-}"
reps=${2:-5}
ddscfg=$build/tools/cefc-dds-config
for x in "$ddscfg" "$CEFC_AGENT" "$CEFC_PLANT"; do
  [ -x "$x" ] || { echo "lockstep_rtt.sh: build $x first" >&2; exit 1; }
done
command -v ddsperf > /dev/null || { echo "lockstep_rtt.sh: ddsperf missing (cyclonedds-tools)" >&2; exit 1; }
"$ddscfg" --domain 225 --participants 4 --output "$dir/dds.xml"

load() { cut -d' ' -f1-3 /proc/loadavg; }
median() { sort -g | awk '{ a[NR] = $1 } END { if (NR == 0) print "nan"; else if (NR % 2) print a[(NR + 1) / 2]; else print (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }

# rtt MODE -> prints the round trip p50 [us] (2x ddsperf's half round trip)
rtt() {
  # -D: the pong ends by itself even when this subshell is interrupted
  CYCLONEDDS_URI=file://$dir/dds.xml ddsperf -i 225 -D 6 pong "$1" > "$dir/pong.out" 2>&1 &
  bench_pid=$!
  sleep 0.3
  CYCLONEDDS_URI=file://$dir/dds.xml ddsperf -i 225 -D 4 ping "$1" > "$dir/ping.out" 2>&1 || true
  bench_stop_pid
  awk '/ 50% / && / cnt / { n++; if (n == 1) next
      for (i = 1; i <= NF; i++) if ($i == "50%") a = $(i+1)
      sub("us", "", a); print 2 * a }' "$dir/ping.out" | median
}

"$cefc" sim "$root/scenarios/paper.yaml" --out "$dir/sim" --no-figures -q
: > "$dir/rtt_l"; : > "$dir/rtt_w"; : > "$dir/step"; : > "$dir/ratio"; : > "$dir/base"
base=${CEFC_BENCH_BASE:-}
# base_step -> the step [us] of the base build's cefc run
base_step() {
  rm -rf "$dir/brun"
  CEFC_AGENT="$base/agent_dds/cefc-agent" CEFC_PLANT="$base/plant/cefc-plant" \
    "$base/tools/cefc" run "$root/scenarios/paper.yaml" --out "$dir/brun" --mode lockstep --domain 227 --no-figures -q
  cmp -s "$dir/sim/trajectory.csv" "$dir/brun/trajectory.csv" || echo "lockstep_rtt.sh: base trajectory differs from sim" >&2
  jq -r '1e6 * .run_time_s / .steps' "$dir/brun/plant.json"
}
for k in $(seq 1 "$reps"); do
  rl=$(rtt listener)
  rw=$(rtt waitset)
  rm -rf "$dir/run"
  "$cefc" run "$root/scenarios/paper.yaml" --out "$dir/run" --mode lockstep --domain 226 --no-figures -q
  p=$dir/run/plant.json
  step=$(jq -r '1e6 * .run_time_s / .steps' "$p")
  prof=$(jq -r '.lockstep_profile // {} | to_entries | map("\(.key)=\(if (.value|type) == "object" then .value.p50_us else .value end)") | join(" ")' "$p")
  eq=NO
  cmp -s "$dir/sim/trajectory.csv" "$dir/run/trajectory.csv" && eq=yes
  echo "$rl" >> "$dir/rtt_l"; echo "$rw" >> "$dir/rtt_w"; echo "$step" >> "$dir/step"
  r=$(echo "$step / $rl" | bc -l)
  echo "$r" >> "$dir/ratio"
  printf 'repeat %d: rtt listener %.1f us, waitset %.1f us; step %.1f us; step/rtt %.2f; trajectory = sim %s; load %s\n' \
    "$k" "$rl" "$rw" "$step" "$r" "$eq" "$(load)"
  [ -n "$prof" ] && echo "  profile p50 [us]: $prof"
  if [ -n "$base" ]; then
    b=$(base_step)
    echo "$b" >> "$dir/base"
    printf '  base build: step %.1f us; step/rtt %.2f\n' "$b" "$(echo "$b / $rl" | bc -l)"
  fi
done
ml=$(median < "$dir/rtt_l"); mw=$(median < "$dir/rtt_w"); ms=$(median < "$dir/step")
printf 'BENCH lockstep_rtt.ddsperf_rtt_listener_p50_us %.1f\n' "$ml"
printf 'BENCH lockstep_rtt.ddsperf_rtt_waitset_p50_us %.1f\n' "$mw"
printf 'BENCH lockstep_rtt.step_us %.1f\n' "$ms"
printf 'BENCH lockstep_rtt.step_over_rtt_listener %.2f\n' "$(echo "$ms / $ml" | bc -l)"
printf 'BENCH lockstep_rtt.step_over_rtt_waitset %.2f\n' "$(echo "$ms / $mw" | bc -l)"
printf 'BENCH lockstep_rtt.median_of_ratios %.2f\n' "$(median < "$dir/ratio")"
if [ -n "$base" ]; then
  mb=$(median < "$dir/base")
  printf 'BENCH lockstep_rtt.base_step_us %.1f\n' "$mb"
  printf 'BENCH lockstep_rtt.base_step_over_rtt_listener %.2f\n' "$(echo "$mb / $ml" | bc -l)"
fi
echo "BENCH lockstep_rtt.host $(nproc) cores, load $(load), repeats $reps"
