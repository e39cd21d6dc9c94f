//! The study over N track realisations ([`super::run_ensemble`]): each
//! realisation's rides reduced to what the findings, the tables and the
//! figures need ([`Reduced`]: the findings' margins, the channels' means
//! and σ, the dominant frequencies, the PSD bins shown), summarised over
//! the realisations in realisation order ([`Accumulator`]), so that the
//! rides themselves are dropped and memory does not grow with N; and the
//! tables (mean [95 % CI]) and figures (means, with the PSDs' 95 % bands)
//! drawn from the summaries.

use super::ensemble::ride_scalars;
use super::ensemble_findings::{EnsembleFinding, FindingsEnsemble};
use super::figures::{fig32, psd_figures, psd_shown, stats_figures};
use super::findings::Finding;
use super::ride::{RideRecord, PSD_CHANNELS};
use super::tables::{Table, CHANNEL_TABLES};
use crate::error::{Error, Result};
use crate::hysteresis::ModelKind;
use crate::plot::{Figure, Series};
use crate::signal::ensemble::{Ensemble, Summary};
use std::collections::BTreeMap;

/// The rides of the study: (name in the tables, rides).
const RIDES: [&str; 2] = ["varying", "constant"];

/// One realisation's rides, reduced.
#[derive(Debug, Clone, PartialEq)]
pub struct Reduced {
    /// r, 0-based.
    pub index: usize,
    /// The track seed it rode.
    pub seed: u64,
    /// The laws, in the order ridden.
    pub laws: Vec<ModelKind>,
    /// Its findings ([`super::findings::findings`] of the varying rides).
    pub findings: Vec<Finding>,
    /// `RIDE.LAW.NAME` for every NAME of each ride's
    /// [`super::ensemble::ride_scalars`] (`stats.CHANNEL.mean|std|…`,
    /// `dominant.CHANNEL.1|2|3`, `comfort.CHANNEL.KEY`, …).
    pub scalars: Vec<(String, f64)>,
    /// `RIDE.LAW.CHANNEL`: the PSD's frequencies and densities in the
    /// figures' range (`psd_shown`).
    pub psd: Vec<(String, Vec<f64>, Vec<f64>)>,
}

impl Reduced {
    /// Reduce realisation `index` (track seed `seed`): its findings and its
    /// varying- and constant-speed rides.
    pub fn new(index: usize, seed: u64, findings: &[Finding], varying: &[RideRecord], constant: &[RideRecord]) -> Self {
        let mut scalars = Vec::new();
        let mut psd = Vec::new();
        for (ride, rs) in RIDES.iter().zip([varying, constant]) {
            for r in rs {
                let law = r.model.name();
                scalars.extend(ride_scalars(r).into_iter().map(|(k, v)| (format!("{ride}.{law}.{k}"), v)));
                for (ch, p) in &r.psd {
                    let (f, d): (Vec<f64>, Vec<f64>) = p.freq.iter().zip(&p.density).filter(|(f, _)| psd_shown(**f)).map(|(f, d)| (*f, *d)).unzip();
                    psd.push((format!("{ride}.{law}.{ch}"), f, d));
                }
            }
        }
        Reduced { index, seed, laws: varying.iter().map(|r| r.model).collect(), findings: findings.to_vec(), scalars, psd }
    }
}

/// A PSD over the realisations: its frequencies and each bin's summary.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct PsdBand {
    /// Frequencies (Hz).
    pub freq: Vec<f64>,
    /// Each bin's density over the realisations (unit²/Hz).
    pub bins: Vec<Summary>,
}

/// The summaries of the realisations pushed so far, in realisation order.
#[derive(Debug, Clone, PartialEq)]
pub struct Accumulator {
    track_seed: u64,
    seeds: Vec<u64>,
    laws: Vec<ModelKind>,
    findings: FindingsEnsemble,
    scalars: Ensemble,
    psd: BTreeMap<String, PsdBand>,
}

/// The ensemble part of a [`super::Study`]: N, the seeds and each
/// finding's margin over them.
#[derive(Debug, Clone, PartialEq)]
pub struct StudyEnsemble {
    /// N.
    pub realisations: usize,
    /// The track seed the realisations' seeds derive from (the config's).
    pub track_seed: u64,
    /// Realisation r's track seed, [`super::ensemble::realisation_seed`]`(track_seed, r)`.
    pub seeds: Vec<u64>,
    /// Each finding over the realisations, in [`super::findings::findings`] order.
    pub findings: Vec<EnsembleFinding>,
}

impl Accumulator {
    /// None yet; the realisations' seeds derive from `track_seed`.
    pub fn new(track_seed: u64) -> Self {
        Accumulator { track_seed, seeds: Vec::new(), laws: Vec::new(), findings: FindingsEnsemble::new(), scalars: Ensemble::new(), psd: BTreeMap::new() }
    }

