//! The statistical checker: negative controls must come out `violated`, positive controls
//! clean, results must not depend on the thread count, and sequential stopping must stop.
//!
//! False-alarm rate: every frequency check is a certified exact binomial test under Holm's
//! procedure at family-wise α = 10⁻³, so a positive control comes out `violated` by chance with
//! probability ≤ 10⁻³; the seeds are fixed, so each test is deterministic.
mod util;
use util::jamcheck;

use jamcheck::check::{check_scenario, check_suite, CheckConfig, ScenarioReport, Verdict};
use jamcheck::scenario::Scenario;
use std::path::Path;

fn scenario(file: &str, allow_outside: bool) -> Scenario {
    Scenario::from_file(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("tests/data")
            .join(file),
        allow_outside,
    )
    .expect("valid scenario")
}

fn cfg(replicates: u64) -> CheckConfig {
    CheckConfig {
        replicates,
        ..CheckConfig::default()
    }
}

/// Verdicts of the unstratified checks of `claim`.
fn verdicts(r: &ScenarioReport, claim: &str) -> Vec<Verdict> {
    r.checks
        .iter()
        .filter(|c| c.claim == claim && c.stratum.is_none())
        .map(|c| c.verdict)
        .collect()
}

/// The clairvoyant attacker blocks every attempt with zero-length attacks (Assumption 1
/// holds): Lemma 2, Proposition 1, p_det⁺ and the tails must be flagged, and so must the
/// consensus claim, with a replayable counterexample.
#[test]
fn clairvoyant_attacker_is_flagged() {
    let r = check_scenario(&scenario("clairvoyant.toml", false), &cfg(20));
    for claim in [
        "lemma2",
        "prop1",
        "prop1_improved",
        "prop3_binomial",
        "prop1_improved_tail",
    ] {
        let v = verdicts(&r, claim);
        assert_eq!(v.len(), 6, "{claim}");
        assert!(v.iter().all(|v| *v == Verdict::Violated), "{claim}: {v:?}");
    }
    assert_eq!(verdicts(&r, "consensus_reached"), [Verdict::Violated]);
    // Assumption 1 still holds: the attacks have measure zero.
    assert_eq!(verdicts(&r, "assumption1"), [Verdict::Holds]);
    assert!(r.any_violated());
}

/// Tⁱ = 1.5Δⁱ breaks KeyLemma's hypothesis; its monitor must fire and the exact replay must
/// confirm it (so the counterexample is not a rounding artefact).
#[test]
fn hold_outside_hypotheses_flags_lemma1() {
    let r = check_scenario(&scenario("hold-outside.toml", true), &cfg(4));
    let c = r.checks.iter().find(|c| c.claim == "lemma1").unwrap();
    assert_eq!(c.verdict, Verdict::Violated, "{}", c.note);
    match &c.kind {
        jamcheck::check::Kind::Pathwise {
            confirmed,
            counterexample,
            ..
        } => {
            assert!(*confirmed >= 1);
            let ce = counterexample.as_ref().expect("counterexample");
            assert_eq!(ce.seed, 3 + ce.replicate);
        }
        k => panic!("{k:?}"),
    }
    assert!(!r.outside.is_empty());
}

/// Positive controls: Lemma 2 with 2q = 2/5 is testable and holds against the aware attacker;
/// Proposition 1 with p_det = 2/5 holds against a periodic one; no monitor fires.
#[test]
fn nonvacuous_positive_controls_hold() {
    let r = check_scenario(&scenario("nonvacuous-aware.toml", false), &cfg(20));
    let v = verdicts(&r, "lemma2");
    assert!(v.iter().all(|v| *v == Verdict::Holds), "{v:?}");
    assert!(!r.any_violated());
    for c in r
        .checks
        .iter()
        .filter(|c| c.claim == "lemma2" && c.stratum.is_none())
    {
        let t = c.tightness_log10.unwrap();
        assert!(t > 0.0 && t < 1.0, "tightness {t}");
    }
    let r = check_scenario(&Scenario::preset("nonvacuous", false).unwrap(), &cfg(20));
    assert!(verdicts(&r, "prop1").iter().all(|v| *v == Verdict::Holds));
    assert!(!r.any_violated());
}

