#!/usr/bin/python3
"""Figures of one cefc results directory.

    plot_run.py DIR [--as FINAL_DIR]

reads DIR/trajectory.csv (t,robot,x,y,theta,vx,vy,ex,ey,Ex,Ey,q,V; rows by step then
robot, robot 0 included) and DIR/summary.json, and writes DIR/figures/:

    routes.png  x-y path of every robot (robot 0, the reference, dashed and drawn on top),
                start (o) and end (s) markers, the desired formation at the end (x)
                built from the final positions
    errors.png  |e_i|(t) for every robot 1..n, the completion threshold and the
                formation completion time; linear and log scale
    d.png       followers' distance to their desired position |e_i|(t), i >= 2
    q.png       coupling ratio q_i(t) of robots 1..n-1 (the tail has no follower, no q)
    V.png       Lyapunov function of Theorem 2, V(t) = sum_i 0.5/(1+q_i) |E_i|^2, on a log
                axis floored at 1e-12 of its largest value (below is round-off)

--as FINAL_DIR: the directory the results will have once complete (cefc writes them in a
temporary one first); the messages name it.

Only the standard library, numpy and matplotlib (Agg backend). Exit 0 on success, 1 with
a one-line message on stderr otherwise.
"""
import json
import math
import os
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

HEADER = "t,robot,x,y,theta,vx,vy,ex,ey,Ex,Ey,q,V"
COLS = {name: i for i, name in enumerate(HEADER.split(","))}
MAX_LEGEND = 12
V_FLOOR = 1e-12  # of max V: the log axis stops above round-off


class Run:
    """One results directory: data[step, robot, column] and the summary."""

    def __init__(self, directory, label=None):
        self.dir = directory
        self.label = label or os.path.basename(os.path.normpath(directory))
        with open(os.path.join(directory, "summary.json")) as f:
            self.summary = json.load(f)
        self.scenario = self.summary.get("scenario", {})
        self.n = int(self.summary.get("n", len(self.scenario.get("robots", [])) - 1))
        self.data = load_trajectory(os.path.join(directory, "trajectory.csv"), self.n)

    @property
    def empty(self):
        return self.data.shape[0] == 0

    def col(self, name):
        return self.data[:, :, COLS[name]]

    @property
    def t(self):
        return self.data[:, 0, COLS["t"]]

    def e_norm(self):
        return np.hypot(self.col("ex"), self.col("ey"))

    def lyapunov(self):
        """V(t) = sum of the robots' own V_i terms (the V column, eq. 14)."""
        return np.sum(self.col("V")[:, 1:], axis=1)

    def offsets(self):
        """Link offsets of robots 0..n (eq. 6); robots 0 and 1 have none."""
        off = np.zeros((self.n + 1, 2))
        for j, link in enumerate(self.scenario.get("formation", [])[: max(self.n - 1, 0)]):
            off[j + 2] = (link["L"] * math.cos(link["psi"]), link["L"] * math.sin(link["psi"]))
        return off


def load_trajectory(path, n):
    with open(path) as f:
        header = f.readline().strip()
        if header != HEADER:
            raise ValueError(f"{path}: header is {header!r}, expected {HEADER!r}")
        text = f.read().strip()
    if not text:
        return np.zeros((0, n + 1, len(COLS)))
    flat = np.array(text.replace("\n", ",").split(","), dtype=np.float64)
    if flat.size % (len(COLS) * (n + 1)):
        raise ValueError(f"{path}: {flat.size // len(COLS)} rows is not a multiple of n + 1 = {n + 1}")
    data = flat.reshape(-1, n + 1, len(COLS))
    if not np.all(data[:, :, COLS["robot"]] == np.arange(n + 1)):
        raise ValueError(f"{path}: rows are not ordered by step then robot 0..{n}")
    return data


def robot_colors(n):
    cmap = plt.get_cmap("tab10" if n <= 10 else "viridis")
    return [cmap(i % 10) if n <= 10 else cmap(i / max(n - 1, 1)) for i in range(n + 1)]


def finish(fig, ax, path, legend=True):
    if legend:
        handles, _ = ax.get_legend_handles_labels()
        if 0 < len(handles) <= MAX_LEGEND + 2:
            ax.legend(fontsize="small")
    ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def title(run):
    sc = run.scenario
    law = sc.get("law", {})
    name = law.get("name", "?")
    gains = {"coupled": f"$q$ = {law.get('q')}", "adaptive": f"$k_d$ = {law.get('kd')}"}.get(name, "")
    gains = (gains + ", " if gains else "") + f"$k$ = {law.get('k')}"
    return f"{name} ({gains}), $n$ = {run.n}, {sc.get('reading', '?')} reading"


def plot_routes(run, path):
    fig, ax = plt.subplots(figsize=(7, 6))
    colors = robot_colors(run.n)
    x, y = run.col("x"), run.col("y")
    for i in range(run.n + 1):
        label = "robot 0 (reference)" if i == 0 else (f"robot {i}" if run.n <= MAX_LEGEND else None)
        # The reference on top: the leader's path lies on it once the leader has caught up.
        style = dict(ls="--", color="0.2", zorder=5) if i == 0 else dict(color=colors[i], zorder=2)
        ax.plot(x[:, i], y[:, i], lw=1.2, label=label, **style)
        ax.plot(x[0, i], y[0, i], "o", ms=5, color=style["color"], zorder=style["zorder"])
        ax.plot(x[-1, i], y[-1, i], "s", ms=5, color=style["color"], zorder=style["zorder"])
    # Desired formation at the end: p*_i = p_{i-1} + offset_i, from the final positions.
    off = run.offsets()
    pend = np.stack([x[-1], y[-1]], axis=1)
    desired = np.vstack([pend[:1], pend[:-1] + off[1:]])
    ax.plot(desired[1:, 0], desired[1:, 1], "kx", ms=8, label=r"desired $p_i^d$ at the end")
    ax.plot(pend[:, 0], pend[:, 1], "k-", lw=0.6, alpha=0.5)
    ax.set_xlabel(r"$x$ [m]")
    ax.set_ylabel(r"$y$ [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Routes: " + title(run), fontsize="medium")
    finish(fig, ax, path)


