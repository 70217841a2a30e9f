//! Baseline: the deterministic self-triggered ternary protocol of de_persis_ternary_2013 /
//! senejohnny_2015 (the paper's first Remark) against the randomized protocol.
//!
//! The rule implemented (`protocol.kind = "self-triggered"`, [`crate::protocol::SelfTriggered`]):
//!
//! ```text
//! t₀ⁱ = 0
//! success at tₖ:  uⁱ = sign_ε(aveⁱ(tₖ)) on [tₖ, tₖ₊₁),  tₖ₊₁ = tₖ + max(|aveⁱ(tₖ)|, ε)/(4dⁱ)
//! jammed at tₖ:   uⁱ = 0 on [tₖ, tₖ₊₁),                 tₖ₊₁ = tₖ + Δ*
//! ```
//! Where it may differ from those papers: de Persis and Frasca let the agent poll its
//! neighbours' states at tₖ (as here) and hold the ternary input until the next poll; the
//! jamming-resilient variant of Senejohnny et al. keeps that rule and retries after a failed
//! attempt, with Δ* the least spacing of attempts; we retry after exactly Δ* with zero input in
//! between (their analysis allows any retry rule whose spacing is at least Δ*, and whether the
//! previous input is kept while retrying is a design choice we fix to the conservative uⁱ = 0).
//!
//! Two parts, the executable version of the Remark's argument:
//!
//! 1. **Pinpoint**: the attacker that knows the deterministic schedule jams an interval of
//!    width w centred on every attempt within Assumption 1 (κ = 0.2, ρ = 0.05). The
//!    self-triggered protocol never reaches consensus: every attempt is blocked while the
//!    attack frequency σ ≈ n/Δ* gives ρ + σΔ* ≫ 1 (eq:condition-for-duration-and-freq fails).
//!    The randomized protocol against attackers with the same (κ, ρ) — the communication-aware
//!    one, and a periodic one with the pinpoint's frequency — reaches consensus.
//! 2. **Trade-off** (the last Remark): both protocols under the same periodic attacks
//!    eq:example_attacks for several (ρ, σ), including σ > 1/Δ*: consensus time and number of
//!    transmissions (attempts until settling).
use super::plot::{grouped_bars, panels, Bar, Panel, Rule};
use super::trace::{agent_lines, observed_run, y_range, AttemptLog};
use super::{csv, fmt_time, preset, ratio, Options, Output, ReproduceError};
use crate::attack::{first_budget_violation, AttackSpec};
use crate::params::DurationBound;
use crate::protocol::ProtocolKind;
use crate::scenario::run_f64;
use crate::scenario::Scenario;
use crate::sim::{Claim, RunOptions};
use crate::stats::Summary;
use num_rational::BigRational;
use num_traits::ToPrimitive;
use rayon::prelude::*;
use serde_json::json;

/// Δ*, the self-triggered retry interval (and least spacing of attempts).
pub fn retry() -> BigRational {
    ratio(1, 100)
}

/// The pinpoint attacker's (κ, ρ).
pub fn pinpoint_bound() -> DurationBound {
    DurationBound::new(ratio(1, 5), ratio(1, 20)).expect("valid bound")
}

/// The pinpoint jam width w = Δ*/200 (the n = 6 agents' retries then need 3 % of the time).
pub fn pinpoint_width() -> BigRational {
    retry() / ratio(200, 1)
}

/// The horizon of the trade-off runs.
pub const TRADEOFF_HORIZON: i64 = 60;

/// The horizon of the pinpoint runs.
pub const PINPOINT_HORIZON: i64 = 20;

/// `paper-deterministic` (graph, x(0), ε) with the self-triggered protocol, Δ* = `retry`.
///
/// # Errors
/// [`ReproduceError`] if the preset is missing.
pub fn self_triggered(retry: &BigRational) -> Result<Scenario, ReproduceError> {
    let s = preset("paper-deterministic")?;
    // The holds are what a scenario file gets without one: ε/(4dⁱ).
    let s = s.with_protocol(ProtocolKind::SelfTriggered, vec![retry.clone(); s.n()])?;
    Ok(s.with_name(format!("self-triggered (retry {retry})")))
}

/// `paper-deterministic` with the randomized protocol (Δⁱ = 0.0012 … 0.0017, Tⁱ = Δⁱ/1.01).
///
/// # Errors
/// [`ReproduceError`] if the preset is missing.
pub fn randomized() -> Result<Scenario, ReproduceError> {
    Ok(preset("paper-deterministic")?.with_name("randomized"))
}

