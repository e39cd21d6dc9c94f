//! Identification from a vehicle's measured response (docs/model.md §7): the
//! vehicle rides the same track in the objective, and the parameters of one
//! element are moved until the simulated channels match the measured ones.
//!
//! The cost is the mean over the measured channels c of the normalised
//! squared error
//!
//! ```text
//! J(θ) = (1/C) Σ_c Σᵢ (y_c,i − ŷ_c,i(θ))² / Σᵢ (y_c,i − ȳ_c)²,
//! ```
//!
//! so every channel counts alike whatever its unit. [`locate`] fits the
//! damage parameters of each element in turn (the others healthy) and ranks
//! the elements by how much of the healthy vehicle's misfit each explains;
//! [`identify_element`] fits one element's parameters and reports 95 %
//! intervals (linearised, on the normalised residuals;
//! [`super::uncertainty`]).
//!
//! The search is the multi-start search of [`crate::fit::multistart()`]
//! ([`response_search`]): the given start (the healthy element, or the
//! screening's linearised change), then the best distinct points of a small
//! Latin hypercube, each polished by Levenberg–Marquardt on the stacked
//! normalised residuals (Jacobian step 10⁻², well above the integrator's
//! noise), stopping when two starts agree within 1 % of the misfit.
//!
//! **Integrator tolerance.** With N samples of white sensor noise of
//! relative size σ, the parameters are fixed to about σ/√N of the signal:
//! 3 % noise on 7 channels × 30 000 samples is 7·10⁻⁵. The simulation's own
//! error must stay well below that, or it biases the estimate beyond its
//! interval; [`RideSetup::for_identification`] therefore rides at
//! rtol ≤ [`IDENTIFY_RTOL`] (10⁻⁷) and atol ≤ 10⁻⁹ m inside identification,
//! whatever the ride's configured tolerance.

use super::uncertainty::{confidence_intervals_with, Estimate};
use crate::calibrate::ParamBound;
use crate::error::{Error, Result};
use crate::fit::{local_search, multistart, BoxProblem, FitOptions, FitResult, LmOptions, MultiStartOptions, ResidualProblem, Solver};
use crate::hysteresis::param::{names as param_names, Free, Search};
use crate::hysteresis::{Element, ElementSpec, Param};
use crate::track::{Profile, SpeedProfile};
use crate::vehicle::channels::{channel_names, channel_values};
use crate::vehicle::excitation::TrackExcitation;
use crate::vehicle::model::simulate;
use crate::vehicle::{SimOptions, Vehicle};
use rayon::prelude::*;

/// Whether a channel of [`channel_names`] is a vehicle response (not the
/// time, a wheel input `u_*`, the speed `v_mps` or the distance `s_m`).
pub fn is_response_channel(name: &str) -> bool {
    name != "time_s" && !name.starts_with("u_") && name != "v_mps" && name != "s_m" && channel_names().iter().any(|c| c == name)
}

/// One measured channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Name as `hysfit simulate` writes it (`y_C_m`, `F_7_N`, …).
    pub name: String,
    /// Index in [`channel_values`].
    index: usize,
    /// Samples (SI).
    pub values: Vec<f64>,
    /// Σ (y − ȳ)².
    ss: f64,
}

/// A measured ride response: channels sampled uniformly from t = 0.
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Sampling rate (Hz).
    pub rate_hz: f64,
    /// Samples per channel.
    pub samples: usize,
    /// The channels.
    pub channels: Vec<Channel>,
}

