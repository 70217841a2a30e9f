//! The window-optimal attacker (`attack.kind = "optimal"`) and the rows that test it.
//!
//! - Assumption 1 holds exactly: its intervals are swept in BigRational against the definition
//!   |Ā(τ, t)| ≤ κ + ρ(t − τ) (eq:attack-duration-condition) over all pairs (interval start,
//!   interval end) — written here, independently of `attack/budget.rs` — and the `assumption1`
//!   monitor stays quiet in f64 and in the exact replay;
//! - its integer bucket equals the real-time bucket at every cell boundary (exact run);
//! - f64 and exact runs with the same seed attack the same windows with the same intervals;
//! - the attacked windows succeed with frequency V_m (two-sided certified test, α = 10⁻³: with
//!   the fixed seed the test is deterministic; over seeds it would fail with probability
//!   ≤ 10⁻³), and planted wrong values (V_32 for the m = 64 attacker, V_64 shifted by 10 %)
//!   are refuted on the same data;
//! - a planted sub-optimal table makes the `worst_case_exact` row fire inside `check`.
mod util;
use util::r;

use jamcheck::attack::{AttackSpec, JamTable, Optimal};
use jamcheck::bounds::worst_case::{irwin_hall_local, WorstCase};
use jamcheck::bounds::Window;
use jamcheck::check::two_sided::two_sided;
use jamcheck::check::{check_scenario, CheckConfig, ScenarioReport};
use jamcheck::scenario::{optimal_attack, run_against, run_keeping_attack, PerAgent, Scenario};
use jamcheck::sim::{Claim, RunOptions};
use num_rational::BigRational;
use num_traits::Zero;
use std::sync::Arc;

fn preset(horizon: i64) -> Scenario {
    Scenario::preset("worst-case", false)
        .unwrap()
        .with_horizon(r(horizon, 1))
        .unwrap()
}

fn table_of(s: &Scenario) -> (Arc<JamTable>, usize) {
    match s.attack() {
        AttackSpec::Optimal { table, target, .. } => (Arc::clone(table), *target),
        other => panic!("not optimal: {other:?}"),
    }
}

fn trace_opts() -> RunOptions {
    RunOptions {
        trace: true,
        record_windows: true,
        continue_after_settle: true,
        ..RunOptions::default()
    }
}

/// Assumption 1 by its definition: for all τ ≤ t, |Ā(τ, t)| ≤ κ + ρ(t − τ). The left side minus
/// ρ(t − τ) is largest with τ at an interval start and t at an interval end, so those pairs
/// suffice. Returns the first violating pair.
fn assumption1_sweep(
    kappa: &BigRational,
    rho: &BigRational,
    iv: &[(BigRational, BigRational)],
) -> Option<(usize, usize)> {
    let mut prefix = vec![BigRational::zero()];
    for (k, (a, e)) in iv.iter().enumerate() {
        assert!(a <= e, "interval {k} reversed");
        if k > 0 {
            assert!(iv[k - 1].1 <= *a, "intervals {k} overlap");
        }
        let last = prefix[k].clone();
        prefix.push(last + (e - a));
    }
    for i in 0..iv.len() {
        for j in i..iv.len() {
            let jammed = &prefix[j + 1] - &prefix[i];
            let allowed = kappa + rho * (&iv[j].1 - &iv[i].0);
            if jammed > allowed {
                return Some((i, j));
            }
        }
    }
    None
}

#[test]
fn assumption1_holds_exactly_and_the_integer_bucket_is_the_real_one() {
    let s = preset(40);
    let (table, target) = table_of(&s);
    for seed in [1u64, 2, 3] {
        let mut att = Optimal::<BigRational>::new(Arc::clone(&table), target);
        let out = run_against(&s, seed, &mut att, &trace_opts());
        assert_eq!(out.record.count(Claim::Assumption1), 0, "seed {seed}");
        assert_eq!(att.level_mismatches(), 0, "seed {seed}");
        let iv = &out.trace.as_ref().unwrap().attacks;
        assert!(iv.len() > 10, "seed {seed}: {} intervals", iv.len());
        assert_eq!(
            assumption1_sweep(&table.kappa(), &table.rho(), iv),
            None,
            "seed {seed}"
        );
        // Every interval is a union of whole cells: endpoints on the grid h = Δ/m.
        let h = table.cell_width();
        for (a, e) in iv {
            assert!((a / &h).is_integer() && (e / &h).is_integer());
        }
        // The sweep itself fires on a planted violation: stretch one interval by one cell
        // beyond a full bucket drained to 0 (κ/(1 − ρ) + h of continuous jamming).
        let long = vec![(r(0, 1), table.kappa() / (r(1, 1) - table.rho()) + &h)];
        assert_eq!(
            assumption1_sweep(&table.kappa(), &table.rho(), &long),
            Some((0, 0))
        );
    }
    // The f64 monitor stays quiet too, over more replicates and the preset's horizon.
    let s = Scenario::preset("worst-case", false).unwrap();
    for seed in 1..=5 {
        let (out, _) = run_keeping_attack::<f64>(&s, seed, &trace_opts());
        assert_eq!(out.record.count(Claim::Assumption1), 0, "seed {seed}");
    }
}

