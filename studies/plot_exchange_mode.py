#!/usr/bin/python3
"""The one-step exchange mode of the coupled law in the delayed reading (docs/stability.md,
"Why coupled q = 5 and adaptive fail on chain6"):

  /usr/bin/python3 studies/plot_exchange_mode.py docs/figures/stability [trajectory.csv]

(a) q*(n): the coupling ratio above which the linearised law's eigenvalue near -1 leaves
    the unit circle, for k dt = 0.005, 0.01, 0.02, with the cases measured in
    docs/reproduce.md, docs/stability.md and docs/assumption1.md;
(b) |z| of that eigenvalue against q on chain6 (n = 6, k dt = 0.01), with the adaptive
    law's |e_{i+1}| = q / k_d on the top axis;
(c) the growth rate of the linearised law on n = 6 against random sample loss, a lost
    sample bridged by the fallback's prediction;
(d) with a trajectory.csv of `cefc sim scenarios/chain6.yaml --set law.q=5`: robot 3's
    applied v_x over the last 0.2 s (its sign alternates every step).
Prints the numbers it draws.
"""
import csv
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import delay_model as m  # noqa: E402

# (n, q, k dt, converged?) as measured (docs/reproduce.md, docs/stability.md, chain6).
MEASURED = [(2, 5, 0.01, True), (2, 10, 0.01, False), (2, 10, 0.005, True), (2, 10, 0.02, False),
            (6, 1, 0.01, True), (6, 5, 0.01, False), (10, 1, 0.01, False), (10, 1, 0.005, True)]
LOSSES = [0.0, 0.01, 0.05, 0.2, 0.5]


def panel_qstar(ax):
    ns = list(range(2, 11))
    for kdt, style in ((0.005, ":"), (0.01, "-"), (0.02, "--")):
        qs = [m.q_star(n, k=1.0, dt=kdt) for n in ns]
        print("q*(n), k dt = %g:" % kdt, ", ".join("n=%d: %.3f" % (n, q) for n, q in zip(ns, qs)))
        ax.plot(ns, qs, "k" + style, label="q*(n), k dt = %g" % kdt)
    shift = {0.005: -0.18, 0.01: 0.0, 0.02: 0.18}  # side by side where the cases share (n, q)
    for n, q, kdt, ok in MEASURED:
        x = n + shift[kdt]
        ax.plot(x, q, "o" if ok else "x", color="tab:green" if ok else "tab:red", ms=8)
        ax.annotate("%g" % kdt, (x, q), textcoords="offset points", xytext=(-8, 7), fontsize=6)
    ax.plot([], [], "o", color="tab:green", label="measured: converges")
    ax.plot([], [], "x", color="tab:red", label="measured: does not")
    ax.set_yscale("log")
    ax.set_xlabel("chain length n")
    ax.set_ylabel("coupling ratio q")
    ax.set_title("(a) exchange mode unstable above q*(n)")
    ax.legend(fontsize=7)
    ax.grid(True, alpha=0.3)


def panel_modulus(ax, kd=50.0):
    qs = np.geomspace(0.2, 30, 40)
    zs = [abs(m.exchange_eigenvalue(6, q)) for q in qs]
    qc = m.q_star(6)
    print("n = 6, k dt = 0.01: |z(q=1)| = %.4f, z(q=5) = %.4f, q* = %.3f (|e_{i+1}| = %.4f m at k_d = 50)"
          % (abs(m.exchange_eigenvalue(6, 1.0)), m.exchange_eigenvalue(6, 5.0).real, qc, qc / kd))
    ax.plot(qs, zs, "k-")
    ax.axhline(1.0, color="gray", lw=0.8)
    ax.axvline(qc, color="tab:red", ls="--", label="q* = %.2f" % qc)
    ax.set_xscale("log")
    ax.set_xlabel("coupling ratio q (n = 6)")
    ax.set_ylabel("|z| of the eigenvalue near -1")
    ax.set_title("(b) chain6: the exchange mode per step")
    top = ax.secondary_xaxis("top", functions=(lambda q: q / kd, lambda e: e * kd))
    top.set_xlabel("adaptive: |e_{i+1}| = q / k_d [m], k_d = 50")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)


def panel_loss(ax):
    for q, color in ((2, "tab:blue"), (5, "tab:orange"), (20, "tab:red")):
        rates = [m.lossy_lyapunov(6, q, loss, steps=5000, seed=3) for loss in LOSSES]
        print("n = 6, q = %g: growth rate [1/s] at loss %s: %s" % (q, LOSSES, ", ".join("%.3f" % r for r in rates)))
        ax.plot([100 * loss for loss in LOSSES], rates, "o-", color=color, label="q = %g" % q)
    ax.axhline(0.0, color="gray", lw=0.8)
    ax.set_xscale("symlog", linthresh=1)
    ax.set_xlim(0, 60)
    ax.set_xlabel("random sample loss on every link [%]")
    ax.set_ylabel("growth rate of the linearised law [1/s]")
    ax.set_title("(c) loss breaks the exchange (n = 6)")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)


def panel_trajectory(ax, path):
    t, vx = [], []
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            if r["robot"] == "3":
                t.append(float(r["t"]))
                vx.append(float(r["vx"]))
    t, vx = np.array(t[-21:]), np.array(vx[-21:])
    flips = int(np.sum(vx[1:] * vx[:-1] < 0))
    print("chain6, q = 5: robot 3's v_x changes sign %d times in its last %d steps" % (flips, len(vx) - 1))
    ax.step(t, vx, "k-", where="post")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("robot 3 applied v_x [m/s]")
    ax.set_title("(d) chain6, q = 5, no impairment")
    ax.grid(True, alpha=0.3)


def main():
    if len(sys.argv) not in (2, 3):
        sys.exit("usage: plot_exchange_mode.py FIGURE_DIR [trajectory.csv]")
    panels = 4 if len(sys.argv) == 3 else 3
    fig, axes = plt.subplots(1, panels, figsize=(5 * panels, 4.6))
    panel_qstar(axes[0])
    panel_modulus(axes[1])
    panel_loss(axes[2])
    if panels == 4:
        panel_trajectory(axes[3], sys.argv[2])
    fig.tight_layout()
    os.makedirs(sys.argv[1], exist_ok=True)
    fig.savefig(os.path.join(sys.argv[1], "exchange_mode.png"), dpi=110)


if __name__ == "__main__":
    main()
