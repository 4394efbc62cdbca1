#!/usr/bin/env bash
# Writes the Cyclone configs compose.yaml mounts (dds/<service>.xml) with the one
# generator, cefc-dds-config, and a 3-follower scenario (scenario.yaml) next to them.
#   make-configs.sh [CEFC_DDS_CONFIG_BINARY [OUT_DIR]]     (OUT_DIR default: this folder)
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
gen=${1:-$(command -v cefc-dds-config || ls -t "$here"/../../build*/dds/cefc-dds-config 2> /dev/null | head -1)}
[ -x "$gen" ] || { echo "make-configs.sh: cefc-dds-config not found (pass its path)" >&2; exit 2; }
out=${2:-$here}
mkdir -p "$out/dds" "$out/results"
chmod 0777 "$out/results"   # the containers run as user cefc
declare -A addr=([plant]=172.28.0.10 [agent1]=172.28.0.11 [agent2]=172.28.0.12 [agent3]=172.28.0.13)
peers=()
for s in plant agent1 agent2 agent3; do peers+=(--peer "${addr[$s]}"); done
for s in plant agent1 agent2 agent3; do
  "$gen" --domain 42 --participants 1 --interface "${addr[$s]}" "${peers[@]}" --output "$out/dds/$s.xml"
done
cat > "$out/scenario.yaml" <<'YAML'
# The paper's scenario with a third follower (1 m behind robot 2, same bearing).
robots: [[0, 0, 0], [-4, 2, 0], [-8, 2, 0], [-10, 0, 0]]
formation: [{L: 1.0, psi: 1.5707963267948966}, {L: 1.0, psi: 1.5707963267948966}]
YAML
echo "make-configs.sh: wrote $out/dds/{plant,agent1,agent2,agent3}.xml and $out/scenario.yaml"
