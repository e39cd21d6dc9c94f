//! The six element laws of hysfit and the trait they share: the paper's
//! five and the degrading, pinching Bouc–Wen–Baber–Noori law.
//!
//! Every element maps a deflection history δ(t) (extension positive, m) to a
//! force F (tension positive, N). The nonlinear laws carry one internal
//! displacement z (m):
//!
//! ```text
//! F = α k δ + (1 − α) k z + b δ̇
//! ```
//!
//! | law | file | ż |
//! |---|---|---|
//! | linear | [`linear`] | none: F = k δ + b δ̇ |
//! | bilinear | [`bilinear`] | elastic–perfectly-plastic z, yield at ±x_y |
//! | Bouc–Wen | [`bouc_wen`] | (A − \|z\|ⁿ ψ) δ̇, ψ = γ + β sgn(δ̇ z) |
//! | Wang–Wen | [`wang_wen`] | ψ = γ + β sgn(δ̇ z) + φ [sgn δ̇ + sgn z] |
//! | generalised Bouc–Wen | [`generalized`] | ψ = c (s · β⃗) |
//! | Bouc–Wen–Baber–Noori | [`bwbn`] | h(z, ε) (A(ε) − ν(ε) \|z\|ⁿ ψ) δ̇ / η(ε), with ε̇ = (1 − α) k z δ̇ |
//!
//! The same [`Hysteresis`] trait serves the energy-per-cycle computation
//! ([`energy`]) and the time-domain right-hand side of a vehicle: `force`
//! and `z_rate` are the law in time, `sweep` is the same law written in δ
//! (all nonlinear laws here are rate independent, so along a monotone path z
//! is a function of δ alone).
//!
//! Reference: Sága, Minárik, Vaško, Majko, CMES 146(3), 2026, §2 (Eqs. 1–10);
//! signs as restated in hysfit's docs/model.md §1.

pub mod bilinear;
pub mod bouc_wen;
pub mod bwbn;
pub mod energy;
pub mod generalized;
pub mod linear;
pub mod master;
pub mod param;
pub mod smooth;
pub mod spec;
pub mod trace;
pub mod wang_wen;

pub use bilinear::Bilinear;
pub use bouc_wen::BoucWen;
pub use bwbn::BoucWenBaberNoori;
pub use generalized::GeneralizedBoucWen;
pub use linear::Linear;
pub use param::{LawParam, Param};
pub use spec::ElementSpec;
pub use wang_wen::WangWen;

use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;

/// Result of advancing a rate-independent law along a monotone δ path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sweep {
    /// z at the end of the path (m).
    pub z1: f64,
    /// ∫ z dδ along the path, signed by the direction of δ (m²).
    pub integral: f64,
    /// ∂z1/∂z0, the sensitivity of the end state to the start state (–).
    pub dz1_dz0: f64,
    /// ∂(∫ z dδ)/∂z0 (m).
    pub dintegral_dz0: f64,
}

/// Advances z along monotone δ paths; may cache work between calls (the
/// smooth laws keep their master curves, see [`smooth`]).
pub trait Sweeper {
    /// Advance z along the monotone path δ: `d0 → d1` (m) from `z0` (m).
    fn sweep(&mut self, d0: f64, d1: f64, z0: f64) -> Sweep;
}

