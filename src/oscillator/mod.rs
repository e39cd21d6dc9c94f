//! A mass on one element, driven by a known force (docs/model.md §9):
//!
//! ```text
//! m ÿ + F(y, ẏ, z) = u(t),    ż = ż(y, ẏ, z, ε),    ε̇ = (1 − α) k z ẏ
//! ```
//!
//! F is any element law ([`crate::hysteresis`]: the paper's five and bwbn);
//! y (m) is the element's deflection, z (m) its internal state and ε (J) the
//! hysteretic work done on it, which a degrading bwbn element reads. The
//! state also carries the work of the input, W_u = ∫ u ẏ dt, and the
//! viscous dissipation W_b = ∫ b ẏ² dt, so that every run reports its
//! energy balance: over a periodic steady state W_u = W_b + ε.
//!
//! Integration is classic RK4 with `substeps` equal steps per sample
//! interval and the input read at the stage times from [`Forcing`]'s grid
//! (no interpolation inside a step). A fixed step makes the response a
//! smooth function of the parameters, as the finite differences of an
//! identification need; the error against the exact response falls as
//! h⁴ away from the law's kinks (|ẏ|, |z|), about as h² at them (measured
//! in the tests below, and in docs/model.md §9).
//!
//! Reference for the benchmark system: J.-P. Noël and M. Schoukens,
//! "Hysteretic benchmark with a dynamic nonlinearity", Workshop on Nonlinear
//! System Identification Benchmarks, 2016.

pub mod forcing;

pub use forcing::{multisine, Forcing};

use crate::error::{Error, Result};
use crate::hysteresis::{Element, Hysteresis};

/// A sampled force input u(t) and, for identification, the measured
/// displacement y(t), at a uniform rate.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Record {
    /// Sample rate f_s (Hz).
    pub rate_hz: f64,
    /// Time of the first sample (s).
    pub start_s: f64,
    /// Input force u at each sample (N).
    pub force: Vec<f64>,
    /// Measured displacement y at each sample (m); empty for an input alone.
    pub displacement: Vec<f64>,
}

impl Record {
    /// Time of sample i (s).
    pub fn time(&self, i: usize) -> f64 {
        self.start_s + i as f64 / self.rate_hz
    }

    /// Number of samples.
    pub fn len(&self) -> usize {
        self.force.len()
    }

    /// Whether the record has no samples.
    pub fn is_empty(&self) -> bool {
        self.force.is_empty()
    }
}

/// A mass on one element.
#[derive(Debug, Clone, PartialEq)]
pub struct Oscillator {
    /// The mass m (kg), > 0.
    pub mass_kg: f64,
    /// The element between the mass and the ground.
    pub element: Element,
}

/// The state of the oscillator at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct State {
    /// Displacement y (m).
    pub y: f64,
    /// Velocity ẏ (m/s).
    pub v: f64,
    /// The element's internal state z (m).
    pub z: f64,
    /// Hysteretic work ε = ∫ (1 − α) k z ẏ dt (J) since the start.
    pub eps: f64,
}

/// Energy terms of a run (J), each from the start of the run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Energy {
    /// Work of the input force, ∫ u ẏ dt.
    pub input_j: f64,
    /// Viscous dissipation, ∫ b ẏ² dt.
    pub viscous_j: f64,
    /// Hysteretic work, ∫ (1 − α) k z ẏ dt (the ε of the end state minus that of the start).
    pub hysteretic_j: f64,
    /// Kinetic plus elastic energy at the end minus at the start,
    /// Δ(m ẏ²/2 + α k y²/2).
    pub stored_change_j: f64,
}

impl Energy {
    /// Input work minus everything it went into, relative to the input work:
    /// (W_u − W_b − ε − ΔE) / |W_u|.
    pub fn relative_imbalance(&self) -> f64 {
        (self.input_j - self.viscous_j - self.hysteretic_j - self.stored_change_j) / self.input_j.abs().max(f64::MIN_POSITIVE)
    }
}

