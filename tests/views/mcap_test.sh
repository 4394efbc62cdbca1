#!/usr/bin/env bash
# run.mcap of a `cefc sim` run (sim), of a lockstep `cefc run` (lockstep, domain 26) or of
# a realtime one (realtime, domain 27: each robot's rows on its own clock),
# checked by tools/js/check_mcap.mjs against the run's trajectory.csv; lockstep: then
# `cefc collect` of the same directory writes run.mcap and report.html again (the report
# stage both share), and that file passes the same checks.
#   mcap_test.sh sim|lockstep|realtime CEFC SOURCE_DIR
set -euo pipefail
kind=$1 cefc=$2 src=$3
js=$src/tools/js
[ -d "$js/node_modules/@mcap/core" ] || { echo "FAIL: $js/node_modules has no @mcap/core: run deploy/install-deps.sh"; exit 1; }
command -v node > /dev/null || { echo "FAIL: no node: run deploy/install-deps.sh"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
case "$kind" in
  sim) "$cefc" sim "$src/scenarios/paper.yaml" --out "$tmp/run" --no-figures --quiet --set time.duration=6 ;;
  lockstep) "$cefc" run "$src/scenarios/paper.yaml" --out "$tmp/run" --mode lockstep --domain 26 --no-figures \
              --quiet --timeout 100 --set time.duration=3 ;;
  realtime) "$cefc" run "$src/scenarios/paper.yaml" --out "$tmp/run" --mode realtime --domain 27 --no-figures \
              --quiet --timeout 100 --set time.duration=3 ;;
  *) echo "usage: mcap_test.sh sim|lockstep|realtime CEFC SOURCE_DIR"; exit 2 ;;
esac
[ -s "$tmp/run/run.mcap" ] || { echo "FAIL: no run.mcap in $tmp/run"; ls "$tmp/run"; exit 1; }
echo "run.mcap: $(stat -c %s "$tmp/run/run.mcap") bytes, trajectory.csv: $(stat -c %s "$tmp/run/trajectory.csv") bytes"
node "$js/check_mcap.mjs" "$tmp/run"
if [ "$kind" = lockstep ]; then
  rm "$tmp/run/run.mcap" "$tmp/run/report.html"
  "$cefc" collect "$tmp/run" --no-figures --quiet
  [ -s "$tmp/run/run.mcap" ] && [ -s "$tmp/run/report.html" ] ||
    { echo "FAIL: cefc collect wrote no run.mcap or report.html"; ls "$tmp/run"; exit 1; }
  echo "cefc collect: run.mcap $(stat -c %s "$tmp/run/run.mcap") bytes, report.html $(stat -c %s "$tmp/run/report.html") bytes"
  node "$js/check_mcap.mjs" "$tmp/run"
fi
