//! `hysfit oscillate`: the response of a mass on one element to a force
//! history (docs/model.md §9).

use super::{say, Outcome};
use anyhow::Result;
use hysfit::oscillator::{Forcing, Oscillator, Record, Response, State, SteadyOptions};
use std::path::PathBuf;
use std::time::Instant;

/// Arguments of `hysfit oscillate`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Examples:\n  \
hysfit oscillate --system system.toml --input force.csv --out response.csv\n  \
hysfit oscillate --system system.toml --input one_period.csv --periodic --out steady.csv --json")]
pub struct Args {
    /// The system: `[oscillator] mass_kg = …` and an `[element]` table in
    /// the form `hysfit identify --out` writes (model = "bw", k = …, SI).
    #[arg(long, value_name = "SYSTEM.toml")]
    system: PathBuf,
    /// The input force: a CSV with columns time_s and force_N by header (a
    /// unit suffix such as _ms or _kN is honoured) or by --columns, or a
    /// MAT-file (.mat) with --vars. Time must be uniform; without a time
    /// column give --rate.
    #[arg(long, value_name = "FILE.csv")]
    input: PathBuf,
    /// Columns TIME,FORCE (FORCE alone with --rate): header names or 1-based
    /// positions.
    #[arg(long, value_delimiter = ',', value_name = "TIME,FORCE")]
    columns: Option<Vec<String>>,
    /// A MAT-file input (.mat, Level 5, compressed or not): its variables
    /// FORCE[,TIME], each a numeric vector. Default: u (then --rate is needed).
    #[arg(long, value_delimiter = ',', value_name = "FORCE[,TIME]")]
    vars: Option<Vec<String>>,
    /// Sample rate (Hz) of an input without a time column (time then starts at 0).
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// The input is one period of a periodic, band-limited signal: it is
    /// interpolated by its Fourier series, and the output is the periodic
    /// steady state (periods run from rest until the period's start state
    /// repeats within 1e-10 of its range; how many is reported). Without
    /// it the run starts from rest and the input is a natural cubic spline
    /// between samples.
    #[arg(long)]
    periodic: bool,
    /// RK4 steps per sample interval. The error falls about 4× per doubling
    /// (h² at the law's kinks): on the Bouc–Wen benchmark at 750 Hz,
    /// 1.0e-6, 2.5e-7, 6.5e-8 m RMS at 2, 4, 8 steps.
    #[arg(long, default_value_t = 8, value_parser = clap::value_parser!(u32).range(1..=1024), value_name = "N")]
    substeps: u32,
    /// Write the response (CSV: time_s, force_N, displacement_m,
    /// velocity_mps, z_m, restoring_force_N; one row per input sample); `-`
    /// for standard output.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Print the summary as JSON on stdout.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<Outcome> {
    super::check_outputs(&[("--system", Some(a.system.as_path())), ("--input", Some(a.input.as_path()))], &[("--out", a.out.as_deref())], a.json)?;
    let system = hysfit::io::system::parse_system(&hysfit::io::read_text(&a.system)?, &a.system.display().to_string())?;
    let record = super::read_oscillator_record(&a.input, a.columns.as_deref(), a.vars.as_deref(), a.rate, false)?;
    let forcing = Forcing::new(record.force.clone(), record.rate_hz, a.periodic, a.substeps as usize)?;
    let started = Instant::now();
    let (response, periods, mismatch) = if a.periodic {
        let ss = system.steady_state(&forcing, &SteadyOptions::default())?;
        (ss.response, Some(ss.periods), Some(ss.mismatch))
    } else {
        (system.respond(&forcing, State::default())?, None, None)
    };
    let seconds = started.elapsed().as_secs_f64();
    if let Some(path) = &a.out {
        hysfit::io::write_output(path, hysfit::io::oscillator_csv::response_to_csv(&record, &response).as_bytes())?;
    }
    let summary = Summary { a: &a, system: &system, record: &record, response: &response, periods, mismatch, seconds };
    if a.json {
        println!("{}", serde_json::to_string_pretty(&summary.json())?);
    } else {
        summary.print();
    }
    Ok(Outcome::Converged)
}

/// What a run reports.
struct Summary<'a> {
    a: &'a Args,
    system: &'a Oscillator,
    record: &'a Record,
    response: &'a Response,
    periods: Option<usize>,
    mismatch: Option<f64>,
    seconds: f64,
}

fn rms(x: &[f64]) -> f64 {
    hysfit::signal::stats::stats(x).rms
}

fn peak(x: &[f64]) -> f64 {
    let s = hysfit::signal::stats::stats(x);
    s.max.abs().max(s.min.abs())
}

impl Summary<'_> {
    fn json(&self) -> serde_json::Value {
        let r = self.response;
        let e = r.energy;
        serde_json::json!({
            "system": self.a.system.display().to_string(),
            "input": self.a.input.display().to_string(),
            "mass_kg": self.system.mass_kg,
            "model": self.system.element.kind().name(),
            "params": super::params_json(&self.system.element),
            "samples": self.record.len(),
            "rate_Hz": self.record.rate_hz,
            "duration_s": self.record.len() as f64 / self.record.rate_hz,
            "substeps": self.a.substeps,
            "periodic": self.a.periodic,
            "periods": self.periods,
            "steady_mismatch": self.mismatch,
            "displacement_rms_m": rms(&r.displacement),
            "displacement_peak_m": peak(&r.displacement),
            "velocity_rms_mps": rms(&r.velocity),
            "restoring_force_rms_N": rms(&r.restoring_force),
            "input_work_J": e.input_j,
            "viscous_dissipation_J": e.viscous_j,
            "hysteretic_work_J": e.hysteretic_j,
            "stored_energy_change_J": e.stored_change_j,
            "energy_imbalance_rel": e.relative_imbalance(),
            "seconds": self.seconds,
            "out": self.a.out.as_ref().map(|p| p.display().to_string()),
        })
    }

    fn print(&self) {
        let r = self.response;
        let e = r.energy;
        say!(
            "oscillator: m = {} kg on {} ({:.3} Hz small-motion natural frequency); {} samples at {} Hz ({:.3} s), {} RK4 steps a sample",
            self.system.mass_kg,
            self.system.element.kind().name(),
            self.system.natural_frequency_hz(),
            self.record.len(),
            self.record.rate_hz,
            self.record.len() as f64 / self.record.rate_hz,
            self.a.substeps
        );
        match (self.periods, self.mismatch) {
            (Some(p), Some(m)) => say!("periodic steady state after {p} periods from rest (start state repeats within {m:.1e} of its range)"),
            _ => say!("from rest, the input a natural cubic spline between samples"),
        }
        say!(
            "displacement: RMS {:.4e} m, peak {:.4e} m; velocity RMS {:.4e} m/s; restoring force RMS {:.4e} N",
            rms(&r.displacement),
            peak(&r.displacement),
            rms(&r.velocity),
            rms(&r.restoring_force)
        );
        say!(
            "energy: input {:.6e} J = viscous {:.6e} J + hysteretic {:.6e} J + stored {:.3e} J (imbalance {:.1e})",
            e.input_j,
            e.viscous_j,
            e.hysteretic_j,
            e.stored_change_j,
            e.relative_imbalance()
        );
        if let Some(p) = &self.a.out {
            say!("wrote {} ({:.3} s of computation)", p.display(), self.seconds);
        } else {
            say!("({:.3} s of computation; --out FILE.csv writes the response)", self.seconds);
        }
    }
}
