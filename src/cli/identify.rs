//! `hysfit identify`: fit element laws to a measured force–displacement
//! record, or one element of the vehicle to a measured ride response
//! (docs/model.md §7).

#[path = "identify_balance.rs"]
mod balance;
#[path = "identify_oscillator.rs"]
mod oscillator;

use super::say;
use super::units::{parse_length, show_interval, show_param, show_value};
use super::{Outcome, UsageError};
use anyhow::{Context, Result};
use hysfit::fit::{FitOptions, Solver};
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::identify::cycles::{cycle_table, Cycle, CycleOptions};
use hysfit::identify::damage::{degradation_of, relative_change, Damage, Degradation};
use hysfit::identify::report::{identify_record, RecordReport};
use hysfit::identify::response::{ElementFit, Response, RideSetup, MIN_EXPLAINED};
use hysfit::identify::response_run::{check_track_covers, identify_from_ride, response_fit_options, ResponseReport, Target, TimeBase};
use hysfit::identify::uncertainty::Estimate;
use hysfit::identify::{Identified, IdentifyOptions, Record};
use hysfit::io::config::Config;
use hysfit::io::elements::element_to_toml;
use hysfit::plot::{self, Format, Panel, Series};
use hysfit::track::{Profile, SpeedProfile};
use serde_json::{json, Value};
use std::path::{Path, PathBuf};

