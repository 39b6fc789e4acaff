//! The proposed controller on one subsystem: dynamic surface control with a
//! first-order filter, the RBF disturbance estimate and the anti-saturation
//! auxiliary system (Eqs. 11–28).

use super::antisat::{
    compensating_step, lambda_step, lambda_trigger, AntiSaturationScheme, LambdaJump,
};
use super::rbf::{RbfBasis, RbfWeights, MAX_CENTRES};
use super::{AxisInput, AxisLaw, AxisOutput, Controller, Surfaces, Tunable};
use crate::axes::PerAxis;
use crate::error::rules::{fmt, per_axis, positive, within, R};
use crate::error::ConfigError;
use crate::model::Range;
use serde::{Deserialize, Serialize};

/// Table 2 gains of one subsystem, plus the RBF adaptation gain Γ (= γ·I).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct DscGains {
    /// Surface gain k1 of Eq. 15.
    pub k1: f64,
    /// Surface gain k2 of Eq. 25.
    pub k2: f64,
    /// Filter time constant τ of Eq. 16, s.
    pub tau: f64,
    /// Auxiliary-system gain k of Eq. 27.
    pub k: f64,
    /// Leakage η of Eq. 24.
    pub eta: f64,
    /// Adaptation gain γ, Γ = γ·I (Eq. 24); not given by the paper.
    pub gamma: f64,
}

impl Default for DscGains {
    fn default() -> Self {
        Self::TABLE2_XY
    }
}

impl DscGains {
    /// Table 2, x and y loops (Γ = 0.1·I).
    pub const TABLE2_XY: Self = Self {
        k1: 1.2,
        k2: 4.0,
        tau: 0.02,
        k: 80.0,
        eta: 0.02,
        gamma: 0.1,
    };
    /// Table 2, z loop (Γ = 0.1·I).
    pub const TABLE2_Z: Self = Self {
        k1: 1.2,
        k2: 4.0,
        tau: 0.02,
        k: 80.0,
        eta: 0.04,
        gamma: 0.1,
    };
    /// Table 2, φ, θ, ψ loops (Γ = 1.0·I).
    pub const TABLE2_ATT: Self = Self {
        k1: 10.0,
        k2: 10.0,
        tau: 0.02,
        k: 100.0,
        eta: 0.4,
        gamma: 1.0,
    };
    /// The gains a front end offers as sliders.
    pub const TUNING: &'static [Tunable] = &[
        Tunable::log(
            "k1",
            "k1",
            "surface gain k1 (Eq. 15)",
            (0.1, 20.0),
            (0.5, 100.0),
        ),
        Tunable::log(
            "k2",
            "k2",
            "surface gain k2 (Eq. 25)",
            (0.1, 40.0),
            (0.5, 100.0),
        ),
        Tunable::log(
            "gamma",
            "Γ = γ·I",
            "RBF adaptation gain (Eq. 24)",
            (0.001, 100.0),
            (0.001, 100.0),
        ),
    ];
}

/// Initial value of the Eq. 16 filter state a.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum FilterStart {
    /// a(0) = x̄2(0), as printed (default): nothing saturates in scenario C.
    #[default]
    Xbar2,
    /// a(0) = 0, a Simulink first-order block's zero state: reproduces Fig. 9.
    Zero,
}

/// Switches of the proposed controller that the paper leaves open.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DscOptions {
    /// Use the RBF estimate Δ̂ (off: "proposed without RBF", Δ̂ ≡ 0).
    pub rbf: bool,
    /// Use the anti-saturation auxiliary system λ (Eq. 27).
    pub anti_saturation: bool,
    /// Use the compensating signal χ instead (see [`AntiSaturationScheme`]);
    /// never together with `anti_saturation`.
    pub compensating: bool,
    /// Filter initial state.
    pub filter_start: FilterStart,
    /// λ jump at the trigger.
    pub lambda_jump: LambdaJump,
    /// Dead zone ε of Eq. 27.
    pub epsilon: f64,
}

