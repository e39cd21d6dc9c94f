//! A two-rail track profile on a distance grid, evaluated by cubic Hermite
//! interpolation.
//!
//! At each node sᵢ (strictly increasing) each rail has a height uᵢ (m) and a
//! slope mᵢ = du/ds (–). Between nodes, with h = sᵢ₊₁ − sᵢ and
//! t = (s − sᵢ)/h ∈ [0, 1]:
//!
//! ```text
//! u(s) = h₀₀(t) uᵢ + h h₁₀(t) mᵢ + h₀₁(t) uᵢ₊₁ + h h₁₁(t) mᵢ₊₁
//! h₀₀ = 2t³ − 3t² + 1,  h₁₀ = t³ − 2t² + t,  h₀₁ = −2t³ + 3t²,  h₁₁ = t³ − t²
//! ```
//!
//! The interpolant passes through every (uᵢ, mᵢ), so it is C¹: value and
//! slope are continuous at the nodes, and it reproduces any cubic whose
//! values and slopes are given. It is never piecewise linear: a jump of the
//! slope at every node is a jump of the wheel velocity u̇ = v du/ds, which
//! stalls an adaptive ODE solver (docs/model.md §4).
//!
//! Generated profiles carry the shaping filter's own slope. For heights
//! alone (a measured profile) [`Profile::from_heights`] estimates the slopes
//! by differentiating the Lagrange polynomial through the five nearest
//! nodes (centred in the interior, one-sided at the ends; four nodes when
//! the profile has only four): fourth-order accurate on any grid, and exact
//! for cubics.
//!
//! Reference: Fritsch & Carlson, SIAM J. Numer. Anal. 17 (1980) 238–246
//! (cubic Hermite interpolation); docs/model.md §4.

use crate::error::{Error, Result};
use crate::hermite;

/// Nodes a profile needs at least (a cubic per interval, and the slope
/// stencil of [`Profile::from_heights`]).
pub const MIN_NODES: usize = 4;

/// Two rails (left, right) on one strictly increasing distance grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    s: Vec<f64>,
    left_u: Vec<f64>,
    left_m: Vec<f64>,
    right_u: Vec<f64>,
    right_m: Vec<f64>,
    /// (s₀, 1/h) when the grid is uniform (to 1e-6 h): O(1) lookup.
    uniform: Option<(f64, f64)>,
    /// How far outside [start, end] `eval` tolerates rounding (debug check).
    slack: f64,
    /// Per interval, the interpolant as [`Cell`]: what an evaluation
    /// reads, in one place.
    cells: Vec<Cell>,
}

/// One interval [s₀, s₀ + h] of both rails' interpolant, as cubics in
/// t = (s − s₀)/h: u = c₀ + t (c₁ + t (c₂ + t c₃)), with c₀ = uᵢ,
/// c₁ = h mᵢ, c₂ = 3 (uᵢ₊₁ − uᵢ) − h (2 mᵢ + mᵢ₊₁), c₃ = 2 (uᵢ − uᵢ₊₁) +
/// h (mᵢ + mᵢ₊₁) (`crate::hermite`'s cells).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cell {
    s0: f64,
    /// 1/h (1/m).
    inv_h: f64,
    left: [f64; 4],
    right: [f64; 4],
}

impl Profile {
    /// A profile from heights (m) and slopes (–) of both rails at the
    /// distances `s` (m). All five vectors must have the same length, at
    /// least [`MIN_NODES`]; every value finite; `s` strictly increasing.
    pub fn new(
        s: Vec<f64>,
        left_u: Vec<f64>,
        left_slope: Vec<f64>,
        right_u: Vec<f64>,
        right_slope: Vec<f64>,
    ) -> Result<Self> {
        check_grid(&s)?;
        for (name, v) in [
            ("left height", &left_u),
            ("left slope", &left_slope),
            ("right height", &right_u),
            ("right slope", &right_slope),
        ] {
            check_values(name, v, s.len())?;
        }
        let n = s.len();
        let span = s[n - 1] - s[0];
        let h = span / (n - 1) as f64;
        let uniform = s.iter().enumerate().all(|(k, &x)| (x - (s[0] + k as f64 * h)).abs() <= 1e-6 * h);
        let scale = s[0].abs().max(s[n - 1].abs());
        let slack = 1e-9 * h + 8.0 * f64::EPSILON * scale;
        let cells = (0..n - 1)
            .map(|i| {
                let h = s[i + 1] - s[i];
                let cubic = |u: &[f64], m: &[f64]| hermite::cell(u[i], u[i + 1], h * m[i], h * m[i + 1]);
                Cell { s0: s[i], inv_h: 1.0 / h, left: cubic(&left_u, &left_slope), right: cubic(&right_u, &right_slope) }
            })
            .collect();
        Ok(Profile {
            cells,
            uniform: if uniform { Some((s[0], 1.0 / h)) } else { None },
            s,
            left_u,
            left_m: left_slope,
            right_u,
            right_m: right_slope,
            slack,
        })
    }

