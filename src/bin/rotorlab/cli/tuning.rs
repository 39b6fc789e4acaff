//! `rotorlab tune` and `rotorlab fair`: the tuner on a thread pool.

use super::{emit, pretty, Fail};
use clap::{Args, ValueEnum};
use rayon::prelude::*;
use rotorlab::tune::{self, Outcome, Progress, TuneOutput, TuneSpec, CLI_MAX_RUNS};
use rotorlab::SimConfig;
use std::io::IsTerminal;

#[derive(Clone, Copy, ValueEnum)]
pub(super) enum TuneFormat {
    /// The spec, the best values, every evaluation, the tests and the best config.
    Json,
    /// The best values, the convergence and the tests, for people.
    Text,
}

#[derive(Args)]
pub(super) struct TuneArgs {
    /// The tune spec (JSON, docs/fair.md §1).
    #[arg(value_name = "SPEC.json")]
    spec: std::path::PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value = "json")]
    format: TuneFormat,
    /// Write to this file instead of stdout.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Threads to run on (default: one per core); the result is the same on any number.
    #[arg(long)]
    threads: Option<usize>,
}

/// A rayon pool of `threads` (default one per core).
pub(super) fn pool(threads: Option<usize>) -> Result<rayon::ThreadPool, Fail> {
    let threads = match threads {
        Some(0) => return Err(Fail(2, "--threads = 0: must be at least 1".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| Fail(1, format!("cannot start {threads} threads: {e}")))
}

/// A progress bar on stderr when it is a terminal (hidden otherwise).
pub(super) fn bar(len: u64, what: &str) -> indicatif::ProgressBar {
    if !std::io::stderr().is_terminal() {
        return indicatif::ProgressBar::hidden();
    }
    let style = indicatif::ProgressStyle::with_template(&format!(
        "{{bar:40}} {{pos}}/{{len}} runs ({what}{{msg}}), {{elapsed}} elapsed, about {{eta}} to go"
    ))
    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
    indicatif::ProgressBar::new(len).with_style(style)
}

/// Runs a batch of configs on the pool: one outcome per config, in order.
pub(super) fn run_batch(
    pool: &rayon::ThreadPool,
    jobs: &[SimConfig],
    bar: &indicatif::ProgressBar,
) -> Result<Vec<Outcome>, rotorlab::ConfigError> {
    pool.install(|| {
        jobs.par_iter()
            .map(|c| {
                let r = tune::run_one(c);
                bar.inc(1);
                r
            })
            .collect()
    })
}

/// Runs a tune on the pool, with the bar.
pub(super) fn tune_on(
    pool: &rayon::ThreadPool,
    tuner: tune::Tuner,
    bar: &indicatif::ProgressBar,
) -> Result<TuneOutput, rotorlab::ConfigError> {
    tuner.run_to_end(
        |jobs| run_batch(pool, jobs, bar),
        |p: Progress| {
            bar.set_message(format!(", {}/{} evaluations", p.evals_done, p.budget));
        },
    )
}

pub(super) fn cmd_tune(a: TuneArgs) -> Result<(), Fail> {
    let shown = a.spec.display();
    let text = std::fs::read_to_string(&a.spec)
        .map_err(|e| Fail(2, format!("{shown}: cannot read: {e}")))?;
    let in_spec = |e: rotorlab::ConfigError| Fail(2, format!("{shown}: {e}"));
    let spec = TuneSpec::from_json(&text).map_err(in_spec)?;
    // Checked before the pool starts; its size is the bar's length.
    let tuner = tune::Tuner::new(spec, CLI_MAX_RUNS).map_err(in_spec)?;
    let pool = pool(a.threads)?;
    let bar = bar(tuner.progress().runs_total, "tune");
    let out = tune_on(&pool, tuner, &bar).map_err(in_spec)?;
    bar.finish_and_clear();
    let text = match a.format {
        TuneFormat::Json => pretty(&out),
        TuneFormat::Text => tune::text(&out),
    };
    emit(a.out.as_deref(), &text)
}

#[derive(Clone, Copy, ValueEnum)]
pub(super) enum FairFormat {
    /// The whole report: options, objective, worlds, every entry, the lesson.
    Json,
    /// The tables, aligned, and the lesson.
    Text,
    /// The tables and the lesson as Markdown.
    Markdown,
}

#[derive(Args)]
pub(super) struct FairArgs {
    /// Objective evaluations per controller (the same for every controller).
    #[arg(long, default_value_t = tune::fair::DEFAULT_BUDGET)]
    budget: u64,
    /// Seed of the tuners' sampling.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Training worlds per evaluation (the same for every controller).
    #[arg(long, default_value_t = tune::fair::TRAIN_WORLDS)]
    worlds: u64,
    /// A setting for every controller and world, over the protocol's own, e.g.
    /// --set cascade.attitude_ref_derivative=backward (repeatable; VALUE is JSON, or text).
    #[arg(long = "set", value_name = "PATH=VALUE")]
    set: Vec<String>,
    /// Output format.
    #[arg(long, value_enum, default_value = "text")]
    format: FairFormat,
    /// Write to this file instead of stdout.
    #[arg(long)]
    out: Option<std::path::PathBuf>,
    /// Threads to run on (default: one per core); the result is the same on any number.
    #[arg(long)]
    threads: Option<usize>,
    /// Print a report saved before (`--format json`, e.g. the page's web/data/fair.json)
    /// in the chosen format instead of running the comparison.
    #[arg(long, value_name = "REPORT.json", conflicts_with_all = ["budget", "seed", "worlds", "set", "threads"])]
    report: Option<std::path::PathBuf>,
}

/// Markdown tables with their columns padded to a common width.
fn aligned(md: &str) -> String {
    let mut out = String::new();
    let lines: Vec<&str> = md.lines().collect();
    let mut i = 0;
    while i < lines.len() {
        if !lines[i].starts_with('|') {
            out.push_str(lines[i].trim_start_matches("# "));
            out.push('\n');
            i += 1;
            continue;
        }
        let block: Vec<Vec<String>> = lines[i..]
            .iter()
            .take_while(|l| l.starts_with('|'))
            .filter(|l| !l.starts_with("|---"))
            .map(|l| {
                l.trim_matches('|')
                    .split('|')
                    .map(|c| c.trim().to_string())
                    .collect()
            })
            .collect();
        i += lines[i..].iter().take_while(|l| l.starts_with('|')).count();
        let cols = block.iter().map(Vec::len).max().unwrap_or(0);
        let width: Vec<usize> = (0..cols)
            .map(|c| {
                block
                    .iter()
                    .filter_map(|r| r.get(c))
                    .map(|s| s.chars().count())
                    .max()
                    .unwrap_or(0)
            })
            .collect();
        for row in &block {
            let cells: Vec<String> = row
                .iter()
                .zip(&width)
                .map(|(s, w)| format!("{s}{}", " ".repeat(w - s.chars().count())))
                .collect();
            out.push_str(cells.join("  ").trim_end());
            out.push('\n');
        }
    }
    out
}

pub(super) fn cmd_fair(a: FairArgs) -> Result<(), Fail> {
    let report = match &a.report {
        Some(path) => {
            let shown = path.display();
            let text = std::fs::read_to_string(path)
                .map_err(|e| Fail(2, format!("{shown}: cannot read: {e}")))?;
            serde_json::from_str(&text).map_err(|e| {
                Fail(
                    2,
                    format!("{shown}: not the JSON report of `rotorlab fair`: {e}"),
                )
            })?
        }
        None => run_fair(&a)?,
    };
    let md = tune::fair::markdown(&report);
    let text = match a.format {
        FairFormat::Json => pretty(&report),
        FairFormat::Markdown => md,
        FairFormat::Text => aligned(&md),
    };
    emit(a.out.as_deref(), &text)
}

fn run_fair(a: &FairArgs) -> Result<tune::fair::FairReport, Fail> {
    let mut set = serde_json::Map::new();
    for item in &a.set {
        let Some((path, value)) = item.split_once('=') else {
            return Err(Fail(2, format!("--set {item}: expected PATH=VALUE, e.g. --set cascade.attitude_ref_derivative=backward")));
        };
        let v = serde_json::from_str(value.trim())
            .unwrap_or_else(|_| serde_json::Value::from(value.trim()));
        set.insert(path.trim().to_string(), v);
    }
    let opts = tune::fair::FairOptions {
        budget: a.budget,
        seed: a.seed,
        worlds: a.worlds,
        set,
    };
    let pool = pool(a.threads)?;
    let bar = bar(0, "fair");
    let report = tune::fair::run(
        &opts,
        CLI_MAX_RUNS,
        |jobs| run_batch(&pool, jobs, &bar),
        |done, total| {
            bar.set_length(total);
            bar.set_position(done);
        },
    )
    .map_err(|e| Fail(2, format!("fair: {e}")))?;
    bar.finish_and_clear();
    Ok(report)
}
