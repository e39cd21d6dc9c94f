//! The files of a recorded ride (`hysfit simulate --out DIR`, one folder per
//! ride) and the tables of the study (`hysfit reproduce`), as CSV:
//!
//! * `timeseries.csv`: every channel of [`crate::vehicle::channels`] at the
//!   output rate, written sample by sample as the ride runs
//!   ([`TimeseriesWriter`]); numbers `{:.9e}`.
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
    error: Option<Error>,
}

impl TimeseriesWriter {
    /// Create `path` and write the header (the channel names).
    pub fn create(path: &Path) -> Result<Self> {
        let mut file = OutputFile::create(path)?;
        file.write((channel_names().join(",") + "\n").as_bytes())?;
        Ok(TimeseriesWriter { file, line: String::with_capacity(1024), error: None })
    }

    /// Append one sample (all channels, `{:.9e}`).
    pub fn push(&mut self, s: &Sample) {
        if self.error.is_some() {
            return;
        }
        self.line.clear();
        for (i, x) in channel_values(s).iter().enumerate() {
            if i > 0 {
                self.line.push(',');
            }
            let _ = write!(self.line, "{x:.9e}");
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
