//! The PID baseline: the PD law of each loop plus the integral of the tracking
//! error, with anti-windup by conditional integration. This is the shape of
//! the cascades flight stacks fly, and the answer a control engineer gives to a
//! constant disturbance bias; the paper compares against no controller with
//! integral action.

use super::pd::PdGains;
use super::{AxisInput, AxisLaw, AxisOutput, Controller, Tunable};
use crate::axes::{Axis, PerAxis};
use crate::error::rules::{per_axis, within, R};
use crate::error::ConfigError;
use crate::model::Range;
use serde::{Deserialize, Serialize};

/// Proportional, integral and derivative gains of one subsystem.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct PidGains {
    /// Proportional gain kp (1/s²).
    pub kp: f64,
    /// Integral gain ki (1/s³).
    pub ki: f64,
    /// Derivative gain kd (1/s), on the measured rate.
    pub kd: f64,
}

impl Default for PidGains {
    fn default() -> Self {
        Self::TUNED_XY
    }
}

impl PidGains {
    /// The preset on x and y: what `rotorlab fair` (budget 160, seed 0,
    /// docs/fair.md §3) found, starting from [`PidGains::FAIR_START_POSITION`].
    pub const TUNED_XY: Self = Self {
        kp: 3.642915434597614,
        ki: 2.6359887462202143,
        kd: 1.908609060427345,
    };
    /// The preset on z (the same tune).
    pub const TUNED_Z: Self = Self {
        kp: 11.363298944839862,
        ki: 0.2286673248293189,
        kd: 5.895959795951921,
    };
    /// The preset on φ and θ (the same tune).
    pub const TUNED_TILT: Self = Self {
        kp: 157.02778851092188,
        ki: 20.05265778152571,
        kd: 45.743262207783104,
    };
    /// The preset on ψ (the same tune).
    pub const TUNED_YAW: Self = Self {
        kp: 23.050628656595144,
        ki: 29.773522642002895,
        kd: 24.40585561939138,
    };
    /// Where the fair comparison's tuner starts PID on x, y, z (docs/fair.md
    /// §3): PD's (kp, kd) with ki = 0.5, whatever the preset, so that PID's
    /// preset, which that tuner gave, earns it no second budget.
    pub const FAIR_START_POSITION: Self = Self::with_pd(PdGains::POSITION, 0.5);
    /// The same on φ, θ, ψ: PD's (kp, kd) with ki = 5.
    pub const FAIR_START_ATTITUDE: Self = Self::with_pd(PdGains::ATTITUDE, 5.0);

    /// PD gains with an integral gain.
    pub const fn with_pd(pd: PdGains, ki: f64) -> Self {
        Self {
            kp: pd.kp,
            ki,
            kd: pd.kd,
        }
    }

    /// The gains a front end offers as sliders.
    pub const TUNING: &'static [Tunable] = &[
        PdGains::TUNING[0],
        Tunable {
            key: "ki",
            label: "ki",
            hint: "integral gain: removes a constant offset",
            pos: (0.0, 20.0),
            att: (0.0, 200.0),
            log: false,
        },
        PdGains::TUNING[1],
    ];
}

/// PID with conditional integration on one subsystem (e = xd − x1):
///
/// ```text
/// v = kp e + ki I + kd (ẋd − x2),   u = (v − f)/b on z (gravity feed-forward), v/b elsewhere
/// I ← I + dt e   unless ū ≠ u and ki e/b pushes u further past the limit it is at
/// ```
///
/// The derivative acts on the measured rate x2 against the reference's own
/// rate ẋd (no derivative of a jump in the error). Conditional integration
/// (Åström & Hägglund, *Advanced PID Control*, 2006, §6.5) holds I while the
/// loop's input is saturated in the direction the error pushes it; with
/// ki = 0 the law is PD's to the bit.
#[derive(Clone, Copy, Debug)]
pub struct PidAxis {
    gains: PidGains,
    cancel_drift: bool,
    /// I = ∫ e dt, before this step's update.
    integral: f64,
}

impl PidAxis {
    /// A PID law from rest (I = 0); `cancel_drift` adds the −f feed-forward
    /// (true on the z loop only, as in PD).
    pub fn new(gains: PidGains, cancel_drift: bool) -> Self {
        Self {
            gains,
            cancel_drift,
            integral: 0.0,
        }
    }
}

