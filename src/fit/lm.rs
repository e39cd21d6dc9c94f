//! Levenberg–Marquardt polish of a least-squares problem posed on the unit
//! cube, with the `levenberg-marquardt` crate (a port of MINPACK's `lmder`;
//! J. J. Moré, "The Levenberg–Marquardt algorithm: implementation and
//! theory", Lecture Notes in Mathematics 630, 1978).
//!
//! The problem's cost is Σᵢ rᵢ(u)² for a residual vector r of fixed length.
//! LM has no bounds, so, as for Nelder–Mead in [`super`], it works on
//! v ∈ ℝᵈ with u = 1/(1 + e^(−v)). The Jacobian ∂r/∂v is formed by forward
//! differences with step 10⁻⁶ max(1, |vⱼ|) ([`LmOptions::fd_step`]), its columns in parallel (each
//! column is computed alone, so the result does not depend on the thread
//! count). Where the problem is inadmissible the residual is a constant
//! vector whose squared norm exceeds every admissible cost, so LM rejects
//! the step and shortens its trust region.

use super::{logistic, logit, BoxProblem, FitResult};
use levenberg_marquardt::{LeastSquaresProblem, LevenbergMarquardt};
use nalgebra::{DMatrix, DVector, Dyn, Owned};
use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// A least-squares problem: the cost of [`BoxProblem::cost`] equals the sum
/// of squares of [`ResidualProblem::residuals`].
pub trait ResidualProblem: BoxProblem {
    /// The residual vector at u ∈ [0, 1]ᵈ, always of the same length; None
    /// where the model is inadmissible.
    fn residuals(&self, u: &[f64]) -> Option<Vec<f64>>;
}

/// Settings of the polish.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LmOptions {
    /// Relative reduction of the cost below which LM stops (MINPACK's ftol).
    /// Default 1e-10.
    pub ftol: f64,
    /// Relative step below which LM stops (xtol). Default 1e-10.
    pub xtol: f64,
    /// Residual evaluations allowed, as a multiple of (d + 1) (MINPACK's
    /// patience). Default 60.
    pub patience: usize,
    /// Forward-difference step of the Jacobian, relative to max(1, |vⱼ|).
    /// Default 1e-6; a residual with numerical noise of relative size ε
    /// (an adaptive integrator's) wants a step well above ε.
    pub fd_step: f64,
    /// When set, the polish stops where it has spent the leash's
    /// evaluations and its cost is still above the leash's bound (a start
    /// of a multi-start search left behind by the starts before it).
    /// Default None.
    pub leash: Option<Leash>,
}

impl Default for LmOptions {
    fn default() -> Self {
        LmOptions { ftol: 1e-10, xtol: 1e-10, patience: 60, fd_step: 1e-6, leash: None }
    }
}

/// A bound on a polish that is not going anywhere: once it has spent
/// `after` residual evaluations (Jacobian columns included, as counted in
/// [`polish`]'s `count`), it stops at
/// the next Jacobian whose cost is still above `above`. Its termination
/// reads "left behind", and it is not converged.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Leash {
    /// Residual evaluations before the bound applies.
    pub after: u64,
    /// The cost (as [`BoxProblem::cost`]) above which the polish stops.
    pub above: f64,
}

struct Adapter<'a, P: ResidualProblem> {
    p: &'a P,
    fd_step: f64,
    v: DVector<f64>,
    r: DVector<f64>,
    penalty: f64,
    count: &'a AtomicU64,
    leash: Option<Leash>,
    /// Set when the leash stopped the polish.
    held: AtomicBool,
}

impl<P: ResidualProblem> Adapter<'_, P> {
    fn eval(&self, v: &[f64]) -> DVector<f64> {
        self.count.fetch_add(1, Ordering::Relaxed);
        match self.p.residuals(&logistic(v)) {
            Some(r) if r.len() == self.r.len() && r.iter().all(|x| x.is_finite()) => DVector::from_vec(r),
            _ => DVector::from_element(self.r.len(), self.penalty),
        }
    }
}

