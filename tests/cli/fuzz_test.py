#!/usr/bin/python3
"""Bounded, seeded fuzzing of `cefc`'s input paths (ctest cli.fuzz).

fuzz_test.py CEFC SOURCE_DIR [--seed S] [--cases N] [--budget-s T]

Mutates scenarios/paper.yaml (text and value mutations), netem spec strings (through
--set network.default=...) and the study files in studies/, runs `cefc sim` or
`cefc study --check` on each (short runs: 0.5 s simulated, no figures), each under a timeout,
and asserts for every case: no signal, no hang, exit 0 (and then the results were
written) or exit 2 with stderr lines that all start with `cefc:` (one per mistake; a
file with several mistakes lists each). Stops adding
cases when the time budget is spent (the cases done are still all checked).
"""
import argparse
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time

NASTY = ["-1", "0", "1e308", "-1e308", "nan", ".inf", "-.inf", "1e-20", "18446744073709551616",
         "99999999999999999999999", "\"\"", "[]", "{}", "[1, [2]]", "null", "~", "true", "x",
         "0x10", "1e400", "-0", "2147483648", "\"delay 10ms\"", "!!binary AAAA", "&a 1", "*a"]
NETEM = ["delay", "loss", "duplicate", "reorder", "corrupt", "rate", "limit", "slot", "gemodel",
         "state", "distribution", "normal", "jitter"]
UNITS = ["10ms", "1s", "-5ms", "1e9s", "nan", "%", "50%", "150%", "-1%", "1", "0", "1e308",
         "10", "2kbit", "ms", "", "abc"]


def netem_spec(rng):
    words = []
    for _ in range(rng.randint(0, 6)):
        words.append(rng.choice(NETEM) if rng.random() < 0.5 else rng.choice(UNITS))
    return " ".join(words)


def mutate_text(rng, text):
    """Line/character level damage to a YAML document."""
    lines = text.splitlines()
    for _ in range(rng.randint(1, 3)):
        op = rng.randrange(6)
        if not lines:
            lines = [""]
        j = rng.randrange(len(lines))
        if op == 0:
            del lines[j]
        elif op == 1:
            lines.insert(j, lines[rng.randrange(len(lines))])
        elif op == 2 and lines[j]:
            k = rng.randrange(len(lines[j]))
            lines[j] = lines[j][:k] + rng.choice(":{}[],-#'\"&*!| \t0") + lines[j][k + 1:]
        elif op == 3:
            nums = list(re.finditer(r"-?\d+(\.\d+)?(e-?\d+)?", lines[j]))
            if nums:
                m = rng.choice(nums)
                lines[j] = lines[j][:m.start()] + rng.choice(NASTY) + lines[j][m.end():]
        elif op == 4 and lines[j]:
            lines[j] = lines[j][: rng.randrange(len(lines[j]))]
        else:
            lines[j] = " " * rng.randint(1, 4) + lines[j]
    return "\n".join(lines) + "\n"


def check(case, argv, out_dir, timeout_s, failures):
    try:
        p = subprocess.run(argv, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, timeout=timeout_s)
    except subprocess.TimeoutExpired:
        failures.append(f"{case}: hang (> {timeout_s} s): {argv}")
        return None
    err = p.stderr.decode("utf-8", "replace")
    lines = [l for l in err.splitlines() if l.strip()]
    if p.returncode < 0:
        failures.append(f"{case}: signal {-p.returncode}: {argv}\n{err[-800:]}")
    elif p.returncode == 0:
        want = None if "--check" in argv else "summary.json"
        if want and not os.path.isfile(os.path.join(out_dir, want)):
            failures.append(f"{case}: exit 0 without {want}: {argv}")
    elif p.returncode == 2:
        if not lines or not all(l.startswith("cefc: ") for l in lines):
            failures.append(f"{case}: exit 2 but stderr is not 'cefc:' lines: {argv}\n{err[-800:]}")
    else:
        failures.append(f"{case}: exit {p.returncode} (allowed 0 or 2): {argv}\n{err[-800:]}")
    return p.returncode


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cefc")
    ap.add_argument("source")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--cases", type=int, default=300)
    ap.add_argument("--budget-s", type=float, default=60.0)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    paper = open(os.path.join(a.source, "scenarios", "paper.yaml")).read()
    studies_dir = os.path.join(a.source, "studies")
    studies = sorted(f for f in os.listdir(studies_dir) if f.endswith(".yaml"))
    short = ["--set", "time.duration=0.5", "--set", "record.every=10"]
    tmp = tempfile.mkdtemp(prefix="cefc_fuzz_")
    failures, codes = [], {}
    t0 = time.monotonic()
    done = 0
    try:
        for i in range(a.cases):
            if time.monotonic() - t0 > a.budget_s:
                break
            kind = rng.choices(["scenario", "value", "netem", "study"], weights=[4, 3, 3, 2])[0]
            out = os.path.join(tmp, f"out{i}")
            if kind == "scenario":
                f = os.path.join(tmp, f"s{i}.yaml")
                open(f, "w").write(mutate_text(rng, paper))
                argv = [a.cefc, "sim", f, "--out", out, "--no-figures", "--quiet"] + short
            elif kind == "value":
                key = rng.choice(["time.dt", "time.duration", "law.q", "law.k", "law.kd", "limits.v_max",
                                  "metrics.threshold", "record.every", "seed", "robots[1][0]",
                                  "formation[0].L", "formation[0].psi", "reference[0].v[0]",
                                  "fallback.silent_after", "realtime.control_hz", "law.name", "reading"])
                val = rng.choice(NASTY)
                argv = [a.cefc, "sim", os.path.join(a.source, "scenarios", "paper.yaml"), "--out", out,
                        "--no-figures", "--quiet"] + short + ["--set", f"{key}={val}"]
            elif kind == "netem":
                spec = netem_spec(rng).replace('"', "")
                argv = [a.cefc, "sim", os.path.join(a.source, "scenarios", "paper.yaml"), "--out", out,
                        "--no-figures", "--quiet"] + short + ["--set", f'network.default="{spec}"']
            else:
                src = os.path.join(studies_dir, rng.choice(studies))
                text = open(src).read().replace("../scenarios/", os.path.join(a.source, "scenarios") + "/")
                text = mutate_text(rng, text)
                # Keep the study small: one short run per case, whatever the grid says.
                text += "\n" if not text.endswith("\n") else ""
                f = os.path.join(tmp, f"st{i}.yaml")
                open(f, "w").write(text)
                argv = [a.cefc, "study", f, "--out", out, "--jobs", "1", "--no-figures", "--quiet",
                        "--check"]
            rc = check(f"case {i} ({kind})", argv, out, 20, failures)
            codes[rc] = codes.get(rc, 0) + 1
            done += 1
            shutil.rmtree(out, ignore_errors=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"fuzz: seed {a.seed}, {done} cases in {time.monotonic() - t0:.1f} s, exit codes {codes}")
    for f in failures[:20]:
        print("FAIL " + f, file=sys.stderr)
    if done < min(a.cases, 50):
        print(f"FAIL only {done} cases ran within the budget", file=sys.stderr)
        return 1
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
