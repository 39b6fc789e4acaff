//! The Eq. 42 report of the proposed controller: from its gains and what a
//! run observed (section 3.2 of the paper, Eqs. 29–44; docs/theory.md), per
//! loop the largest decay rate r each condition allows. Pure and cheap: no run
//! is needed to call [`report`] or [`loop_report`] (the step loop's observer,
//! `sim::observer`, measures the [`TheoryObservations`]; `sim::theory::stability`
//! joins the two).
//!
//! Per loop it gives the largest r each Eq. 42 condition
//! allows, r* (their minimum), the binding condition, ε, and with Eq. 43
//! (V̇ ≤ −2rV + Q) the time constant 1/(2r*), Q and the ultimate bound
//! √(Q/r*) on |z1| (Eq. 44: V(t) ≤ Q/(2r) + (V(0) − Q/(2r)) e^{−2rt}):
//!
//! ```text
//! k1 > ½ + r                   r_k1 = k1 − ½
//! k2 > 1 + r                   r_k2 = k2 − 1
//! 1/τ > ½ + M²/(2ε) + r        r_τ  = 1/τ − ½ − M²/(2ε)
//! k > r + ½   (as printed)     r_k  = k − ½
//! η > 2 r μmax(Γ⁻¹)            r_η  = η/(2 μmax(Γ⁻¹)) = ηγ/2   (Γ = γI)
//! Q = ½σM² + ½ε + ½η‖θ*‖²,     ‖θ*‖ ≈ ‖θ̂(T)‖
//! ε auto = M² / (2(1/τ − ½ − r_o)),  r_o = min(r_k1, r_k2, r_k, r_η)
//! ```

use super::dsc::DscGains;
use crate::axes::PerAxis;
use crate::math;
use serde::{Deserialize, Serialize};

/// ε of Young's inequality in the proof (Eq. 41): chosen by the rule of
/// docs/theory.md (`"auto"`) or given.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Epsilon {
    /// The smallest ε for which the τ condition does not bind (default).
    #[default]
    Auto,
    /// A given ε > 0.
    Set(f64),
}

impl Serialize for Epsilon {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match self {
            Epsilon::Auto => s.serialize_str("auto"),
            Epsilon::Set(v) => s.serialize_f64(*v),
        }
    }
}

impl<'de> Deserialize<'de> for Epsilon {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        match serde_json::Value::deserialize(d)? {
            serde_json::Value::String(s) if s == "auto" => Ok(Epsilon::Auto),
            serde_json::Value::Number(n) => n
                .as_f64()
                .map(Epsilon::Set)
                .ok_or_else(|| serde::de::Error::custom("expected \"auto\" or a number")),
            other => Err(serde::de::Error::custom(format!(
                "expected \"auto\" or a number, got {other}"
            ))),
        }
    }
}

/// What the step loop measured for the theory (see the module doc).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TheoryObservations {
    /// M per loop: max over every step of |k1 (x2 − ẋd) − ẍd|.
    pub m: PerAxis<f64>,
    /// σM estimate per loop: max over t ≥ T/2 of |Δ − Δ̂|.
    pub sigma_m: PerAxis<f64>,
    /// ‖θ̂(T)‖ per loop, the final weights' norm (estimate of ‖θ*‖).
    pub theta_final_norm: PerAxis<f64>,
    /// V_obs(0) + V3(0) per loop (NaN when no row was recorded).
    pub v0: PerAxis<f64>,
    /// Share of steps outside the network's reach per loop.
    pub outside_reach: PerAxis<f64>,
}

/// One of the five Eq. 42 conditions on one loop.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Condition {
    /// `k1`, `k2`, `tau`, `k` or `eta`.
    pub id: &'static str,
    /// The condition as the paper prints it.
    pub printed: &'static str,
    /// The largest r it allows (`null` when none: ε would have to be infinite).
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub r_max: Option<f64>,
    /// True for the condition that attains r*.
    pub binds: bool,
    /// A remark on the condition (the reading check on `k`), if any.
    #[cfg_attr(feature = "typescript", tsify(type = "string | null"))]
    pub note: Option<&'static str>,
}

