// After a burst of slider changes, every line a chart draws is the run's column for the
// controls as they are: the page draws only what is on screen (the rest when it comes into
// view or when idle), so this reads every uPlot chart of the page against runs simulated
// here, in the page's own Wasm module, from the configs the page last asked its workers for.
//   node --test web/tests/drawn.test.mjs
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { holdIdle, openPage, useBrowser } from './harness.mjs';

const env = useBrowser();

// In the page: every time chart (figures.js) against the runs of the last configs posted to the
// workers, simulated again on the main thread. Returns one entry per chart: { id, stale, ok, why, lines }.
async function compareCharts() {
  const rl = await import('/pkg/rotorlab.js'); // the page's instance, initialised by its core
  const { figureRegistry } = await import('/src/figures.js');
  const t = window.__test;
  const cat = rl.catalogue();
  const label = Object.fromEntries(cat.controllers.map((c) => [c.id, c.label]));
  const shown = t.drawn.at(-1).runs.map((r) => r.ctl);
  const last = (pred) => t.posted.findLast(pred);
  const simulate = (ctl, config, theory) => {
    const run = rl.simulate(config);
    try {
      return { ctl, label: label[ctl], config, rows: run.rows, columns: run.columns(), digest: run.digest(), theory: theory ? { stability: {} } : null };
    } finally {
      run.free();
    }
  };
  const runs = shown.map((ctl) => simulate(ctl, last((p) => p.ctl === ctl && !p.config.theory?.record).config, false));
  const tj = last((p) => p.config.theory?.record);
  const theoryRun = tj && simulate(tj.ctl, tj.config, true);
  const withTheory = runs.map((r) => (theoryRun && r.ctl === theoryRun.ctl ? theoryRun : r));
  const plotOf = (id) => [...t.plots].find((u) => u.root.isConnected && u.root.closest('[data-chart]')?.dataset.chart === id);
  const same = (a, b) => a.length === b.length && Array.prototype.every.call(a, (v, i) => Object.is(v, b[i]));
  const out = [];
  for (const def of figureRegistry(cat).filter((f) => f.view === 'time')) {
    const fig = document.getElementById(`fig-${def.id}`);
    for (const c of def.charts) {
      const box = fig.querySelector(`[data-chart="${c.id}"]`);
      const stale = 'stale' in box.dataset || 'stale' in fig.dataset;
      const list = c.series(def.theory ? withTheory : runs);
      const u = plotOf(c.id);
      let why = '';
      if (!list.length) why = u ? 'a chart is drawn where there is no line' : '';
      else if (!u) why = 'no chart';
      else if (u.series.length !== list.length + 1) why = `${u.series.length - 1} lines drawn, ${list.length} wanted`;
      else if (!same(u.data[0], (def.theory ? withTheory : runs)[0].columns.t)) why = 'time axis differs';
      else {
        list.forEach((ser, k) => {
          const name = typeof ser.label === 'function' ? ser.label(ser.run) : ser.label;
          const want = ser.data ?? ser.run.columns[ser.col];
          if (u.series[k + 1].label !== name) why ||= `line ${k + 1} is “${u.series[k + 1].label}”, wanted “${name}”`;
          else if (!same(u.data[k + 1], want)) why ||= `line “${name}” differs from the run's ${ser.col ?? 'values'}`;
        });
      }
      out.push({ id: c.id, stale, ok: !why, why, lines: list.length });
    }
  }
  return { charts: out, digests: runs.map((r) => r.digest), drawn: t.drawn.at(-1).runs.map((r) => r.digest), theory: !!theoryRun };
}

/** Moves slider `id` to the fraction `x` of its range, as a pointer would (an input event). */
const move = (page, id, x) => page.evaluate(([id, x]) => {
  const s = document.getElementById(id);
  s.value = String(Number(s.min) + (Number(s.max) - Number(s.min)) * x);
  s.dispatchEvent(new Event('input', { bubbles: true }));
}, [id, x]);

// Until no draw has come for `ms` and no request waits.
const quiet = async (page, ms = 1200) => {
  let n = -1;
  for (;;) {
    const now = await page.evaluate(() => window.__test.drawn.length);
    if (now === n) return;
    n = now;
    await page.waitForTimeout(ms);
  }
};

