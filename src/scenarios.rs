//! The one catalogue of named runs. The tests, the reference vectors, the
//! benches, the command line and the page's presets all read it; nothing else
//! spells a scenario out.

use crate::control::dsc::FilterStart;
use crate::disturbance::Disturbance;
use crate::error::ConfigError;
use crate::reference::Reference;
use crate::sim::config::{ControllerKind, SimConfig};
use serde::Serialize;

/// A named experiment of the paper.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct Scenario {
    /// Short id used everywhere: `A`, `B`, `C`.
    pub id: &'static str,
    /// One-line title.
    pub title: &'static str,
    /// Where it stands in the paper.
    pub paper: &'static str,
    /// What it sets.
    pub description: &'static str,
    #[serde(skip)]
    build: fn() -> SimConfig,
}

impl Scenario {
    /// The scenario's config with the proposed controller.
    pub fn config(&self) -> SimConfig {
        (self.build)()
    }
}

/// A named controller setting applied on top of a scenario.
#[derive(Clone, Copy, Debug, Serialize)]
pub struct ControllerPreset {
    /// Id used everywhere: `proposed`, `proposed-no-rbf`, `pd`, `lqr`, `backstepping`.
    pub id: &'static str,
    /// Label for tables and legends.
    pub label: &'static str,
    #[serde(skip)]
    apply: fn(&mut SimConfig),
}

impl ControllerPreset {
    /// Applies this preset to `cfg` (selects the controller; keeps its settings).
    pub fn apply(&self, cfg: &mut SimConfig) {
        (self.apply)(cfg)
    }
}

/// The paper's three experiments.
pub const SCENARIOS: [Scenario; 3] = [
    Scenario {
        id: "A",
        title: "Tracking without disturbance",
        paper: "Table 3, Figs. 3–4",
        description: "Eq. 49 reference (xd = 0.5 sin(0.5t + 0.5), yd = 0.5 sin(0.5t), zd = 2 + 0.1t, ψd = π/6), no disturbance, 30 s from rest at the origin.",
        build: || SimConfig { disturbance: Disturbance::none(), ..SimConfig::default() },
    },
    Scenario {
        id: "B",
        title: "Tracking under the Eq. 50 disturbance",
        paper: "Table 4, Figs. 5–8",
        description: "Scenario A plus the time-varying disturbance of Eq. 50 (Δ = bias + 0.1 sin t on every subsystem).",
        build: SimConfig::default,
    },
    Scenario {
        id: "C",
        title: "Input saturation: climb to 9 m",
        paper: "Figs. 9–11",
        description: "Eq. 51 reference (zd = 9 + 0.1t), no disturbance, filter start a(0) = 0 so that U1 saturates; compare anti-saturation on and off.",
        build: || {
            let mut c = SimConfig { reference: Reference::eq51(), disturbance: Disturbance::none(), ..SimConfig::default() };
            c.controller.proposed.filter_start = FilterStart::Zero;
            c
        },
    },
];

/// The five controllers the paper compares.
pub const CONTROLLERS: [ControllerPreset; 5] = [
    ControllerPreset {
        id: "pd",
        label: "PD",
        apply: |c| c.controller.kind = ControllerKind::Pd,
    },
    ControllerPreset {
        id: "lqr",
        label: "LQR",
        apply: |c| c.controller.kind = ControllerKind::Lqr,
    },
    ControllerPreset {
        id: "backstepping",
        label: "Backstepping",
        apply: |c| c.controller.kind = ControllerKind::Backstepping,
    },
    ControllerPreset {
        id: "proposed-no-rbf",
        label: "Proposed, no RBF",
        apply: |c| {
            c.controller.kind = ControllerKind::Proposed;
            c.controller.proposed.rbf = false;
        },
    },
    ControllerPreset {
        id: "proposed",
        label: "Proposed",
        apply: |c| {
            c.controller.kind = ControllerKind::Proposed;
            c.controller.proposed.rbf = true;
        },
    },
];

fn names<T>(items: &[T], id: impl Fn(&T) -> &'static str) -> String {
    items.iter().map(id).collect::<Vec<_>>().join(", ")
}

/// Looks a scenario up by id (case-insensitive).
pub fn scenario(id: &str) -> Result<&'static Scenario, ConfigError> {
    SCENARIOS
        .iter()
        .find(|s| s.id.eq_ignore_ascii_case(id))
        .ok_or_else(|| ConfigError::Unknown {
            what: "scenario",
            name: id.to_string(),
            allowed: names(&SCENARIOS, |s| s.id),
        })
}

/// Looks a controller preset up by id.
pub fn controller(id: &str) -> Result<&'static ControllerPreset, ConfigError> {
    CONTROLLERS
        .iter()
        .find(|c| c.id == id)
        .ok_or_else(|| ConfigError::Unknown {
            what: "controller",
            name: id.to_string(),
            allowed: names(&CONTROLLERS, |c| c.id),
        })
}

/// The full config of a catalogued run.
pub fn config(scenario_id: &str, controller_id: &str) -> Result<SimConfig, ConfigError> {
    let mut c = scenario(scenario_id)?.config();
    controller(controller_id)?.apply(&mut c);
    Ok(c)
}

/// Every catalogued run: each scenario with each controller, as `(scenario, controller)` ids.
pub fn catalogue() -> impl Iterator<Item = (&'static str, &'static str)> {
    SCENARIOS
        .iter()
        .flat_map(|s| CONTROLLERS.iter().map(move |c| (s.id, c.id)))
}
