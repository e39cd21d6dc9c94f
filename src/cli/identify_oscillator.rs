//! `hysfit identify --oscillator FILE.csv`: a mass on one element law,
//! identified from its force input and displacement output
//! (hysfit::identify::oscillator).

use super::{estimates_json, print_params, spinner, Args};
use crate::cli::{say, Outcome, UsageError};
use anyhow::Result;
use hysfit::hysteresis::ModelKind;
use hysfit::identify::oscillator::{identify_oscillator_auto, OscillatorFit, OscillatorOptions, AUTO_LAWS};
use hysfit::plot::{Format, Panel, Series};
use serde_json::{json, Value};

pub(super) fn run(a: &Args) -> Result<Outcome> {
    let path = a.oscillator.as_ref().expect("checked by the caller");
    if a.file.is_some() || a.response.is_some() {
        return Err(UsageError("give one of a record FILE.csv, --response or --oscillator".into()).into());
    }
    let unused: Vec<&str> = [
        (a.baseline.is_some(), "--baseline"),
        (a.no_viscous, "--no-viscous"),
        (a.element.is_some(), "--element"),
        (a.locate, "--locate"),
        (a.balance, "--balance"),
        (a.lowpass.is_some(), "--lowpass"),
        (a.free.is_some(), "--free"),
        (a.channels.is_some(), "--channels"),
        (a.track.is_some(), "--track"),
        (a.calibrated.is_some(), "--calibrated"),
        (a.amplitudes.is_some(), "--amplitudes"),
        (a.record.units.is_some(), "--units"),
        (a.solver.is_some(), "--solver"),
    ]
    .iter()
    .filter(|(set, _)| *set)
    .map(|(_, name)| *name)
    .collect();
    if !unused.is_empty() {
        eprintln!("hysfit: warning: {}: no effect with --oscillator", unused.join(", "));
    }
    let models: Vec<ModelKind> = if a.model == "auto" {
        AUTO_LAWS.to_vec()
    } else {
        let m: ModelKind = a.model.parse().map_err(|e: hysfit::Error| UsageError(format!("--model: {e}")))?;
        if m == ModelKind::Bwbn {
            return Err(UsageError("--model bwbn: not offered with --oscillator (linear, bilinear, bw, ww, gbw or auto)".into()).into());
        }
        vec![m]
    };
    let record = crate::cli::read_oscillator_record(path, a.record.columns.as_deref(), a.vars.as_deref(), a.rate, true)?;
    let opts = OscillatorOptions { periodic_samples: a.periodic_samples, seed: a.seed, ..Default::default() };
    let bar = spinner(a, format!("fitting {} law(s) to {} samples of {}", models.len(), record.len(), path.display()));
    let started = std::time::Instant::now();
    let result = identify_oscillator_auto(&record, &models, &opts);
    bar.finish_and_clear();
    let auto = result?;
    for (m, why) in &auto.skipped {
        eprintln!("hysfit: warning: {m} skipped: {why}");
    }
    let (fits, best, skipped) = (auto.fits, auto.best, auto.skipped);
    let seconds = started.elapsed().as_secs_f64();
    let chosen = &fits[best];
    if let Some(out) = &a.out {
        let header = format!(
            "identified by hysfit {} from {} (law {}, RMSE {:.4e} m)",
            env!("CARGO_PKG_VERSION"),
            path.display(),
            chosen.model().name(),
            chosen.metrics.rmse_newton
        );
        hysfit::io::write_output(out, hysfit::io::system::system_to_toml(&header, &chosen.system).as_bytes())?;
    }
    if let (Some(p), Some(fmt)) = (&a.plot, a.plot.as_deref().map(Format::from_path).transpose()?) {
        let bytes = hysfit::plot::render_grid(&panels(chosen, record.rate_hz), 1, fmt, 1400, 1000, &p.display().to_string())?;
        hysfit::io::write_output(p, &bytes)?;
    }
    let trusted = chosen.starts_agreeing >= 2;
    if !chosen.converged {
        eprintln!(
            "hysfit: warning: {}: the search did not converge inside its box after {} boxes (a parameter at the edge of its range)",
            chosen.model().name(),
            chosen.boxes
        );
    }
    if a.json {
        let doc = json!({
            "oscillator": path.display().to_string(),
            "samples": record.len(),
            "rate_Hz": record.rate_hz,
            "periodic_samples": a.periodic_samples,
            "best_model": chosen.model().name(),
            "mass_kg": chosen.system.mass_kg,
            "models": fits.iter().map(fit_json).collect::<Vec<_>>(),
            "skipped": skipped.iter().map(|(m, why)| json!({"model": m.name(), "reason": why})).collect::<Vec<_>>(),
            "seconds": seconds,
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        print(a, &record, &fits, best, seconds);
        for (m, _) in &skipped {
            say!("  {:<10} skipped (the warning on stderr says why)", m.name());
        }
    }
    if !trusted {
        eprintln!(
            "hysfit: warning: {}: only {} of {} starts reached the best fit; it may be a local optimum",
            chosen.model().name(),
            chosen.starts_agreeing,
            chosen.starts
        );
    }
    if !trusted || !chosen.converged {
        return Ok(Outcome::NotConverged);
    }
    Ok(Outcome::Converged)
}

fn fit_json(f: &OscillatorFit) -> Value {
    let (params, ci, blind) = estimates_json(&f.params);
    json!({
        "model": f.model().name(),
        "mass_kg": f.system.mass_kg,
        "params": params,
        "ci95": ci,
        "not_identifiable": blind,
        "starts": f.starts,
        "starts_agreeing": f.starts_agreeing,
        "rmse_m": f.metrics.rmse_newton,
        "nrmse": f.metrics.nrmse_pct,
        "nrmse_unit": "% of the displacement range",
        "r2": f.metrics.r2,
        "aic": f.metrics.aic,
        "bic": f.metrics.bic,
        "free_params": f.metrics.free_params,
        "evaluations": f.evaluations,
        "converged": f.converged,
        "search_boxes": f.boxes,
        "periods_to_steady_state": f.periods,
        "periods_averaged": f.periods_averaged,
        "noise_rms_m": f.noise_rms_m,
    })
}

fn print(a: &Args, record: &hysfit::oscillator::Record, fits: &[OscillatorFit], best: usize, seconds: f64) {
    let path = a.oscillator.as_ref().expect("checked");
    let f = &fits[best];
    match (f.periods_averaged, f.noise_rms_m) {
        (Some(p), noise) => say!(
            "{}: {} samples at {} Hz, {p} periods of {} averaged{}; fitted as the periodic steady state ({} periods from rest)",
            path.display(),
            record.len(),
            record.rate_hz,
            record.len() / p,
            noise.map_or(String::new(), |s| format!(" (noise {s:.3e} m RMS a period, {:.3e} m on the average)", s / (p as f64).sqrt())),
            f.periods.unwrap_or(0)
        ),
        (None, _) => say!("{}: {} samples at {} Hz, simulated from rest", path.display(), record.len(), record.rate_hz),
    }
    say!("  {:<10} {:>3} {:>12} {:>9} {:>10} {:>14} {:>8}", "law", "p", "RMSE (m)", "NRMSE %", "R²", "BIC", "agree");
    for (i, g) in fits.iter().enumerate() {
        say!(
            "{} {:<10} {:>3} {:>12.4e} {:>9.4} {:>10.6} {:>14.1} {:>8}",
            if i == best { "*" } else { " " },
            g.model().name(),
            g.metrics.free_params,
            g.metrics.rmse_newton,
            g.metrics.nrmse_pct,
            g.metrics.r2,
            g.metrics.bic,
            format!("{}/{}", g.starts_agreeing, g.starts)
        );
    }
    say!("  {} (smallest BIC), {} simulations, {:.1} s:", f.model().name(), f.evaluations, seconds);
    print_params(&f.params);
    if let Some(out) = &a.out {
        say!("  wrote {}", out.display());
    }
}

/// Measured and simulated displacement against time, and their difference.
fn panels(f: &OscillatorFit, rate: f64) -> Vec<Panel> {
    let t: Vec<f64> = (0..f.measured.len()).map(|i| i as f64 / rate).collect();
    // the signals over the first second (a longer stretch is a solid band)
    let shown = f.measured.len().min((rate.ceil() as usize).max(2));
    let mm = |v: &[f64]| v.iter().map(|x| x * 1e3).collect::<Vec<f64>>();
    let series = |label: &str, y: Vec<f64>, dashed: bool| Series { label: label.into(), x: t.clone(), y, dashed, markers: false, scatter: false };
    let err: Vec<f64> = f.measured.iter().zip(&f.simulated).map(|(m, s)| (m - s) * 1e6).collect();
    vec![
        Panel {
            log_y: false,
            bars: None,
            title: format!("oscillator on {}: measured and simulated displacement (first {:.2} s)", f.model().name(), shown as f64 / rate),
            x_label: "time (s)".into(),
            y_label: "displacement y (mm)".into(),
            series: vec![
                Series { x: t[..shown].to_vec(), ..series("measured", mm(&f.measured[..shown]), false) },
                Series { x: t[..shown].to_vec(), ..series("simulated", mm(&f.simulated[..shown]), true) },
            ],
        },
        Panel {
            log_y: false,
            bars: None,
            title: format!("measured − simulated (RMS {:.3e} m)", f.metrics.rmse_newton),
            x_label: "time (s)".into(),
            y_label: "error (µm)".into(),
            series: vec![series("error", err, false)],
        },
    ]
}
