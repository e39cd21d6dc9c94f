//! The cycle table of a force–displacement record: what a test engineer
//! reads first, before any law is fitted (docs/model.md §7).
//!
//! **Reversals.** δ reverses where it has moved back from its running
//! extreme by more than a threshold `tol` (a fraction of the record's δ
//! range, [`CycleOptions::threshold`]); the extreme is the reversal. Noise on
//! δ smaller than `tol` makes no reversal (the rainflow "hysteresis" gate of
//! ASTM E1049 without the counting).
//!
//! **Cycles.** Cycle j runs from reversal 2j to reversal 2j + 2 (two half
//! cycles, starting at the first reversal); a trailing half cycle is left
//! out. Per cycle:
//!
//! ```text
//! X = (δ_max − δ_min)/2                         amplitude (m)
//! W = ∮ F dδ ≈ Σ (F_i + F_{i+1})/2 (δ_{i+1} − δ_i)   energy dissipated (J, trapezoid)
//! K_sec = (F(δ_max) − F(δ_min)) / (δ_max − δ_min)    peak-to-peak secant stiffness (N/m)
//! ```
//!
//! with F_max, F_min the extreme forces of the cycle and F(δ_max), F(δ_min)
//! the forces at its extreme deflections. W > 0 for a loop run clockwise in
//! (δ, F), as every dissipative element's is. The **backbone** is the
//! envelope: the peak points (δ_max, F(δ_max)) and (δ_min, F(δ_min)) of the
//! cycles that reach a deflection not reached before on their side, sorted
//! by δ.

use crate::error::{Error, Result};

/// Settings of the cycle table.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CycleOptions {
    /// Reversal threshold as a fraction of the record's δ range (–); a
    /// reversal needs δ to come back by more than this. Default 0.02.
    pub threshold: f64,
}

impl Default for CycleOptions {
    fn default() -> Self {
        CycleOptions { threshold: 0.02 }
    }
}

/// One cycle of a record.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Cycle {
    /// First and last sample (0-based, inclusive).
    pub samples: (usize, usize),
    /// Largest and smallest deflection δ_max, δ_min (m).
    pub delta_max: f64,
    /// Smallest deflection δ_min (m).
    pub delta_min: f64,
    /// Largest force of the cycle F_max (N).
    pub force_max: f64,
    /// Smallest force of the cycle F_min (N).
    pub force_min: f64,
    /// Force at δ_max (N).
    pub force_at_delta_max: f64,
    /// Force at δ_min (N).
    pub force_at_delta_min: f64,
    /// Energy dissipated W = ∮ F dδ (J).
    pub energy_j: f64,
}

impl Cycle {
    /// Amplitude X = (δ_max − δ_min)/2 (m).
    pub fn amplitude(&self) -> f64 {
        0.5 * (self.delta_max - self.delta_min)
    }
    /// Peak-to-peak secant stiffness (F(δ_max) − F(δ_min))/(δ_max − δ_min) (N/m).
    pub fn secant_stiffness(&self) -> f64 {
        (self.force_at_delta_max - self.force_at_delta_min) / (self.delta_max - self.delta_min)
    }
}

/// Indices of the reversals of `delta` (its turning points) with threshold
/// `tol` (m, ≥ 0).
pub fn reversals(delta: &[f64], tol: f64) -> Vec<usize> {
    let mut out = Vec::new();
    let Some(&first) = delta.first() else { return out };
    // direction: 1 rising, −1 falling, 0 not yet known
    let mut dir = 0i8;
    let (mut hi, mut lo) = (0usize, 0usize);
    for (i, &d) in delta.iter().enumerate() {
        match dir {
            0 => {
                if d > delta[hi] {
                    hi = i;
                }
                if d < delta[lo] {
                    lo = i;
                }
                // the first move by more than tol sets the direction; a dip
                // (or rise) beyond tol before it was a reversal
                if d - delta[lo] > tol {
                    if first - delta[lo] > tol {
                        out.push(lo);
                    }
                    dir = 1;
                    hi = i;
                } else if delta[hi] - d > tol {
                    if delta[hi] - first > tol {
                        out.push(hi);
                    }
                    dir = -1;
                    lo = i;
                }
            }
            1 => {
                if d > delta[hi] {
                    hi = i;
                } else if delta[hi] - d > tol {
                    out.push(hi);
                    dir = -1;
                    lo = i;
                }
            }
            _ => {
                if d < delta[lo] {
                    lo = i;
                } else if d - delta[lo] > tol {
                    out.push(lo);
                    dir = 1;
                    hi = i;
                }
            }
        }
    }
    out
}

