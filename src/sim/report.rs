//! The JSON form of a run's [`Outcome`] (the `runs` entries of `jamcheck simulate --json`).
//! Times and states are reported as the nearest `f64` of the engine's numbers.
use super::engine::Outcome;
use super::monitor::Claim;
use crate::exact::{push_decimal, Scalar};
use crate::output::json::{self, push_list, Array};
use serde_json::{json, Value};

/// The keys of the window summary's per-agent arrays.
const WINDOW_ARRAYS: [&str; 3] = ["gamma", "count", "phi_hat_ones"];

fn opt_f64<S: Scalar>(v: &Option<S>) -> Value {
    v.as_ref().map_or(Value::Null, |x| json!(x.to_f64()))
}

impl<S: Scalar> Outcome<S> {
    /// The run as JSON: seed, t_C, t_settle, counts, every kept violation and, when recorded,
    /// the window summary (γⁱ, windows and φ̂ = 1 counts per agent).
    pub fn to_json(&self, seed: u64, outside_hypotheses: bool) -> Value {
        self.json_with(seed, outside_hypotheses, false)
    }

    /// `serde_json::to_string_pretty` of [`Self::to_json`] changed by `patch`, with every line
    /// after the first indented by `pad` more spaces (a `runs` entry of `jamcheck simulate
    /// --json`): the same bytes, with the per-agent arrays (attempts, successes and the window
    /// summary's) written straight into the text ([`crate::output::json`]).
    ///
    /// # Errors
    /// serde_json's, if it cannot print the value.
    pub fn pretty_json(
        &self,
        seed: u64,
        outside_hypotheses: bool,
        pad: usize,
        patch: &dyn Fn(&mut Value),
    ) -> Result<String, serde_json::Error> {
        let value = |placeholders: bool| {
            let mut j = self.json_with(seed, outside_hypotheses, placeholders);
            patch(&mut j);
            j
        };
        fn counts(list: &[u64]) -> impl Fn(&mut String, usize) + '_ {
            move |out, depth| push_list(out, depth, list, |out, v, _| push_decimal(out, *v))
        }
        let windows = self.windows.as_ref().map(|w| {
            let count: Vec<u64> = w.phi_hat.iter().map(|b| b.len() as u64).collect();
            let ones: Vec<u64> = w.phi_hat.iter().map(|b| b.count_ones() as u64).collect();
            (w.gamma.as_slice(), count, ones)
        });
        let (attempts, successes) = (counts(&self.attempts), counts(&self.successes));
        let window_writers = windows
            .as_ref()
            .map(|(gamma, count, ones)| [counts(gamma), counts(count), counts(ones)]);
        let mut arrays = vec![
            Array {
                key: "attempts",
                write: &attempts,
            },
            Array {
                key: "successes",
                write: &successes,
            },
        ];
        if let Some(w) = &window_writers {
            for (key, write) in WINDOW_ARRAYS.iter().zip(w) {
                arrays.push(Array { key, write });
            }
        }
        let n = self.attempts.len();
        json::pretty_with_arrays(&value(true), &arrays, pad, n * 24 * arrays.len(), &|| {
            value(false)
        })
    }

    /// [`Self::to_json`], or with each per-agent array replaced by its placeholder string
    /// ([`crate::output::json::placeholder`]).
    fn json_with(&self, seed: u64, outside_hypotheses: bool, placeholders: bool) -> Value {
        // (the array is built only when it is printed)
        let list = |key: &str, v: &dyn Fn() -> Value| {
            if placeholders {
                Value::String(json::placeholder(key))
            } else {
                v()
            }
        };
        let o = self;
        let violations: Vec<Value> = o
            .record
            .violations()
            .iter()
            .map(|v| {
                json!({
                    "claim": v.claim.as_str(),
                    "time": v.time.to_f64(),
                    "agent": v.agent.map(|a| a + 1),
                    "detail": v.detail,
                })
            })
            .collect();
        let counts: serde_json::Map<String, Value> = Claim::ALL
            .iter()
            .map(|c| (c.as_str().to_string(), json!(o.record.count(*c))))
            .collect();
        let mut j = json!({
            "seed": seed,
            "t_consensus": opt_f64(&o.t_consensus),
            "t_settle": opt_f64(&o.t_settle),
            "end_time": o.end_time.to_f64(),
            "attempts": list("attempts", &|| json!(o.attempts)),
            "successes": list("successes", &|| json!(o.successes)),
            "violations": violations,
            "violation_counts": counts,
            "outside_hypotheses": outside_hypotheses,
            "v0": o.v0.to_f64(),
            "alpha": o.alpha.to_f64(),
            "active_time": o.active_time.to_f64(),
            "events": o.events,
        });
        if let Some(w) = &o.windows {
            let [gamma, count, ones] = WINDOW_ARRAYS;
            j["windows"] = json!({
                gamma: list(gamma, &|| json!(w.gamma)),
                count: list(count, &|| {
                    json!(w.phi_hat.iter().map(|b| b.len()).collect::<Vec<_>>())
                }),
                ones: list(ones, &|| {
                    json!(w.phi_hat.iter().map(|b| b.count_ones()).collect::<Vec<_>>())
                }),
            });
        }
        j
    }
}
