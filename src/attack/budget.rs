//! The attacker's budget of Assumption 1 as a token bucket.
//!
//! ```text
//! b(t) = min_{τ≤t} [κ + ρ(t − τ) − |Ā(τ, t)|]
//! off:  b' = ρ  (capped at κ)        on:  b' = ρ − 1  (capped at κ when ρ ≥ 1)
//! ```
//! Assumption 1 (eq:attack-duration-condition) holds iff b(t) ≥ 0 for all t; since b decreases
//! only while jamming, checking the end of every attack interval suffices.
use crate::exact::Scalar;
use num_rational::BigRational;

/// The budget after the last finished attack interval.
#[derive(Debug, Clone)]
pub struct Bucket<S> {
    kappa: S,
    rho: S,
    last_end: S,
    b_end: S,
}

impl<S: Scalar> Bucket<S> {
    /// A full bucket (b(0) = κ).
    pub fn new(kappa: S, rho: S) -> Self {
        Self {
            b_end: kappa.clone(),
            kappa,
            rho,
            last_end: S::zero(),
        }
    }

    /// κ.
    pub fn kappa(&self) -> &S {
        &self.kappa
    }

    /// ρ.
    pub fn rho(&self) -> &S {
        &self.rho
    }

    /// b(t) for t after the last interval, with no jamming in between.
    #[inline]
    pub fn at(&self, t: &S) -> S {
        self.refill(&self.last_end, &self.b_end, t)
    }

    /// b(t) for t after an interval that ended at `last_end` with b = `b_end`, with no jamming
    /// in between: min(κ, b_end + ρ(t − last_end)). [`Bucket::at`] is this with the bucket's
    /// own last interval (one formula, so a [`Step`] answers exactly as the bucket did).
    #[inline]
    pub fn refill(&self, last_end: &S, b_end: &S, t: &S) -> S {
        (b_end.clone() + self.rho.clone() * (t.clone() - last_end.clone()))
            .min_of(self.kappa.clone())
    }

    /// The end of the last recorded interval (0 before any).
    pub fn last_end(&self) -> &S {
        &self.last_end
    }

    /// b at [`Bucket::last_end`] (κ before any interval).
    pub fn b_end(&self) -> &S {
        &self.b_end
    }

    /// b at `t` inside an interval that started at `a` with b(a) = `b_a`.
    #[inline]
    pub fn during(&self, b_a: &S, a: &S, t: &S) -> S {
        (b_a.clone() + (self.rho.clone() - S::one()) * (t.clone() - a.clone()))
            .min_of(self.kappa.clone())
    }

    /// Record the interval [a, end] (a ≥ the previous end); returns b(end).
    pub fn jam(&mut self, a: &S, end: &S) -> S {
        let b_a = self.at(a);
        self.jam_from(&b_a, a, end)
    }

    /// [`Bucket::jam`] with b(a) = `b_a` already known ([`Bucket::at`]`(a)` since the last
    /// interval: the same value, not computed again).
    pub fn jam_from(&mut self, b_a: &S, a: &S, end: &S) -> S {
        let b = self.during(b_a, a, end);
        self.last_end = end.clone();
        self.b_end = b.clone();
        b
    }
}

/// One attack interval [a, end] as a lazily generated attacker passes it, with the bucket
/// around it: b(a) and the bucket's state before a (the previous interval's end and b there).
/// A run of steps answers "jammed at t?" and b(t) for any t by the first step with end ≥ t
/// ([`Step::jammed`], [`Step::budget`]) with the formulas of the attacker's own cursor, so
/// that the frozen phase of the engine can ask them agent by agent instead of in time order
/// (`crate::attack::FrozenAnswers::Steps`).
#[derive(Debug, Clone, PartialEq)]
pub struct Step<S> {
    /// aₖ (`Scalar::far_future` for the end marker after the last interval).
    pub a: S,
    /// aₖ + τₖ.
    pub end: S,
    /// b(aₖ).
    pub b_a: S,
    /// The end of interval k − 1 (0 before the first).
    pub last_end: S,
    /// b at `last_end`.
    pub b_end: S,
}

impl<S: Scalar> Step<S> {
    /// The step of the interval [a, end] with b(a) = `b_a`, the next one after `bucket`'s last
    /// interval (its end and budget there are the step's `last_end` and `b_end`).
    #[inline]
    pub fn after(bucket: &Bucket<S>, a: S, end: S, b_a: S) -> Self {
        Self {
            a,
            end,
            b_a,
            last_end: bucket.last_end().clone(),
            b_end: bucket.b_end().clone(),
        }
    }

    /// Whether t (with this the first step whose end is ≥ t) is jammed: a ≤ t (≤ end).
    #[inline]
    pub fn jammed(&self, t: &S) -> bool {
        self.a <= *t
    }

    /// b(t), with this the first step whose end is ≥ t: inside the interval it drains from
    /// b(a), before it the bucket refills from the previous end ([`Bucket::during`],
    /// [`Bucket::refill`]; only κ and ρ of `bucket` are read).
    #[inline]
    pub fn budget(&self, bucket: &Bucket<S>, t: &S) -> S {
        if self.a <= *t {
            bucket.during(&self.b_a, &self.a, t)
        } else {
            bucket.refill(&self.last_end, &self.b_end, t)
        }
    }
}

/// The first interval (0-based) whose end makes the budget negative, with that budget, checked
/// exactly. Intervals are (aₖ, τₖ) in increasing order.
///
/// # Example
/// ```
/// use jamcheck::attack::first_budget_violation;
/// use num_rational::BigRational;
/// let r = |p: i64, q: i64| BigRational::new(p.into(), q.into());
/// // κ = 1/5, ρ = 4/5: [0, 1] uses exactly the budget (b = 0); the bucket refills to κ by
/// // 1.5, and [1.5, 2.6] (longer than κ/(1 − ρ) = 1) breaks it: b = 1/5 − (1/5)(11/10).
/// let iv = [(r(0, 1), r(1, 1)), (r(3, 2), r(11, 10))];
/// assert_eq!(first_budget_violation(&r(1, 5), &r(4, 5), &iv), Some((1, r(-1, 50))));
/// ```
pub fn first_budget_violation(
    kappa: &BigRational,
    rho: &BigRational,
    intervals: &[(BigRational, BigRational)],
) -> Option<(usize, BigRational)> {
    let mut bucket = Bucket::new(kappa.clone(), rho.clone());
    for (k, (a, tau)) in intervals.iter().enumerate() {
        let b = bucket.jam(a, &(a + tau));
        if b < BigRational::from_integer(0.into()) {
            return Some((k, b));
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    #[test]
    fn bucket_drains_and_refills() {
        let mut b = Bucket::new(r(1, 5), r(4, 5));
        assert_eq!(b.jam(&r(0, 1), &r(1, 2)), r(1, 10));
        // refill at 4/5 for 1/20 → 1/10 + 1/25 = 7/50, capped at 1/5 later
        assert_eq!(b.at(&r(11, 20)), r(7, 50));
        assert_eq!(b.at(&r(10, 1)), r(1, 5));
        let mut b = Bucket::new(r(1, 5), r(4, 5));
        assert_eq!(b.jam(&r(0, 1), &r(1, 1)), r(0, 1));
        assert_eq!(
            first_budget_violation(&r(1, 5), &r(4, 5), &[(r(0, 1), r(11, 10))]),
            Some((0, r(-1, 50)))
        );
    }
}