    /// Add the next realisation (0, 1, 2 … in order; an error names the
    /// one expected).
    pub fn push(&mut self, r: Reduced) -> Result<()> {
        if r.index != self.seeds.len() {
            return Err(Error::Input(format!("realisation {} came where realisation {} was expected", r.index, self.seeds.len())));
        }
        self.findings.push(&r.findings)?;
        self.seeds.push(r.seed);
        if self.laws.is_empty() {
            self.laws = r.laws.clone();
        }
        self.scalars.push(r.scalars.iter().map(|(k, v)| (k.as_str(), *v)));
        for (key, f, d) in r.psd {
            let band = self.psd.entry(key).or_insert_with(|| PsdBand { freq: f.clone(), bins: vec![Summary::default(); f.len()] });
            if band.freq != f {
                return Err(Error::Input(format!("realisation {}: PSD frequencies differ from the first realisation's", r.index)));
            }
            band.bins.iter_mut().zip(d).for_each(|(s, x)| s.push(x));
        }
        Ok(())
    }

    /// The number of realisations pushed.
    pub fn realisations(&self) -> usize {
        self.seeds.len()
    }

    /// The summary of a scalar of [`Reduced::scalars`].
    pub fn scalar(&self, name: &str) -> Option<&Summary> {
        self.scalars.get(name)
    }

    /// The PSD band of `RIDE.LAW.CHANNEL`.
    pub fn psd(&self, key: &str) -> Option<&PsdBand> {
        self.psd.get(key)
    }

    /// The findings so far.
    pub fn findings(&self) -> &[EnsembleFinding] {
        self.findings.findings()
    }

    /// N, the seeds and the findings.
    pub fn finish(self) -> StudyEnsemble {
        StudyEnsemble { realisations: self.seeds.len(), track_seed: self.track_seed, findings: self.findings.findings().to_vec(), seeds: self.seeds }
    }
}

/// A cell `mean [low, high]` of a summary scaled by `scale`, with `prec`
/// decimals; the mean alone below two realisations, empty for none.
fn cell(s: Option<&Summary>, scale: f64, prec: usize) -> String {
    s.filter(|s| s.count() > 0).map_or(String::new(), |s| s.show(scale, prec))
}

/// Tables 1–4 over the realisations: each cell the mean [95 % CI].
pub fn tables(acc: &Accumulator) -> Vec<Table> {
    let n = acc.realisations();
    let laws = &acc.laws;
    let mut out = Vec::new();
    for (stem, title, chans) in &CHANNEL_TABLES {
        let header = super::tables::channel_header(chans);
        let mut rows = Vec::new();
        for ride in RIDES {
            for m in laws {
                let mut row = vec![ride.to_string(), m.name().to_string()];
                for (c, s, _, _) in chans {
                    for k in ["mean", "std"] {
                        row.push(cell(acc.scalar(&format!("{ride}.{}.stats.{c}.{k}", m.name())), *s, 5));
                    }
                }
                rows.push(row);
            }
        }
        out.push(Table {
            stem: stem.to_string(),
            title: format!("{title}: mean and standard deviation, mean [95 % CI] over {n} track realisations"),
            header,
            rows,
        });
    }
    let mut header = vec!["ride".to_string(), "law".to_string()];
    for c in PSD_CHANNELS {
        let base = c.rsplit_once('_').map_or(c, |x| x.0);
        for k in 1..=3 {
            header.push(format!("{base}_f{k}_hz"));
        }
    }
    let mut rows = Vec::new();
    for ride in RIDES {
        for m in laws {
            let mut row = vec![ride.to_string(), m.name().to_string()];
            for c in PSD_CHANNELS {
                for k in 1..=3 {
                    row.push(cell(acc.scalar(&format!("{ride}.{}.dominant.{c}.{k}", m.name())), 1.0, 3));
                }
            }
            rows.push(row);
        }
    }
    out.push(Table {
        stem: "table4_dominant".into(),
        title: format!("Table 4: dominant frequencies (Hz), highest peak first, mean [95 % CI] over {n} track realisations"),
        header,
        rows,
    });
    if laws.first().is_some_and(|m| acc.scalar(&format!("varying.{}.comfort.a_body_centre_mps2.sperling_wz", m.name())).is_some()) {
        let value = |ride: &str, m: ModelKind, ch: &str, key: &str| cell(acc.scalar(&format!("{ride}.{}.comfort.{ch}.{key}", m.name())), 1.0, 4);
        out.push(super::tables::comfort_table(laws, &value, &format!(", mean [95 % CI] over {n} track realisations")));
    }
    out
}

