//! The disturbance Δ added to each subsystem's acceleration: the time-varying
//! disturbance of Eq. 50 plus any list of extra terms (docs/studies.md §2):
//! sines, steps, pulses, "1 − cosine" gusts and coloured noise, on any axes.
//!
//! [`TERM_KINDS`] is the one table of term kinds: each kind's id, value and
//! fields (name, unit, whether it may be left out, allowed range, meaning).
//! The parser, the validation ([`Term::check`]), the catalogue the page
//! reads, and `docs/disturbances.md` ([`markdown_table`]) all come from it.

use crate::axes::{Axis, PerAxis};
use crate::error::rules::{fmt, positive, within, R};
use crate::error::ConfigError;
use crate::math;
use crate::random::{self, Stream};
use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::ser::{SerializeMap, SerializeSeq, Serializer};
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

/// Most fields of one term kind.
pub const MAX_TERM_FIELDS: usize = 4;

/// The kind of an extra disturbance term; its id, value and fields are its
/// entry in [`TERM_KINDS`] (same order).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(rename_all = "snake_case")]
pub enum TermKind {
    /// A sine with an offset.
    #[default]
    Sine,
    /// A step.
    Step,
    /// A rectangular pulse.
    Pulse,
    /// The "1 − cosine" discrete gust.
    Gust,
    /// Coloured (Ornstein–Uhlenbeck) noise, held over each step and advanced
    /// once per step by its exact discretisation, from the axis's random stream.
    Noise,
}

/// The allowed values of a term's field: `min ≤ v ≤ max`, or `0 < v ≤ max`
/// when `min_exclusive` (made only by [`Bounds::within`] and [`Bounds::positive`]).
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Bounds {
    min: f64,
    max: f64,
    min_exclusive: bool,
}

impl Bounds {
    /// `min ≤ v ≤ max`.
    pub const fn within(min: f64, max: f64) -> Self {
        Self {
            min,
            max,
            min_exclusive: false,
        }
    }
    /// `0 < v ≤ max`.
    pub const fn positive(max: f64) -> Self {
        Self {
            min: 0.0,
            max,
            min_exclusive: true,
        }
    }
    /// The rule on `v`, reported at `path` (the texts of [`crate::error::rules`]).
    pub fn check(&self, path: &str, v: f64) -> R {
        if self.min_exclusive {
            positive(path, v, self.max)
        } else {
            within(path, v, self.min, self.max)
        }
    }
    /// The range in words, for the docs: `−1e4 to 1e4`, `> 0, at most 1e4`.
    pub fn describe(&self) -> String {
        if self.min_exclusive {
            format!("greater than 0, at most {}", fmt(self.max))
        } else {
            format!("{} to {}", fmt(self.min), fmt(self.max))
        }
    }
}

/// One field of a term kind.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct TermField {
    /// Its key in the term (`peak`).
    pub name: &'static str,
    /// Its unit on x, y, z.
    pub unit: &'static str,
    /// Its unit on φ, θ, ψ (differs from `unit` only for accelerations).
    pub unit_attitude: &'static str,
    /// May be left out (then 0).
    pub optional: bool,
    /// The values allowed.
    pub range: Bounds,
    /// One line on what it is.
    pub meaning: &'static str,
}

/// One kind of extra disturbance term, as a config writes it and a front end lists it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct TermKindInfo {
    /// The `kind` written in configs.
    pub id: &'static str,
    /// Its value at time t (s), in words and symbols.
    pub value: &'static str,
    /// Its fields, in the order `Shape::at` reads them.
    pub fields: &'static [TermField],
}

/// A field in seconds (t0, widths, lengths, correlation times).
const fn secs(name: &'static str, range: Bounds, meaning: &'static str) -> TermField {
    TermField {
        name,
        unit: "s",
        unit_attitude: "s",
        optional: false,
        range,
        meaning,
    }
}

