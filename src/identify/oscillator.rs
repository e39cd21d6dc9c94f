//! Output-error identification of an oscillator (docs/model.md §9): the
//! mass m, an element law and all its parameters θ from a force input u and
//! the measured displacement y,
//!
//! ```text
//! S(m, θ) = Σᵢ (y_meas,i − y_sim,i(m, θ))²,   m ÿ + F(y, ẏ, z; θ) = u(t).
//! ```
//!
//! Starts come from the data alone, never from published values:
//!
//! 1. **Linear equation error.** ẏ and ÿ by spectral differentiation below
//!    the input's band edge (1.5× the highest frequency carrying 10⁻³ of
//!    the input's peak amplitude) and below the frequency where the output's
//!    amplitude falls to 1 % of its peak (beyond it ÿ = −ω²y is mostly
//!    noise, which would bias m towards 0), then u = m ÿ + c ẏ + k y by non-negative
//!    least squares: m₀, c₀, k₀.
//! 2. **Nonlinear equation error.** The restoring force F = u − m₀ ÿ against
//!    y is a force–displacement record; the record identification
//!    ([`super::identify`], its nested multi-start search) fits the law to
//!    it, and m is re-estimated by least squares on u − F_law = m ÿ.
//! 3. **Output error.** A multi-start search ([`crate::fit::multistart()`])
//!    in a box around that start (m within ×3, k within ×4, α ∈ [0, 1], b up
//!    to 10× the linear fit's, n within ×4, rates within ± three times the
//!    start's largest), each start polished by Levenberg–Marquardt on the
//!    residual with 2 RK4 steps a sample; the best is polished again with
//!    8 (the simulation error falls from 1.0·10⁻⁶ to 6.5·10⁻⁸ m RMS on the
//!    benchmark, [`crate::oscillator`]).
//!
//! A periodic record (`periodic_samples` = N: whole periods in steady
//! state) is averaged over its periods and fitted as one period of the
//! periodic steady state, reached from rest in a fixed number of periods
//! (those the start system needs to settle within 10⁻¹⁰, plus one). A
//! record that is not periodic is simulated from rest. Intervals, AIC/BIC
//! and the agreement of starts are as for records ([`super::uncertainty`]).

use super::force::{identify, IdentifyOptions, Metrics};
use super::shape::{element_from_natural, natural_in, natural_names};
use super::uncertainty::{check_finite, confidence_intervals_with, Estimate};
use super::Record as ForceRecord;
use crate::error::{Error, Result};
use crate::fit::linear_ls::nonnegative_least_squares;
use crate::fit::{lm, multistart, BoxProblem, FitResult, LmOptions, MultiStartOptions, ResidualProblem};
use crate::hysteresis::{Element, Hysteresis, ModelKind};
use crate::oscillator::{Forcing, Oscillator, Record, State, SteadyOptions};
use realfft::num_complex::Complex;
use realfft::RealFftPlanner;
use std::sync::atomic::AtomicU64;

/// RK4 steps a sample in the multi-start search.
pub const SEARCH_SUBSTEPS: usize = 2;
/// RK4 steps a sample in the final polish, the intervals and the reported fit.
pub const FINAL_SUBSTEPS: usize = 8;

/// A best point closer than this (unit coordinates) to an edge of its
/// search box starts a new search around it.
pub const EDGE: f64 = 1e-3;
/// Most search boxes, the first included.
pub const MAX_BOXES: usize = 4;

/// Settings of an oscillator identification.
#[derive(Debug, Clone, PartialEq)]
pub struct OscillatorOptions {
    /// Samples per period of a periodic record in steady state (the record
    /// holds whole periods); None for a record from rest. Default None.
    pub periodic_samples: Option<usize>,
    /// The output-error multi-start search. Default: 12 starts at most in
    /// batches of 4, 3 to agree within 0.1 %, the design in a box of
    /// half-width 0.25 (unit coordinates) around the equation-error start.
    pub search: MultiStartOptions,
    /// Levenberg–Marquardt settings of the final polish. Default:
    /// [`LmOptions::default`] with a finite-difference step of 10⁻⁵.
    pub lm: LmOptions,
    /// Patience of each start's polish in the search, in evaluations per
    /// parameter and one (–): the final polish continues from the best.
    /// Default 20.
    pub search_patience: usize,
    /// Seed of the design (–). Default 2026.
    pub seed: u64,
}

