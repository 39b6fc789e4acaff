#![cfg(not(target_arch = "wasm32"))]
//! Studies in the core (docs/studies.md §6): the index order and counts, a
//! run's config as a pure function of (spec, index) and equal to the
//! `--set` route, paired draws, metrics-only rows equal to traced runs, the
//! summary against hand computations, shards and merge, and every bad spec
//! refused with a message naming the path, the value and what is allowed.

use rotorlab::scenarios;
use rotorlab::sim::{simulate, simulate_metrics};
use rotorlab::study::{merge, Plan, Row, Shard, Study, CLI_MAX_RUNS, PAGE_MAX_RUNS};
use serde_json::{json, Value};

fn plan(spec: Value) -> Plan {
    Study::from_value(spec)
        .and_then(|s| s.plan(CLI_MAX_RUNS))
        .unwrap_or_else(|e| panic!("{e}"))
}

/// 3 × 2 cells, 2 draws, 2 controllers, 0.5-s runs.
fn small() -> Value {
    json!({
        "scenario": "B",
        "controllers": ["proposed", "pd"],
        "set": { "duration": 0.5 },
        "sweep": [
            { "path": "controller.proposed.gains.z.k1", "values": [1, 2, 3] },
            { "path": "controller.proposed.gains.z.k2", "linspace": [2, 4, 2] }
        ],
        "random": [
            { "path": "params.m", "uniform": [0.55, 0.75] },
            { "path": "disturbance.scale", "normal": [1.0, 0.2] }
        ],
        "runs": 2,
        "seed": 9
    })
}

/// Index = (cell · runs + draw) · controllers + controller, cells row-major
/// (the last axis fastest): 3 × 2 cells × 2 draws × 2 controllers = 24 runs.
#[test]
fn expansion_order_and_counts() {
    let p = plan(small());
    assert_eq!((p.len(), p.cells()), (24, 6));
    let mut index = 0;
    for (a, k1) in [1, 2, 3].into_iter().enumerate() {
        for (b, k2) in [2.0, 4.0].into_iter().enumerate() {
            let c = (a * 2 + b) as u64;
            assert_eq!(p.cell_values(c), vec![json!(k1), json!(k2)], "cell {c}");
            for k in 0..2 {
                for j in 0..2 {
                    let at = p.locate(index).unwrap();
                    assert_eq!(
                        (at.cell, at.draw, at.controller),
                        (c, k, j),
                        "index {index}"
                    );
                    assert_eq!(p.index_of(c, k, j), index);
                    index += 1;
                }
            }
        }
    }
    assert!(p.locate(24).is_none());
    let info = p.info(CLI_MAX_RUNS);
    assert_eq!((info.runs, info.cells, info.draws), (24, 6, 2));
    assert_eq!(info.shape, vec![3, 2]);
    assert_eq!(info.controllers, vec!["proposed", "pd"]);
    // No sweep, no random: one cell, one draw.
    let one = plan(json!({"scenario": "A", "controllers": ["pd"]}));
    assert_eq!((one.len(), one.cells(), one.cell_values(0)), (1, 1, vec![]));
}

