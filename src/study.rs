//! Studies: sweeps and Monte Carlo over any config field (docs/studies.md §6).
//!
//! A [`Study`] is JSON: a scenario, the controllers to compare, fixed
//! overrides (`set`), up to two swept axes and random draws, each over a
//! dotted config path (the paths of `--set`). [`Study::plan`] checks every
//! path and value once, before anything runs, and gives a [`Plan`] that maps
//! each run index to its config: index order is cell (row-major over the
//! sweep axes), then draw k, then controller in list order, and a run's
//! config is a pure function of (spec, index). So the same rows come out on
//! any number of threads, workers, shards or machines.
//!
//! A run's config is built as `rotorlab run` builds it: the scenario with the
//! controller preset, then each `set` entry (in sorted path order, so a
//! field's entry comes after its parent's), then the cell's swept values, then
//! the draws. Runs record no trace ([`crate::sim::simulate_metrics`]).
//!
//! Draw k of cell c has its own [`Stream`], seeded from `seed` with stream
//! 1000 + c·65536 + k and consumed in the order of `random`: `uniform`,
//! `scale` and `seed` one u64 each, `normal` two. Every controller of that
//! (c, k) gets the same values, so comparisons are paired.
//!
//! Validation. Every path is walked on the config (an unknown field is named
//! with the fields known there). Every cell's config is built and validated
//! for every controller, with the draws at their lower ends and again at
//! their upper ends: `uniform [lo, hi]` at lo and hi, `scale [f]` at
//! base·(1 ∓ f), `seed` at 0 and 2⁵³ − 1, and `normal`, which has no ends, at
//! the smallest and the largest value actually drawn in that cell (the draws
//! are cheap to compute without running anything). That is exact for every
//! rule that involves one drawn field. A rule that ties two drawn fields (say
//! `duration` and `dt`, through the step cap) is checked where both are low
//! and where both are high; should a draw in between still break it, that run
//! stops the study with the same message, naming the run.

use crate::axes::{Axis, PerAxis};
use crate::error::rules::fmt;
use crate::error::{deserialize_at, ConfigError};
use crate::metrics::Metrics;
use crate::random::{draw_stream, Stream, SEED_LIMIT};
use crate::scenarios::{self, ControllerPreset};
use crate::sim::config::set_path;
use crate::sim::{simulate_metrics, Divergence, SimConfig};
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::collections::BTreeMap;

/// Most runs a study may have on the command line.
pub const CLI_MAX_RUNS: u64 = 100_000;
/// Most runs a study may have in the page (its worker pool, `StudyPlan` in Wasm).
pub const PAGE_MAX_RUNS: u64 = 5_000;
/// Most sweep axes.
pub const MAX_AXES: usize = 2;
/// Most draws per cell: draw k of cell c uses stream 1000 + c·65536 + k, so a
/// cell's streams end where the next cell's begin.
pub const MAX_DRAWS_PER_CELL: u64 = 65_536;
/// Largest study seed (and largest `seed` draw): 2⁵³ − 1.
const MAX_SEED: u64 = SEED_LIMIT - 1;

/// A study, as JSON (docs/studies.md §6).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Study {
    /// Scenario id from the catalogue (`A`, `B`, `C`, …).
    pub scenario: String,
    /// Controller presets to compare, in this order (`proposed`, `pd`, …).
    pub controllers: Vec<String>,
    /// Config overrides by dotted path, as `--set PATH=VALUE` (an object value
    /// merges into the field). Applied in sorted path order.
    #[serde(default)]
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, unknown>"))]
    pub set: Map<String, Value>,
    /// Zero, one or two swept axes; cells are row-major over them.
    #[serde(default)]
    pub sweep: Vec<SweepAxis>,
    /// Draws per run, in this order.
    #[serde(default)]
    pub random: Vec<RandomDraw>,
    /// Draws per cell (1 unless there is a `random`).
    #[serde(default = "one")]
    pub runs: u64,
    /// Seed of every draw (0 ≤ seed < 2⁵³).
    #[serde(default)]
    pub seed: u64,
}

fn one() -> u64 {
    1
}

/// One swept axis: a dotted path and exactly one of `values`, `linspace`, `logspace`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct SweepAxis {
    /// Dotted config path, e.g. `controller.proposed.gains.z.k1`.
    pub path: String,
    /// The values themselves (numbers, strings or booleans).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional, type = "StudyValue[]"))]
    pub values: Option<Vec<Value>>,
    /// `[lo, hi, n]`: n evenly spaced values from lo to hi (both included).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub linspace: Option<[f64; 3]>,
    /// `[lo, hi, n]`: n values from lo to hi (both included, both > 0) with a constant ratio.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub logspace: Option<[f64; 3]>,
}

/// One random draw: a dotted path and exactly one of `uniform`, `normal`, `scale`, `seed`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct RandomDraw {
    /// Dotted config path, e.g. `params.m`.
    pub path: String,
    /// `[lo, hi]`: lo + (hi − lo)·u.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub uniform: Option<[f64; 2]>,
    /// `[mean, sd]`: mean + sd·n.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub normal: Option<[f64; 2]>,
    /// `[f]`: the cell's value × (1 − f + 2f·u), 0 ≤ f ≤ 1.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub scale: Option<[f64; 1]>,
    /// `true`: a fresh 53-bit integer (for `random_seed`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub seed: Option<bool>,
}

/// Parses JSON (a value) into `T`, naming the failing field by its dotted path.
fn parse<T: serde::de::DeserializeOwned>(v: Value) -> Result<T, ConfigError> {
    deserialize_at(&v).map_err(|(path, message)| ConfigError::parse_at(path, message))
}

impl Study {
    /// Parses a study from JSON text (unknown fields and wrong types are errors naming their path).
    pub fn from_json(text: &str) -> Result<Study, ConfigError> {
        let v: Value = serde_json::from_str(text).map_err(|e| ConfigError::Parse {
            path: "(root)".into(),
            message: format!("not valid JSON: {e}"),
        })?;
        Self::from_value(v)
    }

    /// Parses a study from a JSON value.
    pub fn from_value(v: Value) -> Result<Study, ConfigError> {
        if !v.is_object() {
            return Err(ConfigError::Parse {
                path: "(root)".into(),
                message: "expected a study object {scenario, controllers, …}".into(),
            });
        }
        parse(v)
    }

    /// Checks every path and value and expands the study, refusing more than
    /// `max_runs` runs ([`CLI_MAX_RUNS`], [`PAGE_MAX_RUNS`]). Nothing runs here.
    pub fn plan(&self, max_runs: u64) -> Result<Plan, ConfigError> {
        Plan::new(self.clone(), max_runs)
    }
}

/// What a draw does with its generator.
#[derive(Clone, Copy, Debug)]
enum Kind {
    Uniform(f64, f64),
    Normal(f64, f64),
    Scale(f64),
    Seed,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::Uniform(..) => "uniform",
            Kind::Normal(..) => "normal",
            Kind::Scale(_) => "scale",
            Kind::Seed => "seed",
        }
    }
}

