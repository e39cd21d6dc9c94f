//! The oscillator and its identification (docs/model.md §9) against the
//! Bouc–Wen benchmark's training record and against systems simulated here.

use hysfit::hysteresis::{BoucWen, Element, Linear, ModelKind};
use hysfit::identify::oscillator::{identify_oscillator, random_system, synthetic_periodic_record, OscillatorOptions, FINAL_SUBSTEPS};
use hysfit::oscillator::{Forcing, Oscillator, Record, SteadyOptions};
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use std::f64::consts::PI;

const FS: f64 = 750.0;

/// One period of the benchmark's kind of input: a random-phase multisine,
/// 5–150 Hz, 50 N RMS, seeded.
fn multisine(n: usize, seed: u64) -> Vec<f64> {
    hysfit::oscillator::multisine(n, FS, (5.0, 150.0), 50.0, seed)
}

fn steady(o: &Oscillator, u: &[f64]) -> Vec<f64> {
    let f = Forcing::new(u.to_vec(), FS, true, FINAL_SUBSTEPS).unwrap();
    o.steady_state(&f, &SteadyOptions::default()).unwrap().response.displacement
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>() / a.len() as f64).sqrt()
}

/// `periods` periods of the steady response to `u` with white noise of
/// RMS `noise` (m), seeded.
fn record(o: &Oscillator, u: &[f64], periods: usize, noise: f64, seed: u64) -> Record {
    synthetic_periodic_record(o, u, FS, periods, noise, seed).unwrap().0
}

#[test]
fn the_benchmark_fits_on_three_periods_and_predicts_the_fourth() {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/datasets/boucwen_benchmark_train_multisine.csv")).unwrap();
    let mut r = hysfit::io::oscillator_csv::parse_oscillator_csv(&text, "benchmark", None, None, true).unwrap();
    assert_eq!((r.len(), r.rate_hz), (32768, 750.0));
    let n = 8192;
    let (u4, y4) = (r.force[3 * n..].to_vec(), r.displacement[3 * n..].to_vec());
    r.force.truncate(3 * n);
    r.displacement.truncate(3 * n);
    let fit = identify_oscillator(&r, ModelKind::Bw, &OscillatorOptions { periodic_samples: Some(n), ..Default::default() }).unwrap();
    assert!(fit.starts_agreeing >= 2, "{} of {} starts agree", fit.starts_agreeing, fit.starts);
    // the held-out period: its error is its own noise (7.35e-6 m RMS a
    // period from the scatter between periods), so the model adds nothing
    // visible. Pinned: 7.31204197e-6 m, measured by this test on
    // 2026-12-18 (fit from the default starts, 8 RK4 steps a sample). The
    // search's own stopping tolerance moves it: 7.312045608e-6 with the
    // first search box of the day, 5e-7 relative away; 1e-5 relative
    let held_out = rms(&steady(&fit.system, &u4), &y4);
    assert!((held_out / 7.31204197e-6 - 1.0).abs() < 1e-5, "held-out RMS {held_out:e} m");
    let noise = fit.noise_rms_m.unwrap();
    assert!((held_out - noise).abs() < 0.02 * noise, "held-out {held_out:e} vs noise {noise:e}");
    // the published system (Noël & Schoukens 2016, in hysfit's form,
    // docs/model.md §9), never a start of the search, fits the same
    // averaged periods no better than the fit from the data's own starts
    let published = Oscillator::new(2.0, Element::Bw(BoucWen { k: 1e5, alpha: 0.5, n: 1.0, beta: 800.0, gamma: -1100.0, a: 1.0, b: 10.0 })).unwrap();
    let averaged: Vec<f64> = (0..n).map(|i| (0..3).map(|k| r.displacement[i + k * n]).sum::<f64>() / 3.0).collect();
    let u_avg: Vec<f64> = r.force[..n].to_vec();
    let rms_published = rms(&steady(&published, &u_avg), &averaged);
    assert!(fit.metrics.rmse_newton <= rms_published * (1.0 + 1e-6), "fit {:e} vs published {rms_published:e}", fit.metrics.rmse_newton);
    // and the published values lie inside the fit's 95 % intervals, or
    // within 1 % where the interval is narrower (the record's noise is
    // band-limited, so white-noise intervals are optimistic)
    for (name, truth) in [("mass_kg", 2.0), ("k", 1e5), ("alpha", 0.5), ("n", 1.0), ("beta", 800.0), ("gamma", -1100.0), ("b", 10.0)] {
        let e = fit.params.iter().find(|e| e.name == name).unwrap();
        let (lo, hi) = e.ci95.unwrap();
        assert!((lo <= truth && truth <= hi) || (e.value / truth - 1.0).abs() < 0.01, "{name}: {} [{lo}, {hi}] vs {truth}", e.value);
    }
}

