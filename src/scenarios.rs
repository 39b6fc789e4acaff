//! The one catalogue of named runs. The tests, the reference vectors, the
//! benches, the command line and the page's presets all read it; nothing else
//! spells a scenario out.

use crate::axes::{Axis, Input};
use crate::control::dsc::FilterStart;
use crate::control::rbf::MAX_CENTRES;
use crate::control::Tunable;
use crate::disturbance::{AxisSet, Disturbance, Term, TermKindInfo, TERM_KINDS};
use crate::error::ConfigError;
use crate::reference::{Reference, Signal, Waypoint};
use crate::sim::config::{
    ControllerKind, PlantOverride, SensorNoise, SimConfig, DT_RANGE, MAX_DURATION, MAX_STEPS,
    MAX_TRACE_ROWS,
};
use crate::sim::trace::{self, ColumnInfo};
use serde::Serialize;

/// A named experiment of the paper.
#[derive(Clone, Copy, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Scenario {
    /// Short id used everywhere: `A`, `B`, `C`.
    pub id: &'static str,
    /// One-line title.
    pub title: &'static str,
    /// Where it stands in the paper.
    pub paper: &'static str,
    /// What it sets.
    pub description: &'static str,
    /// True for the scenarios rotorlab adds beyond the paper's experiments
    /// (shown as "beyond the paper" wherever they appear).
    pub beyond_paper: bool,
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
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct ControllerPreset {
    /// Id used everywhere: `proposed`, `proposed-no-rbf`, `pd`, `lqr`, `backstepping`.
    pub id: &'static str,
    /// Label for tables and legends.
    pub label: &'static str,
    /// The controller it runs.
    pub kind: ControllerKind,
    /// Where its gains come from, in one line.
    pub gains_from: &'static str,
    /// What it sets besides the kind (the "no RBF" switch).
    #[serde(skip)]
    extra: fn(&mut SimConfig),
}

impl ControllerPreset {
    /// Applies this preset to `cfg`: selects the controller and sets what the
    /// preset fixes; every other setting stays as it is.
    pub fn apply(&self, cfg: &mut SimConfig) {
        cfg.controller.kind = self.kind;
        (self.extra)(cfg)
    }
}

/// The paper's three experiments (A, B, C), then the ones beyond the paper
/// (D, E, F: docs/studies.md §5; G: theory.md §4).
pub const SCENARIOS: [Scenario; 7] = [
    Scenario {
        id: "A",
        title: "Tracking without disturbance",
        paper: "Table 3, Figs. 3–4",
        beyond_paper: false,
        description: "Eq. 49 reference (xd = 0.5 sin(0.5t + 0.5), yd = 0.5 sin(0.5t), zd = 2 + 0.1t, ψd = π/6), no disturbance, 30 s from rest at the origin.",
        build: || SimConfig { disturbance: Disturbance::none(), ..SimConfig::default() },
    },
    Scenario {
        id: "B",
        title: "Tracking under the Eq. 50 disturbance",
        paper: "Table 4, Figs. 5–8",
        beyond_paper: false,
        description: "Scenario A plus the time-varying disturbance of Eq. 50 (Δ = bias + 0.1 sin t on every subsystem).",
        build: SimConfig::default,
    },
    Scenario {
        id: "C",
        title: "Input saturation: climb to 9 m",
        paper: "Figs. 9–11",
        beyond_paper: false,
        description: "Eq. 51 reference (zd = 9 + 0.1t), no disturbance, filter start a(0) = 0 so that U1 saturates; compare anti-saturation on and off.",
        build: || {
            let mut c = SimConfig { reference: Reference::eq51(), disturbance: Disturbance::none(), ..SimConfig::default() };
            c.controller.proposed.filter_start = FilterStart::Zero;
            c
        },
    },
    Scenario {
        id: "D",
        title: "Figure-eight under the Eq. 50 disturbance",
        paper: "beyond the paper",
        beyond_paper: true,
        description: "xd = sin(0.5t), yd = 0.5 sin(t), zd = 2, ψd = π/6 (a figure-eight at 2 m), Eq. 50 disturbance, 30 s from rest at the origin.",
        build: || SimConfig {
            reference: Reference {
                x: Signal::sine(1.0, 0.5, 0.0),
                y: Signal::sine(0.5, 1.0, 0.0),
                z: Signal::constant(2.0),
                psi: Signal::constant(core::f64::consts::FRAC_PI_6),
                ..Reference::eq49()
            },
            ..SimConfig::default()
        },
    },
    Scenario {
        id: "E",
        title: "Waypoint square with a gust",
        paper: "beyond the paper",
        beyond_paper: true,
        description: "Minimum-jerk legs through (0, 0), (2, 0), (2, 2), (0, 2), (0, 0) at t = 0, 6, 12, 18, 24 s, z = 2, ψ = 0, holding from 24 s; no Eq. 50, one 1 − cos gust on x (t0 = 8 s, 2 s long, peak 2 m/s²).",
        build: || SimConfig {
            reference: Reference::waypoints(
                [(0.0, 0.0, 0.0), (6.0, 2.0, 0.0), (12.0, 2.0, 2.0), (18.0, 0.0, 2.0), (24.0, 0.0, 0.0)]
                    .map(|(t, x, y)| Waypoint { t, x, y, z: 2.0, psi: 0.0 })
                    .to_vec(),
            ),
            disturbance: Disturbance::only(vec![Term::gust(AxisSet::of(&[Axis::X]), 8.0, 2.0, 2.0)]),
            ..SimConfig::default()
        },
    },
    Scenario {
        id: "F",
        title: "Noisy hover, heavier plant",
        paper: "beyond the paper",
        beyond_paper: true,
        description: "Hover at (0, 0, 2), ψd = 0, Eq. 50 disturbance; sensor noise σ = 0.01 m, 0.002 rad, 0.02 m/s, 0.01 rad/s; the true mass 0.78 kg (20 % above the controllers' 0.65). With the paper's backward-difference φd, θd derivative the proposed controller's tilt commands hit their limit and the flight breaks down (set cascade.attitude_ref_derivative = dirty and it holds); PD holds either way.",
        build: || SimConfig {
            reference: Reference {
                x: Signal::constant(0.0),
                y: Signal::constant(0.0),
                z: Signal::constant(2.0),
                psi: Signal::constant(0.0),
                ..Reference::eq49()
            },
            sensor_noise: SensorNoise {
                position: 0.01,
                angle: 0.002,
                velocity: 0.02,
                rate: 0.01,
            },
            plant: Some(PlantOverride {
                m: Some(0.78),
                ..PlantOverride::default()
            }),
            random_seed: 0,
            ..SimConfig::default()
        },
    },
    Scenario {
        id: "G",
        title: "Saturation that lasts: climb to 9 m with U1 ≤ 8 N",
        paper: "beyond the paper",
        beyond_paper: true,
        description: "Scenario C with the thrust limit at 8 N (hover needs 6.4 N), so U1 stays saturated for about 2 s while climbing; compare the anti-saturation schemes (Eq. 27, none, the compensating signal).",
        build: || {
            let mut c = (SCENARIOS[2].build)();
            c.limits.u1.max = G_U1_MAX;
            c
        },
    },
];

