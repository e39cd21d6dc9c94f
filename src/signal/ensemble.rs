//! Statistics over an ensemble of realisations (rides over N track
//! realisations): each scalar result of a ride (a statistic, a PSD band, a
//! dominant frequency, a comfort index) is summarised by its mean over the
//! realisations, the 95 % Student-t interval of that mean, and the spread
//! of the realisations (standard deviation, least and largest).
//!
//! ```text
//! x̄ = (1/N) Σ xᵣ,   s² = Σ (xᵣ − x̄)² / (N − 1),   CI₉₅ = x̄ ± t₀.₉₇₅,N−1 · s / √N
//! ```
//!
//! A difference between two configurations ridden over the same tracks
//! (a law against the linear reference) is summarised the same way, from
//! the per-realisation differences: the paired interval, much narrower
//! than the difference of two unpaired intervals, because most of a
//! ride's variation is its track.
//!
//! The summaries are updated one realisation at a time, in realisation
//! order (Welford's recurrence: B. P. Welford, "Note on a method for
//! calculating corrected sums of squares and products", Technometrics 4,
//! 1962), so memory does not grow with N, and the same values pushed in
//! the same order give the same bits however the realisations were
//! computed (on how many threads, in how many shards).

use serde::{Deserialize, Serialize};
use statrs::distribution::{ContinuousCDF, StudentsT};
use std::collections::BTreeMap;

