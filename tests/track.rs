//! Track irregularity: the generated profiles against the ORE B176 spectrum
//! (docs/model.md §4), the two generators against each other, the profile
//! interpolant and the profile CSV format.
//!
//! Statistics used for the tolerances (ORE B176 good track, a = 0.0206,
//! b = 0.8246 rad/m):
//! * correlation function R(τ) = σ² (b e^{−a|τ|} − a e^{−b|τ|})/(b − a), so
//!   ∫R² dτ / σ⁴ = 2 (b²/(2a) − 2ab/(a+b) + a²/(2b))/(b − a)² ≈ 50.9 m
//!   (≈ 1/a: the long-wave corner dominates);
//! * the sample variance of one profile of length L scatters by
//!   sqrt(2 ∫R²dτ/σ⁴ / L) ≈ 3.9 % at L = 67.5 km (≈ sqrt(2 ℓ/L) with the
//!   correlation length ℓ ≈ 1/a ≈ 49 m); the sample correlation of two
//!   independent rails by sqrt(∫R²dτ/σ⁴ / L) ≈ 2.7 %;
//! * a Welch estimate (8 Hamming segments of L/4.5, 50 % overlap) averaged
//!   over a band of width ΔΩ scatters by ≈ 0.42/sqrt(n) with n ≈ ΔΩ/(2π) ·
//!   (L/4.5)/1.36 independent bins: 7 % for 0.02–0.04 rad/m, 5 % for
//!   0.04–0.08, 3.5 % for 0.08–0.16, and below 2.5 % above.
//!
//! Generated profiles are reduced to these statistics once (shared by the
//! tests through a `OnceLock`) so that the suite stays well under a minute.
//!
//! Run: `cargo test --release --test track -- --nocapture` (prints the band
//! ratios and the generation times).

use hysfit::io::track_csv::{parse_profile_csv, profile_to_csv};
use hysfit::signal::welch::welch;
use hysfit::track::{kanai_tajimi_time, spatial_filter, OreB176, Profile, SpeedProfile};
use std::f64::consts::PI;
use std::sync::OnceLock;
use std::time::Instant;

// ---------------------------------------------------------------------------
// helpers
// ---------------------------------------------------------------------------

/// Node spacing of the spatial generator and of the resampled time-domain
/// profile (m): Nyquist 62.8 rad/m, far above the 3 rad/m band edge.
const DS: f64 = 0.05;
/// Length of the spatial profiles (m): the paper's ride.
const LENGTH: f64 = 67_500.0;
/// Seeds per generator. Eight seeds × two rails = 16 independent profiles:
/// the mean sample variance scatters by 3.9 %/4 ≈ 1 %, so the 5 % tolerance
/// is 5 standard deviations, while a 5 % error in the level would fail.
const SEEDS: [u64; 8] = [1, 2, 3, 4, 5, 6, 7, 8];
/// Time step of the time-domain generator (s): nodes 0.04 m (10 m/s) to
/// 0.1 m (25 m/s) apart, so Ω Δs ≤ 0.3 at 3 rad/m and the Hermite
/// interpolation error of the resampled profile is ≈ (ΩΔs)⁴/384 ≈ 2e-5.
const DT: f64 = 0.004;

/// Octave bands from 0.02 rad/m up to 3 rad/m (the last one cut at 3).
fn bands() -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let mut lo: f64 = 0.02;
    while lo < 3.0 {
        out.push((lo, (2.0 * lo).min(3.0)));
        lo *= 2.0;
    }
    out
}

