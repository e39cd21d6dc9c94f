//! Ride comfort of a vertical acceleration record (SI inside, m/s²): the
//! frequency weightings of ISO 2631-1:1997 Annex A ([`Weighting`], W_k and
//! the W_b of ISO 2631-4:2001 / ISO 8041), and from them
//!
//! * ISO 2631-1:1997 §6: the weighted RMS a_w, the vibration dose value
//!   VDV = (∫ a_w(t)⁴ dt)^¼ and the crest factor max|a_w(t)| / a_w (W_k);
//! * EN 12299:2009: the continuous comfort C_Cz, the RMS of the W_b-weighted
//!   signal over consecutive 5 s windows, its 95th percentile a_ZP95 and
//!   the vertical part of the mean comfort index, N_MV = 6 a_ZP95;
//! * Sperling's ride index W_z (Sperling 1941, in the form UIC 513 and
//!   rail practice use), from the amplitude spectrum of the whole record.
//!
//! [`comfort`] computes them all ([`Comfort`]); [`comfort_all`] the same
//! for several records of one length and rate, planning each FFT and
//! evaluating each weighting's response once for all of them (a ride's nine
//! body accelerations: planning and the responses are most of the cost).
//!
//! # The weighting as a digital filter
//!
//! The weightings are analog filters whose band limit f₂ = 100 Hz lies
//! above the Nyquist frequency of a 100 Hz record, so they are applied in
//! the frequency domain ([`Weighting::apply`]): the mean is removed, the
//! record is zero-padded, transformed (realfft), each bin k multiplied by
//! H(2πi f_k), f_k = k f_s / M, and transformed back; the first N samples
//! are the weighted record. That is exact at every bin (a sine on a bin of
//! the padded length comes out scaled by |H| and shifted by arg H). The
//! padding, [`MIN_PAD_S`] seconds whatever the record's length, holds the filter's tail after the record's end,
//! so that the circular convolution of the DFT does not wrap the end of
//! the record into its start: the slowest pole of both weightings is the
//! 0.4 Hz high pass (Q = 1/√2, decay rate 2π·0.4/√2 = 1.78 s⁻¹), which has
//! decayed to e^{−1.78·20} ≈ 10⁻¹⁵ after 20 s. The total length is rounded
//! up to a product of 2, 3 and 5 (fast FFT sizes). The filter starts at
//! rest at the first sample, as a filter in the time domain would: the
//! first second or so carries its start transient. Removing the mean first
//! (H(0) = 0, so the mean contributes nothing in the steady state) keeps a
//! constant offset such as gravity from adding a step to that transient.
//! The Nyquist bin of an even length is multiplied by Re H(f_s/2) (a real
//! signal's Nyquist bin is real: the Hermitian mean of H and its mirror).

use crate::error::{Error, Result};
use realfft::num_complex::Complex64;
use realfft::RealFftPlanner;
use serde::Serialize;
use std::f64::consts::PI;

/// Duration of one EN 12299 comfort window (s).
pub const WINDOW_S: f64 = 5.0;
/// The percentile of the window RMS values of EN 12299 (a_ZP95).
pub const PERCENTILE: f64 = 0.95;
/// Sperling's band: spectral lines from `.0` to `.1` Hz, both inclusive.
pub const SPERLING_BAND_HZ: (f64, f64) = (0.5, 30.0);
/// The lowest sample rate [`comfort`] accepts (Hz): a Nyquist frequency of
/// at least the top of Sperling's band.
pub const MIN_RATE_HZ: f64 = 2.0 * SPERLING_BAND_HZ.1;
/// The zero padding of [`Weighting::apply`] (s): the weighting's impulse
/// response has decayed to 10⁻¹⁵ of its start within it.
pub const MIN_PAD_S: f64 = 20.0;

/// Quality factor Q₁ = 1/√2 of the band-limiting high and low passes
/// (Butterworth), ISO 2631-1:1997 Annex A.
const Q1: f64 = std::f64::consts::FRAC_1_SQRT_2;

