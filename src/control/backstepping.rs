//! The backstepping baseline: Table 2's k1, k2 without the filter, RBF or λ.

use super::dsc::DscGains;
use super::{AxisInput, AxisLaw, AxisOutput, Controller, Tunable};
use crate::axes::PerAxis;
use crate::error::rules::{per_axis, positive, R};
use crate::error::ConfigError;
use crate::model::Range;
use serde::{Deserialize, Serialize};

/// Backstepping gains of one subsystem.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct BacksteppingGains {
    /// First surface gain k1.
    pub k1: f64,
    /// Second surface gain k2.
    pub k2: f64,
}

impl Default for BacksteppingGains {
    fn default() -> Self {
        Self::POSITION
    }
}

impl BacksteppingGains {
    /// Table 2, x, y, z.
    pub const POSITION: Self = Self { k1: 1.2, k2: 4.0 };
    /// Table 2, φ, θ, ψ.
    pub const ATTITUDE: Self = Self { k1: 10.0, k2: 10.0 };
    /// The gains a front end offers as sliders: Table 2's k1 and k2, as in
    /// the proposed controller.
    pub const TUNING: &'static [Tunable] = DscGains::TUNING.split_at(2).0;
}

/// The backstepping baseline of docs/model.md §4 (Table 2's k1, k2; no filter, RBF or λ).
#[derive(Clone, Copy, Debug)]
pub struct BacksteppingAxis {
    gains: BacksteppingGains,
}

impl BacksteppingAxis {
    /// A backstepping law with the given gains.
    pub fn new(gains: BacksteppingGains) -> Self {
        Self { gains }
    }
}

impl AxisLaw for BacksteppingAxis {
    /// ```text
    /// z1 = x1 − xd,  x̄2 = −k1 z1 + ẋd            (Eq. 15, no filter)
    /// x̄2' = −k1 (x2 − ẋd) + ẍd,  z2 = x2 − x̄2
    /// u = (−f + x̄2' − k2 z2 − z1)/b
    /// ```
    #[inline]
    fn step(&mut self, i: &AxisInput, limit: &Range, _dt: f64) -> AxisOutput {
        let (k1, k2) = (self.gains.k1, self.gains.k2);
        let z1 = i.x1 - i.xd;
        let xbar2 = -k1 * z1 + i.xd_dot;
        let xbar2_dot = -k1 * (i.x2 - i.xd_dot) + i.xd_ddot;
        let z2 = i.x2 - xbar2;
        let u_cmd = (-i.f + xbar2_dot - k2 * z2 - z1) / i.b;
        AxisOutput::unfiltered(u_cmd, limit)
    }
}

/// Settings of the backstepping baseline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct BacksteppingConfig {
    /// (k1, k2) per loop.
    pub gains: PerAxis<BacksteppingGains>,
}

impl Default for BacksteppingConfig {
    fn default() -> Self {
        Self {
            gains: PerAxis::split(BacksteppingGains::POSITION, BacksteppingGains::ATTITUDE),
        }
    }
}

impl Controller for BacksteppingConfig {
    const ID: &'static str = "backstepping";
    const TITLE: &'static str = "Backstepping";
    const GAINS_PATH: &'static str = "controller.backstepping.gains";
    const TUNING: &'static [Tunable] = BacksteppingGains::TUNING;
    type Law = BacksteppingAxis;

    fn laws(&self) -> Result<PerAxis<BacksteppingAxis>, ConfigError> {
        Ok(self.gains.map(|g| BacksteppingAxis::new(*g)))
    }

    fn validate(&self, path: &str, _dt: f64) -> R {
        per_axis(&format!("{path}.gains"), &self.gains, |p, gains| {
            positive(&format!("{p}.k1"), gains.k1, 1e4)?;
            positive(&format!("{p}.k2"), gains.k2, 1e4)
        })
    }
}
