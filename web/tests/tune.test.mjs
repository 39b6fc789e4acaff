// The Tune panel and the fair section in Chromium (Playwright), against web/dist: a
// small tune run in the page gives the native CLI's `rotorlab tune` JSON to the bit
// (the exported file); Load best puts the best values into the main figures (the
// CLI's run of the tune's config gives the page's IAE); the address holds the tune
// and a bad one is named beside its field with nothing shown lost; cancel stops at
// once; every gain the form offers has a range the core accepts; the fair section
// shows the shipped report's rows, version, digest and lesson (served and in the
// single file), and Recompute finds a report of the CLI's to the bit (or names the
// first field where it differs). The page is read
// through its DOM, its downloads and its documented `rotorlab:tune`, `rotorlab:fair`
// and `rotorlab:drawn` events.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { cli, cliRun, openPage, shotsDir, useBrowser, web } from './harness.mjs';

const shots = shotsDir('TUNE_SHOTS');
const env = useBrowser();

// 2 parameters (one of them two tied paths), 2-s runs, 2 training worlds, budget 12
// (λ = 6: two generations), a held-out test on B and on D.
const SPEC = {
  scenario: 'B', controller: 'pd', set: { duration: 2 },
  params: [
    { path: 'controller.pd.gains.z.kp', range: [0.2, 400], log: true },
    { path: 'controller.pd.gains.x.kd', also: ['controller.pd.gains.y.kd'], range: [0.1, 20], log: true },
  ],
  objective: { 'iae.z': 1, 'iae.x': 0.5, 'time_saturated.u1': 0.1 },
  worlds: { random: [{ path: 'plant.m', uniform: [0.55, 0.8] }], runs: 2, seed: 1 },
  test: { runs: 3, seed: 2, scenarios: ['D'] },
  budget: 12, seed: 5,
};

async function open(query = '', url = env.server.url + query) {
  const record = () => {
    window.__tune = [];
    window.__fair = [];
    addEventListener('rotorlab:tune', (e) => window.__tune.push({ ...e.detail, at: performance.now() }));
    addEventListener('rotorlab:fair', (e) => window.__fair.push(e.detail));
  };
  return openPage(env.browser, url, { width: 1400, height: 1000, wrap: false, init: [record], drawn: true, drawnTimeout: 20000 });
}
const until = (page, state) => page.waitForFunction((s) => window.__tune.some((e) => e.state === s), state, { timeout: 120000 });
const events = (page) => page.evaluate(() => window.__tune);

/** Puts `spec` in the panel's JSON field (the form follows) and presses Run. */
async function runSpec(page, spec) {
  await page.fill('#tune-json', JSON.stringify(spec));
  await page.dispatchEvent('#tune-json', 'change');
  await page.click('#tune-run');
}

/** `rotorlab tune` of `spec`, parsed. */
function cliTune(spec) {
  const dir = mkdtempSync(join(tmpdir(), 'rotorlab-tune-'));
  try {
    const file = join(dir, 'spec.json');
    writeFileSync(file, JSON.stringify(spec));
    return JSON.parse(cli(['tune', file, '--format', 'json']));
  } finally {
    rmSync(dir, { recursive: true, force: true });
  }
}

