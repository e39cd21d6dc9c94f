//! What the three smooth laws (Bouc–Wen, Wang–Wen, generalised Bouc–Wen)
//! share: the evolution law
//!
//! ```text
//! ż = (A − |z|ⁿ ψ) δ̇,     ψ = ψ(sgn δ, sgn δ̇, sgn z)
//! ```
//!
//! in which only the shape function ψ differs, and its rate-independent form
//! dz/dδ = A − |z|ⁿ ψ along a monotone path. ψ is piecewise constant: it can
//! change only where δ = 0 (a known point) or z = 0 (located as an event),
//! so [`sweep`] integrates each constant-ψ piece with adaptive
//! Dormand–Prince 5(4) ([`crate::ode`]), with relative tolerance
//! [`SWEEP_RTOL`] on z and on ∫ z dδ.
//!
//! On a constant-ψ piece the ODE is autonomous and scalar, so the flow is a
//! translation in Φ(z) = ∫ dz/g(z), g = A − ψ|z|ⁿ, and ∂z₁/∂z₀ = g(z₁)/g(z₀)
//! exactly; the product over pieces gives the sensitivity that the steady-
//! cycle Newton iteration in [`super::energy`] needs, at no extra cost.

use super::Sweep;
use crate::ode::{dp5_dense, dp5_new_step, dp5_step};

/// Relative tolerance of the sweep integration (on z and ∫ z dδ). The
/// absolute tolerance is this times the path length (and its square).
pub const SWEEP_RTOL: f64 = 1e-11;

/// A smooth Bouc–Wen-type law, described by A, n and its shape function.
pub trait Shape {
    /// A (–), 1 for every law in the paper.
    fn a(&self) -> f64;
    /// Exponent n (–).
    fn n(&self) -> f64;
    /// ψ for the signs of δ, δ̇ and z (each −1, 0 or +1); unit m⁻ⁿ.
    fn psi(&self, s_delta: f64, s_dir: f64, s_z: f64) -> f64;

    /// Saturation bound of |z| (m): (A / ψ_min)^(1/n) over the loading
    /// phases (δ̇ z > 0); ∞ if some loading ψ ≤ 0 (inadmissible).
    fn saturation(&self) -> f64 {
        let mut psi_min = f64::INFINITY;
        for sd in [-1.0, 1.0] {
            for dir in [-1.0, 1.0] {
                psi_min = psi_min.min(self.psi(sd, dir, dir));
            }
        }
        if psi_min > 0.0 {
            (self.a() / psi_min).powf(1.0 / self.n())
        } else {
            f64::INFINITY
        }
    }
}

/// ż = (A − |z|ⁿ ψ) δ̇ in m/s.
#[inline]
pub fn z_rate<S: Shape + ?Sized>(s: &S, delta: f64, delta_dot: f64, z: f64) -> f64 {
    let psi = s.psi(super::sgn(delta), super::sgn(delta_dot), super::sgn(z));
    (s.a() - z.abs().powf(s.n()) * psi) * delta_dot
}

/// Advance z along the monotone path δ: `d0 → d1` from `z0`.
pub fn sweep<S: Shape + ?Sized>(s: &S, d0: f64, d1: f64, z0: f64) -> Sweep {
    let a = s.a();
    let n = s.n();
    let dir = if d1 >= d0 { 1.0 } else { -1.0 };
    let scale = (d1 - d0).abs().max(f64::MIN_POSITIVE);
    let atol = [SWEEP_RTOL * scale, SWEEP_RTOL * scale * scale];
    let mut d = d0;
    let mut z = z0;
    let mut integral = 0.0;
    let mut sens = 1.0;
    let mut h = scale / 8.0;
    while (d1 - d) * dir > 0.0 {
        // The piece: ψ constant until δ = 0 or z = 0.
        let sd = if d != 0.0 { d.signum() } else { dir };
        let end = if d * d1 < 0.0 { 0.0 } else { d1 };
        let sz = if z != 0.0 { z.signum() } else { dir };
        let psi = s.psi(sd, dir, sz);
        let g = |z: f64| a - z.abs().powf(n) * psi;
        // independent variable t = dir·(δ − d) ∈ [0, len]; y = [z, ∫ z dδ]
        let len = (end - d).abs();
        let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
            dy[0] = dir * (a - y[0].abs().powf(n) * psi);
            dy[1] = dir * y[0];
        };
        let g_start = g(z);
        let mut t = 0.0;
        let mut y = [z, 0.0];
        let mut k1 = [0.0; 2];
        f(0.0, &y, &mut k1);
        let mut crossed = false;
        while t < len {
            let hh = h.min(len - t);
            let last = hh >= len - t;
            let st = dp5_step(&mut f, t, &y, &k1, hh, SWEEP_RTOL, &atol);
            if st.err > 1.0 || !st.err.is_finite() {
                h = dp5_new_step(hh, st.err.min(1e10)).max(scale * 1e-14);
                continue;
            }
            if st.y[0] * sz < 0.0 {
                // z crossed 0 inside this step: locate it on the dense output,
                // then land on it with a fresh (shorter, hence accurate) step.
                let (mut lo, mut hi) = (0.0, 1.0);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    if dp5_dense(&y, &st, hh, mid)[0] * sz > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if hi - lo < 1e-15 {
                        break;
                    }
                }
                let hc = hh * hi;
                let land = dp5_step(&mut f, t, &y, &k1, hc, SWEEP_RTOL, &atol);
                t += hc;
                y = [0.0, land.y[1]];
                crossed = true;
                break;
            }
            h = dp5_new_step(hh, st.err);
            t = if last { len } else { t + hh };
            y = st.y;
            k1 = st.k[6];
        }
        integral += y[1];
        let g_end = g(y[0]);
        sens *= if g_start != 0.0 { g_end / g_start } else { 0.0 };
        z = y[0];
        d = if crossed { d + dir * t } else { end };
    }
    Sweep { z1: z, integral, dz1_dz0: sens }
}
