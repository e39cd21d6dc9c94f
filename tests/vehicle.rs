//! Integration tests of the 7-DOF rail-vehicle model (docs/model.md §3–6).
//!
//! 1. Linear vehicle on a generated ORE B176 track: Welch PSDs of y_C, θ_C
//!    and F_7 against the analytic frequency response of the 7-DOF system.
//! 2. Energy balance over a ride: work_in = dissipated + stored_change
//!    (linear and bilinear).
//! 3. Halving the integration tolerances barely moves σ(y_C), σ(F_7)
//!    (linear and Bouc–Wen).
//! 4. Identical rails give no roll (linear and Bouc–Wen; and, separately,
//!    the two laws that switch regimes at events: bilinear and gbw).
//! 5. gbw with the bw-mapped β⃗ equals bw in time, to the integration
//!    tolerance, on a ride that stays in the six phases of docs/model.md §1.
//! 6. Vertical momentum: Σ m ẏ changes by −∫ (F₅ + … + F₈) dt.
//! 7. A degrading, pinching bwbn element: the energy balance, ε against
//!    ∫ (1 − α) k z dδ, no roll on identical rails; without degradation it
//!    rides as Bouc–Wen.
//!
//! Rides are 40–620 s (not an hour); the whole file runs in a few seconds
//! in release mode. Every tolerance is stated and justified where it is used.

use hysfit::hysteresis::{Bilinear, BoucWen, BoucWenBaberNoori, Element, GeneralizedBoucWen, Hysteresis, Linear};
use hysfit::signal::welch::{welch, Psd};
use hysfit::track::generate::spatial_filter;
use hysfit::track::{OreB176, Profile, SpeedProfile};
use hysfit::vehicle::excitation::TrackExcitation;
use hysfit::vehicle::model::simulate;
use hysfit::vehicle::{Excitation, Sample, SimOptions, SimSummary, Vehicle, VehicleParams};
use nalgebra::{Complex, DMatrix};
use std::f64::consts::PI;

/// Constant ride speed (m/s): the paper's cruise speed (Fig. 29b).
const V: f64 = 25.0;
/// Output rate of every ride except where stated (Hz): the default.
const FS: f64 = 100.0;
/// Group A (body–bogie) and group B (bogie–wheel) linear parameters
/// (docs/model.md §3): k (N/m), b (N s/m).
const KA: f64 = 150e3;
const BA: f64 = 10e3;
const KB: f64 = 1e6;
const BB: f64 = 5e3;

// ---------------------------------------------------------------------------
// vehicles, tracks, rides
// ---------------------------------------------------------------------------

fn vehicle_of(a: Element, b: Element) -> Vehicle {
    Vehicle { params: VehicleParams::default(), elements: std::array::from_fn(|i| if i < 4 { a.clone() } else { b.clone() }) }
}

fn linear_vehicle() -> Vehicle {
    vehicle_of(Element::Linear(Linear { k: KA, b: BA }), Element::Linear(Linear { k: KB, b: BB }))
}

/// Bouc–Wen with n = 1, β = γ = 250 m⁻¹ (z_u = 1/(β+γ) = 2 mm), α = 0.2,
/// A = 1, the group's k and viscous b.
fn bw_law(k: f64, b: f64) -> BoucWen {
    BoucWen { k, alpha: 0.2, n: 1.0, beta: 250.0, gamma: 250.0, a: 1.0, b }
}

fn bw_vehicle() -> Vehicle {
    vehicle_of(Element::Bw(bw_law(KA, BA)), Element::Bw(bw_law(KB, BB)))
}

/// gbw with the β⃗ that equals bw in the six phases (docs/model.md §1):
/// β⃗ = [β+γ, −γ, γ, 0, 0, 0], c = 1, same k, α, n, A, b.
fn gbw_as_bw(w: &BoucWen) -> GeneralizedBoucWen {
    GeneralizedBoucWen {
        k: w.k,
        alpha: w.alpha,
        n: w.n,
        c: 1.0,
        beta_vec: [w.beta + w.gamma, -w.gamma, w.gamma, 0.0, 0.0, 0.0],
        a: w.a,
        b: w.b,
    }
}

/// Bilinear with x_y = 3.6 mm, α = 0.5.
fn bilinear_law(k: f64, b: f64) -> Bilinear {
    Bilinear { k, alpha: 0.5, x_y: 3.6e-3, b }
}

/// A good-track ORE B176 profile (ds = 0.1 m) covering a ride of
/// `duration` s at V, rear wheelset included.
fn track(duration: f64, seed: u64) -> Profile {
    let l = VehicleParams::default().wheelbase();
    spatial_filter(&OreB176::good(), -l - 2.0, V * duration + 2.0, 0.1, seed).expect("track profile")
}

fn ride_on<E: Excitation>(v: &Vehicle, ex: &mut E, duration: f64, opts: &SimOptions) -> (Vec<Sample>, SimSummary) {
    let mut out = Vec::new();
    let summary = simulate(v, ex, duration, opts, &mut |s: &Sample| out.push(s.clone())).expect("ride");
    (out, summary)
}

/// A ride at constant speed V over `profile`.
fn ride(v: &Vehicle, profile: &Profile, duration: f64, opts: &SimOptions) -> (Vec<Sample>, SimSummary) {
    let mut ex = TrackExcitation::new(profile, SpeedProfile::constant(V), v.params.wheelbase(), duration).expect("excitation");
    ride_on(v, &mut ex, duration, opts)
}

fn std_dev(x: &[f64]) -> f64 {
    let n = x.len() as f64;
    let m = x.iter().sum::<f64>() / n;
    (x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / n).sqrt()
}

fn max_abs(x: impl Iterator<Item = f64>) -> f64 {
    x.fold(0.0, |m, v| m.max(v.abs()))
}

/// Two rides of the same samples on one channel: σ of each past `skip`
/// samples, and the largest difference of the histories.
fn sigmas_and_max_diff(a: &[Sample], b: &[Sample], skip: usize, get: fn(&Sample) -> f64) -> (f64, f64, f64) {
    assert_eq!(a.len(), b.len());
    let dmax = max_abs(a.iter().zip(b).map(|(x, y)| get(x) - get(y)));
    (std_dev(&series(&a[skip..], get)), std_dev(&series(&b[skip..], get)), dmax)
}

fn series(r: &[Sample], f: impl Fn(&Sample) -> f64) -> Vec<f64> {
    r.iter().map(f).collect()
}

// ---------------------------------------------------------------------------
// 1. PSDs of the linear vehicle against the analytic frequency response
// ---------------------------------------------------------------------------

/// The linear 7-DOF system in the frequency domain:
/// (−ω² M + iω C + K) Q = (B_k + iω B_c) U, K = D_qᵀ diag(k) D_q,
/// C = D_qᵀ diag(b) D_q, and, since δ₅…δ₈ contain −u (D_u = −E with
/// E[4+j][j] = 1), B_k = D_qᵀ diag(k) E, B_c = D_qᵀ diag(b) E.
struct Linear7 {
    m: [f64; 7],
    kq: DMatrix<f64>,
    cq: DMatrix<f64>,
    dq: [[f64; 7]; 8],
    k: [f64; 8],
    b: [f64; 8],
    /// Front-to-rear delay L / v (s).
    tau: f64,
    speed: f64,
}