/// A field in Δ's units: m/s² on x, y, z, rad/s² on φ, θ, ψ.
const fn accel(
    name: &'static str,
    optional: bool,
    range: Bounds,
    meaning: &'static str,
) -> TermField {
    TermField {
        name,
        unit: "m/s²",
        unit_attitude: "rad/s²",
        optional,
        range,
        meaning,
    }
}

/// Times and values of terms: within ±1e4.
const SPAN: Bounds = Bounds::within(-1e4, 1e4);
/// Lengths of time: positive, at most 1e4 s.
const LENGTH: Bounds = Bounds::positive(1e4);

/// Every kind of extra disturbance term, in [`TermKind`] order: the one
/// place a kind's fields, units and ranges are written.
pub const TERM_KINDS: [TermKindInfo; 5] = [
    TermKindInfo {
        id: "sine",
        value: "bias + amp·sin(omega·t + phase)",
        fields: &[
            accel("bias", true, SPAN, "constant offset (0 when left out)"),
            accel("amp", false, SPAN, "amplitude of the sine"),
            TermField {
                name: "omega",
                unit: "rad/s",
                unit_attitude: "rad/s",
                optional: false,
                range: Bounds::within(-1e3, 1e3),
                meaning: "angular frequency",
            },
            TermField {
                name: "phase",
                unit: "rad",
                unit_attitude: "rad",
                optional: true,
                range: SPAN,
                meaning: "phase at t = 0 (0 when left out)",
            },
        ],
    },
    TermKindInfo {
        id: "step",
        value: "value for t ≥ t0, else 0",
        fields: &[
            secs("t0", SPAN, "time of the step"),
            accel("value", false, SPAN, "height of the step"),
        ],
    },
    TermKindInfo {
        id: "pulse",
        value: "value for t0 ≤ t < t0 + width, else 0",
        fields: &[
            secs("t0", SPAN, "start of the pulse"),
            secs("width", LENGTH, "duration of the pulse"),
            accel("value", false, SPAN, "height of the pulse"),
        ],
    },
    TermKindInfo {
        id: "gust",
        value: "(peak/2)(1 − cos(2π(t − t0)/length)) for t0 ≤ t ≤ t0 + length, else 0 (the \"1 − cosine\" discrete gust; it peaks at t0 + length/2)",
        fields: &[
            secs("t0", SPAN, "start of the gust"),
            secs("length", LENGTH, "duration of the gust"),
            accel("peak", false, SPAN, "largest value, at t0 + length/2"),
        ],
    },
    TermKindInfo {
        id: "noise",
        value: "coloured (Ornstein–Uhlenbeck) noise: n₀ = sigma·w₀, n_{k+1} = n_k·e^{−dt/T} + sigma·sqrt(1 − e^{−2dt/T})·w_{k+1} with T = corr_time, held over each step",
        fields: &[
            accel("sigma", false, Bounds::within(0.0, 1e4), "standard deviation"),
            secs("corr_time", LENGTH, "correlation time T"),
        ],
    },
];

impl TermKind {
    /// Every kind, in [`TERM_KINDS`] order.
    pub const ALL: [TermKind; 5] = [
        TermKind::Sine,
        TermKind::Step,
        TermKind::Pulse,
        TermKind::Gust,
        TermKind::Noise,
    ];

    /// The kind's entry in [`TERM_KINDS`].
    pub const fn info(self) -> &'static TermKindInfo {
        &TERM_KINDS[self as usize]
    }

    /// The id written in configs.
    pub const fn id(self) -> &'static str {
        self.info().id
    }

    /// The kind's fields.
    pub const fn fields(self) -> &'static [TermField] {
        self.info().fields
    }
}

/// The name of a field of any kind, as the table spells it.
fn known_field(name: &str) -> Option<&'static str> {
    TERM_KINDS
        .iter()
        .flat_map(|k| k.fields)
        .map(|f| f.name)
        .find(|n| *n == name)
}

