//! `hysfit identify` on the command line: bad records exit 2 with one line
//! naming the problem and write nothing; the shipped synthetic records give
//! back their truth (inside the printed 95 % intervals), `--model auto`
//! picks the law that made them, `--baseline` adds damage indicators, the
//! real records' fits are pinned, and `--plot` writes an SVG.
//!
//! Each test runs the real binary in its own temporary folder; datasets are
//! passed by absolute path. Run in release mode:
//! `cargo test --release --test identify_cli`.

use hysfit::hysteresis::ModelKind;
use hysfit::identify::shape::{natural_names, natural_of};
use hysfit::io::elements::parse_element;
use hysfit::io::record_csv::{parse_record_csv, RecordUnits};
use serde_json::Value;
use std::collections::BTreeSet;
use std::path::Path;

mod util;
use util::*;

impl Run {
    /// Assert exit 0, with the stderr in the message otherwise.
    fn expect_success(&self) {
        assert_eq!(self.code, 0, "expected exit 0; stderr: {}", self.stderr);
    }

    /// The stdout as one JSON document (fails on anything before or after it).
    fn json(&self) -> Value {
        serde_json::from_str(&self.stdout)
            .unwrap_or_else(|e| panic!("stdout is not one JSON document ({e}):\n{}", self.stdout))
    }
}

/// The bad-input contract: exit 2, exactly one stderr line starting
/// `hysfit: error:` that contains every one of `needles`, and the folder
/// holds only `keep` afterwards (no output, no probe or temporary file).
/// Returns the line.
fn assert_bad(r: &Run, needles: &[&str], dir: &Path, keep: &[&str]) -> String {
    assert_eq!(r.code, 2, "expected exit 2; stdout: {}; stderr: {}", r.stdout, r.stderr);
    let lines: Vec<&str> = r.stderr.lines().collect();
    assert_eq!(lines.len(), 1, "expected exactly one stderr line, got: {:?}", r.stderr);
    let line = lines[0];
    assert!(line.starts_with("hysfit: error:"), "stderr line: {line}");
    for n in needles {
        assert!(line.contains(n), "`{n}` missing from the error line: {line}");
    }
    assert!(!dir.join("out.toml").exists(), "out.toml was written despite the error");
    assert_eq!(entries(dir), keep.iter().map(|s| s.to_string()).collect::<Vec<_>>(), "files left in the folder");
    line.to_string()
}

/// A good record as CSV text: header `time_s,displacement_m,force_N` on
/// line 1, then `n` samples (sample i on line i + 2) of a 0.5 Hz sine of
/// 5 mm at 50 Hz, with a linear force F = 10⁵ δ plus a small deterministic
/// ripple of 2 N (so the fit has a residual, as a measurement would).
fn sine_csv(n: usize) -> String {
    let mut s = String::from("time_s,displacement_m,force_N\n");
    for i in 0..n {
        let t = i as f64 * 0.02;
        let d = 5e-3 * (2.0 * std::f64::consts::PI * 0.5 * t).sin();
        s.push_str(&format!("{t},{d},{}\n", 1e5 * d + 2.0 * (1.7 * i as f64).sin()));
    }
    s
}

/// `text` with its line `no` (1-based) replaced by `new`.
fn set_line(text: &str, no: usize, new: &str) -> String {
    assert!(no <= text.lines().count(), "no line {no}");
    text.lines().enumerate().map(|(i, l)| if i + 1 == no { format!("{new}\n") } else { format!("{l}\n") }).collect()
}

/// Line `no` (1-based) of `text`, split at commas.
fn cells(text: &str, no: usize) -> Vec<String> {
    text.lines().nth(no - 1).expect("the line exists").split(',').map(str::to_string).collect()
}

/// Write `text` as `name` in `dir` and run `hysfit identify name --out out.toml`.
fn identify_text(dir: &Path, name: &str, text: &str) -> Run {
    std::fs::write(dir.join(name), text).expect("write the record");
    hysfit(dir, &["identify", name, "--out", "out.toml"])
}

// The base record of the bad-data tests is good: it is read and fitted
// (so each failure below is caused by its one defect), also at exactly
// 20 samples, the fewest allowed.
#[test]
fn the_base_record_of_the_bad_data_tests_is_accepted() {
    for n in [200, 20] {
        let d = tmp();
        std::fs::write(d.path().join("good.csv"), sine_csv(n)).unwrap();
        let r = hysfit(d.path(), &["identify", "good.csv", "--model", "linear", "--json", "--out", "out.toml"]);
        r.expect_success();
        let j = r.json();
        assert_eq!(j["samples"], n);
        assert_eq!(j["best_model"], "linear");
        let k = j["models"][0]["params"]["k"].as_f64().expect("k is a number");
        assert!((k - 1e5).abs() < 1e-2 * 1e5, "k = {k}, the record is F = 1e5 δ + ripple");
        assert_eq!(entries(d.path()), ["good.csv", "out.toml"]);
    }
}

