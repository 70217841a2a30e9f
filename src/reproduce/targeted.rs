//! What "almost surely" means in practice: the communication-aware attack eq:wiser-h-tau-1 aimed
//! at k of the n agents (`attack.targets`, issue "Tight bounds" §4).
//!
//! ```text
//! jam [jΔ, last attempt of the targets in slot j] while Assumption 1 allows
//! expected cost per slot = E[max of k uniforms]·Δ = k/(k+1)·Δ;  refill per slot = ρΔ
//! ρ > k/(k+1):  the budget drifts upward, so the targets are blocked in every slot but a
//!               vanishing few, and their first success is astronomically far away
//! ```
//! Targets frozen at different states keep consensus out of reach for any practical horizon,
//! although Theorem 4 (Theorem:consensus-wiser) makes it almost sure; the paper's own attacker
//! (all n = 6 agents, 6/7 > ρ = 0.8) runs out of budget within seconds. Swept: k = 1…n and
//! ρ ∈ {0.6, 0.7, 0.8, 0.9} (κ = 0.2, Δ = 0.001) on `paper-aware` and on a 10-agent ring.
use super::plot::{color, panels, Line, Markers, Panel};
use super::{csv, fmt_time, preset, ratio, Options, Output, ReproduceError};
use crate::attack::AttackSpec;
use crate::params::DurationBound;
use crate::scenario::{run_f64, Scenario};
use crate::sim::RunOptions;
use rayon::prelude::*;
use serde_json::json;

/// ρ of the sweep, in tenths.
pub const RHO_TENTHS: [i64; 4] = [6, 7, 8, 9];

/// The horizon of every run.
pub const HORIZON: i64 = 30;

/// The second graph: a ring of 10 agents with the paper-aware protocol and attack constants.
pub const RING: &str = r#"
name = "ring-10-aware"
[graph]
edges = [[1,2],[2,3],[3,4],[4,5],[5,6],[6,7],[7,8],[8,9],[9,10],[10,1]]
[initial]
x = ["0.9", "-0.4", "0.6", "-0.8", "0.3", "-0.1", "0.5", "-0.6", "0.2", "-0.3"]
[protocol]
kind = "randomized"
delta = "0.001"
hold_divisor = "1.01"
epsilon = "0.02"
[attack]
kind = "aware"
kappa = "0.2"
rho = "0.8"
[run]
horizon = "30"
seed = 1
"#;

/// One configuration of the sweep.
struct Config {
    graph: &'static str,
    rho: f64,
    k: usize,
    scenario: Scenario,
}

