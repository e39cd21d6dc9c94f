//! Measured force–displacement records as CSV: displacement, force and
//! optionally time, one sample per line (docs/model.md §7).
//!
//! # Reading
//!
//! * Lines that are blank or start with `#` are skipped everywhere.
//! * Delimiter: taken from the first remaining line: a comma if it has one,
//!   else a semicolon if it has one, else runs of spaces or tabs. Cells are
//!   trimmed and may be wrapped in double quotes; there is no quoting of
//!   delimiters inside a cell.
//! * Header: that first line is a header if any of its cells is not a number.
//! * Columns: given as `columns = [displacement, force]` or
//!   `[displacement, force, time]` (the `--columns` list), each entry a
//!   header name or a 1-based column position (`1,2`). Without `columns` a
//!   header is required and the columns are found by name (case does not
//!   matter): displacement is the column whose name starts with
//!   `displacement`, `delta` or `disp`; force starts with `force`, or is `F`
//!   or `F` followed by a non-letter (`F_N`, `F [kN]`); time (optional)
//!   starts with `time` or `t_`, or is `t`. Two candidates for one role are
//!   an error (pick one with `columns`). A file without a header needs
//!   `columns` with positions.
//! * Units: `units` holds the factors to SI ([`RecordUnits`], the `--units`
//!   flag). A column name may carry its unit as a suffix after the last `_`
//!   (`displacement_mm`, `force_kN`, `time_s`) or in trailing brackets
//!   (`force [kN]`, `disp (in)`), with the unit names of
//!   [`RecordUnits::parse`]. Rule: a quantity given in `units` takes that
//!   unit, one not given takes the suffix's unit, or SI without a suffix.
//!   A given unit that contradicts the suffix is an error naming both (a
//!   silent choice would be 1000× off one way or the other).
//! * Extra columns are ignored; time, when read, must increase strictly.
//!
//! Every error is one line starting with `origin` and naming the file line
//! (1-based), the column, the bad cell and what is allowed, e.g.
//! `data.csv: line 17, column force_N: "abc" is not a number`.
//!
//! # Writing
//!
//! [`record_to_csv`] writes `time_s,displacement_m,force_N` (no time column
//! when the record has none), each number in the shortest form that reads
//! back to the same f64.

use super::track_csv::number;
use crate::error::{Error, Result};
use crate::identify::Record;

/// Column names written by [`record_to_csv`], in order (time first).
pub const COLUMNS: [&str; 3] = ["time_s", "displacement_m", "force_N"];

/// Displacement units: name and metres per unit.
const LENGTH_UNITS: [(&str, f64); 5] = [("m", 1.0), ("mm", 1e-3), ("um", 1e-6), ("µm", 1e-6), ("in", 0.0254)];
/// Force units: name and newtons per unit (1 lbf = 4.4482216152605 N exactly).
const FORCE_UNITS: [(&str, f64); 4] = [("N", 1.0), ("kN", 1e3), ("lbf", 4.4482216152605), ("kip", 4448.2216152605)];
/// Time units: name and seconds per unit.
const TIME_UNITS: [(&str, f64); 2] = [("s", 1.0), ("ms", 1e-3)];
/// Acceleration units (the comfort records of [`super::accel_csv`]): name
/// and m/s² per unit (standard gravity g = 9.80665 m/s² exactly).
const ACCEL_UNITS: [(&str, f64); 5] = [("mps2", 1.0), ("m/s2", 1.0), ("m/s^2", 1.0), ("m/s²", 1.0), ("g", 9.80665)];

/// Factors that turn the file's numbers into SI, when given: δ (m) =
/// displacement × cell, F (N) = force × cell, t (s) = time × cell. A
/// quantity not given takes its column name's unit suffix, or SI.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RecordUnits {
    /// Metres per unit of the displacement column (default: not given).
    pub displacement: Option<f64>,
    /// Newtons per unit of the force column (default: not given).
    pub force: Option<f64>,
    /// Seconds per unit of the time column (default: not given).
    pub time: Option<f64>,
}

/// The factor of unit `name` in `table` (case-insensitive).
fn lookup(table: &[(&str, f64)], name: &str) -> Option<f64> {
    table.iter().find(|(u, _)| u.eq_ignore_ascii_case(name)).map(|(_, f)| *f)
}

