#![cfg(not(target_arch = "wasm32"))]
//! The theory beside the flight: the Eq. 42 report gives the r
//! each condition allows, r*, the binding condition, M, ε, Q and the bound as
//! theory.md states them; the trace's theory columns are what their
//! definitions say over the other columns; the outside-reach share measures
//! what it claims; the compensating-signal scheme follows its equations step
//! by step; scenario G saturates for long; and none of it perturbs the run.

use rotorlab::axes::Axis;
use rotorlab::control::antisat::AntiSaturationScheme;
use rotorlab::control::dsc::{DscAxis, DscGains, DscOptions, FilterStart};
use rotorlab::control::rbf::RbfBasis;
use rotorlab::control::{AxisInput, AxisLaw};
use rotorlab::math::{exp, sqrt};
use rotorlab::model::Range;
use rotorlab::reference::ReferenceEval;
use rotorlab::scenarios;
use rotorlab::sim::config::SimConfig;
use rotorlab::sim::theory::Epsilon;
use rotorlab::sim::{stability, RunResult, Stability};
use rotorlab::simulate;

fn observed(mut cfg: SimConfig) -> (SimConfig, RunResult, Stability) {
    cfg.theory.record = true;
    let run = simulate(&cfg).expect("valid");
    assert!(run.diverged.is_none(), "diverged: {:?}", run.diverged);
    let st = stability(&cfg, &run).expect("proposed with theory.record");
    (cfg, run, st)
}

fn b() -> SimConfig {
    scenarios::config("B", "proposed").unwrap()
}

fn r_of(st: &Stability, a: Axis, id: &str) -> Option<f64> {
    st.loops[a]
        .conditions
        .iter()
        .find(|c| c.id == id)
        .and_then(|c| c.r_max)
}

/// Table 2 gains, ε auto: η binds on every loop, r* = 0.001 (x, y), 0.002
/// (z), 0.2 (φ, θ, ψ), time constants 500, 250 and 2.5 s (theory.md §2); M is
/// close to theory.md's measured values.
#[test]
fn paper_gains_are_bound_by_eta() {
    let (_, _, st) = observed(b());
    let want = [0.001, 0.001, 0.002, 0.2, 0.2, 0.2];
    let m_theory = [0.48, 0.30, 2.19, 28.1, 12.0, 23.1];
    for (i, a) in Axis::ALL.into_iter().enumerate() {
        let l = &st.loops[a];
        assert_eq!(l.binding, "eta", "{a}");
        assert!((l.r_star - want[i]).abs() < 1e-12, "{a}: r* = {}", l.r_star);
        assert!(l.guaranteed, "{a}");
        let tc = l.time_constant.unwrap();
        assert!((tc - 1.0 / (2.0 * want[i])).abs() < 1e-6, "{a}: {tc}");
        assert!(
            (l.m - m_theory[i]).abs() <= 0.02 * m_theory[i],
            "{a}: M = {} against theory.md's {}",
            l.m,
            m_theory[i]
        );
        // ε auto makes the τ condition tie with the others (r_τ = r_o).
        assert_eq!(r_of(&st, a, "tau"), Some(l.r_star), "{a}");
        let q = l.q_estimate.unwrap();
        assert!((l.z1_bound_estimate.unwrap() - sqrt(q / l.r_star)).abs() < 1e-9 * q);
        assert_eq!(l.conditions.iter().filter(|c| c.binds).count(), 1);
    }
    assert_eq!(st.epsilon_mode, Epsilon::Auto);
    // "auto gives ε ≈ 8 on φ" (theory.md): M²/(2(1/τ − ½ − 0.2)).
    let e = st.loops.phi.epsilon.unwrap();
    assert!((7.0..9.0).contains(&e), "ε on φ = {e}");
}