/// A drawn value: a float, or a 53-bit integer for `seed`.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Drawn {
    F(f64),
    I(u64),
}

impl Drawn {
    fn to_value(self) -> Value {
        match self {
            Drawn::F(v) => Value::from(v),
            Drawn::I(v) => Value::from(v),
        }
    }
    fn as_f64(self) -> f64 {
        match self {
            Drawn::F(v) => v,
            Drawn::I(v) => v as f64,
        }
    }
}

#[derive(Clone, Debug)]
struct AxisPlan {
    path: String,
    values: Vec<Value>,
}

#[derive(Clone, Debug)]
struct DrawPlan {
    path: String,
    kind: Kind,
    /// The field's value before the draw, per controller (what `scale` multiplies).
    base: Vec<f64>,
}

/// Where a run index points: cell, draw and controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct RunIndex {
    /// The run index.
    pub index: u64,
    /// Cell number (row-major over the sweep axes).
    pub cell: u64,
    /// Draw number k within the cell.
    pub draw: u64,
    /// Position of the controller in the study's list.
    pub controller: usize,
}

/// One cell of a study: where it sits on each sweep axis, its values and a label.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct CellInfo {
    /// Cell number (row-major over the sweep axes).
    pub cell: u64,
    /// Its position on each sweep axis (the last axis varies fastest).
    pub coords: Vec<usize>,
    /// Its value on each sweep axis.
    #[cfg_attr(feature = "typescript", tsify(type = "StudyValue[]"))]
    pub values: Vec<Value>,
    /// `path = value` per axis, joined by `, ` (empty without a sweep); the
    /// values exact, as in the rows.
    pub label: String,
}

/// Which run an index is, told without running it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct RunInfo {
    /// The run index.
    pub index: u64,
    /// Cell number.
    pub cell: u64,
    /// Draw number k within the cell.
    pub draw: u64,
    /// Controller id.
    pub controller: String,
    /// Position of the controller in the study's list.
    pub position: usize,
    /// The cell's label ([`CellInfo::label`]).
    pub cell_label: String,
    /// The drawn value of each random path (as the run's row has them).
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, number>"))]
    pub drawn: Map<String, Value>,
    /// The controller's label, the cell's label, `draw k` when there are
    /// several draws, and the drawn values in brackets: `PD, draw 1
    /// (disturbance.scale = 1.02, plant.m = 0.71)`.
    pub label: String,
}

/// A checked, expanded study: run index → config, run, summary.
#[derive(Clone, Debug)]
pub struct Plan {
    study: Study,
    presets: Vec<&'static ControllerPreset>,
    /// Scenario + preset + `set`, as a JSON value, per controller.
    bases: Vec<Value>,
    axes: Vec<AxisPlan>,
    draws: Vec<DrawPlan>,
    cells: u64,
    total: u64,
}

/// One swept axis as expanded: its path and every value.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct AxisValues {
    /// Dotted config path.
    pub path: String,
    /// Its values, in cell order.
    #[cfg_attr(feature = "typescript", tsify(type = "StudyValue[]"))]
    pub values: Vec<Value>,
}

/// One random draw as planned: its path and kind.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct DrawInfo {
    /// Dotted config path.
    pub path: String,
    /// `uniform`, `normal`, `scale` or `seed`.
    pub kind: &'static str,
}

/// What a study expands to, without running it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct StudyInfo {
    /// Number of runs (cells × draws × controllers).
    pub runs: u64,
    /// Number of cells (product of the axes' lengths; 1 without a sweep).
    pub cells: u64,
    /// Draws per cell (the study's `runs`).
    pub draws: u64,
    /// The axes' lengths (`[]`, `[n]` or `[n0, n1]`).
    pub shape: Vec<usize>,
    /// The swept axes and their values.
    pub axes: Vec<AxisValues>,
    /// The random draws.
    pub random: Vec<DrawInfo>,
    /// The controller ids, in index order.
    pub controllers: Vec<String>,
    /// The cap this study was checked against.
    pub max_runs: u64,
}

/// One finished run of a study: where it sits, what was drawn, its metrics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Row {
    /// The run index.
    pub index: u64,
    /// The cell's value on each sweep axis.
    #[cfg_attr(feature = "typescript", tsify(type = "StudyValue[]"))]
    pub cell: Vec<Value>,
    /// Draw number k within the cell.
    pub draw: u64,
    /// Controller id.
    pub controller: String,
    /// The drawn value of each random path.
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, number>"))]
    pub drawn: Map<String, Value>,
    /// Metrics, as `rotorlab run --format json` gives them (no trace).
    pub metrics: Metrics,
    /// `null`, or when and why the run stopped.
    #[cfg_attr(feature = "typescript", tsify(type = "DivergenceInfo | null"))]
    pub diverged: Option<Divergence>,
}

/// Distribution of one metric over a cell's finished runs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Stats {
    /// Number of values.
    pub n: u64,
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator; 0 for one value).
    pub sd: f64,
    /// Smallest value.
    pub min: f64,
    /// 5th percentile (linear between order statistics, as numpy's default).
    pub p5: f64,
    /// Median.
    pub p50: f64,
    /// 95th percentile.
    pub p95: f64,
    /// Largest value.
    pub max: f64,
}

/// A statistic of the U1 input only.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct U1<T> {
    /// U1 (thrust).
    pub u1: T,
}

/// The summarised metrics, in the shape of [`Metrics`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct SummaryMetrics {
    /// IAE per DoF.
    pub iae: PerAxis<Stats>,
    /// Peak commanded U1.
    pub peak_cmd: U1<Stats>,
    /// Time U1 was saturated.
    pub time_saturated: U1<Stats>,
}

/// Paired comparison of one controller against another in one cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct WinRate {
    /// Draws where both runs are present.
    pub pairs: u64,
    /// Share of those draws where this controller's IAE is lower (ties count
    /// half; a diverged run's IAE counts as +∞, so two diverged runs tie).
    pub iae: PerAxis<f64>,
}

/// Summary of one controller in one cell.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct CellSummary {
    /// Cell number.
    pub cell_index: u64,
    /// The cell's value on each sweep axis.
    #[cfg_attr(feature = "typescript", tsify(type = "StudyValue[]"))]
    pub cell: Vec<Value>,
    /// Controller id.
    pub controller: String,
    /// Runs summarised (present rows).
    pub runs: u64,
    /// How many of them diverged.
    pub diverged: u64,
    /// Statistics over the runs that did not diverge (`null` when none did not).
    #[cfg_attr(feature = "typescript", tsify(type = "SummaryMetrics | null"))]
    pub metrics: Option<SummaryMetrics>,
    /// Win rate against each other controller, by its id.
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, WinRate>"))]
    pub wins: BTreeMap<String, WinRate>,
}

/// Which part of the indices a process runs: those with index mod `count` = `index`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Shard {
    /// I, 0 ≤ I < N.
    pub index: u64,
    /// N ≥ 1.
    pub count: u64,
}

