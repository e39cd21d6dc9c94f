//! An element identified from the vehicle's force balance: its measured
//! accelerations against the forces of elements whose deflections are
//! measured. No track and no ride in the objective (docs/model.md §7, "the
//! force balance").
//!
//! The equations of motion (docs/model.md §3), M q̈ = −D_qᵀ F, tie every
//! accelerometer of the vehicle to the element forces: an accelerometer c
//! reads a_c = r_cᵀ q̈ (`a_body_rear_left_mps2`: r = (1, −a₁, c₁, 0, …);
//! `a_bogie1_mps2`: ÿ₁; [`floor_accelerations`]), so a force Fᵢ moves it by
//! g_cᵢ Fᵢ with
//!
//! ```text
//! g_cᵢ = −Σⱼ r_cⱼ D_q,ij / Mⱼⱼ.
//! ```
//!
//! The car body is held by elements 1–4 only, so its accelerometers see
//! those four; a bogie's vertical accelerometer sees its two body–bogie and
//! its two bogie–wheel elements. The forces need the deflections: δ₁…δ₄
//! are the measured body and bogie motion (δᵢ = D_q,i q) or deflection
//! transducers (`delta_i_m`); δ₅…δ₈ involve the rail under the wheel, so
//! they must be measured (`delta_5_m` …). The rails themselves appear
//! nowhere: a track measured with error cannot bias this (it is the
//! restoring-force method of Masri & Caughey, 1979, on the vehicle's
//! substructures). An accelerometer is used when every element it sees has
//! its deflection.
//!
//! The misfit is the response's (docs/model.md §7), over the accelerometers:
//!
//! ```text
//! J = (1/C) Σ_c w_c Σₜ (a_c(t) − Σᵢ g_cᵢ Fᵢ(t))²,   w_c = 1/Σₜ (a_c − ā_c)².
//! ```
//!
//! With the other elements healthy, J depends on element i through its
//! force alone, and at each sample it is a quadratic in Fᵢ(t). Its
//! minimiser is the force the accelerations measure,
//!
//! ```text
//! Fᵢ*(t) = Fᵢʰ(t) + Σ_c w_c g_cᵢ ρ_c(t) / Σ_c w_c g_cᵢ²
//! ```
//!
//! (ρ_c the residual of the healthy vehicle, Fᵢʰ the healthy element's
//! force along δᵢ), and J(θ) = J* + (Σ_c w_c g_cᵢ²/C) Σₜ (Fᵢ(θ; t) −
//! Fᵢ*(t))². So fitting element i's law to the record (δᵢ, Fᵢ*) by least
//! squares is the fit of the accelerations, and the record identification
//! of [`super::force`] gives its law, parameters and 95 % intervals. The
//! element that explains the most of the healthy misfit J₀ is located.
//!
//! **Sensor noise on δ.** A hysteretic law driven along a noisy deflection
//! reverses at every sample, and those small loops bias the force it
//! predicts (a 3 % noise biased k by −12 % in the README's case). The
//! deflections (and measured rates) can therefore be low-passed first,
//! zero phase ([`crate::signal::filter::zero_phase_lowpass`]), at a cut-off
//! above the band of the suspension's motion.
//!
//! **Intervals.** The record fit's linearised intervals see the residual,
//! not the errors of the laws' paths, which bias the parameters without
//! showing as scatter. Three are estimated and their least-squares images
//! added to the variances (`ForceBalance::widened`): every law runs along
//! δ linear between samples, missing the turning points between them (the
//! fitted element's own, and the healthy elements' as Fᵢ* sees them: the
//! law along a cubic Hermite path against the linear one); and, after a
//! low-pass, the noise left on δ (the fitted law along δ plus synthetic
//! noise of the level the filter removed, [`noise_estimate`]).
//! `cargo bench --bench balance_recovery` measures how often the intervals
//! hold the truth.

use super::force::ForceProblem;
use super::report::{identify_record, RecordReport};
use super::response::Response;
use super::shape::{natural_names, natural_of};
use super::uncertainty::{confidence_intervals_with, Estimate};
use super::{Identified, IdentifyOptions, Record};
use crate::error::{Error, Result};
use crate::hysteresis::trace::z_along;
use crate::hysteresis::{Element, Hysteresis, ModelKind};
use crate::signal::filter::zero_phase_lowpass;
use crate::vehicle::channels::ACCEL_CHANNELS;
use crate::vehicle::model::{d_q, floor_accelerations, NE, NQ};
use crate::vehicle::VehicleParams;
use rand::rngs::StdRng;
use rand::SeedableRng;
use rand_distr::{Distribution, Normal};
use rayon::prelude::*;

/// Draws of synthetic deflection noise whose effect widens the intervals
/// ([`ForceBalance::widened`]).
const NOISE_DRAWS: usize = 4;

/// The body and bogie displacement and velocity channels, in q order.
const Q_CHANNELS: [&str; NQ] = ["y_C_m", "theta_C_rad", "phi_C_rad", "y_1_m", "phi_1_rad", "y_2_m", "phi_2_rad"];
const QD_CHANNELS: [&str; NQ] = ["y_C_mps", "theta_C_radps", "phi_C_radps", "y_1_mps", "phi_1_radps", "y_2_mps", "phi_2_radps"];

