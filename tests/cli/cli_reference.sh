#!/usr/bin/env bash
# cli_reference.sh CEFC AGENT PLANT NETEM DDS_CONFIG: prints docs/reference/cli.md, the
# command-line reference, made from the programs' own --help (CLI11 renders it from the
# option definitions: names, types, defaults, help texts, exit codes). Every subcommand
# is found by walking the "SUBCOMMANDS:" lists, so a new one appears without editing here.
#   ctest -R cli.reference           checks the committed page is current
#   CEFC_REGENERATE_DOCS=1 ctest -R cli.reference   rewrites it
set -euo pipefail
[[ $# -eq 5 ]] || { echo "usage: $0 CEFC AGENT PLANT NETEM DDS_CONFIG" >&2; exit 2; }

# The help of `$bin $words --help`, without CLI11's trailing padding.
help_of() {
  local bin=$1; shift
  "$bin" "$@" --help | sed 's/[[:space:]]*$//'
}

# The subcommand names listed in a help text.
subcommands_of() {
  awk '/^(SUBCOMMANDS|Subcommands):/ {on = 1; next} on && /^$/ {on = 0} on && /^  [a-z]/ {print $1}'
}

# section NAME BIN WORDS...: one heading and the help in a code block, then each
# subcommand's section, depth first.
section() {
  local name=$1 bin=$2; shift 2
  local title="$name${*:+ $*}"
  local text
  text=$(help_of "$bin" "$@")
  printf '## `%s`\n\n```text\n%s\n```\n\n' "$title" "$text"
  local sub
  for sub in $(subcommands_of <<< "$text"); do
    section "$name" "$bin" "$@" "$sub"
  done
}

cat <<'EOF'
# Command-line reference

<!-- Generated from the programs' CLI11 definitions by tests/cli/cli_reference.sh; do not
     edit. Regenerate: CEFC_REGENERATE_DOCS=1 ctest --test-dir build -R cli.reference -->

Every program and subcommand, as its `--help` prints it: each option with its type, its
default (or REQUIRED) and its meaning, and the exit codes at the foot. Every program also
takes `--version`. A mistake on the command line is one line naming the program, the
word or option and the `--help` to read, with exit code 2.

| program | what it is | how-to |
|---|---|---|
| [`cefc`](#cefc) | the front end: `sim`, `run`, `reproduce`, `study`, `keys`, `wait-ready` | [first run](../tutorial/first-run.md) |
| [`cefc-agent`](#cefc-agent) | one robot's control loop over DDS (started by `cefc run`, a unit or a container) | [several hosts](../how-to/several-hosts.md) |
| [`cefc-plant`](#cefc-plant) | the robots' kinematics, robot 0 and the lockstep clock | [several hosts](../how-to/several-hosts.md) |
| [`cefc-netem`](#cefc-netem) | the packet-level netem router between network namespaces (root) | [experiments](../how-to/experiments.md) |
| [`cefc-dds-config`](#cefc-dds-config) | the one Cyclone DDS config generator, for deploy scripts | [several hosts](../how-to/several-hosts.md) |

EOF
section cefc "$1"
section cefc-agent "$2"
section cefc-plant "$3"
section cefc-netem "$4"
section cefc-dds-config "$5"
