//! How each law's parameters are searched and reported in identification.
//!
//! The force of every law is linear in (α k, (1 − α) k, b) for a fixed
//! *shape*, so only the shape is searched ([`ShapeSpace`]); the linear part is
//! the constrained least squares of [`crate::fit::linear_ls`]. The shape is
//! searched in coordinates that keep every candidate admissible and make the
//! box independent of the record's scale (X = largest |δ| of the record):
//!
//! | law | searched | maps to |
//! |---|---|---|
//! | bilinear | x_y ∈ [10⁻³ X, X] | x_y |
//! | bw | n, q, r | ψ_load = L(q), ψ_unload = U(ψ_load, r); β = (ψ_load − ψ_unload)/2, γ = (ψ_load + ψ_unload)/2 |
//! | ww | n, q₁, q₃, r | ψ₁ = L(q₁), ψ₃ = L(q₃), ψ₂ = U(min(ψ₁, ψ₃), r) |
//! | gbw | n, q₁, q₃, q₄, q₆, r₂, r₅ | ψᵢ = L(qᵢ), ψ₂ = U(min(ψ₁, ψ₆), r₂) ≥ −ψ₄ − ψ₆ − min(ψ₃, ψ₄), ψ₅ = U(min(ψ₃, ψ₄), r₅) ≥ −ψ₁ − ψ₃ − min(ψ₁, ψ₆) |
//!
//! A loading coordinate q ∈ [−1, 1] covers softening and hardening loops
//! alike. In the dimensionless ψ̃ = ψ Xⁿ:
//!
//! ```text
//! q ≥ 0:  ψ̃ = w⁻ⁿ − 20⁻ⁿ,  w = 20 (10⁻³/20)^q     (saturating; z_u ≈ w X)
//! q < 0:  ψ̃ = 2 q                                   (hardening, ψ ≤ 0)
//! ```
//!
//! so q = 1 saturates at z_u = 10⁻³ X, q → 0 is the linear limit, and q = −1
//! a hardening loop whose z grows by e² ≈ 7.4 over X when n = 1. The map is
//! continuous and monotone. Saturation is a rule of the paper's calibration
//! only (docs/model.md §1): identification accepts any shape whose z stays finite
//! over the record. An unloading coordinate r ∈ [0, 1] lowers the unloading
//! ψ below the loading one (the admissibility rule, unloading ψ ≤ loading ψ):
//!
//! ```text
//! ψ̃_unload = ψ̃_load − r (5 |ψ̃_load| + 2),
//! ```
//!
//! which for a saturating loop spans the ratio ψ_unload/ψ_load ∈ [−4, 1] of
//! the earlier search, and for a hardening one a drop of up to 5|ψ̃| + 2.
//! The generalised law's unloading ψ₂ and ψ₅ also have floors, from the two
//! sign states outside the six phases (see `gbw_unload_floors`); the range
//! is cut there, so every point of the box is admissible unless its loading
//! values leave no room (deep hardening, which the six-phase law cannot
//! carry: z runs away once δ crosses zero before z does).
//! n ∈ [0.1, 10] (log). A = 1 throughout (docs/model.md §1).
//! Wang–Wen: β = ((ψ₁ + ψ₃)/2 − ψ₂)/2, γ = ((ψ₁ + ψ₃)/2 + ψ₂)/2,
//! φ = (ψ₁ − ψ₃)/4. The generalised law is reported by its six phase values
//! ψ₁…ψ₆ (c = 1, β⃗ = M⁻¹ ψ), since c and β⃗ are not separately identifiable.
//!
//! The reported ("natural") parameters are those of the element files:
//! k, α, the shape (x_y; n, β, γ; φ; ψ₁…ψ₆) and b when the record has time.

use crate::calibrate::SearchBound;
use crate::hysteresis::Param;
use crate::error::Result;
use crate::hysteresis::{
    Bilinear, BoucWen, BoucWenBaberNoori, Element, GeneralizedBoucWen, Hysteresis, Linear, ModelKind, WangWen,
};

/// Whether `p` is one of bwbn's own (degradation or pinching) parameters.
fn bwbn_only(p: Param) -> bool {
    ModelKind::Bwbn.has(p) && !ModelKind::Bw.has(p)
}

/// Narrowest pinch searched, ψ_p / X (–), and smallest λ searched: the
/// pinch is then at least ψ_p λ = 0.01 X wide, one step of the path's RK4.
pub const PINCH_WIDTH_MIN: f64 = 0.1;
/// Smallest λ searched (–); see [`PINCH_WIDTH_MIN`].
pub const LAMBDA_MIN: f64 = 0.1;

/// Largest ν or η growth searched over a record (bwbn): δ~ = δ (1 − α) k S.
const DEGRADATION_MAX: f64 = 20.0;

/// Largest and smallest saturation value on the softening branch of a
/// loading coordinate, in units of the record's largest |δ|.
const W_MAX: f64 = 20.0;
const W_MIN: f64 = 1e-3;
/// ψ̃ at q = −1 (the deepest hardening searched).
const HARDENING: f64 = 2.0;

/// Loading ψ (m⁻ⁿ) at coordinate q for exponent n and record scale x (m).
fn load_psi(q: f64, n: f64, x: f64) -> f64 {
    let t = if q >= 0.0 { (W_MAX * (W_MIN / W_MAX).powf(q)).powf(-n) - W_MAX.powf(-n) } else { HARDENING * q };
    t / x.powf(n)
}

/// The loading coordinate of a loading ψ (inverse of [`load_psi`]).
fn q_of(psi: f64, n: f64, x: f64) -> f64 {
    let t = psi * x.powf(n);
    if t >= 0.0 {
        let w = (t + W_MAX.powf(-n)).powf(-1.0 / n);
        (w / W_MAX).ln() / (W_MIN / W_MAX).ln()
    } else {
        t / HARDENING
    }
}

/// Unloading ψ from the loading ψ it may not exceed, a floor it may not go
/// below (−∞ for none) and coordinate r.
fn unload_psi(load: f64, floor: f64, r: f64, n: f64, x: f64) -> f64 {
    let xn = x.powf(n);
    let t = load * xn;
    (t - r * unload_span(t, floor * xn)) / xn
}

