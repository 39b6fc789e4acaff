// The theory beside the flight (docs/theory.md), on the playground page:
//   - theoryFeed: the one extra run that records theory.record and the weight snapshots,
//     of the primary proposed run only, started when the page is idle and a theory
//     figure is on screen (so the slider → redraw path stays as it was);
//   - StabilityPanel: the Eq. 42 report per loop, in numbers and in words;
//   - AntiWindupPanel: scenario G with Eq. 27, none and the compensating signal.
// Everything shown is text (textContent), never HTML.
import { stale } from './charts.js';
import { el } from './controls.js';
import { figureShell } from './figparts.js';
import { num as fmt, percent } from './format.js';
import { settleTime } from './readable.js';

const COND = { k1: 'k1', k2: 'k2', tau: 'τ', k: 'k', eta: 'η' };

/** The run the theory figures speak of: the proposed controller when shown, else another run of the proposed kind. */
export const theoryBase = (runs) => runs.find((r) => r.ctl === 'proposed') ?? runs.find((r) => r.config.controller.kind === 'proposed') ?? null;

/**
 * Feeds the theory views. pool.run(ctl, config) runs a config; busy() says a batch
 * is running or waiting; views: the theory views (with .el and .setRuns(runs)).
 * shown(runs) after each draw; the views get the drawn runs with the proposed one
 * replaced by its theory run (the same config with theory.record and weights_every);
 * drawn() after the views take runs.
 */
export function theoryFeed({ pool, busy, views, drawn = () => {}, delay = 250 }) {
  let want = null; // { key, base, runs }
  let have = null; // { key, result }
  let timer = null;
  let running = false;
  const onScreen = new Set();
  const io = typeof IntersectionObserver === 'undefined' ? null : new IntersectionObserver((entries) => {
    for (const e of entries) if (e.isIntersecting) onScreen.add(e.target); else onScreen.delete(e.target);
    if (onScreen.size) schedule(0);
  }, { rootMargin: '200px' });
  for (const v of views) io?.observe(v.el);
  const visible = () => !io || onScreen.size > 0;
  let given = null; // the theory run last given: the same one is not redrawn (a PD gain moved)
  const give = (runs) => {
    const t = runs.find((r) => r.theory) ?? null;
    for (const v of views) if (!v.pending) stale(v.el, false, v.el.classList.contains('figure')); // what waits off screen stays marked (charts.js makeLazy)
    if (t && t === given) return;
    given = t;
    for (const v of views) v.setRuns(runs);
    drawn();
  };
  const merged = () => want.runs.map((r) => (r === want.base ? have.result : r));
  function schedule(ms = delay) {
    clearTimeout(timer);
    timer = setTimeout(go, ms);
  }
  async function go() {
    if (!want || running) return;
    if (have?.key === want.key) return give(merged());
    if (busy()) return schedule(); // a newer batch is on its way
    if (!visible()) return; // drawn when a theory figure comes into view
    running = true;
    const { key, base } = want;
    const every = Math.max(1, base.config.record_every) * 5;
    const config = { ...base.config, theory: { ...base.config.theory, record: true, weights_every: every } };
    try {
      const r = await pool.run(base.ctl, config);
      have = { key, result: { ...r, ctl: base.ctl, label: base.label, config } };
    } catch (e) {
      have = { key, result: { ...base, theory: { error: String(e?.message ?? e), stability: null, weights: null } } };
    }
    running = false;
    if (want.key === key) give(merged());
    else schedule(0);
  }
  return {
    /** The runs just drawn. */
    shown(runs) {
      const base = theoryBase(runs);
      if (!base) {
        want = null;
        give(runs);
        return;
      }
      want = { key: JSON.stringify(base.config), base, runs };
      if (have?.key === want.key) return give(merged());
      // Until the theory run of these controls comes, the views say that they show an older one.
      if (have) for (const v of views) stale(v.el, true, v.el.classList.contains('figure'));
      schedule();
    },
  };
}

/** The Eq. 42 panel: per loop r* and what binds, M, ε, time constant, Q and the bound (estimates), in a table and in words. */
export class StabilityPanel {
  constructor(def, parent, { axes }) {
    this.def = def;
    this.axes = axes;
    ({ el: this.el } = figureShell(def.id, def.title, { className: 'figure theory' }));
    this.words = el('div', { class: 'summary', 'aria-live': 'polite', id: 'stability-words' });
    this.body = el('div', { class: 'table-wrap', id: 'stability-table', tabIndex: 0, role: 'region', 'aria-label': 'Eq. 42 per loop: table' });
    this.notes = el('ul', { class: 'fig-note notes' });
    this.body.append(el('p', { class: 'desc', text: 'Simulating the proposed controller with the theory recorded…' }));
    this.el.append(this.words, this.body, this.notes);
    parent.append(this.el);
  }

