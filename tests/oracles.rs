//! Oracles for the hysteresis laws: analytic results and computations that
//! are independent of the code under test (docs/model.md §1–2).
//!
//! Every tolerance is stated next to the assertion that uses it, with the
//! reason for its size. Where a tolerance comes from a numerical integration
//! done here (fixed-step RK4), the step-halving study that justifies it was
//! run once while the test was written; its numbers are quoted in comments.
//!
//! Run: `cargo test --release --test oracles`.

use hysfit::hysteresis::energy::{energies, energy_per_cycle, paper_amplitudes, steady_cycle, steady_cycles};
use hysfit::hysteresis::trace::{trace_loop, Start};
use hysfit::hysteresis::{Bilinear, BoucWen, Element, GeneralizedBoucWen, Hysteresis, Linear, WangWen};
use hysfit::ode::rk4_step;
use proptest::prelude::*;
use std::cell::Cell;
use std::f64::consts::PI;

// ---------------------------------------------------------------------------
// helpers
// ---------------------------------------------------------------------------

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// β⃗ that makes gbw equal to Bouc–Wen in the six phases (docs/model.md §1).
fn bw_as_gbw(beta: f64, gamma: f64) -> [f64; 6] {
    [beta + gamma, -gamma, gamma, 0.0, 0.0, 0.0]
}

/// β⃗ that makes gbw equal to Wang–Wen in the six phases (docs/model.md §1).
fn ww_as_gbw(beta: f64, gamma: f64, phi: f64) -> [f64; 6] {
    [beta + gamma, -gamma, gamma, 0.0, phi, phi]
}

/// Result of a fixed-step RK4 run of δ(t) = X sin(2π f t) from rest.
struct SineRun {
    /// ∮ F δ̇ dt of each cycle (J), from the quadrature state E' = F δ̇.
    cycle_energy: Vec<f64>,
    /// z after every step (m).
    z: Vec<f64>,
    /// F after every step (N).
    force: Vec<f64>,
    /// Right-hand-side evaluations at a sign pattern (δ, δ̇, z) outside the
    /// six phases of docs/model.md §1 with z ≠ 0.
    off_phase_evals: usize,
}

/// Integrates y = [z, E] with ż = `z_rate`, Ė = F δ̇ along δ = X sin(ωt),
/// z(0) = 0, by fixed-step RK4 with `steps` steps per cycle over `cycles`
/// cycles, or fewer: it stops once two consecutive cycle energies agree to
/// `stop_when_steady` relative (0: never stop early). E is integrated by the
/// same RK4 steps as z, so the quadrature of ∮ F δ̇ dt has the integrator's
/// own order and uses the integrator's own z.
///
/// `one_sided`: the zero crossings of δ fall on step boundaries (`steps` is
/// even), and a stage evaluated exactly there (|δ| < 1e-9 X: no other stage
/// comes closer than sin(π/steps) X ≥ 3e-5 X for steps ≤ 1e5) is given the
/// sign of δ inside the step. Then ψ is constant in δ's sign within every
/// step, the gbw right-hand side (which jumps at δ = 0 while |z|ⁿ ≠ 0) is
/// continuous inside each step, and RK4 keeps its accuracy; without it the
/// gbw quadrature converges only to first order (measured: the error halves
/// with the step, 1.5e-4 relative at 1000 steps per cycle, 4.7e-6 at 32 000).
fn sine_rk4<H: Hysteresis + ?Sized>(
    h: &H,
    x: f64,
    f_hz: f64,
    cycles: usize,
    steps: usize,
    one_sided: bool,
    stop_when_steady: f64,
) -> SineRun {
    assert!(steps % 2 == 0);
    let w = 2.0 * PI * f_hz;
    let dt = 1.0 / (f_hz * steps as f64);
    let off = Cell::new(0usize);
    let mut y = [0.0f64, 0.0];
    let mut run = SineRun { cycle_energy: Vec::new(), z: Vec::new(), force: Vec::new(), off_phase_evals: 0 };
    let mut e_start = 0.0;
    for c in 0..cycles {
        for i in 0..steps {
            let step = c * steps + i;
            let t = step as f64 * dt;
            // sign of δ inside this step (its midpoint is never a crossing)
            let side = (2.0 * PI * (step as f64 + 0.5) / steps as f64).sin().signum();
            let mut rhs = |t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
                let mut d = x * (w * t).sin();
                if one_sided && d.abs() < 1e-9 * x {
                    d = side * f64::MIN_POSITIVE;
                }
                let v = x * w * (w * t).cos();
                let z = y[0];
                if d != 0.0 && v != 0.0 && z != 0.0 && d.signum() == v.signum() && z.signum() != d.signum() {
                    off.set(off.get() + 1);
                }
                dy[0] = h.z_rate(d, v, z);
                dy[1] = h.force(d, v, z) * v;
            };
            y = rk4_step(&mut rhs, t, &y, dt);
            let t1 = (step + 1) as f64 * dt;
            run.z.push(y[0]);
            run.force.push(h.force(x * (w * t1).sin(), x * w * (w * t1).cos(), y[0]));
        }
        run.cycle_energy.push(y[1] - e_start);
        e_start = y[1];
        if let [.., p, q] = run.cycle_energy[..] {
            if stop_when_steady > 0.0 && (p - q).abs() <= stop_when_steady * q.abs() {
                break;
            }
        }
    }
    run.off_phase_evals = off.get();
    run
}

// ---------------------------------------------------------------------------
// 1. linear element
// ---------------------------------------------------------------------------

