#!/usr/bin/env node
// Assembles the npm package from wasm-bindgen's nodejs and web outputs (scripts/package.sh
// makes them) and web/ (the element) into OUT/rotorlab and packs it to
// OUT/rotorlab-VERSION.tgz. The package is laid out as the playground's built folder
// (pkg/, src/, vendor/, style.css, rotorlab-embed.js), so the element's files name
// each other as they do there, and one .wasm serves every entry:
//   pkg/rotorlab_bg.wasm        the one module (wasm-opt with Cargo.toml's wasm-pack flags)
//   pkg/rotorlab.cjs, .d.cts    "." for Node's require (wasm-bindgen --target nodejs)
//   rotorlab.mjs, .d.mts        "." for Node's import: the CommonJS build re-exported, so
//                               require and import share one instance and one Wasm memory
//   index.js, index.d.ts        "." for bundlers and pages: the web build, initialised at
//                               import (top-level await) from new URL(…, import.meta.url)
//   pkg/rotorlab.js, .d.ts      "./web": the web build with its explicit init()
//   rotorlab-embed.js, .d.ts    "./embed": the <rotorlab-figure> element, and configure()
//   src/*.js                    the element's modules and its worker (only those it imports)
//   vendor/, style.css          uPlot (MIT, its licence beside it) and the element's styles
// No runtime dependencies.
//   node scripts/package.mjs --bindgen DIR --out DIR
import { execFileSync } from 'node:child_process';
import { cpSync, existsSync, mkdirSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join, posix, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const root = resolve(dirname(fileURLToPath(import.meta.url)), '..');
const arg = (name) => {
  const i = process.argv.indexOf(name);
  if (i < 0 || !process.argv[i + 1]) throw new Error(`package.mjs: ${name} DIR is required`);
  return resolve(process.argv[i + 1]);
};
const gen = arg('--bindgen');
const outRoot = arg('--out');
const out = join(outRoot, 'rotorlab');

const meta = JSON.parse(execFileSync('cargo', ['metadata', '--no-deps', '--format-version', '1', '--offline'], { cwd: root, encoding: 'utf8' }));
const crate = meta.packages.find((p) => p.name === 'rotorlab');
const optFlags = crate.metadata?.['wasm-pack']?.profile?.release?.['wasm-opt'];
if (!/^https:\/\/[^\s]+[^/\s]$/.test(crate.repository ?? '')) throw new Error(`package.mjs: Cargo.toml's repository is ${JSON.stringify(crate.repository ?? null)}: the package.json needs an https URL (no trailing /)`);
if (!Array.isArray(optFlags)) throw new Error('package.mjs: Cargo.toml has no [package.metadata.wasm-pack.profile.release] wasm-opt flags');

rmSync(out, { recursive: true, force: true });
mkdirSync(join(out, 'pkg'), { recursive: true });
const copy = (from, to) => cpSync(from, join(out, to), { recursive: true });

// The module, optimised once.
execFileSync('wasm-opt', [join(gen, 'web/rotorlab_bg.wasm'), '-o', join(out, 'pkg/rotorlab_bg.wasm'), ...optFlags], { stdio: 'inherit' });

// "." for require: wasm-bindgen's nodejs glue, unchanged (it reads rotorlab_bg.wasm beside it).
copy(join(gen, 'nodejs/rotorlab.js'), 'pkg/rotorlab.cjs');
copy(join(gen, 'nodejs/rotorlab.d.ts'), 'pkg/rotorlab.d.cts');

// "." for import under Node: the same CommonJS module, its exports named one by one.
const names = Object.keys(createRequire(import.meta.url)(join(out, 'pkg/rotorlab.cjs'))).sort();
if (!names.includes('simulate')) throw new Error(`package.mjs: the nodejs build exports no simulate (${names.join(', ')})`);
writeFileSync(join(out, 'rotorlab.mjs'), [
  "// rotorlab for Node's `import`: the CommonJS build re-exported, so that `require` and",
  '// `import` in one process share one instance and one Wasm memory. Loaded at import.',
  "import rl from './pkg/rotorlab.cjs';",
  '',
  `export const { ${names.join(', ')} } = rl;`,
  '',
].join('\n'));
writeFileSync(join(out, 'rotorlab.d.mts'), "export * from './pkg/rotorlab.cjs';\n");

// "./web": wasm-bindgen's web glue, unchanged (its init() defaults to rotorlab_bg.wasm beside it).
copy(join(gen, 'web/rotorlab.js'), 'pkg/rotorlab.js');
copy(join(gen, 'web/rotorlab.d.ts'), 'pkg/rotorlab.d.ts');

// "." for bundlers and pages: the web glue, initialised at import. The literal
// new URL(…, import.meta.url) is what Vite and webpack follow to emit the module.
writeFileSync(join(out, 'index.js'), [
  '// rotorlab for bundlers and pages: the web build, initialised here, so that an import',
  '// gives a ready module (no init() to call). The Wasm is fetched from pkg/ beside this',
  '// file; a bundler that follows new URL(…, import.meta.url) emits it with the bundle.',
  "// Compiled as the element's loader compiles it (src/wasm.js), so that a page that also",
  "// uses 'rotorlab/embed' fetches and compiles it once.",
  "import init from './pkg/rotorlab.js';",
  "import { compileWasm } from './src/wasm.js';",
  '',
  "await init({ module_or_path: await compileWasm(new URL('./pkg/rotorlab_bg.wasm', import.meta.url)) });",
  '',
  "export * from './pkg/rotorlab.js';",
  '',
].join('\n'));
writeFileSync(join(out, 'index.d.ts'), "export * from './pkg/rotorlab.js';\n");

// "./embed": web/rotorlab-embed.js and the modules it imports, unchanged, as in the
// built folder. Every relative import and every new URL(…, import.meta.url) of them
// must name a file the package holds.
const web = join(root, 'web');
const vendor = { 'vendor/uPlot.esm.js': join(web, 'node_modules/uplot/dist/uPlot.esm.js') };
const provided = new Set(['pkg/rotorlab.js', ...Object.keys(vendor)]);
const IMPORT = /(?:\bfrom\s*|\bimport\s*\(?\s*)'(\.{1,2}\/[^']+)'/g;
const ASSET = /new URL\('([^']+)', import\.meta\.url\)/g;
const element = new Set();
const assets = new Set();
const visit = (key) => {
  if (element.has(key) || provided.has(key)) return;
  if (!/^(rotorlab-embed\.js|src\/\w+\.js)$/.test(key) || !existsSync(join(web, key))) throw new Error(`package.mjs: the element imports ${key}, which the package does not hold`);
  element.add(key);
  const text = readFileSync(join(web, key), 'utf8');
  const near = (rel) => posix.normalize(posix.join(posix.dirname(key), rel));
  for (const m of text.matchAll(ASSET)) assets.add(near(m[1]));
  for (const m of text.matchAll(IMPORT)) visit(near(m[1]));
};
visit('rotorlab-embed.js');
visit('src/worker.js'); // the worker: a module graph of its own
for (const key of element) copy(join(web, key), key);
for (const [key, from] of Object.entries(vendor)) copy(from, key);
copy(join(web, 'node_modules/uplot/dist/uPlot.min.css'), 'vendor/uPlot.min.css');
copy(join(web, 'node_modules/uplot/LICENSE'), 'vendor/uPlot.LICENSE');
copy(join(web, 'style.css'), 'style.css');
copy(join(web, 'rotorlab-embed.d.ts'), 'rotorlab-embed.d.ts');
if (!element.has('src/wasm.js')) throw new Error('package.mjs: index.js imports src/wasm.js, which the element no longer brings');
for (const a of assets) if (!existsSync(join(out, a))) throw new Error(`package.mjs: the element names ${a} (new URL), which the package does not hold`);