/// Scenario G's thrust limit, N: above hover (m g = 6.38 N) but low enough that
/// the climb to zd = 9 m keeps U1 saturated for about 2 s.
pub const G_U1_MAX: f64 = 8.0;

/// The five controllers the paper compares, and PID, which it does not.
pub const CONTROLLERS: [ControllerPreset; 6] = [
    ControllerPreset {
        id: "pd",
        label: "PD",
        kind: ControllerKind::Pd,
        gains_from: "(kp, kd) = (2, 3) on x, y, z and (25, 10) on φ, θ, ψ, inferred from the offsets between the paper's Tables 4 and 3 (the paper prints none)",
        extra: |_| {},
    },
    // Beyond the paper: PD's law plus an integral (`PidGains`); the only preset
    // whose gains come from rotorlab's own tuner (the fair protocol).
    ControllerPreset {
        id: "pid",
        label: "PID",
        kind: ControllerKind::Pid,
        gains_from: "tuned by `rotorlab fair` (budget 160, seed 0; docs/fair.md), starting from PD's gains with ki = 0.5 on x, y, z and 5 on φ, θ, ψ",
        extra: |_| {},
    },
    ControllerPreset {
        id: "lqr",
        label: "LQR",
        kind: ControllerKind::Lqr,
        gains_from: "Q = diag(4, 1) on x, y, z and diag(1000, 1) on φ, θ, ψ, R = 1; the paper gives none that reproduce its LQR column",
        extra: |_| {},
    },
    ControllerPreset {
        id: "backstepping",
        label: "Backstepping",
        kind: ControllerKind::Backstepping,
        gains_from: "the paper's Table 2 k1, k2",
        extra: |_| {},
    },
    ControllerPreset {
        id: "proposed-no-rbf",
        label: "Proposed, no RBF",
        kind: ControllerKind::Proposed,
        gains_from: "the paper's Table 2, the RBF switched off",
        extra: |c| c.controller.proposed.rbf = false,
    },
    // The proposed controller as configured: its RBF switch is a setting (on
    // by default), so a page or a config that turns it off is obeyed.
    ControllerPreset {
        id: "proposed",
        label: "Proposed",
        kind: ControllerKind::Proposed,
        gains_from: "the paper's Table 2; the RBF grid, width and Γ, which the paper leaves open, are rotorlab's (docs/model.md §7)",
        extra: |_| {},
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
pub fn runs() -> impl Iterator<Item = (&'static str, &'static str)> {
    SCENARIOS
        .iter()
        .flat_map(|s| CONTROLLERS.iter().map(move |c| (s.id, c.id)))
}

/// A controller kind's settings, as a front end lists them.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct KindInfo {
    /// `controller.kind` value.
    pub id: &'static str,
    /// Title of its settings panel.
    pub title: &'static str,
    /// Dotted path of its per-axis gains.
    pub gains_path: &'static str,
    /// The gains offered as sliders.
    pub tuning: &'static [Tunable],
}

/// One axis, as a front end labels it.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct AxisInfo {
    /// Id in paths and columns (`phi`).
    pub id: &'static str,
    /// Symbol (`φ`).
    pub symbol: &'static str,
    /// Unit of its position-like state (m, rad).
    pub unit: &'static str,
    /// A position loop (x, y, z) or an attitude loop.
    pub position: bool,
    /// The input its loop computes (`u1` …).
    pub input: &'static str,
}

