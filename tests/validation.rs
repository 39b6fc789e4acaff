#![cfg(not(target_arch = "wasm32"))]
//! Every rule of `src/sim/validate.rs` rejects a bad value before the first
//! step, with an error naming the field's exact dotted path, the value given
//! and what is allowed; values on the boundary are accepted. Parse errors from
//! `SimConfig::from_json_over` and `SimConfig::with_set` name their path too.

use rotorlab::axes::{Axis, PerAxis};
use rotorlab::model::State;
use rotorlab::sim::validate;
use rotorlab::{scenarios, simulate, ConfigError, SimConfig};

/// Loop `i` (0 = x … 5 = ψ) of a per-axis value.
fn nth<T>(p: &mut PerAxis<T>, i: usize) -> &mut T {
    &mut p[Axis::ALL[i]]
}

/// The axis ids in loop order.
const AXES: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];

fn base() -> SimConfig {
    scenarios::config("B", "proposed").unwrap()
}

/// `simulate` (and `validate`) reject `cfg` with `Invalid { path, value, .. }`
/// whose `allowed` contains every fragment of `allowed`.
fn rejects(cfg: &SimConfig, path: &str, value: &str, allowed: &[&str]) {
    let err = simulate(cfg).expect_err(&format!("{path} = {value} was accepted"));
    assert_eq!(
        validate(cfg).unwrap_err(),
        err,
        "validate and simulate differ"
    );
    let ConfigError::Invalid {
        path: p,
        value: v,
        allowed: a,
    } = &err
    else {
        panic!("expected Invalid for {path}, got {err:?}");
    };
    assert_eq!(p, path, "wrong path in {err}");
    assert_eq!(err.path(), path);
    assert_eq!(v, value, "wrong value in {err}");
    for frag in allowed {
        assert!(a.contains(frag), "{path}: '{a}' does not mention '{frag}'");
    }
    let text = err.to_string();
    assert!(
        text.starts_with(&format!("{path} = {value}: ")),
        "message '{text}' does not name the path and value"
    );
}

fn accepts(cfg: &SimConfig, what: &str) {
    if let Err(e) = validate(cfg) {
        panic!("{what} was rejected: {e}");
    }
}

/// Runs `set` with each bad value on a fresh base config and checks the error.
fn each_bad(path: &str, bad: &[(f64, &str)], allowed: &[&str], set: impl Fn(&mut SimConfig, f64)) {
    for &(v, text) in bad {
        let mut c = base();
        set(&mut c, v);
        let expect: &[&str] = if v.is_finite() {
            allowed
        } else {
            &["must be a finite number"]
        };
        rejects(&c, path, text, expect);
    }
}

const NON_FINITE: [(f64, &str); 3] = [
    (f64::NAN, "NaN"),
    (f64::INFINITY, "inf"),
    (f64::NEG_INFINITY, "-inf"),
];

/// duration must be finite, > 0 and ≤ 600 s.
#[test]
fn duration_positive_and_bounded() {
    let allowed = ["greater than 0", "at most 600"];
    each_bad(
        "duration",
        &[(0.0, "0"), (-1.0, "-1"), (600.5, "600.5")],
        &allowed,
        |c, v| c.duration = v,
    );
    each_bad("duration", &NON_FINITE, &[], |c, v| c.duration = v);
    let mut c = base();
    c.duration = 600.0;
    accepts(&c, "duration = 600");
}

/// dt must lie in [1e-5, 1e-2].
#[test]
fn dt_within_range() {
    let allowed = ["between 1e-5 and 0.01"];
    each_bad(
        "dt",
        &[(0.0, "0"), (-1.0, "-1"), (9e-6, "9e-6"), (0.011, "0.011")],
        &allowed,
        |c, v| c.dt = v,
    );
    each_bad("dt", &NON_FINITE, &[], |c, v| c.dt = v);
    for dt in [1e-5, 1e-2] {
        let mut c = base();
        c.duration = 1.0;
        c.dt = dt;
        accepts(&c, &format!("dt = {dt}"));
    }
}

/// duration/dt must give between 1 and 3 000 000 steps.
#[test]
fn step_count_bounded() {
    let mut c = base();
    c.duration = 1e-4; // 0.1 steps at dt = 1e-3
    rejects(
        &c,
        "duration",
        "0.0001",
        &["0 steps", "between 1 and 3000000"],
    );
    let mut c = base();
    c.duration = 600.0;
    c.dt = 1e-5;
    rejects(&c, "duration", "600", &["60000000 steps", "3000000"]);
    c.duration = 30.0; // exactly 3e6 steps
    c.record_every = 100;
    accepts(&c, "3e6 steps");
}

/// record_every must be at least 1.
#[test]
fn record_every_at_least_one() {
    let mut c = base();
    c.record_every = 0;
    rejects(&c, "record_every", "0", &["at least 1"]);
}

