#!/usr/bin/env node
// Browser benchmark of the playground (a script, not a test):
//   node web/bench/page-bench.mjs [--changes 20] [--warmup 5] [--loads 5] [--url '?query'] [--slider ID,ID] [--scroll ID] [--gap MS] [--height PX] [--settle MS] [--profile] [--root DIR] [--wall] [--raster] [--gpu]
//   --scroll ID: scroll element ID into view first (e.g. fig-stability: the theory figures on screen);
//   --gap MS: pause after each change's next frame (default 400: the idle work a change starts,
//     the theory figures' own rerun among it, runs inside the change's window and is counted);
//   --height PX: viewport height (default 900; 6000 puts every figure, the theory figures among them, on screen at once);
//   --settle MS: after the last change, wait this long (default 1500) inside the last change's window, so the idle
//     drawing of figures off screen that a burst leaves for the end is counted too;
//   --root DIR: serve DIR (a web/dist built before, e.g. of another commit, for an A/B in one sitting) instead of building web/dist;
//   --trace-out PREFIX: with --profile, writes each slider's trace to PREFIX-SLIDER.json (for DevTools);
//   --profile: one more round of the changes under a Performance trace and a CPU profile, broken down per change;
//   --raster: only the canvas cost of one chart (pos-x, the x position chart at the top): in a fresh page, uPlot's redraw of
//     it with the lines it has, forced to raster (getImageData of one pixel), as drawn, with 1-px lines, without the
//     markers and with no lines (axes and grid), alternated over rounds (the software raster this machine has).
//   --gpu: Chromium with a GPU as far as this machine can show one (SwiftShader: tests/chromium.mjs GPU_ARGS): the
//     canvas drawing is recorded on the main thread and rastered in the GPU process, as on a machine with a GPU.
// Builds web/dist, serves it on 127.0.0.1, and prints
//   - navigation → first complete plot (performance.now() at the first `rotorlab:drawn` event, whose origin is navigation start)
//   - per slider change (the page driven from here, one change at a time), median and p95 of:
//       main-thread time: CDP Performance.getMetrics TaskDuration (every task of the page's main thread, minus
//         DevToolsCommandDuration, the bench's own commands) from one change to the next, gap and settle included,
//         in the main thread's CPU time (timeDomain threadTicks: what the page itself costs, not what other
//         processes on a shared machine take from it; --wall for wall-clock time);
//       of which script (ScriptDuration), layout (LayoutDuration) and style (RecalcStyleDuration);
//       input → plots drawn (every visible chart's setData committed: the `rotorlab:drawn` event) and → the next frame;
//       the run times of the controllers re-simulated for it (the workers' own timing of each result that arrived
//         between the input and the draw; the theory run is listed apart) and the slowest of them;
//       next frame − slowest run: what the page adds to the simulation;
//   - per slider, the page's idle callbacks during its changes (the drawing of what is off screen, in slices
//     that start no new step after 4 ms): how many, the time of each (wall clock), and how many took over 4 ms;
//   - and the targets' ratios read from these: main-thread time ≤ 8 ms (top of the page) or ≤ 25 ms (every
//     figure on screen), input → next frame p95 ≤ slowest run + 16 ms.
// It reads the page through its events (and the workers' run times) with the init script of tests/inject.mjs.
import { join } from 'node:path';
import { launchChromium } from '../tests/chromium.mjs';
import { build, PAGE } from '../build.mjs';
import { startServer } from '../serve.mjs';
import { instrument } from '../tests/inject.mjs';
import { byArea, lineSources, top } from './profile.mjs';

const arg = (name, def) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : def; };
const CHANGES = Number(arg('--changes', 20));
const QUERY = arg('--url', '');
const SLIDERS = (arg('--slider', 'pd-pos-kp-slider,proposed-pos-k1-slider')).split(',');
const LOADS = Number(arg('--loads', 5));
const WARMUP = Number(arg('--warmup', 5)); // changes dropped while the Wasm code tiers up
const SCROLL = arg('--scroll', '');
const GAP = Number(arg('--gap', 400));
const HEIGHT = Number(arg('--height', 900));
const SETTLE = Number(arg('--settle', 1500));
const PROFILE = process.argv.includes('--profile');
const WALL = process.argv.includes('--wall');
const RASTER = process.argv.includes('--raster');
const GPU = process.argv.includes('--gpu');

const ROOT = arg('--root', '');
const root = ROOT || await build({ quiet: true });
const server = await startServer({ root, port: 0 });
const bundleLines = lineSources(join(root, 'src', `${PAGE}.map`));
const browser = await launchChromium({ gpu: GPU });
const q = (xs, p) => { if (!xs.length) return NaN; const s = [...xs].sort((a, b) => a - b); return s[Math.min(s.length - 1, Math.max(0, Math.ceil(p * s.length) - 1))]; };
const f = (x) => `${x.toFixed(1)} ms`;
const mp = (xs) => `median ${f(q(xs, 0.5))}, p95 ${f(q(xs, 0.95))}`;
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));

