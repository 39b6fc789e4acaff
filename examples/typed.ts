// The Wasm package from TypeScript, with every type checked (`tsc --strict`).
// Build the package first (scripts/test.sh does):
//   wasm-pack build --target nodejs --out-dir target/pkg-node --mode no-install --release -- --features typescript
// In a project of your own the import is the package's name instead of this path.
import * as rl from '../target/pkg-node/rotorlab.js';

// defaultConfig returns the full config: every field is there to read and set.
const cfg: rl.SimConfig = rl.defaultConfig('B', 'proposed');
cfg.controller.proposed.gains.z.k1 = 2;
cfg.duration = 10;

const run: rl.Run = rl.simulate(cfg);
const metrics: rl.Metrics = run.metrics;
const diverged: rl.DivergenceInfo | null = run.diverged;
const u1: Float64Array = run.column('u1');

// simulate also takes any part of a config; omitted fields take the defaults.
const pd = rl.simulate({ controller: { kind: 'pd' }, duration: 10 });

const cat: rl.Catalogue = rl.catalogue();
const z: rl.AxisInfo | undefined = cat.axes.find((a) => a.id === 'z');
const table: rl.ReferenceTable | null = rl.referenceTable('B');
const notes: rl.PaperNote[] = rl.paperNotes();

console.log(JSON.stringify({
  iae_z: metrics.iae.z,
  pd_iae_z: pd.iae.z,
  peak_u1_cmd: metrics.peak_cmd.u1,
  rbf_rms_z: metrics.rbf_error_rms?.z ?? null,
  diverged,
  rows: run.rows,
  u1_last: u1[u1.length - 1],
  z_unit: z?.unit,
  table: table?.name,
  notes: notes.length,
  kinds: cat.kinds.map((k) => k.id),
}));
run.free();
pd.free();
