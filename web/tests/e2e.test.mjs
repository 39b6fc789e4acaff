// End-to-end tests of the playground in Chromium (Playwright), against web/dist.
//   node --test web/tests/          (from the repository root; builds web/dist first)
// The page is read through its DOM and its events; what else a test needs is
// injected by inject.mjs (nothing of it ships: the last test checks that).
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { readFileSync, readdirSync } from 'node:fs';
import { join } from 'node:path';
import { cli, cliIae, openPage, shotsDir, shownText, useBrowser, web } from './harness.mjs';

const artifacts = shotsDir();
const env = useBrowser();

/** A fresh page on `query`, waiting for the first complete plot (`wrap`, `timeoutMs`: see inject.mjs). */
const open = (query = '', { width = 1366, height = 768, wait = true, wrap = true, timeoutMs } = {}) =>
  openPage(env.browser, env.server.url + query, { width, height, wrap, timeoutMs, drawn: wait });

// What the page has shown: draws so far (rotorlab:drawn events), the last one's IAE per run, the messages.
const seen = (page) => page.evaluate(() => ({
  draws: window.__test.drawn.length, gen: window.__test.drawn.at(-1)?.gen, iae: window.__test.iae(), messages: window.__test.messages(),
}));
// Waits until a draw newer than `draws` has happened.
const nextDraw = (page, draws) => page.waitForFunction((d) => window.__test.drawn.length > d, draws, { timeout: 10000 });
const chartData = (page, id) => page.evaluate((c) => window.__test.chartData(c), id);
const xRange = (page, id) => page.evaluate((c) => window.__test.xRange(c), id);

test('main view loads cleanly, every figure has data, every control is labelled', async () => {
  const { page, problems, close } = await open('', { wrap: false }); // the shipped modules only
  const charts = ['pos-x', 'pos-y', 'pos-z', 'att-phi', 'att-theta', 'att-psi', 'u1', 'lam-z', 'u2', 'u3', 'u4', 'rbf-pos', 'rbf-att', 'theta-norm', 'path'];
  // Figures off screen draw when the page is idle.
  await page.waitForFunction((cs) => cs.every((c) => window.__test.points()[c] === 3000), charts, { timeout: 15000 }).catch(() => {});
  const points = await page.evaluate(() => window.__test.points());
  for (const c of charts) assert.equal(points[c], 3000, `${c}: ${points[c]} points`);
  const first = await page.evaluate(() => window.__test.drawn[0]);
  assert.ok(first.gen >= 1 && first.latency > 0, JSON.stringify(first));
  assert.deepEqual(first.runs.map((r) => r.ctl), ['pd', 'proposed']);
  for (const r of first.runs) {
    assert.match(r.digest, /^[0-9a-f]{16,}$/);
    assert.equal(r.diverged, null);
    assert.equal(typeof r.metrics.iae.x, 'number');
  }
  assert.equal(first.points['pos-x'], 3000, 'the visible charts are drawn before the event');
  assert.equal(await page.locator('.figure canvas').count() >= charts.length, true);
  assert.equal(await page.locator('#notes li').count(), (await page.evaluate(() => document.querySelectorAll('#notes li').length)));
  assert.ok(await page.locator('#notes li').count() >= 5);
  assert.match(await shownText(page.locator('#notes')), /controller\.proposed\.filter_start/);
  await page.evaluate(() => scrollTo(0, 0)); // the screenshots below show the page as it opens
  const unlabelled = await page.evaluate(() => [...document.querySelectorAll('input, select, textarea')]
    .filter((e) => !e.closest('[hidden]') && e.labels.length === 0 && !e.getAttribute('aria-label')).map((e) => e.id || e.outerHTML));
  assert.deepEqual(unlabelled, []);
  assert.equal(await page.locator('link[rel=icon][href="data:,"]').count(), 1);
  assert.match(await page.locator('#site-foot').innerText(), /http\(s\).*file:\/\/.*scripts\/start\.sh/s);
  await page.waitForTimeout(200);
  await page.screenshot({ path: join(artifacts, 'main.png'), fullPage: true });
  await page.screenshot({ path: join(artifacts, 'main-viewport.png') });
  assert.deepEqual(problems, []);
  await close();
});

