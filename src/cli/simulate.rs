//! `hysfit simulate`: the 7-DOF vehicle over an ORE B176 track at varying
//! speed (paper §3–6), for one law or all five; with the ride comfort of
//! the car body's accelerations (Sperling, ISO 2631-1, EN 12299).

use super::say;
use super::{Outcome, UsageError};
use anyhow::{Context, Result};
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::io::config::Config;
use hysfit::io::accel_csv::comfort_series_csv;
use hysfit::io::ride_csv::{dominant_csv, psd_csv, stats_csv, TimeseriesWriter};
use hysfit::signal::comfort::{Comfort, MIN_RATE_HZ, WINDOW_S};
use hysfit::study::{record_ride, Course, Recording, RideRecord};
use hysfit::track::{Profile, SpeedProfile};
use hysfit::vehicle::channels::{Recorder, COMFORT_CHANNELS};
use hysfit::vehicle::excitation::TrackExcitation;
use hysfit::vehicle::{SimOptions, Vehicle};
use indicatif::{ProgressBar, ProgressStyle};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

#[path = "simulate_ensemble.rs"]
mod ensemble;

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
    /// Time-series rate (Hz) of the CSV, the PSDs and the comfort indices
    /// (default: the config's 100 Hz). The series kept for the PSDs and
    /// for comfort may take at most 2 GB (duration × rate × kept channels
    /// × rides × 8 bytes; kept: the PSD channels and the 3 centre-line
    /// body accelerations). Comfort needs at least 60 Hz and a ride of at least
    /// 5 s; below that, or if its series alone would pass the 2 GB, it is
    /// left out with a note on stderr.
    #[arg(long, value_name = "HZ")]
    rate: Option<f64>,
    /// A further channel for the PSD and dominant frequencies (e.g. y_2_m,
    /// a_body_centre_mps2). Repeatable.
    #[arg(long, value_name = "CHANNEL")]
    psd: Vec<String>,
    /// Folder for the outputs: per law, timeseries.csv (every channel,
    /// accelerations a_…_mps2 included), stats.csv, psd.csv, dominant.csv,
    /// comfort.csv (window_start_s, window_end_s, then cc_<channel> per
    /// body acceleration: EN 12299's C_Cz, one line per 5 s window); and
    /// summary.json.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Ride N realisations of the track (seeds derived from the track seed,
    /// --seed or the config's; realisation r is the same in every N) and
    /// report every statistic, PSD band, dominant frequency and comfort
    /// index as its mean over them with the 95 % t-interval of the mean and
    /// the spread; each law's difference from the linear law is paired on
    /// the same tracks. Writes DIR/ensemble.json, not the per-ride files
    /// (see --keep-timeseries). Not with --track or --export-track.
    #[arg(long, default_value_t = 1, value_name = "N")]
    realisations: usize,
    /// Ride only shard I of K of the --realisations (those with r mod K =
    /// I − 1) and write the partial result DIR/ensemble_partial.json (needs
    /// --out); `hysfit merge` combines the shards into the ensemble.json of
    /// the single run, byte for byte (docs/ensembles.md, a Slurm array
    /// script in configs/slurm_ensemble.sh).
    #[arg(long, value_name = "I/K")]
    shard: Option<String>,
    /// With --realisations: also write each realisation's rides (time
    /// series, stats, PSD, dominant frequencies, comfort) to
    /// DIR/realisation_R/LAW/ (needs --out).
    #[arg(long)]
    keep_timeseries: bool,
    /// Print one JSON document on stdout (a summary per law; with
    /// --realisations the ensemble.json) instead of tables; its `comfort` holds, per body acceleration channel,
    /// sperling_wz, iso2631_aw_mps2, iso2631_vdv_mps1_75,
    /// iso2631_crest_factor, en12299_azp95_mps2, en12299_nmv_vertical
    /// (null when comfort is left out).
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
const OUTPUT_FILES: [&str; 8] =
    ["summary.json", "timeseries.csv", "stats.csv", "psd.csv", "dominant.csv", "comfort.csv", super::ENSEMBLE_FILE, super::PARTIAL_FILE];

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
    /// The body accelerations whose comfort is computed: all of
    /// [`COMFORT_CHANNELS`], or none (see `comfort_note`).
    comfort_channels: Vec<String>,
    /// Why comfort is left out, for a note on stderr; None when computed.
    comfort_note: Option<String>,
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
    let comfort_note = comfort_gap(duration, opts.rate_hz);
    let comfort_channels = if comfort_note.is_none() { COMFORT_CHANNELS.map(String::from).to_vec() } else { Vec::new() };
    Ok(Setup { models, cfg, duration, speed, opts, psd_channels, comfort_channels, comfort_note, overrides })
}

