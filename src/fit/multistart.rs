//! Multi-start global search: a space-filling design screens the box, the
//! most promising distinct points (after any given warm starts) are each
//! polished locally, and the search stops once enough polished starts agree
//! on the best objective value.
//!
//! Agreement is judged on the objective, not on the parameters, because
//! some parameters are not pinned by the data (flat directions): two starts
//! agree when both costs lie within `rtol` (relative) or `atol` (absolute)
//! of the best cost found. The warm starts count once among the agreeing,
//! however many reach the best: they come from one chain of nested fits,
//! so they often land together in its basin and are no independent
//! evidence that it is the global one; only the design's starts are. Starts are polished in batches of a fixed size,
//! in parallel; the batch size, the design and the order in which results
//! are combined do not depend on the thread count, so a seed gives the same
//! bits on any machine. The seed only scrambles the design: when the search
//! works, it does not change the answer (the tests sweep seeds to show it).
//!
//! The design is a Latin hypercube (M. D. McKay, R. J. Beckman,
//! W. J. Conover, Technometrics 21 (1979) 239–245); multi-start with local
//! polish and a stopping rule on agreeing optima follows A. H. G. Rinnooy Kan
//! and G. T. Timmer, Math. Programming 39 (1987) 27–56.

use super::lm::Leash;
use super::{BoxProblem, FitResult};
use crate::error::{Error, Result};
use rand::rngs::StdRng;
use rand::seq::SliceRandom;
use rand::{Rng, SeedableRng};
use rayon::prelude::*;

/// Settings of the multi-start search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MultiStartOptions {
    /// Most polished starts. Default 16.
    pub max_starts: usize,
    /// Starts polished per batch (in parallel); fixed, so the result does
    /// not depend on the thread count. Default 4.
    pub batch: usize,
    /// Starts that must agree on the best cost before the search stops.
    /// Default 3.
    pub agree: usize,
    /// Relative tolerance of agreement on the cost. Default 1e-3.
    pub rtol: f64,
    /// Absolute tolerance of agreement on the cost (for costs near 0).
    /// Default 1e-12.
    pub atol: f64,
    /// Design points per searched dimension (at least 16 in all). Default 48.
    pub design_per_dim: usize,
    /// Smallest distance in u (per √d) between two design starts. Default 0.15.
    pub min_separation: f64,
    /// When set, the design fills the box of this half-width (in u) around
    /// the first warm start, cut to the unit cube, instead of the whole cube:
    /// for problems whose every evaluation is expensive and whose first start
    /// is already informed (a response fit starts from the healthy element or
    /// a screening). Default None.
    pub radius: Option<f64>,
    /// Coordinates (bit j for coordinate j, j < 64) that the design spreads
    /// over the whole of [0, 1] even with a `radius`: those the first warm
    /// start does not inform (bwbn's pinching coordinates when that start
    /// has no pinching). Default 0.
    pub unboxed: u64,
    /// When set, with a `radius` and some `unboxed` coordinates, every
    /// second design point keeps the other (informed) coordinates within
    /// this half-width of the first warm start: a search of what that start
    /// does not inform given what it does, whose points screen far better
    /// than those that move everything at once (bwbn's pinching searched
    /// around its degradation stage's optimum). The two kinds are ranked
    /// apart and take the starts in turn. Default None.
    pub conditional_radius: Option<f64>,
    /// When set, every start after the first batch is polished on a
    /// [`Leash`]: after `after` evaluations it stops if its cost is still
    /// above `ratio` times the best cost of the batches before it. The
    /// bound comes from finished batches only, so the result does not
    /// depend on the thread count. Default None.
    pub leash: Option<LeashRule>,
}

/// How [`MultiStartOptions::leash`] bounds a start's polish.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LeashRule {
    /// Residual evaluations a start may spend before the bound applies (≥ 1).
    pub after: u64,
    /// The bound as a multiple of the best cost so far (> 1).
    pub ratio: f64,
}

impl Default for MultiStartOptions {
    fn default() -> Self {
        MultiStartOptions {
            max_starts: 16,
            batch: 4,
            agree: 3,
            rtol: 1e-3,
            atol: 1e-12,
            design_per_dim: 48,
            min_separation: 0.15,
            radius: None,
            unboxed: 0,
            conditional_radius: None,
            leash: None,
        }
    }
}

