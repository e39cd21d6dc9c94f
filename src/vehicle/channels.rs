//! Output channels of a ride, named with their units (docs/model.md §6), and a
//! recorder that keeps per-channel statistics for every channel and the
//! full series of the channels whose PSD (or comfort) is wanted.
//!
//! The last [`ACCEL_CHANNELS`] are vertical accelerations (m/s²) from the
//! equations of motion at each output instant ([`Sample::accel`],
//! [`super::model::floor_accelerations`]): the car body at x = −a₁ (rear,
//! over bogie 1), 0 and +a₂ (front, over bogie 2), a(x) = ÿ_C + x θ̈_C;
//! the bogies ÿ₁, ÿ₂; and the body's left and right sides at ±c₁ (over the
//! spring seats), a(x) + c₁ φ̈_C on the left, a(x) − c₁ φ̈_C on the right.

use super::model::{Sample, NA};
use crate::signal::stats::{ChannelAccumulators, Stats};
use std::collections::BTreeMap;

/// Number of channels.
pub const CHANNEL_COUNT: usize = 1 + 7 + 7 + 8 + 8 + 8 + 4 + 2 + NA;

/// The acceleration channels (m/s²), last in [`channel_names`], in the
/// order of [`Sample::accel`].
pub const ACCEL_CHANNELS: [&str; NA] = [
    "a_body_rear_mps2",
    "a_body_centre_mps2",
    "a_body_front_mps2",
    "a_bogie1_mps2",
    "a_bogie2_mps2",
    "a_body_rear_left_mps2",
    "a_body_rear_right_mps2",
    "a_body_centre_left_mps2",
    "a_body_centre_right_mps2",
    "a_body_front_left_mps2",
    "a_body_front_right_mps2",
];

/// The car-body accelerations whose ride comfort `hysfit simulate` reports:
/// the three floor points of the centre line (EN 12299's vertical
/// positions; the sides add the roll term, and `hysfit comfort` on the
/// time series gives their indices).
pub const COMFORT_CHANNELS: [&str; 3] = ["a_body_rear_mps2", "a_body_centre_mps2", "a_body_front_mps2"];

/// Channel names in CSV column order.
pub fn channel_names() -> Vec<String> {
    let mut v = vec!["time_s".to_string()];
    for n in ["y_C_m", "theta_C_rad", "phi_C_rad", "y_1_m", "phi_1_rad", "y_2_m", "phi_2_rad"] {
        v.push(n.into());
    }
    for n in ["y_C_mps", "theta_C_radps", "phi_C_radps", "y_1_mps", "phi_1_radps", "y_2_mps", "phi_2_radps"] {
        v.push(n.into());
    }
    for i in 1..=8 {
        v.push(format!("delta_{i}_m"));
    }
    for i in 1..=8 {
        v.push(format!("F_{i}_N"));
    }
    for i in 1..=8 {
        v.push(format!("z_{i}_m"));
    }
    for n in ["u_rear_left_m", "u_rear_right_m", "u_front_left_m", "u_front_right_m", "v_mps", "s_m"] {
        v.push(n.into());
    }
    for n in ACCEL_CHANNELS {
        v.push(n.into());
    }
    v
}

/// The values of a sample in [`channel_names`] order.
pub fn channel_values(s: &Sample) -> [f64; CHANNEL_COUNT] {
    let mut out = [0.0; CHANNEL_COUNT];
    out[0] = s.t;
    out[1..8].copy_from_slice(&s.q);
    out[8..15].copy_from_slice(&s.qd);
    out[15..23].copy_from_slice(&s.delta);
    out[23..31].copy_from_slice(&s.force);
    out[31..39].copy_from_slice(&s.z);
    out[39..43].copy_from_slice(&s.u);
    out[43] = s.v;
    out[44] = s.s;
    out[45..45 + NA].copy_from_slice(&s.accel);
    out
}

/// The channels the paper's PSDs use (Figs. 29–31).
pub const DEFAULT_PSD_CHANNELS: [&str; 5] = ["y_C_m", "F_3_N", "F_4_N", "F_7_N", "F_8_N"];

/// Statistics of every channel and the series of selected ones.
#[derive(Debug, Clone)]
pub struct Recorder {
    names: Vec<String>,
    acc: ChannelAccumulators,
    keep: Vec<(usize, Vec<f64>)>,
    /// The ride's end as the last sample saw it (distance and energy
    /// balance); None before the first sample.
    pub last: Option<RideEnd>,
}

