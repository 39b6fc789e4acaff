// URL state: parsing, fallbacks and round trips, with rotorlab's own validator (Wasm in Node);
// the figure registry against the core's columns; the store and the scheduler.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import * as rl from '../pkg/rotorlab.js';
import { applySet, diff, diffMemo, encodeQuery, linspace, parseQuery, recordEveryFor, runKey, setPath } from '../src/state.js';
import { figureRegistry } from '../src/figures.js';
import { createStore } from '../src/store.js';
import { Scheduler } from '../src/scheduler.js';

rl.initSync({ module: readFileSync(fileURLToPath(new URL('../pkg/rotorlab_bg.wasm', import.meta.url))) });
const cat = rl.catalogue();
const FIGURES = figureRegistry(cat);
const opts = {
  presets: cat.scenarios.map((s) => s.id),
  controllers: cat.controllers.map((c) => c.id),
  figures: FIGURES.map((f) => f.id),
  defaults: (p) => rl.defaultConfig(p, 'proposed'),
  validate: (c) => rl.effectiveConfig(c, undefined),
  plantFields: cat.plant_fields,
};
const parse = (q) => parseQuery(q, opts);

test('empty query gives preset B with the default controllers', () => {
  const s = parse('');
  assert.equal(s.preset, 'B');
  assert.deepEqual(s.ctl, ['pd', 'proposed']);
  assert.deepEqual(s.messages, []);
  assert.deepEqual(s.config, rl.defaultConfig('B', 'proposed'));
  assert.equal(s.embed, false);
});

test('set entries apply and round-trip through encodeQuery', () => {
  const q = '?preset=C&ctl=lqr,pd&set=controller.proposed.gains.z.k1:2;dt:0.0005;controller.proposed.rbf:false;controller.proposed.rbf_centres:-3,0,3;cascade.attitude_ref_derivative:dirty';
  const s = parse(q);
  assert.deepEqual(s.messages, []);
  assert.equal(s.config.controller.proposed.gains.z.k1, 2);
  assert.equal(s.config.dt, 0.0005);
  assert.equal(s.config.record_every, 20);
  assert.equal(s.config.controller.proposed.rbf, false);
  assert.deepEqual(s.config.controller.proposed.rbf_centres, [-3, 0, 3]);
  const again = encodeQuery({ preset: s.preset, ctl: s.ctl, entries: diff(s.config, rl.defaultConfig('C', 'proposed')) });
  assert.deepEqual(parse(again).config, s.config);
  assert.match(again, /^\?preset=C&ctl=pd,lqr&set=/);
  assert.ok(!again.includes('record_every'), again);
});

test('diffMemo gives diff once per config object: the same frozen list again, a new one for a new config or base', () => {
  const base = rl.defaultConfig('B', 'proposed');
  const memo = diffMemo();
  const a = setPath(base, 'controller.pd.gains.x.kp', 3);
  const first = memo(a, base);
  assert.deepEqual(first, diff(a, base));
  assert.equal(Object.isFrozen(first), true);
  assert.equal(memo(a, base), first, 'the same config against the same base: kept');
  const b = setPath(a, 'duration', 12);
  assert.deepEqual(memo(b, base), diff(b, base), 'a new config object: diffed again');
  assert.deepEqual(memo(a, b), diff(a, b), 'another base: diffed again');
});