impl Linear7 {
    fn new(v: &Vehicle, speed: f64) -> Self {
        let dq = v.d_q();
        let mut k = [0.0; 8];
        let mut b = [0.0; 8];
        for (i, e) in v.elements.iter().enumerate() {
            match e {
                Element::Linear(l) => {
                    k[i] = l.k;
                    b[i] = l.b;
                }
                other => panic!("element {} is not linear: {other:?}", i + 1),
            }
        }
        let d = DMatrix::from_fn(8, 7, |i, j| dq[i][j]);
        let kd = DMatrix::from_fn(8, 8, |i, j| if i == j { k[i] } else { 0.0 });
        let bd = DMatrix::from_fn(8, 8, |i, j| if i == j { b[i] } else { 0.0 });
        let kq = d.transpose() * &kd * &d;
        let cq = d.transpose() * &bd * &d;
        Linear7 { m: v.params.mass_diagonal(), kq, cq, dq, k, b, tau: v.params.wheelbase() / speed, speed }
    }

    /// H(ω) = (−ω² M + iω C + K)⁻¹ (B_k + iω B_c): 7 × 4, inputs in the
    /// order of `Excitation` (RL, RR, FL, FR).
    fn h(&self, w: f64) -> DMatrix<Complex<f64>> {
        let a = DMatrix::from_fn(7, 7, |r, c| {
            let mass = if r == c { self.m[r] } else { 0.0 };
            Complex::new(self.kq[(r, c)] - w * w * mass, w * self.cq[(r, c)])
        });
        let rhs = DMatrix::from_fn(7, 4, |r, j| self.dq[4 + j][r] * Complex::new(self.k[4 + j], w * self.b[4 + j]));
        a.lu().solve(&rhs).expect("dynamic stiffness matrix is regular for ω > 0")
    }

    /// One-sided time-domain PSD of one rail at speed v (m²/Hz):
    /// u(t) = U(v t), so S_t(f) df = S(Ω) dΩ with Ω = 2π f / v, i.e.
    /// S_t(f) = S(2π f / v) · 2π / v (S in m²/(rad/m), docs/model.md §4).
    fn rail_psd(&self, f: f64) -> f64 {
        OreB176::good().psd(2.0 * PI * f / self.speed) * 2.0 * PI / self.speed
    }

    /// Analytic one-sided PSDs at f (Hz) of [y_C (m²/Hz), θ_C (rad²/Hz),
    /// F_7 (N²/Hz)]: the rails are independent, each feeds its front wheel
    /// and, τ later, its rear wheel: H_rail = H_front + H_rear e^{−iωτ};
    /// S_out = Σ_rails |H_out,rail|² S_t.
    fn psd(&self, f: f64) -> [f64; 3] {
        let w = 2.0 * PI * f;
        let h = self.h(w);
        let delay = Complex::new(0.0, -w * self.tau).exp();
        let st = self.rail_psd(f);
        let mut out = [0.0; 3];
        // (front column, rear column, does u_front enter δ₇ = y₂ + c₂φ₂ − u_FL?)
        for (front, rear, in_delta7) in [(2usize, 0usize, true), (3, 1, false)] {
            let hq: Vec<Complex<f64>> = (0..7).map(|r| h[(r, front)] + h[(r, rear)] * delay).collect();
            let mut d7: Complex<f64> = (0..7).map(|r| hq[r] * self.dq[6][r]).sum();
            if in_delta7 {
                d7 -= Complex::new(1.0, 0.0);
            }
            // F_7 = k δ₇ + b δ̇₇ → (k + iωb) δ₇
            let f7 = d7 * Complex::new(self.k[6], w * self.b[6]);
            out[0] += hq[0].norm_sqr() * st;
            out[1] += hq[1].norm_sqr() * st;
            out[2] += f7.norm_sqr() * st;
        }
        out
    }
}

/// Octave bands from 0.3 Hz, the last one cut at 15 Hz.
const BANDS: [f64; 7] = [0.3, 0.6, 1.2, 2.4, 4.8, 9.6, 15.0];

/// Band mean of a Welch PSD over the ratio of the band mean of `analytic` on
/// the same bins, per band. `gain(f)` divides the estimate first (the
/// response of a prewhitening filter; 1 for none).
fn band_ratios(psd: &Psd, analytic: &dyn Fn(f64) -> f64, gain: &dyn Fn(f64) -> f64, bands: &[f64]) -> Vec<f64> {
    bands
        .windows(2)
        .map(|b| {
            let (mut sim, mut ana) = (0.0, 0.0);
            for (f, d) in psd.freq.iter().zip(&psd.density) {
                if *f >= b[0] && *f < b[1] {
                    sim += d / gain(*f);
                    ana += analytic(*f);
                }
            }
            assert!(ana > 0.0, "empty band {b:?}");
            sim / ana
        })
        .collect()
}

/// Average of Welch PSDs computed on equal-length series (same bins).
fn mean_psd(psds: &[Psd]) -> Psd {
    let n = psds.len() as f64;
    let mut density = vec![0.0; psds[0].density.len()];
    for p in psds {
        assert_eq!(p.freq, psds[0].freq, "Welch bins differ between rides");
        for (a, d) in density.iter_mut().zip(&p.density) {
            *a += d / n;
        }
    }
    Psd { freq: psds[0].freq.clone(), density }
}

/// Second difference x[k+2] − 2x[k+1] + x[k]: a prewhitening filter whose
/// power response is |1 − e^{−iωΔt}|⁴ = (2 sin(ωΔt/2))⁴, exactly, on the
/// sampled series.
fn second_difference(x: &[f64]) -> Vec<f64> {
    x.windows(3).map(|w| w[2] - 2.0 * w[1] + w[0]).collect()
}

fn second_difference_gain(f: f64) -> f64 {
    (2.0 * (PI * f / FS).sin()).powi(4)
}