/// The trace may hold at most 60 000 rows.
#[test]
fn trace_rows_bounded() {
    let mut c = base();
    c.duration = 600.0;
    c.record_every = 1;
    rejects(
        &c,
        "record_every",
        "1",
        &["600000 trace rows", "at most 60000", "record_every ≥ 10"],
    );
    c.record_every = 10;
    accepts(&c, "600 s at record_every = 10");
}

/// params m, l, ix, iy, iz, b, d must be > 0 and below their caps.
#[test]
fn params_positive() {
    type Set = fn(&mut SimConfig, f64);
    let fields: [(&str, f64, Set); 7] = [
        ("m", 1e3, |c, v| c.params.m = v),
        ("l", 1e2, |c, v| c.params.l = v),
        ("ix", 1e3, |c, v| c.params.ix = v),
        ("iy", 1e3, |c, v| c.params.iy = v),
        ("iz", 1e3, |c, v| c.params.iz = v),
        ("b", 1e3, |c, v| c.params.b = v),
        ("d", 1e3, |c, v| c.params.d = v),
    ];
    for (name, hi, set) in fields {
        let path = format!("params.{name}");
        let above = hi * 2.0;
        let allowed = ["greater than 0".to_string(), format!("at most {hi}")];
        let allowed: Vec<&str> = allowed.iter().map(String::as_str).collect();
        each_bad(
            &path,
            &[(0.0, "0"), (-0.5, "-0.5"), (above, &format!("{above}"))],
            &allowed,
            set,
        );
        each_bad(&path, &NON_FINITE[..1], &[], set);
    }
}

/// params.g must lie in [0, 1000] (zero gravity is allowed).
#[test]
fn gravity_within_range() {
    each_bad(
        "params.g",
        &[(-9.81, "-9.81"), (1001.0, "1001"), (f64::NAN, "NaN")],
        &["between 0 and 1000"],
        |c, v| c.params.g = v,
    );
    let mut c = base();
    c.params.g = 0.0;
    accepts(&c, "g = 0");
}

/// Every limit's min and max must be finite and within ±1e6.
#[test]
fn limit_bounds_within_range() {
    for input in ["u1", "u2", "u3", "u4", "uxy"] {
        for end in ["min", "max"] {
            let path = format!("limits.{input}.{end}");
            let set = |c: &mut SimConfig, v: f64| {
                let l = &mut c.limits;
                let r = match input {
                    "u1" => &mut l.u1,
                    "u2" => &mut l.u2,
                    "u3" => &mut l.u3,
                    "u4" => &mut l.u4,
                    _ => &mut l.uxy,
                };
                // Keep min < max so that only the magnitude rule can fire.
                if end == "min" {
                    r.min = -v;
                } else {
                    r.max = v;
                }
            };
            let mut c = base();
            set(&mut c, 2e6);
            let text = if end == "min" { "-2000000" } else { "2000000" };
            rejects(&c, &path, text, &["between -1000000 and 1000000"]);
            let mut c = base();
            set(&mut c, f64::NAN);
            rejects(&c, &path, "NaN", &["must be a finite number"]);
        }
    }
}

/// Every limit's min must be below its max.
#[test]
fn limit_min_below_max() {
    let mut c = base();
    c.limits.u1.min = 107.0;
    rejects(&c, "limits.u1.min", "107", &["below limits.u1.max = 107"]);
    let mut c = base();
    c.limits.uxy.min = 2.0;
    rejects(&c, "limits.uxy.min", "2", &["below limits.uxy.max = 1.32"]);
    let mut c = base();
    c.limits.u4.max = -2.0;
    rejects(&c, "limits.u4.min", "-1.28", &["below limits.u4.max = -2"]);
}

/// limits.tilt_command_deg must lie strictly between 0 and 90.
#[test]
fn tilt_command_strictly_inside_quarter_turn() {
    for (v, text) in [(0.0, "0"), (90.0, "90"), (-10.0, "-10"), (f64::NAN, "NaN")] {
        let mut c = base();
        c.limits.tilt_command_deg = v;
        rejects(
            &c,
            "limits.tilt_command_deg",
            text,
            &["greater than 0 and less than 90"],
        );
    }
}

/// divergence.max_tilt_deg must lie strictly between 0 and 90.
#[test]
fn divergence_tilt_strictly_inside_quarter_turn() {
    for (v, text) in [(0.0, "0"), (90.0, "90"), (f64::NAN, "NaN")] {
        let mut c = base();
        c.divergence.max_tilt_deg = v;
        rejects(
            &c,
            "divergence.max_tilt_deg",
            text,
            &["greater than 0 and less than 90"],
        );
    }
}

/// divergence.max_position must be > 0 and ≤ 1e9.
#[test]
fn divergence_position_positive() {
    each_bad(
        "divergence.max_position",
        &[(0.0, "0"), (2e9, "2000000000")],
        &["greater than 0 and at most 1000000000"],
        |c, v| c.divergence.max_position = v,
    );
}

