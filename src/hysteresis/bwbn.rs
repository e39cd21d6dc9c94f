//! Bouc–Wen–Baber–Noori element: Bouc–Wen with degradation and pinching
//! (docs/model.md §8):
//!
//! ```text
//! F  = α k δ + (1 − α) k z + b δ̇
//! ż  = h(z, ε) δ̇ [A(ε) − ν(ε) |z|ⁿ (γ + β sgn(δ̇ z))] / η(ε)
//! ε̇  = (1 − α) k z δ̇                       hysteretic energy dissipated (J)
//! A(ε) = A − δ_A ε,  ν(ε) = 1 + δ_ν ε,  η(ε) = 1 + δ_η ε
//! z_u = (1 / (ν(ε) (β + γ)))^(1/n)         ultimate z (m)
//! ζ₁(ε) = ζ_s (1 − e^(−p ε)),  ζ₂(ε) = (ψ_p + δ_ψ ε)(λ + ζ₁(ε))
//! h(z, ε) = 1 − ζ₁ exp(−(z sgn δ̇ − q z_u)² / ζ₂²)
//! ```
//!
//! With every δ and ζ_s zero it is [`BoucWen`] exactly (and hysfit then
//! uses Bouc–Wen's own sweeps). ε falls during part of each unloading
//! (z δ̇ < 0) and grows from cycle to cycle; with any δ or ζ_s p non-zero
//! there is no steady cycle, only the W of the j-th. The state is (z, ε):
//! in time, ε is a state of the element beside z ([`Hysteresis::degrades`],
//! [`Hysteresis::z_rate_eps`]); along a deflection path it is carried by the
//! law's [`Sweeper`], which starts at ε = 0 and rides both by classic RK4 in
//! δ ([`BoucWenBaberNoori::along`] is the same for a whole path).
//! References: Baber & Noori, J. Eng. Mech. 111(8) (1985); Foliente, J.
//! Struct. Eng. 121(6) (1995); Ortiz, Alvarez & Bedoya-Ruíz, Comput. Struct.
//! 146 (2015).

use super::param::{check_all, LawParam, Param};
use super::{hysteretic_force, sgn, BoucWen, Hysteresis, Sweep, Sweeper};
use crate::error::{Error, Result};

/// Parameters of the Bouc–Wen–Baber–Noori element (SI).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BoucWenBaberNoori {
    /// The Bouc–Wen part: k (N/m), α, n, β, γ (m⁻ⁿ), A, b (N s/m), as [`BoucWen`].
    pub bw: BoucWen,
    /// Degradation of A, δ_A (1/J), ≥ 0. Default 0.
    pub delta_a: f64,
    /// Strength degradation δ_ν (1/J), ≥ 0. Default 0.
    pub delta_nu: f64,
    /// Stiffness degradation δ_η (1/J), ≥ 0. Default 0.
    pub delta_eta: f64,
    /// Pinching severity ζ_s (–), in [0, 1). Default 0 (no pinching).
    pub zeta_s: f64,
    /// Rate of the pinching's onset p (1/J), ≥ 0. Default 0.
    pub p: f64,
    /// Where the pinch sits, as a fraction of z_u, q (–). Default 0.
    pub q: f64,
    /// Width of the pinch ψ_p (m), ≥ 0. Default 0.
    pub psi_p: f64,
    /// Growth of the pinch's width δ_ψ (m/J), ≥ 0. Default 0.
    pub delta_psi: f64,
    /// Pinch width scale λ (–), ≥ 0. Default 0.
    pub lambda: f64,
}

impl Default for BoucWenBaberNoori {
    /// [`BoucWen::default`] with no degradation and no pinching.
    fn default() -> Self {
        BoucWenBaberNoori {
            bw: BoucWen::default(),
            delta_a: 0.0,
            delta_nu: 0.0,
            delta_eta: 0.0,
            zeta_s: 0.0,
            p: 0.0,
            q: 0.0,
            psi_p: 0.0,
            delta_psi: 0.0,
            lambda: 0.0,
        }
    }
}

/// The coefficients of ż that depend on ε alone (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    /// A(ε) (–).
    pub a: f64,
    /// ν(ε) (–).
    pub nu: f64,
    /// η(ε) (–).
    pub eta: f64,
    /// ζ₁(ε) (–).
    pub zeta1: f64,
    /// ζ₂(ε) (m).
    pub zeta2: f64,
    /// z_u(ε) (m); 0 when ζ₁ = 0 (not needed).
    pub zu: f64,
    /// 1/η(ε) (–): ż's divisor, inverted once for the stages that share it.
    pub inv_eta: f64,
    /// 1/ζ₂(ε) (1/m); 0 when ζ₂ = 0 (no pinching).
    pub inv_zeta2: f64,
}

/// ż of a bwbn element up to its library calls
/// ([`BoucWenBaberNoori::pinch_near`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pinch {
    /// The coefficients at ε.
    pub c: Coefficients,
    /// The exponent −u² of the pinching's Gaussian (–); None when h = 1.
    pub exponent: Option<f64>,
}

/// Where [`BoucWenBaberNoori::coefficients_near`] expands from: ε₀ at
/// the centre of a cell of ε (J), with e^{−pε₀}, 1/ν(ε₀) and z_u(ε₀) (m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Point {
    cell: i64,
    eps: f64,
    decay: f64,
    inv_nu: f64,
    zu: f64,
}

