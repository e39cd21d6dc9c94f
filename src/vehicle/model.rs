//! Equations of motion, the switched right-hand side and the ride driver.

use super::VehicleParams;
use crate::error::{Error, Result};
use crate::hysteresis::bwbn::{Anchor, Pinch};
use crate::hysteresis::master::{Branch, Branches};
use crate::hysteresis::{Element, ForceCoefficients, Hysteresis};
use crate::ode::{integrate, DormandPrince5, DriverOptions, Rhs, Rk4, Stats, Switched};
use std::time::Instant;

/// Number of generalised coordinates.
pub const NQ: usize = 7;
/// Number of suspension elements.
pub const NE: usize = 8;
/// State size of a ride with a degrading element: q, q̇, z, ε (each
/// element's hysteretic energy, J), work in, energy dissipated.
pub const NS: usize = 2 * NQ + 2 * NE + 2;
/// State size of a ride without one: q, q̇, z, work in, energy dissipated
/// (no element's z depends on ε, so ε is not integrated and reads 0).
pub const NS_PLAIN: usize = 2 * NQ + NE + 2;
/// State size of a ride in which no element's z is integrated (linear
/// elements, and smooth laws read off their master curves,
/// [`crate::hysteresis::master`]): q, q̇, work in, energy dissipated.
pub const NS_COMPACT: usize = 2 * NQ + 2;
const IZ: usize = 2 * NQ;
const IE: usize = 2 * NQ + NE;
/// Index of the work in, in a state of size `n` (the energy dissipated follows).
const fn iw(n: usize) -> usize {
    n - 2
}
const ENERGY_ATOL: f64 = 1e-3;

#[cfg(test)]
mod tests {
    use super::*;

    /// The written-out rows and columns equal D_q and −D_qᵀ (exactly: the
    /// same products in a different order differ by round-off only).
    #[test]
    fn written_out_kinematics_equal_d_q() {
        let p = VehicleParams { a1_m: 11.0, a2_m: 13.5, c1_m: 0.9, c2_m: 1.1, ..Default::default() };
        let v = Vehicle { params: p, elements: std::array::from_fn(|_| Element::Linear(Default::default())) };
        let dq = v.d_q();
        let q = [0.3, -0.02, 0.05, 0.7, -0.11, 0.13, 0.017];
        let u = [0.01, -0.02, 0.03, 0.04];
        let d = deflect(&p, &q, &u);
        for i in 0..NE {
            let mut x: f64 = (0..NQ).map(|j| dq[i][j] * q[j]).sum();
            if i >= 4 {
                x -= u[i - 4];
            }
            assert!((d[i] - x).abs() < 1e-14, "row {i}");
        }
        let f = [1.0, -2.0, 3.5, 0.25, 7.0, -1.5, 2.0, 0.5];
        let g = generalized_forces(&p, &f);
        for j in 0..NQ {
            let x: f64 = -(0..NE).map(|i| dq[i][j] * f[i]).sum::<f64>();
            assert!((g[j] - x).abs() < 1e-12, "column {j}");
        }
    }
}

/// Rail heights under the four wheels and their time derivatives:
/// order [rear left, rear right, front left, front right] (m, m/s).
pub trait Excitation {
    /// (u, u̇) at time t (s).
    fn inputs(&mut self, t: f64) -> ([f64; 4], [f64; 4]);
    /// Speed v (m/s) and distance s (m) of the front wheelset at time t.
    fn speed_distance(&mut self, t: f64) -> (f64, f64);
    /// The next time after `t` at which an input loses smoothness (a wheel
    /// passes a node of the profile); ∞ if none is known.
    fn next_breakpoint(&mut self, _t: f64) -> f64 {
        f64::INFINITY
    }
}

/// The vehicle: geometry, inertia and its eight elements (1–4 body–bogie,
/// group A; 5–8 bogie–wheel, group B; numbering of docs/model.md §3).
#[derive(Debug, Clone, PartialEq)]
pub struct Vehicle {
    /// Geometry and inertia.
    pub params: VehicleParams,
    /// The elements, index 0 = element 1.
    pub elements: [Element; NE],
}