    /// A profile from heights only (a measured profile): the slopes are
    /// estimated from the heights (see the module docs) so that the
    /// interpolant is C¹.
    pub fn from_heights(s: Vec<f64>, left_u: Vec<f64>, right_u: Vec<f64>) -> Result<Self> {
        check_grid(&s)?;
        check_values("left height", &left_u, s.len())?;
        check_values("right height", &right_u, s.len())?;
        let left_m = estimate_slopes(&s, &left_u);
        let right_m = estimate_slopes(&s, &right_u);
        Profile::new(s, left_u, left_m, right_u, right_m)
    }

    /// First node distance (m).
    pub fn start(&self) -> f64 {
        self.s[0]
    }

    /// Last node distance (m).
    pub fn end(&self) -> f64 {
        self.s[self.s.len() - 1]
    }

    /// True when [s0, s1] (m) lies inside [start, end] (and s0 ≤ s1).
    pub fn covers(&self, s0: f64, s1: f64) -> bool {
        s0 <= s1 && s0 >= self.start() && s1 <= self.end()
    }

    /// Number of nodes (at least [`MIN_NODES`]).
    pub fn len(&self) -> usize {
        self.s.len()
    }

    /// Always false: a profile has at least [`MIN_NODES`] nodes.
    pub fn is_empty(&self) -> bool {
        self.s.is_empty()
    }

    /// True when the grid is uniform (to 1e-6 of its spacing).
    pub fn is_uniform(&self) -> bool {
        self.uniform.is_some()
    }

    /// Node distances (m).
    pub fn distances(&self) -> &[f64] {
        &self.s
    }

    /// The first node distance (m) past `x` (the smallest sᵢ > x), or None
    /// past the last node: `distances()[distances().partition_point(|&s|
    /// s <= x)]`, found in O(1) on a uniform grid (the ride asks it at
    /// every node it passes).
    pub fn next_node(&self, x: f64) -> Option<f64> {
        let s = &self.s;
        let mut i = match self.uniform {
            Some((s0, inv_h)) => {
                let g = (x - s0) * inv_h;
                if g <= 0.0 { 0 } else { (g as usize).min(s.len() - 1) }
            }
            None => return s.get(s.partition_point(|&n| n <= x)).copied(),
        };
        // the grid may deviate from s₀ + k h by rounding: a step or two fixes it
        while i > 0 && s[i - 1] > x {
            i -= 1;
        }
        while i < s.len() && s[i] <= x {
            i += 1;
        }
        s.get(i).copied()
    }

    /// Left-rail heights at the nodes (m).
    pub fn left(&self) -> &[f64] {
        &self.left_u
    }

    /// Right-rail heights at the nodes (m).
    pub fn right(&self) -> &[f64] {
        &self.right_u
    }

    /// Left-rail slopes du/ds at the nodes (–).
    pub fn left_slope(&self) -> &[f64] {
        &self.left_m
    }

    /// Right-rail slopes du/ds at the nodes (–).
    pub fn right_slope(&self) -> &[f64] {
        &self.right_m
    }

    /// Index i of the interval [sᵢ, sᵢ₊₁] holding `s` (clamped to the first
    /// or last interval outside the grid).
    #[inline]
    pub fn interval(&self, s: f64) -> usize {
        let last = self.s.len() - 2;
        match self.uniform {
            Some((s0, inv_h)) => {
                let g = (s - s0) * inv_h;
                let mut i = if g <= 0.0 { 0 } else { (g as usize).min(last) };
                // the grid may deviate from s₀ + k h by rounding: one step fixes it
                while i > 0 && s < self.s[i] {
                    i -= 1;
                }
                while i < last && s > self.s[i + 1] {
                    i += 1;
                }
                i
            }
            None => self.s.partition_point(|&x| x <= s).saturating_sub(1).min(last),
        }
    }

