#!/usr/bin/env node
// Browser benchmark of the Study panel (a script, not a test):
//   node web/bench/study-bench.mjs [--repeat 3] [--root DIR] [--cli PATH]
// Builds web/dist, serves it on 127.0.0.1 and runs the 21 × 21 sweep of scenario B,
// proposed, 30 s each (441 runs; the "gain map of the z loop" preset) in headless
// Chromium, reading the page's `rotorlab:study` events. Prints the time from the Run
// click to the first cells and to the last, the longest main-thread task while it runs
// (PerformanceObserver 'longtask': tasks over 50 ms), and, on a second run cancelled
// after its first cells, the time from the Cancel click to the cancelled state and
// whether any chunk arrived after it. Per run it also gives the workers' own time in
// the chunks (the ms each answer carries) against the wall time × workers (what the
// workers spent waiting for their next chunk), and the main thread's CPU time while
// the study runs (CDP TaskDuration: the panel's drawing, on the cores the workers use).
// --root DIR serves a web/dist built
// before (an A/B in one sitting); --cli PATH (the rotorlab binary) runs
// `PATH study examples/studies/gain-map-z.json --threads CORES` before each page run,
// in the same sitting, and prints the page's time over the CLI's.
import { spawnSync } from 'node:child_process';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { launchChromium } from '../tests/chromium.mjs';
import { build } from '../build.mjs';
import { startServer } from '../serve.mjs';

const arg = (name, def) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : def; };
const REPEAT = Number(arg('--repeat', 3));
const CLI = arg('--cli', '');
const repo = join(dirname(fileURLToPath(import.meta.url)), '..', '..');
const root = arg('--root', '') || await build({ quiet: true });
const server = await startServer({ root, port: 0 });
const browser = await launchChromium();
const f = (x) => `${(x / 1000).toFixed(2)} s`;
try {
  const page = await browser.newPage({ viewport: { width: 1440, height: 900 } });
  await page.addInitScript(() => {
    window.__study = [];
    window.__long = [];
    addEventListener('rotorlab:study', (e) => window.__study.push({ ...e.detail, at: performance.now() }));
    window.__chunks = []; // { at, ms }: every study chunk's answer, with the worker's own time in it
    const W = window.Worker;
    window.Worker = class extends W {
      constructor(...a) {
        super(...a);
        this.addEventListener('message', (e) => { if (e.data?.type === 'study' && e.data.ms != null) window.__chunks.push({ at: performance.now(), ms: e.data.ms }); });
      }
    };
    new PerformanceObserver((l) => { for (const e of l.getEntries()) window.__long.push({ start: e.startTime, ms: e.duration }); }).observe({ type: 'longtask', buffered: true });
  });
  await page.goto(server.url);
  await page.waitForSelector('#study-run');
  await page.waitForTimeout(1500); // the first plot drawn, the main pool idle
  const cores = await page.evaluate(() => navigator.hardwareConcurrency);
  // The page's main-thread CPU time (CDP TaskDuration in thread ticks): what the panel's own
  // drawing takes from the cores the workers run on.
  const cdp = await page.context().newCDPSession(page);
  await cdp.send('Performance.enable', { timeDomain: 'threadTicks' });
  const taskMs = async () => 1000 * (await cdp.send('Performance.getMetrics')).metrics.find((m) => m.name === 'TaskDuration').value;
  await page.selectOption('#study-preset', 'gain-map-z');
  const rows = [];
  const cli = [];
  for (let i = 0; i < REPEAT; i++) {
    if (CLI) {
      const c0 = performance.now();
      const r = spawnSync(CLI, ['study', 'examples/studies/gain-map-z.json', '--threads', String(cores), '--out', '/dev/null'], { cwd: repo, stdio: 'ignore' });
      if (r.status !== 0) throw new Error(`${CLI} study: exit ${r.status}`);
      cli.push(performance.now() - c0);
    }
    const n = await page.evaluate(() => window.__study.filter((e) => e.state === 'done').length);
    const cpu0 = await taskMs();
    const t0 = await page.evaluate(() => { window.__long = []; document.getElementById('study-run').click(); return performance.now(); });
    await page.waitForFunction((k) => window.__study.filter((e) => e.state === 'done').length > k, n, { timeout: 120000 });
    const mainMs = (await taskMs()) - cpu0;
    const r = await page.evaluate((t) => {
      const ev = window.__study.filter((e) => e.at >= t);
      const first = ev.find((e) => e.state === 'progress');
      const done = ev.find((e) => e.state === 'done');
      const long = window.__long.filter((x) => x.start >= t && x.start <= done.at);
      const work = window.__chunks.filter((x) => x.at >= t && x.at <= done.at).reduce((a, x) => a + x.ms, 0);
      return { first: first.at - t, firstRuns: first.done, last: done.at - t, chunks: ev.filter((e) => e.state === 'progress').length, long: long.length, longest: Math.max(0, ...long.map((x) => x.ms)), work };
    }, t0);
    r.main = mainMs;
    rows.push(r);
    const idle = 1 - r.work / (cores * r.last);
    console.log(`run ${i + 1}: first cells (${r.firstRuns} runs) after ${f(r.first)}, last cell after ${f(r.last)}; ${r.chunks} chunks; workers in their chunks ${f(r.work)} of ${cores} × ${f(r.last)} (${(100 * idle).toFixed(1)} % waiting); main thread ${f(r.main)} of CPU (${(100 * r.main / r.last).toFixed(1)} % of a core; the wait for the answer polls it too), tasks over 50 ms: ${r.long}${r.long ? ` (longest ${r.longest.toFixed(0)} ms)` : ''}${CLI ? `; CLI just before: ${f(cli[i])}` : ''}`);
  }
  const med = (k) => rows.map((r) => r[k]).sort((a, b) => a - b)[Math.floor(rows.length / 2)];
  console.log(`441-run sweep on ${cores} workers: median first cells ${f(med('first'))}, median last cell ${f(med('last'))}`);
  if (CLI) {
    const m = [...cli].sort((a, b) => a - b)[Math.floor(cli.length / 2)];
    console.log(`CLI (--threads ${cores}), same sitting: median ${f(m)}; page / CLI ${(med('last') / m).toFixed(2)} (target ≤ 1.1); per pair ${rows.map((r, i) => (r.last / cli[i]).toFixed(2)).join(', ')}`);
  }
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
