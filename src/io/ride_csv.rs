//! The files of a recorded ride (`hysfit simulate --out DIR`, one folder per
//! ride) and the tables of the study (`hysfit reproduce`), as CSV:
//!
//! * `timeseries.csv`: every channel of [`crate::vehicle::channels`] at the
//!   output rate, written sample by sample as the ride runs
//!   ([`TimeseriesWriter`]); numbers in `{:.9e}`'s form, ten significant
//!   digits ([`push_sci10`]).
//! * `stats.csv`: `channel,mean,std,min,max,rms` ([`stats_csv`]).
//! * `psd.csv`: `frequency_hz` and one `CHANNEL_per_hz` column per PSD
//!   channel, in the order asked for ([`psd_csv`]).
//! * `dominant.csv`: `channel,f1_hz,f2_hz,f3_hz`, highest peak first
//!   ([`dominant_csv`]).
//! * `comfort.csv`: `window_start_s,window_end_s,cc_<channel>…`, EN 12299's
//!   continuous comfort of each body acceleration per 5 s window, written by
//!   [`super::accel_csv::comfort_series_csv`] (as `hysfit comfort --out`).

use super::OutputFile;
use crate::error::{Error, Result};
use crate::signal::stats::Stats;
use crate::signal::welch::Psd;
use crate::vehicle::channels::{channel_names, channel_values};
use crate::vehicle::Sample;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// The time series of a ride, written through an [`OutputFile`] (a
/// temporary file renamed by [`TimeseriesWriter::finish`]). A write error
/// is kept and returned by `finish`, so that [`TimeseriesWriter::push`] can
/// be called from a ride's observer.
pub struct TimeseriesWriter {
    file: OutputFile,
    line: String,
    digits: ryu::Buffer,
    error: Option<Error>,
}

impl TimeseriesWriter {
    /// Create `path` and write the header (the channel names).
    pub fn create(path: &Path) -> Result<Self> {
        let mut file = OutputFile::create(path)?;
        file.write((channel_names().join(",") + "\n").as_bytes())?;
        Ok(TimeseriesWriter { file, line: String::with_capacity(1024), digits: ryu::Buffer::new(), error: None })
    }

    /// Append one sample (all channels, [`push_sci10`]).
    pub fn push(&mut self, s: &Sample) {
        if self.error.is_some() {
            return;
        }
        self.line.clear();
        for (i, x) in channel_values(s).iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            push_sci10(&mut self.line, &mut self.digits, *x);
        }
        self.line.push('\n');
        if let Err(e) = self.file.write(self.line.as_bytes()) {
            self.error = Some(e);
        }
    }

    /// The first write error, or the file committed under its name.
    pub fn finish(self) -> Result<()> {
        match self.error {
            Some(e) => Err(e),
            None => self.file.commit(),
        }
    }
}

