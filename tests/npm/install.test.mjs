// The npm package as a user installs it: scripts/package.sh's tarball installed with
// no network into a fresh project (a copy of examples/node-tests), then, there,
// `require('rotorlab')` and `import … from 'rotorlab'` each run scenario B and get the
// CLI's digest, typed code compiles under `tsc --strict` with moduleResolution node16
// and bundler (and misuse does not compile), the example tests pass with `node --test` and
// with vitest, and a page that imports 'rotorlab' and 'rotorlab/embed', bundled by esbuild
// and built by Vite, gets the same digest in Chromium and draws a <rotorlab-figure> that
// fires `rotorlab-run`.
import { after, before, test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { createRequire } from 'node:module';
import { cli, root } from '../node/cli.mjs';
import { startServer } from '../../web/serve.mjs';
import { CHROMIUM, CHROMIUM_ARGS } from '../../web/tests/harness.mjs';

const fromWeb = createRequire(path.join(root, 'web/package.json'));

const version = fs.readFileSync(path.join(root, 'Cargo.toml'), 'utf8').match(/^version = "([^"]+)"/m)[1];
const tgz = path.join(root, 'target/npm', `rotorlab-${version}.tgz`);
const tsc = path.join(root, 'web/node_modules/typescript/bin/tsc');
let project;

/** The native CLI's run digest of scenario B with the proposed controller (run once). */
let digest = null;
const cliDigest = () => (digest ??= JSON.parse(cli(['run', '--scenario', 'B', '--controller', 'proposed', '--format', 'json', '--columns', 'none'])).digest);

/** Runs `node args…` in the project; its standard output. */
const node = (...args) => execFileSync(process.execPath, args, { cwd: project, encoding: 'utf8' });

before(() => {
  assert.ok(fs.existsSync(tgz), `${tgz} is missing: run bash scripts/package.sh first`);
  project = fs.mkdtempSync(path.join(os.tmpdir(), 'rotorlab-user-'));
  fs.cpSync(path.join(root, 'examples/node-tests'), project, { recursive: true });
  execFileSync('npm', ['install', tgz, '--offline', '--no-audit', '--no-fund'], { cwd: project, stdio: ['ignore', 'ignore', 'inherit'] });
});
after(() => project && fs.rmSync(project, { recursive: true, force: true }));

test('the installed package has no dependencies and only its own files', () => {
  const lock = JSON.parse(fs.readFileSync(path.join(project, 'package-lock.json'), 'utf8'));
  assert.deepEqual(Object.keys(lock.packages).filter((p) => p).sort(), ['node_modules/rotorlab']);
  assert.ok(fs.statSync(tgz).size <= 1000000, `the tarball is ${fs.statSync(tgz).size} bytes (at most 1 MB)`);
});

test("the installed package.json: its entries, what a bundler must keep, and Cargo.toml's version, licence and repository", () => {
  const pj = JSON.parse(fs.readFileSync(path.join(project, 'node_modules/rotorlab/package.json'), 'utf8'));
  const toml = fs.readFileSync(path.join(root, 'Cargo.toml'), 'utf8');
  const field = (k) => toml.match(new RegExp(`^${k} = "([^"]+)"`, 'm'))[1];
  assert.deepEqual(Object.keys(pj.exports), ['.', './web', './embed', './rotorlab_bg.wasm', './package.json']);
  assert.deepEqual(pj.sideEffects, ['./index.js', './rotorlab-embed.js', './src/worker.js']);
  assert.deepEqual(pj.dependencies ?? {}, {});
  assert.equal(pj.version, field('version'));
  assert.equal(pj.license, field('license'));
  assert.deepEqual(pj.repository, { type: 'git', url: `git+${field('repository')}.git` });
  assert.equal(pj.homepage, field('repository'));
  // Every file the exports name (their values, at any depth) is in the package.
  const targets = (v) => (typeof v === 'string' ? [v] : Object.values(v).flatMap(targets));
  const files = [...new Set(targets(pj.exports))];
  assert.ok(files.length >= 10, files.join(' '));
  for (const f of files) assert.ok(fs.existsSync(path.join(project, 'node_modules/rotorlab', f)), `exports name ${f}, which is not in the package`);
});

