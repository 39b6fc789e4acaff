// Times the full 30-s scenario B run with the proposed controller (dt = 1e-3,
// 25 neurons on six loops, trace at 100 Hz) through the Wasm package in Node,
// and prints the median over repeated runs. Not a test: run it by hand,
//   node bench/node-bench.mjs [runs=60]
// after building target/pkg-node (scripts/test.sh does).
import { createRequire } from 'node:module';
import { performance } from 'node:perf_hooks';
const require = createRequire(import.meta.url);
const rl = require('../target/pkg-node/rotorlab.js');

const n = Number(process.argv[2] ?? 60);
const quantile = (xs, q) => xs[Math.min(xs.length - 1, Math.floor(q * xs.length))];
for (const ctl of ['proposed', 'proposed-no-rbf', 'pd']) {
  const cfg = rl.defaultConfig('B', ctl);
  for (let i = 0; i < 5; i++) rl.simulate(cfg).free(); // warm-up
  const times = [];
  for (let i = 0; i < n; i++) {
    const t0 = performance.now();
    const run = rl.simulate(cfg);
    run.column('u1');
    times.push(performance.now() - t0);
    run.free();
  }
  times.sort((a, b) => a - b);
  console.log(`wasm/node scenario_B/${ctl}: median ${quantile(times, 0.5).toFixed(2)} ms, p95 ${quantile(times, 0.95).toFixed(2)} ms over ${n} runs (Node ${process.version})`);
}
