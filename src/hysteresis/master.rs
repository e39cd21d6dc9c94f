//! The smooth laws' z in the time domain without integrating it: z read off
//! tabulated master curves along each monotone stretch of δ(t).
//!
//! Along a path on which sgn δ̇ (and, for the generalised law, sgn δ) stay
//! fixed, every smooth law is the autonomous equation in δ
//!
//! ```text
//! dz/dδ = A − ψ(sgn z) |z|ⁿ
//! ```
//!
//! ([`super::smooth`]). Every solution of it is a shift of one **branch**
//! z = B(δ − c), the solution through B(0) = 0; each side of z = 0 is a
//! scaling of a universal curve of the law's n,
//!
//! ```text
//! B(x) =  s₊ U(x / t₊)      x ≥ 0,    s = (A/|ψ|)^(1/n),  t = s/A
//! B(x) = −s₋ U(−x / t₋)     x < 0,    du/dσ = 1 − sgn(ψ) uⁿ,  u(0) = 0
//! ```
//!
//! (ψ = 0: U(σ) = σ). A ride then keeps, per element, the offset c of its
//! current branch: z and dz/dδ at any stage are one table look-up. A
//! reversal (δ̇ changes sign) or a sign change of δ (generalised law)
//! starts a new branch through the point reached, found by inverting the
//! table ([`MasterTable::inverse`]).
//!
//! **The table.** U is tabulated as cubic Hermite cells with the exact
//! derivative 1 − sgn(ψ) uⁿ at their ends, 128 cells per octave of σ from
//! 2⁻⁴⁰ up: the cells' relative width is constant, so the cusp of uⁿ at
//! u = 0 is resolved at every scale (the interpolation error of a cell of
//! width h at σ is ~ h⁴ |U''''| ~ 128⁻⁴ σ^(1+n), below 1e-11 of s for
//! σ ≤ 1, and smaller on the smooth saturating tail). A cell is found from
//! the bits of σ (exponent and leading mantissa bits) without a search. The
//! node values are integrated by Dormand–Prince 5(4) at a relative
//! tolerance of 1e-13. The inverse σ = U⁻¹(u), needed at every reversal,
//! is tabulated the same way, 32 cubic Hermite cells per octave of u (and,
//! on a saturating curve, per octave of 1 − u, where U⁻¹ ~ −ln(1 − u)
//! is smooth in relative width of 1 − u): one cell found from the bits of
//! u gives σ within 1e-8, and one Newton step on U leaves ~1e-16. A
//! table is built once per process and shared by every ride that needs it
//! ([`MasterTable::shared`]).
//!
//! **Within a step.** A reversal inside an integration step is placed at
//! the extreme of the cubic Hermite interpolant of (δ, δ̇) between the
//! step's start and the stage ([`Branches::at`]; its error is O(h⁴), where
//! the root of a linear interpolant of δ̇ would leave an error ½ δ̈ Δτ² of
//! the root's O(h²) offset Δτ, measured to cost the ride's z a thousand
//! times its integration error). The first stage past the reversal places
//! it and starts the new branch there; the step's later stages read that
//! branch, and its last stage, at the step's end, places the reversal
//! again from the step's most accurate state. The step commits the branch that last stage reached
//! ([`Branches::commit`]), so the stage the next step starts from
//! (first-same-as-last) and the committed branch agree bit for bit.
//! Observations between stages read the branches and change nothing.
//!
//! States no branch through z = 0 reaches (|z| above a phase's saturation,
//! which the generalised law can enter when ψ jumps at δ = 0) are swept by
//! the adaptive master curves of [`SmoothSweeper`] from the anchor point
//! instead, until the next reversal.
//!
//! References: the rate-independent form and master curves as in
//! [`super::smooth`]; cubic Hermite interpolation, e.g. C. de Boor, *A
//! Practical Guide to Splines*, Springer 1978, ch. IV.

use super::smooth::{pattern, psi_table, Shape, SmoothSweeper};
use super::Sweeper;
use crate::hermite;
use crate::ode::{dp5_new_step, dp5_step};
use std::sync::{Arc, Mutex};

/// log₂ of the cells per octave of σ.
const OCTAVE_BITS: u32 = 7;
/// Cells per octave of σ.
const CELLS_PER_OCTAVE: usize = 1 << OCTAVE_BITS;
/// σ below 2^this: U(σ) = σ (the next term, σ^(1+n)/(1+n), is below 2⁻⁵² for n ≥ 0.3).
const SIGMA_LO_EXP: i32 = -40;
/// Relative tolerance of the node values.
const TABLE_RTOL: f64 = 1e-13;
/// The largest σ an octave can start at (2^this): a table ends here at the latest.
const SIGMA_TOP_EXP: i32 = 24;

/// One universal curve du/dσ = 1 − κ uⁿ, u(0) = 0, tabulated (module docs):
/// κ = +1 saturates (u → 1), κ = −1 hardens (u grows without bound; the
/// table ends at the cap it is built for).
#[derive(Debug, Clone)]
pub struct MasterTable {
    kappa: f64,
    /// (biased exponent of σ_lo) << OCTAVE_BITS: a cell's index is
    /// (σ's bits >> (52 − OCTAVE_BITS)) − base.
    base: u64,
    sigma_lo: f64,
    sigma_hi: f64,
    u_hi: f64,
    /// Per cell, the cubic's coefficients in θ = (σ − σ₀)/width, the
    /// position in the cell: u = a₀ + θ (a₁ + θ (a₂ + θ a₃)). A cell's
    /// start σ₀ and width are those of its index ([`cell_of`]).
    cells: Vec<[f64; 4]>,
    /// Per cell, the inverse's first guess: 1/(u₁ − u₀) and the cubic
    /// Hermite of θ in v = (u − u₀)/(u₁ − u₀) with the inverse slopes at
    /// the ends, θ ≈ v (b₁ + v (b₂ + v b₃)).
    inv: Vec<[f64; 4]>,
    /// The inverse's index: for u in [k, k + 1) / `bucket_scale`, the
    /// cell holding u is between `buckets[k]` and `buckets[k + 1]`.
    buckets: Vec<u32>,
    bucket_scale: f64,
    /// The inverse's first guess σ ≈ W(u), W = U⁻¹, as cubic Hermite cells
    /// with the exact slopes W′ = 1/(1 − κ uⁿ) at their ends,
    /// [`GUESS_CELLS_PER_OCTAVE`] per octave of u from 2^[`SIGMA_LO_EXP`]
    /// (up to ½ on a saturating curve, to its end otherwise), found from
    /// the bits of u as a cell of U is from those of σ ([`cell_of`]).
    /// A cell past the table's end holds NaN.
    guess_u: Vec<[f64; 4]>,
    /// A saturating curve's guesses for u ≥ ½, as cells in w = 1 − u from
    /// 2^[`GUESS_W_LO_EXP`] up (W ~ −ln(w)/n is smooth on cells of constant
    /// relative width in w, where it is not in u); empty otherwise.
    guess_w: Vec<[f64; 4]>,
}

