//! Recovery study: how often does [`identify`] with its default settings
//! give back a law drawn at random, and are its 95 % intervals honest?
//!
//! For one law, truth i = 0, 1, … is made and fitted as follows, every
//! random number from one generator ([`study_rng`]: `StdRng` seeded with
//! the study's seed mixed with the law), so a study is reproducible bit for
//! bit for a given version of `rand`:
//!
//! 1. **Excitation.** Even i: growing cycles [`CYCLES`] (0.5 → 10 mm at
//!    1 Hz). Odd i: band-limited random motion (flat to 5 Hz, RMS 4 mm) whose
//!    seed is drawn from the generator. Both 60 s at 100 Hz (6001 samples).
//!    The seed of the force noise is drawn next.
//! 2. **Scale.** X = the largest |δ| of that deflection history (m), found
//!    by sampling the excitation before any truth exists. The truth's shape
//!    is drawn in the coordinates of [`ShapeSpace::new`]`(law, X)`, the very
//!    box [`identify`] searches on this record.
//! 3. **Truth** ([`draw_truth`]), every coordinate independent:
//!
//!    | parameter | distribution |
//!    |---|---|
//!    | k (N/m) | log-uniform on [5·10⁴, 2·10⁶] |
//!    | α (–) | uniform on [0.1, 0.6] |
//!    | x_y (m), bilinear | X · uniform on [0.05, 0.6] |
//!    | n (–), smooth laws | log-uniform on [0.5, 2.5] |
//!    | loading q (bw q; ww q₁, q₃; gbw q₁, q₃, q₄, q₆) | uniform on [−0.7, −0.2] ∪ [0.2, 0.6] |
//!    | unloading r (bw r; ww r; gbw r₂, r₅) | uniform on [0.05, 0.8] |
//!    | bwbn: n, q, r | as bw, but q saturating only, uniform on [0.2, 0.6] (pinching needs β + γ > 0) |
//!    | bwbn: δ_ν~, δ_η~ (ν, η grow by this per 4 X² of ε~, one cycle at X) | uniform on [0.02, 0.2] |
//!    | bwbn: ζ_s | uniform on [0.3, 0.8] |
//!    | bwbn: p~ (the pinch sets in after 1/p~ cycles at X) | log-uniform on [2, 50] |
//!    | bwbn: c = q z_u / min(z_u, X) (pinch position, fraction of the z the record reaches) | uniform on [0, 0.3] |
//!    | bwbn: ψ_p / X, λ | log-uniform on [0.1, 0.5] each (the search's box starts at 0.1 for both: a narrower pinch is below the path's RK4 step) |
//!
//!    bwbn truths are made on growing cycles only (every index), the test
//!    from which degradation is read; the rates δ = δ~ / ((1 − α) k 4 X²).
//!    [`identify`] searches the rates per unit of the record's own energy
//!    scale X Σ|Δδ|, 31.6 times 4 X² on these records: there the drawn δ~
//!    span [0.6, 6.3] of its [−2, 20] and p~ spans [63, 1580] of its
//!    [0.1, 10⁵] (log; until session 13 the box stopped at 10³, and a
//!    quarter of the truths lay beyond it).
//!
//!    so each loading phase is hardening (q < 0, loading ψ ≤ 0) with
//!    probability 5/9 and saturating otherwise; |q| ≥ 0.2 keeps away from
//!    the near-linear limit q → 0, where the loop is too thin to pin α;
//!    q ≤ 0.6 keeps the saturation value z_u ≥ 0.05 X, about one sample
//!    step of these records (a sharper, Coulomb-like loop has no sampled
//!    elastic branch, and k and α are then not fixed to 5 % by the data:
//!    with q up to 0.9, 12 of 100 bw truths failed that way), and α ≥ 0.1
//!    because below it the record fixes α only to 3–10 % of itself (8 of
//!    the remaining failures of a study with α from 0.05); and
//!    every coordinate stays inside the search box (n ∈ [0.1, 10],
//!    q ∈ [−1, 1], r ∈ [0, 1], x_y ∈ [10⁻³ X, X]) away from its edges. The
//!    shape parameters follow from [`ShapeSpace::shape_params`] and the
//!    element from [`element_from_natural`] (A = 1, no viscous part: b = 0).
//!    A draw the element's validation refuses is drawn again and counted as
//!    *refused* ([`draw_admissible`]). Every bilinear, bw and ww draw is
//!    admissible by construction. A gbw draw is not always: z may also
//!    unload in the two sign states outside the six phases,
//!    (δ, δ̇, z) = (−, −, +) with ψ = −ψ₁ − ψ₃ − ψ₅ and (+, +, −) with
//!    ψ = −ψ₂ − ψ₄ − ψ₆, which validation bounds by the smallest loading ψ
//!    of the same sign of z. The coordinates floor ψ₂ and ψ₅ accordingly
//!    ([`ShapeSpace`]), but hardening loading values can leave no room at
//!    all: 258 draws were refused for 100 accepted gbw truths (seed 1),
//!    hardening ones most often, so the accepted gbw truths harden in
//!    fewer of their loading phases than 5/9.
//! 4. **Record.** [`synthesize_full`] with 2 % force noise (σ = 0.02 ·
//!    RMS of the clean force). A hardening truth can run away on a random
//!    record: if synthesis fails, or the clean force or z is not finite, or
//!    max |z| exceeds [`MAX_Z_OVER_X`] · X (a hysteretic force beyond
//!    100 (1 − α) k X, a hundred times what the stiffness gives at X), the
//!    truth is drawn again from the same generator (the excitation stays)
//!    and counted as a *redraw*. The distribution is thus conditioned on an
//!    admissible element with a finite, bounded z on its record.
//! 5. **Fit.** [`identify`]`(record, law, &IdentifyOptions::default())`,
//!    timed by wall clock. Trials run one after another (each fit is
//!    parallel inside), so the time is that of one fit on the machine.
//!
//! ## Measures ([`Summary`])
//!
//! * **Noise floor** (N): the RMS of the noise actually added,
//!   √(Σ (F_noisy,i − F_clean,i)² / N).
//! * **Recovered**: the fit's RMSE ≤ [`RMSE_FACTOR`] (1.02) × floor, and k
//!   and α each within [`PARAM_TOLERANCE`] (5 %) of the truth, relative.
//!   A fit that returns an error is not recovered.
//! * **Well posed**: the record holds k and α to 5 %: their
//!   [`information_bound`] (the linearised standard deviation at the truth,
//!   the Cramér–Rao bound to first order) is at most 5 % / 3
//!   ([`WELL_POSED_SIGMAS`]). On an ill-posed truth even an efficient
//!   estimator misses 5 % often (at a bound of 5 %, a third of the time),
//!   and the honest answer is the wide interval the fit reports. The
//!   recovery target applies to the well-posed truths; the rate over all
//!   truths is reported beside it, and the failure table gives each truth's
//!   bound.
//! * **Coverage**, per reported parameter (k, α, the shape, and b, whose
//!   truth is 0 on its bound): among the fits that report the parameter
//!   identifiable, the share whose 95 % interval `ci95` contains the truth
//!   (ends included). Parameters reported not identifiable
//!   (`identifiable == false`, no interval) are counted apart.
//! * **Time per fit** (s): mean and maximum of the wall time of `identify`.
//! * **Trusted**: the share of fits whose best cost was found by at least
//!   two starts (`starts_agreeing ≥ 2`).
//!
//! Targets ([`RECOVERY_TARGET`], [`COVERAGE_TARGET`]): recovery ≥ 99 % of
//! the well-posed truths, coverage within 90–98 %.
//!
//! Nothing here reads or writes files or prints; `benches/recovery.rs` runs
//! the study and prints [`markdown_table`].

