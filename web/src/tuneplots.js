// The Tune panel's plots (uPlot): the convergence (each evaluation's objective a
// point, the best so far a line, on a log scale when the objectives span more than a
// factor 30) and the parameters over the evaluations (each value placed in its range,
// on the parameter's own scale: 0 is the range's low end, 1 its high end; the legend
// reads the values themselves). Both read the tuner's history (Evaluation[]) only.
import uPlot from '../vendor/uPlot.esm.js';
import { el } from './controls.js';
import { num } from './format.js';

const FONT = '12px system-ui, sans-serif';
const axis = { font: FONT, labelFont: '12px system-ui, sans-serif', stroke: '#111', grid: { stroke: '#dcdcdc', width: 1 }, ticks: { stroke: '#999', width: 1 } };
// Okabe–Ito, colour-blind safe.
const COLOURS = ['#0072b2', '#d55e00', '#009e73', '#cc79a7', '#e69f00', '#56b4e9', '#000000', '#f0e442'];
const dots = (stroke, size = 5) => ({ stroke, fill: stroke, width: 0, paths: () => null, points: { show: true, size, fill: stroke } });

/** u ∈ [0, 1] of value v in [lo, hi] (on a log scale for a log parameter), and back. */
export const place = (p, v) => (p.log ? Math.log(v / p.lo) / Math.log(p.hi / p.lo) : (v - p.lo) / (p.hi - p.lo));
const unplace = (p, u) => (p.log ? p.lo * (p.hi / p.lo) ** u : p.lo + (p.hi - p.lo) * u);

/**
 * The plots. Returns { nodes, setup(params) (params: [{ path, label, lo, hi, log }],
 * in the tune's order), draw(history), clear() }.
 */
export function buildTunePlots() {
  const box = el('div', { id: 'tune-plots', class: 'study-plots', hidden: true });
  const readout = el('p', { id: 'tune-readout', class: 'desc', 'aria-live': 'polite' });
  let conv = null;
  let pars = null;
  let params = [];
  let logY = null;
  const width = () => Math.max(300, Math.min(760, (box.parentElement?.clientWidth || 700) - 8));

  const convOpts = (log) => ({
    width: width(), height: 240,
    scales: { x: { time: false }, ...(log && { y: { distr: 3 } }) },
    axes: [{ ...axis, label: 'evaluation', labelSize: 20, size: 36 }, { ...axis, label: 'objective', labelSize: 20, size: 60, values: (u, splits) => splits.map((v) => num(v, 2)) }],
    series: [
      { label: 'evaluation' },
      { label: 'objective', ...dots('#0072b2', 5), value: (u, v) => num(v, 4) },
      { label: 'best so far', stroke: '#d55e00', width: 2, paths: uPlot.paths.stepped({ align: 1 }), points: { show: false }, value: (u, v) => num(v, 4) },
    ],
  });

  function setup(list) {
    params = list;
    clear();
    box.hidden = false;
    logY = null;
    const convBox = el('div', { class: 'tune-chart' });
    const parBox = el('div', { class: 'tune-chart' });
    convBox.dataset.chart = 'tune-convergence';
    parBox.dataset.chart = 'tune-params';
    box.replaceChildren(
      el('figure', {}, el('figcaption', { id: 'tune-conv-title', text: 'Convergence: the objective of each evaluation (points) and the best so far (line); a diverged evaluation has no point' }), convBox),
      el('figure', {}, el('figcaption', { id: 'tune-params-title', text: 'The parameters over the evaluations, each in its range (0: from, 1: to; log ranges on a log scale)' }), parBox));
    conv = { box: convBox, plot: null };
    pars = {
      box: parBox,
      plot: new uPlot({
        width: width(), height: 220,
        scales: { x: { time: false }, y: { range: [0, 1] } },
        axes: [{ ...axis, label: 'evaluation', labelSize: 20, size: 36 }, { ...axis, label: 'place in range', labelSize: 20, size: 60 }],
        series: [{ label: 'evaluation' }, ...list.map((p, k) => ({ label: p.label, ...dots(COLOURS[k % COLOURS.length], 4), value: (u, v) => (v == null ? '—' : num(unplace(p, v), 4)) }))],
      }, [[], ...list.map(() => [])], parBox),
    };
    convBox.setAttribute('aria-labelledby', 'tune-conv-title');
    parBox.setAttribute('aria-labelledby', 'tune-params-title');
    readout.textContent = '';
  }

  /** Draws the history so far (every evaluation). */
  function draw(history) {
    if (!conv) return;
    const xs = history.map((e) => e.eval);
    const obj = history.map((e) => e.objective);
    const best = history.map((e) => e.best);
    const finite = obj.filter((v) => v !== null && Number.isFinite(v));
    const lo = Math.min(...finite);
    const hi = Math.max(...finite);
    const log = finite.length > 1 && lo > 0 && hi / lo > 30;
    if (log !== logY || !conv.plot) {
      logY = log;
      conv.plot?.destroy();
      conv.plot = new uPlot(convOpts(log), [xs, obj, best], conv.box);
    } else conv.plot.setData([xs, obj, best]);
    pars.plot.setData([xs, ...params.map((p, k) => history.map((e) => place(p, e.values[k])))]);
    conv.box.dataset.points = String(xs.length);
    const last = history.at(-1);
    const diverged = obj.filter((v) => v === null).length;
    readout.textContent = last
      ? `${history.length} evaluations; best so far ${num(last.best, 4)}${diverged ? `; ${diverged} diverged on a training world` : ''}.`
      : '';
  }

  function clear() {
    conv?.plot?.destroy();
    pars?.plot?.destroy();
    conv = pars = null;
    box.replaceChildren();
    box.hidden = true;
  }

  return { nodes: [box, readout], setup, draw, clear };
}
