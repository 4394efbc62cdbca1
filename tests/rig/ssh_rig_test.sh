#!/usr/bin/env bash
# The ssh rig (tests/rig/ssh_rig.sh) is what it claims: three hosts that answer over ssh
# from the operator with their own hostname, host key, /tmp and root home; the
# root namespace's interfaces are the same before and after; rig_down leaves no
# namespace, no sshd and no process of the rig behind. Root only, else skipped (77).
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
. "$here/ssh_rig.sh"
rig_require
fail() { echo "FAIL: $*"; exit 1; }
links_before=$(ip -o link show | sed 's/ qlen.*//' | sort)
trap rig_down EXIT
t0=$SECONDS
rig_up h0 h1 h2
echo "rig up in $((SECONDS - t0)) s: ${RIG_HOSTS[*]} on $RIG_NET.0/24"
for h in h0 h1 h2; do
  [ "$(rig_ssh "$h" hostname)" = "$h" ] || fail "$h: hostname is not $h"
  rig_ssh "$h" "echo $h > /tmp/who && touch ~/home-of-$h"
done
for h in h0 h1 h2; do
  [ "$(rig_ssh "$h" cat /tmp/who)" = "$h" ] || fail "$h: /tmp is not private"
  [ "$(rig_ssh "$h" 'ls ~')" = "home-of-$h" ] || fail "$h: root's home is not its own"
done
[ ! -e /tmp/who ] || [ "$(cat /tmp/who)" != h2 ] || fail "a host's /tmp is the root namespace's"
[ "$(awk '{print $3}' "$RIG_DIR/known_hosts" | sort -u | wc -l)" -eq 3 ] || fail "host keys are not one per host"
# Hosts reach each other (their own addresses), and the operator is not one of them.
rig_ssh h0 "ping -c1 -W2 ${RIG_ADDR[h2]} > /dev/null 2>&1 || bash -c 'exec 3<>/dev/tcp/${RIG_ADDR[h2]}/22'" \
  || fail "h0 does not reach h2"
[ "$(rig_op ip -o -4 addr show dev eth0 | awk '{print $4}')" = "$RIG_NET.2/24" ] || fail "operator's address"
! rig_op ip route get 8.8.8.8 > /dev/null 2>&1 || fail "the operator has a route out of the rig"
# scp works (OpenSSH 9 scp is SFTP).
echo payload > "$RIG_DIR/f"
rig_scp "$RIG_DIR/f" h1:/tmp/f && [ "$(rig_ssh h1 cat /tmp/f)" = payload ] || fail "scp to h1"
pids=("${RIG_SSHD_PID[@]}") dir=$RIG_DIR id=$RIG_ID
[ "$(ip -o link show | sed 's/ qlen.*//' | sort)" = "$links_before" ] || fail "root namespace's links changed"
rig_down
trap - EXIT
! ip netns list | grep -q "^$id-" || fail "namespaces left: $(ip netns list | grep "^$id-")"
for p in "${pids[@]}"; do ! kill -0 "$p" 2> /dev/null || fail "sshd $p still running"; done
[ ! -e "$dir" ] || fail "$dir left"
echo "OK: 3 ssh hosts (own hostname, host key, /tmp, home), root namespace untouched, nothing left"