test('the first plot draws only the charts on screen, which stay put when the others are drawn', async () => {
  const { page, problems, close } = await openPage(env.browser, env.server.url, { width: 1440, height: 900, drawn: true, init: [holdIdle] });
  // Each chart box: its top, whether it is within the observer's 40-px margin of the viewport, whether it has a chart.
  const boxes = () => page.evaluate(() => [...document.querySelectorAll('.chart[data-chart]')].map((b) => {
    const r = b.getBoundingClientRect();
    return { id: b.dataset.chart, top: Math.round(r.top + scrollY), height: Math.round(r.height), near: r.bottom >= -40 && r.top <= innerHeight + 40, drawn: !!b.querySelector('.u-over') };
  }));
  const first = await boxes();
  const drawn = first.filter((b) => b.drawn).map((b) => b.id);
  assert.deepEqual(drawn, first.filter((b) => b.near).map((b) => b.id), 'drawn at first: the charts on screen');
  assert.ok(drawn.length >= 3 && first.length > drawn.length + 4, JSON.stringify(first));
  await page.evaluate(() => window.__idle.release());
  await page.waitForFunction(() => !document.querySelector('.chart[data-stale]'), null, { timeout: 15000 });
  const later = await boxes();
  assert.ok(later.filter((b) => b.drawn).length > drawn.length, 'the others are drawn when the page is idle');
  // Each box held its chart's height before the chart came, so the charts on screen
  // stay where they were (what moves below is the figures' summaries, filled as they update).
  assert.deepEqual(later.map((b) => [b.id, b.height]), first.map((b) => [b.id, b.height]), 'every chart box kept its height');
  const at = (list) => list.filter((b) => drawn.includes(b.id)).map((b) => [b.id, b.top]);
  assert.deepEqual(at(later), at(first), 'the charts drawn first did not move');
  assert.deepEqual(problems, []);
  await close();
});

// In the page (an init script): when the sidebar was first filled (`window.__side`: the draws by
// then, the time, and whether the first plot's frame had come), and where the first chart was at
// the first draw and when the sidebar came (`window.__chart0`, `window.__chart1`: left, top, width).
function watchSidebar() {
  const rect = () => {
    const r = document.querySelector('.chart[data-chart] canvas')?.getBoundingClientRect();
    return r && [r.left, r.top + scrollY, r.width].map(Math.round);
  };
  addEventListener('rotorlab:drawn', () => { window.__chart0 ??= rect(); });
  addEventListener('DOMContentLoaded', () => {
    const side = document.getElementById('sidebar');
    new MutationObserver((_, obs) => {
      obs.disconnect();
      const t = window.__test;
      window.__side = { drawn: t.drawn.length, at: performance.now(), afterFrame: t.firstFrameMs !== null };
      window.__chart1 = rect();
    }).observe(side, { childList: true });
  });
}

test('beside the plots the sidebar is built after the first plot is on screen and moves no chart; above them it comes first; a slow first run does not hold it back', async () => {
  const wide = await openPage(env.browser, env.server.url, { width: 1440, height: 900, drawn: true, init: [watchSidebar] });
  await wide.page.waitForFunction(() => window.__side && document.querySelector('#export-run option'), null, { timeout: 15000 });
  const w = await wide.page.evaluate(() => ({ side: window.__side, c0: window.__chart0, c1: window.__chart1, exportRuns: [...document.querySelectorAll('#export-run option')].map((o) => o.value), ctl: window.__test.drawn[0].runs.map((r) => r.ctl) }));
  assert.equal(w.side.drawn, 1, 'built after the first draw');
  assert.ok(w.side.afterFrame, 'and after the frame that shows it');
  assert.deepEqual(w.c1, w.c0, 'the first chart kept its place and width');
  assert.deepEqual(w.exportRuns, w.ctl, 'the export lists the runs drawn before the sidebar was built');
  // It follows the controls from then on: a slider change draws again.
  await wide.page.locator('#pd-pos-kp-slider').fill('4');
  await wide.page.waitForFunction(() => window.__test.drawn.length > 1, null, { timeout: 15000 });
  assert.deepEqual(wide.problems, []);
  await wide.close();

  const narrow = await openPage(env.browser, env.server.url, { width: 800, height: 900, drawn: true, init: [watchSidebar] });
  assert.equal((await narrow.page.evaluate(() => window.__side)).drawn, 0, 'above the plots, built before they are drawn');
  assert.deepEqual(narrow.problems, []);
  await narrow.close();

  // A first run of the most steps a config may ask for (3 million) takes seconds: the controls come long before its plot.
  const slow = await openPage(env.browser, `${env.server.url}?ctl=proposed&set=duration:600;dt:0.0002`, { width: 1440, height: 900, init: [watchSidebar] });
  await slow.page.waitForFunction(() => window.__side, null, { timeout: 15000 });
  assert.equal((await slow.page.evaluate(() => window.__side)).drawn, 0, 'the sidebar came before the first plot');
  assert.equal(await slow.page.locator('#pd-pos-kp-slider').count(), 1);
  await slow.page.waitForFunction(() => window.__test.drawn.length, null, { timeout: 60000 });
  assert.deepEqual(slow.problems, []);
  await slow.close();
});

