//! The control law eq:control-input and eq:uhat-def against hand-solved cases: ũ at a success,
//! the hold Tⁱ, û after a failure, exact consensus times, the aware attack's budget by hand.
mod util;
use jamcheck::attack::{Attack, Aware, NoAttack};
use jamcheck::graph::Graph;
use jamcheck::protocol::ExplicitAttempts;
use jamcheck::sim::{simulate, Claim, RunOptions, System};
#[allow(unused_imports)]
use util::*;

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
