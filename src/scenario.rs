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
//! kind = "periodic"            # none | schedule | periodic | random | aware | clairvoyant | pinpoint
//! rho = "0.8"
//! sigma = "100000"
//! kappa = "0.2"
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
use crate::attack::periodic::Periodic;
use crate::attack::schedule::{check_intervals, parse_csv, ScheduleError};
use crate::attack::{first_budget_violation, AttackSpec};
use crate::exact::rational_string;
use crate::graph::{Graph, GraphError};
use crate::params::{
    check_delta, check_epsilon, check_hold, check_kappa, check_rho, parse_param, DurationBound,
    ParamError,
};
use crate::protocol::ProtocolKind;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::collections::BTreeMap;
use std::fmt;
use std::path::{Path, PathBuf};
use toml::Value;

/// The embedded presets: (name, TOML text).
pub const PRESETS: &[(&str, &str)] = &[
    (
        "paper-deterministic",
        include_str!("../presets/paper-deterministic.toml"),
    ),
    (
        "paper-deterministic-lowfreq",
        include_str!("../presets/paper-deterministic-lowfreq.toml"),
    ),
    ("paper-aware", include_str!("../presets/paper-aware.toml")),
    ("nonvacuous", include_str!("../presets/nonvacuous.toml")),
    (
        "nonvacuous-aware",
        include_str!("../presets/nonvacuous-aware.toml"),
    ),
    ("aware-gamma2", include_str!("../presets/aware-gamma2.toml")),
];

/// Why a scenario cannot be used.
#[derive(Debug, Clone, PartialEq)]
pub enum ScenarioError {
    /// The text is not TOML (the parser's message gives the line).
    Toml(String),
    /// A file could not be read.
    Io {
        /// The file.
        path: PathBuf,
        /// The system's message.
        message: String,
    },
    /// A key is missing, unknown or of the wrong type.
    Key {
        /// Key path, e.g. `protocol.delta[3]`.
        path: String,
        /// What is wrong.
        message: String,
    },
    /// A parameter that is not a number or that no run can use (Δ ≤ 0, κ < 0, …).
    Param {
        /// Key path.
        path: String,
        /// The parameter error.
        source: ParamError,
    },
    /// A parameter outside the paper's hypotheses (accepted with `allow_outside`).
    Outside {
        /// Key path.
        path: String,
        /// The hypothesis it breaks.
        source: ParamError,
    },
    /// The graph is not undirected and connected on 1..n.
    Graph(GraphError),
    /// The explicit attack intervals are malformed.
    Schedule {
        /// Key path or file.
        path: String,
        /// What is wrong.
        source: ScheduleError,
    },
    /// No preset has that name.
    UnknownPreset(String),
}

impl fmt::Display for ScenarioError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Toml(m) => write!(f, "scenario is not valid TOML: {m}"),
            Self::Io { path, message } => write!(f, "cannot read {}: {message}", path.display()),
            Self::Key { path, message } => write!(f, "{path}: {message}"),
            Self::Param { path, source } => write!(f, "{path}: {source}"),
            Self::Outside { path, source } => write!(
                f,
                "{path}: {source} (outside the paper's hypotheses; pass \
                 --allow-outside-hypotheses to run it anyway)"
            ),
            Self::Graph(e) => write!(f, "graph.edges: {e}"),
            Self::Schedule { path, source } => write!(f, "{path}: {source}"),
            Self::UnknownPreset(name) => write!(
                f,
                "unknown preset {name:?}; the presets are {}",
                PRESETS
                    .iter()
                    .map(|(n, _)| *n)
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
        }
    }
}

impl std::error::Error for ScenarioError {}

/// A validated scenario, in exact numbers.
#[derive(Debug, Clone, PartialEq)]
pub struct Scenario {
    /// A name (the preset's name, or the file's `name` key).
    pub name: String,
    /// The topology.
    pub graph: Graph,
    /// The edges as written (1-based).
    pub edges: Vec<(usize, usize)>,
    /// x(0).
    pub x0: Vec<BigRational>,
    /// The protocol.
    pub protocol: ProtocolKind,
    /// Δⁱ, one per agent.
    pub deltas: Vec<BigRational>,
    /// Tⁱ, one per agent.
    pub holds: Vec<BigRational>,
    /// ε.
    pub epsilon: BigRational,
    /// The attacker.
    pub attack: AttackSpec,
    /// The horizon of a run.
    pub horizon: BigRational,
    /// The default seed.
    pub seed: u64,
    /// The hypotheses broken (accepted because the scenario was read with `allow_outside`).
    pub outside: Vec<String>,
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
        let table: toml::Table = text
            .parse()
            .map_err(|e: toml::de::Error| ScenarioError::Toml(e.to_string().trim().to_string()))?;
        let mut r = Reader {
            allow_outside,
            outside: Vec::new(),
            base: base.map(Path::to_path_buf),
        };
        r.scenario(table)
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
        if s.name.is_empty() {
            s.name = path.display().to_string();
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
        s.name = name.to_string();
        Ok(s)
    }

