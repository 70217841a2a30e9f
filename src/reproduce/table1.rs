//! Table 1 (TableForMcandSc): mean m_C and standard deviation s_C of the consensus time under
//! the periodic attacks of eq:example_attacks, for ρ ∈ {0.2, 0.5, 0.8} × σ ∈ {10, 10³, 10⁵}.
//!
//! ```text
//! aₖ = k/σ + (1 − ρ)/σ,  τₖ = ρ/σ      (Assumption 1 holds iff κ ≥ ρ(1 − ρ)/σ; κ = 0.2 does)
//! t_C(j) = inf{t : x(t) ∈ D_ε}, j = 1..R;  m_C = mean, s_C = sd
//! ```
//! On `paper-deterministic` (Δⁱ = 0.001 + 0.0001(i + 1), Tⁱ = Δⁱ/1.01, ε = 0.02) with its attack
//! replaced. The shape statistics the paper's discussion rests on:
//!
//! - **rising in ρ**: m_C(ρ₂) − m_C(ρ₁) per σ, in units of its standard error
//!   √(s₁²/n₁ + s₂²/n₂);
//! - **flat in σ**: per ρ, max_σ m_C / min_σ m_C;
//! - **(1 − ρ)·m_C nearly constant**: per cell, and per σ its max/min over ρ (the paper's
//!   σ = 10 column gives 0.914, 0.911, 0.906).
use super::paper;
use super::plot::{grouped_bars, Bar};
use super::{csv, preset, ratio, Options, Output, Progress, ReproduceError};
use crate::attack::AttackSpec;
use crate::params::DurationBound;
use crate::scenario::run_f64;
use crate::scenario::Scenario;
use crate::sim::RunOptions;
use crate::stats::Summary;
use num_rational::BigRational;
use rayon::prelude::*;
use serde_json::json;

/// The κ of every cell (the preset's; ≥ ρ(1 − ρ)/σ for all cells).
pub fn kappa() -> BigRational {
    ratio(1, 5)
}

/// ρ of the rows, exactly.
pub fn rhos() -> Vec<BigRational> {
    vec![ratio(1, 5), ratio(1, 2), ratio(4, 5)]
}

/// σ of the columns, exactly.
pub fn sigmas() -> Vec<BigRational> {
    vec![ratio(10, 1), ratio(1000, 1), ratio(100_000, 1)]
}

/// `paper-deterministic` with the periodic attack (κ, ρ, σ) of eq:example_attacks.
///
/// # Errors
/// [`ReproduceError::Param`] when ρ ∉ (0, 1) or κ < 0.
pub fn periodic_scenario(
    kappa: &BigRational,
    rho: &BigRational,
    sigma: &BigRational,
) -> Result<Scenario, ReproduceError> {
    let s = preset("paper-deterministic")?.with_attack(AttackSpec::Periodic {
        bound: DurationBound::new(kappa.clone(), rho.clone())?,
        sigma: sigma.clone(),
    })?;
    Ok(s.with_name(format!(
        "paper-deterministic/periodic(rho={rho}, sigma={sigma})"
    )))
}

/// One cell: the consensus times of R replicates (None: not reached by the horizon).
#[derive(Debug, Clone)]
pub struct Cell {
    /// ρ.
    pub rho: f64,
    /// σ.
    pub sigma: f64,
    /// t_C per replicate r (seed S + r).
    pub times: Vec<Option<f64>>,
    /// Attempts per replicate (all agents, until settling).
    pub attempts: Vec<u64>,
}

impl Cell {
    /// The reached consensus times.
    pub fn reached(&self) -> Vec<f64> {
        self.times.iter().flatten().copied().collect()
    }

    /// m_C, s_C over the reached runs.
    pub fn summary(&self) -> Option<Summary> {
        Summary::of(&self.reached(), 0.05)
    }

    /// (m_C, standard error of m_C, n).
    fn mean_se(&self) -> Option<(f64, f64, usize)> {
        self.summary()
            .map(|s| (s.mean, s.sd / (s.n as f64).sqrt(), s.n))
    }
}

/// The simulated table: `cells[row ρ][column σ]`.
#[derive(Debug, Clone)]
pub struct Table {
    /// Rows by ρ, columns by σ.
    pub cells: Vec<Vec<Cell>>,
    /// R.
    pub runs: u64,
    /// S.
    pub seed: u64,
}

