// A small pool of module workers (created by boot.js) running simulations, one job per idle worker.
// A worker that fails (error / messageerror event, or a Wasm trap, which leaves its
// instance unusable) or does not answer within `timeoutMs` is terminated and replaced
// by `makeWorker()`; its job is rejected with a message. The longest run a config may
// ask for (3 million steps) takes a few seconds, so the default leaves a wide margin.
export class SimPool {
  constructor({ workers, makeWorker = null, timeoutMs = 60000 }) {
    this.makeWorker = makeWorker;
    this.timeoutMs = timeoutMs;
    this.module = null;
    this.restarts = 0;
    this.queue = [];
    this.nextId = 1;
    this.workers = workers.map((w) => this.attach(w));
  }

  attach(w) {
    const slot = { w, busy: null, ready: null, started: false, dead: false };
    slot.ready = new Promise((ok, fail) => { slot.onReady = ok; slot.onFail = fail; });
    slot.ready.catch(() => {}); // a replacement's failure is reported through its job
    w.onmessage = ({ data }) => this.receive(slot, data);
    w.onerror = (e) => {
      e.preventDefault?.();
      this.lost(slot, `simulation worker failed: ${e.message || 'could not start'}`);
    };
    w.onmessageerror = () => this.lost(slot, 'simulation worker sent a reply that could not be read');
    if (this.module) w.postMessage({ type: 'init', module: this.module });
    return slot;
  }

  /** Hands the compiled Wasm module to every worker; resolves when all are ready. */
  init(module) {
    this.module = module;
    for (const s of this.workers) s.w.postMessage({ type: 'init', module });
    return Promise.all(this.workers.map((s) => s.ready));
  }

  /** Ends a failed worker, replaces it (if it had started), rejects its job. */
  lost(slot, why) {
    if (slot.dead) return;
    slot.dead = true;
    clearTimeout(slot.timer);
    slot.w.onmessage = slot.w.onerror = slot.w.onmessageerror = null;
    slot.w.terminate();
    slot.onFail(new Error(why));
    const job = slot.busy;
    slot.busy = null;
    let msg = why;
    if (slot.started && this.makeWorker && this.module) {
      this.workers[this.workers.indexOf(slot)] = this.attach(this.makeWorker());
      this.restarts++;
      msg += '; the worker was restarted, the next change runs again';
    }
    job?.fail(new Error(msg));
    if (!this.workers.some((s) => !s.dead)) {
      for (const j of this.queue.splice(0)) j.fail(new Error(`${why}; no simulation worker is left: reload the page`));
    }
    this.pump();
  }

  receive(slot, data) {
    if (data.type === 'ready') {
      slot.started = true;
      return slot.onReady();
    }
    if (data.id === -1) return this.lost(slot, data.message);
    if (data.type === 'error' && data.trap) return this.lost(slot, `the simulation crashed (${data.message})`);
    const job = slot.busy;
    slot.busy = null;
    clearTimeout(slot.timer);
    if (job) {
      if (data.type === 'error') job.fail(new Error(data.message));
      else job.done(data);
    }
    this.pump();
  }

  pump() {
    for (const s of this.workers) {
      if (s.dead || s.busy || !this.queue.length) continue;
      const job = this.queue.shift();
      s.busy = job;
      const secs = this.timeoutMs / 1000;
      s.timer = setTimeout(() => this.lost(s, `the simulation worker did not answer within ${secs} s`), this.timeoutMs);
      s.w.postMessage(job.msg);
    }
  }

  /** Simulates `config`; resolves to the worker's result (columns as Float64Arrays). */
  run(ctl, config) {
    return this.job({ type: 'run', ctl, config });
  }

  /** Scenario G with each anti-saturation scheme (rl.antiWindupComparison()). */
  antiWindup() {
    return this.job({ type: 'antiwindup' }).then((r) => r.rows);
  }

  /** The trace as CSV (run.toCsv()). */
  csv(config) {
    return this.job({ type: 'export', format: 'csv', config }).then((r) => r.text);
  }

  job(msg) {
    return new Promise((done, fail) => {
      if (!this.workers.some((s) => !s.dead)) return fail(new Error('no simulation worker is left: reload the page'));
      this.queue.push({ msg: { ...msg, id: this.nextId++ }, done, fail });
      this.pump();
    });
  }
}