/// Arguments of `hysfit identify`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(after_help = "Examples:\n  \
hysfit identify datasets/synth_bw_cycles.csv --out bw.toml --plot bw.svg\n  \
hysfit identify datasets/ganey2015_ufp_damper.csv --columns 1,2 --units mm,kN --model gbw\n  \
hysfit identify --response ride/gbw/timeseries.csv --healthy gbw --locate\n  \
hysfit identify --response ride/gbw/timeseries.csv --healthy gbw --locate --balance")]
pub struct Args {
    /// Force–displacement record (CSV). Columns by header name (displacement…,
    /// force…, time…; a unit suffix such as _mm or _kN is honoured) or by
    /// --columns. Not used with --response.
    #[arg(value_name = "FILE.csv")]
    file: Option<PathBuf>,
    #[command(flatten)]
    record: super::RecordColumns,
    /// Law to identify: linear, bilinear, bw, ww, gbw, bwbn, or auto (all
    /// six; the best by BIC is chosen). bwbn (degradation and pinching) is
    /// fitted in nested stages: bw, then bw with degradation and bw with pinching, then all.
    /// With --element: the element's law (auto: the paper's five, each from
    /// the config's calibrated element of that law; bwbn frees k, alpha,
    /// delta_nu and delta_eta by default).
    #[arg(long, default_value = "auto", value_name = "LAW")]
    model: String,
    /// Do not fit a viscous part b δ̇ even when the record has time.
    #[arg(long)]
    no_viscous: bool,
    /// A healthy element (single-element TOML, as `--out` writes it): adds
    /// damage indicators (changes in secant stiffness, W per cycle and
    /// asymmetry at --amplitudes, in α and in φ).
    #[arg(long, value_name = "FILE.toml")]
    baseline: Option<PathBuf>,
    /// Amplitudes of the damage indicators (lengths with unit, comma
    /// separated). Default: 25 %, 50 % and 100 % of the record's largest |δ|.
    #[arg(long, value_delimiter = ',', value_parser = parse_length, value_name = "X,…")]
    amplitudes: Option<Vec<f64>>,
    /// Write the chosen element (best law, or the one --model names) as a
    /// single-element TOML that `hysfit simulate --element N=FILE` reads.
    #[arg(long, value_name = "FILE.toml")]
    out: Option<PathBuf>,
    /// Plot the measured loop against the fitted one (.svg or .png); with
    /// --response, the measured and fitted first channel against time.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Print one JSON document on stdout instead of tables.
    #[arg(long)]
    json: bool,
    /// Local optimiser of each start of the multi-start search: lm
    /// (Levenberg–Marquardt, the default), nelder-mead, pso or pso+nm.
    #[arg(long, value_name = "SOLVER")]
    solver: Option<String>,
    /// Seed of the search's space-filling design (and of a swarm). It makes
    /// a run reproducible; it does not change the answer, which is checked
    /// by how many starts agree.
    #[arg(long, default_value_t = 2026, value_name = "N")]
    seed: u64,
    /// Measured ride response (CSV with time_s and any channels that
    /// `hysfit simulate` writes, e.g. its timeseries.csv) instead of a record.
    #[arg(long, value_name = "FILE.csv")]
    response: Option<PathBuf>,
    /// The configuration: with --response the ride's (vehicle, track seed,
    /// speed profile, integrator, calibration); for a record, its reference
    /// frequency sets the viscous part of W in the damage indicators.
    /// Default: the embedded paper config.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// With --response: the law of the healthy vehicle's elements (each
    /// group its calibrated element, as `hysfit simulate --model LAW`).
    #[arg(long, default_value = "linear", value_name = "LAW")]
    healthy: String,
    /// With --response: calibrated elements (from `hysfit calibrate --out`)
    /// instead of calibrating now.
    #[arg(long, value_name = "FILE.toml")]
    calibrated: Option<PathBuf>,
    /// With --response: the measured track the ride ran over (CSV with
    /// columns distance_m,left_m,right_m, as `hysfit simulate --track` reads
    /// and `--export-track` writes) instead of the config's seeded one.
    #[arg(long, value_name = "FILE.csv")]
    track: Option<PathBuf>,
    /// With --response: the channels to match (default: every response
    /// channel in the file).
    #[arg(long, value_delimiter = ',', value_name = "NAME,…")]
    channels: Option<Vec<String>>,
    /// With --response: identify this element (1–8) with the vehicle in the
    /// loop: its law (--model) and parameters (--free).
    #[arg(long, value_name = "N")]
    element: Option<usize>,
    /// With --response: find which element differs from the healthy vehicle
    /// and by how much.
    #[arg(long)]
    locate: bool,
    /// With --response and --locate or --element N: identify from the
    /// vehicle's force balance instead of rides over the track. Each
    /// accelerometer (a_body_*_mps2, a_bogie1_mps2, a_bogie2_mps2) is
    /// matched sample by sample by the forces of the elements it sees,
    /// run along their measured deflections (delta_N_m, or for elements 1-4
    /// the seven displacement channels): no track enters, so an erroneous
    /// track cannot bias it. --locate fits each element an accelerometer
    /// sees with its healthy law (every parameter free); --element N fits
    /// the laws of --model.
    #[arg(long)]
    balance: bool,
    /// With --balance: low-pass the deflections (and rates) at HZ before the
    /// laws run along them (zero phase, order-4 Butterworth magnitude as
    /// MATLAB's filtfilt): sensor noise makes a hysteretic law reverse at
    /// every sample, which biases its force. Choose HZ above the
    /// suspension's band (10 Hz for the paper's vehicle). The intervals
    /// then include what the noise left below HZ does, at the level the
    /// filter removed. Default: none (the deflections are taken as exact).
    #[arg(long, value_name = "HZ")]
    lowpass: Option<f64>,
    /// With --element: the parameters to fit (default: k, alpha and the
    /// law's damage parameter: bilinear x_y, ww phi, gbw c, bwbn delta_nu
    /// and delta_eta (searched from 0 up to 20 / the element's energy over
    /// the ride); linear k, b).
    #[arg(long, value_delimiter = ',', value_name = "NAME,…")]
    free: Option<Vec<String>>,
    /// Identify a mass on one element law from its force input and
    /// displacement output (CSV: time_s, force_N, displacement_m by header,
    /// or --columns TIME,FORCE,DISPLACEMENT; FORCE,DISPLACEMENT with --rate):
    /// output error on the simulated displacement, from starts found in the
    /// data (a linear fit, then the law on the restoring force). --model:
    /// linear, bilinear, bw, ww, gbw or auto (those five); --out writes a
    /// system TOML that `hysfit oscillate` reads.
    #[arg(long, value_name = "FILE.csv")]
    oscillator: Option<PathBuf>,
    /// With --oscillator: the record is whole periods of N samples in
    /// steady state; they are averaged and fitted as one period of the
    /// periodic steady state.
    #[arg(long, value_name = "N")]
    periodic_samples: Option<usize>,
    /// With --oscillator and a MAT-file (.mat, Level 5, compressed or not):
    /// its variables FORCE,DISPLACEMENT[,TIME], each a numeric vector.
    /// Default: u,y (the benchmark's names; then --rate is needed).
    #[arg(long, value_delimiter = ',', value_name = "U,Y[,T]")]
    vars: Option<Vec<String>>,
    /// With --oscillator: the sample rate (Hz) of a record without a time column.
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
}

/// A spinner with elapsed time on stderr (hidden when stderr is not a
/// terminal, and with --json).
fn spinner(a: &Args, msg: String) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new_spinner();
    if a.json {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    if let Ok(style) = indicatif::ProgressStyle::with_template("{spinner} {msg} ({elapsed})") {
        bar.set_style(style);
    }
    bar.set_message(msg);
    bar.enable_steady_tick(std::time::Duration::from_millis(120));
    bar
}

fn solver(a: &Args, default: Solver) -> Result<FitOptions> {
    let s = match &a.solver {
        Some(s) => s.parse().map_err(|e: hysfit::Error| UsageError(format!("--solver: {e}")))?,
        None => default,
    };
    Ok(FitOptions { solver: s, seed: a.seed, ..Default::default() })
}

