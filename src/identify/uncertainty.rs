//! Parameter uncertainty of a least-squares fit, from the linearised model
//! at the optimum (Bates & Watts, *Nonlinear Regression Analysis*, 1988,
//! ch. 2):
//!
//! ```text
//! Cov(θ̂) ≈ s² (JᵀJ)⁻¹,   s² = S / (N − p),   J_ij = ∂F_i/∂θ_j,
//! CI₉₅ = θ̂ ± 1.96 √Cov_jj
//! ```
//!
//! J is formed by central differences of the model force along the record
//! (one-sided where a step would leave the admissible set), with step
//! 10⁻⁵ of the parameter's magnitude. The intervals assume independent
//! errors. Where the residuals are correlated (model error in real records,
//! not white sensor noise), the covariance is inflated by (1 + r₁)/(1 − r₁),
//! r₁ > 0 the lag-one autocorrelation of the residuals, the variance factor
//! of an AR(1) error.
//!
//! J (N × p, N up to 10⁶) is reduced by a thin QR factorisation with faer,
//! J = Q R, and the small R (p × p) is decomposed by SVD with nalgebra:
//! J and R have the same singular values and right singular vectors, and
//! the condition of JᵀJ is never formed.
//!
//! **Not identifiable.** A parameter is reported as not identifiable, with
//! no interval, when it lies on a direction the data cannot see (a singular
//! value of the scaled J below 10⁻¹² of the largest), or when its 95 %
//! half-width exceeds its own scale (|θ|, or for shape parameters the
//! largest |β|, |γ|, |φ|, |ψᵢ| of the fit): the record does not fix even its
//! order of magnitude, and a number with an interval 10⁶ times its size
//! would mislead. Intervals are clipped to the parameter's admissible range
//! (k, n, x_y > 0; α ∈ [0, 1]; b ≥ 0).

use crate::hysteresis::param::{Class, Param};
use crate::error::{Error, Result};
use nalgebra::DMatrix;

/// The singular values σ and right singular vectors V (columns) of a tall
/// matrix given by columns: thin QR with faer, then the SVD of R.
pub fn tall_svd(cols: &[Vec<f64>]) -> (Vec<f64>, DMatrix<f64>) {
    let p = cols.len();
    let n = cols.first().map_or(0, |c| c.len());
    let jac = faer::Mat::<f64>::from_fn(n, p, |i, j| cols[j][i]);
    let qr = jac.qr();
    let r = qr.thin_R();
    let rm = DMatrix::<f64>::from_fn(r.nrows(), p, |i, j| r[(i, j)]);
    drop(qr);
    clear_vector_state();
    let svd = rm.svd(false, true);
    let v = svd.v_t.as_ref().expect("requested").transpose();
    (svd.singular_values.iter().copied().collect(), v)
}

/// faer's SIMD kernels return with the upper halves of the vector
/// registers dirty on the threads that ran them (rayon's workers, or this
/// thread), and on Intel cores every later legacy-SSE instruction on such a
/// thread pays a state-transition penalty: after one QR, glibc's pow and
/// exp ran 20 times slower there (5·10⁶ calls: 0.08 s before, 1.6 s after),
/// so every bwbn fit after the first in a process took 7 times longer
/// (4.5 s, then 31 s, on one recovery record). VZEROUPPER on every thread
/// of the pool and on this one clears that state; it changes no value.
fn clear_vector_state() {
    #[cfg(target_arch = "x86_64")]
    if std::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX, and the asm declares every vector
        // register of the C ABI clobbered, so no live value is lost
        let clear = || unsafe { std::arch::asm!("vzeroupper", clobber_abi("C")) };
        rayon::broadcast(|_| clear());
        clear();
    }
}

/// Two-sided 95 % quantile of the standard normal distribution.
pub const Z95: f64 = 1.959963984540054;

/// One estimated parameter.
#[derive(Debug, Clone, PartialEq)]
pub struct Estimate {
    /// Name as in element files (`k`, `alpha`, `n`, `beta`, `psi_3`, …).
    pub name: String,
    /// Estimate (SI).
    pub value: f64,
    /// Standard error (SI); ∞ when not identifiable.
    pub std: f64,
    /// 95 % interval (low, high), clipped to the admissible range; None when
    /// not identifiable from the record.
    pub ci95: Option<(f64, f64)>,
    /// Whether the data determine the parameter (see the module docs).
    pub identifiable: bool,
}

