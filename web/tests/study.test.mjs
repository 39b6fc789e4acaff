// The Study panel in Chromium (Playwright), against web/dist: a small sweep and a
// small Monte Carlo, a cell loaded into the main figures with the CLI's IAE, cancel,
// the address round trip, bad input beside its control. Screenshots of both views go
// to $STUDY_SHOTS (default test-artifacts/). The page is read through its DOM and its
// documented `rotorlab:study` and `rotorlab:drawn` events (inject.mjs records the latter).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { join } from 'node:path';
import { cliRun, openPage, shotsDir, useBrowser } from './harness.mjs';

const shots = shotsDir('STUDY_SHOTS');
const env = useBrowser();

const SWEEP = {
  scenario: 'B', controllers: ['proposed'], set: { duration: 5 },
  sweep: [{ path: 'controller.proposed.gains.z.k1', linspace: [1, 3, 2] }, { path: 'controller.proposed.gains.z.k2', values: [1, 2, 4] }],
};
const MC = {
  scenario: 'B', controllers: ['pd', 'proposed'], set: { duration: 5 },
  random: [{ path: 'plant.m', uniform: [0.6, 0.8] }, { path: 'disturbance.scale', normal: [1, 0.2] }], runs: 6, seed: 3,
};
const BIG = { scenario: 'B', controllers: ['proposed'], set: { duration: 30 }, sweep: [{ path: 'controller.proposed.gains.z.k1', linspace: [0.5, 5, 21] }, { path: 'controller.proposed.gains.z.k2', linspace: [0.5, 5, 21] }] };

async function open(query = '', init = [], options = {}) {
  const recordStudy = () => {
    window.__study = [];
    addEventListener('rotorlab:study', (e) => window.__study.push({ ...e.detail, at: performance.now() }));
  };
  const p = await openPage(env.browser, env.server.url + query, { width: 1400, height: 1000, wrap: false, init: [recordStudy, ...init], drawn: true, drawnTimeout: 20000, ...options });
  return p;
}

// Until `n` events of `state`; on a timeout, the error says what the panel did and showed.
const until = (page, state, n = 1) => page.waitForFunction(([s, k]) => window.__study.filter((e) => e.state === s).length >= k, [state, n], { timeout: 60000 }).catch(async (e) => {
  const seen = await page.evaluate(() => ({
    events: window.__study.map((x) => `${x.state}${x.runs != null ? ` ${x.done ?? ''}/${x.runs}` : ''}${x.message ? `: ${x.message}` : ''}`),
    status: document.getElementById('study-status')?.textContent,
    messages: window.__test.messages(),
  })).catch(() => null);
  throw new Error(`waiting for ${n} “${state}” event(s): ${e.message}; the panel: ${JSON.stringify(seen)}`);
});
const events = (page) => page.evaluate(() => window.__study);

/** Puts `spec` in the panel's JSON field and presses Run. */
async function runSpec(page, spec) {
  await page.fill('#study-json', JSON.stringify(spec));
  await page.dispatchEvent('#study-json', 'change');
  await page.click('#study-run');
}

const cliIae = (scenario, controller, sets) => cliRun(['--scenario', scenario, '--controller', controller, ...sets.flatMap((x) => ['--set', x])]).iae;

