//! Synthetic measured records from a known element: the oracle data of
//! docs/model.md §7 (identification must give the parameters back).
//!
//! A record is made in four steps, all deterministic:
//!
//! 1. sample times tᵢ = i / rate, i = 0 … N − 1 with N = ⌊T · rate⌋ + 1
//!    (T = duration; both ends included when T · rate is whole);
//! 2. δᵢ = δ(tᵢ) and δ̇ᵢ = δ̇(tᵢ) from the [`Excitation`], δ̇ analytically;
//! 3. z along the sampled δ path from the virgin state z₀ = 0 at δ₀ = 0
//!    ([`z_along`]: δ linear between samples, each step one monotone sweep,
//!    exact for the rate-independent laws);
//! 4. Fᵢ = F(δᵢ, δ̇ᵢ, zᵢ) + εᵢ, εᵢ ~ Normal(0, σ), σ = noise · RMS(F_clean),
//!    RMS(F) = √(Σ Fᵢ² / N), drawn from `StdRng::seed_from_u64(seed ^ NOISE_STREAM)`.
//!
//! The same inputs give the same bits (for a given version of the `rand`
//! crate, whose `StdRng` algorithm may change between versions).

use super::Record;
use crate::error::{Error, Result};
use crate::hysteresis::trace::z_along;
use crate::hysteresis::{Element, Hysteresis};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use rand_distr::{Normal, StandardNormal};
use std::f64::consts::PI;
use std::fmt;

/// Most samples a synthetic record may have (three vectors of f64: 240 MB).
pub const MAX_SAMPLES: usize = 10_000_000;

/// Most sinusoids in a [`Excitation::Random`] signal; beyond it the
/// frequency grid is coarsened.
pub const MAX_COMPONENTS: usize = 2000;

/// XOR mask deriving the force-noise stream from the seed (the random
/// excitation uses the seed itself).
pub const NOISE_STREAM: u64 = 0xD1B5_4A32_D192_ED03;

/// The deflection history δ(t) applied to the element; every excitation
/// starts at δ(0) = 0.
#[derive(Debug, Clone, PartialEq)]
pub enum Excitation {
    /// Linear chirp δ = X sin(2π (f₀ t + (f₁ − f₀) t² / (2T))), T the
    /// duration: the instantaneous frequency f₀ + (f₁ − f₀) t / T runs from
    /// f₀ to f₁; δ̇ = X 2π (f₀ + (f₁ − f₀) t / T) cos(…).
    Sweep {
        /// Start frequency f₀ (Hz), ≥ 0.
        f0_hz: f64,
        /// End frequency f₁ (Hz), > 0 and below the Nyquist frequency rate / 2.
        f1_hz: f64,
        /// Amplitude X (m), > 0.
        amplitude_m: f64,
    },
    /// Band-limited Gaussian noise: δ = s w(t) Σₖ [aₖ cos(2π fₖ t) + bₖ sin(2π fₖ t)]
    /// with aₖ, bₖ independent standard normal (a flat spectrum), fₖ = k Δf,
    /// k = 1 … K, Δf = max(1/T, f_max / 2000), K = ⌊f_max / Δf⌋. The ramp
    /// w(t) = ½ (1 − cos(π t / T_r)) for t < T_r, 1 after, with
    /// T_r = min(T / 10, 10 / f_max), starts δ at 0 smoothly; s scales the
    /// samples' RMS √(Σ δᵢ² / N) to exactly `rms_m`. δ̇ is the same sum
    /// differentiated (with w′).
    Random {
        /// Highest frequency f_max (Hz), ≥ 1/T and below the Nyquist frequency rate / 2.
        f_max_hz: f64,
        /// RMS of δ over the samples (m), > 0.
        rms_m: f64,
        /// Seed of the coefficients aₖ, bₖ (`StdRng::seed_from_u64`).
        seed: u64,
    },
    /// Sine of linearly growing amplitude δ = a(t) sin(2π f t),
    /// a(t) = a₀ + (a₁ − a₀) t / T: every amplitude from a₀ to a₁ is
    /// visited (good for identification); δ̇ = a′ sin(…) + a 2π f cos(…).
    Cycles {
        /// Amplitude at t = 0, a₀ (m), ≥ 0.
        a0_m: f64,
        /// Amplitude at t = T, a₁ (m), > 0.
        a1_m: f64,
        /// Frequency f (Hz), > 0 and below the Nyquist frequency rate / 2.
        freq_hz: f64,
    },
}