/// The cycle table of a record (δ in m, F in N, equal lengths).
pub fn cycle_table(delta: &[f64], force: &[f64], o: &CycleOptions) -> Result<Vec<Cycle>> {
    if delta.len() != force.len() {
        return Err(Error::Input(format!("cycle table: {} deflections but {} forces", delta.len(), force.len())));
    }
    if !(o.threshold.is_finite() && o.threshold > 0.0 && o.threshold < 0.5) {
        return Err(Error::param("threshold", o.threshold, "must lie in (0, 0.5) (a fraction of the δ range)"));
    }
    let (min, max) = delta.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &d| (a.min(d), b.max(d)));
    let rev = reversals(delta, o.threshold * (max - min));
    Ok(rev
        .windows(3)
        .step_by(2)
        .map(|w| cycle_of(delta, force, w[0], w[2]))
        .collect())
}

fn cycle_of(delta: &[f64], force: &[f64], a: usize, b: usize) -> Cycle {
    let (mut imax, mut imin) = (a, a);
    let (mut fmax, mut fmin) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut energy = 0.0;
    for i in a..=b {
        if delta[i] > delta[imax] {
            imax = i;
        }
        if delta[i] < delta[imin] {
            imin = i;
        }
        fmax = fmax.max(force[i]);
        fmin = fmin.min(force[i]);
        if i < b {
            energy += 0.5 * (force[i] + force[i + 1]) * (delta[i + 1] - delta[i]);
        }
    }
    Cycle {
        samples: (a, b),
        delta_max: delta[imax],
        delta_min: delta[imin],
        force_max: fmax,
        force_min: fmin,
        force_at_delta_max: force[imax],
        force_at_delta_min: force[imin],
        energy_j: energy,
    }
}

