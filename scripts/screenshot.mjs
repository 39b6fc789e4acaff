#!/usr/bin/env node
// Takes the README's screenshot from the real page: serves web/dist (build it
// first with `bash scripts/build-web.sh`), opens it in headless Chromium
// (Debian's /usr/bin/chromium, through playwright-core from web/node_modules),
// waits for the page's own `rotorlab:drawn` event, and writes a PNG.
//
//   node scripts/screenshot.mjs [--out docs/img/playground.png] [--query '?preset=B&ctl=pd,proposed']
//                               [--width 1280] [--height 900] [--url http://127.0.0.1:8000/]
//
// With --url it photographs a page that is already served instead of starting
// its own server on a free port.
import { existsSync, mkdirSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { parseArgs } from 'node:util';

const repo = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const web = join(repo, 'web');
const { startServer } = await import(join(web, 'serve.mjs'));

const { values: opt } = parseArgs({
  options: {
    out: { type: 'string', default: join(repo, 'docs', 'img', 'playground.png') },
    query: { type: 'string', default: '?preset=B&ctl=pd,proposed' },
    width: { type: 'string', default: '1280' },
    height: { type: 'string', default: '900' },
    url: { type: 'string' },
  },
});
const size = { width: Number(opt.width), height: Number(opt.height) };
for (const [k, v] of Object.entries(size)) {
  if (!Number.isInteger(v) || v < 200 || v > 4000) throw new Error(`--${k} = ${v}: must be an integer from 200 to 4000`);
}
if (!opt.url && !existsSync(join(web, 'dist', 'index.html'))) {
  throw new Error('web/dist/index.html is missing: run `bash scripts/build-web.sh` first');
}


const server = opt.url ? null : await startServer({ port: 0 });
const base = opt.url ?? server.url;
// The browser tests' Chromium and flags.
const { launchChromium } = await import(join(web, 'tests', 'chromium.mjs'));
const browser = await launchChromium();
try {
  const page = await browser.newPage({ viewport: size, deviceScaleFactor: 1, reducedMotion: 'reduce' });
  const problems = [];
  page.on('pageerror', (e) => problems.push(String(e)));
  // Count the page's own events; the shipped page carries no test hooks.
  await page.addInitScript(() => {
    window.__shot = { drawn: 0, failed: null };
    window.addEventListener('rotorlab:drawn', () => { window.__shot.drawn += 1; });
    window.addEventListener('rotorlab:failed', (e) => { window.__shot.failed = e.detail?.message ?? 'failed'; });
  });
  await page.goto(new URL(opt.query, base).href);
  await page.waitForFunction(() => window.__shot.drawn > 0 || window.__shot.failed, null, { timeout: 60000 });
  const failed = await page.evaluate(() => window.__shot.failed);
  if (failed) throw new Error(`the page could not start: ${failed}`);
  if (problems.length) throw new Error(`the page reported errors:\n${problems.join('\n')}`);
  // Let the charts' last frame and the fonts settle.
  await page.evaluate(() => document.fonts.ready);
  await page.waitForTimeout(500);
  mkdirSync(dirname(opt.out), { recursive: true });
  await page.screenshot({ path: opt.out });
  console.log(`${opt.out}: ${size.width}×${size.height} of ${new URL(opt.query, base).href}`);
} finally {
  await browser.close();
  await server?.close();
}