// (a) No force column: the header and the file are named.
#[test]
fn missing_force_column_is_rejected() {
    let d = tmp();
    let text = set_line(&sine_csv(100), 1, "time_s,displacement_m,stress_Pa");
    let r = identify_text(d.path(), "missing.csv", &text);
    assert_bad(
        &r,
        &["missing.csv", "line 1", "no force column", "time_s,displacement_m,stress_Pa"],
        d.path(),
        &["missing.csv"],
    );
}

// (b) A non-numeric cell: its line (7), column and text are named.
#[test]
fn non_numeric_cell_names_its_line() {
    let d = tmp();
    let good = sine_csv(100);
    let c = cells(&good, 7);
    let text = set_line(&good, 7, &format!("{},1.2.3,{}", c[0], c[2]));
    let r = identify_text(d.path(), "text.csv", &text);
    let line =
        assert_bad(&r, &["text.csv", "line 7", "displacement_m", "\"1.2.3\"", "not a number"], d.path(), &["text.csv"]);
    assert!(!line.contains("line 6") && !line.contains("line 8"), "{line}");
}

// (c) A NaN cell (which parses as a float) is refused as not finite, by line.
#[test]
fn nan_cell_is_rejected() {
    let d = tmp();
    let good = sine_csv(100);
    let c = cells(&good, 9);
    let text = set_line(&good, 9, &format!("{},{},NaN", c[0], c[1]));
    let r = identify_text(d.path(), "nan.csv", &text);
    assert_bad(&r, &["nan.csv", "line 9", "force_N", "NaN", "not a finite number"], d.path(), &["nan.csv"]);
}

// (d) 19 samples, one fewer than the minimum.
#[test]
fn too_few_points_are_rejected() {
    let d = tmp();
    let r = identify_text(d.path(), "short.csv", &sine_csv(19));
    assert_bad(&r, &["short.csv", "19 samples", "at least 20"], d.path(), &["short.csv"]);
}

// (e) A constant displacement carries nothing to identify.
#[test]
fn constant_displacement_is_rejected() {
    let d = tmp();
    let mut text = String::from("time_s,displacement_m,force_N\n");
    for i in 0..100 {
        text.push_str(&format!("{},0.002,{}\n", i as f64 * 0.02, 200.0 + i as f64));
    }
    let r = identify_text(d.path(), "flat.csv", &text);
    assert_bad(&r, &["flat.csv", "displacement is constant"], d.path(), &["flat.csv"]);
}

// (f) A time that repeats the previous one: the line (12) and the previous
// line (11) are named.
#[test]
fn time_not_increasing_names_its_line() {
    let d = tmp();
    let good = sine_csv(100);
    let prev = cells(&good, 11);
    let c = cells(&good, 12);
    let text = set_line(&good, 12, &format!("{},{},{}", prev[0], c[1], c[2]));
    let r = identify_text(d.path(), "time.csv", &text);
    assert_bad(&r, &["time.csv", "line 12", "time_s", "line 11", "increase"], d.path(), &["time.csv"]);
}

/// The model objects of an identify JSON document, each checked for the
/// documented keys: `model`, `params` (name → number), `ci95` (the same
/// names → [low, high] with low ≤ high, or null), `rmse_N`, `nrmse`, `r2`,
/// `aic`, `bic` (numbers). With time in the record the names are
/// `natural_names(model, true)`.
fn checked_models(j: &Value) -> Vec<Value> {
    assert!(j["best_model"].is_string(), "best_model: {}", j["best_model"]);
    let models = j["models"].as_array().expect("models is an array").clone();
    assert!(!models.is_empty());
    for m in &models {
        let name = m["model"].as_str().expect("model is a string");
        let kind: ModelKind = name.parse().expect("a known law");
        for key in ["rmse_N", "nrmse", "r2", "aic", "bic"] {
            assert!(m[key].as_f64().is_some_and(f64::is_finite), "{name}: {key} = {}", m[key]);
        }
        let params = m["params"].as_object().expect("params is an object");
        let ci = m["ci95"].as_object().expect("ci95 is an object");
        let want: BTreeSet<String> = natural_names(kind, true).iter().map(|s| s.to_string()).collect();
        assert_eq!(params.keys().cloned().collect::<BTreeSet<_>>(), want, "{name}: params");
        assert_eq!(ci.keys().cloned().collect::<BTreeSet<_>>(), want, "{name}: ci95");
        for (p, v) in params {
            assert!(v.as_f64().is_some_and(f64::is_finite), "{name}: params.{p} = {v}");
            match &ci[p] {
                Value::Null => {}
                Value::Array(a) => {
                    assert_eq!(a.len(), 2, "{name}: ci95.{p} = {a:?}");
                    let (lo, hi) = (a[0].as_f64().unwrap(), a[1].as_f64().unwrap());
                    assert!(lo <= hi, "{name}: ci95.{p} = [{lo}, {hi}]");
                }
                other => panic!("{name}: ci95.{p} = {other}: expected [low, high] or null"),
            }
        }
    }
    assert!(
        models.iter().any(|m| m["model"] == j["best_model"]),
        "best_model {} is not among the models",
        j["best_model"]
    );
    models
}

