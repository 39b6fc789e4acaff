//! Tracking and effort metrics (docs/model.md §6). IAE = Σ_{k=0}^{N−1} |e(t_k)| dt
//! (left Riemann sum), e = actual − desired; for φ and θ the desired value is
//! the outer-loop command φd, θd of the same step.

use crate::axes::{Axis, Input, PerAxis, PerInput};
use serde::{Deserialize, Serialize};

/// Metrics of one run (over the steps actually simulated, if it diverged).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Metrics {
    /// IAE per DoF: Σ_{k<N} |e(t_k)| dt (left Riemann sum, docs/model.md §6).
    pub iae: PerAxis<f64>,
    /// ISE per DoF: Σ e(t_k)² dt.
    pub ise: PerAxis<f64>,
    /// ITAE per DoF: Σ t_k |e(t_k)| dt.
    pub itae: PerAxis<f64>,
    /// Root-mean-square error per DoF.
    pub rms: PerAxis<f64>,
    /// Largest |u| commanded (before the limits).
    pub peak_cmd: PerInput<f64>,
    /// Largest |u| applied (after the limits).
    pub peak_applied: PerInput<f64>,
    /// Time during which the command lay outside its limit, s.
    pub time_saturated: PerInput<f64>,
    /// RMS of the RBF estimate error Δ̂ − Δ per subsystem (proposed with RBF only).
    #[cfg_attr(feature = "typescript", tsify(type = "PerAxis<number> | null"))]
    pub rbf_error_rms: Option<PerAxis<f64>>,
    /// Share of the steps with the error outside the RBF network's reach,
    /// max_j ξj(e) < 0.01, per loop (proposed controller with `theory.record` only).
    #[cfg_attr(feature = "typescript", tsify(type = "PerAxis<number> | null"))]
    pub outside_reach: Option<PerAxis<f64>>,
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
        e: &PerAxis<f64>,
        cmd: &PerInput<f64>,
        applied: &PerInput<f64>,
        est_err: &PerAxis<f64>,
    ) {
        let (e, est_err) = (e.to_array(), est_err.to_array());
        let (cmd, applied) = (cmd.to_array(), applied.to_array());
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
        let axes =
            |v: &[f64; 6], f: &dyn Fn(f64) -> f64| PerAxis::from_fn(|a: Axis| f(v[a.index()]));
        let inputs = |v: &[f64; 6]| PerInput::from_fn(|i: Input| v[i.index()]);
        Metrics {
            iae: axes(&self.abs, &|s| s * dt),
            ise: axes(&self.sq, &|s| s * dt),
            itae: axes(&self.tabs, &|s| s * dt),
            rms: axes(&self.sq, &|s| crate::math::sqrt(s / n)),
            peak_cmd: inputs(&self.peak_cmd),
            peak_applied: inputs(&self.peak_applied),
            time_saturated: inputs(&self.sat_steps.map(|k| k as f64 * dt)),
            rbf_error_rms: with_rbf.then(|| axes(&self.est_sq, &|s| crate::math::sqrt(s / n))),
            outside_reach: None,
            steps: self.steps,
        }
    }
}

/// The metric groups a key can name, per DoF (`iae.z`) or per input (`peak_cmd.u1`).
const AXIS_GROUPS: [&str; 4] = ["iae", "ise", "itae", "rms"];
const INPUT_GROUPS: [&str; 3] = ["peak_cmd", "peak_applied", "time_saturated"];

impl Metrics {
    /// Every metric key ([`Metrics::get`]), as a study's rows name their
    /// columns: `iae.x` … `rms.psi`, then `peak_cmd.u1` … `time_saturated.uy`.
    pub fn keys() -> Vec<String> {
        let axes = AXIS_GROUPS
            .iter()
            .flat_map(|g| Axis::ALL.map(|a| format!("{g}.{}", a.id())));
        let inputs = INPUT_GROUPS
            .iter()
            .flat_map(|g| Input::ALL.map(|i| format!("{g}.{}", i.id())));
        axes.chain(inputs).collect()
    }

    /// The metric a key names (`iae.z`, `time_saturated.u1`; [`Metrics::keys`]
    /// lists them), or `None` for a key that names none.
    pub fn get(&self, key: &str) -> Option<f64> {
        let (group, item) = key.split_once('.')?;
        let axis = || Axis::ALL.into_iter().find(|a| a.id() == item);
        let input = || Input::ALL.into_iter().find(|i| i.id() == item);
        Some(match group {
            "iae" => self.iae[axis()?],
            "ise" => self.ise[axis()?],
            "itae" => self.itae[axis()?],
            "rms" => self.rms[axis()?],
            "peak_cmd" => self.peak_cmd[input()?],
            "peak_applied" => self.peak_applied[input()?],
            "time_saturated" => self.time_saturated[input()?],
            _ => return None,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every listed key names a metric, and each reads its own field.
    #[test]
    fn every_key_reads_its_field() {
        let mut m = Metrics::default();
        m.iae.z = 1.5;
        m.time_saturated.u1 = 0.25;
        m.rms.psi = 3.0;
        let keys = Metrics::keys();
        assert_eq!(keys.len(), 4 * 6 + 3 * 6);
        assert!(
            keys.iter().all(|k| m.get(k).is_some()),
            "a listed key reads nothing"
        );
        assert_eq!(m.get("iae.z"), Some(1.5));
        assert_eq!(m.get("time_saturated.u1"), Some(0.25));
        assert_eq!(m.get("rms.psi"), Some(3.0));
        for bad in ["iae", "iae.u1", "peak_cmd.z", "steps", "iae.z.x", ""] {
            assert_eq!(m.get(bad), None, "{bad}");
        }
    }
}
