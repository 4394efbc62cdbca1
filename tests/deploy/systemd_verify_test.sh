#!/usr/bin/env bash
# deploy/systemd: `systemd-analyze verify` on the three units (instantiated: agent@1,
# netem@lab1). The binaries and env files are stand-ins in a temp dir so the check does
# not depend on an installation. Exit 77 (skip) without systemd-analyze.
set -euo pipefail
src=$(cd "$(dirname "$0")/../../deploy/systemd" && pwd)
command -v systemd-analyze > /dev/null || { echo "SKIP: systemd-analyze not available"; exit 77; }
# The daemons' units: restart on failure, keystore private/ (CA keys) hidden.
for u in cefc-agent@.service cefc-plant.service; do
  for want in Restart=on-failure InaccessiblePaths=-/etc/cefc/keys/private; do
    grep -qx "$want" "$src/$u" || { echo "FAIL: $u lacks $want"; exit 1; }
  done
done
grep -q '^After=.*cefc-plant.service' "$src/cefc-agent@.service" || { echo "FAIL: agent not ordered after the plant"; exit 1; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
mkdir -p "$tmp/bin" "$tmp/etc" "$tmp/units"
for b in cefc-agent cefc-plant cefc-netem; do ln -s /bin/true "$tmp/bin/$b"; done
cp "$src"/env/*.env "$tmp/etc/"
cp "$src/env/agent-1.env" "$tmp/etc/agent-1.env"
for u in cefc-agent@.service cefc-plant.service cefc-netem@.service; do
  sed -e "s#/usr/local/bin/#$tmp/bin/#g" -e "s#/etc/cefc/#$tmp/etc/#g" "$src/$u" > "$tmp/units/$u"
done
ln -s "cefc-agent@.service" "$tmp/units/cefc-agent@1.service"
ln -s "cefc-netem@.service" "$tmp/units/cefc-netem@lab1.service"
cd "$tmp/units"
# verify also loads the units' dependencies (network-online.target, multi-user.target):
# only messages about our units count. Missing dbus/systemd PID 1 in a container is fine.
set +e
out=$(SYSTEMD_LOG_LEVEL=notice systemd-analyze verify --man=no \
  "$tmp/units/cefc-agent@1.service" "$tmp/units/cefc-plant.service" \
  "$tmp/units/cefc-netem@lab1.service" 2>&1)
rc=$?
set -e
echo "$out"
bad=$(echo "$out" | grep -E 'cefc-(agent|plant|netem)' | grep -viE 'Documentation=|file:///usr/share/doc' || true)
if [ -n "$bad" ]; then
  echo "FAIL: systemd-analyze verify reported problems in the units (rc $rc)"
  exit 1
fi
echo "OK: cefc-agent@1, cefc-plant, cefc-netem@lab1 verified (systemd-analyze rc $rc)"
