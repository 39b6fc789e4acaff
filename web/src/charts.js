// The time figures (defined in figures.js): one uPlot per chart, several charts per
// figure, every cursor synchronised. Series come straight from the worker's Float64Arrays.
import uPlot from '../vendor/uPlot.esm.js';
import { figureShell, legendAndSummary, onKeys, tableView, toolButton } from './figparts.js';
import { num } from './format.js';
import { dataTable, drawMarker, drawMarkers, swatch } from './readable.js';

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

/**
 * What the figures of one page share, owned by the front end's core (core.js): the
 * charts of each sync key (zoom and cursor follow within one key), the observer that
 * tells a figure, and each chart of a time figure, whether it is on screen, and the
 * charts whose newest data waits until they come into view or the page is idle. So a
 * change draws only what is on screen; whatever waits carries `data-stale` (and its
 * figure `aria-busy`), which the page shows, so no figure shows older data than the
 * controls without saying so.
 */
export class ChartContext {
  constructor() {
    this.syncing = false; // a zoom being passed on to the other charts of its key
    this.chartsOf = new Map(); // sync key → its charts
    this.watched = new Map(); // element → (onScreen, time) => void
    this.later = new Set(); // () => void: draws a chart off screen whose newest data waits
    this.io = typeof IntersectionObserver === 'undefined' ? null : new IntersectionObserver((entries) => {
      for (const e of entries) this.watched.get(e.target)?.(e.isIntersecting, e.time);
    }, { rootMargin: `${MARGIN}px` });
  }

  /** Calls `onScreen(boolean, time)` whenever `el` comes into view or leaves it (`time`: when the observer saw it,
   * performance.now(); at once with true, without an observer). */
  watch(el, onScreen) {
    this.watched.set(el, onScreen);
    if (this.io) this.io.observe(el);
    else onScreen(true);
  }

  /** After `el` was measured by hand: the observer starts again from a fresh first report,
   * since it reports only changes from what it last saw, which the measurement may contradict. */
  rewatch(el) {
    if (!this.io) return;
    this.io.unobserve(el);
    this.io.observe(el);
  }

  /** The charts of sync key `key`. */
  group(key) {
    if (!this.chartsOf.has(key)) this.chartsOf.set(key, new Set());
    return this.chartsOf.get(key);
  }

  /** Gives `fig` (with .el and .update(runs) → points per chart) setRuns/flush; returns it. */
  makeLazy(fig) {
    fig.visible = null; // unknown until the observer reports: measured then (onScreen)
    fig.pending = null;
    fig.setRuns = (runs) => {
      fig.pending = runs;
      if ((fig.visible ?? onScreen(fig.el)) !== false) return fig.flush();
      stale(fig.el, true, true);
      return null;
    };
    fig.flush = () => {
      if (!fig.pending) return null;
      const runs = fig.pending;
      fig.pending = null;
      stale(fig.el, false, true);
      return fig.update(runs);
    };
    this.watch(fig.el, (on) => {
      fig.visible = on;
      if (on) fig.flush();
    });
    return fig;
  }

  /**
   * The page's idle drawing of what waits off screen (`views`: every view of the page,
   * lazy): once no call has come for `quiet` ms, one figure with runs waiting or one
   * chart per step, as many steps per idle callback as fit in `slice` ms (at least
   * one). busy() true: a newer run is on its way, and its draw calls this again.
   * @param {{ pending: object|null, flush: () => void }[]} views
   * @param {() => boolean} busy
   * @returns {() => void} call after each draw
   */
  idleFlusher(views, busy, { quiet = 600, slice = 4 } = {}) {
    let timer = null;
    const step = () => {
      const v = views.find((x) => x.pending && x.el?.isConnected !== false); // a figure taken out of the page waits
      if (v) return v.flush(), true;
      const draw = this.later.values().next().value;
      if (!draw) return false;
      draw();
      return true;
    };
    const idle = (deadline) => {
      if (busy()) return;
      const t0 = performance.now();
      let last = 0;
      let more = true;
      do {
        const t = performance.now();
        more = step();
        last = performance.now() - t;
      } while (more && performance.now() - t0 + last <= slice && deadline.timeRemaining() > last);
      if (more) timer = setTimeout(() => whenIdle(idle, { timeout: 1000 }), 0);
    };
    return () => {
      clearTimeout(timer);
      timer = setTimeout(() => whenIdle(idle, { timeout: 1000 }), quiet);
    };
  }

