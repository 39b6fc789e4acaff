#!/usr/bin/env node
// Assembles the static playground in web/dist/ from index.html, style.css, src/,
// the wasm-pack output in pkg/ and uPlot from node_modules, with rotorlab-embed.js
// (the <rotorlab-figure> element), examples/ and data/ (the fair comparison's shipped
// report, data/fair.json, which `rotorlab fair --format json --out web/data/fair.json`
// writes). Files are copied as they are, and every URL inside them is relative.
// The page itself loads one bundle of its modules, src/page.js (esbuild, not
// minified, with a source map onto the plain modules beside it): with its forty
// modules loaded one by one the first plot came 12-17 % later on the 2-core
// machine (docs/performance.md). The bundle leaves out, and imports as files, the
// modules that must stay separate: boot.js (the loader, started from its own
// script tag ahead of everything, one instance), sim.js, the Wasm package's glue
// and uPlot (the browser tests wrap these by URL). The <rotorlab-figure> element
// (rotorlab-embed.js) and the single-file page still use the plain modules in
// src/. Then standalone.mjs writes the single-file page, rotorlab-standalone.html.
//   node web/build.mjs [--out DIR]
import { cp, mkdir, readFile, readdir, rm, stat, writeFile } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';
import { buildStandalone, BUDGET, STANDALONE } from './standalone.mjs';

const here = dirname(fileURLToPath(import.meta.url));

// The page's entry in web/index.html (its plain modules, as served from web/ itself),
// replaced in dist by the bundle.
const MAIN_SCRIPT = '<script type="module" src="src/main.js"></script>';
const MAIN_PRELOAD = '<link rel="modulepreload" href="src/main.js">';
export const PAGE = 'page.js';
// What the bundle imports as files (relative to src/), as the modules write them.
export const BUNDLE_EXTERNAL = ['./boot.js', './sim.js', '../pkg/rotorlab.js', '../vendor/uPlot.esm.js'];

/** Writes `out`/src/page.js: main.js and every module it imports but BUNDLE_EXTERNAL, as one ES module. */
async function bundlePage(out) {
  const esbuild = await import('esbuild'); // present: build() checked node_modules/esbuild first
  const options = {
    // Paths (in the map, and the comment above each module) relative to src/, whatever the cwd.
    absWorkingDir: join(out, 'src'),
    entryPoints: ['main.js'],
    outfile: PAGE,
    bundle: true,
    format: 'esm',
    external: BUNDLE_EXTERNAL,
    charset: 'utf8',
    // The map points at the plain modules copied beside the bundle (no sources inside).
    sourcemap: 'linked',
    sourcesContent: false,
    logLevel: 'silent',
  };
  // esbuild rejects with { errors } on a failure, and resolves with { warnings } otherwise.
  const problems = await esbuild.build(options).then((r) => r.warnings, (e) => e.errors ?? [{ text: e.message }]);
  const where = (m) => (m.location ? `src/${m.location.file}:${m.location.line}: ` : '');
  if (problems.length) throw new Error(`build: bundling src/main.js: ${problems.map((m) => where(m) + m.text).join('; ')}`);
}

/** Copies everything the page needs into `out` (default web/dist); returns `out`. */
export async function build({ out = join(here, 'dist'), quiet = false } = {}) {
  const need = [
    ['pkg/rotorlab.js', 'the Wasm package is missing'],
    ['pkg/rotorlab_bg.wasm', 'the Wasm package is missing'],
    ['node_modules/uplot/dist/uPlot.esm.js', 'uPlot is missing'],
    ['node_modules/uplot/dist/uPlot.min.css', 'uPlot is missing'],
    ['node_modules/esbuild/package.json', 'esbuild (which bundles the page\'s modules) is missing'],
    ['index.html', 'web/index.html is missing'],
    ['data/fair.json', 'the fair comparison\'s report is missing'],
  ];
  for (const [rel, why] of need) {
    if (!existsSync(join(here, rel))) {
      const hint = rel.startsWith('pkg/')
        ? 'build it first, from the repository root:\n  PATH=$PWD/web/node_modules/.bin:$PATH wasm-pack build --target web --out-dir web/pkg --mode no-install --release -- --features typescript'
        : rel.startsWith('node_modules/') ? 'run `npm ci` in web/ first'
          : rel.startsWith('data/') ? 'make it from the repository root: cargo build --release --bin rotorlab && target/release/rotorlab fair --format json --out web/data/fair.json' : '';
      throw new Error(`build: ${why} (web/${rel} not found)${hint ? '; ' + hint : ''}`);
    }
  }
  out = resolve(out);
  await rm(out, { recursive: true, force: true });
  await mkdir(join(out, 'pkg'), { recursive: true });
  await mkdir(join(out, 'vendor'), { recursive: true });
  const copies = [
    ['index.html', 'index.html'],
    ['style.css', 'style.css'],
    ['rotorlab-embed.js', 'rotorlab-embed.js'],
    ['pkg/rotorlab.js', 'pkg/rotorlab.js'],
    ['pkg/rotorlab_bg.wasm', 'pkg/rotorlab_bg.wasm'],
    ['node_modules/uplot/dist/uPlot.esm.js', 'vendor/uPlot.esm.js'],
    ['node_modules/uplot/dist/uPlot.min.css', 'vendor/uPlot.min.css'],
  ];
  for (const [from, to] of copies) await cp(join(here, from), join(out, to));
  await mkdir(join(out, 'src'), { recursive: true });
  const modules = (await readdir(join(here, 'src'))).filter((f) => f.endsWith('.js')).sort();
  for (const f of modules) await cp(join(here, 'src', f), join(out, 'src', f));
  await bundlePage(out);
  const html = await readFile(join(out, 'index.html'), 'utf8');
  for (const tag of [MAIN_SCRIPT, MAIN_PRELOAD]) if (!html.includes(tag)) throw new Error(`build: web/index.html has no ${tag}`);
  await writeFile(join(out, 'index.html'), html
    .replace(MAIN_SCRIPT, `<script type="module" src="src/${PAGE}"></script>`)
    // The bundle and the modules it imports from src/ (index.html preloads the glue
    // and uPlot itself; boot.js has its own script tag).
    .replace(MAIN_PRELOAD, [`./${PAGE}`, ...BUNDLE_EXTERNAL.filter((f) => f.startsWith('./') && f !== './boot.js')]
      .map((f) => `<link rel="modulepreload" href="src/${f.slice(2)}">`).join('\n')));
  await cp(join(here, 'examples'), join(out, 'examples'), { recursive: true });
  await cp(join(here, 'data'), join(out, 'data'), { recursive: true });
  const single = await buildStandalone(out);
  if (!quiet) {
    let total = 0;
    for (const [, to] of copies) total += (await stat(join(out, to))).size;
    console.log(`build: wrote ${out} (${(total / 1024).toFixed(0)} KiB plus src/, examples/ and data/); ${STANDALONE}: ${single} bytes (budget ${BUDGET})`);
  }
  return out;
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const i = process.argv.indexOf('--out');
  build(i > 0 ? { out: process.argv[i + 1] } : {}).catch((e) => {
    console.error(e.message);
    process.exit(1);
  });
}
