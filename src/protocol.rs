//! The stochastic communication protocol (Def:Communication): agent i attempts once in every
//! slot [kΔⁱ, (k+1)Δⁱ), at a uniform time drawn independently of everything else.
//!
//! ```text
//! tₖⁱ = Δⁱ · (k + U),   U = u / 2^53,   u = next_u64() >> 11 of agent i's own stream
//! ```
//!
//! Randomness is explicit and portable: `rand_chacha::ChaCha8Rng` (pinned version), seeded by
//! `seed_from_u64(seed)` and switched to stream `i + 1` for agent i (0-based), so the same seed
//! gives the same attempt times whatever the attack does (the paper's figures rely on this).
//! U is an exact dyadic, so the `f64` and the exact engines see the same U; tₖⁱ itself is exact
//! in `BigRational` and correctly rounded-twice in `f64`.
//!
//! The engine reads attempt times through [`AttemptTimes`], so tests can feed explicit sequences.
use crate::sim::Scalar;
use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Which protocol decides the attempt times (a later issue adds self-triggering).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProtocolKind {
    /// Def:Communication: tₖⁱ uniform on [kΔⁱ, (k+1)Δⁱ).
    #[default]
    Randomized,
}

impl ProtocolKind {
    /// The name used in scenario files.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Randomized => "randomized",
        }
    }
}

/// A source of attempt times: the engine asks for agent i's slot-k time once, in increasing k.
pub trait AttemptTimes<S> {
    /// tₖⁱ, or `None` when agent i makes no more attempts.
    fn attempt(&mut self, agent: usize, slot: u64) -> Option<S>;
}

/// The generator of agent `agent` (0-based) for `seed`.
pub fn agent_rng(seed: u64, agent: usize) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(agent as u64 + 1);
    rng
}

/// The next 53-bit uniform integer u of a stream (U = u / 2^53 ∈ [0, 1)).
#[inline]
pub fn next_u53(rng: &mut ChaCha8Rng) -> u64 {
    rng.next_u64() >> 11
}

/// Def:Communication with slot lengths Δⁱ, one independent stream per agent.
#[derive(Debug, Clone)]
pub struct RandomizedAttempts<S> {
    rngs: Vec<ChaCha8Rng>,
    deltas: Vec<S>,
}

impl<S: Scalar> RandomizedAttempts<S> {
    /// Streams for `seed`, one per Δⁱ.
    pub fn new(seed: u64, deltas: Vec<S>) -> Self {
        Self {
            rngs: (0..deltas.len()).map(|i| agent_rng(seed, i)).collect(),
            deltas,
        }
    }
}

impl<S: Scalar> AttemptTimes<S> for RandomizedAttempts<S> {
    #[inline]
    fn attempt(&mut self, agent: usize, slot: u64) -> Option<S> {
        let u = next_u53(&mut self.rngs[agent]);
        Some(slot_time(slot, u, &self.deltas[agent]))
    }
}

/// Δ · (k + u/2^53), computed in S.
#[inline]
pub fn slot_time<S: Scalar>(slot: u64, u53: u64, delta: &S) -> S {
    (S::from_i64(slot as i64) + S::from_dyadic(u53 as i64, 53)) * delta.clone()
}

/// Explicit attempt times, per agent (for tests and hand-checked examples).
#[derive(Debug, Clone)]
pub struct ExplicitAttempts<S> {
    times: Vec<Vec<S>>,
}

impl<S> ExplicitAttempts<S> {
    /// `times[i][k]` is tₖⁱ; an agent stops attempting when its list ends.
    pub fn new(times: Vec<Vec<S>>) -> Self {
        Self { times }
    }
}

impl<S: Clone> AttemptTimes<S> for ExplicitAttempts<S> {
    fn attempt(&mut self, agent: usize, slot: u64) -> Option<S> {
        self.times[agent].get(slot as usize).cloned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;

    #[test]
    fn same_u_for_both_number_types() {
        let d = BigRational::new(1.into(), 1000.into());
        let mut a = RandomizedAttempts::<f64>::new(7, vec![0.001]);
        let mut b = RandomizedAttempts::<BigRational>::new(7, vec![d]);
        for k in 0..100 {
            let x = a.attempt(0, k).unwrap();
            let y = b.attempt(0, k).unwrap();
            assert!((x - y.to_f64()).abs() < 1e-15);
            assert!(y >= BigRational::new((k as i64).into(), 1000.into()));
            assert!(y < BigRational::new((k as i64 + 1).into(), 1000.into()));
        }
    }
}
