//! The paper's calibration (§2.2; MODEL.md §2): fit a nonlinear law so that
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
use crate::fit::{self, BoxProblem, FitOptions};
use crate::hysteresis::energy::{cycle_energy, steady_cycles};
use crate::hysteresis::{Element, ElementSpec, Hysteresis, Linear, ModelKind};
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

/// Start value and bounds of one calibrated parameter (SI).
#[derive(Debug, Clone, PartialEq)]
pub struct ParamBound {
    /// Parameter name (`k`, `alpha`, `x_y`, `n`, `beta`, `gamma`, `phi`, `c`).
    pub name: String,
    /// Starting point.
    pub start: f64,
    /// Lower bound.
    pub min: f64,
    /// Upper bound.
    pub max: f64,
}

impl ParamBound {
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
    /// min < max, start in [min, max], each inside the parameter's domain.
    pub fn validate(&self) -> Result<()> {
        let (lo, hi, what) = domain(&self.name);
        for (field, v) in [("start", self.start), ("min", self.min), ("max", self.max)] {
            if !(v.is_finite() && v >= lo && v <= hi) || (lo == 0.0 && what.contains("> 0") && v <= 0.0) {
                return Err(Error::param(&format!("{}.{field}", self.name), v, what));
            }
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

/// Admissible range of a parameter: (low, high, description).
fn domain(name: &str) -> (f64, f64, &'static str) {
    match name {
        "alpha" => (0.0, 1.0, "must lie in [0, 1]"),
        "k" | "x_y" | "n" | "A" => (0.0, f64::INFINITY, "must be finite and > 0"),
        "b" => (0.0, f64::INFINITY, "must be finite and >= 0"),
        _ => (f64::NEG_INFINITY, f64::INFINITY, "must be finite"),
    }
}

/// One calibration problem: a law, a linear reference and the amplitudes.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    /// The law calibrated.
    pub model: ModelKind,
    /// Suspension group label (`A`, `B`).
    pub group: String,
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
            if !ElementSpec::applicable(self.model).contains(&b.name.as_str()) {
                return Err(Error::Spec(format!(
                    "parameter `{}` does not apply to model {} (allowed: {})",
                    b.name,
                    self.model,
                    ElementSpec::applicable(self.model).join(", ")
                )));
            }
            b.validate()?;
        }
        // the starting element must be admissible
        self.element_from(self.free.iter().map(|b| b.start))?;
        Ok(())
    }

    fn element_from(&self, values: impl Iterator<Item = f64>) -> Result<Element> {
        let mut spec = self.base.clone();
        for (b, v) in self.free.iter().zip(values) {
            spec.set(&b.name, v)?;
        }
        spec.to_element()
    }

    /// The element at unit-cube point `u`.
    pub fn element_at(&self, u: &[f64]) -> Result<Element> {
        self.element_from(self.free.iter().zip(u).map(|(b, &x)| b.from_unit(x)))
    }

    /// W_lin(X_j) (J).
    pub fn reference_energies(&self) -> Vec<f64> {
        let w = self.omega();
        self.amplitudes.iter().map(|x| PI * self.reference.b * w * x * x).collect()
    }

    /// Energies, stiffness and errors of an element.
    pub fn assess(&self, e: &Element) -> Result<Assessment> {
        let w = self.omega();
        let cycles = steady_cycles(e, &self.amplitudes)?;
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
        Ok(Assessment { energy, energy_ref, secant_stiffness: secant, rms_j, rms_rel, cost })
    }
}

/// Cost of an inadmissible point (far above any admissible cost).
const PENALTY: f64 = 1e6;

impl BoxProblem for Calibration {
    fn dim(&self) -> usize {
        self.free.len()
    }
    fn cost(&self, u: &[f64]) -> f64 {
        let admissible = |e: Element| {
            if e.z_saturation_min() < self.min_saturation_m {
                Err(Error::param("z_saturation", e.z_saturation_min(), "below min_saturation_m"))
            } else {
                Ok(e)
            }
        };
        match self.element_at(u).and_then(admissible).and_then(|e| self.assess(&e)) {
            Ok(a) if a.cost.is_finite() => a.cost,
            _ => PENALTY,
        }
    }
    fn start(&self) -> Vec<f64> {
        self.free.iter().map(|b| b.to_unit(b.start)).collect()
    }
}

/// A finished calibration.
#[derive(Debug, Clone, PartialEq)]
pub struct CalibrationResult {
    /// The law.
    pub model: ModelKind,
    /// The group label.
    pub group: String,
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
}

/// Run one calibration.
pub fn calibrate(cal: &Calibration, opts: &FitOptions) -> Result<CalibrationResult> {
    cal.validate()?;
    let t0 = Instant::now();
    let r = fit::minimize(cal, opts)?;
    let element = cal.element_at(&r.u)?;
    let assessment = cal.assess(&element)?;
    Ok(CalibrationResult {
        model: cal.model,
        group: cal.group.clone(),
        solver: opts.solver,
        objective: cal.objective,
        element,
        assessment,
        amplitudes: cal.amplitudes.clone(),
        evaluations: r.evaluations,
        seconds: t0.elapsed().as_secs_f64(),
        converged: r.converged,
        termination: r.termination,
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
        let b = ParamBound { name: "k".into(), start: 2e5, min: 1e4, max: 1e8 };
        assert!(b.is_log());
        assert!((b.from_unit(b.to_unit(2e5)) - 2e5).abs() < 1e-6);
        let a = ParamBound { name: "alpha".into(), start: 0.3, min: 0.0, max: 0.9 };
        assert!(!a.is_log());
        assert!((a.from_unit(0.5) - 0.45).abs() < 1e-15);
    }

    #[test]
    fn bound_outside_domain_is_named() {
        let a = ParamBound { name: "alpha".into(), start: 1.5, min: 0.0, max: 0.9 };
        let msg = a.validate().unwrap_err().to_string();
        assert!(msg.contains("alpha.start") && msg.contains("1.5"), "{msg}");
    }
}