impl<P: ResidualProblem> LeastSquaresProblem<f64, Dyn, Dyn> for Adapter<'_, P> {
    type ResidualStorage = Owned<f64, Dyn>;
    type JacobianStorage = Owned<f64, Dyn, Dyn>;
    type ParameterStorage = Owned<f64, Dyn>;

    fn set_params(&mut self, v: &DVector<f64>) {
        self.v.copy_from(v);
        self.r = self.eval(v.as_slice());
    }
    fn params(&self) -> DVector<f64> {
        self.v.clone()
    }
    fn residuals(&self) -> Option<DVector<f64>> {
        Some(self.r.clone())
    }
    fn jacobian(&self) -> Option<DMatrix<f64>> {
        // a Jacobian refused ends the minimisation where it stands
        if let Some(l) = self.leash {
            if self.count.load(Ordering::Relaxed) >= l.after && self.r.norm_squared() > l.above {
                self.held.store(true, Ordering::Relaxed);
                return None;
            }
        }
        let d = self.v.len();
        let cols: Vec<DVector<f64>> = (0..d)
            .into_par_iter()
            .map(|j| {
                let mut v = self.v.as_slice().to_vec();
                let h = self.fd_step * v[j].abs().max(1.0);
                v[j] += h;
                (self.eval(&v) - &self.r) / h
            })
            .collect();
        Some(DMatrix::from_columns(&cols))
    }
}

