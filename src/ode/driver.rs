//! The driver: integrate a [`Switched`] system with any [`Stepper`] and a
//! [`StepControl`], with its regimes frozen over each step, guard crossings
//! handled at the end of the step (located on the dense output, or not),
//! steps ended at the system's breakpoints, outputs sampled, and the work
//! counted ([`Stats`]: the only place where evaluations, steps and events
//! are counted).

use super::control::Controller;
use super::{DormandPrince5, Rhs, StepControl, Stepper, Switched};

/// Counters of an integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: u64,
    /// Rejected steps.
    pub rejected: u64,
    /// Right-hand-side evaluations.
    pub rhs_evaluations: u64,
    /// Events handled (regime switches).
    pub events: u64,
}

/// What the driver does when guards cross zero over a step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Events {
    /// Locate the earliest crossing (a guard ≥ 0 at the start of the step and
    /// < 0 at its end) on the dense output by the Illinois method (a
    /// bracketing secant, `locate_root`; to 1e-13·(1 + |t|) s, at most 50
    /// guard evaluations), end the step there and switch it, then every
    /// other guard that was ≥ 0 at the start and is ≤ 0 there.
    Locate,
    /// Switch, in index order, every guard that is < 0 at the end of the
    /// step (guards evaluated once, before the switches): the event is not
    /// located, the step is not cut.
    AtStepEnd,
}

/// Where outputs come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Outputs {
    /// From the dense output of the step that contains the output time (up
    /// to 1e-14·(1 + |t1|) s past its end), in that step's regimes, before any
    /// switch at its end; output times do not cut steps.
    Interpolate,
    /// Steps are cut to end on output times; an output is the state at the
    /// end of its step, after the step's switches. A time within
    /// [`LAND_TOLERANCE`] of the current one counts as reached (also t1).
    Land,
}

/// How close (s) a landed step must come to an output time, or to t1.
pub const LAND_TOLERANCE: f64 = 1e-12;

/// Settings of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriverOptions {
    /// Step sizes.
    pub control: StepControl,
    /// Guard crossings.
    pub events: Events,
    /// Outputs.
    pub outputs: Outputs,
    /// End a step at [`Switched::next_breakpoint`] instead of stepping over it.
    pub breakpoints: bool,
    /// Most steps (accepted + rejected) before giving up.
    pub max_steps: u64,
}

impl DriverOptions {
    /// The adaptive drive of rides and sweeps: [`StepControl::dopri5`] with
    /// steps of at most `h_max` (s), located events, breakpoints, outputs
    /// from the dense output, at most `max_steps` steps.
    pub fn adaptive(h_max: f64, max_steps: u64) -> Self {
        DriverOptions {
            control: StepControl::dopri5(h_max),
            events: Events::Locate,
            outputs: Outputs::Interpolate,
            breakpoints: true,
            max_steps,
        }
    }

    /// The fixed-step comparison drive: steps of `h` (s) cut to land on
    /// output times, switches at the end of a step (not located), no
    /// breakpoints, no step budget.
    pub fn fixed(h: f64) -> Self {
        DriverOptions {
            control: StepControl::Fixed { h },
            events: Events::AtStepEnd,
            outputs: Outputs::Land,
            breakpoints: false,
            max_steps: u64::MAX,
        }
    }
}

/// The right-hand side, counting its evaluations.
struct Counted<'a, S> {
    sys: &'a mut S,
    evaluations: u64,
}

impl<const N: usize, S: Rhs<N>> Rhs<N> for Counted<'_, S> {
    #[inline]
    fn eval(&mut self, t: f64, y: &[f64; N], dy: &mut [f64; N]) {
        self.evaluations += 1;
        self.sys.eval(t, y, dy)
    }
}

