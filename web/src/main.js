// rotorlab playground: start-up and wiring. The page's state is one Group of the
// front end's core (core.js: its store, scheduler, apply and set); the address, the
// sidebar (sidebar.js), the messages and the figures (figures.js, drawn by the views
// of views.js) follow it. After each draw the page dispatches `rotorlab:drawn` on
// window, and `rotorlab:failed` if it cannot start (see docs/playground.md). In a frame it
// also answers its parent's messages (`rotorlab:set`, `rotorlab:get`; see listen()).
import * as rl from '../pkg/rotorlab.js';
import { boot } from './boot.js';
import { renderMessages, runResults, startCore } from './core.js';
import { encodeQuery } from './state.js';
import { Controls, el } from './controls.js';
import { METRICS, renderNotes } from './metrics.js';
import { buildEmbedBar, buildSidebar, follow, refreshShare } from './sidebar.js';
import { primaryRun } from './readable.js';
import { builtInState } from './offline.js';
import { buildStudy } from './study.js';
import { buildTune } from './tune.js';
import { theoryViews } from './theorypage.js';

const $ = (id) => document.getElementById(id);
/** The longest the sidebar, and then the panels, wait for the first plot (see start()). */
const SIDE_WAIT_MS = 1000;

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
  const detail = { gen, latency, points, runs: runResults(runs) };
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

/**
 * Until the workers have their Wasm instance, or `ms` at most, the main thread stays free.
 * Messages posted to a worker whose script has not run yet wait in the page's thread
 * for a task that says it has; if the page then builds itself for a few hundred
 * milliseconds, the first runs wait that long before they start. Idle here, they
 * start now and run while the page is built.
 */
const workersStarted = (core, ms) => Promise.race([core.poolReady, new Promise((ok) => setTimeout(ok, ms))]);

