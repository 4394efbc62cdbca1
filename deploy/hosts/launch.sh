#!/usr/bin/env bash
# deploy/hosts/launch.sh: one cefc run spread over several machines.
#
#   launch.sh [options] INVENTORY.txt|INVENTORY.yaml SCENARIO.yaml
#
# For every host of the inventory it generates the host's Cyclone config with
# cefc-dds-config (NetworkInterface = the host's address, AllowMulticast false, every
# host in Peers, ParticipantIndex auto with MaxAutoParticipantIndex covering the busiest
# host), copies config and scenario to the host, starts cefc-plant and the cefc-agent
# processes over ssh, waits until they announced readiness over DDS (`cefc wait-ready`
# on the plant's host; the plant itself reads the agents' announcements, so nothing is
# relayed between hosts), waits for the plant's stop
# tick, copies each host's records into OUT/hosts/<host>/ and ends with `cefc collect
# OUT --records OUT/hosts` (the local cefc): OUT/trajectory.csv, summary.json, report.md
# and figures/, the results directory `cefc run` writes (docs/reference/results.md). Ctrl-C (or
# any failure) stops every process by the pid it recorded on its host (`ssh host kill
# -TERM PID`) and still collects what was recorded.
#
# Inventory, text form: one host per line, `#` comments,
#   HOST  ADDRESS  ROBOTS  [SSH_TARGET]
#   pc0   192.168.10.10  plant
#   pc1   192.168.10.11  1,2        robot@pc1.lan
# ROBOTS: comma list of robot ids 1..n, with the token `plant` on exactly one host
# (the plant serves every robot and plays robot 0). SSH_TARGET defaults to HOST.
# YAML form (needs /usr/bin/python3 with python3-yaml on the launching machine):
#   domain: 42            # optional, --domain wins
#   hosts:
#     - {host: pc0, address: 192.168.10.10, robots: [plant]}
#     - {host: pc1, address: 192.168.10.11, robots: [1, 2], ssh: robot@pc1.lan}
#
# Options:
#   --out DIR            local results directory (default ./cefc-hosts-<time>)
#   --domain D           DDS domain id (default: inventory's, else 42). Ports:
#                        7400 + 250 D + {0,1,10+2i,11+2i}; avoid 102-214 on Linux
#   --mode M             lockstep (default) | realtime
#   --set k=v            scenario override for every process (repeatable)
#   --tag T              Cyclone Discovery/Tag (separates experiments on one domain)
#   --keystore DIR       DDS Security: DIR made by `cefc keys` (enclaves plant, robot_<i>);
#                        each process gets its own config (--keystore --enclave) and
#                        only its enclave is copied to its host (REMOTE_DIR/keys/)
#   --bin-dir DIR        where cefc-agent, cefc-plant (and cefc, on the plant's host) are
#                        on the hosts (default: PATH);
#                        a CMake build tree is accepted in --local-netns mode
#   --dds-config-bin F   the local cefc-dds-config (default: --bin-dir's, PATH, ../../build*/tools)
#   --cefc-bin F         the local cefc, which checks the scenario first (`cefc sim --check`)
#                        (default: --bin-dir's, PATH, ../../build*/tools) and ends
#                        with `cefc collect`
#   --no-figures         `cefc collect --no-figures`
#   --remote-dir DIR     working directory on every host (default /tmp/cefc-<run>)
#   --ssh-opt OPT        extra ssh/scp option (repeatable), e.g. --ssh-opt -i --ssh-opt key
#                        or --ssh-opt -F --ssh-opt CONFIG; they come before the defaults
#                        (-o BatchMode=yes -o ConnectTimeout=10), so they win
#   --start-timeout S    plant's wait for every agent (default 60)
#   --timeout S          whole run, wall clock (default 0: none)
#   --dry-run            print every command, run nothing
#   --local-netns        test mode (root): each host is a network namespace with a veth
#                        to a private bridge namespace; nothing touches the host's
#                        interfaces; addresses must be 10.x.y.z in one /24
#   --keep-netns         with --local-netns: leave the namespaces (debugging)
# Before it starts anything it checks: the scenario with the --set overrides is valid
# (`cefc sim --check` on this machine: the same errors as `cefc sim`); the inventory runs
# the plant on exactly one host and each robot 1..n of the scenario on exactly one host;
# every host answers over ssh and has the programs it runs (command -v on the host).
# Exit: 0 when every process exited 0 and `cefc collect` made the results (figures
# included, unless --no-figures); 1 otherwise;
# 2 bad usage, inventory or scenario, or a pre-check failed (nothing was started);
# 130 interrupted.
set -euo pipefail

