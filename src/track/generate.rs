//! Random track profiles with the ORE B176 spectrum: a spatial shaping
//! filter (the reference generator) and the paper's time-domain
//! Kanai–Tajimi form (an independent second generator).
//!
//! The spectrum S(Ω) = A b² / ((Ω² + a²)(Ω² + b²)) factorises as
//! A b² / |(iΩ + a)(iΩ + b)|², so U(s) is unit white noise through
//!
//! ```text
//! U'' + (a + b) U' + a b U = g ξ(s),   g² = π A b²
//! ```
//!
//! (one-sided S_U = g² / (π |(iΩ + a)(iΩ + b)|²) for E[ξ(s) ξ(s')] =
//! δ(s − s')). Its stationary state is Gaussian with independent components,
//! var U = g² / (2 a b (a + b)) = σ², var U' = g² / (2 (a + b)).
//!
//! Both generators use the exact discretisation of a linear SDE
//! ẋ = F x + G w: x(k+1) = Φ x(k) + L ζ(k), Φ = e^{F h}, L Lᵀ = Q =
//! ∫₀ʰ e^{Fτ} G Gᵀ e^{Fᵀτ} dτ, ζ standard normal, with Φ and Q from one
//! matrix exponential (Van Loan, IEEE Trans. Autom. Control 23 (1978)
//! 395–404). Left and right rails use independent random streams derived
//! from the seed; a seed always gives the same profile (for a given version
//! of the `rand` crate, whose `StdRng` algorithm may change between
//! versions).
//!
//! docs/model.md §4.

use super::{OreB176, Profile, SpeedProfile};
use crate::error::{Error, Result};
use nalgebra::{Matrix2, Matrix4};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::StandardNormal;

/// Most nodes a generator builds (5 vectors of f64: 2 GB).
pub const MAX_NODES: usize = 50_000_000;

/// XOR mask deriving the right rail's seed from the left one's.
const RIGHT_RAIL_MASK: u64 = 0x9E37_79B9_7F4A_7C15;

/// Exact one-step transition of ẍ + c ẋ + k x = √q w(t) over a step h:
/// Φ and the Cholesky factor of the process-noise covariance.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Step {
    pub phi: Matrix2<f64>,
    pub q: Matrix2<f64>,
    /// Lower Cholesky factor of q: [l11, l21, l22].
    pub l: [f64; 3],
}

impl Step {
    /// Van Loan: exp([[−F, G Gᵀ], [0, Fᵀ]] h) = [[·, E₁₂], [0, E₂₂]],
    /// Φ = E₂₂ᵀ, Q = Φ E₁₂. G Gᵀ = diag(0, 1) in the exponential, scaled by
    /// q afterwards (keeps the small Q entries away from rounding).
    ///
    /// For long steps (‖F‖ h > 1) the exponential of the block matrix has
    /// entries e^{±λh} and Q loses digits to cancellation, so the step is
    /// split into 2ʲ sub-steps with ‖F‖ h/2ʲ ≤ 1 and recombined exactly:
    /// Φ(2h) = Φ(h)², Q(2h) = Φ(h) Q(h) Φ(h)ᵀ + Q(h).
    pub fn new(k: f64, c: f64, q: f64, h: f64) -> Step {
        let f = Matrix2::new(0.0, 1.0, -k, -c);
        let norm = f.abs().row_sum().max() * h;
        let halvings = if norm > 1.0 { norm.log2().ceil() as i32 } else { 0 };
        let hs = h / 2f64.powi(halvings);
        let (mut phi, mut qm) = van_loan(&f, hs);
        for _ in 0..halvings {
            qm = phi * qm * phi.transpose() + qm;
            phi *= phi;
        }
        let qm = qm * q;
        let qm = (qm + qm.transpose()) * 0.5;
        let l11 = qm[(0, 0)].max(0.0).sqrt();
        let l21 = if l11 > 0.0 { qm[(1, 0)] / l11 } else { 0.0 };
        let l22 = (qm[(1, 1)] - l21 * l21).max(0.0).sqrt();
        Step { phi, q: qm, l: [l11, l21, l22] }
    }

    /// Advance the state (x, ẋ) with two standard normal deviates.
    #[inline]
    fn apply(&self, x: [f64; 2], z0: f64, z1: f64) -> [f64; 2] {
        let p = &self.phi;
        [
            p[(0, 0)] * x[0] + p[(0, 1)] * x[1] + self.l[0] * z0,
            p[(1, 0)] * x[0] + p[(1, 1)] * x[1] + self.l[1] * z0 + self.l[2] * z1,
        ]
    }
}

