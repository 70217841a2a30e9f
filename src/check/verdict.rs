//! One check: a claim of the paper (or ours) next to what the simulator measured, the test
//! that produced its verdict, and the verdict.
//!
//! # Verdicts
//! ```text
//! certified     settled by exact computation: an exact (certified) probability of the event for
//!               the scenario's attacker is ≥ the bound ([`Check::certify`]). A proof, not a test.
//! refuted       the evidence against the claim passes the family-wise level α (frequency rows),
//!               or an exact replay / certificate exhibits a violating path (pathwise rows).
//!               JSON alias for one release: "violated".
//! consistent    not refuted, and refutable: some outcome of this many trials would have refuted
//!               it. `power` gives the smallest shortfall δ below the bound that this run detects
//!               with probability ≥ 0.9. JSON alias for one release: "holds".
//! vacuous       no outcome of this many trials could refute it at α (or the bound is ≤ 0);
//!               `trials_needed` gives the trials that would be needed, at the same level α.
//! inconclusive  no trials (an empty budget stratum), or float monitor violations that could not
//!               be replayed exactly.
//! ```
//!
//! # Tests (the `test` field)
//! ```text
//! exact_binomial        independent trials: p = P[Bin(n, b) ≤ k] (certified), Clopper–Pearson
//! betting               ordered windows: p = 1/sup Wₜ of the test supermartingale of
//!                       stats::betting (valid under dependence, optional stopping, selection)
//! betting_final         the same supermartingale stopped at the end (only totals known)
//! exact_probability     an exact probability was compared with the bound
//! exact_replay          pathwise: flagged float runs replayed in exact rationals
//! certificate           consensus: an attacker that provably blocks every attempt
//! ```
//!
//! # One family per report
//! Every frequency row with a positive bound that is not settled exactly is one hypothesis of
//! the family, whatever its data (vacuous and empty rows included, so the family does not depend
//! on the data). Holm's procedure at `family_alpha` over all of them (every scenario of the run)
//! controls the family-wise error rate: each p-value is valid (exact binomial, or Ville's
//! inequality), and Holm needs no independence between them. A vacuous verdict is judged at α,
//! the most lenient level Holm can ever use, and `trials_needed` is computed at that same α.
//! Power is computed at α/m (the strictest Holm level), so the shortfall it quotes is detected
//! whatever the other rows do.

use crate::exact::certified::Certified;
use crate::exact::Interval;
use crate::stats::betting::{betting_windows_needed, POWER_PROBABILITY};
use crate::stats::{
    betting_power, binomial_power, clopper_pearson, lower_tail_pvalue, trials_to_refute, EProcess,
    PValue, Power,
};
use num_bigint::BigInt;
use rayon::prelude::*;
use serde::Serialize;
use std::collections::HashMap;
use std::fmt;
use std::sync::Mutex;

/// The outcome of a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// Settled by exact computation.
    Certified,
    /// The evidence contradicts the claim at the family-wise level α (or a path violates it).
    Refuted,
    /// Not refuted, and refutable by some outcome of this many trials.
    Consistent,
    /// No outcome of this many trials could refute it.
    Vacuous,
    /// No test was possible.
    Inconclusive,
}

impl Verdict {
    /// The name of the verdict before the `certified`/`refuted`/`consistent` vocabulary (kept in
    /// JSON as `verdict_alias` for one release).
    pub fn alias(self) -> Option<&'static str> {
        match self {
            Self::Refuted => Some("violated"),
            Self::Consistent => Some("holds"),
            _ => None,
        }
    }
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Certified => "certified",
            Self::Refuted => "refuted",
            Self::Consistent => "consistent",
            Self::Vacuous => "vacuous",
            Self::Inconclusive => "inconclusive",
        })
    }
}

/// The procedure that produced a row's verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum TestKind {
    /// Certified exact binomial test: independent trials (one per run, or attack-independent
    /// windows: proofs/prop1-improved.md).
    ExactBinomial,
    /// Certified two-sided exact binomial test of a claimed value (i.i.d. trials:
    /// `worst_case_exact`, check::two_sided).
    ExactTwoSided,
    /// Betting test supermartingale over the ordered windows (stats::betting).
    Betting,
    /// The same, stopped at the end: only the totals were available.
    BettingFinal,
    /// An exact probability compared with the bound.
    ExactProbability,
    /// Pathwise: exact replays of the runs whose float monitors fired.
    ExactReplay,
    /// Pathwise: a structural certificate (an attacker that blocks every attempt).
    Certificate,
}

