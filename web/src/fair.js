// "Is the comparison fair?": the table of `rotorlab fair` (docs/fair.md §3). The
// report shipped with the build (data/fair.json, written by `rotorlab fair --format
// json --out web/data/fair.json`) is shown with its version, budget and digest (64-bit
// FNV-1a of the file's bytes), per controller and DoF: the paper's Table 4, rotorlab
// with the paper's gains, tuned on the training worlds and on held-out ones, on D and
// E, then the objective, peak U1 and time at the U1 limit, and the lesson in words.
// Recompute runs the whole protocol here: the core's FairRun handle asks for every
// batch (the paper's gains on B, D and E, then each controller's tune), the Study
// panel's workers run them (runTuner, as a tune), and the handle gives the report;
// the page says whether it equals the shipped one.
import * as rl from '../pkg/rotorlab.js';
import { el } from './controls.js';
import { whenIdle } from './charts.js';
import { fixed, num } from './format.js';
import { runTuner } from './tunerun.js';

/** 64-bit FNV-1a of `text`'s UTF-8 bytes, 16 hex digits. */
export function fnv1a64(text) {
  // In two 32-bit halves (BigInt took 30 ms for the shipped report): the prime is
  // 2^40 + 0x1b3, so h·p mod 2^64 = h·0x1b3 + (lo << 40), every product exact in a double.
  let hi = 0xcbf29ce4, lo = 0x84222325;
  for (const b of new TextEncoder().encode(text)) {
    lo = (lo ^ b) >>> 0;
    const t = lo * 0x1b3;
    hi = (Math.imul(hi, 0x1b3) + Math.floor(t / 0x100000000) + (lo << 8)) >>> 0;
    lo = t >>> 0;
  }
  return hi.toString(16).padStart(8, '0') + lo.toString(16).padStart(8, '0');
}

/** The first path at which `a` and `b` differ ('' when they are equal), with both values. */
export function firstDifference(a, b, path = '') {
  if (Object.is(a, b)) return null;
  if (a && b && typeof a === 'object' && typeof b === 'object' && Array.isArray(a) === Array.isArray(b)) {
    const keys = [...new Set([...Object.keys(a), ...Object.keys(b)])];
    for (const k of keys) {
      const d = firstDifference(a[k], b[k], path ? `${path}.${k}` : k);
      if (d) return d;
    }
    return null;
  }
  return { path: path || '(root)', a, b };
}

const DOFS = [['x', 'x'], ['y', 'y'], ['z', 'z'], ['phi', 'φ'], ['theta', 'θ'], ['psi', 'ψ']];
/** A spread's mean, with the diverged runs counted (✗). */
const spread = (s) => {
  if (!s) return '—';
  if (s.mean === null) return s.runs ? `✗ (${s.diverged} of ${s.runs})` : '—';
  return s.diverged ? `${num(s.mean, 4)} (${s.diverged}✗)` : num(s.mean, 4);
};