test('garbled and hostile queries name the parameter and fall back', () => {
  let s = parse('?preset=Z&set=%%%');
  assert.equal(s.preset, 'B');
  assert.deepEqual(s.config, rl.defaultConfig('B', 'proposed'));
  assert.ok(s.messages.some((m) => m.startsWith('preset:') && m.includes('"Z"')), s.messages.join('\n'));
  assert.ok(s.messages.some((m) => m.startsWith('set:') && m.includes('%%%')), s.messages.join('\n'));

  s = parse('?set=dt:<script>alert(1)</script>');
  assert.equal(s.config.dt, 0.001);
  assert.ok(s.messages.some((m) => m.includes('dt') && m.includes('not a number')), s.messages.join('\n'));

  s = parse('?set=controller.proposed.gains.z.tau:-1;nope.field:1;controller.kind:pd;dt:0.5&ctl=evil&embed=maybe&fig=<img>&x=1');
  assert.equal(s.config.controller.proposed.gains.z.tau, 0.02);
  assert.equal(s.config.dt, 0.001);
  const all = s.messages.join('\n');
  for (const want of ['controller.proposed.gains.z.tau = -1', 'nope.field', 'controller.kind', 'dt = 0.5', 'ctl:', 'embed:', 'fig:', '"x"']) {
    assert.ok(all.includes(want), `missing ${want} in\n${all}`);
  }
  assert.deepEqual(s.ctl, ['pd', 'proposed']);
  assert.deepEqual(parse('?ctl=proposed,lqr,proposed').ctl, ['lqr', 'proposed']);
  assert.equal(encodeQuery({ preset: 'B', ctl: ['proposed', 'pd'] }), '');
});

test('a valid state survives its own link (record_every follows dt, order does not matter)', () => {
  const base = rl.defaultConfig('B', 'proposed');
  // What the UI does: duration 100 s, then dt = 1e-4 (record_every becomes 100).
  let cfg = setPath(setPath(base, 'duration', 100), 'dt', 0.0001);
  cfg.record_every = recordEveryFor(cfg.dt);
  opts.validate(cfg);
  const q = encodeQuery({ preset: 'B', ctl: ['pd', 'proposed'], entries: diff(cfg, base) });
  assert.equal(q, '?set=duration:100;dt:0.0001');
  let s = parse(q);
  assert.deepEqual(s.messages, []);
  assert.deepEqual(s.config, cfg);
  s = parse('?set=dt:0.0001;duration:100');
  assert.deepEqual(s.messages, []);
  assert.equal(s.config.record_every, 100);
  // An explicit record_every given after dt is used for dt's check.
  s = parse('?set=dt:0.0001;duration:100;record_every:20');
  assert.deepEqual(s.messages, []);
  assert.equal(s.config.record_every, 20);
  assert.equal(s.config.dt, 0.0001);
  // A real conflict still names the item that was dropped, and keeps the rest.
  s = parse('?set=duration:100;dt:0.0001;record_every:2');
  assert.equal(s.messages.length, 1, s.messages.join('\n'));
  assert.match(s.messages[0], /^set: dt = 0\.0001 conflicts: record_every = 2: .*trace rows.*; using the default \(0\.001\)\.$/);
  assert.equal(s.config.duration, 100);
  assert.equal(s.config.record_every, 2);
  assert.equal(s.config.dt, 0.001);
});

test('the world models a study can change survive the link: plant.K where the preset has no true plant, a field of a disturbance term', () => {
  // What the Study panel loads: a run of "20 % heavier plant" (B) and one of "RBF under a gust" (E).
  for (const [preset, path, value] of [['B', 'plant.m', 0.78], ['F', 'plant.ix', 0.01], ['E', 'disturbance.terms.0.peak', 3]]) {
    const base = rl.defaultConfig(preset, 'proposed');
    const cfg = setPath(base, path, value);
    opts.validate(cfg);
    const entries = diff(cfg, base);
    assert.deepEqual(entries, [[path, value]], `${preset} ${path}`);
    const s = parse(encodeQuery({ preset, ctl: ['pd', 'proposed'], entries }));
    assert.deepEqual(s.messages, [], `${preset} ${path}`);
    assert.deepEqual(s.config, cfg, `${preset} ${path}`);
  }
  assert.deepEqual(parse('?set=plant.m:0.78').config.plant, { m: 0.78 });
  assert.equal(parse('?preset=F').config.plant.m, 0.78); // F's own plant stays
  // F without its true plant: written as a plant equal to the model's parameters.
  const f = rl.defaultConfig('F', 'proposed');
  const none = { ...f, plant: null };
  const q = encodeQuery({ preset: 'F', ctl: ['pd'], entries: diff(none, f) });
  assert.equal(q, `?preset=F&ctl=pd&set=plant.m:${f.params.m}`);
  assert.deepEqual(parse(q).messages, []);
  // Bad ones are named, as everywhere.
  assert.deepEqual(cat.plant_fields, ['m', 'ix', 'iy', 'iz', 'g']);
  assert.deepEqual(parse('?set=plant.q:1').messages, ['set: "plant.q" is not a settable field; ignored.']);
  // params has more than a true plant takes (the arm length l, b, d): those are not plant fields.
  assert.deepEqual(parse('?set=plant.l:0.3').messages, ['set: "plant.l" is not a settable field; ignored.']);
  assert.match(parse('?set=plant.m:-1').messages[0], /^set: plant\.m = -1: must be greater than 0 and at most 1000; using the default \(0\.65\)\.$/);
  assert.match(parse('?preset=E&set=disturbance.terms.3.peak:1').messages[0], /not a settable field/);
  assert.deepEqual(applySet(rl.defaultConfig('B', 'proposed'), { 'plant.m': 0.7 }, opts.validate, opts).plant, { m: 0.7 });
  assert.throws(() => applySet(rl.defaultConfig('B', 'proposed'), { 'plant.m': 0.7 }, opts.validate), /not a settable field/, 'without the catalogue\'s plant fields');
});

