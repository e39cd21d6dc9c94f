//! `hysfit loop`: the steady hysteresis loop (δ, F) of one element.

use super::say;
use super::units::parse_length;
use super::Outcome;
use anyhow::{Context, Result};
use hysfit::hysteresis::energy::energy_per_cycle;
use hysfit::hysteresis::trace::{trace_loop, LoopTrace, Start};
use hysfit::hysteresis::{Hysteresis, ModelKind};
use hysfit::io::config::Config;
use hysfit::plot::{self, Format, Panel, Series};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Arguments of `hysfit loop`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    #[command(flatten)]
    element: super::ElementArgs,
    /// Amplitude X of δ = X sin(2π f t): a length with unit, e.g. 8mm or 0.008m.
    #[arg(long, value_parser = parse_length, value_name = "LENGTH")]
    amplitude: f64,
    /// Number of cycles. Without it: one cycle of the steady loop. With it:
    /// N cycles from rest (z = 0 at δ = 0), so the transient shows, and W is
    /// reported per cycle. Required for a degrading bwbn element (a δ or
    /// ζ_s p non-zero), which has no steady loop. At most 100 000, and
    /// cycles × samples at most 2 GB of samples (5 columns of 8 bytes each).
    #[arg(long, value_name = "N")]
    cycles: Option<usize>,
    /// Samples per cycle (multiple of 4).
    #[arg(long, default_value_t = 400, value_name = "N")]
    samples: usize,
    /// Write the samples as CSV (time_s, displacement_m, velocity_mps, z_m, force_N).
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Draw the loop, force against deflection; .svg or .png.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Print the summary as one JSON document on stdout.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<Outcome> {
    // a bad --model is refused before any work
    a.element.model()?;
    let cycles_asked = a.cycles.unwrap_or(1);
    hysfit::limits::check_count("--cycles", cycles_asked as u64, hysfit::limits::MAX_CYCLES as u64)?;
    hysfit::limits::check_memory(
        &format!("--samples {} × --cycles {cycles_asked}", a.samples),
        "samples",
        a.samples as f64 * cycles_asked as f64,
        5.0 * 8.0,
    )?;
    let cfg = Config::load(a.element.config.as_deref())?;
    let plot_format = a.plot.as_deref().map(Format::from_path).transpose()?;
    super::check_outputs(
        &a.element.inputs(),
        &[("--csv", a.csv.as_deref()), ("--plot", a.plot.as_deref())],
        a.json,
    )?;
    let e = a.element.element(&cfg)?;
    let model = e.kind();
    let f = cfg.reference.f_ref_hz;
    let (cycles, start) = match a.cycles {
        Some(n) => (n, Start::Virgin),
        None if e.degrades() => {
            return Err(hysfit::Error::Spec(format!(
                "--cycles: a degrading {model} element (a delta or zeta_s*p non-zero) has no steady loop; give --cycles N \
                 to trace N cycles from rest, with W per cycle"
            ))
            .into())
        }
        None => (1, Start::Steady),
    };
    let tr = trace_loop(&e, a.amplitude, f, cycles, a.samples, start)?;
    let per_cycle = tr.cycle_energies(a.samples);
    let w = if e.degrades() {
        *per_cycle.last().unwrap_or(&f64::NAN)
    } else {
        energy_per_cycle(&e, a.amplitude, 2.0 * std::f64::consts::PI * f)?
    };
    let (fmin, fmax) = tr.force_range();
    let secant = tr.secant_at_peak();
    if a.json {
        let doc = serde_json::json!({
            "model": model.name(),
            "params": super::params_json(&e),
            "amplitude_m": a.amplitude,
            "frequency_hz": f,
            "cycles": cycles,
            "start": if start == Start::Steady { "steady" } else { "virgin" },
            "energy_per_cycle_J": if e.degrades() { serde_json::Value::Null } else { w.into() },
            "cycle_energies_J": if a.cycles.is_some() { per_cycle.clone().into() } else { serde_json::Value::Null },
            "force_max_N": fmax,
            "force_min_N": fmin,
            "secant_stiffness_N_per_m": secant,
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        let energy = if e.degrades() { format!("W = {w:.6} J in the last cycle") } else { format!("W = {w:.6} J per steady cycle") };
        say!(
            "{} loop at X = {:.4} mm, f = {f} Hz ({}): {energy}, F from {:.2} to {:.2} N, secant stiffness F(X)/X = {:.3} kN/m, z_sat = {:.4} mm",
            model.long_name(),
            a.amplitude * 1e3,
            if start == Start::Steady { "steady cycle".to_string() } else { format!("{cycles} cycles from rest") },
            fmin,
            fmax,
            secant / 1e3,
            e.z_saturation() * 1e3
        );
        if a.cycles.is_some() {
            say!("{}", cycle_line(&per_cycle));
        }
    }
    if let Some(path) = &a.csv {
        hysfit::io::write_output(path, loop_csv(&tr)?.as_bytes())?;
    }
    if let (Some(path), Some(fmt)) = (&a.plot, plot_format) {
        let label = if e.degrades() { format!("W = {w:.4} J in the last cycle") } else { format!("W = {w:.4} J per cycle") };
        plot_loop(path, fmt, &tr, model, a.amplitude, label)?;
    }
    Ok(Outcome::Converged)
}

/// "W per cycle (J): 1: …, 2: …": every cycle up to 12, else the first
/// six and the last six.
fn cycle_line(w: &[f64]) -> String {
    let show = |j: usize| format!("{}: {:.6}", j + 1, w[j]);
    let parts: Vec<String> = if w.len() <= 12 {
        (0..w.len()).map(show).collect()
    } else {
        (0..6).map(show).chain(["…".to_string()]).chain((w.len() - 6..w.len()).map(show)).collect()
    };
    format!("W per cycle (J): {}", parts.join(", "))
}

/// The samples as CSV: time_s, displacement_m, velocity_mps, z_m, force_N.
fn loop_csv(tr: &LoopTrace) -> Result<String> {
    let mut s = String::from("time_s,displacement_m,velocity_mps,z_m,force_N\n");
    for i in 0..tr.time.len() {
        writeln!(s, "{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}", tr.time[i], tr.delta[i], tr.delta_dot[i], tr.z[i], tr.force[i])?;
    }
    Ok(s)
}

/// The loop, force against deflection, written to `path`.
fn plot_loop(path: &Path, fmt: Format, tr: &LoopTrace, model: ModelKind, amplitude: f64, label: String) -> Result<()> {
    let panel = Panel {
        log_y: false,
        bars: None,
        title: format!("{} loop, X = {:.3} mm", model.long_name(), amplitude * 1e3),
        x_label: "deflection δ (mm)".into(),
        y_label: "force F (kN)".into(),
        series: vec![Series {
            label,
            x: tr.delta.iter().map(|d| d * 1e3).collect(),
            y: tr.force.iter().map(|f| f / 1e3).collect(),
            dashed: false,
            markers: false,
            scatter: false,
        }],
    };
    let bytes = plot::render(&[panel], fmt, 640, 480, &path.display().to_string())?;
    hysfit::io::write_output(path, &bytes).context("writing the plot")?;
    Ok(())
}
