//! The instrumented event-driven simulator: the engine ([`engine`]), generic over the number
//! type ([`Scalar`]: `f64` fast, `BigRational` exact), the monitors of the paper's claims
//! ([`monitor`]), the analysis windows ([`window`]) and the scenario-level entry points
//! ([`run`], [`run_exact`]).
//!
//! ```text
//! scenario ──► System<S> + RandomizedAttempts<S> + Box<dyn Attack<S>> ──► simulate ──► Outcome<S>
//! ```
//! The same seed gives the same attempt times (and the same U ∈ [0, 1) per slot) in `f64` and in
//! `BigRational`, so a float run whose monitors fired can be replayed exactly with [`run_exact`].
pub mod engine;
pub mod monitor;
mod queue;
mod runner;
pub mod scalar;
pub mod tolerance;
pub mod window;

pub use engine::{simulate, Outcome, RunOptions, System, Trace};
pub use monitor::{Claim, Record, Violation};
pub use runner::{run, run_exact, run_f64, RunConfig};
pub use scalar::Scalar;
pub use window::{gamma, Bits, Windows};
