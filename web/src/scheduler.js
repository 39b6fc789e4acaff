// Runs the selected controllers for the newest state. One batch (every selected
// controller) is in flight at most; while it runs only the newest request is
// kept. A controller whose run inputs did not change comes from its cache.
// frameThrottle: a draw in an animation frame at most every so often (the panels' progress).
import { clone, runKey } from './state.js';

export class Scheduler {
  /**
   * run(ctl, config) → Promise of the worker's result; configFor(config, ctl) → the
   * config that controller runs; controllers: the catalogue's ({ id, label, kind });
   * onOutcome({ gen, t0, messages, runs }) after each batch, where runs is what to
   * draw (null: keep what is shown).
   */
  constructor({ run, configFor, controllers, onOutcome }) {
    Object.assign(this, { run, configFor, onOutcome });
    this.presets = new Map(controllers.map((c) => [c.id, c]));
    this.gen = 0;
    this.inflight = false;
    this.pending = null;
    this.cache = new Map(); // ctl → { key, result }
    this.good = false; // a batch without failures has been drawn
  }

  /** A batch runs or waits. */
  get busy() {
    return this.inflight || !!this.pending;
  }

  request(config, ctl) {
    this.pending = { gen: ++this.gen, config: clone(config), ctl: [...ctl], t0: performance.now() };
    if (!this.inflight) this.next();
  }

  async next() {
    const req = this.pending;
    this.pending = null;
    this.inflight = true;
    let results;
    try {
      results = await Promise.all(req.ctl.map((ctl) => this.one(ctl, req.config)));
    } catch (e) { // never leave the page waiting: report and let the next change run
      results = req.ctl.map((ctl) => ({ ctl, label: this.presets.get(ctl).label, error: String(e?.message ?? e) }));
    }
    this.inflight = false;
    if (this.pending) this.next(); // start the newest request before drawing this one
    this.present(req, results);
  }

  one(ctl, base) {
    const { label, kind } = this.presets.get(ctl);
    const key = runKey(base, ctl, kind);
    const hit = this.cache.get(ctl);
    if (hit && hit.key === key) return hit.result;
    const config = this.configFor(base, ctl);
    return this.run(ctl, config).then(
      (r) => {
        const result = { ...r, ctl, label, config };
        this.cache.set(ctl, { key, result });
        return result;
      },
      (e) => ({ ctl, label, error: e.message }),
    );
  }

  present(req, results) {
    const messages = results.filter((r) => r.error).map((r) => `${r.label}: ${r.error}`);
    for (const { label, diverged: d } of results) {
      if (d) messages.push(`${label} diverged at t = ${Number(d.t.toPrecision(4))} s (step ${d.step}): ${d.reason}.`);
    }
    const bad = messages.length > 0;
    if (bad && this.good) messages.push('The plots and tables still show the last run that worked.');
    const ok = results.filter((r) => !r.error);
    const draw = (bad && this.good) || !ok.length ? null : ok;
    if (!bad) this.good = true;
    this.onOutcome({ gen: req.gen, t0: req.t0, messages, runs: draw });
  }
}

/**
 * Calls `draw()` in an animation frame, at most once per `everyMs` (the Study and
 * Tune panels' progress): schedule() while a call waits adds nothing; drawn() counts
 * a draw made directly; reset() lets the next one come at once.
 */
export function frameThrottle(draw, everyMs) {
  let pending = false;
  let last = -Infinity;
  return {
    schedule() {
      if (pending) return;
      pending = true;
      setTimeout(() => requestAnimationFrame(() => {
        pending = false;
        draw();
      }), Math.max(0, last + everyMs - performance.now()));
    },
    drawn() { last = performance.now(); },
    reset() { last = -Infinity; },
  };
}