impl TestKind {
    /// The name in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::ExactBinomial => "exact_binomial",
            Self::ExactTwoSided => "exact_two_sided",
            Self::Betting => "betting",
            Self::BettingFinal => "betting_final",
            Self::ExactProbability => "exact_probability",
            Self::ExactReplay => "exact_replay",
            Self::Certificate => "certificate",
        }
    }
}

/// What kind of claim a check tests.
#[derive(Debug, Clone, PartialEq)]
pub enum Kind {
    /// A lower bound on a probability, tested against k successes in n trials.
    Frequency {
        /// The lower bound.
        bound: Certified,
    },
    /// A claim that must hold on every path.
    Pathwise {
        /// Runs whose float monitors fired.
        float_violations: u64,
        /// Of those replayed exactly, how many kept a violation.
        confirmed: u64,
        /// How many were replayed exactly.
        replayed: u64,
        /// A counterexample (replicate, seed, time, agent, detail) from an exact replay.
        counterexample: Option<Counterexample>,
    },
}

/// A path on which a claim fails, reproducible with `jamcheck simulate --seed`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Counterexample {
    /// Replicate index r (seed S + r).
    pub replicate: u64,
    /// The seed to replay it with.
    pub seed: u64,
    /// When (approximate decimal of the exact time).
    pub time: f64,
    /// The agent (1-based), if any.
    pub agent: Option<usize>,
    /// The values involved.
    pub detail: String,
}

/// The interval shown next to a row, matching its test.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ShownInterval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// The one-sided level of each end.
    pub level: f64,
    /// `clopper_pearson` (i.i.d. trials) or `confidence_sequence` (betting, anytime-valid, for
    /// the average conditional probability).
    pub kind: &'static str,
}

/// One row of a report.
#[derive(Debug, Clone)]
pub struct Check {
    /// Scenario name.
    pub scenario: String,
    /// Claim name (`lemma2`, `prop1`, `lemma1`, …).
    pub claim: String,
    /// Agent (1-based), when per agent.
    pub agent: Option<usize>,
    /// Budget stratum, when stratified.
    pub stratum: Option<String>,
    /// What is tested.
    pub kind: Kind,
    /// Successes k.
    pub successes: u64,
    /// Trials n.
    pub trials: u64,
    /// The test that decides the row.
    pub test: TestKind,
    /// The e-process of betting rows.
    pub eprocess: Option<EProcess>,
    /// The certified binomial p-value (exact_binomial rows with trials).
    pub pvalue: Option<PValue>,
    /// An f64 upper bound of the p-value handed to Holm (family members only).
    pub p_upper: Option<f64>,
    /// A certified lower bound of ln sup e (betting rows).
    pub log_e: Option<f64>,
    /// An exact probability of the event, when one is known (the `certified` hook).
    pub exact: Option<Certified>,
    /// The level the p-value was compared with (set by Holm).
    pub level: f64,
    /// The interval matching the test, at `level`.
    pub interval: Option<ShownInterval>,
    /// The verdict.
    pub verdict: Verdict,
    /// The power of the test at α/m (frequency rows), or against a per-run violation
    /// probability (pathwise rows).
    pub power: Option<Power>,
    /// log10(p̂/bound) for frequency claims that are consistent.
    pub tightness_log10: Option<f64>,
    /// Trials that would be needed for the bound to be refutable at α (vacuous rows).
    pub trials_needed: Option<Interval>,
    /// A sentence for the reader.
    pub note: String,
    /// Why the fast f64 engine cannot be trusted for this row's data (the scenario's time
    /// scales are below its resolution, `scenario::precision`): the row is then inconclusive
    /// and outside the family, never refuted on float error.
    pub unresolved: Option<String>,
}

