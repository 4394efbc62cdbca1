# Sourced by deploy/container/*.sh and tests/deploy/container_*.sh: the podman command
# line and the names every script shares. Settings are flags, never /etc edits.
#   CEFC_PODMAN   the podman command (default below: runc, cgroupfs; this machine's
#                 sandbox has hybrid cgroups, where crun and the systemd manager fail)
#   CEFC_ULIMITS  `podman run` limit flags (default nofile and nproc 1024:1024: podman
#                 otherwise asks for the host's maximum, which the sandbox refuses)
#   CEFC_CONTAINERS_CONF  containers.conf for `podman pod create` (default ulimits.conf
#                 here: the same limits for the pod's infra container, which takes no flag)
#   CEFC_CACHE_DIR  where base-image.sh keeps the Debian root file system tarball
#                   (default /var/cache/cefc; outside the repository)
# shellcheck shell=bash
read -r -a cefc_podman <<< "${CEFC_PODMAN:-podman --runtime runc --cgroup-manager cgroupfs}"
read -r -a cefc_ulimits <<< "${CEFC_ULIMITS:---ulimit nofile=1024:1024 --ulimit nproc=1024:1024}"
cefc_cache_dir=${CEFC_CACHE_DIR:-/var/cache/cefc}
cefc_base_tag=localhost/cefc-base:bookworm   # base-image.sh
cefc_image_repo=localhost/cefc                # build-image.sh: :src-<key> and :latest
pm() { "${cefc_podman[@]}" "$@"; }
# `podman pod create ARGS`: the infra container's limits from ulimits.conf (no flag).
pm_pod_create() {
  CONTAINERS_CONF=${CEFC_CONTAINERS_CONF:-$(dirname "${BASH_SOURCE[0]}")/ulimits.conf} pm pod create "$@"
}
