//! `identify --response` from accelerometers only (issue 14): a ride with a
//! worn element 3 (k 219.5 → 160 kN/m, α 0.0096 → 0.05, the calibrated bw
//! shape otherwise), written by `simulate`, and identified from the three
//! acceleration channels a_body_front_mps2, a_body_centre_mps2 and
//! a_bogie2_mps2 alone: k and α come back within their 95 % intervals and
//! within 0.5 % and 2 % (noise-free record; measured 159 976 N/m and
//! 0.04977 in session 10 from a record at the default tolerances; 159 999.7
//! N/m and 0.049995 in session 16, from a record at rtol 1e-9).

mod util;
use hysfit::io::config::PAPER_TOML;
use util::*;

#[test]
fn a_worn_element_is_identified_from_accelerations_alone() {
    let d = tmp();
    let ok = |r: Run| {
        assert_eq!(r.code, 0, "{}", r.stderr);
        r
    };
    ok(hysfit(d.path(), &["calibrate", "--out", "cal.toml"]));
    let cal = std::fs::read_to_string(d.path().join("cal.toml")).unwrap();
    // the calibrated group-A bw element with a lower k and a higher α
    let start = cal.find("[A.bw]").unwrap();
    let block: String = cal[start..].lines().skip(1).take_while(|l| !l.trim().is_empty()).collect::<Vec<_>>().join("\n");
    let worn: String = block
        .lines()
        .map(|l| match l.split_once(" = ") {
            Some(("k", _)) => "k = 160000.0".to_string(),
            Some(("alpha", _)) => "alpha = 0.05".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    std::fs::write(d.path().join("worn.toml"), worn + "\n").unwrap();
    // the record at rtol 1e-9: its own integration error is no part of the
    // intervals, so it is kept below the identification's rides' (1e-7)
    let tight = PAPER_TOML.replace("rtol = 1e-5", "rtol = 1e-9").replace("atol_m = 1e-7", "atol_m = 1e-11");
    assert_ne!(tight, PAPER_TOML, "the integrator lines of configs/paper.toml changed");
    std::fs::write(d.path().join("tight.toml"), tight).unwrap();
    ok(hysfit(
        d.path(),
        &["simulate", "--config", "tight.toml", "--model", "bw", "--calibrated", "cal.toml", "--duration", "60", "--element", "3=worn.toml", "--out", "w"],
    ));
    let r = ok(hysfit(
        d.path(),
        &[
            "identify", "--response", "w/bw/timeseries.csv", "--calibrated", "cal.toml", "--healthy", "bw", "--element", "3", "--model", "bw",
            "--channels", "a_body_front_mps2,a_body_centre_mps2,a_bogie2_mps2", "--json",
        ],
    ));
    let j: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let fit = &j["models"][0];
    for (name, truth, rel) in [("k", 160000.0, 5e-3), ("alpha", 0.05, 2e-2)] {
        let v = fit["params"][name].as_f64().unwrap();
        let (lo, hi) = (fit["ci95"][name][0].as_f64().unwrap(), fit["ci95"][name][1].as_f64().unwrap());
        eprintln!("{name} = {v} [{lo}, {hi}]");
        assert!((v / truth - 1.0).abs() < rel, "{name} = {v}, truth {truth}");
        assert!(lo <= truth && truth <= hi, "{name}: [{lo}, {hi}] misses {truth}");
    }
}