test('metrics table for preset B shows the native CLI IAE digits of every controller preset, beside the paper', async () => {
  const all = JSON.parse(cli(['scenarios', '--json'])).controllers.map((c) => c.id);
  const { page, problems, close } = await open(`?preset=B&ctl=${all.join(',')}`);
  await page.locator('#metrics-table').scrollIntoViewIfNeeded();
  for (const ctl of all) await page.waitForSelector(`#metrics-table td[data-ctl="${ctl}"]`);
  for (const ctl of all) {
    const want = cliIae('B', ctl);
    for (const [dof, digits] of Object.entries(want)) {
      const cell = page.locator(`#metrics-table td[data-ctl="${ctl}"][data-dof="${dof}"]`);
      assert.equal(await cell.getAttribute('data-iae'), digits, `${ctl} ${dof}`);
      assert.equal(await cell.getAttribute('title'), digits, `${ctl} ${dof} title`);
    }
  }
  const text = await page.locator('#metrics-table').innerText();
  assert.match(text, /Table 4/);
  assert.match(text, /1\.119/); // the paper's proposed x
  assert.match(text, /0\.7158/);
  assert.deepEqual(problems, []);
  await close();
});

test('moving gain sliders (pointer value and keyboard) changes the plots, the IAE and the URL', async () => {
  const { page, problems, close } = await open();
  const before = await seen(page);
  const data0 = await chartData(page, 'pos-x');
  await page.locator('#proposed-pos-k1-slider').fill('0.6'); // log10 scale: k1 = 3.98
  await nextDraw(page, before.draws);
  const after1 = await seen(page);
  assert.equal(await page.locator('#proposed-pos-k1').inputValue(), '3.98');
  assert.notEqual(after1.iae.proposed.x, before.iae.proposed.x);
  assert.equal(after1.iae.pd.x, before.iae.pd.x, 'PD does not use the proposed gains');
  assert.notDeepEqual(await chartData(page, 'pos-x'), data0);
  // Keyboard: focus the PD slider and step it.
  await page.locator('#pd-pos-kp-slider').focus();
  await page.keyboard.press('ArrowRight');
  await nextDraw(page, after1.draws);
  const after2 = await seen(page);
  assert.notEqual(after2.iae.pd.x, after1.iae.pd.x);
  // The URL holds only what differs from the preset, and reopens the same view.
  await page.waitForFunction(() => location.search.includes('pd.gains.x.kp'));
  const url = new URL(page.url());
  assert.match(url.search, /set=controller\.proposed\.gains\.x\.k1:3\.98;/);
  const again = await open(url.search);
  assert.deepEqual((await seen(again.page)).iae, after2.iae);
  await again.close();
  // The address follows 1 s after the last change, and at once when the page is left.
  const after3 = await seen(page);
  await page.locator('#pd-pos-kp-slider').press('ArrowRight');
  await nextDraw(page, after3.draws);
  const kp = await page.locator('#pd-pos-kp').inputValue();
  const left = await page.evaluate(() => {
    const was = decodeURIComponent(location.search);
    window.dispatchEvent(new Event('pagehide'));
    return { was, now: decodeURIComponent(location.search) };
  });
  assert.ok(left.now.includes(`controller.pd.gains.x.kp:${kp}`), `${left.now} has kp = ${kp}`);
  // (On a machine slow enough for the 1-s timer to come first, both already have it.)
  if (!left.was.includes(`controller.pd.gains.x.kp:${kp}`)) assert.notEqual(left.now, left.was, 'pagehide writes the pending address');
  assert.deepEqual(problems, []);
  await close();
});

