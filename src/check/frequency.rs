//! The frequency claims of the paper, per agent (and per attacker-budget stratum), as exact
//! binomial tests of their lower bounds under Holm's procedure.
//!
//! ```text
//! lemma2              P[φ̂ₖ = 1 | ℋ_{k−1}] ≥ 2q^γ            Lemma:Positive-prob (aware attack)
//! lemma2_last_attempt the last attempt of a window, ≥ 2q^γ   eq:last-prob (false for γ ≥ 2: E2)
//! prop1               P[φ̂ₖ = 1] ≥ 1 − ρ − κ/Δ̂               proposition:persistency_async
//! prop1_improved      P[φ̂ₖ = 1] ≥ 1 − (1 − p_det)^γ          proofs/prop1-improved.md
//! prop3_*             P[Σ_{k<N} φ̂ₖ ≥ M] ≥ tail               PropositionLowerBound
//! lemma2_tight        P[φ̂ₖ = 1 | ℋ_{k−1}] ≥ c^γ/γ!, c = (γ+1)q (proofs/worst-case.md)
//! worst_case_exact    P[φ̂ₖ = 1 | attacked] = V_m, two-sided    (the optimal attacker's target)
//! ```
//! `lemma2_tight` holds for every admissible attacker that does not know the attempt times; it
//! is checked for the communication-aware class (aware and optimal) over all windows of every
//! agent, and for the optimal attacker's target also over its attacked windows, where it should
//! be tight (tightness ≈ log10(V_m/(c^γ/γ!)), 0.046 decades on the `worst-case` preset).
//! `worst_case_exact` uses the first L attacked windows of each replicate (L fixed in advance,
//! see `Attacked`), which are exactly i.i.d. Bernoulli(V_m), and the certified two-sided test of
//! [`super::two_sided`] in Holm's procedure.
//! Which apply is decided by the attack's [`AttackClass`]: Lemma 2's family for the
//! communication-aware attack, Proposition 1's for attacks independent of the attempts, both for
//! attackers that know the attempt times (negative controls outside the model).
use super::two_sided::two_sided;
use super::verdict::Check;
use super::{stratum_label, AgentData, CheckConfig, Replicate, STRATA};
use crate::attack::{AttackClass, AttackSpec};
use crate::bounds::lemma2_tight_bound;
use crate::bounds::prop3::{tail, TailKind};
use crate::bounds::worst_case::WorstCase;
use crate::bounds::{lemma2_bound, prop1_bound, prop1_improved, Certified, Window};
use crate::protocol::ProtocolKind;
use crate::scenario::Scenario;
use crate::stats::holm_reject;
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
    /// The tight bound c^γ/γ! of one window (proofs/worst-case.md), one-sided.
    Lemma2Tight,
    /// The optimal attacker's attacked windows succeed with probability exactly V_m
    /// (`bounds::worst_case`), two-sided.
    WorstCaseExact,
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
            Self::Lemma2Tight => "lemma2_tight",
            Self::WorstCaseExact => "worst_case_exact",
        }
    }
}

