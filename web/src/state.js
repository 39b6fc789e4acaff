// URL state: what differs from the preset, as `?preset=B&ctl=proposed,pd&set=path:value;path:value`.
// Pure functions (no DOM, no Wasm) so Node can test them; the caller passes the
// catalogue's ids, the preset defaults and a validator (rotorlab's effectiveConfig).

export const DEFAULT_PRESET = 'B';
export const DEFAULT_CTL = ['pd', 'proposed']; // in the catalogue's order, like every ctl list
// v and digest: the version and the primary run's digest when the link was made (a check, not a setting).
// study, smetric: the Study panel's study (its JSON) and metric, checked by study.js and the core;
// tune: the Tune panel's tune spec (its JSON), checked by tune.js and the core.
const KNOWN = new Set(['preset', 'ctl', 'set', 'embed', 'fig', 'v', 'digest', 'study', 'smetric', 'tune']);
// Set per run from `ctl`, or derived from dt: never written to `set`.
const DERIVED = new Set(['controller.kind']);

/** Trace decimation that keeps the trace near 100 Hz. */
export const recordEveryFor = (dt) => Math.max(1, Math.round(0.01 / dt));

export const clone = (v) => (typeof structuredClone === 'function' ? structuredClone(v) : JSON.parse(JSON.stringify(v)));

const isRecord = (v) => v !== null && typeof v === 'object' && !Array.isArray(v);

/**
 * Leaf paths of a config: Map(path → value). A list of records (disturbance.terms)
 * is walked by index (`disturbance.terms.0.peak`); any other list is one leaf.
 */
export function flatten(obj, prefix = '', out = new Map()) {
  for (const [k, v] of Object.entries(obj)) {
    const p = prefix ? `${prefix}.${k}` : k;
    if (isRecord(v) || (Array.isArray(v) && v.length && v.every(isRecord))) flatten(v, p, out);
    else out.set(p, v);
  }
  return out;
}

/**
 * The paths `set` may name on `base`, with the value each starts from: its leaves,
 * and `plant.K` for each of `plantFields` (the catalogue's `plant_fields`), starting
 * from `params.K`: the true plant is a sparse record of the parameters that differ
 * from the controllers' model, null when none does.
 */
export function settable(base, plantFields = []) {
  const out = flatten(base);
  out.delete('plant');
  for (const k of plantFields) {
    const v = base.params?.[k];
    if (typeof v === 'number' && !out.has(`plant.${k}`)) out.set(`plant.${k}`, v);
  }
  for (const p of DERIVED) out.delete(p);
  return out;
}

export function getPath(obj, path) {
  let o = obj;
  for (const k of path.split('.')) {
    if (o == null || typeof o !== 'object' || !Object.hasOwn(o, k)) return undefined;
    o = o[k];
  }
  return o;
}

/** A copy of `obj` with `path` set to `value` (a path of settable(obj); a null record on the way, like `plant`, becomes {}). */
export function setPath(obj, path, value) {
  const out = clone(obj);
  const keys = path.split('.');
  let o = out;
  for (const k of keys.slice(0, -1)) {
    if (o[k] === null || o[k] === undefined) o[k] = {};
    o = o[k];
  }
  o[keys.at(-1)] = value;
  return out;
}

const same = (a, b) => (Array.isArray(a) || Array.isArray(b) ? JSON.stringify(a) === JSON.stringify(b) : Object.is(a, b));

/** [[path, value]] for every leaf of `config` that differs from `base`. */
export function diff(config, base) {
  const b = flatten(base);
  const out = [];
  for (const [p, v] of flatten(config)) {
    if (DERIVED.has(p)) continue;
    if (p === 'plant' && v === null) {
      // No true plant of its own where the base has one: the same as a plant equal to params.
      for (const bp of b.keys()) if (bp.startsWith('plant.')) out.push([bp, config.params[bp.slice(6)]]);
      continue;
    }
    if (p === 'record_every' && v === recordEveryFor(config.dt)) continue;
    if (!same(v, b.get(p))) out.push([p, v]);
  }
  return out;
}

