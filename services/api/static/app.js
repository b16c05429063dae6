// rotoropt status page. It reads the REST API and refreshes itself: one
// refresh at a time (the next is scheduled when the last has finished), and
// only what changed is fetched: the study list every time, then, when the
// selected study's counts or summary moved, the evaluations finished since
// the last cursor (GET /studies/{id}/finished?after=) and the newest rows.
// Every value is inserted as text (dom.js), never as HTML.

import {COLORS, axes, discs, dot, extent, legend, prepare, ring, scale} from "./charts.js";
import {el, fixed, fmt, forgetEarly, getJSON, isNumber, pct, setText, syncRows} from "./dom.js";
import {renderPanel} from "./panel.js";

const params = new URLSearchParams(location.search);
const REFRESH_MS = Math.max(50, Number(params.get("refresh")) || 2000);
const LATEST = 50;
const FAILURES = 50;

const state = {
  selected: null,        // study id
  study: null,           // GET /studies/{id} of the selected study
  signature: null,       // what the selected study's rows were fetched for
  rows: new Map(),       // finished evaluations of the selected study, by id
  cursor: null,
  latest: [],
  open: {a: null, b: null},        // evaluation ids in the design panel
  entries: {a: null, b: null},     // their details and the baseline
  evaluations: new Map(),          // full evaluations fetched for the panel (the baseline)
  plotted: [],                     // [x, y, id] of the plot's markers, for clicks
  firstRender: false,
};

let timer = null;
let running = false;
let again = false;

// The page's address names the study and the opened designs: #study=3&a=17&b=20.
function fromHash(key) {
  return Number((location.hash.match(new RegExp("[#&]" + key + "=(\\d+)")) || [])[1]) || null;
}

function writeHash() {
  const parts = ["study=" + state.selected];
  for (const slot of ["a", "b"]) if (state.open[slot]) parts.push(slot + "=" + state.open[slot]);
  history.replaceState(null, "", "#" + parts.join("&"));
}

function studyRow(s) {
  const total = s.counts.done + s.counts.failed;
  const progress = s.budget ? Math.min(100, (100 * total) / s.budget) : 0;
  return [
    [s.id], [s.name], [s.spec.problem + (s.spec.problem === "rotor" ? " " + s.spec.kind : "")],
    [s.state, "state-" + s.state], [` ${total} / ${s.budget} (${progress.toFixed(0)} %)`],
    [s.counts.pending], [s.counts.running], [s.counts.done], [s.counts.failed],
  ];
}

function renderStudies(studies) {
  syncRows(document.querySelector("#studies tbody"), studies, s => s.id, studyRow, (tr, s) => {
    tr.dataset.study = s.id;
    const bar = el("span", null, "bar");
    const fill = bar.appendChild(el("span"));
    const total = s.counts.done + s.counts.failed;
    fill.style.width = (s.budget ? Math.min(100, (100 * total) / s.budget) : 0) + "%";
    tr.children[4].prepend(bar);
  });
  for (const tr of document.querySelectorAll("#studies tbody tr")) {
    tr.classList.toggle("selected", Number(tr.dataset.key) === state.selected);
  }
}

function selectStudy(id) {
  if (id === state.selected) return;
  state.selected = id;
  state.study = null;
  state.signature = null;
  state.rows = new Map();
  state.cursor = null;
  state.latest = [];
  state.open = {a: null, b: null};
  state.entries = {a: null, b: null};
  state.evaluations = new Map();
  renderPanel(document.getElementById("panel"), state.entries, closeDesign);
}

// The rows of an answer of /finished or /latest, which come as one list per
// field (GET /studies/{id}/finished): one object per evaluation.
function rowsOf(page) {
  const names = Object.keys(page.objectives);
  const rows = new Array(page.id.length);
  for (let i = 0; i < rows.length; i++) {
    let objectives = null;
    if (page.converged[i] !== null) {
      objectives = {};
      for (const n of names) objectives[n] = page.objectives[n][i];
    }
    const phase = page.phase[i];
    rows[i] = {
      id: page.id[i], state: page.state[i], phase, role: page.roles[phase] ?? null,
      batch: page.batch[i], attempts: page.attempts[i], objectives, converged: page.converged[i],
      feasible: page.feasible[i], w_alpha: page.w_alpha[i], reason: page.reason[i], wall_s: page.wall_s[i],
    };
  }
  return rows;
}