#[test]
fn f64_and_exact_runs_decide_alike() {
    let s = preset(60);
    for seed in [1u64, 7] {
        let (f, fa) = run_keeping_attack::<f64>(&s, seed, &trace_opts());
        let (e, ea) = run_keeping_attack::<BigRational>(&s, seed, &trace_opts());
        assert_eq!(fa.attacked_windows(), ea.attacked_windows(), "seed {seed}");
        assert!(!fa.attacked_windows().is_empty());
        assert_eq!(f.successes, e.successes);
        let (fi, ei) = (
            &f.trace.as_ref().unwrap().attacks,
            &e.trace.as_ref().unwrap().attacks,
        );
        assert_eq!(fi.len(), ei.len());
        for ((fa, fe), (ea, ee)) in fi.iter().zip(ei) {
            let (ea, ee) = (
                jamcheck::exact::Scalar::to_f64(ea),
                jamcheck::exact::Scalar::to_f64(ee),
            );
            assert!((fa - ea).abs() < 1e-9 && (fe - ee).abs() < 1e-9);
        }
        let (fw, ew) = (f.windows.unwrap(), e.windows.unwrap());
        assert_eq!(fw.phi_hat, ew.phi_hat);
    }
}

/// Every attacked window starts at full budget (b = κ at its start, exactly).
#[test]
fn attacked_windows_start_full() {
    let s = preset(60);
    let (out, att) = run_keeping_attack::<BigRational>(&s, 3, &trace_opts());
    let (table, target) = table_of(&s);
    let w = out.windows.unwrap();
    for &k in att.attacked_windows() {
        if (k as usize) < w.budgets[target].len() {
            assert_eq!(w.budgets[target][k as usize], table.kappa(), "window {k}");
        }
    }
    // Window 0 starts full, and no two attacked windows are more than the spacing apart.
    let a = att.attacked_windows();
    assert_eq!(a[0], 0);
    assert!(a
        .windows(2)
        .all(|p| p[1] - p[0] <= table.max_attack_spacing()));
}

fn cfg(replicates: u64) -> CheckConfig {
    CheckConfig {
        replicates,
        threads: Some(1),
        ..CheckConfig::default()
    }
}

fn row<'a>(rep: &'a ScenarioReport, claim: &str) -> &'a jamcheck::check::Check {
    rep.checks
        .iter()
        .find(|c| c.claim == claim && c.stratum.as_deref() == Some("attacked windows"))
        .unwrap_or_else(|| panic!("no {claim} row"))
}

fn v_m(s: &Scenario, cells: u64) -> BigRational {
    let b = s.attack().bound().unwrap();
    WorstCase::solve(b, &Window::new(b, &s.deltas()[0]), cells)
        .unwrap()
        .success()
}

#[test]
fn attacked_windows_succeed_with_frequency_v_m_and_wrong_values_are_refuted() {
    let s = Scenario::preset("worst-case", false).unwrap();
    let rep = check_scenario(&s, &cfg(600));
    let exact = row(&rep, "worst_case_exact");
    let (k, n) = (exact.successes, exact.trials);
    // 600 replicates × ≥ 500 guaranteed attacked windows each (horizon 2000, Δ̂ = 2, spacing 2).
    assert_eq!(n, 600 * 500);
    let v64 = v_m(&s, 64);
    assert_eq!(v64, r(45, 4096)); // the preset's comment; bounds --worst-case-cells 64
    assert!(!two_sided(&v64, k, n).certainly_at_most(1e-3), "{k}/{n}");
    // Planted: the value for a coarser grid (V_32 = 15/1024, +33 %), and V_64 ± 10 %
    // (sd of k/n ≈ √(V/n) ≈ 1.9·10⁻⁴ = 1.7 % of V, so ±10 % is ≈ 5.8 sd from V), refuted at
    // the check's family level α = 10⁻³.
    let v32 = v_m(&s, 32);
    assert!(v32 > v64);
    for wrong in [v32, &v64 * r(11, 10), &v64 * r(9, 10)] {
        assert!(
            two_sided(&wrong, k, n).certainly_at_most(1e-3),
            "{wrong}: {k}/{n}"
        );
    }
    // The checker's own row agrees: the honest value is not refuted, and the observed
    // frequency is within 0.1 decade of the tight bound c^γ/γ!.
    let tight = row(&rep, "lemma2_tight");
    let lg = tight.tightness_log10.expect("tightness");
    assert!(lg.abs() < 0.1, "tightness {lg}");
    assert_eq!(exact.verdict, tight.verdict);
    let b = s.attack().bound().unwrap();
    let c_gamma = irwin_hall_local(b, &Window::new(b, &s.deltas()[0])).unwrap();
    assert_eq!(c_gamma, r(81, 8192));
}

