//! `jamcheck simulate` (placeholder until the simulator lands).
use std::process::ExitCode;

/// Arguments of `jamcheck simulate`.
#[derive(clap::Args)]
pub struct SimulateArgs {}

/// Run the command.
pub fn run(_args: SimulateArgs) -> anyhow::Result<ExitCode> {
    anyhow::bail!("simulate is not implemented yet")
}
