// The Study panel's plots, on canvas: a heat map per controller (two swept
// parameters), a line chart (one), a strip plot with a box per controller (Monte
// Carlo). Each is focusable: the arrow keys move a highlighted cell or point, Enter or
// a click calls onPick with it; `readout` (a live region) says what is highlighted.
import { el } from './controls.js';
import { fitCanvas, onKeys, plotCanvas } from './figparts.js';
import { num as fmt } from './format.js';

// Viridis, 9 stops (dark: low). Colour-blind safe and readable in grey.
const VIRIDIS = ['#440154', '#472d7b', '#3b528b', '#2c728e', '#21918c', '#28ae80', '#5ec962', '#addc30', '#fde725'];
const hex = (h) => [1, 3, 5].map((i) => parseInt(h.slice(i, i + 2), 16));
const STOPS = VIRIDIS.map(hex);
export const DIVERGED = '#d0d0d0';


/** The colour scale over `values` (finite ones): log when they span more than a factor 30 and are all > 0. */
export function colourScale(values) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (lo === Infinity) { lo = 0; hi = 1; }
  const log = lo > 0 && hi / lo > 30;
  const t = (v) => {
    if (hi === lo) return 0.5;
    return log ? Math.log(v / lo) / Math.log(hi / lo) : (v - lo) / (hi - lo);
  };
  const colour = (v) => {
    const x = Math.max(0, Math.min(1, t(v))) * (STOPS.length - 1);
    const i = Math.min(STOPS.length - 2, Math.floor(x));
    const f = x - i;
    const c = STOPS[i].map((a, k) => Math.round(a + (STOPS[i + 1][k] - a) * f));
    return `rgb(${c.join(',')})`;
  };
  return { lo, hi, log, colour, t };
}

/** A focusable canvas of w × h CSS pixels and its context (figparts.js). */
function canvas(w, h, label, focusable = true) {
  const c = plotCanvas({ className: 'study-canvas', label, focusable });
  return { c, g: fitCanvas(c, w, h), w, h };
}

const FONT = '12px system-ui, sans-serif';
const INK = '#111';

/** A colour bar for `scale` (the same for every controller's map). */
export function colourBar(scale, label) {
  const { c, g } = canvas(260, 34, `colour scale of ${label}: ${fmt(scale.lo)} to ${fmt(scale.hi)}${scale.log ? ' (log)' : ''}`, false);
  for (let i = 0; i < 200; i++) {
    const v = scale.log ? scale.lo * (scale.hi / scale.lo) ** (i / 199) : scale.lo + ((scale.hi - scale.lo) * i) / 199;
    g.fillStyle = scale.colour(v);
    g.fillRect(30 + i, 2, 1.5, 14);
  }
  g.fillStyle = INK;
  g.font = FONT;
  g.textBaseline = 'top';
  g.fillText(fmt(scale.lo), 30, 19);
  g.textAlign = 'right';
  g.fillText(fmt(scale.hi) + (scale.log ? ' (log)' : ''), 230, 19);
  g.fillStyle = DIVERGED;
  g.fillRect(236, 2, 14, 14);
  g.strokeStyle = '#a4000f';
  g.beginPath(); g.moveTo(237, 3); g.lineTo(249, 15); g.moveTo(249, 3); g.lineTo(237, 15); g.stroke();
  return c;
}

/**
 * One controller's map: xs (the last axis, columns), ys (the first axis, rows, low at
 * the bottom); cellAt(row, column) → the cell number there (the study plan's), which
 * indexes values and diverged and is what onPick and describe get.
 */
export class HeatMap {
  constructor({ title, xs, ys, xLabel, yLabel, cellAt, onPick, describe }) {
    Object.assign(this, { xs, ys, cellAt, onPick, describe });
    this.size = { left: 58, top: 8, right: 8, bottom: 44, cw: Math.max(6, Math.min(48, Math.floor(300 / xs.length))), ch: Math.max(6, Math.min(48, Math.floor(300 / ys.length))) };
    const s = this.size;
    const w = Math.max(300, s.left + s.cw * xs.length + s.right);
    const h = s.top + s.ch * ys.length + s.bottom;
    this.cv = canvas(w, h, `${title}: heat map over ${yLabel} (rows) and ${xLabel} (columns); arrow keys move, Enter loads the run`);
    this.labels = { xLabel, yLabel };
    this.focus = null; // { j: row, i: column }
    this.values = null;
    this.cv.c.addEventListener('click', (e) => {
      const r = this.cv.c.getBoundingClientRect();
      const i = Math.floor((e.clientX - r.left - s.left) / s.cw);
      const j = ys.length - 1 - Math.floor((e.clientY - r.top - s.top) / s.ch);
      if (i >= 0 && i < xs.length && j >= 0 && j < ys.length) this.pick({ j, i });
    });
    onKeys(this.cv.c, (key) => this.key(key));
    this.cv.c.addEventListener('focus', () => { if (this.focus === null) this.highlight({ j: 0, i: 0 }); });
    this.el = el('figure', { class: 'study-map' }, el('figcaption', { text: title }), this.cv.c);
  }

