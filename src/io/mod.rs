//! Files in and out: the only module (with [`crate::plot`]) that touches the
//! file system. Readers turn text into validated library types and report
//! bad input as one line naming the file, the line or field, the value and
//! what is allowed; writers write to a temporary file beside the target and
//! rename it, so a failed run never leaves half a file.

pub mod config;
pub mod elements;
pub mod record_csv;
pub mod response_csv;
pub mod track_csv;

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Read a whole text file.
pub fn read_text(path: &Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|err| Error::Io { path: path.display().to_string(), err })
}

/// Write `bytes` to `path` atomically (temporary file in the same folder,
/// then rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut w = AtomicWriter::create(path)?;
    w.write(bytes)?;
    w.commit()
}

/// The folder a file path lives in (`.` for a bare name).
fn folder_of(path: &Path) -> std::path::PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    }
}

/// A file written through a temporary sibling and renamed into place on
/// [`AtomicWriter::commit`]; dropped without commit, it leaves nothing.
pub struct AtomicWriter {
    tmp: std::path::PathBuf,
    path: std::path::PathBuf,
    out: Option<std::io::BufWriter<std::fs::File>>,
}

impl AtomicWriter {
    /// Start writing `path`.
    pub fn create(path: &Path) -> Result<Self> {
        let dir = folder_of(path);
        let name = path.file_name().ok_or_else(|| Error::Input(format!("{}: not a file name", path.display())))?;
        let tmp = dir.join(format!(".{}.tmp{}", name.to_string_lossy(), std::process::id()));
        let f = std::fs::File::create(&tmp).map_err(|err| Error::Io { path: path.display().to_string(), err })?;
        Ok(AtomicWriter { tmp, path: path.to_path_buf(), out: Some(std::io::BufWriter::with_capacity(1 << 20, f)) })
    }

    /// Append bytes.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        let out = self.out.as_mut().expect("not committed yet");
        out.write_all(bytes).map_err(|err| Error::Io { path: self.path.display().to_string(), err })
    }

    /// Flush and rename into place.
    pub fn commit(mut self) -> Result<()> {
        let out = self.out.take().expect("not committed yet");
        let io_err = |err| Error::Io { path: self.path.display().to_string(), err };
        let f = out.into_inner().map_err(|e| io_err(e.into_error()))?;
        f.sync_all().map_err(io_err)?;
        std::fs::rename(&self.tmp, &self.path).map_err(io_err)
    }
}

impl Drop for AtomicWriter {
    fn drop(&mut self) {
        if self.out.is_some() {
            self.out = None;
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Create a folder (and parents) for outputs; the error names it.
pub fn create_dir(path: &Path) -> Result<()> {
    std::fs::create_dir_all(path).map_err(|err| Error::Io { path: path.display().to_string(), err })
}

/// Check that `path` can be created (its folder exists and is writable),
/// before a long computation, without leaving anything behind.
pub fn check_writable(path: &Path) -> Result<()> {
    let dir = folder_of(path);
    let probe = dir.join(format!(".hysfit-probe{}", std::process::id()));
    match std::fs::File::create(&probe) {
        Ok(_) => {
            let _ = std::fs::remove_file(&probe);
            if path.is_dir() {
                return Err(Error::Input(format!("{}: is a folder, expected a file name", path.display())));
            }
            Ok(())
        }
        Err(err) => Err(Error::Io { path: path.display().to_string(), err }),
    }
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
