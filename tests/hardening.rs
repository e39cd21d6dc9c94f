//! Bad input never passes silently (issue 10, points 5–11 and 15), through
//! the real binary: each refusal exits 2 with one line naming the flag,
//! key or line, the value and what is allowed, and leaves every file as it
//! was; each warning is one line on stderr.
//!
//! Run in release: `cargo test --release --test hardening`.

mod util;

use std::path::Path;
use util::{entries, hysfit, tmp};

const BW: &str = "model = \"bw\"\nk = 2.0e5\nb = 0.0\nalpha = 0.1\nn = 1.0\nbeta = 150.0\ngamma = 50.0\nA = 1.0\n";

fn paper() -> String {
    let p: std::path::PathBuf = [env!("CARGO_MANIFEST_DIR"), "configs", "paper.toml"].iter().collect();
    std::fs::read_to_string(p).unwrap()
}

/// `text` with `key = …` (its first occurrence after `[table]`) set to `value`.
fn set_key(text: &str, table: &str, key: &str, value: &str) -> String {
    let start = text.find(&format!("[{table}]")).unwrap_or_else(|| panic!("no [{table}]"));
    let at = start + text[start..].find(&format!("\n{key} ")).unwrap_or_else(|| panic!("no {key}")) + 1;
    let end = at + text[at..].find('\n').unwrap();
    format!("{}{key} = {value}{}", &text[..at], &text[end..])
}

fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    entries(dir).into_iter().filter(|n| dir.join(n).is_file()).map(|n| (n.clone(), std::fs::read(dir.join(n)).unwrap())).collect()
}

/// Exit 2, one line naming every one of `names`, the folder unchanged.
fn refused(dir: &Path, args: &[&str], names: &[&str]) {
    let before = snapshot(dir);
    let r = hysfit(dir, args);
    assert_eq!(r.code, 2, "{args:?}: exit {} {}", r.code, r.stderr);
    assert_eq!(r.stderr.trim_end().lines().count(), 1, "{args:?}: {}", r.stderr);
    assert!(!r.stderr.contains("panicked") && !r.stderr.contains("backtrace"), "{}", r.stderr);
    for n in names {
        assert!(r.stderr.contains(n), "{args:?}: {n:?} not in {}", r.stderr);
    }
    assert_eq!(snapshot(dir), before, "{args:?} changed the folder");
}

/// Exit `code`, and a warning line on stderr containing every one of `names`.
fn warned(dir: &Path, args: &[&str], code: i32, names: &[&str]) -> util::Run {
    let r = hysfit(dir, args);
    assert_eq!(r.code, code, "{args:?}: {}", r.stderr);
    let line = r.stderr.lines().find(|l| l.starts_with("hysfit: warning:") && names.iter().all(|n| l.contains(n)));
    assert!(line.is_some(), "{args:?}: no warning with {names:?} in {}", r.stderr);
    r
}

