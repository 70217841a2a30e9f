//! One check: a claim of the paper (or ours) next to what the simulator measured, and its
//! verdict.
//!
//! ```text
//! vacuous       bound ≤ 0, or (1 − b)^n > α: not even 0 hits in n trials could contradict it
//! violated      the certified p-value P[Bin(n, b) ≤ k] is below its Holm level
//!               (equivalently the exact upper confidence limit at that level is below b)
//! holds         otherwise; tightness = log10(p̂ / b)
//! inconclusive  no trials (e.g. an empty budget stratum), or a pathwise claim whose float
//!               violations could not be replayed exactly
//! ```
//! Pathwise claims (Lemma 1, sign consistency, Lyapunov, Assumption 1, …) have bound 1 and are
//! `violated` as soon as one violation survives the exact replay.

use crate::bounds::Certified;
use crate::exact::Interval;
use crate::stats::{clopper_pearson, lower_tail_pvalue, trials_to_refute, PValue};
use serde::Serialize;
use std::fmt;

/// The outcome of a check.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Verdict {
    /// The data are consistent with the claim (and the claim was testable).
    Holds,
    /// The data contradict the claim at the family-wise level α.
    Violated,
    /// The bound is ≤ 0 or too small to be contradicted by this many trials.
    Vacuous,
    /// No test was possible.
    Inconclusive,
}

impl fmt::Display for Verdict {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Self::Holds => "holds",
            Self::Violated => "violated",
            Self::Vacuous => "vacuous",
            Self::Inconclusive => "inconclusive",
        })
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
    /// The p-value (frequency claims with trials).
    pub pvalue: Option<PValue>,
    /// The level the p-value was compared with (set by Holm).
    pub level: f64,
    /// Exact Clopper–Pearson interval at `level` (two-sided 2·level).
    pub ci: Option<(f64, f64)>,
    /// The verdict.
    pub verdict: Verdict,
    /// log10(p̂/bound) for frequency claims that hold.
    pub tightness_log10: Option<f64>,
    /// Trials that would be needed for the bound to be testable (vacuous ones).
    pub trials_needed: Option<Interval>,
    /// A sentence for the reader.
    pub note: String,
}

impl Check {
    /// A frequency check before the multiple-testing step: `(successes, trials)` observed.
    pub fn frequency(
        scenario: &str,
        claim: &str,
        agent: Option<usize>,
        stratum: Option<String>,
        bound: Certified,
        (successes, trials): (u64, u64),
        note: impl Into<String>,
    ) -> Self {
        let pvalue = (trials > 0 && bound.is_positive())
            .then(|| lower_tail_pvalue(&bound, successes, trials));
        Self {
            scenario: scenario.into(),
            claim: claim.into(),
            agent,
            stratum,
            kind: Kind::Frequency { bound },
            successes,
            trials,
            pvalue,
            level: f64::NAN,
            ci: None,
            verdict: Verdict::Inconclusive,
            tightness_log10: None,
            trials_needed: None,
            note: note.into(),
        }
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
        Self {
            scenario: scenario.into(),
            claim: claim.into(),
            agent: None,
            stratum: None,
            kind,
            successes,
            trials,
            pvalue: None,
            level: f64::NAN,
            ci: None,
            verdict,
            tightness_log10: None,
            trials_needed: None,
            note,
        }
    }

    /// The bound of a frequency check.
    pub fn bound(&self) -> Option<&Certified> {
        match &self.kind {
            Kind::Frequency { bound } => Some(bound),
            Kind::Pathwise { .. } => None,
        }
    }

    /// Decide a frequency check at its Holm level, with `alpha` the family-wise level.
    pub fn decide(&mut self, rejected: bool, level: f64, alpha: f64, family: usize) {
        self.level = level;
        let Kind::Frequency { bound } = &self.kind else {
            return;
        };
        if self.trials > 0 {
            let ci = clopper_pearson(self.successes, self.trials, (2.0 * level).min(0.999));
            self.ci = Some((ci.lo, ci.hi));
        }
        if bound.is_nonpositive() {
            self.verdict = Verdict::Vacuous;
            self.note = format!("bound ≤ 0; {}", self.note);
            return;
        }
        if self.trials == 0 {
            self.verdict = Verdict::Inconclusive;
            self.note = format!("no trials observed; {}", self.note);
            return;
        }
        // Could any outcome of n trials contradict the bound at the most lenient level α?
        let zero_hits = lower_tail_pvalue(bound, 0, self.trials);
        if !zero_hits.certainly_at_most(alpha) {
            self.verdict = Verdict::Vacuous;
            self.trials_needed = trials_to_refute(bound, alpha / family.max(1) as f64);
            self.note = format!(
                "no outcome of {} trials could contradict it{}; {}",
                self.trials,
                self.trials_needed
                    .as_ref()
                    .map(|n| format!(" (needs ≈ {} trials)", n.sci_hi(4)))
                    .unwrap_or_default(),
                self.note
            );
            return;
        }
        if rejected {
            self.verdict = Verdict::Violated;
            return;
        }
        self.verdict = Verdict::Holds;
        if let Some(lb) = bound.log10_approx() {
            let phat = self.successes as f64 / self.trials as f64;
            let (est, what) = if self.successes > 0 {
                (phat, "")
            } else {
                (
                    self.ci.map(|c| c.1).unwrap_or(1.0),
                    " (upper confidence limit: 0 hits)",
                )
            };
            self.tightness_log10 = Some(est.log10() - lb);
            if !what.is_empty() {
                self.note = format!("tightness uses the{what}; {}", self.note);
            }
        }
    }
}