/// Unit names of a table for messages (`m, mm, um, in`; µm is listed as um).
fn names(table: &[(&str, f64)]) -> String {
    table.iter().map(|(u, _)| *u).filter(|u| *u != "µm").collect::<Vec<_>>().join(", ")
}

impl RecordUnits {
    /// Parse the `--units` value `disp,force[,time]`, e.g. `mm,kN` or
    /// `m,N,s`. Displacement: m, mm, um (or µm), in; force: N, kN, lbf,
    /// kip; time: s, ms (default s). Case does not matter. The error names
    /// the bad value and lists the allowed units.
    pub fn parse(s: &str) -> Result<RecordUnits> {
        let parts: Vec<&str> = s.split(',').map(str::trim).collect();
        if !(2..=3).contains(&parts.len()) {
            return Err(Error::Input(format!("units `{s}`: expected displacement,force[,time], e.g. mm,kN or m,N,s")));
        }
        let one = |what: &str, table: &[(&str, f64)], v: &str| {
            lookup(table, v).ok_or_else(|| {
                Error::Input(format!("units `{s}`: unknown {what} unit `{v}`: expected one of {}", names(table)))
            })
        };
        Ok(RecordUnits {
            displacement: Some(one("displacement", &LENGTH_UNITS, parts[0])?),
            force: Some(one("force", &FORCE_UNITS, parts[1])?),
            time: parts.get(2).map(|t| one("time", &TIME_UNITS, t)).transpose()?,
        })
    }
}

/// The magnitudes a record may hold (SI): displacement within 10 m with a
/// largest |δ| of at least 1 nm, force within 1 GN (a hundred times the
/// largest structural test rigs) with a largest |F| of at least 1 µN.
/// Outside, the numbers are in the wrong unit or not a measurement, and a
/// fit would run into the floating-point range (a record scaled by 1e-300
/// gives R² = NaN).
const DISPLACEMENT_RANGE: (f64, f64, &str) = (1e-9, 10.0, "m");
const FORCE_RANGE: (f64, f64, &str) = (1e-6, 1e9, "N");

/// The range of a quantity, if it has one (time is only increasing).
fn range_of(role: Role) -> Option<&'static (f64, f64, &'static str)> {
    match role {
        Role::Displacement => Some(&DISPLACEMENT_RANGE),
        Role::Force => Some(&FORCE_RANGE),
        Role::Time | Role::Acceleration => None,
    }
}

/// A number for a message: plain between 10⁻³ and 10⁶, else in e-notation.
fn short(v: f64) -> String {
    if (1e-3..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// A factor to SI in words (`0.001 m`).
fn si(f: f64, role: Role) -> String {
    let unit = match role {
        Role::Displacement => "m",
        Role::Force => "N",
        Role::Time => "s",
        Role::Acceleration => "m/s²",
    };
    format!("{f} {unit}")
}

/// The three quantities of a record.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Role {
    Displacement,
    Force,
    Time,
    /// An acceleration column of a comfort record ([`super::accel_csv`]).
    Acceleration,
}

impl Role {
    fn name(self) -> &'static str {
        match self {
            Role::Displacement => "displacement",
            Role::Force => "force",
            Role::Time => "time",
            Role::Acceleration => "acceleration",
        }
    }

    fn units(self) -> &'static [(&'static str, f64)] {
        match self {
            Role::Displacement => &LENGTH_UNITS,
            Role::Force => &FORCE_UNITS,
            Role::Time => &TIME_UNITS,
            Role::Acceleration => &ACCEL_UNITS,
        }
    }

    /// Whether a header name looks like this quantity (the default lookup).
    pub(crate) fn matches(self, name: &str) -> bool {
        let low = name.to_ascii_lowercase();
        match self {
            Role::Displacement => ["displacement", "delta", "disp"].iter().any(|p| low.starts_with(p)),
            Role::Force => {
                low.starts_with("force")
                    || name.strip_prefix('F').is_some_and(|rest| !rest.starts_with(|c: char| c.is_alphabetic()))
            }
            Role::Time => low.starts_with("time") || low.starts_with("t_") || low == "t",
            Role::Acceleration => low.ends_with("_mps2"),
        }
    }
}

