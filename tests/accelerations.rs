//! The acceleration channels of a ride (docs/model.md §6): q̈ and the
//! vertical accelerations of the car body's floor points and the bogies.
//!
//! (a) A sample's q̈ is M⁻¹ of the generalised forces of its own element
//!     forces: rebuilt here from the δ table of docs/model.md §3 (written
//!     out again, not the code's D_q), the geometry and the masses, and the
//!     floor points from a(x) = ÿ_C + x θ̈_C ± c₁ φ̈_C.
//! (b) q̈ is the derivative of q̇: a central difference of the velocity
//!     channels of a finely sampled ride agrees within its own error, O(h²)
//!     on smooth (sinusoidal) rails, O(h) on a generated track, whose C¹
//!     interpolant makes the third derivative jump at every node. The
//!     floor channels are checked the same way against the velocities of
//!     the points of the δ table (y_C ∓ a θ_C ± c₁ φ_C), which fixes which
//!     bogie is at which x and which side is left.
//! (c) Identical rails: left and right accelerations are equal, exactly.
//!
//! Rides of 10–40 s; a few seconds in release mode.

use hysfit::hysteresis::{BoucWen, Element, Linear};
use hysfit::track::generate::spatial_filter;
use hysfit::track::{OreB176, Profile, SpeedProfile};
use hysfit::vehicle::channels::{channel_names, channel_values, ACCEL_CHANNELS};
use hysfit::vehicle::excitation::TrackExcitation;
use hysfit::vehicle::model::simulate;
use hysfit::vehicle::{Excitation, Sample, SimOptions, Vehicle, VehicleParams};
use std::f64::consts::PI;

/// Constant speed (m/s).
const V: f64 = 20.0;

/// Geometry with every arm different (a₁ ≠ a₂, c₁ ≠ c₂), so that a wrong
/// arm shows; the paper's masses and inertias.
fn params() -> VehicleParams {
    VehicleParams { a1_m: 11.0, a2_m: 13.5, c1_m: 0.9, c2_m: 1.1, ..Default::default() }
}

fn vehicle(params: VehicleParams, a: Element, b: Element) -> Vehicle {
    Vehicle { params, elements: std::array::from_fn(|i| if i < 4 { a.clone() } else { b.clone() }) }
}

fn linear(params: VehicleParams) -> Vehicle {
    vehicle(params, Element::Linear(Linear { k: 150e3, b: 10e3 }), Element::Linear(Linear { k: 1e6, b: 5e3 }))
}

/// Bouc–Wen (n = 1, z_u = 2 mm) in both groups.
fn bw(params: VehicleParams) -> Vehicle {
    let law = |k: f64, b: f64| Element::Bw(BoucWen { k, alpha: 0.2, n: 1.0, beta: 250.0, gamma: 250.0, a: 1.0, b });
    vehicle(params, law(150e3, 10e3), law(1e6, 5e3))
}

/// A good ORE B176 track (0.5 m nodes, the config's grid) for `duration` s at V.
fn track(p: &VehicleParams, duration: f64, seed: u64) -> Profile {
    spatial_filter(&OreB176::good(), -p.wheelbase() - 2.0, V * duration + 2.0, 0.5, seed).expect("track")
}

fn ride_on<E: Excitation>(v: &Vehicle, ex: &mut E, duration: f64, opts: &SimOptions) -> Vec<Sample> {
    let mut out = Vec::new();
    simulate(v, ex, duration, opts, &mut |s| out.push(s.clone())).expect("ride");
    out
}

fn ride(v: &Vehicle, profile: &Profile, duration: f64, opts: &SimOptions) -> Vec<Sample> {
    let mut ex = TrackExcitation::new(profile, SpeedProfile::constant(V), v.params.wheelbase(), duration).expect("excitation");
    ride_on(v, &mut ex, duration, opts)
}

