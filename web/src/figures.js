// Every figure of the page, one entry each: adding a figure is adding an entry.
//   { id, title, view, columns, note?, charts? }
// view: 'time' (uPlot charts, charts.js), 'path' (path3d.js), 'metrics' (metrics.js) or
// one of the theory views (theory.js: 'stability', 'antiwindup'; rbfmap.js; law.js);
// theory: it reads the theory.record columns or report (the page records them for the
// primary proposed run only while such a figure is shown); page: the playground page
// only (not a <rotorlab-figure>, whose runs do not record the theory);
// columns: the trace columns it reads (a test checks them against the core's and
// against what its series read); charts (time views): [{ id, y, series(runs) → lines, empty }].
// Symbols and units come from the core's catalogue; the colours are the page's.

// Okabe and Ito's colour-blind-safe palette, darkened where needed for 3:1 against
// white (projectors too). Colour is never the only cue: each controller also has a
// marker shape along its lines and in the legend (charts.js draws them), and dashes
// keep their one meaning (commanded, references, limits).
export const CTL_COLOURS = {
  proposed: '#0072b2',
  'proposed-no-rbf': '#b8468f',
  backstepping: '#007f5f',
  lqr: '#946200',
  pd: '#d55e00',
  pid: '#6a3d9a',
};
export const CTL_MARKERS = {
  proposed: 'circle',
  'proposed-no-rbf': 'square',
  backstepping: 'triangle',
  lqr: 'diamond',
  pd: 'cross',
  pid: 'plus',
};
const AXIS_COLOURS = { x: '#c4261d', y: '#007a55', z: '#0050a0', phi: '#b35c00', theta: '#7a3fa0', psi: '#1f7f8f' };
const REF = '#111111';
export const DASH = [7, 5];
export const DOT = [2, 4];
// What a run has is read from its config, never from its id.
const proposed = (run) => run.config.controller.kind === 'proposed';
// The run the RBF figures draw: the first proposed one with the RBF on.
export const rbfRun = (runs) => runs.find((r) => proposed(r) && r.config.controller.proposed.rbf);

// A line: { label, stroke, width, dash, marker, col (column name) | data (array), run }
const ctlSeries = (runs, col, extra = {}) =>
  runs.map((r) => ({ label: r.label, stroke: CTL_COLOURS[r.ctl], marker: CTL_MARKERS[r.ctl], width: 2, run: r, col, ...extra }));
const refSeries = (runs, col, label) => ({ label, stroke: REF, width: 1.5, dash: DASH, run: runs[0], col });
const constSeries = (runs, value, label) => ({
  label, stroke: '#555', width: 1.5, dash: DOT, data: new Float64Array(runs[0].rows).fill(value),
});
const cmdApplied = (runs, c) => [
  ...ctlSeries(runs, `${c}_cmd`, { dash: DASH, width: 1.5, label: (r) => `${r.label} commanded` }),
  ...ctlSeries(runs, c, { label: (r) => `${r.label} applied` }),
];
// The run the theory figures read: the proposed one recorded with theory.record (main.js).
export const theoryRun = (runs) => runs.find((r) => r.theory?.stability);
// A log axis shows only positive values; the rest become gaps, and so do values ten
// decades below the line's largest (uPlot's log ticks loop forever near subnormals).
const positive = (a) => {
  let max = 0;
  for (let i = 0; i < a.length; i++) if (a[i] > max) max = a[i];
  const floor = Math.max(1e-290, max * 1e-10);
  const out = [];
  for (let i = 0; i < a.length; i++) out.push(a[i] >= floor ? a[i] : null);
  return out;
};
const time = (id, title, charts, note) => ({ id, title, note, view: 'time', charts, columns: [...new Set(charts.flatMap((c) => c.columns))] });

