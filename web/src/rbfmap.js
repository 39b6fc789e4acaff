// What the RBF network can reach (theory.md §3): Δ̂(e) = θ̂(t)ᵀξ(e) over the
// (e1, e2) plane for one loop, with the weights in force at the shared cursor's time,
// the centres as dots, the error path e(t) so far over it, and the true Δ(t) beside the
// colour scale. e1 = z1 = x1 − xd, e2 = x2 − ẋd = z2 + y − k1 z1 (Eqs. 15–17, 29), from
// the theory run's columns; the weights are its snapshots (theory.weights_every).
import { el } from './controls.js';
import { downloadBlob } from './charts.js';
import { figureShell, fitCanvas, plotCanvas, toolButton } from './figparts.js';
import { num as fmt, percent } from './format.js';

const N = 64; // map resolution per side

/** Δ̂ on an n1 × n2 grid (e1 fastest), as the core's WeightSnapshots::map. */
export function rbfMap(grid, w, s, [lo1, hi1, n1], [lo2, hi2, n2]) {
  const out = new Float64Array(n1 * n2);
  const k = grid.neurons;
  const inv = 1 / (2 * grid.width * grid.width);
  for (let j2 = 0; j2 < n2; j2++) {
    const e2 = n2 === 1 ? lo2 : lo2 + ((hi2 - lo2) * j2) / (n2 - 1);
    for (let j1 = 0; j1 < n1; j1++) {
      const e1 = n1 === 1 ? lo1 : lo1 + ((hi1 - lo1) * j1) / (n1 - 1);
      let v = 0;
      for (let j = 0; j < k; j++) {
        const d = grid.centres[j];
        v += w[s * k + j] * Math.exp(-((e1 - d[0]) ** 2 + (e2 - d[1]) ** 2) * inv);
      }
      out[j2 * n1 + j1] = v;
    }
  }
  return out;
}

// Diverging colour scale (blue < 0 < red), readable in grey too (lightness follows |v|).
const NEG = [33, 102, 172], POS = [178, 24, 43], MID = [247, 247, 247];
function colour(v, m) {
  const f = Math.max(-1, Math.min(1, v / m));
  const c = f < 0 ? NEG : POS;
  const a = Math.abs(f);
  return MID.map((x, i) => Math.round(x + (c[i] - x) * a));
}

const lastAtOrBefore = (a, t) => {
  let lo = 0, hi = a.length;
  while (lo < hi) { const m = (lo + hi) >> 1; if (a[m] <= t) lo = m + 1; else hi = m; }
  return Math.max(0, lo - 1);
};

export class RbfMapView {
  /** moveCursor(i) puts every chart's cursor at sample i; false when no chart is drawn. */
  constructor(def, parent, { axes, moveCursor }) {
    this.def = def;
    this.axes = axes;
    this.moveCursor = moveCursor;
    this.loop = 'z';
    this.idx = null;
    this.run = null;
    const id = def.id;
    const png = toolButton('png', 'PNG', 'PNG: save the RBF map as an image', () => this.savePng());
    ({ el: this.el } = figureShell(id, def.title, { className: 'figure theory', tools: [png] }));
    this.sel = el('select', { id: 'rbfmap-loop' }, ...axes.map((a) => el('option', { value: a.id, text: `${a.symbol} loop` })));
    this.sel.value = this.loop;
    this.sel.addEventListener('change', () => {
      if (!axes.some((a) => a.id === this.sel.value)) return; // only the listed loops
      this.loop = this.sel.value;
      this.prepare();
      this.draw();
    });
    this.time = el('input', { type: 'range', id: 'rbfmap-time', min: 0, max: 0, step: 1, value: 0, class: 'wide' });
    this.time.addEventListener('input', () => {
      const i = Math.round(Number(this.time.value));
      if (!Number.isInteger(i) || !this.run || i < 0 || i >= this.run.columns.t.length) return;
      if (!this.moveCursor(i)) this.setMarker(i); // every chart follows; without a chart drawn, just this view
    });
    this.canvas = plotCanvas({ className: 'rbfmap', label: 'Map of the RBF estimate over the error plane', focusable: false });
    this.canvas.dataset.chart = 'rbfmap';
    this.readout = el('p', { class: 'summary', id: 'rbfmap-readout', 'aria-live': 'polite' });
    this.el.append(
      el('div', { class: 'ctl-row select' }, el('label', { for: 'rbfmap-loop', text: 'Loop', class: 'ctl-label' }), this.sel),
      el('div', { class: 'ctl-row stack' }, el('label', { for: 'rbfmap-time', text: 'Time (moves the cursor of every chart; arrow keys step)' }), this.time),
      this.canvas, this.readout,
      el('p', { class: 'fig-note', text: 'Colour: Δ̂(e) with the weights θ̂ in force at the cursor time (snapshots every few samples). Dots: the centres d_j; e is “outside the network’s reach” where every Gaussian is below 0.01. Line: the error path e(t) up to the cursor; ring: e at the cursor. Beside the colour bar: Δ̂ at e(t) and the true Δ(t).' }));
    parent.append(this.el);
    this.w = 560;
    new ResizeObserver((en) => { this.w = Math.max(300, Math.min(760, Math.floor(en[0].contentRect.width))); this.draw(); }).observe(this.el);
  }