impl Response {
    /// A validated response: times uniform from 0 (within 10⁻⁶ of a step),
    /// at least 20 samples, each channel a known response channel, finite
    /// and not constant.
    pub fn new(time: &[f64], channels: Vec<(String, Vec<f64>)>) -> Result<Response> {
        let n = time.len();
        if n < super::MIN_POINTS {
            return Err(Error::Input(format!("response has {n} samples: at least {} are needed", super::MIN_POINTS)));
        }
        let dt = time[1] - time[0];
        if !(dt > 0.0) || time[0].abs() > 1e-6 * dt {
            return Err(Error::Input(format!(
                "response time must start at 0 s and increase (first samples {} s, {} s)",
                time[0], time[1]
            )));
        }
        if let Some(i) = (0..n).find(|&i| (time[i] - i as f64 * dt).abs() > 1e-6 * dt.max(1e-3) + 1e-9 * time[i].abs()) {
            return Err(Error::Input(format!(
                "response sample {}: time {} s is off the uniform grid of step {dt} s (expected {} s)",
                i + 1,
                time[i],
                i as f64 * dt
            )));
        }
        if channels.is_empty() {
            return Err(Error::Input("response has no response channel (y_C_m, theta_C_rad, y_1_m, F_7_N, …)".into()));
        }
        let names = channel_names();
        let mut out = Vec::new();
        for (name, values) in channels {
            let index = names.iter().position(|c| *c == name).filter(|_| is_response_channel(&name));
            let Some(index) = index else {
                return Err(Error::Input(format!(
                    "response channel `{name}` is not a vehicle response; allowed: {}",
                    names.iter().filter(|c| is_response_channel(c)).cloned().collect::<Vec<_>>().join(", ")
                )));
            };
            if values.len() != n {
                return Err(Error::Input(format!("response channel `{name}` has {} samples, time has {n}", values.len())));
            }
            if let Some(i) = values.iter().position(|v| !v.is_finite()) {
                return Err(Error::Input(format!("response sample {}: {name} = {} is not finite", i + 1, values[i])));
            }
            let mean = values.iter().sum::<f64>() / n as f64;
            let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
            if !(ss > 0.0) {
                return Err(Error::Input(format!("response channel `{name}` is constant: it carries no information")));
            }
            out.push(Channel { name, index, values, ss });
        }
        Ok(Response { rate_hz: 1.0 / dt, samples: n, channels: out })
    }

    /// Channels stacked into one vector, each divided by √Σ(y − ȳ)² of its
    /// measured channel: the scale on which [`RideSetup::misfit`] counts (its
    /// squared norm over the channel count is the misfit of a residual).
    pub fn normalised(&self, channels: &[Vec<f64>]) -> Vec<f64> {
        self.channels
            .iter()
            .zip(channels)
            .flat_map(|(c, v)| {
                let w = 1.0 / c.ss.sqrt();
                v.iter().map(move |x| x * w)
            })
            .collect()
    }

    /// `a − b` channel by channel, on the [`Response::normalised`] scale.
    pub fn normalised_difference(&self, a: &[Vec<f64>], b: &[Vec<f64>]) -> Vec<f64> {
        let d: Vec<Vec<f64>> = a.iter().zip(b).map(|(a, b)| a.iter().zip(b).map(|(x, y)| x - y).collect()).collect();
        self.normalised(&d)
    }

    /// The measured channels.
    fn measured(&self) -> Vec<Vec<f64>> {
        self.channels.iter().map(|c| c.values.clone()).collect()
    }

    /// Duration covered (s): (samples − 1) / rate.
    pub fn duration_s(&self) -> f64 {
        (self.samples - 1) as f64 / self.rate_hz
    }
}

/// The set-up of the ride the response was measured on (what is ridden,
/// not a result): the healthy vehicle, its track, speed profile and
/// integrator settings.
#[derive(Debug, Clone)]
pub struct RideSetup<'a> {
    /// The healthy vehicle (the config's elements).
    pub vehicle: Vehicle,
    /// The track.
    pub profile: &'a Profile,
    /// The speed profile.
    pub speed: SpeedProfile,
    /// Integrator settings (the output rate is the response's).
    pub opts: SimOptions,
}

/// Largest relative tolerance of the integrator inside identification.
pub const IDENTIFY_RTOL: f64 = 1e-7;
/// Largest absolute tolerance (m) inside identification.
pub const IDENTIFY_ATOL_M: f64 = 1e-9;

