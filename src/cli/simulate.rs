//! `hysfit simulate`: the 7-DOF vehicle over an ORE B176 track at varying
//! speed (paper §3–6), for one law or all five.

use super::say;
use super::{Outcome, UsageError};
use anyhow::{Context, Result};
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::io::config::Config;
use hysfit::io::ride_csv::{dominant_csv, psd_csv, stats_csv, TimeseriesWriter};
use hysfit::study::{record_ride, Course, Recording, RideRecord};
use hysfit::track::{Profile, SpeedProfile};
use hysfit::vehicle::channels::Recorder;
use hysfit::vehicle::excitation::TrackExcitation;
use hysfit::vehicle::{SimOptions, Vehicle};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Arguments of `hysfit simulate`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Law of every element (each group gets its calibrated law): linear,
    /// bilinear, bw, ww, gbw, bwbn (calibrated as bw), or all (the paper's
    /// five rides in parallel, compared). A degrading element comes in by
    /// --element N=FILE (model = "bwbn" with delta_nu, …).
    #[arg(long, default_value = "all", value_name = "LAW")]
    model: String,
    /// Configuration TOML (vehicle, track, ride, integrator, outputs, and the
    /// calibration used for the nonlinear laws). Default: the embedded
    /// configs/paper.toml.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Calibrated elements written by `hysfit calibrate --out` (default:
    /// calibrate now with the config; about a second).
    #[arg(long, value_name = "FILE.toml")]
    calibrated: Option<PathBuf>,
    /// Replace one element, e.g. `--element 7=worn.toml` (a single-element
    /// TOML: model = "bw", k = …). Repeatable. Elements 1–4 body–bogie
    /// (rear left, rear right, front left, front right), 5–8 bogie–wheel.
    /// Each law then also rides with its healthy elements, and the tables and
    /// JSON (`vehicle`: `LAW_healthy` or `LAW+N=FILE`) show both; with --out
    /// the healthy ride goes to DIR/LAW_healthy/.
    #[arg(long, value_name = "N=FILE.toml")]
    element: Vec<String>,
    /// Ride duration (s); default: the config's [ride] duration_s (3600).
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// A constant-speed ride at V m/s instead of the config's speed profile.
    #[arg(long, value_name = "V")]
    speed: Option<f64>,
    /// Seed of the track's white noise (default: the config's [track] seed).
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Track quality: good or poor (ORE B176 A values).
    #[arg(long, value_name = "Q")]
    track_quality: Option<String>,
    /// Ride over a measured or exported profile (CSV with columns
    /// distance_m,left_m,right_m) instead of a generated one.
    #[arg(long, value_name = "FILE.csv")]
    track: Option<PathBuf>,
    /// Write the track profile used (distance_m,left_m,right_m).
    #[arg(long, value_name = "FILE.csv")]
    export_track: Option<PathBuf>,
    /// Time-series rate (Hz) of the CSV and the PSDs (default: the config's
    /// 100 Hz). The series kept for the PSDs may take at most 2 GB (duration
    /// × rate × PSD channels × rides × 8 bytes).
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// A further channel for the PSD and dominant frequencies (e.g. y_2_m). Repeatable.
    #[arg(long, value_name = "CHANNEL")]
    psd: Vec<String>,
    /// Folder for the outputs: per law, timeseries.csv, stats.csv, psd.csv,
    /// dominant.csv; and summary.json.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Print one JSON document on stdout (a summary per law) instead of tables.
    #[arg(long)]
    json: bool,
}

/// A ride whose energy balance residual (work in − dissipated − stored
/// change, over the work in) exceeds this is warned about (–): 0.1 %.
/// Dormand–Prince at the default tolerances stays below 10⁻⁵ on the paper's
/// rides; a fixed-step rk4 at the default step is off by up to 15 %.
pub const ENERGY_RESIDUAL_WARN: f64 = 1e-3;

