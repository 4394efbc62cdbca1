#!/bin/sh
# The cost of DDS Security (docs/security.md), secure vs plain in this invocation, with one
# keystore (`cefc keys all`, data protection from CEFC_BENCH_DATA: encrypt (default) | sign):
#   bench/security_cost.sh [BUILD] [REPEATS] [SECONDS]     (default build-bench, 3, 10)
#   1. lockstep step time: `cefc run --mode lockstep` on the paper scenario (n = 2, 8000
#      steps) and a chain of n = 6 (2000 steps), plain and --secure alternately REPEATS
#      times; step time = run_s / steps (summary.json distributed: the run after matching),
#      median over the repeats; matching time (start_to_ready_s) the same way. Every secure
#      trajectory must equal `cefc sim`'s byte for byte.
#   2. realtime latency: `cefc run --mode realtime`, n = 2, SECONDS s, plain then secure,
#      REPEATS times: plant.json pose_to_command p50 / p99 (pose published -> command taken),
#      medians over the repeats.
# Ratios secure / plain. Domains 219 (plain) and 224 (secure), outside the tests' ids and
# Linux's ephemeral range. Prints "BENCH <key> <value>" lines (for bench/RESULTS.md).
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
. "$root/bench/lib.sh"
bench_init security_cost.sh "${1:-}"
reps=${2:-3}
secs=${3:-10}
data=${CEFC_BENCH_DATA:-encrypt}
command -v jq > /dev/null || { echo "security_cost.sh: jq missing" >&2; exit 1; }

"$cefc" keys init "$dir/ks" --data "$data" > /dev/null
"$cefc" keys all "$dir/ks" 6 > /dev/null
echo "BENCH security.data_protection $data"

coupled="{name: coupled, q: 1.0, k: 1.0}"
bench_chain_yaml 6 "$coupled" "[{until: 10, v: [0.3, 0.0]}, {v: [0.0, 0.3]}]" 20.0 1 > "$dir/chain6.yaml"
bench_chain_yaml 2 "$coupled" "[{v: [0.3, 0.0]}]" "$secs" 1 > "$dir/rt.yaml"

median() { sort -g | awk '{ a[NR] = $1 } END { if (NR == 0) print "null"; else if (NR % 2) print a[(NR + 1) / 2]; else print (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
ratio() { echo "$1 $2" | awk '{ if ($2 > 0) printf "%.3f", $1 / $2; else print "?" }'; }
dist() { jq -r ".extra.distributed.$2" "$1"; }

# ---- 1. lockstep ----------------------------------------------------------------------
lockstep() {  # lockstep NAME SCENARIO
  name=$1 sc=$2
  "$cefc" sim "$sc" --out "$dir/$name-sim" --no-figures -q
  : > "$dir/$name.plain.step" ; : > "$dir/$name.secure.step"
  : > "$dir/$name.plain.ready"; : > "$dir/$name.secure.ready"
  equal=yes
  r=0
  while [ "$r" -lt "$reps" ]; do
    for kind in plain secure; do
      o=$dir/$name-$kind
      if [ "$kind" = plain ]; then
        "$cefc" run "$sc" --out "$o" --mode lockstep --domain 219 --no-figures -q
      else
        "$cefc" run "$sc" --out "$o" --mode lockstep --domain 224 --no-figures -q --secure "$dir/ks"
        cmp -s "$dir/$name-sim/trajectory.csv" "$o/trajectory.csv" || equal=NO
      fi
      steps=$(jq -r .steps "$o/plant.json")
      echo "$(dist "$o/summary.json" run_s) $steps" | awk '{ printf "%.3f\n", 1e6 * $1 / $2 }' >> "$dir/$name.$kind.step"
      dist "$o/summary.json" start_to_ready_s >> "$dir/$name.$kind.ready"
    done
    r=$((r + 1))
  done
  for kind in plain secure; do
    echo "BENCH lockstep.$name.$kind.step_us $(median < "$dir/$name.$kind.step")"
    echo "BENCH lockstep.$name.$kind.start_to_ready_s $(median < "$dir/$name.$kind.ready")"
  done
  echo "BENCH lockstep.$name.step_ratio $(ratio "$(median < "$dir/$name.secure.step")" "$(median < "$dir/$name.plain.step")")"
  echo "BENCH lockstep.$name.ready_ratio $(ratio "$(median < "$dir/$name.secure.ready")" "$(median < "$dir/$name.plain.ready")")"
  echo "BENCH lockstep.$name.secure_trajectory_equals_sim $equal"
}
lockstep paper "$root/scenarios/paper.yaml"
lockstep chain6 "$dir/chain6.yaml"

# ---- 2. realtime latency --------------------------------------------------------------
for k in p50 p99; do : > "$dir/rt.plain.$k"; : > "$dir/rt.secure.$k"; done
r=0
while [ "$r" -lt "$reps" ]; do
  for kind in plain secure; do
    o=$dir/rt-$kind
    if [ "$kind" = plain ]; then
      "$cefc" run "$dir/rt.yaml" --out "$o" --mode realtime --domain 219 --no-figures -q
    else
      "$cefc" run "$dir/rt.yaml" --out "$o" --mode realtime --domain 224 --no-figures -q --secure "$dir/ks"
    fi
    for k in p50 p99; do jq -r ".latency.pose_to_command.${k}_us" "$o/plant.json" >> "$dir/rt.$kind.$k"; done
  done
  r=$((r + 1))
done
for k in p50 p99; do
  for kind in plain secure; do echo "BENCH realtime.$kind.pose_to_command_${k}_us $(median < "$dir/rt.$kind.$k")"; done
  echo "BENCH realtime.pose_to_command_${k}_ratio $(ratio "$(median < "$dir/rt.secure.$k")" "$(median < "$dir/rt.plain.$k")")"
done
echo "BENCH security.host $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), repeats $reps"
