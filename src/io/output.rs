//! Where an output goes, and how it is written so that a failed or
//! interrupted run never destroys or half-writes a file.
//!
//! An output path is resolved first ([`resolve`]):
//!
//! | path | written |
//! |---|---|
//! | `-`, `/dev/stdout`, `/dev/fd/1` | to standard output, directly |
//! | a link under `/proc` (`/proc/self/fd/N`) | opened and written directly, not followed |
//! | a symlink | its final target, resolved (relative links from their own folder) |
//! | a FIFO, a character or block device, a socket | directly (opened for writing, never replaced) |
//! | a regular file, or nothing yet | to a temporary file beside the target, then renamed over it; an existing target's permissions are kept |
//! | a folder | refused |
//!
//! The temporary file is `.{name}.hysfit-{pid}.tmp` in the target's folder.
//! It is removed when the writer is dropped without [`OutputFile::commit`],
//! and on SIGINT/SIGTERM by [`remove_live_temps`], which the binary's signal
//! handler calls. A run killed harder (SIGKILL, power loss) leaves one
//! behind: the next output written into that folder removes every such
//! file whose process is gone ([`sweep_stale_temps`]).
//!
//! [`refuse_clobber`] refuses an output that is one of the run's inputs
//! (the same file by device and inode, so `./a.csv`, `a.csv`, a symlink and
//! a hard link all count), or two outputs that are one file.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// Where one output goes.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Target {
    /// Standard output (`-`).
    Stdout,
    /// A FIFO, device or socket, written in place.
    Direct(PathBuf),
    /// A regular file (existing or not), written through a temporary file
    /// and renamed; the path is the symlinks' final target.
    Regular(PathBuf),
}

/// Whether `path` names standard output: `-`, `/dev/stdout`, `/dev/fd/1`
/// or `/proc/self/fd/1`.
pub fn is_stdout(path: &Path) -> bool {
    path.as_os_str() == "-" || ["/dev/stdout", "/dev/fd/1", "/proc/self/fd/1"].iter().any(|s| path == Path::new(s))
}

/// Symlinks followed before a loop is assumed (as the kernel's `ELOOP`).
const MAX_LINKS: usize = 40;

/// Resolve an output path (module docs). Errors for a folder, a symlink
/// loop, or a path without a file name.
pub fn resolve(path: &Path) -> Result<Target> {
    // the process's own standard output, however it is named: written
    // through the handle (opening /proc/self/fd/1 again would start at
    // offset 0 of a file opened for appending, and a pipe has no path)
    if is_stdout(path) {
        return Ok(Target::Stdout);
    }
    let shown = path.display().to_string();
    let mut p = path.to_path_buf();
    for _ in 0..=MAX_LINKS {
        let meta = match std::fs::symlink_metadata(&p) {
            Ok(m) => m,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return regular(p, &shown),
            Err(err) => return Err(Error::Io { path: shown, err }),
        };
        let ft = meta.file_type();
        if ft.is_symlink() && p.starts_with("/proc") {
            // a kernel "magic" link (/proc/PID/fd/N): its target may be a
            // pipe or socket without a path; it is opened, not followed
            return Ok(Target::Direct(p));
        }
        if ft.is_symlink() {
            let link = std::fs::read_link(&p).map_err(|err| Error::Io { path: shown.clone(), err })?;
            p = if link.is_absolute() { link } else { folder_of(&p).join(link) };
            continue;
        }
        if ft.is_dir() {
            return Err(Error::Input(format!("{shown}: is a folder, expected a file name (or - for standard output)")));
        }
        return if ft.is_file() { regular(p, &shown) } else { Ok(Target::Direct(p)) };
    }
    Err(Error::Input(format!("{shown}: more than {MAX_LINKS} symlinks in a row (a loop?)")))
}

fn regular(p: PathBuf, shown: &str) -> Result<Target> {
    if p.file_name().is_none() {
        return Err(Error::Input(format!("{shown}: not a file name")));
    }
    Ok(Target::Regular(p))
}

/// The folder a file path lives in (`.` for a bare name).
pub(crate) fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    }
}

/// Temporary files being written by this process (removed on a signal).
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Remove every temporary file this process is writing. For the binary's
/// SIGINT/SIGTERM handler; safe to call at any time (a writer whose file
/// is gone fails its commit).
pub fn remove_live_temps() {
    for p in live().drain(..) {
        let _ = std::fs::remove_file(p);
    }
}

const TMP_MARK: &str = ".hysfit-";
const TMP_END: &str = ".tmp";

