//! The `[attack]` table of a scenario, and the checks of an attack against the paper's
//! hypotheses (ρ ∈ (0, 1); Assumption 1 for periodic and schedule attacks, decided exactly; a
//! common Δ for eq:wiser-h-tau-1), which every scenario passes whether read or built.
//!
//! The `optimal` attack is solved here (this layer may use `bounds`, the attacker in `attack/`
//! may not): [`optimal_attack`] solves the window MDP of `bounds::worst_case` for the target's
//! Δ and hands its policy to the attacker as a plain [`JamTable`].
use super::toml::{number, type_name, Reader, Section};
use super::{key_err, Checker, PerAgent, ScenarioError};
use crate::attack::periodic::Periodic;
use crate::attack::schedule::{check_intervals, parse_csv};
use crate::attack::{first_budget_violation, AttackSpec, JamTable, TableShape};
use crate::bounds::worst_case::WorstCase;
use crate::bounds::Window;
use crate::exact::rational_string;
use crate::params::{check_rho, short_rational, DurationBound, ParamError};
use num_rational::BigRational;
use num_traits::{One, Signed, Zero};
use std::path::PathBuf;
use std::sync::Arc;
use toml::Value;

/// Largest expected number f·horizon of intervals of a random attack (each one is drawn and
/// simulated; the paper's high-frequency example has ≈ 7935 in [0, 5]).
pub const MAX_RANDOM_INTERVALS: u64 = 10_000_000;

/// Every check of `spec` (the reader's and the builders' one home for them).
pub(super) fn check(
    spec: &AttackSpec,
    deltas: &PerAgent,
    schedule_source: &str,
    horizon: &BigRational,
    c: &mut Checker,
) -> Result<(), ScenarioError> {
    if let Some(b) = spec.bound() {
        check_bound_rho(b, c)?;
    }
    match spec {
        AttackSpec::Aware { targets, .. } => {
            if let Some(t) = targets {
                check_agents("attack.targets", t, deltas.len())?;
            }
            // (every stored value is an entry)
            if deltas.values().iter().any(|d| d != &deltas[0]) {
                return Err(ScenarioError::Param {
                    path: "protocol.delta".into(),
                    source: ParamError::Inconsistent {
                        name: "delta".into(),
                        message: "the aware attack (eq:wiser-h-tau-1) needs a common slot \
                                  length Δ for all agents; give one value"
                            .into(),
                    },
                });
            }
        }
        AttackSpec::Periodic { bound, sigma } => {
            positive("sigma", sigma, "must be > 0 (eq:example_attacks)")?;
            check_periodic(bound, sigma, c)?;
        }
        AttackSpec::Random {
            frequency, duty, ..
        } => {
            positive("frequency", frequency, "must be > 0")?;
            below_one("duty", duty)?;
            // The attacker draws its durations in f64: duty must stay below 1 there too.
            let d = super::approx(duty);
            require(
                d > 0.0 && d < 1.0,
                "duty",
                duty,
                "is within f64 rounding of 1: the random attack draws its on/off durations in \
                 f64, which needs duty ≤ 1 − 10^-15",
            )?;
            // Every interval of the random attack is drawn and simulated: f·horizon of them.
            let expected = frequency * horizon;
            if expected > BigRational::from_integer(MAX_RANDOM_INTERVALS.into()) {
                return Err(ScenarioError::Param {
                    path: "attack.frequency".into(),
                    source: ParamError::Hypothesis {
                        name: "frequency".into(),
                        value: short_rational(frequency),
                        requirement: format!(
                            "is too high for this horizon: the random attack would draw about \
                             frequency × horizon = {} intervals, above the limit {MAX_RANDOM_INTERVALS} \
                             (lower the frequency or the horizon)",
                            short_rational(&expected.round())
                        ),
                    },
                });
            }
        }
        AttackSpec::Pinpoint { width, .. } => {
            require(!width.is_negative(), "width", width, "must be >= 0")?;
        }
        AttackSpec::Schedule { bound, intervals } => {
            check_schedule(bound, intervals, schedule_source, c)?;
        }
        AttackSpec::Optimal {
            bound,
            target,
            table,
        } => check_optimal(bound, *target, table, deltas)?,
        AttackSpec::None { .. } | AttackSpec::Clairvoyant { .. } => {}
    }
    Ok(())
}

/// Default m, the cells per slot of the `optimal` attack.
pub const DEFAULT_CELLS: u64 = 64;