    /// Whether some hypothesis of the paper is broken.
    pub fn outside_hypotheses(&self) -> bool {
        !self.outside.is_empty()
    }

    /// n.
    pub fn n(&self) -> usize {
        self.graph.n()
    }

    /// The common Δ when all agents share it.
    pub fn common_delta(&self) -> Option<&BigRational> {
        let d = &self.deltas[0];
        self.deltas.iter().all(|x| x == d).then_some(d)
    }

    /// γⁱ (eq:gamma-def), exactly; 1 when the attack has no (κ, ρ) with ρ ∈ (0, 1).
    pub fn gammas(&self) -> Vec<u64> {
        self.deltas
            .iter()
            .map(|d| match self.attack.bound() {
                Some(b) => crate::sim::gamma(b.kappa(), b.rho(), d),
                None => 1,
            })
            .collect()
    }
}

/// The TOML form of a number: its shortest decimal representation.
fn value_text(v: &Value) -> Option<String> {
    match v {
        Value::String(s) => Some(s.clone()),
        Value::Integer(i) => Some(i.to_string()),
        Value::Float(f) if f.is_finite() => Some(format!("{f}")),
        _ => None,
    }
}

fn type_name(v: &Value) -> &'static str {
    match v {
        Value::String(_) => "a string",
        Value::Integer(_) => "an integer",
        Value::Float(_) => "a float",
        Value::Boolean(_) => "a boolean",
        Value::Datetime(_) => "a date",
        Value::Array(_) => "an array",
        Value::Table(_) => "a table",
    }
}

fn key_err(path: &str, message: impl Into<String>) -> ScenarioError {
    ScenarioError::Key {
        path: path.to_string(),
        message: message.into(),
    }
}

/// A table being read: removes keys as they are used so that leftovers are unknown keys.
struct Section {
    path: String,
    map: BTreeMap<String, Value>,
}

impl Section {
    fn new(path: &str, table: toml::Table) -> Self {
        Self {
            path: path.to_string(),
            map: table.into_iter().collect(),
        }
    }

    fn key(&self, k: &str) -> String {
        if self.path.is_empty() {
            k.to_string()
        } else {
            format!("{}.{k}", self.path)
        }
    }

    fn take(&mut self, k: &str) -> Option<Value> {
        self.map.remove(k)
    }

    fn require(&mut self, k: &str) -> Result<Value, ScenarioError> {
        self.take(k)
            .ok_or_else(|| key_err(&self.key(k), "missing key"))
    }

    fn table(&mut self, k: &str) -> Result<Section, ScenarioError> {
        match self.require(k)? {
            Value::Table(t) => Ok(Section::new(&self.key(k), t)),
            other => Err(key_err(
                &self.key(k),
                format!("expected a table, found {}", type_name(&other)),
            )),
        }
    }

    fn string(&mut self, k: &str) -> Result<Option<String>, ScenarioError> {
        match self.take(k) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(other) => Err(key_err(
                &self.key(k),
                format!("expected a string, found {}", type_name(&other)),
            )),
        }
    }

    fn finish(self) -> Result<(), ScenarioError> {
        if let Some(k) = self.map.keys().next() {
            let known = "";
            return Err(key_err(&self.key(k), format!("unknown key{known}")));
        }
        Ok(())
    }
}

fn number(path: &str, name: &str, v: &Value) -> Result<BigRational, ScenarioError> {
    let text = value_text(v).ok_or_else(|| {
        key_err(
            path,
            format!(
                "expected a number (or a string holding one), found {}",
                type_name(v)
            ),
        )
    })?;
    parse_param(name, &text).map_err(|source| ScenarioError::Param {
        path: path.to_string(),
        source,
    })
}

fn number_list(path: &str, name: &str, v: &Value) -> Result<Vec<BigRational>, ScenarioError> {
    match v {
        Value::Array(items) => items
            .iter()
            .enumerate()
            .map(|(k, x)| {
                number(
                    &format!("{path}[{}]", k + 1),
                    &format!("{name}[{}]", k + 1),
                    x,
                )
            })
            .collect(),
        other => Ok(vec![number(path, name, other)?]),
    }
}

