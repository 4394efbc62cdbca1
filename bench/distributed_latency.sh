#!/bin/sh
# Realtime control-loop latency beside Cyclone's own ping-pong, on the same loopback
# config shape (cefc-dds-config: 127.0.0.1, multicast off, unicast discovery):
#   bench/distributed_latency.sh [BUILD] [SECONDS]     (default build-bench, 20)
#   1. ddsperf pong + ddsperf ping, free-running (listener) and at 50 Hz (waitset, like
#      the plant), on domain 215. ddsperf prints HALF the round trip ((tnow - sent) / 2,
#      src/tools/ddsperf/ddsperf.c process_pong); the round trip is twice that.
#   2. `cefc run` realtime, chain of n = 2, SECONDS s, domain 216: plant.json "latency"
#      (pose published -> the command computed from it taken by the plant, which takes
#      commands as they arrive; and the command's one-way trip) and agent_<i>.json
#      "pose_age_at_use" (pose published -> the agent's pose-triggered step uses it),
#      "pose_triggered_periods" / "pose_wait_timeouts" (agent.hpp, realtime).
# CEFC_BENCH_RT_PRIORITY = P (default 0): run both sides under SCHED_FIFO, ddsperf with
# `chrt -f P`, cefc run with --set realtime.priority=P (agents P, plant P + 1), so the
# two are measured alike on a host that has other load. Needs root / CAP_SYS_NICE.
# Prints "BENCH <key> <value>" lines for bench/run.sh.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
. "$root/bench/lib.sh"
bench_init distributed_latency.sh "${1:-}"
secs=${2:-20}
prio=${CEFC_BENCH_RT_PRIORITY:-0}
rt=
[ "$prio" -gt 0 ] && rt="chrt -f $prio"
ddscfg=$build/tools/cefc-dds-config
[ -x "$ddscfg" ] || { echo "distributed_latency.sh: build $ddscfg first" >&2; exit 1; }
command -v ddsperf > /dev/null || { echo "distributed_latency.sh: ddsperf missing (cyclonedds-tools)" >&2; exit 1; }

# ---- 1. ddsperf -------------------------------------------------------------------
"$ddscfg" --domain 215 --participants 4 --output "$dir/dds.xml"
# prints p50/p99 of the round trip [us] over the
# per-second lines after the first (the first second includes matching).
# ddsperf_run LABEL "PING-ARGS" "PONG-ARGS"
ddsperf_run() {
  label=$1
  # shellcheck disable=SC2086
  CYCLONEDDS_URI=file://$dir/dds.xml $rt ddsperf -i 215 pong $3 > "$dir/pong.out" 2>&1 &
  bench_pid=$!
  sleep 0.5
  CYCLONEDDS_URI=file://$dir/dds.xml $rt ddsperf -i 215 -D "$4" ping $2 > "$dir/ping-$label.out" 2>&1 || true
  bench_stop_pid
  # lines: "[pid] T  host:pid size 12 mean Xus min Xus 50% Xus 90% Xus 99% Xus max Xus cnt N";
  # per-second percentiles after the first second (matching), median over the seconds
  awk '/ 50% / && / cnt / { n++; if (n == 1) next
      for (i = 1; i <= NF; i++) { if ($i == "50%") a = $(i+1); if ($i == "99%") b = $(i+1); if ($i == "cnt") c = $(i+1) }
      sub("us", "", a); sub("us", "", b); print a, b, c }' "$dir/ping-$label.out" > "$dir/sec-$label"
  m=$(wc -l < "$dir/sec-$label")
  if [ "$m" -lt 1 ]; then echo "BENCH ddsperf.$label.error no-output"; return; fi
  mid=$(( (m + 1) / 2 ))
  p50=$(cut -d' ' -f1 "$dir/sec-$label" | sort -g | sed -n "${mid}p")
  p99=$(cut -d' ' -f2 "$dir/sec-$label" | sort -g | sed -n "${mid}p")
  cnt=$(awk '{ s += $3 } END { print s }' "$dir/sec-$label")
  printf 'BENCH ddsperf.%s.rtt_p50_us %.1f\n' "$label" "$(echo "2 * $p50" | bc -l)"
  printf 'BENCH ddsperf.%s.rtt_p99_us %.1f\n' "$label" "$(echo "2 * $p99" | bc -l)"
  echo "$(echo "2 * $p50" | bc -l) $(echo "2 * $p99" | bc -l)" > "$dir/rtt-$label"
  echo "BENCH ddsperf.$label.roundtrips $cnt"
}
# ddsperf_run LABEL "PING-ARGS" "PONG-ARGS" SECONDS; the 50 Hz run as long as the loop's
# (SECONDS + the dropped first second), so both tails span the same stretch of time.
ddsperf_run free "" "" 6
ddsperf_run 50hz "50Hz waitset" "waitset" $((secs + 1))

# ---- 2. cefc run realtime, n = 2 ------------------------------------------------------
bench_chain_yaml 2 "{name: coupled, q: 1.0, k: 1.0}" "[{v: [0.3, 0.0]}]" "$secs" 1 > "$dir/rt.yaml"
"$cefc" run "$dir/rt.yaml" --out "$dir/rt" --mode realtime --domain 216 --no-figures -q \
  --set "realtime.priority=$prio"
echo "BENCH loop.rt_priority $prio"
p=$dir/rt/plant.json
for k in p50_us p90_us p99_us max_us samples per_second_p99_median_us per_second_p99_seconds; do
  echo "BENCH loop.pose_to_command.$k $(jq -r ".latency.pose_to_command.$k" "$p")"
done
# The ratios of the issue's targets: p50 / ddsperf's p50; the tail measured as ddsperf
# states it (median over the seconds of each second's p99) / ddsperf's; and the loop's
# p99 over all its samples / ddsperf's, which ranks a 20 s loop against 50-sample seconds.
if [ -s "$dir/rtt-50hz" ]; then
  read -r d50 d99 < "$dir/rtt-50hz"
  ratio() { echo "$1 $2" | awk '{ if ($2 > 0) printf "%.2f", $1 / $2; else print "?" }'; }
  l50=$(jq -r '.latency.pose_to_command.p50_us' "$p")
  l99=$(jq -r '.latency.pose_to_command.p99_us' "$p")
  l99s=$(jq -r '.latency.pose_to_command.per_second_p99_median_us' "$p")
  echo "BENCH ratio.p50 $(ratio "$l50" "$d50") (target <= 1.5)"
  echo "BENCH ratio.p99_per_second $(ratio "$l99s" "$d99") (target <= 2; both as ddsperf states a tail)"
  echo "BENCH ratio.p99_all_samples $(ratio "$l99" "$d99")"
fi
for k in p50_us p99_us; do
  echo "BENCH loop.command_one_way.$k $(jq -r ".latency.command_one_way.$k" "$p")"
done
for i in 1 2; do
  a=$dir/rt/agent_$i.json
  echo "BENCH loop.agent_$i.pose_age_at_use_p50_us $(jq -r '.pose_age_at_use.p50_us' "$a")"
  echo "BENCH loop.agent_$i.missed_periods $(jq -r '.missed_periods' "$a")"
  echo "BENCH loop.agent_$i.pose_triggered_periods $(jq -r '.pose_triggered_periods' "$a")"
  echo "BENCH loop.agent_$i.pose_wait_timeouts $(jq -r '.pose_wait_timeouts' "$a")"
done
echo "BENCH loop.plant_late_periods $(jq -r '.late_periods' "$p")"
