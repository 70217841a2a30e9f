//! The frozen phase: after the run settles (`RunOptions::continue_after_settle`) the state no
//! longer changes, and only the attempts (the attack's answer, φₖ into φ̂ of eq:phi_hat_def,
//! tₖ₊₁ drawn), the window starts (b(wΔ̂ⁱ) recorded) and the count of the events still queued
//! remain.
//!
//! When the attack's answers are functions of the query time alone
//! ([`FrozenAnswers::Pure`], [`FrozenAnswers::Steps`]: the attempt-independent attacks of
//! Assumption:deterministic_sync) and every agent draws its times from a stream of its own
//! ([`AttemptTimes::streams_per_agent`]), the phase runs **agent by agent** instead of through
//! the event queue:
//!
//! ```text
//! for each chunk of attack intervals [a, e] (lazy attacks: ≤ 1024 of them; closed forms: one),
//!   cut into spans of 128·maxᵢ Δⁱ:
//!     for each agent i: its attempts t ≤ span end, in order:
//!         φ = 0 iff a ≤ t for the first interval with e ≥ t      (a cursor, no search)
//!         φ into φ̂ⁱ, tₖ₊₁ⁱ drawn from agent i's stream
//!       then its window starts wΔ̂ⁱ ≤ span end: b(wΔ̂ⁱ) from the same intervals
//!     the span's jammed times, merged into time order, to the attack (`Attack::frozen_blocked`)
//! ```
//!
//! When windows are recorded, the attempts no output reads are passed over: once agent i's
//! window has a success, φ̂ⁱ = 1 whatever its next attempts give (eq:phi_hat_def), and of them
//! only the window's last is recorded, so the others are skipped in agent i's stream
//! ([`AttemptTimes::skip_attempts`]) and only counted as events (not where the attack wants the
//! jammed time of every attempt, [`crate::attack::Attack::wants_every_blocked`]). Under
//! `paper-deterministic` (duty 0.8, γⁱ = 589 … 834) a window's first success comes after a few
//! attempts, so most of the window is skipped.
//!
//! An attack answered in time order whose intervals depend on one agent's attempts alone (the
//! window-optimal attacker and its target, [`crate::attack::Attack::frozen_target`]) is first
//! handed that agent's attempts to the horizon, drawn from a copy of its stream
//! ([`AttemptTimes::future_attempts`]); it then decides its intervals as the in-order queries
//! would and answers as [`FrozenAnswers::Steps`], so the phase runs agent by agent too
//! (`drive_target`; not where the two could differ, `Optimal`'s `drive_frozen`).
//!
//! The outcome is the in-order loop's ([`Engine::run_frozen_in_order`]): each agent's draws come
//! in the same order from its own stream, the answers are the same functions of t computed by
//! the same formulas ([`crate::attack::Step`]), φ̂ⁱ and the budgets are per-agent lists, and
//! the event count adds the same events. `frozen_by_agent_equals_in_order` in this module's
//! tests runs both on every attack kind and compares the outcomes.
use super::control::{push_window_bit, window_time};
use super::live::{ends_before, passed_ends, LOOKAHEAD};
use super::{Engine, EventKind};
use crate::attack::{Bucket, FrozenAnswers, JamForm, PureAnswers, Step};
use crate::exact::Scalar;
use crate::protocol::{AttemptOutcome, AttemptTimes};
use crate::sim::queue::Queue;

/// At most this many attack intervals per chunk (or n, when larger, up to [`MAX_CHUNK_STEPS`]:
/// a chunk's set-up visits every agent).
const CHUNK_STEPS: usize = 1024;
/// The most attack intervals per chunk (2.6 MB of f64 steps).
const MAX_CHUNK_STEPS: usize = 1 << 16;
/// A span covers this many Δⁱ of the slowest agent.
const SPAN_SLOTS: i64 = 128;

#[cfg(test)]
thread_local! {
    /// Attempts passed over unanswered on this thread (the tests check that the path is taken).
    pub(super) static PASSED_OVER: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
    /// Look aheads after a hold expiry that used up the agent's attempts (its queued attempt
    /// then cancelled), on this thread.
    pub(super) static LISTS_ENDED_AHEAD: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
    /// Attacks driven to the horizon by their target's attempts (`drive_target`), on this
    /// thread.
    pub(super) static DRIVEN: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// The answers of one chunk.
enum Oracle<'s, S: Scalar> {
    Steps {
        steps: &'s [Step<S>],
        /// The steps' ends, then [`LOOKAHEAD`] copies of the last one.
        ends: &'s [S],
        /// The steps' starts (the cursor's lines, apart from the budgets' steps).
        starts: &'s [S],
        bucket: &'s Bucket<S>,
    },
    /// Closed forms, with "jammed at t?" as data when it is a [`JamForm`] (evaluated inline).
    Pure(&'s dyn PureAnswers<S>, Option<JamForm<S>>),
}

impl<S: Scalar> Oracle<'_, S> {
    /// Whether t is jammed; `c` is the caller's cursor over the steps (nondecreasing t).
    #[inline(always)]
    fn jammed(&self, c: &mut usize, t: &S) -> bool {
        match self {
            Self::Steps { ends, starts, .. } => {
                // The first step with end ≥ t (the chunk's last step ends at or after every t
                // asked, or is the end marker). An agent passes a few steps between attempts,
                // as randomly as its attempt times: they are counted over a window of the
                // sorted ends rather than branched on one by one; past those, after attempts
                // passed over, by galloping.
                let passed = passed_ends(&ends[*c..], t);
                *c += passed;
                if passed == LOOKAHEAD {
                    *c += ends_before(&ends[*c..], t);
                }
                // Step::jammed on the starts' copy.
                starts[*c] <= *t
            }
            Self::Pure(_, Some(form)) => form.jammed(t),
            Self::Pure(p, None) => p.jammed_at(t),
        }
    }

    /// b(t), with its own cursor `c`.
    #[inline]
    fn budget(&self, c: &mut usize, t: &S) -> S {
        match self {
            Self::Steps {
                steps,
                ends,
                bucket,
                ..
            } => {
                // (the first step with end ≥ t: a window start is hundreds of steps on)
                *c += ends_before(&ends[*c..], t);
                steps[*c].budget(bucket, t)
            }
            Self::Pure(p, _) => p.budget_at(t),
        }
    }
}

