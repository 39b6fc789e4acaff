// The static server and the build script (no browser).
import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { mkdtemp, mkdir, writeFile, readFile, readdir, rm } from 'node:fs/promises';
import { existsSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { fileURLToPath } from 'node:url';
import http from 'node:http';
import { startServer } from '../serve.mjs';
import { build, BUNDLE_EXTERNAL, PAGE } from '../build.mjs';

let dir, server;
before(async () => {
  dir = await mkdtemp(join(tmpdir(), 'rotorlab-serve-'));
  await mkdir(join(dir, 'root', 'sub'), { recursive: true });
  await writeFile(join(dir, 'root', 'index.html'), '<!doctype html><title>x</title>');
  await writeFile(join(dir, 'root', 'a.js'), 'export {};');
  await writeFile(join(dir, 'root', 'a.mjs'), 'export {};');
  await writeFile(join(dir, 'root', 'm.wasm'), Buffer.from([0, 97, 115, 109]));
  await writeFile(join(dir, 'root', 's.css'), 'p{}');
  await writeFile(join(dir, 'root', 'sub', 'index.html'), 'sub');
  await writeFile(join(dir, 'secret.txt'), 'outside the root');
  server = await startServer({ root: join(dir, 'root'), port: 0 });
});
after(async () => {
  await server?.close();
  await rm(dir, { recursive: true, force: true });
});

// Raw GET, so the path reaches the server exactly as written.
function get(path, method = 'GET') {
  return new Promise((ok, fail) => {
    const req = http.request({ host: '127.0.0.1', port: server.port, path, method }, (res) => {
      let body = '';
      res.on('data', (c) => { body += c; });
      res.on('end', () => ok({ status: res.statusCode, type: res.headers['content-type'], headers: res.headers, body }));
    });
    req.on('error', fail);
    req.end();
  });
}

test('binds to 127.0.0.1 on an ephemeral port', () => {
  assert.match(server.url, /^http:\/\/127\.0\.0\.1:\d+\/$/);
  assert.ok(server.port > 0);
});

test('serves the right MIME types', async () => {
  const cases = { '/': 'text/html', '/a.js': 'text/javascript', '/a.mjs': 'text/javascript', '/m.wasm': 'application/wasm', '/s.css': 'text/css' };
  for (const [path, type] of Object.entries(cases)) {
    const r = await get(path);
    assert.equal(r.status, 200, path);
    assert.equal(r.type.split(';')[0], type, path);
    assert.equal(r.headers['x-content-type-options'], 'nosniff');
  }
  assert.equal((await get('/sub/')).body, 'sub');
  assert.equal((await get('/sub')).status, 301);
  assert.equal((await get('/a.js', 'HEAD')).status, 200);
  assert.equal((await get('/a.js', 'POST')).status, 405);
  assert.equal((await get('/missing.js')).status, 404);
});

test('rejects path traversal', async () => {
  for (const path of ['/../secret.txt', '/sub/../../secret.txt', '/%2e%2e/secret.txt', '/..%2fsecret.txt', '/%2e%2e%2fsecret.txt', '/..\\secret.txt', '/a.js%00', '/%E0%A4%A']) {
    const r = await get(path);
    assert.ok([400, 403, 404].includes(r.status), `${path} gave ${r.status}`);
    assert.ok(!r.body.includes('outside the root'), path);
  }
});

test('directory redirects stay on this host', async () => {
  assert.equal((await get('/sub')).headers.location, '/sub/');
  for (const path of ['/%2Fsub', '/%2F%2Fsub', '/%2f%2F%2fsub', '//%2Fsub', '/%5Csub']) {
    const r = await get(path);
    if (r.status !== 301) { assert.ok([200, 400, 403, 404].includes(r.status), `${path} gave ${r.status}`); continue; }
    const loc = r.headers.location;
    assert.ok(loc.startsWith('/') && !loc.startsWith('//') && !loc.startsWith('/\\'), `${path} → ${loc}`);
    const to = new URL(loc, server.url);
    assert.equal(to.host, new URL(server.url).host, `${path} → ${loc}`);
    const next = await get(loc);
    assert.equal(next.status, 200, `${path} → ${loc}`);
    assert.equal(next.body, 'sub');
  }
  assert.equal((await get('/%2Fsub')).status, 301);
});

test('build assembles dist with relative URLs only', async () => {
  const out = join(dir, 'dist');
  await build({ out, quiet: true });
  for (const f of ['index.html', 'style.css', 'src/main.js', 'src/boot.js', 'src/worker.js', 'pkg/rotorlab.js', 'pkg/rotorlab_bg.wasm', 'vendor/uPlot.esm.js', 'vendor/uPlot.min.css', 'data/fair.json']) {
    assert.ok(existsSync(join(out, f)), `dist/${f}`);
  }
  assert.deepEqual((await readdir(join(out, 'pkg'))).sort(), ['rotorlab.js', 'rotorlab_bg.wasm']);
  const html = await readFile(join(out, 'index.html'), 'utf8');
  assert.ok(html.includes('<link rel="icon" href="data:,">'));
  for (const m of html.matchAll(/(?:src|href)="([^"]*)"/g)) {
    assert.ok(!/^(\/|[a-z]+:\/\/)/i.test(m[1]) || m[1] === 'data:,', `absolute URL ${m[1]} in index.html`);
  }
  // The page loads one bundle of its modules, which imports only the modules kept apart
  // (as files, relative), each preloaded.
  assert.ok(html.includes(`<script type="module" src="src/${PAGE}"></script>`), 'index.html loads the bundle');
  assert.ok(!html.includes('src/main.js'), 'index.html still names src/main.js');
  for (const f of [`src/${PAGE}`, 'src/sim.js', 'pkg/rotorlab.js', 'vendor/uPlot.esm.js']) assert.ok(html.includes(`<link rel="modulepreload" href="${f}">`), `no modulepreload of ${f}`);
  const bundle = await readFile(join(out, 'src', PAGE), 'utf8');
  // Written out here, not read from build.mjs: boot.js inside the bundle would start a
  // second loader (twice the workers), sim.js or the glue inside it would escape the tests' wrappers.
  const kept = ['../pkg/rotorlab.js', '../vendor/uPlot.esm.js', './boot.js', './sim.js'];
  assert.deepEqual([...BUNDLE_EXTERNAL].sort(), kept);
  assert.deepEqual([...new Set([...bundle.matchAll(/^import [^"]* from "([^"]*)";$/gm)].map((m) => m[1]))].sort(), kept);
  assert.ok(!/^import\b(?![^"]* from ")/m.test(bundle), 'an import the check above does not read');
  for (const [what, text] of [['startLoader', 'loader.js (through boot.js)'], ['class SimPool', 'sim.js'], ['function initSync', 'the Wasm glue'], ['function uPlot(', 'uPlot']]) {
    assert.ok(!bundle.includes(what), `${text} is inside the bundle`);
  }
  const map = await readFile(join(out, 'src', `${PAGE}.map`), 'utf8');
  for (const text of [bundle, map]) assert.ok(!text.includes(out) && !text.includes(fileURLToPath(new URL('..', import.meta.url))), 'the bundle or its map names the folder it was built in');
  assert.ok(JSON.parse(map).sources.every((f) => existsSync(join(out, 'src', f))), 'the map names a module not beside it');
  for (const f of (await readdir(join(out, 'src'))).filter((n) => n.endsWith('.js'))) {
    const js = await readFile(join(out, 'src', f), 'utf8');
    assert.ok(!/https?:\/\/(?!www\.w3\.org\/(?:2000\/svg|1998\/Math\/MathML)['"])/.test(js), `network URL in src/${f}`); // the SVG and MathML namespaces are names, not requests
    for (const m of js.matchAll(/from '([^']*)'/g)) assert.ok(m[1].startsWith('./') || m[1].startsWith('../'), `${f} imports ${m[1]}`);
  }
});
