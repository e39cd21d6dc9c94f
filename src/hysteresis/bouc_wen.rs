//! Bouc–Wen element (paper Eqs. 2, 4–5):
//!
//! ```text
//! F = α k δ + (1 − α) k z + b δ̇
//! ż = (A − |z|ⁿ ψ) δ̇,      ψ = γ + β sgn(δ̇ z)
//! ```
//!
//! Loading (δ̇ z > 0): ψ = β + γ. With β + γ > 0, |z| saturates at
//! z_u = (A/(β+γ))^(1/n) (a softening loop, which the paper's calibration
//! requires); β + γ ≤ 0 gives a hardening loop, which identification and
//! simulation accept as long as z stays finite over the data. Unloading
//! ψ = γ − β must not exceed the loading ψ (β ≥ 0), or z runs away after a
//! reversal at saturation. References: R. Bouc (1967); Y.-K. Wen, J. Eng.
//! Mech. Div. ASCE 102 (1976) 249–263.

use super::smooth::Shape;
use super::check;
use super::param::{check_all, LawParam, Param};
use crate::error::Result;

/// Parameters of the Bouc–Wen element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoucWen {
    /// Stiffness k (N/m). Default 150 kN/m.
    pub k: f64,
    /// Stiffness ratio α (–), in [0, 1]. Default 0.2.
    pub alpha: f64,
    /// Sharpness exponent n (–), > 0. Default 1.
    pub n: f64,
    /// β (m⁻ⁿ). Default 250.
    pub beta: f64,
    /// γ (m⁻ⁿ); β + γ > 0. Default 250.
    pub gamma: f64,
    /// A (–), > 0. Default 1 (fixed in the paper).
    pub a: f64,
    /// Viscous coefficient b (N s/m). Default 0.
    pub b: f64,
}

impl Default for BoucWen {
    fn default() -> Self {
        BoucWen { k: 150e3, alpha: 0.2, n: 1.0, beta: 250.0, gamma: 250.0, a: 1.0, b: 0.0 }
    }
}

impl BoucWen {
    /// k and b, n and α in their ranges (docs/inputs.md), A > 0, β and γ
    /// finite with β ≥ 0 (unloading ψ = γ − β may not exceed loading
    /// ψ = γ + β, or z runs away on unloading). A loading ψ ≤ 0, a
    /// hardening loop, is accepted: saturation is a rule of the calibration
    /// only.
    pub fn validate(&self) -> Result<()> {
        check_all(Self::PARAMS, |p| self.get(p))?;
        check::no_runaway(Param::Beta.name(), self.beta)
    }
    /// The law's parameters (the registry, [`super::param`]): k, α, n, β, γ
    /// required and calibrated; A (1) and b (0) optional.
    pub const PARAMS: &'static [LawParam] = &[
        LawParam::required(Param::K).calibrated().free(),
        LawParam::required(Param::Alpha).calibrated().free(),
        LawParam::required(Param::N).calibrated(),
        LawParam::required(Param::Beta).calibrated(),
        LawParam::required(Param::Gamma).calibrated(),
        LawParam::optional(Param::A, 1.0),
        LawParam::optional(Param::B, 0.0),
    ];
    /// Shape parameters identification reports: n, β, γ.
    pub const REPORTED_SHAPE: &'static [Param] = &[Param::N, Param::Beta, Param::Gamma];
    /// A parameter's value (NaN for one the law does not have).
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::K => self.k,
            Param::Alpha => self.alpha,
            Param::N => self.n,
            Param::Beta => self.beta,
            Param::Gamma => self.gamma,
            Param::A => self.a,
            Param::B => self.b,
            _ => f64::NAN,
        }
    }
    /// The element of parameter values `v`.
    pub fn from_values(v: impl Fn(Param) -> f64) -> Self {
        BoucWen {
            k: v(Param::K),
            alpha: v(Param::Alpha),
            n: v(Param::N),
            beta: v(Param::Beta),
            gamma: v(Param::Gamma),
            a: v(Param::A),
            b: v(Param::B),
        }
    }
}

impl Shape for BoucWen {
    fn a(&self) -> f64 {
        self.a
    }
    fn n(&self) -> f64 {
        self.n
    }
    #[inline]
    fn psi(&self, _s_delta: f64, s_dir: f64, s_z: f64) -> f64 {
        self.gamma + self.beta * s_dir * s_z
    }
}

crate::impl_smooth_hysteresis!(BoucWen);