/// One accelerometer of the response.
#[derive(Debug, Clone, PartialEq)]
struct Accelerometer {
    name: String,
    /// Measured (m/s²).
    values: Vec<f64>,
    /// w = 1/Σ(a − ā)².
    weight: f64,
    /// g_cᵢ: its acceleration per newton of element i.
    gain: [f64; NE],
}

/// The measured signals of the force balance.
#[derive(Debug, Clone, PartialEq)]
pub struct ForceBalance {
    time: Vec<f64>,
    /// δ of each element (m), where known.
    delta: [Option<Vec<f64>>; NE],
    /// δ̇ (m/s) of elements 1–4 when the response has the seven velocity
    /// channels; None: differences of δ ([`Record::delta_dot`]).
    delta_dot: [Option<Vec<f64>>; NE],
    /// The low-pass cut-off (Hz) and the white noise (m, standard
    /// deviation) it removed from each δ: [`noise_estimate`].
    lowpass: Option<(f64, [f64; NE])>,
    /// Without a low-pass: the largest share of a deflection's variance
    /// above half the Nyquist frequency, and its element (0-based).
    high_band: Option<(usize, f64)>,
    accelerometers: Vec<Accelerometer>,
}

/// One element fitted to the force balance.
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceFit {
    /// Element number (1–8).
    pub element: usize,
    /// The record (δᵢ, Fᵢ*) the element was fitted to: its deflection and
    /// the force the accelerations measure.
    pub record: Record,
    /// The record fit of (δᵢ, Fᵢ*): each law asked, the chosen one by BIC.
    pub report: RecordReport,
    /// Misfit J of the accelerations with the chosen fit.
    pub misfit: f64,
    /// Misfit J₀ of the healthy vehicle.
    pub healthy_misfit: f64,
}

impl BalanceFit {
    /// Share of the healthy misfit that this element explains, 1 − J/J₀.
    pub fn explained(&self) -> f64 {
        if self.healthy_misfit > 0.0 {
            1.0 - self.misfit / self.healthy_misfit
        } else {
            0.0
        }
    }
}

/// What [`ForceBalance::locate`] found.
#[derive(Debug, Clone, PartialEq)]
pub struct BalanceReport {
    /// The fitted elements, the most explaining (lowest misfit) first: the
    /// first is the located element.
    pub fits: Vec<BalanceFit>,
}

impl BalanceReport {
    /// The located (or the one asked) element's fit.
    pub fn chosen(&self) -> &BalanceFit {
        &self.fits[0]
    }
}

/// Channel `name` of the response, if measured.
fn channel<'a>(response: &'a Response, name: &str) -> Option<&'a [f64]> {
    response.channels.iter().find(|c| c.name == name).map(|c| c.values.as_slice())
}

/// Row i of D_q applied to the seven channels `names`, or None if one is
/// missing.
fn deflection(response: &Response, names: &[&str; NQ], row: &[f64; NQ]) -> Option<Vec<f64>> {
    let cols: Vec<&[f64]> = names.iter().map(|n| channel(response, n)).collect::<Option<_>>()?;
    Some((0..response.samples).map(|t| (0..NQ).map(|j| row[j] * cols[j][t]).sum()).collect())
}

/// The white noise (m, standard deviation) that low-passing `raw` at
/// `cutoff_hz` removed, `filtered` being the result: the removed power over
/// the share of a white spectrum the filter removes, 1 − 1.026 f_c/f_N
/// (∫₀^∞ df/(1 + (f/f_c)⁸) = 1.026 f_c, f_N the Nyquist frequency). What
/// the deflection itself had above the cut-off counts as noise too, so the
/// estimate errs on the wide side.
pub fn noise_estimate(raw: &[f64], filtered: &[f64], cutoff_hz: f64, rate_hz: f64) -> f64 {
    let removed = raw.iter().zip(filtered).map(|(r, f)| (r - f) * (r - f)).sum::<f64>() / raw.len().max(1) as f64;
    let share = (1.0 - 1.026 * cutoff_hz / (0.5 * rate_hz)).max(0.05);
    (removed / share).sqrt()
}

/// The share of the variance of `x` (sampled at `rate_hz`) above half its
/// Nyquist frequency: what a zero-phase low-pass there removes, over the
/// variance about the mean.
pub fn high_band_share(x: &[f64], rate_hz: f64) -> f64 {
    let low = zero_phase_lowpass(x, rate_hz, 0.25 * rate_hz);
    let mean = x.iter().sum::<f64>() / x.len().max(1) as f64;
    let total: f64 = x.iter().map(|v| (v - mean) * (v - mean)).sum();
    let high: f64 = x.iter().zip(&low).map(|(a, b)| (a - b) * (a - b)).sum();
    if total > 0.0 {
        high / total
    } else {
        0.0
    }
}

