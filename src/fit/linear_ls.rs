//! The linear part of an output-error fit: for a fixed shape, the force of
//! every law is linear in its coefficients,
//!
//! ```text
//! F = p₁ δ + p₂ z + p₃ δ̇,    p₁ = α k,  p₂ = (1 − α) k,  p₃ = b,
//! ```
//!
//! so the best coefficients solve the bound-constrained least-squares problem
//!
//! ```text
//! minimise ‖C p − F‖²   subject to p ≥ 0
//! ```
//!
//! (p ≥ 0 is exactly k > 0, α ∈ [0, 1], b ≥ 0). It is posed as the quadratic
//! program ½ pᵀ (CᵀC) p − (CᵀF)ᵀ p with the cone constraint −p + s = 0,
//! s ≥ 0, and solved by the interior-point solver Clarabel (Goulart & Chen,
//! arXiv:2405.12762, 2024). The columns are scaled to unit norm first, and
//! the interior-point answer is polished by solving the normal equations on
//! its inactive set (the coefficients it left clearly positive), so that the
//! outer search sees a cost that is exact to round-off.

use crate::error::{Error, Result};
use clarabel::algebra::CscMatrix;
use clarabel::solver::{DefaultSettings, DefaultSolver, IPSolver, SolverStatus, SupportedConeT};
use nalgebra::{DMatrix, DVector};

/// The solution of the constrained least-squares problem.
#[derive(Debug, Clone, PartialEq)]
pub struct LinearFit {
    /// Coefficients p (units of F over the units of each column), all ≥ 0.
    pub p: Vec<f64>,
    /// Residual sum of squares ‖C p − F‖² (N²).
    pub sse: f64,
}

/// Minimise ‖C p − y‖² over p ≥ 0, where `columns` are the columns of C.
/// A column of zeros gets p = 0.
pub fn nonnegative_least_squares(columns: &[&[f64]], y: &[f64]) -> Result<LinearFit> {
    let m = columns.len();
    let n = y.len();
    if columns.iter().any(|c| c.len() != n) {
        return Err(Error::Spec("least squares: columns and data differ in length".into()));
    }
    let norms: Vec<f64> = columns.iter().map(|c| c.iter().map(|x| x * x).sum::<f64>().sqrt()).collect();
    let yy: f64 = y.iter().map(|x| x * x).sum();
    let ynorm = yy.sqrt().max(f64::MIN_POSITIVE);
    // Gram matrix and right-hand side of the scaled problem
    let mut g = DMatrix::<f64>::zeros(m, m);
    let mut r = DVector::<f64>::zeros(m);
    for i in 0..m {
        if norms[i] == 0.0 {
            continue;
        }
        r[i] = dot(columns[i], y) / (norms[i] * ynorm);
        for j in i..m {
            if norms[j] == 0.0 {
                continue;
            }
            let v = dot(columns[i], columns[j]) / (norms[i] * norms[j]);
            g[(i, j)] = v;
            g[(j, i)] = v;
        }
    }
    for i in 0..m {
        if norms[i] == 0.0 {
            g[(i, i)] = 1.0; // decoupled; its p is forced to 0 below
        }
    }
    let mut ps = clarabel_qp(&g, &r)?;
    polish(&g, &r, &mut ps);
    for i in 0..m {
        if norms[i] == 0.0 {
            ps[i] = 0.0;
        }
    }
    let p: Vec<f64> = (0..m).map(|i| if norms[i] > 0.0 { ps[i] * ynorm / norms[i] } else { 0.0 }).collect();
    let sse = (0..n)
        .map(|k| {
            let f: f64 = (0..m).map(|i| p[i] * columns[i][k]).sum();
            (y[k] - f) * (y[k] - f)
        })
        .sum();
    Ok(LinearFit { p, sse })
}

/// A linear constraint a · x ≤ b (or = b).
#[derive(Debug, Clone, PartialEq)]
pub struct Constraint {
    /// Coefficients a.
    pub a: Vec<f64>,
    /// Right-hand side b.
    pub b: f64,
}

