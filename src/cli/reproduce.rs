//! `hysfit reproduce`: the paper's whole study in one command (calibration,
//! the varying-speed and the constant 25 m/s rides of all five laws), with
//! figures (PNG and SVG), Tables 1–4 (CSV and Markdown) and a report
//! (Markdown, and HTML with the figures embedded) that checks the paper's
//! findings (docs/model.md §6).

use super::say;
use super::units::show_param;
use super::Outcome;
use anyhow::{Context, Result};
use hysfit::calibrate::{calibrate_many, CalibrationResult};
use hysfit::hysteresis::{Element, ModelKind};
use hysfit::io::config::Config;
use hysfit::plot::{render_grid, Format, Panel, Series};
use hysfit::report::{html, markdown, Block};
use hysfit::signal::welch::welch;
use hysfit::study::{findings, record_ride, Finding, RideRecord, PSD_CHANNELS};
use hysfit::track::{Profile, SpeedProfile};
use hysfit::vehicle::{Group, Vehicle};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `hysfit reproduce`.
#[derive(Debug, clap::Args)]
#[command(allow_negative_numbers = true)]
pub struct Args {
    /// Configuration TOML (vehicle, track, ride, calibration). Default: the
    /// embedded configs/paper.toml.
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Folder for everything the study writes (made if missing; existing
    /// files of the same names are replaced).
    #[arg(long, default_value = "results", value_name = "DIR")]
    out: PathBuf,
    /// Ride duration (s) of both rides; default: the config's [ride]
    /// duration_s (3600).
    #[arg(long, value_name = "S")]
    duration: Option<f64>,
    /// Speed of the constant-speed ride (m/s).
    #[arg(long, default_value_t = 25.0, value_name = "V")]
    constant_speed: f64,
    /// Print the findings as one JSON document on stdout.
    #[arg(long)]
    json: bool,
}

/// Figures: (file stem, caption).
const FIGURES: [(&str, &str); 5] = [
    ("fig05_energy", "Fig. 5: energy dissipated per cycle against amplitude, calibrated laws and the linear reference"),
    ("fig07_speed", "Fig. 7: speed and distance of the varying-speed ride"),
    ("fig09_track_psd", "Fig. 9: PSD of the generated track against ORE B176"),
    ("fig10_excitation", "Fig. 10: the excitations under the four wheels"),
    ("fig32_dominant", "Fig. 32: dominant frequencies (highest PSD peak), varying-speed ride"),
];

/// Figure numbers of the per-law figures (body, loops, forces), paper order.
fn law_figures(m: ModelKind) -> (u32, u32, u32) {
    match m {
        ModelKind::Linear => (11, 12, 13),
        ModelKind::Bilinear => (14, 15, 16),
        ModelKind::Bw => (17, 18, 19),
        ModelKind::Ww => (20, 21, 22),
        ModelKind::Gbw => (23, 24, 25),
    }
}

const MM: f64 = 1e3;
const KN: f64 = 1e-3;

/// (channel, scale, unit, short name) of Tables 1–3.
const TABLES: [(&str, &str, [(&str, f64, &str, &str); 4]); 3] = [
    (
        "table1_body",
        "Table 1: body and bogies",
        [("y_C_m", MM, "mm", "y_C"), ("theta_C_rad", 1e3, "mrad", "θ_C"), ("y_1_m", MM, "mm", "y_1"), ("y_2_m", MM, "mm", "y_2")],
    ),
    (
        "table2_deflections",
        "Table 2: deflections of the front elements",
        [("delta_3_m", MM, "mm", "δ_3"), ("delta_4_m", MM, "mm", "δ_4"), ("delta_7_m", MM, "mm", "δ_7"), ("delta_8_m", MM, "mm", "δ_8")],
    ),
    (
        "table3_forces",
        "Table 3: forces of the front elements",
        [("F_3_N", KN, "kN", "F_3"), ("F_4_N", KN, "kN", "F_4"), ("F_7_N", KN, "kN", "F_7"), ("F_8_N", KN, "kN", "F_8")],
    ),
];

struct Out {
    dir: PathBuf,
    written: Vec<String>,
}

impl Out {
    fn write(&mut self, rel: &str, bytes: &[u8]) -> Result<()> {
        let p = self.dir.join(rel);
        hysfit::io::write_output(&p, bytes).with_context(|| format!("writing {}", p.display()))?;
        self.written.push(rel.to_string());
        Ok(())
    }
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

/// A figure rendered as PNG and SVG.
struct Figure {
    stem: String,
    caption: String,
    panels: Vec<Panel>,
    cols: usize,
    size: (u32, u32),
}

pub fn run(a: Args) -> Result<Outcome> {
    let t0 = Instant::now();
    let cfg = Config::load(a.config.as_deref())?;
    let duration = a.duration.unwrap_or(cfg.ride.duration_s);
    if !(duration.is_finite() && duration >= 20.0) {
        return Err(super::UsageError(format!("--duration {duration}: must be at least 20 s")).into());
    }
    if !(a.constant_speed.is_finite() && a.constant_speed > 0.0) {
        return Err(super::UsageError(format!("--constant-speed {}: must be a positive speed in m/s", a.constant_speed)).into());
    }
    let speed = cfg.speed();
    speed.validate()?;
    let opts = cfg.sim_options()?;
    // check the folder before any work, make it only after the inputs passed
    let written = |rel: &Path| {
        rel == Path::new("report.md")
            || rel == Path::new("report.html")
            || rel.starts_with("figures")
            || rel.starts_with("tables")
    };
    super::check_output_dir(&[("--config", a.config.as_deref())], "--out", &a.out, &written)?;
    let probe = if a.out.is_dir() { a.out.join("report.md") } else { a.out.clone() };
    hysfit::io::check_writable(&probe)?;
    let say = |msg: &str| {
        if !a.json {
            eprintln!("[{:5.1} s] {msg}", t0.elapsed().as_secs_f64());
        }
    };

    say("calibrating 4 laws × 2 groups");
    let mut jobs = Vec::new();
    for m in ModelKind::NONLINEAR {
        for g in Group::ALL.map(Group::name) {
            let cal = cfg.calibration(m, g, cfg.solver.objective)?;
            let o = hysfit::fit::FitOptions { seed: Config::calibration_seed(cfg.solver.seed, m, g), ..cfg.fit_options() };
            jobs.push((cal, o));
        }
    }
    let calibration: Vec<CalibrationResult> = calibrate_many(&jobs, &|_| {}).into_iter().collect::<hysfit::Result<_>>()?;
    let mut elements: BTreeMap<(ModelKind, Group), Element> = BTreeMap::new();
    for g in Group::ALL {
        elements.insert((ModelKind::Linear, g), Element::Linear(cfg.group(g.name())?));
    }
    for r in &calibration {
        elements.insert((r.model, r.group.parse::<Group>()?), r.element.clone());
    }

    say("generating the tracks");
    let constant = SpeedProfile::constant(a.constant_speed);
    let profile_v = cfg.track.generate(cfg.vehicle.wheelbase(), &speed, duration)?;
    let profile_c = cfg.track.generate(cfg.vehicle.wheelbase(), &constant, duration)?;
    // plotting window: 10 s from the middle of the ride
    let w0 = (0.5 * duration - 5.0).max(0.0);
    let window = (w0, w0 + 10.0);

    say(&format!("riding 5 laws × 2 rides of {duration} s"));
    let mut jobs: Vec<(ModelKind, bool)> = Vec::new();
    for m in ModelKind::ALL {
        jobs.push((m, true));
        jobs.push((m, false));
    }
    let rides: Vec<(ModelKind, bool, RideRecord)> = jobs
        .par_iter()
        .map(|&(m, varying)| -> Result<(ModelKind, bool, RideRecord)> {
            let v = Vehicle {
                params: cfg.vehicle,
                elements: std::array::from_fn(|i| elements[&(m, Vehicle::group_of(i))].clone()),
            };
            let (p, s) = if varying { (&profile_v, speed) } else { (&profile_c, constant) };
            let r = record_ride(m, &v, p, s, duration, &opts, window).with_context(|| format!("{m} ride"))?;
            Ok((m, varying, r))
        })
        .collect::<Result<_>>()?;
    let varying: Vec<RideRecord> = rides.iter().filter(|r| r.1).map(|r| r.2.clone()).collect();
    let steady: Vec<RideRecord> = rides.iter().filter(|r| !r.1).map(|r| r.2.clone()).collect();
    let found = findings(&calibration, &varying);

    say("drawing the figures");
    let figures = build_figures(&cfg, &calibration, &varying, &steady, &profile_v, &speed, duration, a.constant_speed)?;
    hysfit::io::create_dir(&a.out)?;
    hysfit::io::create_dir(&a.out.join("figures"))?;
    hysfit::io::create_dir(&a.out.join("tables"))?;
    let mut out = Out { dir: a.out.clone(), written: Vec::new() };
    let rendered: Vec<(String, Vec<u8>, Vec<u8>)> = figures
        .par_iter()
        .map(|f| -> Result<(String, Vec<u8>, Vec<u8>)> {
            let png = render_grid(&f.panels, f.cols, Format::Png, f.size.0, f.size.1, &format!("{}.png", f.stem))?;
            let svg = render_grid(&f.panels, f.cols, Format::Svg, f.size.0, f.size.1, &format!("{}.svg", f.stem))?;
            Ok((f.stem.clone(), png, svg))
        })
        .collect::<Result<_>>()?;
    let mut png_bytes: BTreeMap<String, Vec<u8>> = BTreeMap::new();
    for (stem, png, svg) in rendered {
        out.write(&format!("figures/{stem}.png"), &png)?;
        out.write(&format!("figures/{stem}.svg"), &svg)?;
        png_bytes.insert(format!("figures/{stem}.png"), png);
    }

    say("writing the tables and the report");
    let tables = build_tables(&calibration, &varying, &steady);
    for t in &tables {
        out.write(&format!("tables/{}.csv", t.stem), t.csv().as_bytes())?;
        out.write(&format!("tables/{}.md", t.stem), t.markdown().as_bytes())?;
    }
    let blocks = report_blocks(&cfg, duration, a.constant_speed, &figures, &tables, &found, &varying, t0.elapsed().as_secs_f64());
    out.write("report.md", markdown(&blocks).as_bytes())?;
    let page = html("hysfit: the paper's study", &blocks, &|p| png_bytes.get(p).map(|b| b.as_slice()));
    out.write("report.html", page.as_bytes())?;

    let elapsed = t0.elapsed().as_secs_f64();
    if a.json {
        let doc = serde_json::json!({
            "out": a.out.display().to_string(),
            "duration_s": duration,
            "seconds": elapsed,
            "files": out.written,
            "findings": found.iter().map(|f| serde_json::json!({
                "number": f.number, "claim": f.claim, "reproduced": f.reproduced, "evidence": f.evidence,
            })).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&doc)?);
    } else {
        say!("The paper's findings with this configuration ({duration} s rides):");
        for f in &found {
            say!("  {} {}: {}", f.number, if f.reproduced { "reproduced    " } else { "NOT reproduced" }, f.claim);
        }
        say!(
            "\n{} files in {} ({} figures as PNG and SVG, {} tables as CSV and Markdown, report.md, report.html) in {elapsed:.1} s",
            out.written.len(),
            a.out.display(),
            figures.len(),
            tables.len()
        );
    }
    let converged = calibration.iter().all(|c| c.converged);
    if !converged {
        eprintln!("hysfit: warning: a calibration did not converge; see tables/calibration.md");
        return Ok(Outcome::NotConverged);
    }
    Ok(Outcome::Converged)
}

#[allow(clippy::too_many_arguments)]
/// How the profile's ride is named in titles: `varying speed` when it
/// reaches the ramps, else the constant speed it rode (a short ride).
fn ride_label(speed: &SpeedProfile, duration: f64) -> String {
    let (lo, hi) = speed.range_over(duration);
    if hi - lo > 1e-9 * hi {
        "varying speed".into()
    } else {
        format!("constant {lo} m/s, the ramp not reached")
    }
}

fn build_figures(
    cfg: &Config,
    calibration: &[CalibrationResult],
    varying: &[RideRecord],
    steady: &[RideRecord],
    profile: &Profile,
    speed: &SpeedProfile,
    duration: f64,
    v_const: f64,
) -> Result<Vec<Figure>> {
    let vl = ride_label(speed, duration);
    let mut figs = Vec::new();
    let fig = |stem: &str, caption: &str, panels: Vec<Panel>, cols: usize, size: (u32, u32)| Figure {
        stem: stem.into(),
        caption: caption.into(),
        panels,
        cols,
        size,
    };
    // Fig. 5
    figs.push(fig(
        FIGURES[0].0,
        FIGURES[0].1,
        vec![hysfit::study::energy_panel("A", calibration), hysfit::study::energy_panel("B", calibration)],
        2,
        (1400, 560),
    ));
    // Fig. 7
    let t: Vec<f64> = (0..=600).map(|i| duration * i as f64 / 600.0).collect();
    figs.push(fig(
        FIGURES[1].0,
        FIGURES[1].1,
        vec![
            panel("speed", "time t (s)", "speed v (m/s)", vec![series("v(t)", t.clone(), t.iter().map(|&t| speed.v(t)).collect())]),
            panel(
                "distance",
                "time t (s)",
                "distance s (km)",
                vec![series("s(t)", t.clone(), t.iter().map(|&t| speed.distance(t) / 1e3).collect())],
            ),
        ],
        2,
        (1400, 500),
    ));
    // Fig. 9: the profile's Welch PSD (per cycle/m → per rad/m) against S(Ω)
    let ore = cfg.track.ore()?;
    let ds = cfg.track.ds_m;
    let mut track_panels = Vec::new();
    for (name, h) in [("left rail", profile.left()), ("right rail", profile.right())] {
        let p = welch(h, 1.0 / ds)?;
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
        track_panels.push(pn);
    }
    figs.push(fig(FIGURES[2].0, FIGURES[2].1, track_panels, 2, (1400, 560)));
    // Fig. 10: excitations over the window (the same for every law)
    let r0 = &varying[0];
    let tw = &r0.window_time;
    let wheels = [
        ("u_rear_left_m", "rear left"),
        ("u_rear_right_m", "rear right"),
        ("u_front_left_m", "front left"),
        ("u_front_right_m", "front right"),
    ];
    figs.push(fig(
        FIGURES[3].0,
        FIGURES[3].1,
        vec![panel(
            "rail heights under the wheels",
            "time t (s)",
            "excitation u (mm)",
            wheels.iter().map(|(c, l)| series(l, tw.clone(), scaled(&r0.window[*c], MM))).collect(),
        )],
        1,
        (1200, 520),
    ));
    // Figs. 11–25: per law, body time courses, loops and forces of elements 3, 4, 7, 8
    for r in varying {
        let (fb, fl, ff) = law_figures(r.model);
        let name = r.model.long_name();
        let tw = &r.window_time;
        let body: Vec<Panel> = TABLES[0]
            .2
            .iter()
            .map(|(c, s, u, short)| panel(&format!("{short}, {name}"), "time t (s)", &format!("{short} ({u})"), vec![series(short, tw.clone(), scaled(&r.window[*c], *s))]))
            .collect();
        figs.push(fig(
            &format!("fig{fb}_{}_body", r.model.name()),
            &format!("Fig. {fb}: body and bogie responses, {name} elements (10 s window, {vl})"),
            body,
            2,
            (1400, 900),
        ));
        let mut loops = Vec::new();
        let mut forces = Vec::new();
        for e in [3, 4, 7, 8] {
            let d = scaled(&r.window[&format!("delta_{e}_m")], MM);
            let f = scaled(&r.window[&format!("F_{e}_N")], KN);
            loops.push(panel(&format!("element {e}"), "deflection δ (mm)", "force F (kN)", vec![series(&format!("element {e}"), d, f.clone())]));
            forces.push(panel(&format!("element {e}"), "time t (s)", "force F (kN)", vec![series(&format!("F_{e}"), tw.clone(), f)]));
        }
        figs.push(fig(
            &format!("fig{fl}_{}_loops", r.model.name()),
            &format!("Fig. {fl}: hysteresis loops of elements 3, 4 (body–bogie) and 7, 8 (bogie–wheel), {name}"),
            loops,
            2,
            (1400, 1000),
        ));
        figs.push(fig(
            &format!("fig{ff}_{}_forces", r.model.name()),
            &format!("Fig. {ff}: forces of elements 3, 4, 7, 8 against time, {name}"),
            forces,
            2,
            (1400, 900),
        ));
    }
    // Figs. 26–28: σ bars per law
    for (k, (stem, title, chans)) in TABLES.iter().enumerate() {
        let cats: Vec<String> = chans.iter().map(|(_, _, u, s)| format!("{s} ({u})")).collect();
        let series: Vec<Series> = varying
            .iter()
            .map(|r| Series {
                label: r.model.name().into(),
                y: chans.iter().map(|(c, s, _, _)| r.stats[*c].std * s).collect(),
                ..Default::default()
            })
            .collect();
        let p = Panel {
            title: format!("{} (standard deviation, {vl})", title.split(": ").nth(1).unwrap_or(title)),
            x_label: "channel".into(),
            y_label: "standard deviation σ (unit as in the channel name)".into(),
            series,
            bars: Some(cats),
            ..Default::default()
        };
        let n = 26 + k;
        figs.push(fig(
            &format!("fig{n}_stats_{}", stem.split('_').nth(1).unwrap_or("x")),
            &format!("Fig. {n}: standard deviations of {} by law", title.split(": ").nth(1).unwrap_or(title)),
            vec![p],
            1,
            (1200, 600),
        ));
    }
    // Figs. 29–31: PSDs
    let psd_panel = |title: &str, rides: &[RideRecord], ch: &str, unit: &str| {
        let mut p = panel(
            title,
            "frequency f (Hz)",
            &format!("PSD ({unit}²/Hz)"),
            rides
                .iter()
                .map(|r| {
                    let p = &r.psd[ch];
                    let (f, d): (Vec<f64>, Vec<f64>) = p.freq.iter().zip(&p.density).filter(|(f, _)| **f > 0.0 && **f <= 20.0).map(|(f, d)| (*f, *d)).unzip();
                    series(r.model.name(), f, d)
                })
                .collect(),
        );
        p.log_y = true;
        p
    };
    figs.push(fig(
        "fig29_psd_yC",
        &format!("Fig. 29: PSD of the body displacement y_C, the profile's ride ({vl}) and the constant-speed ride"),
        vec![
            psd_panel(&format!("y_C, {vl}"), varying, "y_C_m", "m"),
            psd_panel(&format!("y_C, constant {v_const} m/s"), steady, "y_C_m", "m"),
        ],
        2,
        (1400, 560),
    ));
    figs.push(fig(
        "fig30_psd_F3_F4",
        &format!("Fig. 30: PSD of the body–bogie forces F_3 and F_4 (group A), {vl}"),
        vec![psd_panel("F_3", varying, "F_3_N", "N"), psd_panel("F_4", varying, "F_4_N", "N")],
        2,
        (1400, 560),
    ));
    figs.push(fig(
        "fig31_psd_F7_F8",
        &format!("Fig. 31: PSD of the bogie–wheel forces F_7 and F_8 (group B), {vl}"),
        vec![psd_panel("F_7", varying, "F_7_N", "N"), psd_panel("F_8", varying, "F_8_N", "N")],
        2,
        (1400, 560),
    ));
    // Fig. 32: dominant frequency per channel and law
    let cats: Vec<String> = PSD_CHANNELS.iter().map(|c| c.trim_end_matches("_m").trim_end_matches("_N").to_string()).collect();
    let series32: Vec<Series> = varying
        .iter()
        .map(|r| Series {
            label: r.model.name().into(),
            y: PSD_CHANNELS.iter().map(|c| r.dominant[*c].first().copied().unwrap_or(0.0)).collect(),
            ..Default::default()
        })
        .collect();
    figs.push(fig(
        FIGURES[4].0,
        FIGURES[4].1,
        vec![Panel {
            title: "highest PSD peak by channel".into(),
            x_label: "channel".into(),
            y_label: "dominant frequency f₁ (Hz)".into(),
            series: series32,
            bars: Some(cats),
            ..Default::default()
        }],
        1,
        (1200, 600),
    ));
    Ok(figs)
}

/// A table with a file stem and a title.
struct Table {
    stem: String,
    title: String,
    header: Vec<String>,
    rows: Vec<Vec<String>>,
}

impl Table {
    fn csv(&self) -> String {
        let mut w = csv::Writer::from_writer(Vec::new());
        let _ = w.write_record(&self.header);
        for r in &self.rows {
            let _ = w.write_record(r);
        }
        String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
    }
    fn markdown(&self) -> String {
        format!("# {}\n\n", self.title) + &markdown(&[Block::Table { header: self.header.clone(), rows: self.rows.clone() }])
    }
}

fn build_tables(calibration: &[CalibrationResult], varying: &[RideRecord], steady: &[RideRecord]) -> Vec<Table> {
    let mut out = Vec::new();
    // calibration: RMS errors and parameters
    let mut rows = Vec::new();
    for c in calibration {
        let params: Vec<String> = c.element.params().iter().map(|(n, v)| show_param(n, *v)).collect();
        rows.push(vec![
            c.group.clone(),
            c.model.name().into(),
            format!("{:.4}", c.assessment.rms_j),
            format!("{:.3}", 100.0 * c.assessment.rms_rel),
            params.join("; "),
        ]);
    }
    out.push(Table {
        stem: "calibration".into(),
        title: "Calibrated parameters and RMS loop-energy errors (24 amplitudes, 0.5–12 mm)".into(),
        header: vec!["group".into(), "law".into(), "rms_J".into(), "rms_percent".into(), "parameters (SI)".into()],
        rows,
    });
    // Tables 1–3: mean and σ per law, both rides
    for (stem, title, chans) in TABLES.iter() {
        let mut header = vec!["ride".to_string(), "law".to_string()];
        for (c, _, u, _) in chans {
            let base = c.rsplit_once('_').map_or(*c, |x| x.0);
            header.push(format!("{base}_mean_{u}"));
            header.push(format!("{base}_std_{u}"));
        }
        let mut rows = Vec::new();
        for (ride, rs) in [("varying", varying), ("constant", steady)] {
            for r in rs {
                let mut row = vec![ride.to_string(), r.model.name().to_string()];
                for (c, s, _, _) in chans {
                    let st = r.stats[*c];
                    row.push(format!("{:.5}", st.mean * s));
                    row.push(format!("{:.5}", st.std * s));
                }
                rows.push(row);
            }
        }
        out.push(Table { stem: stem.to_string(), title: format!("{title}: mean and standard deviation"), header, rows });
    }
    // Table 4: dominant frequencies
    let mut header = vec!["ride".to_string(), "law".to_string()];
    for c in PSD_CHANNELS {
        let base = c.rsplit_once('_').map_or(c, |x| x.0);
        header.push(format!("{base}_f1_hz"));
        header.push(format!("{base}_f2_hz"));
        header.push(format!("{base}_f3_hz"));
    }
    let mut rows = Vec::new();
    for (ride, rs) in [("varying", varying), ("constant", steady)] {
        for r in rs {
            let mut row = vec![ride.to_string(), r.model.name().to_string()];
            for c in PSD_CHANNELS {
                let f = &r.dominant[c];
                for k in 0..3 {
                    row.push(f.get(k).map_or("".into(), |x| format!("{x:.3}")));
                }
            }
            rows.push(row);
        }
    }
    out.push(Table { stem: "table4_dominant".into(), title: "Table 4: dominant frequencies (Hz), highest peak first".into(), header, rows });
    out
}

#[allow(clippy::too_many_arguments)]
fn report_blocks(
    cfg: &Config,
    duration: f64,
    v_const: f64,
    figures: &[Figure],
    tables: &[Table],
    found: &[Finding],
    varying: &[RideRecord],
    seconds: f64,
) -> Vec<Block> {
    let mut b = vec![Block::Heading(1, "The paper's study, reproduced by hysfit".into())];
    b.push(Block::Paragraph(format!(
        "Sága, Minárik, Vaško, Majko, *Implementation of Hysteretic Models into Mechanical Systems for the Purpose of Digital \
Twin Modelling to Support the Technical Diagnostics*, CMES 146(3), 2026, with hysfit {} on this configuration: ORE B176 {} \
track (seed {}, {} generator), the speed profile's ride ({}) and a constant {v_const} m/s ride, {duration} s each, five laws; \
calibration seed {}. Values the paper does not publish are assumptions of hysfit (see configs/paper.toml). The study took \
{seconds:.1} s before the report was written.",
        env!("CARGO_PKG_VERSION"),
        cfg.track.quality,
        cfg.track.seed,
        cfg.track.generator,
        cfg.speed().describe(duration),
        cfg.solver.seed
    )));
    b.push(Block::Heading(2, "Findings".into()));
    b.push(Block::Paragraph("Each finding of the paper (docs/model.md §6), and what hysfit finds with this configuration.".into()));
    b.push(Block::List(
        found
            .iter()
            .map(|f| {
                format!("**{}** (finding {}): {}. {}.", if f.reproduced { "reproduced" } else { "not reproduced" }, f.number, f.claim, f.evidence)
            })
            .collect(),
    ));
    let fig_block = |f: &Figure| Block::Figure {
        png: format!("figures/{}.png", f.stem),
        svg: format!("figures/{}.svg", f.stem),
        caption: f.caption.clone(),
    };
    let find = |prefix: &str| -> Vec<&Figure> { figures.iter().filter(|f| f.stem.starts_with(prefix)).collect() };
    b.push(Block::Heading(2, "Calibration (paper §2.2)".into()));
    b.extend(find("fig05").into_iter().map(fig_block));
    let table_block = |t: &Table| {
        vec![Block::Heading(3, t.title.clone()), Block::Table { header: t.header.clone(), rows: t.rows.clone() }]
    };
    for t in tables.iter().filter(|t| t.stem == "calibration") {
        b.extend(table_block(t));
    }
    b.push(Block::Heading(2, "Ride and track (paper §3)".into()));
    for p in ["fig07", "fig09", "fig10"] {
        b.extend(find(p).into_iter().map(fig_block));
    }
    b.push(Block::Heading(2, "Responses by law (paper §4)".into()));
    for r in varying {
        b.push(Block::Heading(3, r.model.long_name().to_string()));
        let (fb, fl, ff) = law_figures(r.model);
        for n in [fb, fl, ff] {
            b.extend(find(&format!("fig{n}_")).into_iter().map(fig_block));
        }
    }
    b.push(Block::Heading(2, "Statistics (paper Tables 1–3, Figs. 26–28)".into()));
    for t in tables.iter().filter(|t| t.stem.starts_with("table") && t.stem != "table4_dominant") {
        b.extend(table_block(t));
    }
    for p in ["fig26", "fig27", "fig28"] {
        b.extend(find(p).into_iter().map(fig_block));
    }
    b.push(Block::Heading(2, "Spectra and dominant frequencies (paper §5, Table 4, Figs. 29–32)".into()));
    for p in ["fig29", "fig30", "fig31"] {
        b.extend(find(p).into_iter().map(fig_block));
    }
    for t in tables.iter().filter(|t| t.stem == "table4_dominant") {
        b.extend(table_block(t));
    }
    b.extend(find("fig32").into_iter().map(fig_block));
    b.push(Block::Heading(2, "Files".into()));
    let mut files: Vec<String> = figures.iter().map(|f| format!("figures/{0}.png, figures/{0}.svg", f.stem)).collect();
    files.extend(tables.iter().map(|t| format!("tables/{0}.csv, tables/{0}.md", t.stem)));
    b.push(Block::List(files));
    b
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
}