/// The unit factor a column name carries: after its last `_`, or inside
/// trailing `[…]` or `(…)`; None without a known unit.
fn suffix_unit(name: &str, role: Role) -> Option<f64> {
    let n = name.trim();
    let bracketed = [('[', ']'), ('(', ')')].iter().find_map(|&(open, close)| {
        let inner = n.strip_suffix(close)?;
        let i = inner.rfind(open)?;
        Some(inner[i + open.len_utf8()..].trim())
    });
    let unit = bracketed.or_else(|| n.rfind('_').map(|i| &n[i + 1..]))?;
    lookup(role.units(), unit)
}

/// How a line splits into cells.
#[derive(Debug, Clone, Copy)]
enum Delimiter {
    Comma,
    Semicolon,
    Whitespace,
}

impl Delimiter {
    fn detect(line: &str) -> Delimiter {
        if line.contains(',') {
            Delimiter::Comma
        } else if line.contains(';') {
            Delimiter::Semicolon
        } else {
            Delimiter::Whitespace
        }
    }

    fn split(self, line: &str) -> Vec<&str> {
        fn unquote(c: &str) -> &str {
            let c = c.trim();
            c.strip_prefix('"').and_then(|c| c.strip_suffix('"')).unwrap_or(c)
        }
        match self {
            Delimiter::Comma => line.split(',').map(unquote).collect(),
            Delimiter::Semicolon => line.split(';').map(unquote).collect(),
            Delimiter::Whitespace => line.split_whitespace().map(unquote).collect(),
        }
    }
}

/// One chosen column: its 0-based index, its name for messages, its factor to SI.
struct Column {
    index: usize,
    label: String,
    factor: f64,
}

/// Parse a record from CSV text (see the module docs for the rules).
/// `origin` (a file name) starts every error; `columns` is the
/// `--columns displacement,force[,time]` list (header names or 1-based
/// positions), None to find the columns by name in the header; `units`
/// holds the factors to SI. The record is validated by [`Record::new`]
/// (at least 20 samples, displacement not constant).
pub fn parse_record_csv(text: &str, origin: &str, columns: Option<&[String]>, units: &RecordUnits) -> Result<Record> {
    let mut it = read_roles(text, origin, &[Role::Displacement, Role::Force], Some(Role::Time), columns, units)?.into_iter();
    let delta = it.next().unwrap_or_default();
    let force = it.next().unwrap_or_default();
    let time = it.next();
    Record::new(delta, force, time).map_err(|e| Error::Input(super::one_line(&format!("{origin}: {e}"))))
}

/// The header of CSV text by the module's rules (BOM, blank and `#`
/// lines skipped, delimiter from the first line, a header when one of its
/// cells is not a number): its 1-based line and names; None for a file
/// without a header or without lines.
pub(crate) fn header_of(text: &str) -> Option<(usize, Vec<String>)> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let (no, first) = text.lines().enumerate().map(|(i, l)| (i + 1, l)).find(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))?;
    let cells = Delimiter::detect(first).split(first);
    cells.iter().any(|c| c.parse::<f64>().is_err()).then(|| (no, cells.iter().map(|c| c.to_string()).collect()))
}

