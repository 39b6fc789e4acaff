// The time-plot figures: one uPlot per chart, several charts per figure, every
// cursor synchronised. Series come straight from the worker's Float64Arrays.
import uPlot from '../vendor/uPlot.esm.js';

// Colour-blind-safe, dark enough for white backgrounds and projectors.
export const CTL_COLOURS = {
  proposed: '#0050a0',
  'proposed-no-rbf': '#a0307f',
  backstepping: '#007a55',
  lqr: '#b35c00',
  pd: '#c4261d',
};
const AXIS_COLOURS = { x: '#c4261d', y: '#007a55', z: '#0050a0', phi: '#b35c00', theta: '#7a3fa0', psi: '#1f7f8f' };
const REF = '#111111';
const DASH = [7, 5];
const DOT = [2, 4];
export const DOF_LABEL = { x: 'x', y: 'y', z: 'z', phi: 'φ', theta: 'θ', psi: 'ψ' };
const isProposed = (run) => run.ctl === 'proposed' || run.ctl === 'proposed-no-rbf';
const rbfRun = (runs) => runs.find((r) => r.ctl === 'proposed' && r.config.controller.proposed.rbf);

// A series: { label, stroke, width, dash, col (column name) | data (array), run }
const ctlSeries = (runs, col, extra = {}) =>
  runs.map((r) => ({ label: r.label, stroke: CTL_COLOURS[r.ctl], width: 2, run: r, col, ...extra }));
const refSeries = (runs, col, label = 'reference') => ({ label, stroke: REF, width: 1.5, dash: DASH, run: runs[0], col });
const constSeries = (runs, value, label) => ({
  label, stroke: '#555', width: 1.5, dash: DOT, data: new Float64Array(runs[0].rows).fill(value),
});

/** Figure definitions: id → { title, charts: [{ id, y, series(runs) }], placeholder(runs) }. */
export const FIGURES = {
  position: {
    title: 'Position against the reference (Figs. 3, 5)',
    charts: ['x', 'y', 'z'].map((d) => ({
      id: `pos-${d}`, y: `${d} (m)`,
      series: (runs) => [refSeries(runs, `${d}_ref`, 'reference xd, yd, zd'), ...ctlSeries(runs, d)],
    })),
  },
  attitude: {
    title: 'Attitude against the commands φd, θd, ψd (Figs. 4, 6)',
    note: 'φd and θd come from each controller’s outer loop (Eq. 7), so each run has its own (dashed).',
    charts: ['phi', 'theta', 'psi'].map((d) => ({
      id: `att-${d}`, y: `${DOF_LABEL[d]} (rad)`,
      series: (runs) => (d === 'psi'
        ? [refSeries(runs, 'psi_ref', 'reference ψd'), ...ctlSeries(runs, d)]
        : [...ctlSeries(runs, `${d}_ref`, { dash: DASH, width: 1.5, label: (r) => `${r.label}: its φd, θd` }), ...ctlSeries(runs, d)]),
    })),
  },
  thrust: {
    title: 'Thrust U1, commanded (dashed) and applied, and λz (Figs. 9, 10)',
    charts: [
      {
        id: 'u1', y: 'U1 (N)',
        series: (runs) => [
          constSeries(runs, runs[0].config.limits.u1.max, `limit ${runs[0].config.limits.u1.max} N`),
          ...ctlSeries(runs, 'u1_cmd', { dash: DASH, width: 1.5, label: (r) => `${r.label} commanded` }),
          ...ctlSeries(runs, 'u1', { label: (r) => `${r.label} applied` }),
        ],
      },
      {
        id: 'lam-z', y: 'λz',
        series: (runs) => ctlSeries(runs.filter(isProposed), 'lam_z', { label: (r) => `λz ${r.label}` }),
        empty: 'λ exists only in the proposed controller: select “Proposed”.',
      },
    ],
  },
  torques: {
    title: 'Torques U2, U3, U4, commanded (dashed) and applied',
    charts: [['u2', 'U2 (N·m)'], ['u3', 'U3 (N·m)'], ['u4', 'U4 (N·m)']].map(([c, y]) => ({
      id: c, y,
      series: (runs) => [
        ...ctlSeries(runs, `${c}_cmd`, { dash: DASH, width: 1.5, label: (r) => `${r.label} commanded` }),
        ...ctlSeries(runs, c, { label: (r) => `${r.label} applied` }),
      ],
    })),
  },
  rbf: {
    title: 'RBF estimate Δ̂ (solid) against the true disturbance Δ (dashed) (Fig. 8)',
    charts: [['rbf-pos', ['x', 'y', 'z'], 'Δ (m/s²)'], ['rbf-att', ['phi', 'theta', 'psi'], 'Δ (rad/s²)']].map(([id, dofs, y]) => ({
      id, y,
      series: (runs) => {
        const r = rbfRun(runs);
        if (!r) return [];
        return dofs.flatMap((d) => [
          { label: `Δ̂ ${DOF_LABEL[d]}`, stroke: AXIS_COLOURS[d], width: 2, run: r, col: `dhat_${d}` },
          { label: `Δ ${DOF_LABEL[d]}`, stroke: AXIS_COLOURS[d], width: 1.5, dash: DASH, run: r, col: `delta_${d}` },
        ]);
      },
      empty: 'The estimate exists only in “Proposed” with the RBF on.',
    })),
  },
  theta: {
    title: 'Norm of the RBF weights ‖θ̂‖ per loop (Fig. 7)',
    charts: [{
      id: 'theta-norm', y: '‖θ̂‖',
      series: (runs) => {
        const r = rbfRun(runs);
        return r ? Object.keys(AXIS_COLOURS).map((d) => ({ label: `‖θ̂‖ ${DOF_LABEL[d]}`, stroke: AXIS_COLOURS[d], width: 2, run: r, col: `theta_norm_${d}` })) : [];
      },
      empty: 'The RBF weights exist only in “Proposed” with the RBF on.',
    }],
  },
};