/// Lowering k1 on x below ½ + r_η makes the k1 condition bind with r* = k1 − ½.
#[test]
fn k1_binds_when_low() {
    let mut cfg = b();
    cfg.controller.proposed.gains.x.k1 = 0.5004;
    let (_, _, st) = observed(cfg);
    assert_eq!(st.loops.x.binding, "k1");
    assert!((st.loops.x.r_star - 0.0004).abs() < 1e-12);
}

/// Lowering k2 on y to 1.0003 makes the k2 condition bind with r* = k2 − 1.
#[test]
fn k2_binds_when_low() {
    let mut cfg = b();
    cfg.controller.proposed.gains.y.k2 = 1.0003;
    let (_, _, st) = observed(cfg);
    assert_eq!(st.loops.y.binding, "k2");
    assert!((st.loops.y.r_star - 0.0003).abs() < 1e-12);
}

/// Lowering k on z to 0.5007 makes the (printed) k condition bind with r* = k − ½.
#[test]
fn k_binds_when_low() {
    let mut cfg = b();
    cfg.controller.proposed.gains.z.k = 0.5007;
    let (_, _, st) = observed(cfg);
    assert_eq!(st.loops.z.binding, "k");
    assert!((st.loops.z.r_star - 0.0007).abs() < 1e-12);
    let k = st.loops.z.conditions.iter().find(|c| c.id == "k").unwrap();
    assert_eq!(k.printed, "k > r + ½");
    assert!(k.note.unwrap().contains("k > 1 + r"));
}

/// η and Γ move r* = ηγ/2 while η binds: doubling either doubles r* on x.
#[test]
fn eta_and_gamma_move_r_star() {
    for (eta, gamma) in [(0.04, 0.1), (0.02, 0.2)] {
        let mut cfg = b();
        cfg.controller.proposed.gains.x.eta = eta;
        cfg.controller.proposed.gains.x.gamma = gamma;
        let (_, _, st) = observed(cfg);
        assert_eq!(st.loops.x.binding, "eta");
        assert!((st.loops.x.r_star - 0.002).abs() < 1e-12, "{eta} {gamma}");
    }
}

/// With ε set, the τ condition binds once M²/(2ε) eats the slack: r* =
/// 1/τ − ½ − M²/(2ε) with the run's own M, for two values of τ; with r* ≤ 0
/// the report says there is no guarantee.
#[test]
fn tau_binds_with_a_small_epsilon() {
    for tau in [0.02, 0.04] {
        let mut cfg = b();
        cfg.theory.epsilon = Epsilon::Set(1e-3);
        cfg.controller.proposed.gains.x.tau = tau;
        let (_, _, st) = observed(cfg);
        let l = &st.loops.x;
        assert_eq!(l.binding, "tau");
        let want = 1.0 / tau - 0.5 - l.m * l.m / (2.0 * 1e-3);
        assert_eq!(l.r_star, want);
        assert!(l.r_star < 0.0 && !l.guaranteed && l.time_constant.is_none());
        assert!(l.z1_bound_estimate.is_none());
    }
    // ε = 1 on φ: M ≈ 28 makes M²/2 ≈ 394 > 49.5 (theory.md: a fixed ε = 1 fails on φ, θ, ψ).
    let mut cfg = b();
    cfg.theory.epsilon = Epsilon::Set(1.0);
    let (_, _, st) = observed(cfg);
    for a in [Axis::Phi, Axis::Theta, Axis::Psi] {
        assert_eq!(st.loops[a].binding, "tau", "{a}");
        assert!(!st.loops[a].guaranteed, "{a}");
    }
}

/// ε auto with 1/τ − ½ ≤ r_o: no ε helps, τ binds, r_τ has no value and the
/// theorem gives nothing.
#[test]
fn tau_binds_in_auto_when_no_epsilon_helps() {
    let mut cfg = b();
    cfg.duration = 2.0;
    cfg.controller.proposed.gains.x.tau = 1.0 / 0.5005; // 1/τ − ½ = 0.0005 < r_η = 0.001
    let (_, _, st) = observed(cfg);
    let l = &st.loops.x;
    assert_eq!(l.binding, "tau");
    assert_eq!(r_of(&st, Axis::X, "tau"), None);
    assert!(l.epsilon.is_none() && !l.guaranteed);
}

