// The controls a page can show by id: the sidebar builds its own from these, and a
// <rotorlab-figure controls="…"> picks some. Besides the named ones below, a gain is
// `KIND-LOOP-KEY`: KIND a controller kind of the catalogue, LOOP `pos` (x, y, z
// together), `att` (φ, θ, ψ together) or one axis id, KEY one of the kind's tuning keys
// (e.g. `proposed-z-k1`, `pd-pos-kp`).
import { quote } from './state.js';

export const DT_VALUES = [0.0001, 0.0002, 0.0005, 0.001, 0.002, 0.005, 0.01];

export const CONTROL_SPECS = {
  duration: { type: 'number', label: 'duration T', path: 'duration', min: 1, max: 120, step: 1, unit: 's' },
  dt: { type: 'number', label: 'step dt', path: 'dt', values: DT_VALUES, min: 1e-4, max: 1e-2, unit: 's', hint: 'integration and control step; the trace is kept at about 100 Hz' },
  u1max: { type: 'number', label: 'U1 limit', path: 'limits.u1.max', min: 10, max: 200, step: 1, unit: 'N', hint: 'Eq. 45: 0 ≤ U1 ≤ 107 N' },
  dist: { type: 'check', label: 'disturbance Δ (Eq. 50)', path: 'disturbance.enabled' },
  'dist-scale': { type: 'number', label: 'Δ scale', path: 'disturbance.scale', min: 0, max: 3, step: 0.05, unit: '×' },
  attref: {
    type: 'select', label: 'φd, θd derivative', path: 'cascade.attitude_ref_derivative',
    options: [['backward', 'backward difference'], ['zero', 'zero'], ['dirty', 'dirty derivative']],
    hint: 'φd and θd (Eq. 7) have no analytic derivative',
  },
  rbf: { type: 'check', label: 'RBF disturbance estimator', path: 'controller.proposed.rbf', hint: '“Proposed, no RBF” always runs without it' },
  antisat: { type: 'check', label: 'anti-saturation (λ, Eq. 27)', path: 'controller.proposed.anti_saturation' },
  'filter-start': { type: 'select', label: 'filter start a(0)', path: 'controller.proposed.filter_start', options: [['xbar2', 'x̄2(0) (as printed)'], ['zero', '0 (Fig. 9)']] },
  'rbf-width': { type: 'number', label: 'RBF width', path: 'controller.proposed.rbf_width', min: 0.1, max: 20, log: true },
};

/** The spec of control `id` for catalogue `cat`, or null. */
export function controlSpec(id, { kinds, axes }) {
  if (Object.hasOwn(CONTROL_SPECS, id)) return CONTROL_SPECS[id];
  const m = /^([a-z]+(?:-[a-z]+)*?)-(pos|att|[a-z]+)-([a-z0-9_]+)$/.exec(id);
  if (!m) return null;
  const [, k, loop, key] = m;
  const kind = kinds.find((x) => x.id === k);
  const p = kind?.tuning.find((x) => x.key === key);
  const list = loop === 'pos' ? axes.filter((a) => a.position) : loop === 'att' ? axes.filter((a) => !a.position) : axes.filter((a) => a.id === loop);
  if (!p || !list.length) return null;
  const range = list[0].position ? p.pos : p.att;
  const loopName = list.length > 1 ? list.map((a) => a.symbol).join(', ') : list[0].symbol;
  return {
    type: 'number', label: `${p.label} (${loopName})`, hint: p.hint, log: p.log, step: p.step,
    min: range[0], max: range[1], paths: list.map((a) => `${kind.gains_path}.${a.id}.${p.key}`),
  };
}

/** Every control id a page may name (the gains by group and by axis). */
export function controlIds({ kinds, axes }) {
  const gains = kinds.flatMap((k) => k.tuning.flatMap((p) => ['pos', 'att', ...axes.map((a) => a.id)].map((l) => `${k.id}-${l}-${p.key}`)));
  return [...Object.keys(CONTROL_SPECS), ...gains];
}

/**
 * The config paths the sidebar's controls set (every control, every gain of every axis,
 * the RBF centres). Not record_every: it follows dt, and a link that sets it otherwise
 * has no control to show it.
 */
export function controlledPaths(cat) {
  const out = new Set(['controller.proposed.rbf_centres']);
  for (const id of controlIds(cat)) {
    const s = controlSpec(id, cat);
    for (const p of s?.paths ?? (s?.path ? [s.path] : [])) out.add(p);
  }
  return out;
}

/** Checks a list of control ids; throws an Error naming the first unknown one. */
export function checkControls(ids, cat, extra = []) {
  for (const id of ids) {
    if (!extra.includes(id) && !controlSpec(id, cat)) {
      throw new Error(`controls: ${quote(id)} is not a control (${[...extra, ...Object.keys(CONTROL_SPECS)].join(', ')}, or a gain such as proposed-z-k1)`);
    }
  }
}

/** Builds control `id` (its DOM id is `prefix + id`) on `controls` (a Controls); returns the control. */
export function makeControl(controls, id, cat, prefix = '') {
  const spec = controlSpec(id, cat);
  if (!spec) throw new Error(`no control ${id}`);
  const { type, ...opts } = spec;
  return controls[type]({ ...opts, id: prefix + id });
}