test('the RBF switch off runs the proposed controller without the estimator, as the CLI\'s proposed-no-rbf', async () => {
  const { page, problems, close } = await open('?ctl=proposed');
  const before = await seen(page);
  await page.waitForFunction(() => window.__test.points()['rbf-pos'] === 3000); // off screen: drawn when idle
  await page.locator('#rbf').uncheck();
  await nextDraw(page, before.draws);
  const after = await seen(page);
  const want = cliIae('B', 'proposed-no-rbf');
  for (const [dof, digits] of Object.entries(want)) assert.equal(String(after.iae.proposed[dof]), digits, dof);
  await page.waitForFunction(() => window.__test.points()['rbf-pos'] === 0);
  assert.match(await shownText(page.locator('[data-chart="rbf-pos"] .placeholder')), /only in “Proposed” with the RBF on/);
  await page.waitForFunction(() => location.search.includes('controller.proposed.rbf:false'));
  assert.deepEqual(problems, []);
  await close();
});

test('a bad value typed in a field shows a message beside it and keeps the last plots', async () => {
  const { page, close } = await open();
  const before = await seen(page);
  const data0 = await chartData(page, 'pos-x');
  await page.locator('#dt').fill('0.5');
  await page.locator('#dt').press('Enter');
  await assert.doesNotReject(page.locator('#dt-err').waitFor({ state: 'visible' }));
  assert.match(await page.locator('#dt-err').innerText(), /^dt = 0\.5: must be between/);
  assert.equal(await page.locator('#dt').getAttribute('aria-invalid'), 'true');
  await page.locator('#proposed-pos-k1').fill('abc');
  await page.locator('#proposed-pos-k1').press('Enter');
  assert.match(await page.locator('#proposed-pos-k1-err').innerText(), /not a number/);
  await page.locator('#proposed-att-k2').fill('-3');
  await page.locator('#proposed-att-k2').press('Tab');
  assert.match(await page.locator('#proposed-att-k2-err').innerText(), /^controller\.proposed\.gains\.phi\.k2 = -3: must be greater than 0/);
  await page.waitForTimeout(300);
  const after = await seen(page);
  assert.equal(after.draws, before.draws, 'no redraw');
  assert.deepEqual(after.iae, before.iae);
  assert.deepEqual(await chartData(page, 'pos-x'), data0);
  // Fixing the value clears the message and re-runs.
  await page.locator('#dt').fill('0.002');
  await page.locator('#dt').press('Enter');
  await nextDraw(page, before.draws);
  assert.equal(await page.locator('#dt-err').isVisible(), false);
  assert.equal(await page.locator('#dt').getAttribute('aria-invalid'), null);
  await close();
});

test('RBF centres survive a count of 1; hints are described; plots zoom from the keyboard', async () => {
  const { page, problems, close } = await open('?ctl=proposed');
  const n = page.locator('#rbf-centres-n');
  await page.locator('#rbf-centres-n-slider').evaluate((e) => e.closest('details').setAttribute('open', ''));
  const hint = await n.getAttribute('aria-describedby');
  assert.deepEqual(hint.split(' '), ['rbf-centres-n-hint', 'rbf-centres-n-err']);
  assert.match(await page.locator('#rbf-centres-n-hint').textContent(), /n² neurons per loop/);
  assert.equal(await page.locator('#rbf-centres-n-slider').getAttribute('aria-describedby'), hint);
  let h = await seen(page);
  await n.fill('1');
  await n.press('Enter');
  await nextDraw(page, h.draws);
  await page.waitForFunction(() => location.search.includes('rbf_centres:0'));
  assert.equal(await page.locator('#rbf-centres-lo').inputValue(), '-2');
  assert.equal(await page.locator('#rbf-centres-hi').inputValue(), '2');
  h = await seen(page);
  await n.fill('5');
  await n.press('Enter');
  await nextDraw(page, h.draws);
  await page.waitForFunction(() => !location.search.includes('rbf_centres')); // back to the preset's -2..2
  // Equal min and max would give equal centres: rejected beside the field, then cleared.
  const lo = page.locator('#rbf-centres-lo');
  await lo.fill('2');
  await lo.press('Enter');
  assert.match(await page.locator('#rbf-centres-lo-err').innerText(), /centre min must be below centre max/);
  assert.equal(await lo.getAttribute('aria-invalid'), 'true');
  h = await seen(page);
  await lo.fill('-3');
  await lo.press('Enter');
  await nextDraw(page, h.draws);
  assert.equal(await lo.getAttribute('aria-invalid'), null);
  assert.equal(await page.locator('#rbf-centres-lo-err').isVisible(), false);
  // Keyboard zoom: every chart follows; Full restores the whole run.
  const full = await xRange(page, 'pos-x');
  await page.locator('#fig-position .zoom-in').focus();
  await page.keyboard.press('Enter');
  const zoomed = [await xRange(page, 'pos-x'), await xRange(page, 'att-phi')];
  assert.ok(Math.abs((zoomed[0][1] - zoomed[0][0]) - (full[1] - full[0]) / 2) < 1e-9, JSON.stringify({ full, zoomed }));
  assert.deepEqual(zoomed[1], zoomed[0]);
  await page.locator('#fig-attitude .zoom-reset').press('Enter');
  assert.deepEqual(await xRange(page, 'pos-x'), full);
  assert.deepEqual(problems, []);
  await close();
});