/// A frequency weighting of ISO 2631-1:1997 Annex A, p = 2πif, ωᵢ = 2πfᵢ:
///
/// ```text
/// H(p) = K · H_h · H_l · H_t · H_s
/// H_h = p² / (p² + p ω₁/Q₁ + ω₁²)                       high pass
/// H_l = ω₂² / (p² + p ω₂/Q₁ + ω₂²)                      low pass
/// H_t = (1 + p/ω₃) / (1 + p/(Q₄ ω₄) + p²/ω₄²)            acceleration–velocity transition
/// H_s = (p² + p ω₅/Q₅ + ω₅²) / (p² + p ω₆/Q₆ + ω₆²)      upward step (gain ω₅²/ω₆² at 0 Hz)
/// ```
///
/// with Q₁ = 1/√2. In this form (the step's gain 1 at high frequency) the
/// parameters of the standards reproduce their tabulated weights: |W_k| =
/// 0.482 at 1 Hz and 1.036 at 8 Hz (ISO 2631-1 Table 3), |W_b| = 0.385 at
/// 1 Hz and 1.025 at 8 Hz (ISO 2631-4 / ISO 8041).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Weighting {
    /// f₁, corner of the band-limiting high pass (Hz; 0.4 for W_k and W_b).
    pub f1_hz: f64,
    /// f₂, corner of the band-limiting low pass (Hz; 100 for W_k and W_b).
    pub f2_hz: f64,
    /// f₃, the zero of the acceleration–velocity transition (Hz; 12.5 for
    /// W_k, 16 for W_b).
    pub f3_hz: f64,
    /// f₄, the pole pair of the transition (Hz; 12.5 for W_k, 16 for W_b).
    pub f4_hz: f64,
    /// Q₄, quality factor of the transition's poles (0.63 for W_k, 0.55 for W_b).
    pub q4: f64,
    /// f₅, the zero pair of the upward step (Hz; 2.37 for W_k, 2.5 for W_b).
    pub f5_hz: f64,
    /// Q₅, quality factor of the step's zeros (0.91 for W_k, 0.9 for W_b).
    pub q5: f64,
    /// f₆, the pole pair of the upward step (Hz; 3.35 for W_k, 4 for W_b).
    pub f6_hz: f64,
    /// Q₆, quality factor of the step's poles (0.91 for W_k, 0.95 for W_b).
    pub q6: f64,
    /// K, the overall gain (1 for W_k, 1.024 for W_b).
    pub gain: f64,
}

impl Weighting {
    /// W_b, the vertical weighting for rail vehicles of ISO 2631-4:2001
    /// (parameters of ISO 8041:2005 Table B.1), used by EN 12299:2009:
    /// f₁ = 0.4, f₂ = 100, f₃ = f₄ = 16 Hz, Q₄ = 0.55, f₅ = 2.5 Hz, Q₅ = 0.9,
    /// f₆ = 4 Hz, Q₆ = 0.95, K = 1.024.
    pub const fn wb() -> Self {
        Weighting { f1_hz: 0.4, f2_hz: 100.0, f3_hz: 16.0, f4_hz: 16.0, q4: 0.55, f5_hz: 2.5, q5: 0.9, f6_hz: 4.0, q6: 0.95, gain: 1.024 }
    }

    /// W_k, the vertical weighting of ISO 2631-1:1997 Table A.2: f₁ = 0.4,
    /// f₂ = 100, f₃ = f₄ = 12.5 Hz, Q₄ = 0.63, f₅ = 2.37 Hz, Q₅ = 0.91,
    /// f₆ = 3.35 Hz, Q₆ = 0.91, K = 1.
    pub const fn wk() -> Self {
        Weighting { f1_hz: 0.4, f2_hz: 100.0, f3_hz: 12.5, f4_hz: 12.5, q4: 0.63, f5_hz: 2.37, q5: 0.91, f6_hz: 3.35, q6: 0.91, gain: 1.0 }
    }

    /// The complex response H(2πi f) at `f_hz` (the type's equation).
    pub fn response(&self, f_hz: f64) -> Complex64 {
        let p = Complex64::new(0.0, 2.0 * PI * f_hz);
        let w = |f: f64| 2.0 * PI * f;
        let (w1, w2, w3, w4, w5, w6) = (w(self.f1_hz), w(self.f2_hz), w(self.f3_hz), w(self.f4_hz), w(self.f5_hz), w(self.f6_hz));
        let one = Complex64::new(1.0, 0.0);
        let hh = p * p / (p * p + p * (w1 / Q1) + w1 * w1);
        let hl = Complex64::new(w2 * w2, 0.0) / (p * p + p * (w2 / Q1) + w2 * w2);
        let ht = (one + p / w3) / (one + p / (self.q4 * w4) + p * p / (w4 * w4));
        let hs = (p * p + p * (w5 / self.q5) + w5 * w5) / (p * p + p * (w6 / self.q6) + w6 * w6);
        hh * hl * ht * hs * self.gain
    }

    /// The weight |H(2πi f)| at `f_hz`.
    pub fn magnitude(&self, f_hz: f64) -> f64 {
        self.response(f_hz).norm()
    }

    /// The weighted record, sampled at `rate_hz` (Hz), in the frequency
    /// domain: mean removed, zero-padded, each bin multiplied by H (module
    /// docs). The result has the record's length. Errors for a rate that is
    /// not finite and positive or a sample that is not finite.
    pub fn apply(&self, signal: &[f64], rate_hz: f64) -> Result<Vec<f64>> {
        Workspace::default().apply(self, signal, rate_hz)
    }
}

/// The lengths of a record's spectrum ([`Workspace::spectrum`]): the
/// record's n samples, padded to m; the m/2 + 1 bins are the workspace's.
#[derive(Debug, Clone, Copy)]
struct Spectrum {
    n: usize,
    m: usize,
}

