//! Output-error identification from a force–displacement record (docs/model.md
//! §7): run a law along the measured δ(t) and minimise
//!
//! ```text
//! S(θ) = Σᵢ (F_meas,i − F_model,i(θ))²
//! ```
//!
//! The force is linear in (α k, (1 − α) k, b) for a fixed shape, so the
//! problem separates (variable projection, Golub & Pereyra 1973): the outer
//! search runs over the shape only ([`super::shape::ShapeSpace`]), and for
//! each candidate shape the linear part is the bound-constrained least
//! squares of [`crate::fit::linear_ls`] (Clarabel).
//!
//! The shape search is a multi-start search ([`crate::fit::multistart()`]):
//! the nested laws' optima (bw → ww → gbw, fitted first even when one law is
//! named), the box's own start, and the best distinct points of a Latin
//! hypercube screened on a thinned record ([`Record::thinned`], the same cost
//! on fewer samples) are each polished by Levenberg–Marquardt on the
//! residual vector of the thinned record; the best is polished once more on
//! every sample. The search stops when three starts agree on the best S
//! (of the thinned record) within 0.1 %
//! ([`IdentifyOptions::search`]); how many ran and how many agreed is
//! reported with the fit, since a best value that only one start found is
//! not to be trusted. z starts at 0 at the first sample (a virgin element) and
//! follows the record piecewise linearly in δ ([`crate::hysteresis::trace::z_along`]),
//! which is exact for rate-independent laws on that path.
//!
//! Reported with every fit: the parameters with 95 % confidence intervals
//! ([`super::uncertainty`]), RMSE (N), NRMSE (% of the measured force
//! range), R², and the information criteria for Gaussian errors with p free
//! parameters and N samples:
//!
//! ```text
//! AIC = N ln(S/N) + 2p,     BIC = N ln(S/N) + p ln N.
//! ```
//!
//! The law with the smallest BIC is the best ([`identify_auto`]).

use crate::fit::linear_ls::{nonnegative_least_squares, LinearFit};
use super::shape::{
    element_from_natural, natural_names, natural_of, rates_per_unit_stiffness, shape_element, Coord, ShapeSpace, Stage,
};
use super::uncertainty::{confidence_intervals, Estimate};
use super::Record;
use crate::error::{Error, Result};
use crate::fit::{local_search, multistart, BoxProblem, FitOptions, Leash, LeashRule, LmOptions, MultiStartOptions, ResidualProblem, Solver};
use crate::hysteresis::trace::{z_along, z_along_coarse};
use crate::hysteresis::{Element, Hysteresis, ModelKind};
use rayon::prelude::*;

/// Samples of the thinned record on which the design is screened and each
/// start is first polished.
pub const SWARM_SAMPLES: usize = 2000;

/// Half-width (in the unit box) of bwbn's design around its first warm
/// start, the optimum of the previous nested stage: every evaluation rides
/// the record step by step (no master curves), and the nested stages have
/// already placed the Bouc–Wen part and the degradation.
pub const BWBN_RADIUS: f64 = 0.5;

/// Half-width (in u) of the informed coordinates in every second point of
/// bwbn's design ([`MultiStartOptions::conditional_radius`]).
pub const BWBN_CONDITIONAL_RADIUS: f64 = 0.05;

/// Settings of a force–displacement identification.
#[derive(Debug, Clone, PartialEq)]
pub struct IdentifyOptions {
    /// Local optimiser of each start and its settings. Default
    /// [`Solver::Lm`] (Levenberg–Marquardt), seed 2026 (the seed scrambles
    /// the design only).
    pub fit: FitOptions,
    /// The multi-start search. Default: [`MultiStartOptions`]'s defaults
    /// (up to 16 starts in batches of 4, stop when 3 agree within 0.1 % of S).
    pub search: MultiStartOptions,
    /// Levenberg–Marquardt settings. Default [`LmOptions::default`].
    pub lm: LmOptions,
    /// Fit a viscous part b δ̇ (needs time in the record). Default true; it is
    /// dropped when the record has no time.
    pub viscous: bool,
    /// An element to start the shape search from (its law must be nested in
    /// the identified one, see [`ShapeSpace::coords_of`]; ignored
    /// otherwise). Default None: the search box's own start.
    pub start: Option<Element>,
    /// Mirror images of the search's best across the linear limit q = 0
    /// ([`ShapeSpace::mirrored`]) that are polished after the search: the
    /// ones that screen best on the thinned record. A local search rarely
    /// crosses q = 0, and the nested laws' optima tie phases together that a
    /// record may harden or soften apart. Default 2; 0 for none. The nested
    /// laws' fits that only provide warm starts use none.
    pub mirrors: usize,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        IdentifyOptions {
            fit: FitOptions { solver: Solver::Lm, ..FitOptions::default() },
            search: MultiStartOptions::default(),
            lm: LmOptions::default(),
            viscous: true,
            start: None,
            mirrors: 2,
        }
    }
}