/** In the page, before its scripts: each idle callback's time (window.__idleMs, wall clock). */
function timeIdle() {
  const real = window.requestIdleCallback;
  window.__idleMs = [];
  if (!real) return;
  window.requestIdleCallback = (fn, opts) => real((deadline) => {
    const t0 = performance.now();
    try {
      fn(deadline);
    } finally {
      window.__idleMs.push(performance.now() - t0);
    }
  }, opts);
}

/** One slider change in the page: resolves when its batch is drawn and the next frame has come. */
function change({ id, i }) {
  const s = document.getElementById(id);
  const lo = Number(s.min), hi = Number(s.max);
  s.dataset.benchBase ??= s.value;
  const base = Number(s.dataset.benchBase);
  const v = Math.min(hi, Math.max(lo, base + (hi - lo) * 0.2 * Math.sin(i + 1)));
  const t = window.__test;
  return new Promise((done) => {
    const t0 = performance.now();
    const gen = t.drawn.at(-1).gen + 1; // the next request's
    const on = (e) => {
      if (e.detail.gen < gen) return;
      removeEventListener('rotorlab:drawn', on);
      const t1 = performance.now();
      requestAnimationFrame(() => {
        const t2 = performance.now();
        const runs = t.runLog.filter((r) => r.at >= t0 && r.at <= t1 && !r.theory).map((r) => ({ ctl: r.ctl, ms: r.ms }));
        done({ drawn: t1 - t0, frame: t2 - t0, runs });
      });
    };
    addEventListener('rotorlab:drawn', on);
    s.value = String(v);
    s.dispatchEvent(new Event('input', { bubbles: true }));
  });
}

const METRICS = ['TaskDuration', 'DevToolsCommandDuration', 'ScriptDuration', 'LayoutDuration', 'RecalcStyleDuration'];
async function metrics(cdp) {
  const { metrics: m } = await cdp.send('Performance.getMetrics');
  return Object.fromEntries(m.filter((x) => METRICS.includes(x.name)).map((x) => [x.name, x.value * 1000]));
}

/** `n` changes of slider `id` driven from here; per change: main-thread times (CDP) and the page's timings. */
async function changes(page, cdp, id, n, from) {
  const out = [];
  let m0 = await metrics(cdp);
  for (let i = 0; i < n; i++) {
    const r = await page.evaluate(change, { id, i: from + i });
    await sleep(GAP + (i === n - 1 ? SETTLE : 0));
    const m1 = await metrics(cdp);
    const d = (k) => m1[k] - m0[k];
    out.push({ ...r, task: d('TaskDuration') - d('DevToolsCommandDuration'), script: d('ScriptDuration'), layout: d('LayoutDuration'), style: d('RecalcStyleDuration') });
    m0 = m1;
  }
  return out;
}

// Self time of the trace's events on the page's main thread, by name.
function traceSelf(trace) {
  const ev = JSON.parse(trace.toString()).traceEvents;
  const main = ev.find((e) => e.name === 'thread_name' && e.args?.name === 'CrRendererMain');
  const xs = ev.filter((e) => e.pid === main.pid && e.tid === main.tid && e.ph === 'X' && e.dur > 0).sort((a, b) => a.ts - b.ts || b.dur - a.dur);
  const self = new Map();
  const stack = [];
  for (const e of xs) {
    while (stack.length && stack.at(-1).ts + stack.at(-1).dur <= e.ts) stack.pop();
    const parent = stack.at(-1);
    if (parent) self.set(parent.name, (self.get(parent.name) ?? 0) - e.dur / 1000);
    self.set(e.name, (self.get(e.name) ?? 0) + e.dur / 1000);
    stack.push(e);
  }
  return self;
}

