#![cfg(not(target_arch = "wasm32"))]
//! The `rotorlab` binary does what the library does and says so: `scenarios`
//! lists the catalogue, `config` prints a JSON config that `--config` reads
//! back unchanged, `run` prints metrics and a trace (JSON or CSV) equal to the
//! library's, `--set` overrides a field, bad input exits with status 2 and a
//! message naming the field (never a panic), and `reproduce` prints the tables
//! and the checked claims.

use rotorlab::sim::trace::column_names;
use rotorlab::{scenarios, simulate};
use serde_json::Value;
mod cli_support;
use cli_support::{rotorlab, TempFile};
use std::process::Output;

/// A command line written as one string, split at spaces (no argument here contains one).
fn words(line: &str) -> Vec<&str> {
    line.split_whitespace().collect()
}

fn stdout(o: &Output) -> String {
    String::from_utf8(o.stdout.clone()).expect("stdout is UTF-8")
}

fn stderr(o: &Output) -> String {
    String::from_utf8(o.stderr.clone()).expect("stderr is UTF-8")
}

/// Runs and expects success; returns stdout.
fn ok(args: &[&str]) -> String {
    let o = rotorlab(args);
    assert!(
        o.status.success(),
        "rotorlab {args:?} failed ({:?}): {}",
        o.status,
        stderr(&o)
    );
    stdout(&o)
}

fn json(args: &[&str]) -> Value {
    serde_json::from_str(&ok(args)).unwrap_or_else(|e| panic!("rotorlab {args:?}: {e}"))
}

/// Expects exit status 2, a message on stderr containing every fragment, nothing on stdout, and no panic.
fn fails(args: &[&str], fragments: &[&str]) {
    let o = rotorlab(args);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "rotorlab {args:?}: {err}");
    assert!(o.stdout.is_empty(), "rotorlab {args:?} printed to stdout");
    assert!(err.starts_with("error"), "rotorlab {args:?}: {err}");
    for f in fragments {
        assert!(err.contains(f), "rotorlab {args:?}: '{err}' lacks '{f}'");
    }
    for bad in ["panicked", "backtrace", "RUST_BACKTRACE"] {
        assert!(!err.contains(bad), "rotorlab {args:?} panicked: {err}");
    }
}

/// `scenarios` lists every scenario and controller id; `--json` parses with all of them.
#[test]
fn scenarios_lists_catalogue() {
    let text = ok(&["scenarios"]);
    for s in scenarios::SCENARIOS {
        assert!(text.contains(s.id) && text.contains(s.title), "{}", s.id);
    }
    for c in scenarios::CONTROLLERS {
        assert!(text.contains(c.id), "{}", c.id);
    }
    let v = json(&["scenarios", "--json"]);
    let ids = |k: &str| -> Vec<String> {
        v[k].as_array()
            .unwrap()
            .iter()
            .map(|x| x["id"].as_str().unwrap().to_string())
            .collect()
    };
    assert_eq!(ids("scenarios"), ["A", "B", "C", "D", "E", "F", "G"]);
    let beyond: Vec<bool> = v["scenarios"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["beyond_paper"].as_bool().unwrap())
        .collect();
    assert_eq!(beyond, [false, false, false, true, true, true, true]);
    assert!(text.contains("beyond the paper"));
    assert_eq!(ids("controllers").len(), scenarios::CONTROLLERS.len());
}

/// `config` prints the library's config, and reading it back with `--config` changes nothing.
#[test]
fn config_round_trips_through_file() {
    let text = ok(&["config", "--scenario", "C", "--controller", "pd"]);
    let v: Value = serde_json::from_str(&text).expect("config prints JSON");
    let lib = scenarios::config("C", "pd").unwrap();
    assert_eq!(v, lib.to_value());
    assert_eq!(v["controller"]["kind"], "pd");
    assert_eq!(v["reference"]["z"]["offset"], 9.0);

    // Over a different scenario and controller, the file still wins field by field.
    let file = TempFile::new(&text);
    let back = ok(&[
        "config",
        "-s",
        "A",
        "-c",
        "proposed",
        "--config",
        file.arg(),
    ]);
    assert_eq!(back, text);

    // And it runs the same simulation, bit for bit.
    let a = json(&[
        "run",
        "--config",
        file.arg(),
        "--format",
        "json",
        "--columns",
        "none",
    ]);
    let b = json(&words("run -s C -c pd --format json --columns none"));
    assert_eq!(a["digest"], b["digest"]);
    assert_eq!(a["digest"], simulate(&lib).unwrap().digest());
}