#[test]
fn linear_vehicle_psds_match_the_analytic_frequency_response() {
    // Four independent 620 s rides at 25 m/s (seeds 1–4), the first 20 s
    // dropped: the slowest mode (body bounce, ~1 Hz, ζ ≈ 0.2) forgets the
    // start from rest within ~1 s, so 20 s is ample.
    //
    // Tolerance ±20 % on octave-band means (0.3–15 Hz). Scatter: a Welch
    // band mean has relative standard error ≈ 1/√(B T) (times ~1.2 for the
    // Hamming window and 50 % overlap); the worst band (0.3–0.6 Hz, B =
    // 0.3 Hz) over T = 4 × 600 s gives ≈ 4.5 %, so ±20 % is > 4σ, and the
    // higher bands are tighter still (measured: all bands within 0.92–1.05).
    // Bias: the Welch resolution (segment 133 s, ≈ 0.01 Hz) is far below the
    // band widths and the half-power widths of the resonances (≥ 0.3 Hz),
    // so smoothing bias is < 1 %.
    //
    // What this can and cannot see: the analytic side takes D_q, the masses
    // and the element k, b from the same `Vehicle`, so it checks the
    // time-domain side (assembly of M q̈ = −D_qᵀF, the input terms −u and
    // −u̇, the rear delay, the integration, sampling) and the PSD
    // conversion, not the D_q table itself (`d_q_matches_the_model_table`
    // does). Computed on the analytic side: dropping the rear delay moves
    // bands by ×0.3–×8.7, a factor 2 in b₇ moves F_7 by ~20 %; but flipping
    // the sign of the delay or swapping a₁, a₂ moves no band by more than
    // 8 %, below this test's resolution, so the delay's direction is checked
    // exactly on the inputs instead (u_RL(t) = u_FL(t − L/v)).
    let v = linear_vehicle();
    let lin = Linear7::new(&v, V);
    let (dur, skip) = (620.0, (20.0 * FS) as usize);
    let mut ch: [Vec<Psd>; 6] = Default::default();
    // L / v = 24.5 m / 25 m/s = 0.98 s = 98 samples at 100 Hz exactly
    let lag = (v.params.wheelbase() / V * FS).round() as usize;
    assert!((lag as f64 - v.params.wheelbase() / V * FS).abs() < 1e-9);
    for seed in 1..=4u64 {
        let p = track(dur, seed);
        let (r, _) = ride(&v, &p, dur, &SimOptions { rate_hz: FS, ..Default::default() });
        // The rear wheels see the front wheels' rails L/v later: exact up to
        // the rounding of s(t) − L against s(t − L/v) (~1e-12 m of s, times
        // a slope ≤ 1e-2: ~1e-14 m); bound 1e-12 m.
        for k in lag..r.len() {
            for (rear, front) in [(0usize, 2usize), (1, 3)] {
                let d = (r[k].u[rear] - r[k - lag].u[front]).abs();
                assert!(d <= 1e-12, "seed {seed}: u[{rear}](t = {}) − u[{front}](t − L/v) = {d} m", r[k].t);
            }
        }
        let r = &r[skip..];
        let y = series(r, |s| s.q[0]);
        let th = series(r, |s| s.q[1]);
        ch[0].push(welch(&series(r, |s| s.u[2]), FS).unwrap());
        ch[1].push(welch(&series(r, |s| s.force[6]), FS).unwrap());
        ch[2].push(welch(&y, FS).unwrap());
        ch[3].push(welch(&th, FS).unwrap());
        ch[4].push(welch(&second_difference(&y), FS).unwrap());
        ch[5].push(welch(&second_difference(&th), FS).unwrap());
    }
    let psd: Vec<Psd> = ch.iter().map(|c| mean_psd(c)).collect();
    let one = |_: f64| 1.0;
    let rail = |f: f64| lin.rail_psd(f);
    let f7 = |f: f64| lin.psd(f)[2];
    let yc = |f: f64| lin.psd(f)[0];
    let thc = |f: f64| lin.psd(f)[1];
    // (channel, its simulated PSD, the analytic PSD, the gain of the series'
    // prewhitening, the band edges checked)
    type Check<'a> = (&'a str, &'a Psd, &'a dyn Fn(f64) -> f64, &'a dyn Fn(f64) -> f64, &'a [f64]);
    let checks: [Check; 6] = [
        // The input itself: checks the S(Ω)·2π/v conversion (and the
        // generator) before the vehicle is blamed for anything.
        ("u_front_left", &psd[0], &rail, &one, &BANDS),
        ("F_7", &psd[1], &f7, &one, &BANDS),
        // y_C and θ_C fall by 10⁷–10¹⁰ from their ~1 Hz peaks to 10–15 Hz,
        // beyond the Hamming window's sidelobe floor: above ~5 Hz the raw
        // estimate is leakage from the peaks (measured: 1.2× at 5–10 Hz,
        // 150× at 10–15 Hz for y_C), whatever the model. So the raw
        // estimate is checked up to 4.8 Hz, and the whole band on the
        // prewhitened (second-differenced) series divided by the filter's
        // exact power response.
        ("y_C raw", &psd[2], &yc, &one, &BANDS[..5]),
        ("theta_C raw", &psd[3], &thc, &one, &BANDS[..5]),
        ("y_C prewhitened", &psd[4], &yc, &second_difference_gain, &BANDS),
        ("theta_C prewhitened", &psd[5], &thc, &second_difference_gain, &BANDS),
    ];
    let mut failures = Vec::new();
    for (name, p, ana, gain, bands) in checks {
        let ratios = band_ratios(p, ana, gain, bands);
        eprintln!("PSD simulated/analytic, octave bands from 0.3 Hz, {name}: {ratios:.3?}");
        for (b, q) in ratios.iter().enumerate() {
            if !(0.8..=1.2).contains(q) {
                failures.push(format!("{name} band {}–{} Hz: ratio {q:.3}", bands[b], bands[b + 1]));
            }
        }
    }
    assert!(failures.is_empty(), "PSD bands outside ±20 %: {failures:?}");
}

// ---------------------------------------------------------------------------
// 2. energy balance
// ---------------------------------------------------------------------------

#[test]
fn energy_balance_closes_over_a_ride() {
    // The simulator carries the two power integrals in its ODE state
    // (work_in = ∫ −Σ_B F_i u̇_i dt, dissipated = ∫ Σ [b δ̇² + (1−α)k z(δ̇ − ż)] dt),
    // integrated with the same DOPRI5 steps as q, q̇, z, while stored_change
    // is ½ q̇ᵀMq̇ + Σ [½αkδ² + ½(1−α)kz²] now minus at t = 0, computed from
    // the state. In exact arithmetic work_in = dissipated + stored_change;
    // what remains is integration error (measured ≤ 5e-5 of work_in). The
    // 1 % bound is the brief's; a wrong sign of the input power, a missing
    // b δ̇² or hysteretic term, or a wrong factor in the stored energy
    // breaks it by far more (over 300 s the stored energy is < 1 % of the
    // work, so the balance is essentially work_in = dissipated).
    let dur = 300.0;
    let p = track(dur, 11);
    let cases = [
        ("linear", linear_vehicle()),
        // b = 0 (as in the paper's runs): all dissipation is hysteretic,
        // (1−α)k z (δ̇ − ż), so that term is what the balance tests here.
        (
            "bilinear x_y 3.6 mm alpha 0.5",
            vehicle_of(Element::Bilinear(bilinear_law(KA, 0.0)), Element::Bilinear(bilinear_law(KB, 0.0))),
        ),
    ];
    for (name, v) in cases {
        let (r, summary) = ride(&v, &p, dur, &SimOptions::default());
        let last = r.last().unwrap();
        let imbalance = last.work_in - last.dissipated - last.stored_change;
        eprintln!(
            "energy {name}: work_in {:.4e} J, dissipated {:.4e} J, stored_change {:.4e} J, imbalance/work_in {:.2e}, events {}",
            last.work_in,
            last.dissipated,
            last.stored_change,
            imbalance / last.work_in,
            summary.stats.events
        );
        assert!(last.work_in > 1e3, "{name}: the ride does work ({} J)", last.work_in);
        assert!(last.dissipated > 0.0, "{name}: dissipation {}", last.dissipated);
        assert!(imbalance.abs() <= 1e-2 * last.work_in, "{name}: work_in − dissipated − stored_change = {imbalance} J");
        if name.starts_with("bilinear") {
            // the hysteretic path is exercised: yield events, z at ±x_y
            assert!(summary.stats.events > 100, "{name}: {} events", summary.stats.events);
            for i in [0usize, 4] {
                let zmax = max_abs(r.iter().map(|s| s.z[i]));
                assert!(zmax >= 3.6e-3 * (1.0 - 1e-9), "{name}: element {} never yields (max |z| = {zmax})", i + 1);
            }
        }
    }
}

