//! `hysfit identify --response FILE.csv --balance`: an element from the
//! vehicle's force balance, its accelerations against the forces of the
//! measured deflections; no track (hysfit::identify::balance).

use super::{fit_json, plot_record, print_against_healthy, read_response, record_outcome, response_heading, spinner, write_identified, Args};
use crate::cli::{say, Outcome, UsageError};
use anyhow::Result;
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::identify::balance::{BalanceReport, ForceBalance};
use hysfit::identify::response::{Response, MIN_EXPLAINED, NOTHING_TO_EXPLAIN};
use hysfit::identify::IdentifyOptions;
use hysfit::io::config::Config;
use hysfit::vehicle::Vehicle;
use serde_json::json;
use std::path::Path;

/// The share of a deflection's variance above half the Nyquist frequency
/// beyond which, without --lowpass, a warning says that it may be noise:
/// white noise of 1.5 % of a deflection's RMS puts 1e-4 there (42 % of its
/// power passes the filter's complement). Measured on the README's 40 s ride: noise-free below 5e-5 for
/// every deflection, 4e-4 with 3 % noise.
const HIGH_BAND_WARNING: f64 = 1e-4;

pub(super) fn run(a: &Args, path: &Path, cfg: &Config, healthy: ModelKind) -> Result<Outcome> {
    for (set, name) in [(a.track.is_some(), "--track"), (a.free.is_some(), "--free")] {
        if set {
            eprintln!("hysfit: warning: {name}: no effect with --balance (the force balance rides no track and fits every parameter of the law)");
        }
    }
    let response = read_response(a, path, cfg)?;
    let balance = ForceBalance::new(&response, &cfg.vehicle, a.lowpass)?;
    if let Some((i, share)) = balance.high_band().filter(|(_, share)| *share > HIGH_BAND_WARNING) {
        eprintln!(
            "hysfit: warning: delta of element {}: {:.3} % of its variance lies above {} Hz, where a suspension's deflection carries little: if that is sensor noise, give --lowpass HZ (the law reverses at every noisy sample, which biases it, and the intervals take the deflections as exact)",
            i + 1,
            100.0 * share,
            0.25 * response.rate_hz
        );
    }
    let groups = super::super::group_elements(a.calibrated.as_deref(), cfg, &[healthy])?;
    let elements: [Element; 8] = std::array::from_fn(|i| groups[&(healthy, Vehicle::group_of(i))].clone());
    let (targets, laws) = match a.element {
        Some(n) => (vec![n - 1], super::models(a)?),
        None => (balance.observed(), if a.model == "auto" { vec![] } else { super::models(a)? }),
    };
    let opts = IdentifyOptions { fit: super::solver(a, hysfit::fit::Solver::Lm)?, ..Default::default() };
    let t0 = std::time::Instant::now();
    let bar = spinner(a, format!("force balance: fitting {} element(s) to {} samples", targets.len(), response.samples));
    let report = balance.locate(&elements, &targets, &laws, &opts);
    bar.finish_and_clear();
    let report = report?;
    let seconds = t0.elapsed().as_secs_f64();
    let chosen = report.chosen();
    let fit = chosen.report.chosen();
    if let Some(p) = &a.out {
        let what = format!("element {}, law {}, explains {:.2} % of the healthy misfit", chosen.element, fit.model, 100.0 * chosen.explained());
        write_identified(p, &format!("the force balance of {}", path.display()), &what, &fit.element)?;
    }
    if let Some(p) = &a.plot {
        let title = format!("{}, element {} from the force balance", path.display(), chosen.element);
        plot_record(p, Path::new(&title), &chosen.record, fit, &[])?;
    }
    if a.json {
        print_json(a, path, &response, &balance, healthy, &report, seconds)?;
    } else {
        print_text(a, path, &response, &balance, healthy, &elements, &report, seconds);
    }
    if chosen.healthy_misfit > NOTHING_TO_EXPLAIN && chosen.explained() < MIN_EXPLAINED {
        eprintln!(
            "hysfit: warning: element {} explains only {:.1} % of the healthy misfit of the force balance (less than {:.0} %): no single element differs from the healthy vehicle (it may be healthy: compare the healthy misfit with the sensors' noise), or the healthy law (--healthy {}), the config's vehicle or noise on the deflections (--lowpass) is not right",
            chosen.element,
            100.0 * chosen.explained(),
            100.0 * MIN_EXPLAINED,
            a.healthy
        );
    }
    Ok(record_outcome(&chosen.report))
}

