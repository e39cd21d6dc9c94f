//! Identification oracles (docs/model.md §7): records made by hysfit from known
//! elements plus noise must give the elements back within their reported
//! uncertainty; a damaged element of the vehicle must be found from the
//! ride response.

use hysfit::hysteresis::{Bilinear, BoucWen, Element, GeneralizedBoucWen, ModelKind, WangWen};
use hysfit::identify::shape::{natural_names, natural_of};
use hysfit::identify::synth::{synthesize, Excitation, SynthOptions};
use hysfit::identify::{identify, identify_auto, IdentifyOptions};

mod util;
use util::*;

/// The four nonlinear laws, with shapes away from the defaults: bw with
/// n ≠ 1, ww asymmetric (φ ≠ 0), gbw with a non-default β⃗.
fn truths() -> Vec<Element> {
    vec![
        Element::Bilinear(Bilinear { k: 1.5e5, alpha: 0.2, x_y: 2e-3, b: 0.0 }),
        Element::Bw(BoucWen { k: 1.5e5, alpha: 0.2, n: 1.4, beta: 500.0, gamma: 150.0, a: 1.0, b: 0.0 }),
        Element::Ww(WangWen { k: 1.8e5, alpha: 0.15, n: 1.0, beta: 300.0, gamma: 100.0, phi: 80.0, a: 1.0, b: 0.0 }),
        Element::Gbw(GeneralizedBoucWen {
            k: 1.5e5,
            alpha: 0.2,
            n: 1.0,
            c: 1000.0,
            beta_vec: GeneralizedBoucWen::beta_from_psi([0.35, -0.5, 0.40, 0.45, 0.05, 0.55]).unwrap(),
            a: 1.0,
            b: 0.0,
        }),
    ]
}

/// 60 s of growing cycles (0.5 → 10 mm at 1 Hz), 100 Hz, 2 % noise.
fn record(e: &Element, seed: u64) -> hysfit::identify::Record {
    let x = Excitation::Cycles { a0_m: 0.5e-3, a1_m: 10e-3, freq_hz: 1.0 };
    synthesize(e, &x, &SynthOptions { duration_s: 60.0, rate_hz: 100.0, noise: 0.02, seed }).unwrap()
}

#[test]
fn every_nonlinear_law_is_recovered_within_its_intervals() {
    // Each parameter's truth should lie in its 95 % interval with
    // probability 0.95, so over the 27 parameters (with b) about 1.4 misses
    // are expected; more than 4 has probability ≈ 1 % if the intervals are
    // right, while intervals too narrow by a factor 2 would miss about 12.
    // No estimate may be 5 standard errors off (a gross failure). With
    // these seeds the bilinear record is a tail event: its k lies 4.0
    // standard errors off and k, α, b miss; over 40 other seeds the
    // reported standard errors match the scatter of the estimates
    // (`bilinear_standard_errors_match_the_scatter_over_seeds`).
    let mut misses = Vec::new();
    let mut far = Vec::new();
    let mut total = 0;
    for (i, e) in truths().iter().enumerate() {
        let rec = record(e, 11 + i as u64);
        let id = identify(&rec, e.kind(), &IdentifyOptions::default()).unwrap();
        assert!(id.converged, "{}: {}", e.kind(), id.termination);
        let names = natural_names(e.kind(), true);
        let truth = natural_of(e, true);
        for (name, t) in names.iter().zip(&truth) {
            let est = id.param(name).unwrap();
            let (lo, hi) = est.ci95.unwrap_or_else(|| panic!("{}: {name} has no interval", e.kind()));
            let z = (est.value - t) / est.std;
            println!("{:9} {name:6} truth {t:12.6e} est {:12.6e} [{lo:.6e}, {hi:.6e}] z = {z:+.2}", e.kind().name(), est.value);
            total += 1;
            if !(lo <= *t && *t <= hi) {
                misses.push(format!("{} {name}", e.kind()));
            }
            // b = 0 sits on its bound, where the interval is one-sided
            if *t != 0.0 && z.abs() >= 5.0 {
                far.push(format!("{} {name}: {} is {z:.1} standard errors from {t}", e.kind(), est.value));
            }
        }
        // the accuracy: k and α within 5 %
        for name in ["k", "alpha"] {
            let (got, t) = (id.param(name).unwrap().value, truth[names.iter().position(|n| *n == name).unwrap()]);
            assert!((got - t).abs() < 0.05 * t, "{} {name}: {got} vs {t}", e.kind());
        }
    }
    assert_eq!(total, 27);
    assert!(far.is_empty(), "{far:?}");
    assert!(misses.len() <= 4, "truth outside the 95 % interval for {misses:?}");
}