/// The laws --model names; `auto` is every law for a record and the
/// paper's five for a response (--element).
fn models(a: &Args) -> Result<Vec<ModelKind>> {
    if a.model == "auto" && a.element.is_some() {
        Ok(ModelKind::ALL.to_vec())
    } else if a.model == "auto" {
        Ok(ModelKind::EVERY.to_vec())
    } else {
        Ok(vec![a.model.parse().map_err(|e: hysfit::Error| UsageError(format!("--model: {e}")))?])
    }
}

fn read_element(path: &Path) -> Result<Element> {
    let text = hysfit::io::read_text(path)?;
    Ok(hysfit::io::elements::parse_element(&text, &path.display().to_string())?)
}

/// Warn about flags that have no effect in this mode (a record, or
/// --response); a file they name must still exist.
fn warn_unused(a: &Args) -> Result<()> {
    let response = a.response.is_some();
    let mut unused: Vec<&str> = Vec::new();
    let mut files: Vec<(&str, PathBuf)> = Vec::new();
    let mut flag = |set: bool, name: &'static str, file: Option<&Path>| {
        if set {
            unused.push(name);
        }
        if let Some(f) = file.filter(|_| set) {
            files.push((name, f.to_path_buf()));
        }
    };
    if response {
        flag(a.record.columns.is_some(), "--columns", None);
        flag(a.record.units.is_some(), "--units", None);
        flag(a.no_viscous, "--no-viscous", None);
        flag(a.baseline.is_some(), "--baseline", a.baseline.as_deref());
        flag(a.amplitudes.is_some(), "--amplitudes (needs a record and --baseline)", None);
        flag(a.free.is_some() && a.element.is_none(), "--free (needs --element)", None);
        flag(a.periodic_samples.is_some(), "--periodic-samples (needs --oscillator)", None);
        flag(a.rate.is_some(), "--rate (needs --oscillator)", None);
        flag(a.vars.is_some(), "--vars (needs --oscillator)", None);
    } else {
        flag(a.vars.is_some(), "--vars (needs --oscillator)", None);
        flag(a.periodic_samples.is_some(), "--periodic-samples (needs --oscillator)", None);
        flag(a.rate.is_some(), "--rate (needs --oscillator)", None);
        flag(a.calibrated.is_some(), "--calibrated", a.calibrated.as_deref());
        flag(a.track.is_some(), "--track", a.track.as_deref());
        flag(a.channels.is_some(), "--channels", None);
        flag(a.free.is_some(), "--free", None);
        flag(a.healthy != "linear", "--healthy", None);
        flag(a.amplitudes.is_some() && a.baseline.is_none(), "--amplitudes (needs --baseline)", None);
    }
    for (name, f) in files {
        if !f.exists() {
            return Err(UsageError(format!("{name} {}: no such file", f.display())).into());
        }
    }
    if !unused.is_empty() {
        let mode = if response { "with --response" } else { "on a record" };
        eprintln!("hysfit: warning: {} {}: no effect {mode}", unused.join(", "), if unused.len() == 1 { "has" } else { "have" });
    }
    Ok(())
}

pub fn run(a: Args) -> Result<Outcome> {
    super::check_outputs(
        &[
            ("record", a.file.as_deref()),
            ("--baseline", a.baseline.as_deref()),
            ("--response", a.response.as_deref()),
            ("--oscillator", a.oscillator.as_deref()),
            ("--config", a.config.as_deref()),
            ("--calibrated", a.calibrated.as_deref()),
            ("--track", a.track.as_deref()),
        ],
        &[("--out", a.out.as_deref()), ("--plot", a.plot.as_deref())],
        a.json,
    )?;
    if let Some(p) = &a.plot {
        Format::from_path(p)?;
    }
    if a.oscillator.is_some() {
        return oscillator::run(&a);
    }
    balance::check_flags(&a)?;
    warn_unused(&a)?;
    if a.response.is_some() {
        return run_response(&a);
    }
    let file = a.file.as_ref().ok_or_else(|| UsageError("give a record FILE.csv, or --response FILE.csv".into()))?;
    if a.locate || a.element.is_some() {
        return Err(UsageError("--locate and --element need --response FILE.csv".into()).into());
    }
    let record = a.record.read(file)?;
    let models = models(&a)?;
    let baseline = a.baseline.as_deref().map(read_element).transpose()?;
    let opts = IdentifyOptions { fit: solver(&a, Solver::Lm)?, viscous: !a.no_viscous, ..Default::default() };
    let bar = spinner(&a, format!("fitting {} law(s) to {} samples", models.len(), record.len()));
    let report = identify_record(&record, &models, &opts);
    bar.finish_and_clear();
    let report = report?;
    let chosen = report.chosen();
    let amplitudes = a.amplitudes.clone().unwrap_or_else(|| record.default_amplitudes());
    let beyond = record.beyond(&amplitudes);
    if !beyond.is_empty() && (a.baseline.is_some() || a.amplitudes.is_some()) {
        let shown: Vec<String> = beyond.iter().map(|v| format!("{:.3} mm", v * 1e3)).collect();
        eprintln!(
            "hysfit: warning: --amplitudes {}: beyond the record's largest |δ| ({:.3} mm); the damage indicators there extrapolate the fitted law",
            shown.join(", "),
            record.max_abs_delta() * 1e3
        );
    }
    // the viscous part of W at the config's reference frequency
    let omega = 2.0 * std::f64::consts::PI * Config::load(a.config.as_deref())?.reference.f_ref_hz;
    let damage = baseline.as_ref().map(|b| report.damage(b, &amplitudes, omega)).transpose()?;
    if let Some(p) = &a.out {
        let what = format!("law {}, NRMSE {:.3} % of the force range, BIC {:.1}", chosen.model, chosen.metrics.nrmse_pct, chosen.metrics.bic);
        write_identified(p, &file.display().to_string(), &what, &chosen.element)?;
    }
    let cycles = cycle_table(&record.delta, &record.force, &CycleOptions::default())?;
    if let Some(p) = &a.plot {
        plot_record(p, file, &record, chosen, &cycles)?;
    }
    let degradation = degradation_of(&chosen.element, &record.delta);
    if a.json {
        print_record_json(file, &record, &report, damage.as_ref(), &cycles, degradation.as_ref())?;
    } else {
        print_fits(&record, &report, file);
        print_cycles_summary(&cycles, file);
        if let Some(g) = &degradation {
            print_degradation(g);
        }
        if let Some(d) = &damage {
            print_damage(d);
        }
    }
    Ok(record_outcome(&report))
}

