# shellcheck shell=sh
# Shared set-up of the bench scripts, sourced (POSIX sh) after `root` is set to the
# repository:   . "$root/bench/lib.sh"
#   bench_init PROG [BUILD] [DEFAULT_BUILD]
#       build (absolute; relative paths are taken from root; default root/build-bench),
#       cefc (checked executable, else "PROG: build ... first" and exit 1),
#       CEFC_AGENT / CEFC_PLANT exported for `cefc run`, dir (a fresh mktemp -d), and
#       the traps: on EXIT bench_cleanup, on INT / TERM exit 130.
#   bench_pid   the one background process a bench starts (empty when none); bench_cleanup
#       stops it (SIGTERM, then waits for it), calls bench_on_exit if the script defined
#       it, and removes dir.
#   bench_chain_yaml N LAW REFERENCE DURATION EVERY
#       prints a `chain: {n: N}` scenario (delayed reading, v_max 1 m/s, dt 0.01 s,
#       threshold 0.05 m) with that law and reference (YAML flow text), duration [s] and
#       record.every.
bench_pid=

bench_init() {
  bench_prog=$1
  build=${2:-${3:-$root/build-bench}}
  case $build in /*) ;; *) build=$root/$build ;; esac
  cefc=$build/tools/cefc
  [ -x "$cefc" ] || { echo "$bench_prog: build $cefc first" >&2; exit 1; }
  export CEFC_AGENT="$build/agent_dds/cefc-agent" CEFC_PLANT="$build/plant/cefc-plant"
  dir=$(mktemp -d)
  trap bench_cleanup EXIT
  trap 'exit 130' INT TERM
}

bench_stop_pid() {
  if [ -n "$bench_pid" ]; then kill "$bench_pid" 2> /dev/null || true; wait "$bench_pid" 2> /dev/null || true; fi
  bench_pid=
}

bench_cleanup() {
  bench_stop_pid
  if command -v bench_on_exit > /dev/null 2>&1; then bench_on_exit; fi
  rm -rf "$dir"
}

bench_chain_yaml() {
  cat <<YAML
chain: {n: $1}
reference: $3
law: $2
reading: delayed
limits: {v_max: 1.0}
time: {dt: 0.01, duration: $4}
metrics: {threshold: 0.05}
record: {every: $5}
YAML
}
