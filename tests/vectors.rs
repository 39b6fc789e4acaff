//! The independent reference vectors (`tests/vectors/*.json`, computed from the
//! spec by a separate implementation) hold for rotorlab's functions: single
//! evaluations to 1e-12 relative, closed-loop samples and IAEs to 1e-8.
//! The same test functions run natively (`cargo test`) and in Node
//! (`wasm-pack test --node`).

mod common;
use common::*;
use rotorlab::axes::PerAxis;
use rotorlab::control::antisat::{lambda_dot, lambda_step, LambdaJump};
use rotorlab::control::cascade::{attitude_commands, virtual_inputs};
use rotorlab::control::dsc::{DscAxis, DscGains, DscOptions, FilterStart};
use rotorlab::control::lqr::double_integrator_gains;
use rotorlab::control::rbf::RbfBasis;
use rotorlab::control::{AxisInput, AxisLaw};
use rotorlab::disturbance::{Disturbance, DisturbanceEval};
use rotorlab::model::{derivative, rk4_step, Inputs, Params, Plant, Range, State};
use rotorlab::reference::{Reference, ReferenceEval};
use rotorlab::scenarios;
use rotorlab::sim::config::SimConfig;
use serde_json::Value;
use wasm_bindgen_test::wasm_bindgen_test;

const SINGLE: f64 = 1e-12;
const CLOSED: f64 = 1e-8;

fn inputs(u: &[f64]) -> Inputs {
    Inputs {
        u1: u[0],
        u2: u[1],
        u3: u[2],
        u4: u[3],
    }
}

fn arr<const N: usize>(v: &Value) -> [f64; N] {
    fs(v).try_into().expect("length")
}

/// Δ from the vectors' paper order Δ1..Δ6 (φ, θ, ψ, x, y, z).
fn delta(v: &Value) -> PerAxis<f64> {
    let [phi, theta, psi, x, y, z] = arr(v);
    PerAxis {
        x,
        y,
        z,
        phi,
        theta,
        psi,
    }
}

/// Δ in the paper's order Δ1..Δ6, as the vectors hold it.
fn paper_order(d: &PerAxis<f64>) -> [f64; 6] {
    [d.phi, d.theta, d.psi, d.x, d.y, d.z]
}

/// Eq. 5 derivative for four (state, U, Δ) cases.
#[wasm_bindgen_test(unsupported = test)]
fn dynamics_eq5() {
    let v = json(include_str!("vectors/dynamics.json"));
    let p = Params::default();
    for (i, c) in v["cases"].as_array().unwrap().iter().enumerate() {
        let d = derivative(
            &p,
            &arr(&c["state"]),
            &inputs(&fs(&c["U"])),
            &delta(&c["D"]),
        );
        close_all(
            &format!("case {i}"),
            &d,
            &fs(&c["state_dot"]),
            SINGLE,
            1e-12,
        );
    }
}

/// One RK4 step with U held and the Eq. 50 disturbance at the stage times.
#[wasm_bindgen_test(unsupported = test)]
fn rk4_step_eq50() {
    let v = json(include_str!("vectors/rk4_step.json"));
    let p = Params::default();
    let plant = Plant::new(&p);
    for (i, c) in v["cases"].as_array().unwrap().iter().enumerate() {
        let u = inputs(&fs(&c["U"]));
        let (t, dt, s) = (f(&c["t"]), f(&c["dt"]), arr(&c["state"]));
        let dist = DisturbanceEval::new(&Disturbance::eq50(), dt, 0);
        // Textbook RK4 with Δ and sin/cos evaluated afresh at every stage ...
        let plain = rk4_step(|_, t, y| derivative(&p, y, &u, &dist.at(t)), t, &s, dt);
        // ... and the simulator's step, which derives them from the step's start.
        let start = State::from_array(&s);
        let y = plant
            .rk4_step(
                &start,
                &plant.trig(&start),
                &u,
                &dist.stages::<true>(t),
                t,
                dt,
            )
            .to_array();
        for (what, got) in [("textbook", &plain), ("simulator", &y)] {
            close_all(
                &format!("case {i} {what}"),
                got,
                &fs(&c["next_state"]),
                SINGLE,
                1e-12,
            );
        }
    }
}

