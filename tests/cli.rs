//! Integration tests of the `hysfit` binary: each test runs the real
//! executable in its own temporary folder and checks exit codes, the one-line
//! error contract on stderr, and the files and documents it writes.

use std::f64::consts::PI;
use std::path::PathBuf;

mod util;
use util::*;

impl Run {
    /// Assert the bad-input contract: exit 2 and exactly one stderr line
    /// starting `hysfit: error:`; returns that line.
    fn expect_usage_error(&self) -> &str {
        assert_eq!(self.code, 2, "expected exit 2; stderr: {}", self.stderr);
        let lines: Vec<&str> = self.stderr.lines().collect();
        assert_eq!(lines.len(), 1, "expected exactly one stderr line, got: {:?}", self.stderr);
        assert!(lines[0].starts_with("hysfit: error:"), "stderr line: {}", lines[0]);
        lines[0]
    }

    /// Assert exit 0, with the stderr in the message otherwise.
    fn expect_success(&self) {
        assert_eq!(self.code, 0, "expected exit 0; stderr: {}", self.stderr);
    }
}

/// The repository's configs/paper.toml (the same text as the embedded default).
fn paper_toml() -> String {
    let p: PathBuf = [env!("CARGO_MANIFEST_DIR"), "configs", "paper.toml"].iter().collect();
    std::fs::read_to_string(p).expect("configs/paper.toml is readable")
}

/// Apply `edit` to the first line of table `[header]` whose key is `key`;
/// `edit` returns the replacement line, or None to delete it. Panics when
/// the line is not found, so a changed config cannot silently void a test.
fn edit_key_in_table(text: &str, header: &str, key: &str, edit: impl Fn(&str) -> Option<String>) -> String {
    let mut out = Vec::new();
    let mut in_table = false;
    let mut done = false;
    for line in text.lines() {
        let t = line.trim_start();
        if t.starts_with('[') {
            in_table = t.starts_with(&format!("[{header}]"));
        }
        let is_key = t.split('=').next().map(|k| k.trim() == key).unwrap_or(false) && t.contains('=');
        if in_table && !done && is_key {
            done = true;
            if let Some(new) = edit(line) {
                out.push(new);
            }
            continue;
        }
        out.push(line.to_string());
    }
    assert!(done, "no key `{key}` in [{header}] of configs/paper.toml");
    out.join("\n") + "\n"
}

/// The raw JSON text of `"key": VALUE` (up to the next `,` or newline) in a
/// pretty-printed document, starting the search at `from`.
fn raw_scalar<'a>(text: &'a str, key: &str, from: usize) -> (&'a str, usize) {
    let pat = format!("\"{key}\": ");
    let i = text[from..].find(&pat).unwrap_or_else(|| panic!("no {pat} in {text}")) + from + pat.len();
    let end = text[i..].find([',', '\n']).map(|e| e + i).unwrap_or(text.len());
    (&text[i..end], end)
}

/// The raw JSON text of the `"params": { … }` object (no nested objects in it).
fn raw_params(text: &str) -> &str {
    let i = text.find("\"params\": {").expect("a params object");
    let end = text[i..].find('}').expect("params object closes") + i + 1;
    &text[i..end]
}

// 1. An unknown law is bad input: exit 2, one line naming it, and nothing
//    (not even a probe or temporary file) is left in the folder.
#[test]
fn unknown_model_is_rejected_without_writing() {
    let dir = tmp();
    let r = hysfit(dir.path(), &["calibrate", "--model", "foo", "--out", "out.toml"]);
    let line = r.expect_usage_error();
    assert!(line.contains("foo"), "{line}");
    assert!(entries(dir.path()).is_empty(), "files left: {:?}", entries(dir.path()));
}