impl Excitation {
    /// Short name: `sweep`, `random` or `cycles`.
    pub fn name(&self) -> &'static str {
        match self {
            Excitation::Sweep { .. } => "sweep",
            Excitation::Random { .. } => "random",
            Excitation::Cycles { .. } => "cycles",
        }
    }

    /// Check the parameters against the options (frequencies below the
    /// Nyquist frequency of `o.rate_hz`); the error names the first bad one.
    pub fn validate(&self, o: &SynthOptions) -> Result<()> {
        let nyquist = 0.5 * o.rate_hz;
        let below_nyquist = |name: &str, f: f64| {
            if f.is_finite() && f > 0.0 && f < nyquist {
                Ok(())
            } else {
                Err(Error::param(name, f, format!("must be > 0 and below the Nyquist frequency rate/2 = {nyquist} Hz")))
            }
        };
        let positive = |name: &str, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(Error::param(name, v, "must be finite and > 0"))
            }
        };
        match *self {
            Excitation::Sweep { f0_hz, f1_hz, amplitude_m } => {
                if !(f0_hz.is_finite() && f0_hz >= 0.0 && f0_hz < nyquist) {
                    return Err(Error::param(
                        "f0_hz",
                        f0_hz,
                        format!("must be >= 0 and below the Nyquist frequency rate/2 = {nyquist} Hz"),
                    ));
                }
                below_nyquist("f1_hz", f1_hz)?;
                positive("amplitude_m", amplitude_m)
            }
            Excitation::Random { f_max_hz, rms_m, .. } => {
                below_nyquist("f_max_hz", f_max_hz)?;
                if f_max_hz * o.duration_s < 1.0 {
                    return Err(Error::param(
                        "f_max_hz",
                        f_max_hz,
                        format!("must be >= 1/duration = {} Hz (the lowest frequency of the grid)", 1.0 / o.duration_s),
                    ));
                }
                positive("rms_m", rms_m)
            }
            Excitation::Cycles { a0_m, a1_m, freq_hz } => {
                if !(a0_m.is_finite() && a0_m >= 0.0) {
                    return Err(Error::param("a0_m", a0_m, "must be finite and >= 0"));
                }
                positive("a1_m", a1_m)?;
                below_nyquist("freq_hz", freq_hz)
            }
        }
    }

    /// δ (m) and δ̇ (m/s) at the sample times `t` (s), `duration_s` the T
    /// of the formulas. Call [`Excitation::validate`] first.
    pub fn sample(&self, t: &[f64], duration_s: f64) -> (Vec<f64>, Vec<f64>) {
        let big_t = duration_s;
        match *self {
            Excitation::Sweep { f0_hz, f1_hz, amplitude_m: x } => {
                let rate = (f1_hz - f0_hz) / big_t;
                t.iter()
                    .map(|&t| {
                        let phase = 2.0 * PI * (f0_hz * t + 0.5 * rate * t * t);
                        let (s, c) = phase.sin_cos();
                        (x * s, x * 2.0 * PI * (f0_hz + rate * t) * c)
                    })
                    .unzip()
            }
            Excitation::Cycles { a0_m, a1_m, freq_hz } => {
                let slope = (a1_m - a0_m) / big_t;
                let w = 2.0 * PI * freq_hz;
                t.iter()
                    .map(|&t| {
                        let (s, c) = (w * t).sin_cos();
                        let a = a0_m + slope * t;
                        (a * s, slope * s + a * w * c)
                    })
                    .unzip()
            }
            Excitation::Random { f_max_hz, rms_m, seed } => random_noise(t, big_t, f_max_hz, rms_m, seed),
        }
    }
}

