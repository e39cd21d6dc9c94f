//! A zero-phase low-pass filter for measured series.
//!
//! [`zero_phase_lowpass`] applies the squared magnitude of an order-4
//! Butterworth low-pass,
//!
//! ```text
//! |H(f)|² = 1 / (1 + (f/f_c)⁸),
//! ```
//!
//! with no phase shift: what MATLAB's `filtfilt(butter(4, fc/(fs/2)), x)`
//! aims at (Gustafsson, *Determining the initial states in forward-backward
//! filtering*, IEEE Trans. Signal Processing 44(4), 1996), computed in the
//! frequency domain. The series is extended by its mirror image at both
//! ends (x_{n−1} … x₀, x₀ … x_{n−1}, x_{n−1} … x₀), so the transform sees
//! no jump at the ends, and the middle third is returned. The analog
//! magnitude is applied directly, not through the bilinear transform.

use realfft::num_complex::Complex64;
use realfft::RealFftPlanner;

/// `x` sampled at `rate_hz` (Hz) low-passed at `cutoff_hz` (Hz, where the
/// gain is 1/2), zero phase (module docs). The caller checks that
/// 0 < `cutoff_hz` < `rate_hz`/2; a series shorter than 2 is returned as it is.
pub fn zero_phase_lowpass(x: &[f64], rate_hz: f64, cutoff_hz: f64) -> Vec<f64> {
    let n = x.len();
    if n < 2 {
        return x.to_vec();
    }
    let mut ext: Vec<f64> = x.iter().rev().chain(x).chain(x.iter().rev()).copied().collect();
    let m = ext.len();
    let mut planner = RealFftPlanner::<f64>::new();
    let forward = planner.plan_fft_forward(m);
    let inverse = planner.plan_fft_inverse(m);
    let mut spectrum = forward.make_output_vec();
    forward.process(&mut ext, &mut spectrum).expect("buffer sizes from the plan");
    let df = rate_hz / m as f64;
    for (k, c) in spectrum.iter_mut().enumerate() {
        let r = k as f64 * df / cutoff_hz;
        *c *= 1.0 / (1.0 + r.powi(8));
    }
    // the DC bin, and the Nyquist bin of an even length, are real
    spectrum[0].im = 0.0;
    if m % 2 == 0 {
        let last = spectrum.len() - 1;
        spectrum[last] = Complex64::new(spectrum[last].re, 0.0);
    }
    let mut out = inverse.make_output_vec();
    inverse.process(&mut spectrum, &mut out).expect("buffer sizes from the plan");
    out[n..2 * n].iter().map(|v| v / m as f64).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// RMS of the middle half (away from the ends' extension).
    fn rms_mid(x: &[f64]) -> f64 {
        let n = x.len();
        let mid = &x[n / 4..3 * n / 4];
        (mid.iter().map(|v| v * v).sum::<f64>() / mid.len() as f64).sqrt()
    }

    #[test]
    fn sines_pass_with_the_butterworth_gain_and_no_delay() {
        // 20 s at 100 Hz, f_c = 10 Hz: gains 1/(1 + (f/f_c)⁸) at 2, 10
        // and 20 Hz are 0.99999744, 0.5 and 0.00389. Whole periods fit the
        // record, but the mirror makes a sine's odd harmonics of the
        // extension, so the middle half is judged, to 1e-3 (the leakage of
        // the ends' kinks; measured 2e-4).
        let (rate, n) = (100.0, 2000);
        for (f, gain) in [(2.0, 1.0 / (1.0 + 0.2f64.powi(8))), (10.0, 0.5), (20.0, 1.0 / (1.0 + 2.0f64.powi(8)))] {
            let x: Vec<f64> = (0..n).map(|i| (2.0 * PI * f * i as f64 / rate).sin()).collect();
            let y = zero_phase_lowpass(&x, rate, 10.0);
            let g = rms_mid(&y) / rms_mid(&x);
            assert!((g - gain).abs() < 1e-3, "{f} Hz: gain {g}, expected {gain}");
            // no phase shift: y is the gain times x, sample by sample
            let err = (n / 4..3 * n / 4).fold(0.0f64, |m, i| m.max((y[i] - gain * x[i]).abs()));
            assert!(err < 2e-3, "{f} Hz: largest deviation from gain × input {err}");
        }
    }

    #[test]
    fn a_constant_and_a_slow_ramp_are_kept_to_the_ends() {
        // the mirror continues a constant exactly, and a ramp without a jump
        // but with a kink at each end, which the filter rounds off: 2.5
        // cut-off periods in (50 samples at 5 Hz) the error is 3.6e-6 of the
        // ramp's range (measured), so 1e-5 of it is the bound
        let x = vec![3.5; 301];
        let y = zero_phase_lowpass(&x, 100.0, 5.0);
        assert!(y.iter().all(|v| (v - 3.5).abs() < 1e-12), "{:?}", &y[..3]);
        let x: Vec<f64> = (0..1000).map(|i| 1e-3 * i as f64).collect();
        let y = zero_phase_lowpass(&x, 100.0, 5.0);
        let err = (50..950).fold(0.0f64, |m, i| m.max((y[i] - x[i]).abs()));
        assert!(err < 1e-5, "ramp: {err}");
        assert_eq!(zero_phase_lowpass(&[1.0], 100.0, 5.0), vec![1.0]);
    }
}