// 2. A start value of α outside [0, 1] in a config file: exit 2, one line
//    naming the file, the parameter and the value; no output file.
#[test]
fn config_alpha_out_of_range_is_rejected() {
    let dir = tmp();
    let text = edit_key_in_table(&paper_toml(), "calibration.bilinear.A", "alpha", |l| {
        assert!(l.contains("start = 0.3,"), "unexpected alpha line: {l}");
        Some(l.replacen("start = 0.3,", "start = 1.5,", 1))
    });
    std::fs::write(dir.path().join("bad.toml"), text).unwrap();
    let r = hysfit(dir.path(), &["calibrate", "--model", "bilinear", "--config", "bad.toml", "--out", "out.toml"]);
    let line = r.expect_usage_error();
    for needle in ["bad.toml", "alpha", "1.5"] {
        assert!(line.contains(needle), "`{needle}` missing from: {line}");
    }
    assert_eq!(entries(dir.path()), ["bad.toml"], "out.toml (or a temporary) was written");
}

// 3. A calibrated parameter missing from a config table: exit 2, one line
//    naming the missing key (and the file); nothing written.
#[test]
fn config_missing_key_is_rejected() {
    let dir = tmp();
    let text = edit_key_in_table(&paper_toml(), "calibration.bilinear.A", "x_y", |_| None);
    std::fs::write(dir.path().join("bad.toml"), text).unwrap();
    let r = hysfit(dir.path(), &["calibrate", "--model", "bilinear", "--config", "bad.toml", "--out", "out.toml"]);
    let line = r.expect_usage_error();
    assert!(line.contains("x_y"), "{line}");
    assert!(line.contains("bad.toml"), "{line}");
    assert_eq!(entries(dir.path()), ["bad.toml"], "out.toml (or a temporary) was written");
}

// 4. An unknown key in a config table: exit 2, one line naming the key and
//    its line number; nothing written.
#[test]
fn config_unknown_key_is_rejected_with_line() {
    let dir = tmp();
    let orig = paper_toml();
    let text = orig.replacen("[reference]\n", "[reference]\ncolour = 3\n", 1);
    assert_ne!(text, orig, "no [reference] table in configs/paper.toml");
    std::fs::write(dir.path().join("bad.toml"), text).unwrap();
    let r = hysfit(dir.path(), &["calibrate", "--model", "bilinear", "--config", "bad.toml", "--out", "out.toml"]);
    let line = r.expect_usage_error();
    assert!(line.contains("colour"), "{line}");
    assert!(line.contains("line "), "{line}");
    assert_eq!(entries(dir.path()), ["bad.toml"], "out.toml (or a temporary) was written");
}

// 5. An --out in a folder that does not exist, or a --plot with an unknown
//    extension, is refused up front (exit 2, one line) and leaves no file
//    or folder behind.
#[test]
fn unwritable_out_and_bad_plot_extension_are_rejected() {
    let dir = tmp();
    let r = hysfit(dir.path(), &["calibrate", "--model", "bilinear", "--out", "nonexistent_dir/x.toml"]);
    let line = r.expect_usage_error();
    assert!(line.contains("nonexistent_dir"), "{line}");
    assert!(entries(dir.path()).is_empty(), "files left: {:?}", entries(dir.path()));

    let r = hysfit(dir.path(), &["calibrate", "--model", "bilinear", "--plot", "fig.txt"]);
    let line = r.expect_usage_error();
    assert!(line.contains("fig.txt"), "{line}");
    assert!(entries(dir.path()).is_empty(), "files left: {:?}", entries(dir.path()));
}

