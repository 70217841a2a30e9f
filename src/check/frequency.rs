//! The frequency claims of the paper, per agent (and per attacker-budget stratum), as tests of
//! their lower bounds: betting e-processes over the ordered windows, or exact binomial tests
//! where the trials are independent (one per run; attack-independent windows).
//!
//! ```text
//! lemma2              P[φ̂ₖ = 1 | ℋ_{k−1}] ≥ 2q^γ            Lemma:Positive-prob (aware attack)
//! lemma2_last_attempt the last attempt of a window, ≥ 2q^γ   eq:last-prob (false for γ ≥ 2: E2)
//! prop1               P[φ̂ₖ = 1] ≥ 1 − ρ − κ/Δ̂               proposition:persistency_async
//! prop1_improved      P[φ̂ₖ = 1] ≥ 1 − (1 − p_det)^γ          proofs/prop1-improved.md
//! prop3_*             P[Σ_{k<N} φ̂ₖ ≥ M] ≥ tail               PropositionLowerBound
//! ```
//! Which apply is decided by the attack's [`AttackClass`]: Lemma 2's family for the
//! communication-aware attack, Proposition 1's for attacks independent of the attempts, both for
//! attackers that know the attempt times (negative controls outside the model).
use super::verdict::Check;
use super::{stratum_label, AgentData, CheckConfig, Replicate, STRATA};
use crate::attack::AttackClass;
use crate::bounds::prop3::{tail, TailKind};
use crate::bounds::{lemma2_bound, prop1_bound, prop1_improved, Certified, Window};
use crate::protocol::ProtocolKind;
use crate::scenario::Scenario;
use crate::sim::Bits;
use crate::stats::EProcess;
use num_bigint::BigUint;

/// A frequency claim checked against simulated windows.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FrequencyClaim {
    /// Lemma 2 over all windows.
    Lemma2,
    /// Lemma 2 per attacker-budget stratum at the window start.
    Lemma2Stratified,
    /// eq:last-prob, an intermediate step of Lemma 2's appendix proof.
    Lemma2LastAttempt,
    /// Proposition 3's tail (eq:LowerBoundResult) with p = 2q^γ.
    Prop3Paper,
    /// P[Bin(N, 2q^γ) ≥ M].
    Prop3Binomial,
    /// Proposition 1, p_det.
    Prop1,
    /// p_det⁺ = 1 − (1 − p_det)^γ.
    Prop1Improved,
    /// P[Bin(N, p_det⁺) ≥ M].
    Prop1ImprovedTail,
}

impl FrequencyClaim {
    /// The name in reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Lemma2 => "lemma2",
            Self::Lemma2Stratified => "lemma2_stratified",
            Self::Lemma2LastAttempt => "lemma2_last_attempt",
            Self::Prop3Paper => "prop3_paper",
            Self::Prop3Binomial => "prop3_binomial",
            Self::Prop1 => "prop1",
            Self::Prop1Improved => "prop1_improved",
            Self::Prop1ImprovedTail => "prop1_improved_tail",
        }
    }
}

/// The hook for exact probabilities of a row's event under the scenario's attacker (the
/// `certified` verdict): `None` until an exact computation for that attacker exists (the
/// worst-case MDP of `bounds::worst_case` gives one for the optimal attacker, not for these).
fn exact_probability(
    _scenario: &Scenario,
    _claim: FrequencyClaim,
    _agent: usize,
    _stratum: Option<usize>,
) -> Option<Certified> {
    None
}