/// The multi-start settings of a response fit: the given start, then up to
/// 3 design points (a Latin hypercube of 4 rides per parameter), in
/// batches of 2, stopping when 2 agree within 1 % of the misfit (or 10⁻⁵ of
/// the healthy misfit, the scale of the costs).
pub fn response_search() -> MultiStartOptions {
    MultiStartOptions {
        max_starts: 4,
        batch: 2,
        agree: 2,
        rtol: 1e-2,
        atol: 1e-5,
        design_per_dim: 4,
        min_separation: 0.2,
        radius: Some(0.1),
        unboxed: 0,
        conditional_radius: None,
        leash: None,
    }
}

/// Levenberg–Marquardt settings of a response fit: a Jacobian step of 10⁻²
/// (in the logistic coordinates), far above the integrator's relative
/// error, and at most 30 (d + 1) rides.
pub fn response_lm() -> LmOptions {
    LmOptions { ftol: 1e-10, xtol: 1e-8, patience: 30, fd_step: 1e-2, leash: None }
}

impl<'a> RideSetup<'a> {
    /// The same ride with the integrator tolerances tightened to
    /// [`IDENTIFY_RTOL`] and [`IDENTIFY_ATOL_M`] (see the module docs).
    pub fn for_identification(&self) -> RideSetup<'a> {
        let opts = SimOptions { rtol: self.opts.rtol.min(IDENTIFY_RTOL), atol_m: self.opts.atol_m.min(IDENTIFY_ATOL_M), ..self.opts };
        RideSetup { opts, ..self.clone() }
    }
}

impl RideSetup<'_> {
    /// The simulated channels of `response` with element `index` (0-based)
    /// replaced by `e` (None: the healthy vehicle).
    pub fn channels(&self, response: &Response, replace: Option<(usize, &Element)>) -> Result<Vec<Vec<f64>>> {
        let mut v = self.vehicle.clone();
        if let Some((i, e)) = replace {
            v.elements[i] = e.clone();
        }
        let opts = SimOptions { rate_hz: response.rate_hz, ..self.opts };
        // half a step beyond the last sample, so that floor(T·rate) is exact
        let duration = response.duration_s() + 0.5 / response.rate_hz;
        let mut ex = TrackExcitation::new(self.profile, self.speed, v.params.wheelbase(), duration)?;
        let mut out: Vec<Vec<f64>> = response.channels.iter().map(|_| Vec::with_capacity(response.samples)).collect();
        simulate(&v, &mut ex, duration, &opts, &mut |s| {
            let vals = channel_values(s);
            for (o, c) in out.iter_mut().zip(&response.channels) {
                if o.len() < response.samples {
                    o.push(vals[c.index]);
                }
            }
        })?;
        if out.iter().any(|o| o.len() != response.samples) {
            return Err(Error::NoConvergence { what: "ride".into(), detail: "fewer samples than the response".into() });
        }
        Ok(out)
    }

    /// The hysteretic energy ε (J) element `index` (0-based) dissipates over
    /// the response's duration in vehicle `v`.
    pub fn energy_dissipated(&self, response: &Response, v: &Vehicle, index: usize) -> Result<f64> {
        let opts = SimOptions { rate_hz: response.rate_hz, ..self.opts };
        let duration = response.duration_s() + 0.5 / response.rate_hz;
        let mut ex = TrackExcitation::new(self.profile, self.speed, v.params.wheelbase(), duration)?;
        let mut eps = 0.0;
        simulate(v, &mut ex, duration, &opts, &mut |s| eps = s.eps[index.min(7)])?;
        Ok(eps)
    }

    /// The normalised misfit J of simulated channels against the response.
    pub fn misfit(response: &Response, sim: &[Vec<f64>]) -> f64 {
        let mut j = 0.0;
        for (c, s) in response.channels.iter().zip(sim) {
            j += c.values.iter().zip(s).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / c.ss;
        }
        j / response.channels.len() as f64
    }
}

