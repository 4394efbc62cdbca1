#!/bin/sh
# A ctest command that passes only on the exit code it expects and the output it expects
# (ctest's PASS_REGULAR_EXPRESSION alone ignores the exit code; WILL_FAIL passes on any
# failure, a crash included):
#   tests/expect_exit.sh CODE [-m ERE]... -- COMMAND [ARG]...
# Runs COMMAND, prints its stdout and stderr, and exits 0 when it exited with CODE and
# every ERE (grep -E) matches a line of that output; else 1, naming what differed.
set -u
[ $# -ge 3 ] || { echo "usage: $0 CODE [-m ERE]... -- COMMAND [ARG]..." >&2; exit 2; }
want=$1
shift
pats=$(mktemp)
out=$(mktemp)
trap 'rm -f "$pats" "$out"' EXIT
while [ $# -gt 0 ] && [ "$1" != -- ]; do
  [ "$1" = -m ] && [ $# -ge 2 ] || { echo "$0: expected -m ERE or --, got '$1'" >&2; exit 2; }
  printf '%s\n' "$2" >> "$pats"
  shift 2
done
[ $# -ge 2 ] || { echo "$0: no command after --" >&2; exit 2; }
shift
"$@" > "$out" 2>&1
rc=$?
cat "$out"
status=0
if [ "$rc" -ne "$want" ]; then
  echo "expect_exit: $1 exited $rc, expected $want"
  status=1
fi
while IFS= read -r p; do
  grep -Eq -- "$p" "$out" || { echo "expect_exit: no line of the output matches: $p"; status=1; }
done < "$pats"
exit $status
