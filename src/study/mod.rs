//! The paper's study (§4–6) as data: the calibration of the four nonlinear
//! laws, the varying-speed and the constant-speed rides of all five, the
//! figures (paper numbering), Tables 1–4 and the paper's findings
//! (docs/model.md §6) checked against them; and the pieces `hysfit
//! simulate` shares with it (the group laws, one recorded ride).
//!
//! Pure computation on in-memory results: [`run`] reports its progress
//! through a callback and prints nothing; `hysfit reproduce` renders the
//! figures and writes them, the tables and the report.
//!
//! * [`ride`]: one recorded ride ([`record_ride`]) and the finer loop window.
//! * [`findings`](mod@findings): the paper's findings, checked;
//!   [`ensemble_findings`] over track realisations ([`run_ensemble`],
//!   reduced by [`realisations`]).
//! * [`figures`], [`tables`], [`report`]: the study's output as data.

pub mod ensemble;
pub mod ensemble_findings;
pub mod figures;
pub mod findings;
pub mod realisations;
pub mod report;
pub mod ride;
pub mod tables;

pub use figures::{energy_error_panel, energy_panel};
pub use ensemble_findings::{EnsembleFinding, FindingsEnsemble};
pub use findings::{findings, Finding};
pub use report::report_blocks;
pub use ride::{record_ride, Course, LoopWindow, Recording, RideRecord, PSD_CHANNELS, WINDOW_CHANNELS};
pub use tables::Table;

use crate::calibrate::{calibrate_many, CalibrationResult};
use crate::error::{Error, Result};
use crate::hysteresis::{Element, ModelKind};
use crate::io::config::Config;
use crate::io::elements::ElementSet;
use crate::plot::Figure;
use crate::track::SpeedProfile;
use crate::vehicle::{Group, Vehicle};
use ensemble::realisation_seed;
use rayon::prelude::*;
use std::collections::BTreeMap;

/// The calibration of each of `models` (the linear law has none) in both
/// groups, with the config's settings and seeds
/// ([`Config::calibration_seed`]), all of them in parallel; results in the
/// order law by law, group A first.
pub fn calibrate_laws(cfg: &Config, models: &[ModelKind]) -> Result<Vec<CalibrationResult>> {
    let mut jobs = Vec::new();
    for &m in models.iter().filter(|m| **m != ModelKind::Linear) {
        for g in Group::ALL {
            let cal = cfg.calibration(m, g, cfg.solver.objective)?;
            let o = crate::fit::FitOptions { seed: Config::calibration_seed(cfg.solver.seed, m, g), ..cfg.fit_options() };
            jobs.push((cal, o));
        }
    }
    calibrate_many(&jobs, &|_| {}).into_iter().collect()
}

/// The element of every (law, group) of `models`: the linear law is the
/// group's reference element of the config; the others come from `set` (a
/// calibrated set as `hysfit calibrate --out` writes it, with the name of
/// its file for messages) or are calibrated now with the config's
/// settings, all of them in parallel.
pub fn group_laws(
    cfg: &Config,
    models: &[ModelKind],
    set: Option<(&ElementSet, &str)>,
) -> Result<BTreeMap<(ModelKind, Group), Element>> {
    let mut out = BTreeMap::new();
    for g in Group::ALL {
        out.insert((ModelKind::Linear, g), Element::Linear(cfg.group(g)?));
    }
    let needed: Vec<ModelKind> = models.iter().copied().filter(|m| *m != ModelKind::Linear).collect();
    if let Some((set, origin)) = set {
        for &m in &needed {
            for g in Group::ALL {
                let spec = set
                    .get(&g)
                    .and_then(|laws| laws.get(&m))
                    .ok_or_else(|| crate::Error::Input(format!("{origin}: no element [{g}.{m}]")))?;
                out.insert((m, g), spec.to_element()?);
            }
        }
        return Ok(out);
    }
    for r in calibrate_laws(cfg, &needed)? {
        out.insert((r.model, r.group), r.element);
    }
    Ok(out)
}

