//! `hysfit calibrate`: the paper's energy calibration (§2.2, Fig. 5).

use super::say;
use super::units::show_param;
use super::{Outcome, UsageError};
use anyhow::{Context, Result};
use hysfit::calibrate::{calibrate_many, CalibrationResult, Objective};
use hysfit::fit::Solver;
use hysfit::hysteresis::{Element, ElementSpec, ModelKind};
use hysfit::io::config::Config;
use hysfit::io::elements::{set_to_toml, ElementSet};
use hysfit::plot::{self, Format, Panel};
use hysfit::vehicle::Group;
use indicatif::{ProgressBar, ProgressStyle};
use serde::Serialize;
use std::collections::BTreeMap;
use std::path::PathBuf;

/// Arguments of `hysfit calibrate`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Law to calibrate: bilinear, bw, ww, gbw, bwbn, or all (the paper's
    /// four). bwbn is calibrated with its degradation and pinching off,
    /// where it is bw: a degrading element has no steady cycle, so matching
    /// a steady energy per cycle has no meaning for the full law.
    #[arg(long, default_value = "all", value_name = "LAW")]
    model: String,
    /// Suspension group: A (body–bogie), B (bogie–wheel), or all.
    #[arg(long, default_value = "all", value_name = "GROUP")]
    group: String,
    /// Configuration TOML (reference elements, amplitudes, start values,
    /// bounds, solver settings). Default: the embedded configs/paper.toml.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Optimiser: nelder-mead, pso, or pso+nm (swarm, then Nelder–Mead
    /// polish). Default: the config's [solver] method (pso+nm).
    #[arg(long, value_name = "S")]
    solver: Option<String>,
    /// What to match: energy (the paper's: energy per cycle only) or
    /// energy+stiffness (also the linear element's secant stiffness F(X)/X).
    /// Default: the config's [solver] objective (energy).
    #[arg(long, value_name = "O")]
    objective: Option<String>,
    /// Seed of the particle swarm (each law and group adds a fixed offset).
    /// Default: the config's [solver] seed.
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Write the calibrated elements (and the linear references) as TOML,
    /// in the form `hysfit simulate` and `hysfit loop --params` read.
    #[arg(long, value_name = "FILE.toml")]
    out: Option<PathBuf>,
    /// Print one JSON document on stdout instead of tables.
    #[arg(long)]
    json: bool,
    /// Draw loop energy against amplitude for every law and the reference,
    /// one panel per group (the paper's Fig. 5); .svg or .png.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
}

fn parse_list<T>(s: &str, all: &[T]) -> Result<Vec<T>, T::Err>
where
    T: std::str::FromStr + Clone,
{
    if s == "all" {
        Ok(all.to_vec())
    } else {
        s.split(',').map(|x| x.trim().parse()).collect()
    }
}

#[derive(Serialize)]
struct JsonRow<'a> {
    model: &'a str,
    group: &'a str,
    solver: &'a str,
    objective: &'a str,
    params: BTreeMap<String, serde_json::Value>,
    #[serde(rename = "rms_J")]
    rms_j: f64,
    rms_rel: f64,
    amplitudes_m: &'a [f64],
    #[serde(rename = "energy_J")]
    energy_j: &'a [f64],
    #[serde(rename = "energy_ref_J")]
    energy_ref_j: &'a [f64],
    #[serde(rename = "secant_stiffness_N_per_m")]
    secant_stiffness: &'a [f64],
    evaluations: u64,
    seconds: f64,
    converged: bool,
    starts: usize,
    starts_agreeing: usize,
}