test('a small sweep: heat map, a cell (keyboard) loads that run with the CLI\'s IAE, the address reopens it', async () => {
  const { page, problems, close } = await open();
  await runSpec(page, SWEEP);
  await until(page, 'done');
  const done = (await events(page)).find((e) => e.state === 'done');
  assert.equal(done.runs, 6);
  assert.equal(await page.locator('.study-maps canvas').count(), 1);
  assert.match(await page.textContent('#study-status'), /^Done: 6 runs/);
  await page.locator('.study-maps canvas').screenshot({ path: join(shots, 'study-sweep-small.png') });

  // The mouse: the cell k1 = 3 (second row from the bottom), k2 = 2 (second column);
  // cells are 48 px (300 px / 3 columns, at most 48) from x = 58, y = 8 px.
  const draws = await page.evaluate(() => window.__test.drawn.length);
  await page.locator('.study-maps canvas').click({ position: { x: 58 + 1.5 * 48, y: 8 + 0.5 * 48 } });
  assert.match(await page.textContent('#study-readout'), /^Run 4: Proposed, controller\.proposed\.gains\.z\.k1 = 3, controller\.proposed\.gains\.z\.k2 = 2: IAE z = /);
  await page.waitForFunction((d) => window.__test.drawn.length > d && window.__test.drawn.at(-1).runs.length === 1, draws, { timeout: 15000 });
  const iae = await page.evaluate(() => window.__test.iae());
  assert.deepEqual(Object.keys(iae), ['proposed']);
  assert.deepEqual(iae.proposed, cliIae('B', 'proposed', ['duration=5', 'controller.proposed.gains.z.k1=3', 'controller.proposed.gains.z.k2=2']));

  // The address holds the study; opening it runs the same study again.
  await page.waitForFunction(() => new URLSearchParams(location.search).has('study'));
  const search = await page.evaluate(() => location.search);
  assert.deepEqual(JSON.parse(new URLSearchParams(search).get('study')), SWEEP);
  const b = await open(search);
  await until(b.page, 'done');
  assert.deepEqual(JSON.parse(await b.page.inputValue('#study-json')), SWEEP);
  assert.equal((await events(b.page)).find((e) => e.state === 'done').runs, 6);
  assert.deepEqual([...problems, ...b.problems], []);
  await b.close();
  await close();
});

test('a small Monte Carlo: the distributions, the paired win rates, a clicked point loads its run', async () => {
  const { page, problems, close } = await open('?smetric=iae.x');
  assert.equal(await page.inputValue('#study-metric'), 'iae.x');
  await runSpec(page, MC);
  await until(page, 'summary');
  assert.equal(await page.locator('.study-strip canvas').count(), 1);
  const sentences = await page.locator('#study-wins li').allTextContents();
  assert.ok(sentences.some((s) => /^Proposed beats PD on x IAE in [\d.]+ % of 6 runs\.$/.test(s)), sentences.join('\n'));
  assert.ok(sentences.some((s) => /^PD beats Proposed on x IAE in [\d.]+ % of 6 runs\.$/.test(s)));
  await page.selectOption('#study-metric', 'iae.z');
  await page.locator('#study-panel').screenshot({ path: join(shots, 'study-montecarlo.png') });
  // The keyboard: focus the plot (PD, draw 0), up to draw 1, Enter.
  const draws = await page.evaluate(() => window.__test.drawn.length);
  await page.focus('.study-strip canvas');
  await page.keyboard.press('ArrowUp');
  await page.keyboard.press('Enter');
  await until(page, 'loaded');
  const loaded = (await events(page)).find((e) => e.state === 'loaded');
  assert.equal(loaded.controller, 'pd');
  assert.deepEqual(loaded.ctl, ['pd', 'proposed']); // the same draw, both controllers
  await page.waitForFunction((d) => window.__test.drawn.length > d, draws, { timeout: 15000 });
  assert.equal(loaded.index, 2);
  assert.match(await page.textContent('#study-readout'), /^Run 2: PD, draw 1 \(disturbance\.scale = [\d.]+, plant\.m = [\d.]+\): IAE z = [\d.]+\./);
  assert.deepEqual(problems, []);
  await close();
});

