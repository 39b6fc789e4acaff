#!/usr/bin/env node
// Assembles the npm package from wasm-bindgen's nodejs and web outputs (scripts/package.sh
// makes them) into OUT/rotorlab and packs it to OUT/rotorlab-VERSION.tgz. The layout:
//   rotorlab_bg.wasm            the one module (wasm-opt with Cargo.toml's wasm-pack flags)
//   rotorlab.cjs, .d.cts        "." for Node's require (wasm-bindgen --target nodejs)
//   rotorlab.mjs, .d.mts        "." for Node's import: the CommonJS build re-exported, so
//                               require and import share one instance and one Wasm memory
//   index.js, index.d.ts        "." for bundlers and pages: the web build, initialised at
//                               import (top-level await) from new URL(…, import.meta.url)
//   web.js, web.d.ts            "./web": the web build with its explicit init()
// No runtime dependencies.
//   node scripts/package.mjs --bindgen DIR --out DIR
import { execFileSync } from 'node:child_process';
import { cpSync, mkdirSync, rmSync, statSync, writeFileSync } from 'node:fs';
import { createRequire } from 'node:module';
import { dirname, join, resolve } from 'node:path';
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
if (!Array.isArray(optFlags)) throw new Error('package.mjs: Cargo.toml has no [package.metadata.wasm-pack.profile.release] wasm-opt flags');

rmSync(out, { recursive: true, force: true });
mkdirSync(out, { recursive: true });
const copy = (from, to) => cpSync(from, join(out, to));

// The module, optimised once.
execFileSync('wasm-opt', [join(gen, 'web/rotorlab_bg.wasm'), '-o', join(out, 'rotorlab_bg.wasm'), ...optFlags], { stdio: 'inherit' });

// "." for require: wasm-bindgen's nodejs glue, unchanged (it reads rotorlab_bg.wasm beside it).
copy(join(gen, 'nodejs/rotorlab.js'), 'rotorlab.cjs');
copy(join(gen, 'nodejs/rotorlab.d.ts'), 'rotorlab.d.cts');

// "." for import under Node: the same CommonJS module, its exports named one by one.
const names = Object.keys(createRequire(import.meta.url)(join(out, 'rotorlab.cjs'))).sort();
if (!names.includes('simulate')) throw new Error(`package.mjs: the nodejs build exports no simulate (${names.join(', ')})`);
writeFileSync(join(out, 'rotorlab.mjs'), [
  "// rotorlab for Node's `import`: the CommonJS build re-exported, so that `require` and",
  '// `import` in one process share one instance and one Wasm memory. Loaded at import.',
  "import rl from './rotorlab.cjs';",
  '',
  `export const { ${names.join(', ')} } = rl;`,
  '',
].join('\n'));
writeFileSync(join(out, 'rotorlab.d.mts'), "export * from './rotorlab.cjs';\n");

// "./web": wasm-bindgen's web glue, unchanged (its init() defaults to rotorlab_bg.wasm beside it).
copy(join(gen, 'web/rotorlab.js'), 'web.js');
copy(join(gen, 'web/rotorlab.d.ts'), 'web.d.ts');

// "." for bundlers and pages: the web glue, initialised at import. The literal
// new URL(…, import.meta.url) is what Vite and webpack follow to emit the module.
writeFileSync(join(out, 'index.js'), [
  '// rotorlab for bundlers and pages: the web build, initialised here, so that an import',
  "// gives a ready module (no init() to call). The Wasm is fetched from beside this file;",
  '// a bundler that follows new URL(…, import.meta.url) emits it with the bundle.',
  "import init from './web.js';",
  '',
  "await init({ module_or_path: new URL('./rotorlab_bg.wasm', import.meta.url) });",
  '',
  "export * from './web.js';",
  '',
].join('\n'));
writeFileSync(join(out, 'index.d.ts'), "export * from './web.js';\n");

copy(join(root, 'LICENSE-MIT'), 'LICENSE-MIT');
copy(join(root, 'LICENSE-APACHE'), 'LICENSE-APACHE');
copy(join(root, 'scripts/package-readme.md'), 'README.md');

const files = ['rotorlab_bg.wasm', 'rotorlab.cjs', 'rotorlab.d.cts', 'rotorlab.mjs', 'rotorlab.d.mts', 'index.js', 'index.d.ts', 'web.js', 'web.d.ts', 'LICENSE-MIT', 'LICENSE-APACHE', 'README.md'];
const pkg = {
  name: 'rotorlab',
  version: crate.version,
  description: crate.description,
  license: crate.license,
  ...(crate.repository ? { repository: { type: 'git', url: crate.repository } } : {}),
  keywords: crate.keywords,
  type: 'module',
  main: './rotorlab.cjs',
  types: './rotorlab.d.cts',
  exports: {
    '.': {
      node: {
        import: { types: './rotorlab.d.mts', default: './rotorlab.mjs' },
        require: { types: './rotorlab.d.cts', default: './rotorlab.cjs' },
      },
      import: { types: './index.d.ts', default: './index.js' },
      require: { types: './rotorlab.d.cts', default: './rotorlab.cjs' },
    },
    './web': { types: './web.d.ts', default: './web.js' },
    './rotorlab_bg.wasm': './rotorlab_bg.wasm',
    './package.json': './package.json',
  },
  files,
  // index.js initialises the module at import: a bundler must never drop it.
  sideEffects: ['./index.js'],
  engines: { node: '>=20' },
};
if (!crate.repository) console.warn('package: Cargo.toml has no `repository`, so package.json has none');
writeFileSync(join(out, 'package.json'), JSON.stringify(pkg, null, 2) + '\n');

const packed = JSON.parse(execFileSync('npm', ['pack', '--json', '--pack-destination', outRoot, out], { cwd: outRoot, encoding: 'utf8' }))[0];
const tgz = join(outRoot, packed.filename);
const size = statSync(tgz).size;
console.log(`package: ${tgz}: ${size} bytes, ${packed.entryCount} files (${packed.unpackedSize} bytes unpacked; budget 1000000 packed)`);
if (size > 1000000) throw new Error(`package: the tarball is ${size} bytes, over its 1 MB budget`);
if (packed.entryCount !== files.length + 1) throw new Error(`package: packed ${packed.entryCount} files, expected ${files.length + 1}: ${packed.files.map((f) => f.path).join(', ')}`);
