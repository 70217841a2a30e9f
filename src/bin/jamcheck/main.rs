//! The `jamcheck` command line: parses arguments, calls the library, prints, and maps
//! outcomes to exit codes (0 fine, 1 a claim was violated, 2 bad input or error).
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod bounds;
mod check;
mod export;
mod progress;
mod reproduce;
mod simulate;
mod worst_case;

/// Executable, checkable mathematics for randomized transmission under jamming.
#[derive(Parser)]
#[command(name = "jamcheck", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Exact and certified values of the paper's bounds (γ, Δ̂, q, Lemma 2, Propositions 1 and 3).
    Bounds(bounds::BoundsArgs),
    /// Check every claim of the paper against Monte Carlo simulation (the main job).
    Check(check::CheckArgs),
    /// Run the instrumented event-driven simulator on a scenario.
    Simulate(simulate::SimulateArgs),
    /// Reproduce the paper's numerical section (Table 1, Figures 5-7, the remark on T) and the
    /// self-triggered baseline, with JSON summaries, CSV data and SVG plots.
    Reproduce(reproduce::ReproduceArgs),
    /// Export the worst-case MDP of one window to a model checker's language (PRISM).
    #[command(subcommand)]
    Export(export::ExportCommand),
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return ExitCode::from(code);
        }
    };
    // Last line of defence: inputs are validated before any computation, but should an
    // internal limit still be hit, report it as an error (exit 2) instead of a crash.
    std::panic::set_hook(Box::new(|info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        eprintln!(
            "error: internal limit reached ({what}); the input is outside the supported range"
        );
    }));
    let result = std::panic::catch_unwind(move || match cli.command {
        Command::Bounds(args) => bounds::run(args),
        Command::Check(args) => check::run(args),
        Command::Simulate(args) => simulate::run(args),
        Command::Reproduce(args) => reproduce::run(args),
        Command::Export(cmd) => export::run(cmd),
    });
    let Ok(result) = result else {
        return ExitCode::from(2);
    };
    match result {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::from(2)
        }
    }
}