prog=launch.sh
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
repo=$(cd "$here/../.." && pwd)

die() { echo "$prog: $*" >&2; exit 2; }
log() { echo "$prog: $*" >&2; }
usage() { sed -n '2,/^set -euo/p' "${BASH_SOURCE[0]}" | sed '$d; s/^# \{0,1\}//'; }

out="" domain="" mode=lockstep tag="" keystore="" bin_dir="" dds_bin="" cefc_bin="" remote_dir="" no_figures=0
start_timeout=60 timeout=0 dry=0 local_netns=0 keep_netns=0
sets=() ssh_opts=() pos=()
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) usage; exit 0 ;;
    --out) out=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --set) sets+=("$2"); shift 2 ;;
    --tag) tag=$2; shift 2 ;;
    --keystore) keystore=$2; shift 2 ;;
    --bin-dir) bin_dir=$2; shift 2 ;;
    --dds-config-bin) dds_bin=$2; shift 2 ;;
    --cefc-bin) cefc_bin=$2; shift 2 ;;
    --no-figures) no_figures=1; shift ;;
    --remote-dir) remote_dir=$2; shift 2 ;;
    --ssh-opt) ssh_opts+=("$2"); shift 2 ;;
    --start-timeout) start_timeout=$2; shift 2 ;;
    --timeout) timeout=$2; shift 2 ;;
    --dry-run) dry=1; shift ;;
    --local-netns) local_netns=1; shift ;;
    --keep-netns) keep_netns=1; shift ;;
    --) shift; pos+=("$@"); break ;;
    -*) die "unknown option $1 (see --help)" ;;
    *) pos+=("$1"); shift ;;
  esac
done
# After the --ssh-opt ones: ssh takes the first value it is given for an option.
ssh_opts+=(-o BatchMode=yes -o ConnectTimeout=10)
[ ${#pos[@]} -eq 2 ] || die "expected INVENTORY and SCENARIO (see --help)"
inventory=${pos[0]} scenario=${pos[1]}
[ -r "$inventory" ] || die "inventory $inventory: cannot read"
[ -r "$scenario" ] || die "scenario $scenario: cannot read"
[ -z "$keystore" ] || [ -d "$keystore/enclaves" ] || die "--keystore $keystore: no enclaves/ (make it with cefc keys)"
case "$mode" in lockstep|realtime) ;; *) die "--mode $mode (allowed: lockstep, realtime)" ;; esac
[[ "$start_timeout" =~ ^[0-9]+$ && "$start_timeout" -gt 0 ]] || die "--start-timeout $start_timeout (integer seconds > 0)"
[[ "$timeout" =~ ^[0-9]+$ ]] || die "--timeout $timeout (integer seconds >= 0)"