/// Per band: (mean Welch estimate, mean analytic PSD) over the same bins,
/// both in m²/(rad/m): S(Ω) = P(f)/(2π) at Ω = 2πf.
fn band_psd(x: &[f64], ds: f64, ore: &OreB176) -> Vec<(f64, f64)> {
    let p = welch(x, 1.0 / ds).unwrap();
    bands()
        .iter()
        .map(|&(lo, hi)| {
            let (mut est, mut ana, mut n) = (0.0, 0.0, 0usize);
            for (f, d) in p.freq.iter().zip(&p.density) {
                let w = 2.0 * PI * f;
                if w >= lo && w < hi {
                    est += d / (2.0 * PI);
                    ana += ore.psd(w);
                    n += 1;
                }
            }
            assert!(n >= 20, "band {lo}–{hi} rad/m has only {n} bins");
            (est / n as f64, ana / n as f64)
        })
        .collect()
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

fn variance(x: &[f64]) -> f64 {
    let m = mean(x);
    x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / (x.len() - 1) as f64
}

fn correlation(x: &[f64], y: &[f64]) -> f64 {
    let (mx, my) = (mean(x), mean(y));
    let sxy: f64 = x.iter().zip(y).map(|(a, b)| (a - mx) * (b - my)).sum();
    let sxx: f64 = x.iter().map(|a| (a - mx) * (a - mx)).sum();
    let syy: f64 = y.iter().map(|b| (b - my) * (b - my)).sum();
    sxy / (sxx * syy).sqrt()
}

/// Centred finite-difference slope D = (u₊ − u₋)/(h₀ + h₁) at the interior
/// nodes against the stored slope m: (correlation, regression coefficient β
/// of D on m, its expectation).
///
/// Expectation: with R the correlation function of U, E[D U'(s)] =
/// −(R'(h₁) + R'(h₀))/(h₀ + h₁) and, near 0, R''(τ) = −σ'² + (g²/2)|τ|
/// (U' is continuous but not differentiable), so
/// β = 1 − (a+b)(h₀² + h₁²)/(2(h₀ + h₁)) + O((a+b)²h²), averaged over the
/// nodes: 0.979 at h = 0.05 m, 0.958 at 0.1 m.
fn slope_consistency(s: &[f64], u: &[f64], m: &[f64], ore: &OreB176) -> (f64, f64, f64) {
    let n = s.len();
    let fd: Vec<f64> = (1..n - 1).map(|i| (u[i + 1] - u[i - 1]) / (s[i + 1] - s[i - 1])).collect();
    let mi = &m[1..n - 1];
    let beta = fd.iter().zip(mi).map(|(a, b)| a * b).sum::<f64>() / mi.iter().map(|b| b * b).sum::<f64>();
    let expected = 1.0
        - (1..n - 1)
            .map(|i| {
                let (h0, h1) = (s[i] - s[i - 1], s[i + 1] - s[i]);
                (ore.a + ore.b) * (h0 * h0 + h1 * h1) / (2.0 * (h0 + h1))
            })
            .sum::<f64>()
            / (n - 2) as f64;
    (correlation(&fd, mi), beta, expected)
}

/// What one profile (both rails) contributes to the tests.
#[derive(Debug)]
struct Stats {
    /// Per rail, per band: (mean estimate, mean analytic).
    bands: [Vec<(f64, f64)>; 2],
    /// Sample variance of the heights per rail (m²), on a uniform grid.
    var: [f64; 2],
    /// Sample variance of the node slopes per rail (–).
    slope_var: [f64; 2],
    /// Correlation of left and right heights.
    lr_corr: f64,
    /// Finite-difference slope vs stored slope per rail: (corr, regression,
    /// expected regression).
    slope_fd: [(f64, f64, f64); 2],
    /// Generation time (s).
    seconds: f64,
}

fn stats_of(uniform: [&[f64]; 2], nodes: &Profile, ore: &OreB176, seconds: f64) -> Stats {
    let slopes = [nodes.left_slope(), nodes.right_slope()];
    let heights = [nodes.left(), nodes.right()];
    Stats {
        bands: [band_psd(uniform[0], DS, ore), band_psd(uniform[1], DS, ore)],
        var: [variance(uniform[0]), variance(uniform[1])],
        slope_var: [variance(slopes[0]), variance(slopes[1])],
        lr_corr: correlation(uniform[0], uniform[1]),
        slope_fd: [0, 1].map(|r| slope_consistency(nodes.distances(), heights[r], slopes[r], ore)),
        seconds,
    }
}

fn spatial_stats() -> &'static Vec<Stats> {
    static CELL: OnceLock<Vec<Stats>> = OnceLock::new();
    CELL.get_or_init(|| {
        let ore = OreB176::good();
        SEEDS
            .iter()
            .map(|&seed| {
                let t0 = Instant::now();
                let p = spatial_filter(&ore, 0.0, LENGTH, DS, seed).unwrap();
                let secs = t0.elapsed().as_secs_f64();
                assert!(p.is_uniform() && p.covers(0.0, LENGTH));
                stats_of([p.left(), p.right()], &p, &ore, secs)
            })
            .collect()
    })
}