/// What a ride's last sample says of the ride as a whole ([`Sample`]'s
/// fields of the same names).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RideEnd {
    /// Distance travelled by the front wheelset (m).
    pub s: f64,
    /// Work done by the wheel inputs since t = 0 (J).
    pub work_in: f64,
    /// Energy dissipated since t = 0 (J).
    pub dissipated: f64,
    /// Change of the stored energy (kinetic plus elements') since t = 0 (J).
    pub stored_change: f64,
}

impl Recorder {
    /// Record statistics of all channels and the series of `keep` (names;
    /// an unknown name is an error naming it and listing the channels).
    pub fn new(keep: &[String]) -> crate::Result<Self> {
        let names = channel_names();
        let mut k = Vec::new();
        for n in keep {
            let i = names.iter().position(|c| c == n).ok_or_else(|| {
                crate::Error::Spec(format!("unknown channel `{n}`; channels are: {}", names[1..].join(", ")))
            })?;
            if !k.iter().any(|(j, _)| *j == i) {
                k.push((i, Vec::new()));
            }
        }
        Ok(Recorder { acc: ChannelAccumulators::new(names.len()), names, keep: k, last: None })
    }

    /// Make room for `samples` samples of each kept series at once, so that
    /// a ride of known length does not grow them by doubling (up to twice
    /// the memory, and a copy at each growth).
    pub fn reserve(&mut self, samples: usize) {
        for (_, series) in self.keep.iter_mut() {
            series.reserve_exact(samples.saturating_sub(series.len()));
        }
    }

    /// Add one sample.
    pub fn push(&mut self, s: &Sample) {
        let v = channel_values(s);
        self.acc.push(&v);
        for (i, series) in self.keep.iter_mut() {
            series.push(v[*i]);
        }
        self.last = Some(RideEnd { s: s.s, work_in: s.work_in, dissipated: s.dissipated, stored_change: s.stored_change });
    }

    /// Statistics by channel name (time excluded).
    pub fn stats(&self) -> BTreeMap<String, Stats> {
        self.names.iter().enumerate().skip(1).map(|(i, n)| (n.clone(), self.acc.stats(i))).collect()
    }

    /// The kept series, by channel name.
    pub fn series(&self) -> Vec<(&str, &[f64])> {
        self.keep.iter().map(|(i, s)| (self.names[*i].as_str(), s.as_slice())).collect()
    }

    /// The kept series of `name`, if it is kept.
    pub fn series_of(&self, name: &str) -> Option<&[f64]> {
        self.keep.iter().find(|(i, _)| self.names[*i] == name).map(|(_, s)| s.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_values_line_up() {
        let names = channel_names();
        assert_eq!(names.len(), CHANNEL_COUNT);
        for (i, n) in names.iter().enumerate() {
            assert!(!names[..i].contains(n), "{n} twice");
        }
        // the accelerations close the list, in the order of Sample::accel
        assert_eq!(&names[CHANNEL_COUNT - NA..], ACCEL_CHANNELS.map(String::from).as_slice());
        assert!(COMFORT_CHANNELS.iter().all(|c| ACCEL_CHANNELS.contains(c) && c.starts_with("a_body_")));
        let s = Sample {
            t: 1.0,
            q: [2.0; 7],
            qd: [3.0; 7],
            qdd: [4.0; 7],
            accel: std::array::from_fn(|i| 100.0 + i as f64),
            delta: [5.0; 8],
            force: [6.0; 8],
            z: [7.0; 8],
            eps: [0.0; 8],
            u: [8.0; 4],
            v: 9.0,
            s: 10.0,
            work_in: 0.0,
            dissipated: 0.0,
            stored_change: 0.0,
        };
        let v = channel_values(&s);
        let at = |n: &str| v[names.iter().position(|c| c == n).unwrap()];
        assert_eq!((at("time_s"), at("phi_2_radps"), at("z_8_m"), at("s_m")), (1.0, 3.0, 7.0, 10.0));
        for (i, n) in ACCEL_CHANNELS.iter().enumerate() {
            assert_eq!(at(n), 100.0 + i as f64, "{n}");
        }
        let mut r = Recorder::new(&["a_body_front_mps2".into(), "y_C_m".into(), "a_body_front_mps2".into()]).unwrap();
        r.push(&s);
        assert_eq!(r.series().len(), 2);
        assert_eq!(r.series_of("a_body_front_mps2"), Some(&[102.0][..]));
        assert_eq!(r.series_of("F_1_N"), None);
    }
}
