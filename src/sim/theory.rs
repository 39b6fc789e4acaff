//! What the paper's proof guarantees for a config, beside what the run did
//! (section 3.2 of the paper, Eqs. 29–44; docs/theory.md): the entry point
//! [`stability`], which joins the Eq. 42 report of the law
//! (`control::stability`) with what the step loop's observer
//! (`sim::observer`) measured. The report's types are re-exported here.

use super::config::SimConfig;
use super::runner::RunResult;
use crate::control::stability::report;
use crate::control::ControllerKind;
use crate::error::ConfigError;

pub use super::config::{TheoryConfig, MAX_WEIGHT_VALUES};
pub use super::observer::{GridAxis, WeightSnapshots, MAX_MAP_POINTS, REACH_THRESHOLD};
pub use crate::control::stability::{
    loop_report, Condition, Epsilon, LoopStability, Stability, TheoryObservations, K_READING_NOTE,
    NOTES,
};

/// The Eq. 42 guarantee for `cfg` beside its run `run` (see the module doc):
/// per loop, the r each condition allows, r*, the binding condition, M, ε, the
/// time constant, Q and the bound on |z1|. The run must be of the proposed
/// controller with `theory.record` on (M and σM are measured at every step).
pub fn stability(cfg: &SimConfig, run: &RunResult) -> Result<Stability, ConfigError> {
    if cfg.controller.kind != ControllerKind::Proposed {
        return Err(ConfigError::invalid(
            "controller.kind",
            cfg.controller.kind.id(),
            "the Eq. 42 conditions are the proposed controller's: must be proposed",
        ));
    }
    let obs = run
        .theory
        .as_ref()
        .filter(|_| cfg.theory.record)
        .ok_or_else(|| {
            ConfigError::invalid(
                "theory.record",
                "false",
                "must be true for the stability report (M and σM are measured at every step)",
            )
        })?;
    Ok(report(
        &cfg.controller.proposed.gains,
        cfg.theory.epsilon,
        obs,
    ))
}
