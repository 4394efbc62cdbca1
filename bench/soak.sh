#!/bin/sh
# Soak: `cefc run` realtime with n robots for SOAK_SECONDS of wall time, sampling every
# process's resident set size (VmRSS, /proc/<pid>/status) every SOAK_SAMPLE_S seconds,
# then the RSS slope per process [kB/min] (least squares over the samples after the
# first SOAK_WARMUP_S seconds: start-up allocation and DDS discovery are not a leak)
# and the size of every file the run wrote.
#   bench/soak.sh [BUILD]          (default build)
#   SOAK_SECONDS=600 SOAK_N=10 SOAK_SAMPLE_S=5 SOAK_WARMUP_S=30 SOAK_DOMAIN=217
#   SOAK_PRIORITY=0 (realtime.priority: > 0 runs the processes under SCHED_FIFO, so a
#   loaded host cannot starve the plant into its agents' plant-silence stop)
# Also prints, per process, the mappings whose resident size grew most between the end
# of the warm-up and the end ([heap], a thread stack, a malloc arena, ...): where growth is.
# Target: every slope flat within measurement noise, < 1 kB/min, after the warm-up
# (SOAK_WARMUP_S, default half the soak). Why a warm-up that long: Cyclone carves
# received messages from a receive buffer (dds::ConfigOptions::receive_buffer_size,
# 256 KiB) and takes a fresh one when it is full; the first few come from mmap (RSS
# rises, then falls when one is freed: a sawtooth), then glibc's dynamic mmap threshold
# moves them into its arena, where freed buffers are reused. At the discovery thread's
# ~1.6 kB/s that steady state is reached after about 5 minutes; from then on RSS is flat
# (measured: bench/RESULTS.md). The slope over all samples after 30 s is printed too.
# The trajectory grows
# with the run by design (SOAK_EVERY, default 50: one row per robot per second at 50 Hz).
# Prints "BENCH <key> <value>" lines; keeps the run in SOAK_OUT if set, and the samples
# (rss.txt: "seconds name kB"; maps0/1.txt: per-mapping kB) in SOAK_KEEP if set.
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
. "$root/bench/lib.sh"
bench_init soak.sh "${1:-}" "$root/build"
secs=${SOAK_SECONDS:-600}
n=${SOAK_N:-10}
sample=${SOAK_SAMPLE_S:-5}
warm=${SOAK_WARMUP_S:-$((secs / 2))}
domain=${SOAK_DOMAIN:-217}
every=${SOAK_EVERY:-50}
prio=${SOAK_PRIORITY:-0}
out=${SOAK_OUT:-$dir/run}

# A chain of n robots, long enough for the soak; the run ends by --timeout.
dur=$((secs + 120))
{ grep -v '^robots:\|^formation:\|^record:\|^time:' "$root/scenarios/paper.yaml"
  echo "chain: {n: $n}"; echo "time: {dt: 0.01, duration: $dur}"; echo "record: {every: $every}"
  echo "realtime: {priority: $prio}"; } > "$dir/soak.yaml"
"$cefc" run "$dir/soak.yaml" --out "$out" --mode realtime --domain "$domain" --no-figures --quiet \
  --timeout "$((secs + 60))" \
  > "$dir/run.log" 2>&1 &
bench_pid=$!
# Wait for the processes (logs/pids.txt), then sample.
i=0
while [ ! -s "$out/logs/pids.txt" ] || [ "$(wc -l < "$out/logs/pids.txt")" -lt "$((n + 1))" ]; do
  sleep 0.5; i=$((i + 1))
  [ $i -lt 120 ] || { echo "soak.sh: the run did not start: $(tail -5 "$dir/run.log")" >&2; exit 1; }
