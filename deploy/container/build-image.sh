#!/usr/bin/env bash
# Builds the cefc image from the working tree with podman, on the local Debian base
# (base-image.sh; no image registry: --pull=never), and prints its tag.
#   build-image.sh [--check]     --check: print the tag if it is built, else exit 3
# Cache: the tag is localhost/cefc:src-<key>, key = sha256 of the Dockerfile, the
# .containerignore whitelist and every file it lets into the build context (git's view:
# tracked and untracked-not-ignored files), plus the base image id. When that tag
# exists nothing is built; otherwise `podman build --network host` (apt inside the
# build stage needs Debian's archive) makes it, tags it localhost/cefc:latest too (the
# name compose.yaml uses) and drops the older src-* tags (their layers stay as cache).
# Takes about 5 minutes on 2 idle cores (apt layer cached: the compile only).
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
pm build --network host --pull=never --layers \
  --build-arg BUILD_BASE="$cefc_base_tag" --build-arg RUNTIME_BASE="$cefc_base_tag" \
  -f deploy/container/Dockerfile -t "$tag" -t "$cefc_image_repo:latest" "$repo" >&2 \
  || { log "podman build failed"; exit 1; }
size=$(pm image inspect --format '{{.Size}}' "$tag")
log "built $tag in $((SECONDS - t0)) s, $((size / 1000000)) MB"
for old in $(pm images --format '{{.Repository}}:{{.Tag}}' "$cefc_image_repo" | grep ':src-' | grep -vx "$tag"); do
  pm rmi "$old" > /dev/null 2>&1 || true
done
echo "$tag"
