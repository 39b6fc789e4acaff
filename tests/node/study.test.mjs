// The study handle of the Wasm package (built into target/pkg-node by
// scripts/test.sh): `new StudyPlan(spec)` plans once, and its methods (info,
// runIndices, config, cell, cellAt, runsOf, indexOf, describe, summarise, output,
// rowsCsv) come from the core, so chunks of rows equal the native CLI's rows to the
// bit, every cell's values and label are the core's, and bad specs throw the CLI's
// one-line message.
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
  controllers: ['proposed', 'pd'],
  set: { duration: 1 },
  sweep: [{ path: 'controller.proposed.gains.z.k1', values: [1, 3] }],
  random: [{ path: 'params.m', uniform: [0.55, 0.75] }, { path: 'disturbance.scale', normal: [1, 0.2] }],
  runs: 2,
  seed: 5,
};

/** Runs fn(plan) on a fresh plan of `s`, freed afterwards. */
function withPlan(s, fn) {
  const plan = new rl.StudyPlan(s);
  try {
    return fn(plan);
  } finally {
    plan.free();
  }
}

test('a plan says what the study expands to, with the page cap', () => withPlan(spec, (plan) => {
  const info = plan.info();
  assert.equal(plan.runs, 8);
  assert.equal(info.runs, 8);
  assert.equal(info.cells, 2);
  assert.deepEqual(info.shape, [2]);
  assert.deepEqual(info.controllers, ['proposed', 'pd']);
  assert.equal(info.max_runs, 5000);
  assert.deepEqual(rl.studyLimits(), { max_runs: 5000, max_runs_cli: 100000, max_axes: 2, max_draws_per_cell: 65536 });
}));

test('cells, their runs and their labels come from the plan and agree with the rows', () => withPlan(spec, (plan) => {
  const rows = plan.runIndices(0, 8);
  for (let c = 0; c < 2; c++) {
    const cell = plan.cell(c);
    assert.deepEqual(cell, { cell: c, coords: [c], values: [[1, 3][c]], label: `controller.proposed.gains.z.k1 = ${[1, 3][c]}` });
    assert.equal(plan.cellAt([c]), c);
    for (let k = 0; k < 2; k++) {
      const runs = plan.runsOf(c, k);
      assert.ok(runs instanceof Float64Array && runs.length === 2);
      runs.forEach((i, d) => {
        assert.equal(plan.indexOf(c, d, k), i);
        const r = rows[i];
        assert.deepEqual([r.cell, r.draw, r.controller], [cell.values, d, spec.controllers[k]]);
        const at = plan.describe(i);
        assert.deepEqual([at.index, at.cell, at.draw, at.controller, at.position, at.cell_label], [i, c, d, spec.controllers[k], k, cell.label]);
        assert.deepEqual(at.drawn, r.drawn);
      });
    }
  }
  assert.equal(plan.describe(3).label, `PD, controller.proposed.gains.z.k1 = 1, draw 1 (disturbance.scale = ${rows[3].drawn['disturbance.scale']}, params.m = ${rows[3].drawn['params.m']})`);
}));

test('rows in chunks equal one call, and the summary and CSV match the CLI (built if missing)', () => withPlan(spec, (plan) => {
  const all = plan.runIndices(0, 8);
  const chunks = [...plan.runIndices(5, 8), ...plan.runIndices(0, 5)];
  assert.deepEqual(chunks.sort((a, b) => a.index - b.index), all);
  assert.deepEqual(plan.summarise(chunks.slice().reverse()), plan.summarise(all));
  const first = all[0];
  assert.deepEqual(Object.keys(first), ['index', 'cell', 'draw', 'controller', 'drawn', 'metrics', 'diverged']);
  assert.equal(first.drawn['params.m'], all[1].drawn['params.m'], 'paired draws');
  const run = rl.simulate(plan.config(3));
  assert.deepEqual(run.metrics, all[3].metrics, 'the run of config(3) has the row\'s metrics');
  run.free();
  const file = path.join(os.tmpdir(), `rotorlab-node-study-${process.pid}.json`);
  fs.writeFileSync(file, JSON.stringify(spec));
  try {
    // The same document: every number to the bit (JS and serde_json spell some numbers differently, e.g. 1 and 1.0).
    assert.deepEqual(plan.output(all), JSON.parse(cli(['study', file, '--threads', '2'])));
    assert.equal(plan.rowsCsv(all), cli(['study', file, '--format', 'csv']));
  } finally {
    fs.rmSync(file, { force: true });
  }
}));

const bad = [
  [{ ...spec, sweep: [{ path: 'controller.proposed.gains.z.kk', values: [1] }] }, /^sweep\.0: controller\.proposed\.gains\.z\.kk: no such field/],
  [{ ...spec, sweep: [{ path: 'params.m', values: [] }] }, /^sweep\.0\.values = \[\]: an axis must hold at least one value/],
  [{ ...spec, runs: 2000 }, /^runs = 2 cells × 2000 draws × 2 controllers = 8000 runs: at most 5000 runs a study$/],
  [{ ...spec, random: [], runs: 2 }, /^runs = 2: must be 1 when random is empty/],
  [{ ...spec, seeds: 3 }, /^seeds: unknown field `seeds`/],
  [null, /^\(root\): expected a study object/],
];
for (const [s, re] of bad) {
  test(`bad study ${JSON.stringify(s)?.slice(0, 80)} throws the CLI's message`, () => {
    assert.throws(() => new rl.StudyPlan(s), (e) => e instanceof Error && re.test(e.message));
  });
}

/** fn throws an Error whose message matches re. */
const throwsMsg = (fn, re) => assert.throws(fn, (e) => e instanceof Error && re.test(e.message));

test('bad indices, cells and rows throw and leave the plan and the module alive', () => withPlan(spec, (plan) => {
  throwsMsg(() => plan.runIndices(0, 9), /^to = 9: must be a whole number from 0 to 8/);
  throwsMsg(() => plan.runIndices(1.5, 2), /^from = 1.5/);
  throwsMsg(() => plan.config(8), /^index = 8: must be a whole number from 0 to 7/);
  throwsMsg(() => plan.describe(-1), /^index = -1: must be a whole number from 0 to 7/);
  throwsMsg(() => plan.cell(2), /^cell = 2: must be a whole number from 0 to 1/);
  throwsMsg(() => plan.cellAt([2]), /^coords: must be a list of one position per sweep axis \(lengths \[2\]\)/);
  throwsMsg(() => plan.cellAt([0, 0]), /^coords: /);
  throwsMsg(() => plan.cellAt('x'), /^coords: /);
  throwsMsg(() => plan.indexOf(0, 2, 0), /^draw = 2: must be a whole number from 0 to 1/);
  throwsMsg(() => plan.runsOf(0, 2), /^position = 2: must be a whole number from 0 to 1/);
  throwsMsg(() => plan.summarise([{ index: 0 }]), /^rows\.0/);
  throwsMsg(() => plan.output([]), /^rows = 0 rows: a whole study's output needs all 8 runs/);
  assert.equal(plan.runIndices(2, 3).length, 1);
  assert.equal(new rl.StudyPlan({ scenario: 'A', controllers: ['pd'] }).describe(0).label, 'PD');
}));
