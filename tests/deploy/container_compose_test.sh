#!/usr/bin/env bash
# deploy/container/compose.yaml with podman-compose (Debian's), the way its header says:
# configs and scenario from make-configs.sh, `podman-compose ... up` with the podman
# flags of deploy/container/podman.sh, every service exits 0, `cefc collect` of the
# records (as the compose header says) gives rows equal to the host's `cefc sim` of the
# same scenario bit for bit; `down` and a trap remove the
# project's containers, pod and network (project name cefct<pid>, checked afterwards).
# The compose file is copied to a temp dir with the generated files, so the source
# tree is not written. Skips (77) where podman or podman-compose cannot run.
#   container_compose_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/deploy/container/podman.sh"
. "$repo/tests/deploy/container_support.sh"
command -v podman > /dev/null || { echo "SKIP: podman is not installed (deploy/install-deps.sh installs it)"; exit 77; }
command -v podman-compose > /dev/null || { echo "SKIP: podman-compose is not installed (deploy/install-deps.sh)"; exit 77; }
err=$(pm info 2>&1 > /dev/null) || { echo "SKIP: podman cannot run here: $(echo "$err" | tail -1)"; exit 77; }
tag=$("$repo/deploy/container/build-image.sh" --check "$build") \
  || { echo "FAIL: the cefc image of this source tree is not built (test deploy_container_image builds it)"; exit 1; }
# compose.yaml names localhost/cefc:latest: point it at this tree's image.
pm tag "$tag" "$cefc_image_repo:latest"
proj="cefct$$"
tmp=$(mktemp -d)
cp "$repo"/deploy/container/{compose.yaml,compose.secure.yaml,compose-start.sh} "$tmp/"
pc=(podman-compose --podman-args "${cefc_podman[*]:1}" --podman-run-args "${cefc_ulimits[*]}"
    -p "$proj" -f "$tmp/compose.yaml")
services=(plant agent1 agent2 agent3)
cleanup() {
  "${pc[@]}" down > /dev/null 2>&1 || true
  for s in "${services[@]}"; do pm rm -f "${proj}_${s}_1" > /dev/null 2>&1 || true; done
  pm pod rm -f "pod_$proj" > /dev/null 2>&1 || true
  pm network rm -f "${proj}_cefc-net" > /dev/null 2>&1 || true
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM
"$repo/deploy/container/make-configs.sh" "$tmp" > /dev/null
t0=$(date +%s.%N)
timeout 240 "${pc[@]}" up > "$tmp/up.log" 2>&1 || true
t1=$(date +%s.%N)
codes=""
for s in "${services[@]}"; do
  codes+="$(pm inspect --format '{{.State.ExitCode}}' "${proj}_${s}_1" 2>/dev/null || echo none) "
done
if [ "$codes" != "0 0 0 0 " ]; then
  tail -n 40 "$tmp/up.log"
  echo "FAIL: exit codes (plant, agent1..3): $codes"; exit 1
fi
collect_container_results "$build/tools/cefc" "$tmp/results" "$tmp/run" "$tmp/scenario.yaml"
"$build/tools/cefc" sim "$tmp/scenario.yaml" --out "$tmp/sim" --no-figures > /dev/null
/usr/bin/python3 "$repo/tests/deploy/same_rows.py" "$tmp/run/trajectory.csv" "$tmp/sim/trajectory.csv" "$t0" "$t1" \
  4 compose "OK: podman-compose up" ""
cleanup
trap - EXIT
expect_no_podman_leftovers "$proj" "project $proj"