/// Default damage parameters of a law and their search bounds around a
/// healthy element: k ∈ [k/4, 4k], α ∈ [0, 1], and the law's damage
/// parameter: bilinear x_y ∈ [x_y/10, 10 x_y], ww φ ∈ [−β, β], gbw
/// c ∈ [c/10, 10 c]; linear b ∈ [b/10, 10 b] (b > 0).
pub fn default_free(healthy: &Element) -> Vec<ParamBound> {
    healthy
        .kind()
        .params()
        .iter()
        .filter_map(|l| {
            let rule = match l.free {
                Free::No => return None,
                Free::Yes => l.param.info().search,
                Free::Damage(rule) => rule,
            };
            let s = healthy.get(l.param);
            // a damage parameter searched by a factor cannot move from 0
            if s == 0.0 && matches!(rule, Search::Factor(_) | Search::Viscous) && l.is_damage() {
                return None;
            }
            Some(search_bound(healthy, l.param, rule))
        })
        .collect()
}

/// The bound of `p` around the healthy value under `rule`.
fn search_bound(healthy: &Element, p: Param, rule: Search) -> ParamBound {
    let known = |q: Param| if healthy.kind().has(q) { healthy.get(q) } else { 0.0 };
    let s = healthy.get(p);
    let (min, max) = Param::bounds(rule, s, known(Param::Beta), known(Param::Gamma), known(Param::K));
    ParamBound { name: p, start: s, min, max }
}

/// Search bounds for named parameters of a healthy element, each by its
/// registry rule ([`Param::info`]): k, c, x_y, b, β within a factor 10 (k:
/// 4) of the healthy value, α ∈ [0, 1], n ∈ [n/4, 4n], γ and φ within ± the
/// larger of |β|, |γ|. Unknown names, and A (never searched), are an error.
pub fn free_named(healthy: &Element, names: &[String]) -> Result<Vec<ParamBound>> {
    let m = healthy.kind();
    let allowed: Vec<Param> = m.param_list().into_iter().filter(|p| p.info().search != Search::Held).collect();
    names
        .iter()
        .map(|name| match Param::from_name(name).filter(|p| allowed.contains(p)) {
            Some(p) => Ok(search_bound(healthy, p, p.info().search)),
            None => Err(Error::Input(format!("--free {name}: not a parameter of {m}; allowed: {}", param_names(&allowed)))),
        })
        .collect()
}

/// The fit of one element's parameters to a response.
pub struct ElementProblem<'a> {
    ride: &'a RideSetup<'a>,
    response: &'a Response,
    index: usize,
    base: ElementSpec,
    free: Vec<ParamBound>,
    /// Cost scale 1/J₀ (the healthy misfit), so tolerances are relative.
    scale: f64,
}

impl<'a> ElementProblem<'a> {
    /// Element `index` (0-based), starting from `base` (its law and fixed
    /// parameters), with `free` parameters searched.
    pub fn new(ride: &'a RideSetup<'a>, response: &'a Response, index: usize, base: &Element, free: Vec<ParamBound>) -> Self {
        ElementProblem { ride, response, index, base: ElementSpec::from_element(base), free, scale: 1.0 }
    }

    /// Measure the cost relative to a misfit J₀ (> 0).
    pub fn relative_to(mut self, j0: f64) -> Self {
        if j0 > 0.0 {
            self.scale = 1.0 / j0;
        }
        self
    }

    /// The element with the free parameters set to `theta` (physical).
    pub fn element(&self, theta: &[f64]) -> Result<Element> {
        let mut s = self.base.clone();
        for (b, &v) in self.free.iter().zip(theta) {
            s.set(b.name, v)?;
        }
        s.to_element()
    }

    fn theta(&self, u: &[f64]) -> Vec<f64> {
        self.free.iter().zip(u).map(|(b, &u)| b.from_unit(u)).collect()
    }

    /// Simulated channels at physical parameters θ.
    fn run(&self, theta: &[f64]) -> Result<Vec<Vec<f64>>> {
        let e = self.element(theta)?;
        self.ride.channels(self.response, Some((self.index, &e)))
    }
}

impl ResidualProblem for ElementProblem<'_> {
    /// The stacked normalised residuals, scaled so that their sum of squares
    /// is the cost.
    fn residuals(&self, u: &[f64]) -> Option<Vec<f64>> {
        let sim = self.run(&self.theta(u)).ok()?;
        let w = (self.scale / self.response.channels.len() as f64).sqrt();
        Some(self.response.normalised_difference(&self.response.measured(), &sim).into_iter().map(|r| r * w).collect())
    }
}

