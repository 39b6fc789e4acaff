//! Bit-identical everywhere: every catalogued run (each scenario with each
//! controller, full 30 s) produces exactly the trace digest stored in
//! `tests/vectors/digests.json`, natively (`cargo test`) and in Node
//! (`wasm-pack test --node`). The digest covers every trace sample's bits and
//! the final state, so one flipped bit anywhere fails the test.
//!
//! A few variants off the catalogue do the same for code paths the catalogue
//! does not reach: 7 and 15 RBF centres (the 8-pair rows), an uneven grid (one
//! exponential per centre), a leakage factor that folds the weight scale back
//! often, references that share a frequency with different phases, and every
//! world model of spec/studies.md (random streams, terms, sensor noise, a
//! true plant, actuator lag, waypoints) in one run.
//!
//! After an intended numerical change, regenerate the file natively with
//! `ROTORLAB_BLESS=1 cargo test --release --test digests` and say why in the commit.

mod common;
use common::*;
use wasm_bindgen_test::wasm_bindgen_test;

const STORED: &str = include_str!("vectors/digests.json");

/// (name, scenario, controller, config overlay as JSON), run for 6 s.
const VARIANTS: [(&str, &str, &str, &str); 6] = [
    (
        "rbf-7",
        "B",
        "proposed",
        r#"{"controller": {"proposed": {"rbf_centres": [-3, -2, -1, 0, 1, 2, 3], "rbf_width": 1.5}}}"#,
    ),
    (
        "rbf-15",
        "C",
        "proposed",
        r#"{"controller": {"proposed": {"rbf_centres": [-3.5, -3, -2.5, -2, -1.5, -1, -0.5, 0, 0.5, 1, 1.5, 2, 2.5, 3, 3.5], "rbf_width": 0.6}}}"#,
    ),
    (
        "rbf-uneven",
        "B",
        "proposed",
        r#"{"controller": {"proposed": {"rbf_centres": [-2, -0.3, 0, 1.1, 2.5], "rbf_width": 1.2}}}"#,
    ),
    (
        "weight-fold",
        "B",
        "proposed",
        r#"{"controller": {"proposed": {"gains": {"x": {"gamma": 50, "eta": 19.9}, "phi": {"gamma": 50, "eta": 19.9}}}}}"#,
    ),
    (
        "shared-omega",
        "B",
        "pd",
        r#"{"reference": {"x": {"amp": 0.5, "omega": 0.8, "phase": 1.2}, "y": {"amp": 0.3, "omega": 0.8, "phase": -0.4}, "z": {"offset": 2, "rate": 0.05, "amp": 0.2, "omega": -0.8}}}"#,
    ),
    // Every world model at once (spec/studies.md §1–5): the random streams,
    // the terms, sensor noise, the true plant and the lag, bit for bit.
    (
        "world",
        "B",
        "proposed",
        r#"{"disturbance": {"terms": [
            {"kind": "sine", "axes": ["y", "psi"], "bias": 0.1, "amp": 0.3, "omega": 2.0, "phase": 0.4},
            {"kind": "step", "axes": "all", "t0": 1.5, "value": 0.2},
            {"kind": "pulse", "axes": ["z"], "t0": 2, "width": 0.5, "value": -1},
            {"kind": "gust", "axes": ["y"], "t0": 3, "length": 1, "peak": 1.5},
            {"kind": "noise", "axes": ["x", "z"], "sigma": 0.3, "corr_time": 0.2},
            {"kind": "noise", "axes": ["x"], "sigma": 0.1, "corr_time": 1.0}]},
          "actuator": {"time_constant": 0.02},
          "sensor_noise": {"position": 0.002, "angle": 0.0005, "velocity": 0.004, "rate": 0.001},
          "plant": {"m": 0.7, "iz": 0.014},
          "random_seed": 42,
          "cascade": {"attitude_ref_derivative": "dirty"},
          "reference": {"kind": "waypoints", "points": [
            {"t": 0, "x": 0, "y": 0, "z": 1, "psi": 0},
            {"t": 2.5, "x": 1, "y": -0.5, "z": 2, "psi": 0.3},
            {"t": 5, "x": 1, "y": 0.5, "z": 2, "psi": 0.3}]}}"#,
    ),
];

fn variants() -> Vec<(String, String, serde_json::Value)> {
    VARIANTS
        .iter()
        .map(|(name, s, c, overlay)| {
            let base = rotorlab::scenarios::config(s, c).expect("catalogued");
            let mut cfg = rotorlab::sim::config::SimConfig::from_json_over(&base, overlay)
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            cfg.duration = 6.0;
            let run = rotorlab::simulate(&cfg).unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(
                run.diverged.is_none(),
                "{name} diverged: {:?}",
                run.diverged
            );
            (
                name.to_string(),
                run.digest(),
                serde_json::to_value(run.metrics.iae).expect("serialisable"),
            )
        })
        .collect()
}

