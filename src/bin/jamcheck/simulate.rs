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
use serde_json::Value;
use std::path::PathBuf;
use std::process::ExitCode;

/// Arguments of `jamcheck simulate`.
#[derive(clap::Args, Debug)]
pub struct SimulateArgs {
    /// Scenario file (TOML; at most 10^6 agents, numbers of magnitude 1e-300..1e300).
    #[arg(
        long,
        value_name = "FILE",
        required_unless_present = "preset",
        conflicts_with = "preset"
    )]
    scenario: Option<PathBuf>,
    #[arg(long, value_name = "NAME", help = jamcheck::scenario::preset_help())]
    preset: Option<String>,
    #[arg(long, value_name = "SPEC", help = crate::topology::HELP)]
    graph: Option<String>,
    /// First seed (default: the scenario's run.seed).
    #[arg(long)]
    seed: Option<u64>,
    /// Number of runs, with seeds S, S+1, … (1 to 10^9; results are printed as they finish, in
    /// seed order).
    #[arg(long, default_value_t = 1)]
    runs: u64,
    /// Print JSON.
    #[arg(long)]
    json: bool,
    /// Write the first run's states, inputs and attack intervals as CSV (refused when a run
    /// makes more than 5·10^6 attempts Σᵢ horizon/Δⁱ).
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
    /// complete (the counts still stop at t_settle). Refused past 2·10^7 windows Σᵢ horizon/Δ̂ⁱ.
    #[arg(long)]
    windows: bool,
    /// Compute in exact rationals instead of f64 (slow; the same attempt times).
    #[arg(long)]
    exact: bool,
}

/// Largest `--runs` accepted (runs are streamed: memory does not grow with it).
pub const MAX_RUNS: u64 = 1_000_000_000;
/// Largest expected number of attempts Σᵢ horizon/Δⁱ of one run (a run is simulated event by
/// event: 10¹⁰ attempts take tens of minutes in a release build).
pub const MAX_ATTEMPTS: f64 = 1e10;
/// Largest expected number of attempts Σᵢ horizon/Δⁱ of a run recorded with `--trace` (the
/// trace is held in memory before it is written: about 100 bytes per attempt).
pub const MAX_TRACE_ATTEMPTS: f64 = 5e6;
/// Largest expected number of windows Σᵢ horizon/Δ̂ⁱ of a run recorded with `--windows`
/// (about 10 bytes per window and agent, per run in flight).
pub const MAX_RECORDED_WINDOWS: f64 = 2e7;
/// Runs simulated in parallel before their results are printed (in seed order).
const CHUNK: u64 = 1024;

struct RunReport {
    seed: u64,
    /// With `--json`: the run's entry of `runs`, pretty printed and indented by 4 (made in the
    /// run's own thread).
    json: Option<String>,
    violations: u64,
    t_c: Option<f64>,
    t_settle: Option<f64>,
    attempts: u64,
    successes: u64,
    summary_of_violations: String,
    /// Per agent (γⁱ, completed windows, windows with φ̂ = 1), with `--windows`.
    windows: Option<Vec<(u64, u64, u64)>>,
}

fn report<S: Scalar>(
    seed: u64,
    o: &Outcome<S>,
    outside: bool,
    json: bool,
) -> anyhow::Result<RunReport> {
    let summary_of_violations = Claim::ALL
        .iter()
        .filter(|c| o.record.count(**c) > 0)
        .map(|c| format!("{} ×{}", c.as_str(), o.record.count(*c)))
        .collect::<Vec<_>>()
        .join(", ");
    // Which arithmetic produced every number of this run.
    let arithmetic = |j: &mut Value| {
        j["arithmetic"] = serde_json::json!(if S::EXACT { "exact" } else { "f64" });
    };
    Ok(RunReport {
        seed,
        // (every line indented by 4, the first too: an element of the `runs` array)
        json: if json {
            Some(format!(
                "    {}",
                o.pretty_json(seed, outside, 4, &arithmetic)?
            ))
        } else {
            None
        },
        violations: o.record.total(),
        t_c: o.t_consensus.as_ref().map(Scalar::to_f64),
        t_settle: o.t_settle.as_ref().map(Scalar::to_f64),
        attempts: o.attempts.iter().sum(),
        successes: o.successes.iter().sum(),
        summary_of_violations,
        windows: o.windows.as_ref().map(|w| {
            w.gamma
                .iter()
                .zip(&w.phi_hat)
                .map(|(g, b)| (*g, b.len() as u64, b.count_ones() as u64))
                .collect()
        }),
    })
}

