//! The recorded trace: named columns of f64, one row every `record_every` steps.
//!
//! [`COLUMN_GROUPS`] is the one table of columns: each entry gives the names,
//! unit and meaning of a group of columns and how its values are read from a
//! step. The trace's header and rows, the CLI's `columns` list, docs/columns.md's
//! list and the Wasm `columns()` export all come from it; adding a column is
//! one entry. A group with a `when` is recorded only in runs where its
//! condition holds (sensor noise, actuator lag), after the other columns, so
//! the paper's runs keep their columns and digests.

use super::config::SimConfig;
use crate::axes::{Axis, Input, PerAxis};
use crate::control::cascade::StepOutput;
use crate::model::{Inputs, State};
use serde::ser::{Serialize, SerializeMap, Serializer};

/// What the column table reads from one recorded step. The larger parts are
/// borrowed: a copy of each, at every recorded step, is a `memory.copy` call
/// in Wasm.
#[derive(Clone, Copy, Debug)]
pub(crate) struct StepRecord<'a> {
    /// Time t_k, s.
    pub t: f64,
    /// The state sampled at t_k.
    pub state: &'a State,
    /// Desired value per axis (φ, θ: the Eq. 7 commands of this step).
    pub desired: PerAxis<f64>,
    /// What the cascade computed.
    pub out: &'a StepOutput,
    /// The true disturbance Δ(t_k).
    pub delta: PerAxis<f64>,
    /// ‖θ̂‖ per loop at t_k (before this step's update).
    pub weight_norms: PerAxis<f64>,
    /// The integral of the tracking error per loop that this step used (PID).
    pub integrals: PerAxis<f64>,
    /// The state the controllers saw (the sampled state plus sensor noise).
    pub measured: &'a State,
    /// U1–U4 the plant got during the step (after the actuator lag).
    pub actuated: Inputs,
}

/// The condition under which an optional group of columns is recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum When {
    /// `sensor_noise` has a non-zero σ.
    SensorNoise,
    /// `actuator.time_constant` > 0.
    ActuatorLag,
    /// `theory.record` is on (proposed controller). Its columns,
    /// [`THEORY_GROUPS`], are filled after the run (V3 and the Eq. 44 envelope
    /// need its end), so it is not among the per-step conditions of [`When::ALL`].
    TheoryRecord,
}

impl When {
    /// Every condition, in [`Optional`]'s order.
    pub const ALL: [When; 2] = [When::SensorNoise, When::ActuatorLag];

    /// Whether the condition holds for `cfg`.
    pub fn holds(self, cfg: &SimConfig) -> bool {
        match self {
            When::SensorNoise => cfg.sensor_noise.is_on(),
            When::ActuatorLag => cfg.actuator.time_constant > 0.0,
            When::TheoryRecord => {
                cfg.theory.record && cfg.controller.kind == crate::control::ControllerKind::Proposed
            }
        }
    }

    /// The condition in words.
    pub const fn describe(self) -> &'static str {
        match self {
            When::SensorNoise => "sensor_noise is on",
            When::ActuatorLag => "actuator.time_constant > 0",
            When::TheoryRecord => "theory.record is on (proposed controller)",
        }
    }
}

/// Which optional groups a run records.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Optional([bool; When::ALL.len()]);

impl Optional {
    /// The optional groups `cfg` records.
    pub fn of(cfg: &SimConfig) -> Self {
        Self(When::ALL.map(|w| w.holds(cfg)))
    }
    /// Whether groups under `w` are recorded.
    pub fn has(&self, w: When) -> bool {
        When::ALL
            .iter()
            .position(|&x| x == w)
            .is_some_and(|i| self.0[i])
    }
    /// True when any optional group is recorded.
    pub fn any(&self) -> bool {
        self.0.iter().any(|&b| b)
    }
}