/// The dimensionless range searched below the loading ψ̃ `t`: 5|t| + 2,
/// cut at the floor, never negative.
fn unload_span(t: f64, floor: f64) -> f64 {
    // the margin keeps a point on the floor admissible after rounding
    (5.0 * t.abs() + 2.0).min((t - floor) * (1.0 - 1e-9)).max(0.0)
}

/// The unloading coordinate (inverse of [`unload_psi`]).
fn r_of(load: f64, floor: f64, unload: f64, n: f64, x: f64) -> f64 {
    let xn = x.powf(n);
    let t = load * xn;
    let span = unload_span(t, floor * xn);
    if span > 0.0 {
        (t - unload * xn) / span
    } else {
        0.0
    }
}

/// The floors of the generalised law's unloading ψ₂ and ψ₅ given its
/// loading ψ₁, ψ₃, ψ₄, ψ₆.
///
/// Two of the eight sign states (δ, δ̇, z) are not among the six phases:
/// (−, −, +), unloading with z > 0 after δ has crossed zero, and (+, +, −).
/// A function s · β⃗ on the eight states has zero sum and zero correlation
/// with sgn(δ) sgn(δ̇) sgn(z), so there ψ₇ = −(ψ₁ + ψ₃ + ψ₅) and
/// ψ₈ = −(ψ₂ + ψ₄ + ψ₆). Both are unloading states and may not exceed the
/// smallest loading ψ of the same sign of z (else z runs away), which bounds
/// ψ₅ ≥ −ψ₁ − ψ₃ − min(ψ₁, ψ₆) and ψ₂ ≥ −ψ₄ − ψ₆ − min(ψ₃, ψ₄).
fn gbw_unload_floors(p1: f64, p3: f64, p4: f64, p6: f64) -> (f64, f64) {
    (-p4 - p6 - p3.min(p4), -p1 - p3 - p1.min(p6))
}

/// n and the ψ of the six phases (δ̇ z > 0 on 1, 3, 4, 6) of the natural
/// shape parameters `s` of a smooth law ([`ModelKind::reported_shape`] order, A = 1: bw
/// n, β, γ; ww n, β, γ, φ; gbw n, ψ₁…ψ₆); all zero for the other laws.
fn phases(model: ModelKind, s: &[f64]) -> (f64, [f64; 6]) {
    match model {
        ModelKind::Linear | ModelKind::Bilinear => (0.0, [0.0; 6]),
        ModelKind::Bw => {
            let (up, down) = (s[1] + s[2], s[2] - s[1]);
            (s[0], [up, down, up, up, down, up])
        }
        ModelKind::Ww => {
            let (b, g, f) = (s[1], s[2], s[3]);
            let (p1, p2, p3) = (g + b + 2.0 * f, g - b, g + b - 2.0 * f);
            (s[0], [p1, p2, p3, p3, p2, p1])
        }
        ModelKind::Gbw => (s[0], [s[1], s[2], s[3], s[4], s[5], s[6]]),
        ModelKind::Bwbn => phases(ModelKind::Bw, &s[..3]),
    }
}

/// The natural parameters ([`natural_names`] of `model`) of the element
/// `e` of a law nested in `model` (bw in ww with φ = 0, bw and ww in gbw
/// by their phases, a law in itself), the same element; None when `e`'s
/// law is not nested in `model`.
pub fn natural_in(e: &Element, model: ModelKind, viscous: bool) -> Option<Vec<f64>> {
    let v = natural_of(e, viscous);
    let from = e.kind();
    if from == model {
        return Some(v);
    }
    let tail = if viscous { vec![v[v.len() - 1]] } else { Vec::new() };
    let shape = &v[2..v.len() - tail.len()];
    let mut out = vec![v[0], v[1]];
    match (from, model) {
        (ModelKind::Bw, ModelKind::Ww) => out.extend([shape[0], shape[1], shape[2], 0.0]),
        (ModelKind::Bw | ModelKind::Ww, ModelKind::Gbw) => {
            let (n, psi) = phases(from, shape);
            out.push(n);
            out.extend(psi);
        }
        _ => return None,
    }
    out.extend(tail);
    Some(out)
}

/// The phases whose ψ is an unloading value (δ̇ z < 0): 2 and 5.
const UNLOADING_PHASES: [usize; 2] = [1, 4];

/// The searched shape coordinates of one law, for a record whose largest
/// |δ| is `x` (m).
#[derive(Debug, Clone, PartialEq)]
pub struct ShapeSpace {
    /// The law.
    pub model: ModelKind,
    /// Bounds and start of each searched coordinate.
    pub bounds: Vec<SearchBound<Coord>>,
    /// Largest |δ| of the record (m), the length scale of the coordinates.
    pub x: f64,
    /// The record's energy scale X Σ|Δδ| (m²): what ε = ∫ z dδ of a unit
    /// element can reach over the record, the scale of bwbn's
    /// degradation coordinates.
    pub energy: f64,
}

/// Which of bwbn's coordinates a search frees: the nested starts of
/// docs/model.md §8 (Bouc–Wen, then with degradation and with pinching
/// apart, then everything).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Stage {
    /// Bouc–Wen's n, q, r and the degradation δ_ν, δ_η; no pinching.
    Degradation,
    /// Bouc–Wen's n, q, r and the pinching ζ_s, p, q, ψ_p, λ; no
    /// degradation.
    Pinching,
    /// Bouc–Wen's, the degradation's and the pinching's.
    Full,
}

/// A coordinate of a shape space.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Coord {
    /// A parameter searched as it is (n; bilinear x_y).
    Param(Param),
    /// The loading coordinate q of a phase (`q`, `q1`, …; see the module docs).
    Loading(&'static str),
    /// The unloading coordinate r (`r`, `r2`, `r5`).
    Unloading(&'static str),
    /// A per-energy rate of bwbn (δ_ν, δ_η, p) times the record's energy
    /// scale and (1 − α) k: dimensionless, and independent of the linear part.
    PerEnergy(Param),
    /// bwbn's pinch position q z_u as a fraction of the z the record can
    /// reach, min(z_u, X): q = c min(1, X / z_u) (z_u of the virgin
    /// element). A loop that saturates far beyond X has all its pinch
    /// positions that matter at small q; this coordinate spreads them over
    /// its range.
    PinchAt,
    /// A length of bwbn (ψ_p) over the record's largest |δ|.
    PerLength(Param),
}

impl std::fmt::Display for Coord {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Coord::Param(p) => write!(f, "{p}"),
            Coord::Loading(n) | Coord::Unloading(n) => f.write_str(n),
            Coord::PerEnergy(p) => write!(f, "{p}~"),
            Coord::PerLength(p) => write!(f, "{p}/X"),
            Coord::PinchAt => f.write_str("q z_u/min(z_u, X)"),
        }
    }
}

