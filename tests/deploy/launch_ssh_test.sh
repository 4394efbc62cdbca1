#!/usr/bin/env bash
# deploy/hosts/launch.sh over real ssh: three hosts of the ssh rig (tests/rig/ssh_rig.sh:
# each its own sshd, host key, hostname and /tmp), the plant on h0, robot 1 on h1, robot
# 2 on h2, the launcher on the operator (a namespace of its own), the programs installed
# in one bin directory the hosts share (outside their private /tmp).
#   launch_ssh_test.sh BUILD_DIR realtime|lockstep|secure [DURATION_S]
# realtime: every process exits 0, the formation held over the last 2 s (robot 2 within the
#           5 cm threshold, robot 1 within it plus the coupled law's delay bias q v tau),
#           the operator holds the results.
# lockstep: the merged rows equal `cefc sim`'s trajectory.csv bit for bit.
# secure:   lockstep with --keystore (cefc keys): each host holds only its own enclaves,
#           and the rows still equal `cefc sim`'s.
# Every case: the pre-checks pass over ssh; a host whose programs are missing and a host
# that does not answer are refused before anything starts (exit 2, naming the host).
# Root only, else skipped (77).
set -euo pipefail
build=$(cd "$1" && pwd)
mode=$2
duration=${3:-}
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/tests/rig/ssh_rig.sh"
rig_require
fail() { echo "FAIL: $*"; exit 1; }
case "$mode" in
  realtime) duration=${duration:-30} ;;
  lockstep|secure) duration=${duration:-80} ;;
  *) echo "usage: $0 BUILD_DIR realtime|lockstep|secure [DURATION_S]"; exit 2 ;;
esac
tmp=$(mktemp -d)
trap 'rig_down; rm -rf "$tmp"' EXIT
rig_up h0 h1 h2
bin="$RIG_DIR/bin"
mkdir -p "$bin"
for f in tools/cefc agent_dds/cefc-agent plant/cefc-plant tools/cefc-dds-config; do
  install -m 0755 "$build/$f" "$bin/"
done
cat > "$tmp/inventory.txt" <<INV
# host  address          robots
h0      ${RIG_ADDR[h0]}  plant
h1      ${RIG_ADDR[h1]}  1
h2      ${RIG_ADDR[h2]}  2
INV
launch() {  # launch OUT [ARGS...]: the launcher on the operator, ssh through the rig's config
  local o=$1; shift
  rig_op "$repo/deploy/hosts/launch.sh" --ssh-opt -F --ssh-opt "$RIG_SSH_CONFIG" --bin-dir "$bin" \
    --cefc-bin "$build/tools/cefc" --domain 7 --out "$o" --set time.duration="$duration" "$@"
}
extra=(--mode "${mode/secure/lockstep}")
# Realtime on a machine other tests load: SCHED_FIFO, as a realtime deployment runs.
[ "$mode" != realtime ] || extra+=(--set realtime.priority=20)
if [ "$mode" = secure ]; then
  "$build/tools/cefc" keys all "$tmp/keys" 2 > /dev/null
  extra+=(--keystore "$tmp/keys")