impl BoxProblem for ElementProblem<'_> {
    fn dim(&self) -> usize {
        self.free.len()
    }
    fn cost(&self, u: &[f64]) -> f64 {
        match self.run(&self.theta(u)) {
            Ok(sim) => RideSetup::misfit(self.response, &sim) * self.scale,
            // inadmissible or a ride that fails: worse than any real misfit
            Err(_) => 1e6,
        }
    }
    fn start(&self) -> Vec<f64> {
        self.free.iter().map(|b| b.to_unit(b.start)).collect()
    }
}

/// A fit that explains less than this share of the healthy misfit
/// (1 − J/J₀) is warned about (–): one worn element explains most of the
/// difference it makes (90–100 % in the test rides); less than half means
/// the healthy law, the track or the configuration is not the ride's.
pub const MIN_EXPLAINED: f64 = 0.5;

/// A healthy misfit J₀ below this (–, relative to the channels' variance)
/// leaves nothing to explain: the healthy vehicle already fits the
/// response to the integrator's noise (10⁻⁹ on a ride simulated with the
/// same vehicle), and [`MIN_EXPLAINED`] does not apply.
pub const NOTHING_TO_EXPLAIN: f64 = 1e-6;

/// One element identified from a response.
#[derive(Debug, Clone, PartialEq)]
pub struct ElementFit {
    /// Element number (1–8).
    pub element: usize,
    /// The identified element.
    pub identified: Element,
    /// The free parameters with 95 % intervals.
    pub params: Vec<Estimate>,
    /// Misfit J of the identified vehicle.
    pub misfit: f64,
    /// Misfit J of the healthy vehicle.
    pub healthy_misfit: f64,
    /// Rides simulated.
    pub evaluations: u64,
    /// Whether the search met its tolerance.
    pub converged: bool,
    /// Starts of the multi-start search.
    pub starts: usize,
    /// Starts that reached the best misfit (the best included).
    pub starts_agreeing: usize,
}

/// The fit of `fits` with the smallest [`ElementFit::bic`] on `response`
/// (the first of equals); None when there is none.
pub fn best_by_bic(fits: &[ElementFit], response: &Response) -> Option<usize> {
    (0..fits.len()).min_by(|&x, &y| fits[x].bic(response).total_cmp(&fits[y].bic(response)))
}

impl ElementFit {
    /// Bayesian information criterion on the normalised residuals of
    /// `response` (N = samples × channels observations):
    /// N ln J + p ln N, p the free parameters (Schwarz 1978).
    pub fn bic(&self, response: &Response) -> f64 {
        let n_obs = (response.samples * response.channels.len()) as f64;
        n_obs * self.misfit.max(f64::MIN_POSITIVE).ln() + self.params.len() as f64 * n_obs.ln()
    }

    /// An error (not converged) when a parameter value or the misfit is
    /// NaN or infinite: such a result is never reported or written.
    pub fn check_finite(&self) -> Result<()> {
        let values = self.params.iter().map(|e| (e.name.as_str(), e.value));
        super::uncertainty::check_finite(
            &format!("identification of element {}", self.element),
            values.chain([("misfit", self.misfit), ("healthy misfit", self.healthy_misfit)]),
        )
    }

    /// Share of the healthy misfit that this element explains, 1 − J/J₀.
    pub fn explained(&self) -> f64 {
        if self.healthy_misfit > 0.0 {
            1.0 - self.misfit / self.healthy_misfit
        } else {
            0.0
        }
    }
}

/// Fit element `index` (0-based) of the ride to the response: its law and
/// fixed parameters from `base`, the `free` ones searched from their start
/// values by the multi-start search, each start polished by `opts.solver`.
/// The ride is taken at the identification tolerances
/// ([`RideSetup::for_identification`]).
pub fn identify_element(
    ride: &RideSetup,
    response: &Response,
    index: usize,
    base: &Element,
    free: Vec<ParamBound>,
    opts: &FitOptions,
) -> Result<ElementFit> {
    let ride = &ride.for_identification();
    let healthy = ride.channels(response, None)?;
    let free = if free.iter().any(|b| is_energy_rate(b.name)) {
        let mut v = ride.vehicle.clone();
        v.elements[index.min(7)] = base.clone();
        scale_energy_rates(free, ride.energy_dissipated(response, &v, index)?)
    } else {
        free
    };
    fit_element(ride, response, index, base, free, opts, RideSetup::misfit(response, &healthy))
}

