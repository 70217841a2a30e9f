//! Scenario files: a TOML description of a run (graph, initial states, protocol, attack,
//! horizon, seed), read exactly, checked against the paper's hypotheses, and the embedded
//! presets that reproduce sec:Numerical-Examples.
//!
//! ```toml
//! [graph]
//! edges = [[1,2],[2,3],[3,4],[4,5],[5,6],[6,1]]   # agents 1..n, undirected, connected
//! [initial]
//! x = [0.5, -0.2, 0.9, 0.1, -0.7, 0.3]
//! [protocol]
//! kind = "randomized"          # the default (Def:Communication); or "self-triggered" with
//!                              # retry = "Δ*" instead of delta (hold optional)
//! delta = "0.001"              # or one value per agent
//! hold_divisor = "1.01"        # Tⁱ = Δⁱ/1.01; or hold = one value / one per agent
//! epsilon = "0.02"
//! [attack]
//! kind = "periodic"            # none | schedule | periodic | random | aware | optimal
//!                              # | clairvoyant | pinpoint
//! rho = "0.8"
//! sigma = "100000"
//! kappa = "0.2"
//! # aware:   targets = [1, 3]   (optional, 1-based; default all agents = eq:wiser-h-tau-1)
//! # optimal: target = 1, cells = 64   (the solved window worst case against agent 1,
//! #          bounds::worst_case; only the target's Δ is used)
//! [run]
//! horizon = "30"
//! seed = 1
//! ```
//! Numbers may be strings (read exactly) or TOML numbers (read through their shortest decimal
//! form, so `0.1` is 1/10). Unknown keys, missing keys and wrong types are errors naming the key
//! path. Parameters that break a hypothesis of the paper (Tⁱ ≥ min(ε/(2dⁱ), Δⁱ), ρ ∉ (0, 1), a
//! schedule or periodic attack breaking Assumption 1) are refused with the [`ParamError`] text
//! unless the scenario is read with `allow_outside = true`; it is then marked
//! [`Scenario::outside_hypotheses`].
//!
//! The module: [`Scenario`] (validated, fields private; the builders `with_*` re-run every check
//! the reader runs), its per-agent lists ([`PerAgent`]: the values a `--graph` lays over the
//! agents, stored once), the reader of the TOML form (`toml`, `attack`), and the entry points
//! that run one replicate of a scenario ([`run`], [`run_f64`], [`run_exact`]).
mod attack;
mod per_agent;
pub mod precision;
mod report;
mod run;
mod toml;

pub use attack::{optimal_attack, DEFAULT_CELLS, MAX_RANDOM_INTERVALS};
pub use per_agent::PerAgent;
pub use run::{run, run_against, run_exact, run_f64, run_keeping_attack};

use crate::attack::schedule::ScheduleError;
use crate::attack::AttackSpec;
use crate::bounds::window::Window;
use crate::exact::rational_string;
use crate::graph::{Graph, GraphError};
use crate::params::{check_delta, check_epsilon, check_hold, ParamError};
use crate::protocol::{self_triggered_hold, ProtocolKind};
use num_rational::BigRational;
use num_traits::{Signed, ToPrimitive};
use std::path::{Path, PathBuf};

/// The embedded presets: (name, TOML text).
pub const PRESETS: &[(&str, &str)] = &[
    (
        "paper-deterministic",
        include_str!("../../presets/paper-deterministic.toml"),
    ),
    (
        "paper-deterministic-lowfreq",
        include_str!("../../presets/paper-deterministic-lowfreq.toml"),
    ),
    (
        "paper-aware",
        include_str!("../../presets/paper-aware.toml"),
    ),
    ("nonvacuous", include_str!("../../presets/nonvacuous.toml")),
    (
        "nonvacuous-aware",
        include_str!("../../presets/nonvacuous-aware.toml"),
    ),
    (
        "aware-gamma2",
        include_str!("../../presets/aware-gamma2.toml"),
    ),
    ("worst-case", include_str!("../../presets/worst-case.toml")),
];

/// The names of the embedded presets, in table order (the CLI's `--preset` values).
pub fn preset_names() -> impl Iterator<Item = &'static str> {
    PRESETS.iter().map(|(n, _)| *n)
}