/**
 * diff(config, base), kept per config object: for configs that are replaced and never
 * changed in place (a store's) against bases that are never changed (the core's
 * presetBase), so that the address, the share panel and the sidebar, which each ask
 * after a change, flatten a config once. The lists are frozen.
 * @returns {(config: object, base: object) => readonly [string, unknown][]}
 */
export function diffMemo() {
  const seen = new WeakMap(); // config → { base, out }
  return (config, base) => {
    const hit = seen.get(config);
    if (hit?.base === base) return hit.out;
    const out = Object.freeze(diff(config, base));
    seen.set(config, { base, out });
    return out;
  };
}

export const formatValue = (v) => (Array.isArray(v) ? v.map(String).join(',') : String(v));

// encodeURIComponent, but keep the separators readable.
const enc = (s) => encodeURIComponent(s).replace(/%3A/g, ':').replace(/%2C/g, ',').replace(/%3B/g, ';');

/** The query string (with `?`, or '' when everything is default). */
export function encodeQuery({ preset, ctl, entries = [], embed = false, fig, version, digest, study, smetric, tune }) {
  const parts = [];
  if (embed) parts.push('embed=1');
  if (embed && fig) parts.push('fig=' + enc(fig));
  if (preset !== DEFAULT_PRESET) parts.push('preset=' + enc(preset));
  if ([...ctl].sort().join(',') !== [...DEFAULT_CTL].sort().join(',')) parts.push('ctl=' + enc(ctl.join(',')));
  if (entries.length) parts.push('set=' + entries.map(([p, v]) => enc(p) + ':' + enc(formatValue(v))).join(';'));
  if (version && digest) parts.push('v=' + enc(version), 'digest=' + enc(digest));
  if (study) parts.push('study=' + enc(study));
  if (study && smetric) parts.push('smetric=' + enc(smetric));
  if (tune) parts.push('tune=' + enc(tune));
  return parts.length ? '?' + parts.join('&') : '';
}

// User text quoted in a message: shortened, never interpreted (callers use textContent).
export const quote = (s) => JSON.stringify(s.length > 60 ? s.slice(0, 57) + '…' : s);

function parseValue(path, raw, def) {
  const s = raw.trim();
  if (Array.isArray(def) && def.length && def.every((x) => typeof x === 'string')) return s.split(',').map((x) => x.trim());
  if (Array.isArray(def)) {
    const items = s.split(',').map((x) => x.trim());
    const nums = items.map(Number);
    const bad = items.findIndex((x, i) => x === '' || !Number.isFinite(nums[i]));
    if (bad >= 0) throw new Error(`${path}: ${quote(items[bad])} is not a number`);
    return nums;
  }
  if (typeof def === 'number') {
    const n = Number(s);
    if (s === '' || !Number.isFinite(n)) throw new Error(`${path}: ${quote(raw)} is not a number`);
    return n;
  }
  if (typeof def === 'boolean') {
    if (s === 'true' || s === '1') return true;
    if (s === 'false' || s === '0') return false;
    throw new Error(`${path}: ${quote(raw)} is not true or false`);
  }
  return s;
}

/**
 * Reads a query string. Never throws: every problem becomes a message naming the
 * parameter, and the bad part falls back to the default.
 *   presets: ['A','B','C']; controllers: ['pd',...]; figures: ['position',...];
 *   defaults(preset) → full config; validate(config) throws Error(message) when invalid.
 * Returns { preset, ctl, config, embed, fig, made, study, smetric, tune, messages }; made: null, or the
 * { version, digest } a link was made with; study, smetric, tune: the text given or null (study.js and
 * tune.js read them).
 */
