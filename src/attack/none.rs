//! No jamming: every attempt succeeds; the budget stays at κ.
use super::{Attack, AttemptContext, BudgetViolation, FrozenAnswers, JamForm, PureAnswers};
use crate::exact::Scalar;

/// The attacker that never jams.
#[derive(Debug, Clone)]
pub struct NoAttack<S> {
    kappa: S,
}

impl<S: Scalar> NoAttack<S> {
    /// Budget κ forever.
    pub fn new(kappa: S) -> Self {
        Self { kappa }
    }
}

impl<S: Scalar> Attack<S> for NoAttack<S> {
    fn kind(&self) -> &'static str {
        "none"
    }
    fn jammed(&mut self, _: &S, _: &AttemptContext<'_, S>) -> bool {
        false
    }
    fn jam_form(&self) -> Option<JamForm<S>> {
        Some(JamForm::Never)
    }
    fn budget(&mut self, _: &S) -> S {
        self.kappa.clone()
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
        Vec::new()
    }
    fn finish(&mut self, _: &S) {}
    fn record(&mut self) {}
    fn intervals(&mut self, _: &S, _: usize) -> Vec<(S, S)> {
        Vec::new()
    }
    fn frozen_answers(&mut self) -> FrozenAnswers<'_, S> {
        FrozenAnswers::Pure(self)
    }
}

impl<S: Scalar> PureAnswers<S> for NoAttack<S> {
    fn jammed_at(&self, _: &S) -> bool {
        false
    }
    fn jam_form(&self) -> Option<JamForm<S>> {
        Some(JamForm::Never)
    }
    fn budget_at(&self, _: &S) -> S {
        self.kappa.clone()
    }
}
