// Running a study: the core plans it first (a StudyPlan: every path and value
// checked, the page's cap, before anything starts), then its pool of workers
// (studypool.js) runs the indices in chunks. The plots and the status line follow
// the chunks at most every DRAW_MS; cancel stops the workers at once, and what came
// back stays shown. Each step is told on window as `rotorlab:study` (see docs/playground.md).
import * as rl from '../pkg/rotorlab.js';
import { fixed } from './format.js';
import { cellRuns } from './studyresults.js';
import { frameThrottle } from './scheduler.js';

// While a study runs, its chunks arrive about 20 times a second; the plots and the
// status line follow at most every DRAW_MS (the first chunk at once). On two cores the
// main thread's drawing takes time from the workers: drawing every chunk cost about
// 2 s of main-thread time over the 441-run sweep, at this pace about 0.8 s.
const DRAW_MS = 250;

/**
 * The panel's runs. pool: a StudyPool; form: buildForm's parts (status, buttons,
 * showError, clearErrors); results: buildResults' { setup, draw, wins }; emit(detail)
 * dispatches `rotorlab:study`; onStart() after a study has started (the address).
 * Returns { start(spec) → Promise<boolean> (false: refused), cancel(), current() →
 * the StudyRun shown, or null }.
 */
export function studyRunner({ pool, form, results, emit, onStart }) {
  const { status, cancelBtn, expCsv, expOut } = form;
  /** @type {import('./studyresults.js').StudyRun | null} */
  let cur = null;
  const throttle = frameThrottle(() => {
    const run = cur; // the study running now (a new one may have started meanwhile)
    if (run?.state !== 'running') return;
    throttle.drawn();
    status.textContent = `Running: ${run.done} of ${run.info.runs} runs…`;
    results.draw(run);
  }, DRAW_MS);

  async function start(spec) {
    let plan;
    try {
      plan = new rl.StudyPlan(spec);
    } catch (e) {
      form.showError(String(e?.message ?? e));
      emit({ state: 'invalid', message: String(e?.message ?? e) });
      return false;
    }
    form.clearErrors();
    const prev = cur;
    if (prev?.state === 'running') pool.cancel();
    const info = plan.info();
    cur = { spec, plan, info, runsOf: cellRuns(plan, info), rows: new Array(info.runs), done: 0, t0: performance.now(), state: 'running', summary: null, firstMs: null };
    prev?.plan.free(); // nothing reads the previous study's plan any more: its plots are replaced next
    const run = cur;
    throttle.reset();
    results.setup(run);
    cancelBtn.disabled = false;
    expCsv.disabled = expOut.disabled = true;
    results.wins(run);
    status.textContent = `Running ${info.runs} runs on ${pool.size} worker${pool.size > 1 ? 's' : ''}…`;
    onStart?.();
    emit({ state: 'started', runs: info.runs, done: 0, ms: 0 });
    try {
      await pool.run(spec, info.runs, (rows) => {
        if (cur !== run) return;
        for (const r of rows) run.rows[r.index] = r;
        run.done += rows.length;
        run.firstMs ??= performance.now() - run.t0;
        throttle.schedule();
        emit({ state: 'progress', runs: info.runs, done: run.done, ms: performance.now() - run.t0 });
      });
    } catch (e) {
      if (cur !== run) return true;
      run.state = e.cancelled ? 'cancelled' : 'failed';
      results.draw(run); // the rows that came back since the last throttled draw
      cancelBtn.disabled = true;
      const ms = performance.now() - run.t0;
      status.textContent = e.cancelled ? `Cancelled after ${run.done} of ${info.runs} runs (${fixed(ms / 1000, 1)} s); what came back stays shown.` : '';
      if (!e.cancelled) form.showError(String(e.message));
      emit({ state: run.state, runs: info.runs, done: run.done, ms });
      return true;
    }
    if (cur !== run) return true;
    run.state = 'done';
    run.ms = performance.now() - run.t0;
    cancelBtn.disabled = true;
    results.draw(run);
    const ndiv = run.rows.filter((r) => r.diverged).length;
    status.textContent = `Done: ${info.runs} runs in ${fixed(run.ms / 1000, 2)} s (first cells after ${fixed(run.firstMs / 1000, 2)} s)${ndiv ? `; ${ndiv} diverged (marked ×)` : ''}.`;
    emit({ state: 'done', runs: info.runs, done: run.done, ms: run.ms, first_ms: run.firstMs });
    expCsv.disabled = expOut.disabled = false;
    if (info.draws > 1 || info.controllers.length > 1) {
      try {
        run.summary = await pool.call('summary', spec, run.rows);
        if (cur === run) { results.draw(run); results.wins(run); emit({ state: 'summary', runs: info.runs }); }
      } catch (e) {
        if (cur === run) form.showError(`summary: ${e.message}`);
      }
    }
    return true;
  }

  return {
    start,
    cancel: () => (cur?.state === 'running' ? pool.cancel() : false),
    current: () => cur,
  };
}
