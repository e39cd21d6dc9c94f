//! `hysfit comfort`: ride-comfort indices of vertical acceleration records
//! (Sperling's W_z; ISO 2631-1 a_w, VDV, crest factor; EN 12299 C_Cz,
//! a_ZP95, N_MV,z), one set per acceleration column
//! ([`hysfit::signal::comfort`]).

use super::{say, Outcome, UsageError};
use anyhow::{Context, Result};
use hysfit::io::accel_csv::{comfort_series_csv, parse_accel_csv, AccelRecord};
use hysfit::signal::comfort::{comfort_all, Comfort, INDEX_KEYS, MIN_RATE_HZ, SPERLING_BAND_HZ};
use std::path::PathBuf;

/// Arguments of `hysfit comfort`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Indices (vertical): Sperling's W_z (lines 0.5–30 Hz of the whole record); ISO 2631-1 a_w \
(W_k-weighted RMS, m/s²), VDV (m/s^1.75) and crest factor; EN 12299 C_Cz (W_b-weighted RMS of each 5 s window, \
m/s²), a_ZP95 (their 95th percentile) and N_MV,z = 6 a_ZP95. The rate must be at least 60 Hz and the record at \
least 5 s long.\n\nExamples:\n  hysfit comfort ride.csv\n  \
hysfit comfort ride.csv --columns time_s,body_z_mps2,bogie_z_mps2 --out cc.csv --json\n  \
hysfit comfort accel.txt --columns 2 --rate 200")]
pub struct Args {
    /// Acceleration record (CSV; comma, semicolon or whitespace delimited,
    /// `#` comments). By default the time is the column named time_s (or
    /// time…, t_…, t; a suffix _ms is honoured) and the accelerations are
    /// every column whose name ends in _mps2 (m/s²; a column named …_g is
    /// in standard gravity).
    #[arg(value_name = "FILE.csv")]
    file: PathBuf,
    /// Columns TIME,A1[,A2…]: the time column, then one or more
    /// acceleration columns, as header names or 1-based positions (e.g.
    /// `1,3` for a file without a header); with --rate, A1[,A2…] only.
    #[arg(long, value_delimiter = ',', value_name = "TIME,A1[,A2…]")]
    columns: Option<Vec<String>>,
    /// Sample rate (Hz) of a record without a time column (time then starts
    /// at 0; a time column, if any, is not read). At least 60 Hz.
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// Write the continuous comfort series (CSV: window_start_s,
    /// window_end_s, then cc_<column>_mps2 per acceleration column, one
    /// line per 5 s window; a trailing partial window is dropped); `-` for
    /// standard output.
    #[arg(long, value_name = "FILE.csv")]
    out: Option<PathBuf>,
    /// Print the indices as one JSON object on stdout: file, samples,
    /// rate_hz, window_s, columns, and sperling_wz, iso2631_aw_mps2,
    /// iso2631_vdv_mps1_75, iso2631_crest_factor, en12299_azp95_mps2,
    /// en12299_nmv_vertical, en12299_cc_mps2 (the 5 s series): each a
    /// number (an array for the series) for one acceleration column, an
    /// object keyed by column name for several.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<Outcome> {
    super::check_outputs(&[("FILE.csv", Some(a.file.as_path()))], &[("--out", a.out.as_deref())], a.json)?;
    if let Some(r) = a.rate {
        if !(r.is_finite() && r > 0.0) {
            return Err(UsageError(format!("--rate {r}: must be a finite frequency > 0 Hz (at least {MIN_RATE_HZ} Hz for comfort)")).into());
        }
    }
    let origin = a.file.display().to_string();
    let text = hysfit::io::read_text(&a.file)?;
    let rec = parse_accel_csv(&text, &origin, a.columns.as_deref(), a.rate)?;
    if rec.rate_hz < MIN_RATE_HZ {
        let from = if a.rate.is_some() { "--rate" } else { "from the time column" };
        return Err(hysfit::Error::Input(format!(
            "{origin}: sample rate {} Hz ({from}): must be at least {MIN_RATE_HZ} Hz, as Sperling's band {}–{} Hz needs a Nyquist frequency of at least {} Hz",
            rec.rate_hz, SPERLING_BAND_HZ.0, SPERLING_BAND_HZ.1, SPERLING_BAND_HZ.1
        ))
        .into());
    }
    let signals: Vec<&[f64]> = rec.columns.iter().map(|(_, v)| v.as_slice()).collect();
    let results: Vec<(&str, Comfort)> = rec
        .columns
        .iter()
        .zip(comfort_all(&signals, rec.rate_hz))
        .map(|((name, _), c)| Ok((name.as_str(), c.with_context(|| format!("{origin}: column {name}"))?)))
        .collect::<Result<_>>()?;
    let window_s = results.first().map_or(hysfit::signal::comfort::WINDOW_S, |r| r.1.window_s);
    if let Some(path) = &a.out {
        let series: Vec<(&str, &[f64])> = results.iter().map(|(n, c)| (*n, c.en12299_cc_mps2.as_slice())).collect();
        hysfit::io::write_output(path, comfort_series_csv(rec.start_s, window_s, &series).as_bytes())?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&json(&origin, &rec, window_s, &results))?);
    } else {
        print_table(&origin, &rec, window_s, &results);
    }
    Ok(Outcome::Converged)
}

