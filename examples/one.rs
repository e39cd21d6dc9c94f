use hysfit::hysteresis::*;
fn main() {
    let e = BoucWen { k: 178479.15879096114, alpha: 0.017299430151106774, n: 0.5666007867567587, beta: 2.9417070088874726, gamma: 782726.3337209049, a: 1.0, b: 0.0 };
    println!("zsat {:e}", e.z_saturation());
    for x in [0.5e-3, 6e-3, 12e-3] {
        let c = energy::steady_cycle(&e, x);
        println!("{x} {:?}", c);
    }
    let c = energy::steady_cycles(&e, &energy::paper_amplitudes()).unwrap();
    for cy in c.iter().take(3) { println!("{:?}", cy); }
}
