#!/usr/bin/env bash
# deploy/systemd booted for real, provisioned by deploy/ansible: a podman container with
# systemd as PID 1 is one host running the plant and robots 1, 2.
#   systemd_boot_test.sh BUILD_DIR [DURATION_S]
# 1. `cpack -G DEB` of BUILD_DIR (as `make package`);
# 2. an image: the local mmdebstrap base (deploy/container/base-image.sh) + Debian's
#    systemd, ansible-core, python3-apt and the cefc package's Depends (installed with
#    the package, which is then removed: network only for this step, to Debian's archive);
# 3. the container boots /sbin/init (--systemd=always, --network none: its own loopback
#    only; /var/lib/cefc and the results are directories of this test): "running";
# 4. provision.yml inside it (Ansible's local connection): apt installs the package from
#    the .deb, /etc/cefc written, cefc-plant, cefc-agent@1, @2 enabled and not started;
# 5. a reboot (`podman restart`): the three units are active, started at boot by systemd;
# 6. agent 1's main pid (from systemd) killed with SIGKILL: systemd restarts it
#    (NRestarts=1, a new main pid, active again) and it rejoins;
# 7. the boot's run ends by itself: every unit inactive, Result=success, exit status 0,
#    NRestarts 0 for the plant and agent 2; the killed incarnation's rows kept as
#    robot_1.run1.csv; the host's `cefc collect` of the records (robot 1's rows from
#    both incarnations, one agent restart counted):
#    the formation completed, follower within 5 cm and leader within 0.1 m at the end;
# 8. run-experiment.yml inside it (the systemd path: `systemctl restart`, readiness,
#    the stop, the units' results, the records fetched, `cefc collect`): the results
#    directory, the formation completed as in 7;
# 9. `podman stop`: systemd shuts down, exit 0.
# Skips (77) only where podman cannot run a container. Exit 1 naming what failed, with
# the units' journal. Everything made here (container, image: by this test's names) is
# removed on exit. Takes about 2 DURATION_S + 80 s.
set -euo pipefail
build=$(cd "$1" && pwd)
duration=${2:-20}
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/deploy/container/podman.sh"
fail() {
  echo "FAIL: $*"
  pm exec "$id" journalctl --no-pager -n 60 -u cefc-plant -u 'cefc-agent@*' 2> /dev/null || true
  exit 1
}
command -v podman > /dev/null || { echo "SKIP: podman is not installed (deploy/install-deps.sh installs it)"; exit 77; }
err=$(pm info 2>&1 > /dev/null) || { echo "SKIP: podman cannot run here: $(echo "$err" | tail -1)"; exit 77; }
tmp=$(mktemp -d)
id="cefct$$-sdboot"   # the container and image names this test removes
image="localhost/$id:test"
trap 'pm rm -f -t 0 "$id" > /dev/null 2>&1 || true; pm rmi -f "$image" > /dev/null 2>&1 || true; rm -rf "$tmp"' EXIT
t0=$SECONDS
(cd "$build" && cpack -G DEB -B "$tmp/pkg" > "$tmp/cpack.log" 2>&1) || { tail -20 "$tmp/cpack.log"; fail "cpack -G DEB"; }
deb=$(cd "$tmp/pkg" && ls cefc_*.deb 2> /dev/null | head -1)
[ -n "$deb" ] || fail "no cefc_*.deb in $tmp/pkg"
base=$("$repo/deploy/container/base-image.sh")
pm run --name "$id" --network host "${cefc_ulimits[@]}" -v "$tmp/pkg:/pkg:ro" "$base" sh -c '
    set -e
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    cd /pkg && apt-get install -y -qq --no-install-recommends systemd systemd-sysv ansible-core python3-apt ./cefc_*.deb
    dpkg -r cefc' > "$tmp/image.log" 2>&1 || { tail -20 "$tmp/image.log"; fail "the image (systemd, ansible-core, the package's Depends)"; }
pm commit -q "$id" "$image" > /dev/null
pm rm -f "$id" > /dev/null
t_image=$((SECONDS - t0))

# 3. boot
mkdir -p "$tmp/rec" "$tmp/res"
cat > "$tmp/inventory.yml" <<EOF
all:
  vars:
    ansible_connection: local
    ansible_python_interpreter: /usr/bin/python3
    cefc_deb: /pkg/$deb
    cefc_scenario: /paper.yaml
    cefc_domain: 7
    cefc_mode: realtime
    cefc_sets: [time.duration=$duration]
    cefc_results: /results
    cefc_figures: false
  children:
    cefc_plant:
      hosts:
        box: {cefc_address: 127.0.0.1}
    cefc_robots:
      hosts:
        box: {cefc_address: 127.0.0.1, cefc_robots: [1, 2]}
