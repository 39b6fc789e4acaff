#![cfg(not(target_arch = "wasm32"))]
//! Closed-loop invariants that must hold for any correct implementation of the
//! spec, independent of the exact numbers: an equilibrium stays put, applied
//! inputs respect their limits, the RBF estimate learns a constant disturbance,
//! anti-saturation reduces the commanded overshoot, divergence is stopped and
//! reported cleanly, `reproduce()` agrees with the independent implementation,
//! and runs are bit-for-bit deterministic.

use rotorlab::axes::{Axis, PerAxis};
use rotorlab::model::Range;
use rotorlab::reference::Signal;
use rotorlab::reproduce::{reproduce, Cell};
use rotorlab::scenarios;
use rotorlab::sim::ControllerKind;
use rotorlab::{simulate, RunResult, SimConfig};

fn col<'a>(run: &'a RunResult, name: &str) -> &'a [f64] {
    run.trace
        .column(name)
        .unwrap_or_else(|| panic!("no trace column {name}"))
}

/// A config at rest at (1, −2, 3) with a constant reference equal to it, yaw 0,
/// no disturbance, 5 s.
fn hover(controller: &str) -> SimConfig {
    let mut c = scenarios::config("A", controller).unwrap();
    c.duration = 5.0;
    c.initial_state.x = 1.0;
    c.initial_state.y = -2.0;
    c.initial_state.z = 3.0;
    c.reference.x = Signal::constant(1.0);
    c.reference.y = Signal::constant(-2.0);
    c.reference.z = Signal::constant(3.0);
    c.reference.psi = Signal::constant(0.0);
    c.disturbance.enabled = false;
    c
}

fn assert_hover(controller: &str) {
    let c = hover(controller);
    let run = simulate(&c).unwrap();
    assert!(run.diverged.is_none(), "{controller}: {:?}", run.diverged);
    assert_eq!(run.metrics.steps, 5000);
    let mg = c.params.m * c.params.g;
    for (i, u1) in col(&run, "u1").iter().enumerate() {
        assert!(
            (u1 - mg).abs() <= 1e-9 * mg,
            "{controller}: U1 = {u1} at row {i}, expected m·g = {mg}"
        );
    }
    for u in ["u2", "u3", "u4", "ux", "uy"] {
        let peak = col(&run, u).iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(peak <= 1e-9, "{controller}: |{u}| reached {peak} at hover");
    }
    for (axis, target) in [("x", 1.0), ("y", -2.0), ("z", 3.0)] {
        for v in col(&run, axis) {
            assert!(
                (v - target).abs() < 1e-9,
                "{controller}: {axis} drifted to {v} (target {target})"
            );
        }
    }
    let f = run.final_state;
    let drift = [f.x - 1.0, f.y + 2.0, f.z - 3.0, f.phi, f.theta, f.psi];
    assert!(
        drift.iter().all(|d| d.abs() < 1e-9),
        "{controller}: final drift {drift:?}"
    );
}

/// PD at an equilibrium: applied U1 stays at m·g and the position stays put.
#[test]
fn hover_pd_holds_equilibrium() {
    assert_hover("pd");
}

/// The proposed controller at an equilibrium: applied U1 stays at m·g and the position stays put.
#[test]
fn hover_proposed_holds_equilibrium() {
    assert_hover("proposed");
}

fn assert_within(run: &RunResult, what: &str, cols: &[&str], r: &Range) {
    for name in cols {
        for (i, v) in col(run, name).iter().enumerate() {
            assert!(
                v.is_finite() && *v >= r.min && *v <= r.max,
                "{what}: {name} = {v} at row {i} outside [{}, {}]",
                r.min,
                r.max
            );
        }
    }
}

fn assert_limits(cfg: &SimConfig, what: &str) -> RunResult {
    assert_limits_until_divergence(cfg, what, false)
}