/// Eq. 7 with clipping and the ±30° clamp, and Eq. 6.
#[wasm_bindgen_test(unsupported = test)]
fn attitude_eq6_attitude_commands() {
    let v = json(include_str!("vectors/attitude_eq7.json"));
    for (i, c) in v["eq7_cases"].as_array().unwrap().iter().enumerate() {
        let psi = f(&c["psi"]);
        let (phi_d, theta_d) = attitude_commands(
            f(&c["Ux"]),
            f(&c["Uy"]),
            rotorlab::math::sin(psi),
            rotorlab::math::cos(psi),
            30f64.to_radians(),
        );
        close(
            &format!("eq7 {i} phi_d"),
            phi_d,
            f(&c["phi_d"]),
            SINGLE,
            1e-12,
        );
        close(
            &format!("eq7 {i} theta_d"),
            theta_d,
            f(&c["theta_d"]),
            SINGLE,
            1e-12,
        );
    }
    for (i, c) in v["eq6_cases"].as_array().unwrap().iter().enumerate() {
        let (ux, uy) = virtual_inputs(f(&c["phi"]), f(&c["theta"]), f(&c["psi"]));
        close(&format!("eq6 {i} Ux"), ux, f(&c["Ux"]), SINGLE, 1e-12);
        close(&format!("eq6 {i} Uy"), uy, f(&c["Uy"]), SINGLE, 1e-12);
    }
}

/// The 25 default centres in order, and ξ(e) for four e (Eq. 22).
#[wasm_bindgen_test(unsupported = test)]
fn rbf_basis_eq22() {
    let v = json(include_str!("vectors/rbf_basis.json"));
    let cfg = SimConfig::default();
    let mut basis = RbfBasis::new(
        &cfg.controller.proposed.rbf_centres,
        cfg.controller.proposed.rbf_width,
    );
    assert_eq!(f(&v["width"]), cfg.controller.proposed.rbf_width);
    let centres: Vec<Vec<f64>> = v["centres"].as_array().unwrap().iter().map(fs).collect();
    let ours: Vec<Vec<f64>> = basis.centres().iter().map(|c| c.to_vec()).collect();
    assert_eq!(ours, centres);
    let mut xi = vec![0.0; basis.len()];
    for (i, c) in v["cases"].as_array().unwrap().iter().enumerate() {
        basis.eval(arr(&c["e"]), &mut xi);
        close_all(&format!("case {i}"), &xi, &fs(&c["xi"]), SINGLE, 0.0);
    }
}

/// Eq. 27 λ' and one guarded Euler update.
#[wasm_bindgen_test(unsupported = test)]
fn antisat_eq27() {
    let v = json(include_str!("vectors/antisat.json"));
    for (i, c) in v["cases"].as_array().unwrap().iter().enumerate() {
        let g = |k: &str| f(&c[k]);
        let ld = lambda_dot(g("lam"), g("z2"), g("b"), g("du"), g("k"), g("eps"));
        close(
            &format!("case {i} lam_dot"),
            ld,
            g("lam_dot"),
            SINGLE,
            1e-12,
        );
        let ln = lambda_step(
            g("lam"),
            g("z2"),
            g("b"),
            g("du"),
            g("k"),
            g("eps"),
            g("dt"),
        );
        close(
            &format!("case {i} lam_next"),
            ln,
            g("lam_next"),
            SINGLE,
            1e-12,
        );
    }
}