/// The proposed law on one subsystem, with its states a, θ̂, λ.
#[derive(Clone, Debug)]
pub struct DscAxis {
    gains: DscGains,
    opts: DscOptions,
    basis: RbfBasis,
    /// Filter state a; `None` until the first step sets a(0).
    a: Option<f64>,
    theta: RbfWeights,
    lam: f64,
    /// Compensating signal χ (0 unless `opts.compensating`).
    chi: f64,
    /// z1, z2 and y of the last step, for the theory observer.
    surfaces: Surfaces,
}

impl DscAxis {
    /// A fresh law (θ̂(0) = 0, λ(0) = 0, a(0) set at the first step).
    pub fn new(gains: DscGains, opts: DscOptions, basis: RbfBasis) -> Self {
        Self {
            gains,
            opts,
            a: None,
            theta: RbfWeights::zeros(&basis),
            basis,
            lam: 0.0,
            chi: 0.0,
            surfaces: Surfaces::default(),
        }
    }

    /// Current filter state a (None before the first step).
    pub fn filter_state(&self) -> Option<f64> {
        self.a
    }

    /// Current RBF weights θ̂ in neuron order (N = n² values).
    pub fn weights(&self) -> Vec<f64> {
        self.theta.values()
    }

    /// Current auxiliary state λ.
    pub fn lambda(&self) -> f64 {
        self.lam
    }

    /// Current compensating signal χ (0 unless that scheme runs).
    pub fn compensating_signal(&self) -> f64 {
        self.chi
    }

    /// The compensating-signal scheme's part of step k, after the output and
    /// the Eq. 24 update with z2 are done (so the default scheme's path has no
    /// extra work):
    ///
    /// ```text
    /// v  = z2 − χ                       compensated error (Farrell et al. 2009)
    /// θ̂' = Γ (ξ(e) v − η θ̂)             (24) with z2 → v: the step taken with z2
    ///                                   is corrected by −Γ dt χ ξ(e)
    /// χ' = −k2 χ + b Δu,  Δu = ū − u     forward Euler
    /// ```
    #[cold]
    #[inline(never)]
    fn compensate(&mut self, e: [f64; 2], b: f64, du: f64, dt: f64) {
        let gains = &self.gains;
        if self.opts.rbf && self.chi != 0.0 {
            let mut xi = [0.0; MAX_CENTRES * MAX_CENTRES];
            let xi = &mut xi[..self.basis.len()];
            self.basis.eval(e, xi);
            self.theta.add_scaled(-gains.gamma * dt * self.chi, xi);
        }
        self.chi = compensating_step(self.chi, b, du, gains.k2, dt);
    }
}