/// The expansion points of [`BoucWenBaberNoori::coefficients_near`]: the
/// cell width of ε (J) and its inverse, the binomial coefficients of (1 + x)^{−1/n}, the
/// bound of |x| within which its series holds, and the points of the
/// current cell and of the previous one (a ride's ε swings back and forth
/// over a cell boundary). `Default` is unset (the first use sets it).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Anchor {
    set: bool,
    width: f64,
    inv_width: f64,
    binomial: [f64; 4],
    x_max: f64,
    points: [Point; 2],
}

/// The relative size of the first term the anchor's series omit (–).
const TRUNCATION: f64 = 1e-16;
/// The largest |pΔ| at which e^{−pΔ}'s series to the fourth power omits
/// less than [`TRUNCATION`]: (120 · 10⁻¹⁶)^{1/5} (–).
const Y_MAX: f64 = 1.643e-3;

/// The state of the element along a path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State {
    /// Hysteretic displacement z (m).
    pub z: f64,
    /// Hysteretic energy dissipated ε (J).
    pub eps: f64,
}

impl BoucWenBaberNoori {
    /// The Bouc–Wen part valid, every parameter in its registry range (δ's,
    /// p, ψ_p, δ_ψ, λ ≥ 0; ζ_s ∈ [0, 0.999]; q finite), and β + γ > 0 when
    /// ζ_s > 0 (z_u must exist).
    pub fn validate(&self) -> Result<()> {
        self.bw.validate()?;
        check_all(Self::PARAMS, |p| self.get(p))?;
        if self.zeta_s > 0.0 && !(self.bw.beta + self.bw.gamma > 0.0) {
            return Err(Error::param("beta+gamma", self.bw.beta + self.bw.gamma, "must be > 0 with pinching (zeta_s > 0)"));
        }
        Ok(())
    }