EOF
pm run -d --name "$id" --network none "${cefc_ulimits[@]}" --systemd=always \
   -v "$tmp/pkg:/pkg:ro" -v "$repo/scenarios/paper.yaml:/paper.yaml:ro" -v "$repo/deploy/ansible:/ansible:ro" \
   -v "$tmp/inventory.yml:/inventory.yml:ro" -v "$tmp/rec:/var/lib/cefc" -v "$tmp/res:/results" \
   "$image" /sbin/init > "$tmp/run.log" 2>&1 || { cat "$tmp/run.log"; fail "podman run --systemd=always $image /sbin/init"; }
cx() { pm exec "$id" "$@"; }
booted() {  # until systemd answers on its bus (not at once after a start) and has booted
  local state
  for _ in $(seq 120); do
    state=$(cx systemctl is-system-running 2>&1 || true)
    case $state in initializing | starting | *"Failed to connect to bus"*) sleep 0.5 ;; *) break ;; esac
  done
  [ "$state" = running ] || { cx systemctl --failed --no-pager || true; fail "systemd as PID 1 is '$state', not running ($1)"; }
  [ "$(cx cat /proc/1/comm)" = systemd ] || fail "PID 1 is $(cx cat /proc/1/comm), not systemd"
}
booted "first boot"
units=(cefc-plant.service cefc-agent@1.service cefc-agent@2.service)
# 4. provision
playbook() {
  pm exec -e ANSIBLE_NOCOLOR=1 -e ANSIBLE_RETRY_FILES_ENABLED=0 -e ANSIBLE_LOCALHOST_WARNING=0 "$id" \
    ansible-playbook -i /inventory.yml "/ansible/$1" > "$tmp/$1.log" 2>&1 || { tail -40 "$tmp/$1.log"; fail "$1"; }
}
t_prov=$SECONDS
playbook provision.yml
t_prov=$((SECONDS - t_prov))
for u in "${units[@]}"; do
  [ "$(cx systemctl is-enabled "$u" || true)" = enabled ] || fail "$u not enabled by provision.yml"
  [ "$(cx systemctl is-active "$u" || true)" = inactive ] || fail "$u started by provision.yml (it only enables)"
done
# 5. reboot
pm restart -t 30 "$id" > /dev/null || fail "podman restart $id"
booted "after the reboot"
boot=$(cx systemd-analyze 2>&1 | head -1 || true)
for u in "${units[@]}"; do
  [ "$(cx systemctl is-active "$u" || true)" = active ] || fail "$u is not active after the reboot"
done
prop() { cx systemctl show -p "$2" --value "$1"; }
# 6. agent 1 killed, once it has recorded a second of rows
rows1() { wc -l < "$tmp/rec/agent-1/robot_1.csv" 2> /dev/null || echo 0; }
for _ in $(seq 60); do [ "$(rows1)" -gt 50 ] && break; sleep 0.5; done
[ "$(rows1)" -gt 50 ] || fail "agent 1 recorded no rows in 30 s"
pid=$(prop cefc-agent@1.service MainPID)
[ "$pid" -gt 1 ] || fail "no main pid for cefc-agent@1 ($pid)"
t_kill=$SECONDS
cx sh -c 'kill -KILL "$0"' "$pid" || fail "kill -KILL $pid (cefc-agent@1) in the container"
for _ in $(seq 80); do
  st=$(cx systemctl show -p NRestarts -p MainPID -p ActiveState cefc-agent@1.service | sort | tr '\n' ' ')
  new=$(echo "$st" | sed -n 's/.*MainPID=\([0-9]*\).*/\1/p')
  [[ $st == "ActiveState=active MainPID=$new NRestarts=1 " && $new != "$pid" && $new != 0 ]] && break
  sleep 0.25
done
[[ $st == "ActiveState=active MainPID=$new NRestarts=1 " && $new != "$pid" && $new != 0 ]] \
  || fail "cefc-agent@1 not restarted after SIGKILL of main pid $pid in 20 s: $st"
t_restart=$((SECONDS - t_kill))
# 7. the boot's run ends by itself
for _ in $(seq $((2 * duration + 60))); do
  busy=0
  for u in "${units[@]}"; do [ "$(prop "$u" ActiveState)" = inactive ] || busy=1; done
  [ $busy = 0 ] && break
  sleep 0.5
