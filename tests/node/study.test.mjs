// The study exports of the Wasm package (built into target/pkg-node by
// scripts/test.sh): expandStudy, runStudyIndices, summariseStudy,
// studyRunConfig, studyOutput, studyRowsCsv and studyLimits come from the
// core, so chunks of rows equal the native CLI's rows to the bit, and bad
// specs throw the CLI's one-line message.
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

test('expandStudy says what the study expands to, with the page cap', () => {
  const info = rl.expandStudy(spec);
  assert.equal(info.runs, 8);
  assert.equal(info.cells, 2);
  assert.deepEqual(info.shape, [2]);
  assert.deepEqual(info.controllers, ['proposed', 'pd']);
  assert.equal(info.max_runs, 5000);
  assert.deepEqual(rl.studyLimits(), { max_runs: 5000, max_runs_cli: 100000, max_axes: 2, max_draws_per_cell: 65536 });
});

test('rows in chunks equal one call, and the summary and CSV match the CLI (built if missing)', () => {
  const all = rl.runStudyIndices(spec, 0, 8);
  const chunks = [...rl.runStudyIndices(spec, 5, 8), ...rl.runStudyIndices(spec, 0, 5)];
  assert.deepEqual(chunks.sort((a, b) => a.index - b.index), all);
  assert.deepEqual(rl.summariseStudy(spec, chunks.slice().reverse()), rl.summariseStudy(spec, all));
  const first = all[0];
  assert.deepEqual(Object.keys(first), ['index', 'cell', 'draw', 'controller', 'drawn', 'metrics', 'diverged']);
  assert.equal(first.drawn['params.m'], all[1].drawn['params.m'], 'paired draws');
  const cfg = rl.studyRunConfig(spec, 3);
  const run = rl.simulate(cfg);
  assert.deepEqual(run.metrics, all[3].metrics, 'the run of studyRunConfig has the row\'s metrics');
  run.free();
  const file = path.join(os.tmpdir(), `rotorlab-node-study-${process.pid}.json`);
  fs.writeFileSync(file, JSON.stringify(spec));
  try {
    // The same document: every number to the bit (JS and serde_json spell some numbers differently, e.g. 1 and 1.0).
    assert.deepEqual(rl.studyOutput(spec, all), JSON.parse(cli(['study', file, '--threads', '2'])));
    assert.equal(rl.studyRowsCsv(spec, all), cli(['study', file, '--format', 'csv']));
  } finally {
    fs.rmSync(file, { force: true });
  }
});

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
    assert.throws(() => rl.expandStudy(s), (e) => e instanceof Error && re.test(e.message));
  });
}

/** fn throws an Error whose message matches re. */
const throwsMsg = (fn, re) => assert.throws(fn, (e) => e instanceof Error && re.test(e.message));

test('bad indices and rows throw and leave the module alive', () => {
  throwsMsg(() => rl.runStudyIndices(spec, 0, 9), /^to = 9: must be a whole number from 0 to 8/);
  throwsMsg(() => rl.runStudyIndices(spec, 1.5, 2), /^from = 1.5/);
  throwsMsg(() => rl.studyRunConfig(spec, 8), /^index = 8: must be a whole number from 0 to 7/);
  throwsMsg(() => rl.summariseStudy(spec, [{ index: 0 }]), /^rows\.0/);
  throwsMsg(() => rl.studyOutput(spec, []), /^rows = 0 rows: a whole study's output needs all 8 runs/);
  assert.equal(rl.runStudyIndices(spec, 2, 3).length, 1);
});