export function parseQuery(search, { presets, controllers, figures, defaults, validate, plantFields = [] }) {
  const messages = [];
  let params;
  try {
    params = new URLSearchParams(search);
  } catch {
    params = new URLSearchParams();
    messages.push('The address could not be read; showing the defaults.');
  }
  for (const k of new Set(params.keys())) {
    if (!KNOWN.has(k)) messages.push(`Unknown parameter ${quote(k)} ignored (known: ${[...KNOWN].join(', ')}).`);
    else if (params.getAll(k).length > 1) messages.push(`Parameter ${quote(k)} appears more than once; using the last.`);
  }
  const last = (k) => (params.has(k) ? params.getAll(k).at(-1) : null);

  let preset = DEFAULT_PRESET;
  const p = last('preset');
  if (p !== null) {
    if (presets.includes(p)) preset = p;
    else messages.push(`preset: ${quote(p)} is not a preset (${presets.join(', ')}); using ${DEFAULT_PRESET}.`);
  }

  let ctl = [...DEFAULT_CTL];
  const c = last('ctl');
  if (c !== null) {
    const ok = [];
    for (const id of c.split(',').map((s) => s.trim()).filter(Boolean)) {
      if (!controllers.includes(id)) messages.push(`ctl: ${quote(id)} is not a controller (${controllers.join(', ')}); ignored.`);
      else if (!ok.includes(id)) ok.push(id);
    }
    if (ok.length) ctl = ok.sort((a, b) => controllers.indexOf(a) - controllers.indexOf(b));
    else messages.push(`ctl: no known controller given; showing ${DEFAULT_CTL.join(', ')}.`);
  }

  const base = defaults(preset);
  const leaves = settable(base, plantFields);
  const items = []; // parsed { path, value }, in the order given
  const s = last('set');
  if (s !== null) {
    for (const item of s.split(';')) {
      if (item.trim() === '') continue;
      const i = item.indexOf(':');
      if (i < 1) {
        messages.push(`set: ${quote(item)} is not path:value; ignored.`);
        continue;
      }
      const path = item.slice(0, i).trim();
      if (!leaves.has(path)) {
        messages.push(`set: ${quote(path)} is not a settable field; ignored.`);
        continue;
      }
      try {
        items.push({ path, value: parseValue(path, item.slice(i + 1), leaves.get(path)) });
      } catch (e) {
        messages.push(`set: ${e.message}; using the default (${formatValue(leaves.get(path))}).`);
      }
    }
  }
  // The config from the preset plus `list`; record_every follows dt unless the list sets it.
  const applyAll = (list) => {
    let c = clone(base);
    for (const { path, value } of list) c = setPath(c, path, value);
    if (!list.some((it) => it.path === 'record_every')) c.record_every = recordEveryFor(c.dt);
    return c;
  };
  let config = applyAll(items);
  try {
    validate(config); // a link made from a valid state is valid as a whole, whatever the order
  } catch {
    // Attribute the problems: add the items one at a time (record_every first, so
    // that the checks of dt and duration already use it) and drop each one that fails.
    const order = [...items.filter((it) => it.path === 'record_every'), ...items.filter((it) => it.path !== 'record_every')];
    const accepted = [];
    for (const it of order) {
      try {
        validate(applyAll([...accepted, it]));
        accepted.push(it);
      } catch (e) {
        const why = e.message.startsWith(it.path) ? e.message : `${it.path} = ${formatValue(it.value)} conflicts: ${e.message}`;
        messages.push(`set: ${why}; using the default (${formatValue(getPath(applyAll(accepted), it.path) ?? leaves.get(it.path))}).`);
      }
    }
    config = applyAll(accepted);
  }
  try {
    validate(config);
  } catch (e) {
    messages.push(`set: ${e.message}; using the preset's defaults.`);
    config = clone(base);
  }

  const e = last('embed');
  let embed = false;
  if (e !== null) {
    if (e === '1' || e === 'true') embed = true;
    else if (e !== '0' && e !== 'false') messages.push(`embed: ${quote(e)} is not 1 or 0; showing the full page.`);
  }
  let fig = null;
  const f = last('fig');
  if (f !== null) {
    if (figures.includes(f)) fig = f;
    else messages.push(`fig: ${quote(f)} is not a figure (${figures.join(', ')}); showing ${figures[0]}.`);
  }
  if (embed && !fig) fig = figures[0];
  let made = null;
  const v = last('v');
  const d = last('digest');
  if (v !== null || d !== null) {
    if (v === null || !/^[0-9A-Za-z.+-]{1,40}$/.test(v)) messages.push(`v: ${quote(v ?? '')} is not a version (digits, letters and . + -, at most 40); the link's numbers are not checked.`);
    else if (d === null || !/^[0-9a-f]{16,64}$/.test(d)) messages.push(`digest: ${quote(d ?? '')} is not a digest (16 to 64 hex digits); the link's numbers are not checked.`);
    else made = { version: v, digest: d };
  }
  return { preset, ctl, config, embed, fig, made, study: last('study'), smetric: last('smetric'), tune: last('tune'), messages };
}

