// Numbers as the page shows them, by one rule: significant digits with the trailing
// zeros dropped, exponent form for the very large and the very small, the minus sign
// (U+2212, which screen readers read as "minus") and a dash for a missing value.
// Every figure, table, readout and summary formats through these; values that go
// back into a field or an address (controls.js, state.js) keep their exact digits.

/** The minus sign shown for negative numbers. */
export const MINUS = '−';
/** What a missing or non-finite value reads as. */
export const MISSING = '—';

const minus = (s) => s.replace(/-/g, MINUS);

/**
 * `v` to `digits` significant digits (default 3), trailing zeros dropped: 0.0123,
 * 1.5, 120. In exponent form when |v| ≥ 1e5 or 0 < |v| < 1e−3 (1.23e5, 4e−4).
 * MISSING for null, undefined, NaN and ±Infinity.
 * @param {number | null | undefined} v
 * @param {number} [digits]
 * @returns {string}
 */
export function num(v, digits = 3) {
  if (v == null || !Number.isFinite(v)) return MISSING;
  const a = Math.abs(v);
  if (a >= 1e5 || (a < 1e-3 && v !== 0)) {
    const [m, e] = v.toExponential(digits - 1).split('e');
    return minus(`${Number(m)}e${e.replace('+', '')}`);
  }
  return minus(String(Number(v.toPrecision(digits))));
}

/**
 * A fraction as a percentage, num(f × 100, digits) + " %": 0.125 → "12.5 %".
 * With `sign`, a + before positive values (a relative difference: "+12 %").
 * @param {number | null | undefined} f
 * @param {number} [digits]
 * @param {{ sign?: boolean }} [opts]
 * @returns {string}
 */
export function percent(f, digits = 3, { sign = false } = {}) {
  if (f == null || !Number.isFinite(f)) return MISSING;
  return `${sign && f > 0 ? '+' : ''}${num(f * 100, digits)} %`;
}

/**
 * `v` with exactly `decimals` decimals (a clock: "t = 1.50 s"), the minus sign as num's.
 * @param {number | null | undefined} v
 * @param {number} decimals
 * @returns {string}
 */
export function fixed(v, decimals) {
  if (v == null || !Number.isFinite(v)) return MISSING;
  return minus(v.toFixed(decimals));
}