/// The study's settings besides the configuration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StudyOptions {
    /// Duration of both rides (s), at least [`MIN_DURATION_S`]; `reproduce`
    /// defaults to the config's `[ride] duration_s` (3600 s).
    pub duration_s: f64,
    /// Speed of the constant-speed ride (m/s), > 0; `reproduce` defaults to 25.
    pub constant_speed_mps: f64,
    /// Output rate of the finer loop figures (Hz), used when the integrator
    /// is adaptive (see [`ride::loop_window`]); [`LOOP_RATE_HZ`].
    pub loop_rate_hz: f64,
}

/// Shortest ride of the study (s): the 10 s plotting window in its middle
/// and Welch segments of a few seconds.
pub const MIN_DURATION_S: f64 = 20.0;

/// Output rate of the loop figures (Hz): 5 times the default output rate,
/// so that a loop is drawn with 5 points per 10 ms instead of one (50 a
/// cycle of the bogie–wheel forces' 10 Hz).
pub const LOOP_RATE_HZ: f64 = 500.0;

/// The whole study, as data.
#[derive(Debug, Clone)]
pub struct Study {
    /// Duration of each ride (s).
    pub duration_s: f64,
    /// Speed of the constant-speed ride (m/s).
    pub constant_speed_mps: f64,
    /// The 4 × 2 calibrations (law by law, group A first).
    pub calibration: Vec<CalibrationResult>,
    /// The rides of the config's speed profile, one per law ([`ModelKind::ALL`] order).
    pub varying: Vec<RideRecord>,
    /// The constant-speed rides, same order.
    pub constant: Vec<RideRecord>,
    /// The paper's findings, checked on the calibration and the varying rides.
    pub findings: Vec<Finding>,
    /// Figures 5–32, in the report's order.
    pub figures: Vec<Figure>,
    /// The calibration table and Tables 1–4 (over an ensemble: mean [95 %
    /// CI] over the realisations).
    pub tables: Vec<Table>,
    /// Over N > 1 track realisations ([`run_ensemble`]): the seeds and each
    /// finding's margin over them; None for the single ride of [`run`].
    pub ensemble: Option<realisations::StudyEnsemble>,
}

impl Study {
    /// Whether every calibration converged.
    pub fn converged(&self) -> bool {
        self.calibration.iter().all(|c| c.converged)
    }
}

/// A ride's error, naming the ride.
fn in_ride(m: ModelKind, e: Error) -> Error {
    match e {
        Error::NoConvergence { what, detail } => Error::NoConvergence { what: format!("{m} ride: {what}"), detail },
        Error::Input(msg) => Error::Input(format!("{m} ride: {msg}")),
        e => e,
    }
}

/// The plotting window: 10 s from the middle of a ride of `duration` s.
pub fn plot_window(duration: f64) -> (f64, f64) {
    let w0 = (0.5 * duration - 5.0).max(0.0);
    (w0, w0 + 10.0)
}

/// The rides of one track realisation: the five laws at varying and at
/// constant speed, and (for the figures) the loop windows and the track.
struct Rides {
    varying: Vec<RideRecord>,
    constant: Vec<RideRecord>,
    loops: Vec<Option<LoopWindow>>,
    profile_v: crate::track::Profile,
}

/// What the rides of every realisation share: the calibrated elements, the
/// speed profile and the integrator's settings.
struct Setup<'a> {
    cfg: &'a Config,
    o: &'a StudyOptions,
    elements: BTreeMap<(ModelKind, Group), Element>,
    speed: SpeedProfile,
    opts: crate::vehicle::SimOptions,
}