copy(join(root, 'LICENSE-MIT'), 'LICENSE-MIT');
copy(join(root, 'LICENSE-APACHE'), 'LICENSE-APACHE');
copy(join(root, 'scripts/package-readme.md'), 'README.md');

const files = [
  'pkg/rotorlab_bg.wasm', 'pkg/rotorlab.cjs', 'pkg/rotorlab.d.cts', 'pkg/rotorlab.js', 'pkg/rotorlab.d.ts',
  'rotorlab.mjs', 'rotorlab.d.mts', 'index.js', 'index.d.ts', 'rotorlab-embed.d.ts', ...[...element].sort(),
  'vendor/uPlot.esm.js', 'vendor/uPlot.min.css', 'vendor/uPlot.LICENSE', 'style.css',
  'LICENSE-MIT', 'LICENSE-APACHE', 'README.md',
];
const pkg = {
  name: 'rotorlab',
  version: crate.version,
  description: crate.description,
  license: crate.license,
  repository: { type: 'git', url: `git+${crate.repository}.git` },
  homepage: crate.repository,
  keywords: crate.keywords,
  type: 'module',
  main: './pkg/rotorlab.cjs',
  types: './pkg/rotorlab.d.cts',
  exports: {
    '.': {
      node: {
        import: { types: './rotorlab.d.mts', default: './rotorlab.mjs' },
        require: { types: './pkg/rotorlab.d.cts', default: './pkg/rotorlab.cjs' },
      },
      import: { types: './index.d.ts', default: './index.js' },
      require: { types: './pkg/rotorlab.d.cts', default: './pkg/rotorlab.cjs' },
    },
    './web': { types: './pkg/rotorlab.d.ts', default: './pkg/rotorlab.js' },
    './embed': { types: './rotorlab-embed.d.ts', default: './rotorlab-embed.js' },
    './rotorlab_bg.wasm': './pkg/rotorlab_bg.wasm',
    './package.json': './package.json',
  },
  files,
  // index.js initialises the module at import, rotorlab-embed.js registers the element
  // and src/worker.js is a worker's entry: a bundler must never drop them.
  sideEffects: ['./index.js', './rotorlab-embed.js', './src/worker.js'],
  engines: { node: '>=20' },
};
writeFileSync(join(out, 'package.json'), JSON.stringify(pkg, null, 2) + '\n');

const packed = JSON.parse(execFileSync('npm', ['pack', '--json', '--pack-destination', outRoot, out], { cwd: outRoot, encoding: 'utf8' }))[0];
const tgz = join(outRoot, packed.filename);
const size = statSync(tgz).size;
console.log(`package: ${tgz}: ${size} bytes, ${packed.entryCount} files (${packed.unpackedSize} bytes unpacked; budget 1000000 packed)`);
if (size > 1000000) throw new Error(`package: the tarball is ${size} bytes, over its 1 MB budget`);
if (packed.entryCount !== files.length + 1) throw new Error(`package: packed ${packed.entryCount} files, expected ${files.length + 1}: ${packed.files.map((f) => f.path).join(', ')}`);