# ---------------------------------------------------------------- local tools, scenario
bin() {  # path of executable $1 (subfolder $2 in a build tree) on the hosts
  if [ -z "$bin_dir" ]; then echo "$1"
  elif [ -f "$bin_dir/CMakeCache.txt" ]; then echo "$(cd "$bin_dir" && pwd)/$2/$1"
  else echo "$bin_dir/$1"; fi
}
local_tool() {  # local_tool NAME SUBDIR OPTION: this machine's NAME (--bin-dir, PATH, ../../build*)
  local f=""
  if [ -n "$bin_dir" ] && [ -x "$(bin "$1" "$2")" ]; then f=$(bin "$1" "$2")
  elif command -v "$1" > /dev/null; then f=$(command -v "$1")
  else f=$(ls -t "$repo"/build*/"$2/$1" 2> /dev/null | head -1 || true); fi
  [ -n "$f" ] || die "$1 not found on this machine (give $3)"
  echo "$f"
}
[ -n "$dds_bin" ] || dds_bin=$(local_tool cefc-dds-config tools --dds-config-bin)
[ -n "$cefc_bin" ] || cefc_bin=$(local_tool cefc tools --cefc-bin)
set_args=()
for s in "${sets[@]+"${sets[@]}"}"; do set_args+=(--set "$s"); done
# The scenario with the --set overrides, checked as `cefc sim` checks it (the same
# errors); its n is what the inventory must cover.
check_out=$("$cefc_bin" sim "$scenario" "${set_args[@]+"${set_args[@]}"}" --check 2>&1) || {
  printf '%s\n' "$check_out" | sed 's/^cefc: //' >&2; die "scenario $scenario is not valid (see above)"; }
[[ "$check_out" =~ n\ =\ ([0-9]+)\ robots ]] || die "unexpected answer of $cefc_bin sim --check: $check_out"
n=${BASH_REMATCH[1]}

# ---------------------------------------------------------------- inventory
hosts=() addrs=() robots=() targets=()
inv_domain=""
inventory_lines() {
  case "$inventory" in
    *.yaml|*.yml)
      /usr/bin/python3 - "$inventory" <<'EOF' || die "inventory $inventory: not readable as YAML (needs python3-yaml; or use the text form)"
import sys, yaml
d = yaml.safe_load(open(sys.argv[1]))
if not isinstance(d, dict) or not isinstance(d.get("hosts"), list):
    sys.exit("expected a map with a 'hosts' list")
if "domain" in d:
    print("domain", d["domain"])
for h in d["hosts"]:
    r = h.get("robots", [])
    r = r if isinstance(r, list) else [r]
    print("host", h["host"], h["address"], ",".join(str(x) for x in r) or "-", h.get("ssh", h["host"]))
EOF
      ;;
    *) sed -e 's/#.*//' "$inventory" | awk 'NF { print "host", $1, $2, $3, (NF >= 4 ? $4 : $1) }' ;;
  esac
}
while read -r kind a b c d; do
  case "$kind" in
    domain) inv_domain=$a ;;
    host) hosts+=("$a"); addrs+=("$b"); robots+=("$c"); targets+=("$d") ;;
  esac
done < <(inventory_lines)
nh=${#hosts[@]}
[ "$nh" -ge 1 ] || die "inventory $inventory: no hosts"
domain=${domain:-${inv_domain:-42}}
[[ "$domain" =~ ^[0-9]+$ && "$domain" -le 230 ]] || die "--domain $domain (integer in [0, 230])"
if [ "$domain" -ge 102 ] && [ "$domain" -le 214 ]; then
  log "warning: domain $domain: its ports fall in Linux's ephemeral range 32768-60999"
fi

is_ipv4() { [[ "$1" =~ ^([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3})\.([0-9]{1,3})$ ]] &&
  [ "${BASH_REMATCH[1]}" -le 255 ] && [ "${BASH_REMATCH[2]}" -le 255 ] &&
  [ "${BASH_REMATCH[3]}" -le 255 ] && [ "${BASH_REMATCH[4]}" -le 255 ]; }

plant_host=-1 procs_max=1
declare -A robot_host=()
for ((h = 0; h < nh; h++)); do
  [[ "${hosts[h]}" =~ ^[A-Za-z0-9_.-]+$ ]] || die "inventory: host name '${hosts[h]}' (use [A-Za-z0-9_.-])"
  is_ipv4 "${addrs[h]}" || die "inventory: host ${hosts[h]}: address '${addrs[h]}' is not IPv4"
  np=0
  IFS=, read -r -a items <<< "${robots[h]}"
  for r in "${items[@]}"; do
    case "$r" in
      -|"") ;;
      plant) [ "$plant_host" -lt 0 ] || die "inventory: plant on ${hosts[plant_host]} and ${hosts[h]} (one plant)"
             plant_host=$h; np=$((np + 1)) ;;
      *) [[ "$r" =~ ^[1-9][0-9]*$ ]] || die "inventory: host ${hosts[h]}: robot '$r' (ids 1..n or 'plant')"
         [ -z "${robot_host[$r]:-}" ] || die "inventory: robot $r on two hosts"
         robot_host[$r]=$h; np=$((np + 1)) ;;
    esac
  done
  [ "$np" -le "$procs_max" ] || procs_max=$np
