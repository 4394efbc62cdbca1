#!/bin/sh
# Every benchmark, then a summary (`make bench` runs this; about 4-5 minutes on 2 cores):
#   bench/run.sh [BUILD]          (default build; BUILD holds tools/cefc, cefc-agent,
#                                  cefc-plant, cefc-dds-config and bench/cefc_bench_sim)
#   1. cefc_bench_sim (Google Benchmark, short min time)      in-process simulator
#   2. study_bench.sh                                          1000-run `cefc study`
#   3. distributed_lockstep.sh  (domains 217, 218)             `cefc run` lockstep vs `cefc sim`
#      lockstep_rtt.sh          (domains 225, 226)             lockstep step vs ddsperf round trip
#   4. distributed_latency.sh   (domains 215, 216)             realtime loop latency vs ddsperf
#   5. distributed_n50.sh       (domain 220)                   50 agents realtime at 50 Hz
#                                  (time-shared, then realtime.priority = 10 when root)
#   6. router_bench.sh          (root only; needs netem_router_test in BUILD)
# Everything runs on 127.0.0.1 with multicast off (configs from cefc-dds-config or
# `cefc run`), on domain ids outside the tests' 0..99 and Linux's ephemeral-port range.
# Each script kills only what it started. Numbers: bench/RESULTS.md. Exit 1 when a
# benchmark failed or a figure it printed is implausible (bench/plausible.sh: zero where
# there must be work, a count other than the run's n, a trajectory unequal to the sim's).
set -u
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-build}
case $build in /*) ;; *) build=$root/$build ;; esac
log=$(mktemp)
trap 'rm -f "$log"' EXIT
status=0

section() { printf '\n== %s ==\n' "$1"; }
# step NAME CMD...: runs CMD, tees its output into the log, records failure (the
# pipeline's status is tee's: CMD's goes through a file)
step() {
  name=$1
  shift
  section "$name"
  t0=$(date +%s)
  rcf=$(mktemp)
  { "$@"; echo $? > "$rcf"; } 2>&1 | tee -a "$log"
  rc=$(cat "$rcf")
  rm -f "$rcf"
  if [ "$rc" -ne 0 ]; then status=1; echo "FAILED: $name (exit $rc)" | tee -a "$log"; fi
  echo "($name: $(( $(date +%s) - t0 )) s)"
}

t_all=$(date +%s)
echo "bench/run.sh: build $build, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%FT%TZ)"

if [ -x "$build/bench/cefc_bench_sim" ]; then
  step "cefc_bench_sim" "$build/bench/cefc_bench_sim" --benchmark_min_time=0.05
else
  section "cefc_bench_sim"; echo "skipped: $build/bench/cefc_bench_sim not built"
fi
step "study_bench.sh" sh "$root/bench/study_bench.sh" "$build/tools/cefc"
step "distributed_lockstep.sh" sh "$root/bench/distributed_lockstep.sh" "$build"
step "lockstep_rtt.sh" sh "$root/bench/lockstep_rtt.sh" "$build" 3
step "distributed_latency.sh" sh "$root/bench/distributed_latency.sh" "$build" 20
n50_n=50 n50_s=15
step "distributed_n50.sh" sh "$root/bench/distributed_n50.sh" "$build" $n50_n $n50_s
if [ "$(id -u)" -eq 0 ]; then  # the same under SCHED_FIFO (realtime.priority = 10)
  step "distributed_n50.sh (realtime.priority 10)" env CEFC_BENCH_RT_PRIORITY=10 \
    sh "$root/bench/distributed_n50.sh" "$build" $n50_n $n50_s
fi
if [ "$(id -u)" -eq 0 ] && [ -x "$build/tests/integration/netem_router_test" ]; then
  step "router_bench.sh" env BUILD="$build" sh "$root/bench/router_bench.sh"
else
  section "router_bench.sh"; echo "skipped: needs root and $build/tests/integration/netem_router_test"
fi

section "summary"
v() { awk -v k="$1" '$1 == "BENCH" && $2 == k { $1 = ""; $2 = ""; sub(/^  /, ""); print; exit }' "$log"; }
grep -E '^BM_SimDelayed/1000 |^BM_SimExact/1000 ' "$log" | awk '{ print "sim    " $1 ": " $2 " " $3 " per iteration" }'
grep -E '^wall .* s, user' "$log" | sed 's/^/study  1000 runs: /'
echo "lockstep paper (n = 2, 8000 steps): $(v paper.lockstep_steps_per_s) steps/s; cefc run $(v paper.run_wall_s) s vs cefc sim $(v paper.sim_wall_s) s ($(v paper.run_over_sim)x); equals sim: $(v paper.trajectory_equals_sim)"
echo "lockstep chain n = 10 (2000 steps): $(v chain10.lockstep_steps_per_s) steps/s; cefc run $(v chain10.run_wall_s) s vs cefc sim $(v chain10.sim_wall_s) s ($(v chain10.run_over_sim)x); equals sim: $(v chain10.trajectory_equals_sim)"
echo "lockstep step (n = 2) $(v lockstep_rtt.step_us) us vs ddsperf round trip $(v lockstep_rtt.ddsperf_rtt_listener_p50_us) us (listener) / $(v lockstep_rtt.ddsperf_rtt_waitset_p50_us) us (waitset): $(v lockstep_rtt.step_over_rtt_listener)x / $(v lockstep_rtt.step_over_rtt_waitset)x (target <= 3x the listener's)"
echo "ddsperf round trip, free-running: p50 $(v ddsperf.free.rtt_p50_us) us, p99 $(v ddsperf.free.rtt_p99_us) us; at 50 Hz: p50 $(v ddsperf.50hz.rtt_p50_us) us, p99 $(v ddsperf.50hz.rtt_p99_us) us"
echo "realtime loop pose -> command (n = 2): p50 $(v loop.pose_to_command.p50_us) us, p99 $(v loop.pose_to_command.p99_us) us; command one-way p50 $(v loop.command_one_way.p50_us) us, p99 $(v loop.command_one_way.p99_us) us; pose age at use p50 $(v loop.agent_1.pose_age_at_use_p50_us) us"
echo "  ratio to ddsperf's 50 Hz round trip: p50 $(v ratio.p50); p99 as ddsperf states it (median of per-second p99) $(v ratio.p99_per_second); p99 of all loop samples / ddsperf's $(v ratio.p99_all_samples)"
echo "N = 50 realtime 50 Hz (time-shared; the FIFO run's lines follow it in the log): missed periods $(v n50.missed_pct) % (target < 0.1), CPU agents $(v n50.cpu_agents_total_pct) % ($(v n50.cpu_per_agent_pct) % each), plant $(v n50.cpu_plant_pct) %, RSS/agent kB $(v n50.rss_agent_kB) (target <= 15360), start -> ready $(v n50.start_to_ready_s) s, plant late periods $(v n50.plant_late_periods)"

# Every figure above is checked: a benchmark that reads zero, or counts other than the
# run's n, is a defect of the benchmark (a failed run, a wrong pid list), not a result.
section "plausibility"
. "$root/bench/plausible.sh"
implausible=0
plausible_log "$log" "$n50_n" "$n50_s" "$( [ -x "$build/bench/cefc_bench_sim" ] && echo yes || echo no)" || implausible=1
[ $implausible -eq 0 ] && echo "every figure plausible" || status=1
echo "total $(( $(date +%s) - t_all )) s; $( [ $status -eq 0 ] && echo 'all benchmarks ran, every figure plausible' || echo 'SOME BENCHMARKS FAILED OR READ IMPLAUSIBLE FIGURES')"
exit $status
