//! `identify --response` from accelerometers only (issue 14): a ride with a
//! worn element 3 (k 219.5 → 160 kN/m, α 0.0096 → 0.05, the calibrated bw
//! shape otherwise), written by `simulate`, and identified from the three
//! acceleration channels a_body_front_mps2, a_body_centre_mps2 and
//! a_bogie2_mps2 alone: k and α come back within their 95 % intervals and
//! within 0.5 % and 2 % (noise-free record; measured 159 976 N/m and
//! 0.04977 in session 10).

mod util;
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
    ok(hysfit(d.path(), &["simulate", "--model", "bw", "--calibrated", "cal.toml", "--duration", "60", "--element", "3=worn.toml", "--out", "w"]));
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
        assert!((v / truth - 1.0).abs() < rel, "{name} = {v}, truth {truth}");
        assert!(lo <= truth && truth <= hi, "{name}: [{lo}, {hi}] misses {truth}");
    }
}
