//! Helpers shared by the test files that run both natively and under
//! `wasm-pack test --node`. Vector files are embedded with `include_str!`
//! (wasm32 under Node has no filesystem).
#![allow(dead_code)]

use serde_json::Value;

pub fn json(text: &str) -> Value {
    serde_json::from_str(text).expect("vector file is valid JSON")
}

pub fn f(v: &Value) -> f64 {
    v.as_f64()
        .unwrap_or_else(|| panic!("expected a number, got {v}"))
}

pub fn fs(v: &Value) -> Vec<f64> {
    v.as_array()
        .unwrap_or_else(|| panic!("expected an array, got {v}"))
        .iter()
        .map(f)
        .collect()
}

/// |a − b| ≤ rel·max(|b|, floor): relative, with an absolute floor for values near 0.
pub fn close(what: &str, a: f64, b: f64, rel: f64, floor: f64) {
    let tol = rel * b.abs().max(floor);
    assert!(
        (a - b).abs() <= tol,
        "{what}: got {a:e}, expected {b:e} (|diff| = {:e} > {tol:e})",
        (a - b).abs()
    );
}

pub fn close_all(what: &str, a: &[f64], b: &[f64], rel: f64, floor: f64) {
    assert_eq!(a.len(), b.len(), "{what}: length");
    for (i, (x, y)) in a.iter().zip(b).enumerate() {
        close(&format!("{what}[{i}]"), *x, *y, rel, floor);
    }
}