/// The columns of `roles` (in that order, the order of a `columns` list),
/// and of `optional` after them when the file has it, as SI values, by the
/// rules of the module docs.
pub(crate) fn read_roles(
    text: &str,
    origin: &str,
    roles: &[Role],
    optional: Option<Role>,
    columns: Option<&[String]>,
    units: &RecordUnits,
) -> Result<Vec<Vec<f64>>> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let err = |msg: String| Error::Input(super::one_line(&format!("{origin}: {msg}")));
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let Some((first_no, first)) = lines.next() else {
        return Err(err("no data: the file has no lines besides blank and # comment lines".into()));
    };
    let delim = Delimiter::detect(first);
    let first_cells = delim.split(first);
    let is_header = first_cells.iter().any(|c| c.parse::<f64>().is_err());
    let header: Option<Vec<String>> = is_header.then(|| first_cells.iter().map(|c| c.to_string()).collect());
    let header_list = || header.as_ref().map(|h| h.join(",")).unwrap_or_default();

    let all: Vec<Role> = roles.iter().copied().chain(optional).collect();
    let role_list = || {
        let mut s: Vec<&str> = roles.iter().map(|r| r.name()).collect();
        if let Some(o) = optional {
            s.push(o.name());
        }
        let mut list = s[..roles.len()].join(",");
        if optional.is_some() {
            list.push_str(&format!("[,{}]", s[roles.len()]));
        }
        list
    };
    let mut chosen: Vec<(Role, usize)> = Vec::with_capacity(3);
    match columns {
        Some(list) => {
            if !(roles.len()..=all.len()).contains(&list.len()) {
                let counts =
                    if all.len() > roles.len() { format!("{} or {}", roles.len(), all.len()) } else { roles.len().to_string() };
                return Err(err(format!(
                    "columns `{}`: expected {counts} entries ({}), got {}",
                    list.join(","),
                    role_list(),
                    list.len()
                )));
            }
            for (entry, &role) in list.iter().zip(&all) {
                let entry = entry.trim();
                let index = match entry.parse::<usize>() {
                    Ok(0) => return Err(err(format!("column `0` for {}: positions count from 1", role.name()))),
                    Ok(p) => {
                        if let Some(h) = &header {
                            if p > h.len() {
                                return Err(err(format!(
                                    "line {first_no}: column {p} for {} is beyond the header's {} columns `{}`",
                                    role.name(),
                                    h.len(),
                                    header_list()
                                )));
                            }
                        }
                        p - 1
                    }
                    Err(_) => {
                        let Some(h) = &header else {
                            return Err(err(format!(
                                "column `{entry}` for {}: the file has no header (line {first_no} is all numbers), so columns must be positions such as 1,2",
                                role.name()
                            )));
                        };
                        h.iter().position(|c| c == entry).ok_or_else(|| {
                            err(format!(
                                "line {first_no}: no column `{entry}` for {} in the header; available: {}",
                                role.name(),
                                header_list()
                            ))
                        })?
                    }
                };
                if let Some((other, _)) = chosen.iter().find(|(_, i)| *i == index) {
                    return Err(err(format!(
                        "column `{entry}` is given for both {} and {}",
                        other.name(),
                        role.name()
                    )));
                }
                chosen.push((role, index));
            }
        }
        None => {
            let Some(h) = &header else {
                let positions: Vec<String> = (1..=roles.len()).map(|i| i.to_string()).collect();
                return Err(err(format!(
                    "line {first_no}: no header (the first line is all numbers): give the columns by position, e.g. --columns {} ({})",
                    positions.join(","),
                    role_list()
                )));
            };
            for &role in &all {
                let found: Vec<usize> = (0..h.len()).filter(|&i| role.matches(&h[i])).collect();
                match found.as_slice() {
                    [i] => chosen.push((role, *i)),
                    [] if Some(role) == optional => {}
                    [] => {
                        return Err(err(format!(
                            "line {first_no}: no {} column in the header (a name starting with {}); available: {}; or name the columns with --columns",
                            role.name(),
                            match role {
                                Role::Displacement => "displacement, delta or disp",
                                Role::Force => "force or F",
                                Role::Time => "time or t_, or t",
                                Role::Acceleration => "any letters and ending in _mps2",
                            },
                            header_list()
                        )))
                    }
                    _ => {
                        let names: Vec<&str> = found.iter().map(|&i| h[i].as_str()).collect();
                        return Err(err(format!(
                            "line {first_no}: several columns could be {}: {}; pick one with --columns",
                            role.name(),
                            names.join(", ")
                        )));
                    }
                }
            }
        }
    }

    let cols: Vec<Column> = chosen
        .iter()
        .map(|&(role, index)| {
            let given = match role {
                Role::Displacement => units.displacement,
                Role::Force => units.force,
                Role::Time => units.time,
                Role::Acceleration => None,
            };
            let (label, suffix) = match &header {
                Some(h) => (h[index].clone(), suffix_unit(&h[index], role)),
                None => (format!("{} ({})", index + 1, role.name()), None),
            };
            let factor = match (given, suffix) {
                (Some(g), Some(s)) if g != s => {
                    return Err(err(format!(
                        "line {first_no}, column {label}: its name says {} per unit, the units flag {} ({} per unit); drop the flag or rename the column",
                        si(s, role),
                        si(g, role),
                        role.name()
                    )))
                }
                (Some(g), _) => g,
                (None, s) => s.unwrap_or(1.0),
            };
            Ok(Column { index, label, factor })
        })
        .collect::<Result<_>>()?;

    let data_lines: Box<dyn Iterator<Item = (usize, &str)>> =
        if is_header { Box::new(lines) } else { Box::new(std::iter::once((first_no, first)).chain(lines)) };
    let mut values: Vec<Vec<f64>> = vec![Vec::new(); cols.len()];
    let mut prev_time: Option<(f64, usize)> = None;
    let mut line_of: Vec<usize> = Vec::new();
    for (no, line) in data_lines {
        line_of.push(no);
        let cells = delim.split(line);
        for (slot, (c, &(role, _))) in values.iter_mut().zip(cols.iter().zip(&chosen)) {
            let cell = cells.get(c.index).ok_or_else(|| {
                err(format!(
                    "line {no}, column {}: missing: the line has {} field{}, the column is field {}",
                    c.label,
                    cells.len(),
                    if cells.len() == 1 { "" } else { "s" },
                    c.index + 1
                ))
            })?;
            let raw: f64 =
                cell.parse().map_err(|_| err(format!("line {no}, column {}: \"{}\" is not a number", c.label, super::shown(cell))))?;
            if !raw.is_finite() {
                return Err(err(format!("line {no}, column {}: {cell} is not a finite number", c.label)));
            }
            if role == Role::Time {
                if let Some((p, pl)) = prev_time {
                    if raw <= p {
                        return Err(err(format!(
                            "line {no}, column {}: {cell} is not greater than {p} on line {pl} (time must increase strictly)",
                            c.label
                        )));
                    }
                }
                prev_time = Some((raw, no));
            }
            let v = raw * c.factor;
            if let Some(&(_, hi, unit)) = range_of(role) {
                if v.abs() > hi {
                    return Err(err(format!(
                        "line {no}, column {}: {cell} is {} {unit}: beyond ±{} {unit} (check the units)",
                        c.label,
                        short(v),
                        short(hi)
                    )));
                }
            }
            slot.push(v);
        }
    }
    // the record's range: a displacement or force whose largest magnitude
    // is below its floor is in the wrong unit, or not a measurement
    for ((values, c), &(role, _)) in values.iter().zip(&cols).zip(&chosen) {
        let Some(&(lo, _, unit)) = range_of(role) else { continue };
        let (at, peak) = values.iter().enumerate().fold((0, 0.0f64), |m, (i, v)| if v.abs() > m.1 { (i, v.abs()) } else { m });
        if peak < lo {
            return Err(err(format!(
                "line {}, column {}: the largest magnitude in the column is {} {unit}: below {} {unit}, too small to be a measurement (check the units)",
                line_of.get(at).copied().unwrap_or(first_no),
                c.label,
                short(peak),
                short(lo)
            )));
        }
    }
    Ok(values)
}