/// A suspension element law.
pub trait Hysteresis {
    /// Force F(δ, δ̇, z) in N (tension positive).
    fn force(&self, delta: f64, delta_dot: f64, z: f64) -> f64;
    /// ż(δ, δ̇, z) in m/s; identically zero for a law without internal state.
    fn z_rate(&self, delta: f64, delta_dot: f64, z: f64) -> f64;
    /// A [`Sweeper`] for this law; `scale` (m) is the largest path length of
    /// interest (it sets absolute tolerances). Exact for piecewise-linear
    /// laws; smooth laws are integrated to a relative tolerance of 1e-10 ([`smooth::SWEEP_RTOL`]).
    fn sweeper(&self, scale: f64) -> Box<dyn Sweeper + '_>;
    /// Advance z along one monotone path `d0 → d1` from `z0` (a fresh
    /// [`Sweeper`]; use [`Hysteresis::sweeper`] for many paths).
    fn sweep(&self, d0: f64, d1: f64, z0: f64) -> Sweep {
        self.sweeper((d1 - d0).abs()).sweep(d0, d1, z0)
    }
    /// Viscous coefficient b (N s/m).
    fn damping(&self) -> f64;
    /// Weight of z in the force, (1 − α) k (N/m); 0 for the linear law.
    fn hysteretic_stiffness(&self) -> f64;
    /// Elastic part α k (N/m); k for the linear law.
    fn elastic_stiffness(&self) -> f64;
    /// Bound of |z| reached from inside (m): x_y, (A/ψ)^(1/n) or ∞.
    fn z_saturation(&self) -> f64;
    /// Whether the law carries the internal state z.
    fn has_state(&self) -> bool {
        true
    }
    /// Whether ż also depends on the hysteretic energy dissipated,
    /// ε = ∫ (1 − α) k z dδ (J), a second state (the degrading `bwbn`).
    fn degrades(&self) -> bool {
        false
    }
    /// ż in a frozen regime at energy state ε (J), in m/s; a law that does
    /// not degrade ignores ε.
    #[inline]
    fn z_rate_eps(&self, regime: i8, delta: f64, delta_dot: f64, z: f64, _eps: f64) -> f64 {
        self.z_rate_in(regime, delta, delta_dot, z)
    }
    /// The exponent n of the power |z|ⁿ in ż (–), for a law that has one
    /// (the smooth laws, bwbn). With [`Hysteresis::z_rate_in_pow`] it
    /// splits ż at its library call: a caller with many elements (the
    /// vehicle) makes the calls in a row, where they overlap, instead of
    /// one between each element's arithmetic.
    fn z_exponent(&self) -> Option<f64> {
        None
    }
    /// [`Hysteresis::z_rate_in`] given `zn` = |z|ⁿ, n from
    /// [`Hysteresis::z_exponent`] (any value for a law without): the same
    /// bits.
    #[inline]
    fn z_rate_in_pow(&self, regime: i8, delta: f64, delta_dot: f64, z: f64, _zn: f64) -> f64 {
        self.z_rate_in(regime, delta, delta_dot, z)
    }
    /// [`Hysteresis::z_rate_eps`] given `zn` = |z|ⁿ; a law that does not
    /// degrade ignores ε.
    #[inline]
    fn z_rate_eps_pow(&self, regime: i8, delta: f64, delta_dot: f64, z: f64, _eps: f64, zn: f64) -> f64 {
        self.z_rate_in_pow(regime, delta, delta_dot, z, zn)
    }
    /// The smallest |z| at which z saturates on some loading branch (m);
    /// [`Hysteresis::z_saturation`] for laws with one value.
    fn z_saturation_min(&self) -> f64 {
        self.z_saturation()
    }

    // Regimes for time-domain integration. Where ż is discontinuous (a
    // bilinear yield, the sgn(δ) terms of gbw), a simulation freezes the
    // regime during a step, watches `guard` (positive while the regime
    // holds), and calls `switch` at the located crossing. Laws whose ż is
    // continuous keep the defaults: one regime, never a switch.

    /// Whether the law has regimes to switch (the bilinear yield, gbw's
    /// sgn δ). False: `guard` is positive everywhere and a simulation need
    /// not evaluate it.
    fn switches(&self) -> bool {
        false
    }
    /// The regime at (δ, δ̇, z).
    fn regime(&self, _delta: f64, _delta_dot: f64, _z: f64) -> i8 {
        0
    }
    /// ż in a frozen regime (m/s).
    #[inline]
    fn z_rate_in(&self, _regime: i8, delta: f64, delta_dot: f64, z: f64) -> f64 {
        self.z_rate(delta, delta_dot, z)
    }
    /// Positive while `regime` holds.
    #[inline]
    fn guard(&self, _regime: i8, _delta: f64, _delta_dot: f64, _z: f64) -> f64 {
        1.0
    }
    /// The regime after its guard reached zero, and z snapped onto the switch.
    fn switch(&self, regime: i8, _delta: f64, _delta_dot: f64, z: f64) -> (i8, f64) {
        (regime, z)
    }
    /// The regime a step that ended at (δ, δ̇, z) in `regime` hands to the
    /// next one, for a law that leaves a regime where ż stays continuous
    /// (the bilinear law's unloading at δ̇ = 0): such a change needs no
    /// located event, only its regime's ż written for both sides of it.
    /// Default: the regime stays.
    fn settle(&self, regime: i8, _delta: f64, _delta_dot: f64, _z: f64) -> i8 {
        regime
    }
}

