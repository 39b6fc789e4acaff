// rotorlab playground: start-up and wiring. The page state lives in one store
// (store.js) and changes only through the actions below; the address, the
// scheduler (scheduler.js), the sidebar (sidebar.js), the messages and the figures
// (figures.js) follow it. After each draw the page dispatches `rotorlab:drawn` on
// window, and `rotorlab:failed` if it cannot start (see the README). In a frame it
// also answers its parent's messages (`rotorlab:set`, `rotorlab:get`; see listen()).
import init, * as rl from '../pkg/rotorlab.js';
import { boot } from './boot.js';
import { applySet, applyWrite, clone, diff, encodeQuery, parseQuery, recordEveryFor } from './state.js';
import { createStore } from './store.js';
import { Scheduler } from './scheduler.js';
import { figureRegistry } from './figures.js';
import { Figure, makeLazy } from './charts.js';
import { PathView } from './path3d.js';
import { Controls, el } from './controls.js';
import { METRICS, renderMetrics, renderNotes } from './metrics.js';
import { SimPool } from './sim.js';
import { buildEmbedBar, buildSidebar, follow, refreshShare } from './sidebar.js';
import { primaryRun, summarize } from './readable.js';
import { builtInState } from './offline.js';
import { buildStudy } from './study.js';
import { theoryViews } from './theorypage.js';

const $ = (id) => document.getElementById(id);
const pool = new SimPool({ workers: boot.workers, makeWorker: boot.makeWorker });
const presetCache = new Map();
const presetDefaults = (p) => {
  if (!presetCache.has(p)) {
    const c = rl.defaultConfig(p, 'proposed');
    c.record_every = recordEveryFor(c.dt);
    presetCache.set(p, c);
  }
  return clone(presetCache.get(p));
};
const validate = (c) => rl.effectiveConfig(c, undefined);

/** The actions: each returns the fields of the state it changes. */
const actions = (ids) => ({
  preset: (s, { preset }) => ({ preset, config: presetDefaults(preset) }),
  config: (s, { config }) => ({ config }), // validated by the caller (apply)
  controllers: (s, { ctl }) => ({ ctl: ids.filter((id) => ctl.includes(id)) }),
  metric: (s, { metric }) => ({ metric }),
  // A run of the Study panel (study.js): its scenario, config and controllers.
  load: (s, { preset, config, ctl }) => ({ preset, config, ctl: ids.filter((id) => ctl.includes(id)) }),
  dismiss: (s) => ({ messages: { ...s.messages, url: [] } }),
  link: (s, { text }) => ({ messages: { ...s.messages, link: [text] } }),
  // A batch finished (scheduler.js): its messages, and its runs when they are drawn.
  ran: (s, { gen, t0, messages, runs }) => ({ messages: { ...s.messages, run: messages }, ...(runs && { shown: { gen, t0, runs } }) }),
});

/** A control's write: validated, then dispatched; returns the error message or null. */
function apply(store, write) {
  const { config, error } = applyWrite(store.get().config, write, validate);
  if (!error) store.dispatch({ type: 'config', config });
  return error ?? null;
}

function renderMessages({ url, run, link }, dismiss) {
  const box = $('messages');
  const all = [...link.map((t) => [t.startsWith('Reproduced') ? 'ok' : 'url', t]), ...url.map((t) => ['url', t]), ...run.map((t) => ['run', t])];
  box.replaceChildren(...all.map(([k, t]) => el('p', { class: `msg msg-${k}`, text: t })));
  if (url.length) {
    const b = el('button', { type: 'button', class: 'small', text: 'Dismiss address messages' });
    b.addEventListener('click', dismiss);
    box.append(b);
  }
  box.hidden = all.length === 0;
}

// Figures off screen wait until nothing has changed for a moment, then draw when idle.
function idleFlusher(views, busy) {
  let timer = null;
  return () => {
    clearTimeout(timer);
    timer = setTimeout(function step() {
      const v = views.find((x) => x.pending);
      if (!v) return;
      requestIdleCallback(() => {
        if (busy()) return; // a newer run is on its way; its draw reschedules this
        v.flush();
        timer = setTimeout(step, 0);
      }, { timeout: 1000 });
    }, 600);
  };
}

/** Draws `runs` (visible figures now, the rest when idle or shown), then tells the embedder (a copy of the results). */
async function draw(views, { gen, t0, runs }, embed) {
  const points = {};
  for (const v of views) Object.assign(points, v.setRuns(runs));
  await null; // uPlot commits its redraw in a microtask queued before this one
  const latency = performance.now() - t0;
  if (embed) {
    fitEmbed(views[0]);
    requestAnimationFrame(() => fitEmbed(views[0])); // again once the summary has wrapped to the final width
  }
  const detail = { gen, latency, points, runs: structuredClone(runs.map(({ ctl, metrics, diverged, digest }) => ({ ctl, metrics, diverged, digest }))) };
  window.dispatchEvent(new CustomEvent('rotorlab:drawn', { detail }));
}

