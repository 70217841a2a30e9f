//! `jamcheck check`: every claim of the paper next to what the simulator measures.
//!
//! A Monte Carlo run of R replicates (replicate r uses seed S + r, in parallel with rayon; the
//! result does not depend on the number of threads) collects, per agent,
//!
//! - the φ̂ₖ bits of the Δ̂ⁱ-windows *in time order* (Lemma 2 for the communication-aware
//!   attack, Proposition 1 and our p_det⁺ for deterministic attacks), also split by the
//!   attacker's budget at the window start (a predictable selection: Lemma 2 is conditional on
//!   ℋ_{k−1});
//! - per run, whether Σ_{k<N} φ̂ₖ ≥ M (Proposition 3 and the binomial tail): one trial per run;
//! - consensus times and the fraction of runs reaching D_ε by the horizon;
//! - every monitor violation, replayed in exact arithmetic before it is believed, and the
//!   independent Assumption 1 sweep of [`assumption1`] over the recorded attack intervals;
//! - for the `optimal` attacker, the target's windows it attacked (reported by the attacker,
//!   [`crate::attack::Attack::attacked_windows`]), of which the first L per replicate — L fixed
//!   in advance — are exactly i.i.d. Bernoulli(V_m) (`worst_case_exact`, `lemma2_tight`).
//!
//! Which test decides a row ([`TestKind`]): the exact binomial test only where the trials are
//! independent — one trial per run (Proposition 3's prefix events), and windows against an
//! attack independent of the attempts (proofs/prop1-improved.md) — and otherwise the betting
//! e-process of [`crate::stats::betting`] over the ordered windows (runs concatenated in seed
//! order), valid under dependence, history-selected strata and optional stopping. With
//! `--until-decided` every row uses its e-process.
//!
//! [`verdict`] decides each row; every statistical row of every scenario of a report is one
//! family, whose family-wise error rate Holm's procedure controls at α.

pub mod assumption1;
mod frequency;
mod pathwise;
pub mod report;
pub mod two_sided;
pub mod verdict;

pub use frequency::FrequencyClaim;

use crate::attack::{Attack, AttackSpec};
use crate::output::{NoProgress, Progress};
use crate::protocol::ProtocolKind;
use crate::scenario::run_against;
use crate::scenario::Scenario;
use crate::sim::{Bits, Claim, RunOptions};
use crate::stats::Summary;
use assumption1::Recording;
use num_rational::BigRational;
use rayon::prelude::*;
pub use report::{CheckReport, ScenarioReport};
pub use verdict::{decide_family, Check, Counterexample, Kind, ShownInterval, TestKind, Verdict};

/// The embedded default suite: the paper's two examples and a scenario where the bounds are
/// far from vacuous.
pub const DEFAULT_SUITE: &[&str] = &[
    "paper-deterministic",
    "paper-aware",
    "nonvacuous",
    "nonvacuous-aware",
    "worst-case",
];

/// Number of budget strata (eighths of κ). Eighths rather than quarters so that the region where
/// eq:last-prob's conditional probability is exactly 0 on `aware-gamma2` (b ≤ 0.45κ,
/// proofs/lemma2.md E2) is covered by whole strata: [0, 1/8), [1/8, 1/4), [1/4, 3/8).
pub const STRATA: usize = 8;
/// The most frequency rows one agent has in a report, whatever the attack: see
/// [`max_rows_per_agent`] (2·STRATA + 6).
pub const MAX_ROWS_PER_AGENT: u64 = 2 * STRATA as u64 + 6;