impl Vehicle {
    /// The group of element `index` (0-based): 1–4 A, 5–8 B.
    pub fn group_of(index: usize) -> super::Group {
        super::Group::of_element(index)
    }

    /// D_q: row i gives δ_i in terms of q ([`d_q`]).
    pub fn d_q(&self) -> [[f64; NQ]; NE] {
        d_q(&self.params)
    }

    /// q̈ = M⁻¹ (−D_qᵀ F) (m/s², rad/s²) for the element forces `force`
    /// (N, element order): the accelerations of the equations of motion,
    /// computed as the ride's right-hand side computes them (the same
    /// arithmetic: a sample's [`Sample::qdd`] is this of its
    /// [`Sample::force`]).
    pub fn accelerations(&self, force: &[f64; NE]) -> [f64; NQ] {
        qdd_of(&self.params, &self.params.mass_diagonal().map(|m| 1.0 / m), force)
    }

    /// Check geometry and every element.
    pub fn validate(&self) -> Result<()> {
        self.params.validate()?;
        for (i, e) in self.elements.iter().enumerate() {
            e.validate().map_err(|err| Error::Spec(format!("element {}: {err}", i + 1)))?;
        }
        Ok(())
    }
}

/// D_q of geometry `p`: row i gives δ_i in terms of q (docs/model.md §3
/// table; δ = D_q q + D_u u, D_u = −1 for the wheel input of elements 5–8).
pub fn d_q(p: &VehicleParams) -> [[f64; NQ]; NE] {
    let (a1, a2, c1, c2) = (p.a1_m, p.a2_m, p.c1_m, p.c2_m);
    [
        [1.0, -a1, c1, -1.0, -c1, 0.0, 0.0],
        [1.0, -a1, -c1, -1.0, c1, 0.0, 0.0],
        [1.0, a2, c1, 0.0, 0.0, -1.0, -c1],
        [1.0, a2, -c1, 0.0, 0.0, -1.0, c1],
        [0.0, 0.0, 0.0, 1.0, c2, 0.0, 0.0],
        [0.0, 0.0, 0.0, 1.0, -c2, 0.0, 0.0],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, c2],
        [0.0, 0.0, 0.0, 0.0, 0.0, 1.0, -c2],
    ]
}

/// δ = D_q q + D_u u of all elements, written out row by row (docs/model.md §3
/// table; `Vehicle::d_q` is the same matrix, and the tests hold them equal).
#[inline]
fn deflect(p: &VehicleParams, q: &[f64], u: &[f64; 4]) -> [f64; NE] {
    let (a1, a2, c1, c2) = (p.a1_m, p.a2_m, p.c1_m, p.c2_m);
    let (yc, th, ph, y1, p1, y2, p2) = (q[0], q[1], q[2], q[3], q[4], q[5], q[6]);
    [
        yc - a1 * th + c1 * ph - y1 - c1 * p1,
        yc - a1 * th - c1 * ph - y1 + c1 * p1,
        yc + a2 * th + c1 * ph - y2 - c1 * p2,
        yc + a2 * th - c1 * ph - y2 + c1 * p2,
        y1 + c2 * p1 - u[0],
        y1 - c2 * p1 - u[1],
        y2 + c2 * p2 - u[2],
        y2 - c2 * p2 - u[3],
    ]
}

/// δ and δ̇ of all elements.
#[inline]
fn deflections<const N: usize>(p: &VehicleParams, y: &[f64; N], u: &[f64; 4], ud: &[f64; 4]) -> ([f64; NE], [f64; NE]) {
    (deflect(p, &y[..NQ], u), deflect(p, &y[NQ..2 * NQ], ud))
}