/// The paper's presets: nothing violated; Lemma 2's 10^(−3703) is vacuous, not "holds".
#[test]
fn paper_presets_are_clean_and_honest() {
    let r = check_scenario(&Scenario::preset("paper-aware", false).unwrap(), &cfg(10));
    assert!(!r.any_violated());
    assert!(verdicts(&r, "lemma2")
        .iter()
        .all(|v| *v == Verdict::Vacuous));
    assert_eq!(verdicts(&r, "consensus_reached"), [Verdict::Holds]);
    let r = check_scenario(
        &Scenario::preset("paper-deterministic", false).unwrap(),
        &cfg(10),
    );
    assert!(!r.any_violated());
    assert!(verdicts(&r, "prop1_improved")
        .iter()
        .all(|v| *v != Verdict::Violated));
}

/// Same seed ⇒ same report, whatever the number of threads.
#[test]
fn results_do_not_depend_on_thread_count() {
    let s = vec![Scenario::preset("nonvacuous", false).unwrap()];
    let one = CheckConfig {
        threads: Some(1),
        ..cfg(12)
    };
    let two = CheckConfig {
        threads: Some(2),
        ..cfg(12)
    };
    let a = check_suite(&s, &one).unwrap().to_json();
    let b = check_suite(&s, &two).unwrap().to_json();
    assert_eq!(a, b);
}

/// Sequential stopping ends before R once every check is decided.
#[test]
fn until_decided_stops_early() {
    let s = scenario("clairvoyant.toml", false);
    let r = check_scenario(
        &s,
        &CheckConfig {
            until_decided: true,
            ..cfg(1000)
        },
    );
    assert!(r.replicates < 1000, "{}", r.replicates);
    assert!(r.any_violated());
}

/// Exit status 1 for a violation, 0 when clean, 2 for bad input; the JSON has the documented
/// keys.
#[test]
fn check_cli_exit_codes_and_json() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let out = jamcheck(&[
        "check",
        "--scenario",
        data.join("clairvoyant.toml").to_str().unwrap(),
        "--replicates",
        "5",
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["seed"], 7);
    assert_eq!(v["alpha"], 0.001);
    let c = &v["checks"][0];
    for key in [
        "claim",
        "agent",
        "stratum",
        "bound",
        "successes",
        "trials",
        "ci",
        "verdict",
        "tightness_log10",
    ] {
        assert!(c.get(key).is_some(), "missing {key}");
    }
    assert_eq!(c["bound"]["exact"], "2/5");
    let out = jamcheck(&["check", "--preset", "nonvacuous", "--replicates", "5"]);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("seed: nonvacuous=1"));
    for args in [
        vec!["check", "--preset", "nope"],
        vec!["check", "--preset", "nonvacuous", "--alpha", "2"],
        vec!["check", "--preset", "nonvacuous", "--replicates", "0"],
        vec![
            "check",
            "--preset",
            "nonvacuous",
            "--windows",
            "3",
            "--successes",
            "4",
        ],
        vec![
            "check",
            "--scenario",
            data.join("hold-outside.toml").to_str().unwrap(),
        ],
    ] {
        let out = jamcheck(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

/// The checker catches a wrong step in the paper's proof (proofs/lemma2.md, erratum E2): with
/// κ = 1/5, ρ = 4/5, Δ = 3/5 (γ = 2, 2q^γ = 2/2025) Lemma 2 itself holds, but the appendix's
/// eq:last-prob — the *last* attempt of a window succeeds with conditional probability
/// ≥ 2q^γ — fails in the low-budget stratum, where the budget refills during the first slot and
/// the attacker jams the whole last slot: 0 successes in ≈ 16 000 windows.
#[test]
fn wrong_proof_step_eq_last_prob_is_caught() {
    let r = check_scenario(&Scenario::preset("aware-gamma2", false).unwrap(), &cfg(200));
    assert!(verdicts(&r, "lemma2").iter().all(|v| *v == Verdict::Holds));
    let last: Vec<_> = r
        .checks
        .iter()
        .filter(|c| c.claim == "lemma2_last_attempt")
        .collect();
    assert_eq!(last.len(), 6 * 4);
    for c in &last {
        let low = c.stratum.as_deref() == Some("b/κ ∈ [0, 0.25)");
        if low {
            assert_eq!(
                c.verdict,
                Verdict::Violated,
                "agent {:?}: {}",
                c.agent,
                c.note
            );
            assert_eq!(c.successes, 0);
        } else {
            assert_eq!(c.verdict, Verdict::Holds, "{:?} {:?}", c.agent, c.stratum);
        }
    }
}