/// The most frequency rows one agent of `scenario` has in its report (the CLI's memory limit
/// counts them), by the attack's class:
/// - attempt-independent: Proposition 1, its improvement and its tail (3);
/// - communication-aware: Lemma 2 on all windows, on each budget stratum and on each stratum's
///   last attempt (1 + 2·STRATA), Proposition 3 twice, Lemma 2 tight, and for the optimal
///   attacker's target its exact tight row and `worst_case_exact` (2·STRATA + 6);
/// - knowing the attempt times: the same Lemma 2 and Proposition 3 rows, and Proposition 1's
///   three instead of the tight ones (2·STRATA + 6).
pub fn max_rows_per_agent(scenario: &Scenario) -> u64 {
    match scenario.attack().class() {
        crate::attack::AttackClass::AttemptIndependent => 3,
        _ => MAX_ROWS_PER_AGENT,
    }
}
/// At most this many runs with float monitor violations are replayed exactly per claim.
pub const MAX_REPLAYS: usize = 3;
/// Replicates per batch in sequential mode.
pub const BATCH: u64 = 50;

/// How to run the checks.
#[derive(Debug, Clone)]
pub struct CheckConfig {
    /// R, the number of replicates (the maximum in sequential mode).
    pub replicates: u64,
    /// Family-wise level α.
    pub alpha: f64,
    /// Base seed S (replicate r uses S + r); `None`: the scenario's seed.
    pub seed: Option<u64>,
    /// (N, M) for the Proposition 3 checks; `None`: N = the windows every replicate has, M = 1.
    pub windows: Option<(u64, u64)>,
    /// Threads (`None`: all cores).
    pub threads: Option<usize>,
    /// Stop as soon as every check is decided (sequential testing with anytime-valid
    /// e-processes).
    pub until_decided: bool,
}

impl Default for CheckConfig {
    fn default() -> Self {
        Self {
            replicates: 200,
            alpha: crate::stats::DEFAULT_ALPHA,
            seed: None,
            windows: None,
            threads: None,
            until_decided: false,
        }
    }
}

/// Per-agent window outcomes of one replicate, in time order (bits, not bools).
#[derive(Debug, Clone, Default)]
pub(crate) struct AgentData {
    /// φ̂ₖ for every completed window.
    pub(crate) phi: Bits,
    /// φ̂ₖ of the windows whose budget at the start lies in stratum s.
    pub(crate) strata: Vec<Bits>,
    /// φ of the window's last attempt (eq:last-prob), per budget stratum.
    pub(crate) last_strata: Vec<Bits>,
    /// Successes among the first N windows, when the run completed N windows.
    pub(crate) prefix_hits: Option<u64>,
}

/// The independent Assumption 1 monitor on one replicate (f64).
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct A1Run {
    /// sup |Ā(τ, t)| − κ − ρ(t − τ) over the recorded intervals.
    pub(crate) excess: f64,
    /// Blocked attempts outside every recorded interval.
    pub(crate) uncovered: u64,
    /// Intervals swept.
    pub(crate) intervals: u64,
}

/// What one replicate contributes.
#[derive(Debug, Clone)]
pub(crate) struct Replicate {
    pub(crate) agents: Vec<AgentData>,
    pub(crate) t_consensus: Option<f64>,
    pub(crate) total_successes: u64,
    pub(crate) violations: [u64; 6],
    pub(crate) a1: A1Run,
    /// The optimal attacker's target: its attacked windows.
    pub(crate) attacked: Attacked,
}

/// The target's windows that the `optimal` attacker played its policy on, in one replicate.
///
/// `first` counts φ̂ = 1 over the first L attacked complete windows, where L =
/// `JamTable::guaranteed_attacks(W)` is fixed in advance by the W complete windows of the
/// horizon (attacked windows are at most `max_attack_spacing` apart, window 0 is attacked): the
/// j-th attacked window succeeds with probability V_m given everything before its start, so
/// these L outcomes are exactly i.i.d. Bernoulli(V_m) — unlike all attacked windows up to the
/// horizon, whose number depends on the outcomes through the bucket.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct Attacked {
    /// (φ̂ = 1, windows) over the first L attacked windows.
    pub(crate) first: (u64, u64),
    /// (φ̂ = 1, windows) over every attacked complete window.
    pub(crate) all: (u64, u64),
    /// Replicates with fewer than L attacked windows (never, by the spacing argument).
    pub(crate) short: u64,
}