/// Every initial state component must be finite and within ±1e4.
#[test]
fn initial_state_within_range() {
    for (i, name) in State::names().iter().enumerate() {
        let path = format!("initial_state.{name}");
        for (v, text, allowed) in [
            (2e4, "20000", "between -10000 and 10000"),
            (f64::NAN, "NaN", "must be a finite number"),
        ] {
            let mut c = base();
            let mut a = c.initial_state.to_array();
            a[i] = v;
            c.initial_state = State::from_array(&a);
            rejects(&c, &path, text, &[allowed]);
        }
    }
}

/// Initial roll and pitch must lie inside the divergence tilt bound.
#[test]
fn initial_tilt_inside_divergence_bound() {
    let mut c = base();
    c.initial_state.phi = 1.5; // 85.9° > 85°
    rejects(
        &c,
        "initial_state.phi",
        "1.5",
        &["must be within ±1.48", "max_tilt_deg = 85"],
    );
    let mut c = base();
    c.divergence.max_tilt_deg = 10.0;
    c.initial_state.theta = -0.2; // 11.5°
    rejects(&c, "initial_state.theta", "-0.2", &["max_tilt_deg = 10"]);
    c.initial_state.theta = -0.17; // 9.7°
    accepts(&c, "theta(0) inside the bound");
}

/// Every reference signal field must be finite and within its range.
#[test]
fn reference_signals_within_range() {
    for axis in ["x", "y", "z", "psi"] {
        for (field, hi) in [
            ("offset", 1e4),
            ("rate", 1e3),
            ("amp", 1e4),
            ("omega", 1e3),
            ("phase", 1e4),
        ] {
            let path = format!("reference.{axis}.{field}");
            for (v, allowed) in [
                (hi * 1.5, format!("between -{hi} and {hi}")),
                (-hi * 1.5, format!("between -{hi} and {hi}")),
                (f64::INFINITY, "must be a finite number".to_string()),
            ] {
                let mut c = base();
                let r = &mut c.reference;
                let s = match axis {
                    "x" => &mut r.x,
                    "y" => &mut r.y,
                    "z" => &mut r.z,
                    _ => &mut r.psi,
                };
                *match field {
                    "offset" => &mut s.offset,
                    "rate" => &mut s.rate,
                    "amp" => &mut s.amp,
                    "omega" => &mut s.omega,
                    _ => &mut s.phase,
                } = v;
                rejects(&c, &path, &format!("{v}"), &[&allowed]);
            }
        }
    }
}

/// disturbance.scale and disturbance.omega must lie within ±1e3.
#[test]
fn disturbance_scale_and_omega_within_range() {
    each_bad(
        "disturbance.scale",
        &[(1001.0, "1001"), (-1001.0, "-1001")],
        &["between -1000 and 1000"],
        |c, v| c.disturbance.scale = v,
    );
    each_bad(
        "disturbance.omega",
        &[(2e3, "2000"), (f64::NAN, "NaN")],
        &["between -1000 and 1000"],
        |c, v| c.disturbance.omega = v,
    );
    // Checked even when the disturbance is off.
    let mut c = scenarios::config("A", "pd").unwrap();
    assert!(!c.disturbance.enabled);
    c.disturbance.scale = 1e4;
    rejects(
        &c,
        "disturbance.scale",
        "10000",
        &["between -1000 and 1000"],
    );
}

/// Every disturbance bias and amplitude must lie within ±1e4.
#[test]
fn disturbance_bias_and_amplitude_within_range() {
    for (i, axis) in AXES.iter().enumerate() {
        for group in ["bias", "amplitude"] {
            let path = format!("disturbance.{group}.{axis}");
            for (v, text, allowed) in [
                (1e5, "100000", "between -10000 and 10000"),
                (f64::NAN, "NaN", "must be a finite number"),
            ] {
                let mut c = base();
                let d = &mut c.disturbance;
                let p = if group == "bias" {
                    &mut d.bias
                } else {
                    &mut d.amplitude
                };
                *nth(p, i) = v;
                rejects(&c, &path, text, &[allowed]);
            }
        }
    }
}

/// cascade.dirty_tau must be > 0 and ≤ 10 s.
#[test]
fn dirty_tau_positive() {
    each_bad(
        "cascade.dirty_tau",
        &[(0.0, "0"), (-0.02, "-0.02"), (11.0, "11")],
        &["greater than 0 and at most 10"],
        |c, v| c.cascade.dirty_tau = v,
    );
}

/// cascade.dirty_tau must be at least dt.
#[test]
fn dirty_tau_at_least_dt() {
    let mut c = base();
    c.cascade.dirty_tau = 5e-4;
    rejects(&c, "cascade.dirty_tau", "0.0005", &["at least dt = 0.001"]);
    c.dt = 5e-4;
    accepts(&c, "dirty_tau = dt");
}

/// controller.proposed.epsilon must be > 0 and ≤ 1.
#[test]
fn epsilon_positive() {
    each_bad(
        "controller.proposed.epsilon",
        &[(0.0, "0"), (1.5, "1.5"), (f64::NAN, "NaN")],
        &["greater than 0 and at most 1"],
        |c, v| c.controller.proposed.epsilon = v,
    );
}

