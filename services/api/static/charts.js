// Canvas charts of the status page, drawn with the 2-D canvas API only.
// A chart is drawn whole in one call (cleared and redrawn in the same task),
// so a live update never shows a half-drawn or blank chart.

import {fmt} from "./dom.js";

export const COLORS = {
  a: "#1f77b4",          // the design opened first
  b: "#ff7f0e",          // the design compared with it
  baseline: "#8c8c8c",   // the baseline blade
  point: "#8aa9c6",      // evaluated, feasible
  infeasible: "#c9c9c9", // evaluated, infeasible or not converged
  controlled: "#9467bd", // evaluated with the flap under HHC
  pareto: "#d62728",     // the Pareto set
  box: "#cfe8cf",        // frequency-placement box
  resonance: "#f6d3d0",  // resonance band around n/rev
  stall: "#000000",      // static-stall boundary
  reverse: "#d9d9d9",    // reverse flow on the angle-of-attack map
  axis: "#444444",
  text: "#222222",
};

// The canvas cleared for a new drawing, with its size in CSS pixels.
export function prepare(canvas) {
  const ratio = window.devicePixelRatio || 1;
  if (!canvas.dataset.w) {
    canvas.dataset.w = canvas.width;
    canvas.dataset.h = canvas.height;
  }
  const W = Number(canvas.dataset.w), H = Number(canvas.dataset.h);
  if (canvas.width !== Math.round(W * ratio)) {
    canvas.width = Math.round(W * ratio);
    canvas.height = Math.round(H * ratio);
    canvas.style.width = W + "px";
    canvas.style.height = H + "px";
  }
  const ctx = canvas.getContext("2d");
  ctx.setTransform(ratio, 0, 0, ratio, 0, 0);
  ctx.clearRect(0, 0, W, H);
  ctx.font = "11px sans-serif";
  ctx.lineWidth = 1;
  return {ctx, W, H};
}

export function scale(d0, d1, r0, r1) {
  const k = d1 === d0 ? 0 : (r1 - r0) / (d1 - d0);
  return x => r0 + (x - d0) * k;
}

// About n round tick values covering [lo, hi].
export function ticks(lo, hi, n = 5) {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / n;
  const mag = Math.pow(10, Math.floor(Math.log10(raw)));
  const step = [1, 2, 2.5, 5, 10].map(m => m * mag).find(s => s >= raw) || raw;
  const out = [];
  for (let t = Math.ceil(lo / step) * step; t <= hi + step * 1e-9; t += step) out.push(Math.abs(t) < step * 1e-9 ? 0 : t);
  return out;
}

// The range of values, widened by a margin (and to a unit when it is empty).
export function extent(values, margin = 0.05) {
  let lo = Infinity, hi = -Infinity;
  for (const v of values) if (Number.isFinite(v)) { if (v < lo) lo = v; if (v > hi) hi = v; }
  if (lo === Infinity) return [0, 1];
  if (hi === lo) { const d = Math.abs(lo) * 0.1 || 1; return [lo - d, hi + d]; }
  const d = (hi - lo) * margin;
  return [lo - d, hi + d];
}

// Tick labels sharing one power of ten when the values are very small or large:
// {label(t), suffix} with the suffix (e.g. " ×1e-4") for the axis title.
export function tickLabels(ts) {
  const top = Math.max(...ts.map(Math.abs));
  if (!(top > 0) || (top >= 1e-2 && top < 1e5)) return {label: fmt, suffix: ""};
  const k = Math.floor(Math.log10(top));
  return {label: t => fmt(Number((t / Math.pow(10, k)).toPrecision(6))), suffix: ` ×1e${k}`};
}

// Axes with ticks and labels in the box {l, r, t, b} (distances from the edges);
// no ticks on x when x is null.
export function axes(ctx, W, H, m, x, y, xr, yr, labels) {
  ctx.strokeStyle = COLORS.axis;
  ctx.fillStyle = COLORS.text;
  ctx.strokeRect(m.l, m.t, W - m.l - m.r, H - m.t - m.b);
  const xt = x ? ticks(xr[0], xr[1]) : [], yt = ticks(yr[0], yr[1]);
  const xl = labels.xfmt ? {label: labels.xfmt, suffix: ""} : tickLabels(xt);
  const yl = tickLabels(yt);
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  for (const t of xt) {
    ctx.beginPath(); ctx.moveTo(x(t), H - m.b); ctx.lineTo(x(t), H - m.b + 4); ctx.stroke();
    ctx.fillText(xl.label(t), x(t), H - m.b + 6);
  }
  ctx.textAlign = "right";
  ctx.textBaseline = "middle";
  for (const t of yt) {
    ctx.beginPath(); ctx.moveTo(m.l - 4, y(t)); ctx.lineTo(m.l, y(t)); ctx.stroke();
    ctx.fillText(yl.label(t), m.l - 6, y(t));
  }
  ctx.textAlign = "center";
  ctx.textBaseline = "bottom";
  if (labels.x) ctx.fillText(labels.x + xl.suffix, m.l + (W - m.l - m.r) / 2, H - 2);
  if (labels.y || yl.suffix) {
    ctx.save();
    ctx.translate(12, m.t + (H - m.t - m.b) / 2);
    ctx.rotate(-Math.PI / 2);
    ctx.textBaseline = "middle";
    ctx.fillText((labels.y || "") + yl.suffix, 0, 0);
    ctx.restore();
  }
}