/// Generalised forces −D_qᵀ F, written out column by column.
#[inline]
fn generalized_forces(p: &VehicleParams, f: &[f64; NE]) -> [f64; NQ] {
    let (a1, a2, c1, c2) = (p.a1_m, p.a2_m, p.c1_m, p.c2_m);
    [
        -(f[0] + f[1] + f[2] + f[3]),
        a1 * (f[0] + f[1]) - a2 * (f[2] + f[3]),
        -c1 * (f[0] - f[1] + f[2] - f[3]),
        f[0] + f[1] - f[4] - f[5],
        c1 * (f[0] - f[1]) - c2 * (f[4] - f[5]),
        f[2] + f[3] - f[6] - f[7],
        c1 * (f[2] - f[3]) - c2 * (f[6] - f[7]),
    ]
}

/// q̈ = M⁻¹ (−D_qᵀ F) from the generalised forces and the inverse masses:
/// the one expression of both the integrator's right-hand side and the
/// samples' accelerations.
#[inline]
fn qdd_of(p: &VehicleParams, minv: &[f64; NQ], f: &[f64; NE]) -> [f64; NQ] {
    let qf = generalized_forces(p, f);
    std::array::from_fn(|j| qf[j] * minv[j])
}

/// Number of acceleration output channels ([`floor_accelerations`]).
pub const NA: usize = 11;

/// The vertical accelerations a ride reports (m/s²), from q̈
/// ([`Vehicle::accelerations`]) and the geometry, in the order of the
/// channels `a_body_rear_mps2` … `a_body_front_right_mps2`
/// ([`crate::vehicle::channels`]):
///
/// ```text
/// [0..3]   car body on its centre line, a(x) = ÿ_C + x θ̈_C, at
///          x = −a₁ (rear, over bogie 1), x = 0 (centre), x = +a₂ (front, over bogie 2)
/// [3..5]   bogie 1 (rear) ÿ₁, bogie 2 (front) ÿ₂
/// [5..11]  the body's sides over the body–bogie spring seats, y = ±c₁:
///          rear left, rear right, centre left, centre right, front left,
///          front right, a(x) + c₁ φ̈_C on the left, a(x) − c₁ φ̈_C on the right
/// ```
///
/// Signs as docs/model.md §3: θ_C front up positive, so the front of the
/// body rises by +a₂ θ_C and the rear by −a₁ θ_C; φ_C left up positive, so
/// the left side (elements 1 and 3, the rails u_*_left) rises by +c₁ φ_C.
/// These are the accelerations of the upper points of elements 1–4 (the
/// δ table's y_C ∓ a θ_C ± c₁ φ_C) and of the centre line between them.
pub fn floor_accelerations(p: &VehicleParams, qdd: &[f64; NQ]) -> [f64; NA] {
    let (a1, a2, c1) = (p.a1_m, p.a2_m, p.c1_m);
    let (yc, th, ph) = (qdd[0], qdd[1], qdd[2]);
    let rear = yc - a1 * th;
    let centre = yc;
    let front = yc + a2 * th;
    let side = c1 * ph;
    [rear, centre, front, qdd[3], qdd[5], rear + side, rear - side, centre + side, centre - side, front + side, front - side]
}

/// One output sample of a ride.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Time (s).
    pub t: f64,
    /// q (m, rad).
    pub q: [f64; NQ],
    /// q̇ (m/s, rad/s).
    pub qd: [f64; NQ],
    /// q̈ (m/s², rad/s²) = M⁻¹ (−D_qᵀ F) at this state and time: the
    /// right-hand side the integrator uses, not a difference of q̇.
    pub qdd: [f64; NQ],
    /// The vertical accelerations of the car body's floor points and of
    /// the bogies (m/s²), [`floor_accelerations`] of [`Self::qdd`].
    pub accel: [f64; NA],
    /// Deflections δ (m).
    pub delta: [f64; NE],
    /// Forces F (N).
    pub force: [f64; NE],
    /// Internal states z (m; 0 for linear elements).
    pub z: [f64; NE],
    /// Hysteretic energy of each element since t = 0, ε = ∫ (1 − α) k z dδ
    /// (J), integrated when some element of the vehicle degrades (bwbn);
    /// 0 otherwise, and 0 for linear elements.
    pub eps: [f64; NE],
    /// Wheel inputs u (m), order [RL, RR, FL, FR].
    pub u: [f64; 4],
    /// Speed (m/s).
    pub v: f64,
    /// Distance travelled by the front wheelset (m).
    pub s: f64,
    /// Work done by the wheel inputs since t = 0 (J).
    pub work_in: f64,
    /// Energy dissipated since t = 0 (J).
    pub dissipated: f64,
    /// Change of the stored energy (kinetic plus elements') since t = 0 (J);
    /// work_in = dissipated + stored_change closes the balance.
    pub stored_change: f64,
}