/// One extra disturbance term as a config writes it (docs/studies.md §2):
/// its `kind`, the `axes` it acts on, and that kind's fields by name (see
/// [`TERM_KINDS`]); t is simulation time, s, and values are accelerations in
/// Δ's units. A flat record rather than a tagged enum: it parses in a
/// fraction of the code, and a missing or foreign field is reported by its
/// own path. [`Term::shape`] reads it for evaluation.
#[derive(Clone, Debug, Default, PartialEq)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[cfg_attr(
    feature = "typescript",
    tsify(type = "{ kind: TermKind; axes: AxisSet; [field: string]: number | string | string[] }")
)]
pub struct Term {
    /// Which term.
    pub kind: TermKind,
    /// Axes it acts on.
    pub axes: AxisSet,
    /// The fields given, by name, in name order: each a field of some kind
    /// in [`TERM_KINDS`] (the parser refuses any other name; validation, a
    /// name of another kind). A short list rather than a map: a term has at
    /// most a few, and the Wasm module stays smaller.
    values: Vec<(&'static str, f64)>,
}

/// A term's field that does not fit its kind.
#[derive(Clone, Debug, PartialEq)]
pub enum TermFieldError {
    /// A field the kind needs is absent.
    Missing(&'static str),
    /// A field of another kind is present (with its value).
    Foreign(&'static str, f64),
}

/// An extra term read for evaluation: its kind and its fields' values in the
/// kind's order in [`TERM_KINDS`], those left out as 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Shape {
    kind: TermKind,
    v: [f64; MAX_TERM_FIELDS],
}

impl Term {
    /// A term of `kind` with its fields' values in the kind's order.
    fn of(kind: TermKind, axes: AxisSet, values: &[f64]) -> Self {
        let mut t = Term {
            kind,
            axes,
            values: Vec::new(),
        };
        for (f, v) in kind.fields().iter().zip(values) {
            t.set(f.name, Some(*v));
        }
        t
    }
    /// A sine term.
    pub fn sine(axes: AxisSet, bias: f64, amp: f64, omega: f64, phase: f64) -> Self {
        Self::of(TermKind::Sine, axes, &[bias, amp, omega, phase])
    }
    /// A step term.
    pub fn step(axes: AxisSet, t0: f64, value: f64) -> Self {
        Self::of(TermKind::Step, axes, &[t0, value])
    }
    /// A pulse term.
    pub fn pulse(axes: AxisSet, t0: f64, width: f64, value: f64) -> Self {
        Self::of(TermKind::Pulse, axes, &[t0, width, value])
    }
    /// A 1 − cos gust.
    pub fn gust(axes: AxisSet, t0: f64, length: f64, peak: f64) -> Self {
        Self::of(TermKind::Gust, axes, &[t0, length, peak])
    }
    /// Coloured noise.
    pub fn noise(axes: AxisSet, sigma: f64, corr_time: f64) -> Self {
        Self::of(TermKind::Noise, axes, &[sigma, corr_time])
    }

    /// A field by name.
    pub fn get(&self, name: &str) -> Option<f64> {
        self.find(name).ok().map(|i| self.values[i].1)
    }

    /// Sets (`Some`) or leaves out (`None`) a field; says whether it was given.
    pub fn set(&mut self, name: &'static str, v: Option<f64>) -> bool {
        match (self.find(name), v) {
            (Ok(i), Some(v)) => self.values[i].1 = v,
            (Ok(i), None) => _ = self.values.remove(i),
            (Err(i), Some(v)) => self.values.insert(i, (name, v)),
            (Err(_), None) => return false,
        }
        true
    }

