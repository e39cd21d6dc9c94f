//! The study's figures (paper numbering), as [`Figure`]s of [`Panel`]s:
//! data only; `hysfit reproduce` renders and writes them.

use super::ride::{LoopWindow, RideRecord, LOOP_ELEMENTS, PSD_CHANNELS};
use super::tables::CHANNEL_TABLES;
use crate::calibrate::CalibrationResult;
use crate::error::Result;
use crate::hysteresis::ModelKind;
use crate::io::config::Config;
use crate::plot::{Figure, Panel, Series};
use crate::signal::welch::welch;
use crate::track::{Profile, SpeedProfile};
use crate::vehicle::Group;

const MM: f64 = 1e3;
const KN: f64 = 1e-3;

/// Figure numbers of the per-law figures (body, loops, forces), paper order;
/// (0, 0, 0) for bwbn, which is not in the paper.
pub fn law_figures(m: ModelKind) -> (u32, u32, u32) {
    match m {
        ModelKind::Linear => (11, 12, 13),
        ModelKind::Bilinear => (14, 15, 16),
        ModelKind::Bw => (17, 18, 19),
        ModelKind::Ww => (20, 21, 22),
        ModelKind::Gbw => (23, 24, 25),
        ModelKind::Bwbn => (0, 0, 0),
    }
}

/// What the figures are drawn from.
pub(crate) struct FigureData<'a> {
    pub cfg: &'a Config,
    pub calibration: &'a [CalibrationResult],
    pub varying: &'a [RideRecord],
    pub constant: &'a [RideRecord],
    /// The loop window of each varying ride, sampled finer (same order), or
    /// none: the loops are drawn from the ride's own window.
    pub loops: &'a [Option<LoopWindow>],
    /// The track of the varying ride.
    pub profile: &'a Profile,
    pub speed: &'a SpeedProfile,
    pub duration_s: f64,
    pub constant_speed_mps: f64,
}

fn series(label: &str, x: Vec<f64>, y: Vec<f64>) -> Series {
    Series { label: label.into(), x, y, dashed: false, markers: false, scatter: false }
}

fn panel(title: &str, x_label: &str, y_label: &str, series: Vec<Series>) -> Panel {
    Panel { title: title.into(), x_label: x_label.into(), y_label: y_label.into(), series, ..Default::default() }
}

fn scaled(v: &[f64], s: f64) -> Vec<f64> {
    v.iter().map(|x| x * s).collect()
}

fn figure(stem: &str, caption: &str, panels: Vec<Panel>, cols: usize, size: (u32, u32)) -> Figure {
    Figure { stem: stem.into(), caption: caption.into(), title: None, panels, cols, size }
}

/// How the profile's ride is named in titles: `varying speed` when it
/// reaches the ramps, else the constant speed it rode (a short ride).
pub(crate) fn ride_label(speed: &SpeedProfile, duration: f64) -> String {
    let (lo, hi) = speed.range_over(duration);
    if hi - lo > 1e-9 * hi {
        "varying speed".into()
    } else {
        format!("constant {lo} m/s, the ramp not reached")
    }
}

/// Every figure of the study, in the report's order.
pub(crate) fn figures(d: &FigureData) -> Result<Vec<Figure>> {
    let vl = ride_label(d.speed, d.duration_s);
    let mut figs = vec![fig05(d.calibration), fig07(d.speed, d.duration_s), fig09(d.cfg, d.profile)?, fig10(&d.varying[0])];
    for (k, r) in d.varying.iter().enumerate() {
        figs.extend(law_figures_of(r, d.loops.get(k).and_then(Option::as_ref), &vl));
    }
    let laws: Vec<ModelKind> = d.varying.iter().map(|r| r.model).collect();
    let of = |m: ModelKind| d.varying.iter().find(|r| r.model == m).expect("a ridden law");
    figs.extend(stats_figures(&laws, &|m, c| of(m).stats[c].std, &vl));
    let lines = |ride: &str, ch: &str| {
        let rides = if ride == "varying" { d.varying } else { d.constant };
        rides
            .iter()
            .map(|r| {
                let p = r.psd_of(ch).expect("a PSD channel of the study");
                let (f, d): (Vec<f64>, Vec<f64>) = p.freq.iter().zip(&p.density).filter(|(f, _)| psd_shown(**f)).map(|(f, d)| (*f, *d)).unzip();
                series(r.model.name(), f, d)
            })
            .collect()
    };
    figs.extend(psd_figures(&lines, &vl, d.constant_speed_mps));
    figs.push(fig32(&laws, &|m, c| of(m).dominant[c].first().copied().unwrap_or(0.0)));
    if !d.varying[0].comfort.is_empty() {
        let comfort = |m: ModelKind, ch: &str, key: &str| of(m).comfort_of(ch).map_or(f64::NAN, |c| c.index(key));
        figs.push(fig33(&laws, &comfort, &vl));
    }
    Ok(figs)
}