/// The sum of [`Excitation::Random`], ramped in and scaled to `rms` on the samples.
fn random_noise(t: &[f64], big_t: f64, f_max: f64, rms: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let df = (1.0 / big_t).max(f_max / MAX_COMPONENTS as f64);
    let k_max = ((f_max / df) * (1.0 + 1e-12)).floor().max(1.0) as usize;
    let mut rng = StdRng::seed_from_u64(seed);
    let coef: Vec<(f64, f64, f64)> = (1..=k_max)
        .map(|k| {
            let a: f64 = rng.sample(StandardNormal);
            let b: f64 = rng.sample(StandardNormal);
            (2.0 * PI * k as f64 * df, a, b)
        })
        .collect();
    let t_ramp = (0.1 * big_t).min(10.0 / f_max);
    let mut d = Vec::with_capacity(t.len());
    let mut v = Vec::with_capacity(t.len());
    for &ti in t {
        let (mut s, mut sd) = (0.0, 0.0);
        for &(w, a, b) in &coef {
            let (sn, cs) = (w * ti).sin_cos();
            s += a * cs + b * sn;
            sd += w * (b * cs - a * sn);
        }
        let (win, win_dot) = if ti < t_ramp {
            let (sn, cs) = (PI * ti / t_ramp).sin_cos();
            (0.5 * (1.0 - cs), 0.5 * PI / t_ramp * sn)
        } else {
            (1.0, 0.0)
        };
        d.push(win * s);
        v.push(win * sd + win_dot * s);
    }
    let now = (d.iter().map(|x| x * x).sum::<f64>() / d.len().max(1) as f64).sqrt();
    let scale = if now > 0.0 { rms / now } else { 0.0 };
    for x in d.iter_mut().chain(v.iter_mut()) {
        *x *= scale;
    }
    (d, v)
}

impl fmt::Display for Excitation {
    /// For people, lengths in mm: `sweep 0.1 → 5 Hz, X = 10 mm`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Excitation::Sweep { f0_hz, f1_hz, amplitude_m } => {
                write!(
                    f,
                    "sweep (linear chirp) f0 = {f0_hz} Hz to f1 = {f1_hz} Hz, amplitude X = {} mm",
                    amplitude_m * 1e3
                )
            }
            Excitation::Random { f_max_hz, rms_m, seed } => write!(
                f,
                "random (band-limited Gaussian, flat to f_max = {f_max_hz} Hz), RMS = {} mm, seed {seed}",
                rms_m * 1e3
            ),
            Excitation::Cycles { a0_m, a1_m, freq_hz } => write!(
                f,
                "cycles (sine of linearly growing amplitude) at f = {freq_hz} Hz, a0 = {} mm to a1 = {} mm",
                a0_m * 1e3,
                a1_m * 1e3
            ),
        }
    }
}

/// Sampling and noise of a synthetic record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SynthOptions {
    /// Duration T (s), > 0; default 60.
    pub duration_s: f64,
    /// Sampling rate (Hz), > 0; default 100.
    pub rate_hz: f64,
    /// Standard deviation of the Gaussian noise added to the force, as a
    /// fraction of the RMS of the clean force (–), ≥ 0; default 0.02.
    pub noise: f64,
    /// Seed of the force noise (its stream is `seed ^ NOISE_STREAM`); default 1.
    pub seed: u64,
}

impl Default for SynthOptions {
    fn default() -> Self {
        SynthOptions { duration_s: 60.0, rate_hz: 100.0, noise: 0.02, seed: 1 }
    }
}

impl SynthOptions {
    /// Number of samples, ⌊T · rate⌋ + 1 (a tiny tolerance keeps 60 s ×
    /// 100 Hz at 6001 despite rounding).
    pub fn samples(&self) -> usize {
        let n = self.duration_s * self.rate_hz;
        ((n * (1.0 + 1e-12)).floor() as usize).saturating_add(1)
    }

