// rotorlab playground: state, controls, scheduling of simulations, drawing.
import init, * as rl from '../pkg/rotorlab.js';
import { clone, diff, encodeQuery, parseQuery, recordEveryFor, runConfig, runKey } from './state.js';
import { CTL_COLOURS, figureRegistry } from './figures.js';
import { Figure, downloadBlob, makeLazy } from './charts.js';
import { PathView } from './path3d.js';
import { Controls, el } from './controls.js';
import { METRICS, renderMetrics, renderNotes } from './metrics.js';
import { SimPool } from './sim.js';

// Test and benchmark hooks.
let markReady;
const hooks = {
  isReady: false, ready: new Promise((ok) => { markReady = ok; }),
  draws: 0, gen: 0, metrics: {}, iae: {}, messages: [], lastRunMs: {}, latency: null,
};
window.__rotorlab = hooks;

const boot = window.__rotorlabBoot;
const pool = new SimPool(boot.workers, boot.makeWorker);
hooks.pool = pool; // tests: pool.faults, pool.restarts
const $ = (id) => document.getElementById(id);

let catalog, labels, controls, state, FIGURES, FIG;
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

// ---------------------------------------------------------------- messages
const messages = { url: [], run: [], ui: [] };
function setMessages(kind, list) {
  if (messages[kind].join('\n') === list.join('\n')) return;
  messages[kind] = list;
  const box = $('messages');
  const all = [...messages.url.map((t) => ['url', t]), ...messages.run.map((t) => ['run', t]), ...messages.ui.map((t) => ['ui', t])];
  hooks.messages = all.map(([, t]) => t);
  box.replaceChildren(...all.map(([k, t]) => el('p', { class: `msg msg-${k}`, text: t })));
  if (messages.url.length) {
    const b = el('button', { type: 'button', class: 'small', text: 'Dismiss address messages' });
    b.addEventListener('click', () => setMessages('url', []));
    box.append(b);
  }
  box.hidden = all.length === 0;
}

// ---------------------------------------------------------------- URL
let urlTimer = null;
function queryNow() {
  return encodeQuery({
    preset: state.preset, ctl: state.ctl, entries: diff(state.config, presetDefaults(state.preset)),
    embed: state.embed, fig: state.fig,
  });
}
function updateUrl(now = false) {
  clearTimeout(urlTimer);
  const go = () => {
    const q = queryNow();
    if (q !== location.search) history.replaceState(null, '', location.pathname + q + location.hash);
    refreshShare();
  };
  if (now) go();
  else urlTimer = setTimeout(go, 250);
}
function fullUrlFor(query) {
  return location.origin + location.pathname + query;
}

// ---------------------------------------------------------------- scheduling
// One batch (all selected controllers) in flight at most; while it runs only the
// newest request is kept. Runs whose inputs did not change come from the cache.
let inflight = false;
let pending = null;
const cache = new Map(); // ctl → { key, result }
let lastGood = null;

function schedule() {
  pending = { gen: ++hooks.gen, config: clone(state.config), ctl: [...state.ctl], t0: performance.now() };
  if (!inflight) dispatch();
}

async function dispatch() {
  const req = pending;
  pending = null;
  inflight = true;
  let results;
  try {
    results = await Promise.all(req.ctl.map((ctl) => {
      const config = runConfig(req.config, ctl, rl.controllerConfig);
      const key = runKey(config);
      const hit = cache.get(ctl);
      if (hit && hit.key === key) return hit.result;
      return pool.run(ctl, config).then(
        (r) => {
          const result = { ...r, ctl, label: labels[ctl], config };
          cache.set(ctl, { key, result });
          hooks.lastRunMs[ctl] = r.ms;
          return result;
        },
        (e) => ({ ctl, label: labels[ctl], error: e.message }),
      );
    }));
  } catch (e) { // never leave the page waiting: report and let the next change run
    results = req.ctl.map((ctl) => ({ ctl, label: labels[ctl], error: String(e?.message ?? e) }));
  }
  inflight = false;
  if (pending) dispatch(); // start the newest request before drawing this one
  present(req, results);
}

function present(req, results) {
  const msgs = [];
  for (const r of results) if (r.error) msgs.push(`${r.label}: ${r.error}`);
  for (const r of results) {
    if (r.diverged) {
      msgs.push(`${r.label} diverged at t = ${Number(r.diverged.t.toPrecision(4))} s (step ${r.diverged.step}): ${r.diverged.reason}.`);
    }
  }
  const bad = results.some((r) => r.error || r.diverged);
  if (bad && lastGood) msgs.push('The plots and tables still show the last run that worked.');
  setMessages('run', msgs);
  const ok = results.filter((r) => !r.error);
  if ((bad && lastGood) || !ok.length) return;
  if (!bad) lastGood = ok;
  draw(ok, req);
}

