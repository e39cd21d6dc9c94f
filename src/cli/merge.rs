//! `hysfit merge`: combine the partial results of an ensemble's shards
//! (`simulate --realisations N --shard I/K --out DIR`) into the ensemble's
//! summary, reduced in realisation order, so that the merged
//! `ensemble.json` equals the single run's byte for byte.

use super::{say, Outcome};
use anyhow::Result;
use super::{ENSEMBLE_FILE, PARTIAL_FILE};
use hysfit::study::ensemble::{ensemble_document, merge, Partial};
use std::path::{Path, PathBuf};

/// Arguments of `hysfit merge`.
#[derive(Debug, clap::Args)]
#[command(after_help = "Example (three shards of 30 realisations, e.g. from a Slurm job array; docs/ensembles.md):\n  \
hysfit simulate --model all --realisations 30 --shard 1/3 --out part1\n  \
hysfit simulate --model all --realisations 30 --shard 2/3 --out part2\n  \
hysfit simulate --model all --realisations 30 --shard 3/3 --out part3\n  \
hysfit merge part1 part2 part3 --out merged")]
pub struct Args {
    /// The shards' output folders (each holding ensemble_partial.json), or
    /// the partial files themselves, in any order; together they must hold
    /// every realisation of one ensemble exactly once.
    #[arg(required = true, value_name = "DIR")]
    parts: Vec<PathBuf>,
    /// Folder for the merged ensemble.json (made if missing).
    #[arg(long, value_name = "DIR")]
    out: PathBuf,
    /// Print the merged ensemble.json on stdout instead of the tables.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<Outcome> {
    let files: Vec<PathBuf> = a.parts.iter().map(|p| if p.is_dir() { p.join(PARTIAL_FILE) } else { p.clone() }).collect();
    let inputs: Vec<(&str, Option<&Path>)> = files.iter().map(|f| ("DIR", Some(f.as_path()))).collect();
    super::check_output_dir(&inputs, "--out", &a.out, &|rel| rel == Path::new(ENSEMBLE_FILE))?;
    let mut parts = Vec::new();
    let mut names = Vec::new();
    for f in &files {
        let origin = f.display().to_string();
        parts.push(Partial::from_json(&hysfit::io::read_text(f)?, &origin)?);
        names.push(origin);
    }
    let (settings, summary) = merge(&parts, &names)?;
    let doc = serde_json::to_string_pretty(&ensemble_document(&settings, &summary))?;
    hysfit::io::create_dir(&a.out)?;
    let target = a.out.join(ENSEMBLE_FILE);
    hysfit::io::write_output(&target, doc.as_bytes())?;
    if a.json {
        println!("{doc}");
    } else {
        say!("merged {} partial results: {} realisations of {} vehicles → {}\n", parts.len(), summary.realisations(), summary.vehicles.len(), target.display());
        say!("{}", hysfit::study::ensemble::headline_tables(&summary).trim_end());
    }
    Ok(Outcome::Converged)
}