/// How to integrate a ride.
#[derive(Debug, Clone, PartialEq)]
pub struct SimOptions {
    /// Adaptive Dormand–Prince (true) or fixed-step RK4 (false). Default true.
    pub adaptive: bool,
    /// Relative tolerance. Default 1e-5 (MATLAB ode45's default is 1e-3).
    pub rtol: f64,
    /// Absolute tolerance of displacements and z (m); velocities use
    /// 10 s⁻¹ times this, angles this / 1 m. Default 1e-7.
    pub atol_m: f64,
    /// Largest step of the adaptive method, and the step of RK4 (s).
    /// Default 0.02.
    pub h_max_s: f64,
    /// Absolute tolerance of the hysteretic states z as a multiple of
    /// `atol_m` (–). Default 1. The smooth laws spend most of their steps
    /// at z = 0, where |z|ⁿ has an unbounded derivative: 10 saves 28–37 %
    /// of a one-hour ride's steps at up to four times the error of σ
    /// against a tight reference (docs/decisions.md).
    pub atol_z_factor: f64,
    /// Output rate (Hz). Default 100.
    pub rate_hz: f64,
    /// Read the smooth laws' z (Bouc–Wen, Wang–Wen, generalised Bouc–Wen)
    /// off their tabulated master curves (true), or integrate it as a
    /// state like the other laws' (false; `atol_z_factor` applies).
    /// Default true: z is then exact to ~1e-10 of its saturation value at
    /// every stage, and the steps are the mechanical states' own
    /// (docs/decisions.md). Laws with a loading phase that does not
    /// saturate are always integrated.
    pub master_curves: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions { adaptive: true, rtol: 1e-5, atol_m: 1e-7, h_max_s: 0.02, atol_z_factor: 1.0, rate_hz: 100.0, master_curves: true }
    }
}

impl SimOptions {
    /// Check the settings; the error names the field.
    pub fn validate(&self) -> Result<()> {
        for (name, v) in [("rtol", self.rtol), ("atol_m", self.atol_m), ("h_max_s", self.h_max_s), ("atol_z_factor", self.atol_z_factor), ("rate_hz", self.rate_hz)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::param(name, v, "must be finite and > 0"));
            }
        }
        Ok(())
    }
}

/// What a ride cost.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SimSummary {
    /// Integrator counters.
    pub stats: Stats,
    /// Wall time (s).
    pub seconds: f64,
    /// Samples delivered.
    pub samples: u64,
}

/// How a ride has an element's z.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Hyst {
    /// None: a linear element (z = 0).
    None,
    /// Integrated as a state.
    State,
    /// Read off the master curves of `System::laws[i]`.
    Branch(usize),
}

/// How each element's z is had in a ride with options `opts`, and the
/// master curves of the distinct smooth laws read off them.
fn hysteresis_of(vehicle: &Vehicle, opts: &SimOptions) -> ([Hyst; NE], Vec<Branches>) {
    let mut laws: Vec<Branches> = Vec::new();
    let mut owner: Vec<usize> = Vec::new();
    let mut hyst = [Hyst::None; NE];
    for (i, e) in vehicle.elements.iter().enumerate() {
        if !e.has_state() {
            continue;
        }
        hyst[i] = Hyst::State;
        let Some(shape) = e.shape().filter(|_| opts.master_curves) else { continue };
        // elements of one law share its tables
        if let Some(k) = owner.iter().position(|&j| vehicle.elements[j] == *e) {
            hyst[i] = Hyst::Branch(k);
        } else if let Some(b) = Branches::new(shape, BRANCH_SCALE) {
            laws.push(b);
            owner.push(i);
            hyst[i] = Hyst::Branch(laws.len() - 1);
        }
    }
    (hyst, laws)
}

