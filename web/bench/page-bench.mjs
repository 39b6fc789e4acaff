#!/usr/bin/env node
// Browser benchmark of the playground (a script, not a test):
//   node web/bench/page-bench.mjs [--changes 50] [--warmup 5] [--loads 5] [--url '?query'] [--slider ID,ID] [--scroll ID] [--gap MS] [--height PX]
//   --scroll ID: scroll element ID into view first (e.g. fig-stability: the theory figures on screen);
//   --gap MS: pause between changes (default 20; 600 leaves the idle theory run time to run between them);
//   --height PX: viewport height (default 900; 6000 puts every figure, the theory figures among them, on screen at once)
// Builds web/dist, serves it on 127.0.0.1, and prints
//   - navigation → first complete plot (performance.now() at the first `rotorlab:drawn` event, whose origin is navigation start)
//   - slider change → redrawn plots (input event → every chart's setData committed, and → the next frame), median and p95
// It reads the page through its events (and the workers' run times) with the init script of tests/inject.mjs.
import { chromium } from 'playwright-core';
import { build } from '../build.mjs';
import { startServer } from '../serve.mjs';
import { instrument } from '../tests/inject.mjs';

const arg = (name, def) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : def; };
const CHANGES = Number(arg('--changes', 50));
const QUERY = arg('--url', '');
const SLIDERS = (arg('--slider', 'proposed-pos-k1-slider,pd-pos-kp-slider')).split(',');
const LOADS = Number(arg('--loads', 5));
const WARMUP = Number(arg('--warmup', 5)); // changes dropped while the Wasm code tiers up
const SCROLL = arg('--scroll', '');
const GAP = Number(arg('--gap', 20));
const HEIGHT = Number(arg('--height', 900));

const root = await build({ quiet: true });
const server = await startServer({ root, port: 0 });
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const q = (xs, p) => { const s = [...xs].sort((a, b) => a - b); return s[Math.min(s.length - 1, Math.ceil(p * s.length) - 1)]; };
const f = (x) => `${x.toFixed(1)} ms`;
try {
  const firsts = [];
  let page;
  for (let i = 0; i < LOADS; i++) {
    const ctx = await browser.newContext({ viewport: { width: 1440, height: HEIGHT } });
    page = await ctx.newPage();
    await instrument(page, { wrap: false });
    await page.goto(server.url + QUERY);
    await page.waitForFunction(() => window.__test.drawn.length, null, { timeout: 20000 });
    firsts.push(await page.evaluate(() => window.__test.firstPlotMs));
    if (i < LOADS - 1) await ctx.close();
  }
  console.log(`navigation → first complete plot: median ${f(q(firsts, 0.5))}, worst ${f(Math.max(...firsts))} over ${LOADS} fresh loads (first ${f(firsts[0])})`);
  const runMs = await page.evaluate(() => window.__test.runMs);
  console.log(`  first simulation in the worker: ${Object.entries(runMs).map(([k, v]) => `${k} ${f(v)}`).join(', ')}`);

  if (SCROLL) {
    await page.evaluate((id) => document.getElementById(id)?.scrollIntoView(), SCROLL);
    await page.waitForTimeout(1500);
  }
  for (const slider of SLIDERS) {
    const res = await page.evaluate(async ({ id, n, warm, gap }) => {
      const s = document.getElementById(id);
      if (!s) return null;
      const lo = Number(s.min), hi = Number(s.max);
      const base = Number(s.value);
      const out = { drawn: [], frame: [] };
      for (let i = 0; i < n + warm; i++) {
        const v = Math.min(hi, Math.max(lo, base + (hi - lo) * 0.2 * Math.sin(i + 1)));
        await new Promise((done) => {
          const t0 = performance.now();
          const gen = window.__test.drawn.at(-1).gen + 1; // the next request's
          const on = (e) => {
            if (e.detail.gen < gen) return;
            removeEventListener('rotorlab:drawn', on);
            const t1 = performance.now();
            requestAnimationFrame(() => {
              if (i >= warm) { out.drawn.push(t1 - t0); out.frame.push(performance.now() - t0); }
              setTimeout(done, gap);
            });
          };
          addEventListener('rotorlab:drawn', on);
          s.value = String(v);
          s.dispatchEvent(new Event('input', { bubbles: true }));
        });
      }
      return out;
    }, { id: slider, n: CHANGES, warm: WARMUP, gap: GAP });
    if (!res) { console.log(`${slider}: no such slider`); continue; }
    console.log(`slider ${slider} → redrawn plots (${CHANGES} changes, ${await page.evaluate(() => Object.keys(window.__test.iae()).join('+'))}):`);
    console.log(`  input → plots drawn: median ${f(q(res.drawn, 0.5))}, p95 ${f(q(res.drawn, 0.95))}`);
    console.log(`  input → next frame:  median ${f(q(res.frame, 0.5))}, p95 ${f(q(res.frame, 0.95))}`);
  }
  const misc = await page.evaluate(() => navigator.hardwareConcurrency);
  console.log(`(Chromium ${browser.version()}, ${misc} logical CPUs)`);
} finally {
  await browser.close();
  await server.close();
}
