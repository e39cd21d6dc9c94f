//! The paper's calibration (docs/model.md §2) on the embedded configs/paper.toml:
//! regression figures, the paper's ranking, independence of the seed, and
//! reproducibility across thread counts.

use hysfit::calibrate::{calibrate, calibrate_many, CalibrationResult};
use hysfit::fit::{FitOptions, Solver};
use hysfit::hysteresis::ModelKind;
use hysfit::io::config::Config;
use std::sync::OnceLock;
use hysfit::vehicle::Group;

fn jobs(solver: Solver, seed: u64) -> Vec<(hysfit::calibrate::Calibration, FitOptions)> {
    let cfg = Config::paper();
    let mut out = Vec::new();
    for m in ModelKind::NONLINEAR {
        for g in Group::ALL {
            let cal = cfg.calibration(m, g, cfg.solver.objective).unwrap();
            let o = FitOptions { solver, seed: Config::calibration_seed(seed, m, g), ..cfg.fit_options() };
            out.push((cal, o));
        }
    }
    out
}

/// The config's local solver (Nelder–Mead polish of every start).
fn default_solver() -> Solver {
    Config::paper().solver.method
}

/// The eight default calibrations (the config's settings, seed 2026),
/// computed once.
fn default_results() -> &'static [CalibrationResult] {
    static R: OnceLock<Vec<CalibrationResult>> = OnceLock::new();
    R.get_or_init(|| calibrate_many(&jobs(default_solver(), 2026), &|_| {}).into_iter().map(|r| r.unwrap()).collect())
}

fn find<'a>(rs: &'a [CalibrationResult], m: ModelKind, g: &str) -> &'a CalibrationResult {
    rs.iter().find(|r| r.model == m && r.group.name() == g).unwrap()
}

/// RMS loop-area error (J) of every law and group. Source of the figures:
/// `hysfit calibrate --json` with the embedded configs/paper.toml
/// (multi-start, Nelder–Mead polish, seed 2026), printed by this code on the
/// 2-core development machine when the multi-start search replaced the
/// single swarm (issue 9; ww improved from 0.02809 to 0.02445 J in group A
/// and from 0.01661 to 0.01223 J in group B, the others agree with the old
/// figures to 1e-7). The computation is deterministic (seeded design, fixed
/// evaluation order), so the figures repeat to the last bit on the same
/// build; the tolerance 1e-6 relative leaves room only for a different libm
/// or compiler rounding. A larger change means the model, the solver path or
/// the config changed: re-derive the figures on purpose.
#[test]
fn rms_errors_are_pinned() {
    let pinned = [
        ("bilinear", "A", 1.1229612004598406),
        ("bilinear", "B", 0.5614806002597416),
        ("bw", "A", 0.08416609949219171),
        ("bw", "B", 0.04208304986394654),
        ("ww", "A", 0.02445043635120997),
        ("ww", "B", 0.01222521573277313),
        ("gbw", "A", 0.09533757377641178),
        ("gbw", "B", 0.04766878690270819),
    ];
    let rs = default_results();
    for (m, g, rms) in pinned {
        let r = find(rs, m.parse().unwrap(), g);
        assert!(r.converged, "{m}/{g} did not converge: {}", r.termination);
        let rel = (r.assessment.rms_j - rms).abs() / rms;
        assert!(rel <= 1e-6, "{m}/{g}: rms {} J, pinned {rms} J (rel. diff {rel:e})", r.assessment.rms_j);
    }
}

/// The bilinear law has a W(X) that is linear above yield and cannot follow
/// the quadratic reference: the paper's finding 1 is that it has the
/// largest RMS error in both groups.
#[test]
fn bilinear_is_worst_in_both_groups() {
    let rs = default_results();
    for g in ["A", "B"] {
        let bil = find(rs, ModelKind::Bilinear, g).assessment.rms_j;
        for m in [ModelKind::Bw, ModelKind::Ww, ModelKind::Gbw] {
            let other = find(rs, m, g).assessment.rms_j;
            assert!(bil > other, "group {g}: bilinear {bil} J not above {m} {other} J");
        }
    }
}