/// W = π b ω X² for F = k δ + b δ̇.
#[test]
fn linear_energy_is_pi_b_omega_x2() {
    for (k, b) in [(150e3, 10e3), (1.0e6, 5e3), (2.0e4, 0.0), (3.3e5, 123.4)] {
        let e = Linear { k, b };
        e.validate().unwrap();
        for f_hz in [0.3, 1.0, 7.0] {
            let omega = 2.0 * PI * f_hz;
            let xs = paper_amplitudes();
            let ws = energies(&e, &xs, omega).unwrap();
            for (j, (&x, &w)) in xs.iter().zip(&ws).enumerate() {
                let exact = PI * b * omega * x * x;
                // 1e-12 relative: the library evaluates the same closed form
                // (a product of five numbers, a few ulps); any error in the
                // formula (a missing π, ω or factor 2) is O(1).
                let single = energy_per_cycle(&e, x, omega).unwrap();
                for got in [w, single] {
                    assert!(
                        (got - exact).abs() <= 1e-12 * exact.max(f64::MIN_POSITIVE) || (exact == 0.0 && got == 0.0),
                        "k {k} b {b} f {f_hz} X {x}: {got} vs {exact}"
                    );
                }
                // Independent check of the closed form itself: ∮ F δ̇ dt by
                // RK4 quadrature over one period (400 steps). RK4 on a pure
                // quadrature is Simpson's rule, which is exact up to round-off
                // for a periodic trigonometric polynomial of degree 2 ≪ 400,
                // so 1e-12 relative again.
                if j == 11 {
                    let r = sine_rk4(&e, x, f_hz, 1, 400, false, 0.0);
                    assert!((r.cycle_energy[0] - exact).abs() <= 1e-12 * exact.max(1e-300) + 1e-12 * k * x * x);
                }
            }
        }
    }
}

// ---------------------------------------------------------------------------
// 2. bilinear element
// ---------------------------------------------------------------------------

/// W = 4 (1 − α) k x_y (X − x_y) above yield, 0 below, through `energies`.
#[test]
fn bilinear_energy_is_parallelogram_area() {
    let sets = [
        (150e3, 0.2, 2e-3), // defaults; X = x_y = 2 mm is a paper amplitude
        (1.0e6, 0.05, 0.7e-3),
        (2.5e4, 0.6, 5.3e-3),
        (3.0e5, 0.0, 11e-3),  // α = 0: elastic–perfectly plastic
        (8.0e4, 1.0, 1e-3),   // α = 1: no hysteretic part, W ≡ 0
        (4.0e5, 0.35, 12e-3), // never yields at the paper amplitudes
    ];
    let xs = paper_amplitudes();
    assert_eq!(xs.len(), 24);
    for (k, alpha, x_y) in sets {
        let e = Bilinear { k, alpha, x_y, b: 0.0 };
        e.validate().unwrap();
        let ws = energies(&e, &xs, 2.0 * PI).unwrap();
        for (&x, &w) in xs.iter().zip(&ws) {
            let exact = if x > x_y { 4.0 * (1.0 - alpha) * k * x_y * (x - x_y) } else { 0.0 };
            // 1e-12 relative to the loop's natural size 4(1−α)k x_y X (which
            // also covers exact = 0 below yield): the sweeps of the bilinear
            // law are exact piecewise-linear formulas, so only round-off of a
            // few sums of terms of size X·x_y remains (≲ 1e-15 of that size).
            let size = 4.0 * (1.0 - alpha) * k * x_y * x;
            assert!(
                (w - exact).abs() <= 1e-12 * size.max(f64::MIN_POSITIVE) || (w == 0.0 && exact == 0.0),
                "k {k} alpha {alpha} x_y {x_y} X {x}: {w} vs {exact}"
            );
        }
    }
}

// ---------------------------------------------------------------------------
// 3. identities gbw = bw and gbw = ww
// ---------------------------------------------------------------------------

/// Bouc–Wen parameter sets (n, β, γ) for the identities and their saturation.
fn bw_sets() -> Vec<BoucWen> {
    [
        (1.0, 300.0, 200.0),  // z_u = 2 mm
        (1.0, 600.0, -100.0), // γ < 0: ψ on unloading = −700
        (2.0, 1.5e5, 1.0e5),  // z_u = 2 mm
        (2.0, 4.0e4, 6.0e4),  // ψ_unload > 0, z_u = 3.16 mm
        (0.5, 15.0, 7.36),    // z_u ≈ 2 mm
        (0.5, 30.0, 2.0),     // z_u ≈ 0.98 mm
    ]
    .into_iter()
    .map(|(n, beta, gamma)| BoucWen { k: 150e3, alpha: 0.2, n, beta, gamma, a: 1.0, b: 0.0 })
    .collect()
}

/// Wang–Wen parameter sets (n, β, γ, φ): β ≥ |φ|, γ + β ± 2φ > 0.
fn ww_sets() -> Vec<WangWen> {
    [
        (1.0, 300.0, 200.0, 100.0),  // ψ₁ = 700, ψ₃ = 300, z_u = 3.3 mm
        (1.0, 400.0, -50.0, -150.0), // ψ₁ = 50, ψ₃ = 650: very asymmetric
        (2.0, 1.5e5, 1.0e5, -5.0e4), // ψ₁ = 1.5e5, ψ₃ = 3.5e5
        (0.5, 15.0, 7.0, 5.0),       // ψ₁ = 32, ψ₃ = 12
    ]
    .into_iter()
    .map(|(n, beta, gamma, phi)| WangWen { k: 150e3, alpha: 0.2, n, beta, gamma, phi, a: 1.0, b: 0.0 })
    .collect()
}

fn gbw_like<H: Hysteresis>(h: &H, k: f64, alpha: f64, n: f64, beta_vec: [f64; 6]) -> GeneralizedBoucWen {
    let g = GeneralizedBoucWen { k, alpha, n, c: 1.0, beta_vec, a: 1.0, b: 0.0 };
    // the mapped law saturates where the original does (loading ψ agree)
    assert!(rel(g.z_saturation(), h.z_saturation()) < 1e-14);
    g
}

