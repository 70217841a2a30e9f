//! The last Remark on Tⁱ: on `paper-aware`, t_C with the shorter hold Tⁱ = Δⁱ/2.1 against the
//! preset's Tⁱ = Δⁱ/1.01 (paper: 22.92 against 12.79). Both holds satisfy
//! Tⁱ < min(ε/(2dⁱ), Δⁱ). The same attempt times (seed S) for both, plus the mean over a few
//! seeds.
use super::plot::{panels, Panel, Rule};
use super::trace::{agent_lines, observed_run, y_range};
use super::{csv, fmt_time, paper, preset, ratio, Options, Output, ReproduceError};
use crate::scenario::run_f64;
use crate::sim::RunOptions;
use crate::stats::Summary;
use rayon::prelude::*;
use serde_json::json;

/// The hold divisors compared: (numerator, denominator) of Δⁱ/Tⁱ.
pub const DIVISORS: [(i64, i64); 2] = [(101, 100), (21, 10)];

/// Experiment `hold`.
///
/// # Errors
/// [`ReproduceError`].
pub fn run(opts: &Options<'_>) -> Result<Output, ReproduceError> {
    let base = preset("paper-aware")?;
    let seeds = opts.few_seeds();
    let scenarios = DIVISORS
        .iter()
        .map(|&(p, q)| {
            let div = ratio(p, q);
            let s = base
                .with_holds(base.deltas().iter().map(|d| d / &div).collect())?
                .with_horizon(ratio(100, 1))?;
            Ok((p as f64 / q as f64, s))
        })
        .collect::<Result<Vec<_>, ReproduceError>>()?;
    let tasks: Vec<(usize, u64)> = (0..scenarios.len())
        .flat_map(|c| (0..seeds).map(move |r| (c, r)))
        .collect();
    opts.progress.begin("hold", tasks.len() as u64);
    let cfg = RunOptions::default();
    let times: Vec<Option<f64>> = tasks
        .par_iter()
        .map(|&(c, r)| {
            let t = run_f64(&scenarios[c].1, opts.seed.wrapping_add(r), &cfg).t_consensus;
            opts.progress.tick();
            t
        })
        .collect();
    opts.progress.end();
    let paper_tc = [paper::FIG6_T_C, paper::HOLD_2_1_T_C];
    let mut text = format!(
        "Remark on Tⁱ (paper-aware): t_C with Tⁱ = Δⁱ/1.01 against Δⁱ/2.1, seed {} (mean ± sd over seeds {}..{})\n",
        opts.seed,
        opts.seed,
        opts.seed + seeds - 1
    );
    let mut cases = Vec::new();
    let mut rows = Vec::new();
    for (c, (div, _)) in scenarios.iter().enumerate() {
        let ts = &times[c * seeds as usize..(c + 1) * seeds as usize];
        let reached: Vec<f64> = ts.iter().flatten().copied().collect();
        let s = Summary::of(&reached, 0.05);
        text.push_str(&format!(
            "  Tⁱ = Δⁱ/{div}: t_C = {} (paper {}); over {seeds} seeds {}\n",
            fmt_time(ts[0]),
            paper_tc[c],
            s.as_ref().map_or("none reached".into(), |s| format!(
                "{:.2} ± {:.2}",
                s.mean, s.sd
            ))
        ));
        for (r, t) in ts.iter().enumerate() {
            rows.push(format!(
                "{div},{},{}",
                opts.seed.wrapping_add(r as u64),
                t.map(|t| t.to_string()).unwrap_or_default()
            ));
        }
        cases.push(json!({
            "hold_divisor": div,
            "t_C": ts[0],
            "mean_t_C": s.as_ref().map(|s| s.mean),
            "sd_t_C": s.as_ref().map(|s| s.sd),
            "reached": reached.len(),
            "paper_t_C": paper_tc[c],
        }));
    }
    let ratio_ours = match (times[0], times[seeds as usize]) {
        (Some(a), Some(b)) => Some(b / a),
        _ => None,
    };
    text.push_str(&format!(
        "  ratio t_C(Δ/2.1) / t_C(Δ/1.01): {} (paper {:.3})\n",
        ratio_ours.map_or("-".into(), |r| format!("{r:.3}")),
        paper::HOLD_2_1_T_C / paper::FIG6_T_C
    ));
    // Trajectories of seed S under both holds, on a common time axis.
    let runs: Vec<_> = scenarios
        .iter()
        .map(|(div, s)| (*div, observed_run(s, opts.seed).0))
        .collect();
    let t_end = runs
        .iter()
        .map(|(_, o)| o.t_settle.unwrap_or(o.end_time))
        .fold(1.0, f64::max)
        * 1.04;
    let mut ps = Vec::new();
    for (c, (div, o)) in runs.iter().enumerate() {
        let trace = o.trace.as_ref().expect("traced run");
        let lines = agent_lines(trace, base.n(), (0.0, t_end), 1500);
        ps.push(Panel {
            title: format!(
                "Tⁱ = Δⁱ/{div} (communication-aware attack, seed {}): t_C = {} (paper {})",
                opts.seed,
                fmt_time(o.t_consensus),
                paper_tc[c]
            ),
            x_label: "time t".into(),
            y_label: "agent state xⁱ(t)".into(),
            x_range: (0.0, t_end),
            y_range: y_range(&lines),
            lines,
            rules: Rule::t_consensus(o.t_consensus),
            ..Panel::default()
        });
    }
    let svg = panels(1200, 380, &ps).map_err(ReproduceError::Plot)?;
    let summary = json!({
        "experiment": "hold",
        "paper_ref": "last Remark of sec:Numerical-Examples",
        "seed": opts.seed,
        "seeds": seeds,
        "cases": cases,
        "ratio": ratio_ours,
        "paper_ratio": paper::HOLD_2_1_T_C / paper::FIG6_T_C,
    });
    Ok(Output {
        experiment: super::Experiment::Hold,
        summary,
        text,
        files: vec![
            (
                "hold.csv".into(),
                csv("hold_divisor,seed,t_consensus", rows),
            ),
            ("hold.svg".into(), svg),
        ],
    })
}
