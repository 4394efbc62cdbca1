#!/usr/bin/env bash
# Prepares what compose.yaml mounts: a 3-follower scenario (scenario.yaml) and results/
# (writable by the image's user); with KEYSTORE_DIR (made by `cefc keys init`, `cefc keys
# plant`, `cefc keys robot DIR 1..3`) also keys/enclaves/{plant,robot_1,robot_2,robot_3}/
# (copies, owned by uid 990 when run as root) for compose.secure.yaml. The Cyclone
# configs are written inside each container at start by compose-start.sh with
# cefc-dds-config (the addresses are the compose network's).
#   make-configs.sh [OUT_DIR [KEYSTORE_DIR]]       (OUT_DIR default: this folder)
# Exit 2 when an enclave is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
out=${1:-$here}
ks=${2:-}
mkdir -p "$out/results"
chmod 0777 "$out/results"   # the containers run as user cefc
if [ -n "$ks" ]; then
  mkdir -p "$out/keys/enclaves"
  for e in plant robot_1 robot_2 robot_3; do
    [ -d "$ks/enclaves/$e" ] || { echo "make-configs.sh: no enclave $ks/enclaves/$e (cefc keys)" >&2; exit 2; }
    rm -rf "${out:?}/keys/enclaves/$e"
    cp -r "$ks/enclaves/$e" "$out/keys/enclaves/"
  done
  [ "$(id -u)" -ne 0 ] || chown -R 990:990 "$out/keys"
fi
cat > "$out/scenario.yaml" <<'YAML'
# The paper's scenario with a third follower (1 m behind robot 2, same bearing).
robots: [[0, 0, 0], [-4, 2, 0], [-8, 2, 0], [-10, 0, 0]]
formation: [{L: 1.0, psi: 1.5707963267948966}, {L: 1.0, psi: 1.5707963267948966}]
YAML
echo "make-configs.sh: wrote $out/scenario.yaml and $out/results/${ks:+ and $out/keys/enclaves/}"