  /** An arrow key moves the highlighted cell, Enter or Space picks it; false for other keys. */
  key(key) {
    const f = this.focus ?? { j: 0, i: 0 };
    let { j, i } = f;
    if (key === 'ArrowLeft') i = Math.max(0, i - 1);
    else if (key === 'ArrowRight') i = Math.min(this.xs.length - 1, i + 1);
    else if (key === 'ArrowUp') j = Math.min(this.ys.length - 1, j + 1);
    else if (key === 'ArrowDown') j = Math.max(0, j - 1);
    else if (key === 'Enter' || key === ' ') { this.pick(f); return true; }
    else return false;
    this.highlight({ j, i });
    return true;
  }

  highlight(f) {
    this.focus = f;
    this.describe?.(this.cellAt(f.j, f.i));
    if (this.values) this.draw(this.values, this.diverged, this.scale);
  }

  pick(f) {
    this.highlight(f);
    this.onPick(this.cellAt(f.j, f.i));
  }

  /** values: Float64Array (NaN: not in yet), diverged: Uint8Array, scale: colourScale. */
  draw(values, diverged, scale) {
    Object.assign(this, { values, diverged, scale });
    const { g, w, h } = this.cv;
    const s = this.size;
    const { xs, ys } = this;
    g.clearRect(0, 0, w, h);
    g.fillStyle = '#f3f4f6';
    g.fillRect(s.left, s.top, s.cw * xs.length, s.ch * ys.length);
    for (let j = 0; j < ys.length; j++) {
      for (let i = 0; i < xs.length; i++) {
        const c = this.cellAt(j, i);
        const x = s.left + i * s.cw;
        const y = s.top + (ys.length - 1 - j) * s.ch;
        if (diverged[c]) {
          g.fillStyle = DIVERGED;
          g.fillRect(x, y, s.cw, s.ch);
          g.strokeStyle = '#a4000f';
          g.lineWidth = 1.2;
          g.beginPath(); g.moveTo(x + 2, y + 2); g.lineTo(x + s.cw - 2, y + s.ch - 2); g.moveTo(x + s.cw - 2, y + 2); g.lineTo(x + 2, y + s.ch - 2); g.stroke();
        } else if (Number.isFinite(values[c])) {
          g.fillStyle = scale.colour(values[c]);
          g.fillRect(x, y, s.cw + 0.5, s.ch + 0.5);
        }
      }
    }
    if (this.focus !== null) {
      const { i, j } = this.focus;
      g.strokeStyle = '#ffb000';
      g.lineWidth = 3;
      g.strokeRect(s.left + i * s.cw + 1.5, s.top + (ys.length - 1 - j) * s.ch + 1.5, s.cw - 3, s.ch - 3);
    }
    g.fillStyle = INK;
    g.font = FONT;
    const gw = s.cw * xs.length;
    const gh = s.ch * ys.length;
    g.textBaseline = 'top';
    for (const i of ticks(xs.length)) {
      g.textAlign = 'center';
      g.fillText(fmt(xs[i]), s.left + (i + 0.5) * s.cw, s.top + gh + 3);
    }
    g.fillText(short(this.labels.xLabel), s.left + gw / 2, s.top + gh + 20);
    g.textBaseline = 'middle';
    g.textAlign = 'right';
    for (const j of ticks(ys.length)) g.fillText(fmt(ys[j]), s.left - 4, s.top + (ys.length - 1 - j + 0.5) * s.ch);
    g.save();
    g.translate(11, s.top + gh / 2);
    g.rotate(-Math.PI / 2);
    g.textAlign = 'center';
    g.fillText(short(this.labels.yLabel), 0, 0);
    g.restore();
  }
}

const short = (s) => (s.length > 40 ? '…' + s.slice(-39) : s);
const ticks = (n) => (n <= 3 ? [...Array(n).keys()] : [0, Math.floor((n - 1) / 2), n - 1]);