/// FFT plans, weighting responses and buffers kept between records: a
/// record of a length and rate seen before reuses them (the same plans
/// and the same numbers, so the results are those of a fresh start, bit
/// for bit), and the buffers' pages are touched once, not once per FFT.
#[derive(Default)]
struct Workspace {
    planner: RealFftPlanner<f64>,
    /// (weighting, padded length, rate) → the factor of each bin.
    responses: Vec<(Weighting, usize, f64, Vec<Complex64>)>,
    /// The padded record (the forward FFT's input, which it overwrites).
    real: Vec<f64>,
    /// The record's spectrum ([`Workspace::spectrum`]).
    bins: Vec<Complex64>,
    /// A weighted copy of `bins` (the inverse FFT's input, which it overwrites).
    work: Vec<Complex64>,
    /// The FFTs' scratch.
    scratch: Vec<Complex64>,
    /// The weighted record ([`Workspace::comfort`]).
    out: Vec<f64>,
}

impl Workspace {
    /// Where in `responses` the factor of each bin of a padded length `m`
    /// at `rate_hz` is: H(f_k), real at 0 Hz and at the Nyquist bin of an
    /// even length ([`Weighting`]).
    fn response(&mut self, w: &Weighting, m: usize, rate_hz: f64) -> usize {
        match self.responses.iter().position(|(v, len, r, _)| v == w && *len == m && *r == rate_hz) {
            Some(i) => i,
            None => {
                let bins = m / 2 + 1;
                let last = bins - 1;
                let h = (0..bins)
                    .map(|k| {
                        let h = w.response(k as f64 * rate_hz / m as f64);
                        if k == 0 || (k == last && m % 2 == 0) { Complex64::new(h.re, 0.0) } else { h }
                    })
                    .collect();
                self.responses.push((*w, m, rate_hz, h));
                self.responses.len() - 1
            }
        }
    }

    /// [`Weighting::apply`].
    fn apply(&mut self, w: &Weighting, signal: &[f64], rate_hz: f64) -> Result<Vec<f64>> {
        let spec = self.spectrum(signal, rate_hz)?;
        let mut out = Vec::new();
        self.weighted(w, spec, rate_hz, &mut out)?;
        Ok(out)
    }

    /// The spectrum of the record, mean removed and zero-padded, into
    /// `bins`, that [`Workspace::weighted`] filters: one forward FFT
    /// serves every weighting of the record.
    fn spectrum(&mut self, signal: &[f64], rate_hz: f64) -> Result<Spectrum> {
        check_rate(rate_hz, 0.0)?;
        check_finite(signal)?;
        let n = signal.len();
        if n == 0 {
            return Ok(Spectrum { n, m: 0 });
        }
        // the filter's tail dies within MIN_PAD_S whatever the record's
        // length (capped at 2²⁶ samples, reached only above 3 MHz)
        let pad = ((MIN_PAD_S * rate_hz).ceil() as usize).min(1 << 26);
        let m = fast_len(n.saturating_add(pad));
        let mean = signal.iter().sum::<f64>() / n as f64;
        let forward = self.planner.plan_fft_forward(m);
        self.real.clear();
        self.real.extend(signal.iter().map(|s| s - mean));
        self.real.resize(m, 0.0);
        self.bins.resize(m / 2 + 1, Complex64::default());
        self.scratch.resize(forward.get_scratch_len().max(self.scratch.len()), Complex64::default());
        forward.process_with_scratch(&mut self.real, &mut self.bins, &mut self.scratch).map_err(|e| Error::Input(format!("FFT: {e}")))?;
        Ok(Spectrum { n, m })
    }

    /// The record of the last [`Workspace::spectrum`] through `w`, into
    /// `out` (its n samples).
    fn weighted(&mut self, w: &Weighting, spec: Spectrum, rate_hz: f64, out: &mut Vec<f64>) -> Result<()> {
        let Spectrum { n, m } = spec;
        out.clear();
        if n == 0 {
            return Ok(());
        }
        let inverse = self.planner.plan_fft_inverse(m);
        let at = self.response(w, m, rate_hz);
        let h = &self.responses[at].3;
        self.work.clear();
        self.work.extend(self.bins.iter().zip(h).map(|(c, h)| c * h));
        let last = self.work.len() - 1;
        self.work[0].im = 0.0;
        if m % 2 == 0 {
            self.work[last].im = 0.0;
        }
        out.resize(m, 0.0);
        self.scratch.resize(inverse.get_scratch_len().max(self.scratch.len()), Complex64::default());
        inverse.process_with_scratch(&mut self.work, out, &mut self.scratch).map_err(|e| Error::Input(format!("inverse FFT: {e}")))?;
        out.truncate(n);
        out.iter_mut().for_each(|v| *v /= m as f64);
        Ok(())
    }