/// Each cell's position, values and label come from the plan: coords and
/// cell_at invert each other over every cell (row-major, the last axis
/// fastest), runs_of lists exactly the indices whose locate gives that cell
/// and controller, and describe names the run as its row does.
#[test]
fn cells_and_runs_are_described_by_the_plan() {
    let p = plan(small());
    for c in 0..p.cells() {
        let coords = p.cell_coords(c).unwrap();
        assert_eq!(coords, vec![(c / 2) as usize, (c % 2) as usize], "cell {c}");
        assert_eq!(p.cell_at(&coords), Some(c));
        let cell = p.cell(c).unwrap();
        assert_eq!(cell.values, p.cell_values(c));
        for j in 0..2 {
            let runs = p.runs_of(c, j).unwrap();
            assert_eq!(runs.len(), 2);
            for (k, &i) in runs.iter().enumerate() {
                let at = p.locate(i).unwrap();
                assert_eq!((at.cell, at.draw, at.controller), (c, k as u64, j));
            }
        }
    }
    assert_eq!(
        (
            p.cell_coords(6),
            p.cell(6),
            p.runs_of(6, 0),
            p.runs_of(0, 2)
        ),
        (None, None, None, None)
    );
    assert_eq!(
        (p.cell_at(&[3, 0]), p.cell_at(&[0, 2]), p.cell_at(&[0])),
        (None, None, None)
    );
    assert_eq!(
        p.cell(5).unwrap().label,
        "controller.proposed.gains.z.k1 = 3, controller.proposed.gains.z.k2 = 4"
    );
    // Run 13: cell 3 (k1 = 2, k2 = 4), draw 0, PD; the label names the draws exactly.
    let d = p.describe(13).unwrap();
    assert_eq!(
        (d.cell, d.draw, d.controller.as_str(), d.position),
        (3, 0, "pd", 1)
    );
    let row = p.run(13).unwrap();
    assert_eq!(d.drawn, row.drawn);
    let m = row.drawn["params.m"].as_f64().unwrap();
    let s = row.drawn["disturbance.scale"].as_f64().unwrap();
    assert_eq!(
        d.label,
        format!("PD, controller.proposed.gains.z.k1 = 2, controller.proposed.gains.z.k2 = 4, draw 0 (disturbance.scale = {s}, params.m = {m})")
    );
    assert!(p.describe(24).is_none());
    // No sweep and one draw: the label is the controller's alone.
    let one = plan(json!({"scenario": "A", "controllers": ["pd"]}));
    assert_eq!(
        (one.cell_coords(0), one.cell_at(&[])),
        (Some(vec![]), Some(0))
    );
    assert_eq!(
        (one.cell_label(0), one.describe(0).unwrap().label),
        (String::new(), "PD".to_string())
    );
}

/// A run's config depends on (spec, index) only: two plans, forward and
/// backward, give the same configs; and it is what `rotorlab run` builds from
/// the same settings (scenario + preset, then each --set).
#[test]
fn config_is_a_pure_function_of_index() {
    let (p, q) = (plan(small()), plan(small()));
    let forward: Vec<_> = (0..p.len()).map(|i| p.config(i).unwrap()).collect();
    let backward: Vec<_> = (0..q.len()).rev().map(|i| q.config(i).unwrap()).collect();
    assert!(forward.iter().eq(backward.iter().rev()));
    for i in [0, 7, 13, 22] {
        let at = p.locate(i).unwrap();
        let row_cell = p.cell_values(at.cell);
        let drawn = p.drawn(at);
        let ctl = ["proposed", "pd"][at.controller];
        let mut cfg = scenarios::config("B", ctl).unwrap();
        for (path, v) in [
            ("duration", json!(0.5)),
            ("controller.proposed.gains.z.k1", row_cell[0].clone()),
            ("controller.proposed.gains.z.k2", row_cell[1].clone()),
            ("params.m", drawn["params.m"].clone()),
            ("disturbance.scale", drawn["disturbance.scale"].clone()),
        ] {
            cfg = cfg.with_set(path, &v.to_string()).unwrap();
        }
        assert_eq!(p.config(i).unwrap(), cfg, "index {i}");
    }
}

/// Every controller of one (cell, draw) gets the same drawn values; other
/// draws and other cells get other values; the uniform lies in its range.
#[test]
fn paired_draws_are_identical_across_controllers() {
    let p = plan(small());
    let mut seen = Vec::new();
    for c in 0..p.cells() {
        for k in 0..2 {
            let d0 = p.drawn(p.locate(p.index_of(c, k, 0)).unwrap());
            let d1 = p.drawn(p.locate(p.index_of(c, k, 1)).unwrap());
            assert_eq!(d0, d1, "cell {c} draw {k}");
            let m = d0["params.m"].as_f64().unwrap();
            assert!((0.55..0.75).contains(&m));
            let c0 = p.config(p.index_of(c, k, 0)).unwrap();
            let c1 = p.config(p.index_of(c, k, 1)).unwrap();
            assert_eq!(c0.params, c1.params);
            assert_eq!(c0.disturbance, c1.disturbance);
            assert!(!seen.contains(&d0), "cell {c} draw {k} repeats a draw");
            seen.push(d0);
        }
    }
}