/// The response at every input sample.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Response {
    /// y at each sample (m).
    pub displacement: Vec<f64>,
    /// ẏ at each sample (m/s).
    pub velocity: Vec<f64>,
    /// z at each sample (m).
    pub z: Vec<f64>,
    /// The restoring force F(y, ẏ, z) at each sample (N).
    pub restoring_force: Vec<f64>,
    /// The state after the last sample interval: at t = N Δt for a periodic
    /// input (one period on), at the last sample otherwise.
    pub end: State,
    /// Energy terms over the run.
    pub energy: Energy,
}

/// A periodic steady state and how it was reached.
#[derive(Debug, Clone, PartialEq)]
pub struct SteadyState {
    /// The response over the last period run.
    pub response: Response,
    /// Periods run from rest, the last included.
    pub periods: usize,
    /// Largest change of the start state over the last period, relative to
    /// the period's range of each of y, ẏ and z.
    pub mismatch: f64,
}

/// Settings of the periodic steady state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SteadyOptions {
    /// Relative change of the period's start state (y, ẏ, z, each against its
    /// range over the period) below which the state is steady (–). Default 1e-10.
    pub tol: f64,
    /// Most periods run (–). Default 200.
    pub max_periods: usize,
}

impl Default for SteadyOptions {
    fn default() -> Self {
        SteadyOptions { tol: 1e-10, max_periods: 200 }
    }
}

/// Index of each quantity in the integrated state vector.
const Y: usize = 0;
const V: usize = 1;
const Z: usize = 2;
const E: usize = 3;
const WU: usize = 4;
const WB: usize = 5;
/// Length of the integrated state.
const N: usize = 6;

impl Oscillator {
    /// The oscillator of `mass_kg` on `element`, validated.
    pub fn new(mass_kg: f64, element: Element) -> Result<Oscillator> {
        let o = Oscillator { mass_kg, element };
        o.validate()?;
        Ok(o)
    }

    /// m finite and > 0, and the element valid.
    pub fn validate(&self) -> Result<()> {
        if !(self.mass_kg.is_finite() && self.mass_kg > 0.0) {
            return Err(Error::param("mass_kg", self.mass_kg, "must be finite and > 0"));
        }
        self.element.validate()
    }

    /// Undamped natural frequency of small motion on the initial stiffness
    /// k, √(k/m) / 2π (Hz).
    pub fn natural_frequency_hz(&self) -> f64 {
        let k = self.element.elastic_stiffness() + self.element.hysteretic_stiffness();
        (k / self.mass_kg).sqrt() / (2.0 * std::f64::consts::PI)
    }

    /// The time derivative of the integrated state at input force `u`;
    /// `degrades` is [`Hysteresis::degrades`] of the element, read once a run.
    #[inline]
    fn rhs(&self, degrades: bool, u: f64, s: &[f64; N]) -> [f64; N] {
        let e = &self.element;
        let (y, v, z) = (s[Y], s[V], s[Z]);
        let zd = if degrades { e.z_rate_eps(0, y, v, z, s[E]) } else { e.z_rate(y, v, z) };
        let f = e.force(y, v, z);
        let b = e.damping();
        [v, (u - f) / self.mass_kg, zd, e.hysteretic_stiffness() * z * v, u * v, b * v * v]
    }

