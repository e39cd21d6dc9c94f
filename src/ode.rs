//! Explicit Runge–Kutta integration on fixed-size states.
//!
//! * [`dp5_step`]: one Dormand–Prince 5(4) step (the pair behind MATLAB's
//!   `ode45`), with the embedded error estimate and the stages needed for
//!   [`dp5_dense`], Hairer's 4th-order continuous extension.
//! * [`rk4_step`]: the classic fixed-step 4th-order method.
//! * [`dp5_integrate`]: the adaptive driver: PI step-size control
//!   ([`dp5_new_step`] after a rejection), breakpoints, event location by
//!   bisection on the dense output for a [`Switched`] system, and output at
//!   given times. The fixed-step RK4 ride (a comparison method) has its own
//!   short loop in `vehicle::model::simulate`, which switches regimes at
//!   the end of the step without locating the event.
//!
//! Reference: E. Hairer, S. P. Nørsett, G. Wanner, *Solving Ordinary
//! Differential Equations I*, 2nd ed., Springer 1993, §II.5 (Table 5.2) and
//! §II.6 (dense output of DOPRI5).
//!
//! The steppers know nothing of the physics; the driver knows only the
//! [`Switched`] interface (guards, switches, breakpoints). They are hand-written on arrays
//! because for small fixed-size systems this is measurably faster than the
//! general-purpose crates (see docs/decisions.md).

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
    /// RMS of the error estimate scaled by `atol + rtol·max(|y0|, |y1|)`;
    /// the step is acceptable when `err <= 1`.
    pub err: f64,
}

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

/// One Dormand–Prince 5(4) step of size `h` from `(t, y)` with `k1 = f(t, y)`.
pub fn dp5_step<const N: usize, F: Rhs<N>>(
    f: &mut F,
    t: f64,
    y: &[f64; N],
    k1: &[f64; N],
    h: f64,
    rtol: f64,
    atol: &[f64; N],
) -> Dp5<N> {
    let mut k = [[0.0; N]; 7];
    k[0] = *k1;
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
    let mut acc = 0.0;
    for i in 0..N {
        let e = h
            * (E1 * k[0][i] + E3 * k[2][i] + E4 * k[3][i] + E5 * k[4][i] + E6 * k[5][i] + E7 * k[6][i]);
        let sc = atol[i] + rtol * y[i].abs().max(y7[i].abs());
        acc += (e / sc) * (e / sc);
    }
    Dp5 { y: y7, k, err: (acc / N as f64).sqrt() }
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

/// Standard step-size update for an order-5 pair: `h·clamp(0.9·err^(-1/5), 0.2, 5)`.
pub fn dp5_new_step(h: f64, err: f64) -> f64 {
    let fac = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
    h * fac
}

/// One classic RK4 step of size `h` from `(t, y)`.
pub fn rk4_step<const N: usize, F: Rhs<N>>(f: &mut F, t: f64, y: &[f64; N], h: f64) -> [f64; N] {
    let mut k1 = [0.0; N];
    let mut k2 = [0.0; N];
    let mut k3 = [0.0; N];
    let mut k4 = [0.0; N];
    f.eval(t, y, &mut k1);
    f.eval(t + 0.5 * h, &comb(y, h, &[(0.5, &k1)]), &mut k2);
    f.eval(t + 0.5 * h, &comb(y, h, &[(0.5, &k2)]), &mut k3);
    f.eval(t + h, &comb(y, h, &[(1.0, &k3)]), &mut k4);
    comb(y, h, &[(1.0 / 6.0, &k1), (1.0 / 3.0, &k2), (1.0 / 3.0, &k3), (1.0 / 6.0, &k4)])
}

/// A system with switching regimes: the right-hand side is smooth while
/// every guard is positive; a guard crossing zero is an event, located on
/// the dense output and handled by [`Switched::switch`] before integration
/// goes on. This is how discontinuities (a bilinear yield, a sign change of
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
}

/// Settings of the adaptive Dormand–Prince driver.
#[derive(Debug, Clone, PartialEq)]
pub struct Dp5Options<const N: usize> {
    /// Relative tolerance (–).
    pub rtol: f64,
    /// Absolute tolerance per component (units of each state).
    pub atol: [f64; N],
    /// Largest step (s).
    pub h_max: f64,
    /// Most steps (accepted + rejected) before giving up.
    pub max_steps: u64,
}

/// Counters of an integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Dp5Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Events handled.
    pub events: u64,
}

