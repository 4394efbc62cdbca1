#!/usr/bin/env bash
# cefc outside its build tree (cmake/install.cmake), two ways:
#   package_test.sh BUILD_DIR install
#     `cmake --install` into an empty prefix: the five programs, the plotting scripts,
#     the scenarios, the units (ExecStart= naming that prefix), the headers only under
#     include/cefc/<lib> and spelled "cefc/<lib>/..." (no header reaches outside), the
#     CMake package; examples/ configured ON ITS OWN against that prefix
#     (find_package(cefc 0.2 CONFIG REQUIRED)), built, and every example's ctest passes;
#     at least one example links no Cyclone; the installed `cefc sim` finds its
#     installed scripts (figures made) and its trajectory equals the build tree's.
#   package_test.sh BUILD_DIR container
#     `cpack -G DEB`: cefc and libcefc-dev, Depends computed (naming Cyclone's library),
#     the version of the project and the build's commit in the description; then a clean
#     Debian 12 container from the local mmdebstrap base (no compiler, no source tree)
#     gets them with `apt-get install ./*.deb` (network only for that step, to Debian's
#     archive), and with --network none runs `cefc sim` and a lockstep `cefc run` of the
#     installed paper scenario: both trajectories equal the build tree's `cefc sim`
#     byte for byte. Skips (77) only where podman cannot run a container.
# Exit 1 naming what failed. Everything made here is removed on exit (the container and
# its image by the names made here).
set -euo pipefail
build=$(cd "$1" && pwd)
mode=$2
repo=$(cd "$(dirname "$0")/../.." && pwd)
tmp=$(mktemp -d)
fail() { echo "FAIL: $*"; exit 1; }
version=$(sed -n 's/^CMAKE_PROJECT_VERSION:STATIC=//p' "$build/CMakeCache.txt")
[ -n "$version" ] || fail "no CMAKE_PROJECT_VERSION in $build/CMakeCache.txt"
scenario=$repo/scenarios/paper.yaml
"$build/tools/cefc" sim "$scenario" --out "$tmp/ref" --no-figures > /dev/null \
  || fail "the build tree's cefc sim"