/// Goodness of fit.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metrics {
    /// Samples N.
    pub samples: usize,
    /// Free parameters p.
    pub free_params: usize,
    /// Root-mean-square error √(S/N) (N).
    pub rmse_newton: f64,
    /// RMSE as a percentage of the measured force range max F − min F (%).
    pub nrmse_pct: f64,
    /// Coefficient of determination 1 − S / Σ (F − F̄)² (–).
    pub r2: f64,
    /// Akaike information criterion N ln(S/N) + 2p (–).
    pub aic: f64,
    /// Bayesian information criterion N ln(S/N) + p ln N (–).
    pub bic: f64,
}

impl Metrics {
    /// Metrics of a fit with residual sum of squares `sse` (N²) and `p` free
    /// parameters to the measured forces `f`.
    pub fn new(f: &[f64], sse: f64, p: usize) -> Metrics {
        let n = f.len();
        let nf = n as f64;
        let mean = f.iter().sum::<f64>() / nf;
        let sst: f64 = f.iter().map(|x| (x - mean) * (x - mean)).sum();
        let (lo, hi) = f.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        let rmse = (sse / nf).sqrt();
        // S = 0 (a perfect fit) would give −∞; floor at round-off of the data
        let s = (sse / nf).max(f64::MIN_POSITIVE);
        Metrics {
            samples: n,
            free_params: p,
            rmse_newton: rmse,
            nrmse_pct: 100.0 * rmse / (hi - lo).max(f64::MIN_POSITIVE),
            r2: if sst > 0.0 { 1.0 - sse / sst } else { f64::NAN },
            aic: nf * s.ln() + 2.0 * p as f64,
            bic: nf * s.ln() + p as f64 * nf.ln(),
        }
    }
}

/// One identified law.
#[derive(Debug, Clone, PartialEq)]
pub struct Identified {
    /// The law.
    pub model: ModelKind,
    /// The identified element (A = 1; gbw with c = 1 and β⃗ = M⁻¹ψ).
    pub element: Element,
    /// Every reported parameter with its interval, in file names (SI).
    pub params: Vec<Estimate>,
    /// Goodness of fit.
    pub metrics: Metrics,
    /// The model's force along the record (N).
    pub fitted: Vec<f64>,
    /// Cost evaluations of the shape search.
    pub evaluations: u64,
    /// Starts polished by the multi-start search (1 for the linear law,
    /// which has no search).
    pub starts: usize,
    /// Starts whose S agrees with the best (the best included); fewer than
    /// two means the best may be a local optimum.
    pub starts_agreeing: usize,
    /// Whether the shape search met its tolerance.
    pub converged: bool,
    /// The search's termination reason.
    pub termination: String,
}

impl Identified {
    /// The estimate of parameter `name`.
    pub fn param(&self, name: &str) -> Option<&Estimate> {
        self.params.iter().find(|e| e.name == name)
    }

    /// An error (not converged) when a parameter value or a fit measure
    /// is NaN or infinite: such a result is never reported or written.
    /// (An infinite standard error is an honest "not identifiable".)
    pub fn check_finite(&self) -> Result<()> {
        let m = &self.metrics;
        let values = self.params.iter().map(|e| (e.name.as_str(), e.value));
        let measures = [("RMSE", m.rmse_newton), ("NRMSE", m.nrmse_pct), ("R²", m.r2), ("BIC", m.bic)];
        super::uncertainty::check_finite(&format!("identification of {}", self.model), values.chain(measures))
    }
}

