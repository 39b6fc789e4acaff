//! Controllers. Every controller is the same cascade (Eqs. 6–10, [`cascade`])
//! with a different law on each of the six second-order subsystems
//!
//! ```text
//! ẋ1 = x2,   ẋ2 = f + b·u + Δ
//! ```
//!
//! behind one small trait, [`AxisLaw`].
//!
//! This module is also the register of controllers. Each controller's file
//! declares its settings type and implements [`Controller`] for it: its id,
//! title, gains path and sliders as associated items, its laws and its
//! validation. One line per controller in the `register!` call below then
//! generates [`ControllerKind`], [`ControllerConfig`] (every controller's
//! settings side by side) and the dispatch on the kind. Adding a controller
//! is its file, its `pub mod` and its register line here, and its preset in
//! `scenarios.rs`.

pub mod antisat;
pub mod backstepping;
pub mod cascade;
pub mod dsc;
pub mod lqr;
pub mod pd;
pub mod pid;
pub mod rbf;
pub mod stability;

pub use backstepping::BacksteppingConfig;
pub use dsc::ProposedConfig;
pub use lqr::LqrConfig;
pub use pd::PdConfig;
pub use pid::PidConfig;

use crate::axes::PerAxis;
use crate::error::rules::R;
use crate::error::ConfigError;
use crate::model::Range;
use serde::{Deserialize, Serialize};

/// A gain a front end offers as a slider, per loop group: its field name in
/// the controller's per-axis gains, a label, a hint and the slider's range on
/// the position loops (x, y, z) and on the attitude loops (φ, θ, ψ). The ranges
/// are for exploring, inside what validation accepts.
#[derive(Clone, Copy, Debug, Serialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Tunable {
    /// Field of the per-axis gains struct (`k1`, `kp`, …).
    pub key: &'static str,
    /// Label for people.
    pub label: &'static str,
    /// One line on what it does ("" when the label says it).
    pub hint: &'static str,
    /// Slider range on x, y, z.
    pub pos: (f64, f64),
    /// Slider range on φ, θ, ψ.
    pub att: (f64, f64),
    /// Slider on a log scale.
    pub log: bool,
}

impl Tunable {
    /// A gain on a log-scale slider.
    pub const fn log(
        key: &'static str,
        label: &'static str,
        hint: &'static str,
        pos: (f64, f64),
        att: (f64, f64),
    ) -> Self {
        Self {
            key,
            label,
            hint,
            pos,
            att,
            log: true,
        }
    }
}

/// What a subsystem law sees at step k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisInput {
    /// Position-like state x1 (m or rad).
    pub x1: f64,
    /// Rate-like state x2.
    pub x2: f64,
    /// Desired x1.
    pub xd: f64,
    /// Desired x1, first derivative.
    pub xd_dot: f64,
    /// Desired x1, second derivative (backstepping only).
    pub xd_ddot: f64,
    /// Known drift f of the subsystem.
    pub f: f64,
    /// Known input gain b of the subsystem.
    pub b: f64,
}

/// What a subsystem law returns at step k.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AxisOutput {
    /// Commanded u (before the actuator limit).
    pub u_cmd: f64,
    /// Applied ū = sat(u).
    pub u: f64,
    /// Anti-saturation state λ used in u (proposed only; else 0).
    pub lam: f64,
    /// RBF disturbance estimate Δ̂ used in u (proposed only; else 0).
    pub dhat: f64,
    /// Filter state a after this step's update (proposed only; else 0).
    pub filter: f64,
}

/// The DSC law's surfaces at its last step, which the theory observer reads
/// (all 0 for the other laws).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Surfaces {
    /// First surface z1 = x1 − xd (Eq. 15).
    pub z1: f64,
    /// Second surface z2 = x2 − a, with a the filter state the step started
    /// with (Eq. 25).
    pub z2: f64,
    /// Filter error y = a − x̄2 (Eq. 29).
    pub y: f64,
}

impl AxisOutput {
    /// The output of a law without internal states: `u_cmd` and its saturation.
    #[inline(always)]
    pub fn unfiltered(u_cmd: f64, limit: &Range) -> Self {
        Self {
            u_cmd,
            u: limit.sat(u_cmd),
            lam: 0.0,
            dhat: 0.0,
            filter: 0.0,
        }
    }
}

