//! `jamcheck bounds --worst-case-cells M`: the exactly solved worst-case MDP of one window
//! ([`jamcheck::bounds::worst_case`]), V_M = 1 − max P[φ̂ = 0] (eq:phi_hat_def) next to the tight
//! bound c^γ/γ!, c = (γ+1)q (eq:qdef), for each slot length Δ.
use anyhow::{Context, Result};
use jamcheck::bounds::worst_case::WorstCase;
use jamcheck::bounds::{lemma2_tight_bound, Window};
use jamcheck::exact::certified::Certified;
use jamcheck::params::{ParamError, Params};
use num_bigint::BigUint;
use num_traits::ToPrimitive;
use serde_json::{json, Value};

/// The solved window of one slot length.
pub struct AgentWorstCase {
    window: Window,
    worst: WorstCase,
    tight: Option<Certified>,
}

/// The number of cells as a `u64`, or the parameter error naming `name` (`sym` in the message).
pub fn cells_u64(name: &str, sym: &str, cells: &BigUint) -> Result<u64, ParamError> {
    cells.to_u64().ok_or_else(|| ParamError::Inconsistent {
        name: name.into(),
        message: format!(
            "{sym} = {} is too large: the worst-case MDP has at most 2^27 states \
             (γ slots × {sym} cells × bucket levels)",
            jamcheck::params::short_rational(&num_rational::BigRational::from_integer(
                cells.clone().into()
            ))
        ),
    })
}

/// Solve the MDP with `cells` cells per slot for every Δ of `params`.
///
/// # Errors
/// `--worst-case-cells` = 0 or too large a state space (typed
/// [`jamcheck::bounds::worst_case::WorstCaseError`], exit status 2).
pub fn compute(params: &Params, cells: &BigUint) -> Result<Vec<AgentWorstCase>> {
    let m = cells_u64("worst-case-cells", "M", cells)?;
    params
        .deltas()
        .iter()
        .enumerate()
        .map(|(i, delta)| {
            let window = Window::new(params.bound(), delta);
            let worst = WorstCase::solve(params.bound(), &window, m).with_context(|| {
                if params.deltas().len() == 1 {
                    "--worst-case-cells".to_string()
                } else {
                    format!("--worst-case-cells (agent {})", i + 1)
                }
            })?;
            let tight = Some(lemma2_tight_bound(&window));
            Ok(AgentWorstCase {
                window,
                worst,
                tight,
            })
        })
        .collect()
}

impl AgentWorstCase {
    /// V_M, the worst-case success probability.
    pub fn success(&self) -> Certified {
        self.worst.success_certified()
    }
}

fn entry(a: &AgentWorstCase) -> Value {
    let mut v = a.worst.to_json();
    v["irwin_hall"] = a.tight.as_ref().map_or(Value::Null, Certified::to_json);
    v
}

/// Insert `worst_case` into the `bounds --json` object (top level for one Δ, else per agent).
pub fn add_json(top: &mut Value, worst: &[AgentWorstCase]) {
    if let [one] = worst {
        top["worst_case"] = entry(one);
    } else if let Some(agents) = top.get_mut("agents").and_then(Value::as_array_mut) {
        for (a, w) in agents.iter_mut().zip(worst) {
            a["worst_case"] = entry(w);
        }
    } else {
        top["worst_case"] = json!(worst.iter().map(entry).collect::<Vec<_>>());
    }
}

/// The text lines: V_M next to c^γ/γ!.
pub fn human(worst: &[AgentWorstCase]) -> String {
    let mut out = String::from("\n");
    for (i, a) in worst.iter().enumerate() {
        let tag = if worst.len() > 1 {
            format!(" (agent {})", i + 1)
        } else {
            String::new()
        };
        let tight = a
            .tight
            .as_ref()
            .map_or_else(|| "too large to form".into(), Certified::human);
        out.push_str(&format!(
            "  worst case{tag}, M = {} cells/slot, γ = {}: V_M = 1 − max P[φ̂=0] = {}\n  \
             tight bound c^γ/γ! (c = (γ+1)q)                 = {tight}\n",
            a.worst.cells(),
            a.window.gamma(),
            a.worst.success_certified().human(),
        ));
    }
    out
}