/// Merge the nondecreasing runs `data[bounds[r]..bounds[r + 1]]` into one nondecreasing
/// sequence, left in `data` (`scratch` and `next` are reused buffers).
fn merge_runs<S: PartialOrd + Clone>(
    data: &mut Vec<S>,
    scratch: &mut Vec<S>,
    bounds: &mut Vec<usize>,
    next: &mut Vec<usize>,
) {
    while bounds.len() > 2 {
        // Every element is written once per pass: size the output, then fill it by index.
        scratch.clear();
        if let Some(first) = data.first() {
            scratch.resize(data.len(), first.clone());
        }
        next.clear();
        next.push(0);
        let mut o = 0;
        let mut r = 0;
        while r + 1 < bounds.len() {
            let (lo, mid) = (bounds[r], bounds[r + 1]);
            let hi = if r + 2 < bounds.len() {
                bounds[r + 2]
            } else {
                mid
            };
            let (mut i, mut j) = (lo, mid);
            while i < mid && j < hi {
                // Ties from the left run first (equal times are equal values anyway); which run
                // gives the next element is as random as the attempt times, so it is selected,
                // not branched on.
                let right = data[j] < data[i];
                let pick = std::hint::select_unpredictable(right, j, i);
                scratch[o] = data[pick].clone();
                o += 1;
                j += usize::from(right);
                i += usize::from(!right);
            }
            for src in [i..mid, j..hi] {
                let len = src.len();
                scratch[o..o + len].clone_from_slice(&data[src]);
                o += len;
            }
            next.push(o);
            r += 2;
        }
        std::mem::swap(data, scratch);
        std::mem::swap(bounds, next);
    }
}

