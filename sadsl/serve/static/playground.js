// sadsl playground: the editor, the diagnostics, the automaton, Phi, training, downloads.
// Plain JavaScript, no libraries; every request goes to the server that served the page.
"use strict";

import { escapeHTML, gutterHTML, highlightSA, highlightTOML, marksHTML } from "./editor.js";
import { heatmap, phiTable, plotSVG } from "./pictures.js";

const $ = (id) => document.getElementById(id);
const STORE = "sadsl-playground/1";
const DEBOUNCE_MS = 80;

const state = {
  specKey: null, spec: "", taskKey: null, task: null, tab: "spec",
  diags: { spec: [], task: [] }, typedAt: 0, checkAbort: null, viewAbort: null,
  trainAbort: null, location: null, latencies: [], pStar: null, points: [], total: 0,
};
window.sadslPlayground = state; // for the browser tests: latencies, points

// -- requests ----------------------------------------------------------------------------

async function post(path, body, signal) {
  const response = await fetch(path, {
    method: "POST", headers: { "Content-Type": "application/json" },
    body: JSON.stringify(body), signal,
  });
  return response;
}

async function postJSON(path, body, signal) {
  const response = await post(path, body, signal);
  return response.json();
}

function payload() {
  const out = { spec: state.spec, spec_name: state.specKey || "<playground>" };
  if (state.task !== null) { out.task = state.task; out.task_key = state.taskKey; }
  return out;
}

// -- persistence -------------------------------------------------------------------------

function save() {
  const keep = { specKey: state.specKey, spec: state.spec, taskKey: state.taskKey,
    task: state.task, tab: state.tab };
  try { localStorage.setItem(STORE, JSON.stringify(keep)); } catch (e) { /* full or off */ }
}

function restore() {
  try {
    const kept = JSON.parse(localStorage.getItem(STORE) || "null");
    if (kept && typeof kept.spec === "string") { Object.assign(state, kept); return true; }
  } catch (e) { /* ignore a damaged entry */ }
  return false;
}

// -- the editor --------------------------------------------------------------------------

function currentText() { return state.tab === "task" ? (state.task || "") : state.spec; }

function renderEditor() {
  const text = currentText();
  const lines = text.split("\n");
  const highlight = state.tab === "task" ? highlightTOML : highlightSA;
  $("hl").innerHTML = lines.map(highlight).join("\n") + "\n";
  renderMarks(lines);
  syncScroll();
}

function renderMarks(lines) {
  const diags = state.diags[state.tab].filter((d) => d.line);
  $("gutter").innerHTML = gutterHTML(lines, diags);
  $("marks").innerHTML = marksHTML(lines, diags);
}

function syncScroll() {
  const ta = $("text");
  for (const id of ["hl", "marks"]) {
    $(id).style.transform = `translate(${-ta.scrollLeft}px, ${-ta.scrollTop}px)`;
  }
  $("gutter").scrollTop = ta.scrollTop;
}

function showTab(tab) {
  state.tab = tab;
  $("tab-spec").classList.toggle("active", tab === "spec");
  $("tab-task").classList.toggle("active", tab === "task");
  $("tab-task").hidden = state.task === null;
  $("text").value = currentText();
  $("text").setAttribute("aria-label", tab === "task" ? "task text" : "spec text");
  renderEditor();
  renderDiagnostics();
}

function onInput() {
  const value = $("text").value;
  if (state.tab === "task") state.task = value; else state.spec = value;
  state.typedAt = performance.now();
  renderEditor();
  save();
  clearTimeout(onInput.timer);
  onInput.timer = setTimeout(check, DEBOUNCE_MS);
}

// -- diagnostics -------------------------------------------------------------------------

function diagHTML(d, file) {
  const where = d.line ? `${file}:${d.line}:${d.column}: ` : "";
  const notes = (d.notes || []).map((n) => `<div class="note">note: ${escapeHTML(n)}</div>`).join("");
  const hint = d.hint ? `<div class="hint">hint: ${escapeHTML(d.hint)}</div>` : "";
  return `<div class="diag ${d.severity}" data-code="${d.code}" data-line="${d.line || ""}">` +
    `<span class="where">${escapeHTML(where)}</span>${d.severity}: ` +
    `<span class="msg">${escapeHTML(d.message)}</span> [${d.code}]${notes}${hint}</div>`;
}

function renderDiagnostics() {
  const all = [...state.diags.spec.map((d) => [d, "spec"]), ...state.diags.task.map((d) => [d, "task"])];
  const box = $("diagnostics");
  if (!all.length) { box.innerHTML = `<div class="diag ok">no problems</div>`; return; }
  box.innerHTML = all.map(([d, tab]) =>
    diagHTML(d, tab === "task" ? state.taskKey : (state.specKey || "<playground>"))).join("");
  box.querySelectorAll(".diag").forEach((el, i) => {
    el.addEventListener("click", () => jumpTo(all[i][1], all[i][0]));
  });
}

