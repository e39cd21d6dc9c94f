//! What the three smooth laws (Bouc–Wen, Wang–Wen, generalised Bouc–Wen)
//! share: the evolution law
//!
//! ```text
//! ż = (A − |z|ⁿ ψ) δ̇,     ψ = ψ(sgn δ, sgn δ̇, sgn z)
//! ```
//!
//! in which only the shape function ψ differs, and its rate-independent form
//! dz/dδ = A − |z|ⁿ ψ along a monotone path.
//!
//! ## How sweeps are computed
//!
//! ψ is piecewise constant: it changes only where δ = 0 (a known point) or
//! z = 0. On a piece with constant ψ, w = |z| obeys the autonomous scalar ODE
//! dw/dτ = A − ψ wⁿ (moving away from z = 0) or its time reverse (moving
//! towards it), with τ = |δ − δ₀|. Every solution of an autonomous ODE is a
//! shift of one **master curve** w_ψ(τ), w_ψ(0) = 0, so a piece is two
//! look-ups: τ₀ = w_ψ⁻¹(w₀), w₁ = w_ψ(τ₀ ± L), and ∫ w dτ is a difference of
//! the master curve's running integral J_ψ(τ) = ∫₀^τ w_ψ. A [`SmoothSweeper`]
//! integrates each master curve once, lazily and only as far as it is needed,
//! with adaptive Dormand–Prince 5(4) at relative tolerance [`SWEEP_RTOL`]
//! (absolute: the same times the length scale), and keeps the steps for the
//! 4th-order dense output. All amplitudes of a calibration then share at most
//! eight curves (one per sign pattern), which is what makes W(X) at 24
//! amplitudes cost tens of microseconds.
//!
//! The flow of a piece is a translation in τ, so ∂w₁/∂w₀ = g(w₁)/g(w₀) with
//! g = A − ψ wⁿ exactly; the product over pieces is the sensitivity the
//! steady-cycle Newton iteration in [`super::energy`] uses. Since dz/dδ = g,
//! ∂(∫ z dδ)/∂z₀ over a piece is S₀ Δz / g(z₀), also free.
//!
//! States a master curve cannot reach (|z| above the saturation of the
//! current ψ, which a gbw loop can enter when ψ jumps at δ = 0) fall back to
//! direct adaptive integration of the piece.

use super::{Sweep, Sweeper};
use crate::ode::{dp5_dense, dp5_new_step, dp5_step, Dp5};

/// Relative tolerance of sweep integration (on z and ∫ z dδ).
pub const SWEEP_RTOL: f64 = 1e-10;

/// A smooth Bouc–Wen-type law, described by A, n and its shape function.
pub trait Shape {
    /// A (–), 1 for every law in the paper.
    fn a(&self) -> f64;
    /// Exponent n (–).
    fn n(&self) -> f64;
    /// ψ for the signs of δ, δ̇ and z (each −1, 0 or +1); unit m⁻ⁿ.
    fn psi(&self, s_delta: f64, s_dir: f64, s_z: f64) -> f64;

    /// Whether ψ depends on sgn(δ) (only the generalised law's does).
    fn depends_on_delta_sign(&self) -> bool {
        false
    }

    /// The time-domain regime: sgn δ (frozen during a step) for a shape that
    /// depends on it, else 0 (no switching needed: ż is continuous).
    fn delta_regime(&self, delta: f64, delta_dot: f64) -> i8 {
        if !self.depends_on_delta_sign() {
            return 0;
        }
        let s = if delta != 0.0 { delta } else { delta_dot };
        if s >= 0.0 {
            1
        } else {
            -1
        }
    }