/// Minimise ‖C x − y‖² subject to `le` (a · x ≤ b) and `eq` (a · x = b),
/// for a small number of unknowns (the columns of C). The quadratic program
/// ½ xᵀ(CᵀC)x − (Cᵀy)ᵀx is solved by Clarabel, with the inequalities in the
/// non-negative cone and the equalities in the zero cone.
pub fn constrained_least_squares(columns: &[&[f64]], y: &[f64], le: &[Constraint], eq: &[Constraint]) -> Result<Vec<f64>> {
    let m = columns.len();
    if columns.iter().any(|c| c.len() != y.len()) || le.iter().chain(eq).any(|c| c.a.len() != m) {
        return Err(Error::Spec("constrained least squares: dimensions differ".into()));
    }
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..m {
        for i in 0..=j {
            rowval.push(i);
            nzval.push(dot(columns[i], columns[j]));
        }
        colptr.push(rowval.len());
    }
    let p_mat = CscMatrix::new(m, m, colptr, rowval, nzval);
    let q: Vec<f64> = columns.iter().map(|c| -dot(c, y)).collect();
    // rows: equalities first (zero cone), then inequalities (a·x + s = b, s ≥ 0)
    let rows: Vec<&Constraint> = eq.iter().chain(le).collect();
    let (mut cp, mut rv, mut nz) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..m {
        for (i, c) in rows.iter().enumerate() {
            if c.a[j] != 0.0 {
                rv.push(i);
                nz.push(c.a[j]);
            }
        }
        cp.push(rv.len());
    }
    let a_mat = CscMatrix::new(rows.len(), m, cp, rv, nz);
    let b: Vec<f64> = rows.iter().map(|c| c.b).collect();
    let mut cones = Vec::new();
    if !eq.is_empty() {
        cones.push(SupportedConeT::ZeroConeT(eq.len()));
    }
    if !le.is_empty() {
        cones.push(SupportedConeT::NonnegativeConeT(le.len()));
    }
    let settings = DefaultSettings { verbose: false, tol_gap_abs: 1e-12, tol_gap_rel: 1e-12, tol_feas: 1e-12, ..Default::default() };
    let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &b, &cones, settings)
        .map_err(|e| Error::NoConvergence { what: "least squares (clarabel setup)".into(), detail: format!("{e:?}") })?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.clone()),
        s => Err(Error::NoConvergence { what: "least squares (clarabel)".into(), detail: format!("status {s:?}") }),
    }
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Clarabel on ½ pᵀ G p − rᵀ p, p ≥ 0 (G is m × m, symmetric).
fn clarabel_qp(g: &DMatrix<f64>, r: &DVector<f64>) -> Result<Vec<f64>> {
    let m = g.nrows();
    // upper triangle of G in compressed-column form
    let (mut colptr, mut rowval, mut nzval) = (vec![0usize], Vec::new(), Vec::new());
    for j in 0..m {
        for i in 0..=j {
            rowval.push(i);
            nzval.push(g[(i, j)]);
        }
        colptr.push(rowval.len());
    }
    let p_mat = CscMatrix::new(m, m, colptr, rowval, nzval);
    let q: Vec<f64> = r.iter().map(|x| -x).collect();
    // −I p + s = 0, s ∈ ℝ₊ᵐ
    let a_mat = CscMatrix::new(m, m, (0..=m).collect(), (0..m).collect(), vec![-1.0; m]);
    let b = vec![0.0; m];
    let cones = [SupportedConeT::NonnegativeConeT(m)];
    let settings = DefaultSettings { verbose: false, tol_gap_abs: 1e-12, tol_gap_rel: 1e-12, tol_feas: 1e-12, ..Default::default() };
    let mut solver = DefaultSolver::new(&p_mat, &q, &a_mat, &b, &cones, settings)
        .map_err(|e| Error::NoConvergence { what: "least squares (clarabel setup)".into(), detail: format!("{e:?}") })?;
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => Ok(solver.solution.x.iter().map(|x| x.max(0.0)).collect()),
        s => Err(Error::NoConvergence { what: "least squares (clarabel)".into(), detail: format!("status {s:?}") }),
    }
}

