// A small pool of module workers (created by boot.js) running simulations, one job per idle worker.
export class SimPool {
  constructor(workers) {
    this.workers = workers.map((w) => {
      const slot = { w, busy: null, ready: null };
      slot.ready = new Promise((ok, fail) => { slot.onReady = ok; slot.onFail = fail; });
      w.onmessage = ({ data }) => this.receive(slot, data);
      w.onerror = (e) => {
        const err = new Error(`simulation worker failed: ${e.message || 'could not start'}`);
        slot.onFail(err);
        if (slot.busy) { slot.busy.fail(err); slot.busy = null; }
      };
      return slot;
    });
    this.queue = [];
    this.nextId = 1;
  }

  /** Hands the compiled Wasm module to every worker; resolves when all are ready. */
  init(module) {
    for (const s of this.workers) s.w.postMessage({ type: 'init', module });
    return Promise.all(this.workers.map((s) => s.ready));
  }

  receive(slot, data) {
    if (data.type === 'ready') return slot.onReady();
    if (data.id === -1) return slot.onFail(new Error(data.message));
    const job = slot.busy;
    slot.busy = null;
    if (job) {
      if (data.type === 'error') job.fail(new Error(data.message));
      else job.done(data);
    }
    this.pump();
  }

  pump() {
    for (const s of this.workers) {
      if (s.busy || !this.queue.length) continue;
      const job = this.queue.shift();
      s.busy = job;
      s.w.postMessage(job.msg);
    }
  }

  /** Simulates `config`; resolves to the worker's result (columns as Float64Arrays). */
  run(ctl, config) {
    return this.job({ type: 'run', ctl, config });
  }

  /** The trace as CSV (run.toCsv()). */
  csv(config) {
    return this.job({ type: 'export', format: 'csv', config }).then((r) => r.text);
  }

  job(msg) {
    return new Promise((done, fail) => {
      this.queue.push({ msg: { ...msg, id: this.nextId++ }, done, fail });
      this.pump();
    });
  }
}
