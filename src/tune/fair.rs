//! The fair comparison (docs/fair.md §3): every controller tuned with the same
//! budget, objective, range rule and training worlds, then judged on held-out
//! worlds and on other scenarios, beside the paper's Table 4 and rotorlab's
//! runs with the paper's gains.
//!
//! The protocol, in one place:
//! - **Worlds.** Scenario B with the true mass `plant.m` ~ U[0.55, 0.80] kg
//!   (the controllers believe 0.65), Δ's scale ~ U[0.5, 1.5] and frequency
//!   ~ U[0.5, 2] rad/s, and the sensor noise of a small flight controller
//!   (σ = 0.01 m, 0.002 rad, 0.02 m/s, 0.01 rad/s, as scenario F, a fresh
//!   noise seed per world). [`TRAIN_WORLDS`] training worlds (seed 1);
//!   [`HELD_OUT`] held-out ones (seed 2) on B and on D and E.
//! - **Fixed settings.** The dirty derivative of φd, θd
//!   (`cascade.attitude_ref_derivative = dirty`) for every controller: with
//!   the paper's backward difference the proposed controller (and
//!   backstepping) diverge on noisy worlds, which scenario F shows and
//!   `--set cascade.attitude_ref_derivative=backward` shows here.
//! - **Parameters.** Every gain the controller offers as a slider
//!   (`ControllerKind::tuning`), one value per loop group: x and y share one,
//!   z its own, φ and θ share one, ψ its own (the vehicle is symmetric in x–y
//!   and in roll–pitch). The search starts at the preset (PID: at PD's gains
//!   with ki = 0.5 and 5, since PID's preset is this tuner's result), range
//!   [start/10, start·10] on a log scale; a gain whose start is 0 takes its
//!   slider's range. Γ is left out where the RBF is off (it acts on nothing).
//! - **Objective.** Σ over the six DoF of IAE / IAE of the proposed
//!   controller with Table 2's gains on B (so each DoF weighs the same), plus
//!   [`SATURATION_WEIGHT`] per second of U1 at its limit, averaged over the
//!   worlds; a diverged world scores +∞.

use super::{Param, TestSpec, TuneOutput, TuneSpec, Worlds};
use crate::axes::{Axis, PerAxis};
use crate::control::pid::PidGains;
use crate::error::ConfigError;
use crate::reproduce::paper_table4;
use crate::scenarios::{self, CONTROLLERS};
use crate::study::{Plan, RandomDraw, Study, StudyOutput};
use serde::{Deserialize, Serialize};
use serde_json::{json, Map, Value};
use std::collections::BTreeMap;

/// Evaluations per controller by default.
pub const DEFAULT_BUDGET: u64 = 160;
/// Training worlds per evaluation, by default.
pub const TRAIN_WORLDS: u64 = 6;
/// Most training worlds per evaluation.
pub const MAX_TRAIN_WORLDS: u64 = 64;
/// Held-out worlds per test scenario.
pub const HELD_OUT: u64 = 32;
/// Seeds of the training and the held-out draws.
pub const TRAIN_SEED: u64 = 1;
/// See [`TRAIN_SEED`].
pub const HELD_OUT_SEED: u64 = 2;
/// The other scenarios every tuned controller is judged on.
pub const TEST_SCENARIOS: [&str; 2] = ["D", "E"];
/// Objective weight of one second of U1 at its limit.
pub const SATURATION_WEIGHT: f64 = 1.0;

/// Loop groups: one tuned value per group.
const GROUPS: [&[Axis]; 4] = [
    &[Axis::X, Axis::Y],
    &[Axis::Z],
    &[Axis::Phi, Axis::Theta],
    &[Axis::Psi],
];

/// Options of `rotorlab fair`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
#[serde(deny_unknown_fields)]
pub struct FairOptions {
    /// Evaluations per controller (default [`DEFAULT_BUDGET`]).
    #[serde(default = "default_budget")]
    pub budget: u64,
    /// Seed of the tuners' sampling.
    #[serde(default)]
    pub seed: u64,
    /// Training worlds per evaluation (default [`TRAIN_WORLDS`], at most [`MAX_TRAIN_WORLDS`]).
    #[serde(default = "default_worlds")]
    pub worlds: u64,
    /// Settings for every controller and world, over the protocol's own
    /// (dotted paths, as a study's `set`).
    #[serde(default)]
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, unknown>"))]
    pub set: Map<String, Value>,
}