done
[ "$plant_host" -ge 0 ] || die "inventory: no host runs the plant (add 'plant' to one host's robots)"
for r in "${!robot_host[@]}"; do
  [ "$r" -le "$n" ] || die "inventory: robot $r on host ${hosts[${robot_host[$r]}]}, but the scenario has robots 1..$n"
done
for ((r = 1; r <= n; r++)); do
  [ -n "${robot_host[$r]:-}" ] || die "inventory: robot $r is on no host (the scenario has robots 1..$n: each on one host)"
done

run_id=$(od -An -N3 -tx1 /dev/urandom | tr -d ' \n')
out=${out:-./cefc-hosts-$(date +%Y%m%d-%H%M%S)}
remote_dir=${remote_dir:-/tmp/cefc-$run_id}

# ---------------------------------------------------------------- transport
# remote H CMD: run a shell command on host H (ssh, or ip netns exec in test mode).
# start_bg H NAME CMD: start a long-running process on H, recording its pid in
# REMOTE/NAME.pid there; the local handle (ssh or ip netns exec) is waited for its code.
# push H LOCAL REMOTE / pull H REMOTE LOCAL: copy files.
q() { local s; s=$(printf '%q ' "$@"); printf '%s' "${s% }"; }
show() { printf '+ %s\n' "$*"; }
rdir() { if [ "$local_netns" -eq 1 ]; then echo "$lroot/${hosts[$1]}"; else echo "$remote_dir"; fi; }
ns_of() { echo "cefcd${run_id}_h$1"; }

remote() {
  local h=$1; shift
  if [ "$local_netns" -eq 1 ]; then
    [ "$dry" -eq 1 ] && { show "ip netns exec $(ns_of "$h") sh -c '$*'"; return 0; }
    ip netns exec "$(ns_of "$h")" sh -c "$*"
  else
    [ "$dry" -eq 1 ] && { show "ssh $(q "${ssh_opts[@]}") ${targets[h]} '$*'"; return 0; }
    ssh -n "${ssh_opts[@]}" "${targets[h]}" "$*"
  fi
}
push() {
  local h=$1 src=$2 dst=$3
  if [ "$local_netns" -eq 1 ]; then
    [ "$dry" -eq 1 ] && { show "cp $(q "$src" "$dst")"; return 0; }
    cp "$src" "$dst"
  else
    [ "$dry" -eq 1 ] && { show "scp -q $(q "${ssh_opts[@]}" "$src") ${targets[h]}:$dst"; return 0; }
    scp -q "${ssh_opts[@]}" "$src" "${targets[h]}:$dst"
  fi
}
pull() {
  local h=$1 src=$2 dst=$3
  if [ "$local_netns" -eq 1 ]; then
    [ "$dry" -eq 1 ] && { show "cp -r $src/. $dst/"; return 0; }
    cp -r "$src/." "$dst/"
  elif command -v rsync > /dev/null; then
    [ "$dry" -eq 1 ] && { show "rsync -a -e 'ssh ${ssh_opts[*]}' ${targets[h]}:$src/ $dst/"; return 0; }
    rsync -a -e "ssh ${ssh_opts[*]}" "${targets[h]}:$src/" "$dst/"
  else
    [ "$dry" -eq 1 ] && { show "scp -q -r $(q "${ssh_opts[@]}") ${targets[h]}:$src/. $dst/"; return 0; }
    scp -q -r "${ssh_opts[@]}" "${targets[h]}:$src/." "$dst/"
  fi
}

