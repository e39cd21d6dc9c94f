//! Bilinear element (paper Eqs. 2–3):
//!
//! ```text
//! F = α k δ + (1 − α) k z + b δ̇
//! ż = δ̇   if (δ̇ > 0 and z < x_y) or (δ̇ < 0 and z > −x_y),   else 0
//! ```
//!
//! i.e. the paper's ż = (δ̇/2){1 + sgn[x_y − z sgn(δ̇)]} without the sgn(0)
//! ambiguity: z is elastic–perfectly-plastic with yield at ±x_y. Initial
//! stiffness k, post-yield stiffness α k, yield force F_y = k x_y.
//! Energy per steady cycle: W = 4 (1 − α) k x_y (X − x_y) for X > x_y, else 0.

use super::param::{check_all, LawParam, Param, Search};
use super::{hysteretic_force, Hysteresis, Sweep, Sweeper};
use crate::error::Result;

/// Parameters of the bilinear element.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Bilinear {
    /// Initial stiffness k (N/m). Default 150 kN/m.
    pub k: f64,
    /// Post-yield stiffness ratio α (–), in [0, 1]. Default 0.2.
    pub alpha: f64,
    /// Yield displacement x_y (m), > 0. Default 2 mm.
    pub x_y: f64,
    /// Viscous coefficient b (N s/m). Default 0 (the paper's runs).
    pub b: f64,
}

impl Default for Bilinear {
    fn default() -> Self {
        Bilinear { k: 150e3, alpha: 0.2, x_y: 2e-3, b: 0.0 }
    }
}

impl Bilinear {
    /// k > 0, α ∈ [0, 1], x_y > 0, b ≥ 0.
    pub fn validate(&self) -> Result<()> {
        check_all(Self::PARAMS, |p| self.get(p))
    }
    /// The law's parameters (the registry, [`super::param`]): k, α and the
    /// damage parameter x_y required and calibrated, b optional (0).
    pub const PARAMS: &'static [LawParam] = &[
        LawParam::required(Param::K).calibrated().free(),
        LawParam::required(Param::Alpha).calibrated().free(),
        LawParam::required(Param::XY).calibrated().damage(Search::Factor(10.0)),
        LawParam::optional(Param::B, 0.0),
    ];
    /// Shape parameters identification reports: x_y.
    pub const REPORTED_SHAPE: &'static [Param] = &[Param::XY];
    /// A parameter's value (NaN for one the law does not have).
    pub fn get(&self, p: Param) -> f64 {
        match p {
            Param::K => self.k,
            Param::Alpha => self.alpha,
            Param::XY => self.x_y,
            Param::B => self.b,
            _ => f64::NAN,
        }
    }
    /// The element of parameter values `v`.
    pub fn from_values(v: impl Fn(Param) -> f64) -> Self {
        Bilinear { k: v(Param::K), alpha: v(Param::Alpha), x_y: v(Param::XY), b: v(Param::B) }
    }
    /// Yield force F_y = k x_y (N).
    pub fn yield_force(&self) -> f64 {
        self.k * self.x_y
    }
    /// |z| at and above which z is on the yield surface (m): x_y less a
    /// relative 1e-12, for a z that reached it by integration.
    fn yield_edge(&self) -> f64 {
        self.x_y * (1.0 - 1e-12)
    }
}

impl Hysteresis for Bilinear {
    #[inline]
    fn force(&self, delta: f64, delta_dot: f64, z: f64) -> f64 {
        hysteretic_force(self.k, self.alpha, self.b, delta, delta_dot, z)
    }
    #[inline]
    fn z_rate(&self, _delta: f64, delta_dot: f64, z: f64) -> f64 {
        if (delta_dot > 0.0 && z < self.x_y) || (delta_dot < 0.0 && z > -self.x_y) {
            delta_dot
        } else {
            0.0
        }
    }
    fn sweeper(&self, _scale: f64) -> Box<dyn Sweeper + '_> {
        Box::new(*self)
    }
    fn damping(&self) -> f64 {
        self.b
    }
    fn hysteretic_stiffness(&self) -> f64 {
        (1.0 - self.alpha) * self.k
    }
    fn elastic_stiffness(&self) -> f64 {
        self.alpha * self.k
    }
    fn z_saturation(&self) -> f64 {
        self.x_y
    }
    fn switches(&self) -> bool {
        true
    }
    /// 0 elastic, +1 yielding upwards (z = x_y, δ̇ > 0), −1 downwards.
    fn regime(&self, _delta: f64, delta_dot: f64, z: f64) -> i8 {
        let edge = self.yield_edge();
        if z >= edge && delta_dot > 0.0 {
            1
        } else if z <= -edge && delta_dot < 0.0 {
            -1
        } else {
            0
        }
    }
    /// Elastic (0): ż = δ̇, frozen past the yield so that the step stays
    /// smooth and the yield is located ([`Hysteresis::guard`]). Yielding
    /// (±1): the law itself, [`Hysteresis::z_rate`]: z stays at ±x_y while
    /// δ̇ pushes on, and unloads elastically once δ̇ turns. ż is
    /// continuous there (δ̇ = 0 at the turn), so the unloading is not an
    /// event: the step's end hands the elastic regime on
    /// ([`Hysteresis::settle`]).
    #[inline]
    fn z_rate_in(&self, regime: i8, delta: f64, delta_dot: f64, z: f64) -> f64 {
        if regime == 0 {
            delta_dot
        } else {
            self.z_rate(delta, delta_dot, z)
        }
    }
    /// Elastic: x_y − |z|, zero at the yield. Yielding: positive (the
    /// unloading is not located, see [`Hysteresis::z_rate_in`]).
    #[inline]
    fn guard(&self, regime: i8, _delta: f64, _delta_dot: f64, z: f64) -> f64 {
        match regime {
            0 => self.x_y - z.abs(),
            _ => 1.0,
        }
    }
    fn switch(&self, regime: i8, _delta: f64, delta_dot: f64, z: f64) -> (i8, f64) {
        if regime == 0 {
            let zc = z.clamp(-self.x_y, self.x_y);
            if zc * delta_dot > 0.0 {
                (if zc > 0.0 { 1 } else { -1 }, zc)
            } else {
                (0, zc)
            }
        } else {
            (0, z)
        }
    }
    /// A yielding regime that unloaded during the step (|z| below x_y at
    /// its end) hands on the elastic one; one still on the yield surface
    /// stays yielding, on the side of z. The elastic regime stays.
    fn settle(&self, regime: i8, _delta: f64, _delta_dot: f64, z: f64) -> i8 {
        if regime == 0 || z.abs() < self.yield_edge() {
            0
        } else if z > 0.0 {
            1
        } else {
            -1
        }
    }
}