impl Default for OscillatorOptions {
    fn default() -> Self {
        OscillatorOptions {
            periodic_samples: None,
            search: MultiStartOptions { max_starts: 12, radius: Some(0.25), design_per_dim: 24, ..MultiStartOptions::default() },
            lm: LmOptions { fd_step: 1e-5, ..LmOptions::default() },
            search_patience: 20,
            seed: 2026,
        }
    }
}

/// An identified oscillator.
#[derive(Debug, Clone, PartialEq)]
pub struct OscillatorFit {
    /// The identified system.
    pub system: Oscillator,
    /// mass_kg and the law's parameters with 95 % intervals (SI).
    pub params: Vec<Estimate>,
    /// Goodness of fit on the displacement (RMSE in m: `rmse_newton` holds it).
    pub metrics: Metrics,
    /// The simulated displacement on the fitted samples (m): one averaged
    /// period of a periodic record, every sample otherwise.
    pub simulated: Vec<f64>,
    /// The measured displacement it is compared with (m).
    pub measured: Vec<f64>,
    /// The input it was driven by (N).
    pub input: Vec<f64>,
    /// The equation-error start (before the output-error search).
    pub start: Oscillator,
    /// Periods run from rest to the steady state (periodic records).
    pub periods: Option<usize>,
    /// Periods averaged (periodic records).
    pub periods_averaged: Option<usize>,
    /// Noise RMS of one period's displacement from the scatter between
    /// periods (m), when at least two were averaged; the floor of a fit to
    /// one period is this over √(periods averaged).
    pub noise_rms_m: Option<f64>,
    /// Simulations run.
    pub evaluations: u64,
    /// Starts polished by the output-error search.
    pub starts: usize,
    /// Starts whose S agrees with the best.
    pub starts_agreeing: usize,
    /// Whether the final polish met its tolerance inside its search box
    /// (a best still on an edge of its box after [`MAX_BOXES`] is not).
    pub converged: bool,
    /// Search boxes tried: one, and one more around the best each time the
    /// best lay on an edge of its box.
    pub boxes: usize,
}

impl OscillatorFit {
    /// The law.
    pub fn model(&self) -> ModelKind {
        self.system.element.kind()
    }
}

/// The data of a fit: one averaged period, or the whole record.
struct Data {
    force: Vec<f64>,
    y: Vec<f64>,
    rate_hz: f64,
    periodic: bool,
    averaged: Option<usize>,
    noise: Option<f64>,
}

fn prepare(record: &Record, opts: &OscillatorOptions) -> Result<Data> {
    let n = record.len();
    if record.displacement.len() != n {
        return Err(Error::Input("an oscillator identification needs the measured displacement beside the force".into()));
    }
    let Some(p) = opts.periodic_samples else {
        if n < super::MIN_POINTS {
            return Err(Error::Input(format!("{n} samples: at least {} are needed", super::MIN_POINTS)));
        }
        return Ok(Data { force: record.force.clone(), y: record.displacement.clone(), rate_hz: record.rate_hz, periodic: false, averaged: None, noise: None });
    };
    if p < super::MIN_POINTS || n % p != 0 {
        return Err(Error::Input(format!(
            "--periodic-samples {p}: the record's {n} samples must be whole periods of at least {} samples (N divides {n})",
            super::MIN_POINTS
        )));
    }
    let periods = n / p;
    let mean = |x: &[f64]| -> Vec<f64> { (0..p).map(|i| (0..periods).map(|k| x[i + k * p]).sum::<f64>() / periods as f64).collect() };
    let (force, y) = (mean(&record.force), mean(&record.displacement));
    let noise = (periods >= 2).then(|| {
        let ss: f64 = (0..n).map(|i| (record.displacement[i] - y[i % p]).powi(2)).sum();
        (ss / (p * (periods - 1)) as f64).sqrt()
    });
    Ok(Data { force, y, rate_hz: record.rate_hz, periodic: true, averaged: Some(periods), noise })
}

