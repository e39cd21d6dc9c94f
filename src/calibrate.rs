//! The paper's calibration (§2.2; docs/model.md §2): fit a nonlinear law so that
//! its energy dissipated per cycle matches a linear reference element over a
//! set of amplitudes X_j (the paper: 24 amplitudes 0.5…12 mm):
//!
//! ```text
//! minimise  Σ_j (W_model(X_j) − W_lin(X_j))²,    W_lin = π b ω X²
//! ```
//!
//! reported as RMS = sqrt(mean_j (W_model − W_lin)²) in J and as RMS divided
//! by mean_j W_lin. The cost the solver sees is that squared relative RMS,
//! and with [`Objective::EnergyStiffness`] also the mean squared relative
//! error of the secant stiffness F(X)/X at the reversal against the linear
//! element's k (energy alone does not pin stiffness).
//!
//! [`Calibration`] is the problem (an argmin-ready [`BoxProblem`]); the
//! solver is chosen in [`crate::fit`]. Parameters live on the unit cube and
//! map to their bounds linearly, or logarithmically when `min > 0` and
//! `max/min ≥ 100`.

use crate::error::{Error, Result};
use crate::fit::{self, BoxProblem, FitOptions, LmOptions, MultiStartOptions, ResidualProblem};
use crate::hysteresis::energy::{cycle_energy, steady_cycles, SteadyCycle};
use crate::fit::linear_ls::{constrained_least_squares, Constraint};
use crate::hysteresis::{Element, ElementSpec, Hysteresis, Linear, ModelKind, Param};
use crate::vehicle::Group;
use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;
use std::time::Instant;

/// What the calibration matches.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Objective {
    /// Energy per cycle only (the paper's).
    #[serde(rename = "energy")]
    Energy,
    /// Energy per cycle and secant stiffness F(X)/X.
    #[serde(rename = "energy+stiffness")]
    EnergyStiffness,
}

impl Objective {
    /// Name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Energy => "energy",
            Objective::EnergyStiffness => "energy+stiffness",
        }
    }
}

impl fmt::Display for Objective {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Objective {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "energy" => Ok(Objective::Energy),
            "energy+stiffness" => Ok(Objective::EnergyStiffness),
            _ => Err(Error::Spec(format!("unknown objective `{s}`: expected energy or energy+stiffness"))),
        }
    }
}

/// Start value and bounds of one searched coordinate `name` (a parameter,
/// or a coordinate of a shape space).
#[derive(Debug, Clone, PartialEq)]
pub struct SearchBound<N> {
    /// What is searched.
    pub name: N,
    /// Starting point.
    pub start: f64,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

/// Start value and bounds of one searched parameter (SI).
pub type ParamBound = SearchBound<Param>;

impl<N> SearchBound<N> {
    /// Whether the parameter is searched on a logarithmic scale.
    pub fn is_log(&self) -> bool {
        self.min > 0.0 && self.max / self.min >= 100.0
    }
    /// Physical value at u ∈ [0, 1].
    pub fn from_unit(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if self.is_log() {
            (self.min.ln() + (self.max.ln() - self.min.ln()) * u).exp()
        } else {
            self.min + (self.max - self.min) * u
        }
    }
    /// u ∈ [0, 1] of a physical value.
    pub fn to_unit(&self, p: f64) -> f64 {
        let u = if self.is_log() {
            (p.ln() - self.min.ln()) / (self.max.ln() - self.min.ln())
        } else {
            (p - self.min) / (self.max - self.min)
        };
        u.clamp(0.0, 1.0)
    }
}

impl ParamBound {
    /// min < max, start in [min, max], each inside the parameter's physical
    /// range (the registry's, [`Param::info`]).
    pub fn validate(&self) -> Result<()> {
        let range = self.name.info().range;
        for (field, v) in [("start", self.start), ("min", self.min), ("max", self.max)] {
            range.check(&format!("{}.{field}", self.name), v)?;
        }
        if !(self.min < self.max) {
            return Err(Error::param(&format!("{}.max", self.name), self.max, format!("must exceed min = {}", self.min)));
        }
        if !(self.start >= self.min && self.start <= self.max) {
            return Err(Error::param(
                &format!("{}.start", self.name),
                self.start,
                format!("must lie in [min, max] = [{}, {}]", self.min, self.max),
            ));
        }
        Ok(())
    }
}

/// Whether a parameter is one of the linear coefficients k, α.
fn is_linear(p: Param) -> bool {
    matches!(p, Param::K | Param::Alpha)
}

/// One calibration problem: a law, a linear reference and the amplitudes.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The law calibrated.
    pub model: ModelKind,
    /// Suspension group.
    pub group: Group,
    /// The linear reference element (k N/m, b N s/m).
    pub reference: Linear,
    /// Reference frequency f_ref (Hz) of W_lin = π b ω X², ω = 2π f_ref.
    pub f_ref_hz: f64,
    /// Amplitudes X_j (m).
    pub amplitudes: Vec<f64>,
    /// Fixed values (β⃗, A, …); the free ones are overwritten.
    pub base: ElementSpec,
    /// The free parameters, their start values and bounds.
    pub free: Vec<ParamBound>,
    /// What is matched.
    pub objective: Objective,
    /// Smallest admissible saturation value of z on any loading branch (m):
    /// parameter sets whose z saturates below it are refused (penalty). A
    /// loop that saturates within nanometres is a stiff switch, not a
    /// suspension element, and no explicit time integrator can ride it.
    pub min_saturation_m: f64,
}

