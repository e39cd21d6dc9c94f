//! Acceleration records for ride comfort (`hysfit comfort`) as CSV: a time
//! column and one or more acceleration columns, one sample per line; and
//! the continuous comfort series `hysfit comfort --out` writes.
//!
//! # Reading
//!
//! The rules of [`super::record_csv`] (delimiter, header, `#` comments,
//! quoted cells, every error one line naming the file, line, column, cell
//! and what is allowed), with these columns:
//!
//! * `columns` (the `--columns` list): `TIME,A1[,A2…]`, header names or
//!   1-based positions; with a sample rate instead of a time column,
//!   `A1[,A2…]`.
//! * Without `columns` a header is needed: the accelerations are every
//!   column whose name ends in `_mps2` (case does not matter), in the
//!   file's order; the time is the one other column whose name starts with
//!   `time` or `t_`, or is `t` (`time_s`; a unit suffix `_ms` is honoured).
//!   With a sample rate no time column is read.
//! * Units: an acceleration column is in m/s², or in standard gravity
//!   (9.80665 m/s²) when its name ends in `_g` or `[g]`.
//! * Time must increase strictly and be uniform: every tᵢ within 10⁻³ Δt
//!   of t₀ + i Δt, Δt from the first and last stamps; the rate is 1/Δt.
//! * Each column is known by its header name (`column3` for position 3 of
//!   a file without a header); two chosen columns may not share a name.
//!
//! # Writing
//!
//! [`comfort_series_csv`]: `window_start_s,window_end_s,cc_<column>_mps2…`,
//! one line per 5 s window, numbers in the shortest form that reads back
//! to the same f64 ([`series_names`] for the column names).

use super::oscillator_csv::uniform_rate;
use super::record_csv::{header_of, read_roles, RecordUnits, Role};
use super::track_csv::number;
use crate::error::{Error, Result};

/// An acceleration record, SI: uniform samples at `rate_hz` from `start_s`.
#[derive(Debug, Clone, PartialEq)]
pub struct AccelRecord {
    /// Sample rate (Hz): from the time column, or as given.
    pub rate_hz: f64,
    /// Time of the first sample (s; 0 without a time column).
    pub start_s: f64,
    /// The acceleration columns: name and samples (m/s²), in the order asked for.
    pub columns: Vec<(String, Vec<f64>)>,
}

impl AccelRecord {
    /// Number of samples (of every column).
    pub fn len(&self) -> usize {
        self.columns.first().map_or(0, |c| c.1.len())
    }