/// The band edge of `u` (Hz): the highest frequency whose amplitude is at
/// least `share` of the largest.
fn band_edge(u: &[f64], rate_hz: f64, share: f64) -> f64 {
    let spec = spectrum(u);
    let peak = spec.iter().skip(1).map(|c| c.norm()).fold(0.0, f64::max);
    let last = spec.iter().enumerate().skip(1).filter(|(_, c)| c.norm() >= share * peak).map(|(j, _)| j).max().unwrap_or(1);
    last as f64 * rate_hz / u.len() as f64
}

fn spectrum(x: &[f64]) -> Vec<Complex<f64>> {
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(x.len());
    let mut input = x.to_vec();
    let mut out = fwd.make_output_vec();
    fwd.process(&mut input, &mut out).expect("lengths come from the plan");
    out
}

/// The first and second derivatives of `x` (one period when `periodic`,
/// else mirrored into one) below `cut_hz`, spectrally.
fn derivatives(x: &[f64], rate_hz: f64, cut_hz: f64, periodic: bool) -> (Vec<f64>, Vec<f64>) {
    let n = x.len();
    let ext: Vec<f64> = if periodic { x.to_vec() } else { x.iter().chain(x.iter().rev()).copied().collect() };
    let m = ext.len();
    let spec = spectrum(&ext);
    let mut planner = RealFftPlanner::<f64>::new();
    let inv = planner.plan_fft_inverse(m);
    let run = |power: i32| {
        let mut s: Vec<Complex<f64>> = spec
            .iter()
            .enumerate()
            .map(|(j, c)| {
                let f = j as f64 * rate_hz / m as f64;
                if f > cut_hz || (m % 2 == 0 && j == m / 2) {
                    return Complex::new(0.0, 0.0);
                }
                let iw = Complex::new(0.0, 2.0 * std::f64::consts::PI * f);
                c * iw.powi(power)
            })
            .collect();
        s[0] = Complex::new(0.0, 0.0);
        let mut out = inv.make_output_vec();
        inv.process(&mut s, &mut out).expect("lengths come from the plan");
        out.truncate(n);
        out.iter_mut().for_each(|v| *v /= m as f64);
        out
    };
    (run(1), run(2))
}

/// The oscillator at θ = (m, natural parameters of `model`), validated.
fn system_at(model: ModelKind, theta: &[f64]) -> Result<Oscillator> {
    Oscillator::new(theta[0], element_from_natural(model, true, &theta[1..])?)
}

/// The displacement of `o` on the fitted samples: the last of `periods`
/// periods from rest for a periodic record, from rest otherwise.
fn run(o: &Oscillator, periodic: bool, forcing: &Forcing, periods: usize) -> Result<Vec<f64>> {
    let r = if periodic { o.after_periods(forcing, periods) } else { o.respond(forcing, State::default()) };
    r.map(|r| r.displacement)
}

/// The output-error problem in the unit box of `bounds`.
struct OeProblem<'a> {
    model: ModelKind,
    data: &'a Data,
    forcing: Forcing,
    periods: usize,
    coords: Coords,
    bounds: Vec<(f64, f64)>,
    start: Vec<f64>,
    scale: f64,
}

/// The search coordinates: θ itself, but each rate (β, γ, φ, ψᵢ, in m⁻ⁿ)
/// as the dimensionless θ Xⁿ (X = the record's largest |y|), so that a
/// change of n does not move the rates' scale out of their box.
#[derive(Clone)]
struct Coords {
    rates: Vec<bool>,
    n_index: Option<usize>,
    x: f64,
}