/// What the balance used, in words.
fn sources(balance: &ForceBalance, lowpass: Option<f64>) -> String {
    let rates = if (0..4).any(|i| balance.measured_velocity(i)) {
        "rates of elements 1-4 from the velocity channels, others by differences of δ"
    } else {
        "rates by differences of δ"
    };
    let filter = lowpass.map(|f| format!("; deflections low-passed at {f} Hz (zero phase)")).unwrap_or_default();
    format!("{}; {rates}{filter}", balance.accelerometers().join(", "))
}

#[allow(clippy::too_many_arguments)]
fn print_text(
    a: &Args,
    path: &Path,
    response: &Response,
    balance: &ForceBalance,
    healthy: ModelKind,
    elements: &[Element; 8],
    report: &BalanceReport,
    seconds: f64,
) {
    say!("{}", response_heading(path, response, healthy));
    let observed: Vec<String> = balance.observed().iter().map(|i| (i + 1).to_string()).collect();
    say!("force balance (no track): elements {} seen by {}", observed.join(", "), sources(balance, a.lowpass));
    say!("\n  {:<8} {:<9} {:>12} {:>12} {:>10} {:>6} {:>9}", "element", "law", "misfit", "healthy", "explained", "agree", "NRMSE %");
    for (i, f) in report.fits.iter().enumerate() {
        let c = f.report.chosen();
        say!(
            "{} {:<8} {:<9} {:>12.4e} {:>12.4e} {:>9.2}% {:>6} {:>9.3}",
            if i == 0 { "*" } else { " " },
            f.element,
            c.model.name(),
            f.misfit,
            f.healthy_misfit,
            100.0 * f.explained(),
            format!("{}/{}", c.starts_agreeing, c.starts),
            c.metrics.nrmse_pct
        );
    }
    let chosen = report.chosen();
    let fit = chosen.report.chosen();
    say!("\n  element {} ({}), identified parameters (its force as the accelerations measure it):", chosen.element, fit.model);
    print_against_healthy(&fit.params, fit.model, &elements[chosen.element - 1]);
    say!("  ({seconds:.1} s)");
}

fn print_json(a: &Args, path: &Path, response: &Response, balance: &ForceBalance, healthy: ModelKind, report: &BalanceReport, seconds: f64) -> Result<()> {
    let one = |f: &hysfit::identify::balance::BalanceFit| {
        let mut v = fit_json(f.report.chosen());
        v["element"] = json!(f.element);
        v["misfit"] = json!(f.misfit);
        v["healthy_misfit"] = json!(f.healthy_misfit);
        v["explained"] = json!(f.explained());
        v
    };
    let chosen = report.chosen();
    let doc = json!({
        "response": path.display().to_string(),
        "method": "force_balance",
        "channels": response.channels.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "samples": response.samples,
        "healthy": healthy.name(),
        "accelerometers": balance.accelerometers(),
        "observed_elements": balance.observed().iter().map(|i| i + 1).collect::<Vec<_>>(),
        "lowpass_hz": a.lowpass,
        "element": chosen.element,
        "best_model": chosen.report.chosen().model.name(),
        "models": report.fits.iter().map(one).collect::<Vec<_>>(),
        "seconds": seconds,
    });
    println!("{}", serde_json::to_string_pretty(&doc)?);
    Ok(())
}

/// Refuse --lowpass without --balance.
pub(super) fn check_flags(a: &Args) -> Result<()> {
    if a.lowpass.is_some() && !a.balance {
        return Err(UsageError("--lowpass needs --balance".into()).into());
    }
    if a.balance && a.response.is_none() {
        return Err(UsageError("--balance needs --response FILE.csv".into()).into());
    }
    Ok(())
}
