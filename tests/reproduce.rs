//! `hysfit reproduce` on a short study: every listed file is written, the
//! PNGs decode, and the report names every figure and table.

mod util;
use util::*;

/// The figures the issue lists (paper numbering), as file stems.
const FIGURES: [&str; 27] = [
    "fig05_energy",
    "fig07_speed",
    "fig09_track_psd",
    "fig10_excitation",
    "fig11_linear_body",
    "fig12_linear_loops",
    "fig13_linear_forces",
    "fig14_bilinear_body",
    "fig15_bilinear_loops",
    "fig16_bilinear_forces",
    "fig17_bw_body",
    "fig18_bw_loops",
    "fig19_bw_forces",
    "fig20_ww_body",
    "fig21_ww_loops",
    "fig22_ww_forces",
    "fig23_gbw_body",
    "fig24_gbw_loops",
    "fig25_gbw_forces",
    "fig26_stats_body",
    "fig27_stats_deflections",
    "fig28_stats_forces",
    "fig29_psd_yC",
    "fig30_psd_F3_F4",
    "fig31_psd_F7_F8",
    "fig32_dominant",
    "fig33_comfort",
];

const TABLES: [(&str, &str); 6] = [
    ("calibration", "Calibrated parameters and RMS loop-energy errors"),
    ("table1_body", "Table 1"),
    ("table2_deflections", "Table 2"),
    ("table3_forces", "Table 3"),
    ("table4_dominant", "Table 4"),
    ("table5_comfort", "Table 5"),
];

#[test]
fn short_study_writes_every_file_and_a_complete_report() {
    let dir = tmp();
    let r = hysfit(dir.path(), &["reproduce", "--duration", "120", "--out", "study", "--json"]);
    assert_eq!(r.code, 0, "{}", r.stderr);
    let doc: serde_json::Value = serde_json::from_str(&r.stdout).unwrap();
    let study = dir.path().join("study");
    for f in FIGURES {
        let png = std::fs::read(study.join(format!("figures/{f}.png"))).unwrap_or_else(|e| panic!("{f}.png: {e}"));
        let img = image::load_from_memory(&png).unwrap_or_else(|e| panic!("{f}.png does not decode: {e}"));
        assert!(img.width() >= 800 && img.height() >= 400, "{f}: {}x{}", img.width(), img.height());
        let svg = std::fs::read_to_string(study.join(format!("figures/{f}.svg"))).unwrap();
        assert!(svg.contains("<svg") && svg.trim_end().ends_with("</svg>"), "{f}.svg");
    }
    for (t, _) in TABLES {
        let csv = std::fs::read_to_string(study.join(format!("tables/{t}.csv"))).unwrap();
        // header plus one row per law (and ride)
        assert!(csv.lines().count() >= 9, "{t}.csv:\n{csv}");
        assert!(std::fs::read_to_string(study.join(format!("tables/{t}.md"))).unwrap().contains("|---|"));
    }
    let md = std::fs::read_to_string(study.join("report.md")).unwrap();
    let html = std::fs::read_to_string(study.join("report.html")).unwrap();
    for f in FIGURES {
        assert!(md.contains(&format!("figures/{f}.png")), "report.md does not show {f}");
        assert!(html.contains(&format!("figures/{f}.svg")), "report.html does not link {f}");
    }
    for (_, title) in TABLES {
        assert!(md.contains(title) && html.contains(title), "the report misses {title}");
    }
    // the HTML stands alone: every figure embedded
    assert_eq!(html.matches("data:image/png;base64,").count(), FIGURES.len());
    // each of the paper's five findings gets a verdict with numbers
    let findings = doc["findings"].as_array().unwrap();
    for n in 1..=5 {
        assert!(findings.iter().any(|f| f["number"] == n), "finding {n} missing");
    }
    for f in findings {
        let verdict = if f["reproduced"].as_bool().unwrap() { "**reproduced**" } else { "**not reproduced**" };
        assert!(md.contains(&format!("{verdict} (finding {})", f["number"])), "{f}");
        assert!(f["evidence"].as_str().unwrap().chars().any(|c| c.is_ascii_digit()));
    }
    // nothing else is written next to the study, and no temporary files are left
    assert_eq!(entries(&study), ["figures", "report.html", "report.md", "tables"]);
    assert_eq!(entries(dir.path()), ["study"]);
    assert_eq!(std::fs::read_dir(study.join("figures")).unwrap().count(), 2 * FIGURES.len());
}

#[test]
fn bad_duration_and_unwritable_folder_exit_2() {
    let dir = tmp();
    let r = hysfit(dir.path(), &["reproduce", "--duration", "5", "--out", "s"]);
    assert_eq!(r.code, 2);
    assert!(r.stderr.contains("--duration 5") && r.stderr.lines().count() == 1, "{}", r.stderr);
    assert!(entries(dir.path()).is_empty());
    let r = hysfit(dir.path(), &["reproduce", "--duration", "60", "--out", "/proc/forbidden/study"]);
    assert_eq!(r.code, 2, "{}", r.stderr);
    assert_eq!(r.stderr.lines().count(), 1, "{}", r.stderr);
}
