//! The analytic quantities and probability bounds of the paper, exactly.
//!
//! | item | paper | module |
//! |---|---|---|
//! | Δ̲, γ, Δ̂, Δ̃, q | eq:gamma-def, eq:Delta-hat-def, eq:qdef | [`window`] |
//! | 2q^γ | Lemma:Positive-prob | [`lemma2`] |
//! | c^γ/γ! (every attempt-oblivious attacker; beyond the paper) | Lemma:Positive-prob | [`lemma2_tight`] |
//! | exact P[φ̂ = 1 \| b] for eq:wiser-h-tau-1 | Lemma:Positive-prob, eq:wiser-h-tau-1 | [`aware_exact`] |
//! | p_det = 1 − ρ − κ/Δ̂, p_det⁺ = 1 − (1 − p_det)^γ | proposition:persistency_async | [`prop1`] |
//! | tails and horizons | PropositionLowerBound | [`prop3`] |
//! | V_m = 1 − max P[φ̂ = 0], m cells per slot (worst case vs c^γ/γ!) | eq:phi_hat_def, eq:qdef | [`worst_case`] |
pub mod aware_exact;
pub mod lemma2_tight;
pub use lemma2_tight::lemma2_tight_bound;
pub mod lemma2;
pub mod prop1;
pub mod prop3;
pub mod report;
pub mod window;
pub mod worst_case;

pub use crate::exact::certified::Certified;
pub use lemma2::lemma2_bound;
pub use prop1::{prop1_bound, prop1_improved};
pub use prop3::{horizon, tail, Horizon, TailKind};
pub use window::Window;
