//! Solver choice over argmin's executor: Nelder–Mead, particle swarm, or the
//! swarm followed by a Nelder–Mead polish.
//!
//! Problems are posed on the unit cube u ∈ [0, 1]ᵈ ([`BoxProblem`]); the
//! mapping from u to physical parameters (linear or logarithmic within the
//! bounds) belongs to the problem. The adapters here turn a box problem into
//! argmin cost functions:
//!
//! * particle swarm works on u directly (argmin clamps positions to the box);
//! * Nelder–Mead has no bounds, so it works on v ∈ ℝᵈ with u = 1/(1 + e^(−v))
//!   (logistic), which keeps every vertex inside the box without penalty
//!   cliffs.
//!
//! Reproducibility: the swarm's generator is `StdRng::seed_from_u64(seed)`;
//! argmin evaluates a swarm in parallel (rayon) but the results are combined
//! in particle order, so the outcome does not depend on the thread count.
//!
//! [`linear_ls`] solves the constrained linear least squares (Clarabel) that
//! the separable fits of calibration and identification solve inside every
//! cost evaluation.
//!
//! The global search that every fit of hysfit uses is [`multistart()`]: a
//! space-filling design, several starts each polished locally (Nelder–Mead,
//! or Levenberg–Marquardt for least-squares problems, [`lm`]), and a stop
//! once enough starts agree on the best cost.
//!
//! References: J. A. Nelder, R. Mead, Comput. J. 7 (1965) 308–313;
//! J. Kennedy, R. Eberhart, Proc. ICNN'95, 1942–1948.

pub mod linear_ls;
pub mod lm;
pub mod multistart;

pub use lm::{Leash, LmOptions, ResidualProblem};
pub use multistart::{agreeing, multistart, trusted, LeashRule, MultiStartOptions, MultiStartResult};

use crate::error::{Error, Result};
use argmin::core::{CostFunction, Executor, State, TerminationReason, TerminationStatus};
use argmin::solver::neldermead::NelderMead;
use argmin::solver::particleswarm::{Particle, ParticleSwarm};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};
use std::fmt;
use std::str::FromStr;
use std::sync::atomic::{AtomicU64, Ordering};

/// A minimisation problem on the unit cube.
pub trait BoxProblem: Sync {
    /// Number of free parameters.
    fn dim(&self) -> usize;
    /// The cost at u ∈ [0, 1]ᵈ; must be finite (return a penalty where the
    /// model is inadmissible).
    fn cost(&self, u: &[f64]) -> f64;
    /// The starting point in u.
    fn start(&self) -> Vec<f64>;
}

/// Which optimiser.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum Solver {
    /// Nelder–Mead from the configured start.
    #[serde(rename = "nelder-mead")]
    NelderMead,
    /// Particle swarm only.
    #[serde(rename = "pso")]
    Pso,
    /// Particle swarm, then a Nelder–Mead polish from its best point.
    #[serde(rename = "pso+nm")]
    PsoNm,
    /// Levenberg–Marquardt on the residual vector (least-squares problems
    /// only, [`ResidualProblem`]).
    #[serde(rename = "lm")]
    Lm,
}

impl Solver {
    /// Name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Solver::NelderMead => "nelder-mead",
            Solver::Pso => "pso",
            Solver::PsoNm => "pso+nm",
            Solver::Lm => "lm",
        }
    }
}

impl fmt::Display for Solver {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Solver {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "nelder-mead" | "nm" => Ok(Solver::NelderMead),
            "pso" => Ok(Solver::Pso),
            "pso+nm" => Ok(Solver::PsoNm),
            "lm" => Ok(Solver::Lm),
            _ => Err(Error::Spec(format!("unknown solver `{s}`: expected nelder-mead, pso, pso+nm or lm"))),
        }
    }
}

/// Solver settings. Defaults: 32 particles × 40 iterations, Nelder–Mead up
/// to 4000 iterations with cost standard-deviation tolerance 1e-13, one
/// restart.
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Which optimiser. Default [`Solver::PsoNm`].
    pub solver: Solver,
    /// Seed of the swarm's generator. Default 2026.
    pub seed: u64,
    /// Swarm size (≥ 2). Default 32.
    pub particles: usize,
    /// Swarm iterations. Default 40.
    pub pso_iterations: u64,
    /// Nelder–Mead iteration limit per run. Default 4000.
    pub nm_max_iterations: u64,
    /// Nelder–Mead stops when the standard deviation of the simplex costs
    /// falls below this. Default 1e-13.
    pub nm_sd_tolerance: f64,
    /// Nelder–Mead restarts from its own result (guards against a collapsed
    /// simplex). Default 1.
    pub nm_restarts: usize,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            solver: Solver::PsoNm,
            seed: 2026,
            particles: 32,
            pso_iterations: 40,
            nm_max_iterations: 4000,
            nm_sd_tolerance: 1e-13,
            nm_restarts: 1,
        }
    }
}