/// The `--preset` help text, generated from [`PRESETS`].
pub fn preset_help() -> String {
    format!(
        "Embedded preset: {}",
        preset_names().collect::<Vec<_>>().join(", ")
    )
}

/// Why a scenario cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScenarioError {
    /// The text is not TOML (the parser's message gives the line).
    #[error("scenario is not valid TOML: {0}")]
    Toml(String),
    /// A file could not be read.
    #[error("cannot read {}: {message}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// A key is missing, unknown or of the wrong type.
    #[error("{path}: {message}")]
    Key {
        /// Key path, e.g. `protocol.delta[3]`.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A parameter that is not a number or that no run can use (Δ ≤ 0, κ < 0, …).
    #[error("{path}: {source}")]
    Param {
        /// Key path.
        path: String,
        /// The parameter error.
        source: ParamError,
    },
    /// A parameter outside the paper's hypotheses (accepted with `allow_outside`).
    #[error(
        "{path}: {source} (outside the paper's hypotheses; pass --allow-outside-hypotheses to \
         run it anyway)"
    )]
    Outside {
        /// Key path.
        path: String,
        /// The hypothesis it breaks.
        source: ParamError,
    },
    /// The graph is not undirected and connected on 1..n.
    #[error("graph.edges: {0}")]
    Graph(#[source] GraphError),
    /// The explicit attack intervals are malformed.
    #[error("{path}: {source}")]
    Schedule {
        /// Key path or file.
        path: String,
        /// What is wrong.
        source: ScheduleError,
    },
    /// No preset has that name.
    #[error(
        "unknown preset {}; the presets are {}",
        crate::exact::quote_input(.0),
        preset_names().collect::<Vec<_>>().join(", ")
    )]
    UnknownPreset(String),
}

/// A validated scenario, in exact numbers. Every constructor and builder checks the paper's
/// hypotheses (Theorem 1's hold, Assumption 1 for schedule and periodic attacks, ρ ∈ (0, 1), a
/// common Δ for the aware attack, …): a `Scenario` that exists is one the reader would accept.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    parts: Parts,
    allow_outside: bool,
    outside: Vec<String>,
    /// γⁱ, computed at the first [`Scenario::gammas`] (every replicate asks for them).
    gammas: Remembered<Vec<u64>>,
}

/// A value computed from a scenario's parts on first use and kept with it: a cache, so it is
/// not part of the scenario's identity (two scenarios are equal whether or not either has
/// computed it yet).
#[derive(Clone, Default)]
struct Remembered<T>(std::sync::OnceLock<T>);

impl<T> PartialEq for Remembered<T> {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

impl<T> std::fmt::Debug for Remembered<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Remembered")
    }
}

/// The parts of a scenario before validation (what the reader produces).
#[derive(Debug, Clone, PartialEq)]
struct Parts {
    name: String,
    graph: Graph,
    edges: Vec<(usize, usize)>,
    x0: PerAgent,
    protocol: ProtocolKind,
    deltas: PerAgent,
    holds: PerAgent,
    epsilon: BigRational,
    attack: AttackSpec,
    horizon: BigRational,
    seed: u64,
    schedule_source: String,
}

impl Scenario {
    /// Parse a scenario from TOML text. `base` is the directory that relative paths (a schedule
    /// CSV file) are read from.
    ///
    /// # Errors
    /// [`ScenarioError`] naming the key path (and the line for TOML syntax errors).
    pub fn parse(
        text: &str,
        base: Option<&Path>,
        allow_outside: bool,
    ) -> Result<Self, ScenarioError> {
        let parts = toml::read(text, base)?;
        Self::validate(parts, allow_outside)
    }

