//! `jamcheck bounds` (placeholder).
use std::process::ExitCode;

/// Arguments of `jamcheck bounds`.
#[derive(clap::Args)]
pub struct BoundsArgs {}

/// Run the command.
pub fn run(_args: BoundsArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("bounds is not implemented yet")
}