/// Amplitudes for the identities: around the saturation, up to 20 mm.
fn identity_amplitudes(zu: f64) -> Vec<f64> {
    [0.5 * zu, zu, 2.0 * zu, 3.0 * zu, 12e-3].into_iter().filter(|x| *x <= 20e-3).collect()
}

/// Compares the force histories of two laws along δ = X sin ωt (3 cycles from
/// rest, 4000 RK4 steps per cycle, identical steps). The identity is claimed
/// within the six phases only, and an asymmetric (ww) loop at small X leaves
/// them (its z keeps one sign across δ = 0: (+,+,−) or (−,−,+)), where gbw
/// with the mapped β⃗ legitimately differs. So an amplitude counts only if
/// the reference run never evaluated ż at such a pattern with z ≠ 0;
/// `min_checked` amplitudes must count (bw, symmetric: all of them).
fn assert_same_history<A: Hysteresis, B: Hysteresis>(a: &A, b: &B, what: &str, min_checked: usize) {
    let mut checked = 0;
    for x in identity_amplitudes(a.z_saturation()) {
        let ra = sine_rk4(a, x, 1.0, 3, 4000, false, 0.0);
        if ra.off_phase_evals > 0 {
            continue;
        }
        checked += 1;
        let rb = sine_rk4(b, x, 1.0, 3, 4000, false, 0.0);
        assert_eq!(ra.force.len(), rb.force.len());
        assert_eq!(rb.off_phase_evals, 0, "{what} X {x}: gbw run left the six phases, reference did not");
        let fmax = ra.force.iter().fold(0.0f64, |m, f| m.max(f.abs()));
        let dmax = ra.force.iter().zip(&rb.force).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        // 1e-9 of max|F|: with equal ψ in every phase the two RK4 runs do the
        // same arithmetic except that gbw forms ψ as c·(s·β⃗), a six-term sum
        // that may differ from γ + β·sgn in the last bits (1e-16 relative);
        // the z-dynamics is contracting, so that stays ~1e-15. A wrong sign
        // vector order or a wrong sign of one component changes ψ by O(β),
        // i.e. F by O(1).
        assert!(dmax <= 1e-9 * fmax, "{what} X {x}: max |ΔF| = {dmax} vs max |F| = {fmax}");
        // the run is not trivial: the law is well into its nonlinear range
        let zmax = ra.z.iter().fold(0.0f64, |m, z| m.max(z.abs()));
        assert!(zmax > 0.3 * a.z_saturation().min(x), "{what} X {x}: zmax {zmax}");
    }
    assert!(checked >= min_checked, "{what}: only {checked} amplitudes stayed in the six phases");
}

#[test]
fn gbw_with_bw_vector_equals_bw_in_time() {
    for bw in bw_sets() {
        bw.validate().unwrap();
        let g = gbw_like(&bw, bw.k, bw.alpha, bw.n, bw_as_gbw(bw.beta, bw.gamma));
        assert_same_history(&bw, &g, &format!("bw {bw:?}"), identity_amplitudes(bw.z_saturation()).len());
    }
}

#[test]
fn gbw_with_ww_vector_equals_ww_in_time() {
    for ww in ww_sets() {
        ww.validate().unwrap();
        let g = gbw_like(&ww, ww.k, ww.alpha, ww.n, ww_as_gbw(ww.beta, ww.gamma, ww.phi));
        assert_same_history(&ww, &g, &format!("ww {ww:?}"), 2);
    }
}

#[test]
fn gbw_identities_through_steady_cycle() {
    // As in time: an amplitude counts only if the converged loop of the
    // reference law stays in the six phases, i.e. z_top > 0 > z_bottom, the
    // descending branch has z < 0 at δ = 0 and the ascending one z > 0
    // (checked with the reference law's own sweeps).
    let check = |h: &dyn Hysteresis, g: &GeneralizedBoucWen, what: &str, min_checked: usize| {
        let zu = h.z_saturation();
        let mut checked = 0;
        for x in [0.5e-3, 0.5 * zu, zu, 2.0 * zu, 3.0 * zu, 12e-3].into_iter().filter(|x| *x <= 20e-3) {
            let a = steady_cycle(h, x).unwrap();
            let mut sw = h.sweeper(2.0 * x);
            let z_desc0 = sw.sweep(x, 0.0, a.z_top).z1;
            let z_asc0 = sw.sweep(-x, 0.0, a.z_bottom).z1;
            if !(a.z_top > 0.0 && a.z_bottom < 0.0 && z_desc0 < 0.0 && z_asc0 > 0.0) {
                continue;
            }
            checked += 1;
            let b = steady_cycle(g, x).unwrap();
            // 1e-9 relative: both go through the same sweeper code with the
            // same ψ on every piece of the converged loop; what can differ is
            // the Newton path (iterates may leave the six phases, where the
            // laws differ) and so where each stops inside its
            // |P(z) − z| ≤ 1e-9 X window, after a final first-order correction
            // (error O(dz²)). Measured: bit-identical in every case here.
            assert!(
                rel(b.loop_integral, a.loop_integral) <= 1e-9,
                "{what} X {x}: {} vs {}",
                b.loop_integral,
                a.loop_integral
            );
            assert!(a.loop_integral > 0.0);
        }
        assert!(checked >= min_checked, "{what}: only {checked} amplitudes stayed in the six phases");
    };
    for bw in bw_sets() {
        let g = gbw_like(&bw, bw.k, bw.alpha, bw.n, bw_as_gbw(bw.beta, bw.gamma));
        check(&bw, &g, &format!("bw {bw:?}"), 5);
    }
    for ww in ww_sets() {
        let g = gbw_like(&ww, ww.k, ww.alpha, ww.n, ww_as_gbw(ww.beta, ww.gamma, ww.phi));
        check(&ww, &g, &format!("ww {ww:?}"), 3);
    }
}