  /** Puts the shared cursor of the charts under `sync` at sample `idx`; false if none is drawn. */
  moveCursor(idx, sync = 'rotorlab') {
    const u = [...this.group(sync)].find((p) => p.root.isConnected && p.data[0]?.length > idx);
    if (!u) return false;
    const t = u.data[0][idx];
    const { min, max } = u.scales.x;
    if (t < min || t > max) u.setScale('x', { min: Math.max(u.data[0][0], t - (max - min) / 2), max: Math.max(u.data[0][0], t - (max - min) / 2) + (max - min) });
    const y = u.data.slice(1).find((a) => a[idx] != null);
    u.setCursor({ left: u.valToPos(t, 'x'), top: y ? u.valToPos(y[idx], 'y') : u.bbox.height / (devicePixelRatio || 1) / 2 });
    return true;
  }
}

/** requestIdleCallback, or where a browser has none (Safari), a task soon after with a 4-ms budget. */
export const whenIdle = (fn, opts) => (typeof requestIdleCallback === 'function'
  ? requestIdleCallback(fn, opts)
  : setTimeout(() => { const t0 = performance.now(); fn({ didTimeout: false, timeRemaining: () => Math.max(0, 4 - (performance.now() - t0)) }); }, 1));

// Whether `el` is within the observer's margin of the viewport: for a draw before the observer's first report.
const MARGIN = 40;
function onScreen(el) {
  if (typeof IntersectionObserver === 'undefined') return true;
  const r = el.getBoundingClientRect();
  return r.bottom >= -MARGIN && r.top <= innerHeight + MARGIN && r.right >= -MARGIN && r.left <= innerWidth + MARGIN && (r.width > 0 || r.height > 0);
}

/** Marks `el` as showing data older than the controls (data-stale; on a figure, aria-busy too), or not. */
export function stale(el, on, figure = false) {
  if (on === ('stale' in el.dataset)) return;
  if (on) el.dataset.stale = '';
  else delete el.dataset.stale;
  if (figure) el.setAttribute('aria-busy', String(on));
}

/** Whether columns `x` and `y` hold the same values (Object.is). */
function sameColumn(x, y) {
  if (x === y) return true;
  if (!x || !y || x.length !== y.length) return false;
  for (let i = 0; i < x.length; i++) if (!Object.is(x[i], y[i])) return false;
  return true;
}

/**
 * uPlot data `next`, with each column that holds the same values as `drawn`'s replaced
 * by `drawn`'s own array (so keptLinear knows its line is unchanged); `drawn` itself
 * when every column is the same.
 */
function keepSame(drawn, next) {
  let same = drawn.length === next.length;
  const data = next.map((col, k) => {
    if (sameColumn(drawn[k], col)) return drawn[k];
    same = false;
    return col;
  });
  return same ? drawn : data;
}

/**
 * A series' line paths, from uPlot's own builder (the one it uses by default), kept
 * while everything they are built from is the same: the time and value arrays (the
 * same arrays: keepSame), the window drawn, both scales, the plot box and the pixel
 * ratio and size it is drawn at (the builder thins a dense line by pixel). uPlot
 * rebuilds every series' paths on setData, so without this a change of one controller
 * would rebuild the unchanged lines of the others too. The kept paths are the ones the
 * builder would return, so the pixels are the same.
 */
function keptLinear() {
  const build = uPlot.paths.linear();
  let kept = null;
  const paths = (u, i, i0, i1) => {
    const x = u.scales.x, y = u.scales[u.series[i].scale], b = u.bbox;
    const key = [u.data[0], u.data[i], i0, i1, x.min, x.max, y.min, y.max, b.left, b.top, b.width, b.height, devicePixelRatio, u.width, u.height];
    paths.kept = !!kept?.key.every((v, j) => v === key[j]); // whether the last draw kept them (for tests)
    if (!paths.kept) kept = { key, paths: build(u, i, i0, i1) };
    return kept.paths;
  };
  return paths;
}

