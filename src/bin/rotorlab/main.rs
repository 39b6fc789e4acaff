//! `rotorlab`: the command line for researchers. Reproduces the paper's tables,
//! runs one configured simulation or a whole study (sweeps, Monte Carlo),
//! prints effective configs and the catalogue.
//! Bad input exits with status 2 and a message naming the field, the value and
//! what is allowed.

#[cfg(target_arch = "wasm32")]
fn main() {}

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

#[cfg(not(target_arch = "wasm32"))]
mod cli {
    mod tuning;
    use clap::{Args, Parser, Subcommand, ValueEnum};
    use rayon::prelude::*;
    use rotorlab::reproduce::{reproduce, Cell, IaeTable, Reproduction};
    use rotorlab::scenarios::{self, CONTROLLERS, SCENARIOS};
    use rotorlab::sim::config::{DT_RANGE, MAX_DURATION, MAX_STEPS, MAX_TRACE_ROWS};
    use rotorlab::study::{merge, Row, Shard, Study, StudyOutput, CLI_MAX_RUNS};
    use rotorlab::{simulate, SimConfig};
    use std::io::{IsTerminal, Write};
    use std::process::ExitCode;

    #[derive(Parser)]
    #[command(
        name = "rotorlab",
        version,
        about = "Zhou & Tian's adaptive DSC quadrotor controller, its baselines and the paper's experiments"
    )]
    struct Cli {
        #[command(subcommand)]
        cmd: Cmd,
    }

    #[derive(Subcommand)]
    enum Cmd {
        /// Print Tables 3 and 4 and the saturation experiment beside the paper's numbers.
        Reproduce {
            /// Print JSON instead of tables.
            #[arg(long)]
            json: bool,
        },
        /// Run one simulation and print its metrics (and trace).
        Run(RunArgs),
        /// Print the full effective config (every default filled in) for editing and --config.
        Config(Select),
        /// List the catalogue of scenarios and controllers (--json: the whole catalogue:
        /// presets, tunable gains, axes, inputs, trace columns and caps).
        Scenarios {
            /// Print JSON.
            #[arg(long)]
            json: bool,
        },
        /// Run a study (a sweep and/or Monte Carlo, docs/studies.md §6) from a JSON spec,
        /// metrics only, on a thread pool; `study merge` joins the outputs of its shards.
        Study(StudyCmd),
        /// Tune a controller's parameters with CMA-ES on training worlds from a JSON spec
        /// (docs/fair.md §1) and test the best values on held-out worlds.
        Tune(tuning::TuneArgs),
        /// Tune every controller with the same budget, objective, range rule and training
        /// worlds, judge them on held-out worlds and D and E, and say whether the paper's
        /// ranking holds (docs/fair.md §3).
        Fair(tuning::FairArgs),
        /// List the trace columns: name, unit and meaning.
        Columns {
            /// Print a Markdown table (as in docs/columns.md).
            #[arg(long, conflicts_with = "json")]
            markdown: bool,
            /// Print JSON.
            #[arg(long)]
            json: bool,
        },
    }

    #[derive(Args)]
    struct Select {
        /// Scenario id from the catalogue (`rotorlab scenarios` lists them: A–C from the paper, D–G beyond it).
        #[arg(long, short, default_value = "B")]
        scenario: String,
        /// Controller preset id from the catalogue (`rotorlab scenarios` lists them).
        #[arg(long, short, default_value = "proposed")]
        controller: String,
        /// A config JSON file; its fields override the selected scenario's (omitted fields keep it).
        #[arg(long)]
        config: Option<std::path::PathBuf>,
        /// Override one field by its dotted path, e.g. --set controller.proposed.gains.z.k1=2 (repeatable).
        #[arg(long = "set", value_name = "PATH=VALUE")]
        set: Vec<String>,
    }

    #[derive(Clone, Copy, ValueEnum)]
    enum Format {
        /// Human-readable metrics.
        Summary,
        /// Metrics, divergence and trace columns as JSON.
        Json,
        /// The trace as CSV (metrics go to stderr).
        Csv,
    }

    #[derive(Args)]
    struct RunArgs {
        #[command(flatten)]
        select: Select,
        /// Output format.
        #[arg(long, value_enum, default_value = "summary")]
        format: Format,
        /// Write to this file instead of stdout.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Comma-separated trace columns to keep (default all; "none" for metrics only).
        #[arg(long)]
        columns: Option<String>,
        /// Observe the run for the theory (sets theory.record = true): adds the
        /// Eq. 42 stability report (JSON `stability`, a table in the summary),
        /// the share outside the network's reach and the Lyapunov columns.
        #[arg(long)]
        theory: bool,
    }

    #[derive(Clone, Copy, ValueEnum)]
    enum StudyFormat {
        /// The spec, the expansion, every row and the summary.
        Json,
        /// One line per run: position, drawn values and every metric.
        Csv,
    }

    #[derive(Args)]
    #[command(args_conflicts_with_subcommands = true, subcommand_negates_reqs = true)]
    struct StudyCmd {
        #[command(subcommand)]
        merge: Option<StudySub>,
        #[command(flatten)]
        run: StudyArgs,
    }

    #[derive(Subcommand)]
    enum StudySub {
        /// Join the JSON outputs of every shard of one study (`--shard I/N`, each I once)
        /// into the output of the whole study, summary included.
        Merge(MergeArgs),
    }

    #[derive(Args)]
    struct StudyArgs {
        /// The study spec (JSON).
        #[arg(required = true, value_name = "SPEC.json")]
        spec: Option<std::path::PathBuf>,
        /// Output format (a shard to merge later must be JSON).
        #[arg(long, value_enum, default_value = "json")]
        format: StudyFormat,
        /// Write to this file instead of stdout.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
        /// Threads to run on (default: one per core).
        #[arg(long)]
        threads: Option<usize>,
        /// Run only the indices with index mod N = I (e.g. 0/4), for a job array; merge the outputs.
        #[arg(long, value_name = "I/N")]
        shard: Option<String>,
    }

    #[derive(Args)]
    struct MergeArgs {
        /// The JSON outputs of the shards.
        #[arg(required = true, value_name = "FILES")]
        files: Vec<std::path::PathBuf>,
        /// Output format.
        #[arg(long, value_enum, default_value = "json")]
        format: StudyFormat,
        /// Write to this file instead of stdout.
        #[arg(long)]
        out: Option<std::path::PathBuf>,
    }

    /// A failure with its exit status.
    struct Fail(u8, String);

    impl From<rotorlab::ConfigError> for Fail {
        fn from(e: rotorlab::ConfigError) -> Self {
            Fail(2, e.to_string())
        }
    }

    pub fn main() -> ExitCode {
        let cli = Cli::parse();
        let r = match cli.cmd {
            Cmd::Reproduce { json } => cmd_reproduce(json),
            Cmd::Run(a) => cmd_run(a),
            Cmd::Config(s) => effective(&s).and_then(|c| {
                rotorlab::sim::validate(&c)?;
                emit(None, &pretty(&c.to_value()))
            }),
            Cmd::Scenarios { json } => cmd_scenarios(json),
            Cmd::Columns { markdown, json } => cmd_columns(markdown, json),
            Cmd::Study(StudyCmd {
                merge: Some(StudySub::Merge(m)),
                ..
            }) => cmd_study_merge(m),
            Cmd::Study(StudyCmd { run, .. }) => cmd_study(run),
            Cmd::Tune(a) => tuning::cmd_tune(a),
            Cmd::Fair(a) => tuning::cmd_fair(a),
        };
        match r {
            Ok(()) => ExitCode::SUCCESS,
            Err(Fail(code, msg)) => {
                eprintln!("error: {msg}");
                ExitCode::from(code)
            }
        }
    }

    fn pretty(v: &impl serde::Serialize) -> String {
        serde_json::to_string_pretty(v).unwrap_or_default() + "\n"
    }

    fn emit(out: Option<&std::path::Path>, text: &str) -> Result<(), Fail> {
        match out {
            Some(p) => std::fs::write(p, text)
                .map_err(|e| Fail(1, format!("cannot write {}: {e}", p.display()))),
            None => {
                let mut o = std::io::stdout().lock();
                // A closed pipe (`| head`) is not an error worth a message.
                let _ = o.write_all(text.as_bytes()).and_then(|_| o.flush());
                Ok(())
            }
        }
    }

    /// Scenario + controller, then --config, then each --set, in that order.
    /// Not validated here: `simulate` validates once, `config` explicitly.
    fn effective(s: &Select) -> Result<SimConfig, Fail> {
        let mut cfg = scenarios::config(&s.scenario, &s.controller)?;
        if let Some(path) = &s.config {
            let text = std::fs::read_to_string(path)
                .map_err(|e| Fail(2, format!("--config {}: cannot read: {e}", path.display())))?;
            cfg = SimConfig::from_json_over(&cfg, &text)
                .map_err(|e| Fail(2, format!("--config {}: {e}", path.display())))?;
        }
        for item in &s.set {
            let Some((path, value)) = item.split_once('=') else {
                return Err(Fail(
                    2,
                    format!("--set {item}: expected PATH=VALUE, e.g. --set dt=0.0005"),
                ));
            };
            cfg = cfg
                .with_set(path.trim(), value.trim())
                .map_err(|e| Fail(2, format!("--set {item}: {e}")))?;
        }
        Ok(cfg)
    }

    fn cmd_run(a: RunArgs) -> Result<(), Fail> {
        let mut cfg = effective(&a.select)?;
        cfg.theory.record |= a.theory;
        let mut run = simulate(&cfg)?;
        // Of the whole trace, before --columns keeps some of it.
        let digests = Digests::of(&run);
        // The Eq. 42 report, for the proposed controller with theory.record on.
        let stability = rotorlab::sim::stability(&cfg, &run).ok();
        if let Some(cols) = &a.columns {
            let keep: Vec<&str> = cols
                .split(',')
                .map(str::trim)
                .filter(|c| !c.is_empty() && *c != "none")
                .collect();
            let names = run.trace.names().to_vec();
            if let Some(bad) = keep.iter().find(|k| !names.iter().any(|n| n == *k)) {
                return Err(Fail(
                    2,
                    format!(
                        "--columns: unknown column '{bad}'; known: {}",
                        names.join(", ")
                    ),
                ));
            }
            run.trace.retain(|n| keep.contains(&n));
        }
        if let Some(d) = &run.diverged {
            eprintln!(
                "warning: the run diverged at t = {:.3} s (step {}): {}",
                d.t, d.step, d.reason
            );
        }
        let text = match a.format {
            Format::Json => {
                let mut v = serde_json::to_value(&run).unwrap_or_default();
                if let Some(m) = v.as_object_mut() {
                    m.insert("scenario".into(), a.select.scenario.clone().into());
                    m.insert("controller".into(), a.select.controller.clone().into());
                    m.insert("digest".into(), digests.run.clone().into());
                    m.insert("legacy_digest".into(), digests.legacy.clone().into());
                    let columns = digests
                        .columns
                        .iter()
                        .map(|(n, d)| (n.clone(), d.clone().into()));
                    m.insert(
                        "column_digests".into(),
                        serde_json::Value::Object(columns.collect()),
                    );
                    if let Some(st) = &stability {
                        m.insert(
                            "stability".into(),
                            serde_json::to_value(st).unwrap_or_default(),
                        );
                    }
                }
                pretty(&v)
            }
            Format::Csv => {
                eprintln!("{}", summary_line(&run));
                run.trace.to_csv()
            }
            Format::Summary => summary(&a.select, &run, &digests, stability.as_ref()),
        };
        emit(a.out.as_deref(), &text)
    }

    fn study_text(out: &StudyOutput, format: StudyFormat) -> String {
        match format {
            StudyFormat::Json => pretty(out),
            StudyFormat::Csv => out.rows_csv(),
        }
    }

    fn cmd_study(a: StudyArgs) -> Result<(), Fail> {
        let Some(path) = a.spec else {
            return Err(Fail(
                2,
                "study: give a SPEC.json (or `study merge FILES…`)".into(),
            ));
        };
        let shown = path.display();
        let text = std::fs::read_to_string(&path)
            .map_err(|e| Fail(2, format!("{shown}: cannot read: {e}")))?;
        let in_spec = |e: rotorlab::ConfigError| Fail(2, format!("{shown}: {e}"));
        let plan = Study::from_json(&text)
            .and_then(|s| s.plan(CLI_MAX_RUNS))
            .map_err(in_spec)?;
        let shard = a
            .shard
            .as_deref()
            .map(Shard::parse)
            .transpose()?
            .filter(|s| s.count > 1);
        let threads = match a.threads {
            Some(0) => return Err(Fail(2, "--threads = 0: must be at least 1".into())),
            Some(n) => n,
            None => std::thread::available_parallelism().map_or(1, |n| n.get()),
        };
        let indices: Vec<u64> = shard
            .unwrap_or(Shard { index: 0, count: 1 })
            .indices(plan.len())
            .collect();
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Fail(1, format!("cannot start {threads} threads: {e}")))?;
        let bar = if std::io::stderr().is_terminal() {
            let style = indicatif::ProgressStyle::with_template(
                "{bar:40} {pos}/{len} runs, {elapsed} elapsed, about {eta} to go",
            )
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
            indicatif::ProgressBar::new(indices.len() as u64).with_style(style)
        } else {
            indicatif::ProgressBar::hidden()
        };
        let rows: Result<Vec<Row>, _> = pool.install(|| {
            indices
                .par_iter()
                .map(|&i| {
                    let r = plan.run(i);
                    bar.inc(1);
                    r
                })
                .collect()
        });
        bar.finish_and_clear();
        let out = plan.output(rows.map_err(in_spec)?, shard)?;
        let diverged = out.rows.iter().filter(|r| r.diverged.is_some()).count();
        if diverged > 0 {
            eprintln!(
                "warning: {diverged} of {} runs diverged (their rows say when and why)",
                out.rows.len()
            );
        }
        emit(a.out.as_deref(), &study_text(&out, a.format))
    }

    fn cmd_study_merge(a: MergeArgs) -> Result<(), Fail> {
        let mut parts = Vec::new();
        for path in &a.files {
            let shown = path.display();
            let text = std::fs::read_to_string(path)
                .map_err(|e| Fail(2, format!("{shown}: cannot read: {e}")))?;
            let part: StudyOutput = serde_json::from_str(&text).map_err(|e| {
                Fail(
                    2,
                    format!("{shown}: not the JSON output of `rotorlab study`: {e}"),
                )
            })?;
            parts.push(part);
        }
        let out = merge(parts, CLI_MAX_RUNS).map_err(|e| Fail(2, format!("merge: {e}")))?;
        emit(a.out.as_deref(), &study_text(&out, a.format))
    }

    fn summary_line(run: &rotorlab::RunResult) -> String {
        let i = &run.metrics.iae;
        format!(
            "IAE x {} y {} z {} phi {} theta {} psi {}",
            i.x, i.y, i.z, i.phi, i.theta, i.psi
        )
    }

    fn opt(v: Option<f64>, prec: usize) -> String {
        v.map_or("—".into(), |v| format!("{v:.prec$}"))
    }

    /// The Eq. 42 report as a short table: one row per loop.
    fn stability_table(st: &rotorlab::sim::Stability) -> String {
        let mut o = format!(
            "\nEq. 42 guarantee (ε {}; Q, bound: estimates with θ* ≈ θ̂(T), σM = max |Δ − Δ̂| over t ≥ T/2)\n",
            match st.epsilon_mode {
                rotorlab::sim::theory::Epsilon::Auto => "auto".to_string(),
                rotorlab::sim::theory::Epsilon::Set(e) => format!("= {e}"),
            }
        );
        o += &format!(
            "{:<6} {:>10} {:>8} {:>11} {:>10} {:>10} {:>11} {:>11} {:>9}\n",
            "loop", "r*", "binds", "1/(2r*) s", "M", "ε", "Q", "|z1| ≤", "outside"
        );
        for (name, l) in st.loops.iter() {
            o += &format!(
                "{name:<6} {:>10.4} {:>8} {:>11} {:>10.4} {:>10} {:>11} {:>11} {:>8.1}%\n",
                l.r_star,
                l.binding,
                opt(l.time_constant, 1),
                l.m,
                opt(l.epsilon, 4),
                opt(l.q_estimate, 4),
                opt(l.z1_bound_estimate, 4),
                100.0 * l.outside_reach
            );
        }
        for (name, l) in st.loops.iter().filter(|(_, l)| !l.guaranteed) {
            o += &format!(
                "No guarantee on {name}: r* ≤ 0, the theorem says nothing for these gains (the {} condition fails).\n",
                l.binding
            );
        }
        o += "Note: k > ½ + r is the printed condition; bounding z2·λ in Eq. 41 would need k > 1 + r.\n";
        o
    }

    /// A run's digests, taken before `--columns` trims its trace.
    struct Digests {
        /// The run digest (time, state, references, inputs, final state).
        run: String,
        /// The digest in the format before per-column digests.
        legacy: String,
        /// Each column's digest, in trace order.
        columns: Vec<(String, String)>,
    }

    impl Digests {
        fn of(run: &rotorlab::RunResult) -> Self {
            Self {
                run: run.digest(),
                legacy: run.legacy_digest(),
                columns: run.column_digests(),
            }
        }
    }

    fn summary(
        s: &Select,
        run: &rotorlab::RunResult,
        digests: &Digests,
        stability: Option<&rotorlab::sim::Stability>,
    ) -> String {
        let m = &run.metrics;
        let mut o = format!(
            "scenario {} · controller {} · {} steps · digest {} (legacy {})\n\n",
            s.scenario, s.controller, m.steps, digests.run, digests.legacy
        );
        o += &format!(
            "{:<6} {:>14} {:>14} {:>14} {:>14}\n",
            "DoF", "IAE", "ISE", "ITAE", "RMS"
        );
        for ((((name, iae), (_, ise)), (_, itae)), (_, rms)) in m
            .iae
            .iter()
            .zip(m.ise.iter())
            .zip(m.itae.iter())
            .zip(m.rms.iter())
        {
            o += &format!("{name:<6} {iae:>14.6} {ise:>14.6} {itae:>14.6} {rms:>14.6}\n");
        }
        o += &format!(
            "\n{:<6} {:>14} {:>14} {:>14}\n",
            "input", "peak |cmd|", "peak |applied|", "saturated (s)"
        );
        let rows = [
            ("U1", m.peak_cmd.u1, m.peak_applied.u1, m.time_saturated.u1),
            ("U2", m.peak_cmd.u2, m.peak_applied.u2, m.time_saturated.u2),
            ("U3", m.peak_cmd.u3, m.peak_applied.u3, m.time_saturated.u3),
            ("U4", m.peak_cmd.u4, m.peak_applied.u4, m.time_saturated.u4),
            ("Ux", m.peak_cmd.ux, m.peak_applied.ux, m.time_saturated.ux),
            ("Uy", m.peak_cmd.uy, m.peak_applied.uy, m.time_saturated.uy),
        ];
        for (n, c, a, t) in rows {
            o += &format!("{n:<6} {c:>14.4} {a:>14.4} {t:>14.3}\n");
        }
        if let Some(e) = &m.rbf_error_rms {
            o += "\nRBF estimate error, RMS of Δ̂ − Δ:";
            for (n, v) in e.iter() {
                o += &format!(" {n} {v:.4}");
            }
            o += "\n";
        }
        if let Some(st) = stability {
            o += &stability_table(st);
        }
        match &run.diverged {
            Some(d) => {
                o += &format!(
                    "\nDIVERGED at t = {:.3} s (step {}): {}\n",
                    d.t, d.step, d.reason
                )
            }
            None => o += "\nno divergence\n",
        }
        o
    }

    fn pct(x: f64) -> String {
        format!("{:+.1}%", 100.0 * x)
    }

    fn cell(c: &Cell) -> String {
        match (c.paper, c.paper_rel_diff) {
            (Some(p), Some(d)) => format!("{:.4} ({p}, {})", c.rotorlab, pct(d)),
            _ => format!("{:.4} (—)", c.rotorlab),
        }
    }

    fn print_table(t: &IaeTable) -> String {
        let w = 24;
        let mut o = format!(
            "{} — IAE, scenario {}: rotorlab (paper, rotorlab vs paper)\n",
            t.name, t.scenario
        );
        o += &format!("{:<6}", "DoF");
        for l in &t.labels {
            o += &format!("{l:>w$}");
        }
        o += "\n";
        let mut worst: f64 = 0.0;
        for r in &t.rows {
            o += &format!("{:<6}", r.dof);
            for c in &r.cells {
                o += &format!("{:>w$}", cell(c));
                worst = worst.max(c.independent_rel_diff.abs());
            }
            o += "\n";
        }
        o += &format!(
            "largest difference from the independent implementation (docs/model.md §8): {:.3}%\n\n",
            100.0 * worst
        );
        o
    }

    fn print_reproduction(r: &Reproduction) -> String {
        let mut o = String::from(
            "rotorlab reproduce: Zhou & Tian's experiments, T = 30 s, dt = 1e-3, spec defaults\n\
             (the paper's value in brackets; docs/model.md §8 holds an independent implementation's numbers)\n\n",
        );
        o += &print_table(&r.table3);
        o += &print_table(&r.table4);
        o += "Saturation experiment (scenario C, zd = 9 + 0.1t): peak U1, N — rotorlab (independent)\n";
        o += &format!(
            "{:<50} {:>20} {:>20} {:>12}\n",
            "variant", "commanded", "applied", "saturated"
        );
        for s in &r.saturation {
            o += &format!(
                "{:<50} {:>20} {:>20} {:>11.3}s\n",
                s.label,
                format!(
                    "{:.2} ({})",
                    s.u1_cmd_peak.rotorlab, s.u1_cmd_peak.independent
                ),
                format!(
                    "{:.2} ({})",
                    s.u1_applied_peak.rotorlab, s.u1_applied_peak.independent
                ),
                s.u1_time_saturated
            );
        }
        o += "The paper gives no number here, only that U1 exceeds 107 N without the module (Fig. 9) and stays within it with it (Fig. 10).\n\n";
        o += "Saturation that lasts (scenario G, beyond the paper: C with U1 ≤ 8 N) — rotorlab (independent, theory.md §4)\n";
        o += &format!(
            "{:<42} {:>18} {:>10} {:>16} {:>10} {:>10} {:>12}\n",
            "anti-saturation",
            "peak U1 cmd, N",
            "sat., s",
            "z IAE",
            "overshoot",
            "recovery",
            "Δ‖θ̂z‖ sat."
        );
        for w in &r.anti_windup {
            o += &format!(
                "{:<42} {:>18} {:>10.3} {:>16} {:>9.4}m {:>10} {:>12.4}\n",
                w.label,
                format!(
                    "{:.1} ({})",
                    w.u1_cmd_peak,
                    w.u1_cmd_peak_independent
                        .map_or("—".to_string(), |v| v.to_string())
                ),
                w.u1_time_saturated,
                format!("{:.4} ({})", w.z_iae.rotorlab, w.z_iae.independent),
                w.z_overshoot,
                w.recovery_time
                    .map_or("never".to_string(), |v| format!("{v:.2}s")),
                w.weight_growth
            );
        }
        o += "The law has no integrator to wind up (DSC's filter is a first-order lag, θ̂ leaks): the three fly alike; Eq. 27 changes mainly the commanded peak.\n\n";
        o += "The paper's claims, checked:\n";
        for c in &r.claims {
            o += &format!(
                "  [{}] {}\n",
                if c.holds { "holds" } else { "FAILS" },
                c.text
            );
        }
        o += "\nWhere the paper is wrong or silent (each is a config option):\n";
        for n in &r.notes {
            o += &format!("  - {} [{}]\n", n.text, n.option);
        }
        o
    }

    fn cmd_reproduce(json: bool) -> Result<(), Fail> {
        let r = reproduce()?;
        emit(
            None,
            &if json {
                pretty(&r)
            } else {
                print_reproduction(&r)
            },
        )
    }

    fn cmd_columns(markdown: bool, json: bool) -> Result<(), Fail> {
        let cols = rotorlab::sim::trace::columns();
        if json {
            return emit(None, &pretty(&cols));
        }
        let mut o = String::new();
        let meaning = |c: &rotorlab::sim::trace::ColumnInfo| match c.when {
            Some(w) => format!("{}; only when {w}", c.meaning),
            None => c.meaning.clone(),
        };
        if markdown {
            o += "| column | unit | meaning |\n|---|---|---|\n";
            for c in &cols {
                o += &format!("| `{}` | {} | {} |\n", c.name, c.unit, meaning(c));
            }
        } else {
            let w = cols.iter().map(|c| c.name.len()).max().unwrap_or(0);
            for c in &cols {
                o += &format!("{:<w$}  {:<7} {}\n", c.name, c.unit, meaning(c));
            }
        }
        emit(None, &o)
    }

    fn cmd_scenarios(json: bool) -> Result<(), Fail> {
        if json {
            return emit(None, &pretty(&scenarios::catalogue()));
        }
        let mut o = String::from("Scenarios (--scenario):\n");
        for s in &SCENARIOS {
            o += &format!(
                "  {}  {} [{}]\n     {}\n",
                s.id, s.title, s.paper, s.description
            );
        }
        o += "\nControllers (--controller):\n";
        for c in &CONTROLLERS {
            o += &format!("  {:<16} {}\n     gains: {}\n", c.id, c.label, c.gains_from);
        }
        o += &format!(
            "\nLimits: duration ≤ {MAX_DURATION} s, dt in [{}, {}] s, at most {MAX_STEPS} steps and {MAX_TRACE_ROWS} trace rows.\n",
            DT_RANGE.0, DT_RANGE.1
        );
        emit(None, &o)
    }
}