// 6. `--json` prints one array with one object per group, with every
//    documented key, the 24 paper amplitudes, and a reference energy equal
//    to W_lin = π b ω X² (ω = 2π·1 Hz, b = 10 kN s/m for group A).
#[test]
fn calibrate_json_document() {
    let dir = tmp();
    let r = hysfit(dir.path(), &["calibrate", "--model", "bilinear", "--json"]);
    r.expect_success();
    assert!(!r.stderr.contains("error"), "stderr: {}", r.stderr);
    let doc: serde_json::Value = serde_json::from_str(&r.stdout).expect("stdout is one JSON document");
    let rows = doc.as_array().expect("a JSON array");
    assert_eq!(rows.len(), 2);
    let keys = [
        "model",
        "group",
        "solver",
        "objective",
        "params",
        "rms_J",
        "rms_rel",
        "amplitudes_m",
        "energy_J",
        "energy_ref_J",
        "evaluations",
        "seconds",
    ];
    for (row, group) in rows.iter().zip(["A", "B"]) {
        for k in keys {
            assert!(row.get(k).is_some(), "key {k} missing in {row}");
        }
        assert_eq!(row["model"], "bilinear");
        assert_eq!(row["group"], group);
        assert!(row["params"].is_object());
        let amps: Vec<f64> = row["amplitudes_m"].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
        assert_eq!(amps.len(), 24);
        assert!((amps[0] - 0.5e-3).abs() < 1e-15, "first amplitude {}", amps[0]);
        assert!((amps[23] - 12e-3).abs() < 1e-15, "last amplitude {}", amps[23]);
        assert_eq!(row["energy_J"].as_array().unwrap().len(), 24);
        assert_eq!(row["energy_ref_J"].as_array().unwrap().len(), 24);
    }
    let a = &rows[0];
    let b = 10e3;
    let omega = 2.0 * PI * 1.0;
    for (x, w) in a["amplitudes_m"].as_array().unwrap().iter().zip(a["energy_ref_J"].as_array().unwrap()) {
        let (x, w) = (x.as_f64().unwrap(), w.as_f64().unwrap());
        let expected = PI * b * omega * x * x;
        assert!(((w - expected) / expected).abs() < 1e-12, "W_ref({x}) = {w}, expected {expected}");
    }
}

