//! Rides over an ensemble of track realisations (docs/model.md §11): each
//! ride is reduced to its named scalar results ([`ride_scalars`]), and
//! those are summarised over the realisations ([`crate::signal::ensemble`]).
//!
//! Realisation r (0-based) rides the track of seed
//! [`realisation_seed`]`(seed, r)`, so the ensemble of N is the first N
//! realisations of every larger one, and a shard I of K ([`Shard`]) rides
//! the realisations r with r mod K = I − 1. Every vehicle of a realisation
//! rides the same track, so a difference between two vehicles (a law
//! against the linear reference) is paired ([`Realisation::paired`]).
//!
//! A [`Realisation`] holds only scalars (a few hundred numbers), so a
//! partial result of a shard is small, and [`EnsembleSummary::push`]
//! reduces realisations in realisation order: the merged shards and the
//! single run push the same values in the same order, and give the same
//! bits.

use super::ride::RideRecord;
use crate::error::{Error, Result};
use crate::signal::ensemble::Ensemble;
use crate::signal::welch::Psd;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

pub use crate::signal::ensemble::realisation_seed;

/// The PSD bands of [`ride_scalars`] (Hz): octaves from 0.5 Hz, and the
/// rest of the band below and above.
pub const PSD_BANDS_HZ: [(f64, f64); 7] =
    [(0.0, 0.5), (0.5, 1.0), (1.0, 2.0), (2.0, 4.0), (4.0, 8.0), (8.0, 16.0), (16.0, f64::INFINITY)];

/// The power of a PSD in [lo, hi) Hz (unit²): the rectangle rule on its
/// bins, as the PSD's total is.
pub fn band_power(p: &Psd, lo: f64, hi: f64) -> f64 {
    let df = if p.freq.len() > 1 { p.freq[1] - p.freq[0] } else { 1.0 };
    p.freq.iter().zip(&p.density).filter(|(f, _)| **f >= lo && **f < hi).map(|(_, d)| d * df).sum()
}

/// The name of a PSD band in [`ride_scalars`]: `0.5-1Hz`, `16-Hz`.
fn band_name(lo: f64, hi: f64) -> String {
    if hi.is_finite() {
        format!("{lo}-{hi}Hz")
    } else {
        format!("{lo}-Hz")
    }
}

/// The scalar results of one ride, named:
///
/// * `stats.CHANNEL.mean|std|rms|min|max` for every channel (SI, the
///   channel's unit);
/// * `psd.CHANNEL.BAND` the power of each PSD channel in each of
///   [`PSD_BANDS_HZ`] (unit²);
/// * `dominant.CHANNEL.1|2|3` the dominant frequencies (Hz), highest peak
///   first;
/// * `comfort.CHANNEL.KEY` each comfort index of each comfort channel (the
///   keys of [`crate::signal::comfort::Comfort`] but the 5 s series);
/// * `energy_balance_residual` (–).
///
/// In name order within each group; non-finite values are left out.
pub fn ride_scalars(r: &RideRecord) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for (ch, s) in &r.stats {
        for (k, v) in [("mean", s.mean), ("std", s.std), ("rms", s.rms), ("min", s.min), ("max", s.max)] {
            out.push((format!("stats.{ch}.{k}"), v));
        }
    }
    for (ch, p) in &r.psd {
        for (lo, hi) in PSD_BANDS_HZ {
            out.push((format!("psd.{ch}.{}", band_name(lo, hi)), band_power(p, lo, hi)));
        }
    }
    for (ch, f) in &r.dominant {
        for (i, v) in f.iter().enumerate() {
            out.push((format!("dominant.{ch}.{}", i + 1), *v));
        }
    }
    for (ch, c) in &r.comfort {
        for (k, v) in c.indices() {
            out.push((format!("comfort.{ch}.{k}"), v));
        }
    }
    out.push(("energy_balance_residual".into(), r.energy_residual));
    out.retain(|(_, v)| v.is_finite());
    out
}

/// Shard I of K (1-based I): the realisations r with r mod K = I − 1.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// I, 1 … K.
    pub index: usize,
    /// K ≥ 1.
    pub count: usize,
}

impl Default for Shard {
    fn default() -> Self {
        Shard { index: 1, count: 1 }
    }
}

