//! Output channels of a ride, named with their units (docs/model.md §6), and a
//! recorder that keeps per-channel statistics for every channel and the
//! full series of the channels whose PSD is wanted.

use super::model::Sample;
use crate::signal::stats::{Accumulator, Stats};
use std::collections::BTreeMap;

/// Number of channels.
pub const CHANNEL_COUNT: usize = 1 + 7 + 7 + 8 + 8 + 8 + 4 + 2;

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
    out
}

/// The channels the paper's PSDs use (Figs. 29–31).
pub const DEFAULT_PSD_CHANNELS: [&str; 5] = ["y_C_m", "F_3_N", "F_4_N", "F_7_N", "F_8_N"];

/// Statistics of every channel and the series of selected ones.
#[derive(Debug, Clone)]
pub struct Recorder {
    names: Vec<String>,
    acc: Vec<Accumulator>,
    keep: Vec<(usize, Vec<f64>)>,
    /// Last sample seen (energy balance at the end).
    pub last: Option<Sample>,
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
        Ok(Recorder { acc: vec![Accumulator::default(); names.len()], names, keep: k, last: None })
    }

    /// Add one sample.
    pub fn push(&mut self, s: &Sample) {
        let v = channel_values(s);
        for (a, x) in self.acc.iter_mut().zip(v.iter()) {
            a.push(*x);
        }
        for (i, series) in self.keep.iter_mut() {
            series.push(v[*i]);
        }
        self.last = Some(s.clone());
    }

    /// Statistics by channel name (time excluded).
    pub fn stats(&self) -> BTreeMap<String, Stats> {
        self.names.iter().zip(&self.acc).skip(1).map(|(n, a)| (n.clone(), a.stats())).collect()
    }

    /// The kept series, by channel name.
    pub fn series(&self) -> Vec<(&str, &[f64])> {
        self.keep.iter().map(|(i, s)| (self.names[*i].as_str(), s.as_slice())).collect()
    }
}
