// The front end's core, one for the playground page (main.js) and for the
// <rotorlab-figure> elements of a course page (elements.js). startCore() takes the
// Wasm module and the workers from the caller's loader (loader.js; the page's is
// boot.js, started ahead of the module graph) and gives the Core: the
// catalogue and its figures, the preset defaults, the validation, the reading of an
// address or of attributes, the worker pool (with, for the element, one cache of
// runs keyed by config), the charts' shared state (charts.js ChartContext) and the
// views (views.js). Each Group it makes is one store (store.js) changed only by the
// actions below, one scheduler (scheduler.js), apply/set for a control's write and
// a posted or scripted `set`, waiters for the run a change starts, and the run
// details every embedder gets (the iframe's messages, the element's events).
// Nothing here lives at module level: all of it belongs to the Core or a Group.
import init, * as rl from '../pkg/rotorlab.js';
import { SimPool } from './sim.js';
import { Scheduler } from './scheduler.js';
import { createStore } from './store.js';
import { figureRegistry } from './figures.js';
import { ChartContext } from './charts.js';
import { el } from './controls.js';
import { applySet, applyWrite, clone, diffMemo, parseQuery, recordEveryFor } from './state.js';
import { primaryRun } from './readable.js';
import { makeView } from './views.js';

/**
 * The state of a Group (frozen; changed by its actions only).
 * @typedef {object} GroupState
 * @property {string} preset
 * @property {string[]} ctl the selected controllers, in the catalogue's order
 * @property {object} config the validated config (record_every follows dt)
 * @property {string} metric the metrics table's metric ('iae', …)
 * @property {{ url: string[], run: string[], link: string[] }} messages what the address or attributes, the last batch and a link's digest check say
 * @property {{ gen: number, t0: number, runs: object[] } | null} shown the runs drawn last
 */

/**
 * What every embedder gets for a drawn batch: a copy of the config and of the primary
 * run's results, and each run's.
 * @typedef {object} RunDetail
 * @property {object} config
 * @property {string} ctl the primary run's controller (readable.js primaryRun)
 * @property {object} metrics
 * @property {object|null} diverged
 * @property {string} digest
 * @property {{ ctl: string, metrics: object, diverged: object|null, digest: string }[]} runs
 */

/**
 * @typedef {object} Core
 * @property {typeof rl} rl the Wasm package, initialised
 * @property {object} cat the core's catalogue (rl.catalogue())
 * @property {object[]} figures the figures this page can show (figures.js)
 * @property {string[]} ids the controllers' ids
 * @property {string} version
 * @property {SimPool} pool
 * @property {Promise<void>} poolReady settles when every worker has its Wasm instance (or failed: onPoolError says so)
 * @property {Promise<WebAssembly.Module>} module the compiled Wasm (loader.js), for another pool
 * @property {() => Worker} makeWorker a worker running worker.js (loader.js)
 * @property {ChartContext} charts
 * @property {(preset: string) => object} presetDefaults a copy of the preset's config
 * @property {(preset: string) => object} presetBase the preset's config itself, frozen: to read, not to change
 * @property {(config: object, preset: string) => readonly [string, unknown][]} presetDiff state.js diff of a store's config against the preset's, once per config
 * @property {(config: object) => object} validate the core's effective config; throws with a message naming the field
 * @property {(query: string) => object} parse state.js parseQuery with this core's lists
 * @property {(ctl: string, config: object) => Promise<object>} run one simulation
 * @property {(initial: object, name?: string|null) => Group} group
 * @property {(def: object, ctx: object) => import('./views.js').View} view views.js makeView
 */

/** The runs' results without their traces (a copy). */
export const runResults = (runs) => structuredClone(runs.map(({ ctl, metrics, diverged, digest }) => ({ ctl, metrics, diverged, digest })));

