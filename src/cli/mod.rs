//! Command-line interface: argument parsing (clap), loading through
//! `hysfit::io`, calling the library, writing through `hysfit::io`. One
//! subcommand per file.
//!
//! Exit codes: 0 success; 1 a computation that ran but did not converge (or
//! failed); 2 bad input (arguments, files, parameters), with one line on
//! stderr naming the problem.

mod calibrate;
mod comfort;
mod cycles;
mod identify;
mod loop_cmd;
mod merge;
mod oscillate;
mod reproduce;
mod simulate;
mod synth;
mod units;

use clap::{Parser, Subcommand};
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::io::config::Config;
use std::collections::BTreeMap;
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
    /// The cycle table of a force–displacement record: reversals, per-cycle
    /// amplitude, peak forces, secant stiffness, energy dissipated, and the
    /// backbone; what a test engineer reads before any fit.
    Cycles(cycles::Args),
    /// Ride-comfort indices of vertical acceleration records: Sperling's
    /// W_z, ISO 2631-1 a_w, VDV and crest factor (W_k), EN 12299 continuous
    /// comfort over 5 s windows, a_ZP95 and N_MV,z (W_b); one set per column.
    Comfort(comfort::Args),
    /// Combine the partial results of an ensemble's shards (simulate
    /// --realisations N --shard I/K --out DIR) into one ensemble.json,
    /// reduced in realisation order: the same bytes as the single run.
    Merge(merge::Args),
    /// The response of a mass on one element law to a force history: from
    /// rest (the input a cubic spline between samples), or the periodic
    /// steady state of one period of a band-limited input (--periodic).
    Oscillate(oscillate::Args),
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

/// The flags that choose one element, shared by `loop` and `synth`
/// (flattened into their arguments).
#[derive(Debug, clap::Args)]
pub(crate) struct ElementArgs {
    /// Law: linear, bilinear, bw, ww, gbw or bwbn. Needed with --group or a
    /// calibrated set; a single-element --params file states its law, and a
    /// --model given with it must agree.
    #[arg(long, value_name = "LAW")]
    pub model: Option<String>,
    /// Element parameters: a single-element TOML (`model = "bw"`, `k = …`,
    /// SI units), or a calibrated set written by `hysfit calibrate --out`
    /// (then --model and --group, default A, pick the element).
    #[arg(long, value_name = "FILE.toml")]
    pub params: Option<std::path::PathBuf>,
    /// Use the law --model calibrated now for this group (A body–bogie, B
    /// bogie–wheel) with the config's settings; with a calibrated set in
    /// --params, picks its group.
    #[arg(long, value_name = "GROUP")]
    pub group: Option<String>,
    /// Configuration for --group (default: the embedded configs/paper.toml);
    /// it also gives the loading frequency f_ref of `loop`.
    #[arg(long, value_name = "FILE")]
    pub config: Option<std::path::PathBuf>,
}

impl ElementArgs {
    /// The law --model names, if given.
    pub fn model(&self) -> anyhow::Result<Option<ModelKind>> {
        Ok(self
            .model
            .as_deref()
            .map(|m| m.parse().map_err(|e: hysfit::Error| UsageError(format!("--model: {e}"))))
            .transpose()?)
    }