/// Write `element` to `p` as a single-element TOML (what `simulate
/// --element N=FILE` reads) under the comment "identified by hysfit VERSION
/// from `from`: `what`".
fn write_identified(p: &Path, from: &str, what: &str, element: &Element) -> Result<()> {
    let header = format!("# identified by hysfit {} from {from}: {what}\n", env!("CARGO_PKG_VERSION"));
    hysfit::io::write_output(p, (header + &element_to_toml(element)).as_bytes())?;
    Ok(())
}

/// The `--json` document of a record identification.
fn print_record_json(
    file: &Path,
    record: &Record,
    report: &RecordReport,
    damage: Option<&Damage>,
    cycles: &[Cycle],
    degradation: Option<&Degradation>,
) -> Result<()> {
    let mut doc = json!({
        "file": file.display().to_string(),
        "samples": record.len(),
        "best_model": report.chosen().model.name(),
        "models": report.fits.iter().map(fit_json).collect::<Vec<_>>(),
        "cycles": super::cycles_json(cycles),
    });
    if let Some(d) = damage {
        doc["damage"] = damage_json(d);
    }
    if let Some(g) = degradation {
        doc["degradation"] = serde_json::to_value(g)?;
    }
    println!("{}", serde_json::to_string_pretty(&doc)?);
    Ok(())
}

/// What the chosen degrading element loses over the record.
fn print_degradation(g: &Degradation) {
    say!(
        "\n  degradation over the record: ε = {:.4} J dissipated; strength −{:.4e} %/J, stiffness −{:.4e} %/J at the start; \
         left at the end: strength {:.1} %, stiffness {:.1} %; pinching ζ_s = {:.3}, reached ζ₁ = {:.3}",
        g.energy_j,
        100.0 * g.strength_loss_per_j,
        100.0 * g.stiffness_loss_per_j,
        100.0 * g.strength_left,
        100.0 * g.stiffness_left,
        g.zeta_s,
        g.pinch_reached
    );
}

/// One line on the record's cycle table (the table itself: `hysfit cycles`).
fn print_cycles_summary(cycles: &[Cycle], file: &Path) {
    let (Some(first), Some(last)) = (cycles.first(), cycles.last()) else {
        say!("\n  cycle table: no full cycle in the record");
        return;
    };
    let (wmin, wmax) = cycles.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), c| (a.min(c.energy_j), b.max(c.energy_j)));
    say!(
        "\n  cycle table: {} full cycles, amplitude {:.3} mm (first) to {:.3} mm (last), W {:.4}–{:.4} J per cycle \
         (`hysfit cycles {}` for the table)",
        cycles.len(),
        first.amplitude() * 1e3,
        last.amplitude() * 1e3,
        wmin,
        wmax,
        file.display()
    );
}

