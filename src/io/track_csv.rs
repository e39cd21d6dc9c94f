//! Track profiles as CSV: `distance_m,left_m,right_m` (distance along the
//! track and the two rail heights, all in m).
//!
//! Reading finds the three columns by name in the header (any order, extra
//! columns ignored, `#` comment lines and blank lines skipped), checks every
//! cell and returns a [`Profile`] whose slopes are estimated from the heights
//! ([`Profile::from_heights`]). Every error is one line
//! `origin: line N: …` naming the column and the value. Writing uses the
//! shortest representation that reads back to the same f64 (full precision).
//! The node slopes are not written: a generated profile read back has the
//! same heights and re-estimated slopes.

use crate::error::{Error, Result};
use crate::track::Profile;

/// Column names, in the order written.
pub const COLUMNS: [&str; 3] = ["distance_m", "left_m", "right_m"];

/// Parse a profile from CSV text; `origin` (a file name) prefixes errors.
pub fn parse_profile_csv(text: &str, origin: &str) -> Result<Profile> {
    let text = text.strip_prefix('\u{feff}').unwrap_or(text);
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .flexible(true)
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let err = |line: u64, msg: String| Error::Input(super::one_line(&format!("{origin}: line {line}: {msg}")));
    let csv_err = |e: csv::Error| {
        let line = e.position().map(|p| p.line()).unwrap_or(0);
        err(line, format!("malformed CSV: {e}"))
    };
    let mut records = reader.records();
    let header = match records.next() {
        Some(r) => r.map_err(csv_err)?,
        None => return Err(err(1, format!("no header; expected columns {}", COLUMNS.join(",")))),
    };
    let mut lines = LineCounter { text, pos: 0, line: 1 };
    let header_line = lines.record_line(&header);
    let mut idx = [0usize; 3];
    for (slot, name) in idx.iter_mut().zip(COLUMNS) {
        let found: Vec<usize> = header.iter().enumerate().filter(|(_, h)| *h == name).map(|(i, _)| i).collect();
        match found.len() {
            1 => *slot = found[0],
            0 => {
                let have: Vec<&str> = header.iter().collect();
                return Err(err(
                    header_line,
                    format!(
                        "missing column `{name}` in header `{}`; expected columns {}",
                        have.join(","),
                        COLUMNS.join(",")
                    ),
                ));
            }
            _ => return Err(err(header_line, format!("column `{name}` appears {} times in the header", found.len()))),
        }
    }
    let mut cols: [Vec<f64>; 3] = [Vec::new(), Vec::new(), Vec::new()];
    let mut prev: Option<(f64, u64)> = None;
    let mut last_line = header_line;
    for rec in records {
        let rec = rec.map_err(csv_err)?;
        let line = lines.record_line(&rec);
        last_line = line;
        for (c, (&i, name)) in idx.iter().zip(COLUMNS).enumerate() {
            let cell = rec
                .get(i)
                .ok_or_else(|| err(line, format!("no value for column `{name}` (the row has {} fields)", rec.len())))?;
            let x: f64 = cell.parse().map_err(|_| err(line, format!("column `{name}`: \"{}\" is not a number", super::shown(cell))))?;
            if !x.is_finite() {
                return Err(err(line, format!("column `{name}`: {cell} is not finite")));
            }
            if c == 0 {
                if let Some((p, pl)) = prev {
                    if x <= p {
                        return Err(err(
                            line,
                            format!("distance_m = {x} is not greater than {p} on line {pl} (distances must be strictly increasing)"),
                        ));
                    }
                }
                prev = Some((x, line));
            }
            cols[c].push(x);
        }
    }
    let rows = cols[0].len();
    if rows < crate::track::profile::MIN_NODES {
        return Err(err(
            last_line,
            format!("only {rows} data rows; a profile needs at least {}", crate::track::profile::MIN_NODES),
        ));
    }
    let [s, l, r] = cols;
    Profile::from_heights(s, l, r).map_err(|e| Error::Input(format!("{origin}: {e}")))
}

/// Line numbers of records. The csv crate positions a record at the end of
/// the previous one, before any blank or comment lines it skipped; this
/// skips them too and counts newlines incrementally (records come in order).
struct LineCounter<'a> {
    text: &'a str,
    pos: usize,
    line: u64,
}

