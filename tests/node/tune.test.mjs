// The tuner handle of the Wasm package (target/pkg-node, built by scripts/test.sh):
// `new Tuner(spec)`, ask/tell with each batch's runs spread over "workers" in any
// order, gives the native CLI's `rotorlab tune` output to the bit; bad specs throw the
// CLI's one-line message; the fair comparison's pieces (specs, paper-gain studies,
// report) are the core's.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import path from 'node:path';
import fs from 'node:fs';
import os from 'node:os';
import { cli, root } from './cli.mjs';

const require = createRequire(import.meta.url);
const rl = require(path.join(root, 'target/pkg-node/rotorlab.js'));

const spec = {
  scenario: 'B',
  controller: 'pd',
  set: { duration: 2 },
  params: [
    { path: 'controller.pd.gains.z.kp', range: [0.2, 400], log: true },
    { path: 'controller.pd.gains.x.kp', also: ['controller.pd.gains.y.kp'], range: [0.1, 20], log: true },
  ],
  objective: { 'iae.z': 1, 'iae.x': 0.5, 'time_saturated.u1': 0.1 },
  worlds: { random: [{ path: 'plant.m', uniform: [0.55, 0.8] }], runs: 3, seed: 1 },
  test: { runs: 4, seed: 2, scenarios: ['D'] },
  budget: 15,
  seed: 3,
};

/** Runs the tune to its end, each batch's jobs in the order `order` gives (a stand-in for workers). */
function tuneInJs(s, order = (n) => [...Array(n).keys()]) {
  const t = new rl.Tuner(s);
  try {
    let batch;
    let batches = 0;
    while ((batch = t.ask()) !== null) {
      const outcomes = new Array(batch.jobs.length);
      for (const i of order(batch.jobs.length)) outcomes[i] = rl.runOutcome(batch.jobs[i]);
      t.tell(outcomes);
      batches += 1;
    }
    return { out: t.output(), text: t.text(), batches, progress: t.progress() };
  } finally {
    t.free();
  }
}

test('ask/tell in JS gives the CLI tune output to the bit, in any order of the runs', () => {
  const dir = fs.mkdtempSync(path.join(os.tmpdir(), 'rotorlab-tune-'));
  const file = path.join(dir, 'spec.json');
  fs.writeFileSync(file, JSON.stringify(spec));
  const native = JSON.parse(cli(['tune', file, '--threads', '2']));
  const { out, text, batches, progress } = tuneInJs(spec, (n) => [...Array(n).keys()].reverse());
  // 15 evaluations at λ = 6: generations of 6, 6 and 3, then the tests.
  assert.equal(batches, 4);
  assert.deepEqual(progress, { runs_done: 15 * 3 + 3 + 4 + 4, runs_total: 15 * 3 + 3 + 4 + 4, evals_done: 15, budget: 15 });
  assert.equal(out.history.length, 15);
  assert.deepEqual(out.history, native.history);
  assert.deepEqual(out.best, native.best);
  assert.deepEqual(out.test, native.test);
  assert.deepEqual(out.config, native.config);
  assert.deepEqual(out, native);
  assert.deepEqual(out.best.values['controller.pd.gains.x.kp'], out.best.values['controller.pd.gains.y.kp']);
  assert.match(text, /best: evaluation \d+, objective/);
  fs.rmSync(dir, { recursive: true });
});

for (const [patch, message] of [
  [{ budget: 0 }, /^budget = 0: must be a whole number of evaluations from 1 to 10000$/],
  [{ budget: 10000 }, /^budget = .*at most 20000 runs a tune$/],
  [{ params: [{ path: 'controller.pd.gains.z.kq', range: [1, 2] }] }, /^params\.0\.path: controller\.pd\.gains\.z\.kq: no such field; known here: kd, kp$/],
  [{ params: [{ path: 'controller.pd.gains.z.kp', range: [0, 2], log: true }] }, /^params\.0\.range = \[0, 2\]: a log range must lie above 0/],
  [{ objective: { 'iae.q': 1 } }, /^objective = iae\.q: is not a metric key/],
  [{ objective: { 'iae.z': 0 } }, /^objective = .*must give at least one metric key a weight above 0/],
]) {
  test(`bad tune ${JSON.stringify(patch).slice(0, 70)} throws the CLI's message`, () => {
    assert.throws(() => new rl.Tuner({ ...spec, ...patch }), { message });
  });
}

test('tell with the wrong count throws and keeps the batch; the module stays alive', () => {
  const t = new rl.Tuner(spec);
  const batch = t.ask();
  assert.throws(() => t.tell([]), { message: /^outcomes = 0 outcomes: the batch has 18 runs$/ });
  assert.throws(() => t.tell([{ metrics: 3 }]), { message: /^outcomes\.0\.metrics: invalid type/ });
  assert.deepEqual(t.ask(), batch, 'the same batch is asked again');
  assert.throws(() => t.output(), /is not finished/);
  t.free();
  assert.equal(rl.runOutcome(rl.defaultConfig('B', 'pd')).diverged, null);
});

test('the fair pieces: one spec per controller with the same budget, worlds and objective', () => {
  const specs = rl.fairSpecs({ budget: 12 });
  assert.deepEqual(specs.map((s) => s.controller), rl.catalogue().controllers.map((c) => c.id));
  for (const s of specs) {
    assert.equal(s.budget, 12);
    assert.deepEqual(s.worlds, specs[0].worlds);
    assert.deepEqual(s.objective, specs[0].objective);
    for (const p of s.params) assert.ok(p.range[0] < p.range[1] && (!p.log || p.range[0] > 0), JSON.stringify(p));
  }
  const studies = rl.fairPaperGainStudies({ budget: 12 });
  assert.deepEqual(studies.map((s) => s.scenario), ['B', 'D', 'E']);
  assert.equal(rl.fairSpecs({})[0].budget, 160, 'the default budget');
  assert.throws(() => rl.fairSpecs({ budget: 0 }), { message: /^budget = 0/ });
  assert.throws(() => rl.fairSpecs({ budget: 3, sett: {} }), { message: /unknown field `sett`/ });
});

test('FairRun in JS gives `rotorlab fair --format json` to the bit (a small budget, 1-s worlds)', () => {
  const opts = { budget: 2, seed: 1, set: { duration: 1 } };
  const native = JSON.parse(cli(['fair', '--budget', '2', '--seed', '1', '--set', 'duration=1', '--format', 'json', '--threads', '2']));
  const run = new rl.FairRun(opts);
  try {
    let batch;
    const stages = new Set();
    while ((batch = run.ask()) !== null) {
      stages.add(batch.stage === 'paper_gains' ? `paper_gains ${batch.scenario}` : `tune ${batch.controller}`);
      run.tell(batch.jobs.map((c) => rl.runOutcome(c)));
    }
    const { runs_done, runs_total } = run.progress();
    assert.equal(runs_done, runs_total);
    assert.equal(stages.size, 3 + rl.catalogue().controllers.length);
    assert.deepEqual(run.output(), native);
    assert.match(run.markdown(), /^# Is the comparison fair\?/);
  } finally {
    run.free();
  }
  assert.throws(() => new rl.FairRun({ budget: 0 }), { message: /^budget = 0/ });
});