// ---------------------------------------------------------------- drawing
let figures = [];
let pathView = null;
let metricsRoot = null;
let metricsView = null;
const views = () => [...figures, pathView, metricsView].filter(Boolean);
function makeMetricsView(panel) {
  metricsRoot = $('metrics');
  metricsView = {
    el: panel,
    update(runs) {
      renderMetrics(metricsRoot, { runs, table: rl.referenceTable(state.preset), metric: state.metric, preset: state.preset, axes: catalog.axes });
      return { metrics: runs.length };
    },
  };
  makeLazy(metricsView);
}
const shownPoints = () => Object.fromEntries([...document.querySelectorAll('[data-chart][data-points]')].map((e) => [e.dataset.chart, Number(e.dataset.points)]));
Object.defineProperty(hooks, 'points', { get: shownPoints });
let idleTimer = null;
// Figures off screen wait until nothing has changed for a moment, then draw when idle.
function idleFlush() {
  clearTimeout(idleTimer);
  idleTimer = setTimeout(function step() {
    const v = views().find((x) => x.pending);
    if (!v) return;
    requestIdleCallback(() => {
      if (pending || inflight) return; // a newer run is on its way; its draw reschedules this
      v.flush();
      idleTimer = setTimeout(step, 0);
    }, { timeout: 1000 });
  }, 600);
}
/** Test hook: the middle sample of every series of chart `id` (null if not drawn). */
hooks.chartData = (id) => {
  for (const f of figures) for (const s of f.slots) {
    if (s.def.id === id && s.plot) return s.plot.data.slice(1).map((a) => a[Math.floor(a.length / 2)]);
  }
  return null;
};
/** Test hook: the time window [min, max] of chart `id` (null if not drawn). */
hooks.xRange = (id) => {
  for (const f of figures) for (const s of f.slots) if (s.def.id === id && s.plot) return [s.plot.scales.x.min, s.plot.scales.x.max];
  return null;
};
/** Test hook: draws every figure now; returns the points per chart. */
hooks.drawAll = () => {
  for (const v of views()) v.flush();
  return shownPoints();
};

async function draw(runs, req) {
  const tDraw = performance.now();
  hooks.simDone = tDraw - req.t0;
  for (const v of views()) v.setRuns(runs); // visible ones draw now, the rest when idle or shown
  idleFlush();
  hooks.metrics = Object.fromEntries(runs.map((r) => [r.ctl, r.metrics]));
  hooks.iae = Object.fromEntries(runs.map((r) => [r.ctl, r.metrics.iae]));
  hooks.digests = Object.fromEntries(runs.map((r) => [r.ctl, r.digest]));
  refreshExport(runs);
  hooks.drawSync = performance.now() - tDraw;
  await null; // uPlot commits its redraw in a microtask queued before this one
  hooks.drawMs = performance.now() - tDraw;
  hooks.draws++;
  hooks.latency = performance.now() - req.t0;
  hooks.drawnGen = req.gen;
  if (state.embed) fitEmbed();
  if (!hooks.isReady) {
    hooks.isReady = true;
    hooks.firstPlotMs = performance.now();
    markReady(true);
  }
  window.dispatchEvent(new CustomEvent('rotorlab:drawn', { detail: { gen: req.gen, latency: hooks.latency } }));
}

// ---------------------------------------------------------------- state changes
function apply(write) {
  const cand = clone(state.config);
  write(cand);
  if (cand.dt !== state.config.dt) cand.record_every = recordEveryFor(cand.dt);
  try {
    validate(cand);
  } catch (e) {
    return String(e.message ?? e);
  }
  state.config = cand;
  updateUrl();
  schedule();
  return null;
}

function setPreset(p) {
  state.preset = p;
  state.config = presetDefaults(p);
  controls.sync(state.config);
  syncPresetUi();
  updateUrl();
  schedule();
}

function setControllers(list) {
  state.ctl = catalog.controllers.map((c) => c.id).filter((id) => list.includes(id));
  for (const c of catalog.controllers) for (const box of document.querySelectorAll(`input[data-ctl="${c.id}"]`)) box.checked = state.ctl.includes(c.id);
  updateUrl();
  schedule();
}