impl Check {
    /// A frequency check before the multiple-testing step: `(successes, trials)` observed.
    /// Without the order of the trials the row is tested by the betting supermartingale stopped
    /// at the end ([`TestKind::BettingFinal`]), which is valid for dependent windows and
    /// conditional claims; [`Check::with_path`] and [`Check::exact_binomial`] refine it.
    pub fn frequency(
        scenario: &str,
        claim: &str,
        agent: Option<usize>,
        stratum: Option<String>,
        bound: Certified,
        (successes, trials): (u64, u64),
        note: impl Into<String>,
    ) -> Self {
        Self {
            scenario: scenario.into(),
            claim: claim.into(),
            agent,
            stratum,
            kind: Kind::Frequency { bound },
            successes,
            trials,
            test: TestKind::BettingFinal,
            eprocess: Some(EProcess::from_counts(successes, trials)),
            pvalue: None,
            p_upper: None,
            log_e: None,
            exact: None,
            level: f64::NAN,
            interval: None,
            verdict: Verdict::Inconclusive,
            power: None,
            tightness_log10: None,
            trials_needed: None,
            note: note.into(),
            unresolved: None,
        }
    }

    /// Test with the ordered outcomes (windows in time order, runs in seed order).
    pub fn with_path(mut self, e: EProcess) -> Self {
        self.successes = e.successes();
        self.trials = e.trials();
        self.test = TestKind::Betting;
        self.eprocess = Some(e);
        self
    }

    /// Test with the exact binomial test: only where the trials are independent with success
    /// probability ≥ the bound each (one trial per run; attack-independent windows).
    pub fn exact_binomial(mut self) -> Self {
        self.test = TestKind::ExactBinomial;
        self.eprocess = None;
        if let Kind::Frequency { bound } = &self.kind {
            self.pvalue = (self.trials > 0 && bound.is_positive())
                .then(|| lower_tail_pvalue(bound, self.successes, self.trials));
        }
        self
    }

    /// Test a claimed *value* with the two-sided exact test (i.i.d. trials only): `p_upper` is
    /// an f64 certainly ≥ the two-sided p-value, `shown` the smaller tail.
    pub fn exact_two_sided(mut self, p_upper: f64, shown: PValue) -> Self {
        self.test = TestKind::ExactTwoSided;
        self.eprocess = None;
        self.pvalue = Some(shown);
        self.p_upper = Some(p_upper);
        self
    }

    /// The `certified` hook: an exact (certified) probability of the row's event for the
    /// scenario's attacker. The verdict then compares it with the bound directly: `certified`
    /// when it is certainly ≥ the bound, `refuted` when certainly below, and the statistical
    /// test otherwise. Such rows leave the statistical family.
    pub fn certify(mut self, exact: Certified) -> Self {
        self.exact = Some(exact);
        self
    }

    /// A pathwise claim (bound 1) with its verdict already decided.
    pub fn pathwise(
        scenario: &str,
        claim: &str,
        kind: Kind,
        (successes, trials): (u64, u64),
        verdict: Verdict,
        note: String,
    ) -> Self {
        let level = crate::stats::DEFAULT_ALPHA;
        let interval = (trials > 0).then(|| {
            let ci = clopper_pearson(successes, trials, 2.0 * level);
            ShownInterval {
                lo: ci.lo,
                hi: ci.hi,
                level,
                kind: "clopper_pearson",
            }
        });
        Self {
            scenario: scenario.into(),
            claim: claim.into(),
            agent: None,
            stratum: None,
            kind,
            successes,
            trials,
            test: TestKind::ExactReplay,
            eprocess: None,
            pvalue: None,
            p_upper: None,
            log_e: None,
            exact: None,
            level: f64::NAN,
            interval,
            verdict,
            power: path_power(trials),
            tightness_log10: None,
            trials_needed: None,
            note,
            unresolved: None,
        }
    }

    /// The bound of a frequency check.
    pub fn bound(&self) -> Option<&Certified> {
        match &self.kind {
            Kind::Frequency { bound } => Some(bound),
            Kind::Pathwise { .. } => None,
        }
    }