/// Eq. 49 reference with derivatives, Eq. 50, and the PD and LQR gains.
#[wasm_bindgen_test(unsupported = test)]
fn reference_disturbance_gains() {
    let v = json(include_str!("vectors/reference_disturbance.json"));
    let r = Reference::eq49();
    // The step loop's evaluator (x and y share one sin/cos of 0.5t).
    let eval = ReferenceEval::new(&r);
    let dt = 1e-3;
    let dist = DisturbanceEval::new(&Disturbance::eq50(), dt, 0);
    for c in v["cases"].as_array().unwrap() {
        let t = f(&c["t"]);
        let stepped = eval.at(t);
        let signals = [("x", &r.x), ("y", &r.y), ("z", &r.z), ("psi", &r.psi)];
        let stepped = [stepped.x, stepped.y, stepped.z, stepped.psi];
        for ((name, sig), st) in signals.into_iter().zip(stepped) {
            for (what, s) in [("", sig.at(t)), (" step loop", st)] {
                close_all(
                    &format!("t={t} {name}{what}"),
                    &[s.r, s.dr, s.ddr],
                    &fs(&c["ref"][name]),
                    SINGLE,
                    1e-12,
                );
            }
        }
        // Δ at the three RK4 stage times from one sin/cos.
        for (k, d) in dist.stages::<true>(t).iter().enumerate() {
            let at = t + 0.5 * dt * k as f64;
            close_all(
                &format!("t={t} dist stage {k}"),
                &paper_order(d),
                &paper_order(&dist.at(at)),
                1e-15,
                1e-15,
            );
        }
        close_all(
            &format!("t={t} dist"),
            &paper_order(&dist.at(t)),
            &fs(&c["dist"]),
            SINGLE,
            1e-12,
        );
    }
    let cfg = SimConfig::default();
    for (axis, w) in cfg.controller.lqr.weights.iter() {
        let k = double_integrator_gains(w).unwrap();
        close_all(
            &format!("lqr {axis}"),
            &[k.kp, k.kd],
            &fs(&v["lqr_gains"][axis.id()]),
            SINGLE,
            0.0,
        );
    }
    for (axis, g) in cfg.controller.pd.gains.iter() {
        assert_eq!(vec![g.kp, g.kd], fs(&v["pd_gains"][axis.id()]), "pd {axis}");
    }
}

/// Five consecutive proposed-controller steps on one z-like axis with saturation active.
#[wasm_bindgen_test(unsupported = test)]
fn dsc_axis_steps() {
    let v = json(include_str!("vectors/dsc_axis.json"));
    let opts = DscOptions {
        rbf: true,
        anti_saturation: true,
        compensating: false,
        filter_start: FilterStart::Zero,
        lambda_jump: LambdaJump::DuOverB,
        epsilon: 1e-6,
    };
    let cfg = SimConfig::default();
    let p = &cfg.controller.proposed;
    let mut law = DscAxis::new(
        DscGains::TABLE2_Z,
        opts,
        RbfBasis::new(&p.rbf_centres, p.rbf_width),
    );
    let limit = Range::new(0.0, 107.0);
    for (i, s) in v["steps"].as_array().unwrap().iter().enumerate() {
        let inp = &s["inputs"];
        let g = |k: &str| f(&inp[k]);
        let input = AxisInput {
            x1: g("x1"),
            x2: g("x2"),
            xd: g("xd"),
            xd_dot: g("xd_dot"),
            xd_ddot: 0.0,
            f: g("f"),
            b: g("b"),
        };
        if let Some(a) = s["a_before"].as_f64() {
            close(
                &format!("step {i} a_before"),
                law.filter_state().unwrap(),
                a,
                SINGLE,
                1e-12,
            );
        }
        let out = law.step(&input, &limit, g("dt"));
        let o = &s["out"];
        close(
            &format!("step {i} u_command"),
            out.u_cmd,
            f(&o["u_command"]),
            SINGLE,
            1e-12,
        );
        close(
            &format!("step {i} u_applied"),
            out.u,
            f(&o["u_applied"]),
            SINGLE,
            1e-12,
        );
        close(
            &format!("step {i} lam"),
            out.lam,
            f(&o["lam"]),
            SINGLE,
            1e-12,
        );
        close(
            &format!("step {i} dhat"),
            out.dhat,
            f(&o["dhat"]),
            1e-9,
            1e-12,
        );
        close(
            &format!("step {i} a_after"),
            law.filter_state().unwrap(),
            f(&s["a_after"]),
            SINGLE,
            1e-12,
        );
        close(
            &format!("step {i} lam_after"),
            law.lambda(),
            f(&s["lam_after"]),
            SINGLE,
            1e-12,
        );
        close_all(
            &format!("step {i} theta_hat"),
            &law.weights(),
            &fs(&s["theta_hat_after"]),
            1e-9,
            1e-20,
        );
    }
}