install_mode() {
  local p=$tmp/prefix
  cmake --install "$build" --prefix "$p" > "$tmp/install.log" || { cat "$tmp/install.log"; fail "cmake --install"; }
  for b in cefc cefc-agent cefc-plant cefc-netem cefc-dds-config; do
    [ -x "$p/bin/$b" ] || fail "bin/$b not installed"
  done
  local cm
  cm=$(dirname "$(find "$p" -name cefcConfig.cmake | head -1)")
  [ -f "$cm/cefcConfig.cmake" ] && [ -f "$cm/cefcConfigVersion.cmake" ] && [ -f "$cm/cefcTargets.cmake" ] \
    || fail "the CMake package (cefcConfig, version file, targets) is not installed"
  case $cm in "$p"/lib/*-linux-gnu/cmake/cefc) ;; *) fail "CMake package in $cm, not the multiarch libdir" ;; esac
  for f in share/cefc/scripts/plot_run.py share/cefc/scenarios/paper.yaml \
           lib/systemd/system/cefc-plant.service include/cefc/agent/chain_follower.hpp \
           include/cefc/core/laws.hpp share/doc/cefc/README.md share/cefc/slurm/submit-study.sh; do
    [ -e "$p/$f" ] || fail "$f not installed"
  done
  grep -q "^ExecStart=$p/bin/cefc-agent " "$p/lib/systemd/system/cefc-agent@.service" \
    || fail "the installed agent unit does not start $p/bin/cefc-agent"
  # Every project include of an installed header is spelled cefc/<lib>/, and resolves.
  local bad
  bad=$(grep -rnE --include='*.hpp' '#include "(agent|core|dds|idl|io|netem|plant|runtime|security|sim|tools)/' "$p/include" || true)
  [ -z "$bad" ] || fail "installed headers include outside include/cefc: $bad"
  # The examples, on their own, against the prefix only (not the source tree).
  local launcher=()
  command -v ccache > /dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  cmake -S "$repo/examples" -B "$tmp/ex" -DCMAKE_PREFIX_PATH="$p" -DCMAKE_BUILD_TYPE=Release \
        "${launcher[@]}" > "$tmp/ex.log" 2>&1 || { cat "$tmp/ex.log"; fail "examples/ does not configure against $p"; }
  cmake --build "$tmp/ex" -j 2 > "$tmp/exb.log" 2>&1 || { tail -30 "$tmp/exb.log"; fail "examples/ does not build against $p"; }
  ! grep -rqF --include=flags.make -e "$repo/" "$tmp/ex" || fail "examples/ compiled with the source tree on its include path"
  ctest --test-dir "$tmp/ex" --output-on-failure > "$tmp/ext.log" 2>&1 || { cat "$tmp/ext.log"; fail "an example failed"; }
  local n_ex no_dds=0
  n_ex=$(grep -cE "Test +#[0-9]+: .* Passed" "$tmp/ext.log" || true)
  [ "$n_ex" -ge 1 ] || fail "no example ran"
  for e in $(find "$tmp/ex" -maxdepth 2 -type f -executable -not -name '*.so*'); do
    [ "$(head -c 4 "$e" | tail -c 3)" = ELF ] || continue
    [[ $(readelf -d "$e") == *libddsc* ]] || no_dds=$((no_dds + 1))
  done
  [ "$no_dds" -ge 1 ] || fail "every example links Cyclone"
  # The installed front end with its installed scripts.
  "$p/bin/cefc" sim "$p/share/cefc/scenarios/paper.yaml" --out "$tmp/isim" > "$tmp/isim.log" 2>&1 \
    || { cat "$tmp/isim.log"; fail "the installed cefc sim"; }
  ls "$tmp"/isim/figures/*.png > /dev/null 2>&1 || fail "the installed cefc sim made no figures"
  cmp -s "$tmp/ref/trajectory.csv" "$tmp/isim/trajectory.csv" || fail "installed cefc sim differs from the build tree's"
  echo "OK: cmake --install: 5 programs, scripts, scenarios, units, headers under include/cefc, CMake package in ${cm#"$p"/};" \
       "examples/ on its own against the prefix: $n_ex example test(s) passed, $no_dds without Cyclone;" \
       "installed cefc sim = build tree's, figures made"
}

container_mode() {
  . "$repo/deploy/container/podman.sh"
  command -v podman > /dev/null || { echo "SKIP: podman is not installed (deploy/install-deps.sh installs it)"; exit 77; }
  local err
  err=$(pm info 2>&1 > /dev/null) || { echo "SKIP: podman cannot run here: $(echo "$err" | tail -1)"; exit 77; }
  (cd "$build" && cpack -G DEB -B "$tmp/pkg" > "$tmp/cpack.log" 2>&1) || { cat "$tmp/cpack.log"; fail "cpack -G DEB"; }
  local deb dev
  deb=$(ls "$tmp"/pkg/cefc_*.deb) || fail "no cefc_*.deb"
  dev=$(ls "$tmp"/pkg/libcefc-dev_*.deb) || fail "no libcefc-dev_*.deb"
  local depends
  depends=$(dpkg-deb -f "$deb" Depends)  # (no pipe into grep -q: pipefail and SIGPIPE)
  [[ $depends == *libddsc0debian* ]] || fail "cefc's Depends does not name Cyclone's library: $depends"
  [ "$(dpkg-deb -f "$deb" Version)" = "$version" ] || fail "package version $(dpkg-deb -f "$deb" Version) != $version"
  local commit
  commit=$(/usr/bin/python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["git_commit"])' \
           "$tmp/ref/summary.json" 2> /dev/null || true)
  local desc
  desc=$(dpkg-deb -f "$deb" Description)
  [ -n "$commit" ] && { [[ $desc == *"$commit"* ]] || fail "the description does not name commit $commit"; }
  dpkg-deb -c "$dev" > "$tmp/dev.list"
  grep -q 'cmake/cefc/cefcConfig.cmake' "$tmp/dev.list" || fail "libcefc-dev has no CMake package"
  local base
  id="cefct$$-pkg"   # global: the EXIT trap removes the container and image by this name
  base=$("$repo/deploy/container/base-image.sh")
  trap 'pm rm -f "$id" > /dev/null 2>&1 || true; pm rmi -f "localhost/$id:test" > /dev/null 2>&1 || true; rm -rf "$tmp"' EXIT
  pm run --name "$id" --network host "${cefc_ulimits[@]}" -v "$tmp/pkg:/pkg:ro" "$base" sh -c '
      set -e
      export DEBIAN_FRONTEND=noninteractive
      apt-get update -qq
      cd /pkg && apt-get install -y -qq --no-install-recommends ./*.deb > /tmp/apt.log
      for t in gcc g++ cc c++; do ! command -v $t > /dev/null || { echo "compiler $t present"; exit 1; }; done' \
    > "$tmp/apt.log" 2>&1 || { tail -20 "$tmp/apt.log"; fail "apt-get install ./*.deb in a clean Debian 12 container"; }
  pm commit -q "$id" "localhost/$id:test" > /dev/null
  pm rm -f "$id" > /dev/null
  mkdir -p "$tmp/out"
  pm run --rm --name "$id" --network none "${cefc_ulimits[@]}" -v "$tmp/out:/out" "localhost/$id:test" sh -c '
      set -e
      [ ! -e /src ] && [ ! -e /build ]
      cefc sim /usr/share/cefc/scenarios/paper.yaml --out /out/sim --no-figures > /out/sim.log 2>&1
      cefc run /usr/share/cefc/scenarios/paper.yaml --mode lockstep --out /out/run --no-figures > /out/run.log 2>&1' \
    || { cat "$tmp"/out/*.log 2> /dev/null | tail -30; fail "cefc sim / cefc run in the container"; }
  cmp -s "$tmp/ref/trajectory.csv" "$tmp/out/sim/trajectory.csv" || fail "the container's cefc sim differs from the build tree's"
  cmp -s "$tmp/ref/trajectory.csv" "$tmp/out/run/trajectory.csv" || fail "the container's lockstep cefc run differs from the build tree's cefc sim"
  echo "OK: cpack: $(basename "$deb"), $(basename "$dev"); Depends: $depends;" \
       "installed by apt in a clean Debian 12 container (no compiler, no source): cefc sim and lockstep cefc run" \
       "= the build tree's cefc sim ($(($(wc -l < "$tmp/ref/trajectory.csv") - 1)) rows, byte for byte)"
}

case $mode in
  install) trap 'rm -rf "$tmp"' EXIT; install_mode ;;
  container) container_mode ;;
  *) echo "usage: $0 BUILD_DIR install|container" >&2; exit 2 ;;
esac