/// The deflection scale (m) of a ride's fallback sweeps (the tolerances of
/// states off the master curves, [`crate::hysteresis::master`]).
const BRANCH_SCALE: f64 = 0.05;

struct System<'a, E: Excitation> {
    v: &'a Vehicle,
    ex: &'a mut E,
    minv: [f64; NQ],
    mass: [f64; NQ],
    regime: [i8; NE],
    /// Each bwbn element's expansion point of its ε coefficients
    /// ([`crate::hysteresis::BoucWenBaberNoori::coefficients_near`]).
    anchors: [Anchor; NE],
    /// Each element's force coefficients (k_e, k_h, b), taken once.
    coef: [ForceCoefficients; NE],
    /// Each integrated element's exponent of |z|ⁿ in ż, if it has one.
    exponents: [Option<f64>; NE],
    /// How each element's z is had.
    hyst: [Hyst; NE],
    /// Some element's z is integrated.
    any_state: bool,
    /// Some integrated element switches regimes ([`Hysteresis::switches`]).
    switching: bool,
    /// The master curves of the smooth laws read off them.
    laws: Vec<Branches>,
    /// Where each element read off master curves is on them.
    branches: [Branch; NE],
    stored0: f64,
}

impl<E: Excitation> System<'_, E> {
    /// δ, δ̇, z, ż (when `rates`), F, u and u̇ at (t, y): an integrated z
    /// from the state, the others off their master curves from the step's
    /// start (0 for linear elements). F is formed before the integrated
    /// laws' ż, whose library calls it then overlaps.
    #[inline(always)]
    fn at<const N: usize>(&mut self, t: f64, y: &[f64; N], rates: bool) -> At {
        let (u, ud) = self.ex.inputs(t);
        let (d, dd) = deflections(&self.v.params, y, &u, &ud);
        if self.laws.is_empty() && N >= NS_PLAIN {
            // every z integrated (a linear element's slot stays 0)
            let z: [f64; NE] = std::array::from_fn(|i| y[IZ + i]);
            let f = std::array::from_fn(|i| self.coef[i].force(d[i], dd[i], z[i]));
            let zd = if rates { self.z_rates(y, &d, &dd) } else { [0.0; NE] };
            return At { d, dd, z, zd, f, u, ud };
        }
        let mut z = [0.0; NE];
        let mut slope = [0.0; NE];
        if N >= NS_PLAIN && self.any_state {
            for i in 0..NE {
                if self.hyst[i] == Hyst::State {
                    z[i] = y[IZ + i];
                }
            }
        }
        for i in 0..NE {
            if let Hyst::Branch(l) = self.hyst[i] {
                // a stage (rates) keeps what it finds for the step's commit; a sample does not
                (z[i], slope[i]) = self.laws[l].at(&mut self.branches[i], t, d[i], dd[i], rates);
            }
        }
        let f = std::array::from_fn(|i| self.coef[i].force(d[i], dd[i], z[i]));
        let mut zd = [0.0; NE];
        if rates {
            if N >= NS_PLAIN && self.any_state {
                zd = self.z_rates(y, &d, &dd);
            }
            for i in 0..NE {
                zd[i] = match self.hyst[i] {
                    Hyst::State => zd[i],
                    Hyst::Branch(_) => slope[i] * dd[i],
                    Hyst::None => 0.0,
                };
            }
        }
        At { d, dd, z, zd, f, u, ud }
    }

    /// ż of every integrated element at (y, δ, δ̇) in its frozen regime
    /// (the right-hand side needs them, a sample does not).
    ///
    /// The library calls (|z|ⁿ, bwbn's Gaussian) of all elements are made
    /// in a row, where they overlap, not one between each element's
    /// arithmetic, which stalls it: the same bits, the bw ride 6 % and the
    /// bwbn ride 7 % faster (docs/decisions.md).
    #[inline(always)]
    fn z_rates<const N: usize>(&mut self, y: &[f64; N], d: &[f64; NE], dd: &[f64; NE]) -> [f64; NE] {
        let els = &self.v.elements;
        let zn: [f64; NE] = std::array::from_fn(|i| self.exponents[i].map_or(0.0, |n| y[IZ + i].abs().powf(n)));
        if N != NS {
            return std::array::from_fn(|i| els[i].z_rate_in_pow(self.regime[i], d[i], dd[i], y[IZ + i], zn[i]));
        }
        let pinch: [Option<Pinch>; NE] = std::array::from_fn(|i| match &els[i] {
            Element::Bwbn(b) => Some(b.pinch_near(dd[i], y[IZ + i], y[IE + i], &mut self.anchors[i])),
            _ => None,
        });
        let gauss: [f64; NE] = std::array::from_fn(|i| pinch[i].and_then(|p| p.exponent).map_or(0.0, f64::exp));
        std::array::from_fn(|i| match (&els[i], &pinch[i]) {
            (Element::Bwbn(b), Some(p)) => b.z_rate_pinched(p, gauss[i], zn[i], y[IZ + i], dd[i]),
            (e, _) => e.z_rate_eps_pow(self.regime[i], d[i], dd[i], y[IZ + i], y[IE + i], zn[i]),
        })
    }

    fn stored<const N: usize>(&self, y: &[f64; N], d: &[f64; NE], z: &[f64; NE]) -> f64 {
        let mut e = 0.0;
        for j in 0..NQ {
            e += 0.5 * self.mass[j] * y[NQ + j] * y[NQ + j];
        }
        for i in 0..NE {
            e += self.coef[i].stored_energy(d[i], z[i]);
        }
        e
    }
}

