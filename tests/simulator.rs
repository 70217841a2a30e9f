//! The simulator against hand-solved cases, planted violations and the paper's presets.
use jamcheck::attack::{Attack, Aware, Clairvoyant, NoAttack, Schedule};
use jamcheck::exact::Scalar;
use jamcheck::graph::Graph;
use jamcheck::protocol::{ExplicitAttempts, RandomizedAttempts};
use jamcheck::rng::{agent_rng, next_u53};
use jamcheck::scenario::{run_exact, run_f64};
use jamcheck::scenario::{Scenario, ScenarioError, PRESETS};
use jamcheck::sim::{simulate, Claim, Outcome, RunOptions, System};
use num_rational::BigRational;

fn r(p: i64, q: i64) -> BigRational {
    BigRational::new(p.into(), q.into())
}

fn two_agents(
    x0: [BigRational; 2],
    delta: BigRational,
    hold: BigRational,
    eps: BigRational,
) -> System<BigRational> {
    System {
        graph: Graph::path(2),
        x0: x0.to_vec(),
        deltas: vec![delta.clone(), delta],
        holds: vec![hold.clone(), hold],
        epsilon: eps,
        gammas: vec![1, 1],
        horizon: r(1, 1),
    }
}

/// Run with explicit attempt times; agent 2 (index 1) attempts at `t2`.
fn run_explicit(
    sys: &System<BigRational>,
    t1: &[BigRational],
    t2: &[BigRational],
    attack: &mut dyn Attack<BigRational>,
    horizon: BigRational,
) -> Outcome<BigRational> {
    let times = ExplicitAttempts::new(vec![t1.to_vec(), t2.to_vec()]);
    let sys = System {
        horizon,
        ..sys.clone()
    };
    let opts = RunOptions {
        trace: true,
        ..RunOptions::default()
    };
    simulate(&sys, times, attack, &opts)
}

/// uⁱ as a step function: the (time, u) rows of the trace for `agent`, without repeats.
fn steps(o: &Outcome<BigRational>, agent: u32) -> Vec<(BigRational, i8)> {
    let mut v: Vec<(BigRational, i8)> = Vec::new();
    for (t, i, _, u) in &o.trace.as_ref().unwrap().states {
        if *i == agent && !matches!(v.last(), Some((_, p)) if p == u) {
            v.push((t.clone(), *u));
        }
    }
    v
}

/// ε = 1, Δ = 1, T = 2/5 (< min(ε/2, Δ)); agent 2 sits at 10 and never attempts, so agent 1
/// always sees ave = 10 − x¹ ≥ ε and every success gives ũ = 1.
fn branch_system() -> System<BigRational> {
    two_agents([r(0, 1), r(10, 1)], r(1, 1), r(2, 5), r(1, 1))
}

/// A schedule of closed intervals given as (start, end), with a budget that never binds.
fn jam(intervals: &[(BigRational, BigRational)]) -> Schedule<BigRational> {
    Schedule::new(r(1000, 1), r(1, 2), intervals.to_vec())
}

#[test]
fn uhat_first_attempt_success_holds_for_t() {
    // k = 0, φ = 1: û₀ = ũ₀ = 1 on [t₀, t₀ + T), then 0 until t₁.
    let o = run_explicit(
        &branch_system(),
        &[r(1, 10), r(17, 10)],
        &[],
        &mut NoAttack::new(r(0, 1)),
        r(3, 1),
    );
    assert_eq!(
        steps(&o, 0),
        vec![
            (r(0, 1), 0),
            (r(1, 10), 1),
            (r(1, 2), 0),
            (r(17, 10), 1),
            (r(21, 10), 0)
        ]
    );
    assert_eq!(o.record.total(), 0);
}

