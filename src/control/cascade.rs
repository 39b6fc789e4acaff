//! The position/attitude cascade (Eqs. 6–10) shared by every controller.

use super::{AxisInput, AxisLaw, AxisOutput};
use crate::math;
use crate::model::{AngleTrig, Inputs, Limits, Plant, Range, State};
use crate::reference::Sample;
use serde::{Deserialize, Serialize};

/// How φd and θd, which have no analytic derivative, are differentiated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum AttitudeRefDerivative {
    /// (r_k − r_{k−1})/dt, 0 at k = 0; the second derivative likewise, 0 for k ≤ 1 (default).
    #[default]
    Backward,
    /// φ̇d = θ̇d = 0.
    Zero,
    /// Dirty derivative s/(τs + 1), forward Euler, filter started at the first command.
    Dirty,
}

/// Which yaw Eq. 7 uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum YawInEq7 {
    /// The measured ψ (default).
    #[default]
    Measured,
    /// The desired ψd.
    Desired,
}

/// Options of the cascade that the paper leaves open.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
#[serde(default, deny_unknown_fields)]
pub struct CascadeOptions {
    /// Derivative of φd, θd.
    pub attitude_ref_derivative: AttitudeRefDerivative,
    /// Time constant of the dirty derivative, s.
    pub dirty_tau: f64,
    /// Yaw used in Eq. 7.
    pub yaw_in_eq7: YawInEq7,
}

impl Default for CascadeOptions {
    fn default() -> Self {
        Self {
            attitude_ref_derivative: AttitudeRefDerivative::Backward,
            dirty_tau: 0.02,
            yaw_in_eq7: YawInEq7::Measured,
        }
    }
}

/// Eq. 6: the virtual inputs the attitude (φ, θ, ψ) produces,
/// `Ux = cφ sθ cψ + sφ sψ`, `Uy = cφ sθ sψ − sφ cψ`.
pub fn eq6(phi: f64, theta: f64, psi: f64) -> (f64, f64) {
    let (sphi, cphi) = math::sin_cos(phi);
    let (sth, _) = math::sin_cos(theta);
    let (spsi, cpsi) = math::sin_cos(psi);
    (
        cphi * sth * cpsi + sphi * spsi,
        cphi * sth * spsi - sphi * cpsi,
    )
}

/// Eq. 7: `φd = asin(Ux sψ − Uy cψ)`, `θd = asin((Ux cψ + Uy sψ)/cos φd)`, each
/// asin argument clipped to [−1, 1]; φd is clamped to ±`max_tilt` before θd
/// uses it, then θd is clamped too.
#[inline]
pub fn eq7(ux: f64, uy: f64, spsi: f64, cpsi: f64, max_tilt: f64) -> (f64, f64) {
    let tilt = Range::symmetric(max_tilt);
    let s_phi = (ux * spsi - uy * cpsi).clamp(-1.0, 1.0);
    let raw = math::asin(s_phi);
    let phi_d = tilt.sat(raw);
    // cos(asin s) = √(1 − s²): computed beside the asin instead of after it.
    let c_phi = if phi_d == raw {
        math::sqrt(1.0 - s_phi * s_phi)
    } else {
        math::cos(phi_d)
    };
    let theta_d = tilt.sat(math::asin(
        ((ux * cpsi + uy * spsi) / c_phi).clamp(-1.0, 1.0),
    ));
    (phi_d, theta_d)
}

/// Differentiates one attitude command (φd or θd) online.
#[derive(Clone, Copy, Debug)]
struct CommandDerivative {
    mode: AttitudeRefDerivative,
    inv_tau: f64,
    k: u64,
    prev: f64,
    prev_d: f64,
    filt: f64,
    filt_d: f64,
}

impl CommandDerivative {
    fn new(mode: AttitudeRefDerivative, tau: f64) -> Self {
        Self {
            mode,
            inv_tau: 1.0 / tau,
            k: 0,
            prev: 0.0,
            prev_d: 0.0,
            filt: 0.0,
            filt_d: 0.0,
        }
    }

    /// (ṙ, r̈) at this step.
    #[inline]
    fn next(&mut self, r: f64, dt: f64) -> (f64, f64) {
        let k = self.k;
        self.k += 1;
        match self.mode {
            AttitudeRefDerivative::Zero => (0.0, 0.0),
            AttitudeRefDerivative::Backward => {
                let d = if k >= 1 { (r - self.prev) / dt } else { 0.0 };
                let dd = if k >= 2 { (d - self.prev_d) / dt } else { 0.0 };
                self.prev = r;
                self.prev_d = d;
                (d, dd)
            }
            AttitudeRefDerivative::Dirty => {
                if k == 0 {
                    self.filt = r;
                    self.filt_d = 0.0;
                }
                let d = (r - self.filt) * self.inv_tau;
                let dd = (d - self.filt_d) * self.inv_tau;
                self.filt += dt * d;
                self.filt_d += dt * dd;
                (d, dd)
            }
        }
    }
}

/// The outer-loop commands of one step, each with its first and second derivative.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Commands {
    /// φd from Eq. 7.
    pub phi_d: Sample,
    /// θd from Eq. 7.
    pub theta_d: Sample,
    /// ψd from the reference.
    pub psi_d: Sample,
}

