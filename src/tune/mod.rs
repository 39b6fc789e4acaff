//! Tuning: CMA-ES over any config fields, scored on training worlds, checked
//! on held-out ones (docs/fair.md).
//!
//! A [`TuneSpec`] names a scenario and a controller preset, the parameters to
//! tune (dotted config paths, as `--set`, each with a range on a linear or a
//! log scale), an objective (a weighted sum of metric keys, as a study's rows
//! name them), the training worlds (a study's random draws: every candidate
//! runs on the same draws, so candidates are compared on paired worlds), a
//! budget of objective evaluations and held-out tests.
//!
//! [`Tuner`] is a state machine of batches: [`Tuner::ask`] gives the configs
//! to run (one generation's candidates × the training worlds, then the
//! held-out tests), whoever runs them (a thread pool, the page's workers)
//! hands the outcomes back in the same order to [`Tuner::tell`], and
//! [`Tuner::output`] gives the result. A candidate's config is a pure function
//! of the spec and its values, the values come from [`cmaes`] with its own
//! random stream, and the objective is summed in a fixed order, so the same
//! spec gives the same evaluations and result to the bit on any number of
//! threads or workers, natively and in Wasm.

pub mod cmaes;
pub mod fair;

use crate::error::rules::fmt;
use crate::error::{deserialize_at, ConfigError};
use crate::metrics::Metrics;
use crate::random::SEED_LIMIT;
use crate::scenarios;
use crate::sim::{Divergence, RunMetrics, SimConfig};
use crate::study::{pointer, Plan, RandomDraw, Study, StudyOutput};
use cmaes::Cmaes;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};
use std::collections::BTreeMap;

/// Most objective evaluations a tune may have.
pub const MAX_BUDGET: u64 = 10_000;
/// Most runs (evaluations × training worlds, plus the tests) on the command line.
pub const CLI_MAX_RUNS: u64 = 200_000;
/// Most runs in the page.
pub const PAGE_MAX_RUNS: u64 = 20_000;
/// Most parameters.
pub const MAX_PARAMS: usize = 64;
/// Largest population λ.
pub const MAX_POPULATION: u64 = 1_000;
/// The initial step size σ₀ on the unit cube (a quarter of every range).
pub const DEFAULT_SIGMA: f64 = 0.25;
/// Largest objective weight (so that a weighted sum of finite metrics stays finite).
pub const MAX_WEIGHT: f64 = 1e9;
/// Held-out draws when `test.runs` is not given.
pub const DEFAULT_TEST_RUNS: u64 = 64;

/// A tune, as JSON (docs/fair.md §1).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct TuneSpec {
    /// Scenario id from the catalogue.
    pub scenario: String,
    /// The controller preset to tune.
    pub controller: String,
    /// Fixed config overrides by dotted path, as a study's `set`.
    #[serde(default)]
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, unknown>"))]
    pub set: Map<String, Value>,
    /// The parameters, in this order.
    pub params: Vec<Param>,
    /// Weight per metric key (`iae.z`, `time_saturated.u1`, …); the objective
    /// is Σ weight · metric, averaged over the training worlds.
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, number>"))]
    pub objective: BTreeMap<String, f64>,
    /// The training worlds (absent: the scenario as it is, one run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub worlds: Option<Worlds>,
    /// Held-out tests of the best values (absent: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub test: Option<TestSpec>,
    /// Objective evaluations (candidates), 1 to [`MAX_BUDGET`].
    pub budget: u64,
    /// Seed of the candidates' sampling (0 ≤ seed < 2⁵³).
    #[serde(default)]
    pub seed: u64,
    /// Candidates per generation, λ (default 4 + ⌊3 ln n⌋ for n parameters).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub population: Option<u64>,
    /// Initial step size on the unit cube, 0 < σ₀ ≤ 1 (default 0.25).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub sigma: Option<f64>,
}

/// One tuned parameter: a path (and any paths tied to it), a range and a scale.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Param {
    /// Dotted config path, e.g. `controller.pd.gains.z.kp`.
    pub path: String,
    /// Paths that take the same value (`controller.pd.gains.y.kp` beside `…x.kp`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub also: Vec<String>,
    /// `[lo, hi]`, lo < hi.
    pub range: [f64; 2],
    /// Searched on a log scale (lo > 0).
    #[serde(default)]
    pub log: bool,
    /// Where the search starts, inside the range (default: the config's value
    /// on `path`, clamped into the range; the range's middle when it has none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub start: Option<f64>,
}

/// The training worlds: a study's random draws.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct Worlds {
    /// Draws per world, as a study's `random`.
    #[serde(default)]
    pub random: Vec<RandomDraw>,
    /// Worlds (draws) per evaluation.
    #[serde(default = "one")]
    pub runs: u64,
    /// Seed of the draws.
    #[serde(default)]
    pub seed: u64,
}

