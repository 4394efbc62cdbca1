#!/usr/bin/env bash
# `cefc study --shard K/N` and `cefc study merge`: a 24-run study (shard_study.yaml) run whole and in 3
# shards; the merge equals the whole run row for row (every column but wall_ms, in the
# study's order) and its report.md is the whole study's byte for byte; every run is in
# exactly one shard (i mod 3 + 1); a shard resumes (a removed row is run again, nothing
# else); the mistakes are refused with exit 2 naming the directory and the shard.json
# field (bad K/N, a shard's directory reused for another slice or a whole study,
# overlapping shards, a missing shard, shards of another study or of another split, a
# study file changed since the shards ran); `--shard 1/1` is a shard too; and a
# distributed (lockstep) study shards and merges too, its per-run directories with it.
#   study_shard_test.sh CEFC SCENARIO_DIR
set -euo pipefail
cefc=$1
scenarios=$(cd "$2" && pwd)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
# The 24-run study, and another one of the same shape (other seeds, so other runs).
here=$(cd "$(dirname "$0")" && pwd)
cp "$here/shard_study.yaml" "$tmp/s.yaml"
sed -i "s|^base: .*|base: $scenarios/paper.yaml|" "$tmp/s.yaml"
sed 's|seed: \[1, 2\]|seed: [1, 3]|' "$tmp/s.yaml" > "$tmp/other.yaml"
! cmp -s "$tmp/s.yaml" "$tmp/other.yaml" || fail "the other study is the same"
same() {  # same A B: equal row for row but wall_ms
  /usr/bin/python3 "$here/same_runs.py" "$1" "$2"
}
expect_2() {  # expect_2 NEEDLE ARGS...: cefc exits 2 and says NEEDLE
  local needle=$1 rc=0; shift
  "$cefc" "$@" > "$tmp/err" 2>&1 || rc=$?
  [ "$rc" -eq 2 ] && grep -qF -- "$needle" "$tmp/err" || { cat "$tmp/err"; fail "cefc $* : expected exit 2 and '$needle' (exit $rc)"; }
}

"$cefc" study "$tmp/s.yaml" --out "$tmp/whole" --jobs 1 --no-figures --quiet
[ "$(tail -n +2 "$tmp/whole/runs.csv" | wc -l)" -eq 24 ] || fail "the whole study has not 24 runs"
for k in 1 2 3; do
  "$cefc" study "$tmp/s.yaml" --shard "$k/3" --out "$tmp/shard$k" --no-figures --quiet
done
# Every run in exactly one shard, 8 each.
cut -d, -f1 "$tmp"/shard{1,2,3}/runs.csv | grep -v '^run_key$' | sort > "$tmp/keys.sharded"
cut -d, -f1 "$tmp/whole/runs.csv" | grep -v '^run_key$' | sort > "$tmp/keys.whole"
cmp -s "$tmp/keys.sharded" "$tmp/keys.whole" || fail "the shards' runs are not the study's, each once"
for k in 1 2 3; do [ "$(tail -n +2 "$tmp/shard$k/runs.csv" | wc -l)" -eq 8 ] || fail "shard $k/3: not 8 runs"; done
# Slice i mod 3 + 1: shard 2 holds the runs of index 1, 4, 7, ... (the whole study's rows 2, 5, 8, ...).
/usr/bin/python3 - "$tmp/shard2/shard.json" "$tmp/whole/runs.csv" <<'PY' || fail "shard 2/3 is not the runs i mod 3 = 1"
import csv, json, sys
j = json.load(open(sys.argv[1]))
keys = [r[0] for r in list(csv.reader(open(sys.argv[2])))[1:]]
assert [i for i, _ in j["runs"]] == list(range(1, 24, 3)), j["runs"]
assert [k for _, k in j["runs"]] == keys[1::3]
assert (j["shard"], j["shards"], j["runs_total"]) == (2, 3, 24)
PY
"$cefc" study merge --out "$tmp/merged" --no-figures "$tmp/shard3" "$tmp/shard1" "$tmp/shard2" > "$tmp/merge.out"
cat "$tmp/merge.out"
same "$tmp/merged/runs.csv" "$tmp/whole/runs.csv" || fail "merged != whole"
echo "merged runs.csv == whole: $(($(wc -l < "$tmp/merged/runs.csv") - 1)) rows, in the study's order"
grep -q "3 shards, 24 of 24 runs" "$tmp/merge.out" || fail "merge summary"
cmp "$tmp/merged/report.md" "$tmp/whole/report.md" || fail "merge: report.md is not the whole study's"
cmp "$tmp/merged/study.json" "$tmp/whole/study.json" || fail "merge: study.json is not the whole study's"
# Resume per shard: a removed row runs again, and only it.
head -n -1 "$tmp/shard2/runs.csv" > "$tmp/x" && mv "$tmp/x" "$tmp/shard2/runs.csv"
"$cefc" study "$tmp/s.yaml" --shard 2/3 --out "$tmp/shard2" --no-figures > "$tmp/resume.out"
grep -q "8 runs (7 already in runs.csv, 1 ran, 0 failed)" "$tmp/resume.out" || { cat "$tmp/resume.out"; fail "resume"; }
"$cefc" study merge --out "$tmp/merged2" --no-figures --quiet --study "$tmp/s.yaml" "$tmp"/shard{1,2,3}
same "$tmp/merged2/runs.csv" "$tmp/whole/runs.csv" || fail "merged after resume != whole"
# A merge of shards whose runs are not all there says so (exit 1) and writes what is there.
head -n -1 "$tmp/shard1/runs.csv" > "$tmp/x" && cp -r "$tmp/shard1" "$tmp/shard1torn" && mv "$tmp/x" "$tmp/shard1torn/runs.csv"
rc=0; "$cefc" study merge --out "$tmp/m3" --no-figures "$tmp/shard1torn" "$tmp/shard2" "$tmp/shard3" > "$tmp/m3.out" 2>&1 || rc=$?
[ "$rc" -eq 1 ] && grep -q "23 of 24 runs" "$tmp/m3.out" && grep -q "is in no shard's runs.csv" "$tmp/m3.out" \
  || { cat "$tmp/m3.out"; fail "a missing run not reported (exit $rc)"; }