/// D_q of docs/model.md §3, written out again from its table:
/// δ₁ = y_C − a₁θ_C + c₁φ_C − y₁ − c₁φ₁, …, δ₈ = y₂ − c₂φ₂ − u_R(s).
fn table_d(p: &VehicleParams) -> [[f64; 7]; 8] {
    let (a1, a2, c1, c2) = (p.a1_m, p.a2_m, p.c1_m, p.c2_m);
    //  y_C  θ_C  φ_C  y₁   φ₁   y₂   φ₂
    [
        [1.0, -a1, c1, -1.0, -c1, 0.0, 0.0],
        [1.0, -a1, -c1, -1.0, c1, 0.0, 0.0],
        [1.0, a2, c1, 0.0, 0.0, -1.0, -c1],
        [1.0, a2, -c1, 0.0, 0.0, -1.0, c1],
        [0.0, 0.0, 0.0, 1.0, c2, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, -c2, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, c2],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -c2],
    ]
}

/// The masses from the fields (not `mass_diagonal`): m_C, J_pitch, J_roll,
/// m₁, J₁, m₂, J₂.
fn masses(p: &VehicleParams) -> [f64; 7] {
    [
        p.body_mass_kg,
        p.body_pitch_inertia_kgm2,
        p.body_roll_inertia_kgm2,
        p.bogie_mass_kg,
        p.bogie_roll_inertia_kgm2,
        p.bogie_mass_kg,
        p.bogie_roll_inertia_kgm2,
    ]
}

/// The eleven acceleration channels of a generalised vector `x` (q̈, or q̇
/// for the points' velocities), from the δ table: the upper points of
/// elements 1–4 are y_C − a₁θ_C ± c₁φ_C (rear, over bogie 1) and
/// y_C + a₂θ_C ± c₁φ_C (front, over bogie 2), + on the left (elements 1, 3);
/// the centre line is the mean of the two sides.
fn points(p: &VehicleParams, x: &[f64; 7]) -> [f64; 11] {
    let d = table_d(p);
    // a row of the table's body part: the upper point of element i
    let upper = |i: usize| d[i][0] * x[0] + d[i][1] * x[1] + d[i][2] * x[2];
    let (rl, rr, fl, fr) = (upper(0), upper(1), upper(2), upper(3));
    let (cl, cr) = (x[0] + p.c1_m * x[2], x[0] - p.c1_m * x[2]);
    [(rl + rr) / 2.0, x[0], (fl + fr) / 2.0, x[3], x[5], rl, rr, cl, cr, fl, fr]
}

/// The acceleration channels of a sample, read through the channel list.
fn accel_channels(s: &Sample) -> [f64; 11] {
    let names = channel_names();
    let v = channel_values(s);
    ACCEL_CHANNELS.map(|c| v[names.iter().position(|n| n == c).expect("an acceleration channel")])
}

