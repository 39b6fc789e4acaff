//! Every transcendental function the simulation uses, in one place.
//!
//! Rust's `f64::sin`, `f64::exp`, ... call the platform's libm natively and a
//! different implementation on `wasm32`, so the last bits differ between the
//! command line and the browser. Routing everything through the pure-Rust
//! [`libm`] crate on both targets makes runs bit-identical everywhere (checked by
//! the trace digests in `tests/vectors/digests.json`). `sqrt` is exactly rounded
//! by IEEE 754 on every target, so the core one is used. `clippy.toml` forbids
//! the `f64` methods elsewhere in the crate.

/// sin(x).
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    libm::sin(x)
}

/// cos(x).
#[inline(always)]
pub fn cos(x: f64) -> f64 {
    libm::cos(x)
}

/// (sin x, cos x) in one argument reduction.
#[inline(always)]
pub fn sin_cos(x: f64) -> (f64, f64) {
    libm::sincos(x)
}

/// (sin x, cos x) from (sin x0, cos x0) for x near x0, by angle addition:
/// `sin x = s0 + (s0 (cos δ − 1) + c0 sin δ)`, `cos x = c0 + (c0 (cos δ − 1) − s0 sin δ)`
/// with δ = x − x0 and sin δ, cos δ − 1 from their Taylor series. For
/// |δ| ≤ 2⁻⁶ the dropped terms are below 2⁻⁶³ of sin δ and of cos δ, and the
/// result is within 2⁻⁵³ of libm's in absolute terms (2 ulps where it is at
/// least 1/4), at about half the cost; farther away (or for a non-finite δ) it
/// is [`sin_cos`] of x.
#[inline(always)]
pub fn sin_cos_near(x: f64, x0: f64, (s0, c0): (f64, f64)) -> (f64, f64) {
    let d = x - x0;
    if d.abs() <= NEAR {
        let d2 = d * d;
        // sin δ = δ − δ³/6 + δ⁵/120 − δ⁷/5040 (next term δ⁹/9!)
        let sd = d + d * d2 * (-1.0 / 6.0 + d2 * (1.0 / 120.0 - d2 * (1.0 / 5040.0)));
        // cos δ − 1 = −δ²/2 + δ⁴/24 − δ⁶/720 (next term δ⁸/8!)
        let cm = d2 * (-0.5 + d2 * (1.0 / 24.0 - d2 * (1.0 / 720.0)));
        rotate((s0, c0), (sd, cm))
    } else {
        // Far away, or δ is NaN.
        sin_cos(x)
    }
}

/// (sin a, cos a − 1), the latter as −2 sin²(a/2) so that it keeps its digits
/// for small a: the form [`rotate`] takes.
pub fn rotation(a: f64) -> (f64, f64) {
    let h = sin(0.5 * a);
    (sin(a), -2.0 * h * h)
}

/// (sin(x + a), cos(x + a)) from (sin x, cos x) and (sin a, cos a − 1), by angle
/// addition: `sin(x + a) = sin x + (sin x (cos a − 1) + cos x sin a)` and likewise
/// for cos (the small corrections are added last).
#[inline(always)]
pub fn rotate((s, c): (f64, f64), (sa, cm): (f64, f64)) -> (f64, f64) {
    (s + (s * cm + c * sa), c + (c * cm - s * sa))
}

/// Largest |x − x0| [`sin_cos_near`] handles by series.
const NEAR: f64 = 1.0 / 64.0;

/// asin(x), x in [-1, 1].
#[inline(always)]
pub fn asin(x: f64) -> f64 {
    libm::asin(x)
}

/// e^x.
#[inline(always)]
pub fn exp(x: f64) -> f64 {
    libm::exp(x)
}

/// ln x (natural logarithm).
#[inline(always)]
pub fn ln(x: f64) -> f64 {
    libm::log(x)
}

/// 2^x. libm's exp2 is table-driven and about a third cheaper than its exp, so
/// hot exponentials are written as `exp2(x·log₂e)` with log₂e folded into
/// their constants.
#[inline(always)]
pub fn exp2(x: f64) -> f64 {
    libm::exp2(x)
}

/// x^y (set-up only: the LQR solver's determinant scaling).
pub fn pow(x: f64, y: f64) -> f64 {
    libm::pow(x, y)
}

/// √x (IEEE 754 exactly rounded, identical on every target). This is the core
/// operation, one instruction on x86-64 and on wasm32 (`f64.sqrt`); libm's
/// `sqrt` is a software routine on stable wasm32, several times slower, with
/// the same result.
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    x.sqrt()
}