  update(runs) {
    const r = runs.find((x) => x.theory);
    if (!r) {
      this.words.replaceChildren(el('p', { text: 'The guarantee is about the proposed controller: select “Proposed” to see it.' }));
      this.body.replaceChildren();
      this.notes.replaceChildren();
      return null;
    }
    const st = r.theory.stability;
    if (!st) {
      this.words.replaceChildren(el('p', { text: `No report for ${r.label}: ${r.theory.error}` }));
      this.body.replaceChildren();
      return null;
    }
    const c = r.columns;
    const settle = (a) => (c[a.id] && c[`${a.id}_ref`] ? settleTime(c.t, c[a.id], c[`${a.id}_ref`], a.position ? 0.05 : 0.01) : null);
    const t = el('table', { class: 'metrics stability', id: 'stability-numbers' });
    const head = ['loop', 'r_k1', 'r_k2', 'r_τ', 'r_k', 'r_η', 'r*', 'binds', 'M', 'ε', '1/(2r*) (s)', 'Q (estimate)', 'bound on |z1| (estimate)', 'run settles (s)', 'outside reach'];
    t.append(el('caption', { text: `Eq. 42 for ${r.label} (ε ${st.epsilon_mode === 'auto' ? 'auto' : `= ${st.epsilon_mode}`}); r_… is the largest r each condition allows` }),
      el('thead', {}, el('tr', {}, ...head.map((h) => el('th', { scope: 'col', text: h })))));
    const tb = el('tbody');
    const sentences = [];
    for (const a of this.axes) {
      const L = st.loops[a.id];
      const cell = (key, v, text = fmt(v)) => {
        const td = el('td', { class: 'num', text });
        td.dataset.loop = a.id;
        td.dataset.key = key;
        td.dataset.value = v == null ? 'null' : String(v);
        return td;
      };
      const tr = el('tr', {}, el('th', { scope: 'row', text: a.symbol }),
        ...L.conditions.map((k) => {
          const td = cell(`r_${k.id}`, k.r_max);
          if (k.binds) td.classList.add('binds');
          td.title = k.printed + (k.note ? ` — ${k.note}` : '');
          return td;
        }),
        cell('r_star', L.r_star), cell('binding', L.binding, COND[L.binding] ?? L.binding), cell('m', L.m), cell('epsilon', L.epsilon),
        cell('time_constant', L.time_constant), cell('q_estimate', L.q_estimate), cell('z1_bound_estimate', L.z1_bound_estimate));
      const ts = settle(a);
      tr.append(cell('settles', ts, ts == null ? 'not within the run' : fmt(ts)), cell('outside_reach', L.outside_reach, percent(L.outside_reach)));
      tb.append(tr);
      sentences.push(say(a, L, ts));
    }
    t.append(tb);
    this.body.replaceChildren(t);
    this.words.replaceChildren(...sentences.map((s) => el('p', { text: s })));
    this.notes.replaceChildren(...st.notes.map((n) => el('li', { text: n })));
    return { stability: this.axes.length };
  }
}

/** One loop in words: what binds and what it buys, beside what the run does. */
function say(a, L, ts) {
  const run = ts == null ? `the run does not settle within ${a.position ? '5 cm' : '0.01 rad'} by its end` : `the run settles (within ${a.position ? '5 cm' : '0.01 rad'}) in ${fmt(ts, 2)} s`;
  const bind = L.conditions.find((k) => k.binds) ?? L.conditions.find((k) => k.id === L.binding);
  if (!L.guaranteed) {
    // With ε auto, r_τ is set to the least of the others: it fails with them, not by itself.
    const failing = L.conditions.filter((k) => (k.r_max == null || k.r_max <= 0) && (k.id !== 'tau' || L.binding === 'tau')).map((k) => `${COND[k.id]} (${k.printed}${k.r_max == null ? ': no ε helps' : `: r_${COND[k.id]} = ${fmt(k.r_max)}`})`);
    return `On ${a.symbol} the theorem gives no guarantee for these gains: ${failing.length ? `the condition on ${failing.join(' and on ')} fails` : `r* = ${fmt(L.r_star)} ≤ 0`}; ${run}.`;
  }
  return `${COND[bind.id]} limits the guarantee on ${a.symbol} to a ${fmt(L.time_constant)}-s time constant (r* = ${fmt(L.r_star)}; ultimate bound on |z1| about ${fmt(L.z1_bound_estimate)}, an estimate); ${run}.`;
}