fn compute() -> Vec<(String, String, String, serde_json::Value)> {
    rotorlab::scenarios::runs()
        .map(|(s, c)| {
            let cfg = rotorlab::scenarios::config(s, c).expect("catalogued");
            let run = rotorlab::simulate(&cfg).expect("valid");
            let beyond = rotorlab::scenarios::scenario(s)
                .expect("catalogued")
                .beyond_paper;
            assert!(beyond || run.diverged.is_none(), "{s}/{c} diverged");
            (
                s.to_string(),
                c.to_string(),
                run.digest(),
                serde_json::to_value(run.metrics.iae).expect("serialisable"),
            )
        })
        .collect()
}

#[wasm_bindgen_test(unsupported = test)]
fn catalogue_digests_match_stored() {
    let runs = compute();
    let vars = variants();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("ROTORLAB_BLESS").is_some() {
        let rows: Vec<_> = runs
            .iter()
            .map(|(s, c, d, iae)| serde_json::json!({ "scenario": s, "controller": c, "digest": d, "iae": iae }))
            .collect();
        let var_rows: Vec<_> = vars
            .iter()
            .map(|(n, d, iae)| serde_json::json!({ "variant": n, "digest": d, "iae": iae }))
            .collect();
        let doc = serde_json::json!({
            "doc": "FNV-1a-64 (word-wise) digest of every trace sample's bits and the final state, per catalogued run (30 s, dt = 1e-3, trace every 10 steps) and per variant of tests/digests.rs (6 s); checked natively and under wasm-pack test --node. Regenerate: ROTORLAB_BLESS=1 cargo test --release --test digests",
            "runs": rows,
            "variants": var_rows
        });
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/vectors/digests.json");
        std::fs::write(
            path,
            serde_json::to_string_pretty(&doc).expect("json") + "\n",
        )
        .expect("write digests.json");
        return;
    }
    let stored = json(STORED);
    let rows = stored["runs"].as_array().expect("runs");
    assert_eq!(rows.len(), runs.len(), "catalogue size changed: re-bless");
    for ((s, c, d, iae), row) in runs.iter().zip(rows) {
        assert_eq!(
            (s.as_str(), c.as_str()),
            (
                row["scenario"].as_str().unwrap_or(""),
                row["controller"].as_str().unwrap_or("")
            )
        );
        same_bits(&format!("{s}/{c}"), d, iae, row);
    }
    let stored_vars = stored["variants"].as_array().expect("variants");
    assert_eq!(stored_vars.len(), vars.len(), "variants changed: re-bless");
    for ((n, d, iae), row) in vars.iter().zip(stored_vars) {
        assert_eq!(n, row["variant"].as_str().unwrap_or(""));
        same_bits(n, d, iae, row);
    }
}

/// The run's IAE per axis and its digest equal the stored row's, bit for bit.
fn same_bits(what: &str, digest: &str, iae: &serde_json::Value, row: &serde_json::Value) {
    for axis in rotorlab::axes::Axis::ALL.map(|a| a.id()) {
        assert_eq!(
            f(&iae[axis]).to_bits(),
            f(&row["iae"][axis]).to_bits(),
            "{what} iae {axis}"
        );
    }
    assert_eq!(
        digest,
        row["digest"].as_str().unwrap_or(""),
        "{what} digest"
    );
}

const STUDY_STORED: &str = include_str!("vectors/study_digests.json");

/// A small study (2 cells × 3 draws × 2 controllers, 2-s runs, uniform and
/// normal draws) gives the same rows natively and in Node: an FNV-1a-64
/// digest of the rows' JSON text (shortest round-trip numbers, so equal text
/// means equal bits) and each row's z IAE equal the stored ones, which
/// `ROTORLAB_BLESS=1 cargo test --release --test digests` writes.
#[wasm_bindgen_test(unsupported = test)]
fn study_rows_digest_matches_stored() {
    let stored = json(STUDY_STORED);
    let study = rotorlab::study::Study::from_value(stored["spec"].clone()).expect("spec parses");
    let plan = study
        .plan(rotorlab::study::PAGE_MAX_RUNS)
        .expect("spec is valid");
    let rows = plan.run_range(0, plan.len()).expect("runs");
    let text = serde_json::to_string(&rows).expect("rows serialise");
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
    }
    let digest = format!("{h:016x}");
    let iae_z: Vec<serde_json::Value> = rows.iter().map(|r| r.metrics.iae.z.into()).collect();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("ROTORLAB_BLESS").is_some() {
        let doc = serde_json::json!({
            "doc": stored["doc"],
            "spec": stored["spec"],
            "rows": rows.len(),
            "digest": digest,
            "iae_z": iae_z,
        });
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/vectors/study_digests.json"
        );
        std::fs::write(
            path,
            serde_json::to_string_pretty(&doc).expect("json") + "\n",
        )
        .expect("write study_digests.json");
        return;
    }
    assert_eq!(rows.len() as u64, stored["rows"].as_u64().unwrap_or(0));
    for (i, (got, want)) in iae_z
        .iter()
        .zip(stored["iae_z"].as_array().expect("iae_z"))
        .enumerate()
    {
        assert_eq!(f(got).to_bits(), f(want).to_bits(), "row {i} iae z");
    }
    assert_eq!(
        digest,
        stored["digest"].as_str().unwrap_or(""),
        "rows digest"
    );
}