/** In an iframe: the figure's charts share the window's height. */
function fitEmbed(f) {
  if (!f?.setHeight) return;
  const n = f.slots?.length ?? 1;
  const box = f.el.getBoundingClientRect();
  const h = Math.max(90, Math.floor((window.innerHeight - (box.top + window.scrollY) - (box.height - n * f.height) - 12) / n));
  if (Math.abs(h - f.height) > 2) f.setHeight(h);
}

async function start() {
  const module = await boot.module;
  await init({ module_or_path: module });
  pool.init(module).catch(fatal);
  const cat = rl.catalogue();
  const FIGURES = figureRegistry(cat);
  const ids = cat.controllers.map((c) => c.id);
  const { messages, study: studyText, smetric, ...parsed } = parseQuery(location.search || builtInState(), {
    presets: cat.scenarios.map((s) => s.id), controllers: ids, figures: FIGURES.map((f) => f.id), defaults: presetDefaults, validate, plantFields: cat.plant_fields,
  });
  const act = actions(ids);
  const store = createStore((s, a) => act[a.type](s, a), { ...parsed, metric: 'iae', messages: { url: messages, run: [], link: [] }, shown: null });
  const scheduler = new Scheduler({
    run: (ctl, config) => pool.run(ctl, config),
    configFor: rl.controllerConfig,
    controllers: cat.controllers,
    onOutcome: (outcome) => store.dispatch({ type: 'ran', ...outcome }),
  });
  const s0 = store.get();
  scheduler.request(s0.config, s0.ctl); // the workers start on it while the page is built

  let study = null; // the Study panel (study.js)
  const studyQuery = () => ({ study: study?.param(), smetric: study?.smetric() });
  const query = (extra = {}) => {
    const s = store.get();
    return encodeQuery({ preset: s.preset, ctl: s.ctl, entries: diff(s.config, presetDefaults(s.preset)), ...extra });
  };
  // A shared link: the state, the version and the digest of the primary run drawn for it.
  const shareQuery = () => {
    const s = store.get();
    const r = s.shown && s.shown.gen === scheduler.gen ? primaryRun(s.shown.runs) : null;
    return query({ ...(r && { version: rl.version(), digest: r.digest }), ...studyQuery() });
  };
  const controls = new Controls({ config: () => store.get().config, apply: (write) => apply(store, write), axes: cat.axes, caps: cat.caps });
  const page = { cat, store, controls, pool, figureIds: FIGURES.map((f) => f.id), presetDefaults, query, shareQuery, version: rl.version() };
  $('version').textContent = `rotorlab ${page.version}`;
  const root = $('figures');
  const onCursor = (idx) => { for (const v of views) v.setMarker?.(idx); };
  const describe = (f) => (runs) => summarize(f.id, runs, cat);
  const theory = theoryViews({ page, root, onCursor, views: () => views, busy: () => scheduler.busy });
  const VIEWS = {
    time: (f) => new Figure(f, root, { onCursor, describe: describe(f), ...(s0.embed && { height: 150 }) }),
    path: (f) => new PathView(f, root, { describe: describe(f), seek: theory.seek }),
    ...theory.VIEWS,
    metrics: () => makeLazy({
      el: $('metrics-panel'),
      update: (runs) => {
        const s = store.get();
        renderMetrics($('metrics'), { runs, table: rl.referenceTable(s.preset), metric: s.metric, preset: s.preset, axes: cat.axes });
      },
    }),
  };
  const shown = s0.embed ? FIGURES.filter((f) => f.id === s0.fig) : FIGURES;
  const views = shown.map((f) => VIEWS[f.view](f));
  theory.start(shown, views);
  const metricsView = views[shown.findIndex((f) => f.view === 'metrics')];
  if (s0.embed) {
    document.body.classList.add('embed');
    buildEmbedBar($('embed-bar'), page);
    // The header stays for screen readers (the page's one h1), out of sight.
    $('site-head').classList.add('visually-hidden');
    for (const id of ['sidebar', 'notes-panel', ...(metricsView ? [] : ['metrics-panel'])]) $(id).hidden = true;
    window.addEventListener('resize', () => fitEmbed(views[0]));
  } else {
    buildSidebar($('sidebar'), page);
    renderNotes($('notes'), rl.paperNotes());
    $('embed-bar').hidden = true;
  }
  const metricSel = $('metric');
  metricSel.replaceChildren(...METRICS.map(([k, n]) => el('option', { value: k, text: n })));
  metricSel.addEventListener('change', () => store.dispatch({ type: 'metric', metric: metricSel.value }));

  const dismiss = () => store.dispatch({ type: 'dismiss' });
  const writeUrl = () => {
    const q = query({ embed: s0.embed, fig: s0.fig, ...(!s0.embed && studyQuery()) });
    if (q === location.search || location.protocol === 'file:') return; // the single file keeps its address
    history.replaceState(null, '', location.pathname + q + location.hash);
  };
  const flushIdle = idleFlusher(views, () => scheduler.busy);
  let urlTimer = null;
  store.subscribe((s, prev) => {
    if (s.config !== prev.config || s.ctl !== prev.ctl) {
      scheduler.request(s.config, s.ctl);
      clearTimeout(urlTimer);
      urlTimer = setTimeout(writeUrl, 250);
    }
    if (s.messages.url !== prev.messages.url || s.messages.link !== prev.messages.link || s.messages.run.join('\n') !== prev.messages.run.join('\n')) renderMessages(s.messages, dismiss);
    if (s.shown !== prev.shown) {
      draw(views.filter((v) => !theory.owns(v)), s.shown, s0.embed);
      theory.shown(s.shown.runs);
      flushIdle();
      if (s0.made && s.shown.gen === 1) store.dispatch({ type: 'link', text: linkCheck(s0.made, primaryRun(s.shown.runs), page.version) });
    } else if (s.metric !== prev.metric && s.shown) metricsView?.setRuns(s.shown.runs);
    if (s.config !== prev.config) theory.sync(s.config);
  });
  if (window.parent !== window) listen({ store, scheduler, validate, plantFields: cat.plant_fields });
  follow(page);
  if (!s0.embed) {
    study = buildStudy($('study-panel'), {
      cat, store, module: boot.module, makeWorker: boot.makeWorker, mainBusy: () => scheduler.busy, study: studyText, smetric,
      writeUrl: () => { writeUrl(); refreshShare(page); },
    });
  } else $('study-panel').hidden = true;
  renderMessages(s0.messages, dismiss);
  writeUrl();
}

