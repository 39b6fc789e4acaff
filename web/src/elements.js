// The app behind <rotorlab-figure> (rotorlab-embed.js): one Wasm module, one worker
// pool and one cache of runs, keyed by the config each controller runs, for the whole
// page; so figures with the same config share runs even across groups. Figures with
// the same `group` share one store (config, controllers, results) and one scheduler:
// a control moved in one re-simulates once and redraws them all. Everything a page
// writes in an attribute is read as the address is (state.js parseQuery, applySet).
import init, * as rl from '../pkg/rotorlab.js';
import { SimPool } from './sim.js';
import { Scheduler } from './scheduler.js';
import { createStore } from './store.js';
import { figureRegistry } from './figures.js';
import { Figure, makeLazy } from './charts.js';
import { PathView } from './path3d.js';
import { Controls, el } from './controls.js';
import { renderMetrics } from './metrics.js';
import { applySet, applyWrite, clone, parseQuery, quote, recordEveryFor } from './state.js';
import { checkControls, makeControl } from './controlspecs.js';
import { primaryRun, summarize } from './readable.js';

const here = import.meta.url;
const wasmUrl = new URL('../pkg/rotorlab_bg.wasm', here);
const workerUrl = new URL('./worker.js', here);
const STYLES = ['../vendor/uPlot.min.css', '../style.css'].map((f) => new URL(f, here).href);
const MAX_RUNS = 40; // cached results (about 1.5 MB each at the default trace)

// A worker must come from the page's origin: from another one, a one-line module of
// the page's own (a Blob) imports the real worker (served with CORS).
function makeWorker() {
  if (workerUrl.origin === location.origin) return new Worker(workerUrl, { type: 'module' });
  const src = `import ${JSON.stringify(workerUrl.href)};`;
  return new Worker(URL.createObjectURL(new Blob([src], { type: 'text/javascript' })), { type: 'module' });
}

async function compile() {
  try {
    return await WebAssembly.compileStreaming(fetch(wasmUrl)).catch(async (e) => {
      if (e instanceof WebAssembly.CompileError) throw e;
      const r = await fetch(wasmUrl); // a server without application/wasm: compile from the bytes
      if (!r.ok) throw new Error(`could not load ${wasmUrl.href} (HTTP ${r.status})`);
      return WebAssembly.compile(await r.arrayBuffer());
    });
  } catch (e) {
    if (e instanceof WebAssembly.CompileError) {
      throw new Error('this browser does not run WebAssembly SIMD, which rotorlab needs: use Chrome or Edge 91, Firefox 89, Safari 16.4 or later');
    }
    throw e;
  }
}

/** Starts the one app of the page. */
export async function start() {
  const module = await compile();
  await init({ module_or_path: module });
  const size = Math.max(1, Math.min(4, navigator.hardwareConcurrency || 2));
  const pool = new SimPool({ workers: Array.from({ length: size }, makeWorker), makeWorker });
  pool.init(module).catch(() => {}); // a worker that fails reports through its job
  return new App(pool);
}

class App {
  constructor(pool) {
    this.pool = pool;
    this.cat = rl.catalogue();
    this.figures = figureRegistry(this.cat).filter((f) => !f.page); // the theory figures need the page's theory run
    this.groups = new Map();
    this.runs = new Map(); // JSON of a run's config → Promise of its result
    this.anon = 0;
    this.presetCache = new Map();
    this.validate = (c) => rl.effectiveConfig(c, undefined);
  }

  presetDefaults(p) {
    if (!this.presetCache.has(p)) {
      const c = rl.defaultConfig(p, 'proposed');
      c.record_every = recordEveryFor(c.dt);
      this.presetCache.set(p, c);
    }
    return clone(this.presetCache.get(p));
  }

  /** One simulation per distinct config, whichever group asks. */
  run(ctl, config) {
    const key = JSON.stringify(config);
    let p = this.runs.get(key);
    if (!p) {
      p = this.pool.run(ctl, config);
      this.runs.set(key, p);
      p.catch(() => this.runs.delete(key));
      if (this.runs.size > MAX_RUNS) this.runs.delete(this.runs.keys().next().value);
    }
    return p;
  }

  /** parseQuery over element attributes (named as the element names them). */
  parse(attrs) {
    const q = new URLSearchParams();
    for (const [attr, param] of [['preset', 'preset'], ['controllers', 'ctl'], ['set', 'set'], ['fig', 'fig']]) {
      if (attrs[attr] != null) q.set(param, attrs[attr]);
    }
    const out = parseQuery('?' + q, {
      presets: this.cat.scenarios.map((s) => s.id), controllers: this.cat.controllers.map((c) => c.id),
      figures: this.figures.map((f) => f.id), defaults: (p) => this.presetDefaults(p), validate: this.validate, plantFields: this.cat.plant_fields,
    });
    out.messages = out.messages.map((m) => m.replace(/^ctl:/, 'controllers:'));
    return out;
  }