/// log₂ of the inverse's guess cells per octave of u (or of 1 − u).
const GUESS_BITS: u32 = 5;
/// The inverse's guess cells per octave.
const GUESS_CELLS_PER_OCTAVE: usize = 1 << GUESS_BITS;
/// The smallest 1 − u a saturating curve's guesses cover (2^this; the
/// table ends where 1 − u < 4 ε = 2⁻⁵⁰).
const GUESS_W_LO_EXP: i32 = -52;

/// Buckets of the inverse's index, uniform in u.
const BUCKETS: usize = 16384;

impl MasterTable {
    /// The table of du/dσ = 1 − κ uⁿ (κ = ±1); a hardening table (κ = −1)
    /// ends where u passes `u_cap`, a saturating one where 1 − u < 4 ε.
    pub fn new(n: f64, kappa: f64, u_cap: f64) -> Self {
        let rate = |u: f64| 1.0 - kappa * u.abs().powf(n);
        let mut f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = rate(y[0]);
        let sigma_lo = 2f64.powi(SIGMA_LO_EXP);
        let base = (sigma_lo.to_bits() >> 52) << OCTAVE_BITS;
        let mut cells = Vec::new();
        let (mut s0, mut u0) = (sigma_lo, sigma_lo - kappa * sigma_lo.powf(1.0 + n) / (1.0 + n));
        let mut h = sigma_lo / CELLS_PER_OCTAVE as f64 / 4.0;
        // du/dσ at s0: the curve is autonomous, so a step's last stage, at
        // its end point, is the next step's first, and the cell's end slope
        let mut rate0 = rate(u0);
        'octaves: for e in SIGMA_LO_EXP..SIGMA_TOP_EXP {
            let width = 2f64.powi(e) / CELLS_PER_OCTAVE as f64;
            for k in 0..CELLS_PER_OCTAVE {
                let s1 = 2f64.powi(e) + (k + 1) as f64 * width;
                // adaptive steps from s0 to s1
                let (mut s, mut y) = (s0, [u0]);
                let mut k1 = [rate0];
                while s < s1 {
                    let hh = h.min(s1 - s);
                    let st = dp5_step(&mut f, s, &y, &k1, hh, TABLE_RTOL, &[TABLE_RTOL * 1e-3]);
                    if !(st.err <= 1.0) {
                        h = dp5_new_step(hh, if st.err.is_finite() { st.err } else { 1e10 });
                        if h < 1e-18 * s1 {
                            // a hardening curve blowing up short of its cap
                            break 'octaves;
                        }
                        continue;
                    }
                    h = dp5_new_step(hh, st.err);
                    s = if hh >= s1 - s { s1 } else { s + hh };
                    y = st.y;
                    k1 = st.k[6];
                }
                let u1 = y[0];
                let (d0, d1) = (rate0 * width, k1[0] * width);
                rate0 = k1[0];
                cells.push(hermite::cell(u0, u1, d0, d1));
                s0 = s1;
                u0 = u1;
                let done = if kappa > 0.0 { 1.0 - u1 < 4.0 * f64::EPSILON } else { u1 > u_cap };
                if done {
                    break 'octaves;
                }
            }
        }
        let bucket_scale = BUCKETS as f64 / u0;
        let buckets = (0..=BUCKETS)
            .map(|k| {
                let u = k as f64 / bucket_scale;
                cells.partition_point(|c| c[0] <= u).saturating_sub(1) as u32
            })
            .collect();
        let inv = cells
            .iter()
            .map(|&[_, a1, a2, a3]| {
                let du = a1 + a2 + a3;
                let (m0, m1) = (du / a1, du / (a1 + 2.0 * a2 + 3.0 * a3));
                [1.0 / du, m0, 3.0 - 2.0 * m0 - m1, m0 + m1 - 2.0]
            })
            .collect();
        let mut table = MasterTable { kappa, base, sigma_lo, sigma_hi: s0, u_hi: u0, cells, inv, buckets, bucket_scale, guess_u: Vec::new(), guess_w: Vec::new() };
        table.build_guesses(n);
        table
    }

    /// The inverse's guess cells ([`MasterTable::guess`]): node values
    /// from the searched inverse, exact slopes 1/(1 − κ uⁿ) (in w = 1 − u,
    /// −1/(1 − (1 − w)ⁿ), formed without cancellation as −expm1(n ln(1 − w))).
    fn build_guesses(&mut self, n: f64) {
        let node = |x: f64, in_w: bool| -> Option<(f64, f64)> {
            let u = if in_w { 1.0 - x } else { x };
            if !(u < self.u_hi) {
                return None;
            }
            let sigma = self.inverse_searched(u)?;
            let slope = if in_w { 1.0 / (n * (-x).ln_1p()).exp_m1() } else { 1.0 / (1.0 - self.kappa * u.powf(n)) };
            Some((sigma, slope))
        };
        let cells = |lo_exp: i32, hi_exp: i32, in_w: bool| -> Vec<[f64; 4]> {
            let mut out = Vec::new();
            for e in lo_exp..hi_exp {
                let width = 2f64.powi(e) / GUESS_CELLS_PER_OCTAVE as f64;
                for k in 0..GUESS_CELLS_PER_OCTAVE {
                    let x0 = 2f64.powi(e) + k as f64 * width;
                    out.push(match (node(x0, in_w), node(x0 + width, in_w)) {
                        (Some((s0, m0)), Some((s1, m1))) => hermite::cell(s0, s1, m0 * width, m1 * width),
                        _ => [f64::NAN; 4],
                    });
                }
            }
            out
        };
        let (guess_u, guess_w) = if self.kappa > 0.0 {
            // u below ½ (octaves up to [¼, ½)); w = 1 − u up to ½ (its octave [½, 1) holds w = ½)
            (cells(SIGMA_LO_EXP, -1, false), cells(GUESS_W_LO_EXP, 0, true))
        } else {
            let top = self.u_hi.log2().floor() as i32 + 1;
            (cells(SIGMA_LO_EXP, top.max(SIGMA_LO_EXP + 1), false), Vec::new())
        };
        self.guess_u = guess_u;
        self.guess_w = guess_w;
    }

    /// The inverse's first guess σ ≈ U⁻¹(u) for u in [2^[`SIGMA_LO_EXP`],
    /// u_max): one cell of [`MasterTable::guess_u`] or `guess_w`, within
    /// 1e-8 of σ (the unit test's bound; cubic Hermite cells of relative width 1/32: their error
    /// is ~ (ln 2/32)⁴/384 of the scale of W's fourth derivative); NaN
    /// where no cell holds u.
    #[inline(always)]
    fn guess(&self, u: f64) -> f64 {
        let (x, cells, lo) = if self.kappa > 0.0 && u >= 0.5 { (1.0 - u, &self.guess_w, pow2(GUESS_W_LO_EXP)) } else { (u, &self.guess_u, pow2(SIGMA_LO_EXP)) };
        // x below the first cell (or NaN) gives an index past the cells
        let (i, th, _) = cell_of::<GUESS_BITS>(x, (lo.to_bits() >> 52) << GUESS_BITS);
        cells.get(i).map_or(f64::NAN, |c| hermite::value(c, th))
    }


    /// The largest u the table holds.
    pub fn u_max(&self) -> f64 {
        self.u_hi
    }

    /// (U(σ), dU/dσ) for σ ≥ 0; past the table's end, its last value and
    /// slope 0 (a saturated curve; a hardening curve is never read there,
    /// see [`Branches`]).
    ///
    /// The cell index from σ's bits is the only test on the way: σ below
    /// the first cell (0 included) or past the last one (∞, NaN) gives an
    /// index past the cells (`cell_of` wraps), and those cases are
    /// decided off the common path (`eval_outside`).
    #[inline(always)]
    pub fn eval(&self, sigma: f64) -> (f64, f64) {
        let (i, th, inv_w) = cell_of::<OCTAVE_BITS>(sigma, self.base);
        match self.cells.get(i) {
            Some(c) => {
                let (u, du) = hermite::value_slope(c, th);
                (u, du * inv_w)
            }
            None => self.eval_outside(sigma),
        }
    }

    /// [`MasterTable::eval`] for σ outside the cells: U(σ) = σ below them,
    /// the last value and slope 0 past them, NaN for NaN.
    #[cold]
    #[inline(never)]
    fn eval_outside(&self, sigma: f64) -> (f64, f64) {
        if sigma < self.sigma_lo {
            (sigma, 1.0)
        } else if sigma.is_nan() {
            (sigma, sigma)
        } else {
            (self.u_hi, 0.0)
        }
    }

    /// σ with U(σ) = u, for u ≥ 0; None above the table (u > 1 on a
    /// saturating curve: a state above saturation; or past a hardening
    /// curve's cap).
    ///
    /// One Newton step on the table from the guess cells' σ
    /// (`MasterTable::guess`, within 1e-8 of σ, so the step leaves
    /// ~1e-16); the searched inverse where that does not settle, and for
    /// u outside the cells (`inverse_from` declines those).
    #[inline]
    pub fn inverse(&self, u: f64) -> Option<f64> {
        self.inverse_from(u, self.guess(u)).or_else(|| self.inverse_searched(u))
    }

    /// [`MasterTable::inverse`] by search: the cell holding u from a
    /// bucket index uniform in u and a binary search, a first guess from
    /// the cell's inverse cubic, Newton's method on the cell's cubic.
    #[cold]
    fn inverse_searched(&self, u: f64) -> Option<f64> {
        if u < self.cells[0][0] {
            return Some(u);
        }
        if u >= self.u_hi {
            return (self.kappa > 0.0 && u <= 1.0 + 1e-12).then_some(self.sigma_hi);
        }
        let k = ((u * self.bucket_scale) as usize).min(BUCKETS - 1);
        let (lo, hi) = (self.buckets[k] as usize, self.buckets[k + 1] as usize);
        let i = lo + self.cells[lo..=hi].partition_point(|c| c[0] <= u).saturating_sub(1);
        let [a0, a1, a2, a3] = self.cells[i];
        let [inv_du, b1, b2, b3] = self.inv[i];
        let v = (u - a0) * inv_du;
        let mut th = if v.is_finite() { (v * (b1 + v * (b2 + v * b3))).clamp(0.0, 1.0) } else { 0.0 };
        // Newton on the cell's cubic, which is increasing on [0, 1], from
        // the inverse cubic's guess; it converges quadratically, so a step
        // below 1e-8 leaves an error ~1e-16 and is the last one needed
        for _ in 0..8 {
            let r = a0 + th * (a1 + th * (a2 + th * a3)) - u;
            let d = a1 + th * (2.0 * a2 + 3.0 * th * a3);
            if !(d > 0.0) {
                break;
            }
            let next = (th - r / d).clamp(0.0, 1.0);
            let moved = (next - th).abs();
            th = next;
            if moved <= 1e-8 {
                break;
            }
        }
        // the cell's start and width from its index (see cell_of)
        let start = f64::from_bits(((i as u64) + self.base) << (52 - OCTAVE_BITS));
        let width = f64::from_bits(((start.to_bits() >> 52) - OCTAVE_BITS as u64) << 52);
        Some(start + th * width)
    }

    /// σ with U(σ) = u by Newton's method from `sigma0` (a nearby root:
    /// the inverse's tabulated guess), each
    /// iterate one look-up; None when it does not settle in a few steps
    /// on the table (the caller then uses [`MasterTable::inverse`]). U is
    /// monotone and convex or concave on each side, so the iterates
    /// settle from any start near the root; a step below 1e-8 σ leaves an
    /// error ~1e-16 σ, as the inverse's own.
    #[inline]
    fn inverse_from(&self, u: f64, sigma0: f64) -> Option<f64> {
        if !(sigma0 >= self.sigma_lo && u >= self.cells[0][0] && u < self.u_hi) {
            return None;
        }
        let mut sigma = sigma0;
        for _ in 0..6 {
            let (v, d) = self.eval(sigma);
            if !(d > 0.0) {
                return None;
            }
            let step = (v - u) / d;
            sigma -= step;
            if !(sigma >= self.sigma_lo && sigma < self.sigma_hi) {
                return None;
            }
            if step.abs() <= 1e-8 * sigma {
                return Some(sigma);
            }
        }
        None
    }
}