fn stratum_of(budget: f64, kappa: f64) -> usize {
    if kappa <= 0.0 {
        return STRATA - 1;
    }
    let f = (budget / kappa).clamp(0.0, 1.0);
    ((f * STRATA as f64) as usize).min(STRATA - 1)
}

/// The label of stratum s: "b/κ ∈ [0, 1/8)" etc.
pub fn stratum_label(s: usize) -> String {
    let lo = s as f64 / STRATA as f64;
    let hi = (s + 1) as f64 / STRATA as f64;
    if s + 1 == STRATA {
        format!("b/κ ∈ [{lo}, {hi}]")
    } else {
        format!("b/κ ∈ [{lo}, {hi})")
    }
}

/// The attack intervals are materialised up to this many per run.
pub const MAX_INTERVALS: usize = 2_000_000;

thread_local! {
    /// The blocked attempt times of the last replicate run on this thread: the next one reuses
    /// the buffer (a paper-deterministic run blocks ~10⁵ attempts; growing a fresh vector for
    /// each replicate cost reallocations and page faults).
    static BLOCKED: std::cell::Cell<Vec<f64>> = const { std::cell::Cell::new(Vec::new()) };
    /// The attack intervals of the last replicate on this thread, likewise (≈ 5·10⁴ per
    /// paper-deterministic run: the recording and its copy were most of the page faults).
    static INTERVALS: std::cell::Cell<Vec<(f64, f64)>> = const { std::cell::Cell::new(Vec::new()) };
}

fn run_replicate(scenario: &Scenario, seed: u64, prefix_len: usize) -> Replicate {
    let cfg = RunOptions {
        record_windows: true,
        continue_after_settle: true,
        ..RunOptions::default()
    };
    let mut attack = Recording::with_buffers(
        scenario.build_attack::<f64>(seed),
        BLOCKED.take(),
        INTERVALS.take(),
    )
    .taking_runs();
    let out = run_against(scenario, seed, &mut attack, &cfg);
    let a1 = match scenario.attack().bound() {
        Some(b) => {
            let horizon = crate::scenario::approx(scenario.horizon());
            let iv = attack.take_intervals_until(&horizon, MAX_INTERVALS);
            let (kappa, rho) = (
                crate::scenario::approx(b.kappa()),
                crate::scenario::approx(b.rho()),
            );
            let tol = crate::exact::tolerance::BUDGET_ABS * (1.0 + horizon);
            // The blocked times come as sorted runs (the agents' in the frozen phase); a
            // recording stopped at the cap speaks only up to its last interval's end.
            let limit = iv
                .last()
                .filter(|_| iv.len() >= MAX_INTERVALS)
                .map(|l| &l.1);
            let (excess, uncovered) = assumption1::monitor_runs(
                &iv,
                &attack.blocked,
                attack.run_starts(),
                limit,
                &kappa,
                &rho,
                &tol,
            );
            let run = A1Run {
                excess: excess.value,
                uncovered: uncovered as u64,
                intervals: iv.len() as u64,
            };
            INTERVALS.set(iv);
            run
        }
        None => A1Run::default(),
    };
    let kappa = scenario
        .attack()
        .bound()
        .map(|b| crate::scenario::approx(b.kappa()))
        .unwrap_or(0.0);
    let mut agents = vec![
        AgentData {
            strata: vec![Bits::default(); STRATA],
            last_strata: vec![Bits::default(); STRATA],
            ..AgentData::default()
        };
        scenario.n()
    ];
    if let Some(w) = &out.windows {
        for (i, a) in agents.iter_mut().enumerate() {
            let bits = &w.phi_hat[i];
            a.phi = bits.clone();
            let mut hits = 0u64;
            for (k, b) in bits.iter().enumerate() {
                let s = stratum_of(w.budgets[i][k], kappa);
                a.strata[s].push(b);
                a.last_strata[s].push(w.last_phi[i].get(k));
                if k < prefix_len {
                    hits += u64::from(b);
                }
            }
            a.prefix_hits = (bits.len() >= prefix_len).then_some(hits);
        }
    }
    let mut attacked = Attacked::default();
    if let (AttackSpec::Optimal { target, table, .. }, Some(w)) = (scenario.attack(), &out.windows)
    {
        let bits = &w.phi_hat[*target];
        let complete = bits.len() as u64;
        let l = table.guaranteed_attacks(complete);
        let done: Vec<u64> = attack
            .attacked_windows()
            .iter()
            .copied()
            .filter(|&k| k < complete)
            .collect();
        let hits = |ks: &[u64]| ks.iter().filter(|&&k| bits.get(k as usize)).count() as u64;
        let first = &done[..done.len().min(l as usize)];
        attacked.first = (hits(first), first.len() as u64);
        attacked.all = (hits(&done), done.len() as u64);
        attacked.short = u64::from((first.len() as u64) < l);
    }
    BLOCKED.set(attack.into_buffer());
    let mut violations = [0u64; 6];
    for (j, c) in Claim::ALL.iter().enumerate() {
        violations[j] = out.record.count(*c);
    }
    Replicate {
        agents,
        t_consensus: out.t_consensus,
        total_successes: out.successes.iter().sum(),
        violations,
        a1,
        attacked,
    }
}