/// The force–displacement problem of one law: the shape search as a
/// [`BoxProblem`] whose cost is S / Σ F² (the linear part solved inside).
pub struct ForceProblem<'a> {
    model: ModelKind,
    record: &'a Record,
    delta_dot: Option<Vec<f64>>,
    space: ShapeSpace,
    start: Vec<f64>,
    ff: f64,
    /// Step multiplier of a law ridden in fixed steps (bwbn) in the shape
    /// search ([`z_along_coarse`]): 1 on the full record, [`COARSE_STEPS`]
    /// on the thinned record of the multi-start search.
    coarse: f64,
}

/// bwbn's steps on the thinned record of the multi-start search, in units
/// of its steps on the full record (X/100): twice as long, which halves the
/// cost of every evaluation there (a bwbn evaluation costs by the path's
/// length, not by the samples) and moves z by ~1e-5 z_u, far below any
/// noise; the final polish is on the full record at the full resolution.
pub const COARSE_STEPS: f64 = 2.0;

impl<'a> ForceProblem<'a> {
    /// The problem of `model` on `record`; `viscous` adds b δ̇ when the
    /// record has time.
    pub fn new(model: ModelKind, record: &'a Record, viscous: bool) -> Self {
        Self::in_space(ShapeSpace::for_record(model, record), record, viscous)
    }

    /// The problem of the law of `space` on `record`, searching that space
    /// (a stage of bwbn's nested starts, [`ShapeSpace::bwbn`]).
    pub fn in_space(space: ShapeSpace, record: &'a Record, viscous: bool) -> Self {
        let delta_dot = if viscous { record.delta_dot() } else { None };
        let ff = record.force.iter().map(|f| f * f).sum::<f64>().max(f64::MIN_POSITIVE);
        let start = space.start();
        ForceProblem { model: space.model, record, delta_dot, space, start, ff, coarse: 1.0 }
    }

    /// Start the search from an element's shape (see [`ShapeSpace::coords_of`]);
    /// no change if its law is not nested in this one.
    pub fn start_from(&mut self, e: &Element) {
        if let Some(c) = self.space.coords_of(e) {
            self.start = self.space.bounds.iter().zip(&c).map(|(b, &v)| b.to_unit(v)).collect();
        }
    }

    /// Whether b is fitted.
    pub fn viscous(&self) -> bool {
        self.delta_dot.is_some()
    }

    /// The shape search space.
    pub fn space(&self) -> &ShapeSpace {
        &self.space
    }

    /// z along the record for a shape (natural shape parameters); None if
    /// the shape is inadmissible. Empty for the linear law.
    pub fn z_for(&self, shape: &[f64]) -> Option<Vec<f64>> {
        let mut z = Vec::new();
        if self.model != ModelKind::Linear {
            let e = shape_element(self.model, shape)?;
            z_along_coarse(&e, &self.record.delta, 0.0, &mut z, self.coarse);
            if z.iter().any(|v| !v.is_finite()) {
                return None;
            }
        }
        Some(z)
    }

    /// The best linear part for a z history.
    fn linear_part(&self, z: &[f64]) -> Result<LinearFit> {
        let mut cols: Vec<&[f64]> = vec![&self.record.delta];
        if self.model != ModelKind::Linear {
            cols.push(z);
        }
        if let Some(v) = &self.delta_dot {
            cols.push(v);
        }
        nonnegative_least_squares(&cols, &self.record.force)
    }

    /// The natural parameters and the element at a fitted shape: z along
    /// the record, then the linear part by least squares.
    fn fitted_element(&self, shape: &[f64]) -> Result<(Vec<f64>, Element)> {
        let model = self.model;
        let z = self.z_for(shape).ok_or_else(|| Error::NoConvergence {
            what: format!("identification of {model}"),
            detail: "no admissible shape found".into(),
        })?;
        let lin = self.linear_part(&z)?;
        let theta = self.natural(shape, &lin.p);
        let element = element_from_natural(model, self.viscous(), &theta).map_err(|e| Error::NoConvergence {
            what: format!("identification of {model}"),
            detail: format!("the fitted parameters are inadmissible: {e}"),
        })?;
        Ok((theta, element))
    }

