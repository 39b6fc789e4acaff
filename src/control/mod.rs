//! Controllers. Every controller is the same cascade (Eqs. 6–10, [`cascade`])
//! with a different law on each of the six second-order subsystems
//!
//! ```text
//! ẋ1 = x2,   ẋ2 = f + b·u + Δ
//! ```
//!
//! behind one small trait, [`AxisLaw`].
//!
//! This module is also the register of controllers: [`ControllerKind`] names
//! them, [`ControllerConfig`] holds every controller's settings side by side,
//! and each settings type implements [`Controller`] (its laws and its
//! validation) in the controller's own file. Adding a controller is that
//! file, the match arms here, and its preset in `scenarios.rs`.

pub mod antisat;
pub mod backstepping;
pub mod cascade;
pub mod dsc;
pub mod lqr;
pub mod pd;
pub mod rbf;

pub use backstepping::BacksteppingConfig;
pub use dsc::ProposedConfig;
pub use lqr::LqrConfig;
pub use pd::PdConfig;

use crate::axes::PerAxis;
use crate::error::rules::R;
use crate::error::ConfigError;
use crate::model::Range;
use backstepping::BacksteppingGains;
use dsc::DscGains;
use lqr::LqrWeights;
use pd::PdGains;
use serde::{Deserialize, Serialize};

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

impl Tunable {
    /// A gain on a log-scale slider.
    pub const fn log(
        key: &'static str,
        label: &'static str,
        hint: &'static str,
        pos: (f64, f64),
        att: (f64, f64),
    ) -> Self {
        Self {
            key,
            label,
            hint,
            pos,
            att,
            log: true,
        }
    }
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
    /// Appends θ̂ of the RBF weights in neuron order (nothing for laws without them).
    fn weights_into(&self, _out: &mut Vec<f64>) {}
    /// True when the law estimates the disturbance (its Δ̂ is then scored
    /// against the true Δ in the metrics).
    fn estimates_disturbance(&self) -> bool {
        false
    }
}

/// A controller's settings: the laws they give on the six loops, and the
/// rules they must satisfy.
pub trait Controller {
    /// The law on one loop.
    type Law: AxisLaw;
    /// The six laws, ready for the first step (the settings are valid).
    fn laws(&self) -> Result<PerAxis<Self::Law>, ConfigError>;
    /// Every rule of these settings; `path` is where they sit (`controller.pd`).
    fn validate(&self, path: &str, dt: f64) -> R;
}

/// Something done with a controller's six laws, whatever their type (the
/// step loop is generic over the law, so that each law's code is inlined).
pub trait WithLaws {
    /// What it gives.
    type Output;
    /// Does it.
    fn with<L: AxisLaw>(self, laws: PerAxis<L>) -> Self::Output;
}

/// Which law runs on the six subsystems.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// DSC + RBF + anti-saturation (Eqs. 11–28); RBF and λ can be switched off.
    #[default]
    Proposed,
    /// PD.
    Pd,
    /// LQR on each double integrator.
    Lqr,
    /// Backstepping.
    Backstepping,
}

impl ControllerKind {
    /// Every kind, in the order front ends list their settings.
    pub const ALL: [ControllerKind; 4] = [
        ControllerKind::Proposed,
        ControllerKind::Pd,
        ControllerKind::Lqr,
        ControllerKind::Backstepping,
    ];

    /// The id in configs (`controller.kind`) and the key of its settings.
    pub const fn id(self) -> &'static str {
        match self {
            ControllerKind::Proposed => "proposed",
            ControllerKind::Pd => "pd",
            ControllerKind::Lqr => "lqr",
            ControllerKind::Backstepping => "backstepping",
        }
    }

    /// A title for its settings panel.
    pub const fn title(self) -> &'static str {
        match self {
            ControllerKind::Proposed => "Proposed controller (DSC + RBF + anti-saturation)",
            ControllerKind::Pd => "PD",
            ControllerKind::Lqr => "LQR",
            ControllerKind::Backstepping => "Backstepping",
        }
    }

    /// Dotted path of its per-axis gains in the config.
    pub const fn gains_path(self) -> &'static str {
        match self {
            ControllerKind::Proposed => "controller.proposed.gains",
            ControllerKind::Pd => "controller.pd.gains",
            ControllerKind::Lqr => "controller.lqr.weights",
            ControllerKind::Backstepping => "controller.backstepping.gains",
        }
    }

    /// The gains a front end offers as sliders.
    pub const fn tuning(self) -> &'static [Tunable] {
        match self {
            ControllerKind::Proposed => DscGains::TUNING,
            ControllerKind::Pd => PdGains::TUNING,
            ControllerKind::Lqr => LqrWeights::TUNING,
            ControllerKind::Backstepping => BacksteppingGains::TUNING,
        }
    }
}

/// The controller to run, with the settings of every controller kept side by
/// side, so switching `kind` (or overlaying several controllers on one run)
/// keeps each one's settings.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct ControllerConfig {
    /// Which controller runs.
    pub kind: ControllerKind,
    /// The proposed controller.
    pub proposed: ProposedConfig,
    /// PD.
    pub pd: PdConfig,
    /// LQR.
    pub lqr: LqrConfig,
    /// Backstepping.
    pub backstepping: BacksteppingConfig,
}

impl ControllerConfig {
    /// Checks every controller's settings, not only the one that runs, so a
    /// config stays valid when `kind` changes.
    pub fn validate(&self, dt: f64) -> R {
        for k in ControllerKind::ALL {
            let path = format!("controller.{}", k.id());
            match k {
                ControllerKind::Proposed => self.proposed.validate(&path, dt),
                ControllerKind::Pd => self.pd.validate(&path, dt),
                ControllerKind::Lqr => self.lqr.validate(&path, dt),
                ControllerKind::Backstepping => self.backstepping.validate(&path, dt),
            }?;
        }
        Ok(())
    }

    /// Builds the laws of the controller that runs and hands them to `user`.
    pub fn with_laws<U: WithLaws>(&self, user: U) -> Result<U::Output, ConfigError> {
        Ok(match self.kind {
            ControllerKind::Proposed => user.with(self.proposed.laws()?),
            ControllerKind::Pd => user.with(self.pd.laws()?),
            ControllerKind::Lqr => user.with(self.lqr.laws()?),
            ControllerKind::Backstepping => user.with(self.backstepping.laws()?),
        })
    }
}
