//! # rotorlab
//!
//! The quadrotor controller of Zhou & Tian, "UAV adaptive trajectory tracking
//! control under unknown time-varying disturbance and input saturation":
//! dynamic surface control in a cascade position/attitude loop, an RBF network
//! that learns the unknown disturbance online and an anti-saturation auxiliary
//! system, with PD, LQR and backstepping baselines, compared by IAE.
//!
//! One core drives the command line (`src/bin/rotorlab.rs`), the Wasm package
//! (`src/wasm.rs`, the only module that knows about JavaScript) and the page.
//!
//! ```
//! let cfg = rotorlab::scenarios::config("B", "proposed").unwrap();
//! let run = rotorlab::simulate(&cfg).unwrap();
//! assert!(run.diverged.is_none());
//! assert!(run.metrics.iae.z < 2.5);
//! ```
//!
//! Equation numbers in the docs are the paper's; `tests/vectors/` holds values
//! computed independently from the spec, checked natively and under Wasm.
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

#[cfg(target_arch = "wasm32")]
pub mod wasm;

pub use error::ConfigError;
pub use sim::{simulate, RunResult, SimConfig};

/// The crate version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");