    /// The fields given, in name order.
    pub fn values(&self) -> impl Iterator<Item = (&'static str, f64)> + '_ {
        self.values.iter().copied()
    }

    fn find(&self, name: &str) -> Result<usize, usize> {
        self.values.binary_search_by(|(n, _)| (*n).cmp(name))
    }

    /// The term as its kind reads it: every field the kind needs present (the
    /// ones it may leave out as 0) and no field of another kind.
    pub fn shape(&self) -> Result<Shape, TermFieldError> {
        let fields = self.kind.fields();
        if let Some((name, v)) = self
            .values()
            .find(|(name, _)| !fields.iter().any(|f| f.name == *name))
        {
            return Err(TermFieldError::Foreign(name, v));
        }
        let mut v = [0.0; MAX_TERM_FIELDS];
        for (slot, f) in v.iter_mut().zip(fields) {
            *slot = match self.get(f.name) {
                Some(x) => x,
                None if f.optional => 0.0,
                None => return Err(TermFieldError::Missing(f.name)),
            };
        }
        Ok(Shape { kind: self.kind, v })
    }

    /// Validation at `path` (`disturbance.terms.3`): axes named, exactly its
    /// kind's fields, each finite and in its range.
    pub fn check(&self, path: &str) -> R {
        if self.axes.is_empty() {
            return Err(ConfigError::invalid(
                format!("{path}.axes"),
                "[]",
                "must name at least one axis (x, y, z, phi, theta, psi) or be \"all\"",
            ));
        }
        let kind = self.kind.id();
        let fields = self.kind.fields();
        let names = || fields.iter().map(|f| f.name).collect::<Vec<_>>().join(", ");
        let shape = match self.shape() {
            Ok(s) => s,
            Err(TermFieldError::Missing(name)) => {
                return Err(ConfigError::invalid(
                    format!("{path}.{name}"),
                    "missing",
                    format!("a {kind} term needs {name} (its fields: {})", names()),
                ))
            }
            Err(TermFieldError::Foreign(name, v)) => {
                return Err(ConfigError::invalid(
                    format!("{path}.{name}"),
                    fmt(v),
                    format!("is not a field of a {kind} term (its fields: {})", names()),
                ))
            }
        };
        fields
            .iter()
            .zip(shape.v)
            .try_for_each(|(f, v)| f.range.check(&format!("{path}.{}", f.name), v))
    }
}

impl Serialize for Term {
    /// `kind`, `axes`, then the fields in the kind's order (any of another kind after them).
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(2 + self.values.len()))?;
        m.serialize_entry("kind", &self.kind)?;
        m.serialize_entry("axes", &self.axes)?;
        let own = self.kind.fields().iter().map(|f| f.name);
        for name in own.clone() {
            if let Some(v) = self.get(name) {
                m.serialize_entry(name, &v)?;
            }
        }
        for (name, v) in self.values() {
            if !own.clone().any(|n| n == name) {
                m.serialize_entry(name, &v)?;
            }
        }
        m.end()
    }
}

impl<'de> Deserialize<'de> for Term {
    /// `kind` and `axes` (both needed), and any field of [`TERM_KINDS`]
    /// (`null`: left out); any other key is an unknown field.
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        struct V;
        impl<'de> Visitor<'de> for V {
            type Value = Term;
            fn expecting(&self, f: &mut core::fmt::Formatter) -> core::fmt::Result {
                f.write_str("a disturbance term: kind, axes and the kind's fields")
            }
            fn visit_map<A: MapAccess<'de>>(self, mut map: A) -> Result<Term, A::Error> {
                let (mut kind, mut axes) = (None, None);
                let mut t = Term::default();
                let mut seen: Vec<&'static str> = Vec::new();
                while let Some(key) = map.next_key::<String>()? {
                    let twice = match key.as_str() {
                        "kind" => kind.replace(map.next_value::<TermKind>()?).is_some(),
                        "axes" => axes.replace(map.next_value::<AxisSet>()?).is_some(),
                        _ => {
                            let Some(name) = known_field(&key) else {
                                let mut known = vec!["kind", "axes"];
                                for n in TERM_KINDS.iter().flat_map(|k| k.fields).map(|f| f.name) {
                                    if !known.contains(&n) {
                                        known.push(n);
                                    }
                                }
                                return Err(de::Error::custom(format!(
                                    "unknown field `{key}`, expected one of {}",
                                    known.join(", ")
                                )));
                            };
                            t.set(name, map.next_value::<Option<f64>>()?);
                            let twice = seen.contains(&name);
                            seen.push(name);
                            twice
                        }
                    };
                    if twice {
                        return Err(de::Error::custom(format!("duplicate field `{key}`")));
                    }
                }
                t.kind = kind.ok_or_else(|| de::Error::missing_field("kind"))?;
                t.axes = axes.ok_or_else(|| de::Error::missing_field("axes"))?;
                Ok(t)
            }
        }
        d.deserialize_map(V)
    }
}