fn default_budget() -> u64 {
    DEFAULT_BUDGET
}

fn default_worlds() -> u64 {
    TRAIN_WORLDS
}

impl Default for FairOptions {
    fn default() -> Self {
        Self {
            budget: DEFAULT_BUDGET,
            seed: 0,
            worlds: TRAIN_WORLDS,
            set: Map::new(),
        }
    }
}

/// The fixed settings of every world: the sensor noise and the dirty
/// derivative, then the options' own.
fn fixed(opts: &FairOptions) -> Map<String, Value> {
    let mut set = Map::new();
    set.insert(
        "sensor_noise".into(),
        json!({ "position": 0.01, "angle": 0.002, "velocity": 0.02, "rate": 0.01 }),
    );
    set.insert("cascade.attitude_ref_derivative".into(), json!("dirty"));
    set.extend(opts.set.clone());
    set
}

/// The draws of every world.
pub fn draws() -> Vec<RandomDraw> {
    let uniform = |path: &str, lo: f64, hi: f64| RandomDraw {
        path: path.into(),
        uniform: Some([lo, hi]),
        normal: None,
        scale: None,
        seed: None,
    };
    vec![
        uniform("plant.m", 0.55, 0.80),
        uniform("disturbance.scale", 0.5, 1.5),
        uniform("disturbance.omega", 0.5, 2.0),
        RandomDraw {
            path: "random_seed".into(),
            uniform: None,
            normal: None,
            scale: None,
            seed: Some(true),
        },
    ]
}

/// The objective's weights: 1 / IAE of the proposed controller with Table 2's
/// gains on B, per DoF, and [`SATURATION_WEIGHT`] on `time_saturated.u1`.
pub fn objective() -> Result<BTreeMap<String, f64>, ConfigError> {
    let reference = crate::sim::simulate_metrics(&scenarios::config("B", "proposed")?)?;
    let mut w: BTreeMap<String, f64> = Axis::ALL
        .iter()
        .map(|a| (format!("iae.{}", a.id()), 1.0 / reference.metrics.iae[*a]))
        .collect();
    w.insert("time_saturated.u1".into(), SATURATION_WEIGHT);
    Ok(w)
}

/// A controller's parameters under the range rule (see the module's doc).
pub fn params(controller: &str, opts: &FairOptions) -> Result<Vec<Param>, ConfigError> {
    let preset = scenarios::controller(controller)?;
    let study = Study {
        scenario: "B".into(),
        controllers: vec![controller.into()],
        set: fixed(opts),
        sweep: Vec::new(),
        random: Vec::new(),
        runs: 1,
        seed: 0,
    };
    let mut cfg = study.plan(1)?.config(0)?;
    if controller == "pid" {
        // PID starts from PD's gains, not from its preset (which this tuner gave).
        cfg.controller.pid.gains =
            PerAxis::split(PidGains::FAIR_START_POSITION, PidGains::FAIR_START_ATTITUDE);
    }
    let rbf_off = !cfg.controller.proposed.rbf;
    let v = cfg.to_value();
    let gains = preset.kind.gains_path();
    let mut out = Vec::new();
    for t in preset.kind.tuning() {
        if t.key == "gamma" && rbf_off {
            continue;
        }
        for group in GROUPS {
            let paths: Vec<String> = group
                .iter()
                .map(|a| format!("{gains}.{}.{}", a.id(), t.key))
                .collect();
            let at = crate::study::pointer(&paths[0]);
            let p = v.pointer(&at).and_then(Value::as_f64).unwrap_or(0.0);
            let (range, log) = if p > 0.0 {
                ([p / 10.0, p * 10.0], true)
            } else {
                let (lo, hi) = if group[0].is_position() { t.pos } else { t.att };
                ([lo, hi], t.log && lo > 0.0)
            };
            out.push(Param {
                path: paths[0].clone(),
                also: paths[1..].to_vec(),
                range,
                log,
                start: Some(p),
            });
        }
    }
    Ok(out)
}

