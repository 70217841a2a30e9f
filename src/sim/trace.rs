//! The trajectories of a run and their CSV form, the one trace writer of the toolkit
//! (`jamcheck simulate --trace` and the `reproduce` figures' data).
//!
//! ```text
//! xⁱ(τ) = xⁱ(t) + uⁱ(t)(τ − t)   for the last row t ≤ τ   (x is linear between rows)
//! ```
use crate::exact::Scalar;

/// Trajectories for plotting: a row whenever some uⁱ changes (x is linear in between).
#[derive(Debug, Clone)]
pub struct Trace<S> {
    /// (t, agent (0-based), xⁱ(t), uⁱ from t on).
    pub states: Vec<(S, u32, S, i8)>,
    /// Attack intervals [a, a + τ] that started before the end of the run.
    pub attacks: Vec<(S, S)>,
}

impl<S: Scalar> Trace<S> {
    /// The state rows as CSV lines `label,t,agent,x,u` (agent 1-based).
    pub fn state_rows<'a>(&'a self, label: &'a str) -> impl Iterator<Item = String> + 'a {
        self.states
            .iter()
            .map(move |(t, i, x, u)| format!("{label},{},{},{},{u}", t.to_f64(), i + 1, x.to_f64()))
    }

    /// The whole trace as CSV with header `record,t,agent,x,u,end`: `state` rows (x, u from t
    /// on) and `attack` rows (the interval [t, end]).
    pub fn to_csv(&self) -> String {
        let mut s = String::from("record,t,agent,x,u,end\n");
        for row in self.state_rows("state") {
            s.push_str(&row);
            s.push_str(",\n");
        }
        for (a, e) in &self.attacks {
            s.push_str(&format!("attack,{},,,,{}\n", a.to_f64(), e.to_f64()));
        }
        s
    }
}