/// Tables built so far in this process, the most recently used first. A
/// table is a pure function of its key (n, the sign of κ and, for κ ≤ 0,
/// the octave of its cap), so sharing one changes no result: the rides of
/// an ensemble, or of an identification that moves k, α or ψ but not n,
/// tabulate each curve once (a law's tables cost 6–9 ms, as much as a
/// 40 s ride).
static SHARED: Mutex<Vec<(TableKey, Arc<MasterTable>)>> = Mutex::new(Vec::new());

/// Most tables kept in [`SHARED`] (each ~0.4 MB).
const SHARED_MAX: usize = 24;

/// What a shared table is a function of.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TableKey {
    n: u64,
    kappa: i8,
    cap_octave: i32,
}

impl MasterTable {
    /// The table of du/dσ = 1 − κ uⁿ as [`MasterTable::new`] builds it, a
    /// hardening one (κ ≤ 0) for a cap rounded up to the next power of 2,
    /// shared with every other caller in the process that asks for the
    /// same: a table is a pure function of n, the sign of κ and the cap's
    /// octave, so sharing it changes no result. Rounding the cap only
    /// lengthens the table: its cells below the cap, and so every look-up
    /// and inverse there, are the same bits.
    pub fn shared(n: f64, kappa: f64, u_cap: f64) -> Arc<MasterTable> {
        let sign = if kappa > 0.0 {
            1
        } else if kappa < 0.0 {
            -1
        } else {
            0
        };
        let cap_octave = if sign > 0 { 0 } else { u_cap.max(f64::MIN_POSITIVE).log2().ceil().clamp(-1000.0, 1000.0) as i32 };
        let key = TableKey { n: n.to_bits(), kappa: sign, cap_octave };
        let lock = || SHARED.lock().unwrap_or_else(|poisoned| poisoned.into_inner());
        {
            let mut shared = lock();
            if let Some(i) = shared.iter().position(|(k, _)| *k == key) {
                let hit = shared.remove(i);
                let table = hit.1.clone();
                shared.insert(0, hit);
                return table;
            }
        }
        // built outside the lock; a second thread building the same key
        // builds the same table
        let table = Arc::new(MasterTable::new(n, kappa, 2f64.powi(cap_octave)));
        let mut shared = lock();
        if !shared.iter().any(|(k, _)| *k == key) {
            shared.insert(0, (key, table.clone()));
            shared.truncate(SHARED_MAX);
        }
        table
    }
}