/// controller.proposed.rbf_centres must hold 1 to 15 centres.
#[test]
fn rbf_centre_count_bounded() {
    for n in [0, 16, 40] {
        let mut c = base();
        c.controller.proposed.rbf_centres = (0..n).map(f64::from).collect();
        rejects(
            &c,
            "controller.proposed.rbf_centres",
            &format!("a list of {n}"),
            &["1 to 15 centres"],
        );
    }
    for n in [1, 15] {
        let mut c = base();
        c.controller.proposed.rbf_centres = (0..n).map(f64::from).collect();
        accepts(&c, &format!("{n} centres"));
    }
}

/// Every RBF centre must be finite and within ±1e3.
#[test]
fn rbf_centres_within_range() {
    let mut c = base();
    c.controller.proposed.rbf_centres = vec![0.0, 1.0, 2000.0];
    rejects(
        &c,
        "controller.proposed.rbf_centres.2",
        "2000",
        &["between -1000 and 1000"],
    );
    c.controller.proposed.rbf_centres = vec![f64::NAN];
    rejects(
        &c,
        "controller.proposed.rbf_centres.0",
        "NaN",
        &["finite number"],
    );
}

/// controller.proposed.rbf_width must lie in [1e-3, 1e3] (a tinier width makes
/// 1/(2w²) overflow and the basis NaN).
#[test]
fn rbf_width_within_range() {
    each_bad(
        "controller.proposed.rbf_width",
        &[(0.0, "0"), (-2.0, "-2"), (1e4, "10000"), (1e-300, "1e-300")],
        &["between 0.001 and 1000"],
        |c, v| c.controller.proposed.rbf_width = v,
    );
}

/// Sets `field` of the proposed gains of loop `axis`.
fn set_dsc(c: &mut SimConfig, axis: usize, field: &str, v: f64) {
    let g = nth(&mut c.controller.proposed.gains, axis);
    *match field {
        "k1" => &mut g.k1,
        "k2" => &mut g.k2,
        "tau" => &mut g.tau,
        "k" => &mut g.k,
        "eta" => &mut g.eta,
        _ => &mut g.gamma,
    } = v;
}

fn dsc_bad(field: &str, bad: &[(f64, &str)], allowed: &[&str]) {
    for (i, axis) in AXES.iter().enumerate() {
        let path = format!("controller.proposed.gains.{axis}.{field}");
        each_bad(&path, bad, allowed, |c, v| set_dsc(c, i, field, v));
    }
}

/// Proposed gains k1 and k2 must be > 0 and ≤ 1e4 on every loop.
#[test]
fn dsc_surface_gains_positive() {
    for f in ["k1", "k2"] {
        dsc_bad(
            f,
            &[
                (0.0, "0"),
                (-1.2, "-1.2"),
                (2e4, "20000"),
                (f64::NAN, "NaN"),
            ],
            &["greater than 0 and at most 10000"],
        );
    }
}

/// Proposed filter constant τ must be > 0 and ≤ 10 s on every loop.
#[test]
fn dsc_tau_positive() {
    dsc_bad(
        "tau",
        &[(0.0, "0"), (-0.02, "-0.02"), (20.0, "20")],
        &["greater than 0 and at most 10"],
    );
}

/// Proposed filter constant τ must be at least dt.
#[test]
fn dsc_tau_at_least_dt() {
    dsc_bad(
        "tau",
        &[(5e-4, "0.0005")],
        &["at least dt = 0.001", "Eq. 16"],
    );
    let mut c = base();
    set_dsc(&mut c, 2, "tau", 1e-3);
    accepts(&c, "tau = dt");
}

/// Proposed auxiliary gain k must lie in [0, 1e4].
#[test]
fn dsc_k_within_range() {
    let mut c = base();
    c.dt = 1e-5; // so that k·dt ≤ 1 cannot fire first
    c.duration = 1.0;
    for (v, text) in [(-1.0, "-1"), (2e4, "20000")] {
        let mut c = c.clone();
        set_dsc(&mut c, 4, "k", v);
        rejects(
            &c,
            "controller.proposed.gains.theta.k",
            text,
            &["between 0 and 10000"],
        );
    }
    set_dsc(&mut c, 4, "k", 0.0);
    accepts(&c, "k = 0");
}

/// Proposed auxiliary gain k must satisfy k·dt ≤ 1.
#[test]
fn dsc_k_dt_at_most_one() {
    dsc_bad(
        "k",
        &[(1001.0, "1001")],
        &["k·dt ≤ 1", "k ≤ 1000 at dt = 0.001"],
    );
    let mut c = base();
    set_dsc(&mut c, 0, "k", 1000.0);
    accepts(&c, "k·dt = 1");
}

/// Proposed leakage η must lie in [0, 1e3].
#[test]
fn dsc_eta_within_range() {
    dsc_bad(
        "eta",
        &[(-0.1, "-0.1"), (2e3, "2000"), (f64::INFINITY, "inf")],
        &["between 0 and 1000"],
    );
}