/// What the text summary needs of all runs (kept online: memory does not grow with --runs).
#[derive(Default)]
struct Totals {
    runs: u64,
    reached: u64,
    sum_t_c: f64,
    violations: u64,
    /// Per agent (γⁱ, windows, φ̂ = 1).
    windows: Vec<(u64, u64, u64)>,
}

impl Totals {
    fn add(&mut self, r: &RunReport) {
        self.runs += 1;
        if let Some(t) = r.t_c {
            self.reached += 1;
            self.sum_t_c += t;
        }
        self.violations += r.violations;
        if let Some(w) = &r.windows {
            if self.windows.is_empty() {
                self.windows = w.iter().map(|(g, _, _)| (*g, 0, 0)).collect();
            }
            for (t, (_, n, ones)) in self.windows.iter_mut().zip(w) {
                t.1 += n;
                t.2 += ones;
            }
        }
    }
}

fn phi_summary(w: &[(u64, u64, u64)]) -> String {
    w.iter()
        .enumerate()
        .map(|(i, (g, n, ones))| {
            let f = if *n == 0 {
                "n/a".to_string()
            } else {
                format!("{:.4}", *ones as f64 / *n as f64)
            };
            format!("agent {} (γ = {g}): {ones}/{n} = {f}", i + 1)
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// Run the command.
///
/// # Errors
/// Bad scenarios or options (the message names the key or parameter), unwritable traces.
pub fn run(args: SimulateArgs) -> anyhow::Result<ExitCode> {
    if args.runs == 0 || args.runs > MAX_RUNS {
        anyhow::bail!("--runs {}: must be between 1 and {MAX_RUNS}", args.runs);
    }
    let scenario = match (&args.scenario, &args.preset) {
        (Some(p), _) => Scenario::from_file(p, args.allow_outside_hypotheses)?,
        (None, Some(name)) => Scenario::preset(name, args.allow_outside_hypotheses)?,
        (None, None) => anyhow::bail!("give --scenario FILE or --preset NAME"),
    };
    let scenario = match &args.horizon {
        Some(h) => {
            let r =
                parse_rational(h).map_err(|e| anyhow::anyhow!("--horizon {}: {e}", quote(h)))?;
            if r <= BigRational::from_integer(0.into()) {
                anyhow::bail!("--horizon must be > 0");
            }
            scenario.with_horizon(r)?
        }
        None => scenario,
    };
    let scenario = crate::topology::apply(args.graph.as_deref(), vec![scenario])?
        .pop()
        .expect("one scenario");
    let est = scenario.expected_attempts();
    if crate::limits::exceeds(est, MAX_ATTEMPTS) {
        anyhow::bail!(
            "a run of this scenario makes about {est:.3e} attempts (Σᵢ horizon/Δⁱ), above the \
             limit {MAX_ATTEMPTS:.0e} per run; shorten the horizon (--horizon) or lengthen Δ"
        );
    }
    if args.trace.is_some() && crate::limits::exceeds(est, MAX_TRACE_ATTEMPTS) {
        anyhow::bail!(
            "--trace: a run of this scenario makes about {est:.3e} attempts (Σᵢ horizon/Δⁱ), \
             above the trace limit {MAX_TRACE_ATTEMPTS:.0e}; shorten the horizon (--horizon)"
        );
    }
    if args.windows {
        let est = scenario.expected_windows();
        if crate::limits::exceeds(est, MAX_RECORDED_WINDOWS) {
            anyhow::bail!(
                "--windows: a run of this scenario has about {est:.3e} Δ̂-windows \
                 (Σᵢ horizon/Δ̂ⁱ), above the limit {MAX_RECORDED_WINDOWS:.0e}; shorten the \
                 horizon (--horizon)"
            );
        }
    }
    let first = args.seed.unwrap_or(scenario.seed());
    let outside = scenario.outside_hypotheses();
    let cfg = |trace: bool| RunOptions {
        record_windows: args.windows,
        continue_after_settle: args.windows,
        trace,
        ..RunOptions::default()
    };
    // No number may rest on float error: where f64 cannot resolve the scenario's time scales up
    // to its horizon (scenario::precision), every run is made in exact arithmetic.
    let unresolved = scenario.float_unresolved();
    if let (Some(why), false) = (&unresolved, args.exact) {
        eprintln!(
            "note: f64 cannot be trusted for this scenario ({why}); running in exact arithmetic"
        );
    }
    let exact = args.exact || unresolved.is_some();
    let one = |k: u64| -> anyhow::Result<(RunReport, Option<String>)> {
        let seed = first.wrapping_add(k);
        let want_trace = k == 0 && args.trace.is_some();
        Ok(if exact {
            let o = run_exact(&scenario, seed, &cfg(want_trace));
            (
                report(seed, &o, outside, args.json)?,
                want_trace.then(|| o.trace.as_ref().map(Trace::to_csv).unwrap_or_default()),
            )
        } else {
            let o = run_f64(&scenario, seed, &cfg(want_trace));
            (
                report(seed, &o, outside, args.json)?,
                want_trace.then(|| o.trace.as_ref().map(Trace::to_csv).unwrap_or_default()),
            )
        })
    };
    let fmt = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.4}"));
    let mut totals = Totals::default();
    let mut done = 0u64;
    while done < args.runs {
        let end = done.saturating_add(CHUNK).min(args.runs);
        // One task per run (a chunk holds at most CHUNK runs): a thread that runs out of work
        // steals single runs, so neither waits at the chunk's end for a piece of it.
        let chunk: Vec<(RunReport, Option<String>)> = (0..(end - done) as usize)
            .into_par_iter()
            .with_max_len(1)
            .map(|o| one(done + o as u64))
            .collect::<anyhow::Result<_>>()?;
        for (r, t) in chunk {
            if let (Some(path), Some(text)) = (&args.trace, &t) {
                jamcheck::output::write_atomic(path, text.as_bytes())
                    .with_context(|| format!("cannot write trace {}", path.display()))?;
            }
            if r.seed == first && done == 0 {
                if args.json {
                    out!("{{\n  \"runs\": [\n")?;
                } else {
                    outln!(
                        "scenario {} (n = {}, attack {}){}",
                        scenario.name(),
                        scenario.n(),
                        scenario.attack().kind(),
                        if outside {
                            ", OUTSIDE the paper's hypotheses"
                        } else {
                            ""
                        }
                    )?;
                }
            }
            if let Some(json) = &r.json {
                let sep = if totals.runs == 0 { "" } else { ",\n" };
                out!("{sep}{json}")?;
            } else {
                outln!(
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
                )?;
                if let Some(w) = &r.windows {
                    outln!("    φ̂ = 1 windows: {}", phi_summary(w))?;
                }
            }
            totals.add(&r);
        }
        done = end;
    }
    if args.json {
        outln!("\n  ],\n  \"scenario\": {}\n}}", scenario.pretty_json(2)?)?;
    } else {
        let mean = (totals.reached > 0).then(|| totals.sum_t_c / totals.reached as f64);
        outln!(
            "total: {} runs, {} reached consensus (mean t_C = {}), {} violations",
            totals.runs,
            totals.reached,
            fmt(mean),
            totals.violations
        )?;
        if !totals.windows.is_empty() {
            outln!(
                "φ̂ over all runs (eq:phi_hat_def; Lemma 2 bounds P[φ̂ = 1] below by 2q^γ): {}",
                phi_summary(&totals.windows)
            )?;
        }
        if let Some(p) = &args.trace {
            outln!("trace of seed {} written to {}", first, p.display())?;
        }
    }
    Ok(if totals.violations > 0 {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}

/// At most 80 characters of a user's input, for messages.
fn quote(s: &str) -> String {
    jamcheck::exact::quote_input(s)
}

#[cfg(test)]
mod tests {
    use super::report;

    /// How a pretty JSON text used to be nested into the output: every line, indented (the
    /// first only when `first`), joined.
    fn nest_by_lines(text: &str, pad: usize, first: bool) -> String {
        let indent = " ".repeat(pad);
        text.lines()
            .enumerate()
            .map(|(k, l)| {
                if k == 0 && !first {
                    l.to_string()
                } else {
                    format!("{indent}{l}")
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    }

    /// The `scenario` object as printed before `Scenario::pretty_json`: the whole value pretty
    /// printed, then nested; on every preset, on its own graph and on a ring.
    #[test]
    fn scenario_object_is_the_nested_pretty_value() {
        use jamcheck::graph::GraphSpec;
        use jamcheck::scenario::{preset_names, Scenario};
        for name in preset_names() {
            let s = Scenario::preset(name, true).unwrap();
            let ring = GraphSpec::Ring(9).build().unwrap();
            for s in [s.with_graph(ring).unwrap(), s] {
                let before = nest_by_lines(
                    &serde_json::to_string_pretty(&s.to_json()).unwrap(),
                    2,
                    false,
                );
                assert_eq!(s.pretty_json(2).unwrap(), before, "{name}");
            }
        }
    }

    /// A `runs` entry as printed before `Outcome::pretty_json`: the run's whole value with its
    /// `arithmetic`, pretty printed, then nested; on every preset, on its own graph and on a
    /// ring, with and without windows, in f64 and (for one preset) exactly.
    #[test]
    fn run_entry_is_the_nested_pretty_value() {
        use jamcheck::graph::GraphSpec;
        use jamcheck::scenario::{preset_names, run_exact, run_f64, Scenario};
        use jamcheck::sim::RunOptions;
        use num_rational::BigRational;
        for name in preset_names() {
            let s = Scenario::preset(name, true).unwrap();
            let short = s.horizon().clone().min(BigRational::from_integer(2.into()));
            let s = s.with_horizon(short).unwrap();
            let ring = GraphSpec::Ring(9).build().unwrap();
            for s in [s.with_graph(ring).unwrap(), s] {
                for windows in [false, true] {
                    let cfg = RunOptions {
                        record_windows: windows,
                        continue_after_settle: windows,
                        ..RunOptions::default()
                    };
                    let before = |j: serde_json::Value, arithmetic: &str| {
                        let mut j = j;
                        j["arithmetic"] = serde_json::json!(arithmetic);
                        nest_by_lines(&serde_json::to_string_pretty(&j).unwrap(), 4, true)
                    };
                    let o = run_f64(&s, 3, &cfg);
                    let r = report(3, &o, true, true).unwrap();
                    assert_eq!(r.json.unwrap(), before(o.to_json(3, true), "f64"), "{name}");
                    if name == "paper-deterministic-lowfreq" {
                        let o = run_exact(&s, 3, &cfg);
                        let r = report(3, &o, false, true).unwrap();
                        assert_eq!(r.json.unwrap(), before(o.to_json(3, false), "exact"));
                    }
                }
            }
        }
    }
}
