//! The periodic attack of eq:example_attacks, answered by arithmetic (σ = 10⁵ over 30 s would be
//! 3·10⁶ intervals; none is ever materialised).
//!
//! ```text
//! aₖ = k/σ + (1 − ρ)/σ,  τₖ = ρ/σ        t jammed ⇔ frac(σt) ≥ 1 − ρ, or σt ∈ ℕ, σt ≥ 1
//! on phase of period k (frac(σt) ≥ 1 − ρ):   b(t) = κ − (1 − ρ)(σt − k − (1 − ρ))/σ
//! off phase of period k ≥ 1 (frac(σt) < 1 − ρ): b(t) = min(κ, κ − ρ(1 − ρ)/σ + ρ(t − k/σ))
//! off phase of period 0 (no jam yet):          b(t) = κ
//! ```
//! (the jam of period k − 1 ends at k/σ with b = κ − ρ(1 − ρ)/σ, and the bucket refills at ρ).
//! Each on-phase drains ρ(1 − ρ)/σ and the following off-phase (length (1 − ρ)/σ, refill rate ρ)
//! restores exactly that, so the budget is periodic and Assumption 1 holds iff
//! κ ≥ ρ(1 − ρ)/σ ([`Periodic::minimal_kappa`]). With ρ ≥ 1 the attack jams all the time and
//! the bucket never drains (b = κ).
use super::{Attack, AttemptContext, BudgetViolation, FrozenAnswers, JamForm, PureAnswers};
use crate::exact::{tolerance, Scalar};
use num_rational::BigRational;
use num_traits::One;

/// The attacker of eq:example_attacks.
#[derive(Debug, Clone)]
pub struct Periodic<S> {
    kappa: S,
    rho: S,
    sigma: S,
    off: S,
    violations: Vec<BudgetViolation<S>>,
}

impl<S: Scalar> Periodic<S> {
    /// Period 1/σ, on for the last ρ/σ of each period. A violation of Assumption 1 (κ <
    /// ρ(1 − ρ)/σ) is reported at the end of the first interval, t = 1/σ.
    pub fn new(kappa: S, rho: S, sigma: S) -> Self {
        let off = S::one() - rho.clone();
        let mut violations = Vec::new();
        if rho < S::one() {
            let b_end = kappa.clone() - rho.clone() * off.clone() / sigma.clone();
            if b_end < -S::tolerance(tolerance::BUDGET_ABS) {
                violations.push(BudgetViolation {
                    time: S::one() / sigma.clone(),
                    budget: b_end,
                    interval: 0,
                });
            }
        }
        Self {
            kappa,
            rho,
            sigma,
            off,
            violations,
        }
    }

    /// ρ(1 − ρ)/σ, the least κ for which eq:example_attacks satisfies Assumption 1.
    pub fn minimal_kappa(rho: &BigRational, sigma: &BigRational) -> BigRational {
        rho * (<BigRational as One>::one() - rho) / sigma
    }

    /// (k, frac(σt)) with k = ⌊σt⌋.
    #[inline]
    fn phase(&self, t: &S) -> (i64, S) {
        phase(&self.sigma, t)
    }

    /// "Jammed at t?" as data ([`JamForm::Periodic`]).
    fn form(&self) -> JamForm<S> {
        JamForm::Periodic {
            sigma: self.sigma.clone(),
            off: self.off.clone(),
        }
    }
}

/// (k, frac(σt)) with k = ⌊σt⌋.
#[inline(always)]
pub(super) fn phase<S: Scalar>(sigma: &S, t: &S) -> (i64, S) {
    let y = t.clone() * sigma.clone();
    let k = y.floor_i64();
    (k, y - S::from_i64(k))
}

impl<S: Scalar> Attack<S> for Periodic<S> {
    fn kind(&self) -> &'static str {
        "periodic"
    }
    #[inline]
    fn jammed(&mut self, t: &S, _: &AttemptContext<'_, S>) -> bool {
        self.jammed_at(t)
    }
    /// `jammed` reads t alone and changes nothing.
    fn jam_form(&self) -> Option<JamForm<S>> {
        Some(self.form())
    }
    fn budget(&mut self, t: &S) -> S {
        self.budget_at(t)
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
        std::mem::take(&mut self.violations)
    }
    fn finish(&mut self, until: &S) {
        // The violation (if any) is at 1/σ; drop it when the run ends before that.
        let first_end = S::one() / self.sigma.clone();
        if *until < first_end {
            self.violations.clear();
        }
    }
    fn record(&mut self) {}
    fn frozen_answers(&mut self) -> FrozenAnswers<'_, S> {
        FrozenAnswers::Pure(self)
    }
    fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        let mut v = Vec::new();
        let mut k = 0i64;
        while v.len() < cap {
            let a = (S::from_i64(k) + self.off.clone()) / self.sigma.clone();
            if a > *until {
                break;
            }
            v.push((a, S::from_i64(k + 1) / self.sigma.clone()));
            k += 1;
        }
        v
    }
}