/** The notice of a link made with `made` ({ version, digest }), now that its primary run `r` is drawn. */
function linkCheck(made, r, version) {
  const short = (d) => d.slice(0, 12) + '…';
  if (r.digest === made.digest || r.legacyDigest === made.digest) { // legacy: links made before per-column digests
    return `Reproduced: same numbers as when the link was made (rotorlab ${made.version}; ${r.label}, digest ${short(made.digest)}).`;
  }
  return `This link was made with rotorlab ${made.version}; this is rotorlab ${version}, and the numbers differ from when it was made (${r.label}: digest ${short(made.digest)} then, ${short(r.digest)} now).`;
}

/**
 * In a frame: the parent posts {type: 'rotorlab:set', set: {path: value}} or
 * {type: 'rotorlab:get'}; the page answers that window, at its origin only, with
 * {type: 'rotorlab:run', config, ctl, metrics, diverged, digest, runs} once the runs
 * are drawn, or {type: 'rotorlab:error', message}. A set is read exactly as the
 * address's `set` (state.js applySet), all or nothing; messages from other windows,
 * or whose type does not start with `rotorlab:`, are ignored.
 */
function listen({ store, scheduler, validate, plantFields }) {
  const waiting = []; // { to(msg), gen }
  const runMessage = (s, runs) => {
    const r = primaryRun(runs);
    return {
      type: 'rotorlab:run', config: clone(s.config), ctl: r.ctl, metrics: r.metrics, diverged: r.diverged, digest: r.digest,
      runs: runs.map(({ ctl, metrics, diverged, digest }) => ({ ctl, metrics, diverged, digest })),
    };
  };
  window.addEventListener('message', (e) => {
    const d = e.data;
    if (e.source !== window.parent || d === null || typeof d !== 'object' || typeof d.type !== 'string' || !d.type.startsWith('rotorlab:')) return;
    // An opaque origin (a parent opened from file://) cannot be named: then only that window gets it.
    const to = (msg) => e.source.postMessage(msg, e.origin === 'null' ? '*' : e.origin);
    const s = store.get();
    if (d.type === 'rotorlab:get') {
      if (s.shown && s.shown.gen === scheduler.gen) to(runMessage(s, s.shown.runs));
      else waiting.push({ to, gen: scheduler.gen });
    } else if (d.type === 'rotorlab:set') {
      let config;
      try {
        config = applySet(s.config, d.set, validate, { plantFields });
      } catch (err) {
        return to({ type: 'rotorlab:error', message: String(err.message ?? err) });
      }
      store.dispatch({ type: 'config', config });
      waiting.push({ to, gen: scheduler.gen });
    } else {
      to({ type: 'rotorlab:error', message: `type: ${JSON.stringify(d.type.slice(0, 40))} is not rotorlab:set or rotorlab:get` });
    }
  });
  store.subscribe((s, prev, action) => {
    if (action.type !== 'ran') return;
    for (const w of waiting.filter((x) => x.gen <= action.gen)) {
      waiting.splice(waiting.indexOf(w), 1);
      if (action.runs) w.to(runMessage(s, action.runs));
      else w.to({ type: 'rotorlab:error', message: s.messages.run.join(' ') });
    }
  });
}

function fatal(e) {
  const box = $('messages');
  box.hidden = false;
  box.replaceChildren(el('p', { class: 'msg msg-run', text: `The playground could not start: ${e.message}` }));
  window.dispatchEvent(new CustomEvent('rotorlab:failed', { detail: { message: e.message } }));
}
start().catch(fatal);