/// The largest p~ of bwbn's search (–): a pinch that sets in after 10⁻⁵ of
/// the record's energy, within the first loading of any test. A specimen
/// pinched from its first cycles of a 60-cycle test has p~ of 10³–10⁴; the
/// bound of 10³ this replaced cut such truths off (session 13: 4 of 16
/// recovery truths lay beyond it, and their fits bent the other
/// parameters to make up for it). A bound of 10⁴ was tried too: over 48
/// recovery truths one came back 1.78 times the noise floor with three
/// starts agreeing (a trusted wrong fit), none with 10⁵; but the tour's
/// record took 4 s instead of 10 s.
pub const P_ONSET_MAX: f64 = 1e5;

fn bound(name: Coord, start: f64, min: f64, max: f64) -> SearchBound<Coord> {
    SearchBound { name, start, min, max }
}

/// `v` clamped into the bounds of `b` (its start if `v` is not finite).
fn clamp_into(b: &SearchBound<Coord>, v: f64) -> f64 {
    if v.is_finite() {
        v.clamp(b.min, b.max)
    } else {
        b.start
    }
}

impl ShapeSpace {
    /// The default search space of `model` for `record` (for bwbn, every
    /// coordinate: [`Stage::Full`]).
    pub fn for_record(model: ModelKind, record: &crate::identify::Record) -> Self {
        let path: f64 = record.delta.windows(2).map(|w| (w[1] - w[0]).abs()).sum();
        let x = record.max_abs_delta();
        ShapeSpace { energy: (x * path).max(f64::MIN_POSITIVE), ..ShapeSpace::new(model, x) }
    }

    /// bwbn's search space at `stage` for a record of largest |δ| `x` (m)
    /// and energy scale `energy` (m², see [`ShapeSpace::energy`]).
    ///
    /// | coordinate | range | maps to |
    /// |---|---|---|
    /// | n, q, r | as bw | n, β, γ |
    /// | δ_ν~, δ_η~ | [−2, 20], cut at 0 | δ = δ~ / (S (1 − α) k): ν or η grows by up to ~20 over the record |
    /// | ζ_s | [−0.1, 0.95], cut at 0 | ζ_s |
    /// | p~ | [0.1, 10⁵] (log, [`P_ONSET_MAX`]) | p = p~ / (S (1 − α) k): the pinch sets in after 1/p~ of the record's energy |
    /// | c = q z_u / min(z_u, X) | [0, 1] | q ([`Coord::PinchAt`]) |
    /// | ψ_p/X | [0.1, 1] | ψ_p |
    /// | λ | [0.1, 1] | λ |
    ///
    /// The pinch is at least ψ_p λ ≥ 0.01 X wide, one RK4 step of the
    /// law's path (X/100): a narrower one is not resolved.
    pub fn bwbn(stage: Stage, x: f64, energy: f64) -> Self {
        let mut s = ShapeSpace::new(ModelKind::Bw, x);
        s.model = ModelKind::Bwbn;
        s.energy = energy;
        // the rates and ζ_s reach 0 inside the box (their coordinates run
        // below 0 and are cut there): an optimum without degradation or
        // pinching is then a flat floor the local search converges on, not a
        // bound its logistic coordinates approach for ever
        let per_energy = |p| bound(Coord::PerEnergy(p), 1.0, -0.1 * DEGRADATION_MAX, DEGRADATION_MAX);
        if stage != Stage::Pinching {
            s.bounds.extend([per_energy(Param::DeltaNu), per_energy(Param::DeltaEta)]);
        }
        if stage != Stage::Degradation {
            s.bounds.extend([
                bound(Coord::Param(Param::ZetaS), 0.5, -0.1, 0.95),
                bound(Coord::PerEnergy(Param::P), 10.0, 0.1, P_ONSET_MAX),
                bound(Coord::PinchAt, 0.1, 0.0, 1.0),
                bound(Coord::PerLength(Param::PsiP), 0.2, PINCH_WIDTH_MIN, 1.0),
                bound(Coord::Param(Param::Lambda), 0.5, LAMBDA_MIN, 1.0),
            ]);
        }
        s
    }

    /// The default search space of `model` for a record of largest |δ| `x` (m)
    /// (bwbn's energy scale is then taken as 4 x², one cycle at x).
    pub fn new(model: ModelKind, x: f64) -> Self {
        if model == ModelKind::Bwbn {
            return ShapeSpace::bwbn(Stage::Full, x, 4.0 * x * x);
        }
        let n = || bound(Coord::Param(Param::N), 1.0, 0.1, 10.0);
        // q = 0.373 saturates at about X/2 for n = 1 (the earlier start)
        let q = |name| bound(Coord::Loading(name), 0.373, -1.0, 1.0);
        // r = 0.2: unloading ψ ≈ 0 (ρ = 0 of the earlier search)
        let r = |name| bound(Coord::Unloading(name), 0.2, 0.0, 1.0);
        let bounds = match model {
            ModelKind::Linear => vec![],
            ModelKind::Bilinear => vec![bound(Coord::Param(Param::XY), 0.3 * x, 1e-3 * x, x)],
            ModelKind::Bw => vec![n(), q("q"), r("r")],
            ModelKind::Ww => vec![n(), q("q1"), q("q3"), r("r")],
            ModelKind::Gbw => vec![n(), q("q1"), q("q3"), q("q4"), q("q6"), r("r2"), r("r5")],
            ModelKind::Bwbn => unreachable!("built by ShapeSpace::bwbn"),
        };
        ShapeSpace { model, bounds, x, energy: 4.0 * x * x }
    }

    /// bwbn's Bouc–Wen coordinates (n, q, r) as a bw space.
    fn bw_part(&self) -> ShapeSpace {
        ShapeSpace { model: ModelKind::Bw, bounds: self.bounds[..3].to_vec(), x: self.x, energy: self.energy }
    }