    /// Settle the row without a test when possible (exact probability, bound ≤ 0); else
    /// compute its p-value upper bound. Returns whether the row is a member of the statistical
    /// family.
    pub fn prepare(&mut self) -> bool {
        let Kind::Frequency { bound } = &self.kind else {
            return false;
        };
        if let Some(why) = &self.unresolved {
            self.verdict = Verdict::Inconclusive;
            self.note = format!("f64 cannot be trusted here ({why}); {}", self.note);
            return false;
        }
        if let Some(p) = &self.exact {
            let (lo_p, hi_b) = (p.enclosure().lo(), bound.enclosure().hi());
            let (hi_p, lo_b) = (p.enclosure().hi(), bound.enclosure().lo());
            if lo_p >= hi_b {
                self.test = TestKind::ExactProbability;
                self.verdict = Verdict::Certified;
                self.note = format!(
                    "exact probability ≈ {:.6e} ≥ the bound; {}",
                    p.approx(),
                    self.note
                );
                return false;
            }
            if hi_p < lo_b {
                self.test = TestKind::ExactProbability;
                self.verdict = Verdict::Refuted;
                self.note = format!(
                    "exact probability ≈ {:.6e} < the bound; {}",
                    p.approx(),
                    self.note
                );
                return false;
            }
        }
        if bound.is_nonpositive() {
            self.verdict = Verdict::Vacuous;
            self.note = format!("bound ≤ 0; {}", self.note);
            return false;
        }
        self.p_upper = Some(match self.test {
            TestKind::ExactTwoSided => self.p_upper.unwrap_or(1.0),
            TestKind::ExactBinomial => self.pvalue.as_ref().map(PValue::hi_up).unwrap_or(1.0),
            _ => match &self.eprocess {
                Some(e) if self.trials > 0 => {
                    let ev = e.evidence(bound);
                    self.log_e = Some(ev.log_e_lo);
                    ev.pvalue_up
                }
                _ => 1.0,
            },
        });
        true
    }

    /// Decide a family member: Holm `rejected` it at `level`; `alpha` is the family-wise level
    /// and `family` the number of members.
    pub fn decide(&mut self, rejected: bool, level: f64, alpha: f64, family: usize) {
        self.decide_with(rejected, level, alpha, family, &BoundFacts::default());
    }

    /// [`Check::decide`], taking what depends on the row's bound and trials alone from `facts`.
    fn decide_with(
        &mut self,
        rejected: bool,
        level: f64,
        alpha: f64,
        family: usize,
        facts: &BoundFacts,
    ) {
        self.level = level;
        let Kind::Frequency { bound } = &self.kind else {
            return;
        };
        let bound = bound.clone();
        let b = bound.approx();
        let strict = alpha / family.max(1) as f64;
        if self.trials > 0 {
            self.interval = Some(self.shown_interval(level));
        }
        if self.trials == 0 {
            self.verdict = Verdict::Inconclusive;
            self.note = format!("no trials observed; {}", self.note);
            return;
        }
        let key = FactsKey::new(self.test, &bound, self.trials, alpha, family);
        let refutable = facts.refutable(&key, &bound);
        if !refutable {
            self.verdict = Verdict::Vacuous;
            self.trials_needed = facts.trials_needed(&key, &bound);
            self.note = format!(
                "no outcome of {} trials could refute it at α = {alpha}{}; {}",
                self.trials,
                self.trials_needed
                    .as_ref()
                    .map(|n| format!(" (needs ≈ {} trials at α)", n.sci_hi(4)))
                    .unwrap_or_default(),
                self.note
            );
            return;
        }
        self.power = facts.power(&key, b, strict);
        if rejected {
            self.verdict = Verdict::Refuted;
            return;
        }
        self.verdict = Verdict::Consistent;
        if let Some(lb) = bound.log10_approx() {
            let phat = self.successes as f64 / self.trials as f64;
            let (est, what) = if self.successes > 0 {
                (phat, "")
            } else {
                (
                    self.interval.map(|c| c.hi).unwrap_or(1.0),
                    " (upper confidence limit: 0 hits)",
                )
            };
            self.tightness_log10 = Some(est.log10() - lb);
            if !what.is_empty() {
                self.note = format!("tightness uses the{what}; {}", self.note);
            }
        }
    }

