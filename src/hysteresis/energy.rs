//! Energy dissipated per steady cycle, W(X) = ∮ F dδ for δ(t) = X sin ωt.
//!
//! With F = α k δ + (1 − α) k z + b δ̇, the elastic part integrates to zero
//! over a closed cycle and
//!
//! ```text
//! W(X) = π b ω X²  +  (1 − α) k ∮ z dδ
//! ```
//!
//! (paper Eq. 11; docs/model.md §2). The hysteretic part is rate independent, so
//! it is computed in δ, without time: [`steady_cycle`] finds the reversal
//! value z_top at δ = +X for which one cycle X → −X → X returns to itself.
//! The cycle map P(z_top) is a composition of two monotone sweeps
//! ([`Hysteresis::sweep`]), and its derivative P′ comes with it, so the
//! fixed point is found by Newton's method on P(z) − z, started from the
//! virgin loading curve and safeguarded by plain cycle iteration.
//!
//! **Accuracy.** Sweeps of the piecewise-linear bilinear law are exact. The
//! smooth laws are integrated with adaptive Dormand–Prince 5(4) at relative
//! tolerance 1e-10 with every switch of ψ (δ = 0, z = 0) located, and the
//! fixed point is converged to |P(z) − z| ≤ 1e-9·X. The tests check W
//! against closed forms to 1e-6 relative: the bilinear formula
//! 4(1 − α) k x_y (X − x_y), and Bouc–Wen with n = 1, whose branches are
//! exponentials in δ (`tests` below), plus an independent time-domain RK4
//! integration of ż for n ≠ 1 (tests/oracles.rs). Observed agreement is 1e-8 or better.

use super::{Hysteresis, Sweeper};
use crate::error::{Error, Result};
use std::f64::consts::PI;

/// The steady cycle of one element at one amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyCycle {
    /// Amplitude X (m).
    pub amplitude: f64,
    /// z at the upper reversal δ = +X (m).
    pub z_top: f64,
    /// z at the lower reversal δ = −X (m).
    pub z_bottom: f64,
    /// ∮ z dδ over the cycle (m²), ≥ 0 for a dissipative law.
    pub loop_integral: f64,
    /// Newton iterations used.
    pub iterations: usize,
}

impl SteadyCycle {
    /// Secant stiffness of the steady loop at the upper reversal, F(X)/X (N/m).
    pub fn secant_stiffness<H: Hysteresis + ?Sized>(&self, h: &H) -> f64 {
        h.elastic_stiffness() + h.hysteretic_stiffness() * self.z_top / self.amplitude
    }
}

/// A Newton step shorter than this times X ends the iteration (its
/// second-order remainder is then below 1e-9 relative).
const NEWTON_ACCEPT: f64 = 3e-5;

/// Most Newton iterations before [`steady_cycle`] reports no convergence.
pub const MAX_CYCLE_ITERATIONS: usize = 200;

/// The steady hysteresis cycle of amplitude `x` (m).
pub fn steady_cycle<H: Hysteresis + ?Sized>(h: &H, x: f64) -> Result<SteadyCycle> {
    steady_cycle_with(h, &mut *h.sweeper(2.0 * x), x)
}

/// The steady cycles at several amplitudes (m), sharing one sweeper.
pub fn steady_cycles<H: Hysteresis + ?Sized>(h: &H, amplitudes: &[f64]) -> Result<Vec<SteadyCycle>> {
    let scale = 2.0 * amplitudes.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut sw = h.sweeper(scale);
    let mut prev: Option<SteadyCycle> = None;
    amplitudes
        .iter()
        .map(|&x| {
            // warm start: the previous reversal value, scaled to this amplitude
            let guess = prev.map(|p| (p.z_top * x / p.amplitude).clamp(-h.z_saturation(), h.z_saturation()));
            let c = steady_cycle_from(h, &mut *sw, x, guess)?;
            prev = Some(c);
            Ok(c)
        })
        .collect()
}

/// W(X) in J at several amplitudes (m) for δ = X sin ωt, `omega` in rad/s.
pub fn energies<H: Hysteresis + ?Sized>(h: &H, amplitudes: &[f64], omega: f64) -> Result<Vec<f64>> {
    Ok(steady_cycles(h, amplitudes)?.iter().map(|c| cycle_energy(h, c, omega)).collect())
}