impl LineCounter<'_> {
    fn record_line(&mut self, rec: &csv::StringRecord) -> u64 {
        let bytes = self.text.as_bytes();
        let mut start = rec.position().map(|p| p.byte() as usize).unwrap_or(self.pos).min(bytes.len());
        // skip blank and comment lines the reader skipped
        loop {
            let rest = &bytes[start..];
            let skip = rest.first() == Some(&b'#') || rest.starts_with(b"\n") || rest.starts_with(b"\r\n");
            if !skip {
                break;
            }
            match rest.iter().position(|&b| b == b'\n') {
                Some(nl) => start += nl + 1,
                None => break,
            }
        }
        if start >= self.pos {
            self.line += bytes[self.pos..start].iter().filter(|&&b| b == b'\n').count() as u64;
        } else {
            self.line = 1 + bytes[..start].iter().filter(|&&b| b == b'\n').count() as u64;
        }
        self.pos = start;
        self.line
    }
}

/// Shortest text that parses back to exactly `x`, without a long run of
/// zeros for very small or very large magnitudes.
pub(crate) fn number(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e16).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// The profile's nodes as CSV `distance_m,left_m,right_m` (heights only).
pub fn profile_to_csv(p: &Profile) -> String {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(p.len() * 48));
    w.write_record(COLUMNS).expect("writing to memory");
    for ((s, l), r) in p.distances().iter().zip(p.left()).zip(p.right()) {
        w.write_record([number(*s), number(*l), number(*r)]).expect("writing to memory");
    }
    let bytes = w.into_inner().expect("writing to memory");
    String::from_utf8(bytes).expect("CSV of numbers is UTF-8")
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str = "# measured 2026-01-01\nextra,left_m,distance_m,right_m\na,0.001,0,-0.002\nb,0.0015,0.25,-0.001\n\nc,0.002,0.5,0\nd,0.001,0.75,0.001\n";

    #[test]
    fn reads_columns_by_name_and_skips_comments() {
        let p = parse_profile_csv(GOOD, "m.csv").unwrap();
        assert_eq!(p.distances(), &[0.0, 0.25, 0.5, 0.75]);
        assert_eq!(p.left(), &[0.001, 0.0015, 0.002, 0.001]);
        assert_eq!(p.right(), &[-0.002, -0.001, 0.0, 0.001]);
    }

    #[test]
    fn numbers_round_trip_exactly() {
        for x in [0.0, -0.0, 1.0 / 3.0, 4.032e-7, 1e-300, 67_500.123_456_789, -5.48e-3, 1e20, f64::MIN_POSITIVE] {
            assert_eq!(number(x).parse::<f64>().unwrap().to_bits(), x.to_bits(), "{x}");
        }
        assert_eq!(number(4.032e-7), "4.032e-7");
        assert_eq!(number(0.05), "0.05");
    }

    #[test]
    fn errors_name_line_column_and_value() {
        let case = |text: &str| parse_profile_csv(text, "m.csv").unwrap_err().to_string();
        let e = case(&GOOD.replace("0.0015", "x1"));
        assert_eq!(e, "m.csv: line 4: column `left_m`: \"x1\" is not a number");
        let e = case(&GOOD.replace("0.0015", "NaN"));
        assert!(e.starts_with("m.csv: line 4: column `left_m`: NaN is not finite"), "{e}");
        let e = case(&GOOD.replace(",0.5,", ",0.25,"));
        assert!(e.starts_with("m.csv: line 6: distance_m = 0.25 is not greater than 0.25 on line 4"), "{e}");
        let e = case(&GOOD.replace("right_m", "rite_m"));
        assert!(e.starts_with("m.csv: line 2: missing column `right_m`"), "{e}");
        let e = case("distance_m,left_m,right_m\n0,0,0\n1,0,0\n2,0,0\n");
        assert!(e.starts_with("m.csv: line 4: only 3 data rows"), "{e}");
        let e = case("distance_m,left_m,right_m\n0,0,0\n1,0\n");
        assert!(e.starts_with("m.csv: line 3: no value for column `right_m`"), "{e}");
        let e = case("");
        assert!(e.starts_with("m.csv: line 1: no header"), "{e}");
    }
}
