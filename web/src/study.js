// The Study panel: one or two swept parameters, or a Monte Carlo over the world
// models, built as the JSON `rotorlab study` runs (../shared/spec/studies.md §6),
// checked by the core (expandStudy) before anything starts, and run in its own pool
// of workers (studypool.js). Heat maps, line charts and strip plots (studyplots.js)
// fill in as chunks return; a click (or Enter) loads that exact run (studyRunConfig)
// into the main figures. The study is in the address (`study=JSON`, `smetric=`); the
// page dispatches `rotorlab:study` on window at each step (see the README).
import * as rl from '../pkg/rotorlab.js';
import { el } from './controls.js';
import { CONTROL_SPECS } from './controlspecs.js';
import { CTL_COLOURS } from './figures.js';
import { StudyPool } from './studypool.js';
import { HeatMap, LinePlot, StripPlot, colourBar, colourScale, fmt } from './studyplots.js';
import { quote, recordEveryFor } from './state.js';

export const STUDY_METRICS = [
  ['iae.xyz', 'IAE x + y + z'], ['iae.x', 'IAE x'], ['iae.y', 'IAE y'], ['iae.z', 'IAE z'],
  ['iae.phi', 'IAE φ'], ['iae.theta', 'IAE θ'], ['iae.psi', 'IAE ψ'],
  ['peak_cmd.u1', 'peak commanded U1'], ['time_saturated.u1', 'time U1 saturated'],
];
const DEFAULT_METRIC = 'iae.z';
const DOF = { x: 'x', y: 'y', z: 'z', phi: 'φ', theta: 'θ', psi: 'ψ' };
const MAX_URL_STUDY = 8000; // characters of the address's study

// The world models' fields a study may sweep or draw, beside the controls' own
// (a disturbance term's field: its words and unit from the catalogue's term table).
const WORLD = [
  { path: 'plant.m', label: 'true plant mass m', min: 0.3, max: 1.5, unit: 'kg' },
  { path: 'params.m', label: "controllers' model mass m", min: 0.3, max: 1.5, unit: 'kg' },
  { path: 'disturbance.scale', label: 'Δ scale (Eq. 50)', min: 0, max: 3 },
  { path: 'disturbance.omega', label: 'Δ frequency ω (Eq. 50)', min: 0.1, max: 5, unit: 'rad/s' },
  { path: 'disturbance.terms.0.peak', term: ['gust', 'peak'], min: 0, max: 10 },
  { path: 'disturbance.terms.0.t0', term: ['gust', 't0'], min: 0, max: 30 },
  { path: 'actuator.time_constant', label: 'actuator lag τ', min: 0, max: 0.2, unit: 's' },
  { path: 'random_seed', label: 'random_seed (noise terms, sensor noise)', seedOnly: true },
];

export const STUDY_PRESETS = {
  'rbf-gust': {
    title: 'RBF under a gust (E: gust peak swept, with and without the RBF)', metric: 'iae.x',
    spec: { scenario: 'E', controllers: ['proposed', 'proposed-no-rbf'], sweep: [{ path: 'disturbance.terms.0.peak', linspace: [0, 8, 17] }] },
  },
  heavier: {
    title: '20 % heavier plant (B: true mass 0.65 → 0.78 kg, PD and proposed with and without the RBF)', metric: 'iae.z',
    spec: { scenario: 'B', controllers: ['pd', 'proposed-no-rbf', 'proposed'], sweep: [{ path: 'plant.m', linspace: [0.65, 0.78, 14] }] },
  },
  'gain-map-z': {
    title: 'Gain map of the z loop (B: proposed k1 × k2, 21 × 21, 30 s)', metric: 'iae.z',
    spec: { scenario: 'B', controllers: ['proposed'], set: { duration: 30 }, sweep: [{ path: 'controller.proposed.gains.z.k1', linspace: [0.5, 5, 21] }, { path: 'controller.proposed.gains.z.k2', linspace: [0.5, 5, 21] }] },
  },
  'random-world': {
    title: 'PD vs proposed, random world (B: mass, Δ scale and frequency drawn, 100 draws)', metric: 'iae.z',
    spec: {
      scenario: 'B', controllers: ['pd', 'proposed'],
      random: [{ path: 'plant.m', uniform: [0.55, 0.85] }, { path: 'disturbance.scale', normal: [1, 0.3] }, { path: 'disturbance.omega', uniform: [0.5, 2] }],
      runs: 100, seed: 1,
    },
  },
};

