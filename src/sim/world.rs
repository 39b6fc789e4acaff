//! What the world does that the controllers do not know (docs/studies.md §3–4):
//! a true plant that differs from the controllers' `params`, sensor noise on
//! the state they sample, and a first-order lag between their saturated
//! commands and the plant. All off by default, so the paper's runs are as printed.

use crate::math;
use crate::model::{AngleTrig, Inputs, Params, Plant, State, STATE_LEN};
use crate::random::{self, Stream};
use serde::{Deserialize, Serialize};

/// The true plant, where it differs from `params` (what the controllers
/// believe, Table 1). Any subset; the rest comes from `params`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct PlantOverride {
    /// True mass, kg.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub m: Option<f64>,
    /// True roll inertia, kg·m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub ix: Option<f64>,
    /// True pitch inertia, kg·m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iy: Option<f64>,
    /// True yaw inertia, kg·m².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub iz: Option<f64>,
    /// True gravity, m/s².
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub g: Option<f64>,
}

impl PlantOverride {
    /// The fields a true plant may set, as they are spelled in a config
    /// (`plant.m`); the catalogue passes them to front ends.
    pub const FIELDS: [&'static str; 5] = ["m", "ix", "iy", "iz", "g"];

    /// `p` with the overridden fields replaced.
    pub fn apply(&self, p: &Params) -> Params {
        Params {
            m: self.m.unwrap_or(p.m),
            ix: self.ix.unwrap_or(p.ix),
            iy: self.iy.unwrap_or(p.iy),
            iz: self.iz.unwrap_or(p.iz),
            g: self.g.unwrap_or(p.g),
            ..p.clone()
        }
    }
}

/// Standard deviations of the white noise added to the state the controllers
/// sample (0 = off). The plant, the metrics and the trace's state columns
/// stay true.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct SensorNoise {
    /// On x, y, z, m.
    pub position: f64,
    /// On φ, θ, ψ, rad.
    pub angle: f64,
    /// On ẋ, ẏ, ż, m/s.
    pub velocity: f64,
    /// On φ̇, θ̇, ψ̇, rad/s.
    pub rate: f64,
}

impl SensorNoise {
    /// True when any σ is non-zero.
    pub fn is_on(&self) -> bool {
        [self.position, self.angle, self.velocity, self.rate]
            .iter()
            .any(|&v| v != 0.0)
    }

    /// σ per state, paper order (φ θ ψ x y z, then rates).
    fn per_state(&self) -> [f64; STATE_LEN] {
        let (a, p, r, v) = (self.angle, self.position, self.rate, self.velocity);
        [a, a, a, p, p, p, r, r, r, v, v, v]
    }
}

/// The actuators between the saturated commands and the plant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Actuator {
    /// Time constant T of a first-order lag on U1–U4, s (0 = no lag).
    pub time_constant: f64,
}

/// The sensor of a run: adds σ·n to each state from its own stream (16 + j).
#[derive(Clone, Debug)]
pub(crate) struct Sensor {
    sigma: [f64; STATE_LEN],
    streams: Vec<(usize, Stream)>,
}

impl Sensor {
    /// The sensor of `noise`, or `None` when it is off.
    pub fn new(noise: &SensorNoise, seed: u64) -> Option<Self> {
        if !noise.is_on() {
            return None;
        }
        let sigma = noise.per_state();
        let streams = (0..STATE_LEN)
            .filter(|&j| sigma[j] != 0.0)
            .map(|j| (j, Stream::new(seed, random::sensor_stream(j))))
            .collect();
        Some(Self { sigma, streams })
    }

    /// What the controllers see of `s` this step: s + σ·n, a fresh normal per
    /// noisy state, with the sin/cos of its angles (cold: off in the paper's runs).
    #[cold]
    #[inline(never)]
    pub fn measure(&mut self, s: State, model: &Plant) -> (State, AngleTrig) {
        let mut v = s.to_array();
        for (j, stream) in &mut self.streams {
            v[*j] += self.sigma[*j] * stream.normal();
        }
        let m = State::from_array(&v);
        (m, model.trig(&m))
    }
}