/// First 2 s of scenario B, sampled every 0.1 s, and the IAE over [0, 2), per controller.
fn closed_loop(text: &str, controller: &str) {
    let v = json(text);
    let mut cfg = scenarios::config("B", controller).unwrap();
    cfg.duration = f(&v["config"]["T"]);
    cfg.dt = f(&v["config"]["dt"]);
    cfg.record_every = v["config"]["sample_every_steps"].as_u64().unwrap() as u32;
    let run = rotorlab::simulate(&cfg).unwrap();
    assert!(run.diverged.is_none());
    let col = |n: &str| run.trace.column(n).unwrap_or_else(|| panic!("column {n}"));
    let samples = v["samples"].as_array().unwrap();
    assert_eq!(run.trace.len(), samples.len());
    let state_cols = rotorlab::model::State::names();
    for (k, s) in samples.iter().enumerate() {
        let w = |what: &str| format!("{controller} t={} {what}", f(&s["t"]));
        close(&w("t"), col("t")[k], f(&s["t"]), CLOSED, 1e-12);
        for (name, want) in state_cols.iter().zip(fs(&s["state"])) {
            close(&w(name), col(name)[k], want, CLOSED, 1e-9);
        }
        for (i, name) in ["u1", "u2", "u3", "u4"].iter().enumerate() {
            close(&w(name), col(name)[k], fs(&s["U"])[i], CLOSED, 1e-9);
            close(
                &w(&format!("{name}_cmd")),
                col(&format!("{name}_cmd"))[k],
                fs(&s["U_cmd"])[i],
                CLOSED,
                1e-9,
            );
        }
        close(&w("phi_d"), col("phi_ref")[k], f(&s["phi_d"]), CLOSED, 1e-9);
        close(
            &w("theta_d"),
            col("theta_ref")[k],
            f(&s["theta_d"]),
            CLOSED,
            1e-9,
        );
        close(
            &w("dphi_d"),
            col("phi_ref_dot")[k],
            f(&s["dphi_d"]),
            CLOSED,
            1e-7,
        );
        close(
            &w("dtheta_d"),
            col("theta_ref_dot")[k],
            f(&s["dtheta_d"]),
            CLOSED,
            1e-7,
        );
        close(&w("Ux"), col("ux")[k], f(&s["Ux"]), CLOSED, 1e-9);
        close(&w("Uy"), col("uy")[k], f(&s["Uy"]), CLOSED, 1e-9);
        let axes = ["x", "y", "z", "phi", "theta", "psi"];
        for (group, key) in [("lam", "lam"), ("dhat", "dhat"), ("filter", "a_next")] {
            if let Some(list) = s.get(key) {
                for (axis, want) in axes.iter().zip(fs(list)) {
                    close(
                        &w(&format!("{group}_{axis}")),
                        col(&format!("{group}_{axis}"))[k],
                        want,
                        CLOSED,
                        1e-9,
                    );
                }
            }
        }
    }
    for (axis, got) in run.metrics.iae.iter() {
        close(
            &format!("{controller} iae {axis}"),
            *got,
            f(&v["iae"][axis.id()]),
            CLOSED,
            0.0,
        );
    }
    close_all(
        &format!("{controller} final state"),
        &run.final_state.to_array(),
        &fs(&v["final_state"]),
        CLOSED,
        1e-9,
    );
}

