use hysfit::io::config::Config;
use hysfit::hysteresis::ModelKind;
use hysfit::fit::BoxProblem;
use rand::{Rng, SeedableRng};
fn main() {
    let cfg = Config::paper();
    let m: ModelKind = std::env::args().nth(1).unwrap().parse().unwrap();
    let cal = cfg.calibration(m, "A", cfg.solver.objective).unwrap();
    let mut rng = rand::rngs::StdRng::seed_from_u64(1);
    let mut worst = (0.0, vec![]);
    let t0 = std::time::Instant::now();
    for _ in 0..3000 {
        let u: Vec<f64> = (0..cal.dim()).map(|_| rng.random()).collect();
        let t = std::time::Instant::now();
        let c = cal.cost(&u);
        let dt = t.elapsed().as_secs_f64();
        if dt > worst.0 { worst = (dt, u.clone()); println!("{dt:.4}s cost {c:.3e} {:?}", cal.element_at(&u).map(|e| e.params())); }
    }
    println!("total {:.3}", t0.elapsed().as_secs_f64());
}