/** The two tables and the lesson of `report` (a FairReport). */
export function reportNodes(report) {
  const th = (text) => el('th', { scope: 'col', text });
  const td = (text) => el('td', { class: 'num', text });
  const body = [];
  for (const e of report.entries) {
    DOFS.forEach(([a, sym], k) => {
      body.push(el('tr', { className: k === 0 ? 'first' : '' },
        k === 0 ? el('th', { scope: 'rowgroup', rowSpan: 6, text: e.label }) : '',
        el('th', { scope: 'row', text: sym }),
        td(num(e.paper[a], 4)), td(num(e.paper_gains[a], 4)), td(spread(e.paper_gains_held_out[a])),
        td(spread(e.train[a])), td(spread(e.held_out[a])), td(num(e.held_out[a].p95, 4)), td(spread(e.d[a])), td(spread(e.e[a]))));
    });
  }
  // Wide tables scroll inside their box, which the keyboard can reach (a focusable region).
  const wrap = (label, table) => el('div', { class: 'table-wrap', tabIndex: 0, role: 'region', 'aria-label': label }, table);
  const iae = wrap('IAE table, scrollable', el('table', { id: 'fair-table', class: 'metrics fair-table' },
    el('caption', { text: 'IAE per controller and DoF (lower is better): the paper’s Table 4, rotorlab with the paper’s gains on B and on the held-out worlds, and tuned: the training worlds, the held-out worlds (mean, p95), scenarios D and E (means; ✗ counts diverged runs)' }),
    el('thead', {}, el('tr', {}, th('controller'), th('DoF'), th('paper, Table 4'), th('paper’s gains, B'), th('paper’s gains, held-out'), th('tuned, train'), th('tuned, held-out mean'), th('held-out p95'), th('tuned, D'), th('tuned, E'))),
    el('tbody', {}, ...body)));
  const rows = report.entries.map((e) => el('tr', {}, el('th', { scope: 'row', text: e.label }),
    td(String(e.params)), td(String(e.evaluations)), td(num(e.objective_paper_gains, 4)), td(num(e.objective_train, 4)), td(num(e.objective_tuned, 4)),
    td(spread(e.peak_u1)), td(spread(e.time_saturated_u1))));
  const obj = wrap('Objective table, scrollable', el('table', { id: 'fair-objective', class: 'metrics' },
    el('caption', { text: 'Per controller: the parameters tuned, the evaluations (the same budget for all), the objective with the paper’s gains and tuned, and, tuned on the held-out worlds, the peak commanded U1 (N) and the time at the U1 limit (s)' }),
    el('thead', {}, el('tr', {}, th('controller'), th('parameters'), th('evaluations'), th('objective, paper’s gains (held-out)'), th('tuned (train)'), th('tuned (held-out)'), th('peak U1 (N)'), th('time at U1 limit (s)'))),
    el('tbody', {}, ...rows)));
  const lesson = el('ul', { id: 'fair-lesson', class: 'study-sentences' }, ...report.lesson.map((t) => el('li', { text: t })));
  return [iae, obj, el('h3', { text: 'What it shows' }), lesson];
}

/**
 * Builds the section into `root`. page: { pool (a StudyPool), url (the shipped
 * report's URL), emit(detail) → `rotorlab:fair` }. Returns { ready: Promise (the
 * shipped report shown, or its absence said) }.
 */
