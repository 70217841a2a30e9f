//! The `jamcheck` command line: parses arguments, calls the library, prints, and maps
//! outcomes to exit codes (0 fine, 1 a claim was violated, 2 bad input or error).
use clap::{Parser, Subcommand};
use std::process::ExitCode;

mod bounds_cmd;
mod check_cmd;
mod reproduce_cmd;
mod simulate_cmd;
// --- mdp branch ---
mod export_cmd;
mod worst_case_cmd;
// --- end mdp branch ---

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
    Bounds(bounds_cmd::BoundsArgs),
    /// Check every claim of the paper against Monte Carlo simulation (the main job).
    Check(check_cmd::CheckArgs),
    /// Run the instrumented event-driven simulator on a scenario.
    Simulate(simulate_cmd::SimulateArgs),
    /// Reproduce the paper's numerical section (Table 1, Figures 5-7, the remark on T) and the
    /// self-triggered baseline, with JSON summaries, CSV data and SVG plots.
    Reproduce(reproduce_cmd::ReproduceArgs),
    // --- mdp branch ---
    /// Export the worst-case MDP of one window to a model checker's language (PRISM).
    #[command(subcommand)]
    Export(export_cmd::ExportCommand),
    // --- end mdp branch ---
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
        Command::Bounds(args) => bounds_cmd::run(args),
        Command::Check(args) => check_cmd::run(args),
        Command::Simulate(args) => simulate_cmd::run(args),
        Command::Reproduce(args) => reproduce_cmd::run(args),
        Command::Export(cmd) => export_cmd::run(cmd), // mdp branch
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
