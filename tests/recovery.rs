//! A fixed slice of the recovery study ([`hysfit::identify::recovery`],
//! run in full by `cargo bench --bench recovery`), the seed independence of
//! identification on shapes unlike those of `tests/identify.rs`, and the
//! seed independence of a calibration.
//!
//! Run in release: `cargo test --release --test recovery`.

use hysfit::calibrate::calibrate;
use hysfit::fit::FitOptions;
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::identify::recovery::{
    noise_floor, record_scale, run_study, run_trial, skip_to, synth_options, Draw, Trial, CYCLES, PARAM_TOLERANCE,
    RMSE_FACTOR,
};
use hysfit::identify::synth::synthesize_full;
use hysfit::identify::{identify, IdentifyOptions};
use hysfit::io::config::Config;
use hysfit::vehicle::Group;

/// The study's seed, as the bench's default (`RECOVERY_SEED` unset).
const STUDY_SEED: u64 = 1;

/// Largest distance of an identifiable estimate from its truth, in its
/// reported standard errors. With ~20 identifiable parameters per run, a
/// 5σ excursion of a correct Gaussian estimate has probability ~10⁻⁵: one
/// means a wrong standard error or a wrong optimum, not bad luck.
const MAX_Z: f64 = 5.0;

/// The problems of one trial, empty when it is recovered and trusted with
/// every identifiable estimate within [`MAX_Z`] standard errors.
fn problems(t: &Trial) -> Vec<String> {
    let mut out = Vec::new();
    let tag = format!("{} truth {} ({})", t.model, t.index, t.drawn.excitation.name());
    let fit = match &t.fit {
        Ok(f) => f,
        Err(e) => return vec![format!("{tag}: fit failed: {e}")],
    };
    if !t.recovered() {
        let rel = |n: &str| fit.param(n).map_or(f64::NAN, |p| p.relative_error());
        out.push(format!(
            "{tag}: not recovered: RMSE/floor {:.4} (≤ {RMSE_FACTOR}), k off {:.1} %, alpha off {:.1} % (≤ {} %); truth {:?}",
            t.rmse_ratio(),
            100.0 * rel("k"),
            100.0 * rel("alpha"),
            100.0 * PARAM_TOLERANCE,
            t.drawn.truth
        ));
    }
    if !t.trusted() {
        out.push(format!("{tag}: not trusted: {}/{} starts agree", fit.starts_agreeing, fit.starts));
    }
    // a parameter reported not identifiable claims no interval, and its
    // linearised standard error says nothing on a flat valley: skipped
    for p in fit.params.iter().filter(|p| p.estimate.identifiable) {
        let z = p.z_score();
        if z.abs() > MAX_Z {
            out.push(format!(
                "{tag}: {} = {:.6e} is {z:.1} standard errors from the truth {:.6e}",
                p.estimate.name, p.estimate.value, p.truth
            ));
        }
    }
    out
}

#[test]
fn a_slice_of_the_study_is_recovered_and_trusted() {
    // The first truths of the bench's study (seed 1): 3 each of bilinear,
    // bw and ww and 1 of gbw (a gbw fit takes ~20 s, three would not keep
    // the test well under a minute); truths 0 and 2 on growing cycles,
    // truth 1 on a random record. Every one must be recovered (RMSE ≤ 1.02 × the
    // noise floor, k and α within 5 %, the study's definition) and trusted
    // (≥ 2 starts agree), since the study's target is ≥ 99 % recovered.
    let mut found = Vec::new();
    for (model, n) in [(ModelKind::Bilinear, 3), (ModelKind::Bw, 3), (ModelKind::Ww, 3), (ModelKind::Gbw, 1)] {
        let r = run_study(model, n, STUDY_SEED).unwrap();
        assert_eq!(r.trials.len(), n);
        for t in &r.trials {
            found.extend(problems(t));
        }
    }
    assert!(found.is_empty(), "{}", found.join("\n"));
}

