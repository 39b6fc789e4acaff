//! The per-step observer behind `theory.record` and the weight snapshots:
//! what the paper's proof needs from a run of the proposed controller
//! (section 3.2 of the paper; docs/theory.md). It reads the law's own output
//! (z1, z2, y, λ, Δ̂) and weights, and the network's reach from the reference
//! form of the network, so the law's maths is written once, in `control`.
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

use super::config::SimConfig;
use super::trace::{theory_row, TheoryRecord, THEORY_COLUMNS};
use crate::axes::{Axis, PerAxis};
use crate::control::cascade::StepOutput;
use crate::control::rbf::reference::PlainRbf;
use crate::control::stability::{report, TheoryObservations};
use crate::control::{AxisLaw, ControllerKind, ProposedConfig};
use crate::error::ConfigError;
use crate::math;
use crate::model::State;
use crate::reference::ReferenceSample;
use serde::Serialize;

/// Threshold on max_j ξj(e) below which e is "outside the network's reach"
/// (docs/theory.md §3): at 0.01 every Gaussian contributes at most 1 % of its weight.
pub const REACH_THRESHOLD: f64 = 0.01;

/// The RBF weights of every loop at a lower rate than the trace: snapshot s
/// holds θ̂ at `t[s]` (before that step's update, as `theta_norm_*`), in
/// neuron order. Layout: `weights.<axis>[s·neurons + j]` = θ̂_j(t\[s\]), one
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

    /// Δ̂(e) = θ̂(t\[s\])ᵀ ξ(e) over a grid of the (e1, e2) plane, row-major with
    /// e1 the fast index: `out[i2·e1.n + i1]` = Δ̂(e1\[i1\], e2\[i2\]). Computed
    /// with the reference form of the network ([`PlainRbf::estimate`]).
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
        let rbf = PlainRbf::from_centres(self.centres.clone(), self.width);
        let mut out = Vec::with_capacity(points);
        for i2 in 0..e2.n {
            let b = e2.at(i2);
            for i1 in 0..e1.n {
                out.push(rbf.estimate(theta, [e1.at(i1), b]));
            }
        }
        Ok(out)
    }
}

/// The per-step observer of the proposed controller, built only when
/// `theory.record` is on or weight snapshots are asked for.
pub(crate) struct Observer {
    k1: PerAxis<f64>,
    gamma: PerAxis<f64>,
    m: PerAxis<f64>,
    sigma_m: PerAxis<f64>,
    outside: PerAxis<u64>,
    steps: u64,
    half: u64,
    /// The network in its reference form, for its reach max_j ξj(e).
    rbf: PlainRbf,
    record: bool,
    rows: Vec<TheoryRecord>,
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
    pub(crate) fn new<L: AxisLaw>(cfg: &SimConfig, laws: &PerAxis<L>) -> Option<Self> {
        let th = &cfg.theory;
        if cfg.controller.kind != ControllerKind::Proposed || !(th.record || th.weights_every > 0) {
            return None;
        }
        let p: &ProposedConfig = &cfg.controller.proposed;
        let plain = PlainRbf::new(&p.rbf_centres, p.rbf_width);
        let mut o = Self {
            k1: p.gains.map(|g| g.k1),
            gamma: p.gains.map(|g| g.gamma),
            m: PerAxis::default(),
            sigma_m: PerAxis::default(),
            outside: PerAxis::default(),
            steps: 0,
            half: cfg.steps() / 2,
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
                centres: plain.centres().to_vec(),
                width: p.rbf_width,
                weights: PerAxis::default(),
            }),
            until_snapshot: 0,
            dt: cfg.dt,
            rbf: plain,
        };
        o.take_weights(0, laws);
        Some(o)
    }

    /// The weights before step `k`'s update, when step k is a trace row or a snapshot.
    fn take_weights<L: AxisLaw>(&mut self, k: u64, laws: &PerAxis<L>) {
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
    pub(crate) fn after_step<L: AxisLaw>(
        &mut self,
        k: u64,
        s: State,
        r: ReferenceSample,
        out: StepOutput,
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
            // z1, z2 and y = a − x̄2 (Eq. 29) are the law's own; e2 = x2 − ẋd is
            // the network's second input, and M bounds |k1 e2 − ẍd| (Eqs. 33–34).
            let (l, d, sf) = (&out.loops[ax], desired[ax], laws[ax].surfaces());
            z1s[ax] = sf.z1;
            z2[ax] = sf.z2;
            y[ax] = sf.y;
            let e2 = s.rate(ax) - d.dr;
            self.m[ax] = math::max(self.m[ax], (self.k1[ax] * e2 - d.ddr).abs());
            if k >= self.half {
                let err = (delta[ax] - l.dhat).abs();
                self.sigma_m[ax] = math::max(self.sigma_m[ax], err);
            }
            // A NaN error counts as outside.
            let inside = self.rbf.max_activation([sf.z1, e2]) >= REACH_THRESHOLD;
            self.outside[ax] += u64::from(!inside);
        }
        self.steps += 1;
        if self.record && self.until_row == 0 {
            self.rows.push(TheoryRecord {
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
    pub(crate) fn finish<L: AxisLaw>(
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
            let report = report(&cfg.controller.proposed.gains, cfg.theory.epsilon, &obs);
            let mut out = Vec::with_capacity(n * THEORY_COLUMNS);
            for (i, row) in self.rows.iter_mut().enumerate() {
                let t = (i as u64 * u64::from(cfg.record_every)) as f64 * cfg.dt;
                for ax in Axis::ALL {
                    row.v_bound[ax] = report.loops[ax].envelope(t);
                }
                out.extend_from_slice(&theory_row(row));
            }
            out
        });
        (obs, self.snapshots, columns)
    }
}