// The evaluations finished since the cursor; all of them again if the rows
// held do not add up to the total of the same answer.
async function fetchFinished(id) {
  for (let pass = 0; pass < 2; pass++) {
    let total = 0;
    for (;;) {
      const after = state.cursor ? "&after=" + encodeURIComponent(state.cursor) : "";
      const page = await getJSON(`/studies/${id}/finished?limit=20000${after}`);
      if (id !== state.selected) return;
      for (const row of rowsOf(page)) state.rows.set(row.id, row);
      state.cursor = page.cursor;
      total = page.total;
      if (page.id.length < 20000) break;
    }
    if (state.rows.size === total) return;
    state.rows = new Map();
    state.cursor = null;
  }
}

function baselineRow() {
  for (const row of state.rows.values()) {
    if (row.role === "baseline" && row.w_alpha === null && row.state === "done") return row;
  }
  return null;
}

function reductions(row, base) {
  const out = {};
  if (!row.objectives || !base || !base.objectives) return out;
  for (const [k, v] of Object.entries(row.objectives)) {
    const j0 = base.objectives[k];
    if (isNumber(v) && isNumber(j0) && j0 !== 0) out[k] = (100 * (j0 - v)) / j0;
  }
  return out;
}

// Objective space (two objectives) or the convergence history (one).
function drawPlot() {
  const study = state.study;
  const canvas = document.getElementById("plot");
  const {ctx, W, H} = prepare(canvas);
  const m = {l: 74, r: 16, t: 28, b: 44};
  const names = study.objectives;
  const two = names.length === 2;
  const rows = [...state.rows.values()].filter(r => r.state === "done" && r.objectives);
  rows.sort((p, q) => p.id - q.id);
  const value = (r, k) => r.objectives[names[k]];
  const pts = [];
  rows.forEach((r, i) => {
    const x = two ? value(r, 0) : i + 1, y = value(r, two ? 1 : 0);
    if (isNumber(x) && isNumber(y)) pts.push([x, y, r]);
  });
  const feasible = pts.filter(p => p[2].feasible);
  const xr = extent((feasible.length ? feasible : pts).map(p => p[0]));
  const yr = extent((feasible.length ? feasible : pts).map(p => p[1]));
  const x = scale(xr[0], xr[1], m.l, W - m.r), y = scale(yr[0], yr[1], H - m.b, m.t);
  axes(ctx, W, H, m, x, y, xr, yr, {x: two ? names[0] : "evaluation", y: two ? names[1] : names[0]});
  ctx.save();
  ctx.beginPath();
  ctx.rect(m.l, m.t, W - m.l - m.r, H - m.t - m.b);
  ctx.clip();
  const base = baselineRow();
  if (two && base && isNumber(value(base, 0)) && isNumber(value(base, 1))) {
    ctx.strokeStyle = COLORS.baseline;
    ctx.setLineDash([4, 4]);
    ctx.beginPath();
    ctx.moveTo(x(value(base, 0)), m.t); ctx.lineTo(x(value(base, 0)), H - m.b);
    ctx.moveTo(m.l, y(value(base, 1))); ctx.lineTo(W - m.r, y(value(base, 1)));
    ctx.stroke();
    ctx.setLineDash([]);
  }
  // The infeasible designs as one path of crosses, the others as discs drawn as pixels.
  const plotted = [];
  const crosses = new Path2D(), dots = [], controlled = [];
  for (const [px, py, r] of pts) {
    const sx = x(px), sy = y(py);
    plotted.push([sx, sy, r.id]);
    if (!r.feasible) {
      crosses.moveTo(sx - 3, sy - 3); crosses.lineTo(sx + 3, sy + 3);
      crosses.moveTo(sx - 3, sy + 3); crosses.lineTo(sx + 3, sy - 3);
    } else {
      (r.w_alpha === null ? dots : controlled).push(sx, sy);
    }
  }
  ctx.strokeStyle = COLORS.infeasible;
  ctx.stroke(crosses);
  discs(ctx, W, H, 3, [[COLORS.point, dots], [COLORS.controlled, controlled]]);
  ctx.fillStyle = COLORS.pareto;
  ctx.strokeStyle = COLORS.pareto;
  ctx.lineWidth = 2;
  if (two) {
    const front = study.pareto.map(p => [x(p.objectives[names[0]]), y(p.objectives[names[1]])]);
    ctx.beginPath();
    front.forEach(([sx, sy], i) => (i ? ctx.lineTo(sx, sy) : ctx.moveTo(sx, sy)));
    ctx.stroke();
    for (const [sx, sy] of front) dot(ctx, sx, sy, 5);
  } else {
    let best = Infinity;
    ctx.beginPath();
    pts.forEach(([px, py, r], i) => {
      if (r.feasible) best = Math.min(best, py);
      if (Number.isFinite(best)) (i ? ctx.lineTo(x(px), y(best)) : ctx.moveTo(x(px), y(best)));
    });
    ctx.stroke();
  }
  ctx.lineWidth = 1;
  if (base) {
    const p = plotted.find(q => q[2] === base.id);
    if (p) {
      ctx.fillStyle = "#000000";
      ctx.beginPath(); ctx.moveTo(p[0], p[1] - 7); ctx.lineTo(p[0] + 7, p[1]);
      ctx.lineTo(p[0], p[1] + 7); ctx.lineTo(p[0] - 7, p[1]); ctx.closePath(); ctx.fill();
    }
  }
  for (const slot of ["a", "b"]) {
    const p = plotted.find(q => q[2] === state.open[slot]);
    if (p) ring(ctx, p[0], p[1], 9, COLORS[slot], 3);
  }
  ctx.restore();
  const entries = [["feasible", COLORS.point], ["infeasible", COLORS.infeasible]];
  if (rows.some(r => r.w_alpha !== null)) entries.push(["with flap (HHC)", COLORS.controlled]);
  entries.push([two ? "Pareto set" : "best so far", COLORS.pareto]);
  if (base) entries.push(["baseline", "#000000"]);
  legend(ctx, m.l + 4, 12, entries);
  state.plotted = plotted;
  setText("plot-caption", two
    ? `objective space: ${names[0]} vs ${names[1]}, ${pts.length} designs, Pareto set in red` +
      (base ? "; dashed: the baseline's values (better: below and left)" : "")
    : `convergence: ${names[0]} per evaluation, best feasible so far in red`);
}

