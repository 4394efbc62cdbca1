#!/usr/bin/env bash
# deploy/experiments/latency_loss.sh, one small cell (delay 20 ms, loss 10 %, 4 s
# realtime): the plant and both agents exit 0 behind the packet router, the router
# dropped some of the packets it saw, results.csv has the row with finite errors, the
# figure is written and no namespace of the run is left. Root and /dev/net/tun only.
#   latency_loss_smoke_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
repo=$(cd "$(dirname "$0")/../.." && pwd)
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root"; exit 77; }
[ -c /dev/net/tun ] || { echo "SKIP: no /dev/net/tun"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
before=$(ip netns list | awk '{print $1}' | grep -c '^cefcl' || true)
"$repo/deploy/experiments/latency_loss.sh" --build "$build" --out "$tmp/ll" --delays 20 \
  --losses 10 --duration 4 --domain 13
after=$(ip netns list | awk '{print $1}' | grep -c '^cefcl' || true)
[ "$after" -le "$before" ] || { echo "FAIL: namespaces left: $(ip netns list | grep '^cefcl')"; exit 1; }
cat "$tmp/ll/results.csv"
[ -s "$tmp/ll/latency_loss.png" ] || { echo "FAIL: no figure"; exit 1; }
/usr/bin/python3 - "$tmp/ll/results.csv" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 1, rows
r = rows[0]
assert r["ok"] == "1", r
assert int(r["rows"]) > 0, r
e = float(r["e_tail_rms_m"])
assert math.isfinite(e), r
sent, dropped = int(r["router_sent"]), int(r["router_dropped"])
assert sent > 100 and 0 < dropped < sent, r
print(f"OK: 1 cell, {r['rows']} rows, tail RMS |e| {e:.3g} m (model {r['sim_e_tail_rms_m']}), "
      f"router {dropped}/{sent} packets dropped ({100.0 * dropped / sent:.1f} %)")
PY
