//! The pinpoint attacker of the self-triggering Remark (senejohnny_2015): it knows how the
//! deterministic attempt times are computed and jams a short interval centred on every attempt,
//! spending its budget only there.
//!
//! ```text
//! attempt at t:  𝒜 = [t − s/2, t + s/2],  s = min(w, b(t − w/2)/(1 − ρ))   (merged with the
//! previous interval when they overlap; s = 0 is allowed, then 𝒜 = [t, t])
//! ```
//! Every attempt is blocked (the interval always contains t, b ≥ 0 at each interval end, so
//! Assumption 1 holds), yet the attack frequency σ ≈ n/Δ* makes ρ + σΔ* ≥ 1
//! (eq:condition-for-duration-and-freq): the self-triggered protocol never reaches consensus.
//! Against the randomized protocol this attacker would need the random attempt times in
//! advance, which the paper's model excludes (that is the `clairvoyant` negative control).
//!
//! The interval starts w/2 before the attempt it is centred on; a budget read by the engine at a
//! window start inside that half-width does not yet include it (off by at most (1 − ρ)w/2).
//! Assumption 1 itself is checked at every interval end, as for every attacker.
use super::{recorded_until, Attack, AttemptContext, Bucket, BudgetViolation};
use crate::exact::{tolerance, Scalar};

/// The pinpoint attacker.
#[derive(Debug, Clone)]
pub struct Pinpoint<S> {
    bucket: Bucket<S>,
    half: S,
    one_minus_rho: S,
    /// The interval not yet passed: (a, end, b(a)).
    current: Option<(S, S, S)>,
    /// The end of the last passed interval.
    last_end: Option<S>,
    k: u64,
    tol: S,
    violations: Vec<BudgetViolation<S>>,
    recording: bool,
    recorded: Vec<(S, S)>,
}

impl<S: Scalar> Pinpoint<S> {
    /// Budget (κ, ρ), jam length `width` ≥ 0 centred on each attempt.
    pub fn new(kappa: S, rho: S, width: S) -> Self {
        Self {
            one_minus_rho: S::one() - rho.clone(),
            bucket: Bucket::new(kappa, rho),
            half: width / S::from_i64(2),
            current: None,
            last_end: None,
            k: 0,
            tol: S::tolerance(tolerance::BUDGET_ABS),
            violations: Vec::new(),
            recording: false,
            recorded: Vec::new(),
        }
    }

    /// The longest jam from a with budget b(a) = `b_a`, capped at `cap`.
    fn longest(&self, b_a: &S, cap: S) -> S {
        if self.one_minus_rho > S::zero() {
            (b_a.clone().max_of(S::zero()) / self.one_minus_rho.clone()).min_of(cap)
        } else {
            cap
        }
    }

    /// Pass the current interval into the bucket when it ends before `t` (at `t` if inclusive).
    fn pass(&mut self, t: &S, inclusive: bool) {
        if let Some((a, e, _)) = &self.current {
            if *e < *t || (inclusive && *e <= *t) {
                let (a, e) = (a.clone(), e.clone());
                let b = self.bucket.jam(&a, &e);
                if b < -self.tol.clone() {
                    self.violations.push(BudgetViolation {
                        time: e.clone(),
                        budget: b,
                        interval: self.k,
                    });
                }
                if self.recording {
                    self.recorded.push((a, e.clone()));
                }
                self.last_end = Some(e);
                self.k += 1;
                self.current = None;
            }
        }
    }
}

impl<S: Scalar> Attack<S> for Pinpoint<S> {
    fn kind(&self) -> &'static str {
        "pinpoint"
    }
    fn jammed(&mut self, t: &S, _: &AttemptContext<'_, S>) -> bool {
        if let Some((a, e, b_a)) = &self.current {
            if a <= t && t <= e {
                return true;
            }
            // Overlapping the next half-width: extend the current interval over t if the
            // budget allows (intervals stay disjoint).
            if t.clone() - self.half.clone() <= *e {
                let reach =
                    a.clone() + self.longest(b_a, t.clone() + self.half.clone() - a.clone());
                if reach >= *t {
                    let (a, b_a) = (a.clone(), b_a.clone());
                    self.current = Some((a, reach, b_a));
                    return true;
                }
            }
        }
        self.pass(t, false);
        // Centred on t (clamped at 0) when the budget allows; otherwise [t, t + s'] (s' may be
        // 0). Either way the interval contains t and starts after the previous one.
        let start = (t.clone() - self.half.clone()).max_of(S::zero());
        let free = self.last_end.as_ref().is_none_or(|le| start > *le);
        let reach = t.clone() + self.half.clone();
        let centred = free.then(|| {
            let b_a = self.bucket.at(&start);
            let e = start.clone() + self.longest(&b_a, reach.clone() - start.clone());
            (start, e)
        });
        let (a, e) = match centred {
            Some((a, e)) if e >= *t => (a, e),
            _ => {
                let b_t = self.bucket.at(t);
                (t.clone(), t.clone() + self.longest(&b_t, self.half.clone()))
            }
        };
        let b_a = self.bucket.at(&a);
        self.current = Some((a, e, b_a));
        true
    }
    fn budget(&mut self, t: &S) -> S {
        self.pass(t, false);
        match &self.current {
            Some((a, _, b_a)) if a <= t => self.bucket.during(b_a, a, t),
            _ => self.bucket.at(t),
        }
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
        std::mem::take(&mut self.violations)
    }
    fn finish(&mut self, until: &S) {
        // The last interval may end after `until`; it is complete (its budget was checked when
        // it was planned), so pass it whatever its end.
        if let Some((_, e, _)) = &self.current {
            let e = e.clone().max_of(until.clone());
            self.pass(&e, true);
        }
    }
    fn record(&mut self) {
        self.recording = true;
    }
    fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        let mut v: Vec<(S, S)> = recorded_until(&self.recorded, until, cap);
        if let Some((a, e, _)) = &self.current {
            if a <= until && v.len() < cap {
                v.push((a.clone(), e.clone()));
            }
        }
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    #[test]
    fn centred_intervals_block_every_attempt_within_the_budget() {
        // κ = 1/100, ρ = 1/20, w = 1/100: the first attempts get [t − w/2, t + w/2]; once the
        // bucket is low the intervals shrink, down to [t, t], but every attempt is blocked.
        let mut p = Pinpoint::<BigRational>::new(r(1, 100), r(1, 20), r(1, 100));
        p.record();
        let ctx = AttemptContext {
            agent: 0,
            slot: 0,
            pending: &[],
        };
        for k in 1..=20 {
            assert!(p.jammed(&r(k, 50), &ctx));
        }
        p.finish(&r(1, 1));
        assert!(p.take_violations().is_empty());
        let iv = p.intervals(&r(1, 1), 100);
        assert_eq!(iv.len(), 20);
        assert_eq!(iv[0], (r(1, 50) - r(1, 200), r(1, 50) + r(1, 200)));
        let spec: Vec<_> = iv.iter().map(|(a, e)| (a.clone(), e - a)).collect();
        assert_eq!(
            crate::attack::first_budget_violation(&r(1, 100), &r(1, 20), &spec),
            None
        );
        assert!(iv.last().map(|(a, e)| e - a).unwrap() < r(1, 100));
    }
}