/// The comfort indices of the study's Table 5 and Fig. 33: (key, label, unit).
pub(crate) const COMFORT_SHOWN: [(&str, &str, &str); 3] =
    [("sperling_wz", "Sperling's W_z", "–"), ("iso2631_aw_mps2", "ISO 2631-1 a_w", "m/s²"), ("en12299_nmv_vertical", "EN 12299 N_MV,z", "–")];

/// Fig. 33 (hysfit's, beyond the paper): the ride comfort of the three
/// floor points by law, one panel per index of [`COMFORT_SHOWN`]; `value`
/// gives (law, channel, key) → the index.
pub(crate) fn fig33(laws: &[ModelKind], value: &dyn Fn(ModelKind, &str, &str) -> f64, vl: &str) -> Figure {
    use crate::vehicle::channels::COMFORT_CHANNELS;
    let places = ["rear (over bogie 1)", "centre", "front (over bogie 2)"];
    let panels: Vec<Panel> = COMFORT_SHOWN
        .iter()
        .map(|(key, label, unit)| Panel {
            title: format!("{label} ({vl})"),
            x_label: "floor point".into(),
            y_label: format!("{label} ({unit})"),
            series: laws
                .iter()
                .map(|&m| Series { label: m.name().into(), y: COMFORT_CHANNELS.iter().map(|ch| value(m, ch, key)).collect(), ..Default::default() })
                .collect(),
            bars: Some(places.iter().map(|p| p.to_string()).collect()),
            ..Default::default()
        })
        .collect();
    figure("fig33_comfort", "Fig. 33 (hysfit): ride comfort of the car-body floor by law, vertical", panels, 3, (1800, 600))
}

/// Fig. 5: per group, W(X) against the reference and the relative error.
fn fig05(calibration: &[CalibrationResult]) -> Figure {
    let panels = Group::ALL.iter().flat_map(|&g| [energy_panel(g, calibration), energy_error_panel(g, calibration)]).collect();
    figure(
        "fig05_energy",
        "Fig. 5: energy dissipated per cycle against amplitude, calibrated laws and the linear reference (left), and their \
relative error W/W_ref − 1 (right)",
        panels,
        2,
        (1400, 1000),
    )
}

/// A curve over the calibration's amplitudes (mm): a law's with markers, the
/// reference's dashed.
fn amplitude_curve(label: String, r: &CalibrationResult, y: Vec<f64>, reference: bool) -> Series {
    Series { label, x: r.amplitudes.iter().map(|x| x * 1e3).collect(), y, dashed: reference, markers: !reference, scatter: false }
}

/// The figure panel of one group's calibration: W(X) of each calibrated law
/// against the linear reference (the paper's Fig. 5), as data.
pub fn energy_panel(group: Group, results: &[CalibrationResult]) -> Panel {
    let mine: Vec<&CalibrationResult> = results.iter().filter(|r| r.group == group).collect();
    let label = |r: &CalibrationResult| format!("{} (RMS {:.3} J)", r.model.long_name(), r.assessment.rms_j);
    let mut series: Vec<Series> = mine.iter().map(|r| amplitude_curve(label(r), r, r.assessment.energy.clone(), false)).collect();
    if let Some(r) = mine.first() {
        // drawn last, so the reference stays visible on top
        series.push(amplitude_curve("linear reference (π b ω X²)".into(), r, r.assessment.energy_ref.clone(), true));
    }
    Panel {
        log_y: false,
        bars: None,
        title: format!("group {group}: energy dissipated per cycle"),
        x_label: "amplitude X (mm)".into(),
        y_label: "loop energy W (J)".into(),
        series,
    }
}

