//! LQR gains for each subsystem's double integrator, from the continuous
//! algebraic Riccati equation solved in code.

use super::pd::{pd_laws, PdAxis, PdGains};
use super::{Controller, Tunable};
use crate::axes::PerAxis;
use crate::error::rules::{per_axis, positive, within, R};
use crate::error::ConfigError;
use crate::math;
use nalgebra::{Matrix2, Matrix4, Vector2};
use serde::{Deserialize, Serialize};

/// Weights of one subsystem's LQR: Q = diag(q_pos, q_vel), R = r.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct LqrWeights {
    /// `Q[0,0]`, weight on the tracking error (> 0).
    pub q_pos: f64,
    /// `Q[1,1]`, weight on the rate error (≥ 0).
    pub q_vel: f64,
    /// R, weight on the input (> 0).
    pub r: f64,
}

impl Default for LqrWeights {
    fn default() -> Self {
        Self::POSITION
    }
}

impl LqrWeights {
    /// Position loops: Q = diag(4, 1), R = 1 → K = [2, 2.2361].
    pub const POSITION: Self = Self {
        q_pos: 4.0,
        q_vel: 1.0,
        r: 1.0,
    };
    /// Attitude loops: Q = diag(1000, 1), R = 1 → K = [31.623, 8.0153].
    pub const ATTITUDE: Self = Self {
        q_pos: 1000.0,
        q_vel: 1.0,
        r: 1.0,
    };
    /// The weights a front end offers as sliders.
    pub const TUNING: &'static [Tunable] = &[
        Tunable::log(
            "q_pos",
            "q_pos",
            "Q = diag(q_pos, q_vel)",
            (0.01, 1000.0),
            (1.0, 1e6),
        ),
        Tunable::log("r", "R", "", (0.01, 100.0), (0.01, 100.0)),
    ];
}

/// Why the Riccati solver failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{0}")]
pub struct RiccatiError(pub &'static str);

/// Solves `AᵀP + PA − PBR⁻¹BᵀP + Q = 0` for the stabilising P (2 states, 1 input)
/// with the matrix sign function of the Hamiltonian
/// `H = [[A, −BR⁻¹Bᵀ], [−Q, −Aᵀ]]` (Newton iteration with determinant scaling),
/// then `[W12; W22 + I] P = −[W11 + I; W21]` in the least-squares sense.
pub fn care(
    a: &Matrix2<f64>,
    b: &Vector2<f64>,
    q: &Matrix2<f64>,
    r: f64,
) -> Result<Matrix2<f64>, RiccatiError> {
    if r.is_nan() || r <= 0.0 {
        return Err(RiccatiError("R must be positive"));
    }
    let b_rinv_bt = b * b.transpose() / r;
    let mut h = Matrix4::zeros();
    h.fixed_view_mut::<2, 2>(0, 0).copy_from(a);
    h.fixed_view_mut::<2, 2>(0, 2).copy_from(&(-b_rinv_bt));
    h.fixed_view_mut::<2, 2>(2, 0).copy_from(&(-q));
    h.fixed_view_mut::<2, 2>(2, 2).copy_from(&(-a.transpose()));
    let mut z = h;
    let mut converged = false;
    for _ in 0..100 {
        let zi = z.try_inverse().ok_or(RiccatiError(
            "the Hamiltonian has eigenvalues on the imaginary axis",
        ))?;
        let det = z.determinant().abs();
        let c = if det > 0.0 && det.is_finite() {
            math::pow(det, -0.25)
        } else {
            1.0
        };
        let next = (z * c + zi / c) * 0.5;
        let delta = (next - z).norm();
        z = next;
        if delta <= 1e-13 * z.norm() {
            converged = true;
            break;
        }
    }
    if !converged {
        return Err(RiccatiError("the sign iteration did not converge"));
    }
    let w11 = z.fixed_view::<2, 2>(0, 0).into_owned();
    let w12 = z.fixed_view::<2, 2>(0, 2).into_owned();
    let w21 = z.fixed_view::<2, 2>(2, 0).into_owned();
    let w22 = z.fixed_view::<2, 2>(2, 2).into_owned();
    let id = Matrix2::identity();
    let mut lhs = nalgebra::Matrix4x2::zeros();
    lhs.fixed_view_mut::<2, 2>(0, 0).copy_from(&w12);
    lhs.fixed_view_mut::<2, 2>(2, 0).copy_from(&(w22 + id));
    let mut rhs = nalgebra::Matrix4x2::zeros();
    rhs.fixed_view_mut::<2, 2>(0, 0).copy_from(&(-(w11 + id)));
    rhs.fixed_view_mut::<2, 2>(2, 0).copy_from(&(-w21));
    // Normal equations: only arithmetic, so the gains are bit-identical on every
    // target (an SVD would call the platform's hypot).
    let lt = lhs.transpose();
    let p = (lt * lhs)
        .try_inverse()
        .ok_or(RiccatiError("least-squares solve failed"))?
        * (lt * rhs);
    let p = (p + p.transpose()) * 0.5;
    if !p.iter().all(|v| v.is_finite()) {
        return Err(RiccatiError("no finite stabilising solution"));
    }
    Ok(p)
}

/// K = R⁻¹BᵀP for the double integrator ẋ1 = x2, ẋ2 = v, returned as PD gains (kp, kd).
pub fn double_integrator_gains(w: &LqrWeights) -> Result<PdGains, RiccatiError> {
    let a = Matrix2::new(0.0, 1.0, 0.0, 0.0);
    let b = Vector2::new(0.0, 1.0);
    let q = Matrix2::new(w.q_pos, 0.0, 0.0, w.q_vel);
    let p = care(&a, &b, &q, w.r)?;
    let k = b.transpose() * p / w.r;
    Ok(PdGains { kp: k[0], kd: k[1] })
}

/// Settings of the LQR baseline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct LqrConfig {
    /// Q = diag(q_pos, q_vel), R per loop.
    pub weights: PerAxis<LqrWeights>,
}