const FONT = '14px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';
const LABEL_FONT = 'bold 14px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';
const measureCtx = typeof document !== 'undefined' ? document.createElement('canvas').getContext('2d') : null;

// y-axis width that fits its tick labels.
function axisSize(self, values, axisIdx, cycleNum) {
  const axis = self.axes[axisIdx];
  if (cycleNum > 1) return axis._size;
  let size = axis.ticks.size + axis.gap + 22;
  measureCtx.font = FONT;
  const longest = (values ?? []).reduce((a, v) => (String(v).length > a.length ? String(v) : a), '');
  return Math.ceil(size + measureCtx.measureText(longest).width);
}

const axisStyle = { font: FONT, labelFont: LABEL_FONT, stroke: '#111', grid: { stroke: '#dcdcdc', width: 1 }, ticks: { stroke: '#999', width: 1 } };

let syncing = false;
const allCharts = new Set();

// Figures off screen are redrawn when they scroll into view (or when idle), so a
// change redraws what is visible first.
const lazyFigures = new Map();
const io = typeof IntersectionObserver === 'undefined' ? null : new IntersectionObserver((entries) => {
  for (const e of entries) {
    const f = lazyFigures.get(e.target);
    if (!f) continue;
    f.visible = e.isIntersecting;
    if (f.visible) f.flush();
  }
}, { rootMargin: '40px' });

/** Gives `fig` (with .el, .update(runs) → points, .onDrawn) setRuns/flush. */
export function makeLazy(fig) {
  fig.visible = null; // unknown until the observer reports: draw
  fig.pending = null;
  fig.setRuns = (runs) => {
    fig.pending = runs;
    return fig.visible !== false ? fig.flush() : null;
  };
  fig.flush = () => {
    if (!fig.pending) return null;
    const runs = fig.pending;
    fig.pending = null;
    const points = fig.update(runs);
    fig.onDrawn?.(points);
    return points;
  };
  lazyFigures.set(fig.el, fig);
  io?.observe(fig.el);
  if (!io) fig.visible = true;
}

const num = (v) => (Math.abs(v) >= 1e4 || (v !== 0 && Math.abs(v) < 1e-3) ? v.toExponential(3) : v.toPrecision(4));

/** Writes t and each series' value at the cursor into `el` (hidden off the plot). */
function showReadout(el, u) {
  const i = u.cursor.idx;
  if (i == null || !u.data[0] || i >= u.data[0].length) {
    el.hidden = true;
    return;
  }
  const parts = [`t = ${num(u.data[0][i])} s`];
  for (let k = 1; k < u.series.length; k++) {
    const v = u.data[k]?.[i];
    if (v != null && Number.isFinite(v)) parts.push(`${u.series[k].label} ${num(v)}`);
  }
  el.textContent = parts.join(' · ');
  el.hidden = false;
}