test('a small tune in the page gives the CLI\'s `rotorlab tune` JSON to the bit; Load best puts its values into the figures', async () => {
  const { page, problems, close } = await open();
  await runSpec(page, SPEC);
  await until(page, 'done');
  const ev = await events(page);
  assert.ok(ev.filter((e) => e.state === 'progress').length >= 3, 'progress after each batch');
  // The plots: one point per evaluation.
  assert.equal(await page.locator('[data-chart="tune-convergence"]').getAttribute('data-points'), '12');
  assert.match(await page.textContent('#tune-status'), /^Done: 12 evaluations \(\d+ runs\)/);

  // The exported output equals the native CLI's, every number to the bit (JSON
  // numbers parse to the same doubles only if they are the same doubles).
  const [download] = await Promise.all([page.waitForEvent('download'), page.click('#tune-export-out')]);
  assert.equal(download.suggestedFilename(), 'rotorlab-tune-output.json');
  const out = JSON.parse(readFileSync(await download.path(), 'utf8'));
  const native = cliTune(SPEC);
  assert.equal(out.history.length, 12);
  assert.deepEqual(out.history, native.history);
  assert.deepEqual(out.best, native.best);
  assert.deepEqual(out, native);
  await page.locator('#tune-panel').screenshot({ path: join(shots, 'tune-panel.png') });

  // Load best: the best values in the main figures, with the CLI's IAE for the tune's config.
  const draws = await page.evaluate(() => window.__test.drawn.length);
  await page.click('#tune-load');
  await until(page, 'loaded');
  await page.waitForFunction((d) => window.__test.drawn.length > d, draws, { timeout: 15000 });
  const loaded = (await events(page)).find((e) => e.state === 'loaded');
  assert.equal(loaded.eval, native.best.eval);
  assert.deepEqual(loaded.values, native.best.values);
  for (const [path, v] of Object.entries(native.best.values)) {
    assert.equal(path.split('.').reduce((o, k) => o[k], loaded.config), v, path);
  }
  const iae = await page.evaluate(() => window.__test.iae());
  assert.deepEqual(Object.keys(iae), ['pd']);
  const dir = mkdtempSync(join(tmpdir(), 'rotorlab-tune-'));
  const cfg = join(dir, 'best.json');
  writeFileSync(cfg, JSON.stringify(native.config));
  assert.deepEqual(iae.pd, cliRun(['--config', cfg]).iae);
  rmSync(dir, { recursive: true, force: true });
  assert.match(await page.textContent('#tune-status'), /^Loaded the best values \(evaluation \d+\) into the figures above: PD on scenario B/);
  // The address holds the tune (and the loaded values in its set).
  await page.waitForFunction(() => (new URLSearchParams(location.search).get('set') ?? '').includes('controller.pd.gains.z.kp:'));
  const q = new URLSearchParams(await page.evaluate(() => location.search));
  assert.deepEqual(JSON.parse(q.get('tune')), SPEC);
  const set = Object.fromEntries(q.get('set').split(';').map((e) => e.split(':')));
  assert.equal(Number(set['controller.pd.gains.z.kp']), native.best.values['controller.pd.gains.z.kp']);
  assert.deepEqual(problems, []);
  await close();
});

test('the address\'s tune fills the form and runs; a bad one shows the core\'s message beside its field and loses nothing shown', async () => {
  const small = { ...SPEC, test: undefined, budget: 6 };
  delete small.test;
  const a = await open('?tune=' + encodeURIComponent(JSON.stringify(small)));
  await until(a.page, 'done');
  assert.equal(await a.page.inputValue('#tune-controller'), 'pd');
  assert.equal(await a.page.inputValue('#tune-p0-path'), 'controller.pd.gains.z.kp');
  assert.equal(await a.page.inputValue('#tune-p1-path'), 'controller.pd.gains.x.kd controller.pd.gains.y.kd');
  assert.equal(await a.page.inputValue('#tune-budget'), '6');
  assert.deepEqual(JSON.parse(await a.page.inputValue('#tune-json')), small);
  assert.deepEqual(a.problems, []);
  await a.close();

  const cases = [
    [{ ...SPEC, budget: 0 }, '#tune-budget-err', /^budget = 0: must be a whole number of evaluations from 1 to 10000$/],
    [{ ...SPEC, params: [{ path: 'controller.pd.gains.z.kq', range: [1, 2] }] }, '#tune-params-0-err', /^params\.0\.path: controller\.pd\.gains\.z\.kq: no such field; known here: kd, kp$/],
    [{ ...SPEC, params: [SPEC.params[0], { path: 'controller.pd.gains.z.kd', range: [0, 2], log: true }] }, '#tune-params-1-err', /^params\.1\.range = \[0, 2\]: a log range must lie above 0/],
    [{ ...SPEC, objective: { 'iae.q': 1 } }, '#tune-objective-err', /^objective = iae\.q: is not a metric key/],
    [{ ...SPEC, worlds: { random: [{ path: 'plant.m', uniform: [2, 1] }], runs: 2, seed: 1 } }, '#tune-random-0-err', /^worlds\.random\.0\.uniform\.0 = 2: must be at most the upper end 1$/],
    [{ ...SPEC, test: { runs: 3, seed: 1 } }, '#tune-test-err', /^test\.seed = 1: must differ from worlds\.seed/],
  ];
  for (const [spec, where, msg] of cases) {
    const text = JSON.stringify(spec);
    const { page, problems, close } = await open('?tune=' + encodeURIComponent(text));
    await page.waitForFunction(() => window.__tune.some((e) => e.state === 'invalid'));
    const ev = (await events(page)).find((e) => e.state === 'invalid');
    const shown = await page.locator(where).textContent();
    assert.match(shown, msg);
    assert.equal(shown, ev.message);
    assert.equal(await page.locator(where).isVisible(), true, where);
    // Nothing is lost: the JSON field keeps the address's text, the figures are drawn.
    assert.equal(await page.inputValue('#tune-json'), text);
    assert.equal(await page.evaluate(() => new URLSearchParams(location.search).get('tune')), text, 'the address keeps the tune');
    assert.ok(await page.evaluate(() => window.__test.drawn.length) >= 1);
    assert.deepEqual(problems, []);
    await close();
  }
});

