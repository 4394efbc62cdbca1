#!/usr/bin/env bash
# deploy/hosts/launch.sh --dry-run: for a text and a YAML inventory it prints, and does
# not run, one cefc-dds-config per host (its own address, every host as a peer), the
# copies, one ssh start per process (plant once, each robot once, on its host), the
# readiness wait over DDS (`cefc wait-ready` on the plant's host, no relay), the
# stop-by-pid commands, the collection and `cefc collect` of the hosts' records; with
# --keystore one secure config per process and each enclave copied to its host only; the dry run does not claim readiness.
# Before anything: a bad scenario exits 2 with `cefc sim`'s own error, and inventories that
# do not run the plant once and robots 1..n of the scenario once each exit 2 naming the
# problem.
#   launch_dryrun_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
repo=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
launch() { "$repo/deploy/hosts/launch.sh" --cefc-bin "$build/tools/cefc" --dds-config-bin "$build/tools/cefc-dds-config" "$@"; }
fail() { echo "FAIL: $*"; exit 1; }
printf 'chain: {n: 3}\n' > "$tmp/s3.yaml"   # robots 1..3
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
    grep -q -- "--domain $d --participants 3 --interface 192.168.10.$a --peer 192.168.10.10 --peer 192.168.10.11 " "$o" \
      || fail "$o: config of 192.168.10.$a"
  done
  grep -q "^+ ssh .* pc0 'cd .* exec cefc-plant .*--domain $d .*--robots all" "$o" || fail "$o: plant start"
  [ "$(grep -c 'exec cefc-plant' "$o")" -eq 1 ] || fail "$o: one plant"
  grep -q "^+ ssh .* pc0 '.*exec cefc-agent .*--id 1 " "$o" || fail "$o: agent 1 on pc0"
  for r in 2 3; do
    grep -q "^+ ssh .* robot@pc1.lan '.*exec cefc-agent .*--id $r " "$o" || fail "$o: agent $r on pc1"
  done
  [ "$(grep -c 'exec cefc-agent' "$o")" -eq 3 ] || fail "$o: three agents"
  grep -q "^+ ssh .* pc0 '.*cefc wait-ready --domain $d --robots 3 --dds-config dds.xml" "$o" || fail "$o: readiness over DDS on the plant's host"
  ! grep -q "ready-dir\|touch .*ready/" "$o" || fail "$o: readiness files are gone"
  [ "$(grep -c 'kill -TERM $(cat ' "$o")" -eq 4 ] || fail "$o: stop by pid for 4 processes"
  grep -q "^+ scp .*scenario.yaml robot@pc1.lan:" "$o" || fail "$o: scenario copied"
  grep -Eq "^\+ (scp -q -r|rsync -a).*robot@pc1.lan:.*/out" "$o" || fail "$o: results collected"
  grep -Eq "^\+ [^ ]*cefc collect [^ ]*/never --records [^ ]*/never/hosts --scenario " "$o" \
    || fail "$o: does not end with cefc collect of the hosts' records"
  [ ! -e "$tmp/never" ] || fail "dry run created its output directory"
  ! grep -q "ready (DDS)" "$o" || fail "$o: the dry run claims readiness"
  grep -q "readiness not checked" "$o" || fail "$o: the dry run does not say readiness was not checked"
}
launch --dry-run --domain 9 --out "$tmp/never" "$tmp/inv.txt" "$tmp/s3.yaml" > "$tmp/txt.out" 2>&1
check "$tmp/txt.out" 9
if /usr/bin/python3 -c 'import yaml' 2> /dev/null; then
  launch --dry-run --out "$tmp/never" "$tmp/inv.yaml" "$tmp/s3.yaml" > "$tmp/yaml.out" 2>&1
  check "$tmp/yaml.out" 17
else
  echo "note: YAML inventory not checked (no python3-yaml)"
