#!/usr/bin/env bash
# Writes the Cyclone configs compose.yaml mounts (dds/<service>.xml) with the one
# generator, cefc-dds-config, a 3-follower scenario (scenario.yaml) and results/.
#   make-configs.sh [CEFC_DDS_CONFIG_BINARY [OUT_DIR [KEYSTORE_DIR]]]
# OUT_DIR default: this folder. With KEYSTORE_DIR (made by `cefc keys init`, `cefc keys
# plant`, `cefc keys robot DIR 1..3`): configs with DDS Security for the enclaves plant,
# robot_1..3 at their container path /etc/cefc/keys/enclaves/<name>/, and those
# enclaves copied to OUT_DIR/keys/enclaves/ (owned by uid 990, the image's user, when
# run as root) for compose.secure.yaml. Exit 2 when the generator or an enclave is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
gen=${1:-$(command -v cefc-dds-config || ls -t "$here"/../../build*/dds/cefc-dds-config 2> /dev/null | head -1)}
[ -x "$gen" ] || { echo "make-configs.sh: cefc-dds-config not found (pass its path)" >&2; exit 2; }
out=${2:-$here}
ks=${3:-}
mkdir -p "$out/dds" "$out/results"
chmod 0777 "$out/results"   # the containers run as user cefc
declare -A addr=([plant]=172.28.0.10 [agent1]=172.28.0.11 [agent2]=172.28.0.12 [agent3]=172.28.0.13)
declare -A encl=([plant]=plant [agent1]=robot_1 [agent2]=robot_2 [agent3]=robot_3)
peers=()
for s in plant agent1 agent2 agent3; do peers+=(--peer "${addr[$s]}"); done
for s in plant agent1 agent2 agent3; do
  sec=()
  if [ -n "$ks" ]; then
    [ -d "$ks/enclaves/${encl[$s]}" ] || { echo "make-configs.sh: no enclave $ks/enclaves/${encl[$s]} (cefc keys)" >&2; exit 2; }
    mkdir -p "$out/keys/enclaves"
    rm -rf "$out/keys/enclaves/${encl[$s]}"
    cp -r "$ks/enclaves/${encl[$s]}" "$out/keys/enclaves/"
    sec=(--keystore /etc/cefc/keys --enclave "${encl[$s]}")
  fi
  "$gen" --domain 42 --participants 1 --interface "${addr[$s]}" "${peers[@]}" "${sec[@]}" \
    --output "$out/dds/$s.xml"
done
if [ -n "$ks" ] && [ "$(id -u)" -eq 0 ]; then chown -R 990:990 "$out/keys"; fi
cat > "$out/scenario.yaml" <<'YAML'
# The paper's scenario with a third follower (1 m behind robot 2, same bearing).
robots: [[0, 0, 0], [-4, 2, 0], [-8, 2, 0], [-10, 0, 0]]
formation: [{L: 1.0, psi: 1.5707963267948966}, {L: 1.0, psi: 1.5707963267948966}]
YAML
echo "make-configs.sh: wrote $out/dds/{plant,agent1,agent2,agent3}.xml and $out/scenario.yaml${ks:+ (secure: $out/keys/enclaves/)}"
