use hysfit::io::config::Config;
use hysfit::hysteresis::ModelKind;
fn main() {
    let cfg = Config::paper();
    let solver: hysfit::fit::Solver = std::env::args().nth(1).unwrap_or("pso+nm".into()).parse().unwrap();
    let only: Option<ModelKind> = std::env::args().nth(2).map(|s| s.parse().unwrap());
    let t = std::time::Instant::now();
    for m in ModelKind::NONLINEAR { if only.is_some() && only != Some(m) { continue; } for g in ["A","B"] {
        let cal = cfg.calibration(m, g, cfg.solver.objective).unwrap();
        let mut o = cfg.fit_options(); o.solver = solver; o.seed = Config::calibration_seed(o.seed, m, g);
        let r = hysfit::calibrate::calibrate(&cal, &o).unwrap();
        println!("{} {} rms {:.4} J rel {:.4}% evals {} {:.2}s conv {} {:?}", r.model, r.group, r.assessment.rms_j, 100.0*r.assessment.rms_rel, r.evaluations, r.seconds, r.converged, r.element.params());
    }}
    println!("total {:.2}s", t.elapsed().as_secs_f64());
}