// ---------------------------------------------------------------------------
// 3. convergence in the tolerances
// ---------------------------------------------------------------------------

#[test]
fn halving_the_tolerances_barely_changes_the_statistics() {
    // Same track and seed, defaults (rtol 1e-5, atol 1e-7 m) against both
    // halved. For a stable, dissipative system the global error is of the
    // order of the tolerances times a modest factor (the histories differ by
    // 1e-4–1e-2 of σ, measured), so σ moves by ~1e-5 relative (measured);
    // the bound 0.5 % is the brief's and catches a solver whose answer
    // depends on its tolerance (broken error control, a step limit that
    // masks it, missed events). The histories must also agree within 5 % of
    // σ at every sample (measured ≤ 0.8 %).
    let dur = 300.0;
    let skip = (20.0 * FS) as usize;
    let p = track(dur, 11);
    let base = SimOptions::default();
    let half = SimOptions { rtol: 0.5 * base.rtol, atol_m: 0.5 * base.atol_m, ..base.clone() };
    for (name, v) in [("linear", linear_vehicle()), ("bw", bw_vehicle())] {
        let (a, _) = ride(&v, &p, dur, &base);
        let (b, _) = ride(&v, &p, dur, &half);
        assert_eq!(a.len(), b.len());
        for (ch, get) in [("y_C", (|s: &Sample| s.q[0]) as fn(&Sample) -> f64), ("F_7", |s: &Sample| s.force[6])] {
            let (sa, sb, dmax) = sigmas_and_max_diff(&a, &b, skip, get);
            eprintln!("tolerance halving {name} {ch}: sigma {sa:.6e} -> {sb:.6e} (rel {:.2e}), max |diff|/sigma {:.2e}", sb / sa - 1.0, dmax / sa);
            assert!((sb / sa - 1.0).abs() < 5e-3, "{name} {ch}: σ {sa} vs {sb}");
            assert!(dmax < 0.05 * sa, "{name} {ch}: histories differ by {dmax} (σ {sa})");
        }
    }
}

/// The bilinear law's unloading (a yielding element's δ̇ turning) is not a
/// located event: ż is continuous there, and the yielding regime's ż is
/// the law itself on both sides of the turn (`Hysteresis::settle`). Only
/// the yields are located. Against a tight reference (rtol 1e-9, atol
/// 1e-11 m, the same law and track) the default ride must keep σ of y_C
/// and of the primary force F_5 within 1e-4 and every sample within
/// 0.2 % of σ (measured 5.7e-6 and 9.7e-7, 1.1e-4 and 2.5e-4 of σ: the
/// bounds leave 8–100 times that). With the unloading located as an
/// event (before session 21) the same measures were 1.6e-9 and 1.3e-8,
/// 4.6e-7 and 6.5e-7 of σ: the unlocated turn costs accuracy, as the smooth
/// laws' reversals do, for half the events (docs/decisions.md, session 21). The events must
/// be the yields alone: each yield is followed by one unloading, so
/// locating both would double them, and the reference's count (whose
/// steps are ~10× shorter) must agree within 2 %.
#[test]
fn bilinear_unloading_needs_no_event_and_matches_a_tight_reference() {
    let dur = 120.0;
    let skip = (20.0 * FS) as usize;
    let p = track(dur, 11);
    let v = vehicle_of(Element::Bilinear(bilinear_law(KA, BA)), Element::Bilinear(bilinear_law(KB, BB)));
    let base = SimOptions::default();
    let tight = SimOptions { rtol: 1e-9, atol_m: 1e-11, ..base.clone() };
    let (a, sa_) = ride(&v, &p, dur, &base);
    let (b, sb_) = ride(&v, &p, dur, &tight);
    assert_eq!(a.len(), b.len());
    // yields: an element's z reaching ±x_y from inside, sample by sample
    // (a lower bound: two yields between samples count once)
    let yields = (0..8)
        .map(|i| b.windows(2).filter(|w| w[0].z[i].abs() < 3.6e-3 * (1.0 - 1e-9) && w[1].z[i].abs() >= 3.6e-3 * (1.0 - 1e-9)).count())
        .sum::<usize>() as f64;
    let (ea, eb) = (sa_.stats.events as f64, sb_.stats.events as f64);
    eprintln!("bilinear events: default {ea}, tight {eb}, yields seen in the samples {yields}; steps {} / {}", sa_.stats.accepted, sb_.stats.accepted);
    for (ch, get) in [("y_C", (|s: &Sample| s.q[0]) as fn(&Sample) -> f64), ("F_5", |s: &Sample| s.force[4])] {
        let (sa, sb, dmax) = sigmas_and_max_diff(&a, &b, skip, get);
        eprintln!("bilinear vs tight {ch}: sigma {sa:.6e} vs {sb:.6e} (rel {:.2e}), max |diff|/sigma {:.2e}", sa / sb - 1.0, dmax / sb);
        assert!((sa / sb - 1.0).abs() < 1e-4, "{ch}: σ {sa} vs the reference's {sb}");
        assert!(dmax < 2e-3 * sb, "{ch}: histories differ by {dmax} (σ {sb})");
    }
    assert!(yields > 50.0, "the ride must yield ({yields} yields)");
    assert!((ea / eb - 1.0).abs() < 0.02, "events {ea} vs the reference's {eb}");
    assert!(eb >= yields && eb < 1.5 * yields, "the reference locates {eb} events for {yields} yields: the unloading is located too");
}

/// A looser tolerance on z (`atol_z_factor`) is the documented trade of
/// docs/decisions.md: on the calibrated shape (n = 0.3, β = 3.58, γ = 0.1
/// m⁻ⁿ, the one-hour ride's z = 0 cusp) a factor 10 must save steps (the
/// one-hour ride: 28–37 %; this 300 s ride at 25 m/s: 24 % measured, bound
/// 15 %) and keep σ within the 0.5 % of the tolerance-halving test
/// (measured 4·10⁻⁴ for y_C, 7·10⁻⁴ for F_7). The factor applies to an
/// integrated z: the rides integrate it (`master_curves: false`).
#[test]
fn a_looser_z_tolerance_saves_steps_and_keeps_the_statistics() {
    let dur = 300.0;
    let skip = (20.0 * FS) as usize;
    let p = track(dur, 11);
    let shape = |k: f64, alpha: f64| Element::Bw(BoucWen { k, alpha, n: 0.3, beta: 3.58, gamma: 0.1, a: 1.0, b: 0.0 });
    let v = vehicle_of(shape(2.2e5, 0.01), shape(1.03e6, 0.895));
    let base = SimOptions { master_curves: false, ..Default::default() };
    let loose = SimOptions { atol_z_factor: 10.0, ..base.clone() };
    let (a, sa_run) = ride(&v, &p, dur, &base);
    let (b, sb_run) = ride(&v, &p, dur, &loose);
    let steps = |s: &SimSummary| s.stats.accepted + s.stats.rejected;
    let saved = 1.0 - steps(&sb_run) as f64 / steps(&sa_run) as f64;
    eprintln!("atol_z_factor 10: {} -> {} steps ({:.1} % saved)", steps(&sa_run), steps(&sb_run), 100.0 * saved);
    assert!(saved > 0.15, "{saved}");
    for (ch, get) in [("y_C", (|s: &Sample| s.q[0]) as fn(&Sample) -> f64), ("F_7", |s: &Sample| s.force[6])] {
        let sa = std_dev(&series(&a[skip..], get));
        let sb = std_dev(&series(&b[skip..], get));
        eprintln!("atol_z_factor 10, {ch}: sigma {sa:.6e} -> {sb:.6e} (rel {:.2e})", sb / sa - 1.0);
        assert!((sb / sa - 1.0).abs() < 5e-3, "{ch}: σ {sa} vs {sb}");
    }
    // and the factor is validated like the other tolerances
    let bad = SimOptions { atol_z_factor: 0.0, ..base };
    let err = simulate(&v, &mut TrackExcitation::new(&p, SpeedProfile::constant(V), v.params.wheelbase(), 1.0).unwrap(), 1.0, &bad, &mut |_| {});
    assert!(err.unwrap_err().to_string().contains("atol_z_factor"));
}