/// `run --format json` has the six IAE keys, no divergence and the named trace columns, equal to the library's.
#[test]
fn run_json_matches_library() {
    let v = json(&words("run --scenario B --controller pd --format json"));
    let lib = simulate(&scenarios::config("B", "pd").unwrap()).unwrap();
    let iae = v["iae"].as_object().expect("iae object");
    let mut keys: Vec<&str> = iae.keys().map(String::as_str).collect();
    keys.sort_unstable();
    assert_eq!(keys, ["phi", "psi", "theta", "x", "y", "z"]);
    for (axis, want) in lib.metrics.iae.iter() {
        assert_eq!(iae[axis.id()].as_f64(), Some(*want), "iae.{axis}");
    }
    assert!(v["diverged"].is_null());
    assert_eq!(v["digest"], lib.digest());
    assert_eq!(v["legacy_digest"], lib.legacy_digest());
    let columns = v["column_digests"].as_object().expect("column digests");
    assert_eq!(columns.len(), lib.column_digests().len());
    for (name, d) in lib.column_digests() {
        assert_eq!(columns[&name], d, "column {name}");
    }
    assert_eq!(v["steps"], 30_000);
    let trace = v["trace"].as_object().expect("trace object");
    for name in [
        "t", "x", "x_ref", "u1_cmd", "u1", "lam_z", "dhat_z", "delta_z",
    ] {
        let col = trace[name]
            .as_array()
            .unwrap_or_else(|| panic!("column {name}"));
        assert_eq!(col.len(), 3000, "{name}");
    }
    assert_eq!(trace.len(), column_names().len());
    let u1: Vec<f64> = trace["u1"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(u1, lib.trace.column("u1").unwrap());
}

/// `run --format csv` prints a header of every column and one parsable row per sample; metrics go to stderr.
#[test]
fn run_csv_has_header_and_rows() {
    let o = rotorlab(&["run", "-s", "B", "-c", "pd", "--format", "csv"]);
    assert!(o.status.success());
    assert!(stderr(&o).contains("IAE x"));
    let text = stdout(&o);
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    assert_eq!(header, column_names());
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|x| x.parse().expect("a number")).collect())
        .collect();
    assert_eq!(rows.len(), 3000);
    assert!(rows.iter().all(|r| r.len() == header.len()));
    assert_eq!(rows[0][0], 0.0);
    assert!((rows[2999][0] - 29.99).abs() < 1e-9);

    let some = ok(&words("run -s A -c lqr --format csv --columns t,z"));
    assert!(some.starts_with("t,z\n"));
}

/// `--set controller.pd.gains.z.kp=3` changes the z result and the digest, and nothing it should not.
#[test]
fn set_changes_result() {
    let args = words("run -s B -c pd --format json --columns none");
    let base = json(&args);
    let mut with = args.to_vec();
    with.extend(["--set", "controller.pd.gains.z.kp=3"]);
    let set = json(&with);
    assert_ne!(base["digest"], set["digest"]);
    assert_ne!(base["iae"]["z"], set["iae"]["z"]);
    let mut cfg = scenarios::config("B", "pd").unwrap();
    cfg.controller.pd.gains.z.kp = 3.0;
    assert_eq!(set["digest"], simulate(&cfg).unwrap().digest());
    assert_eq!(set["trace"].as_object().map(|t| t.len()), Some(0));
}

/// The summary format names the run and legacy digests and reports no divergence for a catalogued run.
#[test]
fn run_summary() {
    let text = ok(&["run", "-s", "A", "-c", "backstepping"]);
    let lib = simulate(&scenarios::config("A", "backstepping").unwrap()).unwrap();
    assert!(text.contains(&lib.digest()) && text.contains(&lib.legacy_digest()));
    assert!(text.contains("IAE") && text.contains("no divergence"));
}