/// Every frequency check of `scenario` on the replicates, decided under Holm at `cfg.alpha`.
pub(super) fn checks(
    scenario: &Scenario,
    cfg: &CheckConfig,
    reps: &[Replicate],
    (n_windows, m_successes): (u64, u64),
) -> Vec<Check> {
    let name = scenario.name();
    let n = scenario.n();
    let mut checks: Vec<Check> = Vec::new();
    // Rows tested two-sided: (index, certified upper end of the two-sided p-value).
    let mut two_sided_rows: Vec<(usize, f64)> = Vec::new();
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
    if let Some(bound) = scenario.attack().bound().filter(|_| randomized) {
        if bound.within_assumption1() {
            for i in 0..n {
                let w = Window::new(bound, &scenario.deltas()[i]);
                // Σ over replicates of a per-agent (successes, trials) pair.
                let total = |f: &dyn Fn(&AgentData) -> (u64, u64)| -> (u64, u64) {
                    reps.iter()
                        .map(|r| f(&r.agents[i]))
                        .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1))
                };
                let windows = total(&|a| (a.hits, a.windows));
                // Per replicate: did the first N windows hold at least M successes?
                let prefix = total(&|a| {
                    if a.prefix.len() as u64 >= n_windows {
                        let h = a.prefix.iter().filter(|b| **b).count() as u64;
                        ((h >= m_successes) as u64, 1)
                    } else {
                        (0, 0)
                    }
                });
                let nm = (BigUint::from(n_windows), m_successes);
                let event = format!("P[Σ_{{k<{n_windows}}} φ̂ₖ ≥ {m_successes}]");
                let mut push = |claim: FrequencyClaim,
                                stratum: Option<String>,
                                bound: Certified,
                                data: (u64, u64),
                                note: String| {
                    checks.push(Check::frequency(
                        name,
                        claim.as_str(),
                        Some(i + 1),
                        stratum,
                        bound,
                        data,
                        note,
                    ));
                };
                if aware_like {
                    let l2 = lemma2_bound(&w);
                    push(
                        FrequencyClaim::Lemma2,
                        None,
                        l2.clone(),
                        windows,
                        "P[φ̂ₖ = 1 | ℋ_{k−1}] ≥ 2q^γ (Lemma:Positive-prob)".into(),
                    );
                    for s in 0..STRATA {
                        push(
                            FrequencyClaim::Lemma2Stratified,
                            Some(stratum_label(s)),
                            l2.clone(),
                            total(&|a| a.strata[s]),
                            "windows starting with this attacker budget".into(),
                        );
                    }
                    if w.gamma_u64().is_some_and(|g| g >= 2) {
                        // The appendix reduces Lemma 2 to eq:last-prob: the *last* attempt of
                        // each window succeeds with conditional probability ≥ 2q^γ. That step
                        // is false for γ ≥ 2 (proofs/lemma2.md, E2): a low budget at the window
                        // start refills by the last slot, which is then jammed to the end.
                        for s in 0..STRATA {
                            push(
                                FrequencyClaim::Lemma2LastAttempt,
                                Some(stratum_label(s)),
                                l2.clone(),
                                total(&|a| a.last_strata[s]),
                                "eq:last-prob, an intermediate step of the appendix proof (false for γ ≥ 2: proofs/lemma2.md E2)".into(),
                            );
                        }
                    }
                    if let Ok(paper) = tail(TailKind::Paper, &l2, &nm.0, nm.1) {
                        push(
                            FrequencyClaim::Prop3Paper,
                            None,
                            paper,
                            prefix,
                            format!("{event} (eq:LowerBoundResult)"),
                        );
                    }
                    if let Ok(bin) = tail(TailKind::Binomial, &l2, &nm.0, nm.1) {
                        push(
                            FrequencyClaim::Prop3Binomial,
                            None,
                            bin,
                            prefix,
                            format!("{event} ≥ P[Bin(N, 2q^γ) ≥ M]"),
                        );
                    }
                }
                if class == AttackClass::CommunicationAware {
                    push(
                        FrequencyClaim::Lemma2Tight,
                        None,
                        lemma2_tight_bound(&w),
                        windows,
                        "P[φ̂ₖ = 1 | ℋ_{k−1}] ≥ c^γ/γ!, c = (γ+1)q (proofs/lemma2-tight.md), all windows".into(),
                    );
                }
                if deterministic_like {
                    let pp = prop1_improved(bound, &w);
                    push(
                        FrequencyClaim::Prop1,
                        None,
                        Certified::exact(prop1_bound(bound, &w)),
                        windows,
                        "P[φ̂ₖ = 1] ≥ 1 − ρ − κ/Δ̂ (proposition:persistency_async)".into(),
                    );
                    push(
                        FrequencyClaim::Prop1Improved,
                        None,
                        pp.clone(),
                        windows,
                        "P[φ̂ₖ = 1] ≥ 1 − (1 − p_det)^γ (proofs/prop1-improved.md)".into(),
                    );
                    if let Ok(t) = tail(TailKind::Binomial, &pp, &nm.0, nm.1) {
                        push(
                            FrequencyClaim::Prop1ImprovedTail,
                            None,
                            t,
                            prefix,
                            format!("{event} ≥ P[Bin(N, p_det⁺) ≥ M]"),
                        );
                    }
                }
            }
        }
    }
    if let (
        AttackSpec::Optimal {
            bound,
            target,
            table,
        },
        true,
    ) = (scenario.attack(), randomized)
    {
        let i = *target;
        let w = Window::new(bound, &scenario.deltas()[i]);
        let first = reps
            .iter()
            .map(|r| r.attacked.first)
            .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        let all = reps
            .iter()
            .map(|r| r.attacked.all)
            .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
        let short: u64 = reps.iter().map(|r| r.attacked.short).sum();
        let stratum = Some("attacked windows".to_string());
        let shortfall = if short > 0 {
            format!("; {short} replicates had fewer attacked windows than guaranteed")
        } else {
            String::new()
        };
        {
            checks.push(Check::frequency(
                name,
                FrequencyClaim::Lemma2Tight.as_str(),
                Some(i + 1),
                stratum.clone(),
                lemma2_tight_bound(&w),
                first,
                format!(
                    "P[φ̂ₖ = 1 | ℋ_{{k−1}}] ≥ c^γ/γ! on the windows the optimal attacker played \
                     (first {} per replicate){shortfall}",
                    table.guaranteed_attacks(reps.first().map_or(0, |r| r.agents[i].windows))
                ),
            ));
        }
        match WorstCase::solve(bound, &w, table.cells()) {
            Ok(wc) => {
                let v = wc.success();
                let test = two_sided(&v, first.0, first.1);
                let mut c = Check::frequency(
                    name,
                    FrequencyClaim::WorstCaseExact.as_str(),
                    Some(i + 1),
                    stratum,
                    wc.success_certified(),
                    first,
                    format!(
                        "P[φ̂ₖ = 1 | attacked] = V_{} = {} exactly (two-sided: p = 2·min tail, \
                         shown: the smaller tail); all attacked windows: {}/{}{shortfall}",
                        table.cells(),
                        crate::exact::rational_string(&v),
                        all.0,
                        all.1
                    ),
                );
                if c.pvalue.is_some() {
                    c.pvalue = Some(test.smaller().clone());
                    two_sided_rows.push((checks.len(), test.hi_up()));
                }
                checks.push(c);
            }
            Err(e) => checks.push(Check::frequency(
                name,
                FrequencyClaim::WorstCaseExact.as_str(),
                Some(i + 1),
                stratum,
                Certified::exact(num_rational::BigRational::from_integer(0.into())),
                (0, 0),
                format!("V_m not computable: {e}"),
            )),
        }
    }
    // Family-wise error control over the frequency checks.
    let idx: Vec<usize> = (0..checks.len())
        .filter(|&j| checks[j].pvalue.is_some())
        .collect();
    let family = checks.len();
    // Holm on f64 values that are certainly ≥ the p-values, so every rejection is certain
    // and the step-down stops at the first hypothesis that is not certainly rejected.
    let pv: Vec<f64> = idx
        .iter()
        .map(|&j| match two_sided_rows.iter().find(|(r, _)| *r == j) {
            Some((_, p)) => *p,
            None => checks[j].pvalue.as_ref().map(|p| p.hi_up()).unwrap_or(1.0),
        })
        .collect();
    let holm = holm_reject(&pv, cfg.alpha);
    for (pos, &j) in idx.iter().enumerate() {
        let (rejected, level) = holm[pos];
        checks[j].decide(rejected, level, cfg.alpha, family);
    }
    for c in checks.iter_mut().filter(|c| c.pvalue.is_none()) {
        let level = cfg.alpha / family.max(1) as f64;
        c.decide(false, level, cfg.alpha, family);
    }
    checks
}
