//! The disturbance Δ added to each subsystem's acceleration: the time-varying
//! disturbance of Eq. 50 plus any list of extra terms (spec/studies.md §2):
//! sines, steps, pulses, "1 − cosine" gusts and coloured noise, on any axes.

use crate::axes::{Axis, PerAxis};
use crate::math;
use crate::random::{self, Stream};
use serde::de::{self, Deserializer, SeqAccess, Visitor};
use serde::ser::{SerializeSeq, Serializer};
use serde::{Deserialize, Serialize};

/// `Δ(t) = scale · (bias + amplitude · sin(omega·t) + Σ terms)` on each
/// subsystem, as an acceleration (m/s² on x, y, z; rad/s² on φ, θ, ψ). Eq. 50
/// is the default: biases 0.5, 0.5, 0.5 (x, y, z) and 0.3, 0.5, 1.0 (φ, θ, ψ),
/// amplitude 0.1, ω = 1 rad/s, no extra terms.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Disturbance {
    /// Off means Δ ≡ 0 (the paper's Table 3 run), extra terms included.
    pub enabled: bool,
    /// Multiplies the whole disturbance, extra terms included.
    pub scale: f64,
    /// Constant part per subsystem.
    pub bias: PerAxis<f64>,
    /// Sine amplitude per subsystem.
    pub amplitude: PerAxis<f64>,
    /// Angular frequency of the sine, rad/s.
    pub omega: f64,
    /// Extra terms beyond Eq. 50 (none in the paper), added in list order.
    #[serde(default)]
    pub terms: Vec<Term>,
}

/// Most extra disturbance terms in one config.
pub const MAX_TERMS: usize = 64;

/// One extra disturbance term (spec/studies.md §2), on the axes it names. t is
/// simulation time, s; values are accelerations in Δ's units.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Term {
    /// `bias + amp·sin(omega·t + phase)`.
    Sine {
        /// Axes it acts on.
        axes: AxisSet,
        /// Constant part.
        bias: f64,
        /// Amplitude.
        amp: f64,
        /// Angular frequency, rad/s.
        omega: f64,
        /// Phase, rad.
        phase: f64,
    },
    /// `value` for t ≥ t0, else 0.
    Step {
        /// Axes it acts on.
        axes: AxisSet,
        /// Start, s.
        t0: f64,
        /// Value from t0 on.
        value: f64,
    },
    /// `value` for t0 ≤ t < t0 + width, else 0.
    Pulse {
        /// Axes it acts on.
        axes: AxisSet,
        /// Start, s.
        t0: f64,
        /// Duration, s.
        width: f64,
        /// Value while on.
        value: f64,
    },
    /// The "1 − cosine" discrete gust: `(peak/2)(1 − cos(2π(t − t0)/length))`
    /// for t0 ≤ t ≤ t0 + length, else 0. It peaks at t0 + length/2.
    Gust {
        /// Axes it acts on.
        axes: AxisSet,
        /// Start, s.
        t0: f64,
        /// Duration, s.
        length: f64,
        /// Peak value.
        peak: f64,
    },
    /// Coloured (Ornstein–Uhlenbeck) noise of standard deviation `sigma` and
    /// correlation time `corr_time` (s), held over each step and advanced once
    /// per step by its exact discretisation, from the axis's random stream.
    Noise {
        /// Axes it acts on.
        axes: AxisSet,
        /// Stationary standard deviation.
        sigma: f64,
        /// Correlation time T, s.
        corr_time: f64,
    },
}

impl Term {
    /// The axes the term acts on.
    pub fn axes(&self) -> &AxisSet {
        match self {
            Term::Sine { axes, .. }
            | Term::Step { axes, .. }
            | Term::Pulse { axes, .. }
            | Term::Gust { axes, .. }
            | Term::Noise { axes, .. } => axes,
        }
    }

    /// The term's value at t (noise: 0, it is a state; see [`DisturbanceEval`]).
    #[inline]
    fn at(&self, t: f64) -> f64 {
        match *self {
            Term::Sine {
                bias,
                amp,
                omega,
                phase,
                ..
            } => bias + amp * math::sin(omega * t + phase),
            Term::Step { t0, value, .. } => {
                if t >= t0 {
                    value
                } else {
                    0.0
                }
            }
            Term::Pulse {
                t0, width, value, ..
            } => {
                if t >= t0 && t < t0 + width {
                    value
                } else {
                    0.0
                }
            }
            Term::Gust {
                t0, length, peak, ..
            } => {
                if t >= t0 && t <= t0 + length {
                    0.5 * peak * (1.0 - math::cos(2.0 * core::f64::consts::PI * (t - t0) / length))
                } else {
                    0.0
                }
            }
            Term::Noise { .. } => 0.0,
        }
    }
}