// ---------------------------------------------------------------------------
// 4. rate independence, time domain against the δ-domain energy
// ---------------------------------------------------------------------------

/// Step-halving study (run once while writing; one-sided crossings, 10
/// cycles from rest, relative deviation of the last cycle's ∮ F δ̇ dt from
/// `energy_per_cycle`, X = 3 mm and 8 mm):
///
/// | law | 4000 | 8000 | 16 000 | 32 000 steps/cycle |
/// |---|---|---|---|---|
/// | bw n = 1 (β 300, γ 200) | 1.9e-8 / 2.5e-8 | 7.9e-9 / 2.0e-8 | 2.4e-9 / 7.8e-10 | 3.9e-10 / 3.5e-10 |
/// | bw n = 2 (β 1.5e5, γ 1e5) | 1.3e-10 / 8.2e-11 | 1.4e-10 / 2.5e-11 | 1.5e-10 / 2.7e-11 | 1.5e-10 / 2.8e-11 |
/// | ww n = 1 (φ 100) | 3.5e-8 / 4.8e-9 | 6.6e-9 / 3.2e-9 | 5.2e-9 / 2.6e-9 | 3.6e-10 / 3.0e-10 |
/// | gbw default, c 1000 | 2.3e-8 / 1.3e-8 | 4.4e-9 / 7.7e-9 | 3.2e-9 / 3.6e-9 | 5.9e-10 / 1.1e-11 |
/// | bw n = 0.5 (β 15, γ 7) | 8.9e-7 / 1.4e-6 | 5.3e-7 / 2.6e-7 | 1.3e-7 / 1.3e-7 | 5.9e-8 / 5.0e-8 |
///
/// For n = 1 the convergence is irregular (kinks of ż at reversals and at
/// z = 0 land anywhere in a step) but below 1e-8 from 8000 steps; for n = 2
/// the RK4 error is gone by 4000 steps and what remains (1.5e-10) is the
/// library's own sweep tolerance (1e-10). n = 0.5 is slower (|z|^0.5 is not
/// Lipschitz at z = 0). At X ≥ z_u the cycles are steady after 10 cycles to
/// 1e-13; thin loops (X = 1 mm, z_u = 2 mm) need more (7e-7 after 10).
/// The runs below use 48 000 steps per cycle at 0.5 Hz (dt = 41.7 µs) and
/// 20 000 at 5 Hz (dt = 10 µs), n = 0.5: 96 000 and 64 000. Different
/// steps, so the two time-domain results are independent computations, not
/// the same arithmetic scaled. Observed at these steps (relative to
/// `energy_per_cycle`): bw n = 1 ≤ 1.3e-9, bw n = 2 ≤ 6.9e-9 (X = 1 mm, the
/// same at both frequencies: the library's own error), ww ≤ 7.9e-10,
/// gbw ≤ 4.8e-10, bw n = 0.5 ≤ 1.8e-8.
const STEPS: [(f64, usize); 2] = [(0.5, 48_000), (5.0, 20_000)];
const STEPS_FINE: [(f64, usize); 2] = [(0.5, 96_000), (5.0, 64_000)];

fn check_rate_independence<H: Hysteresis + ?Sized>(h: &H, what: &str, xs: &[f64], tol: f64, runs: [(f64, usize); 2]) {
    for &x in xs {
        let lib = energy_per_cycle(h, x, 2.0 * PI).unwrap();
        let mut w = Vec::new();
        for (f_hz, steps) in runs {
            // until steady: the last two cycles agree to 1e-11 relative. The
            // round-off floor of the quadrature is ~3e-13 (measured), and a
            // transient decaying by a factor ρ per cycle hides at most
            // 1e-11/(1 − ρ) behind it, far below `tol` for any ρ < 0.999
            // (the slowest here, thin loops at X = 1 mm, take 19 and 35
            // cycles, ρ ≈ 0.3 and 0.5).
            let r = sine_rk4(h, x, f_hz, 80, steps, true, 1e-11);
            let e = &r.cycle_energy;
            let (last, prev) = (e[e.len() - 1], e[e.len() - 2]);
            assert!(rel(prev, last) <= 1e-11, "{what} X {x} f {f_hz}: not steady after 80 cycles, {prev} vs {last}");
            // the δ-domain claim: `tol`
            assert!(
                rel(last, lib) <= tol,
                "{what} X {x} f {f_hz}: time domain {last} vs energy_per_cycle {lib} (rel {:.2e})",
                rel(last, lib)
            );
            w.push(last);
        }
        // and the two frequencies with each other (same `tol`: each is within
        // a fraction of it of the exact value)
        assert!(rel(w[0], w[1]) <= tol, "{what} X {x}: 0.5 Hz {} vs 5 Hz {}", w[0], w[1]);
        assert!(lib > 0.0);
    }
}

#[test]
fn bouc_wen_energy_is_rate_independent_and_matches_time_domain() {
    // 1e-6 relative, the library's accuracy claim (energy.rs docs: the tests
    // check W against closed forms "to 1e-6 relative"); the table above shows
    // the RK4 reference is 100× better than that at these steps.
    let bw1 = BoucWen { n: 1.0, beta: 300.0, gamma: 200.0, ..Default::default() };
    check_rate_independence(&bw1, "bw n=1", &[1e-3, 3e-3, 8e-3], 1e-6, STEPS);
    let bw1b = BoucWen { n: 1.0, beta: 700.0, gamma: -150.0, k: 1e6, alpha: 0.05, ..Default::default() };
    check_rate_independence(&bw1b, "bw n=1 (γ<0)", &[2e-3, 12e-3], 1e-6, STEPS);
    let bw2 = BoucWen { n: 2.0, beta: 1.5e5, gamma: 1.0e5, ..Default::default() };
    check_rate_independence(&bw2, "bw n=2", &[1e-3, 3e-3, 8e-3], 1e-6, STEPS);
}

