//! Controllers. Every controller is the same cascade (Eqs. 6–10, [`cascade`])
//! with a different law on each of the six second-order subsystems
//!
//! ```text
//! ẋ1 = x2,   ẋ2 = f + b·u + Δ
//! ```
//!
//! behind one small trait, [`AxisLaw`].

pub mod antisat;
pub mod backstepping;
pub mod cascade;
pub mod dsc;
pub mod lqr;
pub mod pd;
pub mod rbf;

use crate::model::Range;
use serde::Serialize;

/// A gain a front end offers as a slider, per loop group: its field name in
/// the controller's per-axis gains, a label, a hint and the slider's range on
/// the position loops (x, y, z) and on the attitude loops (φ, θ, ψ). The ranges
/// are for exploring, inside what validation accepts.
#[derive(Clone, Copy, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Tunable {
    /// Field of the per-axis gains struct (`k1`, `kp`, …).
    pub key: &'static str,
    /// Label for people.
    pub label: &'static str,
    /// One line on what it does ("" when the label says it).
    pub hint: &'static str,
    /// Slider range on x, y, z.
    pub pos: (f64, f64),
    /// Slider range on φ, θ, ψ.
    pub att: (f64, f64),
    /// Slider on a log scale.
    pub log: bool,
}

/// What a subsystem law sees at step k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisInput {
    /// Position-like state x1 (m or rad).
    pub x1: f64,
    /// Rate-like state x2.
    pub x2: f64,
    /// Desired x1.
    pub xd: f64,
    /// Desired x1, first derivative.
    pub xd_dot: f64,
    /// Desired x1, second derivative (backstepping only).
    pub xd_ddot: f64,
    /// Known drift f of the subsystem.
    pub f: f64,
    /// Known input gain b of the subsystem.
    pub b: f64,
}

/// What a subsystem law returns at step k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisOutput {
    /// Commanded u (before the actuator limit).
    pub u_cmd: f64,
    /// Applied ū = sat(u).
    pub u: f64,
    /// Anti-saturation state λ used in u (proposed only; else 0).
    pub lam: f64,
    /// RBF disturbance estimate Δ̂ used in u (proposed only; else 0).
    pub dhat: f64,
    /// Filter state a after this step's update (proposed only; else 0).
    pub filter: f64,
}

impl AxisOutput {
    /// The output of a law without internal states: `u_cmd` and its saturation.
    #[inline(always)]
    pub fn unfiltered(u_cmd: f64, limit: &Range) -> Self {
        Self {
            u_cmd,
            u: limit.sat(u_cmd),
            lam: 0.0,
            dhat: 0.0,
            filter: 0.0,
        }
    }
}

/// One subsystem's control law: computes the step-k output, then advances its
/// own states by one step of `dt`.
pub trait AxisLaw {
    /// Output for step k; internal states move on to step k + 1.
    fn step(&mut self, input: &AxisInput, limit: &Range, dt: f64) -> AxisOutput;
    /// ‖θ̂‖ of the RBF weights (0 for laws without them).
    fn weight_norm(&self) -> f64 {
        0.0
    }
}