    /// Natural parameters (see [`natural_names`]) from a shape and the
    /// linear coefficients p = (α k, (1 − α) k, b).
    fn natural(&self, shape: &[f64], p: &[f64]) -> Vec<f64> {
        let mut theta = Vec::new();
        if self.model == ModelKind::Linear {
            theta.push(p[0]);
        } else {
            let k = (p[0] + p[1]).max(f64::MIN_POSITIVE);
            theta.push(k);
            theta.push((p[0] / k).clamp(0.0, 1.0));
        }
        let mut shape = shape.to_vec();
        if self.model != ModelKind::Linear {
            rates_per_unit_stiffness(self.model, &mut shape, p[1]);
        }
        theta.extend(shape);
        if self.viscous() {
            theta.push(*p.last().unwrap());
        }
        theta
    }

    /// The model force along the record for natural parameters θ; None if
    /// they are inadmissible.
    pub fn force_for(&self, theta: &[f64]) -> Option<Vec<f64>> {
        let e = element_from_natural(self.model, self.viscous(), theta).ok()?;
        let mut z = Vec::new();
        z_along(&e, &self.record.delta, 0.0, &mut z);
        let d = &self.record.delta;
        let out: Vec<f64> = (0..d.len())
            .map(|i| {
                let v = self.delta_dot.as_ref().map_or(0.0, |v| v[i]);
                e.force(d[i], v, if z.is_empty() { 0.0 } else { z[i] })
            })
            .collect();
        out.iter().all(|f| f.is_finite()).then_some(out)
    }
}

impl ForceProblem<'_> {
    /// The residual (F_meas − F_model)/√ΣF² at u with the best linear part.
    fn residual_at(&self, u: &[f64]) -> Option<Vec<f64>> {
        let shape = self.space.shape_params(&self.space.coords(u));
        let z = self.z_for(&shape)?;
        let fit = self.linear_part(&z).ok()?;
        let d = &self.record.delta;
        let scale = 1.0 / self.ff.sqrt();
        let r = (0..d.len())
            .map(|i| {
                let mut f = fit.p[0] * d[i];
                let mut j = 1;
                if !z.is_empty() {
                    f += fit.p[1] * z[i];
                    j = 2;
                }
                if let Some(v) = &self.delta_dot {
                    f += fit.p[j] * v[i];
                }
                (self.record.force[i] - f) * scale
            })
            .collect();
        Some(r)
    }
}

impl BoxProblem for ForceProblem<'_> {
    fn dim(&self) -> usize {
        self.space.dim()
    }
    fn cost(&self, u: &[f64]) -> f64 {
        // S/ΣF² ≤ 1 for every admissible shape (p = 0 is feasible), so 2 is
        // worse than any of them
        self.residual_at(u).map_or(2.0, |r| r.iter().map(|x| x * x).sum())
    }
    fn start(&self) -> Vec<f64> {
        self.start.clone()
    }
}

impl ResidualProblem for ForceProblem<'_> {
    fn residuals(&self, u: &[f64]) -> Option<Vec<f64>> {
        self.residual_at(u)
    }
}

/// The laws nested in `model` (bw ⊂ ww ⊂ gbw, bw ⊂ bwbn), simplest
/// first: their optima are the warm starts of its search.
pub fn nested_below(model: ModelKind) -> &'static [ModelKind] {
    match model {
        ModelKind::Ww | ModelKind::Bwbn => &[ModelKind::Bw],
        ModelKind::Gbw => &[ModelKind::Bw, ModelKind::Ww],
        _ => &[],
    }
}

/// Identify one law from a record. The laws nested in it are fitted first
/// ([`nested_below`]) and start its search, so a richer law never fits
/// worse than a simpler one it contains; bwbn adds two middle stages,
/// Bouc–Wen with degradation and Bouc–Wen with pinching ([`Stage`]).
pub fn identify(record: &Record, model: ModelKind, opts: &IdentifyOptions) -> Result<Identified> {
    let mut warm: Vec<Element> = opts.start.iter().cloned().collect();
    for &m in nested_below(model) {
        warm.push(warm_start(record, m, opts, &warm)?);
    }
    bwbn_stages(record, model, opts, &mut warm)?;
    identify_from(record, model, opts, &warm)
}

