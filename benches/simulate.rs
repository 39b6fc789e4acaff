//! Full 30-s catalogue runs (dt = 1e-3, trace at 100 Hz). The headline figure is
//! `scenario_B/proposed`: 25 neurons on six loops. Run with
//! `cargo bench --bench simulate` (`-- --quick` for a short profile).

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("scenario_B");
    g.sample_size(30);
    for ctl in rotorlab::scenarios::CONTROLLERS.map(|c| c.id) {
        let cfg = rotorlab::scenarios::config("B", ctl).expect("catalogued");
        g.bench_function(ctl, |b| {
            b.iter(|| rotorlab::simulate(black_box(&cfg)).expect("valid"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
