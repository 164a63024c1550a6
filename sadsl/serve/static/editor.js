// The editor's layers: highlighted text, line numbers and the diagnostics' squiggles.
// Diagnostics are sadsl's (Diagnostic.to_dict): 1-based line and column, end exclusive.
"use strict";

export const SA_WORDS = new Set(["accepting", "automaton", "else", "false", "formula", "from", "initial",
  "int", "locations", "on", "real", "region", "spec", "true", "var", "with"]);

export function escapeHTML(text) {
  return text.replace(/&/g, "&amp;").replace(/</g, "&lt;").replace(/>/g, "&gt;");
}

export function highlightSA(line) {
  const out = [];
  const re = /(#.*$)|("(?:[^"\\]|\\.)*")|(\b\d+(?:\.\d+)?\b)|([A-Za-z_][A-Za-z0-9_]*)|(->|<=|>=|==|!=|[&|!<>=+\-*\/\[\],:{}()])/g;
  let last = 0, m;
  while ((m = re.exec(line)) !== null) {
    out.push(escapeHTML(line.slice(last, m.index)));
    const t = escapeHTML(m[0]);
    if (m[1]) out.push(`<span class="com">${t}</span>`);
    else if (m[2]) out.push(`<span class="str">${t}</span>`);
    else if (m[3]) out.push(`<span class="num">${t}</span>`);
    else if (m[4]) out.push(SA_WORDS.has(m[0]) ? `<span class="kw">${t}</span>` : t);
    else out.push(`<span class="op">${t}</span>`);
    last = re.lastIndex;
  }
  out.push(escapeHTML(line.slice(last)));
  return out.join("");
}

export function highlightTOML(line) {
  const sec = /^(\s*)(\[\[?[^\]]*\]\]?)(.*)$/.exec(line);
  if (sec) return escapeHTML(sec[1]) + `<span class="sec">${escapeHTML(sec[2])}</span>` + highlightTOMLRest(sec[3]);
  return highlightTOMLRest(line);
}

function highlightTOMLRest(line) {
  const out = [];
  const re = /(#.*$)|("(?:[^"\\]|\\.)*"|'[^']*')|(\b\d[\d_]*(?:\.\d+)?(?:e[+-]?\d+)?\b)|(\btrue\b|\bfalse\b)|([A-Za-z_][A-Za-z0-9_.-]*)(?=\s*=)/g;
  let last = 0, m;
  while ((m = re.exec(line)) !== null) {
    out.push(escapeHTML(line.slice(last, m.index)));
    const t = escapeHTML(m[0]);
    const cls = m[1] ? "com" : m[2] ? "str" : m[3] ? "num" : m[4] ? "kw" : "op";
    out.push(`<span class="${cls}">${t}</span>`);
    last = re.lastIndex;
  }
  out.push(escapeHTML(line.slice(last)));
  return out.join("");
}

/** The line-number gutter: a line with an error in red, with a warning in amber. */
export function gutterHTML(lines, diags) {
  const bad = new Map();
  for (const d of diags) {
    const worst = bad.get(d.line);
    if (worst !== "error") bad.set(d.line, d.severity);
  }
  return lines.map((_, i) => {
    const s = bad.get(i + 1);
    const cls = s === "error" ? "bad" : s ? "warn" : "";
    return `<span class="${cls}" data-line="${i + 1}">${i + 1}</span>`;
  }).join("\n") + "\n";
}

/** The squiggle layer: the text, invisible, with the spans of the diagnostics marked. */
export function marksHTML(lines, diags) {
  const out = lines.map((line, i) => {
    const n = i + 1;
    const here = diags.filter((d) => d.line <= n && (d.end_line || d.line) >= n);
    if (!here.length) return escapeHTML(line);
    // one squiggle per line: from the first start to the last end on this line
    let from = line.length, to = 0, sev = "warning";
    for (const d of here) {
      const a = d.line === n ? d.column - 1 : 0;
      const b = (d.end_line || d.line) === n ? Math.max(d.end_column - 1, a + 1) : line.length;
      from = Math.min(from, a); to = Math.max(to, b);
      if (d.severity === "error") sev = "error";
    }
    from = Math.max(0, Math.min(from, line.length));
    const inner = line.slice(from, to);
    const empty = inner.length === 0 ? " empty" : "";
    return escapeHTML(line.slice(0, from)) +
      `<span class="squiggle ${sev}${empty}" data-line="${n}" data-column="${from + 1}">${escapeHTML(inner)}</span>` +
      escapeHTML(line.slice(to));
  });
  return out.join("\n") + "\n";
}
