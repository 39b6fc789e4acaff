// The Tune panel's form: the scenario and the controller, up to four tuned parameters
// (the controller's gains from the catalogue, one loop or a pair of loops tied
// together, each with a range and a log switch), the objective's weights (the study
// metrics), the training worlds (the Study form's draws, studyform.js buildDraws), a
// held-out test, the budget and the seed; and the spec as JSON (what `rotorlab tune`
// runs), kept in step both ways. Fields the form does not show (more parameters, a
// parameter's start, other metric keys, population, sigma) stay as the JSON has them.
// A message from the core goes beside the field it names.
import { el } from './controls.js';
import { getPath } from './state.js';
import { buildDraws, ensureOption, num, parseSpec, select, show, val } from './studyform.js';
import { STUDY_METRICS } from './studypresets.js';

/** Parameter rows in the form (a spec may have more: they stay in the JSON). */
export const PARAM_ROWS = 4;
/** The metric keys the form offers a weight for (the study metrics that are keys). */
export const OBJECTIVE_KEYS = STUDY_METRICS.filter(([k]) => k !== 'iae.xyz');

// Loops tuned with one value, as the fair comparison groups them, then each alone.
const GROUPS = [['x', 'y'], ['z'], ['phi', 'theta'], ['psi'], ['x'], ['y'], ['phi'], ['theta']];

/** A parameter's option value: its path and the paths tied to it. */
const keyOf = (p) => [p.path, ...(Array.isArray(p.also) ? p.also : [])].join(' ');

/**
 * The tunable gains of preset `ctl` (a cat.controllers id) as parameter options:
 * [{ key, path, also, label, tuning, position }], from the catalogue's kinds.
 */
export function gainOptions(cat, ctl) {
  const preset = cat.controllers.find((c) => c.id === ctl);
  const kind = cat.kinds.find((k) => k.id === preset?.kind);
  if (!kind) return [];
  const sym = (a) => cat.axes.find((x) => x.id === a)?.symbol ?? a;
  const position = (a) => !!cat.axes.find((x) => x.id === a)?.position;
  const out = [];
  for (const t of kind.tuning) {
    for (const g of GROUPS) {
      const paths = g.map((a) => `${kind.gains_path}.${a}.${t.key}`);
      const p = { path: paths[0], ...(paths.length > 1 && { also: paths.slice(1) }) };
      out.push({ key: keyOf(p), ...p, label: `${t.label} (${g.map(sym).join(', ')}${g.length > 1 ? ': one value' : ''})`, tuning: t, position: position(g[0]) });
    }
  }
  return out;
}

/**
 * The range rule of the fair comparison (docs/fair.md §3) for one option: the
 * preset's value v of the scenario's config, [v/10, v·10] on a log scale; a gain whose
 * value is 0 takes its slider's range.
 */
export function defaultRange(option, config) {
  const v = getPath(config, option.path);
  const nice = (x) => Number(x.toPrecision(6));
  if (typeof v === 'number' && v > 0) return { range: [nice(v / 10), nice(v * 10)], log: true };
  const [lo, hi] = option.position ? option.tuning.pos : option.tuning.att;
  return { range: [lo, hi], log: !!option.tuning.log && lo > 0 };
}

/**
 * Builds the form. cat: the catalogue; params: parameterList(cat) (the draws' paths);
 * defaults(scenario, controller) → that config (rl.defaultConfig).
 * Returns its nodes (to append, in order) and its parts: the buttons, the status line
 * and the progress bar, and formSpec() / fillForm(spec) / writeJson(spec) / readJson()
 * → spec or null / showError(msg) / clearErrors() / defaultSpec().
 */