/// Every frequency row of `scenario` on the replicates, undecided (the family is decided by
/// the report).
pub(super) fn checks(
    scenario: &Scenario,
    cfg: &CheckConfig,
    reps: &[Replicate],
    (n_windows, m_successes): (u64, u64),
) -> Vec<Check> {
    let name = scenario.name();
    let n = scenario.n();
    let mut checks: Vec<Check> = Vec::new();
    // The frequency claims are about the randomized protocol (Def:Communication). Against the
    // communication-aware attack the Lemma 2 family applies; against deterministic attacks
    // (Assumption:deterministic_sync) Proposition 1's. Attackers that know the attempt times
    // (clairvoyant, pinpoint: outside the paper's model) are negative controls for both.
    let randomized = scenario.protocol() == ProtocolKind::Randomized;
    let class = scenario.attack().class();
    let knows_times = class == AttackClass::KnowsAttemptTimes;
    let aware_like = (class == AttackClass::CommunicationAware || knows_times)
        && scenario.common_delta().is_some();
    let deterministic_like = class == AttackClass::AttemptIndependent || knows_times;
    // Windows are independent (given the attack) only against attacks that ignore the
    // attempts (proofs/prop1-improved.md); then the exact binomial test is valid, except in
    // sequential mode, where only the e-processes are valid at every look.
    let windows_independent = class == AttackClass::AttemptIndependent && !cfg.until_decided;
    let Some(bound) = scenario.attack().bound().filter(|_| randomized) else {
        return checks;
    };
    if !bound.within_assumption1() {
        return checks;
    }
    for i in 0..n {
        let w = Window::new(bound, &scenario.deltas()[i]);
        let ordered = |pick: &dyn Fn(&AgentData) -> &Bits| -> EProcess {
            let mut e = EProcess::new();
            for r in reps {
                for b in pick(&r.agents[i]).iter() {
                    e.push(b);
                }
            }
            e
        };
        let all = ordered(&|a| &a.phi);
        // One trial per replicate: did the first N windows hold at least M successes?
        let mut prefix_path = EProcess::new();
        for r in reps {
            if let Some(h) = r.agents[i].prefix_hits {
                prefix_path.push(h >= m_successes);
            }
        }
        let nm = (BigUint::from(n_windows), m_successes);
        let event = format!("P[Σ_{{k<{n_windows}}} φ̂ₖ ≥ {m_successes}]");
        let mut push = |claim: FrequencyClaim,
                        stratum: Option<usize>,
                        bound: Certified,
                        e: &EProcess,
                        independent: bool,
                        note: String| {
            let mut c = Check::frequency(
                name,
                claim.as_str(),
                Some(i + 1),
                stratum.map(stratum_label),
                bound,
                (0, 0),
                note,
            )
            .with_path(e.clone());
            if independent {
                c = c.exact_binomial();
            }
            if let Some(p) = exact_probability(scenario, claim, i, stratum) {
                c = c.certify(p);
            }
            checks.push(c);
        };
        let per_run = !cfg.until_decided;
        if aware_like {
            let l2 = lemma2_bound(&w);
            push(
                FrequencyClaim::Lemma2,
                None,
                l2.clone(),
                &all,
                false,
                "P[φ̂ₖ = 1 | ℋ_{k−1}] ≥ 2q^γ (Lemma:Positive-prob)".into(),
            );
            for s in 0..STRATA {
                push(
                    FrequencyClaim::Lemma2Stratified,
                    Some(s),
                    l2.clone(),
                    &ordered(&|a| &a.strata[s]),
                    false,
                    "windows starting with this attacker budget".into(),
                );
            }
            if w.gamma_u64().is_some_and(|g| g >= 2) {
                // The appendix reduces Lemma 2 to eq:last-prob: the *last* attempt of each
                // window succeeds with conditional probability ≥ 2q^γ. That step is false
                // for γ ≥ 2 (proofs/lemma2.md, E2): a low budget at the window start refills by
                // the last slot, which is then jammed to the end.
                for s in 0..STRATA {
                    push(
                        FrequencyClaim::Lemma2LastAttempt,
                        Some(s),
                        l2.clone(),
                        &ordered(&|a| &a.last_strata[s]),
                        false,
                        "eq:last-prob, an intermediate step of the appendix proof (false for γ ≥ 2: proofs/lemma2.md E2)".into(),
                    );
                }
            }
            if let Ok(paper) = tail(TailKind::Paper, &l2, &nm.0, nm.1) {
                push(
                    FrequencyClaim::Prop3Paper,
                    None,
                    paper,
                    &prefix_path,
                    per_run,
                    format!("{event} (eq:LowerBoundResult)"),
                );
            }
            if let Ok(bin) = tail(TailKind::Binomial, &l2, &nm.0, nm.1) {
                push(
                    FrequencyClaim::Prop3Binomial,
                    None,
                    bin,
                    &prefix_path,
                    per_run,
                    format!("{event} ≥ P[Bin(N, 2q^γ) ≥ M]"),
                );
            }
        }
        if deterministic_like {
            let pp = prop1_improved(bound, &w);
            push(
                FrequencyClaim::Prop1,
                None,
                Certified::exact(prop1_bound(bound, &w)),
                &all,
                windows_independent,
                "P[φ̂ₖ = 1] ≥ 1 − ρ − κ/Δ̂ (proposition:persistency_async)".into(),
            );
            push(
                FrequencyClaim::Prop1Improved,
                None,
                pp.clone(),
                &all,
                windows_independent,
                "P[φ̂ₖ = 1] ≥ 1 − (1 − p_det)^γ (proofs/prop1-improved.md)".into(),
            );
            if let Ok(t) = tail(TailKind::Binomial, &pp, &nm.0, nm.1) {
                push(
                    FrequencyClaim::Prop1ImprovedTail,
                    None,
                    t,
                    &prefix_path,
                    per_run,
                    format!("{event} ≥ P[Bin(N, p_det⁺) ≥ M]"),
                );
            }
        }
    }
    checks
}
