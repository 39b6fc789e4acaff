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

/// The kind of an extra disturbance term.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum TermKind {
    /// `bias + amp·sin(omega·t + phase)` (bias and phase default to 0).
    #[default]
    Sine,
    /// `value` for t ≥ t0, else 0.
    Step,
    /// `value` for t0 ≤ t < t0 + width, else 0.
    Pulse,
    /// The "1 − cosine" discrete gust, `(peak/2)(1 − cos(2π(t − t0)/length))`
    /// for t0 ≤ t ≤ t0 + length, else 0; it peaks at t0 + length/2.
    Gust,
    /// Coloured (Ornstein–Uhlenbeck) noise of standard deviation `sigma` and
    /// correlation time `corr_time` (s), held over each step and advanced once
    /// per step by its exact discretisation, from the axis's random stream.
    Noise,
}

impl TermKind {
    /// The id written in configs.
    pub const fn id(self) -> &'static str {
        match self {
            TermKind::Sine => "sine",
            TermKind::Step => "step",
            TermKind::Pulse => "pulse",
            TermKind::Gust => "gust",
            TermKind::Noise => "noise",
        }
    }

    /// The kind's fields, each with whether it may be left out (as 0).
    pub const fn fields(self) -> &'static [(&'static str, bool)] {
        match self {
            TermKind::Sine => &[
                ("bias", true),
                ("amp", false),
                ("omega", false),
                ("phase", true),
            ],
            TermKind::Step => &[("t0", false), ("value", false)],
            TermKind::Pulse => &[("t0", false), ("width", false), ("value", false)],
            TermKind::Gust => &[("t0", false), ("length", false), ("peak", false)],
            TermKind::Noise => &[("sigma", false), ("corr_time", false)],
        }
    }
}

/// One extra disturbance term as a config writes it (spec/studies.md §2):
/// its `kind`, the `axes` it acts on, and that kind's fields (see
/// [`TermKind::fields`]); t is simulation time, s, and values are
/// accelerations in Δ's units. A flat record rather than a tagged enum: it
/// parses in a fraction of the code, and a missing or foreign field is
/// reported by its own path. [`Term::shape`] reads it as a [`Shape`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
#[allow(missing_docs)]
pub struct Term {
    /// Which term.
    pub kind: TermKind,
    /// Axes it acts on.
    pub axes: AxisSet,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bias: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub amp: Option<f64>,
    /// rad/s
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub omega: Option<f64>,
    /// rad
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub phase: Option<f64>,
    /// s
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub t0: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub value: Option<f64>,
    /// s
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub width: Option<f64>,
    /// s
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sigma: Option<f64>,
    /// s
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub corr_time: Option<f64>,
}

/// Every optional field of a [`Term`], by name.
const TERM_FIELDS: [&str; 11] = [
    "bias",
    "amp",
    "omega",
    "phase",
    "t0",
    "value",
    "width",
    "length",
    "peak",
    "sigma",
    "corr_time",
];

/// A term's field that does not fit its kind.
#[derive(Clone, Debug, PartialEq)]
pub enum TermFieldError {
    /// A field the kind needs is absent.
    Missing(&'static str),
    /// A field of another kind is present (with its value).
    Foreign(&'static str, f64),
}

/// An extra term read for evaluation (see [`TermKind`] for each formula).
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)]
pub enum Shape {
    Sine {
        bias: f64,
        amp: f64,
        omega: f64,
        phase: f64,
    },
    Step {
        t0: f64,
        value: f64,
    },
    Pulse {
        t0: f64,
        width: f64,
        value: f64,
    },
    Gust {
        t0: f64,
        length: f64,
        peak: f64,
    },
    Noise {
        sigma: f64,
        corr_time: f64,
    },
}

impl Term {
    fn of(kind: TermKind, axes: AxisSet, set: &[(&str, f64)]) -> Self {
        let mut t = Term {
            kind,
            axes,
            ..Term::default()
        };
        for &(name, v) in set {
            if let Some(slot) = t.field_mut(name) {
                *slot = Some(v);
            }
        }
        t
    }
    /// A sine term.
    pub fn sine(axes: AxisSet, bias: f64, amp: f64, omega: f64, phase: f64) -> Self {
        let f = [
            ("bias", bias),
            ("amp", amp),
            ("omega", omega),
            ("phase", phase),
        ];
        Self::of(TermKind::Sine, axes, &f)
    }
    /// A step term.
    pub fn step(axes: AxisSet, t0: f64, value: f64) -> Self {
        Self::of(TermKind::Step, axes, &[("t0", t0), ("value", value)])
    }
    /// A pulse term.
    pub fn pulse(axes: AxisSet, t0: f64, width: f64, value: f64) -> Self {
        let f = [("t0", t0), ("width", width), ("value", value)];
        Self::of(TermKind::Pulse, axes, &f)
    }
    /// A 1 − cos gust.
    pub fn gust(axes: AxisSet, t0: f64, length: f64, peak: f64) -> Self {
        let f = [("t0", t0), ("length", length), ("peak", peak)];
        Self::of(TermKind::Gust, axes, &f)
    }
    /// Coloured noise.
    pub fn noise(axes: AxisSet, sigma: f64, corr_time: f64) -> Self {
        Self::of(
            TermKind::Noise,
            axes,
            &[("sigma", sigma), ("corr_time", corr_time)],
        )
    }