/// The measured loop against the identified one, and the panels of the
/// record's `cycles` when it has two or more, written to `p`.
fn plot_record(p: &Path, file: &Path, record: &Record, chosen: &Identified, cycles: &[Cycle]) -> Result<()> {
    let fmt = Format::from_path(p)?;
    let mm = |v: &[f64]| v.iter().map(|d| d * 1e3).collect::<Vec<f64>>();
    let kn = |v: &[f64]| v.iter().map(|f| f / 1e3).collect::<Vec<f64>>();
    let panel = Panel {
        log_y: false,
        bars: None,
        title: format!("{}: measured and identified {} loop", file.display(), chosen.model.long_name()),
        x_label: "deflection δ (mm)".into(),
        y_label: "force F (kN)".into(),
        series: vec![
            Series { label: "measured".into(), x: mm(&record.delta), y: kn(&record.force), dashed: false, markers: false, scatter: true },
            Series {
                label: format!("{} (NRMSE {:.2} %)", chosen.model, chosen.metrics.nrmse_pct),
                x: mm(&record.delta),
                y: kn(&chosen.fitted),
                dashed: true,
                markers: false,
                scatter: false,
            },
        ],
    };
    // with two or more cycles, the cycle table's panels beside the loop
    let bytes = if cycles.len() >= 2 {
        let panels: Vec<Panel> = std::iter::once(panel).chain(super::cycle_panels(cycles)).collect();
        plot::render_grid(&panels, 2, fmt, 1400, 1000, &p.display().to_string())?
    } else {
        plot::render(&[panel], fmt, 800, 600, &p.display().to_string())?
    };
    hysfit::io::write_output(p, &bytes).context("writing the plot")?;
    Ok(())
}

/// Warn about an untrusted or unconverged record fit; its outcome.
fn record_outcome(report: &RecordReport) -> Outcome {
    let chosen = report.chosen();
    if !report.trusted() {
        eprintln!(
            "hysfit: warning: the {} fit is not trusted: only {} of {} starts reached its best value (at least 2 must agree)",
            chosen.model, chosen.starts_agreeing, chosen.starts
        );
        return Outcome::NotConverged;
    }
    // the answer is the chosen law: its fit must have converged; another
    // law's unconverged fit is said, and its BIC is the value it reached
    let mut outcome = Outcome::Converged;
    for f in report.unconverged() {
        if f.model == chosen.model {
            eprintln!("hysfit: warning: the {} fit did not converge ({})", f.model, f.termination);
            outcome = Outcome::NotConverged;
        } else {
            eprintln!(
                "hysfit: note: the {} fit (not chosen) did not converge ({}); its BIC is the value it reached",
                f.model, f.termination
            );
        }
    }
    outcome
}

/// (params, ci95, not_identifiable) of a fit's estimates.
fn estimates_json(params: &[Estimate]) -> (Value, Value, Value) {
    let mut p = serde_json::Map::new();
    let mut ci = serde_json::Map::new();
    for e in params {
        p.insert(e.name.clone(), json!(e.value));
        ci.insert(e.name.clone(), e.ci95.map_or(Value::Null, |(lo, hi)| json!([lo, hi])));
    }
    let blind: Vec<&str> = params.iter().filter(|e| !e.identifiable).map(|e| e.name.as_str()).collect();
    (Value::Object(p), Value::Object(ci), json!(blind))
}

fn fit_json(f: &Identified) -> Value {
    let (params, ci, blind) = estimates_json(&f.params);
    json!({
        "model": f.model.name(),
        "params": params,
        "ci95": ci,
        "not_identifiable": blind,
        "starts": f.starts,
        "starts_agreeing": f.starts_agreeing,
        "rmse_N": f.metrics.rmse_newton,
        "nrmse": f.metrics.nrmse_pct,
        "nrmse_unit": "% of the force range",
        "r2": f.metrics.r2,
        "aic": f.metrics.aic,
        "bic": f.metrics.bic,
        "free_params": f.metrics.free_params,
        "evaluations": f.evaluations,
        "converged": f.converged,
    })
}

fn damage_json(d: &Damage) -> Value {
    let rows: Vec<Value> = d
        .baseline
        .iter()
        .zip(&d.current)
        .map(|(b, c)| {
            json!({
                "amplitude_m": b.amplitude_m,
                "secant_stiffness_N_per_m": [b.secant_stiffness, c.secant_stiffness],
                "secant_stiffness_change": relative_change(b.secant_stiffness, c.secant_stiffness),
                "energy_J": [b.energy_j, c.energy_j],
                "energy_change": relative_change(b.energy_j, c.energy_j),
                "asymmetry": [b.asymmetry, c.asymmetry],
                "asymmetry_change": c.asymmetry - b.asymmetry,
            })
        })
        .collect();
    let change = |v: Option<(f64, f64)>| json!(v.map(|(b, c)| json!({"baseline": b, "identified": c, "change": c - b})));
    let mut out = serde_json::Map::new();
    out.insert("amplitudes".into(), json!(rows));
    out.insert(hysfit::hysteresis::Param::Alpha.name().into(), change(d.alpha));
    out.insert(hysfit::hysteresis::Param::Phi.name().into(), change(d.phi));
    for (p, b, c) in &d.degradation {
        out.insert(p.name().into(), change(Some((*b, *c))));
    }
    Value::Object(out)
}

/// "95 % CI [lo, hi] unit", or why there is none.
fn ci_text(e: &Estimate) -> String {
    if e.identifiable {
        format!("95 % CI {}", show_interval(&e.name, e.ci95))
    } else {
        "not identifiable (the data do not fix its magnitude)".to_string()
    }
}

