//! Bit-identical everywhere: every catalogued run (each scenario with each
//! controller, full 30 s) produces exactly the trace digest stored in
//! `tests/vectors/digests.json`, natively (`cargo test`) and in Node
//! (`wasm-pack test --node`). The digest covers every trace sample's bits and
//! the final state, so one flipped bit anywhere fails the test.
//!
//! After an intended numerical change, regenerate the file natively with
//! `ROTORLAB_BLESS=1 cargo test --release --test digests` and say why in the commit.

mod common;
use common::*;
use wasm_bindgen_test::wasm_bindgen_test;

const STORED: &str = include_str!("vectors/digests.json");

fn compute() -> Vec<(String, String, String, serde_json::Value)> {
    rotorlab::scenarios::catalogue()
        .map(|(s, c)| {
            let cfg = rotorlab::scenarios::config(s, c).expect("catalogued");
            let run = rotorlab::simulate(&cfg).expect("valid");
            assert!(run.diverged.is_none(), "{s}/{c} diverged");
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
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("ROTORLAB_BLESS").is_some() {
        let rows: Vec<_> = runs
            .iter()
            .map(|(s, c, d, iae)| serde_json::json!({ "scenario": s, "controller": c, "digest": d, "iae": iae }))
            .collect();
        let doc = serde_json::json!({
            "doc": "FNV-1a-64 (word-wise) digest of every trace sample's bits and the final state, per catalogued run (30 s, dt = 1e-3, trace every 10 steps); checked natively and under wasm-pack test --node. Regenerate: ROTORLAB_BLESS=1 cargo test --release --test digests",
            "runs": rows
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
        for axis in rotorlab::axes::AXES {
            assert_eq!(
                f(&iae[axis]).to_bits(),
                f(&row["iae"][axis]).to_bits(),
                "{s}/{c} iae {axis}"
            );
        }
        assert_eq!(d, row["digest"].as_str().unwrap_or(""), "{s}/{c} digest");
    }
}
