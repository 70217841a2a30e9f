//! Every tolerance of the floating-point monitors, in one place.
//!
//! Exact (`BigRational`) runs use none of them: [`Scalar::tolerance`](super::Scalar::tolerance)
//! returns 0 there, so an exact replay reports only violations that are real.

/// Absolute slack on inequalities between states, aveⁱ and ε (values of order 1).
pub const STATE_ABS: f64 = 1e-9;
/// Relative slack of the Lyapunov inequality V(t) ≤ V(0) − αG(t), times (1 + V(0)).
pub const LYAPUNOV_REL: f64 = 1e-9;
/// Absolute slack of the attacker's budget b(t) ≥ 0 (Assumption 1).
pub const BUDGET_ABS: f64 = 1e-9;
/// Absolute slack on times (hold expiries compared with π + T).
pub const TIME_ABS: f64 = 1e-12;