    /// [`sperling_wz`]. It uses the workspace's `real` and `bins` for its
    /// own FFT: a [`Workspace::weighted`] after it needs a new
    /// [`Workspace::spectrum`].
    fn sperling_wz(&mut self, signal: &[f64], rate_hz: f64) -> Result<f64> {
        check_rate(rate_hz, MIN_RATE_HZ)?;
        check_finite(signal)?;
        let n = signal.len();
        if n < 2 {
            return Err(Error::Input(format!("{n} samples: Sperling's index needs at least 2")));
        }
        // the longest prefix, at most 0.1 % shorter, whose length has only
        // small prime factors: a ride's n = T·f_s + 1 samples (360 001 for
        // an hour at 100 Hz) would otherwise go through Bluestein's
        // algorithm, 60 % slower and 50 MB larger
        let n = (n - n / 1000..=n).rev().find(|&m| smooth(m, &[2, 3, 5, 7, 11, 13])).unwrap_or(n);
        let fft = self.planner.plan_fft_forward(n);
        self.real.clear();
        self.real.extend_from_slice(&signal[..n]);
        self.bins.resize(n / 2 + 1, Complex64::default());
        self.scratch.resize(fft.get_scratch_len().max(self.scratch.len()), Complex64::default());
        fft.process_with_scratch(&mut self.real, &mut self.bins, &mut self.scratch).map_err(|e| Error::Input(format!("FFT: {e}")))?;
        let spec = &self.bins;
        let df = rate_hz / n as f64;
        // the band's lines, both ends inclusive (a relative 1e-9 for rounding)
        let lo = ((SPERLING_BAND_HZ.0 / df) * (1.0 - 1e-9)).ceil().max(1.0) as usize;
        let hi = (((SPERLING_BAND_HZ.1 / df) * (1.0 + 1e-9)).floor() as usize).min(spec.len() - 1);
        let sum: f64 = (lo..=hi)
            .map(|k| {
                let nyquist = n % 2 == 0 && k == n / 2;
                let a_cm = 100.0 * spec[k].norm() * if nyquist { 1.0 } else { 2.0 } / n as f64;
                (a_cm * sperling_b(k as f64 * df)).powi(3)
            })
            .sum();
        Ok(sum.powf(0.1))
    }

    /// [`comfort`].
    fn comfort(&mut self, signal: &[f64], rate_hz: f64) -> Result<Comfort> {
        check_rate(rate_hz, MIN_RATE_HZ)?;
        check_finite(signal)?;
        let n = signal.len();
        let window = (WINDOW_S * rate_hz).round() as usize;
        if n < window {
            return Err(Error::Input(format!(
                "record of {n} samples ({:.3} s at {rate_hz} Hz) is shorter than one {WINDOW_S} s comfort window: at least {window} samples are needed",
                n as f64 / rate_hz
            )));
        }
        // one forward FFT for both weightings, one buffer for their outputs
        let spec = self.spectrum(signal, rate_hz)?;
        let mut weighted = std::mem::take(&mut self.out);
        self.weighted(&Weighting::wk(), spec, rate_hz, &mut weighted)?;
        let aw = &weighted;
        let a_w = rms(aw);
        let vdv = (aw.iter().map(|v| v.powi(4)).sum::<f64>() / rate_hz).powf(0.25);
        let peak = aw.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let crest = if a_w > 0.0 { peak / a_w } else { f64::NAN };
        self.weighted(&Weighting::wb(), spec, rate_hz, &mut weighted)?;
        let cc: Vec<f64> = weighted.chunks_exact(window).map(rms).collect();
        self.out = weighted;
        let azp95 = percentile(&cc, PERCENTILE);
        Ok(Comfort {
            sperling_wz: self.sperling_wz(signal, rate_hz)?,
            iso2631_aw_mps2: a_w,
            iso2631_vdv_mps1_75: vdv,
            iso2631_crest_factor: crest,
            en12299_azp95_mps2: azp95,
            en12299_nmv_vertical: 6.0 * azp95,
            en12299_cc_mps2: cc,
            window_s: window as f64 / rate_hz,
        })
    }
}

/// Whether `m` > 0 has no prime factor outside `primes`.
fn smooth(m: usize, primes: &[usize]) -> bool {
    let mut r = m;
    for &p in primes {
        while r > 0 && r % p == 0 {
            r /= p;
        }
    }
    r == 1
}

/// The smallest length ≥ `n` whose only prime factors are 2, 3 and 5.
fn fast_len(n: usize) -> usize {
    (n.max(1)..).find(|&m| smooth(m, &[2, 3, 5])).expect("smooth numbers are unbounded")
}

/// A sample rate that is finite and at least `min` Hz (and > 0).
fn check_rate(rate_hz: f64, min: f64) -> Result<()> {
    if !(rate_hz.is_finite() && rate_hz > 0.0) {
        return Err(Error::param("sample rate (Hz)", rate_hz, "must be a finite frequency > 0 Hz"));
    }
    if rate_hz < min {
        return Err(Error::param(
            "sample rate (Hz)",
            rate_hz,
            format!(
                "must be at least {min} Hz: Sperling's band {}–{} Hz needs a Nyquist frequency of at least {} Hz",
                SPERLING_BAND_HZ.0, SPERLING_BAND_HZ.1, SPERLING_BAND_HZ.1
            ),
        ));
    }
    Ok(())
}

/// Every sample finite; the error names the first that is not (1-based).
fn check_finite(signal: &[f64]) -> Result<()> {
    match signal.iter().position(|v| !v.is_finite()) {
        Some(i) => Err(Error::Input(format!("sample {} is {}: every sample must be a finite number", i + 1, signal[i]))),
        None => Ok(()),
    }
}

