# shellcheck shell=bash
# Helpers of the container tests (container_run_test.sh, container_compose_test.sh),
# sourced (bash) after deploy/container/podman.sh (for `pm`):
#   collect_container_results CEFC RESULTS OUT SCENARIO [--set k=v ...]   the host's
#       `cefc collect OUT --records RESULTS --scenario SCENARIO` (RESULTS/plant/,
#       RESULTS/agent<i>/: the containers' records), as deploy/README.md says to end a
#       container run, without figures; fails (exit 1) when collect does.
#   expect_no_podman_leftovers PATTERN WHAT   fails (exit 1, naming them) if a container,
#       pod or network whose name matches the grep PATTERN is left; else prints
#       "OK: no container, pod or network of WHAT left".
collect_container_results() {
  local cefc=$1 results=$2 out=$3 scenario=$4
  shift 4
  "$cefc" collect "$out" --records "$results" --scenario "$scenario" --no-figures --quiet "$@" \
    || { echo "FAIL: cefc collect of the containers' records (exit $?)"; exit 1; }
  [ -s "$out/summary.json" ] || { echo "FAIL: cefc collect wrote no summary.json"; exit 1; }
}

expect_no_podman_leftovers() {
  local left
  left=$(pm ps -a --format '{{.Names}}' | grep "$1" || true)
  left+=$(pm pod ps --format '{{.Name}}' | grep "$1" || true)
  left+=$(pm network ls --format '{{.Name}}' | grep "$1" || true)
  [ -z "$left" ] || { echo "FAIL: left behind: $left"; exit 1; }
  echo "OK: no container, pod or network of $2 left"
}
