#!/usr/bin/python3
"""The measured converged / not-converged map of studies/delay_map.yaml with the predicted
boundaries drawn over it (docs/stability.md, "The measured map").

  /usr/bin/python3 studies/plot_delay_map.py results/delay_map/runs.csv docs/figures/stability

Writes delay_map.png into the figure directory and prints the markdown table of the runs.
Predicted (studies/delay_model.py): meet_delay with a fixed beta is unstable from the
smallest n whose leader-tail characteristic equation has a root with Re s >= 0
(boundary_n); with its schedule no n and d are; the meet law converges only while its
steady leader lag v_0 d ((n - 1) / (2 beta) + 1) stays below the threshold.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import delay_model  # noqa: E402

K, BETA, DT, V0, THRESHOLD = 1.0, 1.0, 0.01, 0.3, 0.05
LAWS = [("meet", "meet (beta = 1)"), ("meet_delay", "meet_delay (scheduled beta)"),
        ("meet_delay-fixed", "meet_delay, fixed beta = 1")]


def delay_ms(network):
    for part in network.split(";"):
        words = part.replace("default=", "").split()
        if len(words) >= 2 and words[0] == "delay":
            return float(words[1].rstrip("ms"))
    return 0.0


def load(path):
    rows = []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            r["d_ms"] = delay_ms(r["netem.delay"])
            r["n"] = int(r["n"])
            rows.append(r)
    return rows


def predicted_fixed(delays_ms):
    return [delay_model.boundary_n(K, BETA, d / 1000.0, DT) for d in delays_ms]


def predicted_meet(d_ms):
    """Largest n whose meet-law lag is below the threshold at delay d (inf at d = 0)."""
    if d_ms == 0:
        return None
    return 1 + 2 * BETA * (THRESHOLD / (V0 * d_ms / 1000.0) - 1)


def plot(rows, out_dir):
    delays = sorted({r["d_ms"] for r in rows})
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.8), sharey=True)
    for ax, (law, title) in zip(axes, LAWS):
        for r in (r for r in rows if r["law"] == law):
            ok = r["converged"] == "1"
            far = r["final_max_error"] == "" or float(r["final_max_error"]) > 0.5
            ax.plot(r["d_ms"], r["n"], "o" if ok else "x", ms=8,
                    color="tab:green" if ok else ("tab:red" if far else "tab:orange"))
        if law == "meet_delay-fixed":
            bn = predicted_fixed(delays)
            pts = [(d, n) for d, n in zip(delays, bn) if n is not None]
            ax.plot([p[0] for p in pts], [p[1] - 0.5 for p in pts], "k--",
                    label="predicted: unstable above (k (n-1)(d+dt) ~ 3.7)")
        if law == "meet":
            ds = [d for d in delays if d > 0]
            ax.plot(ds, [predicted_meet(d) for d in ds], "k--", label="predicted: leader lag = threshold")
        if law == "meet_delay":
            ax.plot([], [], "k--", label="predicted: stable for every n, d")
        ax.set_yscale("log")
        ax.set_xlabel("one-way delay d on every link [ms]")
        ax.set_title(title)
        ax.legend(loc="upper right", fontsize=8)
        ax.grid(True, alpha=0.3)
    axes[0].set_ylabel("chain length n")
    for a in axes:
        a.plot([], [], "o", color="tab:green", label="converged")
        a.plot([], [], "x", color="tab:orange", label="not converged, final error < 0.5 m")
        a.plot([], [], "x", color="tab:red", label="not converged, final error > 0.5 m")
    axes[2].legend(loc="upper right", fontsize=8)
    fig.tight_layout()
    os.makedirs(out_dir, exist_ok=True)
    fig.savefig(os.path.join(out_dir, "delay_map.png"), dpi=110)


def table(rows):
    print("| law | n | delay [ms] | formation time [s] | converged | final max error [m] |")
    print("|---|---|---|---|---|---|")
    for r in sorted(rows, key=lambda r: (r["law"], r["n"], r["d_ms"])):
        ft = r["formation_time_s"] or "never"
        fe = r["final_max_error"] or "-"
        if fe != "-":
            fe = "%.3g" % float(fe)
        print(f"| {r['law']} | {r['n']} | {r['d_ms']:g} | {ft} | {'yes' if r['converged'] == '1' else 'no'} | {fe} |")


def main():
    if len(sys.argv) != 3:
        sys.exit("usage: plot_delay_map.py runs.csv FIGURE_DIR")
    rows = load(sys.argv[1])
    plot(rows, sys.argv[2])
    table(rows)


if __name__ == "__main__":
    main()
