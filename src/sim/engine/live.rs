//! The intervals of a lazily generated attack (`random`, `schedule`), held by the engine
//! before settling so that an agent's jammed attempts can be answered ahead of the other
//! agents' events (`control::skip_jammed`), and every other answer too: once the engine holds
//! them, the attacker's own time-ordered cursor is past the queries and is no longer asked.
//!
//! ```text
//! steps[start..]: the intervals [a, e] not yet passed by the time-ordered events, in order
//! answer at t: the first step with e ≥ t;  jammed iff a ≤ t;  b(t) by Step::budget
//! ```
//! The steps come from [`StepSource::next_steps`] in chunks of [`LIVE_CHUNK`], which generates,
//! passes and records the intervals as the attacker's time-ordered queries up to their ends
//! would: the run's violations and traces, cut at its end, are the same. After settling the
//! frozen phase takes over the steps not yet passed ([`LiveSteps::take_rest`]).
use crate::attack::{Bucket, Step, StepSource};
use crate::exact::Scalar;

/// The look ahead compares this many ends at once.
pub(super) const LOOKAHEAD: usize = 8;

/// How many of the first [`LOOKAHEAD`] of the sorted `ends` are before t: compared all at
/// once, the passed ones are the low bits of the mask (no branch per step).
#[inline(always)]
pub(super) fn passed_ends<S: PartialOrd>(ends: &[S], t: &S) -> usize {
    let mask = ends[..LOOKAHEAD]
        .iter()
        .enumerate()
        .fold(0u32, |m, (k, e)| m | u32::from(*e < *t) << k);
    (!mask).trailing_zeros() as usize
}

/// How many of the sorted `ends` are before t (the index of the first end ≥ t, `ends.len()`
/// if none), by galloping: the ends at 1, 2, 4, … − 1 until one is ≥ t, then a binary search
/// between the last two probes, O(log d) comparisons for an answer d (a budget query at a
/// window start, or an answer after attempts passed over, moves hundreds of steps on).
#[inline]
pub(super) fn ends_before<S: PartialOrd>(ends: &[S], t: &S) -> usize {
    let mut hi = 1;
    while hi <= ends.len() && ends[hi - 1] < *t {
        hi *= 2;
    }
    // ends[lo - 1] < t (lo = hi / 2 ≥ 1), or lo = 0; and ends[hi - 1] ≥ t, or hi > len
    let lo = hi / 2;
    let hi = hi.min(ends.len());
    lo + ends[lo..hi].partition_point(|e| *e < *t)
}

/// Intervals fetched at once.
pub(super) const LIVE_CHUNK: usize = 256;

/// The engine's window of attack intervals (see the module docs).
#[derive(Debug)]
pub(super) struct LiveSteps<S> {
    steps: Vec<Step<S>>,
    /// The steps' ends, then [`LOOKAHEAD`] copies of the last one (a look ahead passes a few
    /// steps at a time, as randomly as the attempt times: they are counted over a window of
    /// the sorted ends rather than branched on one by one, as in the frozen phase).
    ends: Vec<S>,
    /// The first step whose end is ≥ the time of the last time-ordered query.
    start: usize,
    /// The last step covers every time up to the horizon (no more to fetch).
    done: bool,
    bucket: Bucket<S>,
}

impl<S: Scalar> LiveSteps<S> {
    pub(super) fn new(bucket: Bucket<S>) -> Self {
        Self {
            steps: Vec::with_capacity(2 * LIVE_CHUNK),
            ends: Vec::with_capacity(2 * LIVE_CHUNK + LOOKAHEAD),
            start: 0,
            done: false,
            bucket,
        }
    }

    /// Move `c` (≥ `start`) to the first step with end ≥ t ≤ `horizon`, fetching intervals
    /// from `src` as needed; `c` is left at the last step if the source ends before t.
    ///
    /// The walk over the held steps is inlined at every query; only when it reaches their end
    /// with more to fetch does it go on in [`Self::seek_fetching`] (once per chunk of
    /// [`LIVE_CHUNK`]). With the fetch in it, the whole seek was a call at every query
    /// (`paper-deterministic` until settle: 2.2% more instructions).
    #[inline(always)]
    fn seek(&mut self, src: &mut dyn StepSource<S>, horizon: &S, c: &mut usize, t: &S) {
        let len = self.steps.len();
        while *c < len {
            let passed = passed_ends(&self.ends[*c..*c + LOOKAHEAD], t);
            *c += passed;
            if passed < LOOKAHEAD {
                break;
            }
        }
        if *c < len {
            return;
        }
        if self.done {
            // (as at the end of `seek_fetching`: the last step answers)
            *c = len.saturating_sub(1);
            return;
        }
        self.seek_fetching(src, horizon, c, t);
    }