test('hovering a chart reads out t and every series there, on every synced chart', async () => {
  const { page, problems, close } = await open();
  // u1 is below the fold: drawn once the page is idle, then it follows the cursor too.
  await page.locator('[data-chart="u1"] .u-over').waitFor({ state: 'attached' });
  const over = page.locator('[data-chart="pos-x"] .u-over');
  const box = await over.boundingBox();
  await page.mouse.move(box.x + box.width * 0.5, box.y + box.height * 0.5);
  const readout = (id) => page.locator(`[data-chart="${id}"] .readout`);
  await readout('pos-x').waitFor({ state: 'visible' });
  const x = await readout('pos-x').innerText();
  // format.js: four significant digits with the trailing zeros dropped (t = 15 s, not 15.00 s), the minus sign U+2212.
  assert.match(x, /^t = 1[45](\.\d+)? s · .+ −?\d/, x);
  const t = x.split(' · ')[0];
  // The cursor is synchronised: another figure's chart reads out the same instant.
  const u1 = await readout('u1').innerText();
  assert.equal(u1.split(' · ')[0], t, u1);
  assert.ok(u1.split(' · ').length >= 3, u1);
  await page.screenshot({ path: join(artifacts, 'readout.png'), clip: { x: box.x - 80, y: box.y - 40, width: box.width + 100, height: box.height + 60 } });
  await page.mouse.move(2, 2);
  await readout('pos-x').waitFor({ state: 'hidden' });
  assert.deepEqual(problems, []);
  await close();
});

test('a worker that fails, traps or hangs is replaced, with a message; the next change runs', async () => {
  const { page, problems, close } = await open('?ctl=pd', { timeoutMs: 1500 });
  const slider = page.locator('#pd-pos-kp-slider');
  const before = await seen(page);
  const faults = [
    ['crash', /PD: simulation worker failed: .*test fault; the worker was restarted/],
    ['trap', /PD: the simulation crashed \(RuntimeError: unreachable \(test fault\)\); the worker was restarted/],
    ['hang', /PD: the simulation worker did not answer within 1\.5 s; the worker was restarted/],
  ];
  for (const [i, [fault, want]] of faults.entries()) {
    await page.evaluate((f) => window.__test.faults.push(f), fault);
    await slider.focus();
    await page.keyboard.press('ArrowRight');
    await page.waitForFunction((n) => window.__test.messages().some((m) => m.includes('restarted')) && window.__test.pool.restarts === n, i + 1);
    assert.match(await page.locator('#messages').innerText(), want);
    assert.match(await page.locator('#messages').innerText(), /last run that worked/);
  }
  assert.equal((await seen(page)).draws, before.draws, 'the failed runs drew nothing');
  await page.keyboard.press('ArrowRight');
  await nextDraw(page, before.draws);
  const after = await seen(page);
  assert.deepEqual(after.messages, []);
  assert.notEqual(after.iae.pd.x, before.iae.pd.x);
  assert.equal(await page.evaluate(() => window.__test.pool.workers.filter((w) => !w.dead).length),
    await page.evaluate(() => window.__test.pool.workers.length));
  assert.deepEqual(problems, []);
  await close();
});