struct Reader {
    allow_outside: bool,
    outside: Vec<String>,
    base: Option<PathBuf>,
}

impl Reader {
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

    fn scenario(&mut self, table: toml::Table) -> Result<Scenario, ScenarioError> {
        let mut top = Section::new("", table);
        let name = top.string("name")?.unwrap_or_default();
        let _ = top.string("description")?;
        let graph_sec = top.table("graph")?;
        let (graph, edges) = self.graph(graph_sec)?;
        let n = graph.n();
        let mut initial = top.table("initial")?;
        let xv = initial.require("x")?;
        let x0 = match &xv {
            Value::Array(_) => number_list("initial.x", "x", &xv)?,
            other => {
                return Err(key_err(
                    "initial.x",
                    format!(
                        "expected an array of {n} numbers, found {}",
                        type_name(other)
                    ),
                ))
            }
        };
        if x0.len() != n {
            return Err(key_err(
                "initial.x",
                format!("expected {n} values (one per agent), found {}", x0.len()),
            ));
        }
        initial.finish()?;
        let mut proto = top.table("protocol")?;
        let protocol = match proto.string("kind")?.as_deref() {
            None | Some("randomized") => ProtocolKind::Randomized,
            Some("self-triggered") => ProtocolKind::SelfTriggered,
            Some(other) => {
                return Err(key_err(
                    "protocol.kind",
                    format!(
                        "unknown protocol {other:?} (known: \"randomized\", \"self-triggered\")"
                    ),
                ))
            }
        };
        // The self-triggered baseline has no slots: its retry interval Δ* takes their place.
        let self_triggered = protocol == ProtocolKind::SelfTriggered;
        let delta_key = if self_triggered { "retry" } else { "delta" };
        let deltas = self.per_agent(&mut proto, delta_key, delta_key, n)?;
        for (i, d) in deltas.iter().enumerate() {
            Self::hard(
                &format!("protocol.{delta_key}"),
                check_delta(&agent_name(delta_key, i, n, &deltas), d),
            )?;
        }
        let epsilon = number("protocol.epsilon", "epsilon", &proto.require("epsilon")?)?;
        Self::hard("protocol.epsilon", check_epsilon("epsilon", &epsilon))?;
        let holds = match (proto.take("hold"), proto.take("hold_divisor")) {
            (Some(_), Some(_)) => {
                return Err(key_err(
                    "protocol.hold_divisor",
                    "give either hold or hold_divisor, not both",
                ))
            }
            // Self-triggered: the input is held until the next attempt, at least ε/(4dⁱ) after
            // a success; Tⁱ = ε/(4dⁱ) is only what the monitors read.
            (None, None) if self_triggered => (0..n)
                .map(|i| &epsilon / BigRational::from_integer((4 * graph.degree(i)).into()))
                .collect(),
            (None, None) => return Err(key_err("protocol.hold", "missing key (or hold_divisor)")),
            (Some(v), None) => {
                let list = number_list("protocol.hold", "T", &v)?;
                expand("protocol.hold", list, n)?
            }
            (None, Some(v)) => {
                let div = number("protocol.hold_divisor", "hold_divisor", &v)?;
                if !div.is_positive() {
                    return Err(ScenarioError::Param {
                        path: "protocol.hold_divisor".into(),
                        source: ParamError::Hypothesis {
                            name: "hold_divisor".into(),
                            value: rational_string(&div),
                            requirement: "must be > 0".into(),
                        },
                    });
                }
                deltas.iter().map(|d| d / &div).collect()
            }
        };
        for (i, t) in holds.iter().enumerate() {
            let name = format!("T[{}]", i + 1);
            if !t.is_positive() {
                Self::hard(
                    "protocol.hold",
                    check_hold(&name, t, &epsilon, graph.degree(i), &deltas[i]),
                )?;
            }
            if !self_triggered {
                let r = check_hold(&name, t, &epsilon, graph.degree(i), &deltas[i]);
                self.hypothesis("protocol.hold", r)?;
            }
        }
        proto.finish()?;
        let attack_sec = top.table("attack")?;
        let attack = self.attack(attack_sec, &deltas)?;
        let mut run = top.table("run")?;
        let horizon = number("run.horizon", "horizon", &run.require("horizon")?)?;
        if !horizon.is_positive() {
            return Err(ScenarioError::Param {
                path: "run.horizon".into(),
                source: ParamError::Hypothesis {
                    name: "horizon".into(),
                    value: rational_string(&horizon),
                    requirement: "must be > 0".into(),
                },
            });
        }
        let seed = match run.take("seed") {
            None => 0,
            Some(Value::Integer(i)) if i >= 0 => i as u64,
            Some(Value::String(s)) => s
                .trim()
                .parse::<u64>()
                .map_err(|_| key_err("run.seed", format!("{s:?} is not a natural number")))?,
            Some(other) => {
                return Err(key_err(
                    "run.seed",
                    format!("expected a natural number, found {}", type_name(&other)),
                ))
            }
        };
        run.finish()?;
        top.finish()?;
        Ok(Scenario {
            name,
            graph,
            edges,
            x0,
            protocol,
            deltas,
            holds,
            epsilon,
            attack,
            horizon,
            seed,
            outside: std::mem::take(&mut self.outside),
        })
    }