use super::shape::{element_from_natural, natural_names, natural_of, rates_per_unit_stiffness, ShapeSpace, LAMBDA_MIN, PINCH_WIDTH_MIN};
use super::synth::{synthesize_full, Excitation, SynthOptions, Synthetic};
use super::force::ForceProblem;
use super::uncertainty::{confidence_intervals, Estimate};
use super::{identify, IdentifyOptions};
use crate::error::{Error, Result};
use crate::hysteresis::{Element, ModelKind, Param};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::fmt::Write as _;
use std::ops::RangeInclusive;
use std::time::Instant;

/// Stiffness k (N/m), drawn log-uniform.
pub const K_RANGE: RangeInclusive<f64> = 5e4..=2e6;
/// Stiffness ratio α (–), drawn uniform.
pub const ALPHA_RANGE: RangeInclusive<f64> = 0.1..=0.6;
/// Bilinear yield displacement as a fraction of X (–), drawn uniform.
pub const XY_FRACTION: RangeInclusive<f64> = 0.05..=0.6;
/// Exponent n of the smooth laws (–), drawn log-uniform.
pub const N_RANGE: RangeInclusive<f64> = 0.5..=2.5;
/// Hardening part of a loading coordinate q (–).
pub const Q_HARDENING: RangeInclusive<f64> = -0.7..=-0.2;
/// Saturating part of a loading coordinate q (–).
pub const Q_SATURATING: RangeInclusive<f64> = 0.2..=0.6;
/// bwbn: δ_ν~ and δ_η~ (ν and η grow by this much per cycle at X), uniform.
pub const BWBN_DEGRADATION: RangeInclusive<f64> = 0.02..=0.2;
/// bwbn: pinching severity ζ_s (–), uniform.
pub const BWBN_ZETA_S: RangeInclusive<f64> = 0.3..=0.8;
/// bwbn: p~ (the pinch sets in after 1/p~ cycles at X), log-uniform.
pub const BWBN_ONSET: RangeInclusive<f64> = 2.0..=50.0;
/// bwbn: where the pinch sits, c = q z_u / min(z_u, X) (the search's coordinate), uniform.
pub const BWBN_PINCH_AT: RangeInclusive<f64> = 0.0..=0.3;
/// bwbn: pinch width ψ_p / X, log-uniform, from the narrowest the search
/// resolves ([`PINCH_WIDTH_MIN`]).
pub const BWBN_WIDTH: RangeInclusive<f64> = PINCH_WIDTH_MIN..=0.5;
/// bwbn: λ (–), log-uniform, from the smallest searched ([`LAMBDA_MIN`]).
pub const BWBN_LAMBDA: RangeInclusive<f64> = LAMBDA_MIN..=0.5;
/// Unloading coordinate r (–), drawn uniform.
pub const R_RANGE: RangeInclusive<f64> = 0.05..=0.8;

/// Force noise as a fraction of the clean force's RMS (–).
pub const NOISE: f64 = 0.02;
/// Record duration (s).
pub const DURATION_S: f64 = 60.0;
/// Sampling rate (Hz).
pub const RATE_HZ: f64 = 100.0;
/// The excitation of even-numbered truths: 0.5 → 10 mm at 1 Hz.
pub const CYCLES: Excitation = Excitation::Cycles { a0_m: 0.5e-3, a1_m: 10e-3, freq_hz: 1.0 };
/// Highest frequency of the random excitation of odd-numbered truths (Hz).
pub const RANDOM_F_MAX_HZ: f64 = 5.0;
/// RMS of the random excitation (m).
pub const RANDOM_RMS_M: f64 = 4e-3;

/// A truth is redrawn when max |z| over the record exceeds this multiple
/// of X (–). A saturating truth of the distribution stays below about
/// 3 X; a hardening one beyond 100 X would be a spring whose hysteretic
/// force dwarfs its elastic one by two orders of magnitude.
pub const MAX_Z_OVER_X: f64 = 100.0;
/// Redraws allowed for one truth before the study gives up.
pub const MAX_REDRAWS: usize = 1000;

/// Recovery: RMSE at most this multiple of the noise floor (–).
pub const RMSE_FACTOR: f64 = 1.02;
/// Recovery: k and α within this relative error of the truth (–).
pub const PARAM_TOLERANCE: f64 = 0.05;
/// Well posed: the information bound of k and α (relative standard
/// deviation, [`information_bound`]) times this is within
/// [`PARAM_TOLERANCE`] (–). At 3 bounds, even an efficient estimator
/// misses 5 % with probability 0.3 % per parameter.
pub const WELL_POSED_SIGMAS: f64 = 3.0;
/// Trusted: at least this many starts agree on the best cost.
pub const TRUSTED_AGREEING: usize = 2;
/// Target share of recovered truths (–).
pub const RECOVERY_TARGET: f64 = 0.99;
/// Target band of the coverage of the 95 % intervals (–).
pub const COVERAGE_TARGET: RangeInclusive<f64> = 0.90..=0.98;

/// The sampling and noise of every record, with noise seed `seed`.
pub fn synth_options(seed: u64) -> SynthOptions {
    SynthOptions { duration_s: DURATION_S, rate_hz: RATE_HZ, noise: NOISE, seed }
}

