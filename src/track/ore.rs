//! ORE B176 vertical track-irregularity spectrum.
//!
//! One-sided power spectral density in m²/(rad/m), Ω the spatial angular
//! frequency in rad/m:
//!
//! ```text
//! S(Ω) = A b² / ((Ω² + a²)(Ω² + b²))
//! σ² = ∫₀^∞ S(Ω) dΩ = π A b / (2 a (a + b))
//! ```
//!
//! with a = 0.0206 rad/m, b = 0.8246 rad/m and A = 4.032e−7 m·rad (good
//! track, σ = 5.48 mm) or 1.08e−6 m·rad (poor track, σ = 8.96 mm).
//!
//! Reference: the ORE B176 spectrum (ORE, the research office of the UIC)
//! as given by Sága et al., CMES 146(3), 2026, Eq. (19) and its refs.
//! [29, 30]; docs/model.md §4.

use crate::error::{Error, Result};
use crate::hysteresis::check;
use std::f64::consts::PI;
use std::fmt;
use std::str::FromStr;

/// ORE B176 spectrum parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct OreB176 {
    /// Lower corner a (rad/m), > 0. Default 0.0206 rad/m.
    pub a: f64,
    /// Upper corner b (rad/m), > 0. Default 0.8246 rad/m.
    pub b: f64,
    /// Roughness level A (m·rad), > 0. Default 4.032e−7 m·rad (good track).
    pub big_a: f64,
}

impl Default for OreB176 {
    fn default() -> Self {
        OreB176 { a: 0.0206, b: 0.8246, big_a: 4.032e-7 }
    }
}

impl OreB176 {
    /// Good track: A = 4.032e−7 m·rad (the default), σ = 5.48 mm.
    pub fn good() -> Self {
        OreB176::default()
    }

    /// Poor track: A = 1.08e−6 m·rad, σ = 8.96 mm.
    pub fn poor() -> Self {
        OreB176 { big_a: 1.08e-6, ..OreB176::default() }
    }

    /// a, b and A finite and > 0.
    pub fn validate(&self) -> Result<()> {
        check::positive("a", self.a)?;
        check::positive("b", self.b)?;
        check::positive("A", self.big_a)
    }

    /// One-sided PSD S(Ω) in m²/(rad/m) at Ω (rad/m).
    #[inline]
    pub fn psd(&self, omega: f64) -> f64 {
        let w2 = omega * omega;
        self.big_a * self.b * self.b / ((w2 + self.a * self.a) * (w2 + self.b * self.b))
    }

    /// Variance σ² = ∫₀^∞ S dΩ = π A b / (2 a (a + b)) in m².
    pub fn variance(&self) -> f64 {
        PI * self.big_a * self.b / (2.0 * self.a * (self.a + self.b))
    }

    /// Gain g of the shaping filter U'' + (a+b)U' + ab U = g ξ(s) driven by
    /// unit-intensity white noise in s: g = b √(π A).
    pub fn filter_gain(&self) -> f64 {
        (PI * self.big_a).sqrt() * self.b
    }

    /// Stationary variance of the slope U' = dU/ds (–):
    /// g² / (2 (a + b)) = π A b² / (2 (a + b)).
    pub fn slope_variance(&self) -> f64 {
        PI * self.big_a * self.b * self.b / (2.0 * (self.a + self.b))
    }
}

/// Track quality class of the ORE B176 spectrum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Quality {
    /// A = 4.032e−7 m·rad.
    Good,
    /// A = 1.08e−6 m·rad.
    Poor,
}

impl Quality {
    /// Names accepted by [`FromStr`] and written by [`fmt::Display`].
    pub const NAMES: [&'static str; 2] = ["good", "poor"];

    /// The spectrum of this quality class.
    pub fn ore(self) -> OreB176 {
        match self {
            Quality::Good => OreB176::good(),
            Quality::Poor => OreB176::poor(),
        }
    }

    /// `"good"` or `"poor"`.
    pub fn name(self) -> &'static str {
        match self {
            Quality::Good => "good",
            Quality::Poor => "poor",
        }
    }
}

impl fmt::Display for Quality {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Quality {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "good" => Ok(Quality::Good),
            "poor" => Ok(Quality::Poor),
            _ => Err(Error::Spec(format!("unknown track quality `{s}`: expected one of good, poor"))),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sigma_matches_model_md() {
        // docs/model.md §4: σ = 5.48 mm (good), 8.96 mm (poor), to the quoted digits
        assert!((OreB176::good().variance().sqrt() * 1e3 - 5.48).abs() < 0.005);
        assert!((OreB176::poor().variance().sqrt() * 1e3 - 8.96).abs() < 0.005);
    }

    #[test]
    fn variance_is_the_integral_of_the_psd() {
        // ∫₀^∞ S dΩ by the substitution Ω = tan θ (θ ∈ [0, π/2)) and the
        // midpoint rule with 200 000 points: error far below 1e-6 relative.
        let ore = OreB176::poor();
        let n = 200_000;
        let h = 0.5 * PI / n as f64;
        let integral: f64 = (0..n)
            .map(|i| {
                let th = (i as f64 + 0.5) * h;
                ore.psd(th.tan()) / th.cos().powi(2)
            })
            .sum::<f64>()
            * h;
        assert!((integral / ore.variance() - 1.0).abs() < 1e-6, "{integral} vs {}", ore.variance());
    }

    #[test]
    fn psd_values_and_gain() {
        let ore = OreB176::good();
        // S(0) = A / a²
        assert!((ore.psd(0.0) - ore.big_a / (ore.a * ore.a)).abs() < 1e-12 * ore.psd(0.0));
        // high-frequency asymptote A b² / Ω⁴
        let w = 1e3;
        assert!((ore.psd(w) * w.powi(4) / (ore.big_a * ore.b * ore.b) - 1.0).abs() < 1e-5);
        // filter: one-sided S = g² / (π |(iΩ + a)(iΩ + b)|²)
        let g2 = ore.filter_gain().powi(2);
        for w in [0.01, 0.3, 2.0] {
            let h2 = (w * w + ore.a * ore.a) * (w * w + ore.b * ore.b);
            assert!((g2 / (PI * h2) / ore.psd(w) - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn validate_names_the_parameter() {
        let e = OreB176 { a: -1.0, ..OreB176::good() }.validate().unwrap_err().to_string();
        assert!(e.contains("`a` = -1"), "{e}");
        let e = OreB176 { big_a: f64::NAN, ..OreB176::good() }.validate().unwrap_err().to_string();
        assert!(e.contains("`A` = NaN"), "{e}");
        assert!(OreB176::poor().validate().is_ok());
    }

    #[test]
    fn quality_parses_and_lists_allowed_values() {
        assert_eq!("good".parse::<Quality>().unwrap(), Quality::Good);
        assert_eq!("poor".parse::<Quality>().unwrap().ore(), OreB176::poor());
        assert_eq!(Quality::Poor.to_string(), "poor");
        let e = "bad".parse::<Quality>().unwrap_err().to_string();
        assert!(e.contains("`bad`") && e.contains("good, poor"), "{e}");
    }
}
