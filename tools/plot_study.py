#!/usr/bin/python3
"""Heatmaps and report.md for a `cefc study` results directory.

    plot_study.py DIR

Reads DIR/runs.csv; writes DIR/figures/<group>_<metric>.png (one panel per law, the
heatmap over delay x loss when the study sweeps netem.delay and netem.loss, else over
its first two swept axes; repeated runs such as seeds are averaged) and DIR/report.md
(per law: the nominal formation time and the smallest delay and loss at which it has
doubled or the formation no longer converges).
"""
import csv
import math
import os
import re
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

METRICS = [
    ("formation_time_s", "formation time [s]"),
    ("leader_iae", "leader IAE [m s]"),
    ("max_follower_error", "max follower error [m]"),
    ("converged", "converged (fraction of runs)"),
]
UNIT = {"s": 1e3, "sec": 1e3, "secs": 1e3, "ms": 1.0, "msec": 1.0, "msecs": 1.0,
        "us": 1e-3, "usec": 1e-3, "usecs": 1e-3, "%": 1.0, "": 1.0}


def sort_key(label):
    """Empty first, then by the first number (times in ms), bursty models last."""
    bursty = any(w in label for w in ("gemodel", "state"))
    m = re.search(r"([0-9.]+)\s*([a-z%]*)", label)
    v = 0.0
    if m:
        v = float(m.group(1)) * UNIT.get(m.group(2).lower(), 1.0)
    return (bursty, v, label)


def show(label):
    return label if label else "none"


def fnum(x):
    try:
        return float(x)
    except ValueError:
        return math.nan


