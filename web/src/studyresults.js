// The Study panel's results: per controller a heat map (two swept parameters), one
// line each on a chart (one) or a column of points (a Monte Carlo), the readout of
// the highlighted run, and the paired win rates of the core's summary. Which runs
// make a cell, where a cell sits on the axes and what a run is called all come from
// the study's plan (the core's StudyPlan): nothing here knows the index order.
import { el } from './controls.js';
import { CTL_COLOURS } from './figures.js';
import { num } from './format.js';
import { HeatMap, LinePlot, StripPlot, colourBar, colourScale } from './studyplots.js';
import { DOF, STUDY_METRICS, metricOf } from './studypresets.js';

/**
 * @typedef {object} StudyRun One study as the panel runs it.
 * @property {object} spec the study JSON
 * @property {object} plan its StudyPlan (the core's handle)
 * @property {object} info plan.info(): runs, cells, draws, shape, axes, controllers, …
 * @property {Array<object|undefined>} rows the rows in so far, by run index
 * @property {number} done how many rows are in
 * @property {'running'|'done'|'cancelled'|'failed'} state
 * @property {object[]|null} summary the core's summary, once every row is in
 * @property {Float64Array[][]} runsOf per controller position, per cell: the run indices of its draws
 */

/** The run indices of every cell, per controller position: [k][cell] = plan.runsOf(cell, k), one per draw. */
export function cellRuns(plan, info) {
  return info.controllers.map((_, k) => Array.from({ length: info.cells }, (_, c) => plan.runsOf(c, k)));
}

/**
 * The plots, the readout and the win rates. opts: label(id) → a controller's name,
 * metric() → the STUDY_METRICS id shown, axisLabel(path) → a parameter's name,
 * onPick(run, index) when a run is chosen (click or Enter).
 * Returns { nodes, setup(run), draw(run), wins(run) }.
 */
