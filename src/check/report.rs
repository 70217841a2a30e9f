//! The report of `jamcheck check`: a table `claim | agent | bound | empirical | verdict |
//! tightness` per scenario, the seed line, and the JSON object scripts rely on.

use super::verdict::{Check, Kind, Verdict};
use crate::exact::rational_string;
use crate::scenario::Scenario;
use crate::stats::Summary;
use serde_json::{json, Value};

/// The checks of one scenario.
#[derive(Debug, Clone)]
pub struct ScenarioReport {
    /// Scenario name.
    pub name: String,
    /// Attack kind.
    pub attack: String,
    /// Base seed S (replicate r used S + r).
    pub seed: u64,
    /// Replicates run.
    pub replicates: u64,
    /// (N, M) of the Proposition 3 checks.
    pub windows: (u64, u64),
    /// The checks.
    pub checks: Vec<Check>,
    /// Consensus times of the runs that reached D_ε.
    pub consensus: Option<Summary>,
    /// Whether the scenario breaks a hypothesis of the paper (accepted on request).
    pub outside: Vec<String>,
}

impl ScenarioReport {
    /// Assemble.
    pub fn new(
        scenario: &Scenario,
        seed: u64,
        replicates: u64,
        windows: (u64, u64),
        checks: Vec<Check>,
        consensus: Option<Summary>,
    ) -> Self {
        Self {
            name: scenario.name().to_string(),
            attack: scenario.attack().kind().to_string(),
            seed,
            replicates,
            windows,
            checks,
            consensus,
            outside: scenario.outside().to_vec(),
        }
    }

    /// Whether some check is violated.
    pub fn any_violated(&self) -> bool {
        self.checks.iter().any(|c| c.verdict == Verdict::Violated)
    }
}

/// The whole report (one or several scenarios).
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// Family-wise level α (per scenario).
    pub alpha: f64,
    /// Per scenario.
    pub scenarios: Vec<ScenarioReport>,
}

fn bound_json(c: &Check) -> Value {
    match &c.kind {
        Kind::Frequency { bound } => json!({
            "exact": bound.exact_value().map(|r| {
                let s = rational_string(r);
                if s.len() > 200 { Value::Null } else { Value::String(s) }
            }),
            "lo": bound.lo_string(),
            "hi": bound.hi_string(),
            "log10": bound.log10_approx(),
        }),
        Kind::Pathwise { .. } => json!({"exact": "1", "lo": "1", "hi": "1", "log10": 0.0}),
    }
}

fn check_json(c: &Check) -> Value {
    let mut v = json!({
        "scenario": c.scenario,
        "claim": c.claim,
        "agent": c.agent,
        "stratum": c.stratum,
        "bound": bound_json(c),
        "successes": c.successes,
        "trials": c.trials,
        "ci": c.ci.map(|(a, b)| vec![a, b]),
        "level": if c.level.is_nan() { Value::Null } else { json!(c.level) },
        "pvalue_hi": c.pvalue.as_ref().map(|p| p.hi_approx()),
        "verdict": c.verdict,
        "tightness_log10": c.tightness_log10,
        "trials_needed": c.trials_needed.as_ref().map(|n| vec![n.sci_lo(6), n.sci_hi(6)]),
        "note": c.note,
    });
    if let Kind::Pathwise {
        counterexample: Some(ce),
        ..
    } = &c.kind
    {
        v["counterexample"] = json!(ce);
    }
    v
}

fn short(c: &Check) -> String {
    match &c.kind {
        Kind::Frequency { bound } => {
            let approx = match bound.log10_approx() {
                Some(l) if l < -300.0 => format!("10^{l:.4}"),
                _ if bound.is_nonpositive() => format!("{:.4e}", bound.approx()),
                _ => format!("{:.4e}", bound.approx()),
            };
            match bound.exact_value() {
                Some(r) => {
                    let s = rational_string(r);
                    if s.len() <= 16 {
                        format!("{s} (≈ {approx})")
                    } else {
                        format!("exact ≈ {approx}")
                    }
                }
                None => format!("≈ {approx}"),
            }
        }
        Kind::Pathwise { .. } => "every path".into(),
    }
}

impl CheckReport {
    /// Assemble.
    pub fn new(alpha: f64, scenarios: Vec<ScenarioReport>) -> Self {
        Self { alpha, scenarios }
    }

    /// Whether some check is violated (exit status 1).
    pub fn any_violated(&self) -> bool {
        self.scenarios.iter().any(ScenarioReport::any_violated)
    }