test('every message quotes user text in bounded length', () => {
  const s = parse('?preset=' + 'A'.repeat(500));
  assert.ok(s.messages[0].length < 200);
});

test('the core applies the presets (the RBF switch is obeyed); runKey', () => {
  const base = rl.defaultConfig('B', 'proposed');
  const run = rl.controllerConfig;
  const nr = run(base, 'proposed-no-rbf');
  assert.equal(nr.controller.kind, 'proposed');
  assert.equal(nr.controller.proposed.rbf, false);
  assert.equal(run(base, 'pd').controller.kind, 'pd');
  assert.deepEqual(run(base, 'proposed'), base);
  // The RBF switch off: the core's "proposed" preset obeys it; "proposed-no-rbf" is always off.
  const off = setPath(base, 'controller.proposed.rbf', false);
  assert.equal(run(off, 'proposed').controller.proposed.rbf, false);
  assert.equal(run(off, 'proposed-no-rbf').controller.proposed.rbf, false);
  assert.equal(runKey(off, 'pd', 'pd'), runKey(base, 'pd', 'pd'));
  const changed = setPath(base, 'controller.proposed.gains.x.k1', 3);
  assert.equal(runKey(base, 'pd', 'pd'), runKey(changed, 'pd', 'pd'));
  assert.notEqual(runKey(base, 'proposed', 'proposed'), runKey(changed, 'proposed', 'proposed'));
  assert.notEqual(runKey(base, 'pd', 'pd'), runKey(setPath(base, 'dt', 0.002), 'pd', 'pd'));
  assert.notEqual(runKey(base, 'proposed', 'proposed'), runKey(base, 'proposed-no-rbf', 'proposed'));
  assert.notEqual(runKey(base, 'proposed', 'proposed'), runKey(off, 'proposed', 'proposed'));
});