test('cancel stops a running study within 0.1 s; bad input shows the core\'s message beside its control and keeps the plots', async () => {
  const { page, problems, close } = await open();
  await runSpec(page, SWEEP);
  await until(page, 'done');
  await runSpec(page, BIG);
  await until(page, 'progress', 2);
  // The plots and the status follow the chunks while the study runs (throttled, not
  // only at the end).
  await page.waitForFunction(() => /^Running: \d+ of 441 runs…$/.test(document.getElementById('study-status').textContent), null, { timeout: 5000 });
  const clicked = await page.evaluate(() => { document.getElementById('study-cancel').click(); return performance.now(); });
  await until(page, 'cancelled');
  const ev = await events(page);
  const cancelled = ev.find((e) => e.state === 'cancelled');
  assert.ok(cancelled.at - clicked < 100, `cancelled after ${cancelled.at - clicked} ms`);
  await page.waitForTimeout(400);
  const later = (await events(page)).filter((e) => e.at > cancelled.at && e.state === 'progress');
  assert.deepEqual(later, [], 'no chunk arrives after cancel');
  assert.ok(cancelled.done < 441);
  assert.match(await page.textContent('#study-status'), /^Cancelled after \d+ of 441 runs/);

  // Bad input: an unknown field, a value out of range, too many runs.
  const cases = [
    [{ ...SWEEP, sweep: [{ path: 'controller.proposed.gains.z.k9', linspace: [1, 2, 3] }] }, '#study-sweep-0-err', /^sweep\.0: controller\.proposed\.gains\.z\.k9: no such field; known here: /],
    [{ ...SWEEP, sweep: [SWEEP.sweep[0], { path: 'duration', values: [5, -1] }] }, '#study-sweep-1-err', /^sweep\.1: duration = -1: must be greater than 0/],
    [{ ...SWEEP, sweep: [{ path: 'duration', linspace: [1, 2, 5001] }] }, '#study-sweep-0-err', /5000/],
    [{ ...MC, random: [{ path: 'plant.m', uniform: [-1, 1] }] }, '#study-random-0-err', /^random\.0\.uniform: plant\.m = -1: must be greater than 0/],
    [{ ...MC, runs: 3000, controllers: ['pd', 'proposed'] }, '#study-runs-err', /^runs = 1 cells × 3000 draws × 2 controllers = 6000 runs: at most 5000 runs a study$/],
  ];
  const shown = await page.locator('.study-maps canvas').count();
  for (const [spec, where, msg] of cases) {
    const n = (await events(page)).length;
    await runSpec(page, spec);
    await page.waitForFunction((k) => window.__study.length > k, n);
    const last = (await events(page)).at(-1);
    assert.equal(last.state, 'invalid', JSON.stringify(spec));
    const text = await page.locator(where).textContent();
    assert.match(text, msg);
    assert.equal(text, last.message);
    assert.equal(await page.locator('.study-maps canvas').count(), shown, 'the plots shown stay');
  }
  assert.deepEqual(problems, []);
  await close();
});

// In the page (an init script): every worker the page ends (inject.mjs counts those it makes: __test.workers).
function countEnded() {
  window.__ended = 0;
  const end = Worker.prototype.terminate;
  Worker.prototype.terminate = function () { window.__ended++; return end.call(this); };
}
const live = (page) => page.evaluate(() => window.__test.workers - window.__ended);

test('a study started again while it runs replaces the panel\'s workers and leaves none behind', async () => {
  const { page, problems, close } = await open('', [countEnded]);
  await runSpec(page, BIG);
  await until(page, 'progress', 2);
  const running = await live(page); // the page's and the panel's
  await page.click('#study-run'); // the same study again: the running one is cancelled, its workers ended
  await until(page, 'done');
  const ev = await events(page);
  assert.deepEqual(ev.filter((e) => e.state === 'started' || e.state === 'done').map((e) => e.state), ['started', 'started', 'done'], 'the first study was still running when it was started again');
  assert.equal(ev.find((e) => e.state === 'done').done, 441, 'every run of the second came back');
  assert.ok(await page.evaluate(() => window.__ended) >= 1, 'the running study\'s workers were ended');
  assert.equal(await live(page), running, 'as many workers as before the restart');
  assert.deepEqual(problems, []);
  await close();
});