// ---------------------------------------------------------------------------
// 4. identical rails: no roll
// ---------------------------------------------------------------------------

/// The profile of `seed` with the left rail copied onto the right one.
fn identical_rails(duration: f64, seed: u64) -> Profile {
    let p = track(duration, seed);
    let (s, u, m) = (p.distances().to_vec(), p.left().to_vec(), p.left_slope().to_vec());
    Profile::new(s, u.clone(), m.clone(), u, m).unwrap()
}

/// Largest roll displacements (c·φ, m) and rates (c·φ̇, m/s) of body and
/// bogies, and the bounce scales max|y_C| (m), max|ẏ_C| (m/s).
fn roll_and_scale(v: &Vehicle, r: &[Sample]) -> (f64, f64, f64, f64) {
    let c1 = v.params.c1_m;
    let roll = max_abs(r.iter().flat_map(|s| [s.q[2], s.q[4], s.q[6]]).map(|x| c1 * x));
    let roll_rate = max_abs(r.iter().flat_map(|s| [s.qd[2], s.qd[4], s.qd[6]]).map(|x| c1 * x));
    (roll, roll_rate, max_abs(r.iter().map(|s| s.q[0])), max_abs(r.iter().map(|s| s.qd[0])))
}

#[test]
fn identical_rails_give_no_roll() {
    // Left = right rail: the vehicle is mirror-symmetric, so roll is not
    // excited at all. Each left/right element pair sees the same u, and with
    // φ = 0 the ±c φ terms of δ vanish exactly, so in this code the pairs
    // stay bitwise equal and the roll is 0. Any other correct evaluation
    // order could leave round-off asymmetry of ~1e-16 of the bounce scale;
    // the roll modes are stable and damped, so it cannot grow. Bound:
    // c·|φ| ≤ 1e-12 max|y_C| and c·|φ̇| ≤ 1e-12 max|ẏ_C| (10⁴ × round-off;
    // a roll coupling in D_q, e.g. a sign error in one ±cφ term, gives roll
    // of the order of the bounce itself).
    let dur = 100.0;
    let p = identical_rails(dur, 3);
    let gbw = |k, b| Element::Gbw(GeneralizedBoucWen { k, b, ..Default::default() });
    // bw and gbw with z off their master curves (the default), bw integrated
    let integrated = SimOptions { master_curves: false, ..Default::default() };
    let cases = [
        ("linear", linear_vehicle(), SimOptions::default()),
        ("bw", bw_vehicle(), SimOptions::default()),
        ("bw integrated", bw_vehicle(), integrated),
        ("gbw", vehicle_of(gbw(KA, BA), gbw(KB, BB)), SimOptions::default()),
    ];
    for (name, v, opts) in cases {
        let (r, _) = ride(&v, &p, dur, &opts);
        let (roll, roll_rate, y, yd) = roll_and_scale(&v, &r);
        eprintln!("identical rails {name}: max c|phi| {roll:.2e} m (max|y_C| {y:.2e} m), max c|phi'| {roll_rate:.2e} m/s (max|y_C'| {yd:.2e} m/s)");
        assert!(y > 1e-3, "{name}: the ride moves the body ({y} m)");
        assert!(roll <= 1e-12 * y, "{name}: roll {roll} m vs bounce {y} m");
        assert!(roll_rate <= 1e-12 * yd, "{name}: roll rate {roll_rate} m/s vs bounce rate {yd} m/s");
    }
}

#[test]
fn identical_rails_give_no_roll_with_event_driven_laws() {
    // As above, for the two laws integrated with located switching events
    // (bilinear: its yields; gbw, its z integrated: δ = 0
    // crossings). Left and right
    // elements of a pair see bitwise equal δ, so their guards cross zero at
    // the same instant and both must switch: their z must stay equal
    // (|z_left − z_right| ≤ 1e-12 x_scale) and the roll must vanish as in the
    // smooth case (same 1e-12 bounds). Viscous b of the group is kept so the
    // roll modes are damped (with b = 0 they are undamped at small amplitude).
    let dur = 100.0;
    let p = identical_rails(dur, 3);
    let cases = [
        ("bilinear", vehicle_of(Element::Bilinear(bilinear_law(KA, BA)), Element::Bilinear(bilinear_law(KB, BB))), 3.6e-3),
        (
            "gbw default shape",
            vehicle_of(
                Element::Gbw(GeneralizedBoucWen { k: KA, b: BA, ..Default::default() }),
                Element::Gbw(GeneralizedBoucWen { k: KB, b: BB, ..Default::default() }),
            ),
            GeneralizedBoucWen { k: KB, b: BB, ..Default::default() }.z_saturation(),
        ),
    ];
    let mut failures = Vec::new();
    // gbw's switches are events only with its z integrated
    let integrated = SimOptions { master_curves: false, ..Default::default() };
    for (name, v, zscale) in cases {
        let (r, summary) = ride(&v, &p, dur, &integrated);
        let (roll, roll_rate, y, yd) = roll_and_scale(&v, &r);
        // first sample at which a left/right pair's z differ: (t, the pair
        // that differs most, its two z)
        let first_split = r.iter().find_map(|s| {
            let (i, j) = [(0usize, 1usize), (2, 3), (4, 5), (6, 7)]
                .into_iter()
                .max_by(|a, b| (s.z[a.0] - s.z[a.1]).abs().total_cmp(&(s.z[b.0] - s.z[b.1]).abs()))
                .unwrap();
            ((s.z[i] - s.z[j]).abs() > 1e-12 * zscale).then(|| (s.t, i + 1, j + 1, s.z[i], s.z[j]))
        });
        let zmax: Vec<f64> = (0..8).map(|i| max_abs(r.iter().map(|s| s.z[i]))).collect();
        eprintln!(
            "identical rails {name}: events {}, max c|phi| {roll:.2e} m (max|y_C| {y:.2e} m), max c|phi'| {roll_rate:.2e} m/s, max|z_i| {zmax:.6?}, first left/right split {first_split:?}",
            summary.stats.events
        );
        assert!(summary.stats.events > 0, "{name}: no events: the test does not exercise switching");
        if roll > 1e-12 * y || roll_rate > 1e-12 * yd || first_split.is_some() {
            failures.push(format!(
                "{name}: roll {roll:.3e} m vs bounce {y:.3e} m, roll rate {roll_rate:.3e} vs {yd:.3e} m/s; first pair split (t, i, j, z_i, z_j) = {first_split:?}; max |z| per element {zmax:.6?}"
            ));
        }
    }
    assert!(failures.is_empty(), "mirror symmetry broken by the event handling: {failures:#?}");
}