    /// Read a scenario file.
    ///
    /// # Errors
    /// [`ScenarioError`].
    pub fn from_file(path: &Path, allow_outside: bool) -> Result<Self, ScenarioError> {
        let text = std::fs::read_to_string(path).map_err(|e| ScenarioError::Io {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        let mut s = Self::parse(&text, path.parent(), allow_outside)?;
        if s.parts.name.is_empty() {
            s.parts.name = path.display().to_string();
        }
        Ok(s)
    }

    /// An embedded preset.
    ///
    /// # Errors
    /// [`ScenarioError::UnknownPreset`].
    pub fn preset(name: &str, allow_outside: bool) -> Result<Self, ScenarioError> {
        let (_, text) = PRESETS
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| ScenarioError::UnknownPreset(name.to_string()))?;
        let mut s = Self::parse(text, None, allow_outside)?;
        s.parts.name = name.to_string();
        Ok(s)
    }

    /// The checks of the paper's hypotheses on a whole scenario: the one place they live (the
    /// reader and every builder end here).
    fn validate(p: Parts, allow_outside: bool) -> Result<Self, ScenarioError> {
        let mut c = Checker {
            allow_outside,
            outside: Vec::new(),
        };
        let n = p.graph.n();
        if p.x0.len() != n {
            return Err(key_err(
                "initial.x",
                format!("expected {n} values (one per agent), found {}", p.x0.len()),
            ));
        }
        let self_triggered = p.protocol == ProtocolKind::SelfTriggered;
        let delta_key = if self_triggered { "retry" } else { "delta" };
        for list in [&p.deltas, &p.holds] {
            if list.len() != n {
                return Err(key_err(
                    &format!("protocol.{delta_key}"),
                    format!("expected {n} values (one per agent), found {}", list.len()),
                ));
            }
        }
        // Per-agent lists repeat few values (a `--graph` lays them over 10⁶ agents): a value
        // (or a (T, Δ, d) triple) that passed is not checked again; a failing one is checked
        // for every agent, so messages and the outside-hypothesis list name each agent.
        // Δⁱ and xⁱ(0) alone: over the stored values, which are entries 0..m in order (and every
        // later entry repeats one), so the first failing value is the first failing agent.
        let mut passed = Seen::default();
        for (i, d) in p.deltas.values().iter().enumerate() {
            if passed.contains(&d) {
                continue;
            }
            let name = if n == 1 {
                delta_key.to_string()
            } else {
                format!("{delta_key}[{}]", i + 1)
            };
            Checker::hard(&format!("protocol.{delta_key}"), check_delta(&name, d))?;
            passed.insert(d);
        }
        Checker::hard("protocol.epsilon", check_epsilon("epsilon", &p.epsilon))?;
        let mut holds_passed = Seen::default();
        for (i, t) in p.holds.iter().enumerate() {
            let key = (t, &p.deltas[i], p.graph.degree(i));
            if holds_passed.contains(&key) {
                continue;
            }
            let name = format!("T[{}]", i + 1);
            let r = check_hold(&name, t, &p.epsilon, p.graph.degree(i), &p.deltas[i]);
            if r.is_ok() {
                holds_passed.insert(key);
            }
            if !t.is_positive() {
                Checker::hard("protocol.hold", r.clone())?;
            }
            if !self_triggered {
                c.hypothesis("protocol.hold", r)?;
            }
        }
        let mut states_passed = Seen::default();
        for (i, x) in p.x0.values().iter().enumerate() {
            if states_passed.contains(&x) {
                continue;
            }
            check_state_range(&format!("initial.x[{}]", i + 1), x)?;
            states_passed.insert(x);
        }
        if !p.horizon.is_positive() {
            return Err(ScenarioError::Param {
                path: "run.horizon".into(),
                source: ParamError::Hypothesis {
                    name: "horizon".into(),
                    value: rational_string(&p.horizon),
                    requirement: "must be > 0".into(),
                },
            });
        }
        toml::check_f64_range("run.horizon", "horizon", &p.horizon)?;
        attack::check(&p.attack, &p.deltas, &p.schedule_source, &p.horizon, &mut c)?;
        Ok(Self {
            parts: p,
            allow_outside,
            outside: c.outside,
            gammas: Remembered::default(),
        })
    }

    fn rebuilt(&self, edit: impl FnOnce(&mut Parts)) -> Result<Self, ScenarioError> {
        let mut p = self.parts.clone();
        edit(&mut p);
        Self::validate(p, self.allow_outside)
    }

    /// The same scenario under another attacker, checked again (Assumption 1, ρ ∈ (0, 1), a
    /// common Δ for `aware`).
    ///
    /// # Errors
    /// [`ScenarioError`] as the reader would give for that attack.
    pub fn with_attack(&self, attack: AttackSpec) -> Result<Self, ScenarioError> {
        self.rebuilt(|p| {
            p.attack = attack;
            p.schedule_source = "attack.intervals".into();
        })
    }

    /// The same scenario with holds Tⁱ (one per agent), checked against Theorem 1.
    ///
    /// # Errors
    /// [`ScenarioError`] when a hold breaks 0 < Tⁱ < min(ε/(2dⁱ), Δⁱ).
    pub fn with_holds(&self, holds: Vec<BigRational>) -> Result<Self, ScenarioError> {
        self.rebuilt(|p| p.holds = holds.into())
    }

    /// The same graph, x(0), ε and attack with another protocol: slot lengths (randomized) or
    /// retry intervals Δ* (self-triggered), one per agent. The self-triggered protocol gets the
    /// holds a scenario file without `hold` gets, ε/(4dⁱ); the randomized one keeps its holds.
    ///
    /// # Errors
    /// [`ScenarioError`] as the reader would give.
    pub fn with_protocol(
        &self,
        protocol: ProtocolKind,
        deltas: Vec<BigRational>,
    ) -> Result<Self, ScenarioError> {
        self.rebuilt(|p| {
            if protocol == ProtocolKind::SelfTriggered {
                p.holds = PerAgent::new(
                    (0..p.graph.n())
                        .map(|i| self_triggered_hold(&p.epsilon, p.graph.degree(i)))
                        .collect(),
                );
            }
            p.protocol = protocol;
            p.deltas = deltas.into();
        })
    }

    /// The same scenario on another topology (the command line's `--graph`). The per-agent
    /// lists of the scenario, of length n₀, are laid over the N agents of `graph` cyclically:
    ///
    /// ```text
    /// xⁱ(0) = x0[i mod n₀],   Δⁱ = Δ[i mod n₀],   Tⁱ = T[i mod n₀]     (i 0-based)
    /// self-triggered:  Tⁱ = ε/(4dⁱ) with the new degrees dⁱ
    /// ```
    /// Every hypothesis is then checked again with the new degrees (Tⁱ < min(ε/(2dⁱ), Δⁱ), the
    /// attack's agents 1..N, …).
    ///
    /// # Errors
    /// [`ScenarioError`] as the reader would give for that graph and those lists.
    pub fn with_graph(&self, graph: Graph) -> Result<Self, ScenarioError> {
        self.rebuilt(|p| {
            let n = graph.n();
            // In their short form: the lists' own values, not N copies ([`PerAgent`]).
            p.x0 = p.x0.cycled(n);
            p.deltas = p.deltas.cycled(n);
            p.holds = if p.protocol == ProtocolKind::SelfTriggered {
                PerAgent::new(
                    (0..n)
                        .map(|i| self_triggered_hold(&p.epsilon, graph.degree(i)))
                        .collect(),
                )
            } else {
                p.holds.cycled(n)
            };
            p.edges = graph
                .edges()
                .iter()
                .map(|&(a, b)| (a as usize + 1, b as usize + 1))
                .collect();
            p.graph = graph;
        })
    }

    /// The same scenario with another horizon (> 0).
    ///
    /// # Errors
    /// [`ScenarioError::Param`] when the horizon is not positive.
    pub fn with_horizon(&self, horizon: BigRational) -> Result<Self, ScenarioError> {
        self.rebuilt(|p| p.horizon = horizon)
    }

    /// The same scenario under another name (for reports).
    pub fn with_name(mut self, name: impl Into<String>) -> Self {
        self.parts.name = name.into();
        self
    }

    /// Whether some hypothesis of the paper is broken.
    pub fn outside_hypotheses(&self) -> bool {
        !self.outside.is_empty()
    }

    /// The hypotheses broken (accepted because the scenario was read with `allow_outside`).
    pub fn outside(&self) -> &[String] {
        &self.outside
    }

    /// A name (the preset's name, or the file's `name` key).
    pub fn name(&self) -> &str {
        &self.parts.name
    }

    /// The topology.
    pub fn graph(&self) -> &Graph {
        &self.parts.graph
    }

    /// The edges as written (1-based).
    pub fn edges(&self) -> &[(usize, usize)] {
        &self.parts.edges
    }

    /// x(0), one per agent.
    pub fn x0(&self) -> &PerAgent {
        &self.parts.x0
    }

    /// The protocol.
    pub fn protocol(&self) -> ProtocolKind {
        self.parts.protocol
    }

    /// Δⁱ, one per agent (the retry intervals Δ* for the self-triggered protocol).
    pub fn deltas(&self) -> &PerAgent {
        &self.parts.deltas
    }

    /// Tⁱ, one per agent.
    pub fn holds(&self) -> &PerAgent {
        &self.parts.holds
    }

    /// ε.
    pub fn epsilon(&self) -> &BigRational {
        &self.parts.epsilon
    }

    /// The attacker.
    pub fn attack(&self) -> &AttackSpec {
        &self.parts.attack
    }

    /// The horizon of a run.
    pub fn horizon(&self) -> &BigRational {
        &self.parts.horizon
    }

    /// The default seed.
    pub fn seed(&self) -> u64 {
        self.parts.seed
    }

    /// n.
    pub fn n(&self) -> usize {
        self.parts.graph.n()
    }

    /// The common Δ when all agents share it.
    pub fn common_delta(&self) -> Option<&BigRational> {
        // Every stored value is an entry (and every entry a stored value).
        let values = self.parts.deltas.values();
        let d = values.first()?;
        values.iter().all(|x| x == d).then_some(d)
    }

    /// Σᵢ horizon/Δⁱ: the expected number of transmission attempts of one run over the whole
    /// horizon (an estimate of the events a trace records; `inf` when it overflows f64).
    pub fn expected_attempts(&self) -> f64 {
        let h = approx(&self.parts.horizon);
        self.parts.deltas.iter().map(|d| h / approx(d)).sum()
    }

    /// Σᵢ horizon/(γⁱΔⁱ): the Δ̂ⁱ-windows one run records with `record_windows`.
    pub fn expected_windows(&self) -> f64 {
        let h = approx(&self.parts.horizon);
        self.parts
            .deltas
            .iter()
            .zip(self.gammas())
            .map(|(d, g)| h / (approx(d) * g as f64))
            .sum()
    }

    /// γⁱ (eq:gamma-def, from [`Window`]); 1 when the attack has no (κ, ρ) with ρ ∈ (0, 1).
    pub fn gammas(&self) -> Vec<u64> {
        self.gammas.0.get_or_init(|| self.compute_gammas()).clone()
    }

    /// [`Self::gammas`], computed.
    fn compute_gammas(&self) -> Vec<u64> {
        // Computed once per stored value of the list, and once per recent distinct one among
        // those (exact rationals; a file's list of 6 or of 10⁶ agents repeats a few values),
        // then laid over the agents.
        let mut known: Vec<(&BigRational, u64)> = Vec::new();
        let per_value: Vec<u64> = self
            .parts
            .deltas
            .values()
            .iter()
            .map(|d| {
                if let Some((_, g)) = known.iter().find(|(k, _)| k.same(&d)) {
                    return *g;
                }
                let g = match self.parts.attack.bound() {
                    Some(b) if b.within_assumption1() => {
                        Window::new(b, d).gamma_u64().unwrap_or(u64::MAX)
                    }
                    _ => 1,
                };
                if known.len() == Seen::<&BigRational>::CAP {
                    known.remove(0);
                }
                known.push((d, g));
                g
            })
            .collect();
        self.parts.deltas.lay(&per_value).copied().collect()
    }
}

/// The last few distinct values that passed a per-agent check: per-agent lists repeat a few
/// values over many agents (`--graph` lays them over 10⁶), and an equality test is far cheaper
/// than the check (or a hash of a rational).
pub(crate) struct Seen<K> {
    recent: Vec<K>,
    /// Where the next search starts: after the last hit, since a list laid cyclically over the
    /// agents asks for the values in the order they were remembered (one comparison per agent
    /// instead of up to [`Seen::CAP`]).
    next: usize,
}

impl<K> Default for Seen<K> {
    fn default() -> Self {
        Self {
            recent: Vec::new(),
            next: 0,
        }
    }
}

/// Identity of representation ([`crate::exact::same_repr`]): a miss only costs a recheck.
pub(crate) trait Same {
    fn same(&self, other: &Self) -> bool;
}

impl Same for &BigRational {
    fn same(&self, other: &Self) -> bool {
        // One stored value laid over many agents is one object: the same address is the same
        // representation, without reading it.
        std::ptr::eq(*self, *other) || crate::exact::same_repr(self, other)
    }
}

impl Same for (&BigRational, &BigRational, usize) {
    fn same(&self, other: &Self) -> bool {
        self.2 == other.2 && self.0.same(&other.0) && self.1.same(&other.1)
    }
}

impl<K: Same> Seen<K> {
    /// How many distinct values are remembered.
    pub(crate) const CAP: usize = 16;