impl FitOptions {
    /// Check the settings; the error names the bad one.
    pub fn validate(&self) -> Result<()> {
        if self.particles < 2 {
            return Err(Error::param("pso_particles", self.particles as f64, "must be >= 2"));
        }
        if self.nm_max_iterations == 0 {
            return Err(Error::param("nm_max_iterations", 0.0, "must be >= 1"));
        }
        if !(self.nm_sd_tolerance >= 0.0) {
            return Err(Error::param("nm_sd_tolerance", self.nm_sd_tolerance, "must be >= 0"));
        }
        Ok(())
    }
}

/// What a minimisation found.
#[derive(Debug, Clone, PartialEq)]
pub struct FitResult {
    /// Best point in u ∈ [0, 1]ᵈ.
    pub u: Vec<f64>,
    /// Its cost.
    pub cost: f64,
    /// Cost evaluations, all stages.
    pub evaluations: u64,
    /// Whether the final stage met its tolerance (the swarm alone always
    /// runs its iterations and counts as converged).
    pub converged: bool,
    /// The final stage's termination reason, in words.
    pub termination: String,
}

struct Counted<'a, P: BoxProblem> {
    p: &'a P,
    count: &'a AtomicU64,
}

impl<P: BoxProblem> Counted<'_, P> {
    fn eval(&self, u: &[f64]) -> f64 {
        self.count.fetch_add(1, Ordering::Relaxed);
        let c = self.p.cost(u);
        if c.is_finite() {
            c
        } else {
            f64::MAX
        }
    }
}

/// The swarm's view: parameters are u itself.
struct CubeCost<'a, P: BoxProblem>(Counted<'a, P>);

impl<P: BoxProblem> CostFunction for CubeCost<'_, P> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, u: &Self::Param) -> std::result::Result<f64, argmin::core::Error> {
        Ok(self.0.eval(u))
    }
}

/// Nelder–Mead's view: v ∈ ℝᵈ, u = logistic(v).
struct LogitCost<'a, P: BoxProblem>(Counted<'a, P>);

pub(crate) fn logistic(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| 1.0 / (1.0 + (-x).exp())).collect()
}

pub(crate) fn logit(u: &[f64]) -> Vec<f64> {
    u.iter().map(|&x| {
        let x = x.clamp(1e-9, 1.0 - 1e-9);
        (x / (1.0 - x)).ln()
    })
    .collect()
}

impl<P: BoxProblem> CostFunction for LogitCost<'_, P> {
    type Param = Vec<f64>;
    type Output = f64;
    fn cost(&self, v: &Self::Param) -> std::result::Result<f64, argmin::core::Error> {
        Ok(self.0.eval(&logistic(v)))
    }
}

fn argmin_err(e: argmin::core::Error) -> Error {
    Error::NoConvergence { what: "optimiser".into(), detail: e.to_string() }
}

fn reason(status: &TerminationStatus) -> (bool, String) {
    match status {
        TerminationStatus::Terminated(TerminationReason::SolverConverged) => (true, "converged".into()),
        TerminationStatus::Terminated(TerminationReason::TargetCostReached) => (true, "target cost reached".into()),
        TerminationStatus::Terminated(r) => (false, r.text().to_string()),
        TerminationStatus::NotTerminated => (false, "not terminated".into()),
    }
}

/// Nelder–Mead from `u0`; returns (u, cost, converged, reason).
fn nelder_mead<P: BoxProblem>(p: &P, u0: &[f64], opts: &FitOptions, count: &AtomicU64) -> Result<(Vec<f64>, f64, bool, String)> {
    let mut u = u0.to_vec();
    let mut out = (u.clone(), f64::INFINITY, false, String::new());
    for _run in 0..=opts.nm_restarts {
        let v0 = logit(&u);
        // initial simplex: a step of about 0.1 in u along each axis
        let mut simplex = vec![v0.clone()];
        for i in 0..v0.len() {
            let ui = u[i].clamp(1e-9, 1.0 - 1e-9);
            let step = (0.1 / (ui * (1.0 - ui))).clamp(0.25, 4.0);
            let mut v = v0.clone();
            v[i] += if ui > 0.5 { -step } else { step };
            simplex.push(v);
        }
        let solver = NelderMead::new(simplex).with_sd_tolerance(opts.nm_sd_tolerance).map_err(argmin_err)?;
        let res = Executor::new(LogitCost(Counted { p, count }), solver)
            .configure(|s| s.max_iters(opts.nm_max_iterations))
            .run()
            .map_err(argmin_err)?;
        let st = res.state();
        let best = st.get_best_param().cloned().unwrap_or(v0);
        let cost = st.get_best_cost();
        let (conv, why) = reason(st.get_termination_status());
        if cost <= out.1 {
            u = logistic(&best);
            out = (u.clone(), cost, conv, why);
        } else {
            out.2 = conv;
            out.3 = why;
        }
    }
    Ok(out)
}

/// Nelder–Mead (with the restarts of `opts`) from `u0`, on its own.
pub fn nelder_mead_from<P: BoxProblem>(p: &P, u0: &[f64], opts: &FitOptions) -> Result<FitResult> {
    opts.validate()?;
    let count = AtomicU64::new(0);
    let (u, cost, converged, termination) = nelder_mead(p, u0, opts, &count)?;
    Ok(FitResult { u, cost, evaluations: count.load(Ordering::Relaxed), converged, termination })
}