/// δ with the turning points of its cubic Hermite interpolant (samples
/// `delta`, rates `rate`, step `dt`) inserted between the samples, and the
/// index of each sample in the result.
pub fn hermite_path(delta: &[f64], rate: &[f64], dt: f64) -> (Vec<f64>, Vec<usize>) {
    let mut out = Vec::with_capacity(delta.len() + delta.len() / 4);
    let mut keep = Vec::with_capacity(delta.len());
    for t in 0..delta.len() {
        keep.push(out.len());
        out.push(delta[t]);
        if t + 1 == delta.len() {
            break;
        }
        let (p0, p1, m0, m1) = (delta[t], delta[t + 1], rate[t] * dt, rate[t + 1] * dt);
        // p(s) = (2s³ − 3s² + 1)p₀ + (s³ − 2s² + s)m₀ + (−2s³ + 3s²)p₁ + (s³ − s²)m₁;
        // p'(s) = a s² + b s + c
        let a = 6.0 * p0 + 3.0 * m0 - 6.0 * p1 + 3.0 * m1;
        let b = -6.0 * p0 - 4.0 * m0 + 6.0 * p1 - 2.0 * m1;
        let c = m0;
        let mut roots: Vec<f64> = if a.abs() < 1e-300 {
            if b != 0.0 { vec![-c / b] } else { vec![] }
        } else {
            let disc = b * b - 4.0 * a * c;
            if disc > 0.0 {
                let q = -0.5 * (b + b.signum() * disc.sqrt());
                vec![q / a, c / q]
            } else {
                vec![]
            }
        };
        roots.retain(|s| *s > 1e-9 && *s < 1.0 - 1e-9);
        roots.sort_by(f64::total_cmp);
        for s in roots {
            let (s2, s3) = (s * s, s * s * s);
            out.push((2.0 * s3 - 3.0 * s2 + 1.0) * p0 + (s3 - 2.0 * s2 + s) * m0 + (-2.0 * s3 + 3.0 * s2) * p1 + (s3 - s2) * m1);
        }
    }
    (out, keep)
}

impl ForceBalance {
    /// The balance's signals from `response` of a vehicle with geometry
    /// and inertia `p`, the deflections and rates low-passed at
    /// `lowpass_hz` (zero phase) when given:
    /// * δᵢ from `delta_i_m`, or for elements 1–4 from the seven
    ///   displacement channels (`y_C_m` … `phi_2_rad`);
    /// * δ̇ of elements 1–4 from the seven velocity channels (`y_C_mps` …
    ///   `phi_2_radps`) when all are there, else by differences of δ;
    /// * the accelerometers `a_*_mps2` whose elements all have δ.
    ///
    /// An error naming what is missing when no accelerometer can be used.
    pub fn new(response: &Response, p: &VehicleParams, lowpass_hz: Option<f64>) -> Result<ForceBalance> {
        if let Some(fc) = lowpass_hz {
            let nyquist = 0.5 * response.rate_hz;
            if !(fc > 0.0 && fc < nyquist) {
                return Err(Error::param("lowpass", fc, format!("must be between 0 and the Nyquist frequency, {nyquist} Hz")));
            }
        }
        let filter = |v: Vec<f64>| match lowpass_hz {
            Some(fc) => zero_phase_lowpass(&v, response.rate_hz, fc),
            None => v,
        };
        let rows = d_q(p);
        let raw: [Option<Vec<f64>>; NE] = std::array::from_fn(|i| {
            channel(response, &format!("delta_{}_m", i + 1))
                .map(<[f64]>::to_vec)
                .or_else(|| if i < 4 { deflection(response, &Q_CHANNELS, &rows[i]) } else { None })
        });
        let delta: [Option<Vec<f64>>; NE] = std::array::from_fn(|i| raw[i].clone().map(filter));
        let lowpass = lowpass_hz.map(|fc| {
            let sd = std::array::from_fn(|i| match (&raw[i], &delta[i]) {
                (Some(r), Some(f)) => noise_estimate(r, f, fc, response.rate_hz),
                _ => 0.0,
            });
            (fc, sd)
        });
        let delta_dot: [Option<Vec<f64>>; NE] =
            std::array::from_fn(|i| if i < 4 { deflection(response, &QD_CHANNELS, &rows[i]).map(filter) } else { None });
        let mass = p.mass_diagonal();
        // r_cⱼ: accelerometer k's reading of a unit q̈ⱼ
        let unit: [[f64; 11]; NQ] = std::array::from_fn(|j| {
            let mut e = [0.0; NQ];
            e[j] = 1.0;
            floor_accelerations(p, &e)
        });
        let mut accelerometers = Vec::new();
        let mut unusable = Vec::new();
        for (k, name) in ACCEL_CHANNELS.iter().enumerate() {
            let Some(values) = channel(response, name) else { continue };
            let gain: [f64; NE] = std::array::from_fn(|i| -(0..NQ).map(|j| unit[j][k] * rows[i][j] / mass[j]).sum::<f64>());
            let missing: Vec<String> = (0..NE).filter(|&i| gain[i] != 0.0 && delta[i].is_none()).map(|i| format!("delta_{}_m", i + 1)).collect();
            if !missing.is_empty() {
                unusable.push(format!("{name} (needs {})", missing.join(", ")));
                continue;
            }
            let mean = values.iter().sum::<f64>() / values.len() as f64;
            let ss: f64 = values.iter().map(|v| (v - mean) * (v - mean)).sum();
            accelerometers.push(Accelerometer { name: name.to_string(), values: values.to_vec(), weight: 1.0 / ss, gain });
        }
        if accelerometers.is_empty() {
            let why = if unusable.is_empty() {
                format!("the response has none of {}", ACCEL_CHANNELS.join(", "))
            } else {
                format!("the deflections they need are missing: {}", unusable.join("; "))
            };
            return Err(Error::Input(format!(
                "the force balance needs an accelerometer whose elements' deflections are known ({why};                  delta_1_m … delta_4_m may also come from all of {})",
                Q_CHANNELS.join(",")
            )));
        }
        let high_band = if lowpass_hz.is_some() {
            None
        } else {
            (0..NE)
                .filter_map(|i| raw[i].as_ref().map(|r| (i, high_band_share(r, response.rate_hz))))
                .max_by(|a, b| a.1.total_cmp(&b.1))
        };
        let time = (0..response.samples).map(|t| t as f64 / response.rate_hz).collect();
        Ok(ForceBalance { time, delta, delta_dot, lowpass, high_band, accelerometers })
    }

