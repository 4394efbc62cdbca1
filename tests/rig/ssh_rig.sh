# tests/rig/ssh_rig.sh: "machines" on one machine, for the tests that need several hosts
# reached over real ssh (sourced, not run).
#
#   . tests/rig/ssh_rig.sh
#   rig_require                  # exit 77 (skip) unless root, netns, sshd and ssh exist
#   trap rig_down EXIT           # every daemon stopped by pid, every namespace removed
#   rig_up h0 h1 h2              # one host per name
#   rig_ssh h1 'hostname'        # from the operator, over ssh: prints h1
#   rig_op CMD ARGS...           # a command on the operator (its own namespace)
#
# What rig_up makes, all named $RIG_ID-* (RIG_ID = cefcr<pid of the test>):
# - a bridge in a namespace of its own ($RIG_ID-br) and, per host, a network namespace
#   ($RIG_ID-<host>) with a veth to the bridge and the address $RIG_NET.<10+i>/24; the
#   operator is a namespace too ($RIG_ID-op, $RIG_NET.2). Both ends of every veth are
#   made inside these namespaces: the root namespace's interfaces are never touched, and
#   the bridge has no route anywhere else.
# - per host one sshd (`sshd -D`, started by `ip netns exec ... unshare --uts --mount`):
#   its own host key, hostname (the host's name, in its own UTS namespace) and a private
#   tmpfs on /tmp and its own root home (RIG_DIR/<host>/home bound on /root, in its own
#   mount namespace: the machine's ~/.bashrc is not run, what a tool leaves in ~ stays
#   with the host), as a separate machine has. Root logs in with the key the rig made
#   (no password, no PAM).
# - RIG_DIR (under /var/tmp, not /tmp: the hosts' /tmp is private, and what they share
#   must be outside it): the keys, each sshd's config and log (RIG_DIR/<host>/sshd.log),
#   and RIG_SSH_CONFIG, a client config with one `Host <name>` per host (so an ssh
#   target may be the host's name), the rig's key, its own known_hosts, BatchMode and
#   connection sharing (ControlMaster; about 0.7 s for a new connection, a few ms after).
# - RIG_ADDR[<host>]: each host's address; RIG_HOSTS: the names in order.
#
# rig_down stops each sshd by the pid rig_up recorded, then every process left in the
# rig's namespaces (sessions, shared ssh connections) by pid (`ip netns pids`), deletes
# the namespaces and RIG_DIR. It is idempotent and safe to call from a trap at any point.
# Needs: root, iproute2, util-linux (unshare), openssh-server, openssh-client.

RIG_ID=${RIG_ID:-cefcr$$}
RIG_DIR="" RIG_SSH_CONFIG="" RIG_NET="" RIG_HOSTS=()
declare -gA RIG_ADDR=() RIG_SSHD_PID=()

rig_log() { echo "ssh_rig: $*" >&2; }

