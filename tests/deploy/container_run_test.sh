#!/usr/bin/env bash
# A lockstep run of the plant and 3 agents, each in its own container of the cefc image
# (deploy/container/build-image.sh; the deploy_container_image test builds it), equal
# to the host's `cefc sim` of the same scenario row for row and bit for bit.
#   container_run_test.sh BUILD_DIR pod|pod-secure|net [DURATION_S]
# pod         `podman pod create --network none`: the 4 containers share one loopback
#             and nothing else; one loopback Cyclone config.
# pod-secure  the same with DDS Security: a keystore from the host's `cefc keys`
#             (init, plant, robot 1..3), each container gets its own enclave mounted
#             read-only and a config from `cefc-dds-config --keystore --enclave`.
#             `cefc keys` is always built: without it this mode fails (a skip would
#             only hide the regression).
# net         each container its own network namespace on a podman network this test
#             creates (--internal: no route out) with a fixed 10.89.x.y address; each
#             config pins that address, multicast off, the 4 addresses as unicast peers.
# Every container, pod and network has a name made here (cefct<pid>-...) and is
# removed on any exit (trap), checked afterwards. The records on the shared results
# volume become a results directory with the host's `cefc collect`, as launch.sh does.
# Skips (77) only where podman cannot run. Exit 1 on any difference.
set -euo pipefail
build=$(cd "$1" && pwd)
mode=$2
duration=${3:-20}
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/deploy/container/podman.sh"
. "$repo/tests/deploy/container_support.sh"
case $mode in pod|pod-secure|net) ;; *) echo "usage: $0 BUILD_DIR pod|pod-secure|net [DURATION_S]" >&2; exit 2 ;; esac
command -v podman > /dev/null || { echo "SKIP: podman is not installed (deploy/install-deps.sh installs it)"; exit 77; }
err=$(pm info 2>&1 > /dev/null) || { echo "SKIP: podman cannot run here: $(echo "$err" | tail -1)"; exit 77; }
cefc=$build/tools/cefc
gen=$build/tools/cefc-dds-config
# (`cefc keys --help` exits 0 without the command too: CLI11 prints the main help.)
if [ "$mode" = pod-secure ] && ! "$cefc" --help 2>&1 | grep -qE '^ +keys +'; then
  echo "FAIL: $cefc --help lists no 'keys' command (the DDS Security keystore; always built)"; exit 1
fi
tag=$("$repo/deploy/container/build-image.sh" --check "$build") \
  || { echo "FAIL: the cefc image of this source tree is not built (test deploy_container_image builds it)"; exit 1; }

id="cefct$$"
names=("$id-plant" "$id-agent1" "$id-agent2" "$id-agent3")
pod="$id-pod"
net="$id-net"
tmp=$(mktemp -d)
cleanup() {
  pm rm -f -t 2 "${names[@]}" > /dev/null 2>&1 || true
  [ "$mode" != net ] && { pm pod rm -f "$pod" > /dev/null 2>&1 || true; }
  [ "$mode" = net ] && { pm network rm -f "$net" > /dev/null 2>&1 || true; }
  rm -rf "$tmp"
}
trap cleanup EXIT
trap 'exit 130' INT TERM

# The 3-follower scenario of deploy/container/make-configs.sh.
cat > "$tmp/scenario.yaml" <<'YAML'
robots: [[0, 0, 0], [-4, 2, 0], [-8, 2, 0], [-10, 0, 0]]
formation: [{L: 1.0, psi: 1.5707963267948966}, {L: 1.0, psi: 1.5707963267948966}]
YAML
mkdir -p "$tmp/dds" "$tmp/results/ready"
chmod -R 0777 "$tmp/results"   # the image's user cefc (uid 990) writes there

declare -a addr run_net
case $mode in
  pod|pod-secure)
    pm_pod_create --name "$pod" --network none > /dev/null
    run_net=(--pod "$pod")
    addr=(127.0.0.1 127.0.0.1 127.0.0.1 127.0.0.1)
    ;;
  net)
    # An unused 10.89.x.0/24 (podman refuses a subnet another podman network has).
    for try in 1 2 3 4 5; do
      x=$((RANDOM % 200 + 20))
      pm network create --internal --subnet "10.89.$x.0/24" "$net" > /dev/null 2>&1 && break
      x=""
    done
    [ -n "$x" ] || { echo "FAIL: could not create podman network $net"; exit 1; }
    [ "$(pm network inspect --format '{{.Internal}}' "$net")" = true ] || { echo "FAIL: $net not internal"; exit 1; }
    addr=("10.89.$x.10" "10.89.$x.11" "10.89.$x.12" "10.89.$x.13")
    run_net=(--network "$net")
    ;;