/// M is the maximum over the trace (every step recorded) of
/// |k1 (x2 − ẋd) − ẍd|, recomputed from the trace columns: the analytic
/// reference for x, y, z, ψ, the recorded φd', θd' and their backward
/// difference for φ, θ.
#[test]
fn m_is_the_maximum_of_its_expression_over_the_trace() {
    let mut cfg = b();
    cfg.duration = 3.0;
    cfg.record_every = 1;
    let (cfg, run, st) = observed(cfg);
    let refs = ReferenceEval::new(&cfg.reference);
    let t = run.trace.column("t").unwrap();
    let dt = cfg.dt;
    for a in Axis::ALL {
        let k1 = cfg.controller.proposed.gains[a].k1;
        let x2 = run.trace.column(&format!("{}_dot", a.id())).unwrap();
        let mut m: f64 = 0.0;
        let mut prev_d = 0.0;
        for (k, &tk) in t.iter().enumerate() {
            let r = refs.at(tk);
            let (d, dd) = match a {
                Axis::X => (r.x.dr, r.x.ddr),
                Axis::Y => (r.y.dr, r.y.ddr),
                Axis::Z => (r.z.dr, r.z.ddr),
                Axis::Psi => (r.psi.dr, r.psi.ddr),
                Axis::Phi | Axis::Theta => {
                    let d = run.trace.column(&format!("{}_ref_dot", a.id())).unwrap()[k];
                    let dd = if k >= 2 { (d - prev_d) / dt } else { 0.0 };
                    prev_d = d;
                    (d, dd)
                }
            };
            m = m.max((k1 * (x2[k] - d) - dd).abs());
        }
        assert_eq!(m, st.loops[a].m, "{a}");
    }
}

/// V_obs = ½(z1² + z2² + y² + λ²) from the trace's columns (z1 = x − x_ref,
/// z2_*, filter_err_*, lam_*) equals the stored v_obs_* column; V3 is 0 at T
/// and ≥ 0; the envelope starts at V(0) = v_obs + v3 and decays towards Q/(2r*).
#[test]
fn v_obs_is_its_definition_over_the_columns() {
    let mut cfg = b();
    cfg.duration = 5.0;
    let (_, run, st) = observed(cfg);
    let col = |n: String| run.trace.column(&n).unwrap().to_vec();
    for a in Axis::ALL {
        let id = a.id();
        let (x, xr) = (col(id.to_string()), col(format!("{id}_ref")));
        let (z2, y, lam) = (
            col(format!("z2_{id}")),
            col(format!("filter_err_{id}")),
            col(format!("lam_{id}")),
        );
        let (v, v3, bound) = (
            col(format!("v_obs_{id}")),
            col(format!("v3_{id}")),
            col(format!("v_bound_{id}")),
        );
        for k in 0..v.len() {
            let z1 = x[k] - xr[k];
            let want =
                0.5 * (z1 * z1 + z2[k] * z2[k]) + 0.5 * (y[k] * y[k]) + 0.5 * (lam[k] * lam[k]);
            assert_eq!(v[k], want, "{a} row {k}");
            assert!(v3[k] >= 0.0);
        }
        let l = &st.loops[a];
        assert_eq!(l.v0_estimate, Some(v[0] + v3[0]));
        assert!((bound[0] - (v[0] + v3[0])).abs() <= 1e-12 * bound[0].abs().max(1.0));
        let floor = l.q_estimate.unwrap() / (2.0 * l.r_star);
        assert!((bound[bound.len() - 1] - floor).abs() <= (bound[0] - floor).abs());
    }
}