/// The time-domain generator on the paper's ride (varying speed, 3600 s,
/// 67.5 km), resampled through the profile's Hermite interpolant onto a
/// uniform 0.05 m grid for the Welch PSD and the height variance.
fn time_stats() -> &'static Vec<Stats> {
    static CELL: OnceLock<Vec<Stats>> = OnceLock::new();
    CELL.get_or_init(|| {
        let ore = OreB176::good();
        let speed = SpeedProfile::default();
        SEEDS
            .iter()
            .map(|&seed| {
                let t0 = Instant::now();
                let p = kanai_tajimi_time(&ore, &speed, 0.0, 3600.0, DT, seed).unwrap();
                let secs = t0.elapsed().as_secs_f64();
                assert!(!p.is_uniform() && (p.end() - LENGTH).abs() < 1e-6);
                let n = ((p.end() - p.start()) / DS) as usize;
                let (mut l, mut r) = (Vec::with_capacity(n + 1), Vec::with_capacity(n + 1));
                let mut hint = 0;
                for k in 0..=n {
                    let ([ul, _], [ur, _]) = p.eval_with_hint(p.start() + k as f64 * DS, &mut hint);
                    l.push(ul);
                    r.push(ur);
                }
                stats_of([&l, &r], &p, &ore, secs)
            })
            .collect()
    })
}

/// Band ratios of one rail: mean estimate / mean analytic.
fn ratios(b: &[(f64, f64)]) -> Vec<f64> {
    b.iter().map(|(e, a)| e / a).collect()
}

/// Band ratios of the mean over all seeds and both rails.
fn pooled_ratios(all: &[Stats]) -> Vec<f64> {
    (0..bands().len())
        .map(|j| {
            let est: f64 = all.iter().flat_map(|s| s.bands.iter().map(move |b| b[j].0)).sum();
            let ana: f64 = all.iter().flat_map(|s| s.bands.iter().map(move |b| b[j].1)).sum();
            est / ana
        })
        .collect()
}

fn check_psd(name: &str, all: &[Stats]) {
    // Per profile (seed 1, both rails) as docs/model.md states the oracle:
    // ±15 % is ≥ 2σ in the lowest band and ≥ 3σ elsewhere (see the module
    // docs). A corner moved by 2π or a gain off by √2 fails by far more.
    for (r, rail) in ["left", "right"].iter().enumerate() {
        let rs = ratios(&all[0].bands[r]);
        println!(
            "{name} seed {} {rail}: band ratios {:?}",
            SEEDS[0],
            rs.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>()
        );
        for (&(lo, hi), ratio) in bands().iter().zip(&rs) {
            assert!((ratio - 1.0).abs() < 0.15, "{name} {rail} rail, {lo}–{hi} rad/m: ratio {ratio:.3}");
        }
    }
    // Pooled over 16 profiles: the scatter drops by 4 (1.8 % in the lowest
    // band), so ±8 % (> 4σ) catches a level or shape error of ~10 %.
    let pooled = pooled_ratios(all);
    println!(
        "{name} pooled over {} profiles: band ratios {:?}",
        2 * all.len(),
        pooled.iter().map(|x| format!("{x:.3}")).collect::<Vec<_>>()
    );
    for (&(lo, hi), ratio) in bands().iter().zip(&pooled) {
        assert!((ratio - 1.0).abs() < 0.08, "{name} pooled, {lo}–{hi} rad/m: ratio {ratio:.3}");
    }
}

fn check_variances(name: &str, all: &[Stats]) {
    let ore = OreB176::good();
    let var: Vec<f64> = all.iter().flat_map(|s| s.var).collect();
    let ratio = mean(&var) / ore.variance();
    println!(
        "{name}: mean sample σ² / σ² = {ratio:.4} over {} profiles (σ = {:.3} mm, per-profile σ {:?} mm)",
        var.len(),
        ore.variance().sqrt() * 1e3,
        var.iter().map(|v| format!("{:.3}", v.sqrt() * 1e3)).collect::<Vec<_>>()
    );
    // 5 % = 5σ of the 16-profile mean (3.9 %/4): see SEEDS
    assert!((ratio - 1.0).abs() < 0.05, "{name}: variance ratio {ratio}");
    // Slope variance g²/(2(a+b)): correlation length 1/(a+b) ≈ 1.2 m, so
    // one profile scatters by ≈ sqrt(2 · 1.2/67 500) ≈ 0.6 %; 3 % over 16
    // profiles is a loose bound that still catches a slope not divided by
    // v (×100 to ×625) or an interval-averaged slope (−10 % and more).
    let sv: Vec<f64> = all.iter().flat_map(|s| s.slope_var).collect();
    let sratio = mean(&sv) / ore.slope_variance();
    println!("{name}: mean slope variance / g²/(2(a+b)) = {sratio:.4}");
    assert!((sratio - 1.0).abs() < 0.03, "{name}: slope variance ratio {sratio}");
}