/** The shipped report and its 64-bit FNV-1a digest, worked out here apart from the page. */
function shippedReport() {
  const text = readFileSync(join(web, 'data', 'fair.json'), 'utf8');
  let h = 0xcbf29ce484222325n;
  for (const b of Buffer.from(text, 'utf8')) h = ((h ^ BigInt(b)) * 0x100000001b3n) & 0xffffffffffffffffn;
  return { report: JSON.parse(text), h };
}

test('the fair section shows the shipped report: version, budget, digest, every controller\'s six rows and the lesson', async () => {
  const { page, problems, close } = await open();
  await page.waitForFunction(() => window.__fair.some((e) => e.state === 'shown'));
  const { report, h } = shippedReport();
  const meta = await page.textContent('#fair-meta');
  assert.ok(meta.includes(`rotorlab ${report.version}`), meta);
  assert.ok(meta.includes(`${report.options.budget} evaluations per controller`), meta);
  assert.ok(meta.includes(`digest ${h.toString(16).padStart(16, '0')}`), meta);
  const rows = await page.locator('#fair-table tbody tr').count();
  assert.equal(rows, report.entries.length * 6);
  const groups = await page.locator('#fair-table tbody th[scope="rowgroup"]').allTextContents();
  assert.deepEqual(groups, report.entries.map((e) => e.label));
  assert.deepEqual(await page.locator('#fair-objective tbody th').allTextContents(), report.entries.map((e) => e.label));
  // The evaluations column: the same budget for every controller.
  const evals = await page.locator('#fair-objective tbody tr td:nth-of-type(2)').allTextContents();
  assert.deepEqual(evals, report.entries.map((e) => String(e.evaluations)));
  assert.deepEqual(await page.locator('#fair-lesson li').allTextContents(), report.lesson);
  // The first row: PD's x, the paper's Table 4 beside rotorlab's run with the paper's gains.
  const first = await page.locator('#fair-table tbody tr').first().locator('td').allTextContents();
  const pd = report.entries[0];
  assert.equal(first[0], String(Number(pd.paper.x.toPrecision(4))));
  assert.equal(first[1], String(Number(pd.paper_gains.x.toPrecision(4))));
  await page.locator('#fair-panel').screenshot({ path: join(shots, 'fair-section.png') });
  assert.deepEqual(problems, []);
  await close();
});

test('the single file holds the shipped report: opened from file://, its fair section shows the same digest and rows', async () => {
  const dir = mkdtempSync(join(tmpdir(), 'rotorlab-file-'));
  copyFileSync(join(web, 'dist', 'rotorlab-standalone.html'), join(dir, 'rotorlab-standalone.html')); // alone in its folder
  const { page, problems, requests, close } = await open('', pathToFileURL(join(dir, 'rotorlab-standalone.html')).href);
  await page.waitForFunction(() => window.__fair.some((e) => e.state === 'shown' || e.state === 'missing'), null, { timeout: 20000 });
  const { report, h } = shippedReport();
  assert.match(await page.textContent('#fair-meta'), new RegExp(`digest ${h.toString(16).padStart(16, '0')}`));
  assert.equal(await page.locator('#fair-table tbody tr').count(), report.entries.length * 6);
  assert.deepEqual(await page.locator('#fair-lesson li').allTextContents(), report.lesson);
  assert.deepEqual(requests.filter((u) => !u.startsWith('file:') && !u.startsWith('blob:') && !u.startsWith('data:')), []);
  assert.deepEqual(problems, []);
  await close();
  rmSync(dir, { recursive: true, force: true });
});