fn with_attack(s: Scenario, attack: AttackSpec, horizon: i64) -> Result<Scenario, ReproduceError> {
    Ok(s.with_attack(attack)?.with_horizon(ratio(horizon, 1))?)
}

/// The pinpoint attack of (κ, ρ) = [`pinpoint_bound`], w = [`pinpoint_width`].
pub fn pinpoint() -> AttackSpec {
    AttackSpec::Pinpoint {
        bound: pinpoint_bound(),
        width: pinpoint_width(),
    }
}

/// What the pinpoint part measured on the self-triggered protocol.
#[derive(Debug, Clone)]
pub struct PinpointRun {
    /// t_C (None: never).
    pub t_consensus: Option<f64>,
    /// Attempts and successful attempts, all agents.
    pub attempts: u64,
    /// Successful attempts.
    pub successes: u64,
    /// Attack intervals.
    pub intervals: Vec<(f64, f64)>,
    /// Assumption 1 violations the budget monitor reported.
    pub monitor_violations: usize,
    /// The exact check of Assumption 1 on the recorded intervals (first violating interval).
    pub exact_violation: Option<usize>,
    /// The attempt log.
    pub log: Vec<AttemptLog>,
    /// The run (for the trajectories).
    pub outcome: crate::sim::Outcome<f64>,
}

/// The self-triggered protocol against the pinpoint attacker, with the exact check of
/// Assumption 1 on the intervals it produced.
///
/// # Errors
/// [`ReproduceError`] if the preset is missing.
pub fn pinpoint_run(horizon: i64) -> Result<PinpointRun, ReproduceError> {
    let s = with_attack(self_triggered(&retry())?, pinpoint(), horizon)?;
    let (out, log) = observed_run(&s, s.seed());
    let intervals = out
        .trace
        .as_ref()
        .map(|t| t.attacks.clone())
        .unwrap_or_default();
    let exact: Vec<(BigRational, BigRational)> = intervals
        .iter()
        .map(|&(a, e)| {
            let a = BigRational::from_float(a).expect("finite");
            let e = BigRational::from_float(e).expect("finite");
            let tau = &e - &a;
            (a, tau)
        })
        .collect();
    let b = pinpoint_bound();
    Ok(PinpointRun {
        t_consensus: out.t_consensus,
        attempts: out.attempts.iter().sum(),
        successes: out.successes.iter().sum(),
        monitor_violations: out.record.count(Claim::Assumption1) as usize,
        exact_violation: first_budget_violation(b.kappa(), b.rho(), &exact).map(|v| v.0),
        intervals,
        log,
        outcome: out,
    })
}

/// An attack condition of the trade-off part: (label, attack, (ρ, σ) when periodic).
type Condition = (String, AttackSpec, Option<(f64, f64)>);

/// (t_C, attempts) of one run.
type RunResult = (Option<f64>, u64);

/// The attack conditions of the trade-off part.
fn conditions() -> Result<Vec<Condition>, ReproduceError> {
    let mut v = vec![(
        "no attack".to_string(),
        AttackSpec::None { bound: None },
        None,
    )];
    for (r, s) in [
        (2, 10),
        (5, 10),
        (8, 10),
        (5, 1000),
        (8, 1000),
        (8, 1234),
        (8, 100_000),
    ] {
        let rho = ratio(r, 10);
        let sigma = ratio(s, 1);
        v.push((
            format!("ρ={}, σ={s}", r as f64 / 10.0),
            AttackSpec::Periodic {
                bound: DurationBound::new(ratio(1, 5), rho)?,
                sigma,
            },
            Some((r as f64 / 10.0, s as f64)),
        ));
    }
    Ok(v)
}