/// A set of axes, written `"all"` or as a list of ids (`["x", "z"]`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[cfg_attr(feature = "typescript", tsify(type = "\"all\" | string[]"))]
pub struct AxisSet(pub PerAxis<bool>);

impl AxisSet {
    /// Every axis.
    pub fn all() -> Self {
        Self(PerAxis::all(true))
    }
    /// The given axes.
    pub fn of(axes: &[Axis]) -> Self {
        Self(PerAxis::from_fn(|a| axes.contains(&a)))
    }
    /// Whether `a` is in the set.
    pub fn contains(&self, a: Axis) -> bool {
        self.0[a]
    }
    /// The axes in the set, loop order.
    pub fn iter(&self) -> impl Iterator<Item = Axis> + '_ {
        Axis::ALL.into_iter().filter(|&a| self.0[a])
    }
    /// True when no axis is in the set.
    pub fn is_empty(&self) -> bool {
        self.iter().next().is_none()
    }
}

impl Serialize for AxisSet {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if *self == Self::all() {
            return s.serialize_str("all");
        }
        let mut seq = s.serialize_seq(None)?;
        for a in self.iter() {
            seq.serialize_element(a.id())?;
        }
        seq.end()
    }
}

impl<'de> Deserialize<'de> for AxisSet {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        const EXPECTED: &str = "\"all\" or a list of axes (x, y, z, phi, theta, psi)";
        fn axis<E: de::Error>(id: &str) -> Result<Axis, E> {
            Axis::ALL.into_iter().find(|a| a.id() == id).ok_or_else(|| {
                E::custom(format!(
                    "unknown axis `{id}`; expected one of x, y, z, phi, theta, psi"
                ))
            })
        }
        impl<'de> Visitor<'de> for V {
            type Value = AxisSet;
            fn expecting(&self, f: &mut core::fmt::Formatter) -> core::fmt::Result {
                f.write_str(EXPECTED)
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<AxisSet, E> {
                if v == "all" {
                    Ok(AxisSet::all())
                } else {
                    Ok(AxisSet::of(&[axis(v)?]))
                }
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<AxisSet, A::Error> {
                let mut set = AxisSet::default();
                while let Some(id) = seq.next_element::<String>()? {
                    let a = axis(&id)?;
                    if set.0[a] {
                        return Err(de::Error::custom(format!("axis `{id}` listed twice")));
                    }
                    set.0[a] = true;
                }
                Ok(set)
            }
        }
        d.deserialize_any(V)
    }
}

impl Default for Disturbance {
    fn default() -> Self {
        Self::eq50()
    }
}

impl Disturbance {
    /// Eq. 50.
    pub fn eq50() -> Self {
        Self {
            enabled: true,
            scale: 1.0,
            bias: PerAxis {
                x: 0.5,
                y: 0.5,
                z: 0.5,
                phi: 0.3,
                theta: 0.5,
                psi: 1.0,
            },
            amplitude: PerAxis::all(0.1),
            omega: 1.0,
            terms: Vec::new(),
        }
    }
    /// No disturbance.
    pub fn none() -> Self {
        Self {
            enabled: false,
            ..Self::eq50()
        }
    }
    /// Only the given terms (Eq. 50's bias and sine zero).
    pub fn only(terms: Vec<Term>) -> Self {
        Self {
            enabled: true,
            scale: 1.0,
            bias: PerAxis::all(0.0),
            amplitude: PerAxis::all(0.0),
            omega: 1.0,
            terms,
        }
    }
}

/// One coloured-noise term on one axis, as the step loop advances it.
#[derive(Clone, Debug)]
struct NoiseState {
    axis: Axis,
    /// Current value n_k (scale folded in).
    n: f64,
    /// e^{−dt/T}.
    decay: f64,
    /// scale·σ·sqrt(1 − e^{−2dt/T}).
    kick: f64,
}

/// A disturbance ready to evaluate in the step loop (scale folded in).
#[derive(Clone, Debug)]
pub struct DisturbanceEval {
    on: bool,
    omega: f64,
    /// scale·bias per subsystem.
    bias: PerAxis<f64>,
    /// scale·amplitude per subsystem.
    amp: PerAxis<f64>,
    /// (sin, cos − 1) of ω·dt/2 and ω·dt, for [`DisturbanceEval::stages`].
    half: (f64, f64),
    full: (f64, f64),
    dt: f64,
    scale: f64,
    /// Whether there are extra terms or noise at all.
    extra: bool,
    /// The continuous extra terms (empty in the paper's runs).
    terms: Vec<Term>,
    /// The noise terms, one state per (term, axis), list order.
    noise: Vec<NoiseState>,
    /// Per-axis random streams of the noise terms (index: [`Axis::index`]).
    streams: Vec<(Axis, Stream)>,
}

impl DisturbanceEval {
    /// Prepares `d` for evaluation, with RK4 stages dt apart and noise drawn
    /// from the run's `seed` (the axis streams of spec/studies.md §1).
    pub fn new(d: &Disturbance, dt: f64, seed: u64) -> Self {
        let on = d.enabled && d.scale != 0.0;
        let mut eval = Self {
            on,
            omega: d.omega,
            bias: d.bias.map(|b| d.scale * b),
            amp: d.amplitude.map(|a| d.scale * a),
            half: math::rotation(0.5 * d.omega * dt),
            full: math::rotation(d.omega * dt),
            dt,
            scale: d.scale,
            extra: false,
            terms: Vec::new(),
            noise: Vec::new(),
            streams: Vec::new(),
        };
        if !on {
            return eval;
        }
        for term in &d.terms {
            match *term {
                Term::Noise {
                    axes,
                    sigma,
                    corr_time,
                } => {
                    let decay = math::exp(-dt / corr_time);
                    let kick = d.scale * sigma * math::sqrt(1.0 - decay * decay);
                    for axis in axes.iter() {
                        // n₀ = σ·w₀ from the axis's stream.
                        let w = eval.stream(axis, seed).normal();
                        eval.noise.push(NoiseState {
                            axis,
                            n: d.scale * sigma * w,
                            decay,
                            kick,
                        });
                    }
                }
                _ => eval.terms.push(term.clone()),
            }
        }
        eval.extra = !(eval.terms.is_empty() && eval.noise.is_empty());
        eval
    }