/// The three coefficients of every law's force, F = k_e δ + k_h z + b δ̇:
/// k_e = α k (k for the linear law), k_h = (1 − α) k (0 for the linear
/// law) and b. Taken once from an element ([`ForceCoefficients::of`]), they
/// give its force, ε̇, dissipated power and stored energy with no dispatch
/// on its law: the vehicle's right-hand side evaluates them millions of
/// times a ride.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ForceCoefficients {
    /// Elastic stiffness k_e = α k (N/m).
    pub elastic: f64,
    /// Weight of z, k_h = (1 − α) k (N/m).
    pub hysteretic: f64,
    /// Viscous coefficient b (N s/m).
    pub damping: f64,
}

impl ForceCoefficients {
    /// The coefficients of `law`.
    pub fn of(law: &impl Hysteresis) -> Self {
        ForceCoefficients { elastic: law.elastic_stiffness(), hysteretic: law.hysteretic_stiffness(), damping: law.damping() }
    }
    /// F = k_e δ + k_h z + b δ̇ (N), the same bits as [`Hysteresis::force`].
    #[inline]
    pub fn force(&self, delta: f64, delta_dot: f64, z: f64) -> f64 {
        self.elastic * delta + self.hysteretic * z + self.damping * delta_dot
    }
    /// ε̇ = k_h z δ̇ (W): the rate of the hysteretic energy.
    #[inline]
    pub fn eps_rate(&self, delta_dot: f64, z: f64) -> f64 {
        self.hysteretic * z * delta_dot
    }
    /// Energy stored at (δ, z), ½ k_e δ² + ½ k_h z² (J); with
    /// [`ForceCoefficients::dissipation_rate`] it closes the energy balance
    /// F δ̇ = d(stored)/dt + dissipation.
    #[inline]
    pub fn stored_energy(&self, delta: f64, z: f64) -> f64 {
        0.5 * self.elastic * delta * delta + 0.5 * self.hysteretic * z * z
    }
    /// Power dissipated, b δ̇² + k_h z (δ̇ − ż) (W).
    #[inline]
    pub fn dissipation_rate(&self, delta_dot: f64, z: f64, z_dot: f64) -> f64 {
        self.damping * delta_dot * delta_dot + self.hysteretic * z * (delta_dot - z_dot)
    }
}

/// The common force law of the nonlinear elements, F = αkδ + (1−α)kz + bδ̇.
#[inline]
pub fn hysteretic_force(k: f64, alpha: f64, b: f64, delta: f64, delta_dot: f64, z: f64) -> f64 {
    alpha * k * delta + (1.0 - alpha) * k * z + b * delta_dot
}

/// Sign with sgn(0) = 0 (as MATLAB's `sign`).
#[inline]
pub fn sgn(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The law's name as used in files, on the command line and in JSON.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ModelKind {
    /// Linear spring–damper.
    Linear,
    /// Bilinear (elastic–perfectly-plastic z).
    Bilinear,
    /// Bouc–Wen.
    Bw,
    /// Wang–Wen (asymmetric Bouc–Wen).
    Ww,
    /// Generalised Bouc–Wen (Song & Der Kiureghian).
    Gbw,
    /// Bouc–Wen–Baber–Noori: Bouc–Wen with degradation and pinching.
    Bwbn,
}

impl ModelKind {
    /// The paper's five laws, linear first: what `--model all` means.
    pub const ALL: [ModelKind; 5] = [ModelKind::Linear, ModelKind::Bilinear, ModelKind::Bw, ModelKind::Ww, ModelKind::Gbw];
    /// The paper's four nonlinear laws.
    pub const NONLINEAR: [ModelKind; 4] = [ModelKind::Bilinear, ModelKind::Bw, ModelKind::Ww, ModelKind::Gbw];
    /// Every law hysfit has: the paper's five and `bwbn`.
    pub const EVERY: [ModelKind; 6] =
        [ModelKind::Linear, ModelKind::Bilinear, ModelKind::Bw, ModelKind::Ww, ModelKind::Gbw, ModelKind::Bwbn];