function nearest(event) {
  const rect = event.target.getBoundingClientRect();
  const mx = event.clientX - rect.left, my = event.clientY - rect.top;
  let best = null, d2 = 100;
  for (const [x, y, id] of state.plotted) {
    const d = (x - mx) ** 2 + (y - my) ** 2;
    if (d < d2) { d2 = d; best = id; }
  }
  return best;
}

function bestRows() {
  const study = state.study;
  const base = baselineRow();
  const seen = new Set();
  const items = [];
  const add = (label, point) => {
    const row = state.rows.get(point.evaluation_id);
    items.push({label, id: point.evaluation_id, row, objectives: point.objectives});
    seen.add(point.evaluation_id);
  };
  for (const [name, point] of Object.entries(study.best)) add("best " + name, point);
  for (const point of study.pareto) if (!seen.has(point.evaluation_id)) add("Pareto", point);
  if (base && !seen.has(base.id)) items.unshift({label: "baseline", id: base.id, row: base, objectives: base.objectives});
  return items.map(item => ({...item, reductions: reductions({objectives: item.objectives}, base)}));
}

function renderBest() {
  const names = state.study.objectives;
  const head = document.querySelector("#best thead tr");
  const labels = ["", "id", "W_α", ...names, ...names.map(n => n + " reduction")];
  if (head.dataset.sig !== labels.join("|")) {
    head.replaceChildren(...labels.map(l => el("th", l)));
    head.dataset.sig = labels.join("|");
  }
  syncRows(document.querySelector("#best tbody"), bestRows(), b => b.label + b.id, b => [
    [b.label], [b.id], [b.row && b.row.w_alpha !== null ? fmt(b.row.w_alpha) : "–"],
    ...names.map(n => [fmt(b.objectives[n])]), ...names.map(n => [pct(b.reductions[n])]),
  ], openOnClick);
  setText("best-note", state.study.pareto.length ? `${state.study.pareto.length} designs in the Pareto set` : "");
}

// The kriging models' leave-one-out check and the variables each model found
// a trend in (optimizer.trust): a model with a low R^2 or residuals far from
// N(0, 1) should not be believed far from the evaluated designs.
const TRUST_TOP = 5;

function importance(m) {
  return m.importance.slice(0, TRUST_TOP).map(v => `${v.variable} ${(100 * v.share).toFixed(0)} %`).join(", ");
}

function importanceBars(tr, m) {
  const cell = tr.lastChild;
  cell.replaceChildren();
  for (const v of m.importance.slice(0, TRUST_TOP)) {
    const line = cell.appendChild(el("div", null, "importance"));
    const bar = line.appendChild(el("span", null, "bar"));
    bar.appendChild(el("span")).style.width = (100 * v.share).toFixed(1) + "%";
    line.appendChild(el("span", ` ${v.variable} ${(100 * v.share).toFixed(0)} %`));
  }
}

