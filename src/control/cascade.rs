//! The position/attitude cascade (Eqs. 6–10) shared by every controller.

use super::{AxisInput, AxisLaw, AxisOutput};
use crate::axes::{Axis, PerAxis, PerInput};
use crate::math;
use crate::model::{AngleTrig, Inputs, Limits, Plant, Range, State};
use crate::reference::{ReferenceSample, Sample};
use serde::{Deserialize, Serialize};

/// How φd and θd, which have no analytic derivative, are differentiated.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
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
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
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
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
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

/// The virtual inputs an attitude (φ, θ, ψ) produces (Eq. 6):
/// `Ux = cφ sθ cψ + sφ sψ`, `Uy = cφ sθ sψ − sφ cψ`.
pub fn virtual_inputs(phi: f64, theta: f64, psi: f64) -> (f64, f64) {
    let (sphi, cphi) = math::sin_cos(phi);
    let (sth, _) = math::sin_cos(theta);
    let (spsi, cpsi) = math::sin_cos(psi);
    (
        cphi * sth * cpsi + sphi * spsi,
        cphi * sth * spsi - sphi * cpsi,
    )
}

/// The attitude that realises the virtual inputs Ux, Uy (Eq. 7, the inverse of
/// Eq. 6): `φd = asin(Ux sψ − Uy cψ)`, `θd = asin((Ux cψ + Uy sψ)/cos φd)`, each
/// asin argument clipped to [−1, 1]; φd is clamped to ±`max_tilt` before θd
/// uses it, then θd is clamped too.
#[inline]
pub fn attitude_commands(ux: f64, uy: f64, spsi: f64, cpsi: f64, max_tilt: f64) -> (f64, f64) {
    let tilt = Range::symmetric(max_tilt);
    let s_phi = (ux * spsi - uy * cpsi).clamp(-1.0, 1.0);
    let raw = math::asin(s_phi);
    let phi_d = tilt.sat(raw);
    // cos(asin s) = √(1 − s²): one sqrt instead of a cos while the clamp is
    // inactive. The two differ in the last bit, and every stored digest was
    // computed this way, so the branch stays (taking cos always moves them).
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
    /// Inputs commanded (before the limits of Eqs. 45 and 48).
    pub cmd: PerInput<f64>,
    /// Inputs applied (after the limits).
    pub applied: PerInput<f64>,
    /// Attitude commands.
    pub commands: Commands,
    /// Per-loop outputs.
    pub loops: PerAxis<AxisOutput>,
}

impl StepOutput {
    /// The plant's inputs U1..U4 as applied.
    #[inline(always)]
    pub fn plant_inputs(&self) -> Inputs {
        let a = &self.applied;
        Inputs {
            u1: a.u1,
            u2: a.u2,
            u3: a.u3,
            u4: a.u4,
        }
    }
}

/// The cascade: one subsystem law per axis.
#[derive(Clone, Debug)]
pub struct Cascade<L> {
    laws: PerAxis<L>,
    /// ±limit on φd, θd, rad.
    max_tilt: f64,
    opts: CascadeOptions,
    phi_deriv: CommandDerivative,
    theta_deriv: CommandDerivative,
}