/// The temporary sibling of a regular target for process `pid`.
fn temp_path(target: &Path, pid: u32) -> PathBuf {
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    folder_of(target).join(format!(".{name}{TMP_MARK}{pid}{TMP_END}"))
}

/// The process id in a temporary file name of ours, if it is one.
fn temp_pid(name: &str) -> Option<u32> {
    let rest = name.strip_prefix('.')?.strip_suffix(TMP_END)?;
    let at = rest.rfind(TMP_MARK)?;
    rest[at + TMP_MARK.len()..].parse().ok()
}

/// Whether process `pid` is still running. On Linux by `/proc`; elsewhere
/// every process is assumed alive (nothing is swept).
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// Remove the temporary files of ours in `dir` whose writing process is
/// gone (a run killed before it could clean up); the number removed.
/// Errors reading the folder are ignored: sweeping is a courtesy.
pub fn sweep_stale_temps(dir: &Path) -> usize {
    let Ok(entries) = std::fs::read_dir(dir) else { return 0 };
    let own = std::process::id();
    let mut removed = 0;
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = temp_pid(&name.to_string_lossy()) else { continue };
        if pid != own && !alive(pid) && e.file_type().is_ok_and(|t| t.is_file()) && std::fs::remove_file(e.path()).is_ok()
        {
            removed += 1;
        }
    }
    removed
}

enum Sink {
    Temp { tmp: PathBuf, target: PathBuf, keep: Option<std::fs::Permissions> },
    Direct,
    Stdout,
}

/// One output being written (module docs); dropped without
/// [`commit`](Self::commit), it leaves the target as it was.
pub struct OutputFile {
    shown: String,
    sink: Sink,
    out: Option<Box<dyn Write>>,
}

impl OutputFile {
    /// Start writing the output named `path` (resolved by [`resolve`]).
    pub fn create(path: &Path) -> Result<Self> {
        let shown = path.display().to_string();
        let io = |err| Error::Io { path: shown.clone(), err };
        let (sink, out): (Sink, Box<dyn Write>) = match resolve(path)? {
            Target::Stdout => (Sink::Stdout, Box::new(std::io::stdout().lock())),
            Target::Direct(p) => {
                let f = std::fs::OpenOptions::new().write(true).open(&p).map_err(io)?;
                (Sink::Direct, Box::new(std::io::BufWriter::with_capacity(1 << 16, f)))
            }
            Target::Regular(target) => {
                sweep_stale_temps(&folder_of(&target));
                let keep = std::fs::metadata(&target).ok().map(|m| m.permissions());
                let tmp = temp_path(&target, std::process::id());
                live().push(tmp.clone());
                let f = match std::fs::File::create(&tmp) {
                    Ok(f) => f,
                    Err(err) => {
                        live().retain(|p| p != &tmp);
                        return Err(io(err));
                    }
                };
                (Sink::Temp { tmp, target, keep }, Box::new(std::io::BufWriter::with_capacity(1 << 20, f)))
            }
        };
        Ok(OutputFile { shown, sink, out: Some(out) })
    }

    /// Append bytes.
    pub fn write(&mut self, bytes: &[u8]) -> Result<()> {
        let out = self.out.as_mut().expect("not committed yet");
        out.write_all(bytes).map_err(|err| Error::Io { path: self.shown.clone(), err })
    }

    /// Flush; a regular target is synced and renamed into place with the
    /// permissions it had.
    pub fn commit(mut self) -> Result<()> {
        let mut out = self.out.take().expect("not committed yet");
        let io = |err| Error::Io { path: self.shown.clone(), err };
        out.flush().map_err(io)?;
        drop(out);
        if let Sink::Temp { tmp, target, keep } = &self.sink {
            let done = (|| {
                std::fs::File::open(tmp)?.sync_all()?;
                if let Some(perm) = keep {
                    std::fs::set_permissions(tmp, perm.clone())?;
                }
                std::fs::rename(tmp, target)
            })();
            live().retain(|p| p != tmp);
            if let Err(err) = done {
                let _ = std::fs::remove_file(tmp);
                return Err(io(err));
            }
        }
        Ok(())
    }
}

impl Drop for OutputFile {
    fn drop(&mut self) {
        if self.out.take().is_some() {
            if let Sink::Temp { tmp, .. } = &self.sink {
                let _ = std::fs::remove_file(tmp);
                live().retain(|p| p != tmp);
            }
        }
    }
}

/// Write `bytes` to the output named `path` ([`OutputFile`]).
pub fn write_output(path: &Path, bytes: &[u8]) -> Result<()> {
    let mut w = OutputFile::create(path)?;
    w.write(bytes)?;
    w.commit()
}