/// A planted sub-optimal table (jam every cell the bucket can pay for until the attempt is
/// seen, except the last cell of each slot: admissible, but an attempt in a last cell — 2 of
/// the 64 cells of the two slots, probability ≈ 2/64 ≫ V_64 — always gets through) succeeds
/// far more often than V_m: the `worst_case_exact` row fires, `lemma2_tight` (a lower bound)
/// stays quiet.
#[test]
fn worst_case_exact_fires_on_a_planted_suboptimal_policy() {
    let s = preset(400);
    let (table, target) = table_of(&s);
    let sh = table.shape().clone();
    let greedy = JamTable::from_fn(sh.clone(), table.value(), |_, c, b, seen| {
        !seen && c + 1 < sh.cells && b + sh.refill >= sh.cost
    })
    .unwrap();
    let planted = s
        .with_attack(AttackSpec::Optimal {
            bound: s.attack().bound().unwrap().clone(),
            target,
            table: Arc::new(greedy),
        })
        .unwrap();
    let honest = check_scenario(&s, &cfg(100));
    let bad = check_scenario(&planted, &cfg(100));
    let (h, p) = (
        row(&honest, "worst_case_exact"),
        row(&bad, "worst_case_exact"),
    );
    let v = v_m(&s, 64);
    eprintln!(
        "honest {}/{}, planted {}/{}",
        h.successes, h.trials, p.successes, p.trials
    );
    assert!(!two_sided(&v, h.successes, h.trials).certainly_at_most(1e-3));
    assert!(two_sided(&v, p.successes, p.trials).certainly_at_most(1e-9));
    assert_ne!(
        h.verdict, p.verdict,
        "the planted row must be decided differently"
    );
    assert_eq!(
        row(&bad, "lemma2_tight").verdict,
        row(&honest, "lemma2_tight").verdict
    );
}

#[test]
fn a_table_for_another_scenario_is_refused() {
    let s = preset(40);
    // Solved for Δ = 1/2 instead of 1.
    let other = optimal_attack(
        s.attack().bound().unwrap().clone(),
        0,
        64,
        &PerAgent::new(vec![r(1, 2)]),
    );
    let e = s.with_attack(other.unwrap()).unwrap_err().to_string();
    assert!(
        e.contains("attack.cells") && e.contains("solved for"),
        "{e}"
    );
    // No such agent, zero cells.
    let b = s.attack().bound().unwrap().clone();
    let e = optimal_attack(b.clone(), 6, 64, s.deltas())
        .unwrap_err()
        .to_string();
    assert!(e.contains("attack.target"), "{e}");
    let e = optimal_attack(b, 0, 0, s.deltas()).unwrap_err().to_string();
    assert!(e.contains("attack.cells"), "{e}");
}

#[test]
fn scenario_keys_are_checked() {
    let text = jamcheck::scenario::PRESETS
        .iter()
        .find(|(n, _)| *n == "worst-case")
        .unwrap()
        .1;
    let bad = |from: &str, to: &str| {
        assert!(text.contains(from));
        Scenario::parse(&text.replace(from, to), None, false)
            .unwrap_err()
            .to_string()
    };
    let e = bad("target = 1", "target = 7");
    assert!(e.contains("attack.target") && e.contains("agent 7"), "{e}");
    let e = bad("target = 1", "target = 0");
    assert!(e.contains("attack.target"), "{e}");
    let e = bad("cells = 64", "cells = 0");
    assert!(e.contains("attack.cells"), "{e}");
    let e = bad("cells = 64", "cells = 100000000");
    assert!(e.contains("attack.cells") && e.contains("states"), "{e}");
    let e = bad("target = 1\n", "");
    assert!(e.contains("attack.target") && e.contains("missing"), "{e}");
    let e = bad("rho = \"1/2\"", "rho = \"1\"");
    assert!(e.contains("attack.rho"), "{e}");
    // cells defaults to 64.
    let s = Scenario::parse(&text.replace("cells = 64\n", ""), None, false).unwrap();
    assert_eq!(table_of(&s).0.cells(), jamcheck::scenario::DEFAULT_CELLS);
}
