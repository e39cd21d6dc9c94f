//! `hysfit comfort` on the command line: a sine record whose indices have
//! closed forms (Sperling's W_z = 3.21 for 1 m/s² at 1 Hz, a_w =
//! A|W_k|/√2), several columns keyed by name, the 5 s series of `--out`,
//! and bad input (exit 2, one line naming the problem, nothing written).

use hysfit::signal::comfort::Weighting;
use std::f64::consts::{PI, SQRT_2};
use std::path::Path;

mod util;
use util::*;

/// 60 s at 100 Hz: `body_mps2` = sin(2π t) (1 m/s² peak at 1 Hz) and
/// `bogie_mps2` = 0.5 sin(2π 4 t), beside a time column and a text column.
fn write_ride(dir: &Path) {
    let mut s = String::from("# two vertical accelerations\ntime_s,body_mps2,bogie_mps2,note\n");
    for i in 0..6000 {
        let t = i as f64 / 100.0;
        s.push_str(&format!("{t},{},{},x\n", (2.0 * PI * t).sin(), 0.5 * (2.0 * PI * 4.0 * t).sin()));
    }
    std::fs::write(dir.join("ride.csv"), s).unwrap();
}

fn json(stdout: &str) -> serde_json::Value {
    serde_json::from_str(stdout).expect("valid JSON")
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn a_sine_gives_sperling_3_21_and_the_weighted_rms() {
    let d = tmp();
    write_ride(d.path());
    let r = hysfit(d.path(), &["comfort", "ride.csv", "--columns", "time_s,body_mps2", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j = json(&r.stdout);
    assert_eq!((num(&j["rate_hz"]), num(&j["window_s"]), j["samples"].as_u64()), (100.0, 5.0, Some(6000)));
    // Sperling of 1 m/s² at 1 Hz: 3.21 (±0.005, the task's value)
    let wz = num(&j["sperling_wz"]);
    assert!((wz - 3.21).abs() < 0.005, "W_z {wz}");
    // a_w = |W_k(1 Hz)|/√2 = 0.482/√2 (ISO 2631-1 Table 3); the filter's
    // start transient at 1 Hz over 60 s makes it 0.17 % low (measured);
    // asserted 0.5 %
    let wk = Weighting::wk().magnitude(1.0);
    assert!((wk - 0.482).abs() < 5e-4, "|W_k(1 Hz)| {wk}");
    let aw = num(&j["iso2631_aw_mps2"]);
    assert!((aw / (wk / SQRT_2) - 1.0).abs() < 5e-3, "a_w {aw} vs {}", wk / SQRT_2);
    // VDV = |W_k| (3T/8)^¼ and a_ZP95 = |W_b|/√2 of a steady sine (0.5 %)
    let vdv = num(&j["iso2631_vdv_mps1_75"]);
    assert!((vdv / (wk * (3.0 * 60.0 / 8.0f64).powf(0.25)) - 1.0).abs() < 5e-3, "VDV {vdv}");
    let azp95 = num(&j["en12299_azp95_mps2"]);
    assert!((azp95 / (Weighting::wb().magnitude(1.0) / SQRT_2) - 1.0).abs() < 5e-3, "a_ZP95 {azp95}");
    assert_eq!(num(&j["en12299_nmv_vertical"]), 6.0 * azp95);
    // the series: one value per full 5 s window
    assert_eq!(j["en12299_cc_mps2"].as_array().map(Vec::len), Some(12));
    assert!(num(&j["iso2631_crest_factor"]) > SQRT_2);
    // the human table names the column and the indices
    let r = hysfit(d.path(), &["comfort", "ride.csv", "--columns", "time_s,body_mps2"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("body_mps2") && r.stdout.contains("3.212") && r.stdout.contains("N_MV,z"), "{}", r.stdout);
}

#[test]
fn several_columns_give_objects_keyed_by_column() {
    let d = tmp();
    write_ride(d.path());
    let r = hysfit(d.path(), &["comfort", "ride.csv", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j = json(&r.stdout);
    assert_eq!(j["columns"], serde_json::json!(["body_mps2", "bogie_mps2"]));
    for key in [
        "sperling_wz",
        "iso2631_aw_mps2",
        "iso2631_vdv_mps1_75",
        "iso2631_crest_factor",
        "en12299_azp95_mps2",
        "en12299_nmv_vertical",
        "en12299_cc_mps2",
    ] {
        let obj = j[key].as_object().unwrap_or_else(|| panic!("{key} is not an object: {}", j[key]));
        assert_eq!(obj.keys().collect::<Vec<_>>(), ["body_mps2", "bogie_mps2"], "{key}");
    }
    // each column as computed alone
    let one = json(&hysfit(d.path(), &["comfort", "ride.csv", "--columns", "time_s,body_mps2", "--json"]).stdout);
    assert_eq!(j["sperling_wz"]["body_mps2"], one["sperling_wz"]);
    assert_eq!(j["en12299_cc_mps2"]["body_mps2"], one["en12299_cc_mps2"]);
    // 0.5 m/s² at 4 Hz: a_w = 0.5 |W_k(4 Hz)|/√2 (0.2 %: the transient
    // decays faster at 4 Hz)
    let aw = num(&j["iso2631_aw_mps2"]["bogie_mps2"]);
    let want = 0.5 * Weighting::wk().magnitude(4.0) / SQRT_2;
    assert!((aw / want - 1.0).abs() < 2e-3, "a_w {aw} vs {want}");
    // the same column by position with --rate, from a file without a header
    let text = std::fs::read_to_string(d.path().join("ride.csv")).unwrap();
    let plain: String = text.lines().skip(2).map(|l| l.replace(",x", "") + "\n").collect();
    std::fs::write(d.path().join("plain.csv"), plain).unwrap();
    let r = hysfit(d.path(), &["comfort", "plain.csv", "--columns", "2", "--rate", "100", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let p = json(&r.stdout);
    assert_eq!(p["columns"], serde_json::json!(["column2"]));
    assert_eq!(p["sperling_wz"], one["sperling_wz"]);
}

#[test]
fn out_writes_the_5_s_series() {
    let d = tmp();
    write_ride(d.path());
    let r = hysfit(d.path(), &["comfort", "ride.csv", "--out", "cc.csv", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j = json(&r.stdout);
    let text = std::fs::read_to_string(d.path().join("cc.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("window_start_s,window_end_s,cc_body_mps2,cc_bogie_mps2"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 12);
    for (k, row) in rows.iter().enumerate() {
        assert_eq!((row[0], row[1]), (5.0 * k as f64, 5.0 * (k + 1) as f64));
        // the numbers read back exactly as the JSON's series
        assert_eq!(row[2], num(&j["en12299_cc_mps2"]["body_mps2"][k]));
        assert_eq!(row[3], num(&j["en12299_cc_mps2"]["bogie_mps2"][k]));
    }
    // nothing but the input and the output in the folder
    assert_eq!(entries(d.path()), ["cc.csv", "ride.csv"]);
}

#[test]
fn bad_input_gets_one_line_and_exit_2() {
    let d = tmp();
    write_ride(d.path());
    let text = std::fs::read_to_string(d.path().join("ride.csv")).unwrap();
    // line 8 of the file is sample 6 (t = 0.05 s)
    std::fs::write(d.path().join("word.csv"), text.replacen("\n0.05,", "\n0.05,abc,", 1)).unwrap();
    std::fs::write(d.path().join("uneven.csv"), text.replacen("\n0.05,", "\n0.057,", 1)).unwrap();
    let short: String = text.lines().take(302).map(|l| l.to_string() + "\n").collect();
    std::fs::write(d.path().join("short.csv"), short).unwrap();
    let slow: String = text
        .lines()
        .enumerate()
        .map(|(i, l)| if i >= 2 { l.replacen(&l[..l.find(',').unwrap()], &format!("{}", (i - 2) as f64 / 50.0), 1) } else { l.to_string() } + "\n")
        .collect();
    std::fs::write(d.path().join("slow.csv"), slow).unwrap();
    let cases: [(&[&str], &[&str]); 9] = [
        (&["comfort", "missing.csv"], &["missing.csv"]),
        (&["comfort", "ride.csv", "--columns", "time_s,az_mps2"], &["ride.csv", "no column `az_mps2`", "available: time_s,body_mps2"]),
        (&["comfort", "ride.csv", "--columns", "time_s,note"], &["ride.csv: line 3, column note", "\"x\" is not a number"]),
        (&["comfort", "word.csv"], &["word.csv: line 8, column body_mps2", "\"abc\" is not a number"]),
        (&["comfort", "uneven.csv"], &["uneven.csv: line 8, column time_s", "0.057", "uniform"]),
        (&["comfort", "short.csv"], &["short.csv: column body_mps2", "300 samples", "at least 500 samples"]),
        (&["comfort", "slow.csv"], &["slow.csv", "sample rate 50 Hz", "at least 60 Hz"]),
        (&["comfort", "ride.csv", "--out", "ride.csv"], &["--out ride.csv", "same file as the input"]),
        (&["comfort", "ride.csv", "--rate", "0", "--columns", "2"], &["--rate 0", "> 0 Hz"]),
    ];
    for (args, named) in cases {
        let r = hysfit(d.path(), args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert_eq!(r.stderr.trim().lines().count(), 1, "{args:?}: {}", r.stderr);
        for n in named {
            assert!(r.stderr.contains(n), "{args:?}: `{n}` not in: {}", r.stderr);
        }
        assert!(!r.stderr.contains("panicked"), "{args:?}: {}", r.stderr);
    }
    let r = hysfit(d.path(), &["comfort", "ride.csv", "--out", "cc.csv", "--columns", "time_s,nope"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(!d.path().join("cc.csv").exists());
}
