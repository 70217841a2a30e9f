//! The JSON form of a [`Scenario`] (the `scenario` object of `jamcheck simulate --json`): every
//! number as its exact string.
use super::{PerAgent, Scenario};
use crate::exact::{push_decimal, push_rational, rational_string};
use crate::output::json::{self, push_list, Array};
use serde_json::{json, Value};

impl Scenario {
    /// The scenario as JSON, numbers exact.
    pub fn to_json(&self) -> Value {
        self.json_with(false)
    }

    /// [`Self::to_json`], or with each per-agent or per-edge array (see [`Large`]) replaced by
    /// its placeholder string.
    fn json_with(&self, placeholders: bool) -> Value {
        let s = self;
        let large = |which: Large, value: &dyn Fn() -> Value| {
            if placeholders {
                Value::String(json::placeholder(which.key()))
            } else {
                value()
            }
        };
        let strs = |v: &PerAgent| v.iter().map(rational_string).collect::<Vec<_>>();
        let edge_pairs = || s.edges().iter().map(|(a, b)| [a, b]).collect::<Vec<_>>();
        let mut attack = serde_json::Map::new();
        attack.insert("kind".into(), json!(s.attack().kind()));
        for (k, v) in s.attack().describe() {
            attack.insert(k.into(), json!(v));
        }
        json!({
            "name": s.name(),
            "n": s.n(),
            "edges": large(Large::Edges, &|| json!(edge_pairs())),
            "x0": large(Large::X0, &|| json!(strs(s.x0()))),
            "protocol": s.protocol().as_str(),
            "delta": large(Large::Delta, &|| json!(strs(s.deltas()))),
            "hold": large(Large::Hold, &|| json!(strs(s.holds()))),
            "epsilon": rational_string(s.epsilon()),
            "gamma": large(Large::Gamma, &|| json!(s.gammas())),
            "attack": attack,
            "horizon": rational_string(s.horizon()),
            "outside_hypotheses": s.outside_hypotheses(),
            "outside_reasons": s.outside(),
        })
    }

    /// `serde_json::to_string_pretty(&self.to_json())` with every line after the first
    /// indented by `pad` more spaces (the `scenario` object of `jamcheck simulate --json`):
    /// the same bytes, with the per-agent and per-edge arrays written straight into the text
    /// instead of built as JSON values, pretty printed and dropped (at 10⁶ agents, ≈ 4·10⁶
    /// values and 6·10⁶ lines; [`crate::output::json`]).
    ///
    /// # Errors
    /// serde_json's, if it cannot print the value.
    pub fn pretty_json(&self, pad: usize) -> Result<String, serde_json::Error> {
        // One closure type for all five arrays (it holds which one).
        let writer =
            |which: Large| move |out: &mut String, depth: usize| self.push_array(out, which, depth);
        let writers = Large::ALL.map(writer);
        let arrays: Vec<Array<'_>> = Large::ALL
            .iter()
            .zip(&writers)
            .map(|(which, write)| Array {
                key: which.key(),
                write,
            })
            .collect();
        json::pretty_with_arrays(&self.json_with(true), &arrays, pad, self.n() * 64, &|| {
            self.to_json()
        })
    }

    /// Append the pretty JSON of array `which` whose key is at `depth` spaces.
    fn push_array(&self, out: &mut String, which: Large, depth: usize) {
        match which {
            Large::Edges => push_list(out, depth, self.edges(), |out, &(a, b), item| {
                out.push_str("[\n  ");
                out.push_str(item);
                push_decimal(out, a as u64);
                out.push_str(",\n  ");
                out.push_str(item);
                push_decimal(out, b as u64);
                out.push('\n');
                out.push_str(item);
                out.push(']');
            }),
            Large::X0 => push_per_agent(out, depth, self.x0()),
            Large::Delta => push_per_agent(out, depth, self.deltas()),
            Large::Hold => push_per_agent(out, depth, self.holds()),
            Large::Gamma => push_list(out, depth, &self.gammas(), |out, &g, _| {
                push_decimal(out, g)
            }),
        }
    }
}