    /// The law's parameters (the registry, [`super::param`]): Bouc–Wen's
    /// (k, α, n, β, γ required; A = 1, b = 0) and the nine degradation and
    /// pinching values, each 0 by default. The energy calibration searches
    /// Bouc–Wen's (with the rest at 0 the law is Bouc–Wen). A response
    /// identification frees k, α, δ_ν and δ_η by default.
    pub const PARAMS: &'static [LawParam] = &[
        LawParam::required(Param::K).calibrated().free(),
        LawParam::required(Param::Alpha).calibrated().free(),
        LawParam::required(Param::N).calibrated(),
        LawParam::required(Param::Beta).calibrated(),
        LawParam::required(Param::Gamma).calibrated(),
        LawParam::optional(Param::A, 1.0),
        LawParam::optional(Param::B, 0.0),
        LawParam::optional(Param::DeltaA, 0.0),
        LawParam::optional(Param::DeltaNu, 0.0).free(),
        LawParam::optional(Param::DeltaEta, 0.0).free(),
        LawParam::optional(Param::ZetaS, 0.0),
        LawParam::optional(Param::P, 0.0),
        LawParam::optional(Param::Q, 0.0),
        LawParam::optional(Param::PsiP, 0.0),
        LawParam::optional(Param::DeltaPsi, 0.0),
        LawParam::optional(Param::Lambda, 0.0),
    ];
    /// Shape parameters identification from records reports: Bouc–Wen's n,
    /// β, γ, the degradation δ_ν, δ_η and the pinching ζ_s, p, q, ψ_p, λ
    /// (δ_A and δ_ψ are held at 0 there: docs/model.md §8).
    pub const REPORTED_SHAPE: &'static [Param] = &[
        Param::N,
        Param::Beta,
        Param::Gamma,
        Param::DeltaNu,
        Param::DeltaEta,
        Param::ZetaS,
        Param::P,
        Param::Q,
        Param::PsiP,
        Param::Lambda,
    ];

    /// A parameter's value (NaN for one the law does not have).
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::DeltaA => self.delta_a,
            Param::DeltaNu => self.delta_nu,
            Param::DeltaEta => self.delta_eta,
            Param::ZetaS => self.zeta_s,
            Param::P => self.p,
            Param::Q => self.q,
            Param::PsiP => self.psi_p,
            Param::DeltaPsi => self.delta_psi,
            Param::Lambda => self.lambda,
            other => self.bw.get(other),
        }
    }

    /// The element of parameter values `v`.
    pub fn from_values(v: impl Fn(Param) -> f64) -> Self {
        BoucWenBaberNoori {
            bw: BoucWen::from_values(&v),
            delta_a: v(Param::DeltaA),
            delta_nu: v(Param::DeltaNu),
            delta_eta: v(Param::DeltaEta),
            zeta_s: v(Param::ZetaS),
            p: v(Param::P),
            q: v(Param::Q),
            psi_p: v(Param::PsiP),
            delta_psi: v(Param::DeltaPsi),
            lambda: v(Param::Lambda),
        }
    }

    /// Whether z depends on ε: some δ is non-zero, or the pinching is on
    /// (ζ_s p ≠ 0). Without, the law is [`BoucWen`].
    pub fn degrades(&self) -> bool {
        self.delta_a != 0.0 || self.delta_nu != 0.0 || self.delta_eta != 0.0 || self.zeta_s * self.p != 0.0
    }

    /// A(ε), ν(ε), η(ε).
    pub fn degradation(&self, eps: f64) -> (f64, f64, f64) {
        (self.bw.a - self.delta_a * eps, 1.0 + self.delta_nu * eps, 1.0 + self.delta_eta * eps)
    }

    /// Everything of ż that depends on ε alone, at `eps` (J).
    pub fn coefficients(&self, eps: f64) -> Coefficients {
        // e^{−pε} enters through ζ₁ = ζ_s (1 − e^{−pε}) alone: without
        // pinching (ζ_s p = 0) ζ₁ = 0 whatever it is, and the library call
        // is saved (a ride of degrading elements makes 30 million an hour)
        let decay = if self.zeta_s * self.p == 0.0 { 1.0 } else { (-self.p * eps).exp() };
        self.coefficients_with(eps, decay, |nu| self.zu_of(nu))
    }

    /// z_u = (ν (β + γ))^{−1/n} (m) at ν.
    fn zu_of(&self, nu: f64) -> f64 {
        (1.0 / (nu * (self.bw.beta + self.bw.gamma))).powf(1.0 / self.bw.n)
    }

    /// The coefficients at `eps` (J) given e^{−pε} = `decay` and z_u as
    /// `zu(ν)`, which is called only when the pinching is on (ζ₁ ≠ 0).
    fn coefficients_with(&self, eps: f64, decay: f64, zu: impl FnOnce(f64) -> f64) -> Coefficients {
        let (a, nu, eta) = self.degradation(eps);
        let zeta1 = self.zeta_s * (1.0 - decay);
        let (zeta2, zu) = if zeta1 == 0.0 { (0.0, 0.0) } else { ((self.psi_p + self.delta_psi * eps) * (self.lambda + zeta1), zu(nu)) };
        // one division for both inverses
        let (inv_eta, inv_zeta2) = if zeta2 == 0.0 {
            (1.0 / eta, 0.0)
        } else {
            let inv = 1.0 / (eta * zeta2);
            (zeta2 * inv, eta * inv)
        };
        Coefficients { a, nu, eta, zeta1, zeta2, zu, inv_eta, inv_zeta2 }
    }

    /// [`Self::coefficients`] at `eps` (J) from the transcendental parts
    /// kept at an expansion point ε₀: e^{−pε} = e^{−pε₀} e^{−pΔ} and z_u(ε)
    /// = z_u(ε₀) (1 + x)^{−1/n}, x = δ_ν Δ/ν(ε₀), Δ = ε − ε₀, each second
    /// factor by its series to the fourth power.
    ///
    /// The points are the centres of cells of ε, as wide as keeps the
    /// first omitted term, y⁵/120 or |C(−1/n, 5)| x⁵, below 10⁻¹⁶ (|pΔ| ≤
    /// 1.6·10⁻³; |x| ≤ 3.2·10⁻⁴ at n = 0.3, 7.5·10⁻⁵ at n = 0.05); so the
    /// coefficients equal the direct ones to round-off, and they depend on
    /// ε alone, not on the path that led there. `anchor` keeps the points
    /// of the last two cells: one exp and one pow when ε enters a third.
    #[inline]
    pub fn coefficients_near(&self, eps: f64, anchor: &mut Anchor) -> Coefficients {
        if self.zeta_s * self.p == 0.0 {
            return self.coefficients(eps);
        }
        if !anchor.set {
            // the binomial coefficients C(m, k), k = 1…5, m = −1/n
            let m = -1.0 / self.bw.n;
            let mut c = [0.0; 5];
            let mut b = 1.0;
            for (k, ck) in c.iter_mut().enumerate() {
                b *= (m - k as f64) / (k + 1) as f64;
                *ck = b;
            }
            let x_max = (TRUNCATION / c[4].abs()).powf(0.2);
            let half = (Y_MAX / self.p).min(if self.delta_nu > 0.0 { x_max / self.delta_nu } else { f64::INFINITY });
            let none = Point { cell: i64::MIN, ..Point::default() };
            let width = 2.0 * half;
            *anchor = Anchor { set: true, width, inv_width: 1.0 / width, binomial: [c[0], c[1], c[2], c[3]], x_max, points: [none; 2] };
        }
        let r = eps * anchor.inv_width;
        if !(r.abs() < 1e15) {
            return self.coefficients(eps);
        }
        // the nearest cell, half away from zero: a truncating conversion
        // (f64::round is a library call on the baseline x86-64 target)
        let cell = (r + 0.5f64.copysign(r)) as i64;
        if anchor.points[0].cell != cell {
            anchor.points.swap(0, 1);
            if anchor.points[0].cell != cell {
                let eps0 = cell as f64 * anchor.width;
                let nu = self.degradation(eps0).1;
                anchor.points[0] = Point { cell, eps: eps0, decay: (-self.p * eps0).exp(), inv_nu: 1.0 / nu, zu: self.zu_of(nu) };
            }
        }
        let pt = &anchor.points[0];
        let d = eps - pt.eps;
        let x = self.delta_nu * d * pt.inv_nu;
        // |pΔ| ≤ Y_MAX by the width; |x| ≤ x_max unless ν(ε₀) < 1 (ε₀ < 0)
        if x.abs() > anchor.x_max {
            return self.coefficients(eps);
        }
        // e^y, y = −pΔ, and (1 + x)^m, by Horner to the fourth power
        let y = -self.p * d;
        let exp_y = 1.0 + y * (1.0 + y * (0.5 + y * (1.0 / 6.0 + y * (1.0 / 24.0))));
        let c = &anchor.binomial;
        let pow_x = 1.0 + x * (c[0] + x * (c[1] + x * (c[2] + x * c[3])));
        self.coefficients_with(eps, pt.decay * exp_y, |_| pt.zu * pow_x)
    }

    /// ż at deflection rate `delta_dot` (m/s) from (z, ε), the
    /// coefficients by [`Self::coefficients_near`] from `anchor`: the
    /// vehicle's right-hand side.
    #[inline]
    pub fn z_rate_near(&self, delta_dot: f64, z: f64, eps: f64, anchor: &mut Anchor) -> f64 {
        let zn = z.abs().powf(self.bw.n);
        let pinch = self.pinch_near(delta_dot, z, eps, anchor);
        let gauss = pinch.exponent.map_or(0.0, f64::exp);
        self.z_rate_pinched(&pinch, gauss, zn, z, delta_dot)
    }

    /// [`Self::z_rate_near`] up to its library calls: the coefficients
    /// at ε and the exponent of the pinching's Gaussian. A caller with
    /// many elements makes their calls (|z|ⁿ, e^{exponent}) in a row, where
    /// they overlap, then finishes each with [`Self::z_rate_pinched`]: the
    /// same bits as [`Self::z_rate_near`].
    #[inline]
    pub fn pinch_near(&self, delta_dot: f64, z: f64, eps: f64, anchor: &mut Anchor) -> Pinch {
        let c = self.coefficients_near(eps, anchor);
        Pinch { exponent: self.gaussian_exponent(&c, sgn(delta_dot), z), c }
    }

    /// ż at (z, ε) given |z|ⁿ = `zn`: the first of [`Self::rates`], the
    /// coefficients computed directly.
    #[inline]
    fn z_rate_pow(&self, delta_dot: f64, z: f64, eps: f64, zn: f64) -> f64 {
        let c = self.coefficients(eps);
        let dir = sgn(delta_dot);
        self.slope_of(&c, self.pinching_with(&c, dir, z), dir, z, zn) * delta_dot
    }

    /// ż from [`Self::pinch_near`]'s `pinch`, `gauss` = e^{exponent} (any
    /// value when there is no exponent), |z|ⁿ = `zn`, z and δ̇ (m/s).
    #[inline]
    pub fn z_rate_pinched(&self, pinch: &Pinch, gauss: f64, zn: f64, z: f64, delta_dot: f64) -> f64 {
        let h = if pinch.exponent.is_some() { 1.0 - pinch.c.zeta1 * gauss } else { 1.0 };
        self.slope_of(&pinch.c, h, sgn(delta_dot), z, zn) * delta_dot
    }

    /// The pinching function h(z, ε) at direction sgn δ̇ = `dir`.
    pub fn pinching(&self, dir: f64, z: f64, eps: f64) -> f64 {
        self.pinching_with(&self.coefficients(eps), dir, z)
    }

    /// h(z, ε) from the coefficients at ε.
    #[inline]
    fn pinching_with(&self, c: &Coefficients, dir: f64, z: f64) -> f64 {
        match self.gaussian_exponent(c, dir, z) {
            Some(x) => 1.0 - c.zeta1 * x.exp(),
            None => 1.0,
        }
    }

    /// The exponent −u² of h's Gaussian, u = (z sgn δ̇ − q z_u)/ζ₂; None
    /// when h = 1: no pinching (ζ₁ or ζ₂ zero), or |u| > 6.5, where the
    /// Gaussian is below 5·10⁻¹⁹ and h = 1 to round-off.
    #[inline]
    fn gaussian_exponent(&self, c: &Coefficients, dir: f64, z: f64) -> Option<f64> {
        if c.zeta1 == 0.0 || c.zeta2 == 0.0 {
            return None;
        }
        let u = (z * dir - self.q * c.zu) * c.inv_zeta2;
        if u * u > 42.0 {
            return None;
        }
        Some(-u * u)
    }

    /// dz/dδ moving in direction `dir` = sgn δ̇ from z, with the
    /// coefficients at ε.
    #[inline]
    fn slope_with(&self, c: &Coefficients, dir: f64, z: f64) -> f64 {
        self.slope_of(c, self.pinching_with(c, dir, z), dir, z, z.abs().powf(self.bw.n))
    }

    /// [`Self::slope_with`] given h = `h` and |z|ⁿ = `zn`.
    #[inline]
    fn slope_of(&self, c: &Coefficients, h: f64, dir: f64, z: f64, zn: f64) -> f64 {
        let w = &self.bw;
        let psi = w.gamma + w.beta * sgn(dir * z);
        h * (c.a - c.nu * zn * psi) * c.inv_eta
    }

    /// (dz/dδ, dε/dδ) moving in direction `dir` = sgn δ̇: the law is rate
    /// independent, ż = (dz/dδ) δ̇ and ε̇ = (dε/dδ) δ̇.
    pub fn slopes(&self, dir: f64, s: State) -> (f64, f64) {
        (self.slope_with(&self.coefficients(s.eps), dir, s.z), self.bw.hysteretic_stiffness() * s.z)
    }

    /// (ż, ε̇) at deflection rate `delta_dot` (m/s).
    pub fn rates(&self, delta_dot: f64, s: State) -> (f64, f64) {
        let (dz, de) = self.slopes(sgn(delta_dot), s);
        (dz * delta_dot, de * delta_dot)
    }

    /// The force F = α k δ + (1 − α) k z + b δ̇ (N).
    pub fn force(&self, delta: f64, delta_dot: f64, z: f64) -> f64 {
        hysteretic_force(self.bw.k, self.bw.alpha, self.bw.b, delta, delta_dot, z)
    }

    /// The state at each sample of the deflection path `delta` (m), from
    /// `start` at the first: classic RK4 in δ with `substeps` equal steps
    /// between samples (at least 1), the direction frozen per interval.
    pub fn along(&self, delta: &[f64], start: State, substeps: usize) -> Vec<State> {
        let mut out = Vec::with_capacity(delta.len());
        let Some(&d0) = delta.first() else { return out };
        let (mut s, mut prev, mut anchor) = (start, d0, Anchor::default());
        out.push(s);
        for &d in &delta[1..] {
            s = self.ride(prev, d, s, substeps.max(1), &mut anchor).0;
            prev = d;
            out.push(s);
        }
        out
    }

    /// The state after the monotone path `d0 → d1` from `s`, and ∫ z dδ
    /// over it (m², signed as δ runs): `m` classic RK4 steps in δ of z and
    /// ∫ z dδ, with ε = (1 − α) k ∫ z dδ. Within a step the coefficients of
    /// ε ([`Coefficients`]: A, ν, η, z_u, ζ₁, ζ₂, four transcendental
    /// functions) are taken at the step's predicted midpoint ε, which is
    /// second order in the slow coupling to ε and leaves the four stages
    /// one power |z|ⁿ and one exponential each; they come from `anchor`'s
    /// expansion points ([`Self::coefficients_near`], equal to the direct
    /// ones to round-off), which saves their exponential and power on
    /// nearly every step of a path.
    pub fn ride(&self, d0: f64, d1: f64, s: State, m: usize, anchor: &mut Anchor) -> (State, f64) {
        let dir = sgn(d1 - d0);
        let h = (d1 - d0) / m as f64;
        let ck = self.bw.hysteretic_stiffness();
        let (mut s, mut integral) = (s, 0.0);
        for _ in 0..m {
            let c = self.coefficients_near(s.eps + 0.5 * h * ck * s.z, anchor);
            let f = |z: f64| self.slope_with(&c, dir, z);
            let z1 = s.z;
            let k1 = f(z1);
            let z2 = z1 + 0.5 * h * k1;
            let k2 = f(z2);
            let z3 = z1 + 0.5 * h * k2;
            let k3 = f(z3);
            let z4 = z1 + h * k3;
            let k4 = f(z4);
            // ∫ z dδ as a second component of the same RK4 (dI/dδ = z)
            let di = h / 6.0 * (z1 + 2.0 * z2 + 2.0 * z3 + z4);
            integral += di;
            s = State { z: z1 + h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4), eps: s.eps + ck * di };
        }
        (s, integral)
    }

    /// The RK4 step in δ of a path: 1/200 of `scale`, the path's range of
    /// interest (2 X for a record of largest |δ| X). It depends on the
    /// record alone, not on the parameters, so the path's z is a smooth
    /// function of them, as a local search's finite differences need. It
    /// resolves loops that turn within z_u ≥ X/25 (four steps) and pinches
    /// of width ζ₂ ≥ X/100; RK4 stays stable while h n / z_u < 2.8, so a
    /// law saturating within about X n/280 runs away on its first loading
    /// and the search treats it as inadmissible.
    fn step_limit(&self, scale: f64) -> f64 {
        scale / STEPS_PER_SCALE
    }
}