/// Everything the cascade produced at one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct StepOutput {
    /// Applied plant inputs (after the Eq. 45 limits).
    pub applied: Inputs,
    /// Commanded plant inputs (before the limits).
    pub commanded: Inputs,
    /// Virtual inputs Ux, Uy commanded (before the ±1.32 limit).
    pub uxy_cmd: (f64, f64),
    /// Virtual inputs Ux, Uy applied.
    pub uxy: (f64, f64),
    /// Attitude commands.
    pub commands: Commands,
    /// Per-loop outputs in loop order x, y, z, φ, θ, ψ.
    pub loops: [AxisOutput; 6],
}

/// The cascade: six subsystem laws in loop order x, y, z, φ, θ, ψ.
#[derive(Clone, Debug)]
pub struct Cascade<L> {
    laws: [L; 6],
    /// ±limit on φd, θd, rad.
    max_tilt: f64,
    opts: CascadeOptions,
    phi_deriv: CommandDerivative,
    theta_deriv: CommandDerivative,
}

impl<L: AxisLaw> Cascade<L> {
    /// A cascade over the given laws, with the attitude-command clamp of `lim`.
    pub fn new(laws: [L; 6], opts: &CascadeOptions, lim: &Limits) -> Self {
        let d = CommandDerivative::new(opts.attitude_ref_derivative, opts.dirty_tau);
        Self {
            laws,
            max_tilt: math::deg2rad(lim.tilt_command_deg),
            opts: opts.clone(),
            phi_deriv: d,
            theta_deriv: d,
        }
    }

    /// ‖θ̂‖ per loop.
    pub fn weight_norms(&self) -> [f64; 6] {
        core::array::from_fn(|i| self.laws[i].weight_norm())
    }

    /// The laws, in loop order.
    pub fn laws(&self) -> &[L; 6] {
        &self.laws
    }

    /// One control step from the sampled state `s` (with its trig values) and
    /// the position/yaw references `r` = [x, y, z, ψ]:
    /// 1. z loop → U1 (f6 = −g, b6 = cθ cφ / m);
    /// 2. x, y loops (f = 0, b = max(U1, 1e−6)/m) → Ux, Uy;
    /// 3. Eq. 7 → φd, θd;
    /// 4. φ, θ, ψ loops (f1..f3 of Eq. 5, b = 1/I) → U2, U3, U4.
    #[inline]
    pub fn step(
        &mut self,
        s: &State,
        trig: &AngleTrig,
        r: &[Sample; 4],
        p: &Plant,
        lim: &Limits,
        dt: f64,
    ) -> StepOutput {
        let inp = |x1: f64, x2: f64, rs: &Sample, f: f64, b: f64| AxisInput {
            x1,
            x2,
            xd: rs.r,
            xd_dot: rs.dr,
            xd_ddot: rs.ddr,
            f,
            b,
        };
        let [rx, ry, rz, rpsi] = r;
        let [f1, f2, f3] = p.attitude_drift(s.phi_dot, s.theta_dot, s.psi_dot);
        let [b1, b2, b3] = p.attitude_gain();
        // The yaw loop needs nothing from this step's other loops: computing it
        // first lets the CPU overlap it with the z → x, y → Eq. 7 chain.
        let opsi = self.laws[5].step(&inp(s.psi, s.psi_dot, rpsi, f3, b3), &lim.u4, dt);
        // 1. altitude
        let oz = self.laws[2].step(
            &inp(s.z, s.z_dot, rz, -p.g(), trig[1].1 * trig[0].1 * p.inv_m()),
            &lim.u1,
            dt,
        );
        // 2. horizontal position, with the thrust actually applied
        let bxy = math::max(oz.u, 1e-6) * p.inv_m();
        let ox = self.laws[0].step(&inp(s.x, s.x_dot, rx, 0.0, bxy), &lim.uxy, dt);
        let oy = self.laws[1].step(&inp(s.y, s.y_dot, ry, 0.0, bxy), &lim.uxy, dt);
        // 3. Eq. 7
        let (spsi, cpsi) = match self.opts.yaw_in_eq7 {
            YawInEq7::Measured => trig[2],
            YawInEq7::Desired => math::sin_cos(rpsi.r),
        };
        let (phi_d, theta_d) = eq7(ox.u, oy.u, spsi, cpsi, self.max_tilt);
        let (dphi, ddphi) = self.phi_deriv.next(phi_d, dt);
        let (dtheta, ddtheta) = self.theta_deriv.next(theta_d, dt);
        let cphi = Sample {
            r: phi_d,
            dr: dphi,
            ddr: ddphi,
        };
        let ctheta = Sample {
            r: theta_d,
            dr: dtheta,
            ddr: ddtheta,
        };
        // 4. attitude
        let ophi = self.laws[3].step(&inp(s.phi, s.phi_dot, &cphi, f1, b1), &lim.u2, dt);
        let otheta = self.laws[4].step(&inp(s.theta, s.theta_dot, &ctheta, f2, b2), &lim.u3, dt);
        StepOutput {
            applied: Inputs {
                u1: oz.u,
                u2: ophi.u,
                u3: otheta.u,
                u4: opsi.u,
            },
            commanded: Inputs {
                u1: oz.u_cmd,
                u2: ophi.u_cmd,
                u3: otheta.u_cmd,
                u4: opsi.u_cmd,
            },
            uxy_cmd: (ox.u_cmd, oy.u_cmd),
            uxy: (ox.u, oy.u),
            commands: Commands {
                phi_d: cphi,
                theta_d: ctheta,
                psi_d: *rpsi,
            },
            loops: [ox, oy, oz, ophi, otheta, opsi],
        }
    }
}