impl<S: Scalar, A: AttemptTimes<S>, Q: Queue<S>> Engine<'_, S, A, Q> {
    /// The events after settling: agent by agent when the attack's answers are functions of
    /// the time and the attempt times allow it, slot by slot for an attack that decides at
    /// each slot's first attempt (`slots`), otherwise in time order
    /// ([`Self::run_frozen_in_order`]).
    pub(super) fn run_frozen(&mut self) {
        let fast = self.frozen_by_agent && self.times.streams_per_agent();
        if fast && matches!(self.attack.frozen_answers(), FrozenAnswers::InOrder) {
            self.drive_target();
        }
        match self.attack.frozen_answers() {
            FrozenAnswers::Pure(_) | FrozenAnswers::Steps(_) if fast => self.run_frozen_by_agent(),
            FrozenAnswers::Slots(_) if self.by_slot => self.run_frozen_by_slot(),
            _ => {
                self.run_frozen_in_order(None);
            }
        }
    }

    /// An attack whose intervals depend on one agent's attempts alone
    /// ([`crate::attack::Attack::frozen_target`]) is handed that agent's attempts to the
    /// horizon, its pending one and the later ones its stream will give
    /// ([`AttemptTimes::future_attempts`], drawn from a copy): its answers are then
    /// [`FrozenAnswers::Steps`] and the phase runs agent by agent. Otherwise nothing changes.
    fn drive_target(&mut self) {
        let horizon = self.sys.horizon.clone();
        // (asked first as if queried at the horizon, the weaker condition: most attackers have
        // no target, and then the agents' windows are not looked at)
        if self.attack.frozen_target(&horizon, true).is_none() {
            return;
        }
        // The in-order loop asks b(W) at every window start W ≤ the horizon.
        let at_horizon =
            self.windows.is_some() && (0..self.agents.len()).any(|i| self.window_at(i, &horizon));
        let Some(j) = self.attack.frozen_target(&horizon, at_horizon) else {
            return;
        };
        if j >= self.agents.len() {
            return;
        }
        let mut attempts = Vec::new();
        if let Some(t) = self.pending[j].clone().filter(|t| *t <= horizon) {
            let k = self.agents[j].slot;
            // One attempt a slot (Def:Communication): room for the slots to the horizon, so
            // that the list is allocated once (capped: the protocol may list fewer).
            let slots = (horizon.to_f64() / self.sys.deltas[j].to_f64()).ceil() - k as f64;
            attempts.reserve((slots.clamp(0.0, 1e6) as usize) + 2);
            attempts.push((k, t));
            if !self
                .times
                .future_attempts(j, k + 1, &horizon, &mut attempts)
            {
                return;
            }
        }
        let driven = self.attack.drive_frozen(&attempts, &horizon, at_horizon);
        #[cfg(test)]
        DRIVEN.with(|c| c.set(c.get() + u64::from(driven)));
        let _ = driven;
    }

    /// Whether one of agent i's window starts still to come is exactly at `t`
    /// ([`window_time`]: (wγⁱ)Δⁱ, nondecreasing in w, so only w next to t/(γⁱΔⁱ) can be).
    fn window_at(&self, i: usize, t: &S) -> bool {
        let first = self.agents[i].next_window;
        let length = self.sys.gammas[i] as f64 * self.sys.deltas[i].to_f64();
        let q = (t.to_f64() / length).round();
        if !(0.0..1e15).contains(&q) {
            return false;
        }
        let w = q as u64;
        let gamma = self.sys.gammas[i];
        (w.saturating_sub(1)..=w + 1).any(|w| {
            // (wγⁱ beyond i64: no window start the engine reaches)
            w >= first
                && w.checked_mul(gamma).is_some_and(|s| s <= i64::MAX as u64)
                && window_time(self.sys, i, w) == *t
        })
    }

    /// The events other than attempts and window starts still queued, counted as the in-order
    /// loop counts them: a hold expiry or an end of gⁱ at t ≤ horizon once; a crossing whose
    /// agent has none pending not at all; a stale one (moved later, to c) once if c ≤ horizon.
    pub(super) fn count_queued_frozen_events(&mut self) {
        let n = self.agents.len();
        let horizon = &self.sys.horizon;
        for i in 0..n {
            for kind in [EventKind::Expiry, EventKind::GEnd, EventKind::Cross] {
                let Some(t) = self.queued(kind, i) else {
                    continue;
                };
                if t > horizon {
                    continue;
                }
                let counted = match (kind, self.agents[i].cross()) {
                    (EventKind::Cross, None) => false,
                    (EventKind::Cross, Some(c)) if c > t => c <= horizon,
                    _ => true,
                };
                self.events += u64::from(counted);
            }
        }
    }

    /// The frozen phase agent by agent (see the module docs).
    fn run_frozen_by_agent(&mut self) {
        self.count_queued_frozen_events();
        let n = self.agents.len();
        let horizon = self.sys.horizon.clone();
        let mut t_lo = self.t_settle.clone().unwrap_or_else(S::zero);
        let slowest = self
            .sys
            .deltas
            .iter()
            .cloned()
            .reduce(|a, b| a.max_of(b))
            .unwrap_or_else(S::one);
        let span = S::from_i64(SPAN_SLOTS) * slowest;
        let mut next_window: Vec<Option<S>> = (0..n)
            .map(|i| self.queue.key(EventKind::Window.slot(n, i)).cloned())
            .collect();
        let want_blocked = self.attack.wants_blocked();
        let runs_taken = self.attack.takes_blocked_runs();
        // Attempts no output reads may be passed over (see `frozen_span`).
        let may_skip = self.may_pass_over();
        let max_steps = CHUNK_STEPS.max(n).min(MAX_CHUNK_STEPS);
        let mut steps: Vec<Step<S>> = Vec::with_capacity(max_steps + 1);
        let mut ends: Vec<S> = Vec::with_capacity(max_steps + 1 + LOOKAHEAD);
        let mut starts: Vec<S> = Vec::with_capacity(max_steps + 1);
        let mut cursors = vec![0usize; n];
        let mut window_cursors = vec![0usize; n];
        let (mut blocked, mut scratch) = (Vec::new(), Vec::new());
        let (mut bounds, mut next_bounds) = (Vec::new(), Vec::new());
        let mut bucket: Option<Bucket<S>> = None;
        // The intervals the live phase holds and has not passed come first.
        let mut from_live = self.live.take();
        loop {
            // The next chunk of intervals; it covers every t ≤ cover.
            steps.clear();
            let mut live_done = None;
            if let Some(mut live) = from_live.take() {
                bucket = Some(live.bucket().clone());
                let done = live.take_rest(&mut steps);
                live_done = (!steps.is_empty()).then_some(done);
            }
            let done = match live_done {
                Some(done) => done,
                None => match self.attack.frozen_answers() {
                    FrozenAnswers::Steps(src) => {
                        if bucket.is_none() {
                            bucket = Some(src.bucket().clone());
                        }
                        src.next_steps(&horizon, max_steps, &mut steps)
                    }
                    FrozenAnswers::Pure(_) => true,
                    FrozenAnswers::InOrder | FrozenAnswers::Slots(_) => {
                        unreachable!("checked by run_frozen")
                    }
                },
            };
            let cover = match (done, steps.last()) {
                (false, Some(last)) => last.end.clone(),
                _ => horizon.clone(),
            };
            ends.clear();
            ends.extend(steps.iter().map(|s| s.end.clone()));
            starts.clear();
            starts.extend(steps.iter().map(|s| s.a.clone()));
            if let Some(last) = steps.last() {
                ends.extend(std::iter::repeat_n(last.end.clone(), LOOKAHEAD));
            }
            cursors.fill(0);
            window_cursors.fill(0);
            loop {
                let limit = t_lo.clone() + span.clone();
                let end = if limit > t_lo && limit < cover {
                    limit
                } else {
                    cover.clone()
                };
                blocked.clear();
                bounds.clear();
                bounds.push(0);
                self.frozen_span(
                    &end,
                    &steps,
                    &ends,
                    &starts,
                    bucket.as_ref(),
                    &mut cursors,
                    &mut window_cursors,
                    &mut next_window,
                    want_blocked.then_some((&mut blocked, &mut bounds)),
                    may_skip,
                );
                if want_blocked && runs_taken {
                    if !blocked.is_empty() {
                        self.attack.frozen_blocked_runs(&blocked, &bounds);
                    }
                } else if want_blocked {
                    merge_runs(&mut blocked, &mut scratch, &mut bounds, &mut next_bounds);
                    if !blocked.is_empty() {
                        self.attack.frozen_blocked(&blocked);
                    }
                }
                if end >= cover {
                    break;
                }
                t_lo = end;
            }
            if done {
                return;
            }
            t_lo = cover;
        }
    }

    /// Whether, after settling, the attempts no output reads may go unanswered: windows are
    /// recorded (φ̂ⁱ = 1 once a window has its success, eq:phi_hat_def, and only its last φ is
    /// kept), the attempt times do not read the outcome, and the attack does not want the
    /// jammed time of every attempt ([`crate::attack::Attack::wants_every_blocked`]). The
    /// agent-by-agent phase then skips them in the agents' streams (`frozen_span`), the
    /// slot-by-slot one draws them without answering them (`engine::slots`).
    pub(super) fn may_pass_over(&self) -> bool {
        self.windows.is_some()
            && !self.times.uses_outcome()
            && (!self.attack.wants_blocked() || !self.attack.wants_every_blocked())
    }

    /// Every agent's attempts and window starts at times ≤ `end` (and after the previous
    /// span), answered from `steps` (or the attack's closed forms); jammed times appended to
    /// `blocked`, one run per agent.
    ///
    /// With `may_skip`, the attempts whose outcome no output reads are passed over: once agent
    /// i's current Δ̂ⁱ-window has a success, its φ̂ⁱ is 1 whatever the next attempts give
    /// (eq:phi_hat_def), and of those only the window's last one is recorded
    /// ([`crate::sim::window::Windows::last_phi`]); the counts stopped at settling. So the
    /// attempts between are skipped ([`AttemptTimes::skip_attempts`]: agent i's stream as if
    /// drawn, every one of them certainly ≤ the horizon, so each is still counted as an
    /// event), and the window's last attempt is drawn and answered as usual.
    #[allow(clippy::too_many_arguments)]
    fn frozen_span(
        &mut self,
        end: &S,
        steps: &[Step<S>],
        ends: &[S],
        starts: &[S],
        bucket: Option<&Bucket<S>>,
        cursors: &mut [usize],
        window_cursors: &mut [usize],
        next_window: &mut [Option<S>],
        mut blocked: Option<(&mut Vec<S>, &mut Vec<usize>)>,
        may_skip: bool,
    ) {
        let Engine {
            sys,
            times,
            attack,
            agents,
            pending,
            windows,
            events,
            ..
        } = self;
        let oracle = match (attack.frozen_answers(), bucket) {
            (FrozenAnswers::Pure(p), _) => Oracle::Pure(p, p.jam_form()),
            (FrozenAnswers::Steps(_), Some(bucket)) => Oracle::Steps {
                steps,
                ends,
                starts,
                bucket,
            },
            _ => unreachable!("checked by run_frozen"),
        };
        let uses_outcome = times.uses_outcome();
        let mut used = 0;
        for i in 0..agents.len() {
            let a = &mut agents[i];
            let c = &mut cursors[i];
            let mut next = pending[i].clone();
            while let Some(t) = next.take_if(|t| *t <= *end) {
                *events += 1;
                let k = a.slot;
                let phi = !oracle.jammed(c, &t);
                if let Some((b, _)) = &mut blocked {
                    // Written always, kept when jammed: whether an attempt is jammed is as
                    // random as its time, so the append is not a branch on it.
                    if used == b.len() {
                        b.resize(used + 64, t.clone());
                    }
                    b[used] = t.clone();
                    used += usize::from(!phi);
                }
                if let Some(w) = windows.as_mut() {
                    push_window_bit(a, w, sys.gammas[i], i, phi);
                }
                let mut k_next = k + 1;
                // The window has its success and more than its last attempt left: pass over
                // all but the last (they are events up to the horizon, nothing else).
                if may_skip && a.phi_acc && a.window_left > 1 {
                    let count = a.window_left - 1;
                    if times.skip_attempts(i, k_next, count, &sys.horizon) {
                        #[cfg(test)]
                        PASSED_OVER.with(|c| c.set(c.get() + count));
                        *events += count;
                        a.window_left = 1;
                        k_next += count;
                    }
                }
                next = if uses_outcome {
                    let ave = S::affine(&a.ave, a.m, &t, &a.ave_t);
                    times.next_attempt(
                        i,
                        k + 1,
                        &AttemptOutcome {
                            time: &t,
                            success: phi,
                            ave: &ave,
                            degree: sys.graph.degree(i),
                            epsilon: &sys.epsilon,
                        },
                    )
                } else {
                    times.attempt(i, k_next)
                };
                a.slot = k_next;
                pending[i] = next.clone();
            }
            if let Some((_, bounds)) = &mut blocked {
                bounds.push(used);
            }
            let wc = &mut window_cursors[i];
            while let Some(tw) = next_window[i].take_if(|t| *t <= *end) {
                *events += 1;
                let w = a.next_window;
                a.next_window = w + 1;
                let b = oracle.budget(wc, &tw);
                if let Some(win) = windows.as_mut() {
                    win.push_budget(i, b);
                }
                next_window[i] = Some(window_time(sys, i, w + 1));
            }
        }
        if let Some((b, _)) = blocked {
            b.truncate(used);
        }
    }
}