/// One control input, as a front end labels it.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct InputInfo {
    /// Id in columns and metrics (`u1`).
    pub id: &'static str,
    /// Symbol (`U1`).
    pub symbol: &'static str,
    /// What it is (`thrust`).
    pub meaning: &'static str,
    /// Unit (N, N·m, 1).
    pub unit: &'static str,
}

/// The caps every config must respect (see `sim::config`).
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Caps {
    /// Longest duration, s.
    pub max_duration: f64,
    /// Smallest and largest dt, s.
    pub dt_range: (f64, f64),
    /// Most steps in a run.
    pub max_steps: u64,
    /// Most trace rows in a run.
    pub max_trace_rows: u64,
    /// Most RBF centres per input.
    pub max_rbf_centres: usize,
}

/// Everything a front end needs to present runs without re-spelling the
/// core: the scenarios and controller presets, each controller's tunable
/// gains, the axes, the inputs, the trace columns, the config caps and the
/// kinds of disturbance term. The
/// CLI's `scenarios --format json` and the Wasm `catalogue()` print this.
#[derive(Clone, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Catalogue {
    /// The crate version.
    pub version: &'static str,
    /// The named experiments.
    pub scenarios: &'static [Scenario],
    /// The controller presets runs are named by.
    pub controllers: &'static [ControllerPreset],
    /// Each controller kind's settings.
    pub kinds: Vec<KindInfo>,
    /// The six axes, loop order.
    pub axes: Vec<AxisInfo>,
    /// The six inputs.
    pub inputs: Vec<InputInfo>,
    /// Every trace column, in order.
    pub columns: Vec<ColumnInfo>,
    /// Config caps.
    pub caps: Caps,
    /// The parameters a true plant (`plant`, beside the controllers'
    /// `params`) may set.
    pub plant_fields: [&'static str; 5],
    /// The kinds of extra disturbance term (`disturbance.terms`), each with
    /// its fields' names, units, ranges and meanings.
    pub disturbance_terms: &'static [TermKindInfo],
}

/// The catalogue (see [`Catalogue`]).
pub fn catalogue() -> Catalogue {
    Catalogue {
        version: crate::VERSION,
        scenarios: &SCENARIOS,
        controllers: &CONTROLLERS,
        kinds: ControllerKind::ALL
            .map(|k| KindInfo {
                id: k.id(),
                title: k.title(),
                gains_path: k.gains_path(),
                tuning: k.tuning(),
            })
            .to_vec(),
        axes: Axis::ALL
            .map(|a| AxisInfo {
                id: a.id(),
                symbol: a.symbol(),
                unit: a.unit(),
                position: a.is_position(),
                input: a.input().id(),
            })
            .to_vec(),
        inputs: Input::ALL
            .map(|i| InputInfo {
                id: i.id(),
                symbol: i.symbol(),
                meaning: i.meaning(),
                unit: i.unit(),
            })
            .to_vec(),
        columns: trace::columns(),
        caps: Caps {
            max_duration: MAX_DURATION,
            dt_range: DT_RANGE,
            max_steps: MAX_STEPS,
            max_trace_rows: MAX_TRACE_ROWS,
            max_rbf_centres: MAX_CENTRES,
        },
        plant_fields: crate::sim::world::PlantOverride::FIELDS,
        disturbance_terms: &TERM_KINDS,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A preset selects its controller and sets only what it fixes: "proposed"
    /// keeps the RBF switch as configured, "proposed-no-rbf" turns it off, and
    /// every other setting stays.
    #[test]
    fn presets_set_only_what_they_fix() {
        let mut off = config("C", "pd").unwrap();
        off.controller.proposed.rbf = false;
        let mut c = off.clone();
        controller("proposed").unwrap().apply(&mut c);
        assert_eq!(c.controller.kind, ControllerKind::Proposed);
        assert!(!c.controller.proposed.rbf);
        c.controller.kind = ControllerKind::Pd;
        assert_eq!(c, off);
        let mut on = config("C", "proposed").unwrap();
        assert!(on.controller.proposed.rbf);
        controller("proposed-no-rbf").unwrap().apply(&mut on);
        assert!(!on.controller.proposed.rbf);
        for p in CONTROLLERS {
            let mut c = off.clone();
            p.apply(&mut c);
            assert_eq!(c.controller.kind, p.kind, "{}", p.id);
        }
    }
}
