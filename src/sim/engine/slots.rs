//! Slot by slot, for an attack that decides each slot at its first attempt
//! ([`FrozenAnswers::Slots`](crate::attack::FrozenAnswers::Slots): the communication-aware
//! attack of eq:wiser-h-tau-1, which jams [kΔ, kΔ + s̲ₖ] with s̲ₖ = min(t̄ₖ − kΔ, sₖ) and t̄ₖ
//! the slot's last attempt): the frozen phase after settling, and before it the *quiet* slots,
//! in which every uⁱ = 0 and no attempt changes an input.
//!
//! ```text
//! in time order (the queue) until every pending attempt is of one slot K; then for k = K, K+1, …:
//!   f = minᵢ tₖⁱ (lowest i on a tie),  m = maxᵢ tₖⁱ
//!   window starts W ≤ min(f, horizon), every agent's (a window start comes first at a tie)
//!   stop if f > horizon (quiet: if m > horizon, back to the queue)
//!   back to the queue unless m < earliest(j, k + 1) for every agent j that draws
//!   [a, e] = jammed_interval(f, slot k, pending)         the one call that changes the attacker
//!   quiet: back to the queue if an attempt gets through with |aveⁱ(tₖⁱ)| ≥ ε (ũₖ ≠ 0)
//!   each agent with tₖⁱ ≤ horizon, in index order:
//!     φ = ¬(a ≤ tₖⁱ ≤ e) into φ̂ⁱ,  tₖ₊₁ⁱ drawn from agent i's stream
//!     quiet: the attempt and success counts, and (tₖ, ũₖ = 0) for eq:uhat-def
//!     frozen: not answered if agent i's window has its success and this is not its last
//!             attempt (φ̂ⁱ = 1 whatever φ is, eq:phi_hat_def; `frozen_span`)
//! ```
//! Why this is the in-order loop ([`Engine::run_frozen_in_order`], `Engine::run`): with every
//! attempt of slot k before every attempt of slot k + 1 (`earliest` is
//! [`AttemptTimes::earliest_attempt`], a bound computed without drawing), the queue asks the
//! attack at f first, which enters slot k, and then the slot's other attempts, which change
//! nothing and are answered a ≤ t ≤ e ([`crate::attack::SlotAnswers`]). Window starts ask b(W)
//! in time order, and only their place among the slot entries matters: W ≤ f before slot k's
//! entry, W > f after it. The draws come from per-agent streams that do not read the outcome, so index order
//! draws what time order draws. In a quiet slot an attempt changes nothing else: ũₖ = 0, and
//! ûₖ = 0 since ũₖ₋₁ = 0 (eq:uhat-def), so no input, piece, hold or check changes, and no
//! crossing is due with every aveⁱ constant. A slot left to the queue after its entry is played
//! there as it would have been: the attack has entered it at f, as the queue's first attempt
//! would have, and the later ones do not enter it again. The jammed times go to the attack in
//! time order (each slot's sorted by a comparator network). Before the frozen phase, the
//! queue's stale hold expiries, ends of gⁱ and crossings are counted as the in-order loop
//! counts them and dropped; before quiet slots, its stale crossings (which it drops uncounted).
//!
//! It applies below the large queue's size (from `queue::PREFETCH_FROM` attempt slots, where
//! its calendar reschedules a slot in O(n), and going back to the queue reschedules every
//! agent), when every pending attempt is of one slot and, with windows recorded, every agent has
//! the same Δ and γ and its next window start at the same time (one sequence of window starts;
//! the aware attack needs a common Δ anyway). Quiet slots also need every uⁱ = 0 with
//! ũₖ₋₁ = 0, no hold expiry or end of gⁱ queued and no check pending. Otherwise, and from the
//! first slot that cannot be played, the queue takes over (quiet slots are tried again at a
//! later slot).
use super::control::push_window_bit;
use super::{Agent, Engine, EventKind};
use crate::attack::AttemptContext;
use crate::exact::Scalar;
use crate::protocol::AttemptTimes;
use crate::sim::queue::Queue;

/// The jammed times are handed to the attack once this many are kept.
const SPAN_ATTEMPTS: usize = 1 << 14;

#[cfg(test)]
thread_local! {
    /// Slots played slot by slot on this thread (the tests check that the path is taken).
    pub(super) static SLOTS_PLAYED: std::cell::Cell<u64> = const { std::cell::Cell::new(0) };
}

/// The jammed times of the slots played since the last hand-over to the attack: in time
/// order, each slot's sorted as it is played (every time of a slot is before every time of the
/// next).
#[derive(Debug)]
pub(super) struct Blocked<S> {
    /// `times[..used]` are kept; the rest is room for one more slot.
    times: Vec<S>,
    used: usize,
    /// In a quiet run: the agents with |aveⁱ| ≥ ε, whose success changes an input at any slot
    /// of it (every slope mⁱ = 0, so aveⁱ is constant; a reused buffer).
    loud: Vec<usize>,
}

impl<S> Default for Blocked<S> {
    fn default() -> Self {
        Self {
            times: Vec::new(),
            used: 0,
            loud: Vec::new(),
        }
    }
}

impl<S> Blocked<S> {
    /// A slot's attempt at t: written always, kept when jammed (which is as random as the
    /// attempt times); the caller made room for it.
    #[inline(always)]
    fn keep(&mut self, t: S, jammed: bool) {
        self.times[self.used] = t;
        self.used += usize::from(jammed);
    }
}

/// The agents' entries [`Engine::answer_slot`] reads and writes, one of each per agent.
struct Agents<'a, S, A> {
    agents: &'a mut [Agent<S>],
    pending: &'a mut [Option<S>],
    gammas: &'a [u64],
    times: &'a mut A,
}