impl Shard {
    /// Parses `I/N` (0 ≤ I < N).
    pub fn parse(text: &str) -> Result<Shard, ConfigError> {
        let bad = || {
            ConfigError::invalid(
                "--shard",
                text,
                "must be I/N with whole numbers 0 ≤ I < N, e.g. 0/4",
            )
        };
        let (i, n) = text.split_once('/').ok_or_else(bad)?;
        let index: u64 = i.trim().parse().map_err(|_| bad())?;
        let count: u64 = n.trim().parse().map_err(|_| bad())?;
        if count == 0 || index >= count {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The indices below `total` that this shard runs, in order.
    pub fn indices(self, total: u64) -> impl Iterator<Item = u64> {
        let step = usize::try_from(self.count.max(1)).unwrap_or(usize::MAX);
        (self.index..total).step_by(step)
    }
}

/// The output of `rotorlab study` (and of `merge`): the spec, the expansion,
/// the rows in index order and, when every row is there, the summary.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct StudyOutput {
    /// The study as run (every default filled in).
    pub study: Study,
    /// Runs in the whole study.
    pub runs: u64,
    /// Cells in the whole study.
    pub cells: u64,
    /// The swept axes and their values.
    pub axes: Vec<AxisValues>,
    /// Controller ids in index order.
    pub controllers: Vec<String>,
    /// `null` for a whole study, or which shard these rows are.
    #[cfg_attr(feature = "typescript", tsify(type = "Shard | null"))]
    pub shard: Option<Shard>,
    /// The rows, in index order.
    pub rows: Vec<Row>,
    /// Per cell and controller (`null` in a shard's output: merge first).
    #[cfg_attr(feature = "typescript", tsify(type = "CellSummary[] | null"))]
    pub summary: Option<Vec<CellSummary>>,
}

/// A JSON pointer for a dotted path (as `SimConfig::with_set` walks it).
pub(crate) fn pointer(path: &str) -> String {
    path.split('.')
        .map(|k| format!("/{}", k.replace('~', "~0").replace('/', "~1")))
        .collect()
}

/// `e`, said of a part of the study: `at: e`.
fn at(at: impl Into<String>, e: ConfigError) -> ConfigError {
    ConfigError::Parse {
        path: at.into(),
        message: e.to_string(),
    }
}

fn show(v: &Value) -> String {
    match v {
        Value::Number(n) => n.as_f64().map(fmt).unwrap_or_else(|| n.to_string()),
        other => other.to_string(),
    }
}

fn show_list(vs: &[Value]) -> String {
    format!("[{}]", vs.iter().map(show).collect::<Vec<_>>().join(", "))
}

/// n of a linspace/logspace: a whole number from 1 to `max`.
fn count(path: &str, n: f64, max: u64) -> Result<usize, ConfigError> {
    if n.is_finite() && n.fract() == 0.0 && n >= 1.0 && n <= max as f64 {
        Ok(n as usize)
    } else {
        Err(ConfigError::invalid(
            path,
            fmt(n),
            format!("the number of values must be a whole number from 1 to {max}"),
        ))
    }
}

fn finite(path: &str, v: f64) -> Result<(), ConfigError> {
    crate::error::rules::finite(path, v)
}

/// numpy's `linspace(lo, hi, n)`: lo + i·(hi − lo)/(n − 1), the last exactly hi.
fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if n == 1 {
        return vec![lo];
    }
    let step = (hi - lo) / (n - 1) as f64;
    (0..n)
        .map(|i| if i == n - 1 { hi } else { i as f64 * step + lo })
        .collect()
}

/// n values from lo to hi (both > 0) with a constant ratio:
/// exp(ln lo + i·(ln hi − ln lo)/(n − 1)), the ends exactly lo and hi.
fn logspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    let (a, b) = (crate::math::ln(lo), crate::math::ln(hi));
    linspace(a, b, n)
        .into_iter()
        .enumerate()
        .map(|(i, e)| {
            if i == 0 {
                lo
            } else if i == n - 1 {
                hi
            } else {
                crate::math::exp(e)
            }
        })
        .collect()
}

fn axis_values(i: usize, a: &SweepAxis, max: u64) -> Result<Vec<Value>, ConfigError> {
    let p = format!("sweep.{i}");
    let given = [
        a.values.is_some(),
        a.linspace.is_some(),
        a.logspace.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(ConfigError::invalid(
            p,
            format!("{{path: {}, …}}", a.path),
            "must give exactly one of values, linspace or logspace",
        ));
    }
    if let Some(vs) = &a.values {
        if vs.is_empty() {
            return Err(ConfigError::invalid(
                format!("{p}.values"),
                "[]",
                "an axis must hold at least one value",
            ));
        }
        if vs.len() as u64 > max {
            return Err(ConfigError::invalid(
                format!("{p}.values"),
                format!("{} values", vs.len()),
                format!("at most {max}"),
            ));
        }
        for (j, v) in vs.iter().enumerate() {
            if !(v.is_number() || v.is_string() || v.is_boolean()) {
                return Err(ConfigError::invalid(
                    format!("{p}.values.{j}"),
                    v.to_string(),
                    "must be a number, a string or a boolean",
                ));
            }
        }
        return Ok(vs.clone());
    }
    let (name, [lo, hi, n]) = match (a.linspace, a.logspace) {
        (Some(l), _) => ("linspace", l),
        (None, Some(l)) => ("logspace", l),
        (None, None) => return Ok(Vec::new()),
    };
    finite(&format!("{p}.{name}.0"), lo)?;
    finite(&format!("{p}.{name}.1"), hi)?;
    let n = count(&format!("{p}.{name}.2"), n, max)?;
    let xs = if name == "linspace" {
        linspace(lo, hi, n)
    } else {
        for (j, v) in [(0, lo), (1, hi)] {
            if v <= 0.0 {
                return Err(ConfigError::invalid(
                    format!("{p}.logspace.{j}"),
                    fmt(v),
                    "must be greater than 0 (logspace takes the values themselves, not their logarithms)",
                ));
            }
        }
        logspace(lo, hi, n)
    };
    Ok(xs.into_iter().map(Value::from).collect())
}

fn draw_kind(i: usize, r: &RandomDraw) -> Result<Kind, ConfigError> {
    let p = format!("random.{i}");
    let given = [
        r.uniform.is_some(),
        r.normal.is_some(),
        r.scale.is_some(),
        r.seed.is_some(),
    ];
    if given.iter().filter(|g| **g).count() != 1 {
        return Err(ConfigError::invalid(
            p,
            format!("{{path: {}, …}}", r.path),
            "must give exactly one of uniform, normal, scale or seed",
        ));
    }
    if let Some([lo, hi]) = r.uniform {
        finite(&format!("{p}.uniform.0"), lo)?;
        finite(&format!("{p}.uniform.1"), hi)?;
        if lo > hi {
            return Err(ConfigError::invalid(
                format!("{p}.uniform.0"),
                fmt(lo),
                format!("must be at most the upper end {}", fmt(hi)),
            ));
        }
        return Ok(Kind::Uniform(lo, hi));
    }
    if let Some([mean, sd]) = r.normal {
        finite(&format!("{p}.normal.0"), mean)?;
        crate::error::rules::within(&format!("{p}.normal.1"), sd, 0.0, f64::MAX)?;
        return Ok(Kind::Normal(mean, sd));
    }
    if let Some([f]) = r.scale {
        crate::error::rules::within(&format!("{p}.scale.0"), f, 0.0, 1.0)?;
        return Ok(Kind::Scale(f));
    }
    match r.seed {
        Some(true) => Ok(Kind::Seed),
        _ => Err(ConfigError::invalid(
            format!("{p}.seed"),
            "false",
            "must be true (a fresh 53-bit integer per draw), or leave it out",
        )),
    }
}