/**
 * The config after `set` ({ path: value }, as a posted message or set() gives it)
 * over `config`, read exactly as the address's `set` is (the same paths, the same
 * parsing of each value, then the core's validation as a whole). All or nothing:
 * throws an Error naming the field, the value and what is allowed.
 */
export function applySet(config, set, validate, { maxEntries = 64, plantFields = [] } = {}) {
  if (set === null || typeof set !== 'object' || Array.isArray(set)) throw new Error('set: must be an object of { path: value }');
  const entries = Object.entries(set);
  if (!entries.length) throw new Error('set: names no field');
  if (entries.length > maxEntries) throw new Error(`set: ${entries.length} fields; at most ${maxEntries} at once`);
  const leaves = settable(config, plantFields);
  let out = clone(config);
  for (const [path, v] of entries) {
    if (!leaves.has(path)) throw new Error(`set: ${quote(path)} is not a settable field`);
    let raw = null;
    if (typeof v === 'string') raw = v;
    else if (typeof v === 'number' || typeof v === 'boolean') raw = String(v);
    else if (Array.isArray(v) && v.length <= 64 && v.every((x) => typeof x === 'number')) raw = v.map(String).join(',');
    if (raw === null) throw new Error(`${path}: a ${Array.isArray(v) ? 'list that is not of numbers' : v === null ? 'null' : typeof v} is not a value (a number, true or false, a string or a list of numbers)`);
    out = setPath(out, path, parseValue(path, raw, leaves.get(path)));
  }
  if (!Object.hasOwn(set, 'record_every') && out.dt !== config.dt) out.record_every = recordEveryFor(out.dt);
  validate(out); // the core's message: the dotted path, the value and the rule
  return out;
}

/**
 * A control's write (write(config) changes a copy in place), dt's trace decimation
 * following it; returns { config } when `validate` accepts the result, else { error }.
 */
export function applyWrite(config, write, validate) {
  const cand = clone(config);
  write(cand);
  if (cand.dt !== config.dt) cand.record_every = recordEveryFor(cand.dt);
  try {
    validate(cand);
  } catch (e) {
    return { error: String(e.message ?? e) };
  }
  return { config: cand };
}

/**
 * A key that changes only when something the run of preset `ctl` (of `kind`) on
 * `config` uses changes: a preset sets constants, so `ctl`, the common settings
 * and its kind's section decide the run (not the other kinds' settings).
 */
export function runKey(config, ctl, kind) {
  return JSON.stringify([ctl, { ...config, controller: { kind, [kind]: config.controller[kind] } }]);
}

/** n evenly spaced centres from lo to hi (rounded to 12 significant digits). */
export function linspace(lo, hi, n) {
  if (n === 1) return [Number(((lo + hi) / 2).toPrecision(12))];
  return Array.from({ length: n }, (_, i) => Number((lo + ((hi - lo) * i) / (n - 1)).toPrecision(12)));
}
