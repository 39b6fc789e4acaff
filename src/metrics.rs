//! Tracking and effort metrics (spec section 6). IAE = Σ_{k=0}^{N−1} |e(t_k)| dt
//! (left Riemann sum), e = actual − desired; for φ and θ the desired value is
//! the outer-loop command φd, θd of the same step.

use crate::axes::PerAxis;
use serde::Serialize;

/// One value per plant or virtual input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[allow(missing_docs)]
pub struct PerInput {
    pub u1: f64,
    pub u2: f64,
    pub u3: f64,
    pub u4: f64,
    pub ux: f64,
    pub uy: f64,
}

impl PerInput {
    fn from_array(a: [f64; 6]) -> Self {
        Self {
            u1: a[0],
            u2: a[1],
            u3: a[2],
            u4: a[3],
            ux: a[4],
            uy: a[5],
        }
    }
}

/// Metrics of one run (over the steps actually simulated, if it diverged).
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
pub struct Metrics {
    /// IAE per DoF: Σ_{k<N} |e(t_k)| dt (left Riemann sum, spec §6).
    pub iae: PerAxis<f64>,
    /// ISE per DoF: Σ e(t_k)² dt.
    pub ise: PerAxis<f64>,
    /// ITAE per DoF: Σ t_k |e(t_k)| dt.
    pub itae: PerAxis<f64>,
    /// Root-mean-square error per DoF.
    pub rms: PerAxis<f64>,
    /// Largest |u| commanded (before the limits).
    pub peak_cmd: PerInput,
    /// Largest |u| applied (after the limits).
    pub peak_applied: PerInput,
    /// Time during which the command lay outside its limit, s.
    pub time_saturated: PerInput,
    /// RMS of the RBF estimate error Δ̂ − Δ per subsystem (proposed with RBF only).
    pub rbf_error_rms: Option<PerAxis<f64>>,
    /// Steps simulated.
    pub steps: u64,
}

/// Running sums, updated every step without allocating.
#[derive(Clone, Debug, Default)]
pub(crate) struct Accumulator {
    abs: [f64; 6],
    sq: [f64; 6],
    tabs: [f64; 6],
    peak_cmd: [f64; 6],
    peak_applied: [f64; 6],
    sat_steps: [u64; 6],
    est_sq: [f64; 6],
    steps: u64,
}

impl Accumulator {
    /// Adds step k: tracking errors `e`, inputs commanded/applied (u1..u4, ux, uy),
    /// and the estimate error Δ̂ − Δ per loop.
    #[inline(always)]
    pub(crate) fn add(
        &mut self,
        t: f64,
        e: &[f64; 6],
        cmd: &[f64; 6],
        applied: &[f64; 6],
        est_err: &[f64; 6],
    ) {
        for i in 0..6 {
            let a = e[i].abs();
            self.abs[i] += a;
            self.sq[i] += e[i] * e[i];
            self.tabs[i] += t * a;
            self.peak_cmd[i] = crate::math::max(self.peak_cmd[i], cmd[i].abs());
            self.peak_applied[i] = crate::math::max(self.peak_applied[i], applied[i].abs());
            self.sat_steps[i] += u64::from(cmd[i] != applied[i]);
            self.est_sq[i] += est_err[i] * est_err[i];
        }
        self.steps += 1;
    }

    pub(crate) fn finish(&self, dt: f64, with_rbf: bool) -> Metrics {
        let n = self.steps.max(1) as f64;
        let axes = |f: &dyn Fn(usize) -> f64| PerAxis::from_fn(f);
        Metrics {
            iae: axes(&|i| self.abs[i] * dt),
            ise: axes(&|i| self.sq[i] * dt),
            itae: axes(&|i| self.tabs[i] * dt),
            rms: axes(&|i| crate::math::sqrt(self.sq[i] / n)),
            peak_cmd: PerInput::from_array(self.peak_cmd),
            peak_applied: PerInput::from_array(self.peak_applied),
            time_saturated: PerInput::from_array(core::array::from_fn(|i| {
                self.sat_steps[i] as f64 * dt
            })),
            rbf_error_rms: with_rbf.then(|| axes(&|i| crate::math::sqrt(self.est_sq[i] / n))),
            steps: self.steps,
        }
    }
}
