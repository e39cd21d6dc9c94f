use hysfit::hysteresis::*;
use hysfit::hysteresis::energy::*;
fn main() {
    let amps = paper_amplitudes();
    let laws: Vec<Element> = vec![
        Element::Bw(BoucWen { n: 0.5, beta: 100.0, gamma: 50.0, ..Default::default() }),
        Element::Bw(BoucWen::default()),
        Element::Ww(WangWen::default()),
        Element::Gbw(GeneralizedBoucWen::default()),
        Element::Gbw(GeneralizedBoucWen{n:2.0, c: 3e5, ..Default::default()}),
    ];
    for e in &laws {
        let t = std::time::Instant::now();
        let reps = 100;
        let mut its = 0;
        let mut w = vec![];
        for _ in 0..reps { let c = steady_cycles(e, &amps).unwrap(); its += c.iter().map(|c| c.iterations).sum::<usize>(); w = c; }
        // compare against per-amplitude fresh sweepers
        let mut maxrel: f64 = 0.0;
        for (i,&x) in amps.iter().enumerate() { let c = steady_cycle(e, x).unwrap(); maxrel = maxrel.max(((c.loop_integral - w[i].loop_integral)/c.loop_integral).abs()); }
        println!("{:?}: {:.1} us per 24, iters/amp {:.2}, maxrel {:e}", e.kind(), t.elapsed().as_secs_f64()/reps as f64*1e6, its as f64/(reps*24) as f64, maxrel);
    }
}