/// Whether two paths name one existing file (same device and inode).
pub fn same_file(a: &Path, b: &Path) -> bool {
    match (std::fs::metadata(a), std::fs::metadata(b)) {
        (Ok(x), Ok(y)) => {
            #[cfg(unix)]
            {
                use std::os::unix::fs::MetadataExt;
                x.dev() == y.dev() && x.ino() == y.ino()
            }
            #[cfg(not(unix))]
            {
                let _ = (x, y);
                matches!((std::fs::canonicalize(a), std::fs::canonicalize(b)), (Ok(p), Ok(q)) if p == q)
            }
        }
        _ => false,
    }
}

/// Refuse (input error) an output that is also an input, or two outputs
/// that are one file; `-` (standard output) may be named once. Each entry
/// is (flag or argument name, path). Outputs that do not exist yet are
/// compared by their resolved path.
pub fn refuse_clobber(inputs: &[(&str, &Path)], outputs: &[(&str, &Path)]) -> Result<()> {
    for (i, (of, op)) in outputs.iter().enumerate() {
        if is_stdout(op) {
            if let Some((f2, _)) = outputs[..i].iter().find(|(_, p)| is_stdout(p)) {
                return Err(Error::Input(format!("{of} - and {f2} -: only one output can go to standard output")));
            }
            continue;
        }
        for (inf, ip) in inputs {
            if same_file(op, ip) {
                return Err(Error::Input(format!(
                    "{of} {}: is the same file as the input {inf} {}; writing it would destroy the input, choose another file",
                    op.display(),
                    ip.display()
                )));
            }
        }
        for (f2, p2) in &outputs[..i] {
            if !is_stdout(p2) && (same_file(op, p2) || resolved_eq(op, p2)) {
                return Err(Error::Input(format!(
                    "{of} {} and {f2} {}: two outputs name one file",
                    op.display(),
                    p2.display()
                )));
            }
        }
    }
    Ok(())
}