/** Scenario G side by side, computed once in a worker when the panel first comes into view. */
export class AntiWindupPanel {
  constructor(def, parent, { pool }) {
    this.pool = pool;
    ({ el: this.el } = figureShell(def.id, def.title, { className: 'figure theory' }));
    this.words = el('div', { class: 'summary', 'aria-live': 'polite', id: 'antiwindup-words' });
    this.body = el('div', { class: 'table-wrap', tabIndex: 0, role: 'region', 'aria-label': 'Scenario G: table' }, el('p', { class: 'desc', text: 'Runs scenario G three times when this panel comes into view…' }));
    this.el.append(
      el('p', { class: 'fig-note', text: 'Scenario G (beyond the paper) is C with the thrust limit at 8 N (hover needs 6.4 N): U1 stays saturated for about 2 s while climbing. Same gains, same disturbance; only the anti-saturation scheme differs. No scheme was tuned for this table.' }),
      this.words, this.body);
    parent.append(this.el);
    this.rows = null;
    if (typeof IntersectionObserver === 'undefined') this.load();
    else {
      const io = new IntersectionObserver((es) => { if (es.some((e) => e.isIntersecting)) { io.disconnect(); this.load(); } }, { rootMargin: '200px' });
      io.observe(this.el);
    }
  }

  update() { return null; } // its runs are its own (scenario G), started by load()

  /** Runs scenario G with each scheme, once, when the panel first comes near the screen. */
  load() {
    if (this.rows || this.asked) return;
    this.asked = true;
    this.pool.antiWindup().then((rows) => this.render(rows), (e) => this.body.replaceChildren(el('p', { class: 'msg msg-run', text: `Scenario G failed: ${e.message}` })));
  }

  render(rows) {
    this.rows = rows;
    const t = el('table', { class: 'metrics', id: 'antiwindup-table' });
    const cols = [
      ['peak U1 commanded (N)', (r) => r.u1_cmd_peak], ['U1 saturated (s)', (r) => r.u1_time_saturated], ['z IAE', (r) => r.z_iae.rotorlab],
      ['z overshoot (m)', (r) => r.z_overshoot], ['recovery to 5 cm (s)', (r) => r.recovery_time], ['Δ‖θ̂z‖ while saturated', (r) => r.weight_growth],
    ];
    t.append(el('caption', { text: 'Scenario G: the three anti-saturation schemes side by side' }),
      el('thead', {}, el('tr', {}, el('th', { scope: 'col', text: 'scheme' }), ...cols.map(([h]) => el('th', { scope: 'col', text: h })))),
      el('tbody', {}, ...rows.map((r) => el('tr', {}, el('th', { scope: 'row', text: r.label }), ...cols.map(([h, f]) => {
        const v = f(r);
        const td = el('td', { class: 'num', text: v == null ? 'never' : fmt(v, 4) });
        td.dataset.scheme = r.scheme;
        td.dataset.value = String(v);
        return td;
      })))));
    this.body.replaceChildren(t);
    const iae = rows.map((r) => r.z_iae.rotorlab);
    const spread = (Math.max(...iae) - Math.min(...iae)) / Math.min(...iae);
    const eq27 = rows.find((r) => r.scheme === 'eq27');
    const none = rows.find((r) => r.scheme === 'none');
    this.words.replaceChildren(
      el('p', { text: `The three fly alike: z IAE within ${percent(spread, 2)} of each other (within about 1 %), and the z error ${rows.every((r) => r.z_overshoot === 0) ? 'never overshoots in any of them' : 'overshoots little'}. The law has no integrator to wind up (DSC’s filter is a first-order lag and θ̂ leaks), so there is little for any scheme to do.` }),
      el('p', { text: `Eq. 27 changes mainly the commanded peak (${fmt(none.u1_cmd_peak, 4)} N without it, ${fmt(eq27.u1_cmd_peak, 4)} N with it), not the flight.` }));
  }
}

