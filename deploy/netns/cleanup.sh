#!/bin/sh
# Removes what crashed cefc-netem runs left: every network namespace named
# cefc<RUN>_r<i> and the state files in /run/cefc-netem. TUN devices need no cleanup:
# they vanish with the router's fds. Never touches other namespaces or the host's
# interfaces. Usage: deploy/netns/cleanup.sh [RUN]   (no RUN: every run)
set -eu
[ "$(id -u)" -eq 0 ] || { echo "cleanup.sh: needs root" >&2; exit 1; }
run="${1:-}"
if [ -n "$run" ]; then
  pattern="^cefc${run}_r[0-9]+\$"
else
  pattern='^cefc[0-9a-z]{1,6}_r[0-9]+$'
fi
n=0
for ns in $(ip netns list 2>/dev/null | awk '{print $1}' | grep -E "$pattern" || true); do
  ip netns delete "$ns" && n=$((n + 1))
done
if [ -d /run/cefc-netem ]; then
  for f in /run/cefc-netem/*.json; do
    [ -e "$f" ] || continue
    r=$(basename "$f" .json)
    if [ -z "$run" ] || [ "$r" = "$run" ]; then
      # A live router of that run tears down by itself on SIGTERM.
      pid=$(sed -n 's/^ *"pid": *\([0-9]*\).*/\1/p' "$f")
      if [ -n "$pid" ] && [ "$(cat /proc/"$pid"/comm 2>/dev/null)" = cefc-netem ]; then
        kill -TERM "$pid" 2>/dev/null || true
      fi
      rm -f "$f" "$f.tmp"
    fi
  done
fi
echo "cleanup.sh: removed $n namespace(s)"