/// Levenberg–Marquardt from `u0`, on its own.
pub fn levenberg_marquardt_from<P: ResidualProblem>(p: &P, u0: &[f64], opts: &LmOptions) -> FitResult {
    let count = AtomicU64::new(0);
    let mut r = lm::polish(p, u0, opts, &count);
    r.evaluations = count.load(Ordering::Relaxed);
    r
}

/// The local stage of a multi-start search from `u0`, by `opts.solver`:
/// Levenberg–Marquardt, Nelder–Mead, or a swarm (seeded, with `u0` as one
/// particle) with or without a Nelder–Mead polish.
pub fn local_search<P: ResidualProblem>(p: &P, u0: &[f64], opts: &FitOptions, lm: &LmOptions) -> Result<FitResult> {
    match opts.solver {
        Solver::Lm => Ok(levenberg_marquardt_from(p, u0, lm)),
        Solver::NelderMead => nelder_mead_from(p, u0, opts),
        Solver::Pso | Solver::PsoNm => minimize_from(p, u0, opts),
    }
}

/// Minimise `p` with the chosen solver from its own start
/// ([`Solver::Lm`] needs a [`ResidualProblem`]: use [`local_search`]; here
/// it falls back to Nelder–Mead).
pub fn minimize<P: BoxProblem>(p: &P, opts: &FitOptions) -> Result<FitResult> {
    minimize_from(p, &p.start(), opts)
}

/// [`minimize`] from `start` instead of the problem's own start.
pub fn minimize_from<P: BoxProblem>(p: &P, start: &[f64], opts: &FitOptions) -> Result<FitResult> {
    opts.validate()?;
    let count = AtomicU64::new(0);
    let start = start.to_vec();
    let (u, cost, converged, termination) = match opts.solver {
        Solver::NelderMead | Solver::Lm => nelder_mead(p, &start, opts, &count)?,
        Solver::Pso | Solver::PsoNm => {
            let d = p.dim();
            let counted = Counted { p, count: &count };
            // initial swarm: the configured start plus seeded random points
            let mut rng = StdRng::seed_from_u64(opts.seed);
            let mut particles = Vec::with_capacity(opts.particles);
            for i in 0..opts.particles {
                let pos: Vec<f64> = if i == 0 { start.clone() } else { (0..d).map(|_| rng.random::<f64>()).collect() };
                let vel: Vec<f64> = (0..d).map(|_| rng.random_range(-1.0..1.0)).collect();
                let c = counted.eval(&pos);
                particles.push(Particle::new(pos, c, vel));
            }
            let solver = ParticleSwarm::new((vec![0.0; d], vec![1.0; d]), opts.particles)
                .with_rng_generator(StdRng::seed_from_u64(opts.seed.wrapping_add(1)));
            let res = Executor::new(CubeCost(counted), solver)
                .configure(|s| s.population(particles).max_iters(opts.pso_iterations))
                .run()
                .map_err(argmin_err)?;
            let st = res.state();
            let best = st.get_best_param().map(|b| b.position.clone()).unwrap_or(start.clone());
            let cost = st.get_best_cost();
            if opts.solver == Solver::Pso {
                (best, cost, true, "swarm iterations done".into())
            } else {
                nelder_mead(p, &best, opts, &count)?
            }
        }
    };
    Ok(FitResult { u, cost, evaluations: count.load(Ordering::Relaxed), converged, termination })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Shifted quadratic bowl with its minimum at u* inside the cube.
    struct Bowl(Vec<f64>);
    impl BoxProblem for Bowl {
        fn dim(&self) -> usize {
            self.0.len()
        }
        fn cost(&self, u: &[f64]) -> f64 {
            u.iter().zip(&self.0).map(|(a, b)| (a - b) * (a - b)).sum()
        }
        fn start(&self) -> Vec<f64> {
            vec![0.5; self.0.len()]
        }
    }

    #[test]
    fn every_solver_finds_the_bowl_minimum() {
        let p = Bowl(vec![0.2, 0.7, 0.9]);
        for solver in [Solver::NelderMead, Solver::Pso, Solver::PsoNm] {
            let r = minimize(&p, &FitOptions { solver, ..Default::default() }).unwrap();
            // the swarm alone is coarse; the polished ones reach round-off
            let tol = if solver == Solver::Pso { 1e-2 } else { 1e-5 };
            for (a, b) in r.u.iter().zip(&p.0) {
                assert!((a - b).abs() < tol, "{solver}: {:?}", r.u);
            }
        }
    }

    #[test]
    fn swarm_is_reproducible_for_a_seed() {
        let p = Bowl(vec![0.3, 0.6]);
        let o = FitOptions { solver: Solver::Pso, seed: 7, ..Default::default() };
        let a = minimize(&p, &o).unwrap();
        let b = minimize(&p, &o).unwrap();
        assert_eq!(a.u, b.u);
        let c = minimize(&p, &FitOptions { seed: 8, ..o }).unwrap();
        assert_ne!(a.u, c.u);
    }
}