/// The tune spec of one controller.
pub fn spec(controller: &str, opts: &FairOptions) -> Result<TuneSpec, ConfigError> {
    spec_with(controller, opts, objective()?)
}

/// The tune spec of one controller with the objective's weights given.
fn spec_with(
    controller: &str,
    opts: &FairOptions,
    objective: BTreeMap<String, f64>,
) -> Result<TuneSpec, ConfigError> {
    Ok(TuneSpec {
        scenario: "B".into(),
        controller: controller.into(),
        set: fixed(opts),
        params: params(controller, opts)?,
        objective,
        worlds: Some(Worlds {
            random: draws(),
            runs: opts.worlds,
            seed: TRAIN_SEED,
        }),
        test: Some(TestSpec {
            runs: Some(HELD_OUT),
            seed: Some(HELD_OUT_SEED),
            scenarios: TEST_SCENARIOS.map(String::from).to_vec(),
        }),
        budget: opts.budget,
        seed: opts.seed,
        population: None,
        sigma: None,
    })
}

/// Every controller's tune spec, in catalogue order (the objective's
/// reference run done once for all).
pub fn specs(opts: &FairOptions) -> Result<Vec<TuneSpec>, ConfigError> {
    let w = objective()?;
    CONTROLLERS
        .iter()
        .map(|c| spec_with(c.id, opts, w.clone()))
        .collect()
}

/// The studies of every controller with its preset (the paper's) gains on the
/// held-out worlds: B, then each test scenario (six controllers each, on
/// paired draws).
pub fn paper_gain_studies(opts: &FairOptions) -> Vec<Study> {
    std::iter::once("B")
        .chain(TEST_SCENARIOS)
        .map(|s| Study {
            scenario: s.into(),
            controllers: CONTROLLERS.iter().map(|c| c.id.to_string()).collect(),
            set: fixed(opts),
            sweep: Vec::new(),
            random: draws(),
            runs: HELD_OUT,
            seed: HELD_OUT_SEED,
        })
        .collect()
}

/// Mean and p95 of one metric over a study output's rows of one controller
/// (diverged rows counted apart).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct Spread {
    /// Mean over the runs that did not diverge (`null` when all did).
    pub mean: Option<f64>,
    /// 95th percentile (linear between order statistics).
    pub p95: Option<f64>,
    /// Runs that diverged.
    pub diverged: u64,
    /// Runs.
    pub runs: u64,
}

fn spread(o: &StudyOutput, controller: &str, key: &str) -> Spread {
    let rows: Vec<_> = o
        .rows
        .iter()
        .filter(|r| r.controller == controller)
        .collect();
    let v: Vec<f64> = rows
        .iter()
        .filter(|r| r.diverged.is_none())
        .filter_map(|r| r.metrics.get(key))
        .collect();
    let diverged = rows.iter().filter(|r| r.diverged.is_some()).count() as u64;
    if v.is_empty() {
        return Spread {
            mean: None,
            p95: None,
            diverged,
            runs: rows.len() as u64,
        };
    }
    let st = crate::study::stats(&v);
    Spread {
        mean: Some(st.mean),
        p95: Some(st.p95),
        diverged,
        runs: rows.len() as u64,
    }
}

/// The objective of a study's runs of one controller: the mean of the weighted
/// sum over its runs (`None` when any run diverged).
fn objective_of(o: &StudyOutput, controller: &str, w: &BTreeMap<String, f64>) -> Option<f64> {
    let rows: Vec<_> = o
        .rows
        .iter()
        .filter(|r| r.controller == controller)
        .collect();
    if rows.is_empty() || rows.iter().any(|r| r.diverged.is_some()) {
        return None;
    }
    let total: f64 = rows
        .iter()
        .map(|r| {
            w.iter()
                .map(|(k, x)| x * r.metrics.get(k).unwrap_or(f64::NAN))
                .sum::<f64>()
        })
        .sum();
    Some(total / rows.len() as f64)
}