/// Fewest samples a ride may record: the Welch PSD (8 segments of half
/// overlap) needs segments of a few samples, and the statistics a few
/// dozen samples to mean anything.
const MIN_RIDE_SAMPLES: usize = 64;

/// The files a ride writes in `--out DIR` (and its per-law subfolders).
const OUTPUT_FILES: [&str; 5] = ["summary.json", "timeseries.csv", "stats.csv", "psd.csv", "dominant.csv"];

pub(crate) fn parse_element_overrides(list: &[String]) -> Result<Vec<(usize, Element)>> {
    let mut out = Vec::new();
    for item in list {
        let (n, file) = item
            .split_once('=')
            .ok_or_else(|| UsageError(format!("--element {item}: expected N=FILE.toml, N in 1..8")))?;
        let n: usize = n
            .trim()
            .parse()
            .ok()
            .filter(|n| (1..=8).contains(n))
            .ok_or_else(|| UsageError(format!("--element {item}: element number must be 1..8")))?;
        let path = Path::new(file);
        let text = hysfit::io::read_text(path)?;
        let e = hysfit::io::elements::parse_element(&text, &path.display().to_string())?;
        out.push((n - 1, e));
    }
    Ok(out)
}

/// One vehicle to ride: its law, its name in the tables and JSON
/// (`vehicle`), its folder under --out, and the vehicle.
struct Rider {
    model: ModelKind,
    label: String,
    folder: String,
    vehicle: Vehicle,
}

/// A recorded ride with the name of its vehicle.
struct Ridden {
    label: String,
    record: RideRecord,
}

/// The ride's settings from the config and the flags.
struct Setup {
    models: Vec<ModelKind>,
    cfg: Config,
    duration: f64,
    speed: SpeedProfile,
    opts: SimOptions,
    psd_channels: Vec<String>,
    overrides: Vec<(usize, Element)>,
}

/// The config with the flags applied, each flag checked.
fn setup(a: &Args) -> Result<Setup> {
    let models: Vec<ModelKind> = if a.model == "all" {
        ModelKind::ALL.to_vec()
    } else {
        vec![a.model.parse().map_err(|e: hysfit::Error| UsageError(format!("--model: {e}")))?]
    };
    let mut cfg = Config::load(a.config.as_deref())?;
    if let Some(q) = &a.track_quality {
        if !matches!(q.as_str(), "good" | "poor") {
            return Err(UsageError(format!("--track-quality {q}: expected good or poor")).into());
        }
        cfg.track.quality = q.clone();
    }
    if let Some(s) = a.seed {
        cfg.track.seed = s;
    }
    let duration = a.duration.unwrap_or(cfg.ride.duration_s);
    if !(duration.is_finite() && duration > 0.0) {
        return Err(UsageError(format!("--duration {duration}: must be a positive number of seconds")).into());
    }
    let speed = match a.speed {
        Some(v) if v.is_finite() && v > 0.0 => SpeedProfile::constant(v),
        Some(v) => return Err(UsageError(format!("--speed {v}: must be a positive speed in m/s")).into()),
        None => cfg.speed(),
    };
    speed.validate()?;
    let mut opts = cfg.sim_options()?;
    if let Some(r) = a.rate {
        if !(r.is_finite() && r > 0.0) {
            return Err(UsageError(format!("--rate {r}: must be a positive rate in Hz")).into());
        }
        opts.rate_hz = r;
    }
    let mut psd_channels = cfg.output.psd_channels.clone();
    psd_channels.extend(a.psd.iter().cloned());
    Recorder::new(&psd_channels).map_err(|e| UsageError(format!("--psd: {e}")))?;
    let overrides = parse_element_overrides(&a.element)?;
    Ok(Setup { models, cfg, duration, speed, opts, psd_channels, overrides })
}

