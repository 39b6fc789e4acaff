// A grader for the saturation lesson's task (web/examples/saturation-lesson.html):
// on scenario G, with the student's two gains of the z loop, U1 is saturated for
// at most 1.5 s and the z IAE stays below 24. The student's gains come from
// STUDENT_GAINS ("k1,k2"), else from the solution below, so the file runs as is.
import { test } from './runner.mjs'; // node:test's, or vitest's under vitest
import assert from 'node:assert/strict';
import * as rl from 'rotorlab';

const SAT_MAX = 1.5; // s
const IAE_MAX = 24;

/** The lesson's run with the z loop's gains k1, k2: { sat (s), iae (z), diverged }. */
function lesson(k1, k2) {
  const cfg = rl.defaultConfig('G', 'proposed');
  cfg.controller.proposed.gains.z.k1 = k1;
  cfg.controller.proposed.gains.z.k2 = k2;
  const run = rl.simulate(cfg);
  try {
    return { sat: run.metrics.time_saturated.u1, iae: run.iae.z, diverged: run.diverged };
  } finally {
    run.free();
  }
}

const passes = ({ sat, iae, diverged }) => diverged === null && sat <= SAT_MAX && iae < IAE_MAX;

test("the student's gains meet the task", () => {
  const [k1, k2] = (process.env.STUDENT_GAINS ?? '0.5,8').split(',').map(Number);
  const r = lesson(k1, k2);
  assert.equal(r.diverged, null, `the run diverged: ${JSON.stringify(r.diverged)}`);
  assert.ok(r.sat <= SAT_MAX, `U1 saturated for ${r.sat} s (at most ${SAT_MAX} s)`);
  assert.ok(r.iae < IAE_MAX, `z IAE ${r.iae} (below ${IAE_MAX})`);
});

test('the grader tells the task from its near misses', () => {
  assert.equal(passes(lesson(1.2, 4)), false, "the preset's gains saturate for 1.94 s");
  assert.equal(passes(lesson(0.4, 4)), false, 'k1 = 0.4, k2 = 4 saturates less but its z IAE is 24.3');
});