/// The values of draw k of cell c, in `random`'s order, for controller j.
fn draw_values(draws: &[DrawPlan], seed: u64, cell: u64, k: u64, j: usize) -> Vec<Drawn> {
    let mut g = Stream::new(seed, draw_stream(cell, k));
    draws
        .iter()
        .map(|d| match d.kind {
            Kind::Uniform(lo, hi) => Drawn::F(lo + (hi - lo) * g.uniform()),
            Kind::Normal(mean, sd) => Drawn::F(mean + sd * g.normal()),
            Kind::Scale(f) => Drawn::F(d.base[j] * (1.0 - f + 2.0 * f * g.uniform())),
            Kind::Seed => Drawn::I(g.seed53()),
        })
        .collect()
}

/// `v` with each (path, value) set, as `--set` sets them, then parsed.
fn with_values<'a>(
    mut v: Value,
    items: impl IntoIterator<Item = (&'a str, Value)>,
) -> Result<SimConfig, ConfigError> {
    let mut unknown = None;
    for (path, value) in items {
        if let Some(e) = set_path(&mut v, path, value)? {
            unknown.get_or_insert(e);
        }
    }
    SimConfig::from_full_value(v).map_err(|e| match unknown {
        Some(not_found) if e.to_string().contains("unknown field") => not_found,
        _ => e,
    })
}

impl Plan {
    fn new(study: Study, max_runs: u64) -> Result<Plan, ConfigError> {
        let scenario = scenarios::scenario(&study.scenario)?;
        if study.controllers.is_empty() {
            return Err(ConfigError::invalid(
                "controllers",
                "[]",
                format!(
                    "must name at least one controller: {}",
                    scenarios::CONTROLLERS.map(|c| c.id).join(", ")
                ),
            ));
        }
        let mut presets = Vec::new();
        for (i, id) in study.controllers.iter().enumerate() {
            let p = scenarios::controller(id).map_err(|e| at(format!("controllers.{i}"), e))?;
            if presets.iter().any(|q: &&ControllerPreset| q.id == p.id) {
                return Err(ConfigError::invalid(
                    format!("controllers.{i}"),
                    id,
                    "names a controller already in the list",
                ));
            }
            presets.push(p);
        }
        if study.seed > MAX_SEED {
            return Err(ConfigError::invalid(
                "seed",
                study.seed,
                format!("must be a whole number from 0 to 2^53 − 1 = {MAX_SEED}"),
            ));
        }
        if study.runs < 1 || study.runs > MAX_DRAWS_PER_CELL {
            return Err(ConfigError::invalid(
                "runs",
                study.runs,
                format!("must be between 1 and {MAX_DRAWS_PER_CELL} draws per cell"),
            ));
        }
        if study.runs > 1 && study.random.is_empty() {
            return Err(ConfigError::invalid(
                "runs",
                study.runs,
                "must be 1 when random is empty (every draw would be the same run)",
            ));
        }
        if study.sweep.len() > MAX_AXES {
            return Err(ConfigError::invalid(
                "sweep",
                format!("{} axes", study.sweep.len()),
                format!("at most {MAX_AXES} axes"),
            ));
        }

        // Shape and cap, before any config is built.
        let values = study
            .sweep
            .iter()
            .enumerate()
            .map(|(i, a)| axis_values(i, a, max_runs))
            .collect::<Result<Vec<_>, _>>()?;
        let kinds = study
            .random
            .iter()
            .enumerate()
            .map(|(i, r)| draw_kind(i, r))
            .collect::<Result<Vec<_>, _>>()?;
        let cells = values
            .iter()
            .try_fold(1u64, |acc, v| acc.checked_mul(v.len() as u64));
        let total = cells
            .and_then(|c| c.checked_mul(study.runs))
            .and_then(|c| c.checked_mul(presets.len() as u64));
        let (cells, total) = match (cells, total) {
            (Some(c), Some(t)) if t <= max_runs => (c, t),
            _ => {
                let shape: Vec<String> = values.iter().map(|v| v.len().to_string()).collect();
                return Err(ConfigError::invalid(
                    "runs",
                    format!(
                        "{} cells × {} draws × {} controllers = {} runs",
                        if shape.is_empty() {
                            "1".into()
                        } else {
                            shape.join(" × ")
                        },
                        study.runs,
                        presets.len(),
                        total.map_or("more than 2^64".into(), |t| t.to_string())
                    ),
                    format!("at most {max_runs} runs a study"),
                ));
            }
        };

        // Paths: each names a field once; `set` entries, then every other path, walked on the config.
        let mut seen: Vec<(&str, String)> = Vec::new();
        let named = study
            .sweep
            .iter()
            .enumerate()
            .map(|(i, a)| (a.path.as_str(), format!("sweep.{i}.path")))
            .chain(
                study
                    .random
                    .iter()
                    .enumerate()
                    .map(|(i, r)| (r.path.as_str(), format!("random.{i}.path"))),
            );
        for (path, where_) in named {
            if let Some((_, first)) = seen.iter().find(|(p, _)| *p == path) {
                return Err(ConfigError::invalid(
                    where_,
                    path,
                    format!("is already swept or drawn by {first}; a path may appear once"),
                ));
            }
            seen.push((path, where_));
        }
        let mut bases = Vec::new();
        for p in &presets {
            let mut cfg = scenario.config();
            p.apply(&mut cfg);
            for (path, value) in &study.set {
                let text = serde_json::to_string(value).unwrap_or_default();
                cfg = cfg
                    .with_set(path, &text)
                    .map_err(|e| at(format!("set.{path}"), e))?;
            }
            bases.push(cfg);
        }
        // Walk each swept or drawn path with a value of its kind, for the
        // messages `--set` gives (unknown field, known fields here, wrong type).
        for (i, (a, vs)) in study.sweep.iter().zip(&values).enumerate() {
            let text = serde_json::to_string(&vs[0]).unwrap_or_default();
            bases[0]
                .with_set(&a.path, &text)
                .map_err(|e| at(format!("sweep.{i}"), e))?;
        }
        let mut draws = Vec::new();
        for (i, (r, kind)) in study.random.iter().zip(&kinds).enumerate() {
            let probe = match kind {
                Kind::Seed => "0".to_string(),
                _ => "1".to_string(),
            };
            bases[0]
                .with_set(&r.path, &probe)
                .map_err(|e| at(format!("random.{i}"), e))?;
            let ptr = pointer(&r.path);
            let mut base = Vec::new();
            for b in &bases {
                let v = b.to_value().pointer(&ptr).cloned().unwrap_or(Value::Null);
                match (kind, v.as_f64()) {
                    (_, Some(x)) => base.push(x),
                    (Kind::Scale(_), None) => {
                        return Err(ConfigError::invalid(
                            format!("random.{i}.scale"),
                            format!("{} = {}", r.path, v),
                            "scale multiplies the field's value, which must be a number",
                        ))
                    }
                    (_, None) => base.push(0.0),
                }
            }
            draws.push(DrawPlan {
                path: r.path.clone(),
                kind: *kind,
                base,
            });
        }
        let axes = study
            .sweep
            .iter()
            .zip(values)
            .map(|(a, values)| AxisPlan {
                path: a.path.clone(),
                values,
            })
            .collect();
        let plan = Plan {
            bases: bases.iter().map(SimConfig::to_value).collect(),
            study,
            presets,
            axes,
            draws,
            cells,
            total,
        };
        plan.check_cells()?;
        Ok(plan)
    }

