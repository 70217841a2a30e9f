//! `jamcheck check`: the paper's claims next to what the simulator measures (the main job).
use crate::progress::Bars;
use anyhow::{Context, Result};
use jamcheck::check::{check_suite_with, CheckConfig, DEFAULT_SUITE};
use jamcheck::exact::parse_natural;
use jamcheck::scenario::Scenario;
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
    /// A scenario file (TOML).
    #[arg(long, conflicts_with = "preset")]
    scenario: Option<PathBuf>,
    /// Without --scenario/--preset the default suite runs.
    #[arg(long, value_name = "NAME", help = jamcheck::scenario::preset_help())]
    preset: Option<String>,
    /// Replicates R per scenario (the maximum with --until-decided).
    #[arg(long, default_value = "200")]
    replicates: String,
    /// Family-wise significance level α over the whole run (Holm).
    #[arg(long, default_value = "0.001")]
    alpha: String,
    /// Base seed S (replicate r uses S + r); default: the scenario's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// N windows for the Proposition 3 checks (default: the windows every replicate completes).
    #[arg(long, requires = "successes")]
    windows: Option<String>,
    /// M successes for the Proposition 3 checks.
    #[arg(long, requires = "windows")]
    successes: Option<String>,
    /// Worker threads (default: all cores); results do not depend on it.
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
}

fn count(name: &str, s: &str) -> Result<u64> {
    parse_natural(s)
        .ok()
        .and_then(|n| n.to_u64())
        .with_context(|| format!("{name} = {s:?} must be a natural number"))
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
    let replicates = count("replicates", &args.replicates)?;
    if replicates == 0 {
        anyhow::bail!("replicates = 0: at least one replicate is needed");
    }
    let alpha: f64 = args
        .alpha
        .parse()
        .ok()
        .filter(|a: &f64| *a > 0.0 && *a < 1.0)
        .with_context(|| format!("alpha = {:?} must be a number in (0, 1)", args.alpha))?;
    let windows = match (&args.windows, &args.successes) {
        (Some(n), Some(m)) => {
            let (n, m) = (count("windows", n)?, count("successes", m)?);
            if n == 0 || m > n {
                anyhow::bail!(
                    "windows N = {n}, successes M = {m}: Proposition 3 (PropositionLowerBound) needs N ≥ 1 and M ≤ N"
                );
            }
            Some((n, m))
        }
        _ => None,
    };
    if args.threads == Some(0) {
        anyhow::bail!("threads = 0: at least one thread is needed");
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
        println!("{}", serde_json::to_string_pretty(&report.to_json())?);
    } else {
        print!("{}", report.to_human());
    }
    Ok(if report.any_refuted() {
        ExitCode::from(1)
    } else {
        ExitCode::SUCCESS
    })
}