/// 2^e for a normal power of two.
const fn pow2(e: i32) -> f64 {
    f64::from_bits(((1023 + e) as u64) << 52)
}

/// The cell of σ (a positive normal number) in a table of 2^`BITS` cells
/// per octave whose first cell's bits start with `base`, the position
/// θ ∈ [0, 1) in it and 1/width: all from σ's bits. σ = 2^e (1 + m/2⁵²)
/// lies in octave e, cell = the top `BITS` bits of m, θ = the rest over
/// their range, width = 2^(e − BITS). A σ below the first cell (0 or
/// subnormal) wraps to an index near 2⁶⁴, and the bits of ∞, NaN or a
/// negative number lie above every octave's: the caller's range check
/// on the index rejects them all.
#[inline(always)]
fn cell_of<const BITS: u32>(sigma: f64, base: u64) -> (usize, f64, f64) {
    let low: u32 = 52 - BITS;
    let bits = sigma.to_bits();
    let i = (bits >> low).wrapping_sub(base) as usize;
    let th = (bits & ((1u64 << low) - 1)) as f64 * f64::from_bits((1023 - low as u64) << 52);
    // 1/width = 2^(BITS − e), with e + 1023 the exponent field
    let inv_w = f64::from_bits((2 * 1023 + BITS as u64 - (bits >> 52)) << 52);
    (i, th, inv_w)
}

/// One side of a branch: z = ±s U(|x| A/s) on the table `table` (for
/// ψ = 0 a table of U(σ) = σ, s = 1 m).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Piece {
    table: usize,
    /// Scale s of z, signed as the side's z (m): z = `sz` U.
    sz: f64,
    /// 1/s (1/m).
    inv_s: f64,
    /// A/s (1/m): σ per metre of x.
    inv_t: f64,
    /// s/A (m): metres of x per unit of σ.
    t: f64,
}

/// Most tables a law has: one per sign of κ and one for κ = 0.
const MAX_TABLES: usize = 3;

/// The branches of one smooth law (module docs): its tables, the two sides
/// of each regime's branch, and the adaptive sweeper for states off them.
#[derive(Debug, Clone)]
pub struct Branches {
    a: f64,
    n: f64,
    /// ψ by (sgn δ, sgn δ̇, sgn z), as [`SmoothSweeper`] indexes it.
    psi: [f64; 8],
    by_delta: bool,
    tables: Vec<Arc<MasterTable>>,
    /// [(δ̇ > 0) · 2 + (δ > 0)][0: z ≥ 0, 1: z < 0].
    pieces: [[Piece; 2]; 4],
    sweeper: SmoothSweeper,
}

/// A branch: z = B(δ − c) in one regime (module docs), or a sweep from an
/// anchor point for a state off the tables. (No `PartialEq`: `cross`
/// may be NaN.)
#[derive(Debug, Clone, Copy, Default)]
struct OnBranch {
    /// sgn δ̇ of the branch (±1).
    dir: f64,
    /// sgn δ of the branch (±1; +1 for a law whose ψ ignores it).
    sd: f64,
    /// The branch's direction where it heads for a regime change at δ = 0
    /// (ψ depends on sgn δ and sgn δ ≠ sgn δ̇), NaN otherwise: δ crosses
    /// into the next regime where δ · `cross` ≥ 0 ([`Branches::crosses`]).
    cross: f64,
    /// Offset c (m): z = B(δ − c).
    c: f64,
    /// The branch's sides (the pieces of its regime): [z ≥ 0, z < 0].
    sides: [Piece; 2],
    /// Off the tables: z is swept from (δ_a, z_a).
    slow: bool,
    d_a: f64,
    z_a: f64,
}

/// Where one element is on its law's branches: the current branch, the
/// start of the integration step, and what the step's stages found off
/// the branch's stretch (module docs).
#[derive(Debug, Clone, Copy, Default)]
pub struct Branch {
    on: OnBranch,
    /// The step's start: t (s), δ (m), δ̇ (m/s).
    t0: f64,
    d0: f64,
    v0: f64,
    /// The step's latest stage off the branch's stretch: the bits of its
    /// (t, δ, δ̇) and the branch it reached, for the step's commit.
    walked: Option<([u64; 3], OnBranch)>,
}

impl Branch {
    /// The step attempt the latest stages were part of was rejected: the
    /// branch they reached is dropped.
    pub fn rejected(&mut self) {
        self.walked = None;
    }
}

/// The bits of a stage's (t, δ, δ̇).
#[inline(always)]
fn key(t: f64, delta: f64, delta_dot: f64) -> [u64; 3] {
    [t.to_bits(), delta.to_bits(), delta_dot.to_bits()]
}

impl Branches {
    /// The branches of law `s`, or None for a law with a loading phase that
    /// does not saturate (ψ ≤ 0 when δ̇ z > 0): its z is unbounded and stays
    /// an integrated state. `scale` (m) is the largest deflection of
    /// interest, for the fallback sweeper's tolerances.
    pub fn new<S: Shape + ?Sized>(s: &S, scale: f64) -> Option<Self> {
        let z_reach = s.saturation();
        if !z_reach.is_finite() {
            return None;
        }
        let (a, n) = (s.a(), s.n());
        let psi = psi_table(s);
        let by_delta = s.depends_on_delta_sign();
        let mut tables = Vec::new();
        let mut table_for = |kappa: f64, u_cap: f64| -> Option<usize> {
            if let Some(i) = tables.iter().position(|t: &Arc<MasterTable>| t.kappa == kappa && (kappa > 0.0 || t.u_hi >= u_cap)) {
                return Some(i);
            }
            let t = MasterTable::shared(n, kappa, u_cap);
            if kappa <= 0.0 && t.u_hi < u_cap {
                return None;
            }
            tables.push(t);
            Some(tables.len() - 1)
        };
        let mut pieces = [[Piece::default(); 2]; 4];
        for (r, side) in pieces.iter_mut().enumerate() {
            let dir = if r & 2 != 0 { 1.0 } else { -1.0 };
            let sd = if r & 1 != 0 { 1.0 } else { -1.0 };
            for (k, sz) in [1.0, -1.0].into_iter().enumerate() {
                let p = psi[pattern(sd, dir, sz)];
                let scale_z = if p == 0.0 { 1.0 } else { (a / p.abs()).powf(1.0 / n) };
                // a hardening (or linear) side holds every |z| the law
                // reaches, twice over
                let table = table_for(p.signum() * (p != 0.0) as u8 as f64, 2.0 * z_reach / scale_z)?;
                side[k] = Piece { table, sz: sz * scale_z, inv_s: 1.0 / scale_z, inv_t: a / scale_z, t: scale_z / a };
            }
        }
        // one table per κ ∈ {+1, −1, 0} at most
        debug_assert!(tables.len() <= MAX_TABLES);
        Some(Branches { a, n, psi, by_delta, tables, pieces, sweeper: SmoothSweeper::new(s, scale) })
    }

