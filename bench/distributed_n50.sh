#!/bin/sh
# N agents (default 50) in realtime at 50 Hz on this host: `cefc run` of a chain
# (chain: {n: N}, baseline law) for SECONDS s of run time on domain 220:
#   bench/distributed_n50.sh [BUILD] [N] [SECONDS] [PLANT_HZ]
#                                    (default build-bench, 50, 15, 50)
# The plant rate goes to every process as `cefc run --set realtime.plant_hz=PLANT_HZ`
# (scenario key realtime; agents stay at realtime.control_hz = 50). CEFC_BENCH_AGENT_NICE
# = K (default 0): renice every agent by +K once they are started, so the plant (one
# process doing N agents' worth of writes per period) wins the CPU when the host is full
# (an unprivileged user can lower priorities, not raise the plant's).
# Reports: start -> every agent matched and the plant started (summary.json
# distributed.start_to_ready_s, and the slowest agent's time_to_match_ms); missed control
# periods (sum over agents of agent_<i>.json missed_periods / periods run; target
# < 0.1 %); CPU over a window in the middle of the run (utime + stime from
# /proc/<pid>/stat of the plant and every agent: total and per agent, in % of one core);
# RSS per agent (VmRSS from /proc/<pid>/status in the middle of the run; target
# <= 15 MB); threads per agent. Prints "BENCH <key> <value>" lines for bench/run.sh.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
. "$root/bench/lib.sh"
bench_init distributed_n50.sh "${1:-}"
n=${2:-50}
secs=${3:-15}
plant_hz=${4:-50}
agent_nice=${CEFC_BENCH_AGENT_NICE:-0}
rt_priority=${CEFC_BENCH_RT_PRIORITY:-0}
domain=${CEFC_BENCH_DOMAIN:-220}
# bench_cleanup stops only the cefc run we started (it stops its own children on SIGTERM)
bench_on_exit() {
  if [ -n "${CEFC_BENCH_KEEP:-}" ] && [ -d "$dir/out" ]; then
    rm -rf "$CEFC_BENCH_KEEP" && cp -r "$dir/out" "$CEFC_BENCH_KEEP"
  fi
}

bench_chain_yaml "$n" "{name: baseline, k: 1.0}" "[{v: [0.3, 0.0]}]" "$secs" 5 > "$dir/chain.yaml"
out=$dir/out
hz=$(getconf CLK_TCK)
t0=$(date +%s.%N)
# --timeout bounds the run (start-up included) when the host cannot keep up
"$cefc" run "$dir/chain.yaml" --out "$out" --mode realtime --domain "$domain" --no-figures -q \
  --set "realtime.plant_hz=$plant_hz" --set "realtime.priority=$rt_priority" --start-timeout 60 --timeout $((secs + 75)) > "$dir/run.log" 2>&1 &
bench_pid=$!

# renice the agents as soon as they are listed (logs/pids.txt is written after spawning)
if [ "$agent_nice" -gt 0 ]; then
  i=0
  while [ ! -s "$out/logs/pids.txt" ] && kill -0 "$bench_pid" 2> /dev/null && [ $i -lt 600 ]; do
    sleep 0.05
    i=$((i + 1))
  done
  # shellcheck disable=SC2046
  renice -n "$agent_nice" -p $(awk '$1 != "plant" { print $2 }' "$out/logs/pids.txt") > /dev/null 2>&1 || true
fi
# wait for the plant to start (its first recorded row: the run is ready), then sample in
# the middle of the run
plant_started() { [ "$(head -2 "$out/robot_0.csv" 2> /dev/null | wc -l)" -ge 2 ]; }
i=0
while ! plant_started && kill -0 "$bench_pid" 2> /dev/null && [ $i -lt 1200 ]; do
  sleep 0.05
  i=$((i + 1))