    pub(crate) fn contains(&mut self, k: &K) -> bool {
        let len = self.recent.len();
        let start = if self.next < len { self.next } else { 0 };
        let hit = (start..len)
            .chain(0..start)
            .find(|&j| self.recent[j].same(k));
        if let Some(j) = hit {
            self.next = j + 1;
        }
        hit.is_some()
    }

    pub(crate) fn insert(&mut self, k: K) {
        if self.recent.len() == Self::CAP {
            self.recent.remove(0);
        }
        self.recent.push(k);
    }
}

/// Collects the hypotheses a scenario breaks, or refuses them.
struct Checker {
    allow_outside: bool,
    outside: Vec<String>,
}

impl Checker {
    /// A hard check: always refused.
    fn hard(path: &str, r: Result<(), ParamError>) -> Result<(), ScenarioError> {
        r.map_err(|source| ScenarioError::Param {
            path: path.to_string(),
            source,
        })
    }

    /// A hypothesis of the paper: refused unless outside runs are allowed.
    fn hypothesis(&mut self, path: &str, r: Result<(), ParamError>) -> Result<(), ScenarioError> {
        if let Err(source) = r {
            if !self.allow_outside {
                return Err(ScenarioError::Outside {
                    path: path.to_string(),
                    source,
                });
            }
            self.outside.push(format!("{path}: {source}"));
        }
        Ok(())
    }
}

/// Largest |xⁱ(0)|: V(x) = ½ Σ (xⁱ − xʲ)² must stay finite in the `f64` simulator (else the
/// Lyapunov monitors would silently read `inf`).
pub const MAX_STATE_LOG10: u32 = 100;

fn check_state_range(path: &str, x: &BigRational) -> Result<(), ScenarioError> {
    let big = BigRational::from_integer(num_bigint::BigInt::from(10u32).pow(MAX_STATE_LOG10));
    if x.abs() > big {
        return Err(ScenarioError::Param {
            path: path.to_string(),
            source: ParamError::Hypothesis {
                name: "x".into(),
                value: crate::params::short_rational(x),
                requirement: format!(
                    "is too large: |xⁱ(0)| ≤ 1e{MAX_STATE_LOG10} keeps V(x) = ½ Σ (xⁱ − xʲ)² \
                     finite in the f64 simulator"
                ),
            },
        });
    }
    Ok(())
}

fn key_err(path: &str, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Key {
        path: path.to_string(),
        message: message.into(),
    }
}

/// The numbers of a scenario as `f64`, for reports: `Ratio`'s own `to_f64`, whose first case
/// (numerator and denominator in ±2⁵³, so exact as `f64`, and one division) is taken here
/// without its clones of both integers into `i128` (10⁶ agents' Δⁱ are converted per run).
pub fn approx(r: &BigRational) -> f64 {
    const EXACT: i64 = 1 << f64::MANTISSA_DIGITS;
    if let (Some(n), Some(d)) = (r.numer().to_i64(), r.denom().to_i64()) {
        if (-EXACT..=EXACT).contains(&n) && (1..=EXACT).contains(&d) {
            return n as f64 / d as f64;
        }
    }
    r.to_f64()
        .unwrap_or_else(|| crate::exact::scalar::ratio_to_f64(r))
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;

    /// `approx` is `Ratio::to_f64` (with `ratio_to_f64` where that has none), bit for bit: at
    /// ±2⁵³ and one past, i64's ends, past 64 bits, zero, and a spread of others over
    /// denominators of the same kinds.
    #[test]
    fn approx_is_the_ratio_conversion() {
        use num_bigint::BigInt;
        let e = 1i128 << 53;
        let mut nums: Vec<i128> = vec![0, 1, -1, e, e + 1, -e, -e - 1, i64::MAX as i128];
        nums.extend([i64::MIN as i128, 1 << 64, -(1 << 80), 3 << 52]);
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..300 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            nums.push((x as i64 >> (x % 64)) as i128);
        }
        for p in &nums {
            for q in [1i128, 7, 1000, e - 1, e, e + 1, 1 << 64] {
                let r = BigRational::new(BigInt::from(*p), BigInt::from(q));
                let want = r
                    .to_f64()
                    .unwrap_or_else(|| crate::exact::scalar::ratio_to_f64(&r));
                assert_eq!(approx(&r).to_bits(), want.to_bits(), "{r}");
            }
        }
    }

