#!/usr/bin/python3
"""`cefc study` end to end for every shape: no axis, one axis (a delay sweep), two axes
and three axes, on the paper's scenario (short runs, in process).

    study_shapes_test.py CEFC WORK_DIR

- one axis with --no-figures: report.md written by cefc (a table per metric, a row per
  delay and a column per law, the mean over the seeds as runs.csv gives it) and no figure;
- the same with figures and --figure-format png,svg: figures/lines.png and lines.svg, a
  picture (not blank) at 150 dpi with a line per law: the plot's pixels in each law's
  colour (matplotlib's first colours, in the order of the cases);
- no axis: report.md with a row per series and figures/bars.png;
- two axes: report.md with a table per series and metric, and a heatmap per metric;
- three axes: report.md and one figure per pair of axes per metric (3 x 3).
Exit 0 when all pass; 1 with the failures listed.
"""
import csv
import os
import shutil
import statistics
import struct
import subprocess
import sys
import zlib

import matplotlib.image as mpimg
import numpy as np

failures = []
SCENARIO = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "scenarios", "paper.yaml")
TAB = [(0x1f, 0x77, 0xb4), (0xff, 0x7f, 0x0e), (0x2c, 0xa0, 0x2c)]  # matplotlib C0, C1, C2
LAWS = ("cases:\n  - {name: baseline, set: {law.name: baseline}}\n"
        "  - {name: coupled-q5, set: {law.name: coupled, law.q: 5}}\n")


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def study(cefc, work, name, body, *args):
    d = os.path.join(work, name)
    os.makedirs(d)
    with open(os.path.join(d, "s.yaml"), "w") as f:
        f.write(f"title: {name}\nbase: {os.path.abspath(SCENARIO)}\nset: {{time.duration: 30}}\n{body}")
    out = os.path.join(d, "out")
    p = subprocess.run([cefc, "study", os.path.join(d, "s.yaml"), "--out", out, "--jobs", "2", "--quiet", *args],
                       stdout=subprocess.PIPE, stderr=subprocess.PIPE, timeout=300)
    check(p.returncode == 0, f"{name}: cefc study exit 0 (got {p.returncode}: {p.stderr.decode()[-400:]})")
    return out


def read(path):
    return open(path, encoding="utf-8").read() if os.path.exists(path) else ""


def figures(out):
    d = os.path.join(out, "figures")
    return sorted(f for f in os.listdir(d) if not f.endswith(".log")) if os.path.isdir(d) else []


def png_dpi(path):
    """The PNG's pHYs resolution in dots per inch (None without one)."""
    data = open(path, "rb").read()
    at = 8
    while at < len(data):
        size, kind = struct.unpack(">I4s", data[at:at + 8])
        if kind == b"pHYs":
            ppm_x, _, unit = struct.unpack(">IIB", data[at + 8:at + 17])
            return ppm_x * 0.0254 if unit == 1 else None
        if zlib.crc32(data[at + 4:at + 8 + size]) != struct.unpack(">I", data[at + 8 + size:at + 12 + size])[0]:
            return None
        at += 12 + size
    return None


def picture(path):
    """The fraction of pixels that are not the background, and the count of pixels near
    each of TAB's colours."""
    img = (mpimg.imread(path)[:, :, :3] * 255).astype(int)
    flat = img.reshape(-1, 3)
    colors, counts = np.unique(flat, axis=0, return_counts=True)
    bg = colors[np.argmax(counts)]
    drawn = np.any(np.abs(flat - bg) > 25, axis=1).mean()
    near = [int((np.abs(flat - np.array(c)).max(axis=1) <= 12).sum()) for c in TAB]
    return drawn, near


def mean_formation_time(out, law, delay):
    rows = [r for r in csv.DictReader(open(os.path.join(out, "runs.csv")))
            if r["case"] == law and r["netem.delay"] == delay and r["formation_time_s"]]
    return statistics.mean(float(r["formation_time_s"]) for r in rows) if rows else None