    /// The smallest saturation value over the loading phases (m):
    /// (A / ψ_max)^(1/n). A law whose z saturates within nanometres on one
    /// side is a stiff switch in time, not a spring.
    fn saturation_min(&self) -> f64 {
        let mut psi_max: f64 = 0.0;
        for sd in [-1.0, 1.0] {
            for dir in [-1.0, 1.0] {
                psi_max = psi_max.max(self.psi(sd, dir, dir));
            }
        }
        if psi_max > 0.0 {
            (self.a() / psi_max).powf(1.0 / self.n())
        } else {
            f64::INFINITY
        }
    }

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

/// The [`super::Hysteresis`] impl of a smooth law: a [`Shape`] with fields
/// `k`, `alpha`, `b`; F = α k δ + (1 − α) k z + b δ̇ and ż = (A − |z|ⁿ ψ) δ̇.
#[macro_export]
#[doc(hidden)]
macro_rules! impl_smooth_hysteresis {
    ($t:ty) => {
        impl $crate::hysteresis::Hysteresis for $t {
            #[inline]
            fn force(&self, delta: f64, delta_dot: f64, z: f64) -> f64 {
                $crate::hysteresis::hysteretic_force(self.k, self.alpha, self.b, delta, delta_dot, z)
            }
            #[inline]
            fn z_rate(&self, delta: f64, delta_dot: f64, z: f64) -> f64 {
                $crate::hysteresis::smooth::z_rate(self, delta, delta_dot, z)
            }
            fn sweeper(&self, scale: f64) -> Box<dyn $crate::hysteresis::Sweeper + '_> {
                Box::new($crate::hysteresis::smooth::SmoothSweeper::new(self, scale))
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
                $crate::hysteresis::smooth::Shape::saturation(self)
            }
            fn z_saturation_min(&self) -> f64 {
                $crate::hysteresis::smooth::Shape::saturation_min(self)
            }
            fn switches(&self) -> bool {
                $crate::hysteresis::smooth::Shape::depends_on_delta_sign(self)
            }
            fn regime(&self, delta: f64, delta_dot: f64, _z: f64) -> i8 {
                $crate::hysteresis::smooth::Shape::delta_regime(self, delta, delta_dot)
            }
            #[inline]
            fn z_rate_in(&self, regime: i8, delta: f64, delta_dot: f64, z: f64) -> f64 {
                $crate::hysteresis::smooth::z_rate_frozen(self, regime, delta, delta_dot, z)
            }
            fn z_exponent(&self) -> Option<f64> {
                Some($crate::hysteresis::smooth::Shape::n(self))
            }
            #[inline]
            fn z_rate_in_pow(&self, regime: i8, delta: f64, delta_dot: f64, z: f64, zn: f64) -> f64 {
                $crate::hysteresis::smooth::z_rate_frozen_pow(self, regime, delta, delta_dot, z, zn)
            }
            #[inline]
            fn guard(&self, regime: i8, delta: f64, _delta_dot: f64, _z: f64) -> f64 {
                if regime == 0 { 1.0 } else { regime as f64 * delta }
            }
            fn switch(&self, regime: i8, _delta: f64, delta_dot: f64, z: f64) -> (i8, f64) {
                // δ crosses zero in the direction of δ̇
                let s = if delta_dot > 0.0 { 1 } else if delta_dot < 0.0 { -1 } else { -regime };
                (s, z)
            }
        }
    };
}

/// ż with sgn(δ) frozen to `regime` (±1; 0 uses the live sign) when the shape depends on it; the
/// live signs of δ̇ and z enter as usual (ż is continuous across those).
#[inline]
pub fn z_rate_frozen<S: Shape + ?Sized>(s: &S, regime: i8, delta: f64, delta_dot: f64, z: f64) -> f64 {
    z_rate_frozen_pow(s, regime, delta, delta_dot, z, z.abs().powf(s.n()))
}

/// [`z_rate_frozen`] given |z|ⁿ = `zn`.
#[inline]
pub fn z_rate_frozen_pow<S: Shape + ?Sized>(s: &S, regime: i8, delta: f64, delta_dot: f64, z: f64, zn: f64) -> f64 {
    let sd = if regime == 0 { super::sgn(delta) } else { regime as f64 };
    let psi = s.psi(sd, super::sgn(delta_dot), super::sgn(z));
    (s.a() - zn * psi) * delta_dot
}

/// ż = (A − |z|ⁿ ψ) δ̇ in m/s.
#[inline]
pub fn z_rate<S: Shape + ?Sized>(s: &S, delta: f64, delta_dot: f64, z: f64) -> f64 {
    z_rate_frozen(s, 0, delta, delta_dot, z)
}

/// Most steps of one master curve before the sweeper gives up on it.
const MAX_CURVE_STEPS: usize = 20_000;

