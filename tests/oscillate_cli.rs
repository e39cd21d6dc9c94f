//! `hysfit oscillate` and `hysfit identify --oscillator` on the command
//! line: a linear oscillator whose steady response has a closed form, the
//! round trip identify → system TOML → oscillate, and bad input (exit 2,
//! one line, nothing written).

use std::f64::consts::PI;
use std::path::Path;

mod util;
use util::*;

const SYSTEM: &str = "[oscillator]\nmass_kg = 2.0\n\n[element]\nmodel = \"linear\"\nk = 50000.0\nb = 40.0\n";

/// One period (1 s at 750 Hz) of F = 50 sin(2π 20 t).
fn write_sine(dir: &Path) {
    let mut s = String::from("time_s,force_N\n");
    for i in 0..750 {
        let t = i as f64 / 750.0;
        s.push_str(&format!("{t},{}\n", 50.0 * (2.0 * PI * 20.0 * t).sin()));
    }
    std::fs::write(dir.join("sine.csv"), s).unwrap();
    std::fs::write(dir.join("system.toml"), SYSTEM).unwrap();
}

#[test]
fn a_periodic_run_writes_the_closed_form_steady_response() {
    let d = tmp();
    write_sine(d.path());
    let r = hysfit(d.path(), &["oscillate", "--system", "system.toml", "--input", "sine.csv", "--periodic", "--out", "resp.csv", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    assert_eq!(j["samples"], 750);
    assert!(j["periods"].as_u64().unwrap() >= 2);
    // energy balance over the steady period, to RK4's own numerical
    // dissipation on a smooth law (measured 3.4e-9; asserted 1e-8)
    assert!(j["energy_imbalance_rel"].as_f64().unwrap().abs() < 1e-8, "{}", j["energy_imbalance_rel"]);
    let text = std::fs::read_to_string(d.path().join("resp.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time_s,force_N,displacement_m,velocity_mps,z_m,restoring_force_N");
    // y = F/|k − mω² + ibω| sin(ωt − φ); at 8 RK4 steps a sample the error
    // is below 1e-7 of the amplitude (asserted 1e-6)
    let (m, k, b, w) = (2.0, 5e4, 40.0, 2.0 * PI * 20.0);
    let x = 50.0 / ((k - m * w * w).powi(2) + (b * w).powi(2)).sqrt();
    let phi = (b * w).atan2(k - m * w * w);
    for line in lines {
        let c: Vec<f64> = line.split(',').map(|v| v.parse().unwrap()).collect();
        assert!((c[2] - x * (w * c[0] - phi).sin()).abs() < 1e-6 * x, "{line}");
    }
}

#[test]
fn an_identified_system_is_written_and_read_back_by_oscillate() {
    // the response above, as a measured record of two periods, identified
    // as a linear oscillator, written as a system, and run again
    let d = tmp();
    write_sine(d.path());
    let r = hysfit(d.path(), &["oscillate", "--system", "system.toml", "--input", "sine.csv", "--periodic", "--out", "resp.csv"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(d.path().join("resp.csv")).unwrap();
    let rows: Vec<&str> = text.lines().skip(1).collect();
    let mut rec = String::from("time_s,force_N,displacement_m\n");
    for p in 0..2 {
        for (i, row) in rows.iter().enumerate() {
            let c: Vec<&str> = row.split(',').collect();
            rec.push_str(&format!("{},{},{}\n", (p * 750 + i) as f64 / 750.0, c[1], c[2]));
        }
    }
    std::fs::write(d.path().join("rec.csv"), rec).unwrap();
    let r = hysfit(d.path(), &["identify", "--oscillator", "rec.csv", "--periodic-samples", "750", "--model", "linear", "--out", "id.toml", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let fit = &j["models"][0];
    assert!(fit["starts"].as_u64().unwrap() >= 2 && fit["starts_agreeing"].as_u64().unwrap() >= 2, "{fit}");
    // a single-sine response fixes k − mω² and bω; m and k alone are then
    // one line, so only b and the dynamic stiffness are checked (1e-6)
    let (m, k, b) = (j["mass_kg"].as_f64().unwrap(), fit["params"]["k"].as_f64().unwrap(), fit["params"]["b"].as_f64().unwrap());
    let w = 2.0 * PI * 20.0;
    assert!(((k - m * w * w) / (5e4 - 2.0 * w * w) - 1.0).abs() < 1e-6 && (b / 40.0 - 1.0).abs() < 1e-6, "m {m}, k {k}, b {b}");
    let r = hysfit(d.path(), &["oscillate", "--system", "id.toml", "--input", "sine.csv", "--periodic", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
}

#[test]
fn bad_input_gets_one_line_and_exit_2() {
    let d = tmp();
    write_sine(d.path());
    std::fs::write(d.path().join("bad.toml"), SYSTEM.replace("mass_kg = 2.0", "mass_kg = 0.0")).unwrap();
    let cases: [(&[&str], &str); 5] = [
        (&["oscillate", "--system", "bad.toml", "--input", "sine.csv"], "mass_kg"),
        (&["oscillate", "--system", "system.toml", "--input", "sine.csv", "--out", "sine.csv"], "sine.csv"),
        (&["oscillate", "--system", "system.toml", "--input", "sine.csv", "--rate", "0"], "--rate"),
        (&["oscillate", "--system", "system.toml", "--input", "missing.csv"], "missing.csv"),
        (&["identify", "--oscillator", "sine.csv", "--model", "bw"], "displacement"),
    ];
    for (args, named) in cases {
        let r = hysfit(d.path(), args);
        assert_eq!(r.code, 2, "{args:?}: {}", r.stderr);
        assert_eq!(r.stderr.trim().lines().count(), 1, "{args:?}: {}", r.stderr);
        assert!(r.stderr.contains(named), "{args:?}: {}", r.stderr);
    }
    assert!(!d.path().join("resp.csv").exists());
}