fn one() -> u64 {
    1
}

/// Held-out tests: the training draws with another seed, on the training
/// scenario and on other scenarios.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct TestSpec {
    /// Held-out draws per scenario (default 64; 1 without training draws).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub runs: Option<u64>,
    /// Seed of the held-out draws (default: the training seed + 1; must differ from it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", tsify(optional))]
    pub seed: Option<u64>,
    /// Other scenarios, run with the same draws (and the held-out seed).
    #[serde(default)]
    pub scenarios: Vec<String>,
}

impl TuneSpec {
    /// Parses a tune spec from JSON text (unknown fields and wrong types are
    /// errors naming their path).
    pub fn from_json(text: &str) -> Result<TuneSpec, ConfigError> {
        let v: Value = serde_json::from_str(text).map_err(|e| ConfigError::Parse {
            path: "(root)".into(),
            message: format!("not valid JSON: {e}"),
        })?;
        Self::from_value(v)
    }

    /// Parses a tune spec from a JSON value.
    pub fn from_value(v: Value) -> Result<TuneSpec, ConfigError> {
        if !v.is_object() {
            return Err(ConfigError::Parse {
                path: "(root)".into(),
                message:
                    "expected a tune object {scenario, controller, params, objective, budget, …}"
                        .into(),
            });
        }
        deserialize_at(&v).map_err(|(path, message)| ConfigError::parse_at(path, message))
    }
}

/// `e`, said of a part of the spec: its path prefixed by `at`.
fn at(at: &str, e: ConfigError) -> ConfigError {
    match e {
        ConfigError::Invalid {
            path,
            value,
            allowed,
        } => ConfigError::Invalid {
            path: format!("{at}.{path}"),
            value,
            allowed,
        },
        ConfigError::Parse { path, message } => ConfigError::Parse {
            path: format!("{at}.{path}"),
            message,
        },
        other => ConfigError::Parse {
            path: at.into(),
            message: other.to_string(),
        },
    }
}

/// A parameter as checked: its paths and its map from the unit interval.
#[derive(Clone, Debug)]
struct ParamPlan {
    paths: Vec<String>,
    lo: f64,
    hi: f64,
    log: bool,
}

impl ParamPlan {
    /// The value at u ∈ [0, 1]: lo + (hi − lo) u, or lo (hi/lo)^u on a log
    /// scale, kept inside [lo, hi] (and exactly lo at 0, hi at 1).
    fn value(&self, u: f64) -> f64 {
        let v = if u <= 0.0 {
            self.lo
        } else if u >= 1.0 {
            self.hi
        } else if self.log {
            let (a, b) = (crate::math::ln(self.lo), crate::math::ln(self.hi));
            crate::math::exp(a + (b - a) * u)
        } else {
            self.lo + (self.hi - self.lo) * u
        };
        crate::math::min(crate::math::max(v, self.lo), self.hi)
    }

    /// The u of a value (clamped into [0, 1]); 0.5 for a value that is not a number.
    fn unit(&self, v: Option<f64>) -> f64 {
        let Some(v) = v.filter(|v| v.is_finite()) else {
            return 0.5;
        };
        let u = if self.log {
            if v <= 0.0 {
                return 0.0;
            }
            let (a, b) = (crate::math::ln(self.lo), crate::math::ln(self.hi));
            (crate::math::ln(v) - a) / (b - a)
        } else {
            (v - self.lo) / (self.hi - self.lo)
        };
        crate::math::min(crate::math::max(u, 0.0), 1.0)
    }
}

/// What one run handed back to [`Tuner::tell`]: its metrics and divergence.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Outcome {
    /// The run's metrics.
    pub metrics: Metrics,
    /// `null`, or when and why it stopped.
    #[cfg_attr(feature = "typescript", tsify(type = "DivergenceInfo | null"))]
    pub diverged: Option<Divergence>,
}

impl From<RunMetrics> for Outcome {
    fn from(r: RunMetrics) -> Self {
        Self {
            metrics: r.metrics,
            diverged: r.diverged,
        }
    }
}

/// One objective evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Evaluation {
    /// Evaluation number, from 0.
    pub eval: u64,
    /// CMA-ES generation it was sampled in.
    pub generation: u64,
    /// The parameter values, in the spec's order.
    pub values: Vec<f64>,
    /// The objective (`null`: +∞, a training world diverged).
    pub objective: Option<f64>,
    /// The best objective so far, this one included (`null`: none finite yet).
    pub best: Option<f64>,
    /// Training worlds that diverged.
    pub diverged: u64,
}