fn print_params(params: &[Estimate]) {
    for e in params {
        say!("    {:<30} {}", show_param(&e.name, e.value), ci_text(e));
    }
}

fn print_fits(record: &Record, report: &RecordReport, file: &Path) {
    let ((dlo, dhi), (flo, fhi)) = (record.delta_range(), record.force_range());
    say!(
        "{}: {} samples, δ from {:.3} to {:.3} mm, F from {:.3} to {:.3} kN{}",
        file.display(),
        record.len(),
        dlo * 1e3,
        dhi * 1e3,
        flo / 1e3,
        fhi / 1e3,
        if record.time.is_some() { "" } else { " (no time: no viscous part)" }
    );
    say!(
        "\n  {:<9} {:>3} {:>12} {:>9} {:>10} {:>12} {:>12} {:>8}",
        "law", "p", "RMSE (N)", "NRMSE %", "R²", "AIC", "BIC", "agree"
    );
    let (fits, best) = (&report.fits, report.best);
    for (i, f) in fits.iter().enumerate() {
        let m = &f.metrics;
        say!(
            "{} {:<9} {:>3} {:>12.4} {:>9.4} {:>10.6} {:>12.1} {:>12.1} {:>8}",
            if i == best { "*" } else { " " },
            f.model.name(),
            m.free_params,
            m.rmse_newton,
            m.nrmse_pct,
            m.r2,
            m.aic,
            m.bic,
            format!("{}/{}", f.starts_agreeing, f.starts)
        );
    }
    if fits.len() > 1 {
        say!("  (* best by BIC)");
    }
    say!("  (agree: starts of the multi-start search that reached the best value / starts run)");
    let f = &fits[best];
    say!("\n  {} parameters (SI):", f.model.long_name());
    print_params(&f.params);
}

fn print_damage(d: &Damage) {
    say!("\n  damage indicators (baseline → identified):");
    say!("  {:>8} {:>24} {:>26} {:>18}", "X (mm)", "K_sec (kN/m)", "W per cycle (J)", "F(X)/|F(−X)|");
    for (b, c) in d.baseline.iter().zip(&d.current) {
        say!(
            "  {:>8.3} {:>9.2} → {:>8.2} {:>+6.1}% {:>8.4} → {:>8.4} {:>+6.1}% {:>7.3} → {:>7.3}",
            b.amplitude_m * 1e3,
            b.secant_stiffness / 1e3,
            c.secant_stiffness / 1e3,
            100.0 * relative_change(b.secant_stiffness, c.secant_stiffness),
            b.energy_j,
            c.energy_j,
            100.0 * relative_change(b.energy_j, c.energy_j),
            b.asymmetry,
            c.asymmetry
        );
    }
    if let Some((b, c)) = d.alpha {
        say!("  alpha {b:.4} → {c:.4} ({:+.1} %)", 100.0 * relative_change(b, c));
    }
    if let Some((b, c)) = d.phi {
        say!("  phi   {b:.4e} → {c:.4e} m^-n");
    }
    for (p, b, c) in &d.degradation {
        say!("  {} {} → {}", p.name(), p.show(*b), p.show(*c));
    }
}

/// `--response`: vehicle in the loop.
fn run_response(a: &Args) -> Result<Outcome> {
    if a.file.is_some() {
        return Err(UsageError("give either a record FILE.csv or --response FILE.csv, not both".into()).into());
    }
    if a.locate == a.element.is_some() {
        return Err(UsageError("with --response, give exactly one of --locate or --element N".into()).into());
    }
    if let Some(n) = a.element {
        if !(1..=8).contains(&n) {
            return Err(UsageError(format!("--element {n}: must be 1..8")).into());
        }
    }
    let cfg = Config::load(a.config.as_deref())?;
    let healthy: ModelKind = a.healthy.parse().map_err(|e: hysfit::Error| UsageError(format!("--healthy: {e}")))?;
    let path = a.response.as_ref().expect("checked");
    if a.balance {
        return balance::run(a, path, &cfg, healthy);
    }
    let response = read_response(a, path, &cfg)?;
    let speed = cfg.speed();
    let profile = ride_profile(a, &cfg, speed, &response)?;
    let candidate_laws = if a.element.is_some() { models(a)? } else { vec![] };
    let mut laws = vec![healthy];
    laws.extend(candidate_laws.iter().copied());
    let groups = super::group_elements(a.calibrated.as_deref(), &cfg, &laws)?;
    let setup = RideSetup::healthy(cfg.vehicle, &groups, healthy, &profile, speed, cfg.sim_options()?)?;
    let opts = response_fit_options(solver(a, Solver::Lm)?);
    let (target, msg) = match a.element {
        None => (
            Target::Locate { refine: 2 },
            format!("locating: 8 elements screened, 2 fitted, rides of {:.0} s", response.duration_s()),
        ),
        Some(n) => (
            Target::Element { index: n - 1, laws: candidate_laws, free: a.free.clone() },
            format!("fitting element {n} for {} law(s), rides of {:.0} s", laws.len() - 1, response.duration_s()),
        ),
    };
    let t0 = std::time::Instant::now();
    let bar = spinner(a, msg.clone());
    let done = std::sync::atomic::AtomicUsize::new(0);
    let on_fit = |f: &ElementFit| {
        let n = done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1;
        bar.set_message(format!("{msg}; {n} fitted (last: element {}, {})", f.element, f.identified.kind()));
    };
    let report = identify_from_ride(&setup, &groups, &response, &target, &opts, &on_fit);
    bar.finish_and_clear();
    let report = report?;
    let seconds = t0.elapsed().as_secs_f64();
    let chosen = report.chosen();
    if let Some(p) = &a.out {
        let what = format!(
            "element {}, law {}, misfit {:.4e} (healthy {:.4e})",
            chosen.element,
            chosen.identified.kind(),
            chosen.misfit,
            chosen.healthy_misfit
        );
        write_identified(p, &format!("the response {}", path.display()), &what, &chosen.identified)?;
    }
    if let Some(p) = &a.plot {
        plot_response(p, &setup, &response, chosen)?;
    }
    if a.json {
        print_response_json(path, &response, healthy, &report, seconds)?;
    } else {
        print_response(path, &response, healthy, &setup, &report, seconds);
    }
    Ok(response_outcome(a, &report))
}