/** WORLD with each term field's label and unit read from `cat.disturbance_terms` (scenario E's first term is a gust on x). */
function worldOf(cat) {
  return WORLD.map((w) => {
    if (!w.term) return w;
    const f = cat.disturbance_terms.find((k) => k.id === w.term[0])?.fields.find((x) => x.name === w.term[1]);
    if (!f) throw new Error(`the catalogue has no ${w.term.join(' field ')}`);
    return { ...w, label: `first disturbance term: ${w.term[0]} ${f.name}, ${f.meaning} (scenario E)`, unit: f.unit };
  });
}

/** The metric `key` of a row's metrics (null if absent). */
export function metricOf(metrics, key) {
  if (!metrics) return NaN;
  if (key === 'iae.xyz') return metrics.iae.x + metrics.iae.y + metrics.iae.z;
  const [a, b] = key.split('.');
  const v = metrics[a]?.[b];
  return typeof v === 'number' ? v : NaN;
}

/** The parameters the form offers: [{ path, label, min, max, log }] (the controls, each gain per axis, the world models). */
export function parameterList(cat) {
  const out = [];
  for (const id of ['duration', 'u1max', 'dist-scale', 'rbf-width']) {
    const s = CONTROL_SPECS[id];
    out.push({ path: s.path, label: s.label + (s.unit ? ` (${s.unit})` : ''), min: s.min, max: s.max, log: !!s.log });
  }
  for (const w of worldOf(cat)) if (!w.seedOnly) out.push({ ...w, label: w.label + (w.unit ? ` (${w.unit})` : '') });
  for (const k of cat.kinds) {
    const name = k.title.replace(/ \(.*\)$/, '');
    for (const p of k.tuning) {
      for (const a of cat.axes) {
        const r = a.position ? p.pos : p.att;
        out.push({ path: `${k.gains_path}.${a.id}.${p.key}`, label: `${name}: ${p.label} (${a.symbol})`, min: r[0], max: r[1], log: !!p.log });
      }
    }
  }
  return out;
}

/**
 * Builds the panel into `root`. page: { cat, store, presetDefaults, module, makeWorker,
 * mainBusy(), writeUrl(), study (the address's study text or null), smetric }.
 * Returns { param() → the study's JSON for the address or null, smetric() }.
 */
