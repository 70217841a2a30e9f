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
use crate::attack::{Bucket, PureAnswers, Step, StepSource};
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
    #[inline]
    fn seek(&mut self, src: &mut dyn StepSource<S>, horizon: &S, c: &mut usize, t: &S) {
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

/// The answers to one agent's look ahead (`control::skip_jammed`).
pub(super) enum Ahead<'a, S: Scalar> {
    /// Closed forms ([`crate::attack::FrozenAnswers::Pure`]).
    Pure(&'a dyn PureAnswers<S>),
    /// The engine's window of intervals, with the agent's cursor.
    Steps {
        src: &'a mut dyn StepSource<S>,
        live: &'a mut LiveSteps<S>,
        c: usize,
        horizon: &'a S,
    },
}

impl<S: Scalar> Ahead<'_, S> {
    /// Whether an attempt at t is jammed (t nondecreasing over the calls).
    #[inline]
    pub(super) fn jammed(&mut self, t: &S) -> bool {
        match self {
            Self::Pure(p) => p.jammed_at(t),
            Self::Steps {
                src,
                live,
                c,
                horizon,
            } => live.jammed_ahead(*src, horizon, c, t),
        }
    }
}