rig_require() {
  [ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root (network namespaces, sshd)"; exit 77; }
  local p
  for p in /usr/sbin/sshd /usr/bin/ssh /usr/bin/ssh-keygen /usr/bin/unshare /usr/lib/openssh/sftp-server; do
    [ -x "$p" ] || { echo "SKIP: $p missing (deploy/install-deps.sh)"; exit 77; }
  done
  ip netns add "${RIG_ID}-probe" 2> /dev/null || { echo "SKIP: cannot create network namespaces"; exit 77; }
  ip netns del "${RIG_ID}-probe"
}

# rig_op CMD ARGS...: run on the operator.
rig_op() { ip netns exec "${RIG_ID}-op" "$@"; }

# rig_ssh HOST CMD...: the operator's ssh to HOST (stdin from /dev/null).
rig_ssh() { local h=$1; shift; rig_op ssh -n -F "$RIG_SSH_CONFIG" "$h" "$@"; }

# rig_scp ARGS...: the operator's scp with the rig's config.
rig_scp() { rig_op scp -q -F "$RIG_SSH_CONFIG" "$@"; }

rig_sshd_config() {  # rig_sshd_config HOST ADDRESS: writes RIG_DIR/HOST/sshd_config
  local h=$1 a=$2 d="$RIG_DIR/$1"
  cat > "$d/sshd_config" <<EOF
ListenAddress $a
HostKey $d/ssh_host_ed25519_key
PidFile $d/sshd.pid
AuthorizedKeysFile $RIG_DIR/authorized_keys
PermitRootLogin prohibit-password
PasswordAuthentication no
KbdInteractiveAuthentication no
UsePAM no
StrictModes no
PrintMotd no
AcceptEnv LANG LC_*
Subsystem sftp /usr/lib/openssh/sftp-server
EOF
}

rig_client_config() {  # writes RIG_SSH_CONFIG: one Host entry per host, then defaults
  local h
  : > "$RIG_SSH_CONFIG"
  for h in "${RIG_HOSTS[@]}"; do printf 'Host %s\n  HostName %s\n' "$h" "${RIG_ADDR[$h]}" >> "$RIG_SSH_CONFIG"; done
  cat >> "$RIG_SSH_CONFIG" <<EOF
Host *
  User root
  IdentityFile $RIG_DIR/id_ed25519
  IdentitiesOnly yes
  UserKnownHostsFile $RIG_DIR/known_hosts
  StrictHostKeyChecking accept-new
  BatchMode yes
  ConnectTimeout 5
  ControlMaster auto
  ControlPath $RIG_DIR/cm-%C
  ControlPersist 300
  LogLevel ERROR
EOF
}

rig_link() {  # rig_link NS VETH ADDRESS: NS on the bridge as ADDRESS/24
  local ns=$1 v=$2 a=$3 br="${RIG_ID}-br"
  ip netns add "$ns"
  ip -n "$ns" link set lo up
  ip -n "$br" link add "$v" type veth peer name eth0 netns "$ns"
  ip -n "$br" link set "$v" master br0
  ip -n "$br" link set "$v" up
  ip -n "$ns" addr add "$a/24" dev eth0
  ip -n "$ns" link set eth0 up
}

rig_start_sshd() {  # rig_start_sshd HOST
  local h=$1 d="$RIG_DIR/$1"
  # The pid is sshd's: ip netns exec, unshare and sh each exec the next.
  ip netns exec "${RIG_ID}-$h" unshare --uts --mount --propagation private \
    sh -c "mount -t tmpfs tmpfs /tmp && mount --bind $d/home /root && hostname $h &&
           exec /usr/sbin/sshd -D -f $d/sshd_config -E $d/sshd.log" \
    < /dev/null > "$d/sshd.out" 2>&1 &
  RIG_SSHD_PID[$h]=$!
}

rig_wait_ssh() {  # rig_wait_ssh HOST: until HOST answers over ssh (at most ~15 s)
  local h=$1 i
  for ((i = 0; i < 60; i++)); do
    rig_ssh "$h" true 2> /dev/null && return 0
    kill -0 "${RIG_SSHD_PID[$h]}" 2> /dev/null || break
    sleep 0.25
  done
  rig_log "host $h does not answer over ssh; its sshd log:"
  cat "$RIG_DIR/$h/sshd.log" "$RIG_DIR/$h/sshd.out" >&2 2> /dev/null || true
  return 1
}

# rig_up HOST...: the bridge, the operator and one sshd per HOST (names [a-z0-9], at
# most 9 characters); returns when every host answers over ssh.
rig_up() {
  [ $# -ge 1 ] || { rig_log "rig_up: no hosts"; return 2; }
  RIG_DIR=$(mktemp -d -p /var/tmp cefc-rig.XXXXXX)
  chmod 755 "$RIG_DIR"
  RIG_SSH_CONFIG="$RIG_DIR/ssh_config"
  RIG_NET="10.231.$((RANDOM % 250 + 1))"
  mkdir -p /run/sshd
  ssh-keygen -q -t ed25519 -N '' -C "cefc-rig operator" -f "$RIG_DIR/id_ed25519"
  cp "$RIG_DIR/id_ed25519.pub" "$RIG_DIR/authorized_keys"
  local br="${RIG_ID}-br" i=0 h
  ip netns add "$br"
  ip -n "$br" link set lo up
  ip -n "$br" link add br0 type bridge
  ip -n "$br" link set br0 up
  rig_link "${RIG_ID}-op" vop "$RIG_NET.2"
  for h in "$@"; do
    [[ "$h" =~ ^[a-z0-9]{1,9}$ ]] || { rig_log "rig_up: host name '$h' (use [a-z0-9], at most 9)"; return 2; }
    RIG_HOSTS+=("$h") RIG_ADDR[$h]="$RIG_NET.$((10 + i))"
    mkdir -p "$RIG_DIR/$h/home"
    ssh-keygen -q -t ed25519 -N '' -C "cefc-rig $h" -f "$RIG_DIR/$h/ssh_host_ed25519_key"
    rig_link "${RIG_ID}-$h" "v$i" "${RIG_ADDR[$h]}"
    rig_sshd_config "$h" "${RIG_ADDR[$h]}"
    rig_start_sshd "$h"
    i=$((i + 1))
  done
  rig_client_config
  for h in "${RIG_HOSTS[@]}"; do rig_wait_ssh "$h" || return 1; done
}

rig_kill_pids() {  # rig_kill_pids SIGNAL PID...: each pid that is still there
  local s=$1 p; shift
  for p in "$@"; do kill "-$s" "$p" 2> /dev/null || true; done
}

rig_down() {
  local h ns pids=() i
  for h in "${!RIG_SSHD_PID[@]}"; do rig_kill_pids TERM "${RIG_SSHD_PID[$h]}"; done
  local all=()
  for ns in $(ip netns list 2> /dev/null | awk '{print $1}' | grep "^${RIG_ID}-" || true); do all+=("$ns"); done
  for ns in "${all[@]+"${all[@]}"}"; do pids+=($(ip netns pids "$ns" 2> /dev/null || true)); done
  [ ${#pids[@]} -eq 0 ] || rig_kill_pids TERM "${pids[@]}"
  for ((i = 0; i < 30; i++)); do  # up to 3 s for them to go, then SIGKILL
    local left=()
    for ns in "${all[@]+"${all[@]}"}"; do left+=($(ip netns pids "$ns" 2> /dev/null || true)); done
    [ ${#left[@]} -gt 0 ] || break
    [ "$i" -lt 29 ] || rig_kill_pids KILL "${left[@]}"
    sleep 0.1
  done
  for h in "${!RIG_SSHD_PID[@]}"; do wait "${RIG_SSHD_PID[$h]}" 2> /dev/null || true; done
  for ns in "${all[@]+"${all[@]}"}"; do ip netns del "$ns" 2> /dev/null || true; done
  [ -z "$RIG_DIR" ] || [ "${CEFC_RIG_KEEP:-0}" = 1 ] || rm -rf "$RIG_DIR"
  RIG_SSHD_PID=() RIG_HOSTS=() RIG_ADDR=()
}