    /// Whether the record has no samples.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Parse an acceleration record (module docs). `origin` (a file name)
/// starts every error; `columns` is the `--columns` list, None to find the
/// columns by name; with `rate_hz` (Hz, finite and > 0) there is no time
/// column.
pub fn parse_accel_csv(text: &str, origin: &str, columns: Option<&[String]>, rate_hz: Option<f64>) -> Result<AccelRecord> {
    let err = |msg: String| Error::Input(super::one_line(&format!("{origin}: {msg}")));
    if let Some(r) = rate_hz {
        if !(r.is_finite() && r > 0.0) {
            return Err(err(format!("rate {r} Hz: must be a finite frequency > 0 Hz")));
        }
    }
    let with_time = rate_hz.is_none();
    let header = header_of(text);
    let header_list = |h: &[String]| super::shown_header(h);
    let list: Vec<String> = match columns {
        Some(list) => {
            let needed = if with_time { 2 } else { 1 };
            if list.len() < needed {
                let form = if with_time { "TIME,A1[,A2…] (a time column, then one or more accelerations)" } else { "A1[,A2…] (with a sample rate, only accelerations)" };
                return Err(err(format!("columns `{}`: expected {form}, got {} entr{}", list.join(","), list.len(), if list.len() == 1 { "y" } else { "ies" })));
            }
            list.iter().map(|c| c.trim().to_string()).collect()
        }
        None => {
            let Some((no, h)) = &header else {
                // no header, or no lines: the shared reader's message
                // (no data / no header, give positions)
                let roles: &[Role] = if with_time { &[Role::Time, Role::Acceleration] } else { &[Role::Acceleration] };
                read_roles(text, origin, roles, None, None, &RecordUnits::default())?;
                return Err(err("no header: give the columns by position with --columns".into()));
            };
            let accel: Vec<usize> = (0..h.len()).filter(|&i| Role::Acceleration.matches(&h[i])).collect();
            if accel.is_empty() {
                return Err(err(format!(
                    "line {no}: no acceleration column in the header (a name ending in _mps2); available: {}; or name the columns with --columns",
                    header_list(h)
                )));
            }
            let mut picked: Vec<usize> = Vec::new();
            if with_time {
                let times: Vec<usize> = (0..h.len()).filter(|&i| !accel.contains(&i) && Role::Time.matches(&h[i])).collect();
                match times.as_slice() {
                    [t] => picked.push(*t),
                    [] => {
                        return Err(err(format!(
                            "line {no}: no time column in the header (a name starting with time or t_, or t); available: {}; give the sample rate with --rate, or name the columns with --columns",
                            header_list(h)
                        )))
                    }
                    many => {
                        let names: Vec<String> = many.iter().map(|&i| super::shown(&h[i])).collect();
                        return Err(err(format!("line {no}: several columns could be time: {}; pick one with --columns", names.join(", "))));
                    }
                }
            }
            picked.extend(accel);
            picked.iter().map(|i| (i + 1).to_string()).collect()
        }
    };
    let mut roles = Vec::with_capacity(list.len());
    if with_time {
        roles.push(Role::Time);
    }
    roles.resize(list.len(), Role::Acceleration);
    let mut values = read_roles(text, origin, &roles, None, Some(&list), &RecordUnits::default())?.into_iter();
    // every entry is valid now (read_roles checked names and positions)
    let name_of = |entry: &str| -> String {
        match (entry.parse::<usize>(), &header) {
            (Ok(p), Some((_, h))) => h[p - 1].clone(),
            (Ok(p), None) => format!("column{p}"),
            (Err(_), _) => entry.to_string(),
        }
    };
    let (rate, start) = if with_time {
        let t = values.next().unwrap_or_default();
        let label = name_of(&list[0]);
        if t.len() < 2 {
            return Err(err(format!("{} samples: at least 2 are needed for the sample rate from column {label}", t.len())));
        }
        let rate = uniform_rate(&t).map_err(|(i, why)| {
            let line = data_line(text, header.is_some(), i).map_or(String::new(), |l| format!("line {l}, "));
            err(format!("{line}column {label} (sample {}): {why}; comfort weighting needs uniform samples (or give --rate HZ without a time column)", i + 1))
        })?;
        (rate, t[0])
    } else {
        (rate_hz.unwrap_or(f64::NAN), 0.0)
    };
    let entries = if with_time { &list[1..] } else { &list[..] };
    let mut cols: Vec<(String, Vec<f64>)> = Vec::with_capacity(entries.len());
    for (entry, v) in entries.iter().zip(values) {
        let name = name_of(entry);
        if cols.iter().any(|(n, _)| *n == name) {
            return Err(err(format!("two acceleration columns are named `{}`: rename one (the results are keyed by name)", super::shown(&name))));
        }
        cols.push((name, v));
    }
    Ok(AccelRecord { rate_hz: rate, start_s: start, columns: cols })
}

/// The 1-based line of data sample `i` (0-based) of `text`, by the reading
/// rules (blank and `#` lines skipped, the header line not a sample).
fn data_line(text: &str, has_header: bool, i: usize) -> Option<usize> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .nth(i + usize::from(has_header))
        .map(|(n, _)| n + 1)
}

/// The series columns for the record's column names: `cc_<name>_mps2`, a
/// trailing `_mps2` of the name dropped (`az_mps2` → `cc_az_mps2`) unless
/// that makes two names one.
pub fn series_names(names: &[&str]) -> Vec<String> {
    let strip = |n: &str| -> String {
        let low = n.to_ascii_lowercase();
        if low.ends_with("_mps2") && n.len() > 5 {
            n[..n.len() - 5].to_string()
        } else {
            n.to_string()
        }
    };
    let short: Vec<String> = names.iter().map(|n| strip(n)).collect();
    let unique = short.iter().enumerate().all(|(i, s)| !short[..i].contains(s));
    let base: Vec<String> = if unique { short } else { names.iter().map(|n| n.to_string()).collect() };
    base.iter().map(|b| format!("cc_{b}_mps2")).collect()
}

