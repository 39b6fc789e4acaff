// The Study panel's own pool of workers (worker.js, its `study` messages), apart from
// the main figures' pool (sim.js): a study never queues the main re-simulation behind
// its chunks. One worker per core (navigator.hardwareConcurrency); each takes chunks of
// run indices and answers with their rows (metrics only). Chunks start small (the first
// cells come back at once) and grow to about `chunkMs` of work each. While the main
// figures re-simulate (`yieldTo()` true) no new chunk is handed out, so the page's own
// runs get the cores first. cancel() terminates the workers: nothing more arrives, and
// fresh workers are started for the next study. Each study (each spec object) has a
// key; a worker plans a key's study once (a StudyPlan) and keeps it for its chunks.
// runConfigs() runs a list of full configs the same way (the Tune panel's batches).
// A worker that does not start, or does not answer a chunk or a call, within
// `timeoutMs` (a chunk is about `chunkMs` of work, one run at least: a few seconds at
// most) stops the running job (a study, a batch) and the waiting calls with a message;
// the workers are ended, and the next run starts a fresh set.
export class StudyPool {
  /** makeWorker() → a Worker running worker.js; module: Promise of the compiled Wasm module. */
  constructor({ makeWorker, module, size = navigator.hardwareConcurrency || 2, chunkMs = 100, yieldTo = () => false, timeoutMs = 60000 }) {
    Object.assign(this, { makeWorker, module, chunkMs, yieldTo, timeoutMs });
    this.size = Math.max(1, Math.min(16, size));
    this.slots = [];
    this.nextId = 1;
    this.job = null; // the study being run
    this.keys = new WeakMap(); // spec → its key
    this.nextKey = 1;
  }

  /** The key of `spec` (the same object: the same key). */
  keyOf(spec) {
    if (!this.keys.has(spec)) this.keys.set(spec, this.nextKey++);
    return this.keys.get(spec);
  }

  /** Starts (or returns) the workers; resolves when all are ready. A set that fails to start is ended. */
  async warm() {
    if (!this.slots.length) {
      const module = await this.module;
      // Another caller may have started them while the module was awaited (cancel()'s
      // warm and the next run's): a second set would never be ended.
      if (!this.slots.length) this.slots = Array.from({ length: this.size }, () => this.spawn(module));
    }
    const set = this.slots;
    return Promise.all(set.map((s) => s.ready)).catch((e) => {
      if (this.slots === set) this.terminate(e.message); // the next run starts a fresh set
      throw e;
    });
  }

  spawn(module) {
    const w = this.makeWorker();
    const slot = { w, busy: null };
    slot.ready = new Promise((ok, fail) => {
      slot.notReady = fail;
      w.onmessage = ({ data }) => {
        if (data.type === 'ready') return clearTimeout(slot.startTimer), ok();
        if (data.id === -1) return clearTimeout(slot.startTimer), fail(new Error(data.message));
        this.receive(slot, data);
      };
      w.onerror = (e) => {
        e.preventDefault?.();
        fail(new Error(`study worker failed: ${e.message || 'could not start'}`));
        this.failed(slot, `study worker failed: ${e.message || 'could not start'}`);
      };
      w.onmessageerror = () => this.failed(slot, 'a study worker sent a reply that could not be read');
    });
    slot.ready.catch(() => {});
    slot.startTimer = this.watchdog(slot, 'start');
    w.postMessage({ type: 'init', module });
    return slot;
  }

  /** The watchdog of what `slot` was just given (`what`: 'start', 'chunk' or 'call'): cleared by its answer. */
  watchdog(slot, what) {
    return setTimeout(() => this.stalled(slot, what), this.timeoutMs);
  }

  /** `slot` did not answer in time: the running job (a study, a batch) and the waiting calls stop with a message, and the workers end. */
  stalled(slot, what) {
    if (!this.slots.includes(slot)) return;
    const why = `a study worker did not ${what === 'start' ? 'start' : 'answer'} within ${this.timeoutMs / 1000} s`;
    slot.notReady(new Error(why)); // nothing once it was ready
    this.stop(`${why}; stopped, and the workers ended (the next run starts fresh ones)`);
  }

  /** Ends the workers; the waiting calls and the running job fail with `why`. */
  stop(why) {
    this.terminate(why);
    this.finish(new Error(why));
  }

  /** Whether a call waits on `slot`. */
  hasCall(slot) {
    return [...(this.calls?.values() ?? [])].some((c) => c.slot === slot);
  }

  /** Ends every worker now (pending and running chunks are dropped; waiting calls fail with `why`). */
  terminate(why = 'cancelled') {
    for (const s of this.slots) {
      clearTimeout(s.startTimer);
      clearTimeout(s.busy?.timer);
      s.w.onmessage = s.w.onerror = s.w.onmessageerror = null;
      s.w.terminate();
    }
    this.slots = [];
    for (const c of this.calls?.values() ?? []) {
      clearTimeout(c.timer);
      c.fail(new Error(why));
    }
    this.calls?.clear();
  }

