//! Damage indicators: what changed between a healthy (baseline) element and
//! an identified one, on steady cycles δ = X sin ωt at stated amplitudes X
//! ([`crate::hysteresis::energy`]):
//!
//! * secant stiffness K_sec(X) = F(X)/X (N/m), F at the top of the loop;
//! * energy dissipated per cycle W(X) (J), with the viscous part at ω;
//! * asymmetry F(X)/|F(−X)| (–), 1 for a symmetric loop;
//! * α (–) and the asymmetry parameter φ (m⁻ⁿ): Wang–Wen's φ, and for the
//!   generalised law its equivalent (ψ₁ − ψ₃)/4 (the Wang–Wen identity of
//!   docs/model.md §1 read backwards); 0 for Bouc–Wen; none for the others;
//! * for a degrading element (bwbn, docs/model.md §8): δ_ν, δ_η and ζ_s
//!   against the baseline's, and ([`degradation_of`]) the strength and
//!   stiffness it loses per joule dissipated, what is left of them at the end of
//!   a record, and the pinch reached there. Its loop measures are those of
//!   the virgin element (ε = 0), since a degrading element has no steady
//!   cycle.

use super::shape::with_unit_a;
use crate::error::Result;
use crate::hysteresis::energy::{cycle_energy, steady_cycles};
use crate::hysteresis::Sweeper;
use crate::hysteresis::{BoucWenBaberNoori, Element, Hysteresis, Param};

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
    let e = &virgin(e);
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

/// The element at ε = 0: a bwbn element with its degradation and pinching
/// off (at ε = 0 the law is exactly that); any other element unchanged.
pub fn virgin(e: &Element) -> Element {
    match e {
        Element::Bwbn(b) => Element::Bwbn(BoucWenBaberNoori { bw: b.bw, ..Default::default() }),
        other => other.clone(),
    }
}

/// What a degrading element loses with the energy it dissipates.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Degradation {
    /// Hysteretic energy dissipated over the record, ε at its end (J).
    pub energy_j: f64,
    /// Relative strength lost per joule, at the start: z saturates at
    /// (A(ε)/(A ν(ε)))^(1/n) of its virgin value, whose slope at ε = 0 is
    /// −(δ_ν + δ_A/A)/n (1/J).
    pub strength_loss_per_j: f64,
    /// Relative stiffness lost per joule, at the start: the slope dz/dδ
    /// after a reversal is A(ε)/η(ε), falling at δ_η + δ_A/A (1/J).
    pub stiffness_loss_per_j: f64,
    /// Strength left at the record's end, (A(ε)/(A ν(ε)))^(1/n) (–).
    pub strength_left: f64,
    /// Stiffness left at the record's end, A(ε)/(A η(ε)) (–).
    pub stiffness_left: f64,
    /// Pinching severity ζ_s (–).
    pub zeta_s: f64,
    /// The pinch reached at the record's end, ζ₁(ε) = ζ_s (1 − e^(−p ε)) (–).
    pub pinch_reached: f64,
}

/// The [`Degradation`] of a bwbn element ridden along the deflection
/// record `delta` (m) from z = ε = 0; None for the other laws.
pub fn degradation_of(e: &Element, delta: &[f64]) -> Option<Degradation> {
    let Element::Bwbn(b) = e else { return None };
    let scale = 2.0 * delta.iter().fold(0.0f64, |m, d| m.max(d.abs()));
    let mut sw = b.path_sweeper(scale);
    let mut z = 0.0;
    for w in delta.windows(2) {
        if w[1] != w[0] {
            z = sw.sweep(w[0], w[1], z).z1;
        }
    }
    Some(degradation_at(b, sw.eps))
}

/// The [`Degradation`] of `b` at energy `eps` (J).
pub fn degradation_at(b: &BoucWenBaberNoori, eps: f64) -> Degradation {
    let (a, nu, eta) = b.degradation(eps);
    let a0 = b.bw.a;
    Degradation {
        energy_j: eps,
        strength_loss_per_j: (b.delta_nu + b.delta_a / a0) / b.bw.n,
        stiffness_loss_per_j: b.delta_eta + b.delta_a / a0,
        strength_left: (a / (a0 * nu)).max(0.0).powf(1.0 / b.bw.n),
        stiffness_left: a / (a0 * eta),
        zeta_s: b.zeta_s,
        pinch_reached: b.coefficients(eps).zeta1,
    }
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
    /// δ_ν, δ_η and ζ_s (baseline, identified) when both laws have them
    /// (bwbn); empty otherwise.
    pub degradation: Vec<(Param, f64, f64)>,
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
        degradation: [Param::DeltaNu, Param::DeltaEta, Param::ZetaS]
            .into_iter()
            .filter(|&p| baseline.kind().has(p) && current.kind().has(p))
            .map(|p| (p, baseline.get(p), current.get(p)))
            .collect(),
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