/// Replace the PSD figures (29–31) and the bar figures (26–28, 32) of
/// `figures` by their versions over the realisations: the mean of each
/// law, and for the PSDs the 95 % band of the mean as two dotted lines of
/// the law's colour (the plot's palette has five colours after black, so
/// series k and k + 5 share one: the five means, then the five lower and
/// the five upper edges, unlabelled).
pub fn band_figures(acc: &Accumulator, figures: &mut [Figure], vl: &str, v_const: f64) {
    let n = acc.realisations();
    let laws = &acc.laws;
    let mean = |key: String| acc.scalar(&key).map_or(f64::NAN, |s| s.mean());
    let lines = |ride: &str, ch: &str| -> Vec<Series> {
        let bands: Vec<(ModelKind, &PsdBand)> = laws.iter().filter_map(|&m| acc.psd(&format!("{ride}.{}.{ch}", m.name())).map(|b| (m, b))).collect();
        let mut means = Vec::new();
        let (mut lows, mut highs) = (Vec::new(), Vec::new());
        for (m, b) in bands {
            let ci: Vec<(f64, f64)> = b.bins.iter().map(|s| s.ci95().unwrap_or((s.mean(), s.mean()))).collect();
            means.push(Series { label: m.name().into(), x: b.freq.clone(), y: b.bins.iter().map(Summary::mean).collect(), ..Default::default() });
            lows.push(Series { x: b.freq.clone(), y: ci.iter().map(|c| c.0).collect(), scatter: true, ..Default::default() });
            highs.push(Series { x: b.freq.clone(), y: ci.iter().map(|c| c.1).collect(), scatter: true, ..Default::default() });
        }
        means.into_iter().chain(lows).chain(highs).collect()
    };
    let note = format!(" Mean over {n} track realisations; dotted: the 95 % interval of the mean.");
    let mut replaced: Vec<Figure> = psd_figures(&lines, vl, v_const).into_iter().collect();
    let bars_note = format!(" Mean over {n} track realisations.");
    let mut bars = stats_figures(laws, &|m, c| mean(format!("varying.{}.stats.{c}.std", m.name())), vl);
    if figures.iter().any(|f| f.stem == "fig33_comfort") {
        bars.push(super::figures::fig33(laws, &|m, ch, key| mean(format!("varying.{}.comfort.{ch}.{key}", m.name())), vl));
    }
    bars.push(fig32(laws, &|m, c| {
        let f = mean(format!("varying.{}.dominant.{c}.1", m.name()));
        if f.is_finite() { f } else { 0.0 }
    }));
    for f in &mut replaced {
        f.caption.push_str(&note);
    }
    for f in &mut bars {
        f.caption.push_str(&bars_note);
    }
    for new in replaced.into_iter().chain(bars) {
        if let Some(old) = figures.iter_mut().find(|f| f.stem == new.stem) {
            *old = new;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::io::config::Config;
    use crate::study::{run_ensemble, StudyOptions};

    #[test]
    fn a_short_ensemble_summarises_every_realisation() {
        let cfg = Config::paper();
        let o = StudyOptions { duration_s: 20.0, constant_speed_mps: 25.0, loop_rate_hz: 500.0 };
        let s = run_ensemble(&cfg, &o, 3, &|_| {}).unwrap();
        let e = s.ensemble.as_ref().unwrap();
        assert_eq!(e.realisations, 3);
        let want: Vec<u64> = (0..3).map(|r| crate::study::ensemble::realisation_seed(cfg.track.seed, r)).collect();
        assert_eq!(e.seeds, want);
        assert_eq!(e.findings.len(), s.findings.len());
        for (f, r0) in e.findings.iter().zip(&s.findings) {
            assert_eq!((f.number, &f.claim, f.calibration_only), (r0.number, &r0.claim, r0.calibration_only));
            if f.calibration_only {
                assert_eq!(f.margin.std(), 0.0);
            }
            assert!(f.margin.count() <= 3);
        }
        // the tables: mean [low, high] in every cell, same shape as one ride's
        let rows: Vec<(&str, usize)> = s.tables.iter().map(|t| (t.stem.as_str(), t.rows.len())).collect();
        assert_eq!(rows, [("calibration", 8), ("table1_body", 10), ("table2_deflections", 10), ("table3_forces", 10), ("table4_dominant", 10), ("table5_comfort", 10)]);
        // Table 5: three indices of three floor points, each a mean [low, high]
        assert!(s.tables[5].rows.iter().all(|r| r.len() == 11 && r[2..].iter().all(|c| c.contains(" ["))), "{:?}", s.tables[5].rows[0]);
        assert!(s.tables[1].rows.iter().all(|r| r[2..].iter().all(|c| c.contains(" ["))), "{:?}", s.tables[1].rows[0]);
        assert!(s.tables.iter().all(|t| t.rows.iter().all(|r| r.len() == t.header.len())));
        // the PSD figures: five means, then ten unlabelled band edges
        let fig29 = s.figures.iter().find(|f| f.stem == "fig29_psd_yC").unwrap();
        assert_eq!(fig29.panels[0].series.len(), 15);
        assert!(fig29.panels[0].series[5..].iter().all(|x| x.label.is_empty() && x.scatter));
        assert!(fig29.caption.contains("over 3 track realisations"));
        assert_eq!(s.figures.len(), 27);
        let fig33 = s.figures.iter().find(|f| f.stem == "fig33_comfort").unwrap();
        assert!(fig33.caption.contains("over 3 track realisations") && fig33.panels.len() == 3);
    }
}