impl MultiStartOptions {
    /// Check the settings; the error names the bad one.
    pub fn validate(&self) -> Result<()> {
        if self.batch == 0 {
            return Err(Error::param("batch", 0.0, "must be >= 1"));
        }
        if self.agree == 0 || self.agree > self.max_starts {
            return Err(Error::param("agree", self.agree as f64, format!("must lie in 1..={} (max_starts)", self.max_starts)));
        }
        if !(self.rtol >= 0.0 && self.atol >= 0.0) {
            return Err(Error::param("rtol", self.rtol, "tolerances must be >= 0"));
        }
        if let Some(l) = self.leash {
            if l.after == 0 {
                return Err(Error::param("leash.after", 0.0, "must be >= 1"));
            }
            if !(l.ratio > 1.0 && l.ratio.is_finite()) {
                return Err(Error::param("leash.ratio", l.ratio, "must be finite and > 1"));
            }
        }
        Ok(())
    }

    /// Whether `cost` agrees with the best cost `best`.
    pub fn agrees(&self, cost: f64, best: f64) -> bool {
        cost <= best + self.rtol * best.abs() + self.atol
    }
}

/// What the multi-start search found.
#[derive(Debug, Clone, PartialEq)]
pub struct MultiStartResult {
    /// The best polished start.
    pub best: FitResult,
    /// Starts polished.
    pub starts: usize,
    /// Starts whose cost agrees with the best (the best included), the warm
    /// starts counting once ([`agreeing`]).
    pub agreeing: usize,
    /// How many of the first starts were warm starts.
    pub warm: usize,
    /// Final cost of every start, in the order polished.
    pub costs: Vec<f64>,
    /// Final point (u) of every start, in the order polished.
    pub points: Vec<Vec<f64>>,
}

impl MultiStartResult {
    /// The final points of the starts that agree with the best.
    pub fn agreeing_points(&self, opts: &MultiStartOptions) -> Vec<&[f64]> {
        self.costs.iter().zip(&self.points).filter(|(c, _)| opts.agrees(**c, self.best.cost)).map(|(_, p)| &p[..]).collect()
    }
}

impl MultiStartResult {
    /// See [`trusted`].
    pub fn trusted(&self) -> bool {
        trusted(self.starts, self.agreeing)
    }
}

/// Whether a fit's best value can be trusted as the global one: at least two
/// of its starts reached it, or it had a single start because there was
/// nothing to search (an exact linear solve).
pub fn trusted(starts: usize, agreeing: usize) -> bool {
    agreeing >= 2 || starts == 1
}

/// The starts whose `costs` agree with `best`, the first `warm` of them
/// (the warm starts) counting once together.
pub fn agreeing(costs: &[f64], warm: usize, best: f64, opts: &MultiStartOptions) -> usize {
    let agrees = |c: &&f64| opts.agrees(**c, best);
    let w = warm.min(costs.len());
    usize::from(costs[..w].iter().any(|c| agrees(&c))) + costs[w..].iter().filter(agrees).count()
}

/// A Latin hypercube of `m` points in [0, 1]ᵈ, seeded.
pub fn latin_hypercube(d: usize, m: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    let mut pts = vec![vec![0.0; d]; m];
    for j in 0..d {
        let mut cells: Vec<usize> = (0..m).collect();
        cells.shuffle(&mut rng);
        for (p, c) in pts.iter_mut().zip(cells) {
            p[j] = (c as f64 + rng.random::<f64>()) / m as f64;
        }
    }
    pts
}

/// The conditional half-width in use: set, with a radius, a centre and
/// some unboxed coordinates.
fn conditional(opts: &MultiStartOptions, center: Option<&[f64]>) -> Option<f64> {
    opts.conditional_radius.filter(|_| opts.unboxed != 0 && opts.radius.is_some() && center.is_some())
}

/// The design's `m` points in [0, 1]ᵈ: a Latin hypercube, mapped with a
/// `radius` into the box around the first warm start `center` (the
/// `unboxed` coordinates over all of [0, 1]; with a `conditional_radius`,
/// every second point's boxed coordinates within that half-width).
fn design_points(d: usize, m: usize, center: Option<&[f64]>, opts: &MultiStartOptions, seed: u64) -> Vec<Vec<f64>> {
    let mut pts = latin_hypercube(d, m, seed);
    if let (Some(radius), Some(c)) = (opts.radius, center) {
        let conditional = conditional(opts, center);
        for (i, p) in pts.iter_mut().enumerate() {
            let r = match conditional {
                Some(rc) if i % 2 == 1 => rc,
                _ => radius,
            };
            for (j, (x, &cj)) in p.iter_mut().zip(c).enumerate() {
                let (lo, hi) = if j < 64 && opts.unboxed >> j & 1 == 1 { (0.0, 1.0) } else { ((cj - r).max(0.0), (cj + r).min(1.0)) };
                *x = lo + (hi - lo) * *x;
            }
        }
    }
    pts
}

