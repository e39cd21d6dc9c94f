//! `hysfit synth`: a synthetic force–displacement record of a known element
//! (docs/model.md §7), and the element as the truth TOML beside it.

use super::say;
use super::units::parse_length;
use super::{Outcome, UsageError};
use anyhow::{Context, Result};
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::identify::synth::{synthesize_full, Excitation, SynthOptions, Synthetic};
use hysfit::io::config::Config;
use hysfit::io::elements::element_to_toml;
use hysfit::io::record_csv::record_to_csv;
use std::path::{Path, PathBuf};

/// Arguments of `hysfit synth`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
#[command(
    after_help = "Example:\n  hysfit synth --group A --model bw --excitation cycles --amplitude 10mm --out rec.csv\n\
writes rec.csv (time_s,displacement_m,force_N) and rec.truth.toml (the element, readable by\n\
`hysfit simulate --element N=rec.truth.toml` and `hysfit loop --params rec.truth.toml`)."
)]
pub struct Args {
    #[command(flatten)]
    element: super::ElementArgs,
    /// Deflection history δ(t), starting at δ = 0: cycles (δ = a(t) sin 2πft,
    /// a growing linearly from --amplitude/20 to --amplitude), sweep (linear
    /// chirp of amplitude --amplitude from --f0 to --f1) or random
    /// (band-limited Gaussian, flat up to --f-max, RMS --amplitude).
    #[arg(long, default_value = "cycles", value_name = "KIND")]
    excitation: String,
    /// Length with its unit (8mm, 0.008m, 500um): final
    /// amplitude a1 of cycles, amplitude X of sweep, RMS of random.
    #[arg(long, value_parser = parse_length, default_value = "10mm", allow_hyphen_values = true, value_name = "LENGTH")]
    amplitude: f64,
    /// Start frequency of sweep (Hz).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true, value_name = "HZ")]
    f0: f64,
    /// End frequency of sweep (Hz), below rate/2.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true, value_name = "HZ")]
    f1: f64,
    /// Frequency of cycles (Hz), below rate/2.
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true, value_name = "HZ")]
    freq: f64,
    /// Highest frequency of random (Hz), at least 1/duration and below rate/2.
    #[arg(long, default_value_t = 5.0, allow_negative_numbers = true, value_name = "HZ")]
    f_max: f64,
    /// Duration (s); samples at 0, 1/rate, … up to the duration.
    #[arg(long, default_value_t = 60.0, allow_negative_numbers = true, value_name = "S")]
    duration: f64,
    /// Sampling rate (Hz).
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true, value_name = "HZ")]
    rate: f64,
    /// Standard deviation of the Gaussian noise added to the force, as a
    /// fraction of the clean force's RMS (0.02 = 2 %; 0 = no noise).
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true, value_name = "FRACTION")]
    noise: f64,
    /// Seed of the force noise and of the random excitation (independent
    /// streams); the same flags give the same bytes.
    #[arg(long, default_value_t = 1, value_name = "N")]
    seed: u64,
    /// The record to write: CSV with columns time_s,displacement_m,force_N
    /// (SI, full precision).
    #[arg(long, value_name = "FILE.csv")]
    out: PathBuf,
    /// The truth TOML to write: the element as `hysfit simulate --element`
    /// reads it, with # comments on how the record was made. Default:
    /// <out stem>.truth.toml beside --out.
    #[arg(long, value_name = "FILE.toml")]
    truth: Option<PathBuf>,
    /// Print the summary as one JSON document on stdout.
    #[arg(long)]
    json: bool,
}

/// The flag behind a library parameter name, for messages.
fn flag_of(param: &str) -> Option<&'static str> {
    Some(match param {
        "duration_s" => "--duration",
        "rate_hz" => "--rate",
        "noise" => "--noise",
        "f0_hz" => "--f0",
        "f1_hz" => "--f1",
        "f_max_hz" => "--f-max",
        "freq_hz" => "--freq",
        "amplitude_m" | "rms_m" | "a0_m" | "a1_m" => "--amplitude",
        _ => return None,
    })
}

/// Prefix a parameter error with the flag that set it.
fn with_flag(e: hysfit::Error) -> anyhow::Error {
    let flag = match &e {
        hysfit::Error::Parameter { name, .. } => flag_of(name),
        _ => None,
    };
    match flag {
        Some(f) => anyhow::Error::new(e).context(f),
        None => e.into(),
    }
}

/// `dir/stem.truth.toml` for `dir/stem.csv`.
fn default_truth(out: &Path) -> Result<PathBuf> {
    if hysfit::io::output::is_stdout(out) {
        return Err(UsageError("--out -: give --truth FILE.toml too (the truth's default name comes from --out)".into()).into());
    }
    let stem = out
        .file_stem()
        .ok_or_else(|| UsageError(format!("--out {}: not a file name", out.display())))?
        .to_string_lossy()
        .into_owned();
    Ok(out.with_file_name(format!("{stem}.truth.toml")))
}

/// The excitation the flags describe.
fn excitation(a: &Args) -> Result<Excitation> {
    Ok(match a.excitation.as_str() {
        "sweep" => Excitation::Sweep { f0_hz: a.f0, f1_hz: a.f1, amplitude_m: a.amplitude },
        "random" => Excitation::Random { f_max_hz: a.f_max, rms_m: a.amplitude, seed: a.seed },
        "cycles" => Excitation::Cycles { a0_m: a.amplitude / 20.0, a1_m: a.amplitude, freq_hz: a.freq },
        other => {
            return Err(UsageError(format!(
                "--excitation {other}: unknown excitation: expected cycles, sweep or random"
            ))
            .into())
        }
    })
}

