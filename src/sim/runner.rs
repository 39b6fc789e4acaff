//! The step loop: sample, control, record, integrate, check.

use super::config::SimConfig;
use super::observer::{Observer, WeightSnapshots};
use super::trace::{self, optional_row, row, Fnv64, Optional, Recorder, StepRecord, Trace};
use super::validate::validate;
use super::world::{Lag, Sensor};
use crate::axes::{Axis, Input, PerAxis};
use crate::control::cascade::{Cascade, StepOutput};
use crate::control::stability::TheoryObservations;
use crate::control::{AxisLaw, WithLaws};
use crate::disturbance::DisturbanceEval;
use crate::error::ConfigError;
use crate::math;
use crate::metrics::{Accumulator, Metrics};
use crate::model::{Plant, State};
use crate::reference::ReferenceEval;
use serde::{Deserialize, Serialize};

/// Why and when a run stopped early.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Divergence {
    /// Time at which the bad value appeared, s.
    pub t: f64,
    /// Step index at which it appeared.
    pub step: u64,
    /// What went wrong, in words.
    pub reason: String,
}

/// Everything one simulation produces.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunResult {
    /// Tracking and effort metrics.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// `None`, or when and why the run stopped.
    pub diverged: Option<Divergence>,
    /// State after the last simulated step.
    pub final_state: State,
    /// Recorded columns.
    pub trace: Trace,
    /// What `theory.record` measured at every step (for [`crate::sim::stability`]).
    #[serde(skip)]
    pub theory: Option<TheoryObservations>,
    /// The RBF weights every `theory.weights_every` steps (absent unless asked).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weights: Option<WeightSnapshots>,
}

impl RunResult {
    /// The run digest: the exact bits of the physical columns
    /// ([`trace::RUN_DIGEST_GROUPS`]: time, state, references, inputs), each
    /// after its name, and of the final state. Equal digests mean the plant
    /// went the same way to the bit; a column added to the trace moves none.
    /// (The other columns have their own digests, [`RunResult::column_digests`].)
    pub fn digest(&self) -> String {
        self.digest_over(&trace::names_of(&trace::RUN_DIGEST_GROUPS))
    }

    /// The digest as it was before per-column digests (what older links and
    /// files carry): the same hashing over every column of the frozen list
    /// [`trace::LEGACY_DIGEST_GROUPS`] that the trace has, then the final state.
    pub fn legacy_digest(&self) -> String {
        self.digest_over(&trace::names_of(&trace::LEGACY_DIGEST_GROUPS))
    }

    /// Each trace column's digest (its values' bits only), by name, in trace order.
    pub fn column_digests(&self) -> Vec<(String, String)> {
        self.trace.column_digests()
    }

    fn digest_over(&self, names: &[String]) -> String {
        let mut h = Fnv64::default();
        self.trace.feed(&mut h, names);
        self.final_state.to_array().iter().for_each(|v| h.f64(*v));
        h.hex()
    }
}

/// What a run without a trace produces ([`simulate_metrics`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct RunMetrics {
    /// Tracking and effort metrics, the same bits as [`simulate`]'s.
    #[serde(flatten)]
    pub metrics: Metrics,
    /// `None`, or when and why the run stopped.
    pub diverged: Option<Divergence>,
    /// State after the last simulated step.
    pub final_state: State,
}

/// Validates `cfg` and runs it.
pub fn simulate(cfg: &SimConfig) -> Result<RunResult, ConfigError> {
    validate(cfg)?;
    cfg.controller.with_laws(Runner { cfg, record: true })
}

/// Validates `cfg` and runs it without recording a trace: the same step loop,
/// the same metrics, divergence and final state to the bit as [`simulate`],
/// but no row is built or stored (for studies, which keep only metrics).
pub fn simulate_metrics(cfg: &SimConfig) -> Result<RunMetrics, ConfigError> {
    validate(cfg)?;
    let r = cfg.controller.with_laws(Runner { cfg, record: false })?;
    Ok(RunMetrics {
        metrics: r.metrics,
        diverged: r.diverged,
        final_state: r.final_state,
    })
}

/// The step loop, for the laws of whichever controller runs; `record` says
/// whether it records the trace.
struct Runner<'a> {
    cfg: &'a SimConfig,
    record: bool,
}

impl WithLaws for Runner<'_> {
    type Output = RunResult;
    fn with<L: AxisLaw>(self, laws: PerAxis<L>) -> RunResult {
        let cfg = self.cfg;
        let world = World {
            sensor: Sensor::new(&cfg.sensor_noise, cfg.random_seed),
            lag: Lag::new(&cfg.actuator, cfg.dt, &cfg.true_params()),
            observer: Observer::new(cfg, &laws),
            dist: DisturbanceEval::new(&cfg.disturbance, cfg.dt, cfg.random_seed),
        };
        // The paper's runs have none of the world models beyond it: they take
        // a loop compiled without those branches (in Wasm each one that is
        // merely present costs registers in the loop: measured below).
        if world.beyond_paper() {
            run::<L, true>(cfg, laws, world, self.record)
        } else {
            run::<L, false>(cfg, laws, world, self.record)
        }
    }
}

