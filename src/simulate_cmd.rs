//! `jamcheck simulate`: run the instrumented simulator on a scenario file or preset.
//!
//! Runs R independent replicates with seeds S, S+1, … (in parallel; results do not depend on
//! the thread count), prints a summary or JSON, optionally writes the first run's trajectories
//! as CSV. Exit status: 0 when no monitor fired, 1 when some claim was violated, 2 for bad input.
use anyhow::Context;
use jamcheck::exact::{parse_rational, rational_string};
use jamcheck::scenario::Scenario;
use jamcheck::exact::Scalar;
use jamcheck::sim::{run_exact, run_f64, Claim, Outcome, RunConfig};
use num_rational::BigRational;
use rayon::prelude::*;
use serde_json::{json, Value};
use std::io::Write;
use std::path::{Path, PathBuf};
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
    /// Embedded preset: paper-deterministic, paper-deterministic-lowfreq, paper-aware, nonvacuous.
    #[arg(long, value_name = "NAME")]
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

fn opt_f64<S: Scalar>(v: &Option<S>) -> Value {
    v.as_ref().map_or(Value::Null, |x| json!(x.to_f64()))
}

fn report<S: Scalar>(seed: u64, o: &Outcome<S>, outside: bool) -> RunReport {
    let violations: Vec<Value> = o
        .record
        .violations()
        .iter()
        .map(|v| {
            json!({
                "claim": v.claim.as_str(),
                "time": v.time.to_f64(),
                "agent": v.agent.map(|a| a + 1),
                "detail": v.detail,
            })
        })
        .collect();
    let counts: serde_json::Map<String, Value> = Claim::ALL
        .iter()
        .map(|c| (c.as_str().to_string(), json!(o.record.count(*c))))
        .collect();
    let mut j = json!({
        "seed": seed,
        "t_consensus": opt_f64(&o.t_consensus),
        "t_settle": opt_f64(&o.t_settle),
        "end_time": o.end_time.to_f64(),
        "attempts": o.attempts,
        "successes": o.successes,
        "violations": violations,
        "violation_counts": counts,
        "outside_hypotheses": outside,
        "v0": o.v0.to_f64(),
        "alpha": o.alpha.to_f64(),
        "active_time": o.active_time.to_f64(),
        "events": o.events,
    });
    if let Some(w) = &o.windows {
        j["windows"] = json!({
            "gamma": w.gamma,
            "count": w.phi_hat.iter().map(|b| b.len()).collect::<Vec<_>>(),
            "phi_hat_ones": w.phi_hat.iter().map(|b| b.count_ones()).collect::<Vec<_>>(),
        });
    }
    let summary_of_violations = Claim::ALL
        .iter()
        .filter(|c| o.record.count(**c) > 0)
        .map(|c| format!("{} ×{}", c.as_str(), o.record.count(*c)))
        .collect::<Vec<_>>()
        .join(", ");
    RunReport {
        seed,
        json: j,
        violations: o.record.total(),
        t_c: o.t_consensus.as_ref().map(Scalar::to_f64),
        t_settle: o.t_settle.as_ref().map(Scalar::to_f64),
        attempts: o.attempts.iter().sum(),
        successes: o.successes.iter().sum(),
        summary_of_violations,
    }
}

fn scenario_json(s: &Scenario) -> Value {
    let strs = |v: &[BigRational]| v.iter().map(rational_string).collect::<Vec<_>>();
    let mut attack = serde_json::Map::new();
    attack.insert("kind".into(), json!(s.attack.kind()));
    for (k, v) in s.attack.describe() {
        attack.insert(k.into(), json!(v));
    }
    json!({
        "name": s.name,
        "n": s.n(),
        "edges": s.edges.iter().map(|(a, b)| [a, b]).collect::<Vec<_>>(),
        "x0": strs(&s.x0),
        "protocol": s.protocol.as_str(),
        "delta": strs(&s.deltas),
        "hold": strs(&s.holds),
        "epsilon": rational_string(&s.epsilon),
        "gamma": s.gammas(),
        "attack": attack,
        "horizon": rational_string(&s.horizon),
        "outside_hypotheses": s.outside_hypotheses(),
        "outside_reasons": s.outside,
    })
}

/// Write `text` to `path` atomically (temporary file in the same directory, then rename).
fn write_atomic(path: &Path, text: &str) -> anyhow::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .with_context(|| format!("--trace {}: not a file name", path.display()))?;
    let tmp = dir.join(format!(
        ".{}.tmp-{}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(text.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.with_context(|| format!("cannot write trace {}", path.display()))
}

fn trace_csv<S: Scalar>(o: &Outcome<S>) -> String {
    let mut s = String::from("record,t,agent,x,u,end\n");
    if let Some(tr) = &o.trace {
        for (t, i, x, u) in &tr.states {
            s.push_str(&format!(
                "state,{},{},{},{},\n",
                t.to_f64(),
                i + 1,
                x.to_f64(),
                u
            ));
        }
        for (a, e) in &tr.attacks {
            s.push_str(&format!("attack,{},,,,{}\n", a.to_f64(), e.to_f64()));
        }
    }
    s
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
    let horizon = match &args.horizon {
        Some(h) => {
            let r = parse_rational(h).map_err(|e| anyhow::anyhow!("--horizon {h:?}: {e}"))?;
            if r <= BigRational::from_integer(0.into()) {
                anyhow::bail!("--horizon must be > 0");
            }
            Some(r)
        }
        None => None,
    };
    let first = args.seed.unwrap_or(scenario.seed);
    let outside = scenario.outside_hypotheses();
    let cfg = |trace: bool| RunConfig {
        record_windows: args.windows,
        continue_after_settle: args.windows,
        trace,
        horizon: horizon.clone(),
        ..RunConfig::default()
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
                (report(seed, &o, outside), want_trace.then(|| trace_csv(&o)))
            } else {
                let o = run_f64(&scenario, seed, &cfg(want_trace));
                (report(seed, &o, outside), want_trace.then(|| trace_csv(&o)))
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
        write_atomic(path, text)?;
    }
    let total_violations: u64 = reports.iter().map(|r| r.violations).sum();
    if args.json {
        let out = json!({
            "scenario": scenario_json(&scenario),
            "runs": reports.iter().map(|r| r.json.clone()).collect::<Vec<_>>(),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        let fmt = |x: Option<f64>| x.map_or("—".to_string(), |v| format!("{v:.4}"));
        println!(
            "scenario {} (n = {}, attack {}){}",
            scenario.name,
            scenario.n(),
            scenario.attack.kind(),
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