/// For bwbn, the optima of its degradation and pinching stages (each from
/// the warm starts so far), added to `warm` first, the better of the two
/// first of all (the full search's design fills a box around it); nothing
/// for other laws. Either effect alone can mimic the other (a loop that
/// loses strength looks thinner, as a pinched one does), so each stage
/// gets its own search and the full one starts from both.
fn bwbn_stages(record: &Record, model: ModelKind, opts: &IdentifyOptions, warm: &mut Vec<Element>) -> Result<()> {
    if model == ModelKind::Bwbn && !warm.iter().any(|e| e.kind() == ModelKind::Bwbn) {
        let full = ShapeSpace::for_record(model, record);
        let mut found = Vec::new();
        for stage in [Stage::Degradation, Stage::Pinching] {
            let prob = ForceProblem::in_space(ShapeSpace::bwbn(stage, full.x, full.energy), record, opts.viscous);
            let e = warm_start_on(&prob, opts, warm)?;
            let cost = prob.space.coords_of(&e).map_or(f64::INFINITY, |c| prob.cost(&prob.space.unit(&c)));
            found.push((cost, e));
        }
        found.sort_by(|a, b| a.0.total_cmp(&b.0));
        for (_, e) in found.into_iter().rev() {
            warm.insert(0, e);
        }
    }
    Ok(())
}

/// What a record fit is for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// Reported to the user: mirrors, and a final polish on every sample.
    Reported,
    /// Only a warm start for a richer law: the thinned record's optimum.
    WarmStart,
}

/// The shape search of one law on `prob` (its whole record): shape,
/// evaluations, converged, termination, starts, starts agreeing.
fn shape_search(
    prob: &ForceProblem,
    opts: &IdentifyOptions,
    warm: &[Element],
    role: Role,
) -> Result<(Vec<f64>, u64, bool, String, usize, usize)> {
    let (model, record) = (prob.model, prob.record);
    Ok(if prob.dim() == 0 {
        (vec![], 1, true, "linear least squares".to_string(), 1, 1)
    } else {
        let space = &prob.space;
        let mut warm_u: Vec<Vec<f64>> = warm.iter().filter_map(|e| space.coords_of(e)).map(|c| space.unit(&c)).collect();
        warm_u.push(prob.start.clone());
        let coarse_record = record.thinned(SWARM_SAMPLES);
        // the same space: thinning keeps every reversal, so X and Σ|Δδ| agree
        let mut law = LawSearch::of(model, opts);
        if let Some(e) = warm.iter().find(|e| space.coords_of(e).is_some()) {
            law.search.unboxed = space.uninformed(e);
        }
        let coarse = ForceProblem { coarse: law.coarse, ..ForceProblem::in_space(space.clone(), &coarse_record, opts.viscous) };
        // every start is polished on the thinned record (the same cost on
        // fewer samples) and agreement is judged there; the best is then
        // polished once more on every sample
        let polish = |u: &[f64], leash: Option<Leash>| local_search(&coarse, u, &opts.fit, &LmOptions { leash, ..law.lm });
        let ms = multistart(&coarse, &coarse, &warm_u, polish, &law.search, opts.fit.seed)?;
        // the best mirrored across q = 0 phase by phase, with the unloading
        // coordinates kept and with the unloading ψ kept: the best-screening
        // mirrors are polished too, and one that does better wins
        let mirrors = if role == Role::Reported { opts.mirrors } else { 0 };
        let mut flips = if mirrors > 0 {
            let mut f = space.mirrored(&ms.best.u);
            f.extend(space.mirrored_keeping_unloading(&ms.best.u));
            f
        } else {
            vec![]
        };
        let screen: Vec<f64> = flips.iter().map(|u| coarse.cost(u)).collect();
        let mut order: Vec<usize> = (0..flips.len()).collect();
        order.sort_by(|&a, &b| screen[a].total_cmp(&screen[b]).then(a.cmp(&b)));
        order.truncate(mirrors);
        let chosen: Vec<Vec<f64>> = order.iter().map(|&i| std::mem::take(&mut flips[i])).collect();
        let done: Vec<crate::fit::FitResult> = chosen.par_iter().map(|u| polish(u, None)).collect::<Result<_>>()?;
        let mut costs = ms.costs.clone();
        costs.extend(done.iter().map(|m| m.cost));
        let mut evaluations = ms.best.evaluations + done.iter().map(|m| m.evaluations).sum::<u64>();
        let mut starts = ms.starts + done.len();
        let mut r = ms.best;
        let mut won = None;
        for (m, start) in done.into_iter().zip(&chosen) {
            if m.cost < r.cost && !opts.search.agrees(r.cost, m.cost) {
                r = m;
                won = Some(start.clone());
            }
        }
        if let Some(start) = won {
            // a mirror found a better optimum the search's starts missed:
            // a second start in its basin tests whether it is one. Its
            // start moves by 0.02 in u: loading coordinates further from
            // q = 0 (a start moved towards the linear limit may fall back
            // across it), the others alternately up and down
            let jitter: Vec<f64> = start
                .iter()
                .enumerate()
                .map(|(i, &x)| {
                    let step = if matches!(space.bounds[i].name, Coord::Loading(_)) {
                        0.02f64.copysign(x - 0.5)
                    } else if i % 2 == 0 {
                        0.02
                    } else {
                        -0.02
                    };
                    (x + step).clamp(0.0, 1.0)
                })
                .collect();
            let again = polish(&jitter, None)?;
            evaluations += again.evaluations;
            starts += 1;
            costs.push(again.cost);
            if again.cost < r.cost {
                r = again;
            }
        }
        r.evaluations = evaluations;
        let agreeing = crate::fit::agreeing(&costs, ms.warm, r.cost, &opts.search);
        if role == Role::Reported && coarse_record.len() < record.len() {
            let full = local_search(prob, &r.u, &opts.fit, &law.final_lm)?;
            r = crate::fit::FitResult { evaluations: r.evaluations + full.evaluations, ..full };
        }
        (space.shape_params(&space.coords(&r.u)), r.evaluations, r.converged, r.termination, starts, agreeing)
    })
}

