// Labelled controls bound to config paths: slider + number field pairs, check
// boxes and selects. Each control knows the config paths it writes, so an error
// message from rotorlab (which starts with the dotted path) lands beside it.
import { getPath, linspace } from './state.js';

const el = (tag, props = {}, ...kids) => {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(props)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else if (k.startsWith('aria-') || k === 'for' || k === 'role') e.setAttribute(k, v);
    else e[k] = v;
  }
  e.append(...kids);
  return e;
};
export { el };

// A hint: the label's tooltip for the mouse, and a visually hidden description
// (aria-describedby) for screen readers. Returns the ids to describe a field by.
function hintFor(id, hint, lab) {
  if (!hint) return { ids: `${id}-err`, node: null };
  lab.title = hint;
  return { ids: `${id}-hint ${id}-err`, node: el('span', { id: `${id}-hint`, class: 'visually-hidden', text: hint }) };
}
const setInvalid = (on, ...fields) => {
  for (const f of fields) {
    if (on) f.setAttribute('aria-invalid', 'true');
    else f.removeAttribute('aria-invalid');
  }
};

/**
 * The error line under a control (`node`) and `show(msg)`, which shows or
 * clears it (null) and marks `fields` aria-invalid while it shows; `show`
 * returns false when nothing changed.
 */
const errorLine = (id, ...fields) => {
  const node = el('p', { id: `${id}-err`, class: 'err', hidden: true, role: 'alert' });
  const show = (msg) => {
    if ((msg ?? '') === node.textContent && node.hidden === !msg) return false;
    node.hidden = !msg;
    node.textContent = msg ?? '';
    setInvalid(!!msg, ...fields);
    return true;
  };
  return { node, show };
};

const decimals = (step) => (String(step).split('.')[1] ?? '').length;
const fmtNum = (v) => (Number.isFinite(v) ? String(v) : '');

/**
 * The set of live controls; `app` = { config(), apply(write, control) → error | null,
 * axes, caps } (axes and caps: the core's catalogue).
 */
export class Controls {
  constructor(app) {
    this.app = app;
    this.list = new Set();
  }

  add(c) {
    this.list.add(c);
    return c;
  }

  remove(c) {
    this.list.delete(c);
  }

  sync(config) {
    for (const c of this.list) c.sync(config);
  }

  clearErrors() {
    for (const c of this.list) c.setError(null);
  }

  /** The visible control that writes `path` (or a parent of it). */
  byPath(path) {
    for (const c of this.list) {
      if (!c.row.isConnected) continue;
      if (c.paths.some((p) => path === p || path.startsWith(p + '.'))) return c;
    }
    return null;
  }

  commit(control, write) {
    const err = this.app.apply(write, control);
    control.setError(err);
    control.committed?.(err);
    return err;
  }

