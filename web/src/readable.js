// What makes a figure readable without its colours or without seeing it: the
// controllers' marker shapes (canvas and legend), the figure's two-sentence summary,
// and its data as a table (downsampled, with units).
import { el } from './controls.js';
import { rbfRun } from './figures.js';
import { num as fmt } from './format.js';

const SVG = 'http://www.w3.org/2000/svg';

/** Adds the path of marker `shape` centred on (x, y), half-size r, to the canvas path of `g`. */
export function markerPath(g, shape, x, y, r) {
  if (shape === 'circle') {
    g.moveTo(x + r, y);
    g.arc(x, y, r, 0, 2 * Math.PI);
  } else if (shape === 'square') {
    g.rect(x - r * 0.85, y - r * 0.85, r * 1.7, r * 1.7);
  } else if (shape === 'triangle') {
    g.moveTo(x, y - r * 1.1);
    g.lineTo(x + r, y + r * 0.8);
    g.lineTo(x - r, y + r * 0.8);
    g.closePath();
  } else if (shape === 'diamond') {
    g.moveTo(x, y - r * 1.2);
    g.lineTo(x + r, y);
    g.lineTo(x, y + r * 1.2);
    g.lineTo(x - r, y);
    g.closePath();
  } else if (shape === 'cross') {
    g.moveTo(x - r, y - r);
    g.lineTo(x + r, y + r);
    g.moveTo(x + r, y - r);
    g.lineTo(x - r, y + r);
  } else if (shape === 'plus') {
    g.moveTo(x - r * 1.2, y);
    g.lineTo(x + r * 1.2, y);
    g.moveTo(x, y - r * 1.2);
    g.lineTo(x, y + r * 1.2);
  }
}

/** Strokes (and, but for the cross and plus, fills white inside) the marker: visible on any line. */
export function drawMarker(g, shape, x, y, r, colour, lineWidth) {
  drawMarkers(g, shape, [[x, y]], r, colour, lineWidth);
}

/**
 * The markers of one line at `points` ([x, y] each) as one path, filled and stroked once
 * (a canvas rasterises each fill and stroke call on its own: one call per line, not per
 * marker). A line's markers lie far apart, so the pixels are those of one call per marker.
 */
export function drawMarkers(g, shape, points, r, colour, lineWidth) {
  if (!points.length) return;
  g.beginPath();
  for (const [x, y] of points) markerPath(g, shape, x, y, r);
  if (shape !== 'cross' && shape !== 'plus') {
    g.fillStyle = '#fff';
    g.fill();
  }
  g.strokeStyle = colour;
  g.lineWidth = lineWidth;
  g.setLineDash([]);
  g.stroke();
}

const SHAPES = {
  circle: 'M 19 6 A 4 4 0 1 1 11 6 A 4 4 0 1 1 19 6 Z',
  square: 'M 11.6 2.6 H 18.4 V 9.4 H 11.6 Z',
  triangle: 'M 15 1.6 L 19 9.2 L 11 9.2 Z',
  diamond: 'M 15 1.2 L 19 6 L 15 10.8 L 11 6 Z',
  cross: 'M 11 2 L 19 10 M 19 2 L 11 10',
  plus: 'M 10.2 6 H 19.8 M 15 1.2 V 10.8',
};

/** A legend swatch: the line with its dash pattern and, for a controller, its marker (decorative: the label follows it). */
export function swatch({ stroke, dash, marker }) {
  const svg = document.createElementNS(SVG, 'svg');
  svg.setAttribute('class', 'swatch-svg');
  svg.setAttribute('width', '30');
  svg.setAttribute('height', '12');
  svg.setAttribute('viewBox', '0 0 30 12');
  svg.setAttribute('aria-hidden', 'true');
  svg.setAttribute('focusable', 'false');
  const line = document.createElementNS(SVG, 'line');
  for (const [k, v] of Object.entries({ x1: 0, y1: 6, x2: 30, y2: 6, stroke, 'stroke-width': 2.5 })) line.setAttribute(k, v);
  if (dash) line.setAttribute('stroke-dasharray', dash.join(' '));
  svg.append(line);
  if (marker) {
    const p = document.createElementNS(SVG, 'path');
    p.setAttribute('d', SHAPES[marker]);
    p.setAttribute('fill', marker === 'cross' || marker === 'plus' ? 'none' : '#fff');
    p.setAttribute('stroke', stroke);
    p.setAttribute('stroke-width', '1.8');
    svg.append(p);
  }
  svg.dataset.stroke = stroke;
  svg.dataset.dash = dash ? dash.join(',') : '';
  svg.dataset.marker = marker ?? '';
  return svg;
}

/** The run the summary and a link's digest speak of: the proposed controller when shown, else the first. */
export const primaryRun = (runs) => runs.find((r) => r.ctl === 'proposed') ?? runs[0] ?? null;


/** The time after which |value − ref| ≤ tol to the end (t[0] if always), or null if it is outside at the end. */
export function settleTime(t, value, ref, tol) {
  let i = value.length - 1;
  if (!(Math.abs(value[i] - ref[i]) <= tol)) return null;
  while (i > 0 && Math.abs(value[i - 1] - ref[i - 1]) <= tol) i--;
  return t[i];
}