/// How well an element matches the reference.
#[derive(Debug, Clone, PartialEq)]
pub struct Assessment {
    /// W_model(X_j) (J).
    pub energy: Vec<f64>,
    /// W_lin(X_j) (J).
    pub energy_ref: Vec<f64>,
    /// Secant stiffness F(X_j)/X_j of the steady loop (N/m).
    pub secant_stiffness: Vec<f64>,
    /// RMS loop-area error (J).
    pub rms_j: f64,
    /// RMS over mean W_lin (–).
    pub rms_rel: f64,
    /// The objective's value.
    pub cost: f64,
}

impl Calibration {
    /// ω = 2π f_ref (rad/s).
    pub fn omega(&self) -> f64 {
        2.0 * PI * self.f_ref_hz
    }

    /// Check the problem; the error names the bad item.
    pub fn validate(&self) -> Result<()> {
        self.reference.validate()?;
        if !(self.f_ref_hz.is_finite() && self.f_ref_hz > 0.0) {
            return Err(Error::param("f_ref_hz", self.f_ref_hz, "must be finite and > 0"));
        }
        if self.amplitudes.is_empty() {
            return Err(Error::Spec("no amplitudes to calibrate on".into()));
        }
        for &x in &self.amplitudes {
            if !(x.is_finite() && x > 0.0) {
                return Err(Error::param("amplitude", x, "must be finite and > 0"));
            }
        }
        if self.model == ModelKind::Linear {
            return Err(Error::Spec("the linear law is the reference; nothing to calibrate".into()));
        }
        if self.free.is_empty() {
            return Err(Error::Spec(format!("model {}: no free parameters", self.model)));
        }
        for b in &self.free {
            ElementSpec::param_of(self.model, b.name.name())?;
            b.validate()?;
        }
        // the starting element must be admissible
        let e = self.element_from(self.free.iter().map(|b| b.start))?;
        if !e.z_saturation().is_finite() {
            return Err(Error::Spec(format!(
                "model {}: the starting point does not saturate (a loading ψ <= 0); the paper's calibration needs \
                 ψ > 0 on every loading phase",
                self.model
            )));
        }
        Ok(())
    }

    fn element_from(&self, values: impl Iterator<Item = f64>) -> Result<Element> {
        let mut spec = self.base.clone();
        for (b, v) in self.free.iter().zip(values) {
            spec.set(b.name, v)?;
        }
        spec.to_element()
    }

