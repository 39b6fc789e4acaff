// Prints the paper's Table 4 (IAE under the Eq. 50 disturbance) through the Wasm
// package, beside the paper's numbers. Build the package first:
//   wasm-pack build --target nodejs --out-dir target/pkg-node --mode no-install --release -- --features typescript
// then: node examples/table4.mjs
import { createRequire } from 'node:module';
const require = createRequire(import.meta.url);
const rl = require('../target/pkg-node/rotorlab.js');

const ref = rl.referenceTable('B');
const { controllers } = rl.scenarios();
const label = (id) => controllers.find((c) => c.id === id).label;
const iae = ref.controllers.map((id) => {
  const run = rl.simulate(rl.defaultConfig('B', id));
  const v = run.iae;
  run.free();
  return v;
});

console.log(`${ref.name}: IAE per DoF, rotorlab (paper)\n`);
console.log('DoF    ' + ref.controllers.map((id) => label(id).padStart(20)).join(''));
for (const [d, [dof, paper]] of ref.paper.entries()) {
  const cells = iae.map((v, c) => `${v[dof].toFixed(4)} (${paper[c] ?? '—'})`.padStart(20));
  console.log(dof.padEnd(7) + cells.join(''));
}
