// The Study panel's questions and vocabulary: the metrics it can show, the world
// models' fields a study may sweep or draw beside the controls' own, the preset
// questions, and the list of parameters the form offers. Plain data and pure
// functions; the core checks every path when a study is planned.
import { CONTROL_SPECS } from './controlspecs.js';

export const STUDY_METRICS = [
  ['iae.xyz', 'IAE x + y + z'], ['iae.x', 'IAE x'], ['iae.y', 'IAE y'], ['iae.z', 'IAE z'],
  ['iae.phi', 'IAE φ'], ['iae.theta', 'IAE θ'], ['iae.psi', 'IAE ψ'],
  ['peak_cmd.u1', 'peak commanded U1'], ['time_saturated.u1', 'time U1 saturated'],
];
export const DEFAULT_METRIC = 'iae.z';
export const DOF = { x: 'x', y: 'y', z: 'z', phi: 'φ', theta: 'θ', psi: 'ψ' };

// The world models' fields a study may sweep or draw, beside the controls' own
// (a disturbance term's field: its words and unit from the catalogue's term table,
// through worldOf).
const WORLD = [
  { path: 'plant.m', label: 'true plant mass m', min: 0.3, max: 1.5, unit: 'kg' },
  { path: 'params.m', label: "controllers' model mass m", min: 0.3, max: 1.5, unit: 'kg' },
  { path: 'disturbance.scale', label: 'Δ scale (Eq. 50)', min: 0, max: 3 },
  { path: 'disturbance.omega', label: 'Δ frequency ω (Eq. 50)', min: 0.1, max: 5, unit: 'rad/s' },
  { path: 'disturbance.terms.0.peak', term: ['gust', 'peak'], min: 0, max: 10 },
  { path: 'disturbance.terms.0.t0', term: ['gust', 't0'], min: 0, max: 30 },
  { path: 'actuator.time_constant', label: 'actuator lag τ', min: 0, max: 0.2, unit: 's' },
  { path: 'random_seed', label: 'random_seed (noise terms, sensor noise)', seedOnly: true },
];

export const STUDY_PRESETS = {
  'rbf-gust': {
    title: 'RBF under a gust (E: gust peak swept, with and without the RBF)', metric: 'iae.x',
    spec: { scenario: 'E', controllers: ['proposed', 'proposed-no-rbf'], sweep: [{ path: 'disturbance.terms.0.peak', linspace: [0, 8, 17] }] },
  },
  heavier: {
    title: '20 % heavier plant (B: true mass 0.65 → 0.78 kg, PD and proposed with and without the RBF)', metric: 'iae.z',
    spec: { scenario: 'B', controllers: ['pd', 'proposed-no-rbf', 'proposed'], sweep: [{ path: 'plant.m', linspace: [0.65, 0.78, 14] }] },
  },
  'gain-map-z': {
    title: 'Gain map of the z loop (B: proposed k1 × k2, 21 × 21, 30 s)', metric: 'iae.z',
    spec: { scenario: 'B', controllers: ['proposed'], set: { duration: 30 }, sweep: [{ path: 'controller.proposed.gains.z.k1', linspace: [0.5, 5, 21] }, { path: 'controller.proposed.gains.z.k2', linspace: [0.5, 5, 21] }] },
  },
  'random-world': {
    title: 'PD vs proposed, random world (B: mass, Δ scale and frequency drawn, 100 draws)', metric: 'iae.z',
    spec: {
      scenario: 'B', controllers: ['pd', 'proposed'],
      random: [{ path: 'plant.m', uniform: [0.55, 0.85] }, { path: 'disturbance.scale', normal: [1, 0.3] }, { path: 'disturbance.omega', uniform: [0.5, 2] }],
      runs: 100, seed: 1,
    },
  },
};

/** The metric `key` (a STUDY_METRICS id) of a row's metrics; NaN if absent. */
export function metricOf(metrics, key) {
  if (!metrics) return NaN;
  if (key === 'iae.xyz') return metrics.iae.x + metrics.iae.y + metrics.iae.z;
  const [a, b] = key.split('.');
  const v = metrics[a]?.[b];
  return typeof v === 'number' ? v : NaN;
}

/** WORLD with each term field's label and unit read from `cat.disturbance_terms` (scenario E's first term is a gust on x). */
export function worldOf(cat) {
  return WORLD.map((w) => {
    if (!w.term) return w;
    const f = cat.disturbance_terms.find((k) => k.id === w.term[0])?.fields.find((x) => x.name === w.term[1]);
    if (!f) throw new Error(`the catalogue has no ${w.term.join(' field ')}`);
    return { ...w, label: `first disturbance term: ${w.term[0]} ${f.name}, ${f.meaning} (scenario E)`, unit: f.unit };
  });
}

/** The parameters the form offers: [{ path, label, min, max, log }] (the controls, each gain per axis, the world models). */
export function parameterList(cat) {
  const out = [];
  for (const id of ['duration', 'u1max', 'dist-scale', 'rbf-width']) {
    const s = CONTROL_SPECS[id];
    out.push({ path: s.path, label: s.label + (s.unit ? ` (${s.unit})` : ''), min: s.min, max: s.max, log: !!s.log });
  }
  for (const w of worldOf(cat)) if (!w.seedOnly) out.push({ ...w, label: w.label + (w.unit ? ` (${w.unit})` : '') });
  for (const k of cat.kinds) {
    const name = k.title.replace(/ \(.*\)$/, '');
    for (const p of k.tuning) {
      for (const a of cat.axes) {
        const r = a.position ? p.pos : p.att;
        out.push({ path: `${k.gains_path}.${a.id}.${p.key}`, label: `${name}: ${p.label} (${a.symbol})`, min: r[0], max: r[1], log: !!p.log });
      }
    }
  }
  return out;
}