/** The actions of a Group: each returns the fields of the state it changes. */
const actions = (core) => {
  const only = (ctl) => core.ids.filter((id) => ctl.includes(id));
  return {
    preset: (s, { preset }) => ({ preset, config: core.presetDefaults(preset) }),
    config: (s, { config }) => ({ config }), // validated by the caller (apply, set)
    controllers: (s, { ctl }) => ({ ctl: only(ctl) }),
    metric: (s, { metric }) => ({ metric }),
    // A run of the Study panel (study.js): its scenario, config and controllers.
    load: (s, { preset, config, ctl }) => ({ preset, config, ctl: only(ctl) }),
    dismiss: (s) => ({ messages: { ...s.messages, url: [] } }),
    note: (s, { text }) => ({ messages: { ...s.messages, url: [...s.messages.url, text] } }),
    link: (s, { text }) => ({ messages: { ...s.messages, link: [text] } }),
    // A batch finished (scheduler.js): its messages, and its runs when they are drawn.
    ran: (s, { gen, t0, messages, runs }) => ({ messages: { ...s.messages, run: messages }, ...(runs && { shown: { gen, t0, runs } }) }),
  };
};

/** One store and one scheduler: the page's state, or a group of <rotorlab-figure>s. */
export class Group {
  /**
   * @param {Core} core
   * @param {{ preset: string, ctl: string[], config: object, messages?: string[] }} initial and any other fields the page keeps
   * @param {string|null} name the element's group name (null: the page, or no group)
   */
  constructor(core, { messages = [], ...initial }, name = null) {
    this.core = core;
    this.name = name;
    const act = actions(core);
    /** @type {{ get: () => GroupState, dispatch: (a: object) => void, subscribe: Function }} */
    this.store = createStore((s, a) => act[a.type](s, a), { metric: 'iae', shown: null, ...initial, messages: { url: messages, run: [], link: [] } });
    this.scheduler = new Scheduler({
      run: (c, config) => core.run(c, config),
      configFor: rl.controllerConfig,
      controllers: core.cat.controllers,
      onOutcome: (o) => this.store.dispatch({ type: 'ran', ...o }),
    });
    this.waiting = []; // { gen, ok, fail }: waitRun() calls
    this.store.subscribe((s, prev, a) => {
      if (s.config !== prev.config || s.ctl !== prev.ctl) this.scheduler.request(s.config, s.ctl);
      if (a.type === 'ran') this.settle(s, a);
    });
    this.scheduler.request(initial.config, initial.ctl); // the workers start on it while the page is built
  }

  /** A copy of the config. */
  config() {
    return clone(this.store.get().config);
  }

  /** The detail of a drawn batch `runs` (a copy). @returns {RunDetail} */
  detail(runs, s = this.store.get()) {
    const r = primaryRun(runs);
    return { config: clone(s.config), ctl: r.ctl, metrics: structuredClone(r.metrics), diverged: structuredClone(r.diverged), digest: r.digest, runs: runResults(runs) };
  }

  /** The detail of what is drawn, if it is the newest request's; else null. */
  current() {
    const s = this.store.get();
    return s.shown && s.shown.gen === this.scheduler.gen ? this.detail(s.shown.runs, s) : null;
  }

  /** Resolves to the detail of the next batch drawn (the newest request's or later); rejects with its messages if it fails. */
  waitRun() {
    return new Promise((ok, fail) => this.waiting.push({ gen: this.scheduler.gen, ok, fail }));
  }

  settle(s, a) {
    for (const w of this.waiting.filter((x) => x.gen <= a.gen)) {
      this.waiting.splice(this.waiting.indexOf(w), 1);
      if (a.runs) w.ok(this.detail(a.runs, s));
      else w.fail(new Error(s.messages.run.join(' ')));
    }
  }

  /** A control's write: validated, then dispatched; returns the error message or null. */
  apply(write) {
    const { config, error } = applyWrite(this.store.get().config, write, this.core.validate);
    if (!error) this.store.dispatch({ type: 'config', config });
    return error ?? null;
  }

  /**
   * { path: value } read as the address's `set` (state.js applySet), all or nothing;
   * throws an Error naming the field, the value and what is allowed (and changes
   * nothing), else resolves to the detail of the re-simulation.
   * @returns {Promise<RunDetail>}
   */
  set(entries) {
    const config = applySet(this.store.get().config, entries, this.core.validate, { plantFields: this.core.cat.plant_fields });
    this.store.dispatch({ type: 'config', config });
    return this.waitRun();
  }
}

const deepFreeze = (o) => {
  if (o && typeof o === 'object' && !Object.isFrozen(o)) for (const v of Object.values(Object.freeze(o))) deepFreeze(v);
  return o;
};