#[test]
fn other_smooth_laws_energy_is_rate_independent_and_matches_time_domain() {
    // ww and gbw (one-sided δ = 0 crossings): the table gives ≤ 5e-9 at
    // these steps, so the same 1e-6 applies.
    let ww = WangWen { n: 1.0, beta: 300.0, gamma: 200.0, phi: 100.0, ..Default::default() };
    check_rate_independence(&ww, "ww n=1", &[3e-3, 8e-3], 1e-6, STEPS);
    let gbw = GeneralizedBoucWen::default();
    check_rate_independence(&gbw, "gbw default", &[3e-3, 8e-3], 1e-6, STEPS);
    let gbw2 = GeneralizedBoucWen { n: 2.0, c: 1000.0 / 3e-3, ..Default::default() };
    check_rate_independence(&gbw2, "gbw n=2", &[3e-3, 8e-3], 1e-6, STEPS);
    // n = 0.5: the RK4 reference itself is only good to ~1.3e-7 at 16 000
    // and 5e-8 at 32 000 steps per cycle (table; 2.9e-7 was seen at 20 000),
    // so it runs at 64 000–96 000 steps, where 1e-6 has a margin of ≥ 10.
    let bw05 = BoucWen { n: 0.5, beta: 15.0, gamma: 7.0, ..Default::default() };
    check_rate_independence(&bw05, "bw n=0.5", &[3e-3, 8e-3], 1e-6, STEPS_FINE);
}

/// The viscous part: with b > 0, W(ω) = π b ω X² + (1 − α) k ∮ z dδ; the
/// time-domain quadrature at each frequency must match `energy_per_cycle`
/// at that ω (the b δ̇² term is smooth, so the same 1e-6 holds).
#[test]
fn viscous_part_of_a_nonlinear_law() {
    let e = BoucWen { n: 1.0, beta: 300.0, gamma: 200.0, b: 2000.0, ..Default::default() };
    e.validate().unwrap();
    let x = 4e-3;
    for (f_hz, steps) in STEPS {
        let lib = energy_per_cycle(&e, x, 2.0 * PI * f_hz).unwrap();
        let r = sine_rk4(&e, x, f_hz, 80, steps, true, 1e-11);
        let last = *r.cycle_energy.last().unwrap();
        assert!(rel(last, lib) <= 1e-6, "f {f_hz}: {last} vs {lib}");
    }
}

/// `trace_loop` (z by sweeps between samples) against the RK4 z history from
/// rest, same δ(t), at every sample.
#[test]
fn trace_loop_virgin_matches_time_domain() {
    let laws: Vec<Element> = vec![
        Element::Bw(BoucWen { n: 1.0, beta: 300.0, gamma: 200.0, ..Default::default() }),
        Element::Bw(BoucWen { n: 2.0, beta: 1.5e5, gamma: 1.0e5, ..Default::default() }),
        Element::Ww(WangWen::default()),
        Element::Gbw(GeneralizedBoucWen::default()),
        Element::Bilinear(Bilinear::default()),
    ];
    let (x, f_hz, cycles, samples, steps) = (5e-3, 2.0, 3, 400, 20_000);
    for e in &laws {
        let tr = trace_loop(e, x, f_hz, cycles, samples, Start::Virgin).unwrap();
        let r = sine_rk4(e, x, f_hz, cycles, steps, true, 0.0);
        let every = steps / samples;
        let zsat = e.z_saturation();
        let mut worst = 0.0f64;
        for (j, &zt) in tr.z.iter().enumerate().skip(1) {
            let zr = r.z[j * every - 1];
            worst = worst.max((zt - zr).abs());
        }
        // Smooth laws, 1e-7 of z_sat: RK4 at 20 000 steps per cycle gets the
        // steady energy to ≤ 1e-8 (table above) and its z history to the
        // same order (measured max: bw n = 1 3.4e-9, n = 2 6.6e-10, ww
        // 1.2e-8, gbw 9.8e-9 of z_sat).
        // Bilinear, 1e-3 of x_y = 2 mm: ż jumps to 0 at yield, and in the
        // step that reaches yield RK4 may stop short of x_y by at most one
        // step's travel h·max|δ̇| = 2πX/20 000 = 1.6e-6 m = 7.9e-4 x_y; the
        // elastic stretches (ż = δ̇) carry that shift unchanged and the next
        // yield resets it, so it never accumulates (measured 3.1e-4 x_y).
        let tol = if matches!(e, Element::Bilinear(_)) { 1e-3 } else { 1e-7 } * zsat;
        assert!(worst <= tol, "{:?}: max |z_trace − z_rk4| = {worst:e} (tol {tol:e})", e.kind());
    }
}

// ---------------------------------------------------------------------------
// 5. property tests
// ---------------------------------------------------------------------------

