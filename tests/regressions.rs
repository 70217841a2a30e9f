//! Regressions: t_C against a brute-force first entry, and erratum E2 (eq:last-prob) exactly.
mod util;
use jamcheck::attack::{Attack, Aware, NoAttack, Schedule};
use jamcheck::exact::Scalar;
use jamcheck::graph::Graph;
use jamcheck::protocol::ExplicitAttempts;
use jamcheck::sim::{simulate, Claim, RunOptions, System};
use num_rational::BigRational;
#[allow(unused_imports)]
use util::*;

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

/// A `random` attack whose duty (0.95) exceeds ρ = 0.8 runs out of budget and then jams in
/// short, dense intervals; with Δⁱ ≈ 10 ms an agent's jammed attempts taken ahead after a hold
/// expiry reach more than a chunk of the engine's held intervals past the time-ordered
/// queries, and the engine used to loop for ever there (`sim::engine::live`, found by a
/// differential fuzz against the build before the fast paths; seed 2 of this scenario, inside
/// the paper's hypotheses). The run ends, every monitor is quiet, and each agent attempts once
/// per slot: ⌊H/Δⁱ⌋ full slots before the horizon H = 2, and maybe the last, partial one.
#[test]
fn a_budget_starved_random_attack_ends() {
    use jamcheck::scenario::{run_f64, Scenario};
    const SCENARIO: &str = r#"
name = "starved-random"
[graph]
edges = [[1,2],[1,7],[2,3],[2,4],[2,5],[2,6],[3,6],[3,7],[4,6],[6,7]]
[initial]
x = ["0.204", "0.6", "-0.493", "0.6", "0.262", "-0.09", "0.407"]
[protocol]
delta = ["0.00758", "0.01288", "0.00848", "0.00923", "0.01143", "0.01448", "0.00793"]
hold = "0.004"
epsilon = "0.05"
[attack]
kind = "random"
kappa = "0.2"
rho = "0.8"
frequency = "500"
duty = "0.95"
[run]
horizon = "2"
seed = 2
"#;
    let s = Scenario::parse(SCENARIO, None, false).expect("inside the hypotheses");
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let outcomes: Vec<_> = (1..=4)
            .map(|seed| run_f64(&s, seed, &RunOptions::default()))
            .collect();
        let _ = tx.send(outcomes);
    });
    let outcomes = rx
        .recv_timeout(std::time::Duration::from_secs(120))
        .expect("the runs end");
    let deltas: [f64; 7] = [
        0.00758, 0.01288, 0.00848, 0.00923, 0.01143, 0.01448, 0.00793,
    ];
    for (seed, o) in (1..).zip(&outcomes) {
        assert!(o.t_settle.is_none(), "seed {seed} settles: pick another");
        assert_eq!(o.record.total(), 0, "seed {seed}: a monitor fired");
        for (i, d) in deltas.iter().enumerate() {
            let full = (2.0 / d).floor() as u64;
            assert!(
                (full..=full + 1).contains(&o.attempts[i]),
                "seed {seed}, agent {}: {} attempts in {full} full slots",
                i + 1,
                o.attempts[i]
            );
        }
    }
}