names=() name_host=() local_pids=() codes=()
start_bg() {
  local h=$1 name=$2 cmd=$3 d
  d=$(rdir "$h")
  # exec keeps the pid the wrapper recorded: the pid file names the process itself.
  local wrapped="cd $(q "$d") && echo \$\$ > $name.pid && exec $cmd > logs/$name.log 2>&1"
  names+=("$name"); name_host+=("$h"); codes+=("")
  if [ "$dry" -eq 1 ]; then
    remote "$h" "$wrapped"
    local_pids+=(0)
    return 0
  fi
  # setsid: Ctrl-C reaches this script only; the trap stops the processes in order.
  if [ "$local_netns" -eq 1 ]; then
    setsid ip netns exec "$(ns_of "$h")" sh -c "$wrapped" < /dev/null &
  else
    setsid ssh -n "${ssh_opts[@]}" "${targets[h]}" "$wrapped" < /dev/null &
  fi
  local_pids+=($!)
}

stop_all() {  # SIGTERM by recorded pid on every host, then reap the local handles
  local j
  [ "$dry" -eq 0 ] || show "# on Ctrl-C, a failure or a process left after the plant's end:"
  for ((j = 0; j < ${#names[@]}; j++)); do
    [ -z "${codes[j]}" ] || continue
    remote "${name_host[j]}" "cd $(q "$(rdir "${name_host[j]}")") && [ -f ${names[j]}.pid ] && kill -TERM \$(cat ${names[j]}.pid) 2>/dev/null; true" || true
  done
  [ "$dry" -eq 1 ] && return 0
  local deadline=$((SECONDS + 6))
  for ((j = 0; j < ${#names[@]}; j++)); do
    [ -z "${codes[j]}" ] || continue
    while kill -0 "${local_pids[j]}" 2> /dev/null && [ $SECONDS -lt $deadline ]; do sleep 0.1; done
    if kill -0 "${local_pids[j]}" 2> /dev/null; then
      remote "${name_host[j]}" "cd $(q "$(rdir "${name_host[j]}")") && kill -KILL \$(cat ${names[j]}.pid) 2>/dev/null; true" || true
    fi
    local c=0
    wait "${local_pids[j]}" 2> /dev/null || c=$?
    codes[j]=$c
  done
}

# ---------------------------------------------------------------- netns test mode
lroot="" br_ns=""
netns_setup() {
  br_ns="cefcd${run_id}_br"
  local prefix=""
  for ((h = 0; h < nh; h++)); do
    [[ "${addrs[h]}" =~ ^10\. ]] || die "--local-netns: address ${addrs[h]} of ${hosts[h]} is not 10.x.y.z"
    [ -z "$prefix" ] || [ "${addrs[h]%.*}" = "$prefix" ] || die "--local-netns: addresses must share one /24"
    prefix=${addrs[h]%.*}
  done
  local cmds=("ip netns add $br_ns" "ip -n $br_ns link set lo up"
              "ip -n $br_ns link add br0 type bridge" "ip -n $br_ns link set br0 up")
  for ((h = 0; h < nh; h++)); do
    local ns; ns=$(ns_of "$h")
    # Both veth ends are created inside namespaces of this run: the host's own
    # namespace never sees an interface, an address or a packet of the test.
    cmds+=("ip netns add $ns" "ip -n $ns link set lo up"
           "ip -n $br_ns link add p$h type veth peer name eth0 netns $ns"
           "ip -n $br_ns link set p$h master br0" "ip -n $br_ns link set p$h up"
           "ip -n $ns addr add ${addrs[h]}/24 dev eth0" "ip -n $ns link set eth0 up")
  done
  local c
  for c in "${cmds[@]}"; do
    if [ "$dry" -eq 1 ]; then show "$c"; else $c; fi
  done
}
netns_teardown() {
  [ -n "$br_ns" ] || return 0
  [ "$keep_netns" -eq 0 ] || { log "keeping namespaces cefcd${run_id}_*"; return 0; }
  local ns
  for ns in $(ip netns list 2> /dev/null | awk '{print $1}' | grep "^cefcd${run_id}_" || true); do
    ip netns del "$ns" 2> /dev/null || true
  done
  br_ns=""
}

# ---------------------------------------------------------------- run
# OUT/hosts/<host>/ -> the results directory: `cefc collect` (scenario and --set as the
# processes had them; exit 1 when a record is missing or torn, naming it).
collect_results() {
  local args=("$out" --records "$out/hosts" --scenario "$out/scenario.yaml" "${set_args[@]+"${set_args[@]}"}")
  [ "$no_figures" -eq 0 ] || args+=(--no-figures)
  if [ "$dry" -eq 1 ]; then show "$(q "$cefc_bin" collect "${args[@]}")"; return 0; fi
  "$cefc_bin" collect "${args[@]}"
}
collect() {  # each host's out/ and logs/ into OUT/hosts/<host>/
  local h d l rc=0
  for ((h = 0; h < nh; h++)); do
    d=$(rdir "$h") l="$out/hosts/${hosts[h]}"
    [ "$dry" -eq 1 ] || mkdir -p "$l/logs"
    pull "$h" "$d/out" "$l" || { log "collect from ${hosts[h]} failed"; rc=1; }
    pull "$h" "$d/logs" "$l/logs" || true
  done
  return $rc
}

finished=0 interrupted=0
cleanup() {
  local rc=$?
  trap - EXIT INT TERM HUP
  if [ "$finished" -eq 0 ]; then
    stop_all || true
    # What was recorded until the interruption is still worth having.
    [ "$dry" -eq 1 ] || [ ${#names[@]} -eq 0 ] || { collect 2> /dev/null && collect_results > /dev/null; } || true
  fi
  [ "$dry" -eq 1 ] || [ "$local_netns" -eq 0 ] || netns_teardown
  [ "$interrupted" -eq 0 ] || exit 130
  exit "$rc"
}
on_signal() { interrupted=1; log "interrupted: stopping every process"; exit 130; }
trap cleanup EXIT
trap on_signal INT TERM HUP

if [ "$local_netns" -eq 1 ]; then
  [ "$dry" -eq 1 ] || [ "$(id -u)" -eq 0 ] || die "--local-netns needs root (network namespaces)"
  [ -n "$bin_dir" ] || die "--local-netns needs --bin-dir (a build tree or a bin directory)"
fi

# Before anything starts: every host answers (over ssh) and has the programs it runs.
host_needs() {  # the programs host $1 runs
  [ "$1" -ne "$plant_host" ] || { bin cefc-plant plant; bin cefc tools; }
  for ((r = 1; r <= n; r++)); do
    [ "${robot_host[$r]}" -ne "$1" ] || { bin cefc-agent agent_dds; return 0; }
  done
}
precheck_host() {  # precheck_host H: nothing on stdout when H is fine, else the problem
  local b probe="" err
  for b in $(host_needs "$1"); do probe+="command -v $(q "$b") > /dev/null || echo \"$b: not found\"; "; done
  if [ "$local_netns" -eq 1 ]; then sh -c "$probe"; return 0; fi
  err=$(remote "$1" "${probe:-true}" 2>&1) || {
    echo "does not answer over ssh (${targets[$1]}): $(printf '%s' "$err" | tail -1)"; return 0; }
  [ -z "$err" ] || printf '%s\n' "$err"
}
precheck_hosts() {  # all hosts at once (each ssh call can take a second)
  local pc h bad=0
  pc=$(mktemp -d)
  for ((h = 0; h < nh; h++)); do precheck_host "$h" > "$pc/$h" 2>&1 & done
  wait
  for ((h = 0; h < nh; h++)); do
    [ -s "$pc/$h" ] || continue
    bad=1
    while IFS= read -r l; do log "host ${hosts[h]}: $l"; done < "$pc/$h"
  done
  rm -rf "$pc"
  [ "$bad" -eq 0 ] || die "pre-checks failed (nothing was started)"
  log "pre-checks: scenario valid (n = $n), $nh hosts answer and have their programs"
}
[ "$dry" -eq 1 ] || precheck_hosts

if [ "$dry" -eq 0 ]; then
  mkdir -p "$out/configs" "$out/hosts"
  out=$(cd "$out" && pwd)
  cp "$scenario" "$out/scenario.yaml"
fi
[ "$local_netns" -eq 0 ] || lroot="$out/remote"
log "run $run_id: $nh hosts, $n robots, plant on ${hosts[plant_host]}, domain $domain, mode $mode"

# 1. configs: same peers and index range everywhere, each pinned to its own address.
enclaves_of() {  # the enclaves of host $1's processes: plant, robot_<i>
  [ "$1" -ne "$plant_host" ] || echo plant
  for ((r = 1; r <= n; r++)); do [ "${robot_host[$r]}" -ne "$1" ] || echo "robot_$r"; done
}
retarget() {  # retarget FILE FROM TO: every file:FROM... path in FILE becomes file:TO...
  local x
  x=$(< "$1")
  printf '%s\n' "${x//"file:$2"/"file:$3"}" > "$1"
}
keystore_abs=""
[ -z "$keystore" ] || keystore_abs=$(cd "$keystore" && pwd)
peer_args=()
for ((h = 0; h < nh; h++)); do peer_args+=(--peer "${addrs[h]}"); done
for ((h = 0; h < nh; h++)); do
  cmd=("$dds_bin" --domain "$domain" --participants "$((procs_max + 1))" --interface "${addrs[h]}"
       "${peer_args[@]}")
  [ -z "$tag" ] || cmd+=(--tag "$tag")
  if [ -n "$keystore" ]; then  # one config per process: its own enclave
    for e in $(enclaves_of "$h"); do
      [ "$dry" -eq 1 ] || [ -d "$keystore/enclaves/$e" ] || die "--keystore: no enclave $e"
      f="$out/configs/${hosts[h]}-$e.xml"
      # Made from this machine's keystore, then pointed at the host's copy of the enclave.
      ecmd=("${cmd[@]}" --keystore "$keystore_abs" --enclave "$e" --output "$f")
      if [ "$dry" -eq 1 ]; then show "$(q "${ecmd[@]}")"; show "# in $f: file:$keystore_abs/ -> file:$(rdir "$h")/keys/"
      else "${ecmd[@]}" > /dev/null; retarget "$f" "$keystore_abs/" "$(rdir "$h")/keys/"; fi
    done
  else
    cmd+=(--output "$out/configs/${hosts[h]}.xml")
    if [ "$dry" -eq 1 ]; then show "$(q "${cmd[@]}")"; else "${cmd[@]}" > /dev/null; fi
  fi
done

# 2. namespaces (test mode), working directories, scenario and config on each host.
[ "$local_netns" -eq 0 ] || netns_setup
for ((h = 0; h < nh; h++)); do
  d=$(rdir "$h")
  if [ "$local_netns" -eq 1 ] && [ "$dry" -eq 0 ]; then rm -rf "$d"; mkdir -p "$d"; fi
  remote "$h" "mkdir -p $(q "$d")/logs $(q "$d")/out && rm -f $(q "$d")/out/*"
  push "$h" "$out/scenario.yaml" "$d/scenario.yaml"
  if [ -z "$keystore" ]; then push "$h" "$out/configs/${hosts[h]}.xml" "$d/dds.xml"; continue; fi
  for e in $(enclaves_of "$h"); do
    push "$h" "$out/configs/${hosts[h]}-$e.xml" "$d/dds-$e.xml"
    remote "$h" "mkdir -p $(q "$d")/keys/enclaves/$e && chmod 0700 $(q "$d")/keys"
    for f in "$keystore/enclaves/$e"/*; do push "$h" "$f" "$d/keys/enclaves/$e/${f##*/}"; done
  done
done

# 3. processes: the plant first (it waits for the agents' DDS announcements), then the agents.
common=(--scenario scenario.yaml --out out --mode "$mode" --domain "$domain" "${set_args[@]+"${set_args[@]}"}")
cfg() { if [ -n "$keystore" ]; then echo "dds-$1.xml"; else echo dds.xml; fi; }
start_bg "$plant_host" plant "$(q "$(bin cefc-plant plant)" "${common[@]}" --dds-config "$(cfg plant)" \
  --robots all --start-timeout-ms $((start_timeout * 1000)))"
for ((r = 1; r <= n; r++)); do
  start_bg "${robot_host[$r]}" "agent_$r" "$(q "$(bin cefc-agent agent_dds)" "${common[@]}" \
    --dds-config "$(cfg "robot_$r")" --id "$r")"
done

# 4. readiness over DDS: the plant waits for the agents' announcements itself (topic
# cefc_Ready, idl/ready.hpp); `cefc wait-ready` on the plant's host reports when the
# plant and every agent announced (or who is missing after --start-timeout). No files
# are relayed between hosts. (One extra participant: the configs count procs_max + 1.)
wait_ready() {
  local pd
  pd=$(rdir "$plant_host")
  remote "$plant_host" "cd $(q "$pd") && $(q "$(bin cefc tools)") wait-ready --domain $domain --robots $n --dds-config $(cfg plant) --timeout $start_timeout > logs/wait_ready.log 2>&1" \
    || { log "not ready within $start_timeout s: $(remote "$plant_host" "tail -1 $(q "$pd")/logs/wait_ready.log" 2> /dev/null)"; return 1; }
  if [ "$dry" -eq 1 ]; then log "dry run: nothing started, readiness not checked"
  else log "plant and all $n agents ready (DDS)"; fi
}
t_start=$SECONDS
failed=0
if ! wait_ready; then
  failed=1
fi

# 5. wait for the plant, then give the agents a few seconds to read the stop tick.
wait_name() {  # wait_name J DEADLINE(0 = none): 0 when it ended in time
  local j=$1 until=$2
  while kill -0 "${local_pids[j]}" 2> /dev/null; do
    [ "$until" -eq 0 ] || [ $SECONDS -lt "$until" ] || return 1
    sleep 0.2
  done
  local c=0
  wait "${local_pids[j]}" || c=$?
  codes[j]=$c
}
if [ "$dry" -eq 0 ] && [ "$failed" -eq 0 ]; then
  until_all=0
  [ "$timeout" -eq 0 ] || until_all=$((t_start + timeout))
  wait_name 0 "$until_all" || { log "timeout after $timeout s"; failed=1; }
  for ((j = 1; j < ${#names[@]}; j++)); do
    wait_name "$j" $((SECONDS + 10)) || log "${names[j]} still running 10 s after the plant"
  done
fi
stop_all
finished=1

# 6. the records of every host, then the results directory (cefc collect).
collect || failed=1
if [ "$dry" -eq 1 ]; then collect_results; exit 0; fi
{
  echo "name,host,exit_code"
  for ((j = 0; j < ${#names[@]}; j++)); do echo "${names[j]},${hosts[${name_host[j]}]},${codes[j]}"; done
} > "$out/exit_codes.csv"
for ((j = 0; j < ${#names[@]}; j++)); do
  [ "${codes[j]}" = 0 ] || { log "${names[j]} on ${hosts[${name_host[j]}]} exited ${codes[j]} (log: $out/hosts/${hosts[${name_host[j]}]}/logs/${names[j]}.log)"; failed=1; }
done
collect_results || { log "cefc collect failed (see above)"; failed=1; }
log "done in $((SECONDS - t_start)) s: $([ "$failed" -eq 0 ] && echo ok || echo FAILED); results in $out"
exit "$failed"