/// A row's metrics and divergence are bit for bit those of the traced run
/// (`simulate`) of the row's config: the metrics-only path changes nothing
/// but the trace.
#[test]
fn rows_equal_traced_runs() {
    let p = plan(small());
    for i in [0, 5, 23] {
        let row = p.run(i).unwrap();
        let cfg = p.config(i).unwrap();
        let traced = simulate(&cfg).unwrap();
        let quiet = simulate_metrics(&cfg).unwrap();
        assert_eq!(row.metrics, traced.metrics, "index {i}");
        assert_eq!(row.diverged, traced.diverged);
        assert_eq!(quiet.final_state, traced.final_state);
        assert_eq!(
            serde_json::to_string(&row.metrics).unwrap(),
            serde_json::to_string(&traced.metrics).unwrap()
        );
        assert_eq!(row.index, i);
        assert_eq!(row.controller, ["proposed", "pd"][(i % 2) as usize]);
    }
    // For every catalogued run the metrics-only loop gives the traced metrics.
    for (s, c) in scenarios::runs() {
        let mut cfg = scenarios::config(s, c).unwrap();
        cfg.duration = 3.0;
        let (a, b) = (simulate(&cfg).unwrap(), simulate_metrics(&cfg).unwrap());
        assert_eq!(
            (a.metrics, a.final_state),
            (b.metrics, b.final_state),
            "{s}/{c}"
        );
    }
}

fn mean(xs: &[f64]) -> f64 {
    xs.iter().sum::<f64>() / xs.len() as f64
}

/// The summary against hand computation: mean, sample sd, min, max, p50 of
/// z IAE over a cell's draws; win rates as the share of draws with the lower
/// IAE (ties half); a diverged run leaves the statistics, counts as diverged
/// and loses every pairing (two diverged runs tie). Row order does not matter.
#[test]
fn summary_matches_hand_computation() {
    let p = plan(json!({
        "scenario": "B", "controllers": ["proposed", "pd"], "set": {"duration": 0.5},
        "random": [{ "path": "params.m", "uniform": [0.55, 0.75] }],
        "runs": 5, "seed": 2
    }));
    let mut rows: Vec<Row> = (0..p.len()).map(|i| p.run(i).unwrap()).collect();
    let s = p.summarise(&rows).unwrap();
    assert_eq!(s.len(), 2);
    let z = |ctl: &str, rows: &[Row]| -> Vec<f64> {
        rows.iter()
            .filter(|r| r.controller == ctl)
            .map(|r| r.metrics.iae.z)
            .collect()
    };
    let pz = z("proposed", &rows);
    let st = &s[0].metrics.as_ref().unwrap().iae.z;
    assert_eq!(s[0].controller, "proposed");
    assert_eq!((st.n, s[0].runs, s[0].diverged), (5, 5, 0));
    assert_eq!(st.mean, mean(&pz));
    let var = pz.iter().map(|x| (x - mean(&pz)).powi(2)).sum::<f64>() / 4.0;
    assert!((st.sd - var.sqrt()).abs() <= 1e-15 * st.mean);
    let mut sorted = pz.clone();
    sorted.sort_by(f64::total_cmp);
    assert_eq!((st.min, st.p50, st.max), (sorted[0], sorted[2], sorted[4]));
    assert!((st.p5 - (sorted[0] + 0.2 * (sorted[1] - sorted[0]))).abs() < 1e-15);
    let dz = z("pd", &rows);
    let wins = pz.iter().zip(&dz).filter(|(a, b)| a < b).count() as f64
        + 0.5 * pz.iter().zip(&dz).filter(|(a, b)| a == b).count() as f64;
    assert_eq!(s[0].wins["pd"].iae.z, wins / 5.0);
    assert_eq!(s[0].wins["pd"].pairs, 5);
    assert_eq!(s[0].wins["pd"].iae.z + s[1].wins["proposed"].iae.z, 1.0);

    // Shuffled rows: the same summary.
    let mut shuffled = rows.clone();
    shuffled.reverse();
    shuffled.swap(1, 6);
    assert_eq!(p.summarise(&shuffled).unwrap(), s);

    // Mark proposed's draw 0 and both of draw 1 as diverged.
    for r in rows
        .iter_mut()
        .filter(|r| r.draw == 1 || (r.draw == 0 && r.controller == "proposed"))
    {
        r.diverged = Some(rotorlab::sim::Divergence {
            t: 0.1,
            step: 100,
            reason: "test".into(),
        });
    }
    let s = p.summarise(&rows).unwrap();
    assert_eq!(
        (
            s[0].runs,
            s[0].diverged,
            s[0].metrics.as_ref().unwrap().iae.z.n
        ),
        (5, 2, 3)
    );
    assert_eq!(s[1].diverged, 1);
    let won: f64 = (2..5)
        .map(|k| if pz[k] < dz[k] { 1.0 } else { 0.0 })
        .sum::<f64>()
        + 0.5;
    assert_eq!(s[0].wins["pd"].iae.z, won / 5.0);
    assert!((s[1].wins["proposed"].iae.z - (1.0 - won / 5.0)).abs() < 1e-15);
    // A row that is not this study's run is refused.
    let mut wrong = rows[0].clone();
    wrong.controller = "pd".into();
    let e = p.summarise(&[wrong]).unwrap_err().to_string();
    assert!(e.starts_with("rows.0 = index 0"), "{e}");
    let e = p
        .summarise(&[rows[0].clone(), rows[0].clone()])
        .unwrap_err()
        .to_string();
    assert!(e.contains("appears twice"), "{e}");
}