export function buildResults({ label, metric, axisLabel, onPick }) {
  const plots = el('div', { id: 'study-plots', class: 'study-plots' });
  const readout = el('p', { id: 'study-readout', class: 'desc', 'aria-live': 'polite' });
  const winsBox = el('div', { id: 'study-wins', class: 'study-wins' });
  const colour = (c) => CTL_COLOURS[c] ?? '#333';
  const metricName = () => STUDY_METRICS.find(([k]) => k === metric())[1];
  let views = null;

  /** The readout of run `idx`: which run (the core's label) and its metric, or why not. */
  function describe(run, idx) {
    const d = run.plan.describe(idx);
    const r = run.rows[idx];
    const value = !r ? 'not run yet' : r.diverged ? `diverged at t = ${num(r.diverged.t)} s` : `${metricName()} = ${num(metricOf(r.metrics, metric()))}`;
    readout.textContent = `Run ${idx}: ${d.label}: ${value}. Enter or click loads it into the figures.`;
  }

  function setup(run) {
    const { info, plan } = run;
    const name = metricName();
    const ctls = info.controllers;
    const at = (coords, draw, k) => plan.indexOf(plan.cellAt(coords), draw, k);
    const pick = (idx) => onPick(run, idx);
    if (info.shape.length === 2) {
      const [ya, xa] = info.axes;
      const grid = ya.values.map((_, j) => xa.values.map((_, i) => plan.cellAt([j, i])));
      const maps = ctls.map((c, k) => new HeatMap({
        title: `${label(c)}: ${name}`, xs: xa.values, ys: ya.values, xLabel: axisLabel(xa.path), yLabel: axisLabel(ya.path),
        cellAt: (j, i) => grid[j][i],
        onPick: (cell) => pick(plan.indexOf(cell, 0, k)), describe: (cell) => describe(run, plan.indexOf(cell, 0, k)),
      }));
      const bar = el('div', { class: 'study-bar' });
      views = { kind: 'map', maps, bar };
      plots.replaceChildren(el('p', { class: 'desc', text: `${name}${info.draws > 1 ? ` (mean of ${info.draws} draws)` : ''} per cell; × = diverged, grey = not run yet.` }), bar, el('div', { class: 'study-maps' }, ...maps.map((m) => m.el)));
    } else if (info.shape.length === 1) {
      const ax = info.axes[0];
      views = { kind: 'line', cells: ax.values.map((_, i) => plan.cellAt([i])) };
      views.line = new LinePlot({
        title: `${name} against ${axisLabel(ax.path)}`, xs: ax.values, xLabel: axisLabel(ax.path), log: run.spec.sweep?.[0]?.logspace !== undefined,
        onPick: (s, i) => pick(at([i], 0, s)), describe: (s, i) => describe(run, at([i], 0, s)),
      });
      plots.replaceChildren(legend(ctls), el('p', { class: 'desc', text: `${info.draws > 1 ? `Mean of ${info.draws} draws per value; ` : ''}× under the axis = diverged.` }), views.line.el);
    } else {
      views = { kind: 'strip' };
      views.strip = new StripPlot({
        title: `${name} over ${info.draws} draws`, n: ctls.length,
        onPick: (s, draw) => pick(plan.indexOf(0, draw, s)), describe: (s, draw) => describe(run, plan.indexOf(0, draw, s)),
      });
      plots.replaceChildren(el('p', { class: 'desc', text: 'One point per draw; the box spans p5 to p95 with the median as a line and the mean as a diamond (from the core’s summary, when every run is in); × at the bottom = diverged.' }), views.strip.el);
    }
  }

  const legend = (ctls) => el('ul', { class: 'legend' }, ...ctls.map((c, k) => el('li', {},
    el('span', { class: 'swatch', style: `border-top: 3px ${k % 2 ? 'dashed' : 'solid'} ${colour(c)}` }), document.createTextNode(label(c)))));

  /** Per controller: the metric per cell (mean over the draws in) and whether every draw in diverged. */
  function perCell(run) {
    const { info, rows, runsOf } = run;
    const key = metric();
    return runsOf.map((cells) => {
      const values = new Float64Array(info.cells).fill(NaN);
      const diverged = new Uint8Array(info.cells);
      cells.forEach((runs, cell) => {
        let s = 0;
        let n = 0;
        let nd = 0;
        for (const i of runs) {
          const r = rows[i];
          if (!r) continue;
          if (r.diverged) nd++;
          else { s += metricOf(r.metrics, key); n++; }
        }
        if (n) values[cell] = s / n;
        else if (nd) diverged[cell] = 1;
      });
      return { values, diverged };
    });
  }

  /** The core's statistics of the metric shown, for controller position k (a Monte Carlo's one cell). */
  function statsOf(run, k) {
    const key = metric();
    if (key === 'iae.xyz' || !run.summary) return null;
    const s = run.summary.find((x) => x.cell_index === 0 && x.controller === run.info.controllers[k]);
    const [a, b] = key.split('.');
    return s?.metrics?.[a]?.[b] ?? null;
  }

  function draw(run) {
    if (!views) return;
    const { info } = run;
    if (views.kind === 'strip') {
      views.strip.draw(info.controllers.map((c, k) => {
        const runs = run.runsOf[k][0];
        const values = new Float64Array(runs.length).fill(NaN);
        const diverged = new Uint8Array(runs.length);
        runs.forEach((i, d) => {
          const r = run.rows[i];
          if (!r) return;
          if (r.diverged) diverged[d] = 1;
          else values[d] = metricOf(r.metrics, metric());
        });
        return { label: label(c), colour: colour(c), values, diverged, stats: statsOf(run, k) };
      }));
      return;
    }
    const per = perCell(run);
    if (views.kind === 'line') {
      const along = (a) => a.constructor.from(views.cells, (c) => a[c]);
      views.line.draw(per.map((p, k) => ({ values: along(p.values), diverged: along(p.diverged), label: label(info.controllers[k]), colour: colour(info.controllers[k]) })));
      return;
    }
    const scale = colourScale(per.flatMap((p) => [...p.values]));
    const barKey = `${scale.lo} ${scale.hi} ${scale.log} ${metricName()}`;
    if (views.barKey !== barKey) {
      views.barKey = barKey;
      views.bar.replaceChildren(colourBar(scale, metricName()));
    }
    views.maps.forEach((m, k) => m.draw(per[k].values, per[k].diverged, scale));
  }

  /** The paired win rates (the core's summary), for a study of one cell and several controllers. */
  function wins(run) {
    winsBox.replaceChildren();
    const { info, summary } = run;
    if (!summary || info.cells !== 1 || info.controllers.length < 2) return;
    const key = metric();
    const dofs = key.startsWith('iae.') && key !== 'iae.xyz' ? [key.slice(4)] : ['x', 'y', 'z'];
    const pct = (w) => `${num(w * 100, 3)} %`;
    const lines = [];
    const body = [];
    const ctls = info.controllers;
    for (const a of ctls) {
      const s = summary.find((x) => x.controller === a);
      for (const b of ctls) {
        if (a === b || !s?.wins?.[b]) continue;
        const w = s.wins[b];
        for (const d of dofs) lines.push(`${label(a)} beats ${label(b)} on ${DOF[d]} IAE in ${pct(w.iae[d])} of ${w.pairs} runs`);
        body.push(el('tr', {}, el('th', { scope: 'row', text: `${label(a)} beats ${label(b)} (${w.pairs} draws)` }),
          ...Object.keys(DOF).map((d) => el('td', { class: 'num', text: pct(w.iae[d]) }))));
      }
    }
    const head = el('tr', {}, el('th', { text: 'paired win rate', scope: 'col' }), ...Object.values(DOF).map((d) => el('th', { text: `IAE ${d}`, scope: 'col' })));
    const div = summary.filter((x) => x.diverged).map((x) => `${label(x.controller)} diverged in ${x.diverged} of ${x.runs}`);
    winsBox.append(
      el('ul', { class: 'study-sentences' }, ...lines.map((t) => el('li', { text: t + '.' }))),
      el('div', { class: 'table-wrap' }, el('table', { class: 'metrics' }, el('caption', { text: 'Paired win rates from the core’s summary (ties count half; a diverged run loses)' }), el('thead', {}, head), el('tbody', {}, ...body))),
      ...(div.length ? [el('p', { class: 'desc', text: div.join('; ') + '.' })] : []));
  }

  return { nodes: [plots, readout, winsBox], setup, draw, wins, describe };
}
