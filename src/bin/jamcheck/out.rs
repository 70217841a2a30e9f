//! Standard output that reports its errors instead of panicking (`println!` panics on a full
//! disk or a closed pipe): every command prints through [`print`], or through [`print_with`]
//! when its output is written as it goes.
use std::io::Write;

/// A failed write to standard output (the OS's message is kept).
#[derive(Debug, thiserror::Error)]
#[error("cannot write to standard output")]
pub struct StdoutError(#[source] pub std::io::Error);

/// Write `text` to standard output and flush it.
///
/// # Errors
/// [`StdoutError`] with the system's error (ENOSPC, EPIPE, …).
pub fn print(text: &str) -> Result<(), StdoutError> {
    print_with(|w| w.write_all(text.as_bytes()))
}

/// Write to standard output through `write` (buffered), and flush it: for outputs too large
/// to build as one string first.
///
/// # Errors
/// [`StdoutError`] with the system's error (ENOSPC, EPIPE, …).
pub fn print_with(
    write: impl FnOnce(&mut dyn Write) -> std::io::Result<()>,
) -> Result<(), StdoutError> {
    let mut out = std::io::BufWriter::with_capacity(1 << 16, std::io::stdout().lock());
    write(&mut out)
        .and_then(|()| out.flush())
        .map_err(StdoutError)
}

/// Whether `e` is a closed standard output pipe (the reader went away): not an error.
pub fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<StdoutError>()
            .is_some_and(|s| s.0.kind() == std::io::ErrorKind::BrokenPipe)
    })
}
