//! `hysfit simulate --realisations N`, `--shard I/K` and `hysfit merge` on
//! the command line (issue 14): shards merged equal the single run byte for
//! byte, on any thread count; the ensemble carries intervals and paired
//! differences; bad flags and bad partials exit 2 with one line.

use std::path::Path;

mod util;
use util::*;

/// The short ensemble of these tests: all five laws, 20 s rides (four 5 s
/// comfort windows), 6 realisations.
const RIDE: [&str; 8] = ["simulate", "--model", "all", "--duration", "20", "--realisations", "6", "--calibrated"];

fn ensemble(dir: &Path, extra: &[&str], env: &[(&str, &str)]) -> Run {
    let mut args: Vec<&str> = RIDE.to_vec();
    args.push("cal.toml");
    args.extend_from_slice(extra);
    let r = hysfit_env(dir, &args, env);
    assert_eq!(r.code, 0, "{args:?}: {}", r.stderr);
    r
}

fn calibrated(dir: &Path) {
    let r = hysfit(dir, &["calibrate", "--out", "cal.toml"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
}

fn bytes(p: &Path) -> Vec<u8> {
    std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

#[test]
fn merged_shards_equal_the_single_run_byte_for_byte_on_any_thread_count() {
    let d = tmp();
    calibrated(d.path());
    ensemble(d.path(), &["--out", "one"], &[("RAYON_NUM_THREADS", "2")]);
    ensemble(d.path(), &["--out", "one_thread"], &[("RAYON_NUM_THREADS", "1")]);
    for i in 1..=3 {
        ensemble(d.path(), &["--shard", &format!("{i}/3"), "--out", &format!("part{i}")], &[]);
    }
    // shards in any order
    let r = hysfit(d.path(), &["merge", "part2", "part3", "part1/ensemble_partial.json", "--out", "merged"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("merged 3 partial results: 6 realisations of 5 vehicles"), "{}", r.stdout);
    let single = bytes(&d.path().join("one/ensemble.json"));
    assert!(single == bytes(&d.path().join("merged/ensemble.json")), "merged shards differ from the single run");
    assert!(single == bytes(&d.path().join("one_thread/ensemble.json")), "one thread differs from two");
    // no per-ride files without --keep-timeseries
    assert_eq!(entries(&d.path().join("one")), vec!["ensemble.json".to_string()]);

    // the ensemble: a mean, its interval and the spread per quantity;
    // differences from linear paired on the same tracks
    let doc: serde_json::Value = serde_json::from_slice(&single).unwrap();
    let e = &doc["ensemble"];
    assert_eq!(e["realisations"], 6);
    assert_eq!(e["seeds"].as_array().unwrap().len(), 6);
    let q = &e["vehicles"]["bw"]["stats.y_C_m.std"];
    let (mean, lo, hi) = (q["mean"].as_f64().unwrap(), q["ci95"][0].as_f64().unwrap(), q["ci95"][1].as_f64().unwrap());
    assert!(lo < mean && mean < hi && q["min"].as_f64().unwrap() <= mean && mean <= q["max"].as_f64().unwrap(), "{q}");
    assert!(e["vehicles"]["linear"]["comfort.a_body_centre_mps2.sperling_wz"]["mean"].as_f64().unwrap() > 0.0);
    assert!(e["vehicles"]["gbw"]["psd.y_C_m.1-2Hz"]["ci95"].is_array());
    // a paired difference: its mean is the difference of the means, and
    // its interval is narrower than the law's own (the track cancels)
    let lin = &e["vehicles"]["linear"]["stats.y_C_m.std"];
    let diff = &e["differences"]["bw-linear"]["stats.y_C_m.std"];
    let dm = diff["mean"].as_f64().unwrap();
    assert!((dm - (mean - lin["mean"].as_f64().unwrap())).abs() < 1e-12 * mean, "{diff}");
    let width = |v: &serde_json::Value| v["ci95"][1].as_f64().unwrap() - v["ci95"][0].as_f64().unwrap();
    assert!(width(diff) < 0.5 * width(q), "paired {diff} vs {q}");
    assert_eq!(doc["settings"]["realisations"], 6);
}

#[test]
fn keep_timeseries_writes_each_realisation() {
    let d = tmp();
    calibrated(d.path());
    let r = hysfit(d.path(), &["simulate", "--model", "bw", "--calibrated", "cal.toml", "--duration", "10", "--realisations", "2", "--keep-timeseries", "--out", "o"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    for rr in ["realisation_0000", "realisation_0001"] {
        for f in ["timeseries.csv", "stats.csv", "comfort.csv"] {
            assert!(d.path().join("o").join(rr).join("bw").join(f).exists(), "{rr}/bw/{f}");
        }
    }
    assert!(d.path().join("o/ensemble.json").exists());
}

/// Exit 2 with one stderr line naming `needle`.
fn assert_bad(r: &Run, needle: &str) {
    assert_eq!(r.code, 2, "stderr: {}", r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{:?}", r.stderr);
    assert!(lines[0].starts_with("hysfit: error:") && lines[0].contains(needle), "{}", lines[0]);
}

#[test]
fn bad_ensemble_flags_and_partials_exit_2() {
    let d = tmp();
    let sim = |extra: &[&str]| {
        let mut a = vec!["simulate", "--model", "linear", "--duration", "10"];
        a.extend_from_slice(extra);
        hysfit(d.path(), &a)
    };
    assert_bad(&sim(&["--realisations", "0"]), "--realisations 0: must be at least 1");
    assert_bad(&sim(&["--realisations", "4", "--shard", "4/3", "--out", "o"]), "--shard 4/3: expected I/K");
    assert_bad(&sim(&["--realisations", "4", "--shard", "1/2"]), "needs --out");
    assert_bad(&sim(&["--keep-timeseries", "--out", "o"]), "--keep-timeseries");
    std::fs::write(d.path().join("t.csv"), "distance_m,left_m,right_m\n0,0,0\n1,0,0\n").unwrap();
    assert_bad(&sim(&["--realisations", "3", "--track", "t.csv"]), "a measured track is one realisation");
    assert!(!d.path().join("o").exists(), "nothing is written for bad flags");
    // a missing shard, a shard twice, a file that is not a partial
    for i in 1..=2 {
        let r = sim(&["--realisations", "4", "--shard", &format!("{i}/2"), "--out", &format!("p{i}")]);
        assert_eq!(r.code, 0, "{}", r.stderr);
    }
    assert_bad(&hysfit(d.path(), &["merge", "p1", "--out", "m"]), "realisations 1, 3 of 4 are in none");
    assert_bad(&hysfit(d.path(), &["merge", "p1", "p1", "p2", "--out", "m"]), "realisation 0 is also in");
    std::fs::write(d.path().join("junk.json"), "{\"settings\": {}}").unwrap();
    assert_bad(&hysfit(d.path(), &["merge", "p1", "junk.json", "--out", "m"]), "junk.json: line 1");
    assert_bad(&hysfit(d.path(), &["merge", "nowhere", "--out", "m"]), "nowhere");
    assert!(!d.path().join("m").exists());
}