impl Shard {
    /// Parse `I/K` (1 ≤ I ≤ K).
    pub fn parse(s: &str) -> Result<Shard> {
        let bad = || Error::Input(format!("--shard {s}: expected I/K with 1 ≤ I ≤ K, e.g. 2/8"));
        let (i, k) = s.split_once('/').ok_or_else(bad)?;
        let (index, count): (usize, usize) = (i.trim().parse().map_err(|_| bad())?, k.trim().parse().map_err(|_| bad())?);
        if !(1..=count).contains(&index) {
            return Err(bad());
        }
        Ok(Shard { index, count })
    }

    /// The realisations of this shard among `n`.
    pub fn realisations(&self, n: usize) -> Vec<usize> {
        (0..n).filter(|r| r % self.count == self.index - 1).collect()
    }
}

/// One realisation's scalars, per vehicle (in the order ridden).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Realisation {
    /// r, 0-based.
    pub index: usize,
    /// The track seed it rode ([`realisation_seed`]).
    pub seed: u64,
    /// (vehicle label, its [`ride_scalars`]).
    pub vehicles: Vec<(String, Vec<(String, f64)>)>,
}

impl Realisation {
    /// The realisation's rides, reduced to scalars.
    pub fn new(index: usize, seed: u64, rides: &[(String, &RideRecord)]) -> Self {
        Realisation { index, seed, vehicles: rides.iter().map(|(l, r)| (l.clone(), ride_scalars(r))).collect() }
    }

    /// Vehicle − `reference` for every scalar both have, for each other
    /// vehicle: (`vehicle-reference`, differences); none without the
    /// reference.
    pub fn paired(&self, reference: &str) -> Vec<(String, Vec<(String, f64)>)> {
        let Some((_, base)) = self.vehicles.iter().find(|(l, _)| l == reference) else { return Vec::new() };
        let base: BTreeMap<&str, f64> = base.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        self.vehicles
            .iter()
            .filter(|(l, _)| l != reference)
            .map(|(l, vals)| {
                let d = vals.iter().filter_map(|(k, v)| base.get(k.as_str()).map(|b| (k.clone(), v - b))).collect();
                (format!("{l}-{reference}"), d)
            })
            .collect()
    }
}

/// The ensemble summaries of every vehicle and of every paired difference
/// against the reference vehicle.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct EnsembleSummary {
    /// The reference of the paired differences (the linear law's label),
    /// if it rode.
    pub reference: Option<String>,
    /// The realisations pushed, in order, and their seeds.
    pub seeds: Vec<u64>,
    /// Per vehicle label.
    pub vehicles: BTreeMap<String, Ensemble>,
    /// Per `vehicle-reference`.
    pub differences: BTreeMap<String, Ensemble>,
}

impl EnsembleSummary {
    /// An empty summary whose differences are against `reference`.
    pub fn new(reference: Option<String>) -> Self {
        EnsembleSummary { reference, ..Default::default() }
    }

    /// Add the next realisation. Realisations must come in order 0, 1, 2 …
    /// (an error names the one expected).
    pub fn push(&mut self, r: &Realisation) -> Result<()> {
        if r.index != self.seeds.len() {
            return Err(Error::Input(format!("realisation {} came where realisation {} was expected", r.index, self.seeds.len())));
        }
        self.seeds.push(r.seed);
        for (label, vals) in &r.vehicles {
            self.vehicles.entry(label.clone()).or_default().push(vals.iter().map(|(k, v)| (k.as_str(), *v)));
        }
        if let Some(reference) = &self.reference {
            for (label, vals) in r.paired(reference) {
                self.differences.entry(label).or_default().push(vals.iter().map(|(k, v)| (k.as_str(), *v)));
            }
        }
        Ok(())
    }

    /// The number of realisations.
    pub fn realisations(&self) -> usize {
        self.seeds.len()
    }

    /// As JSON: `realisations`, `seeds`, `reference`, `vehicles` {label:
    /// {quantity: {mean, ci95, std, min, max, realisations}}} and
    /// `differences` {`label-reference`: …}.
    pub fn to_json(&self) -> serde_json::Value {
        let map = |m: &BTreeMap<String, Ensemble>| serde_json::Value::Object(m.iter().map(|(k, e)| (k.clone(), e.to_json())).collect());
        serde_json::json!({
            "realisations": self.realisations(),
            "seeds": self.seeds,
            "reference": self.reference,
            "vehicles": map(&self.vehicles),
            "differences": map(&self.differences),
        })
    }
}

