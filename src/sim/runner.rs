//! The step loop: sample, control, record, integrate, check.

use super::config::{ControllerKind, SimConfig};
use super::trace::{Fnv64, Trace, COLUMNS};
use super::validate::validate;
use crate::axes::PerAxis;
use crate::control::backstepping::BacksteppingAxis;
use crate::control::cascade::Cascade;
use crate::control::dsc::{DscAxis, DscOptions};
use crate::control::lqr;
use crate::control::pd::PdAxis;
use crate::control::rbf::RbfBasis;
use crate::control::AxisLaw;
use crate::disturbance::DisturbanceEval;
use crate::error::ConfigError;
use crate::math;
use crate::metrics::{Accumulator, Metrics};
use crate::model::{Plant, State, STATE_LEN};
use crate::reference::ReferenceEval;
use serde::Serialize;

/// Why and when a run stopped early.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct Divergence {
    /// Time at which the bad value appeared, s.
    pub t: f64,
    /// Step index at which it appeared.
    pub step: u64,
    /// What went wrong, in words.
    pub reason: String,
}

/// Everything one simulation produces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunResult {
    /// Tracking and effort metrics.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// `None`, or when and why the run stopped.
    pub diverged: Option<Divergence>,
    /// State after the last simulated step.
    pub final_state: State,
    /// Recorded columns.
    pub trace: Trace,
}

impl RunResult {
    /// A digest of every trace sample's exact bits (with the column names) and
    /// the final state: equal digests mean bit-identical runs.
    pub fn digest(&self) -> String {
        let mut h = Fnv64::default();
        for (name, col) in self.trace.names().iter().zip(self.trace.columns()) {
            h.bytes(name.as_bytes());
            col.iter().for_each(|v| h.f64(*v));
        }
        self.final_state.to_array().iter().for_each(|v| h.f64(*v));
        h.hex()
    }
}

/// Validates `cfg` and runs it.
pub fn simulate(cfg: &SimConfig) -> Result<RunResult, ConfigError> {
    validate(cfg)?;
    let c = &cfg.controller;
    let laws_err = |axis: &str, e: lqr::RiccatiError| {
        ConfigError::invalid(
            format!("controller.lqr.weights.{axis}"),
            "(weights)",
            e.to_string(),
        )
    };
    Ok(match c.kind {
        ControllerKind::Proposed => {
            let p = &c.proposed;
            let opts = DscOptions {
                rbf: p.rbf,
                anti_saturation: p.anti_saturation,
                filter_start: p.filter_start,
                lambda_jump: p.lambda_jump,
                epsilon: p.epsilon,
            };
            let basis = RbfBasis::new(&p.rbf_centres, p.rbf_width);
            let laws = p
                .gains
                .as_array()
                .map(|g| DscAxis::new(*g, opts, basis.clone()));
            run(cfg, Cascade::new(laws, &cfg.cascade, &cfg.limits), p.rbf)
        }
        ControllerKind::Pd => {
            let g = &c.pd.gains;
            run(
                cfg,
                Cascade::new(pd_laws(&g.map(|g| *g)), &cfg.cascade, &cfg.limits),
                false,
            )
        }
        ControllerKind::Lqr => {
            let mut gains = Vec::with_capacity(6);
            for (axis, w) in c.lqr.weights.iter() {
                gains.push(lqr::double_integrator_gains(w).map_err(|e| laws_err(axis, e))?);
            }
            let g = PerAxis::from_fn(|i| gains[i]);
            run(
                cfg,
                Cascade::new(pd_laws(&g), &cfg.cascade, &cfg.limits),
                false,
            )
        }
        ControllerKind::Backstepping => {
            let laws = c
                .backstepping
                .gains
                .as_array()
                .map(|g| BacksteppingAxis::new(*g));
            run(cfg, Cascade::new(laws, &cfg.cascade, &cfg.limits), false)
        }
    })
}

/// PD laws per loop; only the z loop feeds gravity forward.
fn pd_laws(g: &PerAxis<crate::control::pd::PdGains>) -> [PdAxis; 6] {
    let mut i = 0;
    g.as_array().map(|g| {
        i += 1;
        PdAxis::new(*g, i == 3)
    })
}

/// Divergence check on the state after a step: a few comparisons when all is
/// well (every step), the message only when something is not.
#[inline(always)]
fn check_state(s: &[f64; STATE_LEN], max_tilt: f64, max_pos: f64) -> Option<String> {
    // v·0 is ±0 for finite v and NaN otherwise, so the sum is 0 only when
    // every state is finite.
    let finite = s.iter().fold(0.0, |acc, v| acc + v * 0.0) == 0.0;
    let within = |v: f64, bound: f64| v.abs() <= bound;
    if finite
        && within(s[0], max_tilt)
        && within(s[1], max_tilt)
        && within(s[3], max_pos)
        && within(s[4], max_pos)
        && within(s[5], max_pos)
    {
        return None;
    }
    divergence_reason(s, max_tilt, max_pos)
}