// ---------------------------------------------------------------- page
function presetSelect(id) {
  const sel = el('select', { id },
    ...catalog.scenarios.map((s) => el('option', { value: s.id, text: `${s.id}: ${s.title} (${s.paper})` })));
  sel.value = state.preset;
  sel.addEventListener('change', () => setPreset(sel.value));
  return el('div', { class: 'ctl-row stack' }, el('label', { for: id, text: 'Preset (scenario)', class: 'ctl-label' }), sel);
}

function controllerBoxes(prefix) {
  const fs = el('fieldset', { class: 'controllers' }, el('legend', { text: 'Controllers (overlaid)' }));
  const err = el('p', { class: 'err', hidden: true, role: 'alert', id: `${prefix}-ctl-err` });
  for (const c of catalog.controllers) {
    const id = `${prefix}-ctl-${c.id}`;
    const box = el('input', { type: 'checkbox', id, checked: state.ctl.includes(c.id) });
    box.dataset.ctl = c.id;
    const sw = el('span', { class: 'swatch' });
    sw.style.borderTopColor = CTL_COLOURS[c.id];
    box.addEventListener('change', () => {
      const next = box.checked ? [...state.ctl, c.id] : state.ctl.filter((x) => x !== c.id);
      if (!next.length) {
        box.checked = true;
        err.textContent = 'Keep at least one controller.';
        err.hidden = false;
        return;
      }
      err.hidden = true;
      setControllers(next);
    });
    fs.append(el('div', { class: 'ctl-row check' }, box, el('label', { for: id }, sw, document.createTextNode(c.label))));
  }
  fs.append(err);
  return fs;
}

function syncPresetUi() {
  for (const sel of document.querySelectorAll('#preset, #embed-preset')) sel.value = state.preset;
  const d = $('preset-desc');
  if (d) d.textContent = catalog.scenarios.find((s) => s.id === state.preset).description;
}

function section(title, open, ...kids) {
  const d = el('details', { open, class: 'panel' }, el('summary', { text: title }), ...kids);
  return d;
}

const DT_VALUES = [0.0001, 0.0002, 0.0005, 0.001, 0.002, 0.005, 0.01];

function buildSidebar(root) {
  const c = controls;
  const desc = el('p', { id: 'preset-desc', class: 'desc' });
  const reset = el('button', { type: 'button', text: 'Reset to the preset' });
  reset.addEventListener('click', () => setPreset(state.preset));
  root.append(section('Scenario', true, presetSelect('preset'), desc, controllerBoxes('main'), reset));

  root.append(section('Simulation', true,
    c.number({ id: 'duration', label: 'duration T', path: 'duration', min: 1, max: 120, step: 1, unit: 's' }).row,
    c.number({ id: 'dt', label: 'step dt', path: 'dt', values: DT_VALUES, min: 1e-4, max: 1e-2, unit: 's', hint: 'integration and control step; the trace is kept at about 100 Hz' }).row,
    c.number({ id: 'u1max', label: 'U1 limit', path: 'limits.u1.max', min: 10, max: 200, step: 1, unit: 'N', hint: 'Eq. 45: 0 ≤ U1 ≤ 107 N' }).row,
    c.check({ id: 'dist', label: 'disturbance Δ (Eq. 50)', path: 'disturbance.enabled' }).row,
    c.number({ id: 'dist-scale', label: 'Δ scale', path: 'disturbance.scale', min: 0, max: 3, step: 0.05, unit: '×' }).row,
    c.select({
      id: 'attref', label: 'φd, θd derivative', path: 'cascade.attitude_ref_derivative',
      options: [['backward', 'backward difference'], ['zero', 'zero'], ['dirty', 'dirty derivative']],
      hint: 'φd and θd (Eq. 7) have no analytic derivative',
    }).row,
  ));

  // The settings of controller.proposed besides its gains.
  const extra = {
    proposed: () => [
      c.check({ id: 'rbf', label: 'RBF disturbance estimator', path: 'controller.proposed.rbf', hint: '“Proposed, no RBF” always runs without it' }),
      c.check({ id: 'antisat', label: 'anti-saturation (λ, Eq. 27)', path: 'controller.proposed.anti_saturation' }),
      c.select({ id: 'filter-start', label: 'filter start a(0)', path: 'controller.proposed.filter_start', options: [['xbar2', 'x̄2(0) (as printed)'], ['zero', '0 (Fig. 9)']] }),
      c.number({ id: 'rbf-width', label: 'RBF width', path: 'controller.proposed.rbf_width', min: 0.1, max: 20, log: true }),
      ...c.centres('rbf', () => presetDefaults(state.preset).controller.proposed.rbf_centres),
    ],
  };
  for (const kind of catalog.kinds) {
    const presets = catalog.controllers.filter((x) => x.kind === kind.id);
    const open = presets.some((x) => state.ctl.includes(x.id));
    const name = presets.map((x) => x.label).sort((x, y) => x.length - y.length)[0] ?? kind.title; // "Proposed"
    const gains = c.gains({ id: kind.id, base: kind.gains_path, title: name, params: kind.tuning });
    root.append(section(kind.title, open, ...(extra[kind.id]?.() ?? []).map((x) => x.row), gains.row));
  }
  root.append(buildShare());
}

