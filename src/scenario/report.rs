//! The JSON form of a [`Scenario`] (the `scenario` object of `jamcheck simulate --json`): every
//! number as its exact string.
use super::Scenario;
use crate::exact::rational_string;
use num_rational::BigRational;
use serde_json::{json, Value};

impl Scenario {
    /// The scenario as JSON, numbers exact.
    pub fn to_json(&self) -> Value {
        let s = self;
        let strs = |v: &[BigRational]| v.iter().map(rational_string).collect::<Vec<_>>();
        let mut attack = serde_json::Map::new();
        attack.insert("kind".into(), json!(s.attack().kind()));
        for (k, v) in s.attack().describe() {
            attack.insert(k.into(), json!(v));
        }
        json!({
            "name": s.name(),
            "n": s.n(),
            "edges": s.edges().iter().map(|(a, b)| [a, b]).collect::<Vec<_>>(),
            "x0": strs(s.x0()),
            "protocol": s.protocol().as_str(),
            "delta": strs(s.deltas()),
            "hold": strs(s.holds()),
            "epsilon": rational_string(s.epsilon()),
            "gamma": s.gammas(),
            "attack": attack,
            "horizon": rational_string(s.horizon()),
            "outside_hypotheses": s.outside_hypotheses(),
            "outside_reasons": s.outside(),
        })
    }
}
