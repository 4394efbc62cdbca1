#!/usr/bin/env bash
# programs_test.sh CASE CEFC AGENT PLANT NETEM DDS_CONFIG SOURCE_DIR: the command line as
# people type it, for every program (cli/program.hpp):
#   unknown_word   `cefc bogus` names the word and the commands allowed; so do `cefc keys
#                  bogus` and `cefc-netem bogus`
#   bare_command   `cefc`, `cefc sim`, `cefc run`, `cefc keys robot` alone point to their --help
#   version        every program's --version: "<name> X.Y.Z (<commit>)", exit 0
#   help           every program's and subcommand's --help lists the exit codes and shows
#                  every option's default (or REQUIRED)
#   daemon_errors  the daemons' and the generator's mistakes are one line naming the program
#   mistakes       a scenario with several mistakes: one `cefc:` line per mistake, each with
#                  its line and column, exit 2
#   dds_config     cefc-dds-config: --peer replaces the loopback peer, --output writes the
#                  file, a bad domain or enclave is exit 2
#   layers         no dds/ file names security/ (dds/ is below security/)
set -euo pipefail
case_name=$1 cefc=$2 agent=$3 plant=$4 netem=$5 ddscfg=$6 src=$7
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL ($case_name): $*" >&2; exit 1; }

# expect_error RC PATTERN BIN ARGS...: exit RC, one stderr line matching PATTERN (grep -E).
expect_error() {
  local want=$1 pattern=$2; shift 2
  set +e; "$@" > "$tmp/out" 2> "$tmp/err"; local rc=$?; set -e
  [[ $rc -eq $want ]] || fail "'$*' exited $rc, expected $want (stderr: $(cat "$tmp/err"))"
  [[ $(grep -c . "$tmp/err") -eq 1 ]] || fail "'$*': stderr is not one line: $(cat "$tmp/err")"
  grep -Eq -- "$pattern" "$tmp/err" || fail "'$*': /$pattern/ not in stderr: $(cat "$tmp/err")"
}

# subcommands_of: the names a help text lists under SUBCOMMANDS.
subcommands_of() {
  awk '/^(SUBCOMMANDS|Subcommands):/ {on = 1; next} on && /^$/ {on = 0} on && /^  [a-z]/ {print $1}'
}

# check_help BIN WORDS...: that help and every subcommand's, recursively.
check_help() {
  local bin=$1; shift
  local text where="$(basename "$bin") $*"
  text=$("$bin" "$@" --help) || fail "'$where --help' exited non-zero"
  grep -q '^Exit codes:' <<< "$text" || fail "'$where --help' lists no exit codes"
  grep -Eq '^  0 +[a-z]' <<< "$text" || fail "'$where --help': no exit code 0 line"
  grep -Eq '^  2 +bad input' <<< "$text" || fail "'$where --help': no exit code 2 line"
  # An option that takes a value shows its default (NAME TYPE=value), is REQUIRED (or says
  # when it is required), or says
  # what its default is in its text.
  # (A long option's description is on the next line: entries are joined first.)
  while IFS= read -r line; do
    grep -Eiq '=[^ ]|required|default' <<< "$line" || fail "'$where --help': no default shown: $line"
  done < <(awk '/^  -/ {if (e != "") print e; e = $0; next} /^      / && e != "" {e = e $0; next}
                {if (e != "") print e; e = ""} END {if (e != "") print e}' <<< "$text" |
           grep -E '^  -[-A-Za-z0-9,]+ [A-Z]+' || true)
  local sub
  for sub in $(subcommands_of <<< "$text"); do check_help "$bin" "$@" "$sub"; done
}

case $case_name in
unknown_word)
  expect_error 2 '^cefc: unknown command "bogus" \(allowed: sim, .*run, .*keys.*\) \(see cefc --help\)$' "$cefc" bogus
  expect_error 2 '^cefc: keys: unknown command "bogus" \(allowed: init, robot, .*\) \(see cefc keys --help\)$' \
    "$cefc" keys bogus
  expect_error 2 '^cefc-netem: unknown command "bogus" \(allowed: up, down, layout\)' "$netem" bogus
  # An unknown option is named too, with the help of the command it was given to.
  expect_error 2 '^cefc: sim: .*--bogus.* \(see cefc sim --help\)$' "$cefc" sim x.yaml --out "$tmp/o" --bogus
  ;;
bare_command)
  expect_error 2 '^cefc: a command is required \(allowed: sim, .*\) \(see cefc --help\)$' "$cefc"
  expect_error 2 '^cefc: sim: .*scenario.* \(see cefc sim --help\)$' "$cefc" sim
  expect_error 2 '^cefc: run: .* \(see cefc run --help\)$' "$cefc" run
  expect_error 2 '^cefc: study: .* \(see cefc study --help\)$' "$cefc" study
  expect_error 2 '^cefc: keys: a command is required \(allowed: init, .*\) \(see cefc keys --help\)$' "$cefc" keys
  expect_error 2 '^cefc: keys robot: .* \(see cefc keys robot --help\)$' "$cefc" keys robot
  expect_error 2 '^cefc-agent: .*required.* \(see cefc-agent --help\)$' "$agent"
  expect_error 2 '^cefc-plant: .*required.* \(see cefc-plant --help\)$' "$plant"
  expect_error 2 '^cefc-dds-config: .*--domain.* \(see cefc-dds-config --help\)$' "$ddscfg"
  ;;