    #[inline(always)]
    fn regime(&self, b: &OnBranch) -> usize {
        ((b.dir > 0.0) as usize) << 1 | (b.sd > 0.0) as usize
    }

    /// z and dz/dδ on branch `b` at δ.
    #[inline(always)]
    fn value(&mut self, b: &OnBranch, delta: f64) -> (f64, f64) {
        if b.slow {
            return self.swept(b, delta);
        }
        self.on_tables(b, delta)
    }

    /// [`Branches::value`] of a branch off the tables.
    #[cold]
    #[inline(never)]
    fn swept(&mut self, b: &OnBranch, delta: f64) -> (f64, f64) {
        let z = self.sweeper.sweep(b.d_a, delta, b.z_a).z1;
        let sd = if self.by_delta { b.sd } else { 1.0 };
        let slope = self.a - self.psi[pattern(sd, b.dir, z)] * z.abs().powf(self.n);
        (z, slope)
    }

    /// [`Branches::value`] of a branch on the tables.
    #[inline(always)]
    fn on_tables(&self, b: &OnBranch, delta: f64) -> (f64, f64) {
        let x = delta - b.c;
        // the side by index, not by a branch: its sign is the ride's
        // least predictable choice
        let p = &b.sides[(x < 0.0) as usize];
        let (u, du) = self.tables[p.table].eval(x.abs() * p.inv_t);
        (p.sz * u, self.a * du)
    }

    /// Start `b`'s branch at (δ_a, z_a) in its regime (every change of
    /// the branch's direction or sign of δ is followed by one).
    fn anchor(&mut self, b: &mut OnBranch, d_a: f64, z_a: f64) {
        b.sides = self.pieces[self.regime(b)];
        b.cross = if self.by_delta && b.sd != b.dir { b.dir } else { f64::NAN };
        let (p, sign) = if z_a >= 0.0 { (&b.sides[0], 1.0) } else { (&b.sides[1], -1.0) };
        let table = &self.tables[p.table];
        let u = sign * z_a * p.inv_s;
        match table.inverse(u) {
            Some(sg) => {
                b.c = d_a - sign * sg * p.t;
                b.slow = false;
            }
            None => {
                b.slow = true;
                b.d_a = d_a;
                b.z_a = z_a;
            }
        }
    }

    /// The generalised law's regime changes where δ crosses 0 in the
    /// direction of the branch (between `b`'s regime and δ).
    ///
    /// With s = sgn δ (the branch's direction at δ = 0), that is s = sgn δ̇
    /// ≠ the regime's sgn δ: a branch heading for δ = 0 (sgn δ ≠ sgn δ̇)
    /// that is not short of it (δ sgn δ̇ ≥ 0). The first two conditions
    /// are fixed along the branch, so [`Branches::anchor`] folds them into
    /// `cross` (sgn δ̇, or NaN where the branch cannot cross): one product
    /// and one compare, without branches, as [`Branches::leaves`]: the
    /// ride asks it at every stage of every element, and the outcome
    /// follows the track's unpredictable sign changes of δ.
    #[inline(always)]
    fn crosses(&self, b: &OnBranch, delta: f64) -> bool {
        delta * b.cross >= 0.0
    }

    /// The way from `b`'s step start to (δ, δ̇) leaves `b`'s branch: a
    /// reversal, or a sign change of δ where ψ depends on it.
    #[inline(always)]
    fn leaves(&self, b: &OnBranch, delta: f64, delta_dot: f64) -> bool {
        (delta_dot * b.dir < 0.0) | self.crosses(b, delta)
    }

    /// The generalised law's regime change on the way to `delta`, if any.
    fn cross_zero(&mut self, b: &mut OnBranch, delta: f64) {
        if self.crosses(b, delta) {
            let (z0, _) = self.value(b, 0.0);
            b.sd = b.dir;
            self.anchor(b, 0.0, z0);
        }
    }

    /// `b` walked from its step's start (t₀, δ₀, δ̇₀) to (t, δ, δ̇): a
    /// reversal on the way starts the opposite branch at the turning point
    /// (module docs).
    ///
    /// The turning point is placed from this (δ, δ̇) and the step's start
    /// (who calls it when: [`Branches::at`]).
    fn walk(&mut self, b: &mut OnBranch, (t0, d0, v0): (f64, f64, f64), t: f64, delta: f64, delta_dot: f64) -> (f64, f64) {
        if delta_dot * b.dir < 0.0 {
            let h = t - t0;
            // the turning point: the extreme of the cubic Hermite p(θ) of
            // (δ, δ̇) at both ends, the one root in [0, 1] of p'(θ) = A₀ +
            // A₁ θ + A₂ θ² (δ̇ changes sign there), by the quadratic formula
            // in its stable form; δ there is p(θ)
            let (hv0, hv1, dd) = (h * v0, h * delta_dot, delta - d0);
            let (a0, a1, a2) = (hv0, 6.0 * dd - 4.0 * hv0 - 2.0 * hv1, 3.0 * (hv0 + hv1) - 6.0 * dd);
            let q = -0.5 * (a1 + a1.signum() * (a1 * a1 - 4.0 * a2 * a0).max(0.0).sqrt());
            let linear = || v0 / (v0 - delta_dot);
            let r2 = if q != 0.0 { a0 / q } else { linear() };
            let th = if (0.0..=1.0).contains(&r2) {
                r2
            } else if a2 != 0.0 {
                (q / a2).clamp(0.0, 1.0)
            } else {
                linear()
            };
            let (th2, th3) = (th * th, th * th * th);
            let p = d0 * (2.0 * th3 - 3.0 * th2 + 1.0) + hv0 * (th3 - 2.0 * th2 + th) + delta * (3.0 * th2 - 2.0 * th3) + hv1 * (th3 - th2);
            // the turning point is the extreme of the stretch
            let turn = if b.dir > 0.0 { p.max(d0).max(delta) } else { p.min(d0).min(delta) };
            self.cross_zero(b, turn);
            let (z_turn, _) = self.value(b, turn);
            b.dir = -b.dir;
            self.anchor(b, turn, z_turn);
        }
        self.cross_zero(b, delta);
        self.value(b, delta)
    }

    /// A branch at rest state (t, δ, δ̇, z) that starts a ride or an
    /// identification record.
    pub fn start(&mut self, t: f64, delta: f64, delta_dot: f64, z: f64) -> Branch {
        let dir = if delta_dot < 0.0 { -1.0 } else { 1.0 };
        let sd = if !self.by_delta {
            1.0
        } else if delta != 0.0 {
            delta.signum()
        } else {
            dir
        };
        let mut on = OnBranch { dir, sd, d_a: delta, z_a: z, ..Default::default() };
        self.anchor(&mut on, delta, z);
        Branch { on, t0: t, d0: delta, v0: delta_dot, walked: None }
    }