    /// Samples.
    pub fn len(&self) -> usize {
        self.time.len()
    }

    /// Whether there are no samples (never, for a validated response).
    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    /// The accelerometers used, by channel name.
    pub fn accelerometers(&self) -> Vec<String> {
        self.accelerometers.iter().map(|c| c.name.clone()).collect()
    }

    /// The elements (0-based) that the accelerometers used see: the ones
    /// the balance can fit.
    pub fn observed(&self) -> Vec<usize> {
        (0..NE).filter(|&i| self.accelerometers.iter().any(|c| c.gain[i] != 0.0)).collect()
    }

    /// Without a low-pass: the deflection (0-based element) with the
    /// largest share of its variance above half the Nyquist frequency, and
    /// that share. A suspension's deflections carry little there; white
    /// sensor noise puts 42 % of its power there.
    pub fn high_band(&self) -> Option<(usize, f64)> {
        self.high_band
    }

    /// Whether element i's δ̇ comes from measured velocities.
    pub fn measured_velocity(&self, i: usize) -> bool {
        self.delta_dot[i].is_some()
    }

    /// Element i's (0-based) deflection record with `force` (N).
    fn record(&self, i: usize, force: Vec<f64>) -> Result<Record> {
        let delta = self.delta[i].clone().ok_or_else(|| Error::Input(format!("element {}: its deflection is not measured", i + 1)))?;
        let r = Record::new(delta, force, Some(self.time.clone()))?;
        match &self.delta_dot[i] {
            Some(v) => r.with_velocity(v.clone()),
            None => Ok(r),
        }
    }

    /// The force (N) of element `e` in position i (0-based) along its
    /// measured deflection, z from 0 at the first sample; zero for an
    /// element the accelerometers do not see.
    pub fn force_of(&self, i: usize, e: &Element) -> Result<Vec<f64>> {
        if self.delta[i].is_none() {
            return Ok(vec![0.0; self.len()]);
        }
        let r = self.record(i, vec![0.0; self.len()])?;
        let v = r.delta_dot().expect("the record has time");
        let mut z = Vec::new();
        if e.has_state() {
            z_along(e, &r.delta, 0.0, &mut z);
        }
        let f: Vec<f64> = (0..self.len()).map(|t| e.force(r.delta[t], v[t], z.get(t).copied().unwrap_or(0.0))).collect();
        if let Some(t) = f.iter().position(|x| !x.is_finite()) {
            return Err(Error::NoConvergence {
                what: format!("element {}'s force", i + 1),
                detail: format!("not finite at sample {} along the measured deflection", t + 1),
            });
        }
        Ok(f)
    }

    /// The residuals a_c − Σᵢ g_cᵢ Fᵢ of each accelerometer for the forces
    /// of the eight elements.
    fn residuals(&self, forces: &[Vec<f64>; NE]) -> Vec<Vec<f64>> {
        self.accelerometers
            .iter()
            .map(|c| (0..self.len()).map(|t| c.values[t] - (0..NE).map(|i| c.gain[i] * forces[i][t]).sum::<f64>()).collect())
            .collect()
    }

    /// The misfit J of the accelerations for the forces of the eight
    /// elements (N).
    pub fn misfit(&self, forces: &[Vec<f64>; NE]) -> f64 {
        let r = self.residuals(forces);
        let j: f64 = self.accelerometers.iter().zip(&r).map(|(c, r)| c.weight * r.iter().map(|x| x * x).sum::<f64>()).sum();
        j / self.accelerometers.len() as f64
    }