    /// The free shape parameters (every free one but `k` and `alpha`): the
    /// coordinates of the search.
    pub fn shape_free(&self) -> Vec<&ParamBound> {
        self.free.iter().filter(|b| !is_linear(b.name)).collect()
    }

    /// A free parameter's bounds, or its fixed value as (v, v).
    fn range_of(&self, p: Param) -> Result<(f64, f64)> {
        if let Some(b) = self.free.iter().find(|b| b.name == p) {
            return Ok((b.min, b.max));
        }
        let v = self.base.get(p).ok_or_else(|| Error::Spec(format!("model {}: `{p}` is neither free nor fixed", self.model)))?;
        Ok((v, v))
    }

    /// The unit-stiffness element (k = 1, α = 0, b = 0) with the shape at
    /// unit-cube point `u` of the shape coordinates: its z is the element's.
    fn shape_at(&self, u: &[f64]) -> Result<Element> {
        let mut spec = self.base.clone();
        let mut phi = None;
        for (b, &x) in self.shape_free().into_iter().zip(u) {
            if b.name == Param::Phi {
                phi = Some((b, x));
            } else {
                spec.set(b.name, b.from_unit(x))?;
            }
        }
        if let Some((b, x)) = phi {
            let (lo, hi) = phi_range(b, spec.get(Param::Beta).unwrap_or(0.0), spec.get(Param::Gamma).unwrap_or(0.0));
            spec.set(Param::Phi, lo + (hi - lo) * x.clamp(0.0, 1.0))?;
        }
        spec.set(Param::K, 1.0)?;
        spec.set(Param::Alpha, 0.0)?;
        spec.set(Param::B, 0.0)?;
        spec.to_element()
    }

    /// The best (k, α) for steady cycles of a shape (see the module docs).
    fn linear_part(&self, cycles: &[SteadyCycle]) -> Result<(f64, f64)> {
        let (kmin, kmax) = self.range_of(Param::K)?;
        let (amin, amax) = self.range_of(Param::Alpha)?;
        let kref = self.reference.k;
        let m = cycles.len() as f64;
        // in units of kref: x₁ = α k / kref, x₂ = (1 − α) k / kref
        let b = self.base.get(Param::B).unwrap_or(0.0);
        let w = self.omega();
        let target: Vec<f64> = self
            .reference_energies()
            .iter()
            .zip(cycles)
            .map(|(w0, c)| w0 - PI * b * w * c.amplitude * c.amplitude)
            .collect();
        let l: Vec<f64> = cycles.iter().map(|c| kref * c.loop_integral).collect();
        let s: Vec<f64> = cycles.iter().map(|c| c.z_top / c.amplitude).collect();
        let (x1, x2) = match self.objective {
            Objective::Energy => {
                // energy fixes x₂ alone: the 1-D least squares, clamped to
                // the range of (1 − α) k over the box
                let (lo, hi) = ((1.0 - amax) * kmin / kref, (1.0 - amin) * kmax / kref);
                let ll: f64 = l.iter().map(|v| v * v).sum();
                let x2 = if ll > 0.0 { l.iter().zip(&target).map(|(a, t)| a * t).sum::<f64>() / ll } else { lo };
                let x2 = x2.clamp(lo, hi);
                // then x₁ brings the secant stiffness closest to k_ref,
                // within k ∈ [kmin, kmax] and α ∈ [amin, amax] at this x₂
                let mut lo1 = kmin / kref - x2;
                let mut hi1 = kmax / kref - x2;
                lo1 = lo1.max(amin * x2 / (1.0 - amin));
                if amax < 1.0 {
                    hi1 = hi1.min(amax * x2 / (1.0 - amax));
                }
                let best = s.iter().map(|sj| 1.0 - x2 * sj).sum::<f64>() / m;
                (best.min(hi1).max(lo1).max(0.0), x2)
            }
            Objective::EnergyStiffness => {
                let mean_ref = self.reference_energies().iter().sum::<f64>() / m;
                // rows: energy residuals (x₂ L_j − W_j)/W̄, stiffness
                // residuals (x₁ + x₂ s_j − 1)
                let n = cycles.len();
                let mut c1 = vec![0.0; 2 * n];
                let mut c2 = vec![0.0; 2 * n];
                let mut y = vec![0.0; 2 * n];
                for j in 0..n {
                    c2[j] = l[j] / mean_ref;
                    y[j] = target[j] / mean_ref;
                    c1[n + j] = 1.0;
                    c2[n + j] = s[j];
                    y[n + j] = 1.0;
                }
                let k_row = |sign: f64| vec![sign, sign];
                let mut le = vec![Constraint { a: k_row(1.0), b: kmax / kref }, Constraint { a: k_row(-1.0), b: -kmin / kref }];
                // α ≥ amin: amin x₂ − (1 − amin) x₁ ≤ 0; α ≤ amax: (1 − amax) x₁ − amax x₂ ≤ 0
                le.push(Constraint { a: vec![-(1.0 - amin), amin], b: 0.0 });
                le.push(Constraint { a: vec![1.0 - amax, -amax], b: 0.0 });
                let x = constrained_least_squares(&[&c1, &c2], &y, &le, &[])?;
                (x[0].max(0.0), x[1].max(0.0))
            }
        };
        let k = (x1 + x2) * kref;
        let alpha = if k > 0.0 { (x1 * kref / k).clamp(amin, amax) } else { amin };
        Ok((k.clamp(kmin, kmax), alpha))
    }