/// A master curve w(τ) of dw/dτ = A − ψ wⁿ with J = ∫ w dτ: the lower one
/// starts at w(0) = 0 and rises; for ψ > 0 an upper one starts above the
/// saturation value and falls towards it.
#[derive(Debug, Clone)]
struct Curve {
    a: f64,
    n: f64,
    psi: f64,
    /// +1 for a rising curve, −1 for a falling one.
    m: f64,
    atol: [f64; 2],
    t: Vec<f64>,
    y: Vec<[f64; 2]>,
    steps: Vec<Dp5<2>>,
    k1: [f64; 2],
    h: f64,
    saturated: bool,
    failed: bool,
    /// |w| beyond which the curve is a runaway and fails.
    w_cap: f64,
}

impl Curve {
    fn new(a: f64, n: f64, psi: f64, w_start: f64, scale: f64) -> Self {
        let rate0 = a - psi * w_start.powf(n);
        // tolerances on this curve's own scale: a curve saturating far below
        // the path length would otherwise be stiff and invisible to the
        // error control
        let scale_w = if psi > 0.0 { scale.min((a / psi).powf(1.0 / n)).max(f64::MIN_POSITIVE) } else { scale };
        let mut c = Curve {
            a,
            n,
            psi,
            m: if rate0 >= 0.0 { 1.0 } else { -1.0 },
            atol: [SWEEP_RTOL * scale_w, SWEEP_RTOL * scale_w * scale],
            t: vec![0.0],
            y: vec![[w_start, 0.0]],
            steps: Vec::new(),
            k1: [0.0; 2],
            h: 1e-4 * scale_w,
            saturated: false,
            failed: false,
            w_cap: f64::INFINITY,
        };
        c.k1 = [rate0, w_start];
        c
    }

    /// The dimensionless rising curve du/dσ = 1 ∓ uⁿ (sign = sgn ψ) that
    /// every lower curve of the same n and sign of ψ is a scaling of
    /// ([`SmoothSweeper::piece`]). Its tolerances are 10⁻³ of the relative
    /// one in absolute terms, so that paths much shorter than the
    /// saturation value (u ≪ 1) keep their relative accuracy.
    fn universal(n: f64, sign: f64, u_cap: f64) -> Self {
        let mut c = Curve::new(1.0, n, sign, 0.0, 1.0);
        c.atol = [1e-3 * SWEEP_RTOL; 2];
        c.w_cap = u_cap;
        c
    }

    fn rate(&self, w: f64) -> f64 {
        self.a - self.psi * w.abs().powf(self.n)
    }