export function dot(ctx, x, y, r) {
  ctx.beginPath();
  ctx.arc(x, y, r, 0, 2 * Math.PI);
  ctx.fill();
}

// Filled discs of radius r (CSS pixels) at many points, drawn as pixels: groups
// [[color "#rrggbb", [x0, y0, x1, y1, ...]], ...], each group drawn over the
// ones before. A path of 10,000 arcs takes Chromium's software canvas some
// 50 ms to fill; the same discs as one image of their coverage (4 x 4 samples
// a pixel, union of overlapping discs, centres on the nearest device pixel
// corner) take a few milliseconds.
const SAMPLES = 4;
const LITTLE_ENDIAN = new Uint8Array(new Uint32Array([1]).buffer)[0] === 1;
let scratch = null;  // the canvas each group's image is put on, reused

// The pixels a disc of radius r covers: offsets from its centre pixel in an image
// w pixels wide, and their coverage.
function discMask(r, w) {
  const n = Math.ceil(r), offsets = [], cover = [];
  for (let j = -n; j < n; j++) {
    for (let i = -n; i < n; i++) {
      let inside = 0;
      for (let v = 0; v < SAMPLES; v++) {
        for (let u = 0; u < SAMPLES; u++) {
          const x = i + (u + 0.5) / SAMPLES, y = j + (v + 0.5) / SAMPLES;
          if (x * x + y * y <= r * r) inside++;
        }
      }
      if (inside) { offsets.push(j * w + i); cover.push(inside / (SAMPLES * SAMPLES)); }
    }
  }
  return {offsets, cover, reach: n};
}

export function discs(ctx, W, H, r, groups) {
  const w = ctx.canvas.width, h = ctx.canvas.height, ratio = w / W;
  if (!scratch || scratch.width !== w || scratch.height !== h) {
    scratch = document.createElement("canvas");
    scratch.width = w;
    scratch.height = h;
  }
  const {offsets, cover, reach} = discMask(r * ratio, w);
  const covered = new Float32Array(w * h);
  for (const [color, points] of groups) {
    if (!points.length) continue;
    covered.fill(0);
    for (let p = 0; p < points.length; p += 2) {
      const cx = Math.round(points[p] * ratio), cy = Math.round(points[p + 1] * ratio);
      if (!(cx >= reach && cy >= reach && cx <= w - reach && cy <= h - reach)) continue;
      const at = cy * w + cx;
      for (let k = 0; k < offsets.length; k++) {
        const i = at + offsets[k], c = covered[i];
        covered[i] = c + cover[k] - c * cover[k];
      }
    }
    // the image's RGBA bytes written four at a time, as 32-bit words of this machine's order
    const [red, green, blue] = [1, 3, 5].map(k => parseInt(color.slice(k, k + 2), 16));
    const base = LITTLE_ENDIAN ? (blue << 16) | (green << 8) | red : (red << 24) | (green << 16) | (blue << 8);
    const shift = LITTLE_ENDIAN ? 24 : 0;
    const image = new ImageData(w, h), pixels = new Uint32Array(image.data.buffer);
    for (let i = 0; i < pixels.length; i++) {
      if (covered[i] > 0) pixels[i] = (base | (Math.round(255 * covered[i]) << shift)) >>> 0;
    }
    scratch.getContext("2d").putImageData(image, 0, 0);
    ctx.drawImage(scratch, 0, 0, W, H);
  }
}

export function ring(ctx, x, y, r, color, width = 2.5) {
  ctx.strokeStyle = color;
  ctx.lineWidth = width;
  ctx.beginPath();
  ctx.arc(x, y, r, 0, 2 * Math.PI);
  ctx.stroke();
  ctx.lineWidth = 1;
}

export function legend(ctx, x, y, entries) {
  ctx.textAlign = "left";
  ctx.textBaseline = "middle";
  for (const [label, color] of entries) {
    ctx.fillStyle = color;
    ctx.fillRect(x, y - 4, 10, 8);
    ctx.fillStyle = COLORS.text;
    ctx.fillText(label, x + 14, y);
    x += 24 + ctx.measureText(label).width;
  }
}

