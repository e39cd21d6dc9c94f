//! Damage indicators: what changed between a healthy (baseline) element and
//! an identified one, on steady cycles δ = X sin ωt at stated amplitudes X
//! ([`crate::hysteresis::energy`]):
//!
//! * secant stiffness K_sec(X) = F(X)/X (N/m), F at the top of the loop;
//! * energy dissipated per cycle W(X) (J), with the viscous part at ω;
//! * asymmetry F(X)/|F(−X)| (–), 1 for a symmetric loop;
//! * α (–) and the asymmetry parameter φ (m⁻ⁿ): Wang–Wen's φ, and for the
//!   generalised law its equivalent (ψ₁ − ψ₃)/4 (the Wang–Wen identity of
//!   docs/model.md §1 read backwards); 0 for Bouc–Wen; none for the others.

use super::shape::with_unit_a;
use crate::error::Result;
use crate::hysteresis::energy::{cycle_energy, steady_cycles};
use crate::hysteresis::{Element, Hysteresis};

/// Loop measures of one element at one amplitude.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoopMeasures {
    /// Amplitude X (m).
    pub amplitude_m: f64,
    /// Secant stiffness F(X)/X (N/m).
    pub secant_stiffness: f64,
    /// Energy per cycle W (J).
    pub energy_j: f64,
    /// F(X)/|F(−X)| (–).
    pub asymmetry: f64,
}

/// Loop measures of `e` at each amplitude (m), viscous part at ω (rad/s).
pub fn loop_measures(e: &Element, amplitudes: &[f64], omega: f64) -> Result<Vec<LoopMeasures>> {
    let cycles = steady_cycles(e, amplitudes)?;
    Ok(cycles
        .iter()
        .map(|c| {
            let top = e.force(c.amplitude, 0.0, c.z_top);
            let bottom = e.force(-c.amplitude, 0.0, c.z_bottom);
            LoopMeasures {
                amplitude_m: c.amplitude,
                secant_stiffness: top / c.amplitude,
                energy_j: cycle_energy(e, c, omega),
                asymmetry: top / bottom.abs().max(f64::MIN_POSITIVE),
            }
        })
        .collect())
}

/// α of a law (None for the linear law).
pub fn alpha_of(e: &Element) -> Option<f64> {
    match with_unit_a(e) {
        Element::Linear(_) => None,
        Element::Bilinear(l) => Some(l.alpha),
        Element::Bw(l) => Some(l.alpha),
        Element::Ww(l) => Some(l.alpha),
        Element::Gbw(l) => Some(l.alpha),
        Element::Bwbn(l) => Some(l.bw.alpha),
    }
}

/// The asymmetry parameter φ (m⁻ⁿ; see the module docs).
pub fn phi_of(e: &Element) -> Option<f64> {
    match with_unit_a(e) {
        Element::Bw(_) | Element::Bwbn(_) => Some(0.0),
        Element::Ww(l) => Some(l.phi),
        Element::Gbw(l) => {
            let p = l.psi_phases();
            Some(l.c * (p[0] - p[2]) / 4.0)
        }
        _ => None,
    }
}

/// Baseline against identified element.
#[derive(Debug, Clone, PartialEq)]
pub struct Damage {
    /// Loop measures of the baseline at each amplitude.
    pub baseline: Vec<LoopMeasures>,
    /// Loop measures of the identified element.
    pub current: Vec<LoopMeasures>,
    /// α (baseline, identified), when both laws have it.
    pub alpha: Option<(f64, f64)>,
    /// φ (baseline, identified), when both laws have it.
    pub phi: Option<(f64, f64)>,
}

/// Relative change (b − a)/|a|.
pub fn relative_change(a: f64, b: f64) -> f64 {
    (b - a) / a.abs().max(f64::MIN_POSITIVE)
}

/// Damage indicators of `current` against `baseline` at `amplitudes` (m),
/// viscous parts at ω (rad/s).
pub fn damage_indicators(baseline: &Element, current: &Element, amplitudes: &[f64], omega: f64) -> Result<Damage> {
    Ok(Damage {
        baseline: loop_measures(baseline, amplitudes, omega)?,
        current: loop_measures(current, amplitudes, omega)?,
        alpha: alpha_of(baseline).zip(alpha_of(current)),
        phi: phi_of(baseline).zip(phi_of(current)),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::{Bilinear, GeneralizedBoucWen, Linear, WangWen};

    #[test]
    fn bilinear_measures_match_the_closed_forms() {
        // K_sec = αk + (1−α)k x_y/X and W = 4(1−α)k x_y (X − x_y) for X > x_y
        let e = Element::Bilinear(Bilinear { k: 2e5, alpha: 0.3, x_y: 2e-3, b: 0.0 });
        let m = loop_measures(&e, &[5e-3], 1.0).unwrap()[0];
        let ksec = 0.3 * 2e5 + 0.7 * 2e5 * 2e-3 / 5e-3;
        let w = 4.0 * 0.7 * 2e5 * 2e-3 * 3e-3;
        assert!((m.secant_stiffness - ksec).abs() < 1e-9 * ksec, "{m:?}");
        assert!((m.energy_j - w).abs() < 1e-9 * w, "{m:?}");
        assert!((m.asymmetry - 1.0).abs() < 1e-12);
        let lin = loop_measures(&Element::Linear(Linear { k: 1e5, b: 1e3 }), &[1e-2], 2.0).unwrap()[0];
        assert!((lin.energy_j - std::f64::consts::PI * 1e3 * 2.0 * 1e-4).abs() < 1e-12);
    }

    #[test]
    fn wang_wen_phi_shows_as_asymmetry_and_in_the_gbw_equivalent() {
        let ww = WangWen { phi: 80.0, ..Default::default() };
        let m = loop_measures(&Element::Ww(ww), &[8e-3], 1.0).unwrap()[0];
        // φ > 0 raises ψ for z > 0, so the positive branch saturates lower
        assert!(m.asymmetry < 1.0, "{m:?}");
        let beta_vec = [ww.beta + ww.gamma, -ww.gamma, ww.gamma, 0.0, ww.phi, ww.phi];
        let g = Element::Gbw(GeneralizedBoucWen { c: 1.0, beta_vec, k: ww.k, alpha: ww.alpha, n: ww.n, a: 1.0, b: 0.0 });
        assert!((phi_of(&g).unwrap() - 80.0).abs() < 1e-9);
        let d = damage_indicators(&Element::Ww(WangWen::default()), &Element::Ww(ww), &[8e-3], 1.0).unwrap();
        assert_eq!(d.phi, Some((WangWen::default().phi, 80.0)));
    }
}