/// Check the options, calibrate (once: the calibration does not depend on
/// the track) and gather the elements of every law.
fn setup<'a>(cfg: &'a Config, o: &'a StudyOptions, progress: &dyn Fn(&str)) -> Result<(Setup<'a>, Vec<CalibrationResult>)> {
    let duration = o.duration_s;
    if !(duration.is_finite() && duration >= MIN_DURATION_S) {
        return Err(Error::param("duration_s", duration, format!("must be at least {MIN_DURATION_S} s")));
    }
    if !(o.constant_speed_mps.is_finite() && o.constant_speed_mps > 0.0) {
        return Err(Error::param("constant_speed_mps", o.constant_speed_mps, "must be a positive speed in m/s"));
    }
    let speed = cfg.speed();
    speed.validate()?;
    let opts = cfg.sim_options()?;
    progress("calibrating 4 laws × 2 groups");
    let calibration = calibrate_laws(cfg, &ModelKind::NONLINEAR)?;
    let mut elements: BTreeMap<(ModelKind, Group), Element> = BTreeMap::new();
    for g in Group::ALL {
        elements.insert((ModelKind::Linear, g), Element::Linear(cfg.group(g)?));
    }
    for r in &calibration {
        elements.insert((r.model, r.group), r.element.clone());
    }
    Ok((Setup { cfg, o, elements, speed, opts }, calibration))
}

impl Setup<'_> {
    /// Ride the five laws at varying and at constant speed (in parallel)
    /// over the tracks of `track`; with `full` also the plotting window and
    /// the finer loop windows (for the figures).
    fn ride(&self, track: &crate::io::config::TrackCfg, full: bool) -> Result<Rides> {
        let (cfg, duration) = (self.cfg, self.o.duration_s);
        let vehicle = |m: ModelKind| Vehicle { params: cfg.vehicle, elements: std::array::from_fn(|i| self.elements[&(m, Vehicle::group_of(i))].clone()) };
        let constant = SpeedProfile::constant(self.o.constant_speed_mps);
        let wheelbase = cfg.vehicle.wheelbase();
        let profile_v = track.generate(wheelbase, &self.speed, duration)?;
        let profile_c = track.generate(wheelbase, &constant, duration)?;
        let course_v = Course { profile: &profile_v, speed: self.speed, duration_s: duration };
        let course_c = Course { profile: &profile_c, speed: constant, duration_s: duration };
        let window = plot_window(duration);
        // the comfort of the three floor points where the output rate allows it
        let comfort_channels = if self.opts.rate_hz >= crate::signal::comfort::MIN_RATE_HZ {
            crate::vehicle::channels::COMFORT_CHANNELS.map(String::from).to_vec()
        } else {
            Vec::new()
        };
        let recording = Recording { psd_channels: PSD_CHANNELS.iter().map(|s| s.to_string()).collect(), window: full.then_some(window), comfort_channels };
        let (opts, loop_rate) = (&self.opts, self.o.loop_rate_hz);
        let rides: Vec<(RideRecord, RideRecord, Option<LoopWindow>)> = ModelKind::ALL
            .par_iter()
            .map(|&m| -> Result<_> {
                let v = vehicle(m);
                let ride = |c: &Course| record_ride(m, &v, c, opts, &recording, &mut |_| {}).map_err(|e| in_ride(m, e));
                let (varying, steady) = rayon::join(|| ride(&course_v), || ride(&course_c));
                let fine = if full && opts.adaptive { Some(ride::loop_window(&v, &course_v, opts, window, loop_rate).map_err(|e| in_ride(m, e))?) } else { None };
                Ok((varying?, steady?, fine))
            })
            .collect::<Result<_>>()?;
        let mut out = Rides { varying: vec![], constant: vec![], loops: vec![], profile_v };
        for (x, y, z) in rides {
            out.varying.push(x);
            out.constant.push(y);
            out.loops.push(z);
        }
        Ok(out)
    }

    /// The figures of `rides` (and, over an ensemble, their bands).
    fn figures(&self, calibration: &[CalibrationResult], rides: &Rides) -> Result<Vec<Figure>> {
        let data = figures::FigureData {
            cfg: self.cfg,
            calibration,
            varying: &rides.varying,
            constant: &rides.constant,
            loops: &rides.loops,
            profile: &rides.profile_v,
            speed: &self.speed,
            duration_s: self.o.duration_s,
            constant_speed_mps: self.o.constant_speed_mps,
        };
        figures::figures(&data)
    }
}

