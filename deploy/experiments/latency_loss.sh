#!/usr/bin/env bash
# deploy/experiments/latency_loss.sh: a grid of latency x loss experiments with real
# processes and real packets. Per cell: cefc-netem (netem/router) puts robot i's process
# in namespace cefc<RUN>_r<i> behind a TUN and delays/drops every IP packet per the
# tc-netem spec "delay D loss L"; cefc-plant (robot 0) and the cefc-agent processes run
# there, realtime by default, each with a Cyclone config pinned to its TUN address
# (cefc-dds-config: no multicast, the other robots as peers). The sample-level model of
# the same spec (`cefc sim --set network.default=SPEC`, lockstep) is run beside it.
#
#   latency_loss.sh --build DIR [--out DIR] [--scenario FILE] [--delays "0 20 50"]
#                   [--losses "0 10"] [--duration S] [--mode realtime|lockstep]
#                   [--seed S] [--domain D] [--no-figure]
#
# Writes OUT/results.csv (one row per cell), OUT/latency_loss.png (formation error vs
# delay, one line per loss) and OUT/cells/d<D>_l<L>/ (every process's rows, counters,
# logs, the router's per-link counters). Needs root (namespaces, /dev/net/tun); all
# traffic stays inside the run's namespaces, which the router removes on exit.
# Columns: delay_ms, loss_pct, mode, ok, wall_s, rows, e_tail_rms_m, e_tail_max_m,
# iae_m_s (integral of the mean |e_i| over the run), sim_e_tail_rms_m (sample-level
# model), router_sent, router_dropped (packets over every directed link).
set -euo pipefail
prog=latency_loss.sh
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)
die() { echo "$prog: $*" >&2; exit 2; }
log() { echo "$prog: $*" >&2; }

build="" out=./latency-loss-$(date +%Y%m%d-%H%M%S) scenario="$repo/scenarios/paper.yaml"
delays="0 20 50" losses="0 10" duration=30 mode=realtime seed=1 domain=11 figure=1
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'; exit 0 ;;
    --build) build=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --scenario) scenario=$2; shift 2 ;;
    --delays) delays=$2; shift 2 ;;
    --losses) losses=$2; shift 2 ;;
    --duration) duration=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --no-figure) figure=0; shift ;;
    *) die "unknown argument $1 (see --help)" ;;
  esac
done
[ -n "$build" ] || die "--build DIR (the CMake build tree with cefc-agent, cefc-plant, cefc-netem, cefc)"
build=$(cd "$build" && pwd)
agent=$build/agent_dds/cefc-agent plant=$build/plant/cefc-plant netem=$build/netem/router/cefc-netem
cefc=$build/tools/cefc ddscfg=$build/tools/cefc-dds-config
for b in "$agent" "$plant" "$netem" "$cefc" "$ddscfg"; do [ -x "$b" ] || die "$b: not built"; done
[ "$(id -u)" -eq 0 ] || die "needs root (network namespaces and TUN devices)"
[ -r /dev/net/tun ] || die "no /dev/net/tun"
case "$mode" in realtime|lockstep) ;; *) die "--mode $mode (realtime | lockstep)" ;; esac
mkdir -p "$out/cells"
out=$(cd "$out" && pwd)
# Robot count from the scenario as the loader reads it.
"$cefc" sim "$scenario" --set time.duration=0.01 --out "$out/.probe" --no-figures -q
n=$(awk -F, 'NR > 1 { if ($2 > m) m = $2 } END { print m }' "$out/.probe/trajectory.csv")
rm -rf "$out/.probe"
[[ "$n" =~ ^[0-9]+$ && "$n" -ge 1 ]] || die "cannot read the robot count of $scenario"

