//! Command-line interface: argument parsing (clap), loading through
//! `hysfit::io`, calling the library, writing through `hysfit::io`. One
//! subcommand per file.
//!
//! Exit codes: 0 success; 1 a computation that ran but did not converge (or
//! failed); 2 bad input (arguments, files, parameters), with one line on
//! stderr naming the problem.

mod calibrate;
mod identify;
mod loop_cmd;
mod reproduce;
mod simulate;
mod synth;
mod units;

use clap::{Parser, Subcommand};
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::io::config::Config;
use std::path::Path;
use std::process::ExitCode;

/// hysfit: hysteresis models of suspension elements, their energy
/// calibration and identification, and a rail-vehicle digital twin.
#[derive(Debug, Parser)]
#[command(name = "hysfit", version, about, long_about = None, propagate_version = true)]
pub struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Calibrate nonlinear laws to dissipate the same energy per cycle as the
    /// linear reference over the configured amplitudes (paper §2.2, Fig. 5).
    Calibrate(calibrate::Args),
    /// Trace the steady hysteresis loop (δ, F) of one element at one amplitude.
    Loop(loop_cmd::Args),
    /// Ride the 7-DOF vehicle over a random ORE B176 track at varying speed:
    /// time series, statistics (paper Tables 1–3), Welch PSDs and dominant
    /// frequencies (Table 4), for one law or all five.
    Simulate(simulate::Args),
    /// Make a synthetic force–displacement record (CSV) of a known element
    /// under a sweep, random or growing-cycles deflection, with Gaussian
    /// force noise, and write the element beside it as the truth TOML.
    Synth(synth::Args),
    /// Identify element laws and damage parameters (with 95 % intervals)
    /// from a measured force–displacement record, or one element of the
    /// vehicle from a measured ride response (--response).
    Identify(identify::Args),
    /// The paper's whole study in one command: calibration, the varying-speed
    /// and the constant-speed rides of all five laws, figures (PNG and SVG),
    /// Tables 1–4 (CSV and Markdown) and a report (Markdown and HTML) that
    /// checks each of the paper's findings.
    Reproduce(reproduce::Args),
}

/// Exit code of an error: 2 for bad input, 1 otherwise.
fn exit_code(err: &anyhow::Error) -> u8 {
    for cause in err.chain() {
        if let Some(e) = cause.downcast_ref::<hysfit::Error>() {
            return if e.is_input_error() { 2 } else { 1 };
        }
        if cause.downcast_ref::<UsageError>().is_some() {
            return 2;
        }
    }
    1
}

/// A command-line mistake found after parsing (exit 2).
#[derive(Debug)]
pub struct UsageError(pub String);

impl std::fmt::Display for UsageError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for UsageError {}

/// The element chosen by `--params`, `--group` and `--model` (shared by
/// `loop` and `synth`).
///
/// * `--params FILE.toml` holding one element (`model = "bw"`, `k = …`):
///   that element; `model`, when given, must be its law.
/// * `--params FILE.toml` holding a calibrated set (`hysfit calibrate
///   --out`): the element `[group.model]`, group default A; `model` needed.
/// * no `--params`: the law `model` calibrated now for `group` with `cfg`
///   (the linear law is the group's reference element); both needed.
pub(crate) fn element_from_flags(
    params: Option<&Path>,
    group: Option<&str>,
    model: Option<ModelKind>,
    cfg: &Config,
) -> anyhow::Result<Element> {
    if let Some(path) = params {
        let text = hysfit::io::read_text(path)?;
        let origin = path.display().to_string();
        let e = match hysfit::io::elements::parse_element(&text, &origin) {
            Ok(e) => e,
            Err(single) => {
                let group = group.unwrap_or("A");
                let set = hysfit::io::elements::parse_set(&text, &origin).map_err(|_| single)?;
                let model = model.ok_or_else(|| {
                    UsageError(format!("{origin}: a calibrated set; give --model (and --group, default A)"))
                })?;
                let spec = set.get(group).and_then(|g| g.get(&model)).ok_or_else(|| {
                    UsageError(format!("{origin}: no element [{group}.{model}] in this calibrated set"))
                })?;
                spec.to_element()?
            }
        };
        if let Some(model) = model {
            if e.kind() != model {
                return Err(UsageError(format!("{origin}: holds model {}, but --model {model}", e.kind())).into());
            }
        }
        return Ok(e);
    }
    let group = group.ok_or_else(|| UsageError("give --params FILE.toml or --group A|B".into()))?;
    let model = model.ok_or_else(|| UsageError(format!("--group {group}: give --model LAW too")))?;
    cfg.group(group).map_err(|e| UsageError(e.to_string()))?;
    if model == ModelKind::Linear {
        return Ok(Element::Linear(cfg.group(group)?));
    }
    let cal = cfg.calibration(model, group, cfg.solver.objective)?;
    let mut o = cfg.fit_options();
    o.seed = Config::calibration_seed(o.seed, model, group);
    Ok(hysfit::calibrate::calibrate(&cal, &o)?.element)
}

/// Outcome of a subcommand that ran: whether every computation converged.
pub enum Outcome {
    /// Everything converged.
    Converged,
    /// Results were produced, but something did not converge (exit 1).
    NotConverged,
}

/// Parse arguments, run, and map the result to an exit code.
pub fn run() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            use clap::error::ErrorKind;
            if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion | ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand) {
                let _ = e.print();
                return if e.kind() == ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand {
                    ExitCode::from(2)
                } else {
                    ExitCode::SUCCESS
                };
            }
            // one line: clap's first line, without its usage block
            let text = e.render().to_string();
            let first = text.lines().next().unwrap_or("invalid arguments").trim_start_matches("error: ");
            eprintln!("hysfit: error: {first} (see hysfit --help)");
            return ExitCode::from(2);
        }
    };
    let result = match cli.command {
        Command::Calibrate(a) => calibrate::run(a),
        Command::Loop(a) => loop_cmd::run(a),
        Command::Simulate(a) => simulate::run(a),
        Command::Identify(a) => identify::run(a),
        Command::Reproduce(a) => reproduce::run(a),
        Command::Synth(a) => synth::run(a),
    };
    match result {
        Ok(Outcome::Converged) => ExitCode::SUCCESS,
        Ok(Outcome::NotConverged) => ExitCode::from(1),
        Err(e) => {
            let msg: Vec<String> = e.chain().map(|c| c.to_string()).collect();
            eprintln!("hysfit: error: {}", msg.join(": ").replace('\n', " "));
            ExitCode::from(exit_code(&e))
        }
    }
}