/// The Eq. 42 guarantee on one loop.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct LoopStability {
    /// The five conditions, in the table order k1, k2, τ, k, η.
    pub conditions: Vec<Condition>,
    /// r* = the least r_max; the theorem guarantees nothing when r* ≤ 0.
    pub r_star: f64,
    /// Id of the binding condition.
    pub binding: &'static str,
    /// r* > 0 (and Q finite): the theorem applies.
    pub guaranteed: bool,
    /// M measured from the run: max over every step of |k1 (x2 − ẋd) − ẍd|.
    pub m: f64,
    /// ε used (`null` when auto finds none: 1/τ − ½ ≤ r_o).
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub epsilon: Option<f64>,
    /// The guaranteed time constant 1/(2r*), s (`null` when r* ≤ 0).
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub time_constant: Option<f64>,
    /// Estimate of σM: max over the run's second half of |Δ − Δ̂|.
    pub sigma_m_estimate: f64,
    /// Estimate of ‖θ*‖: ‖θ̂(T)‖.
    pub theta_star_norm_estimate: f64,
    /// Q = ½σM² + ½ε + ½η‖θ*‖² with the estimates (`null` without ε).
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub q_estimate: Option<f64>,
    /// Ultimate bound on |z1|, √(Q/r*) (`null` when r* ≤ 0 or without Q).
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub z1_bound_estimate: Option<f64>,
    /// V(0) = V_obs(0) + V3(0), for the Eq. 44 envelope (`null` without trace rows).
    #[cfg_attr(feature = "typescript", tsify(type = "number | null"))]
    pub v0_estimate: Option<f64>,
    /// Share of the run's steps with the error outside the network's reach.
    pub outside_reach: f64,
}

impl LoopStability {
    /// Eq. 44 at t: Q/(2r*) + (V(0) − Q/(2r*)) e^{−2r*t}; NaN without a guarantee.
    pub fn envelope(&self, t: f64) -> f64 {
        match (self.guaranteed, self.q_estimate, self.v0_estimate) {
            (true, Some(q), Some(v0)) => {
                let floor = q / (2.0 * self.r_star);
                floor + (v0 - floor) * math::exp(-2.0 * self.r_star * t)
            }
            _ => f64::NAN,
        }
    }
}

/// The stability report of a run of the proposed controller.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Stability {
    /// `"auto"` or the ε given (`theory.epsilon`).
    #[cfg_attr(feature = "typescript", tsify(type = "\"auto\" | number"))]
    pub epsilon_mode: Epsilon,
    /// Per loop.
    pub loops: PerAxis<LoopStability>,
    /// What the estimates are.
    pub notes: Vec<&'static str>,
}

/// The reading check of docs/theory.md §2, carried on the `k` condition.
pub const K_READING_NOTE: &str = "Reading check: bounding z2·λ ≤ ½z2² + ½λ² in Eq. 41 leaves −(k − 1)λ², which would need k > 1 + r (r_k = k − 1), not the printed k > ½ + r; the printed form is used. With k = 80 or 100 it never binds.";

/// What the report's estimates are, shown with it.
pub const NOTES: [&str; 3] = [
    "M is measured from the whole run, start included: max over every step of |k1 (x2 − ẋd) − ẍd|.",
    "σM, ‖θ*‖ and so Q, the bound on |z1| and V3 are estimates: σM = max |Δ − Δ̂| over the second half of the run, θ* ≈ θ̂(T) (the final weights).",
    K_READING_NOTE,
];

/// The Eq. 42 report for one loop: its gains, the ε rule, and what the run
/// observed on it (M, the σM estimate, ‖θ̂(T)‖, V(0), the share of steps
/// outside the network's reach).
pub fn loop_report(
    g: &DscGains,
    eps: Epsilon,
    m: f64,
    sigma_m: f64,
    theta_norm: f64,
    v0: f64,
    outside: f64,
) -> LoopStability {
    let r_k1 = g.k1 - 0.5;
    let r_k2 = g.k2 - 1.0;
    let r_k = g.k - 0.5;
    // μmax(Γ⁻¹) = 1/γ for Γ = γI, so r_η = ηγ/2 (0 without adaptation, γ = 0).
    let r_eta = g.eta * g.gamma / 2.0;
    let r_o = math::min(math::min(r_k1, r_k2), math::min(r_k, r_eta));
    let slack = 1.0 / g.tau - 0.5;
    let (epsilon, r_tau) = match eps {
        // ε = M²/(2(1/τ − ½ − r_o)) makes r_τ = r_o exactly: τ ties, never binds.
        Epsilon::Auto if slack > r_o => (Some(m * m / (2.0 * (slack - r_o))), Some(r_o)),
        // No ε helps: r_τ < 1/τ − ½ ≤ r_o for every ε, so τ binds (the
        // supremum 1/τ − ½ is approached as ε → ∞, where Q is unbounded).
        Epsilon::Auto => (None, None),
        Epsilon::Set(e) => (Some(e), Some(slack - m * m / (2.0 * e))),
    };
    let r_tau_value = r_tau.unwrap_or(slack);
    let r_star = math::min(r_o, r_tau_value);
    // The binding condition: the first that attains r*, τ only when it is strictly lower.
    let others = [("k1", r_k1), ("k2", r_k2), ("k", r_k), ("eta", r_eta)];
    let binding = if r_tau_value < r_o || r_tau.is_none() {
        "tau"
    } else {
        others
            .iter()
            .find(|(_, r)| *r == r_o)
            .map_or("eta", |(id, _)| id)
    };
    let cond = |id, printed, r_max, note| Condition {
        id,
        printed,
        r_max,
        binds: id == binding,
        note,
    };
    let conditions = vec![
        cond("k1", "k1 > ½ + r", Some(r_k1), None),
        cond("k2", "k2 > 1 + r", Some(r_k2), None),
        cond("tau", "1/τ > ½ + M²/(2ε) + r", r_tau, None),
        cond("k", "k > r + ½", Some(r_k), Some(K_READING_NOTE)),
        cond("eta", "η > 2r·μmax(Γ⁻¹)", Some(r_eta), None),
    ];
    let q =
        epsilon.map(|e| 0.5 * sigma_m * sigma_m + 0.5 * e + 0.5 * g.eta * theta_norm * theta_norm);
    let guaranteed = r_star > 0.0 && q.is_some_and(f64::is_finite);
    LoopStability {
        conditions,
        r_star,
        binding,
        guaranteed,
        m,
        epsilon,
        time_constant: (r_star > 0.0).then(|| 1.0 / (2.0 * r_star)),
        sigma_m_estimate: sigma_m,
        theta_star_norm_estimate: theta_norm,
        q_estimate: q,
        z1_bound_estimate: q.filter(|_| guaranteed).map(|q| math::sqrt(q / r_star)),
        v0_estimate: Some(v0).filter(|v| v.is_finite()),
        outside_reach: outside,
    }
}