impl AxisLaw for PidAxis {
    #[inline]
    fn step(&mut self, i: &AxisInput, limit: &Range, dt: f64) -> AxisOutput {
        let g = &self.gains;
        let e = i.xd - i.x1;
        let v = g.kp * e + g.kd * (i.xd_dot - i.x2) + g.ki * self.integral;
        let v = if self.cancel_drift { v - i.f } else { v };
        let out = AxisOutput::unfiltered(v / i.b, limit);
        let push = g.ki * e / i.b;
        let winding =
            (out.u_cmd > limit.max && push > 0.0) || (out.u_cmd < limit.min && push < 0.0);
        if !winding {
            self.integral += dt * e;
        }
        out
    }

    fn integral(&self) -> f64 {
        self.integral
    }
}

/// Settings of the PID baseline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct PidConfig {
    /// (kp, ki, kd) per loop.
    pub gains: PerAxis<PidGains>,
}

impl Default for PidConfig {
    fn default() -> Self {
        Self {
            gains: PerAxis {
                x: PidGains::TUNED_XY,
                y: PidGains::TUNED_XY,
                z: PidGains::TUNED_Z,
                phi: PidGains::TUNED_TILT,
                theta: PidGains::TUNED_TILT,
                psi: PidGains::TUNED_YAW,
            },
        }
    }
}

impl Controller for PidConfig {
    const ID: &'static str = "pid";
    const TITLE: &'static str = "PID (conditional integration)";
    const GAINS_PATH: &'static str = "controller.pid.gains";
    const TUNING: &'static [Tunable] = PidGains::TUNING;
    type Law = PidAxis;

    fn laws(&self) -> Result<PerAxis<PidAxis>, ConfigError> {
        Ok(PerAxis::from_fn(|a| {
            PidAxis::new(self.gains[a], a == Axis::Z)
        }))
    }

    fn validate(&self, path: &str, _dt: f64) -> R {
        per_axis(&format!("{path}.gains"), &self.gains, |p, gains| {
            within(&format!("{p}.kp"), gains.kp, 0.0, 1e5)?;
            within(&format!("{p}.ki"), gains.ki, 0.0, 1e5)?;
            within(&format!("{p}.kd"), gains.kd, 0.0, 1e4)
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn input(x1: f64, xd: f64) -> AxisInput {
        AxisInput {
            x1,
            x2: 0.0,
            xd,
            xd_dot: 0.0,
            xd_ddot: 0.0,
            f: 0.0,
            b: 1.0,
        }
    }

    /// The integral grows by dt·e while the input is inside its limit, is
    /// held while the input is saturated and the error pushes further into
    /// the limit, and moves again once the error pushes back out.
    #[test]
    fn conditional_integration() {
        let g = PidGains {
            kp: 1.0,
            ki: 2.0,
            kd: 0.0,
        };
        let mut law = PidAxis::new(g, false);
        let wide = Range::new(-100.0, 100.0);
        let out = law.step(&input(0.0, 1.0), &wide, 0.1);
        assert_eq!((out.u_cmd, law.integral()), (1.0, 0.1));
        let out = law.step(&input(0.0, 1.0), &wide, 0.1);
        assert_eq!((out.u_cmd, law.integral()), (1.0 + 2.0 * 0.1, 0.1 + 0.1));
        // Saturated high with e > 0: held.
        let tight = Range::new(-0.5, 0.5);
        let held = law.integral();
        for _ in 0..2 {
            let out = law.step(&input(0.0, 1.0), &tight, 0.1);
            assert!(out.u_cmd > tight.max);
            assert_eq!(law.integral(), held);
        }
        // Saturated high again (above −5), but e = −1 pulls the input back
        // down: it integrates.
        let low = Range::new(-10.0, -5.0);
        let out = law.step(&input(2.0, 1.0), &low, 0.1);
        assert!(out.u_cmd > low.max);
        assert_eq!(law.integral(), held - 0.1);
    }

    /// With ki = 0 the law gives PD's output for the same gains.
    #[test]
    fn without_integral_it_is_pd() {
        let pd = PdGains { kp: 3.0, kd: 1.5 };
        let mut pid = PidAxis::new(PidGains::with_pd(pd, 0.0), true);
        let mut pd_law = super::super::pd::PdAxis::new(pd, true);
        let limit = Range::new(0.0, 10.0);
        for k in 0..50 {
            let i = AxisInput {
                x1: crate::math::sin(k as f64 * 0.3),
                x2: crate::math::cos(k as f64 * 0.7),
                xd: 0.2,
                xd_dot: 0.1,
                xd_ddot: 0.0,
                f: -9.81,
                b: 1.5,
            };
            let (a, b) = (pid.step(&i, &limit, 1e-3), pd_law.step(&i, &limit, 1e-3));
            assert_eq!((a.u_cmd, a.u), (b.u_cmd, b.u), "step {k}");
        }
    }
}
