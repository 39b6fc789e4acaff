//! What the paper's proof guarantees for a config, beside what the run did
//! (section 3.2 of the paper, Eqs. 29–44; restated in `shared/spec/theory.md`).
//!
//! With `theory.record` on, the step loop observes the proposed controller at
//! every step (nothing of this runs otherwise):
//!
//! ```text
//! M    = max_k |k1 (x2 − ẋd) − ẍd|       bound on B = |ẏ + y/τ| = |k1 ż1 − ẍd|  (33–34)
//! σM   ≈ max_{t ≥ T/2} |Δ − Δ̂|          network approximation error (an estimate)
//! out  = share of steps with max_j ξj(e) < 0.01,  e = (z1, x2 − ẋd)           (22)
//! ```
//!
//! and adds the Lyapunov columns of the trace (Eq. 31):
//!
//! ```text
//! y  = a − x̄2                             (29)
//! V1 = ½(z1² + z2²), V2 = ½y², V4 = ½λ², V_obs = V1 + V2 + V4
//! V3 = ½ θ̃ᵀΓ⁻¹θ̃ = ‖θ̂(t) − θ̂(T)‖²/(2γ)      θ* ≈ θ̂(T), an estimate
//! ```
//!
//! [`stability`] then gives, per loop, the largest r each Eq. 42 condition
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

use super::config::SimConfig;
use super::runner::RunResult;
use crate::axes::{Axis, PerAxis};
use crate::control::dsc::FilterStart;
use crate::control::rbf::reference::PlainRbf;
use crate::control::{ControllerKind, ProposedConfig};
use crate::error::rules::{positive, R};
use crate::error::ConfigError;
use crate::math;
use serde::{Deserialize, Serialize};

/// Threshold on max_j ξj(e) below which e is "outside the network's reach"
/// (theory.md §3): at 0.01 every Gaussian contributes at most 1 % of its weight.
pub const REACH_THRESHOLD: f64 = 0.01;

/// Most weight values (loops × neurons × samples) one run may keep for
/// `theory.record` (V3 needs θ̂ at every trace row) or for the weight
/// snapshots: 80 MB of f64 each, so a page's Wasm memory stays bounded.
pub const MAX_WEIGHT_VALUES: u64 = 10_000_000;

/// ε of Young's inequality in the proof (Eq. 41): chosen by the rule of
/// theory.md (`"auto"`) or given.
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

/// What the run records for the theory (all off by default: the default run
/// does no extra work and its trace and digest stay as they are).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct TheoryConfig {
    /// Observe the proposed controller at every step (M, σM, the share outside
    /// the network's reach) and add the `theory.record` trace columns
    /// (z2, y, V_obs, V3, the Eq. 44 envelope); needed by the stability report.
    pub record: bool,
    /// Keep the RBF weights θ̂ of every loop every this many steps (0: never),
    /// for maps of Δ̂(e) = θ̂ᵀξ(e) at any time; see [`WeightSnapshots`].
    pub weights_every: u32,
    /// ε of Young's inequality: `"auto"` or a number > 0.
    #[cfg_attr(feature = "typescript", tsify(type = "\"auto\" | number"))]
    pub epsilon: Epsilon,
}

/// Checks `theory.*` of `c` (after the time grid and the controller).
pub(crate) fn validate(c: &SimConfig) -> R {
    let th = &c.theory;
    if let Epsilon::Set(e) = th.epsilon {
        positive("theory.epsilon", e, 1e12)?;
    }
    let p = &c.controller.proposed;
    let per_sample = 6 * (p.rbf_centres.len() * p.rbf_centres.len()) as u64;
    if th.record && c.trace_rows() * per_sample > MAX_WEIGHT_VALUES {
        return Err(ConfigError::invalid(
            "theory.record",
            "true",
            format!(
                "V3 needs the weights at every trace row: {} rows × {per_sample} weights exceed {MAX_WEIGHT_VALUES} values; raise record_every to at least {}",
                c.trace_rows(),
                c.steps().div_ceil(MAX_WEIGHT_VALUES / per_sample)
            ),
        ));
    }
    if th.weights_every > 0 {
        let snaps = c.steps().div_ceil(u64::from(th.weights_every));
        if snaps * per_sample > MAX_WEIGHT_VALUES {
            return Err(ConfigError::invalid(
                "theory.weights_every",
                th.weights_every,
                format!(
                    "gives {snaps} snapshots × {per_sample} weights, more than {MAX_WEIGHT_VALUES} values; use at least {}",
                    c.steps().div_ceil(MAX_WEIGHT_VALUES / per_sample)
                ),
            ));
        }
    }
    Ok(())
}