    /// The value of coordinate `name` in `c`, if this space searches it.
    fn find(&self, c: &[f64], name: Coord) -> Option<f64> {
        self.bounds.iter().position(|b| b.name == name).map(|i| c[i])
    }

    /// Number of searched coordinates.
    pub fn dim(&self) -> usize {
        self.bounds.len()
    }

    /// Physical coordinates at u ∈ [0, 1]ᵈ.
    pub fn coords(&self, u: &[f64]) -> Vec<f64> {
        self.bounds.iter().zip(u).map(|(b, &u)| b.from_unit(u)).collect()
    }

    /// Points mirrored across the linear limit q = 0 (u → 1 − u on a
    /// loading coordinate), from `u`: each loading coordinate alone, then
    /// all of them together (when there are two or more). A saturating
    /// phase and a hardening one are the two sides of q = 0, and a local
    /// search started on the wrong side rarely crosses it: a law nested in
    /// this one fits with its phases tied together, all on one side, while
    /// the record may harden in one phase only.
    pub fn mirrored(&self, u: &[f64]) -> Vec<Vec<f64>> {
        let loading: Vec<usize> = (0..self.dim()).filter(|&i| matches!(self.bounds[i].name, Coord::Loading(_))).collect();
        let flip = |idx: &[usize]| {
            let mut v = u.to_vec();
            for &i in idx {
                v[i] = 1.0 - v[i];
            }
            v
        };
        let mut out: Vec<Vec<f64>> = loading.iter().map(|&i| flip(&[i])).collect();
        if loading.len() > 1 {
            out.push(flip(&loading));
        }
        out
    }

    /// [`mirrored`](Self::mirrored) points whose unloading ψ stay the
    /// values they have at `u` (the unloading coordinates r re-solved for
    /// the mirrored loading ψ and floors, clamped into [0, 1]), rather than
    /// their coordinates r. r measures the drop below the loading ψ, so
    /// mirroring a loading phase with r kept moves its unloading ψ as well:
    /// a fit whose r sits on a bound (a floor that moves with the loading
    /// values) lands far from the mirrored basin. Points equal to the
    /// r-keeping mirror are left out.
    pub fn mirrored_keeping_unloading(&self, u: &[f64]) -> Vec<Vec<f64>> {
        let c = self.coords(u);
        let (n, old) = phases(self.model, &self.shape_params(&c));
        self.mirrored(u)
            .into_iter()
            .filter_map(|m| {
                let (_, mut psi) = phases(self.model, &self.shape_params(&self.coords(&m)));
                for i in UNLOADING_PHASES {
                    psi[i] = old[i];
                }
                let v = self.unit(&self.coords_of_phases(n, psi)?);
                v.iter().zip(&m).any(|(a, b)| (a - b).abs() > 1e-12).then_some(v)
            })
            .collect()
    }

    /// The start in u.
    pub fn start(&self) -> Vec<f64> {
        self.bounds.iter().map(|b| b.to_unit(b.start)).collect()
    }

    /// u ∈ [0, 1]ᵈ of physical coordinates.
    pub fn unit(&self, c: &[f64]) -> Vec<f64> {
        self.bounds.iter().zip(c).map(|(b, &v)| b.to_unit(v)).collect()
    }

    /// The searched coordinates (physical, clamped into the box) of an
    /// element's shape, when the element's law is nested in this one
    /// (bw ⊂ ww ⊂ gbw within the six phases, docs/model.md §1; every law in
    /// itself); None otherwise. Used to start a search from a simpler law's
    /// optimum, so that the richer law never fits worse.
    pub fn coords_of(&self, e: &Element) -> Option<Vec<f64>> {
        match (e, self.model) {
            (Element::Bilinear(l), ModelKind::Bilinear) => Some(vec![clamp_into(&self.bounds[0], l.x_y)]),
            (Element::Bw(_) | Element::Ww(_) | Element::Gbw(_), _) if self.model != ModelKind::Bwbn => {
                let (n, psi) = phases(e.kind(), &natural_of(e, false)[2..]);
                self.coords_of_phases(n, psi)
            }
            (Element::Bw(_) | Element::Bwbn(_), ModelKind::Bwbn) => self.bwbn_coords_of(e),
            _ => None,
        }
    }

    /// The coordinates (bit j for coordinate j) that an element's shape
    /// does not inform, as a start of this space: bwbn's degradation rates
    /// when the element does not degrade (δ_ν = δ_η = 0, or a Bouc–Wen
    /// element), its pinching coordinates when it does not pinch (ζ_s = 0).
    /// 0 for every other law. The multi-start design spreads these over the
    /// whole box ([`crate::fit::MultiStartOptions::unboxed`]): a box around
    /// such a start's placeholder values would leave out, for one, a severe
    /// pinch (ζ_s = 0.73 lay outside the box around ζ_s = 0).
    pub fn uninformed(&self, e: &Element) -> u64 {
        if self.model != ModelKind::Bwbn {
            return 0;
        }
        let value = |p: Param| bwbn_value(e, p);
        let degrades = value(Param::DeltaNu) != 0.0 || value(Param::DeltaEta) != 0.0;
        let pinches = value(Param::ZetaS) > 0.0;
        let mut mask = 0u64;
        for (j, b) in self.bounds.iter().enumerate() {
            let off = match b.name {
                Coord::PerEnergy(Param::DeltaNu | Param::DeltaEta) => !degrades,
                Coord::Param(Param::ZetaS | Param::Lambda) | Coord::PerEnergy(Param::P) | Coord::PinchAt | Coord::PerLength(Param::PsiP) => !pinches,
                _ => false,
            };
            if off && j < 64 {
                mask |= 1 << j;
            }
        }
        mask
    }