/// The largest |δ| (m) of excitation `x` sampled as `o` samples it (the X
/// that [`identify`] will take from the record).
pub fn record_scale(x: &Excitation, o: &SynthOptions) -> Result<f64> {
    o.validate()?;
    x.validate(o)?;
    let t: Vec<f64> = (0..o.samples()).map(|i| i as f64 / o.rate_hz).collect();
    let (delta, _) = x.sample(&t, o.duration_s);
    Ok(delta.iter().fold(0.0, |m, d| m.max(d.abs())))
}

/// One draw of the truth distribution before it is made an element.
#[derive(Debug, Clone, PartialEq)]
pub struct Draw {
    /// Stiffness k (N/m).
    pub k: f64,
    /// Stiffness ratio α (–).
    pub alpha: f64,
    /// The searched shape coordinates of [`ShapeSpace`] at scale X, in its
    /// order (bilinear: x_y in m; bw: n, q, r; ww: n, q₁, q₃, r; gbw: n, q₁,
    /// q₃, q₄, q₆, r₂, r₅).
    pub coords: Vec<f64>,
}

impl Draw {
    /// The element (A = 1, b = 0) of this draw at scale `x` (m).
    pub fn element(&self, model: ModelKind, x: f64) -> Result<Element> {
        let mut theta = vec![self.k, self.alpha];
        let mut shape = ShapeSpace::new(model, x).shape_params(&self.coords);
        rates_per_unit_stiffness(model, &mut shape, (1.0 - self.alpha) * self.k);
        theta.extend(shape);
        element_from_natural(model, false, &theta)
    }
}

fn uniform(rng: &mut StdRng, r: &RangeInclusive<f64>) -> f64 {
    r.start() + (r.end() - r.start()) * rng.random::<f64>()
}

fn log_uniform(rng: &mut StdRng, r: &RangeInclusive<f64>) -> f64 {
    let (lo, hi) = (r.start().ln(), r.end().ln());
    (lo + (hi - lo) * rng.random::<f64>()).exp()
}

/// q uniform on the union of [`Q_HARDENING`] and [`Q_SATURATING`].
fn loading_coordinate(rng: &mut StdRng) -> f64 {
    let (h, s) = (&Q_HARDENING, &Q_SATURATING);
    let (lh, ls) = (h.end() - h.start(), s.end() - s.start());
    let u = (lh + ls) * rng.random::<f64>();
    if u < lh {
        h.start() + u
    } else {
        s.start() + (u - lh)
    }
}

/// Draw k, α and the shape coordinates of `model` at scale `x` (m) from the
/// distribution of the module docs. Errors for the linear law, which has
/// nothing to recover beyond least squares.
pub fn draw(model: ModelKind, x: f64, rng: &mut StdRng) -> Result<Draw> {
    let k = log_uniform(rng, &K_RANGE);
    let alpha = uniform(rng, &ALPHA_RANGE);
    let coords = match model {
        ModelKind::Linear => return Err(Error::Spec("the recovery study covers the nonlinear laws only".into())),
        ModelKind::Bilinear => vec![x * uniform(rng, &XY_FRACTION)],
        ModelKind::Bw => vec![log_uniform(rng, &N_RANGE), loading_coordinate(rng), uniform(rng, &R_RANGE)],
        ModelKind::Ww => {
            vec![log_uniform(rng, &N_RANGE), loading_coordinate(rng), loading_coordinate(rng), uniform(rng, &R_RANGE)]
        }
        ModelKind::Gbw => {
            let n = log_uniform(rng, &N_RANGE);
            let mut c = vec![n];
            c.extend((0..4).map(|_| loading_coordinate(rng)));
            c.extend((0..2).map(|_| uniform(rng, &R_RANGE)));
            c
        }
        ModelKind::Bwbn => {
            // saturating only (pinching needs β + γ > 0); the rates per
            // 4 X² of energy (one cycle at X) of ShapeSpace::new
            let mut c = vec![log_uniform(rng, &N_RANGE), uniform(rng, &Q_SATURATING), uniform(rng, &R_RANGE)];
            c.extend([uniform(rng, &BWBN_DEGRADATION), uniform(rng, &BWBN_DEGRADATION)]);
            c.extend([uniform(rng, &BWBN_ZETA_S), log_uniform(rng, &BWBN_ONSET), uniform(rng, &BWBN_PINCH_AT)]);
            c.extend([log_uniform(rng, &BWBN_WIDTH), log_uniform(rng, &BWBN_LAMBDA)]);
            c
        }
    };
    Ok(Draw { k, alpha, coords })
}

/// Draws until one is an admissible element ([`Draw::element`]): the
/// accepted draw, its element and how many draws were refused before it.
/// Errors after [`MAX_REDRAWS`] refusals in a row, or for the linear law.
pub fn draw_admissible(model: ModelKind, x: f64, rng: &mut StdRng) -> Result<(Draw, Element, usize)> {
    for refused in 0..=MAX_REDRAWS {
        let d = draw(model, x, rng)?;
        if let Ok(e) = d.element(model, x) {
            return Ok((d, e, refused));
        }
    }
    Err(Error::NoConvergence {
        what: format!("drawing a {model} truth"),
        detail: format!("{} draws in a row were inadmissible", MAX_REDRAWS + 1),
    })
}

/// A truth of `model` for a record of largest |δ| `x` (m), drawn from the
/// distribution of the module docs: the first admissible [`draw`].
pub fn draw_truth(model: ModelKind, x: f64, rng: &mut StdRng) -> Result<Element> {
    draw_admissible(model, x, rng).map(|(_, e, _)| e)
}

/// The noise floor of a synthetic record (N): the RMS of the noise added.
pub fn noise_floor(s: &Synthetic) -> f64 {
    let n = s.clean_force.len().max(1) as f64;
    (s.record.force.iter().zip(&s.clean_force).map(|(f, c)| (f - c) * (f - c)).sum::<f64>() / n).sqrt()
}

/// Whether a synthetic record is usable as a truth's record at scale `x`
/// (m): finite clean force and z, max |z| ≤ [`MAX_Z_OVER_X`] · x.
fn usable(s: &Synthetic, x: f64) -> bool {
    s.clean_force.iter().all(|f| f.is_finite()) && s.z.iter().all(|z| z.is_finite() && z.abs() <= MAX_Z_OVER_X * x)
}