    /// A field by name.
    pub fn field(&self, name: &str) -> Option<f64> {
        let t = self;
        match name {
            "bias" => t.bias,
            "amp" => t.amp,
            "omega" => t.omega,
            "phase" => t.phase,
            "t0" => t.t0,
            "value" => t.value,
            "width" => t.width,
            "length" => t.length,
            "peak" => t.peak,
            "sigma" => t.sigma,
            "corr_time" => t.corr_time,
            _ => None,
        }
    }

    fn field_mut(&mut self, name: &str) -> Option<&mut Option<f64>> {
        let t = self;
        Some(match name {
            "bias" => &mut t.bias,
            "amp" => &mut t.amp,
            "omega" => &mut t.omega,
            "phase" => &mut t.phase,
            "t0" => &mut t.t0,
            "value" => &mut t.value,
            "width" => &mut t.width,
            "length" => &mut t.length,
            "peak" => &mut t.peak,
            "sigma" => &mut t.sigma,
            "corr_time" => &mut t.corr_time,
            _ => return None,
        })
    }

    /// The term as its kind reads it: every field the kind needs present (the
    /// ones it may leave out as 0) and no field of another kind.
    pub fn shape(&self) -> Result<Shape, TermFieldError> {
        let fields = self.kind.fields();
        for name in TERM_FIELDS {
            if let Some(v) = self.field(name) {
                if !fields.iter().any(|(f, _)| *f == name) {
                    return Err(TermFieldError::Foreign(name, v));
                }
            }
        }
        let get = |name: &'static str| -> Result<f64, TermFieldError> {
            let optional = fields.iter().any(|&(f, o)| f == name && o);
            match self.field(name) {
                Some(v) => Ok(v),
                None if optional => Ok(0.0),
                None => Err(TermFieldError::Missing(name)),
            }
        };
        Ok(match self.kind {
            TermKind::Sine => Shape::Sine {
                bias: get("bias")?,
                amp: get("amp")?,
                omega: get("omega")?,
                phase: get("phase")?,
            },
            TermKind::Step => Shape::Step {
                t0: get("t0")?,
                value: get("value")?,
            },
            TermKind::Pulse => Shape::Pulse {
                t0: get("t0")?,
                width: get("width")?,
                value: get("value")?,
            },
            TermKind::Gust => Shape::Gust {
                t0: get("t0")?,
                length: get("length")?,
                peak: get("peak")?,
            },
            TermKind::Noise => Shape::Noise {
                sigma: get("sigma")?,
                corr_time: get("corr_time")?,
            },
        })
    }
}

impl Shape {
    /// The term's value at t (noise: 0, it is a state; see [`DisturbanceEval`]).
    #[inline]
    fn at(&self, t: f64) -> f64 {
        match *self {
            Shape::Sine {
                bias,
                amp,
                omega,
                phase,
            } => bias + amp * math::sin(omega * t + phase),
            Shape::Step { t0, value } => {
                if t >= t0 {
                    value
                } else {
                    0.0
                }
            }
            Shape::Pulse { t0, width, value } => {
                if t >= t0 && t < t0 + width {
                    value
                } else {
                    0.0
                }
            }
            Shape::Gust { t0, length, peak } => {
                if t >= t0 && t <= t0 + length {
                    0.5 * peak * (1.0 - math::cos(2.0 * core::f64::consts::PI * (t - t0) / length))
                } else {
                    0.0
                }
            }
            Shape::Noise { .. } => 0.0,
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
    /// The continuous extra terms with their axes (empty in the paper's runs).
    terms: Vec<(AxisSet, Shape)>,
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
            // Validation has checked every term's fields; a term that still
            // does not read is left out rather than guessed at.
            let Ok(shape) = term.shape() else { continue };
            let axes = term.axes;
            match shape {
                Shape::Noise { sigma, corr_time } => {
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
                _ => eval.terms.push((axes, shape)),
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
    fn add_stage_terms(&self, mut d: [PerAxis<f64>; 3], t: f64) -> [PerAxis<f64>; 3] {
        let times = [t, t + 0.5 * self.dt, t + self.dt];
        for (d, t) in d.iter_mut().zip(times) {
            self.add_terms(d, t);
        }
        d
    }

    /// Adds scale·(the extra terms at t) and the held noise to `d`.
    fn add_terms(&self, d: &mut PerAxis<f64>, t: f64) {
        for (axes, shape) in &self.terms {
            let v = self.scale * shape.at(t);
            for a in axes.iter() {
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
    /// `EXTRA` false skips the extra terms' test (the step loop of the
    /// paper's runs, which have none: [`DisturbanceEval::has_extra`]).
    #[inline(always)]
    pub fn stages<const EXTRA: bool>(&self, t: f64) -> [PerAxis<f64>; 3] {
        if !self.on {
            return [PerAxis::default(); 3];
        }
        let sc = math::sin_cos(self.omega * t);
        let d = [
            self.with_sine(sc.0),
            self.with_sine(math::rotate(sc, self.half).0),
            self.with_sine(math::rotate(sc, self.full).0),
        ];
        if EXTRA && self.extra {
            return self.add_stage_terms(d, t);
        }
        d
    }

    /// Whether there are extra terms or noise.
    pub fn has_extra(&self) -> bool {
        self.extra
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
