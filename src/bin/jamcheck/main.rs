//! The `jamcheck` command line: parses arguments, calls the library, prints, and maps
//! outcomes to exit codes (0 fine, 1 a claim was violated, 2 bad input or error).
use clap::{Parser, Subcommand};
use std::process::ExitCode;

/// `println!` through [`out::print`], returning its error (declared before the subcommand
/// modules so that they see it).
macro_rules! outln {
    ($($arg:tt)*) => {
        $crate::out::print(&format!("{}\n", format_args!($($arg)*)))
    };
}

/// `print!` through [`out::print`], returning its error.
macro_rules! out {
    ($($arg:tt)*) => {
        $crate::out::print(&format!($($arg)*))
    };
}

mod bounds;
mod check;
mod export;
mod limits;
mod out;
mod progress;
mod reproduce;
mod simulate;
mod topology;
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
            if !e.use_stderr() {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // clap quotes the offending argument whole: cut it as our own messages do.
            eprint!("{}", cut_quotes(&e.render().to_string()));
            return ExitCode::from(2);
        }
    };
    // Last line of defence: inputs are validated before any computation, so a panic is a bug
    // of jamcheck, reported as such (exit 2) instead of a crash.
    std::panic::set_hook(Box::new(|info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown".into());
        let place = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        eprintln!("error: internal error, please report: {what}{place}");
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
        // The reader of standard output went away (`jamcheck … | head`): end quietly.
        Err(e) if out::is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {}", message(&e));
            ExitCode::from(2)
        }
    }
}

/// The error and its causes, each cause added only when the text does not already say it (the
/// library's errors quote their source in their own message).
fn message(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let c = cause.to_string();
        if !text.contains(&c) {
            text.push_str(": ");
            text.push_str(&c);
        }
    }
    text
}

/// `text` with every '…'-quoted piece longer than 80 characters cut to its first 80.
fn cut_quotes(text: &str) -> String {
    let mut out = String::with_capacity(text.len().min(4096));
    for (k, piece) in text.split('\'').enumerate() {
        if k > 0 {
            out.push('\'');
        }
        let n = piece.chars().count();
        if k % 2 == 1 && n > jamcheck::exact::QUOTE_CHARS {
            out.extend(piece.chars().take(jamcheck::exact::QUOTE_CHARS));
            out.push_str(&format!("… ({n} characters)"));
        } else {
            out.push_str(piece);
        }
    }
    out
}
