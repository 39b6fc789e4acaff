// The one Wasm loader, for the page (boot.js) and for <rotorlab-figure> (elements.js):
// startLoader() starts the slow parts (worker threads, Wasm compile) at once. The
// worker and the module are found beside these modules: in the hosted folder, and
// under a bundler that follows new URL(…, import.meta.url) (Vite, webpack: the
// literal forms below are what they look for). Given `base`, the URL of a folder laid
// out as the hosted one (pkg/, src/: the built folder, or the npm package's), they
// are found there instead: for a bundler that follows neither (esbuild), whose bundle
// has its own import.meta.url. It imports only wasm.js (which imports nothing; the
// page preloads both), so boot.js starts it at once.
import { compileWasm } from './wasm.js';

/** The module uses 128-bit SIMD. A 29-byte module whose function returns a v128
 * (i8x16.splat of 0) validates only where the browser supports it. */
const SIMD_PROBE = [
  0x00, 0x61, 0x73, 0x6d, 0x01, 0x00, 0x00, 0x00, // header
  0x01, 0x05, 0x01, 0x60, 0x00, 0x01, 0x7b, // type: () -> v128
  0x03, 0x02, 0x01, 0x00, // one function of that type
  0x0a, 0x08, 0x01, 0x06, 0x00, 0x41, 0x00, 0xfd, 0x0f, 0x0b, // i32.const 0; i8x16.splat; end
];

/**
 * Starts compiling the Wasm and the workers.
 * @param {string|URL|null} [base] the folder holding pkg/ and src/ (null: beside this module)
 * @returns {{ module: Promise<WebAssembly.Module>, makeWorker: () => Worker, workers: Worker[] }}
 */
export function startLoader(base = null) {
  const wasm = base ? new URL('pkg/rotorlab_bg.wasm', base) : new URL('../pkg/rotorlab_bg.wasm', import.meta.url);
  const workerUrl = base ? new URL('src/worker.js', base) : new URL('./worker.js', import.meta.url);
  const size = Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
  // In the single file (rotorlab-standalone.html) the worker is a Blob holding a classic
  // script: a page opened from file:// cannot start module workers. A worker must come
  // from the page's origin: loaded from another one (a course page using the element),
  // a one-line module of the page's own (a Blob) imports the real worker (served with CORS).
  function makeWorker() {
    if (workerUrl.protocol === 'blob:') return new Worker(workerUrl, { type: 'classic' });
    if (workerUrl.origin !== location.origin) {
      const src = `import ${JSON.stringify(workerUrl.href)};`;
      return new Worker(URL.createObjectURL(new Blob([src], { type: 'text/javascript' })), { type: 'module' });
    }
    if (base) return new Worker(workerUrl, { type: 'module' });
    return new Worker(new URL('./worker.js', import.meta.url), { type: 'module' });
  }
  const loader = {
    module: WebAssembly.validate(new Uint8Array(SIMD_PROBE))
      ? compileWasm(wasm)
      : Promise.reject(new Error('this browser does not run WebAssembly SIMD, which rotorlab needs: use Chrome or Edge 91, Firefox 89, Safari 16.4 or later')),
    makeWorker, // replaces a worker that failed
    workers: Array.from({ length: size }, makeWorker),
  };
  loader.module.catch(() => {}); // reported by whoever awaits it (core.js)
  return loader;
}
