//! The recovery study of [`hysfit::identify::recovery`] and the seed spread
//! of the paper's calibrations, printed as Markdown.
//!
//! 1. **Recovery.** For each nonlinear law, `RECOVERY_TRUTHS` truths
//!    (default 100) drawn from the study's distribution with seed
//!    `RECOVERY_SEED` (default 1), each synthesised (60 s at 100 Hz, 2 %
//!    force noise) and identified with the library's default settings, one
//!    fit after another. Printed: the measures per law, the coverage per
//!    parameter, and every truth that was not recovered or not trusted,
//!    with its parameters (# is the trial's index, from 0; even indices are
//!    growing cycles, odd ones random records).
//! 2. **Calibration spread.** The eight calibrations of the embedded paper
//!    config (four laws × groups A, B) with the config's solver settings,
//!    each for seeds 1..=20 (`Config::calibration_seed(seed, law, group)`):
//!    best and worst RMS loop-area error (J), worst/best − 1 (%), and the
//!    fewest starts that agreed on a best.
//!
//! Progress goes to stderr, the tables to stdout. Arguments that
//! `cargo bench` passes (`--bench`, filters) are ignored.
//!
//! Run: `cargo bench --bench recovery` (about 17 minutes on
//! two cores at 100 truths: the gbw fits take most of it), or
//! `RECOVERY_TRUTHS=10 cargo bench --bench recovery` for a quick look;
//! `RECOVERY_LAWS=gbw,ww` runs those laws only, and `RECOVERY_CALIBRATION=0`
//! skips the calibration spread.

use hysfit::calibrate::calibrate;
use hysfit::fit::FitOptions;
use hysfit::hysteresis::ModelKind;
use hysfit::identify::recovery::{failures_markdown, markdown_table, run_study_with, LawReport, Trial};
use hysfit::io::config::Config;
use std::time::Instant;
use hysfit::vehicle::Group;

/// Seeds of the calibration spread.
const CALIBRATION_SEEDS: std::ops::RangeInclusive<u64> = 1..=20;

/// A non-negative integer from the environment, or `default` when unset.
fn env_or(name: &str, default: u64) -> u64 {
    match std::env::var(name) {
        Ok(v) => v.trim().parse().unwrap_or_else(|_| panic!("{name} = {v:?} is not a non-negative integer")),
        Err(_) => default,
    }
}

fn progress(t: &Trial, total: usize) {
    let fit = match &t.fit {
        Ok(f) => format!(
            "RMSE/floor {:.4}, {}/{} starts agree, {:.2} s",
            t.rmse_ratio(),
            f.starts_agreeing,
            f.starts,
            f.seconds
        ),
        Err(e) => format!("fit failed: {e}"),
    };
    eprintln!(
        "  {} #{:<3} ({:>3}/{total}) {:6}: {fit}{}{}",
        t.model,
        t.index,
        t.index + 1,
        t.drawn.excitation.name(),
        if t.recovered() { "" } else { "  NOT RECOVERED" },
        if t.trusted() { "" } else { "  NOT TRUSTED" },
    );
}

/// The laws of `RECOVERY_LAWS` (comma-separated names), or every nonlinear
/// law when unset.
fn laws() -> Vec<ModelKind> {
    match std::env::var("RECOVERY_LAWS") {
        Ok(v) => v
            .split(',')
            .map(|s| s.trim().parse().unwrap_or_else(|e| panic!("RECOVERY_LAWS = {v:?}: {e}")))
            .collect(),
        Err(_) => ModelKind::EVERY[1..].to_vec(),
    }
}

fn recovery(truths: usize, seed: u64) -> Vec<LawReport> {
    laws()
        .into_iter()
        .map(|model| {
            eprintln!("recovery study of {model}: {truths} truths, seed {seed}");
            let t0 = Instant::now();
            let r = run_study_with(model, truths, seed, |t| progress(t, truths))
                .unwrap_or_else(|e| panic!("recovery study of {model}: {e}"));
            eprintln!("  {model} done in {:.0} s", t0.elapsed().as_secs_f64());
            r
        })
        .collect()
}

fn calibration_spread() -> String {
    let cfg = Config::paper();
    let mut s = String::from(
        "| law | group | best RMS (J) | worst RMS (J) | worst/best − 1 | min starts agreeing | mean s/calibration |\n\
         |---|---|---:|---:|---:|---:|---:|\n",
    );
    for model in ModelKind::NONLINEAR {
        for group in Group::ALL {
            let cal = cfg
                .calibration(model, group, cfg.solver.objective)
                .unwrap_or_else(|e| panic!("calibration of {model} {group}: {e}"));
            let (mut best, mut worst, mut agreeing, mut secs) = (f64::INFINITY, 0.0f64, usize::MAX, 0.0);
            for seed in CALIBRATION_SEEDS {
                let o = FitOptions { seed: Config::calibration_seed(seed, model, group), ..cfg.fit_options() };
                let r =
                    calibrate(&cal, &o).unwrap_or_else(|e| panic!("calibration of {model} {group}, seed {seed}: {e}"));
                best = best.min(r.assessment.rms_j);
                worst = worst.max(r.assessment.rms_j);
                agreeing = agreeing.min(r.starts_agreeing);
                secs += r.seconds;
            }
            let n = CALIBRATION_SEEDS.count() as f64;
            eprintln!("calibration spread of {model} {group}: {best:.6e} J to {worst:.6e} J");
            s += &format!(
                "| {model} | {group} | {best:.6e} | {worst:.6e} | {:.1e} % | {agreeing} | {:.2} |\n",
                100.0 * (worst / best - 1.0),
                secs / n
            );
        }
    }
    s
}

fn main() {
    let truths = env_or("RECOVERY_TRUTHS", 100) as usize;
    let seed = env_or("RECOVERY_SEED", 1);
    let t0 = Instant::now();
    let reports = recovery(truths, seed);
    println!("## Recovery: {truths} truths per law, seed {seed}, default identification settings\n");
    println!("{}", markdown_table(&reports));
    let failures = failures_markdown(&reports);
    if failures.is_empty() {
        println!("Every truth was recovered and trusted.\n");
    } else {
        println!("### Truths not recovered or not trusted\n\n{failures}");
    }
    if env_or("RECOVERY_CALIBRATION", 1) != 0 {
        println!("## Calibration spread over seeds {}..={}\n", CALIBRATION_SEEDS.start(), CALIBRATION_SEEDS.end());
        println!("{}", calibration_spread());
    }
    eprintln!("total {:.0} s", t0.elapsed().as_secs_f64());
}