  /**
   * Slider + number field. opts: id, label, hint, paths, read(cfg), write(cfg, v), min, max, step, log, int, unit,
   * check(v) → message | null (a rejection before the value is written).
   */
  number(opts) {
    const { id, label, min, max, log = false, int = false, unit = '' } = opts;
    const step = opts.step ?? (log ? 0.01 : 1);
    const paths = opts.paths ?? [opts.path];
    const read = opts.read ?? ((cfg) => getPath(cfg, paths[0]));
    const write = opts.write ?? ((cfg, v) => { for (const p of paths) setIn(cfg, p, v); });
    const values = opts.values;
    const toSlider = (v) => {
      if (values) return values.reduce((b, x, i) => (Math.abs(Math.log(x / v)) < Math.abs(Math.log(values[b] / v)) ? i : b), 0);
      return log ? Math.log10(Math.max(v, 1e-300)) : v;
    };
    const fromSlider = (s) => {
      if (values) return values[Number(s)];
      return log ? Number((10 ** s).toPrecision(3)) : Number(Number(s).toFixed(decimals(step)));
    };
    const lab = el('label', { for: id, text: label, class: 'ctl-label' });
    const hint = hintFor(id, opts.hint, lab);
    const slider = el('input', {
      type: 'range', id: `${id}-slider`, min: String(values ? 0 : toSlider(min)),
      max: String(values ? values.length - 1 : toSlider(max)), step: String(values ? 1 : step), class: 'slider',
      'aria-describedby': hint.ids,
    });
    const sliderLabel = el('label', { for: `${id}-slider`, class: 'visually-hidden', text: `${label} (slider)` });
    const field = el('input', {
      type: 'text', id, inputMode: 'decimal', autocomplete: 'off', spellcheck: false, class: 'num',
      'aria-describedby': hint.ids,
    });
    const err = errorLine(id, field, slider);
    const row = el('div', { class: 'ctl-row' }, lab, sliderLabel, slider, field, el('span', { class: 'unit', text: unit }), err.node);
    if (hint.node) row.append(hint.node);
    const c = {
      id, paths, row, slider, field,
      sync: (cfg) => {
        const v = read(cfg);
        field.value = fmtNum(v);
        slider.value = String(toSlider(v));
        c.setError(null);
      },
      setError: (msg) => {
        if (err.show(msg)) row.classList.toggle('invalid', !!msg);
      },
    };
    const rejected = (v) => {
      const msg = opts.check?.(v);
      if (msg) c.setError(msg);
      return !!msg;
    };
    slider.addEventListener('input', () => {
      const v = fromSlider(slider.value);
      field.value = fmtNum(v);
      if (!rejected(v)) this.commit(c, (cfg) => write(cfg, v));
    });
    const fromField = () => {
      const s = field.value.trim();
      const v = Number(s);
      if (s === '' || !Number.isFinite(v)) return c.setError(`${label}: ${JSON.stringify(s.slice(0, 40))} is not a number`);
      if (int && !Number.isInteger(v)) return c.setError(`${label}: must be a whole number`);
      if (Object.is(read(this.app.config()), v) && !row.classList.contains('invalid')) return;
      slider.value = String(toSlider(v));
      if (!rejected(v)) this.commit(c, (cfg) => write(cfg, v));
    };
    field.addEventListener('change', fromField);
    field.addEventListener('keydown', (e) => {
      if (e.key === 'Enter') { e.preventDefault(); fromField(); }
    });
    return this.add(c);
  }

  check({ id, label, path, hint }) {
    const lab = el('label', { for: id, text: label });
    const h = hintFor(id, hint, lab);
    const box = el('input', { type: 'checkbox', id, 'aria-describedby': h.ids });
    const err = errorLine(id, box);
    const row = el('div', { class: 'ctl-row check' }, box, lab, err.node);
    if (h.node) row.append(h.node);
    const c = {
      id, paths: [path], row,
      sync: (cfg) => { box.checked = !!getPath(cfg, path); c.setError(null); },
      setError: err.show,
    };
    box.addEventListener('change', () => this.commit(c, (cfg) => setIn(cfg, path, box.checked)));
    return this.add(c);
  }

  select({ id, label, path, options, hint }) {
    const lab = el('label', { for: id, text: label, class: 'ctl-label' });
    const h = hintFor(id, hint, lab);
    const sel = el('select', { id, 'aria-describedby': h.ids },
      ...options.map(([v, t]) => el('option', { value: v, text: t })));
    const err = errorLine(id, sel);
    const row = el('div', { class: 'ctl-row select' }, lab, sel, err.node);
    if (h.node) row.append(h.node);
    const c = {
      id, paths: [path], row,
      sync: (cfg) => {
        const v = String(getPath(cfg, path));
        if (sel.value !== v) sel.value = v; // writing a select's value, even the same one, makes Chromium run a long task of forced layouts after the next frame
        c.setError(null);
      },
      setError: err.show,
    };
    sel.addEventListener('change', () => this.commit(c, (cfg) => setIn(cfg, path, sel.value)));
    return this.add(c);
  }