/// The best evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Best {
    /// Its evaluation number.
    pub eval: u64,
    /// Its value on every path, tied paths included.
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, number>"))]
    pub values: BTreeMap<String, f64>,
    /// Its objective (`null`: every evaluation diverged).
    pub objective: Option<f64>,
}

/// A held-out test of the best values on one scenario.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct TestResult {
    /// The scenario.
    pub scenario: String,
    /// True for the training scenario with held-out draws.
    pub held_out: bool,
    /// The runs and their summary, as a study's output.
    pub output: StudyOutput,
}

/// A finished tune.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct TuneOutput {
    /// The spec as run (defaults filled in).
    pub spec: TuneSpec,
    /// The parameter paths, in the order of every `values` array.
    pub params: Vec<String>,
    /// Candidates per generation.
    pub population: u64,
    /// Training worlds per evaluation.
    pub worlds: u64,
    /// The best evaluation.
    pub best: Best,
    /// Every evaluation, in order.
    pub history: Vec<Evaluation>,
    /// The best values on the training worlds again, run by run (the
    /// objective's parts per world).
    pub train: StudyOutput,
    /// The held-out tests (empty without `test`).
    pub test: Vec<TestResult>,
    /// The full config with the best values (the scenario, the preset, `set`
    /// and the values; no training draw).
    pub config: SimConfig,
    /// rotorlab's version.
    pub version: String,
}

/// What a batch of [`Tuner::ask`] is for.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum BatchKind {
    /// One generation's candidates, each on every training world (candidate-major).
    Train {
        /// The generation.
        generation: u64,
        /// The number of the first candidate's evaluation.
        first_eval: u64,
        /// The candidates' values, in the spec's parameter order.
        candidates: Vec<Vec<f64>>,
    },
    /// The held-out tests of the best values, scenario after scenario.
    Test,
}

/// Configs to run, and what for.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Batch {
    /// What the batch is.
    #[serde(flatten)]
    pub kind: BatchKind,
    /// The configs, each validated; their outcomes go to [`Tuner::tell`] in this order.
    pub jobs: Vec<SimConfig>,
}

/// How far a tune has come.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Progress {
    /// Runs done.
    pub runs_done: u64,
    /// Runs in the whole tune (training and tests).
    pub runs_total: u64,
    /// Evaluations done.
    pub evals_done: u64,
    /// The budget.
    pub budget: u64,
}

#[derive(Clone, Debug)]
enum Pending {
    Train {
        candidates: Vec<Vec<f64>>,
        first: u64,
    },
    /// The training worlds again, then each test, with the best values.
    Test(Box<Plan>, Vec<(String, bool, Plan)>),
}

/// A tune in progress (see the module's doc).
#[derive(Clone, Debug)]
pub struct Tuner {
    spec: TuneSpec,
    params: Vec<ParamPlan>,
    objective: Vec<(String, f64)>,
    worlds: u64,
    es: Cmaes,
    history: Vec<Evaluation>,
    best: Option<usize>,
    pending: Option<Pending>,
    test_runs: u64,
    tests: Option<(StudyOutput, Vec<TestResult>)>,
    max_runs: u64,
    runs_done: u64,
}