/// Finish the interior point's answer exactly: starting from the set it left
/// clearly positive, solve the normal equations on a free set, drop a
/// coefficient that comes out negative, free a held one whose gradient says
/// the cost falls if it rises, until the Karush–Kuhn–Tucker conditions hold
/// (Lawson & Hanson, *Solving Least Squares Problems*, 1974, ch. 23). The
/// answer is then the exact minimiser on its active set, so it is a smooth
/// function of the data wherever that set does not change: an outer search
/// that differentiates the cost by finite differences sees no solver noise
/// (the interior point alone leaves ~1e-9 of it, where a coefficient's bound
/// is active). If no set passes within 4m rounds, the interior point's
/// answer is kept.
fn polish(g: &DMatrix<f64>, r: &DVector<f64>, p: &mut [f64]) {
    let m = p.len();
    let mut free: Vec<bool> = p.iter().map(|&v| v > 1e-9).collect();
    for _ in 0..4 * m {
        let Some(x) = solve_on(g, r, &free) else { return };
        // a free coefficient below 0: hold the most negative at 0
        if let Some(i) = (0..m).filter(|&i| free[i] && x[i] < 0.0).min_by(|&a, &b| x[a].total_cmp(&x[b])) {
            free[i] = false;
            continue;
        }
        // a held coefficient whose rise lowers the cost: free the steepest
        let w = r - g * DVector::from_column_slice(&x);
        let tol = 1e-12 * (1.0 + r.amax());
        if let Some(i) = (0..m).filter(|&i| !free[i] && w[i] > tol).max_by(|&a, &b| w[a].total_cmp(&w[b])) {
            free[i] = true;
            continue;
        }
        p.copy_from_slice(&x);
        return;
    }
}