    /// The JSON object of `jamcheck check --json`.
    pub fn to_json(&self) -> Value {
        let seed = self.scenarios.first().map(|s| s.seed);
        json!({
            "seed": seed,
            "alpha": self.alpha,
            "violated": self.any_violated(),
            "scenarios": self.scenarios.iter().map(|s| json!({
                "name": s.name,
                "attack": s.attack,
                "seed": s.seed,
                "replicates": s.replicates,
                "windows": s.windows.0,
                "successes": s.windows.1,
                "outside_hypotheses": s.outside,
                "consensus_time": s.consensus.as_ref().map(|c| json!({
                    "runs": c.n, "mean": c.mean, "sd": c.sd, "quantiles": c.quantiles,
                    "mean_ci": [c.mean_ci.0, c.mean_ci.1],
                })),
            })).collect::<Vec<_>>(),
            "checks": self.scenarios.iter().flat_map(|s| s.checks.iter().map(check_json)).collect::<Vec<_>>(),
        })
    }

    /// The human report.
    pub fn to_human(&self) -> String {
        let mut out = String::new();
        for s in &self.scenarios {
            out.push_str(&format!(
                "\n== {} (attack: {}, {} replicates, seeds {}..{}, Proposition 3 with N = {}, M = {}) ==\n",
                s.name,
                s.attack,
                s.replicates,
                s.seed,
                s.seed.wrapping_add(s.replicates.saturating_sub(1)),
                s.windows.0,
                s.windows.1
            ));
            if !s.outside.is_empty() {
                out.push_str(&format!(
                    "outside the paper's hypotheses: {}\n",
                    s.outside.join("; ")
                ));
            }
            let header = [
                "claim",
                "agent",
                "stratum",
                "bound",
                "empirical (k/n, CI)",
                "verdict",
                "tightness",
            ];
            let mut rows: Vec<[String; 7]> = Vec::new();
            for c in &s.checks {
                let emp = match c.ci {
                    Some((lo, hi)) => format!("{}/{} [{lo:.3e}, {hi:.3e}]", c.successes, c.trials),
                    None => format!("{}/{}", c.successes, c.trials),
                };
                rows.push([
                    c.claim.clone(),
                    c.agent.map(|a| a.to_string()).unwrap_or_else(|| "-".into()),
                    c.stratum.clone().unwrap_or_else(|| "-".into()),
                    short(c),
                    emp,
                    c.verdict.to_string().to_uppercase(),
                    match (&c.tightness_log10, &c.trials_needed) {
                        (Some(t), _) => format!("{t:.1} dec"),
                        (None, Some(n)) => format!("needs ≈ {} trials", n.sci_hi(2)),
                        _ => "-".into(),
                    },
                ]);
            }
            let mut width = header.map(|h| h.chars().count());
            for r in &rows {
                for (w, cell) in width.iter_mut().zip(r.iter()) {
                    *w = (*w).max(cell.chars().count());
                }
            }
            let line = |cells: &[String]| -> String {
                let mut l = String::new();
                for (i, c) in cells.iter().enumerate() {
                    l.push_str(c);
                    l.push_str(&" ".repeat(width[i] - c.chars().count() + 2));
                }
                l.trim_end().to_string() + "\n"
            };
            out.push_str(&line(&header.map(String::from)));
            for r in &rows {
                out.push_str(&line(r));
            }
            for c in s
                .checks
                .iter()
                .filter(|c| !matches!(c.verdict, Verdict::Holds | Verdict::Vacuous))
            {
                out.push_str(&format!(
                    "  {} {}{}: {}\n",
                    c.claim,
                    c.agent.map(|a| format!("agent {a} ")).unwrap_or_default(),
                    c.stratum.clone().unwrap_or_default(),
                    c.note
                ));
                if let Kind::Pathwise {
                    counterexample: Some(ce),
                    ..
                } = &c.kind
                {
                    out.push_str(&format!(
                        "    counterexample: replicate {} — replay with `jamcheck simulate --seed {}` (t ≈ {:.6}, agent {}): {}\n",
                        ce.replicate,
                        ce.seed,
                        ce.time,
                        ce.agent.map(|a| a.to_string()).unwrap_or_else(|| "-".into()),
                        ce.detail
                    ));
                }
            }
            if let Some(c) = &s.consensus {
                out.push_str(&format!(
                    "consensus time t_C over {} runs: mean {:.4} (t-interval ≈ [{:.4}, {:.4}]), sd {:.4}, min/median/max {:.4}/{:.4}/{:.4}\n",
                    c.n, c.mean, c.mean_ci.0, c.mean_ci.1, c.sd, c.quantiles[0], c.quantiles[2], c.quantiles[4]
                ));
            }
        }
        let violated = self.any_violated();
        out.push_str(&format!(
            "\nseed: {} | α = {} (Holm, per scenario) | {}\n",
            self.scenarios
                .iter()
                .map(|s| format!("{}={}", s.name, s.seed))
                .collect::<Vec<_>>()
                .join(", "),
            self.alpha,
            if violated {
                "SOME CLAIM IS VIOLATED"
            } else {
                "no claim violated"
            }
        ));
        out
    }
}
