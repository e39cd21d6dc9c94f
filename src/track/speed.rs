//! Speed profile of a ride (docs/model.md §5).
//!
//! ```text
//! v(t) = v₀                                          t ≤ t₁
//!      = v₀ + (v_M − v₀) (1 − cos(π (t − t₁)/(t₂ − t₁)))/2   t₁ < t < t₂
//!      = v_M                                         t₂ ≤ t ≤ t₃
//!      = v_M − (v_M − v₀) (1 − cos(π (t − t₃)/(t₄ − t₃)))/2  t₃ < t < t₄
//!      = v₀                                          t ≥ t₄
//! s(t) = ∫₀ᵗ v dτ   (closed form: a ramp of length T_r contributes
//!        v_start τ ± (Δv/2)(τ − (T_r/π) sin(π τ/T_r)))
//! ```
//!
//! The half-cosine ramps make v continuous and C¹ (v̇ = 0 at both ends of a
//! ramp). A ramp of zero length (t₁ = t₂ or t₃ = t₄) is a jump in v. Before
//! t = 0 the speed is taken as v₀, so s(t) = v₀ t for t < 0 ≤ t₁.
//!
//! The paper (Sága et al., CMES 146(3), 2026, §3.3) gives v₀ = 10 m/s,
//! v_M = 25 m/s and T = 3600 s; the ramp times are an assumption of
//! docs/model.md (t₁ … t₄ = 600, 900, 2700, 3000 s: 67.5 km in one hour).

use crate::error::{Error, Result};
use std::f64::consts::PI;

/// Speed as a function of time: constant, half-cosine ramp up, constant,
/// half-cosine ramp down, constant.
///
/// The configuration's `[ride]` table holds one, keyed by the field names
/// ([`SpeedProfile::KEYS`], read by `io::config`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpeedProfile {
    /// Initial and final speed v₀ (m/s), > 0. Default 10 m/s.
    pub v0_mps: f64,
    /// Cruise speed v_M (m/s), > 0. Default 25 m/s.
    pub v_max_mps: f64,
    /// Start of the ramp up t₁ (s). Default 600 s (assumption).
    pub t1_s: f64,
    /// End of the ramp up t₂ (s). Default 900 s (assumption).
    pub t2_s: f64,
    /// Start of the ramp down t₃ (s). Default 2700 s (assumption).
    pub t3_s: f64,
    /// End of the ramp down t₄ (s). Default 3000 s (assumption).
    pub t4_s: f64,
}

impl Default for SpeedProfile {
    fn default() -> Self {
        SpeedProfile { v0_mps: 10.0, v_max_mps: 25.0, t1_s: 600.0, t2_s: 900.0, t3_s: 2700.0, t4_s: 3000.0 }
    }
}

/// Where `t` falls: a constant piece (its speed) or a ramp (elapsed time τ,
/// ramp length T_r, speed at its start, signed change Δv).
enum Phase {
    Const(f64),
    Ramp { tau: f64, len: f64, start: f64, dv: f64 },
}

