//! `jamcheck simulate`: run the instrumented simulator on a scenario file or preset.
//!
//! Runs R independent replicates with seeds S, S+1, … (in parallel; results do not depend on
//! the thread count), prints a summary or JSON, optionally writes the first run's trajectories
//! as CSV. Exit status: 0 when no monitor fired, 1 when some claim was violated, 2 for bad input.
use anyhow::Context;
use jamcheck::exact::parse_rational;
use jamcheck::exact::Scalar;
use jamcheck::scenario::Scenario;
use jamcheck::scenario::{run_exact, run_f64};
use jamcheck::sim::{Claim, Outcome, RunOptions, Trace};
use num_rational::BigRational;
use rayon::prelude::*;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `jamcheck simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Scenario file (TOML).
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "preset",
        conflicts_with = "preset"
    )]
    scenario: Option<PathBuf>,
    #[arg(long, value_name = "NAME", help = jamcheck::scenario::preset_help())]
    preset: Option<String>,
    /// First seed (default: the scenario's run.seed).
    #[arg(long)]
    seed: Option<u64>,
    /// Number of runs, with seeds S, S+1, ….
    #[arg(long, default_value_t = 1)]
    runs: u64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write the first run's states, inputs and attack intervals as CSV.
    #[arg(long, value_name = "FILE.csv")]
    trace: Option<PathBuf>,
    /// Run scenarios that break a hypothesis of the paper (the runs are marked as such).
    #[arg(long)]
    allow_outside_hypotheses: bool,
    /// Override the scenario's horizon (an exact number).
    #[arg(long)]
    horizon: Option<String>,
    /// Also record φ̂ per Δ̂-window (eq:phi_hat_def) and report its summary; attempts and the
    /// attack are then simulated up to the horizon even after settling, so that every window is
    /// complete (the counts still stop at t_settle).
    #[arg(long)]
    windows: bool,
    /// Compute in exact rationals instead of f64 (slow; the same attempt times).
    #[arg(long)]
    exact: bool,
}

struct RunReport {
    seed: u64,
    json: Value,
    violations: u64,
    t_c: Option<f64>,
    t_settle: Option<f64>,
    attempts: u64,
    successes: u64,
    summary_of_violations: String,
}

fn report<S: Scalar>(seed: u64, o: &Outcome<S>, outside: bool) -> RunReport {
    let summary_of_violations = Claim::ALL
        .iter()
        .filter(|c| o.record.count(**c) > 0)
        .map(|c| format!("{} ×{}", c.as_str(), o.record.count(*c)))
        .collect::<Vec<_>>()
        .join(", ");
    RunReport {
        seed,
        json: o.to_json(seed, outside),
        violations: o.record.total(),
        t_c: o.t_consensus.as_ref().map(Scalar::to_f64),
        t_settle: o.t_settle.as_ref().map(Scalar::to_f64),
        attempts: o.attempts.iter().sum(),
        successes: o.successes.iter().sum(),
        summary_of_violations,
    }
}

/// Run the command.
///
/// # Errors
/// Bad scenarios or options (the message names the key or parameter), unwritable traces.
pub fn run(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    let scenario = match (&args.scenario, &args.preset) {
        (Some(p), _) => Scenario::from_file(p, args.allow_outside_hypotheses)?,
        (None, Some(name)) => Scenario::preset(name, args.allow_outside_hypotheses)?,
        (None, None) => anyhow::bail!("give --scenario FILE or --preset NAME"),
    };
    if args.runs == 0 {
        anyhow::bail!("--runs must be at least 1");
    }
    let scenario = match &args.horizon {
        Some(h) => {
            let r = parse_rational(h).map_err(|e| anyhow::anyhow!("--horizon {h:?}: {e}"))?;
            if r <= BigRational::from_integer(0.into()) {
                anyhow::bail!("--horizon must be > 0");
            }
            scenario.with_horizon(r)?
        }
        None => scenario,
    };
    let first = args.seed.unwrap_or(scenario.seed());
    let outside = scenario.outside_hypotheses();
    let cfg = |trace: bool| RunOptions {
        record_windows: args.windows,
        continue_after_settle: args.windows,
        trace,
        ..RunOptions::default()
    };
    let seeds: Vec<u64> = (0..args.runs).map(|k| first.wrapping_add(k)).collect();
    let mut trace_text = None;
    let reports: Vec<RunReport> = seeds
        .par_iter()
        .enumerate()
        .map(|(k, &seed)| {
            let want_trace = k == 0 && args.trace.is_some();
            if args.exact {
                let o = run_exact(&scenario, seed, &cfg(want_trace));
                (
                    report(seed, &o, outside),
                    want_trace.then(|| o.trace.as_ref().map(Trace::to_csv).unwrap_or_default()),
                )
            } else {
                let o = run_f64(&scenario, seed, &cfg(want_trace));
                (
                    report(seed, &o, outside),
                    want_trace.then(|| o.trace.as_ref().map(Trace::to_csv).unwrap_or_default()),
                )
            }
        })
        .collect::<Vec<_>>()
        .into_iter()
        .map(|(r, t)| {
            if t.is_some() {
                trace_text = t;
            }
            r
        })
        .collect();
    if let (Some(path), Some(text)) = (&args.trace, &trace_text) {
        jamcheck::output::write_atomic(path, text.as_bytes())
            .with_context(|| format!("cannot write trace {}", path.display()))?;
    }
    let total_violations: u64 = reports.iter().map(|r| r.violations).sum();
    if args.json {
        let out = json!({
            "scenario": scenario.to_json(),
            "runs": reports.iter().map(|r| r.json.clone()).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let fmt = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.4}"));
        println!(
            "scenario {} (n = {}, attack {}){}",
            scenario.name(),
            scenario.n(),
            scenario.attack().kind(),
            if outside {
                ", OUTSIDE the paper's hypotheses"
            } else {
                ""
            }
        );
        for r in &reports {
            println!(
                "  seed {}: t_C = {}, t_settle = {}, attempts {} (successes {}), violations: {}",
                r.seed,
                fmt(r.t_c),
                fmt(r.t_settle),
                r.attempts,
                r.successes,
                if r.violations == 0 {
                    "none".to_string()
                } else {
                    r.summary_of_violations.clone()
                }
            );
        }
        let reached: Vec<f64> = reports.iter().filter_map(|r| r.t_c).collect();
        let mean = if reached.is_empty() {
            None
        } else {
            Some(reached.iter().sum::<f64>() / reached.len() as f64)
        };
        println!(
            "total: {} runs, {} reached consensus (mean t_C = {}), {} violations",
            reports.len(),
            reached.len(),
            fmt(mean),
            total_violations
        );
        if let Some(p) = &args.trace {
            println!("trace of seed {} written to {}", first, p.display());
        }
    }
    Ok(if total_violations > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