/// The measured response (`--response`, the `--channels` asked), with a
/// warning when its time base is not the config's rides'.
fn read_response(a: &Args, path: &Path, cfg: &Config) -> Result<Response> {
    let text = hysfit::io::read_text(path)?;
    let response = hysfit::io::response_csv::parse_response_csv(&text, &path.display().to_string(), a.channels.as_deref())?;
    let check = TimeBase::of(&response, cfg.output.rate_hz, cfg.ride.duration_s);
    if check.rate_differs {
        eprintln!(
            "hysfit: warning: {}: sampled at {} Hz, but the config's rides record at [output] rate_hz = {} Hz: is it a ride of this config?",
            path.display(),
            response.rate_hz,
            cfg.output.rate_hz
        );
    }
    if check.longer {
        eprintln!(
            "hysfit: warning: {}: {} s long, longer than the config's ride ([ride] duration_s = {} s): is it a ride of this config?",
            path.display(),
            response.duration_s(),
            cfg.ride.duration_s
        );
    }
    Ok(response)
}

/// The track of the ride: `--track` (which must cover the ride), or the
/// same track as `hysfit simulate --duration T` generated (T = the
/// response's last time; the ride goes half a sample beyond it, well inside
/// the track's 1 m margin).
fn ride_profile(a: &Args, cfg: &Config, speed: SpeedProfile, response: &Response) -> Result<Profile> {
    let Some(tp) = &a.track else { return Ok(cfg.track.generate(cfg.vehicle.wheelbase(), &speed, response.duration_s())?) };
    let text = hysfit::io::read_text(tp)?;
    let profile = hysfit::io::track_csv::parse_profile_csv(&text, &tp.display().to_string())?;
    check_track_covers(&profile, speed, cfg.vehicle.wheelbase(), response)
        .map_err(|e| hysfit::Error::Input(format!("{}: {e}", tp.display())))?;
    Ok(profile)
}

/// The measured, healthy and identified first channel against time,
/// written to `p`.
fn plot_response(p: &Path, setup: &RideSetup, response: &Response, chosen: &ElementFit) -> Result<()> {
    let fmt = Format::from_path(p)?;
    let sim = setup.channels(response, Some((chosen.element - 1, &chosen.identified)))?;
    let healthy_sim = setup.channels(response, None)?;
    let c = &response.channels[0];
    let t: Vec<f64> = (0..response.samples).map(|i| i as f64 / response.rate_hz).collect();
    let line = |label: &str, y: &[f64], dashed: bool| Series {
        label: label.into(),
        x: t.clone(),
        y: y.to_vec(),
        dashed,
        markers: false,
        scatter: false,
    };
    let panel = Panel {
        log_y: false,
        bars: None,
        title: format!("{}: measured, healthy and identified (element {})", c.name, chosen.element),
        x_label: "time (s)".into(),
        y_label: c.name.clone(),
        series: vec![line("measured", &c.values, false), line("healthy", &healthy_sim[0], true), line("identified", &sim[0], true)],
    };
    let bytes = plot::render(&[panel], fmt, 1000, 500, &p.display().to_string())?;
    hysfit::io::write_output(p, &bytes).context("writing the plot")?;
    Ok(())
}

