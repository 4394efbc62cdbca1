#!/usr/bin/env bash
# cli_test.sh CASE CEFC SCENARIO_DIR [AGENT PLANT]: one end-to-end check of `cefc sim`
# (and, for bad_input, of cefc-agent's and cefc-plant's option checks).
set -euo pipefail
case_name=$1 cefc=$2 scenarios=$3 agent=${4:-} plant=${5:-}
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL ($case_name): $*" >&2; exit 1; }

# A small scenario: the paper's, 2 s, every 4th step recorded.
small="$tmp/small.yaml"
cat "$scenarios/paper.yaml" > "$small"
printf 'time: {dt: 0.01, duration: 2.0}\nrecord: {every: 4}\n' >> "$small"
sed -i '/^time: {dt: 0.01, duration: 80.0}/d; /^record: {every: 1}/d' "$small"

case $case_name in
sim_outputs)
  "$cefc" sim "$small" --out "$tmp/out" --no-figures > "$tmp/stdout" || fail "exit $?"
  for f in trajectory.csv summary.json report.md; do
    [[ -s $tmp/out/$f ]] || fail "$f missing"
  done
  grep -q "Formation" "$tmp/stdout" || fail "no result paragraph: $(cat "$tmp/stdout")"
  grep -q "$tmp/out" "$tmp/stdout" || fail "output path not printed"
  # 200 steps / 4 = 50 recorded steps, 3 robots (0, 1, 2): 150 rows + header.
  rows=$(($(wc -l < "$tmp/out/trajectory.csv") - 1))
  [[ $rows -eq 150 ]] || fail "trajectory.csv has $rows rows, expected 150"
  [[ $(head -1 "$tmp/out/trajectory.csv") == "t,robot,x,y,theta,vx,vy,ex,ey,Ex,Ey,q,V" ]] || fail "header"
  [[ $(sed -n 2,4p "$tmp/out/trajectory.csv" | cut -d, -f2 | tr '\n' ' ') == "0 1 2 " ]] || fail "robot order"
  /usr/bin/python3 - "$tmp/out/summary.json" <<'PY' || fail "summary.json content"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["steps"] == 200, s["steps"]
assert s["scenario"]["record"]["every"] == 4
assert len(s["max_error"]) == 2
for k in ("formation_time_s", "leader_iae", "leader_rms", "string_amplification", "converged", "git_commit"):
    assert k in s, k
PY
  # --set reaches the run.
  "$cefc" sim "$small" --out "$tmp/out2" --no-figures --quiet --set record.every=1 --set law.name=baseline \
    > "$tmp/stdout2" || fail "--set run exit $?"
  [[ ! -s $tmp/stdout2 ]] || fail "--quiet printed: $(cat "$tmp/stdout2")"
  rows=$(($(wc -l < "$tmp/out2/trajectory.csv") - 1))
  [[ $rows -eq 600 ]] || fail "with record.every=1: $rows rows, expected 600"
  grep -q '"name": "baseline"' "$tmp/out2/summary.json" || fail "law.name=baseline not in summary"
  ;;
sim_errors)
  expect_bad() {  # expect_bad WORD ARGS...: exit 2 and WORD on one stderr line
    local word=$1; shift
    set +e; "$cefc" "$@" > /dev/null 2> "$tmp/err"; local rc=$?; set -e
    [[ $rc -eq 2 ]] || fail "'$*' exited $rc, expected 2 (stderr: $(cat "$tmp/err"))"
    grep -q -- "$word" "$tmp/err" || fail "'$*': '$word' not in stderr: $(cat "$tmp/err")"
    [[ $(wc -l < "$tmp/err") -eq 1 ]] || fail "'$*': stderr is not one line: $(cat "$tmp/err")"
    grep -q '^cefc: ' "$tmp/err" || fail "'$*': stderr does not start with 'cefc: '"
  }
  printf 'law: {name: coupled, q: -1}\n' > "$tmp/bad.yaml"
  expect_bad "law.q = -1" sim "$tmp/bad.yaml" --out "$tmp/o1"
  printf 'law: {gain: 3}\n' > "$tmp/bad2.yaml"
  expect_bad 'unknown key "law.gain"' sim "$tmp/bad2.yaml" --out "$tmp/o2"
  expect_bad 'law.gain' sim "$small" --out "$tmp/o3" --set law.gain=3
  expect_bad 'time.dt' sim "$small" --out "$tmp/o4" --set time.dt=fast
  expect_bad 'cannot open scenario file' sim "$tmp/missing.yaml" --out "$tmp/o5"
  expect_bad '--out' sim "$small"
  [[ ! -e $tmp/o1 ]] || fail "a rejected scenario created its output directory"
  # cefc run has no exact reading: rejected before any process starts (no directory).
  expect_bad 'reading = "exact" is not supported by cefc run' run "$small" --out "$tmp/o6" --set reading=exact
  [[ ! -e $tmp/o6 ]] || fail "cefc run with reading exact created its output directory"
  expect_bad '--mode' run "$small" --out "$tmp/o7" --mode fast
  # The domain range is one fact (dds::kMaxDomainId): 230 is the last.
  expect_bad '--domain = 231 (allowed: 0..230)' run "$small" --out "$tmp/o8" --domain 231
  # Input files above 16 MiB are refused before they are read (a sparse file: no disk).
  truncate -s 17M "$tmp/huge.yaml"
  expect_bad 'is 17825792 bytes (larger than the 16777216 bytes (16 MiB) allowed' sim "$tmp/huge.yaml" --out "$tmp/o9"
  truncate -s 17M "$tmp/huge_study.yaml"
  expect_bad 'study file' study "$tmp/huge_study.yaml" --out "$tmp/o10"
  # wait-ready on a domain where nobody announces: exit 3, names who is missing.
  set +e; "$cefc" wait-ready --domain 230 --robots 2 --timeout 0.3 > /dev/null 2> "$tmp/err"; rc=$?; set -e
  [[ $rc -eq 3 ]] || fail "wait-ready without processes exited $rc, expected 3"
  grep -q 'not ready after 0.3 s (domain 230): plant; agents 1, 2' "$tmp/err" || fail "wait-ready: $(cat "$tmp/err")"
  ;;