    /// bwbn's coordinates of a Bouc–Wen or bwbn element (a Bouc–Wen one
    /// without degradation; coordinates this space does not search are
    /// left out). Pinching off (ζ_s = 0) keeps the other pinching
    /// coordinates at their starts.
    fn bwbn_coords_of(&self, e: &Element) -> Option<Vec<f64>> {
        let bw = match e {
            Element::Bw(b) => Element::Bw(*b),
            Element::Bwbn(b) => Element::Bw(b.bw),
            _ => return None,
        };
        let (n, psi) = phases(ModelKind::Bw, &natural_of(&bw, false)[2..]);
        let mut c = self.bw_part().coords_of_phases(n, psi)?;
        let value = |p: Param| bwbn_value(e, p);
        let scale = e.hysteretic_stiffness() * self.energy;
        let pinched = value(Param::ZetaS) > 0.0;
        for b in &self.bounds[3..] {
            let v = match b.name {
                Coord::PerEnergy(p @ (Param::DeltaNu | Param::DeltaEta)) => value(p) * scale,
                Coord::Param(Param::ZetaS) => value(Param::ZetaS),
                _ if !pinched => b.start,
                Coord::PerEnergy(p) => value(p) * scale,
                Coord::PerLength(p) => value(p) / self.x,
                Coord::PinchAt => match reach(self.x, e.get(Param::N), e.get(Param::Beta) + e.get(Param::Gamma)) {
                    r if r > 0.0 => value(Param::Q) / r,
                    _ => b.start,
                },
                Coord::Param(p) => value(p),
                _ => b.start,
            };
            c.push(clamp_into(b, v));
        }
        Some(c)
    }

    /// The searched coordinates (clamped into the box) of exponent `n` and
    /// phase values `psi`, when they are a shape of this law; None
    /// otherwise.
    fn coords_of_phases(&self, n: f64, psi: [f64; 6]) -> Option<Vec<f64>> {
        let x = self.x;
        let q = |p: f64| q_of(p, n, x);
        let r = |load: f64, unload: f64| r_of(load, f64::NEG_INFINITY, unload, n, x);
        let raw = match self.model {
            ModelKind::Bw if psi[0] == psi[2] && psi[1] == psi[4] => vec![n, q(psi[0]), r(psi[0], psi[1])],
            ModelKind::Ww if psi[0] == psi[5] && psi[2] == psi[3] && psi[1] == psi[4] => {
                vec![n, q(psi[0]), q(psi[2]), r(psi[0].min(psi[2]), psi[1])]
            }
            ModelKind::Gbw => {
                let (f2, f5) = gbw_unload_floors(psi[0], psi[2], psi[3], psi[5]);
                vec![
                    n,
                    q(psi[0]),
                    q(psi[2]),
                    q(psi[3]),
                    q(psi[5]),
                    r_of(psi[0].min(psi[5]), f2, psi[1], n, x),
                    r_of(psi[2].min(psi[3]), f5, psi[4], n, x),
                ]
            }
            _ => return None,
        };
        Some(self.bounds.iter().zip(raw).map(|(b, v)| clamp_into(b, v)).collect())
    }

    /// The shape parameters (natural names, as in [`ModelKind::reported_shape`]) at the
    /// searched coordinates.
    pub fn shape_params(&self, c: &[f64]) -> Vec<f64> {
        let x = self.x;
        match self.model {
            ModelKind::Linear => vec![],
            ModelKind::Bilinear => vec![c[0]],
            ModelKind::Bw => {
                let n = c[0];
                let load = load_psi(c[1], n, x);
                let unload = unload_psi(load, f64::NEG_INFINITY, c[2], n, x);
                vec![n, 0.5 * (load - unload), 0.5 * (load + unload)]
            }
            ModelKind::Ww => {
                let n = c[0];
                let (p1, p3) = (load_psi(c[1], n, x), load_psi(c[2], n, x));
                let p2 = unload_psi(p1.min(p3), f64::NEG_INFINITY, c[3], n, x);
                let mean = 0.5 * (p1 + p3);
                vec![n, 0.5 * (mean - p2), 0.5 * (mean + p2), 0.25 * (p1 - p3)]
            }
            ModelKind::Gbw => {
                let n = c[0];
                let l = |q: f64| load_psi(q, n, x);
                let (p1, p3, p4, p6) = (l(c[1]), l(c[2]), l(c[3]), l(c[4]));
                let (f2, f5) = gbw_unload_floors(p1, p3, p4, p6);
                let p2 = unload_psi(p1.min(p6), f2, c[5], n, x);
                let p5 = unload_psi(p3.min(p4), f5, c[6], n, x);
                vec![n, p1, p2, p3, p4, p5, p6]
            }
            ModelKind::Bwbn => {
                // Bouc–Wen's part as bw; the rates per unit (1 − α) k (a
                // unit element's ε is ∫ z dδ, m²): the caller divides them
                // by the fitted (1 − α) k ([`rates_per_unit_stiffness`])
                let mut v = self.bw_part().shape_params(&c[..3]);
                let get = |name: Coord| self.find(c, name).unwrap_or(0.0);
                let per_energy = |p: Param| get(Coord::PerEnergy(p)).max(0.0) / self.energy;
                v.extend([per_energy(Param::DeltaNu), per_energy(Param::DeltaEta)]);
                let q = get(Coord::PinchAt) * reach(x, v[0], v[1] + v[2]);
                v.extend([get(Coord::Param(Param::ZetaS)).max(0.0), per_energy(Param::P), q]);
                v.extend([get(Coord::PerLength(Param::PsiP)) * x, get(Coord::Param(Param::Lambda))]);
                v
            }
        }
    }
}

/// Parameter `p` of `e` as a bwbn element: its own value for a bwbn
/// element; 0 for a Bouc–Wen one, which has every degradation and pinching
/// value 0.
fn bwbn_value(e: &Element, p: Param) -> f64 {
    if e.kind() == ModelKind::Bwbn {
        e.get(p)
    } else {
        0.0
    }
}

/// min(1, X / z_u) for a Bouc–Wen part of exponent `n` and β + γ = `psi`
/// (z_u = ψ^(−1/n); 0 when it does not saturate, ψ ≤ 0): the fraction of
/// z_u a record of largest |δ| `x` can reach ([`Coord::PinchAt`]).
fn reach(x: f64, n: f64, psi: f64) -> f64 {
    if psi > 0.0 {
        (x / psi.powf(-1.0 / n)).min(1.0)
    } else {
        0.0
    }
}

/// The natural shape of bwbn from [`ShapeSpace::shape_params`]: its
/// per-energy rates (δ_ν, δ_η, p) are per unit (1 − α) k there, and are
/// divided by the fitted `ck` = (1 − α) k (N/m) here. With ck = 0 there is
/// no hysteretic energy and the rates are set to 0. Other laws unchanged.
pub fn rates_per_unit_stiffness(model: ModelKind, shape: &mut [f64], ck: f64) {
    for (v, p) in shape.iter_mut().zip(model.reported_shape()) {
        if p.info().class == crate::hysteresis::param::Class::PerEnergy {
            *v = if ck > 0.0 { *v / ck } else { 0.0 };
        }
    }
}