/// Random admissible (mostly) smooth laws. The saturation z_u is drawn
/// (0.5–20 mm) and the ψ scale follows from it, so that every draw is a
/// law whose nonlinearity matters at millimetre deflections. Some draws are
/// inadmissible on purpose (β < 0, |φ| too large, random gbw shapes) and are
/// discarded by `validate()`, and so are hardening draws (a loading ψ ≤ 0,
/// valid for identification but without a saturation bound to check).
fn arb_law() -> impl Strategy<Value = Element> {
    let common = (1e4f64..1e6, 0.0f64..=1.0, 0.5f64..3.0, 0.5e-3f64..20e-3, 0.5f64..2.0);
    let bw = (common.clone(), -0.2f64..3.0).prop_map(|((k, alpha, n, zu, a), rb)| {
        let s = a / zu.powf(n); // β + γ
        Element::Bw(BoucWen { k, alpha, n, beta: rb * s, gamma: (1.0 - rb) * s, a, b: 0.0 })
    });
    let ww = (common.clone(), -0.2f64..3.0, -1.2f64..1.2).prop_map(|((k, alpha, n, zu, a), rb, u)| {
        let s = a / zu.powf(n);
        Element::Ww(WangWen { k, alpha, n, beta: rb * s, gamma: (1.0 - rb) * s, phi: 0.5 * u * s, a, b: 0.0 })
    });
    let gbw = (common, any::<bool>(), prop::array::uniform4(0.05f64..1.0), prop::array::uniform2(-1.0f64..1.0))
        .prop_map(|((k, alpha, n, zu, a), default_shape, load, unload)| {
            let beta_vec = if default_shape {
                hysfit::hysteresis::generalized::DEFAULT_BETA_VEC
            } else {
                // ψ of phases 1…6; loading phases are 1, 3, 4, 6
                let psi = [load[0], unload[0], load[1], load[2], unload[1], load[3]];
                GeneralizedBoucWen::beta_from_psi(psi).unwrap()
            };
            let shape = GeneralizedBoucWen { beta_vec, c: 1.0, ..Default::default() };
            let p = shape.psi_phases();
            let psi_min = [p[0], p[2], p[3], p[5]].into_iter().fold(f64::INFINITY, f64::min);
            let c = a / (psi_min * zu.powf(n));
            Element::Gbw(GeneralizedBoucWen { k, alpha, n, c, beta_vec, a, b: 0.0 })
        });
    prop_oneof![bw, ww, gbw]
}

fn law_exponent(e: &Element) -> f64 {
    match e {
        Element::Bw(l) => l.n,
        Element::Ww(l) => l.n,
        Element::Gbw(l) => l.n,
        _ => 1.0,
    }
}

fn config(cases: u32) -> ProptestConfig {
    // no failure persistence: this file is the only artefact of the tests
    // (a failing case is printed with its inputs, shrunk)
    ProptestConfig { cases, failure_persistence: None, max_global_rejects: 4096, ..ProptestConfig::default() }
}

/// Slack on |z| ≤ z_sat: 1e-9 relative. The exact solution never exceeds
/// z_sat; the sweeps integrate to relative tolerance 1e-10 (SWEEP_RTOL), and
/// a master curve that overshoots saturation by its local error is frozen
/// there (smooth.rs `extend`), so 10× the sweep tolerance bounds what is
/// numerical. RK4 (time domain) does not overshoot a stable equilibrium at
/// small h·|∂ż/∂z| (for linear decay its amplification
/// 1 − x + x²/2 − x³/6 + x⁴/24 is positive for every x > 0; here h|δ̇|·nψ z_sat^(n−1) ≤ n/400
/// at saturation), so it gets the same slack. Observed (96 draws each):
/// max |z|/z_sat − 1 = −7.6e-12 over the sweeps and −4.4e-14 over 4.5
/// million RK4 steps, never positive, with thousands of states within 1e-9
/// of z_sat, so the bound is tight and the check not vacuous.
const ZSAT_SLACK: f64 = 1e-9;