/** Builds the page on `core` (core.js). */
async function start(core) {
  const { cat, pool } = core;
  const presetDefaults = (p) => core.presetDefaults(p);
  const FIGURES = core.figures;
  const { messages, study: studyText, smetric, tune: tuneText, ...parsed } = core.parse(location.search || builtInState());
  const group = core.group({ ...parsed, messages });
  const { store, scheduler } = group;
  const s0 = store.get();
  await workersStarted(core, 150); // the group has asked for its first runs

  let study = null; // the Study panel (study.js)
  let tune = null; // the Tune panel and the fair section (tune.js)
  // Until the panels are built (after the first plot), the address keeps what it gave them.
  const studyQuery = () => ({
    study: study ? study.param() : studyText,
    smetric: study ? study.smetric() : smetric,
    tune: tune ? tune.param() : tuneText,
  });
  const query = (extra = {}) => {
    const s = store.get();
    return encodeQuery({ preset: s.preset, ctl: s.ctl, entries: core.presetDiff(s.config, s.preset), ...extra });
  };
  // A shared link: the state, the version and the digest of the primary run drawn for it.
  const shareQuery = () => {
    const s = store.get();
    const r = s.shown && s.shown.gen === scheduler.gen ? primaryRun(s.shown.runs) : null;
    return query({ ...(r && { version: core.version, digest: r.digest }), ...studyQuery() });
  };
  const controls = new Controls({ config: () => store.get().config, apply: (write) => group.apply(write), axes: cat.axes, caps: cat.caps });
  const page = { cat, store, controls, pool, figureIds: FIGURES.map((f) => f.id), presetDefaults, presetDiff: core.presetDiff, query, shareQuery, version: core.version };
  $('version').textContent = `rotorlab ${page.version}`;
  const root = $('figures');
  const onCursor = (idx) => { for (const v of views) v.setMarker?.(idx); };
  const theory = theoryViews({ page, charts: core.charts, onCursor, views: () => views, busy: () => scheduler.busy, drawn: () => flushIdle() });
  const ctx = { group, parent: root, onCursor, panel: $('metrics-panel'), ...theory.context };
  const wanted = s0.embed ? FIGURES.filter((f) => f.id === s0.fig) : FIGURES;
  const shown = [];
  const views = [];
  for (const f of wanted) {
    try {
      views.push(core.view(f, { ...ctx, ...(s0.embed && f.view === 'time' && { height: 150 }) }));
      shown.push(f);
    } catch (e) {
      store.dispatch({ type: 'note', text: e.message });
    }
  }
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
    $('embed-bar').hidden = true;
  }
  // Where the sidebar (the controls and the share panel) stands beside the plots, it and
  // the paper's notes are built once the first plot is on screen: built before it, their
  // script and the layout of their few hundred elements shared the two cores with the
  // first runs, and the first plot came up to 65 ms later (docs/performance.md). Where it
  // stands above them (a narrow window), it is built now, or it would push them down
  // once drawn. A first run that takes long (a long duration in the address) does not
  // hold the controls back: they come at the latest SIDE_WAIT_MS after the page was built.
  let sideBuilt = s0.embed;
  const buildSide = () => {
    if (sideBuilt) return;
    sideBuilt = true;
    try {
      buildSidebar($('sidebar'), page);
      renderNotes($('notes'), rl.paperNotes());
      follow(page);
    } catch (e) {
      fatal(e); // as when it was built with the page
    }
  };
  const beside = getComputedStyle($('sidebar')).position === 'sticky'; // style.css: above the plots, it is static
  if (beside) setTimeout(buildSide, SIDE_WAIT_MS);
  else buildSide();
  const metricSel = $('metric');
  metricSel.replaceChildren(...METRICS.map(([k, n]) => el('option', { value: k, text: n })));
  metricSel.addEventListener('change', () => store.dispatch({ type: 'metric', metric: metricSel.value }));

  const dismiss = () => store.dispatch({ type: 'dismiss' });
  const writeUrl = () => {
    const q = query({ embed: s0.embed, fig: s0.fig, ...(!s0.embed && studyQuery()) });
    if (q === location.search || location.protocol === 'file:') return; // the single file keeps its address
    history.replaceState(null, '', location.pathname + q + location.hash);
  };
  const flushIdle = core.charts.idleFlusher(views, () => scheduler.busy); // what is off screen, when idle
  // The address follows the controls 1 s after the last change (a drag or a run of
  // key presses writes it once: each write costs the page about 5 ms, and Safari
  // refuses more than 100 in 30 s), and at once when the page is hidden or left.
  let urlTimer = null;
  const flushUrl = () => {
    if (urlTimer === null) return;
    clearTimeout(urlTimer);
    urlTimer = null;
    writeUrl();
  };
  addEventListener('pagehide', flushUrl);
  document.addEventListener('visibilitychange', () => { if (document.visibilityState === 'hidden') flushUrl(); });
  const show = (s) => {
    draw(views.filter((v) => !theory.owns(v)), s.shown, s0.embed);
    theory.shown(s.shown.runs);
    flushIdle();
    if (s0.made && s.shown.gen === 1) store.dispatch({ type: 'link', text: linkCheck(s0.made, primaryRun(s.shown.runs), page.version) });
  };
  if (store.get().shown) show(store.get()); // the first runs came while the page waited for its workers
  store.subscribe((s, prev) => {
    if (s.config !== prev.config || s.ctl !== prev.ctl) {
      clearTimeout(urlTimer);
      urlTimer = setTimeout(flushUrl, 1000);
    }
    if (s.messages.url !== prev.messages.url || s.messages.link !== prev.messages.link || s.messages.run.join('\n') !== prev.messages.run.join('\n')) renderMessages($('messages'), s.messages, dismiss);
    if (s.shown !== prev.shown) show(s);
    else if (s.metric !== prev.metric && s.shown) metricsView?.setRuns(s.shown.runs);
    if (s.config !== prev.config) theory.sync(s.config);
  });
  if (window.parent !== window) listen(group);
  if (s0.embed) follow(page);
  if (!s0.embed) {
    // The Study and Tune panels and the fair section, far below the plots, are built
    // once the first runs are drawn (their 100-150 ms of script came before the first plot).
    const buildPanels = () => {
      study = buildStudy($('study-panel'), {
        cat, store, module: core.module, makeWorker: core.makeWorker, mainBusy: () => scheduler.busy, study: studyText, smetric,
        writeUrl: () => { writeUrl(); refreshShare(page); },
      });
      tune = buildTune($('tune-panel'), $('fair-panel'), { cat, store, pool: study.pool, tune: tuneText, writeUrl: () => { writeUrl(); refreshShare(page); } });
    };
    const firstDone = (s) => s.shown || s.messages.run.length; // drawn, or failed
    // After the frame that shows the first plot (or its failure): the sidebar, then the
    // panels, each in a task of its own. A hidden tab has no frames: then a timer.
    let panelsBuilt = false;
    const panels = () => {
      if (panelsBuilt) return;
      panelsBuilt = true;
      buildSide();
      setTimeout(buildPanels, 0);
    };
    const afterFirst = () => {
      requestAnimationFrame(() => setTimeout(panels, 0));
      setTimeout(panels, SIDE_WAIT_MS);
    };
    if (firstDone(store.get())) afterFirst();
    else {
      const unsubscribe = store.subscribe((s) => {
        if (!firstDone(s)) return;
        unsubscribe();
        afterFirst();
      });
    }
  } else $('study-panel').hidden = $('tune-panel').hidden = $('fair-panel').hidden = true;
  renderMessages($('messages'), store.get().messages, dismiss);
  writeUrl();
}