// ---------------------------------------------------------------------------
// 5. gbw with the bw-mapped β⃗ equals bw
// ---------------------------------------------------------------------------

/// Four wheel inputs u_j = U e(t) sin(ωt + φ_j), with a half-cosine envelope
/// e(t) from 0 to 1 over `ramp` s: each element's δ becomes a zero-mean,
/// (nearly) sinusoidal cycle of growing then constant amplitude.
struct Sines {
    amp: f64,
    w: f64,
    phase: [f64; 4],
    ramp: f64,
}

impl Excitation for Sines {
    fn inputs(&mut self, t: f64) -> ([f64; 4], [f64; 4]) {
        let (e, ed) = if t < self.ramp {
            let a = PI * t / self.ramp;
            (0.5 * (1.0 - a.cos()), 0.5 * PI / self.ramp * a.sin())
        } else {
            (1.0, 0.0)
        };
        let mut u = [0.0; 4];
        let mut ud = [0.0; 4];
        for j in 0..4 {
            let (s, c) = (self.w * t + self.phase[j]).sin_cos();
            u[j] = self.amp * e * s;
            ud[j] = self.amp * (ed * s + e * self.w * c);
        }
        (u, ud)
    }
    fn speed_distance(&mut self, t: f64) -> (f64, f64) {
        (V, V * t)
    }
}

#[test]
fn gbw_with_bw_vector_equals_bw_in_the_six_phases() {
    // docs/model.md §1: β⃗ = [β+γ, −γ, γ, 0, 0, 0] makes gbw equal bw *within the
    // six phases*. In the two other sign patterns, (δ, δ̇, z) = (+,+,−) and
    // (−,−,+), gbw gives ψ = −(β + 3γ) where bw gives γ − β, so the two
    // laws legitimately differ there. A random-track ride visits those
    // patterns (partial reversals): measured on a 300 s good-track ride,
    // σ(y_C), σ(F_7) differ by 0.7–0.9 % and the histories by up to half a
    // σ, so the identity cannot be tested on a random track. It is tested on
    // rides driven by sines of different phase at each wheel (no two guards
    // cross at the same instant), slowly ramped up: every element then runs
    // zero-mean cycles whose z crosses zero before δ does (for β = γ, n = 1:
    // after a reversal at −X, z reaches 0 after Δδ = |z_rev| < X), so only
    // the six phases occur; the test checks that on the bw run at 1 kHz.
    //
    // gbw is integrated with extra events at δ = 0 (its regime carries
    // sgn δ), so the two runs take different steps and agree only to the
    // integration error, not to round-off. Bound: at rtol 1e-9, atol 1e-11
    // m, max|x_gbw − x_bw| ≤ 10 E + 1e-9 max|x| for x = y_C, F_7, with E the
    // bw run's own error, max|x_bw − x_bw,ref|, against a run at rtol
    // 1e-11, atol 1e-13 m (measured ratio 1.1–1.7). A wrong sign-vector
    // order, phase sign or regime after an event changes ψ by O(β) and z by
    // O(z_u), i.e. F by O(1).
    //
    // The same holds with z read off the master curves (the default): gbw's
    // branches then change regime at δ = 0 without events, and both laws'
    // z agree to the tables' accuracy; the bound is the same.
    let dur = 40.0;
    let rate = 1000.0;
    let bw_v = bw_vehicle();
    let gbw_v = vehicle_of(Element::Gbw(gbw_as_bw(&bw_law(KA, BA))), Element::Gbw(gbw_as_bw(&bw_law(KB, BB))));
    let dq = bw_v.d_q();
    let z_u = 1.0 / 500.0;
    for (f, amp, master) in [(1.5, 8e-3, false), (2.5, 6e-3, false), (1.5, 8e-3, true), (2.5, 6e-3, true)] {
        let tight = SimOptions { rtol: 1e-9, atol_m: 1e-11, rate_hz: rate, master_curves: master, ..Default::default() };
        let reference = SimOptions { rtol: 1e-11, atol_m: 1e-13, ..tight.clone() };
        let sines = || Sines { amp, w: 2.0 * PI * f, phase: [0.0, 0.9, 2.1, 3.4], ramp: 8.0 };
        let (b, _) = ride_on(&bw_v, &mut sines(), dur, &tight);
        let (g, gs) = ride_on(&gbw_v, &mut sines(), dur, &tight);
        let (b_ref, _) = ride_on(&bw_v, &mut sines(), dur, &reference);
        // the bw run stays in the six phases (z ≠ 0, δ ≠ 0)
        let mut ex = sines();
        let mut off_phase = Vec::new();
        for s in &b {
            let (_, ud) = ex.inputs(s.t);
            for i in 0..8 {
                let mut dd: f64 = (0..7).map(|j| dq[i][j] * s.qd[j]).sum();
                if i >= 4 {
                    dd -= ud[i - 4];
                }
                let (sd, sv, sz) = (s.delta[i], dd, s.z[i]);
                if sd != 0.0 && sz != 0.0 && sd.signum() == sv.signum() && sz.signum() == -sd.signum() {
                    off_phase.push((s.t, i + 1));
                }
            }
        }
        assert!(off_phase.is_empty(), "f {f} Hz: the bw ride leaves the six phases at (t, element) {:?}…", &off_phase[..off_phase.len().min(5)]);
        if !master {
            assert!(gs.stats.events > 100, "f {f} Hz: gbw took {} events", gs.stats.events);
        }
        for i in 0..8 {
            let zmax = max_abs(b.iter().map(|s| s.z[i]));
            assert!(zmax > 0.4 * z_u, "f {f} Hz: element {} stays linear (max |z| {zmax})", i + 1);
        }
        for (ch, get) in [("y_C", (|s: &Sample| s.q[0]) as fn(&Sample) -> f64), ("F_7", |s: &Sample| s.force[6])] {
            let scale = max_abs(b.iter().map(get));
            let d = max_abs(b.iter().zip(&g).map(|(x, y)| get(x) - get(y)));
            let e = max_abs(b.iter().zip(&b_ref).map(|(x, y)| get(x) - get(y)));
            let (sb, sg) = (std_dev(&series(&b, get)), std_dev(&series(&g, get)));
            eprintln!(
                "gbw(bw vector) vs bw, f {f} Hz, master curves {master}, {ch}: max|diff|/max {:.2e}, bw error/max {:.2e}, sigma rel {:.2e}, gbw events {}",
                d / scale,
                e / scale,
                sg / sb - 1.0,
                gs.stats.events
            );
            assert!(d <= 10.0 * e + 1e-9 * scale, "f {f} Hz {ch}: gbw and bw differ by {d} (bw's own error {e}, max {scale})");
        }
    }
}

// ---------------------------------------------------------------------------
// 6. vertical momentum balance
// ---------------------------------------------------------------------------

