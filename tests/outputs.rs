//! Outputs never destroy (issue 10, points 1–4), through the real binary:
//! devices, FIFOs, symlinks and `-` are written in place; an output that
//! is an input is refused before any work; an interrupted ride leaves no
//! temporary file, and a stale one from a killed run is swept; an
//! existing file keeps its permissions.
//!
//! Run in release: `cargo test --release --test outputs`.

mod util;

use std::os::unix::fs::{FileTypeExt, PermissionsExt};
use std::path::Path;
use util::{entries, hysfit, tmp};

/// A bw element file (SI), as `identify --out` or `synth` writes one.
const BW: &str = "model = \"bw\"\nk = 2.0e5\nb = 0.0\nalpha = 0.1\nn = 1.0\nbeta = 150.0\ngamma = 50.0\nA = 1.0\n";

fn write(dir: &Path, name: &str, text: &str) {
    std::fs::write(dir.join(name), text).unwrap();
}

/// The bytes of every regular file in `dir` (sorted by name).
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    entries(dir)
        .into_iter()
        .filter(|n| dir.join(n).is_file())
        .map(|n| {
            let b = std::fs::read(dir.join(&n)).unwrap();
            (n, b)
        })
        .collect()
}

/// A refusal: exit 2, one line on stderr naming `names`, nothing written
/// or changed in `dir`.
fn assert_refused(dir: &Path, args: &[&str], names: &[&str]) {
    let before = snapshot(dir);
    let r = hysfit(dir, args);
    assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
    assert_eq!(r.stderr.trim_end().lines().count(), 1, "{args:?}: one line: {}", r.stderr);
    for n in names {
        assert!(r.stderr.contains(n), "{args:?}: {n:?} not in {}", r.stderr);
    }
    assert_eq!(snapshot(dir), before, "{args:?} changed the folder");
}