    /// `Seen` answers membership in its last `CAP` distinct values, wherever its search starts:
    /// cyclic lists (the `--graph` case), lists longer than `CAP` (evictions) and random ones,
    /// against a plain search of the same values.
    #[test]
    fn seen_is_membership_in_the_recent_values() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let values: Vec<BigRational> = (0..40)
            .map(|k| BigRational::from_integer(k.into()))
            .collect();
        let patterns: Vec<Vec<usize>> = vec![
            (0..600).map(|i| i % 6).collect(),
            (0..600).map(|i| i % 16).collect(),
            (0..600).map(|i| i % 17).collect(),
            (0..600).map(|i| (i * 7) % 23).collect(),
            (0..600).map(|_| rng.random_range(0..40)).collect(),
        ];
        for pattern in patterns {
            let mut seen = Seen::<&BigRational>::default();
            let mut plain: Vec<&BigRational> = Vec::new();
            for &k in &pattern {
                let v = &values[k];
                let expected = plain.contains(&v);
                assert_eq!(seen.contains(&v), expected, "{pattern:?} at {k}");
                if !expected {
                    seen.insert(v);
                    if plain.len() == Seen::<&BigRational>::CAP {
                        plain.remove(0);
                    }
                    plain.push(v);
                }
            }
        }
    }

    const BASE: &str = r#"
