#!/usr/bin/env bash
# The ctest fixture of the container tests: builds (or finds cached) the cefc image with
# deploy/container/build-image.sh (the Debian package of BUILD_DIR installed by apt on
# the local Debian base from mmdebstrap, no registry) and checks it: the five programs
# start (--help), every library they and Cyclone's DDS Security plugins link resolves,
# no compiler and no source tree in the image; prints the image size and the build time
# (or "cached"). Skips (77) only where podman cannot run a container. Runs podman with
# flags (deploy/container/podman.sh), never edits /etc.
#   container_image_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
repo=$(cd "$(dirname "$0")/../.." && pwd)
. "$repo/deploy/container/podman.sh"
command -v podman > /dev/null || { echo "SKIP: podman is not installed (deploy/install-deps.sh installs it)"; exit 77; }
err=$(pm info 2>&1 > /dev/null) || { echo "SKIP: podman cannot run here: $(echo "$err" | tail -1)"; exit 77; }
base=$("$repo/deploy/container/base-image.sh")
err=$(pm run --rm --network none "${cefc_ulimits[@]}" "$base" true 2>&1) \
  || { echo "SKIP: podman cannot run a container here: $(echo "$err" | tail -1)"; exit 77; }
t0=$SECONDS
if tag=$("$repo/deploy/container/build-image.sh" --check "$build"); then
  how="cached"
else
  tag=$("$repo/deploy/container/build-image.sh" "$build")
  how="built in $((SECONDS - t0)) s"
fi
name="cefct$$-image"
trap 'pm rm -f "$name" > /dev/null 2>&1 || true' EXIT
# One container, no network, checks inside: ldd of binaries and plugins, no toolchain.
out=$(pm run --rm --name "$name" --network none "${cefc_ulimits[@]}" --entrypoint /bin/sh "$tag" -c '
  set -e
  for b in cefc-agent cefc-plant cefc-dds-config cefc-netem cefc; do
    /usr/bin/$b --help > /dev/null || { echo "FAIL: $b --help"; exit 1; }
  done
  plugins=$(ls /usr/lib/x86_64-linux-gnu/libddsc0debian/libdds_security_*.so)
  [ "$(echo "$plugins" | wc -l)" -eq 3 ] || { echo "FAIL: security plugins: $plugins"; exit 1; }
  if ldd /usr/bin/cefc* $plugins | grep "not found"; then echo "FAIL: unresolved"; exit 1; fi
  for t in gcc g++ cc cmake make; do
    if command -v $t > /dev/null; then echo "FAIL: $t in the runtime image"; exit 1; fi
  done
  [ ! -e /src ] && [ ! -e /build ] || { echo "FAIL: a source or build tree in the image"; exit 1; }
  dpkg-query -W -f="\${Status}" cefc | grep -q "install ok installed" || { echo "FAIL: package cefc not installed"; exit 1; }
  id -u
' 2>&1) || { echo "$out"; echo "FAIL: checks inside $tag"; exit 1; }
[ "$(echo "$out" | tail -1)" = 990 ] || { echo "$out"; echo "FAIL: image user is not uid 990"; exit 1; }
size=$(pm image inspect --format '{{.Size}}' "$tag")
bsize=$(pm image inspect --format '{{.Size}}' "$base")
echo "OK: $tag ($how): $((size / 1000000)) MB (base $((bsize / 1000000)) MB); binaries start," \
     "libraries and the 3 DDS Security plugins resolve, no toolchain, user cefc (990)"
