#!/usr/bin/python3
"""Heatmaps and a markdown table of studies/stability.yaml's runs.csv.

usage: plot_stability.py RUNS_CSV OUT_DIR
One heatmap per (delay, value): rows law x n, columns (k, dt); the value is the formation
time over the chain-free bound (core/bounds.hpp); blank = did not converge or failed.
Writes OUT_DIR/<delay>_ratio_chain_free.png and prints the table (markdown) on stdout.
"""
import csv
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    rows = list(csv.DictReader(open(sys.argv[1])))
    out = sys.argv[2]
    laws = list(dict.fromkeys(r["law"] for r in rows))
    ns = sorted({int(r["chain.n"]) for r in rows})
    cols = sorted({(float(r["law.k"]), float(r["time.dt"])) for r in rows})
    delays = list(dict.fromkeys(r["netem.delay"] for r in rows))
    for d in delays:
        grid, labels = [], []
        for law in laws:
            for n in ns:
                line = []
                for k, dt in cols:
                    m = [r for r in rows if r["law"] == law and int(r["chain.n"]) == n and
                         float(r["law.k"]) == k and float(r["time.dt"]) == dt and r["netem.delay"] == d]
                    v = m[0]["ratio_chain_free"] if m else ""
                    line.append(float(v) if v else float("nan"))
                grid.append(line)
                labels.append(f"{law} n={n}")
        fig, ax = plt.subplots(figsize=(7, 0.28 * len(labels) + 1.5))
        im = ax.imshow(grid, aspect="auto", cmap="viridis_r", vmin=1.0, vmax=6.0)
        ax.set_yticks(range(len(labels)), labels, fontsize=7)
        ax.set_xticks(range(len(cols)), [f"k={k:g}\ndt={dt:g}" for k, dt in cols], fontsize=7)
        for i, line in enumerate(grid):
            for j, v in enumerate(line):
                ax.text(j, i, "-" if v != v else f"{v:.2f}", ha="center", va="center", fontsize=6,
                        color="w" if v == v and v > 3.5 else "k")
        ax.set_title(f"formation time / T_free, delay '{d or 'none'}' (blank: not converged)", fontsize=9)
        fig.colorbar(im, ax=ax, fraction=0.03)
        fig.tight_layout()
        name = (d or "nodelay").replace(" ", "_")
        fig.savefig(f"{out}/{name}_ratio_chain_free.png", dpi=110)
        plt.close(fig)
    print("| law | n | k | dt | delay | formation time [s] | / T_ref | / T_free |")
    print("|---|---|---|---|---|---|---|---|")
    for r in rows:
        conv = r.get("converged") == "1"
        ft = r["formation_time_s"] if conv and r["formation_time_s"] else "never"
        print(f"| {r['law']} | {r['chain.n']} | {r['law.k']} | {r['time.dt']} | {r['netem.delay'] or '-'} | "
              f"{ft} | {r['ratio_leader_on_reference'] or '-'} | {r['ratio_chain_free'] or '-'} |")


if __name__ == "__main__":
    main()