/// One controller in the fair table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct FairEntry {
    /// Preset id.
    pub controller: String,
    /// Its label.
    pub label: String,
    /// Parameters tuned.
    pub params: u64,
    /// Evaluations spent (the budget).
    pub evaluations: u64,
    /// The best values found.
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, number>"))]
    pub best: BTreeMap<String, f64>,
    /// Per DoF: the paper's Table 4 IAE (`null` where it has none).
    pub paper: PerAxis<Option<f64>>,
    /// Per DoF: rotorlab's IAE on B with the paper's gains (nominal world).
    pub paper_gains: PerAxis<Option<f64>>,
    /// Per DoF, with the paper's gains: the held-out worlds of B.
    pub paper_gains_held_out: PerAxis<Spread>,
    /// Per DoF, tuned: the training worlds, the held-out worlds of B, D and E.
    pub train: PerAxis<Spread>,
    /// See [`FairEntry::train`].
    pub held_out: PerAxis<Spread>,
    /// See [`FairEntry::train`].
    pub d: PerAxis<Spread>,
    /// See [`FairEntry::train`].
    pub e: PerAxis<Spread>,
    /// Peak commanded U1 and time at its limit, tuned, on the held-out worlds.
    pub peak_u1: Spread,
    /// See [`FairEntry::peak_u1`].
    pub time_saturated_u1: Spread,
    /// The objective: with the paper's gains and tuned, on the held-out
    /// worlds of B (`null`: a world diverged), and the tuned one on the
    /// training worlds.
    pub objective_paper_gains: Option<f64>,
    /// See [`FairEntry::objective_paper_gains`].
    pub objective_tuned: Option<f64>,
    /// See [`FairEntry::objective_paper_gains`].
    pub objective_train: Option<f64>,
}

/// The fair comparison's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(tsify::Tsify))]
pub struct FairReport {
    /// rotorlab's version.
    pub version: String,
    /// The options.
    pub options: FairOptions,
    /// The objective's weights.
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, number>"))]
    pub objective: BTreeMap<String, f64>,
    /// The fixed settings of every world.
    #[cfg_attr(feature = "typescript", tsify(type = "Record<string, unknown>"))]
    pub set: Map<String, Value>,
    /// The worlds' draws.
    pub draws: Vec<RandomDraw>,
    /// Training worlds, held-out worlds per scenario.
    pub train_worlds: u64,
    /// See [`FairReport::train_worlds`].
    pub held_out_worlds: u64,
    /// One entry per controller, in catalogue order.
    pub entries: Vec<FairEntry>,
    /// What the table shows, in words.
    pub lesson: Vec<String>,
}

/// The table from the six tunes (in catalogue order) and the paper-gain
/// studies ([`paper_gain_studies`], run).
pub fn report(
    opts: &FairOptions,
    tunes: &[TuneOutput],
    paper_gains: &[StudyOutput],
) -> Result<FairReport, ConfigError> {
    if tunes.len() != CONTROLLERS.len() || paper_gains.len() != 1 + TEST_SCENARIOS.len() {
        return Err(ConfigError::invalid(
            "fair",
            format!("{} tunes, {} studies", tunes.len(), paper_gains.len()),
            format!(
                "needs {} tunes and {} studies",
                CONTROLLERS.len(),
                1 + TEST_SCENARIOS.len()
            ),
        ));
    }
    // The weights the tunes ran with (every fair spec has the same).
    let weights = tunes[0].spec.objective.clone();
    let mut entries = Vec::new();
    for (c, t) in CONTROLLERS.iter().zip(tunes) {
        if t.spec.controller != c.id {
            return Err(ConfigError::invalid(
                "fair",
                &t.spec.controller,
                format!("the tunes must be in catalogue order; expected {}", c.id),
            ));
        }
        let nominal = crate::sim::simulate_metrics(&scenarios::config("B", c.id)?)?;
        let test = |s: &str| {
            t.test
                .iter()
                .find(|r| r.scenario == s && (s == "B") == r.held_out)
        };
        let per = |o: Option<&super::TestResult>| {
            PerAxis::from_fn(|a| {
                o.map(|r| spread(&r.output, c.id, &format!("iae.{}", a.id())))
                    .unwrap_or_default()
            })
        };
        let held = test("B");
        entries.push(FairEntry {
            controller: c.id.into(),
            label: c.label.into(),
            params: t.params.len() as u64,
            evaluations: t.history.len() as u64,
            best: t.best.values.clone(),
            paper: PerAxis::from_fn(|a| paper_table4(c.id, a)),
            paper_gains: PerAxis::from_fn(|a| {
                nominal.diverged.is_none().then_some(nominal.metrics.iae[a])
            }),
            paper_gains_held_out: PerAxis::from_fn(|a| {
                spread(&paper_gains[0], c.id, &format!("iae.{}", a.id()))
            }),
            train: PerAxis::from_fn(|a| spread(&t.train, c.id, &format!("iae.{}", a.id()))),
            held_out: per(held),
            d: per(test("D")),
            e: per(test("E")),
            peak_u1: held
                .map(|r| spread(&r.output, c.id, "peak_cmd.u1"))
                .unwrap_or_default(),
            time_saturated_u1: held
                .map(|r| spread(&r.output, c.id, "time_saturated.u1"))
                .unwrap_or_default(),
            objective_paper_gains: objective_of(&paper_gains[0], c.id, &weights),
            objective_tuned: held.and_then(|r| objective_of(&r.output, c.id, &weights)),
            objective_train: t.best.objective,
        });
    }
    let lesson = lesson(&entries, &weights);
    Ok(FairReport {
        version: crate::VERSION.into(),
        options: opts.clone(),
        objective: weights,
        set: fixed(opts),
        draws: draws(),
        train_worlds: opts.worlds,
        held_out_worlds: HELD_OUT,
        entries,
        lesson,
    })
}