impl Coords {
    fn new(names: &[&str], x: f64) -> Coords {
        let rates = names.iter().map(|n| matches!(*n, "beta" | "gamma" | "phi") || n.starts_with("psi_")).collect();
        Coords { rates, n_index: names.iter().position(|n| *n == "n"), x: x.max(f64::MIN_POSITIVE) }
    }

    fn xn(&self, s: &[f64]) -> f64 {
        self.n_index.map_or(1.0, |i| self.x.powf(s[i]))
    }

    fn theta(&self, s: &[f64]) -> Vec<f64> {
        let xn = self.xn(s);
        s.iter().zip(&self.rates).map(|(&v, &r)| if r { v / xn } else { v }).collect()
    }

    fn search(&self, theta: &[f64]) -> Vec<f64> {
        let xn = self.xn(theta);
        theta.iter().zip(&self.rates).map(|(&v, &r)| if r { v * xn } else { v }).collect()
    }
}

impl OeProblem<'_> {
    fn theta(&self, u: &[f64]) -> Vec<f64> {
        let s: Vec<f64> = self.bounds.iter().zip(u).map(|(&(lo, hi), &u)| lo + (hi - lo) * u).collect();
        self.coords.theta(&s)
    }

    fn unit(&self, theta: &[f64]) -> Vec<f64> {
        let s = self.coords.search(theta);
        self.bounds.iter().zip(&s).map(|(&(lo, hi), &t)| ((t - lo) / (hi - lo)).clamp(0.0, 1.0)).collect()
    }

    fn system(&self, theta: &[f64]) -> Result<Oscillator> {
        system_at(self.model, theta)
    }

    /// The simulated displacement at physical θ = (m, natural parameters).
    fn simulate(&self, theta: &[f64]) -> Option<Vec<f64>> {
        let o = self.system(theta).ok()?;
        run(&o, self.data.periodic, &self.forcing, self.periods).ok()
    }
}

impl BoxProblem for OeProblem<'_> {
    fn dim(&self) -> usize {
        self.bounds.len()
    }
    fn cost(&self, u: &[f64]) -> f64 {
        self.residuals(u).map_or(4.0, |r| r.iter().map(|x| x * x).sum())
    }
    fn start(&self) -> Vec<f64> {
        self.start.clone()
    }
}

impl ResidualProblem for OeProblem<'_> {
    fn residuals(&self, u: &[f64]) -> Option<Vec<f64>> {
        let y = self.simulate(&self.theta(u))?;
        let r: Vec<f64> = y.iter().zip(&self.data.y).map(|(s, m)| (m - s) * self.scale).collect();
        // a run-away that stayed finite is still worse than no model at all
        r.iter().all(|v| v.is_finite()).then_some(r)
    }
}

/// The search box of the output-error fit around the start s₀ (search
/// coordinates: θ with dimensionless rates, [`Coords`]).
fn search_bounds(names: &[&str], s0: &[f64], c_lin: f64, coords: &Coords) -> Vec<(f64, f64)> {
    let rate_scale = s0.iter().zip(&coords.rates).filter(|(_, &r)| r).map(|(v, _)| v.abs()).fold(1.0, f64::max);
    names
        .iter()
        .zip(s0)
        .map(|(&name, &v)| match name {
            "mass_kg" => (v / 3.0, 3.0 * v),
            "k" => (v / 4.0, 4.0 * v),
            "alpha" => (0.0, 1.0),
            "b" => (0.0, 10.0 * v.max(c_lin).max(f64::MIN_POSITIVE)),
            "n" => ((v / 4.0).max(0.1), (4.0 * v).min(10.0)),
            "x_y" => (v / 10.0, 10.0 * v),
            _ => {
                let w = 3.0 * rate_scale.max(v.abs()).max(f64::MIN_POSITIVE);
                (v - w, v + w)
            }
        })
        .collect()
}

/// The laws `--oscillator --model auto` tries: those with a periodic steady
/// state (not the degrading bwbn).
pub const AUTO_LAWS: [ModelKind; 5] = [ModelKind::Linear, ModelKind::Bilinear, ModelKind::Bw, ModelKind::Ww, ModelKind::Gbw];