const diverged = (who, r) => `${who} the run diverged at t = ${fmt(r.diverged.t, 4)} s (${r.diverged.reason}). The plots stop there.`;

/**
 * Two sentences on what figure `id` shows for `runs`. The RBF estimate, the weights'
 * norms and the thrust have their own (rbfSummary, weightSummary, thrustSummary);
 * the others say how the primary run tracks the figure's worst axis, and how long its
 * input is saturated (with its peak command). cat: the core's catalogue (axes,
 * inputs, columns).
 */
export function summarize(id, runs, cat) {
  if (Object.hasOwn(OWN, id)) return OWN[id](runs, cat);
  const { axes, inputs } = cat;
  const r = primaryRun(runs);
  if (!r) return '';
  const who = `With the ${r.label} controller`;
  if (r.diverged) return diverged(who, r);
  const angular = ['attitude', 'torques'].includes(id);
  const group = axes.filter((a) => a.position !== angular);
  const iae = r.metrics.iae;
  const a = group.reduce((best, x) => (iae[x.id] > iae[best.id] ? x : best), group[0]);
  const tol = angular ? 0.01 : 0.05;
  const tolText = angular ? '0.01 rad' : '5 cm';
  const c = r.columns;
  const T = c.t[c.t.length - 1];
  const at = settleTime(c.t, c[a.id], c[`${a.id}_ref`], tol);
  let first = at === null
    ? `${who} ${a.symbol} is still more than ${tolText} from its reference at the end (t = ${fmt(T)} s)`
    : at <= c.t[0] ? `${who} ${a.symbol} stays within ${tolText} of its reference throughout`
      : `${who} ${a.symbol} stays within ${tolText} of its reference after ${fmt(at, 2)} s`;
  const others = runs.filter((x) => x !== r && !x.diverged);
  if (others.length) {
    const best = [r, ...others].reduce((b, x) => (x.metrics.iae[a.id] < b.metrics.iae[a.id] ? x : b));
    first += best === r
      ? `, the lowest ${a.symbol} IAE of the ${others.length + 1} shown (${fmt(iae[a.id], 4)})`
      : `; ${best.label} has the lowest ${a.symbol} IAE (${fmt(best.metrics.iae[a.id], 4)} against ${fmt(iae[a.id], 4)})`;
  }
  const u = inputs.find((i) => i.id === (angular ? a.input : 'u1'));
  const sat = r.metrics.time_saturated[u.id];
  const peak = r.metrics.peak_cmd[u.id];
  const second = sat > 0
    ? `${u.symbol} is saturated for ${fmt(sat)} s, peaking at ${fmt(peak, 4)} ${u.unit} commanded.`
    : `${u.symbol} never reaches its limit; its largest command is ${fmt(peak, 4)} ${u.unit}.`;
  return `${first}. ${second}`;
}

const unitOf = (columns, col) => columns.find((c) => c.name === col)?.unit ?? '';
const rms = (a) => {
  let s = 0;
  for (const v of a) s += v * v;
  return a.length ? Math.sqrt(s / a.length) : 0;
};

/**
 * The RBF figure (Fig. 8): how far the estimate Δ̂ is from the true disturbance Δ
 * over the run (RMS over the trace's samples), in the worst position loop and the
 * worst attitude loop, each beside the RMS of Δ itself.
 */
export function rbfSummary(runs, { axes, columns }) {
  const r = rbfRun(runs);
  if (!r) return runs.length ? 'No run shown has an RBF estimate: it exists only in “Proposed” with the RBF on.' : '';
  const who = `With the ${r.label} controller`;
  if (r.diverged) return diverged(who, r);
  const c = r.columns;
  const loop = (a) => {
    const dhat = c[`dhat_${a.id}`];
    const delta = c[`delta_${a.id}`];
    return { a, err: rms(dhat.map((v, i) => v - delta[i])), size: rms(delta), unit: unitOf(columns, `delta_${a.id}`) };
  };
  const worst = (group) => group.map(loop).reduce((b, x) => (x.err > b.err ? x : b));
  const pos = worst(axes.filter((a) => a.position));
  const att = worst(axes.filter((a) => !a.position));
  const says = (w) => `an RMS error of ${fmt(w.err)} ${w.unit} ${w.size > 0 ? `against an RMS Δ of ${fmt(w.size)} ${w.unit}` : 'where there is no disturbance (Δ = 0)'}`;
  return `${who} the RBF estimate Δ̂ is furthest from the true disturbance Δ in ${pos.a.symbol}: ${says(pos)}. `
    + `Among the attitude loops it is furthest in ${att.a.symbol}: ${says(att)}.`;
}

/**
 * The weights figure (Fig. 7): which loop's ‖θ̂‖ grows most, its peak and when, where
 * it ends; and how large the others get.
 */
