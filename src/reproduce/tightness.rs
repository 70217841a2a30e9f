//! How tight are the window bounds? log10 of each lower bound on P[φ̂ₖ = 1] against ρ, for
//! fixed κ and Δ (issue "Tight bounds", §5), next to the worst case an admissible attacker forces
//! and the frequency simulated under that attacker:
//!
//! ```text
//! 2q^γ        Lemma:Positive-prob (eq:qdef)                  the paper, aware attacks
//! c^γ/γ!      proofs/lemma2-tight.md, c = γ(1−ρ) − κ/Δ        every attacker not knowing attempt times
//! p_det⁺      1 − (1 − p_det)^γ, proofs/prop1-improved.md     attacks independent of the attempts
//! V_M         the window MDP with M cells (proofs/worst-case.md): the worst case found, ≥ c^γ/γ!
//! simulated   φ̂ frequency of the target's attacked windows under `attack.kind = "optimal"`
//! ```
//! The bounds are exact or certified (their log10 is shown to four digits); V_M is exact.
use super::plot::{color, panels, Line, Markers, Panel};
use super::{csv, Options, Output, ReproduceError};
use crate::attack::AttackSpec;
use crate::bounds::worst_case::WorstCase;
use crate::bounds::{lemma2_bound, lemma2_tight_bound, prop1_improved, Window};
use crate::exact::certified::Certified;
use crate::params::DurationBound;
use crate::protocol::ProtocolKind;
use crate::scenario::{optimal_attack, run_keeping_attack};
use crate::sim::RunOptions;
use num_rational::BigRational;
use rayon::prelude::*;
use serde_json::json;

/// κ of the sweep.
pub const KAPPA: (i64, i64) = (1, 5);
/// Δ of the sweep (γ = ⌊1/(1−ρ)⌋ + 1 runs from 2 to 7 over the sweep, so the bounds separate; V_M stays exact).
pub const DELTA: (i64, i64) = (1, 5);
/// ρ of the sweep, in hundredths.
pub const RHO_HUNDREDTHS: [i64; 17] = [
    5, 10, 15, 20, 25, 30, 35, 40, 45, 50, 55, 60, 65, 70, 75, 80, 85,
];
/// Cells per slot of the worst-case MDP.
pub const CELLS: u64 = 64;

/// One ρ of the sweep.
#[derive(Debug, Clone)]
pub struct Point {
    /// ρ.
    pub rho: f64,
    /// γ.
    pub gamma: u64,
    /// 2q^γ.
    pub paper: Certified,
    /// c^γ/γ!.
    pub tight: Certified,
    /// p_det⁺ (≤ 0 when vacuous).
    pub pdet_plus: Certified,
    /// V_M.
    pub worst_case: Certified,
}

fn ratio(p: i64, q: i64) -> BigRational {
    BigRational::new(p.into(), q.into())
}

/// The analytic curves at every ρ of the sweep.
///
/// # Errors
/// [`ReproduceError::Param`] if a (κ, ρ) pair is invalid (never for the constants above).
pub fn points() -> Result<Vec<Point>, ReproduceError> {
    let (kappa, delta) = (ratio(KAPPA.0, KAPPA.1), ratio(DELTA.0, DELTA.1));
    RHO_HUNDREDTHS
        .iter()
        .map(|&r| {
            let bound = DurationBound::new(kappa.clone(), ratio(r, 100))?;
            let w = Window::new(&bound, &delta);
            let worst = WorstCase::solve(&bound, &w, CELLS)
                .map_err(|e| ReproduceError::Plot(format!("worst case at ρ = {r}/100: {e}")))?;
            Ok(Point {
                rho: r as f64 / 100.0,
                gamma: w.gamma_u64().unwrap_or(u64::MAX),
                paper: lemma2_bound(&w),
                tight: lemma2_tight_bound(&w),
                pdet_plus: prop1_improved(&bound, &w),
                worst_case: worst.success_certified(),
            })
        })
        .collect()
}