/// Van Loan's (Φ, Q) for ẋ = F x + G w with G Gᵀ = diag(0, 1), step h.
fn van_loan(f: &Matrix2<f64>, h: f64) -> (Matrix2<f64>, Matrix2<f64>) {
    let mut m = Matrix4::zeros();
    m.fixed_view_mut::<2, 2>(0, 0).copy_from(&(-f * h));
    m[(1, 3)] = h;
    m.fixed_view_mut::<2, 2>(2, 2).copy_from(&(f.transpose() * h));
    let e = m.exp();
    let phi: Matrix2<f64> = e.fixed_view::<2, 2>(2, 2).transpose();
    let e12: Matrix2<f64> = e.fixed_view::<2, 2>(0, 2).into_owned();
    (phi, phi * e12)
}

/// The two random streams of a seed: (left rail, right rail).
fn rail_rngs(seed: u64) -> [StdRng; 2] {
    [StdRng::seed_from_u64(seed), StdRng::seed_from_u64(seed ^ RIGHT_RAIL_MASK)]
}

#[inline]
fn normal(rng: &mut StdRng) -> f64 {
    rng.sample(StandardNormal)
}

/// Smallest number of steps n for which the grid `start + k h`, k = 0 … n,
/// reaches `end` (as computed in floating point); `name`/`unit` for errors.
fn steps_to_cover(start: f64, end: f64, h: f64, name: &str, unit: &str) -> Result<usize> {
    let raw = (end - start) / h;
    if !raw.is_finite() || raw + 1.0 > MAX_NODES as f64 {
        return Err(Error::param(
            name,
            h,
            format!(
                "gives {raw:.3e} nodes over {:.4e} {unit}; at most {MAX_NODES} nodes ({:.4e} {unit} at this step): shorten the ride or enlarge the step",
                end - start,
                MAX_NODES as f64 * h
            ),
        ));
    }
    let mut n = (raw - 1e-9).ceil().max(0.0) as usize;
    while start + n as f64 * h < end && n < MAX_NODES {
        n += 1;
    }
    if n + 1 < super::profile::MIN_NODES {
        return Err(Error::param(
            name,
            h,
            format!(
                "gives {} nodes over [{start}, {end}] {unit}; at least {} are needed",
                n + 1,
                super::profile::MIN_NODES
            ),
        ));
    }
    Ok(n)
}

/// Track profile from the spatial shaping filter (the reference generator).
///
/// ```text
/// U'' + (a + b) U' + a b U = g ξ(s),   g² = π A b²,  E[ξ(s) ξ(s')] = δ(s − s')
/// ```
///
/// stepped exactly (Φ = e^{F Δs}, process noise Q by Van Loan's method,
/// sampled through its Cholesky factor) on the uniform grid
/// sₖ = s_start + k Δs, k = 0 … n, with the smallest n for which the grid
/// reaches `s_end`. Each rail starts from the stationary distribution
/// (U ~ N(0, σ²), U' ~ N(0, g²/(2(a+b))), independent), so the profile is
/// stationary from its first node; the one-sided PSD of U is exactly the
/// ORE B176 spectrum and the node slopes are the filter's own U'.
///
/// `s_start`, `s_end` in m (s_end > s_start), `ds` in m (> 0). Left and
/// right rails are independent (streams `seed` and `seed ^ 0x9E3779B97F4A7C15`).
///
/// References: ORE B176 for the spectrum (see [`OreB176`]); the filter is the
/// Kanai–Tajimi filter of Sága et al., CMES 146(3), 2026, Eqs. (21)–(25),
/// written in space (docs/model.md §4).
pub fn spatial_filter(ore: &OreB176, s_start: f64, s_end: f64, ds: f64, seed: u64) -> Result<Profile> {
    ore.validate()?;
    if !s_start.is_finite() {
        return Err(Error::param("s_start", s_start, "must be finite (m)"));
    }
    if !(s_end.is_finite() && s_end > s_start) {
        return Err(Error::param("s_end", s_end, format!("must be finite and > s_start = {s_start} m")));
    }
    if !(ds.is_finite() && ds > 0.0) {
        return Err(Error::param("ds", ds, "must be finite and > 0 (m)"));
    }
    let n = steps_to_cover(s_start, s_end, ds, "ds", "m")?;
    let g2 = ore.filter_gain().powi(2);
    let step = Step::new(ore.a * ore.b, ore.a + ore.b, g2, ds);
    let sd = [ore.variance().sqrt(), ore.slope_variance().sqrt()];
    let s: Vec<f64> = (0..=n).map(|k| s_start + k as f64 * ds).collect();
    let mut rails = Vec::with_capacity(2);
    for mut rng in rail_rngs(seed) {
        let mut u = Vec::with_capacity(n + 1);
        let mut m = Vec::with_capacity(n + 1);
        let mut x = [sd[0] * normal(&mut rng), sd[1] * normal(&mut rng)];
        u.push(x[0]);
        m.push(x[1]);
        for _ in 0..n {
            let z0 = normal(&mut rng);
            let z1 = normal(&mut rng);
            x = step.apply(x, z0, z1);
            u.push(x[0]);
            m.push(x[1]);
        }
        rails.push((u, m));
    }
    let (ru, rm) = rails.pop().expect("two rails");
    let (lu, lm) = rails.pop().expect("two rails");
    Profile::new(s, lu, lm, ru, rm)
}