test('without requestIdleCallback (Safari has none), the charts off screen are drawn when the page is idle', async () => {
  const noIdle = () => { window.requestIdleCallback = undefined; };
  const { page, problems, close } = await openPage(env.browser, env.server.url, { width: 1440, height: 900, drawn: true, init: [noIdle] });
  await page.waitForFunction(() => !document.querySelector('.chart[data-stale]'), null, { timeout: 15000 });
  const idle = await page.evaluate(compareCharts);
  assert.deepEqual(idle.charts.filter((c) => !c.ok), [], 'every time chart shows the newest runs');
  assert.deepEqual(problems, []);
  await close();
});

// In the page: each chart on screen drawn again with every line's paths built afresh by uPlot's
// own builder, against the pixels it shows. Returns { charts, kept, differ }: the charts compared,
// the lines they had drawn from kept paths, and the ids of the charts whose pixels changed.
async function keptPixels() {
  const { default: uPlot } = await import('/vendor/uPlot.esm.js'); // the page's uPlot module
  const out = { charts: 0, kept: 0, differ: [] };
  for (const u of window.__test.plots) {
    const box = u.root.closest('[data-chart]');
    if (!u.root.isConnected || 'stale' in box.dataset) continue;
    const r = box.getBoundingClientRect();
    if (r.bottom < 0 || r.top > innerHeight) continue;
    const { width, height } = u.ctx.canvas;
    const before = u.ctx.getImageData(0, 0, width, height).data;
    const own = u.series.map((s) => s.paths);
    out.kept += own.filter((p) => p?.kept).length;
    u.series.forEach((s, i) => { if (i > 0) s.paths = uPlot.paths.linear(); });
    u.redraw(true);
    await new Promise((go) => setTimeout(go)); // uPlot draws in a microtask
    const after = u.ctx.getImageData(0, 0, width, height).data;
    u.series.forEach((s, i) => { s.paths = own[i]; });
    u.redraw(true);
    await new Promise((go) => setTimeout(go));
    for (const p of own) if (p) p.kept = undefined; // counted again only when a change draws the chart
    out.charts++;
    if (before.some((v, i) => v !== after[i])) out.differ.push(box.dataset.chart);
  }
  return out;
}

test('a line left unchanged by a change keeps its paths, and draws the pixels uPlot would build afresh', async () => {
  const { page, problems, close } = await openPage(env.browser, env.server.url, { width: 1440, height: 900, drawn: true });
  await quiet(page, 600);
  let kept = 0;
  // A proposed gain leaves PD's lines and the references as they were, a PD gain the proposed
  // lines and the references; the scales move with some of the changes and not with others.
  const steps = [['proposed', 0.35], ['pd', 0.6], ['proposed', 0.62], ['pd', 0.3], ['proposed', 0.41], ['pd', 0.75], ['proposed', 0.8]];
  for (const [ctl, x] of steps) {
    await move(page, ctl === 'pd' ? 'pd-pos-kp-slider' : 'proposed-pos-k1-slider', x);
    await quiet(page, 600);
    const r = await page.evaluate(keptPixels);
    assert.ok(r.charts >= 3, `charts on screen compared: ${r.charts}`);
    assert.deepEqual(r.differ, [], 'the kept paths draw the same pixels as paths built afresh');
    kept += r.kept;
  }
  assert.ok(kept >= steps.length, `lines drawn from kept paths over the changes: ${kept}`);
  assert.deepEqual(problems, []);
  await close();
});

