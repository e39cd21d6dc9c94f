//! Generalised Bouc–Wen element (paper Eqs. 9–10, 12; Song & Der Kiureghian
//! 2006):
//!
//! ```text
//! F = α k δ + (1 − α) k z + b δ̇
//! ż = (A − |z|ⁿ ψ) δ̇,      ψ = c (s · β⃗)
//! s = [sgn(δ̇ z), sgn(δ δ̇), sgn(δ z), sgn(δ), sgn(δ̇), sgn(z)]
//! ```
//!
//! **Order of s.** hysfit uses the paper's order everywhere (above). Song &
//! Der Kiureghian order the last three as sgn(δ̇), sgn(z), sgn(δ).
//!
//! The six loop phases, numbered by the signs (δ, δ̇, z), are
//! 1 (+,+,+), 2 (+,−,+), 3 (+,−,−), 4 (−,−,−), 5 (−,+,−), 6 (−,+,+); in
//! phase i, s · β⃗ = ψᵢ. Given ψ₁…ψ₆, β⃗ solves the 6×6 system
//! [`GeneralizedBoucWen::beta_from_psi`] (nalgebra LU; determinant −128). The
//! loading phases 1, 3, 4, 6 (δ̇ z > 0) saturate where c ψᵢ > 0 (the paper's
//! calibration requires it; identification and simulation also accept
//! hardening phases, c ψᵢ ≤ 0), and no unloading ψ may exceed the smallest
//! loading ψ of the same sign of z (else z runs away after a reversal).
//!
//! Identities (tested): β⃗ = [β+γ, −γ, γ, 0, 0, 0] gives Bouc–Wen, and
//! [β+γ, −γ, γ, 0, φ, φ] gives Wang–Wen, within the six phases.
//!
//! Default shape (an assumption, docs/model.md §1): β⃗ = [0.470, −0.118, 0.0294,
//! −0.112, 0.115, −0.121], the example vector public code attributes to Song &
//! Der Kiureghian (2006), not verified against that paper.
//!
//! Reference: J. Song, A. Der Kiureghian, J. Eng. Mech. 132(6) (2006) 610–618.

use super::smooth::Shape;
use super::check;
use super::param::{check_all, LawParam, Param, Search};
use crate::error::{Error, Result};
use nalgebra::{Matrix6, Vector6};

/// The default shape β⃗ (paper order); an assumption, see the module docs.
pub const DEFAULT_BETA_VEC: [f64; 6] = [0.470, -0.118, 0.0294, -0.112, 0.115, -0.121];

/// Signs (δ, δ̇, z) of the six phases.
pub const PHASES: [[f64; 3]; 6] = [
    [1.0, 1.0, 1.0],
    [1.0, -1.0, 1.0],
    [1.0, -1.0, -1.0],
    [-1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, 1.0, 1.0],
];

/// The sign vector s in the paper's order for signs of (δ, δ̇, z).
#[inline]
pub fn sign_vector(sd: f64, sdir: f64, sz: f64) -> [f64; 6] {
    [sdir * sz, sd * sdir, sd * sz, sd, sdir, sz]
}

/// Parameters of the generalised Bouc–Wen element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GeneralizedBoucWen {
    /// Stiffness k (N/m). Default 150 kN/m.
    pub k: f64,
    /// Stiffness ratio α (–), in [0, 1]. Default 0.2.
    pub alpha: f64,
    /// Sharpness exponent n (–), > 0. Default 1.
    pub n: f64,
    /// Scale c of the shape (m⁻ⁿ). Default 1000.
    pub c: f64,
    /// Shape vector β⃗ (–), paper order. Default [`DEFAULT_BETA_VEC`].
    pub beta_vec: [f64; 6],
    /// A (–), > 0. Default 1.
    pub a: f64,
    /// Viscous coefficient b (N s/m). Default 0.
    pub b: f64,
}

impl Default for GeneralizedBoucWen {
    fn default() -> Self {
        GeneralizedBoucWen { k: 150e3, alpha: 0.2, n: 1.0, c: 1000.0, beta_vec: DEFAULT_BETA_VEC, a: 1.0, b: 0.0 }
    }
}

impl GeneralizedBoucWen {
    /// The 6×6 matrix whose row i is s in phase i.
    pub fn phase_matrix() -> Matrix6<f64> {
        Matrix6::from_fn(|i, j| {
            let [sd, sdir, sz] = PHASES[i];
            sign_vector(sd, sdir, sz)[j]
        })
    }

    /// β⃗ from the six phase values ψ₁…ψ₆ (solves the phase system).
    pub fn beta_from_psi(psi: [f64; 6]) -> Result<[f64; 6]> {
        let m = Self::phase_matrix();
        let sol = m
            .lu()
            .solve(&Vector6::from_column_slice(&psi))
            .ok_or_else(|| Error::Spec("psi: the 6x6 phase system is singular".into()))?;
        Ok([sol[0], sol[1], sol[2], sol[3], sol[4], sol[5]])
    }

    /// The phase values ψ₁…ψ₆ = M β⃗ of this shape (before the scale c).
    pub fn psi_phases(&self) -> [f64; 6] {
        let mut out = [0.0; 6];
        for (i, [sd, sdir, sz]) in PHASES.iter().enumerate() {
            let s = sign_vector(*sd, *sdir, *sz);
            out[i] = s.iter().zip(&self.beta_vec).map(|(a, b)| a * b).sum();
        }
        out
    }