    fn shown_interval(&self, level: f64) -> ShownInterval {
        match (&self.test, &self.eprocess) {
            (TestKind::ExactBinomial | TestKind::ExactTwoSided, _) | (_, None) => {
                let ci = clopper_pearson(self.successes, self.trials, (2.0 * level).min(0.999));
                ShownInterval {
                    lo: ci.lo,
                    hi: ci.hi,
                    level,
                    kind: "clopper_pearson",
                }
            }
            (_, Some(e)) => ShownInterval {
                lo: e.lower_confidence(level),
                hi: e.upper_confidence(level),
                level,
                kind: "confidence_sequence",
            },
        }
    }
}

/// A row's test, bound, trials and family (α, m): everything the [`BoundFacts`] of a row
/// depend on.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
struct FactsKey {
    test: TestKind,
    /// The bound's exact value (numerator, denominator) and its enclosure: all of a
    /// [`Certified`].
    bound: (Option<(BigInt, BigInt)>, Interval),
    trials: u64,
    alpha: u64,
    family: usize,
}

impl FactsKey {
    fn new(test: TestKind, bound: &Certified, trials: u64, alpha: f64, family: usize) -> Self {
        Self {
            test,
            bound: (
                bound
                    .exact_value()
                    .map(|r| (r.numer().clone(), r.denom().clone())),
                bound.enclosure().clone(),
            ),
            trials,
            alpha: alpha.to_bits(),
            family,
        }
    }
}

/// Facts remembered per [`FactsKey`].
type Memo<T> = Mutex<HashMap<FactsKey, T>>;

/// What a row's verdict takes from its test, bound, trials and family alone, not from its data
/// or its Holm level: whether some outcome of n trials could refute the bound at α, the trials
/// it would need, and the power at α/m. A family tests one bound on many rows (about 20 per
/// agent: every stratum of every agent), so [`decide_family`] computes each distinct key once
/// (the certified tails and logarithms of the first two are the costly part of a vacuous row);
/// the remembered values are the computed ones, since each is a function of its key.
#[derive(Debug, Default)]
struct BoundFacts {
    refutable: Memo<bool>,
    trials_needed: Memo<Option<Interval>>,
    power: Memo<Option<Power>>,
}

/// `f()`, remembered in `memo` under `key` (computed outside the lock: two threads may both
/// compute a key, with the same value).
fn remembered<T: Clone>(memo: &Memo<T>, key: &FactsKey, f: impl FnOnce() -> T) -> T {
    let lock = || memo.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(v) = lock().get(key) {
        return v.clone();
    }
    let v = f();
    lock().insert(key.clone(), v.clone());
    v
}

impl BoundFacts {
    /// Whether any outcome of n trials refutes `bound` at the most lenient level, α.
    fn refutable(&self, key: &FactsKey, bound: &Certified) -> bool {
        remembered(&self.refutable, key, || {
            refutable_computed(key.test, bound, key.trials, f64::from_bits(key.alpha))
        })
    }

    /// The trials a vacuous row would need at α (they do not depend on its trials).
    fn trials_needed(&self, key: &FactsKey, bound: &Certified) -> Option<Interval> {
        let key = FactsKey {
            trials: 0,
            ..key.clone()
        };
        remembered(&self.trials_needed, &key, || {
            trials_needed_computed(key.test, bound, f64::from_bits(key.alpha))
        })
    }

    /// The power at `strict` = α/m against `b`, the bound's approximation.
    fn power(&self, key: &FactsKey, b: f64, strict: f64) -> Option<Power> {
        remembered(&self.power, key, || {
            power_computed(key.test, b, key.trials, strict)
        })
    }
}

/// [`BoundFacts::refutable`], computed.
fn refutable_computed(test: TestKind, bound: &Certified, trials: u64, alpha: f64) -> bool {
    match test {
        TestKind::ExactBinomial => lower_tail_pvalue(bound, 0, trials).certainly_at_most(alpha),
        // Two-sided: 0 hits refute when 2·P[Bin(n, v) = 0] ≤ α (or n hits by symmetry).
        TestKind::ExactTwoSided => {
            let one_sided = alpha / 2.0;
            lower_tail_pvalue(bound, 0, trials).certainly_at_most(one_sided)
                || bound.exact_value().is_some_and(|v| {
                    let flip =
                        Certified::exact(num_rational::BigRational::from_integer(1.into()) - v);
                    lower_tail_pvalue(&flip, 0, trials).certainly_at_most(one_sided)
                })
        }
        _ => EProcess::refutable(bound, trials, alpha),
    }
}