/// What [`check_state`] found, in words.
#[cold]
#[inline(never)]
fn divergence_reason(s: &[f64; STATE_LEN], max_tilt: f64, max_pos: f64) -> Option<String> {
    let names = State::names();
    if let Some(i) = s.iter().position(|v| !v.is_finite()) {
        return Some(format!("state {} became non-finite ({})", names[i], s[i]));
    }
    for i in 0..2 {
        if s[i].abs() > max_tilt {
            return Some(format!(
                "|{}| = {:.4} rad ({:.1}°) passed the divergence bound of {:.1}°",
                names[i],
                s[i].abs(),
                s[i].abs().to_degrees(),
                max_tilt.to_degrees()
            ));
        }
    }
    for i in 3..6 {
        if s[i].abs() > max_pos {
            return Some(format!(
                "|{}| = {:.4e} m passed the divergence bound of {:.1e} m",
                names[i],
                s[i].abs(),
                max_pos
            ));
        }
    }
    None
}

fn run<L: AxisLaw>(cfg: &SimConfig, mut cascade: Cascade<L>, with_rbf: bool) -> RunResult {
    let n = cfg.steps();
    let dt = cfg.dt;
    let every = cfg.record_every;
    let mut until_record = 0u32;
    let (p, lim) = (&cfg.params, &cfg.limits);
    let refs = ReferenceEval::new(&cfg.reference);
    let dist = DisturbanceEval::new(&cfg.disturbance, dt);
    let plant = Plant::new(p);
    let max_tilt = math::deg2rad(cfg.divergence.max_tilt_deg);
    let max_pos = cfg.divergence.max_position;

    let mut s = cfg.initial_state.to_array();
    let mut rows = Vec::with_capacity(cfg.trace_rows() as usize * COLUMNS);
    let mut acc = Accumulator::default();
    let mut diverged = None;

    for k in 0..n {
        let t = k as f64 * dt;
        let st = State::from_array(&s);
        let trig = plant.trig(&s);
        let r = refs.at(t);
        let record = until_record == 0;
        until_record = if record { every - 1 } else { until_record - 1 };
        let norms = if record {
            cascade.weight_norms()
        } else {
            [0.0; 6]
        };
        let out = cascade.step(&st, &trig, &r, &plant, lim, dt);
        // Δ at t, t + dt/2, t + dt for RK4; the first is also recorded.
        let d = dist.stages(t);
        let d0 = d[0];
        // Δ in loop order x, y, z, φ, θ, ψ
        let d_axis = [d0[3], d0[4], d0[5], d0[0], d0[1], d0[2]];
        let (a, c) = (&out.applied, &out.commanded);
        let cmd = [c.u1, c.u2, c.u3, c.u4, out.uxy_cmd.0, out.uxy_cmd.1];
        let applied = [a.u1, a.u2, a.u3, a.u4, out.uxy.0, out.uxy.1];
        let cm = &out.commands;
        let desired = [r[0].r, r[1].r, r[2].r, cm.phi_d.r, cm.theta_d.r, cm.psi_d.r];
        let actual = [st.x, st.y, st.z, st.phi, st.theta, st.psi];
        let e: [f64; 6] = core::array::from_fn(|i| actual[i] - desired[i]);
        let est: [f64; 6] = core::array::from_fn(|i| out.loops[i].dhat - d_axis[i]);
        // A non-finite command stops the run before it is recorded or applied.
        if let Some(i) = (0..6).find(|&i| !cmd[i].is_finite() || !applied[i].is_finite()) {
            let names = ["u1", "u2", "u3", "u4", "ux", "uy"];
            diverged = Some(Divergence {
                t,
                step: k,
                reason: format!(
                    "controller output {} became non-finite (commanded {})",
                    names[i], cmd[i]
                ),
            });
            break;
        }
        acc.add(t, &e, &cmd, &applied, &est);

        if record {
            let mut row = [0.0; COLUMNS];
            row[0] = t;
            row[1..7].copy_from_slice(&actual);
            row[7..13].copy_from_slice(&[
                st.x_dot,
                st.y_dot,
                st.z_dot,
                st.phi_dot,
                st.theta_dot,
                st.psi_dot,
            ]);
            row[13..19].copy_from_slice(&desired);
            row[19] = cm.phi_d.dr;
            row[20] = cm.theta_d.dr;
            for i in 0..6 {
                let l = &out.loops[i];
                row[21 + 2 * i] = cmd[i];
                row[22 + 2 * i] = applied[i];
                row[33 + i] = l.lam;
                row[39 + i] = l.dhat;
                row[45 + i] = d_axis[i];
                row[51 + i] = norms[i];
                row[57 + i] = l.filter;
            }
            rows.extend_from_slice(&row);
        }

        s = plant.rk4_step(&s, &trig, &out.applied, &d, t, dt);
        if let Some(reason) = check_state(&s, max_tilt, max_pos) {
            diverged = Some(Divergence {
                t: (k + 1) as f64 * dt,
                step: k + 1,
                reason,
            });
            break;
        }
    }

    RunResult {
        metrics: acc.finish(dt, with_rbf),
        diverged,
        final_state: State::from_array(&s),
        trace: Trace::from_rows(&rows),
    }
}