    /// Every cell's config, for every controller, with the draws at their low
    /// and their high ends (see the module's doc).
    fn check_cells(&self) -> Result<(), ConfigError> {
        for c in 0..self.cells {
            let cell = self.cell_values(c);
            let ends: Vec<Vec<(Drawn, Drawn)>> = (0..self.presets.len())
                .map(|j| self.draw_ends(c, j))
                .collect();
            for (j, base) in self.bases.iter().enumerate() {
                let corners: &[bool] = if self.draws.is_empty() {
                    &[false]
                } else {
                    &[false, true]
                };
                for &high in corners {
                    let items = self
                        .axes
                        .iter()
                        .zip(&cell)
                        .map(|(a, v)| (a.path.as_str(), v.clone()))
                        .chain(self.draws.iter().zip(&ends[j]).map(|(d, (lo, hi))| {
                            (d.path.as_str(), if high { *hi } else { *lo }.to_value())
                        }));
                    let cfg = with_values(base.clone(), items)
                        .and_then(|cfg| crate::sim::validate(&cfg).map(|_| cfg));
                    if let Err(e) = cfg {
                        return Err(self.locate_error(e, &cell, j, high));
                    }
                }
            }
        }
        Ok(())
    }

    /// The lowest and highest value each draw can take in cell c for controller j.
    fn draw_ends(&self, c: u64, j: usize) -> Vec<(Drawn, Drawn)> {
        let normal_seen = self
            .draws
            .iter()
            .any(|d| matches!(d.kind, Kind::Normal(..)));
        let mut seen: Vec<(f64, f64)> = vec![(f64::INFINITY, f64::NEG_INFINITY); self.draws.len()];
        if normal_seen {
            for k in 0..self.study.runs {
                for (s, v) in
                    seen.iter_mut()
                        .zip(draw_values(&self.draws, self.study.seed, c, k, j))
                {
                    let v = v.as_f64();
                    *s = (s.0.min(v), s.1.max(v));
                }
            }
        }
        self.draws
            .iter()
            .zip(seen)
            .map(|(d, s)| match d.kind {
                Kind::Uniform(lo, hi) => (Drawn::F(lo), Drawn::F(hi)),
                Kind::Normal(..) => (Drawn::F(s.0), Drawn::F(s.1)),
                Kind::Scale(f) => {
                    let (a, b) = (d.base[j] * (1.0 - f), d.base[j] * (1.0 + f));
                    (Drawn::F(a.min(b)), Drawn::F(a.max(b)))
                }
                Kind::Seed => (Drawn::I(0), Drawn::I(MAX_SEED)),
            })
            .collect()
    }

    /// Says which part of the study a cell's validation error comes from.
    fn locate_error(&self, e: ConfigError, cell: &[Value], j: usize, high: bool) -> ConfigError {
        let ctl = self.presets[j].id;
        let in_cell = if cell.is_empty() {
            format!("controller {ctl}")
        } else {
            format!("cell {}, controller {ctl}", show_list(cell))
        };
        if let Some(i) = self.axes.iter().position(|a| a.path == e.path()) {
            return with_note(at(format!("sweep.{i}"), e), &in_cell);
        }
        if let Some(i) = self.draws.iter().position(|d| d.path == e.path()) {
            let d = &self.draws[i];
            let end = match (d.kind, high) {
                (Kind::Normal(..), false) => "the smallest value drawn",
                (Kind::Normal(..), true) => "the largest value drawn",
                (_, false) => "the low end of the draw",
                (_, true) => "the high end of the draw",
            };
            return with_note(
                at(format!("random.{i}.{}", d.kind.name()), e),
                &format!("{end}; {in_cell}"),
            );
        }
        if self.study.set.contains_key(e.path()) {
            return with_note(at(format!("set.{}", e.path()), e), &in_cell);
        }
        with_note(at("(study)", e), &in_cell)
    }

    /// The study as planned.
    pub fn study(&self) -> &Study {
        &self.study
    }

    /// Number of runs.
    pub fn len(&self) -> u64 {
        self.total
    }

    /// True when the study has no run (never: a plan has at least one).
    pub fn is_empty(&self) -> bool {
        self.total == 0
    }

    /// Number of cells.
    pub fn cells(&self) -> u64 {
        self.cells
    }

    /// The controller ids in index order.
    pub fn controllers(&self) -> Vec<String> {
        self.presets.iter().map(|p| p.id.to_string()).collect()
    }

    /// The swept axes and their values.
    pub fn axes(&self) -> Vec<AxisValues> {
        self.axes
            .iter()
            .map(|a| AxisValues {
                path: a.path.clone(),
                values: a.values.clone(),
            })
            .collect()
    }

    /// What the study expands to.
    pub fn info(&self, max_runs: u64) -> StudyInfo {
        StudyInfo {
            runs: self.total,
            cells: self.cells,
            draws: self.study.runs,
            shape: self.axes.iter().map(|a| a.values.len()).collect(),
            axes: self.axes(),
            random: self
                .draws
                .iter()
                .map(|d| DrawInfo {
                    path: d.path.clone(),
                    kind: d.kind.name(),
                })
                .collect(),
            controllers: self.controllers(),
            max_runs,
        }
    }

    /// Cell, draw and controller of `index` (`None` past the last run).
    pub fn locate(&self, index: u64) -> Option<RunIndex> {
        if index >= self.total {
            return None;
        }
        let n = self.presets.len() as u64;
        let controller = (index % n) as usize;
        let rest = index / n;
        Some(RunIndex {
            index,
            cell: rest / self.study.runs,
            draw: rest % self.study.runs,
            controller,
        })
    }

    /// The run index of (cell, draw, controller position); each must be in
    /// range (below [`Plan::cells`], the study's `runs`, the controllers).
    pub fn index_of(&self, cell: u64, draw: u64, controller: usize) -> u64 {
        (cell * self.study.runs + draw) * self.presets.len() as u64 + controller as u64
    }