/// The relative error 100 (W/W_ref − 1) (%) of each calibrated law of one
/// group against amplitude, with the reference's 0 % dashed: what the
/// calibration minimises, at a scale where the laws part.
pub fn energy_error_panel(group: Group, results: &[CalibrationResult]) -> Panel {
    let mine: Vec<&CalibrationResult> = results.iter().filter(|r| r.group == group).collect();
    let rel = |w: &[f64], w_ref: &[f64]| w.iter().zip(w_ref).map(|(w, r)| 100.0 * (w / r - 1.0)).collect::<Vec<f64>>();
    let label = |r: &CalibrationResult| format!("{} (RMS {:.2} %)", r.model.long_name(), 100.0 * r.assessment.rms_rel);
    let mut series: Vec<Series> =
        mine.iter().map(|r| amplitude_curve(label(r), r, rel(&r.assessment.energy, &r.assessment.energy_ref), false)).collect();
    if let Some(r) = mine.first() {
        let zero = rel(&r.assessment.energy_ref, &r.assessment.energy_ref);
        series.push(amplitude_curve("linear reference".into(), r, zero, true));
    }
    Panel {
        title: format!("group {group}: relative error of the loop energy"),
        x_label: "amplitude X (mm)".into(),
        y_label: "W/W_ref − 1 (%)".into(),
        series,
        ..Default::default()
    }
}

/// Fig. 7: speed and distance of the varying-speed ride.
fn fig07(speed: &SpeedProfile, duration: f64) -> Figure {
    let t: Vec<f64> = (0..=600).map(|i| duration * i as f64 / 600.0).collect();
    let v = panel("speed", "time t (s)", "speed v (m/s)", vec![series("", t.clone(), t.iter().map(|&t| speed.v(t)).collect())]);
    let s = panel("distance", "time t (s)", "distance s (km)", vec![series("", t.clone(), t.iter().map(|&t| speed.distance(t) / 1e3).collect())]);
    figure("fig07_speed", "Fig. 7: speed and distance of the varying-speed ride", vec![v, s], 2, (1400, 500))
}

/// Fig. 9: the profile's Welch PSD (per cycle/m → per rad/m) against S(Ω).
fn fig09(cfg: &Config, profile: &Profile) -> Result<Figure> {
    let ore = cfg.track.ore()?;
    let mut panels = Vec::new();
    for (name, h) in [("left rail", profile.left()), ("right rail", profile.right())] {
        let p = welch(h, 1.0 / cfg.track.ds_m)?;
        let (mut om, mut est) = (Vec::new(), Vec::new());
        for (f, d) in p.freq.iter().zip(&p.density) {
            let w = 2.0 * std::f64::consts::PI * f;
            if w > 0.0 && w <= 3.0 {
                om.push(w);
                est.push(d / (2.0 * std::f64::consts::PI));
            }
        }
        let ana: Vec<f64> = om.iter().map(|&w| ore.psd(w)).collect();
        let mut pn = panel(
            &format!("{name}: generated track and ORE B176 ({})", cfg.track.quality),
            "wavenumber Ω (rad/m)",
            "PSD S(Ω) (m²/(rad/m))",
            vec![series("generated (Welch)", om.clone(), est), Series { label: "ORE B176".into(), x: om, y: ana, dashed: true, markers: false, scatter: false }],
        );
        pn.log_y = true;
        panels.push(pn);
    }
    Ok(figure("fig09_track_psd", "Fig. 9: PSD of the generated track against ORE B176", panels, 2, (1400, 560)))
}

/// Fig. 10: the excitations over the window (the same for every law).
fn fig10(r0: &RideRecord) -> Figure {
    let tw = &r0.window_time;
    let wheels = [
        ("u_rear_left_m", "rear left"),
        ("u_rear_right_m", "rear right"),
        ("u_front_left_m", "front left"),
        ("u_front_right_m", "front right"),
    ];
    let p = panel(
        "rail heights under the wheels",
        "time t (s)",
        "excitation u (mm)",
        wheels.iter().map(|(c, l)| series(l, tw.clone(), scaled(&r0.window[*c], MM))).collect(),
    );
    figure("fig10_excitation", "Fig. 10: the excitations under the four wheels", vec![p], 1, (1200, 520))
}

/// Where element `e` (1-based) sits, for titles.
fn element_place(e: usize) -> &'static str {
    match e {
        3 => "front left, body–bogie",
        4 => "front right, body–bogie",
        7 => "front left, bogie–wheel",
        8 => "front right, bogie–wheel",
        _ => "",
    }
}

