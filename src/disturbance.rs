//! The time-varying disturbance of Eq. 50.

use crate::axes::PerAxis;
use crate::math;
use serde::{Deserialize, Serialize};

/// `Δ(t) = scale · (bias + amplitude · sin(omega·t))` on each subsystem, as an
/// acceleration (m/s² on x, y, z; rad/s² on φ, θ, ψ). Eq. 50 is the default:
/// biases 0.5, 0.5, 0.5 (x, y, z) and 0.3, 0.5, 1.0 (φ, θ, ψ), amplitude 0.1, ω = 1 rad/s.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Disturbance {
    /// Off means Δ ≡ 0 (the paper's Table 3 run).
    pub enabled: bool,
    /// Multiplies the whole disturbance.
    pub scale: f64,
    /// Constant part per subsystem.
    pub bias: PerAxis<f64>,
    /// Sine amplitude per subsystem.
    pub amplitude: PerAxis<f64>,
    /// Angular frequency of the sine, rad/s.
    pub omega: f64,
}

impl Default for Disturbance {
    fn default() -> Self {
        Self::eq50()
    }
}

impl Disturbance {
    /// Eq. 50.
    pub fn eq50() -> Self {
        Self {
            enabled: true,
            scale: 1.0,
            bias: PerAxis {
                x: 0.5,
                y: 0.5,
                z: 0.5,
                phi: 0.3,
                theta: 0.5,
                psi: 1.0,
            },
            amplitude: PerAxis::all(0.1),
            omega: 1.0,
        }
    }
    /// No disturbance.
    pub fn none() -> Self {
        Self {
            enabled: false,
            ..Self::eq50()
        }
    }
}

/// A disturbance ready to evaluate in the step loop (scale folded in).
#[derive(Clone, Debug)]
pub struct DisturbanceEval {
    on: bool,
    omega: f64,
    /// scale·bias per subsystem.
    bias: PerAxis<f64>,
    /// scale·amplitude per subsystem.
    amp: PerAxis<f64>,
    /// (sin, cos − 1) of ω·dt/2 and ω·dt, for [`DisturbanceEval::stages`].
    half: (f64, f64),
    full: (f64, f64),
}

impl DisturbanceEval {
    /// Prepares `d` for evaluation, with RK4 stages dt apart.
    pub fn new(d: &Disturbance, dt: f64) -> Self {
        Self {
            on: d.enabled && d.scale != 0.0,
            omega: d.omega,
            bias: d.bias.map(|b| d.scale * b),
            amp: d.amplitude.map(|a| d.scale * a),
            half: math::rotation(0.5 * d.omega * dt),
            full: math::rotation(d.omega * dt),
        }
    }

    /// `bias + amp·s` on every subsystem.
    #[inline(always)]
    fn with_sine(&self, s: f64) -> PerAxis<f64> {
        self.bias.zip_with(&self.amp, |b, a| b + a * s)
    }

    /// Δ at the RK4 stage times t, t + dt/2 and t + dt from one sin/cos of ωt:
    /// `sin(ωt + a) = s + (s (cos a − 1) + c sin a)` with the constant rotations
    /// a = ω dt/2 and ω dt (exact algebra; an ulp from evaluating each sine).
    #[inline(always)]
    pub fn stages(&self, t: f64) -> [PerAxis<f64>; 3] {
        if !self.on {
            return [PerAxis::default(); 3];
        }
        let sc = math::sin_cos(self.omega * t);
        [
            sc.0,
            math::rotate(sc, self.half).0,
            math::rotate(sc, self.full).0,
        ]
        .map(|s| self.with_sine(s))
    }

    /// Δ at time t.
    #[inline(always)]
    pub fn at(&self, t: f64) -> PerAxis<f64> {
        if !self.on {
            return PerAxis::default();
        }
        self.with_sine(math::sin(self.omega * t))
    }
}
