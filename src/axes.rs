//! Named axes and inputs. Everything above `model/` speaks of the six
//! subsystems by name ([`Axis`], [`PerAxis`]) and of the six control inputs by
//! name ([`Input`], [`PerInput`]); lists of them (config, trace, metrics, JSON)
//! are in the order x, y, z, φ, θ, ψ and U1, U2, U3, U4, Ux, Uy. The paper's
//! state order (φ, θ, ψ, x, y, z) lives only inside the plant's state vector.

use serde::{Deserialize, Serialize};

/// One of the six second-order subsystems, each with its own control loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
#[allow(missing_docs)]
pub enum Axis {
    X,
    Y,
    Z,
    Phi,
    Theta,
    Psi,
}

impl Axis {
    /// The six axes in loop order.
    pub const ALL: [Axis; 6] = [Axis::X, Axis::Y, Axis::Z, Axis::Phi, Axis::Theta, Axis::Psi];

    /// Position in loop order (x = 0 … ψ = 5).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The id used in config paths, trace columns and JSON: `x` … `psi`.
    pub const fn id(self) -> &'static str {
        ["x", "y", "z", "phi", "theta", "psi"][self.index()]
    }

    /// The symbol for people: x, y, z, φ, θ, ψ.
    pub const fn symbol(self) -> &'static str {
        ["x", "y", "z", "φ", "θ", "ψ"][self.index()]
    }

    /// True for x, y, z (position loops); false for φ, θ, ψ (attitude loops).
    pub const fn is_position(self) -> bool {
        matches!(self, Axis::X | Axis::Y | Axis::Z)
    }

    /// Unit of the axis's position-like state: m or rad.
    pub const fn unit(self) -> &'static str {
        if self.is_position() {
            "m"
        } else {
            "rad"
        }
    }

    /// The input this axis's loop computes: Ux, Uy, U1, U2, U3, U4.
    pub const fn input(self) -> Input {
        match self {
            Axis::X => Input::Ux,
            Axis::Y => Input::Uy,
            Axis::Z => Input::U1,
            Axis::Phi => Input::U2,
            Axis::Theta => Input::U3,
            Axis::Psi => Input::U4,
        }
    }
}

impl core::fmt::Display for Axis {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.id())
    }
}

/// One value per subsystem.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PerAxis<T> {
    pub x: T,
    pub y: T,
    pub z: T,
    pub phi: T,
    pub theta: T,
    pub psi: T,
}

impl<T: Clone> PerAxis<T> {
    /// Position loops get `pos`, attitude loops `att`.
    pub fn split(pos: T, att: T) -> Self {
        Self {
            x: pos.clone(),
            y: pos.clone(),
            z: pos,
            phi: att.clone(),
            theta: att.clone(),
            psi: att,
        }
    }
    /// The same value on all six.
    pub fn all(v: T) -> Self {
        Self::split(v.clone(), v)
    }
}

impl<T> PerAxis<T> {
    /// Builds from a function of the axis.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(Axis) -> T) -> Self {
        Self {
            x: f(Axis::X),
            y: f(Axis::Y),
            z: f(Axis::Z),
            phi: f(Axis::Phi),
            theta: f(Axis::Theta),
            psi: f(Axis::Psi),
        }
    }
    /// The six values in loop order.
    pub fn as_array(&self) -> [&T; 6] {
        [&self.x, &self.y, &self.z, &self.phi, &self.theta, &self.psi]
    }
    /// Mutable access in loop order.
    pub fn as_array_mut(&mut self) -> [&mut T; 6] {
        [
            &mut self.x,
            &mut self.y,
            &mut self.z,
            &mut self.phi,
            &mut self.theta,
            &mut self.psi,
        ]
    }
    /// `(axis, value)` pairs in loop order.
    pub fn iter(&self) -> impl Iterator<Item = (Axis, &T)> {
        Axis::ALL.into_iter().zip(self.as_array())
    }
    /// Applies `f` to every value.
    #[inline(always)]
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> PerAxis<U> {
        PerAxis::from_fn(|a| f(&self[a]))
    }
    /// Combines two per-axis values axis by axis.
    #[inline(always)]
    pub fn zip_with<U, V>(&self, o: &PerAxis<U>, mut f: impl FnMut(&T, &U) -> V) -> PerAxis<V> {
        PerAxis::from_fn(|a| f(&self[a], &o[a]))
    }
}

