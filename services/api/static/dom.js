// Small DOM and formatting helpers. Every value reaches the page through
// textContent (el, setText), never as HTML, so whatever a study's name, a
// design or a failure reason holds is shown as text.

export function el(tag, text, cls) {
  const node = document.createElement(tag);
  if (text !== undefined && text !== null) node.textContent = String(text);
  if (cls) node.className = cls;
  return node;
}

export function setText(id, text) {
  const node = typeof id === "string" ? document.getElementById(id) : id;
  const value = text === undefined || text === null ? "" : String(text);
  if (node.textContent !== value) node.textContent = value;
}

// Answers asked for by index.html before the modules ran, by URL; each taken once.
const early = window.rotoroptEarly || new Map();

// The answers asked for early and not taken are dropped (a later read asks again).
export function forgetEarly() {
  early.clear();
}

export async function getJSON(url) {
  const asked = early.get(url);
  early.delete(url);
  const response = await (asked || fetch(url, {headers: {Accept: "application/json"}}));
  if (!response.ok) throw new Error(url + ": HTTP " + response.status);
  return response.json();
}

export function isNumber(x) {
  return typeof x === "number" && Number.isFinite(x);
}

// Four significant digits; exponent notation for very small or large values.
export function fmt(x) {
  if (x === null || x === undefined) return "–";
  if (typeof x !== "number") return String(x);
  if (!Number.isFinite(x)) return String(x);
  const a = Math.abs(x);
  if (a !== 0 && (a >= 1e5 || a < 1e-2)) return x.toExponential(3);
  return x.toPrecision(4).replace(/\.?0+$/, "") || "0";
}

export function fixed(x, digits) {
  return isNumber(x) ? x.toFixed(digits) : "–";
}

// A reduction in percent (positive: better than the reference), signed.
export function pct(x) {
  if (!isNumber(x)) return "–";
  return (x >= 0 ? "+" : "") + x.toFixed(2) + " %";
}

// Keyed rows of a table body, reused while their content is unchanged: a
// refresh that changes nothing touches nothing, and one that changes a row
// replaces only that row (no flicker, no growing node count).
export function syncRows(tbody, items, key, cells, onRow) {
  const old = new Map();
  for (const tr of tbody.children) old.set(tr.dataset.key, tr);
  const rows = [];
  for (const item of items) {
    const values = cells(item);
    const sig = JSON.stringify(values.map(v => [v[0], v[1]]));
    const k = String(key(item));
    let tr = old.get(k);
    if (!tr || tr.dataset.sig !== sig) {
      tr = el("tr");
      tr.dataset.key = k;
      tr.dataset.sig = sig;
      for (const [text, cls] of values) tr.appendChild(el("td", text, cls));
      if (onRow) onRow(tr, item);
    }
    rows.push(tr);
  }
  const same = rows.length === tbody.children.length && rows.every((tr, i) => tbody.children[i] === tr);
  if (!same) tbody.replaceChildren(...rows);
}