def main(out):
    with open(os.path.join(out, "runs.csv"), newline="") as f:
        rows = list(csv.DictReader(f))
    if not rows:
        raise SystemExit("runs.csv has no runs")
    header = list(rows[0].keys())
    swept = header[1:header.index("law_label")]
    varying = [c for c in swept if len({r[c] for r in rows}) > 1]
    if "netem.delay" in swept and "netem.loss" in swept:
        xa, ya = "netem.delay", "netem.loss"
    else:
        axes = [c for c in varying if c not in ("seed",) and not c.startswith("law")]
        cand = [c for c in axes if "delay" in c] + [c for c in axes if "loss" in c]
        cand += [c for c in axes if c not in cand]
        if len(cand) < 2:
            raise SystemExit("need two swept axes besides the law and the seed")
        xa, ya = cand[0], cand[1]
    # Panels per law; figures per remaining swept column (e.g. the scenario); seeds and
    # the law's own case columns are folded.
    law_cols = {c for c in swept if len({(r[c], r["law_label"]) for r in rows}) == len({r["law_label"] for r in rows})
                and len({r[c] for r in rows}) == len({r["law_label"] for r in rows})}
    group_cols = [c for c in varying if c not in (xa, ya, "seed") and c not in law_cols]
    laws = sorted({r["law_label"] for r in rows}, key=lambda s: (s.split()[0] != "baseline", s))
    xs = sorted({r[xa] for r in rows}, key=sort_key)
    ys = sorted({r[ya] for r in rows}, key=sort_key)
    groups = sorted({tuple(r[c] for c in group_cols) for r in rows})
    figdir = os.path.join(out, "figures")
    os.makedirs(figdir, exist_ok=True)

    def cell(sel, metric):
        if not sel:
            return math.nan
        if metric == "converged":
            return sum(fnum(r["converged"]) for r in sel) / len(sel)
        vals = [fnum(r[metric]) for r in sel]
        if any(math.isnan(v) for v in vals):  # formation never completed in some run
            return math.nan
        return sum(vals) / len(vals)

    report = ["# Study report", "",
              f"{len(rows)} runs from `runs.csv`; axes: {xa} (x) and {ya} (y); "
              + (f"groups by {', '.join(group_cols)}; " if group_cols else "")
              + "cells average the other swept values (seeds). Formation time is blank where "
              "some run never completed the formation.", ""]
    for g in groups:
        gname = "_".join(g) if g else "all"
        gsel = [r for r in rows if tuple(r[c] for c in group_cols) == g]
        table = {}
        for law in laws:
            for x in xs:
                for y in ys:
                    sel = [r for r in gsel if r["law_label"] == law and r[xa] == x and r[ya] == y]
                    table[(law, x, y)] = {m: cell(sel, m) for m, _ in METRICS}
        for metric, title in METRICS:
            fig, axs = plt.subplots(1, len(laws), figsize=(3.2 * len(laws) + 1.0, 3.2), squeeze=False)
            vals = [table[(law, x, y)][metric] for law in laws for x in xs for y in ys]
            finite = [v for v in vals if not math.isnan(v)]
            vmin, vmax = (min(finite), max(finite)) if finite else (0, 1)
            if metric == "converged":
                vmin, vmax = 0.0, 1.0
            for a, law in zip(axs[0], laws):
                z = [[table[(law, x, y)][metric] for x in xs] for y in ys]
                im = a.imshow(z, origin="lower", aspect="auto", vmin=vmin, vmax=vmax, cmap="viridis")
                a.set_xticks(range(len(xs)))
                a.set_xticklabels([show(x).replace("delay ", "") for x in xs], rotation=45, fontsize=7)
                a.set_yticks(range(len(ys)))
                a.set_yticklabels([show(y).replace("loss ", "") for y in ys], fontsize=7)
                a.set_title(law, fontsize=9)
                a.set_xlabel(xa, fontsize=8)
                for iy, row in enumerate(z):
                    for ix, v in enumerate(row):
                        txt = "-" if math.isnan(v) else (f"{v:.2f}" if metric == "converged" or v < 10 else f"{v:.0f}")
                        a.text(ix, iy, txt, ha="center", va="center", fontsize=6, color="w")
            axs[0][0].set_ylabel(ya, fontsize=8)
            fig.colorbar(im, ax=axs[0].tolist(), shrink=0.8).set_label(title, fontsize=8)
            fig.suptitle(f"{gname}: {title}", fontsize=10)
            name = f"{gname}_{metric}.png"
            fig.savefig(os.path.join(figdir, name), dpi=80)
            plt.close(fig)
        report += [f"## {gname}", ""]
        x0, y0 = xs[0], ys[0]
        report += ["| law | nominal formation time [s] | nominal leader IAE [m s] | "
                   f"2x formation time at {xa} ({ya} {show(y0)}) | not converged from {xa} | "
                   f"2x formation time at {ya} ({xa} {show(x0)}) | not converged from {ya} |",
                   "|---|---|---|---|---|---|---|"]
        for law in laws:
            nom = table[(law, x0, y0)]
            ft0 = nom["formation_time_s"]

            def first(seq, pick, pred):
                for v in seq:
                    if pred(table[pick(v)]):
                        return show(v)
                return "none up to the grid's end"

            degraded = (lambda c: math.isnan(c["formation_time_s"]) or c["formation_time_s"] >= 2 * ft0)
            unconv = (lambda c: c["converged"] < 1.0)
            if nom["converged"] < 1.0:
                report.append(f"| {law} | {'never' if math.isnan(ft0) else f'{ft0:.2f}'} | "
                              f"{nom['leader_iae']:.2f} | nominal run does not converge | - | - | - |")
                continue
            report.append(
                f"| {law} | {ft0:.2f} | {nom['leader_iae']:.2f} | "
                f"{first(xs, lambda x: (law, x, y0), degraded)} | {first(xs, lambda x: (law, x, y0), unconv)} | "
                f"{first(ys, lambda y: (law, x0, y), degraded)} | {first(ys, lambda y: (law, x0, y), unconv)} |")
        report.append("")
        for metric, title in METRICS[:1] + METRICS[3:]:
            for law in laws:
                report += [f"{title}, {law} ({ya} down, {xa} across):", "",
                           "| | " + " | ".join(show(x) for x in xs) + " |",
                           "|---" * (len(xs) + 1) + "|"]
                for y in ys:
                    cells = []
                    for x in xs:
                        v = table[(law, x, y)][metric]
                        cells.append("never" if math.isnan(v) else f"{v:.2f}")
                    report.append(f"| {show(y)} | " + " | ".join(cells) + " |")
                report.append("")
        report += [f"![{gname} {m}](figures/{gname}_{m}.png)" for m, _ in METRICS] + [""]
    with open(os.path.join(out, "report.md"), "w") as f:
        f.write("\n".join(report))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
