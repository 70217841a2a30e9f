//! A negative control outside the paper's model: the attacker knows every attempt time and
//! jams exactly that instant, [t, t]. The attack has measure zero, so Assumption 1 holds with
//! b(t) = κ, yet every attempt fails (φ = 0) and consensus is never reached. The paper's
//! guarantees need the attack to be independent of the attempt times
//! (Assumption:deterministic_sync) or at most communication-aware (eq:wiser-h-tau-1).
use super::{recorded_until, Attack, AttemptContext, BudgetViolation};
use crate::exact::Scalar;

/// The attacker that jams each attempt instant.
#[derive(Debug, Clone)]
pub struct Clairvoyant<S> {
    kappa: S,
    recording: bool,
    recorded: Vec<(S, S)>,
}

impl<S: Scalar> Clairvoyant<S> {
    /// Budget κ forever.
    pub fn new(kappa: S) -> Self {
        Self {
            kappa,
            recording: false,
            recorded: Vec::new(),
        }
    }
}

impl<S: Scalar> Attack<S> for Clairvoyant<S> {
    fn kind(&self) -> &'static str {
        "clairvoyant"
    }
    fn jammed(&mut self, t: &S, _: &AttemptContext<'_, S>) -> bool {
        if self.recording && !matches!(self.recorded.last(), Some((a, _)) if a == t) {
            self.recorded.push((t.clone(), t.clone()));
        }
        true
    }
    fn budget(&mut self, _: &S) -> S {
        self.kappa.clone()
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
        Vec::new()
    }
    fn finish(&mut self, _: &S) {}
    fn record(&mut self) {
        self.recording = true;
    }
    fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        recorded_until(&self.recorded, until, cap)
    }
}