/// Identify the oscillator of law `model` from `record` (force and
/// displacement). bwbn is not offered here (its 13 parameters need the
/// nested stages of the record identification and no steady state exists).
/// The laws nested in `model` (bw ⊂ ww ⊂ gbw) are fitted first and their
/// optima are warm starts of its search, as for records.
pub fn identify_oscillator(record: &Record, model: ModelKind, opts: &OscillatorOptions) -> Result<OscillatorFit> {
    if model == ModelKind::Bwbn {
        return Err(Error::Input("--oscillator: the law bwbn is not offered (use linear, bilinear, bw, ww or gbw)".into()));
    }
    let data = prepare(record, opts)?;
    let mut warm: Vec<Oscillator> = Vec::new();
    for &m in super::force::nested_below(model) {
        // a nested law that cannot be fitted only gives no warm start
        match fit_law(&data, m, opts, &warm) {
            Ok(f) => warm.push(f.system),
            Err(Error::NoConvergence { .. }) => {}
            Err(e) => return Err(e),
        }
    }
    fit_law(&data, model, opts, &warm)
}

/// The output-error fit of `model` to prepared data, with the systems of
/// `warm` (laws nested in `model`) as further starts.
fn fit_law(data: &Data, model: ModelKind, opts: &OscillatorOptions, warm: &[Oscillator]) -> Result<OscillatorFit> {
    let n = data.y.len();
    let fs = data.rate_hz;
    // 1. the linear equation error
    // below the input's band edge, and below where the output falls to 1 %
    // of its peak: beyond, ÿ = −ω² y is mostly differentiated noise, which
    // biases m towards 0 (errors in the variables)
    let cut = (1.5 * band_edge(&data.force, fs, 1e-3)).min(band_edge(&data.y, fs, 1e-2));
    let (yd, ydd) = derivatives(&data.y, fs, cut, data.periodic);
    let lin = nonnegative_least_squares(&[&ydd, &yd, &data.y], &data.force)?;
    let (m_lin, c_lin) = (lin.p[0], lin.p[1]);
    if !(m_lin > 0.0) {
        return Err(Error::NoConvergence {
            what: "identification of the oscillator".into(),
            detail: "the linear equation-error fit finds no mass (the input does not excite inertia in the record's band)".into(),
        });
    }
    // 2. the law's equation error on the restoring force (a periodic
    // record twice over, so that z is settled in the second period)
    let reps = if data.periodic { 2 } else { 1 };
    let rep = |x: &[f64]| -> Vec<f64> { (0..reps).flat_map(|_| x.iter().copied()).collect() };
    let start_element = if model == ModelKind::Linear {
        Element::Linear(crate::hysteresis::Linear { k: lin.p[2].max(f64::MIN_POSITIVE), b: c_lin })
    } else {
        let f: Vec<f64> = data.force.iter().zip(&ydd).map(|(u, a)| u - m_lin * a).collect();
        let time: Vec<f64> = (0..n * reps).map(|i| i as f64 / fs).collect();
        let fr = ForceRecord::new(rep(&data.y), rep(&f), Some(time))?;
        identify(&fr, model, &IdentifyOptions::default())?.element
    };
    let m_start = {
        let o = Oscillator::new(m_lin, start_element.clone())?;
        let mut z = Vec::new();
        crate::hysteresis::trace::z_along(&o.element, &rep(&data.y), 0.0, &mut z);
        let z = if z.is_empty() { vec![0.0; n] } else { z[(reps - 1) * n..].to_vec() };
        let rest: Vec<f64> = (0..n).map(|i| data.force[i] - o.element.force(data.y[i], yd[i], z[i])).collect();
        let num: f64 = rest.iter().zip(&ydd).map(|(r, a)| r * a).sum();
        let den: f64 = ydd.iter().map(|a| a * a).sum();
        if num > 0.0 && den > 0.0 { num / den } else { m_lin }
    };
    let start = Oscillator::new(m_start, start_element)?;
    // 3. the output error
    let mut names: Vec<&str> = vec!["mass_kg"];
    names.extend(natural_names(model, true));
    let natural = |o: &Oscillator| -> Option<Vec<f64>> {
        let mut t = vec![o.mass_kg];
        t.extend(natural_in(&o.element, model, true)?);
        Some(t)
    };
    let mut candidates: Vec<Vec<f64>> = vec![natural(&start).expect("a law is nested in itself")];
    candidates.extend(warm.iter().filter_map(natural));
    // the periods from rest to the steady state: those the candidates need
    // to settle within 1e-10, plus one, fixed for the whole search
    let periods = if data.periodic {
        let forcing = Forcing::new(data.force.clone(), fs, true, SEARCH_SUBSTEPS)?;
        let settle = SteadyOptions { tol: 1e-10, max_periods: 50 };
        let mut most = None;
        let mut last_err = None;
        for c in &candidates {
            let Ok(o) = system_at(model, c) else { continue };
            match o.steady_state(&forcing, &settle) {
                Ok(ss) => most = Some(most.unwrap_or(0).max(ss.periods + 1)),
                Err(e) => last_err = Some(e),
            }
        }
        match (most, last_err) {
            (Some(p), _) => p,
            (None, e) => {
                return Err(Error::NoConvergence {
                    what: format!("identification of the oscillator on {model}"),
                    detail: format!(
                        "no start reaches a periodic steady state ({}); fit the record from rest, without --periodic-samples",
                        e.map_or_else(|| "no admissible start".to_string(), |e| e.to_string())
                    ),
                })
            }
        }
    } else {
        1
    };
    let x_max = data.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let coords = Coords::new(&names, x_max);
    let yy: f64 = data.y.iter().map(|v| v * v).sum::<f64>().max(f64::MIN_POSITIVE);
    let count = AtomicU64::new(0);
    let mut centre = {
        let probe = Forcing::new(data.force.clone(), fs, data.periodic, SEARCH_SUBSTEPS)?;
        let cost = |c: &Vec<f64>| -> f64 {
            let Ok(o) = system_at(model, c) else { return f64::INFINITY };
            run(&o, data.periodic, &probe, periods).map_or(f64::INFINITY, |y| y.iter().zip(&data.y).map(|(s, m)| (s - m) * (s - m)).sum())
        };
        let costs: Vec<f64> = candidates.iter().map(cost).collect();
        let best = (0..candidates.len()).min_by(|&a, &b| costs[a].total_cmp(&costs[b])).unwrap_or(0);
        candidates[best].clone()
    };
    let mut boxes = 0;
    let (ms, best, fine, on_edge) = loop {
        boxes += 1;
        let bounds = search_bounds(&names, &coords.search(&centre), c_lin, &coords);
        let problem = |substeps: usize| -> Result<OeProblem> {
            let forcing = Forcing::new(data.force.clone(), fs, data.periodic, substeps)?;
            let mut p = OeProblem {
                model,
                data,
                forcing,
                periods,
                coords: coords.clone(),
                bounds: bounds.clone(),
                start: Vec::new(),
                scale: 1.0 / yy.sqrt(),
            };
            p.start = p.unit(&centre);
            Ok(p)
        };
        let search = problem(SEARCH_SUBSTEPS)?;
        let search_lm = LmOptions { patience: opts.search_patience, ..opts.lm };
        let polish = |u: &[f64], _: Option<lm::Leash>| -> Result<FitResult> { Ok(lm::polish(&search, u, &search_lm, &count)) };
        // the centre first, then the other candidates (in the box), once
        let mut starts = vec![search.start.clone()];
        if boxes == 1 {
            let first = search.start.clone();
            starts.extend(candidates.iter().map(|c| search.unit(c)).filter(|u| *u != first));
        }
        let ms = multistart(&search, &search, &starts, polish, &opts.search, opts.seed)?;
        let fine = problem(FINAL_SUBSTEPS)?;
        let best = lm::polish(&fine, &ms.best.u, &opts.lm, &count);
        // a best on an edge of its box (other than α's and b's physical
        // ones) is not an optimum of the law: search again around it
        let on_edge = best.u.iter().zip(&names).any(|(&u, &n)| !matches!(n, "alpha" | "b") && !(EDGE..=1.0 - EDGE).contains(&u));
        if !on_edge || boxes == MAX_BOXES {
            break (ms, best, fine, on_edge);
        }
        centre = fine.theta(&best.u);
    };
    let theta = fine.theta(&best.u);
    let system = fine.system(&theta)?;
    let simulated = fine.simulate(&theta).ok_or_else(|| Error::NoConvergence {
        what: "identification of the oscillator".into(),
        detail: "the identified system does not run over the record".into(),
    })?;
    let residual: Vec<f64> = data.y.iter().zip(&simulated).map(|(m, s)| m - s).collect();
    let sse: f64 = residual.iter().map(|r| r * r).sum();
    let params = confidence_intervals_with(&names, &theta, &residual, |t| fine.simulate(t), 1e-5, &[], &[])?;
    let metrics = Metrics::new(&data.y, sse, theta.len());
    let evaluations = count.load(std::sync::atomic::Ordering::Relaxed);
    check_finite("identification of the oscillator", params.iter().map(|e| (e.name.as_str(), e.value)).chain([("RMSE", metrics.rmse_newton)]))?;
    Ok(OscillatorFit {
        system,
        params,
        metrics,
        simulated,
        measured: data.y.clone(),
        input: data.force.clone(),
        start,
        periods: data.periodic.then_some(periods),
        periods_averaged: data.averaged,
        noise_rms_m: data.noise,
        evaluations,
        starts: ms.starts,
        starts_agreeing: ms.agreeing,
        converged: (best.converged || ms.best.converged) && !on_edge,
        boxes,
    })
}

