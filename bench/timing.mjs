// The timing loop shared by the Node and browser benchmarks. Self-contained
// (no imports, no outer references) so the browser benchmark can ship its
// source text into the page.
export function measure(rl, controllers, n) {
  const quantile = (xs, q) => xs[Math.min(xs.length - 1, Math.floor(q * xs.length))];
  const out = [];
  for (const ctl of controllers) {
    const cfg = rl.defaultConfig('B', ctl);
    // The first call runs on the engine's baseline compiler (V8's Liftoff)
    // while the optimised code compiles in the background: what a page's or
    // a script's first run costs. It is reported, not counted in the median.
    const t0 = performance.now();
    rl.simulate(cfg).free();
    const first = performance.now() - t0;
    for (let i = 0; i < 5; i++) rl.simulate(cfg).free(); // warm-up: let the engine tier up
    const times = [];
    for (let i = 0; i < n; i++) {
      const t0 = performance.now();
      const run = rl.simulate(cfg);
      run.column('u1');
      times.push(performance.now() - t0);
      run.free();
    }
    times.sort((a, b) => a - b);
    out.push({ ctl, median: quantile(times, 0.5), p95: quantile(times, 0.95), n, first });
  }
  return out;
}

export const CONTROLLERS = ['proposed', 'proposed-no-rbf', 'pd'];

export const line = (where, r) =>
  `wasm/${where} scenario_B/${r.ctl}: median ${r.median.toFixed(2)} ms, p95 ${r.p95.toFixed(2)} ms over ${r.n} runs; first call ${r.first.toFixed(1)} ms`;