    /// The element at unit-cube point `u` of the shape coordinates, with the
    /// best k and α for that shape.
    pub fn element_at(&self, u: &[f64]) -> Result<Element> {
        Ok(self.admissible_at(u)?.0)
    }

    /// W_lin(X_j) (J).
    pub fn reference_energies(&self) -> Vec<f64> {
        let w = self.omega();
        self.amplitudes.iter().map(|x| PI * self.reference.b * w * x * x).collect()
    }

    /// Energies, stiffness and errors of an element.
    pub fn assess(&self, e: &Element) -> Result<Assessment> {
        let cycles = steady_cycles(e, &self.amplitudes)?;
        Ok(self.assess_cycles(e, &cycles))
    }

    /// [`Calibration::assess`] from the element's steady cycles.
    fn assess_cycles(&self, e: &Element, cycles: &[SteadyCycle]) -> Assessment {
        let w = self.omega();
        let energy: Vec<f64> = cycles.iter().map(|c| cycle_energy(e, c, w)).collect();
        let secant: Vec<f64> = cycles.iter().map(|c| c.secant_stiffness(e)).collect();
        let energy_ref = self.reference_energies();
        let m = energy.len() as f64;
        let mean_ref = energy_ref.iter().sum::<f64>() / m;
        let rms_j = (energy.iter().zip(&energy_ref).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / m).sqrt();
        let rms_rel = rms_j / mean_ref;
        let mut cost = rms_rel * rms_rel;
        if self.objective == Objective::EnergyStiffness {
            let k = self.reference.k;
            cost += secant.iter().map(|s| ((s - k) / k).powi(2)).sum::<f64>() / m;
        }
        Assessment { energy, energy_ref, secant_stiffness: secant, rms_j, rms_rel, cost }
    }
}

/// Cost of an inadmissible point (far above any admissible cost).
const PENALTY: f64 = 1e6;

impl Calibration {
    /// The element at u if the calibration admits it (it saturates, and not
    /// below [`Calibration::min_saturation_m`]), with its assessment.
    fn admissible_at(&self, u: &[f64]) -> Result<(Element, Assessment)> {
        let shape = self.shape_at(u)?;
        self.admissible(&shape)?;
        let cycles = steady_cycles(&shape, &self.amplitudes)?;
        let (k, alpha) = self.linear_part(&cycles)?;
        let mut spec = ElementSpec::from_element(&shape);
        spec.set(Param::K, k)?;
        spec.set(Param::Alpha, alpha)?;
        spec.set(Param::B, self.base.get(Param::B).unwrap_or(0.0))?;
        let e = spec.to_element()?;
        let a = self.assess_cycles(&e, &cycles);
        Ok((e, a))
    }

