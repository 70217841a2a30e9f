//! Exports of the worst-case MDP of one window ([`crate::bounds::worst_case`], eq:phi_hat_def)
//! to the input languages of probabilistic model checkers, for an independent cross-check of
//! max P[φ̂ = 0] = 1 − V_m.
//!
//! - [`prism`]: the PRISM language (`mdp` module, label `"blocked"`, `Pmax=? [F "blocked"]`),
//!   read by PRISM and Storm.
pub mod prism;
