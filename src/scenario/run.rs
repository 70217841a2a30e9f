//! One replicate of a scenario with a seed, in `f64` or exactly: the scenario's data in the
//! engine's number type, its protocol and its attacker.
//!
//! ```text
//! Scenario ──► System<S> + (RandomizedAttempts | SelfTriggered) + Box<dyn Attack<S>> ──► simulate
//! ```
//! The same seed gives the same attempt times (and the same U ∈ [0, 1) per slot) in `f64` and in
//! `BigRational`, so a float run whose monitors fired can be replayed exactly with [`run_exact`].
use super::Scenario;
use crate::attack::Attack;
use crate::exact::Scalar;
use crate::protocol::{ProtocolKind, RandomizedAttempts, SelfTriggered};
use crate::sim::{simulate, Outcome, RunOptions, System};
use num_rational::BigRational;

impl Scenario {
    /// The deterministic data of the scenario in the number type S (each stored value of a
    /// per-agent list converted once, then laid over the agents: `S::from_ratio` is a function
    /// of its argument).
    pub fn system<S: Scalar>(&self) -> System<S> {
        System {
            graph: self.parts.graph.clone(),
            x0: self.parts.x0.map_full(S::from_ratio),
            deltas: self.parts.deltas.map_full(S::from_ratio),
            holds: self.parts.holds.map_full(S::from_ratio),
            epsilon: S::from_ratio(&self.parts.epsilon),
            gammas: self.gammas(),
            horizon: S::from_ratio(&self.parts.horizon),
        }
    }

    /// The scenario's attacker for a run with `seed`, in the number type S.
    pub fn build_attack<S: Scalar>(&self, seed: u64) -> Box<dyn Attack<S>> {
        self.parts.attack.build::<S>(seed, self.common_delta())
    }
}

/// One replicate of `scenario` with `seed` against the given attacker (the scenario's own, or a
/// wrapper of it): the one place that maps the scenario's protocol to attempt times — the
/// randomized one with one stream per (seed, agent), or the deterministic self-triggered
/// baseline with retry Δ* = the scenario's Δⁱ. All monitors are on.
pub fn run_against<S: Scalar>(
    scenario: &Scenario,
    seed: u64,
    attack: &mut dyn Attack<S>,
    opts: &RunOptions,
) -> Outcome<S> {
    let sys = scenario.system::<S>();
    match scenario.protocol() {
        ProtocolKind::Randomized => {
            let times = RandomizedAttempts::new(seed, sys.deltas.clone());
            simulate(&sys, times, attack, opts)
        }
        ProtocolKind::SelfTriggered => {
            let times = SelfTriggered::new(sys.deltas.clone());
            simulate(&sys, times, attack, opts)
        }
    }
}

/// One replicate of `scenario` with `seed` in the number type S, against the scenario's
/// attacker.
pub fn run<S: Scalar>(scenario: &Scenario, seed: u64, opts: &RunOptions) -> Outcome<S> {
    let mut attack = scenario.build_attack::<S>(seed);
    run_against(scenario, seed, attack.as_mut(), opts)
}

/// [`run`], handing back the attacker too (e.g. for [`Attack::attacked_windows`]).
pub fn run_keeping_attack<S: Scalar>(
    scenario: &Scenario,
    seed: u64,
    opts: &RunOptions,
) -> (Outcome<S>, Box<dyn Attack<S>>) {
    let mut attack = scenario.build_attack::<S>(seed);
    let out = run_against(scenario, seed, attack.as_mut(), opts);
    (out, attack)
}

/// [`run`] in `f64` (the fast path).
pub fn run_f64(scenario: &Scenario, seed: u64, opts: &RunOptions) -> Outcome<f64> {
    run::<f64>(scenario, seed, opts)
}

/// [`run`] in exact rationals with the same attempt times as [`run_f64`]: the replay of a run
/// whose float monitors fired; its violations are real.
pub fn run_exact(scenario: &Scenario, seed: u64, opts: &RunOptions) -> Outcome<BigRational> {
    run::<BigRational>(scenario, seed, opts)
}