impl<S: Scalar> PureAnswers<S> for Periodic<S> {
    #[inline]
    fn jammed_at(&self, t: &S) -> bool {
        JamForm::periodic_jammed(&self.sigma, &self.off, t)
    }
    fn jam_form(&self) -> Option<JamForm<S>> {
        Some(self.form())
    }
    fn budget_at(&self, t: &S) -> S {
        if self.rho >= S::one() {
            return self.kappa.clone();
        }
        let (k, f) = self.phase(t);
        if f >= self.off {
            self.kappa.clone() - self.off.clone() * (f - self.off.clone()) / self.sigma.clone()
        } else if k >= 1 {
            // Off phase after the jam of period k − 1, which ended at k/σ (f = 0 included: the
            // closed interval's end) with b = κ − ρ(1 − ρ)/σ; refill at rate ρ since then.
            let since = f / self.sigma.clone();
            (self.kappa.clone() - self.rho.clone() * self.off.clone() / self.sigma.clone()
                + self.rho.clone() * since)
                .min_of(self.kappa.clone())
        } else {
            self.kappa.clone()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    #[test]
    fn arithmetic_membership_and_budget() {
        // ρ = 4/5, σ = 10: intervals [k/10 + 1/50, (k+1)/10].
        let mut p = Periodic::<BigRational>::new(r(2, 1), r(4, 5), r(10, 1));
        let ctx = AttemptContext {
            agent: 0,
            slot: 0,
            pending: &[],
        };
        assert!(!p.jammed(&r(1, 100), &ctx));
        assert!(p.jammed(&r(1, 50), &ctx));
        assert!(p.jammed(&r(1, 10), &ctx));
        assert!(!p.jammed(&r(0, 1), &ctx));
        assert!(!p.jammed(&r(11, 100), &ctx));
        assert!(p.jammed(&r(12, 100), &ctx));
        assert_eq!(p.budget(&r(1, 10)), r(2, 1) - r(4, 5) * r(1, 5) / r(10, 1));
        // Off phase of period 1, by hand: the jam [1/50, 1/10] drains (1 − ρ)·ρ/σ = 2/125 from
        // κ = 2, leaving 248/125 at t = 1/10; then 1/100 of refill at ρ = 4/5 adds 1/125:
        // b(11/100) = 249/125 = 1.992 (not κ).
        assert_eq!(p.budget(&r(11, 100)), r(249, 125));
        // The refill reaches κ exactly when the next jam starts, t = 1/10 + 1/50 = 3/25.
        assert_eq!(
            p.budget(&r(119, 1000)),
            r(2, 1) - r(2, 125) + r(4, 5) * r(19, 1000)
        );
        assert_eq!(p.budget(&r(0, 1)), r(2, 1));
        assert_eq!(p.budget(&r(1, 100)), r(2, 1));
        assert_eq!(
            Periodic::<f64>::minimal_kappa(&r(4, 5), &r(10, 1)),
            r(2, 125)
        );
        // Below the minimal κ the first interval end breaks Assumption 1.
        let mut p = Periodic::<BigRational>::new(r(1, 125), r(4, 5), r(10, 1));
        let v = p.take_violations();
        assert_eq!(v.len(), 1);
        assert_eq!(v[0].budget, r(-1, 125));
        assert_eq!(p.intervals(&r(1, 5), 10).len(), 2);
    }

    /// The form handed to the engine (Attack::jam_form, PureAnswers::jam_form) answers the
    /// hand-derived membership of [k/10 + 1/50, (k + 1)/10] (ρ = 4/5, σ = 10), as `jammed` does,
    /// in rationals and in f64; the attacker without jamming hands out `Never`.
    #[test]
    fn the_form_answers_the_intervals() {
        let mut p = Periodic::<BigRational>::new(r(2, 1), r(4, 5), r(10, 1));
        let form = Attack::jam_form(&p).expect("periodic has a form");
        assert_eq!(PureAnswers::jam_form(&p), Some(form.clone()));
        let ctx = AttemptContext {
            agent: 0,
            slot: 0,
            pending: &[],
        };
        // (t in thousandths, jammed by hand): closed intervals, t = 0 is no interval's end.
        let by_hand = [
            (0, false),
            (10, false),
            (19, false),
            (20, true),
            (55, true),
            (100, true),
            (101, false),
            (119, false),
            (120, true),
            (200, true),
            (1_000, true),
            (1_001, false),
        ];
        for (t, want) in by_hand {
            let t = r(t, 1000);
            assert_eq!(form.jammed(&t), want, "t = {t}");
            assert_eq!(p.jammed(&t, &ctx), want, "t = {t}");
        }
        let pf = Periodic::<f64>::new(2.0, 0.8, 10.0);
        let ff = Attack::jam_form(&pf).expect("periodic has a form");
        for (t, want) in [(0.01, false), (0.05, true), (0.101, false), (0.15, true)] {
            assert_eq!(ff.jammed(&t), want, "t = {t}");
        }
        let none = crate::attack::NoAttack::<f64>::new(1.0);
        assert_eq!(Attack::jam_form(&none), Some(JamForm::Never));
        assert!(!JamForm::<f64>::Never.jammed(&0.5));
    }
}