// The Wang–Wen sweep gives back its truth: inside the printed 95 % intervals
// of k, α, n, β, γ, φ, and k, α within 5 %; the --out element agrees with
// the printed parameters and the digital twin accepts it.
#[test]
fn ww_sweep_recovers_the_truth_and_out_feeds_simulate() {
    let d = tmp();
    let r =
        hysfit(d.path(), &["identify", &dataset("synth_ww_sweep.csv"), "--model", "ww", "--json", "--out", "id.toml"]);
    r.expect_success();
    let j = r.json();
    assert_eq!(j["best_model"], "ww");
    assert_eq!(j["samples"], 1801);
    let models = checked_models(&j);
    assert_eq!(models.len(), 1);
    let m = &models[0];
    assert_eq!(m["model"], "ww");

    let truth_text = std::fs::read_to_string(dataset("synth_ww_sweep.truth.toml")).unwrap();
    let truth = parse_element(&truth_text, "synth_ww_sweep.truth.toml").expect("the truth file reads");
    assert_eq!(truth.kind(), ModelKind::Ww);
    let names = natural_names(ModelKind::Ww, true);
    let values = natural_of(&truth, true);
    assert_eq!(names.len(), values.len());
    for (name, tv) in names.iter().zip(&values) {
        if !["k", "alpha", "n", "beta", "gamma", "phi"].contains(name) {
            continue;
        }
        let est = m["params"][name].as_f64().unwrap();
        let ci = m["ci95"][name].as_array().unwrap_or_else(|| panic!("{name}: no 95 % interval ({})", m["ci95"][name]));
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        assert!(lo <= *tv && *tv <= hi, "{name}: truth {tv} outside the 95 % interval [{lo}, {hi}] (estimate {est})");
        if ["k", "alpha"].contains(name) {
            assert!((est - tv).abs() <= 0.05 * tv.abs(), "{name}: estimate {est} not within 5 % of the truth {tv}");
        }
    }

    // the written element is the printed fit
    let id_text = std::fs::read_to_string(d.path().join("id.toml")).expect("id.toml is written");
    assert!(id_text.starts_with("# identified by hysfit"), "{id_text}");
    let id = parse_element(&id_text, "id.toml").expect("id.toml reads as one element");
    assert_eq!(id.kind(), ModelKind::Ww);
    for (name, v) in names.iter().zip(natural_of(&id, true)) {
        let printed = m["params"][name].as_f64().unwrap();
        assert!((v - printed).abs() <= 1e-12 * printed.abs().max(1e-300), "{name}: id.toml {v}, JSON {printed}");
    }
    assert_eq!(entries(d.path()), ["id.toml"]);

    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--element", "7=id.toml", "--duration", "5", "--json"]);
    r.expect_success();
    r.json();
}

/// Run `--model auto --json` on a shipped record; checks the document and
/// that best_model is the lowest BIC of the five laws. Returns best_model.
fn auto_pick(name: &str) -> String {
    let d = tmp();
    let r = hysfit(d.path(), &["identify", &dataset(name), "--model", "auto", "--json"]);
    r.expect_success();
    let j = r.json();
    let models = checked_models(&j);
    let laws: BTreeSet<&str> = models.iter().map(|m| m["model"].as_str().unwrap()).collect();
    assert_eq!(laws, ModelKind::EVERY.iter().map(|m| m.name()).collect::<BTreeSet<_>>(), "{name}: all six laws");
    let lowest =
        models.iter().min_by(|a, b| a["bic"].as_f64().unwrap().total_cmp(&b["bic"].as_f64().unwrap())).unwrap();
    assert_eq!(lowest["model"], j["best_model"], "{name}: best_model is not the lowest BIC");
    j["best_model"].as_str().unwrap().to_string()
}