/// Simulate every (ρ, σ) cell with R replicates (seeds S + r), in parallel; the result does not
/// depend on the number of threads.
///
/// # Errors
/// [`ReproduceError`] for an invalid cell.
pub fn simulate(
    rhos: &[BigRational],
    sigmas: &[BigRational],
    runs: u64,
    seed: u64,
    progress: &dyn Progress,
) -> Result<Table, ReproduceError> {
    let k = kappa();
    let mut scenarios = Vec::new();
    for r in rhos {
        for s in sigmas {
            scenarios.push(periodic_scenario(&k, r, s)?);
        }
    }
    let tasks: Vec<(usize, u64)> = (0..scenarios.len())
        .flat_map(|c| (0..runs).map(move |r| (c, r)))
        .collect();
    progress.begin("table1", tasks.len() as u64);
    let cfg = RunOptions::default();
    let results: Vec<(Option<f64>, u64)> = tasks
        .par_iter()
        .map(|&(c, r)| {
            let out = run_f64(&scenarios[c], seed.wrapping_add(r), &cfg);
            progress.tick();
            (out.t_consensus, out.attempts.iter().sum())
        })
        .collect();
    progress.end();
    let to_f = crate::exact::scalar::ratio_to_f64;
    let mut cells = Vec::new();
    for (i, r) in rhos.iter().enumerate() {
        let mut row = Vec::new();
        for (j, s) in sigmas.iter().enumerate() {
            let c = i * sigmas.len() + j;
            let slice = &results[c * runs as usize..(c + 1) * runs as usize];
            row.push(Cell {
                rho: to_f(r),
                sigma: to_f(s),
                times: slice.iter().map(|x| x.0).collect(),
                attempts: slice.iter().map(|x| x.1).collect(),
            });
        }
        cells.push(row);
    }
    Ok(Table { cells, runs, seed })
}

/// The shape statistics of a table of m_C values (`m[row ρ][column σ]`).
#[derive(Debug, Clone, PartialEq)]
pub struct Shape {
    /// Per ρ row: max_σ m_C / min_σ m_C.
    pub sigma_ratio: Vec<f64>,
    /// Per cell: (1 − ρ)·m_C.
    pub scaled: Vec<Vec<f64>>,
    /// Per σ column: max_ρ (1 − ρ)m_C / min_ρ (1 − ρ)m_C.
    pub scaled_ratio: Vec<f64>,
}

/// Shape statistics of m_C values with the rows' ρ.
pub fn shape(rho: &[f64], m: &[Vec<f64>]) -> Shape {
    let ratio_of = |v: &[f64]| {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        hi / lo
    };
    let scaled: Vec<Vec<f64>> = m
        .iter()
        .zip(rho)
        .map(|(row, r)| row.iter().map(|x| (1.0 - r) * x).collect())
        .collect();
    let cols = m.first().map_or(0, Vec::len);
    Shape {
        sigma_ratio: m.iter().map(|row| ratio_of(row)).collect(),
        scaled_ratio: (0..cols)
            .map(|j| ratio_of(&scaled.iter().map(|row| row[j]).collect::<Vec<_>>()))
            .collect(),
        scaled,
    }
}

/// The increase of m_C from row ρᵢ to ρᵢ₊₁ in column σⱼ: (difference, difference / its
/// standard error). `rises[i][j]`.
pub fn rises(t: &Table) -> Vec<Vec<(f64, f64)>> {
    (0..t.cells.len().saturating_sub(1))
        .map(|i| {
            (0..t.cells[i].len())
                .map(
                    |j| match (t.cells[i][j].mean_se(), t.cells[i + 1][j].mean_se()) {
                        (Some((m1, e1, n1)), Some((m2, e2, n2))) => {
                            let d = m2 - m1;
                            let se = (e1 * e1 + e2 * e2).sqrt();
                            // One run has no standard error, and no spread gives none either:
                            // z is undefined then, not astronomically large.
                            if n1 < 2 || n2 < 2 || se.is_nan() || se <= 0.0 {
                                (d, f64::NAN)
                            } else {
                                (d, d / se)
                            }
                        }
                        _ => (f64::NAN, f64::NAN),
                    },
                )
                .collect()
        })
        .collect()
}

fn sigma_name(s: f64) -> String {
    [(1e1, "10"), (1e3, "10³"), (1e5, "10⁵")]
        .iter()
        .find(|(v, _)| *v == s)
        .map_or_else(|| format!("{s}"), |(_, name)| (*name).to_string())
}

/// Experiment `table1`.
///
/// # Errors
/// [`ReproduceError`].
pub fn run(opts: &Options<'_>) -> Result<Output, ReproduceError> {
    let table = simulate(&rhos(), &sigmas(), opts.runs, opts.seed, opts.progress)?;
    report(&table)
}

