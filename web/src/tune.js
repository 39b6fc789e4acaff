// The Tune panel: a controller's gains tuned by CMA-ES on training worlds and tested
// on held-out ones, as `rotorlab tune SPEC.json` runs it (docs/fair.md), to the bit.
// Its parts: the form (tuneform.js, with the Study form's draws), the running
// (tunerun.js: the core's Tuner on this thread, each batch on the Study panel's
// workers) and the plots (tuneplots.js). Here they are wired with the page: Load best
// puts the best values into the main figures (the config the core makes of them, on
// the scenario as it is), the exports, the address (`tune=JSON`), and, below the
// panel, the fair comparison (fair.js). The page dispatches `rotorlab:tune` on window
// at each step and `rotorlab:fair` for the fair section (see docs/playground.md).
import * as rl from '../pkg/rotorlab.js';
import { downloadBlob } from './charts.js';
import { recordEveryFor } from './state.js';
import { buildFair } from './fair.js';
import { parameterList } from './studypresets.js';
import { buildTuneForm, gainOptions } from './tuneform.js';
import { buildTunePlots } from './tuneplots.js';
import { tuneRunner } from './tunerun.js';

const MAX_URL_TUNE = 8000; // characters of the address's tune

/**
 * Builds the Tune panel into `root` and the fair section into `fairRoot`. page: { cat,
 * store, pool (the Study panel's StudyPool), writeUrl(), tune (the address's tune text
 * or null) }. Returns { param() → the tune's JSON for the address or null }.
 */
export function buildTune(root, fairRoot, page) {
  const { cat } = page;
  const params = parameterList(cat);
  const form = buildTuneForm(cat, params, (s, c) => rl.defaultConfig(s, c));
  const plots = buildTunePlots();
  const { runBtn, loadBtn, expJson, expOut, status, json, readJson, writeJson, fillForm, showError } = form;
  root.append(...form.nodes, ...plots.nodes);
  const emit = (detail) => window.dispatchEvent(new CustomEvent('rotorlab:tune', { detail }));
  // A parameter's name: the gain's (the tuned controller's options), else the path.
  const label = (path, p) => {
    const same = (o) => o.path === path && (o.also ?? []).join() === (p.also ?? []).join();
    return cat.controllers.flatMap((c) => gainOptions(cat, c.id)).find(same)?.label ?? params.find((x) => x.path === path)?.label ?? path;
  };
  const runner = tuneRunner({ pool: page.pool, form, plots, label, emit, onStart: () => page.writeUrl() });

  runBtn.addEventListener('click', () => {
    const spec = readJson();
    if (spec) runner.start(spec);
  });
  form.cancelBtn.addEventListener('click', () => runner.cancel());

  // --- the best values into the main figures: the config the core makes of the
  // scenario, the preset, `set` and the values (the tune's `config`), no training draw.
  loadBtn.addEventListener('click', () => {
    const cur = runner.current();
    const best = cur?.tuner.best();
    if (!best) return;
    const { spec } = cur;
    let config;
    try {
      const plan = new rl.StudyPlan({ scenario: spec.scenario, controllers: [spec.controller], set: { ...(spec.set ?? {}), ...best.values } });
      try { config = plan.config(0); } finally { plan.free(); }
      config = { ...config, record_every: recordEveryFor(config.dt) };
      rl.effectiveConfig(config, undefined);
    } catch (e) {
      return showError(String(e.message ?? e));
    }
    page.store.dispatch({ type: 'load', preset: spec.scenario, config, ctl: [spec.controller] });
    const name = cat.controllers.find((c) => c.id === spec.controller)?.label ?? spec.controller;
    status.textContent = `Loaded the best values (evaluation ${best.eval}) into the figures above: ${name} on scenario ${spec.scenario} as it is (no training draw).`;
    emit({ state: 'loaded', eval: best.eval, values: best.values, config });
  });

  // --- export
  const save = (text, name) => {
    downloadBlob(new Blob([text], { type: 'application/json' }), name);
    status.textContent = `Saved ${name}.`;
  };
  expJson.addEventListener('click', () => {
    const spec = runner.current()?.spec ?? readJson();
    if (spec) save(JSON.stringify(spec, null, 2) + '\n', 'rotorlab-tune.json');
  });
  expOut.addEventListener('click', () => {
    const out = runner.current()?.output;
    if (out) save(JSON.stringify(out, null, 2) + '\n', 'rotorlab-tune-output.json');
  });

  // --- the address: a tune given there fills the form and runs; a bad one is named
  // beside its field, and the form keeps its text.
  const fromUrl = () => {
    if (page.tune === null || page.tune === undefined) {
      const spec = form.defaultSpec();
      fillForm(spec);
      writeJson(spec);
      return;
    }
    root.scrollIntoView?.({ block: 'start' });
    if (page.tune.length > MAX_URL_TUNE) return showError(`tune: the address's tune is ${page.tune.length} characters; at most ${MAX_URL_TUNE}.`);
    json.value = page.tune;
    const spec = readJson();
    if (!spec) return;
    fillForm(spec);
    // The workers run one job at a time: a study from the same address goes first
    // (a bad tune is named at once: start() checks it before anything runs).
    let valid = true;
    try { new rl.Tuner(spec).free(); } catch { valid = false; }
    const go = () => {
      if (valid && page.pool.job) {
        status.textContent = 'Waiting for the Study panel’s runs to finish…';
        return setTimeout(go, 250);
      }
      runner.start(spec).then((ok) => { if (ok) writeJson(spec); });
    };
    go();
  };
  fromUrl();
  buildFair(fairRoot, { pool: page.pool, emit: (detail) => window.dispatchEvent(new CustomEvent('rotorlab:fair', { detail })) });
  return {
    // The tune run last; before any, the address's own text (a bad one stays there, as in the form).
    param: () => (runner.current() ? JSON.stringify(runner.current().spec) : page.tune ?? null),
  };
}
