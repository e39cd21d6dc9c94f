//! Hysteresis loops in time: δ(t) = X sin(2π f t) applied to an element.
//!
//! Rate independence lets z follow from monotone sweeps between samples
//! (the reversals at ωt = π/2, 3π/2 are samples), so the traced z is as
//! accurate as the energy computation; the force adds the rate-dependent
//! term b δ̇ at each sample.

use super::energy::steady_cycle_with;
use super::Hysteresis;
use crate::error::{Error, Result};
use std::f64::consts::PI;

/// A sampled loop; all vectors have the same length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct LoopTrace {
    /// Time (s).
    pub time: Vec<f64>,
    /// Deflection δ (m).
    pub delta: Vec<f64>,
    /// Deflection rate δ̇ (m/s).
    pub delta_dot: Vec<f64>,
    /// Internal state z (m).
    pub z: Vec<f64>,
    /// Force F (N).
    pub force: Vec<f64>,
}

/// Where the trace starts.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Start {
    /// On the steady cycle (one cycle is the closed loop).
    Steady,
    /// From rest, z = 0 at δ = 0 (the first cycles show the transient).
    Virgin,
}

/// Trace `cycles` cycles of amplitude `x` (m) at `freq_hz` with
/// `samples_per_cycle` samples (a multiple of 4, ≥ 8).
pub fn trace_loop<H: Hysteresis + ?Sized>(
    h: &H,
    x: f64,
    freq_hz: f64,
    cycles: usize,
    samples_per_cycle: usize,
    start: Start,
) -> Result<LoopTrace> {
    if !(freq_hz.is_finite() && freq_hz > 0.0) {
        return Err(Error::param("frequency", freq_hz, "must be finite and > 0"));
    }
    if cycles == 0 {
        return Err(Error::param("cycles", 0.0, "must be >= 1"));
    }
    if samples_per_cycle < 8 || samples_per_cycle % 4 != 0 {
        return Err(Error::param("samples_per_cycle", samples_per_cycle as f64, "must be a multiple of 4 and >= 8"));
    }
    let mut sw = h.sweeper(2.0 * x);
    let mut z = match start {
        Start::Virgin => 0.0,
        Start::Steady => {
            let c = steady_cycle_with(h, &mut *sw, x)?;
            // on the loading branch at δ = 0
            sw.sweep(-x, 0.0, c.z_bottom).z1
        }
    };
    let w = 2.0 * PI * freq_hz;
    let n = cycles * samples_per_cycle;
    let mut tr = LoopTrace::default();
    let mut prev = 0.0;
    for i in 0..=n {
        let phase = 2.0 * PI * i as f64 / samples_per_cycle as f64;
        let t = phase / w;
        // exact values at the quarter points keep the reversals sharp
        let q = i % samples_per_cycle;
        let d = match q * 4 / samples_per_cycle {
            _ if q == 0 => 0.0,
            _ if q * 4 == samples_per_cycle => x,
            _ if q * 2 == samples_per_cycle => 0.0,
            _ if q * 4 == 3 * samples_per_cycle => -x,
            _ => x * phase.sin(),
        };
        if i > 0 && d != prev {
            z = sw.sweep(prev, d, z).z1;
        }
        let v = x * w * phase.cos();
        tr.time.push(t);
        tr.delta.push(d);
        tr.delta_dot.push(v);
        tr.z.push(z);
        tr.force.push(h.force(d, v, z));
        prev = d;
    }
    Ok(tr)
}

/// z along a sampled deflection record δ₀, δ₁, … (m), starting from `z0`
/// (m) at δ₀. The path between samples is taken as linear in δ, so each
/// step is one monotone sweep; a rate-independent law's z is then exact (to
/// the sweep tolerance) for that path. Writes into `z` (resized to
/// `delta.len()`). A sweep that fails (an inadmissible shape running away)
/// leaves z non-finite from there on.
pub fn z_along<H: Hysteresis + ?Sized>(h: &H, delta: &[f64], z0: f64, z: &mut Vec<f64>) {
    z_along_coarse(h, delta, z0, z, 1.0)
}

/// [`z_along`] with the sweeper's scale (2 max |δ|) multiplied by `coarse`
/// (≥ 1): a law integrated in fixed steps of the scale (bwbn) then takes
/// steps `coarse` times as long; exact and adaptive sweeps do not change.
pub fn z_along_coarse<H: Hysteresis + ?Sized>(h: &H, delta: &[f64], z0: f64, z: &mut Vec<f64>, coarse: f64) {
    z.clear();
    if delta.is_empty() {
        return;
    }
    let scale = delta.iter().fold(0.0f64, |m, d| m.max(d.abs())).max(f64::MIN_POSITIVE) * 2.0 * coarse.max(1.0);
    let mut sw = h.sweeper(scale);
    let mut zi = z0;
    z.push(zi);
    for w in delta.windows(2) {
        if w[1] != w[0] && zi.is_finite() {
            zi = sw.sweep(w[0], w[1], zi).z1;
        }
        z.push(zi);
    }
}