/// Design starts: the design's points ranked by `screen`'s cost, taking the
/// best ones that lie at least `min_separation·√d` from each other and from
/// the warm starts.
fn design_starts<S: BoxProblem>(screen: &S, warm: &[Vec<f64>], opts: &MultiStartOptions, seed: u64) -> (Vec<Vec<f64>>, u64) {
    let d = screen.dim();
    let m = (opts.design_per_dim * d).max(16);
    let center = warm.first().map(Vec::as_slice);
    let pts = design_points(d, m, center, opts, seed);
    let costs: Vec<f64> = pts.par_iter().map(|u| screen.cost(u)).collect();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| costs[a].total_cmp(&costs[b]).then(a.cmp(&b)));
    if conditional(opts, center).is_some() {
        // the wide and the conditional points ranked apart and taken in
        // turn, so that neither kind crowds the other out of the starts
        // (the conditional ones, near a good start, screen better)
        let (wide, near): (Vec<usize>, Vec<usize>) = order.iter().partition(|&&i| i % 2 == 0);
        order = wide.iter().zip(&near).flat_map(|(&a, &b)| [a, b]).collect();
    }
    let sep = opts.min_separation * (d as f64).sqrt() * opts.radius.map_or(1.0, |r| (2.0 * r).min(1.0));
    let dist = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum::<f64>().sqrt();
    let mut chosen: Vec<Vec<f64>> = Vec::new();
    for i in order {
        if chosen.len() + warm.len() >= opts.max_starts {
            break;
        }
        let u = &pts[i];
        if warm.iter().chain(&chosen).all(|w| dist(w, u) >= sep) {
            chosen.push(u.clone());
        }
    }
    (chosen, m as u64)
}