fn log10(c: &Certified) -> Option<f64> {
    c.is_positive().then(|| c.log10_approx()).flatten()
}

fn cell(v: Option<f64>) -> String {
    v.map_or_else(|| "—".into(), |x| format!("{x:.4}"))
}

/// Experiment `tightness`.
///
/// # Errors
/// [`ReproduceError`].
pub fn run(opts: &Options<'_>) -> Result<Output, ReproduceError> {
    let pts = points()?;
    let sim = simulated(opts, &pts)?;
    let mut text =
        format!(
        "Tightness of the window bounds (κ = {}/{}, Δ = {}/{}, M = {CELLS} cells): log10 of each \
         bound on P[φ̂ = 1]\n  {:>5} {:>3} {:>12} {:>12} {:>12} {:>12} {:>14}\n",
        KAPPA.0, KAPPA.1, DELTA.0, DELTA.1, "ρ", "γ", "2q^γ", "c^γ/γ!", "p_det⁺", "V_M", "simulated"
    );
    let mut rows = Vec::new();
    let mut json_pts = Vec::new();
    let names = [
        "2q^γ (paper)",
        "c^γ/γ! (any attacker)",
        "p_det⁺ (attempt-independent)",
        "V_M (worst case, M = 64)",
    ];
    let mut lines: Vec<Line> = names
        .iter()
        .enumerate()
        .map(|(k, n)| Line {
            label: n.to_string(),
            points: Vec::new(),
            color: color(k),
        })
        .collect();
    let mut sim_markers = Markers {
        label: "simulated, optimal attacker".into(),
        points: Vec::new(),
        color: color(4),
        size: 4,
    };
    for (p, s) in pts.iter().zip(&sim) {
        let logs = [
            log10(&p.paper),
            log10(&p.tight),
            log10(&p.pdet_plus),
            log10(&p.worst_case),
        ];
        for (l, v) in lines.iter_mut().zip(logs) {
            if let Some(v) = v {
                l.points.push((p.rho, v));
            }
        }
        let sim_log = s.and_then(|(h, n)| (h > 0).then(|| (h as f64 / n as f64).log10()));
        if let Some(v) = sim_log {
            sim_markers.points.push((p.rho, v));
        }
        text.push_str(&format!(
            "  {:>5} {:>3} {:>12} {:>12} {:>12} {:>12} {:>14}\n",
            p.rho,
            p.gamma,
            cell(logs[0]),
            cell(logs[1]),
            cell(logs[2]),
            cell(logs[3]),
            s.map_or("—".into(), |(h, n)| format!("{h}/{n}"))
        ));
        rows.push(format!(
            "{},{},{},{},{},{},{},{}",
            p.rho,
            p.gamma,
            logs[0].map_or(String::new(), |v| v.to_string()),
            logs[1].map_or(String::new(), |v| v.to_string()),
            logs[2].map_or(String::new(), |v| v.to_string()),
            logs[3].map_or(String::new(), |v| v.to_string()),
            s.map_or(String::new(), |(h, _)| h.to_string()),
            s.map_or(String::new(), |(_, n)| n.to_string()),
        ));
        json_pts.push(json!({
            "rho": p.rho,
            "gamma": p.gamma,
            "paper": p.paper.to_json(),
            "lemma2_tight": p.tight.to_json(),
            "prop1_improved": p.pdet_plus.to_json(),
            "worst_case": p.worst_case.to_json(),
            "simulated": s.map(|(h, n)| json!({"successes": h, "windows": n})),
        }));
    }
    let ymin = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .fold(0.0, f64::min)
        .floor()
        - 0.5;
    let svg = panels(
        900,
        480,
        &[Panel {
            title: format!(
                "Lower bounds on P[φ̂ = 1] against ρ (κ = {}/{}, Δ = {}/{})",
                KAPPA.0, KAPPA.1, DELTA.0, DELTA.1
            ),
            x_label: "ρ".into(),
            y_label: "log10 P[φ̂ = 1]".into(),
            x_range: (0.0, 0.9),
            y_range: (ymin, 0.2),
            lines,
            markers: vec![sim_markers],
            ..Panel::default()
        }],
    )
    .map_err(ReproduceError::Plot)?;
    Ok(Output {
        experiment: super::Experiment::Tightness,
        summary: json!({
            "experiment": "tightness",
            "kappa": format!("{}/{}", KAPPA.0, KAPPA.1),
            "delta": format!("{}/{}", DELTA.0, DELTA.1),
            "cells": CELLS,
            "points": json_pts,
        }),
        text,
        files: vec![
            (
                "tightness.csv".into(),
                csv(
                    "rho,gamma,log10_paper,log10_tight,log10_pdet_plus,log10_worst_case,sim_successes,sim_windows",
                    rows,
                ),
            ),
            ("tightness.svg".into(), svg),
        ],
    })
}

