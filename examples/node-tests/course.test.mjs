// What a course's CI pins against the package: a bound a lesson states, and the
// exact run (its digest), so that a new release that moved a number is noticed.
import { test } from './runner.mjs'; // node:test's, or vitest's under vitest
import assert from 'node:assert/strict';
import * as rl from 'rotorlab';

test('scenario B, proposed controller: with k1 = 2 on z the z IAE stays below 1.7 and nothing diverges', () => {
  const cfg = rl.defaultConfig('B', 'proposed');
  cfg.controller.proposed.gains.z.k1 = 2;
  const run = rl.simulate(cfg);
  try {
    assert.equal(run.diverged, null);
    assert.ok(run.iae.z < 1.7, `z IAE ${run.iae.z}`); // 1.603 with rotorlab 0.1.0
    const pd = rl.simulate(rl.defaultConfig('B', 'pd'));
    assert.ok(run.iae.z < pd.iae.z, `better than PD on z (PD: ${pd.iae.z})`);
    pd.free();
  } finally {
    run.free();
  }
});

test('scenario B, proposed controller, defaults: the run is the one pinned', () => {
  const run = rl.simulate(rl.defaultConfig('B', 'proposed'));
  try {
    // `rotorlab run --scenario B --controller proposed --format json` prints the same digest.
    assert.equal(run.digest(), 'e2a6bc3585a551b1');
  } finally {
    run.free();
  }
});

test('a bad setting is an error that names the field, the value and the range', () => {
  assert.throws(() => rl.simulate({ dt: -1 }), /^Error: dt = -1: must be between/);
});