/// One subsystem's control law: computes the step-k output, then advances its
/// own states by one step of `dt`.
pub trait AxisLaw {
    /// Output for step k; internal states move on to step k + 1.
    fn step(&mut self, input: &AxisInput, limit: &Range, dt: f64) -> AxisOutput;
    /// ‖θ̂‖ of the RBF weights (0 for laws without them).
    fn weight_norm(&self) -> f64 {
        0.0
    }
    /// Appends θ̂ of the RBF weights in neuron order (nothing for laws without them).
    fn weights_into(&self, _out: &mut Vec<f64>) {}
    /// True when the law estimates the disturbance (its Δ̂ is then scored
    /// against the true Δ in the metrics).
    fn estimates_disturbance(&self) -> bool {
        false
    }
    /// The surfaces of the last step (the DSC law's; zeros for the others).
    fn surfaces(&self) -> Surfaces {
        Surfaces::default()
    }
    /// The integral of the tracking error the next step will use (PID's; 0
    /// for the others).
    fn integral(&self) -> f64 {
        0.0
    }
}

/// A controller's settings: what it is called, the laws they give on the six
/// loops, and the rules they must satisfy. Each controller's file implements
/// it; the `register!` line in this module does the rest.
pub trait Controller {
    /// The id in configs (`controller.kind`) and the key of its settings
    /// (`controller.ID`); the register checks, at compile time, that it is
    /// the settings field's name.
    const ID: &'static str;
    /// A title for its settings panel.
    const TITLE: &'static str;
    /// Dotted path of its per-axis gains in the config (`controller.ID.gains`).
    const GAINS_PATH: &'static str;
    /// The gains a front end offers as sliders.
    const TUNING: &'static [Tunable];
    /// The law on one loop.
    type Law: AxisLaw;
    /// The six laws, ready for the first step (the settings are valid).
    fn laws(&self) -> Result<PerAxis<Self::Law>, ConfigError>;
    /// Every rule of these settings; `path` is where they sit (`controller.pd`).
    fn validate(&self, path: &str, dt: f64) -> R;
}

/// Something done with a controller's six laws, whatever their type (the
/// step loop is generic over the law, so that each law's code is inlined).
pub trait WithLaws {
    /// What it gives.
    type Output;
    /// Does it.
    fn with<L: AxisLaw>(self, laws: PerAxis<L>) -> Self::Output;
}

/// `a == b` for strings, in a const context (the register's checks).
const fn same(a: &str, b: &str) -> bool {
    let (a, b) = (a.as_bytes(), b.as_bytes());
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        if a[i] != b[i] {
            return false;
        }
        i += 1;
    }
    true
}

/// `path` lies under `controller.field.` (the register's checks).
const fn under(path: &str, field: &str) -> bool {
    let (p, f, head) = (path.as_bytes(), field.as_bytes(), b"controller.");
    if p.len() <= head.len() + f.len() + 1 {
        return false;
    }
    let mut i = 0;
    while i < p.len() {
        let want = if i < head.len() {
            head[i]
        } else if i < head.len() + f.len() {
            f[i - head.len()]
        } else if i == head.len() + f.len() {
            b'.'
        } else {
            return true;
        };
        if p[i] != want {
            return false;
        }
        i += 1;
    }
    true
}