impl Tuner {
    /// Checks the spec (every path, range, metric key and world, before
    /// anything runs) against a cap of `max_runs` runs ([`CLI_MAX_RUNS`],
    /// [`PAGE_MAX_RUNS`]).
    pub fn new(spec: TuneSpec, max_runs: u64) -> Result<Tuner, ConfigError> {
        let mut spec = spec;
        scenarios::scenario(&spec.scenario)?;
        scenarios::controller(&spec.controller).map_err(|e| at("controller", e))?;
        if spec.params.is_empty() || spec.params.len() > MAX_PARAMS {
            return Err(ConfigError::invalid(
                "params",
                format!("{} parameters", spec.params.len()),
                format!("must list 1 to {MAX_PARAMS} parameters"),
            ));
        }
        if spec.budget < 1 || spec.budget > MAX_BUDGET {
            return Err(ConfigError::invalid(
                "budget",
                spec.budget,
                format!("must be a whole number of evaluations from 1 to {MAX_BUDGET}"),
            ));
        }
        if spec.seed >= SEED_LIMIT {
            return Err(ConfigError::invalid(
                "seed",
                spec.seed,
                format!(
                    "must be a whole number from 0 to 2^53 − 1 = {}",
                    SEED_LIMIT - 1
                ),
            ));
        }
        let mut params = Vec::new();
        let mut seen: Vec<(String, String)> = spec
            .set
            .keys()
            .map(|k| (k.clone(), format!("set.{k}")))
            .collect();
        for (i, p) in spec.params.iter().enumerate() {
            let [lo, hi] = p.range;
            let here = format!("params.{i}.range");
            if !lo.is_finite() || !hi.is_finite() {
                return Err(ConfigError::invalid(
                    here,
                    format!("[{}, {}]", fmt(lo), fmt(hi)),
                    "both ends must be finite numbers",
                ));
            }
            if lo >= hi {
                return Err(ConfigError::invalid(
                    here,
                    format!("[{}, {}]", fmt(lo), fmt(hi)),
                    "must be [lo, hi] with lo < hi (an empty or reversed range has nothing to search)",
                ));
            }
            if p.log && lo <= 0.0 {
                return Err(ConfigError::invalid(
                    here,
                    format!("[{}, {}]", fmt(lo), fmt(hi)),
                    "a log range must lie above 0 (lo > 0); use \"log\": false to search through 0",
                ));
            }
            let paths: Vec<String> = std::iter::once(p.path.clone())
                .chain(p.also.iter().cloned())
                .collect();
            for (j, path) in paths.iter().enumerate() {
                let where_ = if j == 0 {
                    format!("params.{i}.path")
                } else {
                    format!("params.{i}.also.{}", j - 1)
                };
                if let Some((_, first)) = seen.iter().find(|(q, _)| q == path) {
                    return Err(ConfigError::invalid(
                        where_,
                        path,
                        format!("is already set by {first}; a path may appear once"),
                    ));
                }
                seen.push((path.clone(), where_));
            }
            params.push(ParamPlan {
                paths,
                lo,
                hi,
                log: p.log,
            });
        }
        let keys = Metrics::keys();
        let mut objective = Vec::new();
        for (k, &w) in &spec.objective {
            if !keys.contains(k) {
                return Err(ConfigError::invalid(
                    "objective",
                    k,
                    format!("is not a metric key; the keys: {}", keys.join(", ")),
                ));
            }
            if !(0.0..=MAX_WEIGHT).contains(&w) {
                return Err(ConfigError::invalid(
                    format!("objective.{k}"),
                    fmt(w),
                    format!(
                        "a weight must be a finite number ≥ 0 and at most {}",
                        fmt(MAX_WEIGHT)
                    ),
                ));
            }
            objective.push((k.clone(), w));
        }
        if !objective.iter().any(|(_, w)| *w > 0.0) {
            return Err(ConfigError::invalid(
                "objective",
                serde_json::to_string(&spec.objective).unwrap_or_default(),
                "must give at least one metric key a weight above 0, e.g. {\"iae.z\": 1}",
            ));
        }
        let n = params.len();
        let lambda = match spec.population {
            None => cmaes::default_population(n) as u64,
            Some(l) if (2..=MAX_POPULATION).contains(&l) => l,
            Some(l) => {
                return Err(ConfigError::invalid(
                    "population",
                    l,
                    format!("must be a whole number from 2 to {MAX_POPULATION}"),
                ))
            }
        };
        let sigma = spec.sigma.unwrap_or(DEFAULT_SIGMA);
        if !(sigma > 0.0 && sigma <= 1.0) {
            return Err(ConfigError::invalid(
                "sigma",
                fmt(sigma),
                "must be greater than 0 and at most 1 (a share of every range)",
            ));
        }
        spec.population = Some(lambda);
        spec.sigma = Some(sigma);
        let worlds = spec.worlds.clone().unwrap_or(Worlds {
            random: Vec::new(),
            runs: 1,
            seed: 0,
        });
        if let Some(t) = &mut spec.test {
            let runs = t.runs.unwrap_or(if worlds.random.is_empty() {
                1
            } else {
                DEFAULT_TEST_RUNS
            });
            t.runs = Some(runs);
            let seed = t.seed.unwrap_or(worlds.seed.wrapping_add(1) % SEED_LIMIT);
            t.seed = Some(seed);
            if !worlds.random.is_empty() && seed == worlds.seed {
                return Err(ConfigError::invalid(
                    "test.seed",
                    seed,
                    "must differ from worlds.seed, or the held-out worlds are the training worlds",
                ));
            }
            for (i, s) in t.scenarios.iter().enumerate() {
                scenarios::scenario(s).map_err(|e| at(&format!("test.scenarios.{i}"), e))?;
            }
        }

        let mut tuner = Tuner {
            params,
            objective,
            worlds: 0,
            es: Cmaes::new(vec![0.5; n], sigma, lambda as usize, spec.seed),
            history: Vec::new(),
            best: None,
            pending: None,
            test_runs: 0,
            tests: None,
            max_runs,
            runs_done: 0,
            spec,
        };
        // The training worlds at the low and at the high ends of every range
        // (each plan checks its draws' ends too); the first gives the start.
        // Each path walked first, for `--set`'s messages (unknown field, the
        // fields known there).
        let base = tuner.base_config()?;
        for (i, p) in tuner.params.iter().enumerate() {
            for (j, path) in p.paths.iter().enumerate() {
                let where_ = if j == 0 {
                    format!("params.{i}.path")
                } else {
                    format!("params.{i}.also.{}", j - 1)
                };
                base.with_set(path, &Value::from(p.lo).to_string())
                    .map_err(|e| ConfigError::Parse {
                        path: where_,
                        message: e.to_string(),
                    })?;
            }
        }
        let lo = tuner
            .train_plan(&vec![0.0; n])
            .map_err(|e| tuner.locate(e, "low"))?;
        tuner
            .train_plan(&vec![1.0; n])
            .map_err(|e| tuner.locate(e, "high"))?;
        tuner.worlds = lo.len();
        let base = tuner.base_config()?.to_value();
        let start: Vec<f64> = tuner
            .params
            .iter()
            .zip(&tuner.spec.params)
            .map(|(p, given)| {
                p.unit(
                    given
                        .start
                        .or_else(|| base.pointer(&pointer(&p.paths[0])).and_then(Value::as_f64)),
                )
            })
            .collect();
        tuner.es = Cmaes::new(start, sigma, lambda as usize, tuner.spec.seed);
        // The tests' size, for the cap and the progress.
        if let Some(t) = &tuner.spec.test {
            let per = t.runs.unwrap_or(1);
            tuner.test_runs = per * (1 + t.scenarios.len() as u64);
        }
        let total = (tuner.spec.budget + 1)
            .checked_mul(tuner.worlds)
            .and_then(|r| r.checked_add(tuner.test_runs));
        match total {
            Some(t) if t <= max_runs => {}
            _ => {
                return Err(ConfigError::invalid(
                    "budget",
                    format!(
                        "({} evaluations + the best again) × {} worlds + {} test runs",
                        tuner.spec.budget, tuner.worlds, tuner.test_runs
                    ),
                    format!("at most {max_runs} runs a tune"),
                ))
            }
        }
        Ok(tuner)
    }

