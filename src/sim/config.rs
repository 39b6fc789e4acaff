//! The one config every face reads: the CLI's `--config` JSON, the Wasm
//! `simulate(config)` object and the page's state are all this shape. Omitted
//! fields take their defaults; [`SimConfig::default`] is the paper's Table 4 run
//! (scenario B) with the proposed controller.

pub use super::world::{Actuator, PlantOverride, SensorNoise};
pub use crate::control::backstepping::BacksteppingConfig;
use crate::control::cascade::CascadeOptions;
pub use crate::control::dsc::ProposedConfig;
pub use crate::control::lqr::LqrConfig;
pub use crate::control::pd::PdConfig;
pub use crate::control::stability::Epsilon;
pub use crate::control::{ControllerConfig, ControllerKind};
use crate::disturbance::Disturbance;
use crate::error::{deserialize_at, ConfigError};
use crate::model::{Limits, Params, State};
use crate::reference::Reference;
use serde::{Deserialize, Serialize};
use serde_json::Value;

/// Longest simulated time, s.
pub const MAX_DURATION: f64 = 600.0;
/// Smallest and largest step, s.
pub const DT_RANGE: (f64, f64) = (1e-5, 1e-2);
/// Most integration steps in one run.
pub const MAX_STEPS: u64 = 3_000_000;
/// Most trace rows in one run.
pub const MAX_TRACE_ROWS: u64 = 60_000;
/// Most RBF centres per input (N = n² neurons per loop).
pub const MAX_RBF_CENTRES: usize = crate::control::rbf::MAX_CENTRES;

/// When a run counts as diverged and stops.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct DivergenceLimits {
    /// |φ| or |θ| beyond this (degrees) stops the run (Eq. 5's Euler angles are singular at 90°).
    pub max_tilt_deg: f64,
    /// |x|, |y| or |z| beyond this (m) stops the run.
    pub max_position: f64,
}

impl Default for DivergenceLimits {
    fn default() -> Self {
        Self {
            max_tilt_deg: 85.0,
            max_position: 1e4,
        }
    }
}

/// A whole simulation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct SimConfig {
    /// Simulated time T, s (30).
    pub duration: f64,
    /// Integration and control step, s (1e-3).
    pub dt: f64,
    /// Record every n-th step in the trace (10: 100 Hz at dt = 1e-3).
    pub record_every: u32,
    /// State at t = 0 (at rest at the origin).
    pub initial_state: State,
    /// Table 1.
    pub params: Params,
    /// Eqs. 45 and 48.
    pub limits: Limits,
    /// Eq. 49 (or 51).
    pub reference: Reference,
    /// Eq. 50.
    pub disturbance: Disturbance,
    /// Options of the cascade the paper leaves open.
    pub cascade: CascadeOptions,
    /// The controller.
    pub controller: ControllerConfig,
    /// When to stop a run as diverged.
    pub divergence: DivergenceLimits,
    /// Seed of every random source of the run (0 ≤ seed < 2⁵³; docs/studies.md §1).
    #[serde(default)]
    pub random_seed: u64,
    /// Noise on the state the controllers sample (off by default).
    #[serde(default)]
    pub sensor_noise: SensorNoise,
    /// The true plant where it differs from `params` (`null`: the same).
    #[serde(default)]
    pub plant: Option<PlantOverride>,
    /// Actuator lag between the saturated commands and the plant (off by default).
    #[serde(default)]
    pub actuator: Actuator,
    /// What the run records for the theory (Eq. 42 report, Lyapunov columns,
    /// weight snapshots); all off by default.
    #[serde(default)]
    pub theory: TheoryConfig,
}

impl Default for SimConfig {
    fn default() -> Self {
        Self {
            duration: 30.0,
            dt: 1e-3,
            record_every: 10,
            initial_state: State::default(),
            params: Params::default(),
            limits: Limits::default(),
            reference: Reference::eq49(),
            disturbance: Disturbance::eq50(),
            cascade: CascadeOptions::default(),
            controller: ControllerConfig::default(),
            divergence: DivergenceLimits::default(),
            random_seed: 0,
            sensor_noise: SensorNoise::default(),
            plant: None,
            actuator: Actuator::default(),
            theory: TheoryConfig::default(),
        }
    }
}

impl SimConfig {
    /// Number of integration steps N = round(T/dt).
    pub fn steps(&self) -> u64 {
        let n = (self.duration / self.dt).round();
        if n.is_finite() && n >= 0.0 {
            n as u64
        } else {
            0
        }
    }

    /// The true plant: `params` with `plant`'s fields in place.
    pub fn true_params(&self) -> Params {
        match &self.plant {
            Some(o) => o.apply(&self.params),
            None => self.params.clone(),
        }
    }

    /// Number of trace rows.
    pub fn trace_rows(&self) -> u64 {
        self.steps().div_ceil(u64::from(self.record_every.max(1)))
    }

    /// This config as a JSON value with every field present.
    pub fn to_value(&self) -> Value {
        serde_json::to_value(self).unwrap_or(Value::Null)
    }

    /// Parses a (possibly partial) config from JSON text, over `base`.
    pub fn from_json_over(base: &SimConfig, text: &str) -> Result<SimConfig, ConfigError> {
        let overlay: Value = serde_json::from_str(text).map_err(|e| ConfigError::Parse {
            path: "(root)".into(),
            message: format!("not valid JSON: {e}"),
        })?;
        Self::from_value_over(base, overlay)
    }

