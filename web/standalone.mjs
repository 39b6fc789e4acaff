// Writes rotorlab-standalone.html: the playground as one self-contained file that
// opens from file:// with no server and no network (for an LMS upload or a laptop).
// It holds the plain modules, not the served page's bundle (build.mjs): the file
// holds every page module's own text, the Wasm (gzip, base64), uPlot, the styles and
// the fair comparison's report (data/fair.json, fetched from its Blob URL),
// and a 20-line loader that turns them into Blob URLs, leaves first, pointing each
// import and each `new URL('…', import.meta.url)` at its Blob. The worker is a
// classic script (a page from file:// cannot start module workers): worker.js with
// the Wasm package's glue wrapped into a function, its exports collected.
//   import { buildStandalone } from './standalone.mjs'; await buildStandalone(distDir)
import { readFile, writeFile } from 'node:fs/promises';
import { gzipSync } from 'node:zlib';
import { dirname, join, posix } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
export const STANDALONE = 'rotorlab-standalone.html';
// bytes: 1 MB until the tuner came into the module (406 662 bytes of Wasm gzip
// then, base64 in here; 394 948 now, for a page of 1 076 948 bytes).
export const BUDGET = 1_100_000;
const ENTRY = 'src/main.js';
// The data files the page fetches, held as text.
const DATA = ['data/fair.json'];
// What `new URL(…, import.meta.url)` may name: made into Blob URLs by the loader.
const ASSETS = ['pkg/rotorlab_bg.wasm', 'src/worker.js', STANDALONE, ...DATA];

const IMPORT = /(\bfrom\s*|\bimport\s*)'(\.{1,2}\/[^']+)'/g;
const ASSET_URL = /new URL\('([^']+)', import\.meta\.url\)/g;
const mark = (key) => `\u0000${key}\u0000`; // replaced by the key's Blob URL

/** The page's module graph from ENTRY, leaves first: [[key, text with marks]]. */
async function moduleGraph(dist) {
  const out = [];
  const state = new Map(); // key → 'open' | 'done'
  const visit = async (key) => {
    if (state.get(key) === 'done') return;
    if (state.get(key) === 'open') throw new Error(`standalone: import cycle through ${key}`);
    state.set(key, 'open');
    let text = key === 'vendor/uPlot.esm.js'
      ? (await readFile(join(here, 'node_modules/uplot/dist/uPlot.iife.min.js'), 'utf8')) + '\nexport default uPlot;\n' // the minified build, 51 KB against 145
      : await readFile(join(dist, key), 'utf8');
    const deps = [];
    text = text.replace(IMPORT, (m, kw, rel) => {
      const dep = posix.normalize(posix.join(posix.dirname(key), rel));
      deps.push(dep);
      return `${kw}'${mark(dep)}'`;
    });
    text = text.replace(ASSET_URL, (m, rel) => {
      const asset = posix.normalize(posix.join(posix.dirname(key), rel));
      if (!ASSETS.includes(asset)) {
        if (key.startsWith('pkg/')) return m; // the glue's default path, unused: the page passes the module
        throw new Error(`standalone: ${key} names ${rel}, which the single file does not hold`);
      }
      return `new URL('${mark(asset)}')`;
    });
    for (const d of deps) await visit(d);
    state.set(key, 'done');
    out.push([key, text]);
  };
  await visit(ENTRY);
  return out;
}

/** worker.js and the package's glue as one classic script. */
async function classicWorker(dist) {
  let glue = await readFile(join(dist, 'pkg/rotorlab.js'), 'utf8');
  const names = [];
  glue = glue.replace(/^export (class|function|const|let) (\w+)/gm, (m, kw, name) => { names.push([name, name]); return `${kw} ${name}`; });
  glue = glue.replace(/^export \{([^}]*)\};?$/gm, (m, list) => {
    for (const item of list.split(',').map((s) => s.trim()).filter(Boolean)) {
      const [local, as = local] = item.split(/\s+as\s+/);
      names.push([as, local]);
    }
    return '';
  });
  if (/^\s*(import|export)\b/m.test(glue)) throw new Error('standalone: the Wasm glue has an import or export form this build does not handle');
  glue = glue.replace(/import\.meta\.url/g, 'self.location.href');
  const pkg = `const __rotorlab = (() => {\n${glue}\nreturn { ${names.map(([as, local]) => `${JSON.stringify(as)}: ${local}`).join(', ')} };\n})();\n`;
  let worker = await readFile(join(dist, 'src/worker.js'), 'utf8');
  worker = worker.replace(/^import (\w+), \* as (\w+) from '\.\.\/pkg\/rotorlab\.js';$/m, 'const $1 = __rotorlab.default;\nconst $2 = __rotorlab;');
  if (/^\s*(import|export)\b/m.test(worker)) throw new Error('standalone: worker.js imports more than the Wasm package');
  return pkg + worker;
}