/// Polish `u0` with Levenberg–Marquardt; the evaluations are counted in
/// `count`. `converged` is MINPACK's own verdict (ftol, xtol or gtol met).
pub fn polish<P: ResidualProblem>(p: &P, u0: &[f64], opts: &LmOptions, count: &AtomicU64) -> FitResult {
    let start_cost = p.cost(u0);
    // an inadmissible start has no residuals, and so no length or slope to
    // descend along: it is returned as it is (a search's other starts go on)
    let Some(r0) = p.residuals(u0).filter(|r| !r.is_empty()) else {
        return FitResult { u: u0.to_vec(), cost: start_cost, evaluations: 0, converged: false, termination: "inadmissible start".into() };
    };
    let m = r0.len();
    // a constant residual worth 10× the start (and at least 4, above any
    // normalised admissible cost of the problems here)
    let penalty = (10.0 * start_cost.max(0.4) / m as f64).sqrt();
    let v0 = DVector::from_vec(logit(u0));
    let mut a = Adapter { p, fd_step: opts.fd_step, v: v0.clone(), r: DVector::zeros(m), penalty, count, leash: opts.leash, held: AtomicBool::new(false) };
    a.set_params(&v0);
    let lm = LevenbergMarquardt::new().with_ftol(opts.ftol).with_xtol(opts.xtol).with_patience(opts.patience);
    let (a, report) = lm.minimize(a);
    let u = logistic(a.v.as_slice());
    let cost = a.r.norm_squared();
    let held = a.held.load(Ordering::Relaxed);
    let converged = report.termination.was_successful() && !held;
    let termination = match opts.leash {
        Some(l) if held => format!("left behind: cost {cost:.6e} above {:.6e} after {} evaluations", l.above, count.load(Ordering::Relaxed)),
        _ => format!("{:?}", report.termination),
    };
    if cost <= start_cost || !start_cost.is_finite() {
        FitResult { u, cost, evaluations: 0, converged, termination }
    } else {
        FitResult { u: u0.to_vec(), cost: start_cost, evaluations: 0, converged, termination }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rosenbrock's valley as residuals (10(u₂ − u₁²), 1 − u₁) on [−2, 2]²
    /// mapped to the cube; minimum 0 at (1, 1).
    struct Rosen;
    fn xy(u: &[f64]) -> (f64, f64) {
        (4.0 * u[0] - 2.0, 4.0 * u[1] - 2.0)
    }
    impl BoxProblem for Rosen {
        fn dim(&self) -> usize {
            2
        }
        fn cost(&self, u: &[f64]) -> f64 {
            self.residuals(u).unwrap().iter().map(|r| r * r).sum()
        }
        fn start(&self) -> Vec<f64> {
            vec![0.2, 0.6]
        }
    }
    impl ResidualProblem for Rosen {
        fn residuals(&self, u: &[f64]) -> Option<Vec<f64>> {
            let (x, y) = xy(u);
            Some(vec![10.0 * (y - x * x), 1.0 - x])
        }
    }

    #[test]
    fn polish_finds_the_rosenbrock_minimum() {
        let count = AtomicU64::new(0);
        let r = polish(&Rosen, &Rosen.start(), &LmOptions::default(), &count);
        let (x, y) = xy(&r.u);
        // the minimum is a zero residual; LM converges quadratically there,
        // so 1e-8 is far above its round-off and far below any false stop
        assert!((x - 1.0).abs() < 1e-8 && (y - 1.0).abs() < 1e-8, "{x} {y} {}", r.termination);
        assert!(r.cost < 1e-16);
        assert!(count.load(Ordering::Relaxed) > 0);
    }

    #[test]
    fn a_leash_stops_a_polish_still_above_its_bound() {
        // Rosenbrock's valley takes LM dozens of evaluations; a leash of 5
        // evaluations whose bound lies below every cost stops it at the
        // first Jacobian after them, better than its start and not
        // converged. A bound above every cost never applies: the same bits
        // as no leash at all
        let free = polish(&Rosen, &Rosen.start(), &LmOptions::default(), &AtomicU64::new(0));
        let count = AtomicU64::new(0);
        let held = LmOptions { leash: Some(Leash { after: 5, above: 1e-30 }), ..LmOptions::default() };
        let r = polish(&Rosen, &Rosen.start(), &held, &count);
        let n = count.load(Ordering::Relaxed);
        assert!(r.termination.starts_with("left behind"), "{}", r.termination);
        assert!(!r.converged && r.cost <= Rosen.cost(&Rosen.start()) && r.cost > free.cost);
        // stopped at the first Jacobian after 5 evaluations: one step and
        // its two Jacobian columns at most beyond them
        assert!((5..=5 + 2 + 2).contains(&n), "{n} evaluations");
        let loose = LmOptions { leash: Some(Leash { after: 5, above: 1e9 }), ..LmOptions::default() };
        let same = polish(&Rosen, &Rosen.start(), &loose, &AtomicU64::new(0));
        assert_eq!((same.u, same.cost, same.termination), (free.u, free.cost, free.termination));
    }

    #[test]
    fn polish_never_returns_worse_than_its_start() {
        struct Cliff;
        impl BoxProblem for Cliff {
            fn dim(&self) -> usize {
                1
            }
            fn cost(&self, u: &[f64]) -> f64 {
                self.residuals(u).map_or(4.0, |r| r[0] * r[0])
            }
            fn start(&self) -> Vec<f64> {
                vec![0.5]
            }
        }
        impl ResidualProblem for Cliff {
            // admissible only below u = 0.6, minimum beyond it
            fn residuals(&self, u: &[f64]) -> Option<Vec<f64>> {
                (u[0] < 0.6).then(|| vec![0.9 - u[0]])
            }
        }
        let count = AtomicU64::new(0);
        let r = polish(&Cliff, &[0.5], &LmOptions::default(), &count);
        assert!(r.cost <= Cliff.cost(&[0.5]));
        assert!(r.u[0] < 0.6);
    }

    #[test]
    fn an_inadmissible_start_comes_back_as_it_is() {
        // three residuals where admissible (u < 0.6): from u = 0.7 there is
        // no residual vector to size the Jacobian by; the start comes back,
        // not converged (this panicked in nalgebra before, on a bwbn record
        // fit whose warm start fell outside the law's admissible shapes)
        struct Three;
        impl BoxProblem for Three {
            fn dim(&self) -> usize {
                1
            }
            fn cost(&self, u: &[f64]) -> f64 {
                self.residuals(u).map_or(4.0, |r| r.iter().map(|x| x * x).sum())
            }
            fn start(&self) -> Vec<f64> {
                vec![0.7]
            }
        }
        impl ResidualProblem for Three {
            fn residuals(&self, u: &[f64]) -> Option<Vec<f64>> {
                (u[0] < 0.6).then(|| vec![0.5 - u[0], 0.1, 0.2 * u[0]])
            }
        }
        let count = AtomicU64::new(0);
        let r = polish(&Three, &[0.7], &LmOptions::default(), &count);
        assert_eq!((r.u, r.cost, r.converged), (vec![0.7], 4.0, false));
        assert_eq!(r.termination, "inadmissible start");
        // from an admissible start it descends
        assert!(polish(&Three, &[0.3], &LmOptions::default(), &count).cost < Three.cost(&[0.3]));
    }
}
