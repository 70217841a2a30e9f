//! `jamcheck reproduce`: the paper's section sec:Numerical-Examples as experiments with data,
//! summaries and SVG figures.
//!
//! | experiment | paper | module |
//! |---|---|---|
//! | `table1` | TableForMcandSc: m_C, s_C under eq:example_attacks | [`table1`] |
//! | `fig5` | fig:agent-states-deterministic-attack | [`fig5`] |
//! | `fig6` | fig:agent-states-wiser-attack | [`fig6`] |
//! | `fig7` | figure:rho-effect | [`fig7`] |
//! | `hold` | the last Remark: Tⁱ = Δⁱ/2.1 against Δⁱ/1.01 | [`hold`] |
//! | `baseline` | the Remarks on self-triggering (senejohnny_2015, de_persis_ternary_2013) | [`baseline`] |
//! | `tightness` | Lemma:Positive-prob against c^γ/γ!, p_det⁺ and the worst case V_M | [`tightness`] |
//! | `targeted` | eq:wiser-h-tau-1 aimed at k of n agents, Theorem:consensus-wiser in practice | [`targeted`] |
//!
//! Every experiment returns an [`Output`]: a JSON summary, a text report, and named files (CSV
//! data and SVG figures) that the caller writes with [`crate::output::write_atomic`]. Monte Carlo replicates
//! use seeds S + r and run in parallel with rayon; results are collected in replicate order, so
//! they do not depend on the number of threads. The paper's own numbers, used only as
//! reference values beside ours, are in [`paper`].
//!
//! Our topology and initial states stand in for the paper's fig:network_topology, which we do
//! not have (see the presets), so absolute numbers differ from the paper's; the comparisons
//! are about shape (how t_C moves with ρ, σ, κ and Tⁱ).
pub mod baseline;
pub mod fig5;
pub mod fig6;
pub mod fig7;
pub mod hold;
pub mod paper;
pub mod plot;
pub mod table1;
pub mod targeted;
pub mod tightness;
pub mod trace;

use crate::scenario::{Scenario, ScenarioError};
use num_rational::BigRational;
use std::fmt;
use std::str::FromStr;

/// One experiment of the numerical section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Experiment {
    /// Table 1 (TableForMcandSc).
    Table1,
    /// Figure 5 (fig:agent-states-deterministic-attack).
    Fig5,
    /// Figure 6 (fig:agent-states-wiser-attack).
    Fig6,
    /// Figure 7 (figure:rho-effect).
    Fig7,
    /// The remark on Tⁱ.
    Hold,
    /// The self-triggered baseline and the pinpoint attacker.
    Baseline,
    /// log10 of the window bounds against ρ, with the worst case and the optimal attacker.
    Tightness,
    /// The communication-aware attack aimed at k of the n agents.
    Targeted,
}

impl Experiment {
    /// Every experiment, in the order `all` runs them.
    pub const ALL: [Experiment; 8] = [
        Experiment::Table1,
        Experiment::Fig5,
        Experiment::Fig6,
        Experiment::Fig7,
        Experiment::Hold,
        Experiment::Baseline,
        Experiment::Tightness,
        Experiment::Targeted,
    ];

    /// The command-line name (also the file stem of its outputs).
    pub fn name(self) -> &'static str {
        match self {
            Self::Table1 => "table1",
            Self::Fig5 => "fig5",
            Self::Fig6 => "fig6",
            Self::Fig7 => "fig7",
            Self::Hold => "hold",
            Self::Baseline => "baseline",
            Self::Tightness => "tightness",
            Self::Targeted => "targeted",
        }
    }
}

impl FromStr for Experiment {
    type Err = ReproduceError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .iter()
            .copied()
            .find(|e| e.name() == s)
            .ok_or_else(|| ReproduceError::UnknownExperiment(s.to_string()))
    }
}