/// Names of all reported parameters: `k`, `alpha` (not for the linear law),
/// the shape ([`ModelKind::reported_shape`]), then `b` if `viscous`.
pub fn natural_names(model: ModelKind, viscous: bool) -> Vec<&'static str> {
    natural_params(model, viscous).into_iter().map(Param::name).collect()
}

/// The reported parameters of [`natural_names`].
pub fn natural_params(model: ModelKind, viscous: bool) -> Vec<Param> {
    let mut v = vec![Param::K];
    if model.has(Param::Alpha) {
        v.push(Param::Alpha);
    }
    v.extend_from_slice(model.reported_shape());
    if viscous {
        v.push(Param::B);
    }
    v
}

/// The element with natural parameters `theta` (in [`natural_names`] order),
/// validated.
pub fn element_from_natural(model: ModelKind, viscous: bool, theta: &[f64]) -> Result<Element> {
    let b = if viscous { theta[theta.len() - 1] } else { 0.0 };
    let k = theta[0];
    let e = match model {
        ModelKind::Linear => Element::Linear(Linear { k, b }),
        ModelKind::Bilinear => Element::Bilinear(Bilinear { k, alpha: theta[1], x_y: theta[2], b }),
        ModelKind::Bw => {
            Element::Bw(BoucWen { k, alpha: theta[1], n: theta[2], beta: theta[3], gamma: theta[4], a: 1.0, b })
        }
        ModelKind::Ww => Element::Ww(WangWen {
            k,
            alpha: theta[1],
            n: theta[2],
            beta: theta[3],
            gamma: theta[4],
            phi: theta[5],
            a: 1.0,
            b,
        }),
        ModelKind::Gbw => {
            let psi = [theta[3], theta[4], theta[5], theta[6], theta[7], theta[8]];
            Element::Gbw(GeneralizedBoucWen {
                k,
                alpha: theta[1],
                n: theta[2],
                c: 1.0,
                beta_vec: GeneralizedBoucWen::beta_from_psi(psi)?,
                a: 1.0,
                b,
            })
        }
        ModelKind::Bwbn => {
            let names = natural_params(model, viscous);
            let at = |p: Param| names.iter().position(|&q| q == p).map_or(0.0, |i| theta[i]);
            let bw = BoucWen { k, alpha: theta[1], n: theta[2], beta: theta[3], gamma: theta[4], a: 1.0, b };
            Element::Bwbn(BoucWenBaberNoori::from_values(|p| match p {
                Param::DeltaA | Param::DeltaPsi => 0.0,
                p if bwbn_only(p) => at(p),
                p => bw.get(p),
            }))
        }
    };
    e.validate()?;
    Ok(e)
}

/// The natural parameters of an element (in [`natural_names`] order); gbw
/// reports c ψᵢ. A smooth law with A ≠ 1 is first rewritten exactly with
/// A = 1 ([`with_unit_a`]).
pub fn natural_of(e: &Element, viscous: bool) -> Vec<f64> {
    let e = with_unit_a(e);
    let mut v = match &e {
        Element::Linear(l) => vec![l.k],
        Element::Bilinear(l) => vec![l.k, l.alpha, l.x_y],
        Element::Bw(l) => vec![l.k, l.alpha, l.n, l.beta, l.gamma],
        Element::Ww(l) => vec![l.k, l.alpha, l.n, l.beta, l.gamma, l.phi],
        Element::Gbw(l) => {
            let mut v = vec![l.k, l.alpha, l.n];
            v.extend(l.psi_phases().map(|p| l.c * p));
            v
        }
        Element::Bwbn(l) => {
            let mut v = vec![l.bw.k, l.bw.alpha];
            v.extend(ModelKind::Bwbn.reported_shape().iter().map(|&p| l.get(p)));
            v
        }
    };
    if viscous {
        v.push(e.damping());
    }
    v
}

/// The same element with A = 1: with z = A w, ẇ = (1 − Aⁿ⁻¹ |w|ⁿ ψ) δ̇ and
/// F = α k δ + (1 − α) k A w, so ψ → Aⁿ⁻¹ ψ (β, γ, φ or c), k → k (α + (1 − α) A)
/// and α → α k / k'. Other laws are returned unchanged.
pub fn with_unit_a(e: &Element) -> Element {
    let rescale = |k: f64, alpha: f64, a: f64, n: f64| {
        let k1 = k * (alpha + (1.0 - alpha) * a);
        (k1, alpha * k / k1, a.powf(n - 1.0))
    };
    match e {
        &Element::Bw(l) if l.a != 1.0 => {
            let (k, alpha, f) = rescale(l.k, l.alpha, l.a, l.n);
            Element::Bw(BoucWen { k, alpha, beta: f * l.beta, gamma: f * l.gamma, a: 1.0, ..l })
        }
        &Element::Ww(l) if l.a != 1.0 => {
            let (k, alpha, f) = rescale(l.k, l.alpha, l.a, l.n);
            Element::Ww(WangWen { k, alpha, beta: f * l.beta, gamma: f * l.gamma, phi: f * l.phi, a: 1.0, ..l })
        }
        &Element::Gbw(l) if l.a != 1.0 => {
            let (k, alpha, f) = rescale(l.k, l.alpha, l.a, l.n);
            Element::Gbw(GeneralizedBoucWen { k, alpha, c: f * l.c, a: 1.0, ..l })
        }
        other => other.clone(),
    }
}