function renderTrust() {
  const trust = state.study.trust;
  document.getElementById("trust").hidden = !trust;
  if (!trust) return;
  setText("trust-note", `(latest EGO run, ${trust.n_evaluations} designs)`);
  syncRows(document.querySelector("#trust-models tbody"), trust.models, m => m.name, m => [
    [m.name], [m.n], [fixed(m.r2, 3), isNumber(m.r2) && m.r2 < 0.5 ? "warn" : ""], [fmt(m.rmse)],
    [`${fixed(m.residual_mean, 2)} ± ${fixed(m.residual_std, 2)}`], [m.outliers, m.outliers ? "warn" : ""],
    [importance(m)],
  ], importanceBars);
}

function rowCells(r) {
  const names = state.study.objectives;
  const reason = r.reason || (r.converged === false ? "not converged" : "");
  return [
    [r.id], [r.state, "state-" + r.state], [r.role || "", ""], [r.batch], [r.attempts],
    [r.w_alpha === null ? "–" : fmt(r.w_alpha)],
    ...names.map(n => [r.objectives ? fmt(r.objectives[n]) : "–"]),
    [r.feasible === null ? "" : r.feasible ? "yes" : "no", r.feasible === false ? "warn" : ""],
    [isNumber(r.wall_s) ? r.wall_s.toFixed(1) : "–"], [reason, "reason"],
  ];
}

function renderTables() {
  const names = state.study.objectives;
  const labels = ["id", "state", "role", "batch", "attempts", "W_α", ...names, "feasible", "wall s", "reason"];
  for (const head of document.querySelectorAll(".eval-head")) {
    if (head.dataset.sig !== labels.join("|")) {
      head.replaceChildren(...labels.map(l => el("th", l)));
      head.dataset.sig = labels.join("|");
    }
  }
  syncRows(document.querySelector("#evaluations tbody"), state.latest, r => r.id, rowCells, openOnClick);
  const total = state.study.counts;
  const all = total.pending + total.running + total.done + total.failed;
  setText("eval-total", `(latest ${state.latest.length} of ${all})`);
  const troubled = [...state.rows.values()].filter(r => r.state === "failed" || r.converged === false);
  troubled.sort((p, q) => q.id - p.id);
  const failed = troubled.filter(r => r.state === "failed").length;
  setText("failure-total", `(${failed} failed, ${troubled.length - failed} not converged)`);
  syncRows(document.querySelector("#failures tbody"), troubled.slice(0, FAILURES), r => r.id, rowCells,
    openOnClick);
}

function openOnClick(tr, item) {
  tr.classList.add("clickable");
  tr.dataset.evaluation = item.id;
}

function renderStudy() {
  const s = state.study;
  document.getElementById("detail").hidden = false;
  setText("detail-title", `Study ${s.id}${s.name ? " “" + s.name + "”" : ""} (${s.spec.problem}` +
    `${s.spec.problem === "rotor" ? " " + s.spec.kind : ""}, ${s.state})`);
  setText("detail-message", s.message);
  const c = s.counts;
  setText("detail-counts", `${c.done} done, ${c.failed} failed, ${c.running} running, ${c.pending} pending` +
    ` of a budget of ${s.budget}; updated ${new Date(s.updated_at + "Z").toLocaleString()}`);
  document.getElementById("download-csv").href = `/studies/${s.id}/evaluations.csv`;
  document.getElementById("download-json").href = `/studies/${s.id}/evaluations.json`;
  drawPlot();
  renderBest();
  renderTrust();
  renderTables();
}

async function loadEntry(id) {
  const detail = await getJSON(`/evaluations/${id}/detail`);
  let baseline = null;
  if (detail.baseline_id !== null) {
    if (!state.evaluations.has(detail.baseline_id)) {
      state.evaluations.set(detail.baseline_id, await getJSON(`/evaluations/${detail.baseline_id}`));
    }
    baseline = state.evaluations.get(detail.baseline_id);
  }
  return {detail, baseline};
}

async function openDesign(id, slot) {
  if (slot === "a" && state.open.b === id) state.open.b = null;
  if (slot === "b" && state.open.a === id) return;
  state.open[slot] = id;
  writeHash();
  const entry = await loadEntry(id);
  if (state.open[slot] !== id) return;
  state.entries[slot] = entry;
  if (!state.open.b) state.entries.b = null;
  renderPanel(document.getElementById("panel"), state.entries, closeDesign);
  if (state.study) drawPlot();
}