/// The partial result of one shard (`simulate --shard I/K --out DIR`),
/// which `hysfit merge` combines.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Partial {
    /// What defines the ensemble (the vehicles, the ride, the track, the
    /// number of realisations): every shard of one ensemble has the same.
    pub settings: serde_json::Value,
    /// N, the realisations of the whole ensemble.
    pub realisations_total: usize,
    /// Which shard this is.
    pub shard: Shard,
    /// The reference vehicle of the paired differences.
    pub reference: Option<String>,
    /// This shard's realisations, in order.
    pub realisations: Vec<Realisation>,
}

impl Partial {
    /// Parse a shard's partial result from its JSON text; an error names
    /// `origin`, the line and column, and what was expected.
    pub fn from_json(text: &str, origin: &str) -> Result<Partial> {
        serde_json::from_str(text).map_err(|e| {
            let what: String = e.to_string().chars().map(|c| if c.is_control() { ' ' } else { c }).collect();
            Error::Input(format!(
                "{origin}: line {}, column {}: not a partial ensemble result of `hysfit simulate --shard I/K` ({what})",
                e.line(),
                e.column(),
            ))
        })
    }

    /// The JSON text [`Partial::from_json`] reads (each f64 in its shortest
    /// form that reads back exactly).
    pub fn to_json(&self) -> String {
        serde_json::to_string(self).expect("a partial result holds only finite numbers and strings")
    }
}

/// Combine the partial results of the shards of one ensemble: the same
/// settings and N in each, every realisation 0 … N − 1 exactly once;
/// reduced in realisation order, so the result equals the single run's
/// bit for bit. Errors name the partial (by its position in `parts`, and
/// `origin`) and the problem.
pub fn merge(parts: &[Partial], origin: &[String]) -> Result<(serde_json::Value, EnsembleSummary)> {
    let name = |i: usize| origin.get(i).cloned().unwrap_or_else(|| format!("partial {}", i + 1));
    let first = parts.first().ok_or_else(|| Error::Input("merge: no partial results given".into()))?;
    for (i, p) in parts.iter().enumerate().skip(1) {
        if p.settings != first.settings || p.realisations_total != first.realisations_total || p.reference != first.reference {
            return Err(Error::Input(format!(
                "{}: a shard of a different ensemble than {} (its vehicles, ride, track or number of realisations differ)",
                name(i),
                name(0)
            )));
        }
    }
    let n = first.realisations_total;
    let mut by_index: Vec<Option<(usize, &Realisation)>> = vec![None; n];
    for (i, p) in parts.iter().enumerate() {
        for r in &p.realisations {
            let slot = by_index.get_mut(r.index).ok_or_else(|| {
                Error::Input(format!("{}: realisation {} is beyond the ensemble's {n}", name(i), r.index))
            })?;
            if let Some((j, _)) = slot {
                return Err(Error::Input(format!("{}: realisation {} is also in {}", name(i), r.index, name(*j))));
            }
            *slot = Some((i, r));
        }
    }
    let missing: Vec<String> = by_index.iter().enumerate().filter(|(_, s)| s.is_none()).map(|(r, _)| r.to_string()).take(10).collect();
    if !missing.is_empty() {
        return Err(Error::Input(format!(
            "merge: realisations {} of {n} are in none of the partial results (is a shard missing?)",
            missing.join(", ")
        )));
    }
    let mut summary = EnsembleSummary::new(first.reference.clone());
    for (_, r) in by_index.into_iter().flatten() {
        summary.push(r)?;
    }
    Ok((first.settings.clone(), summary))
}

/// A short fingerprint of a text (FNV-1a, 64 bits, in hex): the settings
/// of an ensemble carry the fingerprint of everything that defines its
/// rides (the configuration, the vehicles, the integrator), so that shards
/// of different ensembles are not merged. Not a cryptographic hash.
pub fn fingerprint(text: &str) -> String {
    let h = text.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3));
    format!("{h:016x}")
}

/// The document of a whole ensemble (`ensemble.json`): its settings and
/// its summary ([`EnsembleSummary::to_json`]); no wall-clock time, so a
/// run and its merged shards write the same bytes.
pub fn ensemble_document(settings: &serde_json::Value, summary: &EnsembleSummary) -> serde_json::Value {
    serde_json::json!({ "settings": settings, "ensemble": summary.to_json() })
}

