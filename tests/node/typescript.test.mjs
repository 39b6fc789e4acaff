// The package's TypeScript declarations are real types: a typed example
// (examples/typed.ts) compiles with `tsc --strict` and runs with the same
// numbers as the JS API, and code that misuses a type does not compile.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync, spawnSync } from 'node:child_process';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import fs from 'node:fs';
import path from 'node:path';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const tsc = path.join(root, 'web/node_modules/typescript/bin/tsc');
const rl = createRequire(import.meta.url)(path.join(root, 'target/pkg-node/rotorlab.js'));
// esnext for wasm-bindgen's `[Symbol.dispose]`; dom for `console` (no @types/node needed).
const FLAGS = ['--strict', '--noUncheckedIndexedAccess', '--target', 'es2022', '--lib', 'esnext,dom', '--module', 'commonjs'];

/** Runs tsc on `files`; returns { status, out }. */
function compile(files, extra = []) {
  const r = spawnSync(process.execPath, [tsc, ...FLAGS, ...extra, ...files], { cwd: root, encoding: 'utf8' });
  return { status: r.status, out: r.stdout + r.stderr };
}

test('examples/typed.ts compiles under tsc --strict and prints the JS API numbers', () => {
  const outDir = path.join(root, 'target/ts-example');
  fs.rmSync(outDir, { recursive: true, force: true });
  // Compiled beside a copy of the package so that the relative import resolves.
  fs.mkdirSync(path.join(outDir, 'examples'), { recursive: true });
  fs.cpSync(path.join(root, 'target/pkg-node'), path.join(outDir, 'target/pkg-node'), { recursive: true });
  fs.copyFileSync(path.join(root, 'examples/typed.ts'), path.join(outDir, 'examples/typed.ts'));
  const r = compile([path.join(outDir, 'examples/typed.ts')]);
  assert.equal(r.status, 0, r.out);
  const printed = JSON.parse(execFileSync(process.execPath, [path.join(outDir, 'examples/typed.js')], { encoding: 'utf8' }));
  const cfg = rl.defaultConfig('B', 'proposed');
  cfg.controller.proposed.gains.z.k1 = 2;
  cfg.duration = 10;
  const run = rl.simulate(cfg);
  assert.equal(printed.iae_z, run.iae.z);
  assert.equal(printed.peak_u1_cmd, run.metrics.peak_cmd.u1);
  assert.equal(printed.rbf_rms_z, run.metrics.rbf_error_rms.z);
  assert.equal(printed.diverged, null);
  assert.equal(printed.rows, 1000);
  assert.equal(printed.z_unit, 'm');
  assert.equal(printed.table, 'Table 4');
  assert.deepEqual(printed.kinds, rl.catalogue().kinds.map((k) => k.id), 'every registered controller kind, in register order');
  run.free();
});

test('misusing a type is a compile error, not any', () => {
  const dir = path.join(root, 'target/ts-example/bad');
  fs.mkdirSync(dir, { recursive: true });
  const pkg = path.join(root, 'target/pkg-node/rotorlab.js').replace(/\\/g, '/');
  const cases = [
    ["const c = rl.defaultConfig('B', 'pd'); c.controller.kind = 'mpc';", /'"mpc"' is not assignable/],
    ["const c = rl.defaultConfig('B', 'pd'); const k: string = c.controller.pd.gains.z.kp;", /'number' is not assignable to type 'string'/],
    ["rl.simulate({ duration: 'long' });", /'string' is not assignable to type 'number'/],
    ["const n: number = rl.catalogue().caps.dt_range;", /is not assignable to type 'number'/],
    ["const t = rl.referenceTable('A'); const name: string = t.name;", /possibly 'null'/],
  ];
  for (const [i, [code, want]] of cases.entries()) {
    const file = path.join(dir, `bad${i}.ts`);
    fs.writeFileSync(file, `import * as rl from '${pkg}';\n${code}\nexport {};\n`);
    const r = compile([file], ['--noEmit']);
    assert.notEqual(r.status, 0, `compiled: ${code}`);
    assert.match(r.out, want, code);
  }
});
