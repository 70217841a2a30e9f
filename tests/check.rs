//! The statistical checker: negative controls must come out `violated`, positive controls
//! clean, results must not depend on the thread count, and sequential stopping must stop.
//!
//! False-alarm rate: every frequency row is a certified exact binomial test or a betting
//! e-process, decided under Holm's procedure at family-wise α = 10⁻³, so a positive control
//! comes out `refuted` by chance with probability ≤ 10⁻³; the seeds are fixed, so each test is
//! deterministic.
mod util;
use util::jamcheck;

use jamcheck::check::{
    check_scenario, check_suite, max_rows_per_agent, CheckConfig, ScenarioReport, Verdict,
    MAX_ROWS_PER_AGENT,
};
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
        assert!(v.iter().all(|v| *v == Verdict::Refuted), "{claim}: {v:?}");
    }
    assert_eq!(verdicts(&r, "consensus_reached"), [Verdict::Refuted]);
    // Assumption 1 still holds: the attacks have measure zero (independent sweep and bucket).
    assert_eq!(verdicts(&r, "assumption1"), [Verdict::Consistent]);
    assert_eq!(verdicts(&r, "assumption1_bucket"), [Verdict::Consistent]);
    assert!(r.any_refuted());
    // The stratified Lemma 2 rows fire too: zero-length jams never drain the bucket, so every
    // window starts in the top stratum b = κ, with 0 successes.
    let top: Vec<_> = r
        .checks
        .iter()
        .filter(|c| c.claim == "lemma2_stratified" && c.trials > 0)
        .collect();
    assert_eq!(top.len(), 6);
    for c in top {
        assert_eq!(c.stratum.as_deref(), Some("b/κ ∈ [0.875, 1]"));
        assert_eq!(
            (c.verdict, c.successes),
            (Verdict::Refuted, 0),
            "{}",
            c.note
        );
        assert_eq!(c.test, jamcheck::check::TestKind::Betting);
    }
    // prop3_paper fires (one trial per run: exact binomial).
    let v = verdicts(&r, "prop3_paper");
    assert_eq!(v.len(), 6);
    assert!(v.iter().all(|v| *v == Verdict::Refuted), "{v:?}");
}

/// Proposition 3 at M ≥ 2, where the paper's tail (eq:LowerBoundResult) and the binomial tail
/// differ: both are refuted against the clairvoyant attacker and both consistent on the
/// positive control, and their bounds are different numbers.
#[test]
fn proposition3_at_m_2() {
    let nm = CheckConfig {
        windows: Some((12, 3)),
        ..cfg(20)
    };
    let neg = check_scenario(&scenario("clairvoyant.toml", false), &nm);
    let pos = check_scenario(&scenario("nonvacuous-aware.toml", false), &nm);
    assert_eq!(neg.windows, (12, 3));
    for claim in ["prop3_paper", "prop3_binomial"] {
        let v = verdicts(&neg, claim);
        assert_eq!(v.len(), 6);
        assert!(v.iter().all(|v| *v == Verdict::Refuted), "{claim} {v:?}");
        let v = verdicts(&pos, claim);
        assert_eq!(v.len(), 6);
        assert!(v.iter().all(|v| *v != Verdict::Refuted), "{claim} {v:?}");
    }
    let b = |claim: &str| {
        pos.checks
            .iter()
            .find(|c| c.claim == claim)
            .and_then(|c| c.bound())
            .map(|b| b.approx())
            .unwrap()
    };
    let (paper, bin) = (b("prop3_paper"), b("prop3_binomial"));
    assert!((paper - bin).abs() > 1e-6 * bin, "{paper} {bin}");
}

/// Tⁱ = 1.5Δⁱ breaks KeyLemma's hypothesis; its monitor must fire and the exact replay must
/// confirm it (so the counterexample is not a rounding artefact).
#[test]
fn hold_outside_hypotheses_flags_lemma1() {
    let r = check_scenario(&scenario("hold-outside.toml", true), &cfg(4));
    let c = r.checks.iter().find(|c| c.claim == "lemma1").unwrap();
    assert_eq!(c.verdict, Verdict::Refuted, "{}", c.note);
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
    assert_eq!(v.len(), 6);
    assert!(v.iter().all(|v| *v == Verdict::Consistent), "{v:?}");
    assert!(!r.any_refuted());
    for c in r
        .checks
        .iter()
        .filter(|c| c.claim == "lemma2" && c.stratum.is_none())
    {
        let t = c.tightness_log10.unwrap();
        assert!(t > 0.0 && t < 1.0, "tightness {t}");
    }
    let r = check_scenario(&Scenario::preset("nonvacuous", false).unwrap(), &cfg(20));
    let v = verdicts(&r, "prop1");
    assert_eq!(v.len(), 6);
    assert!(v.iter().all(|v| *v == Verdict::Consistent));
    // Against a periodic attack the windows are independent: exact binomial rows.
    assert!(r
        .checks
        .iter()
        .filter(|c| c.claim == "prop1")
        .all(|c| c.test == jamcheck::check::TestKind::ExactBinomial));
    assert!(!r.any_refuted());
}

