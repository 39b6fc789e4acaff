//! The JavaScript face of rotorlab: the only module that knows about
//! wasm-bindgen. Whole config objects come in (the same JSON shape the CLI
//! reads; omitted fields take defaults); metrics come out as plain objects and
//! trace columns as `Float64Array`s, one copy per column, never one call per
//! sample. Every error is a JS `Error` with the same text the CLI prints.

use crate::axes::Axis;
use crate::reproduce::PAPER_NOTES;
use crate::scenarios::{self, CONTROLLERS, SCENARIOS};
use crate::sim::theory::{GridAxis, WeightSnapshots};
use crate::sim::trace::ColumnInfo;
use crate::sim::{self, RunResult, SimConfig};
use crate::study::{Plan, Row, Study, CLI_MAX_RUNS, MAX_AXES, PAGE_MAX_RUNS};
use crate::ConfigError;
use serde::Serialize;
use wasm_bindgen::prelude::*;
use wasm_bindgen::JsCast;

#[wasm_bindgen(typescript_custom_section)]
const TS_TYPES: &'static str = r#"
/** Any subset of a config; omitted fields take the defaults of the base (scenario B, proposed). */
export type DeepPartial<T> = T extends (infer U)[] ? U[] : T extends object ? { [K in keyof T]?: DeepPartial<T[K]> } : T;
/** A value on a study's sweep axis. */
export type StudyValue = number | string | boolean;
/** The run's stop, when it diverged. */
export interface DivergenceInfo { t: number; step: number; reason: string }
/** A batch of a tune: a generation's candidates on every training world, or the tests. */
export type TuneBatch =
  | { kind: 'train'; generation: number; first_eval: number; candidates: number[][]; jobs: SimConfig[] }
  | { kind: 'test'; jobs: SimConfig[] };
/** A batch of the fair comparison: the paper-gain studies, then each controller's tune. */
export type FairBatch =
  | { stage: 'paper_gains'; scenario: string; jobs: SimConfig[] }
  | ({ stage: 'tune'; controller: string } & TuneBatch);
"#;

#[wasm_bindgen(start)]
fn start() {
    console_error_panic_hook::set_once();
}

fn js_err(e: ConfigError) -> JsError {
    JsError::new(&e.to_string())
}

fn to_js<T: Serialize + ?Sized>(v: &T) -> Result<JsValue, JsError> {
    v.serialize(&serde_wasm_bindgen::Serializer::json_compatible())
        .map_err(|e| JsError::new(&format!("internal: cannot convert the result to JS: {e}")))
}

/// Deepest nesting a config object may have (the real config has 5 levels).
const MAX_DEPTH: usize = 32;

