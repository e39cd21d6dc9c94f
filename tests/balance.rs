//! The force balance (`identify --response --balance`, issue 9): a worn
//! element located and fitted from accelerometers and deflection
//! transducers alone, so that a track measured with error cannot mislead
//! it. Runs the real binary on a simulated ride.
//!
//! The "measured" ride: 40 s of the paper's Bouc–Wen vehicle (calibrated
//! here) with element 2 worn (k lowered by 30 %, α halved), simulated at
//! rtol 1e-9; kept are the eight deflections and six accelerometers (the
//! body's four corners, the two bogies).

use hysfit::hysteresis::{Element, ModelKind};
use hysfit::io::config::PAPER_TOML;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::path::Path;

mod util;
use util::*;

const KEEP: [&str; 15] = [
    "time_s", "delta_1_m", "delta_2_m", "delta_3_m", "delta_4_m", "delta_5_m", "delta_6_m", "delta_7_m", "delta_8_m",
    "a_body_rear_left_mps2", "a_body_rear_right_mps2", "a_body_front_left_mps2", "a_body_front_right_mps2",
    "a_bogie1_mps2", "a_bogie2_mps2",
];

/// Calibrate in `dir` (cal.toml), ride the worn vehicle, export its track;
/// returns the worn element.
fn ride(dir: &Path) -> Element {
    let r = hysfit(dir, &["calibrate", "--model", "bw", "--out", "cal.toml"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let set = hysfit::io::elements::parse_set(&std::fs::read_to_string(dir.join("cal.toml")).unwrap(), "cal.toml").unwrap();
    let Element::Bw(mut worn) = set[&hysfit::vehicle::Group::A][&ModelKind::Bw].to_element().unwrap() else { panic!("bw expected") };
    worn.k *= 0.7;
    worn.alpha *= 0.5;
    let worn = Element::Bw(worn);
    std::fs::write(dir.join("worn.toml"), hysfit::io::elements::element_to_toml(&worn)).unwrap();
    let tight = PAPER_TOML.replace("rtol = 1e-5", "rtol = 1e-9").replace("atol_m = 1e-7", "atol_m = 1e-11");
    assert_ne!(tight, PAPER_TOML, "the integrator lines of configs/paper.toml changed");
    std::fs::write(dir.join("tight.toml"), tight).unwrap();
    let r = hysfit(
        dir,
        &[
            "simulate", "--config", "tight.toml", "--calibrated", "cal.toml", "--model", "bw", "--element", "2=worn.toml",
            "--duration", "40", "--out", "ride", "--export-track", "track.csv",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    worn
}

/// The KEEP channels of the ride with white noise of `noise` times each
/// channel's standard deviation (seeded), as `name`.
fn measured(dir: &Path, noise: f64, name: &str) {
    std::fs::write(dir.join(name), noisy_channels(&dir.join("ride/bw/timeseries.csv"), &KEEP, noise, 9)).unwrap();
}

/// The track file with 0.5 mm RMS of white error on each rail (seeded).
fn erroneous_track(dir: &Path) {
    let text = std::fs::read_to_string(dir.join("track.csv")).unwrap();
    let mut lines = text.lines();
    let mut out = lines.next().unwrap().to_string() + "\n";
    let mut rng = StdRng::seed_from_u64(5);
    let e = Normal::new(0.0, 5e-4).unwrap();
    for l in lines {
        let c: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
        out += &format!("{},{:.9e},{:.9e}\n", c[0], c[1] + e.sample(&mut rng), c[2] + e.sample(&mut rng));
    }
    std::fs::write(dir.join("track_error.csv"), out).unwrap();
}

fn identify(dir: &Path, file: &str, extra: &[&str]) -> serde_json::Value {
    let mut args = vec!["identify", "--response", file, "--calibrated", "cal.toml", "--healthy", "bw", "--locate", "--balance", "--json"];
    args.extend(extra);
    let r = hysfit(dir, &args);
    assert_eq!(r.code, 0, "{}", r.stderr);
    serde_json::from_str(&r.stdout).unwrap()
}

/// The truth lies in the located fit's interval, which is narrower than
/// ±`half_width` (SI); prints the figures.
fn check_interval(doc: &serde_json::Value, name: &str, truth: f64, half_width: f64) {
    let fit = &doc["models"][0];
    let est = fit["params"][name].as_f64().unwrap();
    let ci = &fit["ci95"][name];
    let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
    println!("{name}: truth {truth:.6e}, estimate {est:.6e}, 95 % interval [{lo:.6e}, {hi:.6e}]");
    assert!(lo <= truth && truth <= hi, "{name}: truth {truth} outside [{lo}, {hi}]");
    assert!(hi - lo < 2.0 * half_width, "{name}: interval [{lo}, {hi}] wider than ±{half_width}");
}

#[test]
fn the_worn_element_is_located_over_an_erroneous_track_and_under_sensor_noise() {
    let dir = tmp();
    let d = dir.path();
    let Element::Bw(w) = ride(d) else { unreachable!() };
    measured(d, 0.0, "measured.csv");
    measured(d, 0.03, "noisy.csv");
    erroneous_track(d);

    // noise-free channels over a track with 0.5 mm of error (ignored, said
    // so): element 2, explaining 99.95 % of the healthy misfit (measured);
    // the rest is the laws run along 100 Hz samples, which miss the
    // deflections' turning points between them, and it leaves k 0.09 %
    // low (measured) inside its ±1.0 % interval (widened for that error).
    // The bounds on the widths (±2 % of k, ±0.05 on α, whose scale is 1)
    // keep the intervals informative
    let r = hysfit(
        d,
        &[
            "identify", "--response", "measured.csv", "--calibrated", "cal.toml", "--healthy", "bw", "--locate", "--balance", "--track",
            "track_error.csv", "--json", "--out", "found.toml", "--plot", "found.png",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    // the located element goes back into the twin, and the plot is a PNG
    let png = std::fs::read(d.join("found.png")).unwrap();
    assert_eq!(&png[..4], b"\x89PNG");
    let back = hysfit(d, &["simulate", "--calibrated", "cal.toml", "--model", "bw", "--element", "2=found.toml", "--duration", "5", "--json"]);
    assert_eq!(back.code, 0, "{}", back.stderr);
    assert!(r.stderr.contains("--track: no effect with --balance"), "{}", r.stderr);
    // noise-free deflections: no warning about noise in their upper band
    assert!(!r.stderr.contains("of its variance lies above"), "{}", r.stderr);
    let doc: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(doc["element"], 2, "{}", r.stdout);
    assert_eq!(doc["method"], "force_balance");
    assert_eq!(doc["observed_elements"].as_array().unwrap().len(), 8);
    let explained: Vec<f64> = doc["models"].as_array().unwrap().iter().map(|m| m["explained"].as_f64().unwrap()).collect();
    assert!(explained[0] > 0.999 && explained[1] < 0.1, "{explained:?}");
    check_interval(&doc, "k", w.k, 0.02 * w.k);
    check_interval(&doc, "alpha", w.alpha, 0.05);

    // 3 % white noise on every channel, the deflections low-passed at
    // 10 Hz: element 2 explains 89.5 % (measured; the next 5.5 %), and the
    // truth lies in the intervals, widened for the noise left on δ
    // (measured: k 146.7 kN/m in [127.1, 166.3] against 153.7; α 0.0023 in
    // [0, 0.0093] against 0.0048). The bounds (±15 % of k, ±0.05 on α)
    // keep them informative. Without the filter, another draw of this
    // noise biased k by −12 % and its interval missed the truth (the module
    // docs' reason for --lowpass).
    // without --lowpass, the noisy deflections are noticed (3 % white noise
    // puts 4e-4 of a deflection's variance above 25 Hz; the warning's
    // threshold is 1e-4)
    let r = hysfit(d, &["identify", "--response", "noisy.csv", "--calibrated", "cal.toml", "--healthy", "bw", "--locate", "--balance", "--json"]);
    assert!(r.stderr.contains("of its variance lies above 25 Hz") && r.stderr.contains("give --lowpass"), "{}", r.stderr);
    let doc = identify(d, "noisy.csv", &["--lowpass", "10"]);
    assert_eq!(doc["element"], 2);
    assert_eq!(doc["lowpass_hz"], 10.0);
    let explained: Vec<f64> = doc["models"].as_array().unwrap().iter().map(|m| m["explained"].as_f64().unwrap()).collect();
    assert!(explained[0] > 0.8 && explained[1] < 0.1, "{explained:?}");
    check_interval(&doc, "k", w.k, 0.15 * w.k);
    check_interval(&doc, "alpha", w.alpha, 0.05);
}

#[test]
fn balance_flags_and_channels_are_checked() {
    let dir = tmp();
    let d = dir.path();
    let time: Vec<String> = (0..200).map(|i| format!("{},{:e}", i as f64 / 100.0, 1e-3 * (i as f64 * 0.1).sin())).collect();
    std::fs::write(d.join("r.csv"), "time_s,y_C_m\n".to_string() + &time.join("\n") + "\n").unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["identify", "--response", "r.csv", "--locate", "--lowpass", "10"], "--lowpass needs --balance"),
        (&["identify", "r.csv", "--balance"], "--balance needs --response"),
        (&["identify", "--response", "r.csv", "--locate", "--balance"], "the force balance needs an accelerometer"),
        (&["identify", "--response", "r.csv", "--locate", "--balance", "--lowpass", "80"], "lowpass"),
    ];
    for (args, expect) in cases {
        let r = hysfit(d, args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(expect) && r.stderr.lines().count() == 1, "{args:?}: {}", r.stderr);
    }
}