impl AxisLaw for DscAxis {
    /// ```text
    /// z1 = x1 − xd                                   (11)
    /// x̄2 = −k1 z1 + ẋd                               (15)
    /// ȧ  = (x̄2 − a)/τ                                (16)
    /// z2 = x2 − a                                    (17)
    /// Δ̂  = θ̂ᵀ ξ(e),  e = (x1 − xd, x2 − ẋd)          (23)
    /// u0 = (−f + ȧ − Δ̂ − k2 z2 − z1)/b               (25)
    /// u  = u0 + λ,  ū = sat(u)                        (28), (26)
    /// θ̂' = Γ (ξ(e) z2 − η θ̂)                         (24)
    /// λ' = −kλ − g/λ + Δu  (|λ| ≥ ε),  Δu = ū − u     (27)
    /// ```
    /// a, θ̂ and λ advance by forward Euler after the output is computed; ȧ in
    /// (25) is the slope of that Euler step. With the compensating-signal
    /// scheme instead of Eq. 27, u = u0 and `DscAxis::compensate` runs last.
    ///
    /// Natively always inlined into the step loop (its six calls a step cost
    /// 5.3 % of a proposed run's instructions, 3–4 % of its time: callgrind and
    /// alternated study runs). Not in Wasm, where the six copies would add
    /// 39 KB gzip to the module and bought nothing in Node.
    #[cfg_attr(not(target_arch = "wasm32"), inline(always))]
    #[cfg_attr(target_arch = "wasm32", inline)]
    fn step(&mut self, i: &AxisInput, limit: &Range, dt: f64) -> AxisOutput {
        let gains = &self.gains;
        let z1 = i.x1 - i.xd;
        let xbar2 = -gains.k1 * z1 + i.xd_dot;
        let a = *self.a.get_or_insert(match self.opts.filter_start {
            FilterStart::Xbar2 => xbar2,
            FilterStart::Zero => 0.0,
        });
        let a_dot = (xbar2 - a) / gains.tau;
        let z2 = i.x2 - a;
        let dhat = if self.opts.rbf {
            let e = [z1, i.x2 - i.xd_dot];
            self.basis
                .estimate_and_adapt(e, &mut self.theta, z2, gains.gamma, gains.eta, dt)
        } else {
            0.0
        };
        let u0 = (-i.f + a_dot - dhat - gains.k2 * z2 - z1) / i.b;
        let (u_cmd, lam) = if self.opts.anti_saturation {
            let lam = lambda_trigger(
                self.lam,
                u0,
                i.b,
                limit,
                self.opts.lambda_jump,
                self.opts.epsilon,
            );
            (u0 + lam, lam)
        } else {
            (u0, 0.0)
        };
        let u = limit.sat(u_cmd);
        let a_next = a + dt * a_dot;
        self.a = Some(a_next);
        if self.opts.anti_saturation {
            self.lam = lambda_step(lam, z2, i.b, u - u_cmd, gains.k, self.opts.epsilon, dt);
        } else if self.opts.compensating {
            let e = [i.x1 - i.xd, i.x2 - i.xd_dot];
            self.compensate(e, i.b, u - u_cmd, dt);
        }
        self.surfaces = Surfaces {
            z1,
            z2,
            y: a - xbar2,
        };
        AxisOutput {
            u_cmd,
            u,
            lam,
            dhat,
            filter: a_next,
        }
    }

    fn weight_norm(&self) -> f64 {
        self.theta.norm()
    }

    fn weights_into(&self, out: &mut Vec<f64>) {
        out.extend(self.theta.values());
    }

    fn estimates_disturbance(&self) -> bool {
        self.opts.rbf
    }

    fn surfaces(&self) -> Surfaces {
        self.surfaces
    }
}

/// Settings of the proposed controller.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct ProposedConfig {
    /// Use the RBF disturbance estimate (off = "proposed without RBF").
    pub rbf: bool,
    /// Use anti-saturation (the scheme below; off: none).
    pub anti_saturation: bool,
    /// Which anti-saturation scheme runs when it is on: the paper's Eq. 27
    /// (default) or the compensating signal of command-filtered backstepping.
    #[serde(default)]
    pub anti_saturation_scheme: AntiSaturationScheme,
    /// Filter start a(0) of Eq. 16.
    pub filter_start: FilterStart,
    /// λ jump when saturation starts (Eq. 27 remark).
    pub lambda_jump: LambdaJump,
    /// Dead zone ε of Eq. 27.
    pub epsilon: f64,
    /// RBF centre coordinates, the same on both inputs (tensor grid, N = n²).
    pub rbf_centres: Vec<f64>,
    /// RBF width w of Eq. 22.
    pub rbf_width: f64,
    /// Table 2 gains and Γ per loop.
    pub gains: PerAxis<DscGains>,
}