/// Multi-start search of `p`: the warm starts first (in order), then the
/// design's best distinct points screened on `screen` (the same cost, maybe
/// on less data), each polished by `polish` (given the start's [`Leash`]
/// when `opts.leash` is set, which a polish other than
/// Levenberg–Marquardt may ignore); stops at the first batch after which
/// `opts.agree` starts agree on the best cost, or after `opts.max_starts`.
pub fn multistart<P, S, F>(p: &P, screen: &S, warm: &[Vec<f64>], polish: F, opts: &MultiStartOptions, seed: u64) -> Result<MultiStartResult>
where
    P: BoxProblem,
    S: BoxProblem,
    F: Fn(&[f64], Option<Leash>) -> Result<FitResult> + Sync,
{
    opts.validate()?;
    if p.dim() != screen.dim() {
        return Err(Error::Spec(format!("screening problem has {} dimensions, the problem {}", screen.dim(), p.dim())));
    }
    let (design, screened) = design_starts(screen, warm, opts, seed);
    let starts: Vec<Vec<f64>> = warm.iter().cloned().chain(design).take(opts.max_starts).collect();
    let mut results: Vec<FitResult> = Vec::new();
    let mut evaluations = screened;
    // the best cost of the finished batches (none before the first)
    let mut best = f64::INFINITY;
    for batch in starts.chunks(opts.batch) {
        let leash = opts.leash.filter(|_| best.is_finite()).map(|l| Leash { after: l.after, above: l.ratio * best });
        let done: Vec<FitResult> = batch.par_iter().map(|u| polish(u, leash)).collect::<Result<_>>()?;
        evaluations += done.iter().map(|r| r.evaluations).sum::<u64>();
        best = done.iter().map(|r| r.cost).fold(best, f64::min);
        results.extend(done);
        let costs: Vec<f64> = results.iter().map(|r| r.cost).collect();
        if agreeing(&costs, warm.len(), best, opts) >= opts.agree {
            break;
        }
    }
    // the best; ties go to the earliest start
    let ib = (0..results.len())
        .min_by(|&a, &b| results[a].cost.total_cmp(&results[b].cost).then(a.cmp(&b)))
        .ok_or_else(|| Error::Spec("no start to polish".into()))?;
    let best_cost = results[ib].cost;
    let costs: Vec<f64> = results.iter().map(|r| r.cost).collect();
    let warm = warm.len().min(costs.len());
    let agreeing = agreeing(&costs, warm, best_cost, opts);
    let points = results.iter().map(|r| r.u.clone()).collect();
    let mut best = results.swap_remove(ib);
    best.evaluations = evaluations;
    Ok(MultiStartResult { best, starts: results.len() + 1, agreeing, warm, costs, points })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fit::{nelder_mead_from, FitOptions};

    /// Two basins on [0, 1]²: a shallow one at (0.2, 0.2), cost 0.1, and a
    /// deep one at (0.8, 0.7), cost 0, a fifth of the box wide.
    struct TwoWells;
    impl BoxProblem for TwoWells {
        fn dim(&self) -> usize {
            2
        }
        fn cost(&self, u: &[f64]) -> f64 {
            let d2 = |a: f64, b: f64| (u[0] - a).powi(2) + (u[1] - b).powi(2);
            let shallow = 0.1 + d2(0.2, 0.2);
            let deep = 2.0 * d2(0.8, 0.7);
            shallow.min(deep)
        }
        fn start(&self) -> Vec<f64> {
            vec![0.2, 0.25]
        }
    }

    #[test]
    fn latin_hypercube_has_one_point_per_cell_and_axis() {
        let m = 40;
        let pts = latin_hypercube(3, m, 5);
        for j in 0..3 {
            let mut cells: Vec<usize> = pts.iter().map(|p| (p[j] * m as f64) as usize).collect();
            cells.sort();
            assert_eq!(cells, (0..m).collect::<Vec<_>>());
        }
        assert_eq!(pts, latin_hypercube(3, m, 5));
    }

    #[test]
    fn finds_the_deep_well_from_a_shallow_warm_start_for_every_seed() {
        let o = FitOptions::default();
        let polish = |u: &[f64], _: Option<Leash>| nelder_mead_from(&TwoWells, u, &o);
        for seed in 0..10 {
            let r = multistart(&TwoWells, &TwoWells, &[TwoWells.start()], polish, &MultiStartOptions::default(), seed).unwrap();
            // Nelder–Mead at sd tolerance 1e-13 reaches the minimum to ~1e-6 in u
            assert!(r.best.cost < 1e-9, "seed {seed}: {:?}", r.costs);
            assert!(r.agreeing >= 3 && r.trusted(), "seed {seed}: {:?}", r.costs);
            assert!(r.starts <= 16);
        }
    }

    /// A flat cost: the design's starts then come in the design's order.
    struct Flat;
    impl BoxProblem for Flat {
        fn dim(&self) -> usize {
            2
        }
        fn cost(&self, _u: &[f64]) -> f64 {
            1.0
        }
        fn start(&self) -> Vec<f64> {
            vec![0.5, 0.5]
        }
    }

    #[test]
    fn the_radius_boxes_informed_coordinates_only() {
        // radius 0.1 around (0.5, 0.5), coordinate 1 unboxed: coordinate 0
        // stays within [0.4, 0.6], coordinate 1 spreads over the cube
        let o = MultiStartOptions { radius: Some(0.1), unboxed: 0b10, min_separation: 0.0, ..Default::default() };
        let (pts, _) = design_starts(&Flat, &[vec![0.5, 0.5]], &o, 3);
        assert_eq!(pts.len(), o.max_starts - 1);
        assert!(pts.iter().all(|p| (0.4..=0.6).contains(&p[0])), "{pts:?}");
        let (lo, hi) = pts.iter().fold((1.0f64, 0.0f64), |(l, h), p| (l.min(p[1]), h.max(p[1])));
        assert!(lo < 0.3 && hi > 0.7, "coordinate 1 spans [{lo}, {hi}]");
    }

    #[test]
    fn the_conditional_radius_holds_every_second_point_near_the_start() {
        // radius 0.4 around (0.5, 0.5, 0.5), coordinate 2 unboxed,
        // conditional half-width 0.05: the odd points keep coordinates 0
        // and 1 in [0.45, 0.55], the even ones only in [0.1, 0.9], and
        // coordinate 2 spreads over the cube in both halves
        let o = MultiStartOptions { radius: Some(0.4), unboxed: 0b100, conditional_radius: Some(0.05), ..Default::default() };
        let pts = design_points(3, 96, Some(&[0.5, 0.5, 0.5]), &o, 7);
        let near = |p: &Vec<f64>| (0.45..=0.55).contains(&p[0]) && (0.45..=0.55).contains(&p[1]);
        assert!(pts.iter().skip(1).step_by(2).all(near));
        let even: Vec<&Vec<f64>> = pts.iter().step_by(2).collect();
        assert!(even.iter().all(|p| (0.1..=0.9).contains(&p[0])));
        assert!(even.iter().filter(|p| near(p)).count() < 4, "the even points fill the wide box");
        for half in [0, 1] {
            let c2: Vec<f64> = pts.iter().skip(half).step_by(2).map(|p| p[2]).collect();
            let (lo, hi) = c2.iter().fold((1.0f64, 0.0f64), |(l, h), &x| (l.min(x), h.max(x)));
            assert!(lo < 0.1 && hi > 0.9, "coordinate 2 spans [{lo}, {hi}]");
        }
        // without unboxed coordinates the conditional half-width is unused
        let plain = MultiStartOptions { unboxed: 0, ..o };
        let wide = design_points(3, 96, Some(&[0.5, 0.5, 0.5]), &plain, 7);
        assert!(wide.iter().skip(1).step_by(2).filter(|p| near(p)).count() < 4);
    }

    #[test]
    fn the_leash_binds_from_the_second_batch_at_the_ratio_of_the_best_so_far() {
        // every start's leash recorded by its start: none in the first
        // batch, then ratio × the best cost of the batches before
        let seen = std::sync::Mutex::new(Vec::new());
        let fo = FitOptions::default();
        let o = MultiStartOptions { max_starts: 6, batch: 2, agree: 6, leash: Some(LeashRule { after: 10, ratio: 1.5 }), ..Default::default() };
        let polish = |u: &[f64], l: Option<Leash>| {
            seen.lock().unwrap().push(l);
            nelder_mead_from(&TwoWells, u, &fo)
        };
        let r = multistart(&TwoWells, &TwoWells, &[TwoWells.start()], polish, &o, 3).unwrap();
        let seen = seen.into_inner().unwrap();
        assert_eq!(seen.len(), 6);
        // the batches' bounds from the costs in the order polished
        let best_of = |n: usize| r.costs[..n].iter().cloned().fold(f64::INFINITY, f64::min);
        // the batches run in parallel, so the leashes are compared as sets
        // (sorted by bound, none first)
        let by_bound = |v: &mut Vec<Option<Leash>>| v.sort_by(|a, b| b.map_or(f64::INFINITY, |l| l.above).total_cmp(&a.map_or(f64::INFINITY, |l| l.above)));
        let mut leashes = seen;
        let mut want = vec![None, None];
        want.extend([1.5 * best_of(2), 1.5 * best_of(2), 1.5 * best_of(4), 1.5 * best_of(4)].map(|above| Some(Leash { after: 10, above })));
        by_bound(&mut leashes);
        by_bound(&mut want);
        assert_eq!(leashes, want);
        // a bad rule is refused, naming the field
        for (rule, field) in [(LeashRule { after: 0, ratio: 2.0 }, "leash.after"), (LeashRule { after: 5, ratio: 1.0 }, "leash.ratio")] {
            let e = MultiStartOptions { leash: Some(rule), ..Default::default() }.validate().unwrap_err().to_string();
            assert!(e.contains(field), "{e}");
        }
    }

    #[test]
    fn warm_starts_agreeing_count_once() {
        let o = MultiStartOptions { max_starts: 2, agree: 2, batch: 2, ..Default::default() };
        let fo = FitOptions::default();
        // two warm starts, both in the shallow well: they reach the same
        // cost, but count as one start agreeing, so the fit is not trusted
        let r = multistart(&TwoWells, &TwoWells, &[vec![0.1, 0.1], vec![0.3, 0.2]], |u: &[f64], _: Option<Leash>| nelder_mead_from(&TwoWells, u, &fo), &o, 1).unwrap();
        assert_eq!(r.starts, 2);
        assert_eq!((r.warm, r.agreeing), (2, 1));
        assert!(!r.trusted());
        assert!((r.best.cost - 0.1).abs() < 1e-9);
    }

    #[test]
    fn agreement_counts_design_starts_each_and_warm_starts_once() {
        let o = MultiStartOptions::default();
        let c = [0.5, 0.5004, 0.5, 0.7, 0.5002, 0.5];
        // best 0.5, rtol 1e-3: within 0.5005 agree; the first two are warm
        assert_eq!(agreeing(&c, 2, 0.5, &o), 1 + 3);
        assert_eq!(agreeing(&c, 0, 0.5, &o), 5);
        assert_eq!(agreeing(&c, 6, 0.5, &o), 1);
        assert_eq!(agreeing(&[0.7, 0.5], 1, 0.5, &o), 1);
    }
}
