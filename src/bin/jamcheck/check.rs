//! `jamcheck check`: the paper's claims next to what the simulator measures (the main job).
use crate::progress::Bars;
use anyhow::{Context, Result};
use jamcheck::check::{
    check_suite_with, max_rows_per_agent, CheckConfig, DEFAULT_SUITE, MAX_ROWS_PER_AGENT,
};
use jamcheck::exact::parse_natural;
use jamcheck::scenario::Scenario;
use num_rational::BigRational;
use num_traits::ToPrimitive;
use std::path::PathBuf;
use std::process::ExitCode;

/// The verdict vocabulary, printed by `jamcheck check --help`.
pub const VERDICTS: &str = "\
Verdicts:
  certified     settled by exact computation (an exact probability for the scenario's attacker
                compared with the bound): a proof, not a test
  refuted       the evidence passes the family-wise level α (Holm over every statistical row of
                every scenario of the run), or an exact replay / certificate exhibits a violating
                path (JSON alias for one release: \"violated\")
  consistent    not refuted, and refutable; the row prints its power: the smallest shortfall δ
                below the bound that this run detects with probability ≥ 0.9 (alias \"holds\")
  vacuous       no outcome of this many trials could refute it at α; the row prints the trials
                needed at that α
  inconclusive  no trials (an empty stratum), or float violations not replayed exactly
Tests (the `test` field): betting (anytime-valid e-process over the ordered windows; valid under
dependence, for budget strata and with --until-decided), exact_binomial (independent trials only:
one per run, or attack-independent windows), betting_final, exact_probability, exact_replay,
certificate.
Exit status: 0 nothing refuted, 1 something refuted, 2 bad input.";

/// Arguments of `jamcheck check`.
#[derive(clap::Args, Debug)]
#[command(after_help = VERDICTS)]
pub struct CheckArgs {
    /// A scenario file (TOML; at most 10^6 agents, numbers of magnitude 1e-300..1e300).
    #[arg(long, conflicts_with = "preset")]
    scenario: Option<PathBuf>,
    /// Without --scenario/--preset the default suite runs.
    #[arg(long, value_name = "NAME", help = jamcheck::scenario::preset_help())]
    preset: Option<String>,
    #[arg(long, value_name = "SPEC", help = crate::topology::HELP)]
    graph: Option<String>,
    /// Replicates R per scenario (the maximum with --until-decided); at most 10^7, and the
    /// replicates kept must fit in 1 GiB.
    #[arg(long, default_value = "200")]
    replicates: String,
    /// Family-wise significance level α over the whole run (Holm), in [1e-15, 1).
    #[arg(long, default_value = "0.001")]
    alpha: String,
    /// Base seed S (replicate r uses S + r); default: the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// N windows for the Proposition 3 checks (default: the windows every replicate completes);
    /// at most 10^6.
    #[arg(long, requires = "successes")]
    windows: Option<String>,
    /// M successes for the Proposition 3 checks.
    #[arg(long, requires = "windows")]
    successes: Option<String>,
    /// Worker threads, 1 to 1024 (default: all cores); results do not depend on it.
    #[arg(long)]
    threads: Option<usize>,
    /// Stop as soon as every check is decided (looks after 50, 100, 200, … replicates; every row
    /// then uses its e-process, valid at every look without splitting α).
    #[arg(long)]
    until_decided: bool,
    /// Accept scenarios outside the paper's hypotheses (the report says so).
    #[arg(long)]
    allow_outside_hypotheses: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Print only the closing summary (one line per scenario, the overall line, the exit
    /// status) instead of the per-claim table.
    #[arg(long, conflicts_with = "json")]
    quiet: bool,
}

/// Largest `--replicates` R accepted.
pub const MAX_REPLICATES: u64 = 10_000_000;
/// Largest `--windows` N accepted (every replicate records its N windows).
pub const MAX_WINDOWS: u64 = 1_000_000;
/// Memory the kept replicates may take, in bytes (1 GiB).
pub const MAX_MEMORY: f64 = 1_073_741_824.0;
/// Memory the rows of a report may take until it is printed, in bytes (4 GiB: about 10⁵
/// agents).
pub const MAX_ROWS_MEMORY: f64 = 4_294_967_296.0;
/// Bytes one row of a report takes until it is printed: the row with its e-process and
/// strings (measured ≈ 1.5 KB a row at 7·10⁴ agents, text or `--json`; 2.1 KB when the text
/// report was built whole).
pub const ROW_BYTES: f64 = 2048.0;
/// Most worker threads (`--threads`; spawning 10⁵ threads takes minutes).
pub const MAX_THREADS: usize = 1024;
/// Largest expected number of attempts of one replicate (Σᵢ horizon/Δⁱ).
pub const MAX_ATTEMPTS: f64 = 1e10;
/// Smallest α accepted: the Holm and per-look levels divide it further, and the Beta
/// quantiles of the Clopper–Pearson intervals are unreliable far below 10⁻¹⁰⁰.
pub const MIN_ALPHA: f64 = 1e-15;

fn count(name: &str, s: &str, max: u64) -> Result<u64> {
    let n = parse_natural(s).ok().with_context(|| {
        format!(
            "{name} = {} must be a natural number (at most {max})",
            jamcheck::exact::quote_input(s)
        )
    })?;
    match n.to_u64() {
        Some(v) if v <= max => Ok(v),
        _ => anyhow::bail!(
            "{name} = {} is too large: at most {max} is supported",
            jamcheck::exact::quote_input(s)
        ),
    }
}

/// Run the command: exit 0 when nothing is refuted, 1 when something is.
pub fn run(args: CheckArgs) -> Result<ExitCode> {
    let allow = args.allow_outside_hypotheses;
    let scenarios: Vec<Scenario> = match (&args.scenario, &args.preset) {
        (Some(path), _) => vec![Scenario::from_file(path, allow)?],
        (None, Some(name)) => vec![Scenario::preset(name, allow)?],
        (None, None) => DEFAULT_SUITE
            .iter()
            .map(|n| Scenario::preset(n, allow))
            .collect::<Result<_, _>>()?,
    };
    let scenarios = crate::topology::apply(args.graph.as_deref(), scenarios)?;
    let replicates = count("replicates", &args.replicates, MAX_REPLICATES)?;
    if replicates == 0 {
        anyhow::bail!("replicates = 0: at least one replicate is needed");
    }
    let alpha: f64 = args
        .alpha
        .trim()
        .parse()
        .ok()
        .filter(|a: &f64| (MIN_ALPHA..1.0).contains(a))
        .with_context(|| {
            format!(
                "alpha = {} must be a number in [{MIN_ALPHA:e}, 1)",
                jamcheck::exact::quote_input(&args.alpha)
            )
        })?;
    let windows = match (&args.windows, &args.successes) {
        (Some(n), Some(m)) => {
            let (n, m) = (
                count("windows", n, MAX_WINDOWS)?,
                count("successes", m, MAX_WINDOWS)?,
            );
            if n == 0 || m > n {
                anyhow::bail!(
                    "windows N = {n}, successes M = {m}: Proposition 3 (PropositionLowerBound) needs N ≥ 1 and M ≤ N"
                );
            }
            Some((n, m))
        }
        _ => None,
    };
    // Every row of every scenario is kept until the report is printed: at most
    // max_rows_per_agent per agent (and a few per scenario); with --until-decided each look
    // decides a copy of the rows next to them.
    let copies = if args.until_decided { 2.0 } else { 1.0 };
    let rows: f64 = scenarios
        .iter()
        .map(|s| s.n() as f64 * max_rows_per_agent(s) as f64)
        .sum();
    if crate::limits::exceeds(copies * rows * ROW_BYTES, MAX_ROWS_MEMORY) {
        let most = scenarios
            .iter()
            .max_by_key(|s| s.n() as u64 * max_rows_per_agent(s))
            .map(|s| {
                format!(
                    "; scenario {}: {} agents, up to {} rows each",
                    s.name(),
                    s.n(),
                    max_rows_per_agent(s)
                )
            })
            .unwrap_or_default();
        anyhow::bail!(
            "the report would keep about {rows:.3e} rows, about {:.3e} bytes{}, above the \
             limit of 4 GiB for a report's rows (at most {} agents with {MAX_ROWS_PER_AGENT} \
             rows each, {} with 3; --graph, or the scenarios' agents){most}",
            copies * rows * ROW_BYTES,
            if args.until_decided {
                " with the copy each look of --until-decided decides"
            } else {
                ""
            },
            (MAX_ROWS_MEMORY / (copies * ROW_BYTES * MAX_ROWS_PER_AGENT as f64)).floor(),
            (MAX_ROWS_MEMORY / (copies * ROW_BYTES * 3.0)).floor(),
        );
    }
    // Every kept replicate holds, per agent, its window counts and φ̂ bits.
    for sc in &scenarios {
        // With N windows the runs are extended to (N + 1)·max Δ̂ⁱ (as `check` does): that
        // scenario must pass every check too, and its attempts are what a replicate costs.
        let mut attempts = sc.expected_attempts();
        if let Some((n, _)) = windows {
            let max_hat = sc
                .deltas()
                .iter()
                .zip(sc.gammas())
                .map(|(d, g)| d * BigRational::from_integer(g.into()))
                .max();
            if let Some(h) = max_hat.map(|m| m * BigRational::from_integer((n + 1).into())) {
                if h > *sc.horizon() {
                    let ext = sc.with_horizon(h).with_context(|| {
                        format!(
                            "--windows {n}: scenario {} run over N + 1 windows",
                            sc.name()
                        )
                    })?;
                    attempts = ext.expected_attempts();
                }
            }
        }
        if crate::limits::exceeds(attempts, MAX_ATTEMPTS) {
            anyhow::bail!(
                "scenario {}: a replicate makes about {attempts:.3e} attempts (Σᵢ horizon/Δⁱ), \
                 above the limit {MAX_ATTEMPTS:.0e} per run",
                sc.name()
            );
        }
        let windows_per_run = match windows {
            Some((n, _)) => (n + 1) as f64 * sc.n() as f64,
            None => sc.expected_windows(),
        };
        let per_replicate = 256.0 * sc.n() as f64 + windows_per_run + 128.0;
        if crate::limits::exceeds(replicates as f64 * per_replicate, MAX_MEMORY) {
            anyhow::bail!(
                "replicates = {replicates}: scenario {} keeps about {per_replicate:.3e} bytes per \
                 replicate ({} agents, {windows_per_run:.3e} windows), above the memory limit of \
                 1 GiB; at most {} replicates here",
                sc.name(),
                sc.n(),
                (MAX_MEMORY / per_replicate).floor()
            );
        }
        if args.windows.is_none() && crate::limits::exceeds(sc.expected_windows(), 2e7) {
            anyhow::bail!(
                "scenario {}: a run has about {:.3e} Δ̂-windows (Σᵢ horizon/Δ̂ⁱ), above the \
                 limit 2e7; shorten run.horizon",
                sc.name(),
                sc.expected_windows(),
            );
        }
    }
    match args.threads {
        Some(0) => anyhow::bail!("threads = 0: at least one thread is needed"),
        Some(t) if t > MAX_THREADS => {
            anyhow::bail!("threads = {t}: at most {MAX_THREADS} worker threads are supported")
        }
        _ => {}
    }
    let cfg = CheckConfig {
        replicates,
        alpha,
        seed: args.seed,
        windows,
        threads: args.threads,
        until_decided: args.until_decided,
    };
    let report = check_suite_with(&scenarios, &cfg, &Bars::on_stderr(args.json))?;
    if args.json {
        crate::out::print_with(|w| {
            report.write_json(w)?;
            w.write_all(b"\n")
        })?;
    } else {
        if args.quiet {
            out!("{}", report.summary())?;
        } else {
            crate::out::print_with(|w| report.write_human(w))?;
        }
    }
    Ok(if report.any_refuted() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
