//! Bit-identical everywhere: every catalogued run (each scenario with each
//! controller, full 30 s) produces exactly the digests stored in
//! `tests/vectors/digests.json`, natively (`cargo test`) and in Node
//! (`wasm-pack test --node`): the digest of every trace column (its samples'
//! bits), the run digest (the physical columns and the final state) and the
//! legacy digest (every sample of the columns there were before per-column
//! digests, with their names, and the final state: the format older links
//! carry). One flipped bit anywhere fails the test; a new column is one new
//! entry per row, and moves no stored value.
//!
//! A few variants off the catalogue do the same for code paths the catalogue
//! does not reach: 7 and 15 RBF centres (the 8-pair rows), an uneven grid (one
//! exponential per centre), a leakage factor that folds the weight scale back
//! often, references that share a frequency with different phases, and every
//! world model of docs/studies.md (random streams, terms, sensor noise, a
//! true plant, actuator lag, waypoints) in one run.
//!
//! After an intended numerical change, or to add a new column's digests,
//! regenerate the file natively with
//! `ROTORLAB_BLESS=1 cargo test --release --test digests` and say why in the
//! commit (`git diff` shows which values moved).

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
    // Every world model at once (docs/studies.md §1–5): the random streams,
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

/// What the file stores of one run.
struct Digests {
    run: String,
    legacy: String,
    columns: Vec<(String, String)>,
    iae: serde_json::Value,
}

impl Digests {
    fn of(run: &rotorlab::RunResult) -> Self {
        Self {
            run: run.digest(),
            legacy: run.legacy_digest(),
            columns: run.column_digests(),
            iae: serde_json::to_value(run.metrics.iae).expect("serialisable"),
        }
    }
    /// The row's stored fields beside `key`.
    fn row(&self, key: serde_json::Value) -> serde_json::Value {
        let columns: serde_json::Map<_, _> = self
            .columns
            .iter()
            .map(|(n, d)| (n.clone(), d.clone().into()))
            .collect();
        let mut row = serde_json::json!({
            "digest": self.run, "legacy_digest": self.legacy, "columns": columns, "iae": self.iae,
        });
        if let (Some(row), Some(key)) = (row.as_object_mut(), key.as_object()) {
            row.extend(key.clone());
        }
        row
    }
}

fn variants() -> Vec<(String, Digests)> {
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
            (name.to_string(), Digests::of(&run))
        })
        .collect()
}

fn compute() -> Vec<(String, String, Digests)> {
    rotorlab::scenarios::runs()
        .map(|(s, c)| {
            let cfg = rotorlab::scenarios::config(s, c).expect("catalogued");
            let run = rotorlab::simulate(&cfg).expect("valid");
            let beyond = rotorlab::scenarios::scenario(s)
                .expect("catalogued")
                .beyond_paper;
            assert!(beyond || run.diverged.is_none(), "{s}/{c} diverged");
            (s.to_string(), c.to_string(), Digests::of(&run))
        })
        .collect()
}