done
want_restarts=(0 1 0)
for k in 0 1 2; do
  u=${units[$k]}
  got=$(cx systemctl show -p ActiveState -p Result -p ExecMainStatus -p NRestarts "$u" | sort | tr '\n' ' ')
  [ "$got" = "ActiveState=inactive ExecMainStatus=0 NRestarts=${want_restarts[$k]} Result=success " ] \
    || fail "$u at the end: $got (want inactive, success, exit 0, NRestarts ${want_restarts[$k]})"
done
for f in plant/plant.json plant/robot_0.csv agent-1/agent_1.json agent-1/robot_1.csv agent-2/agent_2.json agent-2/robot_2.csv; do
  [ -s "$tmp/rec/$f" ] || fail "no record $f after the boot's run"
done
# the killed incarnation's rows are kept (io/incarnations.hpp), not overwritten by the restart
run1=$(wc -l < "$tmp/rec/agent-1/robot_1.run1.csv" 2> /dev/null || echo 0)
[ "$run1" -gt 50 ] || fail "agent 1's rows from before the kill are gone (robot_1.run1.csv: $run1 lines)"
formed() {  # formed SUMMARY WHAT: the formation completed, final errors within bounds
  /usr/bin/python3 - "$1" "$2" <<'EOF' || fail "$2: the run's summary"
import json, sys
s = json.load(open(sys.argv[1]))
fe = s.get("final_error") or []
print(f"{sys.argv[2]}: converged {s.get('converged')}, formation at {s.get('formation_time_s')} s, final errors {fe}")
ok = s.get("formation_time_s") is not None and s.get("finite") and len(fe) == 2 and fe[0] < 0.1 and fe[1] < 0.05
sys.exit(0 if ok else 1)
EOF
}
"$build/tools/cefc" collect "$tmp/boot" --records "$tmp/rec" --scenario "$repo/scenarios/paper.yaml" \
  --set "time.duration=$duration" --no-figures --quiet || fail "cefc collect of the boot's records (exit $?)"
formed "$tmp/boot/summary.json" "the boot's run"
/usr/bin/python3 - "$tmp/boot" <<'EOF' || fail "the boot's run: robot 1's rows of both incarnations, one restart counted"
import csv, json, sys
d = sys.argv[1]
t1 = [float(r["t"]) for r in csv.DictReader(open(d + "/trajectory.csv")) if r["robot"] == "1"]
restarts = json.load(open(d + "/summary.json"))["events"]["processes"]["agent_1"].get("agent_restarts")
print(f"the boot's run: robot 1's rows {len(t1)}, from t = {t1[0]:.2f} to {t1[-1]:.2f} s; agent_restarts {restarts}")
sys.exit(0 if t1 and t1[0] < 1.0 and restarts == 1 else 1)
EOF
# 8. one experiment by the playbook
t_exp=$SECONDS
playbook run-experiment.yml
t_exp=$((SECONDS - t_exp))
for f in summary.json report.md trajectory.csv hosts/box/plant.json hosts/box/agent_1.json hosts/box/agent_2.json; do
  [ -s "$tmp/res/$f" ] || { ls -R "$tmp/res"; fail "run-experiment.yml's results: no $f"; }
done
formed "$tmp/res/summary.json" "run-experiment.yml"
for task in "the agents have ended (systemd)" "every unit ended with exit 0 (systemd"; do
  grep -F -A1 "TASK [$task" "$tmp/run-experiment.yml.log" | grep -q '^ok: \[box\]' \
    || fail "run-experiment.yml did not run its task '$task' on the systemd host"
done
for u in "${units[@]}"; do
  [ "$(prop "$u" Result) $(prop "$u" ExecMainStatus)" = "success 0" ] || fail "$u after run-experiment.yml: $(prop "$u" Result) $(prop "$u" ExecMainStatus)"
done
# 9. shutdown
t_stop=$SECONDS
pm stop -t 30 "$id" > /dev/null || fail "podman stop $id"
[ "$(pm inspect -f '{{.State.ExitCode}}' "$id")" = 0 ] || fail "systemd exited $(pm inspect -f '{{.State.ExitCode}}' "$id") at podman stop"
t_stop=$((SECONDS - t_stop))
echo "OK: systemd 252 as PID 1 in a podman container ($boot); provision.yml installed the package" \
     "and enabled the units ($t_prov s); after a reboot plant and agents 1, 2 started at boot; agent 1" \
     "killed (SIGKILL) and seen restarted by systemd $t_restart s later (NRestarts=1, RestartSec=2);" \
     "every unit exit 0 at the end of the ${duration} s run; run-experiment.yml ran a second one ($t_exp s," \
     "results directory); shutdown $t_stop s; image $t_image s, total $((SECONDS - t0)) s"
