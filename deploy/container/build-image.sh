#!/usr/bin/env bash
# Builds the cefc image from the working tree with podman, on the local Debian base
# (base-image.sh; no image registry: --pull=never), and prints its tag.
#   build-image.sh [--check]     --check: print the tag if it is built, else exit 3
# Cache: the tag is localhost/cefc:src-<key>, key = sha256 of the Dockerfile, the
# .containerignore whitelist and every file it lets into the build context (git's view:
# tracked and untracked-not-ignored files), plus the base image id. When that tag
# exists nothing is built; otherwise `podman build --network host` (apt inside the
# build stage needs Debian's archive) makes it, tags it localhost/cefc:latest too (the
# name compose.yaml uses) and drops the older src-* tags.
# Build-stage images: the build stage's apt layer (the toolchain, source-independent) is
# kept as cache under the tag localhost/cefc-build-deps:latest; the untagged image the
# build stage ends with (the sources and the compiled tree, ~580 MB, useless for any
# other tree) is removed with its source layers: only the ids this build printed.
# Measured on 2 shared cores (load 5-8): 219 s cold (both apt layers), 232-297 s with the apt
# layers cached (the compile only, at the higher load); plus base-image.sh's 82 s once.
# Errors: exit 1 with `build-image.sh: ...` on stderr.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
. "$here/podman.sh"
log() { echo "build-image.sh: $*" >&2; }
check=0
[ "${1:-}" = --check ] && check=1
cd "$repo"
mapfile -t roots < <(sed -n 's/^!\(.*\)$/\1/p' .containerignore)
base_id=none
[ "$check" -eq 1 ] || { base=$("$here/base-image.sh"); base_id=$(pm image inspect --format '{{.Id}}' "$base"); }
[ "$check" -eq 0 ] || base_id=$(pm image inspect --format '{{.Id}}' "$cefc_base_tag" 2> /dev/null) || exit 3
key=$( { echo "base $base_id"
         sha256sum deploy/container/Dockerfile .containerignore
         git ls-files -z --cached --others --exclude-standard -- "${roots[@]}" \
           | sort -z | xargs -0 -r sha256sum
       } | sha256sum | cut -c1-16)
tag="$cefc_image_repo:src-$key"
if pm image exists "$tag"; then echo "$tag"; exit 0; fi
[ "$check" -eq 0 ] || exit 3
log "building $tag from $repo (base $cefc_base_tag)"
t0=$SECONDS
out=$(mktemp)
trap 'rm -f "$out"' EXIT
set +e
pm build --network host --pull=never --layers \
  --build-arg BUILD_BASE="$cefc_base_tag" --build-arg RUNTIME_BASE="$cefc_base_tag" \
  -f deploy/container/Dockerfile -t "$tag" -t "$cefc_image_repo:latest" "$repo" 2>&1 | tee "$out" >&2
rc=${PIPESTATUS[0]}
set -e
[ "$rc" -eq 0 ] || { log "podman build failed"; exit 1; }
size=$(pm image inspect --format '{{.Size}}' "$tag")
log "built $tag in $((SECONDS - t0)) s, $((size / 1000000)) MB"
# The build stage's images, from the ids this build printed ("--> ID" after each step of
# stage 1/2): the one after its `RUN apt-get` step is kept (tagged), the last is removed.
deps_tag=localhost/cefc-build-deps:latest
read -r deps last < <(awk '/^\[1\/2\] STEP/ { s = 1; apt = ($0 ~ /: RUN apt-get /) }
                           /^\[2\/2\] STEP/ { exit }
                           s && /^--> [0-9a-f]+$/ { if (apt) deps = $2; apt = 0; last = $2 }
                           END { print deps, last }' "$out")
if [ -n "${deps:-}" ] && [ -n "${last:-}" ]; then
  old_deps=$(pm image inspect --format '{{.Id}}' "$deps_tag" 2> /dev/null || true)
  pm tag "$deps" "$deps_tag"
  new_deps=$(pm image inspect --format '{{.Id}}' "$deps_tag")
  if [ "$last" != "$deps" ]; then pm rmi "$last" > /dev/null 2>&1 || log "could not remove build-stage image $last"; fi
  if [ -n "$old_deps" ] && [ "$old_deps" != "$new_deps" ]; then pm rmi "$old_deps" > /dev/null 2>&1 || true; fi
  log "removed the build-stage image $last; toolchain layer kept as $deps_tag"
else
  log "could not find the build stage's images in podman's output (nothing removed)"
fi
for old in $(pm images --format '{{.Repository}}:{{.Tag}}' "$cefc_image_repo" | grep ':src-' | grep -vx "$tag"); do
  pm rmi "$old" > /dev/null 2>&1 || true
done
echo "$tag"
