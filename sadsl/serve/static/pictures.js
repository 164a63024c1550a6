// The pictures drawn in the page: Phi heatmaps and tables, the learning-curve plot.
"use strict";

import { escapeHTML } from "./editor.js";

const SVGNS = "http://www.w3.org/2000/svg";
export function el(name, attrs, text) {
  const node = document.createElementNS(SVGNS, name);
  for (const [k, v] of Object.entries(attrs || {})) node.setAttribute(k, String(v));
  if (text !== undefined) node.textContent = text;
  return node;
}

// viridis, sampled at 6 stops
const STOPS = [[68, 1, 84], [65, 68, 135], [42, 120, 142], [34, 168, 132], [122, 209, 81], [253, 231, 37]];
function colour(t) {
  const x = Math.max(0, Math.min(1, t)) * (STOPS.length - 1);
  const i = Math.min(Math.floor(x), STOPS.length - 2), f = x - i;
  const c = STOPS[i].map((a, k) => Math.round(a + (STOPS[i + 1][k] - a) * f));
  return `rgb(${c[0]},${c[1]},${c[2]})`;
}

export function heatmap(r) {
  const rows = r.values.length, cols = r.values[0].length;
  const cell = Math.max(4, Math.min(24, Math.floor(300 / Math.max(rows, cols))));
  const pad = 34, w = pad + cols * cell + 70, h = pad + rows * cell + 10;
  const svg = el("svg", { viewBox: `0 0 ${w} ${h}`, width: w, height: h, class: "heatmap" });
  const finite = r.values.flat().filter((v) => typeof v === "number");
  const lo = Math.min(...finite), hi = Math.max(...finite);
  const walls = new Set(r.walls.map(([a, b]) => `${a},${b}`));
  for (let i = 0; i < rows; i++) {
    for (let j = 0; j < cols; j++) {
      const v = r.values[i][j];
      const wall = walls.has(`${i},${j}`);
      // row variable down the page, column variable across (the heatmaps of sadsl viz --potential)
      const rect = el("rect", { x: pad + j * cell, y: pad + i * cell, width: cell, height: cell,
        fill: wall ? "#4a5568" : typeof v === "number" ? colour(hi > lo ? (v - lo) / (hi - lo) : 0) : "#edf2f7",
        class: wall ? "cell wall" : "cell" });
      rect.appendChild(el("title", {}, `${r.row.name} = ${r.row.lo + i}, ${r.col.name} = ${r.col.lo + j}: ` +
        (wall ? "wall" : `Φ = ${typeof v === "number" ? v : v === null ? "∞" : v}`)));
      svg.appendChild(rect);
    }
  }
  if (r.start) {
    svg.appendChild(el("circle", { cx: pad + (r.start[1] + 0.5) * cell, cy: pad + (r.start[0] + 0.5) * cell,
      r: cell * 0.3, fill: "none", stroke: "#fff", "stroke-width": 2, class: "start" }));
  }
  svg.appendChild(el("text", { x: pad, y: 12 }, `${r.col.name} → (${r.col.lo}..${r.col.hi})` + (r.caption ? `   ${r.caption}` : "")));
  svg.appendChild(el("text", { x: 4, y: pad + 10 }, `${r.row.name} ↓`));
  const lx = pad + cols * cell + 12;
  for (let k = 0; k < 20; k++) {
    svg.appendChild(el("rect", { x: lx, y: pad + (19 - k) * (rows * cell / 20), width: 12,
      height: rows * cell / 20 + 0.5, fill: colour(k / 19) }));
  }
  svg.appendChild(el("text", { x: lx + 16, y: pad + 8 }, String(hi)));
  svg.appendChild(el("text", { x: lx + 16, y: pad + rows * cell }, String(lo)));
  return svg;
}

export function phiTable(r) {
  const head = r.columns.map((c) => `<th>${escapeHTML(c)}</th>`).join("");
  const body = r.rows.map((row) => `<tr>${row.map((v) => `<td>${v === null ? "∞" : v}</td>`).join("")}</tr>`).join("");
  return `<table><tr>${head}</tr>${body}</table>` + (r.truncated ? "<p>(the first rows)</p>" : "");
}

/** The exact acceptance curve (points [episode, p]) on 0..total, with p* dashed. */
export function plotSVG(svg, total, pStar, points) {
  const W = 480, H = 220, L = 40, R = 10, T = 10, B = 28;
  const x = (e) => L + (W - L - R) * e / total, y = (p) => T + (H - T - B) * (1 - p);
  svg.replaceChildren();
  for (const p of [0, 0.25, 0.5, 0.75, 1]) {
    svg.appendChild(el("line", { x1: L, x2: W - R, y1: y(p), y2: y(p), class: "grid" }));
    svg.appendChild(el("text", { x: 4, y: y(p) + 3 }, p.toFixed(2)));
  }
  svg.appendChild(el("line", { x1: L, x2: L, y1: T, y2: H - B, class: "axis" }));
  svg.appendChild(el("line", { x1: L, x2: W - R, y1: H - B, y2: H - B, class: "axis" }));
  svg.appendChild(el("text", { x: W - R - 150, y: H - 8 }, `episodes (0..${total})`));
  if (pStar !== null) {
    svg.appendChild(el("line", { x1: L, x2: W - R, y1: y(pStar), y2: y(pStar), class: "pstar" }));
  }
  if (points.length) {
    const pts = points.map(([e, p]) => `${x(e).toFixed(1)},${y(p).toFixed(1)}`).join(" ");
    svg.appendChild(el("polyline", { points: pts, class: "curve" }));
  }
  svg.dataset.points = String(points.length);
}