// Grouped bars: groups [{label, values: [v per series]}], series [{label, color}].
export function groupedBars(canvas, groups, series, opts = {}) {
  const {ctx, W, H} = prepare(canvas);
  const m = {l: 54, r: 10, t: 22, b: 24};
  const top = opts.max || Math.max(1e-12, ...groups.flatMap(g => g.values.filter(Number.isFinite).map(Math.abs)));
  const lo = opts.signed ? -top * 1.08 : 0;
  const y = scale(lo, top * 1.08, H - m.b, m.t);
  const gw = (W - m.l - m.r) / groups.length;
  const bw = Math.min(22, (gw * 0.8) / series.length);
  axes(ctx, W, H, m, null, y, [0, 1], [lo, top * 1.08], {y: opts.ylabel, x: opts.xlabel});
  ctx.textAlign = "center";
  ctx.textBaseline = "top";
  groups.forEach((g, i) => {
    const x0 = m.l + gw * i + (gw - bw * series.length) / 2;
    g.values.forEach((v, j) => {
      if (!Number.isFinite(v)) return;
      ctx.fillStyle = series[j].color;
      const y0 = y(0), y1 = y(v);
      ctx.fillRect(x0 + j * bw, Math.min(y0, y1), bw - 2, Math.max(1, Math.abs(y1 - y0)));
    });
    ctx.fillStyle = COLORS.text;
    ctx.fillText(g.label, m.l + gw * (i + 0.5), H - m.b + 6);
  });
  if (opts.signed) {
    ctx.strokeStyle = COLORS.axis;
    ctx.beginPath(); ctx.moveTo(m.l, y(0)); ctx.lineTo(W - m.r, y(0)); ctx.stroke();
  }
  legend(ctx, m.l + 4, 10, series.map(s => [s.label, s.color]));
}

// A line y(x) over [x0, x1]: series [{xs, ys, color, label}].
export function lines(canvas, series, opts = {}) {
  const {ctx, W, H} = prepare(canvas);
  const m = {l: 52, r: 10, t: 22, b: 34};
  const xr = opts.xrange || extent(series.flatMap(s => s.xs), 0);
  const yr = opts.yrange || extent(series.flatMap(s => s.ys), 0.1);
  const x = scale(xr[0], xr[1], m.l, W - m.r), y = scale(yr[0], yr[1], H - m.b, m.t);
  axes(ctx, W, H, m, x, y, xr, yr, {x: opts.xlabel, y: opts.ylabel, xfmt: opts.xfmt});
  if (yr[0] < 0 && yr[1] > 0) {
    ctx.strokeStyle = "#bbbbbb";
    ctx.beginPath(); ctx.moveTo(m.l, y(0)); ctx.lineTo(W - m.r, y(0)); ctx.stroke();
  }
  for (const s of series) {
    ctx.strokeStyle = s.color;
    ctx.lineWidth = 2;
    ctx.beginPath();
    s.xs.forEach((v, i) => (i ? ctx.lineTo(x(v), y(s.ys[i])) : ctx.moveTo(x(v), y(s.ys[i]))));
    ctx.stroke();
    ctx.lineWidth = 1;
  }
  legend(ctx, m.l + 4, 10, series.map(s => [s.label, s.color]));
}

// A diverging colour for v in [-1, 1]: blue (negative) - white - red (positive).
export function diverging(v) {
  const t = Math.max(-1, Math.min(1, v));
  const [r, g, b] = t < 0
    ? [255 + t * (255 - 33), 255 + t * (255 - 102), 255 + t * (255 - 172)]
    : [255 - t * (255 - 178), 255 - t * (255 - 24), 255 - t * (255 - 43)];
  return `rgb(${Math.round(r)},${Math.round(g)},${Math.round(b)})`;
}

// Segments of the level set f = 0 over a grid f[i][j] (marching squares),
// as [[i0, j0], [i1, j1]] pairs in fractional grid indices.
export function zeroContour(f) {
  const segs = [];
  const cross = (a, b) => a / (a - b);
  for (let i = 0; i + 1 < f.length; i++) {
    for (let j = 0; j + 1 < f[i].length; j++) {
      const v = [f[i][j], f[i + 1][j], f[i + 1][j + 1], f[i][j + 1]];
      if (!v.every(Number.isFinite)) continue;
      const corner = [[i, j], [i + 1, j], [i + 1, j + 1], [i, j + 1]];
      const pts = [];
      for (let k = 0; k < 4; k++) {
        const a = v[k], b = v[(k + 1) % 4];
        if ((a > 0) !== (b > 0)) {
          const s = cross(a, b), [p, q] = [corner[k], corner[(k + 1) % 4]];
          pts.push([p[0] + s * (q[0] - p[0]), p[1] + s * (q[1] - p[1])]);
        }
      }
      if (pts.length === 2) segs.push(pts);
      if (pts.length === 4) segs.push([pts[0], pts[1]], [pts[2], pts[3]]);
    }
  }
  return segs;
}

// Linear interpolation of a sorted grid at a fractional index.
export function atIndex(grid, u) {
  const i = Math.max(0, Math.min(grid.length - 2, Math.floor(u)));
  return grid[i] + (u - i) * (grid[i + 1] - grid[i]);
}
