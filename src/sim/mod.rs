//! Configuration, validation, the step loop and its trace.

pub mod config;
pub mod observer;
pub mod runner;
pub mod theory;
pub mod trace;
pub mod validate;
pub mod world;

pub use config::{ControllerKind, SimConfig};
pub use runner::{simulate, simulate_metrics, Divergence, RunMetrics, RunResult};
pub use theory::{stability, Stability};
pub use trace::Trace;
pub use validate::validate;