    /// Check every value; the error names the first bad one.
    pub fn validate(&self) -> Result<()> {
        if !(self.duration_s.is_finite() && self.duration_s > 0.0) {
            return Err(Error::param("duration_s", self.duration_s, "must be finite and > 0"));
        }
        if !(self.rate_hz.is_finite() && self.rate_hz > 0.0) {
            return Err(Error::param("rate_hz", self.rate_hz, "must be finite and > 0"));
        }
        if !(self.noise.is_finite() && self.noise >= 0.0) {
            return Err(Error::param(
                "noise",
                self.noise,
                "must be finite and >= 0 (a fraction of the clean force's RMS)",
            ));
        }
        let n = self.duration_s * self.rate_hz;
        if n + 1.0 < super::MIN_POINTS as f64 {
            return Err(Error::param(
                "duration_s",
                self.duration_s,
                format!(
                    "gives {} samples at {} Hz: at least {} are needed (duration × rate ≥ {})",
                    self.samples(),
                    self.rate_hz,
                    super::MIN_POINTS,
                    super::MIN_POINTS - 1
                ),
            ));
        }
        if n >= MAX_SAMPLES as f64 {
            return Err(Error::param(
                "duration_s",
                self.duration_s,
                format!("gives more than {MAX_SAMPLES} samples at {} Hz: shorten it or lower the rate", self.rate_hz),
            ));
        }
        Ok(())
    }
}

/// A synthetic record with what made it.
#[derive(Debug, Clone, PartialEq)]
pub struct Synthetic {
    /// The record: time (s), δ (m), noisy F (N).
    pub record: Record,
    /// δ̇ at the samples (m/s), analytic.
    pub delta_dot: Vec<f64>,
    /// z at the samples (m).
    pub z: Vec<f64>,
    /// F before the noise (N).
    pub clean_force: Vec<f64>,
    /// Standard deviation σ of the added noise (N): noise · RMS(clean force).
    pub noise_std: f64,
}

/// A synthetic record of element `e` under excitation `x` (see the module
/// docs for the steps). Errors name a bad option or excitation parameter,
/// or the element parameter that [`Element::validate`] refuses.
pub fn synthesize(e: &Element, x: &Excitation, o: &SynthOptions) -> Result<Record> {
    synthesize_full(e, x, o).map(|s| s.record)
}

