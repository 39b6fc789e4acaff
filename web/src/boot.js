// The one Wasm loader, for the page and for <rotorlab-figure>: it starts the slow
// parts (worker threads, Wasm compile) as soon as it is evaluated. The page loads it
// with its own script tag, before the main module graph (core.js imports `boot`: the
// same module instance, already run); the element's graph imports it when the first
// figure comes into view. No imports, so it runs at once.
const wasm = new URL('../pkg/rotorlab_bg.wasm', import.meta.url);
const size = Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
const workerUrl = new URL('./worker.js', import.meta.url);
// In the single file (rotorlab-standalone.html) the worker is a Blob holding a classic
// script: a page opened from file:// cannot start module workers. A worker must come
// from the page's origin: loaded from another one (a course page using the element),
// a one-line module of the page's own (a Blob) imports the real worker (served with CORS).
function makeWorker() {
  if (workerUrl.protocol === 'blob:') return new Worker(workerUrl, { type: 'classic' });
  if (workerUrl.origin === location.origin) return new Worker(workerUrl, { type: 'module' });
  const src = `import ${JSON.stringify(workerUrl.href)};`;
  return new Worker(URL.createObjectURL(new Blob([src], { type: 'text/javascript' })), { type: 'module' });
}
// The module uses 128-bit SIMD. A 29-byte module whose function returns a v128
// (i8x16.splat of 0) validates only where the browser supports it.
const simd = WebAssembly.validate(new Uint8Array([
  0x00, 0x61, 0x73, 0x6d, 0x01, 0x00, 0x00, 0x00, // header
  0x01, 0x05, 0x01, 0x60, 0x00, 0x01, 0x7b, // type: () -> v128
  0x03, 0x02, 0x01, 0x00, // one function of that type
  0x0a, 0x08, 0x01, 0x06, 0x00, 0x41, 0x00, 0xfd, 0x0f, 0x0b, // i32.const 0; i8x16.splat; end
]));
const compile = () => WebAssembly.compileStreaming(fetch(wasm)).catch(async (e) => {
  if (e instanceof WebAssembly.CompileError) throw e;
  // A server without application/wasm: compile from the bytes.
  const r = await fetch(wasm);
  if (!r.ok) throw new Error(`could not load ${wasm.origin === location.origin ? wasm.pathname : wasm.href} (HTTP ${r.status})`);
  return WebAssembly.compile(await r.arrayBuffer());
});
export const boot = {
  module: simd
    ? compile()
    : Promise.reject(new Error('this browser does not run WebAssembly SIMD, which rotorlab needs: use Chrome or Edge 91, Firefox 89, Safari 16.4 or later')),
  makeWorker, // replaces a worker that failed
  workers: Array.from({ length: size }, makeWorker),
};
boot.module.catch(() => {}); // reported by whoever awaits it (core.js)