/// How one law's shape search departs from the options: only bwbn's does,
/// because each of its evaluations rides the record step by step.
struct LawSearch {
    /// Step multiplier on the thinned record ([`COARSE_STEPS`] for bwbn).
    coarse: f64,
    /// The multi-start settings: bwbn's design fills a box of half-width
    /// [`BWBN_RADIUS`] around its first warm start unless a radius is given.
    search: MultiStartOptions,
    /// Levenberg–Marquardt of the starts' polishes: bwbn's forward
    /// differences step [`BWBN_FD_STEP`].
    lm: LmOptions,
    /// Levenberg–Marquardt of the final polish on every sample: bwbn's ten
    /// coordinates couple strongly (the rates with the shape they degrade),
    /// and its polish gets at least [`BWBN_PATIENCE`] (d + 1) evaluations.
    final_lm: LmOptions,
}

impl LawSearch {
    fn of(model: ModelKind, opts: &IdentifyOptions) -> LawSearch {
        let mut s = LawSearch { coarse: 1.0, search: opts.search, lm: opts.lm, final_lm: opts.lm };
        if model == ModelKind::Bwbn {
            s.coarse = COARSE_STEPS;
            s.search.radius = s.search.radius.or(Some(BWBN_RADIUS));
            s.search.conditional_radius = s.search.conditional_radius.or(Some(BWBN_CONDITIONAL_RADIUS));
            s.search.leash = s.search.leash.or(Some(BWBN_LEASH));
            s.final_lm.patience = s.final_lm.patience.max(BWBN_PATIENCE);
            s.lm.fd_step = s.lm.fd_step.max(BWBN_FD_STEP);
            s.final_lm.fd_step = s.final_lm.fd_step.max(BWBN_FD_STEP);
        }
        s
    }
}