/// As [`assert_limits`]; with `may_diverge`, a run that breaks down (scenario
/// F's finding) is checked up to where it stopped.
fn assert_limits_until_divergence(cfg: &SimConfig, what: &str, may_diverge: bool) -> RunResult {
    let run = simulate(cfg).unwrap();
    assert!(
        may_diverge || run.diverged.is_none(),
        "{what}: {:?}",
        run.diverged
    );
    assert!(!run.trace.is_empty());
    let l = &cfg.limits;
    assert_within(&run, what, &["u1"], &l.u1);
    assert_within(&run, what, &["u2"], &l.u2);
    assert_within(&run, what, &["u3"], &l.u3);
    assert_within(&run, what, &["u4"], &l.u4);
    assert_within(&run, what, &["ux", "uy"], &l.uxy);
    // The metrics see every step, not only the recorded ones.
    let m = &run.metrics.peak_applied;
    let bound = |r: &Range| r.min.abs().max(r.max.abs());
    assert!(m.u1 <= bound(&l.u1) && m.u2 <= bound(&l.u2) && m.u3 <= bound(&l.u3));
    assert!(m.u4 <= bound(&l.u4) && m.ux <= bound(&l.uxy) && m.uy <= bound(&l.uxy));
    run
}

/// Every catalogued run (30 s) applies only inputs within their limits.
#[test]
fn applied_inputs_within_limits_for_catalogue() {
    let mut saturated = 0;
    for (s, c) in scenarios::runs() {
        let cfg = scenarios::config(s, c).unwrap();
        let beyond = scenarios::scenario(s).unwrap().beyond_paper;
        let run = assert_limits_until_divergence(&cfg, &format!("{s}/{c}"), beyond);
        saturated += usize::from(run.metrics.time_saturated.u1 > 0.0);
    }
    // Scenario C with a(0) = 0 saturates U1 for the proposed controllers: the
    // limit is exercised, not just never approached.
    assert!(saturated >= 2, "only {saturated} runs saturated U1");
}

/// With U1 capped at 9 N, scenario C applies at most 9 N for every controller, and does hit the cap.
#[test]
fn applied_inputs_within_tightened_limit() {
    for ctrl in scenarios::CONTROLLERS {
        let mut cfg = scenarios::config("C", ctrl.id).unwrap();
        cfg.limits.u1.max = 9.0;
        let run = assert_limits(&cfg, &format!("C/{} u1.max = 9", ctrl.id));
        let peak = col(&run, "u1").iter().fold(0.0f64, |m, v| m.max(*v));
        assert_eq!(peak, 9.0, "{}: the 9 N cap was never reached", ctrl.id);
        assert!(run.metrics.peak_cmd.u1 > 9.0);
        assert!(run.metrics.time_saturated.u1 > 0.0);
    }
}

/// The RBF estimate Δ̂z converges to a constant disturbance on z.
///
/// The leakage term −ηθ̂ of Eq. 24 biases the estimate (by ~2 % at the
/// Table 2 η_z = 0.04); with η_z = 0.001 the bias is far below the bound,
/// so the test checks convergence itself.
#[test]
fn rbf_estimate_converges_to_constant_disturbance() {
    let mut c = scenarios::config("B", "proposed").unwrap();
    c.duration = 60.0;
    c.disturbance.bias = PerAxis {
        z: 0.5,
        ..PerAxis::all(0.0)
    };
    c.disturbance.amplitude = PerAxis::all(0.0);
    c.controller.proposed.gains.z.eta = 0.001;
    let run = simulate(&c).unwrap();
    assert!(run.diverged.is_none());
    let (dhat, delta) = (col(&run, "dhat_z"), col(&run, "delta_z"));
    assert!(
        delta.iter().all(|d| *d == 0.5),
        "Δz is not the constant 0.5"
    );
    let err: Vec<f64> = dhat.iter().zip(delta).map(|(h, d)| (h - d).abs()).collect();
    let n = err.len();
    assert_eq!(err[0], 0.5, "θ̂(0) = 0, so the first error is Δ");
    let tail = err[n - 500..].iter().fold(0.0f64, |m, v| m.max(*v));
    assert!(
        tail < 0.005,
        "|Δ̂z − Δz| over the last 5 s up to {tail} (1 % of Δz is 0.005)"
    );
    assert!(err[n - 1] < err[0] / 100.0, "end error {}", err[n - 1]);
    // The other loops see no disturbance and learn nothing of substance.
    for a in ["x", "y"] {
        let h = col(&run, &format!("dhat_{a}"));
        let tail = h[n - 500..].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(tail < 0.05, "dhat_{a} settles at {tail} with Δ_{a} = 0");
    }
}