/// W of a computed steady cycle (J).
pub fn cycle_energy<H: Hysteresis + ?Sized>(h: &H, c: &SteadyCycle, omega: f64) -> f64 {
    PI * h.damping() * omega * c.amplitude * c.amplitude + h.hysteretic_stiffness() * c.loop_integral
}

/// The steady cycle of amplitude `x` (m) using a sweeper of `h`.
pub fn steady_cycle_with<H: Hysteresis + ?Sized>(h: &H, sw: &mut dyn Sweeper, x: f64) -> Result<SteadyCycle> {
    steady_cycle_from(h, sw, x, None)
}

/// As [`steady_cycle_with`], starting Newton from `guess` (z at δ = +X, m)
/// instead of the virgin loading curve.
pub fn steady_cycle_from<H: Hysteresis + ?Sized>(
    h: &H,
    sw: &mut dyn Sweeper,
    x: f64,
    guess: Option<f64>,
) -> Result<SteadyCycle> {
    if !(x.is_finite() && x > 0.0) {
        return Err(Error::param("amplitude", x, "must be finite and > 0"));
    }
    if h.degrades() {
        return Err(Error::Spec(
            "a degrading element (bwbn with a δ or ζ_s p non-zero) has no steady cycle: its loops change with the \
             energy it dissipates, so W is defined per cycle (hysfit loop --cycles N)"
                .into(),
        ));
    }
    if !h.has_state() {
        return Ok(SteadyCycle { amplitude: x, z_top: 0.0, z_bottom: 0.0, loop_integral: 0.0, iterations: 0 });
    }
    let zsat = h.z_saturation();
    let tol = 1e-9 * x;
    // default start: virgin loading from rest, δ 0 → X with z = 0
    let mut z = match guess {
        Some(g) => g,
        None => sw.sweep(0.0, x, 0.0).z1,
    };
    let mut last_r = f64::NAN;
    for it in 1..=MAX_CYCLE_ITERATIONS {
        let down = sw.sweep(x, -x, z);
        let up = sw.sweep(-x, x, down.z1);
        let r = up.z1 - z;
        if !r.is_finite() {
            return Err(Error::NoConvergence {
                what: format!("steady cycle at X = {x:e} m"),
                detail: "z became non-finite".into(),
            });
        }
        if r.abs() <= tol {
            return Ok(SteadyCycle {
                amplitude: x,
                z_top: z,
                z_bottom: down.z1,
                loop_integral: down.integral + up.integral,
                iterations: it,
            });
        }
        let slope = up.dz1_dz0 * down.dz1_dz0 - 1.0; // P'(z) − 1, in [−1, 0]
        let newton = z - r / slope;
        if slope < -1e-12 && newton.is_finite() && newton.abs() <= zsat.max(x) * 1.0001 {
            let dz = newton - z;
            if dz.abs() <= NEWTON_ACCEPT * x {
                // quadratic convergence: the next residual is O(dz²); carry
                // the loop integral to the new point to first order (its
                // error is O(dz²) too, below 1e-9 relative)
                let dint = down.dintegral_dz0 + up.dintegral_dz0 * down.dz1_dz0;
                return Ok(SteadyCycle {
                    amplitude: x,
                    z_top: newton,
                    z_bottom: down.z1 + down.dz1_dz0 * dz,
                    loop_integral: down.integral + up.integral + dint * dz,
                    iterations: it,
                });
            }
            z = newton;
        } else {
            z = up.z1; // plain cycle iteration (contracting)
        }
        last_r = r;
    }
    Err(Error::NoConvergence {
        what: format!("steady cycle at X = {x:e} m"),
        detail: format!("|P(z) - z| = {:e} m after {MAX_CYCLE_ITERATIONS} iterations", last_r.abs()),
    })
}

/// Energy dissipated per steady cycle of δ = X sin(ω t), in J; `omega` in
/// rad/s (it only enters through the viscous part b).
pub fn energy_per_cycle<H: Hysteresis + ?Sized>(h: &H, x: f64, omega: f64) -> Result<f64> {
    Ok(cycle_energy(h, &steady_cycle(h, x)?, omega))
}