#[test]
fn auto_picks_gbw_for_the_gbw_record() {
    assert_eq!(auto_pick("synth_gbw_random.csv"), "gbw");
}

#[test]
fn auto_picks_bw_for_the_bw_record() {
    assert_eq!(auto_pick("synth_bw_cycles.csv"), "bw");
}

// --baseline adds the damage indicators at the default amplitudes (25, 50
// and 100 % of the record's largest |δ|), with α and φ.
#[test]
fn baseline_adds_damage_indicators() {
    let d = tmp();
    let r = hysfit(
        d.path(),
        &[
            "identify",
            &dataset("synth_gbw_random.csv"),
            "--model",
            "gbw",
            "--json",
            "--baseline",
            &dataset("synth_ww_sweep.truth.toml"),
        ],
    );
    r.expect_success();
    let j = r.json();
    let models = checked_models(&j);
    let dmg = j["damage"].as_object().expect("a damage object");
    let rows = dmg["amplitudes"].as_array().expect("damage.amplitudes is an array");
    assert_eq!(rows.len(), 3, "{rows:?}");
    let text = std::fs::read_to_string(dataset("synth_gbw_random.csv")).unwrap();
    let rec = parse_record_csv(&text, "synth_gbw_random.csv", None, &RecordUnits::default()).unwrap();
    let x = rec.max_abs_delta();
    for (row, share) in rows.iter().zip([0.25, 0.5, 1.0]) {
        let a = row["amplitude_m"].as_f64().unwrap();
        assert!((a - share * x).abs() <= 1e-12 * x, "amplitude {a}, expected {share} × {x}");
        for key in ["secant_stiffness_change", "energy_change", "asymmetry_change"] {
            assert!(row[key].as_f64().is_some_and(f64::is_finite), "{key} = {}", row[key]);
        }
    }
    // α and φ: the baseline's (the ww truth: 0.1 and 100) against the fit's
    for (key, base) in [("alpha", 0.1), ("phi", 100.0)] {
        let e = &dmg[key];
        assert_eq!(e["baseline"].as_f64(), Some(base), "{key}: {e}");
        let (b, c, ch) =
            (e["baseline"].as_f64().unwrap(), e["identified"].as_f64().unwrap(), e["change"].as_f64().unwrap());
        assert!((ch - (c - b)).abs() <= 1e-12 * b.abs().max(c.abs()), "{key}: {e}");
    }
    let alpha = models[0]["params"]["alpha"].as_f64().unwrap();
    assert!((dmg["alpha"]["identified"].as_f64().unwrap() - alpha).abs() <= 1e-12, "damage α is not the fitted α");
}

/// `identify DATASET --columns 1,2 --model bw --json`: the bw NRMSE (%).
fn real_bw_nrmse(name: &str) -> f64 {
    let d = tmp();
    let r = hysfit(d.path(), &["identify", &dataset(name), "--columns", "1,2", "--model", "bw", "--json"]);
    r.expect_success();
    let j = r.json();
    let models = checked_models_no_time(&j);
    let nrmse = models[0]["nrmse"].as_f64().unwrap();
    println!("{name}: bw NRMSE {nrmse:.17} % of the force range");
    nrmse
}

/// As [`checked_models`] for a record without time (no viscous part `b`).
fn checked_models_no_time(j: &Value) -> Vec<Value> {
    let models = j["models"].as_array().expect("models is an array").clone();
    for m in &models {
        let kind: ModelKind = m["model"].as_str().unwrap().parse().unwrap();
        let want: BTreeSet<String> = natural_names(kind, false).iter().map(|s| s.to_string()).collect();
        let got: BTreeSet<String> = m["params"].as_object().expect("params").keys().cloned().collect();
        assert_eq!(got, want);
        for key in ["rmse_N", "nrmse", "r2", "aic", "bic"] {
            assert!(m[key].as_f64().is_some_and(f64::is_finite), "{key} = {}", m[key]);
        }
    }
    models
}