test("require('rotorlab') runs scenario B with the CLI's digest", () => {
  const out = node('-e', "const rl = require('rotorlab'); const r = rl.simulate(rl.defaultConfig('B', 'proposed')); console.log(require.resolve('rotorlab'), r.digest()); r.free();");
  const [file, digest] = out.trim().split(' ');
  assert.equal(path.relative(path.join(project, 'node_modules/rotorlab'), file), path.join('pkg', 'rotorlab.cjs'));
  assert.equal(digest, cliDigest());
});

test("import from 'rotorlab' runs scenario B with the CLI's digest, on the same instance as require", () => {
  const out = node('--input-type=module', '-e', [
    "import { simulate, defaultConfig } from 'rotorlab';",
    "import { createRequire } from 'node:module';",
    "const r = simulate(defaultConfig('B', 'proposed'));",
    "console.log(r.digest(), createRequire(import.meta.url)('rotorlab').simulate === simulate);",
    'r.free();',
  ].join('\n'));
  assert.equal(out.trim(), `${cliDigest()} true`);
});

test("'rotorlab/web' needs its init(); Node gets it as an ES module", () => {
  const out = node('--input-type=module', '-e', [
    "import init, * as rl from 'rotorlab/web';",
    "import { readFile } from 'node:fs/promises';",
    "import { createRequire } from 'node:module';",
    "let before = ''; try { rl.version(); } catch (e) { before = 'uninitialised'; }",
    "const wasm = await readFile(createRequire(import.meta.url).resolve('rotorlab/rotorlab_bg.wasm'));",
    'await init({ module_or_path: wasm });',
    "const r = rl.simulate(rl.defaultConfig('B', 'proposed'));",
    'console.log(before, r.digest());',
  ].join('\n'));
  assert.equal(out.trim(), `uninitialised ${cliDigest()}`);
});

/** tsc --strict in the project (the package's .d.ts files checked too; only TypeScript's own libs skipped); { status, out }. */
function tsc_(args) {
  const r = spawnSync(process.execPath, [tsc, '--strict', '--noUncheckedIndexedAccess', '--skipDefaultLibCheck', '--target', 'es2022', '--lib', 'esnext,dom', ...args], { cwd: project, encoding: 'utf8' });
  return { status: r.status, out: r.stdout + r.stderr };
}

const TYPED = [
  "const cfg: rl.SimConfig = rl.defaultConfig('B', 'proposed');",
  'const run: rl.Run = rl.simulate(cfg);',
  'const m: rl.Metrics = run.metrics;',
  'const d: rl.DivergenceInfo | null = run.diverged;',
  "const u1: Float64Array = run.column('u1');",
  'console.log(run.digest(), m.iae.z > 0, d, u1.length);',
  'run.free();',
  // The types are real, not any: misuse is a compile error (else the directive is unused, an error too).
  'export function misuse() {',
  '  // @ts-expect-error a duration is a number',
  "  rl.simulate({ duration: 'long' });",
  "  // @ts-expect-error 'mpc' is no controller kind",
  "  cfg.controller.kind = 'mpc';",
  '}',
].join('\n');

test('typed code compiles under tsc --strict with moduleResolution node16 (ESM and CommonJS), misuse does not, and it runs', () => {
  fs.writeFileSync(path.join(project, 'typed.mts'), `import * as rl from 'rotorlab';\n${TYPED}\n`);
  fs.writeFileSync(path.join(project, 'typed.cts'), `import rl = require('rotorlab');\n${TYPED}\n`);
  const r = tsc_(['--module', 'node16', '--moduleResolution', 'node16', 'typed.mts', 'typed.cts']);
  assert.equal(r.status, 0, r.out);
  const want = `${cliDigest()} true null 3000`;
  assert.equal(node('typed.mjs').trim(), want);
  assert.equal(node('typed.cjs').trim(), want);
});

