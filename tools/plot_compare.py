#!/usr/bin/python3
"""Overlay several cefc runs, one line (colour) per run: the paper's Figs. 5-8 style.

    plot_compare.py OUT [LABEL=]RUN_DIR [[LABEL=]RUN_DIR ...]

(the directory is what follows the last '=', so labels such as "q=5" work)

Each RUN_DIR is a results directory (trajectory.csv, summary.json); LABEL defaults to
the directory's name. Writes to OUT/:

    routes.png  every run's paths (leader solid, followers thin), robot 0 dashed
    errors.png  leader error |e_1|(t) per run (top) and the largest follower error
                max_{i>=2} |e_i|(t) (bottom), log scale
    d.png       each follower's distance to its desired position, max_{i>=2} |e_i|, linear
    q.png       the leader's coupling ratio q_1(t) per run
    V.png       V(t) of Theorem 2 per run, log scale
    table.md    formation time, leader IAE, max leader error, converged, per run

Exit 0 on success, 1 with a one-line message on stderr otherwise.
"""
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import plot_run  # noqa: E402
from plot_run import plt, np  # noqa: E402


def colors(k):
    cmap = plt.get_cmap("tab10")
    return [cmap(i % 10) for i in range(k)]


def save(fig, axes, path):
    for ax in np.atleast_1d(axes):
        ax.grid(True, alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def follower_max(run):
    e = run.e_norm()
    return e[:, 2:].max(axis=1) if run.n >= 2 else np.zeros_like(run.t)


def compare_routes(runs, path):
    fig, ax = plt.subplots(figsize=(7, 6))
    for run, c in zip(runs, colors(len(runs))):
        x, y = run.col("x"), run.col("y")
        ax.plot(x[:, 1], y[:, 1], color=c, lw=1.4, label=run.label)
        for i in range(2, run.n + 1):
            ax.plot(x[:, i], y[:, i], color=c, lw=0.7, alpha=0.7)
    r0 = runs[0]
    ax.plot(r0.col("x")[:, 0], r0.col("y")[:, 0], "--", color="0.4", lw=1, label="robot 0")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.set_title("Routes (leader thick, followers thin)", fontsize="medium")
    save(fig, ax, path)


def compare_errors(runs, path):
    fig, axes = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    for run, c in zip(runs, colors(len(runs))):
        axes[0].semilogy(run.t, plot_run.positive_for_log(run.e_norm()[:, 1]), color=c, label=run.label)
        axes[1].semilogy(run.t, plot_run.positive_for_log(follower_max(run)), color=c, label=run.label)
    thr = runs[0].scenario.get("metrics", {}).get("threshold")
    for ax in axes:
        if thr:
            ax.axhline(thr, color="k", ls=":", lw=1)
    axes[0].set_ylabel("leader |e_1| [m]")
    axes[1].set_ylabel("max follower |e_i|, i >= 2 [m]")
    axes[1].set_xlabel("t [s]")
    axes[0].set_title("Position errors", fontsize="medium")
    save(fig, axes, path)


def compare_d(runs, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for run, c in zip(runs, colors(len(runs))):
        ax.plot(run.t, follower_max(run), color=c, label=run.label)
        tf = run.summary.get("formation_time_s")
        if tf is not None:
            ax.axvline(tf, color=c, ls="--", lw=0.8)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("max_{i>=2} |e_i| [m]")
    ax.set_title("Followers' distance to desired position (dashed: formation time)", fontsize="medium")
    save(fig, ax, path)


def compare_q(runs, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for run, c in zip(runs, colors(len(runs))):
        ax.plot(run.t, run.col("q")[:, 1], color=c, label=run.label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("q_1 [-]")
    ax.set_title("Leader's coupling ratio", fontsize="medium")
    save(fig, ax, path)


def compare_V(runs, path):
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for run, c in zip(runs, colors(len(runs))):
        ax.semilogy(run.t, plot_run.positive_for_log(run.lyapunov()), color=c, label=run.label)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("V [m^2]")
    ax.set_title("V(t), eq. (14)", fontsize="medium")
    save(fig, ax, path)


def fmt(v, unit=""):
    return "never" if v is None else f"{v:.4g}{unit}"


def table(runs, path):
    lines = ["| run | formation time | leader IAE [m s] | max leader error [m] | converged |",
             "|---|---|---|---|---|"]
    for run in runs:
        s = run.summary
        lines.append(f"| {run.label} | {fmt(s.get('formation_time_s'), ' s')} | {fmt(s.get('leader_iae'))} "
                     f"| {fmt(s.get('leader_max_error'))} | {'yes' if s.get('converged') else 'no'} |")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def main(argv):
    if len(argv) < 3:
        print("usage: plot_compare.py OUT [LABEL=]RUN_DIR ...", file=sys.stderr)
        return 2
    out = argv[1]
    try:
        runs = []
        for arg in argv[2:]:
            # The label may contain '=' ("q=5=runs/q5"); the directory is after the last.
            label, sep, directory = arg.rpartition("=")
            if not sep or os.path.isdir(arg):
                label, directory = None, arg
            run = plot_run.Run(directory, label)
            if run.empty:
                raise ValueError(f"{directory}: trajectory.csv has no rows")
            runs.append(run)
        os.makedirs(out, exist_ok=True)
        for name, fn in (("routes", compare_routes), ("errors", compare_errors), ("d", compare_d),
                         ("q", compare_q), ("V", compare_V)):
            fn(runs, os.path.join(out, name + ".png"))
        table(runs, os.path.join(out, "table.md"))
        print(f"plot_compare.py: wrote {out}/{{routes,errors,d,q,V}}.png and table.md")
        return 0
    except Exception as exc:
        print(f"plot_compare.py: {type(exc).__name__}: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main(sys.argv))