impl<'a> JsonRow<'a> {
    /// The row of one calibration.
    fn of(r: &'a CalibrationResult) -> JsonRow<'a> {
        JsonRow {
            model: r.model.name(),
            group: r.group.name(),
            solver: r.solver.name(),
            objective: r.objective.name(),
            params: super::params_json(&r.element),
            rms_j: r.assessment.rms_j,
            rms_rel: r.assessment.rms_rel,
            amplitudes_m: &r.amplitudes,
            energy_j: &r.assessment.energy,
            energy_ref_j: &r.assessment.energy_ref,
            secant_stiffness: &r.assessment.secant_stiffness,
            evaluations: r.evaluations,
            seconds: r.seconds,
            converged: r.converged,
            starts: r.starts,
            starts_agreeing: r.starts_agreeing,
        }
    }
}

pub fn run(a: Args) -> Result<Outcome> {
    let models: Vec<ModelKind> = parse_list(&a.model, &ModelKind::NONLINEAR)?;
    if models.contains(&ModelKind::Linear) {
        return Err(UsageError("--model linear: the linear law is the reference; nothing to calibrate".into()).into());
    }
    let groups: Vec<Group> = match a.group.as_str() {
        "all" => Group::ALL.to_vec(),
        g => vec![g.parse().map_err(|_| UsageError(format!("--group {g}: expected A, B or all")))?],
    };
    let cfg = Config::load(a.config.as_deref())?;
    let mut opts = cfg.fit_options();
    if let Some(s) = &a.solver {
        opts.solver = s.parse::<Solver>().map_err(|e| UsageError(format!("--solver: {e}")))?;
    }
    if let Some(seed) = a.seed {
        opts.seed = seed;
    }
    let objective: Objective = match &a.objective {
        Some(o) => o.parse().map_err(|e| UsageError(format!("--objective: {e}")))?,
        None => cfg.solver.objective,
    };
    let plot_format = a.plot.as_deref().map(Format::from_path).transpose()?;
    super::check_outputs(
        &[("--config", a.config.as_deref())],
        &[("--out", a.out.as_deref()), ("--plot", a.plot.as_deref())],
        a.json,
    )?;
    // one job per law and group, each with its own seed
    let mut jobs = Vec::new();
    for &m in &models {
        for &g in &groups {
            let o = hysfit::fit::FitOptions { seed: Config::calibration_seed(opts.seed, m, g), ..opts.clone() };
            jobs.push((cfg.calibration(m, g, objective)?, o));
        }
    }
    let bar = ProgressBar::new(jobs.len() as u64);
    bar.set_style(ProgressStyle::with_template("{spinner} calibrating [{bar:30}] {pos}/{len} {msg}").unwrap());
    let results = calibrate_many(&jobs, &|r| {
        bar.set_message(format!("{} {}", r.model, r.group));
        bar.inc(1);
    });
    bar.finish_and_clear();
    let results: Vec<CalibrationResult> = results.into_iter().collect::<Result<_, _>>()?;
    if a.json {
        let rows: Vec<JsonRow> = results.iter().map(JsonRow::of).collect();
        println!("{}", serde_json::to_string_pretty(&rows)?);
    } else {
        print_tables(&cfg, &groups, &results, opts.solver, objective)?;
    }
    if let Some(path) = &a.out {
        let header = format!(
            "hysfit {} calibrate: solver {}, objective {}, seed {}, config {}\nSI units: k N/m, b N s/m, x_y m, beta gamma phi c m^-n",
            env!("CARGO_PKG_VERSION"),
            opts.solver,
            objective,
            opts.seed,
            a.config.as_ref().map(|p| p.display().to_string()).unwrap_or("configs/paper.toml (embedded)".into())
        );
        hysfit::io::write_output(path, set_to_toml(&header, &calibrated_set(&cfg, &groups, &results)?).as_bytes())?;
    }
    if let (Some(path), Some(fmt)) = (&a.plot, plot_format) {
        let panels: Vec<Panel> = groups.iter().map(|&g| hysfit::study::energy_panel(g, &results)).collect();
        let bytes = plot::render(&panels, fmt, 560 * panels.len() as u32, 460, &path.display().to_string())?;
        hysfit::io::write_output(path, &bytes).with_context(|| "writing the plot")?;
    }
    Ok(outcome(&results))
}

/// The set `--out` writes: each group's linear reference and its
/// calibrated elements (refused when a value is not finite).
fn calibrated_set(cfg: &Config, groups: &[Group], results: &[CalibrationResult]) -> Result<ElementSet> {
    let mut set = ElementSet::new();
    for &g in groups {
        let lin = Element::Linear(cfg.group(g)?);
        set.entry(g).or_default().insert(ModelKind::Linear, ElementSpec::from_element(&lin));
    }
    for r in results {
        let what = format!("calibration of {} for group {}", r.model, r.group);
        let values = r.element.params();
        hysfit::identify::uncertainty::check_finite(&what, values)?;
        set.entry(r.group).or_default().insert(r.model, ElementSpec::from_element(&r.element));
    }
    Ok(set)
}

/// Warn about untrusted or unconverged calibrations; the outcome.
fn outcome(results: &[CalibrationResult]) -> Outcome {
    let untrusted: Vec<String> = results
        .iter()
        .filter(|r| !hysfit::fit::trusted(r.starts, r.starts_agreeing))
        .map(|r| format!("{}/{} ({} of {} starts)", r.model, r.group, r.starts_agreeing, r.starts))
        .collect();
    if !untrusted.is_empty() {
        eprintln!(
            "hysfit: warning: fewer than 2 starts reached the best value, so it may be a local optimum: {}",
            untrusted.join(", ")
        );
        return Outcome::NotConverged;
    }
    let unconverged: Vec<String> =
        results.iter().filter(|r| !r.converged).map(|r| format!("{}/{} ({})", r.model, r.group, r.termination)).collect();
    if unconverged.is_empty() {
        Outcome::Converged
    } else {
        eprintln!("hysfit: warning: did not converge: {}", unconverged.join(", "));
        Outcome::NotConverged
    }
}

/// Fig. 5: W against X for each law and the reference, one group.
fn print_tables(
    cfg: &Config,
    groups: &[Group],
    results: &[CalibrationResult],
    solver: Solver,
    objective: Objective,
) -> Result<()> {
    let amps = cfg.amplitudes();
    say!("K_sec/k: secant stiffness F(X)/X of the steady loop at the largest amplitude, over the linear k\n");
    for &g in groups {
        let lin = cfg.group(g)?;
        say!(
            "group {g}: linear reference k = {:.1} kN/m, b = {:.1} kN s/m, f_ref = {} Hz; {} amplitudes {}–{} mm; solver {solver}, objective {objective}",
            lin.k / 1e3,
            lin.b / 1e3,
            cfg.reference.f_ref_hz,
            amps.len(),
            amps[0] * 1e3,
            amps[amps.len() - 1] * 1e3
        );
        say!(
            "  {:<9} {:>10} {:>9} {:>9} {:>7} {:>6} {:>8}  parameters",
            "law", "RMS (J)", "RMS (%)", "K_sec/k", "evals", "agree", "time (s)"
        );
        for r in results.iter().filter(|r| r.group == g) {
            let shown: Vec<String> =
                r.model.calibrated().into_iter().map(|p| show_param(p.name(), r.element.get(p))).collect();
            let k_sec = r.assessment.secant_stiffness.last().copied().unwrap_or(f64::NAN);
            say!(
                "  {:<9} {:>10.4} {:>9.3} {:>9.3} {:>7} {:>6} {:>8.2}  {}{}",
                r.model.name(),
                r.assessment.rms_j,
                100.0 * r.assessment.rms_rel,
                k_sec / lin.k,
                r.evaluations,
                format!("{}/{}", r.starts_agreeing, r.starts),
                r.seconds,
                shown.join(", "),
                if r.converged { "" } else { "  (NOT CONVERGED)" }
            );
        }
        say!();
    }
    Ok(())
}