function jumpTo(tab, d) {
  if (!d.line) return;
  if (tab !== state.tab) showTab(tab);
  const lines = currentText().split("\n");
  let offset = 0;
  for (let i = 0; i < d.line - 1 && i < lines.length; i++) offset += lines[i].length + 1;
  const ta = $("text");
  ta.focus();
  ta.setSelectionRange(offset + d.column - 1, offset + d.column - 1);
}

function setStatus(text) { $("status").textContent = text; }

async function check() {
  if (state.checkAbort) state.checkAbort.abort();
  const abort = new AbortController();
  state.checkAbort = abort;
  const typedAt = state.typedAt;
  let result;
  try { result = await postJSON("/api/check", payload(), abort.signal); }
  catch (e) { if (e.name !== "AbortError") setStatus("the server does not answer"); return; }
  if (abort.signal.aborted) return;
  const taskDiags = result.task_diagnostics || [];
  const spanless = (result.diagnostics || []).filter((d) => /^P/.test(d.code));
  state.diags.spec = (result.diagnostics || []);
  state.diags.task = taskDiags;
  renderMarks(currentText().split("\n"));
  renderDiagnostics();
  if (typedAt) {
    const ms = Math.round(performance.now() - typedAt);
    state.latencies.push(ms);
    setStatus(`diagnostics ${ms} ms after the last keystroke`);
  }
  $("automaton").classList.toggle("stale", !result.ok);
  if (result.ok && !spanless.length) view();
}

// -- the automaton and Phi ---------------------------------------------------------------

async function view() {
  if (state.viewAbort) state.viewAbort.abort();
  const abort = new AbortController();
  state.viewAbort = abort;
  let result;
  try { result = await postJSON("/api/view", payload(), abort.signal); }
  catch (e) { return; }
  if (abort.signal.aborted) return;
  if (!result.ok) { state.diags.spec = result.diagnostics || []; renderDiagnostics(); return; }
  const doc = new DOMParser().parseFromString(result.svg, "image/svg+xml");
  const svg = document.importNode(doc.documentElement, true);
  svg.querySelectorAll("script, foreignObject").forEach((n) => n.remove());
  const box = $("automaton");
  box.replaceChildren(svg);
  box.classList.remove("stale");
  box.dataset.locations = String(result.locations.length);
  // sadsl's DOT names location q's node "n<q>" (sadsl/render/dot.py)
  svg.querySelectorAll("g.node").forEach((g) => {
    const m = /^n(\d+)$/.exec(((g.querySelector("title") || {}).textContent || "").trim());
    const name = m ? result.locations[Number(m[1])] : undefined;
    if (name === undefined) return;
    g.dataset.location = name;
    g.addEventListener("click", () => showPhi(name));
  });
  if (state.location && result.locations.includes(state.location)) showPhi(state.location);
  renderTask(result.task);
}

async function showPhi(name) {
  state.location = name;
  document.querySelectorAll("#automaton g.node").forEach((g) =>
    g.classList.toggle("selected", g.dataset.location === name));
  const result = await postJSON("/api/phi", { ...payload(), location: name });
  const box = $("phi");
  if (!result.ok) { box.innerHTML = (result.diagnostics || []).map((d) => diagHTML(d, "")).join(""); return; }
  $("phi-title").textContent = `at location ${name} (η = ${result.eta === null ? "∞" : result.eta})`;
  box.dataset.location = name;
  if (result.kind === "grid") box.replaceChildren(heatmap(result));
  else if (result.kind === "table") box.innerHTML = phiTable(result);
  else box.innerHTML = `<p>${escapeHTML(result.message)}</p>`;
}

// -- the task: p* and training -----------------------------------------------------------

function renderTask(task) {
  $("task-panel").hidden = !task;
  if (!task) return;
  $("task-title").textContent = `${task.name}, horizon ${task.horizon}, ${task.product_states} product states`;
  state.pStar = task.p_star;
  $("pstar").textContent = `p* = ${task.p_star.toFixed(6)} (exact solver, ${task.solve_ms} ms)`;
  fill($("method"), task.methods);
  fill($("configuration"), task.configurations);
  if (!$("episodes").dataset.touched) $("episodes").value = task.episodes;
  drawPlot();
}

function fill(select, values) {
  const keep = select.value;
  select.replaceChildren(...values.map((v) => { const o = document.createElement("option"); o.textContent = v; return o; }));
  if (values.includes(keep)) select.value = keep;
}

function drawPlot() {
  const total = state.total || Number($("episodes").value) || 1;
  plotSVG($("plot"), total, state.pStar, state.points);
}

async function train() {
  const body = { ...payload(), method: $("method").value, configuration: $("configuration").value,
    episodes: Number($("episodes").value), seed: Number($("seed").value), engine: $("engine").value };
  state.points = []; state.total = body.episodes; drawPlot();
  const abort = new AbortController();
  state.trainAbort = abort;
  $("train").disabled = true; $("stop").disabled = false;
  $("train-status").textContent = "training…";
  try {
    const response = await post("/api/train", body, abort.signal);
    if (!(response.headers.get("Content-Type") || "").startsWith("text/event-stream")) {
      const r = await response.json();
      $("train-status").innerHTML = (r.diagnostics || []).map((d) => diagHTML(d, "")).join("");
      return;
    }
    const reader = response.body.getReader();
    const decoder = new TextDecoder();
    let buffer = "";
    for (;;) {
      const { value, done } = await reader.read();
      if (done) break;
      buffer += decoder.decode(value, { stream: true });
      let cut;
      while ((cut = buffer.indexOf("\n\n")) >= 0) {
        onEvent(buffer.slice(0, cut));
        buffer = buffer.slice(cut + 2);
      }
    }
  } catch (e) {
    $("train-status").textContent = e.name === "AbortError" ? `stopped after ${lastEpisode()} episodes` : "the server does not answer";
  } finally {
    $("train").disabled = false; $("stop").disabled = true; state.trainAbort = null;
  }
}

