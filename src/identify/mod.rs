//! Identification: fit element laws to what a sensor measured (docs/model.md §7).
//!
//! * [`Record`]: a measured force–displacement record, validated.
//! * [`force`]: output-error identification of a law from a
//!   force–displacement record, with [`shape`] (how each law is searched and
//!   reported), [`crate::fit::linear_ls`] (the constrained linear part,
//!   Clarabel) and
//!   [`uncertainty`] (95 % intervals).
//! * [`synth`]: synthetic records from a known element, for identifiability
//!   studies and tests.
//! * [`response`]: one element of the vehicle from a measured ride response.
//! * [`balance`]: a body–bogie element from the car body's force balance
//!   (measured accelerations and deflections; no track).
//! * [`report`] and [`response_run`]: the pipelines of `hysfit identify`
//!   (from a record; from a ride's response) as functions returning reports,
//!   which the command line prints.
//!
//! Everything here works on in-memory slices; files are read and written by
//! [`crate::io`] only.

pub mod balance;
pub mod cycles;
pub mod damage;
pub mod force;
pub mod oscillator;
pub mod recovery;
pub mod report;
pub mod response;
pub mod response_run;
pub mod shape;
pub mod synth;
pub mod uncertainty;

pub use force::{identify, identify_auto, Identified, IdentifyOptions, Metrics};

use crate::error::{Error, Result};

/// Fewest samples a record may have.
pub const MIN_POINTS: usize = 20;

/// A measured force–displacement record; all vectors have the same length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Record {
    /// Deflection δ (m), extension positive.
    pub delta: Vec<f64>,
    /// Force F (N), tension positive.
    pub force: Vec<f64>,
    /// Sample times (s), strictly increasing; needed only for a viscous part.
    pub time: Option<Vec<f64>>,
    /// Measured deflection rate δ̇ (m/s), if a sensor gave it
    /// ([`Record::with_velocity`]); [`Record::delta_dot`] differentiates δ
    /// otherwise.
    pub velocity: Option<Vec<f64>>,
}