#[wasm_bindgen_test(unsupported = test)]
fn closed_loop_b_pd() {
    closed_loop(include_str!("vectors/closed_loop_B_pd.json"), "pd");
}
#[wasm_bindgen_test(unsupported = test)]
fn closed_loop_b_lqr() {
    closed_loop(include_str!("vectors/closed_loop_B_lqr.json"), "lqr");
}
#[wasm_bindgen_test(unsupported = test)]
fn closed_loop_b_backstepping() {
    closed_loop(
        include_str!("vectors/closed_loop_B_backstepping.json"),
        "backstepping",
    );
}
#[wasm_bindgen_test(unsupported = test)]
fn closed_loop_b_proposed_no_rbf() {
    closed_loop(
        include_str!("vectors/closed_loop_B_proposed_noRBF.json"),
        "proposed-no-rbf",
    );
}
#[wasm_bindgen_test(unsupported = test)]
fn closed_loop_b_proposed() {
    closed_loop(
        include_str!("vectors/closed_loop_B_proposed.json"),
        "proposed",
    );
}

/// The Eq. 42 report of scenario B (proposed, `theory.record`) and the
/// digests of that run (each column's, theory columns included, the run
/// digest and the legacy one, which is the value this file held as `digest`
/// before per-column digests) equal the stored file
/// (rotorlab's own output, not an independent one) bit for bit, natively and
/// under Wasm; `tests/cli.rs` checks the CLI's `run --theory --format json`
/// against the same file, so the CLI and Wasm give the same numbers.
/// Regenerate after an intended change: `ROTORLAB_BLESS=1 cargo test --release --test vectors`.
#[wasm_bindgen_test(unsupported = test)]
fn stability_report_b() {
    let mut cfg = scenarios::config("B", "proposed").unwrap();
    cfg.theory.record = true;
    let run = rotorlab::simulate(&cfg).unwrap();
    let st = rotorlab::sim::stability(&cfg, &run).unwrap();
    let got = serde_json::json!({
        "doc": "rotorlab's Eq. 42 report of scenario B, proposed, theory.record, and the digests of that run: each column's, the run digest and the legacy one (tests/vectors.rs stability_report_b); regenerate with ROTORLAB_BLESS=1 cargo test --release --test vectors",
        "digest": run.digest(),
        "legacy_digest": run.legacy_digest(),
        "columns": run.column_digests().into_iter().map(|(n, d)| (n, d.into())).collect::<serde_json::Map<_, _>>(),
        "stability": serde_json::to_value(&st).unwrap(),
    });
    #[cfg(not(target_arch = "wasm32"))]
    if std::env::var_os("ROTORLAB_BLESS").is_some() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/tests/vectors/stability_B.json"
        );
        std::fs::write(path, serde_json::to_string_pretty(&got).unwrap() + "\n").unwrap();
        return;
    }
    let stored = json(include_str!("vectors/stability_B.json"));
    assert_eq!(got["columns"], stored["columns"], "digest of each column");
    assert_eq!(got["digest"], stored["digest"], "run digest");
    assert_eq!(
        got["legacy_digest"], stored["legacy_digest"],
        "legacy digest of the recorded run"
    );
    assert_eq!(got["stability"], stored["stability"]);
}