/// The `optimal` attack against agent `target` (0-based) with m = `cells` cells per slot: the
/// worst case of one window at full budget (`bounds::worst_case::WorstCase::solve`, for γ and Δ
/// of the target) as the attacker's [`JamTable`]. Only the target's Δ is used: the agents need
/// not share Δ (the jammed cells block every agent's attempts in them, but the policy is
/// optimal for the target's windows).
///
/// # Errors
/// A key error naming `attack.target` (no such agent), `attack.rho` (ρ ∉ (0, 1): Assumption 1
/// needs ρ < 1 and the MDP a refill R > 0), `protocol.delta` (Δ ≤ 0) or `attack.cells` (m = 0,
/// or a state space beyond `bounds::worst_case::MAX_STATES`).
pub fn optimal_attack(
    bound: DurationBound,
    target: usize,
    cells: u64,
    deltas: &PerAgent,
) -> Result<AttackSpec, ScenarioError> {
    let delta = deltas.get(target).ok_or_else(|| {
        key_err(
            "attack.target",
            format!(
                "agent {} does not exist: the graph has agents 1..{}",
                target + 1,
                deltas.len()
            ),
        )
    })?;
    if !bound.within_assumption1() {
        return Err(ScenarioError::Param {
            path: "attack.rho".into(),
            source: ParamError::Hypothesis {
                name: "rho".into(),
                value: rational_string(bound.rho()),
                requirement: "must be in (0, 1) for the optimal attack (Assumption 1 with a \
                              refill ρ > 0: the window MDP of proofs/worst-case.md)"
                    .into(),
            },
        });
    }
    if !delta.is_positive() {
        return Err(ScenarioError::Param {
            path: "protocol.delta".into(),
            source: ParamError::Hypothesis {
                name: format!("delta[{}]", target + 1),
                value: rational_string(delta),
                requirement: "must be > 0".into(),
            },
        });
    }
    let window = Window::new(&bound, delta);
    let wc = WorstCase::solve(&bound, &window, cells)
        .map_err(|e| key_err("attack.cells", e.to_string()))?;
    let pol = wc.policy();
    let shape = TableShape {
        gamma: pol.gamma(),
        cells: pol.cells(),
        capacity: pol.capacity(),
        refill: pol.refill(),
        cost: pol.cost(),
        unit: pol.scale().unit().clone(),
    };
    let table = JamTable::from_fn(
        shape,
        (wc.blocked_tuples(), wc.total_tuples()),
        |s, c, b, seen| pol.jam(s, c, b, seen).unwrap_or(false),
    )
    .map_err(|e| key_err("attack.cells", e.to_string()))?;
    Ok(AttackSpec::Optimal {
        bound,
        target,
        table: Arc::new(table),
    })
}

/// The optimal attack's table was solved for this scenario: the target exists and the table's
/// κ = K·u, ρ = R/H, Δ = m·h and γ are the scenario's.
fn check_optimal(
    bound: &DurationBound,
    target: usize,
    table: &JamTable,
    deltas: &PerAgent,
) -> Result<(), ScenarioError> {
    check_agents("attack.target", &[target], deltas.len())?;
    let delta = &deltas[target];
    let gamma_ok = bound.within_assumption1()
        && delta.is_positive()
        && Window::new(bound, delta).gamma_u64() == Some(table.gamma());
    if table.kappa() != *bound.kappa()
        || table.rho() != *bound.rho()
        || table.delta() != *delta
        || !gamma_ok
    {
        return Err(key_err(
            "attack.cells",
            format!(
                "the optimal attack's policy was solved for κ = {}, ρ = {}, Δ = {}, γ = {}, but \
                 the scenario has κ = {}, ρ = {}, Δ[{}] = {}: rebuild it with \
                 scenario::optimal_attack",
                rational_string(&table.kappa()),
                rational_string(&table.rho()),
                rational_string(&table.delta()),
                table.gamma(),
                rational_string(bound.kappa()),
                rational_string(bound.rho()),
                target + 1,
                rational_string(delta)
            ),
        ));
    }
    Ok(())
}