/// Generates the register from one line per controller: `Variant => field:
/// Settings`. It gives [`ControllerKind`] (and `ALL`, `id`, `title`,
/// `gains_path`, `tuning` from the settings' [`Controller`] items),
/// [`ControllerConfig`] with one field per controller, and the two
/// dispatches, `validate` and `with_laws`. At compile time it checks that
/// each settings' `ID` is its field's name and that `GAINS_PATH` lies under
/// `controller.ID`.
macro_rules! register {
    ($($(#[$attr:meta])* $variant:ident => $field:ident : $settings:ty,)+) => {
        /// Which law runs on the six subsystems.
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
        #[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
        #[serde(rename_all = "snake_case")]
        pub enum ControllerKind {
            $($(#[$attr])* $variant,)+
        }

        $(
            const _: () = assert!(
                same(<$settings as Controller>::ID, stringify!($field)),
                concat!("the ID of ", stringify!($settings), " must be its field's name, ", stringify!($field))
            );
            const _: () = assert!(
                under(<$settings as Controller>::GAINS_PATH, stringify!($field)),
                concat!("the GAINS_PATH of ", stringify!($settings), " must lie under controller.", stringify!($field))
            );
        )+

        impl ControllerKind {
            /// Every kind, in the register's order (the order front ends list their settings).
            pub const ALL: [ControllerKind; [$(stringify!($variant)),+].len()] =
                [$(ControllerKind::$variant),+];

            /// The id in configs (`controller.kind`) and the key of its settings.
            pub const fn id(self) -> &'static str {
                match self { $(ControllerKind::$variant => <$settings as Controller>::ID,)+ }
            }

            /// A title for its settings panel.
            pub const fn title(self) -> &'static str {
                match self { $(ControllerKind::$variant => <$settings as Controller>::TITLE,)+ }
            }

            /// Dotted path of its per-axis gains in the config.
            pub const fn gains_path(self) -> &'static str {
                match self { $(ControllerKind::$variant => <$settings as Controller>::GAINS_PATH,)+ }
            }

            /// The gains a front end offers as sliders.
            pub const fn tuning(self) -> &'static [Tunable] {
                match self { $(ControllerKind::$variant => <$settings as Controller>::TUNING,)+ }
            }
        }

        /// The controller to run, with the settings of every controller kept
        /// side by side, so switching `kind` (or overlaying several controllers
        /// on one run) keeps each one's settings.
        #[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
        #[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
        #[serde(deny_unknown_fields)]
        pub struct ControllerConfig {
            /// Which controller runs.
            pub kind: ControllerKind,
            $(
                #[doc = concat!("Settings of ", stringify!($variant), " (`controller.", stringify!($field), "`).")]
                pub $field: $settings,
            )+
        }

        impl ControllerConfig {
            /// Checks every controller's settings, not only the one that runs, so a
            /// config stays valid when `kind` changes.
            pub fn validate(&self, dt: f64) -> R {
                $(self.$field.validate(concat!("controller.", stringify!($field)), dt)?;)+
                Ok(())
            }

            /// Builds the laws of the controller that runs and hands them to `user`.
            pub fn with_laws<U: WithLaws>(&self, user: U) -> Result<U::Output, ConfigError> {
                Ok(match self.kind {
                    $(ControllerKind::$variant => user.with(self.$field.laws()?),)+
                })
            }
        }
    };
}

// The register: one line per controller, in the order front ends list them.
register! {
    /// DSC + RBF + anti-saturation (Eqs. 11–28); RBF and λ can be switched off.
    #[default]
    Proposed => proposed: ProposedConfig,
    /// PD.
    Pd => pd: PdConfig,
    /// LQR on each double integrator.
    Lqr => lqr: LqrConfig,
    /// Backstepping.
    Backstepping => backstepping: BacksteppingConfig,
    /// PID with conditional integration.
    Pid => pid: PidConfig,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The register spells each controller once: its kind serialises as its
    /// settings' ID, and the config's settings fields are the IDs, in order.
    #[test]
    fn kinds_ids_and_settings_fields_agree() {
        for k in ControllerKind::ALL {
            assert_eq!(serde_json::to_value(k).ok(), Some(k.id().into()));
            let back: ControllerKind = serde_json::from_value(k.id().into()).unwrap();
            assert_eq!(back, k);
            assert!(k
                .gains_path()
                .starts_with(&format!("controller.{}.", k.id())));
            assert!(!k.tuning().is_empty() && !k.title().is_empty());
        }
        let v = serde_json::to_value(ControllerConfig::default()).unwrap();
        let keys: Vec<&str> = v.as_object().unwrap().keys().map(|s| s.as_str()).collect();
        let mut want = vec!["kind"];
        want.extend(ControllerKind::ALL.map(|k| k.id()));
        let mut sorted = want.clone();
        sorted.sort_unstable();
        let mut got = keys.clone();
        got.sort_unstable();
        assert_eq!(got, sorted);
    }

    /// The const helpers behind the register's compile-time checks.
    #[test]
    fn const_string_checks() {
        assert!(same("pd", "pd") && !same("pd", "pid") && !same("pd", "pq"));
        assert!(under("controller.pd.gains", "pd"));
        assert!(!under("controller.pid.gains", "pd"));
        assert!(!under("controller.pd", "pd"));
        assert!(!under("controllers.pd.gains", "pd"));
    }
}
