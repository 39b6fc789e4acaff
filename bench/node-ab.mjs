// In-process A/B of Wasm packages: loads each built package (wasm-pack
// --target nodejs) into one Node process and alternates their runs of the
// 30-s scenario B, so that this VM's per-process speed swings (some processes
// run twice as slow as others) hit every package alike. Not a test:
//   node --no-liftoff bench/node-ab.mjs CONTROLLER PKG_DIR PKG_DIR…
// e.g. a package of an older commit against target/pkg-node (scripts/test.sh
// builds it). A path ending in .mjs/.js/.cjs is loaded as that module with
// import(), e.g. target/npm/rotorlab/rotorlab.mjs (the npm package's Node
// `import` entry, scripts/package.sh) against target/pkg-node. Prints the
// median of 40 alternated runs per package.
import { createRequire } from 'node:module';
import { resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const require = createRequire(import.meta.url);
const [ctl = 'proposed', ...dirs] = process.argv.slice(2);
if (!dirs.length) {
  console.error('usage: node --no-liftoff bench/node-ab.mjs CONTROLLER PKG_DIR|MODULE PKG_DIR|MODULE…');
  process.exit(2);
}
const pkgs = await Promise.all(dirs.map((d) => (/\.[cm]?js$/.test(d) ? import(pathToFileURL(resolve(d)).href) : require(resolve(d, 'rotorlab.js')))));
const cfgs = pkgs.map((rl) => rl.defaultConfig('B', ctl));
const times = pkgs.map(() => []);
const once = (j) => {
  const t0 = performance.now();
  const run = pkgs[j].simulate(cfgs[j]);
  run.column('u1');
  const ms = performance.now() - t0;
  run.free();
  return ms;
};
for (let i = 0; i < 8; i++) pkgs.forEach((_, j) => once(j)); // let every module tier up
for (let i = 0; i < 40; i++) pkgs.forEach((_, j) => times[j].push(once(j)));
const median = (xs) => [...xs].sort((a, b) => a - b)[xs.length >> 1];
console.log(`wasm/node scenario_B/${ctl}, median of 40 alternated runs: ` +
  dirs.map((d, j) => `${d} ${median(times[j]).toFixed(2)} ms`).join(', '));