/// Ranks entries by a value, lowest first, `None` (diverged) last.
fn ranked(
    entries: &[FairEntry],
    f: impl Fn(&FairEntry) -> Option<f64>,
) -> Vec<(&FairEntry, Option<f64>)> {
    let mut v: Vec<_> = entries.iter().map(|e| (e, f(e))).collect();
    v.sort_by(|a, b| {
        a.1.unwrap_or(f64::INFINITY)
            .total_cmp(&b.1.unwrap_or(f64::INFINITY))
    });
    v
}

fn names(v: &[(&FairEntry, Option<f64>)]) -> String {
    v.iter()
        .map(|(e, x)| match x {
            Some(x) => format!("{} {:.2}", e.label, x),
            None => format!("{} (diverged)", e.label),
        })
        .collect::<Vec<_>>()
        .join(" < ")
}

fn labels(v: &[(&FairEntry, Option<f64>)]) -> String {
    v.iter()
        .map(|(e, _)| e.label.as_str())
        .collect::<Vec<_>>()
        .join(" < ")
}

/// Whether the proposed controller is first in `ranked` (tuned objectives), and by how much.
fn verdict(among: &str, ranked: &[(&FairEntry, Option<f64>)]) -> String {
    let rank = ranked.iter().position(|(e, _)| e.controller == "proposed");
    let of = |i: usize| {
        ranked
            .get(i)
            .and_then(|(e, x)| x.map(|x| (e.label.as_str(), x)))
    };
    match (rank, rank.and_then(of), of(0)) {
        (Some(0), Some((_, p)), _) => match of(1) {
            Some((next, x)) => format!(
                "{among}, the paper's ranking holds: tuned, the proposed controller is first, its objective {:.0} % below the next, {next}.",
                100.0 * (1.0 - p / x)
            ),
            None => format!("{among}, the paper's ranking holds: tuned, the proposed controller is first and every other diverges."),
        },
        (Some(r), Some((_, p)), Some((first, b))) => format!(
            "{among}, the paper's ranking does not survive: tuned, the proposed controller ranks {} of {}; {first} is first, its objective {:.0} % below the proposed controller's.",
            r + 1,
            ranked.len(),
            100.0 * (1.0 - b / p)
        ),
        (_, _, first) => format!(
            "{among}, the paper's ranking does not survive: tuned, the proposed controller diverges on a held-out world{}.",
            first.map_or(String::new(), |(f, _)| format!("; {f} is first"))
        ),
    }
}

