//! Regression tests of the exact window probabilities under the communication-aware attack
//! eq:wiser-h-tau-1 (`src/bounds/aware_exact.rs`, `proofs/lemma2-tight.md`): the γ = 1 closed
//! form, a hand case for γ = 2, a Monte Carlo simulation of the slot dynamics written here from
//! the definition (independent of the DP), the inequality min_b ≥ c^γ/γ! of the sharper Lemma 2,
//! agreement with the crate's simulator, and the CLI.

use jamcheck::bounds::aware_exact::{aware_exact, AwareExactError};
use jamcheck::bounds::lemma2_tight_bound;
use jamcheck::bounds::Window;
use jamcheck::params::Params;
use num_rational::BigRational;
use num_traits::{One, ToPrimitive, Zero};
use rand::Rng;
use rand_chacha::rand_core::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::process::Command;

fn r(p: i64, q: i64) -> BigRational {
    BigRational::new(p.into(), q.into())
}

fn setup(k: &str, rho: &str, d: &str) -> (Params, Window) {
    let p = Params::parse(k, rho, d).unwrap();
    let w = Window::new(p.bound(), &p.deltas()[0]);
    (p, w)
}

fn f(x: &BigRational) -> f64 {
    x.to_f64().unwrap()
}

/// One window of the attack, simulated from its definition: in each slot the attacker jams
/// the closed interval [0, L], L = min(t̄, s), s = min(Δ, b/(1−ρ)), t̄ the last target offset;
/// the budget drains at 1−ρ while jamming and refills at ρ for the rest of the slot, capped at
/// κ. Agent 0 (a target) succeeds in the window iff one of its offsets falls outside [0, L].
#[allow(clippy::too_many_arguments)]
fn window_by_simulation(
    kappa: f64,
    rho: f64,
    delta: f64,
    gamma: u64,
    targets: usize,
    b: &mut f64,
    rng: &mut ChaCha8Rng,
) -> bool {
    let mut success = false;
    for _ in 0..gamma {
        let offsets: Vec<f64> = (0..targets).map(|_| rng.random::<f64>() * delta).collect();
        let t_bar = offsets.iter().cloned().fold(0.0, f64::max);
        let s = (*b / (1.0 - rho)).min(delta);
        let l = t_bar.min(s);
        if offsets[0] > l {
            success = true;
        }
        *b = (*b - (1.0 - rho) * l + rho * (delta - l)).min(kappa);
    }
    success
}

fn monte_carlo(kr: (f64, f64, f64), gamma: u64, targets: usize, b0: f64, n: u64, seed: u64) -> f64 {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut hits = 0u64;
    for _ in 0..n {
        let mut b = b0;
        if window_by_simulation(kr.0, kr.1, kr.2, gamma, targets, &mut b, &mut rng) {
            hits += 1;
        }
    }
    hits as f64 / n as f64
}

/// γ = 1: P[φ̂ = 1 | b] = 1 − b/((1−ρ)Δ) (blocked iff U ≤ s(b) = b/(1−ρ) < Δ), whatever K.
#[test]
fn gamma_one_closed_form() {
    for (k, rho, d) in [
        ("0.1", "0.5", "1"),
        ("1/7", "2/3", "1"),
        ("0", "1/2", "1/3"),
    ] {
        let (p, w) = setup(k, rho, d);
        assert_eq!(w.gamma_u64(), Some(1));
        let one = BigRational::one();
        let scale = (&one - p.rho()) * w.delta();
        for targets in 1..=4 {
            let a = aware_exact(p.bound(), &w, 4, targets).unwrap();
            for j in 0..=8 {
                let b = p.kappa() * r(j, 8);
                assert_eq!(a.success.eval(&b).unwrap(), &one - &b / &scale);
            }
            let full = &one - p.kappa() / &scale;
            assert_eq!(a.at_full_budget.exact_value(), Some(&full));
            assert_eq!(a.min_over_budget.exact_value(), Some(&full));
            assert_eq!(a.argmin.exact_value(), Some(p.kappa()));
        }
    }
}