/// Steps per `scale` of a path (`BoucWenBaberNoori::step_limit`).
pub const STEPS_PER_SCALE: f64 = 200.0;


/// The [`Sweeper`] of a degrading element: it carries ε from sweep to
/// sweep (from 0 at the first), so that consecutive sweeps ride one path.
/// ∂z₁/∂z₀ is not computed (NaN): no steady cycle exists to solve for.
/// Steps of at most [`STEPS_PER_SCALE`]⁻¹ of the scale, as many as a sweep
/// needs (at least one).
pub struct DegradingSweeper<'a> {
    law: &'a BoucWenBaberNoori,
    scale: f64,
    /// Energy dissipated so far along the path (J).
    pub eps: f64,
    anchor: Anchor,
}

impl BoucWenBaberNoori {
    /// A sweeper that carries ε (readable as its `eps`), whether or not the
    /// element degrades; `scale` as in [`Hysteresis::sweeper`].
    pub fn path_sweeper(&self, scale: f64) -> DegradingSweeper<'_> {
        DegradingSweeper { law: self, scale: scale.max(f64::MIN_POSITIVE), eps: 0.0, anchor: Anchor::default() }
    }
}

impl Sweeper for DegradingSweeper<'_> {
    fn sweep(&mut self, d0: f64, d1: f64, z0: f64) -> Sweep {
        let len = (d1 - d0).abs();
        let m = (len / self.law.step_limit(self.scale)).ceil().clamp(1.0, 1e6) as usize;
        let (s, integral) = self.law.ride(d0, d1, State { z: z0, eps: self.eps }, m, &mut self.anchor);
        self.eps = s.eps;
        Sweep { z1: s.z, integral, dz1_dz0: f64::NAN, dintegral_dz0: f64::NAN }
    }
}

