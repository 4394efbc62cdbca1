#!/bin/sh
# cefc-netem's added latency (UDP ping-pong through the router vs loopback, p50/p99) and
# throughput (packets/s delivered from robot 0 to robot 1, one sender, 64 B and 1200 B).
# Needs root and a build with tests: BUILD=build-router bench/router_bench.sh
set -eu
BUILD="${BUILD:-build-router}"
exe="$BUILD/tests/integration/netem_router_test"
[ -x "$exe" ] || { echo "router_bench.sh: build $exe first (target netem_router_test)" >&2; exit 1; }
"$exe" --gtest_also_run_disabled_tests --gtest_filter='NetemRouter.DISABLED_Bench' | grep BENCH
