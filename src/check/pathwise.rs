//! The pathwise claims: every monitor of the simulator on every path, with exact replays of the
//! runs whose float monitors fired (only surviving violations count), and consensus within the
//! horizon (Theorems 2 and 4).
use super::verdict::{Check, Counterexample, Kind, Verdict};
use super::{Replicate, MAX_REPLAYS};
use crate::scenario::{run_exact, Scenario};
use crate::sim::{Claim, RunOptions};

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
    let float_violations = flagged.len() as u64;
    let (verdict, note) = if confirmed > 0 {
        (
            Verdict::Violated,
            format!(
                "{float_violations} of {runs} runs flagged; {confirmed} of {replayed} replayed exactly confirm it"
            ),
        )
    } else if float_violations == 0 {
        (Verdict::Holds, format!("no violation on {runs} paths"))
    } else if replayed == float_violations {
        (
            Verdict::Holds,
            format!("{float_violations} float-rounding artefacts discarded by exact replay"),
        )
    } else {
        (
            Verdict::Inconclusive,
            format!(
                "{float_violations} runs flagged in f64, {replayed} replayed exactly without confirmation"
            ),
        )
    };
    Check::pathwise(
        scenario.name(),
        claim.as_str(),
        Kind::Pathwise {
            float_violations,
            confirmed,
            replayed,
            counterexample,
        },
        (runs - float_violations, runs),
        verdict,
        note,
    )
}

pub(super) fn consensus_check(
    scenario: &Scenario,
    base: u64,
    reps: &[Replicate],
    reached: u64,
) -> Check {
    let runs = reps.len() as u64;
    // A run that never had a single successful attempt under an attacker that blocks every
    // attempt by construction can never move: if x(0) ∉ D_ε, t_C = ∞ on that path.
    let certain_failure = reps
        .iter()
        .enumerate()
        .find(|(_, r)| r.t_consensus.is_none() && r.total_successes == 0)
        .filter(|_| scenario.attack().blocks_every_attempt());
    let (verdict, note, counterexample) = if let Some((r, _)) = certain_failure {
        (
            Verdict::Violated,
            format!(
                "{reached} of {runs} runs reached D_ε; the clairvoyant attacker (outside the \
                 paper's model) blocks every attempt, so x never moves and t_C = ∞"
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
            Verdict::Holds,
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
    Check::pathwise(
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
    )
}
