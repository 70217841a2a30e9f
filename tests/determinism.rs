//! Reproducibility and the presets: value-stable random streams, the same attempts under every
//! attack, float and exact engines agreeing, windows recorded to the horizon.
use approx::assert_abs_diff_eq;
mod util;
#[allow(unused_imports)]
use util::*;

use jamcheck::exact::Scalar;
use jamcheck::protocol::RandomizedAttempts;
use jamcheck::rng::{agent_rng, next_u53};
use jamcheck::scenario::{run_exact, run_f64};
use jamcheck::scenario::{Scenario, PRESETS};
use jamcheck::sim::RunOptions;
use num_rational::BigRational;

#[test]
fn paper_presets_run_violation_free() {
    for (name, _) in PRESETS {
        let s = Scenario::preset(name, false).unwrap();
        for seed in 1..=2 {
            let o = run_f64(&s, seed, &RunOptions::default());
            assert_eq!(
                o.record.total(),
                0,
                "{name} seed {seed}: {:?}",
                o.record.violations()
            );
            assert!(
                o.t_consensus.is_some(),
                "{name} seed {seed} did not reach D_ε"
            );
            assert!(o.t_settle.is_some(), "{name} seed {seed} did not settle");
        }
    }
}

#[test]
fn paper_aware_blocks_every_attempt_for_seconds() {
    // fig:agent-states-wiser-attack: every attempt is blocked for the first ≈ 3 s, until the
    // budget is spent (the paper: until 3.18 with its topology).
    let s = Scenario::preset("paper-aware", false)
        .unwrap()
        .with_horizon(r(5, 2))
        .unwrap();
    let cfg = RunOptions::default();
    let o = run_f64(&s, 1, &cfg);
    assert_eq!(o.successes.iter().sum::<u64>(), 0);
    assert!(o.t_consensus.is_none());
}

#[test]
fn periodic_high_frequency_paper_deterministic_settles() {
    let text = preset_text("paper-deterministic").replace(
        "kind = \"random\"\nkappa = \"0.2\"\nrho = \"0.8\"\n# mean number of attack intervals per unit time: 7935 / 5\nfrequency = \"1587\"\nduty = \"0.8\"",
        "kind = \"periodic\"\nkappa = \"0.2\"\nrho = \"0.8\"\nsigma = \"100000\"",
    );
    let s = Scenario::parse(&text, None, false).unwrap();
    let o = run_f64(&s, 1, &RunOptions::default());
    assert!(o.t_settle.is_some());
    assert_eq!(o.record.total(), 0);
    // About 1 − ρ of the attempts succeed.
    let rate = o.successes.iter().sum::<u64>() as f64 / o.attempts.iter().sum::<u64>() as f64;
    assert_abs_diff_eq!(rate, 0.2, epsilon = 0.02);
}

#[test]
fn float_and_exact_engines_agree() {
    let s = Scenario::preset("nonvacuous", false).unwrap();
    let cfg = RunOptions::default();
    for seed in [1, 4] {
        let f = run_f64(&s, seed, &cfg);
        let e = run_exact(&s, seed, &cfg);
        assert_eq!(f.attempts, e.attempts, "seed {seed}");
        assert_eq!(f.successes, e.successes, "seed {seed}");
        let (tf, te) = (f.t_consensus.unwrap(), e.t_consensus.unwrap().to_f64());
        assert_abs_diff_eq!(tf, te, epsilon = 1e-9);
        assert_eq!(e.record.total(), 0);
        for (a, b) in f.final_x.iter().zip(&e.final_x) {
            assert_abs_diff_eq!(*a, b.to_f64(), epsilon = 1e-9);
        }
    }
}

#[test]
fn float_and_exact_engines_agree_on_the_paper_presets() {
    // The exact replay sees the same attempt times (the same U per slot) and the same attack.
    let cfg = RunOptions {
        record_windows: true,
        ..RunOptions::default()
    };
    for name in ["paper-deterministic", "paper-aware"] {
        let s = Scenario::preset(name, false)
            .unwrap()
            .with_horizon(r(3, 10))
            .unwrap();
        let f = run_f64(&s, 3, &cfg);
        let e = run_exact(&s, 3, &cfg);
        assert_eq!(f.attempts, e.attempts, "{name}");
        assert_eq!(f.successes, e.successes, "{name}");
        assert_eq!(e.record.total(), 0, "{name}: {:?}", e.record.violations());
        for (a, b) in f.final_x.iter().zip(&e.final_x) {
            assert_abs_diff_eq!(*a, b.to_f64(), epsilon = 1e-12);
        }
        let (wf, we) = (f.windows.unwrap(), e.windows.unwrap());
        assert_eq!(wf.phi_hat, we.phi_hat, "{name}");
    }
}