export function buildFair(root, { pool, url = new URL('../data/fair.json', import.meta.url), emit = () => {} }) {
  const meta = el('p', { id: 'fair-meta', class: 'desc', text: 'Loading the report shipped with this build…' });
  const objective = el('p', { id: 'fair-objective-text', class: 'desc' });
  const tables = el('div', { id: 'fair-report' });
  const recompute = el('button', { type: 'button', id: 'fair-recompute', text: 'Recompute here' });
  const cancel = el('button', { type: 'button', id: 'fair-cancel', text: 'Cancel', disabled: true });
  const progress = el('progress', { id: 'fair-progress', max: 1, value: 0, hidden: true });
  progress.setAttribute('aria-label', 'Recompute progress');
  const status = el('p', { id: 'fair-status', class: 'desc', role: 'status' });
  root.append(
    el('div', { class: 'fig-head' }, el('h2', { id: 'fair-title', text: 'Is the comparison fair?' })),
    el('p', { class: 'desc', text: 'The paper compares its controller, with gains it chose, against PD, LQR and backstepping with gains it also chose, on the one world it tuned for. Here every controller (PID too) is tuned with the same budget, the same objective and the same range rule on the same training worlds (scenario B with the mass, Δ’s scale and frequency drawn, and the sensor noise of a small flight controller), then judged on held-out worlds and on scenarios D and E. This is the table rotorlab fair prints (docs/fair.md).' }),
    meta, objective, tables,
    el('div', { class: 'buttons' }, recompute, cancel), progress, status);

  let shipped = null; // { text, report }
  let job = null; // the recompute running, { stopped }
  const show = (report) => {
    const o = report.objective;
    objective.textContent = `Objective: Σ over the DoF of IAE / (the proposed controller’s IAE on B with Table 2’s gains) + ${num(o['time_saturated.u1'])} × seconds of U1 at its limit, averaged over the worlds (${report.train_worlds} training worlds, ${report.held_out_worlds} held-out worlds per scenario); a diverged world scores +∞.`;
    tables.replaceChildren(...reportNodes(report));
  };
  const ready = fetch(url).then(async (r) => {
    if (!r.ok) throw new Error(`HTTP ${r.status}`);
    const text = await r.text();
    const report = JSON.parse(text);
    shipped = { text, report };
    const same = report.version === rl.version();
    // Drawn when the page is idle: the main figures' first runs come first.
    await new Promise((ok) => whenIdle(ok, { timeout: 2000 }));
    meta.textContent = `Shipped with this build: rotorlab ${report.version}${same ? '' : ` (this page is rotorlab ${rl.version()})`}, ${report.options.budget} evaluations per controller, seed ${report.options.seed}; data/fair.json, digest ${fnv1a64(text)} (64-bit FNV-1a of the file).`;
    if (!job) show(report); // a recompute started meanwhile shows its own
    emit({ state: 'shown', version: report.version, budget: report.options.budget });
  }).catch((e) => {
    meta.textContent = `No report came with this build (data/fair.json: ${e.message}); Recompute runs the comparison here with the default budget.`;
    emit({ state: 'missing', message: String(e.message) });
  });

  recompute.addEventListener('click', async () => {
    if (job) return;
    const opts = shipped?.report.options ?? {};
    const me = { stopped: false };
    job = me;
    recompute.disabled = true;
    cancel.disabled = false;
    progress.hidden = false;
    progress.value = 0;
    const t0 = performance.now();
    let what = 'starting';
    let run = null;
    try {
      run = new rl.FairRun(opts);
      const total = run.progress().runs_total;
      const report = await runTuner(run, pool, (done, batch) => {
        if (batch) what = batch.stage === 'paper_gains' ? `the paper’s gains on ${batch.scenario}` : `tuning ${batch.controller}`;
        progress.value = done / total;
        status.textContent = `Recomputing: ${what}, ${done} of ${total} runs (${fixed((performance.now() - t0) / 1000, 0)} s)…`;
        emit({ state: 'progress', done, runs: total });
      }, () => me.stopped);
      show(report);
      const s = (performance.now() - t0) / 1000;
      let verdict = 'there is no shipped report to compare with';
      if (shipped) {
        const d = firstDifference(shipped.report, report);
        verdict = d ? `it differs from the shipped report, first at ${d.path} (${JSON.stringify(d.a)} shipped, ${JSON.stringify(d.b)} here)` : 'it equals the shipped report, to the bit';
      }
      status.textContent = `Recomputed here in ${fixed(s, 1)} s (${total} runs); ${verdict}.`;
      emit({ state: 'done', equal: shipped ? !firstDifference(shipped.report, report) : null, runs: total, ms: s * 1000 });
    } catch (e) {
      status.textContent = e.cancelled
        ? (me.stopped ? 'Cancelled; the table shows the shipped report.' : 'Stopped: the workers were given to another panel (one job at a time); the table shows the shipped report.')
        : `Recompute failed: ${e.message ?? e}`;
      if (shipped) show(shipped.report);
      emit({ state: e.cancelled ? 'cancelled' : 'failed', message: String(e.message ?? e) });
    } finally {
      run?.free();
      job = null;
      recompute.disabled = false;
      cancel.disabled = true;
      progress.hidden = true;
    }
  });
  cancel.addEventListener('click', () => {
    if (!job) return;
    job.stopped = true;
    pool.cancel();
  });
  return { ready };
}