/// Every catalogued run and every variant has the stored digests: each
/// column's, the run digest and the legacy digest, and its IAE per axis,
/// bit for bit. The legacy digests are the values this file held as
/// `digest` before per-column digests came in (moved unchanged into
/// `legacy_digest` then): recomputed here, natively and under Node, they
/// show that no value moved with the new format, and keep older links
/// checkable.
#[wasm_bindgen_test(unsupported = test)]
fn catalogue_digests_match_stored() {
    let runs = compute();
    let vars = variants();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("ROTORLAB_BLESS").is_some() {
        let rows: Vec<_> = runs
            .iter()
            .map(|(s, c, d)| d.row(serde_json::json!({ "scenario": s, "controller": c })))
            .collect();
        let var_rows: Vec<_> = vars
            .iter()
            .map(|(n, d)| d.row(serde_json::json!({ "variant": n })))
            .collect();
        let doc = serde_json::json!({
            "doc": "Per catalogued run (30 s, dt = 1e-3, trace every 10 steps) and per variant of tests/digests.rs (6 s), FNV-1a-64 (word-wise) digests: `columns`, each trace column's samples' bits; `digest`, the run digest (time, state, references and inputs, each after its name, then the final state: RunResult::digest); `legacy_digest`, the same hashing over every column there was before per-column digests (RunResult::legacy_digest, what older page links carry). Checked natively and under wasm-pack test --node. Regenerate: ROTORLAB_BLESS=1 cargo test --release --test digests",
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
    for ((s, c, d), row) in runs.iter().zip(rows) {
        assert_eq!(
            (s.as_str(), c.as_str()),
            (
                row["scenario"].as_str().unwrap_or(""),
                row["controller"].as_str().unwrap_or("")
            )
        );
        same_bits(&format!("{s}/{c}"), d, row);
    }
    let stored_vars = stored["variants"].as_array().expect("variants");
    assert_eq!(stored_vars.len(), vars.len(), "variants changed: re-bless");
    for ((n, d), row) in vars.iter().zip(stored_vars) {
        assert_eq!(n, row["variant"].as_str().unwrap_or(""));
        same_bits(n, d, row);
    }
}

/// The run's IAE per axis and its digests equal the stored row's, bit for
/// bit; it has exactly the stored columns.
fn same_bits(what: &str, d: &Digests, row: &serde_json::Value) {
    for axis in rotorlab::axes::Axis::ALL.map(|a| a.id()) {
        assert_eq!(
            f(&d.iae[axis]).to_bits(),
            f(&row["iae"][axis]).to_bits(),
            "{what} iae {axis}"
        );
    }
    let stored = row["columns"].as_object().expect("columns");
    for (name, digest) in &d.columns {
        let Some(want) = stored.get(name) else {
            panic!("{what}: column {name} has no stored digest; a new column? ROTORLAB_BLESS=1 adds it and moves no stored value")
        };
        assert_eq!(digest, want.as_str().unwrap_or(""), "{what} column {name}");
    }
    for name in stored.keys() {
        assert!(
            d.columns.iter().any(|(n, _)| n == name),
            "{what}: stored column {name} is no longer recorded"
        );
    }
    assert_eq!(
        d.run,
        row["digest"].as_str().unwrap_or(""),
        "{what} run digest"
    );
    assert_eq!(
        d.legacy,
        row["legacy_digest"].as_str().unwrap_or(""),
        "{what} legacy digest (the format before per-column digests)"
    );
}

/// A run with 30 more columns (`theory.record`, an observer that changes no
/// number) keeps its run digest and every other column's digest: adding a
/// column moves no digest of the columns there were.
#[wasm_bindgen_test(unsupported = test)]
fn more_columns_move_no_digest() {
    let cfg = rotorlab::scenarios::config("B", "proposed").expect("catalogued");
    let plain = rotorlab::simulate(&cfg).expect("valid");
    let mut with = cfg.clone();
    with.theory.record = true;
    let more = rotorlab::simulate(&with).expect("valid");
    let (a, b) = (plain.column_digests(), more.column_digests());
    assert_eq!(b.len(), a.len() + 30, "theory.record adds 30 columns");
    assert_eq!(&b[..a.len()], &a[..]);
    assert_eq!(plain.digest(), more.digest());
}

const STUDY_STORED: &str = include_str!("vectors/study_digests.json");

/// FNV-1a-64 of a JSON text's bytes (the trace's own digest, fed byte by
/// byte): equal text, so equal shortest round-trip numbers, so equal bits.
fn text_digest(text: &str) -> String {
    let mut h = rotorlab::sim::trace::Fnv64::default();
    h.bytes(text.as_bytes());
    h.hex()
}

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
    let digest = text_digest(&serde_json::to_string(&rows).expect("rows serialise"));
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

const TUNE_STORED: &str = include_str!("vectors/tune_digests.json");

/// A small tune (PD's z gains, 2-s runs of B, 2 training worlds, 14
/// evaluations: two generations of 6 and a last one cut to 2) samples the
/// same candidates and scores them the same natively and in Node: an
/// FNV-1a-64 digest of the history's JSON text and each evaluation's
/// objective equal the stored ones (`ROTORLAB_BLESS=1 cargo test --release
/// --test digests` writes them). So CMA-ES's arithmetic, its random stream and
/// the runs are the same on both targets.
#[wasm_bindgen_test(unsupported = test)]
fn tune_history_digest_matches_stored() {
    use rotorlab::tune;
    let stored = json(TUNE_STORED);
    let spec = tune::TuneSpec::from_value(stored["spec"].clone()).expect("spec parses");
    let out = tune::run(
        spec,
        tune::PAGE_MAX_RUNS,
        |jobs| jobs.iter().map(tune::run_one).collect(),
        |_| {},
    )
    .expect("tune runs");
    let digest = text_digest(&serde_json::to_string(&out.history).expect("history serialises"));
    let objectives: Vec<serde_json::Value> =
        out.history.iter().map(|e| e.objective.into()).collect();
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("ROTORLAB_BLESS").is_some() {
        let doc = serde_json::json!({
            "doc": stored["doc"],
            "spec": stored["spec"],
            "digest": digest,
            "objectives": objectives,
        });
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/vectors/tune_digests.json"
        );
        std::fs::write(
            path,
            serde_json::to_string_pretty(&doc).expect("json") + "\n",
        )
        .expect("write tune_digests.json");
        return;
    }
    let want = stored["objectives"].as_array().expect("objectives");
    assert_eq!(objectives.len(), want.len());
    for (i, (got, want)) in objectives.iter().zip(want).enumerate() {
        assert_eq!(f(got).to_bits(), f(want).to_bits(), "evaluation {i}");
    }
    assert_eq!(
        digest,
        stored["digest"].as_str().unwrap_or(""),
        "history digest"
    );
}