/// The samples the rides keep (each law, and its healthy comparison when
/// elements are replaced; 8 bytes a sample) within the limits.
fn check_size(s: &Setup) -> Result<()> {
    let (duration, rate) = (s.duration, s.opts.rate_hz);
    let rides = s.models.len() * if s.overrides.is_empty() { 1 } else { 2 };
    let samples = duration * rate + 1.0;
    if samples < MIN_RIDE_SAMPLES as f64 {
        return Err(UsageError(format!(
            "--duration {duration} s: gives {} sample(s) at {rate} Hz; the statistics and Welch PSDs need at least {MIN_RIDE_SAMPLES} ({} s)",
            samples.floor(),
            (MIN_RIDE_SAMPLES - 1) as f64 / rate
        ))
        .into());
    }
    hysfit::limits::check_memory(
        &format!("--duration {duration} s at --rate {rate} Hz"),
        "kept samples",
        samples * s.psd_channels.len() as f64 * rides as f64,
        8.0,
    )?;
    Ok(())
}

/// No output is an input, and the output folder can be written.
fn check_files(a: &Args) -> Result<()> {
    let element_files: Vec<&Path> = a.element.iter().filter_map(|s| s.split_once('=')).map(|(_, f)| Path::new(f)).collect();
    let mut inputs = vec![("--config", a.config.as_deref()), ("--calibrated", a.calibrated.as_deref()), ("--track", a.track.as_deref())];
    inputs.extend(element_files.iter().map(|&p| ("--element", Some(p))));
    super::check_outputs(&inputs, &[("--export-track", a.export_track.as_deref())], a.json)?;
    if let Some(dir) = &a.out {
        let written = |rel: &Path| rel.file_name().and_then(|n| n.to_str()).is_some_and(|n| OUTPUT_FILES.contains(&n));
        super::check_output_dir(&inputs, "--out", dir, &written)?;
        // the folder is made only once every input has been checked
        let probe = if dir.is_dir() { dir.join("summary.json") } else { dir.clone() };
        hysfit::io::check_writable(&probe)?;
    }
    Ok(())
}

/// The track: read (--track) or generated, checked to cover the ride, and
/// exported when asked.
fn track(a: &Args, s: &Setup) -> Result<Profile> {
    let wheelbase = s.cfg.vehicle.wheelbase();
    let profile: Profile = match &a.track {
        Some(path) => {
            let text = hysfit::io::read_text(path)?;
            hysfit::io::track_csv::parse_profile_csv(&text, &path.display().to_string())?
        }
        None => s.cfg.track.generate(wheelbase, &s.speed, s.duration)?,
    };
    // checks coverage with a clear message (a measured profile may be short)
    TrackExcitation::new(&profile, s.speed, wheelbase, s.duration).map_err(|e| match &a.track {
        Some(p) => anyhow::Error::from(hysfit::Error::Input(format!("{}: {e}", p.display()))),
        None => anyhow::Error::from(e),
    })?;
    if let Some(p) = &a.export_track {
        hysfit::io::write_output(p, hysfit::io::track_csv::profile_to_csv(&profile).as_bytes())?;
    }
    Ok(profile)
}

/// The vehicles to ride: one per law; with replaced elements (an identified
/// or worn one), each law also rides healthy, and the tables set the two
/// side by side.
fn riders(a: &Args, s: &Setup) -> Result<Vec<Rider>> {
    let groups = super::group_elements(a.calibrated.as_deref(), &s.cfg, &s.models)?;
    let replaced: Vec<String> = a
        .element
        .iter()
        .map(|e| match e.split_once('=') {
            Some((n, f)) => format!("{}={}", n.trim(), Path::new(f).file_name().map_or(f.into(), |s| s.to_string_lossy())),
            None => e.clone(),
        })
        .collect();
    let params = s.cfg.vehicle;
    let mut out = Vec::new();
    for &m in &s.models {
        let healthy: [Element; 8] = std::array::from_fn(|i| groups[&(m, Vehicle::group_of(i))].clone());
        let name = m.name().to_string();
        if s.overrides.is_empty() {
            out.push(Rider { model: m, label: name.clone(), folder: name, vehicle: Vehicle { params, elements: healthy } });
            continue;
        }
        let mut elements = healthy.clone();
        for (i, e) in &s.overrides {
            elements[*i] = e.clone();
        }
        let healthy_name = format!("{name}_healthy");
        out.push(Rider { model: m, label: healthy_name.clone(), folder: healthy_name, vehicle: Vehicle { params, elements: healthy } });
        let label = format!("{name}+{}", replaced.join("+"));
        out.push(Rider { model: m, label, folder: name, vehicle: Vehicle { params, elements } });
    }
    Ok(out)
}

