//! A cursor over lazily generated attack intervals, shared by `schedule` and `random`.
use super::{recorded_until, recorded_until_owned, Bucket, BudgetViolation, Step};
use crate::exact::{tolerance, Scalar};

/// Produces the next interval [a, end] (a > previous end) given the budget so far, with b(a),
/// which must be `bucket.at(&a)` (computed once, where a generator that caps the interval by
/// the budget needs it anyway).
pub(crate) trait IntervalGen<S>: Send {
    fn next(&mut self, bucket: &Bucket<S>) -> Option<(S, S, S)>;
}

pub(crate) struct Lazy<S, G> {
    gen: G,
    bucket: Bucket<S>,
    /// The first interval not yet passed: (a, end, b(a)).
    current: Option<(S, S, S)>,
    exhausted: bool,
    k: u64,
    tol: S,
    violations: Vec<BudgetViolation<S>>,
    recording: bool,
    recorded: Vec<(S, S)>,
}

impl<S: Scalar, G: IntervalGen<S>> Lazy<S, G> {
    pub(crate) fn new(gen: G, kappa: S, rho: S) -> Self {
        Self {
            gen,
            bucket: Bucket::new(kappa, rho),
            current: None,
            exhausted: false,
            k: 0,
            tol: S::tolerance(tolerance::BUDGET_ABS),
            violations: Vec::new(),
            recording: false,
            recorded: Vec::new(),
        }
    }

    /// Generate the next interval into `current` if there is none; the current interval
    /// (a, e, b(a)), or `None` when the generator is exhausted.
    #[inline]
    fn ensure_current(&mut self) -> Option<&(S, S, S)> {
        if self.current.is_none() {
            self.current = self.generate();
        }
        self.current.as_ref()
    }

    /// The next interval from the generator (recorded when recording), or `None` once it is
    /// exhausted. Inlined at both callers: in [`Self::next_steps`], where `check`'s random
    /// attack makes its intervals (≈ 10⁷ of them in the default suite), the generator then
    /// runs in the loop instead of behind a call (benches/PERFORMANCE.md, round 29).
    #[inline(always)]
    fn generate(&mut self) -> Option<(S, S, S)> {
        if self.exhausted {
            return None;
        }
        let next = self.gen.next(&self.bucket);
        match &next {
            None => self.exhausted = true,
            Some((a, e, _)) if self.recording => self.recorded.push((a.clone(), e.clone())),
            Some(_) => {}
        }
        next
    }

    /// Pass the current interval [a, e], with b(a) = `b_a`: the bucket drains over it and
    /// Assumption 1 is checked at its end. (`b_a` is `bucket.at(&a)` as the interval was made:
    /// the bucket changes only here, after it, so [`Bucket::jam`] would compute the same.)
    #[inline]
    fn pass_current(&mut self, a: S, e: S, b_a: &S) {
        let b = self.bucket.jam_from(b_a, &a, &e);
        if b < -self.tol.clone() {
            self.violations.push(BudgetViolation {
                time: e,
                budget: b,
                interval: self.k,
            });
        }
        self.k += 1;
        self.current = None;
    }

    /// Pass every interval that ends before `t` (or at `t` when `inclusive`).
    fn advance(&mut self, t: &S, inclusive: bool) {
        while let Some((_, e, _)) = self.ensure_current() {
            let passed = if inclusive { e <= t } else { e < t };
            if !passed {
                return;
            }
            let Some((a, e, b_a)) = self.current.take() else {
                return;
            };
            self.pass_current(a, e, &b_a);
        }
    }

    /// The frozen phase's chunk ([`super::StepSource::next_steps`]): push the next intervals
    /// as [`Step`]s, at most `max`, passing each that ends by `until` exactly as
    /// [`Self::advance`] does; true when the last step pushed covers every time up to `until`
    /// (it ends after `until`, or it is the end marker pushed once the generator is exhausted).
    pub(crate) fn next_steps(&mut self, until: &S, max: usize, out: &mut Vec<Step<S>>) -> bool {
        // At most `max` pushed, whatever `out` holds already (the engine's window keeps the
        // steps it has not passed: bounding the length instead left it none to add, for ever).
        let limit = out.len() + max;
        while out.len() < limit {
            // The current interval, or the next one generated: what `ensure_current` gives,
            // taken out of `current` rather than copied (every interval but the last pushed
            // is passed at once; that one goes back).
            let Some((a, e, b_a)) = self.current.take().or_else(|| self.generate()) else {
                let kappa = self.bucket.kappa().clone();
                out.push(Step::after(
                    &self.bucket,
                    S::far_future(),
                    S::far_future(),
                    kappa,
                ));
                return true;
            };
            out.push(Step::after(&self.bucket, a.clone(), e.clone(), b_a.clone()));
            if e > *until {
                self.current = Some((a, e, b_a));
                return true;
            }
            self.pass_current(a, e, &b_a);
        }
        false
    }

    /// The bucket (κ and ρ for [`Step::budget`]).
    pub(crate) fn bucket(&self) -> &Bucket<S> {
        &self.bucket
    }

    #[inline]
    pub(crate) fn jammed(&mut self, t: &S) -> bool {
        // Most queries fall before the end of the current interval, where `advance` would
        // return at once (t ≤ e is "not passed" for the total orders of f64 and ℚ): answer
        // them without the call.
        if let Some((a, e, _)) = &self.current {
            if t <= e {
                return a <= t;
            }
        }
        self.advance(t, false);
        matches!(&self.current, Some((a, e, _)) if a <= t && t <= e)
    }

    pub(crate) fn budget(&mut self, t: &S) -> S {
        self.advance(t, false);
        match &self.current {
            Some((a, _, b_a)) if a <= t => self.bucket.during(b_a, a, t),
            _ => self.bucket.at(t),
        }
    }

    pub(crate) fn finish(&mut self, until: &S) {
        self.advance(until, true);
    }

    pub(crate) fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
        std::mem::take(&mut self.violations)
    }

    pub(crate) fn record(&mut self) {
        self.recording = true;
    }

    pub(crate) fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        // The engine's queries generate every interval that starts before the end of a run.
        recorded_until(&self.recorded, until, cap)
    }

    pub(crate) fn record_into(&mut self, mut buffer: Vec<(S, S)>) {
        buffer.clear();
        self.recorded = buffer;
        self.recording = true;
    }

    pub(crate) fn take_intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.recording = false;
        recorded_until_owned(std::mem::take(&mut self.recorded), until, cap)
    }
}