/// The larger of a and b, ignoring a NaN as [`f64::max`] does. On wasm32
/// `f64::max` is a call to `fmax` (the `f64.max` instruction propagates NaN);
/// these two comparisons stay inline in the step loop.
#[inline(always)]
pub fn max(a: f64, b: f64) -> f64 {
    if a < b || a.is_nan() {
        b
    } else {
        a
    }
}

/// The smaller of a and b, ignoring a NaN as [`f64::min`] does (inline, like [`max`]).
#[inline(always)]
pub fn min(a: f64, b: f64) -> f64 {
    if b < a || a.is_nan() {
        b
    } else {
        a
    }
}

/// Degrees to radians.
#[inline(always)]
pub fn deg2rad(d: f64) -> f64 {
    d * (core::f64::consts::PI / 180.0)
}

#[cfg(test)]
mod tests {
    fn ulp(v: f64) -> f64 {
        f64::from_bits(v.abs().to_bits() + 1) - v.abs()
    }

    /// From x0 = 0 the result is the series itself: sin δ and cos δ within an
    /// ulp of libm's over the whole series range (a dropped term shows here).
    #[test]
    fn sin_cos_near_series_is_accurate() {
        for i in 1..=2000 {
            for d in [
                i as f64 / 2000.0 / 64.0,
                -(i as f64) / 2000.0 / 64.0,
                i as f64 * 1e-9,
            ] {
                let (s, c) = super::sin_cos_near(d, 0.0, (0.0, 1.0));
                let (s1, c1) = super::sin_cos(d);
                assert!((s - s1).abs() <= ulp(s1), "sin {d}: {s} vs {s1}");
                assert!((c - c1).abs() <= ulp(c1), "cos {d}: {c} vs {c1}");
            }
        }
    }

    /// Away from 0 the angle-addition form is within 2⁻⁵³ of libm in absolute
    /// terms, and within 2 ulps where the value is at least 1/4; beyond the
    /// series range (and for NaN) it is libm's result.
    #[test]
    fn sin_cos_near_matches_libm() {
        let half = f64::EPSILON / 2.0;
        for &x0 in &[1e-7, -0.3, 0.52, 1.0, 1.5, -2.9, 3.1, 40.0, -1e4] {
            let base = super::sin_cos(x0);
            for i in -400..=400 {
                let x = x0 + i as f64 / 400.0 / 64.0;
                let (s, c) = super::sin_cos_near(x, x0, base);
                let (s1, c1) = super::sin_cos(x);
                for (what, got, want) in [("sin", s, s1), ("cos", c, c1)] {
                    let err = (got - want).abs();
                    assert!(err <= half, "{what} {x0}→{x}: {got} vs {want}");
                    if want.abs() >= 0.25 {
                        assert!(err <= 2.0 * ulp(want), "{what} {x0}→{x}: {got} vs {want}");
                    }
                }
            }
            let far = x0 + 0.02;
            assert_eq!(super::sin_cos_near(far, x0, base), super::sin_cos(far));
            assert!(super::sin_cos_near(f64::NAN, x0, base).0.is_nan());
        }
    }

    /// The core √ is the same IEEE operation as libm's: equal bits over a
    /// sweep of magnitudes (subnormal to huge) and the special values.
    #[test]
    fn sqrt_is_libm_sqrt() {
        let mut x = f64::from_bits(1);
        while x.is_finite() {
            for v in [x, x * 1.37, x * 1.999_999_999] {
                assert_eq!(super::sqrt(v).to_bits(), libm::sqrt(v).to_bits(), "√{v}");
            }
            x *= 3.1;
        }
        for v in [0.0, -0.0, f64::INFINITY, 2.0, 0.25] {
            assert_eq!(super::sqrt(v).to_bits(), libm::sqrt(v).to_bits(), "√{v}");
        }
        assert!(super::sqrt(-1.0).is_nan() && super::sqrt(f64::NAN).is_nan());
    }

    /// `max` ignores a NaN on either side, as `f64::max` does.
    #[test]
    fn max_ignores_nan() {
        let nan = f64::NAN;
        for (a, b) in [(1.0, 2.0), (2.0, 1.0), (-3.0, -4.0), (nan, 5.0), (5.0, nan)] {
            assert_eq!(super::max(a, b), a.max(b), "max({a}, {b})");
        }
        assert!(super::max(nan, nan).is_nan());
    }

    #[test]
    fn sin_cos_matches_separate_calls() {
        for &x in &[0.0, 0.3, -1.2, 2.5, 100.0, 1e-9] {
            let (s, c) = super::sin_cos(x);
            assert_eq!(s.to_bits(), super::sin(x).to_bits(), "sin({x})");
            assert_eq!(c.to_bits(), super::cos(x).to_bits(), "cos({x})");
        }
    }
}
