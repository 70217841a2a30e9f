//! Figure 5 (fig:agent-states-deterministic-attack): state trajectories under a low-frequency
//! and a high-frequency random deterministic attack (presets `paper-deterministic-lowfreq` and
//! `paper-deterministic`), with the same seed and hence the same attempt times.
//!
//! Reported: the number of attack intervals starting in [0, 5] (the paper's "jamming is turned
//! on and off N times": 7 and 7935), t_C of both (paper: 3.85 and 3.91), and a check that the
//! two runs made their common attempts at identical times. The jamming is drawn as its density
//! (fraction of each 1/100 time unit jammed): ~8000 rectangles would overplot.
use super::plot::{density, panels, Panel, Rule};
use super::trace::{agent_lines, observed_run, y_range, AttemptLog};
use super::{csv, fmt_time, paper, preset, Options, Output, ReproduceError};
use crate::scenario::Scenario;
use serde_json::json;

/// The plotted (and counted) time range.
pub const RANGE: (f64, f64) = (0.0, 5.0);

/// The attack intervals [a, end] of a scenario's attacker with a ≤ `until` (deterministic
/// attacks: they do not depend on the agents).
pub fn attack_intervals(s: &Scenario, seed: u64, until: f64) -> Vec<(f64, f64)> {
    let mut a = s.attack().build::<f64>(seed, s.common_delta());
    a.record();
    a.finish(&until);
    a.intervals(&until, usize::MAX)
}

/// Whether two attempt logs agree, agent by agent, on their common prefix of attempt times.
pub fn same_attempt_times(a: &[AttemptLog], b: &[AttemptLog], n: usize) -> bool {
    (0..n).all(|i| {
        let ta = a.iter().filter(|l| l.agent == i).map(|l| l.time);
        let tb = b.iter().filter(|l| l.agent == i).map(|l| l.time);
        ta.zip(tb).all(|(x, y)| x == y)
    })
}

/// Experiment `fig5`.
///
/// # Errors
/// [`ReproduceError`].
pub fn run(opts: &Options<'_>) -> Result<Output, ReproduceError> {
    let seed = opts.seed;
    let cases = [
        (
            "low",
            preset("paper-deterministic-lowfreq")?,
            paper::FIG5_LOW,
        ),
        ("high", preset("paper-deterministic")?, paper::FIG5_HIGH),
    ];
    opts.progress.begin("fig5", 2);
    let mut results = Vec::new();
    for (label, s, reference) in &cases {
        let (out, log) = observed_run(s, seed);
        let iv = attack_intervals(s, seed, RANGE.1);
        results.push((*label, s, *reference, out, log, iv));
        opts.progress.tick();
    }
    opts.progress.end();
    let n = cases[0].1.n();
    let same = same_attempt_times(&results[0].4, &results[1].4, n);
    let mut text = format!(
        "Figure 5 (fig:agent-states-deterministic-attack): random deterministic attacks, κ = 0.2, \
         ρ = 0.8, seed {seed}\n  same attempt times in both runs: {same}\n"
    );
    let mut json_cases = Vec::new();
    let mut ps = Vec::new();
    let mut state_rows = Vec::new();
    let mut attack_rows = Vec::new();
    for (label, s, (p_switch, p_tc), out, log, iv) in &results {
        let tc = out.t_consensus;
        let switches = iv.iter().filter(|(a, _)| *a <= RANGE.1).count();
        let jammed_time: f64 = iv
            .iter()
            .map(|(a, e)| e.min(RANGE.1) - a.max(RANGE.0))
            .filter(|d| *d > 0.0)
            .sum();
        let attempts: u64 = out.attempts.iter().sum();
        let successes: u64 = out.successes.iter().sum();
        text.push_str(&format!(
            "  {label:>4}-frequency ({}): {switches} attack intervals in [0, 5] (paper {p_switch}), \
             jammed {:.1} % of [0, 5]; t_C = {} (paper {p_tc}); {attempts} attempts, {successes} \
             successful, {} of them before t_C\n",
            s.name(),
            100.0 * jammed_time / (RANGE.1 - RANGE.0),
            fmt_time(tc),
            log.iter()
                .filter(|l| !l.jammed && tc.is_none_or(|t| l.time < t))
                .count()
        ));
        json_cases.push(json!({
            "case": label,
            "scenario": s.name(),
            "attack_intervals_in_0_5": switches,
            "jammed_fraction_0_5": jammed_time / (RANGE.1 - RANGE.0),
            "t_C": tc,
            "t_settle": out.t_settle,
            "attempts": attempts,
            "successes": successes,
            "paper": {"attack_intervals_in_0_5": p_switch, "t_C": p_tc},
        }));
        let trace = out.trace.as_ref().expect("traced run");
        state_rows.extend(trace.state_rows(label).collect::<Vec<_>>());
        attack_rows.extend(iv.iter().map(|(a, e)| format!("{label},{a},{e}")));
        let lines = agent_lines(trace, n, RANGE, 1500);
        let y = y_range(&lines);
        ps.push(Panel {
            title: format!(
                "{} frequency: {switches} attack intervals in [0, 5], t_C = {}",
                if *label == "low" { "Low" } else { "High" },
                fmt_time(tc)
            ),
            x_label: "time t".into(),
            y_label: "agent state xⁱ(t)".into(),
            x_range: RANGE,
            y_range: y,
            shading: density(iv, RANGE, 500),
            shading_label: Some(if *label == "low" {
                "jammed".into()
            } else {
                "jammed (darker = more of each 0.01)".into()
            }),
            lines,
            rules: Rule::t_consensus(tc),
            ..Panel::default()
        });
    }
    let svg = panels(1200, 420, &ps).map_err(ReproduceError::Plot)?;
    let summary = json!({
        "experiment": "fig5",
        "paper_ref": "fig:agent-states-deterministic-attack",
        "seed": seed,
        "same_attempt_times": same,
        "cases": json_cases,
    });
    Ok(Output {
        experiment: super::Experiment::Fig5,
        summary,
        text,
        files: vec![
            (
                "fig5-states.csv".into(),
                csv("case,t,agent,x,u", state_rows),
            ),
            (
                "fig5-attacks.csv".into(),
                csv("case,start,end", attack_rows),
            ),
            ("fig5.svg".into(), svg),
        ],
    })
}
