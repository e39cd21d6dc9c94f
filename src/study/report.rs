//! The study's report as [`Block`]s: the configuration, the findings, and
//! every figure and table under the paper's section headings.

use super::findings::Finding;
use super::figures::law_figures;
use super::Study;
use crate::io::config::Config;
use crate::plot::Figure;
use crate::report::Block;

fn figure_block(f: &Figure) -> Block {
    Block::Figure { png: format!("figures/{}.png", f.stem), svg: format!("figures/{}.svg", f.stem), caption: f.caption.clone() }
}

fn finding_item(f: &Finding) -> String {
    format!("**{}** (finding {}): {}. {}.", if f.reproduced { "reproduced" } else { "not reproduced" }, f.number, f.claim, f.evidence)
}

/// The opening paragraph: the paper, and the configuration of this study.
fn preamble(cfg: &Config, study: &Study, seconds: f64) -> Block {
    let (duration, v_const) = (study.duration_s, study.constant_speed_mps);
    Block::Paragraph(format!(
        "Sága, Minárik, Vaško, Majko, *Implementation of Hysteretic Models into Mechanical Systems for the Purpose of Digital \
Twin Modelling to Support the Technical Diagnostics*, CMES 146(3), 2026, with hysfit {} on this configuration: ORE B176 {} \
track (seed {}, {} generator), the speed profile's ride ({}) and a constant {v_const} m/s ride, {duration} s each, five laws; \
calibration seed {}. Values the paper does not publish are assumptions of hysfit (see configs/paper.toml). The study took \
{seconds:.1} s before the report was written.",
        env!("CARGO_PKG_VERSION"),
        cfg.track.quality,
        cfg.track.seed,
        cfg.track.generator,
        cfg.speed().describe(duration),
        cfg.solver.seed
    ))
}

/// The report of `study` run on `cfg`, `seconds` (s) after it started:
/// figures as `figures/STEM.png` (and `.svg`), tables inline.
pub fn report_blocks(cfg: &Config, study: &Study, seconds: f64) -> Vec<Block> {
    let mut b = vec![Block::Heading(1, "The paper's study, reproduced by hysfit".into()), preamble(cfg, study, seconds)];
    b.push(Block::Heading(2, "Findings".into()));
    b.push(Block::Paragraph("Each finding of the paper (docs/model.md §6), and what hysfit finds with this configuration.".into()));
    match &study.ensemble {
        None => b.push(Block::List(study.findings.iter().map(finding_item).collect())),
        Some(e) => {
            b.push(Block::Paragraph(format!(
                "Over {n} track realisations: realisation r (r = 0 … {last}) rides the tracks of seed realisation_seed({seed}, r) \
(SplitMix64 of the config's track seed {seed}; seeds {seeds}); the calibration is the same for all. Each finding's margin is the \
scalar its verdict rests on, above {t} when the claim holds; it is summarised by its mean over the realisations, the 95 % \
Student-t interval of that mean and its spread. **reproduced** when the mean margin is above {t}, **significant** when the \
interval excludes {t}. The evidence and the time-series figures are realisation 0's.",
                n = e.realisations,
                last = e.realisations - 1,
                seed = e.track_seed,
                seeds = e.seeds.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", "),
                t = super::findings::MARGIN_THRESHOLD,
            )));
            let items = e
                .findings
                .iter()
                .zip(&study.findings)
                .map(|(f, r0)| {
                    format!(
                        "**{}**, **{}** (finding {}): {}. {}. Realisation 0: {}.",
                        if f.reproduced() { "reproduced" } else { "not reproduced" },
                        if f.significant() { "significant" } else { "not significant" },
                        f.number,
                        f.claim,
                        f.describe(),
                        r0.evidence
                    )
                })
                .collect();
            b.push(Block::List(items));
        }
    }
    let figs = |prefixes: &[&str]| -> Vec<Block> {
        prefixes.iter().flat_map(|p| study.figures.iter().filter(move |f| f.stem.starts_with(p)).map(figure_block)).collect()
    };
    let tables = |keep: &dyn Fn(&str) -> bool| -> Vec<Block> {
        study
            .tables
            .iter()
            .filter(|t| keep(&t.stem))
            .flat_map(|t| [Block::Heading(3, t.title.clone()), Block::Table { header: t.header.clone(), rows: t.rows.clone() }])
            .collect()
    };
    b.push(Block::Heading(2, "Calibration (paper §2.2)".into()));
    b.extend(figs(&["fig05"]));
    b.extend(tables(&|s| s == "calibration"));
    b.push(Block::Heading(2, "Ride and track (paper §3)".into()));
    b.extend(figs(&["fig07", "fig09", "fig10"]));
    b.push(Block::Heading(2, "Responses by law (paper §4)".into()));
    for r in &study.varying {
        b.push(Block::Heading(3, r.model.long_name().to_string()));
        let (fb, fl, ff) = law_figures(r.model);
        b.extend(figs(&[&format!("fig{fb}_"), &format!("fig{fl}_"), &format!("fig{ff}_")]));
    }
    b.push(Block::Heading(2, "Statistics (paper Tables 1–3, Figs. 26–28)".into()));
    b.extend(tables(&|s| s.starts_with("table") && s != "table4_dominant" && s != "table5_comfort"));
    b.extend(figs(&["fig26", "fig27", "fig28"]));
    b.push(Block::Heading(2, "Spectra and dominant frequencies (paper §5, Table 4, Figs. 29–32)".into()));
    b.extend(figs(&["fig29", "fig30", "fig31"]));
    b.extend(tables(&|s| s == "table4_dominant"));
    b.extend(figs(&["fig32"]));
    if study.tables.iter().any(|t| t.stem == "table5_comfort") {
        b.push(Block::Heading(2, "Ride comfort (hysfit, beyond the paper: Table 5, Fig. 33)".into()));
        b.extend(tables(&|s| s == "table5_comfort"));
        b.extend(figs(&["fig33"]));
    }
    b.push(Block::Heading(2, "Files".into()));
    let mut files: Vec<String> = study.figures.iter().map(|f| format!("figures/{0}.png, figures/{0}.svg", f.stem)).collect();
    files.extend(study.tables.iter().map(|t| format!("tables/{0}.csv, tables/{0}.md", t.stem)));
    b.push(Block::List(files));
    b
}