// ---------------------------------------------------------------- export & share
let exportRuns = [];
function buildShare() {
  const sel = el('select', { id: 'export-run' });
  const csv = el('button', { type: 'button', id: 'export-csv', text: 'CSV' });
  const json = el('button', { type: 'button', id: 'export-json', text: 'JSON' });
  const status = el('p', { id: 'export-status', class: 'desc', role: 'status' });
  const runOf = () => exportRuns.find((r) => r.ctl === sel.value) ?? exportRuns[0];
  csv.addEventListener('click', async () => {
    const r = runOf();
    if (!r) return;
    status.textContent = 'Preparing CSV…';
    try {
      const text = await pool.csv(r.config);
      downloadBlob(new Blob([text], { type: 'text/csv' }), `rotorlab-${state.preset}-${r.ctl}.csv`);
      status.textContent = `Saved rotorlab-${state.preset}-${r.ctl}.csv`;
    } catch (e) {
      status.textContent = `CSV failed: ${e.message}`;
    }
  });
  json.addEventListener('click', () => {
    const r = runOf();
    if (!r) return;
    const doc = {
      rotorlab: rl.version(), preset: state.preset, controller: r.ctl, digest: r.digest, config: r.config,
      metrics: r.metrics, diverged: r.diverged, columns: Object.fromEntries(Object.entries(r.columns).map(([k, v]) => [k, Array.from(v)])),
    };
    downloadBlob(new Blob([JSON.stringify(doc)], { type: 'application/json' }), `rotorlab-${state.preset}-${r.ctl}.json`);
    status.textContent = `Saved rotorlab-${state.preset}-${r.ctl}.json`;
  });
  const link = el('input', { type: 'text', id: 'share-url', readOnly: true, class: 'wide' });
  const copy = el('button', { type: 'button', id: 'copy-link', text: 'Copy link' });
  copy.addEventListener('click', async () => {
    link.select();
    try {
      await navigator.clipboard.writeText(link.value);
      status.textContent = 'Link copied.';
    } catch {
      status.textContent = 'Press Ctrl+C to copy the selected link.';
    }
  });
  const figSel = el('select', { id: 'embed-fig' }, ...FIGURES.map(({ id: f }) => el('option', { value: f, text: f })));
  figSel.addEventListener('change', refreshShare);
  const snippet = el('textarea', { id: 'embed-snippet', readOnly: true, rows: 4, class: 'wide' });
  return section('Export and share', true,
    el('div', { class: 'ctl-row select' }, el('label', { for: 'export-run', text: 'Trace of', class: 'ctl-label' }), sel),
    el('div', { class: 'buttons' }, csv, json),
    el('div', { class: 'ctl-row stack' }, el('label', { for: 'share-url', text: 'Link to this view' }), link),
    el('div', { class: 'buttons' }, copy),
    el('div', { class: 'ctl-row select' }, el('label', { for: 'embed-fig', text: 'Embed figure', class: 'ctl-label' }), figSel),
    el('div', { class: 'ctl-row stack' }, el('label', { for: 'embed-snippet', text: 'iframe snippet' }), snippet),
    status);
}

function refreshExport(runs) {
  const same = exportRuns.map((r) => r.ctl).join() === runs.map((r) => r.ctl).join();
  exportRuns = runs;
  const sel = $('export-run');
  if (!sel || same) return;
  const keep = sel.value;
  sel.replaceChildren(...runs.map((r) => el('option', { value: r.ctl, text: r.label })));
  if (runs.some((r) => r.ctl === keep)) sel.value = keep;
}