    fn graph(&mut self, mut sec: Section) -> Result<(Graph, Vec<(usize, usize)>), ScenarioError> {
        let v = sec.require("edges")?;
        let Value::Array(items) = v else {
            return Err(key_err(
                "graph.edges",
                format!("expected an array of [i, j] pairs, found {}", type_name(&v)),
            ));
        };
        let mut edges = Vec::with_capacity(items.len());
        for (k, e) in items.iter().enumerate() {
            let path = format!("graph.edges[{}]", k + 1);
            let pair = match e {
                Value::Array(p) if p.len() == 2 => p,
                _ => return Err(key_err(&path, "expected a pair [i, j] of agent numbers")),
            };
            let idx = |x: &Value| match x {
                Value::Integer(i) if *i >= 0 => Ok(*i as usize),
                _ => Err(key_err(&path, "agent numbers are natural numbers 1..n")),
            };
            edges.push((idx(&pair[0])?, idx(&pair[1])?));
        }
        sec.finish()?;
        let g = Graph::from_edges(&edges).map_err(ScenarioError::Graph)?;
        Ok((g, edges))
    }

    fn per_agent(
        &mut self,
        sec: &mut Section,
        key: &str,
        name: &str,
        n: usize,
    ) -> Result<Vec<BigRational>, ScenarioError> {
        let path = sec.key(key);
        let v = sec.require(key)?;
        let list = number_list(&path, name, &v)?;
        expand(&path, list, n)
    }

    fn bound(
        &mut self,
        sec: &mut Section,
        kappa_default: Option<BigRational>,
        need_rho: bool,
    ) -> Result<Option<DurationBound>, ScenarioError> {
        let kappa = match sec.take("kappa") {
            Some(v) => Some(number(&sec.key("kappa"), "kappa", &v)?),
            None => kappa_default,
        };
        let rho = match sec.take("rho") {
            Some(v) => Some(number(&sec.key("rho"), "rho", &v)?),
            None => None,
        };
        let (kappa, rho) = match (kappa, rho) {
            (Some(k), Some(r)) => (k, r),
            (None, None) if !need_rho => return Ok(None),
            (None, _) => return Err(key_err(&sec.key("kappa"), "missing key")),
            (_, None) => return Err(key_err(&sec.key("rho"), "missing key")),
        };
        Self::hard(&sec.key("kappa"), check_kappa("kappa", &kappa))?;
        if rho.is_negative() {
            Self::hard(&sec.key("rho"), check_rho("rho", &rho))?;
        }
        let r = check_rho("rho", &rho);
        self.hypothesis(&sec.key("rho"), r)?;
        let b =
            DurationBound::new_unchecked(kappa, rho).map_err(|source| ScenarioError::Param {
                path: sec.key("rho"),
                source,
            })?;
        Ok(Some(b))
    }