impl<S: Scalar, A: AttemptTimes<S>> Agents<'_, S, A> {
    /// [`Engine::answer_slot`]'s loop over the agents, with `bit` recording φ into φ̂ⁱ and
    /// `keep` the attempt's time (and whether it was jammed), each a no-op when not recorded.
    #[inline(always)]
    fn answer<const QUIET: bool, const PASS_OVER: bool>(
        self,
        horizon: &S,
        next: u64,
        jammed_at: impl Fn(&S) -> bool,
        mut bit: impl FnMut(&mut Agent<S>, usize, u64, bool),
        mut keep: impl FnMut(S, bool),
    ) -> (u64, Extremes<S>) {
        let Agents {
            agents,
            pending,
            gammas,
            times,
        } = self;
        let mut events = 0;
        let mut extremes = Extremes::new();
        for i in 0..agents.len().min(pending.len()).min(gammas.len()) {
            let (a, p, gamma) = (&mut agents[i], &mut pending[i], gammas[i]);
            let Some(t) = p.clone() else {
                continue;
            };
            if t > *horizon {
                // (still pending, unchanged)
                extremes.take(i, &t);
                continue;
            }
            events += 1;
            let unread = PASS_OVER && a.phi_acc && a.window_left > 1;
            // (an unread attempt goes into φ̂ⁱ as a success: φ̂ⁱ is 1 already, and the window
            // does not close at it)
            let jammed = !unread & jammed_at(&t);
            #[cfg(test)]
            super::frozen::PASSED_OVER.with(|c| c.set(c.get() + u64::from(unread)));
            if QUIET {
                // `attempt` with ũₖ = ûₖ = 0 and uⁱ = 0 kept: the counters and tₖ, ũₖ.
                a.attempts += 1;
                a.successes += u64::from(!jammed);
                a.set_prev(t.clone(), 0);
            }
            bit(a, i, gamma, !jammed);
            keep(t, jammed);
            *p = times.attempt(i, next);
            a.slot = next;
            if let Some(tn) = p {
                extremes.take(i, tn);
            }
        }
        (events, extremes)
    }
}

/// The first pending attempt (its time and agent, the lowest agent on a tie) and the last
/// one's time, of the attempts visited in agent order ([`Extremes::take`]): none visited while
/// the agent is `usize::MAX`. The first time starts at [`Scalar::far_future`] and the last at
/// its negative, which every event time lies between (as the queue, whose absent keys are
/// `far_future`, relies on), so the first visit replaces both.
struct Extremes<S> {
    first: S,
    agent: usize,
    last: S,
}

impl<S: Scalar> Extremes<S> {
    fn new() -> Self {
        Self {
            first: S::far_future(),
            agent: usize::MAX,
            last: -S::far_future(),
        }
    }

    /// Agent i's pending attempt at t, after those of agents below i. Which attempt is first
    /// or last is as random as the times: selected on the values, not branched on.
    #[inline(always)]
    fn take(&mut self, i: usize, t: &S) {
        let earlier = *t < self.first;
        let later = *t > self.last;
        self.first = std::hint::select_unpredictable(earlier, t.clone(), self.first.clone());
        self.agent = std::hint::select_unpredictable(earlier, i, self.agent);
        self.last = std::hint::select_unpredictable(later, t.clone(), self.last.clone());
    }

    /// ((first, its agent), last), if any attempt was visited.
    fn found(self) -> Option<(S, usize, S)> {
        (self.agent != usize::MAX).then_some((self.first, self.agent, self.last))
    }
}

/// What [`Engine::answer_slot`] needs of the slot being played.
struct Slot<'a, S> {
    k: u64,
    horizon: &'a S,
    /// The attack's interval for the slot, [a, e] (`SlotAnswers::jammed_interval`).
    interval: &'a Option<(S, S)>,
    want_blocked: bool,
}

/// Comparator networks that sort 2 to 8 elements (Knuth, TAOCP 5.3.4: the fewest
/// comparators known; `sorting_networks_sort` checks each on every 0–1 input, which by the 0–1
/// principle shows it sorts every input).
#[rustfmt::skip]
const NETWORKS: [&[(usize, usize)]; 9] = [
    &[],
    &[],
    &[(0, 1)],
    &[(0, 2), (0, 1), (1, 2)],
    &[(0, 2), (1, 3), (0, 1), (2, 3), (1, 2)],
    &[(0, 3), (1, 4), (0, 2), (1, 3), (0, 1), (2, 4), (1, 2), (3, 4), (2, 3)],
    &[
        (0, 5), (1, 3), (2, 4), (1, 2), (3, 4), (0, 3), (2, 5), (0, 1), (2, 3), (4, 5), (1, 2),
        (3, 4),
    ],
    &[
        (0, 6), (2, 3), (4, 5), (0, 2), (1, 4), (3, 6), (0, 1), (2, 5), (3, 4), (1, 2), (4, 6),
        (2, 3), (4, 5), (1, 2), (3, 4), (5, 6),
    ],
    &[
        (0, 2), (1, 3), (4, 6), (5, 7), (0, 4), (1, 5), (2, 6), (3, 7), (0, 1), (2, 3), (4, 5),
        (6, 7), (2, 4), (3, 5), (1, 4), (3, 6), (1, 2), (3, 4), (5, 6),
    ],
];

/// Sort a slot's few times without a branch on their order (which is as random as the attempt
/// times): up to 8 by a comparator network whose exchanges are selected, more by
/// `sort_unstable_by`. Each length has its own copy of the network's loop
/// ([`apply_network`]), which the compiler unrolls: the indices are then constants, with no
/// bound to check, and the times stay in registers (in `f64`, a `minsd` and a `maxsd` per
/// comparator; the loop over the table took ≈ 14 instructions per comparator).
fn sort_slot<S: PartialOrd + Clone>(v: &mut [S]) {
    match v.len() {
        0 | 1 => {}
        2 => apply_network::<S, 2>(v),
        3 => apply_network::<S, 3>(v),
        4 => apply_network::<S, 4>(v),
        5 => apply_network::<S, 5>(v),
        6 => apply_network::<S, 6>(v),
        7 => apply_network::<S, 7>(v),
        8 => apply_network::<S, 8>(v),
        _ => v.sort_unstable_by(|a, b| a.partial_cmp(b).unwrap_or(std::cmp::Ordering::Equal)),
    }
}

