#!/usr/bin/env bash
# Installs the Debian packages cefc needs, then the npm packages of tools/js (the MCAP
# reader and Foxglove's schemas its tests use, pinned by tools/js/package-lock.json).
# Idempotent: installs only what is missing, and does nothing (no apt-get, no npm) when
# everything is present.
set -euo pipefail
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
js=$(cd "$here/../tools/js" && pwd)
# npm ci into tools/js/node_modules when it is missing or older than the lock file.
npm_packages() {
  if [ -f "$js/node_modules/.package-lock.json" ] && [ ! "$js/package-lock.json" -nt "$js/node_modules/.package-lock.json" ]; then
    echo "install-deps: tools/js npm packages present"
    return 0
  fi
  echo "install-deps: npm ci in tools/js"
  (cd "$js" && npm ci --no-audit --no-fund --loglevel=error)
}
pkgs=(build-essential cmake make git pkg-config ccache
      cyclonedds-dev cyclonedds-tools libeigen3-dev libspdlog-dev libfmt-dev
      libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
      libgtest-dev libgmock-dev libbenchmark-dev
      python3 python3-matplotlib python3-numpy python3-yaml iproute2 nftables
      # Containers (tests/deploy/container_*): podman with runc (this machine's sandbox
      # needs runc and cgroupfs, given as flags), catatonit for pods' infra container,
      # netavark/aardvark-dns for podman networks, mmdebstrap for the local Debian base
      # image (no registry), podman-compose for compose.yaml.
      podman runc catatonit netavark aardvark-dns containernetworking-plugins
      mmdebstrap podman-compose
      # DDS Security keystores (cefc keys): libssl3 headers and the openssl CLI.
      libssl-dev openssl
      # Several machines (tests/rig, deploy/hosts, deploy/slurm, deploy/ansible): sshd per
      # namespaced host, Ansible, a single-node Slurm cluster with munge, and faketime
      # for processes with unsynchronised clocks. The tests start their own daemons
      # from configs under a temporary directory; the packages' own services are not used.
      openssh-server openssh-client ansible-core slurm-wlm munge faketime
      # run.mcap (io/mcap_writer.hpp): CRC-32 and zstd chunks; report.html's test:
      # headless Chromium.
      zlib1g-dev libzstd-dev chromium)
# node and npm for tools/js: Debian's npm (it brings nodejs) unless a node is present.
command -v npm > /dev/null 2>&1 || pkgs+=(npm)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
  npm_packages
  exit 0
fi
if [ "$(id -u)" -ne 0 ]; then
  echo "install-deps: missing packages: ${missing[*]} (run as root, or install them)" >&2
  exit 1
fi
echo "install-deps: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
npm_packages
