// The static part of report.html: style, layout and the replay script. io/report_html.cpp
// fills in @TITLE@, @SUMMARY@ (table rows) and @DATA@ (the frames as JSON). Contract in
// io/report_html.hpp.
namespace cefc::io::html {

extern const char* const kPage;

const char* const kPage = R"PAGE(<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<title>@TITLE@</title>
<style>
body { font-family: sans-serif; margin: 16px; color: #222; background: #fafafa; }
h1 { font-size: 20px; margin: 0 0 10px 0; }
#layout { display: grid; grid-template-columns: 818px minmax(260px, 480px); gap: 16px; align-items: start; }
.panel { background: #fff; border: 1px solid #ddd; border-radius: 4px; padding: 8px; }
#summary td { padding: 2px 10px 2px 0; vertical-align: top; font-size: 14px; overflow-wrap: anywhere; }
#summary td:first-child { color: #555; white-space: nowrap; }
#controls { margin: 6px 0; font-size: 14px; display: flex; gap: 10px; align-items: center; }
#slider { width: 420px; }
svg text { font-size: 11px; fill: #444; }
.yes { color: #1a7f37; font-weight: bold; } .no { color: #c62828; font-weight: bold; }
</style>
</head>
<body>
<h1>@TITLE@</h1>
<div id="layout">
<div class="panel">
<svg id="scene" xmlns="http://www.w3.org/2000/svg" width="800" height="520" style="background:#fcfcfc"></svg>
<div id="controls">
<button id="play" type="button">Play</button>
<input id="slider" type="range" min="0" max="0" value="0" step="1">
<span id="time">t = 0 s</span>
<label>speed <select id="speed"></select></label>
</div>
<svg id="eplot" xmlns="http://www.w3.org/2000/svg" width="800" height="200"></svg>
<svg id="vplot" xmlns="http://www.w3.org/2000/svg" width="800" height="170"></svg>
</div>
<div class="panel"><table id="summary">@SUMMARY@</table></div>
</div>
<script id="data" type="application/json">@DATA@</script>
<script>
"use strict";
const D = JSON.parse(document.getElementById("data").textContent);
const NS = "http://www.w3.org/2000/svg", R = D.n + 1, F = D.t.length;
if (F === 0) document.getElementById("time").textContent = "no recorded step";
else replay();
function replay() {
const el = (tag, attrs, parent) => {
  const e = document.createElementNS(NS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
};
const color = i => i === 0 ? "#888" : i === 1 ? "#d8402f" : "hsl(" + (210 + 40 * ((i - 2) % 4)) + ",70%,45%)";
// The world -> pixel map (io/report_html.hpp).
const scene = document.getElementById("scene");
const [xmin, xmax, ymin, ymax] = D.bounds, W = D.W, H = D.H, M = D.margin;
const s = Math.min((W - 2 * M) / Math.max(xmax - xmin, 1), (H - 2 * M) / Math.max(ymax - ymin, 1));
const ox = W / 2 - s * (xmin + xmax) / 2, oy = H / 2 + s * (ymin + ymax) / 2;
scene.dataset.scale = s; scene.dataset.ox = ox; scene.dataset.oy = oy;
const px = x => ox + s * x, py = y => oy - s * y;
// Each robot's whole path, faint, under everything else.
for (let i = 1; i < R; ++i) {
  const pts = [];
  for (let f = 0; f < F; ++f) pts.push(px(at(D.x, f, i)).toFixed(1) + "," + py(at(D.y, f, i)).toFixed(1));
  el("polyline", {class: "trail", points: pts.join(" "), fill: "none", stroke: color(i), "stroke-opacity": 0.25, "stroke-width": 1}, scene);
}
el("polyline", {id: "reference", points: D.ref.map(p => px(p[0]) + "," + py(p[1])).join(" "),
                fill: "none", stroke: "#e0a800", "stroke-width": 2, "stroke-dasharray": "6 3"}, scene);
const links = [], desired = [], robots = [], heads = [], labels = [];
function at(a, f, i) { return a[f * R + i]; }
for (let i = 1; i < R; ++i) {
  links.push(el("line", {class: "link", stroke: "#999", "stroke-width": 1.5}, scene));
  desired.push(el("circle", {class: "desired", r: 4, fill: "none", stroke: "#2e9e4f", "stroke-width": 1.5}, scene));
}
for (let i = 0; i < R; ++i) {
  robots.push(el("circle", {id: "robot-" + i, r: i === 0 ? 5 : 7, fill: color(i), "fill-opacity": i === 0 ? 0.6 : 1}, scene));
  heads.push(el("line", {stroke: "#fff", "stroke-width": 2}, scene));
  if (R <= 21) labels.push(el("text", {}, scene));
}
function show(f) {
  for (let i = 0; i < R; ++i) {
    const x = px(at(D.x, f, i)), y = py(at(D.y, f, i)), th = at(D.th, f, i);
    robots[i].setAttribute("cx", x); robots[i].setAttribute("cy", y);
    heads[i].setAttribute("x1", x); heads[i].setAttribute("y1", y);
    heads[i].setAttribute("x2", x + 7 * Math.cos(th)); heads[i].setAttribute("y2", y - 7 * Math.sin(th));
    if (labels[i]) { labels[i].setAttribute("x", x + 8); labels[i].setAttribute("y", y - 8); labels[i].textContent = i; }
    if (i === 0) continue;
    const qx = at(D.x, f, i - 1), qy = at(D.y, f, i - 1);
    links[i - 1].setAttribute("x1", px(qx)); links[i - 1].setAttribute("y1", py(qy));
    links[i - 1].setAttribute("x2", x); links[i - 1].setAttribute("y2", y);
    desired[i - 1].setAttribute("cx", px(qx + D.offsets[i][0])); desired[i - 1].setAttribute("cy", py(qy + D.offsets[i][1]));
  }
  document.getElementById("time").textContent = "t = " + D.t[f].toFixed(2) + " s";
  document.getElementById("slider").value = f;
  document.body.dataset.frame = f;
  for (const c of cursors) { c.setAttribute("x1", c.xmap(D.t[f])); c.setAttribute("x2", c.xmap(D.t[f])); }
}
// The plots: lines over the frames' times, a cursor at the shown time.
const cursors = [];
function plot(svg, series, opt) {
  const w = +svg.getAttribute("width"), h = +svg.getAttribute("height"), l = 60, r = 10, t = 18, b = 28;
  const t0 = D.t[0], t1 = Math.max(D.t[F - 1], t0 + 1e-9);
  let lo = Infinity, hi = -Infinity;
  for (const sr of series) for (const v of sr.v) if (isFinite(v) && (!opt.log || v > 0)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (!isFinite(lo)) { lo = 0; hi = 1; }
  if (opt.log) { lo = Math.max(lo, hi * 1e-12); } else { lo = Math.min(lo, 0); }
  if (hi <= lo) hi = lo + (opt.log ? lo : 1);
  const f = v => opt.log ? Math.log10(Math.max(v, lo)) : v, flo = f(lo), fhi = f(hi);
  const X = v => l + (v - t0) / (t1 - t0) * (w - l - r), Y = v => h - b - (f(v) - flo) / (fhi - flo) * (h - t - b);
  el("rect", {x: l, y: t, width: w - l - r, height: h - t - b, fill: "#fff", stroke: "#ccc"}, svg);
  for (let k = 0; k <= 4; ++k) {
    const tv = t0 + k / 4 * (t1 - t0), yv = opt.log ? Math.pow(10, flo + k / 4 * (fhi - flo)) : lo + k / 4 * (hi - lo);
    el("text", {x: X(tv), y: h - 10, "text-anchor": "middle"}, svg).textContent = tv.toFixed(1);
    el("text", {x: l - 4, y: Y(yv) + 4, "text-anchor": "end"}, svg).textContent = opt.log ? yv.toExponential(0) : yv.toPrecision(3);
  }
  el("text", {x: l, y: 12}, svg).textContent = opt.title;
  el("text", {x: 4, y: h - 10}, svg).textContent = "t [s]";
  if (opt.hline !== undefined) el("line", {x1: l, x2: w - r, y1: Y(opt.hline), y2: Y(opt.hline), stroke: "#000", "stroke-dasharray": "2 3"}, svg);
  if (opt.vline !== null && opt.vline !== undefined) el("line", {x1: X(opt.vline), x2: X(opt.vline), y1: t, y2: h - b, stroke: "#c62828", "stroke-dasharray": "5 3"}, svg);
  for (const sr of series) {
    const pts = [];
    for (let k = 0; k < F; ++k) if (isFinite(sr.v[k])) pts.push(X(D.t[k]).toFixed(1) + "," + Y(sr.v[k]).toFixed(1));
    el("polyline", {points: pts.join(" "), fill: "none", stroke: sr.color, "stroke-width": 1.3}, svg);
  }
  const c = el("line", {y1: t, y2: h - b, stroke: "#555"}, svg);
  c.xmap = X;
  cursors.push(c);
}
const eSeries = [];
for (let i = 1; i < R; ++i) eSeries.push({v: D.t.map((_, f) => at(D.e, f, i)), color: color(i)});
plot(document.getElementById("eplot"), eSeries, {title: "|e_i|(t) [m], i = 1.." + D.n + "; dotted: threshold " + D.threshold +
     " m; dashed: formation time", hline: D.threshold, vline: D.formation_time});
plot(document.getElementById("vplot"), [{v: D.V, color: "#333"}], {title: "V(t) [m^2] (eq. 14), log axis floored at 1e-12 of its largest value", log: true});
// Play, pause, the slider, the speed.
const slider = document.getElementById("slider"), button = document.getElementById("play"), speed = document.getElementById("speed");
slider.max = F - 1;
const span = D.t[F - 1] - D.t[0];
for (const v of [0.5, 1, 2, 5, 10, 20, 50, 100]) {
  const o = document.createElement("option"); o.value = v; o.textContent = v + "x"; speed.appendChild(o);
}
speed.value = [0.5, 1, 2, 5, 10, 20, 50, 100].find(v => span / v <= 30) || 100;
let frame = 0, playing = false, simT = 0, last = 0;
function frameAt(tv) { let f = 0; while (f + 1 < F && D.t[f + 1] <= tv) ++f; return f; }
function tick(now) {
  if (!playing) return;
  simT += (now - last) / 1000 * +speed.value; last = now;
  frame = frameAt(D.t[0] + simT);
  show(frame);
  if (frame >= F - 1) { playing = false; button.textContent = "Play"; return; }
  requestAnimationFrame(tick);
}
button.addEventListener("click", () => {
  playing = !playing; button.textContent = playing ? "Pause" : "Play";
  if (playing) { if (frame >= F - 1) frame = 0; simT = D.t[frame] - D.t[0]; last = performance.now(); requestAnimationFrame(tick); }
});
slider.addEventListener("input", () => { frame = +slider.value; simT = D.t[frame] - D.t[0]; show(frame); });
const hash = location.hash;
if (hash === "#end") frame = F - 1;
else if (hash.startsWith("#t=")) frame = frameAt(parseFloat(hash.slice(3)));
show(frame);
}
</script>
</body>
</html>
)PAGE";

}  // namespace cefc::io::html