#[test]
fn uhat_first_attempt_jammed_is_zero() {
    // k = 0, φ = 0: û₀ = ũ₀ = 0.
    let mut a = jam(&[(r(0, 1), r(1, 2))]);
    let o = run_explicit(&branch_system(), &[r(1, 10)], &[], &mut a, r(1, 1));
    assert_eq!(steps(&o, 0), vec![(r(0, 1), 0)]);
    assert_eq!(o.successes, vec![0, 0]);
}

#[test]
fn uhat_keeps_previous_input_when_failure_comes_within_hold() {
    // t₀ = 0.9 succeeds, t₁ = 1.1 < t₀ + T fails: û₁ = ũ₀ = 1 and t̃₁ = t₀ + T = 1.3.
    let mut a = jam(&[(r(1, 1), r(12, 10))]);
    let o = run_explicit(
        &branch_system(),
        &[r(9, 10), r(11, 10), r(25, 10)],
        &[],
        &mut a,
        r(2, 1),
    );
    assert_eq!(
        steps(&o, 0),
        vec![(r(0, 1), 0), (r(9, 10), 1), (r(13, 10), 0)]
    );
    assert_eq!(o.record.total(), 0);
}

#[test]
fn uhat_keeps_a_previous_zero() {
    // t₀ = 0.9 and t₁ = 1.1 < t₀ + T both fail: û₁ = ũ₀ = 0.
    let mut a = jam(&[(r(8, 10), r(12, 10))]);
    let o = run_explicit(
        &branch_system(),
        &[r(9, 10), r(11, 10)],
        &[],
        &mut a,
        r(2, 1),
    );
    assert_eq!(steps(&o, 0), vec![(r(0, 1), 0)]);
}

#[test]
fn uhat_is_zero_when_failure_comes_after_hold() {
    // t₀ = 0.1 succeeds, t₁ = 1.5 ≥ t₀ + T fails: û₁ = 0 (already 0 since t₀ + T = 0.5).
    let mut a = jam(&[(r(14, 10), r(16, 10))]);
    let o = run_explicit(
        &branch_system(),
        &[r(1, 10), r(15, 10), r(25, 10)],
        &[],
        &mut a,
        r(3, 1),
    );
    assert_eq!(
        steps(&o, 0),
        vec![
            (r(0, 1), 0),
            (r(1, 10), 1),
            (r(1, 2), 0),
            (r(25, 10), 1),
            (r(29, 10), 0)
        ]
    );
}

#[test]
fn uhat_success_inside_hold_restarts_the_hold() {
    // t₀ = 0.9 and t₁ = 1.1 both succeed: û₁ = ũ₁ = 1, t̃₁ = t₁ + T = 1.5.
    let o = run_explicit(
        &branch_system(),
        &[r(9, 10), r(11, 10), r(29, 10)],
        &[],
        &mut NoAttack::new(r(0, 1)),
        r(2, 1),
    );
    assert_eq!(
        steps(&o, 0),
        vec![(r(0, 1), 0), (r(9, 10), 1), (r(15, 10), 0)]
    );
}

#[test]
fn uhat_success_inside_the_consensus_band_gives_zero() {
    // Path 1–2–3 with x(0) = (0, 1/2, 10), ε = 1: agent 1 sees |ave| = 1/2 < ε at a successful
    // attempt, so ũ = 0 and û = 0 (while agents 2 and 3, which never attempt, stay outside).
    let sys = System {
        graph: Graph::path(3),
        x0: vec![r(0, 1), r(1, 2), r(10, 1)],
        deltas: vec![r(1, 1); 3],
        holds: vec![r(2, 5); 3],
        epsilon: r(1, 1),
        gammas: vec![1; 3],
        horizon: r(2, 1),
    };
    let times = ExplicitAttempts::new(vec![vec![r(1, 10), r(15, 10)], vec![], vec![]]);
    let opts = RunOptions {
        trace: true,
        ..RunOptions::default()
    };
    let o = simulate(&sys, times, &mut NoAttack::new(r(0, 1)), &opts);
    assert_eq!(o.successes, vec![2, 0, 0]);
    assert_eq!(steps(&o, 0), vec![(r(0, 1), 0)]);
    assert_eq!(o.t_consensus, None);
    assert_eq!(o.record.total(), 0);
}