/// The first-order actuator lag U̇ = (ū − U)/T, advanced exactly once per step:
/// U_{k+1} = ū_k + (U_k − ū_k)·e^{−dt/T}.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Lag {
    decay: f64,
    /// U_k, the inputs the plant gets during step k.
    pub u: Inputs,
}

impl Lag {
    /// The lag of `a` at step dt, starting from hover thrust m·g of the true
    /// plant and zero torques; `None` when T = 0.
    pub fn new(a: &Actuator, dt: f64, plant: &Params) -> Option<Self> {
        (a.time_constant > 0.0).then(|| Self {
            decay: math::exp(-dt / a.time_constant),
            u: Inputs {
                u1: plant.m * plant.g,
                u2: 0.0,
                u3: 0.0,
                u4: 0.0,
            },
        })
    }

    /// Moves U_k to U_{k+1} towards the step's saturated commands `target`.
    #[cold]
    #[inline(never)]
    pub fn advance(&mut self, target: &Inputs) {
        let e = self.decay;
        let f = |u: f64, c: f64| c + (u - c) * e;
        self.u = Inputs {
            u1: f(self.u.u1, target.u1),
            u2: f(self.u.u2, target.u2),
            u3: f(self.u.u3, target.u3),
            u4: f(self.u.u4, target.u4),
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FIELDS names exactly the fields of a true plant, as a config spells them.
    #[test]
    fn plant_fields_are_the_struct_fields() {
        let all = PlantOverride {
            m: Some(1.0),
            ix: Some(1.0),
            iy: Some(1.0),
            iz: Some(1.0),
            g: Some(1.0),
        };
        let v = serde_json::to_value(all).unwrap();
        let mut got: Vec<&str> = v.as_object().unwrap().keys().map(String::as_str).collect();
        let mut want = PlantOverride::FIELDS.to_vec();
        want.sort_unstable();
        got.sort_unstable();
        assert_eq!(got, want);
    }

    /// The lag is the exact solution of U̇ = (ū − U)/T for a held ū: after
    /// n steps U = ū + (U₀ − ū)e^{−n dt/T}, and it starts at m·g of the true plant.
    #[test]
    fn lag_is_exact_first_order() {
        let p = Params {
            m: 0.78,
            ..Params::default()
        };
        let mut lag = Lag::new(
            &Actuator {
                time_constant: 0.05,
            },
            1e-3,
            &p,
        )
        .unwrap();
        assert_eq!(lag.u.u1, 0.78 * 9.81);
        let target = Inputs {
            u1: 10.0,
            u2: 1.0,
            u3: -1.0,
            u4: 0.5,
        };
        for _ in 0..50 {
            lag.advance(&target);
        }
        let want = |u0: f64, c: f64| c + (u0 - c) * math::exp(-50.0 * 1e-3 / 0.05);
        assert!((lag.u.u1 - want(0.78 * 9.81, 10.0)).abs() < 1e-12);
        assert!((lag.u.u2 - want(0.0, 1.0)).abs() < 1e-12);
        assert!((lag.u.u3 - want(0.0, -1.0)).abs() < 1e-12);
        assert!(Lag::new(&Actuator::default(), 1e-3, &p).is_none());
    }

    /// The sensor adds σ·n only to the states whose σ is set, from stream 16 + j.
    #[test]
    fn sensor_noises_only_what_is_set() {
        let noise = SensorNoise {
            position: 0.01,
            ..SensorNoise::default()
        };
        let mut sensor = Sensor::new(&noise, 3).unwrap();
        let s = State::default();
        let m = sensor
            .measure(s, &Plant::new(&Params::default()))
            .0
            .to_array();
        let mut z = Stream::new(3, random::sensor_stream(5));
        assert_eq!(m[5], 0.01 * z.normal());
        assert!(m[3] != 0.0 && m[4] != 0.0);
        assert!(m[..3].iter().chain(&m[6..]).all(|&v| v == 0.0));
        assert!(Sensor::new(&SensorNoise::default(), 0).is_none());
    }
}