/// The backbone (envelope) of a cycle table: peak points (δ, F) that reach
/// a deflection not reached by an earlier cycle on their side, sorted by δ.
pub fn backbone(cycles: &[Cycle]) -> Vec<(f64, f64)> {
    let (mut reach_pos, mut reach_neg) = (f64::NEG_INFINITY, f64::INFINITY);
    let mut out = Vec::new();
    for c in cycles {
        if c.delta_max > reach_pos {
            reach_pos = c.delta_max;
            out.push((c.delta_max, c.force_at_delta_max));
        }
        if c.delta_min < reach_neg {
            reach_neg = c.delta_min;
            out.push((c.delta_min, c.force_at_delta_min));
        }
    }
    out.sort_by(|a, b| a.0.total_cmp(&b.0));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    /// δ = X sin(2π t), 4000 samples a cycle (peaks on samples), `cycles` cycles.
    fn sine(x: f64, cycles: usize) -> Vec<f64> {
        let n = 4000 * cycles + 1;
        (0..n).map(|i| x * (2.0 * PI * i as f64 / 4000.0).sin()).collect()
    }

    #[test]
    fn linear_spring_damper_gives_the_closed_forms() {
        // F = k δ + b δ̇ at ω = 2π: W = π b ω X², K_sec = k (δ̇ = 0 at the
        // peaks, which fall on samples). Trapezoid error of W: (2π/4000)²/12
        // ≈ 2e-7 relative; tolerance 1e-5.
        let (k, b, x) = (2e5, 3e3, 5e-3);
        let delta = sine(x, 4);
        let w = 2.0 * PI;
        let force: Vec<f64> =
            (0..delta.len()).map(|i| k * delta[i] + b * x * w * (w * i as f64 / 4000.0).cos()).collect();
        let cycles = cycle_table(&delta, &force, &CycleOptions::default()).unwrap();
        // reversals at the 8 peaks (the first at sample 1000): 3 full cycles
        assert_eq!(cycles.len(), 3);
        for c in &cycles {
            assert!((c.amplitude() - x).abs() < 1e-15, "{c:?}");
            assert!((c.secant_stiffness() - k).abs() < 1e-6 * k, "{c:?}");
            let want = PI * b * w * x * x;
            assert!((c.energy_j - want).abs() < 1e-5 * want, "{} vs {want}", c.energy_j);
            assert!((c.force_max - (k * k + (b * w) * (b * w)).sqrt() * x).abs() < 1e-4 * k * x);
        }
    }

    #[test]
    fn bilinear_loops_give_their_area_and_growing_cycles_their_amplitudes() {
        // elastic–perfectly-plastic z: W = 4 (1 − α) k x_y (X − x_y) per
        // steady cycle. The kinks fall between samples: trapezoid error
        // O(1/N) with N = 4000 a cycle; tolerance 1e-3 relative.
        let (k, alpha, xy) = (1e5, 0.2, 1e-3);
        let force_of = |delta: &[f64]| {
            let mut z = 0.0f64;
            let mut prev = delta[0];
            delta
                .iter()
                .map(|&d| {
                    z = (z + d - prev).clamp(-xy, xy);
                    prev = d;
                    alpha * k * d + (1.0 - alpha) * k * z
                })
                .collect::<Vec<f64>>()
        };
        let x = 4e-3;
        let delta = sine(x, 5);
        let cycles = cycle_table(&delta, &force_of(&delta), &CycleOptions::default()).unwrap();
        let want = 4.0 * (1.0 - alpha) * k * xy * (x - xy);
        for c in &cycles[1..] {
            assert!((c.energy_j - want).abs() < 1e-3 * want, "{} vs {want}", c.energy_j);
        }
        // growing cycles 1, 2, …, 6 mm: one cycle each, amplitudes in order
        let mut grow: Vec<f64> = Vec::new();
        for j in 1..=6 {
            let a = j as f64 * 1e-3;
            grow.extend((0..4000).map(|i| a * (2.0 * PI * i as f64 / 4000.0).sin()));
        }
        let cycles = cycle_table(&grow, &force_of(&grow), &CycleOptions::default()).unwrap();
        assert_eq!(cycles.len(), 5, "{cycles:?}");
        for w in cycles.windows(2) {
            assert!(w[1].amplitude() > w[0].amplitude() && w[1].energy_j > w[0].energy_j);
        }
        // the backbone rises with δ: post-yield, each new peak is above the last
        let bb = backbone(&cycles);
        assert!(bb.len() >= 2 * cycles.len() - 1);
        for w in bb.windows(2) {
            assert!(w[1].0 > w[0].0 && w[1].1 > w[0].1, "{bb:?}");
        }
    }

    #[test]
    fn noise_below_the_threshold_makes_no_reversal() {
        // deterministic ±0.5 % of the range on δ: below the 2 % gate
        let clean = sine(1e-3, 3);
        let noisy: Vec<f64> = clean.iter().enumerate().map(|(i, d)| d + 1e-5 * if i % 2 == 0 { 1.0 } else { -1.0 }).collect();
        assert_eq!(reversals(&noisy, 0.02 * 2e-3).len(), reversals(&clean, 0.02 * 2e-3).len());
        assert_eq!(reversals(&clean, 0.02 * 2e-3).len(), 6);
        // …while a gate below the noise sees a reversal at nearly every sample
        assert!(reversals(&noisy, 1e-6).len() > 1000);
    }

    #[test]
    fn bad_options_and_lengths_are_named() {
        let d = sine(1e-3, 2);
        assert!(cycle_table(&d, &d[1..], &CycleOptions::default()).unwrap_err().to_string().contains("forces"));
        let e = cycle_table(&d, &d, &CycleOptions { threshold: 0.7 }).unwrap_err().to_string();
        assert!(e.contains("threshold") && e.contains("0.7"), "{e}");
    }
}