impl LoopTrace {
    /// Smallest and largest force (N); (+∞, −∞) for an empty trace.
    pub fn force_range(&self) -> (f64, f64) {
        let max = self.force.iter().cloned().fold(f64::NEG_INFINITY, f64::max);
        let min = self.force.iter().cloned().fold(f64::INFINITY, f64::min);
        (min, max)
    }

    /// W of each cycle (J): the trapezoid ∮ F dδ over samples
    /// j·s … (j + 1)·s for `samples_per_cycle` = s, the viscous part
    /// included. A degrading element's loops differ cycle by cycle.
    pub fn cycle_energies(&self, samples_per_cycle: usize) -> Vec<f64> {
        let s = samples_per_cycle.max(1);
        let cycles = self.delta.len().saturating_sub(1) / s;
        (0..cycles)
            .map(|j| {
                (j * s + 1..=(j + 1) * s)
                    .map(|i| 0.5 * (self.force[i] + self.force[i - 1]) * (self.delta[i] - self.delta[i - 1]))
                    .sum()
            })
            .collect()
    }

    /// Secant stiffness F/δ (N/m) at the first sample of the largest δ
    /// (δ = X on a traced loop); NaN for an empty trace.
    pub fn secant_at_peak(&self) -> f64 {
        let top = self.delta.iter().enumerate().rev().max_by(|a, b| a.1.total_cmp(b.1)).map(|(i, _)| i);
        top.map_or(f64::NAN, |i| self.force[i] / self.delta[i])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::energy::energy_per_cycle;
    use crate::hysteresis::{BoucWen, Linear};

    /// Trapezoidal ∮ F dδ of a traced steady loop.
    fn area(tr: &LoopTrace) -> f64 {
        (1..tr.delta.len()).map(|i| 0.5 * (tr.force[i] + tr.force[i - 1]) * (tr.delta[i] - tr.delta[i - 1])).sum()
    }

    #[test]
    fn traced_area_matches_energy_per_cycle() {
        let e = BoucWen::default();
        let x = 6e-3;
        let tr = trace_loop(&e, x, 1.0, 1, 4000, Start::Steady).unwrap();
        let w = energy_per_cycle(&e, x, 2.0 * PI).unwrap();
        // trapezoidal rule on 4000 points: O(h²) ≈ 1e-5 relative
        assert!((area(&tr) - w).abs() < 1e-4 * w, "{} vs {w}", area(&tr));
        // a steady loop closes
        assert!((tr.z[0] - tr.z[tr.z.len() - 1]).abs() < 1e-9 * x);
    }

    #[test]
    fn cycle_energies_are_the_traced_areas() {
        // one steady cycle: the area itself; five from rest: the first one
        // (virgin loading) differs, the last equals the steady W to the
        // trapezoid's 1e-4 and the Bouc–Wen transient's decay
        let e = BoucWen::default();
        let tr = trace_loop(&e, 6e-3, 1.0, 1, 4000, Start::Steady).unwrap();
        assert_eq!(tr.cycle_energies(4000), vec![area(&tr)]);
        let w = energy_per_cycle(&e, 6e-3, 2.0 * PI).unwrap();
        let tr = trace_loop(&e, 6e-3, 1.0, 5, 4000, Start::Virgin).unwrap();
        let ws = tr.cycle_energies(4000);
        assert_eq!(ws.len(), 5);
        assert!((ws[4] - w).abs() < 1e-4 * w && (ws[0] - w).abs() > 1e-3 * w, "{ws:?} vs {w}");
    }

    #[test]
    fn linear_loop_is_the_viscous_ellipse() {
        let e = Linear { k: 1e5, b: 1e3 };
        let x = 1e-2;
        let tr = trace_loop(&e, x, 2.0, 1, 4000, Start::Steady).unwrap();
        let exact = PI * 1e3 * 4.0 * PI * x * x;
        assert!((area(&tr) - exact).abs() < 1e-4 * exact);
    }

    #[test]
    fn force_range_and_secant_at_the_peak() {
        let e = Linear { k: 2e5, b: 1e3 };
        let x = 5e-3;
        let tr = trace_loop(&e, x, 1.0, 1, 400, Start::Steady).unwrap();
        // at δ = X the velocity is 0 (up to the sine's rounding): F(X)/X = k
        assert!((tr.secant_at_peak() / 2e5 - 1.0).abs() < 1e-12, "{}", tr.secant_at_peak());
        let (lo, hi) = tr.force_range();
        let amp = x * (2e5f64.powi(2) + (1e3 * 2.0 * PI).powi(2)).sqrt();
        assert!(lo < -0.999 * amp && lo >= -amp * (1.0 + 1e-12) && hi > 0.999 * amp && hi <= amp * (1.0 + 1e-12), "{lo} {hi} {amp}");
        let empty = LoopTrace::default();
        assert!(empty.secant_at_peak().is_nan() && empty.force_range() == (f64::INFINITY, f64::NEG_INFINITY));
    }
}