impl Reader {
    /// The `[attack]` table, and the label of a schedule's intervals in messages.
    pub(super) fn attack(
        &mut self,
        mut sec: Section,
        deltas: &PerAgent,
    ) -> Result<(AttackSpec, String), ScenarioError> {
        let mut source = "attack.intervals".to_string();
        let kind = sec
            .string("kind")?
            .ok_or_else(|| key_err("attack.kind", "missing key"))?;
        let spec = match kind.as_str() {
            "none" => AttackSpec::None {
                bound: self.bound(&mut sec, None, false)?,
            },
            "clairvoyant" => AttackSpec::Clairvoyant {
                bound: self.bound(&mut sec, None, false)?,
            },
            "aware" => {
                let bound = self.bound(&mut sec, None, true)?.expect("bound");
                let targets = match sec.take("targets") {
                    Some(v) => Some(agent_list("attack.targets", &v)?),
                    None => None,
                };
                AttackSpec::Aware { bound, targets }
            }
            "optimal" => {
                let bound = self.bound(&mut sec, None, true)?.expect("bound");
                let target = agent_index("attack.target", &sec.require("target")?)?;
                let cells = match sec.take("cells") {
                    None => DEFAULT_CELLS,
                    Some(Value::Integer(m)) if m >= 1 => m as u64,
                    Some(other) => {
                        return Err(key_err(
                            "attack.cells",
                            format!(
                                "expected the number m ≥ 1 of cells per slot, found {}",
                                crate::exact::quote_input(&other.to_string())
                            ),
                        ))
                    }
                };
                optimal_attack(bound, target, cells, deltas)?
            }
            "periodic" => {
                let rho_v = sec.map.get("rho").cloned();
                let sigma = number("attack.sigma", "sigma", &sec.require("sigma")?)?;
                positive("sigma", &sigma, "must be > 0 (eq:example_attacks)")?;
                let default_kappa = match &rho_v {
                    Some(v) => {
                        let rho = number("attack.rho", "rho", v)?;
                        Some(Periodic::<f64>::minimal_kappa(&rho, &sigma).max(BigRational::zero()))
                    }
                    None => None,
                };
                let bound = self.bound(&mut sec, default_kappa, true)?.expect("bound");
                AttackSpec::Periodic { bound, sigma }
            }
            "random" => {
                let bound = self.bound(&mut sec, None, true)?.expect("bound");
                let frequency =
                    number("attack.frequency", "frequency", &sec.require("frequency")?)?;
                let duty = match sec.take("duty") {
                    Some(v) => number("attack.duty", "duty", &v)?,
                    None => bound.rho().clone(),
                };
                AttackSpec::Random {
                    bound,
                    frequency,
                    duty,
                }
            }
            "pinpoint" => {
                let bound = self.bound(&mut sec, None, true)?.expect("bound");
                let width = number("attack.width", "width", &sec.require("width")?)?;
                AttackSpec::Pinpoint { bound, width }
            }
            "schedule" => {
                let bound = self.bound(&mut sec, None, true)?.expect("bound");
                let (intervals, path) = match (sec.take("intervals"), sec.string("file")?) {
                    (Some(_), Some(_)) => {
                        return Err(key_err(
                            "attack.file",
                            "give either intervals or file, not both",
                        ))
                    }
                    (None, None) => {
                        return Err(key_err("attack.intervals", "missing key (or attack.file)"))
                    }
                    (Some(v), None) => (self.inline_intervals(&v)?, "attack.intervals".to_string()),
                    (None, Some(f)) => {
                        let p = match &self.base {
                            Some(b) => b.join(&f),
                            None => PathBuf::from(&f),
                        };
                        let text = std::fs::read_to_string(&p).map_err(|e| ScenarioError::Io {
                            path: p.clone(),
                            message: e.to_string(),
                        })?;
                        let iv = parse_csv(&text).map_err(|source| ScenarioError::Schedule {
                            path: p.display().to_string(),
                            source,
                        })?;
                        (iv, p.display().to_string())
                    }
                };
                source = path;
                AttackSpec::Schedule { bound, intervals }
            }
            other => {
                return Err(key_err(
                    "attack.kind",
                    format!(
                        "unknown attack {} (known: none, schedule, periodic, random, \
                         aware, optimal, clairvoyant, pinpoint)",
                        crate::exact::quote_input(other)
                    ),
                ))
            }
        };
        sec.finish()?;
        Ok((spec, source))
    }

    pub(super) fn inline_intervals(
        &mut self,
        v: &Value,
    ) -> Result<Vec<(BigRational, BigRational)>, ScenarioError> {
        let Value::Array(items) = v else {
            return Err(key_err(
                "attack.intervals",
                format!(
                    "expected an array of [a, tau] pairs, found {}",
                    type_name(v)
                ),
            ));
        };
        items
            .iter()
            .enumerate()
            .map(|(k, e)| {
                let path = format!("attack.intervals[{}]", k + 1);
                match e {
                    Value::Array(p) if p.len() == 2 => Ok((
                        number(&path, &format!("a[{}]", k + 1), &p[0])?,
                        number(&path, &format!("tau[{}]", k + 1), &p[1])?,
                    )),
                    _ => Err(key_err(&path, "expected a pair [a, tau]")),
                }
            })
            .collect()
    }
}

/// ρ ∈ (0, 1) for every attack with (κ, ρ), Assumption 1 for periodic and schedule attacks.
fn check_bound_rho(bound: &DurationBound, c: &mut Checker) -> Result<(), ScenarioError> {
    c.hypothesis("attack.rho", check_rho("rho", bound.rho()))
}

