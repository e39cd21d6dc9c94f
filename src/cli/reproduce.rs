//! `hysfit reproduce`: the paper's whole study in one command (calibration,
//! the varying-speed and the constant 25 m/s rides of all five laws), with
//! figures (PNG and SVG), Tables 1–4 (CSV and Markdown) and a report
//! (Markdown, and HTML with the figures embedded) that checks the paper's
//! findings (docs/model.md §6).

use super::say;
use super::Outcome;
use anyhow::{Context, Result};
use hysfit::io::config::Config;
use hysfit::plot::Format;
use hysfit::report::{html, markdown};
use hysfit::study::{Study, StudyOptions, LOOP_RATE_HZ, MIN_DURATION_S};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `hysfit reproduce`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Configuration TOML (vehicle, track, ride, calibration). Default: the
    /// embedded configs/paper.toml.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Folder for everything the study writes (made if missing; existing
    /// files of the same names are replaced).
    #[arg(long, default_value = "results", value_name = "DIR")]
    out: PathBuf,
    /// Ride duration (s) of both rides; default: the config's [ride]
    /// duration_s (3600).
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Speed of the constant-speed ride (m/s).
    #[arg(long, default_value_t = 25.0, value_name = "V")]
    constant_speed: f64,
    /// Track realisations of the study (≥ 1). With N > 1 the rides of the
    /// five laws (varying and constant speed) are repeated over N tracks,
    /// realisation r (0 … N−1) on the track seed realisation_seed(S, r) of
    /// the config's track seed S (SplitMix64, as `simulate --realisations`);
    /// the calibration runs once. Each finding's margin is summarised over
    /// the realisations (mean, 95 % t-interval, spread) and judged
    /// reproduced (mean margin on the claimed side) and significant (the
    /// interval excludes the threshold); Tables 1–4 give mean [95 % CI];
    /// the PSD figures show the mean with its 95 % band, the bar figures
    /// the mean; the time series and loops are realisation 0's. 1 (the
    /// default): the single ride on the config's seed.
    #[arg(long, default_value_t = 1, value_name = "N")]
    realisations: usize,
    /// Print the findings as one JSON document on stdout.
    #[arg(long)]
    json: bool,
}

/// The files of the study under the output folder, as they are written.
struct Out {
    dir: PathBuf,
    written: Vec<String>,
}

impl Out {
    fn write(&mut self, rel: &str, bytes: &[u8]) -> Result<()> {
        let p = self.dir.join(rel);
        hysfit::io::write_output(&p, bytes).with_context(|| format!("writing {}", p.display()))?;
        self.written.push(rel.to_string());
        Ok(())
    }
}

/// Check the flags and the output folder before any work (the folder is
/// made only after the inputs passed); the rides' duration.
fn check(a: &Args, cfg: &Config) -> Result<f64> {
    let duration = a.duration.unwrap_or(cfg.ride.duration_s);
    if a.realisations == 0 {
        return Err(super::UsageError("--realisations 0: must be at least 1".into()).into());
    }
    if !(duration.is_finite() && duration >= MIN_DURATION_S) {
        return Err(super::UsageError(format!("--duration {duration}: must be at least {MIN_DURATION_S} s")).into());
    }
    if !(a.constant_speed.is_finite() && a.constant_speed > 0.0) {
        return Err(super::UsageError(format!("--constant-speed {}: must be a positive speed in m/s", a.constant_speed)).into());
    }
    cfg.speed().validate()?;
    cfg.sim_options()?;
    let written = |rel: &Path| {
        rel == Path::new("report.md") || rel == Path::new("report.html") || rel.starts_with("figures") || rel.starts_with("tables")
    };
    super::check_output_dir(&[("--config", a.config.as_deref())], "--out", &a.out, &written)?;
    let probe = if a.out.is_dir() { a.out.join("report.md") } else { a.out.clone() };
    hysfit::io::check_writable(&probe)?;
    Ok(duration)
}

