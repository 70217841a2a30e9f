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
//! lemma2_tight        P[φ̂ₖ = 1 | ℋ_{k−1}] ≥ c^γ/γ!, c = (γ+1)q (proofs/worst-case.md)
//! worst_case_exact    P[φ̂ₖ = 1 | attacked] = V_m, two-sided    (the optimal attacker's target)
//! ```
//! `lemma2_tight` holds for every admissible attacker that does not know the attempt times; it
//! is checked for the communication-aware class (aware and optimal) over all windows of every
//! agent (betting e-process: the windows are dependent), and for the optimal attacker's target
//! also over its attacked windows, where it should be tight. `worst_case_exact` uses the first
//! L attacked windows of each replicate (L fixed in advance, see `Attacked`), which are exactly
//! i.i.d. Bernoulli(V_m): the certified two-sided exact test of [`super::two_sided`] (and the
//! exact binomial test for `lemma2_tight` on the same windows), in the report's Holm family.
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
use crate::exact::same_repr;
use crate::params::DurationBound;
use crate::protocol::ProtocolKind;
use crate::scenario::Scenario;
use crate::sim::Bits;
use crate::stats::EProcess;
use num_bigint::BigUint;
use num_rational::BigRational;
use rayon::prelude::*;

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

/// The exact bounds of one Δⁱ (the rows that apply to the attack class only).
struct AgentBounds {
    window: Window,
    lemma2: Option<Certified>,
    prop3_paper: Option<Certified>,
    prop3_binomial: Option<Certified>,
    lemma2_tight: Option<Certified>,
    prop1: Option<Certified>,
    prop1_improved: Option<Certified>,
    prop1_improved_tail: Option<Certified>,
}

impl AgentBounds {
    fn new(
        bound: &DurationBound,
        delta: &BigRational,
        (n, m): &(BigUint, u64),
        aware_like: bool,
        communication_aware: bool,
        deterministic_like: bool,
    ) -> Self {
        let window = Window::new(bound, delta);
        let lemma2 = aware_like.then(|| lemma2_bound(&window));
        let prop3 = |kind| lemma2.as_ref().and_then(|l2| tail(kind, l2, n, *m).ok());
        let prop1_improved = deterministic_like.then(|| prop1_improved(bound, &window));
        Self {
            prop3_paper: prop3(TailKind::Paper),
            prop3_binomial: prop3(TailKind::Binomial),
            lemma2_tight: (aware_like && communication_aware).then(|| lemma2_tight_bound(&window)),
            prop1: deterministic_like.then(|| Certified::exact(prop1_bound(bound, &window))),
            prop1_improved_tail: prop1_improved
                .as_ref()
                .and_then(|pp| tail(TailKind::Binomial, pp, n, *m).ok()),
            prop1_improved,
            lemma2,
            window,
        }
    }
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
    // The paper's claims need Assumption 1 (a bound within it) and the randomized protocol.
    let claimed = scenario
        .attack()
        .bound()
        .filter(|b| randomized && b.within_assumption1());
    let nm = (BigUint::from(n_windows), m_successes);
    // The exact bounds depend on the agent only through Δⁱ: computed once per distinct Δ (all
    // agents share it in most scenarios), in parallel.
    let mut distinct: Vec<&BigRational> = Vec::new();
    let slot: Vec<usize> = scenario
        .deltas()
        .iter()
        .map(|d| {
            distinct
                .iter()
                .position(|x| same_repr(x, d))
                .unwrap_or_else(|| {
                    distinct.push(d);
                    distinct.len() - 1
                })
        })
        .collect();
    let exact: Vec<AgentBounds> = match claimed {
        Some(bound) => distinct
            .par_iter()
            .map(|d| {
                AgentBounds::new(
                    bound,
                    d,
                    &nm,
                    aware_like,
                    class == AttackClass::CommunicationAware,
                    deterministic_like,
                )
            })
            .collect(),
        None => Vec::new(),
    };
    // One task per agent (its e-processes), rows in agent order.
    let agent_rows = |i: usize| -> Vec<Check> {
        let mut checks: Vec<Check> = Vec::new();
        let Some(b) = exact.get(slot[i]) else {
            return checks;
        };
        let w = &b.window;
        let ordered = |pick: &dyn Fn(&AgentData) -> &Bits| -> EProcess {
            let mut e = EProcess::new();
            for r in reps {
                // (a run of equal φ̂ is one point of the path's hull: EProcess::push_run)
                pick(&r.agents[i]).for_each_run(|b, len| e.push_run(b, len));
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
            let l2 = b.lemma2.clone().expect("computed for aware-like attacks");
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
            if let Some(paper) = b.prop3_paper.clone() {
                push(
                    FrequencyClaim::Prop3Paper,
                    None,
                    paper,
                    &prefix_path,
                    per_run,
                    format!("{event} (eq:LowerBoundResult)"),
                );
            }
            if let Some(bin) = b.prop3_binomial.clone() {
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
        if aware_like && class == AttackClass::CommunicationAware {
            push(
                FrequencyClaim::Lemma2Tight,
                None,
                b.lemma2_tight
                    .clone()
                    .expect("computed for the aware class"),
                &all,
                false,
                "P[φ̂ₖ = 1 | ℋ_{k−1}] ≥ c^γ/γ!, c = (γ+1)q (proofs/lemma2-tight.md), all windows"
                    .into(),
            );
        }
        if deterministic_like {
            let pp = b
                .prop1_improved
                .clone()
                .expect("computed for deterministic attacks");
            push(
                FrequencyClaim::Prop1,
                None,
                b.prop1.clone().expect("computed for deterministic attacks"),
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
            if let Some(t) = b.prop1_improved_tail.clone() {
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
        checks
    };
    let (per_agent, optimal) = rayon::join(
        || {
            (0..n)
                .into_par_iter()
                .flat_map_iter(agent_rows)
                .collect::<Vec<_>>()
        },
        || optimal_rows(scenario, cfg, reps, randomized),
    );
    let mut checks = per_agent;
    checks.extend(optimal);
    checks
}

/// The rows of the `optimal` attacker's target on its attacked windows.
fn optimal_rows(
    scenario: &Scenario,
    cfg: &CheckConfig,
    reps: &[Replicate],
    randomized: bool,
) -> Vec<Check> {
    let name = scenario.name();
    let mut checks = Vec::new();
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
            // The first L attacked windows are i.i.d.: the exact binomial test is valid (not in
            // sequential mode, where only e-processes are valid at every look).
            let c = Check::frequency(
                name,
                FrequencyClaim::Lemma2Tight.as_str(),
                Some(i + 1),
                stratum.clone(),
                lemma2_tight_bound(&w),
                first,
                format!(
                    "P[φ̂ₖ = 1 | ℋ_{{k−1}}] ≥ c^γ/γ! on the windows the optimal attacker played \
                     (first {} per replicate){shortfall}",
                    table.guaranteed_attacks(
                        reps.first().map_or(0, |r| r.agents[i].phi.len() as u64)
                    )
                ),
            );
            checks.push(if cfg.until_decided {
                c
            } else {
                c.exact_binomial()
            });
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
                if first.1 > 0 {
                    c = c.exact_two_sided(test.hi_up(), test.smaller().clone());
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
    checks
}