#[test]
fn figure_control_input_example() {
    // figure:control_input: φ₀ = φ₂ = φ₃ = φ₄ = 1, φ₁ = 0; t₁ ≥ t₀ + T (u = 0 from t₀ + T),
    // t₃ < t₂ + T (the input set at t₂ is replaced at t₃), inputs set at t₀, t₃, t₄ last T.
    // (The sign change at t₃ in the figure needs neighbours we do not model here; the timing
    // pattern is the point.)
    let t = [r(1, 10), r(15, 10), r(28, 10), r(31, 10), r(45, 10)];
    let mut a = jam(&[(r(14, 10), r(16, 10))]);
    let o = run_explicit(&branch_system(), &t, &[], &mut a, r(6, 1));
    assert_eq!(
        steps(&o, 0),
        vec![
            (r(0, 1), 0),
            (r(1, 10), 1),  // t₀
            (r(1, 2), 0),   // t₀ + T
            (r(28, 10), 1), // t₂, kept through t₃
            (r(35, 10), 0), // t₃ + T
            (r(45, 10), 1), // t₄
            (r(49, 10), 0), // t₄ + T
        ]
    );
    assert_eq!(o.successes[0], 4);
    assert_eq!(o.record.total(), 0);
}

#[test]
fn exact_consensus_time_two_agents_by_hand() {
    // x(0) = (0, 1), ε = 1/10, T = 1/25 < ε/2, Δ = 1; agent 1 attempts at k + 1/10, agent 2
    // at k + 1/5, no attack. Every move closes the gap by T = 1/25. After 22 moves the gap is
    // 3/25 ≥ ε; the 23rd move (agent 1, slot 11, from 11.1) reaches gap 1/10 halfway:
    // t_C = 11.1 + 1/50 = 278/25; it ends at 11.14 = 557/50 with gap 2/25 < ε (settled).
    let sys = two_agents([r(0, 1), r(1, 1)], r(1, 1), r(1, 25), r(1, 10));
    let t1: Vec<_> = (0..20).map(|k| r(10 * k + 1, 10)).collect();
    let t2: Vec<_> = (0..20).map(|k| r(5 * k + 1, 5)).collect();
    let o = run_explicit(&sys, &t1, &t2, &mut NoAttack::new(r(0, 1)), r(20, 1));
    assert_eq!(o.t_consensus, Some(r(278, 25)));
    assert_eq!(o.t_settle, Some(r(557, 50)));
    assert_eq!(o.final_x, vec![r(12, 25), r(14, 25)]);
    assert_eq!(o.successes, vec![12, 11]);
    assert_eq!(o.record.total(), 0);
    // V(0) = 1/2, α = ε − 2T = 1/50, G = 23 T = 23/25 ≤ V(0)/α = 25.
    assert_eq!(o.v0, r(1, 2));
    assert_eq!(o.active_time, r(23, 25));
}