function closeDesign(slot) {
  state.open[slot] = null;
  state.entries[slot] = null;
  if (slot === "a" && state.open.b) {
    state.open = {a: state.open.b, b: null};
    state.entries = {a: state.entries.b, b: null};
  }
  writeHash();
  renderPanel(document.getElementById("panel"), state.entries, closeDesign);
  if (state.study) drawPlot();
}

// A design still running when it was opened is loaded again once it finished.
async function refreshOpen() {
  for (const slot of ["a", "b"]) {
    const entry = state.entries[slot];
    if (!entry) continue;
    const row = state.rows.get(entry.detail.evaluation.id);
    const outstanding = ["pending", "running"].includes(entry.detail.evaluation.state);
    if (outstanding && row) await openDesign(row.id, slot);
  }
}

function signature(s) {
  return JSON.stringify([s.id, s.state, s.counts, s.updated_at]);
}

async function refresh() {
  const wanted = fromHash("study");
  if (wanted) selectStudy(wanted);
  // The first refresh of a study asks for its rows beside the study list.
  const first = state.selected && !state.signature;
  const early = first ? fetchFinished(state.selected) : null;
  const earlyLatest = first ? getJSON(`/studies/${state.selected}/latest?limit=${LATEST}`) : null;
  const [studies, health] = await Promise.all([
    getJSON("/studies?limit=100"),
    getJSON("/health").catch(err => ({status: "error", store: err.message, queue: "?"})),
  ]);
  setText("health", `store ${health.store}, queue ${health.queue}; refreshed ${new Date().toLocaleTimeString()}`);
  if (state.selected === null && studies.items.length) selectStudy(studies.items[0].id);
  renderStudies(studies.items);
  let study = studies.items.find(s => s.id === state.selected);
  if (!study && state.selected) study = await getJSON(`/studies/${state.selected}`).catch(() => null);
  if (early) await early;
  if (earlyLatest && !study) await earlyLatest.catch(() => null);
  if (!study) return;
  state.study = study;
  const sig = signature(study);
  if (sig !== state.signature) {
    const [, latest] = await Promise.all([
      early ? null : fetchFinished(study.id),
      earlyLatest && study.id === state.selected ? earlyLatest
        : getJSON(`/studies/${study.id}/latest?limit=${LATEST}`),
    ]);
    if (study.id !== state.selected) return;
    state.latest = rowsOf(latest);
    state.signature = sig;
    renderStudy();
    await refreshOpen();
  }
  if (!state.firstRender) {
    state.firstRender = true;
    performance.mark("rotoropt:first-render");
    document.body.dataset.ready = "1";
  }
  const named = {a: fromHash("a"), b: fromHash("b")};  // read both before opening rewrites it
  for (const slot of ["a", "b"]) {
    if (named[slot] && state.open[slot] !== named[slot]) await openDesign(named[slot], slot);
  }
}

// One refresh at a time; a refresh asked for while one runs follows it.
async function tick() {
  clearTimeout(timer);
  if (running) { again = true; return; }
  running = true;
  try {
    await refresh();
  } catch (err) {
    setText("health", "error: " + err.message);
  } finally {
    forgetEarly();
    running = false;
    document.body.dataset.refreshes = String(Number(document.body.dataset.refreshes || 0) + 1);
  }
  if (again) { again = false; tick(); return; }
  timer = setTimeout(tick, REFRESH_MS);
}

function rowClick(event) {
  const tr = event.target.closest("tr[data-evaluation]");
  if (tr) openDesign(Number(tr.dataset.evaluation), event.shiftKey ? "b" : "a");
}

document.querySelector("#studies tbody").addEventListener("click", event => {
  const tr = event.target.closest("tr[data-key]");
  if (!tr) return;
  location.hash = "study=" + tr.dataset.key;
});
window.addEventListener("hashchange", tick);
for (const id of ["best", "evaluations", "failures"]) {
  document.querySelector(`#${id} tbody`).addEventListener("click", rowClick);
}
document.getElementById("plot").addEventListener("click", event => {
  const id = nearest(event);
  if (id !== null) openDesign(id, event.shiftKey ? "b" : "a");
});
document.getElementById("plot").addEventListener("mousemove", event => {
  const id = nearest(event);
  const row = id === null ? null : state.rows.get(id);
  setText("plot-hover", row ? `evaluation ${row.id}` + (row.w_alpha === null ? "" : `, W_α ${fmt(row.w_alpha)}`) +
    ": " + Object.entries(row.objectives || {}).map(([k, v]) => `${k} ${fmt(v)}`).join(", ") +
    (row.feasible ? "" : " (infeasible)") : "");
});
tick();