    /// One RK4 step of length h with the input at its start, middle and end.
    #[inline]
    fn step(&self, degrades: bool, s: &[f64; N], h: f64, u0: f64, um: f64, u1: f64) -> [f64; N] {
        let add = |a: &[f64; N], k: &[f64; N], c: f64| std::array::from_fn(|i| a[i] + c * k[i]);
        let k1 = self.rhs(degrades, u0, s);
        let k2 = self.rhs(degrades, um, &add(s, &k1, 0.5 * h));
        let k3 = self.rhs(degrades, um, &add(s, &k2, 0.5 * h));
        let k4 = self.rhs(degrades, u1, &add(s, &k3, h));
        std::array::from_fn(|i| s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
    }

    /// The response to `input` from `start`: one period for a periodic input
    /// (N sample intervals, the end state one period on), the N samples
    /// otherwise (N − 1 intervals). A response that leaves the finite
    /// numbers (a law that runs away) is an error.
    pub fn respond(&self, input: &Forcing, start: State) -> Result<Response> {
        let n = input.len();
        let intervals = if input.periodic { n } else { n - 1 };
        let m = input.substeps;
        let h = input.dt() / m as f64;
        let mut s = [start.y, start.v, start.z, start.eps, 0.0, 0.0];
        let mut out = Response {
            displacement: Vec::with_capacity(n),
            velocity: Vec::with_capacity(n),
            z: Vec::with_capacity(n),
            restoring_force: Vec::with_capacity(n),
            ..Default::default()
        };
        let e = &self.element;
        let degrades = e.degrades();
        for i in 0..n {
            out.displacement.push(s[Y]);
            out.velocity.push(s[V]);
            out.z.push(s[Z]);
            out.restoring_force.push(e.force(s[Y], s[V], s[Z]));
            if i == intervals {
                break;
            }
            for k in 0..m {
                s = self.step(degrades, &s, h, input.at(i, 2 * k), input.at(i, 2 * k + 1), input.at(i, 2 * k + 2));
            }
            if !s.iter().all(|v| v.is_finite()) {
                return Err(Error::NoConvergence {
                    what: format!("response of the oscillator on {}", e.kind()),
                    detail: format!("the state left the finite numbers at t = {} s", (i + 1) as f64 * input.dt()),
                });
            }
        }
        let stored = |y: f64, v: f64| 0.5 * self.mass_kg * v * v + 0.5 * e.elastic_stiffness() * y * y;
        out.end = State { y: s[Y], v: s[V], z: s[Z], eps: s[E] };
        out.energy = Energy {
            input_j: s[WU],
            viscous_j: s[WB],
            hysteretic_j: s[E] - start.eps,
            stored_change_j: stored(s[Y], s[V]) - stored(start.y, start.v),
        };
        Ok(out)
    }

    /// The response to a periodic `input` after `periods` periods from rest
    /// (at least 1): the last period's. A fixed count makes the result a
    /// smooth function of the parameters (identification).
    pub fn after_periods(&self, input: &Forcing, periods: usize) -> Result<Response> {
        let mut start = State::default();
        for _ in 1..periods.max(1) {
            start = self.respond(input, start)?.end;
        }
        self.respond(input, start)
    }

    /// The periodic steady state under a periodic `input`: periods from rest
    /// until the period's start state repeats within `opts.tol` (relative to
    /// the period's range of y, ẏ and z). A degrading element (bwbn with a δ
    /// or pinching on) has none, and an input that is not periodic is an
    /// error; not settling within `opts.max_periods` is
    /// [`Error::NoConvergence`].
    pub fn steady_state(&self, input: &Forcing, opts: &SteadyOptions) -> Result<SteadyState> {
        if !input.periodic {
            return Err(Error::Input("a periodic steady state needs a periodic input".into()));
        }
        if self.element.degrades() {
            return Err(Error::Input(format!(
                "a degrading {} element (a delta or zeta_s*p non-zero) has no periodic steady state",
                self.element.kind()
            )));
        }
        let mut start = State::default();
        let mut mismatch = f64::INFINITY;
        for periods in 1..=opts.max_periods {
            let r = self.respond(input, start)?;
            let range = |x: &[f64]| {
                let s = crate::signal::stats::stats(x);
                (s.max - s.min).max(f64::MIN_POSITIVE)
            };
            let d = [
                (r.end.y - start.y).abs() / range(&r.displacement),
                (r.end.v - start.v).abs() / range(&r.velocity),
                if self.element.has_state() { (r.end.z - start.z).abs() / range(&r.z) } else { 0.0 },
            ];
            mismatch = d.iter().cloned().fold(0.0, f64::max);
            if mismatch <= opts.tol {
                return Ok(SteadyState { response: r, periods, mismatch });
            }
            start = State { eps: 0.0, ..r.end };
        }
        Err(Error::NoConvergence {
            what: "periodic steady state".into(),
            detail: format!("after {} periods the start state still changes by {mismatch:.3e} of its range (tolerance {:e})", opts.max_periods, opts.tol),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::{BoucWen, Linear};
    use std::f64::consts::PI;

    fn linear(m: f64, k: f64, b: f64) -> Oscillator {
        Oscillator::new(m, Element::Linear(Linear { k, b })).unwrap()
    }

    #[test]
    fn a_linear_oscillator_has_the_closed_form_steady_amplitude_and_phase() {
        // m ÿ + b ẏ + k y = F sin ωt: y = F/√((k − mω²)² + (bω)²) sin(ωt − φ),
        // tan φ = bω/(k − mω²). m = 2 kg, k = 5e4 N/m (25.2 Hz), b = 40 N s/m,
        // f = 20 Hz, 750 Hz sampling, 2 RK4 steps a sample: RK4's phase
        // error (ωh)⁴/120 per radian at ωh = 0.33 (the natural mode) is
        // ~1e-4 of the amplitude; asserted within 2e-4 relative
        let (m, k, b, f0, amp) = (2.0, 5e4, 40.0, 20.0, 50.0);
        let fs = 750.0;
        let n = 750; // one second: 20 whole periods
        let w = 2.0 * PI * f0;
        let u: Vec<f64> = (0..n).map(|i| amp * (w * i as f64 / fs).sin()).collect();
        let input = Forcing::new(u, fs, true, 2).unwrap();
        let o = linear(m, k, b);
        let ss = o.steady_state(&input, &SteadyOptions::default()).unwrap();
        let x = amp / ((k - m * w * w).powi(2) + (b * w).powi(2)).sqrt();
        let phi = (b * w).atan2(k - m * w * w);
        let want: Vec<f64> = (0..n).map(|i| x * (w * i as f64 / fs - phi).sin()).collect();
        let err = ss.response.displacement.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(err < 2e-4 * x, "max error {err:e} m of amplitude {x:e} m");
        assert!(ss.periods > 1 && ss.mismatch <= 1e-10);
        // with 4× the steps the error falls by more than 100× (h⁴: 256×)
        let fine = Forcing::new(input.samples.clone(), fs, true, 8).unwrap();
        let ssf = o.steady_state(&fine, &SteadyOptions::default()).unwrap();
        let errf = ssf.response.displacement.iter().zip(&want).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(errf * 100.0 < err, "{errf:e} at 8 steps, {err:e} at 2");
    }

    #[test]
    fn free_decay_follows_the_damped_closed_form() {
        // from y0 = 1 mm at rest with no input: y = y0 e^{−ζω t}(cos ω_d t +
        // ζ/√(1−ζ²) sin ω_d t); 1 s at 1 kHz, 4 steps a sample. RK4's phase
        // error is (ωh)⁴/120 per radian: 2.1e-8 at ωh = 0.04, times ωt = 158
        // radians, 3.4e-6 of y0 at the end; asserted within 5e-6 y0
        let (m, k, b) = (2.0, 5e4, 10.0);
        let o = linear(m, k, b);
        let input = Forcing::new(vec![0.0; 1001], 1000.0, false, 4).unwrap();
        let r = o.respond(&input, State { y: 1e-3, ..Default::default() }).unwrap();
        let wn = (k / m).sqrt();
        let zeta = b / (2.0 * (k * m).sqrt());
        let wd = wn * (1.0 - zeta * zeta).sqrt();
        for (i, y) in r.displacement.iter().enumerate() {
            let t = i as f64 / 1000.0;
            let want = 1e-3 * (-zeta * wn * t).exp() * ((wd * t).cos() + zeta / (1.0 - zeta * zeta).sqrt() * (wd * t).sin());
            assert!((y - want).abs() < 5e-9, "t {t}: {y} vs {want}");
        }
        // the energy the damper took is the stored energy lost, up to RK4's
        // own numerical dissipation (measured 8.5e-9 of it; asserted 1e-7)
        let gap = (r.energy.viscous_j + r.energy.stored_change_j).abs() / r.energy.viscous_j;
        assert!(gap < 1e-7, "energy gap {gap:e} of the dissipated");
    }

    fn benchmark_like() -> Oscillator {
        // a hardening Bouc–Wen of the benchmark's kind (β + γ < 0), values
        // chosen here: m = 2 kg, k = 1e5 N/m, α = 0.5, b = 10 N s/m, n = 1
        let bw = BoucWen { k: 1e5, alpha: 0.5, n: 1.0, beta: 800.0, gamma: -1100.0, a: 1.0, b: 10.0 };
        Oscillator::new(2.0, Element::Bw(bw)).unwrap()
    }

    fn multisine(n: usize, fs: f64, seed: u64) -> Vec<f64> {
        use rand::{Rng, SeedableRng};
        let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
        let bins: Vec<(f64, f64)> = (1..n / 2).filter(|&j| (5.0..=150.0).contains(&(j as f64 * fs / n as f64))).map(|j| (j as f64, rng.random::<f64>() * 2.0 * PI)).collect();
        let mut u: Vec<f64> = (0..n)
            .map(|i| bins.iter().map(|&(j, ph)| (2.0 * PI * j * i as f64 / n as f64 + ph).cos()).sum())
            .collect();
        let rms = (u.iter().map(|v| v * v).sum::<f64>() / n as f64).sqrt();
        u.iter_mut().for_each(|v| *v *= 50.0 / rms);
        u
    }

    #[test]
    fn over_a_periodic_steady_state_the_input_work_is_dissipated() {
        // W_u = W_b + ∮ (1 − α) k z dy. The discrete solution meets it to
        // its integration error, O(h²) at the law's kinks: measured on an
        // 8192-sample multisine 1.1e-4, 9.4e-6, 1.2e-6, 9.1e-8, 6.3e-9 at
        // 1, 2, 4, 8, 16 steps a sample. Asserted within 1e-6 at 8
        let o = benchmark_like();
        let input = Forcing::new(multisine(1024, 750.0, 7), 750.0, true, 8).unwrap();
        let ss = o.steady_state(&input, &SteadyOptions::default()).unwrap();
        let e = ss.response.energy;
        assert!(e.input_j > 0.0 && e.hysteretic_j > 0.0 && e.viscous_j > 0.0, "{e:?}");
        assert!(e.relative_imbalance().abs() < 1e-6, "imbalance {:e}: {e:?}", e.relative_imbalance());
    }

    #[test]
    fn a_degrading_element_has_no_steady_state_and_a_runaway_is_an_error() {
        use crate::hysteresis::BoucWenBaberNoori;
        let bw = BoucWen { k: 1e5, alpha: 0.5, n: 1.0, beta: 800.0, gamma: 100.0, a: 1.0, b: 10.0 };
        let worn = Oscillator::new(2.0, Element::Bwbn(BoucWenBaberNoori { bw, delta_nu: 0.1, ..Default::default() })).unwrap();
        let input = Forcing::new(multisine(256, 750.0, 1), 750.0, true, 2).unwrap();
        assert!(worn.steady_state(&input, &SteadyOptions::default()).is_err());
        // a hardening law driven far beyond its range runs away
        let o = benchmark_like();
        let big = Forcing::new(input.samples.iter().map(|u| u * 1e4).collect(), 750.0, false, 1).unwrap();
        assert!(matches!(o.respond(&big, State::default()), Err(Error::NoConvergence { .. })));
    }

    #[test]
    fn the_response_converges_at_second_order_through_the_kinks() {
        // the multisine response of the hardening Bouc–Wen against 64 steps
        // a sample: ż has kinks at ẏ = 0 and z = 0 (n = 1), so the error
        // falls about 4× (h²) per halving of the step, not 16×. Measured on
        // 8192 samples (y RMS 6.5e-4 m): 4.1e-6, 1.0e-6, 2.5e-7, 6.5e-8 m
        // RMS at 1, 2, 4, 8 steps. Asserted on 2048 samples: ≥ 3× per
        // halving, and 8 steps within 1e-7 m RMS
        let o = benchmark_like();
        let u = multisine(2048, 750.0, 3);
        let run = |s: usize| o.steady_state(&Forcing::new(u.clone(), 750.0, true, s).unwrap(), &SteadyOptions::default()).unwrap();
        let reference = run(64).response.displacement;
        let err = |s: usize| {
            let y = run(s).response.displacement;
            (y.iter().zip(&reference).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / y.len() as f64).sqrt()
        };
        let e: Vec<f64> = [2, 4, 8].iter().map(|&s| err(s)).collect();
        assert!(e[0] > 3.0 * e[1] && e[1] > 3.0 * e[2] && e[2] < 1e-7, "RMS errors at 2, 4, 8 steps: {e:?}");
    }
}