#[test]
fn vertical_momentum_changes_by_the_wheel_forces() {
    // Summing the y_C, y₁, y₂ rows of M q̈ = −D_qᵀ F, the body–bogie forces
    // cancel (+F₁…₄ on the bogies, −F₁…₄ on the body), leaving
    // d/dt (m_C ẏ_C + m₁ẏ₁ + m₂ẏ₂) = −(F₅ + F₆ + F₇ + F₈). Checked in
    // integrated form, P(t_k) − P(0) = −∫₀^{t_k} ΣF_B dt, with Simpson's
    // rule on 1 kHz samples of a 60 s ride solved at rtol 1e-10, atol 1e-12
    // m. Measured: the residual falls with the tolerance (3e-3, 7e-5, 1e-6
    // of max|ΔP| at rtol 1e-6, 1e-8, 1e-10), so at 1e-10 it is integration
    // error plus quadrature, ≤ 4e-6; bound 1e-4 of max|ΔP|. A wrong sign or
    // lever arm in the bounce columns of D_q, or a wrong mass, leaves an
    // O(1) residual.
    let dur = 60.0;
    let rate = 1000.0;
    let h = 1.0 / rate;
    let opts = SimOptions { rtol: 1e-10, atol_m: 1e-12, rate_hz: rate, ..Default::default() };
    let p = track(dur, 11);
    for (name, v) in [("linear", linear_vehicle()), ("bw", bw_vehicle())] {
        let (r, _) = ride(&v, &p, dur, &opts);
        let m = v.params.mass_diagonal();
        let momentum = |s: &Sample| m[0] * s.qd[0] + m[3] * s.qd[3] + m[5] * s.qd[5];
        let wheel_force = |s: &Sample| s.force[4] + s.force[5] + s.force[6] + s.force[7];
        let (mut impulse, mut worst, mut dp_max) = (0.0f64, 0.0f64, 0.0f64);
        let mut k = 0;
        while k + 2 < r.len() {
            impulse += h / 3.0 * (wheel_force(&r[k]) + 4.0 * wheel_force(&r[k + 1]) + wheel_force(&r[k + 2]));
            k += 2;
            let dp = momentum(&r[k]) - momentum(&r[0]);
            worst = worst.max((dp + impulse).abs());
            dp_max = dp_max.max(dp.abs());
        }
        eprintln!("momentum {name}: max |dP + impulse| {worst:.3e} N s, max |dP| {dp_max:.3e} N s, ratio {:.2e}", worst / dp_max);
        assert!(dp_max > 10.0, "{name}: the ride moves the vehicle ({dp_max} N s)");
        assert!(worst <= 1e-4 * dp_max, "{name}: momentum residual {worst} N s vs max |ΔP| {dp_max} N s");
    }
}


// ---------------------------------------------------------------------------
// D_q against docs/model.md §3 (tests 1 and 6 take D_q from the same code)
// ---------------------------------------------------------------------------

#[test]
fn d_q_matches_the_model_table() {
    // docs/model.md §3, δᵢ in terms of q = [y_C, θ_C, φ_C, y₁, φ₁, y₂, φ₂], typed
    // from the table with a₁, a₂, c₁, c₂ as symbols and evaluated at values
    // that are all different (so a swapped lever arm shows). Exact: every
    // entry is ±1, 0 or ± one parameter.
    let params = VehicleParams { a1_m: 11.0, a2_m: 13.0, c1_m: 0.9, c2_m: 1.1, ..VehicleParams::default() };
    let v = Vehicle { params, ..linear_vehicle() };
    let (a1, a2, c1, c2) = (11.0, 13.0, 0.9, 1.1);
    let table: [[f64; 7]; 8] = [
        [1.0, -a1, c1, -1.0, -c1, 0.0, 0.0],  // 1 rear left:   y_C − a₁θ_C + c₁φ_C − y₁ − c₁φ₁
        [1.0, -a1, -c1, -1.0, c1, 0.0, 0.0],  // 2 rear right:  y_C − a₁θ_C − c₁φ_C − y₁ + c₁φ₁
        [1.0, a2, c1, 0.0, 0.0, -1.0, -c1],   // 3 front left:  y_C + a₂θ_C + c₁φ_C − y₂ − c₁φ₂
        [1.0, a2, -c1, 0.0, 0.0, -1.0, c1],   // 4 front right: y_C + a₂θ_C − c₁φ_C − y₂ + c₁φ₂
        [0.0, 0.0, 0.0, 1.0, c2, 0.0, 0.0],   // 5 rear wheel left:   y₁ + c₂φ₁ − u_L(s − L)
        [0.0, 0.0, 0.0, 1.0, -c2, 0.0, 0.0],  // 6 rear wheel right:  y₁ − c₂φ₁ − u_R(s − L)
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, c2],   // 7 front wheel left:  y₂ + c₂φ₂ − u_L(s)
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -c2],  // 8 front wheel right: y₂ − c₂φ₂ − u_R(s)
    ];
    assert_eq!(v.d_q(), table);
    assert_eq!(v.params.wheelbase(), a1 + a2);
}

// ---------------------------------------------------------------------------
// 7. a degrading, pinching element (bwbn, docs/model.md §8)
// ---------------------------------------------------------------------------

/// bwbn on Bouc–Wen's [`bw_law`] with strength and stiffness degradation
/// and pinching. δ_ν = 2·10⁻⁴ /J, δ_η = 10⁻⁴ /J: a group-B element
/// dissipates of the order of 10³ J over 300 s here, so ν and η grow by
/// tenths, enough to change the loops, not enough to empty them.
fn bwbn_law(k: f64, b: f64) -> BoucWenBaberNoori {
    BoucWenBaberNoori {
        bw: bw_law(k, b),
        delta_nu: 2e-4,
        delta_eta: 1e-4,
        zeta_s: 0.5,
        p: 1e-2,
        q: 0.1,
        psi_p: 1e-3,
        lambda: 0.5,
        ..Default::default()
    }
}

#[test]
fn a_degrading_element_closes_the_energy_balance_and_its_eps_is_the_integral() {
    // Element 7 (bogie–wheel, front left) is bwbn, the rest Bouc–Wen. The
    // balance work_in = dissipated + stored_change holds for any ż (the
    // stored ½(1−α)kz² and the dissipated (1−α)kz(δ̇ − ż) are written with
    // the same ż), so with ε in the state it tests that ε feeds z
    // consistently within the error-controlled steps: bound 1 % (the
    // brief's), measured far below. ε itself against the trapezoid
    // ∫ (1 − α) k z dδ over 1 kHz samples, computed apart from the
    // integrator: they agree to the trapezoid's O(Δt²) error on a
    // random-track ride (measured 1.3e-2 relative at 100 Hz, 1e-4 at
    // 1 kHz); bound 1e-3. A wrong
    // factor or sign in ε̇ breaks it by far more. And ε must degrade the
    // element: its force differs from the Bouc–Wen ride's by more than 1 %
    // of its σ.
    let dur = 300.0;
    let p = track(dur, 11);
    let mut v = bw_vehicle();
    let worn = bwbn_law(KB, BB);
    v.elements[6] = Element::Bwbn(worn);
    let fine = SimOptions { rate_hz: 1000.0, ..Default::default() };
    let (r, summary) = ride(&v, &p, dur, &fine);
    let last = r.last().unwrap();
    let imbalance = last.work_in - last.dissipated - last.stored_change;
    let ck = (1.0 - worn.bw.alpha) * worn.bw.k;
    let trapezoid: f64 = r.windows(2).map(|w| ck * 0.5 * (w[0].z[6] + w[1].z[6]) * (w[1].delta[6] - w[0].delta[6])).sum();
    let (healthy, _) = ride(&bw_vehicle(), &p, dur, &fine);
    let sigma = std_dev(&series(&healthy, |s| s.force[6]));
    let change = max_abs(r.iter().zip(&healthy).map(|(a, b)| a.force[6] - b.force[6]));
    eprintln!(
        "bwbn element 7: work_in {:.4e} J, imbalance/work_in {:.2e}, eps {:.4e} J vs trapezoid {trapezoid:.4e} J, nu at the end {:.3}, max |F_7 change| / sigma {:.3}, steps {}",
        last.work_in,
        imbalance / last.work_in,
        last.eps[6],
        1.0 + worn.delta_nu * last.eps[6],
        change / sigma,
        summary.stats.accepted
    );
    assert!(imbalance.abs() <= 1e-2 * last.work_in, "work_in − dissipated − stored_change = {imbalance} J");
    assert!(last.eps[6] > 100.0, "the element dissipates ({} J)", last.eps[6]);
    assert!((last.eps[6] - trapezoid).abs() <= 1e-3 * trapezoid, "eps {} vs trapezoid {trapezoid}", last.eps[6]);
    assert!(change > 1e-2 * sigma, "degradation does not show in F_7 ({change} N, σ {sigma} N)");
}