/// How a group's column names are formed; `{}` stands for the axis or input id.
#[derive(Clone, Copy, Debug)]
pub enum Names {
    /// One column.
    One(&'static str),
    /// One column per axis, x … ψ.
    Axes(&'static str),
    /// Per input (U1 … Uy), one column per (name, meaning) pattern.
    Inputs(&'static [(&'static str, &'static str)]),
    /// One column per plant input U1 … U4.
    PlantInputs(&'static str),
}

impl Names {
    /// The column names, in table order.
    pub fn expand(&self) -> Vec<String> {
        match self {
            Names::One(n) => vec![n.to_string()],
            Names::Axes(p) => Axis::ALL.map(|a| p.replace("{}", a.id())).to_vec(),
            Names::Inputs(patterns) => Input::ALL
                .iter()
                .flat_map(|i| patterns.iter().map(|(p, _)| p.replace("{}", i.id())))
                .collect(),
            Names::PlantInputs(p) => Input::ALL[..4]
                .iter()
                .map(|i| p.replace("{}", i.id()))
                .collect(),
        }
    }

    const fn len(&self) -> usize {
        match self {
            Names::One(_) => 1,
            Names::Axes(_) => 6,
            Names::Inputs(p) => 6 * p.len(),
            Names::PlantInputs(_) => 4,
        }
    }
}

/// The unit of a group's columns.
#[derive(Clone, Copy, Debug)]
pub enum Unit {
    /// The same for every column.
    Fixed(&'static str),
    /// One unit for x, y, z and one for φ, θ, ψ.
    ByAxis(&'static str, &'static str),
    /// The unit of an input (N, N·m, 1): each input's own in an input
    /// group; in an axis group, that of the input the axis's loop computes
    /// (Ux, Uy: 1; U1: N; U2–U4: N·m).
    OfInput,
}

impl Unit {
    fn of_axis(self, a: Axis) -> &'static str {
        match self {
            Unit::Fixed(u) => u,
            Unit::ByAxis(pos, att) => {
                if a.is_position() {
                    pos
                } else {
                    att
                }
            }
            Unit::OfInput => a.input().unit(),
        }
    }
}

/// A group of trace columns: names, unit, meaning (`{}` stands for the axis or
/// input symbol) and how its values are read from a step, in name order.
#[derive(Clone, Copy, Debug)]
pub struct ColumnGroup {
    /// Recorded only when this holds (`None`: always).
    pub when: Option<When>,
    /// Column names.
    pub names: Names,
    /// Their unit.
    pub unit: Unit,
    /// One line on what they hold.
    pub meaning: &'static str,
}

/// `Some(when)` of an entry that has one, else `None`.
macro_rules! when_of {
    () => {
        None
    };
    ($w:expr) => {
        Some($w)
    };
}

/// Builds the one column table: [`COLUMN_GROUPS`] (names, unit, meaning),
/// [`row`], which reads every always-recorded group's values from a step, and
/// [`optional_row`] for the groups with a `when`, in the same order. Each
/// entry's `read` gives its group's values as an array; the row is their
/// concatenation, compiled straight into the step loop.
///
/// The `optional` form builds a table of columns that a config option adds
/// after the run (`GROUPS`, a `row` function over the option's own record and
/// the column count `N`), for columns that need the whole run (V3 needs the
/// final weights): nothing of it runs, and no column of it appears, unless
/// the option is on.
macro_rules! column_table {
    (optional $when:expr, $groups:ident, $row:ident, $n:ident, $lens:ident, $rec:ty, {
        $({ names: $names:expr, unit: $unit:expr, meaning: $meaning:expr, read: |$r:ident| $read:expr $(,)? }),* $(,)?
    }) => {
        /// The columns filled after the run, in order.
        pub const $groups: &[ColumnGroup] = &[$(ColumnGroup { when: Some($when), names: $names, unit: $unit, meaning: $meaning }),*];

        /// Number of columns filled after the run.
        pub const $n: usize = {
            let (mut n, mut i) = (0, 0);
            while i < $groups.len() {
                n += $groups[i].names.len();
                i += 1;
            }
            n
        };

        /// One row of these columns from their record, in table order.
        pub(crate) fn $row(rec: &$rec) -> [f64; $n] {
            let mut out = [0.0; $n];
            let mut at = 0;
            $({
                let $r = rec;
                let v = $read;
                out[at..at + v.len()].copy_from_slice(&v);
                at += v.len();
            })*
            debug_assert_eq!(at, $n);
            out
        }

        /// How many values each group's `read` gives.
        #[cfg(test)]
        fn $lens(rec: &$rec) -> Vec<usize> {
            vec![$({ let $r = rec; $read.len() }),*]
        }
    };
    ($({ $(when: $when:expr,)? names: $names:expr, unit: $unit:expr, meaning: $meaning:expr, read: |$r:ident| $read:expr $(,)? }),* $(,)?) => {
        /// Every trace column group, in order. Per-axis groups are in loop order x, y, z, φ, θ, ψ.
        pub const COLUMN_GROUPS: &[ColumnGroup] = &[$(ColumnGroup { when: when_of!($($when)?), names: $names, unit: $unit, meaning: $meaning }),*];

        /// One trace row of the always-recorded groups, in [`COLUMN_GROUPS`] order.
        #[inline(always)]
        pub(crate) fn row(step: &StepRecord) -> [f64; COLUMNS] {
            let mut out = [0.0; COLUMNS];
            let mut at = 0;
            $({
                let when: Option<When> = when_of!($($when)?);
                if when.is_none() {
                    let $r = step;
                    let v = $read;
                    out[at..at + v.len()].copy_from_slice(&v);
                    at += v.len();
                }
            })*
            debug_assert_eq!(at, COLUMNS);
            out
        }

        /// Appends the values of the optional groups `on` records.
        #[inline(never)]
        pub(crate) fn optional_row(step: &StepRecord, on: Optional, out: &mut Vec<f64>) {
            $({
                let when: Option<When> = when_of!($($when)?);
                if when.is_some_and(|w| on.has(w)) {
                    let $r = step;
                    out.extend_from_slice(&$read);
                }
            })*
        }

        /// How many values each group's `read` gives (for the test that they
        /// match the names).
        #[cfg(test)]
        fn read_lens(step: &StepRecord) -> Vec<usize> {
            vec![$({ let $r = step; $read.len() }),*]
        }
    };
}

column_table! {
    {
        names: Names::One("t"),
        unit: Unit::Fixed("s"),
        meaning: "time",
        read: |r| [r.t],
    },
    {
        names: Names::Axes("{}"),
        unit: Unit::ByAxis("m", "rad"),
        meaning: "{}, sampled at t",
        read: |r| PerAxis::from_fn(|a| r.state.get(a)).to_array(),
    },
    {
        names: Names::Axes("{}_dot"),
        unit: Unit::ByAxis("m/s", "rad/s"),
        meaning: "rate of {}",
        read: |r| PerAxis::from_fn(|a| r.state.rate(a)).to_array(),
    },
    {
        names: Names::Axes("{}_ref"),
        unit: Unit::ByAxis("m", "rad"),
        meaning: "desired {}: xd, yd, zd, ψd from the reference; φd, θd from Eq. 7 at the same step",
        read: |r| r.desired.to_array(),
    },
    {
        names: Names::One("phi_ref_dot"),
        unit: Unit::Fixed("rad/s"),
        meaning: "derivative of φd that the φ loop used",
        read: |r| [r.out.commands.phi_d.dr],
    },
    {
        names: Names::One("theta_ref_dot"),
        unit: Unit::Fixed("rad/s"),
        meaning: "derivative of θd that the θ loop used",
        read: |r| [r.out.commands.theta_d.dr],
    },
    {
        names: Names::Inputs(&[
            ("{}_cmd", "{} commanded, before its limit"),
            ("{}", "{} applied, after its limit"),
        ]),
        unit: Unit::OfInput,
        meaning: "",
        read: |r| {
            let (c, a) = (r.out.cmd.to_array(), r.out.applied.to_array());
            [c[0], a[0], c[1], a[1], c[2], a[2], c[3], a[3], c[4], a[4], c[5], a[5]]
        },
    },
    {
        names: Names::Axes("lam_{}"),
        unit: Unit::OfInput,
        meaning: "anti-saturation state λ in the {} loop's input (Eq. 28; 0 but in the proposed controller)",
        read: |r| r.out.loops.map(|l| l.lam).to_array(),
    },
    {
        names: Names::Axes("dhat_{}"),
        unit: Unit::ByAxis("m/s²", "rad/s²"),
        meaning: "RBF estimate Δ̂ used in the {} loop (Eq. 23; 0 without the RBF)",
        read: |r| r.out.loops.map(|l| l.dhat).to_array(),
    },
    {
        names: Names::Axes("delta_{}"),
        unit: Unit::ByAxis("m/s²", "rad/s²"),
        meaning: "true disturbance Δ on {} at t",
        read: |r| r.delta.to_array(),
    },
    {
        names: Names::Axes("theta_norm_{}"),
        unit: Unit::ByAxis("m/s²", "rad/s²"),
        meaning: "norm ‖θ̂‖ of the {} loop's RBF weights at t",
        read: |r| r.weight_norms.to_array(),
    },
    {
        names: Names::Axes("filter_{}"),
        unit: Unit::ByAxis("m/s", "rad/s"),
        meaning: "Eq. 16 filter state a of the {} loop after the step's update (0 but in the proposed controller)",
        read: |r| r.out.loops.map(|l| l.filter).to_array(),
    },
    {
        names: Names::Axes("integral_{}"),
        unit: Unit::ByAxis("m·s", "rad·s"),
        meaning: "integral ∫(xd − x) dt of the {} loop's tracking error that the step used (0 but in PID)",
        read: |r| r.integrals.to_array(),
    },
    {
        when: When::SensorNoise,
        names: Names::Axes("meas_{}"),
        unit: Unit::ByAxis("m", "rad"),
        meaning: "{} as the controllers measured it (with sensor noise)",
        read: |r| PerAxis::from_fn(|a| r.measured.get(a)).to_array(),
    },
    {
        when: When::SensorNoise,
        names: Names::Axes("meas_{}_dot"),
        unit: Unit::ByAxis("m/s", "rad/s"),
        meaning: "rate of {} as the controllers measured it (with sensor noise)",
        read: |r| PerAxis::from_fn(|a| r.measured.rate(a)).to_array(),
    },
    {
        when: When::ActuatorLag,
        names: Names::PlantInputs("act_{}"),
        unit: Unit::OfInput,
        meaning: "{} the plant got, after the actuator lag",
        read: |r| [r.actuated.u1, r.actuated.u2, r.actuated.u3, r.actuated.u4],
    },
}

/// Number of always-recorded trace columns.
pub const COLUMNS: usize = {
    let (mut n, mut i) = (0, 0);
    while i < COLUMN_GROUPS.len() {
        if COLUMN_GROUPS[i].when.is_none() {
            n += COLUMN_GROUPS[i].names.len();
        }
        i += 1;
    }
    n
};

/// What the `theory.record` columns read, per trace row (filled after the run:
/// V3 and the Eq. 44 bound need the final weights and the whole run).
#[derive(Clone, Copy, Debug, Default)]
pub(crate) struct TheoryRecord {
    /// z2 = x2 − a per loop (Eq. 17).
    pub z2: PerAxis<f64>,
    /// Filter error y = a − x̄2 per loop (Eq. 29).
    pub y: PerAxis<f64>,
    /// V1 + V2 + V4 per loop.
    pub v_obs: PerAxis<f64>,
    /// V3 with θ* ≈ θ̂(T) per loop.
    pub v3: PerAxis<f64>,
    /// The Eq. 44 bound per loop.
    pub v_bound: PerAxis<f64>,
}

column_table!(optional When::TheoryRecord, THEORY_GROUPS, theory_row, THEORY_COLUMNS, theory_read_lens, TheoryRecord, {
    {
        names: Names::Axes("z2_{}"),
        unit: Unit::ByAxis("m/s", "rad/s"),
        meaning: "surface error z2 = x2 − a of the {} loop (Eq. 17)",
        read: |r| r.z2.to_array(),
    },
    {
        names: Names::Axes("filter_err_{}"),
        unit: Unit::ByAxis("m/s", "rad/s"),
        meaning: "filter error y = a − x̄2 of the {} loop (Eq. 29)",
        read: |r| r.y.to_array(),
    },
    {
        names: Names::Axes("v_obs_{}"),
        unit: Unit::Fixed("1"),
        meaning: "V1 + V2 + V4 = ½(z1² + z2² + y² + λ²) of the {} loop, the computable part of Eq. 31 (z1 = actual − desired, λ as in lam_*)",
        read: |r| r.v_obs.to_array(),
    },
    {
        names: Names::Axes("v3_{}"),
        unit: Unit::Fixed("1"),
        meaning: "V3 = ½ θ̃ᵀΓ⁻¹θ̃ of the {} loop with θ* taken as the final weights θ̂(T), an estimate (θ* is unknown; 0 at T by construction)",
        read: |r| r.v3.to_array(),
    },
    {
        names: Names::Axes("v_bound_{}"),
        unit: Unit::Fixed("1"),
        meaning: "Eq. 44 envelope Q/(2r*) + (V(0) − Q/(2r*))·exp(−2r*t) of the {} loop, V(0) = v_obs + v3 at t = 0, with the estimated Q of the stability report (NaN when r* ≤ 0)",
        read: |r| r.v_bound.to_array(),
    },
});

/// One trace column: its name, unit (`1` for dimensionless) and meaning.
#[derive(Clone, Debug, PartialEq, Eq, serde::Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct ColumnInfo {
    /// Name, as in the CSV header and the JSON keys.
    pub name: String,
    /// Unit.
    pub unit: &'static str,
    /// What it holds.
    pub meaning: String,
    /// When it is recorded (`None`: in every run).
    pub when: Option<&'static str>,
}

/// Every column, in trace order, expanded from [`COLUMN_GROUPS`]: the
/// always-recorded ones, then the optional ones.
pub fn columns() -> Vec<ColumnInfo> {
    columns_where(|_| true)
}

/// The columns a run of `on` records, in trace order.
pub fn columns_of(on: Optional) -> Vec<ColumnInfo> {
    columns_where(|w| w.is_none_or(|w| on.has(w)))
}

/// How many columns a run of `on` records (the row width), without forming names.
pub fn width_of(on: Optional) -> usize {
    COLUMN_GROUPS
        .iter()
        .filter(|g| g.when.is_none_or(|w| on.has(w)))
        .map(|g| g.names.len())
        .sum()
}

fn columns_where(keep: impl Fn(Option<When>) -> bool) -> Vec<ColumnInfo> {
    let mut out = Vec::with_capacity(COLUMNS);
    let always = COLUMN_GROUPS.iter().filter(|g| g.when.is_none());
    let optional = COLUMN_GROUPS.iter().filter(|g| g.when.is_some());
    let groups = always.chain(optional).chain(THEORY_GROUPS);
    for g in groups.filter(|g| keep(g.when)) {
        let when = g.when.map(When::describe);
        let mut push = |name: String, unit, meaning: String| {
            out.push(ColumnInfo {
                name,
                unit,
                meaning,
                when,
            })
        };
        match g.names {
            Names::One(n) => push(n.into(), g.unit.of_axis(Axis::X), g.meaning.into()),
            Names::Axes(p) => {
                for a in Axis::ALL {
                    let meaning = g.meaning.replace("{}", a.symbol());
                    push(p.replace("{}", a.id()), g.unit.of_axis(a), meaning);
                }
            }
            Names::Inputs(patterns) => {
                for i in Input::ALL {
                    for (p, m) in patterns {
                        let what = format!("{} ({})", i.symbol(), i.meaning());
                        push(p.replace("{}", i.id()), i.unit(), m.replace("{}", &what));
                    }
                }
            }
            Names::PlantInputs(p) => {
                for i in &Input::ALL[..4] {
                    let what = format!("{} ({})", i.symbol(), i.meaning());
                    push(
                        p.replace("{}", i.id()),
                        i.unit(),
                        g.meaning.replace("{}", &what),
                    );
                }
            }
        }
    }
    out
}

/// The names of the columns every run records, in order (a run with sensor
/// noise or actuator lag appends its optional columns; see [`columns_of`]).
pub fn column_names() -> Vec<String> {
    columns_of(Optional::default())
        .into_iter()
        .map(|c| c.name)
        .collect()
}

/// Names of the `theory.record` columns, in order.
pub fn theory_column_names() -> Vec<String> {
    columns_where(|w| w == Some(When::TheoryRecord))
        .into_iter()
        .map(|c| c.name)
        .collect()
}

/// The step loop's recording buffer: the trace's columns side by side, each
/// with room for every row the run can record, written a row at a time in
/// place. (Rows appended row-major and transposed after the run cost ~1 ms of
/// a 9-ms PD run in Wasm: reading a column strides over the whole buffer.)
pub(crate) struct Recorder {
    /// Rows each column has room for.
    cap: usize,
    /// Rows written.
    len: usize,
    /// `cap` values per column, column after column.
    data: Vec<f64>,
}

impl Recorder {
    /// Room for `cap` rows of `width` columns (none when `cap` is 0).
    pub fn new(width: usize, cap: usize) -> Self {
        Self {
            cap,
            len: 0,
            data: vec![0.0; width * cap],
        }
    }

    /// Writes the next row: the [`row`] values, then `tail` (the optional
    /// groups' values, empty in the paper's runs). Beyond `cap` rows it
    /// writes nothing.
    #[inline(always)]
    pub fn push(&mut self, main: &[f64; COLUMNS], tail: &[f64]) {
        let r = self.len;
        if r >= self.cap {
            return;
        }
        let mut cols = self.data.chunks_exact_mut(self.cap);
        // Values first in each zip: it stops on them without taking a column.
        for (v, col) in main.iter().zip(cols.by_ref()) {
            col[r] = *v;
        }
        for (v, col) in tail.iter().zip(cols) {
            col[r] = *v;
        }
        self.len += 1;
    }

    /// The trace of the rows written, with the column names of `on`.
    pub fn finish(self, on: Optional) -> Trace {
        let names: Vec<String> = columns_of(on).into_iter().map(|c| c.name).collect();
        let (cap, len, mut data) = (self.cap, self.len, self.data);
        if len < cap {
            // A run that stopped early: close the gaps between the columns.
            for c in 1..names.len() {
                data.copy_within(c * cap..c * cap + len, c * len);
            }
        }
        data.truncate(names.len() * len);
        Trace { names, len, data }
    }
}

/// Named columns of equal length.
#[derive(Clone, Debug, PartialEq)]
pub struct Trace {
    names: Vec<String>,
    /// Rows.
    len: usize,
    /// `len` values per column, column after column, in the order of `names`.
    data: Vec<f64>,
}

impl Trace {
    /// Appends the columns of an after-the-run table from its row-major rows
    /// (`names.len()` values per row, as many rows as the trace has).
    pub(crate) fn push_rows(&mut self, names: Vec<String>, rows: &[f64]) {
        let n = names.len().max(1);
        for c in 0..names.len() {
            self.data
                .extend((0..self.len).map(|r| rows.get(r * n + c).copied().unwrap_or(f64::NAN)));
        }
        self.names.extend(names);
    }

    /// Column names in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// A column by name.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        let i = self.names.iter().position(|n| n == name)?;
        self.columns().nth(i)
    }

    /// All columns, in the order of [`Trace::names`].
    pub fn columns(&self) -> impl ExactSizeIterator<Item = &[f64]> + '_ {
        let len = self.len;
        (0..self.names.len()).map(move |c| self.data.get(c * len..(c + 1) * len).unwrap_or(&[]))
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.len
    }

    /// True when no row was recorded.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// The digest of one column: its values' exact bits ([`Fnv64::f64`]),
    /// nothing else, so that it stays when other columns come or go.
    pub fn column_digest(col: &[f64]) -> String {
        let mut h = Fnv64::default();
        col.iter().for_each(|v| h.f64(*v));
        h.hex()
    }

    /// Every column's digest ([`Trace::column_digest`]), by name, in trace order.
    pub fn column_digests(&self) -> Vec<(String, String)> {
        self.names
            .iter()
            .zip(self.columns())
            .map(|(n, c)| (n.clone(), Self::column_digest(c)))
            .collect()
    }

    /// Feeds each of `names` that the trace has, in the order given: its
    /// name's bytes, then its values' bits.
    pub fn feed(&self, h: &mut Fnv64, names: &[String]) {
        for name in names {
            if let Some(col) = self.column(name) {
                h.bytes(name.as_bytes());
                col.iter().for_each(|v| h.f64(*v));
            }
        }
    }

    /// Keeps only the columns whose names `keep` accepts.
    pub fn retain(&mut self, mut keep: impl FnMut(&str) -> bool) {
        let mut names = Vec::new();
        let mut data = Vec::new();
        for (n, c) in self.names.iter().zip(self.columns()) {
            if keep(n) {
                names.push(n.clone());
                data.extend_from_slice(c);
            }
        }
        self.names = names;
        self.data = data;
    }

    /// CSV text: a header row of names, then one line per row. Numbers are
    /// printed in Rust's shortest round-trip form, so they parse back to the
    /// same bits.
    pub fn to_csv(&self) -> String {
        let mut out = self.names.join(",");
        out.push('\n');
        let cols: Vec<&[f64]> = self.columns().collect();
        for r in 0..self.len {
            for (i, c) in cols.iter().enumerate() {
                if i > 0 {
                    out.push(',');
                }
                out.push_str(&format!("{:?}", c[r]));
            }
            out.push('\n');
        }
        out
    }
}

impl Serialize for Trace {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        let mut m = s.serialize_map(Some(self.names.len()))?;
        for (n, c) in self.names.iter().zip(self.columns()) {
            m.serialize_entry(n, c)?;
        }
        m.end()
    }
}