test('a diverging run shows a message above the plots and keeps the last plots', async () => {
  const { page, close } = await open('?ctl=pd');
  const before = await seen(page);
  await page.locator('#pd-att-kd').fill('0');
  await page.locator('#pd-att-kd').press('Enter');
  await page.waitForFunction(() => window.__test.messages().some((m) => m.includes('diverged')));
  const msg = await page.locator('#messages').innerText();
  assert.match(msg, /PD diverged at t = [\d.]+ s/);
  assert.match(msg, /last run that worked/);
  const after = await seen(page);
  assert.equal(after.draws, before.draws);
  assert.deepEqual(after.iae, before.iae);
  await close();
});

test('a garbled or hostile URL shows a message naming the parameter and uses the defaults', async () => {
  const want = cliIae('B', 'proposed');
  for (const q of ['?preset=Z&set=%%%', '?set=dt:<script>window.__pwned=1</script>', '?ctl=<img src=x onerror=alert(1)>&fig=%3Cb%3E&embed=2']) {
    const { page, problems, close } = await open(q);
    const h = await seen(page);
    assert.ok(h.messages.length > 0, q);
    const shown = await page.locator('#messages').innerText();
    if (q.includes('preset=Z')) { assert.match(shown, /preset: "Z" is not a preset/); assert.match(shown, /set: "%%%" is not path:value/); }
    if (q.includes('script')) assert.match(shown, /set: dt: "<script>window.__pwned=1<\/script>" is not a number; using the default \(0\.001\)/);
    if (q.includes('img')) assert.match(shown, /ctl: "<img src=x onerror=alert\(1\)>" is not a controller/);
    assert.equal(await page.evaluate(() => document.querySelectorAll('#messages script, #messages img, #messages b').length), 0);
    assert.equal(await page.evaluate(() => window.__pwned ?? null), null);
    assert.equal(await page.locator('#dt').inputValue(), '0.001');
    const iae = await page.locator('#metrics-table td[data-ctl="proposed"][data-dof="x"]').getAttribute('data-iae');
    assert.equal(iae, want.x);
    assert.deepEqual(problems, []);
    await close();
  }
});

test('a link that sets what no control shows (a true plant, sensor noise) says so under the scenario, until the preset is reset', async () => {
  const { page, problems, close } = await open('?set=plant.m:0.78;sensor_noise.position:0.01;controller.proposed.gains.z.k1:2;record_every:5');
  const extra = page.locator('#preset-extra');
  assert.equal(await extra.isVisible(), true);
  // The gain has a control (it shows there), so only the other two are listed.
  assert.equal(await extra.innerText(), 'Also set, with no control here: record_every = 5; sensor_noise.position = 0.01; plant.m = 0.78.');
  const draws = (await seen(page)).draws;
  await page.getByRole('button', { name: 'Reset to the preset' }).click();
  await nextDraw(page, draws);
  assert.equal(await extra.isVisible(), false);
  await page.waitForFunction(() => location.search === '', null, { timeout: 5000 });
  assert.deepEqual(problems, []);
  await close();
});