/// The seed of realisation `r` (0-based) of an ensemble on the track seed
/// `seed`: SplitMix64 (Steele, Lea & Flood, "Fast splittable pseudorandom
/// number generators", OOPSLA 2014) of seed + (r + 1)·φ⁻¹·2⁶⁴, so that
/// neighbouring realisations get unrelated seeds and realisation r is the
/// same in every run, shard or ensemble size.
pub fn realisation_seed(seed: u64, r: usize) -> u64 {
    let mut z = seed.wrapping_add((r as u64).wrapping_add(1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The two-sided 95 % quantile t₀.₉₇₅ of Student's t with `dof` degrees of
/// freedom (statrs); ∞ for none.
pub fn t95(dof: usize) -> f64 {
    if dof == 0 {
        return f64::INFINITY;
    }
    StudentsT::new(0.0, 1.0, dof as f64).map_or(f64::INFINITY, |t| t.inverse_cdf(0.975))
}

/// The running summary of one quantity over realisations.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    n: usize,
    mean: f64,
    /// Σ (xᵣ − x̄)², kept by Welford's recurrence.
    m2: f64,
    min: f64,
    max: f64,
}

impl Default for Summary {
    fn default() -> Self {
        Summary { n: 0, mean: 0.0, m2: 0.0, min: f64::INFINITY, max: f64::NEG_INFINITY }
    }
}

impl Summary {
    /// Add one realisation's value.
    pub fn push(&mut self, x: f64) {
        self.n += 1;
        let d = x - self.mean;
        self.mean += d / self.n as f64;
        self.m2 += d * (x - self.mean);
        self.min = self.min.min(x);
        self.max = self.max.max(x);
    }

    /// The number of realisations.
    pub fn count(&self) -> usize {
        self.n
    }

    /// The mean x̄ over the realisations (NaN for none).
    pub fn mean(&self) -> f64 {
        if self.n == 0 {
            f64::NAN
        } else {
            self.mean
        }
    }

    /// The sample standard deviation s of the realisations (divisor N − 1;
    /// NaN below two).
    pub fn std(&self) -> f64 {
        if self.n < 2 {
            f64::NAN
        } else {
            (self.m2.max(0.0) / (self.n - 1) as f64).sqrt()
        }
    }

    /// The standard error of the mean, s/√N.
    pub fn sem(&self) -> f64 {
        self.std() / (self.n as f64).sqrt()
    }

    /// The 95 % t-interval of the mean, x̄ ± t₀.₉₇₅,N−1 s/√N; None below two
    /// realisations.
    pub fn ci95(&self) -> Option<(f64, f64)> {
        (self.n >= 2).then(|| {
            let h = t95(self.n - 1) * self.sem();
            (self.mean - h, self.mean + h)
        })
    }

    /// The least and largest realisation.
    pub fn range(&self) -> (f64, f64) {
        (self.min, self.max)
    }

    /// `mean [low, high]` scaled by `scale` with `prec` decimals (the
    /// tables' cell); the mean alone below two realisations.
    pub fn show(&self, scale: f64, prec: usize) -> String {
        match self.ci95() {
            Some((lo, hi)) => format!("{:.p$} [{:.p$}, {:.p$}]", self.mean() * scale, lo * scale, hi * scale, p = prec),
            None => format!("{:.p$}", self.mean() * scale, p = prec),
        }
    }

    /// Whether the 95 % interval excludes `value` (a difference from 0, a
    /// claim's threshold): the difference is significant at 95 %.
    pub fn excludes(&self, value: f64) -> bool {
        self.ci95().is_some_and(|(lo, hi)| value < lo || value > hi)
    }

    /// As JSON: `mean`, `ci95` [low, high] (null below two realisations),
    /// `std`, `min`, `max`, `realisations`.
    pub fn to_json(&self) -> serde_json::Value {
        let num = |v: f64| if v.is_finite() { serde_json::json!(v) } else { serde_json::Value::Null };
        serde_json::json!({
            "mean": num(self.mean()),
            "ci95": self.ci95().map(|(lo, hi)| serde_json::json!([lo, hi])),
            "std": num(self.std()),
            "min": num(self.min),
            "max": num(self.max),
            "realisations": self.n,
        })
    }
}

/// Named summaries of every scalar result of a ride, updated a realisation
/// at a time in realisation order.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Ensemble {
    realisations: usize,
    quantities: BTreeMap<String, Summary>,
}

impl Ensemble {
    /// An empty ensemble.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add realisation number [`Ensemble::realisations`]'s named values.
    /// A name missing from a realisation is left out of that realisation's
    /// count (see [`Summary::count`]).
    pub fn push<'a>(&mut self, values: impl IntoIterator<Item = (&'a str, f64)>) {
        self.realisations += 1;
        for (name, v) in values {
            self.quantities.entry(name.to_string()).or_default().push(v);
        }
    }

    /// The number of realisations pushed.
    pub fn realisations(&self) -> usize {
        self.realisations
    }

    /// The summary of one quantity.
    pub fn get(&self, name: &str) -> Option<&Summary> {
        self.quantities.get(name)
    }

    /// Every quantity's summary, by name.
    pub fn quantities(&self) -> &BTreeMap<String, Summary> {
        &self.quantities
    }

    /// As JSON: an object keyed by quantity, each as [`Summary::to_json`].
    pub fn to_json(&self) -> serde_json::Value {
        serde_json::Value::Object(self.quantities.iter().map(|(k, s)| (k.clone(), s.to_json())).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{rngs::StdRng, SeedableRng};
    use rand_distr::{Distribution, Normal};

    #[test]
    fn t_quantiles_match_the_table() {
        // Student's t table (e.g. Abramowitz & Stegun Table 26.10), to the
        // table's 3 decimals
        for (dof, want) in [(1, 12.706), (4, 2.776), (9, 2.262), (19, 2.093), (30, 2.042), (120, 1.980)] {
            assert!((t95(dof) - want).abs() < 6e-4, "dof {dof}: {} vs {want}", t95(dof));
        }
        assert!(t95(0).is_infinite());
    }

    #[test]
    fn welford_matches_the_two_pass_formulas() {
        // values with a large offset, where the naive Σx² − N x̄² loses
        // every digit: Welford and the two-pass sums agree to 1e-9 relative
        let xs: Vec<f64> = (0..1000).map(|i| 1e6 + ((i * 7919) % 101) as f64 * 0.01).collect();
        let mut s = Summary::default();
        xs.iter().for_each(|&x| s.push(x));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (xs.len() - 1) as f64;
        assert!((s.mean() - mean).abs() < 1e-12 * mean);
        assert!((s.std() - var.sqrt()).abs() < 1e-9 * var.sqrt(), "{} vs {}", s.std(), var.sqrt());
        assert_eq!(s.range(), (1e6, 1e6 + 1.0));
        assert_eq!(s.count(), 1000);
    }

    #[test]
    fn the_t_interval_covers_the_mean_as_often_as_it_claims() {
        // 2000 ensembles of 8 normal draws: the share whose interval holds
        // the true mean is 95 % within three binomial standard deviations
        // (1.5 %); the normal quantile instead of t would cover 91.7 %
        let mut rng = StdRng::seed_from_u64(7);
        let d = Normal::new(3.0, 2.0).unwrap();
        let trials = 2000;
        let mut inside = 0;
        for _ in 0..trials {
            let mut s = Summary::default();
            (0..8).for_each(|_| s.push(d.sample(&mut rng)));
            inside += usize::from(!s.excludes(3.0));
        }
        let share = inside as f64 / trials as f64;
        assert!((0.935..=0.965).contains(&share), "coverage {share}");
    }

    #[test]
    fn a_saved_ensemble_continues_bit_for_bit() {
        // a partial result written as JSON (serde_json prints the shortest
        // representation that reads back exactly) and read back, then
        // continued, equals the ensemble run in one go
        let vals: Vec<f64> = (0..40).map(|i| (i as f64 * 0.37).sin() * 1e-3 + 0.5).collect();
        let mut whole = Ensemble::new();
        vals.iter().for_each(|v| whole.push([("x", *v), ("y", v * v)]));
        let mut first = Ensemble::new();
        vals[..17].iter().for_each(|v| first.push([("x", *v), ("y", v * v)]));
        let mut resumed: Ensemble = serde_json::from_str(&serde_json::to_string(&first).unwrap()).unwrap();
        vals[17..].iter().for_each(|v| resumed.push([("x", *v), ("y", v * v)]));
        assert_eq!(resumed, whole);
        assert_eq!(whole.realisations(), 40);
        assert_eq!(whole.get("x").unwrap().count(), 40);
    }

    #[test]
    fn realisation_seeds_are_deterministic_and_distinct() {
        let seeds: Vec<u64> = (0..1000).map(|r| realisation_seed(42, r)).collect();
        let mut sorted = seeds.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), 1000);
        assert_eq!(realisation_seed(42, 17), seeds[17]);
        assert_ne!(realisation_seed(43, 0), seeds[0]);
    }

    #[test]
    fn one_realisation_has_no_interval() {
        let mut s = Summary::default();
        s.push(2.0);
        assert_eq!(s.mean(), 2.0);
        assert!(s.ci95().is_none() && s.std().is_nan() && !s.excludes(0.0));
        assert_eq!(s.to_json()["ci95"], serde_json::Value::Null);
    }
}