/// The outside-reach share is 0 for scenario B on the default grid, and
/// nearly 1 when the grid is moved far from the errors (centres 100 … 104).
#[test]
fn outside_reach_share() {
    let (_, run, st) = observed(b());
    let share = run.metrics.outside_reach.expect("recorded");
    for a in Axis::ALL {
        assert_eq!(share[a], 0.0, "{a}");
        assert_eq!(st.loops[a].outside_reach, 0.0);
    }
    let mut far = b();
    far.duration = 5.0;
    far.controller.proposed.rbf_centres = vec![100.0, 101.0, 102.0, 103.0, 104.0];
    let (_, run, _) = observed(far);
    for (a, s) in run.metrics.outside_reach.unwrap().iter() {
        assert!(*s > 0.99, "{a}: {s}");
    }
    // Off by default: no share, no theory columns, no observations.
    let plain = simulate(&b()).unwrap();
    assert!(plain.metrics.outside_reach.is_none() && plain.theory.is_none());
    assert!(plain.trace.column("v_obs_x").is_none());
}

/// Recording for the theory changes nothing of the run: every column the
/// default trace has is bit-identical with and without theory.record and
/// weight snapshots, and so are the metrics but the new share.
#[test]
fn observing_does_not_perturb_the_run() {
    let plain = simulate(&b()).unwrap();
    let mut cfg = b();
    cfg.theory.record = true;
    cfg.theory.weights_every = 500;
    let seen = simulate(&cfg).unwrap();
    for (name, c) in plain.trace.names().iter().zip(plain.trace.columns()) {
        let o = seen.trace.column(name).unwrap();
        assert!(
            c.iter().zip(o).all(|(a, b)| a.to_bits() == b.to_bits()),
            "{name}"
        );
    }
    let mut m = seen.metrics.clone();
    m.outside_reach = None;
    assert_eq!(m, plain.metrics);
    assert_eq!(plain.final_state, seen.final_state);
}

/// Weight snapshots: one every `weights_every` steps from t = 0 (zeros), N
/// weights per loop each; at a trace row's time their norm is that row's
/// theta_norm_*; the Δ̂ map at a centre is θ̂ᵀξ there.
#[test]
fn weight_snapshots() {
    let mut cfg = b();
    cfg.duration = 5.0;
    cfg.theory.weights_every = 250;
    let run = simulate(&cfg).unwrap();
    let w = run.weights.as_ref().expect("asked for");
    assert_eq!(w.neurons, 25);
    assert_eq!(
        w.len(),
        5000 / 250 + 1,
        "0, 250, …, 5000 (the last is θ̂(T))"
    );
    assert_eq!(w.t[1], 0.25);
    assert!(w.at(Axis::Z, 0).unwrap().iter().all(|v| *v == 0.0));
    let norms = run.trace.column("theta_norm_z").unwrap();
    for s in 0..w.len() - 1 {
        let row = (w.t[s] / 0.01).round() as usize;
        let theta = w.at(Axis::Z, s).unwrap();
        let n = sqrt(theta.iter().map(|v| v * v).sum::<f64>());
        assert!(
            (n - norms[row]).abs() <= 1e-12 * norms[row].max(1e-300),
            "{s}"
        );
    }
    assert_eq!(w.index_at(0.3), 1);
    let s = 10;
    let g = |v: f64| rotorlab::sim::theory::GridAxis { lo: v, hi: v, n: 1 };
    let map = w.map(Axis::Z, s, g(1.0), g(-2.0)).unwrap();
    let theta = w.at(Axis::Z, s).unwrap();
    let want: f64 = w
        .centres
        .iter()
        .zip(theta)
        .map(|(d, t)| t * exp(-((1.0 - d[0]).powi(2) + (-2.0 - d[1]).powi(2)) / 8.0))
        .sum();
    assert!((map[0] - want).abs() <= 1e-12 * want.abs());
    assert!(w.map(Axis::Z, w.len(), g(0.0), g(0.0)).is_err());
}

