//! `simulate --realisations N [--shard I/K]`: the rides over N track
//! realisations, each reduced to its scalars and summarised in realisation
//! order (`hysfit::study::ensemble`); a shard writes its partial result
//! for `hysfit merge`. Included from simulate.rs.

use super::super::{say, Outcome, ENSEMBLE_FILE, PARTIAL_FILE};
use super::{progress_bar, ride, warn_energy, Args, Rider, Ridden, Setup};
use anyhow::{Context, Result};
use hysfit::hysteresis::ModelKind;
use hysfit::study::ensemble::{ensemble_document, fingerprint, headline_tables, realisation_seed, EnsembleSummary, Partial, Realisation, Shard};
use indicatif::ProgressBar;
use rayon::prelude::*;

/// What defines the ensemble, the same in each of its shards: the
/// vehicles, the ride, the track's quality and seed, N, and the
/// fingerprint of the whole configuration, the vehicles and the
/// integrator's settings.
fn settings(a: &Args, s: &Setup, riders: &[Rider]) -> serde_json::Value {
    let detail = format!("{:?}|{:?}|{:?}|{:?}", s.cfg, riders.iter().map(|r| (&r.label, &r.vehicle)).collect::<Vec<_>>(), s.opts, s.speed);
    serde_json::json!({
        "vehicles": riders.iter().map(|r| r.label.as_str()).collect::<Vec<_>>(),
        "duration_s": s.duration,
        "speed": s.speed.describe(s.duration),
        "rate_hz": s.opts.rate_hz,
        "track_quality": s.cfg.track.quality,
        "track_seed": s.cfg.track.seed,
        "realisations": a.realisations,
        "psd_channels": s.psd_channels,
        "comfort_channels": s.comfort_channels,
        "fingerprint": fingerprint(&detail),
    })
}

/// Realisation r: its track (seed [`realisation_seed`] of the track seed),
/// every vehicle over it (in parallel), reduced to scalars; with
/// --keep-timeseries its files under DIR/realisation_R/.
fn realisation(a: &Args, s: &Setup, riders: &[Rider], r: usize, bar: &ProgressBar) -> Result<Realisation> {
    let seed = realisation_seed(s.cfg.track.seed, r);
    let mut track = s.cfg.track.clone();
    track.seed = seed;
    let profile = track.generate(s.cfg.vehicle.wheelbase(), &s.speed, s.duration)?;
    let dir = a.out.as_ref().filter(|_| a.keep_timeseries).map(|d| d.join(format!("realisation_{r:04}")));
    if let Some(d) = &dir {
        hysfit::io::create_dir(d)?;
    }
    let rides: Vec<Ridden> = riders
        .par_iter()
        .map(|rd| ride(rd, s, &profile, dir.as_deref(), bar))
        .collect::<Result<_>>()
        .with_context(|| format!("realisation {r} (track seed {seed})"))?;
    for rd in &rides {
        warn_energy(&format!("{} (realisation {r})", rd.label), rd.record.energy_residual);
    }
    Ok(Realisation::new(r, seed, &rides.iter().map(|x| (x.label.clone(), &x.record)).collect::<Vec<_>>()))
}

/// The ensemble (or one shard of it): rides a block of realisations at a
/// time, as many as there are threads, and pushes each block in
/// realisation order, so that memory does not grow with N and the result
/// does not depend on the thread count.
pub(super) fn run(a: &Args, s: &Setup, riders: &[Rider]) -> Result<Outcome> {
    let n = a.realisations;
    let shard = a.shard.as_deref().map(Shard::parse).transpose()?;
    let list = shard.unwrap_or_default().realisations(n);
    let reference = riders.iter().find(|r| r.model == ModelKind::Linear).map(|r| r.label.clone());
    let settings = settings(a, s, riders);
    let total = s.duration * (riders.len() * list.len()) as f64;
    let bar = progress_bar(a, total, total >= 60.0);
    let mut summary = EnsembleSummary::new(reference.clone());
    let mut kept = Vec::new();
    for block in list.chunks(rayon::current_num_threads().max(1)) {
        let done: Vec<Result<Realisation>> = block.par_iter().map(|&r| realisation(a, s, riders, r, &bar)).collect();
        for d in done {
            let d = d?;
            if shard.is_some() {
                kept.push(d);
            } else {
                summary.push(&d)?;
            }
        }
    }
    bar.finish_and_clear();
    if let Some(sh) = shard {
        let dir = a.out.as_deref().expect("--shard needs --out (checked)");
        let file = dir.join(PARTIAL_FILE);
        let p = Partial { settings, realisations_total: n, shard: sh, reference, realisations: kept };
        hysfit::io::write_output(&file, p.to_json().as_bytes())?;
        let done: Vec<String> = list.iter().map(|r| r.to_string()).collect();
        if a.json {
            println!("{}", serde_json::json!({"shard": format!("{}/{}", sh.index, sh.count), "realisations": list, "file": file.display().to_string()}));
        } else {
            say!("shard {}/{}: realisations {} of {n} → {} (combine the shards with hysfit merge)", sh.index, sh.count, done.join(", "), file.display());
        }
        return Ok(Outcome::Converged);
    }
    let doc = serde_json::to_string_pretty(&ensemble_document(&settings, &summary))?;
    if let Some(dir) = a.out.as_deref() {
        hysfit::io::write_output(&dir.join(ENSEMBLE_FILE), doc.as_bytes())?;
    }
    if a.json {
        println!("{doc}");
    } else {
        say!("{}", headline_tables(&summary).trim_end());
        if let Some(dir) = a.out.as_deref() {
            say!("\nevery quantity, with its interval and spread: {}", dir.join(ENSEMBLE_FILE).display());
        }
    }
    Ok(Outcome::Converged)
}