/// Figs. 11–25 of one law: body time courses, loops and forces of elements
/// 3, 4, 7, 8; the loops from `fine` when given.
fn law_figures_of(r: &RideRecord, fine: Option<&LoopWindow>, vl: &str) -> [Figure; 3] {
    let (fb, fl, ff) = law_figures(r.model);
    let name = r.model.long_name();
    let tw = &r.window_time;
    let body: Vec<Panel> = CHANNEL_TABLES[0]
        .2
        .iter()
        .map(|(c, s, u, short)| panel(&format!("{short}, {name}"), "time t (s)", &format!("{short} ({u})"), vec![series("", tw.clone(), scaled(&r.window[*c], *s))]))
        .collect();
    let mut loops = Vec::new();
    let mut forces = Vec::new();
    for (k, e) in LOOP_ELEMENTS.into_iter().enumerate() {
        let f = scaled(&r.window[&format!("F_{e}_N")], KN);
        let (d, fl_) = match fine {
            Some(w) => (scaled(&w.delta[k], MM), scaled(&w.force[k], KN)),
            None => (scaled(&r.window[&format!("delta_{e}_m")], MM), f.clone()),
        };
        let title = format!("{name}, element {e} ({})", element_place(e));
        loops.push(panel(&title, "deflection δ (mm)", "force F (kN)", vec![series("", d, fl_)]));
        forces.push(panel(&title, "time t (s)", &format!("force F_{e} (kN)"), vec![series("", tw.clone(), f)]));
    }
    let body = figure(&format!("fig{fb}_{}_body", r.model.name()), &format!("Fig. {fb}: body and bogie responses, {name} elements (10 s window, {vl})"), body, 2, (1400, 900));
    let rate = match fine {
        Some(w) if w.time.len() > 1 => format!(", sampled at {:.0} Hz", (w.time.len() - 1) as f64 / (w.time[w.time.len() - 1] - w.time[0])),
        _ => String::new(),
    };
    let mut loops = figure(
        &format!("fig{fl}_{}_loops", r.model.name()),
        &format!("Fig. {fl}: hysteresis loops of elements 3, 4 (body–bogie) and 7, 8 (bogie–wheel), {name}"),
        loops,
        2,
        (1400, 1040),
    );
    loops.title = Some(format!("Hysteresis loops, {name} elements (10 s window, {vl}{rate})"));
    let forces = figure(&format!("fig{ff}_{}_forces", r.model.name()), &format!("Fig. {ff}: forces of elements 3, 4, 7, 8 against time, {name}"), forces, 2, (1400, 900));
    [body, loops, forces]
}

/// Figs. 26–28: σ bars per law, one panel per unit (mm and mrad apart).
pub(crate) fn stats_figures(laws: &[ModelKind], sd: &dyn Fn(ModelKind, &str) -> f64, vl: &str) -> Vec<Figure> {
    let mut figs = Vec::new();
    for (k, (stem, title, chans)) in CHANNEL_TABLES.iter().enumerate() {
        let what = title.split(": ").nth(1).unwrap_or(title);
        let mut units: Vec<&str> = Vec::new();
        for c in chans {
            if !units.contains(&c.2) {
                units.push(c.2);
            }
        }
        let panels: Vec<Panel> = units
            .iter()
            .map(|&unit| {
                let mine: Vec<_> = chans.iter().filter(|c| c.2 == unit).collect();
                let series = laws
                    .iter()
                    .map(|&m| Series {
                        label: m.name().into(),
                        y: mine.iter().map(|(c, s, _, _)| sd(m, c) * s).collect(),
                        ..Default::default()
                    })
                    .collect();
                let title = if units.len() > 1 { format!("{what} in {unit} (standard deviation, {vl})") } else { format!("{what} (standard deviation, {vl})") };
                Panel {
                    title,
                    x_label: "channel".into(),
                    y_label: format!("standard deviation σ ({unit})"),
                    series,
                    bars: Some(mine.iter().map(|(_, _, u, s)| format!("{s} ({u})")).collect()),
                    ..Default::default()
                }
            })
            .collect();
        let n = 26 + k;
        let (cols, width) = (panels.len(), 1200 + 400 * (panels.len() as u32 - 1));
        figs.push(figure(
            &format!("fig{n}_stats_{}", stem.split('_').nth(1).unwrap_or("x")),
            &format!("Fig. {n}: standard deviations of {what} by law"),
            panels,
            cols,
            (width, 600),
        ));
    }
    figs
}

