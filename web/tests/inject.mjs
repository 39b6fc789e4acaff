// What the e2e tests and the page benchmark add to the page. None of it ships: the
// page only dispatches its documented events and shows its state in the DOM.
//   - an init script: window.__test records every `rotorlab:drawn`, `rotorlab:failed` and
//     `rotorlab-run` event, counts the workers and the simulations they ran, keeps each one's time (runLog: every result, when it came) and the config of every run asked for (posted), and reads the messages, the charts'
//     points (data-points) and, with the wrappers, the charts' data; it puts the faults of
//     __test.studyFaults on the Study panel's next chunks (worker.js's wrapper obeys them);
//   - wrappers served in place of shipped modules (page.route), each importing the real
//     module from `<path>?real`:
//       vendor/uPlot.esm.js  records every chart, so tests can read its data and time window;
//       src/sim.js           the pool with a shorter watchdog (`timeoutMs`) and faults for the
//                            next runs (__test.faults: 'crash' | 'trap' | 'hang');
//       src/worker.js        obeys a job's fault: crashes, hangs, or traps inside
//       pkg/rotorlab.js      simulate() (a RuntimeError, where the worker meets real traps).

function setup({ timeoutMs }) {
  const t = { drawn: [], failed: null, firstPlotMs: null, firstFrameMs: null, plots: new Set(), faults: [], runMs: {}, runLog: [], posted: [], studyFaults: [], timeoutMs, pool: null, workers: 0, results: 0, runs: [] };
  window.__test = t;
  addEventListener('rotorlab:drawn', (e) => {
    t.drawn.push(e.detail);
    if (t.firstPlotMs !== null) return;
    t.firstPlotMs = performance.now();
    requestAnimationFrame(() => { t.firstFrameMs = performance.now(); }); // the frame that shows it
  });
  addEventListener('rotorlab:failed', (e) => { t.failed = e.detail.message; });
  // <rotorlab-figure>: every rotorlab-run event (they bubble out of the shadow root).
  addEventListener('rotorlab-run', (e) => t.runs.push({ id: e.target.id, ...e.detail }));
  const Worker = window.Worker;
  window.Worker = class extends Worker {
    postMessage(m, ...rest) {
      if (m?.type === 'run') t.posted.push({ ctl: m.ctl, config: m.config }); // every run the page asked for
      if (m?.type === 'study' && m.op === 'rows' && t.studyFaults.length) m = { ...m, fault: t.studyFaults.shift() }; // the Study panel's next chunks
      return super.postMessage(m, ...rest);
    }

    constructor(...args) {
      super(...args);
      t.workers++;
      this.addEventListener('message', ({ data }) => {
        if (data.type !== 'result') return;
        t.runMs[data.ctl] = data.ms;
        t.runLog.push({ ctl: data.ctl, ms: data.ms, theory: !!data.theory, at: performance.now() }); // when the page received it
        t.results++; // simulations run, on every worker of the page
      });
    }
  };
  const plot = (id) => [...t.plots].find((u) => u.root.isConnected && u.root.closest('[data-chart]')?.dataset.chart === id);
  /** The middle sample of every series of chart `id` (null if not drawn). */
  t.chartData = (id) => plot(id)?.data.slice(1).map((a) => a[Math.floor(a.length / 2)]) ?? null;
  /** The time window [min, max] of chart `id` (null if not drawn). */
  t.xRange = (id) => { const u = plot(id); return u ? [u.scales.x.min, u.scales.x.max] : null; };
  t.messages = () => [...document.querySelectorAll('#messages p')].map((p) => p.textContent);
  t.iae = () => Object.fromEntries((t.drawn.at(-1)?.runs ?? []).map((r) => [r.ctl, r.metrics.iae]));
  t.points = () => Object.fromEntries([...document.querySelectorAll('[data-chart][data-points]')].map((e) => [e.dataset.chart, Number(e.dataset.points)]));
}

export const WRAPPERS = {
  '/vendor/uPlot.esm.js': `import uPlot from './uPlot.esm.js?real';
export default function Plot(opts, data, target) {
  const u = new uPlot(opts, data, target);
  window.__test.plots.add(u);
  return u;
}
Object.assign(Plot, uPlot);`,
  '/src/sim.js': `import { SimPool as Pool } from './sim.js?real';
export class SimPool extends Pool {
  constructor(opts) {
    const t = window.__test;
    const wrap = (w) => {
      const post = w.postMessage.bind(w);
      w.postMessage = (m, ...rest) => post(m.type === 'run' && t.faults.length ? { ...m, fault: t.faults.shift() } : m, ...rest);
      return w;
    };
    super({ ...opts, workers: opts.workers.map(wrap), makeWorker: () => wrap(opts.makeWorker()), timeoutMs: t.timeoutMs ?? opts.timeoutMs });
    t.pool = this;
  }
}`,
  '/src/worker.js': `import './worker.js?real';
const real = self.onmessage;
self.onmessage = (e) => {
  const { fault } = e.data;
  if (fault === 'hang') return; // never answers: the pool's watchdog replaces this worker
  if (fault === 'crash') return setTimeout(() => { throw new Error('test fault'); });
  self.__trap = fault === 'trap';
  return real(e);
};`,
  '/pkg/rotorlab.js': `export * from './rotorlab.js?real';
export { default } from './rotorlab.js?real';
import { simulate as real } from './rotorlab.js?real';
export function simulate(config) {
  if (self.__trap) throw new WebAssembly.RuntimeError('unreachable (test fault)');
  return real(config);
}`,
};

/**
 * Instruments `page` before it loads: the init script always, the wrappers when
 * `wrap`; `timeoutMs` for the pool's watchdog.
 */
export async function instrument(page, { wrap = true, timeoutMs = null } = {}) {
  await page.addInitScript(setup, { timeoutMs });
  for (const key of wrap ? Object.keys(WRAPPERS) : []) {
    await page.route((url) => url.pathname.endsWith(key) && !url.search, (route) => route.fulfill({ contentType: 'text/javascript', body: WRAPPERS[key] }));
  }
}