/// Append `x` with ten significant digits in the form of `{:.9e}`
/// (`-2.883825609e-3`, `0.000000000e0`), from the shortest round-trip
/// digits of the `ryu` crate, rounded half up: ten times faster than
/// `format!("{x:.9e}")` (35 ns against 380 ns a number, measured; a ride's
/// `timeseries.csv` holds 20 million). Where the shortest digits end in a
/// 5 at the eleventh place, the tenth digit can differ from `{:.9e}`'s
/// (which rounds the exact binary value) by one unit: both are within
/// 10⁻¹⁰ relative of x. NaN, infinities and subnormal numbers are written
/// by `{:.9e}` itself.
pub fn push_sci10(out: &mut String, buf: &mut ryu::Buffer, x: f64) {
    if !x.is_finite() || (x != 0.0 && x.abs() < f64::MIN_POSITIVE) {
        // non-finite, or subnormal (its shortest digits are fewer than its
        // ten exact ones): the exact formatter
        let _ = write!(out, "{x:.9e}");
        return;
    }
    if x == 0.0 {
        out.push_str(if x.is_sign_negative() { "-0.000000000e0" } else { "0.000000000e0" });
        return;
    }
    // ryu's text: digits with at most one '.', then maybe e±d…
    let s = buf.format_finite(x.abs()).as_bytes();
    let mut d = [0u8; 20];
    let (mut n, mut lead, mut int_len, mut exp) = (0usize, 0i32, None, 0i32);
    for (i, &c) in s.iter().enumerate() {
        match c {
            b'.' => int_len = Some(i as i32),
            b'e' => {
                int_len = int_len.or(Some(i as i32));
                let e = std::str::from_utf8(&s[i + 1..]).expect("ryu writes ASCII");
                exp = e.parse().expect("ryu writes an integer exponent");
                break;
            }
            b'0' if n == 0 => lead += 1,
            _ => {
                if n < d.len() {
                    d[n] = c - b'0';
                    n += 1;
                }
            }
        }
    }
    let int_len = int_len.unwrap_or(s.len() as i32);
    // the power of ten of the first significant digit
    let mut e10 = exp + int_len - 1 - lead;
    // round to ten digits, half up
    if n > 10 && d[10] >= 5 {
        let mut i = 9;
        loop {
            if d[i] < 9 {
                d[i] += 1;
                break;
            }
            d[i] = 0;
            if i == 0 {
                d[0] = 1;
                e10 += 1;
                break;
            }
            i -= 1;
        }
    }
    // sign, d.ddddddddd, e, exponent: at most 1 + 11 + 1 + 4 bytes
    let mut t = [0u8; 17];
    let mut k = 0;
    if x < 0.0 {
        t[0] = b'-';
        k = 1;
    }
    t[k] = b'0' + d[0];
    t[k + 1] = b'.';
    for (j, &dj) in d[1..10].iter().enumerate() {
        t[k + 2 + j] = b'0' + dj;
    }
    k += 11;
    t[k] = b'e';
    k += 1;
    if e10 < 0 {
        t[k] = b'-';
        k += 1;
    }
    let e = e10.unsigned_abs();
    for p in [100, 10, 1] {
        if e >= p || p == 1 {
            t[k] = b'0' + ((e / p) % 10) as u8;
            k += 1;
        }
    }
    out.push_str(std::str::from_utf8(&t[..k]).expect("ASCII"));
}

/// `stats.csv`: one line per channel, `channel,mean,std,min,max,rms`.
pub fn stats_csv(stats: &BTreeMap<String, Stats>) -> String {
    let mut s = String::from("channel,mean,std,min,max,rms\n");
    for (n, st) in stats {
        let _ = writeln!(s, "{n},{:.9e},{:.9e},{:.9e},{:.9e},{:.9e}", st.mean, st.std, st.min, st.max, st.rms);
    }
    s
}

/// `psd.csv`: `frequency_hz` (of the first PSD; the channels of one ride
/// share the frequency grid) and the densities, a column `NAME_per_hz` per
/// channel.
pub fn psd_csv(psd: &[(String, Psd)]) -> String {
    let mut s = String::from("frequency_hz");
    for (n, _) in psd {
        let _ = write!(s, ",{n}_per_hz");
    }
    s.push('\n');
    if let Some((_, p0)) = psd.first() {
        for k in 0..p0.freq.len() {
            let _ = write!(s, "{:.9e}", p0.freq[k]);
            for (_, p) in psd {
                let _ = write!(s, ",{:.9e}", p.density[k]);
            }
            s.push('\n');
        }
    }
    s
}

/// `dominant.csv`: the dominant frequencies (Hz, `{:.6}`) of each channel.
pub fn dominant_csv(dominant: &BTreeMap<String, Vec<f64>>) -> String {
    let mut s = String::from("channel,f1_hz,f2_hz,f3_hz\n");
    for (n, f) in dominant {
        let cells: Vec<String> = f.iter().map(|x| format!("{x:.6}")).collect();
        let _ = writeln!(s, "{n},{}", cells.join(","));
    }
    s
}

/// A table of text cells as CSV (quoted where a cell needs it).
pub fn table_csv(header: &[String], rows: &[Vec<String>]) -> String {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).expect("writing to memory");
    for r in rows {
        w.write_record(r).expect("writing to memory");
    }
    String::from_utf8(w.into_inner().expect("writing to memory")).expect("CSV of text is UTF-8")
}

