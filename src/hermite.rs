//! Cubic Hermite cells: a cubic on one interval, from its end values and
//! slopes, kept as the coefficients of its power form in the position
//! θ ∈ [0, 1] across the interval, so that an evaluation is one Horner
//! scheme (the master curves and their inverse, `hysteresis::master`; the
//! track profile, `track::profile`).
//!
//! ```text
//! p(θ) = c₀ + θ (c₁ + θ (c₂ + θ c₃)),   c₀ = y₀,  c₁ = d₀,
//! c₂ = 3 (y₁ − y₀) − 2 d₀ − d₁,          c₃ = 2 (y₀ − y₁) + d₀ + d₁
//! ```
//!
//! with d the slopes per unit θ (the slope in x times the interval's
//! width): the Hermite basis collected by powers of θ (C. de Boor, *A
//! Practical Guide to Splines*, Springer 1978, ch. IV).

/// The coefficients [c₀, c₁, c₂, c₃] of the cubic with values `y0`, `y1`
/// and slopes per unit θ `d0`, `d1` at θ = 0 and 1.
#[inline]
pub(crate) fn cell(y0: f64, y1: f64, d0: f64, d1: f64) -> [f64; 4] {
    [y0, d0, 3.0 * (y1 - y0) - 2.0 * d0 - d1, 2.0 * (y0 - y1) + d0 + d1]
}

/// p(θ).
#[inline(always)]
pub(crate) fn value(&[c0, c1, c2, c3]: &[f64; 4], th: f64) -> f64 {
    c0 + th * (c1 + th * (c2 + th * c3))
}

/// (p(θ), dp/dθ).
#[inline(always)]
pub(crate) fn value_slope(&[c0, c1, c2, c3]: &[f64; 4], th: f64) -> (f64, f64) {
    (c0 + th * (c1 + th * (c2 + th * c3)), c1 + th * (2.0 * c2 + 3.0 * th * c3))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_cell_has_its_end_values_and_slopes_and_reproduces_a_cubic() {
        let c = cell(0.3, -1.2, 0.7, 2.5);
        assert_eq!(value_slope(&c, 0.0), (0.3, 0.7));
        let (y1, d1) = value_slope(&c, 1.0);
        assert!((y1 + 1.2).abs() < 1e-15 && (d1 - 2.5).abs() < 1e-14, "{y1} {d1}");
        // a cubic's own ends give the cubic back
        let q = |t: f64| 0.1 - 0.4 * t + 0.9 * t * t - 0.25 * t * t * t;
        let dq = |t: f64| -0.4 + 1.8 * t - 0.75 * t * t;
        let c = cell(q(0.0), q(1.0), dq(0.0), dq(1.0));
        for k in 0..=10 {
            let t = k as f64 / 10.0;
            let (y, d) = value_slope(&c, t);
            assert!((y - q(t)).abs() < 1e-15 && (d - dq(t)).abs() < 1e-14 && value(&c, t) == y, "θ {t}");
        }
    }
}