/// Nesting depth of JSON text (brackets outside strings).
fn json_depth(text: &str) -> usize {
    let (mut depth, mut max, mut in_str, mut esc) = (0usize, 0usize, false, false);
    for b in text.bytes() {
        match (in_str, esc, b) {
            (true, true, _) => esc = false,
            (true, false, b'\\') => esc = true,
            (true, false, b'"') => in_str = false,
            (true, false, _) => {}
            (false, _, b'"') => in_str = true,
            (false, _, b'{' | b'[') => {
                depth += 1;
                max = max.max(depth);
            }
            (false, _, b'}' | b']') => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    max
}

/// Reads a JS config object over `base` (not yet validated: `simulate`
/// validates once, `effectiveConfig` explicitly).
///
/// The object is first normalised as `JSON.parse(JSON.stringify(config))`: a
/// circular object or a BigInt is a clean error, a nesting deeper than
/// [`MAX_DEPTH`] is refused before anything recurses over it (a Wasm stack
/// overflow would kill the module), `undefined` fields count as omitted, and
/// NaN and ±Infinity become `null`, which is rejected with the field's name.
/// The numbers stay JS numbers throughout, so they keep their exact bits.
fn read_config(base: &SimConfig, config: JsValue) -> Result<SimConfig, JsError> {
    if config.is_undefined() || config.is_null() {
        return Ok(base.clone());
    }
    let overlay = read_json(config, "a config object")?;
    SimConfig::from_value_over(base, overlay).map_err(js_err)
}

/// A JS value as plain JSON, normalised as `JSON.parse(JSON.stringify(v))`
/// (see [`read_config`]); `what` names it in errors.
fn read_json(config: JsValue, what: &str) -> Result<serde_json::Value, JsError> {
    let not_config = |why: String| JsError::new(&format!("(root): not {what}: {why}"));
    let js_msg = |e: JsValue| {
        e.dyn_ref::<js_sys::Error>()
            .map(|e| String::from(e.message()))
            .unwrap_or_default()
    };
    let text = js_sys::JSON::stringify(&config).map_err(|e| not_config(js_msg(e)))?;
    let text = text
        .as_string()
        .ok_or_else(|| not_config("it has no JSON form".into()))?;
    if json_depth(&text) > MAX_DEPTH {
        return Err(not_config(format!(
            "nested more than {MAX_DEPTH} levels deep"
        )));
    }
    // The text parsed here, not by JSON.parse and a walk over the JS object:
    // that walk crosses into JS for every key and value (measured: about half
    // of the 0.3 ms that a simulate call spends outside its run).
    serde_json::from_str(&text).map_err(|e| not_config(e.to_string()))
}

/// One finished simulation: metrics, divergence and the trace columns.
#[wasm_bindgen]
pub struct Run {
    inner: RunResult,
    /// The config it ran (for the stability report).
    cfg: SimConfig,
}

/// An axis by its id (`x`, `y`, `z`, `phi`, `theta`, `psi`).
fn axis(id: &str) -> Result<Axis, JsError> {
    Axis::ALL.into_iter().find(|a| a.id() == id).ok_or_else(|| {
        JsError::new(&format!(
            "unknown axis '{id}'; known: x, y, z, phi, theta, psi"
        ))
    })
}

/// The weight snapshots, or the error that says how to get them.
fn snapshots(run: &RunResult) -> Result<&WeightSnapshots, JsError> {
    run.weights.as_ref().ok_or_else(|| {
        JsError::new("theory.weights_every = 0: no weight snapshots were kept (set it to n > 0 to keep θ̂ every n steps)")
    })
}

#[wasm_bindgen]
impl Run {
    /// IAE per DoF: `{ x, y, z, phi, theta, psi }`.
    #[wasm_bindgen(
        getter,
        unchecked_return_type = "Record<'x'|'y'|'z'|'phi'|'theta'|'psi', number>"
    )]
    pub fn iae(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.metrics.iae)
    }

    /// Every metric: iae, ise, itae, rms, peak_cmd, peak_applied, time_saturated, rbf_error_rms, steps.
    #[wasm_bindgen(getter, unchecked_return_type = "Metrics")]
    pub fn metrics(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.metrics)
    }

    /// `null`, or `{ t, step, reason }` when the run stopped early.
    #[wasm_bindgen(getter, unchecked_return_type = "DivergenceInfo | null")]
    pub fn diverged(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.diverged)
    }

    /// State after the last simulated step.
    #[wasm_bindgen(getter, js_name = finalState, unchecked_return_type = "State")]
    pub fn final_state(&self) -> Result<JsValue, JsError> {
        to_js(&self.inner.final_state)
    }

    /// Trace column names, in order.
    #[wasm_bindgen(getter, js_name = columnNames)]
    pub fn column_names(&self) -> Vec<String> {
        self.inner.trace.names().to_vec()
    }

    /// Number of trace rows.
    #[wasm_bindgen(getter)]
    pub fn rows(&self) -> usize {
        self.inner.trace.len()
    }

    /// One trace column as a new `Float64Array` (one copy out of Wasm memory).
    pub fn column(&self, name: &str) -> Result<js_sys::Float64Array, JsError> {
        self.inner
            .trace
            .column(name)
            .map(js_sys::Float64Array::from)
            .ok_or_else(|| {
                JsError::new(&format!(
                    "unknown trace column '{name}'; known: {}",
                    self.inner.trace.names().join(", ")
                ))
            })
    }

    /// Every column: `{ name: Float64Array }`.
    #[wasm_bindgen(unchecked_return_type = "Record<string, Float64Array>")]
    pub fn columns(&self) -> Result<js_sys::Object, JsError> {
        let out = js_sys::Object::new();
        for (n, c) in self
            .inner
            .trace
            .names()
            .iter()
            .zip(self.inner.trace.columns())
        {
            js_sys::Reflect::set(&out, &JsValue::from_str(n), &js_sys::Float64Array::from(c))
                .map_err(|_| JsError::new("internal: cannot build the columns object"))?;
        }
        Ok(out)
    }

    /// The run digest (the bits of time, state, references, inputs and the
    /// final state); equal to the CLI's `digest` for the same config.
    pub fn digest(&self) -> String {
        self.inner.digest()
    }

    /// The digest in the format before per-column digests (the CLI's
    /// `legacy_digest`): what links made before then carry.
    #[wasm_bindgen(js_name = legacyDigest)]
    pub fn legacy_digest(&self) -> String {
        self.inner.legacy_digest()
    }

    /// Each trace column's digest (its samples' bits): `{ name: digest }`,
    /// the CLI's `column_digests`.
    #[wasm_bindgen(js_name = columnDigests, unchecked_return_type = "Record<string, string>")]
    pub fn column_digests(&self) -> Result<js_sys::Object, JsError> {
        let out = js_sys::Object::new();
        for (n, d) in self.inner.column_digests() {
            js_sys::Reflect::set(&out, &JsValue::from_str(&n), &JsValue::from_str(&d))
                .map_err(|_| JsError::new("internal: cannot build the digests object"))?;
        }
        Ok(out)
    }

    /// The trace as CSV (shortest round-trip numbers).
    #[wasm_bindgen(js_name = toCsv)]
    pub fn to_csv(&self) -> String {
        self.inner.trace.to_csv()
    }

    /// The Eq. 42 report (`rotorlab run --theory --format json`'s `stability`,
    /// bit for bit): per loop the r each condition allows, r*, the binding
    /// condition, M, ε, the time constant 1/(2r*), the estimated Q and bound on
    /// |z1|. Throws unless the run was of the proposed controller with
    /// `theory.record: true`.
    #[wasm_bindgen(unchecked_return_type = "Stability")]
    pub fn stability(&self) -> Result<JsValue, JsError> {
        to_js(&sim::stability(&self.cfg, &self.inner).map_err(js_err)?)
    }

    /// Times of the weight snapshots, s (`theory.weights_every` > 0; throws otherwise).
    #[wasm_bindgen(js_name = weightTimes)]
    pub fn weight_times(&self) -> Result<js_sys::Float64Array, JsError> {
        Ok(js_sys::Float64Array::from(
            snapshots(&self.inner)?.t.as_slice(),
        ))
    }

    /// The RBF grid the snapshots are on: `{ every, neurons, centres: [[e1, e2], …], width }`.
    #[wasm_bindgen(js_name = rbfGrid, unchecked_return_type = "{ every: number; neurons: number; centres: [number, number][]; width: number }")]
    pub fn rbf_grid(&self) -> Result<JsValue, JsError> {
        #[derive(Serialize)]
        struct Grid<'a> {
            every: u32,
            neurons: usize,
            centres: &'a [[f64; 2]],
            width: f64,
        }
        let w = snapshots(&self.inner)?;
        to_js(&Grid {
            every: w.every,
            neurons: w.neurons,
            centres: &w.centres,
            width: w.width,
        })
    }

    /// Every snapshot of one loop's weights, snapshot-major: element
    /// `s·neurons + j` is θ̂_j at `weightTimes()[s]`.
    pub fn weights(&self, axis_id: &str) -> Result<js_sys::Float64Array, JsError> {
        let w = snapshots(&self.inner)?;
        Ok(js_sys::Float64Array::from(
            w.weights[axis(axis_id)?].as_slice(),
        ))
    }

    /// Index of the snapshot in force at time `t` (the last taken at or before it).
    #[wasm_bindgen(js_name = snapshotAt)]
    pub fn snapshot_at(&self, t: f64) -> Result<usize, JsError> {
        Ok(snapshots(&self.inner)?.index_at(t))
    }

    /// Δ̂(e) = θ̂ᵀξ(e) of loop `axis_id` at snapshot `snapshot` over an
    /// `n1 × n2` grid of the (e1, e2) plane from (e1_lo, e2_lo) to (e1_hi,
    /// e2_hi), row-major with e1 the fast index: element `i2·n1 + i1`.
    #[allow(clippy::too_many_arguments)]
    #[wasm_bindgen(js_name = rbfMap)]
    pub fn rbf_map(
        &self,
        axis_id: &str,
        snapshot: usize,
        e1_lo: f64,
        e1_hi: f64,
        n1: usize,
        e2_lo: f64,
        e2_hi: f64,
        n2: usize,
    ) -> Result<js_sys::Float64Array, JsError> {
        let w = snapshots(&self.inner)?;
        let map = w
            .map(
                axis(axis_id)?,
                snapshot,
                GridAxis {
                    lo: e1_lo,
                    hi: e1_hi,
                    n: n1,
                },
                GridAxis {
                    lo: e2_lo,
                    hi: e2_hi,
                    n: n2,
                },
            )
            .map_err(js_err)?;
        Ok(js_sys::Float64Array::from(map.as_slice()))
    }
}