    /// The inputs these flags name, for [`check_outputs`].
    pub fn inputs(&self) -> [(&'static str, Option<&Path>); 2] {
        [("--params", self.params.as_deref()), ("--config", self.config.as_deref())]
    }

    /// The element they choose ([`element_from_flags`]).
    pub fn element(&self, cfg: &Config) -> anyhow::Result<Element> {
        element_from_flags(self.params.as_deref(), self.group.as_deref(), self.model()?, cfg)
    }
}

/// How a force–displacement record's columns are read (`identify`, `cycles`).
#[derive(Debug, Clone, clap::Args)]
pub struct RecordColumns {
    /// Columns displacement,force[,time]: header names or 1-based positions
    /// (e.g. `1,2` for a file without a header).
    #[arg(long, value_delimiter = ',', value_name = "D,F[,T]")]
    pub columns: Option<Vec<String>>,
    /// Units of the columns displacement,force[,time]: m, mm, um, in; N, kN,
    /// lbf, kip; s, ms. Default: SI, or the unit suffix of the header name.
    #[arg(long, value_name = "D,F[,T]")]
    pub units: Option<String>,
}

impl RecordColumns {
    /// Read and validate the record `file` (SI inside).
    pub fn read(&self, file: &Path) -> anyhow::Result<hysfit::identify::Record> {
        let units = match &self.units {
            Some(u) => hysfit::io::record_csv::RecordUnits::parse(u)?,
            None => hysfit::io::record_csv::RecordUnits::default(),
        };
        let text = hysfit::io::read_text(file)?;
        Ok(hysfit::io::record_csv::parse_record_csv(&text, &file.display().to_string(), self.columns.as_deref(), &units)?)
    }
}

/// An oscillator record (`oscillate --input`, `identify --oscillator`):
/// a MAT-file (by its `.mat` extension) with `vars`, else a CSV with
/// `columns`; at `rate` Hz when there is no time.
pub(crate) fn read_oscillator_record(
    path: &Path,
    columns: Option<&[String]>,
    vars: Option<&[String]>,
    rate: Option<f64>,
    with_displacement: bool,
) -> anyhow::Result<hysfit::oscillator::Record> {
    if let Some(r) = rate {
        if !(r.is_finite() && r > 0.0) {
            return Err(UsageError(format!("--rate {r}: must be a finite frequency > 0 Hz")).into());
        }
    }
    let origin = path.display().to_string();
    if hysfit::io::mat::is_mat(path) {
        if columns.is_some() {
            return Err(UsageError(format!("--columns: {origin} is a MAT-file; name its variables with --vars")).into());
        }
        let bytes = std::fs::read(path).map_err(|err| hysfit::Error::Io { path: origin.clone(), err })?;
        return Ok(hysfit::io::mat::parse_oscillator_mat(&bytes, &origin, vars, rate, with_displacement)?);
    }
    if vars.is_some() {
        return Err(UsageError(format!("--vars: {origin} is not a MAT-file (.mat); name CSV columns with --columns")).into());
    }
    let text = hysfit::io::read_text(path)?;
    Ok(hysfit::io::oscillator_csv::parse_oscillator_csv(&text, &origin, columns, rate, with_displacement)?)
}

/// The table and the backbone as JSON (SI, unit in each key).
pub(crate) fn cycles_json(cycles: &[hysfit::identify::cycles::Cycle]) -> serde_json::Value {
    let rows: Vec<serde_json::Value> = cycles
        .iter()
        .enumerate()
        .map(|(j, c)| {
            serde_json::json!({
                "cycle": j + 1,
                "samples": [c.samples.0 + 1, c.samples.1 + 1],
                "amplitude_m": c.amplitude(),
                "delta_max_m": c.delta_max,
                "delta_min_m": c.delta_min,
                "force_max_N": c.force_max,
                "force_min_N": c.force_min,
                "force_at_delta_max_N": c.force_at_delta_max,
                "force_at_delta_min_N": c.force_at_delta_min,
                "secant_stiffness_N_per_m": c.secant_stiffness(),
                "energy_J": c.energy_j,
            })
        })
        .collect();
    let bb: Vec<serde_json::Value> = hysfit::identify::cycles::backbone(cycles).iter().map(|(d, f)| serde_json::json!({"delta_m": d, "force_N": f})).collect();
    serde_json::json!({ "cycles": rows, "backbone": bb })
}

/// Panels of a cycle table against the cycle number: the peak forces
/// F_max and −F_min (kN), the peak-to-peak secant stiffness (kN/m) and the
/// energy dissipated W (J); a degrading specimen shows its lost strength
/// and stiffness here (`identify --plot`, `cycles --plot`).
pub(crate) fn cycle_panels(cycles: &[hysfit::identify::cycles::Cycle]) -> Vec<hysfit::plot::Panel> {
    use hysfit::plot::{Panel, Series};
    let n: Vec<f64> = (1..=cycles.len()).map(|j| j as f64).collect();
    let line = |label: &str, y: Vec<f64>, dashed: bool| Series {
        label: label.into(),
        x: n.clone(),
        y,
        dashed,
        markers: true,
        scatter: false,
    };
    let panel = |title: &str, y_label: &str, series: Vec<Series>| Panel {
        log_y: false,
        bars: None,
        title: title.into(),
        x_label: "cycle".into(),
        y_label: y_label.into(),
        series,
    };
    vec![
        panel(
            "peak forces per cycle",
            "force (kN)",
            vec![
                line("F_max", cycles.iter().map(|c| c.force_max / 1e3).collect(), false),
                line("−F_min", cycles.iter().map(|c| -c.force_min / 1e3).collect(), true),
            ],
        ),
        panel(
            "peak-to-peak secant stiffness per cycle",
            "K_sec (kN/m)",
            vec![line("", cycles.iter().map(|c| c.secant_stiffness() / 1e3).collect(), false)],
        ),
        panel("energy dissipated per cycle", "W (J)", vec![line("", cycles.iter().map(|c| c.energy_j).collect(), false)]),
    ]
}

/// A `--group` value: `A` or `B` (a usage error otherwise).
fn parse_group(g: &str) -> anyhow::Result<hysfit::vehicle::Group> {
    Ok(g.parse().map_err(|e: hysfit::Error| UsageError(e.to_string()))?)
}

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
                let group = group.map_or(Ok(hysfit::vehicle::Group::A), parse_group)?;
                let set = hysfit::io::elements::parse_set(&text, &origin).map_err(|_| single)?;
                let model = model.ok_or_else(|| {
                    UsageError(format!("{origin}: a calibrated set; give --model (and --group, default A)"))
                })?;
                let spec = set.get(&group).and_then(|g| g.get(&model)).ok_or_else(|| {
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
    let group = parse_group(group.ok_or_else(|| UsageError("give --params FILE.toml or --group A|B".into()))?)?;
    let model = model.ok_or_else(|| UsageError(format!("--group {group}: give --model LAW too")))?;
    if model == ModelKind::Linear {
        return Ok(Element::Linear(cfg.group(group)?));
    }
    let cal = cfg.calibration(model, group, cfg.solver.objective)?;
    let mut o = cfg.fit_options();
    o.seed = Config::calibration_seed(o.seed, model, group);
    Ok(hysfit::calibrate::calibrate(&cal, &o)?.element)
}

/// Whether the report goes to stderr (an output file is standard output).
static REPORT_TO_STDERR: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Whether [`say!`] prints to stderr.
pub(crate) fn report_to_stderr() -> bool {
    REPORT_TO_STDERR.load(std::sync::atomic::Ordering::Relaxed)
}

/// `println!` for a subcommand's report: to stdout, or to stderr when an
/// output file is `-` (so that the file's bytes on stdout stay clean).
macro_rules! say {
    ($($t:tt)*) => {
        if crate::cli::report_to_stderr() { eprintln!($($t)*) } else { println!($($t)*) }
    };
}
pub(crate) use say;

/// The partial result a shard of an ensemble writes in its `--out` folder
/// (`simulate --shard I/K`), which `merge` reads.
pub(crate) const PARTIAL_FILE: &str = "ensemble_partial.json";
/// The summary of a whole ensemble (`simulate --realisations N`, `merge`).
pub(crate) const ENSEMBLE_FILE: &str = "ensemble.json";

/// Check a run's outputs before any work starts: none is one of its
/// inputs or another output (the same file however named, see
/// [`hysfit::io::refuse_clobber`]), at most one is `-`, and a `-` output is
/// not combined with `--json` (both would write standard output). With a
/// `-` output the report moves to stderr. Each entry is (flag, path).
pub(crate) fn check_outputs(
    inputs: &[(&str, Option<&Path>)],
    outputs: &[(&str, Option<&Path>)],
    json: bool,
) -> anyhow::Result<()> {
    let ins: Vec<(&str, &Path)> = inputs.iter().filter_map(|&(f, p)| p.map(|p| (f, p))).collect();
    let outs: Vec<(&str, &Path)> = outputs.iter().filter_map(|&(f, p)| p.map(|p| (f, p))).collect();
    hysfit::io::refuse_clobber(&ins, &outs)?;
    for (flag, p) in &outs {
        hysfit::io::check_writable(p)?;
        if hysfit::io::output::is_stdout(p) {
            if json {
                return Err(UsageError(format!("{flag} - and --json both write standard output; give {flag} a file")).into());
            }
            REPORT_TO_STDERR.store(true, std::sync::atomic::Ordering::Relaxed);
        }
    }
    Ok(())
}

/// Check an output folder before any work starts: it is not a file, and
/// no input is a file the run would write in it (`written` of its path
/// relative to the folder), however the input is named.
pub(crate) fn check_output_dir(
    inputs: &[(&str, Option<&Path>)],
    flag: &str,
    dir: &Path,
    written: &dyn Fn(&Path) -> bool,
) -> anyhow::Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(UsageError(format!("{flag} {}: is a file, expected a folder", dir.display())).into());
    }
    let Ok(root) = std::fs::canonicalize(dir) else { return Ok(()) };
    for (f, p) in inputs.iter().filter_map(|&(f, p)| p.map(|p| (f, p))) {
        let Ok(c) = std::fs::canonicalize(p) else { continue };
        if c.strip_prefix(&root).is_ok_and(written) {
            return Err(UsageError(format!(
                "{f} {}: lies in the output folder {flag} {} under a name the run writes; it would be overwritten, choose another folder",
                p.display(),
                dir.display()
            ))
            .into());
        }
    }
    Ok(())
}