fi
# --keystore: one config per process with its enclave; each host gets its enclaves only.
for e in plant robot_1 robot_2 robot_3; do mkdir -p "$tmp/ks/enclaves/$e"; touch "$tmp/ks/enclaves/$e/cert.pem"; done
launch --dry-run --keystore "$tmp/ks" --domain 9 --out "$tmp/never" "$tmp/inv.txt" "$tmp/s3.yaml" > "$tmp/ks.out" 2>&1
[ "$(grep -c "cefc-dds-config .*--keystore $tmp/ks --enclave " "$tmp/ks.out")" -eq 4 ] || fail "ks: 4 secure configs"
[ "$(grep -c "^+ # in .*-\(plant\|robot_[123]\).xml: file:$tmp/ks/ -> file:/tmp/cefc-[0-9a-f]*/keys/" "$tmp/ks.out")" -eq 4 ] \
  || fail "ks: each config pointed at the host's copy of its enclave"
for e in plant robot_1; do grep -q "^+ scp .*/ks/enclaves/$e/cert.pem pc0:.*/keys/enclaves/$e/cert.pem" "$tmp/ks.out" || fail "ks: $e to pc0"; done
for e in robot_2 robot_3; do grep -q "^+ scp .*/ks/enclaves/$e/cert.pem robot@pc1.lan:" "$tmp/ks.out" || fail "ks: $e to pc1"; done
[ "$(grep -c '^+ scp .*/ks/enclaves/' "$tmp/ks.out")" -eq 4 ] || fail "ks: enclaves copied once each"
grep -q "exec cefc-agent .*--dds-config dds-robot_3.xml --id 3 " "$tmp/ks.out" || fail "ks: agent 3's config"
expect_2() {  # expect_2 NEEDLE INVENTORY_TEXT [SCENARIO [LAUNCH_ARGS...]]
  printf '%s\n' "$2" > "$tmp/bad.txt"
  local rc=0 needle=$1 sc=${3:-$repo/scenarios/paper.yaml}
  shift 2; [ $# -eq 0 ] || shift
  launch --dry-run "$@" "$tmp/bad.txt" "$sc" > "$tmp/bad.out" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -qF -- "$needle" "$tmp/bad.out" || { cat "$tmp/bad.out"; fail "expected exit 2 and '$needle'"; }
}
expect_2 "no host runs the plant" "a 10.0.0.1 1,2"
expect_2 "robot 1 on two hosts" $'a 10.0.0.1 plant,1\nb 10.0.0.2 1,2'
expect_2 "robot 2 is on no host (the scenario has robots 1..2" $'a 10.0.0.1 plant,1\nb 10.0.0.2 -'
expect_2 "robot 3 is on no host (the scenario has robots 1..3" $'a 10.0.0.1 plant,1\nb 10.0.0.2 2' "$tmp/s3.yaml"
expect_2 "robot 3 on host b, but the scenario has robots 1..2" $'a 10.0.0.1 plant,1\nb 10.0.0.2 2,3'
expect_2 "is not IPv4" "a 10.0.0.300 plant,1,2"
expect_2 "one plant" $'a 10.0.0.1 plant,1\nb 10.0.0.2 plant,2'
# The scenario (with the --set overrides) is checked as `cefc sim` checks it: same error.
sim_err=$("$build/tools/cefc" sim "$repo/scenarios/paper.yaml" --set law.q=-1 --check 2>&1 || true)
sim_err=${sim_err#cefc: }
[ -n "$sim_err" ] || fail "cefc sim --check accepted law.q=-1"
expect_2 "$sim_err" $'a 10.0.0.1 plant,1,2' "$repo/scenarios/paper.yaml" --set law.q=-1
printf 'robots: [[0, 0, 0]]\nlaw: {name: fast}\n' > "$tmp/bad.yaml"
sim_err=$("$build/tools/cefc" sim "$tmp/bad.yaml" --check 2>&1 || true)
expect_2 "${sim_err#cefc: }" $'a 10.0.0.1 plant,1' "$tmp/bad.yaml"
echo "OK: dry runs (text and YAML inventories) print every command; 7 bad inventories and 2 bad scenarios rejected"