impl Default for LqrConfig {
    fn default() -> Self {
        Self {
            weights: PerAxis::split(LqrWeights::POSITION, LqrWeights::ATTITUDE),
        }
    }
}

impl Controller for LqrConfig {
    const ID: &'static str = "lqr";
    const TITLE: &'static str = "LQR";
    const GAINS_PATH: &'static str = "controller.lqr.weights";
    const TUNING: &'static [Tunable] = LqrWeights::TUNING;
    /// PD with the Riccati gains.
    type Law = PdAxis;

    fn laws(&self) -> Result<PerAxis<PdAxis>, ConfigError> {
        let mut gains = PerAxis::all(PdGains::default());
        for (axis, w) in self.weights.iter() {
            gains[axis] = double_integrator_gains(w).map_err(|e| {
                let path = format!("controller.lqr.weights.{axis}");
                ConfigError::invalid(path, "(weights)", e.to_string())
            })?;
        }
        Ok(pd_laws(&gains))
    }

    fn validate(&self, path: &str, _dt: f64) -> R {
        per_axis(&format!("{path}.weights"), &self.weights, |p, w| {
            positive(&format!("{p}.q_pos"), w.q_pos, 1e8)?;
            within(&format!("{p}.q_vel"), w.q_vel, 0.0, 1e8)?;
            positive(&format!("{p}.r"), w.r, 1e8)?;
            double_integrator_gains(w)
                .map(|_| ())
                .map_err(|e| ConfigError::invalid(p, format!("{w:?}"), e.to_string()))
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The double integrator has the closed form K = [√(q1/r), √((q2 + 2√(q1 r))/r)].
    #[test]
    fn matches_closed_form() {
        for &(q1, q2, r) in &[
            (4.0, 1.0, 1.0),
            (1000.0, 1.0, 1.0),
            (0.5, 0.0, 3.0),
            (1e4, 50.0, 0.01),
        ] {
            let k = double_integrator_gains(&LqrWeights {
                q_pos: q1,
                q_vel: q2,
                r,
            })
            .unwrap();
            let kp = math::sqrt(q1 / r);
            let kd = math::sqrt((q2 + 2.0 * math::sqrt(q1 * r)) / r);
            assert!((k.kp - kp).abs() <= 1e-10 * kp, "kp {} vs {}", k.kp, kp);
            assert!((k.kd - kd).abs() <= 1e-10 * kd, "kd {} vs {}", k.kd, kd);
        }
    }
}