/// The columns of the run digest ([`crate::RunResult::digest`]): the
/// physical run, what the plant did and what it was asked and given, in this
/// order: time `t`; the state (`x` … `psi`, `x_dot` … `psi_dot`); the
/// references (`x_ref` … `psi_ref`); the inputs, commanded and applied
/// (`u1_cmd`, `u1`, … `uy`). Every column the controllers compute beyond their
/// inputs (λ, Δ̂, ‖θ̂‖, filter states, a new controller's own columns), the
/// world models' and the theory's are left to the per-column digests, so
/// that adding such a column moves no run digest.
pub const RUN_DIGEST_GROUPS: [Names; 5] = [
    Names::One("t"),
    Names::Axes("{}"),
    Names::Axes("{}_dot"),
    Names::Axes("{}_ref"),
    Names::Inputs(&[("{}_cmd", ""), ("{}", "")]),
];

/// The columns the digest covered before per-column digests, in the order
/// it hashed them (frozen: no column is ever added here). It keeps the
/// digests that links and files made before then carry computable
/// ([`crate::RunResult::legacy_digest`]).
pub const LEGACY_DIGEST_GROUPS: [Names; 20] = [
    Names::One("t"),
    Names::Axes("{}"),
    Names::Axes("{}_dot"),
    Names::Axes("{}_ref"),
    Names::One("phi_ref_dot"),
    Names::One("theta_ref_dot"),
    Names::Inputs(&[("{}_cmd", ""), ("{}", "")]),
    Names::Axes("lam_{}"),
    Names::Axes("dhat_{}"),
    Names::Axes("delta_{}"),
    Names::Axes("theta_norm_{}"),
    Names::Axes("filter_{}"),
    Names::Axes("meas_{}"),
    Names::Axes("meas_{}_dot"),
    Names::PlantInputs("act_{}"),
    Names::Axes("z2_{}"),
    Names::Axes("filter_err_{}"),
    Names::Axes("v_obs_{}"),
    Names::Axes("v3_{}"),
    Names::Axes("v_bound_{}"),
];

