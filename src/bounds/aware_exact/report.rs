//! The text and JSON of `jamcheck bounds --attack aware`: the ladder 2q^γ ≤ c^γ/γ! ≤ V_m and
//! c^γ/γ! ≤ the exact minimum for eq:wiser-h-tau-1, each number tagged exact, certified or out
//! of reach.
#[allow(unused_imports)]
use super::*;

/// `human()` plus log10 for values that are tiny or not exact.
fn shown(c: &Certified) -> String {
    match c.log10_approx() {
        Some(l) if c.exact_value().is_none() || l < -6.0 => {
            format!("{}  (log10 ≈ {l:.4})", c.human())
        }
        _ => c.human(),
    }
}

/// Whether a value is exact or a certified enclosure, in words.
pub fn status(c: &Certified) -> &'static str {
    if c.exact_value().is_some() {
        "exact"
    } else {
        "certified enclosure"
    }
}

/// "N agents, K targeted" in words.
pub fn describe_targets(agents: u64, targets: u64) -> String {
    if agents == targets {
        format!("N = {agents} agents, all targeted (the paper's attacker)")
    } else {
        format!("N = {agents} agents, K = {targets} targeted")
    }
}

/// The `--attack aware` section of `jamcheck bounds`: the exact values, or why they are out of
/// reach, with the ladder of bounds.
#[derive(Debug, Clone)]
pub struct AwareSection {
    /// N.
    pub agents: u64,
    /// K.
    pub targets: u64,
    /// The exact values, or the reason they are out of reach.
    pub result: Result<AwareExact, String>,
}

impl AwareSection {
    /// Validate N, K and the common Δ, and compute (an out-of-reach size is not an error: it
    /// is reported as such).
    ///
    /// # Errors
    /// [`AwareExactError::NoAgents`], [`AwareExactError::Targets`],
    /// [`AwareExactError::NoCommonDelta`].
    pub fn compute(
        params: &crate::params::Params,
        agents: u64,
        targets: Option<u64>,
    ) -> Result<Self, AwareExactError> {
        let targets = targets.unwrap_or(agents);
        if agents == 0 {
            return Err(AwareExactError::NoAgents);
        }
        if targets == 0 || targets > agents {
            return Err(AwareExactError::Targets { targets, agents });
        }
        let Some(delta) = params.common_delta() else {
            return Err(AwareExactError::NoCommonDelta(params.deltas().len()));
        };
        let w = Window::new(params.bound(), delta);
        let result = match aware_exact(params.bound(), &w, agents, targets) {
            Ok(a) => Ok(a),
            Err(AwareExactError::OutOfReach(why)) => Err(why),
            Err(e) => return Err(e),
        };
        Ok(Self {
            agents,
            targets,
            result,
        })
    }

    /// The JSON value of the key `aware_exact`.
    pub fn to_json(&self) -> Value {
        match &self.result {
            Ok(a) => a.to_json(),
            Err(why) => json!({
                "agents": self.agents,
                "targets": self.targets,
                "out_of_reach": why,
                "at_full_budget": null,
                "min_over_budget": null,
            }),
        }
    }

    /// The ladder of bounds on P[φ̂ₖⁱ = 1 | ℋ] for one agent, given 2q^γ and c^γ/γ!, and, when
    /// computed (`--worst-case-cells M`, the `worst_case` key), the worst case V_m found over
    /// attackers, which sits between c^γ/γ! and the attacker-specific values.
    pub fn ladder(
        &self,
        lemma2: &Certified,
        tight: &Certified,
        worst_case: Option<&Certified>,
    ) -> String {
        let mut rows: Vec<(String, String)> = vec![
            (
                "paper: 2q^γ (Lemma:Positive-prob, eq:wiser-h-tau-1)".into(),
                format!("{}  [{}]", shown(lemma2), status(lemma2)),
            ),
            (
                "≤ c^γ/γ! (every attacker not knowing attempt times)".into(),
                format!("{}  [{}]", shown(tight), status(tight)),
            ),
        ];
        // worst_case: the line `≤ V_m (worst case found, --worst-case-cells M)`.
        match worst_case {
            Some(v) => rows.push((
                "≤ V_m (worst case found, --worst-case-cells M)".into(),
                format!("{}  [{}]", shown(v), status(v)),
            )),
            None => rows.push((
                "[≤ V_m, worst case found]".into(),
                "not computed (--worst-case-cells M)".into(),
            )),
        }
        match &self.result {
            Ok(a) => {
                rows.push((
                    "c^γ/γ! ≤ min over b ∈ [0, κ] (eq:wiser-h-tau-1)".into(),
                    format!(
                        "{}  at b = {}  [{}]",
                        a.min_over_budget.human(),
                        a.argmin_human(),
                        status(&a.min_over_budget)
                    ),
                ));
                rows.push((
                    "   value at full budget b = κ".into(),
                    format!(
                        "{}  [{}]",
                        a.at_full_budget.human(),
                        status(&a.at_full_budget)
                    ),
                ));
            }
            Err(why) => rows.push((
                "c^γ/γ! ≤ min over b ∈ [0, κ] (eq:wiser-h-tau-1)".into(),
                format!("out of reach for these parameters ({why})"),
            )),
        }
        let width = rows
            .iter()
            .map(|(k, _)| k.chars().count())
            .max()
            .unwrap_or(0);
        let mut out = format!(
            "\ncommunication-aware attack (eq:wiser-h-tau-1), {}: bounds on P[φ̂ₖⁱ = 1 | ℋᵢₖ₋₁] \
             for a targeted agent\n",
            describe_targets(self.agents, self.targets)
        );
        for (k, v) in rows {
            let pad = width - k.chars().count();
            out.push_str(&format!("  {k}{}  {v}\n", " ".repeat(pad)));
        }
        out
    }
}