export function buildStudy(root, page) {
  const { cat } = page;
  const ids = cat.controllers.map((c) => c.id);
  const label = (id) => cat.controllers.find((c) => c.id === id)?.label ?? id;
  const params = parameterList(cat);
  const pool = new StudyPool({ makeWorker: page.makeWorker, module: page.module, yieldTo: page.mainBusy });
  const errs = new Map(); // error key → { node, fields }
  const errLine = (key, ...fields) => {
    const node = el('p', { class: 'err', id: `study-${key}-err`, hidden: true, role: 'alert' });
    for (const f of fields) f.setAttribute('aria-describedby', node.id);
    errs.set(key, { node, fields });
    return node;
  };
  const num = (id, text, attrs = {}) => {
    const input = el('input', { type: 'text', id, class: 'num', inputMode: 'decimal', autocomplete: 'off', ...attrs });
    return { input, row: el('span', { class: 'study-num' }, el('label', { for: id, text }), input) };
  };
  const select = (id, options, value) => {
    const s = el('select', { id }, ...options.map(([v, t]) => el('option', { value: v, text: t })));
    if (value !== undefined) s.value = value;
    return s;
  };

  // --- the form
  const presetSel = select('study-preset', [['', 'Choose a question…'], ...Object.entries(STUDY_PRESETS).map(([k, p]) => [k, p.title])]);
  const scenarioSel = select('study-scenario', cat.scenarios.map((s) => [s.id, `${s.id}: ${s.title}`]));
  const ctlBoxes = cat.controllers.map((c) => {
    const box = el('input', { type: 'checkbox', id: `study-ctl-${c.id}` });
    box.dataset.ctl = c.id;
    return { id: c.id, box, row: el('span', { class: 'ctl-row check' }, box, el('label', { for: box.id, text: c.label })) };
  });
  const ctlSet = el('fieldset', { class: 'study-ctl' }, el('legend', { text: 'Controllers' }), ...ctlBoxes.map((b) => b.row));
  const duration = num('study-duration', 'duration T (s)', { placeholder: 'scenario’s' });
  const paramOptions = [['', '(none)'], ...params.map((p) => [p.path, p.label])];
  const axes = [0, 1].map((k) => {
    const path = select(`study-ax${k}-path`, paramOptions, '');
    const lo = num(`study-ax${k}-lo`, 'from');
    const hi = num(`study-ax${k}-hi`, 'to');
    const n = num(`study-ax${k}-n`, 'values', { inputMode: 'numeric' });
    const space = select(`study-ax${k}-space`, [['linspace', 'even'], ['logspace', 'log']], 'linspace');
    const err = errLine(`sweep-${k}`, path, lo.input, hi.input, n.input);
    const fs = el('fieldset', { class: 'study-axis' }, el('legend', { text: `Swept parameter ${k + 1} (${k ? 'columns' : 'rows'} of a map)` }),
      el('div', { class: 'ctl-row stack' }, el('label', { for: path.id, text: 'Parameter', class: 'visually-hidden' }), path),
      el('div', { class: 'study-nums' }, lo.row, hi.row, n.row, el('span', { class: 'study-num' }, el('label', { for: space.id, text: 'spacing' }), space)), err);
    path.addEventListener('change', () => {
      const p = params.find((x) => x.path === path.value);
      if (p) {
        lo.input.value = String(p.min);
        hi.input.value = String(p.max);
        space.value = p.log && p.min > 0 ? 'logspace' : 'linspace';
        if (!n.input.value) n.input.value = '11';
      }
    });
    return { path, lo: lo.input, hi: hi.input, n: n.input, space, fs };
  });
  const world = worldOf(cat);
  const drawOptions = [['', '(none)'], ...world.map((w) => [w.path, w.label]), ...params.filter((p) => !world.some((w) => w.path === p.path)).map((p) => [p.path, p.label])];
  const draws = [0, 1, 2].map((k) => {
    const path = select(`study-rnd${k}-path`, drawOptions, '');
    const kind = select(`study-rnd${k}-kind`, [['uniform', 'uniform [a, b]'], ['normal', 'normal (mean a, sd b)'], ['scale', 'scale: × U(1 − a, 1 + a)'], ['seed', 'a fresh seed']], 'uniform');
    const a = num(`study-rnd${k}-a`, 'a');
    const b = num(`study-rnd${k}-b`, 'b');
    const err = errLine(`random-${k}`, path, kind, a.input, b.input);
    path.addEventListener('change', () => {
      const w = world.find((x) => x.path === path.value) ?? params.find((x) => x.path === path.value);
      if (w?.seedOnly) kind.value = 'seed';
      else if (w && !a.input.value) { a.input.value = String(w.min); b.input.value = String(w.max); }
    });
    const row = el('div', { class: 'study-draw' },
      el('span', { class: 'study-num wide' }, el('label', { for: path.id, text: `Draw ${k + 1}` }), path),
      el('span', { class: 'study-num wide' }, el('label', { for: kind.id, text: 'as' }), kind), a.row, b.row, err);
    return { path, kind, a: a.input, b: b.input, row };
  });
  const runs = num('study-runs', 'draws per cell', { inputMode: 'numeric' });
  const seed = num('study-seed', 'seed', { inputMode: 'numeric' });
  const drawSet = el('fieldset', { class: 'study-random' }, el('legend', { text: 'Monte Carlo: drawn per run (the same draws for every controller)' }),
    ...draws.map((d) => d.row), el('div', { class: 'study-nums' }, runs.row, seed.row), errLine('runs', runs.input), errLine('seed', seed.input));
  const metricSel = select('study-metric', STUDY_METRICS, DEFAULT_METRIC);
  const json = el('textarea', { id: 'study-json', rows: 6, class: 'wide', spellcheck: false });
  const runBtn = el('button', { type: 'button', id: 'study-run', text: 'Run study' });
  const cancelBtn = el('button', { type: 'button', id: 'study-cancel', text: 'Cancel', disabled: true });
  const expJson = el('button', { type: 'button', id: 'study-export-json', text: 'Study JSON' });
  const expCsv = el('button', { type: 'button', id: 'study-export-csv', text: 'Rows CSV', disabled: true });
  const expOut = el('button', { type: 'button', id: 'study-export-out', text: 'Results JSON', disabled: true });
  const status = el('p', { id: 'study-status', class: 'desc', role: 'status' });
  const general = errLine('general', json);
  const plots = el('div', { id: 'study-plots', class: 'study-plots' });
  const readout = el('p', { id: 'study-readout', class: 'desc', 'aria-live': 'polite' });
  const wins = el('div', { id: 'study-wins', class: 'study-wins' });
  errs.get('general').fields.push(runBtn);

  root.append(
    el('div', { class: 'fig-head' }, el('h2', { id: 'study-title', text: 'Study: sweeps and Monte Carlo' })),
    el('p', { class: 'desc', text: 'Sweep one or two parameters, or draw the world at random, over many runs (metrics only, on every core). A cell or point, clicked or chosen with the arrow keys and Enter, loads that run into the figures above. The JSON is what rotorlab study runs.' }),
    el('div', { class: 'study-form' },
      el('div', { class: 'ctl-row stack' }, el('label', { for: presetSel.id, text: 'Preset question' }), presetSel),
      el('div', { class: 'study-grid' },
        el('div', {}, el('div', { class: 'ctl-row stack' }, el('label', { for: scenarioSel.id, text: 'Scenario' }), scenarioSel), errLine('scenario', scenarioSel),
          ctlSet, errLine('controllers', ...ctlBoxes.map((b) => b.box)), el('div', { class: 'study-nums' }, duration.row), errLine('set', duration.input)),
        el('div', {}, axes[0].fs, axes[1].fs),
        el('div', { class: 'study-wide' }, drawSet)),
      el('div', { class: 'ctl-row stack' }, el('label', { for: json.id, text: 'The study as JSON (what rotorlab study SPEC.json runs; edit it freely)' }), json),
      el('div', { class: 'buttons' }, runBtn, cancelBtn,
        el('span', { class: 'study-num' }, el('label', { for: metricSel.id, text: 'Metric shown' }), metricSel),
        el('span', { class: 'study-export' }, document.createTextNode('Export: '), expJson, expCsv, expOut)),
      general, status),
    plots, readout, wins);

  // --- form ⇄ JSON
  const val = (input) => (input.value.trim() === '' ? undefined : Number(input.value.trim()));
  const formSpec = () => {
    const spec = { scenario: scenarioSel.value, controllers: ctlBoxes.filter((b) => b.box.checked).map((b) => b.id) };
    let prev = {};
    try { prev = JSON.parse(json.value); } catch { /* rebuilt from the form */ }
    const set = { ...(prev && typeof prev.set === 'object' && !Array.isArray(prev.set) ? prev.set : {}) };
    delete set.duration;
    if (duration.input.value.trim() !== '') set.duration = val(duration.input);
    if (Object.keys(set).length) spec.set = set;
    const sweep = axes.filter((a) => a.path.value).map((a) => ({ path: a.path.value, [a.space.value]: [val(a.lo), val(a.hi), val(a.n)] }));
    if (sweep.length) spec.sweep = sweep;
    const random = draws.filter((d) => d.path.value).map((d) => {
      const k = d.kind.value;
      if (k === 'seed') return { path: d.path.value, seed: true };
      if (k === 'scale') return { path: d.path.value, scale: [val(d.a)] };
      return { path: d.path.value, [k]: [val(d.a), val(d.b)] };
    });
    if (random.length) {
      spec.random = random;
      spec.runs = val(runs.input) ?? 50;
      spec.seed = val(seed.input) ?? 1;
    }
    return spec;
  };
  const show = (input, v) => { input.value = v === undefined || v === null ? '' : String(v); };
  const fillForm = (spec) => {
    if (ids.length && typeof spec.scenario === 'string' && cat.scenarios.some((s) => s.id === spec.scenario)) scenarioSel.value = spec.scenario;
    const ctl = Array.isArray(spec.controllers) ? spec.controllers : [];
    for (const b of ctlBoxes) b.box.checked = ctl.includes(b.id);
    show(duration.input, spec.set?.duration);
    axes.forEach((a, k) => {
      const ax = Array.isArray(spec.sweep) ? spec.sweep[k] : undefined;
      const space = ax && ['linspace', 'logspace'].find((s) => Array.isArray(ax[s]));
      ensureOption(a.path, ax?.path);
      a.path.value = ax?.path ?? '';
      a.space.value = space ?? 'linspace';
      const r = space ? ax[space] : [];
      show(a.lo, r[0]); show(a.hi, r[1]); show(a.n, r[2]);
    });
    draws.forEach((d, k) => {
      const r = Array.isArray(spec.random) ? spec.random[k] : undefined;
      ensureOption(d.path, r?.path);
      d.path.value = r?.path ?? '';
      const kind = r && (r.seed === true ? 'seed' : ['uniform', 'normal', 'scale'].find((s) => Array.isArray(r[s])));
      d.kind.value = kind ?? 'uniform';
      const v = kind && kind !== 'seed' ? r[kind] : [];
      show(d.a, v[0]); show(d.b, v[1]);
    });
    show(runs.input, spec.random?.length ? spec.runs : '');
    show(seed.input, spec.random?.length ? spec.seed : '');
  };
  const ensureOption = (sel, path) => {
    if (typeof path === 'string' && path && ![...sel.options].some((o) => o.value === path)) sel.append(el('option', { value: path, text: path }));
  };
  // Two-space JSON with every list of plain values on one line.
  const writeJson = (spec) => { json.value = JSON.stringify(spec, null, 2).replace(/\[\s+([^[\]{}]*?)\s+\]/g, (m, inner) => `[${inner.split(/,\s+/).join(', ')}]`); };
  root.querySelector('.study-form').addEventListener('change', (e) => {
    if (e.target === json || e.target === metricSel) return;
    if (e.target !== presetSel) presetSel.value = '';
    if (e.target !== presetSel) writeJson(formSpec());
  });
  json.addEventListener('change', () => {
    presetSel.value = '';
    const spec = readJson();
    if (spec) fillForm(spec);
  });
  presetSel.addEventListener('change', () => {
    const p = STUDY_PRESETS[presetSel.value];
    if (!p) return;
    fillForm(p.spec);
    writeJson(p.spec);
    metricSel.value = p.metric;
    clearErrors();
  });

  // --- messages beside the controls
  const clearErrors = () => {
    for (const { node, fields } of errs.values()) {
      node.hidden = true;
      node.textContent = '';
      for (const f of fields) f.removeAttribute('aria-invalid');
    }
  };
  const showError = (msg) => {
    clearErrors();
    const m = /^(sweep|random)\.(\d+)/.exec(msg) ?? /^(runs|seed|scenario|controllers|set)\b/.exec(msg);
    let key = 'general';
    if (m && m[2] !== undefined) key = `${m[1]}-${m[2]}`;
    else if (m) key = m[1];
    const e = errs.get(key) ?? errs.get('general');
    e.node.hidden = false;
    e.node.textContent = msg;
    for (const f of e.fields) f.setAttribute('aria-invalid', 'true');
  };
  const readJson = () => {
    const text = json.value;
    if (text.length > 100000) return (showError(`study: ${text.length} characters; at most 100000`), null);
    try {
      const v = JSON.parse(text);
      if (v === null || typeof v !== 'object' || Array.isArray(v)) throw new Error('expected a study object {scenario, controllers, …}');
      return v;
    } catch (e) {
      showError(`study JSON: ${e.message}`);
      return null;
    }
  };

  // --- running
  let cur = null; // { spec, info, rows: [], done, t0, state, summary, metric }
  const emit = (detail) => window.dispatchEvent(new CustomEvent('rotorlab:study', { detail }));
  const index = (info, cell, draw, c) => (cell * info.draws + draw) * info.controllers.length + c;

  async function start(spec) {
    let info;
    try {
      info = rl.expandStudy(spec);
    } catch (e) {
      showError(String(e?.message ?? e));
      emit({ state: 'invalid', message: String(e?.message ?? e) });
      return false;
    }
    clearErrors();
    const prev = cur;
    if (prev?.state === 'running') pool.cancel();
    cur = { spec, info, rows: new Array(info.runs), done: 0, t0: performance.now(), state: 'running', summary: null, firstMs: null };
    const run = cur;
    lastDraw = -Infinity;
    setupPlots(run);
    cancelBtn.disabled = false;
    expCsv.disabled = expOut.disabled = true;
    wins.replaceChildren();
    status.textContent = `Running ${info.runs} runs on ${pool.size} worker${pool.size > 1 ? 's' : ''}…`;
    page.writeUrl();
    emit({ state: 'started', runs: info.runs, done: 0, ms: 0 });
    try {
      await pool.run(spec, info.runs, (rows) => {
        if (cur !== run) return;
        for (const r of rows) run.rows[r.index] = r;
        run.done += rows.length;
        run.firstMs ??= performance.now() - run.t0;
        scheduleDraw();
        emit({ state: 'progress', runs: info.runs, done: run.done, ms: performance.now() - run.t0 });
      });
    } catch (e) {
      if (cur !== run) return true;
      run.state = e.cancelled ? 'cancelled' : 'failed';
      drawNow(run); // the rows that came back since the last throttled draw
      cancelBtn.disabled = true;
      const ms = performance.now() - run.t0;
      status.textContent = e.cancelled ? `Cancelled after ${run.done} of ${info.runs} runs (${(ms / 1000).toFixed(1)} s); what came back stays shown.` : '';
      if (!e.cancelled) showError(String(e.message));
      emit({ state: run.state, runs: info.runs, done: run.done, ms });
      return true;
    }
    if (cur !== run) return true;
    run.state = 'done';
    run.ms = performance.now() - run.t0;
    cancelBtn.disabled = true;
    drawNow(run);
    const ndiv = run.rows.filter((r) => r.diverged).length;
    status.textContent = `Done: ${info.runs} runs in ${(run.ms / 1000).toFixed(2)} s (first cells after ${(run.firstMs / 1000).toFixed(2)} s)${ndiv ? `; ${ndiv} diverged (marked ×)` : ''}.`;
    emit({ state: 'done', runs: info.runs, done: run.done, ms: run.ms, first_ms: run.firstMs });
    expCsv.disabled = expOut.disabled = false;
    if (info.draws > 1 || info.controllers.length > 1) {
      try {
        run.summary = await pool.call('summary', spec, run.rows);
        if (cur === run) { drawNow(run); renderWins(run); emit({ state: 'summary', runs: info.runs }); }
      } catch (e) {
        if (cur === run) showError(`summary: ${e.message}`);
      }
    }
    return true;
  }

  cancelBtn.addEventListener('click', () => {
    if (cur?.state === 'running') pool.cancel();
  });
  runBtn.addEventListener('click', () => {
    const spec = readJson();
    if (spec) start(spec);
  });
  metricSel.addEventListener('change', () => {
    if (cur) { setupPlots(cur); drawNow(cur); renderWins(cur); }
    page.writeUrl();
  });

  // --- plots
  let views = null;
  // While a study runs, its chunks arrive about 20 times a second; the plots and the
  // status line follow at most every DRAW_MS (the first chunk at once). On two cores the
  // main thread's drawing takes time from the workers: drawing every chunk cost about
  // 2 s of main-thread time over the 441-run sweep, at this pace about 0.8 s.
  const DRAW_MS = 250;
  let pending = false;
  let lastDraw = -Infinity;
  const scheduleDraw = () => {
    if (pending) return;
    pending = true;
    const wait = Math.max(0, lastDraw + DRAW_MS - performance.now());
    setTimeout(() => requestAnimationFrame(() => {
      pending = false;
      const run = cur; // the study running now (a new one may have started meanwhile)
      if (run?.state !== 'running') return;
      lastDraw = performance.now();
      status.textContent = `Running: ${run.done} of ${run.info.runs} runs…`;
      drawNow(run);
    }), wait);
  };
  const axisLabel = (p) => params.find((x) => x.path === p)?.label ?? p;
  const metricName = () => STUDY_METRICS.find(([k]) => k === metricSel.value)[1];

  function setupPlots(run) {
    const { info } = run;
    const name = metricName();
    const ctls = info.controllers;
    const pickAt = (cell, draw, c) => load(run, index(info, cell, draw, c));
    if (info.shape.length === 2) {
      const [ya, xa] = info.axes;
      const maps = ctls.map((c, k) => new HeatMap({
        title: `${label(c)}: ${name}`, xs: xa.values, ys: ya.values, xLabel: axisLabel(xa.path), yLabel: axisLabel(ya.path),
        onPick: (cell) => pickAt(cell, 0, k), describe: (cell) => describeCell(run, cell, k),
      }));
      const bar = el('div', { class: 'study-bar' });
      views = { kind: 'map', maps, bar };
      plots.replaceChildren(el('p', { class: 'desc', text: `${name}${info.draws > 1 ? ` (mean of ${info.draws} draws)` : ''} per cell; × = diverged, grey = not run yet.` }), bar, el('div', { class: 'study-maps' }, ...maps.map((m) => m.el)));
    } else if (info.shape.length === 1) {
      const ax = info.axes[0];
      const spaced = run.spec.sweep?.[0]?.logspace !== undefined;
      const line = new LinePlot({
        title: `${name} against ${axisLabel(ax.path)}`, xs: ax.values, xLabel: axisLabel(ax.path), log: spaced,
        onPick: (s, cell) => pickAt(cell, 0, s), describe: (s, cell) => describeCell(run, cell, s),
      });
      views = { kind: 'line', line };
      plots.replaceChildren(legend(ctls), el('p', { class: 'desc', text: `${info.draws > 1 ? `Mean of ${info.draws} draws per value; ` : ''}× under the axis = diverged.` }), line.el);
    } else {
      const strip = new StripPlot({
        title: `${name} over ${info.draws} draws`, n: ctls.length,
        onPick: (s, draw) => pickAt(0, draw, s), describe: (s, draw) => describeRun(run, index(info, 0, draw, s)),
      });
      views = { kind: 'strip', strip };
      plots.replaceChildren(el('p', { class: 'desc', text: 'One point per draw; the box spans p5 to p95 with the median as a line and the mean as a diamond (from the core’s summary, when every run is in); × at the bottom = diverged.' }), strip.el);
    }
  }

  const legend = (ctls) => el('ul', { class: 'legend' }, ...ctls.map((c, k) => el('li', {},
    el('span', { class: 'swatch', style: `border-top: 3px ${k % 2 ? 'dashed' : 'solid'} ${colour(c)}` }), document.createTextNode(label(c)))));
  const colour = (c) => CTL_COLOURS[c] ?? '#333';

  /** Per controller: the metric per cell (mean over the draws in) and whether every draw in diverged. */
  function perCell(run) {
    const { info, rows } = run;
    const key = metricSel.value;
    const nc = info.controllers.length;
    return info.controllers.map((_, c) => {
      const values = new Float64Array(info.cells).fill(NaN);
      const diverged = new Uint8Array(info.cells);
      for (let cell = 0; cell < info.cells; cell++) {
        let s = 0;
        let n = 0;
        let nd = 0;
        for (let d = 0; d < info.draws; d++) {
          const r = rows[(cell * info.draws + d) * nc + c];
          if (!r) continue;
          if (r.diverged) nd++;
          else { s += metricOf(r.metrics, key); n++; }
        }
        if (n) values[cell] = s / n;
        else if (nd) diverged[cell] = 1;
      }
      return { values, diverged };
    });
  }

  function statsOf(run, c) {
    const key = metricSel.value;
    if (key === 'iae.xyz' || !run.summary) return null;
    const s = run.summary.find((x) => x.cell_index === 0 && x.controller === run.info.controllers[c]);
    const [a, b] = key.split('.');
    return s?.metrics?.[a]?.[b] ?? null;
  }

  function drawNow(run) {
    if (!views) return;
    const { info } = run;
    if (views.kind === 'strip') {
      const nc = info.controllers.length;
      views.strip.draw(info.controllers.map((c, k) => {
        const values = new Float64Array(info.draws).fill(NaN);
        const diverged = new Uint8Array(info.draws);
        for (let d = 0; d < info.draws; d++) {
          const r = run.rows[d * nc + k];
          if (!r) continue;
          if (r.diverged) diverged[d] = 1;
          else values[d] = metricOf(r.metrics, metricSel.value);
        }
        return { label: label(c), colour: colour(c), values, diverged, stats: statsOf(run, k) };
      }));
      return;
    }
    const per = perCell(run);
    if (views.kind === 'line') {
      views.line.draw(per.map((p, k) => ({ ...p, label: label(info.controllers[k]), colour: colour(info.controllers[k]) })));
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

  const cellText = (info, cell) => info.axes.map((a, k) => {
    const stride = info.shape.slice(k + 1).reduce((x, y) => x * y, 1);
    return `${a.path} = ${fmt(a.values[Math.floor(cell / stride) % info.shape[k]])}`;
  }).join(', ');
  function describeCell(run, cell, c) {
    const idx = index(run.info, cell, 0, c);
    describeRun(run, idx);
  }
  function describeRun(run, idx) {
    const r = run.rows[idx];
    const { info } = run;
    const nc = info.controllers.length;
    const c = idx % nc;
    const draw = Math.floor(idx / nc) % info.draws;
    const cell = Math.floor(idx / nc / info.draws);
    const where = [cellText(info, cell), info.draws > 1 ? `draw ${draw}` : ''].filter(Boolean).join(', ');
    const drawn = r && Object.keys(r.drawn).length ? ` (${Object.entries(r.drawn).map(([p, v]) => `${p} = ${fmt(v)}`).join(', ')})` : '';
    const value = !r ? 'not run yet' : r.diverged ? `diverged at t = ${fmt(r.diverged.t)} s` : `${metricName()} = ${fmt(metricOf(r.metrics, metricSel.value))}`;
    readout.textContent = `Run ${idx}: ${label(info.controllers[c])}${where ? `, ${where}` : ''}${drawn}: ${value}. Enter or click loads it into the figures.`;
  }

  // --- a run into the main figures
  function load(run, idx) {
    const { spec, info } = run;
    const nc = info.controllers.length;
    const first = idx - (idx % nc);
    let configs;
    try {
      configs = info.controllers.map((_, c) => rl.studyRunConfig(spec, first + c));
    } catch (e) {
      return showError(String(e.message ?? e));
    }
    const norm = (c) => JSON.stringify({ ...c, record_every: 0 });
    const clicked = idx % nc;
    // The base config from which the page's controllers (controllerConfig) give the
    // most of this cell's runs exactly; the clicked one always.
    let best = null;
    for (const k of [clicked, ...info.controllers.keys()]) {
      const base = configs[k];
      const ctl = info.controllers.filter((id, c) => ids.includes(id) && norm(rl.controllerConfig(base, id)) === norm(configs[c]));
      if (ctl.includes(info.controllers[clicked]) && (!best || ctl.length > best.ctl.length)) best = { base, ctl };
    }
    if (!best) best = { base: configs[clicked], ctl: [info.controllers[clicked]] };
    const config = { ...best.base, record_every: recordEveryFor(best.base.dt) };
    try {
      rl.effectiveConfig(config, undefined);
    } catch (e) {
      return showError(String(e.message ?? e));
    }
    page.store.dispatch({ type: 'load', preset: spec.scenario, config, ctl: ids.filter((id) => best.ctl.includes(id)) });
    describeRun(run, idx);
    status.textContent = `Loaded run ${idx} (${label(info.controllers[clicked])}${info.axes.length ? `, ${cellText(info, Math.floor(idx / nc / info.draws))}` : ''}) into the figures above, with ${best.ctl.map(label).join(', ')}.`;
    emit({ state: 'loaded', index: idx, controller: info.controllers[clicked], ctl: best.ctl });
  }

  // --- win rates (the core's summary)
  function renderWins(run) {
    wins.replaceChildren();
    const { info, summary } = run;
    if (!summary || info.cells !== 1 || info.controllers.length < 2) return;
    const key = metricSel.value;
    const dofs = key.startsWith('iae.') && key !== 'iae.xyz' ? [key.slice(4)] : ['x', 'y', 'z'];
    const lines = [];
    const ctls = info.controllers;
    for (const a of ctls) {
      const s = summary.find((x) => x.controller === a);
      for (const b of ctls) {
        if (a === b || !s?.wins?.[b]) continue;
        const w = s.wins[b];
        for (const d of dofs) lines.push(`${label(a)} beats ${label(b)} on ${DOF[d]} IAE in ${Math.round(w.iae[d] * 1000) / 10} % of ${w.pairs} runs`);
      }
    }
    const head = el('tr', {}, el('th', { text: 'paired win rate', scope: 'col' }), ...Object.values(DOF).map((d) => el('th', { text: `IAE ${d}`, scope: 'col' })));
    const body = [];
    for (const a of ctls) {
      const s = summary.find((x) => x.controller === a);
      for (const b of ctls) {
        if (a === b || !s?.wins?.[b]) continue;
        const w = s.wins[b];
        body.push(el('tr', {}, el('th', { scope: 'row', text: `${label(a)} beats ${label(b)} (${w.pairs} draws)` }),
          ...Object.keys(DOF).map((d) => el('td', { class: 'num', text: `${Math.round(w.iae[d] * 1000) / 10} %` }))));
      }
    }
    const div = summary.filter((x) => x.diverged).map((x) => `${label(x.controller)} diverged in ${x.diverged} of ${x.runs}`);
    wins.append(
      el('ul', { class: 'study-sentences' }, ...lines.map((t) => el('li', { text: t + '.' }))),
      el('div', { class: 'table-wrap' }, el('table', { class: 'metrics' }, el('caption', { text: 'Paired win rates from the core’s summary (ties count half; a diverged run loses)' }), el('thead', {}, head), el('tbody', {}, ...body))),
      ...(div.length ? [el('p', { class: 'desc', text: div.join('; ') + '.' })] : []));
  }

  // --- export
  const save = (blob, name) => {
    const a = el('a', { href: URL.createObjectURL(blob), download: name });
    document.body.append(a);
    a.click();
    a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
    status.textContent = `Saved ${name}.`;
  };
  expJson.addEventListener('click', () => {
    const spec = cur?.spec ?? readJson();
    if (spec) save(new Blob([JSON.stringify(spec, null, 2) + '\n'], { type: 'application/json' }), 'rotorlab-study.json');
  });
  expCsv.addEventListener('click', async () => {
    if (cur?.state !== 'done') return;
    try { save(new Blob([await pool.call('csv', cur.spec, cur.rows)], { type: 'text/csv' }), 'rotorlab-study-rows.csv'); } catch (e) { showError(`CSV: ${e.message}`); }
  });
  expOut.addEventListener('click', async () => {
    if (cur?.state !== 'done') return;
    try { save(new Blob([JSON.stringify(await pool.call('output', cur.spec, cur.rows), null, 1)], { type: 'application/json' }), 'rotorlab-study-output.json'); } catch (e) { showError(`Results: ${e.message}`); }
  });

  // --- the address
  const fromUrl = () => {
    if (page.smetric !== null && page.smetric !== undefined) {
      if (STUDY_METRICS.some(([k]) => k === page.smetric)) metricSel.value = page.smetric;
      else showError(`smetric: ${quote(page.smetric)} is not a study metric (${STUDY_METRICS.map(([k]) => k).join(', ')}); showing ${DEFAULT_METRIC}.`);
    }
    if (page.study === null || page.study === undefined) {
      const p = STUDY_PRESETS['gain-map-z'];
      fillForm(p.spec);
      writeJson(p.spec);
      return;
    }
    root.scrollIntoView?.({ block: 'start' });
    if (page.study.length > MAX_URL_STUDY) return showError(`study: the address's study is ${page.study.length} characters; at most ${MAX_URL_STUDY}.`);
    json.value = page.study;
    const spec = readJson();
    if (!spec) return;
    writeJson(spec);
    fillForm(spec);
    start(spec);
  };
  fromUrl();
  return {
    param: () => (cur ? JSON.stringify(cur.spec) : null),
    smetric: () => (metricSel.value === DEFAULT_METRIC ? null : metricSel.value),
    pool,
  };
}