fi
rc=0
t0=$(date +%s.%N)
launch "$tmp/run" "${extra[@]}" "$tmp/inventory.txt" "$repo/scenarios/paper.yaml" 2> "$tmp/launch.err" || rc=$?
t1=$(date +%s.%N)
cat "$tmp/launch.err"
[ "$rc" -eq 0 ] || { echo "FAIL: launch.sh exited $rc"; tail -n 20 "$tmp"/run/hosts/*/logs/*.log; exit 1; }
grep -q "pre-checks: scenario valid (n = 2), 3 hosts answer" "$tmp/launch.err" || fail "no pre-check line"
cat "$tmp/run/exit_codes.csv"
[ "$(grep -c ',0$' "$tmp/run/exit_codes.csv")" -eq 3 ] || fail "not every process exited 0"
# Each process ran on its host (the host's own hostname in its log's directory).
for h in h0 h1 h2; do
  rig_ssh "$h" 'ls -d /tmp/cefc-*' > /dev/null || fail "$h: no run directory in its /tmp"
done
case "$mode" in
  realtime)
    [ -s "$tmp/run/trajectory.csv" ] || fail "no trajectory.csv"
    a1=$(find "$tmp/run/hosts" -name agent_1.json | head -1)
    [ -s "$a1" ] || fail "no agent_1.json among the collected records"
    /usr/bin/python3 - "$tmp/run/trajectory.csv" "$a1" <<'EOF' || fail "the realtime formation did not hold"
import csv, json, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
agent1 = json.load(open(sys.argv[2]))
err = {1: [], 2: []}
for r in rows:
    i = int(r["robot"])
    if i in err:
        err[i].append((float(r["t"]), math.hypot(float(r["ex"]), float(r["ey"]))))
# The coupled law in realtime: robot 1 couples e_1 with e_2 as it computes it from robot
# 2's state, which is tau old when used (a control period and the transport). Robot 2
# moving at the reference's 0.3 m/s, that e_2 is off by v tau and E_1 = e_1 - q e_2 -> 0
# holds e_1 at q v tau: the paper's Assumption 1 made a number (q = 5, tau = 22 ms on
# loopback at 50 Hz: 3.3 cm measured). The bound: the scenario's 5 cm threshold plus
# q v tau_max, tau_max the largest age of robot 2's state robot 1 reported. Robot 2 has
# no follower: within 5 cm. Over the last 2 s: the median below the bound, none above
# 25 cm (a robot the watchdog stopped, or a run that never formed, fails both).
q, v = 5.0, 0.3
tau = max(nb["max_age_ms"] for nb in agent1["neighbours"] if nb["robot"] == 2) / 1000
bound = {1: 0.05 + q * v * tau, 2: 0.05}
ok = True
for i, s in err.items():
    t_end = s[-1][0]
    tail = sorted(e for t, e in s if t >= t_end - 2.0)
    med, worst = tail[len(tail) // 2], tail[-1]
    print(f"realtime over ssh: robot {i}: {len(s)} rows, last 2 s: median |e| {med:.4f} m "
          f"(bound {bound[i]:.4f} m), max {worst:.4f} m, last row {s[-1][1]:.4f} m"
          + (f"; robot 2's state at most {tau * 1000:.1f} ms old" if i == 1 else ""))
    ok = ok and med < bound[i] and worst < 0.25
sys.exit(0 if ok else 1)
EOF
    ;;
  lockstep|secure)
    "$build/tools/cefc" sim "$repo/scenarios/paper.yaml" --set time.duration="$duration" \
      --out "$tmp/sim" --no-figures > /dev/null
    /usr/bin/python3 "$repo/tests/deploy/same_rows.py" "$tmp/run/trajectory.csv" "$tmp/sim/trajectory.csv" \
      "$t0" "$t1" 3 distributed OK "3 ssh hosts, "
    ;;
esac
if [ "$mode" = secure ]; then
  for h in h0 h1 h2; do
    case "$h" in h0) want=plant ;; h1) want=robot_1 ;; h2) want=robot_2 ;; esac
    got=$(rig_ssh "$h" 'ls /tmp/cefc-*/keys/enclaves' | tr '\n' ' ')
    [ "$got" = "$want " ] || fail "$h holds enclaves '$got', expected only $want"
    ! rig_ssh "$h" 'ls /tmp/cefc-*/keys/private' > /dev/null 2>&1 || fail "$h holds the CA's private keys"
    # Its process ran on a config whose six security files are the host's own copies.
    [ "$(rig_ssh "$h" "grep -c '>file:/tmp/cefc-[0-9a-f]*/keys/enclaves/$want/' /tmp/cefc-*/dds-$want.xml")" -eq 6 ] \
      || fail "$h: dds-$want.xml does not name the host's enclave files"
  done
  echo "secure: each host holds only its own enclave"
fi
# Pre-checks refuse before anything starts: a host without the programs, a silent host.
printf 'h0 %s plant\nh1 %s 1\nh2 %s 2\n' "${RIG_ADDR[h0]}" "${RIG_ADDR[h1]}" "${RIG_ADDR[h2]}" > "$tmp/inv2.txt"
rc=0
rig_op "$repo/deploy/hosts/launch.sh" --ssh-opt -F --ssh-opt "$RIG_SSH_CONFIG" --bin-dir /nonexistent \
  --cefc-bin "$build/tools/cefc" --dds-config-bin "$build/tools/cefc-dds-config" --out "$tmp/bad1" \
  "$tmp/inv2.txt" "$repo/scenarios/paper.yaml" > "$tmp/bad1.err" 2>&1 || rc=$?
[ "$rc" -eq 2 ] && grep -q "host h1: /nonexistent/cefc-agent: not found" "$tmp/bad1.err" \
  && grep -q "host h0: /nonexistent/cefc-plant: not found" "$tmp/bad1.err" \
  || { cat "$tmp/bad1.err"; fail "missing programs not refused (exit $rc)"; }
printf 'h0 %s plant\nh1 %s 1\nh9 %s 2 root@%s.99\n' "${RIG_ADDR[h0]}" "${RIG_ADDR[h1]}" "$RIG_NET.99" "$RIG_NET" > "$tmp/inv3.txt"
rc=0
launch "$tmp/bad2" --ssh-opt -o --ssh-opt ConnectTimeout=2 "$tmp/inv3.txt" "$repo/scenarios/paper.yaml" > "$tmp/bad2.err" 2>&1 || rc=$?
[ "$rc" -eq 2 ] && grep -q "host h9: does not answer over ssh (root@$RIG_NET.99)" "$tmp/bad2.err" \
  || { cat "$tmp/bad2.err"; fail "a silent host not refused (exit $rc)"; }
! grep -q "exec cefc-\|ready" "$tmp/bad2.err" || fail "something started although a pre-check failed"
echo "OK: $mode over 3 ssh hosts; a host without the programs and a silent host refused before anything started"
