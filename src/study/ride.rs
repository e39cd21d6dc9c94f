//! A recorded ride: one ride of the vehicle, reduced as it runs to what the
//! study and `hysfit simulate` report: statistics of every channel, the
//! Welch PSD and the three dominant frequencies of chosen channels, the
//! ride comfort of chosen acceleration channels, the energy balance, and
//! (for the study's figures) the channels of a plotting window. One
//! function, [`record_ride`], serves both.

use crate::error::Result;
use crate::hysteresis::ModelKind;
use crate::signal::comfort::{comfort_all, Comfort};
use crate::signal::peaks::dominant;
use crate::signal::stats::Stats;
use crate::signal::welch::{Psd, Welch};
use crate::track::{Profile, SpeedProfile};
use crate::vehicle::channels::{channel_names, channel_values, Recorder};
use crate::vehicle::excitation::TrackExcitation;
use crate::vehicle::model::simulate;
use crate::vehicle::{Sample, SimOptions, SimSummary, Vehicle};
use std::collections::BTreeMap;

/// Channels whose PSD the study computes (Figs. 29–32, Table 4).
pub const PSD_CHANNELS: [&str; 5] = ["y_C_m", "F_3_N", "F_4_N", "F_7_N", "F_8_N"];

/// Channels kept over the plotting window (Figs. 10–25).
pub const WINDOW_CHANNELS: [&str; 20] = [
    "y_C_m",
    "theta_C_rad",
    "y_1_m",
    "y_2_m",
    "delta_3_m",
    "delta_4_m",
    "delta_7_m",
    "delta_8_m",
    "F_3_N",
    "F_4_N",
    "F_7_N",
    "F_8_N",
    "u_rear_left_m",
    "u_rear_right_m",
    "u_front_left_m",
    "u_front_right_m",
    "z_3_m",
    "z_4_m",
    "z_7_m",
    "z_8_m",
];

/// Where a ride goes: the track, the speed over it and how long.
#[derive(Debug, Clone, Copy)]
pub struct Course<'a> {
    /// The two rails (must cover the ride, see [`TrackExcitation::new`]).
    pub profile: &'a Profile,
    /// Speed v(t).
    pub speed: SpeedProfile,
    /// Duration (s).
    pub duration_s: f64,
}

/// What a ride keeps besides the statistics of every channel.
#[derive(Debug, Clone, Default)]
pub struct Recording {
    /// Channels whose series are kept for a Welch PSD and dominant
    /// frequencies (names of [`crate::vehicle::channels`]; unknown is an error).
    pub psd_channels: Vec<String>,
    /// Keep [`WINDOW_CHANNELS`] for t ∈ [t₀, t₁] (s); none by default.
    pub window: Option<(f64, f64)>,
    /// Acceleration channels (m/s²) whose ride comfort
    /// ([`crate::signal::comfort::comfort`]) is computed over the whole
    /// ride; their series are kept (once, if also a PSD channel). Empty by
    /// default. The output rate must then be at least
    /// [`crate::signal::comfort::MIN_RATE_HZ`] and the ride at least one
    /// 5 s window long, or [`record_ride`] fails with an input error.
    pub comfort_channels: Vec<String>,
}

/// One recorded ride: the result of [`record_ride`].
#[derive(Debug, Clone)]
pub struct RideRecord {
    /// Law of the elements.
    pub model: ModelKind,
    /// Integrator counters (steps, right-hand-side evaluations, events), wall
    /// time and samples.
    pub summary: SimSummary,
    /// Statistics of every channel over the whole ride.
    pub stats: BTreeMap<String, Stats>,
    /// Welch PSD of each of [`Recording::psd_channels`], in that order.
    pub psd: Vec<(String, Psd)>,
    /// The three dominant frequencies (Hz) of each PSD channel, highest peak first.
    pub dominant: BTreeMap<String, Vec<f64>>,
    /// The comfort indices of each of [`Recording::comfort_channels`], in
    /// that order (duplicates once); empty when none were asked for.
    pub comfort: Vec<(String, Comfort)>,
    /// Times of the plotting window (s); empty without [`Recording::window`].
    pub window_time: Vec<f64>,
    /// [`WINDOW_CHANNELS`] over the window.
    pub window: BTreeMap<String, Vec<f64>>,
    /// Duration of the ride (s).
    pub duration_s: f64,
    /// Distance covered by the front wheelset (m).
    pub distance_m: f64,
    /// Energy balance residual at the end, (work in − dissipated − stored
    /// change) / |work in| (–).
    pub energy_residual: f64,
}