bad_input)
  # Every case: exit 2, one line naming the option, before any work (no --out made).
  expect_bad() {  # expect_bad PREFIX WORD CMD ARGS...
    local prefix=$1 word=$2; shift 2
    set +e; timeout 20 "$@" > /dev/null 2> "$tmp/err"; local rc=$?; set -e
    [[ $rc -eq 2 ]] || fail "'$*' exited $rc, expected 2 (stderr: $(head -c 600 "$tmp/err"))"
    grep -q -- "$word" "$tmp/err" || fail "'$*': '$word' not in stderr: $(head -c 600 "$tmp/err")"
    [[ $(wc -l < "$tmp/err") -eq 1 ]] || fail "'$*': stderr is not one line: $(head -c 600 "$tmp/err")"
    grep -q "^$prefix: " "$tmp/err" || fail "'$*': stderr does not start with '$prefix: '"
  }
  expect_bad cefc '--domain = -1' "$cefc" run "$small" --out "$tmp/r1" --domain -1
  expect_bad cefc '--domain = 300' "$cefc" run "$small" --out "$tmp/r1" --domain 300
  expect_bad cefc '--timeout = -5' "$cefc" run "$small" --out "$tmp/r1" --timeout -5
  expect_bad cefc '--timeout = nan' "$cefc" run "$small" --out "$tmp/r1" --timeout nan
  expect_bad cefc '--supervise restart needs --mode realtime' "$cefc" run "$small" --out "$tmp/r1" --supervise restart
  expect_bad cefc '--max-restarts = -1' "$cefc" run "$small" --out "$tmp/r1" --mode realtime --supervise restart --max-restarts -1
  expect_bad cefc 'pass --force' "$cefc" sim "$small" --out "$tmp/r1" --set time.duration=1e7 --set record.every=1
  expect_bad cefc 'pass --force' "$cefc" run "$small" --out "$tmp/r1" --set time.duration=1e7 --set record.every=1
  [[ ! -e $tmp/r1 ]] || fail "a rejected run created its output directory"
  # Fixed before, kept fixed: a tiny dt, a directory or an empty file as scenario, a huge index.
  expect_bad cefc 'time.dt' "$cefc" sim "$small" --out "$tmp/r2" --set time.dt=1e-20
  mkdir -p "$tmp/adir"; : > "$tmp/empty.yaml"
  expect_bad cefc 'adir' "$cefc" sim "$tmp/adir" --out "$tmp/r2"
  expect_bad cefc 'empty.yaml' "$cefc" sim "$tmp/empty.yaml" --out "$tmp/r2"
  expect_bad cefc 'formation' "$cefc" sim "$small" --out "$tmp/r2" --set 'formation[18446744073709551616].psi=0'
  # --out that is not a results directory is never replaced.
  mkdir -p "$tmp/notres"; echo keep > "$tmp/notres/precious.txt"
  expect_bad cefc 'not a results directory' "$cefc" sim "$small" --out "$tmp/notres"
  [[ -s $tmp/notres/precious.txt ]] || fail "a foreign --out directory was touched"
  # Studies: every run checked before the first; grid size bounded; run keys unique.
  printf 'base: %s\ngrid:\n  law.q: [1, 2, -3]\n' "$scenarios/paper.yaml" > "$tmp/s1.yaml"
  expect_bad cefc 'law.q' "$cefc" study "$tmp/s1.yaml" --out "$tmp/st1" --jobs 1
  [[ ! -s $tmp/st1/runs.csv ]] || [[ $(wc -l < "$tmp/st1/runs.csv") -le 1 ]] || fail "a study with a bad case ran"
  v='[1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15, 16, 17, 18, 19, 20, 21, 22, 23, 24, 25, 26, 27, 28, 29, 30, 31, 32, 33, 34, 35, 36, 37, 38, 39, 40]'
  printf 'base: %s\ngrid:\n  law.q: %s\n  law.k: %s\n  seed: %s\n  time.duration: %s\n  limits.v_max: %s\n' \
    "$scenarios/paper.yaml" "$v" "$v" "$v" "$v" "$v" > "$tmp/s2.yaml"
  expect_bad cefc 'more than 100000 runs' "$cefc" study "$tmp/s2.yaml" --out "$tmp/st2"
  printf 'base: %s\ncases:\n  - {name: a, set: {law.q: 1}}\n  - {name: a, set: {law.q: 2}}\n' "$scenarios/paper.yaml" > "$tmp/s3.yaml"
  expect_bad cefc 'given twice' "$cefc" study "$tmp/s3.yaml" --out "$tmp/st3"
  if [[ -n $agent ]]; then
    expect_bad cefc-agent '--step-timeout-ms = -1' "$agent" --scenario "$small" --out "$tmp/a" --id 1 --step-timeout-ms -1
    expect_bad cefc-plant 'listed twice' "$plant" --scenario "$small" --out "$tmp/a" --robots 1,1
    expect_bad cefc-agent 'not a Cyclone DDS configuration' "$agent" --scenario "$small" --out "$tmp/a" --id 1 --dds-config /etc/passwd
    grep -q 'root:' "$tmp/err" && fail "--dds-config /etc/passwd echoed the file"
    expect_bad cefc-plant 'not a Cyclone DDS configuration' "$plant" --scenario "$small" --out "$tmp/a" --dds-config /etc/passwd
  fi
  ;;