#[test]
fn aware_attack_budget_exhaustion_by_hand() {
    // figure:wiser_attack_pattern with numbers: Δ = 1, κ = ρ = 1/2.
    // slot 0: attempts 0.3, 0.9 → t̄₀ = 0.9, b(0) = 1/2, s₀ = min(1, b/(1 − ρ)) = 1, 𝒜₀ = [0, 0.9],
    //         b(0.9) = 1/2 − 0.9/2 = 1/20.
    // slot 1: b(1) = 1/20 + 0.1/2 = 1/10, s₁ = 1/5 < t̄₁ − 1 = 0.8: 𝒜₁ = [1, 1.2], b(1.2) = 0;
    //         the attempt at 1.8 succeeds (the budget ran out), the one at 1.2 is blocked.
    // slot 2: b(2) = min(1/2, 0 + 0.8/2) = 2/5, s₂ = 4/5, t̄₂ − 2 = 1/2: 𝒜₂ = [2, 2.5].
    let sys = two_agents([r(0, 1), r(10, 1)], r(1, 1), r(2, 5), r(1, 1));
    let mut a = Aware::new(r(1, 2), r(1, 2), r(1, 1));
    let t1 = [r(3, 10), r(12, 10), r(21, 10)];
    let t2 = [r(9, 10), r(18, 10), r(25, 10)];
    let o = run_explicit(&sys, &t1, &t2, &mut a, r(3, 1));
    assert_eq!(
        o.trace.as_ref().unwrap().attacks,
        vec![(r(0, 1), r(9, 10)), (r(1, 1), r(6, 5)), (r(2, 1), r(5, 2))]
    );
    assert_eq!(o.successes, vec![0, 1]);
    assert_eq!(o.attempts, vec![3, 3]);
    assert_eq!(a.budget(&r(3, 1)), r(3, 20) + r(1, 4));
    assert_eq!(o.record.count(Claim::Assumption1), 0);
}

#[test]
fn lemma1_violated_when_hold_exceeds_delta_by_hand() {
    // T = 3/2 ≥ Δ = 1 (outside KeyLemma): t₀ = 0.9 succeeds, t₁ = 1.2 fails (û₁ = ũ₀,
    // t̃₁ = 2.4), t₂ = 2.1 < t₁ + T fails: û₂ = ũ₁ = 0, so u drops to 0 at 2.1 < π + T = 2.4.
    let sys = two_agents([r(0, 1), r(100, 1)], r(1, 1), r(3, 2), r(10, 1));
    let mut a = jam(&[(r(1, 1), r(12, 10)), (r(2, 1), r(22, 10))]);
    let o = run_explicit(
        &sys,
        &[r(9, 10), r(12, 10), r(21, 10), r(39, 10)],
        &[],
        &mut a,
        r(3, 1),
    );
    assert_eq!(o.record.count(Claim::Lemma1), 1);
    let v = &o.record.violations()[0];
    assert_eq!(
        (v.claim, v.time.clone(), v.agent),
        (Claim::Lemma1, r(21, 10), Some(0))
    );
}

/// A planted violation of the Lyapunov inequality eq:integral-ineq. With T = 3/2 > Δ = 1
/// (outside KeyLemma) agent 1 succeeds at t₀ = 0.99 with ave = 31.1 ≥ ε = 30, then its attempts
/// at 1.2 and 2.01 are jammed, so u¹ drops to 0 at 2.01 (the Lemma 1 violation) while
/// g¹ = 1[t − π < T] stays 1 until π + T = 2.49. By hand: α = ε − 2dT = 30 − 3 = 27,
/// V(0) = ½·31.1² = 483.605; agent 1 moves for s = 1.02 towards agent 2 (|ave| = 30.08 ≥ ε
/// after it, so x stays outside D_ε), hence
/// V(2.49) = ½·30.08² = 452.4032 > V(0) − αG(2.49) = 483.605 − 27·1.5 = 443.105.
#[test]
fn lyapunov_violated_when_hold_exceeds_delta_by_hand() {
    let sys = two_agents([r(0, 1), r(311, 10)], r(1, 1), r(3, 2), r(30, 1));
    let mut a = jam(&[(r(1, 1), r(12, 10)), (r(2, 1), r(22, 10))]);
    let o = run_explicit(
        &sys,
        &[r(99, 100), r(12, 10), r(201, 100), r(39, 10)],
        &[],
        &mut a,
        r(3, 1),
    );
    assert!(o.record.count(Claim::Lemma1) >= 1);
    assert!(
        o.record.count(Claim::Lyapunov) >= 1,
        "{:?} G = {} α = {} V0 = {} x = {:?} end = {}",
        o.record.violations(),
        o.active_time,
        o.alpha,
        o.v0,
        o.final_x,
        o.end_time
    );
    let v = o
        .record
        .violations()
        .iter()
        .find(|v| v.claim == Claim::Lyapunov)
        .unwrap();
    assert!(v.time <= r(249, 100), "{v:?}");
    // Inside the hypotheses (T = 9/10 < Δ) the same attempts give no violation at all.
    let sys = two_agents([r(0, 1), r(311, 10)], r(1, 1), r(9, 10), r(30, 1));
    let mut a = jam(&[(r(1, 1), r(12, 10)), (r(2, 1), r(22, 10))]);
    let o = run_explicit(
        &sys,
        &[r(99, 100), r(12, 10), r(201, 100), r(39, 10)],
        &[],
        &mut a,
        r(3, 1),
    );
    assert_eq!(o.record.total(), 0, "{:?}", o.record.violations());
}

