#![cfg(not(target_arch = "wasm32"))]
//! Random configs and random JSON never make validation, parsing or simulation
//! panic. A config is either refused with an error naming a path (and
//! `validate` and `simulate` agree on it), or it runs: then the run either
//! reports a divergence, or every metric and every trace sample is finite and
//! the trace has the promised shape. Parsed configs round-trip through JSON.

use proptest::prelude::*;
use proptest::sample::{select, Index};
use rotorlab::axes::PerInput;
use rotorlab::control::antisat::LambdaJump;
use rotorlab::control::cascade::{AttitudeRefDerivative, YawInEq7};
use rotorlab::control::dsc::FilterStart;
use rotorlab::metrics::Metrics;
use rotorlab::sim::{validate, ControllerKind};
use rotorlab::{scenarios, simulate, SimConfig};
use serde_json::Value;

/// Every numeric field of a config except `duration` and `dt` (which bound
/// the run time and are drawn separately).
fn numeric_fields(c: &mut SimConfig) -> Vec<&mut f64> {
    let mut f: Vec<&mut f64> = Vec::new();
    let p = &mut c.params;
    f.extend([
        &mut p.m, &mut p.l, &mut p.g, &mut p.ix, &mut p.iy, &mut p.iz, &mut p.b, &mut p.d,
    ]);
    let l = &mut c.limits;
    for r in [&mut l.u1, &mut l.u2, &mut l.u3, &mut l.u4, &mut l.uxy] {
        f.extend([&mut r.min, &mut r.max]);
    }
    f.push(&mut l.tilt_command_deg);
    let s = &mut c.initial_state;
    f.extend([
        &mut s.phi,
        &mut s.theta,
        &mut s.psi,
        &mut s.x,
        &mut s.y,
        &mut s.z,
        &mut s.phi_dot,
        &mut s.theta_dot,
        &mut s.psi_dot,
        &mut s.x_dot,
        &mut s.y_dot,
        &mut s.z_dot,
    ]);
    let r = &mut c.reference;
    for s in [&mut r.x, &mut r.y, &mut r.z, &mut r.psi] {
        f.extend([
            &mut s.offset,
            &mut s.rate,
            &mut s.amp,
            &mut s.omega,
            &mut s.phase,
        ]);
    }
    let d = &mut c.disturbance;
    f.extend([&mut d.scale, &mut d.omega]);
    f.extend(d.bias.as_array_mut());
    f.extend(d.amplitude.as_array_mut());
    f.push(&mut c.cascade.dirty_tau);
    let k = &mut c.controller;
    f.extend([&mut k.proposed.epsilon, &mut k.proposed.rbf_width]);
    for g in k.proposed.gains.as_array_mut() {
        f.extend([
            &mut g.k1,
            &mut g.k2,
            &mut g.tau,
            &mut g.k,
            &mut g.eta,
            &mut g.gamma,
        ]);
    }
    for g in k.pd.gains.as_array_mut() {
        f.extend([&mut g.kp, &mut g.kd]);
    }
    for w in k.lqr.weights.as_array_mut() {
        f.extend([&mut w.q_pos, &mut w.q_vel, &mut w.r]);
    }
    for g in k.backstepping.gains.as_array_mut() {
        f.extend([&mut g.k1, &mut g.k2]);
    }
    let v = &mut c.divergence;
    f.extend([&mut v.max_tilt_deg, &mut v.max_position]);
    f
}

/// Numbers of every kind: specials, small, large, and arbitrary bit patterns.
fn wild() -> impl Strategy<Value = f64> {
    prop_oneof![
        3 => select(vec![
            0.0, -0.0, 1.0, -1.0, 0.5, 2.0, 10.0, 90.0, 107.0, 1e3, 1e4, 1e6, -1e6, 1e9,
            1e300, -1e300, 1e-300, 5e-324, f64::MAX, f64::MIN,
            f64::NAN, f64::INFINITY, f64::NEG_INFINITY,
        ]),
        4 => -10.0..10.0f64,
        2 => -1e5..1e5f64,
        1 => any::<f64>(),
    ]
}

