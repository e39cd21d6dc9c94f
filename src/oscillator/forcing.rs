//! The input force between its samples (docs/model.md §9).
//!
//! A sampled force u₀ … u_{N−1} at rate f_s does not fix the signal between
//! the samples; how it is filled in decides the accuracy of a simulated
//! response (a zero-order hold costs two orders of magnitude on the
//! Bouc–Wen benchmark). The integrator needs u at the stage times of its
//! steps: with `s` RK4 steps per sample interval Δt, every stage time lies on
//! the grid of spacing Δt/(2s), so the input is resampled once onto that
//! grid ([`Forcing::fine`]) and read from it without further interpolation.
//!
//! * **Periodic** input (one period of a band-limited signal): the
//!   trigonometric interpolant, by zero-padding the discrete Fourier
//!   transform from N to 2sN bins (realfft). The Nyquist bin of an even N is
//!   split between ±f_s/2, so the interpolant is real and passes through
//!   every sample.
//! * **Non-periodic** input (from rest): the natural cubic spline through the
//!   samples (C², error O(Δt⁴) for a smooth signal; de Boor, *A Practical
//!   Guide to Splines*, 1978, ch. IV).

use crate::error::{Error, Result};
use realfft::num_complex::Complex;
use realfft::RealFftPlanner;

/// A sampled input force resampled onto the integrator's stage grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Forcing {
    /// The samples u_i (N), at t_i = i / rate.
    pub samples: Vec<f64>,
    /// Sample rate f_s (Hz).
    pub rate_hz: f64,
    /// Whether the samples are one period of a periodic signal.
    pub periodic: bool,
    /// RK4 steps per sample interval, s (≥ 1).
    pub substeps: usize,
    /// u on the grid t = j Δt / (2 s): 2 s N + 1 values (the last repeats
    /// the first for a periodic input; the last sample for a non-periodic one).
    pub fine: Vec<f64>,
}

impl Forcing {
    /// The input `samples` at `rate_hz`, resampled for `substeps` RK4 steps
    /// per sample. Errors: fewer than 4 samples, a rate or a sample that is
    /// not finite and positive (finite), substeps 0.
    pub fn new(samples: Vec<f64>, rate_hz: f64, periodic: bool, substeps: usize) -> Result<Forcing> {
        if samples.len() < 4 {
            return Err(Error::Input(format!("{} input samples: at least 4 are needed", samples.len())));
        }
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return Err(Error::param("rate_hz", rate_hz, "must be finite and > 0"));
        }
        if substeps == 0 {
            return Err(Error::param("substeps", 0.0, "must be >= 1"));
        }
        if let Some(i) = samples.iter().position(|u| !u.is_finite()) {
            return Err(Error::Input(format!("input sample {} is {}: not a finite number", i + 1, samples[i])));
        }
        let factor = 2 * substeps;
        let mut fine = if periodic { trigonometric(&samples, factor) } else { natural_spline(&samples, factor) };
        fine.push(if periodic { samples[0] } else { *samples.last().unwrap() });
        Ok(Forcing { samples, rate_hz, periodic, substeps, fine })
    }

    /// Number of samples N.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether there are no samples (never: [`Forcing::new`] needs 4).
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Sample interval Δt (s).
    pub fn dt(&self) -> f64 {
        1.0 / self.rate_hz
    }

    /// Duration N Δt (s): one period of a periodic input.
    pub fn duration_s(&self) -> f64 {
        self.len() as f64 * self.dt()
    }

    /// u at grid point j of sample interval i: t = (i + j / (2 s)) Δt,
    /// j = 0 … 2 s.
    #[inline]
    pub fn at(&self, i: usize, j: usize) -> f64 {
        self.fine[i * 2 * self.substeps + j]
    }
}