    /// Cell c's position on each axis (row-major: the last axis varies
    /// fastest); `None` past the last cell.
    pub fn cell_coords(&self, c: u64) -> Option<Vec<usize>> {
        if c >= self.cells {
            return None;
        }
        let mut rest = c;
        let mut out: Vec<usize> = self
            .axes
            .iter()
            .rev()
            .map(|a| {
                let n = a.values.len() as u64;
                let k = (rest % n) as usize;
                rest /= n;
                k
            })
            .collect();
        out.reverse();
        Some(out)
    }

    /// The cell at `coords`, one position per axis (the inverse of
    /// [`Plan::cell_coords`]); `None` for a wrong count or a position past
    /// its axis.
    pub fn cell_at(&self, coords: &[usize]) -> Option<u64> {
        if coords.len() != self.axes.len() {
            return None;
        }
        self.axes.iter().zip(coords).try_fold(0u64, |c, (a, &k)| {
            (k < a.values.len()).then(|| c * a.values.len() as u64 + k as u64)
        })
    }

    /// Cell c's value on each axis (row-major: the last axis varies fastest).
    pub fn cell_values(&self, c: u64) -> Vec<Value> {
        let coords = self.cell_coords(c % self.cells.max(1)).unwrap_or_default();
        self.axes
            .iter()
            .zip(coords)
            .map(|(a, k)| a.values[k].clone())
            .collect()
    }

    /// `path = value` per axis of cell c, joined by `, ` (empty without a
    /// sweep); numbers exact, in their shortest round-trip form.
    pub fn cell_label(&self, c: u64) -> String {
        self.axes
            .iter()
            .zip(self.cell_values(c))
            .map(|(a, v)| format!("{} = {}", a.path, show(&v)))
            .collect::<Vec<_>>()
            .join(", ")
    }

    /// Cell c: its position, values and label; `None` past the last cell.
    pub fn cell(&self, c: u64) -> Option<CellInfo> {
        Some(CellInfo {
            cell: c,
            coords: self.cell_coords(c)?,
            values: self.cell_values(c),
            label: self.cell_label(c),
        })
    }

    /// The run indices of cell c for the controller at `position`, one per
    /// draw, in draw order; `None` past the last cell or controller.
    pub fn runs_of(&self, cell: u64, position: usize) -> Option<Vec<u64>> {
        (cell < self.cells && position < self.presets.len()).then(|| {
            (0..self.study.runs)
                .map(|k| self.index_of(cell, k, position))
                .collect()
        })
    }

    /// Which run `index` is: cell, draw, controller, drawn values and a
    /// label for readouts; `None` past the last run.
    pub fn describe(&self, index: u64) -> Option<RunInfo> {
        let at_ = self.locate(index)?;
        let preset = self.presets[at_.controller];
        let cell_label = self.cell_label(at_.cell);
        let drawn = self.drawn(at_);
        let mut label = preset.label.to_string();
        if !cell_label.is_empty() {
            label += &format!(", {cell_label}");
        }
        if self.study.runs > 1 {
            label += &format!(", draw {}", at_.draw);
        }
        if !drawn.is_empty() {
            let each: Vec<String> = drawn
                .iter()
                .map(|(p, v)| format!("{p} = {}", show(v)))
                .collect();
            label += &format!(" ({})", each.join(", "));
        }
        Some(RunInfo {
            index,
            cell: at_.cell,
            draw: at_.draw,
            controller: preset.id.to_string(),
            position: at_.controller,
            cell_label,
            drawn,
            label,
        })
    }

    /// The drawn values of a run, by path.
    pub fn drawn(&self, at: RunIndex) -> Map<String, Value> {
        self.draws
            .iter()
            .zip(draw_values(
                &self.draws,
                self.study.seed,
                at.cell,
                at.draw,
                at.controller,
            ))
            .map(|(d, v)| (d.path.clone(), v.to_value()))
            .collect()
    }

    fn out_of_range(&self, index: u64) -> ConfigError {
        ConfigError::invalid(
            "index",
            index,
            format!("must be below the study's {} runs", self.total),
        )
    }

    /// The full config of run `index`: what `rotorlab run` with the same
    /// settings runs, bit for bit. Validated.
    pub fn config(&self, index: u64) -> Result<SimConfig, ConfigError> {
        let at_ = self.locate(index).ok_or_else(|| self.out_of_range(index))?;
        let cell = self.cell_values(at_.cell);
        let drawn = draw_values(
            &self.draws,
            self.study.seed,
            at_.cell,
            at_.draw,
            at_.controller,
        );
        let items = self
            .axes
            .iter()
            .zip(cell)
            .map(|(a, v)| (a.path.as_str(), v))
            .chain(
                self.draws
                    .iter()
                    .zip(drawn)
                    .map(|(d, v)| (d.path.as_str(), v.to_value())),
            );
        let cfg = with_values(self.bases[at_.controller].clone(), items)
            .and_then(|c| crate::sim::validate(&c).map(|_| c))
            .map_err(|e| at(format!("run {index}"), e))?;
        Ok(cfg)
    }

    /// Runs `index` (metrics only) and gives its row.
    pub fn run(&self, index: u64) -> Result<Row, ConfigError> {
        let cfg = self.config(index)?;
        let r = simulate_metrics(&cfg).map_err(|e| at(format!("run {index}"), e))?;
        self.row(index, r.metrics, r.diverged)
    }

    /// The row of run `index` from its metrics and divergence (run elsewhere:
    /// the tuner's batches, a page's workers).
    pub fn row(
        &self,
        index: u64,
        metrics: Metrics,
        diverged: Option<Divergence>,
    ) -> Result<Row, ConfigError> {
        let at_ = self.locate(index).ok_or_else(|| self.out_of_range(index))?;
        Ok(Row {
            index,
            cell: self.cell_values(at_.cell),
            draw: at_.draw,
            controller: self.presets[at_.controller].id.to_string(),
            drawn: self.drawn(at_),
            metrics,
            diverged,
        })
    }

    /// Runs `from..to` in order (for the page's workers, which take chunks).
    pub fn run_range(&self, from: u64, to: u64) -> Result<Vec<Row>, ConfigError> {
        if from > to || to > self.total {
            return Err(ConfigError::invalid(
                "from..to",
                format!("{from}..{to}"),
                format!("must satisfy from ≤ to ≤ {} (the study's runs)", self.total),
            ));
        }
        (from..to).map(|i| self.run(i)).collect()
    }

    /// Checks that `row` is this plan's run `row.index`.
    fn check_row(&self, i: usize, row: &Row) -> Result<RunIndex, ConfigError> {
        let at_ = self
            .locate(row.index)
            .ok_or_else(|| at(format!("rows.{i}"), self.out_of_range(row.index)))?;
        let ctl = self.presets[at_.controller].id;
        if row.controller != ctl || row.draw != at_.draw || row.cell != self.cell_values(at_.cell) {
            return Err(ConfigError::invalid(
                format!("rows.{i}"),
                format!(
                    "index {} (cell {}, draw {}, {})",
                    row.index,
                    show_list(&row.cell),
                    row.draw,
                    row.controller
                ),
                format!(
                    "run {} of this study is cell {}, draw {}, {ctl}",
                    row.index,
                    show_list(&self.cell_values(at_.cell)),
                    at_.draw
                ),
            ));
        }
        Ok(at_)
    }