/// The minimiser of ½ pᵀ G p − rᵀ p with the coefficients not `free` held
/// at 0 (Cholesky of G on the free set); None if that block is singular.
fn solve_on(g: &DMatrix<f64>, r: &DVector<f64>, free: &[bool]) -> Option<Vec<f64>> {
    let idx: Vec<usize> = (0..free.len()).filter(|&i| free[i]).collect();
    let mut x = vec![0.0; free.len()];
    if idx.is_empty() {
        return Some(x);
    }
    let gf = DMatrix::from_fn(idx.len(), idx.len(), |i, j| g[(idx[i], idx[j])]);
    let rf = DVector::from_fn(idx.len(), |i, _| r[idx[i]]);
    let sol = gf.cholesky()?.solve(&rf);
    for (k, &i) in idx.iter().enumerate() {
        x[i] = sol[k];
    }
    x.iter().all(|v| v.is_finite()).then_some(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_exact_coefficients_of_consistent_data() {
        let a: Vec<f64> = (0..50).map(|i| (i as f64 * 0.3).sin() * 1e-3).collect();
        let b: Vec<f64> = (0..50).map(|i| (i as f64 * 0.17).cos() * 2e-3).collect();
        let y: Vec<f64> = a.iter().zip(&b).map(|(a, b)| 1.2e5 * a + 3.4e4 * b).collect();
        let fit = nonnegative_least_squares(&[&a, &b], &y).unwrap();
        // consistent data: the polish reaches round-off (relative 1e-9 is
        // far above it and far below any physical meaning)
        assert!((fit.p[0] - 1.2e5).abs() < 1e-9 * 1.2e5, "{:?}", fit.p);
        assert!((fit.p[1] - 3.4e4).abs() < 1e-9 * 3.4e4, "{:?}", fit.p);
        assert!(fit.sse < 1e-18 * y.iter().map(|v| v * v).sum::<f64>());
    }

    #[test]
    fn active_bound_matches_the_one_dimensional_answer() {
        // y = 2a − b: the unconstrained fit wants p₂ = −1; with p ≥ 0 the
        // answer is p₂ = 0 and p₁ = the 1-D least squares aᵀy / aᵀa
        let a: Vec<f64> = (0..40).map(|i| 1.0 + (i as f64 * 0.5).sin()).collect();
        let b: Vec<f64> = (0..40).map(|i| (i as f64 * 0.9).cos()).collect();
        let y: Vec<f64> = a.iter().zip(&b).map(|(a, b)| 2.0 * a - b).collect();
        let fit = nonnegative_least_squares(&[&a, &b], &y).unwrap();
        let p1 = dot(&a, &y) / dot(&a, &a);
        assert!(fit.p[1].abs() < 1e-9, "{:?}", fit.p);
        assert!((fit.p[0] - p1).abs() < 1e-7 * p1, "{:?} vs {p1}", fit.p);
        // and no feasible point does better (spot checks around it)
        for (d0, d1) in [(1e-3, 0.0), (-1e-3, 0.0), (0.0, 1e-3)] {
            let q = [fit.p[0] + d0, fit.p[1] + d1];
            let sse: f64 = (0..40).map(|k| (y[k] - q[0] * a[k] - q[1] * b[k]).powi(2)).sum();
            assert!(sse >= fit.sse);
        }
    }

    #[test]
    fn a_held_bound_leaves_no_solver_noise() {
        // as above, with y moved by 1e-7 of itself in 20 steps: with p₂ held
        // at 0 the answer is the closed form aᵀy / aᵀa exactly, so it must
        // agree with it to round-off (1e-14 relative: 40-term dot products)
        // at every step; the interior point alone leaves ~1e-9 here, which
        // the outer search's finite differences would read as slope
        let a: Vec<f64> = (0..40).map(|i| 1.0 + (i as f64 * 0.5).sin()).collect();
        let b: Vec<f64> = (0..40).map(|i| (i as f64 * 0.9).cos()).collect();
        for s in 0..20 {
            let y: Vec<f64> = a.iter().zip(&b).map(|(a, b)| (2.0 * a - b) * (1.0 + 5e-9 * s as f64)).collect();
            let fit = nonnegative_least_squares(&[&a, &b], &y).unwrap();
            let p1 = dot(&a, &y) / dot(&a, &a);
            assert_eq!(fit.p[1], 0.0, "{:?}", fit.p);
            assert!((fit.p[0] - p1).abs() < 1e-14 * p1, "step {s}: {:?} vs {p1}", fit.p);
        }
    }

    #[test]
    fn constrained_fit_lands_on_the_active_constraint() {
        // y = 3a + 2b, but x₁ + x₂ ≤ 4: the answer is the projection onto
        // the line x₁ + x₂ = 4 in the metric of CᵀC; with orthonormal-ish
        // columns of equal norm that is (3 − 1/2, 2 − 1/2)
        let n = 400;
        let a: Vec<f64> = (0..n).map(|i| (2.0 * std::f64::consts::PI * i as f64 / n as f64).sin()).collect();
        let b: Vec<f64> = (0..n).map(|i| (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos()).collect();
        let y: Vec<f64> = a.iter().zip(&b).map(|(a, b)| 3.0 * a + 2.0 * b).collect();
        let le = [Constraint { a: vec![1.0, 1.0], b: 4.0 }];
        let x = constrained_least_squares(&[&a, &b], &y, &le, &[]).unwrap();
        // sin and cos over whole periods are orthogonal with equal norms:
        // the exact answer is (2.5, 1.5); interior point to ~1e-8
        assert!((x[0] - 2.5).abs() < 1e-6 && (x[1] - 1.5).abs() < 1e-6, "{x:?}");
        // an equality pins x₂
        let eq = [Constraint { a: vec![0.0, 1.0], b: 0.5 }];
        let x = constrained_least_squares(&[&a, &b], &y, &[], &eq).unwrap();
        assert!((x[0] - 3.0).abs() < 1e-6 && (x[1] - 0.5).abs() < 1e-9, "{x:?}");
    }

    #[test]
    fn zero_column_gets_zero_coefficient() {
        let a: Vec<f64> = (0..30).map(|i| i as f64).collect();
        let z = vec![0.0; 30];
        let y: Vec<f64> = a.iter().map(|a| 3.0 * a).collect();
        let fit = nonnegative_least_squares(&[&a, &z], &y).unwrap();
        assert_eq!(fit.p[1], 0.0);
        assert!((fit.p[0] - 3.0).abs() < 1e-9);
    }
}