/// Runs one simulation. `config` is any part of a config (see `defaultConfig`);
/// omitted fields take the defaults (scenario B, proposed controller). Throws
/// an `Error` naming the field, the value and what is allowed.
#[wasm_bindgen]
pub fn simulate(
    #[wasm_bindgen(unchecked_param_type = "DeepPartial<SimConfig>")] config: JsValue,
) -> Result<Run, JsError> {
    let cfg = read_config(&SimConfig::default(), config)?;
    // A run that diverged is a result, not an error: `run.diverged` says when and why.
    let inner = sim::simulate(&cfg).map_err(js_err)?;
    Ok(Run { inner, cfg })
}

/// The full config of a catalogued run, every default filled in.
#[wasm_bindgen(js_name = defaultConfig, unchecked_return_type = "SimConfig")]
pub fn default_config(scenario: &str, controller: &str) -> Result<JsValue, JsError> {
    to_js(&scenarios::config(scenario, controller).map_err(js_err)?)
}

/// `config` merged over `base` (a full or partial config; omitted: the default)
/// and validated: what `simulate` would run. Throws like `simulate`.
#[wasm_bindgen(js_name = effectiveConfig, unchecked_return_type = "SimConfig")]
pub fn effective_config(
    #[wasm_bindgen(unchecked_param_type = "DeepPartial<SimConfig>")] config: JsValue,
    #[wasm_bindgen(unchecked_param_type = "SimConfig | undefined")] base: JsValue,
) -> Result<JsValue, JsError> {
    let base = if base.is_undefined() || base.is_null() {
        SimConfig::default()
    } else {
        read_config(&SimConfig::default(), base)?
    };
    let cfg = read_config(&base, config)?;
    sim::validate(&cfg).map_err(js_err)?;
    to_js(&cfg)
}