/** The figures for a catalogue (rotorlab's `catalogue()`: axes, inputs, columns). */
export function figureRegistry({ axes, inputs, columns }) {
  // positive() of each column, kept as long as its run (a run's columns never change):
  // a figure given the same run again hands its charts the same arrays, which
  // charts.js then neither compares value by value nor redraws.
  const positives = new WeakMap();
  const positiveOf = (a) => {
    let p = positives.get(a);
    if (!p) positives.set(a, (p = positive(a)));
    return p;
  };
  const unit = (col) => columns.find((c) => c.name === col)?.unit;
  const input = Object.fromEntries(inputs.map((i) => [i.id, i]));
  const pos = axes.filter((a) => a.position);
  const att = axes.filter((a) => !a.position);
  const u1 = input.u1;
  const estimate = (id, group, empty) => ({
    id, y: `Δ (${unit(`delta_${group[0].id}`)})`, empty, columns: group.flatMap((a) => [`dhat_${a.id}`, `delta_${a.id}`]),
    series: (runs) => {
      const r = rbfRun(runs);
      return !r ? [] : group.flatMap((a) => [
        { label: `Δ̂ ${a.symbol}`, stroke: AXIS_COLOURS[a.id], width: 2, run: r, col: `dhat_${a.id}` },
        { label: `Δ ${a.symbol}`, stroke: AXIS_COLOURS[a.id], width: 1.5, dash: DASH, run: r, col: `delta_${a.id}` },
      ]);
    },
  });
  return [
    time('position', 'Position against the reference (Figs. 3, 5)', pos.map((a) => ({
      id: `pos-${a.id}`, y: `${a.symbol} (${a.unit})`, columns: [`${a.id}_ref`, a.id],
      series: (runs) => [refSeries(runs, `${a.id}_ref`, `reference ${pos.map((p) => `${p.symbol}d`).join(', ')}`), ...ctlSeries(runs, a.id)],
    }))),
    // φd and θd are each outer loop's output (Eq. 7); ψd is the reference.
    time('attitude', 'Attitude against the commands φd, θd, ψd (Figs. 4, 6)', att.map((a) => ({
      id: `att-${a.id}`, y: `${a.symbol} (${a.unit})`, columns: [`${a.id}_ref`, a.id],
      series: (runs) => (a.id === 'psi'
        ? [refSeries(runs, 'psi_ref', `reference ${a.symbol}d`), ...ctlSeries(runs, a.id)]
        : [...ctlSeries(runs, `${a.id}_ref`, { dash: DASH, width: 1.5, label: (r) => `${r.label}: its φd, θd` }), ...ctlSeries(runs, a.id)]),
    })), 'φd and θd come from each controller’s outer loop (Eq. 7), so each run has its own (dashed).'),
    time('thrust', 'Thrust U1, commanded (dashed) and applied, and λz (Figs. 9, 10)', [
      {
        id: 'u1', y: `${u1.symbol} (${u1.unit})`, columns: ['u1_cmd', 'u1'],
        series: (runs) => {
          const max = runs[0].config.limits.u1.max;
          return [constSeries(runs, max, `limit ${max} ${u1.unit}`), ...cmdApplied(runs, 'u1')];
        },
      },
      {
        id: 'lam-z', y: 'λz', columns: ['lam_z'], empty: 'λ exists only in the proposed controller: select “Proposed”.',
        series: (runs) => ctlSeries(runs.filter(proposed), 'lam_z', { label: (r) => `λz ${r.label}` }),
      },
    ]),
    time('torques', 'Torques U2, U3, U4, commanded (dashed) and applied', att.map((a) => input[a.input]).map((i) => ({
      id: i.id, y: `${i.symbol} (${i.unit})`, columns: [`${i.id}_cmd`, i.id], series: (runs) => cmdApplied(runs, i.id),
    }))),
    time('rbf', 'RBF estimate Δ̂ (solid) against the true disturbance Δ (dashed) (Fig. 8)', [
      estimate('rbf-pos', pos, 'The estimate exists only in “Proposed” with the RBF on.'),
      estimate('rbf-att', att, 'The estimate exists only in “Proposed” with the RBF on.'),
    ]),
    time('theta', 'Norm of the RBF weights ‖θ̂‖ per loop (Fig. 7)', [{
      id: 'theta-norm', y: '‖θ̂‖', columns: axes.map((a) => `theta_norm_${a.id}`),
      empty: 'The RBF weights exist only in “Proposed” with the RBF on.',
      series: (runs) => {
        const r = rbfRun(runs);
        return r ? axes.map((a) => ({ label: `‖θ̂‖ ${a.symbol}`, stroke: AXIS_COLOURS[a.id], width: 2, run: r, col: `theta_norm_${a.id}` })) : [];
      },
    }]),
    { id: 'path', title: '3-D path against the reference, and the quadrotor at the cursor', view: 'path', columns: [...pos.map((a) => a.id), ...pos.map((a) => `${a.id}_ref`), ...att.map((a) => a.id)] },
    { id: 'metrics', title: 'Metrics', view: 'metrics', columns: [] },
    // The theory beside the flight (docs/theory.md): only the primary proposed run records it.
    {
      id: 'stability', title: 'What the proof guarantees (Eq. 42), beside what the run does', view: 'stability', theory: true, page: true,
      columns: [...axes.map((a) => a.id), ...axes.map((a) => `${a.id}_ref`)],
    },
    {
      ...time('lyapunov', 'Lyapunov function per loop: V_obs = V1 + V2 + V4 (solid), V3 with θ* taken as the final weights (dotted), the Eq. 44 envelope (dashed)', [pos, att].map((group, i) => ({
        id: `lyap-${i ? 'att' : 'pos'}`, y: 'V (log scale)', log: true,
        columns: group.flatMap((a) => [`v_obs_${a.id}`, `v3_${a.id}`, `v_bound_${a.id}`]),
        empty: 'The Lyapunov function is recorded for “Proposed” only (select it); on a log scale a loop whose V stays 0 has no line.',
        // A log axis cannot show a line that is never positive (a loop nothing excites): it is left out.
        series: (runs) => {
          const r = theoryRun(runs);
          return !r ? [] : group.flatMap((a) => [
            { label: `V_obs ${a.symbol}`, stroke: AXIS_COLOURS[a.id], width: 2, run: r, col: `v_obs_${a.id}`, data: positiveOf(r.columns[`v_obs_${a.id}`]) },
            { label: `V3 ${a.symbol} (θ* taken as the final weights)`, stroke: AXIS_COLOURS[a.id], width: 1.5, dash: DOT, run: r, col: `v3_${a.id}`, data: positiveOf(r.columns[`v3_${a.id}`]) },
            { label: `Eq. 44 envelope ${a.symbol}`, stroke: AXIS_COLOURS[a.id], width: 1.5, dash: DASH, run: r, col: `v_bound_${a.id}`, data: positiveOf(r.columns[`v_bound_${a.id}`]) },
          ]).filter((x) => x.data.some((v) => v !== null));
        },
      })), 'V3 needs the ideal weights θ*, which nobody knows: it is taken as the final weights θ̂(T), so it is 0 at the end by construction. The envelope uses the estimated Q (see the panel above); with r* ≤ 0 there is none.'),
      theory: true, page: true,
    },
    {
      id: 'rbfmap', title: 'What the RBF network can reach: Δ̂(e) over the (e1, e2) plane at the cursor time', view: 'rbfmap', theory: true, page: true,
      columns: axes.flatMap((a) => [a.id, `${a.id}_ref`, `z2_${a.id}`, `filter_err_${a.id}`, `dhat_${a.id}`, `delta_${a.id}`]),
    },
    { id: 'law', title: 'The proposed law (Eqs. 15–28), term by term', view: 'law', theory: true, page: true, columns: [] },
    {
      ...time('dsc', 'The law’s inner signals: surface error z2 = x2 − a (solid) and filter error y = a − x̄2 (dashed)', [pos, att].map((group, i) => ({
        id: `dsc-${i ? 'att' : 'pos'}`, y: `z2, y (${unit(`z2_${group[0].id}`)})`,
        columns: group.flatMap((a) => [`z2_${a.id}`, `filter_err_${a.id}`]),
        empty: 'These signals are recorded for “Proposed” only: select it.',
        series: (runs) => {
          const r = theoryRun(runs);
          return !r ? [] : group.flatMap((a) => [
            { label: `z2 ${a.symbol}`, stroke: AXIS_COLOURS[a.id], width: 2, run: r, col: `z2_${a.id}` },
            { label: `y ${a.symbol}`, stroke: AXIS_COLOURS[a.id], width: 1.5, dash: DASH, run: r, col: `filter_err_${a.id}` },
          ]);
        },
      }))),
      theory: true, page: true,
    },
    { id: 'antiwindup', title: 'Saturation that lasts (scenario G): Eq. 27, none, and a compensating signal', view: 'antiwindup', page: true, columns: [] },
  ];
}
