// The Wasm package as a Node user meets it (`wasm-pack build --target nodejs`,
// built by scripts/test.sh into target/pkg-node): import it, run scenario B,
// read a column, catch bad-config errors, and keep using the module after them.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { createRequire } from 'node:module';
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import fs from 'node:fs';
import { cli } from './cli.mjs';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const require = createRequire(import.meta.url);
const rl = require(path.join(root, 'target/pkg-node/rotorlab.js'));
const stored = JSON.parse(fs.readFileSync(path.join(root, 'tests/vectors/digests.json'), 'utf8'));

test('scenario B with the proposed controller: metrics, columns and digest as stored', () => {
  const run = rl.simulate(rl.defaultConfig('B', 'proposed'));
  try {
    assert.equal(run.diverged, null);
    assert.equal(run.rows, 3000);
    const u1 = run.column('u1');
    assert.ok(u1 instanceof Float64Array);
    assert.equal(u1.length, 3000);
    assert.ok(u1.every((v) => v >= 0 && v <= 107), 'applied U1 within its limit');
    assert.deepEqual(Object.keys(run.iae).sort(), ['phi', 'psi', 'theta', 'x', 'y', 'z']);
    const row = stored.runs.find((r) => r.scenario === 'B' && r.controller === 'proposed');
    assert.equal(run.digest(), row.digest, 'bit-identical to the native run');
    assert.equal(run.legacyDigest(), row.legacy_digest, 'the digest links made before per-column digests carry');
    assert.deepEqual(run.columnDigests(), row.columns, 'every column as stored');
    for (const k of Object.keys(row.iae)) assert.equal(run.iae[k], row.iae[k], `iae ${k}`);
    assert.ok(run.columnNames.includes('dhat_z') && run.columnNames.includes('delta_z'));
  } finally {
    run.free();
  }
});

test('the same config gives the same IAE digits as the native command line (built if missing)', () => {
  const native = JSON.parse(cli(['run', '--scenario', 'C', '--controller', 'pd', '--format', 'json', '--columns', 'none']));
  const run = rl.simulate(rl.defaultConfig('C', 'pd'));
  for (const k of Object.keys(native.iae)) assert.equal(String(run.iae[k]), String(native.iae[k]), k);
  assert.equal(run.digest(), native.digest);
  assert.equal(run.legacyDigest(), native.legacy_digest);
  assert.deepEqual(run.columnDigests(), native.column_digests);
  run.free();
});

test('partial configs take defaults; controllers switch by kind', () => {
  const pd = rl.simulate({ controller: { kind: 'pd' } });
  const full = rl.simulate(rl.defaultConfig('B', 'pd'));
  assert.equal(pd.digest(), full.digest());
  pd.free();
  full.free();
});

const bad = [
  [{ dt: -1 }, /^dt = -1: must be between/],
  [{ dt: NaN }, /^dt: .*null/],
  [{ dt: 'fast' }, /^dt: invalid type: string "fast"/],
  [{ duration: 1e9 }, /^duration = 1000000000: must be greater than 0 and at most 600/],
  [{ controller: { kind: 'mpc' } }, /^controller\.kind: unknown variant `mpc`/],
  [{ controller: { proposed: { gains: { z: { tau: 0 } } } } }, /^controller\.proposed\.gains\.z\.tau = 0/],
  [{ limits: { u1: { min: 5, max: 1 } } }, /^limits\.u1\.min = 5: must be below/],
  [{ typo: 1 }, /^typo: unknown field `typo`/],
  [42, /^\(root\): expected a JSON object/],
  [{ controller: { proposed: { rbf_centres: [] } } }, /^controller\.proposed\.rbf_centres/],
];

for (const [cfg, re] of bad) {
  test(`bad config ${JSON.stringify(cfg)} throws an Error naming the field`, () => {
    assert.throws(() => rl.simulate(cfg), (e) => e instanceof Error && re.test(e.message));
  });
}

test('hostile objects (circular, 100 000 levels deep, BigInt) throw and leave the module alive', () => {
  const circular = { dt: 1e-3 };
  circular.self = circular;
  let deep = {};
  for (let i = 0; i < 100000; i++) deep = { a: deep };
  for (const cfg of [circular, deep, { dt: 10n }, { controller: { pd: { gains: deep } } }]) {
    assert.throws(() => rl.simulate(cfg), (e) => e instanceof Error && e.message.length > 0);
  }
  const run = rl.simulate({ duration: 0.5 });
  assert.equal(run.rows, 50);
  run.free();
});