#[derive(Serialize)]
struct ScenarioList {
    scenarios: &'static [scenarios::Scenario],
    controllers: &'static [scenarios::ControllerPreset],
}

/// The scenarios and the controller presets: `{ scenarios, controllers }`.
#[wasm_bindgen(
    unchecked_return_type = "{ scenarios: Scenario[]; controllers: ControllerPreset[] }"
)]
pub fn scenarios() -> Result<JsValue, JsError> {
    to_js(&ScenarioList {
        scenarios: &SCENARIOS,
        controllers: &CONTROLLERS,
    })
}

/// Everything a front end needs without re-spelling the core: scenarios,
/// controller presets (with their kind), each kind's tunable gains, axes,
/// inputs, trace columns and the config caps.
#[wasm_bindgen(unchecked_return_type = "Catalogue")]
pub fn catalogue() -> Result<JsValue, JsError> {
    to_js(&scenarios::catalogue())
}

/// The trace columns in order: `[{ name, unit, meaning }]`.
#[wasm_bindgen(unchecked_return_type = "ColumnInfo[]")]
pub fn columns() -> Result<JsValue, JsError> {
    to_js::<[ColumnInfo]>(&crate::sim::trace::columns())
}

/// `config` (full or partial, over the default) with the controller preset
/// `controller` applied: the config that preset runs. Not validated.
#[wasm_bindgen(js_name = controllerConfig, unchecked_return_type = "SimConfig")]
pub fn controller_config(
    #[wasm_bindgen(unchecked_param_type = "DeepPartial<SimConfig>")] config: JsValue,
    controller: &str,
) -> Result<JsValue, JsError> {
    let mut cfg = read_config(&SimConfig::default(), config)?;
    scenarios::controller(controller)
        .map_err(js_err)?
        .apply(&mut cfg);
    to_js(&cfg)
}

/// Tables 3 and 4 and the saturation experiment, as `rotorlab reproduce --json`.
#[wasm_bindgen(unchecked_return_type = "Reproduction")]
pub fn reproduce() -> Result<JsValue, JsError> {
    to_js(&crate::reproduce::reproduce().map_err(js_err)?)
}

/// The paper's Table 3 (scenario "A") or Table 4 ("B") with the independent
/// implementation's values, without simulating; `null` for other scenarios.
/// `{ name, scenario, controllers: [5 ids], paper: [[dof, [5 numbers|null]]], independent: [[dof, [5 numbers]]] }`.
#[wasm_bindgen(js_name = referenceTable, unchecked_return_type = "ReferenceTable | null")]
pub fn reference_table(scenario: &str) -> Result<JsValue, JsError> {
    to_js(&crate::reproduce::reference_table(scenario))
}

/// Scenario G (saturation that lasts, beyond the paper) with each
/// anti-saturation scheme: Eq. 27, none, the compensating signal; as
/// `reproduce().anti_windup`, without the IAE tables.
#[wasm_bindgen(js_name = antiWindupComparison, unchecked_return_type = "AntiWindupRow[]")]
pub fn anti_windup_comparison() -> Result<JsValue, JsError> {
    to_js(&crate::reproduce::anti_windup_comparison().map_err(js_err)?)
}