/// Integrate `sys` from (t0, y0) to t1 with `stepper`, handling guard
/// crossings and breakpoints as `opts` says, and call `observe(sys, t, y)`
/// at every time of `out_times` (increasing, within [t0, t1]; `observe`
/// gets the system too, for derived outputs in its current regimes).
/// Returns the state at t1 and the counters, or an error message when the
/// step size collapses or `max_steps` is exceeded.
#[allow(clippy::too_many_arguments)]
pub fn integrate<const N: usize, S: Switched<N>, M: Stepper<N>, I: Iterator<Item = f64> + ?Sized>(
    stepper: &mut M,
    sys: &mut S,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    opts: &DriverOptions,
    out_times: &mut I,
    observe: &mut dyn FnMut(&mut S, f64, &[f64; N]),
) -> Result<([f64; N], Stats), String> {
    // time resolution: breakpoints and outputs this close are reached
    let tiny = 1e-14 * (1.0 + t1.abs());
    let locate = opts.events == Events::Locate;
    let land = opts.outputs == Outputs::Land;
    // how close ahead the end, or an output between steps, counts as reached
    let reach = if land { LAND_TOLERANCE } else { 0.0 };
    let mut ctl = Controller::new(opts.control, t0, t1, tiny);
    let mut st = Stats::default();
    let mut f = Counted { sys, evaluations: 0 };
    let ng = f.sys.guard_count();
    let mut g0 = vec![0.0; ng];
    let mut g1 = vec![0.0; ng];
    let mut g_mid = vec![0.0; ng];
    let mut t = t0;
    let mut y = y0;
    stepper.restart(&mut f, t, &y);
    // a system without guards is not asked for them
    let guarded = ng > 0;
    if locate && guarded {
        f.sys.guards(t, &y, &mut g0);
    }
    let mut next_out = out_times.next();
    while let Some(to) = next_out {
        if to > t0 + reach {
            break;
        }
        observe(f.sys, to, &y);
        next_out = out_times.next();
    }
    while t + reach < t1 {
        if st.accepted + st.rejected >= opts.max_steps {
            return Err(format!("more than {} steps at t = {t:.6} s", opts.max_steps));
        }
        let mut hh = ctl.proposal(t1 - t);
        if opts.breakpoints {
            let bp = f.sys.next_breakpoint(t);
            if bp > t + tiny && bp < t + hh {
                hh = bp - t;
            }
        }
        if let (true, Some(to)) = (land, next_out) {
            hh = hh.min(to - t);
        }
        let err = stepper.attempt(&mut f, t, &y, hh);
        if !ctl.acceptable(err) {
            st.rejected += 1;
            f.sys.rejected();
            if !ctl.rejected(hh, err) {
                return Err(format!("step size underflow at t = {t:.6} s"));
            }
            continue;
        }
        // events: the earliest guard crossing inside the step
        if guarded {
            f.sys.guards(t + hh, stepper.end(), &mut g1);
        }
        let mut first: Option<(usize, f64)> = None;
        if locate {
            for i in 0..ng {
                if g0[i] >= 0.0 && g1[i] < 0.0 {
                    let hi = locate_root(g0[i], g1[i], hh / (1e-13 * (1.0 + t.abs())), &mut |th| {
                        let ym = stepper.dense(&mut f, &y, th);
                        f.sys.guards(t + th * hh, &ym, &mut g_mid);
                        g_mid[i]
                    });
                    if first.is_none_or(|(_, th)| hi < th) {
                        first = Some((i, hi));
                    }
                }
            }
        }
        let t_new = match first {
            Some((_, th)) => t + th * hh,
            None => t + hh,
        };
        // outputs inside the accepted (possibly truncated) step
        if !land {
            while let Some(to) = next_out {
                if to > t_new + tiny {
                    break;
                }
                let th = ((to - t) / hh).clamp(0.0, 1.0);
                let yo = stepper.dense(&mut f, &y, th);
                observe(f.sys, to, &yo);
                next_out = out_times.next();
            }
        }
        st.accepted += 1;
        // the new state (y is the step's start until here, for the dense output)
        t = t_new;
        y = match first {
            Some((_, th)) => stepper.dense(&mut f, &y, th),
            None => *stepper.end(),
        };
        let mut switched = false;
        if let Some((i, _)) = first {
            st.events += 1;
            f.sys.switch(t, &mut y, i);
            // every other guard that crossed at the same instant (e.g.
            // symmetric elements on identical rails) switches too
            f.sys.guards(t, &y, &mut g1);
            for j in 0..ng {
                if j != i && g0[j] >= 0.0 && g1[j] <= 0.0 {
                    st.events += 1;
                    f.sys.switch(t, &mut y, j);
                }
            }
            switched = true;
        } else if !locate {
            for (i, g) in g1.iter().enumerate() {
                if *g < 0.0 {
                    st.events += 1;
                    f.sys.switch(t, &mut y, i);
                    switched = true;
                }
            }
        }
        f.sys.accepted(t, &y);
        // a switch changes the right-hand side: nothing carries over
        if switched {
            stepper.restart(&mut f, t, &y);
        } else {
            stepper.accept();
        }
        if first.is_some() {
            ctl.truncated(hh);
        } else {
            ctl.accepted(hh, err);
        }
        if locate && guarded {
            f.sys.guards(t, &y, &mut g0);
        }
        if land {
            while let Some(to) = next_out {
                if to > t + reach {
                    break;
                }
                observe(f.sys, to, &y);
                next_out = out_times.next();
            }
        }
    }
    st.rhs_evaluations = f.evaluations;
    Ok((y, st))
}