#[test]
fn a_slice_of_the_bwbn_study_is_recovered_within_its_intervals() {
    // One bwbn truth of the bench's study (seed 1, truth [`BWBN_TRUTH`]): a degrading,
    // pinching element on 60 growing cycles with 2 % force noise (the issue's
    // recovery test; the full study is `RECOVERY_LAWS=bwbn cargo bench
    // --bench recovery`). As for the other laws: recovered (RMSE ≤ 1.02 ×
    // the noise floor, k and α within 5 %), trusted, and every parameter the
    // fit reports identifiable within 5 standard errors of its truth.
    let mut rng = skip_to(ModelKind::Bwbn, STUDY_SEED, BWBN_TRUTH).unwrap();
    let t = run_trial(ModelKind::Bwbn, BWBN_TRUTH, &mut rng).unwrap();
    let fit = t.fit.as_ref().map(|f| (f.starts_agreeing, f.starts, f.seconds));
    eprintln!("bwbn truth {}: RMSE/floor {:.4}, (agreeing, starts, s) {fit:?}", t.index, t.rmse_ratio());
    let found = problems(&t);
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// The truth of the bwbn slice, the quickest of the first eight (measured
/// 3.6–5.3 s alone; 3–14 s for the others, session 8). In session 8 truths
/// 2, 4 and 6 were not recovered; since session 13 every one of the
/// study's first 48 truths reaches the noise floor (README, recovery).
const BWBN_TRUTH: usize = 3;

#[test]
fn the_bwbn_truth_with_a_narrow_pinch_is_recovered_within_its_intervals() {
    // Truth 15 of the same study: degradation and a pinch of width
    // ψ_p (λ + ζ_s) ≈ 0.11 X that sets in within the first 1/42 of a cycle
    // at X (p~ = 1333 in the search's units). It lay beyond the old box of
    // p~ (≤ 10³), and then outside every design start's box: three starts
    // agreed on a wide pinch at 1.78 times the noise floor (session 13,
    // docs/decisions.md). Now: recovered (RMSE ≤ 1.02 × the floor, k and α
    // within 5 %) and every parameter reported identifiable within 5
    // standard errors of its truth. One start of 17 reaches the best, so
    // the fit is reported not trusted, which is what it should say; that
    // one line of `problems` is not asserted here.
    let mut rng = skip_to(ModelKind::Bwbn, STUDY_SEED, 15).unwrap();
    let t = run_trial(ModelKind::Bwbn, 15, &mut rng).unwrap();
    eprintln!("bwbn truth 15: RMSE/floor {:.4}", t.rmse_ratio());
    let found: Vec<String> = problems(&t).into_iter().filter(|p| !p.contains("not trusted")).collect();
    assert!(found.is_empty(), "{}", found.join("\n"));
}

/// The sweep's truths, in the search coordinates at the record's scale x
/// (m): a bilinear law with an early yield, a hardening bw, a strongly
/// asymmetric ww (one loading branch saturates at ~0.14 X, the other not
/// within the record), and a gbw whose phase 3 hardens.
fn sweep_truths(x: f64) -> Vec<Element> {
    let d = |k: f64, alpha: f64, coords: Vec<f64>| Draw { k, alpha, coords };
    [
        (ModelKind::Bilinear, d(8e5, 0.4, vec![0.08 * x])),
        (ModelKind::Bw, d(3e5, 0.3, vec![0.8, -0.45, 0.3])),
        (ModelKind::Ww, d(1.2e6, 0.1, vec![1.8, 0.5, 0.2, 0.5])),
        (ModelKind::Gbw, d(6e4, 0.5, vec![1.2, 0.5, -0.4, 0.4, 0.6, 0.2, 0.3])),
    ]
    .into_iter()
    .map(|(m, d)| d.element(m, x).unwrap_or_else(|e| panic!("{m}: {e}")))
    .collect()
}

#[test]
fn every_seed_reaches_the_noise_floor_with_the_same_fit() {
    // One record per law (growing cycles, 2 % noise), identified with the
    // design seeds 1..=5. At the global optimum the RMSE is at most the
    // noise floor (the truth itself is a candidate, with RMSE = floor), so
    // RMSE ≤ 1.02 × floor leaves 2 % for the search's tolerance only. The
    // seeds scramble the design alone; the search stops when three starts
    // agree within 0.1 % of S (0.05 % of RMSE), so seeds that found the
    // same optimum agree within 0.1 % of RMSE; more means one stopped in
    // another basin.
    for (i, truth) in sweep_truths(record_scale(&CYCLES, &synth_options(1)).unwrap()).iter().enumerate() {
        let model = truth.kind();
        let s = synthesize_full(truth, &CYCLES, &synth_options(21 + i as u64)).unwrap();
        let floor = noise_floor(&s);
        let rmse: Vec<f64> = (1..=5u64)
            .map(|seed| {
                let opts = IdentifyOptions {
                    fit: FitOptions { seed, ..IdentifyOptions::default().fit },
                    ..Default::default()
                };
                let id = identify(&s.record, model, &opts).unwrap();
                let r = id.metrics.rmse_newton;
                println!(
                    "{model} seed {seed}: RMSE/floor {:.5}, {}/{} starts agree",
                    r / floor,
                    id.starts_agreeing,
                    id.starts
                );
                assert!(r <= RMSE_FACTOR * floor, "{model} seed {seed}: RMSE {r} N vs floor {floor} N");
                r
            })
            .collect();
        let (lo, hi) = rmse.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
        assert!(hi / lo - 1.0 <= 1e-3, "{model}: RMSE over seeds {rmse:?}");
    }
}

#[test]
fn ww_calibration_does_not_depend_on_the_seed() {
    // Group A of the paper's Wang–Wen calibration with seeds 1..=10. One
    // run stops when three starts agree within 0.2 % of the cost (0.1 % of
    // the RMS); 1 % across seeds allows different polishing ends of one
    // optimum but not a seed that settles in a worse basin.
    let cfg = Config::paper();
    let cal = cfg.calibration(ModelKind::Ww, Group::A, cfg.solver.objective).unwrap();
    let rms: Vec<f64> = (1..=10u64)
        .map(|seed| {
            let o = FitOptions { seed: Config::calibration_seed(seed, ModelKind::Ww, Group::A), ..cfg.fit_options() };
            calibrate(&cal, &o).unwrap().assessment.rms_j
        })
        .collect();
    let (lo, hi) = rms.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &r| (a.min(r), b.max(r)));
    assert!(hi / lo - 1.0 <= 0.01, "RMS (J) over seeds 1..=10: {rms:?}");
}
