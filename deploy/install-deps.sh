#!/usr/bin/env bash
# Installs the Debian packages cefc needs. Idempotent: installs only what is missing,
# and does nothing (no apt-get at all) when everything is present.
set -euo pipefail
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
      openssh-server openssh-client ansible-core slurm-wlm munge faketime)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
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