done
t_ready=$(date +%s.%N)
plant_started || { echo "BENCH n$n.error plant never started"; cat "$dir/run.log"; exit 1; }
# logs/pids.txt lists every child of `cefc run` by name: plant, agent_<i>, and helpers
# (wait_ready, which has ended by now): the agents are the agent_<i> lines only.
agents=$(awk '$1 ~ /^agent_[0-9]+$/ { print $2 }' "$out/logs/pids.txt")
plant=$(awk '$1 == "plant" { print $2 }' "$out/logs/pids.txt")
# One awk per sample (forks are slow on a saturated host). comm is "cefc-agent" or
# "cefc-plant" (no spaces), so utime and stime are fields 14 and 15. A process that has
# ended is not counted (getline, not a file operand: one missing file would end the awk).
stat_files() { for p in "$@"; do echo "/proc/$p/stat"; done; }
ticks() { # "T N": sum of utime + stime [clock ticks] of the given pids, and how many were read
  # shellcheck disable=SC2046
  awk 'BEGIN { for (i = 1; i < ARGC; i++) if ((getline l < ARGV[i]) > 0) { split(l, f, " "); s += f[14] + f[15]; n++ }
               print s + 0, n + 0; exit }' $(stat_files "$@")
}
sleep $(echo "$secs / 4" | bc -l)
w=$(echo "$secs / 2" | bc -l)
# shellcheck disable=SC2046,SC2086
set -- $(ticks $agents); a_ag=$1; a_n=$2
a_pl=$(ticks $plant | cut -d' ' -f1); ta=$(date +%s.%N)
sys_a=$(awk '/^cpu / { print $2 + $3 + $4 + $6 + $7 + $8, $5 }' /proc/stat)
udp() { awk '/^Udp:/ { n++; if (n == 2) print $2 }' /proc/net/snmp; }  # InDatagrams (host)
udp_a=$(udp)
sleep "$w"
# shellcheck disable=SC2046,SC2086
set -- $(ticks $agents); b_ag=$1; b_n=$2
b_pl=$(ticks $plant | cut -d' ' -f1); tb=$(date +%s.%N)
sys_b=$(awk '/^cpu / { print $2 + $3 + $4 + $6 + $7 + $8, $5 }' /proc/stat)
udp_b=$(udp)
# per-thread CPU [clock ticks] over the whole life so far of one middle agent and the plant
mid=$(awk -v m=$((n / 2)) '$1 == "agent_" m || $1 == "agent" m { print $2 }' "$out/logs/pids.txt" | head -1)
thread_cpu() { for t in /proc/"$1"/task/*; do printf '%s=%s ' "$(cat "$t/comm" 2> /dev/null | tr -d ' ')" \
  "$(awk '{ print $14 + $15 }' "$t/stat" 2> /dev/null)"; done; }
[ -n "$mid" ] && agent_threads=$(thread_cpu "$mid") || agent_threads=?
plant_threads=$(thread_cpu "$plant")
status_files=$(for p in $agents; do echo "/proc/$p/status"; done)
# shellcheck disable=SC2086
rss=$(awk '/^VmRSS:/ { print $2 }' $status_files 2> /dev/null | sort -n)
# shellcheck disable=SC2086
threads=$(awk '/^Threads:/ { print $2 }' $status_files 2> /dev/null | sort -n | uniq -c | tr '\n' ' ')
plant_rss=$(awk '/^VmRSS:/ { print $2 }' "/proc/$plant/status" 2> /dev/null || echo "?")
wait "$bench_pid" || echo "BENCH n$n.cefc_run_exit $?"
bench_pid=
t_end=$(date +%s.%N)

el=$(echo "$tb - $ta" | bc -l)
busy=$(echo "$sys_a $sys_b" | awk '{ b = $3 - $1; i = $4 - $2; printf "%.1f", 100 * b / (b + i) }')
echo "BENCH n$n.agents $(echo "$agents" | wc -w)"
# how many agents' CPU the window counted (each alive at both ends of it), and records
echo "BENCH n$n.agents_cpu_sampled $(( a_n < b_n ? a_n : b_n ))"
echo "BENCH n$n.agent_records $(ls "$out"/agent_*.json 2> /dev/null | wc -l)"
echo "BENCH n$n.wall_s $(printf '%.2f' "$(echo "$t_end - $t0" | bc -l)")"
printf 'BENCH n%s.start_to_plant_start_s %.2f\n' "$n" "$(echo "$t_ready - $t0" | bc -l)"
s=$out/summary.json
# summary.json distributed.start_to_ready_s (under extra in some versions); else the
# plant's own wait for every agent (plant.json wall_time_s - run_time_s)
ready=$(jq -r '(.distributed // .extra.distributed // {}).start_to_ready_s // "null"' "$s")
[ "$ready" != null ] || ready=$(jq -r '.wall_time_s - .run_time_s' "$out/plant.json")
echo "BENCH n$n.start_to_ready_s $ready"
echo "BENCH n$n.slowest_agent_match_ms $(jq -s 'map(.time_to_match_ms) | max | floor' "$out"/agent_*.json)"
missed=$(jq -s 'map(.missed_periods) | add' "$out"/agent_*.json)
periods=$(jq -s 'map(.steps) | add' "$out"/agent_*.json)
echo "BENCH n$n.missed_periods $missed"
echo "BENCH n$n.periods $periods"
printf 'BENCH n%s.missed_pct %.3f\n' "$n" "$(echo "100 * $missed / $periods" | bc -l)"
echo "BENCH n$n.agents_with_missed $(jq -s 'map(select(.missed_periods > 0)) | length' "$out"/agent_*.json)"
echo "BENCH n$n.periods_without_pose $(jq -s 'map(.periods_without_pose) | add' "$out"/agent_*.json)"
echo "BENCH n$n.deadline_misses $(jq -s 'map(.deadline_misses // 0) | add' "$out"/agent_*.json)"
echo "BENCH n$n.hold_tail_periods $(jq -s 'map(.hold_periods + .tail_periods) | add' "$out"/agent_*.json)"
echo "BENCH n$n.plant_hz $plant_hz"
echo "BENCH n$n.agent_nice $agent_nice"
echo "BENCH n$n.rt_priority $rt_priority (applied in $(jq -s 'map(select(.scheduling.applied)) | length' "$out"/agent_*.json) agents)"
echo "BENCH n$n.plant_late_periods $(jq -r '.late_periods' "$out/plant.json")"
echo "BENCH n$n.plant_steps $(jq -r '.steps' "$out/plant.json") (expected $secs s x $plant_hz Hz)"
echo "BENCH n$n.plant_run_time_s $(jq -r '.run_time_s' "$out/plant.json")"
echo "BENCH n$n.pose_wait_timeouts $(jq -s 'map(.pose_wait_timeouts // 0) | add' "$out"/agent_*.json)"
printf 'BENCH n%s.cpu_agents_total_pct %.1f\n' "$n" "$(echo "100 * ($b_ag - $a_ag) / $hz / $el" | bc -l)"
printf 'BENCH n%s.cpu_per_agent_pct %.2f\n' "$n" "$(echo "100 * ($b_ag - $a_ag) / $hz / $el / $n" | bc -l)"
printf 'BENCH n%s.cpu_plant_pct %.1f\n' "$n" "$(echo "100 * ($b_pl - $a_pl) / $hz / $el" | bc -l)"
echo "BENCH n$n.host_busy_pct $busy (of $(nproc) cores)"
echo "BENCH n$n.rss_agent_kB min $(echo "$rss" | head -1) median $(echo "$rss" | sed -n "$(( ($(echo "$rss" | wc -l) + 1) / 2 ))p") max $(echo "$rss" | tail -1)"
echo "BENCH n$n.rss_plant_kB $plant_rss"
printf 'BENCH n%s.udp_datagrams_per_s %.0f (host, mid-run)\n' "$n" "$(echo "($udp_b - $udp_a) / $el" | bc -l)"
echo "BENCH n$n.threads_per_agent $threads"
echo "BENCH n$n.thread_cpu_ticks_mid_agent $agent_threads"
echo "BENCH n$n.thread_cpu_ticks_plant $plant_threads"