/// Shards 0/3, 1/3, 2/3 (given in any order) merge into the whole study's
/// output, equal as a value and as text; a missing or repeated shard, or
/// shards of another study, are refused.
#[test]
fn shards_merge_to_the_whole() {
    let p = plan(small());
    let all: Vec<Row> = (0..p.len()).map(|i| p.run(i).unwrap()).collect();
    let whole = p.output(all.clone(), None).unwrap();
    let shard = |i| {
        let s = Shard { index: i, count: 3 };
        let rows = s
            .indices(p.len())
            .map(|i| all[i as usize].clone())
            .collect();
        p.output(rows, Some(s)).unwrap()
    };
    let parts = vec![shard(2), shard(0), shard(1)];
    assert!(parts.iter().all(|o| o.summary.is_none()));
    let merged = merge(parts.clone(), CLI_MAX_RUNS).unwrap();
    assert_eq!(merged, whole);
    assert_eq!(
        serde_json::to_string_pretty(&merged).unwrap(),
        serde_json::to_string_pretty(&whole).unwrap()
    );
    // Through JSON text and back, as the CLI reads the files.
    let reread: Vec<_> = parts
        .iter()
        .map(|o| serde_json::from_str(&serde_json::to_string_pretty(o).unwrap()).unwrap())
        .collect();
    assert_eq!(merge(reread, CLI_MAX_RUNS).unwrap(), whole);
    assert_eq!(merge(vec![whole.clone()], CLI_MAX_RUNS).unwrap(), whole);
    let e = merge(vec![shard(0), shard(2)], CLI_MAX_RUNS)
        .unwrap_err()
        .to_string();
    assert!(e.contains("shard 1/3") && e.contains("missing"), "{e}");
    let e = merge(vec![shard(0), shard(0), shard(1)], CLI_MAX_RUNS)
        .unwrap_err()
        .to_string();
    assert!(e.contains("appears twice"), "{e}");
    let mut other = shard(1);
    other.study.seed = 10;
    let e = merge(vec![shard(0), other, shard(2)], CLI_MAX_RUNS)
        .unwrap_err()
        .to_string();
    assert!(e.contains("same study"), "{e}");
    assert!(
        p.output(all[..5].to_vec(), None).is_err(),
        "a whole output needs every row"
    );
}