/// Proposed adaptation gain γ must lie in [0, 1e4].
#[test]
fn dsc_gamma_within_range() {
    dsc_bad(
        "gamma",
        &[(-1.0, "-1"), (2e4, "20000"), (f64::NAN, "NaN")],
        &["between 0 and 10000"],
    );
}

/// Proposed γ·η·dt must stay below 1 (the Euler step of Eq. 24 is stable).
#[test]
fn dsc_gamma_eta_dt_below_one() {
    let mut c = base();
    set_dsc(&mut c, 5, "eta", 100.0);
    set_dsc(&mut c, 5, "gamma", 10.0); // 100·10·1e-3 = 1
    rejects(
        &c,
        "controller.proposed.gains.psi.gamma",
        "10",
        &["gamma·eta·dt < 1", "eta = 100", "dt = 0.001"],
    );
    set_dsc(&mut c, 5, "gamma", 9.99);
    accepts(&c, "gamma·eta·dt = 0.999");
}

/// PD gains kp ∈ [0, 1e5] and kd ∈ [0, 1e4], checked whatever controller runs.
#[test]
fn pd_gains_within_range() {
    for (i, axis) in AXES.iter().enumerate() {
        for (field, hi) in [("kp", "100000"), ("kd", "10000")] {
            let path = format!("controller.pd.gains.{axis}.{field}");
            for (v, text) in [(-1.0, "-1"), (1e6, "1000000")] {
                let mut c = scenarios::config("A", "proposed").unwrap();
                let g = nth(&mut c.controller.pd.gains, i);
                *if field == "kp" { &mut g.kp } else { &mut g.kd } = v;
                rejects(&c, &path, text, &[&format!("between 0 and {hi}")]);
            }
        }
    }
}

/// LQR weights: q_pos and r > 0 and ≤ 1e8, q_vel ∈ [0, 1e8].
#[test]
fn lqr_weights_within_range() {
    for (i, axis) in AXES.iter().enumerate() {
        for (field, bad, allowed) in [
            ("q_pos", 0.0, "greater than 0 and at most 100000000"),
            ("q_vel", -1.0, "between 0 and 100000000"),
            ("r", 0.0, "greater than 0 and at most 100000000"),
            ("r", 1e9, "greater than 0 and at most 100000000"),
        ] {
            let mut c = scenarios::config("B", "lqr").unwrap();
            let w = nth(&mut c.controller.lqr.weights, i);
            *match field {
                "q_pos" => &mut w.q_pos,
                "q_vel" => &mut w.q_vel,
                _ => &mut w.r,
            } = bad;
            let path = format!("controller.lqr.weights.{axis}.{field}");
            rejects(&c, &path, &format!("{bad}"), &[allowed]);
        }
    }
}

/// LQR weights for which the Riccati solver fails are rejected on the loop's path.
#[test]
fn lqr_riccati_failure_rejected() {
    let mut c = scenarios::config("B", "lqr").unwrap();
    c.controller.lqr.weights.y.q_pos = 1e-300;
    c.controller.lqr.weights.y.q_vel = 0.0;
    c.controller.lqr.weights.y.r = 1e8;
    let err = simulate(&c).unwrap_err();
    assert_eq!(err.path(), "controller.lqr.weights.y");
    let ConfigError::Invalid { value, allowed, .. } = &err else {
        panic!("expected Invalid, got {err:?}");
    };
    assert!(value.contains("1e-300"), "value '{value}'");
    assert!(!allowed.is_empty());
}

/// Backstepping gains k1, k2 must be > 0 and ≤ 1e4.
#[test]
fn backstepping_gains_positive() {
    for (i, axis) in AXES.iter().enumerate() {
        for field in ["k1", "k2"] {
            for (v, text) in [(0.0, "0"), (-3.0, "-3"), (1e5, "100000")] {
                let mut c = scenarios::config("B", "backstepping").unwrap();
                let g = nth(&mut c.controller.backstepping.gains, i);
                *if field == "k1" { &mut g.k1 } else { &mut g.k2 } = v;
                let path = format!("controller.backstepping.gains.{axis}.{field}");
                rejects(&c, &path, text, &["greater than 0 and at most 10000"]);
            }
        }
    }
}

/// Every catalogued config passes validation.
#[test]
fn catalogue_is_valid() {
    for (s, c) in scenarios::runs() {
        accepts(&scenarios::config(s, c).unwrap(), &format!("{s}/{c}"));
    }
}

/// Unknown scenario and controller ids are reported with the catalogue's names.
#[test]
fn unknown_catalogue_names() {
    let e = scenarios::config("Q", "pd").unwrap_err();
    assert_eq!(e.path(), "scenario");
    assert!(e.to_string().contains("'Q'") && e.to_string().contains("A, B, C"));
    let e = scenarios::config("b", "foo").unwrap_err();
    assert_eq!(e.path(), "controller");
    assert!(e.to_string().contains("'foo'") && e.to_string().contains("backstepping"));
}

