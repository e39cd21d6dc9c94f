//! Fuzzing the five readers (issue 10, point 17) with proptest: arbitrary
//! bytes, and structured mutations of a valid file (lines deleted,
//! duplicated or swapped, cells replaced by numbers and junk, bytes
//! inserted, the text cut short). Every input must give either a value or
//! an error whose message is one line starting with the file's name; a
//! panic, a multi-line message or a nameless one is a failure.
//!
//! The suite runs a fixed slice: [`SLICE_CASES`] cases per target and kind
//! from a fixed seed. The long run (`tests/fuzz.sh`, 20 minutes over the
//! five targets) sets `FUZZ_SECONDS` (per target) and `FUZZ_SEED`, and
//! prints the count of cases and failures of each target.
//!
//! Run in release: `cargo test --release --test fuzz_readers`.

use hysfit::io::config::Config;
use hysfit::io::elements::parse_element;
use hysfit::io::record_csv::{parse_record_csv, RecordUnits};
use hysfit::io::response_csv::parse_response_csv;
use hysfit::io::track_csv::parse_profile_csv;
use proptest::prelude::*;
use proptest::test_runner::{Config as PtConfig, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::time::{Duration, Instant};

/// Cases per target and kind (bytes, mutations) in the suite's slice.
const SLICE_CASES: u32 = 150;

/// A reader under test: its name, the origin it is given, a valid input,
/// and the call (Ok or the error's message).
struct Target {
    name: &'static str,
    origin: &'static str,
    valid: String,
    read: fn(&str, &str) -> Result<(), String>,
}

fn record(text: &str, origin: &str) -> Result<(), String> {
    parse_record_csv(text, origin, None, &RecordUnits::default()).map(|_| ()).map_err(|e| e.to_string())
}
fn response(text: &str, origin: &str) -> Result<(), String> {
    parse_response_csv(text, origin, None).map(|_| ()).map_err(|e| e.to_string())
}
fn track(text: &str, origin: &str) -> Result<(), String> {
    parse_profile_csv(text, origin).map(|_| ()).map_err(|e| e.to_string())
}
fn element(text: &str, origin: &str) -> Result<(), String> {
    parse_element(text, origin).map(|_| ()).map_err(|e| e.to_string())
}
fn config(text: &str, origin: &str) -> Result<(), String> {
    Config::parse(text, origin).map(|_| ()).map_err(|e| e.to_string())
}

fn targets() -> Vec<Target> {
    let root = env!("CARGO_MANIFEST_DIR");
    let rec: String = std::fs::read_to_string(format!("{root}/datasets/synth_bw_cycles.csv"))
        .unwrap()
        .lines()
        .take(120)
        .map(|l| format!("{l}\n"))
        .collect();
    let mut resp = String::from("time_s,y_C_m,theta_C_rad,F_7_N\n");
    for i in 0..60 {
        let t = i as f64 * 0.01;
        resp.push_str(&format!("{t},{},{},{}\n", (3.0 * t).sin() * 1e-3, (2.0 * t).cos() * 1e-4, (5.0 * t).cos() * 100.0));
    }
    let mut trk = String::from("# a measured track\ndistance_m,left_m,right_m\n");
    for i in 0..40 {
        let s = i as f64 * 0.25;
        trk.push_str(&format!("{s},{},{}\n", (0.7 * s).sin() * 1e-3, (0.4 * s).cos() * 1e-3));
    }
    let bw = "model = \"bw\"\nk = 2.0e5\nb = 0.0\nalpha = 0.1\nn = 1.0\nbeta = 150.0\ngamma = 50.0\nA = 1.0\n".to_string();
    let cfg = std::fs::read_to_string(format!("{root}/configs/paper.toml")).unwrap();
    vec![
        Target { name: "record CSV", origin: "rec.csv", valid: rec, read: record },
        Target { name: "response CSV", origin: "resp.csv", valid: resp, read: response },
        Target { name: "track CSV", origin: "track.csv", valid: trk, read: track },
        Target { name: "element TOML", origin: "el.toml", valid: bw, read: element },
        Target { name: "config TOML", origin: "cfg.toml", valid: cfg, read: config },
    ]
}

/// One edit of a text: what, where (a fraction of the text), with what.
#[derive(Debug, Clone)]
enum Edit {
    DeleteLine(f64),
    DuplicateLine(f64),
    SwapLines(f64, f64),
    ReplaceCell(f64, usize, String),
    Insert(f64, String),
    Truncate(f64),
}

/// Cell and insert payloads: numbers at the edges of f64, signs, units,
/// separators, quotes, TOML syntax, and random junk.
fn payload() -> impl Strategy<Value = String> {
    prop_oneof![
        Just(String::new()),
        any::<f64>().prop_map(|x| format!("{x:e}")),
        prop::sample::select(vec![
            "nan", "inf", "-inf", "1e308", "-1e308", "1e-320", "0", "-0", "1e999", "0x10", "1,5", "\"", "'", "[", "]", "=",
            "[[x]]", "k = ", "#", ",", ";", "\t", "\r", "\u{feff}", "µ", "1mm", "NaN", "--", "true",
        ])
        .prop_map(str::to_string),
        "[ -~]{0,16}",
        "\\PC{0,8}",
    ]
}

fn edit() -> impl Strategy<Value = Edit> {
    let at = 0.0..1.0f64;
    prop_oneof![
        at.clone().prop_map(Edit::DeleteLine),
        at.clone().prop_map(Edit::DuplicateLine),
        (at.clone(), at.clone()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        (at.clone(), 0..6usize, payload()).prop_map(|(a, c, p)| Edit::ReplaceCell(a, c, p)),
        (at.clone(), payload()).prop_map(|(a, p)| Edit::Insert(a, p)),
        at.prop_map(Edit::Truncate),
    ]
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut lines: Vec<String> = text.lines().map(str::to_string).collect();
    let pick = |lines: &Vec<String>, f: f64| ((f * lines.len() as f64) as usize).min(lines.len().saturating_sub(1));
    for e in edits {
        if lines.is_empty() {
            break;
        }
        match e {
            Edit::DeleteLine(f) => {
                let i = pick(&lines, *f);
                lines.remove(i);
            }
            Edit::DuplicateLine(f) => {
                let i = pick(&lines, *f);
                let l = lines[i].clone();
                lines.insert(i, l);
            }
            Edit::SwapLines(a, b) => {
                let (i, j) = (pick(&lines, *a), pick(&lines, *b));
                lines.swap(i, j);
            }
            Edit::ReplaceCell(f, c, p) => {
                let i = pick(&lines, *f);
                let sep = if lines[i].contains(',') { ',' } else { '=' };
                let mut cells: Vec<String> = lines[i].split(sep).map(str::to_string).collect();
                let c = c % cells.len();
                cells[c] = p.clone();
                lines[i] = cells.join(&sep.to_string());
            }
            Edit::Insert(f, p) => {
                let i = pick(&lines, *f);
                let l = &mut lines[i];
                let at = (l.len() as f64 * f.fract()) as usize;
                let at = (0..=at.min(l.len())).rev().find(|&k| l.is_char_boundary(k)).unwrap_or(0);
                l.insert_str(at, p);
            }
            Edit::Truncate(f) => {
                let i = pick(&lines, *f).max(1);
                lines.truncate(i);
            }
        }
    }
    lines.join("\n") + "\n"
}

/// The property: a value, or a one-line error naming the file.
fn check(t: &Target, text: &str) -> Result<(), TestCaseError> {
    match (t.read)(text, t.origin) {
        Ok(()) => Ok(()),
        Err(m) => {
            prop_assert!(!m.contains('\n'), "{}: a multi-line message: {m:?}", t.name);
            prop_assert!(m.starts_with(t.origin), "{}: the message does not name the file: {m:?}", t.name);
            Ok(())
        }
    }
}

/// Cases per runner: a long run is a sequence of runners (alternating
/// bytes and mutations, each with its own key) until the deadline.
const CHUNK: u32 = 200;

/// Run one target for `cases` cases of each kind, or (with a deadline)
/// chunk after chunk until it passes; the number of cases run, and the
/// first failure (proptest's minimal failing input).
fn run(t: &Target, cases: u32, seed: u64, deadline: Option<Instant>) -> (u64, Option<String>) {
    let mut count = 0u64;
    for chunk in 0u64.. {
        let bytes = chunk % 2 == 0;
        let n = match deadline {
            Some(_) => CHUNK,
            None if chunk < 2 => cases,
            None => break,
        };
        if deadline.is_some_and(|d| Instant::now() >= d) {
            break;
        }
        let mut key = [0u8; 32];
        key[..8].copy_from_slice(&seed.to_le_bytes());
        key[8..16].copy_from_slice(&(t.name.len() as u64).to_le_bytes());
        key[16..24].copy_from_slice(&chunk.to_le_bytes());
        let cfg = PtConfig { cases: n, failure_persistence: None, max_shrink_iters: 256, ..PtConfig::default() };
        let mut r = TestRunner::new_with_rng(cfg, TestRng::from_seed(RngAlgorithm::ChaCha, &key));
        let res = if bytes {
            r.run(&prop::collection::vec(any::<u8>(), 0..1024), |b| check(t, &String::from_utf8_lossy(&b))).map_err(|e| e.to_string())
        } else {
            r.run(&prop::collection::vec(edit(), 1..6), |edits| check(t, &apply(&t.valid, &edits))).map_err(|e| e.to_string())
        };
        count += n as u64;
        if let Err(e) = res {
            return (count, Some(format!("{}: {}: {e}", t.name, if bytes { "bytes" } else { "mutations" })));
        }
    }
    (count, None)
}

#[test]
fn the_valid_inputs_are_read() {
    for t in targets() {
        (t.read)(&t.valid, t.origin).unwrap_or_else(|e| panic!("{}: {e}", t.name));
    }
}

#[test]
fn no_reader_panics_or_misreports_on_bad_input() {
    let seed: u64 = std::env::var("FUZZ_SEED").ok().and_then(|s| s.parse().ok()).unwrap_or(1);
    let seconds: Option<u64> = std::env::var("FUZZ_SECONDS").ok().and_then(|s| s.parse().ok());
    let only = std::env::var("FUZZ_TARGET").ok();
    let mut failures = Vec::new();
    for t in targets().iter().filter(|t| only.as_deref().is_none_or(|o| t.name.starts_with(o))) {
        let t0 = Instant::now();
        let deadline = seconds.map(|s| t0 + Duration::from_secs(s));
        let cases = SLICE_CASES;
        let (n, failure) = run(t, cases, seed, deadline);
        println!("fuzz {}: {n} cases in {:.1} s, {} failure(s)", t.name, t0.elapsed().as_secs_f64(), failure.is_some() as u8);
        failures.extend(failure);
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}
