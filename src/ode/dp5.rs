//! The Dormand–Prince 5(4) pair (the pair behind MATLAB's `ode45`): one step
//! with its embedded error estimate ([`dp5_step`]), Hairer's 4th-order
//! continuous extension ([`dp5_dense`]), and the [`Stepper`] that the driver
//! uses ([`DormandPrince5`], first-same-as-last: 6 evaluations per step).
//!
//! Reference: J. R. Dormand, P. J. Prince, J. Comput. Appl. Math. 6 (1980)
//! 19–26; E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., Springer 1993, §II.5 (Table 5.2) and
//! §II.6 (dense output of DOPRI5).

use super::{comb, Rhs, Stepper};

const C2: f64 = 1.0 / 5.0;
const C3: f64 = 3.0 / 10.0;
const C4: f64 = 4.0 / 5.0;
const C5: f64 = 8.0 / 9.0;
const A21: f64 = 1.0 / 5.0;
const A31: f64 = 3.0 / 40.0;
const A32: f64 = 9.0 / 40.0;
const A41: f64 = 44.0 / 45.0;
const A42: f64 = -56.0 / 15.0;
const A43: f64 = 32.0 / 9.0;
const A51: f64 = 19372.0 / 6561.0;
const A52: f64 = -25360.0 / 2187.0;
const A53: f64 = 64448.0 / 6561.0;
const A54: f64 = -212.0 / 729.0;
const A61: f64 = 9017.0 / 3168.0;
const A62: f64 = -355.0 / 33.0;
const A63: f64 = 46732.0 / 5247.0;
const A64: f64 = 49.0 / 176.0;
const A65: f64 = -5103.0 / 18656.0;
const A71: f64 = 35.0 / 384.0;
const A73: f64 = 500.0 / 1113.0;
const A74: f64 = 125.0 / 192.0;
const A75: f64 = -2187.0 / 6784.0;
const A76: f64 = 11.0 / 84.0;
const E1: f64 = 71.0 / 57600.0;
const E3: f64 = -71.0 / 16695.0;
const E4: f64 = 71.0 / 1920.0;
const E5: f64 = -17253.0 / 339200.0;
const E6: f64 = 22.0 / 525.0;
const E7: f64 = -1.0 / 40.0;
const D1: f64 = -12715105075.0 / 11282082432.0;
const D3: f64 = 87487479700.0 / 32700410799.0;
const D4: f64 = -10690763975.0 / 1880347072.0;
const D5: f64 = 701980252875.0 / 199316789632.0;
const D6: f64 = -1453857185.0 / 822651844.0;
const D7: f64 = 69997945.0 / 29380423.0;

/// The outcome of one Dormand–Prince step.
#[derive(Debug, Clone, Copy)]
pub struct Dp5<const N: usize> {
    /// 5th-order solution at `t + h`.
    pub y: [f64; N],
    /// Stages k1…k7 (k7 = f(t + h, y), reusable as the next k1: FSAL).
    pub k: [[f64; N]; 7],
    /// RMS of the error estimate scaled by `atol + rtol·max(|y0|, |y1|)`
    /// over the components whose `atol` is finite (an infinite `atol`
    /// leaves a component out of error control); the step is acceptable
    /// when `err <= 1`.
    pub err: f64,
}

/// One Dormand–Prince 5(4) step of size `h` from `(t, y)` with `k1 = f(t, y)`
/// (6 evaluations of `f`: k2…k7).
pub fn dp5_step<const N: usize, F: Rhs<N>>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
    rtol: f64,
    atol: &[f64; N],
) -> Dp5<N> {
    let mut step = Dp5 { y: [0.0; N], k: [[0.0; N]; 7], err: 0.0 };
    step.k[0] = *k1;
    dp5_stages(f, t, y, h, rtol, atol, &mut step);
    step
}

