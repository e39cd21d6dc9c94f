//! The classic 4th-order Runge–Kutta method: one step ([`rk4_step`], 4
//! evaluations) and its [`Stepper`] ([`Rk4`]), which has no error estimate
//! (it is driven with a fixed step) and the cubic Hermite interpolant of
//! the step's end points as dense output (3rd order; it costs f at the end
//! of the step, evaluated only when asked for and then reused as the next
//! step's k1).
//!
//! Reference: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., Springer 1993, §II.1 (Table 1.2) and
//! §II.6 (Hermite interpolation, eq. 6.7).

use super::{comb, Rhs, Stepper};

/// Stages 2–4 and the update of an RK4 step from `(t, y)` with `k1 = f(t, y)`.
#[inline]
fn rk4_from<const N: usize, F: Rhs<N>>(f: &mut F, t: f64, y: &[f64; N], k1: &[f64; N], h: f64) -> [f64; N] {
    let mut k2 = [0.0; N];
    let mut k3 = [0.0; N];
    let mut k4 = [0.0; N];
    f.eval(t + 0.5 * h, &comb(y, h, &[(0.5, k1)]), &mut k2);
    f.eval(t + 0.5 * h, &comb(y, h, &[(0.5, &k2)]), &mut k3);
    f.eval(t + h, &comb(y, h, &[(1.0, &k3)]), &mut k4);
    comb(y, h, &[(1.0 / 6.0, k1), (1.0 / 3.0, &k2), (1.0 / 3.0, &k3), (1.0 / 6.0, &k4)])
}

/// One classic RK4 step of size `h` from `(t, y)` (4 evaluations of `f`).
pub fn rk4_step<const N: usize, F: Rhs<N>>(f: &mut F, t: f64, y: &[f64; N], h: f64) -> [f64; N] {
    let mut k1 = [0.0; N];
    f.eval(t, y, &mut k1);
    rk4_from(f, t, y, &k1, h)
}

/// The classic RK4 [`Stepper`]: [`rk4_step`]; error estimate 0 (drive it
/// with [`StepControl::Fixed`](super::StepControl::Fixed)); dense output
/// the cubic Hermite interpolant through (t, y0, k1) and (t + h, y1, f(t + h, y1)).
/// Costs 4 evaluations per step, plus 1 in a step whose dense output is
/// used (that one is the next step's k1 unless a switch intervenes).
#[derive(Debug, Clone)]
pub struct Rk4<const N: usize> {
    /// f at the start of the current step, valid when `k1_valid`.
    k1: [f64; N],
    k1_valid: bool,
    /// The last attempted step: start time (s), size (s), end state.
    t: f64,
    h: f64,
    y1: [f64; N],
    /// f(t + h, y1), valid when `k_end_valid`.
    k_end: [f64; N],
    k_end_valid: bool,
}

impl<const N: usize> Rk4<N> {
    /// A stepper with nothing carried over.
    pub fn new() -> Self {
        Rk4 { k1: [0.0; N], k1_valid: false, t: 0.0, h: 0.0, y1: [0.0; N], k_end: [0.0; N], k_end_valid: false }
    }
}

impl<const N: usize> Default for Rk4<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Stepper<N> for Rk4<N> {
    fn restart<F: Rhs<N>>(&mut self, _f: &mut F, _t: f64, _y: &[f64; N]) {
        // k1 is evaluated by the next attempt
        self.k1_valid = false;
    }

    fn attempt<F: Rhs<N>>(&mut self, f: &mut F, t: f64, y: &[f64; N], h: f64) -> f64 {
        if !self.k1_valid {
            f.eval(t, y, &mut self.k1);
            self.k1_valid = true;
        }
        self.y1 = rk4_from(f, t, y, &self.k1, h);
        self.t = t;
        self.h = h;
        self.k_end_valid = false;
        0.0
    }

    fn end(&self) -> &[f64; N] {
        &self.y1
    }

    fn accept(&mut self) {
        self.k1_valid = self.k_end_valid;
        if self.k_end_valid {
            self.k1 = self.k_end;
        }
    }