/// Identify every law of `models` and pick the smallest BIC; returns the
/// fits and the index of the best.
/// Laws that could not be fitted are skipped with the reason (a law with
/// no periodic steady state on a periodic record); none fitted is an error.
/// Each law's nested laws among those fitted before it are its warm starts.
pub fn identify_oscillator_auto(record: &Record, models: &[ModelKind], opts: &OscillatorOptions) -> Result<AutoFit> {
    if models.contains(&ModelKind::Bwbn) {
        return Err(Error::Input("--oscillator: the law bwbn is not offered (use linear, bilinear, bw, ww or gbw)".into()));
    }
    let data = prepare(record, opts)?;
    let mut fits: Vec<OscillatorFit> = Vec::new();
    let mut skipped = Vec::new();
    for &m in models {
        let mut warm: Vec<Oscillator> = Vec::new();
        for &below in super::force::nested_below(m) {
            match fits.iter().find(|f| f.model() == below) {
                Some(f) => warm.push(f.system.clone()),
                None => match fit_law(&data, below, opts, &warm) {
                    Ok(f) => warm.push(f.system),
                    Err(Error::NoConvergence { .. }) => {}
                    Err(e) => return Err(e),
                },
            }
        }
        let nests = warm.iter().any(|o| natural_in(&o.element, m, true).is_some_and(|t| element_from_natural(m, true, &t).is_ok()));
        if !warm.is_empty() && !nests {
            skipped.push((m, format!("the optima of its nested laws ({}) are not admissible {m} shapes, so {m} cannot start from them; fit it alone with --model {m}", warm.iter().map(|o| o.element.kind().name()).collect::<Vec<_>>().join(", "))));
            continue;
        }
        match fit_law(&data, m, opts, &warm) {
            Ok(f) => fits.push(f),
            Err(e @ Error::NoConvergence { .. }) if models.len() > 1 => skipped.push((m, e.to_string())),
            Err(e) => return Err(e),
        }
    }
    let best = (0..fits.len()).min_by(|&a, &b| fits[a].metrics.bic.total_cmp(&fits[b].metrics.bic)).ok_or_else(|| Error::NoConvergence {
        what: "identification of the oscillator".into(),
        detail: skipped.iter().map(|(m, e)| format!("{m}: {e}")).collect::<Vec<_>>().join("; "),
    })?;
    Ok(AutoFit { fits, best, skipped })
}

