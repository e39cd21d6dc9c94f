//! The oscillator (docs/model.md §9):
//!
//! * `oscillate 153 000 samples`: a mass on the Bouc–Wen benchmark's
//!   published system (m = 2 kg; bw with k = 10⁵ N/m, α = 0.5, n = 1,
//!   β = 800, γ = −1100, b = 10 N s/m) from rest under a 153 000-sample
//!   linear sine sweep 5 → 150 Hz of 50 N at 750 Hz (the length of the
//!   benchmark's sweep test), the input a cubic spline, 8 RK4 steps a
//!   sample, as `hysfit oscillate` runs it: target ≤ 0.5 s;
//! * `identify --oscillator, benchmark 3 periods`: the law bw fitted to the
//!   first three periods of the shipped training record (24 576 samples),
//!   as `hysfit identify --oscillator … --periodic-samples 8192 --model bw`:
//!   target ≤ 30 s.
//!
//! Run: `cargo bench --bench oscillator`.

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use hysfit::hysteresis::{BoucWen, Element, ModelKind};
use hysfit::identify::oscillator::{identify_oscillator, OscillatorOptions};
use hysfit::oscillator::{Forcing, Oscillator, State};
use std::f64::consts::PI;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let published = Oscillator::new(2.0, Element::Bw(BoucWen { k: 1e5, alpha: 0.5, n: 1.0, beta: 800.0, gamma: -1100.0, a: 1.0, b: 10.0 })).unwrap();
    let (n, fs) = (153_000usize, 750.0);
    let duration = n as f64 / fs;
    let sweep: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / fs;
            50.0 * (2.0 * PI * (5.0 * t + 0.5 * (150.0 - 5.0) / duration * t * t)).sin()
        })
        .collect();
    let mut g = c.benchmark_group("oscillator");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.bench_function("oscillate 153 000 samples", |b| {
        b.iter(|| {
            let f = Forcing::new(sweep.clone(), fs, false, 8).unwrap();
            published.respond(&f, State::default()).unwrap().end
        })
    });
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/datasets/boucwen_benchmark_train_multisine.csv")).unwrap();
    let mut r = hysfit::io::oscillator_csv::parse_oscillator_csv(&text, "benchmark", None, None, true).unwrap();
    r.force.truncate(3 * 8192);
    r.displacement.truncate(3 * 8192);
    let opts = OscillatorOptions { periodic_samples: Some(8192), ..Default::default() };
    g.sampling_mode(SamplingMode::Flat).measurement_time(Duration::from_secs(60));
    g.bench_function("identify --oscillator, benchmark 3 periods", |b| b.iter(|| identify_oscillator(&r, ModelKind::Bw, &opts).unwrap().metrics.rmse_newton));
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().without_plots();
    targets = bench
}
criterion_main!(benches);
