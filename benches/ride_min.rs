//! The minimum (and median) time of many one-hour rides of the paper per
//! law, one core: the figure a noisy machine still measures reliably, as
//! `cargo bench --bench ride`'s criterion means do not when the machine's
//! speed drifts. The rides are those of `benches/ride.rs` (10 → 25 → 10
//! m/s, good track, seed 2026, 100 Hz output, the elements calibrated by
//! the embedded config), the laws taken in turn, `RIDE_ROUNDS` rounds
//! (default 8) of 3 rides each. Also prints the ratio to the linear ride
//! (issue 14's target: ≤ 0.5 s and ≤ 1.5×).
//!
//! Then the same rides recorded as `hysfit simulate` records them
//! ([`record_ride`]: the statistics of every channel, the Welch PSDs of
//! the config's channels, the comfort of the three car-body points): the
//! CLI's work but for the process's start, the config and the track's
//! generation.
//!
//! Run: `RAYON_NUM_THREADS=1 cargo bench --bench ride_min`.

use hysfit::hysteresis::ModelKind;
use hysfit::io::config::Config;
use hysfit::study::ride::{record_ride, Course, Recording};
use hysfit::vehicle::channels::COMFORT_CHANNELS;
use hysfit::vehicle::excitation::TrackExcitation;
use hysfit::vehicle::model::simulate;
use hysfit::vehicle::Vehicle;
use std::time::Instant;

fn main() {
    let rounds: usize = std::env::var("RIDE_ROUNDS").ok().and_then(|s| s.parse().ok()).unwrap_or(8);
    let cfg = Config::paper();
    let laws = [ModelKind::Linear, ModelKind::Bilinear, ModelKind::Bw, ModelKind::Ww, ModelKind::Gbw];
    let el = hysfit::study::group_laws(&cfg, &laws, None).expect("the embedded config calibrates");
    let speed = cfg.speed();
    let duration = cfg.ride.duration_s;
    let l = cfg.vehicle.wheelbase();
    let profile = cfg.track.generate(l, &speed, duration).unwrap();
    let opts = cfg.sim_options().unwrap();
    let vehicles: Vec<Vehicle> =
        laws.iter().map(|&m| Vehicle { params: cfg.vehicle, elements: std::array::from_fn(|i| el[&(m, Vehicle::group_of(i))].clone()) }).collect();
    let mut times = vec![Vec::new(); laws.len()];
    for _ in 0..rounds {
        for (v, t) in vehicles.iter().zip(&mut times) {
            for _ in 0..3 {
                let mut ex = TrackExcitation::new(&profile, speed, l, duration).unwrap();
                let t0 = Instant::now();
                let mut n = 0u64;
                simulate(v, &mut ex, duration, &opts, &mut |_| n += 1).unwrap();
                t.push(t0.elapsed().as_secs_f64());
                assert_eq!(n, 360_001);
            }
        }
    }
    report(&format!("one-hour ride, {} rides per law", 3 * rounds), &laws, &mut times);
    let course = Course { profile: &profile, speed, duration_s: duration };
    let recording =
        Recording { psd_channels: cfg.output.psd_channels.clone(), window: None, comfort_channels: COMFORT_CHANNELS.map(String::from).to_vec() };
    let mut times = vec![Vec::new(); laws.len()];
    for _ in 0..rounds {
        for ((m, v), t) in laws.iter().zip(&vehicles).zip(&mut times) {
            let t0 = Instant::now();
            let r = record_ride(*m, v, &course, &opts, &recording, &mut |_| {}).unwrap();
            t.push(t0.elapsed().as_secs_f64());
            assert_eq!(r.comfort.len(), 3);
        }
    }
    report(&format!("the same, recorded as `simulate` does, {rounds} rides per law"), &laws, &mut times);
}

/// The minimum and median of each law's times, and the minima's ratio to
/// the linear ride's (the first law).
fn report(what: &str, laws: &[ModelKind], times: &mut [Vec<f64>]) {
    for t in times.iter_mut() {
        t.sort_by(f64::total_cmp);
    }
    let lin = times[0][0];
    println!("{what}: minimum / median, ratio of the minima to linear");
    for (m, t) in laws.iter().zip(times.iter()) {
        println!("  {:9} {:.3} s / {:.3} s  {:.2}x", m.name(), t[0], t[t.len() / 2], t[0] / lin);
    }
}