    /// k and b, n and α in their ranges (docs/inputs.md), A > 0, c and β⃗
    /// finite, and no unloading ψ above the loading ψ of the same sign of z
    /// (also in the two sign states outside the six phases). Hardening
    /// loading values are accepted: saturation is a rule of the calibration
    /// only.
    pub fn validate(&self) -> Result<()> {
        check_all(Self::PARAMS, |p| self.get(p))?;
        for (i, b) in self.beta_vec.iter().enumerate() {
            check::finite(&format!("beta_vec[{i}]"), *b)?;
        }
        // unloading (δ̇ z < 0, either sign of δ) may not exceed the smallest
        // loading ψ of the same sign of z
        for sz in [1.0, -1.0] {
            let load = [1.0, -1.0].map(|sd| self.psi(sd, sz, sz)).into_iter().fold(f64::INFINITY, f64::min);
            for sd in [1.0, -1.0] {
                let unload = self.psi(sd, -sz, sz);
                let name = format!("c*(psi_load_min - psi_unload) for sgn(delta) = {sd}, sgn(z) = {sz}");
                check::no_runaway(&name, load - unload)?;
            }
        }
        Ok(())
    }

    /// The law's scalar parameters (the registry, [`super::param`]; β⃗ is
    /// a vector of its own): k, α, n and the damage parameter c required
    /// and calibrated; A (1) and b (0) optional.
    pub const PARAMS: &'static [LawParam] = &[
        LawParam::required(Param::K).calibrated().free(),
        LawParam::required(Param::Alpha).calibrated().free(),
        LawParam::required(Param::N).calibrated(),
        LawParam::required(Param::C).calibrated().damage(Search::Factor(10.0)),
        LawParam::optional(Param::A, 1.0),
        LawParam::optional(Param::B, 0.0),
    ];
    /// Shape parameters identification reports: n and the phase values
    /// ψ₁…ψ₆ (c β⃗ in phase form).
    pub const REPORTED_SHAPE: &'static [Param] = &[
        Param::N,
        Param::Psi(1),
        Param::Psi(2),
        Param::Psi(3),
        Param::Psi(4),
        Param::Psi(5),
        Param::Psi(6),
    ];
    /// A scalar parameter's value (NaN for one the law does not have).
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::K => self.k,
            Param::Alpha => self.alpha,
            Param::N => self.n,
            Param::C => self.c,
            Param::A => self.a,
            Param::B => self.b,
            _ => f64::NAN,
        }
    }
    /// The element of scalar parameter values `v` and shape vector `beta_vec`.
    pub fn from_values(v: impl Fn(Param) -> f64, beta_vec: [f64; 6]) -> Self {
        GeneralizedBoucWen { k: v(Param::K), alpha: v(Param::Alpha), n: v(Param::N), c: v(Param::C), beta_vec, a: v(Param::A), b: v(Param::B) }
    }
}

impl Shape for GeneralizedBoucWen {
    fn a(&self) -> f64 {
        self.a
    }
    fn depends_on_delta_sign(&self) -> bool {
        self.beta_vec[1] != 0.0 || self.beta_vec[2] != 0.0 || self.beta_vec[3] != 0.0
    }
    fn n(&self) -> f64 {
        self.n
    }
    #[inline]
    fn psi(&self, s_delta: f64, s_dir: f64, s_z: f64) -> f64 {
        let s = sign_vector(s_delta, s_dir, s_z);
        let b = &self.beta_vec;
        self.c * (s[0] * b[0] + s[1] * b[1] + s[2] * b[2] + s[3] * b[3] + s[4] * b[4] + s[5] * b[5])
    }
}

crate::impl_smooth_hysteresis!(GeneralizedBoucWen);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn phase_matrix_matches_model_table_and_determinant() {
        let m = GeneralizedBoucWen::phase_matrix();
        // rows of docs/model.md §1
        let table = [
            [1.0, 1.0, 1.0, 1.0, 1.0, 1.0],
            [-1.0, -1.0, 1.0, 1.0, -1.0, 1.0],
            [1.0, -1.0, -1.0, 1.0, -1.0, -1.0],
            [1.0, 1.0, 1.0, -1.0, -1.0, -1.0],
            [-1.0, -1.0, 1.0, -1.0, 1.0, -1.0],
            [1.0, -1.0, -1.0, -1.0, 1.0, 1.0],
        ];
        for i in 0..6 {
            for j in 0..6 {
                assert_eq!(m[(i, j)], table[i][j], "row {i} col {j}");
            }
        }
        assert!((m.determinant() + 128.0).abs() < 1e-9);
    }

    #[test]
    fn default_shape_psi_round_trip() {
        // docs/model.md §1: ψ = [0.2634, −0.6706, 0.4526, 0.4994, 0.0254, 0.6646]
        let e = GeneralizedBoucWen::default();
        let psi = e.psi_phases();
        let expect = [0.2634, -0.6706, 0.4526, 0.4994, 0.0254, 0.6646];
        for i in 0..6 {
            assert!((psi[i] - expect[i]).abs() < 1e-12, "psi_{} = {}", i + 1, psi[i]);
        }
        let beta = GeneralizedBoucWen::beta_from_psi(expect).unwrap();
        for i in 0..6 {
            assert!((beta[i] - DEFAULT_BETA_VEC[i]).abs() < 1e-12);
        }
    }

    #[test]
    fn rejects_unloading_psi_above_loading() {
        // c < 0 turns every loading ψ into an unloading one and back
        let e = GeneralizedBoucWen { c: -1.0, ..Default::default() };
        let msg = e.validate().unwrap_err().to_string();
        assert!(msg.contains("psi_load_min - psi_unload"), "{msg}");
    }
}
