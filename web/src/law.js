// The proposed control law (Eqs. 11, 15–29 of the paper; docs/model.md §3) as
// MathML, for one loop. Each term that has a trace series is a focusable button:
// hovering or focusing it highlights its curve in every chart that draws it. The
// switches that exist sit beside their equations (the same config paths as the sidebar,
// validated by the core like every control).
import { el } from './controls.js';
import { figureShell } from './figparts.js';

const NS = 'http://www.w3.org/1998/Math/MathML';
const OPS = new Set(['=', '+', '−', '(', ')', '/', ',', '≥', '<', '|', 'if', 'else', ';', '∈', '{', '}', '·']);

function m(tag, attrs = {}, ...kids) {
  const e = document.createElementNS(NS, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  e.append(...kids);
  return e;
}
// 'x_1' → x with subscript 1; 'k2' stays a plain identifier with subscript; numbers → mn; operators → mo.
function tok(s) {
  if (typeof s !== 'string') return s;
  if (s.startsWith('"')) return m('mtext', {}, s.slice(1));
  if (OPS.has(s)) return m('mo', {}, s === 'if' || s === 'else' ? ` ${s} ` : s);
  if (/^[0-9.½]+$/.test(s)) return m('mn', {}, s);
  const sub = s.match(/^(.+?)_(.+)$/) ?? s.match(/^([a-zA-Zλτηθ̂]+)([0-9])$/);
  if (sub) return m('msub', {}, m('mi', {}, sub[1]), m(/^[0-9]+$/.test(sub[2]) ? 'mn' : 'mi', {}, sub[2]));
  return m('mi', {}, s);
}
const row = (...xs) => m('mrow', {}, ...xs.map(tok));
const frac = (a, b) => m('mfrac', {}, a, b);

/**
 * The law panel. loops: the catalogue's axes; controls: the page's Controls (for the
 * switches); highlight(col) → the titles of the figures that now highlight it (col null: none).
 */
export class LawPanel {
  constructor(def, parent, { axes, controls, highlight }) {
    this.axes = axes;
    this.highlightFn = highlight;
    this.controls = controls;
    this.loop = 'z';
    this.own = [];
    ({ el: this.el } = figureShell(def.id, def.title, { className: 'figure theory law' }));
    this.sel = el('select', { id: 'law-loop' }, ...axes.map((a) => el('option', { value: a.id, text: `${a.symbol} loop` })));
    this.sel.value = this.loop;
    this.sel.addEventListener('change', () => {
      if (!axes.some((a) => a.id === this.sel.value)) return;
      this.loop = this.sel.value;
      this.render();
    });
    this.status = el('p', { class: 'desc', id: 'law-status', 'aria-live': 'polite', text: 'Hover over or focus a term to highlight its curve.' });
    this.list = el('div', { class: 'law-eqs' });
    const sw = (c) => { this.own.push(c); return c.row; };
    this.switches = {
      16: [sw(controls.select({ id: 'law-filter-start', label: 'filter start a(0)', path: 'controller.proposed.filter_start', options: [['xbar2', 'x̄2(0) (as printed)'], ['zero', '0 (Fig. 9)']] }))],
      23: [sw(controls.check({ id: 'law-rbf', label: 'RBF estimator (Eqs. 23–24)', path: 'controller.proposed.rbf' }))],
      27: [
        sw(controls.check({ id: 'law-antisat', label: 'anti-saturation (λ)', path: 'controller.proposed.anti_saturation' })),
        sw(controls.select({
          id: 'law-antisat-scheme', label: 'scheme', path: 'controller.proposed.anti_saturation_scheme',
          options: [['eq27', 'Eq. 27 (the paper)'], ['compensating_signal', 'compensating signal (Farrell et al. 2009)']],
        })),
      ],
    };
    this.el.append(
      el('p', { class: 'fig-note', text: 'Per loop i (x1 the loop’s coordinate, x2 its rate; f and b from Eq. 5). The terms with a curve are buttons: hover or focus one to highlight its curve (it stays highlighted while focused); the curves come from the primary Proposed run.' }),
      el('div', { class: 'ctl-row select' }, el('label', { for: 'law-loop', text: 'Loop', class: 'ctl-label' }), this.sel),
      this.status, this.list);
    parent.append(this.el);
    this.render();
  }

  /** Follows the config: these switches, and the sidebar's for the same paths (either may have moved). */
  sync(config) {
    const paths = new Set(this.own.flatMap((c) => c.paths));
    for (const c of this.controls.list) if (c.paths.some((p) => paths.has(p))) c.sync(config);
  }

  update() { return null; }

  term(label, col, ...content) {
    const t = m('mrow', { class: 'term', tabindex: '0', role: 'button', 'aria-label': `${label}: highlight its curve` }, ...content.map(tok));
    t.dataset.col = col;
    const on = () => {
      const where = this.highlightFn(col);
      this.status.textContent = where.length ? `${label} (${col}): highlighted in ${where.map((w) => `“${w}”`).join(', ')}.` : `${label} (${col}): no chart draws it for this selection.`;
      t.classList.add('on');
    };
    const off = () => {
      this.highlightFn(null);
      t.classList.remove('on');
    };
    t.addEventListener('mouseenter', on);
    t.addEventListener('focus', on);
    t.addEventListener('mouseleave', () => { if (document.activeElement !== t) off(); });
    t.addEventListener('blur', off);
    return t;
  }

  render() {
    const a = this.axes.find((x) => x.id === this.loop);
    const id = a.id;
    const inp = a.input;
    const T = (label, col, ...c) => this.term(label, col, ...c);
    const z1 = () => T('z1, the tracking error', id, 'z_1');
    const z2 = () => T('z2, the surface error', `z2_${id}`, 'z_2');
    const A = () => T('a, the filter output', `filter_${id}`, 'a');
    const dhat = () => T('Δ̂, the RBF estimate', `dhat_${id}`, 'Δ̂');
    const theta = () => T('θ̂, the RBF weights (their norm)', `theta_norm_${id}`, 'θ̂');
    const lam = () => T('λ, the anti-saturation state', `lam_${id}`, 'λ');
    const u = () => T(`u, the commanded ${inp}`, `${inp}_cmd`, 'u');
    const ubar = () => T(`ū, the applied ${inp}`, inp, 'ū');
    const eqs = [
      [11, row(z1(), '=', 'x_1', '−', T(`xd, the reference of ${a.symbol}`, `${id}_ref`, 'x_d'))],
      [15, row('x̄_2', '=', '−', 'k_1', z1(), '+', 'ẋ_d')],
      [16, row('τ', 'ȧ', '+', A(), '=', 'x̄_2')],
      [17, row(z2(), '=', 'x_2', '−', A())],
      [29, row(T('y, the filter error', `filter_err_${id}`, 'y'), '=', A(), '−', 'x̄_2')],
      [23, row(dhat(), '=', theta(), m('mo', {}, 'ᵀ'), 'ξ', '(', 'e', ')', ',', 'e', '=', '(', z1(), ',', 'x_2', '−', 'ẋ_d', ')', ',', '" estimating ', T('Δ, the true disturbance', `delta_${id}`, 'Δ'))],
      [24, row(m('mover', {}, m('mi', {}, 'θ̂'), m('mo', {}, '˙')), '=', 'Γ', '(', 'ξ', '(', 'e', ')', z2(), '−', 'η', theta(), ')')],
      [25, row('u_0', '=', frac(row('−', 'f', '+', 'ȧ', '−', dhat(), '−', 'k_2', z2(), '−', z1()), tok('b')))],
      [28, row(u(), '=', 'u_0', '+', lam())],
      [26, row(ubar(), '=', 'sat', '(', u(), ')')],
      [27, row(m('mover', {}, m('mi', {}, 'λ'), m('mo', {}, '˙')), '=', '−', 'k', lam(), '−', frac(tok('g'), lam()), '+', 'Δu', 'if', '|', lam(), '|', '≥', 'ε', ',', '0', 'else', ';', 'g', '=', '|', z2(), 'b', 'Δu', '|', '+', frac(tok('Δu²'), tok('2')), ',', 'Δu', '=', ubar(), '−', u())],
    ];
    this.list.replaceChildren(...eqs.map(([n, body]) => {
      // A group of buttons rather than role math (whose children axe and some readers treat as one image).
      const math = m('math', { display: 'block', role: 'group' }, body);
      math.setAttribute('aria-label', `Eq. ${n}: ${body.textContent.replace(/\s+/g, ' ')}`);
      return el('div', { class: 'law-eq' }, el('span', { class: 'eq-no', text: `(${n})` }), math, ...(this.switches[n] ? [el('div', { class: 'law-switches' }, ...this.switches[n])] : []));
    }));
  }
}