/// Each bad spec is refused before anything runs, with a message that names
/// the field's path, the value and what is allowed.
#[test]
fn bad_specs_name_path_value_and_range() {
    let base = || {
        json!({
            "scenario": "B", "controllers": ["proposed"],
            "sweep": [{ "path": "controller.proposed.gains.z.k1", "linspace": [0.5, 5, 3] }]
        })
    };
    let with = |patch: Value| {
        let mut v = base();
        for (k, x) in patch.as_object().unwrap() {
            v[k] = x.clone();
        }
        v
    };
    let cases: Vec<(Value, Vec<&str>)> = vec![
        (
            with(json!({"sweep": [{"path": "controller.proposed.gains.z.kk", "values": [1]}]})),
            vec!["sweep.0: controller.proposed.gains.z.kk: no such field", "k1"],
        ),
        (
            with(json!({"sweep": [{"path": "controller.proposed.gains.z.tau", "values": [0.01, 0]}]})),
            vec!["sweep.0: controller.proposed.gains.z.tau = 0: must be greater than 0 and at most 10"],
        ),
        (
            with(json!({"sweep": [{"path": "duration", "linspace": [10, 700, 3]}]})),
            vec!["sweep.0: duration = 700: must be greater than 0 and at most 600"],
        ),
        (
            with(json!({"sweep": [{"path": "params.m", "values": []}]})),
            vec!["sweep.0.values = []: an axis must hold at least one value"],
        ),
        (
            with(json!({"sweep": [{"path": "params.m", "linspace": [0.5, 1, 0]}]})),
            vec!["sweep.0.linspace.2 = 0: the number of values must be a whole number from 1 to"],
        ),
        (
            with(json!({"sweep": [{"path": "params.m", "linspace": [0.5, 1, 2.5]}]})),
            vec!["sweep.0.linspace.2 = 2.5"],
        ),
        (
            with(json!({"sweep": [{"path": "params.m", "logspace": [0, 1, 3]}]})),
            vec!["sweep.0.logspace.0 = 0: must be greater than 0"],
        ),
        (
            with(json!({"sweep": [{"path": "params.m", "values": [1], "linspace": [1, 2, 2]}]})),
            vec!["sweep.0 = {path: params.m, …}: must give exactly one of values, linspace or logspace"],
        ),
        (with(json!({"runs": 5})), vec!["runs = 5: must be 1 when random is empty"]),
        (
            with(json!({"sweep": [
                {"path": "controller.proposed.gains.z.k1", "linspace": [0.5, 5, 100]},
                {"path": "controller.proposed.gains.z.k2", "linspace": [0.5, 5, 100]}
            ], "controllers": ["proposed", "pd"], "random": [{"path": "params.m", "uniform": [0.6, 0.7]}], "runs": 10})),
            vec!["runs = 100 × 100 cells × 10 draws × 2 controllers = 200000 runs: at most 100000 runs a study"],
        ),
        (
            with(json!({"random": [{"path": "params.m", "normal": [0.65, 1.0]}], "runs": 50})),
            vec!["random.0.normal: params.m = -", "must be greater than 0", "the smallest value drawn"],
        ),
        (
            with(json!({"random": [{"path": "params.m", "uniform": [-0.1, 0.7]}]})),
            vec!["random.0.uniform: params.m = -0.1: must be greater than 0", "the low end"],
        ),
        (
            with(json!({"random": [{"path": "params.m", "uniform": [0.7, 0.6]}]})),
            vec!["random.0.uniform.0 = 0.7: must be at most the upper end 0.6"],
        ),
        (
            with(json!({"random": [{"path": "params.m", "scale": [1.5]}]})),
            vec!["random.0.scale.0 = 1.5: must be between 0 and 1"],
        ),
        (
            with(json!({"random": [{"path": "controller.kind", "scale": [0.1]}]})),
            vec!["random.0"],
        ),
        (
            with(json!({"random": [{"path": "params.mass", "uniform": [0.6, 0.7]}]})),
            vec!["random.0: params.mass: no such field; known here:"],
        ),
        (
            with(json!({"random": [{"path": "controller.proposed.gains.z.k1", "uniform": [1, 2]}]})),
            vec!["random.0.path = controller.proposed.gains.z.k1: is already swept or drawn by sweep.0.path"],
        ),
        (
            with(json!({"set": {"controller.proposed.gains.z.k9": 1}})),
            vec!["set.controller.proposed.gains.z.k9: controller.proposed.gains.z.k9: no such field"],
        ),
        (with(json!({"scenario": "Q"})), vec!["unknown scenario 'Q': expected one of A, B, C"]),
        (with(json!({"controllers": ["pd", "mpc"]})), vec!["controllers.1: unknown controller 'mpc'"]),
        (with(json!({"controllers": ["pd", "pd"]})), vec!["controllers.1 = pd: names a controller already in the list"]),
        (with(json!({"controllers": []})), vec!["controllers = []: must name at least one controller"]),
        (with(json!({"seed": 9007199254740992u64})), vec!["seed = 9007199254740992: must be a whole number from 0 to 2^53 − 1"]),
        (with(json!({"runs": 0})), vec!["runs = 0: must be between 1 and 65536"]),
        (with(json!({"sweeps": []})), vec!["sweeps: unknown field `sweeps`"]),
        (
            with(json!({"sweep": [{"path": "params.m", "values": [1]}, {"path": "params.l", "values": [1]}, {"path": "params.g", "values": [1]}]})),
            vec!["sweep = 3 axes: at most 2 axes"],
        ),
    ];
    for (spec, fragments) in cases {
        let e = match Study::from_value(spec.clone()).and_then(|s| s.plan(CLI_MAX_RUNS)) {
            Ok(_) => panic!("accepted: {spec}"),
            Err(e) => e.to_string(),
        };
        assert!(!e.contains('\n'), "one line: {e}");
        for f in fragments {
            assert!(e.contains(f), "{spec}\n  gave '{e}'\n  lacks '{f}'");
        }
    }
    // The page's cap is lower.
    let big = json!({"scenario": "B", "controllers": ["pd"],
        "sweep": [{ "path": "controller.pd.gains.z.kp", "linspace": [1, 5, 100] },
                  { "path": "controller.pd.gains.z.kd", "linspace": [1, 5, 51] }]});
    let s = Study::from_value(big).unwrap();
    assert!(s.plan(CLI_MAX_RUNS).is_ok());
    let e = s.plan(PAGE_MAX_RUNS).unwrap_err().to_string();
    assert!(
        e.contains("runs = 100 × 51 cells × 1 draws × 1 controllers = 5100 runs: at most 5000"),
        "{e}"
    );
}