    fn dense<F: Rhs<N>>(&mut self, f: &mut F, y0: &[f64; N], theta: f64) -> [f64; N] {
        if !self.k_end_valid {
            f.eval(self.t + self.h, &self.y1, &mut self.k_end);
            self.k_end_valid = true;
        }
        // Hermite basis on [0, 1]: h00 = (1 + 2θ)(1 − θ)², h10 = θ(1 − θ)²,
        // h01 = θ²(3 − 2θ), h11 = θ²(θ − 1)
        let th1 = 1.0 - theta;
        let (h00, h10) = ((1.0 + 2.0 * theta) * th1 * th1, theta * th1 * th1);
        let (h01, h11) = (theta * theta * (3.0 - 2.0 * theta), theta * theta * (theta - 1.0));
        let mut out = [0.0; N];
        for i in 0..N {
            out[i] = h00 * y0[i] + h01 * self.y1[i] + self.h * (h10 * self.k1[i] + h11 * self.k_end[i]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    // y' = A y with A = [[0, 1], [−4, −0.4]] (a damped oscillator), exact
    // solution by the matrix exponential of a 2×2 (eigenvalues −0.2 ± iω).
    fn lin(_t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
        dy[0] = y[1];
        dy[1] = -4.0 * y[0] - 0.4 * y[1];
    }

    fn exact(t: f64) -> [f64; 2] {
        // y(0) = [1, 0]: y = e^{−0.2t}(cos ωt + 0.2/ω sin ωt), ω² = 4 − 0.04
        let w = (4.0f64 - 0.04).sqrt();
        let e = (-0.2 * t).exp();
        let y = e * ((w * t).cos() + 0.2 / w * (w * t).sin());
        let yd = e * (-(w * w + 0.04) / w * (w * t).sin());
        [y, yd]
    }

    fn error_with(n: usize) -> f64 {
        let h = 2.0 / n as f64;
        let mut s = Rk4::new();
        let mut f = lin;
        let mut y = [1.0, 0.0];
        s.restart(&mut f, 0.0, &y);
        for i in 0..n {
            assert_eq!(s.attempt(&mut f, i as f64 * h, &y, h), 0.0);
            y = *s.end();
            s.accept();
        }
        let e = exact(2.0);
        (y[0] - e[0]).abs().max((y[1] - e[1]).abs())
    }

    #[test]
    fn fixed_step_rk4_converges_at_fourth_order() {
        // Halving h divides the global error by 2^4 = 16 (asymptotically).
        let (e1, e2, e3) = (error_with(20), error_with(40), error_with(80));
        for r in [e1 / e2, e2 / e3] {
            assert!(r > 14.5 && r < 17.5, "errors {e1:e} {e2:e} {e3:e}");
        }
    }

    #[test]
    fn the_stepper_takes_the_steps_of_rk4_step() {
        let mut f = lin;
        let mut s = Rk4::new();
        let mut y = [1.0, 0.0];
        let mut y_ref = y;
        for i in 0..7 {
            let t = 0.13 * i as f64;
            s.attempt(&mut f, t, &y, 0.13);
            y = *s.end();
            // every other step asks for the dense output: then k1 is carried over
            if i % 2 == 0 {
                s.dense(&mut f, &y, 0.5);
            }
            s.accept();
            y_ref = rk4_step(&mut f, t, &y_ref, 0.13);
            assert_eq!(y, y_ref, "step {i}");
        }
    }

    #[test]
    fn hermite_dense_output_is_third_order_and_hits_the_end_points() {
        let mut f = lin;
        let y0 = [1.0, 0.0];
        let mut worst = |h: f64| {
            let mut s = Rk4::new();
            s.attempt(&mut f, 0.0, &y0, h);
            let y1 = *s.end();
            assert_eq!(s.dense(&mut f, &y0, 0.0), y0);
            assert_eq!(s.dense(&mut f, &y0, 1.0), y1);
            (1..10).map(|j| j as f64 / 10.0).map(|th| (s.dense(&mut f, &y0, th)[0] - exact(th * h)[0]).abs()).fold(0.0, f64::max)
        };
        // local error of the cubic interpolant O(h^4): ratio 16 per halving
        let r = worst(0.1) / worst(0.05);
        assert!(r > 12.0 && r < 20.0, "ratio {r}");
    }
}