test('embed mode renders one figure and a few controls', async () => {
  const { page, problems, close } = await open('?embed=1&fig=position&ctl=proposed,backstepping', { width: 760, height: 560 });
  assert.equal(await page.locator('#sidebar').isVisible(), false);
  // The header is out of sight but still the page's h1 for screen readers.
  const head = await page.locator('#site-head').boundingBox();
  assert.ok(head.width <= 1 && head.height <= 1, `header out of sight: ${JSON.stringify(head)}`);
  assert.equal(await page.getByRole('heading', { level: 1 }).count(), 1);
  assert.equal(await page.locator('.figure').count(), 1);
  const points = await page.evaluate(() => window.__test.points());
  for (const c of ['pos-x', 'pos-y', 'pos-z']) assert.equal(points[c], 3000);
  const box = await page.locator('#fig-position').boundingBox();
  assert.ok(box.y + box.height <= 562, `figure fits the iframe: ${JSON.stringify(box)}`);
  await page.screenshot({ path: join(artifacts, 'embed.png') });
  const before = await seen(page);
  await page.locator('#embed-ctl-pd').check();
  await nextDraw(page, before.draws);
  assert.deepEqual(Object.keys((await seen(page)).iae).sort(), ['backstepping', 'pd', 'proposed']);
  assert.ok((await page.locator('#open-full').getAttribute('href')) !== null);
  assert.deepEqual(problems, []);
  await close();
  const p2 = await open('?embed=1&fig=path', { width: 640, height: 420 });
  assert.equal((await p2.page.evaluate(() => window.__test.points())).path, 3000);
  await p2.page.screenshot({ path: join(artifacts, 'embed-path.png') });
  await p2.close();
});

test('scenario C shows peak U1 commanded and applied; exports CSV, JSON and PNG', async () => {
  const { page, problems, close } = await open('?preset=C&ctl=proposed');
  await page.locator('#inputs-table').scrollIntoViewIfNeeded();
  const cmd = Number(await page.locator('#inputs-table td[data-peak-u1-cmd]').getAttribute('data-peak-u1-cmd'));
  const applied = Number(await page.locator('#inputs-table td[data-peak-u1-applied]').getAttribute('data-peak-u1-applied'));
  assert.ok(cmd > 150 && cmd < 250, `peak U1 commanded ${cmd}`);
  assert.equal(applied, 107);
  const [csv] = await Promise.all([page.waitForEvent('download'), page.locator('#export-csv').click()]);
  const text = readFileSync(await csv.path(), 'utf8');
  assert.match(text, /^t,x,y,z,/);
  assert.equal(text.trim().split('\n').length, 3001);
  const [json] = await Promise.all([page.waitForEvent('download'), page.locator('#export-json').click()]);
  const doc = JSON.parse(readFileSync(await json.path(), 'utf8'));
  assert.equal(doc.preset, 'C');
  assert.equal(doc.config.reference.z.offset, 9);
  assert.equal(doc.columns.u1.length, 3000);
  const [png] = await Promise.all([page.waitForEvent('download'), page.locator('#fig-thrust .fig-head button.png').click()]);
  assert.deepEqual([...readFileSync(await png.path()).subarray(0, 4)], [0x89, 0x50, 0x4e, 0x47]);
  assert.equal(png.suggestedFilename(), 'rotorlab-thrust.png');
  assert.deepEqual(problems, []);
  await close();
});

