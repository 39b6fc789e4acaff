// Running a tune: the core's Tuner (a Wasm handle on the main thread: it checks the
// spec, before anything runs, and holds the CMA-ES state) asks for a batch of configs,
// the Study panel's pool of workers runs them (studypool.js runConfigs: metrics only,
// spread over the workers, yielding to the main figures), and the outcomes go back to
// the Tuner in the batch's order, so the result is the command line's to the bit. The
// plots and the status follow at most every DRAW_MS; cancel stops the workers at once
// and what came back stays shown. Each step is told on window as `rotorlab:tune`.
import * as rl from '../pkg/rotorlab.js';
import { fixed, num } from './format.js';
import { frameThrottle } from './scheduler.js';

const DRAW_MS = 250;

/**
 * @typedef {object} TuneRun One tune as the panel runs it.
 * @property {object} spec the tune JSON
 * @property {object} tuner its Tuner (the core's handle)
 * @property {string[]} paths the parameter paths, in the order of every values array
 * @property {'running'|'done'|'cancelled'|'failed'} state
 * @property {object|null} output the TuneOutput, once done
 */

/**
 * Runs `tuner` to its end, each batch through `pool` (runConfigs) and told in the
 * batch's order; onChunk(runs done, batch) after each chunk and (runs done, null)
 * after each tell; stopped() is asked before each batch. Resolves with its output;
 * rejects with the pool's error (`cancelled` set when cancelled).
 */
export async function runTuner(tuner, pool, onChunk = () => {}, stopped = () => false) {
  let batch;
  while ((batch = tuner.ask()) !== null) {
    if (stopped()) throw Object.assign(new Error('cancelled'), { cancelled: true });
    const base = tuner.progress().runs_done;
    let done = 0;
    const outcomes = await pool.runConfigs(batch.jobs, (chunk) => {
      done += chunk.length;
      onChunk(base + done, batch);
    });
    tuner.tell(outcomes);
    onChunk(tuner.progress().runs_done, null);
  }
  return tuner.output();
}

/**
 * The panel's tunes. pool: a StudyPool; form: buildTuneForm's parts; plots:
 * buildTunePlots'; label(path) → a parameter's name; emit(detail) dispatches
 * `rotorlab:tune`; onStart() after a tune has started (the address).
 * Returns { start(spec) → Promise<boolean> (false: refused), cancel(), current() }.
 */
export function tuneRunner({ pool, form, plots, label, emit, onStart }) {
  const { status, progress, cancelBtn, loadBtn, expOut } = form;
  /** @type {TuneRun | null} */
  let cur = null;

  const drawNow = (run) => {
    throttle.drawn();
    plots.draw(run.tuner.history());
    const p = run.tuner.progress();
    progress.value = p.runs_done / p.runs_total;
    if (run.state === 'running') status.textContent = `Running: ${p.evals_done} of ${p.budget} evaluations (${p.runs_done} of ${p.runs_total} runs)…`;
  };
  const throttle = frameThrottle(() => { if (cur?.state === 'running') drawNow(cur); }, DRAW_MS);

  async function start(spec) {
    let tuner;
    try {
      tuner = new rl.Tuner(spec);
    } catch (e) {
      form.showError(String(e?.message ?? e));
      emit({ state: 'invalid', message: String(e?.message ?? e) });
      return false;
    }
    form.clearErrors();
    if (cur?.state === 'running') cancel();
    cur?.tuner.free();
    const paths = tuner.params();
    const ranges = tuner.spec().params;
    const run = { spec, tuner, paths, state: 'running', output: null, t0: performance.now(), cancelled: false };
    cur = run;
    plots.setup(paths.map((path, k) => ({ path, label: label(path, ranges[k]), lo: ranges[k].range[0], hi: ranges[k].range[1], log: ranges[k].log })));
    cancelBtn.disabled = false;
    loadBtn.disabled = true;
    expOut.disabled = true;
    progress.hidden = false;
    progress.value = 0;
    const total = tuner.progress();
    status.textContent = `Running ${total.budget} evaluations (${total.runs_total} runs) on ${pool.size} worker${pool.size > 1 ? 's' : ''}…`;
    onStart?.();
    emit({ state: 'started', budget: total.budget, runs: total.runs_total });
    try {
      run.output = await runTuner(tuner, pool, (done, batch) => {
        if (cur !== run) return;
        if (!batch) loadBtn.disabled = !tuner.best();
        throttle.schedule();
        const p = tuner.progress();
        emit({ state: 'progress', evals: p.evals_done, budget: p.budget, runs: p.runs_total, done, ms: performance.now() - run.t0 });
      }, () => run.cancelled || cur !== run);
    } catch (e) {
      if (cur !== run) return true;
      run.state = e.cancelled ? 'cancelled' : 'failed';
      drawNow(run);
      cancelBtn.disabled = true;
      loadBtn.disabled = !tuner.best();
      const p = tuner.progress();
      const ms = performance.now() - run.t0;
      if (e.cancelled) {
        status.textContent = run.cancelled
          ? `Cancelled after ${p.evals_done} of ${p.budget} evaluations (${fixed(ms / 1000, 1)} s); what came back stays shown.`
          : `Stopped after ${p.evals_done} of ${p.budget} evaluations: the workers were given to another panel (one job at a time).`;
      } else {
        status.textContent = '';
        form.showError(String(e.message ?? e));
      }
      emit({ state: run.state, evals: p.evals_done, budget: p.budget, ms });
      return true;
    }
    if (cur !== run) return true;
    run.state = 'done';
    run.ms = performance.now() - run.t0;
    drawNow(run);
    cancelBtn.disabled = true;
    loadBtn.disabled = false;
    expOut.disabled = false;
    const out = run.output;
    status.textContent = `Done: ${out.history.length} evaluations (${tuner.progress().runs_total} runs) in ${fixed(run.ms / 1000, 2)} s; best: evaluation ${out.best.eval}, objective ${num(out.best.objective, 6)}, at ${Object.entries(out.best.values).map(([path, v]) => `${path} = ${num(v, 4)}`).join(', ')}.`;
    emit({ state: 'done', evals: out.history.length, ms: run.ms, best: out.best });
    return true;
  }

  function cancel() {
    if (cur?.state !== 'running') return false;
    cur.cancelled = true;
    pool.cancel();
    return true;
  }

  return { start, cancel, current: () => cur };
}
