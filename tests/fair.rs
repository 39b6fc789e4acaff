//! The fair comparison (docs/fair.md §3): the same protocol for every
//! controller, and a table whose columns are what they say they are. Runs a
//! small version (1.5-s worlds, 6 evaluations per controller).

use rotorlab::axes::Axis;
use rotorlab::scenarios::{self, CONTROLLERS};
use rotorlab::tune::fair::{self, FairOptions};
use rotorlab::tune::{self, CLI_MAX_RUNS};
use serde_json::json;

fn small() -> FairOptions {
    let mut set = serde_json::Map::new();
    set.insert("duration".into(), json!(1.5));
    FairOptions {
        budget: 6,
        seed: 0,
        worlds: fair::TRAIN_WORLDS,
        set,
    }
}

/// Every controller gets the same budget, worlds, tests and objective, and
/// its parameters follow the one range rule: each slider gain per loop group
/// (x = y, z, φ = θ, ψ), [start/10, start·10] on a log scale, starting at
/// the preset (PID: at PD's gains).
#[test]
fn one_protocol_for_every_controller() {
    let specs = fair::specs(&small()).expect("specs");
    assert_eq!(specs.len(), CONTROLLERS.len());
    for (s, c) in specs.iter().zip(CONTROLLERS.iter()) {
        assert_eq!(s.controller, c.id);
        assert_eq!(s.budget, 6);
        assert_eq!(s.worlds, specs[0].worlds);
        assert_eq!(s.test, specs[0].test);
        assert_eq!(s.objective, specs[0].objective);
        assert_eq!(s.set, specs[0].set);
        let cfg = scenarios::config("B", c.id).expect("catalogue").to_value();
        let sliders = c.kind.tuning().len() - usize::from(c.id == "proposed-no-rbf");
        assert_eq!(s.params.len(), 4 * sliders, "{}", c.id);
        let pd = scenarios::config("B", "pd").expect("catalogue").to_value();
        for p in &s.params {
            let ptr = format!("/{}", p.path.replace('.', "/"));
            let preset = cfg
                .pointer(&ptr)
                .and_then(|v| v.as_f64())
                .expect("a number");
            // PID starts from PD's gains with ki = 0.5 (position) or 5 (attitude);
            // every other controller from its preset.
            let start = match (c.id, p.path.rsplit('.').next()) {
                ("pid", Some("ki")) if p.path.contains(".x.") || p.path.contains(".z.") => 0.5,
                ("pid", Some("ki")) => 5.0,
                ("pid", _) => pd
                    .pointer(&ptr.replace("/pid/", "/pd/"))
                    .and_then(|v| v.as_f64())
                    .expect("PD's gain"),
                _ => preset,
            };
            assert_eq!(p.start, Some(start), "{}", p.path);
            assert!(p.log, "{}", p.path);
            assert_eq!(p.range, [start / 10.0, start * 10.0], "{}", p.path);
            assert!(
                !(c.id == "proposed-no-rbf" && p.path.ends_with(".gamma")),
                "Γ acts on nothing without the RBF"
            );
            let axis = p.path.split('.').nth(3).expect("axis");
            let want: &[&str] = match axis {
                "x" => &["y"],
                "phi" => &["theta"],
                _ => &[],
            };
            let tied: Vec<String> = want
                .iter()
                .map(|a| p.path.replace(&format!(".{axis}."), &format!(".{a}.")))
                .collect();
            assert_eq!(p.also, tied, "{}", p.path);
        }
    }
    // The objective: each DoF's IAE over the proposed controller's on B, plus time at the U1 limit.
    let reference =
        rotorlab::simulate(&scenarios::config("B", "proposed").expect("B")).expect("runs");
    for a in Axis::ALL {
        let w = specs[0].objective[&format!("iae.{}", a.id())];
        assert_eq!(w.to_bits(), (1.0 / reference.metrics.iae[a]).to_bits());
    }
    assert_eq!(
        specs[0].objective["time_saturated.u1"],
        fair::SATURATION_WEIGHT
    );
}

