# tests/rig/slurm_rig.sh: a real single-node Slurm cluster for a test (sourced).
#
#   . tests/rig/slurm_rig.sh
#   slurm_require                # exit 77 (skip) unless root, munged, slurmctld, slurmd
#   trap slurm_down EXIT         # every daemon stopped by the pid slurm_up recorded
#   slurm_up                     # returns when the node is idle; exports SLURM_CONF
#   sbatch --wait ...            # the test's jobs
#
# slurm_up makes everything under SLURM_RIG_DIR (/var/tmp/cefc-slurm.XXXXXX): a munge
# key and munged on its own socket, pid and seed files; slurm.conf with this host's
# name as the one node (NodeAddr 127.0.0.1), free ports for slurmctld and slurmd,
# SlurmUser root, auth and credentials through that munged, state, spool, pid and log
# files under the directory, no cgroups (proctrack/linuxproc, task/none), no
# accounting; then `slurmctld -D` and `slurmd -D` in the background. Nothing of the
# machine's own Slurm or munge (/etc/slurm, /run/munge) is read or touched: the
# client commands find this cluster through SLURM_CONF. slurm_down stops slurmd,
# slurmctld and munged by pid (SIGTERM, then SIGKILL after 5 s), and every job step
# left of this cluster with them, and removes SLURM_RIG_DIR.
# Needs: root, slurm-wlm (22.05), munge.

SLURM_RIG_DIR="" SLURM_RIG_PIDS=()

slurm_require() {
  [ "$(id -u)" -eq 0 ] || { echo "SKIP: needs root (slurmd, munged)"; exit 77; }
  local p
  for p in munged mungekey slurmctld slurmd sbatch sinfo scontrol; do
    command -v "$p" > /dev/null || { echo "SKIP: $p missing (deploy/install-deps.sh)"; exit 77; }
  done
}

slurm_free_port() {  # a TCP port nothing listens on now
  /usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

slurm_conf() {  # slurm_conf HOST CTLD_PORT SLURMD_PORT
  local d=$SLURM_RIG_DIR
  cat > "$d/slurm.conf" <<EOF
ClusterName=cefct$$
SlurmctldHost=$1(127.0.0.1)
SlurmctldPort=$2
SlurmdPort=$3
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$d/munge/munge.socket
StateSaveLocation=$d/state
SlurmdSpoolDir=$d/spool
SlurmctldPidFile=$d/slurmctld.pid
SlurmdPidFile=$d/slurmd.pid
SlurmctldLogFile=$d/slurmctld.log
SlurmdLogFile=$d/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
JobAcctGatherType=jobacct_gather/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
MinJobAge=600
NodeName=$1 NodeAddr=127.0.0.1 CPUs=2 RealMemory=2000 State=UNKNOWN
PartitionName=cefc Nodes=$1 Default=YES MaxTime=INFINITE State=UP
EOF
}

# slurm_up: munged, slurmctld, slurmd; returns 0 once the node is idle (at most ~30 s).
slurm_up() {
  SLURM_RIG_DIR=$(mktemp -d -p /var/tmp cefc-slurm.XXXXXX)
  local d=$SLURM_RIG_DIR host i
  host=$(hostname -s)
  mkdir -p "$d/munge" "$d/state" "$d/spool"
  chmod 755 "$d" "$d/munge"  # munged wants its socket's folder not group/world writable
  mungekey --create --keyfile="$d/munge/munge.key" 2> /dev/null
  chmod 0600 "$d/munge/munge.key"
  munged -F --key-file="$d/munge/munge.key" --socket="$d/munge/munge.socket" \
    --pid-file="$d/munge/munged.pid" --seed-file="$d/munge/munged.seed" \
    --log-file="$d/munge/munged.log" --force < /dev/null > "$d/munge/munged.out" 2>&1 &
  SLURM_RIG_PIDS+=($!)
  for ((i = 0; i < 50; i++)); do [ -S "$d/munge/munge.socket" ] && break; sleep 0.1; done
  [ -S "$d/munge/munge.socket" ] || { echo "slurm_rig: munged did not start:" >&2; cat "$d/munge/munged.out" >&2; return 1; }
  slurm_conf "$host" "$(slurm_free_port)" "$(slurm_free_port)"
  export SLURM_CONF="$d/slurm.conf"
  slurmctld -D -f "$SLURM_CONF" < /dev/null > "$d/slurmctld.out" 2>&1 &
  SLURM_RIG_PIDS+=($!)
  slurmd -D -f "$SLURM_CONF" -N "$host" < /dev/null > "$d/slurmd.out" 2>&1 &
  SLURM_RIG_PIDS+=($!)
  for ((i = 0; i < 120; i++)); do
    [ "$(sinfo -h -N -o '%t' 2> /dev/null | head -1)" = idle ] && return 0
    sleep 0.25
  done
  echo "slurm_rig: the node is not idle after 30 s: $(sinfo -N 2>&1 | tail -1)" >&2
  tail -n 5 "$d"/slurmctld.log "$d"/slurmd.log >&2 2> /dev/null || true
  return 1
}

slurm_down() {
  local p i alive
  # This cluster's jobs (SLURM_CONF names it): cancelled, so slurmd ends their steps.
  [ -z "$SLURM_RIG_DIR" ] || { scancel --quiet --user=root 2> /dev/null && sleep 1; } || true
  # slurmd first (it ends its job steps), slurmctld, munged last.
  for ((i = ${#SLURM_RIG_PIDS[@]} - 1; i >= 0; i--)); do
    p=${SLURM_RIG_PIDS[i]}
    kill -TERM "$p" 2> /dev/null || continue
    for ((alive = 0; alive < 50; alive++)); do kill -0 "$p" 2> /dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2> /dev/null || true
    wait "$p" 2> /dev/null || true
  done
  SLURM_RIG_PIDS=()
  [ -z "$SLURM_RIG_DIR" ] || [ "${CEFC_RIG_KEEP:-0}" = 1 ] || rm -rf "$SLURM_RIG_DIR"
  SLURM_RIG_DIR=""
}