    /// One more accepted step; false when the curve cannot grow.
    fn extend(&mut self) -> bool {
        if self.saturated || self.failed {
            return false;
        }
        if self.steps.len() >= MAX_CURVE_STEPS {
            self.failed = true;
            return false;
        }
        let (a, n, psi) = (self.a, self.n, self.psi);
        let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
            dy[0] = a - psi * y[0].abs().powf(n);
            dy[1] = y[0];
        };
        let t0 = *self.t.last().unwrap();
        let y0 = *self.y.last().unwrap();
        loop {
            let h = self.h;
            let st = dp5_step(&mut f, t0, &y0, &self.k1, h, SWEEP_RTOL, &self.atol);
            if !(st.err <= 1.0) {
                self.h = dp5_new_step(h, if st.err.is_finite() { st.err } else { 1e10 });
                if self.h < 1e-300 {
                    self.failed = true;
                    return false;
                }
                continue;
            }
            if !(st.y[0].abs() < 1e6 * (1.0 + y0[0].abs())) || st.y[0].abs() > self.w_cap {
                // runaway: a hardening curve with n > 1 blows up at finite τ
                self.failed = true;
                return false;
            }
            if psi > 0.0 && self.m * (st.y[0] - y0[0]) <= 0.0 {
                // no further growth in floating point: saturated at y0
                self.saturated = true;
                return false;
            }
            self.h = dp5_new_step(h, st.err);
            self.k1 = st.k[6];
            self.t.push(t0 + h);
            self.y.push(st.y);
            self.steps.push(st);
            // |w − w_sat| ≈ rate·w/(n A): below 1e-10/n relative, call it saturated
            if psi > 0.0 && self.rate(st.y[0]).abs() <= 1e-10 * a {
                self.saturated = true;
            }
            return true;
        }
    }

    /// [w, J] at τ ≥ 0 (extends the curve as needed).
    fn at(&mut self, tau: f64) -> Option<[f64; 2]> {
        if tau <= 0.0 {
            return Some(self.y[0]);
        }
        while *self.t.last().unwrap() < tau {
            if !self.extend() {
                if self.saturated {
                    let te = *self.t.last().unwrap();
                    let [w, j] = *self.y.last().unwrap();
                    return Some([w, j + w * (tau - te)]);
                }
                return None;
            }
        }
        let i = self.t.partition_point(|&t| t <= tau).saturating_sub(1).min(self.steps.len() - 1);
        let h = self.t[i + 1] - self.t[i];
        let th = ((tau - self.t[i]) / h).clamp(0.0, 1.0);
        Some(dp5_dense(&self.y[i], &self.steps[i], h, th))
    }

    /// τ with w(τ) = w (extends the curve as needed); None if unreachable.
    fn tau_of(&mut self, w: f64) -> Option<f64> {
        if !w.is_finite() {
            return None;
        }
        let m = self.m;
        let w_start = self.y[0][0];
        if m * (w - w_start) <= 0.0 {
            return if w == w_start || (m > 0.0 && w <= 0.0) { Some(0.0) } else { None };
        }
        while m * (self.y.last().unwrap()[0] - w) < 0.0 {
            if !self.extend() {
                let we = self.y.last().unwrap()[0];
                if self.saturated && m * (w - we) <= 1e-9 * we {
                    return Some(*self.t.last().unwrap());
                }
                return None;
            }
        }
        let i = self.y.partition_point(|y| m * (y[0] - w) <= 0.0).saturating_sub(1).min(self.steps.len() - 1);
        let h = self.t[i + 1] - self.t[i];
        // m·(w(θ) − w) increases on the step: Illinois (modified regula falsi) on the dense output
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let (mut flo, mut fhi) = (m * (self.y[i][0] - w), m * (self.y[i + 1][0] - w));
        if flo >= 0.0 {
            return Some(self.t[i]);
        }
        if fhi <= 0.0 {
            return Some(self.t[i + 1]);
        }
        let mut side = 0;
        let mut mid = 0.5;
        for _ in 0..60 {
            mid = (lo * fhi - hi * flo) / (fhi - flo);
            let fm = m * (dp5_dense(&self.y[i], &self.steps[i], h, mid)[0] - w);
            if fm.abs() <= 1e-15 * w || hi - lo < 1e-15 {
                break;
            }
            if fm > 0.0 {
                hi = mid;
                fhi = fm;
                if side == -1 {
                    flo *= 0.5;
                }
                side = -1;
            } else {
                lo = mid;
                flo = fm;
                if side == 1 {
                    fhi *= 0.5;
                }
                side = 1;
            }
        }
        Some(self.t[i] + mid * h)
    }
}

/// Sweeps of a smooth law, sharing master curves across calls.
#[derive(Debug, Clone)]
pub struct SmoothSweeper {
    a: f64,
    n: f64,
    scale: f64,
    /// ψ by sign pattern index (sd, dir, sz ∈ ±1 → 0..8)
    psi: [f64; 8],
    /// Start of the falling curves: above every reachable |z| (m).
    w_top: f64,
    curves: Vec<Curve>,
    /// The universal lower curves (one per sign of ψ), see [`Self::piece`].
    universal: Vec<Curve>,
    /// |z| beyond which a piece is a runaway (m): [`Z_CAP`] times the scale.
    z_cap: f64,
}

/// A |z| above this many path lengths (or saturation values) is a runaway:
/// the hysteretic force would exceed the linear one a thousandfold. It stops
/// a hardening curve with n > 1, which blows up at finite τ, after a few
/// hundred steps instead of the step limit.
const Z_CAP: f64 = 1e3;

/// The index of a sign pattern (sgn δ, sgn δ̇, sgn z; each ±1) in [`psi_table`].
pub(super) fn pattern(sd: f64, dir: f64, sz: f64) -> usize {
    ((sd > 0.0) as usize) << 2 | ((dir > 0.0) as usize) << 1 | (sz > 0.0) as usize
}

