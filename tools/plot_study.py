#!/usr/bin/python3
"""Figures of a `cefc study` results directory (report.md is cefc's own).

    plot_study.py DIR [--format png,svg,pdf]

Reads DIR/study.json (the shape: series, groups, axes in the study's order with their
numbers and unit, repeats) and DIR/runs.csv, and writes DIR/figures/<group>_<kind>.<ext>
for the formation time, the leader IAE and the fraction of runs converged:

    no axis     bars.<ext>      a bar per series, min-max over the repeats
    one axis    lines.<ext>     a line per series over the swept value: the mean over the
                                repeats with a min-max band; three panels
    two axes    <metric>.<ext>  heatmaps, a panel per series, values to two decimals
    more axes   <metric>_<a>_x_<b>.<ext>  one figure per pair of axes: a row of heatmap
                                panels for each combination of the other axes' values

The formation time is the mean over the runs that formed ("*": not all did; "-": none).
Everything at 150 dpi. Exit 0 on success, 1 with a one-line message otherwise.
"""
import csv
import itertools
import json
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

DPI = 150
MAX_ROWS = 12
METRICS = [("formation_time_s", "formation time [s]"),
           ("leader_iae", "leader IAE [m s]"),
           ("converged", "fraction of runs converged")]


def fnum(x):
    try:
        v = float(x)
    except ValueError:
        return math.nan
    return v


class Cells:
    """runs.csv aggregated: (group, series, axis labels...) -> the runs' metrics."""

    def __init__(self, out, shape):
        with open(os.path.join(out, "runs.csv"), newline="") as f:
            rows = list(csv.DictReader(f))
        if not rows:
            raise ValueError("runs.csv has no runs")
        self.shape = shape
        self.axes = shape["axes"]
        # Without cases the series is the law, unless the law varies along the axes.
        self.one_series = shape["series"] == "law_label" and len({r["law_label"] for r in rows}) > 1
        self.cells = {}
        self.groups, self.series = [], []
        for r in rows:
            g = ", ".join(r[c] for c in shape["groups"])
            s = r[shape["series"]] if not self.one_series else "all runs"
            if g not in self.groups:
                self.groups.append(g)
            if s not in self.series:
                self.series.append(s)
            key = (g, s) + tuple(r[a["key"]] for a in self.axes)
            c = self.cells.setdefault(key, {"ft": [], "iae": [], "conv": [], "runs": 0})
            c["runs"] += 1
            ft = fnum(r["formation_time_s"]) if r["formation_time_s"] else math.nan
            if not math.isnan(ft):
                c["ft"].append(ft)
            iae = fnum(r["leader_iae"])
            if not math.isnan(iae):
                c["iae"].append(iae)
            c["conv"].append(1.0 if r["converged"] == "1" else 0.0)

    def stat(self, g, s, labels, metric):
        """(mean, min, max, all formed) of one cell; NaN when there is nothing."""
        c = self.cells.get((g, s) + tuple(labels))
        if not c:
            return math.nan, math.nan, math.nan, True
        vals = {"formation_time_s": c["ft"], "leader_iae": c["iae"], "converged": c["conv"]}[metric]
        complete = metric != "formation_time_s" or len(c["ft"]) == c["runs"]
        if not vals:
            return math.nan, math.nan, math.nan, complete
        return sum(vals) / len(vals), min(vals), max(vals), complete


def axis_title(a):
    return a["key"] + (f" [{a['unit']}]" if a.get("unit") else "")


def show(label):
    return label if label else "none"


def safe(text):
    return re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-") or "all"


def save(fig, out, name, formats):
    for ext in formats:
        fig.savefig(os.path.join(out, f"{name}.{ext}"), dpi=DPI)
    plt.close(fig)


def plot_bars(cells, g, path, formats):
    fig, axs = plt.subplots(1, 3, figsize=(11, 3.6))
    xs = range(len(cells.series))
    for ax, (metric, title) in zip(axs, METRICS):
        st = [cells.stat(g, s, [], metric) for s in cells.series]
        mean = [v[0] for v in st]
        err = [[m - v[1] if not math.isnan(m) else 0 for m, v in zip(mean, st)],
               [v[2] - m if not math.isnan(m) else 0 for m, v in zip(mean, st)]]
        ax.bar(xs, [0 if math.isnan(m) else m for m in mean], yerr=err, capsize=3, color="tab:blue")
        ax.set_xticks(list(xs))
        ax.set_xticklabels(cells.series, rotation=30, ha="right", fontsize=8)
        ax.set_title(title, fontsize=9)
        ax.grid(True, axis="y", alpha=0.3)
    fig.suptitle((g + ": " if g else "") + "mean over the repeats, min-max bars", fontsize=10)
    fig.tight_layout()
    save(fig, *path, formats)


def plot_lines(cells, g, path, formats):
    a = cells.axes[0]
    numeric = a.get("numbers") is not None
    xs = a["numbers"] if numeric else list(range(len(a["labels"])))
    fig, axs = plt.subplots(1, 3, figsize=(13, 4))
    for ax, (metric, title) in zip(axs, METRICS):
        for s in cells.series:
            st = [cells.stat(g, s, [lab], metric) for lab in a["labels"]]
            pts = sorted((x, v) for x, v in zip(xs, st) if not math.isnan(v[0]))
            if not pts:
                continue
            px = [p[0] for p in pts]
            line, = ax.plot(px, [p[1][0] for p in pts], "o-", lw=1.4, ms=4, label=s)
            ax.fill_between(px, [p[1][1] for p in pts], [p[1][2] for p in pts], color=line.get_color(),
                            alpha=0.2, lw=0)
        ax.set_xlabel(axis_title(a))
        ax.set_ylabel(title)
        if metric == "converged":
            ax.set_ylim(-0.05, 1.05)
        if not numeric:
            ax.set_xticks(xs)
            ax.set_xticklabels([show(lab) for lab in a["labels"]], rotation=30, ha="right", fontsize=8)
        ax.grid(True, alpha=0.3)
    axs[0].legend(fontsize=8)
    fig.suptitle((g + ": " if g else "") + f"over {a['key']}: mean over the repeats, min-max band"
                 + " (formation time: the runs that formed)", fontsize=10)
    fig.tight_layout()
    save(fig, *path, formats)


