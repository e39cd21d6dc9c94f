//! W(X) at the 24 paper amplitudes, one law per benchmark (target: ≤ 100 µs
//! for a smooth law). Parameters: each law's documented default, and the
//! calibrated-like sets with n = 0.3 that the paper config produces.
//!
//! Run: `cargo bench --bench energy`.

use criterion::{criterion_group, criterion_main, Criterion};
use hysfit::hysteresis::energy::{energies, paper_amplitudes};
use hysfit::hysteresis::{Bilinear, BoucWen, Element, GeneralizedBoucWen, WangWen};
use std::hint::black_box;

fn laws() -> Vec<(&'static str, Element)> {
    vec![
        ("bilinear", Element::Bilinear(Bilinear::default())),
        ("bw_default_n1", Element::Bw(BoucWen::default())),
        ("bw_n0.3", Element::Bw(BoucWen { k: 450e3, alpha: 0.52, n: 0.3, beta: 3.58, gamma: 0.1, a: 1.0, b: 0.0 })),
        ("ww_default_n1", Element::Ww(WangWen::default())),
        (
            "ww_n0.32",
            Element::Ww(WangWen { k: 115e3, alpha: 0.127, n: 0.322, beta: 546.4, gamma: 0.365, phi: -273.3, a: 1.0, b: 0.0 }),
        ),
        ("gbw_default_n1", Element::Gbw(GeneralizedBoucWen::default())),
        ("gbw_n0.3", Element::Gbw(GeneralizedBoucWen { k: 287e3, alpha: 0.09, n: 0.3, c: 8.63, ..Default::default() })),
    ]
}

fn bench_energy(c: &mut Criterion) {
    let amps = paper_amplitudes();
    let omega = 2.0 * std::f64::consts::PI;
    let mut g = c.benchmark_group("energy_24_amplitudes");
    for (name, e) in laws() {
        g.bench_function(name, |b| b.iter(|| energies(black_box(&e), black_box(&amps), omega).unwrap()));
    }
    g.finish();
}

criterion_group! {
    name = benches;
    // criterion's HTML plots need a system font, which the crate's plotters
    // features leave out; the numbers are printed on stdout
    config = Criterion::default().without_plots();
    targets = bench_energy
}
criterion_main!(benches);