/// Why a ride of `duration` s sampled at `rate` Hz gets no comfort indices
/// (a rate below [`MIN_RATE_HZ`], fewer samples than one 5 s window), or
/// None when it gets them.
fn comfort_gap(duration: f64, rate: f64) -> Option<String> {
    if rate < MIN_RATE_HZ {
        return Some(format!(
            "the output rate is {rate} Hz, and Sperling's band up to 30 Hz needs at least {MIN_RATE_HZ} Hz (give --rate {MIN_RATE_HZ} or more)"
        ));
    }
    let samples = (duration * rate).floor() + 1.0;
    let window = (WINDOW_S * rate).round();
    if samples < window {
        return Some(format!("the ride of {duration} s ({samples} samples) is shorter than one {WINDOW_S} s comfort window ({window} samples)"));
    }
    None
}

/// Distinct channels whose series a ride keeps: the PSD channels and the
/// comfort channels.
fn kept_channels(psd: &[String], comfort: &[String]) -> usize {
    let mut all: Vec<&String> = Vec::new();
    for c in psd.iter().chain(comfort) {
        if !all.contains(&c) {
            all.push(c);
        }
    }
    all.len()
}

/// The samples the rides keep (each law, and its healthy comparison when
/// elements are replaced; 8 bytes a sample) within the limits. When the
/// PSD series fit but the comfort series would not, comfort is left out
/// (with a note) rather than the run refused.
fn check_size(s: &mut Setup) -> Result<()> {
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
    let setting = format!("--duration {duration} s at --rate {rate} Hz");
    let per_channel = samples * rides as f64;
    hysfit::limits::check_memory(&setting, "kept samples", per_channel * kept_channels(&s.psd_channels, &[]) as f64, 8.0)?;
    let with_comfort = per_channel * kept_channels(&s.psd_channels, &s.comfort_channels) as f64;
    if !s.comfort_channels.is_empty() && hysfit::limits::check_memory(&setting, "kept samples", with_comfort, 8.0).is_err() {
        s.comfort_note = Some(format!(
            "the series of the {} body accelerations would take the kept samples to {} (at most {})",
            s.comfort_channels.len(),
            hysfit::limits::human_bytes(with_comfort * 8.0),
            hysfit::limits::human_bytes(hysfit::limits::MAX_MEMORY_BYTES)
        ));
        s.comfort_channels.clear();
    }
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
    let recording = Recording { psd_channels: s.psd_channels.clone(), window: None, comfort_channels: s.comfort_channels.clone() };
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
        if let Some((_, first)) = record.comfort.first() {
            let series: Vec<(&str, &[f64])> = record.comfort.iter().map(|(n, c)| (n.as_str(), c.en12299_cc_mps2.as_slice())).collect();
            hysfit::io::write_output(&d.join("comfort.csv"), comfort_series_csv(0.0, first.window_s, &series).as_bytes())?;
        }
    }
    Ok(Ridden { label: r.label.clone(), record })
}

/// Every ride in parallel, under a progress bar (rides of a minute or more,
/// not with --json).
fn ride_all(a: &Args, s: &Setup, profile: &Profile, riders: &[Rider]) -> Result<Vec<Ridden>> {
    let bar = progress_bar(a, s.duration * riders.len() as f64, s.duration >= 60.0);
    let rides: Vec<Result<Ridden>> = riders.par_iter().map(|r| ride(r, s, profile, a.out.as_deref(), &bar)).collect();
    bar.finish_and_clear();
    rides.into_iter().collect()
}