/// The random streams of docs/studies.md §1 against `vectors/random.json`,
/// computed by `vectors/random_ref.py` from the published SplitMix64 and
/// xoshiro256++ algorithms: the raw u64 outputs of `seed_from_u64` exactly,
/// the stream seeds and uniforms exactly, the Box–Muller normals to 1e-15
/// (Python's libm against the libm crate), and the draws of a small study.
#[wasm_bindgen_test(unsupported = test)]
fn random_streams_match_reference() {
    use rand_core::{Rng, SeedableRng};
    use rotorlab::random::{draw_stream, Stream};
    let v = json(include_str!("vectors/random.json"));
    let u64s = |v: &Value| -> Vec<u64> {
        v.as_array()
            .unwrap()
            .iter()
            .map(|s| s.as_str().unwrap().parse().unwrap())
            .collect()
    };
    for case in v["raw"].as_array().unwrap() {
        let seed: u64 = case["seed_from_u64"].as_str().unwrap().parse().unwrap();
        let mut g = rand_xoshiro::Xoshiro256PlusPlus::seed_from_u64(seed);
        let got: Vec<u64> = (0..5).map(|_| g.next_u64()).collect();
        assert_eq!(got, u64s(&case["next_u64"]), "seed_from_u64({seed})");
    }
    for case in v["streams"].as_array().unwrap() {
        let (seed, stream) = (
            case["seed"].as_u64().unwrap(),
            case["stream"].as_u64().unwrap(),
        );
        let mut g = Stream::new(seed, stream);
        for (i, u) in fs(&case["uniform"]).into_iter().enumerate() {
            assert_eq!(
                g.uniform().to_bits(),
                u.to_bits(),
                "seed {seed} stream {stream} u{i}"
            );
        }
        for (i, n) in fs(&case["normal_after"]).into_iter().enumerate() {
            close(
                &format!("seed {seed} stream {stream} n{i}"),
                g.normal(),
                n,
                1e-15,
                1e-300,
            );
        }
    }
    // The study of the reference: seed 1, sweep of 3 values (cells 0..2),
    // random = [uniform params.m [0.55, 0.75], normal disturbance.scale
    // [1, 0.2], scale duration [0.1] over 30 s], then a `seed` draw.
    let spec = r#"{
        "scenario": "B", "controllers": ["proposed", "pd"], "set": {"duration": 30},
        "sweep": [{"path": "controller.proposed.gains.z.k1", "values": [1, 2, 3]}],
        "random": [
            {"path": "params.m", "uniform": [0.55, 0.75]},
            {"path": "disturbance.scale", "normal": [1.0, 0.2]},
            {"path": "duration", "scale": [0.1]}
        ],
        "runs": 4, "seed": 1
    }"#;
    let plan = rotorlab::study::Study::from_json(spec)
        .and_then(|s| s.plan(rotorlab::study::PAGE_MAX_RUNS))
        .unwrap();
    for case in v["study_draws"].as_array().unwrap() {
        let (c, k) = (
            case["cell"].as_u64().unwrap(),
            case["draw"].as_u64().unwrap(),
        );
        for j in 0..2 {
            let at = plan.locate(plan.index_of(c, k, j)).unwrap();
            assert_eq!((at.cell, at.draw, at.controller), (c, k, j));
            let drawn = plan.drawn(at);
            for (path, rel) in [
                ("params.m", 0.0),
                ("disturbance.scale", 1e-15),
                ("duration", 0.0),
            ] {
                let (got, want) = (f(&drawn[path]), f(&case[path]));
                if rel == 0.0 {
                    assert_eq!(got.to_bits(), want.to_bits(), "cell {c} draw {k} {path}");
                } else {
                    close(&format!("cell {c} draw {k} {path}"), got, want, rel, 1e-300);
                }
            }
        }
        // The seed draw comes after the 4 u64s those three consume.
        let mut g = Stream::new(1, draw_stream(c, k));
        (0..4).for_each(|_| {
            g.next_u64();
        });
        assert_eq!(
            g.seed53(),
            case["random_seed"].as_u64().unwrap(),
            "cell {c} draw {k} seed"
        );
    }
}