/// Admissible range of a reported parameter: its physical range in the
/// registry ([`Param::info`]); a name outside it is unbounded.
fn domain(name: &str) -> (f64, f64) {
    Param::from_name(name).map_or((f64::NEG_INFINITY, f64::INFINITY), |p| (p.info().range.lo, p.info().range.hi))
}

/// The magnitude that scales parameter j's column and step, and against
/// which its identifiability is judged: α: 1; b: the larger of |b| and
/// 10⁻³ s × k; a shape parameter (β, γ, φ, ψᵢ): the larger of its own
/// value and the largest |β|, |γ|, |φ|, |ψᵢ| of the fit (a phase value near
/// 0 is measured on the loop's scale); else |θⱼ|, or 1 at 0.
fn scale_of(names: &[&str], theta: &[f64], j: usize) -> f64 {
    let class = |n: &str| Param::from_name(n).map(|p| p.info().class);
    if class(names[j]) == Some(Class::Ratio) {
        return 1.0;
    }
    let on_own_scale = !matches!(class(names[j]), Some(Class::Shape | Class::Viscous));
    if theta[j] != 0.0 && on_own_scale {
        return theta[j].abs();
    }
    let stiffness = names.iter().position(|n| class(n) == Some(Class::Stiffness)).map(|i| theta[i].abs());
    let shape = names
        .iter()
        .zip(theta)
        .filter(|(n, _)| class(n) == Some(Class::Shape))
        .fold(0.0f64, |m, (_, v)| m.max(v.abs()));
    let s = match class(names[j]) {
        Some(Class::Viscous) => stiffness.map_or(1.0, |k| 1e-3 * k),
        Some(Class::Shape) => shape,
        _ => 1.0,
    }
    .max(theta[j].abs());
    if s > 0.0 {
        s
    } else {
        1.0
    }
}

/// An error (not converged) naming every (name, value) that is NaN or
/// infinite, for the result of `what`; Ok when all are finite.
pub fn check_finite<'a>(what: &str, values: impl IntoIterator<Item = (&'a str, f64)>) -> Result<()> {
    let bad: Vec<String> =
        values.into_iter().filter(|(_, v)| !v.is_finite()).map(|(n, v)| format!("{n} = {v}")).collect();
    if bad.is_empty() {
        Ok(())
    } else {
        Err(Error::NoConvergence {
            what: what.to_string(),
            detail: format!("the result is not finite ({}); nothing was written", bad.join(", ")),
        })
    }
}

/// Lag-one autocorrelation of a residual sequence.
pub fn lag1_autocorrelation(r: &[f64]) -> f64 {
    let ss: f64 = r.iter().map(|x| x * x).sum();
    if ss == 0.0 {
        return 0.0;
    }
    r.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / ss
}

/// Estimates with 95 % intervals for parameters `theta` (named `names`),
/// given the residuals F_meas − F_model at θ and the model force as a
/// function of θ (None where inadmissible).
pub fn confidence_intervals<F>(names: &[&str], theta: &[f64], residual: &[f64], model: F) -> Result<Vec<Estimate>>
where
    F: Fn(&[f64]) -> Option<Vec<f64>> + Sync,
{
    confidence_intervals_with(names, theta, residual, model, 1e-5, &[], &[])
}

