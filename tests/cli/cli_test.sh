#!/usr/bin/env bash
# cli_test.sh CASE CEFC SCENARIO_DIR: one end-to-end check of `cefc sim`.
set -euo pipefail
case_name=$1 cefc=$2 scenarios=$3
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
  # wait-ready on a domain where nobody announces: exit 3, names who is missing.
  set +e; "$cefc" wait-ready --domain 230 --robots 2 --timeout 0.3 > /dev/null 2> "$tmp/err"; rc=$?; set -e
  [[ $rc -eq 3 ]] || fail "wait-ready without processes exited $rc, expected 3"
  grep -q 'not ready after 0.3 s (domain 230): plant; agents 1, 2' "$tmp/err" || fail "wait-ready: $(cat "$tmp/err")"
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