#[test]
fn lemma1_violated_when_hold_exceeds_delta() {
    // The scenario-level planted violation: Tⁱ = 1.5Δⁱ is refused, and reported when allowed.
    let text = preset_text("paper-deterministic")
        .replace("hold_divisor = \"1.01\"", "hold_divisor = \"2/3\"")
        .replace("horizon = \"30\"", "horizon = \"2\"");
    let e = Scenario::parse(&text, None, false).unwrap_err();
    assert!(matches!(e, ScenarioError::Outside { .. }), "{e}");
    assert!(e.to_string().contains("T[1] = 9/5000 must satisfy"), "{e}");
    let s = Scenario::parse(&text, None, true).unwrap();
    assert!(s.outside_hypotheses());
    let o = run_f64(&s, 1, &RunOptions::default());
    assert!(o.record.count(Claim::Lemma1) > 0);
    assert!(o
        .record
        .violations()
        .iter()
        .any(|v| v.claim == Claim::Lemma1));
}

#[test]
fn sign_consistency_violated_when_hold_exceeds_eps_over_2d() {
    // x(0) = (0, ε), both succeed at 1/10 and move towards each other for T = ε > ε/(2d): the
    // gap closes at rate 2, crosses 0 at 0.15 and is −ε at 0.2: both agents move away from their
    // neighbour at the end of the hold (eq:res1 needs T < ε/(2d)).
    let sys = two_agents([r(0, 1), r(1, 10)], r(1, 1), r(1, 10), r(1, 10));
    let o = run_explicit(
        &sys,
        &[r(1, 10)],
        &[r(1, 10)],
        &mut NoAttack::new(r(0, 1)),
        r(1, 1),
    );
    assert_eq!(o.record.count(Claim::SignConsistency), 2);
    assert!(o.record.violations().iter().all(|v| v.time == r(1, 5)));
    // α = ε − 2T < 0 makes eq:integral-ineq weaker than V's own decrease here: no lyapunov
    // violation can be planted this way (see the report in proofs/).
    assert_eq!(o.record.count(Claim::Lyapunov), 0);
}

#[test]
fn clairvoyant_attacker_blocks_everything_within_budget() {
    let sys = two_agents([r(0, 1), r(1, 1)], r(1, 1), r(1, 25), r(1, 10));
    let t1: Vec<_> = (0..5).map(|k| r(10 * k + 1, 10)).collect();
    let mut a = Clairvoyant::new(r(0, 1));
    let o = run_explicit(&sys, &t1, &t1, &mut a, r(5, 1));
    assert_eq!(o.successes, vec![0, 0]);
    assert_eq!(o.attempts, vec![5, 5]);
    assert_eq!(o.t_consensus, None);
    assert_eq!(o.record.total(), 0);
}

fn preset_text(name: &str) -> String {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1
        .to_string()
}