/// The root of a guard g(θ) on θ ∈ [0, 1] with g(0) = `g_lo` ≥ 0 and
/// g(1) = `g_hi` < 0, to a bracket narrower than 1/`scale` (θ units): the
/// smallest θ found with g(θ) < 0, whose bracket's left end has g ≥ 0.
///
/// The Illinois method: regula falsi (the secant through the bracket's
/// ends), with the end kept twice in a row given half its weight, so that
/// both ends close in superlinearly; each point is kept half the tolerance
/// inside the bracket, so that a secant converging from one side closes
/// the other in one more evaluation. A smooth guard is located in 4–8
/// evaluations where bisection takes ~30–45 (the tests count them). At
/// most 50 evaluations. Reference: M. Dowell, P. Jarratt, "A
/// modified regula falsi method for computing the root of an equation", BIT
/// 11 (1971) 168–174.
pub(crate) fn locate_root(g_lo: f64, g_hi: f64, scale: f64, g: &mut dyn FnMut(f64) -> f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    let (mut glo, mut ghi) = (g_lo, g_hi);
    // which end the last point replaced: +1 lo, −1 hi
    let mut last = 0i8;
    // the secant point is kept at least half the tolerance inside the
    // bracket: a secant converging from one side then closes the other
    let d = 0.5 / scale;
    for _ in 0..50 {
        if (hi - lo) * scale < 1.0 {
            break;
        }
        let th = lo + (hi - lo) * glo / (glo - ghi);
        let th = if th.is_nan() { 0.5 * (lo + hi) } else { th.clamp(lo + d, hi - d) };
        let gm = g(th);
        if gm >= 0.0 {
            lo = th;
            glo = gm;
            if last == 1 {
                ghi *= 0.5;
            }
            last = 1;
        } else {
            hi = th;
            ghi = gm;
            if last == -1 {
                glo *= 0.5;
            }
            last = -1;
        }
    }
    hi
}

/// Settings of the adaptive Dormand–Prince drive ([`dp5_integrate`]).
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

