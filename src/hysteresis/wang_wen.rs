//! Wang–Wen element, the asymmetric Bouc–Wen law (paper Eqs. 2, 4, 7):
//!
//! ```text
//! F = α k δ + (1 − α) k z + b δ̇
//! ż = (A − |z|ⁿ ψ) δ̇,      ψ = γ + β sgn(δ̇ z) + φ [sgn(δ̇) + sgn(z)]
//! ```
//!
//! Phase values: ψ₁ = γ + β + 2φ (δ̇ > 0, z > 0), ψ₂ = γ − β (δ̇ z < 0),
//! ψ₃ = γ + β − 2φ (δ̇ < 0, z < 0). ψ₁, ψ₃ > 0 saturate |z| (the paper's
//! calibration requires it; identification and simulation accept hardening
//! values ≤ 0 while z stays finite), and ψ₂ may not exceed either
//! (β ≥ |φ|), or z runs away after a reversal at saturation. φ ≠ 0 makes the
//! loop asymmetric. Reference: C.-H. Wang, Y.-K. Wen, J. Struct. Eng. 126(10)
//! (2000) 1160–1168.

use super::smooth::Shape;
use super::check;
use super::param::{check_all, LawParam, Param, Search};
use crate::error::Result;

/// Parameters of the Wang–Wen element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WangWen {
    /// Stiffness k (N/m). Default 150 kN/m.
    pub k: f64,
    /// Stiffness ratio α (–), in [0, 1]. Default 0.2.
    pub alpha: f64,
    /// Sharpness exponent n (–), > 0. Default 1.
    pub n: f64,
    /// β (m⁻ⁿ). Default 250.
    pub beta: f64,
    /// γ (m⁻ⁿ). Default 250.
    pub gamma: f64,
    /// Asymmetry φ (m⁻ⁿ); γ + β ± 2φ > 0. Default 50.
    pub phi: f64,
    /// A (–), > 0. Default 1.
    pub a: f64,
    /// Viscous coefficient b (N s/m). Default 0.
    pub b: f64,
}

impl Default for WangWen {
    fn default() -> Self {
        WangWen { k: 150e3, alpha: 0.2, n: 1.0, beta: 250.0, gamma: 250.0, phi: 50.0, a: 1.0, b: 0.0 }
    }
}

impl WangWen {
    /// k and b, n and α in their ranges (docs/inputs.md), A > 0, β, γ, φ
    /// finite with β ≥ |φ| (no unloading ψ above a loading one). Hardening
    /// loading values are accepted: saturation is a rule of the calibration
    /// only.
    pub fn validate(&self) -> Result<()> {
        check_all(Self::PARAMS, |p| self.get(p))?;
        check::no_runaway(&format!("{}-|{}|", Param::Beta, Param::Phi), self.beta - self.phi.abs())
    }
    /// The law's parameters (the registry, [`super::param`]): k, α, n, β, γ
    /// and the damage parameter φ required and calibrated; A (1) and b (0)
    /// optional.
    pub const PARAMS: &'static [LawParam] = &[
        LawParam::required(Param::K).calibrated().free(),
        LawParam::required(Param::Alpha).calibrated().free(),
        LawParam::required(Param::N).calibrated(),
        LawParam::required(Param::Beta).calibrated(),
        LawParam::required(Param::Gamma).calibrated(),
        LawParam::required(Param::Phi).calibrated().damage(Search::SymmetricBeta),
        LawParam::optional(Param::A, 1.0),
        LawParam::optional(Param::B, 0.0),
    ];
    /// Shape parameters identification reports: n, β, γ, φ.
    pub const REPORTED_SHAPE: &'static [Param] = &[Param::N, Param::Beta, Param::Gamma, Param::Phi];
    /// A parameter's value (NaN for one the law does not have).
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::K => self.k,
            Param::Alpha => self.alpha,
            Param::N => self.n,
            Param::Beta => self.beta,
            Param::Gamma => self.gamma,
            Param::Phi => self.phi,
            Param::A => self.a,
            Param::B => self.b,
            _ => f64::NAN,
        }
    }
    /// The element of parameter values `v`.
    pub fn from_values(v: impl Fn(Param) -> f64) -> Self {
        WangWen {
            k: v(Param::K),
            alpha: v(Param::Alpha),
            n: v(Param::N),
            beta: v(Param::Beta),
            gamma: v(Param::Gamma),
            phi: v(Param::Phi),
            a: v(Param::A),
            b: v(Param::B),
        }
    }
}

impl Shape for WangWen {
    fn a(&self) -> f64 {
        self.a
    }
    fn n(&self) -> f64 {
        self.n
    }
    #[inline]
    fn psi(&self, _s_delta: f64, s_dir: f64, s_z: f64) -> f64 {
        self.gamma + self.beta * s_dir * s_z + self.phi * (s_dir + s_z)
    }
}

crate::impl_smooth_hysteresis!(WangWen);
