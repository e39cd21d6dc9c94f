//! Step-size control: one controller law ([`PiController`]) in the
//! configurations the integrators use, and the choice between a fixed and
//! an adaptive step ([`StepControl`]).
//!
//! The law is Gustafsson's PI controller as in Hairer's DOPRI5 code:
//!
//! ```text
//! h_new = h · clamp(safety · err^(−α) · err_prev^β, fac_min, fac_max)
//! ```
//!
//! with `err` the scaled error norm of the step just taken (≤ 1 accepted)
//! and `err_prev` that of the last accepted step. β = 0 is the elementary
//! (I) controller `h·(safety/err)^(1/(q+1))` of an order-q estimate.
//! Reference: E. Hairer, G. Wanner, *Solving Ordinary Differential
//! Equations II*, 2nd ed., Springer 1996, §IV.2 (eq. 2.43); Hairer, Nørsett,
//! Wanner I, §II.4 (eq. 4.13).

/// The PI step-size law `h·clamp(safety·err^(−α)·err_prev^β, fac_min, fac_max)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PiController {
    /// Safety factor (–).
    pub safety: f64,
    /// Exponent α of the current error (–).
    pub alpha: f64,
    /// Exponent β of the previous accepted error (–); 0: the elementary controller.
    pub beta: f64,
    /// Smallest factor of a step (–).
    pub fac_min: f64,
    /// Largest factor of a step (–).
    pub fac_max: f64,
}

impl PiController {
    /// After an accepted Dormand–Prince step (Hairer's DOPRI5): β = 0.04,
    /// α = 1/5 − 0.75 β = 0.17, safety 0.9, factor within [0.2, 10].
    pub const DOPRI5: PiController = PiController { safety: 0.9, alpha: 0.17, beta: 0.04, fac_min: 0.2, fac_max: 10.0 };

    /// The elementary controller of an order-5 pair: α = 1/5, β = 0, safety
    /// 0.9, factor within [0.2, 5]. After a rejection, when the previous error
    /// says nothing of the step to retry; and the smooth laws' sweeps
    /// ([`dp5_new_step`]).
    pub const ELEMENTARY5: PiController = PiController { safety: 0.9, alpha: 0.2, beta: 0.0, fac_min: 0.2, fac_max: 5.0 };

    /// The next step after a step `h` (s) with error norm `err`, the error
    /// norm `err_prev` of the last accepted step (any value when β = 0) and
    /// `cap` on the factor (1 for no growth; ∞ for none). `err = 0` gives
    /// the largest factor.
    #[inline]
    pub fn next_step(&self, h: f64, err: f64, err_prev: f64, cap: f64) -> f64 {
        // err_prev^0 = 1 exactly: the elementary law skips the power
        let memory = if self.beta == 0.0 { 1.0 } else { err_prev.powf(self.beta) };
        let fac = self.safety * err.powf(-self.alpha) * memory;
        h * fac.clamp(self.fac_min, self.fac_max.min(cap))
    }
}

/// Standard step-size update for an order-5 pair: `h·clamp(0.9·err^(-1/5), 0.2, 5)`
/// ([`PiController::ELEMENTARY5`]).
pub fn dp5_new_step(h: f64, err: f64) -> f64 {
    PiController::ELEMENTARY5.next_step(h, err, 1.0, f64::INFINITY)
}

/// How the driver chooses step sizes.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepControl {
    /// Every step `h` (s), except where the driver cuts it (the end, an
    /// output to land on, a breakpoint); no step is rejected.
    Fixed {
        /// Step (s).
        h: f64,
    },
    /// Steps from the error estimate: a step is accepted when its error norm
    /// is ≤ 1; the next step comes from `accepted` after an accepted step
    /// (error norm floored at 1e-10, no growth right after a rejection) and
    /// from `rejected` after a rejected one; a step cut short by a located
    /// event keeps its size for the next.
    Adaptive {
        /// Largest step (s).
        h_max: f64,
        /// First step (s), if below h_max and |t1 − t0|.
        h_first: f64,
        /// The law after an accepted step.
        accepted: PiController,
        /// The law after a rejected step.
        rejected: PiController,
    },
}

impl StepControl {
    /// Adaptive with the DOPRI5 laws ([`PiController::DOPRI5`] after an
    /// accepted step, [`PiController::ELEMENTARY5`] after a rejection), a
    /// first step of 1 ms and steps of at most `h_max` (s).
    pub fn dopri5(h_max: f64) -> Self {
        StepControl::Adaptive { h_max, h_first: 1e-3, accepted: PiController::DOPRI5, rejected: PiController::ELEMENTARY5 }
    }
}

/// The error norm of the step before the first (DOPRI5's `facold`).
const ERR_PREV_START: f64 = 1e-4;
/// Floor of an accepted step's error norm in the PI law.
const ERR_FLOOR: f64 = 1e-10;
/// Error norm taken for a non-finite one (a step that overflowed).
const ERR_NON_FINITE: f64 = 1e10;

/// The controller's state over one integration.
pub(super) struct Controller {
    control: StepControl,
    /// Next step (s).
    h: f64,
    err_prev: f64,
    last_rejected: bool,
    /// Time resolution (s): smallest step.
    tiny: f64,
}