/// What a run has beyond the paper's model: sensor noise, an actuator lag,
/// extra disturbance terms, the theory observer (each `None` or off when
/// unused), and the disturbance itself.
struct World {
    sensor: Option<Sensor>,
    lag: Option<Lag>,
    observer: Option<Observer>,
    dist: DisturbanceEval,
}

impl World {
    fn beyond_paper(&self) -> bool {
        self.sensor.is_some()
            || self.lag.is_some()
            || self.observer.is_some()
            || self.dist.has_extra()
    }
}

/// Divergence check on the state after a step: a few comparisons when all is
/// well (every step), the message only when something is not.
#[inline(always)]
fn check_state(s: &State, max_tilt: f64, max_pos: f64) -> Option<String> {
    // v·0 is ±0 for finite v and NaN otherwise, so the sum is 0 only when
    // every state is finite.
    let finite = s.to_array().iter().fold(0.0, |acc, v| acc + v * 0.0) == 0.0;
    let within = |v: f64, bound: f64| v.abs() <= bound;
    if finite
        && within(s.phi, max_tilt)
        && within(s.theta, max_tilt)
        && within(s.x, max_pos)
        && within(s.y, max_pos)
        && within(s.z, max_pos)
    {
        return None;
    }
    divergence_reason(*s, max_tilt, max_pos)
}

/// What [`check_state`] found, in words.
#[cold]
#[inline(never)]
fn divergence_reason(s: State, max_tilt: f64, max_pos: f64) -> Option<String> {
    let values = s.to_array();
    if let Some((name, v)) = State::names()
        .into_iter()
        .zip(values)
        .find(|(_, v)| !v.is_finite())
    {
        return Some(format!("state {name} became non-finite ({v})"));
    }
    for a in [Axis::Phi, Axis::Theta] {
        let v = s.get(a).abs();
        if v > max_tilt {
            return Some(format!(
                "|{}| = {:.4} rad ({:.1}°) passed the divergence bound of {:.1}°",
                a.id(),
                v,
                v.to_degrees(),
                max_tilt.to_degrees()
            ));
        }
    }
    for a in [Axis::X, Axis::Y, Axis::Z] {
        let v = s.get(a).abs();
        if v > max_pos {
            return Some(format!(
                "|{}| = {:.4e} m passed the divergence bound of {:.1e} m",
                a.id(),
                v,
                max_pos
            ));
        }
    }
    None
}

