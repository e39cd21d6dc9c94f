//! `hysfit cycles` on the command line: the table of a record the test
//! writes itself (a linear spring–damper, whose W and K_sec have closed
//! forms), the shipped growing-cycles record, and bad input (exit 2, one
//! line, nothing written).

use std::f64::consts::PI;
use std::path::Path;

mod util;
use util::*;

/// F = k δ + b δ̇, δ = X sin 2πft at f = 1 Hz, 200 samples a cycle (the
/// peaks on samples), 6 cycles.
fn write_linear(dir: &Path, k: f64, b: f64, x: f64) {
    let mut s = String::from("time_s,displacement_m,force_N\n");
    for i in 0..=1200 {
        let t = i as f64 / 200.0;
        let w = 2.0 * PI;
        let d = x * (w * t).sin();
        s.push_str(&format!("{t},{d:e},{:e}\n", k * d + b * x * w * (w * t).cos()));
    }
    std::fs::write(dir.join("lin.csv"), s).unwrap();
}

#[test]
fn a_linear_record_gives_the_closed_forms_in_the_csv_and_the_json() {
    let d = tempfile::tempdir().unwrap();
    let (k, b, x) = (2e5, 2e3, 4e-3);
    write_linear(d.path(), k, b, x);
    let r = hysfit(d.path(), &["cycles", "lin.csv", "--csv", "cycles.csv", "--plot", "cycles.png", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let png = std::fs::read(d.path().join("cycles.png")).unwrap();
    assert!(png.starts_with(&[0x89, b'P', b'N', b'G']), "cycles.png is not a PNG");
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let rows = j["cycles"].as_array().unwrap();
    // 12 peaks, the first at sample 51: 5 full cycles
    assert_eq!(rows.len(), 5);
    // W = π b ω X²; the trapezoid on 200 samples a cycle is within
    // (2π/200)²/12 ≈ 8e-5 relative: tolerance 2e-4. K_sec = k: δ̇ = 0 at the
    // sampled peaks; the CSV's 15-digit numbers bound it to 1e-9.
    let w = PI * b * 2.0 * PI * x * x;
    for row in rows {
        let e = row["energy_J"].as_f64().unwrap();
        assert!((e - w).abs() < 2e-4 * w, "W {e} vs {w}");
        let ks = row["secant_stiffness_N_per_m"].as_f64().unwrap();
        assert!((ks - k).abs() < 1e-9 * k, "K_sec {ks}");
        assert!((row["amplitude_m"].as_f64().unwrap() - x).abs() < 1e-12);
    }
    let csv = std::fs::read_to_string(d.path().join("cycles.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 6);
    assert!(lines[0].starts_with("cycle,first_sample,last_sample,amplitude_m"), "{}", lines[0]);
    assert!(lines[0].ends_with("secant_stiffness_N_per_m,energy_J"));
}

#[test]
fn the_shipped_growing_cycles_record() {
    // datasets/synth_bw_cycles.csv: 36 periods of δ = a(t) sin 2πt, a from
    // 0.5 to 10 mm (datasets/README.md): counted from the first reversal,
    // 35 full cycles, the amplitude growing by 9.5 mm / 36 ≈ 0.264 mm a
    // cycle (within 5 %: the 2 % force noise does not move δ, but the peaks
    // fall between the 50 samples of a cycle)
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let r = hysfit(root, &["cycles", "datasets/synth_bw_cycles.csv", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let rows = j["cycles"].as_array().unwrap();
    assert_eq!(rows.len(), 35);
    let amp: Vec<f64> = rows.iter().map(|r| r["amplitude_m"].as_f64().unwrap()).collect();
    for w in amp.windows(2) {
        let step = w[1] - w[0];
        assert!((step - 9.5e-3 / 36.0).abs() < 0.05 * 9.5e-3 / 36.0, "step {step}");
    }
    // the energy grows with the amplitude, and the backbone rises with δ
    let e: Vec<f64> = rows.iter().map(|r| r["energy_J"].as_f64().unwrap()).collect();
    assert!(e.windows(2).all(|w| w[1] > w[0]), "{e:?}");
    let bb = j["backbone"].as_array().unwrap();
    let first = (bb[0]["delta_m"].as_f64().unwrap(), bb[0]["force_N"].as_f64().unwrap());
    let last = bb.last().map(|p| (p["delta_m"].as_f64().unwrap(), p["force_N"].as_f64().unwrap())).unwrap();
    assert!(first.0 < 0.0 && first.1 < 0.0 && last.0 > 0.0 && last.1 > 0.0);
}

#[test]
fn bad_input_exits_2_with_one_line_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    write_linear(d.path(), 1e5, 1e3, 1e-3);
    for (args, needle) in [
        (vec!["cycles", "lin.csv", "--threshold", "0.7", "--csv", "out.csv"], "threshold"),
        (vec!["cycles", "missing.csv"], "missing.csv"),
        (vec!["cycles", "lin.csv", "--csv", "lin.csv"], "lin.csv"),
        (vec!["cycles", "lin.csv", "--columns", "1,9"], "9"),
    ] {
        let before = std::fs::read(d.path().join("lin.csv")).unwrap();
        let r = hysfit(d.path(), &args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        let lines: Vec<&str> = r.stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{args:?}: {}", r.stderr);
        assert!(lines[0].starts_with("hysfit: error:") && lines[0].contains(needle), "{args:?}: {}", lines[0]);
        assert_eq!(entries(d.path()), ["lin.csv"], "{args:?}");
        assert_eq!(std::fs::read(d.path().join("lin.csv")).unwrap(), before);
    }
}