/// What the table shows, in sentences computed from it.
fn lesson(entries: &[FairEntry], weights: &BTreeMap<String, f64>) -> Vec<String> {
    let mut out = Vec::new();
    let in_paper: Vec<FairEntry> = entries
        .iter()
        .filter(|e| e.paper.x.is_some())
        .cloned()
        .collect();
    // The paper's claim: the proposed controller has the lowest IAE on every DoF.
    let wins = |f: &dyn Fn(&FairEntry, Axis) -> Option<f64>| -> Vec<Axis> {
        Axis::ALL
            .into_iter()
            .filter(|&a| {
                let best = in_paper
                    .iter()
                    .min_by(|p, q| {
                        f(p, a)
                            .unwrap_or(f64::INFINITY)
                            .total_cmp(&f(q, a).unwrap_or(f64::INFINITY))
                    })
                    .map(|e| e.controller.as_str());
                best == Some("proposed")
            })
            .collect()
    };
    let list = |v: &[Axis]| v.iter().map(|a| a.symbol()).collect::<Vec<_>>().join(", ");
    let paper_w = wins(&|e, a| e.paper[a]);
    let gains_w = wins(&|e, a| e.paper_gains[a]);
    let tuned_w = wins(&|e, a| e.held_out[a].mean);
    out.push(format!(
        "Among the paper's five controllers, the proposed one has the lowest IAE on {} of 6 DoF in the paper's Table 4 ({}), on {} of 6 in rotorlab's runs with the paper's gains ({}), and on {} of 6 once every controller is tuned with the same budget, judged on held-out worlds ({}).",
        paper_w.len(), list(&paper_w), gains_w.len(), list(&gains_w), tuned_w.len(),
        if tuned_w.is_empty() { "none".into() } else { list(&tuned_w) }
    ));
    let before = ranked(entries, |e| e.objective_paper_gains);
    let after = ranked(entries, |e| e.objective_tuned);
    out.push(format!(
        "Objective on the held-out worlds (lower is better), paper's gains: {}.",
        names(&before)
    ));
    out.push(format!("Tuned with the same budget: {}.", names(&after)));
    // The paper's own order: its Table 4 under the same IAE weights (it has no saturation time).
    let table4 = ranked(&in_paper, |e| {
        Axis::ALL
            .iter()
            .map(|a| Some(e.paper[*a]? * weights.get(&format!("iae.{}", a.id()))?))
            .sum::<Option<f64>>()
    });
    let tuned5 = ranked(&in_paper, |e| e.objective_tuned);
    out.push(format!(
        "The paper's Table 4, weighted the same way, orders its five controllers {}; tuned and judged on held-out worlds they come {}.",
        labels(&table4),
        labels(&tuned5)
    ));
    out.push(verdict("Among the paper's five controllers", &tuned5));
    let beyond: Vec<&str> = entries
        .iter()
        .filter(|e| e.paper.x.is_none())
        .map(|e| e.label.as_str())
        .collect();
    if !beyond.is_empty() {
        out.push(verdict(
            &format!("With {}, which the paper leaves out", beyond.join(", ")),
            &after,
        ));
    }
    for e in entries {
        if let (Some(a), Some(b)) = (e.objective_paper_gains, e.objective_tuned) {
            if b > a {
                out.push(format!(
                    "{}: the tuned gains do worse on the held-out worlds than the paper's ({:.2} against {:.2}): the budget found gains that fit the training worlds only.",
                    e.label, b, a
                ));
            }
        }
    }
    out
}

