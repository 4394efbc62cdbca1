#!/usr/bin/env bash
# deploy/hosts/launch.sh --local-netns: a lockstep run of the paper scenario with the
# plant and the two agents on three "hosts" (network namespaces, veths to a private
# bridge namespace, 10.x addresses), equal to `cefc sim` row for row and bit for bit
# (the CSVs print doubles in the shortest form that reads back to the same bits); every
# process exits 0, the launcher's `cefc collect` made the results directory (summary.json
# with the run's steps and converged as `cefc sim`'s, report.md, the five figures) and
# no namespace of the run is left. Root only, else skipped (77).
#   launch_netns_test.sh BUILD_DIR [DURATION_S]
set -euo pipefail
build=$(cd "$1" && pwd)
duration=${2:-80}
repo=$(cd "$(dirname "$0")/../.." && pwd)
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root (network namespaces)"; exit 77; }
probe="cefcdprobe$$"
ip netns add "$probe" 2> /dev/null || { echo "SKIP: cannot create network namespaces"; exit 77; }
ip netns del "$probe"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# Any 10.x /24: the addresses live only inside this run's namespaces.
net="10.$((RANDOM % 200 + 20)).$((RANDOM % 250 + 1))"
cat > "$tmp/inventory.txt" <<INV
# host     address     robots
plantbox   $net.1      plant
robot1     $net.2      1
robot2     $net.3      2
INV
t0=$(date +%s.%N)
rc=0
"$repo/deploy/hosts/launch.sh" --local-netns --bin-dir "$build" --domain 7 --out "$tmp/run" \
  --set time.duration="$duration" "$tmp/inventory.txt" "$repo/scenarios/paper.yaml" \
  2> "$tmp/launch.err" || rc=$?
t1=$(date +%s.%N)
cat "$tmp/launch.err"
run=$(sed -n 's/^launch.sh: run \([0-9a-f]*\):.*/\1/p' "$tmp/launch.err" | head -1)
[ -n "$run" ] || { echo "FAIL: no run id in launch.sh's output"; exit 1; }
if ip netns list | grep -q "^cefcd${run}_"; then
  echo "FAIL: namespaces of run $run left:"; ip netns list | grep "^cefcd${run}_"
  for ns in $(ip netns list | awk '{print $1}' | grep "^cefcd${run}_"); do ip netns del "$ns"; done
  exit 1
fi
[ "$rc" -eq 0 ] || { echo "FAIL: launch.sh exited $rc"; tail -n 20 "$tmp"/run/hosts/*/logs/*.log; exit 1; }
cat "$tmp/run/exit_codes.csv"
"$build/tools/cefc" sim "$repo/scenarios/paper.yaml" --set time.duration="$duration" \
  --out "$tmp/sim" --no-figures > /dev/null
for f in summary.json report.md figures/routes.png figures/errors.png figures/d.png figures/q.png figures/V.png; do
  [ -s "$tmp/run/$f" ] || { echo "FAIL: no $f in the launcher's results directory"; ls -R "$tmp/run" | head -40; exit 1; }
done
/usr/bin/python3 - "$tmp/run/summary.json" "$tmp/sim/summary.json" <<'EOF'
import json, sys
run, sim = (json.load(open(p)) for p in sys.argv[1:3])
for k in ("steps", "converged", "formation_time_s", "leader_iae", "max_error", "final_error"):
    if run[k] != sim[k]:
        sys.exit(f"FAIL: summary.json {k}: launcher {run[k]}, sim {sim[k]}")
if run["command"] != "collect" or run["extra"]["distributed"]["problems"]:
    sys.exit(f"FAIL: summary.json: command {run['command']}, problems {run['extra']['distributed']['problems']}")
print(f"OK: the launcher's summary.json equals cefc sim's (steps {run['steps']}, converged {run['converged']})")
EOF
/usr/bin/python3 "$repo/tests/deploy/same_rows.py" "$tmp/run/trajectory.csv" "$tmp/sim/trajectory.csv" "$t0" "$t1" \
  3 distributed OK "3 namespaced hosts, "
