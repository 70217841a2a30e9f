//! The monitors of the paper's claims fire on planted violations (holds outside Theorem 1) and
//! stay quiet otherwise.
mod util;
use jamcheck::attack::{Clairvoyant, NoAttack};
use jamcheck::scenario::run_f64;
use jamcheck::scenario::{Scenario, ScenarioError};
use jamcheck::sim::{Claim, RunOptions};
#[allow(unused_imports)]
use util::*;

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
    assert_eq!(o.record.violations().len(), 2);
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

/// A planted violation of eq:epsilon-integral (∫Σgⁱ ≤ V(x(0))/α), the `active_time` monitor.
/// Outside KeyLemma (T = 10 ≫ Δ = 1/100), with ε = 30 and d = 1: α = ε − 2dT = 10. Agent 2
/// sits at 301/10 and never attempts; agent 1 succeeds at sᶜ = 10c + 1/200 (c = 0..5) with
/// ave = 301/10 − c/50 ≥ ε, and its next two attempts (10c + 3/200, 10c + 5/200) are jammed, so
/// by the control law uⁱ drops to 0 after moving 1/50 (the second failure follows a failure).
/// gⁱ = 1[t − π < T] stays 1 from s⁰ to s⁵ + T = 60.005 (each success renews π), so
/// G = 60 > V(0)/α = ½(301/10)²/10 = 45.3005, while x never enters D_ε before s⁵.
#[test]
fn active_time_violated_when_hold_exceeds_delta_by_hand() {
    let sys = two_agents([r(0, 1), r(301, 10)], r(1, 100), r(10, 1), r(30, 1));
    let mut t1 = Vec::new();
    let mut jams = Vec::new();
    for c in 0..6i64 {
        let base = r(10 * c, 1);
        t1.extend([&base + r(1, 200), &base + r(3, 200), &base + r(5, 200)]);
        jams.push((&base + r(1, 100), &base + r(3, 100)));
    }
    let mut a = jam(&jams);
    let o = run_explicit(&sys, &t1, &[], &mut a, r(61, 1));
    assert_eq!(o.alpha, r(10, 1));
    assert_eq!(o.v0, r(90601, 200));
    assert!(
        o.record.count(Claim::ActiveTime) >= 1,
        "G = {} {:?}",
        o.active_time,
        o.record.violations()
    );
    let v = o
        .record
        .violations()
        .iter()
        .find(|v| v.claim == Claim::ActiveTime)
        .unwrap();
    // G first exceeds 45.3005 at t ≈ 45.3; the monitor runs at the next event, s⁵ = 50.005.
    assert!(v.time > r(453, 10) && v.time <= r(10001, 200), "{v:?}");
    // The same attempts inside the hypotheses (T = 1/200 < Δ): no active-time violation.
    let sys = two_agents([r(0, 1), r(301, 10)], r(1, 100), r(1, 200), r(30, 1));
    let mut a = jam(&jams);
    let o = run_explicit(&sys, &t1, &[], &mut a, r(61, 1));
    assert_eq!(
        o.record.count(Claim::ActiveTime),
        0,
        "{:?}",
        o.record.violations()
    );
}
