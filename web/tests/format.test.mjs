// The page's one number format (web/src/format.js), in Node: significant digits with
// the trailing zeros dropped, exponent form only at and above 1e5 and below 1e−3, the
// minus sign U+2212, a dash for what is missing.
import { test } from 'node:test';
import assert from 'node:assert/strict';
import { MINUS, MISSING, fixed, num, percent } from '../src/format.js';

test('num: significant digits, trailing zeros dropped, the minus sign', () => {
  assert.equal(num(0.0123456), '0.0123');
  assert.equal(num(1.5), '1.5');
  assert.equal(num(1.0), '1');
  assert.equal(num(123.456), '123');
  assert.equal(num(123.456, 4), '123.5');
  assert.equal(num(99999), '100000'); // three digits of 99 999, still below the exponent threshold
  assert.equal(num(-0.25), `${MINUS}0.25`);
  assert.equal(num(0), '0');
  assert.equal(num(1e-3), '0.001');
});

test('num: exponent form at and above 1e5 and below 1e−3, mantissa to the same digits', () => {
  assert.equal(num(123456), '1.23e5');
  assert.equal(num(1e5), '1e5');
  assert.equal(num(0.000123456), '1.23e−4');
  assert.equal(num(-0.0004, 4), `${MINUS}4e${MINUS}4`);
  assert.equal(num(2.5e-7, 2), '2.5e−7');
});

test('missing and non-finite values read as a dash, in every function', () => {
  for (const v of [null, undefined, NaN, Infinity, -Infinity]) {
    assert.equal(num(v), MISSING);
    assert.equal(percent(v), MISSING);
    assert.equal(fixed(v, 2), MISSING);
  }
});

test('percent and fixed', () => {
  assert.equal(percent(0.125), '12.5 %');
  assert.equal(percent(1 / 3), '33.3 %');
  assert.equal(percent(1), '100 %');
  assert.equal(percent(0.1234, 2, { sign: true }), '+12 %');
  assert.equal(percent(-0.1234, 2, { sign: true }), `${MINUS}12 %`);
  assert.equal(percent(0, 2, { sign: true }), '0 %');
  assert.equal(fixed(1.5, 2), '1.50');
  assert.equal(fixed(-0.004, 2), `${MINUS}0.00`);
});
