#!/usr/bin/env bash
# The Debian 12 base image the Dockerfile builds on, made from Debian's archive with no
# image registry: mmdebstrap (variant apt, bookworm + updates + security, the host's
# apt sources) writes a root file system tarball, `podman import` makes it an image.
#   base-image.sh            -> prints the tag (localhost/cefc-base:bookworm)
# Idempotent and cached: nothing happens when podman already holds the tag; the tarball
# stays in $CEFC_CACHE_DIR (default /var/cache/cefc) and is only re-imported. Delete it
# to refresh the base (a host upgrade of libc6 makes a new key, hence a new tarball: the
# lockstep equality with the host's `cefc sim` needs the same libm).
# Like Debian's -slim images, dpkg skips docs, man pages and locales (the excludes stay
# in the image's /etc/dpkg/dpkg.cfg.d/, so later apt-get installs skip them too).
# Errors: exit 1 with `base-image.sh: ...` on stderr (mmdebstrap or podman failed).
# Takes about 1 minute without the tarball, a few seconds with it.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/podman.sh"
log() { echo "base-image.sh: $*" >&2; }
if pm image exists "$cefc_base_tag"; then echo "$cefc_base_tag"; exit 0; fi
mirror=http://deb.debian.org/debian
opts=(--variant=apt --format=tar
      --dpkgopt='path-exclude=/usr/share/doc/*' --dpkgopt='path-include=/usr/share/doc/*/copyright'
      --dpkgopt='path-exclude=/usr/share/man/*' --dpkgopt='path-exclude=/usr/share/info/*'
      --dpkgopt='path-exclude=/usr/share/locale/*' --dpkgopt='path-include=/usr/share/locale/locale.alias'
      --dpkgopt='path-exclude=/usr/share/lintian/*'
      --aptopt='APT::Install-Recommends "false"')
sources=("deb $mirror bookworm main" "deb $mirror bookworm-updates main"
         "deb http://deb.debian.org/debian-security bookworm-security main")
libc=$(dpkg-query -W -f='${Version}' libc6 2> /dev/null || echo unknown)
key=$(printf '%s\n' "${opts[@]}" "${sources[@]}" "$libc" | sha256sum | cut -c1-12)
tar="$cefc_cache_dir/bookworm-rootfs-$key.tar"
if [ ! -s "$tar" ]; then
  command -v mmdebstrap > /dev/null || { log "mmdebstrap not found (apt-get install mmdebstrap)"; exit 1; }
  mkdir -p "$cefc_cache_dir"
  log "mmdebstrap bookworm -> $tar (about 1 minute)"
  t0=$SECONDS
  mmdebstrap --quiet "${opts[@]}" bookworm "$tar.part" "${sources[@]}" \
    || { rm -f "$tar.part"; log "mmdebstrap failed"; exit 1; }
  mv "$tar.part" "$tar"   # atomic: a half-written tarball is never taken for the cache
  log "rootfs $(du -h "$tar" | cut -f1) in $((SECONDS - t0)) s"
fi
pm import --quiet --change 'CMD ["/bin/bash"]' "$tar" "$cefc_base_tag" > /dev/null \
  || { log "podman import $tar failed"; exit 1; }
log "imported $tar as $cefc_base_tag"
echo "$cefc_base_tag"
