//! Linear spring–damper, the paper's reference element (Eq. 1):
//!
//! ```text
//! F = k δ + b δ̇
//! ```
//!
//! Energy per cycle of δ = X sin ωt: W = π b ω X².

use super::param::{check_all, LawParam, Param, Search};
use super::{Hysteresis, Sweep, Sweeper};
use crate::error::Result;

/// Parameters of the linear element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Linear {
    /// Stiffness k (N/m). Default 150 kN/m (group A of docs/model.md §3).
    pub k: f64,
    /// Viscous coefficient b (N s/m). Default 10 kN s/m (group A).
    pub b: f64,
}

impl Default for Linear {
    fn default() -> Self {
        Linear { k: 150e3, b: 10e3 }
    }
}

impl Linear {
    /// The law's parameters (the registry, [`super::param`]): k and b, both
    /// required; a response identification frees k and, as the damage
    /// parameter, b.
    pub const PARAMS: &'static [LawParam] =
        &[LawParam::required(Param::K).free(), LawParam::required(Param::B).damage(Search::Viscous)];
    /// Shape parameters identification reports: none.
    pub const REPORTED_SHAPE: &'static [Param] = &[];

    /// A parameter's value (NaN for one the law does not have).
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::K => self.k,
            Param::B => self.b,
            _ => f64::NAN,
        }
    }
    /// The element of parameter values `v`.
    pub fn from_values(v: impl Fn(Param) -> f64) -> Self {
        Linear { k: v(Param::K), b: v(Param::B) }
    }
    /// k and b in their ranges (docs/inputs.md).
    pub fn validate(&self) -> Result<()> {
        check_all(Self::PARAMS, |p| self.get(p))
    }
}

impl Hysteresis for Linear {
    #[inline]
    fn force(&self, delta: f64, delta_dot: f64, _z: f64) -> f64 {
        self.k * delta + self.b * delta_dot
    }
    #[inline]
    fn z_rate(&self, _: f64, _: f64, _: f64) -> f64 {
        0.0
    }
    fn sweeper(&self, _scale: f64) -> Box<dyn Sweeper + '_> {
        Box::new(NoState)
    }
    fn damping(&self) -> f64 {
        self.b
    }
    fn hysteretic_stiffness(&self) -> f64 {
        0.0
    }
    fn elastic_stiffness(&self) -> f64 {
        self.k
    }
    fn z_saturation(&self) -> f64 {
        0.0
    }
    fn has_state(&self) -> bool {
        false
    }
}

/// The sweeper of a law without internal state: z stays 0.
struct NoState;

impl Sweeper for NoState {
    fn sweep(&mut self, _d0: f64, _d1: f64, _z0: f64) -> Sweep {
        Sweep { z1: 0.0, integral: 0.0, dz1_dz0: 0.0, dintegral_dz0: 0.0 }
    }
}