fn check_rails_uncorrelated(name: &str, all: &[Stats]) {
    // one profile: σ_ρ ≈ 2.7 %, so |ρ| < 0.12 is 4.4σ per profile; the mean
    // of 8 has σ ≈ 1 %, bound 0.035 (3.6σ). Sharing a random stream gives ρ = 1.
    let rho: Vec<f64> = all.iter().map(|s| s.lr_corr).collect();
    println!("{name}: left/right correlation {:?}", rho.iter().map(|x| format!("{x:.4}")).collect::<Vec<_>>());
    for r in &rho {
        assert!(r.abs() < 0.12, "{name}: left/right correlation {r}");
    }
    assert!(mean(&rho).abs() < 0.035, "{name}: mean left/right correlation {}", mean(&rho));
}

fn check_slopes_are_derivatives(name: &str, all: &[Stats], min_corr: f64) {
    // The stored slope is the filter's U' (or u̇/v). A centred difference
    // over ±Δs differs from it by a Brownian-like term of variance ≈ g² Δs/6,
    // i.e. ≈ 1.4 % of var U' at Δs = 0.05 m (correlation ≈ 0.993) and ≈ 3 %
    // at 0.1 m. The regression coefficient has a known expectation (see
    // `slope_consistency`); its sampling scatter over ~10⁶ nodes is ~1e-3, the
    // neglected O((a+b)²Δs²) term below 1e-3, so ±0.005 is a tight bound
    // that a wrong sign, a missing 1/v (×10 to ×25) or a slope taken from
    // the next node (β lower by ≈ (a+b)Δs ≈ 0.04) would break.
    for s in all {
        for (corr, beta, expected) in s.slope_fd {
            assert!(corr > min_corr, "{name}: FD slope correlation {corr}");
            assert!((beta - expected).abs() < 0.005, "{name}: FD slope regression {beta}, expected {expected}");
        }
    }
    let (c, b, e) = all[0].slope_fd[0];
    println!("{name}: FD vs stored slope: correlation {c:.4}, regression {b:.4} (expected {e:.4})");
}

// ---------------------------------------------------------------------------
// spatial filter
// ---------------------------------------------------------------------------

#[test]
fn spatial_psd_matches_ore_b176_in_octave_bands() {
    check_psd("spatial", spatial_stats());
}

#[test]
fn spatial_variance_matches_sigma2() {
    check_variances("spatial", spatial_stats());
}

#[test]
fn spatial_rails_are_uncorrelated() {
    check_rails_uncorrelated("spatial", spatial_stats());
}

#[test]
fn spatial_slopes_are_derivatives_of_heights() {
    check_slopes_are_derivatives("spatial", spatial_stats(), 0.98);
}

// ---------------------------------------------------------------------------
// time-domain Kanai–Tajimi on the paper's varying-speed ride
// ---------------------------------------------------------------------------

#[test]
fn time_domain_psd_matches_ore_b176_in_octave_bands() {
    check_psd("time-domain", time_stats());
}

#[test]
fn time_domain_variance_matches_sigma2() {
    check_variances("time-domain", time_stats());
}

#[test]
fn time_domain_rails_are_uncorrelated() {
    check_rails_uncorrelated("time-domain", time_stats());
}

#[test]
fn time_domain_slopes_are_derivatives_of_heights() {
    // nodes 0.04–0.1 m apart: FD noise up to ≈ 3 % of the slope variance
    check_slopes_are_derivatives("time-domain", time_stats(), 0.97);
    let best = time_stats().iter().map(|s| s.seconds).fold(f64::INFINITY, f64::min);
    println!("time-domain generation, 3600 s at dt = {DT} s, both rails: best {best:.3} s");
}