    /// The random stream of `axis`'s noise (made on first use).
    fn stream(&mut self, axis: Axis, seed: u64) -> &mut Stream {
        let i = match self.streams.iter().position(|(a, _)| *a == axis) {
            Some(i) => i,
            None => {
                let s = Stream::new(seed, random::disturbance_stream(axis.index()));
                self.streams.push((axis, s));
                self.streams.len() - 1
            }
        };
        &mut self.streams[i].1
    }

    /// `bias + amp·s` on every subsystem.
    #[inline(always)]
    fn with_sine(&self, s: f64) -> PerAxis<f64> {
        self.bias.zip_with(&self.amp, |b, a| b + a * s)
    }

    /// Adds the extra terms at the three stage times (out of line and cold:
    /// the paper's runs have none and keep a small step loop).
    #[cold]
    #[inline(never)]
    fn add_stage_terms(&self, d: &mut [PerAxis<f64>; 3], t: f64) {
        let times = [t, t + 0.5 * self.dt, t + self.dt];
        for (d, t) in d.iter_mut().zip(times) {
            self.add_terms(d, t);
        }
    }

    /// Adds scale·(the extra terms at t) and the held noise to `d`.
    fn add_terms(&self, d: &mut PerAxis<f64>, t: f64) {
        for term in &self.terms {
            let v = self.scale * term.at(t);
            for a in term.axes().iter() {
                d[a] += v;
            }
        }
        for n in &self.noise {
            d[n.axis] += n.n;
        }
    }

    /// Δ at the RK4 stage times t, t + dt/2 and t + dt. Eq. 50 comes from one
    /// sin/cos of ωt: `sin(ωt + a) = s + (s (cos a − 1) + c sin a)` with the
    /// constant rotations a = ω dt/2 and ω dt (exact algebra; an ulp from
    /// evaluating each sine). Extra terms are evaluated at each stage time;
    /// noise is held over the step.
    #[inline(always)]
    pub fn stages(&self, t: f64) -> [PerAxis<f64>; 3] {
        if !self.on {
            return [PerAxis::default(); 3];
        }
        let sc = math::sin_cos(self.omega * t);
        let mut d = [
            sc.0,
            math::rotate(sc, self.half).0,
            math::rotate(sc, self.full).0,
        ]
        .map(|s| self.with_sine(s));
        if self.extra {
            self.add_stage_terms(&mut d, t);
        }
        d
    }

    /// Δ at time t (noise: its current held value).
    pub fn at(&self, t: f64) -> PerAxis<f64> {
        if !self.on {
            return PerAxis::default();
        }
        let mut d = self.with_sine(math::sin(self.omega * t));
        self.add_terms(&mut d, t);
        d
    }

    /// Advances the noise terms by one step (no-op without noise):
    /// n_{k+1} = n_k·e^{−dt/T} + σ·sqrt(1 − e^{−2dt/T})·w_{k+1}, the draws
    /// of one axis in list order.
    #[inline(always)]
    pub fn advance(&mut self) {
        if self.extra {
            self.advance_noise();
        }
    }

    #[cold]
    #[inline(never)]
    fn advance_noise(&mut self) {
        for i in 0..self.noise.len() {
            let axis = self.noise[i].axis;
            // Streams exist for every noise axis (made in `new`).
            let w = match self.streams.iter_mut().find(|(a, _)| *a == axis) {
                Some((_, s)) => s.normal(),
                None => 0.0,
            };
            let n = &mut self.noise[i];
            n.n = n.n * n.decay + n.kick * w;
        }
    }
}