/// The headline quantities (name in the summary, scale, unit).
const HEADLINE: [(&str, f64, &str); 10] = [
    ("stats.y_C_m.std", 1e3, "mm"),
    ("stats.theta_C_rad.std", 1e3, "mrad"),
    ("stats.y_1_m.std", 1e3, "mm"),
    ("stats.delta_3_m.std", 1e3, "mm"),
    ("stats.F_3_N.std", 1e-3, "kN"),
    ("stats.F_7_N.std", 1e-3, "kN"),
    ("dominant.y_C_m.1", 1.0, "Hz"),
    ("comfort.a_body_centre_mps2.sperling_wz", 1.0, "–"),
    ("comfort.a_body_centre_mps2.iso2631_aw_mps2", 1.0, "m/s²"),
    ("comfort.a_body_centre_mps2.en12299_nmv_vertical", 1.0, "–"),
];

fn cell(s: Option<&crate::signal::ensemble::Summary>, scale: f64) -> String {
    s.map_or("–".into(), |s| s.show(scale, 4))
}

/// The ensemble's tables as text: per vehicle, the mean of the headline
/// quantities with the 95 % t-interval of the mean; then each paired
/// difference from the reference, `*` where significant at 95 % (the
/// interval excludes 0).
pub fn headline_tables(e: &EnsembleSummary) -> String {
    use std::fmt::Write;
    let mut out = String::new();
    let _ = writeln!(out, "ensemble: {} realisations (track seeds {}…); mean [95 % t-interval of the mean]", e.realisations(), e.seeds.first().map_or(String::new(), |s| s.to_string()));
    for (label, ens) in &e.vehicles {
        let _ = writeln!(out, "\n{label}");
        for (q, scale, unit) in HEADLINE {
            if let Some(s) = ens.get(q) {
                let _ = writeln!(out, "  {:<52}{}", format!("{q} ({unit})"), cell(Some(s), scale));
            }
        }
    }
    if e.reference.is_some() {
        for (label, ens) in &e.differences {
            let _ = writeln!(out, "\n{label} (paired on the same tracks; * significant at 95 %)");
            for (q, scale, unit) in HEADLINE {
                if let Some(s) = ens.get(q) {
                    let mark = if s.excludes(0.0) { " *" } else { "" };
                    let _ = writeln!(out, "  {:<52}{}{mark}", format!("{q} ({unit})"), cell(Some(s), scale));
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn psd() -> Psd {
        Psd { freq: (0..100).map(|i| i as f64 * 0.25).collect(), density: vec![2.0; 100] }
    }

    #[test]
    fn the_bands_partition_the_psd() {
        // a flat PSD of 2 unit²/Hz on bins of 0.25 Hz: each band holds 2 ×
        // its width, and the bands sum to the total, exactly
        let p = psd();
        let total: f64 = p.density.iter().map(|d| d * 0.25).sum();
        let sum: f64 = PSD_BANDS_HZ.iter().map(|&(lo, hi)| band_power(&p, lo, hi)).sum();
        assert_eq!(sum, total);
        assert_eq!(band_power(&p, 1.0, 2.0), 2.0);
        assert_eq!(band_name(0.5, 1.0), "0.5-1Hz");
        assert_eq!(band_name(16.0, f64::INFINITY), "16-Hz");
    }

    #[test]
    fn shards_split_the_realisations_once() {
        let n = 10;
        let mut all: Vec<usize> = (1..=3).flat_map(|i| Shard { index: i, count: 3 }.realisations(n)).collect();
        all.sort_unstable();
        assert_eq!(all, (0..n).collect::<Vec<_>>());
        assert_eq!(Shard::parse("2/3").unwrap(), Shard { index: 2, count: 3 });
        for bad in ["0/3", "4/3", "2", "a/b", "1/0"] {
            let e = Shard::parse(bad).unwrap_err().to_string();
            assert!(e.contains(bad) && e.contains("I/K"), "{e}");
        }
    }

    #[test]
    fn differences_are_paired_on_each_realisation() {
        let r = Realisation {
            index: 0,
            seed: 1,
            vehicles: vec![
                ("linear".into(), vec![("a".into(), 1.0), ("b".into(), 2.0)]),
                ("bw".into(), vec![("a".into(), 1.5), ("c".into(), 9.0)]),
            ],
        };
        assert_eq!(r.paired("linear"), vec![("bw-linear".to_string(), vec![("a".to_string(), 0.5)])]);
        assert!(r.paired("gbw").is_empty());
        let mut s = EnsembleSummary::new(Some("linear".into()));
        s.push(&r).unwrap();
        let mut r1 = r.clone();
        r1.index = 1;
        r1.vehicles[1].1[0].1 = 2.5;
        s.push(&r1).unwrap();
        let d = s.differences["bw-linear"].get("a").unwrap();
        assert_eq!((d.count(), d.mean()), (2, 1.0));
        // out of order is refused, naming the one expected
        let e = s.push(&r).unwrap_err().to_string();
        assert!(e.contains("realisation 2 was expected"), "{e}");
    }

    fn realisation(index: usize) -> Realisation {
        let x = (index as f64 * 0.77).sin();
        Realisation {
            index,
            seed: realisation_seed(5, index),
            vehicles: vec![("linear".into(), vec![("a".into(), x)]), ("bw".into(), vec![("a".into(), x * 1.1 + 0.01)])],
        }
    }

    fn partial(shard: Shard, n: usize) -> Partial {
        Partial {
            settings: serde_json::json!({"duration_s": 60.0}),
            realisations_total: n,
            shard,
            reference: Some("linear".into()),
            realisations: shard.realisations(n).into_iter().map(realisation).collect(),
        }
    }

    #[test]
    fn a_partial_reads_back_and_bad_text_is_named() {
        let p = partial(Shard { index: 1, count: 2 }, 4);
        assert_eq!(Partial::from_json(&p.to_json(), "p.json").unwrap(), p);
        let e = Partial::from_json("{\"settings\": 1,\n \"realisations_total\": \"x\"}", "DIR/ensemble_partial.json").unwrap_err().to_string();
        assert!(e.starts_with("DIR/ensemble_partial.json: line 2, column") && e.contains("--shard"), "{e}");
        assert!(!e.contains('\n'));
    }

    #[test]
    fn the_fingerprint_is_fnv1a() {
        // the FNV-1a test vectors (Fowler, Noll & Vo): "" and "a"
        assert_eq!(fingerprint(""), "cbf29ce484222325");
        assert_eq!(fingerprint("a"), "af63dc4c8601ec8c");
    }

    #[test]
    fn merged_shards_equal_the_single_run() {
        let n = 11;
        let mut single = EnsembleSummary::new(Some("linear".into()));
        (0..n).for_each(|r| single.push(&realisation(r)).unwrap());
        // shards given in any order, each read back from its JSON
        let parts: Vec<Partial> = [3, 1, 2]
            .iter()
            .map(|&i| serde_json::from_str(&serde_json::to_string(&partial(Shard { index: i, count: 3 }, n)).unwrap()).unwrap())
            .collect();
        let (settings, merged) = merge(&parts, &[]).unwrap();
        assert_eq!(merged, single);
        let doc = |s: &EnsembleSummary| serde_json::to_string_pretty(&ensemble_document(&settings, s)).unwrap();
        assert_eq!(doc(&merged), doc(&single));
    }

    #[test]
    fn merge_refuses_missing_duplicate_and_foreign_shards() {
        let n = 6;
        let (a, b) = (partial(Shard { index: 1, count: 2 }, n), partial(Shard { index: 2, count: 2 }, n));
        let names = ["A".to_string(), "B".to_string()];
        let e = merge(std::slice::from_ref(&a), &names).unwrap_err().to_string();
        assert!(e.contains("realisations 1, 3, 5 of 6") && e.contains("shard missing"), "{e}");
        let e = merge(&[a.clone(), a.clone()], &names).unwrap_err().to_string();
        assert!(e.contains("B: realisation 0 is also in A"), "{e}");
        let mut c = b.clone();
        c.settings = serde_json::json!({"duration_s": 30.0});
        let e = merge(&[a, c], &names).unwrap_err().to_string();
        assert!(e.starts_with("B: a shard of a different ensemble than A"), "{e}");
        assert!(merge(&[], &[]).is_err());
    }
}
