//! The TOML form of a scenario (the format is in the [`super`] docs): sections read key by key,
//! so that a missing, unknown or mistyped key is an error naming its path. This reader only
//! parses; the paper's hypotheses are checked on the whole scenario by `Scenario::validate`.
use super::{key_err, Checker, Parts, ScenarioError};
use crate::exact::rational_string;
use crate::graph::Graph;
use crate::params::{check_kappa, check_rho, parse_param, DurationBound, ParamError};
use crate::protocol::{self_triggered_hold, ProtocolKind};
use num_rational::BigRational;
use num_traits::Signed;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use toml::Value;

/// Parse TOML text into the parts of a scenario; `base` is the directory of relative paths.
pub(super) fn read(text: &str, base: Option<&Path>) -> Result<Parts, ScenarioError> {
    let table: toml::Table = text
        .parse()
        .map_err(|e: toml::de::Error| ScenarioError::Toml(e.to_string().trim().to_string()))?;
    let mut r = Reader {
        base: base.map(Path::to_path_buf),
    };
    r.scenario(table)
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
}

impl Section {
    pub(super) fn new(path: &str, table: toml::Table) -> Self {
        Self {
            path: path.to_string(),
            map: table.into_iter().collect(),
        }
    }

    pub(super) fn key(&self, k: &str) -> String {
        if self.path.is_empty() {
            k.to_string()
        } else {
            format!("{}.{k}", self.path)
        }
    }

    pub(super) fn take(&mut self, k: &str) -> Option<Value> {
        self.map.remove(k)
    }

    pub(super) fn require(&mut self, k: &str) -> Result<Value, ScenarioError> {
        self.take(k)
            .ok_or_else(|| key_err(&self.key(k), "missing key"))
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
            let known = "";
            return Err(key_err(&self.key(k), format!("unknown key{known}")));
        }
        Ok(())
    }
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
    parse_param(name, &text).map_err(|source| ScenarioError::Param {
        path: path.to_string(),
        source,
    })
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
        let epsilon = number("protocol.epsilon", "epsilon", &proto.require("epsilon")?)?;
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
        };
        proto.finish()?;
        let attack_sec = top.table("attack")?;
        let (attack, schedule_source) = self.attack(attack_sec, &deltas)?;
        let mut run = top.table("run")?;
        let horizon = number("run.horizon", "horizon", &run.require("horizon")?)?;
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
        Ok(Parts {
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