# Mistakes.
expect_2 "--shard 0/3 (expected K/N" study "$tmp/s.yaml" --shard 0/3 --out "$tmp/bad"
expect_2 "--shard 4/3 (expected K/N" study "$tmp/s.yaml" --shard 4/3 --out "$tmp/bad"
expect_2 "--shard 2 (expected K/N" study "$tmp/s.yaml" --shard 2 --out "$tmp/bad"
expect_2 "holds shard 1/3 of this study, not 2/3" study "$tmp/s.yaml" --shard 2/3 --out "$tmp/shard1"
expect_2 "holds shard 1/3 of a study" study "$tmp/s.yaml" --out "$tmp/shard1"
expect_2 "holds a whole study's runs" study "$tmp/s.yaml" --shard 1/3 --out "$tmp/whole"
expect_2 "holds a shard of another study" study "$tmp/other.yaml" --shard 1/3 --out "$tmp/shard1"
cp -r "$tmp/shard1" "$tmp/shard1copy"
expect_2 "overlapping shards" study merge --out "$tmp/bad" "$tmp/shard1" "$tmp/shard1copy" "$tmp/shard2" "$tmp/shard3"
expect_2 "shard 3/3 is missing" study merge --out "$tmp/bad" "$tmp/shard1" "$tmp/shard2"
"$cefc" study "$tmp/other.yaml" --shard 3/3 --out "$tmp/other3" --no-figures --quiet
expect_2 "is a shard of another study" study merge --out "$tmp/bad" "$tmp/shard1" "$tmp/shard2" "$tmp/other3"
"$cefc" study "$tmp/s.yaml" --shard 2/2 --out "$tmp/half2" --no-figures --quiet
expect_2 "the shards of one split have one N" study merge --out "$tmp/bad" "$tmp/shard1" "$tmp/half2"
expect_2 "no shard.json" study merge --out "$tmp/bad" "$tmp/whole"
expect_2 "is not the study of the shards" study merge --out "$tmp/bad" --study "$tmp/other.yaml" "$tmp"/shard{1,2,3}
sed -i 's|time.duration: 5|time.duration: 6|' "$tmp/s.yaml"   # the study changed after its shards ran
expect_2 "the study file or a base file changed" study merge --out "$tmp/bad" "$tmp"/shard{1,2,3}
[ ! -e "$tmp/bad" ] || fail "a refused merge wrote $tmp/bad"
sed -i 's|time.duration: 6|time.duration: 5|' "$tmp/s.yaml"
expect_2 "holds a shard (shard.json)" study merge --out "$tmp/shard1" "$tmp"/shard{2,3}
# --shard 1/1: a shard (shard.json), merged alone.
"$cefc" study "$tmp/s.yaml" --shard 1/1 --out "$tmp/one" --jobs 2 --no-figures --quiet
[ -s "$tmp/one/shard.json" ] || fail "--shard 1/1 wrote no shard.json"
"$cefc" study merge --out "$tmp/onem" --no-figures --quiet "$tmp/one"
same "$tmp/onem/runs.csv" "$tmp/whole/runs.csv" || fail "--shard 1/1 merged != whole"
# Distributed (each run a lockstep `cefc run`): 2 runs, 2 shards, merged with their runs/.
cat > "$tmp/d.yaml" <<EOF
base: $scenarios/paper.yaml
set: {time.duration: 2}
grid:
  law.q: [1, 5]
EOF
"$cefc" study "$tmp/d.yaml" --distributed lockstep --out "$tmp/dwhole" --no-figures --quiet
for k in 1 2; do "$cefc" study "$tmp/d.yaml" --distributed lockstep --shard "$k/2" --out "$tmp/d$k" --no-figures --quiet; done
"$cefc" study merge --out "$tmp/dmerged" --no-figures --quiet "$tmp/d1" "$tmp/d2"
same "$tmp/dmerged/runs.csv" "$tmp/dwhole/runs.csv" || fail "distributed: merged != whole"
[ "$(find "$tmp/dmerged/runs" -mindepth 1 -maxdepth 1 -type d | wc -l)" -eq 2 ] || fail "distributed: the runs' directories not merged"
[ "$(ls "$tmp/dmerged/runs" | sort)" = "$(ls "$tmp/dwhole/runs" | sort)" ] || fail "distributed: runs/ is not the whole study's"
for d in "$tmp"/dmerged/runs/*/; do [ -s "$d/summary.json" ] || fail "distributed: $d without summary.json"; done
echo "OK: 24 runs whole = 3 shards merged, row for row (report.md byte for byte); resume per shard; 15 mistakes refused; 1/1; distributed shards merged"
