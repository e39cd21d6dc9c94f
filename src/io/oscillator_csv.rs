//! The oscillator's records as CSV (docs/model.md §9): a force input, and
//! for identification the measured displacement beside it; and the
//! response `hysfit oscillate` writes.
//!
//! Reading follows [`super::record_csv`]'s rules (delimiter, header, unit
//! suffixes, `#` comments). Columns are found by header (`time…`, `force…`
//! or `F`, `displacement…`), or given as `--columns TIME,FORCE[,DISPLACEMENT]`
//! (names or 1-based positions); with a sample rate instead of a time
//! column, `--columns FORCE[,DISPLACEMENT]`. A time column must be uniform:
//! every t_i within 10⁻³ Δt of t₀ + i Δt.

use super::record_csv::{read_roles, RecordUnits, Role};
use super::track_csv::number;
use crate::error::{Error, Result};
use crate::oscillator::{Record, Response};

/// Columns written by [`response_to_csv`], in order.
pub const RESPONSE_COLUMNS: [&str; 6] = ["time_s", "force_N", "displacement_m", "velocity_mps", "z_m", "restoring_force_N"];

/// Largest deviation of a time stamp from the uniform grid, in sample
/// intervals.
const UNIFORM_TOL: f64 = 1e-3;

/// Parse a record: force (and, with `with_displacement`, displacement),
/// with a time column or at `rate_hz`. `origin` starts every error.
pub fn parse_oscillator_csv(
    text: &str,
    origin: &str,
    columns: Option<&[String]>,
    rate_hz: Option<f64>,
    with_displacement: bool,
) -> Result<Record> {
    let mut roles = Vec::new();
    if rate_hz.is_none() {
        roles.push(Role::Time);
    }
    roles.push(Role::Force);
    if with_displacement {
        roles.push(Role::Displacement);
    }
    let mut values = read_roles(text, origin, &roles, None, columns, &RecordUnits::default())?.into_iter();
    let time = if rate_hz.is_none() { values.next() } else { None };
    let force = values.next().unwrap_or_default();
    let displacement = values.next().unwrap_or_default();
    assemble(origin, time, force, displacement, rate_hz)
}

/// A record from its columns (SI), from a CSV or a MAT-file: at least 4
/// samples, a rate that is finite and positive, or a uniform time column.
pub(crate) fn assemble(origin: &str, time: Option<Vec<f64>>, force: Vec<f64>, displacement: Vec<f64>, rate_hz: Option<f64>) -> Result<Record> {
    let err = |msg: String| Error::Input(super::one_line(&format!("{origin}: {msg}")));
    let n = force.len();
    if !displacement.is_empty() && displacement.len() != n {
        return Err(err(format!("{n} force samples but {} displacement samples", displacement.len())));
    }
    if time.as_ref().is_some_and(|t| t.len() != n) {
        return Err(err(format!("{n} force samples but {} time samples", time.as_ref().map_or(0, |t| t.len()))));
    }
    if n < 4 {
        return Err(err(format!("{n} samples: at least 4 are needed")));
    }
    let (rate_hz, start_s) = match (rate_hz, time) {
        (Some(r), _) => {
            if !(r.is_finite() && r > 0.0) {
                return Err(err(format!("rate {r} Hz: must be finite and > 0")));
            }
            (r, 0.0)
        }
        (None, Some(t)) => {
            let rate = uniform_rate(&t).map_err(|(i, why)| err(format!("sample {}: {why}; the oscillator needs uniform samples", i + 1)))?;
            (rate, t[0])
        }
        (None, None) => return Err(err("no time: give a time column or a sample rate (--rate)".into())),
    };
    Ok(Record { rate_hz, start_s, force, displacement })
}

