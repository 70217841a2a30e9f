//! Figure 7 (figure:rho-effect): t_C against ρ for several κ under the communication-aware
//! attack on `paper-aware`, with the same attempt times across the sweep (the same seeds: each
//! agent's stream does not depend on the attack).
//!
//! The curve is the mean over seeds S, …, S + m − 1 (m = [`super::Options::few_seeds`]) with
//! error bars ± one standard deviation; the seed-S values (the paper's single sample path) are
//! in the CSV and JSON. ρ stops at 0.8: with n = 6 agents the last attempt of a slot comes on
//! average 6Δ/7 after its start, so for ρ > 6/7 the aware attacker's budget drifts upward and
//! consensus, though almost sure, takes far longer than any plot range.
use super::plot::{error_lines, ErrorLine};
use super::{csv, preset, ratio, Options, Output, ReproduceError};
use crate::attack::AttackSpec;
use crate::params::DurationBound;
use crate::scenario::run_f64;
use crate::sim::RunOptions;
use crate::stats::Summary;
use rayon::prelude::*;
use serde_json::json;

/// ρ of the sweep, in tenths.
pub const RHO_TENTHS: [i64; 8] = [1, 2, 3, 4, 5, 6, 7, 8];

/// κ of the curves, in hundredths.
pub const KAPPA_HUNDREDTHS: [i64; 4] = [10, 20, 40, 80];

/// The horizon of each run (t_C ≈ 30 at ρ = 0.8, κ = 0.8).
pub const HORIZON: i64 = 200;

/// Experiment `fig7`.
///
/// # Errors
/// [`ReproduceError`].
pub fn run(opts: &Options<'_>) -> Result<Output, ReproduceError> {
    let base = preset("paper-aware")?;
    let seeds = opts.few_seeds();
    let mut scenarios = Vec::new();
    for &k in &KAPPA_HUNDREDTHS {
        for &r in &RHO_TENTHS {
            let s = base
                .with_attack(AttackSpec::Aware {
                    bound: DurationBound::new(ratio(k, 100), ratio(r, 10))?,
                    targets: None,
                })?
                .with_horizon(ratio(HORIZON, 1))?;
            scenarios.push((k as f64 / 100.0, r as f64 / 10.0, s));
        }
    }
    let tasks: Vec<(usize, u64)> = (0..scenarios.len())
        .flat_map(|c| (0..seeds).map(move |r| (c, r)))
        .collect();
    opts.progress.begin("fig7", tasks.len() as u64);
    let cfg = RunOptions::default();
    let times: Vec<Option<f64>> = tasks
        .par_iter()
        .map(|&(c, r)| {
            let t = run_f64(&scenarios[c].2, opts.seed + r, &cfg).t_consensus;
            opts.progress.tick();
            t
        })
        .collect();
    opts.progress.end();
    let mut rows = Vec::new();
    let mut points = Vec::new();
    let mut lines = Vec::new();
    let mut text = format!(
        "Figure 7 (figure:rho-effect): t_C against ρ under the communication-aware attack on \
         paper-aware; mean ± sd over seeds {}..{} (t_C of seed {} in brackets)\n  κ \\ ρ ",
        opts.seed,
        opts.seed + seeds - 1,
        opts.seed
    );
    for &r in &RHO_TENTHS {
        text.push_str(&format!("{:>19}", r as f64 / 10.0));
    }
    text.push('\n');
    for (ki, &k) in KAPPA_HUNDREDTHS.iter().enumerate() {
        let kappa = k as f64 / 100.0;
        text.push_str(&format!("  {kappa:<5} "));
        let mut pts = Vec::new();
        for ri in 0..RHO_TENTHS.len() {
            let c = ki * RHO_TENTHS.len() + ri;
            let rho = scenarios[c].1;
            let ts = &times[c * seeds as usize..(c + 1) * seeds as usize];
            let reached: Vec<f64> = ts.iter().flatten().copied().collect();
            let s = Summary::of(&reached, 0.05);
            for (r, t) in ts.iter().enumerate() {
                rows.push(format!(
                    "{kappa},{rho},{},{}",
                    opts.seed + r as u64,
                    t.map(|t| t.to_string()).unwrap_or_default()
                ));
            }
            let first = ts[0];
            match &s {
                Some(s) => {
                    text.push_str(&format!(
                        "{:>19}",
                        format!(
                            "{:.2}±{:.2} [{}]",
                            s.mean,
                            s.sd,
                            first.map_or("-".into(), |t| format!("{t:.2}"))
                        )
                    ));
                    pts.push((rho, s.mean, s.mean - s.sd, s.mean + s.sd));
                }
                None => text.push_str(&format!("{:>19}", "not reached")),
            }
            points.push(json!({
                "kappa": kappa,
                "rho": rho,
                "reached": reached.len(),
                "runs": seeds,
                "mean_t_C": s.as_ref().map(|s| s.mean),
                "sd_t_C": s.as_ref().map(|s| s.sd),
                "t_C_first_seed": first,
            }));
        }
        text.push('\n');
        lines.push(ErrorLine {
            label: format!("κ = {kappa}"),
            points: pts,
        });
    }
    let ymax = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.3))
        .fold(1.0, f64::max)
        * 1.1;
    let svg = error_lines(
        (820, 500),
        &format!(
            "Consensus time against ρ, communication-aware attack (mean ± sd over {seeds} seeds)"
        ),
        (
            "ρ (bound on the average share of time jammed)",
            "t_C (time units)",
        ),
        ((0.05, 0.85), (0.0, ymax)),
        &lines,
    )
    .map_err(ReproduceError::Plot)?;
    let summary = json!({
        "experiment": "fig7",
        "paper_ref": "figure:rho-effect",
        "scenario": "paper-aware with (kappa, rho) varied",
        "seeds": seeds,
        "first_seed": opts.seed,
        "points": points,
    });
    Ok(Output {
        experiment: super::Experiment::Fig7,
        summary,
        text,
        files: vec![
            ("fig7.csv".into(), csv("kappa,rho,seed,t_consensus", rows)),
            ("fig7.svg".into(), svg),
        ],
    })
}