    fn attack(
        &mut self,
        mut sec: Section,
        deltas: &[BigRational],
    ) -> Result<AttackSpec, ScenarioError> {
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
                if deltas.iter().any(|d| d != &deltas[0]) {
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
                AttackSpec::Aware { bound }
            }
            "periodic" => {
                let rho_v = sec.map.get("rho").cloned();
                let sigma = number("attack.sigma", "sigma", &sec.require("sigma")?)?;
                if !sigma.is_positive() {
                    return Err(ScenarioError::Param {
                        path: "attack.sigma".into(),
                        source: ParamError::Hypothesis {
                            name: "sigma".into(),
                            value: rational_string(&sigma),
                            requirement: "must be > 0 (eq:example_attacks)".into(),
                        },
                    });
                }
                let default_kappa = match &rho_v {
                    Some(v) => {
                        let rho = number("attack.rho", "rho", v)?;
                        Some(Periodic::<f64>::minimal_kappa(&rho, &sigma).max(BigRational::zero()))
                    }
                    None => None,
                };
                let bound = self.bound(&mut sec, default_kappa, true)?.expect("bound");
                if bound.within_assumption1() {
                    let min = Periodic::<f64>::minimal_kappa(bound.rho(), &sigma);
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
                        self.hypothesis("attack.kappa", r)?;
                    }
                }
                AttackSpec::Periodic { bound, sigma }
            }
            "random" => {
                let bound = self.bound(&mut sec, None, true)?.expect("bound");
                let frequency =
                    number("attack.frequency", "frequency", &sec.require("frequency")?)?;
                if !frequency.is_positive() {
                    return Err(ScenarioError::Param {
                        path: "attack.frequency".into(),
                        source: ParamError::Hypothesis {
                            name: "frequency".into(),
                            value: rational_string(&frequency),
                            requirement: "must be > 0".into(),
                        },
                    });
                }
                let duty = match sec.take("duty") {
                    Some(v) => number("attack.duty", "duty", &v)?,
                    None => bound.rho().clone(),
                };
                if !duty.is_positive() || duty >= BigRational::one() {
                    return Err(ScenarioError::Param {
                        path: "attack.duty".into(),
                        source: ParamError::Hypothesis {
                            name: "duty".into(),
                            value: rational_string(&duty),
                            requirement: "must be in (0, 1)".into(),
                        },
                    });
                }
                AttackSpec::Random {
                    bound,
                    frequency,
                    duty,
                }
            }
            "pinpoint" => {
                let bound = self.bound(&mut sec, None, true)?.expect("bound");
                let width = number("attack.width", "width", &sec.require("width")?)?;
                if width.is_negative() {
                    return Err(ScenarioError::Param {
                        path: "attack.width".into(),
                        source: ParamError::Hypothesis {
                            name: "width".into(),
                            value: rational_string(&width),
                            requirement: "must be >= 0".into(),
                        },
                    });
                }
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
                check_intervals(&intervals).map_err(|source| ScenarioError::Schedule {
                    path: path.clone(),
                    source,
                })?;
                if let Some((k, b)) = first_budget_violation(bound.kappa(), bound.rho(), &intervals)
                {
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
                    self.hypothesis(&path, r)?;
                }
                AttackSpec::Schedule { bound, intervals }
            }
            other => {
                return Err(key_err(
                    "attack.kind",
                    format!(
                        "unknown attack {other:?} (known: none, schedule, periodic, random, \
                         aware, clairvoyant, pinpoint)"
                    ),
                ))
            }
        };
        sec.finish()?;
        Ok(spec)
    }

    fn inline_intervals(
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

fn agent_name(name: &str, i: usize, n: usize, list: &[BigRational]) -> String {
    if list.len() == 1 || n == 1 {
        name.to_string()
    } else {
        format!("{name}[{}]", i + 1)
    }
}

fn expand(path: &str, list: Vec<BigRational>, n: usize) -> Result<Vec<BigRational>, ScenarioError> {
    match list.len() {
        1 => Ok(vec![list[0].clone(); n]),
        k if k == n => Ok(list),
        k => Err(key_err(
            path,
            format!("expected one value or {n} values (one per agent), found {k}"),
        )),
    }
}

/// The numbers of a scenario as `f64`, for reports.
pub fn approx(r: &BigRational) -> f64 {
    r.to_f64()
        .unwrap_or_else(|| crate::exact::scalar::ratio_to_f64(r))
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn reads_numbers_exactly() {
        let s = Scenario::parse(BASE, None, false).unwrap();
        assert_eq!(s.x0[0], BigRational::new(1.into(), 2.into()));
        assert_eq!(s.x0[2], BigRational::new((-1).into(), 2.into()));
        assert_eq!(s.epsilon, BigRational::new(1.into(), 50.into()));
        assert_eq!(s.holds[0], BigRational::new(1.into(), 1010.into()));
        assert_eq!(s.seed, 3);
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
    fn presets_parse() {
        for (name, _) in PRESETS {
            let s = Scenario::preset(name, false).unwrap();
            assert_eq!(s.n(), 6, "{name}");
        }
        assert!(Scenario::preset("nope", false).is_err());
    }
}