/// One period of a random-phase multisine (Schroeder's test signal with
/// random phases; Pintelon & Schoukens, *System Identification: A
/// Frequency Domain Approach*, 2012, §2.5): every DFT bin of an `n`-sample
/// period at `rate_hz` inside `band_hz` (Hz, inclusive) with the same
/// amplitude and a phase uniform in [0, 2π) drawn from `seed`, scaled to
/// `rms` (N). The Bouc–Wen benchmark's input is one (5–150 Hz, 50 N RMS).
pub fn multisine(n: usize, rate_hz: f64, band_hz: (f64, f64), rms: f64, seed: u64) -> Vec<f64> {
    use rand::{Rng, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let bins: Vec<(f64, f64)> = (1..n.div_ceil(2))
        .filter(|&j| (band_hz.0..=band_hz.1).contains(&(j as f64 * rate_hz / n as f64)))
        .map(|j| (j as f64, rng.random::<f64>() * 2.0 * std::f64::consts::PI))
        .collect();
    let mut u: Vec<f64> = (0..n)
        .map(|i| bins.iter().map(|&(j, ph)| (2.0 * std::f64::consts::PI * j * i as f64 / n as f64 + ph).cos()).sum())
        .collect();
    let now = (u.iter().map(|v| v * v).sum::<f64>() / n.max(1) as f64).sqrt();
    if now > 0.0 {
        u.iter_mut().for_each(|v| *v *= rms / now);
    }
    u
}

/// The trigonometric interpolant of one period on `factor` points per
/// sample (factor N values, the first the first sample).
fn trigonometric(u: &[f64], factor: usize) -> Vec<f64> {
    let n = u.len();
    let m = n * factor;
    let mut planner = RealFftPlanner::<f64>::new();
    let fwd = planner.plan_fft_forward(n);
    let inv = planner.plan_fft_inverse(m);
    let mut input = u.to_vec();
    let mut spec = fwd.make_output_vec();
    fwd.process(&mut input, &mut spec).expect("lengths come from the plan");
    let mut padded = vec![Complex::new(0.0, 0.0); m / 2 + 1];
    padded[..spec.len()].copy_from_slice(&spec);
    if n % 2 == 0 {
        // the Nyquist bin of N becomes two bins ±N/2 of the longer transform
        padded[n / 2] = spec[n / 2] * 0.5;
    }
    // a real signal's DC bin is real; round-off may leave a trace
    padded[0].im = 0.0;
    let mut out = inv.make_output_vec();
    inv.process(&mut padded, &mut out).expect("lengths come from the plan");
    let scale = 1.0 / n as f64;
    out.iter_mut().for_each(|v| *v *= scale);
    out
}

/// The natural cubic spline through the samples (unit spacing), on `factor`
/// points per interval: (N − 1) factor values, from the first sample up to
/// just before the last.
fn natural_spline(u: &[f64], factor: usize) -> Vec<f64> {
    let n = u.len();
    // second derivatives M_i with M_0 = M_{n-1} = 0: the tridiagonal system
    // M_{i-1} + 4 M_i + M_{i+1} = 6 (u_{i+1} − 2 u_i + u_{i-1}), by Thomas
    let mut m2 = vec![0.0; n];
    let mut c = vec![0.0; n];
    let mut d = vec![0.0; n];
    for i in 1..n - 1 {
        let rhs = 6.0 * (u[i + 1] - 2.0 * u[i] + u[i - 1]);
        let denom = 4.0 - if i > 1 { c[i - 1] } else { 0.0 };
        c[i] = 1.0 / denom;
        d[i] = (rhs - if i > 1 { d[i - 1] } else { 0.0 }) / denom;
    }
    for i in (1..n - 1).rev() {
        m2[i] = d[i] - c[i] * m2[i + 1];
    }
    let mut out = Vec::with_capacity((n - 1) * factor);
    for i in 0..n - 1 {
        for j in 0..factor {
            let t = j as f64 / factor as f64;
            let s = 1.0 - t;
            out.push(s * u[i] + t * u[i + 1] + ((s * s * s - s) * m2[i] + (t * t * t - t) * m2[i + 1]) / 6.0);
        }
    }
    // the grid has 2 s N + 1 points: pad the last interval beyond the
    // last sample with it (a run stops at the last sample)
    out.resize(n * factor, *u.last().unwrap());
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn a_periodic_band_limited_input_is_reconstructed_exactly() {
        // a sum of harmonics below Nyquist, sampled at N = 64: the
        // interpolant equals the signal between samples to round-off
        // (1e-12 of its amplitude of about 3)
        let f = |t: f64| 1.0 + (2.0 * PI * 3.0 * t).sin() + 0.5 * (2.0 * PI * 17.0 * t + 0.3).cos() + 0.2 * (2.0 * PI * 31.0 * t).sin();
        let n = 64;
        let u: Vec<f64> = (0..n).map(|i| f(i as f64 / n as f64)).collect();
        let g = Forcing::new(u, n as f64, true, 3).unwrap();
        assert_eq!(g.fine.len(), 2 * 3 * n + 1);
        for (j, v) in g.fine.iter().enumerate() {
            let t = j as f64 / (6.0 * n as f64);
            assert!((v - f(t)).abs() < 1e-12, "t {t}: {v} vs {}", f(t));
        }
    }

    #[test]
    fn the_nyquist_bin_of_an_even_period_is_split() {
        // u = cos(π i) = (−1)^i: the real interpolant through it is cos(π f_s t)
        let u: Vec<f64> = (0..8).map(|i| if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
        let g = Forcing::new(u, 8.0, true, 2).unwrap();
        for (j, v) in g.fine.iter().enumerate() {
            let t = j as f64 / 32.0;
            assert!((v - (PI * 8.0 * t).cos()).abs() < 1e-12, "j {j}: {v}");
        }
    }

    #[test]
    fn the_spline_passes_through_the_samples_and_is_fourth_order() {
        // a smooth non-periodic signal: the spline meets every sample, and
        // away from the natural ends (where M = 0 costs O(Δt²)) its error
        // falls 16× when Δt halves (measured 15.9–16.1); asserted > 12×
        let f = |t: f64| (3.0 * t).sin() + 0.3 * t * t;
        let err = |n: usize| {
            let u: Vec<f64> = (0..=n).map(|i| f(i as f64 / n as f64)).collect();
            let g = Forcing::new(u.clone(), n as f64, false, 2).unwrap();
            for (i, ui) in u.iter().enumerate() {
                assert!((g.at(i, 0) - ui).abs() < 1e-14);
            }
            (n..3 * n)
                .map(|j| {
                    let t = j as f64 / (4.0 * n as f64);
                    (g.fine[j] - f(t)).abs()
                })
                .fold(0.0, f64::max)
        };
        let (e1, e2) = (err(20), err(40));
        assert!(e2 < 1e-5 && e1 / e2 > 12.0, "errors {e1:e}, {e2:e}");
    }

    #[test]
    fn a_multisine_has_its_band_and_its_rms() {
        // 1024 samples at 750 Hz, 5–150 Hz: the DFT is flat in the band
        // (equal amplitudes to 1e-9) and empty outside (1e-9 of the band's)
        let u = multisine(1024, 750.0, (5.0, 150.0), 50.0, 3);
        let rms = (u.iter().map(|v| v * v).sum::<f64>() / 1024.0).sqrt();
        assert!((rms - 50.0).abs() < 1e-9);
        let mut planner = RealFftPlanner::<f64>::new();
        let fft = planner.plan_fft_forward(1024);
        let (mut x, mut s) = (u.clone(), fft.make_output_vec());
        fft.process(&mut x, &mut s).unwrap();
        let f = |j: usize| j as f64 * 750.0 / 1024.0;
        let inside: Vec<f64> = (0..s.len()).filter(|&j| (5.0..=150.0).contains(&f(j))).map(|j| s[j].norm()).collect();
        let outside = (0..s.len()).filter(|&j| !(5.0..=150.0).contains(&f(j))).map(|j| s[j].norm()).fold(0.0, f64::max);
        let (lo, hi) = inside.iter().fold((f64::INFINITY, 0.0f64), |(a, b), &v| (a.min(v), b.max(v)));
        assert!(hi - lo < 1e-9 * hi && outside < 1e-9 * hi, "in band {lo}..{hi}, outside {outside}");
    }

    #[test]
    fn bad_inputs_are_refused() {
        assert!(Forcing::new(vec![1.0; 3], 10.0, false, 1).is_err());
        assert!(Forcing::new(vec![1.0; 8], 0.0, false, 1).is_err());
        assert!(Forcing::new(vec![1.0; 8], 10.0, false, 0).is_err());
        assert!(Forcing::new(vec![1.0, f64::NAN, 1.0, 1.0], 10.0, true, 1).is_err());
    }
}
