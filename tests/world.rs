#![cfg(not(target_arch = "wasm32"))]
//! The world models of docs/studies.md §2–5 against values worked out by hand
//! or by their defining formulas: a gust's peak and timing, coloured noise's
//! variance and correlation, the minimum-jerk legs' end conditions, sensor
//! noise that the controllers see but the metrics do not, the actuator lag,
//! and a wrong plant that PD cannot make up for and the RBF can.

use rotorlab::axes::{Axis, PerAxis};
use rotorlab::disturbance::{AxisSet, Disturbance, DisturbanceEval, Term};
use rotorlab::reference::{min_jerk, Reference, ReferenceEval, Signal};
use rotorlab::sim::config::{PlantOverride, SimConfig};
use rotorlab::{math, scenarios, simulate};

fn mean(v: &[f64]) -> f64 {
    v.iter().sum::<f64>() / v.len() as f64
}

/// The 1 − cos gust is 0 up to t0, peaks at t0 + length/2 with exactly `peak`,
/// is back to 0 at t0 + length, and stays 0; only on its axes; scaled by
/// `disturbance.scale`. In scenario E the trace's Δx shows the same.
#[test]
fn gust_peaks_at_its_middle() {
    let gust = Term::gust(AxisSet::of(&[Axis::X, Axis::Psi]), 8.0, 2.0, 2.0);
    let d = DisturbanceEval::new(&Disturbance::only(vec![gust.clone()]), 1e-3, 0);
    assert_eq!(d.at(7.999).x, 0.0);
    assert_eq!(d.at(8.0).x, 0.0);
    assert_eq!(d.at(9.0).x, 2.0);
    assert_eq!(d.at(9.0).psi, 2.0);
    assert_eq!(d.at(9.0).y, 0.0);
    assert!((d.at(8.5).x - 1.0).abs() < 1e-15, "half-way up: peak/2");
    assert!(d.at(10.0).x.abs() < 1e-15);
    assert_eq!(d.at(10.001).x, 0.0);
    let scaled = Disturbance {
        scale: 0.5,
        ..Disturbance::only(vec![gust])
    };
    assert_eq!(DisturbanceEval::new(&scaled, 1e-3, 0).at(9.0).x, 1.0);

    let run = simulate(&scenarios::config("E", "pd").unwrap()).unwrap();
    let t = run.trace.column("t").unwrap();
    let dx = run.trace.column("delta_x").unwrap();
    let (i, peak) = dx
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |b, (i, &v)| if v > b.1 { (i, v) } else { b });
    assert_eq!(peak, 2.0);
    assert!((t[i] - 9.0).abs() < 1e-9, "peak at t = {}", t[i]);
    assert!(run
        .trace
        .column("delta_y")
        .unwrap()
        .iter()
        .all(|&v| v == 0.0));
}

/// Step, pulse and sine terms take their values on the stated intervals, and
/// terms on one axis add up.
#[test]
fn step_pulse_and_sine_terms() {
    let terms = vec![
        Term::step(AxisSet::all(), 1.0, 0.3),
        Term::pulse(AxisSet::of(&[Axis::Z]), 2.0, 0.5, -1.0),
        Term::sine(AxisSet::of(&[Axis::Y]), 0.1, 0.2, 2.0, 0.5),
    ];
    let d = DisturbanceEval::new(&Disturbance::only(terms), 1e-3, 0);
    assert_eq!(d.at(0.999).x, 0.0);
    assert_eq!(d.at(1.0).x, 0.3);
    assert_eq!(d.at(2.0).z, 0.3 - 1.0);
    assert_eq!(d.at(2.499).z, 0.3 - 1.0);
    assert_eq!(d.at(2.5).z, 0.3);
    let want = 0.3 + 0.1 + 0.2 * math::sin(2.0f64 * 3.0 + 0.5);
    assert!((d.at(3.0).y - want).abs() < 1e-15);
    // disturbance.enabled = false turns the terms off too.
    let off = Disturbance {
        enabled: false,
        ..Disturbance::only(vec![Term::step(AxisSet::all(), 0.0, 1.0)])
    };
    assert_eq!(
        DisturbanceEval::new(&off, 1e-3, 0).at(5.0),
        PerAxis::default()
    );
}