def mark_formation(ax, run):
    thr = run.scenario.get("metrics", {}).get("threshold")
    if thr:
        ax.axhline(thr, color="k", ls=":", lw=1, label=f"threshold {thr} m")
    tf = run.summary.get("formation_time_s")
    if tf is not None:
        ax.axvline(tf, color="r", ls="--", lw=1, label=f"formation at {tf:.2f} s")


def plot_errors(run, path):
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    colors = robot_colors(run.n)
    e = run.e_norm()
    for ax, log in zip(axes, (False, True)):
        for i in range(1, run.n + 1):
            label = rf"$|e_{{{i}}}|$" if run.n <= MAX_LEGEND else None
            ax.plot(run.t, e[:, i], color=colors[i], lw=1.2, label=label)
        mark_formation(ax, run)
        if log:
            ax.set_yscale("log")
            ax.set_xlabel(r"$t$ [s]")
        ax.set_ylabel(r"$|e_i|$ [m]")
    axes[0].set_title("Position errors: " + title(run), fontsize="medium")
    handles, _ = axes[0].get_legend_handles_labels()
    if 0 < len(handles) <= MAX_LEGEND + 2:
        axes[0].legend(fontsize="small")
    for ax in axes:
        ax.grid(True, alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def plot_d(run, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colors = robot_colors(run.n)
    e = run.e_norm()
    for i in range(2, run.n + 1):
        label = f"robot {i}" if run.n <= MAX_LEGEND else None
        ax.plot(run.t, e[:, i], color=colors[i], lw=1.2, label=label)
    if run.n < 2:
        ax.text(0.5, 0.5, "no followers (n = 1)", ha="center", transform=ax.transAxes)
    mark_formation(ax, run)
    ax.set_xlabel(r"$t$ [s]")
    ax.set_ylabel(r"distance to the desired position $|e_i|$ [m]")
    ax.set_title(r"Followers ($i \geq 2$): " + title(run), fontsize="medium")
    finish(fig, ax, path)


def plot_q(run, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    colors = robot_colors(run.n)
    q = run.col("q")
    for i in range(1, run.n):  # the tail (robot n) has no follower: no q
        label = rf"$q_{{{i}}}$" if run.n <= MAX_LEGEND else None
        ax.plot(run.t, q[:, i], color=colors[i], lw=1.2, label=label)
    if run.n < 2:
        ax.text(0.5, 0.5, "no coupling (n = 1: the leader is the tail)", ha="center", transform=ax.transAxes)
    ax.set_xlabel(r"$t$ [s]")
    ax.set_ylabel(r"coupling ratio $q_i$ [-]")
    ax.set_title("Coupling ratio: " + title(run), fontsize="medium")
    finish(fig, ax, path)


def log_floor(v):
    """The floor of a log axis for v: V_FLOOR of its largest value (values below it are
    round-off of a converged chain), or 1 when v has no positive value."""
    v = np.asarray(v, dtype=float)
    top = np.max(v) if v.size and np.isfinite(np.max(v)) else 0.0
    return top * V_FLOOR if top > 0 else 1.0


def plot_V(run, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    v = run.lyapunov()
    floor = log_floor(v)
    ax.semilogy(run.t, np.maximum(v, floor), lw=1.2, label=r"$V(t)$")
    ax.set_ylim(bottom=floor)
    ax.set_xlabel(r"$t$ [s]")
    ax.set_ylabel(r"$V$ [m$^2$] (floored at $10^{-12}\,V_{max}$)")
    ax.set_title(r"$V = \sum_i \frac{1}{2(1+q_i)}|E_i|^2$ (eq. 14): " + title(run), fontsize="medium")
    finish(fig, ax, path, legend=False)


def main(argv):
    args = argv[1:]
    shown = None
    if len(args) == 3 and args[1] == "--as":
        shown = args[2]
        args = args[:1]
    if len(args) != 1:
        print("usage: plot_run.py DIR [--as FINAL_DIR]", file=sys.stderr)
        return 2
    directory = args[0]
    shown = shown or directory
    try:
        run = Run(directory)
        out = os.path.join(directory, "figures")
        os.makedirs(out, exist_ok=True)
        if run.empty:
            print("plot_run.py: trajectory.csv has no rows (record.every = 0): no figures")
            return 0
        for name, fn in (("routes", plot_routes), ("errors", plot_errors), ("d", plot_d),
                         ("q", plot_q), ("V", plot_V)):
            fn(run, os.path.join(out, name + ".png"))
        print(f"plot_run.py: wrote {os.path.join(shown, 'figures')}/{{routes,errors,d,q,V}}.png")
        return 0
    except Exception as exc:  # one line for the caller's message
        print(f"plot_run.py: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