/// ψ of law `s` for each of the eight sign patterns, by [`pattern`].
pub(super) fn psi_table<S: Shape + ?Sized>(s: &S) -> [f64; 8] {
    let mut psi = [0.0; 8];
    for sd in [-1.0, 1.0] {
        for dir in [-1.0, 1.0] {
            for sz in [-1.0, 1.0] {
                psi[pattern(sd, dir, sz)] = s.psi(sd, dir, sz);
            }
        }
    }
    psi
}

impl SmoothSweeper {
    /// A sweeper for law `s`; `scale` (m) is the largest path length of
    /// interest and sets the absolute tolerance.
    pub fn new<S: Shape + ?Sized>(s: &S, scale: f64) -> Self {
        let psi = psi_table(s);
        let zsat = s.saturation();
        let w_top = 1.05 * zsat.min(1e6 * scale);
        // absolute tolerances follow the smaller of path length and |z| bound
        let scale = scale.min(zsat).max(f64::MIN_POSITIVE);
        SmoothSweeper { a: s.a(), n: s.n(), scale, psi, w_top, curves: Vec::new(), universal: Vec::new(), z_cap: Z_CAP * scale }
    }

    fn curve(&mut self, psi: f64, upper: bool) -> &mut Curve {
        let w_start = if upper { self.w_top } else { 0.0 };
        let idx = match self.curves.iter().position(|c| c.psi == psi && c.y[0][0] == w_start) {
            Some(i) => i,
            None => {
                self.curves.push(Curve::new(self.a, self.n, psi, w_start, self.scale));
                self.curves.len() - 1
            }
        };
        &mut self.curves[idx]
    }

    /// One constant-ψ piece of length `len` from |z| = w0. Returns
    /// (w1, ∫ w dτ, length used); length used < len means z reached 0.
    ///
    /// A lower curve with ψ ≠ 0 is read off the universal curve of its n and
    /// sign of ψ: with w = s u, τ = (s/A) σ and s = (A/|ψ|)^(1/n),
    /// dw/dτ = A − ψ wⁿ becomes du/dσ = 1 − sgn(ψ) uⁿ, and J = (s²/A) ∫ u dσ.
    /// All phases of a law then share at most two lower curves.
    fn piece(&mut self, psi: f64, away: bool, w0: f64, len: f64) -> (f64, f64, f64) {
        // above this ψ's saturation value the falling curve applies
        let upper = psi > 0.0 && self.a - psi * w0.powf(self.n) < 0.0;
        let read = if !upper && psi != 0.0 {
            let s = (self.a / psi.abs()).powf(1.0 / self.n);
            let (n, sign) = (self.n, psi.signum());
            let i = match self.universal.iter().position(|c| c.psi == sign) {
                Some(i) => i,
                None => {
                    // the cap in u of the phase with the smallest s
                    let psi_max = self.psi.iter().filter(|p| p.signum() == sign).fold(0.0f64, |m, p| m.max(p.abs()));
                    let u_cap = self.z_cap / (self.a / psi_max).powf(1.0 / n);
                    self.universal.push(Curve::universal(n, sign, u_cap));
                    self.universal.len() - 1
                }
            };
            read_piece(&mut self.universal[i], false, away, w0, len, [s, s / self.a, s * s / self.a])
        } else {
            read_piece(self.curve(psi, upper), upper, away, w0, len, [1.0; 3])
        };
        read.unwrap_or_else(|| direct_piece(self.a, self.n, psi, away, w0, len, self.scale))
    }
}

/// One piece read off master curve `c`, whose variable is w/s, whose time
/// is τ/t_s and whose integral is J/j_s (`scales` = [s, t_s, j_s]; all 1
/// for a curve of the law's own ψ); same contract as
/// [`SmoothSweeper::piece`]. None when the curve cannot give it (an upper
/// curve moving towards z = 0, or a curve that failed): the piece is then
/// integrated directly.
fn read_piece(c: &mut Curve, upper: bool, away: bool, w0: f64, len: f64, scales: [f64; 3]) -> Option<(f64, f64, f64)> {
    let [s, ts, js] = scales;
    let t0 = c.tau_of(w0 / s)?;
    let l = len / ts;
    if away {
        let ([_, j0], [u1, j1]) = (c.at(t0)?, c.at(t0 + l)?);
        Some((s * u1, js * (j1 - j0), len))
    } else if upper {
        None
    } else if t0 <= l {
        let [_, j0] = c.at(t0)?;
        Some((0.0, js * j0, ts * t0))
    } else {
        let ([_, j0], [u1, j1]) = (c.at(t0)?, c.at(t0 - l)?);
        Some((s * u1, js * (j0 - j1), len))
    }
}

