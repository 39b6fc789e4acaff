// The Study panel's form: a preset question, the scenario, the controllers, up to two
// swept parameters and three random draws, and the study as JSON (what `rotorlab
// study` runs), kept in step both ways. A message from the core goes beside the
// control it names (`sweep.1…` beside the second swept parameter, and so on). The
// draws and the small field helpers are exported: the Tune form (tuneform.js) builds
// its training worlds from the same parts.
import { el } from './controls.js';
import { DEFAULT_METRIC, STUDY_METRICS, STUDY_PRESETS, worldOf } from './studypresets.js';

/** A text field for a number, labelled: { input, row }. */
export function num(id, text, attrs = {}) {
  const input = el('input', { type: 'text', id, class: 'num', inputMode: 'decimal', autocomplete: 'off', ...attrs });
  return { input, row: el('span', { class: 'study-num' }, el('label', { for: id, text }), input) };
}

/** A select of [value, text] options. */
export function select(id, options, value) {
  const s = el('select', { id }, ...options.map(([v, t]) => el('option', { value: v, text: t })));
  if (value !== undefined) s.value = value;
  return s;
}

/** A number field's value (undefined when empty; NaN when not a number, which the core names). */
export const val = (input) => (input.value.trim() === '' ? undefined : Number(input.value.trim()));
/** Shows `v` in a field ('' for none). */
export const show = (input, v) => { input.value = v === undefined || v === null ? '' : String(v); };
/** Adds `path` to a select's options when it is not one of them (a path typed in the JSON). */
export function ensureOption(sel, path) {
  if (typeof path === 'string' && path && ![...sel.options].some((o) => o.value === path)) sel.append(el('option', { value: path, text: path }));
}

/**
 * The random draws of a study (three rows: a path, a kind and its numbers), with the
 * draws' count and seed: the Study form's Monte Carlo and the Tune form's training
 * worlds. prefix: the ids' prefix (`${prefix}-rnd0-path`, `${prefix}-runs`,
 * `${prefix}-seed`); errLine(key, ...fields) → the message line of `random-K`, `runs`
 * or `seed`. Returns { fieldset, read() → { random, runs, seed } or null (no draw),
 * fill({ random, runs, seed }) }.
 */
