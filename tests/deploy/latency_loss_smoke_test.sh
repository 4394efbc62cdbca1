#!/usr/bin/env bash
# deploy/experiments/latency_loss.sh, one small cell (delay 20 ms, loss 10 %, 4 s
# realtime behind the packet router) as a `cefc study`: runs.csv has the cell's row with
# finite errors, the router dropped some of the packets it carried and delivered the
# rest, report.md and the figure are written and no namespace of the run is left. Root
# and /dev/net/tun only.
#   latency_loss_smoke_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
repo=$(cd "$(dirname "$0")/../.." && pwd)
[ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root"; exit 77; }
[ -c /dev/net/tun ] || { echo "SKIP: no /dev/net/tun"; exit 77; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
before=$(ip netns list | awk '{print $1}' | grep -c '^cefc' || true)
"$repo/deploy/experiments/latency_loss.sh" --build "$build" --out "$tmp/ll" --delays 20 \
  --losses 10 --duration 4
after=$(ip netns list | awk '{print $1}' | grep -c '^cefc' || true)
[ "$after" -le "$before" ] || { echo "FAIL: namespaces left: $(ip netns list | grep '^cefc')"; exit 1; }
cat "$tmp/ll/runs.csv"
[ -s "$tmp/ll/report.md" ] || { echo "FAIL: no report.md"; exit 1; }
[ -s "$tmp/ll/figures/bars.png" ] || { echo "FAIL: no figure"; exit 1; }
grep -q 'delay 20ms loss 10%' "$tmp/ll/runs.csv" || { echo "FAIL: the cell's spec is not in runs.csv"; exit 1; }
/usr/bin/python3 - "$tmp/ll/runs.csv" <<'PY'
import csv, math, sys
rows = list(csv.DictReader(open(sys.argv[1])))
assert len(rows) == 1, rows
r = rows[0]
assert int(r["steps"]) > 0, r
e = float(r["leader_iae"])
assert math.isfinite(e), r
sent, delivered = int(r["samples_sent"]), int(r["samples_delivered"])
assert sent > 100 and 0 < delivered < sent, r
print(f"OK: 1 cell, {r['steps']} steps, leader IAE {e:.3g} m s, router delivered {delivered}/{sent} "
      f"packets ({100.0 * (sent - delivered) / sent:.1f} % lost)")
PY