#[test]
fn generators_agree_with_each_other() {
    // Both against the same oracle is already checked; here directly: the
    // pooled band ratios of the two generators agree within ±10 % (each
    // pooled ratio scatters by ≤ 1.8 %, the difference by ≤ 2.6 %).
    let a = pooled_ratios(spatial_stats());
    let b = pooled_ratios(time_stats());
    for ((&(lo, hi), x), y) in bands().iter().zip(&a).zip(&b) {
        assert!((x / y - 1.0).abs() < 0.1, "{lo}–{hi} rad/m: spatial {x:.3}, time-domain {y:.3}");
    }
}

// ---------------------------------------------------------------------------
// reproducibility
// ---------------------------------------------------------------------------

#[test]
fn same_seed_same_bits_different_seed_different_profile() {
    let ore = OreB176::good();
    let bits = |p: &Profile| -> Vec<u64> {
        [p.distances(), p.left(), p.right(), p.left_slope(), p.right_slope()]
            .iter()
            .flat_map(|v| v.iter().map(|x| x.to_bits()))
            .collect()
    };
    let a = spatial_filter(&ore, 100.0, 2100.0, DS, 42).unwrap();
    let b = spatial_filter(&ore, 100.0, 2100.0, DS, 42).unwrap();
    let c = spatial_filter(&ore, 100.0, 2100.0, DS, 43).unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a.distances(), c.distances());
    assert!(a.left().iter().zip(c.left()).all(|(x, y)| x != y), "seeds 42 and 43 share values");
    assert!(a.right().iter().zip(c.right()).all(|(x, y)| x != y));
    let speed = SpeedProfile::default();
    let a = kanai_tajimi_time(&ore, &speed, 0.0, 700.0, 0.01, 42).unwrap();
    let b = kanai_tajimi_time(&ore, &speed, 0.0, 700.0, 0.01, 42).unwrap();
    let c = kanai_tajimi_time(&ore, &speed, 0.0, 700.0, 0.01, 43).unwrap();
    assert_eq!(bits(&a), bits(&b));
    assert_ne!(a.left(), c.left());
    assert_ne!(a.right(), c.right());
}

// ---------------------------------------------------------------------------
// the interpolant
// ---------------------------------------------------------------------------

fn cubic(x: f64) -> (f64, f64) {
    let (c0, c1, c2, c3) = (1e-3, -2e-4, 3e-5, -1e-6);
    (c0 + c1 * x + c2 * x * x + c3 * x * x * x, c1 + 2.0 * c2 * x + 3.0 * c3 * x * x)
}

#[test]
fn interpolant_reproduces_a_cubic_on_a_nonuniform_grid() {
    let s: Vec<f64> = (0..60).map(|i| 0.5 * i as f64 + 0.2 * (i as f64 * 2.3).sin()).collect();
    let (u, m): (Vec<f64>, Vec<f64>) = s.iter().map(|&x| cubic(x)).unzip();
    let exact = Profile::new(s.clone(), u.clone(), m.clone(), u.clone(), m).unwrap();
    let estimated = Profile::from_heights(s, u.clone(), u).unwrap();
    for p in [&exact, &estimated] {
        for k in 0..=5000 {
            let x = p.start() + (p.end() - p.start()) * k as f64 / 5000.0;
            let ([ul, ml], [ur, mr]) = p.eval(x);
            let (ue, me) = cubic(x);
            // rounding only: |u| ~ 0.03 m, |m| ~ 3e-3 over [0, 30 m]
            assert!((ul - ue).abs() < 1e-15 && (ur - ue).abs() < 1e-15, "u({x}) = {ul}, exact {ue}");
            assert!((ml - me).abs() < 1e-14 && (mr - me).abs() < 1e-14, "u'({x}) = {ml}, exact {me}");
        }
    }
    // a piecewise-linear interpolant would miss the midpoints by ≈ h² u''/8
    let ([mid, _], _) = exact.eval(0.5 * (exact.distances()[10] + exact.distances()[11]));
    let lin = 0.5 * (exact.left()[10] + exact.left()[11]);
    let (e, _) = cubic(0.5 * (exact.distances()[10] + exact.distances()[11]));
    assert!((mid - e).abs() < 1e-3 * (lin - e).abs(), "the check above cannot tell linear from cubic");
}