/// The leash of bwbn's starts after the first batch
/// ([`MultiStartOptions::leash`]): a start that has spent 2 000
/// evaluations and is still above 1.5 times the best cost so far stops.
/// Chosen from the logged starts of 48 recovery truths (session 14): there
/// 3 starts ran out their patience on a plateau (6 000–7 000 evaluations
/// each, 1.8–5.7 times the best from their first 250 on), and converged
/// starts needed a median of 233 evaluations. With it, the same 48 truths
/// gave the same fits, agreement counts and verdicts, 6 % faster
/// (docs/decisions.md).
pub const BWBN_LEASH: LeashRule = LeashRule { after: 2000, ratio: 1.5 };

/// Patience of bwbn's Levenberg–Marquardt polishes (multiples of d + 1).
pub const BWBN_PATIENCE: usize = 200;

/// Forward-difference step of bwbn's Levenberg–Marquardt polishes
/// ([`LmOptions::fd_step`]), a thousand times the default: z is ridden in
/// fixed RK4 steps whose error moves with the parameters only piecewise
/// smoothly (a stage crossing z = 0, where sgn(δ̇ z) flips, or entering the
/// pinch), so a step of 1e-6 reads that ripple as slope and the polish
/// crawls until its patience runs out. Measured on eight recovery truths
/// (60 growing cycles, 6001 samples): 1e-6 took 3 000–75 000 evaluations
/// (4–66 s) per fit, 1e-3 took 3 000–11 000 (3–10 s), reaching the same
/// or lower costs.
pub const BWBN_FD_STEP: f64 = 1e-3;

/// The element of one law that starts a richer law's search: the shape
/// search on the thinned record only, without mirrors, final polish or
/// intervals (none of which a warm start needs).
fn warm_start(record: &Record, model: ModelKind, opts: &IdentifyOptions, warm: &[Element]) -> Result<Element> {
    warm_start_on(&ForceProblem::new(model, record, opts.viscous), opts, warm)
}

/// [`warm_start`] on a given problem (a stage of bwbn, in its own space).
fn warm_start_on(prob: &ForceProblem, opts: &IdentifyOptions, warm: &[Element]) -> Result<Element> {
    let (shape, ..) = shape_search(prob, opts, warm, Role::WarmStart)?;
    Ok(prob.fitted_element(&shape)?.1)
}

/// Identify one law, its multi-start search starting from the shapes of
/// `warm` that nest in it (others are ignored), then the box's start and
/// the design.
pub fn identify_from(record: &Record, model: ModelKind, opts: &IdentifyOptions, warm: &[Element]) -> Result<Identified> {
    let prob = ForceProblem::new(model, record, opts.viscous);
    let (shape, evaluations, converged, termination, starts, starts_agreeing) =
        shape_search(&prob, opts, warm, Role::Reported)?;
    let (theta, element) = prob.fitted_element(&shape)?;
    let fitted = prob.force_for(&theta).ok_or_else(|| Error::NoConvergence {
        what: format!("identification of {model}"),
        detail: "the fitted model diverges along the record".into(),
    })?;
    let residual: Vec<f64> = record.force.iter().zip(&fitted).map(|(m, f)| m - f).collect();
    let sse: f64 = residual.iter().map(|r| r * r).sum();
    let names = natural_names(model, prob.viscous());
    let params = confidence_intervals(&names, &theta, &residual, |t| prob.force_for(t))?;
    let metrics = Metrics::new(&record.force, sse, names.len());
    debug_assert_eq!(natural_of(&element, prob.viscous()).len(), names.len());
    Ok(Identified { model, element, params, metrics, fitted, evaluations, starts, starts_agreeing, converged, termination })
}