impl Controller {
    pub(super) fn new(control: StepControl, t0: f64, t1: f64, tiny: f64) -> Self {
        let h = match control {
            StepControl::Fixed { h } => h,
            StepControl::Adaptive { h_max, h_first, .. } => h_max.min((t1 - t0).abs()).min(h_first),
        };
        Controller { control, h, err_prev: ERR_PREV_START, last_rejected: false, tiny }
    }

    /// The step to try when `left` (s) remains.
    #[inline]
    pub(super) fn proposal(&self, left: f64) -> f64 {
        match self.control {
            StepControl::Fixed { .. } => self.h.min(left),
            StepControl::Adaptive { h_max, .. } => self.h.min(left).min(h_max),
        }
    }

    /// Whether a step with error norm `err` is accepted.
    #[inline]
    pub(super) fn acceptable(&self, err: f64) -> bool {
        match self.control {
            StepControl::Fixed { .. } => true,
            StepControl::Adaptive { .. } => err <= 1.0,
        }
    }

    /// The step `hh` was rejected with `err`; false when the next step
    /// falls below the time resolution.
    pub(super) fn rejected(&mut self, hh: f64, err: f64) -> bool {
        if let StepControl::Adaptive { rejected, .. } = self.control {
            self.last_rejected = true;
            self.h = rejected.next_step(hh, if err.is_finite() { err } else { ERR_NON_FINITE }, self.err_prev, f64::INFINITY);
        }
        self.h >= self.tiny
    }

    /// The step `hh` was accepted whole with `err`.
    pub(super) fn accepted(&mut self, hh: f64, err: f64) {
        if let StepControl::Adaptive { accepted, .. } = self.control {
            let err = err.max(ERR_FLOOR);
            self.h = accepted.next_step(hh, err, self.err_prev, if self.last_rejected { 1.0 } else { f64::INFINITY });
            self.err_prev = err;
            self.last_rejected = false;
        }
    }

    /// The step `hh` was cut short at a located event: keep its size (the
    /// regime change is not a reason to shrink it).
    pub(super) fn truncated(&mut self, hh: f64) {
        if let StepControl::Adaptive { .. } = self.control {
            self.h = hh.max(self.tiny * 10.0);
            self.last_rejected = false;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const ERRS: [f64; 9] = [0.0, 1e-12, 1e-6, 0.03, 0.5, 1.0, 1.7, 40.0, 1e10];

    #[test]
    fn elementary_law_is_the_order_five_update() {
        // h·clamp(0.9·err^(−1/5), 0.2, 5), 5 at err = 0, bit for bit
        for err in ERRS {
            let fac = if err == 0.0 { 5.0 } else { (0.9 * err.powf(-0.2)).clamp(0.2, 5.0) };
            assert_eq!(dp5_new_step(0.01, err).to_bits(), (0.01 * fac).to_bits(), "err {err}");
        }
        assert_eq!(dp5_new_step(1.0, 1e10), 0.2);
        assert_eq!(dp5_new_step(1.0, 0.0), 5.0);
    }

    #[test]
    fn pi_law_after_accepted_steps() {
        // DOPRI5: 0.9·err^(−0.17)·err_prev^0.04 within [0.2, 10], [0.2, 1] right after a rejection
        let mut c = Controller::new(StepControl::dopri5(0.5), 0.0, 10.0, 1e-13);
        assert_eq!(c.proposal(10.0), 1e-3);
        let mut prev: f64 = 1e-4;
        let mut h = 1e-3;
        for err in ERRS.into_iter().filter(|&e| e <= 1.0) {
            let e = err.max(1e-10);
            let want = h * (0.9 * e.powf(-0.17) * prev.powf(0.04)).clamp(0.2, 10.0);
            c.accepted(h, err);
            assert_eq!(c.h.to_bits(), want.to_bits(), "err {err}");
            prev = e;
            h = c.h;
        }
        // a rejection: the elementary law; the accepted step after it cannot grow
        assert!(c.rejected(0.1, 4.0));
        assert_eq!(c.h, dp5_new_step(0.1, 4.0));
        c.accepted(0.05, 1e-6);
        assert_eq!(c.h, 0.05);
        c.accepted(0.05, 1e-6);
        assert!(c.h > 0.05);
        // h_max and the time left bound a proposal
        assert_eq!(c.proposal(10.0), c.h.min(0.5));
        assert_eq!(c.proposal(1e-3), 1e-3);
    }

    #[test]
    fn collapse_and_truncation_and_fixed() {
        let mut c = Controller::new(StepControl::dopri5(1.0), 0.0, 1.0, 1e-3);
        assert!(!c.rejected(1e-3, f64::NAN), "a step below the resolution is a collapse");
        c.truncated(1e-5);
        assert_eq!(c.h, 1e-2);
        let mut f = Controller::new(StepControl::Fixed { h: 0.02 }, 0.0, 1.0, 1e-14);
        assert!(f.acceptable(f64::NAN));
        f.accepted(0.005, 0.0);
        f.truncated(0.001);
        assert_eq!((f.proposal(1.0), f.proposal(0.004)), (0.02, 0.004));
    }
}
