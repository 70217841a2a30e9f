//! A random on/off attack that is deterministic in the sense of
//! Assumption:deterministic_sync: drawn from its own generator (independent of the agents'
//! streams), so it does not depend on the attempt times. It reproduces the low-frequency (≈ 7
//! attack intervals in [0, 5]) and high-frequency (≈ 7935) attacks of
//! fig:agent-states-deterministic-attack.
//!
//! ```text
//! off ~ Exp(mean (1 − duty)/f),  on ~ Exp(mean duty/f),  on ≤ b(a)/(1 − ρ)   (so b ≥ 0 always)
//! ```
//! where f is the target number of attack intervals per unit time. Durations are rounded down to
//! the grid 2⁻⁴⁰ so that interval ends are exact dyadics in both `f64` and `BigRational` (for
//! t < 2¹³); off-durations are at least one grid step so that aₖ₊₁ > aₖ + τₖ. The generator is
//! `ChaCha8Rng::seed_from_u64(seed ^ 0x9E37_79B9_7F4A_7C15)`, stream 0; an exponential is
//! −mean · ln(1 − U) with U a 53-bit dyadic.
use super::lazy::{IntervalGen, Lazy};
use super::{Attack, AttemptContext, Bucket, BudgetViolation, FrozenAnswers, Step, StepSource};
use crate::exact::Scalar;
use crate::rng::{attacker_rng, next_u53, StreamRng};

/// Bits of the dyadic grid of interval ends.
pub const GRID_BITS: u32 = 40;
const MAX_TICKS: i64 = 1 << 52;
/// 2^GRID_BITS as a float.
const GRID: f64 = (1u64 << GRID_BITS) as f64;
/// 2^-53 as a float.
const U53: f64 = 1.0 / (1u64 << 53) as f64;

struct OnOffGen<S> {
    rng: StreamRng,
    mean_off: f64,
    mean_on: f64,
    end_ticks: i64,
    one_minus_rho: S,
    clip: bool,
}

impl<S> OnOffGen<S> {
    fn exp_ticks(&mut self, mean: f64) -> i64 {
        let u = next_u53(&mut self.rng) as f64 * U53;
        let d = -mean * (1.0 - u).ln();
        // d ≥ 0 (or −0), so ⌊d·2⁴⁰⌋ is the truncation `as i64`, which saturates (∞ included) to
        // i64::MAX before the clamp: no libm floor on baseline x86-64.
        ((d * GRID) as i64).clamp(0, MAX_TICKS)
    }
}

impl<S: Scalar> IntervalGen<S> for OnOffGen<S> {
    // Inlined into `Lazy`'s generation: in `check` it runs once per interval, ≈ 10⁷ times, and
    // out of line its call and saved registers were ≈ 1.4% of the default suite (round 29).
    #[inline(always)]
    fn next(&mut self, bucket: &Bucket<S>) -> Option<(S, S, S)> {
        if self.end_ticks >= MAX_TICKS {
            return None;
        }
        let off = self.exp_ticks(self.mean_off).max(1);
        let a_ticks = (self.end_ticks + off).min(MAX_TICKS);
        let a = S::from_dyadic(a_ticks, GRID_BITS);
        let b_a = bucket.at(&a);
        let mut on = self.exp_ticks(self.mean_on);
        if self.clip {
            let cap = (b_a.clone() / self.one_minus_rho.clone()).max_of(S::zero());
            // cap ≥ 0, so the floor is a truncation (NaN cannot occur: cap is finite).
            let mut m = (cap.to_f64() * GRID).clamp(0.0, MAX_TICKS as f64) as i64;
            // The nearest f64 of an exact cap can overshoot ⌊cap·2⁴⁰⌋ by a step (never for an
            // f64 cap). The first test stands alone: as a plain `while`, LLVM vectorizes the
            // early-exit loop and evaluates 16 candidates per interval to take the first.
            if m > 0 && S::from_dyadic(m, GRID_BITS) > cap {
                m -= 1;
                while m > 0 && S::from_dyadic(m, GRID_BITS) > cap {
                    m -= 1;
                }
            }
            on = on.min(m);
        }
        self.end_ticks = (a_ticks + on).min(MAX_TICKS);
        Some((a, S::from_dyadic(self.end_ticks, GRID_BITS), b_a))
    }
}

