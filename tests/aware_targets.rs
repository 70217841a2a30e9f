//! `attack.targets` of the communication-aware attack (eq:wiser-h-tau-1): the default (all
//! agents) is the paper's attacker, unchanged; aiming at one agent blocks it far more.
mod util;
use util::{jamcheck, stdout};

use jamcheck::attack::AttackSpec;
use jamcheck::scenario::{run_f64, Scenario};
use jamcheck::sim::RunOptions;

fn paper_aware(horizon: i64) -> Scenario {
    Scenario::preset("paper-aware", false)
        .unwrap()
        .with_horizon(util::r(horizon, 1))
        .unwrap()
}

fn with_targets(s: &Scenario, targets: Option<Vec<usize>>) -> Scenario {
    let bound = s.attack().bound().unwrap().clone();
    s.with_attack(AttackSpec::Aware { bound, targets }).unwrap()
}

fn opts() -> RunOptions {
    RunOptions {
        trace: true,
        record_windows: true,
        continue_after_settle: true,
        ..RunOptions::default()
    }
}

/// Listing every agent is the default attacker: same intervals, attempts, successes, windows.
#[test]
fn all_targets_is_the_papers_attacker() {
    let s = paper_aware(4);
    let all = with_targets(&s, Some((0..s.n()).collect()));
    for seed in [1u64, 2] {
        let (a, b) = (run_f64(&s, seed, &opts()), run_f64(&all, seed, &opts()));
        assert_eq!(a.successes, b.successes);
        assert_eq!(a.attempts, b.attempts);
        assert_eq!(a.events, b.events);
        assert_eq!(a.t_consensus, b.t_consensus);
        assert_eq!(a.trace.unwrap().attacks, b.trace.unwrap().attacks);
        let (wa, wb) = (a.windows.unwrap(), b.windows.unwrap());
        assert_eq!(wa.phi_hat, wb.phi_hat);
        assert_eq!(wa.budgets, wb.budgets);
    }
}

/// The CLI output of the preset and of the same scenario with `targets = [1, …, 6]` differ only
/// in the reported key.
#[test]
fn cli_output_with_all_targets_differs_only_in_the_key() {
    let text = jamcheck::scenario::PRESETS
        .iter()
        .find(|(n, _)| *n == "paper-aware")
        .unwrap()
        .1
        .replace(
            "rho = \"0.8\"",
            "rho = \"0.8\"\ntargets = [1, 2, 3, 4, 5, 6]",
        );
    let dir = std::env::temp_dir().join(format!("jamcheck-targets-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("all.toml");
    std::fs::write(&file, text).unwrap();
    let preset = stdout(&jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--seed",
        "1",
        "--json",
    ]));
    let listed = stdout(&jamcheck(&[
        "simulate",
        "--scenario",
        file.to_str().unwrap(),
        "--seed",
        "1",
        "--json",
    ]));
    let strip = |s: &str| {
        let mut v: serde_json::Value = serde_json::from_str(s).unwrap();
        let attack = v["scenario"]["attack"].as_object_mut().unwrap();
        let t = attack.remove("targets");
        (v, t)
    };
    let (a, ta) = strip(&preset);
    let (b, tb) = strip(&listed);
    assert_eq!(ta, None);
    assert_eq!(tb, Some(serde_json::json!("1,2,3,4,5,6")));
    // The name comes from the file, the rest is identical.
    let (mut a, mut b) = (a, b);
    a["scenario"]["name"] = serde_json::Value::Null;
    b["scenario"]["name"] = serde_json::Value::Null;
    assert_eq!(a, b);
    let _ = std::fs::remove_dir_all(&dir);
}

/// With k targets the jamming of a slot lasts until the latest of k uniform attempts, of mean
/// k/(k+1)·Δ; the bucket sustains a mean jam of ρΔ per slot (drain (1 − ρ)s = refill ρ(Δ − s)).
/// With ρ = 0.8: one target (1/2 < ρ) can be jammed in nearly every slot, all six
/// (6/7 > ρ) cannot. So agent 1 gets through far less often when it alone is the target.
#[test]
fn one_target_is_blocked_far_more_than_under_the_papers_attack() {
    let s = paper_aware(5);
    let one = with_targets(&s, Some(vec![0]));
    let (mut all_ok, mut one_ok, mut n) = (0u64, 0u64, 0u64);
    for seed in 1..=3 {
        let a = run_f64(&s, seed, &opts());
        let b = run_f64(&one, seed, &opts());
        all_ok += a.successes[0];
        one_ok += b.successes[0];
        n += b.attempts[0];
        // Assumption 1 holds (same budget rule as the paper's attacker).
        assert_eq!(b.record.count(jamcheck::sim::Claim::Assumption1), 0);
        // The others are no longer the attacker's concern: they get through more often.
        assert!(b.successes[1] > a.successes[1]);
    }
    eprintln!("agent 1 successes: all targets {all_ok}, one target {one_ok} of {n} attempts");
    assert!(all_ok > 0);
    assert!(10 * one_ok < all_ok, "one {one_ok}, all {all_ok}");
}

#[test]
fn targets_are_checked() {
    let text = jamcheck::scenario::PRESETS
        .iter()
        .find(|(n, _)| *n == "paper-aware")
        .unwrap()
        .1;
    for (t, needle) in [
        ("[7]", "agent 7 does not exist"),
        ("[1, 1]", "listed twice"),
        ("[]", "at least one agent"),
        ("[0]", "attack.targets[1]"),
        ("3", "expected an array"),
    ] {
        let e = Scenario::parse(
            &text.replace("rho = \"0.8\"", &format!("rho = \"0.8\"\ntargets = {t}")),
            None,
            false,
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("attack.targets") && e.contains(needle),
            "{t}: {e}"
        );
    }
}