#[cfg(test)]
mod tests {
    use super::*;

    /// push_sci10 against `{:.9e}` (an independent formatter that rounds
    /// the exact binary value): the same text for the edges (zeros, carries
    /// into a new power of ten, the extremes of f64, non-finite values);
    /// on 10⁶ values log-uniform over 10^±290 the same text for all but
    /// the near-ties of the eleventh digit (measured: 0 in 10⁶; bound 10⁻⁴),
    /// and every text within half a unit of the tenth digit of x (plus
    /// the 10⁻¹⁶ of the shortest digits' own rounding).
    #[test]
    fn ten_digits_as_format_e9_does() {
        use rand::{Rng, SeedableRng};
        let mut buf = ryu::Buffer::new();
        let ours = |buf: &mut ryu::Buffer, x: f64| {
            let mut s = String::new();
            push_sci10(&mut s, buf, x);
            s
        };
        for x in [0.0, -0.0, 1.0, -1.0, 10.0, 100.0, 0.1, 9.99999999951, 9.99999999949, 99999.999996, 1.5e-7, 1e20, 1e-300, 5e-324, f64::MAX, f64::MIN_POSITIVE, 2.883825609e-3, 123.45, f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(ours(&mut buf, x), format!("{x:.9e}"), "{x:e}");
        }
        // a near-tie: 9.9999999995 is stored a little below it, so {:.9e}
        // rounds down and the shortest digits (…95) round up
        assert_eq!((ours(&mut buf, 9.9999999995), format!("{:.9e}", 9.9999999995)), ("1.000000000e1".into(), "9.999999999e0".into()));
        let mut rng = rand::rngs::StdRng::seed_from_u64(3);
        let mut differ = 0;
        let n = 1_000_000;
        for _ in 0..n {
            let x = 10f64.powf(rng.random_range(-290.0..290.0)) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            let (a, b) = (ours(&mut buf, x), format!("{x:.9e}"));
            if a != b {
                differ += 1;
            }
            let e10: i32 = a.split_once('e').unwrap().1.parse().unwrap();
            let back: f64 = a.parse().unwrap();
            assert!((back - x).abs() <= (0.5 + 1e-6) * 10f64.powi(e10 - 9), "{x:e}: {a}");
        }
        eprintln!("push_sci10: {differ} of {n} differ from {{:.9e}}");
        assert!(differ <= n / 10_000, "{differ} of {n} differ from {{:.9e}}");
    }

    #[test]
    fn csv_texts_have_their_columns() {
        let st = Stats { mean: 1.0, std: 2.0, min: -1.0, max: 3.0, rms: 2.5 };
        let stats: BTreeMap<String, Stats> = [("y_C_m".to_string(), st)].into();
        assert_eq!(stats_csv(&stats), "channel,mean,std,min,max,rms\ny_C_m,1.000000000e0,2.000000000e0,-1.000000000e0,3.000000000e0,2.500000000e0\n");
        let p = |d: f64| Psd { freq: vec![0.0, 0.5], density: vec![d, 2.0 * d] };
        // the columns keep the order asked for, not the alphabet's
        let psd = psd_csv(&[("y_C_m".into(), p(1.0)), ("F_3_N".into(), p(3.0))]);
        assert_eq!(psd.lines().next(), Some("frequency_hz,y_C_m_per_hz,F_3_N_per_hz"));
        assert_eq!(psd.lines().nth(2), Some("5.000000000e-1,2.000000000e0,6.000000000e0"));
        let dom: BTreeMap<String, Vec<f64>> = [("F_3_N".to_string(), vec![1.5, 0.25])].into();
        assert_eq!(dominant_csv(&dom), "channel,f1_hz,f2_hz,f3_hz\nF_3_N,1.500000,0.250000\n");
        let t = table_csv(&["law".into(), "p".into()], &[vec!["bw".into(), "k = 1; n = 2".into()], vec!["a,b".into(), "".into()]]);
        assert_eq!(t, "law,p\nbw,k = 1; n = 2\n\"a,b\",\n");
    }
}