/// [`dp5_step`] in place: k1 in `step.k[0]`, the rest of `step` written.
#[inline]
fn dp5_stages<const N: usize, F: Rhs<N>>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    h: f64,
    rtol: f64,
    atol: &[f64; N],
    step: &mut Dp5<N>,
) {
    let k = &mut step.k;
    let y2 = comb(y, h, &[(A21, &k[0])]);
    f.eval(t + C2 * h, &y2, &mut k[1]);
    let y3 = comb(y, h, &[(A31, &k[0]), (A32, &k[1])]);
    f.eval(t + C3 * h, &y3, &mut k[2]);
    let y4 = comb(y, h, &[(A41, &k[0]), (A42, &k[1]), (A43, &k[2])]);
    f.eval(t + C4 * h, &y4, &mut k[3]);
    let y5 = comb(y, h, &[(A51, &k[0]), (A52, &k[1]), (A53, &k[2]), (A54, &k[3])]);
    f.eval(t + C5 * h, &y5, &mut k[4]);
    let y6 = comb(y, h, &[(A61, &k[0]), (A62, &k[1]), (A63, &k[2]), (A64, &k[3]), (A65, &k[4])]);
    f.eval(t + h, &y6, &mut k[5]);
    let y7 = comb(y, h, &[(A71, &k[0]), (A73, &k[2]), (A74, &k[3]), (A75, &k[4]), (A76, &k[5])]);
    f.eval(t + h, &y7, &mut k[6]);
    let (mut acc, mut controlled) = (0.0, 0usize);
    for i in 0..N {
        if atol[i] == f64::INFINITY {
            continue;
        }
        let e = h
            * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] + E6 * k[5][i] + E7 * k[6][i]);
        let sc = atol[i] + rtol * y[i].abs().max(y7[i].abs());
        acc += (e / sc) * (e / sc);
        controlled += 1;
    }
    step.y = y7;
    step.err = (acc / controlled.max(1) as f64).sqrt();
}

/// Hairer's continuous extension of a DOPRI5 step: the solution at
/// `t + θh`, `θ ∈ [0, 1]`, 4th-order accurate.
pub fn dp5_dense<const N: usize>(y0: &[f64; N], step: &Dp5<N>, h: f64, theta: f64) -> [f64; N] {
    let k = &step.k;
    let th1 = 1.0 - theta;
    let mut out = [0.0; N];
    for i in 0..N {
        let r2 = step.y[i] - y0[i];
        let r3 = h * k[0][i] - r2;
        let r4 = r2 - h * k[6][i] - r3;
        let r5 = h * (D1 * k[0][i] + D3 * k[2][i] + D4 * k[3][i] + D5 * k[4][i] + D6 * k[5][i] + D7 * k[6][i]);
        out[i] = y0[i] + theta * (r2 + th1 * (r3 + theta * (r4 + th1 * r5)));
    }
    out
}

/// The Dormand–Prince 5(4) [`Stepper`]: [`dp5_step`] with the error norm of
/// its tolerances, [`dp5_dense`] as dense output, and k7 of an accepted step
/// kept as the next k1 (FSAL). Costs 1 evaluation at every (re)start and 6
/// per attempted step.
#[derive(Debug, Clone)]
pub struct DormandPrince5<const N: usize> {
    /// Relative tolerance of the error norm (–).
    pub rtol: f64,
    /// Absolute tolerance per component (units of each state).
    pub atol: [f64; N],
    /// The last attempted step (its k[0]: f at the start of the next
    /// attempt) and its size (s).
    step: Dp5<N>,
    h: f64,
}

impl<const N: usize> DormandPrince5<N> {
    /// A stepper with these tolerances (the error norm of [`Dp5::err`]).
    pub fn new(rtol: f64, atol: [f64; N]) -> Self {
        DormandPrince5 { rtol, atol, step: Dp5 { y: [0.0; N], k: [[0.0; N]; 7], err: 0.0 }, h: 0.0 }
    }
}

impl<const N: usize> Stepper<N> for DormandPrince5<N> {
    fn restart<F: Rhs<N>>(&mut self, f: &mut F, t: f64, y: &[f64; N]) {
        f.eval(t, y, &mut self.step.k[0]);
    }

    fn attempt<F: Rhs<N>>(&mut self, f: &mut F, t: f64, y: &[f64; N], h: f64) -> f64 {
        dp5_stages(f, t, y, h, self.rtol, &self.atol, &mut self.step);
        self.h = h;
        self.step.err
    }

    fn end(&self) -> &[f64; N] {
        &self.step.y
    }

    fn accept(&mut self) {
        self.step.k[0] = self.step.k[6];
    }