/// Render every figure (PNG and SVG, in parallel), write the figures,
/// tables and report; the files written, relative to the folder.
fn write_study(a: &Args, cfg: &Config, study: &Study, seconds: f64) -> Result<Vec<String>> {
    for d in [a.out.clone(), a.out.join("figures"), a.out.join("tables")] {
        hysfit::io::create_dir(&d)?;
    }
    let mut out = Out { dir: a.out.clone(), written: Vec::new() };
    let rendered: Vec<(String, Vec<u8>, Vec<u8>)> = study
        .figures
        .par_iter()
        .map(|f| -> Result<_> { Ok((f.stem.clone(), f.render(Format::Png)?, f.render(Format::Svg)?)) })
        .collect::<Result<_>>()?;
    let mut png_bytes: BTreeMap<String, Vec<u8>> = BTreeMap::new();
    for (stem, png, svg) in rendered {
        out.write(&format!("figures/{stem}.png"), &png)?;
        out.write(&format!("figures/{stem}.svg"), &svg)?;
        png_bytes.insert(format!("figures/{stem}.png"), png);
    }
    for t in &study.tables {
        out.write(&format!("tables/{}.csv", t.stem), hysfit::io::ride_csv::table_csv(&t.header, &t.rows).as_bytes())?;
        out.write(&format!("tables/{}.md", t.stem), t.markdown().as_bytes())?;
    }
    let blocks = hysfit::study::report_blocks(cfg, study, seconds);
    out.write("report.md", markdown(&blocks).as_bytes())?;
    let page = html("hysfit: the paper's study", &blocks, &|p| png_bytes.get(p).map(|b| b.as_slice()));
    out.write("report.html", page.as_bytes())?;
    Ok(out.written)
}

/// The findings on stdout: one JSON document, or a list and a summary line.
fn print_findings(a: &Args, study: &Study, files: &[String], elapsed: f64) -> Result<()> {
    let duration = study.duration_s;
    if a.json {
        let mut doc = serde_json::json!({
            "out": a.out.display().to_string(),
            "duration_s": duration,
            "seconds": elapsed,
            "files": files,
            "findings": study.findings.iter().map(|f| serde_json::json!({
                "number": f.number, "claim": f.claim, "reproduced": f.reproduced, "evidence": f.evidence,
            })).collect::<Vec<_>>(),
        });
        if let Some(e) = &study.ensemble {
            // each finding's verdicts over the realisations (the evidence is realisation 0's)
            for (j, f) in doc["findings"].as_array_mut().expect("an array").iter_mut().zip(&e.findings) {
                if let (Some(obj), serde_json::Value::Object(more)) = (j.as_object_mut(), f.to_json()) {
                    obj.extend(more);
                }
            }
            doc["realisations"] = serde_json::json!(e.realisations);
            doc["track_seed"] = serde_json::json!(e.track_seed);
            doc["seeds"] = serde_json::json!(e.seeds);
        }
        println!("{}", serde_json::to_string_pretty(&doc)?);
        return Ok(());
    }
    match &study.ensemble {
        None => {
            say!("The paper's findings with this configuration ({duration} s rides):");
            for f in &study.findings {
                say!("  {} {}: {}", f.number, if f.reproduced { "reproduced    " } else { "NOT reproduced" }, f.claim);
            }
        }
        Some(e) => {
            say!("The paper's findings with this configuration ({duration} s rides, {} track realisations):", e.realisations);
            for f in &e.findings {
                say!(
                    "  {} {} {}: {}\n      {}",
                    f.number,
                    if f.reproduced() { "reproduced    " } else { "NOT reproduced" },
                    if f.significant() { "(significant)    " } else { "(not significant)" },
                    f.claim,
                    f.describe()
                );
            }
        }
    }
    say!(
        "\n{} files in {} ({} figures as PNG and SVG, {} tables as CSV and Markdown, report.md, report.html) in {elapsed:.1} s",
        files.len(),
        a.out.display(),
        study.figures.len(),
        study.tables.len()
    );
    Ok(())
}

pub fn run(a: Args) -> Result<Outcome> {
    let t0 = Instant::now();
    let cfg = Config::load(a.config.as_deref())?;
    let duration = check(&a, &cfg)?;
    let say = |msg: &str| {
        if !a.json {
            eprintln!("[{:5.1} s] {msg}", t0.elapsed().as_secs_f64());
        }
    };
    let options = StudyOptions { duration_s: duration, constant_speed_mps: a.constant_speed, loop_rate_hz: LOOP_RATE_HZ };
    let study = hysfit::study::run_ensemble(&cfg, &options, a.realisations, &say)?;
    say("writing the figures, the tables and the report");
    let files = write_study(&a, &cfg, &study, t0.elapsed().as_secs_f64())?;
    print_findings(&a, &study, &files, t0.elapsed().as_secs_f64())?;
    if !study.converged() {
        eprintln!("hysfit: warning: a calibration did not converge; see tables/calibration.md");
        return Ok(Outcome::NotConverged);
    }
    Ok(Outcome::Converged)
}