impl Sweeper for Bilinear {
    /// Exact: z moves with δ until it reaches ±x_y, then stays.
    fn sweep(&mut self, d0: f64, d1: f64, z0: f64) -> Sweep {
        let dir = (d1 - d0).signum();
        let len = (d1 - d0).abs();
        let target = dir * self.x_y;
        let elastic = (target - z0) * dir; // distance to yield along the path
        if elastic <= 0.0 {
            // already at (or beyond) yield in this direction: z stays
            return Sweep { z1: z0, integral: z0 * (d1 - d0), dz1_dz0: 1.0, dintegral_dz0: d1 - d0 };
        }
        if len <= elastic {
            let z1 = z0 + dir * len;
            Sweep { z1, integral: dir * z0 * len + 0.5 * len * len, dz1_dz0: 1.0, dintegral_dz0: dir * len }
        } else {
            let integral = dir * z0 * elastic + 0.5 * elastic * elastic + self.x_y * (len - elastic);
            Sweep { z1: target, integral, dz1_dz0: 0.0, dintegral_dz0: dir * elastic }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sweep_integral_is_trapezoid_area() {
        let e = Bilinear { x_y: 1.0, ..Default::default() };
        // from z = 0 at δ = 0 up to δ = 3: elastic to δ = 1 (area 1/2), then z = 1 (area 2)
        let s = e.sweep(0.0, 3.0, 0.0);
        assert_eq!(s.z1, 1.0);
        assert!((s.integral - 2.5).abs() < 1e-15);
        // back down from δ = 3 to δ = -3: z from 1 to -1 over 2, then -1 over 4
        let s = e.sweep(3.0, -3.0, 1.0);
        assert_eq!(s.z1, -1.0);
        // ∫_3^-3 z dδ = -(∫_{-3}^{3} z dδ) = -( -1·4 + 0 ) = 4
        assert!((s.integral - 4.0).abs() < 1e-15, "{}", s.integral);
    }

    /// The yielding regime's ż is the law on both sides of the turn (z
    /// stays while δ̇ pushes on, moves with δ̇ once it turns), so it is
    /// continuous at δ̇ = 0 and needs no guard; the step's end hands on
    /// the elastic regime once |z| is below x_y, and keeps a regime still
    /// on the yield surface (on the side of z).
    #[test]
    fn unloading_is_continuous_and_settles_without_an_event() {
        let e = Bilinear { x_y: 1e-3, ..Default::default() };
        let xy = e.x_y;
        for (r, z) in [(1i8, xy), (-1, -xy)] {
            let push = f64::from(r) * 0.02;
            assert_eq!(e.z_rate_in(r, 0.0, push, z), 0.0, "regime {r}: z stays while δ̇ pushes on");
            assert_eq!(e.z_rate_in(r, 0.0, -push, z), -push, "regime {r}: z unloads with δ̇");
            assert_eq!(e.z_rate_in(r, 0.0, 0.0, z), 0.0);
            assert!(e.guard(r, 0.0, -push, z) > 0.0, "regime {r}: the unloading is not an event");
            assert_eq!(e.settle(r, 0.0, -push, z), r, "still on the yield surface");
            assert_eq!(e.settle(r, 0.0, -push, 0.99 * z), 0, "unloaded: elastic");
            // reloaded inside the step: elastic, z moves with δ̇
            assert_eq!(e.z_rate_in(r, 0.0, push, 0.5 * z), push);
        }
        // the elastic regime is frozen (the yield is located) and stays
        assert_eq!(e.z_rate_in(0, 0.0, 0.02, 2.0 * xy), 0.02);
        assert_eq!(e.settle(0, 0.0, 0.02, xy), 0);
        assert_eq!(e.guard(0, 0.0, 0.02, 0.25 * xy), 0.75 * xy);
    }

    #[test]
    fn validate_names_bad_alpha() {
        let e = Bilinear { alpha: 1.5, ..Default::default() };
        let msg = e.validate().unwrap_err().to_string();
        assert!(msg.contains("alpha") && msg.contains("1.5"), "{msg}");
    }
}