/// The record as CSV `time_s,displacement_m,force_N` (without `time_s`
/// when the record has no time), numbers at full precision: reading the
/// text back gives the same bits.
pub fn record_to_csv(r: &Record) -> String {
    let mut s = String::with_capacity(r.len() * 64 + 32);
    let row = |s: &mut String, cells: &[f64]| {
        for (i, x) in cells.iter().enumerate() {
            if i > 0 {
                s.push(',');
            }
            s.push_str(&number(*x));
        }
        s.push('\n');
    };
    match &r.time {
        Some(t) => {
            s.push_str(&COLUMNS.join(","));
            s.push('\n');
            for ((t, d), f) in t.iter().zip(&r.delta).zip(&r.force) {
                row(&mut s, &[*t, *d, *f]);
            }
        }
        None => {
            s.push_str(&COLUMNS[1..].join(","));
            s.push('\n');
            for (d, f) in r.delta.iter().zip(&r.force) {
                row(&mut s, &[*d, *f]);
            }
        }
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `n` samples of a loop-ish record with header `header`, one row per line.
    fn csv(header: &str, n: usize) -> String {
        let mut s = format!("# a test record\n{header}\n");
        for i in 0..n {
            let t = i as f64 * 0.01;
            s.push_str(&format!("{t},{},{}\n", 1e-3 * (7.0 * t).sin(), 150.0 * (7.0 * t + 0.3).sin()));
        }
        s
    }

    fn cols(list: &str) -> Vec<String> {
        list.split(',').map(str::to_string).collect()
    }

    fn parse(text: &str, columns: Option<&str>) -> Result<Record> {
        let c = columns.map(cols);
        parse_record_csv(text, "data.csv", c.as_deref(), &RecordUnits::default())
    }

    fn fail(text: &str, columns: Option<&str>) -> String {
        parse(text, columns).unwrap_err().to_string()
    }

    #[test]
    fn finds_columns_by_name_and_applies_suffix_units() {
        let r = parse(&csv("time_s,displacement_m,force_N", 30), None).unwrap();
        assert_eq!(r.len(), 30);
        assert_eq!(r.time.as_ref().unwrap()[1], 0.01);
        assert_eq!(r.delta[1], 1e-3 * (0.07f64).sin());
        // suffix units: mm and kN
        let r2 = parse(&csv("t_ms,delta_mm,F_kN", 30), None).unwrap();
        assert!((r2.delta[1] - 1e-6 * (0.07f64).sin()).abs() < 1e-18);
        assert!((r2.force[1] - 150e3 * (0.37f64).sin()).abs() < 1e-9);
        assert!((r2.time.as_ref().unwrap()[1] - 1e-5).abs() < 1e-18);
        // brackets, any order, no time column
        let text = "force [kN];other;disp (in)\n".to_string()
            + &(0..25).map(|i| format!("{};x;{}\n", i as f64, (i % 5) as f64)).collect::<String>();
        let r3 = parse(&text, None).unwrap();
        assert!(r3.time.is_none());
        assert_eq!(r3.force[2], 2e3);
        assert_eq!(r3.delta[2], 2.0 * 0.0254);
    }

    #[test]
    fn units_that_contradict_a_suffix_are_refused() {
        let text = csv("time_s,displacement_mm,force_N", 30);
        // mm on a _mm column agrees; kN on a _N column does not
        let e = parse_record_csv(&text, "d.csv", None, &RecordUnits::parse("mm,kN").unwrap()).unwrap_err().to_string();
        assert!(e.starts_with("d.csv: line 2, column force_N: its name says 1 N per unit, the units flag 1000 N"), "{e}");
        let e = parse_record_csv(&text, "d.csv", None, &RecordUnits::parse("m,N").unwrap()).unwrap_err().to_string();
        assert!(e.contains("column displacement_mm") && e.contains("0.001 m") && e.contains("1 m"), "{e}");
        let r = parse_record_csv(&text, "d.csv", None, &RecordUnits::parse("mm,N,s").unwrap()).unwrap();
        assert_eq!(r.delta[1], 1e-3 * (0.07f64).sin() * 1e-3);
        // without the flag the suffix is in charge; a column without a
        // suffix takes the flag
        let r = parse(&text, None).unwrap();
        assert_eq!(r.delta[1], 1e-3 * (0.07f64).sin() * 1e-3);
        let bare = csv("time,displacement,force", 30);
        let r = parse_record_csv(&bare, "d.csv", None, &RecordUnits::parse("in,kN").unwrap()).unwrap();
        assert_eq!(r.delta[1], 1e-3 * (0.07f64).sin() * 0.0254);
        assert_eq!(r.force[1], 150.0 * (0.37f64).sin() * 1e3);
    }

    #[test]
    fn units_flag_parses_and_names_bad_values() {
        assert_eq!(
            RecordUnits::parse("mm,kN").unwrap(),
            RecordUnits { displacement: Some(1e-3), force: Some(1e3), time: None }
        );
        assert_eq!(
            RecordUnits::parse("m, N, ms").unwrap(),
            RecordUnits { displacement: Some(1.0), force: Some(1.0), time: Some(1e-3) }
        );
        assert_eq!(RecordUnits::parse("um,kip").unwrap().force, Some(4448.2216152605));
        let e = RecordUnits::parse("cm,N").unwrap_err().to_string();
        assert!(e.contains("`cm`") && e.contains("m, mm, um, in"), "{e}");
        let e = RecordUnits::parse("mm,kg").unwrap_err().to_string();
        assert!(e.contains("`kg`") && e.contains("N, kN, lbf, kip"), "{e}");
        let e = RecordUnits::parse("mm,N,h").unwrap_err().to_string();
        assert!(e.contains("`h`") && e.contains("s, ms"), "{e}");
        assert!(RecordUnits::parse("mm").unwrap_err().to_string().contains("displacement,force"));
    }

    #[test]
    fn headerless_files_need_positions() {
        let text: String = (0..25).map(|i| format!("{} {}\n", (i % 7) as f64 * 0.1, i as f64 * 0.01)).collect();
        let e = fail(&text, None);
        assert!(e.starts_with("data.csv: line 1: no header") && e.contains("--columns 1,2"), "{e}");
        let e = fail(&text, Some("disp,force"));
        assert!(e.starts_with("data.csv: column `disp` for displacement: the file has no header"), "{e}");
        let r = parse(&text, Some("2,1")).unwrap();
        assert_eq!(r.delta[3], 0.03);
        assert_eq!(r.force[3], 0.30000000000000004);
        let e = fail(&text.replacen("0.1 0.01", "0.1 0.01x", 1), Some("1,2"));
        assert_eq!(e, "data.csv: line 2, column 2 (force): \"0.01x\" is not a number");
    }

    /// `text` with its line `no` (1-based) replaced by `new`.
    fn set_line(text: &str, no: usize, new: &str) -> String {
        text.lines().enumerate().map(|(i, l)| if i + 1 == no { format!("{new}\n") } else { format!("{l}\n") }).collect()
    }

    #[test]
    fn magnitudes_outside_the_physical_range_name_their_line() {
        let good = csv("time_s,displacement_m,force_N", 30);
        let e = fail(&set_line(&good, 9, "0.06,0.001,1e308"), None);
        assert!(e.starts_with("data.csv: line 9, column force_N: 1e308 is 1e308 N: beyond ±1e9 N"), "{e}");
        let e = fail(&set_line(&good, 5, "0.02,20,1"), None);
        assert!(e.starts_with("data.csv: line 5, column displacement_m: 20 is 20 m: beyond ±10 m"), "{e}");
        // every value scaled by 1e-300: the column's peak is named
        let tiny: String = good
            .lines()
            .map(|l| match l.split(',').map(|c| c.parse::<f64>()).collect::<std::result::Result<Vec<f64>, _>>() {
                Ok(v) if v.len() == 3 => format!("{},{:e},{:e}", v[0], v[1] * 1e-300, v[2] * 1e-300),
                _ => l.to_string(),
            })
            .collect::<Vec<_>>()
            .join("\n");
        let e = fail(&tiny, None);
        assert!(e.contains("column displacement_m: the largest magnitude in the column is") && e.contains("below 1e-9 m"), "{e}");
        assert!(e.starts_with("data.csv: line "), "{e}");
    }

    #[test]
    fn errors_name_line_column_and_cell() {
        let good = csv("time_s,displacement_m,force_N", 30);
        // line 1 is the comment, line 2 the header, data from line 3
        assert_eq!(
            fail(&set_line(&good, 17, "0.14,0.001,abc"), None),
            "data.csv: line 17, column force_N: \"abc\" is not a number"
        );
        assert_eq!(
            fail(&set_line(&good, 5, "0.02,NaN,1"), None),
            "data.csv: line 5, column displacement_m: NaN is not a finite number"
        );
        assert_eq!(
            fail(&set_line(&good, 6, "0.03,0.001,-inf"), None),
            "data.csv: line 6, column force_N: -inf is not a finite number"
        );
        let e = fail(&set_line(&good, 5, "0.02,0.001"), None);
        assert_eq!(e, "data.csv: line 5, column force_N: missing: the line has 2 fields, the column is field 3");
        let e = fail(&good.replace("force_N", "load"), None);
        assert!(e.starts_with("data.csv: line 2: no force column") && e.contains("time_s,displacement_m,load"), "{e}");
        let e = fail(&good, Some("time_s,position"));
        assert!(e.contains("no column `position`") && e.contains("available: time_s,displacement_m,force_N"), "{e}");
        let e = fail(&good.replace("time_s,", "time_s,delta_m_2,"), None);
        assert!(e.contains("several columns could be displacement: delta_m_2, displacement_m"), "{e}");
        let e = fail(&good, Some("1,2,3,4"));
        assert!(e.contains("expected 2 or 3 entries"), "{e}");
        let e = fail(&good, Some("2,2"));
        assert!(e.contains("both displacement and force"), "{e}");
        let e = fail(&good, Some("0,2"));
        assert!(e.contains("count from 1"), "{e}");
        let e = fail(&good, Some("2,9"));
        assert!(e.contains("column 9 for force is beyond the header's 3 columns"), "{e}");
        assert!(fail("# only a comment\n\n", None).starts_with("data.csv: no data"));
    }

    #[test]
    fn record_level_checks_carry_the_origin() {
        let e = fail(&csv("time_s,displacement_m,force_N", 10), None);
        assert_eq!(e, "data.csv: record has 10 samples: at least 20 are needed");
        let constant: String =
            "delta_m,force_N\n".to_string() + &(0..30).map(|i| format!("0.002,{i}\n")).collect::<String>();
        assert!(fail(&constant, None).starts_with("data.csv: record displacement is constant"));
        let good = set_line(&csv("time_s,displacement_m,force_N", 30), 8, "0.25,0,0");
        assert_eq!(
            fail(&set_line(&good, 9, "0.25,0.001,3"), None),
            "data.csv: line 9, column time_s: 0.25 is not greater than 0.25 on line 8 (time must increase strictly)"
        );
    }

    #[test]
    fn round_trip_is_bit_exact() {
        let n = 50;
        let t: Vec<f64> = (0..n).map(|i| i as f64 / 3.0).collect();
        let d: Vec<f64> = (0..n).map(|i| 1e-3 * (i as f64 * 0.7).sin() / 7.0).collect();
        let f: Vec<f64> = (0..n).map(|i| -1.23456789e4 * (i as f64 * 0.3).cos() + 1e-300).collect();
        let r = Record::new(d.clone(), f.clone(), Some(t)).unwrap();
        let text = record_to_csv(&r);
        assert!(text.starts_with("time_s,displacement_m,force_N\n"));
        let back = parse(&text, None).unwrap();
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&back.delta), bits(&r.delta));
        assert_eq!(bits(&back.force), bits(&r.force));
        assert_eq!(bits(back.time.as_ref().unwrap()), bits(r.time.as_ref().unwrap()));
        let r = Record::new(d, f, None).unwrap();
        let text = record_to_csv(&r);
        assert!(text.starts_with("displacement_m,force_N\n"));
        assert_eq!(parse(&text, None).unwrap(), r);
    }

    #[test]
    fn reads_the_shipped_datasets() {
        // two numeric columns without a header: positions are needed
        for (name, text, rows) in [
            ("ganey2015_ufp_damper.csv", include_str!("../../datasets/ganey2015_ufp_damper.csv"), 308),
            ("ts1_shear_wall.csv", include_str!("../../datasets/ts1_shear_wall.csv"), 9281),
        ] {
            let e = parse_record_csv(text, name, None, &RecordUnits::default()).unwrap_err().to_string();
            assert!(e.starts_with(&format!("{name}: line 1: no header")), "{e}");
            let r = parse_record_csv(text, name, Some(&cols("1,2")), &RecordUnits::default()).unwrap();
            assert_eq!(r.len(), rows, "{name}");
            assert!(r.time.is_none());
        }
    }

    #[test]
    fn reads_the_shipped_datasets_layout() {
        // two numeric columns, no header, as datasets/*.csv
        let text: String =
            (0..30).map(|i| format!("{:e},{:e}\n", (i as f64 * 0.4).sin() * 3e-3, i as f64 * 71.2)).collect();
        let r = parse_record_csv(&text, "x.csv", Some(&cols("1,2")), &RecordUnits::parse("mm,kN").unwrap()).unwrap();
        assert_eq!(r.len(), 30);
        assert_eq!(r.force[1], 71.2e3);
    }
}
