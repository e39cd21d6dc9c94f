//! Recovery study of the oscillator identification (docs/model.md §9),
//! printed as Markdown: for each law of `OSC_LAWS` (default `bw,ww`),
//! `OSC_TRUTHS` random systems (default 20; [`random_system`], seeds from
//! `OSC_SEED`, default 1), each driven by its own random-phase multisine
//! (2048 samples at 750 Hz, 5–150 Hz, 50 N RMS), two periods of the
//! periodic steady state with white displacement noise of 1 % of the
//! response's RMS, identified with the default settings
//! (`--periodic-samples 2048`). Reported per law:
//!
//! * reached: the fit's RMSE is at most the truth's own on the averaged
//!   record (+0.1 %), i.e. the search found the global optimum's basin;
//! * recovered: reached, and k and α within 5 % of the truth;
//! * trusted: converged inside its box and at least two starts agreed;
//! * coverage: per parameter, the share of truths inside its 95 % interval;
//! * seconds per fit, mean and largest.
//!
//! Progress on stderr, the tables on stdout. Run: `cargo bench --bench
//! oscillator_recovery` (about 3 minutes at 20 truths per law on 2 cores).

use hysfit::hysteresis::ModelKind;
use hysfit::identify::oscillator::{identify_oscillator, random_system, synthetic_periodic_record, OscillatorOptions};
use hysfit::oscillator::multisine;
use std::collections::BTreeMap;
use std::time::Instant;

const N: usize = 2048;
const FS: f64 = 750.0;

fn env_or(name: &str, default: u64) -> u64 {
    std::env::var(name).ok().and_then(|v| v.parse().ok()).unwrap_or(default)
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt()
}

fn main() {
    let truths = env_or("OSC_TRUTHS", 20);
    let seed = env_or("OSC_SEED", 1);
    let laws: Vec<ModelKind> =
        std::env::var("OSC_LAWS").unwrap_or_else(|_| "bw,ww".into()).split(',').map(|s| s.trim().parse().expect("a law name")).collect();
    println!("## Oscillator recovery: {truths} random systems per law, seed {seed}, 2 × {N} samples, 1 % noise\n");
    println!("| law | truths | reached | recovered | trusted | coverage of the 95 % intervals | s per fit (mean / max) |");
    println!("|---|---|---|---|---|---|---|");
    let mut failures = Vec::new();
    for law in laws {
        let (mut reached, mut recovered, mut trusted) = (0, 0, 0);
        let mut inside: BTreeMap<String, usize> = BTreeMap::new();
        let mut seconds: Vec<f64> = Vec::new();
        for i in 0..truths {
            let s = seed * 100_000 + i;
            let truth = random_system(law, s).expect("a law with a distribution");
            let u = multisine(N, FS, (5.0, 150.0), 50.0, s + 50_000);
            let clean0 = synthetic_periodic_record(&truth, &u, FS, 1, 0.0, 0).expect("the truth settles").1;
            let sd = 0.01 * (clean0.iter().map(|v| v * v).sum::<f64>() / N as f64).sqrt();
            let (record, clean) = synthetic_periodic_record(&truth, &u, FS, 2, sd, s + 70_000).expect("the truth settles");
            let t0 = Instant::now();
            let fit = identify_oscillator(&record, law, &OscillatorOptions { periodic_samples: Some(N), ..Default::default() });
            seconds.push(t0.elapsed().as_secs_f64());
            let Ok(fit) = fit else {
                failures.push(format!("{law} #{i}: failed: {}", fit.unwrap_err()));
                continue;
            };
            let avg: Vec<f64> = (0..N).map(|j| 0.5 * (record.displacement[j] + record.displacement[j + N])).collect();
            let floor = rms(&clean, &avg);
            let got = fit.metrics.rmse_newton <= floor * 1.001;
            let mut want = vec![("mass_kg".to_string(), truth.mass_kg)];
            want.extend(truth.element.params().into_iter().filter(|(n, _)| *n != "A").map(|(n, v)| (n.to_string(), v)));
            let close = |name: &str| {
                let t = want.iter().find(|(n, _)| n == name).map(|w| w.1).unwrap_or(f64::NAN);
                fit.params.iter().find(|e| e.name == name).is_some_and(|e| (e.value / t - 1.0).abs() < 0.05)
            };
            let mut missed = Vec::new();
            for (name, t) in &want {
                let ok = fit.params.iter().find(|e| &e.name == name).and_then(|e| e.ci95).is_some_and(|(lo, hi)| lo <= *t && *t <= hi);
                *inside.entry(name.clone()).or_default() += usize::from(ok);
                if !ok {
                    missed.push(name.clone());
                }
            }
            reached += usize::from(got);
            recovered += usize::from(got && close("k") && close("alpha"));
            let tr = fit.converged && fit.starts_agreeing >= 2;
            trusted += usize::from(tr);
            if !got || !tr || !missed.is_empty() {
                failures.push(format!(
                    "{law} #{i}: RMSE {:.4e} vs the truth's {floor:.4e}, {}/{} agree, converged {}, truth outside: {}; truth {:?}",
                    fit.metrics.rmse_newton,
                    fit.starts_agreeing,
                    fit.starts,
                    fit.converged,
                    if missed.is_empty() { "none".into() } else { missed.join(", ") },
                    truth
                ));
            }
            eprintln!("{law} {}/{truths}: {:.1} s", i + 1, seconds.last().unwrap());
        }
        let cov: Vec<String> = inside.iter().map(|(k, v)| format!("{k} {:.0} %", 100.0 * *v as f64 / truths as f64)).collect();
        let mean = seconds.iter().sum::<f64>() / seconds.len().max(1) as f64;
        let max = seconds.iter().cloned().fold(0.0, f64::max);
        println!("| {law} | {truths} | {reached} | {recovered} | {trusted} | {} | {mean:.1} / {max:.1} |", cov.join(", "));
    }
    if failures.is_empty() {
        println!("\nEvery truth was reached, trusted and inside all its intervals.");
    } else {
        println!("\n### Truths not reached, not trusted or outside an interval\n");
        for f in failures {
            println!("* {f}");
        }
    }
}
