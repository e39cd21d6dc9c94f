//! `hysfit simulate` on the command line: bad inputs exit 2 with one line
//! and write nothing; a short ride writes the documented files and JSON.

use std::path::Path;

mod util;
use util::*;

/// Exit 2, exactly one stderr line naming `needle`, and only `keep` left in the folder.
fn assert_bad(r: &Run, needle: &str, dir: &Path, keep: &[&str]) {
    assert_eq!(r.code, 2, "stderr: {}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{:?}", r.stderr);
    assert!(lines[0].starts_with("hysfit: error:") && lines[0].contains(needle), "{}", lines[0]);
    assert_eq!(entries(dir), keep.iter().map(|s| s.to_string()).collect::<Vec<_>>());
}

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

/// A profile long enough for a short ride: 0.5 m nodes from −30 m to `end`.
fn track_csv(end: f64) -> String {
    let mut s = String::from("distance_m,left_m,right_m\n");
    let mut x = -30.0;
    while x <= end {
        s.push_str(&format!("{x},{},{}\n", 1e-3 * (0.3 * x).sin(), 1e-3 * (0.21 * x).cos()));
        x += 0.5;
    }
    s
}

#[test]
fn track_distance_not_increasing_is_named_with_its_line() {
    let d = tempfile::tempdir().unwrap();
    let mut t = track_csv(300.0);
    t = t.replacen("\n-29.5,", "\n-30,", 1); // line 3 repeats the distance of line 2
    write(d.path(), "t.csv", &t);
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--track", "t.csv", "--duration", "10", "--speed", "10", "--out", "o"]);
    assert_bad(&r, "line 3", d.path(), &["t.csv"]);
}

#[test]
fn track_nan_is_named_with_its_line() {
    let d = tempfile::tempdir().unwrap();
    let t = track_csv(300.0).replacen("\n-29,", "\n-29,NaN,0\n-28.9,", 1);
    write(d.path(), "t.csv", &t);
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--track", "t.csv", "--duration", "10", "--speed", "10", "--out", "o"]);
    assert_bad(&r, "t.csv", d.path(), &["t.csv"]);
    assert!(r.stderr.contains("line "), "{}", r.stderr);
}

#[test]
fn track_too_short_for_the_ride_is_reported() {
    let d = tempfile::tempdir().unwrap();
    write(d.path(), "t.csv", &track_csv(50.0));
    // 10 s at 10 m/s needs 100 m
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--track", "t.csv", "--duration", "10", "--speed", "10", "--out", "o"]);
    assert_bad(&r, "t.csv", d.path(), &["t.csv"]);
    assert!(r.stderr.contains("needs"), "{}", r.stderr);
}

#[test]
fn bad_config_is_rejected_before_anything_is_written() {
    let d = tempfile::tempdir().unwrap();
    let cfg = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/paper.toml")).unwrap();
    write(d.path(), "c.toml", &cfg.replace("body_mass_kg = 16100.0", "body_mass_kg = -1.0"));
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--config", "c.toml", "--duration", "10", "--out", "o"]);
    assert_bad(&r, "body_mass_kg", d.path(), &["c.toml"]);
    write(d.path(), "c.toml", &cfg.replace("[ride]", "[ride]\nspeed_limit = 3"));
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--config", "c.toml", "--duration", "10", "--out", "o"]);
    assert_bad(&r, "speed_limit", d.path(), &["c.toml"]);
}

#[test]
fn bad_element_override_and_flags_exit_2() {
    let d = tempfile::tempdir().unwrap();
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--element", "9=x.toml", "--duration", "10"]);
    assert_bad(&r, "1..8", d.path(), &[]);
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--track-quality", "awful", "--duration", "10"]);
    assert_bad(&r, "awful", d.path(), &[]);
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--psd", "nonsense", "--duration", "10"]);
    assert_bad(&r, "nonsense", d.path(), &[]);
}

/// A 30 s linear ride writes the documented files, the CSV columns carry
/// units, and the JSON has the documented keys.
#[test]
fn short_ride_writes_outputs_and_json() {
    let d = tempfile::tempdir().unwrap();
    let r = hysfit(
        d.path(),
        &["simulate", "--model", "linear", "--duration", "30", "--speed", "20", "--out", "o", "--json", "--export-track", "track.csv"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    for k in ["model", "duration_s", "distance_m", "seconds", "rhs_evaluations", "stats", "dominant_hz"] {
        assert!(j.get(k).is_some(), "key {k}");
    }
    assert!((j["distance_m"].as_f64().unwrap() - 600.0).abs() < 1e-9);
    assert_eq!(j["dominant_hz"]["F_7_N"].as_array().unwrap().len(), 3);
    let ts = std::fs::read_to_string(d.path().join("o/linear/timeseries.csv")).unwrap();
    let header = ts.lines().next().unwrap();
    for col in ["time_s", "y_C_m", "theta_C_rad", "delta_8_m", "F_7_N", "z_1_m", "u_front_left_m", "v_mps", "s_m", "y_C_mps"] {
        assert!(header.split(',').any(|c| c == col), "column {col} in {header}");
    }
    // 100 Hz for 30 s: samples at 0, 0.01, …, 30 s
    assert_eq!(ts.lines().count(), 1 + 3001);
    for f in ["stats.csv", "psd.csv", "dominant.csv"] {
        assert!(d.path().join("o/linear").join(f).exists(), "{f}");
    }
    assert!(d.path().join("o/summary.json").exists());
    let track = std::fs::read_to_string(d.path().join("track.csv")).unwrap();
    assert!(track.starts_with("distance_m,left_m,right_m\n"));
    // no temporary files left behind
    assert!(!entries(&d.path().join("o/linear")).iter().any(|e| e.starts_with('.')));
}