/// Where the paper is wrong or silent: `[{ text, option }]`.
#[wasm_bindgen(js_name = paperNotes, unchecked_return_type = "PaperNote[]")]
pub fn paper_notes() -> Result<JsValue, JsError> {
    to_js(&PAPER_NOTES)
}

/// A run index given as a JS number: a whole number from 0 to `max`.
fn run_number(name: &str, v: f64, max: u64) -> Result<u64, JsError> {
    if v.is_finite() && v.fract() == 0.0 && v >= 0.0 && v <= max as f64 {
        Ok(v as u64)
    } else {
        Err(JsError::new(&format!(
            "{name} = {v}: must be a whole number from 0 to {max}"
        )))
    }
}

fn read_rows(rows: JsValue) -> Result<Vec<Row>, JsError> {
    let v = read_json(rows, "an array of study rows")?;
    read_value_as(&v, "rows")
}

/// A checked, expanded study (`new StudyPlan(spec)`): what it expands to,
/// each run's config and rows, each cell's values and label, the summary and
/// the CLI's output. Planned once: a worker keeps one for the chunks of a
/// study. `free()` it when done (or let the garbage collector).
#[wasm_bindgen]
pub struct StudyPlan {
    plan: Plan,
}

#[wasm_bindgen]
impl StudyPlan {
    /// Checks a study spec (every path and value, the page's cap of 5 000
    /// runs) and plans it. Throws an `Error` naming the field, the value and
    /// what is allowed, with the CLI's text.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "Study")] spec: JsValue,
    ) -> Result<StudyPlan, JsError> {
        if spec.is_undefined() || spec.is_null() {
            return Err(JsError::new(
                "(root): expected a study object {scenario, controllers, …}",
            ));
        }
        let study = Study::from_value(read_json(spec, "a study object")?).map_err(js_err)?;
        Ok(StudyPlan {
            plan: study.plan(PAGE_MAX_RUNS).map_err(js_err)?,
        })
    }

    /// Number of runs (cells × draws × controllers).
    #[wasm_bindgen(getter)]
    pub fn runs(&self) -> f64 {
        self.plan.len() as f64
    }

    /// What the study expands to: `{ runs, cells, draws, shape, axes,
    /// random, controllers, max_runs }`.
    #[wasm_bindgen(unchecked_return_type = "StudyInfo")]
    pub fn info(&self) -> Result<JsValue, JsError> {
        to_js(&self.plan.info(PAGE_MAX_RUNS))
    }

    fn cell_number(&self, cell: f64) -> Result<u64, JsError> {
        run_number("cell", cell, self.plan.cells().saturating_sub(1))
    }

    /// Cell `cell`: `{ cell, coords (its position on each axis), values, label }`.
    #[wasm_bindgen(unchecked_return_type = "CellInfo")]
    pub fn cell(&self, cell: f64) -> Result<JsValue, JsError> {
        let c = self.cell_number(cell)?;
        to_js(&self.plan.cell(c))
    }

    /// The cell at `coords` (one position per sweep axis, row first).
    #[wasm_bindgen(js_name = cellAt)]
    pub fn cell_at(
        &self,
        #[wasm_bindgen(unchecked_param_type = "number[]")] coords: JsValue,
    ) -> Result<f64, JsError> {
        let shape: Vec<usize> = self.plan.axes().iter().map(|a| a.values.len()).collect();
        let bad = || {
            JsError::new(&format!(
                "coords: must be a list of one position per sweep axis (lengths {shape:?}), each a whole number below its axis's length"
            ))
        };
        let v: Vec<f64> = serde_wasm_bindgen::from_value(coords).map_err(|_| bad())?;
        let k = v
            .iter()
            .map(|&x| (x.is_finite() && x.fract() == 0.0 && x >= 0.0).then_some(x as usize))
            .collect::<Option<Vec<usize>>>()
            .ok_or_else(bad)?;
        self.plan.cell_at(&k).map(|c| c as f64).ok_or_else(bad)
    }

    /// The run indices of cell `cell` for the controller at `position` in
    /// the study's list, one per draw, in draw order.
    #[wasm_bindgen(js_name = runsOf)]
    pub fn runs_of(&self, cell: f64, position: f64) -> Result<Vec<f64>, JsError> {
        let c = self.cell_number(cell)?;
        let n = self.plan.controllers().len() as u64;
        let j = run_number("position", position, n.saturating_sub(1))? as usize;
        Ok(self
            .plan
            .runs_of(c, j)
            .unwrap_or_default()
            .into_iter()
            .map(|i| i as f64)
            .collect())
    }

    /// The run index of (cell, draw, controller position).
    #[wasm_bindgen(js_name = indexOf)]
    pub fn index_of(&self, cell: f64, draw: f64, position: f64) -> Result<f64, JsError> {
        let c = self.cell_number(cell)?;
        let k = run_number("draw", draw, self.plan.study().runs.saturating_sub(1))?;
        let n = self.plan.controllers().len() as u64;
        let j = run_number("position", position, n.saturating_sub(1))? as usize;
        Ok(self.plan.index_of(c, k, j) as f64)
    }

    /// Which run `index` is: `{ index, cell, draw, controller, position,
    /// cell_label, drawn, label }`, without running it.
    #[wasm_bindgen(unchecked_return_type = "RunInfo")]
    pub fn describe(&self, index: f64) -> Result<JsValue, JsError> {
        let i = run_number("index", index, self.plan.len().saturating_sub(1))?;
        to_js(&self.plan.describe(i))
    }

    /// Runs the indices `from` (included) to `to` (excluded), metrics only:
    /// `[{ index, cell, draw, controller, drawn, metrics, diverged }]`, the
    /// same rows, to the bit, as `rotorlab study` gives for those indices.
    #[wasm_bindgen(js_name = runIndices, unchecked_return_type = "Row[]")]
    pub fn run_indices(&self, from: f64, to: f64) -> Result<JsValue, JsError> {
        let from = run_number("from", from, self.plan.len())?;
        let to = run_number("to", to, self.plan.len())?;
        to_js(&self.plan.run_range(from, to).map_err(js_err)?)
    }

    /// The full config of run `index` (what `simulate` runs for it, with its
    /// trace): a clicked cell loads into the main figures with this.
    #[wasm_bindgen(unchecked_return_type = "SimConfig")]
    pub fn config(&self, index: f64) -> Result<JsValue, JsError> {
        let index = run_number("index", index, self.plan.len().saturating_sub(1))?;
        to_js(&self.plan.config(index).map_err(js_err)?)
    }

    /// Summary per cell and controller of `rows` (any of the study's rows,
    /// in any order; cells with no row are left out): statistics of each
    /// IAE, peak commanded U1 and time saturated U1, diverged count and
    /// paired win rates.
    #[wasm_bindgen(unchecked_return_type = "CellSummary[]")]
    pub fn summarise(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Row[]")] rows: JsValue,
    ) -> Result<JsValue, JsError> {
        to_js(&self.plan.summarise(&read_rows(rows)?).map_err(js_err)?)
    }

    /// The whole study's output document from every row (any order): the
    /// same JSON as `rotorlab study SPEC.json` prints, summary included.
    #[wasm_bindgen(unchecked_return_type = "StudyOutput")]
    pub fn output(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Row[]")] rows: JsValue,
    ) -> Result<JsValue, JsError> {
        to_js(&self.plan.output(read_rows(rows)?, None).map_err(js_err)?)
    }

    /// The rows as CSV, as `rotorlab study --format csv` writes them (rows
    /// in index order).
    #[wasm_bindgen(js_name = rowsCsv)]
    pub fn rows_csv(
        &self,
        #[wasm_bindgen(unchecked_param_type = "Row[]")] rows: JsValue,
    ) -> Result<String, JsError> {
        let rows = self.plan.order_rows(read_rows(rows)?).map_err(js_err)?;
        Ok(crate::study::rows_csv(
            &self.plan.axes(),
            &self.plan.study().random,
            &rows,
        ))
    }
}