/// Whether `p` is a rate per joule of dissipated energy (bwbn's δ's and p).
fn is_energy_rate(p: Param) -> bool {
    p.info().class == crate::hysteresis::param::Class::PerEnergy
}

/// Largest growth of ν or η over the ride that a response fit searches,
/// and the growth its start assumes.
const RIDE_DEGRADATION_MAX: f64 = 20.0;
const RIDE_DEGRADATION_START: f64 = 0.2;

/// The bounds of bwbn's per-energy rates on the scale of the ride: with
/// `energy` (J) the element's ε over the ride, δ ∈ [0, 20/ε] (ν or η grow
/// by up to 20 over the ride) from a start of 0.2/ε (by a fifth), where
/// the rate was searched from 0 within its registry bounds: a start on the
/// bound gives the logistic search no slope to leave it by. Bounds given
/// otherwise, or a rate of a non-zero healthy value, are kept.
fn scale_energy_rates(free: Vec<ParamBound>, energy: f64) -> Vec<ParamBound> {
    if !(energy.is_finite() && energy > 0.0) {
        return free;
    }
    free.into_iter()
        .map(|b| {
            let default = Param::bounds(b.name.info().search, 0.0, 0.0, 0.0, 0.0);
            if is_energy_rate(b.name) && b.start == 0.0 && (b.min, b.max) == default {
                ParamBound { start: RIDE_DEGRADATION_START / energy, min: 0.0, max: RIDE_DEGRADATION_MAX / energy, ..b }
            } else {
                b
            }
        })
        .collect()
}

/// [`identify_element`] with the healthy vehicle's misfit already known.
fn fit_element(
    ride: &RideSetup,
    response: &Response,
    index: usize,
    base: &Element,
    free: Vec<ParamBound>,
    opts: &FitOptions,
    healthy_misfit: f64,
) -> Result<ElementFit> {
    if index >= 8 {
        return Err(Error::param("element", (index + 1) as f64, "must be 1..8"));
    }
    for b in &free {
        b.validate()?;
    }
    let prob = ElementProblem::new(ride, response, index, base, free).relative_to(healthy_misfit);
    let lm = response_lm();
    // Levenberg–Marquardt's Jacobian sees the ride's numerical noise, so it
    // stops short of the minimum (typically 5–15 % above it in J); a
    // Nelder–Mead polish from its end point, which only compares costs,
    // finishes the descent
    let polish = |u: &[f64], _: Option<crate::fit::Leash>| -> Result<FitResult> {
        let r = local_search(&prob, u, opts, &lm)?;
        if opts.solver != Solver::Lm {
            return Ok(r);
        }
        let mut nm = crate::fit::nelder_mead_from(&prob, &r.u, opts)?;
        nm.evaluations += r.evaluations;
        Ok(nm)
    };
    let search = response_search();
    let ms = multistart(&prob, &prob, &[prob.start()], polish, &search, opts.seed)?;
    // the scatter of the agreeing starts' estimates: the optimiser's and the
    // simulation's own error, added to the linearised variance
    let pts: Vec<Vec<f64>> = ms.agreeing_points(&search).iter().map(|u| prob.theta(u)).collect();
    let extra: Vec<f64> = (0..prob.free.len())
        .map(|j| {
            let n = pts.len() as f64;
            if n < 2.0 {
                return 0.0;
            }
            let mean = pts.iter().map(|t| t[j]).sum::<f64>() / n;
            pts.iter().map(|t| (t[j] - mean).powi(2)).sum::<f64>() / (n - 1.0)
        })
        .collect();
    let trusted = ms.trusted();
    let r = ms.best;
    let theta = prob.theta(&r.u);
    let identified = prob.element(&theta)?;
    let sim = prob.run(&theta)?;
    let misfit = RideSetup::misfit(response, &sim);
    // residuals and model on the normalised scale of the misfit
    let residual: Vec<f64> =
        response.normalised(&response.measured()).iter().zip(response.normalised(&sim)).map(|(m, f)| m - f).collect();
    let names: Vec<&str> = prob.free.iter().map(|b| b.name.name()).collect();
    // differences of 1 % of each parameter: the ride's output is a function
    // of θ with numerical noise (adaptive steps, located switches) at the
    // 10⁻⁴ level, which a smaller step would amplify into the Jacobian
    // the integrator's own error at the estimate: the ride again at 100×
    // tighter tolerances; its difference, projected on the parameters, is
    // the bias the integration causes (added to the variance)
    let tight = RideSetup {
        opts: SimOptions { rtol: ride.opts.rtol / 100.0, atol_m: ride.opts.atol_m / 100.0, ..ride.opts },
        ..ride.clone()
    };
    let integration_error: Vec<f64> = match tight.channels(response, Some((index, &identified))) {
        Ok(fine) => response.normalised_difference(&fine, &sim),
        Err(_) => Vec::new(),
    };
    let params = confidence_intervals_with(
        &names,
        &theta,
        &residual,
        |t| prob.run(t).ok().map(|s| response.normalised(&s)),
        1e-2,
        &extra,
        &[integration_error],
    )?;
    Ok(ElementFit {
        element: index + 1,
        identified,
        params,
        misfit,
        healthy_misfit,
        evaluations: r.evaluations,
        // the misfit carries the ride's numerical noise, so a local
        // optimiser's own tolerance is not the test: two starts agreeing
        // within 1 % of the misfit is
        converged: r.converged || trusted,
        starts: ms.starts,
        starts_agreeing: ms.agreeing,
    })
}