/// Identify each of `models` (in order) and return them with the index of
/// the best by BIC. A law's search starts from every law already identified
/// that is nested in it (bw ⊂ ww ⊂ gbw); nested laws not in `models` are
/// fitted first for the purpose, as in [`identify`].
pub fn identify_auto(record: &Record, models: &[ModelKind], opts: &IdentifyOptions) -> Result<(Vec<Identified>, usize)> {
    let mut out: Vec<Identified> = Vec::with_capacity(models.len());
    // warm starts of nested laws not asked for
    let mut extra: Vec<Element> = Vec::new();
    let known = |out: &[Identified], extra: &[Element]| -> Vec<Element> {
        out.iter().map(|id| id.element.clone()).chain(extra.iter().cloned()).collect()
    };
    for &m in models {
        for &sub in nested_below(m) {
            if !known(&out, &extra).iter().any(|e| e.kind() == sub) {
                let warm = known(&out, &extra);
                extra.push(warm_start(record, sub, opts, &warm)?);
            }
        }
        let mut warm: Vec<Element> = opts.start.iter().cloned().collect();
        warm.extend(known(&out, &extra).into_iter().filter(|e| e.kind() != m));
        bwbn_stages(record, m, opts, &mut warm)?;
        out.push(identify_from(record, m, opts, &warm)?);
    }
    let best = (0..out.len())
        .min_by(|&a, &b| out[a].metrics.bic.total_cmp(&out[b].metrics.bic))
        .ok_or_else(|| Error::Spec("no law to identify".into()))?;
    Ok((out, best))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::{BoucWen, Linear, Param};

    fn sine_record(e: &Element, n: usize) -> Record {
        let t: Vec<f64> = (0..n).map(|i| i as f64 * 0.01).collect();
        let tend = t[n - 1];
        let d: Vec<f64> = t.iter().map(|t| (1e-3 + 8e-3 * t / tend) * (2.0 * std::f64::consts::PI * t).sin()).collect();
        let v: Vec<f64> = {
            let r = Record::new(d.clone(), vec![0.0; n], Some(t.clone())).unwrap();
            r.delta_dot().unwrap()
        };
        let mut z = Vec::new();
        z_along(e, &d, 0.0, &mut z);
        let f = (0..n).map(|i| e.force(d[i], v[i], if z.is_empty() { 0.0 } else { z[i] })).collect();
        Record::new(d, f, Some(t)).unwrap()
    }

    #[test]
    fn noise_free_linear_record_is_recovered_exactly() {
        let e = Element::Linear(Linear { k: 2e5, b: 3e3 });
        let r = sine_record(&e, 400);
        let id = identify(&r, ModelKind::Linear, &IdentifyOptions::default()).unwrap();
        // the rate is the record's own finite difference, so the fit is exact
        // to the least-squares round-off
        assert!((id.param(Param::K.name()).unwrap().value - 2e5).abs() < 1e-6 * 2e5);
        assert!((id.param(Param::B.name()).unwrap().value - 3e3).abs() < 1e-6 * 3e3);
        assert!(id.metrics.r2 > 1.0 - 1e-12);
    }

    #[test]
    fn noise_free_bouc_wen_record_is_recovered() {
        let truth = BoucWen { k: 1.5e5, alpha: 0.25, n: 1.3, beta: 400.0, gamma: 150.0, a: 1.0, b: 0.0 };
        let r = sine_record(&Element::Bw(truth), 1500);
        let opts = IdentifyOptions { viscous: false, ..Default::default() };
        let id = identify(&r, ModelKind::Bw, &opts).unwrap();
        let want = [Param::K, Param::Alpha, Param::N, Param::Beta, Param::Gamma].map(|p| (p.name(), Element::Bw(truth).get(p)));
        // noise-free data: the optimum is the truth; Nelder–Mead's tolerance
        // leaves it within 1e-3 relative
        for (name, v) in want {
            let got = id.param(name).unwrap().value;
            assert!((got - v).abs() < 1e-3 * v.abs(), "{name}: {got} vs {v}");
        }
        assert!(id.metrics.nrmse_pct < 1e-2, "{:?}", id.metrics);
    }

    #[test]
    fn metrics_of_a_known_residual() {
        let f = [0.0, 1.0, 2.0, 3.0];
        let m = Metrics::new(&f, 0.4, 2);
        assert!((m.rmse_newton - 0.1f64.sqrt()).abs() < 1e-15);
        assert!((m.nrmse_pct - 100.0 * 0.1f64.sqrt() / 3.0).abs() < 1e-12);
        assert!((m.r2 - (1.0 - 0.4 / 5.0)).abs() < 1e-15);
        assert!((m.aic - (4.0 * 0.1f64.ln() + 4.0)).abs() < 1e-12);
        assert!((m.bic - (4.0 * 0.1f64.ln() + 2.0 * 4.0f64.ln())).abs() < 1e-12);
    }
}