    /// [`Self::seek`] past the held steps: fetch chunks until a step ends at or after t, or
    /// the source is done.
    #[inline(never)]
    fn seek_fetching(&mut self, src: &mut dyn StepSource<S>, horizon: &S, c: &mut usize, t: &S) {
        loop {
            let len = self.steps.len();
            while *c < len {
                let passed = passed_ends(&self.ends[*c..*c + LOOKAHEAD], t);
                *c += passed;
                if passed < LOOKAHEAD {
                    break;
                }
            }
            if *c < len || self.done {
                break;
            }
            // The passed steps go before the next chunk comes (no growth beyond two chunks
            // plus what the agents look ahead).
            *c = len;
            if self.start > 0 {
                self.steps.drain(..self.start);
                self.ends.drain(..self.start);
                *c -= self.start;
                self.start = 0;
            }
            // A chunk more than the held steps (from `start` on: an agent's look ahead can be
            // many chunks past the time-ordered queries, through a budget-starved attacker's
            // short intervals).
            self.done = src.next_steps(horizon, LIVE_CHUNK, &mut self.steps);
            self.ends.truncate(*c);
            self.ends
                .extend(self.steps[*c..].iter().map(|s| s.end.clone()));
            if let Some(last) = self.steps.last() {
                self.ends
                    .extend(std::iter::repeat_n(last.end.clone(), LOOKAHEAD));
            }
        }
        // A source always ends with a step covering the horizon (the end marker, or an
        // interval past it); should one not, the last step answers.
        *c = (*c).min(self.steps.len().saturating_sub(1));
    }

    /// Whether an attempt at t is jammed, for a time-ordered query (t nondecreasing over
    /// these calls and [`Self::budget`]).
    #[inline]
    pub(super) fn jammed(&mut self, src: &mut dyn StepSource<S>, horizon: &S, t: &S) -> bool {
        let mut c = self.start;
        self.seek(src, horizon, &mut c, t);
        self.start = c;
        self.steps.get(c).is_some_and(|s| s.jammed(t))
    }

    /// b(t), for a time-ordered query.
    pub(super) fn budget(&mut self, src: &mut dyn StepSource<S>, horizon: &S, t: &S) -> S {
        let mut c = self.start;
        self.seek(src, horizon, &mut c, t);
        self.start = c;
        match self.steps.get(c) {
            Some(s) => s.budget(&self.bucket, t),
            None => self.bucket.kappa().clone(),
        }
    }

    /// A cursor for one agent's look ahead: from the first step not yet passed.
    #[inline]
    pub(super) fn cursor(&self) -> usize {
        self.start
    }

    /// Whether an attempt at t is jammed, for a query ahead of the time-ordered ones; `c` is
    /// the caller's cursor ([`Self::cursor`], t nondecreasing over its calls, none between a
    /// time-ordered query and them).
    #[inline]
    pub(super) fn jammed_ahead(
        &mut self,
        src: &mut dyn StepSource<S>,
        horizon: &S,
        c: &mut usize,
        t: &S,
    ) -> bool {
        self.seek(src, horizon, c, t);
        self.steps.get(*c).is_some_and(|s| s.jammed(t))
    }

    /// The steps not yet passed, and whether they cover the horizon (for the frozen phase).
    pub(super) fn take_rest(&mut self, out: &mut Vec<Step<S>>) -> bool {
        out.extend(self.steps.drain(self.start..));
        self.steps.clear();
        self.ends.clear();
        self.start = 0;
        self.done
    }

    /// The bucket (κ and ρ for [`Step::budget`]).
    pub(super) fn bucket(&self) -> &Bucket<S> {
        &self.bucket
    }
}

#[cfg(test)]
mod tests {
    use super::{ends_before, LiveSteps, LIVE_CHUNK};
    use crate::attack::{Attack, AttemptContext, FrozenAnswers, Schedule};
    use crate::exact::Scalar;

