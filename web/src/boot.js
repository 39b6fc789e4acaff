// Starts the slow parts (worker threads, Wasm compile) before the main module
// graph has loaded; main.js imports `boot` (the same module instance, already
// run). No imports, so it runs at once.
const wasm = new URL('../pkg/rotorlab_bg.wasm', import.meta.url);
const size = Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
const workerUrl = new URL('./worker.js', import.meta.url);
// In the single file (rotorlab-standalone.html) the worker is a Blob holding a classic
// script: a page opened from file:// cannot start module workers.
const makeWorker = () => new Worker(workerUrl, { type: workerUrl.protocol === 'blob:' ? 'classic' : 'module' });
// The module uses 128-bit SIMD. A 29-byte module whose function returns a v128
// (i8x16.splat of 0) validates only where the browser supports it.
const simd = WebAssembly.validate(new Uint8Array([
  0x00, 0x61, 0x73, 0x6d, 0x01, 0x00, 0x00, 0x00, // header
  0x01, 0x05, 0x01, 0x60, 0x00, 0x01, 0x7b, // type: () -> v128
  0x03, 0x02, 0x01, 0x00, // one function of that type
  0x0a, 0x08, 0x01, 0x06, 0x00, 0x41, 0x00, 0xfd, 0x0f, 0x0b, // i32.const 0; i8x16.splat; end
]));
const compile = () => WebAssembly.compileStreaming(fetch(wasm)).catch(async () => {
  // A server without application/wasm: compile from the bytes.
  const r = await fetch(wasm);
  if (!r.ok) throw new Error(`could not load ${wasm.pathname} (HTTP ${r.status})`);
  return WebAssembly.compile(await r.arrayBuffer());
});
export const boot = {
  module: simd
    ? compile()
    : Promise.reject(new Error('this browser does not run WebAssembly SIMD, which rotorlab needs: use Chrome or Edge 91, Firefox 89, Safari 16.4 or later')),
  makeWorker, // replaces a worker that failed
  workers: Array.from({ length: size }, makeWorker),
};