  /** Makes `host` (a <rotorlab-figure>) a view of its group; returns the view. */
  attach(host) {
    const name = host.getAttribute('group') || `\u0000${++this.anon}`; // no group: a group of its own
    let group = this.groups.get(name);
    const notes = [];
    if (!group) {
      group = new Group(this, name, host);
      this.groups.set(name, group);
    } else {
      const differ = ['preset', 'controllers', 'set'].filter((a) => host.getAttribute(a) !== null && host.getAttribute(a) !== group.first[a]);
      if (differ.length) notes.push(`${differ.join(', ')}: group ${quote(name)} takes these from its first figure; this figure's are ignored.`);
    }
    return new View(this, host, group, notes);
  }
}

const attrsOf = (host) => Object.fromEntries(['preset', 'controllers', 'set', 'fig'].map((a) => [a, host.getAttribute(a)]));

class Group {
  constructor(app, name, host) {
    this.app = app;
    this.name = name;
    this.first = attrsOf(host);
    const { preset, ctl, config, messages } = app.parse({ ...this.first, fig: null });
    this.messages = messages; // shown by the first figure
    this.views = new Set();
    this.waiting = []; // set() calls: { gen, ok, fail }
    const ids = app.cat.controllers.map((c) => c.id);
    const act = {
      preset: (s, { preset: p }) => ({ preset: p, config: app.presetDefaults(p) }),
      config: (s, { config: c }) => ({ config: c }),
      controllers: (s, { ctl: c }) => ({ ctl: ids.filter((id) => c.includes(id)) }),
      ran: (s, { messages: m, runs, gen }) => ({ run: m, ...(runs && { shown: { gen, runs } }) }),
    };
    this.store = createStore((s, a) => act[a.type](s, a), { preset, ctl, config, run: [], shown: null });
    this.scheduler = new Scheduler({
      run: (c, cfg) => app.run(c, cfg),
      configFor: rl.controllerConfig,
      controllers: app.cat.controllers,
      onOutcome: (o) => this.store.dispatch({ type: 'ran', ...o }),
    });
    this.store.subscribe((s, prev, a) => {
      if (s.config !== prev.config || s.ctl !== prev.ctl) this.scheduler.request(s.config, s.ctl);
      if (a.type === 'preset' || a.type === 'config' || a.type === 'controllers') for (const v of this.views) v.sync(s, a);
      if (a.type === 'ran') this.ran(s, a);
    });
    this.scheduler.request(config, ctl);
  }

  config() {
    return clone(this.store.get().config);
  }

  detail(s, runs) {
    const r = primaryRun(runs);
    return structuredClone({
      group: this.name.startsWith('\u0000') ? null : this.name, config: s.config, ctl: r.ctl, metrics: r.metrics, diverged: r.diverged, digest: r.digest,
      runs: runs.map(({ ctl, metrics, diverged, digest }) => ({ ctl, metrics, diverged, digest })),
    });
  }

  ran(s, a) {
    for (const v of this.views) v.ran(s, a);
    for (const w of this.waiting.filter((x) => x.gen <= a.gen)) {
      this.waiting.splice(this.waiting.indexOf(w), 1);
      if (a.runs) w.ok(this.detail(s, a.runs));
      else w.fail(new Error(s.run.join(' ')));
    }
  }

  /** A control's write; returns the error message or null. */
  apply(write) {
    const { config, error } = applyWrite(this.store.get().config, write, this.app.validate);
    if (!error) this.store.dispatch({ type: 'config', config });
    return error ?? null;
  }

  /** { path: value } read as the address's `set`; resolves to the run's detail. */
  set(entries) {
    const config = applySet(this.store.get().config, entries, this.app.validate, { plantFields: this.app.cat.plant_fields });
    return new Promise((ok, fail) => {
      this.store.dispatch({ type: 'config', config });
      this.waiting.push({ gen: this.scheduler.gen, ok, fail });
    });
  }
}

const intAttr = (host, name, lo, hi, def) => {
  const raw = host.getAttribute(name);
  if (raw === null) return { value: def };
  const n = Number(raw.trim().replace(/px$/, ''));
  if (raw.trim() === '' || !Number.isInteger(n) || n < lo || n > hi) {
    return { value: def, message: `${name}: ${quote(raw)} is not a whole number of pixels from ${lo} to ${hi}; using ${def}.` };
  }
  return { value: n };
};