const EMBED = [
  "import { configure, type RotorlabFigure, type RunEventDetail } from 'rotorlab/embed';",
  "configure({ base: '/rotorlab/' });",
  "const fig: RotorlabFigure | null = document.querySelector('rotorlab-figure');",
  "document.addEventListener('rotorlab-run', (e) => { const d: RunEventDetail = e.detail; console.log(d.metrics.iae.z, d.runs.length, d.group, d.config.dt); });",
  "fig?.set('dt', 0.001).then((d) => console.log(d.digest, d.diverged?.t));",
  'console.log(fig?.config?.duration);',
  'export function misuse() {',
  '  // @ts-expect-error base is a URL or a string',
  '  configure({ base: 1 });',
  "  // @ts-expect-error 'bse' is no option",
  "  configure({ bse: '/' });",
  "  // @ts-expect-error a run's metrics have no 'iea'",
  "  fig?.addEventListener('rotorlab-run', (e) => e.detail.metrics.iea);",
  '}',
].join('\n');

test("typed code compiles under tsc --strict with moduleResolution bundler, for 'rotorlab', 'rotorlab/web' and 'rotorlab/embed', misuse does not", () => {
  fs.writeFileSync(path.join(project, 'bundled.ts'), `import * as rl from 'rotorlab';\n${TYPED}\n`);
  fs.writeFileSync(path.join(project, 'page.ts'), "import init, * as rl from 'rotorlab/web';\nawait init();\nconst s: rl.Stability | null = null;\nconsole.log(rl.version(), s);\nexport {};\n");
  fs.writeFileSync(path.join(project, 'embed.ts'), `${EMBED}\n`);
  const r = tsc_(['--module', 'esnext', '--moduleResolution', 'bundler', '--noEmit', 'bundled.ts', 'page.ts', 'embed.ts']);
  assert.equal(r.status, 0, r.out);
});

test("'rotorlab/embed' type-checks under moduleResolution node16 too", () => {
  fs.writeFileSync(path.join(project, 'embed.mts'), `${EMBED}\n`);
  const r = tsc_(['--module', 'node16', '--moduleResolution', 'node16', '--noEmit', 'embed.mts']);
  assert.equal(r.status, 0, r.out);
});