#[test]
fn accelerations_are_the_inverse_mass_times_the_forces() {
    // Every sample of a linear and a Bouc–Wen ride. The code writes each
    // generalised force as a sum of ≤ 8 products and multiplies by 1/M;
    // this test sums the table's column in its own order and divides by M.
    // Each is within (8 + 2) roundings of ε = 2.2e-16 times Σ|D_ij F_i|/M_j
    // of the exact value, so they differ by at most ~5e-15 of that scale;
    // asserted 1e-13 (a wrong sign, arm or mass is an error of order 1 of
    // it). The floor points add ≤ 3 products: the same bound on their scale
    // |ÿ_C| + a|θ̈_C| + c₁|φ̈_C|.
    let p = params();
    let (d, m) = (table_d(&p), masses(&p));
    let dur = 20.0;
    let profile = track(&p, dur, 5);
    for (name, v) in [("linear", linear(p)), ("bw", bw(p))] {
        let r = ride(&v, &profile, dur, &SimOptions::default());
        let (mut worst, mut worst_pt) = (0.0f64, 0.0f64);
        for s in &r {
            let mut qdd = [0.0; 7];
            for j in 0..7 {
                let terms: Vec<f64> = (0..8).map(|i| -d[i][j] * s.force[i]).collect();
                qdd[j] = terms.iter().sum::<f64>() / m[j];
                let scale = terms.iter().map(|x| x.abs()).sum::<f64>() / m[j];
                let e = (s.qdd[j] - qdd[j]).abs() / scale.max(1e-300);
                assert!(e <= 1e-13, "{name} t = {}: q̈[{j}] = {} vs {} (scale {scale})", s.t, s.qdd[j], qdd[j]);
                worst = worst.max(e);
            }
            // the public method: the same arithmetic as the ride, bit for bit
            assert_eq!(v.accelerations(&s.force), s.qdd, "{name} t = {}", s.t);
            let want = points(&p, &qdd);
            let got = accel_channels(s);
            let scale = qdd[0].abs() + p.a1_m.max(p.a2_m) * qdd[1].abs() + p.c1_m * qdd[2].abs() + qdd[3].abs() + qdd[5].abs();
            for (k, c) in ACCEL_CHANNELS.iter().enumerate() {
                let e = (got[k] - want[k]).abs() / scale.max(1e-300);
                assert!(e <= 1e-13, "{name} t = {}: {c} = {} vs {}", s.t, got[k], want[k]);
                worst_pt = worst_pt.max(e);
            }
            // the bogies are q̈ itself
            assert_eq!((got[3], got[4]), (s.qdd[3], s.qdd[5]));
        }
        eprintln!("{name}: {} samples; largest |q̈ − M⁻¹Q| {worst:.1e}, largest point error {worst_pt:.1e} of their scales", r.len());
        assert!(r.iter().any(|s| s.qdd[0].abs() > 0.05), "{name}: the body accelerates");
    }
}

/// The bound of a difference: (accelerations by column, column, sample) → m/s².
type Bound<'a> = dyn Fn(&[Vec<f64>], usize, usize) -> f64 + 'a;

/// Central differences of q̇ (and of the points' velocities) against q̈
/// (and the acceleration channels) at every interior sample of `r`
/// (uniform step `h`). The bound at sample k is `bound(k, channel)`, given
/// the accelerations of every sample (columns: 7 of q̈, then 11 channels).
/// Returns the largest |difference| / max|acceleration| per column, and
/// the largest |difference| / bound.
fn central_differences(p: &VehicleParams, r: &[Sample], h: f64, bound: &Bound<'_>) -> (Vec<f64>, f64) {
    let vel: Vec<Vec<f64>> = r.iter().map(|s| s.qd.iter().copied().chain(points(p, &s.qd)).collect()).collect();
    let acc: Vec<Vec<f64>> = (0..18).map(|c| r.iter().map(|s| if c < 7 { s.qdd[c] } else { accel_channels(s)[c - 7] }).collect()).collect();
    let mut worst = vec![0.0f64; 18];
    let mut used = 0.0f64;
    for c in 0..18 {
        let top = acc[c].iter().fold(0.0f64, |a, x| a.max(x.abs()));
        for k in 1..r.len() - 1 {
            let fd = (vel[k + 1][c] - vel[k - 1][c]) / (2.0 * h);
            let e = (fd - acc[c][k]).abs();
            let b = bound(&acc, c, k);
            let name = if c < 7 { format!("q̈[{c}]") } else { ACCEL_CHANNELS[c - 7].to_string() };
            assert!(e <= b, "{name} at t = {}: difference {fd} vs {} ({e:.3e} > bound {b:.3e})", r[k].t, acc[c][k]);
            worst[c] = worst[c].max(e / top);
            used = used.max(e / b);
        }
    }
    (worst, used)
}

/// Numbers as `1.2e-5 3.4e-4 …`.
fn sci(x: &[f64]) -> String {
    x.iter().map(|v| format!("{v:.1e}")).collect::<Vec<_>>().join(" ")
}