/** A y scale [lo, hi] with a little room, on log axes when `log`. */
function yScale(values, log) {
  let lo = Infinity;
  let hi = -Infinity;
  for (const v of values) if (Number.isFinite(v) && (!log || v > 0)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
  if (lo === Infinity) { lo = 0; hi = 1; }
  if (lo === hi) { lo = log ? lo / 2 : lo - 1; hi = log ? hi * 2 : hi + 1; }
  const f = log ? (v) => Math.log(v) : (v) => v;
  const a = f(lo);
  const b = f(hi);
  const pad = (b - a) * 0.06;
  return { at: (v) => (f(v) - (a - pad)) / (b - a + 2 * pad), lo, hi, log };
}

function yAxis(g, sc, box) {
  g.fillStyle = INK;
  g.font = FONT;
  g.textAlign = 'right';
  g.textBaseline = 'middle';
  g.strokeStyle = '#e2e4e8';
  g.lineWidth = 1;
  const n = 4;
  for (let k = 0; k <= n; k++) {
    const v = sc.log ? sc.lo * (sc.hi / sc.lo) ** (k / n) : sc.lo + ((sc.hi - sc.lo) * k) / n;
    const y = box.top + box.h * (1 - sc.at(v));
    g.beginPath(); g.moveTo(box.left, y); g.lineTo(box.left + box.w, y); g.stroke();
    g.fillText(fmt(v), box.left - 4, y);
  }
}

/**
 * A one-parameter sweep: one line per controller over the swept values. series:
 * [{ label, colour, values: Float64Array (per cell), diverged: Uint8Array }].
 */
export class LinePlot {
  constructor({ title, xs, xLabel, log, onPick, describe }) {
    Object.assign(this, { xs, xLabel, onPick, describe, log });
    this.box = { left: 62, top: 10, w: 520, h: 230 };
    this.cv = canvas(this.box.left + this.box.w + 14, this.box.top + this.box.h + 46, `${title}: the metric against ${xLabel}, one line per controller; arrow keys move, Enter loads the run`);
    this.focus = null;
    this.series = [];
    this.cv.c.addEventListener('click', (e) => {
      const r = this.cv.c.getBoundingClientRect();
      const hit = this.nearest(e.clientX - r.left, e.clientY - r.top);
      if (hit) this.pick(hit);
    });
    onKeys(this.cv.c, (key) => this.key(key));
    this.cv.c.addEventListener('focus', () => { if (!this.focus && this.series.length) this.highlight({ s: 0, cell: 0 }); });
    this.el = el('figure', { class: 'study-line' }, el('figcaption', { text: title }), this.cv.c);
  }

  xAt(i) {
    const { xs } = this;
    const num = xs.every((v) => typeof v === 'number');
    if (!num || xs.length === 1) return this.box.left + ((i + 0.5) / xs.length) * this.box.w;
    const lg = this.log && xs[0] > 0;
    const f = lg ? Math.log : (v) => v;
    const a = f(Math.min(...xs));
    const b = f(Math.max(...xs));
    return this.box.left + 8 + ((f(xs[i]) - a) / (b - a || 1)) * (this.box.w - 16);
  }

  nearest(px, py) {
    let best = null;
    let bd = 400; // within 20 px
    this.series.forEach((s, k) => s.values.forEach((v, i) => {
      if (!Number.isFinite(v) && !s.diverged[i]) return;
      const y = s.diverged[i] ? this.box.top + this.box.h + 8 : this.box.top + this.box.h * (1 - this.sc.at(v));
      const d = (this.xAt(i) - px) ** 2 + (y - py) ** 2;
      if (d < bd) { bd = d; best = { s: k, cell: i }; }
    }));
    return best;
  }

  /** An arrow key moves the highlighted point (left, right: along the axis; up, down: the series), Enter or Space picks it; false for other keys. */
  key(key) {
    const f = this.focus ?? { s: 0, cell: 0 };
    let { s, cell } = f;
    if (key === 'ArrowLeft') cell = Math.max(0, cell - 1);
    else if (key === 'ArrowRight') cell = Math.min(this.xs.length - 1, cell + 1);
    else if (key === 'ArrowUp') s = Math.max(0, s - 1);
    else if (key === 'ArrowDown') s = Math.min(this.series.length - 1, s + 1);
    else if (key === 'Enter' || key === ' ') { this.pick(f); return true; }
    else return false;
    this.highlight({ s, cell });
    return true;
  }

  highlight(f) {
    this.focus = f;
    this.describe?.(f.s, f.cell);
    this.draw(this.series);
  }

  pick(f) {
    this.highlight(f);
    this.onPick(f.s, f.cell);
  }

  draw(series) {
    this.series = series;
    const { g, w, h } = this.cv;
    const b = this.box;
    g.clearRect(0, 0, w, h);
    this.sc = yScale(series.flatMap((s) => [...s.values]), this.logY(series));
    yAxis(g, this.sc, b);
    g.textAlign = 'center';
    g.textBaseline = 'top';
    const step = Math.max(1, Math.ceil(this.xs.length / 8));
    for (let i = 0; i < this.xs.length; i += step) g.fillText(fmt(this.xs[i]), this.xAt(i), b.top + b.h + 14);
    g.fillText(short(this.xLabel), b.left + b.w / 2, b.top + b.h + 30);
    series.forEach((s, k) => {
      g.strokeStyle = s.colour;
      g.fillStyle = s.colour;
      g.lineWidth = 2;
      g.setLineDash(k % 2 ? [6, 3] : []);
      g.beginPath();
      let on = false;
      s.values.forEach((v, i) => {
        if (!Number.isFinite(v)) { on = false; return; }
        const x = this.xAt(i);
        const y = b.top + b.h * (1 - this.sc.at(v));
        if (on) g.lineTo(x, y); else g.moveTo(x, y);
        on = true;
      });
      g.stroke();
      g.setLineDash([]);
      s.values.forEach((v, i) => {
        const x = this.xAt(i);
        if (s.diverged[i]) {
          const y = b.top + b.h + 8;
          g.strokeStyle = '#a4000f';
          g.beginPath(); g.moveTo(x - 4, y - 4); g.lineTo(x + 4, y + 4); g.moveTo(x + 4, y - 4); g.lineTo(x - 4, y + 4); g.stroke();
          g.strokeStyle = s.colour;
        } else if (Number.isFinite(v)) {
          g.beginPath(); g.arc(x, b.top + b.h * (1 - this.sc.at(v)), 3, 0, 2 * Math.PI); g.fill();
        }
      });
    });
    if (this.focus && series[this.focus.s]) {
      const { s, cell } = this.focus;
      const v = series[s].values[cell];
      const y = series[s].diverged[cell] ? b.top + b.h + 8 : Number.isFinite(v) ? b.top + b.h * (1 - this.sc.at(v)) : null;
      if (y !== null) {
        g.strokeStyle = '#ffb000';
        g.lineWidth = 3;
        g.beginPath(); g.arc(this.xAt(cell), y, 7, 0, 2 * Math.PI); g.stroke();
      }
    }
  }

  logY(series) {
    let lo = Infinity;
    let hi = -Infinity;
    for (const s of series) for (const v of s.values) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    return lo > 0 && hi / lo > 30;
  }
}

/**
 * Monte Carlo: per controller a column of points (one per draw, spread sideways) and a
 * box from the core's summary (p5–p95, the median, the mean as a diamond). groups:
 * [{ label, colour, values: Float64Array (per draw), diverged: Uint8Array, stats }].
 */
export class StripPlot {
  constructor({ title, n, onPick, describe }) {
    Object.assign(this, { onPick, describe });
    this.box = { left: 62, top: 10, w: Math.max(300, Math.min(620, 150 * n)), h: 250 };
    this.cv = canvas(this.box.left + this.box.w + 14, this.box.top + this.box.h + 40, `${title}: the distribution over the draws, one column per controller; arrow keys move, Enter loads the run`);
    this.groups = [];
    this.focus = null;
    this.cv.c.addEventListener('click', (e) => {
      const r = this.cv.c.getBoundingClientRect();
      const hit = this.nearest(e.clientX - r.left, e.clientY - r.top);
      if (hit) this.pick(hit);
    });
    onKeys(this.cv.c, (key) => this.key(key));
    this.cv.c.addEventListener('focus', () => { if (!this.focus && this.groups.length) this.highlight({ s: 0, draw: 0 }); });
    this.el = el('figure', { class: 'study-strip' }, el('figcaption', { text: title }), this.cv.c);
  }

  at(k, draw, n) {
    const cw = this.box.w / this.groups.length;
    // A fixed spread from the draw number (golden ratio), so points do not move between draws.
    const j = ((draw * 0.618034) % 1) - 0.5;
    return this.box.left + cw * (k + 0.5) + j * cw * (n > 1 ? 0.5 : 0);
  }

  y(v) {
    return this.box.top + this.box.h * (1 - this.sc.at(v));
  }

  point(k, d) {
    const g = this.groups[k];
    if (g.diverged[d]) return [this.at(k, d, g.values.length), this.box.top + this.box.h + 10];
    const v = g.values[d];
    return Number.isFinite(v) ? [this.at(k, d, g.values.length), this.y(v)] : null;
  }

  nearest(px, py) {
    let best = null;
    let bd = 144;
    this.groups.forEach((g, k) => g.values.forEach((_, d) => {
      const p = this.point(k, d);
      if (!p) return;
      const dd = (p[0] - px) ** 2 + (p[1] - py) ** 2;
      if (dd < bd) { bd = dd; best = { s: k, draw: d }; }
    }));
    return best;
  }

  /** An arrow key moves the highlighted point (left, right: the controller; up, down: the draw), Enter or Space picks it; false for other keys. */
  key(key) {
    const f = this.focus ?? { s: 0, draw: 0 };
    let { s, draw } = f;
    const n = this.groups[0]?.values.length ?? 1;
    if (key === 'ArrowLeft') s = Math.max(0, s - 1);
    else if (key === 'ArrowRight') s = Math.min(this.groups.length - 1, s + 1);
    else if (key === 'ArrowUp') draw = Math.min(n - 1, draw + 1);
    else if (key === 'ArrowDown') draw = Math.max(0, draw - 1);
    else if (key === 'Enter' || key === ' ') { this.pick(f); return true; }
    else return false;
    this.highlight({ s, draw });
    return true;
  }

  highlight(f) {
    this.focus = f;
    this.describe?.(f.s, f.draw);
    this.draw(this.groups);
  }

  pick(f) {
    this.highlight(f);
    this.onPick(f.s, f.draw);
  }

  draw(groups) {
    this.groups = groups;
    const { g, w, h } = this.cv;
    const b = this.box;
    g.clearRect(0, 0, w, h);
    const all = groups.flatMap((x) => [...x.values]);
    let lo = Infinity;
    let hi = -Infinity;
    for (const v of all) if (Number.isFinite(v)) { lo = Math.min(lo, v); hi = Math.max(hi, v); }
    this.sc = yScale(all, lo > 0 && hi / lo > 30);
    yAxis(g, this.sc, b);
    const cw = b.w / groups.length;
    groups.forEach((gr, k) => {
      const cx = b.left + cw * (k + 0.5);
      g.fillStyle = INK;
      g.textAlign = 'center';
      g.textBaseline = 'top';
      g.fillText(gr.label, cx, b.top + b.h + 20);
      const st = gr.stats;
      if (st && st.n) {
        const x0 = cx - cw * 0.32;
        g.fillStyle = 'rgba(0, 0, 0, 0.06)';
        g.fillRect(x0, this.y(st.p95), cw * 0.64, this.y(st.p5) - this.y(st.p95));
        g.strokeStyle = '#444';
        g.lineWidth = 1;
        g.strokeRect(x0, this.y(st.p95), cw * 0.64, this.y(st.p5) - this.y(st.p95));
        g.lineWidth = 2.5;
        g.strokeStyle = gr.colour;
        g.beginPath(); g.moveTo(x0, this.y(st.p50)); g.lineTo(x0 + cw * 0.64, this.y(st.p50)); g.stroke();
      }
      g.fillStyle = gr.colour;
      gr.values.forEach((_, d) => {
        const p = this.point(k, d);
        if (!p) return;
        if (gr.diverged[d]) {
          g.strokeStyle = '#a4000f';
          g.lineWidth = 1.2;
          g.beginPath(); g.moveTo(p[0] - 3, p[1] - 3); g.lineTo(p[0] + 3, p[1] + 3); g.moveTo(p[0] + 3, p[1] - 3); g.lineTo(p[0] - 3, p[1] + 3); g.stroke();
        } else {
          g.globalAlpha = 0.7;
          g.beginPath(); g.arc(p[0], p[1], 2.6, 0, 2 * Math.PI); g.fill();
          g.globalAlpha = 1;
        }
      });
      if (st && st.n) {
        const y = this.y(st.mean);
        g.fillStyle = '#fff';
        g.strokeStyle = INK;
        g.lineWidth = 1.5;
        g.beginPath(); g.moveTo(cx, y - 6); g.lineTo(cx + 6, y); g.lineTo(cx, y + 6); g.lineTo(cx - 6, y); g.closePath(); g.fill(); g.stroke();
      }
    });
    if (this.focus && groups[this.focus.s]) {
      const p = this.point(this.focus.s, this.focus.draw);
      if (p) {
        g.strokeStyle = '#ffb000';
        g.lineWidth = 3;
        g.beginPath(); g.arc(p[0], p[1], 7, 0, 2 * Math.PI); g.stroke();
      }
    }
  }
}
