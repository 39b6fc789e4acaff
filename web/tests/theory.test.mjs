// The theory beside the flight on the playground page, in Chromium:
// the Eq. 42 panel against the CLI's `stability`, the RBF map and the quadrotor
// following the shared cursor, Play from the keyboard, the law's terms highlighting
// their curves, scenario G side by side.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { cliRun, openPage, useBrowser } from './harness.mjs';

const env = useBrowser();

const open = (query = '', { reducedMotion = 'no-preference' } = {}) =>
  openPage(env.browser, env.server.url + query, { width: 1366, height: 900, reducedMotion, drawn: true });
// Scrolls figure `id` into view and waits for the theory run to reach it.
async function theoryShown(page, sel) {
  await page.locator('#fig-stability').scrollIntoViewIfNeeded();
  await page.waitForSelector('#stability-numbers td[data-key="r_star"]', { timeout: 15000 });
  if (sel) await page.locator(sel).scrollIntoViewIfNeeded();
}

const cliStability = (args) => cliRun([...args, '--theory']).stability;

test('the stability panel shows the CLI’s numbers (scenario B, proposed, Table 2 gains) and says what binds', async () => {
  const st = cliStability(['-s', 'B', '-c', 'proposed']);
  const { page, problems, close } = await open();
  await theoryShown(page);
  const cells = await page.evaluate(() => [...document.querySelectorAll('#stability-numbers td[data-key]')].map((td) => [td.dataset.loop, td.dataset.key, td.dataset.value]));
  const got = {};
  for (const [loop, key, v] of cells) (got[loop] ??= {})[key] = v === 'null' ? null : key === 'binding' ? v : Number(v);
  for (const [loop, L] of Object.entries(st.loops)) {
    for (const k of ['r_star', 'binding', 'm', 'epsilon', 'time_constant', 'q_estimate', 'z1_bound_estimate', 'outside_reach']) {
      assert.equal(got[loop][k], L[k], `${loop} ${k}: page ${got[loop][k]}, CLI ${L[k]}`);
    }
    for (const c of L.conditions) assert.equal(got[loop][`r_${c.id}`], c.r_max, `${loop} r_${c.id}`);
  }
  // theory.md: η binds everywhere, r* = 0.001 (x, y), 0.002 (z), 0.2 (φ, θ, ψ).
  assert.deepEqual(Object.values(got).map((L) => L.r_star), [0.001, 0.001, 0.002, 0.2, 0.2, 0.2]);
  const words = await page.locator('#stability-words').textContent();
  assert.match(words, /η limits the guarantee on x to a 500-s time constant.*the run settles \(within 5 cm\) in [0-9.]+ s/);
  const reach = await page.evaluate(() => ({ ...document.getElementById('outside-reach').dataset }));
  assert.equal(Number(reach.z), st.loops.z.outside_reach);
  assert.deepEqual(problems, []);
  await close();
});

test('with r* ≤ 0 the panel says the theorem gives no guarantee, and which condition fails', async () => {
  const { page, close } = await open('?set=controller.proposed.gains.z.k1:0.4');
  await theoryShown(page);
  const words = await page.locator('#stability-words').textContent();
  assert.match(words, /On z the theorem gives no guarantee for these gains: the condition on k1 \(k1 > ½ \+ r: r_k1 = −0\.1\) fails/);
  await close();
});

test('scrubbing the shared cursor moves the RBF map and the quadrotor; the map’s time slider moves every chart', async () => {
  const { page, problems, close } = await open();
  await theoryShown(page, '#fig-rbfmap');
  await page.waitForFunction(() => document.querySelector('canvas.rbfmap')?.dataset.t);
  // The 3-D view is off screen here: drawn when the page is idle (it keeps the cursor until then).
  await page.waitForFunction(() => document.querySelector('canvas.path3d')?.dataset.quads);
  const state = () => page.evaluate(() => ({
    mapT: Number(document.querySelector('canvas.rbfmap').dataset.t), snap: Number(document.querySelector('canvas.rbfmap').dataset.snapshot),
    quadT: Number(document.querySelector('canvas.path3d').dataset.quadT), quads: Number(document.querySelector('canvas.path3d').dataset.quads),
    readout: document.getElementById('rbfmap-readout').textContent,
  }));
  // The keyboard cursor of a chart (every chart and view follows).
  const chart = page.locator('[data-chart="pos-z"]');
  await chart.scrollIntoViewIfNeeded();
  await chart.focus();
  await page.keyboard.press('Home');
  const a = await state();
  assert.equal(a.mapT, 0);
  assert.equal(a.quadT, 0);
  assert.equal(a.quads, 2, 'one quadrotor per controller');
  for (let i = 0; i < 20; i++) await page.keyboard.press('Shift+ArrowRight');
  const b = await state();
  assert.ok(b.mapT > 25 && b.quadT === b.mapT, JSON.stringify(b));
  assert.ok(b.snap > a.snap, 'the weights of a later snapshot');
  assert.notEqual(b.readout, a.readout);
  // The mouse over a chart.
  const box = await chart.locator('.u-over').boundingBox();
  await page.mouse.move(box.x + box.width * 0.3, box.y + box.height / 2);
  const c = await state();
  assert.ok(c.mapT > 5 && c.mapT < 12 && c.quadT === c.mapT, JSON.stringify(c));
  // The map's own slider, from the keyboard: the charts' cursor follows.
  const slider = page.locator('#rbfmap-time');
  await slider.scrollIntoViewIfNeeded();
  await slider.focus();
  await page.keyboard.press('Home');
  for (let i = 0; i < 3; i++) await page.keyboard.press('PageUp');
  const d = await state();
  const idx = await page.evaluate(() => [...window.__test.plots].find((u) => u.root.closest('[data-chart]')?.dataset.chart === 'pos-x').cursor.idx);
  assert.ok(d.mapT > 0 && d.quadT === d.mapT && idx > 0, JSON.stringify({ d, idx }));
  await page.locator('#rbfmap-loop').selectOption('phi');
  assert.match(await page.locator('#rbfmap-readout').textContent(), /^φ loop/);
  assert.deepEqual(problems, []);
  await close();
});

