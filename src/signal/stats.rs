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

/// [`Accumulator`]s of several channels sampled together (the channels of
/// one record), held as one array per quantity: one count and one
/// division 1/n per sample for all of them, and an update the compiler
/// vectorises. The mean's update d/n of [`Accumulator::push`] becomes
/// d · (1/n), equal to rounding.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelAccumulators {
    n: u64,
    mean: Vec<f64>,
    m2: Vec<f64>,
    sumsq: Vec<f64>,
    min: Vec<f64>,
    max: Vec<f64>,
}

impl ChannelAccumulators {
    /// Accumulators of `channels` channels, empty.
    pub fn new(channels: usize) -> Self {
        let zeros = vec![0.0; channels];
        ChannelAccumulators {
            n: 0,
            mean: zeros.clone(),
            m2: zeros.clone(),
            sumsq: zeros,
            min: vec![f64::INFINITY; channels],
            max: vec![f64::NEG_INFINITY; channels],
        }
    }

    /// Add one sample of every channel, `xs[i]` to channel i. Panics when
    /// `xs` has another number of channels.
    pub fn push(&mut self, xs: &[f64]) {
        let k = self.mean.len();
        assert_eq!(xs.len(), k, "a sample of {} channels for {k} accumulators", xs.len());
        self.n += 1;
        let inv_n = 1.0 / self.n as f64;
        welford_update(xs, inv_n, &mut self.mean, &mut self.m2, &mut self.sumsq, &mut self.min, &mut self.max);
    }

    /// The statistics of channel `i` so far (as [`Accumulator::stats`]).
    pub fn stats(&self, i: usize) -> Stats {
        Accumulator { n: self.n, mean: self.mean[i], m2: self.m2[i], sumsq: self.sumsq[i], min: self.min[i], max: self.max[i] }.stats()
    }

    /// Number of channels.
    pub fn channels(&self) -> usize {
        self.mean.len()
    }
}

/// [`ChannelAccumulators::push`]'s update of every channel, the arrays
/// passed apart: as arguments they are known not to overlap, so the loop
/// is vectorised without run-time overlap checks. On a CPU with AVX the
/// loop runs four channels a vector instead of SSE2's two (the build
/// targets generic x86-64): the same operations lane by lane, so the same
/// bits.
fn welford_update(xs: &[f64], inv_n: f64, mean: &mut [f64], m2: &mut [f64], sumsq: &mut [f64], min: &mut [f64], max: &mut [f64]) {
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("avx") {
        // SAFETY: the CPU has AVX, the one feature welford_update_avx is compiled for
        return unsafe { welford_update_avx(xs, inv_n, mean, m2, sumsq, min, max) };
    }
    welford_update_any(xs, inv_n, mean, m2, sumsq, min, max)
}

/// [`welford_update`] compiled for AVX.
///
/// # Safety
/// The CPU must have AVX.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx")]
unsafe fn welford_update_avx(xs: &[f64], inv_n: f64, mean: &mut [f64], m2: &mut [f64], sumsq: &mut [f64], min: &mut [f64], max: &mut [f64]) {
    welford_update_any(xs, inv_n, mean, m2, sumsq, min, max)
}

/// [`welford_update`] for any CPU the build targets.
#[inline(always)]
fn welford_update_any(xs: &[f64], inv_n: f64, mean: &mut [f64], m2: &mut [f64], sumsq: &mut [f64], min: &mut [f64], max: &mut [f64]) {
    let k = xs.len();
    let (mean, m2, sumsq, min, max) = (&mut mean[..k], &mut m2[..k], &mut sumsq[..k], &mut min[..k], &mut max[..k]);
    for i in 0..k {
        let x = xs[i];
        let d = x - mean[i];
        mean[i] += d * inv_n;
        m2[i] += d * (x - mean[i]);
        sumsq[i] += x * x;
        // f64::min's NaN handling, as one compare: a NaN x leaves min and
        // max as they are (min and max are never NaN)
        min[i] = if x < min[i] { x } else { min[i] };
        max[i] = if x > max[i] { x } else { max[i] };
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

    /// ChannelAccumulators against Accumulator::push, channel by channel: min, max and RMS the
    /// same bits (no division in them), mean and std equal to rounding
    /// (d/n against d·(1/n): one ulp per update, ~1e-13 relative after
    /// 10⁵ updates on an offset of 10⁶ σ; 1e-11 allows a hundred times).
    #[test]
    fn channel_accumulators_are_push_per_channel() {
        let xs: Vec<[f64; 3]> = (0..100_000).map(|i| {
            let t = i as f64 * 0.37;
            [t.sin() * 3.0 + 1e6, (0.11 * t).cos() * 1e-3, -t * 1e-5]
        }).collect();
        let mut each = ChannelAccumulators::new(3);
        let mut one = [Accumulator::default(); 3];
        for x in &xs {
            each.push(x);
            for (a, v) in one.iter_mut().zip(x) {
                a.push(*v);
            }
        }
        assert_eq!(each.channels(), 3);
        for (i, o) in one.iter().enumerate() {
            let (e, o) = (each.stats(i), o.stats());
            assert_eq!((e.min, e.max, e.rms), (o.min, o.max, o.rms));
            assert!((e.mean - o.mean).abs() <= 1e-11 * o.mean.abs().max(o.std), "{e:?} {o:?}");
            assert!((e.std - o.std).abs() <= 1e-11 * o.std, "{e:?} {o:?}");
        }
    }

    #[test]
    fn the_update_for_this_cpu_is_the_generic_one_bit_for_bit() {
        // 57 channels: whole vectors of 2 and 4 and a remainder; a NaN
        // sample, which min and max ignore
        let k = 57;
        let fresh = || (vec![0.0; k], vec![0.0; k], vec![0.0; k], vec![f64::INFINITY; k], vec![f64::NEG_INFINITY; k]);
        let (mut a, mut b) = (fresh(), fresh());
        for n in 1..=500u32 {
            let xs: Vec<f64> = (0..k).map(|i| if n == 77 && i == 5 { f64::NAN } else { ((n * 31 + i as u32) as f64 * 0.173).sin() * (1.0 + i as f64) }).collect();
            let inv_n = 1.0 / n as f64;
            welford_update(&xs, inv_n, &mut a.0, &mut a.1, &mut a.2, &mut a.3, &mut a.4);
            welford_update_any(&xs, inv_n, &mut b.0, &mut b.1, &mut b.2, &mut b.3, &mut b.4);
        }
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<u64>>();
        for (x, y) in [(&a.0, &b.0), (&a.1, &b.1), (&a.2, &b.2), (&a.3, &b.3), (&a.4, &b.4)] {
            assert_eq!(bits(x), bits(y));
        }
        assert!(a.3.iter().chain(&a.4).all(|v| v.is_finite()));
    }
}