// ---- parsing: SimConfig::from_json_over -------------------------------------

fn parse_err(text: &str) -> (String, String) {
    let err = SimConfig::from_json_over(&base(), text).expect_err(text);
    let text_form = err.to_string();
    let ConfigError::Parse { path, message } = err else {
        panic!("{text}: expected a parse error, got {err:?}");
    };
    assert_eq!(text_form, format!("{path}: {message}"));
    (path, message)
}

/// A partial overlay changes only the fields it names; `{}` changes nothing.
#[test]
fn overlay_merges_partially() {
    let b = scenarios::config("C", "pd").unwrap();
    assert_eq!(SimConfig::from_json_over(&b, "{}").unwrap(), b);
    let c = SimConfig::from_json_over(
        &b,
        r#"{"dt": 0.002, "limits": {"u1": {"max": 50}}, "controller": {"pd": {"gains": {"z": {"kp": 3}}}}}"#,
    )
    .unwrap();
    let mut expect = b.clone();
    expect.dt = 0.002;
    expect.limits.u1.max = 50.0;
    expect.controller.pd.gains.z.kp = 3.0;
    assert_eq!(c, expect);
    // The full value round-trips.
    let full = serde_json::to_string(&b.to_value()).unwrap();
    assert_eq!(SimConfig::from_json_over(&base(), &full).unwrap(), b);
}