/// The progress bar of `total` simulated seconds of riding, drawn when the
/// run is `long` and not with --json.
fn progress_bar(a: &Args, total: f64, long: bool) -> ProgressBar {
    let bar = ProgressBar::new(total as u64);
    if !a.json && long {
        bar.set_style(
            ProgressStyle::with_template("{spinner} riding [{bar:30}] {pos}/{len} simulated s ({elapsed}, eta {eta})").unwrap(),
        );
    } else {
        bar.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    bar
}

/// Warn on stderr when a ride's energy balance is off by more than
/// [`ENERGY_RESIDUAL_WARN`].
fn warn_energy(label: &str, residual: f64) {
    if !(residual.abs() <= ENERGY_RESIDUAL_WARN) {
        eprintln!(
            "hysfit: warning: {label}: the energy balance is off by {:.2} % of the work done (above {} %): the integrator ([integrator] method, rtol) is too coarse for this ride",
            100.0 * residual,
            100.0 * ENERGY_RESIDUAL_WARN
        );
    }
}

/// The ensemble flags, checked before any work: N ≥ 1, --shard a valid
/// I/K with --out, --keep-timeseries with --out and N > 1, and no measured
/// track (one realisation) in an ensemble.
fn check_ensemble(a: &Args) -> Result<bool> {
    if a.realisations == 0 {
        return Err(UsageError("--realisations 0: must be at least 1".into()).into());
    }
    let ensemble = a.realisations > 1 || a.shard.is_some();
    if let Some(sh) = &a.shard {
        hysfit::study::ensemble::Shard::parse(sh).map_err(|e| UsageError(e.to_string()))?;
        if a.out.is_none() {
            return Err(UsageError(format!("--shard {sh}: needs --out DIR for the partial result (ensemble_partial.json)")).into());
        }
    }
    if a.keep_timeseries && (a.out.is_none() || !ensemble) {
        return Err(UsageError("--keep-timeseries: needs --realisations N (N > 1) and --out DIR".into()).into());
    }
    if ensemble {
        if let Some(t) = &a.track {
            return Err(UsageError(format!("--track {}: a measured track is one realisation; --realisations and --shard need the generated track", t.display())).into());
        }
        if let Some(t) = &a.export_track {
            return Err(UsageError(format!("--export-track {}: an ensemble rides many tracks; export one with a single ride (--seed S)", t.display())).into());
        }
    }
    Ok(ensemble)
}

pub fn run(a: Args) -> Result<Outcome> {
    let ensemble = check_ensemble(&a)?;
    let mut s = setup(&a)?;
    check_size(&mut s)?;
    check_files(&a)?;
    if let Some(why) = &s.comfort_note {
        eprintln!("hysfit: note: no comfort indices: {why}");
    }
    if ensemble {
        let riders = riders(&a, &s)?;
        if let Some(dir) = &a.out {
            hysfit::io::create_dir(dir)?;
        }
        return ensemble::run(&a, &s, &riders);
    }
    let profile = track(&a, &s)?;
    let riders = riders(&a, &s)?;
    if let Some(dir) = &a.out {
        hysfit::io::create_dir(dir)?;
    }
    let rides = ride_all(&a, &s, &profile, &riders)?;
    for r in &rides {
        warn_energy(&r.label, r.record.energy_residual);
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
            "comfort": comfort_json(&rec.comfort),
        })
    };
    if rides.len() == 1 {
        one(&rides[0])
    } else {
        serde_json::Value::Array(rides.iter().map(one).collect())
    }
}

/// The comfort indices by channel (the 5 s series is in comfort.csv), or
/// null when none were computed.
fn comfort_json(comfort: &[(String, Comfort)]) -> serde_json::Value {
    if comfort.is_empty() {
        return serde_json::Value::Null;
    }
    let by_channel = comfort.iter().map(|(name, c)| {
        let v: serde_json::Map<String, serde_json::Value> = c.indices().iter().map(|(k, v)| (k.to_string(), serde_json::json!(v))).collect();
        (name.clone(), serde_json::Value::Object(v))
    });
    serde_json::Value::Object(by_channel.collect())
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
    if !r0.comfort.is_empty() {
        say!("\nRide comfort of the car body (vertical; W_z / a_w (m/s²) / N_MV,z)\n  {:<26}{}", "channel", head.join(""));
        for (n, _) in &r0.comfort {
            let cells: Vec<String> = rides
                .iter()
                .map(|r| match r.record.comfort_of(n) {
                    Some(c) => format!("{:>w$}", format!("{:.2} / {:.3} / {:.2}", c.sperling_wz, c.iso2631_aw_mps2, c.en12299_nmv_vertical)),
                    None => format!("{:>w$}", "-"),
                })
                .collect();
            say!("  {:<26}{}", n, cells.join(""));
        }
        say!("  W_z: Sperling (0.5–30 Hz); a_w: ISO 2631-1, W_k-weighted RMS; N_MV,z = 6 a_ZP95: EN 12299, vertical part (W_b, 5 s windows); per 5 s window in comfort.csv");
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
