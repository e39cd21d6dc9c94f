//! Identification (docs/model.md §7), with the library's own settings:
//!
//! * `identify gbw, 10 000 samples`: output-error fit of the generalised
//!   Bouc–Wen law (multi-start, defaults) to a synthetic record of 10 001 samples
//!   (a gbw element under growing cycles 0.5 → 10 mm at 1 Hz, 100 s at
//!   100 Hz, 2 % force noise);
//! * `identify auto, 10 000 samples`: all five laws on the same record,
//!   the best by BIC (as `hysfit identify --model auto`);
//! * `identify bwbn, 5 000 samples`: the degrading, pinching law (nested
//!   stages, docs/model.md §8) on a synthetic record of 5 001 samples (a
//!   bwbn element with δ_ν = 5·10⁻³ /J, δ_η = 3·10⁻³ /J, ζ_s = 0.6 under
//!   growing cycles 0.5 → 10 mm at 1 Hz, 50 s at 100 Hz, 2 % noise): target
//!   ≤ 10 s;
//! * `response --element 7, 120 s ride`: element 7 of the paper's gbw
//!   vehicle fitted (k, α, c) to a 120 s response of the vehicle with that
//!   element's α halved, seven body and bogie channels at 100 Hz, the
//!   multi-start search with the settings of `hysfit identify --response …
//!   --element 7` (Levenberg–Marquardt, then Nelder–Mead);
//! * `response --locate, 120 s ride`: the same response, screening all eight
//!   elements and refining the best two (`hysfit identify --locate`).
//!
//! The calibration, the track and the measured response are made outside
//! the timed part. Run: `cargo bench --bench identify`.

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use hysfit::fit::{FitOptions, Solver};
use hysfit::hysteresis::{BoucWen, BoucWenBaberNoori, Element, GeneralizedBoucWen, ModelKind};
use hysfit::identify::response::{default_free, identify_element, locate, Response, RideSetup};
use hysfit::identify::synth::{synthesize, Excitation, SynthOptions};
use hysfit::identify::{identify, identify_auto, IdentifyOptions};
use hysfit::io::config::Config;
use hysfit::vehicle::{Group, Vehicle};
use std::hint::black_box;
use std::time::Duration;

/// Channels of the measured response: car body and both bogies.
const CHANNELS: [&str; 7] = ["y_C_m", "theta_C_rad", "phi_C_rad", "y_1_m", "phi_1_rad", "y_2_m", "phi_2_rad"];

fn bench_force(c: &mut Criterion) {
    let e = Element::Gbw(GeneralizedBoucWen {
        k: 1.5e5,
        alpha: 0.2,
        n: 1.0,
        c: 1000.0,
        beta_vec: GeneralizedBoucWen::beta_from_psi([0.35, -0.5, 0.40, 0.45, 0.05, 0.55]).unwrap(),
        a: 1.0,
        b: 0.0,
    });
    let x = Excitation::Cycles { a0_m: 0.5e-3, a1_m: 10e-3, freq_hz: 1.0 };
    let o = SynthOptions { duration_s: 100.0, rate_hz: 100.0, noise: 0.02, seed: 1 };
    let rec = synthesize(&e, &x, &o).unwrap();
    assert_eq!(rec.len(), 10_001);
    let opts = IdentifyOptions::default();

    let mut g = c.benchmark_group("identify_record");
    g.sample_size(10).measurement_time(Duration::from_secs(30)).sampling_mode(SamplingMode::Flat);
    g.bench_function("identify gbw, 10 000 samples", |b| {
        b.iter(|| identify(black_box(&rec), ModelKind::Gbw, &opts).unwrap())
    });
    g.measurement_time(Duration::from_secs(60));
    g.bench_function("identify auto, 10 000 samples", |b| {
        b.iter(|| identify_auto(black_box(&rec), &ModelKind::ALL, &opts).unwrap())
    });
    let worn = Element::Bwbn(BoucWenBaberNoori {
        bw: BoucWen { n: 1.2, beta: 300.0, gamma: 200.0, ..Default::default() },
        delta_nu: 5e-3,
        delta_eta: 3e-3,
        zeta_s: 0.6,
        p: 0.05,
        q: 0.1,
        psi_p: 2e-3,
        lambda: 0.3,
        ..Default::default()
    });
    let o = SynthOptions { duration_s: 50.0, ..o };
    let rec = synthesize(&worn, &x, &o).unwrap();
    assert_eq!(rec.len(), 5_001);
    g.bench_function("identify bwbn, 5 000 samples", |b| b.iter(|| identify(black_box(&rec), ModelKind::Bwbn, &opts).unwrap()));
    g.finish();
}