#[derive(Serialize)]
struct StudyLimits {
    max_runs: u64,
    max_runs_cli: u64,
    max_axes: usize,
    max_draws_per_cell: u64,
}

/// The study caps: `{ max_runs (the page's, 5 000), max_runs_cli, max_axes, max_draws_per_cell }`.
#[wasm_bindgen(
    js_name = studyLimits,
    unchecked_return_type = "{ max_runs: number; max_runs_cli: number; max_axes: number; max_draws_per_cell: number }"
)]
pub fn study_limits() -> Result<JsValue, JsError> {
    to_js(&StudyLimits {
        max_runs: PAGE_MAX_RUNS,
        max_runs_cli: CLI_MAX_RUNS,
        max_axes: MAX_AXES,
        max_draws_per_cell: crate::study::MAX_DRAWS_PER_CELL,
    })
}

/// The crate version.
#[wasm_bindgen]
pub fn version() -> String {
    crate::VERSION.to_string()
}

/// A JS value as `T`, errors naming the field by its dotted path under `root`.
fn read_as<T: serde::de::DeserializeOwned>(
    v: JsValue,
    what: &str,
    root: &str,
) -> Result<T, JsError> {
    read_value_as(&read_json(v, what)?, root)
}

/// `v` as `T`, errors naming the field by its dotted path under `root`.
fn read_value_as<T: serde::de::DeserializeOwned>(
    v: &serde_json::Value,
    root: &str,
) -> Result<T, JsError> {
    crate::error::deserialize_at(v).map_err(|(path, message)| {
        let at = match (root, path.as_str()) {
            ("", "") => "(root)".to_string(),
            ("", p) => p.to_string(),
            (r, "") => r.to_string(),
            (r, p) => format!("{r}.{p}"),
        };
        JsError::new(&format!("{at}: {message}"))
    })
}

