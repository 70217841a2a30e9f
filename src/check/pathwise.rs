//! The pathwise claims: every monitor of the simulator on every path, with exact replays of the
//! runs whose float monitors fired (only surviving violations count), the independent
//! Assumption 1 sweep ([`super::assumption1`]), and consensus within the horizon (Theorems 2
//! and 4).
//!
//! A pathwise `refuted` is a proof (an exact replay, or a certificate), not a test: these rows
//! are outside the statistical family. Their `power` is the smallest per-run violation
//! probability that R runs catch with probability ≥ 0.9, 1 − 0.1^{1/R}.
//!
//! # Audit of the engine's monitors (is each independent of the quantity it checks?)
//! - `assumption1` (engine): reads the attacker's own token bucket (`attack::budget`), so a bug
//!   in the bucket would hide itself. It is kept as `assumption1_bucket`; the row
//!   `assumption1` is the independent sweep over the recorded intervals, plus a check that
//!   every blocked attempt lies in a recorded interval.
//! - `consensus`: recomputes aveⁱ from x at t_C and at settle — independent of the engine's
//!   own consensus flag. It cannot fire on any input unless the engine's own D_ε detection is
//!   wrong, so no test makes it fire (that needs fault injection into `sim::engine`, which this
//!   module does not own); `active_time` fires in `tests/monitors.rs`
//!   (`active_time_violated_when_hold_exceeds_delta_by_hand`).
//! - `lemma1`, `sign_consistency`: compare uⁱ with the latest successful attempt's data, which
//!   the engine also uses to set uⁱ; they check the control law's bookkeeping, not a recomputed
//!   quantity (an independent re-derivation would need the trace of attempts; not done).
//! - `lyapunov`, `active_time`: V(x) is recomputed from x, but ∫Σgⁱ is the engine's own
//!   accumulator, shared by both monitors (not independent of each other).
use super::assumption1::{covered_prefix, monitor, Recording};
use super::verdict::{Check, Counterexample, Kind, TestKind, Verdict};
use super::{Replicate, MAX_INTERVALS, MAX_REPLAYS};
use crate::scenario::{run_against, run_exact, Scenario};
use crate::sim::{Claim, RunOptions};
use num_rational::BigRational;

/// The verdict of a pathwise claim from its replay counts.
pub(crate) fn replay_verdict(
    runs: u64,
    float_violations: u64,
    replayed: u64,
    confirmed: u64,
) -> (Verdict, String) {
    if confirmed > 0 {
        (
            Verdict::Refuted,
            format!(
                "{float_violations} of {runs} runs flagged; {confirmed} of {replayed} replayed exactly confirm it"
            ),
        )
    } else if float_violations == 0 {
        (Verdict::Consistent, format!("no violation on {runs} paths"))
    } else if replayed == float_violations {
        (
            Verdict::Consistent,
            format!("{float_violations} float-rounding artefacts discarded by exact replay"),
        )
    } else {
        (
            Verdict::Inconclusive,
            format!(
                "{float_violations} runs flagged in f64, {replayed} replayed exactly without confirmation"
            ),
        )
    }
}

/// The name of an engine monitor's row.
fn row_name(claim: Claim) -> &'static str {
    match claim {
        Claim::Assumption1 => "assumption1_bucket",
        c => c.as_str(),
    }
}

pub(super) fn pathwise(
    scenario: &Scenario,
    base: u64,
    reps: &[Replicate],
    j: usize,
    claim: Claim,
) -> Check {
    let runs = reps.len() as u64;
    let flagged: Vec<u64> = (0..runs)
        .filter(|&r| reps[r as usize].violations[j] > 0)
        .collect();
    let mut confirmed = 0;
    let mut replayed = 0;
    let mut counterexample = None;
    for &r in flagged.iter().take(MAX_REPLAYS) {
        let seed = base.wrapping_add(r);
        // Same configuration as the float run (the attack goes on after settling).
        let cfg = RunOptions {
            continue_after_settle: true,
            ..RunOptions::default()
        };
        let out = run_exact(scenario, seed, &cfg);
        replayed += 1;
        if out.record.count(claim) > 0 {
            confirmed += 1;
            if counterexample.is_none() {
                if let Some(v) = out.record.violations().iter().find(|v| v.claim == claim) {
                    counterexample = Some(Counterexample {
                        replicate: r,
                        seed,
                        time: crate::scenario::approx(&v.time),
                        agent: v.agent.map(|a| a + 1),
                        detail: v.detail.clone(),
                    });
                }
            }
        }
    }
    replayed_row(
        scenario,
        row_name(claim),
        runs,
        Replays {
            float_violations: flagged.len() as u64,
            replayed,
            confirmed,
            counterexample,
        },
        "",
    )
}

