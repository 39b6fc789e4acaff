// Times the full 30-s scenario B run with the proposed controller (dt = 1e-3,
// 25 neurons on six loops, trace at 100 Hz) through the Wasm package in Node,
// and prints the median over repeated runs. Not a test: run it by hand,
//   node bench/node-bench.mjs [runs=60]
// after building target/pkg-node (scripts/test.sh does).
import { createRequire } from 'node:module';
import { measure, CONTROLLERS, line } from './timing.mjs';
const require = createRequire(import.meta.url);
const rl = require('../target/pkg-node/rotorlab.js');

const n = Number(process.argv[2] ?? 60);
for (const r of measure(rl, CONTROLLERS, n)) console.log(`${line('node', r)} (Node ${process.version})`);
