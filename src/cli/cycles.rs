//! `hysfit cycles`: the cycle table of a force–displacement record
//! (reversals, per-cycle amplitude, peak forces, secant stiffness, energy,
//! backbone), read before any law is fitted.

use super::say;
use super::Outcome;
use anyhow::Result;
use super::cycles_json;
use hysfit::identify::cycles::{backbone, cycle_table, Cycle, CycleOptions};
use std::path::PathBuf;

/// Arguments of `hysfit cycles`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Example:\n  hysfit cycles datasets/synth_bw_cycles.csv\n  \
hysfit cycles datasets/ts1_shear_wall.csv --columns 1,2 --csv cycles.csv")]
pub struct Args {
    /// Force–displacement record (CSV). Columns by header name (displacement…,
    /// force…, time…; a unit suffix such as _mm or _kN is honoured) or by
    /// --columns.
    #[arg(value_name = "FILE.csv")]
    file: PathBuf,
    #[command(flatten)]
    record: super::RecordColumns,
    /// Reversal threshold: δ must come back by more than this fraction of
    /// the record's δ range for a reversal (noise below it makes none); in
    /// (0, 0.5).
    #[arg(long, default_value_t = CycleOptions::default().threshold, value_parser = parse_threshold, value_name = "FRACTION")]
    threshold: f64,
    /// Write the table as CSV (cycle, first_sample, last_sample,
    /// amplitude_m, delta_max_m, delta_min_m, force_max_N, force_min_N,
    /// force_at_delta_max_N, force_at_delta_min_N, secant_stiffness_N_per_m,
    /// energy_J); `-` for standard output.
    #[arg(long, value_name = "FILE.csv")]
    csv: Option<PathBuf>,
    /// Draw the record's loop and the table's per-cycle peak forces, secant
    /// stiffness and energy; .svg or .png.
    #[arg(long, value_name = "FILE")]
    plot: Option<PathBuf>,
    /// Print the table and the backbone as one JSON document on stdout.
    #[arg(long)]
    json: bool,
}

/// A reversal threshold: a fraction in (0, 0.5).
fn parse_threshold(s: &str) -> std::result::Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v < 0.5 => Ok(v),
        Ok(_) => Err(format!("`{s}`: must lie in (0, 0.5) (a fraction of the record's δ range)")),
        Err(_) => Err(format!("`{s}` is not a number: give a fraction such as 0.02")),
    }
}

pub fn run(a: Args) -> Result<Outcome> {
    super::check_outputs(&[("FILE.csv", Some(a.file.as_path()))], &[("--csv", a.csv.as_deref()), ("--plot", a.plot.as_deref())], a.json)?;
    let plot_format = a.plot.as_deref().map(hysfit::plot::Format::from_path).transpose()?;
    let record = a.record.read(&a.file)?;
    let cycles = cycle_table(&record.delta, &record.force, &CycleOptions { threshold: a.threshold })?;
    if let Some(path) = &a.csv {
        hysfit::io::write_output(path, hysfit::io::cycles_csv::cycles_to_csv(&cycles).as_bytes())?;
    }
    if let (Some(path), Some(fmt)) = (&a.plot, plot_format) {
        let mm = |v: &[f64]| v.iter().map(|d| d * 1e3).collect::<Vec<f64>>();
        let kn = |v: &[f64]| v.iter().map(|f| f / 1e3).collect::<Vec<f64>>();
        let record_loop = hysfit::plot::Panel {
            log_y: false,
            bars: None,
            title: format!("{}: the record", a.file.display()),
            x_label: "deflection δ (mm)".into(),
            y_label: "force F (kN)".into(),
            series: vec![hysfit::plot::Series {
                label: String::new(),
                x: mm(&record.delta),
                y: kn(&record.force),
                dashed: false,
                markers: false,
                scatter: false,
            }],
        };
        let panels: Vec<_> = std::iter::once(record_loop).chain(super::cycle_panels(&cycles)).collect();
        let bytes = hysfit::plot::render_grid(&panels, 2, fmt, 1400, 1000, &path.display().to_string())?;
        hysfit::io::write_output(path, &bytes)?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&cycles_json(&cycles))?);
    } else {
        print_table(&a, record.len(), &cycles);
    }
    Ok(Outcome::Converged)
}

fn print_table(a: &Args, samples: usize, cycles: &[Cycle]) {
    say!("{}: {samples} samples, {} full cycles (reversal threshold {} of the δ range)", a.file.display(), cycles.len(), a.threshold);
    if cycles.is_empty() {
        say!("  no full cycle: δ reverses fewer than three times by more than the threshold");
        return;
    }
    say!(
        "  {:>5} {:>13} {:>10} {:>10} {:>10} {:>10} {:>12} {:>11}",
        "cycle", "samples", "X (mm)", "δmax (mm)", "Fmax (kN)", "Fmin (kN)", "Ksec (kN/m)", "W (J)"
    );
    for (j, c) in cycles.iter().enumerate() {
        say!(
            "  {:>5} {:>13} {:>10.4} {:>10.4} {:>10.4} {:>10.4} {:>12.4} {:>11.5}",
            j + 1,
            format!("{}–{}", c.samples.0 + 1, c.samples.1 + 1),
            c.amplitude() * 1e3,
            c.delta_max * 1e3,
            c.force_max / 1e3,
            c.force_min / 1e3,
            c.secant_stiffness() / 1e3,
            c.energy_j
        );
    }
    let bb = backbone(cycles);
    let pt = |(d, f): &(f64, f64)| format!("({:.3} mm, {:.3} kN)", d * 1e3, f / 1e3);
    let shown: Vec<String> = if bb.len() <= 8 {
        bb.iter().map(pt).collect()
    } else {
        bb[..4].iter().map(pt).chain(["…".to_string()]).chain(bb[bb.len() - 4..].iter().map(pt)).collect()
    };
    say!("  backbone ({} new peaks, by δ; all of them with --json): {}", bb.len(), shown.join(" "));
}