/// An unknown field is an error naming its full path.
#[test]
fn parse_unknown_field() {
    let (p, m) = parse_err(r#"{"durashun": 3}"#);
    assert_eq!(p, "durashun");
    assert!(m.contains("unknown field") && m.contains("duration"), "{m}");
    let (p, m) = parse_err(r#"{"controller": {"pd": {"gains": {"x": {"kq": 1}}}}}"#);
    assert_eq!(p, "controller.pd.gains.x.kq");
    assert!(m.contains("`kp`"), "{m}");
}

/// A value of the wrong type is an error naming its path.
#[test]
fn parse_wrong_type() {
    let (p, m) = parse_err(r#"{"dt": "fast"}"#);
    assert_eq!(p, "dt");
    assert!(m.contains("invalid type") && m.contains("fast"), "{m}");
    let (p, _) = parse_err(r#"{"limits": {"u1": 5}}"#);
    assert_eq!(p, "limits.u1");
    let (p, m) = parse_err(r#"{"record_every": -1}"#);
    assert_eq!(p, "record_every");
    assert!(m.contains("-1"), "{m}");
    let (p, m) = parse_err(r#"{"controller": {"kind": "mpc"}}"#);
    assert_eq!(p, "controller.kind");
    assert!(
        m.contains("mpc") && m.contains("backstepping") && m.contains("pid"),
        "{m}"
    );
}

/// null where a number belongs (what JSON.stringify makes of NaN) is an error explaining that.
#[test]
fn parse_null_number() {
    let (p, m) = parse_err(r#"{"controller": {"proposed": {"gains": {"z": {"k1": null}}}}}"#);
    assert_eq!(p, "controller.proposed.gains.z.k1");
    assert!(m.contains("null, NaN and Infinity"), "{m}");
}

/// Text that is not JSON (including a bare NaN) is a root error.
#[test]
fn parse_bad_json() {
    for t in [
        r#"{"dt": 1e-3,"#,
        r#"{"dt": NaN}"#,
        "",
        "{dt: 1}",
        r#"{"x": 1e400}"#,
    ] {
        let (p, m) = parse_err(t);
        assert_eq!(p, "(root)", "{t}");
        assert!(m.starts_with("not valid JSON"), "{t}: {m}");
    }
}

/// A JSON document that is not an object is a root error naming what it is.
#[test]
fn parse_not_an_object() {
    for (t, what) in [
        ("[1, 2]", "an array"),
        ("3", "a number"),
        ("null", "null"),
        (r#""B""#, "a string"),
        ("true", "a boolean"),
    ] {
        let (p, m) = parse_err(t);
        assert_eq!(p, "(root)");
        assert_eq!(m, format!("expected a JSON object, got {what}"));
    }
}

// ---- SimConfig::with_set ---------------------------------------------------

fn set_err(path: &str, value: &str) -> (String, String) {
    match base().with_set(path, value) {
        Err(ConfigError::Parse { path, message }) => (path, message),
        other => panic!("--set {path}={value}: expected a parse error, got {other:?}"),
    }
}

/// with_set changes exactly the named field; a non-JSON value is read as a
/// string; an object merges into the field's current value.
#[test]
fn set_known_paths() {
    let b = base();
    let c = b.with_set("controller.pd.gains.z.kp", "3").unwrap();
    let mut expect = b.clone();
    expect.controller.pd.gains.z.kp = 3.0;
    assert_eq!(c, expect);
    let c = b.with_set("controller.kind", "lqr").unwrap();
    assert_eq!(c.controller.kind, rotorlab::sim::ControllerKind::Lqr);
    let c = b
        .with_set("controller.proposed.rbf_centres.4", "2.5")
        .unwrap();
    assert_eq!(
        c.controller.proposed.rbf_centres,
        [-2.0, -1.0, 0.0, 1.0, 2.5]
    );
    let c = b.with_set("reference.z", r#"{"offset": 1}"#).unwrap();
    assert_eq!(c.reference.z.offset, 1.0);
    assert_eq!(
        c.reference.z.rate, b.reference.z.rate,
        "an object merges into the field"
    );
    let mut expect = b.clone();
    expect.reference.z.offset = 1.0;
    assert_eq!(c, expect);
    let e = b.with_set("reference.z", r#"{"offst": 1}"#).unwrap_err();
    assert_eq!(e.path(), "reference.z.offst");
}

/// with_set parses but does not validate: a bad value is caught by simulate.
#[test]
fn set_then_validate() {
    let c = base().with_set("dt", "-1").unwrap();
    assert_eq!(c.dt, -1.0);
    rejects(&c, "dt", "-1", &["between 1e-5 and 0.01"]);
    let c = base()
        .with_set("controller.proposed.rbf_centres", "[]")
        .unwrap();
    rejects(
        &c,
        "controller.proposed.rbf_centres",
        "a list of 0",
        &["1 to 15"],
    );
}

/// An unknown path is an error naming the first unknown segment and the known fields there.
#[test]
fn set_unknown_path() {
    let (p, m) = set_err("nope", "1");
    assert_eq!(p, "nope");
    assert!(m.contains("no such field") && m.contains("duration"), "{m}");
    let (p, m) = set_err("controller.pd.gains.w.kp", "1");
    assert_eq!(p, "controller.pd.gains.w");
    assert!(m.contains("phi") && m.contains("theta"), "{m}");
    let (p, m) = set_err("dt.x", "1");
    assert_eq!(p, "dt.x");
    assert!(m.contains("not an object"), "{m}");
}

/// An array index out of range or not a number is an error naming it.
#[test]
fn set_bad_index() {
    for idx in ["5", "99", "x", "-1"] {
        let path = format!("controller.proposed.rbf_centres.{idx}");
        let (p, m) = set_err(&path, "1");
        assert_eq!(p, path);
        assert_eq!(m, "index out of range 0..5");
    }
}

/// A value of the wrong type is an error naming the path.
#[test]
fn set_wrong_type() {
    let (p, m) = set_err("dt", "fast");
    assert_eq!(p, "dt");
    assert!(m.contains("fast"), "{m}");
    let (p, m) = set_err("controller.kind", "mpc");
    assert_eq!(p, "controller.kind");
    assert!(m.contains("mpc"), "{m}");
    let (p, m) = set_err("duration", "null");
    assert_eq!(p, "duration");
    assert!(m.contains("null, NaN and Infinity"), "{m}");
}

/// The config of `overlay` (JSON) over the base, or the parse error.
fn over(overlay: &str) -> Result<SimConfig, ConfigError> {
    SimConfig::from_json_over(&base(), overlay)
}

/// Extra disturbance terms: every field in range, at least one axis, known
/// axis names and kinds (parse errors name the term's path).
#[test]
fn disturbance_terms_checked() {
    let term = |json: &str| over(&format!(r#"{{"disturbance": {{"terms": [{json}]}}}}"#));
    let gust = |f: &str| {
        term(&format!(
            r#"{{"kind": "gust", "axes": ["x"], "t0": 1, "length": 2, "peak": 1{f}}}"#
        ))
    };
    accepts(&gust("").unwrap(), "a gust");
    rejects(
        &term(r#"{"kind": "gust", "axes": [], "t0": 1, "length": 2, "peak": 1}"#).unwrap(),
        "disturbance.terms.0.axes",
        "[]",
        &["at least one axis"],
    );
    rejects(
        &term(r#"{"kind": "gust", "axes": "all", "t0": 1, "length": 0, "peak": 1}"#).unwrap(),
        "disturbance.terms.0.length",
        "0",
        &["greater than 0"],
    );
    rejects(
        &term(r#"{"kind": "noise", "axes": "all", "sigma": 1, "corr_time": -1}"#).unwrap(),
        "disturbance.terms.0.corr_time",
        "-1",
        &["greater than 0"],
    );
    rejects(
        &term(r#"{"kind": "noise", "axes": "all", "sigma": -0.1, "corr_time": 1}"#).unwrap(),
        "disturbance.terms.0.sigma",
        "-0.1",
        &["between 0 and"],
    );
    rejects(
        &term(r#"{"kind": "pulse", "axes": ["z"], "t0": 1, "width": 1, "value": 20000}"#).unwrap(),
        "disturbance.terms.0.value",
        "20000",
        &["between"],
    );
    let e =
        term(r#"{"kind": "gust", "axes": ["w"], "t0": 1, "length": 2, "peak": 1}"#).unwrap_err();
    assert_eq!(e.path(), "disturbance.terms.0.axes", "{e}");
    assert!(e.to_string().contains("unknown axis `w`"), "{e}");
    let e = term(r#"{"kind": "gust", "axes": ["x", "x"], "t0": 1, "length": 2, "peak": 1}"#)
        .unwrap_err();
    assert!(e.to_string().contains("listed twice"), "{e}");
    let e = term(r#"{"kind": "breeze", "axes": ["x"]}"#).unwrap_err();
    assert!(e.to_string().contains("breeze"), "{e}");
    let e = gust(r#", "extra": 1"#).unwrap_err();
    assert!(e.to_string().contains("extra"), "{e}");
    // A field of another kind, or one the kind needs left out, by its own path.
    rejects(
        &gust(r#", "sigma": 0.5"#).unwrap(),
        "disturbance.terms.0.sigma",
        "0.5",
        &["not a field of a gust term", "t0, length, peak"],
    );
    rejects(
        &term(r#"{"kind": "noise", "axes": "all", "sigma": 1}"#).unwrap(),
        "disturbance.terms.0.corr_time",
        "missing",
        &["a noise term needs corr_time"],
    );
    // A sine's bias and phase may be left out.
    accepts(
        &term(r#"{"kind": "sine", "axes": ["x"], "amp": 1, "omega": 2}"#).unwrap(),
        "a bare sine",
    );
    // A term's field by --set path.
    let c = gust("")
        .unwrap()
        .with_set("disturbance.terms.0.peak", "3")
        .unwrap();
    accepts(&c, "peak set by path");
}

/// random_seed is an integer from 0 to 2⁵³ − 1 (exact in JSON and JS).
#[test]
fn random_seed_below_two_pow_53() {
    let mut c = base();
    c.random_seed = (1 << 53) - 1;
    accepts(&c, "2^53 − 1");
    c.random_seed = 1 << 53;
    rejects(&c, "random_seed", "9007199254740992", &["2^53"]);
    assert!(over(r#"{"random_seed": -1}"#).is_err());
    assert!(over(r#"{"random_seed": 1.5}"#).is_err());
}

/// Sensor noise, the true plant and the actuator lag stay within their ranges.
#[test]
fn sensor_plant_and_actuator_within_range() {
    each_bad(
        "sensor_noise.position",
        &[(-0.1, "-0.1"), (11.0, "11")],
        &["between 0 and 10"],
        |c, v| c.sensor_noise.position = v,
    );
    each_bad(
        "sensor_noise.angle",
        &[(2.0, "2")],
        &["between 0 and 1"],
        |c, v| c.sensor_noise.angle = v,
    );
    each_bad("sensor_noise.rate", &NON_FINITE, &[], |c, v| {
        c.sensor_noise.rate = v
    });
    rejects(
        &over(r#"{"plant": {"m": 0}}"#).unwrap(),
        "plant.m",
        "0",
        &["greater than 0"],
    );
    rejects(
        &over(r#"{"plant": {"iz": -1}}"#).unwrap(),
        "plant.iz",
        "-1",
        &["greater than 0"],
    );
    accepts(
        &over(r#"{"plant": {"m": 0.78}}"#).unwrap(),
        "a heavier plant",
    );
    assert!(over(r#"{"plant": {"mass": 1}}"#).is_err());
    each_bad(
        "actuator.time_constant",
        &[(-0.01, "-0.01"), (11.0, "11")],
        &["between 0 and 10"],
        |c, v| c.actuator.time_constant = v,
    );
}

/// Waypoints: at least one, the first at t = 0, times strictly increasing,
/// values in range; only checked when the reference is of that kind.
#[test]
fn waypoints_ordered_from_zero() {
    let wp = |pts: &str| {
        over(&format!(
            r#"{{"reference": {{"kind": "waypoints", "points": [{pts}]}}}}"#
        ))
        .unwrap()
    };
    let p = |t: f64, x: f64| format!(r#"{{"t": {t}, "x": {x}, "y": 0, "z": 2, "psi": 0}}"#);
    accepts(&wp(&[p(0.0, 0.0), p(5.0, 1.0)].join(",")), "two points");
    rejects(
        &wp(""),
        "reference.points",
        "a list of 0",
        &["1 to 1000 points"],
    );
    rejects(
        &wp(&p(1.0, 0.0)),
        "reference.points.0.t",
        "1",
        &["first point must be at t = 0"],
    );
    rejects(
        &wp(&[p(0.0, 0.0), p(5.0, 1.0), p(5.0, 2.0)].join(",")),
        "reference.points.2.t",
        "5",
        &["after the previous point's t = 5"],
    );
    rejects(
        &wp(&[p(0.0, 0.0), p(1.0, 1e5)].join(",")),
        "reference.points.1.x",
        "100000",
        &["between"],
    );
    // Sinusoid references ignore stale points.
    accepts(
        &over(r#"{"reference": {"kind": "sinusoid", "points": [{"t": 3, "x": 0, "y": 0, "z": 0, "psi": 0}]}}"#).unwrap(),
        "points unused by a sinusoid",
    );
}