/** One figure: a section with a title, a legend and its charts. */
export class Figure {
  constructor(id, def, parent, { height = 170, onCursor, onDrawn } = {}) {
    this.id = id;
    this.onDrawn = onDrawn;
    this.def = def;
    this.height = height;
    this.onCursor = onCursor;
    this.el = document.createElement('section');
    this.el.className = 'figure';
    this.el.id = `fig-${id}`;
    this.el.setAttribute('aria-labelledby', `fig-${id}-title`);
    const head = document.createElement('div');
    head.className = 'fig-head';
    const h = document.createElement('h2');
    h.id = `fig-${id}-title`;
    h.textContent = def.title;
    const button = (cls, text, label, fn) => {
      const b = document.createElement('button');
      b.type = 'button';
      b.className = `small ${cls}`;
      b.textContent = text;
      b.setAttribute('aria-label', label);
      b.title = label;
      b.addEventListener('click', fn);
      return b;
    };
    // Keyboard (and touch) zoom in time; every plot follows, as with a drag.
    const tools = document.createElement('div');
    tools.className = 'fig-tools';
    tools.append(
      button('zoom-in', '+', 'Zoom in on time (every plot follows)', () => this.zoom(0.5)),
      button('zoom-out', '−', 'Zoom out in time', () => this.zoom(2)),
      button('zoom-reset', 'Full', 'Show the whole time range', () => this.zoom(Infinity)),
    );
    this.png = button('png', 'PNG', `Save “${def.title}” as PNG`, () => this.savePng());
    tools.append(this.png);
    head.append(h, tools);
    this.legend = document.createElement('ul');
    this.legend.className = 'legend';
    this.legend.setAttribute('aria-label', 'Legend');
    this.el.append(head, this.legend);
    if (def.note) {
      const p = document.createElement('p');
      p.className = 'fig-note';
      p.textContent = def.note;
      this.el.append(p);
    }
    this.slots = def.charts.map((c) => {
      const box = document.createElement('div');
      box.className = 'chart';
      box.dataset.chart = c.id;
      box.setAttribute('role', 'img');
      box.setAttribute('aria-label', `${c.y} against time t (s)`);
      const empty = document.createElement('p');
      empty.className = 'placeholder';
      empty.hidden = true;
      // The values under the cursor (every chart follows one cursor).
      const readout = document.createElement('p');
      readout.className = 'readout';
      readout.hidden = true;
      box.append(empty, readout);
      this.el.append(box);
      return { def: c, box, empty, readout, plot: null, sig: '', points: 0 };
    });
    parent.append(this.el);
    this.w = null;
    this.ro = new ResizeObserver((entries) => {
      this.w = Math.max(240, Math.floor(entries[0].contentRect.width));
      this.resize();
    });
    this.ro.observe(this.el);
    this.legendSig = '';
    makeLazy(this);
  }

  // Cached from the ResizeObserver, so drawing never forces a layout.
  width() {
    if (this.w === null) this.w = Math.max(240, Math.floor(this.el.getBoundingClientRect().width - 18));
    return this.w;
  }

  setHeight(h) {
    this.height = h;
    this.resize();
  }

  // The bottom chart also holds the time axis label.
  heightOf(i) {
    return this.height + (i === this.slots.length - 1 ? 34 : 0);
  }

  resize() {
    const w = this.width();
    this.slots.forEach((s, i) => {
      if (s.plot && (s.plot.width !== w || s.plot.height !== this.heightOf(i))) s.plot.setSize({ width: w, height: this.heightOf(i) });
    });
  }

  /** Draws the runs; returns the number of points per chart. */
  update(runs) {
    const legend = new Map();
    let w;
    this.slots.forEach((s, i) => {
      const list = runs.length ? s.def.series(runs) : [];
      for (const ser of list) {
        ser.label = typeof ser.label === 'function' ? ser.label(ser.run) : ser.label;
        ser.data = ser.data ?? ser.run.columns[ser.col];
      }
      if (!list.length) {
        if (!s.plot && !s.empty.hidden) return;
        s.plot?.destroy();
        allCharts.delete(s.plot);
        s.plot = null;
        s.sig = '';
        s.points = 0;
        s.empty.textContent = s.def.empty ?? 'No data.';
        s.empty.hidden = false;
        return;
      }
      s.empty.hidden = true;
      for (const ser of list) {
        const k = ser.label.replace(/ (commanded|applied)$/, '') + (ser.dash ? '|d' : '');
        if (!legend.has(k)) legend.set(k, ser);
      }
      const rows = Math.max(...list.map((ser) => ser.data.length));
      const t = runs.reduce((a, r) => (r.columns.t.length > a.length ? r.columns.t : a), runs[0].columns.t);
      // Runs cut short by divergence are padded with gaps.
      const data = [t, ...list.map((ser) => (ser.data.length === rows ? ser.data : pad(ser.data, rows)))];
      const sig = list.map((ser) => `${ser.label}|${ser.stroke}|${ser.dash}`).join(';');
      if (s.plot && s.sig === sig) {
        s.plot.setData(data);
      } else {
        s.plot?.destroy();
        allCharts.delete(s.plot);
        s.sig = sig;
        w ??= this.width();
        s.plot = new uPlot(this.options(s, list, w, this.heightOf(i), i === this.slots.length - 1), data, s.box);
        allCharts.add(s.plot);
      }
      s.points = t.length;
    });
    this.renderLegend([...legend.values()]);
    return Object.fromEntries(this.slots.map((s) => [s.def.id, s.points]));
  }