impl Sweeper for SmoothSweeper {
    fn sweep(&mut self, d0: f64, d1: f64, z0: f64) -> Sweep {
        let (a, n) = (self.a, self.n);
        let dir = if d1 >= d0 { 1.0 } else { -1.0 };
        let (mut d, mut z) = (d0, z0);
        let (mut integral, mut sens, mut dint) = (0.0, 1.0, 0.0);
        while (d1 - d) * dir > 0.0 {
            if !z.is_finite() {
                // a failed piece earlier (reported as non-finite): stays so
                return Sweep { z1: f64::NAN, integral: f64::NAN, dz1_dz0: f64::NAN, dintegral_dz0: f64::NAN };
            }
            let sd = if d != 0.0 { d.signum() } else { dir };
            let end = if d * d1 < 0.0 { 0.0 } else { d1 };
            let sz = if z != 0.0 { z.signum() } else { dir };
            let psi = self.psi[pattern(sd, dir, sz)];
            let w0 = z.abs();
            let (w1, int_w, used) = self.piece(psi, dir * sz > 0.0, w0, (end - d).abs());
            integral += sz * dir * int_w;
            let g = |w: f64| a - psi * w.powf(n);
            let g0 = g(w0);
            let z1 = sz * w1;
            // on a piece ∂z/∂z0 = S0·g(z)/g(z0) and ∫ g dδ = Δz (dz/dδ = g)
            if g0 != 0.0 {
                dint += sens * (z1 - z) / g0;
                sens *= g(w1) / g0;
            } else {
                sens = 0.0;
            }
            z = z1;
            d = if used < (end - d).abs() { d + dir * used } else { end };
        }
        Sweep { z1: z, integral, dz1_dz0: sens, dintegral_dz0: dint }
    }
}

/// Direct adaptive integration of one piece (fallback), same contract as
/// [`SmoothSweeper::piece`].
fn direct_piece(a: f64, n: f64, psi: f64, away: bool, w0: f64, len: f64, scale: f64) -> (f64, f64, f64) {
    let s = if away { 1.0 } else { -1.0 };
    let atol = [SWEEP_RTOL * scale, SWEEP_RTOL * scale * scale];
    let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
        dy[0] = s * (a - psi * y[0].abs().powf(n));
        dy[1] = y[0];
    };
    let (mut t, mut y) = (0.0, [w0, 0.0]);
    let mut k1 = [0.0; 2];
    f(0.0, &y, &mut k1);
    let mut h = (len / 8.0).max(1e-300);
    let mut steps = 0usize;
    while t < len {
        steps += 1;
        if steps > MAX_CURVE_STEPS {
            return (f64::NAN, f64::NAN, len); // reported as non-finite: no steady cycle
        }
        let hh = h.min(len - t);
        let st = dp5_step(&mut f, t, &y, &k1, hh, SWEEP_RTOL, &atol);
        if !(st.err <= 1.0) {
            h = dp5_new_step(hh, if st.err.is_finite() { st.err } else { 1e10 });
            if h < 1e-300 {
                break;
            }
            continue;
        }
        if !away && st.y[0] < 0.0 {
            // reached w = 0 inside the step: locate it on the dense output
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..60 {
                let mid = 0.5 * (lo + hi);
                if dp5_dense(&y, &st, hh, mid)[0] > 0.0 {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let land = dp5_dense(&y, &st, hh, hi);
            return (0.0, land[1], t + hi * hh);
        }
        h = dp5_new_step(hh, st.err);
        t = if hh >= len - t { len } else { t + hh };
        y = st.y;
        k1 = st.k[6];
        if !(y[0].abs() < Z_CAP * scale.max(w0)) {
            return (f64::NAN, f64::NAN, len); // runaway: reported as non-finite
        }
    }
    (y[0].max(0.0), y[1], len)
}