truth)
  # A non-finite run reports null metrics, never 0; finite false; not converged.
  "$cefc" sim "$small" --out "$tmp/nf" --no-figures --quiet --set 'robots=[[0, 0, 0], [1e308, -1e308, 0], [-1e308, 1e308, 0]]' \
    || fail "non-finite sim exit $?"
  /usr/bin/python3 - "$tmp/nf/summary.json" <<'PY' || fail "non-finite summary"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["finite"] is False and s["converged"] is False, (s["finite"], s["converged"])
for k in ("formation_time_s", "leader_iae", "leader_rms", "max_error", "final_error", "V_final"):
    assert s[k] is None, (k, s[k])
assert s["nonfinite_steps"] > 0
assert s["steps"] == 200 and s["simulated_time_s"] == 2.0, (s["steps"], s["simulated_time_s"])
e = s["events"]
assert e["totals"]["attack"] == 0 and e["processes"]["sim"]["law_nonfinite"] > 0, e
PY
  # A re-run into an earlier run's directory replaces it whole: nothing old is left.
  "$cefc" sim "$small" --out "$tmp/rr" --quiet --no-figures || fail "first run"
  echo stale > "$tmp/rr/stale.txt"
  "$cefc" sim "$small" --out "$tmp/rr" --quiet --no-figures --set record.every=0 || fail "second run"
  [[ ! -e $tmp/rr/stale.txt && ! -e $tmp/rr/trajectory.csv.tmp ]] || fail "files of the earlier run stayed"
  [[ -s $tmp/rr/summary.json ]] || fail "no summary after the re-run"
  ls -a "$tmp" | grep -q 'previous' && fail "the previous run was left aside"
  ;;
sim_interrupt)
  # A run of ~10^9 steps, stopped by SIGINT: exit 130, a complete CSV, a summary.
  "$cefc" sim "$small" --out "$tmp/out" --no-figures --quiet \
    --set time.duration=1e7 --set record.every=1000 &
  pid=$!
  sleep 0.5
  kill -INT "$pid"
  set +e; wait "$pid"; rc=$?; set -e
  [[ $rc -eq 130 ]] || fail "exit $rc after SIGINT, expected 130"
  last=$(tail -1 "$tmp/out/trajectory.csv")
  [[ $(awk -F, '{print NF}' <<< "$last") -eq 13 ]] || fail "last CSV row incomplete: $last"
  /usr/bin/python3 - "$tmp/out/summary.json" "$tmp/out/trajectory.csv" <<'PY' || fail "interrupted summary"
import json, sys
s = json.load(open(sys.argv[1]))
assert s["interrupted"] is True
assert 0 < s["steps"] < 10**9, s["steps"]
rows = sum(1 for _ in open(sys.argv[2])) - 1
assert rows % 3 == 0 and rows > 0, rows
PY
  ;;
sim_figures)
  "$cefc" sim "$small" --out "$tmp/out" --quiet || fail "exit $?"
  for f in routes errors d q V; do
    [[ -s $tmp/out/figures/$f.png ]] || fail "figures/$f.png missing ($(cat "$tmp/out/figures/plot.log"))"
  done
  grep -q 'figures/routes.png' "$tmp/out/report.md" || fail "report.md does not link the figures"
  ;;
*) fail "unknown case" ;;
esac
echo "ok ($case_name)"
