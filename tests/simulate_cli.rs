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
    for col in ["time_s", "y_C_m", "theta_C_rad", "delta_8_m", "F_7_N", "z_1_m", "u_front_left_m", "v_mps", "s_m", "y_C_mps", "a_body_front_left_mps2"] {
        assert!(header.split(',').any(|c| c == col), "column {col} in {header}");
    }
    // 100 Hz for 30 s: samples at 0, 0.01, …, 30 s
    assert_eq!(ts.lines().count(), 1 + 3001);
    for f in ["stats.csv", "psd.csv", "dominant.csv", "comfort.csv"] {
        assert!(d.path().join("o/linear").join(f).exists(), "{f}");
    }
    assert!(d.path().join("o/summary.json").exists());
    let track = std::fs::read_to_string(d.path().join("track.csv")).unwrap();
    assert!(track.starts_with("distance_m,left_m,right_m\n"));
    // no temporary files left behind
    assert!(!entries(&d.path().join("o/linear")).iter().any(|e| e.starts_with('.')));
}

/// The body accelerations whose comfort simulate reports, in its order.
const COMFORT: [&str; 3] = ["a_body_rear_mps2", "a_body_centre_mps2", "a_body_front_mps2"];

/// The six comfort keys of one channel in simulate's JSON.
const COMFORT_KEYS: [&str; 6] =
    ["sperling_wz", "iso2631_aw_mps2", "iso2631_vdv_mps1_75", "iso2631_crest_factor", "en12299_azp95_mps2", "en12299_nmv_vertical"];

/// Every comfort key of every body channel a finite positive number.
fn assert_comfort_json(comfort: &serde_json::Value) {
    let obj = comfort.as_object().unwrap_or_else(|| panic!("comfort is an object: {comfort}"));
    assert_eq!(obj.len(), COMFORT.len(), "{comfort}");
    for ch in COMFORT {
        for k in COMFORT_KEYS {
            let v = comfort[ch][k].as_f64().unwrap_or_else(|| panic!("comfort.{ch}.{k} in {comfort}"));
            assert!(v.is_finite() && v > 0.0, "comfort.{ch}.{k} = {v}");
        }
    }
}

/// A 30 s ride: comfort.csv has a line per 5 s window and a column per body
/// channel, the JSON and the tables carry the indices, and they are the
/// indices `hysfit comfort` gives of the ride's own timeseries.csv.
#[test]
fn a_ride_reports_the_comfort_of_the_body_accelerations() {
    let d = tempfile::tempdir().unwrap();
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--duration", "30", "--speed", "20", "--out", "o", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(r.stderr, "", "no note at 100 Hz");
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_comfort_json(&j["comfort"]);
    // the 5 s series is in comfort.csv, not in the JSON
    assert!(j["comfort"]["a_body_centre_mps2"].get("en12299_cc_mps2").is_none());
    let csv = std::fs::read_to_string(d.path().join("o/linear/comfort.csv")).unwrap();
    let mut lines = csv.lines();
    let want: Vec<String> =
        ["window_start_s".to_string(), "window_end_s".to_string()].into_iter().chain(COMFORT.iter().map(|c| format!("cc_{c}"))).collect();
    assert_eq!(lines.next().unwrap(), want.join(","));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect();
    // 3001 samples at 100 Hz: six whole windows of 500
    assert_eq!(rows.len(), 6);
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), 2 + COMFORT.len());
        assert_eq!((row[0], row[1]), (5.0 * i as f64, 5.0 * (i + 1) as f64));
        assert!(row[2..].iter().all(|v| v.is_finite() && *v > 0.0), "{row:?}");
    }
    // `hysfit comfort` of the time series (every _mps2 column; its cells
    // have 10 significant digits, so the indices agree to ~1e-9; asserted 1e-6)
    let c = hysfit(d.path(), &["comfort", "o/linear/timeseries.csv", "--json"]);
    assert_eq!(c.code, 0, "{}", c.stderr);
    let cj: serde_json::Value = serde_json::from_str(&c.stdout).unwrap();
    for ch in COMFORT {
        for k in COMFORT_KEYS {
            let (a, b) = (j["comfort"][ch][k].as_f64().unwrap(), cj[k][ch].as_f64().unwrap());
            assert!((a / b - 1.0).abs() < 1e-6, "{ch} {k}: simulate {a}, comfort {b}");
        }
        let series: Vec<f64> = cj["en12299_cc_mps2"][ch].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        let col = 2 + COMFORT.iter().position(|c| *c == ch).unwrap();
        for (row, b) in rows.iter().zip(&series) {
            assert!((row[col] / b - 1.0).abs() < 1e-6, "{ch}: {} vs {b}", row[col]);
        }
    }
    // the human tables name every channel
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--duration", "30", "--speed", "20"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let table = r.stdout.split("Ride comfort").nth(1).expect("a comfort table");
    for ch in COMFORT {
        assert!(table.lines().any(|l| l.trim_start().starts_with(ch)), "{ch} in {table}");
    }
}

/// Below 60 Hz (or shorter than one 5 s window) there is no comfort: one
/// note on stderr, `comfort` null, no comfort.csv.
#[test]
fn comfort_is_left_out_with_a_note_below_60_hz_and_5_s() {
    let d = tempfile::tempdir().unwrap();
    for (args, why) in [(["--rate", "50", "--duration", "10"], "50 Hz"), (["--rate", "100", "--duration", "3"], "shorter than one 5 s")] {
        let mut all = vec!["simulate", "--model", "linear", "--speed", "20", "--out", "o", "--json"];
        all.extend(args);
        let r = hysfit(d.path(), &all);
        assert_eq!(r.code, 0, "{}", r.stderr);
        let lines: Vec<&str> = r.stderr.lines().collect();
        assert_eq!(lines.len(), 1, "{}", r.stderr);
        assert!(lines[0].starts_with("hysfit: note: no comfort indices:") && lines[0].contains(why), "{}", lines[0]);
        let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
        assert!(j["comfort"].is_null(), "{}", j["comfort"]);
        assert!(!d.path().join("o/linear/comfort.csv").exists());
    }
}

/// All five laws: each ride has its comfort in the JSON array and its own
/// comfort.csv.
#[test]
fn every_law_gets_its_comfort() {
    let d = tempfile::tempdir().unwrap();
    let r = hysfit(d.path(), &["simulate", "--model", "all", "--duration", "10", "--speed", "20", "--out", "o", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let rides = j.as_array().unwrap();
    assert_eq!(rides.len(), 5);
    for ride in rides {
        assert_comfort_json(&ride["comfort"]);
        let law = ride["model"].as_str().unwrap();
        let csv = std::fs::read_to_string(d.path().join("o").join(law).join("comfort.csv")).unwrap();
        assert_eq!(csv.lines().count(), 1 + 2, "{law}: two 5 s windows in 10 s");
    }
}