/// The information bound of a truth's parameters on its record, in
/// [`natural_names`] order (k, α, the shape, b if the record has time):
/// their relative standard deviations (–) from the linearised covariance at the truth,
/// s² (JᵀJ)⁻¹, J = ∂F/∂θ on the record's deflection and s² the variance of
/// the noise actually added. It is the formula that gives a fit its
/// intervals, evaluated at the truth instead of the estimate: to first
/// order, no unbiased estimate from this record does better (Cramér–Rao).
/// A truth whose bound exceeds [`PARAM_TOLERANCE`] / [`WELL_POSED_SIGMAS`]
/// cannot be recovered to 5 % reliably by any method: its record does not
/// hold the information.
pub fn information_bound(truth: &Element, syn: &Synthetic) -> Result<Vec<f64>> {
    let viscous = syn.record.time.is_some();
    let prob = ForceProblem::new(truth.kind(), &syn.record, viscous);
    let theta = natural_of(truth, viscous);
    let names = natural_names(truth.kind(), viscous);
    let noise: Vec<f64> = syn.record.force.iter().zip(&syn.clean_force).map(|(f, c)| f - c).collect();
    let est = confidence_intervals(&names, &theta, &noise, |t| prob.force_for(t))?;
    Ok(est.iter().zip(&theta).map(|(e, t)| e.std / t.abs()).collect())
}

/// The smallest saturation value z_u (m) over a truth's saturating loading
/// phases: z_u = ψ^(−1/n) for loading ψ > 0 (bw: β + γ; ww: γ + β ± 2φ; gbw:
/// ψ₁, ψ₃, ψ₄, ψ₆), or x_y for the bilinear law; None for the linear law or
/// when every loading phase hardens. A diagnostic of the failure table: a
/// loop that saturates within a few samples' travel hides k.
pub fn smallest_saturation(e: &Element) -> Option<f64> {
    let theta = natural_of(e, false);
    let (n, loads): (f64, Vec<f64>) = match e.kind() {
        ModelKind::Linear => return None,
        ModelKind::Bilinear => return Some(theta[2]),
        ModelKind::Bw => (theta[2], vec![theta[3] + theta[4]]),
        ModelKind::Ww => {
            let (b, g, p) = (theta[3], theta[4], theta[5]);
            (theta[2], vec![g + b + 2.0 * p, g + b - 2.0 * p])
        }
        ModelKind::Gbw => (theta[2], vec![theta[3], theta[5], theta[6], theta[8]]),
        ModelKind::Bwbn => (theta[2], vec![theta[3] + theta[4]]),
    };
    loads.into_iter().filter(|&p| p > 0.0).map(|p| p.powf(-1.0 / n)).reduce(f64::min)
}

/// One reported parameter against its truth.
#[derive(Debug, Clone, PartialEq)]
pub struct ParamOutcome {
    /// The true value (SI).
    pub truth: f64,
    /// What the fit reported.
    pub estimate: Estimate,
}

impl ParamOutcome {
    /// Whether the truth lies in the 95 % interval (ends included); None
    /// when the parameter was reported not identifiable.
    pub fn covered(&self) -> Option<bool> {
        self.estimate.ci95.filter(|_| self.estimate.identifiable).map(|(lo, hi)| lo <= self.truth && self.truth <= hi)
    }

    /// (estimate − truth) / standard error (–); 0 for an infinite error.
    pub fn z_score(&self) -> f64 {
        let s = self.estimate.std;
        if s.is_finite() && s > 0.0 {
            (self.estimate.value - self.truth) / s
        } else if s.is_infinite() {
            0.0
        } else {
            f64::INFINITY
        }
    }

    /// |estimate / truth − 1| (–); ∞ for a zero truth.
    pub fn relative_error(&self) -> f64 {
        ((self.estimate.value - self.truth) / self.truth).abs()
    }
}

/// The fit of one trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Fit {
    /// RMSE of the fit (N).
    pub rmse_newton: f64,
    /// Wall time of [`identify`] (s).
    pub seconds: f64,
    /// Starts polished.
    pub starts: usize,
    /// Starts agreeing with the best.
    pub starts_agreeing: usize,
    /// Whether the search met its tolerance.
    pub converged: bool,
    /// Every reported parameter (k, α, the shape, b) against its truth.
    pub params: Vec<ParamOutcome>,
}

impl Fit {
    /// The outcome of parameter `name`.
    pub fn param(&self, name: &str) -> Option<&ParamOutcome> {
        self.params.iter().find(|p| p.estimate.name == name)
    }
}

/// One truth, its record and its fit.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// The law.
    pub model: ModelKind,
    /// Position in the study (even: cycles, odd: random).
    pub index: usize,
    /// The truth and how it was drawn.
    pub drawn: Drawn,
    /// The noise floor (N).
    pub floor_n: f64,
    /// [`information_bound`] on this record (–), k and α first.
    pub bound: Vec<f64>,
    /// The fit, or the error [`identify`] returned.
    pub fit: std::result::Result<Fit, String>,
}

impl Trial {
    /// RMSE / floor (–); NaN if the fit failed.
    pub fn rmse_ratio(&self) -> f64 {
        self.fit.as_ref().map_or(f64::NAN, |f| f.rmse_newton / self.floor_n)
    }

    /// Whether the RMSE is within [`RMSE_FACTOR`] of the floor.
    pub fn reaches_floor(&self) -> bool {
        self.rmse_ratio() <= RMSE_FACTOR
    }

    /// Whether k and α are both within [`PARAM_TOLERANCE`] of the truth.
    pub fn k_alpha_within(&self) -> bool {
        self.fit.as_ref().is_ok_and(|f| {
            [Param::K, Param::Alpha].iter().all(|n| f.param(n.name()).is_some_and(|p| p.relative_error() <= PARAM_TOLERANCE))
        })
    }

    /// Recovered: at the floor and k, α within tolerance (module docs).
    pub fn recovered(&self) -> bool {
        self.reaches_floor() && self.k_alpha_within()
    }

    /// Well posed: the record holds k and α to [`PARAM_TOLERANCE`] at
    /// [`WELL_POSED_SIGMAS`] information bounds.
    pub fn well_posed(&self) -> bool {
        self.bound.iter().take(2).all(|b| WELL_POSED_SIGMAS * b <= PARAM_TOLERANCE)
    }

    /// Trusted: at least [`TRUSTED_AGREEING`] starts agreed on the best.
    pub fn trusted(&self) -> bool {
        self.fit.as_ref().is_ok_and(|f| f.starts_agreeing >= TRUSTED_AGREEING)
    }
}