/// Coefficients (k, c, q) of ü + c u̇ + k u = √q η(t) at speed `v` (m/s)
/// and acceleration `vdot` (m/s²): k = a b v², c = (a + b) v − v̇/v,
/// q = g² v³.
pub(crate) fn kanai_tajimi_coefficients(ore: &OreB176, v: f64, vdot: f64) -> (f64, f64, f64) {
    let g2 = ore.filter_gain().powi(2);
    (ore.a * ore.b * v * v, (ore.a + ore.b) * v - vdot / v, g2 * v * v * v)
}

/// Track profile from the time-domain Kanai–Tajimi filter along a ride
/// (an independent check of [`spatial_filter`]).
///
/// With u(t) = U(s(t)) and s(t) = s_start + ∫₀ᵗ v dτ the spatial filter
/// becomes
///
/// ```text
/// ü + ((a + b) v − v̇/v) u̇ + a b v² u = g v^{3/2} η(t),   E[η(t) η(t')] = δ(t − t')
/// ```
///
/// (ξ(s(t)) = η(t)/√v). This is the paper's Eq. (25) (Sága et al., CMES
/// 146(3), 2026, Eqs. (21)–(25), parameters of Eq. (24)) written
/// consistently: the paper drops the −v̇/v term and carries 2π factors that
/// move the filter's corners by 2π (docs/model.md §4). The paper starts from
/// u = u̇ = 0; here each rail starts stationary, u ~ N(0, σ²),
/// u̇ ~ N(0, v(0)² g²/(2(a+b))).
///
/// Integration: on the time grid tₖ = k Δt, k = 0 … n (the smallest n with
/// tₙ ≥ `t_end`), each step is the exact discretisation of the equation
/// with its coefficients frozen at the step's midpoint (Φ and Q by Van
/// Loan's method); exact when the speed is constant, second-order in Δt
/// during ramps. The nodes are sₖ = s_start + `speed.distance`(tₖ) (not
/// uniform when the speed varies), with height u(tₖ) and slope u̇(tₖ)/v(tₖ).
///
/// `s_start` in m, `t_end` in s (> 0), `dt` in s (> 0). Seeds as in
/// [`spatial_filter`] (the two generators give different realisations for
/// the same seed).
///
/// The profile covers [s_start, s_start + s(t_end)] only: a vehicle whose
/// rear wheelset runs L behind the front one needs its front wheel to start
/// at s_start + L (or the ride to start L / v₀ seconds into the profile).
pub fn kanai_tajimi_time(
    ore: &OreB176,
    speed: &SpeedProfile,
    s_start: f64,
    t_end: f64,
    dt: f64,
    seed: u64,
) -> Result<Profile> {
    ore.validate()?;
    speed.validate()?;
    if !s_start.is_finite() {
        return Err(Error::param("s_start", s_start, "must be finite (m)"));
    }
    if !(t_end.is_finite() && t_end > 0.0) {
        return Err(Error::param("t_end", t_end, "must be finite and > 0 (s)"));
    }
    if !(dt.is_finite() && dt > 0.0) {
        return Err(Error::param("dt", dt, "must be finite and > 0 (s)"));
    }
    let n = steps_to_cover(0.0, t_end, dt, "dt", "s")?;
    let t = |k: usize| k as f64 * dt;
    let s: Vec<f64> = (0..=n).map(|k| s_start + speed.distance(t(k))).collect();
    let v_nodes: Vec<f64> = (0..=n).map(|k| speed.v(t(k))).collect();
    let sd = [ore.variance().sqrt(), ore.slope_variance().sqrt() * v_nodes[0]];
    let mut rngs = rail_rngs(seed);
    let mut x = [[0.0; 2]; 2];
    let mut u = [Vec::with_capacity(n + 1), Vec::with_capacity(n + 1)];
    let mut m = [Vec::with_capacity(n + 1), Vec::with_capacity(n + 1)];
    for r in 0..2 {
        x[r] = [sd[0] * normal(&mut rngs[r]), sd[1] * normal(&mut rngs[r])];
        u[r].push(x[r][0]);
        m[r].push(x[r][1] / v_nodes[0]);
    }
    // the step depends only on (v, v̇) at the midpoint: reuse it while they
    // repeat (every step of a constant-speed piece)
    let mut cached: Option<((f64, f64), Step)> = None;
    for k in 0..n {
        let tm = (k as f64 + 0.5) * dt;
        let key = (speed.v(tm), speed.accel(tm));
        let step = match cached {
            Some((c, st)) if c == key => st,
            _ => {
                let (kk, c, q) = kanai_tajimi_coefficients(ore, key.0, key.1);
                let st = Step::new(kk, c, q, dt);
                cached = Some((key, st));
                st
            }
        };
        for r in 0..2 {
            let z0 = normal(&mut rngs[r]);
            let z1 = normal(&mut rngs[r]);
            x[r] = step.apply(x[r], z0, z1);
            u[r].push(x[r][0]);
            m[r].push(x[r][1] / v_nodes[k + 1]);
        }
    }
    let [lu, ru] = u;
    let [lm, rm] = m;
    Profile::new(s, lu, lm, ru, rm)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p_stationary(ore: &OreB176, v: f64) -> Matrix2<f64> {
        Matrix2::new(ore.variance(), 0.0, 0.0, ore.slope_variance() * v * v)
    }

    #[test]
    fn van_loan_matches_closed_form_and_lyapunov() {
        // e^{F h} for real eigenvalues −a, −b:
        // [(b e^{−ah} − a e^{−bh}) I + (e^{−ah} − e^{−bh}) F] / (b − a);
        // Q = P∞ − Φ P∞ Φᵀ for a time-invariant system.
        let ore = OreB176::good();
        let (a, b) = (ore.a, ore.b);
        let g2 = ore.filter_gain().powi(2);
        for h in [0.05, 2.0, 30.0] {
            let st = Step::new(a * b, a + b, g2, h);
            let f = Matrix2::new(0.0, 1.0, -a * b, -(a + b));
            let (ea, eb) = ((-a * h).exp(), (-b * h).exp());
            let phi = (Matrix2::identity() * (b * ea - a * eb) + f * (ea - eb)) / (b - a);
            assert!((st.phi - phi).abs().max() < 1e-13, "h = {h}: {} vs {}", st.phi, phi);
            let p = p_stationary(&ore, 1.0);
            let q = p - phi * p * phi.transpose();
            // the Lyapunov form cancels P∞ against Φ P∞ Φᵀ: ~1e-13 of |Q| at h = 0.05
            assert!((st.q - q).abs().max() <= 1e-11 * q.abs().max(), "h = {h}: {} vs {}", st.q, q);
            // the Cholesky factor reproduces Q
            let [l11, l21, l22] = st.l;
            let ll = Matrix2::new(l11 * l11, l11 * l21, l11 * l21, l21 * l21 + l22 * l22);
            assert!((ll - st.q).abs().max() <= 1e-12 * st.q.abs().max());
        }
        // small-step asymptotics: Q ≈ q [[h³/3, h²/2], [h²/2, h]]
        let h = 1e-4;
        let st = Step::new(a * b, a + b, 1.0, h);
        assert!((st.q[(0, 0)] / (h * h * h / 3.0) - 1.0).abs() < 1e-3);
        assert!((st.q[(0, 1)] / (h * h / 2.0) - 1.0).abs() < 1e-3);
        assert!((st.q[(1, 1)] / h - 1.0).abs() < 1e-3);
    }

    #[test]
    fn time_step_keeps_the_stationary_covariance_through_a_hard_ramp() {
        // Covariance propagation P ← Φ P Φᵀ + Q through the time-domain
        // steps. Exactly, u(t) = U(s(t)) with U stationary, so
        // cov(u, u̇) = diag(σ², v(t)² σ'²) at every t. A ramp from 1 to 20 m/s
        // in 4 s makes v̇/v (up to ≈ 7 s⁻¹) comparable to (a+b) v, so the
        // v̇/v term matters: with it the covariance stays within 1e-4
        // (frozen-midpoint error O(Δt²); 2e-6 seen); without it (the paper's
        // Eq. 25 form) the slope variance is off by ≈ 50 %.
        let ore = OreB176::good();
        let speed = SpeedProfile { v0_mps: 1.0, v_max_mps: 20.0, t1_s: 1.0, t2_s: 5.0, t3_s: 50.0, t4_s: 50.0 };
        let dt = 1e-3;
        let run = |with_vdot: bool| {
            let mut p = p_stationary(&ore, speed.v(0.0));
            let mut worst: f64 = 0.0;
            for k in 0..6000 {
                let tm = (k as f64 + 0.5) * dt;
                let vdot = if with_vdot { speed.accel(tm) } else { 0.0 };
                let (kk, c, q) = kanai_tajimi_coefficients(&ore, speed.v(tm), vdot);
                let st = Step::new(kk, c, q, dt);
                p = st.phi * p * st.phi.transpose() + st.q;
                let exact = p_stationary(&ore, speed.v((k + 1) as f64 * dt));
                worst = worst
                    .max((p[(0, 0)] / exact[(0, 0)] - 1.0).abs())
                    .max((p[(1, 1)] / exact[(1, 1)] - 1.0).abs())
                    .max(p[(0, 1)].abs() / (exact[(0, 0)] * exact[(1, 1)]).sqrt());
            }
            worst
        };
        let good = run(true);
        let bad = run(false);
        assert!(good < 1e-4, "consistent form drifts by {good}");
        assert!(bad > 0.1, "dropping v̇/v should be visible: {bad}");
    }

    #[test]
    fn grids_cover_the_requested_range() {
        let ore = OreB176::good();
        let p = spatial_filter(&ore, 10.0, 20.0, 0.3, 1).unwrap();
        assert!(p.covers(10.0, 20.0) && p.is_uniform());
        assert_eq!(p.len(), 35); // ⌈10/0.3⌉ = 34 steps
        let p = spatial_filter(&ore, 0.0, 1.0, 0.1, 1).unwrap();
        assert_eq!(p.len(), 11);
        assert!(p.end() >= 1.0);
        let speed = SpeedProfile::default();
        let p = kanai_tajimi_time(&ore, &speed, 5.0, 1000.0, 0.5, 2).unwrap();
        assert_eq!(p.len(), 2001);
        assert!((p.end() - 5.0 - speed.distance(1000.0)).abs() < 1e-9);
        assert!(!p.is_uniform());
    }

    #[test]
    fn bad_arguments_name_the_parameter() {
        let ore = OreB176::good();
        let e = spatial_filter(&ore, 0.0, 10.0, 0.0, 1).unwrap_err().to_string();
        assert!(e.contains("`ds` = 0"), "{e}");
        let e = spatial_filter(&ore, 0.0, -1.0, 0.1, 1).unwrap_err().to_string();
        assert!(e.contains("`s_end` = -1"), "{e}");
        let e = spatial_filter(&ore, 0.0, 1.0, 0.5, 1).unwrap_err().to_string();
        assert!(e.contains("`ds`") && e.contains("at least 4"), "{e}");
        let e = spatial_filter(&ore, 0.0, 1e9, 1e-3, 1).unwrap_err().to_string();
        assert!(e.contains("at most"), "{e}");
        let e = spatial_filter(&OreB176 { b: 0.0, ..ore }, 0.0, 10.0, 0.1, 1).unwrap_err().to_string();
        assert!(e.contains("`b` = 0"), "{e}");
        let speed = SpeedProfile::default();
        let e = kanai_tajimi_time(&ore, &speed, 0.0, 10.0, -0.1, 1).unwrap_err().to_string();
        assert!(e.contains("`dt` = -0.1"), "{e}");
        let e = kanai_tajimi_time(&ore, &speed, 0.0, f64::NAN, 0.1, 1).unwrap_err().to_string();
        assert!(e.contains("`t_end` = NaN"), "{e}");
        let e =
            kanai_tajimi_time(&ore, &SpeedProfile { v0_mps: -1.0, ..speed }, 0.0, 10.0, 0.1, 1).unwrap_err().to_string();
        assert!(e.contains("`v0_mps` = -1"), "{e}");
    }

    #[test]
    fn seeds_are_reproducible_and_rails_differ() {
        let ore = OreB176::poor();
        let a = spatial_filter(&ore, 0.0, 100.0, 0.1, 7).unwrap();
        let b = spatial_filter(&ore, 0.0, 100.0, 0.1, 7).unwrap();
        let c = spatial_filter(&ore, 0.0, 100.0, 0.1, 8).unwrap();
        assert_eq!(a, b);
        assert_ne!(a.left(), c.left());
        assert_ne!(a.left(), a.right());
    }
}