// Regression pins of the Bouc–Wen fits of the two real records (no header,
// no units: read as SI). The figures were printed by this code on
// 2026-12-14 at commit HEAD (a25cbb8). The tolerance: the optimiser (PSO
// with a fixed seed, then Nelder–Mead) is seeded and deterministic, so the
// figure repeats exactly on one machine; a relative 1e-3 allows for
// floating-point differences across machines (libm, FMA contraction), and
// still catches any real change in the fit.
#[test]
fn real_records_bw_nrmse_is_pinned() {
    for (name, pinned) in [("ganey2015_ufp_damper.csv", 2.6322679180082567), ("ts1_shear_wall.csv", 0.9801347000236551)]
    {
        let got = real_bw_nrmse(name);
        assert!((got - pinned).abs() <= 1e-3 * pinned, "{name}: NRMSE {got} %, pinned {pinned} %");
    }
}

// Regression pins of the bwbn fits of the two real records (read as SI, no
// time: no viscous part), printed by this code on 2026-12-22, session 14
// (the path's ε coefficients from expansion points and 1/η, 1/ζ₂ by one
// division: round-off changes that moved the shear wall's optimum by 3e-4;
// session 13 printed 1.5246641172070627 % and 0.6369572000134752 % after
// p~'s box up to 1e5, half of the design conditional on the better middle
// stage, an inadmissible start no longer polished; before
// them 1.5536714278739106 % and 0.7791956597520588 %, and on 2026-12-15,
// session 8, before the separate stages, 1.5536716397262447 % and
// 0.8048348277436826 %). On the UFP damper bwbn is the best law by BIC
// (NRMSE 1.52 % against ww's 2.48 %) and trusted; on the shear wall it fits
// best (0.64 % against gbw's 0.86 %) but only 1 of its 17 starts reaches
// that value, so the run says so and exits 1, and the pin records what it
// reached (`--model auto`, whose warm starts include ww and gbw, reaches
// 0.639 % with 2 starts agreeing). Tolerance as for the bw pins
// (deterministic search, 1e-3 for floating-point differences across
// machines).
#[test]
fn real_records_bwbn_nrmse_is_pinned() {
    // exit 1 is allowed only as "not trusted" (on this machine: the shear
    // wall), since agreement within 1e-3 of a cost could flip elsewhere
    for (name, pinned) in [("ganey2015_ufp_damper.csv", 1.5246641176639242), ("ts1_shear_wall.csv", 0.6371486535498855)] {
        let d = tmp();
        let r = hysfit(d.path(), &["identify", &dataset(name), "--columns", "1,2", "--model", "bwbn", "--json"]);
        assert!(r.code == 0 || (r.code == 1 && r.stderr.contains("not trusted")), "{name}: exit {}; stderr: {}", r.code, r.stderr);
        let j = r.json();
        let got = checked_models_no_time(&j)[0]["nrmse"].as_f64().unwrap();
        println!("{name}: bwbn NRMSE {got:.17} % of the force range");
        assert!((got - pinned).abs() <= 1e-3 * pinned, "{name}: NRMSE {got} %, pinned {pinned} %");
        assert!(j["degradation"]["energy_j"].as_f64().is_some_and(|e| e > 0.0), "{name}: the degradation over the record is reported");
    }
}

// Without --columns a headerless file is refused, telling the user to pass
// --columns, and nothing is written.
#[test]
fn real_records_need_columns() {
    for name in ["ganey2015_ufp_damper.csv", "ts1_shear_wall.csv"] {
        let d = tmp();
        let r = hysfit(d.path(), &["identify", &dataset(name), "--model", "bw", "--out", "out.toml"]);
        assert_bad(&r, &[name, "line 1", "no header", "--columns 1,2"], d.path(), &[]);
    }
}

// --plot loop.svg writes an SVG; --plot loop.txt is refused before any fit.
#[test]
fn plot_svg_is_written_and_txt_is_rejected() {
    let d = tmp();
    std::fs::write(d.path().join("good.csv"), sine_csv(200)).unwrap();
    let r = hysfit(d.path(), &["identify", "good.csv", "--model", "linear", "--plot", "loop.svg"]);
    r.expect_success();
    let svg = std::fs::read_to_string(d.path().join("loop.svg")).expect("loop.svg is written");
    assert!(svg.starts_with("<svg") || svg.starts_with("<?xml"), "{}", &svg[..svg.len().min(200)]);
    assert!(svg.trim_end().ends_with("</svg>"), "the SVG is complete");
    assert_eq!(entries(d.path()), ["good.csv", "loop.svg"]);

    let d = tmp();
    std::fs::write(d.path().join("good.csv"), sine_csv(200)).unwrap();
    let r = hysfit(d.path(), &["identify", "good.csv", "--model", "linear", "--plot", "loop.txt", "--out", "out.toml"]);
    assert_bad(&r, &["loop.txt", ".svg or .png"], d.path(), &["good.csv"]);
}
