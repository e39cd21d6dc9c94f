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

/// A MAT-file (Level 5, every variable a zlib-compressed double column)
/// written here from the format's definition (MathWorks, "MAT-File
/// Format", 2024: a 128-byte header, then miCOMPRESSED elements each
/// holding one miMATRIX).
fn mat_file(vars: &[(&str, &[f64])]) -> Vec<u8> {
    use std::io::Write;
    let tag = |ty: u32, n: usize| [ty.to_le_bytes(), (n as u32).to_le_bytes()].concat();
    let mut out = vec![b' '; 116];
    let text = b"MATLAB 5.0 MAT-file, written by the hysfit tests";
    out[..text.len()].copy_from_slice(text);
    out.extend([0u8; 8]);
    out.extend([0x00, 0x01, b'I', b'M']);
    for (name, values) in vars {
        let mut body = Vec::new();
        body.extend(tag(6, 8));
        body.extend([6u32.to_le_bytes(), 0u32.to_le_bytes()].concat()); // mxDOUBLE_CLASS
        body.extend(tag(5, 8));
        body.extend([(values.len() as i32).to_le_bytes(), 1i32.to_le_bytes()].concat());
        body.extend(tag(1, name.len()));
        body.extend(name.as_bytes());
        body.resize(body.len().div_ceil(8) * 8, 0);
        body.extend(tag(9, 8 * values.len()));
        values.iter().for_each(|v| body.extend(v.to_le_bytes()));
        let matrix = [tag(14, body.len()), body].concat();
        let mut z = flate2::write::ZlibEncoder::new(Vec::new(), flate2::Compression::default());
        z.write_all(&matrix).unwrap();
        let packed = z.finish().unwrap();
        out.extend(tag(15, packed.len()));
        out.extend(packed);
    }
    out
}

#[test]
fn a_compressed_mat_file_is_read_by_its_variable_names() {
    // the steady response of the closed-form test as u and y of a
    // MAT-file, identified with --vars u,y at --rate 750: the same
    // dynamic stiffness as from the CSV (1e-6)
    let d = tmp();
    write_sine(d.path());
    let r = hysfit(d.path(), &["oscillate", "--system", "system.toml", "--input", "sine.csv", "--periodic", "--out", "resp.csv"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let text = std::fs::read_to_string(d.path().join("resp.csv")).unwrap();
    let cols: Vec<Vec<f64>> = text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    let u: Vec<f64> = (0..2).flat_map(|_| cols.iter().map(|c| c[1])).collect();
    let y: Vec<f64> = (0..2).flat_map(|_| cols.iter().map(|c| c[2])).collect();
    std::fs::write(d.path().join("rec.mat"), mat_file(&[("u", &u), ("y", &y)])).unwrap();
    let r = hysfit(d.path(), &["identify", "--oscillator", "rec.mat", "--vars", "u,y", "--rate", "750", "--periodic-samples", "750", "--model", "linear", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let (m, k) = (j["mass_kg"].as_f64().unwrap(), j["models"][0]["params"]["k"].as_f64().unwrap());
    let w = 2.0 * PI * 20.0;
    assert!(((k - m * w * w) / (5e4 - 2.0 * w * w) - 1.0).abs() < 1e-6, "m {m}, k {k}");
    // a variable it does not have: the error lists those it has
    let r = hysfit(d.path(), &["identify", "--oscillator", "rec.mat", "--vars", "u,x", "--rate", "750"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("no numeric variable `x`") && r.stderr.contains("u (1500 × 1), y (1500 × 1)"), "{}", r.stderr);
    // a file that is not a MAT-file
    std::fs::write(d.path().join("bad.mat"), "not a mat file").unwrap();
    let r = hysfit(d.path(), &["oscillate", "--system", "system.toml", "--input", "bad.mat", "--rate", "750"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("bad.mat: not a MAT-file"), "{}", r.stderr);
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