export function weightSummary(runs, { axes }) {
  const r = rbfRun(runs);
  if (!r) return runs.length ? 'No run shown has RBF weights: they exist only in “Proposed” with the RBF on.' : '';
  const who = `With the ${r.label} controller`;
  if (r.diverged) return diverged(who, r);
  const c = r.columns;
  const loops = axes.map((a) => {
    const n = c[`theta_norm_${a.id}`];
    let k = 0;
    for (let i = 1; i < n.length; i++) if (n[i] > n[k]) k = i;
    return { a, peak: n[k], at: c.t[k], end: n[n.length - 1] };
  });
  const top = loops.reduce((b, x) => (x.peak > b.peak ? x : b));
  const rest = loops.filter((x) => x !== top);
  const next = rest.reduce((b, x) => (x.peak > b.peak ? x : b), rest[0]);
  const T = c.t[c.t.length - 1];
  const first = top.peak === 0
    ? `${who} the RBF weights stay 0 in every loop`
    : `${who} the RBF weights grow most in the ${top.a.symbol} loop: ‖θ̂‖ reaches ${fmt(top.peak)} at t = ${fmt(top.at)} s and is ${fmt(top.end)} at the end (t = ${fmt(T)} s)`;
  const second = !next || top.peak === 0 ? '' : ` In the other loops ‖θ̂‖ stays at or below ${fmt(next.peak)} (${next.a.symbol}).`;
  return `${first}.${second}`;
}

/**
 * The thrust figure (Figs. 9, 10): how long the primary run's U1 is at its limit and
 * its peak command (beside the run at the limit longest), then how far λz goes.
 */
export function thrustSummary(runs, { inputs, columns }) {
  const r = primaryRun(runs);
  if (!r) return '';
  const who = `With the ${r.label} controller`;
  if (r.diverged) return diverged(who, r);
  const u = inputs.find((i) => i.id === 'u1');
  const limit = r.config.limits.u1.max;
  const sat = r.metrics.time_saturated.u1;
  const peak = r.metrics.peak_cmd.u1;
  let first = sat > 0
    ? `${who} ${u.symbol} is held at its ${fmt(limit, 4)} ${u.unit} limit for ${fmt(sat)} s, its command peaking at ${fmt(peak, 4)} ${u.unit}`
    : `${who} ${u.symbol} never reaches its ${fmt(limit, 4)} ${u.unit} limit; its largest command is ${fmt(peak, 4)} ${u.unit}`;
  const others = runs.filter((x) => x !== r && !x.diverged);
  if (others.length) {
    const longest = others.reduce((b, x) => (x.metrics.time_saturated.u1 > b.metrics.time_saturated.u1 ? x : b));
    const t = longest.metrics.time_saturated.u1;
    if (t > sat) first += `; ${longest.label} is at the limit longest, ${fmt(t)} s (command peak ${fmt(longest.metrics.peak_cmd.u1, 4)} ${u.unit})`;
    else if (sat > 0) first += `, the longest of the ${others.length + 1} shown`;
  }
  const p = r.config.controller.kind === 'proposed' ? r : runs.find((x) => x.config.controller.kind === 'proposed' && !x.diverged);
  let second = 'λz exists only in the proposed controller.';
  if (p) {
    let m = 0;
    for (const v of p.columns.lam_z) if (Math.abs(v) > Math.abs(m)) m = v;
    const unit = unitOf(columns, 'lam_z');
    second = m === 0
      ? `λz, the anti-saturation state of ${p.label}, stays 0${p.config.controller.proposed.anti_saturation ? '' : ' (anti-saturation off)'}.`
      : `λz, the anti-saturation state of ${p.label}, goes as far as ${fmt(m, 4)} ${unit}.`;
  }
  return `${first}. ${second}`;
}

// The figures whose summary speaks of their own quantity.
const OWN = { rbf: rbfSummary, theta: weightSummary, thrust: thrustSummary };

/** At most `max` evenly spaced row indices of n, always with the last. */
export function sampleRows(n, max = 61) {
  if (n <= max) return Array.from({ length: n }, (_, i) => i);
  const step = (n - 1) / (max - 1);
  return Array.from({ length: max }, (_, k) => Math.round(k * step));
}

/**
 * The table view: caption, then t and one column per line ({ head, data }), with
 * the rows downsampled to about 60.
 */
export function dataTable(caption, t, cols) {
  const rows = sampleRows(t.length);
  const table = el('table', { class: 'metrics data-table' });
  table.append(el('caption', { text: `${caption} (${rows.length} of ${t.length} samples)` }));
  table.append(el('thead', {}, el('tr', {}, el('th', { scope: 'col', text: 't (s)' }), ...cols.map((c) => el('th', { scope: 'col', text: c.head })))));
  const body = el('tbody');
  for (const i of rows) {
    body.append(el('tr', {}, el('th', { scope: 'row', text: fmt(t[i], 4) }),
      ...cols.map((c) => el('td', { class: 'num', text: i < c.data.length && c.data[i] != null ? fmt(c.data[i], 4) : '—' }))));
  }
  table.append(body);
  return table;
}
