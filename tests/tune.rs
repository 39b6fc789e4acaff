//! The tuner (docs/fair.md): what a tune spec means, checked against the
//! study machinery and `rotorlab run`, its determinism on any thread count,
//! and its messages for bad specs.

mod cli_support;
use cli_support::*;
use rotorlab::tune::{self, BatchKind, Outcome, TuneSpec, Tuner, CLI_MAX_RUNS};
use serde_json::{json, Value};

/// A small tune: PD's z gains on 3-s runs of B, two training worlds.
fn small(budget: u64) -> Value {
    json!({
        "scenario": "B", "controller": "pd",
        "set": { "duration": 3 },
        "params": [
            { "path": "controller.pd.gains.z.kp", "range": [0.2, 400], "log": true },
            { "path": "controller.pd.gains.z.kd", "range": [0.1, 100], "log": true }
        ],
        "objective": { "iae.z": 1, "time_saturated.u1": 0.5 },
        "worlds": { "random": [ { "path": "plant.m", "uniform": [0.55, 0.8] } ], "runs": 2, "seed": 1 },
        "test": { "runs": 3, "seed": 2, "scenarios": ["D"] },
        "budget": budget, "seed": 4
    })
}

fn spec(v: Value) -> TuneSpec {
    TuneSpec::from_value(v).expect("spec parses")
}

fn run_native(v: Value) -> tune::TuneOutput {
    tune::run(
        spec(v),
        CLI_MAX_RUNS,
        |jobs| jobs.iter().map(tune::run_one).collect(),
        |_| {},
    )
    .expect("tune runs")
}

/// The history has exactly `budget` evaluations (the last generation cut
/// short), `best` is the running minimum, and the best evaluation is the
/// smallest objective of all.
#[test]
fn history_is_the_budget_and_best_is_the_running_minimum() {
    let out = run_native(small(15));
    assert_eq!(out.population, 6, "λ = 4 + ⌊3 ln 2⌋");
    assert_eq!(out.history.len(), 15);
    let mut min = f64::INFINITY;
    for (i, e) in out.history.iter().enumerate() {
        assert_eq!(e.eval, i as u64);
        assert_eq!(e.generation, i as u64 / 6);
        if let Some(f) = e.objective {
            min = min.min(f);
        }
        assert_eq!(e.best, Some(min), "evaluation {i}");
    }
    assert_eq!(out.best.objective, Some(min));
    assert_eq!(out.history[out.best.eval as usize].objective, Some(min));
    assert!(min < out.history[0].objective.unwrap_or(f64::INFINITY) || out.best.eval == 0);
}

/// An evaluation's objective is the mean over the training worlds of the
/// weighted metrics of the runs a study with the same draws gives: the
/// tuner's configs are the study's (the `train` output reruns the best).
#[test]
fn objective_is_the_weighted_mean_over_the_study_worlds() {
    let out = run_native(small(6));
    let best = &out.best;
    let mut set = serde_json::Map::new();
    set.insert("duration".into(), json!(3));
    for (p, v) in &best.values {
        set.insert(p.clone(), json!(v));
    }
    let study = rotorlab::study::Study::from_value(json!({
        "scenario": "B", "controllers": ["pd"], "set": set,
        "random": [ { "path": "plant.m", "uniform": [0.55, 0.8] } ], "runs": 2, "seed": 1
    }))
    .expect("study");
    let plan = study.plan(100).expect("plan");
    let rows = plan.run_range(0, plan.len()).expect("runs");
    let mean = rows
        .iter()
        .map(|r| r.metrics.iae.z + 0.5 * r.metrics.time_saturated.u1)
        .sum::<f64>()
        / 2.0;
    assert_eq!(best.objective.map(f64::to_bits), Some(mean.to_bits()));
    assert_eq!(out.train.rows, rows, "the train output is the study's rows");
}

/// The best config is the scenario with the preset, `set` and the best
/// values, as `rotorlab run --set …` builds it.
#[test]
fn best_config_is_what_run_with_set_builds() {
    let out = run_native(small(6));
    let mut cfg = rotorlab::scenarios::config("B", "pd").expect("catalogue");
    cfg = cfg.with_set("duration", "3").expect("set");
    for (p, v) in &out.best.values {
        cfg = cfg.with_set(p, &json!(v).to_string()).expect("set");
    }
    assert_eq!(out.config, cfg);
}

/// The same spec gives the same output; another seed samples other candidates.
#[test]
fn the_seed_alone_decides_the_candidates() {
    let a = run_native(small(8));
    let b = run_native(small(8));
    assert_eq!(a, b);
    let mut other = small(8);
    other["seed"] = json!(5);
    let c = run_native(other);
    assert_ne!(a.history[0].values, c.history[0].values);
}

