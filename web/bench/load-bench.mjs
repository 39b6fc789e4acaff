#!/usr/bin/env node
// The page's load, for an A/B of builds in one sitting (a script, not a test):
//   node web/bench/load-bench.mjs [--rounds 6] [--timeline] [--profile] [--returning] [--gpu] DIR [DIR …]
// Each DIR is a built page (`node web/build.mjs --out DIR` in each checkout), served by
// web/serve.mjs in a process of its own, as a user's server is (in this script's
// process it would share its event loop with the browser's driver). Every round
// loads each DIR once in a fresh browser context (an incognito profile: no HTTP or
// code cache), in turn, and reads navigation → the first `rotorlab:drawn` event
// (the plots drawn), → the next frame (its requestAnimationFrame callback, just
// before the plots are painted), and the main thread's CPU time when the bench reads
// it after that frame (CDP TaskDuration, thread ticks). That read comes a few ms
// later, and counts what the page did meanwhile: since the sidebar is built after the
// first plot, its build too. Prints each DIR's medians and every load.
// --timeline: one more load of each DIR under a trace: per thread, the ms it was
// busy in each 100-ms slice up to the first plot, and what the threads besides the
// main one spent their time on (V8's Wasm compiles, script parsing, the runs).
// --profile: one more load of each DIR under a CPU profile of its main thread: the self
// time up to the first plot by area of the page and by function (web/bench/profile.mjs).
// --returning: a returning visitor, for each DIR: a browser with a profile on disk
// (as a user's is), loaded once to fill its caches, then four more loads.
// --gpu: Chromium with a GPU as far as this machine can show one (tests/chromium.mjs GPU_ARGS).
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { spawn } from 'node:child_process';
import { fileURLToPath } from 'node:url';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { chromium } from 'playwright-core';
import { CHROMIUM, chromiumArgs, launchChromium } from '../tests/chromium.mjs';
import { instrument } from '../tests/inject.mjs';
import { PAGE } from '../build.mjs';
import { byArea, lineSources, top } from './profile.mjs';

