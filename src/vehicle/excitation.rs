//! Wheel inputs from a track profile and a speed profile: the front
//! wheelset sees u(s(t)), the rear one u(s(t) − L), with s(t) the distance
//! travelled (docs/model.md §4), and u̇ = u′(s) v(t) from the profile's C¹
//! cubic-Hermite interpolant.

use super::model::Excitation;
use crate::error::{Error, Result};
use crate::track::{Profile, SpeedProfile};

/// Rails under the wheels of a vehicle moving along a profile.
#[derive(Debug, Clone)]
pub struct TrackExcitation<'a> {
    profile: &'a Profile,
    speed: SpeedProfile,
    wheelbase: f64,
    hint_front: usize,
    hint_rear: usize,
    cached_from: f64,
    cached_bp: f64,
    /// The last (t, u, u̇, v, s): a Dormand–Prince step evaluates its last
    /// two stages at the same t, the step's end is evaluated again when
    /// the step is committed, and a sample asks for v and s after its
    /// inputs.
    last: (f64, [f64; 4], [f64; 4], f64, f64),
}

impl<'a> TrackExcitation<'a> {
    /// Check that the profile covers the ride: from −L (the rear wheelset
    /// at the start) to the distance reached at `duration` (s).
    pub fn new(profile: &'a Profile, speed: SpeedProfile, wheelbase: f64, duration: f64) -> Result<Self> {
        speed.validate()?;
        let s_end = speed.distance(duration);
        if !profile.covers(-wheelbase, s_end) {
            return Err(Error::Input(format!(
                "track profile covers {:.3} … {:.3} m, but the ride needs {:.3} … {:.3} m (rear wheelset {wheelbase} m behind the front one)",
                profile.start(),
                profile.end(),
                -wheelbase,
                s_end
            )));
        }
        Ok(TrackExcitation {
            profile,
            speed,
            wheelbase,
            hint_front: 0,
            hint_rear: 0,
            cached_from: f64::INFINITY,
            cached_bp: f64::NEG_INFINITY,
            last: (f64::NAN, [0.0; 4], [0.0; 4], f64::NAN, f64::NAN),
        })
    }
}

impl Excitation for TrackExcitation<'_> {
    #[inline]
    fn inputs(&mut self, t: f64) -> ([f64; 4], [f64; 4]) {
        if t == self.last.0 {
            return (self.last.1, self.last.2);
        }
        let s = self.speed.distance(t);
        let v = self.speed.v(t);
        let (fl, fr) = self.profile.eval_with_hint(s, &mut self.hint_front);
        let (rl, rr) = self.profile.eval_with_hint(s - self.wheelbase, &mut self.hint_rear);
        let (u, ud) = ([rl[0], rr[0], fl[0], fr[0]], [rl[1] * v, rr[1] * v, fl[1] * v, fr[1] * v]);
        self.last = (t, u, ud, v, s);
        (u, ud)
    }
    fn speed_distance(&mut self, t: f64) -> (f64, f64) {
        if t == self.last.0 {
            return (self.last.3, self.last.4);
        }
        (self.speed.v(t), self.speed.distance(t))
    }
    /// The next time a wheelset passes a profile node (the interpolant's
    /// second derivative jumps there): found by Newton on s(t) = node.
    fn next_breakpoint(&mut self, t: f64) -> f64 {
        // the breakpoint found from `cached_from` holds until it is reached
        if t >= self.cached_from && t < self.cached_bp {
            return self.cached_bp;
        }
        let s = self.speed.distance(t);
        let next_after = |x: f64| self.profile.next_node(x + 1e-12);
        let front = next_after(s);
        let rear = next_after(s - self.wheelbase).map(|n| n + self.wheelbase);
        let target = match (front, rear) {
            (Some(a), Some(b)) => a.min(b),
            (Some(a), None) | (None, Some(a)) => a,
            (None, None) => return f64::INFINITY,
        };
        // time at which the front wheelset reaches `target`
        let mut tb = t + (target - s) / self.speed.v(t).max(1e-9);
        for _ in 0..8 {
            let r = self.speed.distance(tb) - target;
            tb -= r / self.speed.v(tb).max(1e-9);
            if r.abs() < 1e-12 {
                break;
            }
        }
        self.cached_from = t;
        self.cached_bp = tb;
        tb
    }
}
