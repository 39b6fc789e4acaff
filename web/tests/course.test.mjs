// Course pages in Chromium (Playwright): <rotorlab-figure> on a page of another
// origin, the iframe's message protocol, the single-file page from file://, links
// that carry version and digest, and axe-core over the four kinds of page.
//   node --test web/tests/course.test.mjs   (builds web/dist first)
// Screenshots go to test-artifacts/ (ROTORLAB_SHOTS=DIR: there instead).
import { test, after } from 'node:test';
import assert from 'node:assert/strict';
import { copyFileSync, mkdtempSync, readFileSync, statSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { pathToFileURL } from 'node:url';
import { createRequire } from 'node:module';
import { BUDGET, STANDALONE } from '../standalone.mjs';
import { cliIae as cliDigits, holdIdle, openPage, repo, shotsDir, useBrowser, web } from './harness.mjs';

const shots = shotsDir('ROTORLAB_SHOTS');
const axeSource = readFileSync(createRequire(import.meta.url).resolve('axe-core/axe.min.js'), 'utf8');
// The built folder's server, and web/tests/pages on another port (another origin).
const env = useBrowser({ extra: { pages: join(web, 'tests', 'pages') } });
const moderate = {}; // axe's moderate and minor findings per page, printed at the end
after(() => {
  if (Object.keys(moderate).length) console.log('axe-core, moderate and minor findings left:\n' + JSON.stringify(moderate, null, 1));
});

const open = (url, { width = 1280, height = 900, wrap = false, bypassCSP = false } = {}) =>
  openPage(env.browser, url, { width, height, wrap, bypassCSP }); // bypassCSP: for axe's script

const cliIae = (scenario, controller, ...sets) => cliDigits(scenario, controller, sets);
const digits = (iae) => Object.fromEntries(Object.entries(iae).map(([k, v]) => [k, String(v)]));

/** Runs axe-core on the page; fails on serious or critical violations and on a page
 * without its one h1 (embed mode keeps the header for screen readers), keeps the rest. */
async function axe(page, name) {
  await page.addScriptTag({ content: axeSource });
  const res = await page.evaluate(async () => {
    const r = await window.axe.run(document, { resultTypes: ['violations'] });
    return r.violations.map((v) => ({ id: v.id, impact: v.impact, help: v.help, nodes: v.nodes.length, target: v.nodes[0]?.target }));
  });
  const bad = res.filter((v) => v.impact === 'serious' || v.impact === 'critical' || v.id === 'page-has-heading-one');
  assert.deepEqual(bad, [], `${name}: ${JSON.stringify(bad, null, 1)}`);
  const rest = res.map((v) => `${v.impact} ${v.id} (${v.nodes}): ${v.help}`);
  if (rest.length) moderate[name] = rest;
}

const figuresUrl = () => `${env.extra.pages.url}figures.html?embed=${encodeURIComponent(env.server.url + 'rotorlab-embed.js')}`;
const runsOf = (page) => page.evaluate(() => window.__test.runs.map(({ id, ctl, runs, digest }) => ({ id, ctl, runs, digest })));

test('five <rotorlab-figure>s in two groups on another origin: one module, one run per distinct config, a group re-simulates once', async () => {
  assert.notEqual(new URL(env.server.url).origin, new URL(env.extra.pages.url).origin, 'two origins');
  const { page, problems, requests, close } = await open(figuresUrl());
  // Every figure starts when it comes near the viewport: bring each one in.
  for (const id of ['a1', 'a2', 'a3', 'b1', 'b2']) {
    await page.locator(`#${id}`).scrollIntoViewIfNeeded();
    await page.waitForFunction((i) => window.__test.runs.some((r) => r.id === i), id, { timeout: 20000 });
  }
  await page.waitForTimeout(300);
  const first = await runsOf(page);
  assert.deepEqual([...new Set(first.map((r) => r.id))].sort(), ['a1', 'a2', 'a3', 'b1', 'b2']);
  // Distinct configs: PD and proposed on B (group a), proposed on B (group b: the same as a's).
  assert.equal(await page.evaluate(() => window.__test.results), 2, 'one simulation per distinct config');
  const loaded = (end) => requests.filter((u) => u.startsWith(env.server.url) && u.endsWith(end)).length;
  assert.equal(loaded('src/elements.js'), 1, 'one module instance');
  assert.equal(loaded('pkg/rotorlab_bg.wasm'), 1, 'one Wasm fetch');
  const workers = await page.evaluate(() => window.__test.workers);
  assert.ok(workers >= 1 && workers <= 4, `one pool: ${workers} workers`);
  // Every figure drew (time charts, the path, the metrics table).
  const points = await page.evaluate(() => Object.fromEntries([...document.querySelectorAll('rotorlab-figure')].flatMap((f) => [...f.shadowRoot.querySelectorAll('[data-points]')].map((e) => [`${f.id}:${e.dataset.chart}`, Number(e.dataset.points)]))));
  for (const k of ['a1:pos-x', 'a1:pos-z', 'a2:u1', 'a2:lam-z', 'b1:att-phi', 'b2:path']) assert.equal(points[k], 3000, `${k}: ${points[k]}`);
  assert.ok(await page.locator('#a3 #metrics-table td[data-ctl="pd"]').count() > 0);
  // The events carry the CLI's IAE digits.
  const want = { pd: cliIae('B', 'pd'), proposed: cliIae('B', 'proposed') };
  for (const ev of first) for (const r of ev.runs) assert.deepEqual(digits(r.metrics.iae), want[r.ctl], `${ev.id} ${r.ctl}`);
  assert.equal(first.find((e) => e.id === 'b1').runs[0].digest, first.find((e) => e.id === 'a1').runs.find((r) => r.ctl === 'proposed').digest);
  // The `config` property, and attributes read as the address is.
  const [ca, cb] = await page.evaluate(() => ['a1', 'a2'].map((id) => document.getElementById(id).config));
  assert.deepEqual(ca, cb, 'one config per group');
  assert.equal(ca.duration, 30);
  await page.screenshot({ path: join(shots, 'figures-page.png'), fullPage: true });

  // One control in group a moves: group a re-simulates once (PD comes from its cache), group b not at all.
  const before = { results: await page.evaluate(() => window.__test.results), events: first.length };
  await page.locator('#a1').scrollIntoViewIfNeeded();
  const slider = page.locator('#a1 #rl-proposed-z-k1-slider');
  await slider.focus();
  await page.keyboard.press('ArrowRight');
  await page.waitForFunction((n) => window.__test.runs.length >= n + 3, before.events);
  await page.waitForTimeout(400);
  const after = await runsOf(page);
  const fresh = after.slice(before.events);
  assert.deepEqual(fresh.map((e) => e.id).sort(), ['a1', 'a2', 'a3'], 'each figure of group a once; none of group b');
  assert.equal(await page.evaluate(() => window.__test.results) - before.results, 1, 'one new simulation');
  const k1 = await page.locator('#a1 #rl-proposed-z-k1').inputValue();
  assert.equal((await page.evaluate(() => document.getElementById('a3').config)).controller.proposed.gains.z.k1, Number(k1));
  const moved = cliIae('B', 'proposed', `controller.proposed.gains.z.k1=${k1}`);
  assert.deepEqual(digits(fresh[0].runs.find((r) => r.ctl === 'proposed').metrics.iae), moved);

  // set(path, value): validated like the address; a bad one rejects naming the field and changes nothing.
  const bad = await page.evaluate(() => document.getElementById('b2').set('controller.proposed.gains.z.tau', 0).then(() => 'ok', (e) => e.message));
  assert.match(bad, /^controller\.proposed\.gains\.z\.tau = 0: must be greater than 0/);
  const bad2 = await page.evaluate(() => document.getElementById('b2').set('dt', '<img src=x onerror=alert(1)>').then(() => 'ok', (e) => e.message));
  assert.match(bad2, /^dt: "<img src=x onerror=alert\(1\)>" is not a number/);
  const good = await page.evaluate(() => document.getElementById('b2').set('controller.proposed.anti_saturation', false).then((d) => d.config.controller.proposed.anti_saturation));
  assert.equal(good, false);
  assert.equal(await page.locator('#b1 #rl-antisat').isChecked(), false, 'the group\'s other figure follows');
  assert.deepEqual(problems, []);
  await close();
});

test('a figure off screen follows its group when the page is idle, without coming into view', async () => {
  const { page, problems, close } = await openPage(env.browser, figuresUrl(), { width: 1280, height: 500, init: [holdIdle] });
  for (const id of ['a1', 'a2', 'a3']) {
    await page.locator(`#${id}`).scrollIntoViewIfNeeded();
    await page.waitForFunction((i) => window.__test.runs.some((r) => r.id === i), id, { timeout: 20000 });
  }
  await page.evaluate(() => window.__idle.release());
  await page.evaluate(() => window.scrollTo(0, 0));
  // a2 (U1) is below the fold; its charts' state, read from its shadow root.
  const a2 = () => page.evaluate(() => {
    const f = document.getElementById('a2');
    return { top: Math.round(f.getBoundingClientRect().top), stale: f.shadowRoot.querySelectorAll('[data-stale]').length, gen: f.dataset.gen, points: Number(f.shadowRoot.querySelector('[data-chart="u1"]')?.dataset.points) };
  });
  await page.waitForFunction(() => !document.getElementById('a2').shadowRoot.querySelector('[data-stale]'), null, { timeout: 15000 });
  const before = await a2();
  assert.ok(before.top > 540, `a2 is off screen: its top at ${before.top} px`);
  await page.evaluate(holdIdle);
  await page.waitForTimeout(1200); // an idle callback asked for before the hold has run (their timeout is 1 s)
  const n = await page.evaluate(() => window.__test.runs.length);
  const slider = page.locator('#a1 #rl-proposed-z-k1-slider');
  await slider.focus();
  await page.keyboard.press('ArrowRight');
  await page.waitForFunction((k) => window.__test.runs.length >= k + 3, n);
  const waiting = await a2();
  assert.notEqual(waiting.gen, before.gen, 'a2 has the new runs');
  assert.ok(waiting.stale > 0, 'off screen, it says it is updating until it is drawn');
  await page.evaluate(() => window.__idle.release());
  await page.waitForFunction(() => !document.getElementById('a2').shadowRoot.querySelector('[data-stale]'), null, { timeout: 15000 });
  const idle = await a2();
  assert.equal(idle.points, 3000, 'drawn');
  assert.equal(await page.evaluate(() => window.scrollY), 0, 'without coming into view');
  assert.deepEqual(problems, []);
  await close();
});

test('bad attributes get a message naming the attribute, the value and what is allowed', async () => {
  const { page, close } = await open(`${env.extra.pages.url}figures.html`);
  await page.evaluate((src) => {
    document.body.innerHTML = '<rotorlab-figure id="x" fig="nope" preset="Q" controllers="pd,<b>x</b>" set="dt:7" controls="u1max,evil" height="5"></rotorlab-figure>';
    return import(src);
  }, env.server.url + 'rotorlab-embed.js');
  await page.waitForFunction(() => window.__test.runs.length > 0, null, { timeout: 20000 });
  const text = await page.locator('#x .messages').innerText();
  assert.match(text, /preset: "Q" is not a preset \(A, B, C(, [D-Z])*\)/); // the catalogue's scenarios
  assert.match(text, /controllers: "<b>x<\/b>" is not a controller/);
  assert.match(text, /set: dt = 7: must be/);
  assert.match(text, /fig: "nope" is not a figure/);
  assert.match(text, /controls: "evil" is not a control/);
  assert.match(text, /height: "5" is not a whole number of pixels from 100 to 2000/);
  assert.equal(await page.evaluate(() => document.getElementById('x').shadowRoot.querySelectorAll('b').length), 0);
  await close();
});

test('the iframe protocol: a parent on another origin sets a gain and gets the metrics; bad messages are answered with an error and change nothing', async () => {
  const frameUrl = `${env.server.url}?embed=1&fig=position&ctl=proposed`;
  const { page, problems, close } = await open(`${env.extra.pages.url}frame-parent.html?frame=${encodeURIComponent(frameUrl)}`);
  const frame = page.frameLocator('#frame');
  await frame.locator('[data-chart="pos-x"][data-points="3000"]').waitFor({ timeout: 20000 });
  const post = async (msg) => {
    const n = await page.evaluate(() => window.replies.length);
    await page.evaluate(([m, o]) => document.getElementById('frame').contentWindow.postMessage(m, o), [msg, new URL(env.server.url).origin]);
    await page.waitForFunction((k) => window.replies.length > k, n, { timeout: 15000 });
    return page.evaluate((k) => window.replies.slice(k), n);
  };
  const [got] = await post({ type: 'rotorlab:get' });
  assert.equal(got.origin, new URL(env.server.url).origin);
  assert.equal(got.data.type, 'rotorlab:run');
  assert.deepEqual(digits(got.data.metrics.iae), cliIae('B', 'proposed'));
  const [set] = await post({ type: 'rotorlab:set', set: { 'controller.proposed.gains.z.k1': 2 } });
  assert.equal(set.data.type, 'rotorlab:run');
  assert.equal(set.data.config.controller.proposed.gains.z.k1, 2);
  assert.deepEqual(digits(set.data.metrics.iae), cliIae('B', 'proposed', 'controller.proposed.gains.z.k1=2'));
  const drawn = await page.frames()[1].evaluate(() => window.__test.drawn.length);
  const hostile = [
    [{ type: 'rotorlab:set', set: { dt: '<img src=x onerror="window.__pwned=1">' } }, /^dt: "<img src=x/],
    [{ type: 'rotorlab:set', set: { 'controller.proposed.gains.z.tau': 0 } }, /^controller\.proposed\.gains\.z\.tau = 0: must be greater than 0/],
    [{ type: 'rotorlab:set', set: { __proto__: null, constructor: 1 } }, /^set: "constructor" is not a settable field/],
    [{ type: 'rotorlab:set', set: 'dt:0.002' }, /^set: must be an object/],
    [{ type: 'rotorlab:set', set: { dt: { valueOf: 1 } } }, /^dt: a object is not a value/],
    [{ type: 'rotorlab:set', set: { dt: NaN } }, /^dt: "NaN" is not a number/],
    [{ type: 'rotorlab:eval', code: 'window.__pwned = 1' }, /^type: "rotorlab:eval" is not rotorlab:set or rotorlab:get/],
  ];
  for (const [msg, want] of hostile) {
    const [r] = await post(msg);
    assert.equal(r.data.type, 'rotorlab:error', JSON.stringify(msg));
    assert.match(r.data.message, want);
  }
  const [still] = await post({ type: 'rotorlab:get' });
  assert.equal(still.data.config.controller.proposed.gains.z.k1, 2, 'nothing changed');
  assert.equal(still.data.config.dt, 0.001);
  const inFrame = page.frames()[1];
  assert.equal(await inFrame.evaluate(() => window.__test.drawn.length), drawn, 'no re-simulation');
  assert.equal(await inFrame.evaluate(() => window.__pwned ?? null), null);
  assert.equal(await inFrame.evaluate(() => document.querySelectorAll('img').length), 0);
  assert.deepEqual(problems, []);
  await close();
});

test('a link carries version and digest: reopened it says "reproduced"; with the digest altered it says the numbers differ', async () => {
  const { page, close } = await open(`${env.server.url}?preset=C&ctl=pd,proposed`);
  await page.waitForFunction(() => window.__test.drawn.length);
  await page.locator('#proposed-pos-k1-slider').fill('0.6');
  await page.waitForFunction(() => /digest=[0-9a-f]{16}/.test(document.getElementById('share-url').value) && window.__test.drawn.length > 1);
  await page.waitForTimeout(400);
  const link = await page.locator('#share-url').inputValue();
  assert.match(link, /[?&]v=\d+\.\d+\.\d+[^&]*&digest=[0-9a-f]{16,}/);
  const digest = link.match(/digest=([0-9a-f]+)/)[1];
  const proposed = (await page.evaluate(() => window.__test.drawn.at(-1).runs)).find((r) => r.ctl === 'proposed');
  assert.equal(digest, proposed.digest, 'the primary run is the proposed one');
  await close();
  const fresh = await open(link); // a fresh browser context
  await fresh.page.waitForFunction(() => document.querySelector('#messages .msg-ok'), null, { timeout: 15000 });
  assert.match(await fresh.page.locator('#messages').innerText(), /^Reproduced: same numbers as when the link was made \(rotorlab \d/);
  await fresh.close();
  const altered = link.replace(/digest=[0-9a-f]/, (m) => m.slice(0, -1) + (m.at(-1) === '0' ? '1' : '0'));
  const other = await open(altered.replace(/v=[^&]+/, 'v=0.0.9'));
  await other.page.waitForFunction(() => /differ/.test(document.getElementById('messages').innerText), null, { timeout: 15000 });
  const notice = await other.page.locator('#messages').innerText();
  assert.match(notice, /made with rotorlab 0\.0\.9; this is rotorlab \d+\.\d+\.\d+[^,]*, and the numbers differ/);
  const alteredDigest = altered.match(/digest=([0-9a-f]+)/)[1];
  assert.ok(notice.includes(`digest ${alteredDigest.slice(0, 12)}… then, ${digest.slice(0, 12)}… now; they first differ at digit 1)`), notice);
  await other.close();
  // Digests that share all but their last digit: the notice shows them up to where they differ.
  const last = digest.slice(0, -1) + (digest.at(-1) === '0' ? '1' : '0');
  const late = await open(link.replace(`digest=${digest}`, `digest=${last}`));
  await late.page.waitForFunction(() => /differ/.test(document.getElementById('messages').innerText), null, { timeout: 15000 });
  const lateNotice = await late.page.locator('#messages').innerText();
  assert.ok(lateNotice.includes(`digest ${last} then, ${digest} now; they first differ at digit ${digest.length})`), lateNotice);
  await late.close();
});

test('a link made before per-column digests (its digest the legacy one) says "reproduced"; altered, it is compared with the legacy digest', async () => {
  const stored = JSON.parse(readFileSync(join(repo, 'tests/vectors/digests.json'), 'utf8')).runs.find((r) => r.scenario === 'C' && r.controller === 'proposed');
  assert.notEqual(stored.legacy_digest, stored.digest);
  const url = (d) => `${env.server.url}?preset=C&ctl=pd,proposed&v=0.1.0&digest=${d}`;
  const old = await open(url(stored.legacy_digest));
  await old.page.waitForFunction(() => document.querySelector('#messages .msg-ok'), null, { timeout: 15000 });
  assert.match(await old.page.locator('#messages').innerText(), /^Reproduced: same numbers as when the link was made/);
  await old.close();
  const last = stored.legacy_digest.slice(0, -1) + (stored.legacy_digest.at(-1) === '0' ? '1' : '0');
  const late = await open(url(last));
  await late.page.waitForFunction(() => /differ/.test(document.getElementById('messages').innerText), null, { timeout: 15000 });
  const notice = await late.page.locator('#messages').innerText();
  assert.ok(notice.includes(`digest ${last} then, ${stored.legacy_digest} now; they first differ at digit ${last.length})`), notice);
  await late.close();
});

test('the single file opens from file://, draws every figure, re-simulates on a slider; the export panel downloads it with the state', async () => {
  const size = statSync(join(web, 'dist', STANDALONE)).size;
  assert.ok(size <= BUDGET, `${STANDALONE}: ${size} bytes`);
  assert.match(readFileSync(join(repo, 'README.md'), 'utf8'), /`rotorlab-standalone\.html`: [\d ]+ bytes \(budget\s+1 100 000/, 'README gives its size');
  const dir = mkdtempSync(join(tmpdir(), 'rotorlab-file-'));
  copyFileSync(join(web, 'dist', STANDALONE), join(dir, STANDALONE)); // alone in its folder
  const { page, problems, requests, close } = await open(pathToFileURL(join(dir, STANDALONE)).href);
  await page.waitForFunction(() => window.__test.drawn.length || window.__test.failed, null, { timeout: 20000 });
  assert.equal(await page.evaluate(() => window.__test.failed), null);
  const charts = ['pos-x', 'pos-y', 'pos-z', 'att-phi', 'att-theta', 'att-psi', 'u1', 'lam-z', 'u2', 'u3', 'u4', 'rbf-pos', 'rbf-att', 'theta-norm', 'path'];
  await page.waitForFunction((cs) => cs.every((c) => window.__test.points()[c] === 3000), charts, { timeout: 20000 }).catch(() => {});
  const points = await page.evaluate(() => window.__test.points());
  for (const c of charts) assert.equal(points[c], 3000, `${c}: ${points[c]}`);
  await page.screenshot({ path: join(shots, 'standalone.png') });
  const d = await page.evaluate(() => window.__test.drawn.length);
  const before = await page.evaluate(() => window.__test.iae());
  await page.locator('#proposed-pos-k1-slider').fill('0.6');
  await page.waitForFunction((k) => window.__test.drawn.length > k, d);
  const after = await page.evaluate(() => window.__test.iae());
  assert.notEqual(after.proposed.x, before.proposed.x);
  assert.deepEqual(digits(after.proposed), cliIae('B', 'proposed', 'controller.proposed.gains.x.k1=3.98', 'controller.proposed.gains.y.k1=3.98', 'controller.proposed.gains.z.k1=3.98'));
  // Its own export: the same file with this state built in.
  await page.waitForTimeout(300);
  const [dl] = await Promise.all([page.waitForEvent('download'), page.locator('#export-offline').click()]);
  const saved = join(dir, 'saved.html');
  await dl.saveAs(saved);
  assert.match(readFileSync(saved, 'utf8'), /<meta name="rotorlab-state" content="\?set=controller\.proposed\.gains\.x\.k1:3\.98;/);
  assert.deepEqual(problems, []);
  await close();
  const again = await open(pathToFileURL(saved).href);
  await again.page.waitForFunction(() => window.__test.drawn.length, null, { timeout: 20000 });
  assert.equal(await again.page.locator('#proposed-pos-k1').inputValue(), '3.98');
  assert.deepEqual(await again.page.evaluate(() => window.__test.iae().proposed), after.proposed);
  await again.close();
  const outside = [...requests, ...again.requests].filter((u) => !u.startsWith('file:') && !u.startsWith('blob:') && !u.startsWith('data:'));
  assert.deepEqual(outside, [], 'no request leaves the file');
});

test('the served page\'s export panel downloads the single file with its state', async () => {
  const { page, close } = await open(`${env.server.url}?preset=C&ctl=proposed`);
  await page.waitForFunction(() => window.__test.drawn.length);
  const [dl] = await Promise.all([page.waitForEvent('download'), page.locator('#export-offline').click()]);
  const text = readFileSync(await dl.path(), 'utf8');
  assert.match(text, /<meta name="rotorlab-state" content="\?preset=C&amp;ctl=proposed">/);
  assert.ok(Buffer.byteLength(text) <= BUDGET);
  await close();
});

test('the lesson page: three figures in one group, two controls, a live check', async () => {
  const { page, problems, close } = await open(`${env.server.url}examples/saturation-lesson.html`, { height: 1000 });
  for (const id of ['lesson-position', 'lesson-thrust', 'lesson-metrics']) {
    await page.locator(`#${id}`).scrollIntoViewIfNeeded();
    await page.waitForFunction((i) => window.__test.runs.some((r) => r.id === i), id, { timeout: 20000 });
  }
  const check = page.locator('#task-check');
  await check.waitFor();
  assert.match(await check.innerText(), /^Not yet/);
  assert.equal(await page.evaluate(() => window.__test.results), 1, 'three figures, one run');
  await page.screenshot({ path: join(shots, 'lesson.png'), fullPage: true });
  // The preset's gains saturate too long (1.939 s): the check says which target fails.
  assert.match(await check.innerText(), /U1 saturated for 1\.939 s \(target ≤ 1\.5 s\) ✗; z IAE 18\.17 \(target < 24\) ✓/);
  // The instructors' solution (in the page's comment): k1 = 0.5, k2 = 8.
  await page.locator('#lesson-position').scrollIntoViewIfNeeded();
  for (const [key, v] of [['k1', '0.5'], ['k2', '8']]) {
    const n = await page.evaluate(() => window.__test.runs.length);
    const field = page.locator(`#lesson-position #rl-proposed-z-${key}`);
    await field.fill(v);
    await field.press('Enter');
    await page.waitForFunction((k) => window.__test.runs.length >= k + 3, n);
  }
  await page.waitForFunction(() => /^Done/.test(document.getElementById('task-check').textContent));
  assert.match(await check.innerText(), /U1 saturated for 1\.475 s .* ✓; z IAE 23\.29 .* ✓/);
  assert.deepEqual(problems, []);
  await close();
});

test('axe-core: no serious or critical violations on the main page, the embed, the lesson and a page of custom elements', async () => {
  const cases = [
    ['main page', `${env.server.url}`, async (page) => page.waitForFunction(() => window.__test.drawn.length)],
    // The Study panel with a Monte Carlo's strip plot and win rates, opened from its link.
    ['main page, Study panel with results', `${env.server.url}?study=${encodeURIComponent(JSON.stringify({ scenario: 'B', controllers: ['pd', 'proposed'], set: { duration: 3 }, random: [{ path: 'plant.m', uniform: [0.6, 0.8] }], runs: 4 }))}`,
      async (page) => page.waitForSelector('#study-wins li', { timeout: 30000 })],
    // The Tune panel with its plots, opened from its link (the fair section's table is on the page too).
    ['main page, Tune panel with results', `${env.server.url}?tune=${encodeURIComponent(JSON.stringify({ scenario: 'B', controller: 'pd', set: { duration: 2 }, params: [{ path: 'controller.pd.gains.z.kp', range: [0.2, 400], log: true }], objective: { 'iae.z': 1 }, budget: 6 }))}`,
      async (page) => page.waitForSelector('[data-chart="tune-convergence"][data-points="6"]', { timeout: 30000 })],
    ['embed mode', `${env.server.url}?embed=1&fig=thrust&ctl=pd,proposed`, async (page) => page.waitForFunction(() => window.__test.drawn.length)],
    ['lesson', `${env.server.url}examples/saturation-lesson.html`, async (page) => page.waitForFunction(() => window.__test.runs.length >= 1, null, { timeout: 20000 })],
    ['custom elements', figuresUrl(), async (page) => {
      for (const id of ['a1', 'a2', 'a3', 'b1', 'b2']) await page.locator(`#${id}`).scrollIntoViewIfNeeded();
      await page.waitForFunction(() => new Set(window.__test.runs.map((r) => r.id)).size === 5, null, { timeout: 20000 });
    }],
  ];
  for (const [name, url, ready] of cases) {
    const { page, close } = await open(url, { bypassCSP: true });
    await ready(page);
    await page.waitForTimeout(500);
    // The table views open too, so that axe reads them.
    for (const b of await page.locator('button.table-view').all()) await b.click();
    await axe(page, name);
    await close();
  }
});
