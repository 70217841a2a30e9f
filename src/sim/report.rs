//! The JSON form of a run's [`Outcome`] (the `runs` entries of `jamcheck simulate --json`).
//! Times and states are reported as the nearest `f64` of the engine's numbers.
use super::engine::Outcome;
use super::monitor::Claim;
use crate::exact::Scalar;
use serde_json::{json, Value};

fn opt_f64<S: Scalar>(v: &Option<S>) -> Value {
    v.as_ref().map_or(Value::Null, |x| json!(x.to_f64()))
}

impl<S: Scalar> Outcome<S> {
    /// The run as JSON: seed, t_C, t_settle, counts, every kept violation and, when recorded,
    /// the window summary (γⁱ, windows and φ̂ = 1 counts per agent).
    pub fn to_json(&self, seed: u64, outside_hypotheses: bool) -> Value {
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
            "attempts": o.attempts,
            "successes": o.successes,
            "violations": violations,
            "violation_counts": counts,
            "outside_hypotheses": outside_hypotheses,
            "v0": o.v0.to_f64(),
            "alpha": o.alpha.to_f64(),
            "active_time": o.active_time.to_f64(),
            "events": o.events,
        });
        if let Some(w) = &o.windows {
            j["windows"] = json!({
                "gamma": w.gamma,
                "count": w.phi_hat.iter().map(|b| b.len()).collect::<Vec<_>>(),
                "phi_hat_ones": w.phi_hat.iter().map(|b| b.count_ones()).collect::<Vec<_>>(),
            });
        }
        j
    }
}
