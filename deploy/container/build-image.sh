#!/usr/bin/env bash
# Builds the cefc image from the Debian package of a build tree with podman, on the local
# Debian base (base-image.sh; no image registry: --pull=never), and prints its tag.
#   build-image.sh [--check] [BUILD_DIR]   (default BUILD_DIR: build/ of this checkout)
#     --check: print the tag if that image is built, else exit 3 (no package is made)
# The package: `cpack -G DEB` in BUILD_DIR (cmake/install.cmake; the same files `make
# package` makes), into BUILD_DIR/packages/. Cache: the tag is localhost/cefc:src-<key>,
# key = sha256 of the Dockerfile, the base image id and the content of every file the
# package installs (staged with `cmake --install --component runtime`, so a rebuild that
# changes no installed byte keeps the image). When that tag exists nothing is built;
# otherwise `podman build --network host` (apt needs Debian's archive for the Depends)
# makes it, tags it localhost/cefc:latest too (the name compose.yaml uses) and drops the
# older src-* tags.
# Errors: exit 1 with `build-image.sh: ...` on stderr.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
. "$here/podman.sh"
log() { echo "build-image.sh: $*" >&2; }
check=0
[ "${1:-}" = --check ] && { check=1; shift; }
build=${1:-$repo/build}
[ -f "$build/CPackConfig.cmake" ] \
  || { log "$build is not a configured cefc build tree (no CPackConfig.cmake; run make build)"; exit 1; }
build=$(cd "$build" && pwd)
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
DESTDIR=$stage/root cmake --install "$build" --prefix /usr --component runtime > /dev/null \
  || { log "cmake --install $build failed (is it built?)"; exit 1; }
if [ "$check" -eq 1 ]; then
  base_id=$(pm image inspect --format '{{.Id}}' "$cefc_base_tag" 2> /dev/null) || exit 3
else
  base=$("$here/base-image.sh")
  base_id=$(pm image inspect --format '{{.Id}}' "$base")
fi
key=$( { echo "base $base_id"
         sha256sum < "$here/Dockerfile"
         (cd "$stage/root" && find . -type f -print0 | sort -z | xargs -0 sha256sum)
       } | sha256sum | cut -c1-16)
tag="$cefc_image_repo:src-$key"
if pm image exists "$tag"; then echo "$tag"; exit 0; fi
[ "$check" -eq 0 ] || exit 3
t0=$SECONDS
rm -rf "$build/packages"
(cd "$build" && cpack -G DEB -B "$build/packages" > "$stage/cpack.log" 2>&1) \
  || { cat "$stage/cpack.log" >&2; log "cpack -G DEB in $build failed"; exit 1; }
mkdir -p "$stage/context"
cp "$build"/packages/cefc_*.deb "$stage/context/"
log "building $tag from $(basename "$stage"/context/cefc_*.deb) (base $cefc_base_tag)"
pm build --network host --pull=never --build-arg BASE="$cefc_base_tag" \
  -f "$here/Dockerfile" -t "$tag" -t "$cefc_image_repo:latest" "$stage/context" >&2 \
  || { log "podman build failed"; exit 1; }
size=$(pm image inspect --format '{{.Size}}' "$tag")
log "built $tag in $((SECONDS - t0)) s, $((size / 1000000)) MB"
for old in $(pm images --format '{{.Repository}}:{{.Tag}}' "$cefc_image_repo" | grep ':src-' | grep -vx "$tag"); do
  pm rmi "$old" > /dev/null 2>&1 || true
done
echo "$tag"