#[derive(Debug, Clone)]
struct Case {
    scenario: &'static str,
    controller: &'static str,
    kind: Option<ControllerKind>,
    duration: f64,
    dt: f64,
    record_every: u32,
    pokes: Vec<(Index, f64)>,
    centres: Option<Vec<f64>>,
    switches: [bool; 8],
}

fn case() -> impl Strategy<Value = Case> {
    let ids = |v: &[&'static str]| select(v.to_vec());
    let scen: Vec<&'static str> = scenarios::SCENARIOS.iter().map(|s| s.id).collect();
    let ctrl: Vec<&'static str> = scenarios::CONTROLLERS.iter().map(|c| c.id).collect();
    (
        (
            ids(&scen),
            ids(&ctrl),
            prop::option::weighted(0.3, select(ControllerKind::ALL.to_vec())),
        ),
        prop_oneof![
            6 => 0.0..2.0f64,
            1 => select(vec![0.0, -1.0, 1e-9, 600.5, f64::NAN, f64::INFINITY]),
        ],
        prop_oneof![
            3 => 1e-4..1e-3f64,
            3 => 1e-3..1e-2f64,
            1 => select(vec![1e-5, 1e-2, 0.0, -1e-3, 9e-6, 0.011, f64::NAN, f64::INFINITY]),
        ],
        prop_oneof![6 => 1..50u32, 1 => select(vec![0, 1, u32::MAX])],
        prop::collection::vec((any::<Index>(), wild()), 0..4),
        prop::option::weighted(
            0.3,
            prop::collection::vec(prop_oneof![4 => -3.0..3.0f64, 1 => wild()], 0..18),
        ),
        any::<[bool; 8]>(),
    )
        .prop_map(
            |(
                (scenario, controller, kind),
                duration,
                dt,
                record_every,
                pokes,
                centres,
                switches,
            )| {
                Case {
                    scenario,
                    controller,
                    kind,
                    duration,
                    dt,
                    record_every,
                    pokes,
                    centres,
                    switches,
                }
            },
        )
}

fn build(k: &Case) -> SimConfig {
    let mut c = scenarios::config(k.scenario, k.controller).unwrap();
    if let Some(kind) = k.kind {
        c.controller.kind = kind;
    }
    // Keep runs short: at most 2 s, and at most 0.05 s below dt = 1e-4.
    c.dt = k.dt;
    c.duration = if k.dt < 1e-4 && k.duration > 0.05 {
        0.05
    } else {
        k.duration
    };
    c.record_every = k.record_every;
    for (i, v) in &k.pokes {
        let mut f = numeric_fields(&mut c);
        let n = f.len();
        *f[i.index(n)] = *v;
    }
    if let Some(centres) = &k.centres {
        c.controller.proposed.rbf_centres = centres.clone();
    }
    let s = k.switches;
    let p = &mut c.controller.proposed;
    if s[0] {
        p.rbf = !p.rbf;
    }
    if s[1] {
        p.anti_saturation = !p.anti_saturation;
    }
    if s[2] {
        p.filter_start = match p.filter_start {
            FilterStart::Xbar2 => FilterStart::Zero,
            FilterStart::Zero => FilterStart::Xbar2,
        };
    }
    if s[3] {
        p.lambda_jump = LambdaJump::Du;
    }
    if s[4] {
        c.cascade.attitude_ref_derivative = if s[5] {
            AttitudeRefDerivative::Dirty
        } else {
            AttitudeRefDerivative::Zero
        };
    }
    if s[6] {
        c.cascade.yaw_in_eq7 = YawInEq7::Desired;
    }
    if s[7] {
        c.disturbance.enabled = !c.disturbance.enabled;
    }
    c
}

fn per_input(p: &PerInput<f64>) -> [f64; 6] {
    [p.u1, p.u2, p.u3, p.u4, p.ux, p.uy]
}

fn metric_values(m: &Metrics) -> Vec<f64> {
    let mut v = Vec::new();
    for a in [&m.iae, &m.ise, &m.itae, &m.rms] {
        v.extend(a.as_array().map(|x| *x));
    }
    for p in [&m.peak_cmd, &m.peak_applied, &m.time_saturated] {
        v.extend(per_input(p));
    }
    if let Some(e) = &m.rbf_error_rms {
        v.extend(e.as_array().map(|x| *x));
    }
    v
}

/// The outcome of `cfg`: refused with a path (by `validate` and `simulate`
/// alike), or run to a finite result of the right shape, or reported diverged.
fn check_outcome(cfg: &SimConfig) -> Result<(), TestCaseError> {
    let checked = validate(cfg);
    let run = match simulate(cfg) {
        Err(e) => {
            prop_assert_eq!(checked, Err(e.clone()), "validate and simulate disagree");
            prop_assert!(!e.path().is_empty());
            let text = e.to_string();
            prop_assert!(
                text.starts_with(e.path()),
                "'{}' does not start with its path",
                text
            );
            return Ok(());
        }
        Ok(run) => run,
    };
    prop_assert!(
        checked.is_ok(),
        "simulate ran a config validate refuses: {:?}",
        checked
    );
    let steps = cfg.steps();
    let t = run.trace.column("t").unwrap();
    for col in run.trace.columns() {
        prop_assert_eq!(col.len(), t.len());
    }
    prop_assert!(
        t.windows(2).all(|w| w[0] < w[1]),
        "trace time not increasing"
    );
    prop_assert!(run.metrics.steps <= steps);
    match &run.diverged {
        None => {
            prop_assert_eq!(run.metrics.steps, steps);
            prop_assert_eq!(t.len() as u64, cfg.trace_rows());
            for v in metric_values(&run.metrics) {
                prop_assert!(v.is_finite(), "non-finite metric in {:?}", run.metrics);
            }
            prop_assert!(run.final_state.to_array().iter().all(|v| v.is_finite()));
            for (name, col) in run.trace.names().iter().zip(run.trace.columns()) {
                let bad = col.iter().find(|v| !v.is_finite());
                prop_assert!(bad.is_none(), "trace column {} holds {:?}", name, bad);
            }
        }
        Some(d) => {
            prop_assert!(!d.reason.is_empty());
            prop_assert!(d.t.is_finite() && d.t >= 0.0 && d.t <= cfg.duration + cfg.dt);
            prop_assert!(d.step <= steps);
            prop_assert!(run.metrics.steps >= d.step);
            if let Some(last) = t.last() {
                prop_assert!(
                    *last <= d.t,
                    "trace at {} after divergence at {}",
                    last,
                    d.t
                );
            }
        }
    }
    Ok(())
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 128, failure_persistence: None, ..ProptestConfig::default() })]

    /// Validation and simulation never panic; a refused config names a path, an accepted one runs to a finite result or reports its divergence.
    #[test]
    fn random_configs_never_panic(k in case()) {
        check_outcome(&build(&k))?;
    }

    /// Arbitrary text fed to `from_json_over` never panics; an error names a path.
    #[test]
    fn arbitrary_text_never_panics(text in prop_oneof![
        any::<String>(),
        r#"[\{\}\[\]":,0-9a-z._eE+ -]{0,60}"#,
        r#"\{"(dt|duration|limits|controller|record_every)": ?[-0-9.eE]{1,12}\}"#,
    ]) {
        let base = SimConfig::default();
        match SimConfig::from_json_over(&base, &text) {
            Ok(c) => { let _ = validate(&c); }
            Err(e) => prop_assert!(!e.path().is_empty()),
        }
    }
}