/// [`BoundFacts::trials_needed`], computed.
fn trials_needed_computed(test: TestKind, bound: &Certified, alpha: f64) -> Option<Interval> {
    match test {
        TestKind::ExactBinomial => trials_to_refute(bound, alpha),
        TestKind::ExactTwoSided => trials_to_refute(bound, alpha / 2.0),
        _ => betting_windows_needed(bound, alpha),
    }
}

/// [`BoundFacts::power`], computed.
fn power_computed(test: TestKind, b: f64, trials: u64, strict: f64) -> Option<Power> {
    match test {
        TestKind::ExactBinomial => binomial_power(b, trials, strict),
        // Shortfalls below the value, by the lower tail at half the level.
        TestKind::ExactTwoSided => binomial_power(b, trials, strict / 2.0),
        _ => betting_power(b, trials, strict),
    }
}

/// Pathwise power: with R independent runs, a claim violated on a run with probability p is
/// caught with probability 1 − (1 − p)^R ≥ 0.9 iff p ≥ 1 − 0.1^{1/R}.
fn path_power(runs: u64) -> Option<Power> {
    (runs > 0).then(|| Power {
        shortfall: -((1.0 - POWER_PROBABILITY).ln() / runs as f64).exp_m1(),
        level: 0.0,
    })
}