#[test]
fn interpolant_of_a_generated_profile_is_c1() {
    // At every node, value and slope just left and right of it agree. The
    // slope gap allowed is 1e-3 of the median slope jump that linear
    // interpolation would have at the nodes (≈ 3e-4 here); a C¹ cubic has
    // gaps ≈ 2ε |u''| ≈ 1e-9.
    let ore = OreB176::poor();
    let p = spatial_filter(&ore, 0.0, 500.0, 0.25, 9).unwrap();
    let (s, u) = (p.distances(), p.left());
    let eps = 1e-7;
    let mut worst = 0.0_f64;
    let mut jumps = Vec::new();
    for i in 1..s.len() - 1 {
        let ([a, ma], [ar, mar]) = p.eval(s[i] - eps);
        let ([b, mb], [br, mbr]) = p.eval(s[i] + eps);
        let ([c, mc], [cr, mcr]) = p.eval(s[i]);
        // the node values themselves
        assert_eq!((c, mc, cr, mcr), (u[i], p.left_slope()[i], p.right()[i], p.right_slope()[i]));
        let linear_jump = ((u[i + 1] - u[i]) / (s[i + 1] - s[i]) - (u[i] - u[i - 1]) / (s[i] - s[i - 1])).abs();
        jumps.push(linear_jump);
        let slope_gap = (ma - mb).abs().max((mar - mbr).abs());
        // value: |u(s ± ε) − u(s)| ≤ ε |u'| + ε² |u''|
        assert!(
            (a - b).abs() < 3.0 * eps * ma.abs().max(mb.abs()) + 1e-15
                && (ar - br).abs() < 3.0 * eps * mar.abs().max(mbr.abs()) + 1e-15
        );
        worst = worst.max(slope_gap);
    }
    jumps.sort_by(f64::total_cmp);
    let median = jumps[jumps.len() / 2];
    println!("C¹ check: largest slope gap at ±{eps} m around a node: {worst:.2e}; median linear-interpolation jump {median:.2e}");
    assert!(worst < 1e-3 * median, "slope gap {worst} vs linear jump {median}");
}

// ---------------------------------------------------------------------------
// track CSV
// ---------------------------------------------------------------------------

#[test]
fn csv_round_trip_keeps_every_bit() {
    let ore = OreB176::good();
    let p = spatial_filter(&ore, 12.5, 1012.5, 0.25, 5).unwrap();
    let text = profile_to_csv(&p);
    assert!(text.starts_with("distance_m,left_m,right_m\n"));
    let q = parse_profile_csv(&text, "track.csv").unwrap();
    assert_eq!(q.distances(), p.distances());
    assert_eq!(q.left(), p.left());
    assert_eq!(q.right(), p.right());
    // the slopes are re-estimated from the heights (not stored): close to
    // the filter's at Δs = 0.25 m (FD noise ≈ g²Δs·0.9/… ≈ 10 % of var U')
    assert!(correlation(q.left_slope(), p.left_slope()) > 0.9);
    // and a second round trip is the identity on the text
    assert_eq!(profile_to_csv(&q), text);
}

#[test]
fn csv_bad_input_names_the_line_and_value() {
    let good = "distance_m,left_m,right_m,note\n0,0.001,-0.001,a\n0.5,0.002,0,b\n1,0.001,0.001,c\n1.5,0,0.002,d\n";
    assert!(parse_profile_csv(good, "m.csv").is_ok());
    let case = |from: &str, to: &str| parse_profile_csv(&good.replace(from, to), "m.csv").unwrap_err().to_string();
    let cases = [
        (case("0.002,0,b", "0.002,zero,b"), "m.csv: line 3: ", "\"zero\""),
        (case("1,0.001,0.001", "1,NaN,0.001"), "m.csv: line 4: ", "NaN"),
        (case("1.5,0,0.002", "1.5,0,inf"), "m.csv: line 5: ", "inf"),
        (case("1,0.001,0.001", "0.5,0.001,0.001"), "m.csv: line 4: ", "0.5"),
        (case("1,0.001,0.001", "0.25,0.001,0.001"), "m.csv: line 4: ", "0.25"),
        (case("left_m", "left"), "m.csv: line 1: ", "left_m"),
        (case("1.5,0,0.002,d\n", ""), "m.csv: line 4: ", "3 data rows"),
        (case("0.5,0.002,0,b", "0.5,0.002"), "m.csv: line 3: ", "right_m"),
    ];
    for (err, prefix, value) in cases {
        assert!(
            err.starts_with(prefix) && err.contains(value),
            "`{err}` should start with `{prefix}` and name `{value}`"
        );
        assert!(!err.contains('\n'), "one line: {err}");
    }
}