    /// The law's entry in [`LAWS`].
    pub fn info(self) -> &'static LawInfo {
        &LAWS[self as usize]
    }

    /// Short name (`linear`, `bilinear`, `bw`, `ww`, `gbw`).
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// The law's parameters, as its file declares them (the registry).
    pub fn params(self) -> &'static [LawParam] {
        self.info().params
    }

    /// The law's parameter `p`, if it has one.
    pub fn param(self, p: Param) -> Option<&'static LawParam> {
        self.params().iter().find(|l| l.param == p)
    }

    /// Whether the law has parameter `p`.
    pub fn has(self, p: Param) -> bool {
        self.param(p).is_some()
    }

    /// The scalar parameters of the law, in registry order.
    pub fn param_list(self) -> Vec<Param> {
        self.params().iter().map(|l| l.param).collect()
    }

    /// The parameters the paper's energy calibration searches
    /// (docs/model.md §2).
    pub fn calibrated(self) -> Vec<Param> {
        self.params().iter().filter(|l| l.calibrated).map(|l| l.param).collect()
    }

    /// The shape parameters identification reports, after k and α
    /// (bilinear x_y; bw n, β, γ; ww and φ; gbw n, ψ₁…ψ₆).
    pub fn reported_shape(self) -> &'static [Param] {
        self.info().reported_shape
    }

    /// Human name for tables and plots.
    pub fn long_name(self) -> &'static str {
        self.info().long_name
    }
}

/// What hysfit knows of a law: its names and its parameter tables.
#[derive(Debug)]
pub struct LawInfo {
    /// The law.
    pub kind: ModelKind,
    /// Short name in files, on the command line and in JSON.
    pub name: &'static str,
    /// Human name for tables and plots.
    pub long_name: &'static str,
    /// Its parameters (the law file's `PARAMS`).
    pub params: &'static [LawParam],
    /// The shape parameters identification reports (`REPORTED_SHAPE`).
    pub reported_shape: &'static [Param],
}

/// Every law, in [`ModelKind`] order: one line each.
pub const LAWS: [LawInfo; 6] = [
    law(ModelKind::Linear, "linear", "linear", Linear::PARAMS, Linear::REPORTED_SHAPE),
    law(ModelKind::Bilinear, "bilinear", "bilinear", Bilinear::PARAMS, Bilinear::REPORTED_SHAPE),
    law(ModelKind::Bw, "bw", "Bouc-Wen", BoucWen::PARAMS, BoucWen::REPORTED_SHAPE),
    law(ModelKind::Ww, "ww", "Wang-Wen", WangWen::PARAMS, WangWen::REPORTED_SHAPE),
    law(ModelKind::Gbw, "gbw", "generalised Bouc-Wen", GeneralizedBoucWen::PARAMS, GeneralizedBoucWen::REPORTED_SHAPE),
    law(ModelKind::Bwbn, "bwbn", "Bouc-Wen-Baber-Noori", BoucWenBaberNoori::PARAMS, BoucWenBaberNoori::REPORTED_SHAPE),
];

const fn law(
    kind: ModelKind,
    name: &'static str,
    long_name: &'static str,
    params: &'static [LawParam],
    reported_shape: &'static [Param],
) -> LawInfo {
    LawInfo { kind, name, long_name, params, reported_shape }
}

impl fmt::Display for ModelKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for ModelKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        ModelKind::EVERY
            .iter()
            .copied()
            .find(|m| m.name() == s)
            .ok_or_else(|| {
                let names: Vec<&str> = LAWS.iter().map(|l| l.name).collect();
                Error::Spec(format!("unknown model `{s}`: expected one of {}", names.join(", ")))
            })
    }
}

/// One element of any law (enum dispatch: no virtual calls in the ODE loop).
#[derive(Debug, Clone, PartialEq)]
pub enum Element {
    /// See [`Linear`].
    Linear(Linear),
    /// See [`Bilinear`].
    Bilinear(Bilinear),
    /// See [`BoucWen`].
    Bw(BoucWen),
    /// See [`WangWen`].
    Ww(WangWen),
    /// See [`GeneralizedBoucWen`].
    Gbw(GeneralizedBoucWen),
    /// See [`BoucWenBaberNoori`].
    Bwbn(BoucWenBaberNoori),
}