#[test]
fn identical_rails_give_no_roll_with_degrading_elements() {
    // Every element bwbn: left and right elements of a pair see bitwise
    // equal δ, so their z and ε stay bitwise equal and roll stays 0 (bounds
    // of `identical_rails_give_no_roll`, 1e-12 of the bounce scale).
    let dur = 100.0;
    let p = identical_rails(dur, 3);
    let v = vehicle_of(Element::Bwbn(bwbn_law(KA, BA)), Element::Bwbn(bwbn_law(KB, BB)));
    let (r, _) = ride(&v, &p, dur, &SimOptions::default());
    let (roll, roll_rate, y, yd) = roll_and_scale(&v, &r);
    eprintln!("identical rails bwbn: max c|phi| {roll:.2e} m (max|y_C| {y:.2e} m), eps of element 5 {:.3e} J", r.last().unwrap().eps[4]);
    assert!(y > 1e-3 && r.last().unwrap().eps[4] > 0.0);
    assert!(roll <= 1e-12 * y && roll_rate <= 1e-12 * yd, "roll {roll} m, rate {roll_rate} m/s vs bounce {y} m, {yd} m/s");
}

/// The smooth laws' z read off their master curves (the default) against
/// z integrated as a state: two independent computations of one ride. On
/// a 30 s good-track ride at 25 m/s with the calibrated shapes' n = 0.3
/// (the cusp of |z|ⁿ at its sharpest), each at rtol 1e-9, atol 1e-11 m,
/// the histories of y_C, F_7 and z_7 must agree within 10 E + 2e-4 max|x|,
/// E the integrated ride's own error against rtol 1e-11, atol 1e-13 m.
/// The second term is the master curves' own error: z is exact for the
/// stage's δ, but the turning points inside a step are not under the step
/// control (measured at rtol 1e-9: 3.4e-5 of max|z_7| for bw, 7.1e-5 for
/// ww, 7.8e-5 for gbw; for bw it falls to 4.7e-9 m, ~3e-6 of max, at
/// rtol 1e-11). A wrong branch (a reversal or a sign change of δ missed,
/// a wrong side of z = 0) moves z by O(z_u), i.e. O(1) of max|z|.
#[test]
fn master_curves_and_integrated_z_ride_alike() {
    let dur = 30.0;
    let p = track(dur, 21);
    let shape_bw = |k: f64, alpha: f64| Element::Bw(BoucWen { k, alpha, n: 0.3, beta: 3.58, gamma: 0.1, a: 1.0, b: 0.0 });
    let shape_ww = |k: f64, alpha: f64| Element::Ww(hysfit::hysteresis::WangWen { k, alpha, n: 0.3, beta: 8.48, gamma: 0.1, phi: 3.63, a: 1.0, b: 0.0 });
    let shape_gbw = |k: f64, alpha: f64| Element::Gbw(GeneralizedBoucWen { k, alpha, n: 0.3, c: 8.63, ..Default::default() });
    let cases = [
        ("bw", vehicle_of(shape_bw(2.2e5, 0.01), shape_bw(1.03e6, 0.895))),
        ("ww", vehicle_of(shape_ww(3.1e5, 0.46), shape_ww(8.5e5, 0.9))),
        ("gbw", vehicle_of(shape_gbw(2.6e5, 0.0), shape_gbw(1.03e6, 0.873))),
    ];
    let tight = SimOptions { rtol: 1e-9, atol_m: 1e-11, ..Default::default() };
    let integrated = SimOptions { master_curves: false, ..tight.clone() };
    let reference = SimOptions { rtol: 1e-11, atol_m: 1e-13, ..integrated.clone() };
    for (name, v) in cases {
        let (m, ms) = ride(&v, &p, dur, &tight);
        let (i, is) = ride(&v, &p, dur, &integrated);
        let (r, _) = ride(&v, &p, dur, &reference);
        for (ch, get) in [("y_C", (|s: &Sample| s.q[0]) as fn(&Sample) -> f64), ("F_7", |s: &Sample| s.force[6]), ("z_7", |s: &Sample| s.z[6])] {
            let scale = max_abs(i.iter().map(get));
            let d = max_abs(m.iter().zip(&i).map(|(x, y)| get(x) - get(y)));
            let e = max_abs(i.iter().zip(&r).map(|(x, y)| get(x) - get(y)));
            eprintln!(
                "{name} {ch}: master vs integrated max|diff|/max {:.2e}, integrated error/max {:.2e} (steps {} + {} vs {} + {})",
                d / scale,
                e / scale,
                ms.stats.accepted,
                ms.stats.rejected,
                is.stats.accepted,
                is.stats.rejected
            );
            assert!(scale > 0.0);
            assert!(d <= 10.0 * e + 2e-4 * scale, "{name} {ch}: master and integrated differ by {d} (integrated error {e}, max {scale})");
        }
    }
}

#[test]
fn bwbn_without_degradation_rides_as_bouc_wen() {
    // Every δ and ζ_s zero: ż is Bouc–Wen's expression (to round-off) and ε
    // is out of error control, so the two rides take the same steps up to
    // round-off: histories within 1e-9 of their scale (measured ~1e-13).
    let dur = 60.0;
    let p = track(dur, 5);
    let off = |k, b| Element::Bwbn(BoucWenBaberNoori { bw: bw_law(k, b), ..Default::default() });
    // bw with its z integrated, as bwbn's always is
    let integrated = SimOptions { master_curves: false, ..Default::default() };
    let (a, _) = ride(&bw_vehicle(), &p, dur, &integrated);
    let (b, _) = ride(&vehicle_of(off(KA, BA), off(KB, BB)), &p, dur, &integrated);
    for (ch, get) in [("y_C", (|s: &Sample| s.q[0]) as fn(&Sample) -> f64), ("F_7", |s: &Sample| s.force[6])] {
        let scale = max_abs(a.iter().map(get));
        let d = max_abs(a.iter().zip(&b).map(|(x, y)| get(x) - get(y)));
        eprintln!("bwbn(off) vs bw {ch}: max|diff|/max {:.2e}", d / scale);
        assert!(d <= 1e-9 * scale, "{ch}: {d} vs scale {scale}");
    }
}
