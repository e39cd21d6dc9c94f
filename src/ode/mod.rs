//! Explicit Runge–Kutta integration of small fixed-size systems with
//! switching regimes, in three pieces that know nothing of each other's
//! internals:
//!
//! * steppers ([`Stepper`]): one step from (t, y), its error norm and its
//!   dense output. [`DormandPrince5`] (`dp5.rs`: [`dp5_step`], the 5(4) pair
//!   behind MATLAB's `ode45`, with Hairer's 4th-order continuous extension
//!   [`dp5_dense`]) and [`Rk4`] (`rk4.rs`: [`rk4_step`], the classic
//!   fixed-step method, with the cubic Hermite interpolant as dense output).
//! * step-size control (`control.rs`): a fixed step, or adaptive steps from
//!   the error norm with one law, the [`PiController`], in two
//!   configurations (after an accepted step, after a rejection)
//!   ([`StepControl`], [`dp5_new_step`]).
//! * the driver (`driver.rs`: [`integrate`]): steps a [`Switched`] system
//!   with its regimes frozen over each step; at the end of a step, guard
//!   crossings are located on the dense output (the Illinois method) and switched
//!   ([`Events::Locate`]) or switched where the step ends
//!   ([`Events::AtStepEnd`]); ends steps at the system's breakpoints;
//!   samples outputs from the dense output or lands steps on them
//!   ([`Outputs`]); and counts evaluations, accepted and rejected steps and
//!   events ([`Stats`]), in that one place. [`dp5_integrate`] is the
//!   adaptive drive with Dormand–Prince; the fixed-step RK4 ride is
//!   [`DriverOptions::fixed`] with [`Rk4`].
//!
//! Reference: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., Springer 1993, §II.1, §II.4–II.6.
//!
//! The steppers and the controller know nothing of the physics; the driver
//! knows only the [`Switched`] interface (guards, switches, breakpoints).
//! They are hand-written on arrays because for small fixed-size systems this
//! is measurably faster than the general-purpose crates (see
//! docs/decisions.md).

mod control;
mod dp5;
mod driver;
mod rk4;

pub use control::{dp5_new_step, PiController, StepControl};
pub use dp5::{dp5_dense, dp5_step, DormandPrince5, Dp5};
pub use driver::{dp5_integrate, integrate, DriverOptions, Dp5Options, Events, Outputs, Stats, LAND_TOLERANCE};
pub use rk4::{rk4_step, Rk4};

/// Right-hand side `f(t, y, dy)`.
pub trait Rhs<const N: usize> {
    /// Write `dy/dt` at `(t, y)` into `dy`.
    fn eval(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]);
}

impl<const N: usize, F: FnMut(f64, &[f64; N], &mut [f64; N])> Rhs<N> for F {
    fn eval(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        self(t, y, dy)
    }
}

/// A system with switching regimes: the right-hand side is smooth while
/// every guard is positive; a guard crossing zero is an event, located on
/// the dense output ([`Events::Locate`]; or found at the end of a step,
/// [`Events::AtStepEnd`]) and handled by [`Switched::switch`] before
/// integration goes on. This is how discontinuities (a bilinear yield, a sign change of
/// δ in the generalised Bouc–Wen law) are stepped over exactly instead of
/// being left to the error control, which would reject step after step.
pub trait Switched<const N: usize>: Rhs<N> {
    /// Number of guard functions.
    fn guard_count(&self) -> usize;
    /// Guard values at (t, y); positive while the current regimes hold.
    fn guards(&mut self, t: f64, y: &[f64; N], out: &mut [f64]);
    /// Guard `which` reached zero at (t, y): change regime, possibly snap y.
    fn switch(&mut self, t: f64, y: &mut [f64; N], which: usize);
    /// The next time after `t` at which the right-hand side loses
    /// smoothness for a known reason (a node of an interpolated input); the
    /// driver ends a step there instead of stepping across the kink.
    fn next_breakpoint(&mut self, _t: f64) -> f64 {
        f64::INFINITY
    }
    /// A step was accepted and ends at (t, y), after its switches: the
    /// next step starts here. A system with algebraic states that depend
    /// on the path within a step (the smooth laws' branches,
    /// [`crate::hysteresis::master`]) commits them here; the stages of the
    /// next step are evaluated from this point.
    fn accepted(&mut self, _t: f64, _y: &[f64; N]) {}
    /// A step attempt was rejected: the next attempt starts again from
    /// the last accepted state, and what the rejected one's stages left
    /// behind is dropped.
    fn rejected(&mut self) {}
}