/// One element's screening result in [`locate`].
#[derive(Debug, Clone, PartialEq)]
pub struct Screening {
    /// Element number (1–8).
    pub element: usize,
    /// Share of the healthy misfit a linearised change of its damage
    /// parameters would explain (0–1).
    pub predicted: f64,
}

/// What [`locate`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    /// Every element's screening, best first.
    pub screening: Vec<Screening>,
    /// Full fits of the best screened elements, best (lowest misfit) first;
    /// the first is the located element.
    pub fits: Vec<ElementFit>,
}

/// Find the element that differs from the healthy vehicle.
///
/// 1. Screening (sensitivity-based damage localisation, as in finite-element
///    model updating; Friswell & Mottershead 1995, ch. 7): for each element,
///    the sensitivities of the channels to its damage parameters
///    ([`default_free`]) by forward differences (one ride per parameter),
///    and the linear least-squares change that best explains the healthy
///    residual; elements are ranked by the share of misfit it would explain.
/// 2. The `refine` best-ranked elements are fitted in full
///    ([`identify_element`] with `opts`, starting from the linearised
///    change), and ranked by their misfit.
pub fn locate(ride: &RideSetup, response: &Response, refine: usize, opts: &FitOptions) -> Result<Location> {
    locate_with(ride, response, refine, opts, &|_| {})
}