impl<L: AxisLaw> Cascade<L> {
    /// A cascade over the given laws, with the attitude-command clamp of `lim`.
    pub fn new(laws: PerAxis<L>, opts: &CascadeOptions, lim: &Limits) -> Self {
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
    pub fn weight_norms(&self) -> PerAxis<f64> {
        self.laws.map(|l| l.weight_norm())
    }

    /// The laws.
    pub fn laws(&self) -> &PerAxis<L> {
        &self.laws
    }

    /// One control step from the sampled state `s` (with its trig values) and
    /// the position and yaw references `r`:
    /// 1. z loop → U1 (f = −g, b = cθ cφ / m);
    /// 2. x, y loops (f = 0, b = max(U1, 1e−6)/m) → Ux, Uy;
    /// 3. Eq. 7 → φd, θd;
    /// 4. φ, θ, ψ loops (f1..f3 of Eq. 5, b = 1/I) → U2, U3, U4.
    ///
    /// Always inlined: the step loop is compiled twice per controller (with
    /// and without the trace), and out of line its output goes through memory
    /// (measured: +4 % of a PD run natively).
    ///
    /// Writes into `out` (field by field: a struct literal returned here is
    /// built aside and copied, a memcpy call every step).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &mut self,
        s: &State,
        trig: &AngleTrig,
        r: &ReferenceSample,
        p: &Plant,
        lim: &Limits,
        dt: f64,
        out: &mut StepOutput,
    ) {
        let inp = |axis: Axis, rs: &Sample, f: f64, b: f64| AxisInput {
            x1: s.get(axis),
            x2: s.rate(axis),
            xd: rs.r,
            xd_dot: rs.dr,
            xd_ddot: rs.ddr,
            f,
            b,
        };
        let [(_, cphi), (_, ctheta), yaw_trig] = *trig;
        let [f_phi, f_theta, f_psi] = p.attitude_drift(s.phi_dot, s.theta_dot, s.psi_dot);
        let [b_phi, b_theta, b_psi] = p.attitude_gain();
        let laws = &mut self.laws;
        // The yaw loop needs nothing from this step's other loops: computing it
        // first lets the CPU overlap it with the z → x, y → Eq. 7 chain.
        let opsi = laws
            .psi
            .step(&inp(Axis::Psi, &r.psi, f_psi, b_psi), &lim.u4, dt);
        // 1. altitude
        let b_z = ctheta * cphi * p.inv_m();
        let oz = laws
            .z
            .step(&inp(Axis::Z, &r.z, -p.gravity(), b_z), &lim.u1, dt);
        // 2. horizontal position, with the thrust actually applied
        let b_xy = math::max(oz.u, 1e-6) * p.inv_m();
        let ox = laws.x.step(&inp(Axis::X, &r.x, 0.0, b_xy), &lim.uxy, dt);
        let oy = laws.y.step(&inp(Axis::Y, &r.y, 0.0, b_xy), &lim.uxy, dt);
        // 3. Eq. 7
        let (spsi, cpsi) = match self.opts.yaw_in_eq7 {
            YawInEq7::Measured => yaw_trig,
            YawInEq7::Desired => math::sin_cos(r.psi.r),
        };
        let (phi_d, theta_d) = attitude_commands(ox.u, oy.u, spsi, cpsi, self.max_tilt);
        let (dphi, ddphi) = self.phi_deriv.next(phi_d, dt);
        let (dtheta, ddtheta) = self.theta_deriv.next(theta_d, dt);
        let cmd_phi = Sample {
            r: phi_d,
            dr: dphi,
            ddr: ddphi,
        };
        let cmd_theta = Sample {
            r: theta_d,
            dr: dtheta,
            ddr: ddtheta,
        };
        // 4. attitude
        let ophi = laws
            .phi
            .step(&inp(Axis::Phi, &cmd_phi, f_phi, b_phi), &lim.u2, dt);
        let otheta = laws
            .theta
            .step(&inp(Axis::Theta, &cmd_theta, f_theta, b_theta), &lim.u3, dt);
        out.cmd = PerInput {
            u1: oz.u_cmd,
            u2: ophi.u_cmd,
            u3: otheta.u_cmd,
            u4: opsi.u_cmd,
            ux: ox.u_cmd,
            uy: oy.u_cmd,
        };
        out.applied = PerInput {
            u1: oz.u,
            u2: ophi.u,
            u3: otheta.u,
            u4: opsi.u,
            ux: ox.u,
            uy: oy.u,
        };
        out.commands = Commands {
            phi_d: cmd_phi,
            theta_d: cmd_theta,
            psi_d: r.psi,
        };
        let l = &mut out.loops;
        (l.x, l.y, l.z) = (ox, oy, oz);
        (l.phi, l.theta, l.psi) = (ophi, otheta, opsi);
    }
}
