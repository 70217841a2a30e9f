//! Figure 6 (fig:agent-states-wiser-attack): the communication-aware attack of eq:wiser-h-tau-1
//! on `paper-aware` (κ = 0.2, ρ = 0.8, Δ = 0.001, Tⁱ = Δ/1.01).
//!
//! Reported: the time of the first successful attempt (the paper: every attempt in [0, 3.18] is
//! blocked, then the attacker's budget no longer suffices), the attempts blocked before it, and
//! t_C (paper 12.79). A zoomed panel shows where attempts start getting through: each slot is
//! jammed from kΔ on, and the successful attempts (dots) are the late ones.
use super::plot::{density, panels, Markers, Panel, Rule};
use super::trace::{agent_lines, observed_run, resample, y_range, AttemptLog};
use super::{csv, fmt_time, paper, preset, Options, Output, ReproduceError};
use plotters::style::BLACK;
use serde_json::json;

/// The first successful attempt of a log.
pub fn first_success(log: &[AttemptLog]) -> Option<AttemptLog> {
    log.iter().find(|l| !l.jammed).copied()
}

/// Experiment `fig6`.
///
/// # Errors
/// [`ReproduceError`].
pub fn run(opts: &Options<'_>) -> Result<Output, ReproduceError> {
    let s = preset("paper-aware")?;
    let seed = opts.seed;
    opts.progress.begin("fig6", 1);
    let (out, log) = observed_run(&s, seed);
    opts.progress.tick();
    opts.progress.end();
    let n = s.n();
    let tc = out.t_consensus;
    let first = first_success(&log);
    let t_first = first.map(|l| l.time);
    let blocked_before = log.iter().take_while(|l| l.jammed).count();
    let attempts: u64 = out.attempts.iter().sum();
    let successes: u64 = out.successes.iter().sum();
    let trace = out.trace.as_ref().expect("traced run");
    let t_end = out.t_settle.unwrap_or(out.end_time).max(1.0) * 1.04;
    let main_range = (0.0, t_end);
    let zoom = match t_first {
        Some(t) => ((t - 0.02).max(0.0), t + 0.06),
        None => (0.0, 0.08),
    };
    let lines = agent_lines(trace, n, main_range, 1500);
    let y = y_range(&lines);
    let zlines = agent_lines(trace, n, zoom, 800);
    let zy = y_range(&zlines);
    let succ: Vec<&AttemptLog> = log
        .iter()
        .filter(|l| !l.jammed && l.time >= zoom.0 && l.time <= zoom.1)
        .collect();
    let dots: Vec<(f64, f64)> = succ
        .iter()
        .map(|l| resample(trace, l.agent, &[l.time])[0])
        .collect();
    let mut rules = Vec::new();
    if let Some(t) = t_first {
        rules.push(Rule {
            label: format!("first success t = {t:.3}"),
            x: t,
            color: plotters::style::RGBColor(120, 120, 120),
        });
    }
    let mut main_rules = rules.clone();
    if let Some(t) = tc {
        main_rules.push(Rule {
            label: format!("t_C = {t:.2}"),
            x: t,
            color: BLACK,
        });
    }
    let main = Panel {
        title: format!(
            "Communication-aware attack (κ = 0.2, ρ = 0.8, Δ = 0.001): all attempts blocked until {}, t_C = {}",
            fmt_time(t_first),
            fmt_time(tc)
        ),
        x_label: "time t".into(),
        y_label: "agent state xⁱ(t)".into(),
        x_range: main_range,
        y_range: y,
        shading: density(&trace.attacks, main_range, 600),
        shading_label: Some("jammed (darker = larger share)".into()),
        highlight: Some((zoom.0, zoom.1, "range of the zoom below".into())),
        lines,
        rules: main_rules,
        ..Panel::default()
    };
    let zpanel = Panel {
        title: format!(
            "Zoom on [{:.3}, {:.3}]: each slot of length Δ is jammed from its start; late attempts get through",
            zoom.0, zoom.1
        ),
        x_label: "time t".into(),
        y_label: "agent state xⁱ(t)".into(),
        x_range: zoom,
        y_range: zy,
        shading: density(&trace.attacks, zoom, 800),
        shading_label: Some("jammed".into()),
        lines: zlines,
        markers: vec![Markers {
            label: "successful attempt".into(),
            points: dots,
            color: BLACK,
            size: 3,
        }],
        rules,
        ..Panel::default()
    };
    let svg = panels(1200, 420, &[main, zpanel]).map_err(ReproduceError::Plot)?;
    let text = format!(
        "Figure 6 (fig:agent-states-wiser-attack): communication-aware attack on paper-aware, seed {seed}\n  \
         first successful attempt at t = {} (agent {}; paper: all blocked in [0, {}]), {blocked_before} attempts blocked before it\n  \
         t_C = {} (paper {}), t_settle = {}; {attempts} attempts, {successes} successful\n",
        fmt_time(t_first),
        first.map_or("-".to_string(), |l| (l.agent + 1).to_string()),
        paper::FIG6_FIRST_SUCCESS,
        fmt_time(tc),
        paper::FIG6_T_C,
        fmt_time(out.t_settle),
    );
    let summary = json!({
        "experiment": "fig6",
        "paper_ref": "fig:agent-states-wiser-attack",
        "seed": seed,
        "first_success": t_first,
        "first_success_agent": first.map(|l| l.agent + 1),
        "blocked_before_first_success": blocked_before,
        "t_C": tc,
        "t_settle": out.t_settle,
        "attempts": attempts,
        "successes": successes,
        "zoom": [zoom.0, zoom.1],
        "paper": {"all_blocked_until": paper::FIG6_FIRST_SUCCESS, "t_C": paper::FIG6_T_C},
    });
    let attempts_csv = csv(
        "t,agent,jammed",
        log.iter()
            .map(|l| format!("{},{},{}", l.time, l.agent + 1, u8::from(l.jammed))),
    );
    Ok(Output {
        experiment: super::Experiment::Fig6,
        summary,
        text,
        files: vec![
            (
                "fig6-states.csv".into(),
                csv("case,t,agent,x,u", trace.state_rows("aware")),
            ),
            ("fig6-attempts.csv".into(), attempts_csv),
            (
                "fig6-attacks.csv".into(),
                csv(
                    "start,end",
                    trace.attacks.iter().map(|(a, e)| format!("{a},{e}")),
                ),
            ),
            ("fig6.svg".into(), svg),
        ],
    })
}
