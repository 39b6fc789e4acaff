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

/// Degrees to radians.
#[inline(always)]
pub fn deg2rad(d: f64) -> f64 {
    d * (core::f64::consts::PI / 180.0)
}

#[cfg(test)]
mod tests {
    #[test]
    fn sin_cos_matches_separate_calls() {
        for &x in &[0.0, 0.3, -1.2, 2.5, 100.0, 1e-9] {
            let (s, c) = super::sin_cos(x);
            assert_eq!(s.to_bits(), super::sin(x).to_bits(), "sin({x})");
            assert_eq!(c.to_bits(), super::cos(x).to_bits(), "cos({x})");
        }
    }
}
