// Starts the slow parts (worker threads, Wasm compile) before the main module
// graph has loaded; main.js picks them up. No imports, so it runs at once.
const wasm = new URL('../pkg/rotorlab_bg.wasm', import.meta.url);
const size = Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
const makeWorker = () => new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
window.__rotorlabBoot = {
  wasm,
  module: WebAssembly.compileStreaming(fetch(wasm)).catch(async () => {
    // A server without application/wasm: compile from the bytes.
    const r = await fetch(wasm);
    if (!r.ok) throw new Error(`could not load ${wasm.pathname} (HTTP ${r.status})`);
    return WebAssembly.compile(await r.arrayBuffer());
  }),
  makeWorker, // replaces a worker that failed
  workers: Array.from({ length: size }, makeWorker),
};