/// One ride, its time series written as it runs and its files after it
/// when `out` is given; `bar` advances by simulated seconds.
fn ride(r: &Rider, s: &Setup, profile: &Profile, out: Option<&Path>, bar: &ProgressBar) -> Result<Ridden> {
    let dir = out.map(|d| d.join(&r.folder));
    let mut csv = match &dir {
        Some(d) => {
            hysfit::io::create_dir(d)?;
            Some(TimeseriesWriter::create(&d.join("timeseries.csv"))?)
        }
        None => None,
    };
    let course = Course { profile, speed: s.speed, duration_s: s.duration };
    let recording = Recording { psd_channels: s.psd_channels.clone(), window: None };
    let mut last_tick = 0u64;
    let record = record_ride(r.model, &r.vehicle, &course, &s.opts, &recording, &mut |sample| {
        if let Some(w) = csv.as_mut() {
            w.push(sample);
        }
        let tick = sample.t as u64;
        if tick > last_tick {
            bar.inc(tick - last_tick);
            last_tick = tick;
        }
    })
    .with_context(|| format!("{} ride", r.model))?;
    if let (Some(d), Some(w)) = (&dir, csv) {
        w.finish()?;
        hysfit::io::write_output(&d.join("stats.csv"), stats_csv(&record.stats).as_bytes())?;
        hysfit::io::write_output(&d.join("psd.csv"), psd_csv(&record.psd).as_bytes())?;
        hysfit::io::write_output(&d.join("dominant.csv"), dominant_csv(&record.dominant).as_bytes())?;
    }
    Ok(Ridden { label: r.label.clone(), record })
}

