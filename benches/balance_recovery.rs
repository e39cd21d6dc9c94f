//! Recovery study of the force balance (`identify --response --balance`,
//! [`hysfit::identify::balance`]): random worn elements of the paper's
//! Bouc–Wen vehicle, located and fitted from their rides' deflections and
//! accelerometers, printed as Markdown.
//!
//! Each truth (seeded by `BALANCE_SEED`, default 1; `BALANCE_TRUTHS`
//! truths, default 40):
//! * one element, uniform over 1–8, of the calibrated bw vehicle, with k
//!   times U(0.6, 1), α times U(0.3, 1.5) (at most 1) and β times
//!   U(0.7, 1.3);
//! * a 40 s ride over its own track (the config's settings, seed 2026 + the
//!   truth's index) at rtol 1e-9, atol 1e-11 m; kept: the eight deflections,
//!   the body's four corner accelerometers and the two bogies';
//! * located and fitted twice: noise-free, and with white noise of 3 % of
//!   each channel's standard deviation and `--lowpass 10`.
//!
//! Printed per condition: how often the worn element is named, the
//! coverage of the 95 % intervals of k, α and β (the share of truths inside
//! them, over the located ones), the median and largest |k̂/k − 1|, and the
//! time per location (eight record fits). Progress goes to stderr.
//!
//! Run: `cargo bench --bench balance_recovery` (about 5 minutes on two
//! cores), `BALANCE_TRUTHS=8` for a quick look.

use hysfit::calibrate::calibrate;
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::identify::balance::ForceBalance;
use hysfit::identify::response::Response;
use hysfit::identify::IdentifyOptions;
use hysfit::io::config::Config;
use hysfit::vehicle::channels::{channel_names, channel_values};
use hysfit::vehicle::excitation::TrackExcitation;
use hysfit::vehicle::model::simulate;
use hysfit::vehicle::{Group, SimOptions, Vehicle};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Distribution, Normal};
use std::time::Instant;

const KEEP: [&str; 14] = [
    "delta_1_m", "delta_2_m", "delta_3_m", "delta_4_m", "delta_5_m", "delta_6_m", "delta_7_m", "delta_8_m",
    "a_body_rear_left_mps2", "a_body_rear_right_mps2", "a_body_front_left_mps2", "a_body_front_right_mps2",
    "a_bogie1_mps2", "a_bogie2_mps2",
];
const DURATION_S: f64 = 40.0;
const NOISE: f64 = 0.03;
const LOWPASS_HZ: f64 = 10.0;

fn env_or(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v.trim().parse().unwrap_or_else(|_| panic!("{name} = {v:?} is not a non-negative integer")),
        Err(_) => default,
    }
}

/// What one location gave.
struct Outcome {
    located: bool,
    inside: [bool; 3],
    k_error: f64,
    seconds: f64,
}

/// The kept channels of a ride of `vehicle` over the track of `seed`.
fn ride(cfg: &Config, vehicle: &Vehicle, seed: u64) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut track = cfg.track.clone();
    track.seed = seed;
    let speed = cfg.speed();
    let l = cfg.vehicle.wheelbase();
    let profile = track.generate(l, &speed, DURATION_S + 1.0).unwrap();
    let duration = DURATION_S + 0.005;
    let mut ex = TrackExcitation::new(&profile, speed, l, duration).unwrap();
    let opts = SimOptions { rtol: 1e-9, atol_m: 1e-11, ..cfg.sim_options().unwrap() };
    let names = channel_names();
    let idx: Vec<usize> = KEEP.iter().map(|k| names.iter().position(|n| n == k).unwrap()).collect();
    let (mut time, mut cols) = (Vec::new(), vec![Vec::new(); KEEP.len()]);
    simulate(vehicle, &mut ex, duration, &opts, &mut |s| {
        let v = channel_values(s);
        time.push(s.t);
        for (c, &i) in cols.iter_mut().zip(&idx) {
            c.push(v[i]);
        }
    })
    .unwrap();
    (time, cols)
}