    /// ((u_left, slope_left), (u_right, slope_right)) at distance `s` (m):
    /// heights in m, slopes du/ds (–).
    ///
    /// `s` must lie in [[`start`](Self::start), [`end`](Self::end)]; check
    /// with [`covers`](Self::covers). Every build asserts it (allowing
    /// rounding of 1e-9 of the spacing): beyond the ends the cubic would be
    /// extrapolated, which is meaningless. A ride checks its coverage once
    /// ([`crate::vehicle::excitation::TrackExcitation::new`]), so the
    /// assertion guards against a programming error only; two comparisons
    /// per call. [`try_eval`](Self::try_eval) returns an error instead.
    #[inline]
    pub fn eval(&self, s: f64) -> ([f64; 2], [f64; 2]) {
        self.check(s);
        self.eval_in(s, self.interval(s))
    }

    /// [`eval`](Self::eval) for calls with (mostly) increasing `s`: `hint`
    /// holds the last interval used and is updated; the lookup is O(1) when
    /// `s` is in that interval or the next one.
    #[inline]
    pub fn eval_with_hint(&self, s: f64, hint: &mut usize) -> ([f64; 2], [f64; 2]) {
        self.check(s);
        let last = self.s.len() - 2;
        let mut i = (*hint).min(last);
        if !(s >= self.s[i] && s <= self.s[i + 1]) {
            if i < last && s > self.s[i + 1] && s <= self.s[i + 2] {
                i += 1;
            } else {
                i = self.interval(s);
            }
        }
        *hint = i;
        self.eval_in(s, i)
    }

    /// [`eval`](Self::eval) with an error when `s` is outside the profile.
    pub fn try_eval(&self, s: f64) -> Result<([f64; 2], [f64; 2])> {
        if !(s >= self.start() && s <= self.end()) {
            return Err(Error::Input(format!(
                "track profile: distance {s} m is outside the profile [{}, {}] m",
                self.start(),
                self.end()
            )));
        }
        Ok(self.eval_in(s, self.interval(s)))
    }

    #[inline]
    fn check(&self, s: f64) {
        assert!(
            s >= self.start() - self.slack && s <= self.end() + self.slack,
            "track profile evaluated at s = {s} m, outside [{}, {}] m",
            self.start(),
            self.end()
        );
    }

    #[inline]
    fn eval_in(&self, s: f64, i: usize) -> ([f64; 2], [f64; 2]) {
        let c = &self.cells[i];
        let t = (s - c.s0) * c.inv_h;
        let rail = |cubic: &[f64; 4]| {
            let (u, du) = hermite::value_slope(cubic, t);
            [u, du * c.inv_h]
        };
        (rail(&c.left), rail(&c.right))
    }
}

fn check_grid(s: &[f64]) -> Result<()> {
    if s.len() < MIN_NODES {
        return Err(Error::Input(format!("track profile: {} nodes, at least {MIN_NODES} are needed", s.len())));
    }
    for (i, &x) in s.iter().enumerate() {
        if !x.is_finite() {
            return Err(Error::Input(format!("track profile: distance[{i}] = {x} is not finite")));
        }
        if i > 0 && x <= s[i - 1] {
            return Err(Error::Input(format!(
                "track profile: distance[{i}] = {x} m is not greater than distance[{}] = {} m (distances must be strictly increasing)",
                i - 1,
                s[i - 1]
            )));
        }
    }
    Ok(())
}

fn check_values(name: &str, v: &[f64], n: usize) -> Result<()> {
    if v.len() != n {
        return Err(Error::Input(format!("track profile: {name} has {} values, the distance grid {n}", v.len())));
    }
    if let Some((i, x)) = v.iter().enumerate().find(|(_, x)| !x.is_finite()) {
        return Err(Error::Input(format!("track profile: {name}[{i}] = {x} is not finite")));
    }
    Ok(())
}

