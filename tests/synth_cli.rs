//! `hysfit synth` on the command line: a run writes the record and its truth
//! file (which reads back as the same element, and which `hysfit simulate`
//! accepts), the same flags give the same bytes, and bad input exits 2 with
//! one line and writes nothing.

use hysfit::io::elements::parse_element;
use hysfit::io::record_csv::{parse_record_csv, RecordUnits};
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

fn read(dir: &Path, name: &str) -> String {
    std::fs::read_to_string(dir.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// An asymmetric Wang–Wen element (φ ≠ 0).
const WW: &str = "model = \"ww\"\nk = 2.0e5\nalpha = 0.15\nn = 1.2\nbeta = 300.0\ngamma = 200.0\nphi = 60.0\n";

#[test]
fn synth_writes_the_record_and_a_truth_file_that_reads_back() {
    let d = tempfile::tempdir().unwrap();
    std::fs::write(d.path().join("ww.toml"), WW).unwrap();
    let r = hysfit(
        d.path(),
        &["synth", "--params", "ww.toml", "--excitation", "sweep", "--duration", "10", "--out", "rec.csv"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert_eq!(r.stdout.lines().count(), 1, "{}", r.stdout);
    assert!(r.stdout.contains("1001 samples") && r.stdout.contains("rec.truth.toml"), "{}", r.stdout);
    // both files, no temporaries
    assert_eq!(entries(d.path()), ["rec.csv", "rec.truth.toml", "ww.toml"]);

    let csv = read(d.path(), "rec.csv");
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("time_s,displacement_m,force_N"));
    let rows: Vec<Vec<f64>> = lines.map(|l| l.split(',').map(|c| c.parse().unwrap()).collect()).collect();
    assert_eq!(rows.len(), 1001);
    assert!(rows.iter().all(|r| r.len() == 3));
    assert_eq!(rows[0][..2], [0.0, 0.0]);
    assert_eq!(rows[1000][0], 10.0);
    let peak = rows.iter().fold(0.0f64, |m, r| m.max(r[1].abs()));
    assert!((peak - 10e-3).abs() < 1e-4, "default amplitude 10 mm, got {peak}");
    // the library reader finds the unit-named columns
    let rec = parse_record_csv(&csv, "rec.csv", None, &RecordUnits::default()).unwrap();
    assert_eq!(rec.len(), 1001);

    let truth = read(d.path(), "rec.truth.toml");
    let comments: Vec<&str> = truth.lines().take_while(|l| l.starts_with('#')).collect();
    let header = comments.join("\n");
    for needle in ["sweep", "duration 10 s", "rate 100 Hz", "noise", "seed 1", env!("CARGO_PKG_VERSION")] {
        assert!(header.contains(needle), "`{needle}` missing from the truth header:\n{header}");
    }
    let back = parse_element(&truth, "rec.truth.toml").unwrap();
    assert_eq!(back, parse_element(WW, "ww.toml").unwrap());

    // the digital twin accepts the truth file as an element
    let r = hysfit(
        d.path(),
        &["simulate", "--model", "linear", "--element", "7=rec.truth.toml", "--duration", "2", "--speed", "10"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn group_element_json_summary_and_truth_agree() {
    let d = tempfile::tempdir().unwrap();
    let r = hysfit(
        d.path(),
        &[
            "synth",
            "--group",
            "A",
            "--model",
            "bw",
            "--amplitude",
            "8mm",
            "--duration",
            "6",
            "--out",
            "bw.csv",
            "--truth",
            "t.toml",
            "--json",
        ],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["model"], "bw");
    assert_eq!(j["samples"], 601);
    assert_eq!(j["excitation"]["kind"], "cycles");
    assert_eq!(j["excitation"]["a1_m"].as_f64(), Some(8e-3));
    assert_eq!(j["excitation"]["a0_m"].as_f64(), Some(8e-3 / 20.0));
    for k in
        ["noise_std_N", "delta_min_m", "delta_max_m", "force_min_N", "force_max_N", "duration_s", "rate_hz", "seed"]
    {
        assert!(j[k].is_number(), "key {k}");
    }
    assert_eq!(entries(d.path()), ["bw.csv", "t.toml"]);
    let e = parse_element(&read(d.path(), "t.toml"), "t.toml").unwrap();
    for (name, v) in e.params() {
        assert_eq!(j["params"][name].as_f64(), Some(v), "{name}");
    }
}

#[test]
fn same_seed_same_bytes_other_seed_differs() {
    let run = |seed: &str| {
        let d = tempfile::tempdir().unwrap();
        std::fs::write(d.path().join("ww.toml"), WW).unwrap();
        let r = hysfit(
            d.path(),
            &[
                "synth",
                "--params",
                "ww.toml",
                "--excitation",
                "random",
                "--duration",
                "8",
                "--seed",
                seed,
                "--out",
                "r.csv",
            ],
        );
        assert_eq!(r.code, 0, "{}", r.stderr);
        (std::fs::read(d.path().join("r.csv")).unwrap(), std::fs::read(d.path().join("r.truth.toml")).unwrap())
    };
    let (a, ta) = run("3");
    let (b, tb) = run("3");
    assert!(a == b, "same seed, different records");
    assert_eq!(ta, tb);
    let (c, _) = run("4");
    assert!(a != c, "another seed gave the same record");
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let d = tempfile::tempdir().unwrap();
    let base = ["synth", "--group", "A", "--model", "bw", "--out", "r.csv"];
    fn with<'a>(base: &[&'a str], extra: &[&'a str]) -> Vec<&'a str> {
        [base, extra].concat()
    }
    assert_bad(&hysfit(d.path(), &with(&base, &["--noise", "-1"])), "noise", d.path(), &[]);
    assert_bad(&hysfit(d.path(), &with(&base, &["--excitation", "wobble"])), "wobble", d.path(), &[]);
    assert_bad(&hysfit(d.path(), &with(&base, &["--excitation", "sweep", "--f1", "80"])), "--f1", d.path(), &[]);
    assert_bad(&hysfit(d.path(), &with(&base, &["--duration", "0.1"])), "--duration", d.path(), &[]);
    assert_bad(&hysfit(d.path(), &with(&base, &["--amplitude", "-3mm"])), "-3mm", d.path(), &[]);
    assert_bad(&hysfit(d.path(), &["synth", "--model", "bw", "--out", "r.csv"]), "--params", d.path(), &[]);
    assert_bad(&hysfit(d.path(), &["synth", "--group", "A", "--model", "zz", "--out", "r.csv"]), "zz", d.path(), &[]);
    assert_bad(
        &hysfit(d.path(), &["synth", "--group", "A", "--model", "bw", "--out", "no/r.csv"]),
        "no/r.csv",
        d.path(),
        &[],
    );
    std::fs::write(d.path().join("bad.toml"), WW.replace("alpha = 0.15", "alpha = 1.5")).unwrap();
    let r = hysfit(d.path(), &["synth", "--params", "bad.toml", "--out", "r.csv"]);
    assert_bad(&r, "alpha", d.path(), &["bad.toml"]);
}

/// The shipped synthetic datasets that do not depend on a calibration are
/// exactly what the commands of datasets/README.md make.
#[test]
fn shipped_synthetic_datasets_match_their_commands() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let d = tempfile::tempdir().unwrap();
    for (name, extra) in [
        ("synth_ww_sweep", &["--excitation", "sweep", "--f0", "0.1", "--f1", "4", "--amplitude", "10mm"][..]),
        ("synth_gbw_random", &["--excitation", "random", "--f-max", "3", "--amplitude", "4mm"][..]),
    ] {
        let params = format!("datasets/{name}.params.toml");
        let out = d.path().join(format!("{name}.csv"));
        let out = out.to_str().unwrap();
        let mut args = vec!["synth", "--params", &params];
        args.extend_from_slice(extra);
        args.extend_from_slice(&["--duration", "36", "--rate", "50", "--noise", "0.02", "--seed", "1", "--out", out]);
        let r = hysfit(root, &args);
        assert_eq!(r.code, 0, "{}", r.stderr);
        for file in [format!("{name}.csv"), format!("{name}.truth.toml")] {
            let made = std::fs::read(d.path().join(&file)).unwrap();
            let shipped = std::fs::read(root.join("datasets").join(&file)).unwrap();
            assert!(made == shipped, "datasets/{file} differs from what its command makes now");
        }
    }
}
