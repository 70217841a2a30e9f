//! Scenario-level entry points: one replicate with a seed, in `f64` or exactly.
use super::engine::{simulate, Outcome, RunOptions, System};
use crate::exact::Scalar;
use crate::protocol::{ProtocolKind, RandomizedAttempts, SelfTriggered};
use crate::scenario::Scenario;
use num_rational::BigRational;

/// What to record in a scenario run (the number type is chosen by the entry point).
#[derive(Debug, Clone)]
pub struct RunConfig {
    /// Record φ̂ per Δ̂ⁱ-window and the budget at each window start.
    pub record_windows: bool,
    /// Keep simulating attempts and the attack after settling, up to the horizon.
    pub continue_after_settle: bool,
    /// Record trajectories.
    pub trace: bool,
    /// Override the scenario's horizon.
    pub horizon: Option<BigRational>,
    /// Keep at most this many violations per claim.
    pub max_violations_per_claim: usize,
}

impl Default for RunConfig {
    fn default() -> Self {
        Self {
            record_windows: false,
            continue_after_settle: false,
            trace: false,
            horizon: None,
            max_violations_per_claim: 100,
        }
    }
}

impl Scenario {
    /// The deterministic data of the scenario in the number type S.
    pub fn system<S: Scalar>(&self) -> System<S> {
        System {
            graph: self.graph.clone(),
            x0: self.x0.iter().map(S::from_ratio).collect(),
            deltas: self.deltas.iter().map(S::from_ratio).collect(),
            holds: self.holds.iter().map(S::from_ratio).collect(),
            epsilon: S::from_ratio(&self.epsilon),
            gammas: self.gammas(),
        }
    }
}

/// One replicate of `scenario` with `seed` in the number type S: the scenario's protocol (the
/// randomized one with one stream per (seed, agent), or the deterministic self-triggered
/// baseline with retry Δ* = the scenario's Δⁱ), the scenario's attacker, all monitors on.
pub fn run<S: Scalar>(scenario: &Scenario, seed: u64, cfg: &RunConfig) -> Outcome<S> {
    let sys = scenario.system::<S>();
    let mut attack = scenario.attack.build::<S>(seed, scenario.common_delta());
    let horizon = cfg.horizon.as_ref().unwrap_or(&scenario.horizon);
    let opts = RunOptions {
        horizon: S::from_ratio(horizon),
        record_windows: cfg.record_windows,
        continue_after_settle: cfg.continue_after_settle,
        trace: cfg.trace,
        max_violations_per_claim: cfg.max_violations_per_claim,
    };
    match scenario.protocol {
        ProtocolKind::Randomized => {
            let times = RandomizedAttempts::new(seed, sys.deltas.clone());
            simulate(&sys, times, attack.as_mut(), &opts)
        }
        ProtocolKind::SelfTriggered => {
            let times = SelfTriggered::new(sys.deltas.clone());
            simulate(&sys, times, attack.as_mut(), &opts)
        }
    }
}

/// [`run`] in `f64` (the fast path).
pub fn run_f64(scenario: &Scenario, seed: u64, cfg: &RunConfig) -> Outcome<f64> {
    run::<f64>(scenario, seed, cfg)
}

/// [`run`] in exact rationals with the same attempt times as [`run_f64`]: the replay of a run
/// whose float monitors fired; its violations are real.
pub fn run_exact(scenario: &Scenario, seed: u64, cfg: &RunConfig) -> Outcome<BigRational> {
    run::<BigRational>(scenario, seed, cfg)
}