/// Experiment `baseline`.
///
/// # Errors
/// [`ReproduceError`].
pub fn run(opts: &Options<'_>) -> Result<Output, ReproduceError> {
    let d_star = retry().to_f64().unwrap_or(0.01);
    let n = randomized()?.n() as f64;
    // ---- part 1: pinpoint ----
    opts.progress.begin("baseline", 3);
    let pin = pinpoint_run(PINPOINT_HORIZON)?;
    opts.progress.tick();
    let sigma_pin = pin.intervals.len() as f64 / PINPOINT_HORIZON as f64;
    let rho_pin = 0.05;
    let jam_share: f64 =
        pin.intervals.iter().map(|(a, e)| e - a).sum::<f64>() / PINPOINT_HORIZON as f64;
    let all_blocked = pin.successes == 0;
    // The randomized protocol against attackers with the same (κ, ρ): aware (common Δ = 0.001,
    // the paper-aware preset) and periodic with the pinpoint's frequency.
    let aware = preset("paper-aware")?.with_attack(AttackSpec::Aware {
        bound: pinpoint_bound(),
        targets: None,
    })?;
    let sigma_same = ratio(sigma_pin.round().max(1.0) as i64, 1);
    let periodic_same = with_attack(
        randomized()?,
        AttackSpec::Periodic {
            bound: pinpoint_bound(),
            sigma: sigma_same.clone(),
        },
        30,
    )?;
    let cfg = RunOptions::default();
    let seeds = opts.few_seeds();
    let same_budget: Vec<(String, Vec<RunResult>)> = [
        ("randomized vs aware".to_string(), aware.clone()),
        (
            format!("randomized vs periodic σ = {}", sigma_same),
            periodic_same.clone(),
        ),
    ]
    .into_iter()
    .map(|(label, s)| {
        let r: Vec<RunResult> = (0..seeds)
            .into_par_iter()
            .map(|r| {
                let o = run_f64(&s, opts.seed + r, &cfg);
                (o.t_consensus, o.attempts.iter().sum())
            })
            .collect();
        (label, r)
    })
    .collect();
    opts.progress.tick();
    let st_free = run_f64(
        &with_attack(
            self_triggered(&retry())?,
            AttackSpec::None { bound: None },
            30,
        )?,
        1,
        &cfg,
    );
    opts.progress.tick();
    opts.progress.end();

    // ---- part 2: trade-off ----
    let conds = conditions()?;
    let st = self_triggered(&retry())?;
    let rnd = randomized()?;
    let tasks: Vec<(usize, bool, u64)> = (0..conds.len())
        .flat_map(|c| std::iter::once((c, true, 0)).chain((0..seeds).map(move |r| (c, false, r))))
        .collect();
    // (self-triggered, randomized) under each condition, checked once.
    let scenarios = conds
        .iter()
        .map(|(_, attack, _)| {
            Ok((
                with_attack(st.clone(), attack.clone(), TRADEOFF_HORIZON)?,
                with_attack(rnd.clone(), attack.clone(), TRADEOFF_HORIZON)?,
            ))
        })
        .collect::<Result<Vec<_>, ReproduceError>>()?;
    opts.progress.begin("tradeoff", tasks.len() as u64);
    let results: Vec<RunResult> = tasks
        .par_iter()
        .map(|&(c, self_trig, r)| {
            let s = if self_trig {
                &scenarios[c].0
            } else {
                &scenarios[c].1
            };
            let o = run_f64(s, opts.seed + r, &cfg);
            opts.progress.tick();
            (o.t_consensus, o.attempts.iter().sum())
        })
        .collect();
    opts.progress.end();

    let mut text = format!(
        "Baseline: deterministic self-triggered ternary protocol (Δ* = {d_star}) against the randomized protocol\n\
         \n1. Pinpoint attacker (κ = 0.2, ρ = {rho_pin}, width {}) on the self-triggered protocol, horizon {PINPOINT_HORIZON}:\n  \
         t_C = {}; {} attempts, {} successful (every attempt blocked: {all_blocked}); {} attack intervals, σ ≈ {sigma_pin:.0} per unit time, \
         jammed {:.2} % of the time\n  \
         Assumption 1: budget monitor violations {}, exact check on the intervals: {}\n  \
         eq:condition-for-duration-and-freq: ρ + σΔ* = {:.2} (needs < 1)\n  \
         without attack the self-triggered protocol reaches consensus at t_C = {} with {} attempts\n",
        pinpoint_width(),
        fmt_time(pin.t_consensus),
        pin.attempts,
        pin.successes,
        pin.intervals.len(),
        100.0 * jam_share,
        pin.monitor_violations,
        pin.exact_violation.map_or("holds".to_string(), |k| format!("broken at interval {k}")),
        rho_pin + sigma_pin * d_star,
        fmt_time(st_free.t_consensus),
        st_free.attempts.iter().sum::<u64>(),
    );
    let mut same_json = Vec::new();
    for (label, r) in &same_budget {
        let reached: Vec<f64> = r.iter().filter_map(|x| x.0).collect();
        let s = Summary::of(&reached, 0.05);
        text.push_str(&format!(
            "  {label} (same κ, ρ): reached consensus in {}/{} seeds, t_C {}\n",
            reached.len(),
            r.len(),
            s.as_ref()
                .map_or("-".into(), |s| format!("{:.3} ± {:.3}", s.mean, s.sd))
        ));
        same_json.push(json!({
            "case": label,
            "reached": reached.len(),
            "runs": r.len(),
            "mean_t_C": s.as_ref().map(|s| s.mean),
            "sd_t_C": s.as_ref().map(|s| s.sd),
            "mean_attempts": r.iter().map(|x| x.1).sum::<u64>() as f64 / r.len().max(1) as f64,
        }));
    }
    text.push_str(&format!(
        "\n2. Trade-off under the same periodic attacks (κ = 0.2; randomized: mean over {seeds} seeds; attempts = transmissions until settling, or up to t = {TRADEOFF_HORIZON}):\n  \
         {:<18} {:>6} {:>14} {:>10} {:>16} {:>12}\n",
        "attack", "σΔ*", "self-trig t_C", "attempts", "randomized t_C", "attempts"
    ));
    let mut rows = Vec::new();
    let mut trade_json = Vec::new();
    let mut tc_groups = Vec::new();
    let mut att_groups = Vec::new();
    let per = 1 + seeds as usize;
    for (c, (label, _, rs)) in conds.iter().enumerate() {
        let chunk = &results[c * per..(c + 1) * per];
        let (st_tc, st_att) = chunk[0];
        let rnd_runs = &chunk[1..];
        let reached: Vec<f64> = rnd_runs.iter().filter_map(|x| x.0).collect();
        let s = Summary::of(&reached, 0.05);
        let atts: Vec<f64> = rnd_runs.iter().map(|x| x.1 as f64).collect();
        let sa = Summary::of(&atts, 0.05);
        let sd_star = rs.map(|(_, s)| s * d_star);
        text.push_str(&format!(
            "  {:<18} {:>6} {:>14} {:>10} {:>16} {:>12}\n",
            label,
            sd_star.map_or("-".into(), |x| format!("{x}")),
            fmt_time(st_tc),
            st_att,
            s.as_ref().map_or("not reached".into(), |s| format!(
                "{:.3}±{:.3}",
                s.mean, s.sd
            )),
            sa.as_ref().map_or("-".into(), |s| format!("{:.0}", s.mean)),
        ));
        rows.push(format!(
            "{label},self-triggered,,{},{st_att}",
            st_tc.map(|t| t.to_string()).unwrap_or_default()
        ));
        for (r, x) in rnd_runs.iter().enumerate() {
            rows.push(format!(
                "{label},randomized,{},{},{}",
                opts.seed + r as u64,
                x.0.map(|t| t.to_string()).unwrap_or_default(),
                x.1
            ));
        }
        trade_json.push(json!({
            "attack": label,
            "rho": rs.map(|x| x.0),
            "sigma": rs.map(|x| x.1),
            "sigma_times_retry": sd_star,
            "self_triggered": {"t_C": st_tc, "attempts": st_att},
            "randomized": {
                "reached": reached.len(),
                "runs": rnd_runs.len(),
                "mean_t_C": s.as_ref().map(|s| s.mean),
                "sd_t_C": s.as_ref().map(|s| s.sd),
                "mean_attempts": sa.as_ref().map(|s| s.mean),
            },
        }));
        tc_groups.push(vec![
            Bar {
                value: st_tc.unwrap_or(0.0),
                error: 0.0,
                reference: None,
                note: st_tc.is_none().then(|| "∞".to_string()),
            },
            Bar {
                value: s.as_ref().map_or(0.0, |s| s.mean),
                error: s.as_ref().map_or(0.0, |s| s.sd),
                reference: None,
                note: s.is_none().then(|| "∞".to_string()),
            },
        ]);
        att_groups.push(vec![
            Bar {
                value: st_att as f64 / 1000.0,
                error: 0.0,
                reference: None,
                note: Some(if st_tc.is_none() {
                    "†".to_string()
                } else {
                    st_att.to_string()
                }),
            },
            Bar {
                value: sa.as_ref().map_or(0.0, |s| s.mean / 1000.0),
                error: sa.as_ref().map_or(0.0, |s| s.sd / 1000.0),
                reference: None,
                note: None,
            },
        ]);
    }
    let names: Vec<String> = conds.iter().map(|c| c.0.clone()).collect();
    let members = vec![
        format!("self-triggered (Δ* = {d_star})"),
        "randomized (Δⁱ ≈ 0.0015)".to_string(),
    ];
    let tc_svg = grouped_bars(
        (1000, 460),
        &format!("Consensus time under the same periodic attacks (κ = 0.2; ∞: no consensus by t = {TRADEOFF_HORIZON})"),
        "t_C (time units), randomized: mean ± sd",
        &names,
        &members,
        &tc_groups,
        "",
    )
    .map_err(ReproduceError::Plot)?;
    let att_svg = grouped_bars(
        (1000, 460),
        &format!("Transmissions: attempts of all agents until settling († never settles: attempts up to t = {TRADEOFF_HORIZON})"),
        "attempts (thousands)",
        &names,
        &members,
        &att_groups,
        "",
    )
    .map_err(ReproduceError::Plot)?;
    // Trajectories: self-triggered vs pinpoint, randomized vs periodic of the same budget.
    let range = (0.0, 6.0);
    let pin_trace = pin.outcome.trace.as_ref().expect("traced");
    let pin_lines = agent_lines(pin_trace, n as usize, range, 600);
    let (rnd_out, _) = observed_run(&periodic_same, opts.seed);
    let rnd_trace = rnd_out.trace.as_ref().expect("traced");
    let rnd_lines = agent_lines(rnd_trace, n as usize, range, 1200);
    let y = y_range(&rnd_lines);
    let traj_svg = panels(
        1200,
        400,
        &[
            Panel {
                title: format!(
                    "Self-triggered vs pinpoint attacker (κ = 0.2, ρ = 0.05): {} of {} attempts blocked, no consensus",
                    pin.attempts - pin.successes,
                    pin.attempts
                ),
                x_label: "time t".into(),
                y_label: "agent state xⁱ(t)".into(),
                x_range: range,
                y_range: y,
                lines: pin_lines,
                ..Panel::default()
            },
            Panel {
                title: format!(
                    "Randomized vs periodic attack with the same (κ, ρ) and σ = {sigma_same}: t_C = {}",
                    fmt_time(rnd_out.t_consensus)
                ),
                x_label: "time t".into(),
                y_label: "agent state xⁱ(t)".into(),
                x_range: range,
                y_range: y,
                lines: rnd_lines,
                rules: Rule::t_consensus(rnd_out.t_consensus),
                ..Panel::default()
            },
        ],
    )
    .map_err(ReproduceError::Plot)?;
    let summary = json!({
        "experiment": "baseline",
        "paper_ref": "Remarks on senejohnny_2015 / de_persis_ternary_2013",
        "retry": d_star,
        "pinpoint": {
            "kappa": 0.2, "rho": rho_pin, "width": pinpoint_width().to_f64(),
            "t_C": pin.t_consensus,
            "attempts": pin.attempts,
            "successes": pin.successes,
            "all_blocked": all_blocked,
            "intervals": pin.intervals.len(),
            "sigma": sigma_pin,
            "jammed_share": jam_share,
            "rho_plus_sigma_retry": rho_pin + sigma_pin * d_star,
            "monitor_violations": pin.monitor_violations,
            "exact_assumption1_violation": pin.exact_violation,
        },
        "self_triggered_no_attack": {"t_C": st_free.t_consensus, "attempts": st_free.attempts.iter().sum::<u64>()},
        "randomized_same_budget": same_json,
        "tradeoff": trade_json,
        "seeds": seeds,
    });
    let pin_csv = csv(
        "t,agent,jammed",
        pin.log
            .iter()
            .map(|l| format!("{},{},{}", l.time, l.agent + 1, u8::from(l.jammed))),
    );
    Ok(Output {
        experiment: super::Experiment::Baseline,
        summary,
        text,
        files: vec![
            (
                "baseline-tradeoff.csv".into(),
                csv("attack,protocol,seed,t_consensus,attempts", rows),
            ),
            ("baseline-pinpoint-attempts.csv".into(), pin_csv),
            ("baseline-trajectories.svg".into(), traj_svg),
            ("baseline-tc.svg".into(), tc_svg),
            ("baseline-attempts.svg".into(), att_svg),
        ],
    })
}