/// The table's columns are the paper's Table 4, the catalogue run with the
/// paper's gains, and the tunes' own outputs; the lesson ranks by the
/// numbers it prints.
#[test]
fn the_table_is_what_its_columns_say() {
    let opts = small();
    let report = fair::run(
        &opts,
        CLI_MAX_RUNS,
        |jobs| jobs.iter().map(tune::run_one).collect(),
        |_, _| {},
    )
    .expect("fair runs");
    assert_eq!(report.entries.len(), CONTROLLERS.len());
    for e in &report.entries {
        let nominal =
            rotorlab::simulate(&scenarios::config("B", &e.controller).expect("catalogue"))
                .expect("runs");
        for a in Axis::ALL {
            assert_eq!(
                e.paper[a],
                rotorlab::reproduce::paper_table4(&e.controller, a)
            );
            assert_eq!(
                e.paper_gains[a].map(f64::to_bits),
                Some(nominal.metrics.iae[a].to_bits())
            );
            assert_eq!(e.held_out[a].runs, fair::HELD_OUT);
            assert_eq!(e.d[a].runs, fair::HELD_OUT);
            assert_eq!(e.train[a].runs, fair::TRAIN_WORLDS);
        }
        assert_eq!(e.evaluations, 6);
    }
    assert!(
        report.entries.iter().any(|e| e.paper.x.is_none()),
        "PID has no Table 4 column"
    );
    // The tuned ranking line lists the controllers by their held-out objective.
    let mut by: Vec<_> = report
        .entries
        .iter()
        .map(|e| (e.objective_tuned.unwrap_or(f64::INFINITY), e.label.clone()))
        .collect();
    by.sort_by(|a, b| a.0.total_cmp(&b.0));
    let line = report
        .lesson
        .iter()
        .find(|l| l.starts_with("Tuned with the same budget"))
        .expect("ranking line");
    let positions: Vec<usize> = by
        .iter()
        .map(|(_, l)| line.find(&format!("{l} ")).expect("every controller named"))
        .collect();
    assert!(
        positions.windows(2).all(|w| w[0] < w[1]) || by.windows(2).any(|w| w[0].0 == w[1].0),
        "{line}"
    );
    assert!(
        report
            .lesson
            .iter()
            .any(|l| l.contains("the paper's ranking")),
        "{:?}",
        report.lesson
    );
    let md = fair::markdown(&report);
    for e in &report.entries {
        assert!(md.contains(&format!("| {} | x |", e.label)), "{}", e.label);
    }
}

/// The report the page ships is the default protocol's, of this version, and
/// `rotorlab fair --report` prints it in every format; a file that is no
/// report exits 2 with one line.
#[test]
fn the_shipped_report_is_the_default_protocols() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/web/data/fair.json");
    let text = std::fs::read_to_string(path).expect("web/data/fair.json");
    let report: fair::FairReport = serde_json::from_str(&text).expect("a fair report");
    assert_eq!(
        report.options,
        FairOptions::default(),
        "made with `rotorlab fair` and no option"
    );
    assert_eq!(report.version, rotorlab::VERSION);
    assert_eq!(report.objective, fair::objective().expect("objective"));
    let run = |args: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_rotorlab"))
            .args(args)
            .output()
            .expect("the binary runs")
    };
    let md = run(&["fair", "--report", path, "--format", "markdown"]);
    let md = String::from_utf8_lossy(&md.stdout);
    assert!(md.starts_with("# Is the comparison fair?"), "{md}");
    for e in &report.entries {
        assert!(md.contains(&format!("| {} | x |", e.label)));
    }
    let json = run(&["fair", "--report", path, "--format", "json"]);
    let again: fair::FairReport = serde_json::from_slice(&json.stdout).expect("json");
    assert_eq!(again, report);
    let bad = run(&[
        "fair",
        "--report",
        concat!(env!("CARGO_MANIFEST_DIR"), "/Cargo.toml"),
    ]);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("not the JSON report of `rotorlab fair`")
            && err.trim_end().lines().count() == 1,
        "{err}"
    );
}