    fn dense<F: Rhs<N>>(&mut self, _f: &mut F, y0: &[f64; N], theta: f64) -> [f64; N] {
        dp5_dense(y0, &self.step, self.h, theta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Integrate y' = λy over [0, 1] from y = 1 with the adaptive driver
    /// and the given rtol; the error against exp(λ).
    fn exp_error(lambda: f64, rtol: f64) -> (f64, u64) {
        use crate::ode::{integrate, DriverOptions};
        struct Lin(f64);
        impl Rhs<1> for Lin {
            fn eval(&mut self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
                dy[0] = self.0 * y[0];
            }
        }
        impl crate::ode::Switched<1> for Lin {
            fn guard_count(&self) -> usize {
                0
            }
            fn guards(&mut self, _t: f64, _y: &[f64; 1], _out: &mut [f64]) {}
            fn switch(&mut self, _t: f64, _y: &mut [f64; 1], _which: usize) {}
        }
        let mut stepper = DormandPrince5::new(rtol, [0.0]);
        let opts = DriverOptions::adaptive(1.0, 100_000);
        let (y, st) =
            integrate(&mut stepper, &mut Lin(lambda), 0.0, [1.0], 1.0, &opts, &mut std::iter::empty(), &mut |_, _, _| {})
                .unwrap();
        ((y[0] - lambda.exp()).abs() / lambda.exp(), st.accepted)
    }

    #[test]
    fn adaptive_error_follows_the_tolerance_as_a_fifth_order_method() {
        // Local error per unit step ∝ tol and h ∝ tol^(1/5): the global error
        // of an order-5 method falls about as tol (more steps, each a little
        // under tol); what must hold: it falls by at least 2^4 when tol
        // falls by 2^5, and the step count grows by about 2 (2^(5/5)).
        let (e1, n1) = exp_error(-2.0, 1e-6);
        let (e2, n2) = exp_error(-2.0, 1e-6 / 32.0);
        assert!(e1 < 1e-5 && e2 < e1 / 16.0 && e2 > e1 / 64.0, "errors {e1:e} → {e2:e}");
        // (the first steps ramp up from 1 ms whatever the tolerance)
        let growth = n2 as f64 / n1 as f64;
        assert!(growth > 1.4 && growth < 2.8, "steps {n1} → {n2}");
    }

    #[test]
    fn fixed_step_error_ratio_is_two_to_the_fifth() {
        // y' = λy with fixed steps: the global error falls by 2^5 per halving.
        let run = |n: usize| {
            let h = 1.0 / n as f64;
            let mut f = |_t: f64, y: &[f64; 1], dy: &mut [f64; 1]| dy[0] = -2.0 * y[0];
            let mut s = DormandPrince5::new(1e-6, [1e-6]);
            let mut y = [1.0];
            s.restart(&mut f, 0.0, &y);
            for i in 0..n {
                s.attempt(&mut f, i as f64 * h, &y, h);
                y = *s.end();
                s.accept();
            }
            (y[0] - (-2.0f64).exp()).abs()
        };
        let ratio = run(16) / run(32);
        assert!(ratio > 26.0 && ratio < 40.0, "ratio {ratio}");
    }

    #[test]
    fn the_stepper_is_dp5_step_and_dp5_dense() {
        let mut f = |_t: f64, y: &[f64; 2], dy: &mut [f64; 2]| {
            dy[0] = y[1];
            dy[1] = -y[0];
        };
        let y0 = [0.3, 1.0];
        let mut k1 = [0.0; 2];
        f(0.0, &y0, &mut k1);
        let want = dp5_step(&mut f, 0.0, &y0, &k1, 0.2, 1e-6, &[1e-8; 2]);
        let mut s = DormandPrince5::new(1e-6, [1e-8; 2]);
        s.restart(&mut f, 0.0, &y0);
        assert_eq!(s.attempt(&mut f, 0.0, &y0, 0.2).to_bits(), want.err.to_bits());
        assert_eq!(*s.end(), want.y);
        assert_eq!(s.dense(&mut f, &y0, 0.3), dp5_dense(&y0, &want, 0.2, 0.3));
        s.accept();
        assert_eq!(s.step.k[0], want.k[6]);
    }
}
