//! Progress bars for the long Monte Carlo commands (`check`, `reproduce`), drawn with indicatif
//! on stderr when it is a terminal; the library reports through `jamcheck::output::Progress`.
use indicatif::{ProgressBar, ProgressStyle};
use jamcheck::output::Progress;
use std::io::IsTerminal;
use std::sync::Mutex;

/// Progress bars on stderr, only when it is a terminal. Sweeps that run at the same time
/// (`reproduce all` runs its experiments concurrently) share one bar: each adds its runs to
/// the total, and the bar goes when the last one ends.
pub struct Bars {
    bar: Mutex<Shared>,
    enabled: bool,
}

/// The bar and the number of sweeps drawing on it.
#[derive(Default)]
struct Shared {
    bar: Option<ProgressBar>,
    sweeps: usize,
}

impl Bars {
    /// Bars on stderr when it is a terminal, nothing otherwise (or when `quiet`).
    pub fn on_stderr(quiet: bool) -> Self {
        Self {
            bar: Mutex::new(Shared::default()),
            enabled: !quiet && std::io::stderr().is_terminal(),
        }
    }

    fn shared(&self) -> std::sync::MutexGuard<'_, Shared> {
        self.bar.lock().unwrap_or_else(|e| e.into_inner())
    }
}

impl Progress for Bars {
    fn begin(&self, label: &str, total: u64) {
        if !self.enabled {
            return;
        }
        let mut shared = self.shared();
        shared.sweeps += 1;
        if let Some(pb) = &shared.bar {
            pb.inc_length(total);
            pb.set_prefix(format!("{}+{label}", pb.prefix()));
            return;
        }
        let pb = ProgressBar::new(total);
        pb.set_style(
            ProgressStyle::with_template("{prefix:>7} [{bar:40}] {pos}/{len} runs ({elapsed})")
                .unwrap_or_else(|_| ProgressStyle::default_bar())
                .progress_chars("=> "),
        );
        pb.set_prefix(label.to_string());
        shared.bar = Some(pb);
    }
    fn tick(&self) {
        if !self.enabled {
            return;
        }
        if let Some(pb) = self.shared().bar.as_ref() {
            pb.inc(1);
        }
    }
    fn end(&self) {
        if !self.enabled {
            return;
        }
        let mut shared = self.shared();
        shared.sweeps = shared.sweeps.saturating_sub(1);
        if shared.sweeps == 0 {
            if let Some(pb) = shared.bar.take() {
                pb.finish_and_clear();
            }
        }
    }
}