/// γ = 2, K = 1, κ = 1/5, ρ = 4/5, Δ = 3/5, b = κ (by hand): s = Δ, so slot 1 is always blocked
/// with L = U and b' = min(1/5, 17/25 − U); slot 2 is blocked with probability
/// min(1, b'/(3/25)), which is 1 for U ≤ 14/25. P[both blocked] = (14/25 + ∫_{14/25}^{3/5}
/// (17/25 − u)(25/3) du)/(3/5) = (14/25 + 1/30)(5/3) = 89/90: success 1/90. And b = 0 always
/// succeeds (s = 0).
#[test]
fn gamma_two_by_hand() {
    let (p, w) = setup("1/5", "4/5", "3/5");
    let a = aware_exact(p.bound(), &w, 6, 1).unwrap();
    assert_eq!(a.at_full_budget.exact_value(), Some(&r(1, 90)));
    for targets in 1..=6 {
        let a = aware_exact(p.bound(), &w, 6, targets).unwrap();
        assert_eq!(
            a.success.eval(&BigRational::zero()),
            Some(BigRational::one())
        );
    }
}

/// Monte Carlo cross-check (fixed seeds; tolerance 5 binomial standard deviations).
#[test]
fn monte_carlo_agrees() {
    let n = 200_000u64;
    type Case = (
        &'static str,
        &'static str,
        &'static str,
        usize,
        [(i64, i64); 3],
    );
    let cases: [Case; 3] = [
        ("1/5", "4/5", "3/5", 6, [(1, 5), (1, 10), (1, 20)]),
        ("1/5", "4/5", "3/5", 1, [(1, 5), (3, 25), (1, 25)]),
        ("1/5", "4/5", "2/5", 3, [(1, 5), (7, 100), (3, 20)]),
    ];
    let mut seed = 11;
    for (k, rho, d, targets, budgets) in cases {
        let (p, w) = setup(k, rho, d);
        let a = aware_exact(p.bound(), &w, 6, targets as u64).unwrap();
        let kr = (f(p.kappa()), f(p.rho()), f(w.delta()));
        for (bn, bd) in budgets {
            let b = r(bn, bd);
            let exact = f(&a.success.eval(&b).unwrap());
            seed += 1;
            let mc = monte_carlo(kr, w.gamma_u64().unwrap(), targets, f(&b), n, seed);
            let sd = (exact * (1.0 - exact) / n as f64).sqrt();
            assert!(
                (mc - exact).abs() <= 5.0 * sd,
                "κ={k} ρ={rho} Δ={d} K={targets} b={b}: exact {exact}, MC {mc} (sd {sd})"
            );
        }
    }
}