router_pid="" pids=()
cleanup() {
  local p
  for p in "${pids[@]+"${pids[@]}"}"; do kill -TERM "$p" 2> /dev/null || true; done
  for p in "${pids[@]+"${pids[@]}"}"; do wait "$p" 2> /dev/null || true; done
  pids=()
  if [ -n "$router_pid" ]; then
    kill -TERM "$router_pid" 2> /dev/null || true
    wait "$router_pid" 2> /dev/null || true
    router_pid=""
  fi
  [ -z "${run:-}" ] || "$netem" down --run "$run" > /dev/null 2>&1 || true
}
trap 'cleanup' EXIT
trap 'log "interrupted"; exit 130' INT TERM

echo "delay_ms,loss_pct,mode,ok,wall_s,rows,e_tail_rms_m,e_tail_max_m,iae_m_s,sim_e_tail_rms_m,router_sent,router_dropped" \
  > "$out/results.csv"
for d in $delays; do
  for l in $losses; do
    cell="$out/cells/d${d}_l${l}"
    rm -rf "$cell"; mkdir -p "$cell/logs" "$cell/ready" "$cell/dds"
    spec="delay ${d}ms loss ${l}%"
    run="l$(od -An -N2 -tx1 /dev/urandom | tr -d ' \n')"
    log "cell delay $d ms, loss $l %: run $run, $((n + 1)) processes, $mode, $duration s"
    "$netem" up --robots $((n + 1)) --run "$run" --default "$spec" --seed "$seed" \
      --counters "$cell/router.json" > "$cell/logs/router.log" 2>&1 &
    router_pid=$!
    # Routing once every namespace has its address (the router's state file says so).
    for _ in $(seq 100); do
      grep -q '"routing"' "/run/cefc-netem/$run.json" 2> /dev/null && break
      kill -0 "$router_pid" 2> /dev/null || die "cefc-netem exited (see $cell/logs/router.log)"
      sleep 0.1
    done
    grep -q '"routing"' "/run/cefc-netem/$run.json" || die "cefc-netem not routing after 10 s"
    mapfile -t addr < <("$netem" layout --robots $((n + 1)) --run "$run" | awk 'NR > 1 { print $4 }')
    for ((i = 0; i <= n; i++)); do
      peers=()
      for ((j = 0; j <= n; j++)); do [ "$j" -eq "$i" ] || peers+=(--peer "${addr[j]}"); done
      "$ddscfg" --domain "$domain" --participants 1 --interface "${addr[i]}" "${peers[@]}" \
        --output "$cell/dds/r$i.xml"
    done
    common=(--scenario "$scenario" --out "$cell" --mode "$mode" --domain "$domain"
            --ready-dir "$cell/ready" --set time.duration="$duration")
    t0=$(date +%s.%N)
    ip netns exec "cefc${run}_r0" "$plant" "${common[@]}" --dds-config "$cell/dds/r0.xml" \
      --robots all --start-timeout-ms 60000 --command-timeout-ms 30000 > "$cell/logs/plant.log" 2>&1 &
    plant_pid=$!
    pids=("$plant_pid")
    for ((i = 1; i <= n; i++)); do
      ip netns exec "cefc${run}_r$i" "$agent" "${common[@]}" --dds-config "$cell/dds/r$i.xml" \
        --id "$i" > "$cell/logs/agent_$i.log" 2>&1 &
      pids+=($!)
    done
    ok=1
    wait "$plant_pid" || { ok=0; log "plant exited $? (see $cell/logs/plant.log)"; }
    for ((i = 1; i <= n; i++)); do
      p=${pids[i]}
      for _ in $(seq 100); do kill -0 "$p" 2> /dev/null || break; sleep 0.1; done
      kill -TERM "$p" 2> /dev/null || true
      wait "$p" || { ok=0; log "agent $i exited with an error (see $cell/logs/agent_$i.log)"; }
    done
    pids=()
    t1=$(date +%s.%N)
    kill -TERM "$router_pid"; wait "$router_pid" || true; router_pid=""
    "$cefc" sim "$scenario" --set time.duration="$duration" --set network.default="$spec" \
      --set seed="$seed" --out "$cell/sim" --no-figures -q || log "cefc sim with \"$spec\" failed"
    /usr/bin/python3 - "$cell" "$n" "$duration" "$d" "$l" "$mode" "$ok" "$t0" "$t1" >> "$out/results.csv" <<'PY'