/// The report from the proposed controller's gains, the ε rule and the
/// observations of its run.
pub fn report(gains: &PerAxis<DscGains>, eps: Epsilon, obs: &TheoryObservations) -> Stability {
    Stability {
        epsilon_mode: eps,
        loops: PerAxis::from_fn(|a| {
            loop_report(
                &gains[a],
                eps,
                obs.m[a],
                obs.sigma_m[a],
                obs.theta_final_norm[a],
                obs.v0[a],
                obs.outside_reach[a],
            )
        }),
        notes: NOTES.to_vec(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const X: DscGains = DscGains::TABLE2_XY;

    /// The report needs no run: Table 2's x gains are bound by η (r_η = ηγ/2
    /// = 0.001), with ε auto τ ties with it and never binds, and the time
    /// constant is 1/(2r*).
    #[test]
    fn table2_is_bound_by_eta_without_a_run() {
        let l = loop_report(&X, Epsilon::Auto, 2.0, 0.1, 1.0, 0.5, 0.0);
        assert_eq!(l.binding, "eta");
        assert_eq!(l.r_star, 0.02 * 0.1 / 2.0);
        assert_eq!(l.time_constant, Some(1.0 / (2.0 * l.r_star)));
        assert_eq!(l.epsilon, Some(4.0 / (2.0 * (1.0 / 0.02 - 0.5 - l.r_star))));
        assert!(l.guaranteed);
        assert_eq!(l.conditions.iter().filter(|c| c.binds).count(), 1);
    }

    /// A low k1 binds (r_k1 = k1 − ½), and a given ε too small for the
    /// measured M makes τ bind with r_τ = 1/τ − ½ − M²/(2ε) ≤ 0: no guarantee.
    #[test]
    fn k1_and_tau_bind_when_they_should() {
        let g = DscGains {
            k1: 0.6,
            eta: 0.5,
            gamma: 1.0,
            ..X
        };
        let l = loop_report(&g, Epsilon::Auto, 1.0, 0.0, 0.0, 0.0, 0.0);
        assert_eq!((l.binding, l.r_star), ("k1", 0.6 - 0.5));
        let l = loop_report(&X, Epsilon::Set(1.0), 10.0, 0.0, 0.0, 0.0, 0.0);
        assert_eq!(l.binding, "tau");
        assert_eq!(l.r_star, 1.0 / 0.02 - 0.5 - 100.0 / 2.0);
        assert!(!l.guaranteed && l.time_constant.is_none());
    }

    /// `report` gives one loop report per axis, from that axis's gains.
    #[test]
    fn report_is_per_loop() {
        let gains = PerAxis::split(X, DscGains::TABLE2_ATT);
        let obs = TheoryObservations {
            m: PerAxis::all(1.0),
            ..Default::default()
        };
        let st = report(&gains, Epsilon::Auto, &obs);
        assert_eq!(st.loops.x.r_star, 0.001);
        assert_eq!(st.loops.phi.r_star, 0.4 * 1.0 / 2.0);
        assert_eq!(st.notes, NOTES.to_vec());
    }
}