/// The names of `groups`' columns, in order.
pub fn names_of(groups: &[Names]) -> Vec<String> {
    groups.iter().flat_map(Names::expand).collect()
}

/// A 64-bit FNV-1a-style digest taken a 64-bit word at a time: small, fast and
/// identical on every target. (It only needs to notice a changed bit, not
/// resist an adversary, so no crate.)
#[derive(Clone, Copy, Debug)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv64 {
    const PRIME: u64 = 0x0100_0000_01b3;
    /// Feeds one word.
    #[inline(always)]
    pub fn word(&mut self, w: u64) {
        self.0 = (self.0 ^ w).wrapping_mul(Self::PRIME);
    }
    /// Feeds bytes, one word per byte.
    pub fn bytes(&mut self, b: &[u8]) {
        b.iter().for_each(|x| self.word(u64::from(*x)));
    }
    /// Feeds an f64's exact bits; every NaN as one canonical NaN, because Wasm
    /// leaves a NaN's sign and payload to the machine it runs on.
    #[inline(always)]
    pub fn f64(&mut self, v: f64) {
        self.word(if v.is_nan() {
            f64::NAN.to_bits()
        } else {
            v.to_bits()
        });
    }
    /// The digest as 16 hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

#[cfg(test)]
mod tests {
    use super::Fnv64;

