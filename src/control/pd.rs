//! The PD baseline (also the law LQR uses with its Riccati gains).

use super::{AxisInput, AxisLaw, AxisOutput, Controller, Tunable};
use crate::axes::{Axis, PerAxis};
use crate::error::rules::{per_axis, within, R};
use crate::error::ConfigError;
use crate::model::Range;
use serde::{Deserialize, Serialize};

/// Proportional and derivative gains of one subsystem.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct PdGains {
    /// Proportional gain kp (1/s²).
    pub kp: f64,
    /// Derivative gain kd (1/s).
    pub kd: f64,
}

impl Default for PdGains {
    fn default() -> Self {
        Self::POSITION
    }
}

impl PdGains {
    /// Defaults for x, y, z: (2, 3), as the paper's Table 4 − Table 3 offsets imply.
    pub const POSITION: Self = Self { kp: 2.0, kd: 3.0 };
    /// Defaults for φ, θ, ψ: (25, 10).
    pub const ATTITUDE: Self = Self { kp: 25.0, kd: 10.0 };
    /// The gains a front end offers as sliders.
    pub const TUNING: &'static [Tunable] = &[
        Tunable::log("kp", "kp", "", (0.1, 50.0), (1.0, 500.0)),
        Tunable::log("kd", "kd", "", (0.1, 50.0), (0.5, 200.0)),
    ];
}

/// The PD baseline of docs/model.md §4: `v = kp (xd − x1) + kd (ẋd − x2)`, `u = (v − f)/b` on the z loop (gravity
/// feed-forward, f = −g) and `u = v/b` elsewhere (no model cancellation).
#[derive(Clone, Copy, Debug)]
pub struct PdAxis {
    gains: PdGains,
    cancel_drift: bool,
}

impl PdAxis {
    /// A PD law; `cancel_drift` adds the −f feed-forward (true on the z loop only).
    pub fn new(gains: PdGains, cancel_drift: bool) -> Self {
        Self {
            gains,
            cancel_drift,
        }
    }
}

impl AxisLaw for PdAxis {
    #[inline]
    fn step(&mut self, i: &AxisInput, limit: &Range, _dt: f64) -> AxisOutput {
        let v = self.gains.kp * (i.xd - i.x1) + self.gains.kd * (i.xd_dot - i.x2);
        let v = if self.cancel_drift { v - i.f } else { v };
        let u_cmd = v / i.b;
        AxisOutput::unfiltered(u_cmd, limit)
    }
}

/// Settings of the PD baseline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct PdConfig {
    /// (kp, kd) per loop.
    pub gains: PerAxis<PdGains>,
}

impl Default for PdConfig {
    fn default() -> Self {
        Self {
            gains: PerAxis::split(PdGains::POSITION, PdGains::ATTITUDE),
        }
    }
}

impl Controller for PdConfig {
    const ID: &'static str = "pd";
    const TITLE: &'static str = "PD";
    const GAINS_PATH: &'static str = "controller.pd.gains";
    const TUNING: &'static [Tunable] = PdGains::TUNING;
    type Law = PdAxis;

    fn laws(&self) -> Result<PerAxis<PdAxis>, ConfigError> {
        Ok(pd_laws(&self.gains))
    }

    fn validate(&self, path: &str, _dt: f64) -> R {
        per_axis(&format!("{path}.gains"), &self.gains, |p, gains| {
            within(&format!("{p}.kp"), gains.kp, 0.0, 1e5)?;
            within(&format!("{p}.kd"), gains.kd, 0.0, 1e4)
        })
    }
}

/// PD laws per loop; only the z loop feeds gravity forward (PD and LQR alike).
pub fn pd_laws(g: &PerAxis<PdGains>) -> PerAxis<PdAxis> {
    PerAxis::from_fn(|a| PdAxis::new(g[a], a == Axis::Z))
}
