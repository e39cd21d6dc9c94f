//! Track generation speed (target: well under 1 s for the paper's 67.5 km
//! ride at 0.05 m, both rails: 2.7 M nodes). The figure used to be a timed
//! test, flaky on a loaded machine; it is measured here.
//!
//! Run: `cargo bench --bench track`.

use criterion::{criterion_group, criterion_main, Criterion};
use hysfit::track::{spatial_filter, OreB176};
use std::hint::black_box;

fn bench_track(c: &mut Criterion) {
    let ore = OreB176::good();
    let mut g = c.benchmark_group("track");
    g.sample_size(10);
    g.bench_function("spatial ORE B176, 67.5 km at 0.05 m, both rails", |b| {
        b.iter(|| spatial_filter(black_box(&ore), 0.0, 67_500.0, 0.05, 1).unwrap())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench_track
}
criterion_main!(benches);