/// Identify `e` from records of `duration` s with `n` noise seeds and check
/// that the reported standard errors are the scatter of the estimates: the
/// sample standard deviation of n estimates has a relative sampling error of
/// about 1/√(2(n − 1)) (15 % for n = 24, 18 % for n = 16), so a ratio outside
/// [0.6, 1.6] means the intervals are wrong. Also no bias beyond 4 standard
/// errors of the mean.
fn scatter_matches_reported(e: &Element, n: u64, duration: f64, viscous: bool) {
    let truth = natural_of(e, viscous);
    let names = natural_names(e.kind(), viscous);
    let p = truth.len();
    let (mut est, mut reported) = (vec![Vec::new(); p], vec![0.0; p]);
    let x = Excitation::Cycles { a0_m: 0.5e-3, a1_m: 10e-3, freq_hz: 1.0 };
    for seed in 0..n {
        let rec = synthesize(e, &x, &SynthOptions { duration_s: duration, rate_hz: 100.0, noise: 0.02, seed: 100 + seed }).unwrap();
        let id = identify(&rec, e.kind(), &IdentifyOptions { viscous, ..Default::default() }).unwrap();
        for j in 0..p {
            est[j].push(id.params[j].value);
            reported[j] += id.params[j].std / n as f64;
        }
    }
    for j in 0..p {
        if truth[j] == 0.0 {
            continue; // b = 0 sits on its bound: a one-sided distribution
        }
        let m = est[j].iter().sum::<f64>() / n as f64;
        let sd = (est[j].iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (n - 1) as f64).sqrt();
        let ratio = sd / reported[j];
        println!("{} {}: scatter {sd:.4e}, reported {:.4e}, ratio {ratio:.2}, mean {m:.6e} (truth {:.6e})", e.kind(), names[j], reported[j], truth[j]);
        assert!((0.6..1.6).contains(&ratio), "{} {}: ratio {ratio}", e.kind(), names[j]);
        assert!((m - truth[j]).abs() < 4.0 * sd / (n as f64).sqrt(), "{} {}: mean {m} vs {}", e.kind(), names[j], truth[j]);
    }
}

#[test]
fn bilinear_standard_errors_match_the_scatter_over_seeds() {
    // observed over 40 seeds: k 0.96, α 0.73, x_y 1.15
    scatter_matches_reported(&truths()[0], 24, 60.0, true);
}

#[test]
fn bouc_wen_standard_errors_match_the_scatter_over_seeds() {
    // 20 s records keep it to a few seconds; observed with these seeds:
    // k 1.03, α 1.08, n 0.83, β 0.82, γ 0.82
    scatter_matches_reported(&truths()[1], 16, 20.0, false);
}