/// A unit-stiffness element carrying the shape `shape` (in [`ModelKind::reported_shape`]
/// order), for computing z; None if the shape is inadmissible.
pub fn shape_element(model: ModelKind, shape: &[f64]) -> Option<Element> {
    let mut theta = vec![1.0];
    if model != ModelKind::Linear {
        theta.push(0.0);
    }
    theta.extend_from_slice(shape);
    element_from_natural(model, false, &theta).ok()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::trace::z_along;

    #[test]
    // the masks' bits are grouped by the effects' coordinates (5 | 2 | 3), not by nibbles
    #[allow(clippy::unusual_byte_groupings)]
    fn a_start_without_an_effect_leaves_that_effects_coordinates_uninformed() {
        // Full space: n, q, r | δ_ν~, δ_η~ | ζ_s, p~, c, ψ_p/X, λ
        let s = ShapeSpace::bwbn(Stage::Full, 0.01, 4e-4);
        let names: Vec<String> = s.bounds.iter().map(|b| b.name.to_string()).collect();
        assert_eq!(names.len(), 10, "{names:?}");
        let bw = crate::hysteresis::BoucWen::default();
        let degrading = crate::hysteresis::BoucWenBaberNoori { bw, delta_nu: 1e-3, ..Default::default() };
        let pinched = crate::hysteresis::BoucWenBaberNoori { bw, zeta_s: 0.5, p: 1.0, psi_p: 1e-3, lambda: 0.2, ..Default::default() };
        assert_eq!(s.uninformed(&Element::Bw(bw)), 0b11111_11_000);
        assert_eq!(s.uninformed(&Element::Bwbn(degrading)), 0b11111_00_000);
        assert_eq!(s.uninformed(&Element::Bwbn(pinched)), 0b00000_11_000);
        // the pinching stage has no rates: its five pinching coordinates
        let p = ShapeSpace::bwbn(Stage::Pinching, 0.01, 4e-4);
        assert_eq!(p.uninformed(&Element::Bw(bw)), 0b11111_000);
        // other laws: nothing
        assert_eq!(ShapeSpace::new(ModelKind::Bw, 0.01).uninformed(&Element::Bw(bw)), 0);
    }

    #[test]
    fn natural_parameters_round_trip_for_every_law() {
        for model in ModelKind::ALL {
            let cfg = crate::io::config::Config::paper();
            let e = if model == ModelKind::Linear {
                Element::Linear(cfg.group(crate::vehicle::Group::A).unwrap())
            } else {
                use crate::fit::BoxProblem;
                let c = cfg.calibration(model, crate::vehicle::Group::A, crate::calibrate::Objective::Energy).unwrap();
                c.element_at(&c.start()).unwrap()
            };
            let theta = natural_of(&e, true);
            assert_eq!(theta.len(), natural_names(model, true).len());
            let back = element_from_natural(model, true, &theta).unwrap();
            let again = natural_of(&back, true);
            for (a, b) in theta.iter().zip(&again) {
                assert!((a - b).abs() <= 1e-12 * a.abs().max(1e-300), "{model}: {theta:?} vs {again:?}");
            }
        }
    }

    #[test]
    fn unit_a_rewrite_leaves_the_force_unchanged() {
        // F along a path is invariant under the A-rescaling (docs/model.md §1)
        let e = Element::Bw(BoucWen { a: 1.7, n: 0.8, ..Default::default() });
        let u = with_unit_a(&e);
        let d: Vec<f64> = (0..400).map(|i| 6e-3 * (i as f64 * 0.05).sin()).collect();
        let (mut z, mut w) = (Vec::new(), Vec::new());
        z_along(&e, &d, 0.0, &mut z);
        z_along(&u, &d, 0.0, &mut w);
        for i in 0..d.len() {
            let (f0, f1) = (e.force(d[i], 0.0, z[i]), u.force(d[i], 0.0, w[i]));
            // both sweeps are integrated to 1e-10 relative
            assert!((f0 - f1).abs() < 1e-8 * f0.abs().max(1.0), "{i}: {f0} vs {f1}");
        }
    }

    #[test]
    fn mirrored_points_flip_the_sign_of_loading_psi() {
        // q ∈ [−1, 1] is symmetric about 0 in u, so u → 1 − u is q → −q
        let s = ShapeSpace::new(ModelKind::Ww, 0.01);
        let u = s.unit(&[1.2, 0.4, 0.3, 0.2]);
        let m = s.mirrored(&u);
        assert_eq!(m.len(), 3);
        let q = |v: &[f64]| s.coords(v);
        assert!((q(&m[0])[1] + 0.4).abs() < 1e-12 && (q(&m[0])[2] - 0.3).abs() < 1e-12);
        assert!((q(&m[1])[2] + 0.3).abs() < 1e-12 && (q(&m[1])[1] - 0.4).abs() < 1e-12);
        assert!((q(&m[2])[1] + 0.4).abs() < 1e-12 && (q(&m[2])[2] + 0.3).abs() < 1e-12);
        // n and r are never mirrored
        for v in &m {
            assert!((q(v)[0] - 1.2).abs() < 1e-12 && (q(v)[3] - 0.2).abs() < 1e-12);
        }
        assert!(ShapeSpace::new(ModelKind::Bilinear, 0.01).mirrored(&[0.5]).is_empty());
        assert_eq!(ShapeSpace::new(ModelKind::Bw, 0.01).mirrored(&[0.5, 0.6, 0.2]).len(), 1);
    }

    #[test]
    fn mirrors_keeping_unloading_keep_the_unloading_psi() {
        // gbw recovery truth 23's failed fit: phase 3 saturating where the
        // truth hardens, and r5 on its upper bound (ψ₅ on its floor). The
        // r-keeping mirror of q3 moves ψ₅ with the floor; this one keeps ψ₅
        // (the mirrored floor is lower, so the old value stays admissible)
        // and ψ₂, and flips q3 only
        let s = ShapeSpace::new(ModelKind::Gbw, 0.0144);
        let c = [1.9755, 0.3925, 0.2416, 0.4891, -0.3750, 0.0838, 1.0];
        let u = s.unit(&c);
        let old = s.shape_params(&c);
        let keep = s.mirrored_keeping_unloading(&u);
        let plain = s.mirrored(&u);
        assert!(!keep.is_empty() && keep.len() <= plain.len());
        let m3 = keep.iter().find(|v| (s.coords(v)[2] + 0.2416).abs() < 1e-9).expect("a q3 mirror");
        let mc = s.coords(m3);
        let new = s.shape_params(&mc);
        for (i, (a, b)) in mc.iter().zip(&c).enumerate().take(5) {
            let want = if i == 2 { -b } else { *b };
            assert!((a - want).abs() < 1e-9, "coordinate {i}: {a} vs {want}");
        }
        // ψ₂ and ψ₅ (shape indices 2 and 5) unchanged to round-off
        for i in [2, 5] {
            assert!((new[i] - old[i]).abs() <= 1e-9 * old[i].abs(), "psi_{i}: {} vs {}", new[i], old[i]);
        }
        // while the r-keeping mirror moved ψ₅
        let p3 = plain.iter().find(|v| (s.coords(v)[2] + 0.2416).abs() < 1e-9).unwrap();
        assert!((s.shape_params(&s.coords(p3))[5] - old[5]).abs() > 1e-3 * old[5].abs());
        // no q, no mirror
        assert!(ShapeSpace::new(ModelKind::Bilinear, 0.01).mirrored_keeping_unloading(&[0.5]).is_empty());
    }

    #[test]
    fn gbw_states_outside_the_six_phases_follow_the_closed_form() {
        // ψ₇ = −(ψ₁ + ψ₃ + ψ₅) on (−, −, +) and ψ₈ = −(ψ₂ + ψ₄ + ψ₆) on
        // (+, +, −), against the sign vector of the law itself (exact in
        // floating point up to a few ulps of the sums)
        use crate::hysteresis::smooth::Shape;
        let l = GeneralizedBoucWen { c: 1.0, beta_vec: [0.3, -0.7, 1.1, 0.2, -0.4, 0.9], ..Default::default() };
        let p = l.psi_phases();
        assert!((l.psi(-1.0, -1.0, 1.0) + p[0] + p[2] + p[4]).abs() < 1e-12);
        assert!((l.psi(1.0, 1.0, -1.0) + p[1] + p[3] + p[5]).abs() < 1e-12);
    }

    #[test]
    fn gbw_box_is_admissible_where_the_loading_values_allow() {
        // the saturating part of the box (all q ≥ 0) is admissible but for
        // rounding: at large n the phase values span 10¹⁵ and more, and the
        // 6×6 solve for β⃗ loses the small ones (4 of 240 points here, all
        // with n > 5; without the floors 91 of them were inadmissible). Of
        // the whole box about 30 % is admissible: deep hardening in several
        // loading phases leaves no room for the unloading ones.
        use rand::{Rng, SeedableRng};
        let s = ShapeSpace::new(ModelKind::Gbw, 0.01);
        let mut rng = rand::rngs::StdRng::seed_from_u64(7);
        let (mut ok, mut saturating, mut saturating_bad) = (0, 0, 0);
        let trials = 4000;
        for _ in 0..trials {
            let u: Vec<f64> = (0..s.dim()).map(|_| rng.random::<f64>()).collect();
            let c = s.coords(&u);
            let good = shape_element(ModelKind::Gbw, &s.shape_params(&c)).is_some();
            ok += good as usize;
            if c[1..5].iter().all(|&q| q >= 0.0) {
                saturating += 1;
                saturating_bad += !good as usize;
            }
        }
        assert!(saturating_bad * 50 < saturating, "{saturating_bad} of {saturating} saturating points inadmissible");
        assert!(ok as f64 > 0.25 * trials as f64, "{ok} of {trials} admissible");
    }

    #[test]
    fn searched_coordinates_give_admissible_shapes_at_the_start() {
        for model in ModelKind::ALL {
            let s = ShapeSpace::new(model, 0.01);
            let shape = s.shape_params(&s.coords(&s.start()));
            assert_eq!(shape.len(), model.reported_shape().len());
            assert!(shape_element(model, &shape).is_some(), "{model}: {shape:?}");
        }
        // nested laws map onto the richer ones with the same shape
        let bw = Element::Bw(BoucWen { n: 1.3, beta: 300.0, gamma: 120.0, ..Default::default() });
        let ww = Element::Ww(WangWen { n: 0.9, beta: 300.0, gamma: 120.0, phi: 40.0, ..Default::default() });
        for (e, models) in [(&bw, [ModelKind::Bw, ModelKind::Ww, ModelKind::Gbw]), (&ww, [ModelKind::Ww, ModelKind::Gbw, ModelKind::Gbw])] {
            for m in models {
                let s = ShapeSpace::new(m, 0.01);
                let shape = s.shape_params(&s.coords_of(e).unwrap());
                let mine = natural_of(e, false)[2..].to_vec();
                let theirs = natural_of(&shape_element(m, &shape).unwrap(), false)[2..].to_vec();
                if m == e.kind() {
                    for (a, b) in mine.iter().zip(&theirs) {
                        assert!((a - b).abs() < 1e-9 * a.abs().max(1.0), "{m}: {mine:?} vs {theirs:?}");
                    }
                }
                // same z along a path (the nested law reproduces the simpler one)
                let d: Vec<f64> = (0..300).map(|i| 8e-3 * (i as f64 * 0.04).sin()).collect();
                let (mut z0, mut z1) = (Vec::new(), Vec::new());
                z_along(e, &d, 0.0, &mut z0);
                z_along(&shape_element(m, &shape).unwrap(), &d, 0.0, &mut z1);
                for i in 0..d.len() {
                    assert!((z0[i] - z1[i]).abs() < 1e-9 * 8e-3, "{m} from {}: {i}", e.kind());
                }
            }
        }
        assert!(ShapeSpace::new(ModelKind::Bw, 0.01).coords_of(&ww).is_none());
        // hardening shapes (loading ψ ≤ 0) are in the space and round-trip
        let hard = Element::Bw(BoucWen { n: 1.0, beta: 150.0, gamma: -250.0, ..Default::default() });
        let s = ShapeSpace::new(ModelKind::Bw, 0.01);
        let c = s.coords_of(&hard).unwrap();
        assert!(c[1] < 0.0, "{c:?}");
        let back = s.shape_params(&c);
        assert!((back[1] - 150.0).abs() < 1e-9 && (back[2] + 250.0).abs() < 1e-9, "{back:?}");
        // bw: the start saturates at about X/2 (z_u = 1/ψ for n = 1), with
        // an unloading ψ of about −ψ_load/5
        let s = ShapeSpace::new(ModelKind::Bw, 0.01);
        let p = s.shape_params(&s.coords(&s.start()));
        let (load, unload) = (p[1] + p[2], p[2] - p[1]);
        assert!((1.0 / load / 0.01 - 0.5).abs() < 0.03, "{p:?}");
        assert!(unload < 0.0 && unload.abs() < 0.25 * load, "{p:?}");
    }
}