/// Sperling's vertical frequency factor (Sperling 1941; the form of
/// UIC 513 and rail practice, f in Hz):
///
/// ```text
/// B(f) = 0.588 √((1.911 f² + (0.25 f²)²) / ((1 − 0.277 f²)² + (1.563 f − 0.0368 f³)²))
/// ```
pub fn sperling_b(f_hz: f64) -> f64 {
    let f2 = f_hz * f_hz;
    let num = 1.911 * f2 + (0.25 * f2).powi(2);
    let den = (1.0 - 0.277 * f2).powi(2) + (1.563 * f_hz - 0.0368 * f2 * f_hz).powi(2);
    0.588 * (num / den).sqrt()
}

/// Sperling's ride index of a vertical acceleration record (m/s²) sampled
/// at `rate_hz`:
///
/// ```text
/// W_z = (Σᵢ (aᵢ B(fᵢ))³)^{1/10}
/// ```
///
/// over the lines fᵢ = k f_s / N of the one-sided amplitude spectrum of
/// the whole record (rectangular window, no padding; N the longest prefix
/// of the record, at most 0.1 % shorter, whose length has no prime factor
/// above 13, for a fast FFT) with 0.5 ≤ fᵢ ≤ 30 Hz,
/// aᵢ = 2|X_k|/N the peak amplitude of line i in cm/s² (|X_k|/N at the
/// Nyquist line of an even N), B from [`sperling_b`]. A sine of 1 m/s²
/// peak at 1 Hz gives W_z = 3.21; W_z scales as the amplitude to the power
/// 0.3. The rate must be at least [`MIN_RATE_HZ`]; samples finite.
pub fn sperling_wz(signal: &[f64], rate_hz: f64) -> Result<f64> {
    Workspace::default().sperling_wz(signal, rate_hz)
}

/// The `p` quantile (0 ≤ p ≤ 1) of `values` by linear interpolation
/// between order statistics: sorted x₀ ≤ … ≤ x_{n−1}, rank h = (n − 1) p,
/// x_⌊h⌋ + (h − ⌊h⌋)(x_⌊h⌋₊₁ − x_⌊h⌋) (Hyndman & Fan's type 7, the
/// default of numpy and R). NaN for no values.
pub fn percentile(values: &[f64], p: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * p.clamp(0.0, 1.0);
    let i = h.floor() as usize;
    match v.get(i + 1) {
        Some(next) => v[i] + (h - i as f64) * (next - v[i]),
        None => v[i],
    }
}

/// The comfort indices of one vertical acceleration record ([`comfort`]).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comfort {
    /// Sperling's ride index W_z ([`sperling_wz`]; dimensionless).
    pub sperling_wz: f64,
    /// ISO 2631-1:1997 §6.1: weighted RMS a_w of the W_k-weighted record
    /// over its whole length (m/s²).
    pub iso2631_aw_mps2: f64,
    /// ISO 2631-1:1997 §6.3.2: vibration dose value VDV = (Σ a_w(t)⁴ Δt)^¼
    /// over the whole record, W_k (m/s^1.75).
    pub iso2631_vdv_mps1_75: f64,
    /// ISO 2631-1:1997 §6.2.1: crest factor max|a_w(t)| / a_w, W_k
    /// (dimensionless; NaN, null in JSON, when a_w = 0).
    pub iso2631_crest_factor: f64,
    /// EN 12299:2009: a_ZP95, the 95th percentile ([`percentile`]) of the
    /// continuous comfort values [`Self::en12299_cc_mps2`] (m/s²).
    pub en12299_azp95_mps2: f64,
    /// EN 12299:2009: the vertical part of the mean comfort index,
    /// N_MV,z = 6 a_ZP95 (dimensionless).
    pub en12299_nmv_vertical: f64,
    /// EN 12299:2009: the continuous comfort C_Cz, the RMS of the
    /// W_b-weighted record over consecutive windows of [`Self::window_s`],
    /// one value per window, from the first sample (m/s²).
    pub en12299_cc_mps2: Vec<f64>,
    /// The length of one comfort window (s): round(5 s · f_s) samples over
    /// f_s, 5 s when 5 f_s is a whole number.
    pub window_s: f64,
}

/// The JSON keys of [`Comfort`]'s six scalar indices, in the order of its
/// fields (the 5 s series, `en12299_cc_mps2`, apart).
pub const INDEX_KEYS: [&str; 6] =
    ["sperling_wz", "iso2631_aw_mps2", "iso2631_vdv_mps1_75", "iso2631_crest_factor", "en12299_azp95_mps2", "en12299_nmv_vertical"];

