// The metrics tables (beside the paper's Table 3/4) and the "what the paper leaves open" panel.
import { el } from './controls.js';
import { CTL_COLOURS, CTL_MARKERS } from './figures.js';
import { num, percent } from './format.js';
import { swatch as lineSwatch } from './readable.js';

export const METRICS = [['iae', 'IAE'], ['ise', 'ISE'], ['itae', 'ITAE'], ['rms', 'RMS error']];

const swatch = (ctl) => lineSwatch({ stroke: CTL_COLOURS[ctl], marker: CTL_MARKERS[ctl] });

/**
 * runs: [{ ctl, label, metrics, diverged }]; table: rl.referenceTable(preset) or null;
 * metric: 'iae' | 'ise' | 'itae' | 'rms'; axes: the catalogue's (one row each).
 */
export function renderMetrics(root, { runs, table, metric, preset, axes }) {
  const paperFor = (ctl, dof) => {
    if (!table || metric !== 'iae') return undefined;
    const col = table.controllers.indexOf(ctl);
    const row = table.paper.find(([d]) => d === dof);
    return col < 0 || !row ? undefined : row[1][col];
  };
  const withPaper = !!table && metric === 'iae';
  const name = METRICS.find(([k]) => k === metric)[1];
  const t = el('table', { class: 'metrics', id: 'metrics-table' });
  const cap = el('caption', {
    text: withPaper
      ? `${name} per DoF (T = ${runs[0]?.config.duration ?? ''} s) beside the paper’s ${table.name}; Δ = (rotorlab − paper) / paper`
      : `${name} per DoF${table ? '' : ' (the paper prints no table for this scenario)'}`,
  });
  const h1 = el('tr', {}, el('th', { scope: 'col', rowSpan: withPaper ? 2 : 1, text: 'DoF' }));
  const h2 = el('tr');
  for (const r of runs) {
    const th = el('th', { scope: 'colgroup', colSpan: withPaper ? 3 : 1 }, swatch(r.ctl), document.createTextNode(r.label));
    h1.append(th);
    if (withPaper) h2.append(el('th', { scope: 'col', text: 'rotorlab' }), el('th', { scope: 'col', text: 'paper' }), el('th', { scope: 'col', text: 'Δ' }));
  }
  const thead = el('thead', {}, h1);
  if (withPaper) thead.append(h2);
  const tbody = el('tbody');
  for (const { id: d, symbol } of axes) {
    const tr = el('tr', {}, el('th', { scope: 'row', text: symbol }));
    for (const r of runs) {
      const v = r.metrics[metric][d];
      const td = el('td', { class: 'num', text: num(v, 4) });
      td.title = String(v);
      td.dataset.ctl = r.ctl;
      td.dataset.dof = d;
      td.dataset.metric = metric;
      td.dataset.value = String(v);
      td.dataset.iae = String(r.metrics.iae[d]);
      tr.append(td);
      if (withPaper) {
        const p = paperFor(r.ctl, d);
        const pc = el('td', { class: 'num paper', text: p == null ? '—' : String(p) });
        if (p == null) pc.title = 'the paper prints no value here';
        const rel = p == null || p === 0 ? null : (v - p) / p;
        const rc = el('td', { class: 'num rel', text: percent(rel, 2, { sign: true }) });
        if (rel != null) rc.title = percent(rel, 4, { sign: true });
        tr.append(pc, rc);
      }
    }
    tbody.append(tr);
  }
  t.append(cap, thead, tbody);

  // Inputs: peaks and time saturated.
  const u = el('table', { class: 'metrics', id: 'inputs-table' });
  u.append(el('caption', {
    text: preset === 'C'
      ? 'Inputs: peak U1 commanded and applied (Fig. 9: the paper plots these, it prints no table)'
      : 'Inputs: peaks and time spent beyond the limits',
  }));
  const cols = [
    ['peak U1 cmd (N)', (m) => m.peak_cmd.u1], ['peak U1 applied (N)', (m) => m.peak_applied.u1],
    ['U1 saturated (s)', (m) => m.time_saturated.u1],
    ['peak |U2|, |U3| cmd (N·m)', (m) => `${num(m.peak_cmd.u2, 3)}, ${num(m.peak_cmd.u3, 3)}`],
    ['peak |U4| cmd (N·m)', (m) => m.peak_cmd.u4],
    ['U2–U4 saturated (s)', (m) => m.time_saturated.u2 + m.time_saturated.u3 + m.time_saturated.u4],
  ];
  u.append(el('thead', {}, el('tr', {}, el('th', { scope: 'col', text: 'controller' }), ...cols.map(([n]) => el('th', { scope: 'col', text: n })))));
  const ub = el('tbody');
  for (const r of runs) {
    ub.append(el('tr', {}, el('th', { scope: 'row' }, swatch(r.ctl), document.createTextNode(r.label)),
      ...cols.map(([n, f]) => {
        const v = f(r.metrics);
        const td = el('td', { class: 'num', text: typeof v === 'number' ? num(v, 4) : v });
        td.title = String(v);
        if (n.startsWith('peak U1')) td.dataset[n.includes('cmd') ? 'peakU1Cmd' : 'peakU1Applied'] = String(v);
        return td;
      })));
  }
  u.append(ub);
  const rbf = runs.find((r) => r.metrics.rbf_error_rms);
  const extra = [];
  if (rbf) {
    extra.push(el('p', {
      class: 'fig-note',
      text: `RMS of the RBF estimate error Δ̂ − Δ (${rbf.label}): ` + axes.map((a) => `${a.symbol} ${num(rbf.metrics.rbf_error_rms[a.id], 3)}`).join(', '),
    }));
  }
  root.replaceChildren(el('div', { class: 'table-wrap' }, t), el('div', { class: 'table-wrap' }, u), ...extra);
}

export function renderNotes(root, notes) {
  root.replaceChildren(...notes.map((n) => el('li', {}, el('span', { text: n.text + ' ' }),
    el('span', { class: 'option' }, document.createTextNode('Option: '), el('code', { text: n.option })))));
}