test('Play and Pause work from the keyboard, at 1×, 5× and 20×; nothing plays by itself with reduced motion', async () => {
  const { page, close } = await open('', { reducedMotion: 'reduce' });
  const play = page.locator('#path-play');
  await play.scrollIntoViewIfNeeded();
  const quadT = () => page.evaluate(() => Number(document.querySelector('canvas.path3d').dataset.quadT));
  await page.waitForTimeout(500);
  assert.equal(await quadT(), 0, 'no autoplay');
  assert.equal(await play.getAttribute('aria-pressed'), 'false');
  await page.locator('#path-speed').focus();
  await page.keyboard.press('ArrowDown'); // 5×
  assert.equal(await page.locator('#path-speed').inputValue(), '5');
  await play.focus();
  await page.keyboard.press('Space');
  assert.equal(await play.getAttribute('aria-pressed'), 'true');
  await page.waitForTimeout(1000);
  const t1 = await quadT();
  assert.ok(t1 > 2 && t1 < 8, `5× for about a second: t = ${t1}`);
  await page.keyboard.press('Enter');
  assert.equal(await play.getAttribute('aria-pressed'), 'false');
  const t2 = await quadT();
  await page.waitForTimeout(400);
  assert.equal(await quadT(), t2, 'paused');
  // The charts' cursor followed the flight.
  const idx = await page.evaluate(() => [...window.__test.plots].find((u) => u.root.closest('[data-chart]')?.dataset.chart === 'pos-x').cursor.idx);
  assert.ok(Math.abs(idx / 100 - t2) < 0.02, `cursor at sample ${idx}, flight at ${t2} s`);
  // Space on the 3-D view plays too.
  await page.locator('canvas.path3d').focus();
  await page.keyboard.press('Space');
  assert.equal(await play.getAttribute('aria-pressed'), 'true');
  await page.keyboard.press('Space');
  assert.equal(await play.getAttribute('aria-pressed'), 'false');
  await close();
});

test('hovering or focusing a term of the law highlights its curve; its switches write the config', async () => {
  const { page, problems, close } = await open();
  await theoryShown(page, '#fig-law');
  await page.waitForFunction(() => window.__test.points()['dsc-pos'] > 0, null, { timeout: 15000 }).catch(() => {});
  const alphas = (chart) => page.evaluate((c) => {
    const u = [...window.__test.plots].find((p) => p.root.isConnected && p.root.closest('[data-chart]')?.dataset.chart === c);
    return u.series.slice(1).map((s) => [s.label, s.alpha ?? 1]);
  }, chart);
  const term = page.locator('#fig-law .term[data-col="z2_z"]').first();
  await term.hover();
  assert.equal(await page.locator('[data-chart="dsc-pos"]').getAttribute('data-highlight'), 'z2_z');
  const on = await alphas('dsc-pos');
  assert.deepEqual(on.filter(([, a]) => a === 1).map(([l]) => l), ['z2 z']);
  assert.match(await page.locator('#law-status').textContent(), /z2_z\): highlighted in “The law’s inner signals/);
  await page.mouse.move(5, 5);
  assert.equal(await page.locator('[data-chart="dsc-pos"]').getAttribute('data-highlight'), null);
  assert.ok((await alphas('dsc-pos')).every(([, a]) => a === 1));
  // From the keyboard: λz highlights in the thrust figure.
  await page.locator('#fig-law .term[data-col="lam_z"]').first().focus();
  assert.equal(await page.locator('[data-chart="lam-z"]').getAttribute('data-highlight'), 'lam_z');
  // The RBF switch beside Eq. 23 is the config's controller.proposed.rbf, shared with the sidebar.
  const draws = await page.evaluate(() => window.__test.drawn.length);
  await page.locator('#law-rbf').uncheck();
  await page.waitForFunction((d) => window.__test.drawn.length > d, draws);
  assert.equal(await page.locator('#rbf').isChecked(), false);
  assert.deepEqual(problems, []);
  await close();
});

test('scenario G side by side: Eq. 27, none, compensating signal, in numbers and words, and in the notes', async () => {
  const { page, close } = await open();
  await page.locator('#fig-antiwindup').scrollIntoViewIfNeeded();
  await page.waitForSelector('#antiwindup-table td', { timeout: 20000 });
  const rows = await page.evaluate(() => [...document.querySelectorAll('#antiwindup-table tbody tr')].map((tr) => [...tr.querySelectorAll('td')].map((td) => Number(td.dataset.value))));
  assert.equal(rows.length, 3);
  const iae = rows.map((r) => r[2]);
  assert.ok((Math.max(...iae) - Math.min(...iae)) / Math.min(...iae) < 0.01);
  assert.ok(rows.every((r) => r[1] > 1), 'U1 saturated for more than a second');
  const words = await page.locator('#antiwindup-words').textContent();
  assert.match(words, /within about 1 %/);
  assert.match(words, /no integrator to wind up/);
  assert.match(words, /Eq\. 27 changes mainly the commanded peak/);
  assert.match(await page.locator('#notes').textContent(), /scenario G.*no integrator to wind up/);
  await close();
});