    /// Says which part of the spec a training plan's error comes from: a
    /// parameter's range (at its `end`), `set`, or the worlds' draws.
    fn locate(&self, e: ConfigError, end: &str) -> ConfigError {
        let path = e.path().to_string();
        let message = match &e {
            ConfigError::Parse { message, .. } => message.clone(),
            other => other.to_string(),
        };
        for (i, p) in self.params.iter().enumerate() {
            if p.paths.iter().any(|q| path == format!("set.{q}")) {
                return ConfigError::Parse {
                    path: format!("params.{i}.range"),
                    message: format!("at its {end} end: {message}"),
                };
            }
        }
        if path.starts_with("set.") {
            return e;
        }
        at("worlds", e)
    }

    /// The spec, defaults filled in.
    pub fn spec(&self) -> &TuneSpec {
        &self.spec
    }

    /// The parameter paths (first path of each), in order.
    pub fn param_paths(&self) -> Vec<String> {
        self.params.iter().map(|p| p.paths[0].clone()).collect()
    }

    /// Training worlds per evaluation.
    pub fn worlds(&self) -> u64 {
        self.worlds
    }

    /// λ.
    pub fn population(&self) -> u64 {
        self.es.population() as u64
    }

    /// How far it has come.
    pub fn progress(&self) -> Progress {
        Progress {
            runs_done: self.runs_done,
            runs_total: self.spec.budget * self.worlds + self.worlds + self.test_runs,
            evals_done: self.history.len() as u64,
            budget: self.spec.budget,
        }
    }

    /// `set` with the values on their paths (in the spec's parameter order).
    fn set_with(&self, values: &[f64]) -> Map<String, Value> {
        let mut set = self.spec.set.clone();
        for (p, v) in self.params.iter().zip(values) {
            for path in &p.paths {
                set.insert(path.clone(), Value::from(*v));
            }
        }
        set
    }

    /// The study of `values` on `scenario` with the training draws: the
    /// training worlds themselves, or `(runs, seed)` of other ones.
    fn study_of(&self, scenario: &str, values: &[f64], other: Option<(u64, u64)>) -> Study {
        let w = self.spec.worlds.clone().unwrap_or(Worlds {
            random: Vec::new(),
            runs: 1,
            seed: 0,
        });
        let (runs, seed) = other.unwrap_or((w.runs, w.seed));
        Study {
            scenario: scenario.into(),
            controllers: vec![self.spec.controller.clone()],
            set: self.set_with(values),
            sweep: Vec::new(),
            runs: if w.random.is_empty() { 1 } else { runs },
            random: w.random,
            seed,
        }
    }