class View {
  constructor(app, host, group, notes) {
    this.app = app;
    this.host = host;
    this.group = group;
    const { cat } = app;
    const messages = [...notes];
    if (group.views.size === 0) messages.push(...group.messages);
    const { fig: figId, messages: figMessages } = app.parse({ fig: host.getAttribute('fig') });
    messages.push(...figMessages);
    const def = app.figures.find((f) => f.id === (figId ?? app.figures[0].id));
    const height = intAttr(host, 'height', 100, 2000, def.view === 'path' ? 380 : def.charts ? 170 * def.charts.length : 300);
    if (height.message) messages.push(height.message);
    const ids = [];
    for (const id of (host.getAttribute('controls') ?? '').split(/[\s,]+/).filter(Boolean)) {
      try {
        checkControls([id], cat, ['preset', 'controllers']);
        if (!ids.includes(id)) ids.push(id);
      } catch (e) {
        messages.push(`${e.message}; ignored.`);
      }
    }

    const root = host.shadowRoot;
    const styles = STYLES.map((href) => el('link', { rel: 'stylesheet', href }));
    this.box = el('div', { class: 'messages', role: 'status', 'aria-live': 'polite' });
    this.notes = messages;
    this.controls = new Controls({ config: () => group.store.get().config, apply: (write) => group.apply(write), axes: cat.axes, caps: cat.caps });
    const bar = el('div', { class: 'rl-controls' });
    for (const id of ids) bar.append(this.control(id));
    const figs = el('div', { class: 'figures' });
    const describe = (runs) => summarize(def.id, runs, cat);
    if (def.view === 'time') {
      this.view = new Figure(def, figs, { height: Math.max(80, Math.floor(height.value / def.charts.length)), sync: `rotorlab-${group.name}`, describe });
    } else if (def.view === 'path') {
      this.view = new PathView(def, figs, { describe });
      this.view.height = height.value;
    } else {
      const body = el('div');
      const section = el('section', { class: 'figure', 'aria-labelledby': 'fig-metrics-title' }, el('h2', { id: 'fig-metrics-title', text: def.title }), body);
      figs.append(section);
      this.view = makeLazy({
        el: section,
        update: (runs) => renderMetrics(body, { runs, table: rl.referenceTable(group.store.get().preset), metric: 'iae', preset: group.store.get().preset, axes: cat.axes }),
      });
    }
    const wrap = el('div', { class: 'rl-element' }, this.box, ...(ids.length ? [bar] : []), figs);
    root.replaceChildren(...styles, wrap);
    this.renderMessages([]);
    this.controls.sync(group.store.get().config);
    group.views.add(this);
    const s = group.store.get();
    if (s.shown) this.ran(s, { type: 'ran', gen: s.shown.gen, runs: s.shown.runs, messages: s.run });
  }

  control(id) {
    const { store } = this.group;
    const { cat } = this.app;
    const p = 'rl-';
    if (id === 'preset') {
      const sel = el('select', { id: `${p}preset` }, ...cat.scenarios.map((s) => el('option', { value: s.id, text: `${s.id}: ${s.title}` })));
      sel.value = store.get().preset;
      sel.addEventListener('change', () => store.dispatch({ type: 'preset', preset: sel.value }));
      this.presetSel = sel;
      return el('div', { class: 'ctl-row select' }, el('label', { for: sel.id, text: 'Preset', class: 'ctl-label' }), sel);
    }
    if (id === 'controllers') {
      const fs = el('fieldset', { class: 'controllers' }, el('legend', { text: 'Controllers' }));
      this.boxes = cat.controllers.map((c) => {
        const box = el('input', { type: 'checkbox', id: `${p}ctl-${c.id}`, checked: store.get().ctl.includes(c.id) });
        box.addEventListener('change', () => {
          const { ctl } = store.get();
          const next = box.checked ? [...ctl, c.id] : ctl.filter((x) => x !== c.id);
          if (next.length) store.dispatch({ type: 'controllers', ctl: next });
          else box.checked = true; // keep at least one
        });
        box.dataset.ctl = c.id;
        fs.append(el('div', { class: 'ctl-row check' }, box, el('label', { for: box.id, text: c.label })));
        return box;
      });
      return fs;
    }
    return makeControl(this.controls, id, cat, p).row;
  }

  /** Another figure of the group (or this one) changed the state: follow it. */
  sync(s) {
    this.controls.sync(s.config);
    if (this.presetSel) this.presetSel.value = s.preset;
    for (const b of this.boxes ?? []) b.checked = s.ctl.includes(b.dataset.ctl);
  }

  renderMessages(run) {
    const all = [...this.notes.map((t) => ['url', t]), ...run.map((t) => ['run', t])];
    this.box.replaceChildren(...all.map(([k, t]) => el('p', { class: `msg msg-${k}`, text: t })));
    this.box.hidden = all.length === 0;
  }

  ran(s, a) {
    this.renderMessages(s.run);
    if (!a.runs) return;
    this.view.setRuns(a.runs);
    this.host.dataset.gen = String(a.gen);
    this.host.dispatchEvent(new CustomEvent('rotorlab-run', { detail: this.group.detail(s, a.runs), bubbles: true, composed: true }));
  }
}