import csv, json, math, os, sys
cell, n, dur = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
d, l, mode, ok, t0, t1 = sys.argv[4], sys.argv[5], sys.argv[6], sys.argv[7], float(sys.argv[8]), float(sys.argv[9])
def errors(files):
    # per robot: list of (t, |e|); robots 1..n
    per = {}
    for f in files:
        if not os.path.exists(f):
            continue
        for r in csv.DictReader(open(f)):
            i = int(r["robot"])
            if i >= 1:
                per.setdefault(i, []).append((float(r["t"]), math.hypot(float(r["ex"]), float(r["ey"]))))
    return per
def stats(per):
    if len(per) < n:
        return "", "", "", 0
    tail = [e for rows in per.values() for (t, e) in rows if t >= 0.75 * dur]
    rms = math.sqrt(sum(e * e for e in tail) / len(tail)) if tail else float("nan")
    mx = max(tail) if tail else float("nan")
    iae = 0.0
    for rows in per.values():
        for (ta, ea), (tb, _) in zip(rows, rows[1:]):
            iae += ea * (tb - ta) / n
    return f"{rms:.6g}", f"{mx:.6g}", f"{iae:.6g}", sum(len(r) for r in per.values())
rms, mx, iae, rows = stats(errors([f"{cell}/robot_{i}.csv" for i in range(1, n + 1)]))
srms = stats(errors([f"{cell}/sim/trajectory.csv"]))[0]
sent = dropped = ""
try:
    links = json.load(open(f"{cell}/router.json")).get("links", {})
    vals = links.values() if isinstance(links, dict) else links
    sent = sum(v.get("sent", 0) for v in vals)
    vals = links.values() if isinstance(links, dict) else links
    dropped = sum(v.get("dropped", 0) for v in vals)
except Exception:
    pass
print(f"{d},{l},{mode},{ok},{t1 - t0:.2f},{rows},{rms},{mx},{iae},{srms},{sent},{dropped}")
PY
    tail -1 "$out/results.csv" >&2
  done
done
run=""
if [ "$figure" -eq 1 ]; then
  /usr/bin/python3 - "$out" <<'PY' || log "figure not made (matplotlib?)"
import csv, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
out = sys.argv[1]
rows = [r for r in csv.DictReader(open(f"{out}/results.csv")) if r["e_tail_rms_m"]]
fig, ax = plt.subplots(figsize=(6, 4))
for loss in sorted({float(r["loss_pct"]) for r in rows}):
    rs = sorted((r for r in rows if float(r["loss_pct"]) == loss), key=lambda r: float(r["delay_ms"]))
    x = [float(r["delay_ms"]) for r in rs]
    line, = ax.plot(x, [float(r["e_tail_rms_m"]) for r in rs], "o-", label=f"loss {loss:g} % (packets)")
    s = [(float(r["delay_ms"]), float(r["sim_e_tail_rms_m"])) for r in rs if r["sim_e_tail_rms_m"]]
    if s:
        ax.plot(*zip(*s), "x--", color=line.get_color(), label=f"loss {loss:g} % (sample model)")
ax.set_xlabel("one-way delay per link [ms]")
ax.set_ylabel("RMS |e_i|, last quarter of the run [m]")
ax.set_title("cefc: formation error under delay and loss")
ax.grid(True, alpha=0.3)
ax.legend(fontsize=8)
fig.tight_layout()
fig.savefig(f"{out}/latency_loss.png", dpi=120)
print(f"{out}/latency_loss.png")
PY
fi
log "results: $out/results.csv"