/// Append a per-agent list as quoted exact strings: each stored value written once, then laid
/// over the agents (10⁶ entries repeat a few values; digits, '-' and '/' need no escape).
fn push_per_agent(out: &mut String, depth: usize, list: &PerAgent) {
    let quoted: Vec<String> = list
        .values()
        .iter()
        .map(|v| {
            let mut q = String::from('"');
            push_rational(&mut q, v);
            q.push('"');
            q
        })
        .collect();
    push_list(out, depth, list.lay(&quoted), |out, q, _| out.push_str(q));
}

/// The arrays of [`Scenario::to_json`] with an entry per agent or per edge.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Large {
    Edges,
    X0,
    Delta,
    Hold,
    Gamma,
}

impl Large {
    const ALL: [Large; 5] = [
        Large::Edges,
        Large::X0,
        Large::Delta,
        Large::Hold,
        Large::Gamma,
    ];

    fn key(self) -> &'static str {
        match self {
            Large::Edges => "edges",
            Large::X0 => "x0",
            Large::Delta => "delta",
            Large::Hold => "hold",
            Large::Gamma => "gamma",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The old text: serde_json's pretty printing of the whole value, every line after the
    /// first indented (as `jamcheck simulate` nested it; the text has no carriage return).
    fn reference(s: &Scenario, pad: usize) -> String {
        let text = serde_json::to_string_pretty(&s.to_json()).unwrap();
        text.replace('\n', &format!("\n{}", " ".repeat(pad)))
    }

    /// Every preset, on its own graph and on ring, grid, regular and edgeless graphs, and
    /// scenarios whose name and texts hold quotes, line feeds, control characters and the
    /// placeholders themselves: the same bytes as pretty printing the whole value.
    #[test]
    fn pretty_json_is_the_pretty_printed_value() {
        use crate::graph::GraphSpec;
        let mut scenarios = Vec::new();
        for name in crate::scenario::preset_names() {
            let s = Scenario::preset(name, true).unwrap();
            for spec in ["ring:7", "grid:3x4", "regular:10,3,5", "ring:3", "grid:1x2"] {
                let g = spec.parse::<GraphSpec>().unwrap().build().unwrap();
                if let Ok(t) = s.with_graph(g) {
                    scenarios.push(t);
                }
            }
            scenarios.push(s);
        }
        let tricky = [
            "a \"quoted\" name",
            "line\nfeed\r\n and \u{1}x0 \"x0\": \"\\u0001x0\"",
            "\"edges\": \"\u{1}edges\"",
            "é€ü",
        ];
        let base = Scenario::preset("paper-deterministic", true).unwrap();
        for name in tricky {
            let toml = format!(
                "name = {}\n{}",
                toml_string(name),
                include_str!("../../benches/data/periodic-1e5.toml")
                    .lines()
                    .filter(|l| !l.starts_with("name"))
                    .collect::<Vec<_>>()
                    .join("\n")
            );
            scenarios.push(
                Scenario::parse(&toml, None, true).unwrap_or_else(|e| panic!("{name:?}: {e}")),
            );
        }
        scenarios.push(base);
        assert!(scenarios.len() > 20);
        for s in &scenarios {
            for pad in [0, 2, 5] {
                assert_eq!(
                    s.pretty_json(pad).unwrap(),
                    reference(s, pad),
                    "{} pad {pad}",
                    s.name()
                );
            }
        }
    }

    fn toml_string(s: &str) -> String {
        let mut out = String::from("\"");
        for c in s.chars() {
            match c {
                '"' => out.push_str("\\\""),
                '\\' => out.push_str("\\\\"),
                '\n' => out.push_str("\\n"),
                '\r' => out.push_str("\\r"),
                c if (c as u32) < 0x20 => out.push_str(&format!("\\u{:04X}", c as u32)),
                c => out.push(c),
            }
        }
        out.push('"');
        out
    }
}