    /// Rows (any subset, any order) sorted by index, each checked against
    /// the plan; a repeated index is an error.
    pub fn order_rows(&self, rows: Vec<Row>) -> Result<Vec<Row>, ConfigError> {
        for (i, r) in rows.iter().enumerate() {
            self.check_row(i, r)?;
        }
        let mut rows = rows;
        rows.sort_by_key(|r| r.index);
        if let Some(w) = rows.windows(2).find(|w| w[0].index == w[1].index) {
            return Err(ConfigError::invalid(
                "rows",
                format!("index {}", w[0].index),
                "appears twice; each run may appear once",
            ));
        }
        Ok(rows)
    }

    /// Summary per cell and controller of `rows` (any subset of the study's
    /// runs, in any order): statistics of each IAE, peak commanded U1 and time
    /// saturated U1 over the runs that did not diverge, the diverged count,
    /// and paired win rates. A cell and controller with no row is left out.
    pub fn summarise(&self, rows: &[Row]) -> Result<Vec<CellSummary>, ConfigError> {
        let rows = self.order_rows(rows.to_vec())?;
        let n = self.presets.len();
        // (cell, draw) → the row of each controller.
        let mut by_cell: BTreeMap<u64, BTreeMap<u64, Vec<Option<&Row>>>> = BTreeMap::new();
        for r in &rows {
            if let Some(at_) = self.locate(r.index) {
                by_cell
                    .entry(at_.cell)
                    .or_default()
                    .entry(at_.draw)
                    .or_insert_with(|| vec![None; n])[at_.controller] = Some(r);
            }
        }
        let mut out = Vec::new();
        for (&c, draws) in &by_cell {
            for (j, p) in self.presets.iter().enumerate() {
                let mine: Vec<&Row> = draws.values().filter_map(|d| d[j]).collect();
                if mine.is_empty() {
                    continue;
                }
                let finished: Vec<&Metrics> = mine
                    .iter()
                    .filter(|r| r.diverged.is_none())
                    .map(|r| &r.metrics)
                    .collect();
                let metrics = (!finished.is_empty()).then(|| {
                    let col = |f: &dyn Fn(&Metrics) -> f64| {
                        stats(&finished.iter().map(|m| f(m)).collect::<Vec<_>>())
                    };
                    SummaryMetrics {
                        iae: PerAxis::from_fn(|a: Axis| col(&|m: &Metrics| m.iae[a])),
                        peak_cmd: U1 {
                            u1: col(&|m| m.peak_cmd.u1),
                        },
                        time_saturated: U1 {
                            u1: col(&|m| m.time_saturated.u1),
                        },
                    }
                });
                let mut wins = BTreeMap::new();
                for (o, q) in self.presets.iter().enumerate() {
                    if o == j {
                        continue;
                    }
                    let pairs: Vec<(&Row, &Row)> = draws
                        .values()
                        .filter_map(|d| Some((d[j]?, d[o]?)))
                        .collect();
                    if pairs.is_empty() {
                        continue;
                    }
                    let iae = PerAxis::from_fn(|a: Axis| {
                        let score: f64 = pairs
                            .iter()
                            .map(|(m, t)| {
                                let (x, y) = (paired_iae(m, a), paired_iae(t, a));
                                if x < y {
                                    1.0
                                } else if x == y {
                                    0.5
                                } else {
                                    0.0
                                }
                            })
                            .sum();
                        score / pairs.len() as f64
                    });
                    wins.insert(
                        q.id.to_string(),
                        WinRate {
                            pairs: pairs.len() as u64,
                            iae,
                        },
                    );
                }
                out.push(CellSummary {
                    cell_index: c,
                    cell: self.cell_values(c),
                    controller: p.id.to_string(),
                    runs: mine.len() as u64,
                    diverged: (mine.len() - finished.len()) as u64,
                    metrics,
                    wins,
                });
            }
        }
        Ok(out)
    }

    /// The output document for `rows` (checked, put in index order). With
    /// `shard` the summary is left out (merge the shards first); without it,
    /// every run must be there.
    pub fn output(&self, rows: Vec<Row>, shard: Option<Shard>) -> Result<StudyOutput, ConfigError> {
        let rows = self.order_rows(rows)?;
        let summary = match shard {
            Some(_) => None,
            None => {
                if rows.len() as u64 != self.total {
                    return Err(ConfigError::invalid(
                        "rows",
                        format!("{} rows", rows.len()),
                        format!("a whole study's output needs all {} runs", self.total),
                    ));
                }
                Some(self.summarise(&rows)?)
            }
        };
        Ok(StudyOutput {
            study: self.study.clone(),
            runs: self.total,
            cells: self.cells,
            axes: self.axes(),
            controllers: self.controllers(),
            shard,
            rows,
            summary,
        })
    }
}

impl StudyOutput {
    /// The rows as CSV: `index`, one column per sweep axis (its path), `draw`,
    /// `controller`, one column per random path, then every metric as
    /// `iae.x` … `steps` (`rbf_error_rms.*` empty without the RBF) and
    /// `diverged_t`, `diverged_step`, `diverged_reason` (empty unless the run
    /// diverged). Numbers in shortest round-trip form.
    pub fn rows_csv(&self) -> String {
        rows_csv(&self.axes, &self.study.random, &self.rows)
    }
}

fn csv_field(text: &str) -> String {
    if text.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", text.replace('"', "\"\""))
    } else {
        text.to_string()
    }
}

fn csv_value(v: &Value) -> String {
    match v {
        Value::String(s) => csv_field(s),
        Value::Null => String::new(),
        other => csv_field(&other.to_string()),
    }
}