/// Slopes at the nodes from the derivative of the Lagrange polynomial
/// through the (up to) five nearest nodes. Needs `s.len() >= 4`.
fn estimate_slopes(s: &[f64], u: &[f64]) -> Vec<f64> {
    let n = s.len();
    let m = n.min(5);
    (0..n)
        .map(|i| {
            let lo = i.saturating_sub(m / 2).min(n - m);
            let xs = &s[lo..lo + m];
            let ys = &u[lo..lo + m];
            let c = i - lo;
            let xi = xs[c];
            let mut d = 0.0;
            for j in 0..m {
                let w = if j == c {
                    (0..m).filter(|&k| k != c).map(|k| 1.0 / (xi - xs[k])).sum::<f64>()
                } else {
                    let num: f64 = (0..m).filter(|&k| k != c && k != j).map(|k| xi - xs[k]).product();
                    let den: f64 = (0..m).filter(|&k| k != j).map(|k| xs[j] - xs[k]).product();
                    num / den
                };
                d += w * ys[j];
            }
            d
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cubic(x: f64) -> (f64, f64) {
        (0.3 - 0.2 * x + 0.05 * x * x - 0.004 * x * x * x, -0.2 + 0.1 * x - 0.012 * x * x)
    }

    fn grid(nonuniform: bool) -> Vec<f64> {
        (0..40).map(|i| if nonuniform { i as f64 + 0.37 * (i as f64 * 1.7).sin() } else { 0.5 * i as f64 }).collect()
    }

    #[test]
    fn hermite_with_exact_slopes_reproduces_a_cubic() {
        for nonuniform in [false, true] {
            let s = grid(nonuniform);
            let (u, m): (Vec<f64>, Vec<f64>) = s.iter().map(|&x| cubic(x)).unzip();
            let p = Profile::new(s.clone(), u.clone(), m.clone(), u, m).unwrap();
            assert_eq!(p.is_uniform(), !nonuniform);
            let (a, b) = (p.start(), p.end());
            for k in 0..=1000 {
                let x = a + (b - a) * k as f64 / 1000.0;
                let ([ul, ml], [ur, mr]) = p.eval(x);
                let (ue, me) = cubic(x);
                assert!((ul - ue).abs() < 1e-12 && (ur - ue).abs() < 1e-12, "u at {x}: {ul} vs {ue}");
                assert!((ml - me).abs() < 1e-12 && (mr - me).abs() < 1e-12, "m at {x}: {ml} vs {me}");
            }
        }
    }

    #[test]
    fn estimated_slopes_are_exact_for_cubics_even_with_four_nodes() {
        for s in [grid(true), vec![0.0, 0.7, 1.1, 2.5]] {
            let u: Vec<f64> = s.iter().map(|&x| cubic(x).0).collect();
            let m = estimate_slopes(&s, &u);
            for (x, mi) in s.iter().zip(&m) {
                assert!((mi - cubic(*x).1).abs() < 1e-11, "slope at {x}: {mi} vs {}", cubic(*x).1);
            }
        }
    }

    #[test]
    fn estimated_slopes_are_fourth_order() {
        // u = sin s: halving h must cut the slope error by ≈ 2⁴ = 16 (> 12)
        let err = |h: f64| {
            let s: Vec<f64> = (0..200).map(|i| i as f64 * h).collect();
            let u: Vec<f64> = s.iter().map(|x| x.sin()).collect();
            let m = estimate_slopes(&s, &u);
            s.iter().zip(&m).map(|(x, mi)| (mi - x.cos()).abs()).fold(0.0, f64::max)
        };
        let (e1, e2) = (err(0.1), err(0.05));
        assert!(e1 / e2 > 12.0, "{e1} / {e2}");
    }

    #[test]
    fn nodes_are_interpolated_and_slope_is_continuous() {
        let s = grid(true);
        let u: Vec<f64> = s.iter().map(|x| (x * 1.3).sin() + 0.1 * x).collect();
        let p = Profile::from_heights(s.clone(), u.clone(), u.iter().map(|x| -x).collect()).unwrap();
        for i in 1..s.len() - 1 {
            let ([ul, ml], [ur, _]) = p.eval(s[i]);
            assert!((ul - u[i]).abs() < 1e-14 && (ur + u[i]).abs() < 1e-14);
            assert!((ml - p.left_slope()[i]).abs() < 1e-13);
            let eps = 1e-7;
            let ([a, ma], _) = p.eval(s[i] - eps);
            let ([b, mb], _) = p.eval(s[i] + eps);
            // |Δu| ≲ 2 ε |m|, |Δm| ≲ 2 ε |u''| (u'' of the cubics is O(10))
            assert!((a - b).abs() < 1e-6 && (ma - mb).abs() < 1e-5, "jump at {}: {} {}", s[i], a - b, ma - mb);
        }
    }

    #[test]
    fn hint_and_lookup_agree() {
        for nonuniform in [false, true] {
            let s = grid(nonuniform);
            let u: Vec<f64> = s.iter().map(|x| x.cos()).collect();
            let p = Profile::from_heights(s, u.clone(), u).unwrap();
            let mut hint = 0;
            for k in 0..=997 {
                let x = p.start() + (p.end() - p.start()) * k as f64 / 997.0;
                let i = p.interval(x);
                assert!(p.distances()[i] <= x && x <= p.distances()[i + 1]);
                assert_eq!(p.eval_with_hint(x, &mut hint), p.eval(x));
            }
            // jumping back works too
            assert_eq!(p.eval_with_hint(p.start() + 1.0, &mut hint), p.eval(p.start() + 1.0));
        }
    }

    #[test]
    fn next_node_is_the_searched_one() {
        // a grid that starts off zero and whose nodes are rounded sums, as
        // a generated track's, and a nonuniform one: every node itself,
        // an ulp or two either side, between nodes and outside the grid
        let rounded: Vec<f64> = (0..400).map(|i| -19.9 + 0.5 * i as f64).collect();
        for s in [rounded, grid(false), grid(true)] {
            let u = vec![0.0; s.len()];
            let p = Profile::from_heights(s.clone(), u.clone(), u).unwrap();
            let searched = |x: f64| s.get(s.partition_point(|&n| n <= x)).copied();
            let mut xs = vec![s[0] - 1.0, s[s.len() - 1] + 1.0, f64::NAN];
            for w in s.windows(2) {
                let ulp = (w[0].abs() * f64::EPSILON).max(f64::MIN_POSITIVE);
                for x in [w[0], w[0] + ulp, w[0] - ulp, 0.5 * (w[0] + w[1]), w[0] + 1e-12] {
                    xs.push(x);
                }
            }
            for x in xs {
                assert_eq!(p.next_node(x), searched(x), "x = {x}");
            }
        }
    }

    #[test]
    fn range_checks() {
        let s = grid(false);
        let u = vec![0.0; s.len()];
        let p = Profile::from_heights(s, u.clone(), u).unwrap();
        assert!(p.covers(0.0, p.end()));
        assert!(!p.covers(-0.1, 1.0));
        assert!(!p.covers(1.0, p.end() + 0.1));
        assert!(p.try_eval(p.end() + 0.1).unwrap_err().to_string().contains("outside"));
        assert!(p.try_eval(p.end()).is_ok());
    }

    #[test]
    #[should_panic(expected = "outside")]
    fn eval_outside_the_profile_panics_in_every_build() {
        let s = grid(false);
        let u = vec![0.0; s.len()];
        let p = Profile::from_heights(s, u.clone(), u).unwrap();
        let _ = p.eval(p.end() + 0.01);
    }

    #[test]
    fn validation_names_index_and_value() {
        let u = vec![0.0; 5];
        let e = Profile::from_heights(vec![0.0, 1.0, 1.0, 2.0, 3.0], u.clone(), u.clone()).unwrap_err().to_string();
        assert!(e.contains("distance[2] = 1") && e.contains("distance[1] = 1"), "{e}");
        let e =
            Profile::from_heights(vec![0.0, 1.0, f64::NAN, 2.0, 3.0], u.clone(), u.clone()).unwrap_err().to_string();
        assert!(e.contains("distance[2] = NaN"), "{e}");
        let mut bad = u.clone();
        bad[3] = f64::INFINITY;
        let e = Profile::from_heights(vec![0.0, 1.0, 2.0, 3.0, 4.0], u.clone(), bad).unwrap_err().to_string();
        assert!(e.contains("right height[3] = inf"), "{e}");
        let e = Profile::from_heights(vec![0.0, 1.0, 2.0], vec![0.0; 3], vec![0.0; 3]).unwrap_err().to_string();
        assert!(e.contains("3 nodes"), "{e}");
        let e = Profile::new(vec![0.0, 1.0, 2.0, 3.0], vec![0.0; 4], vec![0.0; 3], vec![0.0; 4], vec![0.0; 4])
            .unwrap_err()
            .to_string();
        assert!(e.contains("left slope has 3 values"), "{e}");
    }
}