  update(runs) {
    const r = runs.find((x) => x.theory?.weights);
    this.run = r ?? null;
    if (!r) {
      this.readout.textContent = runs.some((x) => x.theory) ? 'No weight snapshots for this run.' : 'The RBF network exists only in “Proposed”: select it.';
      this.draw();
      return null;
    }
    this.time.max = String(r.columns.t.length - 1);
    this.prepare();
    this.draw();
    this.canvas.dataset.points = String(r.columns.t.length);
    return { rbfmap: r.columns.t.length };
  }

  /** The loop's error path, plane extent and colour scale (fixed while scrubbing). */
  prepare() {
    const r = this.run;
    if (!r) return;
    const a = this.loop;
    const c = r.columns;
    const k1 = r.config.controller.proposed.gains[a].k1;
    const n = c.t.length;
    const e1 = new Float64Array(n), e2 = new Float64Array(n);
    for (let i = 0; i < n; i++) {
      e1[i] = c[a][i] - c[`${a}_ref`][i];
      e2[i] = c[`z2_${a}`][i] + c[`filter_err_${a}`][i] - k1 * e1[i];
    }
    const { grid, loops, t } = r.theory.weights;
    const w = grid.width;
    let lo1 = Infinity, hi1 = -Infinity, lo2 = Infinity, hi2 = -Infinity;
    for (const d of grid.centres) { lo1 = Math.min(lo1, d[0] - w); hi1 = Math.max(hi1, d[0] + w); lo2 = Math.min(lo2, d[1] - w); hi2 = Math.max(hi2, d[1] + w); }
    // The path widens the plane, up to four times the centres' box.
    const cap = (lo, hi, v) => Math.max(lo - 1.5 * (hi - lo), Math.min(hi + 1.5 * (hi - lo), v));
    let p1 = [lo1, hi1], p2 = [lo2, hi2];
    for (let i = 0; i < n; i++) {
      if (Number.isFinite(e1[i])) p1 = [Math.min(p1[0], cap(lo1, hi1, e1[i])), Math.max(p1[1], cap(lo1, hi1, e1[i]))];
      if (Number.isFinite(e2[i])) p2 = [Math.min(p2[0], cap(lo2, hi2, e2[i])), Math.max(p2[1], cap(lo2, hi2, e2[i]))];
    }
    // Colour scale: the largest |Δ̂| on a coarse grid over every tenth snapshot, and |Δ|.
    let m = 0;
    const coarse = [[...p1, 12], [...p2, 12]];
    for (let s = 0; s < t.length; s += Math.max(1, Math.floor(t.length / 60))) for (const v of rbfMap(grid, loops[a], s, ...coarse)) m = Math.max(m, Math.abs(v));
    for (const v of c[`delta_${a}`]) if (Number.isFinite(v)) m = Math.max(m, Math.abs(v));
    this.geo = { e1, e2, p1, p2, scale: m > 0 ? m : 1 };
    this.mapKey = null;
  }

  setMarker(idx) {
    if (idx == null || idx === this.idx) return; // the map stays at the last cursor time
    this.idx = idx;
    if (this.run) this.draw(); // the map is recomputed only when the snapshot changes
  }