/// Integrate from (t0, y0) to t1 with adaptive DOPRI5, locating guard
/// crossings, and call `observe(t, y)` at every time of `out_times`
/// (increasing, within [t0, t1]) from the dense output. Returns the state at
/// t1 and the counters (`observe` gets the system too, for derived
/// outputs in its current regimes), or an error message when the step size collapses or
/// `max_steps` is exceeded.
pub fn dp5_integrate<const N: usize, S: Switched<N>>(
    sys: &mut S,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    opts: &Dp5Options<N>,
    out_times: &mut dyn Iterator<Item = f64>,
    observe: &mut dyn FnMut(&mut S, f64, &[f64; N]),
) -> Result<([f64; N], Dp5Stats), String> {
    let mut st = Dp5Stats::default();
    let ng = sys.guard_count();
    let mut g0 = vec![0.0; ng];
    let mut g1 = vec![0.0; ng];
    let mut g_mid = vec![0.0; ng];
    let mut t = t0;
    let mut y = y0;
    let mut k1 = [0.0; N];
    sys.eval(t, &y, &mut k1);
    st.rhs_evaluations += 1;
    sys.guards(t, &y, &mut g0);
    let mut next_out = out_times.next();
    while let Some(to) = next_out {
        if to > t0 {
            break;
        }
        observe(sys, to, &y);
        next_out = out_times.next();
    }
    let mut h = (opts.h_max).min((t1 - t0).abs()).min(1e-3);
    let tiny = 1e-14 * (1.0 + t1.abs());
    // PI step-size control (Hairer & Wanner's DOPRI5: β = 0.04) and no
    // growth right after a rejection: fewer rejections where the forcing
    // has kinks (a C¹ track interpolant has them at every node)
    let mut err_old: f64 = 1e-4;
    let mut last_rejected = false;
    while t < t1 {
        if st.accepted + st.rejected >= opts.max_steps {
            return Err(format!("more than {} steps at t = {t:.6} s", opts.max_steps));
        }
        let mut hh = h.min(t1 - t).min(opts.h_max);
        let bp = sys.next_breakpoint(t);
        if bp > t + tiny && bp < t + hh {
            hh = bp - t;
        }
        let step = {
            let mut counted = |tt: f64, yy: &[f64; N], dy: &mut [f64; N]| sys.eval(tt, yy, dy);
            dp5_step(&mut counted, t, &y, &k1, hh, opts.rtol, &opts.atol)
        };
        st.rhs_evaluations += 6;
        if !(step.err <= 1.0) {
            st.rejected += 1;
            last_rejected = true;
            h = dp5_new_step(hh, if step.err.is_finite() { step.err } else { 1e10 });
            if h < tiny {
                return Err(format!("step size underflow at t = {t:.6} s"));
            }
            continue;
        }
        // events: the earliest guard crossing inside the step
        sys.guards(t + hh, &step.y, &mut g1);
        let mut first: Option<(usize, f64)> = None;
        for i in 0..ng {
            if g0[i] >= 0.0 && g1[i] < 0.0 {
                // bisection on the dense output for this guard
                let (mut lo, mut hi) = (0.0f64, 1.0f64);
                for _ in 0..50 {
                    let mid = 0.5 * (lo + hi);
                    let ym = dp5_dense(&y, &step, hh, mid);
                    sys.guards(t + mid * hh, &ym, &mut g_mid);
                    if g_mid[i] >= 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                    if (hi - lo) * hh < 1e-13 * (1.0 + t.abs()) {
                        break;
                    }
                }
                if first.is_none_or(|(_, th)| hi < th) {
                    first = Some((i, hi));
                }
            }
        }
        let (t_new, mut y_new, event) = match first {
            Some((i, th)) => (t + th * hh, dp5_dense(&y, &step, hh, th), Some(i)),
            None => (t + hh, step.y, None),
        };
        // outputs inside the accepted (possibly truncated) step
        while let Some(to) = next_out {
            if to > t_new + tiny {
                break;
            }
            let th = ((to - t) / hh).clamp(0.0, 1.0);
            observe(sys, to, &dp5_dense(&y, &step, hh, th));
            next_out = out_times.next();
        }
        st.accepted += 1;
        match event {
            Some(i) => {
                st.events += 1;
                sys.switch(t_new, &mut y_new, i);
                // every other guard that crossed at the same instant (e.g.
                // symmetric elements on identical rails) switches too
                sys.guards(t_new, &y_new, &mut g1);
                for j in 0..ng {
                    if j != i && g0[j] >= 0.0 && g1[j] <= 0.0 {
                        st.events += 1;
                        sys.switch(t_new, &mut y_new, j);
                    }
                }
                sys.eval(t_new, &y_new, &mut k1);
                st.rhs_evaluations += 1;
                // keep the step size: the regime change is not a reason to shrink it
                h = hh.max(tiny * 10.0);
            }
            None => {
                k1 = step.k[6];
                let err = step.err.max(1e-10);
                let mut fac = 0.9 * err.powf(-0.17) * err_old.powf(0.04);
                fac = fac.clamp(0.2, if last_rejected { 1.0 } else { 10.0 });
                err_old = err;
                h = hh * fac;
            }
        }
        t = t_new;
        y = y_new;
        last_rejected = false;
        sys.guards(t, &y, &mut g0);
    }
    Ok((y, st))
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