impl Comfort {
    /// The six scalar indices by their key ([`INDEX_KEYS`]).
    pub fn indices(&self) -> [(&'static str, f64); 6] {
        let v = [
            self.sperling_wz,
            self.iso2631_aw_mps2,
            self.iso2631_vdv_mps1_75,
            self.iso2631_crest_factor,
            self.en12299_azp95_mps2,
            self.en12299_nmv_vertical,
        ];
        std::array::from_fn(|i| (INDEX_KEYS[i], v[i]))
    }

    /// The scalar index named `key` (a key of [`Comfort::indices`]); NaN
    /// for another name.
    pub fn index(&self, key: &str) -> f64 {
        self.indices().iter().find(|(k, _)| *k == key).map_or(f64::NAN, |(_, v)| *v)
    }
}

/// RMS of a slice (0 for none).
fn rms(x: &[f64]) -> f64 {
    if x.is_empty() {
        0.0
    } else {
        (x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt()
    }
}

/// The comfort indices of a vertical acceleration record (m/s²) sampled at
/// `rate_hz` ([`Comfort`]): W_k-weighted a_w, VDV and crest factor of
/// ISO 2631-1:1997; W_b-weighted continuous comfort C_Cz over consecutive
/// 5 s windows, a_ZP95 and N_MV,z = 6 a_ZP95 of EN 12299:2009; Sperling's
/// W_z. The weightings are applied by [`Weighting::apply`].
///
/// A window is round(5 s · f_s) samples; a trailing partial window is
/// dropped (it enters a_w, VDV, the crest factor and W_z, which use the
/// whole record). EN 12299 takes a_ZP95 over the 60 windows of each
/// 5 minutes; here it is over all windows of the record (the same for a
/// 5-minute record), and only the vertical direction is evaluated, so
/// N_MV,z is the vertical term of N_MV = 6 √(a_XP95² + a_YP95² + a_ZP95²).
///
/// Errors (input errors): a rate below [`MIN_RATE_HZ`] or not finite; a
/// sample that is not finite; a record shorter than one 5 s window.
pub fn comfort(signal: &[f64], rate_hz: f64) -> Result<Comfort> {
    Workspace::default().comfort(signal, rate_hz)
}

/// [`comfort`] of each of `signals`, all sampled at `rate_hz`: the same
/// results, bit for bit, with the FFTs planned and the weightings'
/// responses evaluated once per record length instead of once per record.
/// One result per signal, in order, so that the caller can name the one
/// that fails.
pub fn comfort_all(signals: &[&[f64]], rate_hz: f64) -> Vec<Result<Comfort>> {
    let mut ws = Workspace::default();
    signals.iter().map(|s| ws.comfort(s, rate_hz)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::SQRT_2;

    /// A sine of peak `a` at `f` Hz, `secs` long at `rate` Hz.
    fn sine(a: f64, f: f64, rate: f64, secs: f64) -> Vec<f64> {
        let n = (secs * rate).round() as usize;
        (0..n).map(|i| a * (2.0 * PI * f * i as f64 / rate).sin()).collect()
    }

    /// |H|² as the product of each factor's |num|²/|den|², in real
    /// arithmetic (ω = 2πf): independent of [`Weighting::response`]'s
    /// complex code.
    fn magnitude_real(w: &Weighting, f: f64) -> f64 {
        let om = 2.0 * PI * f;
        let o = |fi: f64| 2.0 * PI * fi;
        let o2 = om * om;
        let (w1, w2, w3, w4, w5, w6) = (o(w.f1_hz), o(w.f2_hz), o(w.f3_hz), o(w.f4_hz), o(w.f5_hz), o(w.f6_hz));
        let q1 = 1.0 / 2f64.sqrt();
        let hh = o2 * o2 / ((w1 * w1 - o2).powi(2) + (om * w1 / q1).powi(2));
        let hl = w2.powi(4) / ((w2 * w2 - o2).powi(2) + (om * w2 / q1).powi(2));
        let ht = (1.0 + o2 / (w3 * w3)) / ((1.0 - o2 / (w4 * w4)).powi(2) + (om / (w.q4 * w4)).powi(2));
        let hs = ((w5 * w5 - o2).powi(2) + (om * w5 / w.q5).powi(2)) / ((w6 * w6 - o2).powi(2) + (om * w6 / w.q6).powi(2));
        w.gain * (hh * hl * ht * hs).sqrt()
    }

    #[test]
    fn wk_matches_iso_2631_1_table_3() {
        // ISO 2631-1:1997 Table 3, W_k × 1000 at the nominal one-third
        // octave frequencies. The table gives 3 digits (rounding ±0.5);
        // the formula at the nominal frequencies differs from it by at
        // most 0.7 (at 16 Hz), so one unit of the last digit is asserted,
        // 0.13 % at 16 Hz and far inside the 1 % the task allows below 20 Hz.
        let wk = Weighting::wk();
        for (f, table) in [(0.5, 418.0), (1.0, 482.0), (2.0, 531.0), (4.0, 967.0), (8.0, 1036.0), (16.0, 768.0), (31.5, 405.0)] {
            let got = 1000.0 * wk.magnitude(f);
            assert!((got - table).abs() <= 1.0, "W_k at {f} Hz: {got:.2}, table {table}");
        }
    }

    #[test]
    fn wb_matches_the_published_values() {
        // ISO 2631-4 / ISO 8041 values of W_b given to 3–4 digits:
        // asserted to half a unit of the last digit given
        let wb = Weighting::wb();
        for (f, v, tol) in [(1.0, 0.385, 5e-4), (8.0, 1.025, 5e-4), (15.915, 0.8126, 5e-5)] {
            let got = wb.magnitude(f);
            assert!((got - v).abs() <= tol, "W_b at {f} Hz: {got:.5}, expected {v}");
        }
    }

    #[test]
    fn complex_and_real_magnitudes_agree() {
        // two codes of one formula: agreement to rounding (1e-12 relative)
        for w in [Weighting::wk(), Weighting::wb()] {
            for i in 0..=120 {
                let f = 0.05 * 10f64.powf(i as f64 / 40.0); // 0.05 … 50 Hz
                let (c, r) = (w.magnitude(f), magnitude_real(&w, f));
                assert!((c / r - 1.0).abs() < 1e-12, "{f} Hz: {c} vs {r}");
            }
        }
    }

    /// Weighted RMS over input RMS of a sine at `f` Hz, 200 s at `rate`.
    fn gain_of_apply(w: &Weighting, f: f64, rate: f64) -> f64 {
        let x = sine(1.0, f, rate, 200.0);
        rms(&w.apply(&x, rate).unwrap()) / rms(&x)
    }

    #[test]
    fn the_digital_weighting_has_the_analog_gain() {
        // 200 s: every test frequency (0.5 … 31.5 Hz) is an exact bin of
        // the record (0.005 Hz lines). The filter starts at rest, so its
        // start transient (the 0.4 Hz high pass: e-fold 0.56 s) enters the
        // RMS; measured: 0.18 % low at 0.5 Hz, 0.05 % at 1 Hz, below 0.03 %
        // from 2 Hz up (3e-5 at 31.5 Hz), at 200 Hz and at 100 Hz alike
        // (where f₂ = 100 Hz lies above the Nyquist frequency). Asserted:
        // 1 % at every frequency (the task's bound below 20 Hz).
        for rate in [200.0, 100.0] {
            for w in [Weighting::wk(), Weighting::wb()] {
                for f in [0.5, 1.0, 2.0, 4.0, 8.0, 16.0, 31.5] {
                    let (got, want) = (gain_of_apply(&w, f, rate), w.magnitude(f));
                    assert!((got / want - 1.0).abs() < 0.01, "rate {rate}, {f} Hz: {got} vs |W| {want}");
                }
            }
        }
    }

    #[test]
    fn the_end_does_not_wrap_into_the_start() {
        // a burst in the last second and silence before: without padding,
        // the circular convolution would carry the burst's response into
        // the first samples (the record's end is their immediate past: of
        // the order of the peak). With it the first second stays at rest:
        // measured 8e-7 of the burst's peak response (what is left is the
        // band limit's ripple at the Nyquist frequency); asserted 1e-5.
        let rate = 100.0;
        let mut x = vec![0.0; 1000];
        for (i, v) in x.iter_mut().enumerate().skip(900) {
            *v = (2.0 * PI * 4.0 * i as f64 / rate).sin();
        }
        let y = Weighting::wk().apply(&x, rate).unwrap();
        let peak = y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let head = y[..100].iter().fold(0.0f64, |m, v| m.max(v.abs()));
        assert!(head < 1e-5 * peak, "head {head}, peak {peak}");
    }

    #[test]
    fn sperling_of_a_unit_sine_at_1_hz_and_its_scaling() {
        // the task's value 3.21 (±0.005): B(1) = 0.48912, (100 B(1))^0.3 = 3.2124
        let x = sine(1.0, 1.0, 100.0, 60.0);
        let wz = sperling_wz(&x, 100.0).unwrap();
        assert!((wz - 3.21).abs() < 0.005, "{wz}");
        // W_z ∝ a^0.3 exactly (a linear spectrum, cubed, to the 1/10)
        let wz2 = sperling_wz(&sine(2.5, 1.0, 100.0, 60.0), 100.0).unwrap();
        assert!((wz2 / wz - 2.5f64.powf(0.3)).abs() < 1e-12, "{wz2} / {wz}");
        // lines outside 0.5–30 Hz do not count
        let out = sperling_wz(&sine(1.0, 40.0, 100.0, 60.0), 100.0).unwrap();
        assert!(out < 1e-3, "{out}");
        assert!(sperling_wz(&x, 50.0).unwrap_err().to_string().contains("at least 60 Hz"));
        // a ride's record has T·f_s + 1 samples (6001, with the prime
        // factor 17): the spectrum is taken of its first 6000, where the
        // sine sits on a line again, and gives the same index to rounding
        let mut x1 = x.clone();
        x1.push(0.0);
        let wz1 = sperling_wz(&x1, 100.0).unwrap();
        assert!((wz1 - wz).abs() < 1e-12 * wz, "{wz1} vs {wz}");
        assert!(smooth(6000, &[2, 3, 5, 7, 11, 13]) && !smooth(6001, &[2, 3, 5, 7, 11, 13]));
    }

    #[test]
    fn iso_2631_and_en_12299_indices_of_a_sine_follow_their_closed_forms() {
        // A sine of peak A at f: a_w = A|W_k|/√2 and VDV = A|W_k| (3T/8)^¼
        // (the mean of sin⁴ is 3/8). The filter's start transient (it
        // starts at rest) moves them by 4e-4 and 3e-4 (measured) at 4 Hz
        // over 100 s; asserted 0.2 %.
        let (a, f, rate, secs) = (1.5, 4.0, 200.0, 100.0);
        let c = comfort(&sine(a, f, rate, secs), rate).unwrap();
        let wk = Weighting::wk().magnitude(f);
        let close = |got: f64, want: f64, tol: f64, what: &str| assert!((got / want - 1.0).abs() < tol, "{what}: {got} vs {want}");
        close(c.iso2631_aw_mps2, a * wk / SQRT_2, 2e-3, "a_w");
        close(c.iso2631_vdv_mps1_75, a * wk * (3.0 * secs / 8.0).powf(0.25), 2e-3, "VDV");
        // EN 12299: every full window of a stationary sine has its weighted
        // RMS; only the first carries the start transient (1 % low), and
        // the 95th percentile interpolates between the top two windows, so
        // a_ZP95 is the weighted RMS (measured to 1e-6; asserted 1e-4);
        // N_MV = 6 a_ZP95 exactly
        assert_eq!(c.en12299_cc_mps2.len(), 20);
        assert_eq!(c.window_s, 5.0);
        close(c.en12299_azp95_mps2, a * Weighting::wb().magnitude(f) / SQRT_2, 1e-4, "a_ZP95");
        assert_eq!(c.en12299_nmv_vertical, 6.0 * c.en12299_azp95_mps2);
    }

    #[test]
    fn the_crest_factor_of_a_sine_is_root_2() {
        // The crest factor of a steady sine is √2. Switched on at once, the
        // weighted record overshoots by 2.5 % in its first half second (the
        // start transient of the filter at rest, as in the time domain), so
        // the sine fades in over τ = 4 s, w(t) = sin²(πt/2τ), which lowers
        // the mean square by the known 5τ/8T (∫₀^τ w² = 3τ/8): crest =
        // √2/√(1 − 5τ/8T). Left: the transient of the slow fade-in,
        // measured 3e-4; asserted 1e-3.
        let (f, rate, secs, tau) = (4.0, 200.0, 100.0, 4.0);
        let x: Vec<f64> = sine(1.0, f, rate, secs)
            .iter()
            .enumerate()
            .map(|(i, v)| {
                let t = i as f64 / rate;
                if t < tau { v * (PI * t / (2.0 * tau)).sin().powi(2) } else { *v }
            })
            .collect();
        let c = comfort(&x, rate).unwrap();
        let want = SQRT_2 / (1.0 - 5.0 * tau / (8.0 * secs)).sqrt();
        assert!((c.iso2631_crest_factor / want - 1.0).abs() < 1e-3, "crest {} vs {want}", c.iso2631_crest_factor);
    }

    #[test]
    fn comfort_all_is_comfort_of_each() {
        // shared plans and responses change nothing: equal bit for bit,
        // for records of one length and of another
        let a = sine(1.0, 2.0, 100.0, 12.3);
        let b: Vec<f64> = sine(0.5, 7.0, 100.0, 12.3).iter().zip(&a).map(|(x, y)| x + 0.1 * y * y).collect();
        let c = sine(0.8, 1.3, 100.0, 7.0);
        let all = comfort_all(&[&a, &b, &c, &a], 100.0).into_iter().collect::<Result<Vec<_>>>().unwrap();
        for (got, x) in all.iter().zip([&a, &b, &c, &a]) {
            assert_eq!(*got, comfort(x, 100.0).unwrap());
        }
        let short = comfort_all(&[&a, &[1.0; 10]], 100.0);
        assert!(short[0].is_ok() && short[1].as_ref().unwrap_err().to_string().contains("shorter than one 5 s"));
    }

    #[test]
    fn a_trailing_partial_window_is_dropped() {
        let c = comfort(&sine(1.0, 2.0, 100.0, 12.3), 100.0).unwrap();
        assert_eq!(c.en12299_cc_mps2.len(), 2);
    }

    #[test]
    fn percentile_interpolates_between_order_statistics() {
        let v = [5.0, 1.0, 4.0, 2.0, 3.0];
        assert_eq!(percentile(&v, 0.5), 3.0);
        assert_eq!(percentile(&v, 0.95), 4.8); // h = 3.8: 4 + 0.8·(5 − 4)
        assert_eq!(percentile(&v, 1.0), 5.0);
        assert_eq!(percentile(&[7.0], 0.95), 7.0);
        assert!(percentile(&[], 0.95).is_nan());
    }

    #[test]
    fn bad_records_are_input_errors_naming_the_problem() {
        let e = comfort(&sine(1.0, 1.0, 100.0, 4.0), 100.0).unwrap_err();
        assert!(e.is_input_error() && e.to_string().contains("shorter than one 5 s comfort window: at least 500 samples"), "{e}");
        let mut x = sine(1.0, 1.0, 100.0, 10.0);
        x[41] = f64::NAN;
        let e = comfort(&x, 100.0).unwrap_err();
        assert!(e.is_input_error() && e.to_string().contains("sample 42 is NaN"), "{e}");
        let e = comfort(&sine(1.0, 1.0, 50.0, 10.0), 50.0).unwrap_err();
        assert!(e.is_input_error() && e.to_string().contains("must be at least 60 Hz"), "{e}");
        let e = Weighting::wk().apply(&[1.0, 2.0], f64::NAN).unwrap_err();
        assert!(e.is_input_error() && e.to_string().contains("finite frequency"), "{e}");
    }
}
