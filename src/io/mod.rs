//! Files in and out: the only module (with [`crate::plot`]) that touches the
//! file system. Readers turn text into validated library types and report
//! bad input as one line naming the file, the line or field, the value and
//! what is allowed; writers ([`output`]) write a regular file through a
//! temporary file beside it and rename it, so a failed or interrupted run
//! never leaves half a file, and write `-`, FIFOs and devices directly.

pub mod accel_csv;
pub mod config;
pub mod cycles_csv;
pub mod elements;
pub mod mat;
pub mod oscillator_csv;
pub mod output;
pub mod record_csv;
pub mod response_csv;
pub mod ride_csv;
pub mod system;
pub mod track_csv;

use crate::error::{Error, Result};
use std::path::Path;

/// Read a whole text file.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|err| Error::Io { path: path.display().to_string(), err })
}

pub use output::{refuse_clobber, remove_live_temps, write_output, OutputFile};

/// Create a folder (and parents) for outputs; the error names it.
pub fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|err| Error::Io { path: path.display().to_string(), err })
}

/// Check that the output `path` can be written (resolved as
/// [`output::resolve`] does: a regular file's folder exists and is
/// writable; a device or FIFO opens for writing; `-` always), before a
/// long computation, without leaving anything behind.
pub fn check_writable(path: &Path) -> Result<()> {
    let io = |err| Error::Io { path: path.display().to_string(), err };
    match output::resolve(path)? {
        output::Target::Stdout | output::Target::Direct(_) => Ok(()),
        output::Target::Regular(target) => {
            let dir = output::folder_of(&target);
            let probe = dir.join(format!(".hysfit-probe{}", std::process::id()));
            std::fs::File::create(&probe).map_err(io)?;
            let _ = std::fs::remove_file(&probe);
            Ok(())
        }
    }
}

/// A cell or name from a file, for a message: control characters escaped
/// (a quoted CSV cell may hold a newline), at most 40 characters.
pub(crate) fn shown(s: &str) -> String {
    let esc = one_line(s);
    if esc.chars().count() > 40 {
        esc.chars().take(39).collect::<String>() + "…"
    } else {
        esc
    }
}

/// A message on one line: control characters escaped.
pub(crate) fn one_line(msg: &str) -> String {
    msg.chars().flat_map(|c| if c.is_control() { c.escape_default().collect::<Vec<_>>() } else { vec![c] }).collect()
}

/// A header for a message: its first 12 names, each [`shown`].
pub(crate) fn shown_header(h: &[String]) -> String {
    let mut v: Vec<String> = h.iter().take(12).map(|c| shown(c)).collect();
    if h.len() > 12 {
        v.push(format!("… ({} columns)", h.len()));
    }
    v.join(",")
}

/// One-line message of a TOML error: `file: line N: message`.
pub(crate) fn toml_error(origin: &str, text: &str, e: &toml::de::Error) -> Error {
    let msg = e.message().trim().replace('\n', " ");
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            Error::Input(format!("{origin}: line {line}: {msg}"))
        }
        None => Error::Input(format!("{origin}: {msg}")),
    }
}