  draw() {
    const W = this.w, H = Math.round(Math.min(460, W * 0.72));
    const g = fitCanvas(this.canvas, W, H);
    g.fillStyle = '#fff';
    g.fillRect(0, 0, W, H);
    const r = this.run;
    if (!r || !this.geo) return;
    const a = this.axes.find((x) => x.id === this.loop);
    const c = r.columns;
    const n = c.t.length;
    const i = Math.min(n - 1, this.idx ?? n - 1);
    const { grid, loops, t: times } = r.theory.weights;
    const s = lastAtOrBefore(times, c.t[i]);
    const { e1, e2, p1, p2, scale } = this.geo;
    const box = { x: 62, y: 12, w: W - 62 - 130, h: H - 12 - 46 };
    if (this.mapKey !== `${this.loop}|${s}`) {
      this.map = rbfMap(grid, loops[this.loop], s, [...p1, N], [...p2, N]);
      this.mapKey = `${this.loop}|${s}`;
      const img = new ImageData(N, N);
      for (let j2 = 0; j2 < N; j2++) for (let j1 = 0; j1 < N; j1++) {
        const [R, G, B] = colour(this.map[j2 * N + j1], scale);
        const o = ((N - 1 - j2) * N + j1) * 4; // e2 upwards
        img.data[o] = R; img.data[o + 1] = G; img.data[o + 2] = B; img.data[o + 3] = 255;
      }
      this.img = img;
      this.tile ??= document.createElement('canvas');
      this.tile.width = N; this.tile.height = N;
      this.tile.getContext('2d').putImageData(img, 0, 0);
    }
    g.imageSmoothingEnabled = true;
    g.drawImage(this.tile, box.x, box.y, box.w, box.h);
    const X = (v) => box.x + ((v - p1[0]) / (p1[1] - p1[0])) * box.w;
    const Y = (v) => box.y + box.h - ((v - p2[0]) / (p2[1] - p2[0])) * box.h;
    g.strokeStyle = '#555';
    g.lineWidth = 1;
    g.strokeRect(box.x, box.y, box.w, box.h);
    // Centres.
    g.fillStyle = '#111';
    for (const d of grid.centres) { g.beginPath(); g.arc(X(d[0]), Y(d[1]), 2.5, 0, 2 * Math.PI); g.fill(); }
    // Error path so far, clipped to the plane.
    g.save();
    g.beginPath(); g.rect(box.x, box.y, box.w, box.h); g.clip();
    g.strokeStyle = '#111'; g.lineWidth = 1.5;
    g.beginPath();
    const stride = Math.max(1, Math.floor(n / 2000));
    for (let k = 0; k <= i; k += stride) { if (k === 0) g.moveTo(X(e1[k]), Y(e2[k])); else g.lineTo(X(e1[k]), Y(e2[k])); }
    g.lineTo(X(e1[i]), Y(e2[i]));
    g.stroke();
    g.strokeStyle = '#fff'; g.lineWidth = 4;
    g.beginPath(); g.arc(X(e1[i]), Y(e2[i]), 6, 0, 2 * Math.PI); g.stroke();
    g.strokeStyle = '#111'; g.lineWidth = 2;
    g.beginPath(); g.arc(X(e1[i]), Y(e2[i]), 6, 0, 2 * Math.PI); g.stroke();
    g.restore();
    // Axes.
    g.fillStyle = '#111';
    g.font = '13px system-ui, sans-serif';
    g.textAlign = 'center';
    for (const v of [p1[0], (p1[0] + p1[1]) / 2, p1[1]]) g.fillText(fmt(v, 2), X(v), box.y + box.h + 16);
    g.fillText(`e1 = ${a.symbol} − ${a.symbol}d (${a.unit})`, box.x + box.w / 2, box.y + box.h + 36);
    g.textAlign = 'right';
    for (const v of [p2[0], (p2[0] + p2[1]) / 2, p2[1]]) g.fillText(fmt(v, 2), box.x - 4, Y(v) + 4);
    g.save();
    g.translate(14, box.y + box.h / 2);
    g.rotate(-Math.PI / 2);
    g.textAlign = 'center';
    g.fillText(`e2 = x2 − ẋd, the rate error (${a.unit}/s)`, 0, 0);
    g.restore();
    // Colour bar with Δ̂(e(t)) and the true Δ(t) beside it.
    const bx = box.x + box.w + 16, bw = 16;
    for (let k = 0; k < box.h; k++) {
      const [R, G, B] = colour(scale * (1 - (2 * k) / box.h), scale);
      g.fillStyle = `rgb(${R},${G},${B})`;
      g.fillRect(bx, box.y + k, bw, 1);
    }
    g.strokeStyle = '#555'; g.lineWidth = 1;
    g.strokeRect(bx, box.y, bw, box.h);
    const BY = (v) => box.y + ((scale - Math.max(-scale, Math.min(scale, v))) / (2 * scale)) * box.h;
    g.fillStyle = '#111';
    g.textAlign = 'left';
    for (const v of [scale, 0, -scale]) g.fillText(fmt(v, 2), bx + bw + 4, BY(v) + 4);
    const dhat = rbfMap(grid, loops[this.loop], s, [e1[i], e1[i], 1], [e2[i], e2[i], 1])[0];
    const delta = c[`delta_${this.loop}`][i];
    const tick = (v, label, dash) => {
      if (!Number.isFinite(v)) return;
      g.setLineDash(dash);
      g.strokeStyle = '#111'; g.lineWidth = 2;
      g.beginPath(); g.moveTo(bx - 6, BY(v)); g.lineTo(bx + bw + 6, BY(v)); g.stroke();
      g.setLineDash([]);
      g.fillText(label, bx + bw + 40, BY(v) + 4);
    };
    tick(delta, 'Δ(t)', [4, 3]);
    tick(dhat, 'Δ̂(e(t))', []);
    const reach = r.theory.stability?.loops[this.loop]?.outside_reach;
    this.readout.textContent = `${a.symbol} loop at t = ${fmt(c.t[i], 4)} s (weights of t = ${fmt(times[s], 4)} s): e = (${fmt(e1[i])}, ${fmt(e2[i])}), Δ̂(e) ≈ ${fmt(dhat)}, true Δ = ${fmt(delta)}.`
      + (reach == null ? '' : ` Over the run, the error spends ${percent(reach)} of the time outside the network’s reach on this loop.`);
    this.canvas.dataset.t = String(c.t[i]);
    this.canvas.dataset.snapshot = String(s);
    if (document.activeElement !== this.time) this.time.value = String(i);
  }

  async savePng(download = true) {
    this.flush();
    const blob = await new Promise((ok) => this.canvas.toBlob(ok, 'image/png'));
    if (download) downloadBlob(blob, 'rotorlab-rbfmap.png');
    return blob;
  }
}