    /// `ends_before` counts what a linear walk counts: the ends before t, on sorted ends with
    /// repeats, for t below, between, on and above them, and on no ends at all.
    #[test]
    fn galloping_counts_the_ends_before_t() {
        use rand::{RngCore, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut next = move || rng.next_u64();
        for _ in 0..20_000 {
            let len = (next() % 40) as usize;
            let mut ends: Vec<f64> = (0..len).map(|_| (next() % 30) as f64).collect();
            ends.sort_by(f64::total_cmp);
            let t = (next() % 34) as f64 - 2.0 + 0.5 * (next() % 2) as f64;
            let want = ends.iter().take_while(|e| **e < t).count();
            assert_eq!(ends_before(&ends, &t), want, "{ends:?} {t}");
        }
        assert_eq!(ends_before::<f64>(&[], &1.0), 0);
    }

    /// A schedule of `count` intervals of 0.3 ms every 0.7 ms (several chunks of them).
    fn intervals(count: usize) -> Vec<(f64, f64)> {
        (0..count)
            .map(|k| (0.0007 * k as f64 + 0.0002, 0.0007 * k as f64 + 0.0005))
            .collect()
    }

    /// The engine's window answers as the attacker's own time-ordered cursor does (jammed and
    /// b(t)), and its look aheads as the interval list says, over many chunks, with look aheads
    /// interleaved between the time-ordered queries and intervals running out before the end.
    #[test]
    fn live_steps_answer_as_the_attacker_does() {
        let list = intervals(5 * LIVE_CHUNK + 17);
        let horizon = 1.0;
        let mut held = Schedule::new(0.2, 0.8, list.clone());
        let mut reference = Schedule::new(0.2, 0.8, list.clone());
        let mut live = match held.frozen_answers() {
            FrozenAnswers::Steps(src) => LiveSteps::new(src.bucket().clone()),
            _ => panic!("a schedule hands over steps"),
        };
        let brute = |t: f64| list.iter().any(|&(a, e)| a <= t && t <= e);
        let ctx = AttemptContext {
            agent: 0,
            slot: 0,
            pending: &[],
        };
        // Query times on a grid that meets the interval ends, 0.1 ms apart, to t = 1.
        let mut jammed_seen = 0;
        for k in 0..10_000u64 {
            let t = k as f64 * 0.0001;
            let FrozenAnswers::Steps(src) = held.frozen_answers() else {
                unreachable!()
            };
            if k % 3 == 0 {
                let b = live.budget(src, &horizon, &t);
                assert!(
                    b == reference.budget(&t),
                    "b({t}): {b} against {}",
                    reference.budget(&t)
                );
            } else {
                let j = live.jammed(src, &horizon, &t);
                assert_eq!(j, reference.jammed(&t, &ctx), "jammed at {t}");
                jammed_seen += usize::from(j);
            }
            // A look ahead of up to 40 queries (2.8 ms).
            if k % 7 == 0 {
                let FrozenAnswers::Steps(src) = held.frozen_answers() else {
                    unreachable!()
                };
                let mut c = live.cursor();
                for m in 1..=(k % 40) {
                    let ta = t + m as f64 * 0.00007;
                    if ta > horizon {
                        break;
                    }
                    assert_eq!(
                        live.jammed_ahead(src, &horizon, &mut c, &ta),
                        brute(ta),
                        "look ahead at {ta}"
                    );
                }
            }
        }
        assert!(jammed_seen > 1000, "the queries meet the intervals");
        // At the end, the steps handed over start with the one covering the last query.
        let mut rest = Vec::new();
        assert!(live.take_rest(&mut rest), "the schedule ended before t = 1");
        assert_eq!(rest.len(), 1, "only the end marker is left");
        assert!(rest[0].a == f64::far_future());
    }

    /// A look ahead many chunks past the time-ordered queries (a budget-starved attacker's
    /// intervals are short and dense) fetches as many chunks as it needs. It used to ask the
    /// source for at most `LIVE_CHUNK` steps in all, held ones included, get none once a chunk
    /// was held, and loop for ever (found by a differential fuzz of `simulate` against the
    /// build before the fast paths: a `random` attack with duty 0.95 > ρ = 0.8).
    #[test]
    fn a_look_ahead_past_several_chunks_returns() {
        let (tx, rx) = std::sync::mpsc::channel();
        std::thread::spawn(move || {
            // 10 chunks of intervals 1 µs long, every 10 µs.
            let count = 10 * LIVE_CHUNK;
            let list: Vec<(f64, f64)> = (0..count)
                .map(|k| (1e-5 * k as f64 + 2e-6, 1e-5 * k as f64 + 3e-6))
                .collect();
            let brute = |t: f64| list.iter().any(|&(a, e)| a <= t && t <= e);
            let mut held = Schedule::new(0.2, 0.8, list.clone());
            let FrozenAnswers::Steps(src) = held.frozen_answers() else {
                unreachable!("a schedule hands over steps")
            };
            let mut live = LiveSteps::new(src.bucket().clone());
            let horizon = 1.0;
            // No time-ordered query yet: the cursor starts at the first step.
            let mut c = live.cursor();
            let mut answers = Vec::new();
            for t in [2.5e-6, 0.0040025, 0.0120025, 0.0251, 0.02550025] {
                answers.push((live.jammed_ahead(src, &horizon, &mut c, &t), brute(t)));
            }
            let _ = tx.send(answers);
        });
        let answers = rx
            .recv_timeout(std::time::Duration::from_secs(60))
            .expect("the look ahead returns");
        for (k, (got, want)) in answers.into_iter().enumerate() {
            assert_eq!(got, want, "query {k}");
        }
    }
}