function refreshShare() {
  const link = $('share-url');
  if (!link) return;
  link.value = location.href;
  const fig = $('embed-fig').value;
  const q = encodeQuery({
    preset: state.preset, ctl: state.ctl, entries: diff(state.config, presetDefaults(state.preset)), embed: true, fig,
  });
  const src = fullUrlFor(q).replace(/&/g, '&amp;').replace(/"/g, '&quot;');
  $('embed-snippet').value = `<iframe src="${src}" title="rotorlab playground: ${fig}" width="760" height="560" style="border:0;max-width:100%" loading="lazy"></iframe>`;
}

// ---------------------------------------------------------------- embed
function buildEmbedBar(root) {
  const c = controls;
  const open = el('a', { href: '#', target: '_blank', rel: 'noopener', text: 'Open in the playground ↗', id: 'open-full' });
  open.addEventListener('click', () => {
    open.href = location.pathname + encodeQuery({ preset: state.preset, ctl: state.ctl, entries: diff(state.config, presetDefaults(state.preset)) });
  });
  const sel = presetSelect('embed-preset');
  root.append(sel, controllerBoxes('embed'),
    c.check({ id: 'dist', label: 'disturbance', path: 'disturbance.enabled' }).row,
    c.check({ id: 'rbf', label: 'RBF', path: 'controller.proposed.rbf' }).row,
    c.check({ id: 'antisat', label: 'anti-saturation', path: 'controller.proposed.anti_saturation' }).row,
    open);
}

function fitEmbed() {
  const f = figures[0] ?? pathView;
  if (!f) return;
  const n = figures[0] ? f.slots.length : 1;
  const current = f.height;
  const top = f.el.getBoundingClientRect().top + window.scrollY;
  const extra = f.el.getBoundingClientRect().height - n * current - (figures[0] ? 0 : 0);
  const h = Math.max(110, Math.floor((window.innerHeight - top - extra - 12) / n));
  if (Math.abs(h - current) > 2) f.setHeight(h);
}

// ---------------------------------------------------------------- start
const mark = (k) => { (hooks.marks ??= {})[k] = performance.now(); };
mark('main');
async function start() {
  const module = await boot.module;
  mark('compiled');
  await init({ module_or_path: module });
  mark('init');
  pool.init(module).then(() => mark('workers'), (e) => fatal(e));
  catalog = rl.catalogue();
  FIGURES = figureRegistry(catalog);
  FIG = Object.fromEntries(FIGURES.map((f) => [f.id, f]));
  labels = Object.fromEntries(catalog.controllers.map((c) => [c.id, c.label]));
  const parsed = parseQuery(location.search, {
    presets: catalog.scenarios.map((s) => s.id), controllers: catalog.controllers.map((c) => c.id),
    figures: FIGURES.map((f) => f.id), defaults: presetDefaults, validate,
  });
  state = { ...parsed, metric: 'iae' };
  schedule(); // the workers start on it while the page is built
  controls = new Controls({ config: () => state.config, apply, axes: catalog.axes, caps: catalog.caps });
  $('version').textContent = `rotorlab ${rl.version()}`;
  const figRoot = $('figures');
  const onCursor = (idx) => pathView?.setMarker(idx);
  if (state.embed) {
    document.body.classList.add('embed');
    buildEmbedBar($('embed-bar'));
    if (state.fig === 'path') pathView = new PathView(FIG.path, figRoot);
    else if (state.fig === 'metrics') makeMetricsView($('metrics-panel'));
    else figures = [new Figure(FIG[state.fig], figRoot, { height: 150, onCursor })];
    for (const id of ['sidebar', 'metrics-panel', 'notes-panel', 'site-head']) {
      if (!(id === 'metrics-panel' && state.fig === 'metrics')) $(id).hidden = true;
    }
    window.addEventListener('resize', fitEmbed);
  } else {
    buildSidebar($('sidebar'));
    for (const f of FIGURES.filter((x) => x.view === 'time')) figures.push(new Figure(f, figRoot, { onCursor }));
    pathView = new PathView(FIG.path, figRoot);
    makeMetricsView($('metrics-panel'));
    renderNotes($('notes'), rl.paperNotes());
    $('embed-bar').hidden = true;
  }
  const metricSel = $('metric');
  metricSel.replaceChildren(...METRICS.map(([k, n]) => el('option', { value: k, text: n })));
  metricSel.addEventListener('change', () => {
    state.metric = metricSel.value;
    if (lastGood) metricsView.setRuns(lastGood);
  });
  controls.sync(state.config);
  syncPresetUi();
  setMessages('url', parsed.messages);
  updateUrl(true);
  mark('built');
}

function fatal(e) {
  const box = $('messages');
  box.hidden = false;
  box.replaceChildren(el('p', { class: 'msg msg-run', text: `The playground could not start: ${e.message}` }));
  hooks.fatal = e.message;
}
start().catch(fatal);