/** In the page: ms per redraw + raster of chart `id`, per variant, over `rounds` alternated rounds of `n` each. */
async function rasterCost({ id, rounds, n }) {
  const u = [...window.__test.plots].find((p) => p.root.isConnected && p.root.closest('[data-chart]')?.dataset.chart === id);
  if (!u) return null;
  const once = async () => {
    u.redraw(false, false); // the paths as they are: the canvas work only
    await null; await null; // uPlot commits in a microtask
    u.ctx.getImageData(0, 0, 1, 1); // the recorded drawing, rasterised now
  };
  const widths = u.series.map((x) => x.width);
  const draw = u.hooks.draw;
  // [on, off]: the context's lineJoin held at `join` whatever uPlot sets.
  const joinsAs = (ctx, join) => {
    const real = Object.getOwnPropertyDescriptor(CanvasRenderingContext2D.prototype, 'lineJoin');
    return [
      () => Object.defineProperty(ctx, 'lineJoin', { configurable: true, get: () => real.get.call(ctx), set: () => real.set.call(ctx, join) }),
      () => { delete ctx.lineJoin; },
    ];
  };
  const VARIANTS = {
    'as drawn': [() => {}, () => {}],
    '1-px lines': [() => u.series.forEach((x, i) => { if (i) x.width = 1; }), () => u.series.forEach((x, i) => { x.width = widths[i]; })],
    'no markers': [() => { u.hooks.draw = []; }, () => { u.hooks.draw = draw; }],
    // uPlot strokes every line with round joins; the canvas told to join them otherwise
    'bevel joins': joinsAs(u.ctx, 'bevel'),
    'miter joins': joinsAs(u.ctx, 'miter'),
    'no lines (axes, grid)': [() => u.series.forEach((x, i) => { if (i) x.show = false; }), () => u.series.forEach((x, i) => { if (i) x.show = true; })],
  };
  const ms = Object.fromEntries(Object.keys(VARIANTS).map((k) => [k, []]));
  for (let r = 0; r < rounds; r++) {
    for (const [k, [on, off]] of Object.entries(VARIANTS)) {
      on();
      await once();
      const t0 = performance.now();
      for (let i = 0; i < n; i++) await once();
      ms[k].push((performance.now() - t0) / n);
      off();
    }
  }
  await once();
  return { size: `${u.ctx.canvas.width} × ${u.ctx.canvas.height}`, lines: u.series.length - 1, points: u.data[0].length, ms };
}

