//! Output: every file the toolkit writes (traces, CSV data, SVG figures, PRISM models) goes
//! through [`write_atomic`], so that a reader never sees a half-written file; long Monte Carlo
//! runs (`check`, `reproduce`) report their progress through [`Progress`] (the binary draws
//! bars, tests pass [`NoProgress`]).
use std::io::Write;
use std::path::Path;

/// Write `contents` to `path` atomically: a temporary file in the same directory, synced, then
/// renamed over `path` (the temporary file is removed on failure).
///
/// # Errors
/// The system's error when the directory is not writable, the disk is full, or `path` has no
/// file name.
pub fn write_atomic(path: &Path, contents: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().unwrap_or_else(|| Path::new("."));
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
        let mut f = std::fs::File::create(&tmp)?;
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
