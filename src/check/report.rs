//! The report of `jamcheck check`: a table `claim | agent | stratum | bound | empirical |
//! test | verdict | power / tightness` per scenario, the seed line, and the JSON object
//! scripts rely on.
//!
//! JSON row fields: `scenario claim agent stratum bound successes trials test verdict
//! verdict_alias interval{lo,hi,level,kind} power{shortfall,relative,probability,level}
//! level pvalue_hi log_e tightness_log10 trials_needed note [counterexample]`.
//! Report fields: `seed family_alpha family_size refuted violated (alias) scenarios checks`.

use super::verdict::{Check, Kind, Verdict};
use crate::exact::rational_string;
use crate::scenario::Scenario;
use crate::stats::betting::POWER_PROBABILITY;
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
    /// The number of hypotheses of the family its statistical rows were decided in.
    pub family_size: usize,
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
            family_size: 0,
        }
    }

    /// Whether some check is refuted.
    pub fn any_refuted(&self) -> bool {
        self.checks.iter().any(|c| c.verdict == Verdict::Refuted)
    }

    /// Alias of [`ScenarioReport::any_refuted`] (one release).
    pub fn any_violated(&self) -> bool {
        self.any_refuted()
    }
}

/// The whole report (one or several scenarios).
#[derive(Debug, Clone)]
pub struct CheckReport {
    /// Family-wise level α over every statistical row of every scenario.
    pub alpha: f64,
    /// m, the number of hypotheses of the family.
    pub family_size: usize,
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

fn power_json(c: &Check) -> Value {
    let what = match c.kind {
        Kind::Frequency { .. } => "i.i.d. windows with success probability bound − shortfall",
        Kind::Pathwise { .. } => "a per-run violation probability ≥ shortfall",
    };
    match &c.power {
        Some(p) => json!({
            "shortfall": p.shortfall,
            "relative": c.bound().map(|b| p.shortfall / b.approx()),
            "probability": POWER_PROBABILITY,
            "level": p.level,
            "against": what,
        }),
        None => json!({
            "shortfall": null,
            "probability": POWER_PROBABILITY,
            "against": what,
            "note": "no shortfall is detected with probability ≥ 0.9 at the strictest Holm level α/m with these trials (or the row is vacuous, empty or exact)",
        }),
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
        "test": c.test.as_str(),
        "interval": c.interval.map(|i| json!({"lo": i.lo, "hi": i.hi, "level": i.level, "kind": i.kind})),
        // Deprecated (one release): the interval's ends.
        "ci": c.interval.map(|i| vec![i.lo, i.hi]),
        "power": power_json(c),
        "level": if c.level.is_nan() { Value::Null } else { json!(c.level) },
        "pvalue_hi": c.p_upper,
        "log_e": c.log_e,
        "verdict": c.verdict,
        "verdict_alias": c.verdict.alias(),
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
                // More than 128 bits of numerator and denominator is more than 16 digits:
                // not worth a decimal conversion of a 10⁴-bit fraction to find out.
                Some(r) if crate::exact::certified::rational_bits(r) > 128 => {
                    format!("exact ≈ {approx}")
                }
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

/// The cells of a row in the human report's table.
fn cells(c: &Check) -> [String; 8] {
    let emp = match c.interval {
        Some(i) => format!("{}/{} [{:.3e}, {:.3e}]", c.successes, c.trials, i.lo, i.hi),
        None => format!("{}/{}", c.successes, c.trials),
    };
    [
        c.claim.clone(),
        c.agent.map(|a| a.to_string()).unwrap_or_else(|| "-".into()),
        c.stratum.clone().unwrap_or_else(|| "-".into()),
        short(c),
        emp,
        c.test.as_str().to_string(),
        c.verdict.to_string().to_uppercase(),
        match (&c.power, &c.tightness_log10, &c.trials_needed) {
            (_, _, Some(n)) => format!("needs ≈ {} trials", n.sci_hi(2)),
            (Some(p), Some(t), _) => format!("δ ≥ {:.2e}; {t:.1} dec", p.shortfall),
            (Some(p), None, _) => format!("δ ≥ {:.2e}", p.shortfall),
            (None, Some(t), _) => format!("{t:.1} dec"),
            _ => "-".into(),
        },
    ]
}

impl CheckReport {
    /// Assemble.
    pub fn new(alpha: f64, family_size: usize, scenarios: Vec<ScenarioReport>) -> Self {
        Self {
            alpha,
            family_size,
            scenarios,
        }
    }

    /// Whether some check is refuted (exit status 1).
    pub fn any_refuted(&self) -> bool {
        self.scenarios.iter().any(ScenarioReport::any_refuted)
    }

    /// Alias of [`CheckReport::any_refuted`] (one release).
    pub fn any_violated(&self) -> bool {
        self.any_refuted()
    }

    /// The JSON object of `jamcheck check --json`.
    pub fn to_json(&self) -> Value {
        self.json_with(Value::Array(self.rows().map(check_json).collect()))
    }

    /// `serde_json::to_string_pretty(&self.to_json())` written to `w` row by row: the same
    /// bytes, holding one row's JSON at a time instead of all of them (≈ 10 KB per row as
    /// values, 20 rows per agent).
    ///
    /// # Errors
    /// The writer's.
    pub fn write_json(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        let rows: Vec<&Check> = self.rows().collect();
        crate::output::json::write_pretty_with_list(
            w,
            &self.json_with(Value::String(crate::output::json::placeholder("checks"))),
            "checks",
            &rows,
            |c| check_json(c),
            &|| self.to_json(),
        )
    }

    /// Every row, scenario by scenario.
    fn rows(&self) -> impl Iterator<Item = &Check> {
        self.scenarios.iter().flat_map(|s| s.checks.iter())
    }

    /// The JSON object with `checks` as its rows.
    fn json_with(&self, checks: Value) -> Value {
        let seed = self.scenarios.first().map(|s| s.seed);
        json!({
            "seed": seed,
            "alpha": self.alpha,
            "family_alpha": self.alpha,
            "family_size": self.family_size,
            "refuted": self.any_refuted(),
            "violated": self.any_refuted(),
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
            "checks": checks,
        })
    }

    /// The human report.
    pub fn to_human(&self) -> String {
        let mut out = Vec::new();
        // (a Vec takes every write)
        let _ = self.write_human(&mut out);
        String::from_utf8(out).unwrap_or_default()
    }

    /// [`CheckReport::to_human`] written to `w` row by row: the same bytes, with one row's
    /// cells held at a time (each table is formatted twice: once for its column widths, then
    /// line by line).
    ///
    /// # Errors
    /// The writer's.
    pub fn write_human(&self, w: &mut dyn std::io::Write) -> std::io::Result<()> {
        for s in &self.scenarios {
            write!(
                w,
                "\n== {} (attack: {}, {} replicates, seeds {}..{}, Proposition 3 with N = {}, M = {}) ==\n",
                s.name,
                s.attack,
                s.replicates,
                s.seed,
                s.seed.wrapping_add(s.replicates.saturating_sub(1)),
                s.windows.0,
                s.windows.1
            )?;
            if !s.outside.is_empty() {
                writeln!(
                    w,
                    "outside the paper's hypotheses: {}",
                    s.outside.join("; ")
                )?;
            }
            let header = [
                "claim",
                "agent",
                "stratum",
                "bound",
                "empirical (k/n, interval)",
                "test",
                "verdict",
                "power / tightness",
            ]
            .map(String::from);
            let mut width = header.each_ref().map(|h| h.chars().count());
            for c in &s.checks {
                for (most, cell) in width.iter_mut().zip(cells(c).iter()) {
                    *most = (*most).max(cell.chars().count());
                }
            }
            let mut l = String::new();
            let mut line = |cells: &[String]| -> std::io::Result<()> {
                l.clear();
                for (i, c) in cells.iter().enumerate() {
                    l.push_str(c);
                    l.push_str(&" ".repeat(width[i] - c.chars().count() + 2));
                }
                w.write_all(l.trim_end().as_bytes())?;
                w.write_all(b"\n")
            };
            line(&header)?;
            for c in &s.checks {
                line(&cells(c))?;
            }
            for c in s.checks.iter().filter(|c| {
                !matches!(
                    c.verdict,
                    Verdict::Consistent | Verdict::Vacuous | Verdict::Certified
                )
            }) {
                writeln!(
                    w,
                    "  {} {}{}: {}",
                    c.claim,
                    c.agent.map(|a| format!("agent {a} ")).unwrap_or_default(),
                    c.stratum.clone().unwrap_or_default(),
                    c.note
                )?;
                if let Kind::Pathwise {
                    counterexample: Some(ce),
                    ..
                } = &c.kind
                {
                    writeln!(
                        w,
                        "    counterexample: replicate {} — replay with `jamcheck simulate --seed {}` (t ≈ {:.6}, agent {}): {}",
                        ce.replicate,
                        ce.seed,
                        ce.time,
                        ce.agent.map(|a| a.to_string()).unwrap_or_else(|| "-".into()),
                        ce.detail
                    )?;
                }
            }
            if let Some(c) = &s.consensus {
                writeln!(
                    w,
                    "consensus time t_C over {} runs: mean {:.4} (t-interval ≈ [{:.4}, {:.4}]), sd {:.4}, min/median/max {:.4}/{:.4}/{:.4}",
                    c.n, c.mean, c.mean_ci.0, c.mean_ci.1, c.sd, c.quantiles[0], c.quantiles[2], c.quantiles[4]
                )?;
            }
        }
        w.write_all(self.summary().as_bytes())
    }

    /// The closing summary: one line per scenario counting its verdicts, the vocabulary, the
    /// overall line (seeds, the family, refuted or not) and the exit status (`--quiet` prints
    /// only this).
    pub fn summary(&self) -> String {
        let mut out = String::from("\nsummary:\n");
        for s in &self.scenarios {
            let count = |v: Verdict| s.checks.iter().filter(|c| c.verdict == v).count();
            out.push_str(&format!(
                "  {:<24} {} refuted, {} certified, {} consistent, {} vacuous, {} inconclusive\n",
                s.name,
                count(Verdict::Refuted),
                count(Verdict::Certified),
                count(Verdict::Consistent),
                count(Verdict::Vacuous),
                count(Verdict::Inconclusive)
            ));
        }
        let refuted = self.any_refuted();
        out.push_str(
            "verdicts: certified (exact computation) | refuted (evidence passes α, or an exact \
             counterexample) | consistent (not refuted; δ = the shortfall detected w.p. ≥ 0.9) | \
             vacuous (no outcome could refute it) | inconclusive\n",
        );
        out.push_str(&format!(
            "\nseed: {} | family α = {} over m = {} hypotheses (Holm, every scenario of this run) | {}\n",
            self.scenarios
                .iter()
                .map(|s| format!("{}={}", s.name, s.seed))
                .collect::<Vec<_>>()
                .join(", "),
            self.alpha,
            self.family_size,
            if refuted {
                "SOME CLAIM IS REFUTED"
            } else {
                "no claim refuted"
            }
        ));
        out.push_str(&format!("exit status {}\n", u8::from(refuted)));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::{check_suite, CheckConfig, Counterexample};

    /// The human report as `to_human` built it before it was written row by row (the
    /// reference of `write_human`).
    fn whole_human(report: &CheckReport) -> String {
        let mut out = String::new();
        for s in &report.scenarios {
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
                "empirical (k/n, interval)",
                "test",
                "verdict",
                "power / tightness",
            ];
            let mut rows: Vec<[String; 8]> = Vec::new();
            for c in &s.checks {
                let emp = match c.interval {
                    Some(i) => format!("{}/{} [{:.3e}, {:.3e}]", c.successes, c.trials, i.lo, i.hi),
                    None => format!("{}/{}", c.successes, c.trials),
                };
                rows.push([
                    c.claim.clone(),
                    c.agent.map(|a| a.to_string()).unwrap_or_else(|| "-".into()),
                    c.stratum.clone().unwrap_or_else(|| "-".into()),
                    short(c),
                    emp,
                    c.test.as_str().to_string(),
                    c.verdict.to_string().to_uppercase(),
                    match (&c.power, &c.tightness_log10, &c.trials_needed) {
                        (_, _, Some(n)) => format!("needs ≈ {} trials", n.sci_hi(2)),
                        (Some(p), Some(t), _) => format!("δ ≥ {:.2e}; {t:.1} dec", p.shortfall),
                        (Some(p), None, _) => format!("δ ≥ {:.2e}", p.shortfall),
                        (None, Some(t), _) => format!("{t:.1} dec"),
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
            for c in s.checks.iter().filter(|c| {
                !matches!(
                    c.verdict,
                    Verdict::Consistent | Verdict::Vacuous | Verdict::Certified
                )
            }) {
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
        out.push_str(&report.summary());
        out
    }

    /// The human report written row by row is the one built whole: for a suite's report, and
    /// with a refuted row, an inconclusive one and a pathwise counterexample (the notes under
    /// the table), wider cells than any other, a scenario outside the hypotheses, and a
    /// scenario without rows.
    #[test]
    fn written_row_by_row_is_the_report_built_whole() {
        let scenarios = ["nonvacuous", "worst-case"].map(|p| Scenario::preset(p, false).unwrap());
        let cfg = CheckConfig {
            replicates: 4,
            ..CheckConfig::default()
        };
        let mut report = check_suite(&scenarios, &cfg).unwrap();
        assert_eq!(whole_human(&report), report.to_human());
        let rows = &mut report.scenarios[0].checks;
        rows[0].verdict = Verdict::Refuted;
        rows[1].verdict = Verdict::Inconclusive;
        rows[1].claim = "a claim with a name far wider than every other cell of its column".into();
        let path = rows
            .iter_mut()
            .find(|c| matches!(c.kind, Kind::Pathwise { .. }))
            .unwrap();
        path.verdict = Verdict::Refuted;
        if let Kind::Pathwise { counterexample, .. } = &mut path.kind {
            *counterexample = Some(Counterexample {
                replicate: 3,
                seed: 7,
                time: 0.125,
                agent: Some(2),
                detail: "V rose".into(),
            });
        }
        report.scenarios[1].outside = vec!["Δ too long".into(), "γ = 0".into()];
        report.scenarios[1].checks.clear();
        let text = report.to_human();
        assert!(text.contains("counterexample: replicate 3") && text.contains("Δ too long"));
        assert_eq!(whole_human(&report), text);
    }
}