impl<T: Copy> PerAxis<T> {
    /// The six values in loop order, by value.
    #[inline(always)]
    pub fn to_array(&self) -> [T; 6] {
        [self.x, self.y, self.z, self.phi, self.theta, self.psi]
    }
}

impl<T> core::ops::IndexMut<Axis> for PerAxis<T> {
    #[inline(always)]
    fn index_mut(&mut self, a: Axis) -> &mut T {
        match a {
            Axis::X => &mut self.x,
            Axis::Y => &mut self.y,
            Axis::Z => &mut self.z,
            Axis::Phi => &mut self.phi,
            Axis::Theta => &mut self.theta,
            Axis::Psi => &mut self.psi,
        }
    }
}

impl<T> core::ops::Index<Axis> for PerAxis<T> {
    type Output = T;
    #[inline(always)]
    fn index(&self, a: Axis) -> &T {
        match a {
            Axis::X => &self.x,
            Axis::Y => &self.y,
            Axis::Z => &self.z,
            Axis::Phi => &self.phi,
            Axis::Theta => &self.theta,
            Axis::Psi => &self.psi,
        }
    }
}

/// One of the six control inputs: the plant's thrust U1 and torques U2–U4
/// (Eq. 5) and the outer loop's virtual inputs Ux, Uy (Eq. 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
#[allow(missing_docs)]
pub enum Input {
    U1,
    U2,
    U3,
    U4,
    Ux,
    Uy,
}

impl Input {
    /// The six inputs in their list order.
    pub const ALL: [Input; 6] = [
        Input::U1,
        Input::U2,
        Input::U3,
        Input::U4,
        Input::Ux,
        Input::Uy,
    ];

    /// Position in list order (U1 = 0 … Uy = 5).
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The id used in config paths, trace columns and JSON: `u1` … `uy`.
    pub const fn id(self) -> &'static str {
        ["u1", "u2", "u3", "u4", "ux", "uy"][self.index()]
    }

    /// The symbol for people: U1 … Uy.
    pub const fn symbol(self) -> &'static str {
        ["U1", "U2", "U3", "U4", "Ux", "Uy"][self.index()]
    }

    /// What it is, in words.
    pub const fn meaning(self) -> &'static str {
        match self {
            Input::U1 => "thrust",
            Input::U2 => "roll torque",
            Input::U3 => "pitch torque",
            Input::U4 => "yaw torque",
            Input::Ux | Input::Uy => "virtual input of Eq. 6",
        }
    }

    /// Unit: N for U1, N·m for the torques, 1 (dimensionless) for Ux, Uy.
    pub const fn unit(self) -> &'static str {
        match self {
            Input::U1 => "N",
            Input::U2 | Input::U3 | Input::U4 => "N·m",
            Input::Ux | Input::Uy => "1",
        }
    }
}

/// One value per control input.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct PerInput<T> {
    pub u1: T,
    pub u2: T,
    pub u3: T,
    pub u4: T,
    pub ux: T,
    pub uy: T,
}

impl<T> PerInput<T> {
    /// Builds from a function of the input.
    #[inline(always)]
    pub fn from_fn(mut f: impl FnMut(Input) -> T) -> Self {
        Self {
            u1: f(Input::U1),
            u2: f(Input::U2),
            u3: f(Input::U3),
            u4: f(Input::U4),
            ux: f(Input::Ux),
            uy: f(Input::Uy),
        }
    }
}

impl<T: Copy> PerInput<T> {
    /// The six values in list order, by value.
    #[inline(always)]
    pub fn to_array(&self) -> [T; 6] {
        [self.u1, self.u2, self.u3, self.u4, self.ux, self.uy]
    }
}

impl<T> core::ops::Index<Input> for PerInput<T> {
    type Output = T;
    #[inline(always)]
    fn index(&self, i: Input) -> &T {
        match i {
            Input::U1 => &self.u1,
            Input::U2 => &self.u2,
            Input::U3 => &self.u3,
            Input::U4 => &self.u4,
            Input::Ux => &self.ux,
            Input::Uy => &self.uy,
        }
    }
}