    /// (z, dz/dδ) of an element on branch `b` at (t, δ, δ̇) within the
    /// step that started at `b`'s start. On the branch's own stretch (no
    /// reversal since the step's start, no sign change of δ where ψ
    /// depends on it) this is one table look-up.
    ///
    /// `stage`: (t, δ, δ̇) is a stage of the integration step. What it
    /// finds off the stretch is kept in `b` for the step's later stages
    /// and its commit (the same branch, bit for bit); an
    /// observation between stages (`false`) leaves `b` as it is, so
    /// observing never changes a ride.
    #[inline(always)]
    pub fn at(&mut self, b: &mut Branch, t: f64, delta: f64, delta_dot: f64, stage: bool) -> (f64, f64) {
        // one branch for both conditions: whether an element left its
        // stretch is the ride's least predictable choice (Branches::crosses)
        if b.on.slow | self.leaves(&b.on, delta, delta_dot) {
            return self.at_off(b, t, delta, delta_dot, stage);
        }
        self.on_tables(&b.on, delta)
    }

    /// [`Branches::at`] off the branch's own stretch.
    ///
    /// The first stage of a step past a reversal (or a sign change of δ)
    /// walks to it from the step's start and keeps the branch it reached;
    /// the step's later stages read that branch, except the last one, at
    /// the step's end (a second stage at the same t as the one before it,
    /// first-same-as-last), which walks again from its own (δ, δ̇): the
    /// branch committed is placed from the step's most accurate state. A
    /// sign change of δ with no reversal is not walked again: its branch
    /// starts at δ = 0 from the step's start branch, the same bits from any
    /// stage past it. A stage earlier than the last one kept belongs to a
    /// new attempt and walks too. Placing the turning point at every stage
    /// instead costs the one-hour bw ride 0.85 s against 0.65 s, for σ errors 1.5 times
    /// smaller (3.6e-5 against 5.6e-5 of an rtol 1e-8 reference;
    /// docs/decisions.md).
    #[cold]
    #[inline(never)]
    fn at_off(&mut self, b: &mut Branch, t: f64, delta: f64, delta_dot: f64, stage: bool) -> (f64, f64) {
        if let Some((k, w)) = &mut b.walked {
            // a sign change of δ with no reversal starts its branch at
            // δ = 0 from the step's start branch, whatever the stage: every
            // stage past it, the last one too, walks to the same bits
            let crossed_only = w.dir == b.on.dir && delta * w.dir >= 0.0;
            let later = !stage || t > f64::from_bits(k[0]) || crossed_only;
            let moved = w.dir != b.on.dir || w.sd != b.on.sd;
            if later && moved && !w.slow && !self.leaves(w, delta, delta_dot) {
                if stage {
                    *k = key(t, delta, delta_dot);
                }
                return self.on_tables(w, delta);
            }
        }
        let mut on = b.on;
        let out = self.walk(&mut on, (b.t0, b.d0, b.v0), t, delta, delta_dot);
        if stage {
            b.walked = Some((key(t, delta, delta_dot), on));
        }
        out
    }