/// Run the replicates `range` of `scenario` (seeds base + r) in parallel, in order.
fn run_batch(
    scenario: &Scenario,
    base: u64,
    range: std::ops::Range<u64>,
    prefix_len: usize,
    progress: &dyn Progress,
) -> Vec<Replicate> {
    // (the replicates are collected into a Vec, so their number fits in usize)
    let len = (range.end - range.start) as usize;
    (0..len)
        .into_par_iter()
        // One task per replicate: a thread that runs out of work steals single replicates, so
        // neither waits at the end of a sweep for a chunk the other is still running.
        .with_max_len(1)
        .map(|o| {
            let r = range.start + o as u64;
            let rep = run_replicate(scenario, base.wrapping_add(r), prefix_len);
            progress.tick();
            rep
        })
        .collect()
}

/// A scenario's simulated replicates, with what its rows need; in sequential mode also the
/// rows of the last look (the stopping rule needs them).
struct Sweep {
    base: u64,
    windows: (u64, u64),
    reps: Vec<Replicate>,
    report: Option<ScenarioReport>,
}

impl Sweep {
    /// The rows, undecided.
    fn into_report(self, scenario: &Scenario, cfg: &CheckConfig) -> ScenarioReport {
        match self.report {
            Some(r) => r,
            None => evaluate(scenario, cfg, self.base, &self.reps, self.windows),
        }
    }
}

/// Simulate `scenario` and build its rows, undecided: the statistical verdicts are decided
/// once for the whole family of a report ([`verdict::decide_family`]).
fn collect_scenario(
    scenario: &Scenario,
    cfg: &CheckConfig,
    progress: &dyn Progress,
) -> ScenarioReport {
    sweep(scenario, cfg, progress).into_report(scenario, cfg)
}