/// Experiment `targeted`.
///
/// # Errors
/// [`ReproduceError`].
pub fn run(opts: &Options<'_>) -> Result<Output, ReproduceError> {
    let ring = Scenario::parse(RING, None, false)?;
    let graphs = [("paper-aware", preset("paper-aware")?), ("ring-10", ring)];
    let mut configs = Vec::new();
    for (gname, base) in &graphs {
        for &r in &RHO_TENTHS {
            for k in 1..=base.n() {
                let targets = (k < base.n()).then(|| (0..k).collect());
                let s = base
                    .with_attack(AttackSpec::Aware {
                        bound: DurationBound::new(ratio(1, 5), ratio(r, 10))?,
                        targets,
                    })?
                    .with_horizon(ratio(HORIZON, 1))?;
                configs.push(Config {
                    graph: gname,
                    rho: r as f64 / 10.0,
                    k,
                    scenario: s,
                });
            }
        }
    }
    let seeds = opts.runs.clamp(1, 3);
    let tasks: Vec<(usize, u64)> = (0..configs.len())
        .flat_map(|c| (0..seeds).map(move |r| (c, r)))
        .collect();
    opts.progress.begin("targeted", tasks.len() as u64);
    let cfg = RunOptions::default();
    // (t_C, successes of the targets, attempts of the targets)
    let results: Vec<(Option<f64>, u64, u64)> = tasks
        .par_iter()
        .map(|&(c, r)| {
            let conf = &configs[c];
            let o = run_f64(&conf.scenario, opts.seed + r, &cfg);
            opts.progress.tick();
            let succ = o.successes[..conf.k].iter().sum();
            let att = o.attempts[..conf.k].iter().sum();
            (o.t_consensus, succ, att)
        })
        .collect();
    opts.progress.end();
    let mut text = format!(
        "Targeted communication-aware attack (κ = 0.2, Δ = 0.001, horizon {HORIZON}): t_C of \
         seed {} (or not reached), and the targets' successful / total attempts over {seeds} \
         seeds, against the number k of targets (agents 1..k)\n",
        opts.seed
    );
    let mut rows = Vec::new();
    let mut points = Vec::new();
    let mut panel_list = Vec::new();
    for (gname, base) in &graphs {
        text.push_str(&format!("  {gname} (n = {}):\n    ρ \\ k ", base.n()));
        for k in 1..=base.n() {
            text.push_str(&format!("{:>24}", k));
        }
        text.push('\n');
        let mut lines = Vec::new();
        let mut unreached = Markers {
            label: format!("not reached by t = {HORIZON}"),
            points: Vec::new(),
            color: color(7),
            size: 5,
        };
        for (ri, &r) in RHO_TENTHS.iter().enumerate() {
            let rho = r as f64 / 10.0;
            text.push_str(&format!("    {rho:<5} "));
            let mut pts = Vec::new();
            for (c, conf) in configs.iter().enumerate() {
                if conf.graph != *gname || conf.rho != rho {
                    continue;
                }
                let res = &results[c * seeds as usize..(c + 1) * seeds as usize];
                let (succ, att) = res.iter().fold((0, 0), |a, x| (a.0 + x.1, a.1 + x.2));
                let reached = res.iter().filter(|x| x.0.is_some()).count();
                let t0 = res[0].0;
                text.push_str(&format!("{:>24}", format!("{} {succ}/{att}", fmt_time(t0))));
                match t0 {
                    Some(t) => pts.push((conf.k as f64, t)),
                    None => unreached.points.push((conf.k as f64, HORIZON as f64)),
                }
                for (s, x) in res.iter().enumerate() {
                    rows.push(format!(
                        "{gname},{rho},{},{},{},{},{}",
                        conf.k,
                        opts.seed + s as u64,
                        x.0.map(|t| t.to_string()).unwrap_or_default(),
                        x.1,
                        x.2
                    ));
                }
                points.push(json!({
                    "graph": gname,
                    "rho": rho,
                    "targets": conf.k,
                    "blocked_forever_regime": rho > conf.k as f64 / (conf.k as f64 + 1.0),
                    "runs": seeds,
                    "reached": reached,
                    "t_C_first_seed": t0,
                    "target_successes": succ,
                    "target_attempts": att,
                }));
            }
            text.push('\n');
            lines.push(Line {
                label: format!("ρ = {rho}"),
                points: pts,
                color: color(ri),
            });
        }
        panel_list.push(Panel {
            title: format!(
                "{gname}: consensus time against the number of targets (seed {})",
                opts.seed
            ),
            x_label: "k (targets: agents 1..k)".into(),
            y_label: "t_C".into(),
            x_range: (0.5, base.n() as f64 + 0.5),
            y_range: (0.0, HORIZON as f64 * 1.08),
            lines,
            markers: vec![unreached],
            ..Panel::default()
        });
    }
    text.push_str(
        "  For ρ > k/(k+1) the k targets cost k/(k+1)·Δ per slot on average, less than the refill \
         ρΔ: the budget stays full, the targets are blocked (almost) always, and consensus is out \
         of reach for any practical horizon, although Theorem 4 makes it almost sure. The exact \
         window probabilities of the targeted attacker (bounds --attack aware --agents N \
         --targets K) are out of reach at γ = 1001 (Δ = 0.001); for γ = 2 (aware-gamma2) they \
         are 1/90 for one target against 0.0597 for all six.\n",
    );
    let svg = panels(900, 380, &panel_list).map_err(ReproduceError::Plot)?;
    Ok(Output {
        experiment: super::Experiment::Targeted,
        summary: json!({
            "experiment": "targeted",
            "paper_ref": "eq:wiser-h-tau-1, Theorem:consensus-wiser",
            "horizon": HORIZON,
            "seeds": seeds,
            "first_seed": opts.seed,
            "points": points,
        }),
        text,
        files: vec![
            (
                "targeted.csv".into(),
                csv(
                    "graph,rho,targets,seed,t_consensus,target_successes,target_attempts",
                    rows,
                ),
            ),
            ("targeted.svg".into(), svg),
        ],
    })
}