test('Recompute runs the protocol in the page and finds the shipped report to the bit; a report that differs is named where', async () => {
  // The CLI's report of the protocol with 2-s runs and a budget of 2, served in place of data/fair.json.
  const text = cli(['fair', '--budget', '2', '--set', 'duration=2', '--format', 'json']);
  const report = JSON.parse(text);
  const altered = structuredClone(report);
  altered.entries[1].held_out.z.mean += 1e-9;
  for (const [served, want] of [[text, /it equals the shipped report, to the bit\.$/], [JSON.stringify(altered), /it differs from the shipped report, first at entries\.1\.held_out\.z\.mean \(/]]) {
    const { page, problems, close } = await open();
    await page.route('**/data/fair.json', (r) => r.fulfill({ status: 200, contentType: 'application/json', body: served }));
    await page.reload();
    await page.waitForFunction(() => window.__fair.some((e) => e.state === 'shown'));
    assert.match(await page.textContent('#fair-meta'), /2 evaluations per controller/);
    await page.click('#fair-recompute');
    await page.waitForFunction(() => window.__fair.some((e) => ['done', 'failed', 'cancelled'].includes(e.state)), null, { timeout: 120000 });
    const done = (await page.evaluate(() => window.__fair)).find((e) => e.state === 'done');
    assert.ok(done, await page.textContent('#fair-status'));
    assert.equal(done.equal, served === text);
    assert.match(await page.textContent('#fair-status'), want);
    assert.ok((await page.evaluate(() => window.__fair)).some((e) => e.state === 'progress'), 'progress while it runs');
    // The table shown is the recomputed one: the CLI's report.
    assert.deepEqual(await page.locator('#fair-lesson li').allTextContents(), report.lesson);
    assert.deepEqual(problems, []);
    await close();
  }
});

test('cancel stops a running tune at once and keeps what came back; Load best then loads the best so far', async () => {
  const big = { ...SPEC, set: { duration: 10 }, worlds: { ...SPEC.worlds, runs: 8 }, budget: 300 };
  delete big.test;
  const { page, problems, close } = await open();
  await runSpec(page, big);
  await page.waitForFunction(() => window.__tune.some((e) => e.state === 'progress' && e.evals >= 12), null, { timeout: 60000 });
  const clicked = await page.evaluate(() => { document.getElementById('tune-cancel').click(); return performance.now(); });
  await until(page, 'cancelled');
  const cancelled = (await events(page)).find((e) => e.state === 'cancelled');
  assert.ok(cancelled.at - clicked < 100, `cancelled after ${cancelled.at - clicked} ms`);
  await page.waitForTimeout(400);
  assert.deepEqual((await events(page)).filter((e) => e.at > cancelled.at && e.state === 'progress'), [], 'nothing arrives after cancel');
  assert.ok(cancelled.evals > 0 && cancelled.evals < 300, `${cancelled.evals} evaluations`);
  assert.match(await page.textContent('#tune-status'), /^Cancelled after \d+ of 300 evaluations/);
  assert.equal(await page.locator('[data-chart="tune-convergence"]').getAttribute('data-points'), String(cancelled.evals));
  assert.equal(await page.isDisabled('#tune-load'), false);
  await page.click('#tune-load');
  await until(page, 'loaded');
  assert.deepEqual(problems, []);
  await close();
});

test('the form offers every controller\'s tunable gains from the catalogue, each with a range the core accepts', async () => {
  const { page, problems, close } = await open();
  const bad = [];
  const cat = await page.evaluate(async () => (await import('/pkg/rotorlab.js')).catalogue());
  for (const c of cat.controllers) {
    await page.selectOption('#tune-controller', c.id);
    for (const k of [1, 2, 3]) await page.selectOption(`#tune-p${k}-path`, ''); // one parameter at a time
    const kind = cat.kinds.find((k) => k.id === c.kind);
    const options = (await page.locator('#tune-p0-path option').evaluateAll((os) => os.map((o) => o.value))).filter(Boolean);
    // Every gain of the kind, on every loop alone and on the x–y and φ–θ pairs.
    assert.deepEqual(new Set(options.map((o) => o.split(' ')[0].split('.').at(-1))), new Set(kind.tuning.map((t) => t.key)), c.id);
    assert.equal(options.length, kind.tuning.length * 8, c.id);
    for (const o of options) {
      await page.selectOption('#tune-p0-path', o);
      const spec = JSON.parse(await page.inputValue('#tune-json'));
      assert.equal(spec.controller, c.id);
      const err = await page.evaluate(async (s) => {
        const rl = await import('/pkg/rotorlab.js');
        try { new rl.Tuner(s).free(); return null; } catch (e) { return e.message; }
      }, spec);
      if (err) bad.push(`${c.id} ${o}: ${err}`);
    }
  }
  assert.deepEqual(bad, []);
  assert.deepEqual(problems, []);
  await close();
});

test('an address with a study and a tune runs both: the study first, then the tune on the same workers', async () => {
  const study = { scenario: 'B', controllers: ['pd'], set: { duration: 2 }, sweep: [{ path: 'controller.pd.gains.z.kp', linspace: [1, 3, 3] }] };
  const small = { ...SPEC, budget: 6 };
  delete small.test;
  const q = `?study=${encodeURIComponent(JSON.stringify(study))}&tune=${encodeURIComponent(JSON.stringify(small))}`;
  const { page, problems, close } = await open(q);
  await until(page, 'done');
  assert.match(await page.textContent('#study-status'), /^Done: 3 runs/);
  assert.match(await page.textContent('#tune-status'), /^Done: 6 evaluations/);
  assert.deepEqual(problems, []);
  await close();
});