/// The compensating-signal scheme, two steps by hand on one loop with one
/// centre at the origin (ξ = exp(−‖e‖²/(2w²))), the command saturating:
/// u = u0 (no λ), χ' = −k2χ + bΔu, θ̂' = Γ(ξ(z2 − χ) − ηθ̂).
#[test]
fn compensating_signal_by_hand() {
    let gains = DscGains {
        k1: 2.0,
        k2: 3.0,
        tau: 0.05,
        k: 50.0,
        eta: 0.1,
        gamma: 4.0,
    };
    let opts = DscOptions {
        rbf: true,
        anti_saturation: false,
        compensating: true,
        filter_start: FilterStart::Zero,
        lambda_jump: rotorlab::control::antisat::LambdaJump::DuOverB,
        epsilon: 1e-6,
    };
    let mut law = DscAxis::new(gains, opts, RbfBasis::new(&[0.0], 1.0));
    let limit = Range::new(-1.0, 1.0);
    let dt = 0.01;
    let inp = |x1: f64, x2: f64| AxisInput {
        x1,
        x2,
        xd: 1.0,
        xd_dot: 0.5,
        xd_ddot: 0.0,
        f: 0.2,
        b: 2.0,
    };
    // Step 0: a(0) = 0.
    let o = law.step(&inp(0.0, 0.0), &limit, dt);
    // z1 = −1, x̄2 = 2 + 0.5 = 2.5, ȧ = 2.5/0.05 = 50, z2 = 0, e = (−1, −0.5),
    // Δ̂ = 0 (θ̂ = 0), u0 = (−0.2 + 50 − 0 − 0 + 1)/2 = 25.4, ū = 1, Δu = −24.4.
    assert!((o.u_cmd - 25.4).abs() < 1e-12 && o.u == 1.0 && o.lam == 0.0);
    // χ(1) = 0 + 0.01·(0 + 2·(−24.4)) = −0.488; θ̂(1) = 0 (z2 − χ(0) = 0).
    assert!((law.compensating_signal() - -0.488).abs() < 1e-12);
    assert_eq!(law.weights(), vec![0.0]);
    // Step 1: a(1) = 0 + 0.01·50 = 0.5. State x1 = 0.1, x2 = 0.3.
    let o = law.step(&inp(0.1, 0.3), &limit, dt);
    // z1 = −0.9, x̄2 = 1.8 + 0.5 = 2.3, ȧ = (2.3 − 0.5)/0.05 = 36, z2 = 0.3 − 0.5 = −0.2,
    // e = (−0.9, −0.2), ξ = exp(−(0.81 + 0.04)/2) = exp(−0.425), Δ̂ = 0,
    // u0 = (−0.2 + 36 − 0 + 0.6 + 0.9)/2 = 18.65, ū = 1, Δu = −17.65.
    assert!((o.u_cmd - 18.65).abs() < 1e-12 && o.u == 1.0);
    // θ̂(2) = 0 + 0.01·4·(ξ·(−0.2 − (−0.488)) − 0) = 0.04·0.288·ξ.
    let xi = exp(-0.425);
    let w = law.weights()[0];
    assert!((w - 0.04 * 0.288 * xi).abs() < 1e-14, "{w}");
    // χ(2) = −0.488 + 0.01·(3·0.488 + 2·(−17.65)) = −0.488 + 0.01·(1.464 − 35.3).
    let chi = -0.488 + 0.01 * (1.464 - 35.3);
    assert!((law.compensating_signal() - chi).abs() < 1e-12);
    // Step 2 uses θ̂(2): Δ̂ = θ̂ ξ(e) at the new e.
    let o = law.step(&inp(0.2, 0.5), &limit, dt);
    let e = [0.2 - 1.0, 0.5 - 0.5];
    let xi2 = exp(-(e[0] * e[0] + e[1] * e[1]) / 2.0);
    assert!((o.dhat - w * xi2).abs() < 1e-14);
}

