//! The claims checked on every simulated path, and the record of their violations.
//!
//! With πⁱ(t) the latest attempt time tₖⁱ ≤ t with φₖⁱ = 1 and |aveⁱ(tₖⁱ)| ≥ ε (the set Kⁱ of
//! Theorem:consensus's proof) and gⁱ(t) = 1[t − πⁱ(t) < Tⁱ] (= 1[t ∈ 𝒯ⁱ]):
//!
//! ```text
//! lemma1            |uⁱ| = 1 on [πⁱ, πⁱ + Tⁱ)                                     (KeyLemma)
//! sign_consistency  uⁱ ≠ 0 ⇒ uⁱ = sign(aveⁱ) and |aveⁱ(t)| ≥ ε − 2dⁱ(t − πⁱ(t))    (eq:res1)
//! lyapunov          V(x(t)) ≤ V(x(0)) − α ∫₀ᵗ Σ gⁱ,  α = minᵢ(ε − 2dⁱTⁱ)      (eq:integral-ineq)
//! active_time       ∫₀ᵗ Σ gⁱ ≤ V(x(0))/α                                    (eq:epsilon-integral)
//! assumption1       b(t) ≥ 0 at the end of every attack interval    (eq:attack-duration-condition)
//! consensus         at t_C and at settle, aveⁱ recomputed from x satisfies |aveⁱ| ≤ ε  (eq:finalset)
//! ```
//! Both sides of sign_consistency are linear on each piece where no uʲ (j ∈ Nᵢ ∪ {i}) changes, so
//! it is checked at the ends of the pieces; V + αG is convex on each piece between events (V'' =
//! uᵀLu ≥ 0), so the Lyapunov inequality is checked at event times.
use std::fmt;

/// A claim of the paper checked by a monitor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Claim {
    /// KeyLemma.
    Lemma1,
    /// Sign consistency in Theorem:consensus's proof (eq:res1).
    SignConsistency,
    /// eq:integral-ineq.
    Lyapunov,
    /// eq:epsilon-integral.
    ActiveTime,
    /// Assumption 1.
    Assumption1,
    /// The consensus bookkeeping (x ∈ D_ε at t_C and at settle).
    Consensus,
}

impl Claim {
    /// Every claim, in report order.
    pub const ALL: [Claim; 6] = [
        Claim::Lemma1,
        Claim::SignConsistency,
        Claim::Lyapunov,
        Claim::ActiveTime,
        Claim::Assumption1,
        Claim::Consensus,
    ];

    /// The monitor's name (`lemma1`, `sign_consistency`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Lemma1 => "lemma1",
            Self::SignConsistency => "sign_consistency",
            Self::Lyapunov => "lyapunov",
            Self::ActiveTime => "active_time",
            Self::Assumption1 => "assumption1",
            Self::Consensus => "consensus",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Claim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One violation: which claim, when, which agent (0-based), and the values involved.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation<S> {
    /// The claim.
    pub claim: Claim,
    /// When.
    pub time: S,
    /// The agent (0-based), when the claim is about one agent.
    pub agent: Option<usize>,
    /// The values involved.
    pub detail: String,
}

/// Violations kept (at most `cap` per claim) and counted (all of them).
#[derive(Debug, Clone)]
pub struct Record<S> {
    cap: usize,
    kept: Vec<Violation<S>>,
    counts: [u64; 6],
}

impl<S> Record<S> {
    /// Keep at most `cap` violations of each claim.
    pub fn new(cap: usize) -> Self {
        Self {
            cap,
            kept: Vec::new(),
            counts: [0; 6],
        }
    }

    /// Record a violation.
    pub fn push(
        &mut self,
        claim: Claim,
        time: S,
        agent: Option<usize>,
        detail: impl FnOnce() -> String,
    ) {
        let c = &mut self.counts[claim.index()];
        *c += 1;
        if *c as usize <= self.cap {
            self.kept.push(Violation {
                claim,
                time,
                agent,
                detail: detail(),
            });
        }
    }

    /// How many violations of `claim` occurred (kept or not).
    pub fn count(&self, claim: Claim) -> u64 {
        self.counts[claim.index()]
    }

    /// Total number of violations.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// The kept violations, in the order found.
    pub fn violations(&self) -> &[Violation<S>] {
        &self.kept
    }

    /// Take the kept violations.
    pub fn into_violations(self) -> Vec<Violation<S>> {
        self.kept
    }
}
