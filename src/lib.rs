//! # rotorlab
//!
//! Zhou & Tian's adaptive quadrotor controller against PD, PID, LQR and
//! backstepping, simulated and compared by IAE. Scenario B is the paper's
//! tracking task under the time-varying disturbance of its Eq. 50:
//!
//! ```
//! use rotorlab::{scenarios, simulate};
//!
//! // A catalogued run: the scenario, then the controller preset.
//! let proposed = simulate(&scenarios::config("B", "proposed")?)?;
//! let pd = simulate(&scenarios::config("B", "pd")?)?;
//!
//! let (z, z_pd) = (proposed.metrics.iae.z, pd.metrics.iae.z);
//! println!("scenario B, IAE of z: proposed {z:.2}, PD {z_pd:.2}");
//! assert!(proposed.diverged.is_none());
//! assert!(z < 2.5 && z < z_pd);
//! # Ok::<(), rotorlab::ConfigError>(())
//! ```
//!
//! The controller is dynamic surface control in a cascade position/attitude
//! loop, an RBF network that learns the unknown disturbance online and an
//! anti-saturation auxiliary system (Zhou & Tian, "UAV adaptive trajectory
//! tracking control under unknown time-varying disturbance and input
//! saturation"). Every run is a [`SimConfig`]: [`scenarios`] holds the
//! catalogue (scenarios and controller presets), [`simulate`] validates a
//! config and runs it, and [`RunResult`] carries the [`metrics`], the trace and
//! the run's digest. [`study`] runs sweeps and Monte Carlo studies of them.
//!
//! One core drives the command line (`src/bin/rotorlab/main.rs`), the Wasm package
//! (`src/wasm.rs`, the only module that knows about JavaScript, compiled only
//! for `wasm32`) and the browser playground; every run is the same to the bit
//! natively and in Wasm ([`math`] holds the transcendental functions).
//!
//! Equation numbers in the docs are the paper's; the model, with its section
//! numbers, is `docs/model.md`.
#![warn(missing_docs)]

pub mod axes;
pub mod control;
pub mod disturbance;
pub mod error;
pub mod math;
pub mod metrics;
pub mod model;
pub mod random;
pub mod reference;
pub mod reproduce;
pub mod scenarios;
pub mod sim;
pub mod study;
pub mod tune;

#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::ConfigError;
pub use sim::{simulate, RunResult, SimConfig};

/// The crate version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