test('figures: the embed ids; each reads only the columns it declares, and they exist', () => {
  assert.deepEqual(FIGURES.map((f) => f.id), ['position', 'attitude', 'thrust', 'torques', 'rbf', 'theta', 'path', 'metrics', 'stability', 'lyapunov', 'rbfmap', 'law', 'dsc', 'antiwindup']);
  // The theory figures are the page's only (their runs record theory.record); scenario G's panel too.
  assert.deepEqual(FIGURES.filter((f) => f.page).map((f) => f.id), ['stability', 'lyapunov', 'rbfmap', 'law', 'dsc', 'antiwindup']);
  assert.deepEqual(FIGURES.filter((f) => f.theory).map((f) => f.id), ['stability', 'lyapunov', 'rbfmap', 'law', 'dsc']);
  const known = new Set(rl.columns().map((c) => c.name));
  const base = rl.defaultConfig('B', 'proposed');
  const columns = Object.fromEntries([...known].map((c) => [c, new Float64Array(2).fill(1)]));
  // The proposed run as the page's theory run gives it (theory.js): with its report.
  const runs = cat.controllers.map((c) => ({
    ctl: c.id, label: c.label, rows: 2, config: rl.controllerConfig(base, c.id), columns, ...(c.id === 'proposed' && { theory: { stability: {} } }),
  }));
  for (const f of FIGURES.filter((x) => x.theory && x.charts)) {
    for (const chart of f.charts) assert.deepEqual(chart.series(runs).map((x) => x.run.ctl).filter((c, i, a) => a.indexOf(c) === i), ['proposed'], `${chart.id} reads the theory run only`);
  }
  for (const f of FIGURES) {
    for (const col of f.columns) assert.ok(known.has(col), `${f.id}: unknown column ${col}`);
    for (const chart of f.charts ?? []) {
      const read = new Set(chart.series(runs).map((s) => s.col).filter(Boolean));
      assert.deepEqual([...read].filter((c) => !chart.columns.includes(c)), [], `${chart.id} reads undeclared columns`);
      assert.deepEqual(chart.columns.filter((c) => !read.has(c)), [], `${chart.id} declares columns it does not read`);
      assert.match(chart.y, /\S/);
    }
  }
  const pos = FIGURES[0].charts.map((c) => c.y);
  assert.deepEqual(pos, ['x (m)', 'y (m)', 'z (m)']);
  assert.deepEqual(FIGURES[1].charts.map((c) => c.y), ['φ (rad)', 'θ (rad)', 'ψ (rad)']);
  assert.deepEqual(FIGURES[4].charts.map((c) => c.y), ['Δ (m/s²)', 'Δ (rad/s²)']);
  // λ and the estimate are decided from each run's config, not its id.
  const lam = FIGURES[2].charts[1].series(runs).map((s) => s.run.ctl);
  assert.deepEqual(lam, ['proposed-no-rbf', 'proposed']);
  const off = runs.map((r) => ({ ...r, config: setPath(r.config, 'controller.proposed.rbf', false) }));
  assert.deepEqual(FIGURES[5].charts[0].series(off), []);
});

test('store: one way to change the state; listeners see the action and the state before', () => {
  const store = createStore((s, a) => (a.type === 'add' ? { n: s.n + a.by } : {}), { n: 1, other: 'x' });
  const seen = [];
  const stop = store.subscribe((s, prev, a) => seen.push([prev.n, s.n, a.type]));
  store.dispatch({ type: 'add', by: 2 });
  assert.deepEqual(store.get(), { n: 3, other: 'x' });
  assert.ok(Object.isFrozen(store.get()));
  stop();
  store.dispatch({ type: 'add', by: 1 });
  assert.deepEqual(seen, [[1, 3, 'add']]);
});

test('scheduler: one batch in flight, only the newest request kept, unchanged runs from the cache', async () => {
  const calls = [];
  const outcomes = [];
  const configured = [];
  const s = new Scheduler({
    run: (ctl, config) => new Promise((done) => calls.push({ ctl, config, done })),
    configFor: (config, ctl) => configured.push(ctl) && rl.controllerConfig(config, ctl),
    controllers: cat.controllers,
    onOutcome: (o) => outcomes.push(o),
  });
  const base = rl.defaultConfig('B', 'proposed');
  const answer = (c) => c.done({ ms: 1, rows: 1, metrics: {}, diverged: null, digest: c.ctl, columns: {} });
  s.request(base, ['pd', 'proposed']);
  s.request(setPath(base, 'dt', 0.002), ['pd', 'proposed']);
  s.request(setPath(base, 'controller.proposed.gains.x.k1', 3), ['pd', 'proposed']); // replaces the second
  assert.equal(calls.length, 2, 'one batch in flight');
  assert.ok(s.busy);
  calls.splice(0).forEach(answer);
  await new Promise((ok) => setTimeout(ok, 0));
  assert.deepEqual(outcomes.map((o) => [o.gen, o.runs.map((r) => r.ctl)]), [[1, ['pd', 'proposed']]]);
  assert.deepEqual(calls.map((c) => c.ctl), ['proposed'], 'PD comes from its cache: the k1 change does not touch it');
  assert.deepEqual(configured, ['pd', 'proposed', 'proposed'], 'a cached run costs no controllerConfig call');
  calls.splice(0).forEach((c) => c.done({ ms: 1, rows: 1, metrics: {}, diverged: { t: 1.23456, step: 5, reason: 'too far' }, digest: '', columns: {} }));
  await new Promise((ok) => setTimeout(ok, 0));
  assert.equal(outcomes[1].gen, 3);
  assert.equal(outcomes[1].runs, null, 'a diverged run after a good one keeps the last plots');
  assert.deepEqual(outcomes[1].messages, ['Proposed diverged at t = 1.235 s (step 5): too far.', 'The plots and tables still show the last run that worked.']);
  assert.ok(!s.busy);
});

