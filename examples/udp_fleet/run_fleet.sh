#!/usr/bin/env bash
# ctest of the UDP fleet example: starts robots 1..N of udp_fleet as separate processes
# on 127.0.0.1 (ports from a base derived from this shell's pid), waits for them (bounded:
# `timeout` ends each after SECONDS / SPEED + 30 s), and passes only if every process
# exits 0 (its robot in formation).
#   run_fleet.sh UDP_FLEET_BINARY [N] [SPEED] [SECONDS]
set -euo pipefail
bin=$1 n=${2:-3} speed=${3:-10} seconds=${4:-60}
port=$((20000 + ($$ % 20000)))
start=$(date +%s.%N | awk '{ printf "%.3f", $1 + 0.5 }')   # the fleet's common time origin
bound=$(( seconds / speed + 30 ))
pids=()
for i in $(seq 1 "$n"); do
  timeout "$bound" "$bin" --id "$i" --n "$n" --port "$port" --start "$start" --speed "$speed" --seconds "$seconds" & pids+=($!)
done
trap 'kill "${pids[@]}" 2> /dev/null || true' EXIT
rc=0
for p in "${pids[@]}"; do wait "$p" || rc=1; done
[ "$rc" -eq 0 ] && echo "run_fleet: $n robot processes over UDP, every robot in formation"
exit "$rc"
