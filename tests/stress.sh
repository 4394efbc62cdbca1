#!/usr/bin/env bash
# Runs named ctest tests N times each beside busy loops (at normal priority, not niced),
# to show a timing-sensitive test passes under load, and keeps what each failed run left:
#   tests/stress.sh [-n N] [-b BUSY] [-o OUT] BUILD [TEST...]
#     N      runs per test (default 20)
#     BUSY   busy loops started beside the tests (default 2: one per core here)
#     OUT    where failed runs are kept (default /tmp/cefc-stress-<pid>)
#     TEST   a ctest test name (exact; see `ctest --test-dir BUILD -N`); none: every
#            name in tests/stress_tests.txt (the timing-sensitive tests, one a line)
# Each run has its own TMPDIR (OUT/<test>/<k>), so the test's temporary directory (which
# the integration tests keep on failure: the run's logs, records and summary) and
# ctest's output (ctest.log) stay there when the run fails; a passed run's are removed.
# Prints "<test>: P/N passed" per test and exits 1 unless every run passed. The busy
# loops are this script's children, stopped by pid on any exit.
# `make test-stress` runs it on the timing-sensitive tests (STRESS_TESTS in Makefile).
set -euo pipefail
runs=20 busy=2 out=/tmp/cefc-stress-$$
while getopts n:b:o: opt; do
  case $opt in
    n) runs=$OPTARG ;;
    b) busy=$OPTARG ;;
    o) out=$OPTARG ;;
    *) echo "usage: $0 [-n N] [-b BUSY] [-o OUT] BUILD [TEST...]" >&2; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
[ $# -ge 1 ] || { echo "usage: $0 [-n N] [-b BUSY] [-o OUT] BUILD [TEST...]" >&2; exit 2; }
build=$1
shift
if [ $# -eq 0 ]; then
  # shellcheck disable=SC2046
  set -- $(sed -e 's/#.*//' "$(dirname "$0")/stress_tests.txt")
fi
[ -f "$build/CTestTestfile.cmake" ] || { echo "$0: $build is not a configured build directory" >&2; exit 2; }

loops=()
stop_loops() {
  for p in "${loops[@]}"; do kill "$p" 2> /dev/null || true; done
  for p in "${loops[@]}"; do wait "$p" 2> /dev/null || true; done
  loops=()
}
trap stop_loops EXIT
trap 'exit 130' INT TERM
for ((b = 0; b < busy; b++)); do
  bash -c 'while :; do :; done' &
  loops+=($!)
done

mkdir -p "$out"
status=0
summary=()
for t in "$@"; do
  # ctest -R is a regex: the name exactly, with its regex characters escaped
  re="^$(printf '%s' "$t" | sed 's/[][\.*^$+?(){}|]/\\&/g')\$"
  if ! ctest --test-dir "$build" -N -R "$re" | grep -q "Total Tests: 1$"; then
    echo "$0: no test named $t in $build" >&2
    exit 2
  fi
  pass=0
  for ((k = 1; k <= runs; k++)); do
    d=$out/$t/$k
    mkdir -p "$d"
    t0=$(date +%s.%N)
    if TMPDIR=$d ctest --test-dir "$build" -R "$re" --output-on-failure --timeout 900 > "$d/ctest.log" 2>&1 \
       && ! grep -q "(Skipped)\|Not Run" "$d/ctest.log"; then
      pass=$((pass + 1))
      rm -rf "$d"
      printf '%s run %d: passed (%.0f s, load %s)\n' "$t" "$k" "$(echo "$(date +%s.%N) - $t0" | bc -l)" \
        "$(cut -d' ' -f1 /proc/loadavg)"
    else
      status=1
      printf '%s run %d: FAILED, kept in %s\n' "$t" "$k" "$d"
      grep -E "Failure|error|FAILED|Expected|Which is|actual" "$d/ctest.log" | head -20 | sed 's/^/    /'
    fi
  done
  rmdir "$out/$t" 2> /dev/null || true
  summary+=("$t: $pass/$runs passed beside $busy busy loops")
done
rmdir "$out" 2> /dev/null || true
printf '%s\n' "${summary[@]}"
exit $status
