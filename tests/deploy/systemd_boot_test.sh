#!/usr/bin/env bash
# deploy/systemd booted for real: a podman container with systemd as PID 1.
#   systemd_boot_test.sh BUILD_DIR [DURATION_S]
# 1. `cpack -G DEB` of BUILD_DIR (as `make package`);
# 2. an image: the local mmdebstrap base (deploy/container/base-image.sh) + Debian's
#    systemd + the cefc package by `apt-get install ./cefc_*.deb` (network only for that
#    step, to Debian's archive); /etc/cefc as provision.yml writes it for one host (the
#    scenario, a loopback Cyclone config from the package's cefc-dds-config, plant.env,
#    agent-1.env, agent-2.env: realtime, DURATION_S); cefc-plant, cefc-agent@1 and @2
#    enabled, not started;
# 3. the container boots /sbin/init with --systemd=always and --network none (its own
#    loopback only), /var/lib/cefc a directory of this test: the system reaches
#    "running", the three units are active (started at boot, by nothing but systemd);
# 4. agent 1's main pid (from systemd, inside the container) is killed with SIGKILL:
#    systemd restarts it (NRestarts=1, a new main pid, active again) and it rejoins;
# 5. the run ends by itself: every unit inactive with Result=success and exit status 0,
#    NRestarts 0 for the plant and agent 2; the records (plant.json, agent_<i>.json,
#    robot_<i>.csv) on the host; the host's `cefc collect` of them: the formation
#    completed, follower within 5 cm and leader within 0.1 m at the end.
# Skips (77) only where podman cannot run a container. Exit 1 naming what failed, with
# the units' journal. Everything made here (container, image: by this test's names) is
# removed on exit. Takes about DURATION_S + 40 s (image ~15 s, boot < 1 s).
set -euo pipefail
build=$(cd "$1" && pwd)
duration=${2:-25}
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
ls "$tmp"/pkg/cefc_*.deb > /dev/null 2>&1 || fail "no cefc_*.deb in $tmp/pkg"
base=$("$repo/deploy/container/base-image.sh")
pm run --name "$id" --network host "${cefc_ulimits[@]}" -v "$tmp/pkg:/pkg:ro" \
   -v "$repo/scenarios/paper.yaml:/paper.yaml:ro" -e DURATION="$duration" "$base" sh -c '
    set -e
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    cd /pkg && apt-get install -y -qq --no-install-recommends systemd systemd-sysv ./cefc_*.deb > /tmp/apt.log
    install -d /etc/cefc && cp /paper.yaml /etc/cefc/scenario.yaml
    cefc-dds-config --domain 7 --participants 3 --output /etc/cefc/dds.xml
    for p in plant agent-1 agent-2; do
      printf "SCENARIO=/etc/cefc/scenario.yaml\nDOMAIN=7\nDDS_CONFIG=/etc/cefc/dds.xml\nOUT=/var/lib/cefc/%s\nMODE=realtime\nEXTRA_ARGS=--set time.duration=%s\n" \
             "$p" "$DURATION" > /etc/cefc/$p.env
    done
    systemctl enable cefc-plant.service cefc-agent@1.service cefc-agent@2.service' \
  > "$tmp/image.log" 2>&1 || { tail -20 "$tmp/image.log"; fail "the image (systemd + apt-get install ./cefc_*.deb)"; }
pm commit -q "$id" "$image" > /dev/null
pm rm -f "$id" > /dev/null
t_image=$((SECONDS - t0))

# 3. boot
mkdir -p "$tmp/rec"
pm run -d --name "$id" --network none "${cefc_ulimits[@]}" --systemd=always \
   -v "$tmp/rec:/var/lib/cefc" "$image" /sbin/init > "$tmp/run.log" 2>&1 \
  || { cat "$tmp/run.log"; fail "podman run --systemd=always $image /sbin/init"; }
cx() { pm exec "$id" "$@"; }
# Until systemd answers on its bus (not at once after `podman run -d`) and has booted.
for _ in $(seq 120); do
  state=$(cx systemctl is-system-running 2>&1 || true)
  case $state in initializing | starting | *"Failed to connect to bus"*) sleep 0.5 ;; *) break ;; esac
done
[ "$state" = running ] || { cx systemctl --failed --no-pager || true; fail "systemd as PID 1 is '$state', not running"; }
[ "$(cx cat /proc/1/comm)" = systemd ] || fail "PID 1 is $(cx cat /proc/1/comm), not systemd"
boot=$(cx systemd-analyze 2>&1 | head -1 || true)
units=(cefc-plant.service cefc-agent@1.service cefc-agent@2.service)
for u in "${units[@]}"; do
  [ "$(cx systemctl is-active "$u" || true)" = active ] || fail "$u is not active after boot"
done
prop() { cx systemctl show -p "$2" --value "$1"; }
# 4. agent 1 killed, once it has recorded a second of rows
for _ in $(seq 60); do
  [ "$(wc -l < "$tmp/rec/agent-1/robot_1.csv" 2> /dev/null || echo 0)" -gt 50 ] && break
  sleep 0.5
done
[ "$(wc -l < "$tmp/rec/agent-1/robot_1.csv" 2> /dev/null || echo 0)" -gt 50 ] || fail "agent 1 recorded no rows in 30 s"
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
# 5. the run ends by itself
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
# systemd shuts down cleanly (podman stop sends it SIGRTMIN+3).
t_stop=$SECONDS
pm stop -t 30 "$id" > /dev/null || fail "podman stop $id"
[ "$(pm inspect -f '{{.State.ExitCode}}' "$id")" = 0 ] || fail "systemd exited $(pm inspect -f '{{.State.ExitCode}}' "$id") at podman stop"
t_stop=$((SECONDS - t_stop))
for f in plant/plant.json plant/robot_0.csv agent-1/agent_1.json agent-1/robot_1.csv agent-2/agent_2.json agent-2/robot_2.csv; do
  [ -s "$tmp/rec/$f" ] || fail "no record $f"
done
"$build/tools/cefc" collect "$tmp/res" --records "$tmp/rec" --scenario "$repo/scenarios/paper.yaml" \
  --set "time.duration=$duration" --no-figures --quiet || fail "cefc collect of the container's records (exit $?)"
/usr/bin/python3 - "$tmp/res/summary.json" <<'EOF' || fail "the run's summary"
import json, sys
s = json.load(open(sys.argv[1]))
fe = s.get("final_error") or []
print(f"summary.json: converged {s.get('converged')}, formation at {s.get('formation_time_s')} s, final errors {fe}")
ok = s.get("formation_time_s") is not None and s.get("finite") and len(fe) == 2 and fe[0] < 0.1 and fe[1] < 0.05
sys.exit(0 if ok else 1)
EOF
echo "OK: systemd 252 as PID 1 in a podman container ($boot); plant and agents 1, 2 started at boot;" \
     "agent 1 killed (SIGKILL) and seen restarted by systemd $t_restart s later (NRestarts=1, RestartSec=2);" \
     "every unit exit 0 at the end of the ${duration} s run; records collected; shutdown $t_stop s; image $t_image s, total $((SECONDS - t0)) s"