/// The RBF weights of every loop at a lower rate than the trace: snapshot s
/// holds θ̂ at `t[s]` (before that step's update, as `theta_norm_*`), in
/// neuron order. Layout: `weights.<axis>[s·neurons + j]` = θ̂_j(t[s]), one
/// flat snapshot-major list per loop (`Float64Array`s in Wasm). With the
/// centres and the width, Δ̂(e) = Σj θ̂_j exp(−‖e − dj‖²/(2w²)) at any e.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct WeightSnapshots {
    /// Steps between snapshots (`theory.weights_every`).
    pub every: u32,
    /// Snapshot times, s.
    pub t: Vec<f64>,
    /// Neurons per loop N = n².
    pub neurons: usize,
    /// The N centres dj = (e1, e2) in neuron order (c[j div n], c[j mod n]).
    pub centres: Vec<[f64; 2]>,
    /// RBF width w of Eq. 22.
    pub width: f64,
    /// Per loop, snapshot-major: N values per snapshot.
    pub weights: PerAxis<Vec<f64>>,
}

/// A regular grid on one axis of the (e1, e2) plane: `n` points from `lo` to `hi`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridAxis {
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of points (≥ 1; 1 gives `lo`).
    pub n: usize,
}

impl GridAxis {
    fn at(&self, i: usize) -> f64 {
        if self.n <= 1 {
            self.lo
        } else {
            self.lo + (self.hi - self.lo) * i as f64 / (self.n - 1) as f64
        }
    }
}

/// Most points of one Δ̂ map (a 1000 × 1000 image).
pub const MAX_MAP_POINTS: usize = 1_000_000;

impl WeightSnapshots {
    /// Number of snapshots.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// True when none was taken.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The snapshot in force at time `t`: the last one taken at or before it
    /// (the first for earlier times).
    pub fn index_at(&self, t: f64) -> usize {
        self.t.partition_point(|&s| s <= t).saturating_sub(1)
    }

    /// θ̂ of `axis` at snapshot `s` (N values), if it exists.
    pub fn at(&self, axis: Axis, s: usize) -> Option<&[f64]> {
        self.weights[axis].get(s * self.neurons..(s + 1) * self.neurons)
    }

