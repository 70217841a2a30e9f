//! Progress bars for the long Monte Carlo commands (`check`, `reproduce`), drawn with indicatif
//! on stderr when it is a terminal; the library reports through `jamcheck::output::Progress`.
use indicatif::{ProgressBar, ProgressStyle};
use jamcheck::output::Progress;
use std::io::IsTerminal;
use std::sync::Mutex;

/// Progress bars on stderr, only when it is a terminal.
pub struct Bars {
    bar: Mutex<Option<ProgressBar>>,
    enabled: bool,
}

impl Bars {
    /// Bars on stderr when it is a terminal, nothing otherwise (or when `quiet`).
    pub fn on_stderr(quiet: bool) -> Self {
        Self {
            bar: Mutex::new(None),
            enabled: !quiet && std::io::stderr().is_terminal(),
        }
    }
}

impl Progress for Bars {
    fn begin(&self, label: &str, total: u64) {
        if !self.enabled {
            return;
        }
        let pb = ProgressBar::new(total);
        pb.set_style(
            ProgressStyle::with_template("{prefix:>7} [{bar:40}] {pos}/{len} runs ({elapsed})")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        pb.set_prefix(label.to_string());
        *self.bar.lock().unwrap_or_else(|e| e.into_inner()) = Some(pb);
    }
    fn tick(&self) {
        if let Some(pb) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).as_ref() {
            pb.inc(1);
        }
    }
    fn end(&self) {
        if let Some(pb) = self.bar.lock().unwrap_or_else(|e| e.into_inner()).take() {
            pb.finish_and_clear();
        }
    }
}