    /// Every group reads exactly as many values as it names columns, and the
    /// trace has a value per row in each.
    #[test]
    fn every_group_fills_its_columns() {
        let step = super::StepRecord {
            t: 0.0,
            state: &Default::default(),
            desired: Default::default(),
            out: &Default::default(),
            delta: Default::default(),
            weight_norms: Default::default(),
            integrals: Default::default(),
            measured: &Default::default(),
            actuated: Default::default(),
        };
        let names: Vec<usize> = super::COLUMN_GROUPS.iter().map(|g| g.names.len()).collect();
        assert_eq!(super::read_lens(&step), names);
        let theory: Vec<usize> = super::THEORY_GROUPS.iter().map(|g| g.names.len()).collect();
        assert_eq!(super::theory_read_lens(&Default::default()), theory);
        let cfg = crate::scenarios::config("B", "proposed").expect("catalogued");
        let run = crate::simulate(&cfg).expect("valid");
        assert_eq!(run.trace.names().len(), super::COLUMNS);
        for (name, col) in run.trace.names().iter().zip(run.trace.columns()) {
            assert_eq!(col.len(), run.trace.len(), "{name}");
        }
        assert_eq!(run.trace.len(), 3000);
    }

    /// The frozen list of the legacy digest names columns the table still
    /// has, in the table's order (a column it lists can be neither dropped
    /// nor moved without the old digests moving), and the run digest's
    /// columns are all recorded in every run.
    #[test]
    fn digest_lists_are_columns() {
        let all: Vec<String> = super::columns().into_iter().map(|c| c.name).collect();
        let mut at = 0;
        for name in super::names_of(&super::LEGACY_DIGEST_GROUPS) {
            let i = all[at..].iter().position(|n| *n == name);
            assert!(i.is_some(), "legacy column {name} is gone or out of order");
            at += i.unwrap_or(0) + 1;
        }
        let always = super::column_names();
        for name in super::names_of(&super::RUN_DIGEST_GROUPS) {
            assert!(
                always.contains(&name),
                "run digest column {name} is not always recorded"
            );
        }
    }

    /// NaNs of any sign or payload hash alike; other bits (even −0 against +0) do not.
    #[test]
    fn digest_canonicalises_nan() {
        let h = |v: f64| {
            let mut f = Fnv64::default();
            f.f64(v);
            f.hex()
        };
        let odd = f64::from_bits(0xfff8_0000_0000_0001);
        assert!(odd.is_nan());
        assert_eq!(h(f64::NAN), h(-f64::NAN));
        assert_eq!(h(f64::NAN), h(odd));
        assert_ne!(h(0.0), h(-0.0));
        assert_ne!(h(1.0), h(f64::NAN));
    }
}
