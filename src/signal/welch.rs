//! Welch's averaged periodogram with MATLAB `pwelch`'s defaults:
//!
//! * the signal is cut into 8 segments with 50 % overlap: segment length
//!   L = ⌊N / 4.5⌋, overlap ⌊L/2⌋, K = ⌊(N − overlap)/(L − overlap)⌋
//!   segments (trailing samples unused);
//! * symmetric Hamming window w(j) = 0.54 − 0.46 cos(2πj/(L − 1));
//! * nfft = max(256, 2^⌈log₂ L⌉), zero padding;
//! * no detrending; one-sided PSD in unit²/Hz:
//!   P(f_k) = c_k Σ_segments |X_k|² / (K f_s Σ w²), c_k = 2 except at DC and
//!   Nyquist (c = 1), f_k = k f_s / nfft, k = 0 … nfft/2.
//!
//! Reference: P. D. Welch, IEEE Trans. Audio Electroacoust. 15 (1967)
//! 70–73; MathWorks, `pwelch` documentation (defaults).

use crate::error::{Error, Result};
use realfft::num_complex::Complex;
use realfft::{RealFftPlanner, RealToComplex};
use std::sync::Arc;

/// A one-sided power spectral density.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    /// Frequencies (Hz).
    pub freq: Vec<f64>,
    /// Density (unit²/Hz).
    pub density: Vec<f64>,
}

/// Segmenting of a signal of length `n` as pwelch does by default:
/// (segment length, overlap, number of segments, nfft).
pub fn pwelch_layout(n: usize) -> (usize, usize, usize, usize) {
    let l = (n as f64 / 4.5).floor() as usize;
    let overlap = l / 2;
    let k = if l > overlap { (n - overlap) / (l - overlap) } else { 0 };
    let nfft = l.next_power_of_two().max(256);
    (l, overlap, k, nfft)
}

/// Welch PSD of `x` sampled at `fs` (Hz) with MATLAB pwelch's defaults.
pub fn welch(x: &[f64], fs: f64) -> Result<Psd> {
    let (l, overlap, _segments, nfft) = pwelch_layout(x.len());
    welch_with(x, fs, l, overlap, nfft)
}

/// Welch PSD with an explicit segment length, overlap and nfft (Hamming window).
pub fn welch_with(x: &[f64], fs: f64, seg: usize, overlap: usize, nfft: usize) -> Result<Psd> {
    Welch::new(fs, seg, overlap, nfft)?.psd(x)
}

/// Welch PSDs of many records with one layout (segment, overlap, nfft,
/// rate): the window and the FFT plan are made once. Each record's PSD
/// is [`welch_with`]'s, bit for bit.
pub struct Welch {
    fs: f64,
    seg: usize,
    overlap: usize,
    nfft: usize,
    /// The Hamming window and Σ w².
    window: Vec<f64>,
    u: f64,
    fft: Arc<dyn RealToComplex<f64>>,
    /// The FFT's input, output and scratch, kept between records.
    input: Vec<f64>,
    spec: Vec<Complex<f64>>,
    scratch: Vec<Complex<f64>>,
}

impl std::fmt::Debug for Welch {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Welch").field("fs", &self.fs).field("seg", &self.seg).field("overlap", &self.overlap).field("nfft", &self.nfft).finish()
    }
}

impl Welch {
    /// The layout [`welch`] uses for records of `n` samples at `fs` (Hz).
    pub fn pwelch(n: usize, fs: f64) -> Result<Self> {
        let (l, overlap, _segments, nfft) = pwelch_layout(n);
        Welch::new(fs, l, overlap, nfft)
    }

    /// Segments of `seg` samples overlapping by `overlap`, each padded to
    /// `nfft`, at `fs` (Hz). Errors name the layout when seg < 2, overlap
    /// ≥ seg or nfft < seg, and the rate when it is not finite and > 0.
    pub fn new(fs: f64, seg: usize, overlap: usize, nfft: usize) -> Result<Self> {
        if seg < 2 || overlap >= seg || nfft < seg {
            return Err(Error::Input(format!(
                "Welch PSD: segment {seg}, overlap {overlap}, nfft {nfft}: need a segment of >= 2 samples, a smaller overlap and nfft >= segment"
            )));
        }
        if !(fs.is_finite() && fs > 0.0) {
            return Err(Error::param("sample rate", fs, "must be finite and > 0"));
        }
        let window: Vec<f64> = (0..seg)
            .map(|j| 0.54 - 0.46 * (2.0 * std::f64::consts::PI * j as f64 / (seg - 1) as f64).cos())
            .collect();
        let u: f64 = window.iter().map(|v| v * v).sum();
        let fft = RealFftPlanner::<f64>::new().plan_fft_forward(nfft);
        let (input, spec, scratch) = (fft.make_input_vec(), fft.make_output_vec(), fft.make_scratch_vec());
        Ok(Welch { fs, seg, overlap, nfft, window, u, fft, input, spec, scratch })
    }