/// `v` as a JS value, or `null`.
fn or_null<T: Serialize>(v: Option<T>) -> Result<JsValue, JsError> {
    v.map_or(Ok(JsValue::NULL), |v| to_js(&v))
}

/// The outcomes handed to a `tell`.
fn read_outcomes(v: JsValue) -> Result<Vec<crate::tune::Outcome>, JsError> {
    read_as(v, "an array of outcomes", "outcomes")
}

/// A tune in progress (`new Tuner(spec)`, docs/fair.md §2): `ask()` gives a
/// batch of configs to run (`null` when the tune is finished), `tell(outcomes)`
/// takes their outcomes in the batch's order, and `output()` the result: the
/// same, to the bit, as `rotorlab tune SPEC.json`, however the batch's runs
/// are spread over workers.
#[wasm_bindgen]
pub struct Tuner {
    tuner: crate::tune::Tuner,
}

#[wasm_bindgen]
impl Tuner {
    /// Checks a tune spec (every path, range, metric key and world; the page's
    /// cap of 20 000 runs). Throws an `Error` with the CLI's text.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "TuneSpec")] spec: JsValue,
    ) -> Result<Tuner, JsError> {
        if spec.is_undefined() || spec.is_null() {
            return Err(JsError::new(
                "(root): expected a tune object {scenario, controller, params, objective, budget, …}",
            ));
        }
        let spec =
            crate::tune::TuneSpec::from_value(read_json(spec, "a tune object")?).map_err(js_err)?;
        Ok(Tuner {
            tuner: crate::tune::Tuner::new(spec, crate::tune::PAGE_MAX_RUNS).map_err(js_err)?,
        })
    }

    /// The next batch: `{ kind: 'train', generation, first_eval, candidates,
    /// jobs }` or `{ kind: 'test', jobs }`, `jobs` being full configs; `null`
    /// when finished. Asking again before `tell` gives the same batch.
    #[wasm_bindgen(unchecked_return_type = "TuneBatch | null")]
    pub fn ask(&mut self) -> Result<JsValue, JsError> {
        or_null(self.tuner.ask().map_err(js_err)?)
    }

    /// The outcomes (`{ metrics, diverged }`, as `runOutcome` gives them) of
    /// the last batch, in its order.
    pub fn tell(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Outcome[]")] outcomes: JsValue,
    ) -> Result<(), JsError> {
        self.tuner.tell(read_outcomes(outcomes)?).map_err(js_err)
    }

    /// The spec as run (defaults filled in).
    #[wasm_bindgen(unchecked_return_type = "TuneSpec")]
    pub fn spec(&self) -> Result<JsValue, JsError> {
        to_js(self.tuner.spec())
    }

    /// The parameter paths, in the order of every `values` array.
    pub fn params(&self) -> Vec<String> {
        self.tuner.param_paths()
    }

    /// `{ runs_done, runs_total, evals_done, budget }`.
    #[wasm_bindgen(unchecked_return_type = "Progress")]
    pub fn progress(&self) -> Result<JsValue, JsError> {
        to_js(&self.tuner.progress())
    }

    /// The best evaluation so far (`null` before any).
    #[wasm_bindgen(unchecked_return_type = "Best | null")]
    pub fn best(&self) -> Result<JsValue, JsError> {
        or_null(self.tuner.best())
    }

    /// Every evaluation so far.
    #[wasm_bindgen(unchecked_return_type = "Evaluation[]")]
    pub fn history(&self) -> Result<JsValue, JsError> {
        to_js(self.tuner.history())
    }

    /// The result (once `ask` gives `null`): what `rotorlab tune` prints as JSON.
    #[wasm_bindgen(unchecked_return_type = "TuneOutput")]
    pub fn output(&self) -> Result<JsValue, JsError> {
        to_js(&self.tuner.output().map_err(js_err)?)
    }

    /// The result as `rotorlab tune --format text` prints it.
    pub fn text(&self) -> Result<String, JsError> {
        Ok(crate::tune::text(&self.tuner.output().map_err(js_err)?))
    }
}

