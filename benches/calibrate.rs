//! The eight calibrations of `hysfit calibrate --model all --group all`
//! (the multi-start search of the embedded paper config), as the binary runs them: in parallel
//! on all cores. Target: ≤ 3 s wall on the 2-core machine. The end-to-end
//! figure of the binary (process start, output) is measured with `time` in
//! the README.
//!
//! Run: `cargo bench --bench calibrate`.

use criterion::{criterion_group, criterion_main, Criterion};
use hysfit::calibrate::calibrate_many;
use hysfit::hysteresis::ModelKind;
use hysfit::io::config::Config;
use std::time::Duration;
use hysfit::vehicle::Group;

fn bench_calibrate(c: &mut Criterion) {
    let cfg = Config::paper();
    let mut jobs = Vec::new();
    for m in ModelKind::NONLINEAR {
        for g in Group::ALL {
            let cal = cfg.calibration(m, g, cfg.solver.objective).unwrap();
            let mut o = cfg.fit_options();
            o.seed = Config::calibration_seed(o.seed, m, g);
            jobs.push((cal, o));
        }
    }
    let mut g = c.benchmark_group("calibrate");
    g.sample_size(10).measurement_time(Duration::from_secs(30));
    g.bench_function("all_laws_both_groups", |b| {
        b.iter(|| {
            let r = calibrate_many(&jobs, &|_| {});
            assert!(r.iter().all(|r| r.is_ok()));
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // criterion's HTML plots need a system font, which the crate's plotters
    // features leave out; the numbers are printed on stdout
    config = Criterion::default().without_plots();
    targets = bench_calibrate
}
criterion_main!(benches);