/// The sharper Lemma 2 (proofs/lemma2-tight.md) applied to this attacker: min over the budget
/// ≥ c^γ/γ!, on a grid of parameters with γ ≤ 4 and K ≤ 4.
#[test]
fn minimum_dominates_the_universal_bound() {
    let mut checked = 0;
    for (k, rho, d) in [
        ("1/5", "4/5", "3/5"),
        ("1/5", "4/5", "2/5"),
        ("1/5", "4/5", "0.3"),
        ("0.1", "0.5", "1"),
        ("0.3", "0.3", "0.2"),
        ("1/3", "1/2", "0.4"),
        ("1", "0.1", "0.3"),
        ("0.05", "0.9", "0.2"),
    ] {
        let (p, w) = setup(k, rho, d);
        let g = w.gamma_u64().unwrap();
        assert!(g <= 4, "{k} {rho} {d}: γ = {g}");
        let tight = lemma2_tight_bound(&w).exact_value().unwrap().clone();
        for targets in 1..=4u64 {
            let a = aware_exact(p.bound(), &w, 4, targets).unwrap();
            assert_eq!(
                a.min_over_budget.at_least(&tight),
                Some(true),
                "{k} {rho} {d} K={targets}"
            );
            // the minimum is ≤ the value at full budget and at every breakpoint
            let m_hi = a.min_over_budget.enclosure().hi().to_rational().unwrap();
            for piece in a.success.pieces() {
                assert!(m_hi <= piece.poly.eval(&piece.lo));
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 32);
}

/// The crate's simulator (`jamcheck simulate --preset aware-gamma2 --windows`) against the
/// exact success function: the long-run window frequency of the simulator's attacker equals the
/// mean of P[φ̂ = 1 | b] over the budgets b at the window starts. The budgets' law is sampled
/// here with the definition-level slot simulation; each agent's frequency (1000 windows, 3 runs)
/// must lie within 5 binomial standard deviations of that mean.
#[test]
fn simulator_window_frequencies_agree() {
    let (p, w) = setup("1/5", "4/5", "3/5");
    let a = aware_exact(p.bound(), &w, 6, 6).unwrap();
    let kr = (f(p.kappa()), f(p.rho()), f(w.delta()));
    // Budget chain from b = κ: mean of the exact success over 40 000 window starts.
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut b = kr.0;
    let mut sum = 0.0;
    let windows = 40_000;
    for _ in 0..windows {
        let b_q = BigRational::from_float(b).unwrap().min(p.kappa().clone());
        sum += f(&a.success.eval(&b_q.max(BigRational::zero())).unwrap());
        window_by_simulation(kr.0, kr.1, kr.2, 2, 6, &mut b, &mut rng);
    }
    let mean = sum / windows as f64;
    let out = Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args([
            "simulate",
            "--preset",
            "aware-gamma2",
            "--windows",
            "--json",
            "--runs",
            "3",
        ])
        .output()
        .unwrap();
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let (mut ones, mut count) = (vec![0u64; 6], vec![0u64; 6]);
    for run in v["runs"].as_array().unwrap() {
        for i in 0..6 {
            ones[i] += run["windows"]["phi_hat_ones"][i].as_u64().unwrap();
            count[i] += run["windows"]["count"][i].as_u64().unwrap();
        }
    }
    for i in 0..6 {
        let freq = ones[i] as f64 / count[i] as f64;
        let sd = (mean * (1.0 - mean) / count[i] as f64).sqrt();
        assert!(
            (freq - mean).abs() <= 5.0 * sd + 0.005,
            "agent {i}: simulator {freq}, exact mean {mean} (sd {sd})"
        );
    }
    // and every window is at least the exact minimum (here at full budget)
    assert!(mean >= a.min_over_budget.approx());
}

#[test]
fn errors_are_typed() {
    let (p, w) = setup("1/5", "4/5", "3/5");
    assert_eq!(
        aware_exact(p.bound(), &w, 0, 0).unwrap_err(),
        AwareExactError::NoAgents
    );
    assert!(matches!(
        aware_exact(p.bound(), &w, 3, 4),
        Err(AwareExactError::Targets { .. })
    ));
    let (p, w) = setup("0.2", "0.8", "0.001");
    assert!(matches!(
        aware_exact(p.bound(), &w, 3, 3),
        Err(AwareExactError::OutOfReach(_))
    ));
}

fn jamcheck(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args(args)
        .output()
        .expect("run jamcheck")
}

#[test]
fn cli_aware_exact() {
    let out = jamcheck(&[
        "bounds",
        "--kappa",
        "1/5",
        "--rho",
        "4/5",
        "--delta",
        "3/5",
        "--attack",
        "aware",
        "--agents",
        "6",
        "--targets",
        "1",
        "--json",
    ]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let a = &v["aware_exact"];
    assert_eq!(a["agents"], 6);
    assert_eq!(a["targets"], 1);
    assert_eq!(a["at_full_budget"]["exact"], "1/90");
    for key in ["exact", "lo", "hi", "log10", "budget"] {
        assert!(a["min_over_budget"].get(key).is_some(), "{key}");
    }
    let human = String::from_utf8(
        jamcheck(&[
            "bounds", "--kappa", "1/5", "--rho", "4/5", "--delta", "3/5", "--attack", "aware",
            "--agents", "6",
        ])
        .stdout,
    )
    .unwrap();
    assert!(human.contains("eq:wiser-h-tau-1") && human.contains("[exact]"));
    // the paper example: out of reach, said so, exit 0
    let out = jamcheck(&["bounds", "--attack", "aware", "--agents", "3", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["aware_exact"]["out_of_reach"].as_str().is_some());
    // bad input: exit 2 with a message naming the parameter
    for (args, needle) in [
        (
            vec!["bounds", "--attack", "aware", "--agents", "0"],
            "--agents",
        ),
        (
            vec![
                "bounds",
                "--attack",
                "aware",
                "--agents",
                "2",
                "--targets",
                "3",
            ],
            "--targets",
        ),
        (
            vec![
                "bounds",
                "--attack",
                "aware",
                "--agents",
                "2",
                "--delta",
                "0.001,0.002",
            ],
            "common slot length",
        ),
        (vec!["bounds", "--attack", "aware"], "--agents"),
        (vec!["bounds", "--agents", "3"], "--attack aware"),
    ] {
        let out = jamcheck(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// γ = 2 at full budget with s(κ) = Δ (κ ≥ (1−ρ)Δ), any K, by a closed form: slot 1 is blocked
/// surely and L = T̄ (max of K uniforms, no atom since s = Δ); slot 2 is blocked surely iff
/// L ≤ x₀ = κ + ρΔ − (1−ρ)Δ, else with probability (κ + ρΔ − L)/((1−ρ)Δ). So
/// P[both blocked] = (x₀/Δ)^K + ∫_{x₀}^{Δ} (κ+ρΔ−x)/((1−ρ)Δ) · K x^{K−1}/Δ^K dx, integrated
/// here by hand: ∫(A − x)K x^{K−1} dx = A x^K − K x^{K+1}/(K+1).
#[test]
fn gamma_two_full_budget_closed_form() {
    let (p, w) = setup("1/5", "4/5", "3/5");
    let one = BigRational::one();
    let (kappa, rho, d) = (p.kappa().clone(), p.rho().clone(), w.delta().clone());
    let rd = (&one - &rho) * &d;
    assert!(kappa >= rd);
    let a_const = &kappa + &rho * &d;
    let x0 = &a_const - &rd;
    for k in 1..=6u32 {
        let kk = BigRational::from_integer(k.into());
        let prim = |x: &BigRational| {
            &a_const * num_traits::pow(x.clone(), k as usize)
                - &kk * num_traits::pow(x.clone(), k as usize + 1) / (&kk + &one)
        };
        let blocked = num_traits::pow(&x0 / &d, k as usize)
            + (prim(&d) - prim(&x0)) / (&rd * num_traits::pow(d.clone(), k as usize));
        let a = aware_exact(p.bound(), &w, 6, k as u64).unwrap();
        assert_eq!(
            a.at_full_budget.exact_value(),
            Some(&(&one - blocked)),
            "K = {k}"
        );
    }
}

mod property {
    use super::*;
    use proptest::prelude::*;

    fn params() -> impl Strategy<Value = (BigRational, BigRational, BigRational, u64)> {
        (1i64..30, 1i64..20, 1i64..99, 1i64..40, 1u64..4).prop_filter_map(
            "γ ≤ 3",
            |(a, b, c, e, k)| {
                let kappa = r(a, b * 10);
                let rho = r(c, 100);
                let delta = r(e, 40);
                let low = &kappa / (BigRational::one() - &rho);
                ((&low / &delta).to_integer() < 3.into()).then_some((kappa, rho, delta, k))
            },
        )
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// For random parameters with γ ≤ 3 and K ≤ 3: every value of b ↦ P[φ̂ = 1 | b] lies in
        /// [min_b, 1], it is 1 at b = 0, and min_b ≥ c^γ/γ! (proofs/lemma2-tight.md).
        #[test]
        fn success_is_a_probability_above_the_universal_bound(
            (kappa, rho, delta, k) in params(), j in 0i64..=16
        ) {
            let bound = jamcheck::params::DurationBound::new(kappa.clone(), rho).unwrap();
            let w = Window::new(&bound, &delta);
            let a = aware_exact(&bound, &w, 3, k).unwrap();
            let b = &kappa * r(j, 16);
            let v = a.success.eval(&b).unwrap();
            prop_assert!(v <= BigRational::one());
            prop_assert_eq!(a.success.eval(&BigRational::zero()).unwrap(), BigRational::one());
            // min_b ≤ v: the certified lower end of the minimum is ≤ v
            let m_lo = a.min_over_budget.enclosure().lo().to_rational().unwrap();
            prop_assert!(m_lo <= v);
            let tight = jamcheck::bounds::lemma2_tight_bound(&w);
            prop_assert_eq!(a.min_over_budget.at_least(tight.exact_value().unwrap()), Some(true));
        }
    }
}
