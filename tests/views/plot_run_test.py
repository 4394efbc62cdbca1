#!/usr/bin/python3
"""tools/plot_run.py's figures of a `cefc sim` run of scenarios/chain6.yaml (n = 6),
checked on the matplotlib figures it draws (Figure.savefig is wrapped to keep them):

- q: a line per robot 1..n-1, none for the tail (robot n has no follower);
- V: a log axis whose bottom is 1e-12 of V's largest value (above round-off), and no
  point drawn below it;
- routes: robot 0's reference drawn above every robot's path (a higher zorder);
- labels in math ($|e_i|$, $q_i$, $t$);
- with --as FINAL, the printed line (figures/plot.log) names FINAL, not the directory.

    plot_run_test.py CEFC SOURCE_DIR WORK_DIR
Exit 0 when all pass; 1 with the failures listed.
"""
import contextlib
import io
import os
import shutil
import subprocess
import sys

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def main(cefc, src, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out = os.path.join(work, "run")
    subprocess.run([cefc, "sim", os.path.join(src, "scenarios", "chain6.yaml"), "--out", out, "--no-figures",
                    "--quiet", "--set", "time.duration=20"], check=True, timeout=120)
    sys.path.insert(0, os.path.join(src, "tools"))
    import numpy as np
    import plot_run

    import matplotlib.figure

    kept = {}  # figure name -> [per axes: dict(xlabel, ylabel, yscale, ylim, lines)]
    savefig = matplotlib.figure.Figure.savefig

    def keep(fig, path, *args, **kwargs):
        savefig(fig, path, *args, **kwargs)  # drawn: labels and limits as saved
        kept[os.path.splitext(os.path.basename(str(path)))[0]] = [
            dict(xlabel=ax.get_xlabel(), ylabel=ax.get_ylabel(), yscale=ax.get_yscale(), ylim=ax.get_ylim(),
                 lines=[(l.get_label(), l.get_zorder(), np.asarray(l.get_ydata(), dtype=float))
                        for l in ax.get_lines()]) for ax in fig.axes]

    matplotlib.figure.Figure.savefig = keep
    printed = io.StringIO()
    with contextlib.redirect_stdout(printed):
        rc = plot_run.main(["plot_run.py", out, "--as", "/final/place"])
    check(rc == 0, f"plot_run.py exit 0 (got {rc})")
    run = plot_run.Run(out)
    n = run.n
    check(n == 6, f"chain6: n = {n}")

    none = [dict(xlabel="", ylabel="", yscale="", ylim=(0, 0), lines=[])]
    q, vfig, routes, errors = (kept.get(k, none)[0] for k in ("q", "V", "routes", "errors"))
    q_labels = [lab for lab, _, _ in q["lines"]]
    check(q_labels == [f"$q_{{{i}}}$" for i in range(1, n)], f"q: robots 1..{n - 1}, not the tail ({q_labels})")

    v = run.lyapunov()
    bottom = vfig["ylim"][0]
    check(vfig["yscale"] == "log", "V: a log axis")
    check(abs(bottom - 1e-12 * float(np.max(v))) <= 1e-9 * bottom,
          f"V: the axis starts at 1e-12 of max V ({bottom:.3g}, max V {float(np.max(v)):.3g})")
    drawn = np.concatenate([y for _, _, y in vfig["lines"]] or [np.zeros(1)])
    check(drawn.min() >= bottom, f"V: nothing drawn below the floor (min drawn {drawn.min():.3g})")

    z0 = [z for lab, z, _ in routes["lines"] if lab == "robot 0 (reference)"]
    zr = [z for lab, z, _ in routes["lines"] if lab.startswith("robot ") and lab != "robot 0 (reference)"]
    check(z0 and zr and min(z0) > max(zr), f"routes: the reference above the robots' paths (zorder {z0} > {set(zr)})")

    check(errors["ylabel"].startswith("$|e_i|$") and [lab for lab, _, _ in errors["lines"]][:2] == ["$|e_{1}|$", "$|e_{2}|$"]
          and "$q_i$" in q["ylabel"] and q["xlabel"].startswith("$t$"),
          f"math labels (errors: {errors['ylabel']!r}; q: {q['xlabel']!r}, {q['ylabel']!r})")
    line = printed.getvalue()
    check("/final/place/figures" in line and out not in line, f"the printed line names the final path ({line.strip()})")
    print(f"{len(failures)} failure(s)" if failures else "plot_run figures OK")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    sys.exit(main(*sys.argv[1:]))