fn locate(cfg: &Config, healthy: &Vehicle, truth: (usize, &Element), time: &[f64], cols: &[Vec<f64>], noise: f64, rng: &mut StdRng) -> Outcome {
    let channels: Vec<(String, Vec<f64>)> = KEEP
        .iter()
        .zip(cols)
        .map(|(n, c)| {
            let m = c.iter().sum::<f64>() / c.len() as f64;
            let sd = (c.iter().map(|x| (x - m).powi(2)).sum::<f64>() / c.len() as f64).sqrt();
            let v = if noise > 0.0 {
                let e = Normal::new(0.0, noise * sd).unwrap();
                c.iter().map(|x| x + e.sample(rng)).collect()
            } else {
                c.clone()
            };
            (n.to_string(), v)
        })
        .collect();
    let response = Response::new(time, channels).unwrap();
    let lowpass = (noise > 0.0).then_some(LOWPASS_HZ);
    let balance = ForceBalance::new(&response, &cfg.vehicle, lowpass).unwrap();
    let t0 = Instant::now();
    let report = balance.locate(&healthy.elements, &balance.observed(), &[], &IdentifyOptions::default()).unwrap();
    let seconds = t0.elapsed().as_secs_f64();
    let chosen = report.chosen();
    let (index, worn) = truth;
    let fit = chosen.report.chosen();
    let Element::Bw(w) = worn else { unreachable!("bw truths") };
    let inside = [("k", w.k), ("alpha", w.alpha), ("beta", w.beta)].map(|(name, t)| {
        fit.param(name).and_then(|e| e.ci95).is_some_and(|(lo, hi)| lo <= t && t <= hi)
    });
    let k_error = fit.param("k").map_or(f64::NAN, |e| e.value / w.k - 1.0);
    Outcome { located: chosen.element == index + 1, inside, k_error, seconds }
}

fn summary(name: &str, o: &[Outcome]) -> String {
    let n = o.len();
    let located: Vec<&Outcome> = o.iter().filter(|x| x.located).collect();
    let cover = |j: usize| {
        let m = located.iter().filter(|x| x.inside[j]).count();
        format!("{:.0} % ({m}/{})", 100.0 * m as f64 / located.len().max(1) as f64, located.len())
    };
    let mut errs: Vec<f64> = located.iter().map(|x| x.k_error.abs()).collect();
    errs.sort_by(f64::total_cmp);
    let median = errs.get(errs.len() / 2).copied().unwrap_or(f64::NAN);
    let max = errs.last().copied().unwrap_or(f64::NAN);
    let secs = o.iter().map(|x| x.seconds).sum::<f64>() / n as f64;
    format!(
        "| {name} | {n} | {} ({:.0} %) | {} | {} | {} | {:.2} % | {:.2} % | {secs:.1} |",
        located.len(),
        100.0 * located.len() as f64 / n as f64,
        cover(0),
        cover(1),
        cover(2),
        100.0 * median,
        100.0 * max
    )
}

fn main() {
    let truths = env_or("BALANCE_TRUTHS", 40) as usize;
    let seed = env_or("BALANCE_SEED", 1);
    let cfg = Config::paper();
    let mut groups = std::collections::BTreeMap::new();
    for g in Group::ALL {
        let cal = cfg.calibration(ModelKind::Bw, g, cfg.solver.objective).unwrap();
        let o = hysfit::fit::FitOptions { seed: Config::calibration_seed(cfg.solver.seed, ModelKind::Bw, g), ..cfg.fit_options() };
        groups.insert(g, calibrate(&cal, &o).unwrap().element);
    }
    let healthy = Vehicle { params: cfg.vehicle, elements: std::array::from_fn(|i| groups[&Vehicle::group_of(i)].clone()) };
    let mut rng = StdRng::seed_from_u64(seed);
    let (mut clean, mut noisy) = (Vec::new(), Vec::new());
    let t0 = Instant::now();
    for t in 0..truths {
        let index = rng.random_range(0..8);
        let Element::Bw(mut w) = healthy.elements[index].clone() else { unreachable!("bw vehicle") };
        w.k *= rng.random_range(0.6..1.0);
        w.alpha *= rng.random_range(0.3..1.0);
        w.beta *= rng.random_range(0.7..1.3);
        let worn = Element::Bw(w);
        let mut vehicle = healthy.clone();
        vehicle.elements[index] = worn.clone();
        let (time, cols) = ride(&cfg, &vehicle, 2026 + t as u64);
        let a = locate(&cfg, &healthy, (index, &worn), &time, &cols, 0.0, &mut rng);
        let b = locate(&cfg, &healthy, (index, &worn), &time, &cols, NOISE, &mut rng);
        eprintln!(
            "  #{t:<3} element {} k×{:.3} α {:.4}: clean {} k {:+.3} % inside {:?}; noisy {} k {:+.3} % inside {:?} ({:.0} s so far)",
            index + 1,
            w.k / match &healthy.elements[index] { Element::Bw(h) => h.k, _ => unreachable!() },
            w.alpha,
            if a.located { "located" } else { "MISSED" },
            100.0 * a.k_error,
            a.inside,
            if b.located { "located" } else { "MISSED" },
            100.0 * b.k_error,
            b.inside,
            t0.elapsed().as_secs_f64()
        );
        clean.push(a);
        noisy.push(b);
    }
    println!("| condition | truths | located | k covered | α covered | β covered | median \\|k̂/k − 1\\| | largest | s/location |");
    println!("|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    println!("{}", summary("noise-free", &clean));
    println!("{}", summary(&format!("3 % noise, --lowpass {LOWPASS_HZ}"), &noisy));
}