version)
  for pair in "cefc:$cefc" "cefc-agent:$agent" "cefc-plant:$plant" "cefc-netem:$netem" "cefc-dds-config:$ddscfg"; do
    name=${pair%%:*} bin=${pair#*:}
    out=$("$bin" --version) || fail "$name --version exited $?"
    [[ $out =~ ^$name\ [0-9]+\.[0-9]+\.[0-9]+\ \(([0-9a-f]{40}|unknown)\)$ ]] || fail "$name --version: '$out'"
  done
  ;;
help)
  for bin in "$cefc" "$agent" "$plant" "$netem" "$ddscfg"; do check_help "$bin"; done
  # Spot checks of defaults that matter: the values the code uses.
  "$cefc" run --help | grep -Eq -- '--supervise TEXT:\{abort,restart\}=abort' || fail "cefc run --supervise default"
  "$cefc" run --help | grep -Eq -- '--max-restarts INT=3' || fail "cefc run --max-restarts default"
  "$cefc" wait-ready --help | grep -Eq -- '--timeout FLOAT=30' || fail "cefc wait-ready --timeout default"
  "$agent" --help | grep -Eq -- '--step-timeout-ms INT=60000' || fail "cefc-agent --step-timeout-ms default"
  "$plant" --help | grep -Eq -- '--command-timeout-ms INT=5000' || fail "cefc-plant --command-timeout-ms default"
  "$plant" --help | grep -Eq -- '--watchdog-periods FLOAT=3' || fail "cefc-plant --watchdog-periods default"
  ;;
daemon_errors)
  printf 'law: {q: -1}\n' > "$tmp/bad.yaml"
  expect_error 2 '^cefc-agent: bad.yaml:1:10: law.q = -1' "$agent" --scenario "$tmp/bad.yaml" --out "$tmp/a" --id 1
  expect_error 2 '^cefc-plant: bad.yaml:1:10: law.q = -1' "$plant" --scenario "$tmp/bad.yaml" --out "$tmp/p"
  expect_error 2 '^cefc-agent: .*--id' "$agent" --scenario "$tmp/bad.yaml" --out "$tmp/a" --id x
  expect_error 2 '^cefc-plant: --robots = "1,1": robot 1 is listed twice' \
    "$plant" --scenario "$src/scenarios/paper.yaml" --out "$tmp/p" --robots 1,1
  expect_error 2 '^cefc-dds-config: .*--bogus.* \(see cefc-dds-config --help\)$' "$ddscfg" --domain 1 --bogus
  expect_error 2 '^cefc-dds-config: --keystore and --enclave go together$' "$ddscfg" --domain 1 --keystore "$tmp"
  ;;
mistakes)
  printf 'law: {name: coupled, q: -1}\ntime: {dt: fast}\nlimits: {vmax: 2}\n' > "$tmp/three.yaml"
  set +e; "$cefc" sim "$tmp/three.yaml" --out "$tmp/o" > /dev/null 2> "$tmp/err"; rc=$?; set -e
  [[ $rc -eq 2 ]] || fail "exit $rc, expected 2: $(cat "$tmp/err")"
  [[ $(wc -l < "$tmp/err") -eq 3 ]] || fail "expected 3 lines: $(cat "$tmp/err")"
  [[ $(sed -n 1p "$tmp/err") == "cefc: three.yaml:1:25: law.q = -1 (must be a finite number > 0)" ]] || fail "line 1: $(cat "$tmp/err")"
  [[ $(sed -n 2p "$tmp/err") == 'cefc: three.yaml:2:12: time.dt = "fast" (expected a number)' ]] || fail "line 2: $(cat "$tmp/err")"
  grep -q '^cefc: three.yaml:3:10: unknown key "limits.vmax"' "$tmp/err" || fail "line 3: $(cat "$tmp/err")"
  [[ ! -e $tmp/o ]] || fail "a results directory was made for a bad scenario"
  ;;
dds_config)
  # (Its loopback output and a bad domain: tests/unit/idl's idl_cli_config_* tests.)
  "$ddscfg" --domain 3 --peer 10.0.0.2 --peer 10.0.0.3:7410 --output "$tmp/c.xml" || fail "--output exit $?"
  grep -qF '<Peer Address="10.0.0.2"/>' "$tmp/c.xml" && grep -qF '<Peer Address="10.0.0.3:7410"/>' "$tmp/c.xml" \
    || fail "--peer not in $(cat "$tmp/c.xml")"
  ! grep -qF '<Peer Address="127.0.0.1"/>' "$tmp/c.xml" || fail "--peer did not replace the loopback peer"
  expect_error 2 '^cefc-dds-config: --domain: .*231' "$ddscfg" --domain 231
  expect_error 2 '^cefc-dds-config: --enclave "nobody"|enclave' "$ddscfg" --domain 3 --keystore "$tmp" --enclave nobody
  ;;
layers)
  hits=$(grep -rln 'security/' "$src/dds" || true)
  [[ -z $hits ]] || fail "dds/ names security/ in: $hits"
  hits=$(grep -rln '#include "\(daemon\|cli\|tools\)/' "$src/dds" || true)
  [[ -z $hits ]] || fail "dds/ includes a folder above it: $hits"
  ;;
*) fail "unknown case" ;;
esac
