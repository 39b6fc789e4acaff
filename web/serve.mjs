#!/usr/bin/env node
// A tiny static server for web/dist, bound to 127.0.0.1 (no dependencies).
//   node web/serve.mjs [--port N] [--root DIR]
import { createServer } from 'node:http';
import { createReadStream } from 'node:fs';
import { stat } from 'node:fs/promises';
import { dirname, extname, join, resolve, sep } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));

export const MIME = {
  '.html': 'text/html; charset=utf-8',
  '.js': 'text/javascript; charset=utf-8',
  '.mjs': 'text/javascript; charset=utf-8',
  '.css': 'text/css; charset=utf-8',
  '.wasm': 'application/wasm',
  '.json': 'application/json; charset=utf-8',
  '.svg': 'image/svg+xml',
  '.png': 'image/png',
  '.txt': 'text/plain; charset=utf-8',
  '.map': 'application/json; charset=utf-8',
};

function send(res, code, text) {
  res.writeHead(code, { 'Content-Type': 'text/plain; charset=utf-8', 'X-Content-Type-Options': 'nosniff' });
  res.end(text + '\n');
}

/** Starts the server; resolves to { url, port, close() }. Port 0 picks a free port. */
export function startServer({ root = join(here, 'dist'), port = 8080, host = '127.0.0.1' } = {}) {
  const base = resolve(root);
  const server = createServer(async (req, res) => {
    if (req.method !== 'GET' && req.method !== 'HEAD') return send(res, 405, 'method not allowed');
    let path, raw;
    try {
      raw = new URL(req.url, 'http://x').pathname; // still percent-encoded
      path = decodeURIComponent(raw);
    } catch {
      return send(res, 400, 'bad request');
    }
    if (path.includes('\0') || path.includes('\\') || path.split('/').some((s) => s === '..')) {
      return send(res, 403, 'forbidden');
    }
    let file = resolve(base, '.' + path);
    if (file !== base && !file.startsWith(base + sep)) return send(res, 403, 'forbidden');
    try {
      let st = await stat(file);
      if (st.isDirectory()) {
        if (!path.endsWith('/')) {
          // From the encoded path, with one leading slash: `/%2Fsub` must not become
          // `//sub/`, which a browser reads as another host.
          res.writeHead(301, { Location: '/' + raw.replace(/^\/+/, '') + '/' });
          return res.end();
        }
        file = join(file, 'index.html');
        st = await stat(file);
      }
      if (!st.isFile()) return send(res, 404, 'not found');
      res.writeHead(200, {
        'Content-Type': MIME[extname(file).toLowerCase()] || 'application/octet-stream',
        'Content-Length': st.size,
        'Cache-Control': 'no-cache',
        'X-Content-Type-Options': 'nosniff',
        // Public static files: course pages on other origins load rotorlab-embed.js,
        // its modules and the Wasm from here (module scripts and fetch need CORS).
        'Access-Control-Allow-Origin': '*',
      });
      if (req.method === 'HEAD') return res.end();
      createReadStream(file).on('error', () => res.destroy()).pipe(res);
    } catch {
      send(res, 404, 'not found');
    }
  });
  return new Promise((ok, fail) => {
    server.once('error', fail);
    server.listen(port, host, () => {
      const p = server.address().port;
      ok({
        url: `http://${host}:${p}/`,
        port: p,
        close: () => new Promise((done) => { server.closeAllConnections?.(); server.close(() => done()); }),
      });
    });
  });
}

if (process.argv[1] && resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  const arg = (name) => { const i = process.argv.indexOf(name); return i > 0 ? process.argv[i + 1] : undefined; };
  const port = Number(arg('--port') ?? 8080);
  if (!Number.isInteger(port) || port < 0 || port > 65535) {
    console.error(`serve: --port must be an integer from 0 to 65535, not ${arg('--port')}`);
    process.exit(2);
  }
  const root = resolve(arg('--root') ?? join(here, 'dist'));
  stat(join(root, 'index.html')).then(
    () => startServer({ root, port }).then(({ url }) => console.log(`rotorlab playground: ${url}`)),
    () => { console.error(`serve: ${root}/index.html not found; run \`node web/build.mjs\` first`); process.exit(1); },
  ).catch((e) => { console.error(`serve: ${e.message}`); process.exit(1); });
}
