//! What a study run costs: a 30-s scenario B run with its trace
//! (`simulate`) against the metrics-only run a study makes
//! (`simulate_metrics`), and the planning (checking) of the 21×21 gain map of
//! `examples/studies/gain-map-z.json`. Run with `cargo bench --bench study`.
//! The whole study's wall time is measured through the CLI (README, Studies).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("trace_or_not");
    g.sample_size(30);
    for ctl in ["proposed", "pd"] {
        let cfg = rotorlab::scenarios::config("B", ctl).expect("catalogued");
        g.bench_function(format!("{ctl}/simulate"), |b| {
            b.iter(|| rotorlab::simulate(black_box(&cfg)).expect("valid"))
        });
        g.bench_function(format!("{ctl}/simulate_metrics"), |b| {
            b.iter(|| rotorlab::sim::simulate_metrics(black_box(&cfg)).expect("valid"))
        });
    }
    g.finish();

    let spec = include_str!("../examples/studies/gain-map-z.json");
    let study = rotorlab::study::Study::from_json(spec).expect("example parses");
    let mut g = c.benchmark_group("study");
    g.sample_size(20);
    g.bench_function("plan_gain_map_21x21", |b| {
        b.iter(|| {
            black_box(&study)
                .plan(rotorlab::study::CLI_MAX_RUNS)
                .expect("valid")
        })
    });
    let plan = study.plan(rotorlab::study::CLI_MAX_RUNS).expect("valid");
    g.bench_function("config_of_one_run", |b| {
        b.iter(|| plan.config(black_box(220)).expect("valid"))
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