/// Arbitrary JSON values, leaves included.
fn json_value() -> impl Strategy<Value = Value> {
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        any::<i64>().prop_map(Value::from),
        any::<u64>().prop_map(Value::from),
        any::<f64>().prop_map(Value::from),
        (-20.0..20.0f64).prop_map(Value::from),
        select(vec!["proposed", "pd", "lqr", "zero", "dirty", "x", ""]).prop_map(Value::from),
        "[a-z_]{0,8}".prop_map(Value::String),
    ];
    leaf.prop_recursive(3, 24, 4, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..4).prop_map(Value::Array),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..4)
                .prop_map(|m| Value::Object(m.into_iter().collect())),
        ]
    })
}

/// JSON-pointer paths of every leaf of `v`, parents included.
fn paths(v: &Value, here: String, out: &mut Vec<String>) {
    out.push(here.clone());
    match v {
        Value::Object(m) => m
            .iter()
            .for_each(|(k, c)| paths(c, format!("{here}/{k}"), out)),
        Value::Array(a) => a
            .iter()
            .enumerate()
            .for_each(|(i, c)| paths(c, format!("{here}/{i}"), out)),
        _ => {}
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, failure_persistence: None, ..ProptestConfig::default() })]

    /// The full config with random subtrees replaced by arbitrary JSON never panics; whatever parses round-trips through JSON text.
    #[test]
    fn mutated_config_json_never_panics(
        edits in prop::collection::vec((any::<Index>(), json_value()), 1..4),
        extra in prop::option::of(("[a-z_]{1,8}", json_value())),
    ) {
        let base = scenarios::config("C", "proposed").unwrap();
        let mut doc = base.to_value();
        for (i, v) in edits {
            let mut all = Vec::new();
            paths(&doc, String::new(), &mut all);
            let p = &all[i.index(all.len())];
            if p.is_empty() {
                continue; // keep the root an object: that case has its own test
            }
            *doc.pointer_mut(p).unwrap() = v;
        }
        if let (Some((k, v)), Some(m)) = (extra, doc.as_object_mut()) {
            m.insert(k, v);
        }
        let text = serde_json::to_string(&doc).unwrap();
        match SimConfig::from_json_over(&base, &text) {
            Err(e) => prop_assert!(!e.path().is_empty()),
            Ok(c) => {
                let again = serde_json::to_string(&c.to_value()).unwrap();
                let back = SimConfig::from_json_over(&SimConfig::default(), &again).unwrap();
                prop_assert_eq!(&back, &c, "config does not round-trip through JSON");
                if validate(&c).is_ok() && c.steps() <= 2000 {
                    let run = simulate(&c).unwrap();
                    prop_assert!(run.diverged.is_some() || run.trace.columns().flatten().all(|v| v.is_finite()));
                }
            }
        }
    }
}