/// Run the replicates of `scenario` (one progress sweep). Outside sequential mode the rows are
/// left to [`Sweep::into_report`], so that a suite builds them while the next scenario runs.
fn sweep(scenario: &Scenario, cfg: &CheckConfig, progress: &dyn Progress) -> Sweep {
    let base = cfg.seed.unwrap_or(scenario.seed());
    // Windows per replicate that every run completes (the horizon fixes them).
    let horizon = crate::scenario::approx(scenario.horizon());
    let gammas = scenario.gammas();
    let min_windows = scenario
        .deltas()
        .iter()
        .zip(&gammas)
        .map(|(d, g)| (horizon / (crate::scenario::approx(d) * *g as f64)).floor() as u64)
        .min()
        .unwrap_or(0)
        .saturating_sub(1);
    let (n_windows, m_successes) = cfg.windows.unwrap_or((min_windows.max(1), 1));
    let prefix_len = n_windows as usize;
    // When the user asks for more windows than the scenario's horizon holds, simulate the
    // communication process long enough: (N + 1)·max Δ̂ⁱ.
    let horizon_override: Option<BigRational> = cfg.windows.and_then(|(n, _)| {
        let max_hat = scenario
            .deltas()
            .iter()
            .zip(&gammas)
            .map(|(d, g)| d * BigRational::from_integer((*g).into()))
            .max()?;
        let h = max_hat * BigRational::from_integer((n + 1).into());
        (h > *scenario.horizon()).then_some(h)
    });
    // The scenario that is simulated: the same, run to the longer horizon when asked.
    let extended = horizon_override.and_then(|h| scenario.with_horizon(h).ok());
    let simulated = extended.as_ref().unwrap_or(scenario);
    progress.begin(scenario.name(), cfg.replicates);
    // Sequential mode looks at the data after R = 50, 100, 200, … replicates. Every row is then
    // tested by its betting e-process (anytime-valid by Ville's inequality), so stopping at
    // the first look that decides everything needs no split of α.
    let mut reps: Vec<Replicate> = Vec::new();
    let report = loop {
        let done = reps.len() as u64;
        let next = if cfg.until_decided {
            (done + if done == 0 { BATCH } else { done }).min(cfg.replicates)
        } else {
            cfg.replicates
        };
        reps.extend(run_batch(simulated, base, done..next, prefix_len, progress));
        if !cfg.until_decided {
            break None;
        }
        let report = evaluate(scenario, cfg, base, &reps, (n_windows, m_successes));
        if reps.len() as u64 >= cfg.replicates {
            break Some(report);
        }
        // Decided (a stopping rule only; any rule keeps the e-processes valid): every frequency
        // row with trials is refuted, vacuous or certified, or consistent with its confidence
        // sequence above the bound. Rows without trials and pathwise rows never block.
        let mut look = report.clone();
        decide_family(look.checks.iter_mut(), cfg.alpha);
        let decided = look.checks.iter().all(|c| match (c.bound(), c.verdict) {
            (None, _) => true,
            (Some(_), _) if c.trials == 0 => true,
            (Some(_), Verdict::Refuted | Verdict::Certified) => true,
            // Vacuous only because of too few trials so far: more data may refute it, so it
            // never stops the run (a bound ≤ 0 stays vacuous whatever the data).
            (Some(b), Verdict::Vacuous) => b.is_nonpositive(),
            (Some(b), Verdict::Consistent) => c.interval.is_some_and(|i| i.lo > b.approx()),
            (Some(_), Verdict::Inconclusive) => false,
        });
        if decided {
            break Some(report);
        }
    };
    progress.end();
    Sweep {
        base,
        windows: (n_windows, m_successes),
        reps,
        report,
    }
}

/// Check one scenario: its rows are one family at `cfg.alpha`.
pub fn check_scenario(scenario: &Scenario, cfg: &CheckConfig) -> ScenarioReport {
    check_scenario_with(scenario, cfg, &NoProgress)
}

/// [`check_scenario`], reporting each finished replicate to `progress`.
pub fn check_scenario_with(
    scenario: &Scenario,
    cfg: &CheckConfig,
    progress: &dyn Progress,
) -> ScenarioReport {
    let mut report = collect_scenario(scenario, cfg, progress);
    report.family_size = decide_family(report.checks.iter_mut(), cfg.alpha);
    report
}