/// Horizon of each simulated run.
pub const SIM_HORIZON: i64 = 400;

/// The simulated (successes, windows) of the target's attacked windows per ρ: the `worst-case`
/// preset's graph with Δ = 1/5 for every agent and the optimal attacker for (κ, ρ) on agent 1,
/// min(runs, 20) replicates of horizon [`SIM_HORIZON`]. Every attacked window starts at full
/// budget, so its success probability is exactly V_M; the first L per replicate (L fixed in
/// advance) are i.i.d. (`crate::check`), all of them are counted here.
fn simulated(opts: &Options<'_>, pts: &[Point]) -> Result<Vec<Option<(u64, u64)>>, ReproduceError> {
    let base = super::preset("worst-case")?;
    let delta = ratio(DELTA.0, DELTA.1);
    // The preset's policy was solved for its own Δ: drop it before changing Δ.
    let base = base
        .with_attack(AttackSpec::None { bound: None })?
        .with_protocol(ProtocolKind::Randomized, vec![delta; base.n()])?
        .with_horizon(ratio(SIM_HORIZON, 1))?;
    let runs = opts.runs.clamp(1, 20);
    let scenarios = pts
        .iter()
        .map(|p| {
            let r = (p.rho * 100.0).round() as i64;
            let bound = DurationBound::new(ratio(KAPPA.0, KAPPA.1), ratio(r, 100))?;
            let attack = optimal_attack(bound, 0, CELLS, base.deltas())?;
            Ok(base.with_attack(attack)?)
        })
        .collect::<Result<Vec<_>, ReproduceError>>()?;
    let tasks: Vec<(usize, u64)> = (0..scenarios.len())
        .flat_map(|c| (0..runs).map(move |r| (c, r)))
        .collect();
    opts.progress.begin("tightness", tasks.len() as u64);
    let cfg = RunOptions {
        record_windows: true,
        continue_after_settle: true,
        ..RunOptions::default()
    };
    let counts: Vec<(u64, u64)> = tasks
        .par_iter()
        .map(|&(c, r)| {
            let (out, attack) = run_keeping_attack::<f64>(&scenarios[c], opts.seed + r, &cfg);
            opts.progress.tick();
            let Some(w) = &out.windows else {
                return (0, 0);
            };
            let bits = &w.phi_hat[0];
            let attacked: Vec<u64> = attack
                .attacked_windows()
                .iter()
                .copied()
                .filter(|&k| (k as usize) < bits.len())
                .collect();
            let hits = attacked.iter().filter(|&&k| bits.get(k as usize)).count() as u64;
            (hits, attacked.len() as u64)
        })
        .collect();
    opts.progress.end();
    Ok((0..scenarios.len())
        .map(|c| {
            let (h, n) = counts[c * runs as usize..(c + 1) * runs as usize]
                .iter()
                .fold((0, 0), |a, b| (a.0 + b.0, a.1 + b.1));
            (n > 0).then_some((h, n))
        })
        .collect())
}