    /// Refuse a shape the paper's calibration does not admit.
    fn admissible(&self, e: &Element) -> Result<()> {
        if !e.z_saturation().is_finite() {
            // the paper's calibration needs a saturating loop (a loading
            // ψ > 0 on every loading phase): its W(X) must level off
            return Err(Error::param("z_saturation", f64::INFINITY, "a calibrated loop must saturate"));
        }
        if e.z_saturation_min() < self.min_saturation_m {
            return Err(Error::param("z_saturation", e.z_saturation_min(), "below min_saturation_m"));
        }
        Ok(())
    }
}

impl BoxProblem for Calibration {
    fn dim(&self) -> usize {
        self.shape_free().len()
    }
    fn cost(&self, u: &[f64]) -> f64 {
        match self.admissible_at(u) {
            Ok((_, a)) if a.cost.is_finite() => a.cost,
            _ => PENALTY,
        }
    }
    fn start(&self) -> Vec<f64> {
        let start_of = |p: Param| self.free.iter().find(|b| b.name == p).map(|b| b.start).or_else(|| self.base.get(p));
        self.shape_free()
            .iter()
            .map(|b| {
                if b.name == Param::Phi {
                    let (lo, hi) = phi_range(b, start_of(Param::Beta).unwrap_or(0.0), start_of(Param::Gamma).unwrap_or(0.0));
                    if hi > lo {
                        ((b.start - lo) / (hi - lo)).clamp(0.0, 1.0)
                    } else {
                        0.5
                    }
                } else {
                    b.to_unit(b.start)
                }
            })
            .collect()
    }
}

/// The searched range of the Wang–Wen φ at given β and γ: the config's
/// [min, max] cut to the admissible strip |φ| ≤ min(β, (β + γ)/2)·(1 − 10⁻⁹),
/// where unloading ψ stays below loading ψ (β ≥ |φ|) and both loading ψ
/// stay positive (γ + β ± 2φ > 0), so that every point of the search is a
/// saturating Wang–Wen law. Searching φ on the config's range directly would
/// leave the admissible strip a sliver of the box whenever β is small.
fn phi_range(b: &ParamBound, beta: f64, gamma: f64) -> (f64, f64) {
    let cap = beta.min(0.5 * (beta + gamma)).max(0.0) * (1.0 - 1e-9);
    let lo = b.min.max(-cap);
    let hi = b.max.min(cap);
    if hi >= lo {
        (lo, hi)
    } else {
        (b.min.clamp(-cap, cap), b.min.clamp(-cap, cap))
    }
}

impl ResidualProblem for Calibration {
    /// (W_model(X_j) − W_lin(X_j)) / (√m · mean W_lin), then with
    /// [`Objective::EnergyStiffness`] (F(X_j)/X_j − k)/(k √m): the sum of
    /// squares is the cost.
    fn residuals(&self, u: &[f64]) -> Option<Vec<f64>> {
        let (_, a) = self.admissible_at(u).ok()?;
        let m = a.energy.len() as f64;
        let mean_ref = a.energy_ref.iter().sum::<f64>() / m;
        let mut r: Vec<f64> = a.energy.iter().zip(&a.energy_ref).map(|(w, w0)| (w - w0) / (m.sqrt() * mean_ref)).collect();
        if self.objective == Objective::EnergyStiffness {
            let k = self.reference.k;
            r.extend(a.secant_stiffness.iter().map(|s| (s - k) / (k * m.sqrt())));
        }
        Some(r)
    }
}

/// A finished calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationResult {
    /// The law.
    pub model: ModelKind,
    /// The group.
    pub group: Group,
    /// Solver used.
    pub solver: fit::Solver,
    /// Objective used.
    pub objective: Objective,
    /// The calibrated element.
    pub element: Element,
    /// Its fit to the reference.
    pub assessment: Assessment,
    /// Amplitudes (m).
    pub amplitudes: Vec<f64>,
    /// Cost evaluations.
    pub evaluations: u64,
    /// Wall time (s).
    pub seconds: f64,
    /// Whether the final solver stage met its tolerance.
    pub converged: bool,
    /// Termination reason in words.
    pub termination: String,
    /// Starts of the multi-start search.
    pub starts: usize,
    /// Starts that reached the best cost (within the search's tolerance).
    pub starts_agreeing: usize,
}