    /// The step ends at (t, δ, δ̇): `b` takes the branch it reached there
    /// (the one its last stage there found, so that this stage and the
    /// next step's start, first-same-as-last, agree bit for bit) and
    /// starts the next step there.
    pub fn commit(&mut self, b: &mut Branch, t: f64, delta: f64, delta_dot: f64) {
        if self.leaves(&b.on, delta, delta_dot) {
            match b.walked {
                Some((k, on)) if k == key(t, delta, delta_dot) => b.on = on,
                _ => {
                    self.walk(&mut b.on, (b.t0, b.d0, b.v0), t, delta, delta_dot);
                }
            }
        }
        b.t0 = t;
        b.d0 = delta;
        b.v0 = delta_dot;
        b.walked = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::{BoucWen, GeneralizedBoucWen, WangWen};

    /// The table against direct integration of du/dσ = 1 − κ uⁿ in fixed
    /// steps of 2e-4 σ, over σ from 1e-9 to past saturation.
    #[test]
    fn tables_match_direct_integration() {
        for &n in &[0.3, 0.5, 1.0, 1.5] {
            for &kappa in &[1.0, -1.0] {
                let t = MasterTable::new(n, kappa, 10.0);
                let mut f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = 1.0 - kappa * y[0].abs().powf(n);
                // reference: fine fixed DP5 steps from a series start
                let s_lo: f64 = 1e-12;
                let (mut s, mut y) = (s_lo, [s_lo - kappa * s_lo.powf(1.0 + n) / (1.0 + n)]);
                let mut worst: f64 = 0.0;
                let mut next = 1e-9;
                // a hardening curve is read up to twice the largest saturation over
                // its own scale, a few units (Branches::new)
                while s < 60.0 && y[0] < 5.0 {
                    let hh = (s * 2e-4).min(next - s).max(1e-300);
                    let mut k1 = [0.0];
                    f(s, &y, &mut k1);
                    y = dp5_step(&mut f, s, &y, &k1, hh, 1e-14, &[1e-18]).y;
                    s += hh;
                    if (s - next).abs() <= 1e-12 * next {
                        s = next;
                        let (u, du) = t.eval(s);
                        worst = worst.max((u - y[0]).abs() / y[0].max(1e-3));
                        assert!((du - (1.0 - kappa * u.powf(n))).abs() < 1e-6 * (1.0 + u.powf(n)), "n {n} κ {kappa} σ {s}: slope {du} vs {}", 1.0 - kappa * u.powf(n));
                        next *= 1.07;
                    }
                }
                // 1e-8: a thousandth of the ride's relative tolerance (1e-5); the
                // cubic cells reach 1e-11 on the saturating curves, ~1e-9 where
                // a hardening curve steepens
                assert!(worst < 1e-8, "n {n} κ {kappa}: worst relative error {worst:e}");
            }
        }
    }

    #[test]
    fn inverse_undoes_eval() {
        for &n in &[0.3, 1.0, 1.5] {
            for &kappa in &[1.0, -1.0] {
                let t = MasterTable::new(n, kappa, 10.0);
                let mut sigma = 1e-12;
                while sigma < 30.0 {
                    let (u, du) = t.eval(sigma);
                    if kappa < 0.0 && u > 9.0 {
                        break;
                    }
                    if du > 1e-6 {
                        // the guess cells alone: 1e-8 σ makes the one Newton step leave ~1e-16 σ
                        if u >= 2f64.powi(SIGMA_LO_EXP) {
                            let g = t.guess(u);
                            assert!((g - sigma).abs() <= 1e-8 * sigma.max(1e-300), "n {n} κ {kappa} σ {sigma}: guess {g}");
                        }
                        let back = t.inverse(u).unwrap();
                        let searched = t.inverse_searched(u).unwrap();
                        // σ is determined to the rounding of u over the slope
                        let tol = 1e-13 * sigma.max(1.0) / du.min(1.0);
                        assert!((back - sigma).abs() <= tol, "n {n} κ {kappa} σ {sigma}: {back}");
                        assert!((searched - sigma).abs() <= tol, "n {n} κ {kappa} σ {sigma}: searched {searched}");
                        // Newton from a start 1 % off, as a later stage of a step starts
                        if let Some(warm) = t.inverse_from(u, 1.01 * sigma) {
                            assert!((warm - sigma).abs() <= tol, "n {n} κ {kappa} σ {sigma}: from 1.01 σ {warm}");
                        } else {
                            assert!(sigma < 2e-12 || 1.01 * sigma >= t.sigma_hi, "n {n} κ {kappa} σ {sigma}: Newton did not settle");
                        }
                    }
                    sigma *= 1.3;
                }
                if kappa > 0.0 {
                    // near saturation, where the cells are in w = 1 − u
                    for k in 1..=50 {
                        let u = 1.0 - 2f64.powi(-k);
                        if u >= t.u_max() {
                            break;
                        }
                        let (g, searched) = (t.guess(u), t.inverse_searched(u).unwrap());
                        assert!((g - searched).abs() <= 1e-8 * searched, "n {n}: 1 − u = 2^-{k}: guess {g}, searched {searched}");
                        assert_eq!(t.inverse(u).map(|x| (x - searched).abs() <= 1e-12 * searched), Some(true), "n {n}: 1 − u = 2^-{k}");
                    }
                    assert!(t.inverse(1.01).is_none(), "above saturation has no σ");
                } else {
                    assert!(t.inverse(t.u_max() * 2.0).is_none());
                }
            }
        }
    }

    /// z along a path of half-cosine stretches between the extremes
    /// `amp × EXTREMES` (δ̇ = 0 exactly at each extreme, where a sample
    /// falls), read off the branches, against an independent integration
    /// of dz/dδ = A − ψ|z|ⁿ by classic RK4 in δ, 1000 steps between
    /// samples (refined where z changes sign, at the cusp of |z|ⁿ), split
    /// where δ crosses 0 (ψ jumps there); its error is ~1e-11 of z_sat.
    /// The bound, 1e-10 of the saturation value, is the tables' own
    /// accuracy (module docs), 1e-5 of the ride's relative tolerance.
    fn check_path<S: Shape + crate::hysteresis::Hysteresis>(law: &S, amp: f64) {
        const EXTREMES: [f64; 12] = [-0.1, 0.3, -0.5, 0.9, 0.2, 0.6, -1.0, -0.4, 1.0, -0.05, 0.1, -0.8];
        let mut br = Branches::new(law, amp).unwrap();
        let m = 200;
        let mut b = br.start(0.0, amp * EXTREMES[0], 0.0, 0.0);
        let (mut z_ref, mut worst) = (0.0, 0.0f64);
        let mut t = 0.0;
        // one RK4 run in δ from d_from to d_to, in direction dir, with
        // the regime of the side of 0 it is on
        let rk4 = |d_from: f64, d_to: f64, z0: f64, dir: f64, steps: usize| {
            let h = (d_to - d_from) / steps as f64;
            let sd = if d_from + 0.5 * h >= 0.0 { 1.0 } else { -1.0 };
            let g = |z: f64| law.a() - law.psi(sd, dir, if z > 0.0 { 1.0 } else { -1.0 }) * z.abs().powf(law.n());
            let mut z = z0;
            for _ in 0..steps {
                let k1 = g(z);
                let k2 = g(z + 0.5 * h * k1);
                let k3 = g(z + 0.5 * h * k2);
                let k4 = g(z + h * k3);
                z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            }
            z
        };
        // where z changes sign the cusp of |z|ⁿ costs RK4 its order:
        // quadruple the steps until two runs agree to 1e-11 of z_sat
        let zsat = law.saturation();
        let refined = |d_from: f64, d_to: f64, z0: f64, dir: f64| {
            let mut steps = 1000;
            let mut z = rk4(d_from, d_to, z0, dir, steps);
            while z * z0 < 0.0 && steps < 1_024_000 {
                steps *= 4;
                let finer = rk4(d_from, d_to, z0, dir, steps);
                let moved = (finer - z).abs();
                z = finer;
                if moved < 1e-11 * zsat {
                    break;
                }
            }
            z
        };
        for w in EXTREMES.windows(2) {
            let (e0, e1) = (amp * w[0], amp * w[1]);
            let dir = (e1 - e0).signum();
            let mut d_prev = e0;
            for j in 1..=m {
                let tau = j as f64 / m as f64;
                let d = e0 + (e1 - e0) * 0.5 * (1.0 - (std::f64::consts::PI * tau).cos());
                let v = if j == m { 0.0 } else { (e1 - e0) * 0.5 * std::f64::consts::PI * (std::f64::consts::PI * tau).sin() };
                t += 1.0 / m as f64;
                br.commit(&mut b, t, d, v);
                let (z, slope) = br.at(&mut b, t, d, v, true);
                z_ref = if law.depends_on_delta_sign() && d_prev * d < 0.0 {
                    let z0 = refined(d_prev, 0.0, z_ref, dir);
                    refined(0.0, d, z0, dir)
                } else {
                    refined(d_prev, d, z_ref, dir)
                };
                d_prev = d;
                worst = worst.max((z - z_ref).abs());
                if v != 0.0 {
                    // the slope is the law's dz/dδ at the point reached, to
                    // the accuracy of the cubic's derivative (~1e-8)
                    let sd = if d != 0.0 { d.signum() } else { dir };
                    let g = law.a() - law.psi(sd, dir, crate::hysteresis::sgn(z)) * z.abs().powf(law.n());
                    assert!((slope - g).abs() <= 1e-7 * law.a(), "t {t}: slope {slope} vs {g}");
                }
            }
        }
        assert!(worst <= 1e-10 * zsat, "worst |z − z_ref| = {worst:e} (z_sat {zsat})");
    }

    #[test]
    fn branches_follow_the_sweeps_of_every_smooth_law() {
        let bw = BoucWen { n: 0.3, beta: 3.58, gamma: 0.1, ..Default::default() };
        check_path(&bw, 0.01);
        let bw1 = BoucWen { n: 1.0, beta: 300.0, gamma: 200.0, ..Default::default() };
        check_path(&bw1, 0.01);
        let ww = WangWen { n: 0.3, beta: 8.48, gamma: 0.1, phi: 3.63, ..Default::default() };
        check_path(&ww, 0.01);
        let gbw = GeneralizedBoucWen { n: 0.3, c: 8.63, ..Default::default() };
        check_path(&gbw, 0.012);
        let gbw15 = GeneralizedBoucWen { n: 1.5, c: 3000.0, ..Default::default() };
        check_path(&gbw15, 0.012);
    }

    #[test]
    fn a_law_that_does_not_saturate_has_no_branches() {
        let hard = BoucWen { beta: 1.0, gamma: -2.0, ..Default::default() };
        assert!(Branches::new(&hard, 0.01).is_none());
    }

    /// δ(t) (m) with two fast wiggles on a slow swing: reversals every
    /// few milliseconds, at no particular step.
    fn wiggle(t: f64) -> f64 {
        -8e-4 + 3e-4 * (3.0 * t).sin() + 2e-5 * (97.0 * t).sin() + 1e-5 * (181.0 * t + 0.3).sin()
    }

    /// dδ/dt of [`wiggle`] (m/s).
    fn wiggle_rate(t: f64) -> f64 {
        9e-4 * (3.0 * t).cos() + 2e-5 * 97.0 * (97.0 * t).cos() + 1e-5 * 181.0 * (181.0 * t + 0.3).cos()
    }

    /// z of `law` along [`wiggle`] from (t, z) to t1, by classic RK4 in
    /// time on dz/dt = (A − ψ|z|ⁿ) δ̇ in `n` steps: the reference of the
    /// tests of turning points inside steps.
    fn wiggle_z(law: &BoucWen, mut z: f64, mut t: f64, t1: f64, n: usize) -> f64 {
        let g = |z: f64, v: f64| (law.a - law.psi(1.0, v.signum(), z.signum()) * z.abs().powf(law.n)) * v;
        let h = (t1 - t) / n as f64;
        for _ in 0..n {
            let k1 = g(z, wiggle_rate(t));
            let k2 = g(z + 0.5 * h * k1, wiggle_rate(t + 0.5 * h));
            let k3 = g(z + 0.5 * h * k2, wiggle_rate(t + 0.5 * h));
            let k4 = g(z + h * k3, wiggle_rate(t + h));
            z += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
            t += h;
        }
        z
    }

    /// Steps that end between turning points: δ(t) with two fast wiggles
    /// on a slow swing (reversals every few steps, none at a commit),
    /// committed every dt with the exact (δ, δ̇), against dz/dt = g(z) δ̇
    /// integrated in time by RK4 at dt/200. The turning point is the
    /// extreme of the cubic Hermite of each step, error O(dt⁴): measured
    /// 2.1e-10, 9.1e-12 and 1.3e-12 m at dt = 1, 0.3 and 0.1 ms (the last
    /// the reference's own floor), on z ~ 1e-4 m.
    #[test]
    fn turning_points_inside_steps_converge() {
        let law = BoucWen { n: 0.3, beta: 3.58, gamma: 0.1, ..Default::default() };
        let mut br = Branches::new(&law, 0.05).unwrap();
        let mut worst = Vec::new();
        for &dt in &[1e-3, 1e-4] {
            let mut b = br.start(0.0, wiggle(0.0), wiggle_rate(0.0), 0.0);
            let (mut zr, mut w) = (0.0, 0.0f64);
            for k in 0..(2.0 / dt) as usize {
                let t = (k + 1) as f64 * dt;
                zr = wiggle_z(&law, zr, k as f64 * dt, t, 200);
                br.commit(&mut b, t, wiggle(t), wiggle_rate(t));
                let (z, _) = br.at(&mut b, t, wiggle(t), wiggle_rate(t), true);
                w = w.max((z - zr).abs());
            }
            worst.push(w);
        }
        assert!(worst[0] < 2e-9, "dt = 1 ms: worst |z − z_ref| = {:e}", worst[0]);
        assert!(worst[1] < worst[0] / 20.0 || worst[1] < 1e-11, "dt = 0.1 ms: {:e} (1 ms: {:e})", worst[1], worst[0]);
    }

    /// Steps evaluated as Dormand–Prince does (stages at c = 1/5, 3/10,
    /// 4/5, 8/9, 1 and 1 again), with reversals inside them, on the exact
    /// path [`wiggle`]:
    /// - the step's last stage and the branch committed agree bit for bit
    ///   (first-same-as-last);
    /// - observations between the stages change no bit of any stage;
    /// - every stage's z, read off the branch the first stage past a
    ///   reversal placed, is within 2e-9 m of RK4 in time (the bound of
    ///   the committed test at 1 ms; measured 2.1e-10 m on z ~ 1e-4 m);
    /// - a rejected attempt leaves nothing behind.
    #[test]
    fn stages_of_a_step_share_its_branch_and_commit_its_last() {
        let law = BoucWen { n: 0.3, beta: 3.58, gamma: 0.1, ..Default::default() };
        let (path, vel) = (wiggle, wiggle_rate);
        let rk4 = |z: f64, t: f64, t1: f64| wiggle_z(&law, z, t, t1, 200);
        const C: [f64; 6] = [0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
        let dt = 1e-3;
        // one run: every stage's z, with or without observations between stages
        let run = |observe: bool| {
            let mut br = Branches::new(&law, 0.05).unwrap();
            let mut b = br.start(0.0, path(0.0), vel(0.0), 0.0);
            let (mut zr, mut worst, mut zs, mut reversals) = (0.0, 0.0f64, Vec::new(), 0);
            for k in 0..2000 {
                let t0 = k as f64 * dt;
                if k % 7 == 3 {
                    // an attempt twice as long, rejected
                    for c in C {
                        let t = t0 + 2.0 * c * dt;
                        br.at(&mut b, t, path(t), vel(t), true);
                    }
                    b.rejected();
                }
                let mut last = 0.0;
                for c in C {
                    let t = t0 + c * dt;
                    let (z, _) = br.at(&mut b, t, path(t), vel(t), true);
                    worst = worst.max((z - rk4(zr, t0, t)).abs());
                    zs.push(z);
                    last = z;
                    if observe {
                        br.at(&mut b, t - 0.1 * dt, path(t - 0.1 * dt), vel(t - 0.1 * dt), false);
                    }
                }
                let t = t0 + dt;
                reversals += (vel(t) * vel(t0) < 0.0) as usize;
                br.commit(&mut b, t, path(t), vel(t));
                let (z, _) = br.at(&mut b, t, path(t), vel(t), true);
                assert_eq!(z.to_bits(), last.to_bits(), "t {t}: committed z {z} vs last stage {last}");
                zr = rk4(zr, t0, t);
            }
            (worst, zs, reversals)
        };
        let (worst, zs, reversals) = run(false);
        let (_, zs_observed, _) = run(true);
        assert!(reversals > 20, "{reversals} reversals");
        assert!(zs.iter().zip(&zs_observed).all(|(a, b)| a.to_bits() == b.to_bits()), "observing changed a stage");
        assert!(worst < 2e-9, "worst |z − z_ref| at the stages = {worst:e}");
    }

    /// A shared table is the table: the same cells, bit for bit, as one
    /// built for the cap rounded up, and every look-up and inverse below
    /// the cap asked for the same bits as a table built for that cap
    /// exactly; asking again gives the same table, not a copy.
    #[test]
    fn shared_tables_are_the_tables_built_for_the_cap() {
        for &(n, kappa, cap) in &[(0.3, -1.0, 5.0), (0.7, -1.0, 0.3), (0.3, 1.0, 2.0), (1.5, 0.0, 3.0)] {
            let shared = MasterTable::shared(n, kappa, cap);
            let exact = MasterTable::new(n, kappa, cap);
            let rounded = MasterTable::new(n, kappa, if kappa > 0.0 { cap } else { 2f64.powi(cap.log2().ceil() as i32) });
            assert!(shared.cells.len() == rounded.cells.len() && shared.cells.iter().zip(&rounded.cells).all(|(a, b)| a.map(f64::to_bits) == b.map(f64::to_bits)));
            assert!(Arc::ptr_eq(&shared, &MasterTable::shared(n, kappa, cap)), "asked again: the same table");
            assert!(shared.u_max() >= exact.u_max());
            let mut sigma = 1e-13;
            while sigma < exact.sigma_hi {
                let (u, du) = exact.eval(sigma);
                assert_eq!(shared.eval(sigma), (u, du), "n {n} κ {kappa}: eval at σ {sigma}");
                assert_eq!(shared.inverse(u).map(f64::to_bits), exact.inverse(u).map(f64::to_bits), "n {n} κ {kappa}: inverse at u {u}");
                sigma *= 1.01;
            }
        }
    }
}
