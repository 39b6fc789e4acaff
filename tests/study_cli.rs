#![cfg(not(target_arch = "wasm32"))]
//! `rotorlab study` and `rotorlab study merge` (docs/studies.md §6): rows
//! bit-identical on 1 and 2 threads; `--shard 0/2` + `--shard 1/2` merged
//! equal the unsharded output byte for byte (JSON and CSV); a row equals
//! `rotorlab run` with the same settings; nothing on stderr when it is not a
//! terminal; bad specs exit 2 with one line naming the path, the value and
//! what is allowed, before any run.

use serde_json::Value;
mod cli_support;
use cli_support::{rotorlab, TempFile};

fn ok(args: &[&str]) -> (String, String) {
    let o = rotorlab(args);
    let (out, err) = (
        String::from_utf8(o.stdout).unwrap(),
        String::from_utf8(o.stderr).unwrap(),
    );
    assert!(o.status.success(), "rotorlab {args:?} failed: {err}");
    (out, err)
}

/// 2 cells × 2 draws × 2 controllers of 2-s runs.
const SPEC: &str = r#"{
  "scenario": "B",
  "controllers": ["proposed", "pd"],
  "set": { "duration": 2 },
  "sweep": [{ "path": "controller.proposed.gains.z.k1", "values": [1, 3] }],
  "random": [
    { "path": "params.m", "uniform": [0.55, 0.75] },
    { "path": "disturbance.scale", "normal": [1.0, 0.2] }
  ],
  "runs": 2,
  "seed": 4
}"#;

/// Same bytes on 1 and 2 threads (JSON and CSV), and silence on stderr
/// (not a terminal here: no progress bar).
#[test]
fn threads_do_not_change_rows() {
    let spec = TempFile::new(SPEC);
    let (one, err) = ok(&["study", spec.arg(), "--threads", "1"]);
    assert!(err.is_empty(), "stderr not silent: {err}");
    let (two, err) = ok(&["study", spec.arg(), "--threads", "2"]);
    assert!(err.is_empty(), "stderr not silent: {err}");
    assert_eq!(one, two);
    let v: Value = serde_json::from_str(&one).unwrap();
    assert_eq!(v["runs"], 8);
    assert_eq!(v["rows"].as_array().unwrap().len(), 8);
    assert_eq!(v["summary"].as_array().unwrap().len(), 4);
    let csv1 = ok(&["study", spec.arg(), "--threads", "1", "--format", "csv"]).0;
    let csv2 = ok(&["study", spec.arg(), "--threads", "2", "--format", "csv"]).0;
    assert_eq!(csv1, csv2);
    assert_eq!(csv1.lines().count(), 9);
    assert!(csv1.starts_with(
        "index,controller.proposed.gains.z.k1,draw,controller,params.m,disturbance.scale,iae.x,"
    ));
}

/// `--shard 0/2` and `--shard 1/2` run the even and odd indices; merged (in
/// either order) they are the unsharded output, byte for byte.
#[test]
fn shards_merge_to_unsharded_output() {
    let spec = TempFile::new(SPEC);
    let whole = ok(&["study", spec.arg()]).0;
    let s0 = TempFile::new(&ok(&["study", spec.arg(), "--shard", "0/2", "--threads", "1"]).0);
    let s1 = TempFile::new(&ok(&["study", spec.arg(), "--shard", "1/2"]).0);
    let v0: Value = serde_json::from_str(&std::fs::read_to_string(&s0.0).unwrap()).unwrap();
    let idx: Vec<u64> = v0["rows"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["index"].as_u64().unwrap())
        .collect();
    assert_eq!(idx, [0, 2, 4, 6]);
    assert!(v0["summary"].is_null());
    assert_eq!(ok(&["study", "merge", s0.arg(), s1.arg()]).0, whole);
    assert_eq!(ok(&["study", "merge", s1.arg(), s0.arg()]).0, whole);
    let csv = ok(&["study", spec.arg(), "--format", "csv"]).0;
    assert_eq!(
        ok(&["study", "merge", s1.arg(), s0.arg(), "--format", "csv"]).0,
        csv
    );
    // A shard missing, or given twice.
    let o = rotorlab(&["study", "merge", s0.arg()]);
    let err = String::from_utf8(o.stderr).unwrap();
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("shard 1/2") && err.contains("missing"),
        "{err}"
    );
    let o = rotorlab(&["study", "merge", s0.arg(), s0.arg(), s1.arg()]);
    assert_eq!(o.status.code(), Some(2));
}