/// Every numeric field set in turn to boundary and extreme values, under every
/// controller preset: never a panic, and the outcome obeys `check_outcome`.
#[test]
fn boundary_values_never_panic() {
    let values = [
        0.0,
        -0.0,
        5e-324,
        -5e-324,
        1e-300,
        1e-6,
        0.01,
        89.99,
        9.99e3,
        -9.99e3,
        1e5,
        -1e6,
        1e6,
        9.99e8,
        f64::NAN,
    ];
    let fields = numeric_fields(&mut SimConfig::default()).len();
    for ctrl in scenarios::CONTROLLERS {
        for i in 0..fields {
            for v in values {
                let mut c = scenarios::config("B", ctrl.id).unwrap();
                c.duration = 0.1;
                c.controller.proposed.filter_start = FilterStart::Zero;
                *numeric_fields(&mut c)[i] = v;
                if let Err(e) = check_outcome(&c) {
                    let base = scenarios::config("B", ctrl.id).unwrap().to_value();
                    let field = changed_leaf(&base, &c.to_value(), "");
                    panic!("{} with {field} = {v}: {e}", ctrl.id);
                }
            }
        }
    }
}

/// The dotted path of the first leaf where `a` and `b` differ.
fn changed_leaf(a: &Value, b: &Value, here: &str) -> String {
    let join = |k: &str| {
        if here.is_empty() {
            k.to_string()
        } else {
            format!("{here}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => x
            .iter()
            .filter(|(k, v)| y.get(*k) != Some(v))
            .map(|(k, v)| changed_leaf(v, &y[k], &join(k)))
            .next(),
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find(|(_, (p, q))| p != q)
            .map(|(i, (p, q))| changed_leaf(p, q, &join(&i.to_string()))),
        _ => None,
    }
    .unwrap_or_else(|| here.to_string())
}