def heatmap(ax, z, done, xa, ya, vmin, vmax, left, bottom):
    """One panel; tick labels and axis labels on the left column and the bottom row."""
    im = ax.imshow(z, origin="lower", aspect="auto", vmin=vmin, vmax=vmax, cmap="viridis")
    ax.set_xticks(range(len(xa["labels"])))
    ax.set_xticklabels([show(x) for x in xa["labels"]] if bottom else [], rotation=45, ha="right", fontsize=7)
    ax.set_yticks(range(len(ya["labels"])))
    ax.set_yticklabels([show(y) for y in ya["labels"]] if left else [], fontsize=7)
    if bottom:
        ax.set_xlabel(axis_title(xa), fontsize=8)
    for iy, row in enumerate(z):
        for ix, v in enumerate(row):
            txt = "-" if math.isnan(v) else f"{v:.2f}" + ("" if done[iy][ix] else "*")
            ax.text(ix, iy, txt, ha="center", va="center", fontsize=6, color="0.3" if math.isnan(v) else "w")
    return im


def plot_heatmaps(cells, g, metric, title, ia, ib, path, formats):
    """Axes ia (x) and ib (y); a row of panels per combination of the other axes."""
    xa, ya = cells.axes[ia], cells.axes[ib]
    others = [k for k in range(len(cells.axes)) if k not in (ia, ib)]
    combos = list(itertools.product(*[cells.axes[k]["labels"] for k in others]))[:MAX_ROWS]
    nr, nc = len(combos), len(cells.series)
    fig, axs = plt.subplots(nr, nc, figsize=(3.2 * nc + 2.4, 2.9 * nr + 1.2), squeeze=False, layout="constrained")
    grids = {}
    for r, combo in enumerate(combos):
        for c, s in enumerate(cells.series):
            z, done = [], []
            for y in ya["labels"]:
                zr, dr = [], []
                for x in xa["labels"]:
                    lab = [None] * len(cells.axes)
                    lab[ia], lab[ib] = x, y
                    for k, v in zip(others, combo):
                        lab[k] = v
                    m, _, _, complete = cells.stat(g, s, lab, metric)
                    zr.append(m)
                    dr.append(complete)
                z.append(zr)
                done.append(dr)
            grids[(r, c)] = (z, done)
    finite = [v for z, _ in grids.values() for row in z for v in row if not math.isnan(v)]
    vmin, vmax = (min(finite), max(finite)) if finite else (0.0, 1.0)
    if metric == "converged":
        vmin, vmax = 0.0, 1.0
    im = None
    for (r, c), (z, done) in grids.items():
        im = heatmap(axs[r][c], z, done, xa, ya, vmin, vmax, c == 0, r == nr - 1)
        if r == 0:
            axs[r][c].set_title(cells.series[c], fontsize=9)
        if c == 0:
            at = "\n".join(f"{cells.axes[k]['key']} = {show(v)}" for k, v in zip(others, combos[r]))
            axs[r][c].set_ylabel((at + "\n\n" if at else "") + axis_title(ya), fontsize=8)
    fig.colorbar(im, ax=axs.ravel().tolist(), shrink=0.8).set_label(title, fontsize=8)
    fig.suptitle((g + ": " if g else "") + title + " (mean over the repeats; *: not every run formed)",
                 fontsize=10)
    save(fig, *path, formats)


def main(argv):
    args = argv[1:]
    formats = ["png"]
    if "--format" in args:
        j = args.index("--format")
        formats = [f for f in args[j + 1].split(",") if f]
        del args[j:j + 2]
    if len(args) != 1 or any(f not in ("png", "svg", "pdf") for f in formats):
        print(__doc__, file=sys.stderr)
        return 2
    out = args[0]
    try:
        with open(os.path.join(out, "study.json")) as f:
            shape = json.load(f)
        cells = Cells(out, shape)
        figdir = os.path.join(out, "figures")
        os.makedirs(figdir, exist_ok=True)
        written = 0
        for g in cells.groups:
            prefix = safe(g) + "_" if g else ""
            n = len(cells.axes)
            if n == 0:
                plot_bars(cells, g, (figdir, prefix + "bars"), formats)
                written += 1
            elif n == 1:
                plot_lines(cells, g, (figdir, prefix + "lines"), formats)
                written += 1
            for metric, title in METRICS if n >= 2 else []:
                for ia, ib in ([(0, 1)] if n == 2 else itertools.combinations(range(n), 2)):
                    name = prefix + metric if n == 2 else \
                        f"{prefix}{metric}_{safe(cells.axes[ia]['key'])}_x_{safe(cells.axes[ib]['key'])}"
                    plot_heatmaps(cells, g, metric, title, ia, ib, (figdir, name), formats)
                    written += 1
        print(f"plot_study.py: {written} figure(s) x {','.join(formats)} in {figdir}")
        return 0
    except Exception as exc:  # one line for the caller's message
        print(f"plot_study.py: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