test('the presets "RBF under a gust" (a line chart, every point drawn) and the gain map of the z loop (21 × 21, every cell coloured), with screenshots', async () => {
  const { page, problems, close } = await open();
  await page.selectOption('#study-preset', 'rbf-gust');
  await page.click('#study-run');
  await until(page, 'done');
  // 17 gust peaks × 2 controllers; one line chart with a legend of both.
  assert.equal((await events(page)).find((e) => e.state === 'done').runs, 34);
  assert.equal(await page.locator('.study-line canvas').count(), 1);
  assert.deepEqual(await page.locator('#study-plots .legend li').allTextContents(), ['Proposed', 'Proposed, no RBF']);
  // The keyboard walks the points in the core's order: the first gust peak, then the next.
  await page.focus('.study-line canvas');
  assert.match(await page.textContent('#study-readout'), /^Run 0: Proposed, disturbance\.terms\.0\.peak = 0: IAE x = \d/);
  await page.keyboard.press('ArrowRight');
  assert.match(await page.textContent('#study-readout'), /^Run 2: Proposed, disturbance\.terms\.0\.peak = 0\.5: IAE x = \d/);
  await page.keyboard.press('ArrowDown');
  assert.match(await page.textContent('#study-readout'), /^Run 3: Proposed, no RBF, disturbance\.terms\.0\.peak = 0\.5: IAE x = \d/);
  await page.locator('#study-plots').screenshot({ path: join(shots, 'study-rbf-gust-line.png') });

  await page.selectOption('#study-preset', 'gain-map-z');
  await page.click('#study-run');
  await until(page, 'done', 2);
  assert.equal((await events(page)).filter((e) => e.state === 'done')[1].runs, 441);
  assert.match(await page.textContent('#study-status'), /^Done: 441 runs/);
  // Every one of the 21 × 21 cells has its colour (none left grey, "not run yet"): the
  // centre pixel of each cell, 14 px square (300 px / 21) from (58, 8).
  const grey = await page.locator('.study-maps canvas').evaluate((c) => {
    const g = c.getContext('2d');
    const dpr = c.width / c.clientWidth;
    let n = 0;
    for (let j = 0; j < 21; j++) {
      for (let i = 0; i < 21; i++) {
        const [r, gg, b] = g.getImageData(Math.round((58 + (i + 0.5) * 14) * dpr), Math.round((8 + (j + 0.5) * 14) * dpr), 1, 1).data;
        if ((r === 0xf3 && gg === 0xf4 && b === 0xf6) || (r === 255 && gg === 255 && b === 255)) n++;
      }
    }
    return n;
  });
  assert.equal(grey, 0, `${grey} of 441 cells not drawn`);
  await page.locator('#study-plots').screenshot({ path: join(shots, 'study-gain-map-z.png') });
  assert.deepEqual(problems, []);
  await close();
});

test('every parameter the panel offers is a field the core accepts, over the whole range the form gives it', async () => {
  const { page, problems, close } = await open();
  const r = await page.evaluate(async () => {
    const rl = await import('/pkg/rotorlab.js');
    const { parameterList } = await import('/src/studypresets.js');
    const cat = rl.catalogue();
    const list = parameterList(cat);
    const bad = [];
    for (const p of list) {
      const scenario = p.path.startsWith('disturbance.terms') ? 'E' : 'B';
      try {
        new rl.StudyPlan({ scenario, controllers: cat.controllers.map((c) => c.id), sweep: [{ path: p.path, values: [p.min, p.max] }] }).free();
      } catch (e) {
        bad.push(`${p.path} [${p.min}, ${p.max}]: ${e.message ?? e}`);
      }
    }
    return { n: list.length, bad };
  });
  assert.ok(r.n > 40, `${r.n} parameters`);
  assert.deepEqual(r.bad, []);
  assert.deepEqual(problems, []);
  await close();
});

test('a study whose worker stops answering is stopped after a minute, with a message; the next study runs in fresh workers', async () => {
  // worker.js's test wrapper (wrap) obeys the fault; Playwright's clock moves the page a minute on.
  const { page, context, problems, close } = await open('', [countEnded], { wrap: true, clock: true });
  await page.evaluate(() => window.__test.studyFaults.push('hang'));
  const size = await page.evaluate(() => Math.max(1, Math.min(16, navigator.hardwareConcurrency || 2))); // the panel's workers (studypool.js)
  await runSpec(page, SWEEP);
  await until(page, 'started');
  await page.waitForTimeout(1500); // the other workers' chunks come back; the one that hangs never does
  const stuck = await events(page);
  assert.equal(stuck.filter((e) => ['done', 'failed'].includes(e.state)).length, 0, 'waiting on the worker that hangs');
  assert.ok(stuck.at(-1).done < 6, JSON.stringify(stuck.at(-1)));
  const running = await live(page); // the page's and the panel's
  await context.clock.fastForward('01:01');
  await until(page, 'failed');
  assert.match(await page.textContent('#study-general-err'), /^a study worker did not answer within 60 s; stopped, and the workers ended/);
  assert.equal(await live(page), running - size, 'the panel\'s workers were ended');
  // The next study starts fresh ones and runs to the end.
  await page.evaluate(() => window.__study.splice(0));
  await runSpec(page, SWEEP);
  await until(page, 'done');
  assert.equal((await events(page)).find((e) => e.state === 'done').runs, 6);
  assert.equal(await live(page), running, 'a fresh set of study workers, no more');
  assert.deepEqual(problems, []);
  await close();
});