test('after a burst of slider changes every drawn line is the run’s column for the controls as they are, or its chart says it is updating', async () => {
  const { page, problems, close } = await openPage(env.browser, env.server.url, { width: 1440, height: 900, drawn: true, init: [holdIdle] });
  const sliders = ['pd-pos-kp-slider', 'proposed-pos-k1-slider'];
  // A burst: 16 changes, 0–40 ms apart, of both controllers' gains (a drag, and a second control).
  for (let i = 0; i < 16; i++) {
    await move(page, sliders[i % 3 === 2 ? 1 : 0], 0.3 + 0.4 * Math.abs(Math.sin(i * 1.7)));
    await page.waitForTimeout((i * 13) % 41);
  }
  await quiet(page);
  // What is drawn is the newest, or marked as waiting (charts off screen, idle drawing held).
  const now = await page.evaluate(compareCharts);
  assert.deepEqual(now.drawn, now.digests, 'the runs drawn last are those of the newest configs');
  const wrong = now.charts.filter((c) => !c.ok && !c.stale);
  assert.deepEqual(wrong, [], 'a chart that does not say it is updating shows the newest runs');
  assert.ok(now.charts.filter((c) => c.ok && c.lines > 0).length >= 3, `the charts on screen are drawn: ${JSON.stringify(now.charts)}`);
  const onScreen = await page.evaluate(() => [...document.querySelectorAll('[data-chart]')].filter((b) => {
    const r = b.getBoundingClientRect();
    return r.bottom > 0 && r.top < innerHeight;
  }).map((b) => b.dataset.chart));
  assert.ok(onScreen.length >= 3);
  for (const id of onScreen) assert.equal(now.charts.find((c) => c.id === id)?.stale, false, `${id} is on screen and up to date`);
  const waiting = now.charts.filter((c) => c.stale).map((c) => c.id);
  assert.ok(waiting.length >= 8 && waiting.every((id) => !onScreen.includes(id)), `charts off screen wait, marked: ${waiting}`);
  assert.equal(await page.evaluate(() => document.querySelectorAll('[data-stale][aria-busy="true"]').length >= 4), true, 'their figures are busy');

  // Idle drawing resumes: the charts off screen are drawn without being seen.
  await page.evaluate(() => window.__idle.release());
  await page.waitForFunction(() => !document.querySelector('.chart[data-stale]'), null, { timeout: 15000 });
  const idle = await page.evaluate(compareCharts);
  assert.deepEqual(idle.charts.filter((c) => !c.ok && !c.stale), []);

  // Every figure in turn comes into view (the theory figures start their run then); nothing is left waiting.
  for (const id of await page.evaluate(() => [...document.querySelectorAll('section.figure')].map((f) => f.id))) {
    await page.locator(`#${id}`).scrollIntoViewIfNeeded();
    await page.waitForTimeout(150);
  }
  await page.waitForFunction(() => !document.querySelector('[data-stale]'), null, { timeout: 15000 }).catch(async (e) => {
    const left = await page.evaluate(() => [...document.querySelectorAll('[data-stale]')].map((x) => x.dataset.chart ?? x.id));
    throw new Error(`still marked as updating: ${left.join(', ')} (${e.message})`);
  });
  const all = await page.evaluate(compareCharts);
  assert.equal(all.theory, true, 'the theory run was made');
  assert.deepEqual(all.charts.filter((c) => !c.ok || c.stale), [], 'every chart shows the newest runs');
  assert.ok(all.charts.filter((c) => c.lines > 0).length >= 18, `charts with lines: ${all.charts.filter((c) => c.lines > 0).length}`);
  assert.deepEqual(problems, []);
  await close();
});
