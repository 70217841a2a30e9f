//! The instrumented event-driven simulator: the engine ([`engine`]), generic over the number
//! type ([`Scalar`](crate::exact::Scalar): `f64` fast, `BigRational` exact), the monitors of the paper's claims
//! ([`monitor`]), and the analysis windows ([`window`]); the scenario-level entry points are
//! `scenario::run`, `scenario::run_f64` and `scenario::run_exact`.
//!
//! ```text
//! scenario ──► System<S> + RandomizedAttempts<S> + Box<dyn Attack<S>> ──► simulate ──► Outcome<S>
//! ```
//! The same seed gives the same attempt times (and the same U ∈ [0, 1) per slot) in `f64` and in
//! `BigRational`, so a float run whose monitors fired can be replayed exactly with `scenario::run_exact`.
//!
//! # Example
//! ```
//! use jamcheck::scenario::Scenario;
//! use jamcheck::exact::Scalar;
//! use jamcheck::scenario::{run_exact, run_f64};
//! use jamcheck::sim::RunOptions;
//!
//! let s = Scenario::preset("nonvacuous", false).unwrap();
//! // One replicate, with the φ̂ windows (γ = 1 here) up to the horizon.
//! let cfg = RunOptions { record_windows: true, continue_after_settle: true, ..Default::default() };
//! let o = run_f64(&s, 1, &cfg);
//! assert_eq!(o.record.total(), 0); // no monitor fired
//! let t_c = o.t_consensus.unwrap();
//! let w = o.windows.as_ref().unwrap();
//! assert_eq!(w.phi_hat[0].len(), w.budgets[0].len()); // φ̂ₖ and b(kΔ̂) per window
//! // The exact replay: same attempt times, same attack, no tolerance.
//! let e = run_exact(&s, 1, &RunOptions::default());
//! assert!((e.t_consensus.unwrap().to_f64() - t_c).abs() < 1e-9);
//! ```
pub mod engine;
pub mod monitor;
mod queue;
pub mod report;
pub mod trace;
pub mod window;

pub use engine::{simulate, Outcome, RunOptions, System};
pub use monitor::{Claim, Record, Violation};
pub use trace::Trace;
pub use window::{Bits, Windows};