// Inside <script type="application/json">: no `<` at all, so nothing can close it.
const jsonScript = (v) => JSON.stringify(v).replace(/</g, '\\u003c');

const LOADER = `(async () => {
  const b = JSON.parse(document.getElementById('rotorlab-bundle').textContent);
  const file = '<!doctype html>\\n' + document.documentElement.outerHTML; // this file, before the page changes it
  const url = (parts, type) => URL.createObjectURL(new Blob(parts, { type }));
  const gz = Uint8Array.from(atob(b.wasm), (c) => c.charCodeAt(0));
  const wasm = await new Response(new Blob([gz]).stream().pipeThrough(new DecompressionStream('gzip'))).arrayBuffer();
  const urls = {
    'pkg/rotorlab_bg.wasm': url([wasm], 'application/wasm'),
    'src/worker.js': url([b.worker], 'text/javascript'),
    '${STANDALONE}': url([file], 'text/html'),
  };
  for (const [key, text] of Object.entries(b.data)) urls[key] = url([text], 'application/json');
  for (const [key, text] of b.modules) urls[key] = url([text.replace(/\\u0000([^\\u0000]+)\\u0000/g, (m, k) => urls[k])], 'text/javascript');
  await import(urls[b.entry]);
})().catch((e) => {
  const box = document.getElementById('messages');
  box.hidden = false;
  box.textContent = 'The playground could not start: ' + e.message;
  dispatchEvent(new CustomEvent('rotorlab:failed', { detail: { message: e.message } }));
});`;

const CSP = "default-src 'none'; script-src 'unsafe-inline' blob: 'wasm-unsafe-eval'; style-src 'unsafe-inline'; img-src data: blob:; connect-src blob:; worker-src blob:; object-src 'none'; base-uri 'none'; form-action 'none'";

/** Writes dist/rotorlab-standalone.html from the built folder; returns its size in bytes. */
export async function buildStandalone(dist) {
  const modules = await moduleGraph(dist);
  const worker = await classicWorker(dist);
  const wasm = gzipSync(await readFile(join(dist, 'pkg/rotorlab_bg.wasm')), { level: 9 }).toString('base64');
  const css = (await readFile(join(dist, 'vendor/uPlot.min.css'), 'utf8')) + '\n' + (await readFile(join(dist, 'style.css'), 'utf8'));
  let html = await readFile(join(dist, 'index.html'), 'utf8');
  const swap = (re, to, what) => {
    if (!re.test(html)) throw new Error(`standalone: index.html has no ${what}`);
    html = html.replace(re, to);
  };
  swap(/<meta http-equiv="Content-Security-Policy" content="[^"]*">/, `<meta http-equiv="Content-Security-Policy" content="${CSP}">\n<meta name="rotorlab-state" content="">`, 'CSP');
  swap(/\n<link rel="(?:stylesheet|modulepreload)" href="[^"]*">/g, '', 'links');
  swap(/\n<script type="module"(?: async)? src="[^"]*"><\/script>/g, '', 'module scripts');
  swap(/<\/head>/, `<style>\n${css}</style>\n</head>`, '</head>');
  swap(/<footer id="site-foot" class="site-foot">[\s\S]*?<\/footer>/, '<footer id="site-foot" class="site-foot">\n  <p>This is rotorlab’s single-file page: it runs from disk, with no server and no network. Its “Offline page” button (Export and share) saves a copy with the current settings built in.</p>\n</footer>', 'footer');
  const data = {};
  for (const key of DATA) data[key] = await readFile(join(dist, key), 'utf8');
  const bundle = { entry: ENTRY, modules, worker, wasm, data };
  swap(/<\/body>/, `<script type="application/json" id="rotorlab-bundle">${jsonScript(bundle)}</script>\n<script>\n${LOADER}\n</script>\n</body>`, '</body>');
  await writeFile(join(dist, STANDALONE), html);
  const size = Buffer.byteLength(html);
  if (size > BUDGET) throw new Error(`standalone: ${STANDALONE} is ${size} bytes, over its ${BUDGET}-byte budget`);
  return size;
}
