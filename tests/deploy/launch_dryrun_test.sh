#!/usr/bin/env bash
# deploy/hosts/launch.sh --dry-run: for a text and a YAML inventory it prints, and does
# not run, one cefc-dds-config per host (its own address, every host as a peer), the
# copies, one ssh start per process (plant once, each robot once, on its host), the
# stop-by-pid commands and the collection; bad inventories exit 2 naming the problem.
set -euo pipefail
repo=$(cd "$(dirname "$0")/../.." && pwd)
launch="$repo/deploy/hosts/launch.sh"
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
cat > "$tmp/inv.txt" <<'INV'
# host  address        robots   ssh
pc0     192.168.10.10  plant,1
pc1     192.168.10.11  2,3      robot@pc1.lan
INV
cat > "$tmp/inv.yaml" <<'INV'
domain: 17
hosts:
  - {host: pc0, address: 192.168.10.10, robots: [plant, 1]}
  - {host: pc1, address: 192.168.10.11, robots: [2, 3], ssh: robot@pc1.lan}
INV
check() {  # check FILE DOMAIN
  local o=$1 d=$2
  [ "$(grep -c 'cefc-dds-config ' "$o")" -eq 2 ] || fail "$o: expected 2 cefc-dds-config lines"
  for a in 10 11; do
    grep -q -- "--domain $d --participants 2 --interface 192.168.10.$a --peer 192.168.10.10 --peer 192.168.10.11 " "$o" \
      || fail "$o: config of 192.168.10.$a"
  done
  grep -q "^+ ssh .* pc0 'cd .* exec cefc-plant .*--domain $d .*--robots all" "$o" || fail "$o: plant start"
  [ "$(grep -c 'exec cefc-plant' "$o")" -eq 1 ] || fail "$o: one plant"
  grep -q "^+ ssh .* pc0 '.*exec cefc-agent .*--id 1 " "$o" || fail "$o: agent 1 on pc0"
  for r in 2 3; do
    grep -q "^+ ssh .* robot@pc1.lan '.*exec cefc-agent .*--id $r " "$o" || fail "$o: agent $r on pc1"
  done
  [ "$(grep -c 'exec cefc-agent' "$o")" -eq 3 ] || fail "$o: three agents"
  [ "$(grep -c 'kill -TERM $(cat ' "$o")" -eq 4 ] || fail "$o: stop by pid for 4 processes"
  grep -q "^+ scp .*scenario.yaml robot@pc1.lan:" "$o" || fail "$o: scenario copied"
  grep -Eq "^\+ (scp -q -r|rsync -a).*robot@pc1.lan:.*/out" "$o" || fail "$o: results collected"
  [ ! -e "$tmp/never" ] || fail "dry run created its output directory"
}
"$launch" --dry-run --domain 9 --out "$tmp/never" "$tmp/inv.txt" "$repo/scenarios/paper.yaml" > "$tmp/txt.out" 2>&1
check "$tmp/txt.out" 9
if /usr/bin/python3 -c 'import yaml' 2> /dev/null; then
  "$launch" --dry-run --out "$tmp/never" "$tmp/inv.yaml" "$repo/scenarios/paper.yaml" > "$tmp/yaml.out" 2>&1
  check "$tmp/yaml.out" 17
else
  echo "note: YAML inventory not checked (no python3-yaml)"
fi
expect_2() {  # expect_2 NEEDLE INVENTORY_TEXT
  printf '%s\n' "$2" > "$tmp/bad.txt"
  local rc=0
  "$launch" --dry-run "$tmp/bad.txt" "$repo/scenarios/paper.yaml" > "$tmp/bad.out" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -q "$1" "$tmp/bad.out" || { cat "$tmp/bad.out"; fail "bad inventory: expected exit 2 and '$1'"; }
}
expect_2 "no host runs the plant" "a 10.0.0.1 1"
expect_2 "robot 1 on two hosts" $'a 10.0.0.1 plant,1\nb 10.0.0.2 1'
expect_2 "robot 2 is missing" $'a 10.0.0.1 plant,1\nb 10.0.0.2 3'
expect_2 "is not IPv4" "a 10.0.0.300 plant,1"
expect_2 "one plant" $'a 10.0.0.1 plant,1\nb 10.0.0.2 plant'
# --keystore: one secure config per process (its enclave), only that enclave copied to its
# host, and each process started on its own config.
"$launch" --dry-run --keystore "$tmp/ks" --domain 9 --out "$tmp/never" "$tmp/inv.txt" "$repo/scenarios/paper.yaml" \
  > "$tmp/ks.out" 2>&1 || { cat "$tmp/ks.out"; fail "--keystore dry run"; }
for e in plant robot_1 robot_2 robot_3; do
  grep -q -- "--keystore $tmp/ks --enclave $e --output" "$tmp/ks.out" || fail "--keystore: config of $e"
  grep -q -- "--dds-config keys/$e.xml" "$tmp/ks.out" || fail "--keystore: $e started on its config"
done
grep -q "^+ scp .*$tmp/ks/enclaves/robot_2/key.pem robot@pc1.lan:.*/keys/robot_2/key.pem" "$tmp/ks.out" \
  || fail "--keystore: robot_2's key to pc1"
! grep -q "enclaves/robot_2/key.pem pc0:" "$tmp/ks.out" || fail "--keystore: robot_2's key copied to pc0"
! grep -q "private/" "$tmp/ks.out" || fail "--keystore: a CA key leaves the keystore"
echo "OK: dry runs (text and YAML inventories, --keystore) print every command; 5 bad inventories rejected"