/// The tables and the lesson as Markdown (`rotorlab fair --format markdown`).
pub fn markdown(r: &FairReport) -> String {
    use std::fmt::Write;
    let n = |v: Option<f64>| v.map_or("—".to_string(), |v| format!("{v:.3}"));
    let sp = |s: &Spread| match (s.mean, s.diverged) {
        (Some(m), 0) => format!("{m:.3}"),
        (Some(m), d) => format!("{m:.3} ({d}✗)"),
        (None, _) => "✗".into(),
    };
    let mut t = String::new();
    let _ = writeln!(t, "# Is the comparison fair?\n");
    let _ = writeln!(
        t,
        "rotorlab {}; {} evaluations per controller; {} training worlds, {} held-out worlds per scenario. \
         Objective: Σ over the DoF of IAE / (proposed's IAE on B with Table 2's gains) + {} × seconds of U1 at its limit, averaged over the worlds.\n",
        r.version, r.options.budget, r.train_worlds, r.held_out_worlds, SATURATION_WEIGHT
    );
    let _ = writeln!(t, "| controller | DoF | paper Table 4 | paper's gains, B | paper's gains, held-out | tuned, train | tuned, held-out mean | held-out p95 | D | E |");
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|---|---|");
    for e in &r.entries {
        for a in Axis::ALL {
            let _ = writeln!(
                t,
                "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
                if a == Axis::X { e.label.as_str() } else { "" },
                a.symbol(),
                n(e.paper[a]),
                n(e.paper_gains[a]),
                sp(&e.paper_gains_held_out[a]),
                sp(&e.train[a]),
                sp(&e.held_out[a]),
                n(e.held_out[a].p95),
                sp(&e.d[a]),
                sp(&e.e[a]),
            );
        }
    }
    let _ = writeln!(t, "\n| controller | parameters | evaluations | objective, paper's gains (held-out) | tuned (train) | tuned (held-out) | peak U1, N | time at U1 limit, s |");
    let _ = writeln!(t, "|---|---|---|---|---|---|---|---|");
    for e in &r.entries {
        let _ = writeln!(
            t,
            "| {} | {} | {} | {} | {} | {} | {} | {} |",
            e.label,
            e.params,
            e.evaluations,
            n(e.objective_paper_gains),
            n(e.objective_train),
            n(e.objective_tuned),
            sp(&e.peak_u1),
            sp(&e.time_saturated_u1)
        );
    }
    let beyond: Vec<&str> = r
        .entries
        .iter()
        .filter(|e| e.paper.x.is_none())
        .map(|e| e.label.as_str())
        .collect();
    if !beyond.is_empty() {
        let _ = writeln!(
            t,
            "\n{} is not in the paper: its \"paper's gains\" columns are its preset, which is this comparison's own result for it.",
            beyond.join(", ")
        );
    }
    let _ = writeln!(
        t,
        "\n{}",
        r.lesson
            .iter()
            .map(|l| format!("- {l}"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    t
}

/// What a batch of [`FairRun::ask`] is for.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(tag = "stage", rename_all = "snake_case")]
pub enum FairStage {
    /// Every controller with the paper's gains on the held-out worlds of one scenario.
    PaperGains {
        /// The scenario.
        scenario: String,
    },
    /// A batch of one controller's tune.
    Tune {
        /// The controller.
        controller: String,
        /// The tune's own batch.
        #[serde(flatten)]
        batch: super::BatchKind,
    },
}

/// Configs to run for the comparison, and what for.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FairBatch {
    /// What the batch is.
    #[serde(flatten)]
    pub stage: FairStage,
    /// The configs; their outcomes go to [`FairRun::tell`] in this order.
    pub jobs: Vec<crate::sim::SimConfig>,
}

/// The whole comparison as a state machine of batches, as [`super::Tuner`]:
/// the paper-gain studies (B, D, E), then each controller's tune in catalogue
/// order. Whoever runs the batches gets the same report to the bit.
#[derive(Clone, Debug)]
pub struct FairRun {
    opts: FairOptions,
    studies: Vec<Plan>,
    study_outs: Vec<StudyOutput>,
    tuners: Vec<super::Tuner>,
    tunes: Vec<TuneOutput>,
    runs_done: u64,
    runs_total: u64,
    pending: Option<usize>,
    report: Option<FairReport>,
}

impl FairRun {
    /// Checks the options (every controller's tune spec and the studies)
    /// against a cap of `max_runs` runs per tune.
    pub fn new(opts: FairOptions, max_runs: u64) -> Result<FairRun, ConfigError> {
        if opts.worlds < 1 || opts.worlds > MAX_TRAIN_WORLDS {
            return Err(ConfigError::invalid(
                "worlds",
                opts.worlds,
                format!("must be a whole number of training worlds from 1 to {MAX_TRAIN_WORLDS}"),
            ));
        }
        let studies: Vec<Plan> = paper_gain_studies(&opts)
            .into_iter()
            .map(|s| s.plan(max_runs))
            .collect::<Result<_, _>>()?;
        let tuners = specs(&opts)?
            .into_iter()
            .map(|s| super::Tuner::new(s, max_runs))
            .collect::<Result<Vec<_>, _>>()?;
        let runs_total = tuners.iter().map(|t| t.progress().runs_total).sum::<u64>()
            + studies.iter().map(Plan::len).sum::<u64>();
        Ok(FairRun {
            opts,
            studies,
            study_outs: Vec::new(),
            tuners,
            tunes: Vec::new(),
            runs_done: 0,
            runs_total,
            pending: None,
            report: None,
        })
    }

    /// (runs done, runs in all).
    pub fn progress(&self) -> (u64, u64) {
        (self.runs_done, self.runs_total)
    }

    /// The next batch, or `None` when the report is ready. Asking again
    /// before [`FairRun::tell`] gives the same batch.
    pub fn ask(&mut self) -> Result<Option<FairBatch>, ConfigError> {
        let k = self.study_outs.len();
        if let Some(plan) = self.studies.get(k) {
            let jobs = (0..plan.len())
                .map(|i| plan.config(i))
                .collect::<Result<Vec<_>, _>>()?;
            return Ok(Some(FairBatch {
                stage: FairStage::PaperGains {
                    scenario: plan.study().scenario.clone(),
                },
                jobs,
            }));
        }
        while let Some(t) = self.tuners.get_mut(self.tunes.len()) {
            if let Some(b) = t.ask()? {
                self.pending = Some(self.tunes.len());
                return Ok(Some(FairBatch {
                    stage: FairStage::Tune {
                        controller: t.spec().controller.clone(),
                        batch: b.kind,
                    },
                    jobs: b.jobs,
                }));
            }
            self.tunes.push(t.output()?);
        }
        if self.report.is_none() {
            self.report = Some(report(&self.opts, &self.tunes, &self.study_outs)?);
        }
        Ok(None)
    }

    /// Hands back the outcomes of the batch [`FairRun::ask`] gave, in its order.
    pub fn tell(&mut self, outcomes: Vec<super::Outcome>) -> Result<(), ConfigError> {
        let n = outcomes.len() as u64;
        if let Some(plan) = self.studies.get(self.study_outs.len()) {
            if n != plan.len() {
                return Err(ConfigError::invalid(
                    "outcomes",
                    format!("{n} outcomes"),
                    format!("the batch has {} runs", plan.len()),
                ));
            }
            let rows = outcomes
                .into_iter()
                .enumerate()
                .map(|(i, o)| plan.row(i as u64, o.metrics, o.diverged))
                .collect::<Result<Vec<_>, _>>()?;
            self.study_outs.push(plan.output(rows, None)?);
        } else {
            let k = self
                .pending
                .take()
                .filter(|&k| k == self.tunes.len())
                .ok_or_else(|| {
                    ConfigError::invalid("tell", "outcomes", "no batch is waiting: ask first")
                })?;
            if let Err(e) = self.tuners[k].tell(outcomes) {
                self.pending = Some(k);
                return Err(e);
            }
        }
        self.runs_done += n;
        Ok(())
    }

    /// The report, once [`FairRun::ask`] has given `None`.
    pub fn output(&self) -> Result<FairReport, ConfigError> {
        self.report.clone().ok_or_else(|| {
            ConfigError::invalid(
                "fair",
                format!("{} of {} runs", self.runs_done, self.runs_total),
                "is not finished: ask and tell until ask gives nothing",
            )
        })
    }
}

/// Runs the whole comparison, each batch of configs through `run` (as
/// [`super::run`]), calling `progress` with (runs done, runs in all).
pub fn run(
    opts: &FairOptions,
    max_runs: u64,
    mut run: impl FnMut(&[crate::sim::SimConfig]) -> Result<Vec<super::Outcome>, ConfigError>,
    mut progress: impl FnMut(u64, u64),
) -> Result<FairReport, ConfigError> {
    let mut f = FairRun::new(opts.clone(), max_runs)?;
    while let Some(batch) = f.ask()? {
        f.tell(run(&batch.jobs)?)?;
        let (done, total) = f.progress();
        progress(done, total);
    }
    f.output()
}
