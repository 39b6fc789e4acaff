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

/// √x (IEEE 754 exactly rounded, identical on every target).
#[inline(always)]
pub fn sqrt(x: f64) -> f64 {
    libm::sqrt(x)
}

/// (sin a, cos a) from a nearby angle `a0` whose (sin, cos) is known, by the
/// angle-addition formulas with Taylor series for the small difference
/// δ = a − a0 (|δ| ≤ 1/16: series truncation below 1e-18, a few ulps of
/// rounding). Used for the RK4 stages, whose angles differ from the sampled
/// state's by about rate·dt. Falls back to [`sin_cos`] for larger δ.
#[inline(always)]
pub fn sin_cos_near(a: f64, a0: f64, (s0, c0): (f64, f64)) -> (f64, f64) {
    let d = a - a0;
    if d.is_nan() || d.abs() > 0.0625 {
        return sin_cos(a);
    }
    let d2 = d * d;
    // sin δ = δ(1 − δ²/6 (1 − δ²/20 (1 − δ²/42 (1 − δ²/72))))
    let sd = d
        * (1.0
            - d2 * (1.0 / 6.0)
                * (1.0
                    - d2 * (1.0 / 20.0) * (1.0 - d2 * (1.0 / 42.0) * (1.0 - d2 * (1.0 / 72.0)))));
    // cos δ = 1 − δ²/2 (1 − δ²/12 (1 − δ²/30 (1 − δ²/56 (1 − δ²/90))))
    let cd = 1.0
        - d2 * 0.5
            * (1.0
                - d2 * (1.0 / 12.0)
                    * (1.0
                        - d2 * (1.0 / 30.0)
                            * (1.0 - d2 * (1.0 / 56.0) * (1.0 - d2 * (1.0 / 90.0)))));
    (s0 * cd + c0 * sd, c0 * cd - s0 * sd)
}

/// Degrees to radians.
#[inline(always)]
pub fn deg2rad(d: f64) -> f64 {
    d * (core::f64::consts::PI / 180.0)
}

#[cfg(test)]
mod tests {
    /// The small-step formula agrees with libm to a few ulps, and falls back beyond 1/16.
    #[test]
    fn sin_cos_near_matches_libm() {
        for &a0 in &[0.0, 0.5235987755982988, -1.3, 2.9, 1e-3] {
            let base = super::sin_cos(a0);
            for &d in &[0.0, 1e-9, -3e-4, 1e-3, 0.02, -0.0625, 0.3] {
                let (s, c) = super::sin_cos_near(a0 + d, a0, base);
                let (es, ec) = super::sin_cos(a0 + d);
                assert!(
                    (s - es).abs() <= 4.0 * f64::EPSILON,
                    "sin({a0}+{d}): {s} vs {es}"
                );
                assert!(
                    (c - ec).abs() <= 4.0 * f64::EPSILON,
                    "cos({a0}+{d}): {c} vs {ec}"
                );
            }
        }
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