/// The scheme is selected by the config and off the default: with Eq. 27 (the
/// default) the run is bit-identical to before, and the compensating signal
/// leaves λ at 0.
#[test]
fn scheme_switch() {
    let mut cfg = scenarios::config("G", "proposed").unwrap();
    cfg.duration = 3.0;
    let eq27 = simulate(&cfg).unwrap();
    assert_eq!(
        cfg.controller.proposed.anti_saturation_scheme,
        AntiSaturationScheme::Eq27
    );
    assert!(eq27
        .trace
        .column("lam_z")
        .unwrap()
        .iter()
        .any(|v| *v != 0.0));
    cfg.controller.proposed.anti_saturation_scheme = AntiSaturationScheme::CompensatingSignal;
    let comp = simulate(&cfg).unwrap();
    assert!(comp
        .trace
        .column("lam_z")
        .unwrap()
        .iter()
        .all(|v| *v == 0.0));
    assert_ne!(comp.digest(), eq27.digest());
}

/// Scenario G keeps U1 saturated for more than a second with each scheme
/// (theory.md: about 1.9 s), and the three z IAEs are within 1 % of theory.md's
/// independent values (18.17, 18.17, 18.27).
#[test]
fn scenario_g_saturates_for_long() {
    let rows = rotorlab::reproduce::anti_windup_comparison().unwrap();
    assert_eq!(rows.len(), 3);
    for r in &rows {
        eprintln!(
            "{}: peak {:.2} N, saturated {:.3} s, z IAE {:.4} (independent {}), overshoot {:.4} m, recovery {:?}, weight growth {:.4}",
            r.label, r.u1_cmd_peak, r.u1_time_saturated, r.z_iae.rotorlab, r.z_iae.independent,
            r.z_overshoot, r.recovery_time, r.weight_growth
        );
        assert!(r.u1_time_saturated > 1.0, "{}", r.label);
        assert!(r.z_iae.independent_rel_diff.abs() < 0.01, "{}", r.label);
    }
}

/// The report refuses runs it cannot judge: another controller (names
/// controller.kind) or a run without theory.record (names theory.record).
#[test]
fn stability_needs_the_proposed_controller_observed() {
    let cfg = scenarios::config("B", "pd").unwrap();
    let run = simulate(&cfg).unwrap();
    let e = stability(&cfg, &run).unwrap_err().to_string();
    assert!(e.starts_with("controller.kind = pd"), "{e}");
    let cfg = b();
    let run = simulate(&cfg).unwrap();
    let e = stability(&cfg, &run).unwrap_err().to_string();
    assert!(e.starts_with("theory.record = false"), "{e}");
}

/// theory.* rules: ε must be "auto" or a positive number; the weights kept
/// for V3 and for snapshots are capped, each message naming its field.
#[test]
fn theory_options_are_validated() {
    let bad = |overlay: &str, path: &str| {
        let r = SimConfig::from_json_over(&b(), overlay).and_then(|c| simulate(&c).map(|_| ()));
        let e = r.unwrap_err().to_string();
        assert!(e.starts_with(path), "{overlay}: {e}");
    };
    bad(
        r#"{"theory": {"epsilon": 0}}"#,
        "theory.epsilon = 0: must be greater than 0",
    );
    bad(r#"{"theory": {"epsilon": "big"}}"#, "theory.epsilon");
    bad(
        r#"{"duration": 100, "theory": {"weights_every": 1}}"#,
        "theory.weights_every = 1",
    );
    bad(
        r#"{"record_every": 1, "duration": 60, "controller": {"proposed": {"rbf_centres": [-3, -2, -1, 0, 1, 2, 3]}}, "theory": {"record": true}}"#,
        "theory.record = true",
    );
    let ok = SimConfig::from_json_over(&b(), r#"{"theory": {"epsilon": 2.5}}"#).unwrap();
    assert_eq!(ok.theory.epsilon, Epsilon::Set(2.5));
    assert_eq!(ok.to_value()["theory"]["epsilon"], 2.5);
    assert_eq!(b().to_value()["theory"]["epsilon"], "auto");
}