    /// Δ̂(e) = θ̂(t[s])ᵀ ξ(e) over a grid of the (e1, e2) plane, row-major with
    /// e1 the fast index: `out[i2·e1.n + i1]` = Δ̂(e1[i1], e2[i2]). Computed
    /// with the reference form of the network (one exponential per neuron).
    pub fn map(
        &self,
        axis: Axis,
        s: usize,
        e1: GridAxis,
        e2: GridAxis,
    ) -> Result<Vec<f64>, ConfigError> {
        let theta = self.at(axis, s).ok_or_else(|| {
            ConfigError::invalid(
                "snapshot",
                s,
                format!("must be below the number of snapshots, {}", self.len()),
            )
        })?;
        let points = e1.n.saturating_mul(e2.n);
        if e1.n == 0 || e2.n == 0 || points > MAX_MAP_POINTS {
            return Err(ConfigError::invalid(
                "map size",
                format!("{} × {}", e1.n, e2.n),
                format!("must be 1 to {MAX_MAP_POINTS} points"),
            ));
        }
        for (what, g) in [("e1", e1), ("e2", e2)] {
            crate::error::rules::within(&format!("{what}.lo"), g.lo, -1e6, 1e6)?;
            crate::error::rules::within(&format!("{what}.hi"), g.hi, -1e6, 1e6)?;
        }
        let k = 1.0 / (2.0 * self.width * self.width);
        let mut out = Vec::with_capacity(points);
        for i2 in 0..e2.n {
            let b = e2.at(i2);
            for i1 in 0..e1.n {
                let a = e1.at(i1);
                let v: f64 = self
                    .centres
                    .iter()
                    .zip(theta)
                    .map(|(d, w)| {
                        let sq = (a - d[0]) * (a - d[0]) + (b - d[1]) * (b - d[1]);
                        w * math::exp(-sq * k)
                    })
                    .sum();
                out.push(v);
            }
        }
        Ok(out)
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

/// The per-step observer of the proposed controller, built only when
/// `theory.record` is on or weight snapshots are asked for.
pub(crate) struct Observer {
    k1: PerAxis<f64>,
    gamma: PerAxis<f64>,
    filter_zero: bool,
    /// a(k): the filter state each law starts step k with.
    a: PerAxis<f64>,
    m: PerAxis<f64>,
    sigma_m: PerAxis<f64>,
    outside: PerAxis<u64>,
    steps: u64,
    half: u64,
    centres: Vec<f64>,
    /// −1/(2w²): max_j ξj = exp(min_j ‖e − dj‖² · this).
    neg_k: f64,
    record: bool,
    rows: Vec<crate::sim::trace::TheoryRecord>,
    lam: Vec<PerAxis<f64>>,
    z1: Vec<PerAxis<f64>>,
    /// θ̂ at every trace row (record only): 6·N values per row, loop order.
    row_weights: Vec<f64>,
    record_every: u32,
    until_row: u32,
    snapshots: Option<WeightSnapshots>,
    until_snapshot: u32,
    dt: f64,
}

impl Observer {
    /// An observer for `cfg`, or `None` when nothing is asked or the
    /// controller is not the proposed one. Takes the k = 0 weights from `laws`.
    pub(crate) fn new<L: crate::control::AxisLaw>(
        cfg: &SimConfig,
        laws: &PerAxis<L>,
    ) -> Option<Self> {
        let th = &cfg.theory;
        if cfg.controller.kind != ControllerKind::Proposed || !(th.record || th.weights_every > 0) {
            return None;
        }
        let p: &ProposedConfig = &cfg.controller.proposed;
        let plain = PlainRbf::new(&p.rbf_centres, p.rbf_width);
        let mut o = Self {
            k1: p.gains.map(|g| g.k1),
            gamma: p.gains.map(|g| g.gamma),
            filter_zero: p.filter_start == FilterStart::Zero,
            a: PerAxis::default(),
            m: PerAxis::default(),
            sigma_m: PerAxis::default(),
            outside: PerAxis::default(),
            steps: 0,
            half: cfg.steps() / 2,
            centres: p.rbf_centres.clone(),
            neg_k: -1.0 / (2.0 * p.rbf_width * p.rbf_width),
            record: th.record,
            rows: Vec::new(),
            lam: Vec::new(),
            z1: Vec::new(),
            row_weights: Vec::new(),
            record_every: cfg.record_every,
            until_row: 0,
            snapshots: (th.weights_every > 0).then(|| WeightSnapshots {
                every: th.weights_every,
                t: Vec::new(),
                neurons: plain.len(),
                centres: {
                    let c = &p.rbf_centres;
                    c.iter()
                        .flat_map(|&a| c.iter().map(move |&b| [a, b]))
                        .collect()
                },
                width: p.rbf_width,
                weights: PerAxis::default(),
            }),
            until_snapshot: 0,
            dt: cfg.dt,
        };
        o.take_weights(0, laws);
        Some(o)
    }

    /// The weights before step `k`'s update, when step k is a trace row or a snapshot.
    fn take_weights<L: crate::control::AxisLaw>(&mut self, k: u64, laws: &PerAxis<L>) {
        if self.record && self.until_row == 0 {
            for a in Axis::ALL {
                laws[a].weights_into(&mut self.row_weights);
            }
        }
        if let Some(s) = &mut self.snapshots {
            if self.until_snapshot == 0 {
                s.t.push(k as f64 * self.dt);
                for a in Axis::ALL {
                    laws[a].weights_into(&mut s.weights[a]);
                }
            }
        }
    }

    /// Step k is done (its outputs computed, the laws' states advanced):
    /// observe it, and take the weights that step k + 1 starts with.
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn after_step<L: crate::control::AxisLaw>(
        &mut self,
        k: u64,
        s: crate::model::State,
        r: crate::reference::ReferenceSample,
        out: crate::control::cascade::StepOutput,
        delta: PerAxis<f64>,
        laws: &PerAxis<L>,
    ) {
        let cm = &out.commands;
        let desired = PerAxis {
            x: r.x,
            y: r.y,
            z: r.z,
            phi: cm.phi_d,
            theta: cm.theta_d,
            psi: cm.psi_d,
        };
        let mut z2 = PerAxis::default();
        let mut y = PerAxis::default();
        let mut z1s = PerAxis::default();
        for ax in Axis::ALL {
            let d = desired[ax];
            let (x1, x2) = (s.get(ax), s.rate(ax));
            let k1 = self.k1[ax];
            // The same operations as the law (dsc.rs), so the values are its own.
            let z1 = x1 - d.r;
            let xbar2 = -k1 * z1 + d.dr;
            let a = if k == 0 {
                if self.filter_zero {
                    0.0
                } else {
                    xbar2
                }
            } else {
                self.a[ax]
            };
            self.a[ax] = out.loops[ax].filter;
            z1s[ax] = z1;
            z2[ax] = x2 - a;
            y[ax] = a - xbar2;
            let ez = x2 - d.dr;
            self.m[ax] = math::max(self.m[ax], (k1 * ez - d.ddr).abs());
            if k >= self.half {
                let err = (delta[ax] - out.loops[ax].dhat).abs();
                self.sigma_m[ax] = math::max(self.sigma_m[ax], err);
            }
            let nearest = |v: f64| {
                self.centres
                    .iter()
                    .map(|c| (v - c) * (v - c))
                    .fold(f64::INFINITY, math::min)
            };
            let max_xi = math::exp((nearest(z1) + nearest(ez)) * self.neg_k);
            // A NaN error counts as outside.
            let inside = max_xi >= REACH_THRESHOLD;
            self.outside[ax] += u64::from(!inside);
        }
        self.steps += 1;
        if self.record && self.until_row == 0 {
            self.rows.push(crate::sim::trace::TheoryRecord {
                z2,
                y,
                ..Default::default()
            });
            self.lam.push(out.loops.map(|l| l.lam));
            self.z1.push(z1s);
        }
        self.until_row = if self.until_row == 0 {
            self.record_every - 1
        } else {
            self.until_row - 1
        };
        if let Some(s) = &self.snapshots {
            self.until_snapshot = if self.until_snapshot == 0 {
                s.every - 1
            } else {
                self.until_snapshot - 1
            };
        }
        self.take_weights(k + 1, laws);
    }

    /// The observations, the weight snapshots and, with `theory.record`, the
    /// rows of the theory columns (one per trace row, row-major).
    pub(crate) fn finish<L: crate::control::AxisLaw>(
        mut self,
        cfg: &SimConfig,
        laws: &PerAxis<L>,
        trace_rows: usize,
    ) -> (
        TheoryObservations,
        Option<WeightSnapshots>,
        Option<Vec<f64>>,
    ) {
        let n = self.rows.len().min(trace_rows);
        self.rows.truncate(n);
        let finals: PerAxis<Vec<f64>> = laws.map(|l| {
            let mut v = Vec::new();
            l.weights_into(&mut v);
            v
        });
        let norm = |v: &[f64]| math::sqrt(v.iter().map(|t| t * t).sum());
        let theta_final_norm = finals.map(|v| norm(v));
        let neurons = finals.x.len();
        let mut v0 = PerAxis::from_fn(|_| f64::NAN);
        if self.record {
            for (i, row) in self.rows.iter_mut().enumerate() {
                for ax in Axis::ALL {
                    let (z1, z2, y, lam) = (self.z1[i][ax], row.z2[ax], row.y[ax], self.lam[i][ax]);
                    row.v_obs[ax] = 0.5 * (z1 * z1 + z2 * z2) + 0.5 * (y * y) + 0.5 * (lam * lam);
                    let at = (i * 6 + ax.index()) * neurons;
                    let dist: f64 = self.row_weights[at..at + neurons]
                        .iter()
                        .zip(&finals[ax])
                        .map(|(w, f)| (w - f) * (w - f))
                        .sum();
                    row.v3[ax] = 0.5 * dist / self.gamma[ax];
                }
            }
            if let Some(first) = self.rows.first() {
                v0 = PerAxis::from_fn(|a| first.v_obs[a] + first.v3[a]);
            }
        }
        let steps = self.steps.max(1) as f64;
        let obs = TheoryObservations {
            m: self.m,
            sigma_m: self.sigma_m,
            theta_final_norm,
            v0,
            outside_reach: self.outside.map(|&c| c as f64 / steps),
        };
        let columns = self.record.then(|| {
            let report = report(cfg, &obs);
            let mut out = Vec::with_capacity(n * crate::sim::trace::THEORY_COLUMNS);
            for (i, row) in self.rows.iter_mut().enumerate() {
                let t = (i as u64 * u64::from(cfg.record_every)) as f64 * cfg.dt;
                for ax in Axis::ALL {
                    row.v_bound[ax] = report.loops[ax].envelope(t);
                }
                out.extend_from_slice(&crate::sim::trace::theory_row(row));
            }
            out
        });
        (obs, self.snapshots, columns)
    }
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

/// The reading check of theory.md §2, carried on the `k` condition.
pub const K_READING_NOTE: &str = "Reading check: bounding z2·λ ≤ ½z2² + ½λ² in Eq. 41 leaves −(k − 1)λ², which would need k > 1 + r (r_k = k − 1), not the printed k > ½ + r; the printed form is used. With k = 80 or 100 it never binds.";

/// What the report's estimates are, shown with it.
pub const NOTES: [&str; 3] = [
    "M is measured from the whole run, start included: max over every step of |k1 (x2 − ẋd) − ẍd|.",
    "σM, ‖θ*‖ and so Q, the bound on |z1| and V3 are estimates: σM = max |Δ − Δ̂| over the second half of the run, θ* ≈ θ̂(T) (the final weights).",
    K_READING_NOTE,
];

/// The Eq. 42 report for one loop.
fn loop_report(
    g: &crate::control::dsc::DscGains,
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

/// The report from a config and the observations of its run.
pub(crate) fn report(cfg: &SimConfig, obs: &TheoryObservations) -> Stability {
    let p = &cfg.controller.proposed;
    let eps = cfg.theory.epsilon;
    Stability {
        epsilon_mode: eps,
        loops: PerAxis::from_fn(|a| {
            loop_report(
                &p.gains[a],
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

/// The Eq. 42 guarantee for `cfg` beside its run `run` (see the module doc):
/// per loop, the r each condition allows, r*, the binding condition, M, ε, the
/// time constant, Q and the bound on |z1|. The run must be of the proposed
/// controller with `theory.record` on (M and σM are measured at every step).
pub fn stability(cfg: &SimConfig, run: &RunResult) -> Result<Stability, ConfigError> {
    if cfg.controller.kind != ControllerKind::Proposed {
        return Err(ConfigError::invalid(
            "controller.kind",
            cfg.controller.kind.id(),
            "the Eq. 42 conditions are the proposed controller's: must be proposed",
        ));
    }
    let obs = run
        .theory
        .as_ref()
        .filter(|_| cfg.theory.record)
        .ok_or_else(|| {
            ConfigError::invalid(
                "theory.record",
                "false",
                "must be true for the stability report (M and σM are measured at every step)",
            )
        })?;
    Ok(report(cfg, obs))
}
