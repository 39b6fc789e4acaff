// What the browser tests share: web/dist built and served on 127.0.0.1 (an ephemeral
// port), headless Debian Chromium through playwright-core, a fresh page per test that
// collects its console errors, page errors and requests and carries inject.mjs's
// instruments, and the native CLI to compare against (built when missing, see
// tests/node/cli.mjs).
//   import { useBrowser, openPage } from './harness.mjs';
//   const env = useBrowser();                     // before/after hooks of the file
//   const { page, problems, requests, close } = await openPage(env.browser, env.server.url);
import { before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdirSync } from 'node:fs';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { build } from '../build.mjs';
import { startServer } from '../serve.mjs';
import { launchChromium } from './chromium.mjs';
import { instrument } from './inject.mjs';
import { cli } from '../../tests/node/cli.mjs';
export { cli };

export const web = join(dirname(fileURLToPath(import.meta.url)), '..');
export const repo = join(web, '..');

/**
 * The text of `locator` as a reader sees it: scrolled into view first, two frames
 * later (figures and panels off screen are not rendered, content-visibility: auto,
 * so their innerText is empty until they come near the viewport).
 */
export async function shownText(locator) {
  await locator.scrollIntoViewIfNeeded();
  await locator.page().evaluate(() => new Promise((ok) => requestAnimationFrame(() => requestAnimationFrame(ok))));
  return locator.innerText();
}

// Debian's Chromium, and the flags that keep it headless, offline and quiet.
export { CHROMIUM, CHROMIUM_ARGS } from './chromium.mjs';

/** The folder for screenshots: $envVar when set, else test-artifacts/ (made if missing). */
export function shotsDir(envVar) {
  const dir = (envVar && process.env[envVar]) || join(repo, 'test-artifacts');
  mkdirSync(dir, { recursive: true });
  return dir;
}

/**
 * Registers the file's before and after hooks: builds web/dist, serves it (and each
 * folder of `extra` on a port of its own: another origin), launches Chromium; closes
 * them all after the file's tests. Returns the object they fill in:
 * { server, extra: { name: server }, browser }.
 * @param {{ extra?: Record<string, string> }} [opts] extra: name → folder to serve
 */
export function useBrowser({ extra = {} } = {}) {
  const env = { server: null, extra: {}, browser: null };
  before(async () => {
    await build({ quiet: true });
    env.server = await startServer({ root: join(web, 'dist'), port: 0 });
    for (const [name, root] of Object.entries(extra)) env.extra[name] = await startServer({ root, port: 0 });
    env.browser = await launchChromium();
  });
  after(async () => {
    await env.browser?.close();
    await env.server?.close();
    for (const s of Object.values(env.extra)) await s.close();
  });
  return env;
}

/**
 * A page in a fresh context, on `url`. Collects `problems` (console errors, page
 * errors) and `requests` (every URL the context asked for, from the start); adds the
 * `init` scripts, then inject.mjs's instruments (`wrap`, `timeoutMs`: see there).
 * With `clock`, the context's clock is Playwright's (it runs as time does, until the
 * test moves it: context.clock.fastForward). With `drawn`, waits for the first draw
 * (or a failure, which fails the test).
 * @returns {Promise<{ page: import('playwright-core').Page, context: import('playwright-core').BrowserContext, problems: string[], requests: string[], close: () => Promise<void> }>}
 */
export async function openPage(browser, url, { width = 1366, height = 768, wrap = true, timeoutMs = null, reducedMotion, bypassCSP = false, init = [], drawn = false, drawnTimeout = 15000, clock = false } = {}) {
  const context = await browser.newContext({ viewport: { width, height }, acceptDownloads: true, bypassCSP, ...(reducedMotion && { reducedMotion }) });
  if (clock) await context.clock.install();
  const page = await context.newPage();
  const problems = [];
  const requests = [];
  page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
  page.on('pageerror', (e) => problems.push(`pageerror: ${e.message}`));
  context.on('request', (r) => requests.push(r.url()));
  for (const script of init) await page.addInitScript(script);
  await instrument(page, { wrap, timeoutMs });
  await page.goto(url);
  if (drawn) {
    await page.waitForFunction(() => window.__test.drawn.length || window.__test.failed, null, { timeout: drawnTimeout });
    assert.equal(await page.evaluate(() => window.__test.failed), null);
  }
  return { page, context, problems, requests, close: () => context.close() };
}

/**
 * In the page (an `init` script, or page.evaluate): holds the page's idle callbacks, so
 * that what is off screen waits for sure, until `window.__idle.release()` runs them.
 */
export function holdIdle() {
  const real = window.requestIdleCallback;
  const held = [];
  window.requestIdleCallback = (fn, opts) => held.push([fn, opts]);
  window.__idle = { held, release() { window.requestIdleCallback = real; for (const [fn, opts] of held.splice(0)) real(fn, opts); } };
}

/** `rotorlab run ARGS --format json --columns none`, parsed. */
export function cliRun(args) {
  return JSON.parse(cli(['run', ...args, '--format', 'json', '--columns', 'none']));
}

/** The CLI's IAE of a catalogued run with `--set` entries, each number's digits exactly as it prints them. */
export function cliIae(scenario, controller, sets = []) {
  const out = cli(['run', '--scenario', scenario, '--controller', controller, '--format', 'json', '--columns', 'none', ...sets.flatMap((s) => ['--set', s])]);
  const block = out.match(/"iae":\s*\{([^}]*)\}/)[1];
  return Object.fromEntries([...block.matchAll(/"(\w+)":\s*([-0-9.eE+]+)/g)].map(([, k, v]) => [k, v]));
}