/// Every ride in parallel, under a progress bar (rides of a minute or more,
/// not with --json).
fn ride_all(a: &Args, s: &Setup, profile: &Profile, riders: &[Rider]) -> Result<Vec<Ridden>> {
    let bar = ProgressBar::new((s.duration * riders.len() as f64) as u64);
    if !a.json && s.duration >= 60.0 {
        bar.set_style(
            ProgressStyle::with_template("{spinner} riding [{bar:30}] {pos}/{len} simulated s ({elapsed}, eta {eta})").unwrap(),
        );
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let rides: Vec<Result<Ridden>> = riders.par_iter().map(|r| ride(r, s, profile, a.out.as_deref(), &bar)).collect();
    bar.finish_and_clear();
    rides.into_iter().collect()
}

pub fn run(a: Args) -> Result<Outcome> {
    let s = setup(&a)?;
    check_size(&s)?;
    check_files(&a)?;
    let profile = track(&a, &s)?;
    let riders = riders(&a, &s)?;
    if let Some(dir) = &a.out {
        hysfit::io::create_dir(dir)?;
    }
    let rides = ride_all(&a, &s, &profile, &riders)?;
    for r in rides.iter().filter(|r| !(r.record.energy_residual.abs() <= ENERGY_RESIDUAL_WARN)) {
        eprintln!(
            "hysfit: warning: {}: the energy balance is off by {:.2} % of the work done (above {} %): the integrator ([integrator] method, rtol) is too coarse for this ride",
            r.label,
            100.0 * r.record.energy_residual,
            100.0 * ENERGY_RESIDUAL_WARN
        );
    }
    let json = summary_json(&rides);
    if let Some(dir) = &a.out {
        hysfit::io::write_output(&dir.join("summary.json"), serde_json::to_string_pretty(&json)?.as_bytes())?;
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print_tables(&rides, s.duration, &s.speed);
    }
    Ok(Outcome::Converged)
}

fn summary_json(rides: &[Ridden]) -> serde_json::Value {
    let one = |r: &Ridden| {
        let (rec, st) = (&r.record, &r.record.summary.stats);
        serde_json::json!({
            "model": rec.model.name(),
            "vehicle": r.label,
            "duration_s": rec.duration_s,
            "distance_m": rec.distance_m,
            "seconds": rec.summary.seconds,
            "rhs_evaluations": st.rhs_evaluations,
            "steps_accepted": st.accepted,
            "steps_rejected": st.rejected,
            "events": st.events,
            "energy_balance_residual": rec.energy_residual,
            "stats": rec.stats,
            "dominant_hz": rec.dominant,
        })
    };
    if rides.len() == 1 {
        one(&rides[0])
    } else {
        serde_json::Value::Array(rides.iter().map(one).collect())
    }
}

fn print_tables(rides: &[Ridden], duration: f64, speed: &SpeedProfile) {
    let r0 = &rides[0].record;
    say!(
        "ride: {duration} s, {:.3} km, speed {}; {} samples per law",
        r0.distance_m / 1e3,
        speed.describe(duration),
        r0.summary.samples
    );
    let w = rides.iter().map(|r| r.label.len() + 2).max().unwrap_or(0).max(22);
    let head: Vec<String> = rides.iter().map(|r| format!("{:>w$}", r.label)).collect();
    let table = |title: &str, channels: &[(&str, f64, &str)]| {
        say!("\n{title} (mean / std)\n  {:<20}{}", "channel", head.join(""));
        for (ch, scale, unit) in channels {
            let cells: Vec<String> = rides
                .iter()
                .map(|r| {
                    let s = r.record.stats[*ch];
                    format!("{:>w$}", format!("{:.4} / {:.4}", s.mean * scale, s.std * scale))
                })
                .collect();
            say!("  {:<20}{}", format!("{ch} ({unit})"), cells.join(""));
        }
    };
    table(
        "Table 1: body and bogies",
        &[("y_C_m", 1e3, "mm"), ("theta_C_rad", 1e3, "mrad"), ("y_1_m", 1e3, "mm"), ("y_2_m", 1e3, "mm")],
    );
    table(
        "Table 2: deflections of the front elements",
        &[("delta_3_m", 1e3, "mm"), ("delta_4_m", 1e3, "mm"), ("delta_7_m", 1e3, "mm"), ("delta_8_m", 1e3, "mm")],
    );
    table("Table 3: forces of the front elements", &[("F_3_N", 1e-3, "kN"), ("F_4_N", 1e-3, "kN"), ("F_7_N", 1e-3, "kN"), ("F_8_N", 1e-3, "kN")]);
    say!("\nTable 4: dominant frequencies (Hz, highest peak first)\n  {:<20}{}", "channel", head.join(""));
    let names: Vec<&String> = r0.dominant.keys().collect();
    for n in names {
        let cells: Vec<String> = rides
            .iter()
            .map(|r| {
                let f: Vec<String> = r.record.dominant[n].iter().map(|x| format!("{x:.2}")).collect();
                format!("{:>w$}", f.join(" "))
            })
            .collect();
        say!("  {:<20}{}", n, cells.join(""));
    }
    say!("\ncost:");
    for r in rides {
        say!(
            "  {:<9} {:.2} s wall, {} steps ({} rejected), {} events, {} RHS evaluations; energy balance residual {:.1e}",
            r.label,
            r.record.summary.seconds,
            r.record.summary.stats.accepted,
            r.record.summary.stats.rejected,
            r.record.summary.stats.events,
            r.record.summary.stats.rhs_evaluations,
            r.record.energy_residual
        );
    }
}