/// The continuous comfort series as CSV: `window_start_s,window_end_s` and
/// one column per entry of `series` (name as [`series_names`] gives, the
/// window RMS values in m/s²); window j spans start_s + j w … start_s +
/// (j + 1) w, w = `window_s`.
pub fn comfort_series_csv(start_s: f64, window_s: f64, series: &[(&str, &[f64])]) -> String {
    let names: Vec<&str> = series.iter().map(|(n, _)| *n).collect();
    let rows = series.iter().map(|(_, v)| v.len()).min().unwrap_or(0);
    let mut s = String::with_capacity(64 + rows * 24 * (2 + series.len()));
    s.push_str("window_start_s,window_end_s");
    for n in series_names(&names) {
        s.push(',');
        s.push_str(&n);
    }
    s.push('\n');
    for j in 0..rows {
        s.push_str(&number(start_s + j as f64 * window_s));
        s.push(',');
        s.push_str(&number(start_s + (j + 1) as f64 * window_s));
        for (_, v) in series {
            s.push(',');
            s.push_str(&number(v[j]));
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

    /// `rows` samples at 100 Hz: time_s, az_mps2, ay_mps2 and a note.
    fn table(rows: usize) -> String {
        let mut s = String::from("# a ride\ntime_s,az_mps2,note,ay_g\n");
        for i in 0..rows {
            s.push_str(&format!("{},{},{},{}\n", i as f64 / 100.0, i as f64 * 0.1, i, 0.5));
        }
        s
    }

    #[test]
    fn columns_by_suffix_by_name_and_by_position() {
        let r = parse_accel_csv(&table(10), "a.csv", None, None).unwrap();
        assert_eq!((r.rate_hz, r.start_s, r.len()), (100.0, 0.0, 10));
        let names: Vec<&str> = r.columns.iter().map(|c| c.0.as_str()).collect();
        assert_eq!(names, ["az_mps2"]);
        let r = parse_accel_csv(&table(10), "a.csv", Some(&cols("time_s,ay_g,az_mps2")), None).unwrap();
        assert_eq!(r.columns[0].0, "ay_g");
        assert_eq!(r.columns[0].1[3], 0.5 * 9.80665);
        assert_eq!(r.columns[1].1[3], 0.30000000000000004);
        let r = parse_accel_csv(&table(10), "a.csv", Some(&cols("3")), Some(50.0)).unwrap();
        assert_eq!((r.rate_hz, r.columns[0].0.as_str(), r.columns[0].1[2]), (50.0, "note", 2.0));
        // no header: positions, named column<p>
        let plain: String = (0..10).map(|i| format!("{} {}\n", i as f64 * 0.01, i)).collect();
        let r = parse_accel_csv(&plain, "a.csv", Some(&cols("1,2")), None).unwrap();
        assert_eq!((r.rate_hz, r.columns[0].0.as_str()), (100.0, "column2"));
        // a time in ms and an offset start
        let ms = "time_ms,a_mps2\n1000,0\n1010,1\n1020,0\n";
        let r = parse_accel_csv(ms, "a.csv", None, None).unwrap();
        assert_eq!((r.rate_hz, r.start_s), (100.0, 1.0));
    }

    #[test]
    fn bad_records_get_one_line_naming_the_problem() {
        let fail = |text: &str, c: Option<&str>, rate: Option<f64>| {
            parse_accel_csv(text, "a.csv", c.map(cols).as_deref(), rate).unwrap_err().to_string()
        };
        let e = fail(&table(10).replace("az_mps2", "az"), None, None);
        assert!(e.starts_with("a.csv: line 2: no acceleration column") && e.contains("time_s,az,note,ay_g"), "{e}");
        let e = fail(&table(10).replace("time_s", "clock"), None, None);
        assert!(e.contains("no time column") && e.contains("--rate"), "{e}");
        let e = fail(&table(10).replace("note", "t_x"), None, None);
        assert!(e.contains("several columns could be time: time_s, t_x"), "{e}");
        let e = fail(&table(10), Some("time_s"), None);
        assert!(e.contains("expected TIME,A1[,A2…]"), "{e}");
        let e = fail(&table(10), Some("time_s,az"), None);
        assert!(e.contains("no column `az`") && e.contains("available: time_s,az_mps2,note,ay_g"), "{e}");
        let e = fail(&table(10).replacen("0.05,0.5", "0.05,x", 1), None, None);
        assert_eq!(e, "a.csv: line 8, column az_mps2: \"x\" is not a number");
        let uneven = table(10).replacen("\n0.05,", "\n0.055,", 1);
        let e = fail(&uneven, None, None);
        assert!(e.starts_with("a.csv: line 8, column time_s (sample 6): time 0.055 s is off the uniform grid"), "{e}");
        let e = fail(&table(10), None, Some(0.0));
        assert!(e.contains("rate 0 Hz"), "{e}");
        let e = fail("1,2\n3,4\n", None, None);
        assert!(e.contains("no header") && e.contains("--columns 1,2"), "{e}");
        let e = fail("time_s,a_mps2,a_mps2\n0,1,1\n0.1,2,2\n", Some("1,2,3"), None);
        assert!(e.contains("two acceleration columns are named `a_mps2`"), "{e}");
        let e = fail("time_s,a_mps2\n0,1\n", None, None);
        assert!(e.contains("1 samples: at least 2"), "{e}");
    }

    #[test]
    fn the_series_is_written_with_its_windows() {
        let text = comfort_series_csv(1.0, 5.0, &[("az_mps2", &[0.25, 0.5]), ("body", &[1.0, 2.0])]);
        assert_eq!(text, "window_start_s,window_end_s,cc_az_mps2,cc_body_mps2\n1,6,0.25,1\n6,11,0.5,2\n");
        assert_eq!(series_names(&["a_mps2", "a"]), ["cc_a_mps2_mps2", "cc_a_mps2"]);
    }
}