test('each figure\'s summary speaks of what it shows: the thrust its time at the limit, the RBF its estimate\'s error, the weights their growth; politely', async () => {
  const { page, problems, close } = await open('?preset=C&ctl=pd,proposed');
  await page.waitForFunction(() => ['u1', 'rbf-pos', 'rbf-att', 'theta-norm'].every((c) => window.__test.points()[c] === 3000), null, { timeout: 15000 });
  const text = (id) => shownText(page.locator(`#fig-${id} .summary`));
  const [position, thrust, rbf, theta] = [await text('position'), await text('thrust'), await text('rbf'), await text('theta')];
  assert.equal(new Set([position, thrust, rbf, theta]).size, 4, [position, thrust, rbf, theta].join('\n'));
  for (const id of ['position', 'thrust', 'rbf', 'theta']) assert.equal(await page.locator(`#fig-${id} .summary`).getAttribute('aria-live'), 'polite');
  const sig = (v, n = 3) => String(Number(v.toPrecision(n)));
  // Thrust: the primary (proposed) run's time at the U1 limit and its peak command, as the metrics have them.
  const { metrics } = (await page.evaluate(() => window.__test.drawn.at(-1).runs)).find((r) => r.ctl === 'proposed');
  assert.ok(metrics.time_saturated.u1 > 0, 'scenario C saturates U1');
  assert.ok(thrust.includes(`U1 is held at its 107 N limit for ${sig(metrics.time_saturated.u1)} s, its command peaking at ${sig(metrics.peak_cmd.u1, 4)} N`), thrust);
  assert.match(thrust, /λz, the anti-saturation state of Proposed, goes as far as [-−]?[\d.]+ N\./);
  // RBF and weights: recomputed here from the lines the charts draw.
  const drawn = await page.evaluate(() => {
    const plot = (id) => [...window.__test.plots].find((u) => u.root.isConnected && u.root.closest('[data-chart]')?.dataset.chart === id);
    const rms = (a) => Math.sqrt(a.reduce((s, v) => s + v * v, 0) / a.length);
    const errors = (id) => {
      const u = plot(id);
      const out = [];
      for (let k = 1; k < u.series.length; k += 2) {
        const [dhat, delta] = [u.data[k], u.data[k + 1]];
        out.push({ axis: u.series[k].label.replace('Δ̂ ', ''), err: rms(Array.from(dhat, (v, i) => v - delta[i])), size: rms(Array.from(delta)) });
      }
      return out.reduce((b, x) => (x.err > b.err ? x : b));
    };
    const w = plot('theta-norm');
    const peaks = w.series.slice(1).map((s, k) => ({ axis: s.label.replace('‖θ̂‖ ', ''), peak: Math.max(...w.data[k + 1]) })).sort((a, b) => b.peak - a.peak);
    return { pos: errors('rbf-pos'), att: errors('rbf-att'), peaks };
  });
  for (const [w, head] of [[drawn.pos, 'is furthest from the true disturbance Δ in'], [drawn.att, 'Among the attitude loops it is furthest in']]) {
    assert.ok(rbf.includes(`${head} ${w.axis}: an RMS error of ${sig(w.err)} `), `${rbf}\n${JSON.stringify(w)}`);
    assert.ok(rbf.includes(w.size > 0 ? `against an RMS Δ of ${sig(w.size)} ` : 'where there is no disturbance (Δ = 0)'), rbf);
  }
  assert.ok(theta.includes(`the RBF weights grow most in the ${drawn.peaks[0].axis} loop: ‖θ̂‖ reaches ${sig(drawn.peaks[0].peak)} at t = `), `${theta}\n${JSON.stringify(drawn.peaks)}`);
  assert.ok(theta.includes(`In the other loops ‖θ̂‖ stays at or below ${sig(drawn.peaks[1].peak)} (${drawn.peaks[1].axis}).`), theta);
  // Without the RBF the estimate's figures say there is none, and the thrust still speaks of U1.
  const draws = (await seen(page)).draws;
  await page.locator('#rbf').uncheck();
  await nextDraw(page, draws);
  await page.waitForFunction(() => window.__test.points()['rbf-pos'] === 0 && window.__test.points()['theta-norm'] === 0); // off screen: redrawn when idle
  assert.match(await text('rbf'), /^No run shown has an RBF estimate/);
  assert.match(await text('theta'), /^No run shown has RBF weights/);
  assert.match(await text('thrust'), /U1 is held at its 107 N limit/);
  assert.deepEqual(problems, []);
  await close();
});