#[test]
fn auto_picks_the_generating_law() {
    // BIC picks the law that made the record; a law that nests it (bw ⊂ ww ⊂
    // gbw) fits as well but pays ln N per extra parameter.
    for (i, e) in truths().iter().enumerate() {
        let rec = record(e, 31 + i as u64);
        let (fits, best) = identify_auto(&rec, &ModelKind::ALL, &IdentifyOptions::default()).unwrap();
        let bic: Vec<String> = fits.iter().map(|f| format!("{} {:.1}", f.model, f.metrics.bic)).collect();
        assert_eq!(fits[best].model, e.kind(), "BIC: {bic:?}");
        // nested laws never fit worse than the law they contain (the search
        // starts from its optimum)
        let sse = |m: ModelKind| fits.iter().find(|f| f.model == m).unwrap().metrics.rmse_newton;
        assert!(sse(ModelKind::Ww) <= sse(ModelKind::Bw) * (1.0 + 1e-9));
        assert!(sse(ModelKind::Gbw) <= sse(ModelKind::Ww) * (1.0 + 1e-9));
    }
}

#[test]
fn locate_finds_the_damaged_element_from_a_ride() {
    // The measured ride: the paper's vehicle with gbw elements (as `hysfit
    // simulate --model gbw` calibrates them) and element 7 worn, α halved;
    // 120 s; only body and bogie displacements are "measured".
    let dir = tempfile::tempdir().unwrap();
    let cfg = hysfit::io::config::Config::paper();
    let cal = cfg.calibration(ModelKind::Gbw, hysfit::vehicle::Group::B, cfg.solver.objective).unwrap();
    let o = hysfit::fit::FitOptions {
        seed: hysfit::io::config::Config::calibration_seed(cfg.solver.seed, ModelKind::Gbw, hysfit::vehicle::Group::B),
        ..cfg.fit_options()
    };
    let healthy = hysfit::calibrate::calibrate(&cal, &o).unwrap().element;
    let Element::Gbw(mut worn) = healthy.clone() else { panic!() };
    worn.alpha *= 0.5;
    std::fs::write(dir.path().join("worn.toml"), hysfit::io::elements::element_to_toml(&Element::Gbw(worn))).unwrap();
    let r = hysfit(dir.path(), &["simulate", "--model", "gbw", "--element", "7=worn.toml", "--duration", "120", "--out", "ride", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // keep the columns a ride's sensors would give
    let keep = ["time_s", "y_C_m", "theta_C_rad", "phi_C_rad", "y_1_m", "phi_1_rad", "y_2_m", "phi_2_rad"];
    let full = std::fs::read_to_string(dir.path().join("ride/gbw/timeseries.csv")).unwrap();
    let mut lines = full.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let idx: Vec<usize> = keep.iter().map(|k| header.iter().position(|h| h == k).unwrap()).collect();
    let mut measured = keep.join(",") + "\n";
    for l in lines {
        let cells: Vec<&str> = l.split(',').collect();
        measured += &(idx.iter().map(|&i| cells[i]).collect::<Vec<_>>().join(",") + "\n");
    }
    std::fs::write(dir.path().join("measured.csv"), measured).unwrap();

    let r = hysfit(
        dir.path(),
        &["identify", "--response", "measured.csv", "--healthy", "gbw", "--locate", "--json", "--out", "found.toml"],
    );
    assert_eq!(r.code, 0, "{}", r.stderr);
    let out = r.stdout;
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    assert_eq!(doc["element"], 7, "{out}");
    assert_eq!(doc["screening"][0]["element"], 7, "{out}");
    let alpha = doc["models"][0]["params"]["alpha"].as_f64().unwrap();
    // the accuracy: within 10 %
    assert!((alpha - worn.alpha).abs() < 0.1 * worn.alpha, "alpha {alpha} vs {}", worn.alpha);
    // it explains nearly all of the healthy vehicle's misfit
    assert!(doc["models"][0]["explained"].as_f64().unwrap() > 0.9, "{out}");

    // feeding back: the identified element rides beside the healthy vehicle
    let r = hysfit(dir.path(), &["simulate", "--model", "gbw", "--element", "7=found.toml", "--duration", "20", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let rides: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let labels: Vec<&str> = rides.as_array().unwrap().iter().map(|r| r["vehicle"].as_str().unwrap()).collect();
    assert_eq!(labels, ["gbw_healthy", "gbw+7=found.toml"]);
}