/**
 * The notice of a link made with `made` ({ version, digest }), now that its primary run
 * `r` is drawn. Digests that differ are shown up to and including the first digit
 * where they differ (at least 12 digits), and that digit is named.
 */
function linkCheck(made, r, version) {
  const short = (d) => d.slice(0, 12) + '…';
  if (r.digest === made.digest || r.legacyDigest === made.digest) { // legacy: links made before per-column digests
    return `Reproduced: same numbers as when the link was made (rotorlab ${made.version}; ${r.label}, digest ${short(made.digest)}).`;
  }
  // The link's digest is of one of two kinds (the run digest, or the legacy one of
  // links made before per-column digests); it is compared with the run's digest of
  // the kind it shares the longer prefix with, so "where they differ" means something.
  const common = (x, y) => {
    let k = 0;
    while (k < x.length && k < y.length && x[k] === y[k]) k++;
    return k;
  };
  const a = made.digest;
  const b = r.legacyDigest && common(a, r.legacyDigest) > common(a, r.digest) ? r.legacyDigest : r.digest;
  const i = common(a, b);
  const n = Math.max(12, i + 1);
  const upTo = (d) => (d.length > n ? d.slice(0, n) + '…' : d);
  return `This link was made with rotorlab ${made.version}; this is rotorlab ${version}, and the numbers differ from when it was made (${r.label}: digest ${upTo(a)} then, ${upTo(b)} now; they first differ at digit ${i + 1}).`;
}

/**
 * In a frame: the parent posts {type: 'rotorlab:set', set: {path: value}} or
 * {type: 'rotorlab:get'}; the page answers that window, at its origin only, with
 * {type: 'rotorlab:run', config, ctl, metrics, diverged, digest, runs} once the runs
 * are drawn, or {type: 'rotorlab:error', message}. A set is read exactly as the
 * address's `set` (the core's Group.set), all or nothing; messages from other windows,
 * or whose type does not start with `rotorlab:`, are ignored.
 */
function listen(group) {
  const error = (e) => ({ type: 'rotorlab:error', message: String(e?.message ?? e) });
  window.addEventListener('message', (e) => {
    const d = e.data;
    if (e.source !== window.parent || d === null || typeof d !== 'object' || typeof d.type !== 'string' || !d.type.startsWith('rotorlab:')) return;
    // An opaque origin (a parent opened from file://) cannot be named: then only that window gets it.
    const to = (msg) => e.source.postMessage(msg, e.origin === 'null' ? '*' : e.origin);
    const answer = (p) => p.then((detail) => to({ type: 'rotorlab:run', ...detail }), (err) => to(error(err)));
    if (d.type === 'rotorlab:get') {
      const now = group.current();
      if (now) to({ type: 'rotorlab:run', ...now });
      else answer(group.waitRun());
    } else if (d.type === 'rotorlab:set') {
      let run;
      try {
        run = group.set(d.set);
      } catch (err) {
        return to(error(err));
      }
      answer(run);
    } else {
      to({ type: 'rotorlab:error', message: `type: ${JSON.stringify(d.type.slice(0, 40))} is not rotorlab:set or rotorlab:get` });
    }
  });
}

function fatal(e) {
  const box = $('messages');
  box.hidden = false;
  box.replaceChildren(el('p', { class: 'msg msg-run', text: `The playground could not start: ${e.message}` }));
  window.dispatchEvent(new CustomEvent('rotorlab:failed', { detail: { message: e.message } }));
}
startCore({ loader: boot, pageFigures: true, onPoolError: fatal }).ready.then(start).catch(fatal);