/// The indices as JSON: a number per key for one column, an object keyed
/// by column name for several.
fn json(origin: &str, rec: &AccelRecord, window_s: f64, results: &[(&str, Comfort)]) -> serde_json::Value {
    let mut out = serde_json::json!({
        "file": origin,
        "samples": rec.len(),
        "rate_hz": rec.rate_hz,
        "window_s": window_s,
        "columns": results.iter().map(|(n, _)| *n).collect::<Vec<_>>(),
    });
    let get = |c: &Comfort, key: &str| -> serde_json::Value {
        if key == "en12299_cc_mps2" {
            c.en12299_cc_mps2.clone().into()
        } else {
            c.index(key).into()
        }
    };
    for key in INDEX_KEYS.into_iter().chain(["en12299_cc_mps2"]) {
        let v = match results {
            [(_, c)] => get(c, key),
            many => serde_json::Value::Object(many.iter().map(|(n, c)| (n.to_string(), get(c, key))).collect()),
        };
        out[key] = v;
    }
    out
}

fn print_table(origin: &str, rec: &AccelRecord, window_s: f64, results: &[(&str, Comfort)]) {
    let n = rec.len();
    let windows = results.first().map_or(0, |r| r.1.en12299_cc_mps2.len());
    say!(
        "{origin}: {} acceleration column{}, {n} samples at {} Hz ({:.3} s from t = {} s), {windows} comfort windows of {window_s} s",
        results.len(),
        if results.len() == 1 { "" } else { "s" },
        rec.rate_hz,
        n as f64 / rec.rate_hz,
        rec.start_s
    );
    let width = results.iter().map(|(c, _)| c.chars().count()).max().unwrap_or(6).max(6);
    say!(
        "  {:<width$} {:>8} {:>11} {:>15} {:>7} {:>14} {:>7}",
        "column", "W_z", "a_w (m/s²)", "VDV (m/s^1.75)", "crest", "a_ZP95 (m/s²)", "N_MV,z"
    );
    for (name, c) in results {
        say!(
            "  {:<width$} {:>8.3} {:>11.4} {:>15.4} {:>7.3} {:>14.4} {:>7.3}",
            name,
            c.sperling_wz,
            c.iso2631_aw_mps2,
            c.iso2631_vdv_mps1_75,
            c.iso2631_crest_factor,
            c.en12299_azp95_mps2,
            c.en12299_nmv_vertical
        );
    }
    say!("  W_z: Sperling, 0.5–30 Hz; a_w, VDV, crest: ISO 2631-1, W_k; a_ZP95: 95th percentile of the 5 s RMS of the W_b-weighted record (C_Cz), N_MV,z = 6 a_ZP95: EN 12299, vertical part");
}