    /// The training plan of the candidate at unit-cube point `u`.
    fn train_plan(&self, u: &[f64]) -> Result<Plan, ConfigError> {
        let values: Vec<f64> = self
            .params
            .iter()
            .zip(u)
            .map(|(p, &u)| p.value(u))
            .collect();
        self.study_of(&self.spec.scenario, &values, None)
            .plan(self.max_runs)
    }

    /// The scenario with the preset and `set`, and the values if given.
    fn config_with(&self, values: Option<&[f64]>) -> Result<SimConfig, ConfigError> {
        let set = match values {
            Some(v) => self.set_with(v),
            None => self.spec.set.clone(),
        };
        let study = Study {
            scenario: self.spec.scenario.clone(),
            controllers: vec![self.spec.controller.clone()],
            set,
            sweep: Vec::new(),
            random: Vec::new(),
            runs: 1,
            seed: 0,
        };
        study.plan(1)?.config(0)
    }

    fn base_config(&self) -> Result<SimConfig, ConfigError> {
        self.config_with(None)
    }

    /// The next batch to run, or `None` when the tune is finished. Asking
    /// again before [`Tuner::tell`] gives the same batch.
    pub fn ask(&mut self) -> Result<Option<Batch>, ConfigError> {
        let done = self.history.len() as u64;
        if self.pending.is_none() && done < self.spec.budget {
            let mut us = self.es.ask();
            us.truncate((self.spec.budget - done) as usize);
            self.pending = Some(Pending::Train {
                candidates: us,
                first: done,
            });
        } else if self.pending.is_none() && self.tests.is_none() {
            let values = self.best_values();
            let train = self
                .study_of(&self.spec.scenario, &values, None)
                .plan(self.max_runs)
                .map_err(|e| at("worlds", e))?;
            self.pending = Some(Pending::Test(Box::new(train), self.test_plans()?));
        }
        match &self.pending {
            None => Ok(None),
            Some(Pending::Train { candidates, first }) => {
                let mut jobs = Vec::new();
                let mut values = Vec::new();
                for (k, u) in candidates.iter().enumerate() {
                    let plan = self
                        .train_plan(u)
                        .map_err(|e| at(&format!("evaluation {}", first + k as u64), e))?;
                    for i in 0..plan.len() {
                        jobs.push(plan.config(i)?);
                    }
                    values.push(
                        self.params
                            .iter()
                            .zip(u)
                            .map(|(p, &u)| p.value(u))
                            .collect(),
                    );
                }
                Ok(Some(Batch {
                    kind: BatchKind::Train {
                        generation: self.es.generation(),
                        first_eval: *first,
                        candidates: values,
                    },
                    jobs,
                }))
            }
            Some(Pending::Test(train, plans)) => {
                let mut jobs = Vec::new();
                for plan in std::iter::once(&**train).chain(plans.iter().map(|(_, _, p)| p)) {
                    for i in 0..plan.len() {
                        jobs.push(plan.config(i)?);
                    }
                }
                Ok(Some(Batch {
                    kind: BatchKind::Test,
                    jobs,
                }))
            }
        }
    }

    /// The held-out test plans of the best values (empty without `test`).
    fn test_plans(&self) -> Result<Vec<(String, bool, Plan)>, ConfigError> {
        let Some(t) = &self.spec.test else {
            return Ok(Vec::new());
        };
        let values = self.best_values();
        let held = Some((t.runs.unwrap_or(1), t.seed.unwrap_or(1)));
        std::iter::once((self.spec.scenario.clone(), true))
            .chain(t.scenarios.iter().map(|s| (s.clone(), false)))
            .map(|(s, held_out)| {
                let plan = self.study_of(&s, &values, held).plan(self.max_runs);
                plan.map(|p| (s, held_out, p)).map_err(|e| at("test", e))
            })
            .collect()
    }

    /// The objective of one candidate's training outcomes: the mean over the
    /// worlds of Σ weight · metric (in key order), or +∞ (`None`) when any
    /// world diverged.
    fn score(&self, outcomes: &[Outcome]) -> (Option<f64>, u64) {
        let diverged = outcomes.iter().filter(|o| o.diverged.is_some()).count() as u64;
        if diverged > 0 {
            return (None, diverged);
        }
        let total: f64 = outcomes
            .iter()
            .map(|o| {
                self.objective
                    .iter()
                    .map(|(k, w)| w * o.metrics.get(k).unwrap_or(f64::NAN))
                    .sum::<f64>()
            })
            .sum();
        let f = total / outcomes.len() as f64;
        (f.is_finite().then_some(f), diverged)
    }