/// In scenario C (a(0) = 0) anti-saturation lowers the peak commanded U1 (≈197.8 N vs ≈366.5 N).
#[test]
fn anti_saturation_reduces_commanded_peak() {
    let peak = |on: bool| {
        let mut c = scenarios::config("C", "proposed").unwrap();
        c.controller.proposed.anti_saturation = on;
        let run = simulate(&c).unwrap();
        assert!(run.diverged.is_none());
        assert!(run.metrics.peak_applied.u1 <= 107.0);
        run.metrics.peak_cmd.u1
    };
    let (with, without) = (peak(true), peak(false));
    assert!(with < without, "with {with} N, without {without} N");
    assert!((with - 197.8).abs() < 2.0, "with anti-saturation: {with} N");
    assert!((without - 366.5).abs() < 3.0, "without: {without} N");
}

/// A valid config that diverges (PD with zero roll gains under Eq. 50) stops and reports when and why.
#[test]
fn diverging_run_stops_and_reports() {
    let mut c = scenarios::config("B", "pd").unwrap();
    c.controller.pd.gains.phi.kp = 0.0;
    c.controller.pd.gains.phi.kd = 0.0;
    rotorlab::sim::validate(&c).expect("the config itself is valid");
    let run = simulate(&c).unwrap();
    let d = run.diverged.as_ref().expect("the run must diverge");
    assert!(d.t > 0.0 && d.t < c.duration, "t = {}", d.t);
    assert!(!d.reason.is_empty());
    assert!(d.reason.contains("phi"), "reason: {}", d.reason);
    assert!(d.step < c.steps());
    assert!((d.t - d.step as f64 * c.dt).abs() < 1e-9);
    assert!(run.metrics.steps <= d.step + 1);
    let t = col(&run, "t");
    let last = *t.last().expect("some rows were recorded");
    assert!(
        last <= d.t,
        "trace ends at {last} after the divergence at {}",
        d.t
    );
    assert!(t.len() < c.trace_rows() as usize);
    for (name, values) in run.trace.names().iter().zip(run.trace.columns()) {
        assert!(
            values.iter().all(|v| v.is_finite()),
            "non-finite value in {name}"
        );
        assert_eq!(values.len(), t.len());
    }
    // The final state is the one that tripped the bound.
    assert!(run.final_state.phi.abs() > 85f64.to_radians());
}

fn check_cell(what: &str, c: &Cell) {
    assert!(
        c.independent_rel_diff.abs() <= 0.005,
        "{what}: rotorlab {} vs independent {} ({:+.3} %)",
        c.rotorlab,
        c.independent,
        100.0 * c.independent_rel_diff
    );
    let recomputed = (c.rotorlab - c.independent) / c.independent;
    assert!((recomputed - c.independent_rel_diff).abs() <= 1e-12);
}

/// `reproduce()`: every table cell and saturation peak within 0.5 % of the independent implementation, and every claim holds.
#[test]
fn reproduction_matches_independent_implementation() {
    let r = reproduce().unwrap();
    for t in [&r.table3, &r.table4] {
        assert_eq!(t.rows.len(), 6);
        assert_eq!(t.controllers.len(), 5);
        for row in &t.rows {
            assert_eq!(row.cells.len(), 5);
            for (ctrl, cell) in t.controllers.iter().zip(&row.cells) {
                check_cell(&format!("{} {} {ctrl}", t.name, row.dof), cell);
            }
        }
    }
    assert_eq!(r.saturation.len(), 3);
    for s in &r.saturation {
        check_cell(&format!("{} (commanded)", s.label), &s.u1_cmd_peak);
        check_cell(&format!("{} (applied)", s.label), &s.u1_applied_peak);
    }
    assert!(!r.claims.is_empty());
    for c in &r.claims {
        assert!(c.holds, "claim fails: {}", c.text);
    }
}

