// The app behind <rotorlab-figure> (rotorlab-embed.js), on the front end's core
// (core.js): one Wasm module, one worker pool and one cache of runs, keyed by the
// config each controller runs, for the whole page; so figures with the same config
// share runs even across groups. Figures with the same `group` share one of the
// core's Groups (store, scheduler, apply and set): a control moved in one
// re-simulates once and redraws them all. Everything a page writes in an attribute is
// read as the address is (state.js parseQuery, applySet). Its loader (loader.js), Wasm
// and styles are found beside these modules, or under the `base` that
// rotorlab-embed.js's configure() was given.
import { Controls, el } from './controls.js';
import { renderMessages, startCore } from './core.js';
import { startLoader } from './loader.js';
import { quote } from './state.js';
import { checkControls, makeControl } from './controlspecs.js';
import { controllerPicker } from './picker.js';

const MAX_RUNS = 40; // cached results (about 1.5 MB each at the default trace)

/** The style sheets of a figure's shadow root: beside these modules (the literal
 * forms a bundler follows), or under `base`. */
const stylesOf = (base) => (base
  ? [new URL('vendor/uPlot.min.css', base), new URL('style.css', base)]
  : [new URL('../vendor/uPlot.min.css', import.meta.url), new URL('../style.css', import.meta.url)]).map((u) => u.href);

/**
 * Starts the one app of the page.
 * @param {{ base?: string|null }} [options] base: the absolute URL of the folder holding pkg/, src/, vendor/ and style.css (null: beside these modules)
 */
export async function start({ base = null } = {}) {
  // A worker that fails reports through its job.
  const core = await startCore({ loader: startLoader(base), cacheRuns: MAX_RUNS }).ready;
  return new App(core, stylesOf(base));
}

const ATTRS = ['preset', 'controllers', 'set', 'fig'];
const attrsOf = (host) => Object.fromEntries(ATTRS.map((a) => [a, host.getAttribute(a)]));

class App {
  /**
   * @param {import('./core.js').Core} core
   * @param {string[]} styles the style sheets of each figure's shadow root
   */
  constructor(core, styles) {
    this.core = core;
    this.styles = styles;
    this.cat = core.cat;
    this.figures = core.figures;
    this.groups = new Map(); // name → the core's Group, with .first (its first figure's attributes) and .views
    this.anon = 0;
    // Every figure's view; what is off screen is drawn when the page is idle (or when it comes into view).
    this.views = [];
    this.flushIdle = core.charts.idleFlusher(this.views, () => [...this.groups.values()].some((g) => g.scheduler.busy));
  }

  /** parseQuery over element attributes (named as the element names them). */
  parse(attrs) {
    const q = new URLSearchParams();
    for (const [attr, param] of [['preset', 'preset'], ['controllers', 'ctl'], ['set', 'set'], ['fig', 'fig']]) {
      if (attrs[attr] != null) q.set(param, attrs[attr]);
    }
    const out = this.core.parse('?' + q);
    out.messages = out.messages.map((m) => m.replace(/^ctl:/, 'controllers:'));
    return out;
  }

  /** Makes `host` (a <rotorlab-figure>) a view of its group; returns the view. */
  attach(host) {
    const name = host.getAttribute('group') || `\u0000${++this.anon}`; // no group: a group of its own
    let group = this.groups.get(name);
    const notes = [];
    if (!group) {
      group = this.group(name, host);
      this.groups.set(name, group);
    } else {
      const differ = ['preset', 'controllers', 'set'].filter((a) => host.getAttribute(a) !== null && host.getAttribute(a) !== group.first[a]);
      if (differ.length) notes.push(`${differ.join(', ')}: group ${quote(name)} takes these from its first figure; this figure's are ignored.`);
    }
    return new View(this, host, group, notes);
  }

  /** The group `name`, read from the attributes of its first figure `host`. */
  group(name, host) {
    const first = attrsOf(host);
    const { preset, ctl, config, messages } = this.parse({ ...first, fig: null });
    const group = this.core.group({ preset, ctl, config }, name.startsWith('\u0000') ? null : name);
    group.key = name; // its charts share cursor and zoom
    group.first = first;
    group.notes = messages; // shown by the first figure
    group.views = new Set();
    group.store.subscribe((s, prev, a) => {
      if (a.type === 'preset' || a.type === 'config' || a.type === 'controllers') for (const v of group.views) v.sync(s, a);
      if (a.type === 'ran') for (const v of group.views) v.ran(s, a);
    });
    return group;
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
    if (group.views.size === 0) messages.push(...group.notes);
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
    const styles = app.styles.map((href) => el('link', { rel: 'stylesheet', href }));
    this.box = el('div', { class: 'messages', role: 'status', 'aria-live': 'polite' });
    this.notes = messages;
    this.controls = new Controls({ config: () => group.store.get().config, apply: (write) => group.apply(write), axes: cat.axes, caps: cat.caps });
    const bar = el('div', { class: 'rl-controls' });
    for (const id of ids) bar.append(this.control(id));
    const figs = el('div', { class: 'figures' });
    try {
      this.view = app.core.view(def, {
        group, parent: figs, height: def.view === 'time' ? Math.max(80, Math.floor(height.value / def.charts.length)) : height.value, sync: `rotorlab-${group.key}`,
      });
    } catch (e) {
      this.notes.push(e.message);
      this.view = null;
    }
    const wrap = el('div', { class: 'rl-element' }, this.box, ...(ids.length ? [bar] : []), figs);
    root.replaceChildren(...styles, wrap);
    this.renderMessages([]);
    this.controls.sync(group.store.get().config);
    group.views.add(this);
    if (this.view) app.views.push(this.view);
    const s = group.store.get();
    if (s.shown) this.ran(s, { type: 'ran', gen: s.shown.gen, runs: s.shown.runs, messages: s.messages.run });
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
      this.picker = controllerPicker({ cat, store }, { prefix: 'rl', legend: 'Controllers' });
      return this.picker.el;
    }
    return makeControl(this.controls, id, cat, p).row;
  }

  /** Another figure of the group (or this one) changed the state: follow it. */
  sync(s) {
    this.controls.sync(s.config);
    if (this.presetSel) this.presetSel.value = s.preset;
    this.picker?.sync(s.ctl);
  }

  /** The attributes' messages (this figure's, and its group's on the first) and the last batch's. */
  renderMessages(run) {
    renderMessages(this.box, { url: this.notes, run });
  }

  ran(s, a) {
    this.renderMessages(s.messages.run);
    this.app.flushIdle(); // after every batch: the idle drawing waits while any group's runs are on their way
    if (!a.runs) return;
    this.view?.setRuns(a.runs);
    this.host.dataset.gen = String(a.gen);
    const detail = { group: this.group.name, ...this.group.detail(a.runs, s) };
    this.host.dispatchEvent(new CustomEvent('rotorlab-run', { detail, bubbles: true, composed: true }));
  }
}