/** The example tests' names, from their sources (every call of test()). */
const exampleTests = () => fs.readdirSync(path.join(root, 'examples/node-tests')).filter((f) => f.endsWith('.test.mjs')).sort()
  .flatMap((f) => [...fs.readFileSync(path.join(root, 'examples/node-tests', f), 'utf8').matchAll(/^test\((['"])(.+?)\1,/gm)].map((m) => m[2].replace(/\\'/g, "'")));

/** Runs the examples in the project with `node --test` (without this runner's context, so the child reports as a top-level run does); { status, out }. */
function nodeTest(env = {}) {
  const e = { ...process.env, ...env };
  delete e.NODE_TEST_CONTEXT;
  const r = spawnSync(process.execPath, ['--test'], { cwd: project, encoding: 'utf8', env: e });
  return { status: r.status, out: r.stdout + r.stderr, stdout: r.stdout };
}

/** Runs the examples in the project with vitest (web/package-lock.json's); { status, report (its JSON reporter's), out }. */
function vitest(env = {}) {
  const bin = path.join(path.dirname(fromWeb.resolve('vitest/package.json')), 'vitest.mjs');
  const report = path.join(project, 'vitest-report.json');
  fs.rmSync(report, { force: true });
  const r = spawnSync(process.execPath, [bin, 'run', '--root', project, '--reporter=json', `--outputFile=${report}`], { cwd: project, encoding: 'utf8', env: { ...process.env, ...env } });
  return { status: r.status, out: r.stdout + r.stderr, report: fs.existsSync(report) ? JSON.parse(fs.readFileSync(report, 'utf8')) : null };
}
const vitestPassed = (report) => report.testResults.flatMap((f) => f.assertionResults.filter((a) => a.status === 'passed').map((a) => a.title)).sort();

test('examples/node-tests pass with node --test against the installed package: every test of theirs', () => {
  const r = nodeTest();
  assert.equal(r.status, 0, r.out);
  assert.match(r.stdout, /^# fail 0$/m);
  const names = exampleTests();
  assert.ok(names.length >= 5, `found ${names.length} tests in examples/node-tests`);
  assert.match(r.stdout, new RegExp(`^# pass ${names.length}$`, 'm'));
  for (const n of names) assert.ok(r.stdout.includes(`- ${n}\n`), `node --test ran "${n}"`);
});

test('the same examples pass with vitest against the installed package: every test of theirs', () => {
  const r = vitest();
  assert.equal(r.status, 0, r.out);
  assert.equal(r.report.numFailedTests, 0, r.out);
  assert.deepEqual(vitestPassed(r.report), exampleTests().sort());
});

test("under both runners the grader fails a student's gains that miss the task (the preset's, saturated for 1.94 s) and says why", () => {
  const env = { STUDENT_GAINS: '1.2,4' };
  const n = nodeTest(env);
  assert.notEqual(n.status, 0);
  assert.match(n.stdout, /^# fail 1$/m);
  assert.match(n.stdout, /U1 saturated for 1\.9\d* s \(at most 1\.5 s\)/);
  const v = vitest(env);
  assert.notEqual(v.status, 0);
  assert.equal(v.report.numFailedTests, 1);
  const failed = v.report.testResults.flatMap((f) => f.assertionResults.filter((a) => a.status === 'failed'));
  assert.equal(failed[0].title, "the student's gains meet the task");
  assert.match(failed[0].failureMessages.join('\n'), /U1 saturated for 1\.9\d* s \(at most 1\.5 s\)/);
});

// A page that imports 'rotorlab' and 'rotorlab/embed': it runs scenario B itself, and each
// <rotorlab-figure> run is simulated again here (`configure`: the esbuild form, which says
// where the package's files are, and tries the options configure() must refuse).
const pageSource = ({ configure }) => [
  "import * as rl from 'rotorlab';",
  configure ? "import { configure } from 'rotorlab/embed';" : "import 'rotorlab/embed';",
  ...(configure ? [
    'const refused = (o) => { try { configure(o); return null; } catch (e) { return e.message; } };',
    "window.refusals = [refused({ bse: '/' }), refused({ base: 42 }), refused({ base: 'http://[' })];",
    "configure({ base: new URL('./', import.meta.url) });",
  ] : []),
  "const run = rl.simulate(rl.defaultConfig('B', 'proposed'));",
  'document.body.dataset.digest = run.digest();',
  'run.free();',
  // The figure's run, and the same config simulated here: one result.
  "document.addEventListener('rotorlab-run', (e) => {",
  '  const again = rl.simulate(e.detail.config);',
  '  window.runs.push({ ...e.detail, config: null, here: { digest: again.digest(), iae: again.iae } });',
  '  again.free();',
  ...(configure ? ["  window.late = refused({ base: '/elsewhere/' });"] : []),
  '});',
].join('\n');

const pageHtml = (script) => [
  '<!doctype html><link rel="icon" href="data:,"><script>window.runs = [];</script>',
  '<body><rotorlab-figure id="f" fig="position" preset="B" controllers="proposed"></rotorlab-figure>',
  `<script type="module" src="${script}"></script></body>`,
].join('\n');

/**
 * Serves `dist` and opens it in Chromium: the page's run has the CLI's digest, the Wasm is
 * fetched once for both entries, the figure's run is its config's run and is drawn with both
 * style sheets, nothing fails (no error, no failed request); then `more(page)`.
 */
async function checkPage(dist, more = async () => {}) {
  const server = await startServer({ root: dist, port: 0 });
  const browser = await fromWeb('playwright-core').chromium.launch({ executablePath: CHROMIUM, args: CHROMIUM_ARGS });
  try {
    const page = await browser.newPage();
    const problems = [];
    page.on('pageerror', (e) => problems.push(e.message));
    page.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
    page.on('response', (r) => { if (r.status() >= 400) problems.push(`${r.status()} ${r.url()}`); });
    const wasm = [];
    page.on('request', (r) => { if (/\.wasm$/.test(new URL(r.url()).pathname)) wasm.push(r.url()); });
    await page.goto(server.url);
    await page.waitForFunction(() => document.body.dataset.digest && window.runs.length > 0, null, { timeout: 30000 });
    assert.equal(await page.evaluate(() => document.body.dataset.digest), cliDigest());
    assert.equal(wasm.length, 1, `the Wasm is fetched once for both entries: ${wasm}`);
    const [ev] = await page.evaluate(() => window.runs);
    assert.equal(ev.group, null);
    assert.deepEqual(ev.runs.map((r) => r.ctl), ['proposed']);
    assert.equal(ev.digest, ev.here.digest, "the figure's run is its config's run");
    assert.deepEqual(ev.metrics.iae, ev.here.iae);
    const points = await page.evaluate(() => document.getElementById('f').shadowRoot.querySelector('[data-chart="pos-x"]')?.dataset.points);
    assert.equal(points, '3000', 'the position figure drew the run');
    const sheets = await page.evaluate(() => [...document.getElementById('f').shadowRoot.querySelectorAll('link[rel=stylesheet]')].map((l) => !!l.sheet));
    assert.deepEqual(sheets, [true, true], "uPlot's and rotorlab's style sheets are loaded");
    await more(page);
    assert.deepEqual(problems, []);
  } finally {
    await browser.close();
    await server.close();
  }
}

// The page as docs/package.md tells an esbuild user to make it: the bundle in a folder of
// its own (app/), the package's pkg/, src/, vendor/ and style.css copied beside it, and
// configure({ base }) pointing the element there (esbuild follows no new URL(…)). Without
// configure() the element would look for its worker and Wasm beside the bundle's parent.
test("a page importing 'rotorlab' and 'rotorlab/embed', bundled by esbuild, runs scenario B in Chromium with the CLI's digest and draws a figure that fires rotorlab-run", async () => {
  const dist = path.join(project, 'dist');
  const app = path.join(dist, 'app');
  fs.writeFileSync(path.join(project, 'page.js'), pageSource({ configure: true }));
  const esbuild = fromWeb('esbuild');
  await esbuild.build({ absWorkingDir: project, entryPoints: ['page.js'], bundle: true, format: 'esm', platform: 'browser', outdir: app, logLevel: 'silent' });
  const pkg = path.join(project, 'node_modules/rotorlab');
  for (const f of ['pkg', 'src', 'vendor', 'style.css']) fs.cpSync(path.join(pkg, f), path.join(app, f), { recursive: true });
  fs.writeFileSync(path.join(dist, 'index.html'), pageHtml('app/page.js'));
  const bundle = fs.readFileSync(path.join(app, 'page.js'), 'utf8');
  assert.ok(!/from ['"]rotorlab/.test(bundle), 'the package is inside the bundle');
  assert.ok(bundle.includes('customElements.define("rotorlab-figure"'), 'the element is inside the bundle');
  await checkPage(dist, async (page) => {
    // configure() names what it refuses, and is refused once the figures have started.
    assert.deepEqual(await page.evaluate(() => window.refusals), [
      'rotorlab configure: "bse" is not an option (the one option is base)',
      'rotorlab configure: base = "42": must be the URL of a folder (absolute, or relative to the page), or null',
      'rotorlab configure: base = "http://[": must be the URL of a folder (absolute, or relative to the page), or null',
    ]);
    assert.equal(await page.evaluate(() => window.late), 'rotorlab configure: the figures have started; call configure() before the first one starts');
  });
});

// The page as a Vite user makes it, with no configuration at all: Vite follows the
// package's new URL(…, import.meta.url) forms, so it emits the Wasm, the worker and the
// style sheets itself (Vite comes with vitest, pinned in web/package-lock.json).
test("a page importing 'rotorlab' and 'rotorlab/embed', built by Vite with no configuration, runs scenario B in Chromium with the CLI's digest and draws a figure that fires rotorlab-run", async () => {
  const src = path.join(project, 'vite-app');
  const dist = path.join(project, 'dist-vite');
  fs.mkdirSync(src);
  fs.writeFileSync(path.join(src, 'page.js'), pageSource({ configure: false }));
  fs.writeFileSync(path.join(src, 'index.html'), pageHtml('./page.js'));
  const { build, version: viteVersion } = await import(fromWeb.resolve('vite'));
  await build({ root: src, configFile: false, logLevel: 'silent', build: { outDir: dist, emptyOutDir: true } });
  const emitted = fs.readdirSync(path.join(dist, 'assets'));
  assert.ok(emitted.some((f) => /^rotorlab_bg-.*\.wasm$/.test(f)), `Vite ${viteVersion} emitted the Wasm: ${emitted}`);
  assert.ok(emitted.some((f) => /^worker-.*\.js$/.test(f)), `Vite ${viteVersion} emitted the worker: ${emitted}`);
  await checkPage(dist);
});
