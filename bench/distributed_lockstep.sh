#!/bin/sh
# Lockstep speed of `cefc run` (a plant and n agent processes over Cyclone DDS on
# loopback, unicast discovery, generated config) beside `cefc sim` in this invocation:
#   bench/distributed_lockstep.sh [BUILD]        (default build-bench)
#   - the paper scenario (n = 2, 8000 steps): wall time of the whole `cefc run`
#     (start-up, matching, run, merge; no figures) and of `cefc sim`, their ratio, and the
#     lockstep steps/s (summary.json distributed.steps_per_s: plant steps / run time);
#   - a chain of n = 10 (chain: {n: 10}, 2000 steps): the same.
# Domains 217 and 218 (outside the tests' 0..99 and Linux's ephemeral-port range).
# Prints "BENCH <key> <value>" lines for bench/run.sh.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
. "$root/bench/lib.sh"
bench_init distributed_lockstep.sh "${1:-}"

now() { date +%s.%N; }
js() { jq -r "$2" "$1"; }
# summary.json keeps the distributed section under extra (io::RunInfo::extra)
# (when it is missing, plant.json's own numbers: steps / run_time_s, and the plant's wait
# for every agent, wall_time_s - run_time_s)
dist() { jq -r "(.distributed // .extra.distributed // {}) | $2 // \"null\"" "$1"; }

bench_chain_yaml 10 "{name: coupled, q: 1.0, k: 1.0}" "[{until: 20, v: [0.3, 0.0]}, {v: [0.0, 0.3]}]" 20.0 1 \
  > "$dir/chain10.yaml"

# bench NAME SCENARIO DOMAIN
bench() {
  t0=$(now)
  "$cefc" sim "$2" --out "$dir/$1-sim" --no-figures -q
  t1=$(now)
  "$cefc" run "$2" --out "$dir/$1-run" --mode lockstep --domain "$3" --no-figures -q
  t2=$(now)
  s=$dir/$1-run/summary.json
  sim_s=$(echo "$t1 - $t0" | bc -l)
  run_s=$(echo "$t2 - $t1" | bc -l)
  steps=$(js "$dir/$1-run/plant.json" .steps)
  printf 'BENCH %s.n %s\n' "$1" "$(jq -r .n "$s")"
  printf 'BENCH %s.steps %s\n' "$1" "$steps"
  printf 'BENCH %s.sim_wall_s %.3f\n' "$1" "$sim_s"
  printf 'BENCH %s.run_wall_s %.3f\n' "$1" "$run_s"
  printf 'BENCH %s.run_over_sim %.1f\n' "$1" "$(echo "$run_s / $sim_s" | bc -l)"
  p=$dir/$1-run/plant.json
  ready=$(dist "$s" .start_to_ready_s)
  [ "$ready" != null ] || ready=$(jq -r '.wall_time_s - .run_time_s' "$p")
  rs=$(dist "$s" .run_s)
  [ "$rs" != null ] || rs=$(js "$p" .run_time_s)
  sps=$(dist "$s" .steps_per_s)
  [ "$sps" != null ] || sps=$(js "$p" .steps_per_s)
  printf 'BENCH %s.start_to_ready_s %.3f\n' "$1" "$ready"
  printf 'BENCH %s.lockstep_run_s %.3f\n' "$1" "$rs"
  printf 'BENCH %s.lockstep_steps_per_s %.0f\n' "$1" "$sps"
  # bit-exactness check: the merged trajectory equals the simulator's
  if cmp -s "$dir/$1-sim/trajectory.csv" "$dir/$1-run/trajectory.csv"; then
    echo "BENCH $1.trajectory_equals_sim yes"
  else
    echo "BENCH $1.trajectory_equals_sim NO"
  fi
}

bench paper "$root/scenarios/paper.yaml" 217
bench chain10 "$dir/chain10.yaml" 218
echo "BENCH lockstep.host $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg)"