/// [`NETWORKS`]`[N]` applied to `v` (of length N).
#[inline(always)]
fn apply_network<S: PartialOrd + Clone, const N: usize>(v: &mut [S]) {
    // (`sort_slot` calls it with N elements: no other length reaches the return)
    debug_assert_eq!(v.len(), N);
    let Ok(v) = <&mut [S; N]>::try_from(v) else {
        return;
    };
    for &(i, j) in NETWORKS[N] {
        let swap = v[j] < v[i];
        let lo = std::hint::select_unpredictable(swap, &v[j], &v[i]).clone();
        let hi = std::hint::select_unpredictable(swap, &v[i], &v[j]).clone();
        v[i] = lo;
        v[j] = hi;
    }
}

impl<S: Scalar, A: AttemptTimes<S>, Q: Queue<S>> Engine<'_, S, A, Q> {
    /// The frozen phase of an attack with
    /// [`FrozenAnswers::Slots`](crate::attack::FrozenAnswers::Slots) (see the module docs).
    pub(super) fn run_frozen_by_slot(&mut self) {
        let n = self.agents.len();
        let k0 = (0..n)
            .filter(|&i| self.pending[i].is_some())
            .map(|i| self.agents[i].slot)
            .max();
        let Some(k0) = k0 else {
            self.run_frozen_in_order(None);
            return;
        };
        if !self.run_frozen_in_order(Some(k0)) {
            return;
        }
        if !self.slots_apply(k0) {
            self.run_frozen_in_order(None);
            return;
        }
        self.count_queued_frozen_events();
        for i in 0..n {
            for kind in [EventKind::Expiry, EventKind::GEnd, EventKind::Cross] {
                self.cancel(kind, i);
            }
        }
        if !self.play_slots(k0, false).1 {
            self.requeue_attempts();
            self.run_frozen_in_order(None);
        }
    }

    /// Back to the queue: every agent's attempt as it is now.
    fn requeue_attempts(&mut self) {
        for i in 0..self.agents.len() {
            match self.pending[i].clone() {
                Some(t) => self.push(t, EventKind::Attempt, i),
                None => self.cancel(EventKind::Attempt, i),
            }
        }
    }

    /// Before settling, at the first attempt of slot k with every uⁱ = 0 (`Engine::run`): play
    /// the quiet slots from k on (see the module docs) when they apply; true when they did (the
    /// queue's head may then have changed). Slot k is not tried again.
    pub(super) fn play_quiet_slots(&mut self, k: u64) -> bool {
        self.quiet_from = k + 1;
        if !self.quiet_applies(k) {
            return false;
        }
        let n = self.agents.len();
        // With every uⁱ = 0 no crossing is due; a queued one is stale, and the queue would drop
        // it uncounted.
        for i in 0..n {
            self.cancel(EventKind::Cross, i);
        }
        let (reached, _) = self.play_slots(k, true);
        self.quiet_from = reached + 1;
        self.requeue_attempts();
        true
    }

    /// [`Self::slots_apply`], and nothing but attempts and window starts can happen: every
    /// uⁱ = 0 with ũₖ₋₁ = 0 (so a jammed attempt keeps ûₖ = 0, eq:uhat-def), no hold expiry or
    /// end of gⁱ queued, no crossing due, no check pending.
    fn quiet_applies(&self, k: u64) -> bool {
        let n = self.agents.len();
        self.moving == 0
            && !self.dirty
            && !self.frozen
            && self.t_settle.is_none()
            && self.agents.iter().all(|a| {
                // (every uⁱ = 0 makes every mⁱ = 0; asked too, since `play_slots` relies on it)
                a.u == 0 && a.m == 0 && a.cross().is_none() && a.prev().is_none_or(|(_, u)| u == 0)
            })
            && (0..n).all(|i| {
                self.queued(EventKind::Expiry, i).is_none()
                    && self.queued(EventKind::GEnd, i).is_none()
            })
            && self.slots_apply(k)
    }

    /// Every pending attempt is of slot k, and the window starts are one sequence.
    fn slots_apply(&self, k: u64) -> bool {
        let n = self.agents.len();
        let one_slot = (0..n).all(|i| self.pending[i].is_none() || self.agents[i].slot == k);
        let one_sequence = self.windows.is_none() || {
            let same = |v: &[S]| v.windows(2).all(|w| w[0] == w[1]);
            let first = self.queue.key(EventKind::Window.slot(n, 0));
            same(&self.sys.deltas)
                && self.sys.gammas.windows(2).all(|w| w[0] == w[1])
                && (1..n).all(|i| self.queue.key(EventKind::Window.slot(n, i)) == first)
        };
        one_slot && one_sequence
    }

    /// Slots k, k + 1, … until the horizon (true), or until a slot cannot be played (false):
    /// its order cannot be shown, or, in a `quiet` run before settling, it ends past the
    /// horizon or an attempt of it gets through with |aveⁱ| ≥ ε. Nothing of that slot but its
    /// window starts (and, for the last reason, its entry into the attack) has been played.
    /// Also returns that slot.
    fn play_slots(&mut self, mut k: u64, quiet: bool) -> (u64, bool) {
        let n = self.agents.len();
        // The attacker is asked here: the queue's next attempt asks it again
        // (`Engine::jammed_by_slot`).
        self.entered = None;
        let horizon = self.sys.horizon.clone();
        let want_blocked = self.attack.wants_blocked();
        // After settling, the attempts whose φ no output reads are drawn, since the attack reads
        // them, but not answered (`Engine::may_pass_over`).
        let pass_over = !quiet && self.may_pass_over();
        // The buffer is the engine's (quiet stretches can be short).
        let mut blocked = std::mem::take(&mut self.slot_blocked);
        if quiet {
            // A quiet run has every slope mⁱ = 0 (`quiet_applies`), so aveⁱ keeps its value: an
            // agent with |aveⁱ| < ε now has it at every slot. Only the others are asked.
            blocked.loud.clear();
            for i in 0..n {
                if self.ave_at(i, &horizon).abs() >= self.sys.epsilon {
                    blocked.loud.push(i);
                }
            }
        }
        let window_slot = EventKind::Window.slot(n, 0);
        // The next slot's first and last attempts, as the slot just played leaves them
        // (`answer_slot` finds them while it draws; none before the first slot).
        let mut carried: Option<Extremes<S>> = None;
        let finished = loop {
            // The slot's first attempt (lowest agent on a tie) and its last: left by the slot
            // before, or found in one pass over the pending attempts.
            let extremes = match carried.take() {
                Some(e) => e,
                None => {
                    let mut e = Extremes::new();
                    for (i, p) in self.pending.iter().enumerate() {
                        if let Some(t) = p {
                            e.take(i, t);
                        }
                    }
                    e
                }
            };
            let found = extremes.found();
            let limit = match &found {
                Some((f, _, _)) if *f <= horizon => f.clone(),
                _ => horizon.clone(),
            };
            if self.windows.is_some() {
                while let Some(w) = self.queue.key(window_slot).filter(|w| **w <= limit) {
                    let w = w.clone();
                    for i in 0..n {
                        self.events += 1;
                        self.window_start(i, &w);
                    }
                }
            }
            let Some((f, i0, m)) = found else {
                break true;
            };
            if f > horizon {
                break true;
            }
            if quiet && m > horizon {
                break false;
            }
            // Every attempt of slot k + 1 comes after this slot's last: known at once when the
            // last is before a bound of every agent's earliest attempt of slot k + 1, else from
            // the bounds of the agents that draw.
            let ordered = self
                .times
                .earliest_attempt_of_all(k + 1)
                .is_some_and(|b| m < b)
                || self.next_slot_after(k, &m, &horizon);
            if !ordered {
                break false;
            }
            let ctx = AttemptContext {
                agent: i0,
                slot: k,
                pending: &self.pending,
            };
            // m, the slot's last attempt, is the latest pending time (`first`/`last` above).
            let Some(interval) = self.attack.slot_jammed_interval(&f, &ctx, Some(&m)) else {
                unreachable!("checked by run_frozen")
            };
            let jammed_at = |t: &S| matches!(&interval, Some((a, e)) if a <= t && t <= e);
            // Before settling, a slot is played only if no attempt of it changes an input: a
            // success with |aveⁱ| ≥ ε would (ũ ≠ 0, eq:utilde-def); the queue then plays it.
            if quiet {
                let mut moves = false;
                for &i in &blocked.loud {
                    if let Some(t) = &self.pending[i] {
                        moves |= !jammed_at(t);
                    }
                }
                if moves {
                    break false;
                }
            }
            #[cfg(test)]
            SLOTS_PLAYED.with(|c| c.set(c.get() + 1));
            let slot_start = blocked.used;
            if want_blocked && blocked.times.len() < blocked.used + n {
                // Room for every attempt of the slot (the entries past `used` are scratch).
                blocked.times.resize(blocked.used + n.max(64), f.clone());
            }
            let slot = Slot {
                k,
                horizon: &horizon,
                interval: &interval,
                want_blocked,
            };
            // One loop per kind of slot, so that each leaves out what it does not do.
            let (events, next) = match (quiet, pass_over) {
                (true, _) => self.answer_slot::<true, false>(&slot, &mut blocked),
                (false, true) => self.answer_slot::<false, true>(&slot, &mut blocked),
                (false, false) => self.answer_slot::<false, false>(&slot, &mut blocked),
            };
            self.events += events;
            carried = Some(next);
            if want_blocked {
                sort_slot(&mut blocked.times[slot_start..blocked.used]);
                if blocked.used >= SPAN_ATTEMPTS {
                    self.hand_over(&mut blocked);
                }
            }
            k += 1;
        };
        if want_blocked {
            self.hand_over(&mut blocked);
        }
        self.slot_blocked = blocked;
        (k, finished)
    }

    /// Whether every attempt of slot k + 1 of the agents that draw one (a pending attempt
    /// ≤ the horizon) comes after `last`, by their [`AttemptTimes::earliest_attempt`] bounds
    /// (false when one is not known).
    fn next_slot_after(&self, k: u64, last: &S, horizon: &S) -> bool {
        let mut next_bound: Option<S> = None;
        for (i, p) in self.pending.iter().enumerate() {
            if !p.as_ref().is_some_and(|t| t <= horizon) {
                continue;
            }
            let Some(e) = self.times.earliest_attempt(i, k + 1) else {
                return false;
            };
            next_bound = Some(match next_bound {
                Some(b) => std::hint::select_unpredictable(e < b, e, b),
                None => e,
            });
        }
        next_bound.is_none_or(|b| *last < b)
    }

    /// Slot k's attempts (those ≤ the horizon) answered a ≤ t ≤ e, in agent order: φ into
    /// φ̂ⁱ, the jammed times into `blocked` (room for n more made by the caller), the next
    /// attempt drawn; with `QUIET`, the counters and (tₖ, ũₖ = 0) too; with `PASS_OVER`, the
    /// attempts no output reads are not answered. Returns the attempts played (events), and
    /// the first and last of the pending attempts it leaves (the next slot's, as the pass at
    /// the top of `play_slots` would find them: the same values visited in the same order).
    #[inline(always)]
    fn answer_slot<const QUIET: bool, const PASS_OVER: bool>(
        &mut self,
        slot: &Slot<'_, S>,
        blocked: &mut Blocked<S>,
    ) -> (u64, Extremes<S>) {
        let n = self.agents.len();
        let jammed_at = |t: &S| matches!(slot.interval, Some((a, e)) if a <= t && t <= e);
        // Disjoint borrows, one entry of each per agent (no index checks in the loop).
        let Engine {
            agents,
            pending,
            times,
            windows,
            sys,
            ..
        } = self;
        let agents = Agents {
            agents: &mut agents[..n],
            pending: &mut pending[..n],
            gammas: &sys.gammas[..n],
            times,
        };
        // The slot's constants in locals, read once.
        let (horizon, next) = (slot.horizon.clone(), slot.k + 1);
        // One loop for each of what is recorded (φ̂ⁱ, the jammed times), so that none tests
        // at every agent what it records.
        match (windows.as_mut(), slot.want_blocked) {
            (Some(w), true) => agents.answer::<QUIET, PASS_OVER>(
                &horizon,
                next,
                jammed_at,
                |a, i, gamma, phi| push_window_bit(a, w, gamma, i, phi),
                |t, jammed| blocked.keep(t, jammed),
            ),
            (Some(w), false) => agents.answer::<QUIET, PASS_OVER>(
                &horizon,
                next,
                jammed_at,
                |a, i, gamma, phi| push_window_bit(a, w, gamma, i, phi),
                |_, _| {},
            ),
            (None, true) => agents.answer::<QUIET, PASS_OVER>(
                &horizon,
                next,
                jammed_at,
                |_, _, _, _| {},
                |t, jammed| blocked.keep(t, jammed),
            ),
            (None, false) => agents.answer::<QUIET, PASS_OVER>(
                &horizon,
                next,
                jammed_at,
                |_, _, _, _| {},
                |_, _| {},
            ),
        }
    }

    /// The jammed times kept so far to the attack (one sorted run), and the buffer emptied.
    fn hand_over(&mut self, blocked: &mut Blocked<S>) {
        let times = &blocked.times[..blocked.used];
        if !times.is_empty() {
            if self.attack.takes_blocked_runs() {
                self.attack.frozen_blocked_runs(times, &[0, times.len()]);
            } else {
                self.attack.frozen_blocked(times);
            }
        }
        blocked.used = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::{sort_slot, Extremes, NETWORKS, SLOTS_PLAYED};
    use crate::attack::{
        Attack, AttemptContext, Aware, BudgetViolation, FrozenAnswers, SlotAnswers,
    };
    use crate::protocol::{ExplicitAttempts, RandomizedAttempts};
    use crate::sim::engine::frozen::tests::{
        assert_same, both, both_answered_only, both_with, both_with_runs, exact_system,
        passed_over, ratio, system, windows_to_horizon, within, MakeAttack,
    };
    use crate::sim::engine::{simulate_with, RunOptions, System};
    use num_rational::BigRational;

    /// The paper's six agents with the aware attack's common Δ = 1 ms, Tⁱ = Δ/1.01 and every
    /// γⁱ = `gamma` (1: a window per slot, starting at the slot's start).
    fn common_delta(horizon: f64, gamma: u64) -> System<f64> {
        let mut sys = system(horizon);
        sys.deltas = vec![0.001; 6];
        sys.holds = vec![0.001 / 1.01; 6];
        sys.gammas = vec![gamma; 6];
        sys
    }

    /// The aware attack (κ = 0.2) at ρ = 0.8 and 0.5, and aimed at agents 1 and 4.
    fn aware_attacks() -> Vec<(&'static str, Box<MakeAttack>)> {
        vec![
            ("aware", Box::new(|| Box::new(Aware::new(0.2, 0.8, 0.001)))),
            (
                "aware, ρ = 0.5",
                Box::new(|| Box::new(Aware::new(0.2, 0.5, 0.001))),
            ),
            (
                "aware at agents 1 and 4",
                Box::new(|| Box::new(Aware::new(0.2, 0.8, 0.001).with_targets(vec![0, 3]))),
            ),
        ]
    }

    /// Each network sorts every 0–1 input of its size (so, by the 0–1 principle, every input),
    /// and `sort_slot` sorts random slices of every length to 20 as `sort` does.
    #[test]
    fn sorting_networks_sort() {
        for (n, network) in NETWORKS.iter().enumerate() {
            for bits in 0u32..1 << n {
                let mut v: Vec<u8> = (0..n).map(|k| (bits >> k & 1) as u8).collect();
                for &(i, j) in network.iter() {
                    if v[j] < v[i] {
                        v.swap(i, j);
                    }
                }
                assert!(
                    v.windows(2).all(|w| w[0] <= w[1]),
                    "network {n} on {bits:b}"
                );
            }
        }
        let mut state = 7u64;
        for len in 0..=20 {
            for _ in 0..50 {
                let mut v: Vec<f64> = (0..len)
                    .map(|_| {
                        state = state
                            .wrapping_mul(6_364_136_223_846_793_005)
                            .wrapping_add(1);
                        // Few distinct values, so that ties come up.
                        ((state >> 60) as f64) * 0.25
                    })
                    .collect();
                let mut want = v.clone();
                want.sort_by(f64::total_cmp);
                sort_slot(&mut v);
                assert_eq!(v, want, "length {len}");
            }
        }
    }

    /// `Extremes` finds what a plain pass finds: the first of the least times (its agent the
    /// lowest on a tie) and the greatest, on times with many ties, absent entries and ±0; none
    /// for no time.
    #[test]
    fn extremes_are_the_first_least_and_the_greatest() {
        use rand::{RngCore, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let mut next = move || rng.next_u64();
        for _ in 0..20_000 {
            let n = (next() % 9) as usize;
            let times: Vec<Option<f64>> = (0..n)
                .map(|_| match next() % 6 {
                    0 => None,
                    1 => Some(0.0),
                    2 => Some(-0.0),
                    _ => Some((next() % 5) as f64 * 0.5),
                })
                .collect();
            let mut want: Option<(f64, usize, f64)> = None;
            for (i, t) in times.iter().enumerate() {
                if let Some(t) = *t {
                    want = Some(match want {
                        None => (t, i, t),
                        Some((f, fi, m)) => {
                            let (f, fi) = if t < f { (t, i) } else { (f, fi) };
                            (f, fi, if t > m { t } else { m })
                        }
                    });
                }
            }
            let mut e = Extremes::new();
            for (i, t) in times.iter().enumerate() {
                if let Some(t) = t {
                    e.take(i, t);
                }
            }
            let got = e.found();
            let bits =
                |x: Option<(f64, usize, f64)>| x.map(|(f, i, m)| (f.to_bits(), i, m.to_bits()));
            assert_eq!(bits(got), bits(want), "{times:?}");
        }
    }

    fn played() -> u64 {
        SLOTS_PLAYED.with(|c| c.get())
    }

    /// The slot-by-slot frozen phase gives the in-order loop's outcome (windows, budgets, counts,
    /// events, violations, traces) and the jammed times the attack saw: merged in time order,
    /// as sorted runs, or not recorded; windows per slot, every 3 slots and every 1001.
    #[test]
    fn frozen_slot_by_slot_equals_in_order() {
        let before = played();
        let before_unread = passed_over();
        let mut settled = 0;
        for (name, make) in aware_attacks() {
            for gamma in [1, 3, 1001] {
                let sys = common_delta(30.0, gamma);
                for seed in 1..=3 {
                    let times = || RandomizedAttempts::new(seed, sys.deltas.clone());
                    for trace in [false, true] {
                        let runs = both(&sys, times(), make.as_ref(), &windows_to_horizon(trace));
                        settled += usize::from(runs[0].0.contains("t_settle: Some"));
                        let what = format!("{name}, γ = {gamma}, seed {seed}, trace {trace}");
                        assert_same(&what, runs);
                    }
                    let opts = windows_to_horizon(false);
                    let ([fast, plain], [a, b], _) =
                        both_with_runs(&sys, times(), make.as_ref(), &opts);
                    assert!(
                        fast == plain,
                        "{name}, γ = {gamma}, seed {seed}, runs: outcomes"
                    );
                    assert!(
                        a == b,
                        "{name}, γ = {gamma}, seed {seed}, runs: jammed times"
                    );
                    let runs = both_with(&sys, times(), make.as_ref(), &opts, false);
                    assert_same(
                        &format!("{name}, γ = {gamma}, seed {seed}, unrecorded"),
                        runs,
                    );
                    // A recording of the answered attempts only (`check`'s): the attempts
                    // whose φ no output reads are drawn but not answered.
                    for runs in [false, true] {
                        let what = format!("{name}, γ = {gamma}, seed {seed}, answered, {runs}");
                        let [(fast, part), (plain, all)] =
                            both_answered_only(&sys, times(), make.as_ref(), &opts, runs);
                        assert!(fast == plain, "{what}: outcomes");
                        assert!(
                            within(&part, &all),
                            "{what}: the jammed times are in-order ones"
                        );
                    }
                }
            }
        }
        assert!(settled >= 30, "most runs settle ({settled})");
        let played = played() - before;
        assert!(played > 500_000, "the slot path was taken ({played} slots)");
        let unread = passed_over() - before_unread;
        assert!(unread > 1_000_000, "attempts were left unread ({unread})");
    }

    /// Agent i's slot-k time (k + uᵢₖ) Δ with uᵢₖ ∈ (0.01, 0.99) from a fixed sequence, and
    /// what the slot path must notice, planted while every attempt is jammed (t < 3) and after
    /// the runs settle (t ≈ 14): a tie for a slot's first attempt (slots 1500, 18000); a tie
    /// for the first attempt at a window start wγΔ (γ = 3: slots 1503, 19500; the budget
    /// there reads the same before and after the slot's entry, since a = wγΔ); a slot's last
    /// attempt after the slot's end but before the next slot (17002); attempts at the horizon
    /// 30 and at 29.9995 with a later one in the same slot; an attempt of slot 1001 before the
    /// last of slot 1000 (back to the queue, then quiet slots again); and, when `disorder`, the
    /// same at slots 21000 and 21001, after which the frozen phase must stay with the queue.
    /// With `ends_at`, agent 2's list ends.
    fn planted(disorder: bool, ends_at: Option<usize>) -> ExplicitAttempts<f64> {
        let delta = 0.001;
        let slots = 30_002;
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut times: Vec<Vec<f64>> = (0..6).map(|_| Vec::with_capacity(slots)).collect();
        for k in 0..slots {
            for agent_times in times.iter_mut() {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                let u = 0.01 + 0.98 * ((state >> 11) as f64 / (1u64 << 53) as f64);
                agent_times.push((k as f64 + u) * delta);
            }
        }
        let mut tie = |k: usize, u: f64| {
            times[0][k] = (k as f64 + u) * delta;
            times[3][k] = (k as f64 + u) * delta;
            times[5][k] = times[5][k].max(times[0][k]);
        };
        tie(1500, 0.2);
        tie(1503, 0.0);
        tie(18_000, 0.2);
        tie(19_500, 0.0);
        times[4][29_999] = 30.0;
        // At the other horizon (29.9995, inside slot 29999), and a later attempt of the slot.
        times[1][29_999] = 29.9995;
        times[0][29_999] = 29.9998;
        // Slot 17002's last attempt after the slot's end, before every attempt of slot 17003.
        for agent_times in times.iter_mut() {
            agent_times[17_003] = agent_times[17_003].max(17_003.1 * delta);
        }
        times[2][17_002] = 17_003.05 * delta;
        let mut disorder_at = |k: usize| {
            times[2][k] = (k as f64 + 1.5) * delta;
            times[2][k + 1] = (k as f64 + 1.7) * delta;
            times[4][k + 1] = (k as f64 + 1.2) * delta;
        };
        disorder_at(1000);
        if disorder {
            disorder_at(21_000);
        }
        // An attempt at the start of slot 1002, which the queue plays: a = kΔ is in the
        // closed interval [kΔ, kΔ + s̲ₖ] (`Engine::jammed_by_slot` answers it).
        times[0][1002] = 1002.0 * delta;
        if let Some(end) = ends_at {
            times[2].truncate(end);
        }
        ExplicitAttempts::new(times)
    }

    /// With explicit attempt times carrying the planted cases of [`planted`], the slot path
    /// gives the in-order loop's outcome and jammed times. It is taken, and left where it must
    /// be: with the disorder, before slot 21000 (9000 slots fewer than without, to the last
    /// slot 29999 before the horizon); where agent 2's list ends after slot 24999, before that
    /// slot (5001 fewer). The runs before settling are the same in the three cases.
    #[test]
    fn planted_ties_windows_and_disorder_keep_the_in_order_outcome() {
        let make: Box<MakeAttack> = Box::new(|| Box::new(Aware::new(0.2, 0.8, 0.001)));
        let mut slots = Vec::new();
        for (what, disorder, ends_at, horizon) in [
            ("ties and windows", false, None, 30.0),
            ("disorder", true, None, 30.0),
            ("a list that ends", false, Some(25_000), 30.0),
            ("the horizon inside a slot", false, None, 29.9995),
        ] {
            let sys = common_delta(horizon, 3);
            let before = played();
            let opts = windows_to_horizon(false);
            let runs = both(&sys, planted(disorder, ends_at), make.as_ref(), &opts);
            assert!(
                runs[0].0.contains("t_settle: Some(1"),
                "{what}: settles after 10"
            );
            assert_same(what, runs);
            let ([fast, plain], [a, b], _) =
                both_with_runs(&sys, planted(disorder, ends_at), make.as_ref(), &opts);
            assert!(fast == plain && a == b, "{what}, runs");
            // Two fast runs.
            slots.push((played() - before) / 2);
        }
        assert!(
            slots[0] > 16_000,
            "the slots after settling at least ({slots:?})"
        );
        // To t = 2.9, while the attack jams every slot: quiet slots 0 to 2899 but 1000 to 1002.
        // The queue plays the disorder: agent 4's attempt of slot 1001 enters that slot before
        // agent 2's late attempt of slot 1000, which is then answered by slot 1001's interval
        // and gets through (the one success); slot 1001 is not aligned at its first attempt,
        // and in slot 1002 agent 2's input is on.
        let early = common_delta(2.9, 3);
        for opts in [RunOptions::default(), windows_to_horizon(false)] {
            let before = played();
            let runs = both(&early, planted(false, None), make.as_ref(), &opts);
            assert!(runs[0].0.contains("t_settle: None"), "no settling by 2.9");
            assert!(
                runs[0].0.contains("successes: [0, 0, 1, 0, 0, 0]"),
                "one success"
            );
            assert_same("to 2.9", runs);
            assert_eq!(
                played() - before,
                2897,
                "quiet slots again after the disorder"
            );
            // Unrecorded, the queue asks the attack once per slot (`Engine::jammed_by_slot`).
            let runs = both_with(&early, planted(false, None), make.as_ref(), &opts, false);
            assert!(
                runs[0].0.contains("successes: [0, 0, 1, 0, 0, 0]"),
                "one success, not recorded"
            );
            assert_same("to 2.9, not recorded", runs);
        }
        assert_eq!(slots[1], slots[0] - 9000, "left at the disorder");
        assert_eq!(slots[2], slots[0] - 5001, "left where a list ends");
    }

    /// The same in exact rationals: Δ = 1/1000 (so slot times and window starts are exact),
    /// ρ = 3/10, states that start near consensus (a short run), to the horizon 1.
    #[test]
    fn frozen_slot_by_slot_equals_in_order_exactly() {
        let r = ratio;
        let mut sys = exact_system(1, vec![r(1, 1000); 6], vec![r(100, 101_000); 6]);
        sys.gammas = vec![3; 6];
        sys.x0 = [6, -4, 2, 0, 4, -2].map(|p| r(p, 100)).to_vec();
        let make = || -> Box<dyn Attack<BigRational>> {
            Box::new(Aware::new(r(1, 5), r(3, 10), r(1, 1000)))
        };
        let before = played();
        let times = RandomizedAttempts::new(5, sys.deltas.clone());
        let runs = both(&sys, times, &make, &windows_to_horizon(false));
        assert!(
            runs[0].0.contains("t_settle: Some"),
            "the exact run settles"
        );
        assert_same("exact aware", runs);
        assert!(played() - before > 100, "the slot path was taken");
    }

    /// Tⁱ = 3Δ and 10Δ: hold expiries and ends of gⁱ are still queued at the switch; they are
    /// counted once and dropped, also when the phase goes back to time order (disorder).
    #[test]
    fn long_holds_keep_the_in_order_outcome() {
        let make: Box<MakeAttack> = Box::new(|| Box::new(Aware::new(0.2, 0.8, 0.001)));
        for holds in [0.003, 0.01] {
            let mut sys = common_delta(30.0, 3);
            sys.holds = vec![holds; 6];
            let before = played();
            for disorder in [false, true] {
                let opts = windows_to_horizon(false);
                let runs = both(&sys, planted(disorder, None), make.as_ref(), &opts);
                assert_same(&format!("Tⁱ = {holds}, disorder {disorder}"), runs);
            }
            for seed in 1..=3 {
                let times = RandomizedAttempts::new(seed, sys.deltas.clone());
                let runs = both(&sys, times, make.as_ref(), &windows_to_horizon(false));
                assert_same(&format!("Tⁱ = {holds}, seed {seed}"), runs);
            }
            assert!(
                played() - before > 50_000,
                "Tⁱ = {holds}: the slot path was taken"
            );
        }
    }

    /// [`RandomizedAttempts`]' `earliest_attempt` is no later than the draw it bounds, for
    /// several Δⁱ.
    #[test]
    fn earliest_attempt_bounds_the_draws() {
        use crate::protocol::AttemptTimes;
        let deltas = vec![0.001, 0.0013, 0.0017];
        let mut times = RandomizedAttempts::new(7, deltas.clone());
        for k in 0..10_000u64 {
            for i in 0..deltas.len() {
                let e = times.earliest_attempt(i, k).expect("a bound");
                let t = times.attempt(i, k).expect("an attempt");
                assert!(
                    e <= t,
                    "agent {i}, slot {k}: earliest {e} after the attempt {t}"
                );
                let all = times.earliest_attempt_of_all(k).expect("a bound of all");
                assert!(
                    all <= e,
                    "slot {k}: the bound of all {all} after agent {i}'s {e}"
                );
            }
        }
    }

    /// Slot lengths that differ by a few parts in 10⁵, without windows: the agents' slot k
    /// drift apart until the last attempt of a slot can come after the next slot's first,
    /// where the slot path must leave; its outcome and jammed times are the in-order loop's.
    #[test]
    fn drifting_slots_keep_the_in_order_outcome() {
        let make: Box<MakeAttack> = Box::new(|| Box::new(Aware::new(0.2, 0.8, 0.001)));
        let mut sys = common_delta(30.0, 3);
        sys.deltas = (0..6).map(|i| 0.001 * (1.0 + 1e-5 * i as f64)).collect();
        let opts = RunOptions {
            continue_after_settle: true,
            ..RunOptions::default()
        };
        let before = played();
        for seed in 1..=3 {
            let times = RandomizedAttempts::new(seed, sys.deltas.clone());
            let runs = both(&sys, times, make.as_ref(), &opts);
            assert!(runs[0].0.contains("t_settle: Some"), "seed {seed} settles");
            assert_same(&format!("drifting slots, seed {seed}"), runs);
        }
        assert!(played() - before > 1_000, "the slot path was taken");
    }

    /// The aware attack, logging each slot entry's (slot, agent): an attack may read ctx.agent.
    struct Entrants {
        inner: Aware<f64>,
        log: Vec<(u64, usize)>,
    }

    impl Entrants {
        fn note(&mut self, ctx: &AttemptContext<'_, f64>) {
            if self.log.last().is_none_or(|&(k, _)| ctx.slot > k) {
                self.log.push((ctx.slot, ctx.agent));
            }
        }
    }

    impl Attack<f64> for Entrants {
        fn kind(&self) -> &'static str {
            "aware, entries logged"
        }
        fn jammed(&mut self, t: &f64, ctx: &AttemptContext<'_, f64>) -> bool {
            self.note(ctx);
            self.inner.jammed(t, ctx)
        }
        fn budget(&mut self, t: &f64) -> f64 {
            self.inner.budget(t)
        }
        fn take_violations(&mut self) -> Vec<BudgetViolation<f64>> {
            self.inner.take_violations()
        }
        fn finish(&mut self, until: &f64) {
            self.inner.finish(until)
        }
        fn record(&mut self) {
            self.inner.record()
        }
        fn intervals(&mut self, until: &f64, cap: usize) -> Vec<(f64, f64)> {
            self.inner.intervals(until, cap)
        }
        fn frozen_answers(&mut self) -> FrozenAnswers<'_, f64> {
            FrozenAnswers::Slots(self)
        }
    }

    impl SlotAnswers<f64> for Entrants {
        fn jammed_interval(
            &mut self,
            t: &f64,
            ctx: &AttemptContext<'_, f64>,
        ) -> Option<(f64, f64)> {
            self.note(ctx);
            self.inner.jammed_interval(t, ctx)
        }
    }

    /// Each slot is entered by the agent the queue would ask first: the first attempt, the
    /// lowest agent on a tie (agents 1 and 4 at slots 1500 and 18000 of [`planted`]).
    #[test]
    fn slots_are_entered_as_in_order() {
        let sys = common_delta(30.0, 3);
        let logs = [true, false].map(|fast| {
            let mut attack = Entrants {
                inner: Aware::new(0.2, 0.8, 0.001),
                log: Vec::new(),
            };
            let before = played();
            let opts = windows_to_horizon(false);
            simulate_with(&sys, planted(false, None), &mut attack, &opts, fast);
            assert!(
                !fast || played() - before > 10_000,
                "the slot path was taken"
            );
            attack.log
        });
        assert!(logs[0] == logs[1], "the slot entries differ");
    }

    /// From 2¹⁶ agents (the large queue, whose calendar reschedules an attempt in O(n)) the
    /// slot paths are off: a ring of 70 000 agents under the aware attack plays no slot slot by
    /// slot, quiet or frozen, and gives the plain loop's outcome.
    #[test]
    fn large_systems_keep_the_queue() {
        let n = 70_000;
        let mut sys = common_delta(0.003, 3);
        sys.graph = crate::graph::Graph::ring(n);
        sys.x0 = (0..n)
            .map(|i| [0.9, -0.4, 0.6, -0.8, 0.3, -0.1][i % 6])
            .collect();
        sys.deltas = vec![0.001; n];
        sys.holds = vec![0.001 / 1.01; n];
        sys.gammas = vec![3; n];
        let make: Box<MakeAttack> = Box::new(|| Box::new(Aware::new(0.2, 0.8, 0.001)));
        let before = played();
        let times = RandomizedAttempts::new(1, sys.deltas.clone());
        let runs = both(&sys, times, make.as_ref(), &windows_to_horizon(false));
        assert_same("ring:70000", runs);
        assert_eq!(played(), before, "no slot played slot by slot");
    }
}