  renderLegend(list) {
    const sig = list.map((ser) => `${ser.label}|${ser.stroke}|${ser.dash}`).join(';');
    if (sig === this.legendSig) return;
    this.legendSig = sig;
    this.legend.replaceChildren(...list.map((ser) => {
      const li = document.createElement('li');
      const sw = document.createElement('span');
      sw.className = 'swatch';
      sw.style.borderTopColor = ser.stroke;
      sw.style.borderTopStyle = ser.dash ? (ser.dash === DOT ? 'dotted' : 'dashed') : 'solid';
      li.append(sw, document.createTextNode(ser.label.replace(/ applied$/, '')));
      return li;
    }));
  }

  options(slot, list, width, height, last) {
    const fig = this;
    const def = slot.def;
    return {
      width,
      height,
      legend: { show: false },
      cursor: { sync: { key: 'rotorlab' }, drag: { x: true, y: false }, points: { size: 7 } },
      scales: { x: { time: false } },
      axes: [
        { ...axisStyle, label: last ? 't (s)' : undefined, labelSize: last ? 24 : 0, size: last ? 40 : 30 },
        { ...axisStyle, label: def.y, labelSize: 22, size: axisSize },
      ],
      series: [{ label: 't' }, ...list.map((ser) => ({ label: ser.label, stroke: ser.stroke, width: ser.width, dash: ser.dash, points: { show: false } }))],
      hooks: {
        setScale: [(u, key) => {
          if (key !== 'x' || syncing) return;
          syncing = true;
          const { min, max } = u.scales.x;
          for (const o of allCharts) if (o !== u && o.scales.x.min !== min) o.setScale('x', { min, max });
          syncing = false;
        }],
        setCursor: [(u) => {
          showReadout(slot.readout, u);
          fig.onCursor?.(u.cursor.idx);
        }],
      },
    };
  }

  /** Scales the time window by `f` about its middle (Infinity: the whole run), within the run. */
  zoom(f) {
    this.flush();
    const u = this.slots.find((s) => s.plot)?.plot;
    if (!u) return;
    const t = u.data[0];
    const t0 = t[0];
    const t1 = t[t.length - 1];
    let { min, max } = u.scales.x;
    if (!Number.isFinite(f)) {
      [min, max] = [t0, t1];
    } else {
      const mid = (min + max) / 2;
      const half = Math.min(((max - min) * f) / 2, (t1 - t0) / 2);
      [min, max] = [mid - half, mid + half];
      if (min < t0) [min, max] = [t0, max + t0 - min];
      if (max > t1) [min, max] = [min - (max - t1), t1];
    }
    u.setScale('x', { min, max });
  }

  /** The figure's charts stacked into one PNG, with its title and legend. */
  async savePng(download = true) {
    this.flush();
    const plots = this.slots.map((s) => s.plot).filter(Boolean);
    if (!plots.length) return null;
    const ratio = plots[0].ctx.canvas.width / plots[0].width;
    const w = Math.max(...plots.map((p) => p.ctx.canvas.width));
    const head = Math.round(64 * ratio);
    const c = document.createElement('canvas');
    c.width = w;
    c.height = head + plots.reduce((a, p) => a + p.ctx.canvas.height, 0);
    const g = c.getContext('2d');
    g.fillStyle = '#fff';
    g.fillRect(0, 0, c.width, c.height);
    g.fillStyle = '#111';
    g.font = `bold ${Math.round(16 * ratio)}px system-ui, sans-serif`;
    g.fillText(this.def.title, 8 * ratio, 22 * ratio);
    let x = 8 * ratio;
    g.font = `${Math.round(13 * ratio)}px system-ui, sans-serif`;
    for (const li of this.legend.children) {
      const sw = li.firstChild;
      g.strokeStyle = sw.style.borderTopColor;
      g.lineWidth = 3 * ratio;
      g.setLineDash(sw.style.borderTopStyle === 'solid' ? [] : [6 * ratio, 4 * ratio]);
      g.beginPath();
      g.moveTo(x, 44 * ratio);
      g.lineTo(x + 22 * ratio, 44 * ratio);
      g.stroke();
      x += 28 * ratio;
      g.fillText(li.textContent, x, 49 * ratio);
      x += g.measureText(li.textContent).width + 16 * ratio;
    }
    let y = head;
    for (const p of plots) {
      g.drawImage(p.ctx.canvas, 0, y);
      y += p.ctx.canvas.height;
    }
    const blob = await new Promise((ok) => c.toBlob(ok, 'image/png'));
    if (download) downloadBlob(blob, `rotorlab-${this.id}.png`);
    return blob;
  }
}

function pad(a, n) {
  const out = new Array(n).fill(null);
  for (let i = 0; i < a.length; i++) out[i] = a[i];
  return out;
}

export function downloadBlob(blob, name) {
  const url = URL.createObjectURL(blob);
  const a = document.createElement('a');
  a.href = url;
  a.download = name;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}