/// The 24 paper amplitudes 0.5, 1.0, …, 12.0 mm, in m.
pub fn paper_amplitudes() -> Vec<f64> {
    (1..=24).map(|j| j as f64 * 0.5e-3).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::{Bilinear, BoucWen, Linear};

    #[test]
    fn linear_energy_is_pi_b_omega_x2() {
        let e = Linear { k: 1.5e5, b: 1e4 };
        let w = 2.0 * PI;
        for x in [1e-3, 5e-3, 1.2e-2] {
            let got = energy_per_cycle(&e, x, w).unwrap();
            let exact = PI * 1e4 * w * x * x;
            assert!((got - exact).abs() <= 1e-14 * exact);
        }
    }

    #[test]
    fn bilinear_energy_matches_parallelogram() {
        let e = Bilinear { k: 2e5, alpha: 0.3, x_y: 2e-3, b: 0.0 };
        for x in paper_amplitudes() {
            let got = energy_per_cycle(&e, x, 1.0).unwrap();
            let exact = if x > e.x_y { 4.0 * (1.0 - e.alpha) * e.k * e.x_y * (x - e.x_y) } else { 0.0 };
            // exact arithmetic up to round-off in a few sums
            assert!((got - exact).abs() <= 1e-12 * exact.max(1e-6), "X={x} got {got} exact {exact}");
        }
    }

    /// Closed-form steady ∮ z dδ of Bouc–Wen with n = 1. On each branch
    /// dz/dδ = A − ψ|z| with constant ψ, so z is an exponential in δ; the
    /// reversal value comes from iterating the exact branch map.
    fn bw_n1_loop(e: &BoucWen, x: f64) -> f64 {
        // one exact branch: from (d0, z0) moving by length l in direction dir,
        // with psi chosen by sign(dir·z). Returns (z1, ∫ z dδ).
        let branch = |z0: f64, l: f64, psi: f64, zsign: f64, dir: f64| -> (f64, f64) {
            // in t = dir·δ: y = dir·… ; write w = zsign·z ≥ 0, dw/dt = dir·zsign·(A − psi·w)
            let s = dir * zsign;
            let w0 = zsign * z0;
            let r = s * psi; // dw/dt = s·A − r·w
            let w_inf = s * e.a / r;
            let w = |t: f64| w_inf + (w0 - w_inf) * (-r * t).exp();
            let int_w = w_inf * l + (w0 - w_inf) * (1.0 - (-r * l).exp()) / r; // ∫_0^l w dt
            (zsign * w(l), dir * zsign * int_w)
        };
        // a half cycle from the reversal at dir·(−X) to dir·X, starting at z0 with sign opposite to dir
        let half = |z0: f64, dir: f64| -> (f64, f64) {
            let l = 2.0 * x;
            if z0 * dir < 0.0 {
                // unloading part (dir·z < 0): ψ = γ − β, until z = 0
                let psi = e.gamma - e.beta;
                let zs = z0.signum();
                // time to zero: w(t) = 0
                let s = dir * zs;
                let r = s * psi;
                let w0 = zs * z0;
                let w_inf = s * e.a / r;
                let t0 = -((0.0 - w_inf) / (w0 - w_inf)).ln() / r;
                if !(t0 < l) {
                    return branch(z0, l, psi, zs, dir); // no zero crossing on this half
                }
                let (_, i1) = branch(z0, t0, psi, zs, dir);
                let (z2, i2) = branch(0.0, l - t0, e.gamma + e.beta, dir, dir);
                (z2, i1 + i2)
            } else {
                branch(z0, l, e.gamma + e.beta, dir, dir)
            }
        };
        let mut z = x.min(0.9 * e.a / (e.beta + e.gamma));
        let mut total = 0.0;
        for _ in 0..500 {
            let (zb, i1) = half(z, -1.0);
            let (zt, i2) = half(zb, 1.0);
            total = i1 + i2;
            if (zt - z).abs() < 1e-16 {
                break;
            }
            z = zt;
        }
        total
    }

    #[test]
    fn bouc_wen_n1_matches_closed_form() {
        for (beta, gamma) in [(300.0, 200.0), (600.0, -100.0), (150.0, 350.0)] {
            let e = BoucWen { n: 1.0, beta, gamma, ..Default::default() };
            for x in [0.5e-3, 3e-3, 12e-3] {
                let got = steady_cycle(&e, x).unwrap().loop_integral;
                let exact = bw_n1_loop(&e, x);
                // the issue's accuracy target: 1e-6 relative
                assert!((got - exact).abs() <= 1e-6 * exact, "beta {beta} gamma {gamma} X {x}: {got} vs {exact}");
            }
        }
    }
}