/// A truth as drawn, before its fit (module docs, steps 1–4).
#[derive(Debug, Clone, PartialEq)]
pub struct Drawn {
    /// The record's excitation.
    pub excitation: Excitation,
    /// Seed of the force noise.
    pub noise_seed: u64,
    /// Largest |δ| of the record, the scale of the shape coordinates (m).
    pub scale_m: f64,
    /// The accepted draw.
    pub draw: Draw,
    /// The truth.
    pub truth: Element,
    /// Inadmissible draws refused before this one (module docs, step 3).
    pub refused: usize,
    /// Admissible draws whose record was unusable (module docs, step 4).
    pub redraws: usize,
}

/// Draw truth `index` with its record (the record, its clean force and z),
/// redrawing as the module docs say. `index` picks the excitation: even
/// cycles, odd random. The generator's use does not depend on any fit, so
/// [`skip_to`] replays a study's draws without fitting.
pub fn draw_trial(model: ModelKind, index: usize, rng: &mut StdRng) -> Result<(Drawn, Synthetic)> {
    // bwbn: growing cycles only, the test its degradation is read from
    let excitation = if index % 2 == 0 || model == ModelKind::Bwbn {
        CYCLES
    } else {
        Excitation::Random { f_max_hz: RANDOM_F_MAX_HZ, rms_m: RANDOM_RMS_M, seed: rng.random() }
    };
    let noise_seed: u64 = rng.random();
    let o = synth_options(noise_seed);
    let x = record_scale(&excitation, &o)?;
    let (mut refused, mut redraws) = (0, 0);
    let (draw, truth, syn) = loop {
        let (d, e, r) = draw_admissible(model, x, rng)?;
        refused += r;
        if let Ok(s) = synthesize_full(&e, &excitation, &o) {
            if usable(&s, x) {
                break (d, e, s);
            }
        }
        redraws += 1;
        if redraws > MAX_REDRAWS {
            return Err(Error::NoConvergence {
                what: format!("recovery truth {index} of {model}"),
                detail: format!("{MAX_REDRAWS} admissible draws gave no usable record"),
            });
        }
    };
    Ok((Drawn { excitation, noise_seed, scale_m: x, draw, truth, refused, redraws }, syn))
}

/// The generator of a law's study advanced past its first `index` truths
/// (drawn, not fitted): the next [`run_trial`] with it is truth `index`.
pub fn skip_to(model: ModelKind, seed: u64, index: usize) -> Result<StdRng> {
    let mut rng = study_rng(model, seed);
    for i in 0..index {
        draw_trial(model, i, &mut rng)?;
    }
    Ok(rng)
}

/// Draw truth `index` with its record ([`draw_trial`]) and fit it.
pub fn run_trial(model: ModelKind, index: usize, rng: &mut StdRng) -> Result<Trial> {
    let (drawn, syn) = draw_trial(model, index, rng)?;
    let truth = &drawn.truth;
    let floor_n = noise_floor(&syn);
    let bound = information_bound(truth, &syn)?;
    let t0 = Instant::now();
    let fitted = identify(&syn.record, model, &IdentifyOptions::default());
    let seconds = t0.elapsed().as_secs_f64();
    let viscous = syn.record.time.is_some();
    let fit = fitted.map_err(|e| e.to_string()).map(|id| {
        let params = natural_names(model, viscous)
            .iter()
            .zip(natural_of(truth, viscous))
            .filter_map(|(name, t)| id.param(name).map(|est| ParamOutcome { truth: t, estimate: est.clone() }))
            .collect();
        Fit {
            rmse_newton: id.metrics.rmse_newton,
            seconds,
            starts: id.starts,
            starts_agreeing: id.starts_agreeing,
            converged: id.converged,
            params,
        }
    });
    Ok(Trial { model, index, drawn, floor_n, bound, fit })
}

/// The generator of a law's study: `seed` mixed with the law, so that the
/// laws draw independent truths from one seed.
pub fn study_rng(model: ModelKind, seed: u64) -> StdRng {
    let law = ModelKind::EVERY.iter().position(|&m| m == model).unwrap_or(0) as u64 + 1;
    StdRng::seed_from_u64(seed ^ law.wrapping_mul(0x9E37_79B9_7F4A_7C15))
}

/// Coverage of one parameter over a study.
#[derive(Debug, Clone, PartialEq)]
pub struct Coverage {
    /// Parameter name as in element files.
    pub name: String,
    /// Fits reporting it identifiable.
    pub identifiable: usize,
    /// Of those, intervals containing the truth.
    pub inside: usize,
    /// Fits reporting it not identifiable (no interval).
    pub not_identifiable: usize,
}

impl Coverage {
    /// inside / identifiable (–); NaN when none was identifiable.
    pub fn rate(&self) -> f64 {
        self.inside as f64 / self.identifiable as f64
    }
}

/// The measures of one law's study (module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Truths fitted.
    pub truths: usize,
    /// Inadmissible draws refused in all (module docs, step 3).
    pub refused: usize,
    /// Draws redrawn for an unusable record in all (module docs, step 4).
    pub redraws: usize,
    /// Fits that returned an error.
    pub failed_fits: usize,
    /// Truths recovered.
    pub recovered: usize,
    /// Truths well posed ([`Trial::well_posed`]).
    pub well_posed: usize,
    /// Well-posed truths recovered.
    pub recovered_well_posed: usize,
    /// Fits at the noise floor (whatever k and α did).
    pub at_floor: usize,
    /// Fits trusted (`starts_agreeing ≥ 2`).
    pub trusted: usize,
    /// Per parameter, in the law's reported order.
    pub coverage: Vec<Coverage>,
    /// Mean wall time per fit (s).
    pub mean_seconds: f64,
    /// Longest wall time of a fit (s).
    pub max_seconds: f64,
}

impl Summary {
    /// Summarise the trials of one law.
    pub fn of(model: ModelKind, trials: &[Trial]) -> Summary {
        let mut coverage: Vec<Coverage> = natural_names(model, true)
            .iter()
            .map(|n| Coverage { name: n.to_string(), identifiable: 0, inside: 0, not_identifiable: 0 })
            .collect();
        let fits: Vec<&Fit> = trials.iter().filter_map(|t| t.fit.as_ref().ok()).collect();
        for f in &fits {
            for p in &f.params {
                let Some(c) = coverage.iter_mut().find(|c| c.name == p.estimate.name) else { continue };
                match p.covered() {
                    Some(inside) => {
                        c.identifiable += 1;
                        c.inside += inside as usize;
                    }
                    None => c.not_identifiable += 1,
                }
            }
        }
        let secs: Vec<f64> = fits.iter().map(|f| f.seconds).collect();
        Summary {
            truths: trials.len(),
            refused: trials.iter().map(|t| t.drawn.refused).sum(),
            redraws: trials.iter().map(|t| t.drawn.redraws).sum(),
            failed_fits: trials.len() - fits.len(),
            recovered: trials.iter().filter(|t| t.recovered()).count(),
            well_posed: trials.iter().filter(|t| t.well_posed()).count(),
            recovered_well_posed: trials.iter().filter(|t| t.well_posed() && t.recovered()).count(),
            at_floor: trials.iter().filter(|t| t.reaches_floor()).count(),
            trusted: trials.iter().filter(|t| t.trusted()).count(),
            coverage,
            mean_seconds: secs.iter().sum::<f64>() / secs.len().max(1) as f64,
            max_seconds: secs.iter().cloned().fold(0.0, f64::max),
        }
    }