/// The vehicle's state at one (t, y), as the right-hand side and the samples see it.
struct At {
    d: [f64; NE],
    dd: [f64; NE],
    z: [f64; NE],
    zd: [f64; NE],
    f: [f64; NE],
    u: [f64; 4],
    ud: [f64; 4],
}

impl<E: Excitation, const N: usize> Rhs<N> for System<'_, E> {
    fn eval(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        let At { d: _, dd, z, zd, f, u: _, ud } = self.at(t, y, true);
        dy[..NQ].copy_from_slice(&y[NQ..2 * NQ]);
        dy[NQ..2 * NQ].copy_from_slice(&qdd_of(&self.v.params, &self.minv, &f));
        let mut p_in = 0.0;
        let mut p_diss = 0.0;
        for i in 0..NE {
            if N >= NS_PLAIN {
                dy[IZ + i] = if self.hyst[i] == Hyst::State { zd[i] } else { 0.0 };
            }
            if N == NS {
                dy[IE + i] = self.coef[i].eps_rate(dd[i], z[i]);
            }
            p_diss += self.coef[i].dissipation_rate(dd[i], z[i], zd[i]);
            if i >= 4 {
                p_in -= f[i] * ud[i - 4];
            }
        }
        dy[iw(N)] = p_in;
        dy[iw(N) + 1] = p_diss;
    }
}

