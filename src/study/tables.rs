//! The study's tables: the calibration, and the paper's Tables 1–4 (means,
//! standard deviations and dominant frequencies by law and ride), as text
//! cells.

use super::ride::{RideRecord, PSD_CHANNELS};
use crate::calibrate::CalibrationResult;
use crate::report::{markdown, Block};

const MM: f64 = 1e3;
const KN: f64 = 1e-3;

/// A channel of Tables 1–3: (channel, scale to the shown unit, unit, symbol).
pub type TableChannel = (&'static str, f64, &'static str, &'static str);

/// Tables 1–3: (file stem, title, channels).
pub const CHANNEL_TABLES: [(&str, &str, [TableChannel; 4]); 3] = [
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

/// A table with a file stem and a title, its cells as text.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// File name without extension (`table1_body`).
    pub stem: String,
    /// Title (`Table 1: …`).
    pub title: String,
    /// Column names (the CSV header).
    pub header: Vec<String>,
    /// Rows of cells.
    pub rows: Vec<Vec<String>>,
}

impl Table {
    /// The table as Markdown under its title.
    pub fn markdown(&self) -> String {
        format!("# {}\n\n", self.title) + &markdown(&[Block::Table { header: self.header.clone(), rows: self.rows.clone() }])
    }
}

/// The calibration table: RMS errors and the parameters, each in the unit
/// people read ([`crate::hysteresis::Param::show_named`]: `k = 219.9000 kN/m`).
pub(crate) fn calibration_table(calibration: &[CalibrationResult]) -> Table {
    let rows = calibration
        .iter()
        .map(|c| {
            let params: Vec<String> = c.model.params().iter().map(|l| l.param.show_named(c.element.get(l.param))).collect();
            vec![
                c.group.to_string(),
                c.model.name().into(),
                format!("{:.4}", c.assessment.rms_j),
                format!("{:.3}", 100.0 * c.assessment.rms_rel),
                params.join("; "),
            ]
        })
        .collect();
    Table {
        stem: "calibration".into(),
        title: "Calibrated parameters and RMS loop-energy errors (24 amplitudes, 0.5–12 mm)".into(),
        header: vec!["group".into(), "law".into(), "rms_J".into(), "rms_percent".into(), "parameters (SI)".into()],
        rows,
    }
}

/// The header of Tables 1–3: ride, law, then mean and σ of each channel
/// with its unit.
pub(super) fn channel_header(chans: &[TableChannel]) -> Vec<String> {
    let mut header = vec!["ride".to_string(), "law".to_string()];
    for (c, _, u, _) in chans {
        let base = c.rsplit_once('_').map_or(*c, |x| x.0);
        header.push(format!("{base}_mean_{u}"));
        header.push(format!("{base}_std_{u}"));
    }
    header
}

/// Tables 1–3: mean and σ per law, both rides.
fn channel_table(stem: &str, title: &str, chans: &[TableChannel], rides: [(&str, &[RideRecord]); 2]) -> Table {
    let header = channel_header(chans);
    let mut rows = Vec::new();
    for (ride, rs) in rides {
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
    Table { stem: stem.to_string(), title: format!("{title}: mean and standard deviation"), header, rows }
}

/// Table 4: the three dominant frequencies of each PSD channel.
fn dominant_table(rides: [(&str, &[RideRecord]); 2]) -> Table {
    let mut header = vec!["ride".to_string(), "law".to_string()];
    for c in PSD_CHANNELS {
        let base = c.rsplit_once('_').map_or(c, |x| x.0);
        header.push(format!("{base}_f1_hz"));
        header.push(format!("{base}_f2_hz"));
        header.push(format!("{base}_f3_hz"));
    }
    let mut rows = Vec::new();
    for (ride, rs) in rides {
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
    Table { stem: "table4_dominant".into(), title: "Table 4: dominant frequencies (Hz), highest peak first".into(), header, rows }
}

/// Table 5 (hysfit's, beyond the paper): the ride comfort of the three
/// floor points, per ride and law; `cell` gives (ride, law, channel, key)
/// → the cell's text, `note` ends the title.
pub(crate) fn comfort_table(laws: &[crate::hysteresis::ModelKind], cell: &dyn Fn(&str, crate::hysteresis::ModelKind, &str, &str) -> String, note: &str) -> Table {
    use crate::vehicle::channels::COMFORT_CHANNELS;
    let mut header = vec!["ride".to_string(), "law".to_string()];
    for ch in COMFORT_CHANNELS {
        let base = ch.trim_end_matches("_mps2");
        header.extend([format!("{base}_sperling_wz"), format!("{base}_iso2631_aw_mps2"), format!("{base}_en12299_nmv_vertical")]);
    }
    let mut rows = Vec::new();
    for ride in ["varying", "constant"] {
        for &m in laws {
            let mut row = vec![ride.to_string(), m.name().to_string()];
            for ch in COMFORT_CHANNELS {
                for (key, _, _) in super::figures::COMFORT_SHOWN {
                    row.push(cell(ride, m, ch, key));
                }
            }
            rows.push(row);
        }
    }
    Table { stem: "table5_comfort".into(), title: format!("Table 5: ride comfort of the car-body floor (vertical; Sperling's W_z, ISO 2631-1 a_w, EN 12299 N_MV,z){note}"), header, rows }
}

/// The calibration table and Tables 1–4 of the varying-speed and the
/// constant-speed rides (rows in the rides' order).
pub fn tables(
    calibration: &[CalibrationResult],
    varying: &[RideRecord],
    constant: &[RideRecord],
) -> Vec<Table> {
    let rides = [("varying", varying), ("constant", constant)];
    let mut out = vec![calibration_table(calibration)];
    out.extend(CHANNEL_TABLES.iter().map(|(stem, title, chans)| channel_table(stem, title, chans, rides)));
    out.push(dominant_table(rides));
    if varying.first().is_some_and(|r| !r.comfort.is_empty()) {
        let laws: Vec<_> = varying.iter().map(|r| r.model).collect();
        let cell = |ride: &str, m, ch: &str, key: &str| {
            let rs = if ride == "varying" { varying } else { constant };
            rs.iter()
                .find(|r| r.model == m)
                .and_then(|r| r.comfort_of(ch))
                .map_or(String::new(), |c| format!("{:.4}", c.index(key)))
        };
        out.push(comfort_table(&laws, &cell, ""));
    }
    out
}