const args = process.argv.slice(2);
const flag = (name, def) => { const i = args.indexOf(name); if (i < 0) return def; const v = args[i + 1]; args.splice(i, 2); return v; };
const ROUNDS = Number(flag('--rounds', 6));
const SWITCHES = ['--timeline', '--profile', '--returning', '--gpu'];
const [TIMELINE, PROFILE, RETURNING, GPU] = SWITCHES.map((s) => args.includes(s));
const roots = args.filter((a) => !SWITCHES.includes(a));
if (!roots.length || !(ROUNDS > 0) || roots.some((a) => a.startsWith('--'))) {
  console.error('usage: node web/bench/load-bench.mjs [--rounds N] [--timeline] [--profile] [--returning] [--gpu] DIR [DIR …]');
  process.exit(2);
}
/** web/serve.mjs on a free port, in a process of its own (ended with this one): { url, close() }. */
function serve(root) {
  const child = spawn(process.execPath, [fileURLToPath(new URL('../serve.mjs', import.meta.url)), '--root', root, '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
  const end = () => child.kill();
  process.once('exit', end);
  return new Promise((ok, fail) => {
    let out = '';
    child.stdout.on('data', (d) => {
      out += d;
      const url = out.match(/(http:\/\/\S+)\n/)?.[1]; // its first line, whole
      if (url) ok({ url, close: async () => { process.off('exit', end); end(); } });
    });
    child.once('exit', (code) => fail(new Error(`serve.mjs --root ${root} ended (${code}) before it served`)));
  });
}
const servers = [];
let browser = null;
/** The median (of an even count, the mean of the middle two). */
const med = (xs) => {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : (s[m - 1] + s[m]) / 2;
};
const ms = (x) => `${x.toFixed(0)} ms`;

/** One load in `ctx`: { first, frame, cpu, runs } (ms from navigation; the first runs' own ms). */
async function load(ctx, url, cdpMetrics = true) {
  const page = await ctx.newPage();
  await instrument(page, { wrap: false });
  const cdp = cdpMetrics ? await ctx.newCDPSession(page) : null;
  await cdp?.send('Performance.enable', { timeDomain: 'threadTicks' });
  await page.goto(url);
  await page.waitForFunction(() => window.__test.firstFrameMs, null, { timeout: 30000 });
  const r = await page.evaluate(() => ({ first: window.__test.firstPlotMs, frame: window.__test.firstFrameMs, runs: window.__test.runLog.slice(0, 2).map((x) => `${x.ctl} ${x.ms.toFixed(0)} ms`) }));
  if (cdp) r.cpu = 1000 * (await cdp.send('Performance.getMetrics')).metrics.find((m) => m.name === 'TaskDuration').value;
  return { ...r, page };
}

try {
  for (const root of roots) servers.push(await serve(root));
  browser = await launchChromium({ gpu: GPU });
  const first = roots.map(() => []);
  const frame = roots.map(() => []);
  const cpu = roots.map(() => []);
  for (let r = 0; r < ROUNDS; r++) {
    for (let k = 0; k < roots.length; k++) {
      const ctx = await browser.newContext({ viewport: { width: 1440, height: 900 } });
      const x = await load(ctx, servers[k].url);
      first[k].push(x.first);
      frame[k].push(x.frame);
      cpu[k].push(x.cpu);
      await ctx.close();
    }
  }
  console.log(`navigation → first plot, ${ROUNDS} fresh loads of each, alternated (Chromium ${browser.version()}):`);
  const list = (xs) => `[${xs.map((x) => x.toFixed(0)).join(' ')}]`;
  roots.forEach((root, k) => console.log(`  ${root}: drawn, median ${ms(med(first[k]))} ${list(first[k])}; on screen (the next frame), median ${ms(med(frame[k]))} ${list(frame[k])}; main thread's CPU read just after it, median ${ms(med(cpu[k]))}`));
  if (TIMELINE) for (let k = 0; k < roots.length; k++) await timeline(roots[k], servers[k].url);
  if (PROFILE) for (let k = 0; k < roots.length; k++) await profiled(roots[k], servers[k].url);
  if (RETURNING) for (let k = 0; k < roots.length; k++) await returning(roots[k], servers[k].url);
} finally {
  await browser?.close();
  for (const s of servers) await s.close();
}

/**
 * A returning visitor: a browser with its profile in a folder on disk, as a user's is
 * (the fresh loads' incognito contexts are not: loads again in one of those came
 * 100-200 ms later than these), loaded once and then four times more, each after the
 * one before has settled.
 */
async function returning(root, url) {
  const dir = mkdtempSync(join(tmpdir(), 'rotorlab-profile-'));
  const ctx = await chromium.launchPersistentContext(dir, { executablePath: CHROMIUM, args: chromiumArgs({ gpu: GPU }), viewport: { width: 1440, height: 900 } });
  try {
    const loads = [];
    for (let i = 0; i < 5; i++) {
      const x = await load(ctx, url, false);
      loads.push(x);
      await x.page.waitForTimeout(3000); // the tier-up done and the caches written
      await x.page.close();
    }
    const show = (x) => `${ms(x.frame)} (${x.runs.join(', ')})`;
    console.log(`${root}: a returning visitor (a profile on disk), the first plot on screen: first visit ${show(loads[0])}; then ${loads.slice(1).map(show).join('; ')}; median of the four ${ms(med(loads.slice(1).map((x) => x.frame)))}`);
  } finally {
    await ctx.close();
    rmSync(dir, { recursive: true, force: true });
  }
}

/** One fresh load of `root` under a CPU profile of its main thread, to the first plot. */
async function profiled(root, url) {
  const ctx = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await ctx.newPage();
  await instrument(page, { wrap: false });
  const cdp = await ctx.newCDPSession(page);
  await cdp.send('Profiler.enable');
  await cdp.send('Profiler.setSamplingInterval', { interval: 200 });
  await cdp.send('Profiler.start');
  await page.goto(url);
  await page.waitForFunction(() => window.__test.drawn.length, null, { timeout: 30000 });
  const { profile } = await cdp.send('Profiler.stop');
  const first = await page.evaluate(() => window.__test.firstPlotMs);
  await ctx.close();
  const fns = new Map();
  const areas = byArea(profile, lineSources(join(root, 'src', `${PAGE}.map`)), fns);
  areas.delete('(idle)');
  const busy = [...areas.values()].reduce((a, b) => a + b, 0);
  console.log(`${root}: one load under a CPU profile of the main thread (0.2-ms samples), first plot at ${ms(first)}; ${ms(busy)} of samples not idle, by area:`);
  console.log(top(areas, 24, 1));
  console.log('  the script functions with the most self time:');
  console.log(top(fns, 20, 1));
}

async function timeline(root, url) {
  const path = join(tmpdir(), `rotorlab-load-${process.pid}.json`);
  const ctx = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  const page = await ctx.newPage();
  await instrument(page, { wrap: false });
  await browser.startTracing(page, { path, categories: ['devtools.timeline', 'v8', 'v8.wasm', 'blink', 'loading'] });
  await page.goto(url);
  await page.waitForFunction(() => window.__test.drawn.length, null, { timeout: 30000 });
  const r = await page.evaluate(() => ({ first: window.__test.firstPlotMs, runs: window.__test.runLog.slice(0, 2).map((x) => `${x.ctl} at ${x.at.toFixed(0)} ms (${x.ms.toFixed(0)} ms in the worker)`) }));
  await browser.stopTracing();
  await page.close();
  const events = JSON.parse(readFileSync(path, 'utf8')).traceEvents;
  rmSync(path, { force: true });
  const names = new Map(events.filter((e) => e.name === 'thread_name').map((e) => [`${e.pid}:${e.tid}`, e.args.name]));
  const nav = events.find((e) => e.name === 'navigationStart');
  const t0 = nav ? nav.ts : Math.min(...events.filter((e) => e.ts).map((e) => e.ts));
  const SLICE = 100;
  const slices = Math.ceil((r.first + SLICE) / SLICE);
  const byThread = new Map();
  const work = new Map(); // what the threads besides the main one did: event name → ms
  for (const e of events) {
    if (e.ph !== 'X' || !e.dur || (e.ts - t0) / 1000 > r.first) continue;
    const name = names.get(`${e.pid}:${e.tid}`) ?? '?';
    if (!/CrRendererMain|DedicatedWorker|ThreadPool/.test(name)) continue;
    const key = `${name.replace('ThreadPoolForegroundWorker', 'ThreadPool').replace(' thread', '')} ${e.tid}`;
    if (!byThread.has(key)) byThread.set(key, []);
    byThread.get(key).push(e);
    if (!/CrRendererMain/.test(name) && /^(wasm\.|v8\.parse|V8\.(Maglev|Turbofan)|v8\.callFunction|HandlePostMessage)/.test(e.name)) work.set(e.name, (work.get(e.name) ?? 0) + e.dur / 1000);
  }
  console.log(`${root}: one load under a trace, first plot at ${ms(r.first)}; first runs received: ${r.runs.join(', ')}`);
  console.log(`  ms busy per ${SLICE}-ms slice from navigation (top-level events):`);
  for (const [key, list] of [...byThread].sort((a, b) => a[0].localeCompare(b[0]))) {
    list.sort((a, b) => a.ts - b.ts);
    const busy = new Array(slices).fill(0);
    let until = -Infinity;
    for (const e of list) {
      if (e.ts < until) continue; // nested in the one before
      until = e.ts + e.dur;
      const s = (e.ts - t0) / 1000, f = s + e.dur / 1000;
      for (let b = Math.max(0, Math.floor(s / SLICE)); b < slices && b * SLICE < f; b++) busy[b] += Math.min(f, (b + 1) * SLICE) - Math.max(s, b * SLICE);
    }
    const total = busy.reduce((a, b) => a + b, 0);
    if (total >= 20) console.log(`    ${key.padEnd(24)}${busy.map((x) => String(Math.round(x)).padStart(4)).join('')}  ${ms(total)}`);
  }
  console.log(`    ${'slice starts (ms)'.padEnd(24)}${[...Array(slices).keys()].map((b) => String(b * SLICE).padStart(4).slice(-4)).join('')}`);
  console.log(`  the other threads' work by then: ${[...work].sort((a, b) => b[1] - a[1]).slice(0, 8).map(([k, v]) => `${k} ${ms(v)}`).join(', ')}`);
  await ctx.close();
}