export function buildDraws(cat, params, { prefix, errLine, legend, runsLabel, defaultRuns = 50 }) {
  const world = worldOf(cat);
  const drawOptions = [['', '(none)'], ...world.map((w) => [w.path, w.label]), ...params.filter((p) => !world.some((w) => w.path === p.path)).map((p) => [p.path, p.label])];
  const draws = [0, 1, 2].map((k) => {
    const path = select(`${prefix}-rnd${k}-path`, drawOptions, '');
    const kind = select(`${prefix}-rnd${k}-kind`, [['uniform', 'uniform [a, b]'], ['normal', 'normal (mean a, sd b)'], ['scale', 'scale: × U(1 − a, 1 + a)'], ['seed', 'a fresh seed']], 'uniform');
    const a = num(`${prefix}-rnd${k}-a`, 'a');
    const b = num(`${prefix}-rnd${k}-b`, 'b');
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
  const runs = num(`${prefix}-runs`, runsLabel, { inputMode: 'numeric' });
  const seed = num(`${prefix}-seed`, 'seed', { inputMode: 'numeric' });
  const fieldset = el('fieldset', { class: 'study-random' }, el('legend', { text: legend }),
    ...draws.map((d) => d.row), el('div', { class: 'study-nums' }, runs.row, seed.row), errLine('runs', runs.input), errLine('seed', seed.input));
  const read = () => {
    const random = draws.filter((d) => d.path.value).map((d) => {
      const k = d.kind.value;
      if (k === 'seed') return { path: d.path.value, seed: true };
      if (k === 'scale') return { path: d.path.value, scale: [val(d.a)] };
      return { path: d.path.value, [k]: [val(d.a), val(d.b)] };
    });
    return random.length ? { random, runs: val(runs.input) ?? defaultRuns, seed: val(seed.input) ?? 1 } : null;
  };
  const fill = (spec) => {
    draws.forEach((d, k) => {
      const r = Array.isArray(spec?.random) ? spec.random[k] : undefined;
      ensureOption(d.path, r?.path);
      d.path.value = r?.path ?? '';
      const kind = r && (r.seed === true ? 'seed' : ['uniform', 'normal', 'scale'].find((s) => Array.isArray(r[s])));
      d.kind.value = kind ?? 'uniform';
      const v = kind && kind !== 'seed' ? r[kind] : [];
      show(d.a, v[0]); show(d.b, v[1]);
    });
    show(runs.input, spec?.random?.length ? spec.runs : '');
    show(seed.input, spec?.random?.length ? spec.seed : '');
  };
  return { fieldset, read, fill };
}

/**
 * Builds the form. cat: the catalogue; params: parameterList(cat).
 * Returns its nodes (to append, in order) and its parts: the metric picker, the
 * buttons, the status line, and formSpec() / fillForm(spec) / writeJson(spec) /
 * readJson() → spec or null / showError(msg) / clearErrors().
 */
export function buildForm(cat, params) {
  const ids = cat.controllers.map((c) => c.id);
  const errs = new Map(); // error key → { node, fields }
  const errLine = (key, ...fields) => {
    const node = el('p', { class: 'err', id: `study-${key}-err`, hidden: true, role: 'alert' });
    for (const f of fields) f.setAttribute('aria-describedby', node.id);
    errs.set(key, { node, fields });
    return node;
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
  const drawn = buildDraws(cat, params, { prefix: 'study', errLine, legend: 'Monte Carlo: drawn per run (the same draws for every controller)', runsLabel: 'draws per cell' });
  const drawSet = drawn.fieldset;
  const metricSel = select('study-metric', STUDY_METRICS, DEFAULT_METRIC);
  const json = el('textarea', { id: 'study-json', rows: 6, class: 'wide', spellcheck: false });
  const runBtn = el('button', { type: 'button', id: 'study-run', text: 'Run study' });
  const cancelBtn = el('button', { type: 'button', id: 'study-cancel', text: 'Cancel', disabled: true });
  const expJson = el('button', { type: 'button', id: 'study-export-json', text: 'Study JSON' });
  const expCsv = el('button', { type: 'button', id: 'study-export-csv', text: 'Rows CSV', disabled: true });
  const expOut = el('button', { type: 'button', id: 'study-export-out', text: 'Results JSON', disabled: true });
  const status = el('p', { id: 'study-status', class: 'desc', role: 'status' });
  const general = errLine('general', json);
  errs.get('general').fields.push(runBtn);

  const nodes = [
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
      general, status)];

  // --- form ⇄ JSON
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
    const w = drawn.read();
    if (w) Object.assign(spec, w);
    return spec;
  };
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
    drawn.fill(spec);
  };
  // Two-space JSON with every list of plain values on one line.
  const writeJson = (spec) => { json.value = JSON.stringify(spec, null, 2).replace(/\[\s+([^[\]{}]*?)\s+\]/g, (m, inner) => `[${inner.split(/,\s+/).join(', ')}]`); };
  nodes[2].addEventListener('change', (e) => {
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
  const readJson = () => parseSpec(json.value, 'study', 'scenario, controllers, …', showError);
  return {
    nodes, metricSel, runBtn, cancelBtn, expJson, expCsv, expOut, status, json,
    formSpec, fillForm, writeJson, readJson, showError, clearErrors,
  };
}

/**
 * A spec field's JSON text as an object (`what`: 'study' or 'tune'; `shape`: its
 * first fields, for the message), at most 100 000 characters; otherwise
 * showError(message) and null.
 */
export function parseSpec(text, what, shape, showError) {
  if (text.length > 100000) return (showError(`${what}: ${text.length} characters; at most 100000`), null);
  try {
    const v = JSON.parse(text);
    if (v === null || typeof v !== 'object' || Array.isArray(v)) throw new Error(`expected a ${what} object {${shape}}`);
    return v;
  } catch (e) {
    showError(`${what} JSON: ${e.message}`);
    return null;
  }
}