impl Shape {
    /// The term's value at t (noise: 0, it is a state; see [`DisturbanceEval`]).
    /// Each kind reads its fields in its order in [`TERM_KINDS`].
    #[inline]
    fn at(&self, t: f64) -> f64 {
        match self.kind {
            TermKind::Sine => {
                let [bias, amp, omega, phase] = self.v;
                bias + amp * math::sin(omega * t + phase)
            }
            TermKind::Step => {
                let [t0, value, ..] = self.v;
                if t >= t0 {
                    value
                } else {
                    0.0
                }
            }
            TermKind::Pulse => {
                let [t0, width, value, _] = self.v;
                if t >= t0 && t < t0 + width {
                    value
                } else {
                    0.0
                }
            }
            TermKind::Gust => {
                let [t0, length, peak, _] = self.v;
                if t >= t0 && t <= t0 + length {
                    0.5 * peak * (1.0 - math::cos(2.0 * core::f64::consts::PI * (t - t0) / length))
                } else {
                    0.0
                }
            }
            TermKind::Noise => 0.0,
        }
    }
}

/// The table of term kinds as Markdown (`docs/disturbances.md` holds it; a
/// test checks that it is current): one row per field.
pub fn markdown_table() -> String {
    let mut out = String::from("| kind | value | field | unit | may be left out | allowed | meaning |\n|---|---|---|---|---|---|---|\n");
    for k in &TERM_KINDS {
        for (i, f) in k.fields.iter().enumerate() {
            let (kind, value) = if i == 0 {
                (format!("`{}`", k.id), k.value.replace('|', "\\|"))
            } else {
                (String::new(), String::new())
            };
            let unit = if f.unit == f.unit_attitude {
                f.unit.to_string()
            } else {
                format!("{} ({} on φ, θ, ψ)", f.unit, f.unit_attitude)
            };
            out += &format!(
                "| {kind} | {value} | `{}` | {unit} | {} | {} | {} |\n",
                f.name,
                if f.optional { "yes (0)" } else { "no" },
                f.range.describe(),
                f.meaning
            );
        }
    }
    out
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
    /// from the run's `seed` (the axis streams of docs/studies.md §1).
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
            match shape.kind {
                TermKind::Noise => {
                    // Its fields in table order: sigma, corr_time.
                    let [sigma, corr_time, ..] = shape.v;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The table and the enum agree: kind i of [`TermKind::ALL`] is entry i
    /// of [`TERM_KINDS`] and its serde name is the entry's id; a kind's fields
    /// are distinct and fit [`Shape`]; a name shared by kinds means the same
    /// unit in each (a config's `t0` is in seconds whatever the kind).
    #[test]
    fn table_matches_the_kinds() {
        for (i, k) in TermKind::ALL.into_iter().enumerate() {
            assert_eq!(k as usize, i);
            assert_eq!(serde_json::to_value(k).unwrap(), k.id());
            let names: Vec<_> = k.fields().iter().map(|f| f.name).collect();
            assert!(names.len() <= MAX_TERM_FIELDS, "{names:?}");
            for (j, n) in names.iter().enumerate() {
                assert!(!names[..j].contains(n), "{} lists {n} twice", k.id());
            }
        }
        let all: Vec<&TermField> = TERM_KINDS.iter().flat_map(|k| k.fields).collect();
        for a in &all {
            for b in all.iter().filter(|b| b.name == a.name) {
                assert_eq!(
                    (a.unit, a.unit_attitude),
                    (b.unit, b.unit_attitude),
                    "{}",
                    a.name
                );
            }
        }
    }

    /// Each kind's value reads its fields by the table's names: a term built
    /// from named values (not the constructors' order) gives the formula
    /// written with those names.
    #[test]
    fn shapes_read_fields_by_name() {
        let named = |kind: TermKind, v: &[(&'static str, f64)]| {
            let mut t = Term {
                kind,
                axes: AxisSet::all(),
                ..Term::default()
            };
            for (name, x) in v {
                t.set(name, Some(*x));
            }
            t.shape().expect("the kind's fields")
        };
        let s = named(
            TermKind::Sine,
            &[("phase", 0.3), ("omega", 2.0), ("amp", 5.0), ("bias", 0.7)],
        );
        assert_eq!(s.at(1.5), 0.7 + 5.0 * math::sin(2.0 * 1.5 + 0.3));
        let s = named(TermKind::Step, &[("value", 4.0), ("t0", 2.0)]);
        assert_eq!((s.at(1.9), s.at(2.0)), (0.0, 4.0));
        let s = named(
            TermKind::Pulse,
            &[("value", 4.0), ("width", 0.5), ("t0", 2.0)],
        );
        assert_eq!((s.at(1.9), s.at(2.4), s.at(2.5)), (0.0, 4.0, 0.0));
        let s = named(
            TermKind::Gust,
            &[("peak", 3.0), ("length", 2.0), ("t0", 1.0)],
        );
        assert_eq!((s.at(0.9), s.at(2.0), s.at(3.1)), (0.0, 3.0, 0.0));
        let s = named(TermKind::Noise, &[("corr_time", 0.2), ("sigma", 0.3)]);
        assert_eq!(s.v[..2], [0.3, 0.2]);
    }

    /// A term reads and writes as a flat record: kind, axes, the kind's
    /// fields in table order; a `null` field is left out; an unknown key, a
    /// key given twice and a missing kind are refused by name.
    #[test]
    fn terms_parse_and_print_flat() {
        let t: Term = serde_json::from_str(
            r#"{"value": -1, "width": 0.5, "axes": ["z"], "kind": "pulse", "t0": 2}"#,
        )
        .unwrap();
        assert_eq!(t, Term::pulse(AxisSet::of(&[Axis::Z]), 2.0, 0.5, -1.0));
        assert_eq!(
            serde_json::to_string(&t).unwrap(),
            r#"{"kind":"pulse","axes":["z"],"t0":2.0,"width":0.5,"value":-1.0}"#
        );
        let t: Term = serde_json::from_str(
            r#"{"kind": "sine", "axes": "all", "amp": 1, "omega": 2, "bias": null}"#,
        )
        .unwrap();
        assert_eq!(t.get("bias"), None);
        let err = |s: &str| serde_json::from_str::<Term>(s).unwrap_err().to_string();
        assert!(
            err(r#"{"kind": "gust", "axes": "all", "gusty": 1}"#).contains("unknown field `gusty`")
        );
        assert!(err(r#"{"kind": "gust", "axes": "all", "t0": 1, "t0": 2}"#)
            .contains("duplicate field `t0`"));
        assert!(
            err(r#"{"kind": "gust", "axes": "all", "t0": null, "t0": 2}"#)
                .contains("duplicate field `t0`")
        );
        assert!(err(r#"{"axes": "all", "t0": 1}"#).contains("missing field `kind`"));
    }

    /// `docs/disturbances.md` holds the table as [`markdown_table`] prints it.
    #[test]
    fn docs_table_is_current() {
        let doc = include_str!("../docs/disturbances.md");
        let table = markdown_table();
        assert!(
            doc.contains(&table),
            "docs/disturbances.md differs from the table of term kinds; put this in it:\n{table}"
        );
    }
}