/// Parameters as name → SI value (β⃗ as an array).
pub(crate) fn params_json(e: &Element) -> BTreeMap<String, serde_json::Value> {
    let mut m: BTreeMap<String, serde_json::Value> =
        e.params().into_iter().map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect();
    if let Element::Gbw(g) = e {
        m.insert("beta_vec".into(), serde_json::json!(g.beta_vec));
    }
    m
}

/// The group laws: the config's linear elements, and the others read from
/// a calibrated set (`--calibrated`) or calibrated now
/// ([`hysfit::study::group_laws`]).
pub(crate) fn group_elements(calibrated: Option<&Path>, cfg: &Config, models: &[ModelKind]) -> anyhow::Result<std::collections::BTreeMap<(ModelKind, hysfit::vehicle::Group), Element>> {
    let set = match calibrated {
        Some(path) => {
            let origin = path.display().to_string();
            Some((hysfit::io::elements::parse_set(&hysfit::io::read_text(path)?, &origin)?, origin))
        }
        None => None,
    };
    if let Some(path) = calibrated.filter(|_| models.iter().all(|&m| m == ModelKind::Linear)) {
        eprintln!(
            "hysfit: warning: --calibrated {}: no effect with --model linear (the linear elements are the config's)",
            path.display()
        );
    }
    Ok(hysfit::study::group_laws(cfg, models, set.as_ref().map(|(s, o)| (s, o.as_str())))?)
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
            // one line: clap's first line, without its usage block; a
            // missing argument's names follow on their own lines
            let text = e.render().to_string();
            let mut lines = text.lines();
            let first = lines.next().unwrap_or("invalid arguments").trim_start_matches("error: ").to_string();
            let named: Vec<&str> = lines.take_while(|l| !l.starts_with("Usage:")).map(str::trim).filter(|l| !l.is_empty()).collect();
            let first = if e.kind() == ErrorKind::MissingRequiredArgument && !named.is_empty() {
                format!("{} {}", first.trim_end_matches(':'), named.join(", "))
            } else {
                first
            };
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
        Command::Cycles(a) => cycles::run(a),
        Command::Merge(a) => merge::run(a),
        Command::Comfort(a) => comfort::run(a),
        Command::Oscillate(a) => oscillate::run(a),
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