    /// Fᵢ*: the force of element i (0-based) that the accelerations measure
    /// when the others have the forces `healthy` (module docs).
    pub fn measured_force(&self, i: usize, healthy: &[Vec<f64>; NE]) -> Vec<f64> {
        let r = self.residuals(healthy);
        let norm: f64 = self.accelerometers.iter().map(|c| c.weight * c.gain[i] * c.gain[i]).sum();
        (0..self.len())
            .map(|t| {
                let num: f64 = self.accelerometers.iter().zip(&r).map(|(c, r)| c.weight * c.gain[i] * r[t]).sum();
                healthy[i][t] + num / norm
            })
            .collect()
    }

    /// The force of element `e` in position i (0-based) along the cubic
    /// Hermite interpolant of its deflection (the extremes between samples
    /// inserted; [`hermite_path`]) less `linear`, its force along δ linear
    /// between samples ([`Self::force_of`]), at the samples: the error of
    /// running a law along sampled deflections. Zero where δ is not known.
    pub fn path_error(&self, i: usize, e: &Element, linear: &[f64]) -> Result<Vec<f64>> {
        if self.delta[i].is_none() || !e.has_state() {
            return Ok(vec![0.0; self.len()]);
        }
        let record = self.record(i, vec![0.0; self.len()])?;
        let v = record.delta_dot().expect("the record has time");
        let (fine, keep) = hermite_path(&record.delta, &v, self.time[1] - self.time[0]);
        let mut z = Vec::new();
        z_along(e, &fine, 0.0, &mut z);
        Ok((0..self.len()).map(|t| e.force(record.delta[t], v[t], z[keep[t]]) - linear[t]).collect())
    }

    /// What errors `errors` (N) of the other elements' forces do to the
    /// force of element i that the accelerations measure (Fᵢ*, module docs).
    fn seen_by(&self, i: usize, errors: &[Vec<f64>]) -> Vec<f64> {
        let norm: f64 = self.accelerometers.iter().map(|c| c.weight * c.gain[i] * c.gain[i]).sum();
        (0..self.len())
            .map(|t| {
                self.accelerometers
                    .iter()
                    .map(|c| c.weight * c.gain[i] * (0..NE).filter(|&j| j != i).map(|j| c.gain[j] * errors[j][t]).sum::<f64>())
                    .sum::<f64>()
                    / norm
            })
            .collect()
    }

    /// The intervals of a record fit of element i (0-based), widened for
    /// the errors of the laws' paths that its residuals do not show
    /// (docs/identification.md), added as one model error whose
    /// least-squares image joins each parameter's variance
    /// ([`confidence_intervals_with`]):
    /// * `others`: the other elements' path errors as Fᵢ* sees them;
    /// * the fitted law's own [`Self::path_error`];
    /// * with a low-pass, the noise left on δ: the fitted law run along δ
    ///   plus one draw of white noise of the estimated level, low-passed
    ///   alike (seeded by the element), against the law along δ.
    fn widened(&self, i: usize, record: &Record, fit: &Identified, viscous: bool, others: &[f64]) -> Result<Vec<Estimate>> {
        let prob = ForceProblem::new(fit.model, record, viscous);
        let names = natural_names(fit.model, prob.viscous());
        let theta = natural_of(&fit.element, prob.viscous());
        let own = self.path_error(i, &fit.element, &self.force_of(i, &fit.element)?)?;
        let mut errors = vec![own.iter().zip(others).map(|(a, b)| a + b).collect::<Vec<f64>>()];
        if let Some((fc, sd)) = self.lowpass.filter(|(_, sd)| sd[i] > 0.0 && fit.element.has_state()) {
            let v = record.delta_dot().expect("the record has time");
            let rate = 1.0 / (self.time[1] - self.time[0]);
            let mut rng = StdRng::seed_from_u64(0x6261_6c61_6e63_6500 + i as u64);
            let normal = Normal::new(0.0, sd[i]).expect("a finite positive noise level");
            // NOISE_DRAWS draws, each weighted 1/√K, so that their squared
            // images add up to the mean one; δ already carries noise of
            // this level, and a second draw raises it to √2 times: with the
            // effect taken as linear in the level, that adds √2 − 1 of the
            // first's, so each draw's error is divided by √2 − 1 (if the
            // effect grows as the level squared, this is 2.4 times wide)
            let w = 1.0 / ((NOISE_DRAWS as f64).sqrt() * (std::f64::consts::SQRT_2 - 1.0));
            for _ in 0..NOISE_DRAWS {
                let white: Vec<f64> = (0..self.len()).map(|_| normal.sample(&mut rng)).collect();
                let noisy: Vec<f64> = record.delta.iter().zip(zero_phase_lowpass(&white, rate, fc)).map(|(d, e)| d + e).collect();
                let mut z = Vec::new();
                z_along(&fit.element, &noisy, 0.0, &mut z);
                errors.push((0..self.len()).map(|t| w * (fit.element.force(record.delta[t], v[t], z[t]) - fit.fitted[t])).collect());
            }
        }
        let residual: Vec<f64> = record.force.iter().zip(&fit.fitted).map(|(m, f)| m - f).collect();
        confidence_intervals_with(&names, &theta, &residual, |t| prob.force_for(t), 1e-5, &[], &errors)
    }