esac
enclave=(plant robot_1 robot_2 robot_3)
ks="$tmp/keystore"
if [ "$mode" = pod-secure ]; then
  "$cefc" keys init "$ks" > /dev/null
  "$cefc" keys plant "$ks" > /dev/null
  for i in 1 2 3; do "$cefc" keys robot "$ks" "$i" > /dev/null; done
  chown -R 990:990 "$ks/enclaves"   # readable by the containers' user only
fi
peers=()
for a in $(printf '%s\n' "${addr[@]}" | sort -u); do peers+=(--peer "$a"); done
for j in 0 1 2 3; do
  sec=()
  [ "$mode" = pod-secure ] && sec=(--keystore "$ks" --enclave "${enclave[j]}")
  "$gen" --domain 42 --participants 4 --interface "${addr[j]}" "${peers[@]}" "${sec[@]}" \
    --output "$tmp/dds/${names[j]}.xml"
done

common=(--scenario /etc/cefc/scenario.yaml --mode lockstep --domain 42
        --set time.duration="$duration" --ready-dir /var/lib/cefc/results/ready)
t0=$(date +%s.%N)
for j in 0 1 2 3; do
  n=${names[j]}
  vols=(-v "$tmp/scenario.yaml:/etc/cefc/scenario.yaml:ro" -v "$tmp/dds/$n.xml:/etc/cefc/dds.xml:ro"
        -v "$tmp/results:/var/lib/cefc/results")
  # The enclave at the path its config names, read-only: nothing else of the keystore.
  [ "$mode" = pod-secure ] && vols+=(-v "$ks/enclaves/${enclave[j]}:$ks/enclaves/${enclave[j]}:ro")
  ip=()
  [ "$mode" = net ] && ip=(--ip "${addr[j]}")
  if [ "$j" -eq 0 ]; then
    cmd=(--entrypoint /usr/bin/cefc-plant "$tag" --robots all --out /var/lib/cefc/results/plant
         --start-timeout-ms 60000)
  else
    cmd=("$tag" --id "$j" --out "/var/lib/cefc/results/agent$j")
  fi
  pm run -d --name "$n" "${run_net[@]}" "${ip[@]}" "${cefc_ulimits[@]}" "${vols[@]}" "${cmd[@]}" \
    "${common[@]}" --dds-config /etc/cefc/dds.xml > /dev/null
done
codes=$(timeout 180 "${cefc_podman[@]}" wait "${names[@]}" 2>&1) || true
t1=$(date +%s.%N)
codes=$(echo "$codes" | tr '\n' ' ')
if [ "$codes" != "0 0 0 0 " ]; then
  for n in "${names[@]}"; do echo "--- $n"; pm logs --tail 15 "$n" 2>&1 || true; done
  echo "FAIL: exit codes (plant, agent1..3): ${codes:-none (timeout 180 s)}"; exit 1
fi
if [ "$mode" = pod-secure ]; then
  # Cyclone refuses to create a participant whose <Security> it cannot load (plugins,
  # certificates, signatures): exit 0 above with these configs means security was on.
  for j in 0 1 2 3; do
    n=${names[j]}
    grep -q "<Security>" "$tmp/dds/$n.xml" || { echo "FAIL: no <Security> in $n's config"; exit 1; }
    # Its own enclave only, read-only; nothing else of the keystore (no private/, no CA key).
    mounts=$(pm inspect --format '{{range .Mounts}}{{.Source}} {{.RW}};{{end}}' "$n")
    echo "$mounts" | tr ';' '\n' | grep -qx "$ks/enclaves/${enclave[j]} false" \
      || { echo "FAIL: $n: enclave not mounted read-only: $mounts"; exit 1; }
    if echo "$mounts" | tr ';' '\n' | grep "^$ks" | grep -vq "^$ks/enclaves/${enclave[j]} "; then
      echo "FAIL: $n: more of the keystore mounted: $mounts"; exit 1
    fi
  done
  echo "OK: each container had only its enclave of the cefc keys keystore, read-only"
fi
collect_container_results "$cefc" "$tmp/results" "$tmp/run" "$tmp/scenario.yaml" --set time.duration="$duration"
"$cefc" sim "$tmp/scenario.yaml" --set time.duration="$duration" --out "$tmp/sim" --no-figures > /dev/null
/usr/bin/python3 "$repo/tests/deploy/same_rows.py" "$tmp/run/trajectory.csv" "$tmp/sim/trajectory.csv" "$t0" "$t1" \
  4 containers "OK ($mode)" "plant + 3 agent containers, "
# No leftovers: everything named here is gone after the trap; check it now explicitly.
cleanup
trap - EXIT
expect_no_podman_leftovers "^$id-" "$id"
