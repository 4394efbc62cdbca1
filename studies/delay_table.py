#!/usr/bin/python3
"""The tables of docs/stability.md ("Long chains under delay") from the runs of
studies/delay.yaml:

  /usr/bin/python3 studies/delay_table.py results/delay/runs.csv

1. per chain length and network, over the 7 geometries x 2 reference profiles: how many
   runs of each law converge, meet_delay's formation times and its largest ratio to the
   baseline's formation time on the same geometry, profile and network;
2. meet_delay against the meet law without a network (the change of formation time);
3. every run beyond the closed-loop tests' geometry and profile (the paper's spacing and
   profile) at 20 ms and 50 ms +- 10 ms: converged, formation times, the ratio to the
   baseline, and the best ratio any law can reach (T_free / baseline, core/bounds.hpp);
4. per law, over those runs: how many are at most half the baseline's time, how many
   cannot be by any law (T_free above half the baseline's time), how many of those the
   bound leaves room in (T_free <= 0.47 of the baseline's) are, and law / T_free.
Also for studies/delay_random.yaml (no reference axis: its geometry cases carry their own
profile).
"""
import csv
import sys
from collections import defaultdict

NETS = ["", "delay 20ms", "delay 20ms 10ms", "delay 50ms 10ms", "delay 20ms loss 30%"]


def load(path):
    runs = {}
    with open(path, newline="") as f:
        for r in csv.DictReader(f):
            key = (r["chain"], r["geometry"], r.get("reference", ""), r["netem.delay"])
            runs.setdefault(key, {})[r["law"]] = r
    return runs


def ft(r):
    return float(r["formation_time_s"]) if r["formation_time_s"] else None


def conv(r):
    return r["converged"] == "1"


def ratio(runs_at, law="meet_delay"):
    md, b = runs_at.get(law), runs_at.get("baseline")
    if md is None or b is None or ft(md) is None or ft(b) is None or not conv(md):
        return None
    return ft(md) / ft(b)


def summary(runs):
    print("| n | network | converged: baseline / meet / meet_delay | meet_delay formation [s] | "
          "meet_delay / baseline, largest |")
    print("|---|---|---|---|---|")
    groups = defaultdict(list)
    for (chain, g, ref, net), laws in runs.items():
        groups[(chain, net)].append(laws)
    for chain in sorted({k[0] for k in groups}, key=lambda c: int(c[1:])):
        for net in NETS:
            cases = groups.get((chain, net), [])
            if not cases:
                continue
            count = {law: sum(1 for c in cases if law in c and conv(c[law])) for law in ("baseline", "meet", "meet_delay")}
            times = [ft(c["meet_delay"]) for c in cases if "meet_delay" in c and ft(c["meet_delay"])]
            ratios = [ratio(c) for c in cases]
            worst = "-" if any(r is None for r in ratios) else "%.2f" % max(ratios)
            span = "%.1f-%.1f" % (min(times), max(times)) if times else "never"
            print(f"| {chain[1:]} | {net or 'none'} | {count['baseline']} / {count['meet']} / "
                  f"{count['meet_delay']} of {len(cases)} | {span} | {worst} |")


def nominal(runs):
    print("| n | geometry | reference | meet [s] | meet_delay [s] | change |")
    print("|---|---|---|---|---|---|")
    for (chain, g, ref, net), laws in sorted(runs.items()):
        if net != "" or "meet" not in laws or "meet_delay" not in laws:
            continue
        a, b = ft(laws["meet"]), ft(laws["meet_delay"])
        change = "%+.1f %%" % (100 * (b - a) / a) if a and b else "-"
        print(f"| {chain[1:]} | {g} | {ref} | {a} | {b} | {change} |")


def beyond(runs):
    print("| n | geometry | reference | network | meet_delay [s] | baseline [s] | ratio | T_free / baseline | "
          "meet_delay / T_free | converged |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    within = total = 0
    for (chain, g, ref, net), laws in sorted(runs.items()):
        if not beyond_tests((chain, g, ref, net)):
            continue
        md, b = laws.get("meet_delay"), laws.get("baseline")
        if md is None or b is None:
            continue
        r = ratio(laws)
        free = float(md["bound_chain_free_s"])
        total += 1
        within += 1 if r is not None and r <= 0.5 else 0
        print(f"| {chain[1:]} | {g} | {ref} | {net} | {ft(md)} | {ft(b)} | "
              f"{'%.2f' % r if r else '-'} | {free / ft(b):.2f} | {ft(md) / free:.2f} | {'yes' if conv(md) else 'no'} |")
    print(f"\nmeet_delay at most half the baseline's formation time: {within} of {total} runs")


def beyond_tests(key):
    chain, g, ref, net = key
    return net in ("delay 20ms 10ms", "delay 50ms 10ms") and not (g == "paper" and ref == "paper")


def bound_room(runs, room=0.47):
    print("| law | runs | converged | at most half the baseline | impossible for any law (T_free > half) | "
          f"room (T_free <= {room} baseline): at most half | law / T_free |")
    print("|---|---|---|---|---|---|---|")
    laws = sorted({law for at in runs.values() for law in at} - {"baseline"})
    for law in laws:
        rows = [(at[law], at["baseline"], ratio(at, law)) for key, at in sorted(runs.items())
                if beyond_tests(key) and law in at and "baseline" in at and ft(at["baseline"])]
        if not rows:
            continue
        free = [float(r["bound_chain_free_s"]) / ft(b) for r, b, _ in rows]
        half = sum(1 for _, _, q in rows if q is not None and q <= 0.5)
        roomy = [q for (_, _, q), f in zip(rows, free) if f <= room]
        to_free = [ft(r) / float(r["bound_chain_free_s"]) for r, _, _ in rows if ft(r) and conv(r)]
        span = "%.2f-%.2f" % (min(to_free), max(to_free)) if to_free else "-"
        print(f"| {law} | {len(rows)} | {sum(1 for r, _, _ in rows if conv(r))} | {half} | "
              f"{sum(1 for f in free if f > 0.5)} | {sum(1 for q in roomy if q is not None and q <= 0.5)} of "
              f"{len(roomy)} | {span} |")


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: delay_table.py runs.csv")
    runs = load(sys.argv[1])
    summary(runs)
    print()
    nominal(runs)
    print()
    beyond(runs)
    print()
    bound_room(runs)


if __name__ == "__main__":
    main()