/// The sample rate (Hz) of a uniform time column (s), or the first stamp
/// farther than [`UNIFORM_TOL`] Δt from t₀ + i Δt (Δt from the first and
/// last samples): its 0-based index and `time … s is off the uniform grid
/// …`. Shared with [`super::accel_csv`].
pub(crate) fn uniform_rate(t: &[f64]) -> std::result::Result<f64, (usize, String)> {
    let n = t.len();
    if n < 2 {
        return Err((0, format!("{n} time samples: a sample rate needs at least 2")));
    }
    let dt = (t[n - 1] - t[0]) / (n - 1) as f64;
    if let Some(i) = (0..n).find(|&i| (t[i] - (t[0] + i as f64 * dt)).abs() > UNIFORM_TOL * dt) {
        return Err((
            i,
            format!(
                "time {} s is off the uniform grid t0 + i dt (dt = {dt:e} s from the first and last samples) by more than {UNIFORM_TOL} dt",
                t[i]
            ),
        ));
    }
    // time stamps written to ~14 digits give a rate off by ~1e-12: the
    // nearest value of 9 significant digits, when within 1e-9
    let rate = 1.0 / dt;
    let mag = 10f64.powi(8 - rate.log10().floor() as i32);
    let snapped = (rate * mag).round() / mag;
    Ok(if (snapped - rate).abs() <= 1e-9 * rate { snapped } else { rate })
}

/// The response as CSV with [`RESPONSE_COLUMNS`], one row per input sample,
/// numbers in the shortest form that reads back to the same f64.
pub fn response_to_csv(record: &Record, r: &Response) -> String {
    let mut s = String::with_capacity(record.force.len() * 120 + 80);
    s.push_str(&RESPONSE_COLUMNS.join(","));
    s.push('\n');
    for i in 0..r.displacement.len() {
        let cells = [record.time(i), record.force[i], r.displacement[i], r.velocity[i], r.z[i], r.restoring_force[i]];
        for (j, x) in cells.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            s.push_str(&number(*x));
        }
        s.push('\n');
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cols(list: &str) -> Vec<String> {
        list.split(',').map(str::to_string).collect()
    }

    #[test]
    fn columns_by_header_by_name_and_by_position() {
        let text = "time_s,force_N,displacement_mm\n0,1,2\n0.5,2,3\n1,3,4\n1.5,4,5\n";
        let r = parse_oscillator_csv(text, "a.csv", None, None, true).unwrap();
        assert_eq!((r.rate_hz, r.start_s), (2.0, 0.0));
        assert_eq!(r.force, vec![1.0, 2.0, 3.0, 4.0]);
        assert_eq!(r.displacement, vec![2e-3, 3e-3, 4e-3, 5e-3]);
        let r = parse_oscillator_csv(text, "a.csv", Some(&cols("force_N")), Some(10.0), false).unwrap();
        assert_eq!((r.rate_hz, r.displacement.len()), (10.0, 0));
        let plain = "0,1,2\n0.5,2,3\n1,3,4\n1.5,4,5\n";
        let r = parse_oscillator_csv(plain, "a.csv", Some(&cols("1,3,2")), None, true).unwrap();
        assert_eq!(r.force, vec![2.0, 3.0, 4.0, 5.0]);
    }

    #[test]
    fn bad_records_get_one_line_naming_the_problem() {
        let uneven = "time_s,force_N\n0,1\n0.5,2\n1.2,3\n1.5,4\n";
        let e = parse_oscillator_csv(uneven, "a.csv", None, None, false).unwrap_err().to_string();
        assert!(e.starts_with("a.csv: sample 3: time 1.2 s is off the uniform grid"), "{e}");
        let e = parse_oscillator_csv("force_N\n1\n2\n3\n4\n", "a.csv", None, None, false).unwrap_err().to_string();
        assert!(e.contains("no time column"), "{e}");
        let e = parse_oscillator_csv("time_s,force_N\n0,1\n1,2\n", "a.csv", None, None, false).unwrap_err().to_string();
        assert!(e.contains("2 samples"), "{e}");
        let e = parse_oscillator_csv("time_s,force_N\n0,1\n1,x\n", "a.csv", None, None, false).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("\"x\""), "{e}");
        let e = parse_oscillator_csv("force_N\n1\n2\n3\n4\n", "a.csv", None, Some(-1.0), false).unwrap_err().to_string();
        assert!(e.contains("rate -1"), "{e}");
    }
}