/// Rails of three sines each (wavelengths of 4.9–22 m: 0.9, 2.3 and 4.1 Hz
/// at V, the body and bogie modes), left and right with other phases; the
/// rear wheelset sees them L later. Smooth: q is C^∞ after the start.
struct Sines {
    wheelbase: f64,
}

impl Sines {
    const K: [f64; 3] = [2.0 * PI * 0.9 / V, 2.0 * PI * 2.3 / V, 2.0 * PI * 4.1 / V];
    const A: [f64; 3] = [2e-3, 1e-3, 0.5e-3];
    fn rail(s: f64, phase: f64) -> (f64, f64) {
        let mut u = 0.0;
        let mut du = 0.0;
        for ((k, a), j) in Self::K.iter().zip(Self::A).zip([1.0, 2.0, 3.0]) {
            u += a * (k * s + j * phase).sin();
            du += a * k * (k * s + j * phase).cos();
        }
        (u, du)
    }
}

impl Excitation for Sines {
    fn inputs(&mut self, t: f64) -> ([f64; 4], [f64; 4]) {
        let s = V * t;
        let (rl, drl) = Self::rail(s - self.wheelbase, 0.3);
        let (rr, drr) = Self::rail(s - self.wheelbase, 1.7);
        let (fl, dfl) = Self::rail(s, 0.3);
        let (fr, dfr) = Self::rail(s, 1.7);
        ([rl, rr, fl, fr], [drl * V, drr * V, dfl * V, dfr * V])
    }
    fn speed_distance(&mut self, t: f64) -> (f64, f64) {
        (V, V * t)
    }
}

/// Tight integration: the dense output's velocity error, ~1e-10 of q̇,
/// enters a difference over 2h = 2 ms as ~1e-10 |q̇| / h, below 1e-8 of
/// |q̈| at these frequencies, far under the differences' own error.
fn tight(rate_hz: f64) -> SimOptions {
    SimOptions { rtol: 1e-10, atol_m: 1e-13, rate_hz, ..SimOptions::default() }
}

#[test]
fn on_smooth_rails_a_central_difference_of_the_velocities_agrees_to_second_order() {
    // D(h) = (q̇(t+h) − q̇(t−h))/2h = q̈(t) + (h²/6) q⁽⁴⁾(ξ), |ξ − t| < h.
    // max|q⁽⁴⁾| of each column is estimated from the second differences of
    // its q̈ samples (to O(h²), i.e. 1e-4 at 4 Hz), and the bound is
    // 1.5 (h²/6) max|q⁽⁴⁾| + 1e-7 max|q̈| (the safety covers the estimate;
    // the last term the integration, see `tight`). With h = 1 ms this is
    // ~1e-4 of the accelerations: a wrong sign or arm is an error of
    // order 1.
    let p = params();
    let (rate, dur) = (1000.0, 10.0);
    let h = 1.0 / rate;
    for (name, v) in [("linear", linear(p)), ("bw", bw(p))] {
        let r = ride_on(&v, &mut Sines { wheelbase: p.wheelbase() }, dur, &tight(rate));
        // the first second holds the start from rest (q = 0 on deflected
        // wheels: the bw element's z and the forces start at a kink)
        let r: Vec<Sample> = r.into_iter().filter(|s| s.t >= 1.0).collect();
        let q4 = |acc: &[Vec<f64>], c: usize| -> f64 {
            acc[c].windows(3).map(|w| (w[0] - 2.0 * w[1] + w[2]).abs()).fold(0.0, f64::max) / (h * h)
        };
        let (worst, used) = central_differences(&p, &r, h, &|acc, c, _k| {
            let top = acc[c].iter().fold(0.0f64, |a, x| a.max(x.abs()));
            1.5 * h * h / 6.0 * q4(acc, c) + 1e-7 * top
        });
        eprintln!("smooth rails {name}: largest |D(h) − q̈| / max|q̈| per column {}; at most {used:.2} of the bound", sci(&worst));
    }
}

