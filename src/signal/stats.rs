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

    /// Add one sample to each accumulator of `accs`, `xs[i]` to `accs[i]`,
    /// where all hold the same count (the channels of one record): one
    /// division 1/n shared by all of them, where [`Accumulator::push`]
    /// divides per channel (the mean's update d/n becomes d · (1/n), equal
    /// to rounding). Panics when the counts differ.
    pub fn push_each(accs: &mut [Accumulator], xs: &[f64]) {
        let Some(n) = accs.first().map(|a| a.n + 1) else {
            return;
        };
        // checked before the loop, which then has no branch
        assert!(accs.iter().all(|a| a.n + 1 == n), "push_each: accumulators of different counts");
        let inv_n = 1.0 / n as f64;
        for (a, &x) in accs.iter_mut().zip(xs) {
            a.n = n;
            let d = x - a.mean;
            a.mean += d * inv_n;
            a.m2 += d * (x - a.mean);
            a.sumsq += x * x;
            a.min = a.min.min(x);
            a.max = a.max.max(x);
        }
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

    /// push_each against push, channel by channel: min, max and RMS the
    /// same bits (no division in them), mean and std equal to rounding
    /// (d/n against d·(1/n): one ulp per update, ~1e-13 relative after
    /// 10⁵ updates on an offset of 10⁶ σ; 1e-11 allows a hundred times).
    #[test]
    fn push_each_is_push_per_channel() {
        let xs: Vec<[f64; 3]> = (0..100_000).map(|i| {
            let t = i as f64 * 0.37;
            [t.sin() * 3.0 + 1e6, (0.11 * t).cos() * 1e-3, -t * 1e-5]
        }).collect();
        let mut each = [Accumulator::default(); 3];
        let mut one = [Accumulator::default(); 3];
        for x in &xs {
            Accumulator::push_each(&mut each, x);
            for (a, v) in one.iter_mut().zip(x) {
                a.push(*v);
            }
        }
        for (e, o) in each.iter().zip(&one) {
            let (e, o) = (e.stats(), o.stats());
            assert_eq!((e.min, e.max, e.rms), (o.min, o.max, o.rms));
            assert!((e.mean - o.mean).abs() <= 1e-11 * o.mean.abs().max(o.std), "{e:?} {o:?}");
            assert!((e.std - o.std).abs() <= 1e-11 * o.std, "{e:?} {o:?}");
        }
    }
}