/// Ornstein–Uhlenbeck noise held per step: over a long run its variance is σ²
/// and its correlation at lag k steps is e^{−k dt/T}, within sampling error
/// (n = 400 000 steps, T = 20 dt: about 10 000 independent stretches, so a
/// few per cent). Two axes draw from different streams (uncorrelated), and the
/// value is held over the RK4 stages.
#[test]
fn coloured_noise_has_its_variance_and_correlation() {
    let (dt, tc, sigma) = (1e-3, 0.02, 0.5);
    let noise = Term::noise(AxisSet::of(&[Axis::X, Axis::Z]), sigma, tc);
    let mut d = DisturbanceEval::new(&Disturbance::only(vec![noise]), dt, 7);
    let n = 400_000;
    let (mut x, mut z) = (Vec::with_capacity(n), Vec::with_capacity(n));
    for k in 0..n {
        let st = d.stages::<true>(k as f64 * dt);
        assert_eq!(st[0].x, st[2].x, "held over the step");
        x.push(st[0].x);
        z.push(st[0].z);
        d.advance();
    }
    let var = |v: &[f64]| {
        let m = mean(v);
        v.iter().map(|a| (a - m) * (a - m)).sum::<f64>() / v.len() as f64
    };
    let corr = |a: &[f64], b: &[f64]| {
        let (ma, mb) = (mean(a), mean(b));
        let c: f64 = a
            .iter()
            .zip(b)
            .map(|(p, q)| (p - ma) * (q - mb))
            .sum::<f64>()
            / a.len() as f64;
        c / (var(a) * var(b)).sqrt()
    };
    let v = var(&x);
    assert!((v / (sigma * sigma) - 1.0).abs() < 0.05, "variance {v}");
    for lag in [1usize, 20, 40] {
        let want = math::exp(-(lag as f64) * dt / tc);
        let got = corr(&x[..n - lag], &x[lag..]);
        assert!((got - want).abs() < 0.03, "lag {lag}: {got} vs {want}");
    }
    assert!(corr(&x, &z).abs() < 0.03, "x and z streams correlate");
}

/// Each minimum-jerk leg starts and ends at its points at rest (zero velocity
/// and acceleration), passes the midpoint at s = ½ with velocity 15/8 Δ/h, and
/// its derivatives are those of its value (central differences); the
/// reference holds the last point afterwards.
#[test]
fn min_jerk_legs_end_at_rest() {
    let (p0, p1, h) = (1.0, 3.0, 4.0);
    let a = min_jerk(p0, p1, h, 0.0);
    let b = min_jerk(p0, p1, h, 1.0);
    assert_eq!((a.r, a.dr, a.ddr), (p0, 0.0, 0.0));
    assert_eq!((b.r, b.dr, b.ddr), (p1, 0.0, 0.0));
    let m = min_jerk(p0, p1, h, 0.5);
    assert!((m.r - 2.0).abs() < 1e-15);
    assert!((m.dr - 15.0 / 8.0 * 2.0 / h).abs() < 1e-15);
    assert!(m.ddr.abs() < 1e-15);
    let e = 1e-5;
    for s in [0.1, 0.3, 0.7, 0.9] {
        let at = |s: f64| min_jerk(p0, p1, h, s);
        let fd = (at(s + e / h).r - at(s - e / h).r) / (2.0 * e);
        let fdd = (at(s + e / h).dr - at(s - e / h).dr) / (2.0 * e);
        assert!((fd - at(s).dr).abs() < 1e-8, "velocity at s = {s}");
        assert!((fdd - at(s).ddr).abs() < 1e-7, "acceleration at s = {s}");
    }
    let cfg = scenarios::config("E", "pd").unwrap();
    let refs = ReferenceEval::new(&cfg.reference);
    for (t, x, y) in [
        (0.0, 0.0, 0.0),
        (6.0, 2.0, 0.0),
        (12.0, 2.0, 2.0),
        (24.0, 0.0, 0.0),
        (29.0, 0.0, 0.0),
    ] {
        let r = refs.at(t);
        assert_eq!((r.x.r, r.y.r, r.z.r, r.psi.r), (x, y, 2.0, 0.0), "t = {t}");
        assert_eq!(
            (r.x.dr, r.y.dr, r.x.ddr),
            (0.0, 0.0, 0.0),
            "at rest at t = {t}"
        );
    }
    assert!(refs.at(3.0).x.dr > 0.0 && refs.at(9.0).y.dr > 0.0);
}