    /// The PSD of `x` (at least one segment long).
    pub fn psd(&mut self, x: &[f64]) -> Result<Psd> {
        let (seg, overlap, nfft) = (self.seg, self.overlap, self.nfft);
        if x.len() < seg {
            return Err(Error::Input(format!(
                "Welch PSD: {} samples, segment {seg}, overlap {overlap}, nfft {nfft}: need at least one segment of {seg} samples",
                x.len()
            )));
        }
        let w = &self.window;
        let step = seg - overlap;
        let count = (x.len() - overlap) / step;
        let (input, spec, scratch) = (&mut self.input, &mut self.spec, &mut self.scratch);
        let mut acc = vec![0.0; nfft / 2 + 1];
        for s in 0..count {
            // the windowed segment, then the zero padding (the FFT uses
            // its input as scratch: both are written for every segment)
            let (head, pad) = input.split_at_mut(seg);
            for ((v, xi), wi) in head.iter_mut().zip(&x[s * step..s * step + seg]).zip(w) {
                *v = xi * wi;
            }
            pad.fill(0.0);
            self.fft.process_with_scratch(input, spec, scratch).map_err(|e| Error::Input(format!("FFT: {e}")))?;
            for (a, c) in acc.iter_mut().zip(spec.iter()) {
                *a += c.norm_sqr();
            }
        }
        let scale = 1.0 / (count as f64 * self.fs * self.u);
        let last = acc.len() - 1;
        let density: Vec<f64> = acc
            .iter()
            .enumerate()
            .map(|(i, a)| a * scale * if i == 0 || (i == last && nfft % 2 == 0) { 1.0 } else { 2.0 })
            .collect();
        let freq = (0..acc.len()).map(|i| i as f64 * self.fs / nfft as f64).collect();
        Ok(Psd { freq, density })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    #[test]
    fn layout_matches_pwelch_defaults() {
        // N = 1000: L = 222, overlap 111, 8 segments, nfft 256
        assert_eq!(pwelch_layout(1000), (222, 111, 8, 256));
        // N = 360001 (one hour at 100 Hz): L = 80000, nfft 131072
        let (l, o, k, nfft) = pwelch_layout(360_001);
        assert_eq!((l, o, k, nfft), (80000, 40000, 8, 131072));
    }

    #[test]
    fn parseval_for_white_noise() {
        // The integral of a one-sided PSD equals the variance (Parseval).
        // For unit-variance white noise the Welch estimate has relative
        // error ~ 1/sqrt(8 segments · bins) on the integral: far below 2 %.
        let mut rng = rand::rngs::StdRng::seed_from_u64(1);
        let x: Vec<f64> = (0..200_000).map(|_| rng.random::<f64>() * 12f64.sqrt() - 3f64.sqrt()).collect();
        let fs = 50.0;
        let p = welch(&x, fs).unwrap();
        let df = p.freq[1] - p.freq[0];
        let total: f64 = p.density.iter().sum::<f64>() * df;
        assert!((total - 1.0).abs() < 0.02, "integral {total}");
        // flat at 2σ²/fs per Hz (one-sided). One bin scatters by
        // sqrt(2/16) ≈ 35 % (χ² with 2·8 degrees of freedom), so check the
        // mean over the middle half of the band: scatter ≈ 35 %/sqrt(16000)
        let n = p.density.len();
        let mid = p.density[n / 4..3 * n / 4].iter().sum::<f64>() / (n / 2) as f64;
        assert!((mid - 2.0 / fs).abs() < 0.02 * 2.0 / fs, "{mid}");
    }

    #[test]
    fn one_plan_for_many_records_gives_each_record_its_own_psd() {
        // Welch::psd against welch on records of one length, bit for bit
        let fs = 100.0;
        let records: Vec<Vec<f64>> = (1..4).map(|k| (0..5000).map(|i| (0.01 * (k * i) as f64).sin() + 1e-3 * (i % 7) as f64).collect()).collect();
        let mut plan = Welch::pwelch(5000, fs).unwrap();
        for x in &records {
            assert_eq!(plan.psd(x).unwrap(), welch(x, fs).unwrap());
        }
        assert!(plan.psd(&records[0][..100]).unwrap_err().to_string().contains("100 samples"));
        assert!(Welch::new(fs, 1, 0, 256).is_err() && Welch::new(fs, 8, 8, 256).is_err() && Welch::new(fs, 8, 4, 4).is_err());
        assert!(Welch::new(0.0, 8, 4, 256).unwrap_err().to_string().contains("sample rate"));
    }

    #[test]
    fn sine_peak_at_its_frequency_with_its_power() {
        let fs = 100.0;
        let f0 = 3.125; // on a bin of nfft = 4096? no: check by peak location
        let x: Vec<f64> = (0..20_000).map(|i| 2.0 * (2.0 * std::f64::consts::PI * f0 * i as f64 / fs).sin()).collect();
        let p = welch(&x, fs).unwrap();
        let (imax, _) = p.density.iter().enumerate().max_by(|a, b| a.1.total_cmp(b.1)).unwrap();
        let df = p.freq[1] - p.freq[0];
        assert!((p.freq[imax] - f0).abs() <= df, "peak at {}", p.freq[imax]);
        // power of the sine, A²/2 = 2, is the integral around the peak
        let power: f64 = p.density.iter().sum::<f64>() * df;
        assert!((power - 2.0).abs() < 0.02 * 2.0, "power {power}");
    }
}