/// The `--json` document of a response identification.
fn print_response_json(path: &Path, response: &Response, healthy: ModelKind, report: &ResponseReport, seconds: f64) -> Result<()> {
    let one = |f: &ElementFit| {
        let (params, ci, blind) = estimates_json(&f.params);
        json!({
            "element": f.element,
            "model": f.identified.kind().name(),
            "params": params,
            "ci95": ci,
            "not_identifiable": blind,
            "misfit": f.misfit,
            "healthy_misfit": f.healthy_misfit,
            "explained": f.explained(),
            "bic": f.bic(response),
            "evaluations": f.evaluations,
            "converged": f.converged,
            "starts": f.starts,
            "starts_agreeing": f.starts_agreeing,
        })
    };
    let chosen = report.chosen();
    let mut doc = json!({
        "response": path.display().to_string(),
        "channels": response.channels.iter().map(|c| c.name.clone()).collect::<Vec<_>>(),
        "samples": response.samples,
        "healthy": healthy.name(),
        "element": chosen.element,
        "best_model": chosen.identified.kind().name(),
        "models": report.fits.iter().map(one).collect::<Vec<_>>(),
        "seconds": seconds,
    });
    if let Some(s) = &report.screening {
        doc["screening"] = s.iter().map(|s| json!({"element": s.element, "predicted_explained": s.predicted})).collect();
    }
    println!("{}", serde_json::to_string_pretty(&doc)?);
    Ok(())
}

/// The first line of a response identification's tables.
fn response_heading(path: &Path, response: &Response, healthy: ModelKind) -> String {
    format!(
        "{}: {} channels × {} samples at {} Hz; healthy vehicle: {} elements",
        path.display(),
        response.channels.len(),
        response.samples,
        response.rate_hz,
        healthy
    )
}

/// The tables of a response identification.
fn print_response(path: &Path, response: &Response, healthy: ModelKind, setup: &RideSetup, report: &ResponseReport, seconds: f64) {
    say!("{}", response_heading(path, response, healthy));
    if let Some(s) = &report.screening {
        say!("\n  screening (share of the healthy misfit a change of k, alpha, … would explain):");
        for r in s {
            say!("    element {}  {:>6.1} %", r.element, 100.0 * r.predicted);
        }
    }
    say!("\n  {:<8} {:<9} {:>12} {:>12} {:>10} {:>6}", "element", "law", "misfit", "healthy", "explained", "agree");
    for (i, f) in report.fits.iter().enumerate() {
        say!(
            "{} {:<8} {:<9} {:>12.4e} {:>12.4e} {:>9.2}% {:>6}",
            if i == report.best { "*" } else { " " },
            f.element,
            f.identified.kind().name(),
            f.misfit,
            f.healthy_misfit,
            100.0 * f.explained(),
            format!("{}/{}", f.starts_agreeing, f.starts)
        );
    }
    let chosen = report.chosen();
    say!("\n  element {} ({}), identified parameters:", chosen.element, chosen.identified.kind());
    print_against_healthy(&chosen.params, chosen.identified.kind(), &setup.vehicle.elements[chosen.element - 1]);
    say!("  ({seconds:.1} s)");
}

/// Each estimate with its interval and, when the law is the healthy
/// element's, the healthy value.
fn print_against_healthy(params: &[Estimate], law: ModelKind, base: &Element) {
    for e in params {
        let healthy = hysfit::hysteresis::Param::from_name(&e.name).filter(|p| base.kind().has(*p));
        let was = if law == base.kind() {
            healthy.map(|p| format!(" (healthy {})", show_value(&e.name, base.get(p)))).unwrap_or_default()
        } else {
            String::new()
        };
        say!("    {:<30} {}{was}", show_param(&e.name, e.value), ci_text(e));
    }
}

/// Warn about a weak, untrusted or unconverged response fit; its outcome.
fn response_outcome(a: &Args, report: &ResponseReport) -> Outcome {
    let chosen = report.chosen();
    if report.weakly_explained() {
        eprintln!(
            "hysfit: warning: element {} ({}) explains only {:.1} % of the healthy misfit (less than {:.0} %): the healthy law (--healthy {}), the track or the config may not be this ride's (with accelerometers and deflections, --balance needs no track)",
            chosen.element,
            chosen.identified.kind(),
            100.0 * chosen.explained(),
            100.0 * MIN_EXPLAINED,
            a.healthy
        );
    }
    if !report.trusted() {
        eprintln!(
            "hysfit: warning: element {} ({}) is not trusted: only {} of {} starts reached its best misfit (at least 2 must agree)",
            chosen.element,
            chosen.identified.kind(),
            chosen.starts_agreeing,
            chosen.starts
        );
        return Outcome::NotConverged;
    }
    if report.converged() {
        return Outcome::Converged;
    }
    for f in report.fits.iter().filter(|f| !f.converged) {
        eprintln!("hysfit: warning: the fit of element {} ({}) did not converge", f.element, f.identified.kind());
    }
    Outcome::NotConverged
}