test('helpers', () => {
  assert.deepEqual(linspace(-2, 2, 5), [-2, -1, 0, 1, 2]);
  assert.deepEqual(linspace(0, 1, 1), [0.5]);
  assert.equal(recordEveryFor(0.001), 10);
  assert.equal(recordEveryFor(0.01), 1);
  assert.equal(recordEveryFor(0.0001), 100);
});

test('applySet (posted messages, set()) reads values as the address does, all or nothing', () => {
  const base = rl.defaultConfig('B', 'proposed');
  const c = applySet(base, { 'controller.proposed.gains.z.k1': 2, dt: '0.0005', 'controller.proposed.rbf': false }, opts.validate);
  assert.equal(c.controller.proposed.gains.z.k1, 2);
  assert.equal(c.dt, 0.0005);
  assert.equal(c.record_every, 20);
  assert.equal(c.controller.proposed.rbf, false);
  assert.equal(base.controller.proposed.gains.z.k1 !== 2, true, 'the input is not changed');
  const bad = [
    [{ dt: '<b>x</b>' }, /: dt: "<b>x<\/b>" is not a number/],
    [{ 'controller.proposed.gains.z.tau': 0 }, /: controller\.proposed\.gains\.z\.tau = 0: must be greater than 0/],
    [{ 'controller.kind': 'pd' }, /: set: "controller\.kind" is not a settable field/],
    [JSON.parse('{"__proto__": 1}'), /: set: "__proto__" is not a settable field/],
    [{ dt: null }, /: dt: a null is not a value/],
    ['dt:1', /: set: must be an object/],
    [{}, /: set: names no field/],
  ];
  for (const [set, want] of bad) assert.throws(() => applySet(base, set, opts.validate), want, JSON.stringify(set));
});

test('a link\'s version and digest are read, or named when malformed', () => {
  assert.deepEqual(parse('?v=0.1.0&digest=0123456789abcdef').made, { version: '0.1.0', digest: '0123456789abcdef' });
  assert.equal(parse('').made, null);
  const s = parse('?v=<x>&digest=zz');
  assert.equal(s.made, null);
  assert.ok(s.messages.some((m) => m.startsWith('v: "<x>" is not a version')), s.messages.join('\n'));
  assert.match(encodeQuery({ preset: 'B', ctl: ['pd', 'proposed'], version: '0.1.0', digest: 'ab'.repeat(8) }), /^\?v=0\.1\.0&digest=abab/);
});

test('the front end keeps no mutable state at module level: no top-level let or var, no Map or empty Set there (the core or an instance it creates owns it)', () => {
  const dir = fileURLToPath(new URL('../src/', import.meta.url));
  const found = [];
  for (const f of readdirSync(dir).filter((x) => x.endsWith('.js'))) {
    readFileSync(join(dir, f), 'utf8').split('\n').forEach((line, i) => {
      // Only lines at column 0 are at module level (the files are indented by two).
      if (/^(export\s+)?(let|var)\s/.test(line) || /^(export\s+)?const\s+\w+\s*=\s*new\s+(Map|WeakMap|Set\(\))/.test(line)) found.push(`${f}:${i + 1}: ${line.trim()}`);
    });
  }
  assert.deepEqual(found, []);
});