impl Default for ProposedConfig {
    fn default() -> Self {
        Self {
            rbf: true,
            anti_saturation: true,
            anti_saturation_scheme: AntiSaturationScheme::Eq27,
            filter_start: FilterStart::Xbar2,
            lambda_jump: LambdaJump::DuOverB,
            epsilon: 1e-6,
            rbf_centres: vec![-2.0, -1.0, 0.0, 1.0, 2.0],
            rbf_width: 2.0,
            gains: PerAxis {
                x: DscGains::TABLE2_XY,
                y: DscGains::TABLE2_XY,
                z: DscGains::TABLE2_Z,
                phi: DscGains::TABLE2_ATT,
                theta: DscGains::TABLE2_ATT,
                psi: DscGains::TABLE2_ATT,
            },
        }
    }
}

impl Controller for ProposedConfig {
    const ID: &'static str = "proposed";
    const TITLE: &'static str = "Proposed controller (DSC + RBF + anti-saturation)";
    const GAINS_PATH: &'static str = "controller.proposed.gains";
    const TUNING: &'static [Tunable] = DscGains::TUNING;
    type Law = DscAxis;

    fn laws(&self) -> Result<PerAxis<DscAxis>, ConfigError> {
        let opts = DscOptions {
            rbf: self.rbf,
            anti_saturation: self.anti_saturation
                && self.anti_saturation_scheme == AntiSaturationScheme::Eq27,
            compensating: self.anti_saturation
                && self.anti_saturation_scheme == AntiSaturationScheme::CompensatingSignal,
            filter_start: self.filter_start,
            lambda_jump: self.lambda_jump,
            epsilon: self.epsilon,
        };
        let basis = RbfBasis::new(&self.rbf_centres, self.rbf_width);
        Ok(self.gains.map(|g| DscAxis::new(*g, opts, basis.clone())))
    }

    fn validate(&self, path: &str, dt: f64) -> R {
        positive(&format!("{path}.epsilon"), self.epsilon, 1.0)?;
        let n = self.rbf_centres.len();
        if n == 0 || n > MAX_CENTRES {
            return Err(ConfigError::invalid(
                format!("{path}.rbf_centres"),
                format!("a list of {n}"),
                format!("must hold 1 to {MAX_CENTRES} centres (N = n² neurons per loop)"),
            ));
        }
        for (i, v) in self.rbf_centres.iter().enumerate() {
            within(&format!("{path}.rbf_centres.{i}"), *v, -1e3, 1e3)?;
        }
        within(&format!("{path}.rbf_width"), self.rbf_width, 1e-3, 1e3)?;
        per_axis(&format!("{path}.gains"), &self.gains, |p, gains| {
            positive(&format!("{p}.k1"), gains.k1, 1e4)?;
            positive(&format!("{p}.k2"), gains.k2, 1e4)?;
            positive(&format!("{p}.tau"), gains.tau, 10.0)?;
            if gains.tau < dt {
                return Err(ConfigError::invalid(
                    format!("{p}.tau"),
                    fmt(gains.tau),
                    format!(
                        "must be at least dt = {} (the Euler step of Eq. 16 overshoots otherwise)",
                        fmt(dt)
                    ),
                ));
            }
            within(&format!("{p}.k"), gains.k, 0.0, 1e4)?;
            if gains.k * dt > 1.0 {
                return Err(ConfigError::invalid(
                    format!("{p}.k"),
                    fmt(gains.k),
                    format!(
                        "must satisfy k·dt ≤ 1, i.e. k ≤ {} at dt = {}",
                        fmt(1.0 / dt),
                        fmt(dt)
                    ),
                ));
            }
            within(&format!("{p}.eta"), gains.eta, 0.0, 1e3)?;
            within(&format!("{p}.gamma"), gains.gamma, 0.0, 1e4)?;
            if gains.gamma * gains.eta * dt >= 1.0 {
                return Err(ConfigError::invalid(
                    format!("{p}.gamma"),
                    fmt(gains.gamma),
                    format!(
                        "must satisfy gamma·eta·dt < 1 (eta = {}, dt = {})",
                        fmt(gains.eta),
                        fmt(dt)
                    ),
                ));
            }
            Ok(())
        })
    }
}