fn bench_response(c: &mut Criterion) {
    let cfg = Config::paper();
    // the paper's gbw elements of groups A and B, calibrated as the CLI does
    let group: Vec<Element> = Group::ALL
        .into_iter()
        .map(|g| {
            let cal = cfg.calibration(ModelKind::Gbw, g, cfg.solver.objective).unwrap();
            let o =
                FitOptions { seed: Config::calibration_seed(cfg.solver.seed, ModelKind::Gbw, g), ..cfg.fit_options() };
            hysfit::calibrate::calibrate(&cal, &o).unwrap().element
        })
        .collect();
    let elements: [Element; 8] = std::array::from_fn(|i| group[if i < 4 { 0 } else { 1 }].clone());
    let healthy_7 = elements[6].clone();
    let vehicle = Vehicle { params: cfg.vehicle, elements };
    let speed = cfg.speed();
    // the track of the CLI: the response's duration plus 1 s
    let profile = cfg.track.generate(cfg.vehicle.wheelbase(), &speed, 121.0).unwrap();
    let ride = RideSetup { vehicle, profile: &profile, speed, opts: cfg.sim_options().unwrap() };

    // the measured response: element 7 (index 6) with its alpha halved
    let mut damaged = healthy_7.clone();
    match &mut damaged {
        Element::Gbw(e) => e.alpha *= 0.5,
        other => panic!("element 7 is not gbw: {other:?}"),
    }
    let time: Vec<f64> = (0..=12_000).map(|i| i as f64 / 100.0).collect();
    // a probe of the right grid and channels (values only need to be valid)
    let probe = Response::new(
        &time,
        CHANNELS.iter().map(|n| (n.to_string(), time.iter().map(|t| 1.0 + t).collect())).collect(),
    )
    .unwrap();
    let sim = ride.channels(&probe, Some((6, &damaged))).unwrap();
    let response = Response::new(&time, CHANNELS.iter().map(|n| n.to_string()).zip(sim).collect()).unwrap();

    // the settings of `hysfit identify --response` (src/cli/identify.rs)
    let opts = FitOptions {
        solver: Solver::Lm,
        nm_max_iterations: 100,
        nm_restarts: 0,
        nm_sd_tolerance: 1e-6,
        ..Default::default()
    };

    let mut g = c.benchmark_group("identify_response");
    // each iteration is ~10 s: 10 samples of one iteration each
    g.sample_size(10).measurement_time(Duration::from_secs(120)).sampling_mode(SamplingMode::Flat);
    g.bench_function("response --element 7, 120 s ride", |b| {
        b.iter(|| {
            identify_element(&ride, black_box(&response), 6, &healthy_7, default_free(&healthy_7), &opts).unwrap()
        })
    });
    g.bench_function("response --locate, 120 s ride", |b| {
        b.iter(|| locate(&ride, black_box(&response), 2, &opts).unwrap())
    });
    g.finish();
}

criterion_group! {
    name = benches;
    // criterion's HTML plots need a system font, which the crate's plotters
    // features leave out; the numbers are printed on stdout
    config = Criterion::default().without_plots();
    targets = bench_force, bench_response
}
criterion_main!(benches);
