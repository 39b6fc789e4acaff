// The sidebar (scenario, simulation, one section per controller kind of the core's
// catalogue, export and share) and the embed bar. They read and change the page
// state through the store only. page = { cat, store, controls, pool, figureIds,
// presetDefaults(preset), presetDiff(config, preset) (core.js), query(extra) → query string, version }.
import { downloadBlob } from './charts.js';
import { controllerPicker } from './picker.js';
import { el } from './controls.js';
import { controlledPaths, makeControl } from './controlspecs.js';
import { formatValue } from './state.js';
import { offlinePage } from './offline.js';

const $ = (id) => document.getElementById(id);
const section = (title, open, ...kids) => el('details', { open, class: 'panel' }, el('summary', { text: title }), ...kids);

function presetSelect({ cat, store }, id) {
  const sel = el('select', { id },
    ...cat.scenarios.map((s) => el('option', { value: s.id, text: `${s.id}: ${s.title} (${s.paper})` })));
  sel.value = store.get().preset;
  sel.addEventListener('change', () => store.dispatch({ type: 'preset', preset: sel.value }));
  return el('div', { class: 'ctl-row stack' }, el('label', { for: id, text: 'Preset (scenario)', class: 'ctl-label' }), sel);
}

/** The controls follow the state: all on a preset, the boxes on a controller change, the export list on a draw, the share panel after a change. */
export function follow(page) {
  const controlled = controlledPaths(page.cat);
  const sync = (s) => {
    page.controls.sync(s.config);
    for (const sel of document.querySelectorAll('#preset, #embed-preset')) sel.value = s.preset;
    const d = $('preset-desc');
    if (d) d.textContent = page.cat.scenarios.find((x) => x.id === s.preset).description;
    showUncontrolled(page, s, controlled);
  };
  sync(page.store.get());
  if (page.store.get().shown) refreshExport(page.store.get().shown.runs); // drawn before the sidebar was built
  refreshShare(page);
  let shareTimer = null; // the share panel follows the address, a moment after the last change
  page.store.subscribe((s, prev, action) => {
    if (action.type === 'preset' || action.type === 'load') sync(s);
    if (s.ctl !== prev.ctl) for (const box of document.querySelectorAll('input[data-ctl]')) box.checked = s.ctl.includes(box.dataset.ctl);
    if (s.shown !== prev.shown) {
      refreshExport(s.shown.runs);
      refreshShare(page); // the link carries the drawn run's digest
    }
    if (s.config !== prev.config) showUncontrolled(page, s, controlled);
    if (s.config !== prev.config || s.ctl !== prev.ctl) {
      clearTimeout(shareTimer);
      shareTimer = setTimeout(() => refreshShare(page), 250);
    }
  });
}

// What the config sets beyond the preset that no control here shows (a link's plant.m,
// a loaded study run's sensor noise), so that a figure never differs from the preset
// without a word on the page. At most SHOWN entries, then how many more. controlled:
// the paths the controls write (controlspecs.js controlledPaths).
const SHOWN = 6;
function showUncontrolled(page, s, controlled) {
  const box = $('preset-extra');
  if (!box) return;
  const extra = page.presetDiff(s.config, s.preset).filter(([p]) => !controlled.has(p));
  box.hidden = extra.length === 0;
  const list = extra.slice(0, SHOWN).map(([p, v]) => `${p} = ${formatValue(v)}`).join('; ');
  box.textContent = extra.length ? `Also set, with no control here: ${list}${extra.length > SHOWN ? `; and ${extra.length - SHOWN} more` : ''}.` : '';
}

export function buildSidebar(root, page) {
  const { cat, store, controls: c } = page;
  const reset = el('button', { type: 'button', text: 'Reset to the preset' });
  reset.addEventListener('click', () => store.dispatch({ type: 'preset', preset: store.get().preset }));
  root.append(section('Scenario', true, presetSelect(page, 'preset'), el('p', { id: 'preset-desc', class: 'desc' }), el('p', { id: 'preset-extra', class: 'desc', hidden: true }), controllerPicker(page, { prefix: 'main' }).el, reset));

  const make = (id) => makeControl(c, id, cat);
  root.append(section('Simulation', true, ...['duration', 'dt', 'u1max', 'dist', 'dist-scale', 'attref'].map((id) => make(id).row)));

  // The settings of controller.proposed besides its gains.
  const extra = {
    proposed: () => [
      ...['rbf', 'antisat', 'filter-start', 'rbf-width'].map(make),
      ...c.centres('rbf', () => page.presetDefaults(store.get().preset).controller.proposed.rbf_centres),
    ],
  };
  for (const kind of cat.kinds) {
    const presets = cat.controllers.filter((x) => x.kind === kind.id);
    const open = presets.some((x) => store.get().ctl.includes(x.id));
    const name = presets.map((x) => x.label).sort((x, y) => x.length - y.length)[0] ?? kind.title; // "Proposed"
    const gains = c.gains({ id: kind.id, base: kind.gains_path, title: name, params: kind.tuning });
    root.append(section(kind.title, open, ...(extra[kind.id]?.() ?? []).map((x) => x.row), gains.row));
  }
  root.append(buildShare(page));
}