impl Hysteresis for BoucWenBaberNoori {
    #[inline]
    fn force(&self, delta: f64, delta_dot: f64, z: f64) -> f64 {
        BoucWenBaberNoori::force(self, delta, delta_dot, z)
    }
    /// ż at ε = 0 (the virgin element); [`Hysteresis::z_rate_eps`] at any ε.
    #[inline]
    fn z_rate(&self, _delta: f64, delta_dot: f64, z: f64) -> f64 {
        self.rates(delta_dot, State { z, eps: 0.0 }).0
    }
    fn sweeper(&self, scale: f64) -> Box<dyn Sweeper + '_> {
        if self.degrades() {
            Box::new(self.path_sweeper(scale))
        } else {
            self.bw.sweeper(scale)
        }
    }
    fn damping(&self) -> f64 {
        self.bw.b
    }
    fn hysteretic_stiffness(&self) -> f64 {
        self.bw.hysteretic_stiffness()
    }
    fn elastic_stiffness(&self) -> f64 {
        self.bw.elastic_stiffness()
    }
    /// The virgin element's (ν and η only lower it as ε grows).
    fn z_saturation(&self) -> f64 {
        self.bw.z_saturation()
    }
    fn degrades(&self) -> bool {
        BoucWenBaberNoori::degrades(self)
    }
    #[inline]
    fn z_rate_eps(&self, _regime: i8, _delta: f64, delta_dot: f64, z: f64, eps: f64) -> f64 {
        self.rates(delta_dot, State { z, eps }).0
    }
    fn z_exponent(&self) -> Option<f64> {
        Some(self.bw.n)
    }
    #[inline]
    fn z_rate_in_pow(&self, _regime: i8, _delta: f64, delta_dot: f64, z: f64, zn: f64) -> f64 {
        self.z_rate_pow(delta_dot, z, 0.0, zn)
    }
    #[inline]
    fn z_rate_eps_pow(&self, _regime: i8, _delta: f64, delta_dot: f64, z: f64, eps: f64, zn: f64) -> f64 {
        self.z_rate_pow(delta_dot, z, eps, zn)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::{Element, Hysteresis};
    use crate::identify::cycles::{cycle_table, CycleOptions};
    use std::f64::consts::PI;

    /// Growing cycles δ = a(t) sin 2πt, a from 2 to 10 mm over 6 cycles,
    /// 400 samples a cycle.
    fn growing() -> Vec<f64> {
        (0..=2400)
            .map(|i| {
                let t = i as f64 / 400.0;
                (2e-3 + 8e-3 * t / 6.0) * (2.0 * PI * t).sin()
            })
            .collect()
    }

    fn degrading() -> BoucWenBaberNoori {
        BoucWenBaberNoori { delta_a: 0.0, delta_nu: 0.02, delta_eta: 0.03, ..Default::default() }
    }

    #[test]
    fn coefficients_near_an_anchor_equal_the_direct_ones() {
        // ε walked in small steps (the anchor kept), then in jumps (moved),
        // forwards and back, for n = 0.3 and 2: every coefficient within
        // 4e-15 of its scale of the direct evaluation (the series' Horner
        // steps and the product with the anchor's value add a few
        // roundings; measured up to 1.2e-15 for z_u). The scale of ζ₁ is
        // ζ_s and that of ζ₂ is (ψ_p + δ_ψ ε)(λ + ζ_s): both evaluations
        // form ζ₁ as ζ_s(1 − e^{−pε}), which near ε = 0 cancels to about
        // 1e-16 ζ_s, not to 1e-16 ζ₁
        for n in [0.3, 2.0] {
            let e = BoucWenBaberNoori {
                bw: BoucWen { n, ..BoucWen::default() },
                delta_nu: 1e-2,
                delta_eta: 5e-3,
                zeta_s: 0.3,
                p: 0.5,
                q: 0.1,
                psi_p: 1e-3,
                delta_psi: 1e-4,
                lambda: 0.5,
                ..Default::default()
            };
            let mut anchor = Anchor::default();
            let (mut eps, mut moves) = (0.0, 0);
            // the last 400 values walk below ε = 0 (the nearest cell is
            // rounded half away from zero on both sides)
            for i in 0..3400 {
                eps = if i == 3000 { 0.0 } else { eps };
                eps += if i >= 3000 { -1.1e-3 } else if i % 500 == 499 { 3.0 } else if i > 2000 { -1.3e-3 } else { 7e-4 };
                let before = anchor;
                let near = e.coefficients_near(eps, &mut anchor);
                moves += (anchor != before) as usize;
                let direct = e.coefficients(eps);
                let zeta2_scale = (e.psi_p + e.delta_psi * eps) * (e.lambda + e.zeta_s);
                for (a, b, scale) in [
                    (near.zeta1, direct.zeta1, e.zeta_s),
                    (near.zeta2, direct.zeta2, zeta2_scale),
                    (near.zu, direct.zu, direct.zu),
                    (near.nu, direct.nu, direct.nu),
                    // the inverses: 1/η's own scale, and ζ₂'s bound carried to 1/ζ₂
                    (near.inv_eta, 1.0 / direct.eta, 1.0 / direct.eta),
                    (near.inv_zeta2, 1.0 / direct.zeta2, zeta2_scale / (direct.zeta2 * direct.zeta2)),
                ] {
                    assert!((a - b).abs() <= 4e-15 * scale, "n {n}, ε {eps}: {a} vs {b}");
                }
            }
            // the anchor moved now and then, not at every call
            assert!(moves > 5 && moves < 1500, "{moves} moves");
        }
        // pinching off: the direct coefficients
        let e = degrading();
        let mut anchor = Anchor::default();
        assert_eq!(e.coefficients_near(2.0, &mut anchor), e.coefficients(2.0));
    }

    #[test]
    fn coefficients_near_depend_on_eps_alone_not_on_the_path() {
        // the expansion point is the centre of ε's cell, so the same ε
        // reached along two different histories gives the same bits
        let e = BoucWenBaberNoori { delta_nu: 1e-4, delta_eta: 5e-5, zeta_s: 0.3, p: 1e-2, q: 0.1, psi_p: 1e-3, lambda: 0.5, ..Default::default() };
        let (mut fresh, mut walked) = (Anchor::default(), Anchor::default());
        for i in 0..2000 {
            let eps = 50.0 * (i as f64 * 0.37).sin().abs() + 1e-3 * i as f64;
            let _ = e.coefficients_near(eps + 0.11, &mut walked);
            let a = e.coefficients_near(eps, &mut walked);
            let b = e.coefficients_near(eps, &mut fresh);
            fresh = Anchor::default();
            assert_eq!(a, b, "ε {eps}");
        }
    }

    #[test]
    fn with_degradation_and_pinching_off_it_is_bouc_wen() {
        // the rates: the same expression, to round-off (1e-12 relative)
        let e = BoucWenBaberNoori::default();
        let bw = Element::Bw(e.bw);
        for (i, &z) in [-4e-3, -1e-3, 0.0, 2e-3, 3.9e-3].iter().enumerate() {
            for dd in [-0.03, 0.02] {
                let (zd, _) = e.rates(dd, State { z, eps: 0.5 * i as f64 });
                let want = bw.z_rate(0.0, dd, z);
                assert!((zd - want).abs() <= 1e-12 * want.abs().max(1e-300), "z {z}, δ̇ {dd}: {zd} vs {want}");
            }
        }
        // the path: RK4 in δ against Bouc–Wen's own sweep (its exact master
        // curves) along the same path. ψ jumps where z crosses 0 inside a
        // substep, so RK4 converges there at about h²: measured 5.4e-9,
        // 1.7e-10, 1.4e-11, 1.3e-12 m at 4, 16, 64, 256 substeps (z up to
        // 2 mm). Asserted: within 5e-11 m at 64, and at least 4× better for
        // 4× the substeps.
        let path = growing();
        let (mut exact, mut prev) = (vec![0.0], path[0]);
        for &d in &path[1..] {
            let z = bw.sweep(prev, d, *exact.last().unwrap()).z1;
            exact.push(z);
            prev = d;
        }
        let err = |m: usize| {
            let s = e.along(&path, State { z: 0.0, eps: 0.0 }, m);
            s.iter().zip(&exact).map(|(s, z)| (s.z - z).abs()).fold(0.0f64, f64::max)
        };
        let (e16, e64) = (err(16), err(64));
        assert!(e64 < 5e-11 && e16 > 4.0 * e64, "max |Δz| {e16:e} at 16 substeps, {e64:e} at 64");
    }

    #[test]
    fn the_energy_state_is_the_integral_of_the_hysteretic_force() {
        // ε against ∫ (1 − α) k z dδ by the trapezoid rule on the ridden
        // z, computed apart: they agree to the trapezoid's O(h²) ≈ 1e-4
        // relative on 400 samples a cycle
        let e = degrading();
        let path = growing();
        let s = e.along(&path, State { z: 0.0, eps: 0.0 }, 8);
        let ck = (1.0 - e.bw.alpha) * e.bw.k;
        let mut integral = 0.0;
        for i in 1..path.len() {
            integral += ck * 0.5 * (s[i].z + s[i - 1].z) * (path[i] - path[i - 1]);
        }
        let eps = s.last().unwrap().eps;
        assert!(eps > 0.0 && (eps - integral).abs() < 1e-4 * eps, "ε {eps} vs ∫ {integral}");
        // within a cycle ε dips while z δ̇ < 0 (unloading), and grows from
        // cycle to cycle; so ν and η rise and the loops lose strength
        let mut dipped = false;
        for i in 1..path.len() {
            if s[i - 1].z * (path[i] - path[i - 1]) < 0.0 && s[i].eps < s[i - 1].eps {
                dipped = true;
            }
        }
        assert!(dipped);
        let at_cycle_ends: Vec<f64> = (0..=6).map(|j| s[400 * j].eps).collect();
        assert!(at_cycle_ends.windows(2).all(|w| w[1] > w[0]), "{at_cycle_ends:?}");
        let (_, nu0, eta0) = e.degradation(at_cycle_ends[1]);
        let (_, nu1, eta1) = e.degradation(at_cycle_ends[6]);
        assert!(nu1 > nu0 && eta1 > eta0);
    }

    #[test]
    fn degradation_lowers_the_peak_force_against_bouc_wen() {
        // the same path: the degrading element's peak force of the last
        // cycle falls below the Bouc–Wen one
        let path = growing();
        let force = |e: &BoucWenBaberNoori| {
            let s = e.along(&path, State { z: 0.0, eps: 0.0 }, 8);
            path.iter().zip(&s).map(|(d, s)| e.force(*d, 0.0, s.z)).collect::<Vec<f64>>()
        };
        let peak = |f: &[f64]| f[2000..].iter().fold(0.0f64, |m, v| m.max(*v));
        let (plain, worn) = (force(&BoucWenBaberNoori::default()), force(&degrading()));
        assert!(peak(&worn) < peak(&plain), "{} vs {}", peak(&worn), peak(&plain));
    }

    #[test]
    fn pinching_thins_the_loop_and_its_energy_falls_as_zeta_s_rises() {
        // pinching only (δ's zero), p > 0: W of the last full cycle, from the
        // cycle table, falls monotonically over a grid of ζ_s; and at ζ_s > 0
        // the slope dz/dδ near z = q z_u is below the unpinched one
        let path = growing();
        let pinched = |zeta_s: f64| BoucWenBaberNoori { zeta_s, p: 1.0, q: 0.1, psi_p: 1e-3, lambda: 0.5, ..Default::default() };
        let mut energies = Vec::new();
        for zeta_s in [0.0, 0.2, 0.4, 0.6, 0.8] {
            let e = pinched(zeta_s);
            e.validate().unwrap();
            let s = e.along(&path, State { z: 0.0, eps: 0.0 }, 8);
            let f: Vec<f64> = path.iter().zip(&s).map(|(d, s)| e.force(*d, 0.0, s.z)).collect();
            let cycles = cycle_table(&path, &f, &CycleOptions::default()).unwrap();
            energies.push(cycles.last().unwrap().energy_j);
        }
        assert!(energies.windows(2).all(|w| w[1] < w[0]), "{energies:?}");
        let e = pinched(0.6);
        let at = State { z: 0.1 * (1.0 / (e.bw.beta + e.bw.gamma)).powf(1.0 / e.bw.n), eps: 5.0 };
        assert!(e.slopes(1.0, at).0 < BoucWenBaberNoori::default().slopes(1.0, at).0);
    }

    #[test]
    fn the_sweeper_rides_a_record_as_a_fine_rk4_does() {
        // A degrading, pinching element along 50 growing cycles (5 000
        // samples, 0.5 → 10 mm): the sweeper's steps (1/200 of 2 X, 0.1 mm,
        // z_u/56 and ζ₂/5 at the start) against 64 RK4 steps per sample
        // (0.003 mm or less). Measured 2.6e-6 z_u; bound 1e-4 z_u, a
        // two-hundredth of the 2 % noise floor (a fit's residual would not
        // see it), and far above round-off. Consecutive sweeps carry ε.
        let e = BoucWenBaberNoori {
            bw: BoucWen { n: 1.2, beta: 300.0, gamma: 200.0, ..Default::default() },
            delta_nu: 0.005,
            delta_eta: 0.003,
            zeta_s: 0.6,
            p: 0.05,
            q: 0.1,
            psi_p: 2e-3,
            lambda: 0.3,
            ..Default::default()
        };
        let d: Vec<f64> = (0..5000)
            .map(|i| {
                let t = i as f64 / 100.0;
                (0.5e-3 + 9.5e-3 * t / 50.0) * (2.0 * PI * t).sin()
            })
            .collect();
        let mut sw = e.sweeper(0.02);
        let mut z = vec![0.0];
        for w in d.windows(2) {
            let next = sw.sweep(w[0], w[1], *z.last().unwrap()).z1;
            z.push(next);
        }
        let fine = e.along(&d, State { z: 0.0, eps: 0.0 }, 64);
        let zu = (1.0f64 / 500.0).powf(1.0 / 1.2);
        let err = z.iter().zip(&fine).map(|(a, b)| (a - b.z).abs()).fold(0.0f64, f64::max);
        eprintln!("max |Δz| = {:.2e} z_u", err / zu);
        assert!(err < 1e-4 * zu, "max |Δz| = {:.2e} z_u", err / zu);
        assert!(fine.last().unwrap().eps > 50.0);
        // an element without degradation uses Bouc–Wen's own sweeps: the
        // same z to the bit along any path
        let off = Element::Bwbn(BoucWenBaberNoori { bw: e.bw, ..Default::default() });
        let (mut a, mut b) = (Vec::new(), Vec::new());
        crate::hysteresis::trace::z_along(&off, &d, 0.0, &mut a);
        crate::hysteresis::trace::z_along(&Element::Bw(e.bw), &d, 0.0, &mut b);
        assert_eq!(a, b);
    }

    #[test]
    fn bad_parameters_are_named() {
        let e = BoucWenBaberNoori { zeta_s: 1.0, ..Default::default() };
        assert!(e.validate().unwrap_err().to_string().contains("zeta_s"));
        let e = BoucWenBaberNoori { delta_nu: -1.0, ..Default::default() };
        assert!(e.validate().unwrap_err().to_string().contains("delta_nu"));
    }
}
