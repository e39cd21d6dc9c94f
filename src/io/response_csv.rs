//! Measured vehicle responses: CSV with a `time_s` column and any subset of
//! the response channels that `hysfit simulate` writes (`y_C_m`,
//! `theta_C_rad`, `y_1_m`, `F_7_N`, …; docs/model.md §6), e.g. its own
//! `timeseries.csv`. Input and bookkeeping columns (`u_*`, `v_mps`, `s_m`)
//! are ignored unless named explicitly, which is an error.

use crate::error::{Error, Result};
use crate::identify::response::{is_response_channel, Response};
use crate::vehicle::channels::channel_names;

/// Parse a response CSV. `channels`: the channels to use (None: every
/// response channel in the file that is not constant). Errors name the
/// file, line and column.
pub fn parse_response_csv(text: &str, origin: &str, channels: Option<&[String]>) -> Result<Response> {
    let err = |msg: String| Error::Input(super::one_line(&format!("{origin}: {msg}")));
    let mut rdr = csv::ReaderBuilder::new().has_headers(true).comment(Some(b'#')).trim(csv::Trim::All).from_reader(text.as_bytes());
    let header: Vec<String> =
        rdr.headers().map_err(|e| err(format!("header: {e}")))?.iter().map(|s| s.to_string()).collect();
    let t_col = header.iter().position(|h| h == "time_s").ok_or_else(|| {
        err(format!("no column `time_s` (the columns are: {}); a response needs its sample times", super::shown_header(&header)))
    })?;
    let known = channel_names();
    let picked: Vec<usize> = match channels {
        Some(list) => {
            let mut v = Vec::new();
            for name in list {
                let i = header.iter().position(|h| h == name).ok_or_else(|| {
                    err(format!("no column `{name}` for --channels (the columns are: {})", super::shown_header(&header)))
                })?;
                v.push(i);
            }
            v
        }
        None => (0..header.len())
            .filter(|&i| is_response_channel(&header[i]))
            .collect(),
    };
    if channels.is_none() {
        if let Some(h) = header.iter().find(|h| *h != "time_s" && !known.contains(h)) {
            return Err(err(format!(
                "column `{}` is not a channel hysfit simulate writes (e.g. y_C_m, theta_C_rad, y_1_m, F_7_N)",
                super::shown(h)
            )));
        }
    }
    let mut time = Vec::new();
    let mut cols: Vec<Vec<f64>> = vec![Vec::new(); picked.len()];
    for rec in rdr.records() {
        let rec = rec.map_err(|e| {
            let line = e.position().map(|p| p.line()).unwrap_or(0);
            err(format!("line {line}: {e}"))
        })?;
        let line = rec.position().map(|p| p.line()).unwrap_or(0);
        let cell = |i: usize| -> Result<f64> {
            let s = rec.get(i).unwrap_or("");
            let v: f64 = s.parse().map_err(|_| err(format!("line {line}, column {}: `{}` is not a number", super::shown(&header[i]), super::shown(s))))?;
            if !v.is_finite() {
                return Err(err(format!("line {line}, column {}: `{}` is not a finite number", super::shown(&header[i]), super::shown(s))));
            }
            Ok(v)
        };
        time.push(cell(t_col)?);
        for (c, &i) in cols.iter_mut().zip(&picked) {
            c.push(cell(i)?);
        }
    }
    let mut named: Vec<(String, Vec<f64>)> = picked.iter().map(|&i| header[i].clone()).zip(cols).collect();
    if channels.is_none() {
        // every channel by default: a constant one (z of a linear element,
        // always 0) carries nothing and is left out; named with --channels
        // it is an error
        named.retain(|(_, v)| v.iter().any(|x| *x != v[0]));
    }
    Response::new(&time, named).map_err(|e| err(e.to_string()))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(rows: usize) -> String {
        let mut s = String::from("time_s,y_C_m,u_rear_left_m,F_7_N\n");
        for i in 0..rows {
            let t = i as f64 * 0.01;
            s.push_str(&format!("{t},{},{},{}\n", (t * 3.0).sin() * 1e-3, t, (t * 5.0).cos() * 100.0));
        }
        s
    }

    #[test]
    fn reads_response_channels_and_skips_inputs() {
        let r = parse_response_csv(&table(50), "r.csv", None).unwrap();
        let names: Vec<&str> = r.channels.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(names, ["y_C_m", "F_7_N"]);
        assert!((r.rate_hz - 100.0).abs() < 1e-9);
        let only = parse_response_csv(&table(50), "r.csv", Some(&["F_7_N".to_string()])).unwrap();
        assert_eq!(only.channels.len(), 1);
    }

    #[test]
    fn errors_name_the_file_line_and_column() {
        let bad = table(50).replacen("\n0.01,", "\n0.01x,", 1);
        let msg = parse_response_csv(&bad, "r.csv", None).unwrap_err().to_string();
        assert!(msg.starts_with("r.csv: line 3, column time_s"), "{msg}");
        let msg = parse_response_csv(&table(50), "r.csv", Some(&["y_9_m".to_string()])).unwrap_err().to_string();
        assert!(msg.contains("no column `y_9_m`"), "{msg}");
        let msg = parse_response_csv(&table(50).replace("time_s", "t"), "r.csv", None).unwrap_err().to_string();
        assert!(msg.contains("time_s"), "{msg}");
        let msg = parse_response_csv(&table(50), "r.csv", Some(&["u_rear_left_m".to_string()])).unwrap_err().to_string();
        assert!(msg.contains("not a vehicle response"), "{msg}");
        let msg = parse_response_csv(&table(10), "r.csv", None).unwrap_err().to_string();
        assert!(msg.contains("at least 20"), "{msg}");
    }
}