macro_rules! dispatch {
    ($self:ident, $e:ident => $body:expr) => {
        match $self {
            Element::Linear($e) => $body,
            Element::Bilinear($e) => $body,
            Element::Bw($e) => $body,
            Element::Ww($e) => $body,
            Element::Gbw($e) => $body,
            Element::Bwbn($e) => $body,
        }
    };
}

impl Element {
    /// Which law this is.
    pub fn kind(&self) -> ModelKind {
        match self {
            Element::Linear(_) => ModelKind::Linear,
            Element::Bilinear(_) => ModelKind::Bilinear,
            Element::Bw(_) => ModelKind::Bw,
            Element::Ww(_) => ModelKind::Ww,
            Element::Gbw(_) => ModelKind::Gbw,
            Element::Bwbn(_) => ModelKind::Bwbn,
        }
    }

    /// Check every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        dispatch!(self, e => e.validate())
    }

    /// The shape of a smooth law (Bouc–Wen, Wang–Wen, generalised): the
    /// rate-independent form its z follows ([`smooth::Shape`]); None for
    /// the others.
    pub fn shape(&self) -> Option<&dyn smooth::Shape> {
        match self {
            Element::Bw(e) => Some(e),
            Element::Ww(e) => Some(e),
            Element::Gbw(e) => Some(e),
            _ => None,
        }
    }

    /// A scalar parameter's value (SI; NaN for one the law does not have).
    pub fn get(&self, p: Param) -> f64 {
        dispatch!(self, e => e.get(p))
    }

    /// The scalar parameters as (name, SI value) pairs, in the law's
    /// registry order.
    pub fn params(&self) -> Vec<(&'static str, f64)> {
        self.kind().params().iter().map(|l| (l.param.name(), self.get(l.param))).collect()
    }

    /// The element of law `model` with scalar values `v` (and, for gbw, the
    /// shape vector `beta_vec`), not yet validated.
    pub fn from_values(model: ModelKind, v: impl Fn(Param) -> f64, beta_vec: [f64; 6]) -> Element {
        match model {
            ModelKind::Linear => Element::Linear(Linear::from_values(v)),
            ModelKind::Bilinear => Element::Bilinear(Bilinear::from_values(v)),
            ModelKind::Bw => Element::Bw(BoucWen::from_values(v)),
            ModelKind::Ww => Element::Ww(WangWen::from_values(v)),
            ModelKind::Gbw => Element::Gbw(GeneralizedBoucWen::from_values(v, beta_vec)),
            ModelKind::Bwbn => Element::Bwbn(BoucWenBaberNoori::from_values(v)),
        }
    }
}

impl Hysteresis for Element {
    #[inline]
    fn force(&self, delta: f64, delta_dot: f64, z: f64) -> f64 {
        dispatch!(self, e => e.force(delta, delta_dot, z))
    }
    #[inline]
    fn z_rate(&self, delta: f64, delta_dot: f64, z: f64) -> f64 {
        dispatch!(self, e => e.z_rate(delta, delta_dot, z))
    }
    fn sweeper(&self, scale: f64) -> Box<dyn Sweeper + '_> {
        dispatch!(self, e => e.sweeper(scale))
    }
    fn damping(&self) -> f64 {
        dispatch!(self, e => e.damping())
    }
    fn hysteretic_stiffness(&self) -> f64 {
        dispatch!(self, e => e.hysteretic_stiffness())
    }
    fn elastic_stiffness(&self) -> f64 {
        dispatch!(self, e => e.elastic_stiffness())
    }
    fn z_saturation(&self) -> f64 {
        dispatch!(self, e => e.z_saturation())
    }
    fn z_saturation_min(&self) -> f64 {
        dispatch!(self, e => e.z_saturation_min())
    }
    fn has_state(&self) -> bool {
        dispatch!(self, e => e.has_state())
    }
    fn degrades(&self) -> bool {
        dispatch!(self, e => e.degrades())
    }
    #[inline]
    fn z_rate_eps(&self, regime: i8, delta: f64, delta_dot: f64, z: f64, eps: f64) -> f64 {
        dispatch!(self, e => e.z_rate_eps(regime, delta, delta_dot, z, eps))
    }
    fn z_exponent(&self) -> Option<f64> {
        dispatch!(self, e => e.z_exponent())
    }
    #[inline]
    fn z_rate_in_pow(&self, regime: i8, delta: f64, delta_dot: f64, z: f64, zn: f64) -> f64 {
        dispatch!(self, e => e.z_rate_in_pow(regime, delta, delta_dot, z, zn))
    }
    #[inline]
    fn z_rate_eps_pow(&self, regime: i8, delta: f64, delta_dot: f64, z: f64, eps: f64, zn: f64) -> f64 {
        dispatch!(self, e => e.z_rate_eps_pow(regime, delta, delta_dot, z, eps, zn))
    }
    fn switches(&self) -> bool {
        dispatch!(self, e => e.switches())
    }
    #[inline]
    fn regime(&self, delta: f64, delta_dot: f64, z: f64) -> i8 {
        dispatch!(self, e => e.regime(delta, delta_dot, z))
    }
    #[inline]
    fn z_rate_in(&self, regime: i8, delta: f64, delta_dot: f64, z: f64) -> f64 {
        dispatch!(self, e => e.z_rate_in(regime, delta, delta_dot, z))
    }
    #[inline]
    fn guard(&self, regime: i8, delta: f64, delta_dot: f64, z: f64) -> f64 {
        dispatch!(self, e => e.guard(regime, delta, delta_dot, z))
    }
    fn switch(&self, regime: i8, delta: f64, delta_dot: f64, z: f64) -> (i8, f64) {
        dispatch!(self, e => e.switch(regime, delta, delta_dot, z))
    }
    fn settle(&self, regime: i8, delta: f64, delta_dot: f64, z: f64) -> i8 {
        dispatch!(self, e => e.settle(regime, delta, delta_dot, z))
    }
}

