//! The plant: Eq. 5 with Table 1 parameters, the actuator limits of Eqs. 45 and 48,
//! and one generic classical RK4 integrator.

mod dynamics;
mod integrator;

pub use dynamics::{derivative, AngleTrig, Inputs, Params, Plant, State, STATE_LEN};
pub use integrator::{rk4_step, Stage};

use serde::{Deserialize, Serialize};

/// A closed interval `[min, max]`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Range {
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

impl Range {
    /// `[min, max]`.
    pub const fn new(min: f64, max: f64) -> Self {
        Self { min, max }
    }
    /// `[-a, a]`.
    pub const fn symmetric(a: f64) -> Self {
        Self { min: -a, max: a }
    }
    /// sat(u) of Eq. 26: `u` clamped into the range (NaN stays NaN).
    #[inline(always)]
    pub fn sat(&self, u: f64) -> f64 {
        u.clamp(self.min, self.max)
    }
}

/// Actuator limits, applied to the plant input of every controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Limits {
    /// Thrust U1, N (Eq. 45: 0 ≤ U1 ≤ 107).
    pub u1: Range,
    /// Roll torque U2, N·m (Eq. 45: |U2| ≤ 6).
    pub u2: Range,
    /// Pitch torque U3, N·m (Eq. 45: |U3| ≤ 6).
    pub u3: Range,
    /// Yaw torque U4, N·m (Eq. 45: |U4| ≤ 1.28).
    pub u4: Range,
    /// Virtual inputs Ux, Uy, dimensionless (Eq. 48 prints ±1.32; Eq. 47 implies 0.661).
    pub uxy: Range,
    /// Clamp on the desired roll and pitch from Eq. 7, degrees (30).
    pub tilt_command_deg: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            u1: Range::new(0.0, 107.0),
            u2: Range::symmetric(6.0),
            u3: Range::symmetric(6.0),
            u4: Range::symmetric(1.28),
            uxy: Range::symmetric(1.32),
            tilt_command_deg: 30.0,
        }
    }
}