impl RideRecord {
    /// The PSD of `channel`, if it was recorded.
    pub fn psd_of(&self, channel: &str) -> Option<&Psd> {
        self.psd.iter().find(|(n, _)| n == channel).map(|(_, p)| p)
    }

    /// The comfort indices of `channel`, if they were computed.
    pub fn comfort_of(&self, channel: &str) -> Option<&Comfort> {
        self.comfort.iter().find(|(n, _)| n == channel).map(|(_, c)| c)
    }
}

/// `names` without repeats, in their first order.
fn distinct(names: &[String]) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for n in names {
        if !out.contains(n) {
            out.push(n.clone());
        }
    }
    out
}

/// Ride `vehicle` (of law `model`) over `course` and record it as
/// `recording` asks; `observe` sees every output sample too (a time-series
/// writer, a progress bar).
pub fn record_ride(
    model: ModelKind,
    vehicle: &Vehicle,
    course: &Course,
    opts: &SimOptions,
    recording: &Recording,
    observe: &mut dyn FnMut(&Sample),
) -> Result<RideRecord> {
    let duration = course.duration_s;
    let mut ex = TrackExcitation::new(course.profile, course.speed, vehicle.params.wheelbase(), duration)?;
    let psd_names = distinct(&recording.psd_channels);
    let comfort_names = distinct(&recording.comfort_channels);
    let kept: Vec<String> = psd_names.iter().chain(&comfort_names).cloned().collect();
    let mut rec = Recorder::new(&kept)?;
    // the samples at the output rate from t = 0 to the end, both included
    rec.reserve((duration * opts.rate_hz).floor() as usize + 2);
    let names = channel_names();
    let idx: Vec<usize> = WINDOW_CHANNELS.iter().map(|c| names.iter().position(|n| n == c).expect("known channel")).collect();
    let (w0, w1) = recording.window.unwrap_or((f64::INFINITY, f64::NEG_INFINITY));
    let mut window_time = Vec::new();
    let mut win: Vec<Vec<f64>> = vec![Vec::new(); idx.len()];
    let summary = simulate(vehicle, &mut ex, duration, opts, &mut |s| {
        rec.push(s);
        if s.t >= w0 && s.t <= w1 {
            let v = channel_values(s);
            window_time.push(s.t);
            for (w, &i) in win.iter_mut().zip(&idx) {
                w.push(v[i]);
            }
        }
        observe(s);
    })?;
    let mut psd = Vec::new();
    let mut dom = BTreeMap::new();
    // every kept series has the ride's length: one window and FFT plan for all
    if !psd_names.is_empty() {
        let mut welch = Welch::pwelch(rec.series()[0].1.len(), opts.rate_hz)?;
        for name in &psd_names {
            let p = welch.psd(rec.series_of(name).expect("a kept channel"))?;
            dom.insert(name.to_string(), dominant(&p, 3).into_iter().map(|(f, _)| f).collect());
            psd.push((name.to_string(), p));
        }
    }
    // one record length for all: comfort_all plans each FFT once
    let series: Vec<&[f64]> = comfort_names.iter().map(|n| rec.series_of(n).expect("a kept channel")).collect();
    let comforts: Vec<(String, Comfort)> = comfort_names
        .iter()
        .zip(comfort_all(&series, opts.rate_hz))
        .map(|(name, c)| c.map(|c| (name.clone(), c)).map_err(|e| crate::Error::Input(format!("comfort of {name}: {e}"))))
        .collect::<Result<_>>()?;
    let last = rec.last.expect("a ride delivers its first sample at t = 0");
    let window = if recording.window.is_some() {
        WINDOW_CHANNELS.iter().map(|c| c.to_string()).zip(win).collect()
    } else {
        BTreeMap::new()
    };
    Ok(RideRecord {
        model,
        summary,
        stats: rec.stats(),
        psd,
        dominant: dom,
        comfort: comforts,
        window_time,
        window,
        duration_s: duration,
        distance_m: last.s,
        energy_residual: (last.work_in - last.dissipated - last.stored_change) / last.work_in.abs().max(1e-300),
    })
}