/// The paper's presets: nothing violated; Lemma 2's 10^(−3703) is vacuous, not "holds".
#[test]
fn paper_presets_are_clean_and_honest() {
    let r = check_scenario(&Scenario::preset("paper-aware", false).unwrap(), &cfg(10));
    assert!(!r.any_refuted());
    let v = verdicts(&r, "lemma2");
    assert_eq!(v.len(), 6);
    assert!(v.iter().all(|v| *v == Verdict::Vacuous));
    assert_eq!(verdicts(&r, "consensus_reached"), [Verdict::Consistent]);
    let r = check_scenario(
        &Scenario::preset("paper-deterministic", false).unwrap(),
        &cfg(10),
    );
    assert!(!r.any_refuted());
    let v = verdicts(&r, "prop1_improved");
    assert_eq!(v.len(), 6);
    assert!(v.iter().all(|v| *v != Verdict::Refuted));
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

/// No agent has more rows than `max_rows_per_agent` gives for its scenario's attack (the CLI's
/// memory limit counts on it), nor than `MAX_ROWS_PER_AGENT`; the attempt-independent attack
/// reaches its 3 (Proposition 1, its improvement and its tail), and the optimal attacker's
/// target `MAX_ROWS_PER_AGENT`: 1 + 2·8 strata + 2 Proposition 3 rows + 2 tight rows +
/// `worst_case_exact` = 22.
#[test]
fn rows_per_agent_stay_within_their_bound() {
    let mut scenarios: Vec<Scenario> = [
        "paper-deterministic",
        "paper-aware",
        "worst-case",
        "aware-gamma2",
        "nonvacuous",
    ]
    .iter()
    .map(|p| Scenario::preset(p, false).unwrap())
    .collect();
    scenarios.push(scenario("clairvoyant.toml", false));
    let mut most = Vec::new();
    for s in &scenarios {
        let r = check_scenario(s, &cfg(2));
        let bound = max_rows_per_agent(s);
        assert!(bound <= MAX_ROWS_PER_AGENT);
        let n = r.checks.iter().filter_map(|c| c.agent).max().unwrap_or(0);
        let rows = (1..=n)
            .map(|agent| r.checks.iter().filter(|c| c.agent == Some(agent)).count() as u64)
            .max()
            .unwrap_or(0);
        assert!(
            rows <= bound,
            "{}: {rows} rows for an agent, bound {bound}",
            r.name
        );
        most.push((r.name.clone(), rows, bound));
    }
    assert!(
        most.iter()
            .any(|(_, rows, bound)| *rows == 3 && *bound == 3),
        "{most:?}"
    );
    assert!(
        most.iter().any(|(_, rows, _)| *rows == MAX_ROWS_PER_AGENT),
        "{most:?}"
    );
}

/// `check --json` writes its report row by row: the bytes are those of the whole JSON value
/// pretty printed, for a suite with frequency, pathwise and worst-case rows, and for a report
/// without rows.
#[test]
fn json_written_row_by_row_is_the_pretty_printed_report() {
    let s = vec![
        Scenario::preset("nonvacuous", false).unwrap(),
        Scenario::preset("worst-case", false).unwrap(),
    ];
    let mut report = check_suite(&s, &cfg(4)).unwrap();
    assert!(
        report
            .scenarios
            .iter()
            .map(|s| s.checks.len())
            .sum::<usize>()
            > 20
    );
    for _ in 0..2 {
        let mut written = Vec::new();
        report.write_json(&mut written).unwrap();
        let whole = serde_json::to_string_pretty(&report.to_json()).unwrap();
        assert_eq!(String::from_utf8(written).unwrap(), whole);
        for s in &mut report.scenarios {
            s.checks.clear();
        }
    }
}

/// A suite of two scenarios (run in parallel, one family) gives the same report on 1 and 2
/// threads, and its family covers the rows of both.
#[test]
fn suite_report_does_not_depend_on_thread_count() {
    let s = vec![
        Scenario::preset("nonvacuous", false).unwrap(),
        scenario("nonvacuous-aware.toml", false),
    ];
    let run = |t| {
        check_suite(
            &s,
            &CheckConfig {
                threads: Some(t),
                ..cfg(8)
            },
        )
        .unwrap()
    };
    let (a, b) = (run(1), run(2));
    assert_eq!(a.to_json(), b.to_json());
    let single = check_scenario(&s[0], &cfg(8));
    assert!(
        a.family_size > single.family_size,
        "{} {}",
        a.family_size,
        single.family_size
    );
    assert_eq!(a.scenarios.len(), 2);
    assert!(a.scenarios.iter().all(|r| r.family_size == a.family_size));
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
    assert!(r.any_refuted());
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
    assert_eq!(v["family_alpha"], 0.001);
    assert!(v["family_size"].as_u64().unwrap() > 0);
    assert_eq!(v["refuted"], true);
    assert_eq!(v["violated"], true);
    let rows = v["checks"].as_array().unwrap();
    assert!(rows.len() > 30);
    for row in rows {
        for key in ["test", "verdict", "interval", "power"] {
            assert!(row.get(key).is_some(), "missing {key} in {row}");
        }
        if row["verdict"] == "refuted" {
            assert_eq!(row["verdict_alias"], "violated");
        }
    }
    let c = &v["checks"][0];
    for key in [
        "claim",
        "agent",
        "stratum",
        "bound",
        "successes",
        "trials",
        "interval",
        "test",
        "power",
        "verdict_alias",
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
/// κ = 1/5, ρ = 4/5, Δ = 3/5 (γ = 2, 2q^γ = 2/2025) Lemma 2 itself is consistent, but the
/// appendix's eq:last-prob — the *last* attempt of a window succeeds with conditional
/// probability ≥ 2q^γ — is refuted in every budget stratum where that probability is exactly 0.
///
/// Which strata (by hand, eq:wiser-h-tau-1): a window starts with budget b₀; its first slot is
/// jammed for s̲ ≤ min(Δ, b₀/(1 − ρ)) = min(3/5, 5b₀) and the bucket ends the slot at
/// b₁ = min(κ, b₀ + (4/5)(3/5) − s̲) ≥ b₀ + 12/25 − min(3/5, 5b₀). The last slot is jammed for
/// all of Δ (so φ_last = 0 surely) iff b₁/(1 − ρ) ≥ Δ, i.e. b₁ ≥ 3/25. For b₀ ≤ 3/25 the worst
/// case s̲ = 5b₀ gives b₁ ≥ 12/25 − 4b₀ ≥ 3/25 iff b₀ ≤ 9/100 = 0.45κ; for b₀ > 3/25 it would need
/// b₀ ≥ 6/25 > κ. So P[φ_last = 1 | ℋ] = 0 exactly when b₀ ≤ 0.45κ, and positive above (s̲ = 5b₀
/// has positive probability). Of the eighths of κ, the strata [0, 1/8), [1/8, 1/4) and
/// [1/4, 3/8) lie inside; [3/8, 1/2) straddles 0.45 (the average conditional probability there
/// is ≈ 5 %, far above the bound, so no test of averages can refute it).
///
/// 800 replicates: the e-process needs ≈ ln(Jm/α)/(0.875·b) ≈ 1.7·10⁴ all-failure windows per
/// stratum at m = 114; the thinnest zero stratum has ≈ 1.8·10⁴ of them.
#[test]
fn wrong_proof_step_eq_last_prob_is_caught() {
    let r = check_scenario(&Scenario::preset("aware-gamma2", false).unwrap(), &cfg(800));
    let l2 = verdicts(&r, "lemma2");
    assert_eq!(l2.len(), 6);
    assert!(l2.iter().all(|v| *v == Verdict::Consistent), "{l2:?}");
    let last: Vec<_> = r
        .checks
        .iter()
        .filter(|c| c.claim == "lemma2_last_attempt")
        .collect();
    assert_eq!(last.len(), 6 * jamcheck::check::STRATA);
    let zero = [
        "b/κ ∈ [0, 0.125)",
        "b/κ ∈ [0.125, 0.25)",
        "b/κ ∈ [0.25, 0.375)",
    ];
    for c in &last {
        assert_eq!(c.test, jamcheck::check::TestKind::Betting);
        if zero.contains(&c.stratum.as_deref().unwrap()) {
            assert_eq!(
                c.verdict,
                Verdict::Refuted,
                "agent {:?}: {}",
                c.agent,
                c.note
            );
            assert_eq!(c.successes, 0);
        } else {
            assert_eq!(
                c.verdict,
                Verdict::Consistent,
                "{:?} {:?}",
                c.agent,
                c.stratum
            );
            assert!(c.successes > 0);
        }
    }
    assert_eq!(
        last.iter()
            .filter(|c| c.verdict == Verdict::Refuted)
            .count(),
        6 * zero.len()
    );
}

/// Regression (issue "No false verdicts" #1): `nonvacuous` with a periodic attack of σ = 10¹⁵
/// (κ = 0.1 ≥ ρ(1 − ρ)/σ, inside every hypothesis) was refuted on `prop1` because f64 cannot
/// resolve the phase tσ; the exact engine reaches consensus. The guard
/// (`Scenario::float_unresolved`) makes such rows inconclusive: no refutation, exit 0. The
/// same scenario at σ = 10⁵ (resolved) is still tested.
#[test]
fn no_refutation_from_float_error_at_sigma_1e15_and_1e14() {
    use jamcheck::attack::AttackSpec;
    use num_rational::BigRational;
    let base = Scenario::preset("nonvacuous", false).unwrap();
    let bound = base.attack().bound().unwrap().clone();
    for (sigma, resolved) in [
        (1_000_000_000_000_000i64, false),
        (100_000_000_000_000, false),
        (100_000, true),
    ] {
        let s = base
            .with_attack(AttackSpec::Periodic {
                bound: bound.clone(),
                sigma: BigRational::from_integer(sigma.into()),
            })
            .unwrap();
        assert_eq!(s.float_unresolved().is_none(), resolved, "σ = {sigma}");
        let r = check_scenario(&s, &cfg(20));
        let freq: Vec<_> = r.checks.iter().filter(|c| c.bound().is_some()).collect();
        assert!(!freq.is_empty(), "σ = {sigma}: frequency rows exist");
        assert!(
            r.checks.iter().all(|c| c.verdict != Verdict::Refuted),
            "σ = {sigma}: nothing refuted"
        );
        if resolved {
            assert!(
                freq.iter().any(|c| c.verdict == Verdict::Consistent),
                "σ = {sigma}"
            );
        } else {
            assert!(
                freq.iter().all(|c| c.verdict == Verdict::Inconclusive
                    && c.note.contains("f64 cannot be trusted")),
                "σ = {sigma}"
            );
        }
    }
}

/// Regression (issue "No false verdicts" #2): sequential checking never hides a refutation.
/// `aware-gamma2` at 800 replicates refutes eq:last-prob (erratum E2) in the budget strata
/// where its conditional probability is exactly 0; with `--until-decided` and the same
/// maximum the run must not stop at a look where those rows are merely vacuous (too few
/// windows yet), and must end refuted too.
#[test]
fn until_decided_never_hides_a_refutation() {
    let s = Scenario::preset("aware-gamma2", false).unwrap();
    let fixed = check_scenario(&s, &cfg(800));
    assert!(fixed.any_refuted(), "the fixed-size run refutes E2");
    let seq = check_scenario(
        &s,
        &CheckConfig {
            until_decided: true,
            ..cfg(800)
        },
    );
    assert!(
        seq.any_refuted(),
        "stopped after {} replicates",
        seq.replicates
    );
    let refuted = |r: &ScenarioReport| {
        r.checks
            .iter()
            .filter(|c| c.claim == "lemma2_last_attempt" && c.verdict == Verdict::Refuted)
            .count()
    };
    assert!(refuted(&seq) > 0);
}

/// Issue "No false verdicts" #10: the text report ends with a summary (a line per scenario
/// counting its verdicts, the overall line, the exit status); `--quiet` prints only that.
#[test]
fn check_text_ends_with_a_summary_and_quiet_prints_only_it() {
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data");
    let clairvoyant = data.join("clairvoyant.toml");
    let full = jamcheck(&[
        "check",
        "--scenario",
        clairvoyant.to_str().unwrap(),
        "--replicates",
        "5",
    ]);
    assert_eq!(full.status.code(), Some(1));
    let text = String::from_utf8_lossy(&full.stdout).into_owned();
    let at = text.rfind("summary:").expect("a summary");
    assert!(
        text[..at].contains("lemma2"),
        "the per-claim table comes first"
    );
    assert!(text.trim_end().ends_with("exit status 1"), "{text}");
    let quiet = jamcheck(&[
        "check",
        "--scenario",
        clairvoyant.to_str().unwrap(),
        "--replicates",
        "5",
        "--quiet",
    ]);
    assert_eq!(quiet.status.code(), Some(1));
    let q = String::from_utf8_lossy(&quiet.stdout).into_owned();
    assert!(q.trim_start().starts_with("summary:"), "{q}");
    assert!(!q.contains("lemma2_stratified"), "no table with --quiet");
    let line = q
        .lines()
        .find(|l| l.contains(" refuted, "))
        .expect("scenario line");
    assert!(!line.contains(" 0 refuted"), "{line}");
}