/// The frequencies the PSD figures show (Hz): (0, 20].
pub(crate) fn psd_shown(f: f64) -> bool {
    f > 0.0 && f <= 20.0
}

/// Figs. 29–31: PSDs of y_C (both rides) and of the forces; `lines(ride,
/// channel)` gives a panel's series (`ride` `varying` or `constant`).
pub(crate) fn psd_figures(lines: &dyn Fn(&str, &str) -> Vec<Series>, vl: &str, v_const: f64) -> [Figure; 3] {
    let psd_panel = |title: &str, ride: &str, ch: &str, unit: &str| {
        Panel { log_y: true, ..panel(title, "frequency f (Hz)", &format!("PSD ({unit}²/Hz)"), lines(ride, ch)) }
    };
    [
        figure(
            "fig29_psd_yC",
            &format!("Fig. 29: PSD of the body displacement y_C, the profile's ride ({vl}) and the constant-speed ride"),
            vec![psd_panel(&format!("y_C, {vl}"), "varying", "y_C_m", "m"), psd_panel(&format!("y_C, constant {v_const} m/s"), "constant", "y_C_m", "m")],
            2,
            (1400, 560),
        ),
        figure(
            "fig30_psd_F3_F4",
            &format!("Fig. 30: PSD of the body–bogie forces F_3 and F_4 (group A), {vl}"),
            vec![psd_panel("F_3", "varying", "F_3_N", "N"), psd_panel("F_4", "varying", "F_4_N", "N")],
            2,
            (1400, 560),
        ),
        figure(
            "fig31_psd_F7_F8",
            &format!("Fig. 31: PSD of the bogie–wheel forces F_7 and F_8 (group B), {vl}"),
            vec![psd_panel("F_7", "varying", "F_7_N", "N"), psd_panel("F_8", "varying", "F_8_N", "N")],
            2,
            (1400, 560),
        ),
    ]
}

/// Fig. 32: dominant frequency per channel and law.
pub(crate) fn fig32(laws: &[ModelKind], f1: &dyn Fn(ModelKind, &str) -> f64) -> Figure {
    let cats: Vec<String> = PSD_CHANNELS.iter().map(|c| c.trim_end_matches("_m").trim_end_matches("_N").to_string()).collect();
    let series = laws
        .iter()
        .map(|&m| Series {
            label: m.name().into(),
            y: PSD_CHANNELS.iter().map(|c| f1(m, c)).collect(),
            ..Default::default()
        })
        .collect();
    let p = Panel {
        title: "highest PSD peak by channel".into(),
        x_label: "channel".into(),
        y_label: "dominant frequency f₁ (Hz)".into(),
        series,
        bars: Some(cats),
        ..Default::default()
    };
    figure("fig32_dominant", "Fig. 32: dominant frequencies (highest PSD peak), varying-speed ride", vec![p], 1, (1200, 600))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_law_has_three_figure_numbers() {
        let mut all: Vec<u32> = ModelKind::ALL.iter().flat_map(|&m| { let (a, b, c) = law_figures(m); [a, b, c] }).collect();
        all.sort();
        assert_eq!(all, (11..=25).collect::<Vec<u32>>());
    }

    #[test]
    fn the_error_panel_is_zero_for_the_reference_and_the_relative_error_for_a_law() {
        let cfg = Config::paper();
        let cal = super::super::calibrate_laws(&cfg, &[ModelKind::Bw]).unwrap();
        assert_eq!(cal.len(), 2);
        for g in Group::ALL {
            let p = energy_error_panel(g, &cal);
            let r = cal.iter().find(|c| c.group == g).unwrap();
            assert_eq!(p.series.len(), 2);
            let reference = &p.series[1];
            assert!(reference.dashed && reference.y.iter().all(|y| *y == 0.0), "{:?}", reference.y);
            for (j, y) in p.series[0].y.iter().enumerate() {
                let (w, w_ref) = (r.assessment.energy[j], r.assessment.energy_ref[j]);
                assert!((y - 100.0 * (w - w_ref) / w_ref).abs() < 1e-9, "{y}");
            }
            assert_eq!(p.series[0].x, energy_panel(g, &cal).series[0].x);
        }
    }
}