/// Sensor noise reaches the controllers only: the trace's state columns are
/// the true state, the meas_* columns differ from them by noise of the set σ,
/// and the IAE is of the true error.
#[test]
fn sensor_noise_is_seen_but_not_scored() {
    let mut cfg = scenarios::config("B", "pd").unwrap();
    cfg.sensor_noise.position = 0.01;
    let run = simulate(&cfg).unwrap();
    let x = run.trace.column("x").unwrap();
    let mx = run.trace.column("meas_x").unwrap();
    let diff: Vec<f64> = x.iter().zip(mx).map(|(a, b)| b - a).collect();
    let sd = (diff.iter().map(|d| d * d).sum::<f64>() / diff.len() as f64).sqrt();
    assert!((sd / 0.01 - 1.0).abs() < 0.05, "meas_x − x has sd {sd}");
    assert_eq!(
        run.trace.column("meas_phi").unwrap(),
        run.trace.column("phi").unwrap()
    );
    // IAE of x from the true trace (rectangle rule at dt over every step ≈ the
    // 100-Hz trace's): close to the run's metric, far from the noisy one.
    let xr = run.trace.column("x_ref").unwrap();
    let iae_true: f64 = x.iter().zip(xr).map(|(a, r)| (a - r).abs()).sum::<f64>() * 0.01;
    assert!((iae_true - run.metrics.iae.x).abs() < 0.02 * run.metrics.iae.x);
    // Same seed, same noise; another seed, another run.
    assert_eq!(simulate(&cfg).unwrap().digest(), run.digest());
    cfg.random_seed = 1;
    assert_ne!(simulate(&cfg).unwrap().digest(), run.digest());
}

/// With the lag on, the plant's inputs start at hover thrust m·g (true plant)
/// and follow the saturated command by U_{k+1} = ū_k + (U_k − ū_k)e^{−dt/T};
/// the applied columns stay the saturated command.
#[test]
fn actuator_lag_follows_the_command() {
    let mut cfg = scenarios::config("B", "pd").unwrap();
    cfg.actuator.time_constant = 0.05;
    cfg.record_every = 1;
    cfg.duration = 1.0;
    cfg.plant = Some(PlantOverride {
        m: Some(0.7),
        ..PlantOverride::default()
    });
    let run = simulate(&cfg).unwrap();
    let act = run.trace.column("act_u1").unwrap();
    let u1 = run.trace.column("u1").unwrap();
    assert_eq!(act[0], 0.7 * 9.81);
    let e = math::exp(-1e-3f64 / 0.05);
    for k in 0..200 {
        let want = u1[k] + (act[k] - u1[k]) * e;
        assert!((act[k + 1] - want).abs() <= 1e-12 * want.abs(), "step {k}");
    }
    let mut plain = cfg.clone();
    plain.actuator.time_constant = 0.0;
    let plain = simulate(&plain).unwrap();
    assert!(plain.trace.column("act_u1").is_none());
    assert_ne!(plain.trace.column("u1").unwrap()[1..50], u1[1..50]);
}

/// A heavier true plant (m = 0.78 against the believed 0.65) at hover with no
/// disturbance leaves PD with a steady altitude error it cannot remove (it
/// has no integral action), while the proposed controller's RBF learns the
/// missing thrust and brings z back.
#[test]
fn wrong_plant_pd_keeps_an_error_and_the_rbf_removes_it() {
    let hover = |controller: &str| {
        let mut cfg: SimConfig = scenarios::config("A", controller).unwrap();
        cfg.reference = Reference {
            x: Signal::constant(0.0),
            y: Signal::constant(0.0),
            z: Signal::constant(2.0),
            psi: Signal::constant(0.0),
            ..Reference::eq49()
        };
        cfg.plant = Some(PlantOverride {
            m: Some(0.78),
            ..PlantOverride::default()
        });
        let run = simulate(&cfg).unwrap();
        assert!(run.diverged.is_none());
        let z = run.trace.column("z").unwrap();
        let tail = &z[z.len() - 500..];
        (mean(tail) - 2.0).abs()
    };
    let pd = hover("pd");
    let rbf = hover("proposed");
    let no_rbf = hover("proposed-no-rbf");
    assert!(pd > 0.02, "PD's steady error {pd} m");
    assert!(
        rbf < 0.2 * pd,
        "RBF's steady error {rbf} m against PD's {pd}"
    );
    assert!(rbf < no_rbf, "RBF {rbf} m should beat no RBF {no_rbf} m");
}