/// Assumption 1 for the periodic attack of eq:example_attacks: κ ≥ ρ(1 − ρ)/σ.
fn check_periodic(
    bound: &DurationBound,
    sigma: &BigRational,
    c: &mut Checker,
) -> Result<(), ScenarioError> {
    if bound.within_assumption1() {
        let min = Periodic::<f64>::minimal_kappa(bound.rho(), sigma);
        if *bound.kappa() < min {
            let r = Err(ParamError::Hypothesis {
                name: "kappa".into(),
                value: rational_string(bound.kappa()),
                requirement: format!(
                    "is below ρ(1 − ρ)/σ = {}: the periodic attack (eq:example_attacks) \
                     breaks Assumption 1 (eq:attack-duration-condition) at the end of \
                     its first interval",
                    rational_string(&min)
                ),
            });
            c.hypothesis("attack.kappa", r)?;
        }
    }
    Ok(())
}

/// The explicit intervals are well formed and Assumption 1 holds at every interval end.
fn check_schedule(
    bound: &DurationBound,
    intervals: &[(BigRational, BigRational)],
    path: &str,
    c: &mut Checker,
) -> Result<(), ScenarioError> {
    check_intervals(intervals).map_err(|source| ScenarioError::Schedule {
        path: path.to_string(),
        source,
    })?;
    if let Some((k, b)) = first_budget_violation(bound.kappa(), bound.rho(), intervals) {
        let (a, tau) = &intervals[k];
        let r = Err(ParamError::Hypothesis {
            name: format!("interval {} [a, a + tau]", k + 1),
            value: format!("[{}, {}]", rational_string(a), rational_string(&(a + tau))),
            requirement: format!(
                "makes the budget negative at its end: b = {} < 0, so Assumption 1 \
                 (eq:attack-duration-condition) fails with kappa = {}, rho = {}",
                rational_string(&b),
                rational_string(bound.kappa()),
                rational_string(bound.rho())
            ),
        });
        c.hypothesis(path, r)?;
    }
    Ok(())
}

/// A 1-based agent number of a scenario (an integer ≥ 1, or a string holding one), 0-based.
pub(super) fn agent_index(path: &str, v: &Value) -> Result<usize, ScenarioError> {
    let n = match v {
        Value::Integer(i) => usize::try_from(*i).ok(),
        Value::String(s) => s.trim().parse::<usize>().ok(),
        other => {
            return Err(key_err(
                path,
                format!(
                    "expected an agent number (1-based), found {}",
                    type_name(other)
                ),
            ))
        }
    };
    match n {
        Some(i) if i >= 1 => Ok(i - 1),
        _ => Err(key_err(
            path,
            format!(
                "{} is not an agent number (agents are numbered 1, 2, …)",
                crate::exact::quote_input(&v.to_string())
            ),
        )),
    }
}

/// A non-empty array of 1-based agent numbers, 0-based.
fn agent_list(path: &str, v: &Value) -> Result<Vec<usize>, ScenarioError> {
    let Value::Array(items) = v else {
        return Err(key_err(
            path,
            format!(
                "expected an array of agent numbers, e.g. [1, 3], found {}",
                type_name(v)
            ),
        ));
    };
    items
        .iter()
        .enumerate()
        .map(|(k, x)| agent_index(&format!("{path}[{}]", k + 1), x))
        .collect()
}

/// Agents (0-based) are distinct, at least one, and each < n.
fn check_agents(path: &str, agents: &[usize], n: usize) -> Result<(), ScenarioError> {
    if agents.is_empty() {
        return Err(key_err(
            path,
            "needs at least one agent (omit the key for all agents, the paper's attacker \
             eq:wiser-h-tau-1)",
        ));
    }
    for (k, &a) in agents.iter().enumerate() {
        if a >= n {
            return Err(key_err(
                path,
                format!(
                    "agent {} does not exist: the graph has agents 1..{n}",
                    a + 1
                ),
            ));
        }
        if agents[..k].contains(&a) {
            return Err(key_err(path, format!("agent {} is listed twice", a + 1)));
        }
    }
    Ok(())
}

/// `attack.<name>` must satisfy `ok`; otherwise a hard error stating `requirement`.
fn require(ok: bool, name: &str, v: &BigRational, requirement: &str) -> Result<(), ScenarioError> {
    if ok {
        return Ok(());
    }
    Err(ScenarioError::Param {
        path: format!("attack.{name}"),
        source: ParamError::Hypothesis {
            name: name.into(),
            value: rational_string(v),
            requirement: requirement.into(),
        },
    })
}

fn positive(name: &str, v: &BigRational, requirement: &str) -> Result<(), ScenarioError> {
    require(v.is_positive(), name, v, requirement)
}

fn below_one(name: &str, v: &BigRational) -> Result<(), ScenarioError> {
    require(
        v.is_positive() && *v < BigRational::one(),
        name,
        v,
        "must be in (0, 1)",
    )
}