impl<E: Excitation, const N: usize> Switched<N> for System<'_, E> {
    fn guard_count(&self) -> usize {
        // none when no integrated element switches regimes: the driver then skips them
        if self.switching {
            NE
        } else {
            0
        }
    }
    fn guards(&mut self, t: f64, y: &[f64; N], out: &mut [f64]) {
        let (u, ud) = self.ex.inputs(t);
        let (d, dd) = deflections(&self.v.params, y, &u, &ud);
        for i in 0..NE {
            out[i] = if self.hyst[i] == Hyst::State { self.v.elements[i].guard(self.regime[i], d[i], dd[i], y[IZ + i]) } else { 1.0 };
        }
    }
    fn next_breakpoint(&mut self, t: f64) -> f64 {
        self.ex.next_breakpoint(t)
    }
    fn switch(&mut self, t: f64, y: &mut [f64; N], which: usize) {
        let (u, ud) = self.ex.inputs(t);
        let (d, dd) = deflections(&self.v.params, y, &u, &ud);
        let (r, z) = self.v.elements[which].switch(self.regime[which], d[which], dd[which], y[IZ + which]);
        self.regime[which] = r;
        y[IZ + which] = z;
    }
    fn rejected(&mut self) {
        for b in &mut self.branches {
            b.rejected();
        }
    }
    fn accepted(&mut self, t: f64, y: &[f64; N]) {
        if self.laws.is_empty() && !self.switching {
            return;
        }
        let (u, ud) = self.ex.inputs(t);
        let (d, dd) = deflections(&self.v.params, y, &u, &ud);
        if self.switching && N >= NS_PLAIN {
            // a regime left where ż is continuous is handed on here, not
            // located (Hysteresis::settle): the next step's ż is the
            // same at this state, so the step's last stage carries over
            for i in 0..NE {
                if self.hyst[i] == Hyst::State && self.regime[i] != 0 {
                    self.regime[i] = self.v.elements[i].settle(self.regime[i], d[i], dd[i], y[IZ + i]);
                }
            }
        }
        for i in 0..NE {
            if let Hyst::Branch(l) = self.hyst[i] {
                self.laws[l].commit(&mut self.branches[i], t, d[i], dd[i]);
            }
        }
    }
}

/// Ride the vehicle from rest (q = q̇ = z = 0) over `excitation` for
/// `duration` seconds, calling `observe` at the output rate (t = 0, 1/rate, …).
pub fn simulate<E: Excitation>(
    vehicle: &Vehicle,
    excitation: &mut E,
    duration: f64,
    opts: &SimOptions,
    observe: &mut dyn FnMut(&Sample),
) -> Result<SimSummary> {
    vehicle.validate()?;
    opts.validate()?;
    if !(duration.is_finite() && duration > 0.0) {
        return Err(Error::param("duration", duration, "must be finite and > 0"));
    }
    // ε joins the state only when some element's z depends on it: eight
    // more components cost a ride of the paper's laws about half again
    let (hyst, laws) = hysteresis_of(vehicle, opts);
    if vehicle.elements.iter().any(|e| e.degrades()) {
        ride::<E, NS>(vehicle, hyst, laws, excitation, duration, opts, observe)
    } else if hyst.contains(&Hyst::State) {
        ride::<E, NS_PLAIN>(vehicle, hyst, laws, excitation, duration, opts, observe)
    } else {
        ride::<E, NS_COMPACT>(vehicle, hyst, laws, excitation, duration, opts, observe)
    }
}