/// The answer must not depend on the seed: over 10 seeds every law and group
/// reaches the same RMS within 1 % (the target; observed: identical
/// to 1e-7 over 20 seeds, `cargo bench --bench recovery`), and at least two
/// starts agree on it every time.
#[test]
fn ten_seeds_give_the_same_rms_within_one_percent() {
    let mut best: std::collections::BTreeMap<(String, Group), (f64, f64)> = Default::default();
    for seed in 1..=10 {
        for r in calibrate_many(&jobs(default_solver(), seed), &|_| {}) {
            let r = r.unwrap();
            assert!(r.starts_agreeing >= 2, "{}/{} seed {seed}: {} of {} starts agree", r.model, r.group, r.starts_agreeing, r.starts);
            let e = best.entry((r.model.name().to_string(), r.group)).or_insert((f64::INFINITY, 0.0));
            e.0 = e.0.min(r.assessment.rms_j);
            e.1 = e.1.max(r.assessment.rms_j);
        }
    }
    for ((m, g), (lo, hi)) in best {
        assert!(hi <= lo * 1.01, "{m}/{g}: RMS from {lo} to {hi} J over seeds");
    }
}

/// Same seed, same bits, whatever the number of threads: the design's cost
/// evaluations and the batches of starts run in parallel but are combined
/// in order.
#[test]
fn same_seed_same_bits_on_one_and_two_threads() {
    let all = jobs(default_solver(), 2026);
    let pick: Vec<_> = all
        .iter()
        .filter(|(c, _)| (c.model == ModelKind::Gbw && c.group == Group::A) || (c.model == ModelKind::Ww && c.group == Group::B))
        .cloned()
        .collect();
    // per calibration: its parameters by name, its RMS energy error (J), its evaluations
    type Starts = Vec<(Vec<(&'static str, f64)>, f64, u64)>;
    let run = |threads: usize| -> Starts {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        pool.install(|| {
            pick.iter()
                .map(|(c, o)| {
                    let r = calibrate(c, o).unwrap();
                    (r.element.params(), r.assessment.rms_j, r.evaluations)
                })
                .collect()
        })
    };
    let one = run(1);
    let two = run(2);
    for (a, b) in one.iter().zip(&two) {
        for ((na, va), (nb, vb)) in a.0.iter().zip(&b.0) {
            assert_eq!(na, nb);
            assert_eq!(va.to_bits(), vb.to_bits(), "parameter {na}: {va} vs {vb}");
        }
        assert_eq!(a.1.to_bits(), b.1.to_bits());
        assert_eq!(a.2, b.2);
    }
}

/// The stiffness objective must bring the secant stiffness closer to the
/// linear element's k than energy alone does (what it is for), at some cost
/// in energy error.
#[test]
fn stiffness_objective_pulls_secant_stiffness_towards_k() {
    let cfg = Config::paper();
    let m = ModelKind::Bw;
    let cal_e = cfg.calibration(m, Group::A, hysfit::calibrate::Objective::Energy).unwrap();
    let cal_s = cfg.calibration(m, Group::A, hysfit::calibrate::Objective::EnergyStiffness).unwrap();
    let o = FitOptions { seed: Config::calibration_seed(cfg.solver.seed, m, Group::A), ..cfg.fit_options() };
    let re = calibrate(&cal_e, &o).unwrap();
    let rs = calibrate(&cal_s, &o).unwrap();
    let k = cal_e.reference.k;
    let dev = |r: &CalibrationResult| {
        r.assessment.secant_stiffness.iter().map(|s| ((s - k) / k).powi(2)).sum::<f64>()
            / r.assessment.secant_stiffness.len() as f64
    };
    assert!(dev(&rs) < dev(&re), "stiffness deviation {} (with) vs {} (energy only)", dev(&rs), dev(&re));
}