/// A diverging run still succeeds, warns on stderr and reports the divergence in its output.
#[test]
fn run_reports_divergence() {
    let mut args = words("run -c pd --format json --columns t");
    args.extend(words(
        "--set controller.pd.gains.phi.kp=0 --set controller.pd.gains.phi.kd=0",
    ));
    let o = rotorlab(&args);
    assert!(o.status.success());
    assert!(stderr(&o).contains("warning: the run diverged"));
    let v: Value = serde_json::from_str(&stdout(&o)).unwrap();
    let t = v["diverged"]["t"].as_f64().expect("diverged.t");
    assert!(t > 0.0 && t < 30.0);
    assert!(v["diverged"]["reason"].as_str().unwrap().contains("phi"));
    let last = v["trace"]["t"].as_array().unwrap().last().unwrap().as_f64();
    assert!(last.unwrap() <= t);
}

/// `--out FILE` writes the output there and nothing to stdout.
#[test]
fn run_out_file() {
    let file = TempFile::new("");
    let o = rotorlab(&[
        "run",
        "-s",
        "A",
        "-c",
        "pd",
        "--format",
        "csv",
        "--columns",
        "t",
        "--out",
        file.arg(),
    ]);
    assert!(o.status.success() && o.stdout.is_empty());
    let text = std::fs::read_to_string(&file.0).unwrap();
    assert!(text.starts_with("t\n0.0\n"));
    assert_eq!(text.lines().count(), 3001);
}

/// A bad value given with --set exits with 2 and names the field, its value and the range.
#[test]
fn bad_set_value() {
    fails(
        &["run", "--set", "dt=-1"],
        &["dt = -1", "between 1e-5 and 0.01"],
    );
    fails(
        &["config", "--set", "controller.proposed.gains.z.tau=0"],
        &["controller.proposed.gains.z.tau = 0"],
    );
    fails(
        &["run", "--set", "dt=fast"],
        &["--set dt=fast", "dt: invalid type"],
    );
}

/// An unknown --set path, or one without '=', exits with 2 and names it.
#[test]
fn bad_set_path() {
    fails(&["run", "--set", "nope=1"], &["nope", "no such field"]);
    fails(
        &["run", "--set", "controller.proposed.rbf_centres.7=1"],
        &["controller.proposed.rbf_centres.7", "index out of range"],
    );
    fails(&["run", "--set", "dt"], &["--set dt", "PATH=VALUE"]);
}

/// Unknown scenario and controller ids exit with 2 and list the catalogue.
#[test]
fn unknown_scenario_or_controller() {
    fails(&["run", "--scenario", "Q"], &["scenario", "'Q'", "A, B, C"]);
    fails(
        &["config", "--controller", "foo"],
        &["controller", "'foo'", "proposed"],
    );
}

