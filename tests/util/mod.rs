//! What the integration tests share (as ripgrep's `tests/util.rs`): run the
//! real binary in a temporary folder and look at what it left there.
#![allow(dead_code)] // each test crate uses its own subset

use std::path::{Path, PathBuf};
use std::process::Command;

/// What one run of the binary printed, and its exit code.
pub struct Run {
    pub stdout: String,
    pub stderr: String,
    pub code: i32,
}

/// Run `hysfit ARGS` in `dir` with extra environment variables.
pub fn hysfit_env(dir: &Path, args: &[&str], env: &[(&str, &str)]) -> Run {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_hysfit"));
    cmd.current_dir(dir).args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().expect("the hysfit binary runs");
    Run {
        stdout: String::from_utf8(out.stdout).expect("stdout is UTF-8"),
        stderr: String::from_utf8(out.stderr).expect("stderr is UTF-8"),
        code: out.status.code().expect("hysfit exited normally, not by a signal"),
    }
}

/// Run `hysfit ARGS` in `dir`.
pub fn hysfit(dir: &Path, args: &[&str]) -> Run {
    hysfit_env(dir, args, &[])
}

/// A fresh temporary folder for one test.
pub fn tmp() -> tempfile::TempDir {
    tempfile::tempdir().expect("a temporary folder")
}

/// Names of every entry (hidden ones included) in `dir`, sorted.
pub fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .expect("read the temporary folder")
        .map(|e| e.expect("a folder entry").file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// Absolute path of `datasets/NAME`.
pub fn dataset(name: &str) -> String {
    let p: PathBuf = [env!("CARGO_MANIFEST_DIR"), "datasets", name].iter().collect();
    assert!(p.is_file(), "{} is missing", p.display());
    p.to_str().expect("a UTF-8 path").to_string()
}

/// The `keep` columns of a ride's time series (`hysfit simulate`'s
/// timeseries.csv, the first of them time) as CSV text, each but the first
/// with white Gaussian noise of `noise` times its standard deviation, drawn
/// row by row from `seed`: a "measured" response.
pub fn noisy_channels(timeseries: &Path, keep: &[&str], noise: f64, seed: u64) -> String {
    use rand::SeedableRng;
    use rand_distr::{Distribution, Normal};
    let full = std::fs::read_to_string(timeseries).expect("the ride's time series");
    let mut lines = full.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let idx: Vec<usize> = keep.iter().map(|k| header.iter().position(|h| h == k).expect("a kept channel")).collect();
    let rows: Vec<Vec<f64>> = lines
        .map(|l| {
            let cells: Vec<&str> = l.split(',').collect();
            idx.iter().map(|&i| cells[i].parse().expect("a number")).collect()
        })
        .collect();
    let sd: Vec<f64> = (0..keep.len())
        .map(|j| {
            let m = rows.iter().map(|r| r[j]).sum::<f64>() / rows.len() as f64;
            (rows.iter().map(|r| (r[j] - m).powi(2)).sum::<f64>() / rows.len() as f64).sqrt()
        })
        .collect();
    let mut rng = rand::rngs::StdRng::seed_from_u64(seed);
    let mut out = keep.join(",") + "\n";
    for r in &rows {
        let cells: Vec<String> = r
            .iter()
            .enumerate()
            .map(|(j, v)| {
                let e = if j == 0 || noise == 0.0 { 0.0 } else { Normal::new(0.0, noise * sd[j]).unwrap().sample(&mut rng) };
                format!("{:.12e}", v + e)
            })
            .collect();
        out += &(cells.join(",") + "\n");
    }
    out
}