/// Shared parameter checks; each names the parameter, its value and the range.
pub(crate) mod check {
    use crate::error::{Error, Result};

    /// k > 0, finite.
    pub fn positive(name: &str, v: f64) -> Result<()> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(Error::param(name, v, "must be finite and > 0"))
        }
    }
    /// Any finite value.
    pub fn finite(name: &str, v: f64) -> Result<()> {
        if v.is_finite() {
            Ok(())
        } else {
            Err(Error::param(name, v, "must be finite"))
        }
    }
    /// Unloading must not push |z| beyond the loading saturation: a value
    /// that has to be ≥ 0 (e.g. β for Bouc–Wen).
    pub fn no_runaway(name: &str, v: f64) -> Result<()> {
        if v.is_finite() && v >= 0.0 {
            Ok(())
        } else {
            Err(Error::param(
                name,
                v,
                "must be >= 0: ψ on unloading may not exceed ψ on loading, or z runs away on unloading",
            ))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_law_table_is_in_model_order_and_complete() {
        assert_eq!(LAWS.len(), ModelKind::EVERY.len());
        assert_eq!(ModelKind::EVERY[..5], ModelKind::ALL);
        for (l, m) in LAWS.iter().zip(ModelKind::EVERY) {
            assert_eq!(l.kind, m);
            assert_eq!(l.name.parse::<ModelKind>().unwrap(), m);
            // every law has k; a nonlinear law has α; required parameters
            // are the ones without a default
            assert!(m.has(Param::K));
            assert_eq!(m.has(Param::Alpha), m != ModelKind::Linear);
            // the default element of each law reads back through its table
            let e = Element::from_values(m, |p| m.param(p).and_then(|l| l.default).unwrap_or(0.5), generalized::DEFAULT_BETA_VEC);
            assert_eq!(e.kind(), m);
            for lp in m.params() {
                assert!(!e.get(lp.param).is_nan(), "{m}: {} missing", lp.param);
            }
        }
        assert_eq!(ModelKind::Gbw.calibrated(), [Param::K, Param::Alpha, Param::N, Param::C]);
        assert!("bwx".parse::<ModelKind>().unwrap_err().to_string().contains("linear, bilinear, bw, ww, gbw, bwbn"));
    }

    #[test]
    fn force_coefficients_give_each_laws_force_power_and_energy_bit_for_bit() {
        // the vehicle takes F, ε̇, the dissipated power and the stored
        // energy from the three coefficients: F must be each law's own
        // value exactly, or a ride would depend on which path computed it,
        // and the energies the textbook forms in the law's α k, (1 − α) k, b
        let mut checked = 0;
        for m in ModelKind::EVERY {
            let e = Element::from_values(m, |p| m.param(p).and_then(|l| l.default).unwrap_or(0.3), generalized::DEFAULT_BETA_VEC);
            let c = ForceCoefficients::of(&e);
            for &d in &[-7e-3, -1e-4, 0.0, 2.5e-3, 1.1e-2] {
                for &dd in &[-0.3, 0.0, 4e-2] {
                    for &z in &[-3e-3, 0.0, 1e-3] {
                        let z = if e.has_state() { z } else { 0.0 };
                        assert_eq!(c.force(d, dd, z).to_bits(), e.force(d, dd, z).to_bits(), "{m}: F({d}, {dd}, {z})");
                        let zd = 0.37 * dd;
                        let (ke, kh, b) = (e.elastic_stiffness(), e.hysteretic_stiffness(), e.damping());
                        let power = b * dd * dd + kh * z * (dd - zd);
                        assert_eq!(c.dissipation_rate(dd, z, zd).to_bits(), power.to_bits(), "{m}");
                        let stored = 0.5 * ke * d * d + 0.5 * kh * z * z;
                        assert_eq!(c.stored_energy(d, z).to_bits(), stored.to_bits(), "{m}");
                        assert_eq!(c.eps_rate(dd, z), e.hysteretic_stiffness() * z * dd, "{m}");
                        checked += 1;
                    }
                }
            }
        }
        assert_eq!(checked, 6 * 45);
    }

    #[test]
    fn z_rate_split_at_its_power_gives_the_same_bits() {
        // the vehicle computes |z|ⁿ of all elements first, then each ż:
        // the split must not change a bit, for every law, regime and ε
        use bwbn::{Anchor, BoucWenBaberNoori};
        let worn = BoucWenBaberNoori { delta_nu: 1e-4, delta_eta: 5e-5, zeta_s: 0.3, p: 1e-2, q: 0.1, psi_p: 1e-3, lambda: 0.5, ..Default::default() };
        let mut laws: Vec<Element> = ModelKind::EVERY
            .iter()
            .map(|&m| Element::from_values(m, |p| m.param(p).and_then(|l| l.default).unwrap_or(0.3), generalized::DEFAULT_BETA_VEC))
            .collect();
        laws.push(Element::Bwbn(worn));
        let mut with_power = 0;
        for e in &laws {
            let n = e.z_exponent();
            assert_eq!(n.is_some(), e.has_state() && !matches!(e, Element::Bilinear(_)), "{}", e.kind());
            for &d in &[-4e-3, 0.0, 2e-3] {
                for &dd in &[-0.2, 0.0, 0.05] {
                    for &z in &[-2e-3f64, -1e-4, 0.0, 6e-4, 3e-3] {
                        let zn = n.map_or(f64::NAN, |n| z.abs().powf(n));
                        for regime in [-1, 0, 1] {
                            let want = e.z_rate_in(regime, d, dd, z);
                            assert_eq!(e.z_rate_in_pow(regime, d, dd, z, zn).to_bits(), want.to_bits(), "{}", e.kind());
                            for eps in [0.0, 3.0, 250.0] {
                                let want = e.z_rate_eps(regime, d, dd, z, eps);
                                assert_eq!(e.z_rate_eps_pow(regime, d, dd, z, eps, zn).to_bits(), want.to_bits(), "{}", e.kind());
                            }
                        }
                        with_power += n.is_some() as usize;
                    }
                }
            }
        }
        assert_eq!(with_power, 5 * 45);
        // bwbn's vehicle path: the coefficients from expansion points
        // (equal to the direct ones to 4e-15 of their scale), the Gaussian
        // apart; against ż of the direct coefficients
        let mut anchor = Anchor::default();
        for &eps in &[0.0, 1.0, 40.0, 39.9, 700.0] {
            for &dd in &[-0.1, 0.03] {
                for &z in &[-2e-3, 0.0, 4e-4, 9e-4] {
                    let want = worn.rates(dd, bwbn::State { z, eps }).0;
                    let got = worn.z_rate_near(dd, z, eps, &mut anchor);
                    assert!((got - want).abs() <= 1e-14 * want.abs().max(1e-6), "eps {eps} z {z}: {got} vs {want}");
                }
            }
        }
    }
}