  /**
   * Runs every index of `spec` (`total` runs): onRows(rows) per chunk, in any order;
   * resolves when all are in, rejects on the first error. One study at a time.
   */
  run(spec, total, onRows) {
    this.cancel();
    return new Promise((done, fail) => {
      const job = { spec, total, next: 0, left: total, onRows, done, fail, msPerRun: null, first: true };
      this.job = job;
      this.warm().then(() => this.job === job && this.pump(), (e) => this.job === job && this.finish(e));
    });
  }

  /** Stops the running study at once: its workers end (a fresh set is started for the next). */
  cancel() {
    const job = this.job;
    if (!job) return false;
    this.job = null;
    clearTimeout(this.retry);
    const busy = this.slots.some((s) => s.busy);
    if (busy) this.terminate();
    else for (const s of this.slots) s.busy = null;
    job.fail(Object.assign(new Error('cancelled'), { cancelled: true }));
    if (busy) this.warm().catch(() => {}); // warm again in the background
    return true;
  }

  finish(err) {
    const job = this.job;
    if (!job) return;
    this.job = null;
    if (err) job.fail(err);
    else job.done();
  }

  chunkSize(job) {
    if (job.configs) return Math.max(1, Math.min(this.sizeOf(job), Math.ceil((job.total - job.next) / this.size)));
    return this.sizeOf(job);
  }

  sizeOf(job) {
    if (job.msPerRun === null) return 2; // the first chunks: small, so that cells appear at once
    return Math.max(1, Math.min(64, Math.round(this.chunkMs / Math.max(0.05, job.msPerRun))));
  }

  /**
   * Runs a list of full configs (metrics only: worker.js's `outcomes`, rl.runOutcome
   * each) as run() runs a study's indices, the same chunks, yielding and cancel; a
   * list shorter than the workers' chunks is split over them. onChunk(outcomes, from)
   * per chunk, in any order; resolves with every { metrics, diverged } in the
   * configs' order (a tune's batch, told to its Tuner in that order). One job at a
   * time, a study or a list: starting one cancels the other.
   */
  runConfigs(configs, onChunk = () => {}) {
    this.cancel();
    const out = new Array(configs.length);
    if (!configs.length) return Promise.resolve(out);
    return new Promise((done, fail) => {
      const onRows = (outcomes, from) => {
        outcomes.forEach((o, i) => { out[from + i] = o; });
        onChunk(outcomes, from);
      };
      const job = { configs, total: configs.length, next: 0, left: configs.length, onRows, done: () => { this.configMs = job.msPerRun; done(out); }, fail, msPerRun: this.configMs ?? null };
      this.job = job;
      this.warm().then(() => this.job === job && this.pump(), (e) => this.job === job && this.finish(e));
    });
  }

  pump() {
    const job = this.job;
    if (!job) return;
    if (job.next < job.total && this.yieldTo()) {
      clearTimeout(this.retry);
      this.retry = setTimeout(() => this.pump(), 15);
      return;
    }
    for (const s of this.slots) {
      if (s.busy || job.next >= job.total) continue;
      const from = job.next;
      const to = Math.min(job.total, from + this.chunkSize(job));
      job.next = to;
      s.busy = { id: this.nextId++, from, to, job, timer: this.watchdog(s, 'chunk') };
      if (job.configs) s.w.postMessage({ type: 'study', op: 'outcomes', id: s.busy.id, configs: job.configs.slice(from, to) });
      else s.w.postMessage({ type: 'study', op: 'rows', id: s.busy.id, key: this.keyOf(job.spec), spec: job.spec, from, to });
    }
  }

  receive(slot, data) {
    const chunk = slot.busy;
    if (chunk?.id !== data.id) {
      const call = this.calls?.get(data.id);
      if (call) {
        this.calls.delete(data.id);
        clearTimeout(call.timer);
        if (data.type === 'error') call.fail(new Error(data.message));
        else call.done(data.result);
      }
      return;
    }
    slot.busy = null;
    clearTimeout(chunk.timer);
    const job = chunk.job;
    if (job !== this.job) return this.pump(); // a previous job's chunk: this worker is free for the current one
    if (data.type === 'error') return this.finish(new Error(data.message));
    const n = chunk.to - chunk.from;
    const per = data.ms / n;
    job.msPerRun = job.msPerRun === null ? per : 0.7 * job.msPerRun + 0.3 * per;
    job.left -= n;
    job.onRows(data.result, chunk.from);
    if (job.left === 0) return this.finish(null);
    this.pump();
  }

  /** `slot`'s worker failed: if it had a chunk of the running job or a call, all stop with `why` (a start's failure: warm() rejects). */
  failed(slot, why) {
    clearTimeout(slot.startTimer);
    if (!this.slots.includes(slot)) return;
    if ((slot.busy && slot.busy.job === this.job) || this.hasCall(slot)) this.stop(why);
  }

  /** One call on an idle worker (op 'summary' | 'output' | 'csv'); resolves to its result. */
  async call(op, spec, rows) {
    await this.warm();
    this.calls ??= new Map();
    const slot = this.slots.find((s) => !s.busy && !this.hasCall(s)) ?? this.slots[0];
    const id = this.nextId++;
    return new Promise((done, fail) => {
      this.calls.set(id, { done, fail, slot, timer: this.watchdog(slot, 'call') });
      slot.w.postMessage({ type: 'study', op, id, key: this.keyOf(spec), spec, rows });
    });
  }
}