proptest! {
    #![proptest_config(config(96))]

    /// Random turning-point histories by sweeps: |z| ≤ z_sat at every
    /// turning point and at two intermediate points per leg, and a leg swept
    /// in three pieces ends where the leg swept at once ends.
    #[test]
    fn sweeps_stay_within_saturation(
        e in arb_law(),
        pts in prop::collection::vec(-15e-3f64..15e-3, 5..=20),
    ) {
        prop_assume!(e.validate().is_ok() && e.z_saturation().is_finite());
        let zsat = e.z_saturation();
        prop_assert!(zsat.is_finite() && zsat > 0.0);
        let bound = zsat * (1.0 + ZSAT_SLACK);
        let mut sw = e.sweeper(30e-3);
        let (mut d, mut z) = (0.0f64, 0.0f64);
        for &p in &pts {
            let whole = sw.sweep(d, p, z).z1;
            let mut zz = z;
            let mut prev = d;
            for j in 1..=3 {
                let dj = if j == 3 { p } else { d + (p - d) * j as f64 / 3.0 };
                zz = sw.sweep(prev, dj, zz).z1;
                prev = dj;
                prop_assert!(zz.is_finite() && zz.abs() <= bound, "|z| = {} > z_sat = {} at δ = {}", zz.abs(), zsat, dj);
            }
            // the flow property z(a→c) = z(b→c ∘ a→b): the same integral
            // computed once and in three sweeps, each to 1e-10 relative
            // (SWEEP_RTOL), so 1e-8·z_sat is 25× the sum of their errors
            prop_assert!((whole - zz).abs() <= 1e-8 * zsat, "whole leg {} vs three pieces {}", whole, zz);
            d = p;
            z = zz;
        }
    }

    /// The same kind of history in time: δ piecewise linear in t (1 s per
    /// leg), ż = `z_rate` by RK4. Each leg is split at δ = 0 and stepped
    /// with one-sided signs there (as in `sine_rk4`), with steps of at most
    /// min(z_sat, 1 mm)/400 in δ. |z| ≤ z_sat at every step, and z at each
    /// turning point agrees with the sweep result.
    #[test]
    fn time_domain_stays_within_saturation(
        e in arb_law(),
        pts in prop::collection::vec(-15e-3f64..15e-3, 5..=20),
    ) {
        prop_assume!(e.validate().is_ok() && e.z_saturation().is_finite());
        let zsat = e.z_saturation();
        let bound = zsat * (1.0 + ZSAT_SLACK);
        let hd = zsat.min(1e-3) / 400.0; // largest step in δ (m)
        let mut sw = e.sweeper(30e-3);
        let (mut d, mut z, mut z_sw) = (0.0f64, 0.0f64, 0.0f64);
        let mut worst = 0.0f64;
        for &p in &pts {
            let v = p - d; // δ̇ (m/s): each leg takes 1 s
            // sub-legs split at δ = 0
            let mut cuts = vec![d];
            if d * p < 0.0 { cuts.push(0.0); }
            cuts.push(p);
            for w in cuts.windows(2) {
                let (a, b) = (w[0], w[1]);
                if a == b { continue; }
                let side = (0.5 * (a + b)).signum();
                let m = ((b - a).abs() / hd).ceil().max(1.0) as usize;
                let dt = (b - a) / v / m as f64; // seconds per step
                let mut rhs = |t: f64, y: &[f64; 1], dy: &mut [f64; 1]| {
                    let mut dd = a + v * t;
                    if dd.abs() < 1e-12 * (b - a).abs() { dd = side * f64::MIN_POSITIVE; }
                    dy[0] = e.z_rate(dd, v, y[0]);
                };
                let mut y = [z];
                for i in 0..m {
                    y = rk4_step(&mut rhs, i as f64 * dt, &y, dt);
                    prop_assert!(y[0].is_finite() && y[0].abs() <= bound, "|z| = {} > z_sat = {}", y[0].abs(), zsat);
                }
                z = y[0];
            }
            z_sw = sw.sweep(d, p, z_sw).z1;
            worst = worst.max((z - z_sw).abs());
            d = p;
        }
        // Time domain and sweeps are two implementations of one law; the
        // difference is RK4's error. Step-halving study (2000 random draws,
        // fixed seed, max over draws of max |z_rk4 − z_sweep| / z_sat at
        // the turning points), steps of min(z_sat, 1 mm)/200, /400, /800:
        //   n < 1:        1.7e-5, 4.1e-6, 2.0e-6  (|z|ⁿ not Lipschitz at z = 0)
        //   1 ≤ n < 1.5:  1.9e-7, 7.3e-8, 1.7e-8
        //   n ≥ 1.5:      1.2e-8, 6.7e-9, 4.8e-9
        // so at /400: 5e-5 for n < 1 and 1e-6 otherwise (≥ 12× margin); a
        // law whose z_rate and sweep disagreed (a sign, a phase) would be off
        // by O(1) of z_sat.
        let tol = if law_exponent(&e) < 1.0 { 5e-5 } else { 1e-6 };
        prop_assert!(worst <= tol * zsat, "max |z_rk4 − z_sweep| = {:e}, z_sat {:e}", worst, zsat);
    }

    /// W(X) ≥ 0 and within the |z| ≤ z_sat band: 0 ≤ W ≤ (1 − α) k · 2X · 2z_sat.
    #[test]
    fn energy_is_nonnegative_and_bounded(
        e in arb_law(),
        xs in prop::collection::vec(0.5e-3f64..12e-3, 3),
    ) {
        prop_assume!(e.validate().is_ok() && e.z_saturation().is_finite());
        for &x in &xs {
            let w = energy_per_cycle(&e, x, 2.0 * PI);
            prop_assert!(w.is_ok(), "X {}: {:?}", x, w);
            let w = w.unwrap();
            prop_assert!(w >= 0.0, "X {}: W = {}", x, w);
            // the loop lies in the band |z| ≤ z_sat over −X ≤ δ ≤ X; slack as for |z|
            let cap = e.hysteretic_stiffness() * 4.0 * x * e.z_saturation() * (1.0 + ZSAT_SLACK);
            prop_assert!(w <= cap, "X {}: W = {} above the band bound {}", x, w, cap);
        }
    }
}

// ---------------------------------------------------------------------------
// 6. Bouc–Wen n = 1, closed-form branches
// ---------------------------------------------------------------------------

/// Exact monotone sweep of Bouc–Wen with n = 1 from (d0, z0) to d1.
/// Returns (z1, ∫_{d0}^{d1} z dδ).
///
/// While z keeps its sign σ and δ its direction, ψ = γ + β·sgn(δ̇)·σ is
/// constant and dz/dδ = A − ψ|z| = A − κ z with κ = σψ, a linear ODE in δ:
///
///   z(δ) = A/κ + (z0 − A/κ) e^{−κ(δ−δ0)},
///   ∫_{δ0}^{δ} z = (A/κ)(δ−δ0) + (z0 − A/κ)(1 − e^{−κ(δ−δ0)})/κ
///
/// (κ = 0: z = z0 + A(δ−δ0)). Moving towards z = 0 (sgn δ̇ ≠ σ), z reaches 0
/// where e^{−κ(δ*−δ0)} = A/(A − κ z0), and the rest of the path starts from
/// z = 0 with σ = sgn δ̇.
fn bw1_exact_sweep(e: &BoucWen, d0: f64, d1: f64, z0: f64) -> (f64, f64) {
    assert_eq!(e.n, 1.0);
    let a = e.a;
    let dir = if d1 >= d0 { 1.0 } else { -1.0 };
    let piece = |z0: f64, sigma: f64, dd: f64| -> (f64, f64) {
        let kappa = sigma * (e.gamma + e.beta * dir * sigma);
        if kappa == 0.0 {
            return (z0 + a * dd, z0 * dd + 0.5 * a * dd * dd);
        }
        let zinf = a / kappa;
        let em1 = (-kappa * dd).exp_m1(); // e^{−κ dd} − 1
        (zinf + (z0 - zinf) * (1.0 + em1), zinf * dd - (z0 - zinf) * em1 / kappa)
    };
    let sigma = if z0 != 0.0 { z0.signum() } else { dir };
    if sigma != dir {
        // towards z = 0: where is it reached?
        let kappa = sigma * (e.gamma - e.beta); // ψ = γ − β on unloading
        let q = a - kappa * z0; // = A − ψ|z0| > 0 for an admissible law
        assert!(q > 0.0);
        let to_zero = if kappa == 0.0 { -z0 / a } else { -(a / q).ln() / kappa };
        assert!(to_zero * dir >= 0.0);
        if to_zero.abs() < (d1 - d0).abs() {
            let (_, i1) = piece(z0, sigma, to_zero);
            let (z2, i2) = piece(0.0, dir, (d1 - d0) - to_zero);
            return (z2, i1 + i2);
        }
    }
    piece(z0, sigma, d1 - d0)
}

