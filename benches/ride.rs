//! One-hour rides of the paper (10 → 25 → 10 m/s, good track, seed 2026,
//! 100 Hz output), one core, for each law with the elements calibrated by
//! the embedded config. Targets: linear ≤ 0.5 s, each hysteretic law ≤ 2 s.
//! The bilinear and gbw rides show the event handling at work (yield and
//! sgn δ switches are located, not left to the error control).
//! `bwbn degrading`: every element the calibrated bw with degradation and
//! pinching added (δ_ν = 10⁻⁴ /J, δ_η = 5·10⁻⁵ /J, ζ_s = 0.3, p = 10⁻² /J,
//! q = 0.1, ψ_p = 1 mm, λ = 0.5), ε in the state of all eight: target ≤ 2 s.
//!
//! Run: `cargo bench --bench ride`.

use criterion::{criterion_group, criterion_main, Criterion};
use hysfit::calibrate::calibrate_many;
use hysfit::hysteresis::{BoucWenBaberNoori, Element, ModelKind};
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
    let profile = cfg.track.generate(l, &speed, duration).unwrap();
    let opts = cfg.sim_options().unwrap();
    let mut g = c.benchmark_group("one_hour_ride");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    let worn = |e: &Element| match e {
        Element::Bw(bw) => Element::Bwbn(BoucWenBaberNoori {
            bw: *bw,
            delta_nu: 1e-4,
            delta_eta: 5e-5,
            zeta_s: 0.3,
            p: 1e-2,
            q: 0.1,
            psi_p: 1e-3,
            lambda: 0.5,
            ..Default::default()
        }),
        other => other.clone(),
    };
    let mut vehicles: Vec<(String, Vehicle)> = ModelKind::ALL
        .iter()
        .map(|&m| (m.name().to_string(), Vehicle { params: cfg.vehicle, elements: std::array::from_fn(|i| el[&(m, Vehicle::group_of(i))].clone()) }))
        .collect();
    let elements: [Element; 8] = std::array::from_fn(|i| worn(&el[&(ModelKind::Bw, Vehicle::group_of(i))]));
    vehicles.push(("bwbn degrading".into(), Vehicle { params: cfg.vehicle, elements }));
    for (name, v) in vehicles {
        g.bench_function(name, |b| {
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
