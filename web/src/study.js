// The Study panel: one or two swept parameters, or a Monte Carlo over the world
// models, built as the JSON `rotorlab study` runs (docs/studies.md), planned and
// checked by the core (a StudyPlan) before anything starts, and run in its own pool
// of workers (studypool.js). Its parts: the questions and metrics (studypresets.js),
// the form (studyform.js), the running (studyrun.js) and the plots, readout and win
// rates (studyresults.js, drawing with studyplots.js). Here they are wired together
// with the page: a click (or Enter) on a cell or point loads that exact run (the
// plan's config of it) into the main figures; the exports; the address (`study=JSON`,
// `smetric=`). The page dispatches `rotorlab:study` on window at each step (see docs/playground.md).
import * as rl from '../pkg/rotorlab.js';
import { downloadBlob } from './charts.js';
import { quote, recordEveryFor } from './state.js';
import { buildForm } from './studyform.js';
import { StudyPool } from './studypool.js';
import { DEFAULT_METRIC, STUDY_METRICS, STUDY_PRESETS, parameterList } from './studypresets.js';
import { buildResults } from './studyresults.js';
import { studyRunner } from './studyrun.js';

const MAX_URL_STUDY = 8000; // characters of the address's study

/**
 * Builds the panel into `root`. page: { cat, store, module, makeWorker, mainBusy(),
 * writeUrl(), study (the address's study text or null), smetric }.
 * Returns { param() → the study's JSON for the address or null, smetric(), pool }.
 */
export function buildStudy(root, page) {
  const { cat } = page;
  const ids = cat.controllers.map((c) => c.id);
  const label = (id) => cat.controllers.find((c) => c.id === id)?.label ?? id;
  const params = parameterList(cat);
  const pool = new StudyPool({ makeWorker: page.makeWorker, module: page.module, yieldTo: page.mainBusy });
  const form = buildForm(cat, params);
  const { metricSel, runBtn, status, json, expJson, expCsv, expOut, readJson, writeJson, fillForm, showError } = form;
  const results = buildResults({
    label, metric: () => metricSel.value, axisLabel: (p) => params.find((x) => x.path === p)?.label ?? p, onPick: (run, idx) => load(run, idx),
  });
  root.append(...form.nodes, ...results.nodes);
  const emit = (detail) => window.dispatchEvent(new CustomEvent('rotorlab:study', { detail }));
  const runner = studyRunner({ pool, form, results, emit, onStart: () => page.writeUrl() });
  const start = (spec) => runner.start(spec);

  form.cancelBtn.addEventListener('click', () => runner.cancel());
  runBtn.addEventListener('click', () => {
    const spec = readJson();
    if (spec) start(spec);
  });
  metricSel.addEventListener('change', () => {
    const cur = runner.current();
    if (cur) { results.setup(cur); results.draw(cur); results.wins(cur); }
    page.writeUrl();
  });

  // --- a run into the main figures
  function load(run, idx) {
    const { plan, info } = run;
    let at, configs;
    try {
      at = plan.describe(idx);
      // Every controller's run of the same cell and draw.
      configs = info.controllers.map((_, c) => plan.config(plan.indexOf(at.cell, at.draw, c)));
    } catch (e) {
      return showError(String(e.message ?? e));
    }
    const norm = (c) => JSON.stringify({ ...c, record_every: 0 });
    const clicked = at.position;
    // The base config from which the page's controllers (controllerConfig) give the
    // most of this cell's runs exactly; the clicked one always.
    let best = null;
    for (const k of [clicked, ...info.controllers.keys()]) {
      const base = configs[k];
      const ctl = info.controllers.filter((id, c) => ids.includes(id) && norm(rl.controllerConfig(base, id)) === norm(configs[c]));
      if (ctl.includes(info.controllers[clicked]) && (!best || ctl.length > best.ctl.length)) best = { base, ctl };
    }
    if (!best) best = { base: configs[clicked], ctl: [info.controllers[clicked]] };
    const config = { ...best.base, record_every: recordEveryFor(best.base.dt) };
    try {
      rl.effectiveConfig(config, undefined);
    } catch (e) {
      return showError(String(e.message ?? e));
    }
    page.store.dispatch({ type: 'load', preset: run.spec.scenario, config, ctl: ids.filter((id) => best.ctl.includes(id)) });
    results.describe(run, idx);
    status.textContent = `Loaded run ${idx} (${label(at.controller)}${at.cell_label ? `, ${at.cell_label}` : ''}) into the figures above, with ${best.ctl.map(label).join(', ')}.`;
    emit({ state: 'loaded', index: idx, controller: at.controller, ctl: best.ctl });
  }

  // --- export
  const save = (blob, name) => {
    downloadBlob(blob, name);
    status.textContent = `Saved ${name}.`;
  };
  expJson.addEventListener('click', () => {
    const spec = runner.current()?.spec ?? readJson();
    if (spec) save(new Blob([JSON.stringify(spec, null, 2) + '\n'], { type: 'application/json' }), 'rotorlab-study.json');
  });
  expCsv.addEventListener('click', async () => {
    const cur = runner.current();
    if (cur?.state !== 'done') return;
    try { save(new Blob([await pool.call('csv', cur.spec, cur.rows)], { type: 'text/csv' }), 'rotorlab-study-rows.csv'); } catch (e) { showError(`CSV: ${e.message}`); }
  });
  expOut.addEventListener('click', async () => {
    const cur = runner.current();
    if (cur?.state !== 'done') return;
    try { save(new Blob([JSON.stringify(await pool.call('output', cur.spec, cur.rows), null, 1)], { type: 'application/json' }), 'rotorlab-study-output.json'); } catch (e) { showError(`Results: ${e.message}`); }
  });

  // --- the address
  const fromUrl = () => {
    if (page.smetric !== null && page.smetric !== undefined) {
      if (STUDY_METRICS.some(([k]) => k === page.smetric)) metricSel.value = page.smetric;
      else showError(`smetric: ${quote(page.smetric)} is not a study metric (${STUDY_METRICS.map(([k]) => k).join(', ')}); showing ${DEFAULT_METRIC}.`);
    }
    if (page.study === null || page.study === undefined) {
      const p = STUDY_PRESETS['gain-map-z'];
      fillForm(p.spec);
      writeJson(p.spec);
      return;
    }
    root.scrollIntoView?.({ block: 'start' });
    if (page.study.length > MAX_URL_STUDY) return showError(`study: the address's study is ${page.study.length} characters; at most ${MAX_URL_STUDY}.`);
    json.value = page.study;
    const spec = readJson();
    if (!spec) return;
    writeJson(spec);
    fillForm(spec);
    start(spec);
  };
  fromUrl();
  return {
    param: () => (runner.current() ? JSON.stringify(runner.current().spec) : null),
    smetric: () => (metricSel.value === DEFAULT_METRIC ? null : metricSel.value),
    pool,
  };
}