#[test]
fn schedule_breaking_assumption1_is_refused() {
    // κ = 0.2, ρ = 0.8: [0, 0.5] and [1, 1.5] leave b = 0.1 and refill to κ; [2, 3.1] lasts
    // longer than κ/(1 − ρ) = 1 and ends with b = 0.2 − 0.2 · 1.1 = −1/50.
    let dir = std::env::temp_dir().join(format!("jamcheck-sched-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("attack.csv"), "a,tau\n0,0.5\n1,0.5\n2,1.1\n").unwrap();
    let text = preset_text("paper-deterministic").replace(
        "kind = \"random\"\nkappa = \"0.2\"\nrho = \"0.8\"\n# mean number of attack intervals per unit time: 7935 / 5\nfrequency = \"1587\"\nduty = \"0.8\"",
        "kind = \"schedule\"\nkappa = \"0.2\"\nrho = \"0.8\"\nfile = \"attack.csv\"",
    ).replace("horizon = \"30\"", "horizon = \"4\"");
    let path = dir.join("s.toml");
    std::fs::write(&path, &text).unwrap();
    let e = Scenario::from_file(&path, false).unwrap_err().to_string();
    assert!(e.contains("interval 3 [a, a + tau] = [2, 31/10]"), "{e}");
    assert!(e.contains("b = -1/50 < 0"), "{e}");
    // Allowed: the assumption1 monitor reports it at the end of that interval.
    let s = Scenario::from_file(&path, true).unwrap();
    let o = run_f64(&s, 1, &RunOptions::default());
    let v: Vec<_> = o
        .record
        .violations()
        .iter()
        .filter(|v| v.claim == Claim::Assumption1)
        .collect();
    assert_eq!(v.len(), 1);
    assert!((v[0].time - 3.1).abs() < 1e-12);
    // Inline intervals behave the same.
    let inline = text.replace(
        "file = \"attack.csv\"",
        "intervals = [[0, 0.5], [1, 0.5], [2, 1.1]]",
    );
    let e = Scenario::parse(&inline, None, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("interval 3"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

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
    assert!((rate - 0.2).abs() < 0.02, "{rate}");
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
        assert!((tf - te).abs() < 1e-9, "seed {seed}: {tf} vs {te}");
        assert_eq!(e.record.total(), 0);
        for (a, b) in f.final_x.iter().zip(&e.final_x) {
            assert!((a - b.to_f64()).abs() < 1e-9);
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
            assert!((a - b.to_f64()).abs() < 1e-12, "{name}");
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
        assert!((w.budgets[i][0] - 0.1).abs() < 1e-12);
        assert!(w.budgets[i][1..].iter().all(|b| (b - 0.05).abs() < 1e-12));
        // γ = 1: φ̂ = φ, and P[φ = 1] = 1 − ρ = 1/2 per slot.
        let ones = w.phi_hat[i].count_ones() as f64 / w.phi_hat[i].len() as f64;
        assert!((ones - 0.5).abs() < 0.15, "{ones}");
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

#[test]
fn scenario_errors_name_the_problem() {
    let t = preset_text("paper-aware");
    let e = Scenario::parse(&t.replace("[[1,2],", "[[1,2],[7,8],"), None, false).unwrap_err();
    assert!(e.to_string().contains("graph.edges"), "{e}");
    let e = Scenario::parse(
        &t.replace(
            "delta = \"0.001\"",
            "delta = [\"0.001\", \"0.001\", \"0.001\", \"0.001\", \"0.001\", \"0.002\"]",
        ),
        None,
        false,
    )
    .unwrap_err();
    assert!(e.to_string().contains("common slot length"), "{e}");
    let e = Scenario::parse(&t.replace("rho = \"0.8\"", "rho = \"1\""), None, false).unwrap_err();
    assert!(e.to_string().contains("rho = 1 is outside (0, 1)"), "{e}");
    let e =
        Scenario::parse(&t.replace("kappa = \"0.2\"", "kappa = \"-1\""), None, true).unwrap_err();
    assert!(e.to_string().contains("kappa = -1 is negative"), "{e}");
    let e = Scenario::parse(&t.replace("x = [", "x = [1, "), None, false).unwrap_err();
    assert!(
        e.to_string().starts_with("initial.x: expected 6 values"),
        "{e}"
    );
}

/// t_C is the exact first entry inf{t : x(t) ∈ D_ε}: on random exact scenarios (path of 3
/// agents, random rational states, attempt times and jamming schedules) the engine's t_C equals
/// a brute-force computation from the trajectory (on each piece between input changes every
/// aveⁱ is linear, so {t : |aveⁱ(t)| < ε ∀i} is an open interval computed directly).
/// Regression for a stale crossing event that skipped the end-of-instant bookkeeping.
#[test]
fn consensus_time_matches_brute_force_first_entry() {
    use rand::{Rng, SeedableRng};
    fn first_entry(
        g: &Graph,
        x0: &[BigRational],
        trace: &[(BigRational, u32, BigRational, i8)],
        eps: &BigRational,
        end: &BigRational,
    ) -> Option<BigRational> {
        let n = g.n();
        let mut times: Vec<BigRational> = trace.iter().map(|e| e.0.clone()).collect();
        times.push(end.clone());
        times.sort();
        times.dedup();
        let mut rows = trace.to_vec();
        rows.sort_by(|a, b| a.0.cmp(&b.0));
        let (mut u, mut x, mut idx) = (vec![0i8; n], x0.to_vec(), 0);
        let mut t_prev = r(0, 1);
        for w in 0..times.len() {
            let t = &times[w];
            for i in 0..n {
                x[i] = &x[i] + BigRational::from_integer((u[i] as i64).into()) * (t - &t_prev);
            }
            t_prev = t.clone();
            while idx < rows.len() && rows[idx].0 == *t {
                u[rows[idx].1 as usize] = rows[idx].3;
                idx += 1;
            }
            if w + 1 == times.len() {
                break;
            }
            let (mut lo, mut hi, mut empty) = (t.clone(), times[w + 1].clone(), false);
            for i in 0..n {
                let (mut a, mut m) = (r(0, 1), 0i64);
                for &j in g.neighbors(i) {
                    a = a + &x[j as usize] - &x[i];
                    m += u[j as usize] as i64 - u[i] as i64;
                }
                if m == 0 {
                    empty |= a.clone().abs() >= *eps;
                    continue;
                }
                let mm = BigRational::from_integer(m.into());
                let s1 = t + (eps - &a) / &mm;
                let s2 = t + (-eps.clone() - &a) / &mm;
                let (l, h) = if s1 < s2 { (s1, s2) } else { (s2, s1) };
                if l > lo {
                    lo = l;
                }
                if h < hi {
                    hi = h;
                }
            }
            if !empty && lo < hi {
                return Some(lo);
            }
        }
        None
    }
    let mut mismatches = Vec::new();
    for seed in 0..600u64 {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let g = Graph::path(3);
        let eps = r(1, 1);
        let x0: Vec<BigRational> = (0..3).map(|_| r(rng.random_range(-12..=12), 8)).collect();
        let slots = 12u64;
        let times: Vec<Vec<BigRational>> = (0..3)
            .map(|_| {
                (0..slots)
                    .map(|k| r(k as i64 * 20 + rng.random_range(0..20), 20))
                    .collect()
            })
            .collect();
        let sys = System {
            graph: g.clone(),
            x0: x0.clone(),
            deltas: vec![r(1, 1); 3],
            holds: vec![r(1, 5); 3],
            epsilon: eps.clone(),
            gammas: vec![1; 3],
            horizon: r(slots as i64, 1),
        };
        let opts = RunOptions {
            trace: true,
            ..RunOptions::default()
        };
        let mut att: Box<dyn Attack<BigRational>> = if seed % 2 == 0 {
            Box::new(NoAttack::new(r(0, 1)))
        } else {
            let (mut iv, mut a) = (vec![], 0i64);
            for _ in 0..6 {
                a += rng.random_range(1..30);
                let l = rng.random_range(0..10);
                iv.push((r(a, 20), r(a + l, 20)));
                a += l;
            }
            Box::new(Schedule::new(r(1000, 1), r(1, 2), iv))
        };
        let o = simulate(&sys, ExplicitAttempts::new(times), att.as_mut(), &opts);
        let hz = r(slots as i64, 1);
        let end = if o.t_settle.is_some() {
            &hz + r(1, 1)
        } else {
            hz.clone()
        };
        let fe = first_entry(&g, &x0, &o.trace.as_ref().unwrap().states, &eps, &end)
            .filter(|v| *v <= hz);
        if fe != o.t_consensus || o.record.total() > 0 {
            mismatches.push((seed, fe, o.t_consensus.clone()));
        }
    }
    assert!(mismatches.is_empty(), "{mismatches:?}");
}

/// Erratum E2 of proofs/lemma2.md, exactly: the appendix's eq:last-prob claims that the *last*
/// attempt of a Δ̂-window succeeds with conditional probability ≥ 2q^γ given ℋ_{k−1}; with
/// κ = 1/5, ρ = 4/5, Δ = 3/5 (γ = 2, Δ̂ = 6/5, 2q^γ = 2/2025) there is a window-0 history after
/// which it succeeds with probability 0. By hand (aware attack, eq:wiser-h-tau-1):
/// slot 0: t̄₀ = 113/200, b(0) = 1/5, s₀ = 3/5 → 𝒜₀ = [0, 113/200], b = 1/5 − 113/1000 = 87/1000;
///         refill (4/5)(7/200) → b(3/5) = 23/200.
/// slot 1: t̄₁ = 119/100, s₁ = b/(1−ρ) = 23/40 < t̄₁ − 3/5 → 𝒜₁ = [3/5, 47/40], b = 0;
///         refill (4/5)(1/40) → b(6/5) = 1/50 (window 1 starts with b/κ = 1/10).
/// slot 2: s₂ = 1/10 → jam [6/5, 13/10] at most, then the budget refills to κ by 1.55 < 9/5.
/// slot 3: b(9/5) = 1/5, s₃ = min(3/5, 1) = 3/5: the attacker jams from 9/5 until the last
/// attempt t̄₃ ≥ agent 1's, whatever the attempt times — the last attempt always fails, while
/// agent 1's slot-2 attempt after 13/10 succeeds (so Lemma 2 itself survives).
#[test]
fn lemma2_last_attempt_step_fails_exactly() {
    let sys = two_agents([r(0, 1), r(10, 1)], r(3, 5), r(1, 2), r(1, 1));
    for a in 1..=9i64 {
        for b in 0..=9i64 {
            // agent 1: slots 0, 1 jammed; slot 2 at 1.3 + a·0.05 (< 1.8); slot 3 at 1.8 + b·0.06
            let t1 = [r(1, 10), r(7, 10), r(130 + 5 * a, 100), r(180 + 6 * b, 100)];
            // agent 2 makes t̄₀ = 113/200 and t̄₁ = 119/100, then attempts early in slots 2, 3
            let t2 = [r(113, 200), r(119, 100), r(125, 100), r(181, 100)];
            let mut att = Aware::new(r(1, 5), r(4, 5), r(3, 5));
            let o = run_explicit(&sys, &t1, &t2, &mut att, r(12, 5));
            let attacks = &o.trace.as_ref().unwrap().attacks;
            assert_eq!(attacks[0], (r(0, 1), r(113, 200)));
            assert_eq!(attacks[1], (r(3, 5), r(47, 40)));
            assert_eq!(attacks[2], (r(6, 5), r(13, 10)));
            // the last slot is jammed up to the latest attempt t̄₃ ≥ agent 1's
            let last = r(180 + 6 * b, 100).max(r(181, 100));
            assert_eq!(attacks[3], (r(9, 5), last));
            // agent 1: only its slot-2 attempt succeeds; the window's last attempt fails
            assert_eq!(o.successes[0], 1, "a = {a}, b = {b}");
            assert_eq!(o.record.count(Claim::Assumption1), 0);
        }
    }
}