/// Deflections δ and forces F of elements 3, 4, 7, 8 over a window, sampled
/// at a rate of its own (the loop figures).
#[derive(Debug, Clone, Default)]
pub struct LoopWindow {
    /// Times (s).
    pub time: Vec<f64>,
    /// δ of elements 3, 4, 7, 8 (m).
    pub delta: [Vec<f64>; 4],
    /// F of elements 3, 4, 7, 8 (N).
    pub force: [Vec<f64>; 4],
}

/// Elements of a [`LoopWindow`] (1-based, paper numbering).
pub const LOOP_ELEMENTS: [usize; 4] = [3, 4, 7, 8];

/// The ride of `course` again up to the end of `window` (s), with outputs at
/// `rate_hz`, keeping δ and F of [`LOOP_ELEMENTS`] inside the window.
///
/// The adaptive integrator interpolates its outputs (dense output), so its
/// steps, and the trajectory, are the same at any output rate: the loop is
/// the recorded ride's, sampled finer. (A fixed-step RK4 ride steps to each
/// output; at another rate it is another integration.) The cost is the ride
/// up to the window's end plus one sample per 1/`rate_hz`.
pub fn loop_window(vehicle: &Vehicle, course: &Course, opts: &SimOptions, window: (f64, f64), rate_hz: f64) -> Result<LoopWindow> {
    // a little beyond the window, so that its last samples are not in the
    // ride's last (shortened) step
    let end = (window.1 + 0.1).min(course.duration_s);
    let mut ex = TrackExcitation::new(course.profile, course.speed, vehicle.params.wheelbase(), end)?;
    let fine = SimOptions { rate_hz, ..opts.clone() };
    let mut out = LoopWindow::default();
    simulate(vehicle, &mut ex, end, &fine, &mut |s| {
        if s.t >= window.0 && s.t <= window.1 {
            out.time.push(s.t);
            for (k, e) in LOOP_ELEMENTS.iter().enumerate() {
                out.delta[k].push(s.delta[e - 1]);
                out.force[k].push(s.force[e - 1]);
            }
        }
    })?;
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hysteresis::Element;
    use crate::signal::comfort::comfort;
    use crate::signal::welch::welch;
    use crate::io::config::Config;

    fn linear(cfg: &Config) -> Vehicle {
        Vehicle {
            params: cfg.vehicle,
            elements: std::array::from_fn(|i| Element::Linear(cfg.group(Vehicle::group_of(i)).unwrap())),
        }
    }

    #[test]
    fn the_record_holds_what_the_samples_give() {
        let cfg = Config::paper();
        let v = linear(&cfg);
        let speed = SpeedProfile::constant(20.0);
        let profile = cfg.track.generate(v.params.wheelbase(), &speed, 12.0).unwrap();
        let course = Course { profile: &profile, speed, duration_s: 12.0 };
        let opts = cfg.sim_options().unwrap();
        let recording = Recording {
            psd_channels: vec!["F_7_N".into(), "y_C_m".into()],
            window: Some((4.0, 6.0)),
            comfort_channels: vec!["a_body_front_mps2".into(), "y_C_m".into()],
        };
        let mut samples = Vec::new();
        let r = record_ride(ModelKind::Linear, &v, &course, &opts, &recording, &mut |s| samples.push(s.clone())).unwrap();
        // statistics, PSD, dominant frequencies and comfort as computed separately
        let mut rec = Recorder::new(&["F_7_N".into(), "y_C_m".into(), "a_body_front_mps2".into()]).unwrap();
        samples.iter().for_each(|s| rec.push(s));
        assert_eq!(r.stats, rec.stats());
        let names: Vec<&str> = r.psd.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["F_7_N", "y_C_m"]);
        for name in ["F_7_N", "y_C_m"] {
            let p = welch(rec.series_of(name).unwrap(), opts.rate_hz).unwrap();
            assert_eq!(r.psd_of(name), Some(&p));
            assert_eq!(r.dominant[name], dominant(&p, 3).into_iter().map(|(f, _)| f).collect::<Vec<f64>>());
        }
        // comfort of the asked channels, in their order (y_C_m is a PSD
        // channel too, kept once), and of those only
        let names: Vec<&str> = r.comfort.iter().map(|(n, _)| n.as_str()).collect();
        assert_eq!(names, ["a_body_front_mps2", "y_C_m"]);
        for name in names {
            assert_eq!(r.comfort_of(name), Some(&comfort(rec.series_of(name).unwrap(), opts.rate_hz).unwrap()));
        }
        assert!(r.psd_of("a_body_front_mps2").is_none() && r.comfort_of("F_7_N").is_none());
        // 12 s: two whole 5 s windows
        assert_eq!(r.comfort[0].1.en12299_cc_mps2.len(), 2);
        // comfort needs 60 Hz: an input error naming the channel
        let slow = SimOptions { rate_hz: 50.0, ..opts.clone() };
        let e = record_ride(ModelKind::Linear, &v, &course, &slow, &recording, &mut |_| {}).unwrap_err();
        assert!(e.is_input_error() && e.to_string().contains("comfort of a_body_front_mps2"), "{e}");
        assert_eq!(r.summary.samples as usize, samples.len());
        assert_eq!(r.distance_m, samples.last().unwrap().s);
        assert!(r.energy_residual.abs() < 1e-3, "{}", r.energy_residual);
        // the window: 4 … 6 s at 100 Hz
        assert_eq!(r.window_time.len(), 201);
        assert_eq!(r.window["F_8_N"].len(), 201);
        let k = samples.iter().position(|s| s.t >= 4.0).unwrap();
        assert_eq!(r.window["delta_7_m"][0], samples[k].delta[6]);
    }

    #[test]
    fn the_finer_loop_is_the_same_ride() {
        let cfg = Config::paper();
        let v = linear(&cfg);
        let speed = SpeedProfile::constant(20.0);
        let profile = cfg.track.generate(v.params.wheelbase(), &speed, 10.0).unwrap();
        let course = Course { profile: &profile, speed, duration_s: 10.0 };
        let opts = cfg.sim_options().unwrap();
        let r = record_ride(ModelKind::Linear, &v, &course, &opts, &Recording { window: Some((4.0, 6.0)), ..Default::default() }, &mut |_| {}).unwrap();
        let fine = loop_window(&v, &course, &opts, (4.0, 6.0), 1000.0).unwrap();
        assert_eq!(fine.time.len(), 2001);
        // every tenth fine sample is a ride sample, to the interpolant's rounding
        for (i, t) in r.window_time.iter().enumerate() {
            let j = fine.time.iter().position(|x| (x - t).abs() < 1e-9).unwrap();
            let (a, b) = (fine.force[2][j], r.window["F_7_N"][i]);
            assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "t = {t}: {a} vs {b}");
        }
    }
}