/// [`synthesize`], keeping δ̇, z, the clean force and σ.
pub fn synthesize_full(e: &Element, x: &Excitation, o: &SynthOptions) -> Result<Synthetic> {
    o.validate()?;
    x.validate(o)?;
    e.validate()?;
    let n = o.samples();
    let time: Vec<f64> = (0..n).map(|i| i as f64 / o.rate_hz).collect();
    let (delta, delta_dot) = x.sample(&time, o.duration_s);
    let mut z = Vec::with_capacity(n);
    z_along(e, &delta, 0.0, &mut z);
    let clean: Vec<f64> = (0..n).map(|i| e.force(delta[i], delta_dot[i], z[i])).collect();
    let rms = (clean.iter().map(|f| f * f).sum::<f64>() / n as f64).sqrt();
    let noise_std = o.noise * rms;
    let mut force = clean.clone();
    if noise_std > 0.0 {
        let dist = Normal::new(0.0, noise_std).map_err(|_| Error::param("noise", o.noise, "gives an invalid σ"))?;
        let mut rng = StdRng::seed_from_u64(o.seed ^ NOISE_STREAM);
        for f in &mut force {
            *f += rng.sample(dist);
        }
    }
    let record = Record::new(delta, force, Some(time))?;
    Ok(Synthetic { record, delta_dot, z, clean_force: clean, noise_std })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::{BoucWen, WangWen};

    fn bw() -> Element {
        Element::Bw(BoucWen { k: 2.0e5, alpha: 0.1, n: 1.0, beta: 300.0, gamma: 200.0, a: 1.0, b: 500.0 })
    }

    const CYCLES: Excitation = Excitation::Cycles { a0_m: 0.5e-3, a1_m: 10e-3, freq_hz: 1.0 };

    #[test]
    fn noise_has_the_requested_std() {
        let o = SynthOptions { duration_s: 200.0, noise: 0.05, ..Default::default() };
        let s = synthesize_full(&bw(), &CYCLES, &o).unwrap();
        let n = s.clean_force.len();
        assert_eq!(n, 20001);
        let rms = (s.clean_force.iter().map(|f| f * f).sum::<f64>() / n as f64).sqrt();
        assert!((s.noise_std - 0.05 * rms).abs() < 1e-9 * rms);
        let eps: Vec<f64> = s.record.force.iter().zip(&s.clean_force).map(|(a, b)| a - b).collect();
        let mean = eps.iter().sum::<f64>() / n as f64;
        let sd = (eps.iter().map(|e| (e - mean) * (e - mean)).sum::<f64>() / (n - 1) as f64).sqrt();
        // 20 000 draws: the sample std is within ~1 % (3 σ) of σ
        assert!((sd / s.noise_std - 1.0).abs() < 0.03, "{sd} vs {}", s.noise_std);
        assert!(mean.abs() < 0.03 * s.noise_std, "{mean}");
        // no noise: the clean force exactly
        let s0 = synthesize_full(&bw(), &CYCLES, &SynthOptions { noise: 0.0, ..o }).unwrap();
        assert_eq!(s0.record.force, s.clean_force);
        assert_eq!(s0.noise_std, 0.0);
    }

    #[test]
    fn sweep_instantaneous_frequency_runs_from_f0_to_f1() {
        let (f0, f1) = (0.2, 4.0);
        let o = SynthOptions { duration_s: 100.0, rate_hz: 200.0, noise: 0.0, seed: 1 };
        let x = Excitation::Sweep { f0_hz: f0, f1_hz: f1, amplitude_m: 5e-3 };
        let t: Vec<f64> = (0..o.samples()).map(|i| i as f64 / o.rate_hz).collect();
        let (d, v) = x.sample(&t, o.duration_s);
        assert_eq!(d[0], 0.0);
        // upward zero crossings, located linearly: their spacing is 1/f(t)
        let ups: Vec<f64> = (1..d.len())
            .filter(|&i| d[i - 1] < 0.0 && d[i] >= 0.0)
            .map(|i| t[i - 1] + (t[i] - t[i - 1]) * d[i - 1] / (d[i - 1] - d[i]))
            .collect();
        for w in ups.windows(2) {
            let mid = 0.5 * (w[0] + w[1]);
            let expect = f0 + (f1 - f0) * mid / o.duration_s;
            let got = 1.0 / (w[1] - w[0]);
            assert!((got / expect - 1.0).abs() < 2e-3, "at {mid} s: {got} Hz vs {expect} Hz");
        }
        // the envelope is X, and δ̇ is the derivative of δ
        let peak = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        assert!((peak - 5e-3).abs() < 1e-6, "{peak}");
        for i in (1..d.len() - 1).step_by(97) {
            let fd = (d[i + 1] - d[i - 1]) / (t[i + 1] - t[i - 1]);
            assert!((fd - v[i]).abs() < 5e-3 * 5e-3 * 2.0 * PI * f1, "{i}: {fd} vs {}", v[i]);
        }
    }

    #[test]
    fn cycles_envelope_grows_linearly() {
        let o = SynthOptions { duration_s: 40.0, rate_hz: 100.0, noise: 0.0, seed: 1 };
        let (a0, a1) = (1e-3, 9e-3);
        let x = Excitation::Cycles { a0_m: a0, a1_m: a1, freq_hz: 0.5 };
        let t: Vec<f64> = (0..o.samples()).map(|i| i as f64 / o.rate_hz).collect();
        let (d, v) = x.sample(&t, o.duration_s);
        assert_eq!(d[0], 0.0);
        // at the crests t = (k + 1/4)/f the sine is 1: δ = a(t)
        for k in 0..20 {
            let tc = (k as f64 + 0.25) / 0.5;
            let i = (tc * o.rate_hz).round() as usize;
            let a = a0 + (a1 - a0) * t[i] / o.duration_s;
            assert!((d[i] - a).abs() < 1e-12, "crest {k}: {} vs {a}", d[i]);
            // the rate there is the envelope's slope alone
            assert!((v[i] - (a1 - a0) / o.duration_s).abs() < 1e-12);
        }
    }

    #[test]
    fn random_has_the_requested_rms_and_band() {
        let o = SynthOptions { duration_s: 60.0, rate_hz: 100.0, noise: 0.0, seed: 1 };
        let x = Excitation::Random { f_max_hz: 3.0, rms_m: 4e-3, seed: 7 };
        let t: Vec<f64> = (0..o.samples()).map(|i| i as f64 / o.rate_hz).collect();
        let (d, v) = x.sample(&t, o.duration_s);
        assert_eq!(d[0], 0.0);
        let rms = (d.iter().map(|x| x * x).sum::<f64>() / d.len() as f64).sqrt();
        assert!((rms - 4e-3).abs() < 1e-15);
        // band-limited: |δ̇| ≤ 2π f_max Σ|coefficients| is loose; the RMS of
        // δ̇ of a flat spectrum up to f_max is 2π f_max/√3 · RMS(δ)
        let rms_v = (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
        let expect = 2.0 * PI * 3.0 / 3f64.sqrt() * 4e-3;
        assert!((rms_v / expect - 1.0).abs() < 0.15, "{rms_v} vs {expect}");
        // δ̇ is the derivative of δ
        for i in (1..d.len() - 1).step_by(89) {
            let fd = (d[i + 1] - d[i - 1]) / (t[i + 1] - t[i - 1]);
            assert!((fd - v[i]).abs() < 0.03 * expect, "{i}: {fd} vs {}", v[i]);
        }
    }

    #[test]
    fn same_seed_same_bits_other_seed_differs() {
        let e = Element::Ww(WangWen::default());
        let x = |seed| Excitation::Random { f_max_hz: 5.0, rms_m: 3e-3, seed };
        let o = SynthOptions { duration_s: 20.0, ..Default::default() };
        let a = synthesize(&e, &x(1), &o).unwrap();
        let b = synthesize(&e, &x(1), &o).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&a.delta), bits(&b.delta));
        assert_eq!(bits(&a.force), bits(&b.force));
        let c = synthesize(&e, &x(2), &o).unwrap();
        assert_ne!(a.delta, c.delta);
        let d = synthesize(&e, &x(1), &SynthOptions { seed: 2, ..o }).unwrap();
        assert_eq!(a.delta, d.delta);
        assert_ne!(a.force, d.force);
        assert_eq!(a.time.as_ref().unwrap()[1], 0.01);
        assert_eq!(a.len(), 2001);
    }

    #[test]
    fn bad_options_and_excitations_are_named() {
        let e = bw();
        let msg = |x: &Excitation, o: &SynthOptions| synthesize(&e, x, o).unwrap_err().to_string();
        let d = SynthOptions::default();
        assert!(msg(&CYCLES, &SynthOptions { noise: -1.0, ..d }).contains("`noise` = -1"));
        assert!(msg(&CYCLES, &SynthOptions { duration_s: f64::NAN, ..d }).contains("`duration_s`"));
        assert!(msg(&CYCLES, &SynthOptions { rate_hz: 0.0, ..d }).contains("`rate_hz`"));
        assert!(msg(&CYCLES, &SynthOptions { duration_s: 0.1, ..d }).contains("at least 20"));
        assert!(msg(&CYCLES, &SynthOptions { duration_s: 1e9, ..d }).contains("more than"));
        let x = Excitation::Sweep { f0_hz: 0.1, f1_hz: 60.0, amplitude_m: 1e-3 };
        assert!(msg(&x, &d).contains("`f1_hz` = 60") && msg(&x, &d).contains("Nyquist"));
        let x = Excitation::Random { f_max_hz: 0.01, rms_m: 1e-3, seed: 1 };
        assert!(msg(&x, &d).contains("`f_max_hz`"));
        let x = Excitation::Cycles { a0_m: -1e-3, a1_m: 1e-3, freq_hz: 1.0 };
        assert!(msg(&x, &d).contains("`a0_m`"));
        let bad = Element::Bw(BoucWen { alpha: 1.5, ..BoucWen::default() });
        assert!(synthesize(&bad, &CYCLES, &d).unwrap_err().to_string().contains(crate::hysteresis::Param::Alpha.name()));
    }
}