/// The world models of main through a study: `plant.m` (under a `null`
/// `plant`) drawn uniform, `random_seed` drawn with `seed: true` into a
/// scenario with sensor noise (F): each row's config has the drawn mass as the
/// true plant's and the drawn seed as its `random_seed`, equal to the `--set`
/// route, and different seeds give different noisy runs.
#[test]
fn world_model_paths_draw() {
    let p = plan(json!({
        "scenario": "F", "controllers": ["pd"], "set": {"duration": 0.5},
        "random": [
            { "path": "plant.m", "uniform": [0.7, 0.9] },
            { "path": "random_seed", "seed": true }
        ],
        "runs": 3, "seed": 1
    }));
    let mut seeds = Vec::new();
    for i in 0..p.len() {
        let at = p.locate(i).unwrap();
        let drawn = p.drawn(at);
        let m = drawn["plant.m"].as_f64().unwrap();
        let seed = drawn["random_seed"].as_u64().unwrap();
        assert!((0.7..0.9).contains(&m) && seed < 1 << 53);
        let cfg = p.config(i).unwrap();
        assert_eq!(cfg.random_seed, seed);
        assert_eq!(cfg.plant.as_ref().and_then(|pl| pl.m), Some(m));
        let by_set = scenarios::config("F", "pd")
            .unwrap()
            .with_set("duration", "0.5")
            .and_then(|c| c.with_set("plant.m", &drawn["plant.m"].to_string()))
            .and_then(|c| c.with_set("random_seed", &seed.to_string()))
            .unwrap();
        assert_eq!(cfg, by_set);
        seeds.push((seed, p.run(i).unwrap().metrics.iae.z));
    }
    assert!(seeds[0].0 != seeds[1].0 && seeds[0].1 != seeds[1].1);
    // The same paths refuse bad values with the usual message.
    let e = Study::from_value(json!({
        "scenario": "F", "controllers": ["pd"],
        "random": [{ "path": "plant.m", "uniform": [-1, 0.9] }]
    }))
    .and_then(|s| s.plan(CLI_MAX_RUNS))
    .unwrap_err()
    .to_string();
    assert!(e.starts_with("random.0.uniform: plant.m = -1:"), "{e}");
    let e = Study::from_value(json!({
        "scenario": "B", "controllers": ["pd"],
        "random": [{ "path": "plant.mass", "uniform": [0.5, 0.9] }]
    }))
    .and_then(|s| s.plan(CLI_MAX_RUNS))
    .unwrap_err()
    .to_string();
    assert!(
        e.starts_with("random.0: plant.mass: unknown field `mass`, expected one of `m`"),
        "{e}"
    );
}

/// Every spec in examples/studies/ (the docs' commands run them) is a valid
/// study that the page can run too; the two the benchmarks use have the run
/// counts the docs give (441 and 40).
#[test]
fn example_specs_plan() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/examples/studies");
    let mut seen = 0;
    for entry in std::fs::read_dir(dir).unwrap_or_else(|e| panic!("{dir}: {e}")) {
        let path = entry.unwrap_or_else(|e| panic!("{e}")).path();
        if path.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        let p = Study::from_json(&text)
            .and_then(|s| s.plan(PAGE_MAX_RUNS))
            .unwrap_or_else(|e| panic!("{path:?}: {e}"));
        let name = path
            .file_name()
            .and_then(|n| n.to_str())
            .unwrap_or_default();
        match name {
            "gain-map-z.json" => assert_eq!(p.len(), 441),
            "speed-check.json" => assert_eq!(p.len(), 40),
            _ => assert!(!p.is_empty(), "{name}"),
        }
        seen += 1;
    }
    assert!(seen >= 4, "{seen} example specs");
}