/// Run the study on `cfg`: calibrate, generate both tracks, ride the five
/// laws at varying and at constant speed (in parallel), check the
/// findings, and assemble figures and tables. `progress` hears each stage
/// as it starts (`"riding 5 laws × 2 rides of 3600 s"`).
pub fn run(cfg: &Config, o: &StudyOptions, progress: &dyn Fn(&str)) -> Result<Study> {
    let (setup, calibration) = setup(cfg, o, progress)?;
    let duration = o.duration_s;
    progress("generating the tracks");
    progress(&format!("riding 5 laws × 2 rides of {duration} s"));
    let rides = setup.ride(&cfg.track, true)?;
    let found = findings(&calibration, &rides.varying);

    progress("drawing the figures");
    let figures = setup.figures(&calibration, &rides)?;
    let tables = tables::tables(&calibration, &rides.varying, &rides.constant);
    Ok(Study {
        duration_s: duration,
        constant_speed_mps: o.constant_speed_mps,
        calibration,
        varying: rides.varying,
        constant: rides.constant,
        findings: found,
        figures,
        tables,
        ensemble: None,
    })
}

/// The study over `n` track realisations (`reproduce --realisations N`):
/// the calibration once; realisation r (0-based) rides the tracks of seed
/// [`realisation_seed`]`(cfg.track.seed, r)`. Each realisation's rides are
/// reduced to the findings' margins, the tables' scalars and the PSDs'
/// bins ([`realisations::Accumulator`]) and dropped, a block of as many
/// realisations as there are threads at a time, pushed in realisation
/// order (the same bits whatever the thread count). The time series, the
/// loops and the track figures, and [`Study::varying`], [`Study::constant`]
/// and [`Study::findings`] (with their evidence), are realisation 0's; the
/// tables are mean [95 % CI]; the PSD figures and the bar figures show the
/// mean over the realisations (the PSDs with their 95 % band).
/// `n` = 1 is [`run`] (the config's own seed).
pub fn run_ensemble(cfg: &Config, o: &StudyOptions, n: usize, progress: &dyn Fn(&str)) -> Result<Study> {
    if n == 0 {
        return Err(Error::Input("realisations: must be at least 1".into()));
    }
    if n == 1 {
        return run(cfg, o, progress);
    }
    let (setup, calibration) = setup(cfg, o, progress)?;
    let duration = o.duration_s;
    progress(&format!("riding 5 laws × 2 rides of {duration} s over {n} track realisations"));
    let mut acc = realisations::Accumulator::new(cfg.track.seed);
    let mut first: Option<(Rides, Vec<Finding>)> = None;
    let all: Vec<usize> = (0..n).collect();
    for block in all.chunks(rayon::current_num_threads().max(1)) {
        let done: Vec<Result<_>> = block
            .par_iter()
            .map(|&r| -> Result<_> {
                let mut track = cfg.track.clone();
                track.seed = realisation_seed(cfg.track.seed, r);
                let rides = setup.ride(&track, r == 0).map_err(|e| in_realisation(r, track.seed, e))?;
                let found = findings(&calibration, &rides.varying);
                let reduced = realisations::Reduced::new(r, track.seed, &found, &rides.varying, &rides.constant);
                Ok((reduced, (r == 0).then_some((rides, found))))
            })
            .collect();
        for d in done {
            let (reduced, keep) = d?;
            acc.push(reduced)?;
            if keep.is_some() {
                first = keep;
            }
        }
    }
    let (rides, found) = first.expect("realisation 0 is ridden");
    progress("drawing the figures");
    let mut figures = setup.figures(&calibration, &rides)?;
    let vl = figures::ride_label(&setup.speed, duration);
    realisations::band_figures(&acc, &mut figures, &vl, o.constant_speed_mps);
    let mut tables = vec![tables::calibration_table(&calibration)];
    tables.extend(realisations::tables(&acc));
    Ok(Study {
        duration_s: duration,
        constant_speed_mps: o.constant_speed_mps,
        calibration,
        varying: rides.varying,
        constant: rides.constant,
        findings: found,
        figures,
        tables,
        ensemble: Some(acc.finish()),
    })
}