/// One explicit one-step method as the driver uses it: a step attempted
/// from (t, y), its end state and error norm, and a dense output over it.
/// The driver calls [`restart`](Stepper::restart) at the start and after
/// every switch, then for each step [`attempt`](Stepper::attempt) (again
/// after a rejection), [`end`](Stepper::end) and
/// [`dense`](Stepper::dense) as needed, and [`accept`](Stepper::accept) when
/// the step is taken whole without a switch. Every evaluation goes through
/// the `f` it is given, so the driver counts them.
pub trait Stepper<const N: usize> {
    /// Start, or start over after the right-hand side changed, at (t, y):
    /// nothing evaluated before carries over.
    fn restart<F: Rhs<N>>(&mut self, f: &mut F, t: f64, y: &[f64; N]);
    /// Attempt a step of size `h` (s) from (t, y), the state of the last
    /// restart or accepted step; the error norm (≤ 1 acceptable; 0 for a
    /// method without an error estimate).
    fn attempt<F: Rhs<N>>(&mut self, f: &mut F, t: f64, y: &[f64; N], h: f64) -> f64;
    /// The state at the end of the last attempt.
    fn end(&self) -> &[f64; N];
    /// The last attempt is the new state, with the same right-hand side:
    /// keep what the next step can reuse (first same as last).
    fn accept(&mut self);
    /// The state at t + θh of the last attempt, θ ∈ [0, 1], from its start
    /// state `y0`; `f` is the step's right-hand side, for a method whose
    /// dense output needs more evaluations.
    fn dense<F: Rhs<N>>(&mut self, f: &mut F, y0: &[f64; N], theta: f64) -> [f64; N];
}

/// y + h Σ c·k over the given terms.
#[inline]
fn comb<const N: usize>(y: &[f64; N], h: f64, terms: &[(f64, &[f64; N])]) -> [f64; N] {
    let mut out = *y;
    for (c, k) in terms {
        let hc = h * c;
        for i in 0..N {
            out[i] += hc * k[i];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    // y' = [y1, -y0] (harmonic oscillator), exact: y = [sin t, cos t].
    fn osc(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -y[0];
    }

    #[test]
    fn dp5_is_fifth_order() {
        // Global error over [0, 1] must fall by ~2^5 when h halves.
        let run = |n: usize| {
            let h = 1.0 / n as f64;
            let mut y = [0.0, 1.0];
            let mut k1 = [0.0; 2];
            let mut f = osc;
            f(0.0, &y, &mut k1);
            for i in 0..n {
                let s = dp5_step(&mut f, i as f64 * h, &y, &k1, h, 1e-6, &[1e-6; 2]);
                y = s.y;
                k1 = s.k[6];
            }
            (y[0] - 1f64.sin()).abs()
        };
        let ratio = run(10) / run(20);
        // Asymptotic ratio 32; 5th order within a margin of one half-order.
        assert!(ratio > 22.0 && ratio < 45.0, "ratio {ratio}");
    }

    #[test]
    fn dense_output_matches_solution_mid_step() {
        let mut f = osc;
        let y0 = [0.0, 1.0];
        let mut k1 = [0.0; 2];
        f(0.0, &y0, &mut k1);
        let h = 0.1;
        let s = dp5_step(&mut f, 0.0, &y0, &k1, h, 1e-6, &[1e-6; 2]);
        for &th in &[0.0, 0.25, 0.5, 0.9, 1.0] {
            let y = dp5_dense(&y0, &s, h, th);
            // 4th-order interpolant: local error O(h^5) ~ 1e-5·C; 1e-7 is ample.
            assert!((y[0] - (th * h).sin()).abs() < 1e-7, "theta {th}");
        }
    }

    #[test]
    fn rk4_is_fourth_order() {
        let run = |n: usize| {
            let h = 1.0 / n as f64;
            let mut y = [0.0, 1.0];
            for i in 0..n {
                y = rk4_step(&mut osc, i as f64 * h, &y, h);
            }
            (y[0] - 1f64.sin()).abs()
        };
        let ratio = run(10) / run(20);
        assert!(ratio > 13.0 && ratio < 19.0, "ratio {ratio}");
    }
}

#[cfg(test)]
mod driver_tests {
    use super::*;

    /// A bouncing ball, y'' = −9.81 with a perfectly elastic floor: the
    /// event (y = 0) flips the velocity. Exact: period 2·sqrt(2h/g).
    struct Ball;
    impl Rhs<2> for Ball {
        fn eval(&mut self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            dy[0] = y[1];
            dy[1] = -9.81;
        }
    }
    impl Switched<2> for Ball {
        fn guard_count(&self) -> usize {
            1
        }
        fn guards(&mut self, _t: f64, y: &[f64; 2], out: &mut [f64]) {
            out[0] = y[0];
        }
        fn switch(&mut self, _t: f64, y: &mut [f64; 2], _which: usize) {
            y[0] = 0.0;
            y[1] = y[1].abs();
        }
    }

    #[test]
    fn bouncing_ball_keeps_its_height_and_period() {
        let opts = Dp5Options { rtol: 1e-10, atol: [1e-12; 2], h_max: 0.1, max_steps: 100_000 };
        let period = 2.0 * (2.0f64 / 9.81).sqrt();
        let mut heights = Vec::new();
        let times: Vec<f64> = (0..=10).map(|i| i as f64 * period + 0.5 * period).collect();
        let (_, st) = dp5_integrate(&mut Ball, 0.0, [1.0, 0.0], 10.75 * period, &opts, &mut times.into_iter(), &mut |_, _, y| {
            heights.push(y[0])
        })
        .unwrap();
        // at half periods the ball is at its apex... except it starts at the
        // apex, so at (i + 1/2) periods it is on the floor, height 0
        for h in &heights {
            assert!(h.abs() < 1e-8, "{heights:?}");
        }
        assert_eq!(st.events, 11);
    }
}