/// Runs one config for a tune (metrics only): `{ metrics, diverged }`.
#[wasm_bindgen(js_name = runOutcome, unchecked_return_type = "Outcome")]
pub fn run_outcome(
    #[wasm_bindgen(unchecked_param_type = "SimConfig")] config: JsValue,
) -> Result<JsValue, JsError> {
    let cfg = read_config(&SimConfig::default(), config)?;
    to_js(&crate::tune::run_one(&cfg).map_err(js_err)?)
}

fn fair_options(options: JsValue) -> Result<crate::tune::fair::FairOptions, JsError> {
    if options.is_undefined() || options.is_null() {
        return Ok(Default::default());
    }
    let o: crate::tune::fair::FairOptions =
        read_as(options, "fair options {budget, seed, set}", "")?;
    if o.budget < 1 || o.budget > crate::tune::MAX_BUDGET {
        return Err(js_err(ConfigError::invalid(
            "budget",
            o.budget,
            format!(
                "must be a whole number of evaluations from 1 to {}",
                crate::tune::MAX_BUDGET
            ),
        )));
    }
    Ok(o)
}

/// The fair comparison's tune specs, one per controller in catalogue order
/// (`rotorlab fair`'s protocol, docs/fair.md §3).
#[wasm_bindgen(js_name = fairSpecs, unchecked_return_type = "TuneSpec[]")]
pub fn fair_specs(
    #[wasm_bindgen(unchecked_param_type = "FairOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsError> {
    to_js(&crate::tune::fair::specs(&fair_options(options)?).map_err(js_err)?)
}

/// The studies of every controller with the paper's gains on the held-out
/// worlds (B, D, E), for the fair table.
#[wasm_bindgen(js_name = fairPaperGainStudies, unchecked_return_type = "Study[]")]
pub fn fair_paper_gain_studies(
    #[wasm_bindgen(unchecked_param_type = "FairOptions | undefined")] options: JsValue,
) -> Result<JsValue, JsError> {
    to_js(&crate::tune::fair::paper_gain_studies(&fair_options(
        options,
    )?))
}

/// The whole fair comparison (`new FairRun(options)`, `rotorlab fair`'s
/// protocol): the same `ask` / `tell` / `progress` / `output` as a [`Tuner`],
/// its batches being the paper-gain studies and then each controller's tune;
/// `output()` is what `rotorlab fair --format json` prints, to the bit.
#[wasm_bindgen]
pub struct FairRun {
    run: crate::tune::fair::FairRun,
}

#[wasm_bindgen]
impl FairRun {
    /// Checks the options (`{ budget, seed, worlds, set }`, each optional;
    /// the page's cap of 20 000 runs a tune) and plans the comparison.
    #[wasm_bindgen(constructor)]
    pub fn new(
        #[wasm_bindgen(unchecked_param_type = "FairOptions | undefined")] options: JsValue,
    ) -> Result<FairRun, JsError> {
        let opts = fair_options(options)?;
        Ok(FairRun {
            run: crate::tune::fair::FairRun::new(opts, crate::tune::PAGE_MAX_RUNS)
                .map_err(js_err)?,
        })
    }

    /// The next batch: `{ stage: 'paper_gains', scenario, jobs }` or `{ stage:
    /// 'tune', controller, kind, …, jobs }`; `null` when the report is ready.
    #[wasm_bindgen(unchecked_return_type = "FairBatch | null")]
    pub fn ask(&mut self) -> Result<JsValue, JsError> {
        or_null(self.run.ask().map_err(js_err)?)
    }

    /// The outcomes of the last batch, in its order.
    pub fn tell(
        &mut self,
        #[wasm_bindgen(unchecked_param_type = "Outcome[]")] outcomes: JsValue,
    ) -> Result<(), JsError> {
        self.run.tell(read_outcomes(outcomes)?).map_err(js_err)
    }

    /// `{ runs_done, runs_total }`.
    #[wasm_bindgen(unchecked_return_type = "{ runs_done: number; runs_total: number }")]
    pub fn progress(&self) -> Result<JsValue, JsError> {
        let (runs_done, runs_total) = self.run.progress();
        to_js(&serde_json::json!({ "runs_done": runs_done, "runs_total": runs_total }))
    }

    /// The report (once `ask` gives `null`).
    #[wasm_bindgen(unchecked_return_type = "FairReport")]
    pub fn output(&self) -> Result<JsValue, JsError> {
        to_js(&self.run.output().map_err(js_err)?)
    }

    /// The report as Markdown, as `rotorlab fair --format markdown`.
    pub fn markdown(&self) -> Result<String, JsError> {
        Ok(crate::tune::fair::markdown(
            &self.run.output().map_err(js_err)?,
        ))
    }
}