/// Why an experiment could not run.
#[derive(Debug)]
pub enum ReproduceError {
    /// No experiment has that name.
    UnknownExperiment(String),
    /// A preset or a derived scenario is invalid.
    Scenario(ScenarioError),
    /// A parameter of a derived scenario breaks a hypothesis.
    Param(crate::params::ParamError),
    /// A figure could not be drawn.
    Plot(String),
}

impl fmt::Display for ReproduceError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::UnknownExperiment(s) => write!(
                f,
                "unknown experiment {s:?}; the experiments are {} and all",
                Experiment::ALL.map(Experiment::name).join(", ")
            ),
            // The cause is the error's source(): `{:#}` (anyhow) prints it after the colon.
            Self::Scenario(_) => write!(f, "scenario"),
            Self::Param(_) => write!(f, "parameter"),
            Self::Plot(e) => write!(f, "plot: {e}"),
        }
    }
}

impl std::error::Error for ReproduceError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Scenario(e) => Some(e),
            Self::Param(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ScenarioError> for ReproduceError {
    fn from(e: ScenarioError) -> Self {
        Self::Scenario(e)
    }
}

impl From<crate::params::ParamError> for ReproduceError {
    fn from(e: crate::params::ParamError) -> Self {
        Self::Param(e)
    }
}

pub use crate::output::{NoProgress, Progress};

/// How to run the experiments.
pub struct Options<'a> {
    /// Monte Carlo replicates per cell (Table 1; the hold and fig7 seed sweeps use at most
    /// [`Options::few_seeds`] of them).
    pub runs: u64,
    /// First seed S (replicate r uses S + r); the presets' seed is 1.
    pub seed: u64,
    /// Where sweeps report progress.
    pub progress: &'a dyn Progress,
}

impl Options<'_> {
    /// The number of seeds of the error bars of fig7 and of the hold remark: min(runs, 10).
    pub fn few_seeds(&self) -> u64 {
        self.runs.clamp(1, 10)
    }
}

impl Default for Options<'static> {
    fn default() -> Self {
        Self {
            runs: 50,
            seed: 1,
            progress: &NoProgress,
        }
    }
}

/// What an experiment produced.
#[derive(Debug, Clone)]
pub struct Output {
    /// The experiment.
    pub experiment: Experiment,
    /// The machine-readable summary (written as `<name>.json`).
    pub summary: serde_json::Value,
    /// The human-readable report.
    pub text: String,
    /// Data and figures: (file name, contents).
    pub files: Vec<(String, String)>,
}

/// Run one experiment.
///
/// # Errors
/// [`ReproduceError`] when a preset or a derived scenario is invalid or a figure fails.
pub fn run(exp: Experiment, opts: &Options<'_>) -> Result<Output, ReproduceError> {
    match exp {
        Experiment::Table1 => table1::run(opts),
        Experiment::Fig5 => fig5::run(opts),
        Experiment::Fig6 => fig6::run(opts),
        Experiment::Fig7 => fig7::run(opts),
        Experiment::Hold => hold::run(opts),
        Experiment::Baseline => baseline::run(opts),
        Experiment::Tightness => tightness::run(opts),
        Experiment::Targeted => targeted::run(opts),
    }
}

/// p/q exactly.
pub(crate) fn ratio(p: i64, q: i64) -> BigRational {
    BigRational::new(p.into(), q.into())
}

/// A preset (always within the hypotheses).
pub(crate) fn preset(name: &str) -> Result<Scenario, ReproduceError> {
    Ok(Scenario::preset(name, false)?)
}

/// Format an optional time.
pub(crate) fn fmt_time(t: Option<f64>) -> String {
    t.map_or_else(|| "not reached".to_string(), |t| format!("{t:.3}"))
}

/// A CSV document from a header and rows.
pub(crate) fn csv(header: &str, rows: impl IntoIterator<Item = String>) -> String {
    let mut s = String::from(header);
    s.push('\n');
    for r in rows {
        s.push_str(&r);
        s.push('\n');
    }
    s
}
