#!/usr/bin/env node
// Browser benchmark of the Study panel (a script, not a test):
//   node web/bench/study-bench.mjs [--repeat 3]
// Builds web/dist, serves it on 127.0.0.1 and runs the 21 × 21 sweep of scenario B,
// proposed, 30 s each (441 runs; the "gain map of the z loop" preset) in headless
// Chromium, reading the page's `rotorlab:study` events. Prints the time from the Run
// click to the first cells and to the last, the longest main-thread task while it runs
// (PerformanceObserver 'longtask': tasks over 50 ms), and, on a second run cancelled
// after its first cells, the time from the Cancel click to the cancelled state and
// whether any chunk arrived after it.
import { chromium } from 'playwright-core';
import { build } from '../build.mjs';
import { startServer } from '../serve.mjs';

const arg = (name, def) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : def; };
const REPEAT = Number(arg('--repeat', 3));
const root = await build({ quiet: true });
const server = await startServer({ root, port: 0 });
const browser = await chromium.launch({
  executablePath: '/usr/bin/chromium',
  args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking', '--disable-component-update', '--disable-sync'],
});
const f = (x) => `${(x / 1000).toFixed(2)} s`;
try {
  const page = await browser.newPage({ viewport: { width: 1440, height: 900 } });
  await page.addInitScript(() => {
    window.__study = [];
    window.__long = [];
    addEventListener('rotorlab:study', (e) => window.__study.push({ ...e.detail, at: performance.now() }));
    new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__long.push({ start: e.startTime, ms: e.duration }); }).observe({ type: 'longtask', buffered: true });
  });
  await page.goto(server.url);
  await page.waitForSelector('#study-run');
  await page.waitForTimeout(1500); // the first plot drawn, the main pool idle
  const cores = await page.evaluate(() => navigator.hardwareConcurrency);
  await page.selectOption('#study-preset', 'gain-map-z');
  const rows = [];
  for (let i = 0; i < REPEAT; i++) {
    const n = await page.evaluate(() => window.__study.filter((e) => e.state === 'done').length);
    const t0 = await page.evaluate(() => { window.__long = []; document.getElementById('study-run').click(); return performance.now(); });
    await page.waitForFunction((k) => window.__study.filter((e) => e.state === 'done').length > k, n, { timeout: 120000 });
    const r = await page.evaluate((t) => {
      const ev = window.__study.filter((e) => e.at >= t);
      const first = ev.find((e) => e.state === 'progress');
      const done = ev.find((e) => e.state === 'done');
      const long = window.__long.filter((x) => x.start >= t && x.start <= done.at);
      return { first: first.at - t, firstRuns: first.done, last: done.at - t, chunks: ev.filter((e) => e.state === 'progress').length, long: long.length, longest: Math.max(0, ...long.map((x) => x.ms)) };
    }, t0);
    rows.push(r);
    console.log(`run ${i + 1}: first cells (${r.firstRuns} runs) after ${f(r.first)}, last cell after ${f(r.last)}; ${r.chunks} chunks; main-thread tasks over 50 ms: ${r.long}${r.long ? ` (longest ${r.longest.toFixed(0)} ms)` : ''}`);
  }
  const med = (k) => rows.map((r) => r[k]).sort((a, b) => a - b)[Math.floor(rows.length / 2)];
  console.log(`441-run sweep on ${cores} workers: median first cells ${f(med('first'))}, median last cell ${f(med('last'))}`);
  // Cancel after the first cells.
  const t0 = await page.evaluate(() => { document.getElementById('study-run').click(); return performance.now(); });
  await page.waitForFunction((t) => window.__study.some((e) => e.at > t && e.state === 'progress'), t0);
  const tc = await page.evaluate(() => { document.getElementById('study-cancel').click(); return performance.now(); });
  await page.waitForTimeout(500);
  const c = await page.evaluate((t) => {
    const ev = window.__study.filter((e) => e.at >= t);
    const cancelled = ev.find((e) => e.state === 'cancelled');
    return { ms: cancelled.at - t, done: cancelled.done, after: ev.filter((e) => e.state === 'progress' && e.at > cancelled.at).length };
  }, tc);
  console.log(`cancel: cancelled state ${c.ms.toFixed(1)} ms after the click (${c.done} of 441 runs in), ${c.after} chunks after it`);
} finally {
  await browser.close();
  await server.close();
}
