//! `hysfit reproduce --realisations 3` on a short study: every finding gets
//! its margin over the realisations and two verdicts, consistent with the
//! interval, and the result does not depend on the thread count.

mod util;
use util::*;

/// The JSON without what depends on the machine (wall times), and the
/// report without its lines that quote wall times.
fn deterministic(stdout: &str, md: &str) -> (serde_json::Value, String) {
    let mut doc: serde_json::Value = serde_json::from_str(stdout).unwrap();
    doc.as_object_mut().unwrap().remove("seconds");
    for f in doc["findings"].as_array_mut().unwrap() {
        f.as_object_mut().unwrap().remove("evidence");
    }
    let md: Vec<&str> = md.lines().filter(|l| !l.contains(" took ") && !l.contains("wall time")).collect();
    (doc, md.join("\n"))
}

#[test]
fn three_realisations_give_consistent_verdicts_whatever_the_threads() {
    let dir = tmp();
    let args = ["reproduce", "--duration", "20", "--realisations", "3", "--out", "s1", "--json"];
    let one = hysfit_env(dir.path(), &args, &[("RAYON_NUM_THREADS", "1")]);
    assert_eq!(one.code, 0, "{}", one.stderr);
    let mut args2 = args;
    args2[6] = "s2";
    let two = hysfit_env(dir.path(), &args2, &[("RAYON_NUM_THREADS", "2")]);
    assert_eq!(two.code, 0, "{}", two.stderr);
    let md1 = std::fs::read_to_string(dir.path().join("s1/report.md")).unwrap();
    let md2 = std::fs::read_to_string(dir.path().join("s2/report.md")).unwrap();
    let (doc1, r1) = deterministic(&one.stdout, &md1);
    let (doc2, r2) = deterministic(&two.stdout, &md2);
    let strip_out = |mut d: serde_json::Value| {
        d.as_object_mut().unwrap().remove("out");
        d["files"] = serde_json::Value::Null;
        d
    };
    assert_eq!(strip_out(doc1.clone()), strip_out(doc2));
    assert_eq!(r1, r2);
    for t in ["table1_body", "table2_deflections", "table3_forces", "table4_dominant", "table5_comfort", "calibration"] {
        let a = std::fs::read(dir.path().join(format!("s1/tables/{t}.csv"))).unwrap();
        let b = std::fs::read(dir.path().join(format!("s2/tables/{t}.csv"))).unwrap();
        assert_eq!(a, b, "{t}.csv differs between 1 and 2 threads");
    }
    // N, the seeds, and each finding's margin and verdicts
    assert_eq!(doc1["realisations"], 3);
    assert_eq!(doc1["seeds"].as_array().unwrap().len(), 3);
    assert!(md1.contains("Over 3 track realisations") && md1.contains("realisation_seed("));
    let findings = doc1["findings"].as_array().unwrap();
    for n in 1..=5 {
        assert!(findings.iter().any(|f| f["number"] == n), "finding {n} missing");
    }
    for f in findings {
        let m = &f["margin"];
        for k in ["mean", "ci95", "std", "min", "max", "realisations"] {
            assert!(m.get(k).is_some(), "{k} missing in {f}");
        }
        let (reproduced, significant) = (f["reproduced"].as_bool().unwrap(), f["significant"].as_bool().unwrap());
        let threshold = f["threshold"].as_f64().unwrap();
        let mean = m["mean"].as_f64().unwrap();
        assert_eq!(reproduced, mean > threshold, "{f}");
        let ci = m["ci95"].as_array().unwrap();
        let (lo, hi) = (ci[0].as_f64().unwrap(), ci[1].as_f64().unwrap());
        assert!(lo <= mean && mean <= hi, "{f}");
        // significant exactly when the interval excludes the threshold
        assert_eq!(significant, lo > threshold || hi < threshold, "{f}");
        if f["calibration_only"].as_bool().unwrap() {
            assert_eq!(m["std"].as_f64().unwrap(), 0.0, "{f}");
        }
        let verdict = format!(
            "**{}**, **{}** (finding {})",
            if reproduced { "reproduced" } else { "not reproduced" },
            if significant { "significant" } else { "not significant" },
            f["number"]
        );
        assert!(md1.contains(&verdict), "report misses {verdict}");
    }
    // tables as mean [95 % CI]; the PSD figures and every other file written
    let t1 = std::fs::read_to_string(dir.path().join("s1/tables/table1_body.md")).unwrap();
    assert!(t1.contains("over 3 track realisations") && t1.contains(" ["), "{t1}");
    assert_eq!(std::fs::read_dir(dir.path().join("s1/figures")).unwrap().count(), 54);
}

#[test]
fn zero_realisations_is_a_usage_error_and_help_explains_the_flag() {
    let dir = tmp();
    let r = hysfit(dir.path(), &["reproduce", "--duration", "20", "--realisations", "0", "--out", "s"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert!(r.stderr.contains("--realisations 0"), "{}", r.stderr);
    assert!(entries(dir.path()).is_empty());
    let h = hysfit(dir.path(), &["reproduce", "--help"]);
    assert!(h.stdout.contains("--realisations <N>") && h.stdout.contains("realisation_seed"), "{}", h.stdout);
}