impl Record {
    /// A validated record: equal lengths, at least [`MIN_POINTS`] samples,
    /// every value finite, δ not constant, time strictly increasing. Errors
    /// name the column and the sample (1-based).
    pub fn new(delta: Vec<f64>, force: Vec<f64>, time: Option<Vec<f64>>) -> Result<Record> {
        let n = delta.len();
        if force.len() != n || time.as_ref().is_some_and(|t| t.len() != n) {
            return Err(Error::Input(format!(
                "record columns differ in length: displacement {n}, force {}{}",
                force.len(),
                time.as_ref().map(|t| format!(", time {}", t.len())).unwrap_or_default()
            )));
        }
        if n < MIN_POINTS {
            return Err(Error::Input(format!("record has {n} samples: at least {MIN_POINTS} are needed")));
        }
        let mut cols: Vec<(&str, &[f64])> = vec![("displacement", &delta), ("force", &force)];
        if let Some(t) = &time {
            cols.push(("time", t));
        }
        for (name, v) in cols {
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(Error::Input(format!("record sample {}: {name} = {} is not a finite number", i + 1, v[i])));
            }
        }
        let (lo, hi) = delta.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(f64::MIN_POSITIVE) {
            return Err(Error::Input(format!(
                "record displacement is constant ({lo} m): nothing can be identified from it"
            )));
        }
        if let Some(t) = &time {
            if let Some(i) = t.windows(2).position(|w| !(w[1] > w[0])) {
                return Err(Error::Input(format!(
                    "record sample {}: time {} s does not increase (previous sample {} s)",
                    i + 2,
                    t[i + 1],
                    t[i]
                )));
            }
        }
        Ok(Record { delta, force, time, velocity: None })
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.delta.len()
    }

    /// Whether the record is empty (never, for a validated record).
    pub fn is_empty(&self) -> bool {
        self.delta.is_empty()
    }

    /// The samples `keep` (indices, increasing) as a record of their own.
    fn subset(&self, keep: &[usize]) -> Record {
        let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<f64>>();
        Record {
            delta: pick(&self.delta),
            force: pick(&self.force),
            time: self.time.as_deref().map(pick),
            velocity: self.velocity.as_deref().map(pick),
        }
    }

    /// A thinned copy with about `target` samples: every m-th sample, plus
    /// every turning point of δ and the last sample. Since z of a
    /// rate-independent law depends only on the sequence of turning points,
    /// z at a kept sample is the same as in the full record, so the thinned
    /// output-error cost is the full one restricted to the kept samples.
    /// The record itself when it is not longer than `target`.
    pub fn thinned(&self, target: usize) -> Record {
        let n = self.len();
        if n <= target || target < 2 {
            return self.clone();
        }
        let m = n.div_ceil(target);
        let d = &self.delta;
        let keep: Vec<usize> = (0..n)
            .filter(|&i| i % m == 0 || i == n - 1 || (i > 0 && (d[i] - d[i - 1]) * (d[i + 1] - d[i]) <= 0.0))
            .collect();
        self.subset(&keep)
    }

    /// Largest |δ| (m).
    pub fn max_abs_delta(&self) -> f64 {
        self.delta.iter().fold(0.0, |m, d| m.max(d.abs()))
    }

    /// The record with a measured δ̇ (m/s), one value a sample, each finite;
    /// it needs the record's time (the viscous part is fitted only with
    /// time) and is used by [`Record::delta_dot`] instead of differences.
    pub fn with_velocity(self, velocity: Vec<f64>) -> Result<Record> {
        if self.time.is_none() {
            return Err(Error::Input("a record's velocity needs its time".into()));
        }
        if velocity.len() != self.len() {
            return Err(Error::Input(format!(
                "record columns differ in length: displacement {}, velocity {}",
                self.len(),
                velocity.len()
            )));
        }
        if let Some(i) = velocity.iter().position(|x| !x.is_finite()) {
            return Err(Error::Input(format!("record sample {}: velocity = {} is not a finite number", i + 1, velocity[i])));
        }
        Ok(Record { velocity: Some(velocity), ..self })
    }

    /// δ̇ (m/s): the measured velocity if the record has one; otherwise by
    /// finite differences on the (possibly non-uniform) time grid: the
    /// second-order three-point formula for unequal spacing inside,
    /// one-sided at the ends. None without time.
    pub fn delta_dot(&self) -> Option<Vec<f64>> {
        let t = self.time.as_ref()?;
        if let Some(v) = &self.velocity {
            return Some(v.clone());
        }
        let d = &self.delta;
        let n = d.len();
        let mut v = vec![0.0; n];
        for i in 1..n - 1 {
            let (h0, h1) = (t[i] - t[i - 1], t[i + 1] - t[i]);
            v[i] = (-h1 / (h0 * (h0 + h1))) * d[i - 1] + ((h1 - h0) / (h0 * h1)) * d[i] + (h0 / (h1 * (h0 + h1))) * d[i + 1];
        }
        v[0] = (d[1] - d[0]) / (t[1] - t[0]);
        v[n - 1] = (d[n - 1] - d[n - 2]) / (t[n - 1] - t[n - 2]);
        Some(v)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize) -> Vec<f64> {
        (0..n).map(|i| i as f64 * 1e-3).collect()
    }

    #[test]
    fn rejects_short_constant_nan_and_time_going_back() {
        assert!(Record::new(ramp(10), ramp(10), None).unwrap_err().to_string().contains("at least 20"));
        let msg = Record::new(vec![1e-3; 30], ramp(30), None).unwrap_err().to_string();
        assert!(msg.contains("constant"), "{msg}");
        let mut f = ramp(30);
        f[4] = f64::NAN;
        let msg = Record::new(ramp(30), f, None).unwrap_err().to_string();
        assert!(msg.contains("sample 5") && msg.contains("force"), "{msg}");
        let mut t = ramp(30);
        t[7] = t[6];
        let msg = Record::new(ramp(30), ramp(30), Some(t)).unwrap_err().to_string();
        assert!(msg.contains("sample 8") && msg.contains("does not increase"), "{msg}");
    }

    #[test]
    fn thinning_keeps_turning_points_and_the_ends() {
        let d: Vec<f64> = (0..1000).map(|i| (i as f64 * 0.02).sin()).collect();
        let r = Record::new(d.clone(), d.clone(), None).unwrap();
        let t = r.thinned(100);
        assert!(t.len() >= 100 && t.len() < 120, "{}", t.len());
        assert_eq!(t.delta.last(), d.last());
        // the extremes of the record survive
        let max = |v: &[f64]| v.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        assert_eq!(max(&t.delta), max(&d));
        assert_eq!(r.thinned(5000), r);
    }

    #[test]
    fn delta_dot_is_exact_for_quadratics_on_uneven_grids() {
        // the three-point formula differentiates a parabola exactly
        let t: Vec<f64> = (0..40).map(|i| i as f64 * 0.01 + 0.002 * (i % 3) as f64).collect();
        let d: Vec<f64> = t.iter().map(|t| 0.3 * t * t - 0.1 * t + 0.02).collect();
        let r = Record::new(d, vec![0.0; 40], Some(t.clone())).unwrap();
        let v = r.delta_dot().unwrap();
        for i in 1..39 {
            let exact = 0.6 * t[i] - 0.1;
            assert!((v[i] - exact).abs() < 1e-12, "{i}: {} vs {exact}", v[i]);
        }
    }
}
