//! The named, portable random streams of a run (`rand_chacha::ChaCha8Rng`, version pinned in
//! `Cargo.toml`), one per (seed, agent) and one for the attacker, so that the same seed gives the
//! same attempt times whatever the attack does (the paper's figures rely on this).
//!
//! ```text
//! agent i (0-based):  ChaCha8Rng::seed_from_u64(seed), stream i + 1      (Def:Communication)
//! attacker:           ChaCha8Rng::seed_from_u64(seed ^ 0x9E37_79B9_7F4A_7C15), stream 0
//! U = u / 2^53,       u = next_u64() >> 11   (an exact dyadic in [0, 1))
//! ```
//! The sampling API takes any [`rand::RngCore`], so tests can feed other generators; the
//! value-stability test in `tests/determinism.rs` pins the sequences.
use rand::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The generator behind every random stream of a run.
pub type StreamRng = ChaCha8Rng;

/// The generator of agent `agent` (0-based) for `seed`.
pub fn agent_rng(seed: u64, agent: usize) -> StreamRng {
    let mut rng = StreamRng::seed_from_u64(seed);
    rng.set_stream(agent as u64 + 1);
    rng
}

/// The generators of agents 0, 1, …, n − 1 for `seed`: [`agent_rng`] of each, from one
/// `seed_from_u64(seed)` copied and moved to each agent's stream (a fresh generator holds no
/// output yet, so the copy is the state `agent_rng` builds; at 10⁶ agents the seeding had been
/// a tenth of a run's set-up).
pub fn agent_rngs(seed: u64, n: usize) -> Vec<StreamRng> {
    let fresh = StreamRng::seed_from_u64(seed);
    (0..n)
        .map(|agent| {
            let mut rng = fresh.clone();
            rng.set_stream(agent as u64 + 1);
            rng
        })
        .collect()
}

/// The attacker's own generator for a run seed (independent of the agents' streams).
pub fn attacker_rng(seed: u64) -> StreamRng {
    let mut rng = StreamRng::seed_from_u64(seed ^ 0x9E37_79B9_7F4A_7C15);
    rng.set_stream(0);
    rng
}

/// The next 53-bit uniform integer u of a stream (U = u / 2^53 ∈ [0, 1)).
#[inline]
pub fn next_u53<R: RngCore + ?Sized>(rng: &mut R) -> u64 {
    rng.next_u64() >> 11
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every agent's generator from the shared copy is the one seeded on its own: the same
    /// state (seed, stream, position) and the same outputs, for several seeds and agents.
    #[test]
    fn agent_rngs_are_the_agents_own_generators() {
        for seed in [0, 1, 7, u64::MAX] {
            let all = agent_rngs(seed, 70);
            assert_eq!(all.len(), 70);
            for (i, mut rng) in all.into_iter().enumerate() {
                let mut own = agent_rng(seed, i);
                assert_eq!(rng, own, "seed {seed} agent {i}");
                for _ in 0..40 {
                    assert_eq!(rng.next_u64(), own.next_u64(), "seed {seed} agent {i}");
                }
            }
        }
        assert!(agent_rngs(3, 0).is_empty());
    }
}