fn evaluate(
    scenario: &Scenario,
    cfg: &CheckConfig,
    base: u64,
    reps: &[Replicate],
    (n_windows, m_successes): (u64, u64),
) -> ScenarioReport {
    let randomized = scenario.protocol() == ProtocolKind::Randomized;
    let mut checks = frequency::checks(scenario, cfg, reps, (n_windows, m_successes));
    // No verdict may rest on float error: where f64 cannot resolve the scenario's time scales
    // (scenario::precision), the frequency rows are inconclusive, never refuted.
    if let Some(why) = scenario.float_unresolved() {
        for c in &mut checks {
            c.unresolved = Some(why.clone());
        }
    }
    // Pathwise claims, with exact replays of runs whose float monitors fired.
    // The control-law claims (Lemma 1, Theorem 1's steps) are about the paper's ternary law
    // with holds; the self-triggered baseline only keeps Assumption 1 and the bookkeeping.
    for (j, claim) in Claim::ALL.iter().enumerate() {
        if randomized || matches!(claim, Claim::Assumption1 | Claim::Consensus) {
            checks.push(pathwise::pathwise(scenario, base, reps, j, *claim));
        }
    }
    if scenario.attack().bound().is_some() {
        checks.push(pathwise::assumption1_independent(scenario, base, reps));
    }
    // Consensus within the horizon (Theorems 2 and 4 say: almost surely, eventually).
    let reached = reps.iter().filter(|r| r.t_consensus.is_some()).count() as u64;
    let times: Vec<f64> = reps.iter().filter_map(|r| r.t_consensus).collect();
    let summary = Summary::of(&times, cfg.alpha);
    checks.push(pathwise::consensus_check(scenario, base, reps, reached));
    ScenarioReport::new(
        scenario,
        base,
        reps.len() as u64,
        (n_windows, m_successes),
        checks,
        summary,
    )
}

/// Check every scenario of a suite with a dedicated thread pool. Every statistical row of every
/// scenario is one family at `cfg.alpha`: the exit status and the "nothing refuted" line cover
/// all of them. The report does not depend on the number of threads.
///
/// # Errors
/// When the thread pool cannot be built.
pub fn check_suite(
    scenarios: &[Scenario],
    cfg: &CheckConfig,
) -> Result<CheckReport, rayon::ThreadPoolBuildError> {
    check_suite_with(scenarios, cfg, &NoProgress)
}

/// [`check_suite`], reporting progress (one sweep per scenario) to `progress`. The scenarios run
/// one after the other (each sweep's replicates in parallel) so that the sweeps do not overlap.
///
/// # Errors
/// The thread pool could not be built.
pub fn check_suite_with(
    scenarios: &[Scenario],
    cfg: &CheckConfig,
    progress: &dyn Progress,
) -> Result<CheckReport, rayon::ThreadPoolBuildError> {
    let mut builder = rayon::ThreadPoolBuilder::new();
    if let Some(t) = cfg.threads {
        builder = builder.num_threads(t);
    }
    let pool = builder.build()?;
    // The sweeps run one after the other; each scenario's rows (exact bounds, e-processes: one
    // task per scenario) are built while the next scenario's replicates run, so that the
    // threads never wait for that sequential part but at the end.
    let mut built: Vec<Option<ScenarioReport>> = scenarios.iter().map(|_| None).collect();
    pool.install(|| {
        rayon::scope(|s| {
            for (slot, scenario) in built.iter_mut().zip(scenarios) {
                let swept = sweep(scenario, cfg, progress);
                s.spawn(move |_| *slot = Some(swept.into_report(scenario, cfg)));
            }
        })
    });
    let mut reports: Vec<ScenarioReport> = built
        .into_iter()
        .map(|r| r.expect("every scenario's rows are built"))
        .collect();
    let m = pool.install(|| {
        decide_family(
            reports.iter_mut().flat_map(|r| r.checks.iter_mut()),
            cfg.alpha,
        )
    });
    for r in &mut reports {
        r.family_size = m;
    }
    Ok(CheckReport::new(cfg.alpha, m, reports))
}