    /// Recovered among the well-posed truths (–): the rate the target
    /// applies to, since no method recovers what the record does not hold.
    pub fn recovery_rate(&self) -> f64 {
        self.recovered_well_posed as f64 / self.well_posed.max(1) as f64
    }

    /// Recovered among all truths (–).
    pub fn raw_recovery_rate(&self) -> f64 {
        self.recovered as f64 / self.truths.max(1) as f64
    }

    /// trusted / truths (–).
    pub fn trusted_rate(&self) -> f64 {
        self.trusted as f64 / self.truths.max(1) as f64
    }

    /// Coverage pooled over all parameters (–).
    pub fn pooled_coverage(&self) -> f64 {
        let (i, n) = self.coverage.iter().fold((0, 0), |(i, n), c| (i + c.inside, n + c.identifiable));
        i as f64 / n as f64
    }

    /// Parameter reports "not identifiable" in all.
    pub fn not_identifiable(&self) -> usize {
        self.coverage.iter().map(|c| c.not_identifiable).sum()
    }

    /// Whether the recovery rate and the coverage of every parameter whose
    /// truth lies inside its domain meet the targets ([`RECOVERY_TARGET`],
    /// [`COVERAGE_TARGET`]). The viscous b is drawn 0, on its bound: its
    /// interval is cut at 0 and holds the truth whenever the estimate is
    /// within 1.96 standard errors above it, which for an estimate held at
    /// the bound is more often than 95 %. Its coverage is reported, not
    /// judged.
    pub fn meets_targets(&self) -> bool {
        self.recovery_rate() >= RECOVERY_TARGET
            && self
                .coverage
                .iter()
                .filter(|c| c.name != Param::B.name())
                .all(|c| c.identifiable == 0 || COVERAGE_TARGET.contains(&c.rate()))
    }
}

/// A law's study: every trial and their summary.
#[derive(Debug, Clone, PartialEq)]
pub struct LawReport {
    /// The law.
    pub model: ModelKind,
    /// The study's seed.
    pub seed: u64,
    /// The trials in order.
    pub trials: Vec<Trial>,
    /// Their measures.
    pub summary: Summary,
}

impl LawReport {
    /// The report of `trials` of `model`.
    pub fn new(model: ModelKind, seed: u64, trials: Vec<Trial>) -> LawReport {
        let summary = Summary::of(model, &trials);
        LawReport { model, seed, trials, summary }
    }
}

/// [`run_study_with`] without a progress callback.
pub fn run_study(model: ModelKind, truths: usize, seed: u64) -> Result<LawReport> {
    run_study_with(model, truths, seed, |_| {})
}

/// `truths` trials of `model`, one after another from [`study_rng`]`(model,
/// seed)`; `progress` sees each trial when it is done. Errors only when no
/// usable truth can be drawn ([`MAX_REDRAWS`]); a fit's error is recorded in
/// its trial.
pub fn run_study_with(
    model: ModelKind,
    truths: usize,
    seed: u64,
    mut progress: impl FnMut(&Trial),
) -> Result<LawReport> {
    let mut rng = study_rng(model, seed);
    let mut trials = Vec::with_capacity(truths);
    for i in 0..truths {
        let t = run_trial(model, i, &mut rng)?;
        progress(&t);
        trials.push(t);
    }
    Ok(LawReport::new(model, seed, trials))
}

fn pct(x: f64) -> String {
    if x.is_finite() {
        format!("{:.1} %", 100.0 * x)
    } else {
        "–".into()
    }
}

/// The studies as Markdown: a table of the measures per law, then one of
/// the coverage per parameter.
pub fn markdown_table(reports: &[LawReport]) -> String {
    let mut s = String::new();
    s.push_str(
        "| law | truths | refused | redraws | well posed | recovered (well posed) | recovered (all) | at floor | coverage (pooled) | not identifiable | trusted | mean s/fit | max s/fit | targets |\n\
         |---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n",
    );
    for r in reports {
        let m = &r.summary;
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {}/{} ({}) | {}/{} ({}) | {} | {} | {} | {} ({}) | {:.2} | {:.2} | {} |",
            r.model,
            m.truths,
            m.refused,
            m.redraws,
            m.well_posed,
            m.recovered_well_posed,
            m.well_posed,
            pct(m.recovery_rate()),
            m.recovered,
            m.truths,
            pct(m.raw_recovery_rate()),
            m.at_floor,
            pct(m.pooled_coverage()),
            m.not_identifiable(),
            m.trusted,
            pct(m.trusted_rate()),
            m.mean_seconds,
            m.max_seconds,
            if m.meets_targets() { "met" } else { "missed" },
        );
    }
    s.push_str(
        "\n| law | parameter | inside / identifiable | coverage | not identifiable |\n|---|---|---:|---:|---:|\n",
    );
    for r in reports {
        for c in &r.summary.coverage {
            let _ = writeln!(
                s,
                "| {} | {} | {}/{} | {} | {} |",
                r.model,
                c.name,
                c.inside,
                c.identifiable,
                pct(c.rate()),
                c.not_identifiable
            );
        }
    }
    s
}