#[cfg(test)]
pub(super) mod tests {
    use super::{merge_runs, DRIVEN, LISTS_ENDED_AHEAD, PASSED_OVER};
    use crate::attack::{
        Attack, AttemptContext, Aware, BudgetViolation, FrozenAnswers, JamForm, NoAttack, Periodic,
        RandomOnOff, Schedule,
    };
    use crate::graph::Graph;
    use crate::protocol::{AttemptTimes, ExplicitAttempts, RandomizedAttempts, SelfTriggered};
    use crate::sim::engine::{simulate_with, Outcome, RunOptions, System};
    use num_rational::BigRational;

    /// A fresh attacker for each run.
    pub(in crate::sim::engine) type MakeAttack = dyn Fn() -> Box<dyn Attack<f64>>;

    /// Forwards everything to `inner` and keeps the jammed times it sees, in either phase (the
    /// frozen phase's by [`Attack::frozen_blocked`]).
    struct Blocked<'a, S: crate::exact::Scalar> {
        inner: &'a mut dyn Attack<S>,
        times: Vec<S>,
        /// Record the jammed times (`Attack::wants_blocked`)? Without it the wrapper only
        /// forwards, so the engine may take jammed attempts ahead of the queue.
        record: bool,
        /// Take them as sorted runs, unmerged (`Attack::takes_blocked_runs`), as `check`'s
        /// recording does: the engine then takes jammed attempts ahead of the queue too.
        runs: bool,
        /// Want the jammed time of every attempt after settling (`Attack::wants_every_blocked`),
        /// or only of those the engine answers, as `check`'s recording does.
        every: bool,
    }

    impl<S: crate::exact::Scalar> Attack<S> for Blocked<'_, S> {
        fn kind(&self) -> &'static str {
            self.inner.kind()
        }
        fn jammed(&mut self, t: &S, ctx: &AttemptContext<'_, S>) -> bool {
            let j = self.inner.jammed(t, ctx);
            if j && self.record {
                self.times.push(t.clone());
            }
            j
        }
        fn budget(&mut self, t: &S) -> S {
            self.inner.budget(t)
        }
        fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
            self.inner.take_violations()
        }
        fn finish(&mut self, until: &S) {
            self.inner.finish(until)
        }
        fn record(&mut self) {
            self.inner.record()
        }
        fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
            self.inner.intervals(until, cap)
        }
        fn frozen_answers(&mut self) -> FrozenAnswers<'_, S> {
            self.inner.frozen_answers()
        }
        fn frozen_target(&self, horizon: &S, at_horizon: bool) -> Option<usize> {
            self.inner.frozen_target(horizon, at_horizon)
        }
        fn drive_frozen(&mut self, attempts: &[(u64, S)], horizon: &S, at_horizon: bool) -> bool {
            self.inner.drive_frozen(attempts, horizon, at_horizon)
        }
        /// Only forwarding, `jammed` is the inner one's: so is its form (the engine then
        /// answers in place of the attacker, which the in-order runs ask).
        fn jam_form(&self) -> Option<JamForm<S>> {
            if self.record {
                None
            } else {
                self.inner.jam_form()
            }
        }
        fn wants_blocked(&self) -> bool {
            self.record
        }
        fn frozen_blocked(&mut self, times: &[S]) {
            self.times.extend_from_slice(times);
        }
        fn takes_blocked_runs(&self) -> bool {
            self.record && self.runs
        }
        fn frozen_blocked_runs(&mut self, times: &[S], _bounds: &[usize]) {
            self.times.extend_from_slice(times);
        }
        fn blocked_ahead(&mut self, times: &[S]) {
            self.times.extend_from_slice(times);
        }
        fn wants_every_blocked(&self) -> bool {
            self.every
        }
    }

    /// The paper's six-agent example graph (fig. of the numerical section), with Δⁱ spread so
    /// that the agents' windows differ.
    pub(in crate::sim::engine) fn system(horizon: f64) -> System<f64> {
        let graph =
            Graph::from_edges(&[(1, 2), (2, 3), (3, 4), (4, 5), (5, 6), (6, 1), (1, 4)]).unwrap();
        let deltas: Vec<f64> = (1..=6).map(|i| 0.001 + 0.0001 * (i + 1) as f64).collect();
        System {
            graph,
            x0: vec![0.9, -0.4, 0.6, -0.8, 0.3, -0.1],
            holds: deltas.iter().map(|d| d / 1.01).collect(),
            gammas: vec![7, 5, 9, 3, 4, 6],
            deltas,
            epsilon: 0.02,
            horizon,
        }
    }

    /// Everything a run reports, and the jammed times the attack saw: by agent and in order.
    pub(in crate::sim::engine) fn both<S: crate::exact::Scalar, A: AttemptTimes<S> + Clone>(
        sys: &System<S>,
        times: A,
        make: &dyn Fn() -> Box<dyn Attack<S>>,
        opts: &RunOptions,
    ) -> [(String, Vec<S>); 2] {
        both_with(sys, times, make, opts, true)
    }

    /// [`both`], the jammed times recorded or not (`record`).
    pub(in crate::sim::engine) fn both_with<S: crate::exact::Scalar, A: AttemptTimes<S> + Clone>(
        sys: &System<S>,
        times: A,
        make: &dyn Fn() -> Box<dyn Attack<S>>,
        opts: &RunOptions,
        record: bool,
    ) -> [(String, Vec<S>); 2] {
        [true, false].map(|fast| {
            let mut inner = make();
            let mut attack = Blocked {
                inner: inner.as_mut(),
                times: Vec::new(),
                record,
                runs: false,
                every: true,
            };
            let out: Outcome<S> = simulate_with(sys, times.clone(), &mut attack, opts, fast);
            (format!("{out:?}"), attack.times)
        })
    }

    pub(in crate::sim::engine) fn assert_same<S: crate::exact::Scalar>(
        what: &str,
        runs: [(String, Vec<S>); 2],
    ) {
        let [(by_agent, blocked_a), (in_order, blocked_o)] = runs;
        assert!(by_agent == in_order, "{what}: outcomes differ");
        assert!(blocked_a == blocked_o, "{what}: blocked times differ");
    }

    /// One attacker of every kind (κ = 0.2, ρ = 0.8): random at high and low frequency, a
    /// schedule that runs out, periodic σ = 10⁵, none, and aware (answered in time order).
    fn attacks_of_every_kind() -> Vec<(&'static str, Box<MakeAttack>)> {
        let (kappa, rho) = (0.2, 0.8);
        let schedule = schedule_that_runs_out();
        vec![
            (
                "random",
                Box::new(move || Box::new(RandomOnOff::new(kappa, rho, 1587.0, 0.8, 7))),
            ),
            (
                "random, low frequency",
                Box::new(move || Box::new(RandomOnOff::new(kappa, rho, 3.0, 0.5, 8))),
            ),
            (
                "schedule",
                Box::new(move || Box::new(Schedule::new(kappa, rho, schedule.clone()))),
            ),
            (
                "periodic",
                Box::new(move || Box::new(Periodic::new(kappa, rho, 100_000.0))),
            ),
            ("none", Box::new(move || Box::new(NoAttack::new(kappa)))),
            (
                "aware (in order)",
                Box::new(move || Box::new(Aware::new(kappa, rho, 0.0012))),
            ),
        ]
    }

    /// A schedule whose intervals run out before the horizon 30 (the end marker), one of them
    /// breaking the budget (a violation after settling).
    fn schedule_that_runs_out() -> Vec<(f64, f64)> {
        (0..4000)
            .map(|k| (0.004 * k as f64, 0.004 * k as f64 + 0.003))
            .chain([(20.0, 20.5)])
            .collect()
    }

    /// Explicit attempt times every 3.1 ms, shifted by 0.1 ms per agent, that run out before
    /// the horizon 30 (agent i after 9000 + 700i attempts).
    fn explicit_attempts() -> ExplicitAttempts<f64> {
        ExplicitAttempts::new(
            (0..6)
                .map(|i| {
                    (0..9000 + 700 * i)
                        .map(|k| 0.0031 * k as f64 + 0.0001 * i as f64)
                        .collect()
                })
                .collect(),
        )
    }

    pub(in crate::sim::engine) fn ratio(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    /// [`system`] in exact rationals, with the given Δⁱ and Tⁱ.
    pub(in crate::sim::engine) fn exact_system(
        horizon: i64,
        deltas: Vec<BigRational>,
        holds: Vec<BigRational>,
    ) -> System<BigRational> {
        let f = system(horizon as f64);
        System {
            graph: f.graph,
            x0: [9, -4, 6, -8, 3, -1].map(|p| ratio(p, 10)).to_vec(),
            deltas,
            holds,
            epsilon: ratio(1, 50),
            gammas: f.gammas,
            horizon: ratio(horizon, 1),
        }
    }

    pub(in crate::sim::engine) fn windows_to_horizon(trace: bool) -> RunOptions {
        RunOptions {
            record_windows: true,
            continue_after_settle: true,
            trace,
            ..RunOptions::default()
        }
    }

    /// The agent-by-agent frozen phase gives the in-order loop's outcome (windows, budgets,
    /// counts, events, violations, traces) and the same jammed times in the same order, for
    /// every attack kind (the attempt-independent ones take the new path, the others fall back
    /// to the queue) and every kind of attempt times.
    #[test]
    fn frozen_by_agent_equals_in_order() {
        let sys = system(30.0);
        let deltas = sys.deltas.clone();
        let attacks = attacks_of_every_kind();
        // Holds longer than the slots (outside KeyLemma's Tⁱ < Δⁱ; the engine allows it): ends
        // of gⁱ and crossings can still be queued when the run settles.
        let mut long_holds = system(30.0);
        long_holds.holds = long_holds.deltas.iter().map(|d| 3.0 * d).collect();
        for (name, make) in &attacks {
            for seed in 1..=4 {
                let times = RandomizedAttempts::new(seed, deltas.clone());
                let runs = both(
                    &long_holds,
                    times,
                    make.as_ref(),
                    &windows_to_horizon(false),
                );
                assert_same(&format!("{name}, seed {seed}, Tⁱ = 3Δⁱ"), runs);
            }
            for trace in [false, true] {
                for seed in [1, 2] {
                    let times = RandomizedAttempts::new(seed, deltas.clone());
                    let runs = both(&sys, times, make.as_ref(), &windows_to_horizon(trace));
                    assert!(runs[0].0.contains("t_settle: Some"), "{name} settles");
                    assert_same(&format!("{name}, seed {seed}, trace {trace}"), runs);
                }
            }
            let runs = both(
                &sys,
                explicit_attempts(),
                make.as_ref(),
                &windows_to_horizon(false),
            );
            assert_same(&format!("{name}, explicit attempts that run out"), runs);
            let self_triggered = SelfTriggered::new(vec![0.0011; 6]);
            let runs = both(
                &sys,
                self_triggered,
                make.as_ref(),
                &windows_to_horizon(false),
            );
            assert_same(&format!("{name}, self-triggered"), runs);
        }
    }

    /// Six agents to the horizon 4 in exact rationals, Δⁱ = (11 + i)/10⁴, under a schedule
    /// jamming [5k, 5k + 3]/1000 (exact intervals).
    #[allow(clippy::type_complexity)]
    fn exact_schedule() -> (
        System<BigRational>,
        impl Fn() -> Box<dyn Attack<BigRational>>,
    ) {
        let r = ratio;
        let sys = exact_system(
            4,
            (1..=6).map(|i| r(11 + i, 10_000)).collect(),
            (1..=6).map(|i| r(11 + i, 10_100)).collect(),
        );
        let schedule: Vec<(BigRational, BigRational)> = (0..700)
            .map(|k| (r(5 * k, 1000), r(5 * k + 3, 1000)))
            .collect();
        let make = move || -> Box<dyn Attack<BigRational>> {
            Box::new(Schedule::new(r(1, 5), r(4, 5), schedule.clone()))
        };
        (sys, make)
    }

    /// The window-optimal attacker driven to the horizon by its target's attempts gives the
    /// in-order loop's outcome, jammed times, intervals and attacked windows, and is driven
    /// where that is exact. A common Δ = 2⁻¹⁰ with 8 cells a slot (every cell start a dyadic,
    /// exact in f64), γ = 3, a random admissible policy (ρ = 1/4 and κ = 40/2¹⁵, ρ = 1/2 and
    /// κ = 40/2¹⁴), on agent 1 and on agent 4. Horizons: off the cell grid, at 12 places in a
    /// window (driven); on 4 window starts (driven: the in-order loop's b(W) there decides the
    /// cell starting there); on a cell start where no window starts, or on a window start with
    /// no windows recorded (not driven: an attempt there may decide that cell or not).
    #[test]
    fn optimal_driven_by_its_target_equals_in_order() {
        use crate::attack::{JamTable, Optimal, TableShape};
        use std::sync::Arc;
        let delta = 1.0 / 1024.0;
        let mut state = 99u64;
        let bits: Vec<bool> = (0..4096)
            .map(|_| {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1);
                state >> 62 != 0
            })
            .collect();
        // ρ = R/H = 1/4 and 1/2, κ = 40u (u = h/H).
        let tables: Vec<Arc<JamTable>> = [(4u64, 15u32), (2, 14)]
            .into_iter()
            .map(|(cost, bits_u)| {
                let shape = TableShape {
                    gamma: 3,
                    cells: 8,
                    capacity: 40,
                    refill: 1,
                    cost,
                    unit: BigRational::new(1.into(), (1i64 << bits_u).into()),
                };
                Arc::new(
                    JamTable::from_fn(shape, (0, 1), |s, c, b, seen| {
                        b + 1 >= cost
                            && bits[((s * 8 + c) * 41 + b) as usize * 2 % 4096 + usize::from(seen)]
                    })
                    .unwrap(),
                )
            })
            .collect();
        let h = delta / 8.0;
        // A window start (slot 8190 = 3 · 2730) a little before t = 8.
        let base = 8190.0 * delta;
        let mut horizons: Vec<(f64, bool, bool)> = (0..24)
            .step_by(2)
            .map(|j| (base + (j as f64 + 1.0 / 3.0) * h, true, true))
            .collect();
        horizons.extend((0..4).map(|w| (base + 3.0 * delta * w as f64, true, true)));
        horizons.extend([(base + h, true, false), (base, false, false)]);
        let driven = || DRIVEN.with(|c| c.get());
        let (mut open_at_end, mut attacked_at_end) = (0, 0);
        for (table, target) in tables.iter().flat_map(|t| [(t, 0), (t, 3)]) {
            for &(horizon, windows, takes_it) in &horizons {
                let mut sys = system(horizon);
                sys.deltas = vec![delta; 6];
                sys.holds = vec![delta / 1.01; 6];
                sys.gammas = vec![3; 6];
                let shared = table.clone();
                let make = move || -> Box<dyn Attack<f64>> {
                    Box::new(Optimal::<f64>::new(shared.clone(), target))
                };
                let opts = RunOptions {
                    record_windows: windows,
                    continue_after_settle: true,
                    ..RunOptions::default()
                };
                for seed in 1..=2 {
                    let times = || RandomizedAttempts::new(seed, sys.deltas.clone());
                    let what = format!(
                        "ρ = {}, target {target}, horizon {horizon}, windows {windows}, seed {seed}",
                        table.rho()
                    );
                    let before = driven();
                    let runs = both(&sys, times(), &make, &opts);
                    assert!(runs[0].0.contains("t_settle: Some"), "{what}: settles");
                    assert_eq!(driven() - before, u64::from(takes_it), "{what}: driven");
                    assert_same(&what, runs);
                    // Not recorded; as `check` records (sorted runs, only the answered ones,
                    // so the attempts no output reads are passed over).
                    assert_same(&what, both_with(&sys, times(), &make, &opts, false));
                    let [(fast, part), (plain, whole)] =
                        both_answered_only(&sys, times(), &make, &opts, true);
                    assert!(fast == plain, "{what}: outcomes differ when passing over");
                    assert!(
                        within(&part, &whole),
                        "{what}: jammed times not the in-order ones"
                    );
                    // The attacker's own record: intervals (a trace), attacked windows.
                    let traced = RunOptions {
                        trace: true,
                        ..opts.clone()
                    };
                    let [a, b] = [true, false].map(|fast| {
                        let mut attack = Optimal::<f64>::new(table.clone(), target);
                        let out = simulate_with(&sys, times(), &mut attack, &traced, fast);
                        let intervals = attack.intervals(&f64::INFINITY, 1 << 20);
                        (
                            format!("{out:?}"),
                            intervals,
                            attack.attacked_windows().to_vec(),
                        )
                    });
                    assert!(a == b, "{what}: traced runs differ");
                    // (how often the horizon falls in a jammed run, or in an attacked window)
                    let last = a.1.last().map_or(0.0, |i| i.1);
                    open_at_end += usize::from(last >= horizon);
                    let window = (horizon / (3.0 * delta)).floor() as u64;
                    attacked_at_end += usize::from(a.2.last() == Some(&window));
                }
            }
        }
        assert!(
            open_at_end >= 4 && attacked_at_end >= 4,
            "{open_at_end} {attacked_at_end}"
        );
    }

    /// The same in exact rationals (a schedule, so that the intervals are exact).
    #[test]
    fn frozen_by_agent_equals_in_order_exactly() {
        let (sys, make) = exact_schedule();
        let times = RandomizedAttempts::new(3, sys.deltas.clone());
        let runs = both(&sys, times, &make, &windows_to_horizon(false));
        assert!(
            runs[0].0.contains("t_settle: Some"),
            "the exact run settles"
        );
        assert_same("exact schedule", runs);
    }

    /// Whether the sorted `part` is a sub-multiset of the sorted `whole`.
    pub(in crate::sim::engine) fn within(part: &[f64], whole: &[f64]) -> bool {
        let mut rest = whole.iter();
        part.iter().all(|t| rest.any(|x| x == t))
    }

    pub(in crate::sim::engine) fn passed_over() -> u64 {
        PASSED_OVER.with(|c| c.get())
    }

    /// Explicit attempt lists of random lengths and gaps, which may end while an agent is
    /// jammed right after a hold expiry (the look ahead then uses the list up and the agent's
    /// queued attempt is cancelled): the fast loop gives the in-order outcome, with a periodic
    /// and a random attack, stopping at settle or going on with windows.
    #[test]
    fn explicit_lists_ending_after_an_expiry() {
        let sys = system(30.0);
        use rand::{RngCore, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut next = move || rng.next_u64();
        let makes: [(&str, Box<MakeAttack>); 2] = [
            (
                "periodic",
                Box::new(|| Box::new(Periodic::new(0.2, 0.8, 1000.0))),
            ),
            (
                "random",
                Box::new(|| Box::new(RandomOnOff::new(0.2, 0.8, 400.0, 0.8, 3))),
            ),
        ];
        let before = LISTS_ENDED_AHEAD.with(|c| c.get());
        for rep in 0..300 {
            let lists: Vec<Vec<f64>> = (0..6)
                .map(|_| {
                    let len = 5 + (next() % 400) as usize;
                    let mut t = 0.0;
                    (0..len)
                        .map(|_| {
                            t += 0.0005 + (next() % 2000) as f64 * 1e-6;
                            t
                        })
                        .collect()
                })
                .collect();
            let times = ExplicitAttempts::new(lists);
            for (name, make) in &makes {
                for opts in [RunOptions::default(), windows_to_horizon(false)] {
                    let runs = both_with(&sys, times.clone(), make.as_ref(), &opts, false);
                    assert_same(&format!("list set {rep}, {name}"), runs);
                }
            }
        }
        let ended = LISTS_ENDED_AHEAD.with(|c| c.get()) - before;
        assert!(ended > 100, "lists used up after an expiry ({ended})");
    }

    /// Both loops, the fast one with a recording that wants only the jammed times of the
    /// attempts answered (`check`'s), merged or as runs: the outcomes and the jammed times,
    /// sorted.
    pub(in crate::sim::engine) fn both_answered_only<A: AttemptTimes<f64> + Clone>(
        sys: &System<f64>,
        times: A,
        make: &MakeAttack,
        opts: &RunOptions,
        runs: bool,
    ) -> [(String, Vec<f64>); 2] {
        [true, false].map(|fast| {
            let mut inner = make();
            let mut attack = Blocked {
                inner: inner.as_mut(),
                times: Vec::new(),
                record: true,
                runs,
                every: !fast,
            };
            let out: Outcome<f64> = simulate_with(sys, times.clone(), &mut attack, opts, fast);
            attack.times.sort_by(f64::total_cmp);
            (format!("{out:?}"), attack.times)
        })
    }

    /// After settling, the attempts no output reads (inside a window that has its success,
    /// before the window's last attempt) are passed over, and the outcome is still the in-order
    /// loop's: φ̂ⁱ, the last φ of each window, the budgets, the event count. For every attack
    /// kind; with the horizon inside a window, at a slot's start and at a window's start; in
    /// f64 and exactly. A recording that wants only the answered attempts gets a part of the
    /// in-order jammed times; one that wants them all, a run without windows, and attempt
    /// times that cannot be skipped (explicit, self-triggered) pass nothing over.
    #[test]
    fn attempts_no_output_reads_are_passed_over() {
        let slot_start = crate::protocol::slot_time(24_000, 0, &system(30.0).deltas[0]);
        // Agent 0 has γ = 7: slot 24003 starts a window.
        let window_start = crate::protocol::slot_time(24_003, 0, &system(30.0).deltas[0]);
        let no_windows = RunOptions {
            record_windows: false,
            ..windows_to_horizon(false)
        };
        for (name, make) in &attacks_of_every_kind() {
            let answers_in_order = name.starts_with("aware");
            let before = passed_over();
            for horizon in [30.0, slot_start, window_start] {
                let sys = system(horizon);
                for seed in [1, 2] {
                    let what = format!("{name}, seed {seed}, horizon {horizon}");
                    let times = RandomizedAttempts::new(seed, sys.deltas.clone());
                    let opts = windows_to_horizon(seed == 2);
                    let runs = both_with(&sys, times.clone(), make.as_ref(), &opts, false);
                    assert!(runs[0].0.contains("t_settle: Some"), "{what}: settles");
                    assert_same(&format!("{what}, not recorded"), runs);
                    for runs in [false, true] {
                        let [(fast, part), (plain, all)] =
                            both_answered_only(&sys, times.clone(), make.as_ref(), &opts, runs);
                        assert!(fast == plain, "{what}, runs {runs}: outcomes differ");
                        assert!(
                            within(&part, &all),
                            "{what}, runs {runs}: the jammed times are in-order ones"
                        );
                        assert!(
                            answers_in_order || all.is_empty() || part.len() < all.len(),
                            "{what}, runs {runs}: attempts were passed over"
                        );
                    }
                }
            }
            assert_eq!(
                passed_over() > before,
                !answers_in_order,
                "{name}: attempts passed over where the answers are functions of t"
            );
            // Nothing is passed over: every jammed time wanted, no windows, explicit and
            // self-triggered attempt times.
            let before = passed_over();
            let sys = system(30.0);
            let times = RandomizedAttempts::new(3, sys.deltas.clone());
            assert_same(
                &format!("{name}, every jammed time"),
                both(
                    &sys,
                    times.clone(),
                    make.as_ref(),
                    &windows_to_horizon(false),
                ),
            );
            assert_same(
                &format!("{name}, no windows"),
                both_with(&sys, times, make.as_ref(), &no_windows, false),
            );
            let opts = windows_to_horizon(false);
            assert_same(
                &format!("{name}, explicit"),
                both_with(&sys, explicit_attempts(), make.as_ref(), &opts, false),
            );
            let self_triggered = SelfTriggered::new(vec![0.0011; 6]);
            assert_same(
                &format!("{name}, self-triggered"),
                both_with(&sys, self_triggered, make.as_ref(), &opts, false),
            );
            assert_eq!(passed_over(), before, "{name}: nothing passed over");
        }
        // Exactly: a schedule in rationals.
        let (sys, make) = exact_schedule();
        let before = passed_over();
        let times = RandomizedAttempts::new(3, sys.deltas.clone());
        let runs = both_with(&sys, times, &make, &windows_to_horizon(false), false);
        assert!(
            runs[0].0.contains("t_settle: Some"),
            "the exact run settles"
        );
        assert_same("exact schedule", runs);
        assert!(passed_over() > before, "exactly: attempts passed over");
    }

    /// Jammed attempts taken ahead of the queue (`control::skip_jammed`) give the in-order
    /// loop's outcome: stopping at settle (the attempts taken after the settling instant are
    /// not counted), going on to the horizon with windows, with traces, with windows but no
    /// continuation (the shortcut is off), ending at the horizon before settling, with long
    /// holds, for every attack kind (the closed forms take it, the others fall back) and every
    /// kind of attempt times (self-triggered ones fall back).
    #[test]
    fn jammed_attempts_taken_ahead_equal_in_order() {
        let mut attacks = attacks_of_every_kind();
        // Two more frequencies of the closed form.
        attacks.push((
            "periodic, σ = 1000",
            Box::new(|| Box::new(Periodic::new(0.2, 0.8, 1000.0))),
        ));
        attacks.push((
            "periodic, low frequency",
            Box::new(|| Box::new(Periodic::new(0.2, 0.5, 2.0))),
        ));
        let stop_at_settle = RunOptions::default();
        let traced = RunOptions {
            trace: true,
            ..RunOptions::default()
        };
        let windows_only = RunOptions {
            record_windows: true,
            ..RunOptions::default()
        };
        let options = [
            ("stop at settle", &stop_at_settle),
            ("trace", &traced),
            ("windows, no continuation", &windows_only),
            ("windows to the horizon", &windows_to_horizon(false)),
        ];
        let mut long_holds = system(30.0);
        long_holds.holds = long_holds.deltas.iter().map(|d| 3.0 * d).collect();
        let systems = [
            ("", system(30.0)),
            (", Tⁱ = 3Δⁱ", long_holds),
            (", horizon 0.5", system(0.5)),
        ];
        for (name, make) in &attacks {
            for (what, opts) in options {
                for (sys_name, sys) in &systems {
                    for seed in 1..=3 {
                        let times = RandomizedAttempts::new(seed, sys.deltas.clone());
                        let runs = both_with(sys, times, make.as_ref(), opts, false);
                        assert_same(&format!("{name}, {what}{sys_name}, seed {seed}"), runs);
                    }
                }
                let runs = both_with(
                    &systems[0].1,
                    explicit_attempts(),
                    make.as_ref(),
                    opts,
                    false,
                );
                assert_same(&format!("{name}, {what}, explicit attempts"), runs);
                let self_triggered = SelfTriggered::new(vec![0.0011; 6]);
                let runs = both_with(&systems[0].1, self_triggered, make.as_ref(), opts, false);
                assert_same(&format!("{name}, {what}, self-triggered"), runs);
            }
        }
    }

    /// The same in exact rationals, with every agent attempting on one grid (attempts of
    /// different agents at the same instant, on the attack's switching times, on hold expiries
    /// and on the settling instant).
    #[test]
    fn jammed_attempts_taken_ahead_equal_in_order_exactly() {
        let r = ratio;
        let sys = exact_system(3, vec![r(1, 1000); 6], vec![r(9, 1000); 6]);
        let make = move || -> Box<dyn Attack<BigRational>> {
            Box::new(Periodic::new(r(1, 5), r(1, 2), r(250, 1)))
        };
        // Agent i attempts at (step·k + i mod m) ms: agents i and i + m together.
        for (step, m) in [(3, 3), (3, 2), (5, 3), (7, 2)] {
            let grid = ExplicitAttempts::new(
                (0..6)
                    .map(|i| {
                        (0..3000 / step)
                            .map(|k| r(step * k + i % m, 1000))
                            .collect()
                    })
                    .collect(),
            );
            for opts in [&RunOptions::default(), &windows_to_horizon(false)] {
                let runs = both_with(&sys, grid.clone(), &make, opts, false);
                assert!(runs[0].0.contains("t_settle: Some"), "the grid run settles");
                assert_same(&format!("grid step {step}, {m} groups"), runs);
            }
        }
        let times = RandomizedAttempts::new(3, sys.deltas.clone());
        let runs = both_with(&sys, times, &make, &RunOptions::default(), false);
        assert_same("exact randomized", runs);
        // A schedule on the same grid: its switching times meet the attempts.
        let schedule: Vec<(BigRational, BigRational)> = (0..700)
            .map(|k| (r(4 * k + 1, 1000), r(4 * k + 3, 1000)))
            .collect();
        let make_schedule = move || -> Box<dyn Attack<BigRational>> {
            Box::new(Schedule::new(r(1, 5), r(1, 2), schedule.clone()))
        };
        let grid = ExplicitAttempts::new(
            (0..6)
                .map(|i| (0..1000).map(|k| r(3 * k + i % 3, 1000)).collect())
                .collect(),
        );
        for opts in [&RunOptions::default(), &windows_to_horizon(false)] {
            let runs = both_with(&sys, grid.clone(), &make_schedule, opts, false);
            assert!(
                runs[0].0.contains("t_settle: Some"),
                "the schedule run settles"
            );
            assert_same("exact schedule on the grid", runs);
        }
    }

    /// Both loops with a recording that takes the jammed times as sorted runs (`check`'s):
    /// the outcomes, the jammed times sorted, and whether the fast one's came out of order.
    pub(in crate::sim::engine) fn both_with_runs<A: AttemptTimes<f64> + Clone>(
        sys: &System<f64>,
        times: A,
        make: &MakeAttack,
        opts: &RunOptions,
    ) -> ([String; 2], [Vec<f64>; 2], bool) {
        let runs = [true, false].map(|fast| {
            let mut inner = make();
            let mut attack = Blocked {
                inner: inner.as_mut(),
                times: Vec::new(),
                record: true,
                runs: true,
                every: true,
            };
            let out: Outcome<f64> = simulate_with(sys, times.clone(), &mut attack, opts, fast);
            (format!("{out:?}"), attack.times)
        });
        let [(fast, mut a), (plain, mut b)] = runs;
        let out_of_order = a.windows(2).any(|w| w[1] < w[0]);
        a.sort_by(f64::total_cmp);
        b.sort_by(f64::total_cmp);
        ([fast, plain], [a, b], out_of_order)
    }

    /// With a recording that takes the jammed times as sorted runs (`check`'s), the engine takes
    /// jammed attempts ahead of the queue and hands the frozen phase's runs unmerged: the
    /// outcome is the plain loop's, and the jammed times are the same times (sorted, as the
    /// runs monitor reads them), for every attack kind and kind of attempt times.
    #[test]
    fn recorded_runs_hold_the_in_order_jammed_times() {
        let attacks = attacks_of_every_kind();
        let stop_at_settle = RunOptions::default();
        let options = [
            ("stop at settle", &stop_at_settle),
            ("windows to the horizon", &windows_to_horizon(false)),
        ];
        let mut long_holds = system(30.0);
        long_holds.holds = long_holds.deltas.iter().map(|d| 3.0 * d).collect();
        let systems = [("", system(30.0)), (", Tⁱ = 3Δⁱ", long_holds)];
        let mut out_of_order = 0;
        for (name, make) in &attacks {
            for (what, opts) in options {
                for (sys_name, sys) in &systems {
                    let mut results = Vec::new();
                    for seed in 1..=2 {
                        let times = RandomizedAttempts::new(seed, sys.deltas.clone());
                        results.push(both_with_runs(sys, times, make.as_ref(), opts));
                    }
                    results.push(both_with_runs(
                        sys,
                        explicit_attempts(),
                        make.as_ref(),
                        opts,
                    ));
                    for ([fast, plain], [a, b], unordered) in results {
                        let what = format!("{name}, {what}{sys_name}");
                        assert!(fast == plain, "{what}: outcomes differ");
                        assert!(a == b, "{what}: jammed times differ");
                        out_of_order += usize::from(unordered);
                    }
                }
            }
        }
        assert!(
            out_of_order > 10,
            "the runs path was taken ({out_of_order})"
        );
    }

    #[test]
    fn merging_runs_sorts_them() {
        let runs: [&[i32]; 5] = [&[1, 4, 9], &[], &[2, 2, 10, 11], &[0], &[3, 4, 4]];
        let mut data = Vec::new();
        let mut bounds = vec![0];
        for r in runs {
            data.extend_from_slice(r);
            bounds.push(data.len());
        }
        let mut want = data.clone();
        want.sort();
        let (mut scratch, mut next) = (Vec::new(), Vec::new());
        merge_runs(&mut data, &mut scratch, &mut bounds, &mut next);
        assert_eq!(data, want);
        assert_eq!(bounds, vec![0, want.len()]);
    }
}