/// The multi-start settings of a calibration: up to 12 starts in batches of
/// 4 (the config's start first, then a Latin hypercube of 32 points per
/// parameter), stopping when 3 agree on the cost within 0.2 % (0.1 % in RMS).
pub fn calibration_search() -> MultiStartOptions {
    MultiStartOptions { max_starts: 12, batch: 4, agree: 3, rtol: 2e-3, atol: 1e-14, design_per_dim: 32, min_separation: 0.15, radius: None, unboxed: 0, conditional_radius: None, leash: None }
}

/// Run one calibration with the multi-start search of [`calibration_search`],
/// each start polished by `opts.solver`.
pub fn calibrate(cal: &Calibration, opts: &FitOptions) -> Result<CalibrationResult> {
    calibrate_with(cal, opts, &calibration_search())
}

/// [`calibrate`] with explicit multi-start settings.
pub fn calibrate_with(cal: &Calibration, opts: &FitOptions, search: &MultiStartOptions) -> Result<CalibrationResult> {
    cal.validate()?;
    let t0 = Instant::now();
    let lm = LmOptions::default();
    let local = |u: &[f64], _: Option<fit::Leash>| fit::local_search(cal, u, opts, &lm);
    let (r, starts, starts_agreeing) = if cal.dim() == 0 {
        // nothing to search: the linear part is solved directly
        let cost = cal.cost(&[]);
        let r = fit::FitResult { u: vec![], cost, evaluations: 1, converged: true, termination: "linear part only".into() };
        (r, 1, 1)
    } else {
        let ms = fit::multistart(cal, cal, &[cal.start()], local, search, opts.seed)?;
        (ms.best, ms.starts, ms.agreeing)
    };
    let element = cal.element_at(&r.u)?;
    let assessment = cal.assess(&element)?;
    Ok(CalibrationResult {
        model: cal.model,
        group: cal.group,
        solver: opts.solver,
        objective: cal.objective,
        element,
        assessment,
        amplitudes: cal.amplitudes.clone(),
        evaluations: r.evaluations,
        seconds: t0.elapsed().as_secs_f64(),
        converged: r.converged,
        termination: r.termination,
        starts,
        starts_agreeing,
    })
}

/// Run several calibrations in parallel (rayon); `done` is called after
/// each one (for a progress bar). Results come back in input order, each
/// bit-identical to running it alone, whatever the thread count.
pub fn calibrate_many(
    jobs: &[(Calibration, FitOptions)],
    done: &(dyn Fn(&CalibrationResult) + Sync),
) -> Vec<Result<CalibrationResult>> {
    use rayon::prelude::*;
    jobs.par_iter()
        .map(|(cal, opts)| {
            let r = calibrate(cal, opts);
            if let Ok(r) = &r {
                done(r);
            }
            r
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_and_linear_maps_round_trip() {
        let b = ParamBound { name: Param::K, start: 2e5, min: 1e4, max: 1e8 };
        assert!(b.is_log());
        assert!((b.from_unit(b.to_unit(2e5)) - 2e5).abs() < 1e-6);
        let a = ParamBound { name: Param::Alpha, start: 0.3, min: 0.0, max: 0.9 };
        assert!(!a.is_log());
        assert!((a.from_unit(0.5) - 0.45).abs() < 1e-15);
    }

    #[test]
    fn bound_outside_domain_is_named() {
        let a = ParamBound { name: Param::Alpha, start: 1.5, min: 0.0, max: 0.9 };
        let msg = a.validate().unwrap_err().to_string();
        assert!(msg.contains("alpha.start") && msg.contains("1.5"), "{msg}");
    }
}