#[test]
fn a_noisy_benchmark_like_record_predicts_a_new_input_within_1e_6_m() {
    // the 1e-6 m level, checked against a noise-free truth: a
    // hardening Bouc–Wen drawn here (not the published one), three 8192-
    // sample periods with 8e-6 m of white noise (the benchmark's level),
    // identified, then driven by a multisine it has never seen
    let truth = Oscillator::new(1.7, Element::Bw(BoucWen { k: 8e4, alpha: 0.6, n: 1.2, beta: 3000.0, gamma: -4500.0, a: 1.0, b: 14.0 })).unwrap();
    let u = multisine(8192, 11);
    let r = record(&truth, &u, 3, 8e-6, 12);
    let fit = identify_oscillator(&r, ModelKind::Bw, &OscillatorOptions { periodic_samples: Some(8192), ..Default::default() }).unwrap();
    assert!(fit.starts_agreeing >= 2);
    let test = multisine(8192, 99);
    let err = rms(&steady(&fit.system, &test), &steady(&truth, &test));
    // measured 1.40e-7 m RMS (2026-12-18)
    assert!(err < 1e-6, "prediction error {err:e} m RMS against the noise-free truth");
    // and a sine sweep from rest (the benchmark's other test: 5 → 150 Hz,
    // 50 N; 40 s here, the official one is 204 s): ≤ 5e-6 m is the
    // target; measured 9.2e-8 m RMS
    let n = 30_000;
    let sweep: Vec<f64> = (0..n)
        .map(|i| {
            let t = i as f64 / FS;
            50.0 * (2.0 * PI * (5.0 * t + 0.5 * 145.0 / (n as f64 / FS) * t * t)).sin()
        })
        .collect();
    let from_rest = |o: &Oscillator| o.respond(&Forcing::new(sweep.clone(), FS, false, FINAL_SUBSTEPS).unwrap(), Default::default()).unwrap().displacement;
    let err = rms(&from_rest(&fit.system), &from_rest(&truth));
    assert!(err < 5e-6, "sweep prediction error {err:e} m RMS against the noise-free truth");
    for e in &fit.params {
        let t = match e.name.as_str() {
            "mass_kg" => 1.7,
            "k" => 8e4,
            "alpha" => 0.6,
            "n" => 1.2,
            "beta" => 3000.0,
            "gamma" => -4500.0,
            _ => 14.0,
        };
        let (lo, hi) = e.ci95.unwrap();
        assert!(lo <= t && t <= hi, "{}: {} [{lo}, {hi}] vs truth {t}", e.name, e.value);
    }
}

#[test]
fn a_linear_oscillator_from_rest_is_identified_back_within_its_intervals() {
    // a record from rest (not periodic): m = 3 kg, k = 2e4 N/m, b = 25 N s/m
    // under a random force, 1 % output noise
    let truth = Oscillator::new(3.0, Element::Linear(Linear { k: 2e4, b: 25.0 })).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(5);
    let u: Vec<f64> = {
        let ms = multisine(3000, 6);
        ms.iter().enumerate().map(|(i, v)| v * (i as f64 / 300.0).min(1.0)).collect()
    };
    let f = Forcing::new(u.clone(), FS, false, FINAL_SUBSTEPS).unwrap();
    let y = truth.respond(&f, Default::default()).unwrap().displacement;
    let sd = 0.01 * (y.iter().map(|v| v * v).sum::<f64>() / y.len() as f64).sqrt();
    let normal = Normal::new(0.0, sd).unwrap();
    let r = Record { rate_hz: FS, start_s: 0.0, force: u, displacement: y.iter().map(|v| v + normal.sample(&mut rng)).collect() };
    let fit = identify_oscillator(&r, ModelKind::Linear, &OscillatorOptions::default()).unwrap();
    for (name, t) in [("mass_kg", 3.0), ("k", 2e4), ("b", 25.0)] {
        let e = fit.params.iter().find(|e| e.name == name).unwrap();
        let (lo, hi) = e.ci95.unwrap();
        assert!(lo <= t && t <= hi, "{name}: {} [{lo}, {hi}] vs truth {t}", e.value);
    }
    assert!((fit.metrics.rmse_newton / sd - 1.0).abs() < 0.05, "RMSE {:e} vs noise {sd:e}", fit.metrics.rmse_newton);
}

#[test]
fn random_systems_of_several_laws_are_identified_back_within_their_intervals() {
    // one random system of each of bw and ww (seeded draws from
    // identify::oscillator::random_system), two 2048-sample periods of their steady response with
    // 1 % white output noise: the fit reaches the noise floor and every
    // parameter's 95 % interval holds its truth. (The bilinear law is left
    // out: its oscillator has no unique periodic steady state, the start
    // state still moves by ~5e-3 of its range after 200 periods.)
    for (i, model) in [ModelKind::Bw, ModelKind::Ww].into_iter().enumerate() {
        let truth = random_system(model, 40 + i as u64).unwrap();
        let u = multisine(2048, 50 + i as u64);
        let clean = steady(&truth, &u);
        let sd = 0.01 * (clean.iter().map(|v| v * v).sum::<f64>() / clean.len() as f64).sqrt();
        let r = record(&truth, &u, 2, sd, 60 + i as u64);
        let fit = identify_oscillator(&r, model, &OscillatorOptions { periodic_samples: Some(2048), ..Default::default() }).unwrap();
        assert!(fit.converged && fit.starts_agreeing >= 2, "{model}: converged {}, {}/{} agree", fit.converged, fit.starts_agreeing, fit.starts);
        // no worse than the truth itself on the averaged record (the truth
        // is never a start)
        let avg: Vec<f64> = (0..2048).map(|j| 0.5 * (r.displacement[j] + r.displacement[j + 2048])).collect();
        let floor = rms(&clean, &avg);
        assert!(fit.metrics.rmse_newton <= floor * (1.0 + 1e-6), "{model}: RMSE {:e} vs the truth's {floor:e}", fit.metrics.rmse_newton);
        let mut want = vec![("mass_kg".to_string(), truth.mass_kg)];
        want.extend(truth.element.params().into_iter().filter(|(n, _)| *n != "A").map(|(n, v)| (n.to_string(), v)));
        for (name, t) in want {
            let e = fit.params.iter().find(|e| e.name == name).unwrap();
            let (lo, hi) = e.ci95.unwrap();
            assert!(lo <= t && t <= hi, "{model} {name}: {} [{lo}, {hi}] vs truth {t}", e.value);
        }
    }
}
