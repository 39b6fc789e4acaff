//! Per-subsystem values. The six control loops, and every per-axis list in the
//! config, the trace and the metrics, are in the order x, y, z, φ, θ, ψ.

use serde::{Deserialize, Serialize};

/// Names of the six subsystems, in loop order.
pub const AXES: [&str; 6] = ["x", "y", "z", "phi", "theta", "psi"];

/// One value per subsystem.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(target_arch = "wasm32", derive(tsify::Tsify))]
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
    /// Builds from a function of the loop index (0 = x … 5 = ψ).
    pub fn from_fn(mut f: impl FnMut(usize) -> T) -> Self {
        Self {
            x: f(0),
            y: f(1),
            z: f(2),
            phi: f(3),
            theta: f(4),
            psi: f(5),
        }
    }
    /// `(name, value)` pairs in loop order.
    pub fn iter(&self) -> impl Iterator<Item = (&'static str, &T)> {
        AXES.into_iter().zip(self.as_array())
    }
    /// Applies `f` to every value.
    pub fn map<U>(&self, mut f: impl FnMut(&T) -> U) -> PerAxis<U> {
        PerAxis {
            x: f(&self.x),
            y: f(&self.y),
            z: f(&self.z),
            phi: f(&self.phi),
            theta: f(&self.theta),
            psi: f(&self.psi),
        }
    }
}
