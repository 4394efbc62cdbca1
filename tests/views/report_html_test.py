#!/usr/bin/python3
"""report.html of a `cefc sim` run, rendered by headless Chromium (Debian's chromium).

    report_html_test.py CEFC SCENARIO WORK_DIR

- the page fetches nothing: no src/href/url()/@import/fetch/XMLHttpRequest, no address
  but the SVG namespace name;
- screenshots at the start and at the end (#end) are pictures, not blank, and differ;
- the rendered DOM at the end: every robot's <circle> is at the pixel that the page's
  documented world -> pixel map (io/report_html.hpp) gives for the last rows of
  trajectory.csv, within a pixel, and that map is the one computed here from every row;
- the page shows the law and the formation time of summary.json;
- served by a static web server on 127.0.0.1, the page renders the same positions and
  the server sees no request but the page's own (and Chromium's favicon.ico).
Exit 0 when all pass; 1 with the failures listed.
"""
import csv
import functools
import http.server
import json
import os
import re
import shutil
import subprocess
import sys
import threading

import matplotlib.image as mpimg
import numpy as np

W, H, MARGIN = 800, 520, 30  # io/report_html.hpp
failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def chromium(work, url, *args):
    cmd = ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--hide-scrollbars",
           f"--user-data-dir={work}/chromium-profile", "--window-size=1300,1100",
           "--virtual-time-budget=3000", *args, url]
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, timeout=90)
    if p.returncode != 0:
        raise RuntimeError(f"chromium exit {p.returncode}: {' '.join(cmd)}")
    return p.stdout.decode("utf-8", "replace")


def circles(dom):
    """robot index -> (cx, cy) of the rendered circles."""
    out = {}
    for m in re.finditer(r"<circle\b[^>]*>", dom):
        tag = m.group(0)
        rid = re.search(r'id="robot-(\d+)"', tag)
        cx, cy = re.search(r'\bcx="([^"]+)"', tag), re.search(r'\bcy="([^"]+)"', tag)
        if rid and cx and cy:
            out[int(rid.group(1))] = (float(cx.group(1)), float(cy.group(1)))
    return out


def picture(path):
    """The image, its number of colours and the fraction of pixels away from the most
    common colour (the background)."""
    img = mpimg.imread(path)[:, :, :3]
    flat = (img * 255).astype(np.uint8).reshape(-1, 3)
    colors, counts = np.unique(flat, axis=0, return_counts=True)
    background = colors[np.argmax(counts)].astype(float) / 255
    drawn = np.any(np.abs(img - background) > 0.1, axis=2).mean()
    return img, len(colors), drawn


def main(cefc, scenario, work):
    shutil.rmtree(work, ignore_errors=True)
    os.makedirs(work)
    out = os.path.join(work, "run")
    subprocess.run([cefc, "sim", scenario, "--out", out, "--no-figures", "--quiet",
                    "--set", "time.duration=30"], check=True, timeout=120)
    page = os.path.join(out, "report.html")
    html = open(page, encoding="utf-8").read()
    leftover = html.replace("http://www.w3.org/2000/svg", "")
    for bad in ("src=", "href=", "url(", "@import", "fetch(", "XMLHttpRequest", "<link", "http:", "https:"):
        check(bad not in leftover, f"the page holds no {bad!r}")
    rows = list(csv.DictReader(open(os.path.join(out, "trajectory.csv"))))
    summary = json.load(open(os.path.join(out, "summary.json")))
    n = summary["n"]
    xs, ys = [float(r["x"]) for r in rows], [float(r["y"]) for r in rows]
    xmin, xmax, ymin, ymax = min(xs), max(xs), min(ys), max(ys)
    s = min((W - 2 * MARGIN) / max(xmax - xmin, 1), (H - 2 * MARGIN) / max(ymax - ymin, 1))
    ox, oy = W / 2 - s * (xmin + xmax) / 2, H / 2 + s * (ymin + ymax) / 2
    last = rows[-(n + 1):]

    start_png, end_png = os.path.join(work, "start.png"), os.path.join(work, "end.png")
    chromium(work, "file://" + page, f"--screenshot={start_png}")
    chromium(work, "file://" + page + "#end", f"--screenshot={end_png}")
    a, ca, ba = picture(start_png)
    b, cb, bb = picture(end_png)
    check(ca > 30 and ba > 0.01, f"start screenshot is a picture ({ca} colours, {100 * ba:.1f} % drawn)")
    check(cb > 30 and bb > 0.01, f"end screenshot is a picture ({cb} colours, {100 * bb:.1f} % drawn)")
    check(a.shape == b.shape and np.abs(a - b).max() > 0.2, "the end differs from the start (the chain moved)")

    def positions(dom, where):
        got = circles(dom)
        check(sorted(got) == list(range(n + 1)), f"{where}: a circle per robot 0..{n}")
        m = re.search(r'<svg id="scene"[^>]*>', dom)
        tag = m.group(0) if m else ""
        attr = {k: float(v) for k, v in re.findall(r'data-(scale|ox|oy)="([^"]+)"', tag)}
        check(abs(attr.get("scale", 0) - s) < 1e-9 * s and abs(attr.get("ox", 1e9) - ox) < 1e-6 and
              abs(attr.get("oy", 1e9) - oy) < 1e-6, f"{where}: the page's map is scale {s:.4f} px/m, "
              f"origin ({ox:.2f}, {oy:.2f}) px (got {attr})")
        worst = 0.0
        for r in last:
            i = int(r["robot"])
            want = (ox + s * float(r["x"]), oy - s * float(r["y"]))
            if i in got:
                worst = max(worst, abs(got[i][0] - want[0]), abs(got[i][1] - want[1]))
        check(worst <= 1.0, f"{where}: robots at the last rows of trajectory.csv within a pixel (worst {worst:.3g} px)")

    dom = chromium(work, "file://" + page + "#end", "--dump-dom")
    positions(dom, "file")
    law = summary["scenario"]["law"]["name"]
    check(f'<b id="law">{law}</b>' in dom, f"the page shows the law ({law})")
    ft = summary["formation_time_s"]
    want = f"{ft:.2f} s" if ft is not None else "never"
    check(f'<b id="formation-time">{want}</b>' in dom, f"the page shows the formation time ({want})")
    check('id="converged"' in dom and "play" in dom, "the page shows converged and the play button")

    requests = []

    class Handler(http.server.SimpleHTTPRequestHandler):
        def log_message(self, *args):
            requests.append(self.path)

    handler = functools.partial(Handler, directory=out)
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    try:
        port = server.server_address[1]
        positions(chromium(work, f"http://127.0.0.1:{port}/report.html#end", "--dump-dom"), "web server")
    finally:
        server.shutdown()
    fetched = [r for r in requests if r not in ("/report.html", "/report.html#end", "/favicon.ico")]
    check(requests and not fetched, f"served: the page fetched nothing but itself (requests {requests})")
    print(f"{len(failures)} failure(s)" if failures else "report.html OK")
    return 1 if failures else 0


if __name__ == "__main__":
    if len(sys.argv) != 4:
        raise SystemExit(__doc__)
    sys.exit(main(*sys.argv[1:]))