  /**
   * RBF centres from min / max / count: three number controls writing one array.
   * min and max live here too, so a count of 1 (one centre, at the midpoint) does
   * not lose them; `presetCentres()` supplies them when a config starts at count 1.
   * Two or more centres need min < max: equal centres are never written.
   */
  centres(prefix, presetCentres = () => [-1, 1]) {
    const max = this.app.caps.max_rbf_centres;
    const path = 'controller.proposed.rbf_centres';
    const spanOf = (a) => ({ lo: Math.min(...a), hi: Math.max(...a) });
    let span = null; // the last accepted min / max
    let proposed = null; // the min / max of the write in progress
    const cur = (cfg) => {
      const a = getPath(cfg, path);
      if (a.length !== 1) return { ...spanOf(a), n: a.length };
      let s = span ?? spanOf(presetCentres());
      if (linspace(s.lo, s.hi, 1)[0] !== a[0]) { // one centre elsewhere (from a link): keep the width around it
        const half = (s.hi - s.lo) / 2;
        s = { lo: Number((a[0] - half).toPrecision(12)), hi: Number((a[0] + half).toPrecision(12)) };
      }
      return { ...s, n: 1 };
    };
    const remember = (cfg) => { const { lo, hi } = cur(cfg); span = { lo, hi }; };
    const mk = (key, label, opts) => {
      const c = this.number({
        id: `${prefix}-centres-${key}`, label, paths: [path], ...opts,
        read: (cfg) => cur(cfg)[key],
        write: (cfg, v) => {
          const s = { ...cur(cfg), [key]: v };
          proposed = { lo: s.lo, hi: s.hi };
          setIn(cfg, path, linspace(s.lo, s.hi, s.n));
        },
        check: (v) => {
          const s = { ...cur(this.app.config()), [key]: v };
          if (!(s.n >= 1 && s.n <= max)) return `${label}: must be 1 to ${max} (N = n² neurons per loop)`;
          if (s.n < 2) return null;
          if (!(s.lo < s.hi)) return `${label}: centre min must be below centre max when there are ${s.n} centres`;
          if (new Set(linspace(s.lo, s.hi, s.n)).size < s.n) return `${label}: centre min and max are too close for ${s.n} distinct centres`;
          return null;
        },
      });
      const sync = c.sync;
      c.sync = (cfg) => { remember(cfg); sync(cfg); };
      c.committed = (err) => { if (!err && proposed) span = proposed; proposed = null; };
      return c;
    };
    return [
      mk('lo', 'centre min', { min: -10, max: 0, step: 0.1 }),
      mk('hi', 'centre max', { min: 0, max: 10, step: 0.1 }),
      mk('n', 'centres per input', { min: 1, max, step: 1, int: true, hint: 'n centres on each input: n² neurons per loop' }),
    ];
  }

  /**
   * Gains of one controller, per loop group (x, y, z together; φ, θ, ψ together) or per
   * axis. params: a kind's `tuning` from the catalogue, [{ key, label, hint, pos: [min, max], att, log }].
   */
  gains({ id, base, params, title }) {
    const pos = this.app.axes.filter((a) => a.position);
    const att = this.app.axes.filter((a) => !a.position);
    const sym = (list) => list.map((a) => a.symbol).join(', ');
    const box = el('div', { class: 'gains' });
    const linkId = `${id}-link`;
    const link = el('input', { type: 'checkbox', id: linkId, checked: true });
    const linkRow = el('div', { class: 'ctl-row check' }, link,
      el('label', { for: linkId, text: `same gains for ${sym(pos)} and for ${sym(att)}` }));
    const rows = el('div');
    box.append(linkRow, rows);
    let made = [];
    const uniform = (cfg) => params.every((p) => [pos, att].every((g) => g.every((a) => getPath(cfg, `${base}.${a.id}.${p.key}`) === getPath(cfg, `${base}.${g[0].id}.${p.key}`))));
    const render = (linked) => {
      for (const c of made) this.remove(c);
      made = [];
      const groups = linked
        ? [['pos', `Position loops (${sym(pos)})`, pos], ['att', `Attitude loops (${sym(att)})`, att]]
        : [...pos, ...att].map((a) => [a.id, `${a.symbol} loop`, [a]]);
      rows.replaceChildren(...groups.map(([g, legend, axes]) => {
        const fs = el('fieldset', { class: 'loop' }, el('legend', { text: `${title}: ${legend}` }));
        const range = axes[0].position ? 'pos' : 'att';
        for (const p of params) {
          const c = this.number({
            id: `${id}-${g}-${p.key}`, label: p.label, hint: p.hint, log: p.log, step: p.step,
            min: p[range][0], max: p[range][1], paths: axes.map((a) => `${base}.${a.id}.${p.key}`),
          });
          made.push(c);
          fs.append(c.row);
        }
        return fs;
      }));
      for (const c of made) c.sync(this.app.config());
    };
    link.addEventListener('change', () => render(link.checked));
    const c = {
      id: linkId, paths: [], row: box,
      sync: (cfg) => {
        const want = uniform(cfg) ? link.checked : false;
        if (want !== link.checked || !made.length) { link.checked = want; render(want); }
      },
      setError: () => {},
    };
    this.add(c);
    return c;
  }
}

export function setIn(obj, path, value) {
  const keys = path.split('.');
  let o = obj;
  for (const k of keys.slice(0, -1)) o = o[k];
  o[keys.at(-1)] = value;
}