/// Steady (z_top, ∮ z dδ) at amplitude X by iterating the exact half-cycle
/// maps from the virgin loading curve until the reversal value repeats.
fn bw1_exact_loop(e: &BoucWen, x: f64) -> (f64, f64) {
    let (mut z_top, _) = bw1_exact_sweep(e, 0.0, x, 0.0);
    for _ in 0..100_000 {
        let (z_bot, i_down) = bw1_exact_sweep(e, x, -x, z_top);
        let (z_new, i_up) = bw1_exact_sweep(e, -x, x, z_bot);
        // converged to round-off (the map contracts; 1e-15 of X is a few
        // ulps of z): this cycle closes, its ∮ z dδ is the steady one
        if (z_new - z_top).abs() <= 1e-15 * x {
            return (z_top, i_down + i_up);
        }
        z_top = z_new;
    }
    panic!("exact cycle map did not converge at X = {x}");
}

#[test]
fn bw1_exact_branch_solution_is_exact() {
    // The closed form itself against a fine RK4 of dz/dδ = A − ψ|z| in δ
    // (one leg each way), so that the oracle below rests on checked algebra:
    // 20 000 steps over ≤ 24 mm is h = 1.2 µm, h·ψ ≤ 1e-3, RK4 error
    // ~ (hψ)⁴ per unit ≪ 1e-12 relative; 1e-10 leaves room for the kinks at
    // z = 0 (one per leg, O(h²)·ψ|Δz| ≈ 1e-12·z).
    let e = BoucWen { n: 1.0, a: 1.3, beta: 420.0, gamma: -60.0, ..Default::default() };
    for (d0, d1, z0) in [(0.0, 4e-3, 0.0), (5e-3, -5e-3, 2.5e-3), (-12e-3, 12e-3, -3.5e-3), (1e-3, -0.5e-3, 1e-3)] {
        let (z_exact, i_exact) = bw1_exact_sweep(&e, d0, d1, z0);
        let m = 20_000;
        let h = (d1 - d0) / m as f64;
        let dir = (d1 - d0).signum();
        let mut rhs = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
            let psi = e.gamma + e.beta * dir * y[0].signum();
            dy[0] = e.a - y[0].abs() * psi;
            dy[1] = y[0];
        };
        let mut y = [z0, 0.0];
        for i in 0..m {
            y = rk4_step(&mut rhs, d0 + i as f64 * h, &y, h);
        }
        let zs = 1.3 / 360.0;
        assert!((y[0] - z_exact).abs() <= 1e-10 * zs, "{d0} {d1} {z0}: z {} vs {z_exact}", y[0]);
        assert!((y[1] - i_exact).abs() <= 1e-10 * zs * (d1 - d0).abs(), "{d0} {d1} {z0}: ∫ {} vs {i_exact}", y[1]);
    }
}

#[test]
fn bw1_steady_loops_match_closed_form_at_paper_amplitudes() {
    // Parameter sets not used by energy.rs's own test: A ≠ 1, γ < 0, ψ on
    // unloading > 0, and β = γ (ψ on unloading = 0, linear unloading branch).
    let sets = [
        BoucWen { n: 1.0, a: 1.3, beta: 420.0, gamma: -60.0, k: 2e5, alpha: 0.1, b: 0.0 },
        BoucWen { n: 1.0, a: 1.0, beta: 90.0, gamma: 410.0, k: 150e3, alpha: 0.3, b: 0.0 },
        BoucWen { n: 1.0, a: 0.8, beta: 200.0, gamma: 200.0, k: 5e4, alpha: 0.0, b: 0.0 },
        BoucWen { n: 1.0, a: 1.0, beta: 1500.0, gamma: 500.0, k: 1e6, alpha: 0.5, b: 0.0 },
    ];
    let xs = paper_amplitudes();
    let mut worst = 0.0f64;
    for e in sets {
        e.validate().unwrap();
        let cycles = steady_cycles(&e, &xs).unwrap();
        for (c, &x) in cycles.iter().zip(&xs) {
            let (z_top, exact) = bw1_exact_loop(&e, x);
            let r = rel(c.loop_integral, exact);
            worst = worst.max(r);
            // 1e-6 relative: the library's stated accuracy (energy.rs docs);
            // the oracle is exact to round-off (≈1e-15).
            assert!(r <= 1e-6, "{e:?} X {x}: steady_cycles {} vs exact {exact} (rel {r:.2e})", c.loop_integral);
            // the reversal value too (1e-6 of z_u, same claim)
            assert!((z_top - c.z_top).abs() <= 1e-6 * e.z_saturation(), "X {x}: z_top {} vs {z_top}", c.z_top);
        }
    }
    println!("bw n=1 closed form: worst relative deviation of steady_cycles {worst:.2e}");
}