    /// Hands back the outcomes of the batch [`Tuner::ask`] gave, in its order.
    pub fn tell(&mut self, outcomes: Vec<Outcome>) -> Result<(), ConfigError> {
        let Some(pending) = self.pending.take() else {
            return Err(ConfigError::invalid(
                "tell",
                "outcomes",
                "no batch is waiting: ask first",
            ));
        };
        match pending {
            Pending::Train { candidates, first } => {
                let want = candidates.len() as u64 * self.worlds;
                if outcomes.len() as u64 != want {
                    let n = outcomes.len();
                    self.pending = Some(Pending::Train { candidates, first });
                    return Err(ConfigError::invalid(
                        "outcomes",
                        format!("{n} outcomes"),
                        format!("the batch has {want} runs"),
                    ));
                }
                let mut fs = Vec::new();
                for (k, (u, chunk)) in candidates
                    .iter()
                    .zip(outcomes.chunks(self.worlds as usize))
                    .enumerate()
                {
                    let (f, diverged) = self.score(chunk);
                    let eval = first + k as u64;
                    let better = match (f, self.best.and_then(|b| self.history[b].objective)) {
                        (Some(f), Some(b)) => f < b,
                        (Some(_), None) => true,
                        (None, _) => self.best.is_none(),
                    };
                    let idx = self.history.len();
                    self.history.push(Evaluation {
                        eval,
                        generation: self.es.generation(),
                        values: self
                            .params
                            .iter()
                            .zip(u)
                            .map(|(p, &u)| p.value(u))
                            .collect(),
                        objective: f,
                        best: None,
                        diverged,
                    });
                    if better {
                        self.best = Some(idx);
                    }
                    self.history[idx].best = self.best.and_then(|b| self.history[b].objective);
                    fs.push(f.unwrap_or(f64::INFINITY));
                }
                self.runs_done += want;
                // A last generation cut short by the budget updates nothing.
                if fs.len() == self.es.population() {
                    self.es.tell(&fs);
                }
                Ok(())
            }
            Pending::Test(train, plans) => {
                let want: u64 = train.len() + plans.iter().map(|(_, _, p)| p.len()).sum::<u64>();
                if outcomes.len() as u64 != want {
                    let n = outcomes.len();
                    self.pending = Some(Pending::Test(train, plans));
                    return Err(ConfigError::invalid(
                        "outcomes",
                        format!("{n} outcomes"),
                        format!("the test batch has {want} runs"),
                    ));
                }
                let mut rest = outcomes.into_iter();
                let mut take = |plan: &Plan| {
                    let rows = (0..plan.len())
                        .zip(rest.by_ref())
                        .map(|(i, o)| plan.row(i, o.metrics, o.diverged))
                        .collect::<Result<Vec<_>, _>>()?;
                    plan.output(rows, None)
                };
                let train_out = take(&train)?;
                let mut results = Vec::new();
                for (scenario, held_out, plan) in plans {
                    let output = take(&plan)?;
                    results.push(TestResult {
                        scenario,
                        held_out,
                        output,
                    });
                }
                self.runs_done += want;
                self.tests = Some((train_out, results));
                Ok(())
            }
        }
    }

    /// The best values so far (the start, before any evaluation).
    fn best_values(&self) -> Vec<f64> {
        match self.best {
            Some(b) => self.history[b].values.clone(),
            None => self
                .params
                .iter()
                .zip(self.es.mean())
                .map(|(p, &u)| p.value(cmaes::reflect(u)))
                .collect(),
        }
    }

    /// The best evaluation so far (`None` before any).
    pub fn best(&self) -> Option<Best> {
        let e = &self.history[self.best?];
        let values = self
            .params
            .iter()
            .zip(&e.values)
            .flat_map(|(p, v)| p.paths.iter().map(move |path| (path.clone(), *v)))
            .collect();
        Some(Best {
            eval: e.eval,
            values,
            objective: e.objective,
        })
    }

    /// Every evaluation so far.
    pub fn history(&self) -> &[Evaluation] {
        &self.history
    }

    /// The result, once [`Tuner::ask`] has given `None`.
    pub fn output(&self) -> Result<TuneOutput, ConfigError> {
        let (Some(best), Some((train, test))) = (self.best(), &self.tests) else {
            return Err(ConfigError::invalid(
                "tune",
                format!("{} of {} evaluations", self.history.len(), self.spec.budget),
                "is not finished: ask and tell until ask gives nothing",
            ));
        };
        Ok(TuneOutput {
            spec: self.spec.clone(),
            params: self.param_paths(),
            population: self.population(),
            worlds: self.worlds,
            config: self.config_with(Some(&self.best_values()))?,
            best,
            history: self.history.clone(),
            train: train.clone(),
            test: test.clone(),
            version: crate::VERSION.into(),
        })
    }
}