/** @implements {Core} */
class CoreImpl {
  constructor(pool, loader, { pageFigures, cacheRuns }) {
    this.rl = rl;
    this.pool = pool;
    this.cat = rl.catalogue();
    this.ids = this.cat.controllers.map((c) => c.id);
    // The theory figures need the page's theory run: a <rotorlab-figure> shows the others.
    this.figures = figureRegistry(this.cat).filter((f) => pageFigures || !f.page);
    this.version = rl.version();
    this.charts = new ChartContext();
    this.module = loader.module; // for another pool (study.js)
    this.makeWorker = loader.makeWorker;
    this.presetCache = new Map();
    this.runs = new Map(); // JSON of a run's config → Promise of its result (cacheRuns > 0)
    this.cacheRuns = cacheRuns;
    this.validate = (c) => rl.effectiveConfig(c, undefined);
    const diff = diffMemo();
    this.presetDiff = (config, preset) => diff(config, this.presetBase(preset));
  }

  presetDefaults(p) {
    return clone(this.presetBase(p));
  }

  presetBase(p) {
    if (!this.presetCache.has(p)) {
      const c = rl.defaultConfig(p, 'proposed');
      c.record_every = recordEveryFor(c.dt);
      this.presetCache.set(p, deepFreeze(c));
    }
    return this.presetCache.get(p);
  }

  parse(query) {
    return parseQuery(query, {
      presets: this.cat.scenarios.map((s) => s.id), controllers: this.ids, figures: this.figures.map((f) => f.id),
      defaults: (p) => this.presetDefaults(p), validate: this.validate, plantFields: this.cat.plant_fields,
    });
  }

  /** One simulation per distinct config (with cacheRuns), whichever group asks. */
  run(ctl, config) {
    if (!this.cacheRuns) return this.pool.run(ctl, config);
    const key = JSON.stringify(config);
    let p = this.runs.get(key);
    if (!p) {
      p = this.pool.run(ctl, config);
      this.runs.set(key, p);
      p.catch(() => this.runs.delete(key));
      if (this.runs.size > this.cacheRuns) this.runs.delete(this.runs.keys().next().value);
    }
    return p;
  }

  group(initial, name = null) {
    return new Group(this, initial, name);
  }

  view(def, ctx) {
    return makeView(def, { core: this, ...ctx });
  }
}

/**
 * Starts the core: the pool at once, on the loader's workers (already starting), then
 * the Wasm. loader: what loader.js startLoader() gives (the page's: boot.js);
 * pageFigures: the page's theory figures too; cacheRuns: results kept by config (0:
 * none; the page's scheduler keeps one per controller); onPoolError(e) if a worker
 * cannot start (a worker that fails later reports through its job).
 * @param {{ loader: ReturnType<typeof import('./loader.js').startLoader>, pageFigures?: boolean, cacheRuns?: number, onPoolError?: (e: Error) => void }} options
 * @returns {{ pool: SimPool, ready: Promise<Core> }}
 */
export function startCore({ loader, pageFigures = false, cacheRuns = 0, onPoolError = () => {} }) {
  const pool = new SimPool({ workers: loader.workers, makeWorker: loader.makeWorker });
  const ready = (async () => {
    const module = await loader.module;
    await init({ module_or_path: module });
    const poolReady = pool.init(module);
    poolReady.catch(onPoolError);
    const core = new CoreImpl(pool, loader, { pageFigures, cacheRuns });
    core.poolReady = poolReady.then(() => {}, () => {});
    return core;
  })();
  return { pool, ready };
}

/**
 * Shows `messages` in `box`: the address's or the attributes' (with a Dismiss button
 * when `dismiss` is given), the link check's (ok when it reproduced) and the last batch's.
 */
export function renderMessages(box, { url = [], run = [], link = [] }, dismiss = null) {
  const all = [...link.map((t) => [t.startsWith('Reproduced') ? 'ok' : 'url', t]), ...url.map((t) => ['url', t]), ...run.map((t) => ['run', t])];
  box.replaceChildren(...all.map(([k, t]) => el('p', { class: `msg msg-${k}`, text: t })));
  if (url.length && dismiss) {
    const b = el('button', { type: 'button', class: 'small', text: 'Dismiss address messages' });
    b.addEventListener('click', dismiss);
    box.append(b);
  }
  box.hidden = all.length === 0;
}
