# shellcheck shell=bash
# Helpers of the container tests (container_run_test.sh, container_compose_test.sh),
# sourced (bash) after deploy/container/podman.sh (for `pm`):
#   merge_container_rows RESULTS OUT   the rows of RESULTS/plant/robot_0.csv and
#       RESULTS/agent<i>/robot_<i>.csv (i = 1..3) in one CSV, one header, ordered by time
#       then robot as `cefc run` merges them.
#   expect_no_podman_leftovers PATTERN WHAT   fails (exit 1, naming them) if a container,
#       pod or network whose name matches the grep PATTERN is left; else prints
#       "OK: no container, pod or network of WHAT left".
merge_container_rows() {
  { head -1 "$1/plant/robot_0.csv"
    { tail -n +2 "$1/plant/robot_0.csv"
      for i in 1 2 3; do tail -n +2 "$1/agent$i/robot_$i.csv"; done; } | sort -s -t, -k1,1g -k2,2n
  } > "$2"
}

expect_no_podman_leftovers() {
  local left
  left=$(pm ps -a --format '{{.Names}}' | grep "$1" || true)
  left+=$(pm pod ps --format '{{.Name}}' | grep "$1" || true)
  left+=$(pm network ls --format '{{.Name}}' | grep "$1" || true)
  [ -z "$left" ] || { echo "FAIL: left behind: $left"; exit 1; }
  echo "OK: no container, pod or network of $2 left"
}