/** Writes t and each series' value at the cursor into `el` (hidden off the plot). */
function showReadout(el, u) {
  const i = u.cursor.idx;
  if (i == null || !u.data[0] || i >= u.data[0].length) {
    el.hidden = true;
    return;
  }
  const parts = [`t = ${num(u.data[0][i], 4)} s`];
  for (let k = 1; k < u.series.length; k++) {
    const v = u.data[k]?.[i];
    if (v != null && Number.isFinite(v)) parts.push(`${u.series[k].label} ${num(v, 4)}`);
  }
  el.textContent = parts.join(' · ');
  el.hidden = false;
}

// Markers along a controller's line, about every 90 px, offset per series so that
// overlaid lines keep theirs apart.
function drawLineMarkers(u, list) {
  const g = u.ctx;
  const { left, top, width, height } = u.bbox;
  const t = u.data[0];
  const { min, max } = u.scales.x;
  const n = Math.max(2, Math.round(width / (90 * (devicePixelRatio || 1))));
  g.save();
  g.beginPath();
  g.rect(left, top, width, height);
  g.clip();
  list.forEach((ser, k) => {
    if (!ser.marker || !u.series[k + 1].show) return;
    const y = u.data[k + 1];
    const at = [];
    for (let m = 0; m < n; m++) {
      const i = lowerBound(t, min + ((max - min) * (m + 0.2 + 0.13 * (k % 5))) / n);
      if (i >= t.length || y[i] == null || !Number.isFinite(y[i])) continue;
      const px = u.valToPos(t[i], 'x', true);
      const py = u.valToPos(y[i], 'y', true);
      if (py < top || py > top + height) continue;
      at.push([px, py]);
    }
    drawMarkers(g, ser.marker, at, 4 * (devicePixelRatio || 1), ser.stroke, 1.6 * (devicePixelRatio || 1));
  });
  g.restore();
}

function lowerBound(a, v) {
  let lo = 0, hi = a.length;
  while (lo < hi) {
    const m = (lo + hi) >> 1;
    if (a[m] < v) lo = m + 1;
    else hi = m;
  }
  return lo;
}

/**
 * One time figure (an entry of figures.js): a section with a title, a legend, a
 * summary, its charts and its table view. Options: context (the page's ChartContext),
 * height (per chart), onCursor(idx), sync (the key whose charts share cursor and zoom),
 * describe(runs) → the summary. The views registry (views.js) makes it lazy.
 */