#[test]
fn on_a_generated_track_a_central_difference_of_the_velocities_agrees_to_first_order() {
    // The track's C¹ cubic Hermite interpolant has a second derivative that
    // jumps at every node (every 25 ms at 20 m/s), so q̈ is continuous but
    // q⃛ jumps there and the O(h²) expansion does not hold across a node.
    // What holds: D(h) is the mean of q̈ over [t − h, t + h], so
    // |D(h) − q̈(t)| ≤ (h/2) max|q⃛| there. max|q⃛| over the interval is
    // taken from the differences of the q̈ samples on the four sample
    // intervals around t (|Δq̈|/h, first-order accurate on each side of a
    // kink), with a factor 2 of safety: bound max|Δq̈| + 1e-7 max|q̈|
    // (integration, see `tight`). With h = 1 ms that is ~1 % of q̈.
    let p = params();
    let (rate, dur) = (1000.0, 10.0);
    let h = 1.0 / rate;
    let profile = track(&p, dur, 11);
    for (name, v) in [("linear", linear(p)), ("bw", bw(p))] {
        let r = ride(&v, &profile, dur, &tight(rate));
        let r: Vec<Sample> = r.into_iter().filter(|s| s.t >= 1.0).collect();
        let (worst, used) = central_differences(&p, &r, h, &|acc, c, k| {
            let top = acc[c].iter().fold(0.0f64, |a, x| a.max(x.abs()));
            let lo = k.saturating_sub(2);
            let hi = (k + 2).min(acc[c].len() - 1);
            let step = acc[c][lo..=hi].windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max);
            step + 1e-7 * top
        });
        eprintln!("generated track {name}: largest |D(h) − q̈| / max|q̈| per column {}; at most {used:.2} of the bound", sci(&worst));
    }
}

/// The profile of `seed` with the left rail copied onto the right one (as
/// tests/vehicle.rs makes it).
fn identical_rails(p: &VehicleParams, duration: f64, seed: u64) -> Profile {
    let t = track(p, duration, seed);
    let (s, u, m) = (t.distances().to_vec(), t.left().to_vec(), t.left_slope().to_vec());
    Profile::new(s, u.clone(), m.clone(), u, m).unwrap()
}

#[test]
fn identical_rails_give_equal_left_and_right_accelerations() {
    // Left = right rail: each left/right element pair sees the same u and,
    // with φ = 0, the same δ, so their forces are bitwise equal
    // (tests/vehicle.rs: the roll stays exactly 0 in this code). Then the
    // roll moment c₁(F₁ − F₂ + F₃ − F₄) is exactly 0, φ̈_C = 0 and
    // a ± c₁·0 = a on both sides: equal, bit for bit.
    let p = params();
    let dur = 40.0;
    let profile = identical_rails(&p, dur, 3);
    for (name, v) in [("linear", linear(p)), ("bw", bw(p))] {
        let r = ride(&v, &profile, dur, &SimOptions::default());
        for s in &r {
            let a = accel_channels(s);
            assert_eq!(s.qdd[2], 0.0, "{name} t = {}: body roll acceleration", s.t);
            for (k, where_) in [(5, "rear"), (7, "centre"), (9, "front")] {
                assert_eq!(a[k], a[k + 1], "{name} t = {}: {where_} left vs right", s.t);
            }
            assert_eq!((a[7], a[8]), (a[1], a[1]), "{name} t = {}: the sides at the centre are the centre", s.t);
        }
        let top = r.iter().map(|s| s.accel[0].abs()).fold(0.0, f64::max);
        eprintln!("identical rails {name}: {} samples, max |a_body_rear| {top:.3} m/s², left = right at every one", r.len());
        assert!(top > 0.05, "{name}: the body accelerates ({top} m/s²)");
    }
}
