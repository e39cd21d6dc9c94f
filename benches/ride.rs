//! One-hour rides of the paper (10 → 25 → 10 m/s, good track, seed 2026,
//! 100 Hz output), one core, for each law with the elements calibrated by
//! the embedded config. Targets: linear ≤ 0.5 s, each hysteretic law ≤ 2 s.
//! The bilinear and gbw rides show the event handling at work (yield and
//! sgn δ switches are located, not left to the error control).
//!
//! Run: `cargo bench --bench ride`.

use criterion::{criterion_group, criterion_main, Criterion};
use hysfit::calibrate::calibrate_many;
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::io::config::Config;
use hysfit::vehicle::excitation::TrackExcitation;
use hysfit::vehicle::model::simulate;
use hysfit::vehicle::{Group, Vehicle};
use std::collections::BTreeMap;
use std::time::Duration;

fn bench_ride(c: &mut Criterion) {
    let cfg = Config::paper();
    let mut jobs = Vec::new();
    for m in ModelKind::NONLINEAR {
        for g in Group::ALL {
            let cal = cfg.calibration(m, g, cfg.solver.objective).unwrap();
            let o = hysfit::fit::FitOptions { seed: Config::calibration_seed(cfg.solver.seed, m, g), ..cfg.fit_options() };
            jobs.push((cal, o));
        }
    }
    let mut el: BTreeMap<(ModelKind, Group), Element> = BTreeMap::new();
    for r in calibrate_many(&jobs, &|_| {}) {
        let r = r.unwrap();
        el.insert((r.model, r.group), r.element);
    }
    for g in Group::ALL {
        el.insert((ModelKind::Linear, g), Element::Linear(cfg.group(g).unwrap()));
    }
    let speed = cfg.speed();
    let duration = cfg.ride.duration_s;
    let l = cfg.vehicle.wheelbase();
    let profile =
        hysfit::track::spatial_filter(&cfg.track.ore().unwrap(), -l - 1.0, speed.distance(duration) + 1.0, cfg.track.ds_m, cfg.track.seed)
            .unwrap();
    let opts = cfg.sim_options().unwrap();
    let mut g = c.benchmark_group("one_hour_ride");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    for m in ModelKind::ALL {
        let elements: [Element; 8] = std::array::from_fn(|i| el[&(m, Vehicle::group_of(i))].clone());
        let v = Vehicle { params: cfg.vehicle, elements };
        g.bench_function(m.name(), |b| {
            b.iter(|| {
                let mut ex = TrackExcitation::new(&profile, speed, l, duration).unwrap();
                let mut n = 0u64;
                simulate(&v, &mut ex, duration, &opts, &mut |_| n += 1).unwrap();
                n
            })
        });
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // criterion's HTML plots need a system font, which the crate's plotters
    // features leave out; the numbers are printed on stdout
    config = Criterion::default().without_plots();
    targets = bench_ride
}
criterion_main!(benches);
