// What makes a figure readable without its colours or without seeing it: the
// controllers' marker shapes (canvas and legend), the figure's two-sentence summary,
// and its data as a table (downsampled, with units).
import { el } from './controls.js';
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
  }
}

/** Strokes (and, but for the cross, fills white inside) the marker: visible on any line. */
export function drawMarker(g, shape, x, y, r, colour, lineWidth) {
  g.beginPath();
  markerPath(g, shape, x, y, r);
  if (shape !== 'cross') {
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
    p.setAttribute('fill', marker === 'cross' ? 'none' : '#fff');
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

/**
 * Two sentences on what figure `id` shows for `runs`: how the primary run tracks the
 * figure's worst axis, and how long its input is saturated (with its peak command).
 * cat: the core's catalogue (axes, inputs).
 */
export function summarize(id, runs, { axes, inputs }) {
  const r = primaryRun(runs);
  if (!r) return '';
  const who = `With the ${r.label} controller`;
  if (r.diverged) {
    return `${who} the run diverged at t = ${fmt(r.diverged.t, 4)} s (${r.diverged.reason}). The plots stop there.`;
  }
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