try {
  if (RASTER) {
    const page = await (await browser.newContext({ viewport: { width: 1440, height: HEIGHT } })).newPage();
    await instrument(page); // with the uPlot wrapper: the charts are reachable
    await page.goto(server.url + QUERY);
    await page.waitForFunction(() => window.__test.drawn.length, null, { timeout: 20000 });
    await sleep(2500);
    const r = await page.evaluate(rasterCost, { id: 'pos-x', rounds: 5, n: 20 });
    if (!r) throw new Error('no chart "pos-x" on the page');
    console.log(`one chart (pos-x, canvas ${r.size}, ${r.lines} lines of ${r.points} points), redraw + raster, ms per draw: median of 5 rounds (range)`);
    for (const [k, xs] of Object.entries(r.ms)) console.log(`  ${k.padEnd(24)} ${q(xs, 0.5).toFixed(2)} (${Math.min(...xs).toFixed(2)}–${Math.max(...xs).toFixed(2)})`);
    console.log(`(Chromium ${browser.version()}, --disable-gpu: software raster)`);
    await browser.close();
    await server.close();
    process.exit(0);
  }
  const firsts = [];
  let page;
  for (let i = 0; i < LOADS; i++) {
    const ctx = await browser.newContext({ viewport: { width: 1440, height: HEIGHT } });
    page = await ctx.newPage();
    await instrument(page, { wrap: false });
    await page.addInitScript(timeIdle);
    await page.goto(server.url + QUERY);
    await page.waitForFunction(() => window.__test.drawn.length, null, { timeout: 20000 });
    firsts.push(await page.evaluate(() => window.__test.firstPlotMs));
    if (i < LOADS - 1) await ctx.close();
  }
  console.log(`${ROOT || 'web/dist'}: main-thread times in ${WALL ? 'wall-clock' : 'CPU'} time; viewport 1440 × ${HEIGHT}${QUERY ? `, ${QUERY}` : ''}${SCROLL ? `, scrolled to #${SCROLL}` : ''}; ${GAP} ms after each change's next frame, ${SETTLE} ms more after the last`);
  console.log(`navigation → first complete plot: median ${f(q(firsts, 0.5))}, worst ${f(Math.max(...firsts))} over ${LOADS} fresh loads (first ${f(firsts[0])})`);
  const runMs = await page.evaluate(() => window.__test.runMs);
  console.log(`  first simulation in the worker: ${Object.entries(runMs).map(([k, v]) => `${k} ${f(v)}`).join(', ')}`);
  // The module's compile in the same page (from its bytes, so no code cache), against the first plot.
  const load = await page.evaluate(async () => {
    const bytes = await (await fetch('pkg/rotorlab_bg.wasm')).arrayBuffer();
    const t0 = performance.now();
    await WebAssembly.compile(bytes);
    const nav = performance.getEntriesByType('navigation')[0];
    const wasm = performance.getEntriesByType('resource').find((r) => r.name.endsWith('rotorlab_bg.wasm'));
    return { compile: performance.now() - t0, dcl: nav.domContentLoadedEventEnd, wasmEnd: wasm?.responseEnd ?? NaN };
  });
  const bound = 2 * (load.compile + (runMs.proposed ?? NaN));
  console.log(`  module compile ${f(load.compile)} (WebAssembly.compile of its bytes, in the last page); DOMContentLoaded at ${f(load.dcl)}, the module fetched by ${f(load.wasmEnd)}`);
  console.log(`  target: first plot (last load) ${f(firsts.at(-1))} ≤ 2 × (compile + first proposed run) = ${f(bound)}: ${firsts.at(-1) <= bound ? 'met' : 'not met'}`);
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Performance.enable', { timeDomain: WALL ? 'timeTicks' : 'threadTicks' });
  if (SCROLL) {
    await page.evaluate((id) => document.getElementById(id)?.scrollIntoView(), SCROLL);
    await sleep(1500);
  }
  await sleep(2000); // the first load's idle work (figures off screen, the theory run)
  for (const slider of SLIDERS) {
    if (!(await page.evaluate((id) => !!document.getElementById(id), slider))) { console.log(`${slider}: no such slider`); continue; }
    await changes(page, cdp, slider, WARMUP, 0);
    await page.evaluate(() => window.__idleMs.splice(0));
    const res = await changes(page, cdp, slider, CHANGES, WARMUP);
    const idle = await page.evaluate(() => window.__idleMs.splice(0));
    const col = (k) => res.map((r) => r[k]);
    const slowest = res.map((r) => Math.max(0, ...r.runs.map((x) => x.ms)));
    const ran = {};
    for (const r of res) for (const x of r.runs) (ran[x.ctl] ??= []).push(x.ms);
    const over = res.map((r, i) => r.frame - slowest[i]);
    console.log(`slider ${slider} (${CHANGES} changes, ${await page.evaluate(() => Object.keys(window.__test.iae()).join(' + '))} shown):`);
    console.log(`  main-thread time per change: ${mp(col('task'))}, mean ${f(col('task').reduce((a, b) => a + b, 0) / CHANGES)}`);
    console.log(`    of which script ${mp(col('script'))}; layout ${mp(col('layout'))}; style ${mp(col('style'))}`);
    console.log(`  input → plots drawn: ${mp(col('drawn'))}`);
    console.log(`  input → next frame:  ${mp(col('frame'))}`);
    console.log(`  re-simulated: ${Object.entries(ran).map(([k, v]) => `${k} ${v.length}× ${mp(v)}`).join('; ') || 'none'}`);
    console.log(`  next frame − slowest run: ${mp(over)}`);
    console.log(`  idle callbacks (what is off screen) during the changes: ${idle.length}${idle.length ? `, ${mp(idle)}, longest ${f(Math.max(...idle))}; ${idle.filter((x) => x > 4).length} over 4 ms` : ''}`);
    const target = HEIGHT >= 6000 ? 25 : 8;
    const okTask = q(col('task'), 0.5) <= target;
    const okFrame = q(col('frame'), 0.95) <= q(slowest, 0.95) + 16;
    console.log(`  targets: main thread median ${f(q(col('task'), 0.5))} ≤ ${target} ms: ${okTask ? 'met' : 'not met'}; `
      + `next frame p95 ${f(q(col('frame'), 0.95))} ≤ slowest run p95 ${f(q(slowest, 0.95))} + 16 ms: ${okFrame ? 'met' : 'not met'}`);
    if (PROFILE) {
      await cdp.send('Profiler.enable');
      await cdp.send('Profiler.setSamplingInterval', { interval: 100 });
      await browser.startTracing(page, { categories: ['devtools.timeline', 'disabled-by-default-devtools.timeline', 'v8', 'blink'] });
      await cdp.send('Profiler.start');
      await changes(page, cdp, slider, CHANGES, WARMUP);
      const { profile } = await cdp.send('Profiler.stop');
      const trace = await browser.stopTracing();
      if (arg('--trace-out', '')) (await import('node:fs')).writeFileSync(`${arg('--trace-out')}-${slider}.json`, trace);
      console.log(`  profile of ${CHANGES} more changes (CPU profile at 0.1 ms, self time per change, by area):`);
      const fns = new Map();
      console.log(top(byArea(profile, bundleLines, fns), 24, CHANGES));
      console.log('  the script functions with the most self time per change:');
      console.log(top(fns, 16, CHANGES));
      console.log('  trace, main thread, self time per change by event:');
      console.log(top(traceSelf(trace), 24, CHANGES));
    }
  }
  const misc = await page.evaluate(() => navigator.hardwareConcurrency);
  console.log(`(Chromium ${browser.version()}, ${misc} logical CPUs)`);
} finally {
  await browser.close();
  await server.close();
}
