// Simulation worker: runs rotorlab's Wasm off the main thread.
//   in:  {type:'init', module}  (a compiled WebAssembly.Module, shared with the page)
//        {type:'run', id, ctl, config}
//        {type:'export', id, config, format:'csv'}
//        {type:'antiwindup', id}  (scenario G with each anti-saturation scheme)
//   out: {type:'ready'} | {type:'result', id, ctl, ms, rows, metrics, diverged, digest, legacyDigest, columns, theory}
//        (theory: null, or with theory.record { stability, weights: { t, grid, loops: { axis: Float64Array } } | null })
//        | {type:'export', id, text} | {type:'error', id, ctl, message, trap}
//        {type:'study', id, op, key, spec, from, to, rows}  (the Study panel's pool, studypool.js):
//          the worker plans study `key` once (a StudyPlan of spec) and keeps it for the next
//          messages with that key; a new key frees it and plans the new study.
//          op 'rows': plan.runIndices(from, to), metrics only → {type:'study', id, result: rows, ms}
//          op 'summary' | 'output' | 'csv': plan.summarise | output | rowsCsv(rows) → {type:'study', id, result}
//          op 'outcomes' (with configs, no spec): rl.runOutcome of each config, metrics only
//            → {type:'study', id, result: [{ metrics, diverged }], ms}  (the Tune panel's batches)
//   trap: the Wasm instance trapped (RuntimeError) and may be unusable; the page replaces this worker.
import init, * as rl from '../pkg/rotorlab.js';

// This worker's state: the instance being initialised (a Promise, after 'init'), and
// { key, handle: StudyPlan } of the study it serves (null until the first).
const worker = { ready: null, plan: null };

self.onmessage = async ({ data: msg }) => {
  if (msg.type === 'init') {
    worker.ready = init({ module_or_path: msg.module }).then(
      () => self.postMessage({ type: 'ready' }),
      (e) => self.postMessage({ type: 'error', id: -1, message: `Wasm init failed: ${e.message}` }),
    );
    return;
  }
  await worker.ready;
  if (msg.type === 'study') return study(msg);
  let run;
  try {
    if (msg.type === 'antiwindup') {
      self.postMessage({ type: 'antiwindup', id: msg.id, rows: rl.antiWindupComparison() });
      return;
    }
    const t0 = performance.now();
    run = rl.simulate(msg.config);
    if (msg.type === 'export') {
      self.postMessage({ type: 'export', id: msg.id, text: run.toCsv() });
      return;
    }
    const columns = run.columns();
    const theory = theoryOf(run, msg.config);
    const ms = performance.now() - t0;
    const buffers = [...new Set([...Object.values(columns), ...Object.values(theory?.weights?.loops ?? {})].map((a) => a.buffer))];
    self.postMessage(
      {
        type: 'result', id: msg.id, ctl: msg.ctl, ms, rows: run.rows,
        metrics: run.metrics, diverged: run.diverged ?? null, digest: run.digest(), legacyDigest: run.legacyDigest(), columns, theory,
      },
      buffers,
    );
  } catch (e) {
    const trap = e instanceof WebAssembly.RuntimeError;
    self.postMessage({ type: 'error', id: msg.id, ctl: msg.ctl, trap, message: trap ? `RuntimeError: ${e.message}` : String(e?.message ?? e) });
  } finally {
    try { run?.free(); } catch { /* after a trap the instance may be unusable; the worker is replaced */ }
  }
};

const STUDY = { rows: (p, m) => p.runIndices(m.from, m.to), summary: (p, m) => p.summarise(m.rows), output: (p, m) => p.output(m.rows), csv: (p, m) => p.rowsCsv(m.rows) };
function planOf(msg) {
  if (worker.plan?.key !== msg.key) {
    const handle = new rl.StudyPlan(msg.spec);
    worker.plan?.handle.free();
    worker.plan = { key: msg.key, handle };
  }
  return worker.plan.handle;
}
function study(msg) {
  try {
    const t0 = performance.now();
    const result = msg.op === 'outcomes' ? msg.configs.map((c) => rl.runOutcome(c)) : STUDY[msg.op](planOf(msg), msg);
    self.postMessage({ type: 'study', id: msg.id, result, ms: performance.now() - t0 });
  } catch (e) {
    const trap = e instanceof WebAssembly.RuntimeError;
    self.postMessage({ type: 'error', id: msg.id, trap, message: trap ? `RuntimeError: ${e.message}` : String(e?.message ?? e) });
  }
}

// What the theory panels read (theory.js, rbfmap.js): the Eq. 42 report and the weight snapshots.
function theoryOf(run, config) {
  if (!config.theory?.record) return null;
  let stability;
  try {
    stability = run.stability();
  } catch (e) {
    return { error: String(e?.message ?? e), stability: null, weights: null };
  }
  const grid = config.theory.weights_every > 0 ? run.rbfGrid() : null;
  const weights = grid && {
    t: run.weightTimes(), grid, loops: Object.fromEntries(['x', 'y', 'z', 'phi', 'theta', 'psi'].map((a) => [a, run.weights(a)])),
  };
  return { stability, weights };
}
