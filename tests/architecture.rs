//! The layers of the crate, read from its own source: which top-level
//! module uses which (`use crate::…`, `hysfit::…`, paths in code; doc
//! comments and unit tests left out), and the rules the README's
//! architecture section states:
//!
//! * no module uses one of a layer above its own, and the top-level modules
//!   form no cycle (so the library never uses `cli`, and the laws and
//!   numerics use nothing of the vehicle, the searches or the files);
//! * no subcommand file of `src/cli` uses another one (shared pieces live
//!   in `cli/mod.rs`, `cli/units.rs` or the library);
//! * only `src/io`, `src/cli` and `src/main.rs` touch files.
//!
//! `cargo test --release --test architecture -- --nocapture` prints the
//! table the README shows.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Layers, bottom first: a module may use its own layer and those below.
const LAYERS: [(&str, &[&str]); 5] = [
    ("base", &["error", "limits", "hermite"]),
    ("laws and numerics", &["hysteresis", "ode", "fit", "signal"]),
    ("domain", &["track", "vehicle", "calibrate", "oscillator", "identify"]),
    ("pipelines and formats", &["study", "io", "plot", "report"]),
    ("binary", &["cli", "main"]),
];

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

/// The code of a file without comments and without its unit tests.
fn code_of(text: &str) -> String {
    let body = text.split("#[cfg(test)]").next().unwrap_or("");
    body.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Top-level module of a path under src/ (`identify/force.rs` → identify).
fn module_of(rel: &Path) -> String {
    let first = rel.components().next().unwrap().as_os_str().to_string_lossy().to_string();
    first.trim_end_matches(".rs").to_string()
}

/// Top-level modules named after `crate::` or `hysfit::` in `code`.
fn uses(code: &str) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for prefix in ["crate::", "hysfit::"] {
        for (i, _) in code.match_indices(prefix) {
            let before = code[..i].chars().last();
            if before.is_some_and(|c| c.is_alphanumeric() || c == '_') {
                continue;
            }
            let rest = &code[i + prefix.len()..];
            let name: String = rest.chars().take_while(|c| c.is_alphanumeric() || *c == '_').collect();
            if name.chars().next().is_some_and(|c| c.is_lowercase()) {
                out.insert(name);
            }
        }
    }
    out
}

struct Source {
    rel: PathBuf,
    module: String,
    code: String,
}

/// Every source file but the crate root (which only declares the modules).
fn sources() -> Vec<Source> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    files
        .into_iter()
        .filter(|p| !p.ends_with("lib.rs"))
        .map(|p| {
            let rel = p.strip_prefix(&src).unwrap().to_path_buf();
            let code = code_of(&std::fs::read_to_string(&p).unwrap());
            Source { module: module_of(&rel), rel, code }
        })
        .collect()
}

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|(_, ms)| ms.contains(&module))
}

/// module → the top-level modules it uses.
fn graph(sources: &[Source]) -> BTreeMap<String, BTreeSet<String>> {
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for s in sources {
        let used = uses(&s.code).into_iter().filter(|m| *m != s.module && layer_of(m).is_some());
        g.entry(s.module.clone()).or_default().extend(used);
    }
    g
}

#[test]
fn every_module_has_a_layer() {
    for s in sources() {
        assert!(layer_of(&s.module).is_some(), "{}: module `{}` is in no layer of LAYERS", s.rel.display(), s.module);
    }
}

#[test]
fn layers_point_down_and_print_the_table() {
    let srcs = sources();
    let g = graph(&srcs);
    println!("| layer | module | uses |\n|---|---|---|");
    for (name, modules) in LAYERS.iter().rev() {
        for m in *modules {
            let used: Vec<&str> = g.get(*m).map(|u| u.iter().map(|s| s.as_str()).collect()).unwrap_or_default();
            println!("| {name} | `{m}` | {} |", used.iter().map(|u| format!("`{u}`")).collect::<Vec<_>>().join(", "));
        }
    }
    let mut wrong = Vec::new();
    for (m, used) in &g {
        let lm = layer_of(m).unwrap();
        for u in used {
            let lu = layer_of(u).unwrap();
            if lu > lm {
                wrong.push(format!("{m} ({}) uses {u} ({})", LAYERS[lm].0, LAYERS[lu].0));
            }
            if g.get(u).is_some_and(|back| back.contains(m)) {
                wrong.push(format!("{m} and {u} use each other"));
            }
        }
    }
    assert!(wrong.is_empty(), "imports that point up or go round:\n{}", wrong.join("\n"));
}

#[test]
fn no_cli_file_uses_another() {
    let srcs = sources();
    // the shared modules of the CLI, which every subcommand may use
    let shared = ["mod.rs", "units.rs"];
    let siblings: Vec<String> = srcs
        .iter()
        .filter(|s| s.module == "cli" && s.rel.file_name().is_some_and(|f| !shared.iter().any(|x| f == *x)))
        .map(|s| s.rel.file_stem().unwrap().to_string_lossy().to_string())
        .collect();
    let mut wrong = Vec::new();
    for s in srcs.iter().filter(|s| s.module == "cli") {
        let me = s.rel.file_stem().unwrap().to_string_lossy().to_string();
        for sib in siblings.iter().filter(|x| **x != me) {
            for pat in [format!("super::{sib}::"), format!("crate::cli::{sib}"), format!("cli::{sib}::")] {
                if s.rel.file_name().is_some_and(|f| f == "mod.rs") && pat.starts_with("super") {
                    continue;
                }
                if s.code.contains(&pat) {
                    wrong.push(format!("{} uses {pat}", s.rel.display()));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "CLI files calling into each other:\n{}", wrong.join("\n"));
}

#[test]
fn only_io_and_cli_touch_files() {
    let mut wrong = Vec::new();
    for s in sources() {
        if matches!(s.module.as_str(), "io" | "cli" | "main") {
            continue;
        }
        for pat in ["std::fs", "File::", "OpenOptions", "read_to_string(", "create_dir"] {
            if s.code.contains(pat) {
                wrong.push(format!("{} contains {pat}", s.rel.display()));
            }
        }
    }
    assert!(wrong.is_empty(), "file access outside io and cli:\n{}", wrong.join("\n"));
}

#[test]
fn the_scanner_sees_what_it_should() {
    // the checks above are only as good as the scanner: it must find a use
    // in code, and not one in a comment, a longer identifier or a test
    let code = code_of("use crate::fit::lm;\n// crate::cli::x\nlet a = mycrate::vehicle::X;\n#[cfg(test)]\nuse crate::io;");
    assert_eq!(uses(&code).into_iter().collect::<Vec<_>>(), ["fit"]);
    assert_eq!(module_of(Path::new("identify/force.rs")), "identify");
    assert_eq!(module_of(Path::new("study.rs")), "study");
}