/// The fits of several laws.
#[derive(Debug, Clone, PartialEq)]
pub struct AutoFit {
    /// The laws fitted, in the order asked.
    pub fits: Vec<OscillatorFit>,
    /// Index of the smallest BIC in `fits`.
    pub best: usize,
    /// Laws not fitted, with the reason.
    pub skipped: Vec<(ModelKind, String)>,
}

/// The typical largest |y| (m) of the recovery study's records, the X of
/// [`random_system`]'s dimensionless rates.
pub const STUDY_X: f64 = 1.5e-3;

/// A random oscillator of law `model` (linear, bilinear, bw or ww) for
/// recovery studies, seeded: m ~ U[1, 3] kg, k ~ U[5·10⁴, 1.5·10⁵] N/m,
/// α ~ U[0.3, 0.7], b ~ U[5, 20] N s/m; bw and ww n ~ U[1, 2], β Xⁿ ~
/// U[0.5, 2], γ Xⁿ ~ U[−0.3, 0.6] β Xⁿ (saturating, or close to linear at
/// the record's range), ww φ ~ U[−0.5, 0.5] β; bilinear x_y ~ U[0.2, 0.6] X;
/// X = [`STUDY_X`]. Under a 50 N RMS multisine of 5–150 Hz the largest |y|
/// is of the order of X.
pub fn random_system(model: ModelKind, seed: u64) -> Result<Oscillator> {
    use crate::hysteresis::{Bilinear, BoucWen, Linear, WangWen};
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.random::<f64>();
    let (m, k, alpha, b) = (u(1.0, 3.0), u(5e4, 1.5e5), u(0.3, 0.7), u(5.0, 20.0));
    let n = u(1.0, 2.0);
    let beta = u(0.5, 2.0) / STUDY_X.powf(n);
    let gamma = u(-0.3, 0.6) * beta;
    let phi = u(-0.5, 0.5) * beta;
    let x_y = u(0.2, 0.6) * STUDY_X;
    let e = match model {
        ModelKind::Linear => Element::Linear(Linear { k, b }),
        ModelKind::Bilinear => Element::Bilinear(Bilinear { k, alpha, x_y, b }),
        ModelKind::Bw => Element::Bw(BoucWen { k, alpha, n, beta, gamma, a: 1.0, b }),
        ModelKind::Ww => Element::Ww(WangWen { k, alpha, n, beta, gamma, phi, a: 1.0, b }),
        other => return Err(Error::Input(format!("random_system: no distribution for {other} (linear, bilinear, bw or ww)"))),
    };
    Oscillator::new(m, e)
}

/// A synthetic periodic record: `periods` repeats of `system`'s periodic
/// steady state under the one-period `input` (at `rate_hz`, 8 RK4 steps a
/// sample), with white Gaussian noise of RMS `noise_m` (m) on the
/// displacement, seeded. Returns the record and the noise-free period.
pub fn synthetic_periodic_record(
    system: &Oscillator,
    input: &[f64],
    rate_hz: f64,
    periods: usize,
    noise_m: f64,
    seed: u64,
) -> Result<(Record, Vec<f64>)> {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let f = Forcing::new(input.to_vec(), rate_hz, true, FINAL_SUBSTEPS)?;
    let clean = system.steady_state(&f, &SteadyOptions::default())?.response.displacement;
    let normal = Normal::new(0.0, noise_m).map_err(|_| Error::param("noise_m", noise_m, "must be finite and >= 0"))?;
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let p = input.len();
    let n = p * periods.max(1);
    let record = Record {
        rate_hz,
        start_s: 0.0,
        force: (0..n).map(|i| input[i % p]).collect(),
        displacement: (0..n).map(|i| clean[i % p] + normal.sample(&mut rng)).collect(),
    };
    Ok((record, clean))
}