/// Decide every frequency row of `checks` as one family at level `alpha` (Holm over the
/// p-values of every member); returns the family size m.
pub fn decide_family<'a>(checks: impl IntoIterator<Item = &'a mut Check>, alpha: f64) -> usize {
    // Each row's p-value and verdict depend on that row alone (exact tails, certified
    // logarithms: the costly part), so they run in parallel; Holm's step-down in between sees
    // the p-values in row order.
    let mut rows: Vec<&mut Check> = checks.into_iter().collect();
    // (one task per row: their costs differ by orders of magnitude, so that a thread which
    // runs out of rows steals single ones)
    let member: Vec<bool> = rows
        .par_iter_mut()
        .with_max_len(1)
        .map(|c| c.prepare())
        .collect();
    let mut members: Vec<&mut Check> = rows
        .into_iter()
        .zip(member)
        .filter_map(|(c, m)| m.then_some(c))
        .collect();
    let pv: Vec<f64> = members.iter().map(|c| c.p_upper.unwrap_or(1.0)).collect();
    let holm = crate::stats::holm_reject(&pv, alpha);
    let m = members.len();
    let facts = BoundFacts::default();
    members
        .par_iter_mut()
        .with_max_len(1)
        .zip(holm)
        .for_each(|(c, (rejected, level))| c.decide_with(rejected, level, alpha, m, &facts));
    m
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;

    fn c(p: i64, q: i64) -> Certified {
        Certified::exact(BigRational::new(p.into(), q.into()))
    }

    /// The `certified` hook: an exact probability above the bound settles the row without a
    /// test, below it refutes it; neither joins the family.
    #[test]
    fn exact_probabilities_settle_rows() {
        let mut rows = [
            Check::frequency("s", "x", None, None, c(1, 5), (0, 0), "").certify(c(1, 4)),
            Check::frequency("s", "y", None, None, c(1, 5), (100, 100), "").certify(c(1, 6)),
            Check::frequency("s", "z", None, None, c(1, 5), (30, 100), ""),
        ];
        let m = decide_family(rows.iter_mut(), 1e-3);
        assert_eq!(m, 1);
        assert_eq!(rows[0].verdict, Verdict::Certified);
        assert_eq!(rows[1].verdict, Verdict::Refuted);
        assert_eq!(rows[1].test, TestKind::ExactProbability);
        assert_eq!(rows[2].verdict, Verdict::Consistent);
    }

    /// Vacuity and trials_needed at the same level α: 0 hits in n trials against b = 1/10
    /// refutes at α = 10⁻³ iff 0.9ⁿ ≤ 10⁻³ iff n ≥ 65.56…, i.e. n ≥ 66 (binomial).
    #[test]
    fn vacuity_and_trials_needed_agree() {
        for (n, vacuous) in [(65u64, true), (66, false)] {
            let mut rows =
                [Check::frequency("s", "x", None, None, c(1, 10), (0, n), "").exact_binomial()];
            decide_family(rows.iter_mut(), 1e-3);
            assert_eq!(rows[0].verdict == Verdict::Vacuous, vacuous, "{n}");
            if vacuous {
                let need = rows[0].trials_needed.as_ref().unwrap();
                let expect = 1e-3f64.ln() / 0.9f64.ln();
                assert!(
                    (need.mid_approx() - expect).abs() < 1e-9,
                    "{}",
                    need.mid_approx()
                );
            } else {
                assert_eq!(rows[0].verdict, Verdict::Refuted);
            }
        }
    }

    /// The facts a family remembers per (test, bound, trials) are the ones each row computes
    /// alone: a family of rows that repeat bounds and trials (the binomial test's vacuity
    /// threshold 65/66 at 1/10 from `vacuity_and_trials_needed_agree`, the betting test's on
    /// the same bounds and trials, an enclosed bound and an exact one with the same
    /// enclosure) decided by [`decide_family`] is, row by row, the same as each row decided
    /// by [`Check::decide`] at its Holm level.
    #[test]
    fn remembered_facts_are_the_computed_ones() {
        let enclosed = |p: i64, q: i64| Certified::enclosed(c(p, q).enclosure().clone());
        let path = |k: u64, n: u64| {
            let mut e = EProcess::new();
            (0..n).for_each(|i| e.push(i < k));
            e
        };
        let mut rows = Vec::new();
        for round in 0..3u64 {
            for (bound, n) in [
                (c(1, 10), 65),
                (c(1, 10), 66),
                (enclosed(1, 10), 66),
                (c(1, 3), 20),
                (enclosed(1, 3), 20),
                (c(9, 2048), 300),
                (c(1, 2), 1),
                (c(1, 2), 12),
                (c(1, 2), 13),
                (c(1, 2), 40),
                (enclosed(1, 3), 60),
            ] {
                for k in [0, n / 3, n] {
                    let row = Check::frequency("s", "x", None, None, bound.clone(), (k, n), "");
                    rows.push(row.clone().exact_binomial());
                    rows.push(row.clone().with_path(path(k, n)));
                    if round == 0 {
                        rows.push(row);
                    }
                }
            }
        }
        let mut alone = rows.clone();
        let m = decide_family(rows.iter_mut(), 1e-3);
        let members: Vec<&mut Check> = alone
            .iter_mut()
            .filter_map(|c| c.prepare().then_some(c))
            .collect();
        let pv: Vec<f64> = members.iter().map(|c| c.p_upper.unwrap_or(1.0)).collect();
        assert_eq!(members.len(), m);
        for (c, (rejected, level)) in members
            .into_iter()
            .zip(crate::stats::holm_reject(&pv, 1e-3))
        {
            c.decide(rejected, level, 1e-3, m);
        }
        let verdicts = |rows: &[Check], v: Verdict| rows.iter().filter(|c| c.verdict == v).count();
        let counts =
            [Verdict::Vacuous, Verdict::Refuted, Verdict::Consistent].map(|v| verdicts(&rows, v));
        assert!(
            counts[0] > 20 && counts[1] > 5 && counts[2] > 5,
            "{counts:?}"
        );
        for (k, (a, b)) in rows.iter().zip(&alone).enumerate() {
            assert_eq!(format!("{a:?}"), format!("{b:?}"), "row {k}");
        }
    }

    /// Empty strata are inconclusive, and pathwise rows quote their power 1 − 0.1^{1/R}.
    #[test]
    fn empty_rows_and_pathwise_power() {
        let mut rows = [Check::frequency("s", "x", None, None, c(1, 10), (0, 0), "")];
        decide_family(rows.iter_mut(), 1e-3);
        assert_eq!(rows[0].verdict, Verdict::Inconclusive);
        let p = path_power(10).unwrap().shortfall;
        assert!((1.0 - (1.0 - p).powi(10) - 0.9).abs() < 1e-12);
    }
}
