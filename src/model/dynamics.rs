use super::integrator::Stage;
use crate::axes::{Axis, PerAxis};
use crate::math;
use serde::{Deserialize, Serialize};

/// Physical parameters (Table 1). SI units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Params {
    /// Mass, kg (0.65).
    pub m: f64,
    /// Arm length, m (0.23); only rotor-speed views use it (Eq. 4).
    pub l: f64,
    /// Gravity, m/s² (9.81).
    pub g: f64,
    /// Roll inertia, kg·m² (7.5e-3).
    pub ix: f64,
    /// Pitch inertia, kg·m² (7.5e-3).
    pub iy: f64,
    /// Yaw inertia, kg·m² (1.3e-2).
    pub iz: f64,
    /// Lift coefficient, N·s² (3.13e-5); rotor-speed views only.
    pub b: f64,
    /// Drag coefficient, N·m·s² (7.5e-7); rotor-speed views only.
    pub d: f64,
}

impl Default for Params {
    fn default() -> Self {
        Self {
            m: 0.65,
            l: 0.23,
            g: 9.81,
            ix: 7.5e-3,
            iy: 7.5e-3,
            iz: 1.3e-2,
            b: 3.13e-5,
            d: 7.5e-7,
        }
    }
}

/// Number of state variables.
pub const STATE_LEN: usize = 12;

/// The 12 plant states in the paper's order: φ, θ, ψ (rad), x, y, z (m), then
/// their rates. Euler-angle rates are used as printed (no body-rate conversion).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct State {
    pub phi: f64,
    pub theta: f64,
    pub psi: f64,
    pub x: f64,
    pub y: f64,
    pub z: f64,
    pub phi_dot: f64,
    pub theta_dot: f64,
    pub psi_dot: f64,
    pub x_dot: f64,
    pub y_dot: f64,
    pub z_dot: f64,
}

/// Names of the state fields, in the paper's order.
pub const STATE_NAMES: [&str; STATE_LEN] = [
    "phi",
    "theta",
    "psi",
    "x",
    "y",
    "z",
    "phi_dot",
    "theta_dot",
    "psi_dot",
    "x_dot",
    "y_dot",
    "z_dot",
];

impl State {
    /// The state as an array in the paper's order.
    #[inline(always)]
    pub fn to_array(&self) -> [f64; STATE_LEN] {
        [
            self.phi,
            self.theta,
            self.psi,
            self.x,
            self.y,
            self.z,
            self.phi_dot,
            self.theta_dot,
            self.psi_dot,
            self.x_dot,
            self.y_dot,
            self.z_dot,
        ]
    }
    /// The inverse of [`State::to_array`].
    #[inline(always)]
    pub fn from_array(a: &[f64; STATE_LEN]) -> Self {
        Self {
            phi: a[0],
            theta: a[1],
            psi: a[2],
            x: a[3],
            y: a[4],
            z: a[5],
            phi_dot: a[6],
            theta_dot: a[7],
            psi_dot: a[8],
            x_dot: a[9],
            y_dot: a[10],
            z_dot: a[11],
        }
    }
    /// Field names in the paper's order.
    pub const fn names() -> [&'static str; STATE_LEN] {
        STATE_NAMES
    }
    /// The position-like state of `axis`: x, y, z (m) or φ, θ, ψ (rad).
    #[inline(always)]
    pub fn get(&self, axis: Axis) -> f64 {
        match axis {
            Axis::X => self.x,
            Axis::Y => self.y,
            Axis::Z => self.z,
            Axis::Phi => self.phi,
            Axis::Theta => self.theta,
            Axis::Psi => self.psi,
        }
    }
    /// The rate of `axis`: ẋ, ẏ, ż (m/s) or φ̇, θ̇, ψ̇ (rad/s).
    #[inline(always)]
    pub fn rate(&self, axis: Axis) -> f64 {
        match axis {
            Axis::X => self.x_dot,
            Axis::Y => self.y_dot,
            Axis::Z => self.z_dot,
            Axis::Phi => self.phi_dot,
            Axis::Theta => self.theta_dot,
            Axis::Psi => self.psi_dot,
        }
    }
}

/// Plant inputs: thrust U1 (N) and torques U2, U3, U4 (N·m).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[allow(missing_docs)]
pub struct Inputs {
    pub u1: f64,
    pub u2: f64,
    pub u3: f64,
    pub u4: f64,
}

/// Eq. 5: the time derivative of the state (paper order), for inputs `u` and
/// disturbance accelerations `d` (Δ1..Δ6 of the paper are `d.phi`, `d.theta`,
/// `d.psi` in rad/s² and `d.x`, `d.y`, `d.z` in m/s²).
///
/// ```text
/// φ̈ = (U2 + (Ix − Iz) θ̇ ψ̇)/Ix + Δ1      ẍ = (sψ sφ + cψ sθ cφ) U1/m + Δ4
/// θ̈ = (U3 + (Iz − Ix) φ̇ ψ̇)/Iy + Δ2      ÿ = (−cψ sφ + sψ sθ cφ) U1/m + Δ5
/// ψ̈ = (U4 + (Ix − Iy) θ̇ φ̇)/Iz + Δ3      z̈ = cθ cφ U1/m − g + Δ6
/// ```
pub fn derivative(
    p: &Params,
    s: &[f64; STATE_LEN],
    u: &Inputs,
    d: &PerAxis<f64>,
) -> [f64; STATE_LEN] {
    let plant = Plant::new(p);
    plant.derivative(s, &plant.trig_of(s), u, d)
}