export function buildTuneForm(cat, params, defaults) {
  const errs = new Map(); // error key → { node, fields }
  const errLine = (key, ...fields) => {
    const node = el('p', { class: 'err', id: `tune-${key}-err`, hidden: true, role: 'alert' });
    for (const f of fields) f.setAttribute('aria-describedby', node.id);
    errs.set(key, { node, fields });
    return node;
  };

  const scenarioSel = select('tune-scenario', cat.scenarios.map((s) => [s.id, `${s.id}: ${s.title}`]), 'B');
  const ctlSel = select('tune-controller', cat.controllers.map((c) => [c.id, c.label]), 'pd');
  const duration = num('tune-duration', 'duration T (s)', { placeholder: 'scenario’s' });
  let options = [];
  const rows = Array.from({ length: PARAM_ROWS }, (_, k) => {
    const path = select(`tune-p${k}-path`, [['', '(none)']], '');
    const lo = num(`tune-p${k}-lo`, 'from');
    const hi = num(`tune-p${k}-hi`, 'to');
    const log = el('input', { type: 'checkbox', id: `tune-p${k}-log` });
    const err = errLine(`params-${k}`, path, lo.input, hi.input, log);
    path.addEventListener('change', () => {
      const o = options.find((x) => x.key === path.value);
      if (o) fillRange(k, defaultRange(o, defaults(scenarioSel.value, ctlSel.value)));
    });
    const row = el('div', { class: 'study-draw' },
      el('span', { class: 'study-num wide' }, el('label', { for: path.id, text: `Parameter ${k + 1}` }), path), lo.row, hi.row,
      el('span', { class: 'ctl-row check' }, log, el('label', { for: log.id, text: 'log scale' })), err);
    return { path, lo: lo.input, hi: hi.input, log, row };
  });
  const fillRange = (k, { range, log }) => {
    show(rows[k].lo, range[0]);
    show(rows[k].hi, range[1]);
    rows[k].log.checked = log;
  };
  const setOptions = () => {
    options = gainOptions(cat, ctlSel.value);
    for (const r of rows) {
      const v = r.path.value;
      r.path.replaceChildren(...[['', '(none)'], ...options.map((o) => [o.key, o.label])].map(([value, text]) => el('option', { value, text })));
      r.path.value = options.some((o) => o.key === v) ? v : '';
    }
  };
  const paramSet = el('fieldset', { class: 'study-random' }, el('legend', { text: 'Tuned parameters: the controller’s gains, one loop or a pair tied to one value; range [from, to]' }), ...rows.map((r) => r.row));

  const weights = OBJECTIVE_KEYS.map(([key, name]) => ({ key, ...num(`tune-w-${key.replace('.', '-')}`, name) }));
  const objSet = el('fieldset', { class: 'study-random' }, el('legend', { text: 'Objective: Σ weight × metric, averaged over the training worlds (empty: 0)' }),
    el('div', { class: 'study-nums' }, ...weights.map((w) => w.row)), errLine('objective', ...weights.map((w) => w.input)));

  const drawn = buildDraws(cat, params, { prefix: 'tune-worlds', errLine, legend: 'Training worlds: drawn per world, the same worlds for every candidate (none: the scenario as it is)', runsLabel: 'worlds', defaultRuns: 8 });

  const testRuns = num('tune-test-runs', 'held-out worlds', { inputMode: 'numeric' });
  const testSeed = num('tune-test-seed', 'their seed', { inputMode: 'numeric', placeholder: 'worlds’ + 1' });
  const testBoxes = cat.scenarios.map((s) => {
    const box = el('input', { type: 'checkbox', id: `tune-test-${s.id}` });
    box.dataset.scenario = s.id;
    return { id: s.id, box, row: el('span', { class: 'ctl-row check' }, box, el('label', { for: box.id, text: s.id })) };
  });
  const testSet = el('fieldset', { class: 'study-random' }, el('legend', { text: 'Held-out test of the best values (never used for tuning): the draws with another seed, on the scenario and on others' }),
    el('div', { class: 'study-nums' }, testRuns.row, testSeed.row, el('span', { class: 'study-ctl' }, document.createTextNode('also on '), ...testBoxes.map((b) => b.row))),
    errLine('test', testRuns.input, testSeed.input, ...testBoxes.map((b) => b.box)));

  const budget = num('tune-budget', 'budget (evaluations)', { inputMode: 'numeric' });
  const seed = num('tune-sampling-seed', 'seed', { inputMode: 'numeric' });
  const json = el('textarea', { id: 'tune-json', rows: 6, class: 'wide', spellcheck: false });
  const runBtn = el('button', { type: 'button', id: 'tune-run', text: 'Run tune' });
  const cancelBtn = el('button', { type: 'button', id: 'tune-cancel', text: 'Cancel', disabled: true });
  const loadBtn = el('button', { type: 'button', id: 'tune-load', text: 'Load best', disabled: true });
  const expJson = el('button', { type: 'button', id: 'tune-export-json', text: 'Tune JSON' });
  const expOut = el('button', { type: 'button', id: 'tune-export-out', text: 'Results JSON', disabled: true });
  const progress = el('progress', { id: 'tune-progress', max: 1, value: 0, hidden: true });
  progress.setAttribute('aria-label', 'Tune progress');
  const status = el('p', { id: 'tune-status', class: 'desc', role: 'status' });
  const general = errLine('general', json);
  errs.get('general').fields.push(runBtn);

  const form = el('div', { class: 'study-form' },
    el('div', { class: 'study-grid' },
      el('div', {}, el('div', { class: 'ctl-row stack' }, el('label', { for: scenarioSel.id, text: 'Scenario' }), scenarioSel), errLine('scenario', scenarioSel)),
      el('div', {}, el('div', { class: 'ctl-row stack' }, el('label', { for: ctlSel.id, text: 'Controller' }), ctlSel), errLine('controller', ctlSel)),
      el('div', { class: 'study-wide' }, paramSet, objSet, drawn.fieldset, testSet),
      el('div', { class: 'study-wide' }, el('div', { class: 'study-nums' }, budget.row, seed.row, duration.row),
        errLine('budget', budget.input), errLine('sampling-seed', seed.input), errLine('set', duration.input))),
    el('div', { class: 'ctl-row stack' }, el('label', { for: json.id, text: 'The tune as JSON (what rotorlab tune SPEC.json runs; edit it freely)' }), json),
    el('div', { class: 'buttons' }, runBtn, cancelBtn, loadBtn,
      el('span', { class: 'study-export' }, document.createTextNode('Export: '), expJson, expOut)),
    general, progress, status);
  const nodes = [
    el('div', { class: 'fig-head' }, el('h2', { id: 'tune-title', text: 'Tune: gains by CMA-ES on training worlds' })),
    el('p', { class: 'desc', text: 'Tune a controller’s gains with the same protocol rotorlab tune runs: every candidate on the same training worlds, the best values then tested on held-out ones. Each evaluation is a point, the best so far a line; Load best puts the best values into the figures above. The JSON is what rotorlab tune runs, and the result is the command line’s to the bit.' }),
    form];

  // --- form ⇄ JSON
  const parsePrev = () => {
    try {
      const v = JSON.parse(json.value);
      return v && typeof v === 'object' && !Array.isArray(v) ? v : {};
    } catch {
      return {};
    }
  };
  const formSpec = () => {
    const prev = parsePrev();
    const spec = { scenario: scenarioSel.value, controller: ctlSel.value };
    const set = { ...(prev.set && typeof prev.set === 'object' && !Array.isArray(prev.set) ? prev.set : {}) };
    delete set.duration;
    if (duration.input.value.trim() !== '') set.duration = val(duration.input);
    if (Object.keys(set).length) spec.set = set;
    const before = Array.isArray(prev.params) ? prev.params : [];
    spec.params = rows.filter((r) => r.path.value).map((r) => {
      const [path, ...also] = r.path.value.split(' ');
      const was = before.find((p) => p && keyOf(p) === r.path.value);
      return { path, ...(also.length && { also }), range: [val(r.lo), val(r.hi)], log: r.log.checked, ...(was?.start !== undefined && { start: was.start }) };
    });
    spec.params.push(...before.slice(PARAM_ROWS));
    const objective = {};
    if (prev.objective && typeof prev.objective === 'object') for (const [k, w] of Object.entries(prev.objective)) if (!OBJECTIVE_KEYS.some(([key]) => key === k)) objective[k] = w;
    for (const w of weights) if (w.input.value.trim() !== '') objective[w.key] = val(w.input);
    spec.objective = objective;
    const worlds = drawn.read();
    if (worlds) spec.worlds = worlds;
    const also = testBoxes.filter((b) => b.box.checked).map((b) => b.id);
    if (testRuns.input.value.trim() !== '' || testSeed.input.value.trim() !== '' || also.length) {
      spec.test = { ...(testRuns.input.value.trim() !== '' && { runs: val(testRuns.input) }), ...(testSeed.input.value.trim() !== '' && { seed: val(testSeed.input) }), scenarios: also };
    }
    spec.budget = val(budget.input) ?? 60;
    spec.seed = val(seed.input) ?? 0;
    for (const k of ['population', 'sigma']) if (prev[k] !== undefined) spec[k] = prev[k];
    return spec;
  };
  const fillForm = (spec) => {
    if (cat.scenarios.some((s) => s.id === spec.scenario)) scenarioSel.value = spec.scenario;
    if (cat.controllers.some((c) => c.id === spec.controller)) ctlSel.value = spec.controller;
    setOptions();
    show(duration.input, spec.set?.duration);
    rows.forEach((r, k) => {
      const p = Array.isArray(spec.params) ? spec.params[k] : undefined;
      const key = p && typeof p.path === 'string' ? keyOf(p) : '';
      ensureOption(r.path, key);
      r.path.value = key;
      const range = Array.isArray(p?.range) ? p.range : [];
      show(r.lo, range[0]);
      show(r.hi, range[1]);
      r.log.checked = p?.log === true;
    });
    for (const w of weights) show(w.input, spec.objective?.[w.key]);
    drawn.fill(spec.worlds ?? {});
    show(testRuns.input, spec.test?.runs);
    show(testSeed.input, spec.test?.seed);
    for (const b of testBoxes) b.box.checked = Array.isArray(spec.test?.scenarios) && spec.test.scenarios.includes(b.id);
    show(budget.input, spec.budget);
    show(seed.input, spec.seed);
  };
  /** The controller's gains on z, each by the range rule, on a small tune. */
  const defaultSpec = (scenario = 'B', controller = 'pd') => {
    const config = defaults(scenario, controller);
    const z = gainOptions(cat, controller).filter((o) => o.key.split(' ').length === 1 && o.path.split('.').at(-2) === 'z');
    return {
      scenario, controller, set: { duration: 20 },
      params: z.map((o) => ({ path: o.path, ...defaultRange(o, config) })),
      objective: { 'iae.z': 1, 'time_saturated.u1': 1 },
      worlds: { random: [{ path: 'plant.m', uniform: [0.55, 0.8] }], runs: 4, seed: 1 },
      test: { runs: 16, seed: 2, scenarios: [] },
      budget: 60, seed: 0,
    };
  };
  // Two-space JSON with every list of plain values on one line.
  const writeJson = (spec) => { json.value = JSON.stringify(spec, null, 2).replace(/\[\s+([^[\]{}]*?)\s+\]/g, (m, inner) => `[${inner.split(/,\s+/).join(', ')}]`); };
  ctlSel.addEventListener('change', () => {
    // Another controller: its own gains on z, by the range rule; the rest stays.
    const d = defaultSpec(scenarioSel.value, ctlSel.value);
    setOptions();
    rows.forEach((r, k) => {
      const p = d.params[k];
      r.path.value = p ? keyOf(p) : '';
      if (p) fillRange(k, p);
      else { show(r.lo); show(r.hi); r.log.checked = false; }
    });
    const prev = parsePrev();
    if (Array.isArray(prev.params)) json.value = JSON.stringify({ ...prev, params: [] });
  });
  form.addEventListener('change', (e) => {
    if (e.target === json) return;
    writeJson(formSpec());
  });
  json.addEventListener('change', () => {
    const spec = readJson();
    if (spec) fillForm(spec);
  });

  // --- messages beside the fields
  const clearErrors = () => {
    for (const { node, fields } of errs.values()) {
      node.hidden = true;
      node.textContent = '';
      for (const f of fields) f.removeAttribute('aria-invalid');
    }
  };
  /** The message line a core message belongs to, by the field it starts with. */
  const keyFor = (msg) => {
    let m;
    if ((m = /^params\.(\d+)/.exec(msg)) && Number(m[1]) < PARAM_ROWS) return `params-${m[1]}`;
    if ((m = /^worlds\.random\.(\d+)/.exec(msg)) && Number(m[1]) < 3) return `random-${m[1]}`;
    if ((m = /^worlds\.(runs|seed)\b/.exec(msg))) return m[1];
    if (/^seed\b/.test(msg)) return 'sampling-seed';
    if (/^(unknown scenario|scenario\b)/.test(msg)) return 'scenario';
    if ((m = /^(controller|objective|test|budget|set)\b/.exec(msg))) return m[1];
    return 'general';
  };
  const showError = (msg) => {
    clearErrors();
    const e = errs.get(keyFor(msg)) ?? errs.get('general');
    e.node.hidden = false;
    e.node.textContent = msg;
    for (const f of e.fields) f.setAttribute('aria-invalid', 'true');
  };
  const readJson = () => parseSpec(json.value, 'tune', 'scenario, controller, params, objective, budget, …', showError);
  setOptions();
  return {
    nodes, runBtn, cancelBtn, loadBtn, expJson, expOut, status, progress, json,
    formSpec, fillForm, writeJson, readJson, showError, clearErrors, defaultSpec,
  };
}