function lastEpisode() { return state.points.length ? state.points[state.points.length - 1][0] : 0; }

function onEvent(block) {
  let name = "message", data = "";
  for (const line of block.split("\n")) {
    if (line.startsWith("event: ")) name = line.slice(7);
    else if (line.startsWith("data: ")) data += line.slice(6);
  }
  if (!data) return;
  const d = JSON.parse(data);
  if (name === "points") {
    state.points.push(...d.points); state.total = d.total; drawPlot();
    $("train-status").textContent = `episode ${lastEpisode()} of ${d.total}: exact acceptance ${state.points[state.points.length - 1][1].toFixed(4)}`;
  } else if (name === "result") {
    if (d.ok) {
      const s = d.summary;
      $("train-status").textContent = `${s.task} / ${s.method} / seed ${s.seed}: final exact acceptance ` +
        `${Number(s.final_exact_acceptance).toFixed(4)} (p* = ${Number(d.p_star).toFixed(6)}), ` +
        `${s.steps} steps in ${Number(s.train_seconds).toFixed(2)} s`;
    } else {
      $("train-status").innerHTML = (d.diagnostics || []).map((x) => diagHTML(x, "")).join("");
    }
  }
}

// -- files, fmt, downloads ---------------------------------------------------------------

async function loadFiles() {
  const r = await (await fetch("/api/files")).json();
  const select = $("files");
  select.replaceChildren(...r.files.map((f) => {
    const o = document.createElement("option"); o.value = f.key; o.textContent = f.key; return o;
  }));
  return r.files;
}

async function openFile(key) {
  const r = await postJSON("/api/file", { key });
  if (!r.ok) { state.diags.spec = r.diagnostics; renderDiagnostics(); return; }
  if (r.kind === "task") {
    state.taskKey = r.key; state.task = r.text;
    if (r.spec) { state.specKey = r.spec.key; state.spec = r.spec.text; }
  } else {
    state.specKey = r.key; state.spec = r.text; state.taskKey = null; state.task = null;
  }
  state.location = null; state.points = []; state.diags = { spec: [], task: [] };
  $("phi").replaceChildren(); $("phi-title").textContent = "(click a location)";
  $("files").value = key;
  save();
  showTab("spec");
  state.typedAt = 0;
  check();
}

async function formatSpec() {
  const r = await postJSON("/api/fmt", payload());
  if (!r.ok) { state.diags.spec = r.diagnostics; renderDiagnostics(); renderEditor(); return; }
  state.spec = r.text;
  save();
  showTab("spec");
  check();
}

async function download(format) {
  let blob, name;
  if (format === "task") {
    if (state.task === null) return;
    blob = new Blob([state.task], { type: "application/toml" });
    name = (state.taskKey || "task.toml").split("/").pop();
  } else {
    const response = await post("/api/export", { ...payload(), format });
    if ((response.headers.get("Content-Type") || "").startsWith("application/json")) {
      const r = await response.json();
      state.diags.spec = r.diagnostics || []; renderDiagnostics(); return;
    }
    blob = await response.blob();
    name = response.headers.get("X-Filename") || `spec.${format}`;
  }
  const a = document.createElement("a");
  a.href = URL.createObjectURL(blob); a.download = name;
  document.body.appendChild(a); a.click(); a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 10000);
}

// -- start -------------------------------------------------------------------------------

async function start() {
  const ta = $("text");
  ta.addEventListener("input", onInput);
  ta.addEventListener("scroll", syncScroll);
  ta.addEventListener("keydown", (e) => {
    if (e.key === "Tab") { e.preventDefault(); document.execCommand("insertText", false, "  "); }
  });
  document.querySelectorAll(".tab").forEach((b) => b.addEventListener("click", () => showTab(b.dataset.tab)));
  $("files").addEventListener("change", () => openFile($("files").value));
  $("fmt").addEventListener("click", formatSpec);
  document.querySelectorAll(".export").forEach((b) => b.addEventListener("click", () => download(b.dataset.format)));
  $("train").addEventListener("click", train);
  $("stop").addEventListener("click", () => state.trainAbort && state.trainAbort.abort());
  $("episodes").addEventListener("input", () => { $("episodes").dataset.touched = "1"; });
  const files = await loadFiles();
  if (restore()) {
    if (state.specKey) $("files").value = state.taskKey || state.specKey;
    showTab(state.tab === "task" && state.task !== null ? "task" : "spec");
    check();
  } else if (files.length) {
    openFile(files[0].key);
  }
}

start();