def one_axis(cefc, work):
    body = LAWS + "grid:\n  netem.delay: [\"\", \"delay 50ms\", \"delay 200ms\"]\n  seed: [1, 2]\n"
    out = study(cefc, work, "one_axis_nofig", body, "--no-figures")
    md = read(os.path.join(out, "report.md"))
    check(md.startswith("# one_axis_nofig"), "one axis, --no-figures: report.md written")
    check("| netem.delay | baseline | coupled-q5 |" in md, "one axis: a row per delay, a column per law")
    for delay in ("delay 50ms", "delay 200ms"):
        check(f"| {delay} |" in md, f"one axis: the row of {delay}")
    ft = mean_formation_time(out, "baseline", "delay 50ms")
    check(ft is not None and f"| delay 50ms | {ft:.2f}" in md,
          f"one axis: baseline at 50 ms is the mean over the seeds of runs.csv ({ft})")
    check(figures(out) == [], f"one axis, --no-figures: no figure ({figures(out)})")

    out = study(cefc, work, "one_axis", body, "--figure-format", "png,svg")
    check(read(os.path.join(out, "report.md")).startswith("# one_axis"), "one axis with figures: report.md")
    check(figures(out) == ["lines.png", "lines.svg"], f"one axis: figures/lines.png and .svg ({figures(out)})")
    png = os.path.join(out, "figures", "lines.png")
    if os.path.exists(png):
        dpi = png_dpi(png)
        check(dpi is not None and abs(dpi - 150) < 0.5, f"one axis: lines.png at 150 dpi ({dpi})")
        drawn, near = picture(png)
        check(drawn > 0.02, f"one axis: lines.png is a picture ({100 * drawn:.1f} % drawn)")
        check(near[0] > 200 and near[1] > 200 and near[2] < 50,
              f"one axis: a line per law, two laws (pixels of C0, C1, C2: {near})")
    check("<svg" in read(os.path.join(out, "figures", "lines.svg")), "one axis: lines.svg is an SVG")


def other_shapes(cefc, work):
    out = study(cefc, work, "no_axis", LAWS + "grid:\n  seed: [1, 2]\n")
    md = read(os.path.join(out, "report.md"))
    check("| baseline |" in md and "| coupled-q5 |" in md, "no axis: report.md has a row per series")
    check(figures(out) == ["bars.png"], f"no axis: figures/bars.png ({figures(out)})")

    out = study(cefc, work, "two_axes", LAWS + "grid:\n  netem.delay: [\"\", \"delay 100ms\"]\n"
                "  netem.loss: [\"\", \"loss 20%\"]\n  seed: [1]\n")
    md = read(os.path.join(out, "report.md"))
    check("baseline (netem.loss down, netem.delay across)" in md and "| loss 20% |" in md and
          "coupled-q5 (netem.loss down" in md, "two axes: report.md, a table per series, the second axis down")
    check(figures(out) == ["converged.png", "formation_time_s.png", "leader_iae.png"],
          f"two axes: a heatmap per metric ({figures(out)})")
    png = os.path.join(out, "figures", "formation_time_s.png")
    if os.path.exists(png):
        check(abs((png_dpi(png) or 0) - 150) < 0.5, "two axes: heatmaps at 150 dpi")

    out = study(cefc, work, "three_axes", "grid:\n  law.k: [1, 2]\n  netem.delay: [\"\", \"delay 100ms\"]\n"
                "  netem.loss: [\"\", \"loss 20%\"]\n")
    check(read(os.path.join(out, "report.md")).startswith("# three_axes"), "three axes: report.md")
    got = figures(out)
    check(len(got) == 9 and all("_x_" in f for f in got), f"three axes: a figure per pair per metric ({got})")


def main(cefc, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    one_axis(cefc, work)
    other_shapes(cefc, work)
    print(f"{len(failures)} failure(s)" if failures else "study shapes OK")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        raise SystemExit(__doc__)
    sys.exit(main(*sys.argv[1:]))