/// Asking twice gives the same batch; a wrong number of outcomes is refused
/// and the batch stays; the batches are candidate-major over the worlds, then
/// the training worlds again and the tests.
#[test]
fn ask_and_tell_protocol() {
    let mut t = Tuner::new(spec(small(6)), CLI_MAX_RUNS).expect("valid");
    let first = t.ask().expect("ask").expect("a batch");
    assert_eq!(first, t.ask().expect("ask").expect("a batch"));
    let BatchKind::Train { candidates, .. } = &first.kind else {
        panic!("training comes first")
    };
    assert_eq!(first.jobs.len(), candidates.len() * 2);
    assert!(t.tell(Vec::new()).is_err(), "0 outcomes for 12 runs");
    let outs: Vec<Outcome> = first
        .jobs
        .iter()
        .map(|c| tune::run_one(c).expect("runs"))
        .collect();
    t.tell(outs).expect("tell");
    let test = t.ask().expect("ask").expect("the test batch");
    assert_eq!(test.kind, BatchKind::Test);
    assert_eq!(test.jobs.len(), 2 + 3 + 3, "train again, held-out B, D");
    assert!(
        t.output().is_err(),
        "not finished before the tests are told"
    );
    let outs: Vec<Outcome> = test
        .jobs
        .iter()
        .map(|c| tune::run_one(c).expect("runs"))
        .collect();
    t.tell(outs).expect("tell");
    assert!(t.ask().expect("ask").is_none());
    let out = t.output().expect("finished");
    assert_eq!(out.test.len(), 2);
    assert!(out.test[0].held_out && out.test[0].scenario == "B");
    assert_eq!(out.test[1].scenario, "D");
    assert_eq!(out.test[1].output.rows.len(), 3);
}

/// A diverged training world scores +∞ (`null`) and never becomes the best
/// while a finite evaluation exists.
#[test]
fn a_diverged_world_scores_infinity() {
    // φ's kp near 1e5 with dt = 0.01 tips the vehicle past 85° within 0.3 s.
    let mut v = small(12);
    v["params"] =
        json!([{ "path": "controller.pd.gains.phi.kp", "range": [1, 100000], "log": true }]);
    v["set"] = json!({ "duration": 3, "dt": 0.01 });
    v["sigma"] = json!(1.0);
    let out = run_native(v);
    let diverged: Vec<_> = out
        .history
        .iter()
        .filter(|e| e.objective.is_none())
        .collect();
    assert!(
        !diverged.is_empty(),
        "no candidate diverged; the test checks nothing"
    );
    assert!(diverged.iter().all(|e| e.diverged > 0));
    assert!(out.best.objective.is_some());
}

/// `--threads 1` and `--threads 2` write the same bytes.
#[test]
fn threads_do_not_change_the_result() {
    let f = TempFile::new(&small(12).to_string());
    let one = rotorlab(&["tune", f.arg(), "--threads", "1"]);
    let two = rotorlab(&["tune", f.arg(), "--threads", "2"]);
    assert!(
        one.status.success(),
        "{}",
        String::from_utf8_lossy(&one.stderr)
    );
    assert_eq!(one.stdout, two.stdout);
    let text = rotorlab(&["tune", f.arg(), "--format", "text"]);
    let text = String::from_utf8_lossy(&text.stdout);
    assert!(
        text.contains("best: evaluation") && text.contains("held-out worlds (B)"),
        "{text}"
    );
}

/// Bad specs exit 2 with one line naming the field, the value and what is allowed.
#[test]
fn bad_specs_exit_2_with_one_line() {
    let cases: [(Value, &str); 12] = [
        (json!({ "budget": 0 }), "budget = 0: must be a whole number of evaluations from 1 to 10000"),
        (json!({ "budget": 20000 }), "budget = 20000"),
        (
            json!({ "params": [{ "path": "controller.pd.gains.z.kq", "range": [1, 2] }] }),
            "params.0.path: controller.pd.gains.z.kq: no such field; known here: kd, kp",
        ),
        (
            json!({ "params": [{ "path": "controller.pd.gains.z.kp", "range": [2, 1] }] }),
            "params.0.range = [2, 1]: must be [lo, hi] with lo < hi",
        ),
        (
            json!({ "params": [{ "path": "controller.pd.gains.z.kp", "range": [1, 1] }] }),
            "params.0.range = [1, 1]",
        ),
        (
            json!({ "params": [{ "path": "controller.pd.gains.z.kp", "range": [-1, 2], "log": true }] }),
            "params.0.range = [-1, 2]: a log range must lie above 0",
        ),
        (
            json!({ "params": [{ "path": "controller.pd.gains.z.kp", "range": [1, 1e6], "log": true }] }),
            "params.0.range: at its high end: controller.pd.gains.z.kp = 1000000: must be between 0 and 100000",
        ),
        (json!({ "objective": { "iae.w": 1 } }), "objective = iae.w: is not a metric key"),
        (json!({ "objective": { "iae.z": -1 } }), "objective.iae.z = -1: a weight must be a finite number ≥ 0"),
        (json!({ "test": { "seed": 1 } }), "test.seed = 1: must differ from worlds.seed"),
        (json!({ "controller": "pdd" }), "controller: unknown controller 'pdd'"),
        (json!({ "params": [] }), "params = 0 parameters: must list 1 to 64 parameters"),
    ];
    for (patch, want) in cases {
        let mut v = small(10);
        for (k, x) in patch.as_object().expect("object") {
            v[k] = x.clone();
        }
        let f = TempFile::new(&v.to_string());
        let out = rotorlab(&["tune", f.arg()]);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{patch}: {err}");
        assert!(err.contains(want), "{patch}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
    }
    let f = TempFile::new("{\"scenario\": \"B\", \"budgett\": 3}");
    let out = rotorlab(&["tune", f.arg()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("unknown field `budgett`"));
}

/// A weight so large that a finite metric times it overflows is refused, so
/// an objective is +∞ only when a world diverged.
#[test]
fn an_overflowing_weight_is_refused() {
    let mut v = small(6);
    v["objective"] = json!({ "iae.z": 1e300 });
    let err = Tuner::new(spec(v), CLI_MAX_RUNS).expect_err("refused");
    assert_eq!(
        err.to_string(),
        "objective.iae.z = 1e300: a weight must be a finite number ≥ 0 and at most 1000000000"
    );
}