/// Each row's metrics equal, to the bit, those `rotorlab run` prints for the
/// same settings (the scenario and controller, then --set of the `set`, the
/// cell and the drawn values, as the row's numbers print).
#[test]
fn a_row_equals_rotorlab_run() {
    let spec = TempFile::new(SPEC);
    let v: Value = serde_json::from_str(&ok(&["study", spec.arg()]).0).unwrap();
    for i in [0, 3, 6] {
        let row = &v["rows"][i];
        let sets = [
            "duration=2".to_string(),
            format!("controller.proposed.gains.z.k1={}", row["cell"][0]),
            format!("params.m={}", row["drawn"]["params.m"]),
            format!("disturbance.scale={}", row["drawn"]["disturbance.scale"]),
        ];
        let ctl = row["controller"].as_str().unwrap();
        let mut args = vec![
            "run",
            "-s",
            "B",
            "-c",
            ctl,
            "--format",
            "json",
            "--columns",
            "none",
        ];
        for s in &sets {
            args.extend(["--set", s]);
        }
        let run: Value = serde_json::from_str(&ok(&args).0).unwrap();
        for key in [
            "iae",
            "ise",
            "itae",
            "rms",
            "peak_cmd",
            "peak_applied",
            "time_saturated",
            "rbf_error_rms",
            "steps",
        ] {
            assert_eq!(row["metrics"][key], run[key], "row {i} {key}");
        }
        assert_eq!(row["diverged"], run["diverged"]);
    }
}

/// Exit 2, one line on stderr naming the path, the value and what is
/// allowed, nothing on stdout, no panic, for bad specs and bad options.
#[test]
fn bad_specs_exit_2_with_one_line() {
    let cases: [(&str, &[&str]); 8] = [
        (
            r#"{"scenario":"B","controllers":["proposed"],"sweep":[{"path":"controller.proposed.gains.z.kk","values":[1]}]}"#,
            &["sweep.0: controller.proposed.gains.z.kk: no such field; known here: eta, gamma, k, k1, k2, tau"],
        ),
        (
            r#"{"scenario":"B","controllers":["proposed"],"sweep":[{"path":"controller.proposed.gains.z.tau","linspace":[0,1,3]}]}"#,
            &["sweep.0: controller.proposed.gains.z.tau = 0: must be greater than 0 and at most 10"],
        ),
        (
            r#"{"scenario":"B","controllers":["pd"],"sweep":[{"path":"params.m","values":[]}]}"#,
            &["sweep.0.values = []: an axis must hold at least one value"],
        ),
        (
            r#"{"scenario":"B","controllers":["pd"],"sweep":[{"path":"params.m","linspace":[0.5,1,0]}]}"#,
            &["sweep.0.linspace.2 = 0: the number of values must be a whole number from 1 to 100000"],
        ),
        (
            r#"{"scenario":"B","controllers":["pd"],"runs":3}"#,
            &["runs = 3: must be 1 when random is empty"],
        ),
        (
            r#"{"scenario":"B","controllers":["pd","proposed"],"random":[{"path":"params.m","uniform":[0.6,0.7]}],"runs":50001}"#,
            &["runs = 1 cells × 50001 draws × 2 controllers = 100002 runs: at most 100000 runs a study"],
        ),
        (r#"{"scenario":"B","controllers":["pd"],"seeds":1}"#, &["seeds: unknown field `seeds`"]),
        (r#"{"scenario":"B","#, &["(root): not valid JSON"]),
    ];
    for (spec, fragments) in cases {
        let f = TempFile::new(spec);
        let o = rotorlab(&["study", f.arg()]);
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(o.status.code(), Some(2), "{spec}: {err}");
        assert!(o.stdout.is_empty(), "{spec}: printed to stdout");
        assert_eq!(err.lines().count(), 1, "{spec}: not one line: {err}");
        assert!(err.starts_with(&format!("error: {}: ", f.arg())), "{err}");
        for frag in fragments {
            assert!(err.contains(frag), "{spec}: '{err}' lacks '{frag}'");
        }
        assert!(!err.contains("panicked"), "{err}");
    }
    let f = TempFile::new(SPEC);
    for (args, frag) in [
        (
            vec!["study", f.arg(), "--shard", "2/2"],
            "--shard = 2/2: must be I/N",
        ),
        (
            vec!["study", f.arg(), "--threads", "0"],
            "--threads = 0: must be at least 1",
        ),
        (vec!["study", "/nonexistent/spec.json"], "cannot read"),
    ] {
        let o = rotorlab(&args);
        let err = String::from_utf8(o.stderr).unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains(frag) && err.lines().count() == 1,
            "{args:?}: {err}"
        );
    }
}
