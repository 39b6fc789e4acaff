// Times the full 30-s scenario B run with the proposed controller (dt = 1e-3,
// 25 neurons on six loops, trace at 100 Hz) through the Wasm package in Node,
// and prints the median over repeated runs. Not a test: run it by hand,
//   node bench/node-bench.mjs [runs=60] [--theory]
// --theory: also the page's theory run (the proposed run of B with theory.record and
// theory.weights_every = 50, as web/src/theory.js asks), alternated with the plain one.
// after building target/pkg-node (scripts/test.sh does).
import { createRequire } from 'node:module';
import { measure, CONTROLLERS, line } from './timing.mjs';
const require = createRequire(import.meta.url);
const rl = require('../target/pkg-node/rotorlab.js');

const n = Number(process.argv[2] ?? 60);
for (const r of measure(rl, CONTROLLERS, n)) console.log(`${line('node', r)} (Node ${process.version})`);

if (process.argv.includes('--theory')) {
  const plain = rl.defaultConfig('B', 'proposed');
  plain.record_every = 10;
  const variants = { plain, theory: { ...plain, theory: { record: true, weights_every: 50, epsilon: 'auto' } } };
  const times = { plain: [], theory: [] };
  for (let i = 0; i < 5; i++) for (const c of Object.values(variants)) rl.simulate(c).free();
  for (let i = 0; i < n; i++) {
    for (const [k, c] of Object.entries(variants)) {
      const t0 = performance.now();
      const run = rl.simulate(c);
      run.columns();
      if (k === 'theory') { run.stability(); run.weights('z'); }
      times[k].push(performance.now() - t0);
      run.free();
    }
  }
  const q = (xs, p) => [...xs].sort((a, b) => a - b)[Math.min(xs.length - 1, Math.floor(p * xs.length))];
  for (const [k, xs] of Object.entries(times)) console.log(`wasm/node scenario_B/proposed ${k === 'theory' ? 'with theory.record + weights' : '(plain, all columns)'}: median ${q(xs, 0.5).toFixed(2)} ms, fastest ${q(xs, 0).toFixed(2)} ms over ${n} runs`);
}