#[test]
fn every_size_has_a_cap_checked_before_any_work() {
    let d = tmp();
    std::fs::write(d.path().join("p.toml"), BW).unwrap();
    // 5: memory of the samples, in the user's terms
    refused(d.path(), &["simulate", "--model", "linear", "--rate", "1e9", "--duration", "3600"], &["--rate 1000000000", "would need", "at most 2.0 GB"]);
    refused(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--samples", "1000000000"], &["--samples 1000000000", "would need", "2.0 GB"]);
    refused(d.path(), &["loop", "--params", "p.toml", "--amplitude", "5mm", "--cycles", "100000000"], &["--cycles = 100000000", "at most 100000"]);
    // and config keys
    for (table, key, value, shown) in [
        ("reference", "amplitude_count", "100000000", "[reference] amplitude_count = 100000000: at most 10000"),
        ("solver", "pso_iterations", "1000000000", "[solver] pso_iterations = 1000000000: at most 1000000"),
    ] {
        std::fs::write(d.path().join("c.toml"), set_key(&paper(), table, key, value)).unwrap();
        refused(d.path(), &["calibrate", "--config", "c.toml", "--model", "bw"], &["c.toml", shown]);
        std::fs::remove_file(d.path().join("c.toml")).unwrap();
    }
}

#[test]
fn values_out_of_their_range_or_unit_are_refused() {
    let d = tmp();
    std::fs::write(d.path().join("p.toml"), BW).unwrap();
    // 6: a length needs its unit; 9: and a physical size
    refused(d.path(), &["loop", "--params", "p.toml", "--amplitude", "8"], &["--amplitude", "no unit", "8mm"]);
    refused(d.path(), &["loop", "--params", "p.toml", "--amplitude", "1000m"], &["--amplitude", "at most 1 m"]);
    // 9: element parameters outside their physical range
    for (key, value, allowed) in [("n", "1e6", "(0, 20]"), ("k", "1e308", "1e12")] {
        let text = BW.replace(&format!("\n{key} = "), &format!("\n{key} = {value} # was "));
        std::fs::write(d.path().join("bad.toml"), text).unwrap();
        refused(d.path(), &["loop", "--params", "bad.toml", "--amplitude", "5mm"], &["bad.toml", key, allowed]);
    }
    // 7: units that contradict the header; 8: cells beyond the physical range
    let r = hysfit(d.path(), &["synth", "--params", "p.toml", "--out", "rec.csv", "--duration", "5"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    refused(d.path(), &["identify", "rec.csv", "--units", "mm,kN", "--model", "bilinear"], &["rec.csv", "displacement_m", "units"]);
    let text = std::fs::read_to_string(d.path().join("rec.csv")).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    let header = lines.iter().position(|l| l.starts_with("time_s")).unwrap();
    let mut huge = lines.clone();
    let cells: Vec<&str> = lines[header + 10].split(',').collect();
    let row = format!("{},{},1e308", cells[0], cells[1]);
    huge[header + 10] = &row;
    std::fs::write(d.path().join("huge.csv"), huge.join("\n")).unwrap();
    refused(d.path(), &["identify", "huge.csv", "--model", "bilinear"], &[&format!("line {}", header + 11), "force_N", "1e9"]);
    let tiny: Vec<String> = lines
        .iter()
        .map(|l| match l.split(',').map(str::parse::<f64>).collect::<Result<Vec<f64>, _>>() {
            Ok(v) if v.len() == 3 => format!("{},{:e},{:e}", v[0], v[1] * 1e-300, v[2] * 1e-300),
            _ => l.to_string(),
        })
        .collect();
    std::fs::write(d.path().join("tiny.csv"), tiny.join("\n")).unwrap();
    refused(d.path(), &["identify", "tiny.csv", "--model", "bilinear", "--out", "t.toml"], &["tiny.csv", "too small"]);
}

#[test]
fn loop_takes_the_law_from_its_file() {
    // 15: --model may be left out; one that agrees passes, one that
    // contradicts the file is refused
    let d = tmp();
    std::fs::write(d.path().join("p.toml"), BW).unwrap();
    for args in [&["loop", "--params", "p.toml", "--amplitude", "5mm"][..], &["loop", "--params", "p.toml", "--model", "bw", "--amplitude", "5mm"]] {
        let r = hysfit(d.path(), args);
        assert_eq!(r.code, 0, "{args:?}: {}", r.stderr);
    }
    refused(d.path(), &["loop", "--params", "p.toml", "--model", "ww", "--amplitude", "5mm"], &["p.toml", "bw", "--model ww"]);
}

#[test]
fn flags_without_effect_and_extrapolation_are_warned_about() {
    let d = tmp();
    std::fs::write(d.path().join("p.toml"), BW).unwrap();
    let r = hysfit(d.path(), &["synth", "--params", "p.toml", "--out", "rec.csv", "--duration", "5"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    // 11: flags of the other mode
    warned(d.path(), &["identify", "rec.csv", "--model", "bilinear", "--free", "k"], 0, &["--free", "no effect"]);
    warned(d.path(), &["identify", "rec.csv", "--model", "bilinear", "--amplitudes", "5mm"], 0, &["--amplitudes", "no effect"]);
    // a file named by an unused flag must still exist
    refused(d.path(), &["identify", "rec.csv", "--model", "bilinear", "--track", "nope.csv"], &["--track", "nope.csv"]);
    refused(d.path(), &["simulate", "--model", "linear", "--duration", "30", "--calibrated", "nope.toml"], &["nope.toml"]);
    // 9: amplitudes beyond the record
    let x = warned(
        d.path(),
        &["identify", "rec.csv", "--model", "bw", "--baseline", "p.toml", "--amplitudes", "5mm,1m"],
        0,
        &["--amplitudes", "1000.000 mm", "extrapolate"],
    );
    assert!(!x.stderr.contains("5.000 mm"), "{}", x.stderr);
}

#[test]
fn a_coarse_integrator_is_warned_about() {
    // 10: rk4 at the default step on a bilinear ride leaves an energy
    // residual far above 0.1 %
    let d = tmp();
    std::fs::write(d.path().join("c.toml"), set_key(&paper(), "integrator", "method", "\"rk4\"")).unwrap();
    warned(d.path(), &["simulate", "--config", "c.toml", "--model", "bilinear", "--duration", "30"], 0, &["energy balance", "0.1 %"]);
    // the default integrator does not warn
    let r = hysfit(d.path(), &["simulate", "--model", "bilinear", "--duration", "30"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(!r.stderr.contains("energy balance"), "{}", r.stderr);
}

#[test]
fn a_response_from_another_ride_says_so_on_stderr() {
    // 12, 13: a bw ride sampled at 50 Hz over the config's track, identified
    // against another track seed and the 100 Hz config: the time base is
    // warned about, and the fit, which explains little, says so
    let d = tmp();
    let r = hysfit(d.path(), &["simulate", "--model", "bw", "--duration", "20", "--rate", "50", "--out", "ride"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    std::fs::write(d.path().join("other.toml"), set_key(&paper(), "track", "seed", "7")).unwrap();
    let args = [
        "identify", "--response", "ride/bw/timeseries.csv", "--config", "other.toml", "--healthy", "bw", "--element", "2",
        "--model", "bw", "--json",
    ];
    let r = hysfit(d.path(), &args);
    assert!(r.code == 0 || r.code == 1, "{}", r.stderr);
    assert!(r.stderr.lines().any(|l| l.starts_with("hysfit: warning:") && l.contains("sampled at 50 Hz")), "{}", r.stderr);
    assert!(r.stderr.lines().any(|l| l.starts_with("hysfit: warning:") && l.contains("of the healthy misfit")), "{}", r.stderr);
    // whatever the exit code, never silent: 1 comes with a reason
    assert!(r.code == 0 || r.stderr.contains("not trusted") || r.stderr.contains("did not converge"), "{}", r.stderr);
}

#[test]
fn messages_name_the_flag_or_key_in_the_users_terms() {
    // 14
    let d = tmp();
    std::fs::write(d.path().join("p.toml"), BW).unwrap();
    refused(d.path(), &["synth", "--params", "p.toml"], &["--out"]);
    refused(d.path(), &["simulate", "--model", "linear", "--duration", "-5"], &["--duration -5", "positive"]);
    refused(d.path(), &["simulate", "--model", "linear", "--duration", "1e-9"], &["--duration", "at least 64"]);
    refused(d.path(), &["simulate", "--model", "linear", "--duration", "1e12"], &["--duration", "would need"]);
    for (table, key, shown) in [("output", "rate_hz", "[output] rate_hz"), ("integrator", "rtol", "[integrator] rtol"), ("integrator", "atol_z_factor", "[integrator] atol_z_factor"), ("ride", "t2_s", "[ride] t2_s")] {
        std::fs::write(d.path().join("c.toml"), set_key(&paper(), table, key, "-1")).unwrap();
        refused(d.path(), &["simulate", "--config", "c.toml", "--model", "linear", "--duration", "30"], &["c.toml", shown]);
    }
    std::fs::remove_file(d.path().join("c.toml")).unwrap();
    // a calibrated set where one element is expected
    let r = hysfit(d.path(), &["calibrate", "--model", "bw", "--out", "cal.toml"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    refused(d.path(), &["simulate", "--model", "linear", "--duration", "30", "--element", "2=cal.toml"], &["cal.toml", "a calibrated set", "single element"]);
}

#[test]
fn the_speed_actually_ridden_is_printed() {
    // 16: the paper's profile starts its ramp at t1 = 600 s
    let d = tmp();
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--duration", "120"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("speed constant 10.000 m/s (the ride ends before the speed ramp starts at t1 = 600 s)"), "{}", r.stdout);
    let r = hysfit(d.path(), &["simulate", "--model", "linear", "--duration", "750"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    assert!(r.stdout.contains("speed 10.000–17.500 m/s"), "{}", r.stdout);
}