/// A realisation's error, naming it and its seed.
fn in_realisation(r: usize, seed: u64, e: Error) -> Error {
    match e {
        Error::Input(msg) => Error::Input(format!("realisation {r} (track seed {seed}): {msg}")),
        Error::NoConvergence { what, detail } => Error::NoConvergence { what: format!("realisation {r} (track seed {seed}): {what}"), detail },
        e => e,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_short_study_gives_every_figure_table_and_finding() {
        let cfg = Config::paper();
        let o = StudyOptions { duration_s: 20.0, constant_speed_mps: 25.0, loop_rate_hz: 500.0 };
        let stages = std::cell::RefCell::new(Vec::new());
        let s = run(&cfg, &o, &|m| stages.borrow_mut().push(m.to_string())).unwrap();
        assert_eq!(stages.borrow().len(), 4, "{:?}", stages.borrow());
        let stems: Vec<&str> = s.figures.iter().map(|f| f.stem.as_str()).collect();
        let mut expected = vec!["fig05_energy", "fig07_speed", "fig09_track_psd", "fig10_excitation"];
        let laws: Vec<String> = ModelKind::ALL
            .iter()
            .flat_map(|&m| {
                let (a, b, c) = figures::law_figures(m);
                [format!("fig{a}_{m}_body"), format!("fig{b}_{m}_loops"), format!("fig{c}_{m}_forces")]
            })
            .collect();
        expected.extend(laws.iter().map(String::as_str));
        expected.extend(["fig26_stats_body", "fig27_stats_deflections", "fig28_stats_forces", "fig29_psd_yC", "fig30_psd_F3_F4", "fig31_psd_F7_F8", "fig32_dominant", "fig33_comfort"]);
        assert_eq!(stems, expected);
        // Fig. 5: energy and relative error per group; Fig. 26: mm and mrad apart
        assert_eq!(s.figures[0].panels.len(), 4);
        let fig26 = s.figures.iter().find(|f| f.stem == "fig26_stats_body").unwrap();
        let cats: Vec<usize> = fig26.panels.iter().map(|p| p.bars.as_ref().unwrap().len()).collect();
        assert_eq!(cats, [3, 1]);
        // the loops: titled with law and element, one unlabelled line each,
        // sampled at the loop rate over the 10 s window
        let loops = s.figures.iter().find(|f| f.stem == "fig18_bw_loops").unwrap();
        assert!(loops.title.as_deref().unwrap().contains("Bouc-Wen"));
        assert_eq!(loops.panels[0].title, "Bouc-Wen, element 3 (front left, body–bogie)");
        assert!(loops.panels.iter().all(|p| p.series.len() == 1 && p.series[0].label.is_empty()));
        assert_eq!(loops.panels[0].series[0].x.len(), 5001);
        // tables: the 8 calibrations, 5 laws × 2 rides, three dominant frequencies each
        let rows: Vec<(&str, usize)> = s.tables.iter().map(|t| (t.stem.as_str(), t.rows.len())).collect();
        assert_eq!(
            rows,
            [("calibration", 8), ("table1_body", 10), ("table2_deflections", 10), ("table3_forces", 10), ("table4_dominant", 10), ("table5_comfort", 10)]
        );
        assert!(s.tables.iter().all(|t| t.rows.iter().all(|r| r.len() == t.header.len())));
        assert_eq!(s.tables[4].header.len(), 2 + 3 * PSD_CHANNELS.len());
        for n in 1..=5 {
            assert!(s.findings.iter().any(|f| f.number == n), "finding {n}");
        }
        assert_eq!(s.varying.len(), 5);
        assert!(s.constant.iter().all(|r| r.stats["v_mps"].mean == 25.0));
        // and bad settings are refused before any work
        let short = StudyOptions { duration_s: 19.0, ..o };
        assert!(run(&cfg, &short, &|_| {}).unwrap_err().to_string().contains("at least 20 s"));
    }
}