/// The random budget-clipped on/off attacker.
pub struct RandomOnOff<S: Scalar> {
    lazy: Lazy<S, OnOffGen<S>>,
}

impl<S: Scalar> RandomOnOff<S> {
    /// Target `frequency` intervals per unit time and `duty` fraction of time jammed.
    ///
    /// # Panics
    /// If `frequency` ≤ 0 or `duty` ∉ (0, 1).
    pub fn new(kappa: S, rho: S, frequency: f64, duty: f64, seed: u64) -> Self {
        assert!(frequency > 0.0, "frequency must be > 0");
        assert!(duty > 0.0 && duty < 1.0, "duty must be in (0, 1)");
        let clip = rho < S::one();
        let gen = OnOffGen {
            rng: attacker_rng(seed),
            mean_off: (1.0 - duty) / frequency,
            mean_on: duty / frequency,
            end_ticks: 0,
            one_minus_rho: S::one() - rho.clone(),
            clip,
        };
        Self {
            lazy: Lazy::new(gen, kappa, rho),
        }
    }
}

impl<S: Scalar> Attack<S> for RandomOnOff<S> {
    fn kind(&self) -> &'static str {
        "random"
    }
    fn jammed(&mut self, t: &S, _: &AttemptContext<'_, S>) -> bool {
        self.lazy.jammed(t)
    }
    fn budget(&mut self, t: &S) -> S {
        self.lazy.budget(t)
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
        self.lazy.take_violations()
    }
    fn finish(&mut self, until: &S) {
        self.lazy.finish(until)
    }
    fn record(&mut self) {
        self.lazy.record()
    }
    fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.lazy.intervals(until, cap)
    }
    fn record_into(&mut self, buffer: Vec<(S, S)>) {
        self.lazy.record_into(buffer)
    }
    fn take_intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.lazy.take_intervals(until, cap)
    }
    fn frozen_answers(&mut self) -> FrozenAnswers<'_, S> {
        FrozenAnswers::Steps(self)
    }
}