[graph]
edges = [[1,2],[2,3]]
[initial]
x = [0.5, 0, "-1/2"]
[protocol]
delta = "0.001"
hold_divisor = "1.01"
epsilon = 0.02
[attack]
kind = "none"
[run]
horizon = 1
seed = 3
"#;

    /// γⁱ = min{k : kΔⁱ > κ/(1 − ρ)} (eq:gamma-def) by hand: κ/(1 − ρ) = 0.2/0.2 = 1 and
    /// Δ = 1/1000 give k > 1000, so γ = 1001; κ = 0.1 gives k > 500, γ = 501. The remembered
    /// values are the computed ones, a scenario rebuilt with another attack computes its own,
    /// a clone keeps its original's, and the cache is not part of a scenario's identity.
    #[test]
    fn remembered_gammas_are_the_computed_ones() {
        let s = Scenario::preset("paper-aware", false).unwrap();
        let fresh = s.clone();
        assert_eq!(s.gammas(), vec![1001; 6]);
        assert_eq!(s.gammas(), s.compute_gammas());
        assert_eq!(
            s, fresh,
            "a computed cache does not make two scenarios differ"
        );
        let bound = crate::params::DurationBound::new(
            BigRational::new(1.into(), 10.into()),
            BigRational::new(4.into(), 5.into()),
        )
        .unwrap();
        let t = s
            .with_attack(AttackSpec::Aware {
                bound,
                targets: None,
            })
            .unwrap();
        assert_eq!(t.gammas(), vec![501; 6]);
        assert_eq!(s.clone().gammas(), vec![1001; 6]);
        assert_eq!(fresh.gammas(), vec![1001; 6]);
    }

    #[test]
    fn reads_numbers_exactly() {
        let s = Scenario::parse(BASE, None, false).unwrap();
        assert_eq!(s.x0()[0], BigRational::new(1.into(), 2.into()));
        assert_eq!(s.x0()[2], BigRational::new((-1).into(), 2.into()));
        assert_eq!(*s.epsilon(), BigRational::new(1.into(), 50.into()));
        assert_eq!(s.holds()[0], BigRational::new(1.into(), 1010.into()));
        assert_eq!(s.seed(), 3);
        assert!(!s.outside_hypotheses());
    }

    #[test]
    fn key_errors_name_the_path() {
        let e = Scenario::parse(
            &BASE.replace("seed = 3", "seed = 3\ncolour = 1"),
            None,
            false,
        )
        .unwrap_err();
        assert_eq!(e.to_string(), "run.colour: unknown key");
        let e = Scenario::parse(&BASE.replace("epsilon = 0.02", ""), None, false).unwrap_err();
        assert_eq!(e.to_string(), "protocol.epsilon: missing key");
        let e = Scenario::parse(
            &BASE.replace("epsilon = 0.02", "epsilon = true"),
            None,
            false,
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .starts_with("protocol.epsilon: expected a number"),
            "{e}"
        );
        let e = Scenario::parse("[graph\n", None, false).unwrap_err();
        assert!(e.to_string().contains("line 1"), "{e}");
    }

    #[test]
    fn hold_outside_theorem1_is_refused_with_the_param_text() {
        let text = BASE.replace("hold_divisor = \"1.01\"", "hold = \"0.0015\"");
        let e = Scenario::parse(&text, None, false).unwrap_err();
        assert!(
            e.to_string()
                .contains("T[1] = 3/2000 must satisfy 0 < T < min(ε/(2d), Δ)"),
            "{e}"
        );
        let s = Scenario::parse(&text, None, true).unwrap();
        assert!(s.outside_hypotheses());
    }

    #[test]
    fn errors_return_their_source() {
        use std::error::Error;
        let text = BASE.replace("hold_divisor = \"1.01\"", "hold = \"0.0015\"");
        let e = Scenario::parse(&text, None, false).unwrap_err();
        let src = e.source().expect("the ParamError behind it");
        assert!(src.to_string().starts_with("T[1] = 3/2000"), "{src}");
        let e = Scenario::parse(
            &BASE.replace("epsilon = 0.02", "epsilon = \"x\""),
            None,
            false,
        )
        .unwrap_err();
        let param = e.source().expect("ParamError");
        assert!(
            param.source().is_some(),
            "the number's parse error: {param}"
        );
    }

    #[test]
    fn float_resolution_guard_fires_on_extreme_periodic_attacks() {
        use crate::attack::AttackSpec;
        use crate::params::DurationBound;
        let r = |p: i64, q: i64| BigRational::new(p.into(), q.into());
        let s = Scenario::preset("nonvacuous", false).unwrap();
        assert_eq!(s.float_unresolved(), None);
        for p in PRESETS {
            let s = Scenario::preset(p.0, false).unwrap();
            assert_eq!(s.float_unresolved(), None, "{}", p.0);
        }
        // σ = 10^15 with H = 30: H·σ·2^-40 ≈ 2.7·10^4 ≫ min(ρ, 1 − ρ); σ = 10^5 is fine.
        let bound = DurationBound::new(r(1, 1), r(1, 2)).unwrap();
        for (sigma, resolved) in [(1_000_000_000_000_000i64, false), (100_000, true)] {
            let s = s
                .with_attack(AttackSpec::Periodic {
                    bound: bound.clone(),
                    sigma: r(sigma, 1),
                })
                .unwrap();
            assert_eq!(s.float_unresolved().is_none(), resolved, "σ = {sigma}");
        }
    }

    #[test]
    fn presets_parse() {
        for (name, _) in PRESETS {
            let s = Scenario::preset(name, false).unwrap();
            assert_eq!(s.n(), 6, "{name}");
        }
        assert!(Scenario::preset("nope", false).is_err());
    }
}
