// rotorlab's Wasm module compiled once per page, for every part of it that needs the
// module: the loader (loader.js: the page's and <rotorlab-figure>'s workers and main
// thread) and the npm package's 'rotorlab' entry (index.js), which initialises the
// main thread's instance with it. No imports, so that the entry brings nothing else.

/**
 * The module at `url`, compiled once per page: every caller with the same URL gets the
 * same WebAssembly.Module, fetched and compiled once.
 * @param {URL} url
 * @returns {Promise<WebAssembly.Module>}
 */
export function compileWasm(url) {
  const cache = (globalThis[Symbol.for('rotorlab.wasm')] ??= new Map()); // href → Promise<Module>
  if (!cache.has(url.href)) {
    const p = WebAssembly.compileStreaming(fetch(url)).catch(async (e) => {
      if (e instanceof WebAssembly.CompileError) throw e;
      // A server without application/wasm: compile from the bytes.
      const r = await fetch(url);
      if (!r.ok) throw new Error(`could not load ${url.origin === location.origin ? url.pathname : url.href} (HTTP ${r.status})`);
      return WebAssembly.compile(await r.arrayBuffer());
    });
    p.catch(() => cache.delete(url.href)); // a later caller tries again
    cache.set(url.href, p);
  }
  return cache.get(url.href);
}
