//! The paper's calibration (MODEL.md §2) on the embedded configs/paper.toml:
//! regression figures, the paper's ranking, solver comparison and
//! reproducibility across thread counts.

use hysfit::calibrate::{calibrate, calibrate_many, CalibrationResult};
use hysfit::fit::{FitOptions, Solver};
use hysfit::hysteresis::ModelKind;
use hysfit::io::config::Config;
use std::sync::OnceLock;

fn jobs(solver: Solver) -> Vec<(hysfit::calibrate::Calibration, FitOptions)> {
    let cfg = Config::paper();
    let mut out = Vec::new();
    for m in ModelKind::NONLINEAR {
        for g in ["A", "B"] {
            let cal = cfg.calibration(m, g, cfg.solver.objective).unwrap();
            let o = FitOptions { solver, seed: Config::calibration_seed(cfg.solver.seed, m, g), ..cfg.fit_options() };
            out.push((cal, o));
        }
    }
    out
}

/// The eight default calibrations (pso+nm, seed 2026), computed once.
fn default_results() -> &'static [CalibrationResult] {
    static R: OnceLock<Vec<CalibrationResult>> = OnceLock::new();
    R.get_or_init(|| calibrate_many(&jobs(Solver::PsoNm), &|_| {}).into_iter().map(|r| r.unwrap()).collect())
}

fn find<'a>(rs: &'a [CalibrationResult], m: ModelKind, g: &str) -> &'a CalibrationResult {
    rs.iter().find(|r| r.model == m && r.group == g).unwrap()
}

/// RMS loop-area error (J) of every law and group. Source of the figures:
/// `hysfit calibrate --json` with the embedded configs/paper.toml (pso+nm,
/// seed 2026), printed by this code on the 2-core development machine when
/// the config was fixed. The computation is deterministic (seeded swarm,
/// fixed evaluation order), so the figures repeat to the last bit on the
/// same build; the tolerance 1e-6 relative leaves room only for a different
/// libm or compiler rounding. A larger change means the model, the solver
/// path or the config changed: re-derive the figures on purpose.
#[test]
fn rms_errors_are_pinned() {
    let pinned = [
        ("bilinear", "A", 1.122961200633498),
        ("bilinear", "B", 0.5614806002701723),
        ("bw", "A", 0.08416610659280031),
        ("bw", "B", 0.04208306079666731),
        ("ww", "A", 0.02809394744010118),
        ("ww", "B", 0.01660729553130987),
        ("gbw", "A", 0.09533757962529127),
        ("gbw", "B", 0.04766878901773606),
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

/// The swarm plus polish must do at least as well as Nelder–Mead alone
/// from the configured start (the swarm contains that start as a particle).
/// Slack 1e-6 relative on the RMS: Nelder–Mead stops when the standard
/// deviation of its simplex costs is below 1e-11 (config), and the cost is
/// rms_rel² ≈ 1e-4 … 1e-2, so two runs reaching the same optimum agree to
/// about 1e-7 in cost, 5e-8 in RMS; 1e-6 is twenty times that, far below
/// the differences between distinct optima (≥ 1e-2 relative here).
#[test]
fn pso_nm_is_never_worse_than_nelder_mead_alone() {
    let nm: Vec<CalibrationResult> =
        calibrate_many(&jobs(Solver::NelderMead), &|_| {}).into_iter().map(|r| r.unwrap()).collect();
    let both = default_results();
    for r in &nm {
        let p = find(both, r.model, &r.group);
        assert!(
            p.assessment.rms_j <= r.assessment.rms_j * (1.0 + 1e-6),
            "{}/{}: pso+nm {} J worse than nelder-mead {} J",
            r.model,
            r.group,
            p.assessment.rms_j,
            r.assessment.rms_j
        );
    }
}

/// Same seed, same bits, whatever the number of threads: the swarm's cost
/// evaluations run in parallel but are combined in particle order.
#[test]
fn same_seed_same_bits_on_one_and_two_threads() {
    let all = jobs(Solver::PsoNm);
    let pick: Vec<_> = all
        .iter()
        .filter(|(c, _)| (c.model == ModelKind::Gbw && c.group == "A") || (c.model == ModelKind::Ww && c.group == "B"))
        .cloned()
        .collect();
    let run = |threads: usize| -> Vec<(Vec<(&'static str, f64)>, f64, u64)> {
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
    let cal_e = cfg.calibration(m, "A", hysfit::calibrate::Objective::Energy).unwrap();
    let cal_s = cfg.calibration(m, "A", hysfit::calibrate::Objective::EnergyStiffness).unwrap();
    let o = FitOptions { seed: Config::calibration_seed(cfg.solver.seed, m, "A"), ..cfg.fit_options() };
    let re = calibrate(&cal_e, &o).unwrap();
    let rs = calibrate(&cal_s, &o).unwrap();
    let k = cal_e.reference.k;
    let dev = |r: &CalibrationResult| {
        r.assessment.secant_stiffness.iter().map(|s| ((s - k) / k).powi(2)).sum::<f64>()
            / r.assessment.secant_stiffness.len() as f64
    };
    assert!(dev(&rs) < dev(&re), "stiffness deviation {} (with) vs {} (energy only)", dev(&rs), dev(&re));
}