test('a figure whose view the registry does not have is an error naming the figure, its view and the views there are; never drawn', async () => {
  const { page, close } = await open('?embed=1&fig=position');
  const result = await page.evaluate(async () => {
    const { makeView, VIEW_IDS } = await import('./src/views.js');
    const parent = document.createElement('div');
    try {
      makeView({ id: 'gauge', title: 'A gauge', view: 'gauge', columns: [] }, { parent });
      return { drawn: parent.childElementCount, ids: VIEW_IDS };
    } catch (e) {
      return { error: e.message, drawn: parent.childElementCount, ids: VIEW_IDS };
    }
  });
  assert.equal(result.drawn, 0);
  assert.ok(result.ids.includes('metrics') && result.ids.includes('time'), result.ids.join());
  assert.equal(result.error, `fig: "gauge" is drawn by the view "gauge", which is not a view (${result.ids.join(', ')}); it is not shown`);
  await close();
});

test('a browser without WebAssembly SIMD gets a message naming the browsers that work', async () => {
  const { page, close } = await openPage(env.browser, env.server.url, { wrap: false, init: [() => { WebAssembly.validate = () => false; }] });
  await page.waitForFunction(() => window.__test.failed, null, { timeout: 15000 });
  assert.match(await page.evaluate(() => window.__test.failed), /^this browser does not run WebAssembly SIMD/);
  assert.match(await page.locator('#messages').innerText(), /could not start: this browser does not run WebAssembly SIMD.*Safari 16\.4/);
  await close();
});

test('the shipped files hold no test hooks', () => {
  const dist = join(web, 'dist');
  const files = ['index.html', ...readdirSync(join(dist, 'src')).map((f) => join('src', f))];
  assert.ok(files.length >= 10, files.join());
  for (const f of files) {
    const text = readFileSync(join(dist, f), 'utf8');
    for (const hook of [/__rotorlab/, /__test/, /window\.__/, /(?<!de)fault/i]) {
      assert.doesNotMatch(text, hook, `${f} matches ${hook}`);
    }
  }
});

test('no request leaves 127.0.0.1: the page, every figure, a study in its workers, and the embed', async () => {
  const origin = env.server.url.replace(/\/$/, '');
  const inside = (u) => u.startsWith(origin + '/') || u.startsWith('blob:' + origin + '/') || u.startsWith('data:');
  const main = await open('', { wrap: false });
  // Every figure drawn (the ones off screen when the page is idle), then a small study.
  await main.page.waitForFunction(() => Object.values(window.__test.points()).filter((n) => n > 0).length >= 15, null, { timeout: 20000 });
  await main.page.evaluate(() => new Promise((done) => {
    addEventListener('rotorlab:study', (e) => { if (e.detail.state === 'done' || e.detail.state === 'invalid') done(); });
    const json = document.getElementById('study-json');
    json.value = JSON.stringify({ scenario: 'B', controllers: ['pd'], set: { duration: 1 }, sweep: [{ path: 'plant.m', values: [0.6, 0.7] }] });
    json.dispatchEvent(new Event('change'));
    document.getElementById('study-run').click();
  }));
  const embed = await open('?embed=1&fig=path', { wrap: false });
  const requests = [...main.requests, ...embed.requests];
  for (const want of ['/src/page.js', '/src/worker.js', '/pkg/rotorlab_bg.wasm', '/vendor/uPlot.esm.js']) {
    assert.ok(requests.some((u) => new URL(u).pathname.endsWith(want)), `the pages asked for ${want}: ${requests.join(' ')}`);
  }
  assert.deepEqual(requests.filter((u) => !inside(u)), []);
  // The page's bundle and the modules it leaves out, each loaded once: a second loader
  // (boot.js inside the bundle) would fetch the Wasm again and start a second pool.
  const loaded = (end) => main.requests.filter((u) => new URL(u).pathname.endsWith(end)).length;
  for (const f of ['/src/boot.js', '/src/loader.js', '/src/page.js', '/src/sim.js', '/pkg/rotorlab_bg.wasm']) assert.equal(loaded(f), 1, `the page asked for ${f} ${loaded(f)} times`);
  assert.equal(loaded('/src/main.js'), 0, 'the page loaded its plain modules');
  assert.deepEqual([...main.problems, ...embed.problems], []);
  await main.close();
  await embed.close();
});