    /// Deep-merges `overlay` into `base` and parses the result. Objects merge key
    /// by key; anything else replaces. Unknown fields and wrong types are errors
    /// naming their path. The result is not yet validated.
    pub fn from_value_over(base: &SimConfig, overlay: Value) -> Result<SimConfig, ConfigError> {
        if !overlay.is_object() {
            return Err(ConfigError::Parse {
                path: "(root)".into(),
                message: format!("expected a JSON object, got {}", type_name(&overlay)),
            });
        }
        let mut merged = base.to_value();
        merge(&mut merged, overlay);
        Self::from_full_value(merged)
    }

    /// Parses a JSON value with serde, reporting the failing field's path.
    pub fn from_full_value(v: Value) -> Result<SimConfig, ConfigError> {
        // From a borrow, so that the value is still there to look into on an error.
        deserialize_at(&v).map_err(|(path, mut message)| {
            if let Some(Value::Null) = lookup(&v, &path) {
                message.push_str(" (null, NaN and Infinity are not numbers)");
            }
            ConfigError::parse_at(path, message)
        })
    }

    /// Sets one field by its dotted path (`controller.proposed.gains.z.k1`),
    /// as the CLI's `--set PATH=VALUE` does. `value` is read as JSON, or as a
    /// string when it is not valid JSON; an object value merges into the
    /// field's current value key by key, as a `--config` file does.
    pub fn with_set(&self, path: &str, value: &str) -> Result<SimConfig, ConfigError> {
        let mut v = self.to_value();
        let parsed: Value =
            serde_json::from_str(value).unwrap_or_else(|_| Value::String(value.to_string()));
        let unknown = set_path(&mut v, path, parsed)?;
        Self::from_full_value(v).map_err(|e| match unknown {
            // A field the config leaves out (an optional one, or under a
            // `null`) that the parser does not know either: say so as for
            // any unknown path.
            Some(not_found) if e.to_string().contains("unknown field") => not_found,
            _ => e,
        })
    }
}

/// Sets the field at a dotted path of a config's JSON value, as
/// [`SimConfig::with_set`] does: an object value merges into the field, any
/// other replaces it. A path through a `null` (an optional part left out,
/// e.g. `plant` in `plant.m`) or to a key the value leaves out (an optional
/// field) is created, for the parser to accept or refuse: the `Ok` then holds
/// the error to report if the parser says the field does not exist. A path
/// into a number or a string, or a list index out of range, is an error.
pub fn set_path(
    v: &mut Value,
    path: &str,
    value: Value,
) -> Result<Option<ConfigError>, ConfigError> {
    let mut here = v;
    let mut walked = String::new();
    let mut created = None;
    for key in path.split('.') {
        if !walked.is_empty() {
            walked.push('.');
        }
        walked.push_str(key);
        if here.is_null() {
            *here = Value::Object(Default::default());
        }
        here = match here {
            Value::Object(map) => {
                // (Under a former `null` nothing is known here: the parser's
                // own message lists the fields.)
                if !map.is_empty() && !map.contains_key(key) {
                    created.get_or_insert_with(|| ConfigError::Parse {
                        path: walked.clone(),
                        message: format!(
                            "no such field; known here: {}",
                            map.keys().cloned().collect::<Vec<_>>().join(", ")
                        ),
                    });
                }
                map.entry(key.to_string()).or_insert(Value::Null)
            }
            Value::Array(items) => {
                let n = items.len();
                index(key)
                    .and_then(|i| items.get_mut(i))
                    .ok_or_else(|| ConfigError::Parse {
                        path: walked.clone(),
                        message: format!("index out of range 0..{n}"),
                    })?
            }
            _ => {
                return Err(ConfigError::Parse {
                    path: walked,
                    message: "not an object".into(),
                })
            }
        };
    }
    // An object merges into the field, as `--config` does; anything else replaces it.
    merge(here, value);
    Ok(created)
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool(_) => "a boolean",
        Value::Number(_) => "a number",
        Value::String(_) => "a string",
        Value::Array(_) => "an array",
        Value::Object(_) => "an object",
    }
}

/// A list index as written in a dotted path: plain decimal digits, no sign or leading zero.
fn index(key: &str) -> Option<usize> {
    let plain = !key.is_empty()
        && key.bytes().all(|b| b.is_ascii_digit())
        && (key == "0" || !key.starts_with('0'));
    plain.then(|| key.parse().ok()).flatten()
}

fn lookup<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    path.split('.').try_fold(v, |v, k| match v {
        Value::Object(m) => m.get(k),
        Value::Array(a) => index(k).and_then(|i| a.get(i)),
        _ => None,
    })
}

/// Recursive merge: objects key by key, everything else replaced.
fn merge(base: &mut Value, overlay: Value) {
    match (base, overlay) {
        (Value::Object(b), Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// Most weight values (loops × neurons × samples) one run may keep for
/// `theory.record` (V3 needs θ̂ at every trace row) or for the weight
/// snapshots: 80 MB of f64 each, so a page's Wasm memory stays bounded.
pub const MAX_WEIGHT_VALUES: u64 = 10_000_000;

/// What the run records for the theory (all off by default: the default run
/// does no extra work and its trace and digest stay as they are).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct TheoryConfig {
    /// Observe the proposed controller at every step (M, σM, the share outside
    /// the network's reach) and add the `theory.record` trace columns
    /// (z2, y, V_obs, V3, the Eq. 44 envelope); needed by the stability report.
    pub record: bool,
    /// Keep the RBF weights θ̂ of every loop every this many steps (0: never),
    /// for maps of Δ̂(e) = θ̂ᵀξ(e) at any time; see `sim::observer::WeightSnapshots`.
    pub weights_every: u32,
    /// ε of Young's inequality: `"auto"` or a number > 0.
    #[cfg_attr(feature = "typescript", tsify(type = "\"auto\" | number"))]
    pub epsilon: Epsilon,
}
