//! Output: every file the toolkit writes (traces, CSV data, SVG figures, PRISM models) goes
//! through [`write_atomic`], so that a reader never sees a half-written file; long Monte Carlo
//! runs (`check`, `reproduce`) report their progress through [`Progress`] (the binary draws
//! bars, tests pass [`NoProgress`]). [`json`] writes the pretty JSON of `simulate --json` with its
//! per-agent arrays straight into the text.
use std::io::Write;
use std::path::{Path, PathBuf};

pub mod json;

/// How many symbolic links [`write_atomic`] follows before giving up (as the kernel's ELOOP).
const MAX_LINKS: usize = 40;

/// Write `contents` to `path` without ever leaving a half-written file or destroying a special
/// file:
///
/// - a regular file, or a path that does not exist yet, is written atomically: a temporary file
///   in the same directory, synced, then renamed over `path` (the temporary file is removed on
///   failure);
/// - a symbolic link is followed (up to 40 links) and its *target* is replaced atomically; the
///   link itself stays;
/// - an existing device node, FIFO or socket (`/dev/null`, `/dev/stdout`, a named pipe) is
///   written through, never replaced;
/// - a directory is refused.
///
/// # Errors
/// The system's error (with its message, e.g. "No space left on device") when the directory
/// is not writable, the disk is full, the reader of a pipe went away, or `path` has no file
/// name.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let target = resolve_links(path)?;
    match std::fs::metadata(&target) {
        Ok(m) if m.is_dir() => Err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            format!("{}: is a directory", path.display()),
        )),
        Ok(m) if !m.is_file() => write_through(&target, contents),
        _ => replace_file(&target, contents),
    }
}

/// `path` with its symbolic links followed (the final component only, repeatedly); a dangling
/// link resolves to the file it names.
fn resolve_links(path: &Path) -> std::io::Result<PathBuf> {
    let mut p = path.to_path_buf();
    for _ in 0..MAX_LINKS {
        match std::fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => {
                let next = std::fs::read_link(&p)?;
                p = if next.is_absolute() {
                    next
                } else {
                    p.parent().unwrap_or_else(|| Path::new(".")).join(next)
                };
            }
            _ => return Ok(p),
        }
    }
    Err(std::io::Error::new(
        std::io::ErrorKind::InvalidInput,
        format!(
            "{}: more than {MAX_LINKS} levels of symbolic links",
            path.display()
        ),
    ))
}

/// Write into an existing special file (device, FIFO): no temporary file, no rename.
fn write_through(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let mut f = std::fs::OpenOptions::new().write(true).open(path)?;
    f.write_all(contents)?;
    f.flush()
}

/// Atomically replace (or create) the regular file `path`.
fn replace_file(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .ok_or_else(|| {
            std::io::Error::new(
                std::io::ErrorKind::InvalidInput,
                format!("{}: not a file name", path.display()),
            )
        })?;
    let tmp = dir.join(format!(".{name}.tmp.{}", std::process::id()));
    let written = (|| {
        let mut f = std::fs::OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if written.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    written
}

/// Progress reporting for Monte Carlo sweeps (the binary draws bars; tests pass
/// [`NoProgress`]).
pub trait Progress: Sync {
    /// A sweep of `total` runs starts.
    fn begin(&self, label: &str, total: u64);
    /// One run finished.
    fn tick(&self);
    /// The sweep finished.
    fn end(&self);
}

/// No progress display.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoProgress;

impl Progress for NoProgress {
    fn begin(&self, _: &str, _: u64) {}
    fn tick(&self) {}
    fn end(&self) {}
}