#[test]
fn devices_pipes_and_dash_are_written_in_place() {
    let d = tmp();
    write(d.path(), "p.toml", BW);
    // /dev/null stays a device (a temp + rename would make it a file, as root)
    let r = hysfit(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--csv", "/dev/null"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(std::fs::metadata("/dev/null").unwrap().file_type().is_char_device());
    // /dev/full: the device's error, exit 1 or 2 with one line, still a device
    if Path::new("/dev/full").exists() {
        let r = hysfit(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--samples", "20000", "--csv", "/dev/full"]);
        assert_ne!(r.code, 0);
        assert!(r.stderr.contains("/dev/full"), "{}", r.stderr);
        assert!(std::fs::metadata("/dev/full").unwrap().file_type().is_char_device());
    }
    // - : the CSV on stdout, the report on stderr
    let r = hysfit(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--csv", "-"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.starts_with("time_s,displacement_m"), "{}", &r.stdout[..r.stdout.len().min(200)]);
    assert!(r.stderr.contains("bw") || !r.stderr.is_empty());
    // /dev/stdout into a pipe (the test harness reads stdout through one):
    // written through the handle, not resolved to a path that is not there
    let r = hysfit(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--csv", "/dev/stdout"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.starts_with("time_s,displacement_m"), "{}", &r.stdout[..r.stdout.len().min(200)]);
    // - and --json both want stdout
    assert_refused(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--csv", "-", "--json"], &["--csv"]);
    assert_refused(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--csv", "-", "--plot", "-"], &["standard output"]);
    // a FIFO is written, not replaced
    let fifo = d.path().join("pipe");
    assert!(std::process::Command::new("mkfifo").arg(&fifo).status().unwrap().success());
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let r = hysfit(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--csv", "pipe"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let got = reader.join().unwrap();
    assert!(got.starts_with("time_s,displacement_m"), "{got}");
    assert!(std::fs::symlink_metadata(&fifo).unwrap().file_type().is_fifo());
    assert_eq!(entries(d.path()), ["p.toml", "pipe"]);
}

#[test]
fn a_symlinked_output_writes_its_target_and_keeps_permissions() {
    let d = tmp();
    write(d.path(), "p.toml", BW);
    std::fs::create_dir(d.path().join("real")).unwrap();
    write(d.path(), "real/loop.csv", "old\n");
    std::fs::set_permissions(d.path().join("real/loop.csv"), std::fs::Permissions::from_mode(0o640)).unwrap();
    std::os::unix::fs::symlink("real/loop.csv", d.path().join("link.csv")).unwrap();
    let r = hysfit(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--csv", "link.csv"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(std::fs::symlink_metadata(d.path().join("link.csv")).unwrap().file_type().is_symlink());
    let text = std::fs::read_to_string(d.path().join("real/loop.csv")).unwrap();
    assert!(text.starts_with("time_s,displacement_m"), "{text}");
    let mode = std::fs::metadata(d.path().join("real/loop.csv")).unwrap().permissions().mode() & 0o777;
    assert_eq!(mode, 0o640);
    assert_eq!(entries(&d.path().join("real")), ["loop.csv"]);
}

#[test]
fn an_output_that_is_an_input_is_refused() {
    let d = tmp();
    write(d.path(), "p.toml", BW);
    let r = hysfit(d.path(), &["synth", "--params", "p.toml", "--out", "rec.csv", "--duration", "5"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    std::fs::hard_link(d.path().join("rec.csv"), d.path().join("hard.csv")).unwrap();
    std::os::unix::fs::symlink("p.toml", d.path().join("soft.toml")).unwrap();
    let paper: std::path::PathBuf = [env!("CARGO_MANIFEST_DIR"), "configs", "paper.toml"].iter().collect();
    std::fs::copy(paper, d.path().join("c.toml")).unwrap();
    for (args, names) in [
        (&["identify", "rec.csv", "--model", "bilinear", "--out", "rec.csv"][..], &["--out rec.csv", "record rec.csv"][..]),
        (&["identify", "rec.csv", "--model", "bilinear", "--out", "./rec.csv"], &["--out ./rec.csv"]),
        (&["identify", "rec.csv", "--model", "bilinear", "--plot", "hard.csv"], &["--plot hard.csv"]),
        (&["identify", "rec.csv", "--model", "bilinear", "--baseline", "p.toml", "--out", "soft.toml"], &["--out soft.toml", "--baseline"]),
        (&["calibrate", "--config", "c.toml", "--model", "bw", "--out", "c.toml"], &["--out c.toml", "--config"]),
        (&["loop", "--params", "p.toml", "--amplitude", "5mm", "--csv", "p.toml"], &["--csv p.toml", "--params"]),
        (&["synth", "--params", "p.toml", "--out", "a.csv", "--truth", "p.toml"], &["--truth p.toml", "--params"]),
        (&["synth", "--params", "p.toml", "--out", "./a.csv", "--truth", "a.csv"], &["two outputs"]),
        (&["simulate", "--config", "c.toml", "--export-track", "./c.toml", "--duration", "30"], &["--export-track", "--config"]),
    ] {
        assert_refused(d.path(), args, names);
    }
    // the input named in a ride's output folder is refused too
    std::fs::create_dir(d.path().join("ride")).unwrap();
    std::fs::create_dir(d.path().join("ride/bw")).unwrap();
    write(d.path(), "ride/bw/timeseries.csv", "distance_m,left_m,right_m\n0,0,0\n1,0,0\n");
    assert_refused(
        d.path(),
        &["simulate", "--model", "bw", "--track", "ride/bw/timeseries.csv", "--out", "ride", "--duration", "30"],
        &["--track", "--out"],
    );
}

#[test]
fn an_interrupted_ride_leaves_no_temporary_file_and_stale_ones_are_swept() {
    let d = tmp();
    let out = d.path().join("ride");
    std::fs::create_dir_all(out.join("linear")).unwrap();
    // a temporary file of a run killed with SIGKILL (pid above the kernel's
    // maximum, so never alive), and one that is not ours
    let stale = out.join("linear/.timeseries.csv.hysfit-4999999.tmp");
    std::fs::write(&stale, "half").unwrap();
    std::fs::write(out.join("linear/.notes.tmp"), "mine").unwrap();
    let child = std::process::Command::new(env!("CARGO_BIN_EXE_hysfit"))
        .current_dir(d.path())
        .args(["simulate", "--model", "linear", "--duration", "3600", "--out", "ride"])
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // wait until the ride streams its time series (the stale file is gone
    // by then: the sweep runs when the output is opened)
    let t0 = std::time::Instant::now();
    let live = |dir: &Path| entries(dir).into_iter().filter(|n| n.contains(".hysfit-") && n.ends_with(".tmp")).count();
    while live(&out.join("linear")) == 0 || stale.exists() {
        assert!(t0.elapsed().as_secs() < 120, "no temporary file appeared: {:?}", entries(&out.join("linear")));
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    assert!(!stale.exists(), "the stale temporary file was not swept");
    unsafe {
        libc::kill(child.id() as i32, libc::SIGINT);
    }
    let done = child.wait_with_output().unwrap();
    assert_eq!(done.status.code(), Some(130), "{}", String::from_utf8_lossy(&done.stderr));
    assert_eq!(live(&out.join("linear")), 0, "{:?}", entries(&out.join("linear")));
    assert!(out.join("linear/.notes.tmp").exists());
    assert!(!out.join("linear/timeseries.csv").exists());
}