#[test]
fn windows_and_budgets_are_recorded_to_the_horizon() {
    // nonvacuous: γ = 1, Δ̂ = 1, horizon 2000; continuing after settle gives every window.
    let s = Scenario::preset("nonvacuous", false).unwrap();
    assert_eq!(s.gammas(), vec![1; 6]);
    let cfg = RunOptions {
        record_windows: true,
        continue_after_settle: true,
        ..RunOptions::default()
    };
    let o = run_f64(&s.with_horizon(r(200, 1)).unwrap(), 1, &cfg);
    let w = o.windows.as_ref().unwrap();
    for i in 0..6 {
        assert!(w.phi_hat[i].len() >= 199, "{}", w.phi_hat[i].len());
        assert_eq!(w.phi_hat[i].len(), w.budgets[i].len());
        // Periodic σ = 5: windows start at integers, where an attack interval ends:
        // b = κ − ρ(1 − ρ)/σ = 1/20 (and b(0) = κ).
        assert_abs_diff_eq!(w.budgets[i][0], 0.1, epsilon = 1e-12);
        assert!(w.budgets[i][1..].iter().all(|b| (b - 0.05).abs() < 1e-12));
        // γ = 1: φ̂ = φ, and P[φ = 1] = 1 − ρ = 1/2 per slot.
        let ones = w.phi_hat[i].count_ones() as f64 / w.phi_hat[i].len() as f64;
        assert_abs_diff_eq!(ones, 0.5, epsilon = 0.15);
    }
    // Counts stop at t_settle even though attempts continue.
    assert!(o.attempts[0] < 100);
    // The paper's deterministic preset: γ = ⌊1/Δⁱ⌋ + 1 (1/0.0016 = 625 exactly, so 626).
    let s = Scenario::preset("paper-deterministic", false).unwrap();
    assert_eq!(s.gammas(), vec![834, 770, 715, 667, 626, 589]);
}

#[test]
fn attempt_times_are_value_stable() {
    // Pins ChaCha8Rng (rand_chacha =0.9.0), seed_from_u64 + set_stream(i + 1), u = next_u64 >> 11.
    let mut g = agent_rng(1, 0);
    let u: Vec<u64> = (0..3).map(|_| next_u53(&mut g)).collect();
    assert_eq!(u, [7673342580260533, 458586832309823, 5032795548619590]);
    let mut g = agent_rng(1, 1);
    assert_eq!(next_u53(&mut g), 7893856487089742);
    let mut g = jamcheck::rng::attacker_rng(1);
    assert_eq!(next_u53(&mut g), 212066409693097);
    // t₀ = Δ · u/2^53 exactly.
    use jamcheck::protocol::AttemptTimes;
    let mut a = RandomizedAttempts::<BigRational>::new(1, vec![r(1, 1000)]);
    assert_eq!(
        a.attempt(0, 0).unwrap(),
        BigRational::new(
            7673342580260533i64.into(),
            num_bigint::BigInt::from(1000) << 53usize,
        )
    );
}

#[test]
fn same_seed_same_attempts_under_every_attack() {
    let base = Scenario::preset("paper-aware", false).unwrap();
    let text = preset_text("paper-aware").replace("kind = \"aware\"", "kind = \"none\"");
    let none = Scenario::parse(&text, None, false).unwrap();
    let cfg = RunOptions::default();
    let a = run_f64(&base.with_horizon(r(1, 2)).unwrap(), 7, &cfg);
    let b = run_f64(&none.with_horizon(r(1, 2)).unwrap(), 7, &cfg);
    assert_eq!(a.attempts, b.attempts);
    assert!(a.successes.iter().sum::<u64>() < b.successes.iter().sum::<u64>());
}