/// [`locate`], calling `on_fit` with each full fit as it finishes (from
/// the worker thread that ran it; the order is not fixed).
pub fn locate_with(
    ride: &RideSetup,
    response: &Response,
    refine: usize,
    opts: &FitOptions,
    on_fit: &(dyn Fn(&ElementFit) + Sync),
) -> Result<Location> {
    let ride = &ride.for_identification();
    let healthy = ride.channels(response, None)?;
    let j0 = RideSetup::misfit(response, &healthy);
    let r0 = response.normalised_difference(&response.measured(), &healthy);
    let rr: f64 = r0.iter().map(|r| r * r).sum();
    let screened: Vec<(Screening, Vec<ParamBound>)> = (0..8)
        .into_par_iter()
        .map(|i| -> Result<(Screening, Vec<ParamBound>)> {
            let base = ride.vehicle.elements[i].clone();
            let free = default_free(&base);
            let prob = ElementProblem::new(ride, response, i, &base, free.clone());
            let theta0: Vec<f64> = free.iter().map(|b| b.start).collect();
            let mut cols = Vec::new();
            let mut steps = Vec::new();
            for (j, b) in free.iter().enumerate() {
                // a step of 5 % of the range, towards the roomier side
                let h = 0.05 * (b.max - b.min) * if b.max - b.start >= b.start - b.min { 1.0 } else { -1.0 };
                let mut t = theta0.clone();
                t[j] += h;
                let col = response.normalised_difference(&prob.run(&t)?, &healthy);
                cols.push(col);
                steps.push(h);
            }
            let p = cols.len();
            let m: nalgebra::DMatrix<f64> = nalgebra::DMatrix::from_fn(p, p, |a, b| cols[a].iter().zip(&cols[b]).map(|(x, y)| x * y).sum());
            let g: nalgebra::DVector<f64> = nalgebra::DVector::from_fn(p, |a, _| cols[a].iter().zip(&r0).map(|(x, y)| x * y).sum());
            let (predicted, start) = match m.clone().svd(true, true).solve(&g, 1e-12 * m.norm()) {
                Ok(x) => {
                    let x: nalgebra::DVector<f64> = x;
                    let explained = if rr > 0.0 { (g.dot(&x) / rr).clamp(0.0, 1.0) } else { 0.0 };
                    let start: Vec<ParamBound> = free
                        .iter()
                        .zip(x.iter().zip(&steps))
                        .map(|(b, (xj, h))| ParamBound { start: (b.start + xj * h).clamp(b.min, b.max), ..b.clone() })
                        .collect();
                    (explained, start)
                }
                Err(_) => (0.0, free),
            };
            Ok((Screening { element: i + 1, predicted }, start))
        })
        .collect::<Result<_>>()?;
    let mut order: Vec<usize> = (0..8).collect();
    order.sort_by(|&a, &b| screened[b].0.predicted.total_cmp(&screened[a].0.predicted));
    let mut fits: Vec<ElementFit> = order
        .iter()
        .take(refine.clamp(1, 8))
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|&i| {
            let base = ride.vehicle.elements[i].clone();
            fit_element(ride, response, i, &base, screened[i].1.clone(), opts, j0).inspect(|f| on_fit(f))
        })
        .collect::<Result<_>>()?;
    fits.sort_by(|a, b| a.misfit.total_cmp(&b.misfit));
    Ok(Location { screening: order.iter().map(|&i| screened[i].0.clone()).collect(), fits })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::{BoucWen, BoucWenBaberNoori};

    #[test]
    fn bwbn_frees_k_alpha_and_its_degradation_on_the_scale_of_the_ride() {
        // default --free of a healthy bwbn element: k, α, δ_ν, δ_η; the
        // rates from their registry bounds [0, 0.01] /J with a start on the
        // bound, rescaled to the element's energy over the ride (here 50 J):
        // [0, 20/50] /J from 0.2/50 /J; given bounds are kept
        let healthy = Element::Bwbn(BoucWenBaberNoori { bw: BoucWen::default(), ..Default::default() });
        let free = default_free(&healthy);
        let names: Vec<Param> = free.iter().map(|b| b.name).collect();
        assert_eq!(names, [Param::K, Param::Alpha, Param::DeltaNu, Param::DeltaEta]);
        let scaled = scale_energy_rates(free.clone(), 50.0);
        for (b, s) in free.iter().zip(&scaled) {
            if is_energy_rate(b.name) {
                assert_eq!((b.start, b.min, b.max), (0.0, 0.0, 1e-2));
                assert_eq!((s.start, s.min, s.max), (0.2 / 50.0, 0.0, 20.0 / 50.0));
            } else {
                assert_eq!(b, s);
            }
        }
        let given = vec![ParamBound { name: Param::DeltaNu, start: 0.0, min: 0.0, max: 1e-3 }];
        assert_eq!(scale_energy_rates(given.clone(), 50.0), given);
        assert_eq!(scale_energy_rates(free.clone(), 0.0), free);
    }
}