/// sin/cos of φ, θ, ψ.
pub type AngleTrig = [(f64, f64); 3];

/// Eq. 5 with its constant coefficients computed once (reciprocals and the
/// gyroscopic factors), for the step loop.
#[derive(Clone, Copy, Debug)]
pub struct Plant {
    g: f64,
    inv_m: f64,
    inv_ix: f64,
    inv_iy: f64,
    inv_iz: f64,
    /// (Ix − Iz)/Ix, (Iz − Ix)/Iy, (Ix − Iy)/Iz
    gyro: [f64; 3],
}

impl Plant {
    /// Coefficients of `p`.
    pub fn new(p: &Params) -> Self {
        Self {
            g: p.g,
            inv_m: 1.0 / p.m,
            inv_ix: 1.0 / p.ix,
            inv_iy: 1.0 / p.iy,
            inv_iz: 1.0 / p.iz,
            gyro: [
                (p.ix - p.iz) / p.ix,
                (p.iz - p.ix) / p.iy,
                (p.ix - p.iy) / p.iz,
            ],
        }
    }

    /// sin/cos of the state's Euler angles.
    #[inline(always)]
    pub fn trig(&self, s: &State) -> AngleTrig {
        [
            math::sin_cos(s.phi),
            math::sin_cos(s.theta),
            math::sin_cos(s.psi),
        ]
    }

    /// [`Plant::trig`] of a state vector in the paper's order.
    #[inline(always)]
    fn trig_of(&self, s: &[f64; STATE_LEN]) -> AngleTrig {
        [
            math::sin_cos(s[0]),
            math::sin_cos(s[1]),
            math::sin_cos(s[2]),
        ]
    }

    /// sin/cos of `y`'s Euler angles given those of a nearby state `s`
    /// (an RK4 stage from its step's state): see [`math::sin_cos_near`].
    #[inline(always)]
    fn trig_near(&self, y: &[f64; STATE_LEN], s: &[f64; STATE_LEN], trig: &AngleTrig) -> AngleTrig {
        core::array::from_fn(|i| math::sin_cos_near(y[i], s[i], trig[i]))
    }

    /// One RK4 step of Eq. 5 from `s` (whose angles' sin/cos are `trig`) with
    /// `u` held and Δ at the stage times t, t + dt/2, t + dt given by `d`. The
    /// stages' sin/cos come from `trig` by `Plant::trig_near`.
    #[inline(always)]
    pub fn rk4_step(
        &self,
        state: &State,
        trig: &AngleTrig,
        u: &Inputs,
        d: &[PerAxis<f64>; 3],
        t: f64,
        dt: f64,
    ) -> State {
        let s = &state.to_array();
        State::from_array(&super::integrator::rk4_step(
            |stage, _, y| match stage {
                Stage::Start => self.derivative(y, trig, u, &d[0]),
                Stage::Middle => self.derivative(y, &self.trig_near(y, s, trig), u, &d[1]),
                Stage::End => self.derivative(y, &self.trig_near(y, s, trig), u, &d[2]),
            },
            t,
            s,
            dt,
        ))
    }

    /// Known drifts f1, f2, f3 of the attitude subsystems (Eq. 5):
    /// `(Ix − Iz) θ̇ψ̇/Ix`, `(Iz − Ix) φ̇ψ̇/Iy`, `(Ix − Iy) θ̇φ̇/Iz`.
    #[inline(always)]
    pub fn attitude_drift(&self, phid: f64, thd: f64, psid: f64) -> [f64; 3] {
        [
            self.gyro[0] * thd * psid,
            self.gyro[1] * phid * psid,
            self.gyro[2] * thd * phid,
        ]
    }

    /// Input gains of the attitude subsystems: 1/Ix, 1/Iy, 1/Iz.
    #[inline(always)]
    pub fn attitude_gain(&self) -> [f64; 3] {
        [self.inv_ix, self.inv_iy, self.inv_iz]
    }

    /// Gravity g.
    #[inline(always)]
    pub fn gravity(&self) -> f64 {
        self.g
    }

    /// 1/m.
    #[inline(always)]
    pub fn inv_m(&self) -> f64 {
        self.inv_m
    }

    /// Eq. 5 (see [`derivative`]) given the angles' sin/cos.
    #[inline(always)]
    pub fn derivative(
        &self,
        s: &[f64; STATE_LEN],
        trig: &AngleTrig,
        u: &Inputs,
        d: &PerAxis<f64>,
    ) -> [f64; STATE_LEN] {
        let [(sphi, cphi), (sth, cth), (spsi, cpsi)] = *trig;
        let (phid, thd, psid) = (s[6], s[7], s[8]);
        let um = u.u1 * self.inv_m;
        let [f1, f2, f3] = self.attitude_drift(phid, thd, psid);
        [
            phid,
            thd,
            psid,
            s[9],
            s[10],
            s[11],
            u.u2 * self.inv_ix + f1 + d.phi,
            u.u3 * self.inv_iy + f2 + d.theta,
            u.u4 * self.inv_iz + f3 + d.psi,
            (spsi * sphi + cpsi * sth * cphi) * um + d.x,
            (-cpsi * sphi + spsi * sth * cphi) * um + d.y,
            cth * cphi * um - self.g + d.z,
        ]
    }
}