/// Assumption 1 recomputed from the recorded intervals alone (f64 on every run; exact
/// rationals on the replay of the flagged runs).
pub(super) fn assumption1_independent(scenario: &Scenario, base: u64, reps: &[Replicate]) -> Check {
    let runs = reps.len() as u64;
    let horizon = crate::scenario::approx(scenario.horizon());
    let tol = crate::exact::tolerance::BUDGET_ABS * (1.0 + horizon);
    let flagged: Vec<u64> = (0..runs)
        .filter(|&r| {
            let a = &reps[r as usize].a1;
            a.excess > tol || a.uncovered > 0
        })
        .collect();
    let mut confirmed = 0;
    let mut replayed = 0;
    let mut counterexample = None;
    if let Some(bound) = scenario.attack().bound() {
        for &r in flagged.iter().take(MAX_REPLAYS) {
            let seed = base.wrapping_add(r);
            let cfg = RunOptions {
                record_windows: true,
                continue_after_settle: true,
                ..RunOptions::default()
            };
            let mut attack = Recording::new(scenario.build_attack::<BigRational>(seed));
            let _ = run_against(scenario, seed, &mut attack, &cfg);
            let iv = attack.intervals_until(scenario.horizon(), MAX_INTERVALS);
            let zero = BigRational::from_integer(0.into());
            let blocked = covered_prefix(&attack.blocked, &iv, MAX_INTERVALS);
            let (e, uncovered) = monitor(&iv, blocked, bound.kappa(), bound.rho(), &zero);
            replayed += 1;
            let positive = e.value > zero;
            if positive || !uncovered.is_empty() {
                confirmed += 1;
                if counterexample.is_none() {
                    let (time, detail) = if positive {
                        (
                            crate::scenario::approx(&e.window.1),
                            format!(
                                "|Ā(τ, t)| − κ − ρ(t − τ) = {} > 0 on [τ, t] = [{}, {}]",
                                crate::scenario::approx(&e.value),
                                crate::scenario::approx(&e.window.0),
                                crate::scenario::approx(&e.window.1)
                            ),
                        )
                    } else {
                        let t = crate::scenario::approx(&uncovered[0]);
                        (t, format!("an attempt at t = {t} was blocked outside every recorded attack interval"))
                    };
                    counterexample = Some(Counterexample {
                        replicate: r,
                        seed,
                        time,
                        agent: None,
                        detail,
                    });
                }
            }
        }
    }
    let swept: u64 = reps.iter().map(|r| r.a1.intervals).sum();
    replayed_row(
        scenario,
        "assumption1",
        runs,
        Replays {
            float_violations: flagged.len() as u64,
            replayed,
            confirmed,
            counterexample,
        },
        &format!(
            "sup |Ā(τ,t)| − κ − ρ(t−τ) over {swept} recorded intervals (independent of the bucket); "
        ),
    )
}

/// What the exact replays of the runs whose float monitors fired found.
struct Replays {
    float_violations: u64,
    replayed: u64,
    confirmed: u64,
    counterexample: Option<Counterexample>,
}

/// A pathwise row from its replays: the verdict of [`replay_verdict`], its note after `prefix`.
fn replayed_row(scenario: &Scenario, claim: &str, runs: u64, r: Replays, prefix: &str) -> Check {
    let (verdict, note) = replay_verdict(runs, r.float_violations, r.replayed, r.confirmed);
    Check::pathwise(
        scenario.name(),
        claim,
        Kind::Pathwise {
            float_violations: r.float_violations,
            confirmed: r.confirmed,
            replayed: r.replayed,
            counterexample: r.counterexample,
        },
        (runs - r.float_violations, runs),
        verdict,
        format!("{prefix}{note}"),
    )
}

/// Consensus within the horizon. Theorems 2 and 4 are "almost surely, eventually": a finite
/// run can refute them only with a certificate that consensus is never reached. The only
/// general one we have: x(0) ∉ D_ε, no successful attempt on the path (so x never moved), and
/// an attacker that provably blocks every future attempt (`AttackSpec::blocks_every_attempt`,
/// a property of the attack class, not of its name). Without the last fact a path without a
/// success up to the horizon may still succeed later, so no certificate exists.
pub(super) fn consensus_check(
    scenario: &Scenario,
    base: u64,
    reps: &[Replicate],
    reached: u64,
) -> Check {
    let runs = reps.len() as u64;
    let certain_failure = reps
        .iter()
        .enumerate()
        .find(|(_, r)| r.t_consensus.is_none() && r.total_successes == 0)
        .filter(|_| scenario.attack().blocks_every_attempt());
    let (verdict, note, counterexample) = if let Some((r, _)) = certain_failure {
        (
            Verdict::Refuted,
            format!(
                "{reached} of {runs} runs reached D_ε; the {} attacker (outside the paper's \
                 model) blocks every attempt by construction, so x never moves and t_C = ∞",
                scenario.attack().kind()
            ),
            Some(Counterexample {
                replicate: r as u64,
                seed: base.wrapping_add(r as u64),
                time: crate::scenario::approx(scenario.horizon()),
                agent: None,
                detail: "no successful attempt by any agent; x(t) = x(0) ∉ D_ε for all t".into(),
            }),
        )
    } else if reached == runs {
        (
            Verdict::Consistent,
            format!("all {runs} runs reached D_ε by the horizon"),
            None,
        )
    } else {
        (
            Verdict::Inconclusive,
            format!(
                "{reached} of {runs} runs reached D_ε by the horizon; Theorems 2 and 4 are \
                 asymptotic (a longer horizon may be needed)"
            ),
            None,
        )
    };
    let mut c = Check::pathwise(
        scenario.name(),
        "consensus_reached",
        Kind::Pathwise {
            float_violations: runs - reached,
            confirmed: u64::from(counterexample.is_some()),
            replayed: 0,
            counterexample,
        },
        (reached, runs),
        verdict,
        note,
    );
    c.test = TestKind::Certificate;
    c
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every branch of the replay decision, including the float-artefact and inconclusive ones.
    #[test]
    fn replay_verdict_branches() {
        assert_eq!(replay_verdict(10, 0, 0, 0).0, Verdict::Consistent);
        let (v, note) = replay_verdict(10, 2, 2, 0);
        assert_eq!(v, Verdict::Consistent);
        assert!(note.contains("float-rounding artefacts"), "{note}");
        let (v, note) = replay_verdict(10, 5, 3, 0);
        assert_eq!(v, Verdict::Inconclusive);
        assert!(note.contains("without confirmation"), "{note}");
        assert_eq!(replay_verdict(10, 5, 3, 1).0, Verdict::Refuted);
    }
}