/// Text, JSON, CSV and the grouped chart of a simulated table (with the paper's 3 × 3 layout).
///
/// # Errors
/// [`ReproduceError::Plot`].
pub fn report(table: &Table) -> Result<Output, ReproduceError> {
    let rho: Vec<f64> = table.cells.iter().map(|r| r[0].rho).collect();
    let sig: Vec<f64> = table.cells[0].iter().map(|c| c.sigma).collect();
    let m: Vec<Vec<f64>> = table
        .cells
        .iter()
        .map(|r| {
            r.iter()
                .map(|c| c.summary().map_or(f64::NAN, |s| s.mean))
                .collect()
        })
        .collect();
    let sd: Vec<Vec<f64>> = table
        .cells
        .iter()
        .map(|r| {
            r.iter()
                .map(|c| c.summary().map_or(f64::NAN, |s| s.sd))
                .collect()
        })
        .collect();
    let ours = shape(&rho, &m);
    let paper_m: Vec<Vec<f64>> = paper::TABLE1
        .iter()
        .map(|r| r.iter().map(|c| c.0).collect())
        .collect();
    let theirs = shape(&paper::TABLE1_RHO, &paper_m);
    let rise = rises(table);
    let same_layout = rho == paper::TABLE1_RHO && sig == paper::TABLE1_SIGMA;
    let paper_cell = |i: usize, j: usize| same_layout.then(|| paper::TABLE1[i][j]);

    let mut text = format!(
        "Table 1 (TableForMcandSc): t_C under the periodic attack eq:example_attacks, κ = 0.2, \
         on paper-deterministic; {} runs per cell, seeds {}..{}\n\n",
        table.runs,
        table.seed,
        table.seed.wrapping_add(table.runs.saturating_sub(1))
    );
    text.push_str("         ");
    for s in &sig {
        text.push_str(&format!("│ {:^31} ", format!("σ = {}", sigma_name(*s))));
    }
    text.push_str("\n  ρ      ");
    for _ in &sig {
        text.push_str("│   m_C    s_C  │ paper m_C  s_C ");
    }
    text.push('\n');
    for (i, r) in rho.iter().enumerate() {
        text.push_str(&format!("  {r:<6} "));
        for j in 0..sig.len() {
            let (pm, ps) = paper_cell(i, j)
                .map(|(a, b)| (format!("{a:.3}"), format!("{b:.3}")))
                .unwrap_or_default();
            text.push_str(&format!(
                "│ {:>6.3} {:>6.3} │ {:>9} {:>5} ",
                m[i][j], sd[i][j], pm, ps
            ));
        }
        text.push('\n');
    }
    let unreached: usize = table
        .cells
        .iter()
        .flatten()
        .map(|c| c.times.iter().filter(|t| t.is_none()).count())
        .sum();
    text.push_str(&format!(
        "\n  runs not reaching D_ε by the horizon: {unreached}\n\nShape (ours | paper's):\n"
    ));
    for (i, r) in rho.iter().enumerate() {
        text.push_str(&format!(
            "  flat in σ:   ρ = {r}: max/min of m_C over σ = {:.3} | {}\n",
            ours.sigma_ratio[i],
            if same_layout {
                format!("{:.3}", theirs.sigma_ratio[i])
            } else {
                "-".into()
            }
        ));
    }
    for i in 0..rise.len() {
        for (j, s) in sig.iter().enumerate() {
            let (d, z) = rise[i][j];
            let z = if z.is_finite() {
                format!("{z:.0} standard errors")
            } else {
                let n = |k: usize| table.cells[k][j].mean_se().map_or(0, |m| m.2);
                if n(i).min(n(i + 1)) < 2 {
                    "n/a (one run)".to_string()
                } else {
                    "n/a (no spread)".to_string()
                }
            };
            text.push_str(&format!(
                "  rising in ρ: σ = {}: m_C(ρ={}) − m_C(ρ={}) = {d:+.3} ({z})\n",
                sigma_name(*s),
                rho[i + 1],
                rho[i]
            ));
        }
    }
    for (j, s) in sig.iter().enumerate() {
        let col: Vec<String> = (0..rho.len())
            .map(|i| format!("{:.3}", ours.scaled[i][j]))
            .collect();
        let pcol: Vec<String> = if same_layout {
            (0..rho.len())
                .map(|i| format!("{:.3}", theirs.scaled[i][j]))
                .collect()
        } else {
            vec![]
        };
        text.push_str(&format!(
            "  (1 − ρ)·m_C: σ = {}: {} (max/min {:.3}) | {} (max/min {:.3})\n",
            sigma_name(*s),
            col.join(", "),
            ours.scaled_ratio[j],
            pcol.join(", "),
            theirs.scaled_ratio[j]
        ));
    }

    let cells_json: Vec<serde_json::Value> = table
        .cells
        .iter()
        .enumerate()
        .flat_map(|(i, row)| {
            row.iter().enumerate().map(move |(j, c)| {
                let s = c.summary();
                json!({
                    "rho": c.rho,
                    "sigma": c.sigma,
                    "runs": c.times.len(),
                    "reached": c.reached().len(),
                    "m_C": s.as_ref().map(|s| s.mean),
                    "s_C": s.as_ref().map(|s| s.sd),
                    "mean_ci95": s.as_ref().map(|s| [s.mean_ci.0, s.mean_ci.1]),
                    "one_minus_rho_m_C": s.as_ref().map(|s| (1.0 - c.rho) * s.mean),
                    "mean_attempts": c.attempts.iter().sum::<u64>() as f64 / c.attempts.len().max(1) as f64,
                    "paper": paper_cell(i, j).map(|(pm, ps)| json!({"m_C": pm, "s_C": ps})),
                })
            })
        })
        .collect();
    let summary = json!({
        "experiment": "table1",
        "paper_ref": "TableForMcandSc",
        "scenario": "paper-deterministic with attack eq:example_attacks",
        "kappa": 0.2,
        "runs": table.runs,
        "seed": table.seed,
        "cells": cells_json,
        "unreached": unreached,
        "shape": {
            "sigma_max_over_min": ours.sigma_ratio,
            "one_minus_rho_m_C": ours.scaled,
            "one_minus_rho_m_C_max_over_min": ours.scaled_ratio,
            "rise_in_rho": rise.iter().map(|r| r.iter().map(|(d, z)| json!({"diff": d, "z": z})).collect::<Vec<_>>()).collect::<Vec<_>>(),
            "paper": same_layout.then(|| json!({
                "sigma_max_over_min": theirs.sigma_ratio,
                "one_minus_rho_m_C": theirs.scaled,
                "one_minus_rho_m_C_max_over_min": theirs.scaled_ratio,
            })),
        },
    });

    let runs_csv = csv(
        "rho,sigma,run,seed,t_consensus,attempts",
        table.cells.iter().flatten().flat_map(|c| {
            c.times
                .iter()
                .zip(&c.attempts)
                .enumerate()
                .map(move |(r, (t, a))| {
                    format!(
                        "{},{},{r},{},{},{a}",
                        c.rho,
                        c.sigma,
                        table.seed.wrapping_add(r as u64),
                        t.map(|t| t.to_string()).unwrap_or_default()
                    )
                })
        }),
    );
    let summary_csv = csv(
        "rho,sigma,runs,reached,m_C,s_C,one_minus_rho_m_C,paper_m_C,paper_s_C",
        table.cells.iter().enumerate().flat_map(|(i, row)| {
            row.iter().enumerate().map(move |(j, c)| {
                let s = c.summary();
                let p = paper_cell(i, j);
                format!(
                    "{},{},{},{},{},{},{},{},{}",
                    c.rho,
                    c.sigma,
                    c.times.len(),
                    c.reached().len(),
                    s.as_ref().map(|s| s.mean.to_string()).unwrap_or_default(),
                    s.as_ref().map(|s| s.sd.to_string()).unwrap_or_default(),
                    s.as_ref()
                        .map(|s| ((1.0 - c.rho) * s.mean).to_string())
                        .unwrap_or_default(),
                    p.map(|p| p.0.to_string()).unwrap_or_default(),
                    p.map(|p| p.1.to_string()).unwrap_or_default(),
                )
            })
        }),
    );
    let groups: Vec<Vec<Bar>> = (0..rho.len())
        .map(|i| {
            (0..sig.len())
                .map(|j| Bar {
                    value: if m[i][j].is_finite() { m[i][j] } else { 0.0 },
                    error: if sd[i][j].is_finite() { sd[i][j] } else { 0.0 },
                    reference: paper_cell(i, j).map(|p| p.0),
                    note: None,
                })
                .collect()
        })
        .collect();
    let svg = grouped_bars(
        (820, 500),
        &format!(
            "Table 1: mean consensus time m_C under periodic attacks (κ = 0.2, {} runs per bar)",
            table.runs
        ),
        "m_C (time units), error bar ± s_C",
        &rho.iter().map(|r| format!("ρ = {r}")).collect::<Vec<_>>(),
        &sig.iter()
            .map(|s| format!("σ = {} (ours)", sigma_name(*s)))
            .collect::<Vec<_>>(),
        &groups,
        "paper's m_C (its topology, not ours)",
    )
    .map_err(ReproduceError::Plot)?;
    Ok(Output {
        experiment: super::Experiment::Table1,
        summary,
        text,
        files: vec![
            ("table1.csv".into(), runs_csv),
            ("table1-summary.csv".into(), summary_csv),
            ("table1.svg".into(), svg),
        ],
    })
}
