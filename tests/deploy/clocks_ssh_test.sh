#!/usr/bin/env bash
# Hosts whose clocks differ: a realtime run of the paper scenario over three ssh hosts
# of the rig (tests/rig/ssh_rig.sh; plant on h0, robot 1 on h1, robot 2 on h2) with
# agent 1's clocks 0.8 s ahead and agent 2's 0.8 s behind (libfaketime preloaded by a
# wrapper, so the recorded pid is the agent's own); the paper's baseline case under
# SCHED_FIFO (launch_ssh_test.sh says why). libfaketime moves CLOCK_REALTIME by the
# offset and serves the faked wall time as CLOCK_MONOTONIC too: each agent has another
# machine's clocks, wall and monotonic (another epoch, ~1.8e9 s against the plant's
# boot time). (With DONT_FAKE_MONOTONIC=1, to move the wall clock only, libfaketime
# 0.9.10 returns every absolute clock_nanosleep on CLOCK_MONOTONIC at once, so the
# loop would run at the pose rate: not a test of the real loop.)
#   clocks_ssh_test.sh BUILD_DIR [DURATION_S]
# Every process exits 0; the offsets took (each wrapper reads its clocks); each agent
# stepped at its 50 Hz; the formation converges; no agent counts a fallback beyond the
# start-up's one period (hold/tail periods, stale events), plant silence or a DDS
# writer loss; the neighbours' ages are under a second; the rows' times lie on the
# plant's time line; and the one-way latency statistics (pose age at use, command
# one-way) count clock mismatches instead of reporting a latency of decades.
# Root only, else skipped (77).
set -euo pipefail
build=$(cd "$1" && pwd)
duration=${2:-30}
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/tests/rig/ssh_rig.sh"
rig_require
fail() { echo "FAIL: $*"; exit 1; }
lib=/usr/lib/x86_64-linux-gnu/faketime/libfaketimeMT.so.1
[ -r "$lib" ] || { echo "SKIP: $lib missing (faketime, deploy/install-deps.sh)"; exit 77; }
tmp=$(mktemp -d)
trap 'rig_down; rm -rf "$tmp"' EXIT
rig_up h0 h1 h2
bin="$RIG_DIR/bin"
mkdir -p "$bin/real"
for f in tools/cefc plant/cefc-plant tools/cefc-dds-config; do install -m 0755 "$build/$f" "$bin/"; done
install -m 0755 "$build/agent_dds/cefc-agent" "$bin/real/"
# The wrapper: the host's offset by its hostname; exec keeps the pid the launcher records.
cat > "$bin/cefc-agent" <<EOF
#!/bin/sh
case "\$(hostname)" in h1) off=+0.8 ;; h2) off=-0.8 ;; *) off=+0 ;; esac
LD_PRELOAD=$lib FAKETIME="\$off" /usr/bin/python3 -c 'import time; print(time.time(), time.monotonic())' > clock.txt
date +%s.%N >> clock.txt
exec env LD_PRELOAD=$lib FAKETIME="\$off" $bin/real/cefc-agent "\$@"
EOF
chmod 0755 "$bin/cefc-agent"
cat > "$tmp/inventory.txt" <<INV
h0 ${RIG_ADDR[h0]} plant
h1 ${RIG_ADDR[h1]} 1
h2 ${RIG_ADDR[h2]} 2
INV
rc=0
rig_op "$repo/deploy/hosts/launch.sh" --ssh-opt -F --ssh-opt "$RIG_SSH_CONFIG" --bin-dir "$bin" \
  --cefc-bin "$build/tools/cefc" --domain 8 --out "$tmp/run" --mode realtime \
  --set time.duration="$duration" --set realtime.priority=20 --set law.name=baseline "$tmp/inventory.txt" "$repo/scenarios/paper.yaml" 2> "$tmp/launch.err" || rc=$?