// 7. `calibrate --out/--plot` writes a calibrated set and a PNG; `loop`
//    reads the set back, writes the closed steady loop as CSV, and reports
//    the bilinear closed-form energy 4(1−α)k x_y (X − x_y) (+ π b ω X²).
#[test]
fn calibrate_then_loop_round_trip() {
    let dir = tmp();
    let r = hysfit(dir.path(), &["calibrate", "--model", "bilinear", "--out", "cal.toml", "--plot", "fig.png"]);
    r.expect_success();

    let cal: toml::Table = std::fs::read_to_string(dir.path().join("cal.toml"))
        .unwrap()
        .parse()
        .expect("cal.toml is valid TOML");
    for g in ["A", "B"] {
        let t = cal.get(g).and_then(|v| v.as_table()).unwrap_or_else(|| panic!("no [{g}] in cal.toml"));
        for law in ["bilinear", "linear"] {
            assert!(t.get(law).and_then(|v| v.as_table()).is_some(), "no [{g}.{law}] in cal.toml");
        }
    }

    let png = std::fs::read(dir.path().join("fig.png")).unwrap();
    assert!(png.starts_with(&[0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A]), "fig.png is not a PNG");

    let r = hysfit(
        dir.path(),
        &["loop", "--model", "bilinear", "--params", "cal.toml", "--group", "B", "--amplitude", "8mm", "--csv", "loop.csv", "--json"],
    );
    r.expect_success();

    let csv = std::fs::read_to_string(dir.path().join("loop.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("time_s,displacement_m,velocity_mps,z_m,force_N"));
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 401, "400 samples per cycle plus the closing sample");
    for row in &rows {
        let fields: Vec<f64> = row.split(',').map(|f| f.parse().expect("a number")).collect();
        assert_eq!(fields.len(), 5, "{row}");
    }

    let doc: serde_json::Value = serde_json::from_str(&r.stdout).expect("loop --json prints JSON");
    let w = doc["energy_per_cycle_J"].as_f64().expect("energy_per_cycle_J");
    let bl = cal["B"]["bilinear"].as_table().unwrap();
    let num = |k: &str| bl.get(k).and_then(|v| v.as_float()).unwrap_or_else(|| panic!("B.bilinear.{k}"));
    let (k, alpha, x_y) = (num("k"), num("alpha"), num("x_y"));
    let b = bl.get("b").and_then(|v| v.as_float()).unwrap_or(0.0);
    let x = 8e-3;
    assert!(x > x_y, "the test needs a yielding loop (x_y = {x_y})");
    let expected = 4.0 * (1.0 - alpha) * k * x_y * (x - x_y) + PI * b * (2.0 * PI) * x * x;
    assert!(((w - expected) / expected).abs() < 1e-9, "W = {w}, expected {expected}");
}

// 8. Calibration is deterministic: the same seed gives bitwise the same
//    parameters and RMS (compared as JSON text), whatever the number of
//    rayon threads.
#[test]
fn calibration_is_deterministic() {
    let dir = tmp();
    let args = ["calibrate", "--model", "gbw", "--group", "A", "--json", "--seed", "5"];
    let runs: Vec<Run> = [
        hysfit(dir.path(), &args),
        hysfit(dir.path(), &args),
        hysfit_env(dir.path(), &args, &[("RAYON_NUM_THREADS", "1")]),
        hysfit_env(dir.path(), &args, &[("RAYON_NUM_THREADS", "2")]),
    ]
    .into_iter()
    .collect();
    let key = |r: &Run| -> (String, String) {
        assert!(r.code == 0 || r.code == 1, "exit {}; stderr: {}", r.code, r.stderr);
        let _: serde_json::Value = serde_json::from_str(&r.stdout).expect("valid JSON");
        (raw_params(&r.stdout).to_string(), raw_scalar(&r.stdout, "rms_J", 0).0.to_string())
    };
    let first = key(&runs[0]);
    assert!(first.0.contains("\"c\""), "gbw params carry c: {}", first.0);
    for (i, r) in runs.iter().enumerate().skip(1) {
        assert_eq!(key(r), first, "run {i} differs from run 0");
    }
}

// 9. Every flag is documented in the subcommands' --help.
#[test]
fn help_mentions_every_flag() {
    let dir = tmp();
    let r = hysfit(dir.path(), &["calibrate", "--help"]);
    r.expect_success();
    for flag in ["--model", "--group", "--config", "--solver", "--objective", "--seed", "--out", "--json", "--plot"] {
        assert!(r.stdout.contains(flag), "calibrate --help lacks {flag}:\n{}", r.stdout);
    }
    let r = hysfit(dir.path(), &["loop", "--help"]);
    r.expect_success();
    for flag in ["--model", "--params", "--group", "--amplitude", "--cycles", "--csv", "--plot", "--json"] {
        assert!(r.stdout.contains(flag), "loop --help lacks {flag}:\n{}", r.stdout);
    }
    let more: [(&str, &[&str]); 3] = [
        (
            "identify",
            &[
                "--columns", "--units", "--model", "--no-viscous", "--baseline", "--amplitudes", "--out", "--plot", "--json",
                "--solver", "--seed", "--response", "--config", "--healthy", "--calibrated", "--channels", "--element",
                "--locate", "--free",
            ],
        ),
        (
            "synth",
            &[
                "--model", "--params", "--group", "--config", "--excitation", "--amplitude", "--f0", "--f1", "--freq",
                "--f-max", "--duration", "--rate", "--noise", "--seed", "--out", "--truth", "--json",
            ],
        ),
        ("reproduce", &["--config", "--out", "--duration", "--constant-speed", "--json"]),
    ];
    for (cmd, flags) in more {
        let r = hysfit(dir.path(), &[cmd, "--help"]);
        r.expect_success();
        for flag in flags {
            assert!(r.stdout.contains(flag), "{cmd} --help lacks {flag}:\n{}", r.stdout);
        }
    }
}

// 10. An amplitude without a known length unit is bad input: exit 2, one
//     line quoting it (the calibration behind --group is never started).
#[test]
fn loop_rejects_unknown_length_unit() {
    let dir = tmp();
    let r = hysfit(dir.path(), &["loop", "--model", "bw", "--group", "A", "--amplitude", "8furlongs"]);
    let line = r.expect_usage_error();
    assert!(line.contains("8furlongs"), "{line}");
    assert!(entries(dir.path()).is_empty());
}