impl<S: Scalar> StepSource<S> for RandomOnOff<S> {
    fn next_steps(&mut self, until: &S, max: usize, out: &mut Vec<Step<S>>) -> bool {
        self.lazy.next_steps(until, max, out)
    }
    fn bucket(&self) -> &Bucket<S> {
        self.lazy.bucket()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;

    fn count_in(a: &mut RandomOnOff<f64>, horizon: f64) -> (usize, f64) {
        a.record();
        let ctx = AttemptContext {
            agent: 0,
            slot: 0,
            pending: &[],
        };
        let mut t = 0.0;
        let mut jammed = 0usize;
        let steps = 200_000;
        for _ in 0..steps {
            if a.jammed(&t, &ctx) {
                jammed += 1;
            }
            assert!(a.budget(&t) >= -1e-9);
            t += horizon / steps as f64;
        }
        a.finish(&horizon);
        assert!(a.take_violations().is_empty());
        (
            a.intervals(&horizon, usize::MAX).len(),
            jammed as f64 / steps as f64,
        )
    }

    #[test]
    fn low_and_high_frequency_like_the_paper() {
        let (n, _) = count_in(&mut RandomOnOff::new(0.2, 0.8, 1.4, 0.8, 1), 5.0);
        assert!((2..=15).contains(&n), "{n}");
        let (n, duty) = count_in(&mut RandomOnOff::new(0.2, 0.8, 1587.0, 0.8, 1), 5.0);
        assert!((7500..=8400).contains(&n), "{n}");
        assert!(duty > 0.6 && duty <= 0.81, "{duty}");
    }

    #[test]
    fn the_generator_gives_the_budget_at_each_start() {
        // IntervalGen's contract: b(a) is the bucket's own b(a) when the interval is made (the
        // cursor passes it to Bucket::jam_from instead of computing it again), in f64 and in
        // exact rationals alike; the budget-capped durations keep b ≥ 0 (the cap of the module
        // docs), so every interval here leaves a non-negative budget.
        fn walk<S: Scalar>(kappa: S, rho: S) {
            // (as RandomOnOff::new makes it: 50 intervals per unit time, 90% jammed)
            let mut gen = OnOffGen {
                rng: attacker_rng(7),
                mean_off: 0.1 / 50.0,
                mean_on: 0.9 / 50.0,
                end_ticks: 0,
                one_minus_rho: S::one() - rho.clone(),
                clip: true,
            };
            let mut bucket = Bucket::new(kappa, rho);
            let mut capped = 0;
            for _ in 0..500 {
                let (a, e, b_a) = gen.next(&bucket).expect("an interval");
                assert!(b_a == bucket.at(&a));
                let b = bucket.jam(&a, &e);
                assert!(b >= -S::tolerance(crate::exact::tolerance::BUDGET_ABS));
                capped += usize::from(b.to_f64() < 1e-9);
            }
            // (the cap is reached: the budget runs out at the end of some intervals)
            assert!(capped > 0);
        }
        walk(0.2, 0.8);
        walk(
            BigRational::new(1.into(), 5.into()),
            BigRational::new(4.into(), 5.into()),
        );
    }

    #[test]
    fn next_steps_leave_the_attacker_as_the_queries_would() {
        // StepSource's contract: after the chunks up to `until`, the attacker is where
        // time-ordered queries up to each step's end leave it. So the budget, the answers, the
        // recorded intervals and the violations after `until` (inside the last step, whose
        // interval ends past `until`, and beyond it) are the queried attacker's.
        let ctx = AttemptContext {
            agent: 0,
            slot: 0,
            pending: &[],
        };
        for (seed, until) in [(1, 0.3), (2, 0.45), (3, 0.61)] {
            // (50 intervals per unit time, 90% jammed: the budget cap is reached)
            let mut chunked = RandomOnOff::<f64>::new(0.2, 0.8, 50.0, 0.9, seed);
            let mut queried = RandomOnOff::<f64>::new(0.2, 0.8, 50.0, 0.9, seed);
            chunked.record();
            queried.record();
            let mut steps = Vec::new();
            // (chunks of 4, as the engine asks: each call pushes at most `max` more)
            while !chunked.next_steps(&until, 4, &mut steps) {}
            let last = steps.last().expect("a step").clone();
            // (more than one chunk)
            assert!(last.end > until && steps.len() > 4, "{} steps", steps.len());
            // (the other attacker queried at the steps' starts up to `until`, in time order)
            for s in &steps {
                assert!(queried.budget(&s.a.min(until)) >= 0.0);
            }
            let inside = (last.a.max(until) + last.end) / 2.0;
            let mut after = [until, inside, last.end, last.end + 0.01, until + 0.5];
            after.sort_by(f64::total_cmp);
            for t in after {
                assert_eq!(
                    chunked.budget(&t),
                    queried.budget(&t),
                    "b({t}), seed {seed}"
                );
                assert_eq!(chunked.jammed(&t, &ctx), queried.jammed(&t, &ctx), "{t}");
            }
            chunked.finish(&(until + 1.0));
            queried.finish(&(until + 1.0));
            let recorded = chunked.intervals(&(until + 1.0), usize::MAX);
            assert_eq!(recorded, queried.intervals(&(until + 1.0), usize::MAX));
            // (the steps' intervals are the first recorded ones)
            assert!(recorded.len() > steps.len());
            for (s, r) in steps.iter().zip(&recorded) {
                assert_eq!((s.a, s.end), *r);
            }
            assert_eq!(chunked.take_violations(), queried.take_violations());
        }
    }

    #[test]
    fn exact_and_float_ends_agree() {
        let mut f = RandomOnOff::<f64>::new(0.2, 0.8, 100.0, 0.5, 3);
        let mut e = RandomOnOff::<BigRational>::new(
            BigRational::new(1.into(), 5.into()),
            BigRational::new(4.into(), 5.into()),
            100.0,
            0.5,
            3,
        );
        f.record();
        e.record();
        f.finish(&1.0);
        e.finish(&BigRational::from_integer(1.into()));
        let fi = f.intervals(&1.0, 1000);
        let ei = e.intervals(&BigRational::from_integer(1.into()), 1000);
        assert_eq!(fi.len(), ei.len());
        for (x, y) in fi.iter().zip(&ei) {
            assert_eq!(x.0.to_ratio(), y.0);
            assert_eq!(x.1.to_ratio(), y.1);
        }
    }
}