/// Whether two output paths resolve to the same path (for targets that do
/// not exist yet: the folder canonicalised, the name compared).
fn resolved_eq(a: &Path, b: &Path) -> bool {
    let canon = |p: &Path| -> Option<PathBuf> {
        let t = match resolve(p).ok()? {
            Target::Regular(t) | Target::Direct(t) => t,
            Target::Stdout => return None,
        };
        Some(std::fs::canonicalize(folder_of(&t)).ok()?.join(t.file_name()?))
    };
    matches!((canon(a), canon(b)), (Some(x), Some(y)) if x == y)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The live list is one per process: tests that write take turns.
    static SERIAL: Mutex<()> = Mutex::new(());
    fn serial() -> std::sync::MutexGuard<'static, ()> {
        SERIAL.lock().unwrap_or_else(|e| e.into_inner())
    }

    #[test]
    fn temp_names_round_trip_and_others_are_not_ours() {
        let t = temp_path(Path::new("out/a.csv"), 4242);
        assert_eq!(t, Path::new("out/.a.csv.hysfit-4242.tmp"));
        assert_eq!(temp_pid(".a.csv.hysfit-4242.tmp"), Some(4242));
        assert_eq!(temp_pid("a.csv.hysfit-4242.tmp"), None);
        assert_eq!(temp_pid(".a.csv.tmp4242"), None);
        assert_eq!(temp_pid(".a.hysfit-x.tmp"), None);
    }

    #[test]
    fn regular_targets_are_replaced_with_their_permissions_kept() {
        let _s = serial();
        use std::os::unix::fs::PermissionsExt;
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.csv");
        std::fs::write(&p, "old").unwrap();
        std::fs::set_permissions(&p, std::fs::Permissions::from_mode(0o640)).unwrap();
        write_output(&p, b"new").unwrap();
        assert_eq!(std::fs::read(&p).unwrap(), b"new");
        assert_eq!(std::fs::metadata(&p).unwrap().permissions().mode() & 0o777, 0o640);
        // nothing else left in the folder
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
    }

    #[test]
    fn a_symlink_is_followed_and_stays_a_symlink() {
        let _s = serial();
        let d = tempfile::tempdir().unwrap();
        std::fs::create_dir(d.path().join("real")).unwrap();
        let target = d.path().join("real/t.csv");
        std::fs::write(&target, "old").unwrap();
        let link = d.path().join("link.csv");
        std::os::unix::fs::symlink("real/t.csv", &link).unwrap();
        assert_eq!(resolve(&link).unwrap(), Target::Regular(d.path().join("real/t.csv")));
        write_output(&link, b"new").unwrap();
        assert!(std::fs::symlink_metadata(&link).unwrap().file_type().is_symlink());
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        // a dangling link creates its target
        let dangling = d.path().join("d.csv");
        std::os::unix::fs::symlink("real/new.csv", &dangling).unwrap();
        write_output(&dangling, b"x").unwrap();
        assert_eq!(std::fs::read(d.path().join("real/new.csv")).unwrap(), b"x");
        // a loop is refused
        let (a, b) = (d.path().join("la"), d.path().join("lb"));
        std::os::unix::fs::symlink(&b, &a).unwrap();
        std::os::unix::fs::symlink(&a, &b).unwrap();
        assert!(resolve(&a).unwrap_err().to_string().contains("symlinks"));
    }

    #[test]
    fn devices_and_stdout_are_written_directly() {
        let _s = serial();
        assert_eq!(resolve(Path::new("-")).unwrap(), Target::Stdout);
        assert_eq!(resolve(Path::new("/dev/stdout")).unwrap(), Target::Stdout);
        if Path::new("/proc/self/fd/2").exists() {
            assert_eq!(resolve(Path::new("/proc/self/fd/2")).unwrap(), Target::Direct(PathBuf::from("/proc/self/fd/2")));
        }
        assert_eq!(resolve(Path::new("/dev/null")).unwrap(), Target::Direct(PathBuf::from("/dev/null")));
        write_output(Path::new("/dev/null"), b"x").unwrap();
        assert!(std::os::unix::fs::FileTypeExt::is_char_device(&std::fs::metadata("/dev/null").unwrap().file_type()));
        if Path::new("/dev/full").exists() {
            // the device's error is the writer's error, and /dev/full stays a device
            assert!(write_output(Path::new("/dev/full"), &[0u8; 1 << 17]).is_err());
            assert!(!std::fs::metadata("/dev/full").unwrap().is_file());
        }
        let d = tempfile::tempdir().unwrap();
        assert!(resolve(d.path()).unwrap_err().to_string().contains("is a folder"));
    }

    #[test]
    fn a_dropped_writer_leaves_the_target_and_no_temp() {
        let _s = serial();
        let d = tempfile::tempdir().unwrap();
        let p = d.path().join("a.csv");
        std::fs::write(&p, "old").unwrap();
        {
            let mut w = OutputFile::create(&p).unwrap();
            w.write(b"half").unwrap();
            assert_eq!(live().len(), 1);
        }
        assert!(live().is_empty());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
        // remove_live_temps removes what a writer has open
        let w = OutputFile::create(&p).unwrap();
        remove_live_temps();
        assert_eq!(std::fs::read_dir(d.path()).unwrap().count(), 1);
        assert!(w.commit().is_err());
        assert_eq!(std::fs::read(&p).unwrap(), b"old");
    }

    #[test]
    fn stale_temps_of_dead_processes_are_swept() {
        let d = tempfile::tempdir().unwrap();
        // a pid above the kernel's maximum (2²²) is never alive
        let dead = temp_path(&d.path().join("ts.csv"), 4_999_999);
        let mine = temp_path(&d.path().join("ts.csv"), std::process::id());
        let other = d.path().join(".notes.tmp");
        for p in [&dead, &mine, &other] {
            std::fs::write(p, "x").unwrap();
        }
        assert_eq!(sweep_stale_temps(d.path()), 1);
        assert!(!dead.exists() && mine.exists() && other.exists());
    }

    #[test]
    fn an_output_that_is_an_input_is_refused_however_it_is_named() {
        let d = tempfile::tempdir().unwrap();
        let a = d.path().join("a.csv");
        std::fs::write(&a, "x").unwrap();
        let dotted = d.path().join(".").join("a.csv");
        let link = d.path().join("l.csv");
        std::os::unix::fs::symlink(&a, &link).unwrap();
        let hard = d.path().join("h.csv");
        std::fs::hard_link(&a, &hard).unwrap();
        for out in [&a, &dotted, &link, &hard] {
            let e = refuse_clobber(&[("RECORD", &a)], &[("--out", out)]).unwrap_err();
            assert!(e.is_input_error() && e.to_string().contains("same file as the input RECORD"), "{e}");
        }
        let fresh = d.path().join("new.csv");
        refuse_clobber(&[("RECORD", &a)], &[("--out", &fresh), ("--plot", Path::new("-"))]).unwrap();
        let e = refuse_clobber(&[], &[("--out", &fresh), ("--plot", &d.path().join("./new.csv"))]).unwrap_err();
        assert!(e.to_string().contains("two outputs name one file"), "{e}");
        let e = refuse_clobber(&[], &[("--out", Path::new("-")), ("--plot", Path::new("-"))]).unwrap_err();
        assert!(e.to_string().contains("only one output"), "{e}");
    }
}
