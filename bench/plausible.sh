# shellcheck shell=sh
# The plausibility check of bench/run.sh's figures, sourced (POSIX sh):
#   . "$root/bench/plausible.sh"
#   plausible_log LOG N SECS SIM_BENCH
#       LOG: the benchmarks' output; N, SECS: distributed_n50.sh's agent count and run
#       time; SIM_BENCH: yes when cefc_bench_sim ran. Prints one "IMPLAUSIBLE: ..." line per figure that is not
#       plausible or was never printed, and returns 1 if there was one.
# Each figure has a rule (the table in plausible_rules):
#   pos          a number > 0 (work was done and measured: a time, a rate, a CPU share)
#   nonneg       a number >= 0 (counts of misses, late periods)
#   eq V         exactly the number V (counts that must equal the run's n, steps)
#   near V F     a number within F x V of V (counts of periods of a run of known length)
#   yes          the word yes (a trajectory equal to `cefc sim`'s)
#   allpos       every number on the line > 0, at least one (min / median / max)
#   applied V    "P (applied in A agents)": A = V whenever P > 0 (FIFO really applied)
# Every line of a key is checked (the n50 benchmark runs twice as root). Lines that are
# not "BENCH key value" (Google Benchmark's, /usr/bin/time's) are first rewritten as such.

plausible_rules() (
  n=$1 secs=$2 sim=$3
  if [ "$sim" = yes ]; then
    echo "sim.BM_SimDelayed/1000 pos"
    echo "sim.BM_SimExact/1000 pos"
  fi
  echo "study.wall_s pos"
  echo "study.runs eq 1000"
  for c in "paper 2 8000" "chain10 10 2000"; do
    # shellcheck disable=SC2086
    set -- $c
    echo "$1.n eq $2"
    echo "$1.steps eq $3"
    for k in sim_wall_s run_wall_s run_over_sim start_to_ready_s lockstep_run_s lockstep_steps_per_s; do
      echo "$1.$k pos"
    done
    echo "$1.trajectory_equals_sim yes"
  done
  for k in ddsperf_rtt_listener_p50_us ddsperf_rtt_waitset_p50_us step_us step_over_rtt_listener \
           step_over_rtt_waitset median_of_ratios; do
    echo "lockstep_rtt.$k pos"
  done
  for l in free 50hz; do
    for k in rtt_p50_us rtt_p99_us roundtrips; do echo "ddsperf.$l.$k pos"; done
  done
  for k in p50_us p90_us p99_us max_us samples per_second_p99_median_us; do
    echo "loop.pose_to_command.$k pos"
  done
  for k in p50 p99_per_second p99_all_samples; do echo "ratio.$k pos"; done
  for k in p50_us p99_us; do echo "loop.command_one_way.$k pos"; done
  for i in 1 2; do
    echo "loop.agent_$i.pose_age_at_use_p50_us pos"
    echo "loop.agent_$i.missed_periods nonneg"
  done
  echo "loop.plant_late_periods nonneg"
  p=n$n
  for k in agents agents_cpu_sampled agent_records; do echo "$p.$k eq $n"; done
  for k in wall_s start_to_plant_start_s start_to_ready_s periods cpu_agents_total_pct cpu_per_agent_pct \
           cpu_plant_pct rss_plant_kB udp_datagrams_per_s plant_run_time_s; do
    echo "$p.$k pos"
  done
  for k in missed_periods missed_pct agents_with_missed periods_without_pose plant_late_periods; do
    echo "$p.$k nonneg"
  done
  # a realtime run of SECS s at 50 Hz: the plant's steps and the agents' periods
  echo "$p.plant_steps near $((secs * 50)) 0.1"
  echo "$p.periods near $((n * secs * 50)) 0.1"
  echo "$p.rss_agent_kB allpos"
  echo "$p.rt_priority applied $n"
)

plausible_log() {
  rules=$(mktemp)
  plausible_rules "$2" "$3" "$4" > "$rules"
  # Google Benchmark: "BM_SimExact/1000   12345 ns   12340 ns   56"; /usr/bin/time: "wall 3.1 s, ..."
  sed -e 's|^\(BM_[^ ]*\) *\([0-9.e+]*\) .*|BENCH sim.\1 \2|' -e 's|^wall \([0-9.]*\) s, user.*|BENCH study.wall_s \1|' \
      -e 's|^runs: \([0-9]*\) .*|BENCH study.runs \1|' "$1" |
    awk '
    function num(v) { return v ~ /^-?[0-9]+(\.[0-9]*)?([eE][-+]?[0-9]+)?$/ }
    function bad(k, v, why) { printf "IMPLAUSIBLE: %s = %s (%s)\n", k, v, why; nbad++ }
    NR == FNR { rule[$1] = $2; a1[$1] = $3; a2[$1] = $4; keys[++nk] = $1; next }
    $1 != "BENCH" || !($2 in rule) { next }
    { k = $2; v = $3; r = rule[k]; seen[k]++
      if (r == "pos" && !(num(v) && v + 0 > 0)) bad(k, v, "must be a number > 0")
      else if (r == "nonneg" && !(num(v) && v + 0 >= 0)) bad(k, v, "must be a number >= 0")
      else if (r == "eq" && !(num(v) && v + 0 == a1[k] + 0)) bad(k, v, "must be " a1[k])
      else if (r == "near" && !(num(v) && (v - a1[k] <= a2[k] * a1[k]) && (a1[k] - v <= a2[k] * a1[k])))
        bad(k, v, "must be within " 100 * a2[k] "% of " a1[k])
      else if (r == "yes" && v != "yes") bad(k, v, "must be yes")
      else if (r == "allpos") {
        c = 0; for (i = 3; i <= NF; i++) if (num($i)) { c++; if ($i + 0 <= 0) c = -1000 }
        if (c <= 0) bad(k, $0, "every number must be > 0")
      } else if (r == "applied" && num(v) && v + 0 > 0 && $6 + 0 != a1[k] + 0)
        bad(k, $0, "SCHED_FIFO must be applied in all " a1[k] " agents")
    }
    END {
      for (j = 1; j <= nk; j++) if (!(keys[j] in seen)) bad(keys[j], "(none)", "never printed: its benchmark failed")
      exit nbad > 0
    }' "$rules" -
  rc=$?
  rm -f "$rules"
  return $rc
}