/// The trials that were not recovered or not trusted, as a Markdown table
/// with their truths (natural parameters), coordinates and estimates; empty
/// when there are none.
pub fn failures_markdown(reports: &[LawReport]) -> String {
    let mut s = String::new();
    for r in reports {
        for t in r.trials.iter().filter(|t| !t.recovered() || !t.trusted()) {
            if s.is_empty() {
                s.push_str(
                    "| law | # | excitation | X (mm) | min z_u/X | bound k, α (%) | RMSE/floor | agreeing/starts | truth | coordinates | estimate (± standard error) |\n\
                     |---|---:|---|---:|---:|---:|---:|---:|---|---|---|\n",
                );
            }
            let names = natural_names(r.model, false);
            let truth: Vec<String> =
                names.iter().zip(natural_of(&t.drawn.truth, false)).map(|(n, v)| format!("{n} {v:.4e}")).collect();
            let coords: Vec<String> = t.drawn.draw.coords.iter().map(|c| format!("{c:.4}")).collect();
            let (agree, est) = match &t.fit {
                Ok(f) => (
                    format!("{}/{}", f.starts_agreeing, f.starts),
                    f.params
                        .iter()
                        .map(|p| {
                            let e = &p.estimate;
                            let flag = if e.identifiable { "" } else { " (n.i.)" };
                            format!("{} {:.4e} ± {:.2e}{flag}", e.name, e.value, e.std)
                        })
                        .collect::<Vec<_>>()
                        .join(", "),
                ),
                Err(e) => ("–".into(), format!("error: {e}")),
            };
            let _ = writeln!(
                s,
                "| {} | {} | {} | {:.3} | {} | {:.2}, {:.2} | {:.4} | {} | {} | [{}] | {} |",
                r.model,
                t.index,
                t.drawn.excitation.name(),
                1e3 * t.drawn.scale_m,
                smallest_saturation(&t.drawn.truth).map_or("–".into(), |z| format!("{:.4}", z / t.drawn.scale_m)),
                100.0 * t.bound.first().copied().unwrap_or(f64::NAN),
                100.0 * t.bound.get(1).copied().unwrap_or(f64::NAN),
                t.rmse_ratio(),
                agree,
                truth.join(", "),
                coords.join(", "),
                est
            );
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn drawn_truths_are_admissible_and_inside_the_search_box() {
        let x = 9.5e-3;
        let mut rng = StdRng::seed_from_u64(7);
        for model in ModelKind::NONLINEAR {
            let space = ShapeSpace::new(model, x);
            let (mut hardening, mut loading, mut refused) = (0, 0, 0);
            for _ in 0..400 {
                let (d, e, r) = draw_admissible(model, x, &mut rng).unwrap();
                refused += r;
                assert!(K_RANGE.contains(&d.k) && ALPHA_RANGE.contains(&d.alpha), "{d:?}");
                e.validate().unwrap();
                // strictly inside the box: at least 1 % of each side's
                // width from its edges (n ≥ 0.5 in [0.1, 10] is ≥ 35 % in log)
                for (b, &c) in space.bounds.iter().zip(&d.coords) {
                    let u = b.to_unit(c);
                    assert!((0.01..=0.99).contains(&u), "{model} {}: {c} → u = {u}", b.name);
                }
                // the identification space maps the truth back to the same
                // coordinates (no clamping), to round-off
                let back = space.coords_of(&e).unwrap();
                for (a, b) in back.iter().zip(&d.coords) {
                    assert!((a - b).abs() < 1e-9 * b.abs().max(1e-3), "{model}: {back:?} vs {:?}", d.coords);
                }
                let q = match model {
                    ModelKind::Bw => &d.coords[1..2],
                    ModelKind::Ww => &d.coords[1..3],
                    ModelKind::Gbw => &d.coords[1..5],
                    _ => &[][..],
                };
                for &q in q {
                    assert!(q.abs() >= 0.2 && (-0.7..=0.6).contains(&q), "{q}");
                    loading += 1;
                    hardening += (q < 0.0) as usize;
                }
            }
            if matches!(model, ModelKind::Bw | ModelKind::Ww) {
                // every draw of these laws is admissible by construction,
                // and a loading phase is hardening with probability 5/9:
                // over ≥ 400 draws the share is within ±0.08 (more than 3
                // standard deviations, √(p(1−p)/400) = 0.025)
                assert_eq!(refused, 0, "{model}");
                let share = hardening as f64 / loading as f64;
                assert!((share - 5.0 / 9.0).abs() < 0.08, "{model}: {share}");
            } else if model == ModelKind::Gbw {
                // the off-phase unloading rules refuse many gbw draws (module
                // docs), hardening ones most: the accepted truths are fewer
                // hardening, but some remain
                let share = hardening as f64 / loading as f64;
                assert!(refused > 0 && share > 0.1, "gbw: {refused} refused, hardening share {share}");
            } else {
                assert_eq!(refused, 0, "{model}");
            }
        }
    }

    #[test]
    fn the_distribution_is_reproducible_for_a_seed() {
        for model in ModelKind::NONLINEAR {
            let draws = |seed| {
                let mut rng = study_rng(model, seed);
                (0..20).map(|_| draw_truth(model, 0.01, &mut rng).unwrap()).collect::<Vec<_>>()
            };
            assert_eq!(draws(3), draws(3));
            assert_ne!(draws(3), draws(4));
        }
        // the laws draw from different streams of the same seed
        let k = |m| draw(m, 0.01, &mut study_rng(m, 1)).unwrap().k;
        assert_ne!(k(ModelKind::Bw), k(ModelKind::Ww));
        assert!(draw(ModelKind::Linear, 0.01, &mut study_rng(ModelKind::Linear, 1)).is_err());
    }

    #[test]
    fn skipping_replays_the_study_draws() {
        // the draws of truths 0..3 consume the generator as the study does:
        // truth 3 after skip_to equals truth 3 drawn in sequence
        let model = ModelKind::Ww;
        let mut rng = study_rng(model, 2);
        let seq: Vec<Drawn> = (0..4).map(|i| draw_trial(model, i, &mut rng).unwrap().0).collect();
        let mut skipped = skip_to(model, 2, 3).unwrap();
        let (d, _) = draw_trial(model, 3, &mut skipped).unwrap();
        assert_eq!(d, seq[3]);
        assert_ne!(seq[2].truth, seq[3].truth);
    }

    #[test]
    fn the_cycles_scale_is_the_last_extreme() {
        // a(t) = 0.5 + 9.5 t/60 mm; the last extreme is the trough at
        // t = 59.75 s (sin = −1), sampled exactly at 100 Hz
        let x = record_scale(&CYCLES, &synth_options(1)).unwrap();
        assert!((x - (0.5e-3 + 9.5e-3 * 59.75 / 60.0)).abs() < 1e-12, "{x}");
    }

    fn trial(rmse: f64, k: f64, covered_k: bool, agreeing: usize, bound_k: f64) -> Trial {
        let est = |p: Param, value: f64, ci: Option<(f64, f64)>| Estimate {
            name: p.name().into(),
            value,
            std: ci.map_or(f64::INFINITY, |(lo, hi)| (hi - lo) / 3.92),
            ci95: ci,
            identifiable: ci.is_some(),
        };
        let kci = if covered_k { (0.9e5, 1.1e5) } else { (1.01e5, 1.2e5) };
        Trial {
            model: ModelKind::Bilinear,
            index: 0,
            drawn: Drawn {
                excitation: CYCLES,
                noise_seed: 1,
                scale_m: 0.01,
                draw: Draw { k: 1e5, alpha: 0.2, coords: vec![2e-3] },
                truth: Element::Bilinear(crate::hysteresis::Bilinear { k: 1e5, alpha: 0.2, x_y: 2e-3, b: 0.0 }),
                refused: 2,
                redraws: 1,
            },
            floor_n: 10.0,
            bound: vec![bound_k, 0.005, 0.01, 0.1],
            fit: Ok(Fit {
                rmse_newton: rmse,
                seconds: 0.5,
                starts: 4,
                starts_agreeing: agreeing,
                converged: true,
                params: vec![
                    ParamOutcome { truth: 1e5, estimate: est(Param::K, k, Some(kci)) },
                    ParamOutcome { truth: 0.2, estimate: est(Param::Alpha, 0.2, Some((0.19, 0.21))) },
                    ParamOutcome { truth: 2e-3, estimate: est(Param::XY, 2e-3, Some((1.9e-3, 2.1e-3))) },
                    ParamOutcome { truth: 0.0, estimate: est(Param::B, 1.0, None) },
                ],
            }),
        }
    }

    #[test]
    fn summary_counts_each_measure_by_its_definition() {
        let trials = vec![
            trial(10.1, 1.0e5, true, 3, 0.005),   // recovered, trusted
            trial(10.3, 1.0e5, true, 3, 0.005),   // RMSE 1.03 × floor: not recovered
            trial(10.0, 1.06e5, false, 1, 0.005), // k off by 6 %: not recovered, not trusted
            trial(10.0, 1.06e5, false, 3, 0.02),  // k off by 6 % but 3 bounds are 6 %: ill posed
        ];
        let r = LawReport::new(ModelKind::Bilinear, 5, trials);
        let m = &r.summary;
        assert_eq!((m.truths, m.recovered, m.at_floor, m.trusted, m.failed_fits), (4, 1, 3, 3, 0));
        assert_eq!((m.well_posed, m.recovered_well_posed), (3, 1));
        assert!((m.recovery_rate() - 1.0 / 3.0).abs() < 1e-12 && (m.raw_recovery_rate() - 0.25).abs() < 1e-12);
        assert_eq!((m.refused, m.redraws), (8, 4));
        let k = &m.coverage[0];
        assert_eq!((k.name.as_str(), k.inside, k.identifiable, k.not_identifiable), (Param::K.name(), 2, 4, 0));
        let b = &m.coverage[3];
        assert_eq!((b.identifiable, b.not_identifiable), (0, 4));
        assert_eq!(m.not_identifiable(), 4);
        assert!((m.pooled_coverage() - 10.0 / 12.0).abs() < 1e-12);
        assert!(!m.meets_targets());
        let md = markdown_table(std::slice::from_ref(&r));
        assert!(md.contains("| bilinear | 4 | 8 | 4 | 3 | 1/3 (33.3 %) | 1/4 (25.0 %) | 3 |"), "{md}");
        assert!(md.contains("| bilinear | k | 2/4 | 50.0 % | 0 |"), "{md}");
        assert!(md.contains("| bilinear | b | 0/0 | – | 4 |"), "{md}");
        let f = failures_markdown(std::slice::from_ref(&r));
        assert_eq!(f.lines().count(), 2 + 3, "{f}");
        assert!(f.contains("| 2.00, 0.50 |"), "{f}");
    }

    #[test]
    fn the_information_bound_of_a_linear_spring_is_the_textbook_one() {
        // F = k δ + b δ̇ + e, e white with variance σ²: cov(k̂, b̂) =
        // σ² (DᵀD)⁻¹ with D = [δ, δ̇] exactly (a linear model, so the central
        // differences are exact; s² is the noise's own sum of squares over
        // N − 2, times the lag-one inflation the intervals use)
        let truth = Element::Linear(crate::hysteresis::Linear { k: 2e5, b: 0.0 });
        let syn = synthesize_full(&truth, &CYCLES, &synth_options(9)).unwrap();
        let bound = information_bound(&truth, &syn).unwrap();
        let noise: Vec<f64> = syn.record.force.iter().zip(&syn.clean_force).map(|(f, c)| f - c).collect();
        let n = noise.len() as f64;
        let r1 = super::super::uncertainty::lag1_autocorrelation(&noise);
        let infl = if r1 > 0.0 { (1.0 + r1) / (1.0 - r1) } else { 1.0 };
        let s2 = noise.iter().map(|e| e * e).sum::<f64>() / (n - 2.0) * infl;
        let d = &syn.record.delta;
        let v = syn.record.delta_dot().unwrap();
        let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(a, b)| a * b).sum::<f64>();
        let (a, c, e) = (dot(d, d), dot(d, &v), dot(&v, &v));
        let expect = (s2 * e / (a * e - c * c)).sqrt() / 2e5;
        assert_eq!(bound.len(), 2);
        assert!((bound[0] / expect - 1.0).abs() < 1e-6, "{} vs {expect}", bound[0]);
    }

    #[test]
    fn the_information_bound_matches_the_intervals_of_a_fit_at_the_truth() {
        // a bw truth fitted on its own record lands within a few standard
        // errors of the truth; the linearised covariance moves little over
        // that distance, so the fit's standard errors of k and α and the
        // bound at the truth agree to 20 %
        let truth = Element::Bw(crate::hysteresis::BoucWen {
            k: 3e5, alpha: 0.3, n: 1.2, beta: 150.0, gamma: 50.0, a: 1.0, b: 0.0,
        });
        let syn = synthesize_full(&truth, &CYCLES, &synth_options(4)).unwrap();
        let bound = information_bound(&truth, &syn).unwrap();
        let id = identify(&syn.record, ModelKind::Bw, &IdentifyOptions::default()).unwrap();
        for (j, name) in [Param::K, Param::Alpha].map(Param::name).iter().enumerate() {
            let e = id.param(name).unwrap();
            let rel = e.std / e.value;
            assert!((rel / bound[j] - 1.0).abs() < 0.2, "{name}: fit {rel} vs bound {}", bound[j]);
        }
    }
}