/// [`integrate`] with [`DormandPrince5`] and [`DriverOptions::adaptive`].
pub fn dp5_integrate<const N: usize, S: Switched<N>>(
    sys: &mut S,
    t0: f64,
    y0: [f64; N],
    t1: f64,
    opts: &Dp5Options<N>,
    out_times: &mut dyn Iterator<Item = f64>,
    observe: &mut dyn FnMut(&mut S, f64, &[f64; N]),
) -> Result<([f64; N], Stats), String> {
    let mut stepper = DormandPrince5::new(opts.rtol, opts.atol);
    integrate(&mut stepper, sys, t0, y0, t1, &DriverOptions::adaptive(opts.h_max, opts.max_steps), out_times, observe)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ode::{rk4_step, Rk4};
    use std::f64::consts::FRAC_PI_2;

    /// y = (cos t, −sin t) with the guard y0 (crossing 0 at π/2, 3π/2, …),
    /// switched by counting; the evaluations are counted independently.
    struct Cosine {
        evals: u64,
        switches: Vec<f64>,
    }
    impl Rhs<2> for Cosine {
        fn eval(&mut self, _t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
            self.evals += 1;
            dy[0] = y[1];
            dy[1] = -y[0];
        }
    }
    impl Switched<2> for Cosine {
        fn guard_count(&self) -> usize {
            1
        }
        fn guards(&mut self, _t: f64, y: &[f64; 2], out: &mut [f64]) {
            // positive before the first crossing, then the sign that holds
            out[0] = if self.switches.len() % 2 == 0 { y[0] } else { -y[0] };
        }
        fn switch(&mut self, t: f64, _y: &mut [f64; 2], _which: usize) {
            self.switches.push(t);
        }
    }

    /// The Illinois locator against roots known in closed form: a smooth
    /// guard in a handful of evaluations (bisection needs 44 for 1e-13),
    /// and guards with a kink or a jump still bracketed to the tolerance.
    #[test]
    fn locate_root_brackets_the_crossing_in_few_evaluations() {
        let check = |g: &dyn Fn(f64) -> f64, root: f64, scale: f64, most: usize| {
            let mut calls = 0;
            let th = locate_root(g(0.0), g(1.0), scale, &mut |x| {
                calls += 1;
                g(x)
            });
            assert!(g(th) < 0.0, "the located point is past the crossing");
            assert!((th - root).abs() <= 1.0 / scale, "θ {th} against {root}");
            assert!(calls <= most, "{calls} evaluations");
        };
        // smooth: 0.3 − θ², root √0.3
        check(&|x: f64| 0.3 - x * x, 0.3f64.sqrt(), 1e13, 10);
        // a guard like the bilinear yield x_y − |z|, with its kink left of the root 0.7
        check(&|x: f64| 0.5 - (x - 0.2).abs(), 0.7, 1e13, 10);
        // a jump at 0.37 (no secant helps): still within the tolerance, within 50 calls
        check(&|x: f64| if x < 0.37 { 1.0 } else { -1.0 }, 0.37, 1e9, 50);
    }

    #[test]
    fn dp5_locates_the_crossing_of_cos_at_half_pi() {
        let mut sys = Cosine { evals: 0, switches: Vec::new() };
        let mut s = DormandPrince5::new(1e-10, [1e-12; 2]);
        let (y, st) =
            integrate(&mut s, &mut sys, 0.0, [1.0, 0.0], 2.0, &DriverOptions::adaptive(0.1, 10_000), &mut std::iter::empty(), &mut |_, _, _| {})
                .unwrap();
        assert_eq!(sys.switches.len(), 1);
        assert!((sys.switches[0] - FRAC_PI_2).abs() < 1e-9, "{}", sys.switches[0] - FRAC_PI_2);
        assert!((y[0] - 2f64.cos()).abs() < 1e-8);
        assert_eq!(st.events, 1);
        // the counter: 1 at the start, 6 per attempt, 1 after the event
        assert_eq!(st.rhs_evaluations, sys.evals);
        assert_eq!(st.rhs_evaluations, 1 + 6 * (st.accepted + st.rejected) + st.events);
    }

    #[test]
    fn rk4_with_located_events_finds_the_crossing_on_its_hermite_output() {
        let mut sys = Cosine { evals: 0, switches: Vec::new() };
        let opts = DriverOptions { events: Events::Locate, ..DriverOptions::fixed(0.01) };
        let (_, st) = integrate(&mut Rk4::new(), &mut sys, 0.0, [1.0, 0.0], 5.0, &opts, &mut std::iter::empty(), &mut |_, _, _| {})
            .unwrap();
        // two crossings, at π/2 and 3π/2, to the Hermite interpolant's O(h^4)
        assert_eq!(sys.switches.len(), 2);
        assert!((sys.switches[0] - FRAC_PI_2).abs() < 1e-8, "{}", sys.switches[0] - FRAC_PI_2);
        assert!((sys.switches[1] - 3.0 * FRAC_PI_2).abs() < 1e-8, "{}", sys.switches[1] - 3.0 * FRAC_PI_2);
        assert_eq!(st.rhs_evaluations, sys.evals);
        // the step that crosses pays one evaluation for its dense output, and the
        // step cut at the event is one more step
        assert_eq!(st.accepted, 500 + 2);
        assert_eq!(st.rhs_evaluations, 4 * st.accepted + 2);
        assert_eq!((st.rejected, st.events), (0, 2));
    }

    /// A guard that goes negative and is switched at the end of a step: the
    /// driver's fixed-step drive and a hand-written loop of rk4_step (the
    /// vehicle's former RK4 ride) take the same steps, bit for bit.
    #[test]
    fn fixed_drive_is_the_plain_rk4_loop() {
        struct Flip(f64);
        impl Rhs<2> for Flip {
            fn eval(&mut self, t: f64, y: &[f64; 2], dy: &mut [f64; 2]) {
                dy[0] = y[1];
                dy[1] = -4.0 * y[0] + self.0 + (3.0 * t).sin();
            }
        }
        impl Switched<2> for Flip {
            fn guard_count(&self) -> usize {
                1
            }
            fn guards(&mut self, _t: f64, y: &[f64; 2], out: &mut [f64]) {
                out[0] = self.0 * y[1];
            }
            fn switch(&mut self, _t: f64, y: &mut [f64; 2], _which: usize) {
                self.0 = -self.0;
                y[1] *= 0.99;
            }
        }
        // h = 0.003 does not divide the output step 0.01: steps are cut to land
        let (h, dt, n) = (0.003f64, 0.01, 1000u64);
        let times = || (0..=n).map(move |k| k as f64 * dt);
        let mut want = Vec::new();
        let (mut sys, mut y, mut t, mut steps, mut events) = (Flip(1.0), [0.1, 0.0], 0.0, 0u64, 0u64);
        for to in times() {
            while t + 1e-12 < to {
                let hh = h.min(to - t);
                y = rk4_step(&mut sys, t, &y, hh);
                t += hh;
                steps += 1;
                let mut g = [0.0];
                sys.guards(t, &y, &mut g);
                if g[0] < 0.0 {
                    sys.switch(t, &mut y, 0);
                    events += 1;
                }
            }
            want.push((to, y));
        }
        let mut got = Vec::new();
        let mut sys = Flip(1.0);
        let (_, st) = integrate(&mut Rk4::new(), &mut sys, 0.0, [0.1, 0.0], n as f64 * dt, &DriverOptions::fixed(h), &mut times(), &mut |_, t, y| {
            got.push((t, *y))
        })
        .unwrap();
        assert!(events > 3, "{events} events: the test does not switch");
        assert_eq!(got, want);
        assert_eq!((st.accepted, st.rejected, st.events, st.rhs_evaluations), (steps, 0, events, 4 * steps));
    }

    #[test]
    fn dense_outputs_are_sampled_at_the_given_times() {
        let mut sys = Cosine { evals: 0, switches: Vec::new() };
        let mut seen = Vec::new();
        let times: Vec<f64> = (0..=10).map(|k| 0.1 * k as f64).collect();
        let (_, st) = dp5_integrate(
            &mut sys,
            0.0,
            [1.0, 0.0],
            1.0,
            &Dp5Options { rtol: 1e-9, atol: [1e-12; 2], h_max: 0.5, max_steps: 1000 },
            &mut times.clone().into_iter(),
            &mut |_, t, y| seen.push((t, y[0])),
        )
        .unwrap();
        assert_eq!(seen.iter().map(|p| p.0).collect::<Vec<_>>(), times);
        for (t, y) in seen {
            assert!((y - t.cos()).abs() < 1e-8, "t {t}");
        }
        assert_eq!(st.rhs_evaluations, sys.evals);
        // the outputs do not cut steps: the same steps without them
        let mut sys = Cosine { evals: 0, switches: Vec::new() };
        let opts = Dp5Options { rtol: 1e-9, atol: [1e-12; 2], h_max: 0.5, max_steps: 1000 };
        let (_, alone) = dp5_integrate(&mut sys, 0.0, [1.0, 0.0], 1.0, &opts, &mut std::iter::empty(), &mut |_, _, _| {}).unwrap();
        assert_eq!(alone, st);
    }

    /// A system without guards is never asked for them (the rides of laws
    /// without regimes skip an input evaluation per step).
    #[test]
    fn a_system_without_guards_is_not_asked_for_them() {
        struct Free;
        impl Rhs<1> for Free {
            fn eval(&mut self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
                dy[0] = -y[0];
            }
        }
        impl Switched<1> for Free {
            fn guard_count(&self) -> usize {
                0
            }
            fn guards(&mut self, _t: f64, _y: &[f64; 1], _out: &mut [f64]) {
                panic!("guards of a system without guards");
            }
            fn switch(&mut self, _t: f64, _y: &mut [f64; 1], _which: usize) {}
        }
        let opts = Dp5Options { rtol: 1e-8, atol: [1e-10], h_max: 0.1, max_steps: 10_000 };
        let (y, _) = dp5_integrate(&mut Free, 0.0, [1.0], 1.0, &opts, &mut std::iter::empty(), &mut |_, _, _| {}).unwrap();
        assert!((y[0] - (-1f64).exp()).abs() < 1e-8);
    }

    #[test]
    fn budget_and_collapse_are_errors() {
        let mut sys = Cosine { evals: 0, switches: Vec::new() };
        let opts = Dp5Options { rtol: 1e-10, atol: [1e-12; 2], h_max: 1.0, max_steps: 5 };
        let r = dp5_integrate(&mut sys, 0.0, [1.0, 0.0], 10.0, &opts, &mut std::iter::empty(), &mut |_, _, _| {});
        assert!(r.unwrap_err().starts_with("more than 5 steps at t = "));
        // y' = y², y(0) = 1 blows up at t = 1
        struct Blow;
        impl Rhs<1> for Blow {
            fn eval(&mut self, _t: f64, y: &[f64; 1], dy: &mut [f64; 1]) {
                dy[0] = y[0] * y[0];
            }
        }
        impl Switched<1> for Blow {
            fn guard_count(&self) -> usize {
                0
            }
            fn guards(&mut self, _t: f64, _y: &[f64; 1], _out: &mut [f64]) {}
            fn switch(&mut self, _t: f64, _y: &mut [f64; 1], _which: usize) {}
        }
        let opts = Dp5Options { rtol: 1e-6, atol: [1e-9], h_max: 0.1, max_steps: 1_000_000 };
        let r = dp5_integrate(&mut Blow, 0.0, [1.0], 2.0, &opts, &mut std::iter::empty(), &mut |_, _, _| {});
        assert!(r.unwrap_err().starts_with("step size underflow at t = "));
    }
}