/// [`simulate`] with a state of `N` components ([`NS`], [`NS_PLAIN`] or
/// [`NS_COMPACT`]) and elements' z had as `hyst` says.
fn ride<E: Excitation, const N: usize>(
    vehicle: &Vehicle,
    hyst: [Hyst; NE],
    laws: Vec<Branches>,
    excitation: &mut E,
    duration: f64,
    opts: &SimOptions,
    observe: &mut dyn FnMut(&Sample),
) -> Result<SimSummary> {
    let t0 = Instant::now();
    let mass = vehicle.params.mass_diagonal();
    let mut sys = System {
        v: vehicle,
        ex: excitation,
        minv: mass.map(|m| 1.0 / m),
        mass,
        regime: [0; NE],
        anchors: [Anchor::default(); NE],
        coef: std::array::from_fn(|i| ForceCoefficients::of(&vehicle.elements[i])),
        exponents: std::array::from_fn(|i| if hyst[i] == Hyst::State { vehicle.elements[i].z_exponent() } else { None }),
        hyst,
        any_state: hyst.contains(&Hyst::State),
        switching: vehicle.elements.iter().zip(&hyst).any(|(e, h)| *h == Hyst::State && e.switches()),
        laws,
        branches: [Branch::default(); NE],
        stored0: 0.0,
    };
    let y0 = [0.0; N];
    {
        let (u, ud) = sys.ex.inputs(0.0);
        let (d, dd) = deflections(&sys.v.params, &y0, &u, &ud);
        for i in 0..NE {
            sys.regime[i] = vehicle.elements[i].regime(d[i], dd[i], 0.0);
            if let Hyst::Branch(l) = hyst[i] {
                sys.branches[i] = sys.laws[l].start(0.0, d[i], dd[i], 0.0);
            }
        }
        // at rest, but the rails under the wheels already deflect 5–8
        sys.stored0 = sys.stored(&y0, &d, &[0.0; NE]);
    }
    let n_out = (duration * opts.rate_hz).floor() as u64;
    let mut samples = 0u64;
    let dt_out = 1.0 / opts.rate_hz;
    let mut out_iter = (0..=n_out).map(|k| k as f64 * dt_out);
    let atol = {
        // displacements, angles (per metre of lever arm): atol_m; z:
        // atol_z_factor times it; velocities: 10 s⁻¹ times it
        let mut a = [opts.atol_m; N];
        for v in &mut a[NQ..2 * NQ] {
            *v = 10.0 * opts.atol_m;
        }
        // z: atol_z_factor times it where integrated; the slots of
        // elements without an integrated z (linear, or read off master
        // curves) are left out of the error norm (an infinite tolerance)
        if N >= NS_PLAIN {
            for i in 0..NE {
                a[IZ + i] = if hyst[i] == Hyst::State { opts.atol_z_factor * opts.atol_m } else { f64::INFINITY };
            }
        }
        // energies (J): controlled like the rest, so the balance closes
        a[iw(N)] = ENERGY_ATOL;
        a[iw(N) + 1] = ENERGY_ATOL;
        // ε: controlled where z depends on it; elsewhere a by-product left
        // out of the error norm (an infinite tolerance)
        if N == NS {
            for (i, e) in vehicle.elements.iter().enumerate() {
                a[IE + i] = if e.degrades() { ENERGY_ATOL } else { f64::INFINITY };
            }
        }
        a
    };
    let mut obs = |sys: &mut System<'_, E>, t: f64, y: &[f64; N]| {
        observe(&sample(sys, t, y));
        samples += 1;
    };
    let ride = if opts.adaptive {
        // a budget of 20 000 steps per simulated second (a smooth ride needs ~50)
        let max_steps = (20_000.0 * duration).max(1e6) as u64;
        let mut dp5 = DormandPrince5::new(opts.rtol, atol);
        let drive = DriverOptions::adaptive(opts.h_max_s, max_steps);
        integrate(&mut dp5, &mut sys, 0.0, y0, duration, &drive, &mut out_iter, &mut obs)
    } else {
        // the comparison method: steps of h_max_s landing on the samples,
        // switches where a step ends; the ride ends on its last sample
        let t_end = n_out as f64 * dt_out;
        integrate(&mut Rk4::new(), &mut sys, 0.0, y0, t_end, &DriverOptions::fixed(opts.h_max_s), &mut out_iter, &mut obs)
    };
    let (_, stats) = ride.map_err(|e| Error::NoConvergence { what: "vehicle integration".into(), detail: e })?;
    Ok(SimSummary { stats, seconds: t0.elapsed().as_secs_f64(), samples })
}

fn sample<E: Excitation, const N: usize>(sys: &mut System<'_, E>, t: f64, y: &[f64; N]) -> Sample {
    let At { d, dd: _, z, zd: _, f, u, ud: _ } = sys.at(t, y, false);
    let (v, s) = sys.ex.speed_distance(t);
    // the integrator's right-hand side at this state and time
    let qdd = qdd_of(&sys.v.params, &sys.minv, &f);
    let mut q = [0.0; NQ];
    let mut qd = [0.0; NQ];
    q.copy_from_slice(&y[..NQ]);
    qd.copy_from_slice(&y[NQ..2 * NQ]);
    let mut eps = [0.0; NE];
    if N == NS {
        eps.copy_from_slice(&y[IE..IE + NE]);
    }
    Sample {
        t,
        q,
        qd,
        qdd,
        accel: floor_accelerations(&sys.v.params, &qdd),
        delta: d,
        force: f,
        z,
        eps,
        u,
        v,
        s,
        work_in: y[iw(N)],
        dissipated: y[iw(N) + 1],
        stored_change: sys.stored(y, &d, &z) - sys.stored0,
    }
}