pub fn run(a: Args) -> Result<Outcome> {
    // a bad --model is refused before any work
    a.element.model()?;
    let x = excitation(&a)?;
    let o = SynthOptions { duration_s: a.duration, rate_hz: a.rate, noise: a.noise, seed: a.seed };
    o.validate().map_err(with_flag)?;
    x.validate(&o).map_err(with_flag)?;
    let truth = match &a.truth {
        Some(p) => p.clone(),
        None => default_truth(&a.out)?,
    };
    super::check_outputs(
        &a.element.inputs(),
        &[("--out", Some(a.out.as_path())), ("--truth", Some(truth.as_path()))],
        a.json,
    )?;
    let cfg = Config::load(a.element.config.as_deref())?;
    let e = a.element.element(&cfg)?;
    let s = synthesize_full(&e, &x, &o).map_err(with_flag)?;
    let r = &s.record;
    let toml = truth_text(&a, &truth, &e, &x, &o, &s);
    hysfit::io::write_output(&a.out, record_to_csv(r).as_bytes()).context("writing the record")?;
    hysfit::io::write_output(&truth, toml.as_bytes()).context("writing the truth file")?;
    if a.json {
        print_json(&a, &truth, &e, &x, &o, &s)?;
    } else {
        let ((dlo, dhi), (flo, fhi)) = (r.delta_range(), r.force_range());
        say!(
            "{} samples of {} under {} excitation: δ from {:.3} to {:.3} mm, F from {:.3} to {:.3} kN, noise σ = {:.3} N; wrote {} and {}",
            r.len(),
            e.kind().long_name(),
            x.name(),
            dlo * 1e3,
            dhi * 1e3,
            flo / 1e3,
            fhi / 1e3,
            s.noise_std,
            a.out.display(),
            truth.display()
        );
    }
    Ok(Outcome::Converged)
}

/// Where the element came from, for the truth file: the flags that chose it.
fn source(a: &Args, e: &Element) -> String {
    match (&a.element.params, &a.element.group) {
        (Some(p), None) => format!("--params {}", p.display()),
        (Some(p), Some(g)) => format!("--params {} --group {g}", p.display()),
        (None, g) => format!(
            "--group {} --model {} ({} {})",
            g.as_deref().unwrap_or("?"),
            e.kind(),
            if e.kind() == ModelKind::Linear { "the group's reference element in" } else { "calibrated with" },
            a.element.config
                .as_ref()
                .map(|c| c.display().to_string())
                .unwrap_or_else(|| "the embedded configs/paper.toml".into())
        ),
    }
}

/// The truth TOML: the element, after # comments on how the record was made.
fn truth_text(a: &Args, truth: &Path, e: &Element, x: &Excitation, o: &SynthOptions, s: &Synthetic) -> String {
    let mut toml = String::new();
    let name = |p: &Path| p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let (out_name, truth_name) = (name(&a.out), name(truth));
    for line in [
        format!(
            "The element (truth) behind the synthetic record {out_name}, made by hysfit {} synth.",
            env!("CARGO_PKG_VERSION")
        ),
        format!("element: {}", source(a, e)),
        format!("excitation: {x}"),
        format!(
            "duration {} s, rate {} Hz, {} samples (time_s, displacement_m, force_N)",
            o.duration_s,
            o.rate_hz,
            s.record.len()
        ),
        format!(
            "noise: Gaussian on the force, std {} of the clean force RMS (sigma = {} N), seed {}",
            o.noise, s.noise_std, o.seed
        ),
        format!(
            "read it with: hysfit simulate --element N={truth_name}, or hysfit loop --model {} --params {truth_name}",
            e.kind()
        ),
    ] {
        toml.push_str("# ");
        toml.push_str(&line);
        toml.push('\n');
    }
    toml.push_str(&element_to_toml(e));
    toml
}

/// The `--json` summary.
fn print_json(a: &Args, truth: &Path, e: &Element, x: &Excitation, o: &SynthOptions, s: &Synthetic) -> Result<()> {
    let r = &s.record;
    let ((dlo, dhi), (flo, fhi)) = (r.delta_range(), r.force_range());
    let doc = serde_json::json!({
        "model": e.kind().name(),
        "params": super::params_json(e),
        "excitation": match *x {
            Excitation::Sweep { f0_hz, f1_hz, amplitude_m } =>
                serde_json::json!({"kind": "sweep", "f0_hz": f0_hz, "f1_hz": f1_hz, "amplitude_m": amplitude_m}),
            Excitation::Random { f_max_hz, rms_m, seed } =>
                serde_json::json!({"kind": "random", "f_max_hz": f_max_hz, "rms_m": rms_m, "seed": seed}),
            Excitation::Cycles { a0_m, a1_m, freq_hz } =>
                serde_json::json!({"kind": "cycles", "a0_m": a0_m, "a1_m": a1_m, "freq_hz": freq_hz}),
        },
        "duration_s": o.duration_s,
        "rate_hz": o.rate_hz,
        "samples": r.len(),
        "noise": o.noise,
        "noise_std_N": s.noise_std,
        "seed": o.seed,
        "delta_min_m": dlo,
        "delta_max_m": dhi,
        "force_min_N": flo,
        "force_max_N": fhi,
        "out": a.out.display().to_string(),
        "truth": truth.display().to_string(),
    });
    println!("{}", serde_json::to_string_pretty(&doc)?);
    Ok(())
}