/// See [`StudyOutput::rows_csv`].
pub fn rows_csv(axes: &[AxisValues], random: &[RandomDraw], rows: &[Row]) -> String {
    use crate::axes::Input;
    let mut head: Vec<String> = vec!["index".into()];
    head.extend(axes.iter().map(|a| csv_field(&a.path)));
    head.extend(["draw".into(), "controller".into()]);
    head.extend(random.iter().map(|r| csv_field(&r.path)));
    for m in ["iae", "ise", "itae", "rms"] {
        head.extend(Axis::ALL.map(|a| format!("{m}.{}", a.id())));
    }
    for m in ["peak_cmd", "peak_applied", "time_saturated"] {
        head.extend(Input::ALL.map(|i| format!("{m}.{}", i.id())));
    }
    head.extend(Axis::ALL.map(|a| format!("rbf_error_rms.{}", a.id())));
    head.extend([
        "steps".into(),
        "diverged_t".into(),
        "diverged_step".into(),
        "diverged_reason".into(),
    ]);
    let mut out = head.join(",");
    out.push('\n');
    let num = |v: f64| format!("{v:?}");
    for r in rows {
        let mut f: Vec<String> = vec![r.index.to_string()];
        f.extend(r.cell.iter().map(csv_value));
        f.extend([r.draw.to_string(), csv_field(&r.controller)]);
        f.extend(
            random
                .iter()
                .map(|d| r.drawn.get(&d.path).map(csv_value).unwrap_or_default()),
        );
        let m = &r.metrics;
        for p in [&m.iae, &m.ise, &m.itae, &m.rms] {
            f.extend(Axis::ALL.map(|a| num(p[a])));
        }
        for p in [&m.peak_cmd, &m.peak_applied, &m.time_saturated] {
            f.extend(Input::ALL.map(|i| num(p[i])));
        }
        match &m.rbf_error_rms {
            Some(e) => f.extend(Axis::ALL.map(|a| num(e[a]))),
            None => f.extend(Axis::ALL.map(|_| String::new())),
        }
        f.push(m.steps.to_string());
        match &r.diverged {
            Some(d) => f.extend([num(d.t), d.step.to_string(), csv_field(&d.reason)]),
            None => f.extend([String::new(), String::new(), String::new()]),
        }
        out.push_str(&f.join(","));
        out.push('\n');
    }
    out
}

/// A run's IAE on `a` for the paired comparison: +∞ when it diverged.
fn paired_iae(r: &Row, a: Axis) -> f64 {
    if r.diverged.is_some() {
        f64::INFINITY
    } else {
        r.metrics.iae[a]
    }
}

/// Mean, sample sd, min, percentiles (linear, numpy's default) and max of `xs` (not empty).
pub(crate) fn stats(xs: &[f64]) -> Stats {
    let n = xs.len();
    let mean = xs.iter().sum::<f64>() / n as f64;
    let sd = if n > 1 {
        crate::math::sqrt(xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1) as f64)
    } else {
        0.0
    };
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    let pct = |p: f64| {
        let h = (n - 1) as f64 * p;
        let i = h.floor() as usize;
        let frac = h - i as f64;
        match sorted.get(i + 1) {
            Some(next) if frac > 0.0 => sorted[i] + frac * (next - sorted[i]),
            _ => sorted[i],
        }
    };
    Stats {
        n: n as u64,
        mean,
        sd,
        min: sorted[0],
        p5: pct(0.05),
        p50: pct(0.5),
        p95: pct(0.95),
        max: sorted[n - 1],
    }
}

/// Joins the outputs of the shards of one study (each `--shard I/N`, every I
/// once) into the output of the whole study, summary included: the same
/// document, to the byte, as the unsharded run. A whole study's own output
/// merges to itself.
pub fn merge(parts: Vec<StudyOutput>, max_runs: u64) -> Result<StudyOutput, ConfigError> {
    let Some(first) = parts.first() else {
        return Err(ConfigError::invalid(
            "merge",
            "no files",
            "give the output of every shard",
        ));
    };
    let study = first.study.clone();
    let count = first.shard.map_or(1, |s| s.count);
    let mut have = vec![false; usize::try_from(count).unwrap_or(usize::MAX).min(1 << 20)];
    if have.len() as u64 != count {
        return Err(ConfigError::invalid(
            "merge",
            format!("{count} shards"),
            "at most 1048576 shards",
        ));
    }
    for (i, p) in parts.iter().enumerate() {
        if p.study != study {
            return Err(ConfigError::invalid(
                format!("file {}", i + 1),
                "a different study",
                "every file must come from the same study spec",
            ));
        }
        let s = p.shard.unwrap_or(Shard { index: 0, count: 1 });
        if s.count != count || s.index >= count {
            return Err(ConfigError::invalid(
                format!("file {}", i + 1),
                format!("shard {}/{}", s.index, s.count),
                format!("every file must be a shard I/{count} of the same split"),
            ));
        }
        if std::mem::replace(&mut have[s.index as usize], true) {
            return Err(ConfigError::invalid(
                format!("file {}", i + 1),
                format!("shard {}/{count}", s.index),
                "appears twice; give each shard once",
            ));
        }
    }
    if let Some(missing) = have.iter().position(|h| !h) {
        return Err(ConfigError::invalid(
            "merge",
            format!("shard {missing}/{count}"),
            "is missing; give the output of every shard",
        ));
    }
    let plan = study.plan(max_runs)?;
    let mut rows = Vec::new();
    for (i, p) in parts.into_iter().enumerate() {
        let s = p.shard.unwrap_or(Shard { index: 0, count: 1 });
        if let Some(r) = p.rows.iter().find(|r| r.index % s.count != s.index) {
            return Err(ConfigError::invalid(
                format!("file {}", i + 1),
                format!("row index {}", r.index),
                format!("does not belong to shard {}/{}", s.index, s.count),
            ));
        }
        rows.extend(p.rows);
    }
    plan.output(rows, None)
}

/// `e` with a note in brackets at the end of its message.
fn with_note(e: ConfigError, note: &str) -> ConfigError {
    match e {
        ConfigError::Parse { path, message } => ConfigError::Parse {
            path,
            message: format!("{message} ({note})"),
        },
        other => other,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// numpy.linspace(0.5, 5, 4) and numpy.geomspace(1, 1000, 4) (ends exact).
    #[test]
    fn spaces_match_numpy() {
        assert_eq!(linspace(0.5, 5.0, 4), vec![0.5, 2.0, 3.5, 5.0]);
        assert_eq!(linspace(1.0, 2.0, 1), vec![1.0]);
        let g = logspace(1.0, 1000.0, 4);
        assert_eq!((g[0], g[3]), (1.0, 1000.0));
        assert!((g[1] - 10.0).abs() < 1e-12 && (g[2] - 100.0).abs() < 1e-12);
    }

    /// Linear percentiles as numpy's default: [1..5] p5 = 1.2, p50 = 3, p95 = 4.8; sd is the sample sd.
    #[test]
    fn stats_are_numpy_linear() {
        let s = stats(&[5.0, 1.0, 3.0, 2.0, 4.0]);
        assert_eq!((s.min, s.p50, s.max, s.mean), (1.0, 3.0, 5.0, 3.0));
        assert!((s.p5 - 1.2).abs() < 1e-12 && (s.p95 - 4.8).abs() < 1e-12);
        assert!((s.sd - 2.5f64.sqrt()).abs() < 1e-12);
        let one = stats(&[7.0]);
        assert_eq!((one.sd, one.p5, one.p95), (0.0, 7.0, 7.0));
    }

    #[test]
    fn shard_parses() {
        assert_eq!(Shard::parse("1/3").unwrap(), Shard { index: 1, count: 3 });
        for bad in ["3/3", "1", "a/2", "0/0", "-1/2"] {
            assert!(Shard::parse(bad).is_err(), "{bad}");
        }
        let s = Shard { index: 1, count: 3 };
        assert_eq!(s.indices(8).collect::<Vec<_>>(), vec![1, 4, 7]);
    }
}