cat "$tmp/launch.err"
[ "$rc" -eq 0 ] || { echo "FAIL: launch.sh exited $rc"; tail -n 20 "$tmp"/run/hosts/*/logs/*.log; exit 1; }
# The offsets took: each agent's wrapper saw its clocks moved as asked.
for h in h1 h2; do rig_ssh "$h" 'cat /tmp/cefc-*/clock.txt' > "$tmp/clock-$h.txt"; done
/usr/bin/python3 - "$tmp" "$duration" <<'EOF'
import json, math, sys, csv
tmp, duration = sys.argv[1], float(sys.argv[2])
bad = []
for h, want in (("h1", 0.8), ("h2", -0.8)):
    first, real = open(f"{tmp}/clock-{h}.txt").read().split("\n")[:2]
    faked, mono = first.split()
    off = float(faked) - float(real)
    # faked was read before real: the real offset is at least want, give 0.5 s for the reads.
    if not (want - 0.5 < off < want + 0.1):
        bad.append(f"{h}: realtime offset {off:.3f} s, wanted {want}")
    if float(mono) < 1e9:
        bad.append(f"{h}: monotonic clock {mono} not moved")
for i, h in ((1, "h1"), (2, "h2")):
    a = json.load(open(f"{tmp}/run/hosts/{h}/agent_{i}.json"))
    ev = a["events"]
    if abs(a["steps"] - 50 * duration) > duration:  # 2 %: its grid, not the pose rate
        bad.append(f"agent {i}: {a['steps']} steps in {duration} s at 50 Hz")
    # At most the start-up's one period: a neighbour's first state goes out after its
    # first step (without offsets the same: one agent or the other counts it).
    if a["hold_periods"] + a["tail_periods"] > 1:
        bad.append(f"agent {i}: hold_periods {a['hold_periods']}, tail_periods {a['tail_periods']} (fallback)")
    for k in ("plant_silent", "writer_losses", "writer_restarts"):
        if ev[k] != 0:
            bad.append(f"agent {i}: events.{k} = {ev[k]}")
    for nb in a["neighbours"]:
        if nb["stale_events"] > 1:
            bad.append(f"agent {i}: neighbour {nb['robot']} stale_events {nb['stale_events']}")
        if not 0 <= nb["max_age_ms"] < 1000:
            bad.append(f"agent {i}: neighbour {nb['robot']} max_age_ms {nb['max_age_ms']}")
    age = a["pose_age_at_use"]
    print(f"agent {i}: pose_age_at_use samples {age.get('samples')}, p50 {age.get('p50_us')} us, "
          f"clock mismatches {age['clock_mismatch_samples']}; neighbour ages "
          + ", ".join(f"{nb['robot']}: {nb['max_age_ms']:.1f} ms" for nb in a["neighbours"]))
    if age["clock_mismatch_samples"] < a["steps"] - 10:
        bad.append(f"agent {i}: another epoch's stamps counted as latencies")
    if age.get("max_us", 0) > 10e6:
        bad.append(f"agent {i}: pose age {age['max_us']} us")
p = json.load(open(f"{tmp}/run/hosts/h0/plant.json"))
ow = p["latency"]["command_one_way"]
print(f"plant: pose_to_command p50 {p['latency']['pose_to_command'].get('p50_us')} us; "
      f"command_one_way samples {ow.get('samples')}, clock mismatches {ow['clock_mismatch_samples']}")
if ow["clock_mismatch_samples"] == 0 or ow.get("samples", 0) != 0:
    bad.append("plant: another epoch's command stamps counted as latencies")
# Rows: times on the plant's time line (0 .. duration), the formation at the end.
last = {}
for r in csv.DictReader(open(f"{tmp}/run/trajectory.csv")):
    t = float(r["t"])
    if not -0.1 <= t <= duration + 1.0:
        bad.append(f"row of robot {r['robot']} at t = {t}")
        break
    last[int(r["robot"])] = r
# Each robot's own error e_i in its last row (as its agent computed it).
e1, e2 = (math.hypot(float(last[i]["ex"]), float(last[i]["ey"])) for i in (1, 2))
print(f"final |e1| = {e1:.4f} m, |e2| = {e2:.4f} m")
if not (e1 < 0.05 and e2 < 0.05):
    bad.append("not converged")
if bad:
    print("FAIL: " + "; ".join(bad))
    sys.exit(1)
EOF
echo "OK: agents with other machines' clocks (+0.8 s, -0.8 s, another monotonic epoch): exit 0, converged, no fallback"