done
t0=$(date +%s)
: > "$dir/rss.txt"
# Resident kB per mapping of every process (anonymous ones named by their address range).
maps() {
  while read -r name pid; do
    awk -v n="$name" '/^[0-9a-f]+-[0-9a-f]+ / { m = $6; if (m == "") m = "anon:" $1 }
                      /^Rss:/ { r[m] += $2 } END { for (k in r) print n, k, r[k] }' "/proc/$pid/smaps" 2> /dev/null || true
  done < "$out/logs/pids.txt"
}
snap=0
while :; do
  now=$(date +%s); el=$((now - t0))
  if [ $snap -eq 0 ] && [ $el -ge "$warm" ]; then maps > "$dir/maps0.txt"; snap=1; fi
  [ $el -lt "$secs" ] || break
  if ! kill -0 "$bench_pid" 2> /dev/null; then
    echo "soak.sh: the run ended after $el s, before the soak did: $(tail -3 "$dir/run.log")" >&2
    echo "BENCH soak_ended_early_s $el"; break
  fi
  while read -r name pid; do
    rss=$(awk '/^VmRSS:/ {print $2}' "/proc/$pid/status" 2> /dev/null || true)
    [ -n "$rss" ] && echo "$el $name $rss" >> "$dir/rss.txt"
  done < "$out/logs/pids.txt"
  sleep "$sample"
done
maps > "$dir/maps1.txt"
bench_stop_pid
[ -f "$dir/maps0.txt" ] || cp "$dir/maps1.txt" "$dir/maps0.txt"
if [ -n "${SOAK_KEEP:-}" ]; then mkdir -p "$SOAK_KEEP" && cp "$dir/rss.txt" "$dir/maps0.txt" "$dir/maps1.txt" "$SOAK_KEEP/"; fi
# The three mappings of each process that grew most (kB), after the warm-up.
awk 'NR == FNR { a[$1 " " $2] = $3; next } { d = $3 - a[$1 " " $2]; if (d > 0) print $1, $2, d }' \
  "$dir/maps0.txt" "$dir/maps1.txt" | sort -k1,1 -k3,3nr | awk '{ if (c[$1]++ < 3) print "BENCH grew_" $1 " " $2 " +" $3 "kB" }'
/usr/bin/python3 - "$dir/rss.txt" "$warm" "$secs" "$n" <<'PY'
import collections, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
warm, secs, n = float(sys.argv[2]), sys.argv[3], sys.argv[4]
def slope_per_min(pts):
    if len(pts) < 2:
        return 0.0
    mt = sum(t for t, _ in pts) / len(pts); mk = sum(k for _, k in pts) / len(pts)
    var = sum((t - mt) ** 2 for t, _ in pts)
    return 60.0 * sum((t - mt) * (k - mk) for t, k in pts) / var if var > 0 else 0.0
by = collections.defaultdict(list)
for t, name, kb in rows:
    by[name].append((float(t), float(kb)))
print(f"BENCH soak_seconds {secs}")
print(f"BENCH soak_n {n}")
worst = 0.0
for name in sorted(by, key=lambda s: (s != "plant", len(s), s)):
    pts = [(t, kb) for t, kb in by[name] if t >= warm] or by[name]
    if len(pts) < 2:
        continue
    slope = slope_per_min(pts)  # kB/min
    worst = max(worst, abs(slope))
    print(f"BENCH rss_{name}_kB_start {by[name][0][1]:.0f}")
    print(f"BENCH rss_{name}_kB_end {by[name][-1][1]:.0f}")
    print(f"BENCH rss_{name}_kB_range_after_warmup {min(k for _, k in pts):.0f}-{max(k for _, k in pts):.0f}")
    print(f"BENCH rss_{name}_slope_kB_per_min {slope:.2f}")
    early = [(t, kb) for t, kb in by[name] if t >= 30] or by[name]
    print(f"BENCH rss_{name}_slope_from_30s_kB_per_min {slope_per_min(early):.2f}")
print(f"BENCH rss_warmup_s {warm:.0f}")
print(f"BENCH rss_worst_abs_slope_kB_per_min {worst:.2f}")
PY
for f in "$out"/*.csv "$out"/*.json "$out"/logs/*.log; do
  [ -f "$f" ] && echo "BENCH size_$(basename "$f") $(wc -c < "$f")"
done
