//! jamcheck: the mathematics of *Randomized Transmission Protocols for Protection against
//! Jamming Attacks in Multi-Agent Consensus* (Cetinkaya, Kikuchi, Hayakawa, Ishii), executable
//! and checkable.
//!
//! - [`exact`]: exact parsing of numbers and certified enclosures;
//! - [`params`]: validated inputs (Assumption 1, Def:Communication, Theorem:consensus);
//! - [`bounds`]: γ, Δ̂, Δ̲, Δ̃, q and the probability bounds of Lemma 2, Proposition 1 and
//!   Proposition 3, exactly, and the exactly solved worst-case MDP of one window;
//! - [`export`]: that MDP in the PRISM language.
#![deny(missing_docs)]

pub mod bounds;
pub mod check;
pub mod exact;
pub mod output;
pub mod params;
pub(crate) mod prefetch;

pub mod attack;
pub mod graph;
pub mod protocol;
pub mod reproduce;
pub mod rng;
pub mod scenario;
pub mod sim;
pub mod stats;

pub mod export;