export class Figure {
  constructor(def, parent, { context, height = 170, onCursor, sync = 'rotorlab', describe }) {
    const id = def.id;
    this.id = id;
    this.def = def;
    this.height = height;
    this.onCursor = onCursor;
    this.sync = sync;
    this.context = context;
    this.charts = context.group(sync);
    this.describe = describe;
    this.runs = null;
    // Keyboard (and touch) zoom in time; every plot follows, as with a drag.
    this.png = toolButton('png', 'PNG', `PNG: save “${def.title}” as an image`, () => this.savePng());
    this.tableView = tableView({ id: `fig-${id}-table`, what: `“${def.title}”`, region: `${def.title}: table`, render: () => this.renderTable() });
    this.tableButton = this.tableView.button;
    this.table = this.tableView.table;
    ({ el: this.el } = figureShell(id, def.title, { tools: [
      toolButton('zoom-in', '+', 'Zoom in on time (every plot follows)', () => this.zoom(0.5)),
      toolButton('zoom-out', '−', 'Zoom out in time', () => this.zoom(2)),
      toolButton('zoom-reset', 'Full', 'Full: show the whole time range', () => this.zoom(Infinity)),
      this.tableButton, this.png,
    ] }));
    // The summary is announced politely after each re-simulation.
    ({ legend: this.legend, summary: this.summary } = legendAndSummary());
    this.el.append(this.legend, this.summary);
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
      // Focusable: the arrow keys move the cursor (every synced chart follows).
      box.tabIndex = 0;
      box.setAttribute('role', 'group');
      box.setAttribute('aria-label', `${c.y} against time t (s). Arrow keys move the cursor (Shift: faster), Home and End jump to the ends, Escape hides it.`);
      const empty = document.createElement('p');
      empty.className = 'placeholder';
      empty.hidden = true;
      // The values under the cursor (every chart follows one cursor).
      const readout = document.createElement('p');
      readout.className = 'readout';
      readout.hidden = true;
      box.append(empty, readout);
      this.el.append(box);
      // next: the newest data, until drawn (the chart off screen); visible: null until the observer reports
      // measuredAt: when update() last measured it (observer reports from before then are ignored)
      const slot = { def: c, box, empty, readout, plot: null, sig: '', points: 0, next: null, visible: null, measuredAt: -Infinity };
      slot.drawLater = () => this.drawSlot(slot);
      onKeys(box, (key, e) => this.key(slot, key, e.shiftKey));
      return slot;
    });
    this.slots.forEach((slot, i) => {
      slot.i = i;
      this.hold(slot);
      context.watch(slot.box, (on, time) => {
        // A report computed before the figure's first runs were placed is out of date.
        if (time < slot.measuredAt) return;
        slot.visible = on;
        if (!on) return;
        if (this.pending) this.flush(); // the figure's newest runs (views.js makes it lazy)
        else this.drawSlot(slot);
      });
    });
    // What the keyboard cursor reads, for screen readers (the mouse's readout stays silent).
    this.spoken = document.createElement('p');
    this.spoken.className = 'visually-hidden';
    this.spoken.setAttribute('aria-live', 'polite');
    this.el.append(this.spoken, this.table);
    parent.append(this.el);
    this.w = null;
    this.ro = new ResizeObserver((entries) => {
      this.w = Math.max(240, Math.floor(entries[0].contentRect.width));
      this.resize();
    });
    this.ro.observe(this.el);
    this.legendSig = '';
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

  /**
   * Holds chart `s`'s height on its box (none while it shows, or will show, only its placeholder), so
   * the page is laid out as it will be before the chart is drawn: nothing below moves
   * when the charts come, and a chart that will be off screen is found so at the first
   * runs and not drawn for the first plot.
   */
  hold(s) {
    const lines = s.next ? s.next.list.length > 0 : s.empty.hidden; // what it will show, or shows
    const v = lines ? `${this.heightOf(s.i)}px` : '';
    if (s.box.style.minHeight !== v) s.box.style.minHeight = v;
  }

  resize() {
    const w = this.width();
    this.slots.forEach((s, i) => {
      this.hold(s);
      if (s.plot && (s.plot.width !== w || s.plot.height !== this.heightOf(i))) s.plot.setSize({ width: w, height: this.heightOf(i) });
    });
  }

  /** Moves the cursor of `slot`'s chart from the keyboard (shift: ten times the step); true when `key` did. */
  key(slot, key, shift) {
    const u = slot.plot;
    if (!u) return false;
    const t = u.data[0];
    const n = t.length;
    const { min, max } = u.scales.x;
    const first = Math.min(n - 1, lowerBound(t, min));
    let last = lowerBound(t, max);
    if (last >= n || t[last] > max) last--;
    last = Math.max(first, last);
    let i = u.cursor.idx;
    const step = Math.max(1, Math.round((last - first) / (shift ? 10 : 100)));
    if (key === 'ArrowRight') i = i == null ? first : Math.min(last, i + step);
    else if (key === 'ArrowLeft') i = i == null ? last : Math.max(first, i - step);
    else if (key === 'Home') i = first;
    else if (key === 'End') i = last;
    else if (key === 'Escape') {
      u.setCursor({ left: -10, top: -10 });
      this.spoken.textContent = '';
      return false;
    } else return false;
    const y = u.data.slice(1).find((a) => a[i] != null);
    const top = y ? u.valToPos(y[i], 'y') : u.bbox.height / (devicePixelRatio || 1) / 2;
    u.setCursor({ left: u.valToPos(t[i], 'x'), top });
    this.spoken.textContent = slot.readout.textContent;
    return true;
  }

  /** The figure's lines as columns (head: chart quantity and unit, then the line's label). */
  renderTable() {
    const runs = this.runs;
    if (!runs?.length) return this.table.replaceChildren();
    const cols = [];
    for (const c of this.def.charts) {
      for (const ser of c.series(runs)) {
        const label = typeof ser.label === 'function' ? ser.label(ser.run) : ser.label;
        cols.push({ head: `${c.y}: ${label}`, data: ser.data ?? ser.run.columns[ser.col] });
      }
    }
    const t = runs.reduce((a, r) => (r.columns.t.length > a.length ? r.columns.t : a), runs[0].columns.t);
    this.table.replaceChildren(dataTable(this.def.title, t, cols));
  }

  /**
   * Takes the runs: the summary and legend at once, each chart's lines when it is on
   * screen (else when it comes into view or the page is idle: drawSlot). Returns the
   * number of points per chart drawn now.
   */
  update(runs) {
    // The observer may have seen this figure before its summary and legend came, so the
    // first runs measure where the charts are now (as laid out, the heights held).
    const measure = this.runs === null;
    this.runs = runs;
    if (this.describe) {
      const text = runs.length ? this.describe(runs) : '';
      if (text !== this.summary.textContent) this.summary.textContent = text;
    }
    this.tableView.refresh();
    const legend = new Map();
    const points = {};
    for (const s of this.slots) {
      const list = runs.length ? s.def.series(runs) : [];
      for (const ser of list) {
        ser.label = typeof ser.label === 'function' ? ser.label(ser.run) : ser.label;
        ser.data = ser.data ?? ser.run.columns[ser.col];
        const k = ser.label.replace(/ (commanded|applied)$/, '') + (ser.dash ? '|d' : '');
        if (!legend.has(k)) legend.set(k, ser);
      }
      s.next = { list, runs };
      this.hold(s);
    }
    // The legend before the charts, so the page is laid out as it will be when each is
    // found on screen or not; every chart measured before any is drawn (one layout).
    this.renderLegend([...legend.values()]);
    if (measure) {
      for (const s of this.slots) [s.visible, s.measuredAt] = [onScreen(s.box), performance.now()];
      for (const s of this.slots) this.context.rewatch(s.box);
    }
    for (const s of this.slots) {
      if ((s.visible ?? onScreen(s.box)) !== false) {
        this.drawSlot(s);
        points[s.def.id] = s.points;
      } else {
        stale(s.box, true);
        this.context.later.add(s.drawLater);
      }
    }
    return points;
  }

  /** Draws the lines waiting for `s` (s.next), if any: the data only, unless the lines themselves changed. */
  drawSlot(s) {
    const next = s.next;
    if (!next) return;
    s.next = null;
    this.context.later.delete(s.drawLater);
    stale(s.box, false);
    const { list, runs } = next;
    if (!list.length) {
      s.list = list;
      if (s.plot || s.empty.hidden) {
        s.plot?.destroy();
        this.charts.delete(s.plot);
        s.plot = null;
        s.sig = '';
        s.points = 0;
        s.empty.textContent = s.def.empty ?? 'No data.';
        s.empty.hidden = false;
        this.hold(s);
      }
      s.box.dataset.points = s.points; // what the page shows, for tests and embedders
      return;
    }
    s.empty.hidden = true;
    this.hold(s);
    const rows = Math.max(...list.map((ser) => ser.data.length));
    const t = runs.reduce((a, r) => (r.columns.t.length > a.length ? r.columns.t : a), runs[0].columns.t);
    // Runs cut short by divergence are padded with gaps.
    const data = [t, ...list.map((ser) => (ser.data.length === rows ? ser.data : pad(ser.data, rows)))];
    s.list = list;
    const sig = list.map((ser) => `${ser.label}|${ser.stroke}|${ser.dash}|${ser.marker}`).join(';');
    if (s.plot && s.sig === sig) {
      // The same lines: each column with the same values as drawn stays the array drawn, so its
      // paths are kept (keptLinear); when all do (a run from the cache, a change elsewhere), nothing is redrawn.
      const kept = keepSame(s.plot.data, data);
      if (kept !== s.plot.data) s.plot.setData(kept);
    } else {
      s.plot?.destroy();
      this.charts.delete(s.plot);
      s.sig = sig;
      s.plot = new uPlot(this.options(s, list, this.width(), this.heightOf(s.i), s.i === this.slots.length - 1), data, s.box);
      this.charts.add(s.plot);
    }
    s.points = t.length;
    s.box.dataset.points = s.points;
  }

  /** The newest runs in every chart, on screen or not (before reading or changing what they show). */
  drawAll() {
    this.flush?.();
    for (const s of this.slots) this.drawSlot(s);
  }

  renderLegend(list) {
    const sig = list.map((ser) => `${ser.label}|${ser.stroke}|${ser.dash}|${ser.marker}`).join(';');
    if (sig === this.legendSig) return;
    this.legendSig = sig;
    this.legend.replaceChildren(...list.map((ser) => {
      const li = document.createElement('li');
      li.append(swatch(ser), document.createTextNode(ser.label.replace(/ applied$/, '')));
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
      cursor: { sync: { key: fig.sync }, drag: { x: true, y: false }, points: { size: 7 } },
      focus: { alpha: 0.25 }, // highlight() dims the other lines
      scales: { x: { time: false }, ...(def.log && { y: { distr: 3, range: logRange } }) },
      axes: [
        { ...axisStyle, label: last ? 't (s)' : undefined, labelSize: last ? 24 : 0, size: last ? 40 : 30 },
        { ...axisStyle, label: def.y, labelSize: 22, size: axisSize, ...(def.log && { values: (u, splits) => splits.map(logTick) }) },
      ],
      series: [{ label: 't' }, ...list.map((ser) => ({ label: ser.label, stroke: ser.stroke, width: ser.width, dash: ser.dash, points: { show: false }, paths: keptLinear() }))],
      hooks: {
        setScale: [(u, key) => {
          const ctx = fig.context;
          if (key !== 'x' || ctx.syncing) return;
          ctx.syncing = true;
          const { min, max } = u.scales.x;
          for (const o of fig.charts) if (o !== u && o.scales.x.min !== min) o.setScale('x', { min, max });
          ctx.syncing = false;
        }],
        setCursor: [(u) => {
          showReadout(slot.readout, u);
          fig.onCursor?.(u.cursor.idx);
        }],
        draw: [(u) => drawLineMarkers(u, list)],
      },
    };
  }

  /** Highlights the lines that read column `col` of the run `run` (null: none); returns how many. */
  highlight(col, run = null) {
    this.drawAll();
    let n = 0;
    for (const s of this.slots) {
      if (!s.plot) continue;
      const k = col == null ? -1 : (s.list ?? []).findIndex((ser) => ser.col === col && (!run || ser.run?.ctl === run));
      s.plot.setSeries(k < 0 ? null : k + 1, { focus: true });
      if (k < 0) delete s.box.dataset.highlight;
      else { s.box.dataset.highlight = col; n++; }
    }
    return n;
  }

  /** Scales the time window by `f` about its middle (Infinity: the whole run), within the run. */
  zoom(f) {
    this.drawAll();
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
    this.drawAll();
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
      const { stroke, dash, marker } = li.firstChild.dataset;
      g.strokeStyle = stroke;
      g.lineWidth = 3 * ratio;
      g.setLineDash(dash ? dash.split(',').map((d) => Number(d) * ratio) : []);
      g.beginPath();
      g.moveTo(x, 44 * ratio);
      g.lineTo(x + 22 * ratio, 44 * ratio);
      g.stroke();
      if (marker) drawMarker(g, marker, x + 11 * ratio, 44 * ratio, 4 * ratio, stroke, 1.6 * ratio);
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

// A log axis over a window with no positive value (or none at all) keeps a sane range:
// uPlot's log ticks never end for a minimum of 0.
const logRange = (u, min, max) => (min > 0 && max >= min && Number.isFinite(max) ? uPlot.rangeLog(min, max, 10, true) : [1e-3, 1]);

// Log-axis ticks: 10, 1, 0.1, 0.01, 0.001, then 1e−4 and below.
const logTick = (v) => (v == null ? '' : num(v, 2));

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