/// A config file with bad JSON, a wrong field or a missing file exits with 2 and names the file and the field.
#[test]
fn bad_config_file() {
    let f = TempFile::new(r#"{"dt": 0.001,"#);
    fails(
        &["run", "--config", f.arg()],
        &[f.arg(), "(root)", "not valid JSON"],
    );
    let f = TempFile::new(r#"{"controller": {"pd": {"gains": {"z": {"kp": "high"}}}}}"#);
    fails(
        &["run", "--config", f.arg()],
        &["controller.pd.gains.z.kp", "invalid type"],
    );
    let f = TempFile::new(r#"{"limits": {"u1": {"max": -5}}}"#);
    fails(
        &["run", "--config", f.arg()],
        &["limits.u1.min = 0", "below limits.u1.max = -5"],
    );
    let gone = TempFile::new("{}");
    let path = gone.arg().to_string();
    drop(gone);
    fails(&["run", "--config", &path], &[&path, "cannot read"]);
}

/// An unknown --columns name exits with 2 and lists the known columns.
#[test]
fn bad_columns() {
    fails(&["run", "--columns", "t,bogus"], &["'bogus'", "dhat_z"]);
}

/// `reproduce` prints both tables and the claims, all holding; `--json` parses with the same structure.
#[test]
fn reproduce_prints_tables_and_claims() {
    let text = ok(&["reproduce"]);
    for s in ["Table 3", "Table 4", "holds", "Saturation experiment"] {
        assert!(text.contains(s), "reproduce lacks '{s}'");
    }
    assert!(!text.contains("FAILS"));
    // Every paper note, scenario G's finding among them, with its option.
    for n in &rotorlab::reproduce::PAPER_NOTES {
        assert!(
            text.contains(&format!("  - {} [{}]", n.text, n.option)),
            "reproduce lacks the note '{}'",
            n.text
        );
    }
    assert!(rotorlab::reproduce::PAPER_NOTES
        .iter()
        .any(|n| n.option == "controller.proposed.anti_saturation_scheme"
            && n.text.contains("scenario G")));
    let v = json(&["reproduce", "--json"]);
    for t in ["table3", "table4"] {
        let rows = v[t]["rows"].as_array().expect("rows");
        assert_eq!(rows.len(), 6);
        assert!(rows
            .iter()
            .all(|r| r["cells"].as_array().unwrap().len() == 5));
    }
    assert_eq!(v["saturation"].as_array().unwrap().len(), 3);
    let claims = v["claims"].as_array().unwrap();
    assert!(!claims.is_empty() && claims.iter().all(|c| c["holds"] == true));
}

/// `columns` lists the trace's columns in order, with units, then the
/// optional ones, each with its condition (`when`): a run with it on appends
/// exactly those (sensor noise, actuator lag, theory.record); the table in
/// docs/columns.md is its `--markdown` output, word for word.
#[test]
fn columns_list_matches_trace_and_docs() {
    let listed = json(&["columns", "--json"]);
    let listed_where = |when: Option<&str>| -> Vec<String> {
        listed
            .as_array()
            .expect("a list")
            .iter()
            .filter(|c| c["when"].as_str() == when)
            .map(|c| c["name"].as_str().unwrap().to_string())
            .collect()
    };
    let names = listed.as_array().unwrap();
    let run = simulate(&scenarios::config("B", "pd").unwrap()).unwrap();
    assert_eq!(listed_where(None), run.trace.names());
    // A run with sensor noise and actuator lag appends exactly the optional columns.
    let mut noisy = scenarios::config("B", "pd").unwrap();
    noisy.sensor_noise.position = 0.01;
    noisy.actuator.time_constant = 0.02;
    noisy.duration = 1.0;
    let run = simulate(&noisy).unwrap();
    let mut want = listed_where(None);
    want.extend(listed_where(Some("sensor_noise is on")));
    want.extend(listed_where(Some("actuator.time_constant > 0")));
    assert_eq!(want, run.trace.names());
    // A proposed run with theory.record appends exactly the theory columns.
    let mut cfg = scenarios::config("B", "proposed").unwrap();
    cfg.duration = 1.0;
    cfg.theory.record = true;
    let recorded = simulate(&cfg).unwrap();
    let mut want = listed_where(None);
    want.extend(listed_where(Some(
        "theory.record is on (proposed controller)",
    )));
    assert_eq!(want, recorded.trace.names());
    assert!(listed
        .as_array()
        .unwrap()
        .iter()
        .all(|c| !c["unit"].as_str().unwrap().is_empty()
            && !c["meaning"].as_str().unwrap().is_empty()));
    let table = ok(&["columns", "--markdown"]);
    let page =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/columns.md")).unwrap();
    assert!(
        page.contains(&table),
        "docs/columns.md's table differs from `rotorlab columns --markdown`"
    );
    assert!(ok(&["columns"]).lines().count() == names.len());
}

/// `run --theory --format json` carries the Eq. 42 report and the digests,
/// bit for bit those stored in tests/vectors/stability_B.json (which the Wasm
/// tests check too), and the outside-reach share; without --theory there is no report.
#[test]
fn run_theory_has_the_stability_section() {
    let v = json(&words(
        "run -s B -c proposed --theory --format json --columns none",
    ));
    let stored: Value =
        serde_json::from_str(include_str!("vectors/stability_B.json")).expect("stored");
    assert_eq!(v["stability"], stored["stability"]);
    assert_eq!(v["digest"], stored["digest"]);
    // Of the whole trace, though --columns none keeps none of it.
    assert_eq!(v["legacy_digest"], stored["legacy_digest"]);
    assert_eq!(v["column_digests"], stored["columns"]);
    assert_eq!(v["outside_reach"]["phi"], 0.0);
    let plain = json(&words("run -s B -c proposed --format json --columns none"));
    assert!(plain.get("stability").is_none());
    let text = ok(&words("run -s B -c proposed --theory"));
    assert!(
        text.contains("Eq. 42 guarantee") && text.contains("eta"),
        "{text}"
    );
}