impl SpeedProfile {
    /// The names of the fields, in order: the keys of the configuration.
    pub const KEYS: [&'static str; 6] = ["v0_mps", "v_max_mps", "t1_s", "t2_s", "t3_s", "t4_s"];

    /// The field named `key` (one of [`SpeedProfile::KEYS`]).
    pub fn field_mut(&mut self, key: &str) -> Option<&mut f64> {
        Some(match key {
            "v0_mps" => &mut self.v0_mps,
            "v_max_mps" => &mut self.v_max_mps,
            "t1_s" => &mut self.t1_s,
            "t2_s" => &mut self.t2_s,
            "t3_s" => &mut self.t3_s,
            "t4_s" => &mut self.t4_s,
            _ => return None,
        })
    }

    /// A constant speed `v` (m/s) for all t (v₀ = v_M = v, no ramps).
    pub fn constant(v: f64) -> Self {
        SpeedProfile { v0_mps: v, v_max_mps: v, t1_s: 0.0, t2_s: 0.0, t3_s: 0.0, t4_s: 0.0 }
    }

    /// v₀, v_M finite and > 0; t₁ … t₄ finite with 0 ≤ t₁ ≤ t₂ ≤ t₃ ≤ t₄.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [("v0_mps", self.v0_mps), ("v_max_mps", self.v_max_mps)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(name, v, "must be finite and > 0 (m/s)"));
            }
        }
        let times = [("t1_s", self.t1_s), ("t2_s", self.t2_s), ("t3_s", self.t3_s), ("t4_s", self.t4_s)];
        let mut prev = ("0", 0.0);
        for (name, t) in times {
            if !t.is_finite() || t < prev.1 {
                return Err(Error::param(name, t, format!("must be finite and >= {} = {} s", prev.0, prev.1)));
            }
            prev = (name, t);
        }
        Ok(())
    }

    fn phase(&self, t: f64) -> Phase {
        if t <= self.t1_s {
            Phase::Const(self.v0_mps)
        } else if t < self.t2_s {
            Phase::Ramp { tau: t - self.t1_s, len: self.t2_s - self.t1_s, start: self.v0_mps, dv: self.v_max_mps - self.v0_mps }
        } else if t <= self.t3_s {
            Phase::Const(self.v_max_mps)
        } else if t < self.t4_s {
            Phase::Ramp { tau: t - self.t3_s, len: self.t4_s - self.t3_s, start: self.v_max_mps, dv: self.v0_mps - self.v_max_mps }
        } else {
            Phase::Const(self.v0_mps)
        }
    }

    /// Speed v(t) (m/s) at time `t` (s).
    #[inline]
    pub fn v(&self, t: f64) -> f64 {
        match self.phase(t) {
            Phase::Const(v) => v,
            Phase::Ramp { tau, len, start, dv } => start + 0.5 * dv * (1.0 - (PI * tau / len).cos()),
        }
    }

    /// The slowest and fastest speed (m/s) ridden over [0, `duration`] s.
    /// v(t) is monotone between the corners 0, t₁ … t₄ and T, so its
    /// extremes are among them.
    pub fn range_over(&self, duration: f64) -> (f64, f64) {
        let corners = [0.0, self.t1_s, self.t2_s, self.t3_s, self.t4_s, duration];
        corners.iter().filter(|&&t| t <= duration).map(|&t| self.v(t)).fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
    }

    /// The speeds ridden over [0, `duration`] s in words: `10–25 m/s`, or
    /// `constant 10 m/s` with the reason when the ride ends before the
    /// profile's first ramp (t₁) or has no ramp.
    pub fn describe(&self, duration: f64) -> String {
        let (lo, hi) = self.range_over(duration);
        if hi - lo > 1e-9 * hi {
            format!("{lo:.3}–{hi:.3} m/s")
        } else if self.v_max_mps != self.v0_mps && duration <= self.t1_s {
            format!("constant {lo:.3} m/s (the ride ends before the speed ramp starts at t1 = {} s)", self.t1_s)
        } else {
            format!("constant {lo:.3} m/s")
        }
    }

    /// Acceleration v̇(t) (m/s²) at time `t` (s); 0 outside the ramps.
    #[inline]
    pub fn accel(&self, t: f64) -> f64 {
        match self.phase(t) {
            Phase::Const(_) => 0.0,
            Phase::Ramp { tau, len, dv, .. } => 0.5 * dv * PI / len * (PI * tau / len).sin(),
        }
    }

    /// Distance s(t) = ∫₀ᵗ v dτ (m) travelled by time `t` (s), in closed form.
    pub fn distance(&self, t: f64) -> f64 {
        // distance from 0 to the start of each piece, then the part inside it
        let up = self.t2_s - self.t1_s;
        let down = self.t4_s - self.t3_s;
        let dv = self.v_max_mps - self.v0_mps;
        // ∫₀^τ (1 − cos(π x/T))/2 dx = (τ − (T/π) sin(π τ/T))/2
        let ramp_part = |tau: f64, len: f64| 0.5 * (tau - len / PI * (PI * tau / len).sin());
        if t <= self.t1_s {
            return self.v0_mps * t;
        }
        let s1 = self.v0_mps * self.t1_s;
        if t < self.t2_s {
            let tau = t - self.t1_s;
            return s1 + self.v0_mps * tau + dv * ramp_part(tau, up);
        }
        let s2 = s1 + 0.5 * (self.v0_mps + self.v_max_mps) * up;
        if t <= self.t3_s {
            return s2 + self.v_max_mps * (t - self.t2_s);
        }
        let s3 = s2 + self.v_max_mps * (self.t3_s - self.t2_s);
        if t < self.t4_s {
            let tau = t - self.t3_s;
            return s3 + self.v_max_mps * tau - dv * ramp_part(tau, down);
        }
        let s4 = s3 + 0.5 * (self.v0_mps + self.v_max_mps) * down;
        s4 + self.v0_mps * (t - self.t4_s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_range_ridden_is_what_the_ride_reaches() {
        let s = SpeedProfile { v0_mps: 10.0, v_max_mps: 25.0, t1_s: 600.0, t2_s: 900.0, t3_s: 2700.0, t4_s: 3000.0 };
        assert_eq!(s.range_over(120.0), (10.0, 10.0));
        assert!(s.describe(120.0).contains("constant 10.000 m/s (the ride ends before the speed ramp starts at t1 = 600 s)"));
        // halfway up the raised-cosine ramp: (10 + 25)/2
        let (lo, hi) = s.range_over(750.0);
        assert_eq!(lo, 10.0);
        assert!((hi - 17.5).abs() < 1e-12, "{hi}");
        assert_eq!(s.range_over(3600.0), (10.0, 25.0));
        assert_eq!(s.describe(3600.0), "10.000–25.000 m/s");
        assert_eq!(SpeedProfile::constant(20.0).describe(50.0), "constant 20.000 m/s");
    }

    #[test]
    fn every_key_names_its_own_field() {
        let mut p = SpeedProfile::constant(0.0);
        for (i, k) in SpeedProfile::KEYS.iter().enumerate() {
            *p.field_mut(k).unwrap() = i as f64 + 1.0;
        }
        assert_eq!(p, SpeedProfile { v0_mps: 1.0, v_max_mps: 2.0, t1_s: 3.0, t2_s: 4.0, t3_s: 5.0, t4_s: 6.0 });
        assert!(p.field_mut("duration_s").is_none());
    }

    #[test]
    fn defaults_are_model_md() {
        let p = SpeedProfile::default();
        assert_eq!((p.v0_mps, p.v_max_mps, p.t1_s, p.t2_s, p.t3_s, p.t4_s), (10.0, 25.0, 600.0, 900.0, 2700.0, 3000.0));
        assert!(p.validate().is_ok());
    }

    #[test]
    fn paper_ride_is_67_5_km() {
        // 10·600 + 17.5·300 + 25·1800 + 17.5·300 + 10·600 = 67 500 m
        let s = SpeedProfile::default().distance(3600.0);
        assert!((s - 67_500.0).abs() < 1e-9, "{s}");
    }

    #[test]
    fn distance_matches_quadrature_of_v() {
        // composite Simpson on 0.01 s steps (v is C¹ and piecewise smooth
        // with breaks on the grid, so the error is ~1e-10 m): distance must
        // agree to 1e-6 m everywhere.
        let p = SpeedProfile { t1_s: 100.0, t2_s: 137.0, t3_s: 250.0, t4_s: 251.5, ..Default::default() };
        let h = 0.01;
        let mut s = 0.0;
        let mut t = 0.0;
        for k in 0..30_000 {
            s += h / 6.0 * (p.v(t) + 4.0 * p.v(t + 0.5 * h) + p.v(t + h));
            t = (k + 1) as f64 * h;
            if k % 997 == 0 || k == 29_999 {
                assert!((p.distance(t) - s).abs() < 1e-6, "t = {t}: {} vs {s}", p.distance(t));
            }
        }
    }

    #[test]
    fn accel_is_the_derivative_of_v() {
        let p = SpeedProfile::default();
        for t in [650.0, 777.0, 899.0, 2701.0, 2850.0, 2999.0] {
            let h = 1e-3;
            let fd = (p.v(t + h) - p.v(t - h)) / (2.0 * h);
            assert!((fd - p.accel(t)).abs() < 1e-8, "t = {t}: {fd} vs {}", p.accel(t));
        }
    }

    #[test]
    fn v_is_continuous_and_c1_at_ramp_ends() {
        let p = SpeedProfile::default();
        let eps = 1e-7;
        for t in [p.t1_s, p.t2_s, p.t3_s, p.t4_s] {
            // value: a jump would show as |Δv| ≫ v̇_max ε = 0.08 · 1e-7
            assert!((p.v(t + eps) - p.v(t - eps)).abs() < 1e-7, "v jumps at {t}");
            // slope: v̇ → 0 from both sides; |v̇(t ± ε)| ≤ v̈_max ε ≈ 8e-4 · 1e-7
            assert!(p.accel(t - eps).abs() < 1e-9 && p.accel(t + eps).abs() < 1e-9, "v̇ jumps at {t}");
        }
        // peak acceleration of the ramp up: Δv π / (2 T_r)
        assert!((p.accel(750.0) - 15.0 * PI / 600.0).abs() < 1e-12);
    }

    #[test]
    fn constant_profile() {
        let p = SpeedProfile::constant(25.0);
        assert!(p.validate().is_ok());
        for t in [0.0, 1.0, 1000.0] {
            assert_eq!(p.v(t), 25.0);
            assert_eq!(p.accel(t), 0.0);
            assert!((p.distance(t) - 25.0 * t).abs() < 1e-9);
        }
    }

    #[test]
    fn zero_length_ramp_is_a_jump_with_consistent_distance() {
        let p = SpeedProfile { t1_s: 10.0, t2_s: 10.0, t3_s: 20.0, t4_s: 20.0, ..Default::default() };
        assert!(p.validate().is_ok());
        assert_eq!(p.v(9.0), 10.0);
        assert_eq!(p.v(11.0), 25.0);
        assert!((p.distance(30.0) - (100.0 + 250.0 + 100.0)).abs() < 1e-9);
    }

    #[test]
    fn validate_names_the_bad_value() {
        let e = SpeedProfile { v0_mps: 0.0, ..Default::default() }.validate().unwrap_err().to_string();
        assert!(e.contains("`v0_mps` = 0"), "{e}");
        let e = SpeedProfile { t3_s: 800.0, ..Default::default() }.validate().unwrap_err().to_string();
        assert!(e.contains("`t3_s` = 800") && e.contains("t2_s = 900"), "{e}");
        let e = SpeedProfile { t1_s: -1.0, ..Default::default() }.validate().unwrap_err().to_string();
        assert!(e.contains("`t1_s` = -1"), "{e}");
        let e = SpeedProfile { v_max_mps: f64::INFINITY, ..Default::default() }.validate().unwrap_err().to_string();
        assert!(e.contains("v_max_mps"), "{e}");
    }
}