test('undefined fields are omitted, as JSON.stringify omits them', () => {
  const a = rl.simulate({ duration: 1, dt: undefined });
  const b = rl.simulate({ duration: 1 });
  assert.equal(a.digest(), b.digest());
  a.free();
  b.free();
});

test('the module keeps working after every error', () => {
  for (const [cfg] of bad) assert.throws(() => rl.simulate(cfg));
  const run = rl.simulate({ duration: 1 });
  assert.equal(run.rows, 100);
  run.free();
});

test('catalogue, notes, reference tables and version are exposed', () => {
  const cat = rl.scenarios();
  assert.deepEqual(cat.scenarios.map((s) => s.id), ['A', 'B', 'C', 'D', 'E', 'F', 'G']);
  assert.deepEqual(cat.scenarios.map((s) => s.beyond_paper), [false, false, false, true, true, true, true]);
  // The package's catalogue is the native one: the same presets and kinds, in the same order.
  const native = JSON.parse(cli(['scenarios', '--json']));
  assert.deepEqual(cat.controllers.map((c) => c.id), native.controllers.map((c) => c.id));
  assert.deepEqual(rl.catalogue().kinds.map((k) => k.id), native.kinds.map((k) => k.id));
  assert.ok(cat.controllers.length >= 5 && native.kinds.length >= 4);
  assert.ok(rl.paperNotes().length >= 5);
  assert.equal(rl.referenceTable('B').name, 'Table 4');
  assert.equal(rl.referenceTable('C'), null);
  assert.match(rl.version(), /^\d+\.\d+\.\d+/);
  assert.throws(() => rl.defaultConfig('Z', 'pd'), /unknown scenario 'Z'/);
});

test('a diverged run speaks through its result only: nothing on the console', () => {
  const said = [];
  const saved = { warn: console.warn, error: console.error, log: console.log };
  for (const k of Object.keys(saved)) console[k] = (...a) => said.push(a.join(' '));
  let run;
  try {
    run = rl.simulate({ controller: { kind: 'pd', pd: { gains: { phi: { kd: 0 }, theta: { kd: 0 } } } } });
  } finally {
    Object.assign(console, saved);
  }
  assert.deepEqual(said, []);
  assert.ok(run.diverged && run.diverged.t > 0 && /passed the divergence bound|non-finite/.test(run.diverged.reason), JSON.stringify(run.diverged));
  run.free();
});

test('catalogue, columns and controllerConfig come from the core', () => {
  const cat = rl.catalogue();
  const native = JSON.parse(cli(['scenarios', '--json']));
  assert.deepEqual(cat.controllers.map((c) => [c.id, c.kind]), native.controllers.map((c) => [c.id, c.kind]));
  assert.ok(cat.controllers.some((c) => c.id === 'proposed-no-rbf' && c.kind === 'proposed'));
  assert.deepEqual(cat.axes.map((a) => a.id), ['x', 'y', 'z', 'phi', 'theta', 'psi']);
  assert.equal(cat.caps.max_rbf_centres, 15);
  const run = rl.simulate({ duration: 0.1 });
  // A default run records exactly the columns without a condition; the rest
  // (sensor noise, actuator lag, theory.record) say when they are recorded.
  assert.deepEqual(cat.columns.filter((c) => c.when == null).map((c) => c.name), run.columnNames);
  assert.ok(cat.columns.filter((c) => c.when != null).every((c) => typeof c.when === 'string'));
  assert.deepEqual(rl.columns(), cat.columns);
  assert.equal(cat.columns.find((c) => c.name === 'u1').unit, 'N');
  run.free();
  const nr = rl.controllerConfig(rl.defaultConfig('C', 'pd'), 'proposed-no-rbf');
  assert.equal(nr.controller.kind, 'proposed');
  assert.equal(nr.controller.proposed.rbf, false);
  assert.equal(nr.reference.z.offset, 9, 'the rest of the config is kept');
  assert.throws(() => rl.controllerConfig({}, 'mpc'), /unknown controller 'mpc'/);
});