/// The same config gives the same digest twice; changing one gain changes it.
#[test]
fn runs_are_deterministic_and_digest_sensitive() {
    for (s, ctrl) in [("B", "proposed"), ("C", "pd")] {
        let c = scenarios::config(s, ctrl).unwrap();
        let (a, b) = (simulate(&c).unwrap(), simulate(&c).unwrap());
        assert_eq!(a.digest(), b.digest(), "{s}/{ctrl}");
        assert_eq!(a, b, "{s}/{ctrl}: the results differ beyond the digest");
        assert_eq!(a.digest().len(), 16);

        let mut c2 = c.clone();
        match c2.controller.kind {
            ControllerKind::Proposed => c2.controller.proposed.gains.z.k1 = 1.3,
            _ => c2.controller.pd.gains.z.kp = 2.5,
        }
        let d = simulate(&c2).unwrap();
        assert_ne!(
            a.digest(),
            d.digest(),
            "{s}/{ctrl}: a gain change went unnoticed"
        );
    }
}

/// Each divergence bound stops the run at the first step whose state passes
/// it, and names the state: with the bound lowered below scenario B's own
/// excursions (z climbs to 5 m, θ reaches 0.16 rad), the stop comes exactly
/// at the first step where an unbounded, every-step trace passes the bound.
#[test]
fn divergence_bounds_stop_at_the_first_step_past_them() {
    let mut free = scenarios::config("B", "proposed").unwrap();
    free.duration = 10.0;
    free.record_every = 1;
    let reference = simulate(&free).unwrap();
    assert!(reference.diverged.is_none());
    type Lower = fn(&mut SimConfig);
    let cases: [(&str, f64, Lower); 2] = [
        ("z", 2.0, |c| c.divergence.max_position = 2.0),
        ("theta", 5f64.to_radians(), |c| {
            c.divergence.max_tilt_deg = 5.0
        }),
    ];
    for (name, bound, set) in cases {
        let first = col(&reference, name)
            .iter()
            .position(|v| v.abs() > bound)
            .unwrap_or_else(|| panic!("scenario B's {name} never passes {bound}"));
        let mut c = free.clone();
        set(&mut c);
        let run = simulate(&c).unwrap();
        let d = run.diverged.as_ref().expect("the run must stop");
        assert_eq!(d.step as usize, first, "{name}: {}", d.reason);
        assert!(
            d.reason.contains(&format!("|{name}|")) && d.reason.contains("divergence bound"),
            "{name}: {}",
            d.reason
        );
    }
}

/// PID with PD's kp, kd and ki = 0 on every loop flies exactly as PD (the same
/// IAE on every DoF and the same final state), and with the integral gains
/// the fair comparison starts it from (PD's kp, kd, ki = 0.5 and 5) it removes
/// part of the error the constant bias of Eq. 50 leaves PD with on scenario
/// B: a lower IAE on every position DoF.
#[test]
fn pid_is_pd_plus_an_integral() {
    use rotorlab::control::pid::PidGains;
    let pd = simulate(&scenarios::config("B", "pd").unwrap()).unwrap();
    let mut c = scenarios::config("B", "pid").unwrap();
    c.controller.pid.gains = rotorlab::axes::PerAxis::split(
        PidGains::FAIR_START_POSITION,
        PidGains::FAIR_START_ATTITUDE,
    );
    let with_i = c.clone();
    for a in Axis::ALL {
        c.controller.pid.gains[a].ki = 0.0;
    }
    let no_i = simulate(&c).unwrap();
    assert_eq!(no_i.metrics.iae, pd.metrics.iae);
    assert_eq!(no_i.final_state, pd.final_state);
    let pid = simulate(&with_i).unwrap();
    for a in [Axis::X, Axis::Y, Axis::Z] {
        assert!(
            pid.metrics.iae[a] < pd.metrics.iae[a],
            "{a}: PID {} PD {}",
            pid.metrics.iae[a],
            pd.metrics.iae[a]
        );
        let col = pid.trace.column(&format!("integral_{a}")).unwrap();
        assert!(col.iter().any(|v| *v != 0.0), "integral_{a} stays 0");
    }
}
