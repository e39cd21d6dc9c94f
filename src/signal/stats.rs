//! Channel statistics: mean, standard deviation (sample, N − 1, as
//! MATLAB's `std`), minimum, maximum and RMS, accumulated in one pass
//! (Welford's update, numerically stable for long rides).

use serde::Serialize;

/// Statistics of one channel, in the channel's unit.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Stats {
    /// Arithmetic mean.
    pub mean: f64,
    /// Sample standard deviation (N − 1).
    pub std: f64,
    /// Smallest value.
    pub min: f64,
    /// Largest value.
    pub max: f64,
    /// Root mean square.
    pub rms: f64,
}

/// One-pass accumulator of [`Stats`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Accumulator {
    n: u64,
    mean: f64,
    m2: f64,
    sumsq: f64,
    min: f64,
    max: f64,
}

impl Default for Accumulator {
    fn default() -> Self {
        Accumulator { n: 0, mean: 0.0, m2: 0.0, sumsq: 0.0, min: f64::INFINITY, max: f64::NEG_INFINITY }
    }
}

impl Accumulator {
    /// Add one sample.
    #[inline]
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
        self.sumsq += x * x;
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }

    /// Number of samples.
    pub fn count(&self) -> u64 {
        self.n
    }

    /// The statistics so far (NaN for fewer than two samples where undefined).
    pub fn stats(&self) -> Stats {
        let n = self.n as f64;
        Stats {
            mean: if self.n > 0 { self.mean } else { f64::NAN },
            std: if self.n > 1 { (self.m2 / (n - 1.0)).sqrt() } else { f64::NAN },
            min: self.min,
            max: self.max,
            rms: if self.n > 0 { (self.sumsq / n).sqrt() } else { f64::NAN },
        }
    }
}

/// Statistics of a slice.
pub fn stats(x: &[f64]) -> Stats {
    let mut a = Accumulator::default();
    x.iter().for_each(|&v| a.push(v));
    a.stats()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_two_pass_formulas() {
        let x: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.37).sin() * 3.0 + 1e6).collect();
        let s = stats(&x);
        let n = x.len() as f64;
        let mean = x.iter().sum::<f64>() / n;
        let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0);
        // Welford against two-pass on a large offset: agreement to ~1e-9
        // relative on the variance shows no cancellation.
        assert!((s.mean - mean).abs() < 1e-9 * mean);
        assert!((s.std - var.sqrt()).abs() < 1e-8 * var.sqrt());
        assert_eq!(s.min, x.iter().cloned().fold(f64::INFINITY, f64::min));
        let rms = (x.iter().map(|v| v * v).sum::<f64>() / n).sqrt();
        assert!((s.rms - rms).abs() < 1e-12 * rms);
    }
}
