//! The TOML form of a scenario (the format is in the [`super`] docs): sections read key by key,
//! so that a missing, unknown or mistyped key is an error naming its path. This reader only
//! parses; the paper's hypotheses are checked on the whole scenario by `Scenario::validate`.
use super::{key_err, Checker, Parts, PerAgent, ScenarioError};
use crate::exact::{rational_string, QUOTE_CHARS};
use crate::graph::Graph;
use crate::params::{
    check_kappa, check_rho, parse_param, short_rational, DurationBound, ParamError,
};
use crate::protocol::{self_triggered_hold, ProtocolKind};
use num_rational::BigRational;
use num_traits::{Signed, Zero};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Value;

/// Parse TOML text into the parts of a scenario; `base` is the directory of relative paths.
pub(super) fn read(text: &str, base: Option<&Path>) -> Result<Parts, ScenarioError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ScenarioError::Toml(short_lines(e.to_string().trim())))?;
    let mut r = Reader {
        base: base.map(Path::to_path_buf),
    };
    r.scenario(table)
}

/// The parser's message with every line cut to [`QUOTE_CHARS`] characters (it quotes the
/// offending line of the file, which may be 100 kB long).
fn short_lines(msg: &str) -> String {
    msg.lines()
        .map(|l| {
            if l.chars().count() <= QUOTE_CHARS {
                l.to_string()
            } else {
                format!("{}…", l.chars().take(QUOTE_CHARS).collect::<String>())
            }
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The TOML form of a number: its shortest decimal representation.
pub(super) fn value_text(v: &Value) -> Option<String> {
    match v {
        Value::String(s) => Some(s.clone()),
        Value::Integer(i) => Some(i.to_string()),
        Value::Float(f) if f.is_finite() => Some(format!("{f}")),
        _ => None,
    }
}

pub(super) fn type_name(v: &Value) -> &'static str {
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

/// A table being read: removes keys as they are used so that leftovers are unknown keys.
pub(super) struct Section {
    pub(super) path: String,
    pub(super) map: BTreeMap<String, Value>,
    /// Every key the reader asked for (the candidates of "did you mean").
    known: Vec<String>,
}

/// The known key closest to `k`, when it is close enough to be a typo of it.
fn closest<'a>(k: &str, known: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    known
        .into_iter()
        .filter(|c| *c != k)
        .map(|c| (strsim::jaro_winkler(k, c), c))
        .filter(|(score, _)| *score >= 0.8)
        .max_by(|a, b| a.0.total_cmp(&b.0))
        .map(|(_, c)| c)
}

impl Section {
    pub(super) fn new(path: &str, table: toml::Table) -> Self {
        Self {
            path: path.to_string(),
            map: table.into_iter().collect(),
            known: Vec::new(),
        }
    }

    pub(super) fn key(&self, k: &str) -> String {
        let k = &short_key(k);
        if self.path.is_empty() {
            k.to_string()
        } else {
            format!("{}.{k}", self.path)
        }
    }

    pub(super) fn take(&mut self, k: &str) -> Option<Value> {
        if !self.known.iter().any(|x| x == k) {
            self.known.push(k.to_string());
        }
        self.map.remove(k)
    }

    pub(super) fn require(&mut self, k: &str) -> Result<Value, ScenarioError> {
        match self.take(k) {
            Some(v) => Ok(v),
            None => {
                // A leftover key that looks like this one is probably a typo of it.
                let typo = closest(k, self.map.keys().map(String::as_str))
                    .filter(|t| closest(t, [k]).is_some())
                    .map(|t| format!(" (found {}: did you mean {k}?)", self.key(t)))
                    .unwrap_or_default();
                Err(key_err(&self.key(k), format!("missing key{typo}")))
            }
        }
    }

    pub(super) fn table(&mut self, k: &str) -> Result<Section, ScenarioError> {
        match self.require(k)? {
            Value::Table(t) => Ok(Section::new(&self.key(k), t)),
            other => Err(key_err(
                &self.key(k),
                format!("expected a table, found {}", type_name(&other)),
            )),
        }
    }

    pub(super) fn string(&mut self, k: &str) -> Result<Option<String>, ScenarioError> {
        match self.take(k) {
            None => Ok(None),
            Some(Value::String(s)) => Ok(Some(s)),
            Some(other) => Err(key_err(
                &self.key(k),
                format!("expected a string, found {}", type_name(&other)),
            )),
        }
    }

    pub(super) fn finish(self) -> Result<(), ScenarioError> {
        if let Some(k) = self.map.keys().next() {
            let hint = closest(k, self.known.iter().map(String::as_str))
                .map(|c| format!("; did you mean {}?", self.key(c)))
                .unwrap_or_default();
            return Err(key_err(&self.key(k), format!("unknown key{hint}")));
        }
        Ok(())
    }
}

/// A key as quoted in messages: at most [`QUOTE_CHARS`] characters.
fn short_key(k: &str) -> String {
    if k.chars().count() <= QUOTE_CHARS {
        k.to_string()
    } else {
        format!("{}…", k.chars().take(QUOTE_CHARS).collect::<String>())
    }
}

/// Largest magnitude of a number in a scenario: the simulator computes in `f64`, whose range
/// ends near 1.8·10³⁰⁸; 10³⁰⁰ leaves room for the sums and products of one step.
pub(super) const MAX_MAGNITUDE_LOG10: i32 = 300;

/// |r| ∈ {0} ∪ [10⁻³⁰⁰, 10³⁰⁰], so that its `f64` image is finite and nonzero when r is.
pub(super) fn check_f64_range(
    path: &str,
    name: &str,
    r: &BigRational,
) -> Result<(), ScenarioError> {
    if r.is_zero() {
        return Ok(());
    }
    let big =
        BigRational::from_integer(num_bigint::BigInt::from(10u32).pow(MAX_MAGNITUDE_LOG10 as u32));
    let a = r.abs();
    if a > big || a.recip() > big {
        return Err(ScenarioError::Param {
            path: path.to_string(),
            source: ParamError::Hypothesis {
                name: name.to_string(),
                value: short_rational(r),
                requirement: format!(
                    "is outside the range the f64 simulator represents: scenario numbers must \
                     be 0 or of magnitude in [1e-{MAX_MAGNITUDE_LOG10}, 1e{MAX_MAGNITUDE_LOG10}]"
                ),
            },
        });
    }
    Ok(())
}

pub(super) fn number(path: &str, name: &str, v: &Value) -> Result<BigRational, ScenarioError> {
    let text = value_text(v).ok_or_else(|| {
        key_err(
            path,
            format!(
                "expected a number (or a string holding one), found {}",
                type_name(v)
            ),
        )
    })?;
    let r = parse_param(name, &text).map_err(|source| ScenarioError::Param {
        path: path.to_string(),
        source,
    })?;
    check_f64_range(path, name, &r)?;
    Ok(r)
}

pub(super) fn number_list(
    path: &str,
    name: &str,
    v: &Value,
) -> Result<Vec<BigRational>, ScenarioError> {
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

pub(super) struct Reader {
    pub(super) base: Option<PathBuf>,
}

impl Reader {
    fn scenario(&mut self, table: toml::Table) -> Result<Parts, ScenarioError> {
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
        if x0.len() < n {
            // The edges name more agents than initial.x gives values for: blame the edge.
            let (k, (a, b)) = edges
                .iter()
                .enumerate()
                .find(|(_, (a, b))| (*a).max(*b) > x0.len())
                .map(|(k, e)| (k, *e))
                .unwrap_or((0, (n, n)));
            return Err(key_err(
                &format!("graph.edges[{}]", k + 1),
                format!(
                    "[{a}, {b}] names agent {}, but initial.x gives {} values (agents 1..{}); \
                     the edges define n = {n} agents",
                    a.max(b),
                    x0.len(),
                    x0.len()
                ),
            ));
        }
        if x0.len() > n {
            return Err(key_err(
                "initial.x",
                format!(
                    "expected {n} values (one per agent of graph.edges, agents 1..{n}), found {}",
                    x0.len()
                ),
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
                        "unknown protocol {} (known: \"randomized\", \"self-triggered\")",
                        crate::exact::quote_input(other)
                    ),
                ))
            }
        };
        // The self-triggered baseline has no slots: its retry interval Δ* takes their place.
        let self_triggered = protocol == ProtocolKind::SelfTriggered;
        let delta_key = if self_triggered { "retry" } else { "delta" };
        let deltas = PerAgent::new(self.per_agent(&mut proto, delta_key, delta_key, n)?);
        let epsilon = number("protocol.epsilon", "epsilon", &proto.require("epsilon")?)?;
        let proto_has_hold = proto.map.contains_key("hold");
        let holds = PerAgent::new(match (proto.take("hold"), proto.take("hold_divisor")) {
            (Some(_), _) | (_, Some(_)) if self_triggered => {
                let key = if proto_has_hold {
                    "protocol.hold"
                } else {
                    "protocol.hold_divisor"
                };
                return Err(key_err(
                    key,
                    "the self-triggered protocol takes no hold: it holds its input until the \
                     next attempt, and the monitors read Tⁱ = ε/(4dⁱ) (derived from epsilon and \
                     the graph); remove this key",
                ));
            }
            (Some(_), Some(_)) => {
                return Err(key_err(
                    "protocol.hold_divisor",
                    "give either hold or hold_divisor, not both",
                ))
            }
            // Self-triggered: the input is held until the next attempt, at least ε/(4dⁱ) after
            // a success; Tⁱ = ε/(4dⁱ) is only what the monitors read.
            (None, None) if self_triggered => (0..n)
                .map(|i| self_triggered_hold(&epsilon, graph.degree(i)))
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
        });
        proto.finish()?;
        let attack_sec = top.table("attack")?;
        let (attack, schedule_source) = self.attack(attack_sec, &deltas)?;
        let mut run = top.table("run")?;
        let horizon = number("run.horizon", "horizon", &run.require("horizon")?)?;
        let seed = match run.take("seed") {
            None => 0,
            Some(Value::Integer(i)) if i >= 0 => i as u64,
            Some(Value::Integer(i)) => {
                return Err(key_err(
                    "run.seed",
                    format!("must be ≥ 0 (a natural number 0..={}), found {i}", u64::MAX),
                ))
            }
            Some(Value::String(s)) => s.trim().parse::<u64>().map_err(|_| {
                key_err(
                    "run.seed",
                    format!(
                        "{} is not a natural number 0..={} (seeds must be ≥ 0)",
                        crate::exact::quote_input(&s),
                        u64::MAX
                    ),
                )
            })?,
            Some(other) => {
                return Err(key_err(
                    "run.seed",
                    format!("expected a natural number, found {}", type_name(&other)),
                ))
            }
        };
        run.finish()?;
        top.finish()?;
        Ok(Parts {
            name,
            graph,
            edges,
            x0: PerAgent::new(x0),
            protocol,
            deltas,
            holds,
            epsilon,
            attack,
            horizon,
            seed,
            schedule_source,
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

    pub(super) fn bound(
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
        Checker::hard(&sec.key("kappa"), check_kappa("kappa", &kappa))?;
        if rho.is_negative() {
            Checker::hard(&sec.key("rho"), check_rho("rho", &rho))?;
        }
        // ρ ∈ (0, 1) is a hypothesis, checked with the whole scenario (`Scenario::validate`).
        let b =
            DurationBound::new_unchecked(kappa, rho).map_err(|source| ScenarioError::Param {
                path: sec.key("rho"),
                source,
            })?;
        Ok(Some(b))
    }
}

pub(super) fn expand(
    path: &str,
    list: Vec<BigRational>,
    n: usize,
) -> Result<Vec<BigRational>, ScenarioError> {
    match list.len() {
        1 => Ok(vec![list[0].clone(); n]),
        k if k == n => Ok(list),
        k => Err(key_err(
            path,
            format!("expected one value or {n} values (one per agent), found {k}"),
        )),
    }
}