/// Runs a tune to the end, each batch through `run` (which gives one outcome
/// per config, in order; a thread pool may run them in any order), calling
/// `progress` after each batch.
pub fn run(
    spec: TuneSpec,
    max_runs: u64,
    run: impl FnMut(&[SimConfig]) -> Result<Vec<Outcome>, ConfigError>,
    progress: impl FnMut(Progress),
) -> Result<TuneOutput, ConfigError> {
    Tuner::new(spec, max_runs)?.run_to_end(run, progress)
}

impl Tuner {
    /// Runs this tune to the end, as [`run`] does.
    pub fn run_to_end(
        mut self,
        mut run: impl FnMut(&[SimConfig]) -> Result<Vec<Outcome>, ConfigError>,
        mut progress: impl FnMut(Progress),
    ) -> Result<TuneOutput, ConfigError> {
        while let Some(batch) = self.ask()? {
            self.tell(run(&batch.jobs)?)?;
            progress(self.progress());
        }
        self.output()
    }
}

/// Runs one config for a tune: metrics only, as a study runs it.
pub fn run_one(cfg: &SimConfig) -> Result<Outcome, ConfigError> {
    crate::sim::simulate_metrics(cfg).map(Outcome::from)
}

/// A number for people: 4 significant digits, `—` for none (+∞).
fn num(v: Option<f64>) -> String {
    match v {
        Some(v) if v != 0.0 && !(1e-3..1e5).contains(&v.abs()) => format!("{v:.3e}"),
        Some(v) => {
            let digits = (3 - v.abs().log10().floor().clamp(-3.0, 3.0) as i32).max(0) as usize;
            format!("{v:.digits$}")
        }
        None => "—".into(),
    }
}

/// The text report of `rotorlab tune --format text`: the best values, the
/// convergence, the training worlds and each test's mean and p95 of the
/// objective's metrics.
pub fn text(out: &TuneOutput) -> String {
    use std::fmt::Write;
    let s = &out.spec;
    let mut t = String::new();
    let evals = out.history.len();
    let _ = writeln!(
        t,
        "tune: {} on {}, {} parameters, {evals} evaluations (λ = {}), {} training worlds each, seed {}",
        s.controller,
        s.scenario,
        out.params.len(),
        out.population,
        out.worlds,
        s.seed
    );
    let objective: Vec<String> = s
        .objective
        .iter()
        .map(|(k, w)| format!("{w} × {k}"))
        .collect();
    let _ = writeln!(
        t,
        "objective: mean over the worlds of {}",
        objective.join(" + ")
    );
    let _ = writeln!(
        t,
        "\nbest: evaluation {}, objective {}",
        out.best.eval,
        num(out.best.objective)
    );
    for (path, v) in &out.best.values {
        let _ = writeln!(t, "  {path} = {v}");
    }
    let marks: Vec<usize> = [1, 10, 30, 100, 300, 1000, 3000, 10_000]
        .into_iter()
        .filter(|&k| k < evals)
        .chain([evals])
        .collect();
    let conv: Vec<String> = marks
        .iter()
        .map(|&k| format!("{k}: {}", num(out.history[k - 1].best)))
        .collect();
    let _ = writeln!(t, "best after n evaluations: {}", conv.join(", "));
    let diverged = out.history.iter().filter(|e| e.objective.is_none()).count();
    if diverged > 0 {
        let _ = writeln!(
            t,
            "{diverged} of {evals} evaluations diverged on a training world (objective +∞)"
        );
    }
    let keys: Vec<&String> = s.objective.keys().collect();
    let mut block = |name: &str, o: &StudyOutput| {
        let rows: Vec<&crate::study::Row> =
            o.rows.iter().filter(|r| r.diverged.is_none()).collect();
        let _ = write!(
            t,
            "\n{name}: {} runs, {} diverged",
            o.rows.len(),
            o.rows.len() - rows.len()
        );
        for k in &keys {
            let v: Vec<f64> = rows.iter().filter_map(|r| r.metrics.get(k)).collect();
            if v.is_empty() {
                continue;
            }
            let st = crate::study::stats(&v);
            let (mean, p95) = (st.mean, st.p95);
            let _ = write!(
                t,
                "\n  {k}: mean {}, p95 {}",
                num(Some(mean)),
                num(Some(p95))
            );
        }
        t.push('\n');
    };
    block(&format!("training worlds ({})", s.scenario), &out.train);
    for r in &out.test {
        let name = if r.held_out {
            format!("held-out worlds ({})", r.scenario)
        } else {
            format!("scenario {}", r.scenario)
        };
        block(&name, &r.output);
    }
    t
}
