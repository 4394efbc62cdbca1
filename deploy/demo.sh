#!/usr/bin/env bash
# make demo: the paper's three cases (baseline, coupled q = 5, adaptive k_d = 50) on
# scenarios/paper.yaml, each robot its own process over Cyclone DDS on loopback in
# lockstep (`cefc run`), then a summary table and comparison figures under OUT_DIR.
#
#   ./deploy/demo.sh BUILD_DIR OUT_DIR
#
# Falls back, saying so, when the distributed front end is not available in this
# build: `cefc reproduce --out OUT_DIR` if it exists, else `cefc sim` per case (the
# in-process simulator, same discrete semantics as lockstep).
set -euo pipefail

build=${1:-build}
out=${2:-results}
here=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)
cefc="$build/tools/cefc"
[ -x "$cefc" ] || cefc="$build/cefc"
if [ ! -x "$cefc" ]; then
  echo "demo: no cefc executable under $build (build it first: make build)" >&2
  exit 1
fi
py=${CEFC_PY:-/usr/bin/python3}
scenario="$here/scenarios/paper.yaml"
mkdir -p "$out"

cases=(baseline coupled_q5 adaptive_kd50)
case_args() {
  case "$1" in
    baseline)      echo "--set law.name=baseline" ;;
    coupled_q5)    echo "--set law.name=coupled --set law.q=5" ;;
    adaptive_kd50) echo "--set law.name=adaptive --set law.kd=50" ;;
  esac
}
has_command() { "$cefc" "$1" --help >/dev/null 2>&1; }

mode=""
if has_command run && [ -x "$(dirname "$cefc")/../agent_dds/cefc-agent" -o -x "$(dirname "$cefc")/cefc-agent" ] \
   && [ "${CEFC_DEMO_MODE:-}" != "sim" ]; then
  mode=run
elif has_command reproduce; then
  mode=reproduce
elif has_command sim; then
  mode=sim
else
  echo "demo: $cefc has none of the subcommands run, reproduce, sim" >&2
  exit 1
fi

start=$(date +%s.%N)
case "$mode" in
  run)
    echo "demo: running the paper's cases distributed (cefc run, lockstep, one process per robot)"
    for c in "${cases[@]}"; do
      echo "demo: case $c"
      # shellcheck disable=SC2046
      if ! "$cefc" run "$scenario" --mode lockstep $(case_args "$c") --out "$out/$c"; then
        echo "demo: cefc run failed for $c; falling back to cefc sim for this case" >&2
        # shellcheck disable=SC2046
        "$cefc" sim "$scenario" $(case_args "$c") --out "$out/$c"
        echo "sim" >"$out/$c/.demo_mode"
      else
        echo "run (lockstep, distributed)" >"$out/$c/.demo_mode"
      fi
    done
    ;;
  reproduce)
    echo "demo: cefc run is not available in this build; falling back to cefc reproduce (in-process)"
    "$cefc" reproduce --out "$out"
    ;;
  sim)
    echo "demo: cefc run is not available in this build; falling back to cefc sim per case (in-process)"
    for c in "${cases[@]}"; do
      echo "demo: case $c"
      # shellcheck disable=SC2046
      "$cefc" sim "$scenario" $(case_args "$c") --out "$out/$c"
      echo "sim (in-process)" >"$out/$c/.demo_mode"
    done
    ;;
esac
end=$(date +%s.%N)

# The table: one row per case directory that holds a summary.json.
"$py" - "$out" "$mode" "$start" "$end" "${cases[@]}" <<'EOF'
import json, os, sys
out, mode, start, end, cases = sys.argv[1], sys.argv[2], float(sys.argv[3]), float(sys.argv[4]), sys.argv[5:]
dirs = [c for c in cases if os.path.isfile(os.path.join(out, c, "summary.json"))]
if not dirs:  # cefc reproduce writes OUT/cases/<case>/
    for base in (out, os.path.join(out, "cases")):
        if os.path.isdir(base):
            dirs += sorted(os.path.relpath(os.path.join(base, d), out) for d in os.listdir(base)
                           if os.path.isfile(os.path.join(base, d, "summary.json")))
def num(v, fmt):
    return "never" if v is None else fmt % v
lines = ["# cefc demo: the paper's cases", "",
         "Scenario `scenarios/paper.yaml`; how each case ran is in the last column; "
         "wall time of the demo %.1f s." % (end - start), "",
         "| case | formation time [s] | leader IAE [m s] | max leader error [m] | converged | ran as |",
         "|---|---|---|---|---|---|"]
for d in dirs:
    s = json.load(open(os.path.join(out, d, "summary.json")))
    me = s.get("leader_max_error")
    how_file = os.path.join(out, d, ".demo_mode")
    how = open(how_file).read().strip() if os.path.isfile(how_file) else mode
    lines.append("| %s | %s | %s | %s | %s | %s |" % (
        d, num(s.get("formation_time_s"), "%.2f"), num(s.get("leader_iae"), "%.4f"),
        num(me, "%.4f"), "yes" if s.get("converged") else "no", how))
text = "\n".join(lines) + "\n"
open(os.path.join(out, "summary.md"), "w").write(text)
print(text)
EOF

# Comparison figures (one line per case), when the plotting script exists.
compare="$here/tools/plot_compare.py"
if [ -f "$compare" ]; then
  args=()
  for c in "${cases[@]}"; do
    [ -f "$out/$c/trajectory.csv" ] && args+=("$c=$out/$c")
  done
  mkdir -p "$out/figures"
  if "$py" "$compare" "$out/figures" "${args[@]}" >"$out/figures/plot.log" 2>&1; then
    echo "demo: comparison figures in $(cd "$out/figures" && pwd)"
  else
    echo "demo: comparison figures failed (see $out/figures/plot.log)" >&2
  fi
else
  echo "demo: no tools/plot_compare.py; per-case figures are in $out/<case>/figures"
fi
for c in "${cases[@]}"; do
  [ -d "$out/$c/figures" ] && echo "demo: figures of $c in $(cd "$out/$c/figures" && pwd)"
done
echo "demo: table in $out/summary.md"