// ---------------------------------------------------------------- export & share
function buildShare(page) {
  const { store, pool, figureIds, version } = page;
  const sel = el('select', { id: 'export-run' });
  const csv = el('button', { type: 'button', id: 'export-csv', text: 'CSV' });
  const json = el('button', { type: 'button', id: 'export-json', text: 'JSON' });
  const status = el('p', { id: 'export-status', class: 'desc', role: 'status' });
  const runOf = () => {
    const runs = store.get().shown?.runs ?? [];
    return runs.find((r) => r.ctl === sel.value) ?? runs[0];
  };
  const save = (r, ext, blob) => {
    const name = `rotorlab-${store.get().preset}-${r.ctl}.${ext}`;
    downloadBlob(blob, name);
    status.textContent = `Saved ${name}`;
  };
  csv.addEventListener('click', async () => {
    const r = runOf();
    if (!r) return;
    status.textContent = 'Preparing CSV…';
    try {
      save(r, 'csv', new Blob([await pool.csv(r.config)], { type: 'text/csv' }));
    } catch (e) {
      status.textContent = `CSV failed: ${e.message}`;
    }
  });
  json.addEventListener('click', () => {
    const r = runOf();
    if (!r) return;
    const doc = {
      rotorlab: version, preset: store.get().preset, controller: r.ctl, digest: r.digest, config: r.config,
      metrics: r.metrics, diverged: r.diverged, columns: Object.fromEntries(Object.entries(r.columns).map(([k, v]) => [k, Array.from(v)])),
    };
    save(r, 'json', new Blob([JSON.stringify(doc)], { type: 'application/json' }));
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
  const figSel = el('select', { id: 'embed-fig' }, ...figureIds.map((f) => el('option', { value: f, text: f })));
  figSel.addEventListener('change', () => refreshShare(page));
  const snippet = el('textarea', { id: 'embed-snippet', readOnly: true, rows: 4, class: 'wide' });
  const offline = el('button', { type: 'button', id: 'export-offline', text: 'Offline page (one file)' });
  offline.addEventListener('click', async () => {
    status.textContent = 'Preparing the offline page…';
    try {
      const name = `rotorlab-${store.get().preset}.html`;
      downloadBlob(await offlinePage(page.query()), name);
      status.textContent = `Saved ${name}: one file that opens from disk, with this state built in.`;
    } catch (e) {
      status.textContent = `Offline page failed: ${e.message}`;
    }
  });
  return section('Export and share', true,
    el('div', { class: 'ctl-row select' }, el('label', { for: 'export-run', text: 'Trace of', class: 'ctl-label' }), sel),
    el('div', { class: 'buttons' }, csv, json),
    el('div', { class: 'ctl-row stack' }, el('label', { for: 'share-url', text: 'Link to this view' }), link),
    el('div', { class: 'buttons' }, copy),
    el('div', { class: 'ctl-row select' }, el('label', { for: 'embed-fig', text: 'Embed figure', class: 'ctl-label' }), figSel),
    el('div', { class: 'ctl-row stack' }, el('label', { for: 'embed-snippet', text: 'iframe snippet' }), snippet),
    el('div', { class: 'buttons' }, offline),
    status);
}

function refreshExport(runs) {
  const sel = $('export-run');
  if (!sel || [...sel.options].map((o) => o.value).join() === runs.map((r) => r.ctl).join()) return;
  const keep = sel.value;
  sel.replaceChildren(...runs.map((r) => el('option', { value: r.ctl, text: r.label })));
  if (runs.some((r) => r.ctl === keep)) sel.value = keep;
}

export function refreshShare({ query, shareQuery }) {
  const link = $('share-url');
  if (!link) return;
  const s = window.location;
  link.value = s.origin + s.pathname + shareQuery() + s.hash;
  const fig = $('embed-fig').value;
  const src = (s.origin + s.pathname + query({ embed: true, fig })).replace(/&/g, '&amp;').replace(/"/g, '&quot;');
  $('embed-snippet').value = `<iframe src="${src}" title="rotorlab playground: ${fig}" width="760" height="560" style="border:0;max-width:100%" loading="lazy"></iframe>`;
}

// ---------------------------------------------------------------- embed
export function buildEmbedBar(root, page) {
  const c = page.controls;
  const open = el('a', { href: '#', target: '_blank', rel: 'noopener', text: 'Open in the playground ↗', id: 'open-full' });
  open.addEventListener('click', () => { open.href = location.pathname + page.query(); });
  root.append(presetSelect(page, 'embed-preset'), controllerPicker(page, { prefix: 'embed' }).el,
    c.check({ id: 'dist', label: 'disturbance', path: 'disturbance.enabled' }).row,
    c.check({ id: 'rbf', label: 'RBF', path: 'controller.proposed.rbf' }).row,
    c.check({ id: 'antisat', label: 'anti-saturation', path: 'controller.proposed.anti_saturation' }).row,
    open);
}