/// [`confidence_intervals`] with the difference step `rel_step` (relative to
/// each parameter's scale; a model with numerical noise wants a larger one),
/// an extra variance per parameter `extra_var` (SI², e.g. the scatter of an
/// optimiser's agreeing starts; empty for none), and known errors of the
/// model output `model_errors` (each the residual's length; none, one, or
/// several independent sources), e.g. the integrator's: each one's
/// least-squares image in the parameters, Δθ = (JᵀJ)⁻¹Jᵀ e, is the bias it
/// causes, and the sum of the Δθ² is added to the variance before the
/// interval is formed.
pub fn confidence_intervals_with<F>(
    names: &[&str],
    theta: &[f64],
    residual: &[f64],
    model: F,
    rel_step: f64,
    extra_var: &[f64],
    model_errors: &[Vec<f64>],
) -> Result<Vec<Estimate>>
where
    F: Fn(&[f64]) -> Option<Vec<f64>> + Sync,
{
    let p = theta.len();
    let n = residual.len();
    if n <= p {
        return Err(Error::Input(format!("{n} samples cannot determine {p} parameters")));
    }
    let sse: f64 = residual.iter().map(|r| r * r).sum();
    let r1 = lag1_autocorrelation(residual);
    let inflation = if r1 > 0.0 && r1 < 1.0 { (1.0 + r1) / (1.0 - r1) } else { 1.0 };
    let s2 = sse / (n - p) as f64 * inflation;
    // columns of J scaled by the parameter magnitude m_j (so J_s is about
    // the force change per relative change of θ_j)
    use rayon::prelude::*;
    let cols: Vec<(Vec<f64>, f64)> = (0..p)
        .into_par_iter()
        .map(|j| {
            let m = scale_of(names, theta, j);
            let h = rel_step * m;
            let at = |x: f64| {
                let mut t = theta.to_vec();
                t[j] = x;
                model(&t)
            };
            let col = match (at(theta[j] + h), at(theta[j] - h)) {
                (Some(a), Some(b)) => a.iter().zip(&b).map(|(a, b)| (a - b) / (2.0 * h) * m).collect(),
                (Some(a), None) => {
                    let c = model(theta).unwrap_or_default();
                    a.iter().zip(&c).map(|(a, c)| (a - c) / h * m).collect()
                }
                (None, Some(b)) => {
                    let c = model(theta).unwrap_or_default();
                    c.iter().zip(&b).map(|(c, b)| (c - b) / h * m).collect()
                }
                (None, None) => vec![0.0; n],
            };
            (col, m)
        })
        .collect();
    // SVD of the scaled J itself (not JᵀJ, which would square its condition)
    let scaled: Vec<Vec<f64>> = cols.iter().map(|(c, _)| c.clone()).collect();
    let (sv, v) = tall_svd(&scaled);
    let smax = sv.iter().cloned().fold(0.0, f64::max);
    // the squared bias of the known output errors e, in the scaled
    // parameters: x = V Σ⁻² Vᵀ (Jᵀ e) for each
    let mut bias2 = vec![0.0; p];
    for e in model_errors.iter().filter(|e| e.len() == n) {
        let jte: Vec<f64> = scaled.iter().map(|c| c.iter().zip(e).map(|(a, b)| a * b).sum()).collect();
        for (j, b2) in bias2.iter_mut().enumerate() {
            let x = (0..sv.len())
                .filter(|&k| sv[k] > 1e-12 * smax)
                .map(|k| v[(j, k)] / (sv[k] * sv[k]) * (0..p).map(|i| v[(i, k)] * jte[i]).sum::<f64>())
                .sum::<f64>()
                * cols[j].1;
            *b2 += x * x;
        }
    }
    let mut out = Vec::with_capacity(p);
    for j in 0..p {
        let mut var = 0.0;
        let mut blind = false;
        for k in 0..sv.len() {
            let sk = sv[k];
            if !(sk > 1e-12 * smax) {
                if v[(j, k)].abs() > 1e-3 {
                    blind = true;
                }
                continue;
            }
            var += v[(j, k)] * v[(j, k)] / (sk * sk);
        }
        let m = cols[j].1;
        let extra = extra_var.get(j).copied().unwrap_or(0.0) + bias2[j];
        let std = if blind || smax == 0.0 { f64::INFINITY } else { (s2 * var * m * m + extra).sqrt() };
        let (lo, hi) = domain(names[j]);
        // the data must fix at least the parameter's order of magnitude
        let identifiable = std.is_finite() && Z95 * std <= m;
        let ci95 = identifiable.then(|| ((theta[j] - Z95 * std).max(lo), (theta[j] + Z95 * std).min(hi)));
        out.push(Estimate { name: names[j].to_string(), value: theta[j], std, ci95, identifiable });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{rngs::StdRng, SeedableRng};
    use rand_distr::{Distribution, Normal};

    #[cfg(target_arch = "x86_64")]
    #[test]
    fn the_qr_leaves_no_dirty_upper_vector_state() {
        // XINUSE (XGETBV with ECX = 1) bit 2: the upper halves of ymm0–15
        // in use; bit 6: those of zmm0–15. A faer QR on a pool sets both on
        // the pool's threads (measured: 0xe6 on each worker, 0xa2 before),
        // and every legacy-SSE instruction there then pays a transition
        // penalty. tall_svd must leave both clear on every thread of the
        // pool it ran on. A private pool, so no other test touches it.
        let leaf = std::arch::x86_64::__cpuid_count(0xD, 1);
        if leaf.eax & 4 == 0 || !std::is_x86_feature_detected!("avx") {
            eprintln!("XGETBV(1) or AVX not available: nothing to check");
            return;
        }
        fn xinuse() -> u64 {
            let (lo, hi): (u32, u32);
            // SAFETY: XGETBV with ECX = 1 is supported (CPUID.(0DH, 1):EAX[2])
            unsafe { std::arch::asm!("xgetbv", in("ecx") 1u32, out("eax") lo, out("edx") hi) };
            ((hi as u64) << 32) | lo as u64
        }
        let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
        let cols: Vec<Vec<f64>> = (0..13).map(|j| (0..6000).map(|i| ((i * (j + 1)) as f64 * 1e-3).sin()).collect()).collect();
        pool.install(|| tall_svd(&cols));
        for (t, x) in pool.broadcast(|_| xinuse()).into_iter().enumerate() {
            assert_eq!(x & 0b100_0100, 0, "thread {t}: XINUSE {x:#x}");
        }
    }

    #[test]
    fn straight_line_fit_matches_the_textbook_standard_errors() {
        // y = a + b x with σ-noise: se(b) = s / √Σ(x − x̄)², se(a) = s √(1/N + x̄²/Σ(x − x̄)²)
        let n = 200;
        let x: Vec<f64> = (0..n).map(|i| i as f64 / 10.0).collect();
        let mut rng = StdRng::seed_from_u64(3);
        let noise = Normal::new(0.0, 0.5).unwrap();
        let y: Vec<f64> = x.iter().map(|x| 1.0 + 2.0 * x + noise.sample(&mut rng)).collect();
        // ordinary least squares
        let xm = x.iter().sum::<f64>() / n as f64;
        let ym = y.iter().sum::<f64>() / n as f64;
        let sxx: f64 = x.iter().map(|x| (x - xm) * (x - xm)).sum();
        let b = x.iter().zip(&y).map(|(x, y)| (x - xm) * (y - ym)).sum::<f64>() / sxx;
        let a = ym - b * xm;
        let res: Vec<f64> = x.iter().zip(&y).map(|(x, y)| y - a - b * x).collect();
        let model = |t: &[f64]| Some(x.iter().map(|x| t[0] + t[1] * x).collect::<Vec<f64>>());
        let est = confidence_intervals(&["a", "slope"], &[a, b], &res, model).unwrap();
        let r1 = lag1_autocorrelation(&res);
        let infl = if r1 > 0.0 { (1.0 + r1) / (1.0 - r1) } else { 1.0 };
        let s = (res.iter().map(|r| r * r).sum::<f64>() / (n - 2) as f64 * infl).sqrt();
        let se_b = s / sxx.sqrt();
        let se_a = s * (1.0 / n as f64 + xm * xm / sxx).sqrt();
        // central differences of a linear model are exact: agreement to 1e-6
        assert!((est[1].std - se_b).abs() < 1e-6 * se_b, "{} vs {se_b}", est[1].std);
        assert!((est[0].std - se_a).abs() < 1e-6 * se_a, "{} vs {se_a}", est[0].std);
        let (lo, hi) = est[1].ci95.unwrap();
        assert!((hi - lo - 2.0 * Z95 * se_b).abs() < 1e-6 * se_b);
    }

    #[test]
    fn invisible_parameter_has_no_interval() {
        // the model ignores t[1]: it cannot be identified
        let res: Vec<f64> = (0..50).map(|i| if i % 2 == 0 { 0.1 } else { -0.1 }).collect();
        let est = confidence_intervals(&["a", "ghost"], &[1.0, 2.0], &res, |t: &[f64]| Some(vec![t[0]; 50])).unwrap();
        assert!(est[0].ci95.is_some());
        assert!(est[1].ci95.is_none() && est[1].std.is_infinite() && !est[1].identifiable);
    }

    #[test]
    fn barely_seen_parameter_is_not_identifiable() {
        // y = a + 1e-9·g: g moves the model by far less than the noise, so
        // its interval would be ~10⁸ times its value; flagged, no interval
        let res: Vec<f64> = (0..80).map(|i| ((i * 7919) % 17) as f64 / 17.0 - 0.5).collect();
        let x: Vec<f64> = (0..80).map(|i| i as f64 / 80.0).collect();
        let model = |t: &[f64]| Some(x.iter().map(|x| t[0] + 1e-9 * t[1] * x).collect::<Vec<f64>>());
        let est = confidence_intervals(&["a", "g"], &[1.0, 2.0], &res, model).unwrap();
        assert!(est[0].identifiable && est[0].ci95.is_some());
        assert!(!est[1].identifiable && est[1].ci95.is_none() && est[1].std.is_finite());
    }

    #[test]
    fn a_known_model_error_widens_by_its_least_squares_image() {
        // y = a + s x; an output error e = 0.3 x biases s by exactly 0.3
        // (its least-squares image), so the variance of s grows by 0.09
        let x: Vec<f64> = (0..100).map(|i| i as f64 / 100.0).collect();
        let res: Vec<f64> = (0..100).map(|i| 1e-3 * (((i * 7919) % 13) as f64 - 6.0)).collect();
        let model = |t: &[f64]| Some(x.iter().map(|x| t[0] + t[1] * x).collect::<Vec<f64>>());
        let plain = confidence_intervals(&["a", "slope"], &[1.0, 2.0], &res, model).unwrap();
        let e: Vec<f64> = x.iter().map(|x| 0.3 * x).collect();
        let wide = confidence_intervals_with(&["a", "slope"], &[1.0, 2.0], &res, model, 1e-5, &[], std::slice::from_ref(&e)).unwrap();
        // central differences of a linear model are exact: 1e-9 relative
        let want = (plain[1].std.powi(2) + 0.09).sqrt();
        assert!((wide[1].std - want).abs() < 1e-9 * want, "{} vs {want}", wide[1].std);
        // a's image is 0 (e has no constant part in the least squares with x)
        // only up to the fit of a line to e = 0.3 x: exactly zero here
        assert!((wide[0].std - plain[0].std).abs() < 1e-9 * plain[0].std);
    }

    #[test]
    fn tall_svd_matches_the_direct_svd() {
        let cols: Vec<Vec<f64>> = (0..3).map(|j| (0..500).map(|i| ((i * (j + 3)) as f64 * 0.37).sin() + j as f64 * 0.1).collect()).collect();
        let (sv, v) = tall_svd(&cols);
        let direct = DMatrix::<f64>::from_fn(500, 3, |i, j| cols[j][i]).svd(false, true);
        let mut a: Vec<f64> = sv.clone();
        let mut b: Vec<f64> = direct.singular_values.iter().copied().collect();
        a.sort_by(f64::total_cmp);
        b.sort_by(f64::total_cmp);
        for (x, y) in a.iter().zip(&b) {
            // both are backward stable: agreement to ~1e-13 relative
            assert!((x - y).abs() < 1e-11 * y, "{x} vs {y}");
        }
        // V is orthogonal
        let vtv = v.transpose() * &v;
        assert!((vtv - DMatrix::identity(3, 3)).norm() < 1e-12);
    }

    #[test]
    fn alpha_interval_is_clipped_to_the_unit_interval() {
        let res: Vec<f64> = (0..30).map(|i| 0.01 * (((i * 7919) % 13) as f64 - 6.0)).collect();
        let est = confidence_intervals(&[Param::Alpha.name()], &[0.999], &res, |t: &[f64]| Some(vec![t[0]; 30])).unwrap();
        assert_eq!(est[0].ci95.unwrap().1, 1.0);
    }
}