/// The step loop. `WORLD` is false when [`World::beyond_paper`] is: the
/// loop is then compiled without the world models' branches.
// Never inlined: one function per controller and world, so that a Wasm engine
// compiles for its top tier only the loops a page runs. Inlined into
// `ControllerConfig::with_laws`, the five controllers' loops made one 92-KB
// function, all of it compiled by V8's optimising tier as soon as any one ran.
#[inline(never)]
fn run<L: AxisLaw, const WORLD: bool>(
    cfg: &SimConfig,
    laws: PerAxis<L>,
    world: World,
    record: bool,
) -> RunResult {
    let World {
        mut sensor,
        mut lag,
        mut observer,
        mut dist,
    } = world;
    let with_rbf = laws.x.estimates_disturbance();
    let mut cascade = Cascade::new(laws, &cfg.cascade, &cfg.limits);
    let n = cfg.steps();
    let dt = cfg.dt;
    let every = cfg.record_every;
    let mut until_record = 0u32;
    let lim = &cfg.limits;
    let refs = ReferenceEval::new(&cfg.reference);
    // What the controllers believe (params) and what they fly (plant).
    let model = Plant::new(&cfg.params);
    let plant = Plant::new(&cfg.true_params());
    let optional = Optional::of(cfg);
    let max_tilt = math::deg2rad(cfg.divergence.max_tilt_deg);
    let max_pos = cfg.divergence.max_position;

    let mut s = cfg.initial_state;
    let width = super::trace::width_of(optional);
    let mut trace = Recorder::new(width, if record { cfg.trace_rows() as usize } else { 0 });
    // The optional groups' values of a row (never used in the paper's runs).
    let mut tail = Vec::new();
    let mut acc = Accumulator::default();
    let mut diverged = None;
    let mut out = StepOutput::default();

    for k in 0..n {
        let t = k as f64 * dt;
        let trig = plant.trig(&s);
        let r = refs.at(t);
        let record_now = record && until_record == 0;
        if record {
            until_record = if record_now {
                every - 1
            } else {
                until_record - 1
            };
        }
        let (weight_norms, integrals) = if record_now {
            (cascade.weight_norms(), cascade.laws().map(|l| l.integral()))
        } else {
            Default::default()
        };
        // The controllers see the sampled state, plus sensor noise when it is on.
        // (Borrowed, not copied: a copy of the state here is a memory.copy
        // call every step in Wasm.)
        let noisy;
        let (seen, seen_trig) = match sensor.as_mut().filter(|_| WORLD) {
            None => (&s, &trig),
            Some(sensor) => {
                noisy = sensor.measure(s, &model);
                (&noisy.0, &noisy.1)
            }
        };
        cascade.step(seen, seen_trig, &r, &model, lim, dt, &mut out);
        // Δ at t, t + dt/2, t + dt for RK4; the first is also recorded.
        let delta = dist.stages::<WORLD>(t);
        let cm = &out.commands;
        let desired = PerAxis {
            x: r.x.r,
            y: r.y.r,
            z: r.z.r,
            phi: cm.phi_d.r,
            theta: cm.theta_d.r,
            psi: cm.psi_d.r,
        };
        // A non-finite command stops the run before it is recorded or applied.
        if let Some(i) = Input::ALL
            .into_iter()
            .find(|&i| !out.cmd[i].is_finite() || !out.applied[i].is_finite())
        {
            diverged = Some(Divergence {
                t,
                step: k,
                reason: format!(
                    "controller output {} became non-finite (commanded {})",
                    i.id(),
                    out.cmd[i]
                ),
            });
            break;
        }
        let error = PerAxis::from_fn(|a| s.get(a) - desired[a]);
        let est_error = out.loops.zip_with(&delta[0], |l, d| l.dhat - d);
        acc.add(t, &error, &out.cmd, &out.applied, &est_error);

        // The plant gets the saturated commands, or the lagged inputs U_k.
        let actuated = match lag.as_ref().filter(|_| WORLD) {
            None => out.plant_inputs(),
            Some(lag) => lag.u,
        };
        if record_now {
            // Built where it is read, so the common case writes the row's
            // values straight from registers.
            let rec = || StepRecord {
                t,
                state: &s,
                desired,
                out: &out,
                delta: delta[0],
                weight_norms,
                integrals,
                measured: seen,
                actuated,
            };
            if WORLD && optional.any() {
                tail.clear();
                optional_row(&rec(), optional, &mut tail);
            }
            trace.push(&row(&rec()), &tail);
        }
        if let Some(o) = observer.as_mut().filter(|_| WORLD) {
            o.after_step(k, *seen, r, out, delta[0], cascade.laws());
        }

        s = plant.rk4_step(&s, &trig, &actuated, &delta, t, dt);
        if WORLD {
            dist.advance();
            if let Some(lag) = lag.as_mut() {
                lag.advance(&out.plant_inputs());
            }
        }
        if let Some(reason) = check_state(&s, max_tilt, max_pos) {
            diverged = Some(Divergence {
                t: (k + 1) as f64 * dt,
                step: k + 1,
                reason,
            });
            break;
        }
    }

    let mut metrics = acc.finish(dt, with_rbf);
    let mut trace = trace.finish(optional);
    let (theory, weights) = match observer {
        Some(o) => {
            let (obs, weights, columns) = o.finish(cfg, cascade.laws(), trace.len());
            if let Some(rows) = columns {
                trace.push_rows(super::trace::theory_column_names(), &rows);
            }
            metrics.outside_reach = Some(obs.outside_reach).filter(|_| cfg.theory.record);
            (Some(obs).filter(|_| cfg.theory.record), weights)
        }
        None => (None, None),
    };
    RunResult {
        metrics,
        diverged,
        final_state: s,
        trace,
        theory,
        weights,
    }
}

#[cfg(test)]
mod tests {
    /// A column added to the trace (say a new controller's integrator)
    /// moves neither the run digest nor the legacy digest nor any other
    /// column's digest, and has a digest of its own.
    #[test]
    fn a_new_column_moves_no_digest() {
        let cfg = crate::scenarios::config("B", "pd").expect("catalogued");
        let run = super::simulate(&cfg).expect("valid");
        let mut more = run.clone();
        let rows: Vec<f64> = (0..run.trace.len()).map(|r| r as f64).collect();
        more.trace.push_rows(vec!["integral_z".into()], &rows);
        assert_eq!(more.digest(), run.digest());
        assert_eq!(more.legacy_digest(), run.legacy_digest());
        let (a, b) = (run.column_digests(), more.column_digests());
        assert_eq!(&b[..a.len()], &a[..]);
        assert_eq!(b.len(), a.len() + 1);
        assert_eq!(b[a.len()].0, "integral_z");
    }
}
