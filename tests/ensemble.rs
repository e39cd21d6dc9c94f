//! Ensembles over track realisations (issue 14): the t-interval of the
//! track's σ over realisations against the ORE B176 integral.

use hysfit::signal::ensemble::{realisation_seed, Summary};
use hysfit::track::{spatial_filter, OreB176};
use std::f64::consts::PI;

#[test]
fn the_interval_of_the_track_sigma_covers_the_ore_b176_integral() {
    // 16 realisations of 6 km (seeds derived from seed 1): the sample
    // variance of a record of length L is biased low by about π S(0)/L
    // (S one-sided, S(0) = A/a²; the long-wave content the record's mean
    // absorbs), and the 95 % t-interval of the mean σ must hold
    // σ = √(∫ S dΩ) = √(π A b / (2 a (a + b))). The bias is printed and must
    // be well inside the interval's half-width (< 1/3 of it), or the test
    // would not be a fair test of the interval.
    let ore = OreB176::good();
    let length = 6000.0;
    let (mut left, mut right) = (Summary::default(), Summary::default());
    for r in 0..16 {
        let p = spatial_filter(&ore, 0.0, length, 0.5, realisation_seed(1, r)).unwrap();
        let sd = |u: &[f64]| {
            let m = u.iter().sum::<f64>() / u.len() as f64;
            (u.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (u.len() - 1) as f64).sqrt()
        };
        left.push(sd(p.left()));
        right.push(sd(p.right()));
    }
    let sigma = ore.variance().sqrt();
    let bias = PI * ore.big_a / (ore.a * ore.a) / length / (2.0 * sigma);
    for (rail, s) in [("left", left), ("right", right)] {
        let (lo, hi) = s.ci95().unwrap();
        eprintln!("{rail}: σ over 16 realisations {:.4e} [{lo:.4e}, {hi:.4e}], ORE B176 {sigma:.4e}, bias ≈ {bias:.2e}", s.mean());
        assert!(bias < (hi - lo) / 6.0, "the record is too short for the test: bias {bias:.2e}, interval [{lo:.4e}, {hi:.4e}]");
        assert!(lo <= sigma && sigma <= hi, "{rail}: [{lo:.4e}, {hi:.4e}] misses σ = {sigma:.4e}");
    }
}