    /// Fit each of `elements` (0-based; each must be [`Self::observed`])
    /// of the healthy vehicle's elements `healthy` to the balance, each with
    /// the laws `laws` (empty: its healthy law) and `opts`, in parallel,
    /// and rank them by the misfit they leave, the lowest first.
    pub fn locate(&self, healthy: &[Element; NE], elements: &[usize], laws: &[ModelKind], opts: &IdentifyOptions) -> Result<BalanceReport> {
        let observed = self.observed();
        if let Some(&i) = elements.iter().find(|i| !observed.contains(i)) {
            let seen: Vec<String> = observed.iter().map(|i| (i + 1).to_string()).collect();
            return Err(Error::Input(format!(
                "element {}: no accelerometer of the response sees it with its deflection; the balance can fit elements {} ({})",
                i + 1,
                seen.join(", "),
                self.accelerometers().join(", ")
            )));
        }
        let forces: Vec<Vec<f64>> = (0..NE).map(|i| self.force_of(i, &healthy[i])).collect::<Result<_>>()?;
        let forces: [Vec<f64>; NE] = forces.try_into().expect("eight");
        let j0 = self.misfit(&forces);
        let path_errors: Vec<Vec<f64>> = (0..NE).map(|j| self.path_error(j, &healthy[j], &forces[j])).collect::<Result<_>>()?;
        let mut fits: Vec<BalanceFit> = elements
            .par_iter()
            .map(|&i| -> Result<BalanceFit> {
                let record = self.record(i, self.measured_force(i, &forces))?;
                let laws = if laws.is_empty() { vec![healthy[i].kind()] } else { laws.to_vec() };
                let mut report = identify_record(&record, &laws, opts)?;
                let others = self.seen_by(i, &path_errors);
                for fit in &mut report.fits {
                    fit.params = self.widened(i, &record, fit, opts.viscous, &others)?;
                }
                let mut with = forces.clone();
                with[i] = report.chosen().fitted.clone();
                Ok(BalanceFit { element: i + 1, misfit: self.misfit(&with), healthy_misfit: j0, record, report })
            })
            .collect::<Result<_>>()?;
        fits.sort_by(|a, b| a.misfit.total_cmp(&b.misfit));
        Ok(BalanceReport { fits })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::Linear;
    use std::f64::consts::PI;

    /// A response of a vehicle whose eight elements are linear springs
    /// (stiffness `k`) with dampers `b`, made up sample by sample from the
    /// equations of motion: the accelerations of given motions q(t) and
    /// wheel inputs u(t), exactly, with the deflections δ = D_q q − u.
    fn exact_response(p: &VehicleParams, k: [f64; NE], b: f64, channels: &[&str]) -> Response {
        let rate = 100.0;
        let n = 400;
        let time: Vec<f64> = (0..n).map(|t| t as f64 / rate).collect();
        let w = |j: usize| 2.0 * (1.0 + 0.37 * j as f64);
        let q = |j: usize, t: f64| 1e-3 * (1.0 + j as f64) * (w(j) * t).sin();
        let qd = |j: usize, t: f64| 1e-3 * (1.0 + j as f64) * w(j) * (w(j) * t).cos();
        let u = |i: usize, t: f64| if i < 4 { 0.0 } else { 2e-3 * (5.0 * t + i as f64).sin() };
        let ud = |i: usize, t: f64| if i < 4 { 0.0 } else { 1e-2 * (5.0 * t + i as f64).cos() };
        let d = d_q(p);
        let m = p.mass_diagonal();
        let delta = |i: usize, t: f64| (0..NQ).map(|j| d[i][j] * q(j, t)).sum::<f64>() - u(i, t);
        let rate_of = |i: usize, t: f64| (0..NQ).map(|j| d[i][j] * qd(j, t)).sum::<f64>() - ud(i, t);
        let mut cols: Vec<(String, Vec<f64>)> = Vec::new();
        for (j, name) in Q_CHANNELS.iter().enumerate() {
            cols.push((name.to_string(), time.iter().map(|&t| q(j, t)).collect()));
        }
        for (j, name) in QD_CHANNELS.iter().enumerate() {
            cols.push((name.to_string(), time.iter().map(|&t| qd(j, t)).collect()));
        }
        for i in 0..NE {
            cols.push((format!("delta_{}_m", i + 1), time.iter().map(|&t| delta(i, t)).collect()));
        }
        let accel: Vec<[f64; 11]> = time
            .iter()
            .map(|&t| {
                let f: Vec<f64> = (0..NE).map(|i| k[i] * delta(i, t) + b * rate_of(i, t)).collect();
                let qdd: [f64; NQ] = std::array::from_fn(|j| -(0..NE).map(|i| d[i][j] * f[i]).sum::<f64>() / m[j]);
                floor_accelerations(p, &qdd)
            })
            .collect();
        for (c, name) in ACCEL_CHANNELS.iter().enumerate() {
            cols.push((name.to_string(), accel.iter().map(|a| a[c]).collect()));
        }
        cols.retain(|(n, _)| channels.contains(&n.as_str()));
        Response::new(&time, cols).unwrap()
    }

    /// The channels of the secondary (body–bogie) tests: motions, rates and
    /// the body's four corners.
    const BODY: [&str; 18] = [
        "y_C_m", "theta_C_rad", "phi_C_rad", "y_1_m", "phi_1_rad", "y_2_m", "phi_2_rad", "y_C_mps", "theta_C_radps",
        "phi_C_radps", "y_1_mps", "phi_1_radps", "y_2_mps", "phi_2_radps", "a_body_rear_left_mps2",
        "a_body_rear_right_mps2", "a_body_front_left_mps2", "a_body_front_right_mps2",
    ];

    #[test]
    fn the_measured_force_is_the_worn_elements_force_exactly() {
        // element 3 is 40 % softer than the healthy set assumes; the
        // accelerations are exact and the rates measured, so F₃* equals its
        // force to round-off (1e-10 of its peak; the sums run over eight
        // terms of about that peak)
        let p = VehicleParams::default();
        let (k, b) = (2.0e5, 4.0e3);
        let mut ks = [k; NE];
        ks[2] *= 0.6;
        let r = exact_response(&p, ks, b, &BODY);
        let bal = ForceBalance::new(&r, &p, None).unwrap();
        assert!(bal.measured_velocity(2) && bal.observed() == [0, 1, 2, 3], "{:?}", bal.observed());
        let healthy: [Vec<f64>; NE] = std::array::from_fn(|i| bal.force_of(i, &Element::Linear(Linear { k, b })).unwrap());
        let worn = bal.force_of(2, &Element::Linear(Linear { k: 0.6 * k, b })).unwrap();
        let f = bal.measured_force(2, &healthy);
        let scale = worn.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let err = f.iter().zip(&worn).fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
        assert!(err < 1e-10 * scale, "max error {err} N of {scale} N");
        // and the balance is closed by it
        let mut with = healthy.clone();
        with[2] = worn;
        assert!(bal.misfit(&with) < 1e-24 && bal.misfit(&healthy) > 1e-3, "{} {}", bal.misfit(&with), bal.misfit(&healthy));
    }

    #[test]
    fn the_worn_element_is_located_and_fitted() {
        let p = VehicleParams::default();
        let (k, b) = (2.0e5, 4.0e3);
        let healthy: [Element; NE] = std::array::from_fn(|_| Element::Linear(Linear { k, b }));
        let mut ks = [k; NE];
        ks[1] *= 0.7;
        let r = exact_response(&p, ks, b, &BODY);
        let bal = ForceBalance::new(&r, &p, None).unwrap();
        let rep = bal.locate(&healthy, &bal.observed(), &[], &IdentifyOptions::default()).unwrap();
        let c = rep.chosen();
        assert_eq!(c.element, 2);
        // the linear law's fit is a linear least squares: exact to round-off
        let kf = c.report.chosen().param("k").unwrap().value;
        assert!((kf / (0.7 * k) - 1.0).abs() < 1e-9, "k = {kf}");
        let shares: Vec<f64> = rep.fits.iter().map(|f| f.explained()).collect();
        assert!(c.explained() > 1.0 - 1e-12 && shares[1] < 0.9, "{shares:?}");
        let msg = bal.locate(&healthy, &[4], &[], &IdentifyOptions::default()).unwrap_err().to_string();
        assert!(msg.contains("element 5") && msg.contains("elements 1, 2, 3, 4"), "{msg}");
        // a bogie-wheel element, seen by its bogie's accelerometer with the
        // deflections measured: element 7 (bogie 2, left) 20 % stiffer
        let mut ks = [k; NE];
        ks[6] *= 1.2;
        let mut chans: Vec<String> = (1..=8).map(|i| format!("delta_{i}_m")).collect();
        chans.extend(["a_bogie1_mps2", "a_bogie2_mps2", "a_body_rear_left_mps2", "a_body_front_right_mps2"].map(String::from));
        let names: Vec<&str> = chans.iter().map(String::as_str).collect();
        let r = exact_response(&p, ks, b, &names);
        let bal = ForceBalance::new(&r, &p, None).unwrap();
        assert_eq!(bal.observed(), (0..8).collect::<Vec<_>>());
        assert!(!bal.measured_velocity(6));
        let rep = bal.locate(&healthy, &bal.observed(), &[], &IdentifyOptions::default()).unwrap();
        assert_eq!(rep.chosen().element, 7);
        // δ̇ by differences of δ at 100 Hz: k to 1e-3 (the three-point
        // difference's error, (ωh)²/6 ≈ 4e-4 at 5 rad/s, goes into b)
        let kf = rep.chosen().report.chosen().param("k").unwrap().value;
        assert!((kf / (1.2 * k) - 1.0).abs() < 1e-3, "k = {kf}");
    }

    #[test]
    fn the_hermite_path_finds_the_turning_points_between_samples() {
        // sin 2πt at 10 Hz with exact rates: between the samples around
        // each extreme the cubic's own extreme is inserted; a Hermite cubic
        // is off by about (ωh)⁴/384 = 3.9e-3 of the amplitude at ωh = 0.63
        // (its extreme sits closer), so 5e-3 is the bound
        let dt = 0.1;
        let t: Vec<f64> = (0..=20).map(|i| i as f64 * dt + 0.013).collect();
        let d: Vec<f64> = t.iter().map(|t| (2.0 * PI * t).sin()).collect();
        let v: Vec<f64> = t.iter().map(|t| 2.0 * PI * (2.0 * PI * t).cos()).collect();
        let (fine, keep) = hermite_path(&d, &v, dt);
        assert_eq!(keep.len(), d.len());
        assert!(keep.iter().zip(&d).all(|(&j, x)| fine[j] == *x));
        // two cycles: four turning points, one inserted near each
        assert_eq!(fine.len(), d.len() + 4, "{fine:?}");
        let top = fine.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let sampled = d.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert!((top - 1.0).abs() < 5e-3 && top > sampled, "{top} against the samples' {sampled}");
        // a monotone path gains nothing
        let ramp: Vec<f64> = (0..10).map(|i| i as f64).collect();
        assert_eq!(hermite_path(&ramp, &[10.0; 10], 0.1).0, ramp);
    }

    #[test]
    fn the_noise_a_low_pass_removes_is_estimated() {
        // white noise of 1e-4 on a 2 Hz sine, 100 s at 100 Hz, cut at 10 Hz:
        // the removed power over the removed share of the band gives the
        // level back; 10⁴ samples fix it to about 1 % (3 % is the bound)
        let mut rng = StdRng::seed_from_u64(3);
        let normal = Normal::new(0.0, 1e-4).unwrap();
        let raw: Vec<f64> = (0..10_000).map(|i| 1e-3 * (2.0 * PI * 2.0 * i as f64 / 100.0).sin() + normal.sample(&mut rng)).collect();
        let filtered = zero_phase_lowpass(&raw, 100.0, 10.0);
        let sd = noise_estimate(&raw, &filtered, 10.0, 100.0);
        assert!((sd / 1e-4 - 1.0).abs() < 0.03, "{sd}");
    }

    #[test]
    fn white_noise_has_42_percent_of_its_variance_in_the_upper_band_and_a_slow_sine_none() {
        // what the complement of the low-pass at f_N/2 passes of white
        // noise: ∫₀¹ (r/(1 + r))² du with r = (2u)⁸ = 0.424 of its power
        // (numerically; 10⁴ samples fix the estimate to about 2 %, 0.03 is
        // the bound); a 2 Hz sine at 100 Hz has none there but for the
        // kink the mirror makes at each end (1.3e-7 measured; 1e-6 is the
        // bound, a hundredth of the CLI's warning threshold)
        let mut rng = StdRng::seed_from_u64(4);
        let normal = Normal::new(0.0, 1.0).unwrap();
        let white: Vec<f64> = (0..10_000).map(|_| normal.sample(&mut rng)).collect();
        let share = high_band_share(&white, 100.0);
        assert!((share - 0.424).abs() < 0.03, "{share}");
        let sine: Vec<f64> = (0..10_000).map(|i| (2.0 * PI * 2.0 * i as f64 / 100.0).sin()).collect();
        let s = high_band_share(&sine, 100.0);
        assert!(s < 1e-6, "sine {s}");
    }

    #[test]
    fn missing_channels_are_named() {
        let p = VehicleParams::default();
        let r = exact_response(&p, [1e5; NE], 0.0, &["y_C_m", "a_body_rear_mps2", "a_bogie2_mps2"]);
        let msg = ForceBalance::new(&r, &p, None).unwrap_err().to_string();
        assert!(msg.contains("a_body_rear_mps2 (needs delta_1_m, delta_2_m, delta_3_m, delta_4_m)"), "{msg}");
        assert!(msg.contains("a_bogie2_mps2 (needs delta_3_m, delta_4_m, delta_7_m, delta_8_m)"), "{msg}");
        let r = exact_response(&p, [1e5; NE], 0.0, &BODY[..14]);
        let msg = ForceBalance::new(&r, &p, None).unwrap_err().to_string();
        assert!(msg.contains("the response has none of a_body_rear_mps2"), "{msg}");
        // a bogie accelerometer without its bogie-wheel deflections is left out
        let mut keep = BODY.to_vec();
        keep.push("a_bogie1_mps2");
        let r = exact_response(&p, [1e5; NE], 0.0, &keep);
        let bal = ForceBalance::new(&r, &p, None).unwrap();
        assert!(!bal.accelerometers().contains(&"a_bogie1_mps2".to_string()) && bal.accelerometers().len() == 4);
        let msg = ForceBalance::new(&r, &p, Some(60.0)).unwrap_err().to_string();
        assert!(msg.contains("lowpass") && msg.contains("60") && msg.contains("50 Hz"), "{msg}");
    }
}
