//! The protocol and the control law at the engine's events: an attempt (jammed or not, ũₖ,
//! ûₖ, t̃ₖ and the next attempt time), the hold expiry, πⁱ and gⁱ, and window starts.
//!
//! After an attempt that leaves uⁱ = 0, the agent's next attempts are taken
//! ahead of the queue while they are jammed (`skip_jammed`, when the attack's answers are
//! functions of t alone, `periodic` and `none` by their closed forms, `random` and `schedule`
//! from the intervals the engine holds (`live`), and the attempt times come from per-agent
//! streams): such an attempt
//! changes nothing but agent i's counters, φ̂ⁱ and its draw of tₖ₊₁ (ũ = û = 0, eq:uhat-def),
//! so only the first attempt that gets through (or the one after `skip_cap` of them) is queued.
//!
//! ```text
//! ũₖ = φₖ sign_ε(aveⁱ(tₖ))                                     (eq:utilde-def)
//! ûₖ = ũₖ if ũₖ ≠ 0;  ũₖ₋₁ if ũₖ = 0, tₖ < tₖ₋₁ + T;  0 otherwise   (eq:uhat-def)
//! t̃ₖ = tₖ + T if ũₖ ≠ 0;  tₖ₋₁ + T if ũₖ = 0, tₖ < tₖ₋₁ + T;  tₖ + T otherwise (eq:ttilde-def)
//! ```
use super::{Agent, Engine, EventKind, System};
use crate::attack::{AttemptContext, FrozenAnswers};
use crate::exact::Scalar;
use crate::protocol::{AttemptOutcome, AttemptTimes};
use crate::sim::queue::Queue;
use crate::sim::window::Windows;

impl<S: Scalar, A: AttemptTimes<S>, Q: Queue<S>> Engine<'_, S, A, Q> {
    #[inline(always)]
    pub(super) fn attempt(&mut self, i: usize, t: &S) {
        let k = self.agents[i].slot;
        let phi = !self.jammed(i, k, t);
        if !self.frozen {
            let a = &mut self.agents[i];
            a.attempts += 1;
            a.successes += phi as u64;
        }
        self.window_bit(i, phi);
        // Draw tₖ₊₁ now (the agent selects it at tₖ; a self-triggered agent from φₖ and aveⁱ(tₖ)).
        // aveⁱ(tₖ) decides ũₖ only on a success before settling (after it the state is frozen);
        // otherwise it is needed only when the protocol reads it.
        let ave = if (phi && !self.frozen) || self.times.uses_outcome() {
            self.ave_at(i, t)
        } else {
            S::zero()
        };
        let next = self.draw_next(i, k, t, phi, &ave);
        if self.frozen {
            if let Some(tn) = next {
                self.push(tn, EventKind::Attempt, i);
            }
            return;
        }
        let hold = self.agents[i].hold.clone();
        let u_tilde: i8 = if phi && ave.abs() >= *self.eps() {
            if ave > S::zero() {
                1
            } else {
                -1
            }
        } else {
            0
        };
        let hold_next = self.times.holds_until_next_attempt();
        let (u_hat, t_tilde) = match (self.agents[i].prev(), u_tilde) {
            // Self-triggering: ũₖ is held until tₖ₊₁, with no hold expiry.
            _ if hold_next => (u_tilde, t.clone() + hold.clone()),
            (_, ut) if ut != 0 => (ut, t.clone() + hold.clone()),
            (None, _) => (0, t.clone() + hold.clone()),
            (Some((tp, utp)), _) => {
                // Both outcomes are computed and one is selected: whether tₖ falls inside the
                // previous hold is as random as the attempt times.
                let until = tp.clone() + hold.clone();
                let own = t.clone() + hold.clone();
                let within = *t < until;
                let u = std::hint::select_unpredictable(within, utp, 0);
                (u, std::hint::select_unpredictable(within, until, own))
            }
        };
        // Fast path: a failed (or in-band) attempt that keeps uⁱ changes no piece, and leaves
        // the end of gⁱ as it was (with uⁱ ≠ 0 kept, ũₖ₋₁ = uⁱ ≠ 0, so πⁱ = tₖ₋₁ and the hold
        // expiry is at πⁱ + Tⁱ; a redundant end-of-g event would be harmless).
        let fast = u_tilde == 0 && u_hat == self.agents[i].u;
        if !fast {
            // aveⁱ(tₖ): as computed above on a success (nothing since has moved agent i's
            // aveⁱ, its slope or its time), else now.
            let ave_i = if phi { ave } else { self.ave_at(i, t) };
            // End of the current piece of agent i (old u, old π).
            self.check_piece_with(i, &ave_i, t);
            if u_tilde != 0 {
                self.k_attempt(i, t);
            } else {
                self.lemma1_check(i, u_hat, t, "attempt");
            }
            self.set_u(i, u_hat, t, ave_i);
            self.check_piece(i, t);
        }
        self.agents[i].set_prev(t.clone(), u_tilde);
        if u_hat != 0 && !hold_next && !matches!(&next, Some(tn) if t_tilde >= *tn) {
            self.push(t_tilde, EventKind::Expiry, i);
        } else {
            self.cancel(EventKind::Expiry, i);
        }
        if !fast {
            self.sync_g_end(i);
        }
        if u_hat == 0 && self.skip_jammed {
            self.skip_jammed(i);
            self.queue_pending(i);
        } else if let Some(tn) = next {
            self.push(tn, EventKind::Attempt, i);
        }
    }

    /// Agent i's next attempts, as long as they are jammed, handled right away instead of
    /// through the queue (`skip_jammed`: the attack's answers are functions of t alone, closed
    /// forms ([`FrozenAnswers::Pure`]) or intervals the engine holds (`live`), and the attempt
    /// times come from per-agent streams that do not read the outcome). After attempt k left
    /// ûₖ = 0 (so ũₖ = 0, uⁱ = 0 and no hold expiry queued), a jammed attempt changes nothing
    /// but agent i's own counters: ũ = 0, and û = 0 since the previous attempt left ũ = 0
    /// (eq:uhat-def), uⁱ stays 0 (only agent i's attempts and expiries set it), no piece ends
    /// and no check is due; φ = 0 goes into φ̂ⁱ and tₖ₊₁ is drawn from agent i's stream, in
    /// the order the queue would have drawn it. At most `skip_cap` attempts are
    /// taken at once; their times are kept so that the ones after the settling instant can be
    /// taken back out of the counts ([`Self::uncount_skipped_after`]).
    // Inlined at both callers: out of line, its call and setup cost ≈ 50 instructions per
    // call (measured with at most 8 attempts per call, ≈ 3.3 on the paper's 6 agents).
    #[inline(always)]
    fn skip_jammed(&mut self, i: usize) {
        let Engine {
            sys,
            times,
            attack,
            agents,
            pending,
            windows,
            events,
            skipped,
            skipped_len,
            skip_cap,
            live,
            blocked_ahead,
            ahead_form,
            ..
        } = self;
        let a = &mut agents[i];
        let kept = &mut skipped[i * *skip_cap..(i + 1) * *skip_cap];
        let ahead = Ahead {
            i,
            a: &mut *a,
            pending: &mut pending[i],
            kept: &mut *kept,
            windows: windows.as_mut().map(|w| (w, sys.gammas[i])),
            times: &mut *times,
        };
        // One loop per kind of answer, each with its test inlined.
        let len = match ahead_form.as_ref() {
            // (a closed form may be evaluated past the horizon: it reads t alone)
            Some(form) => ahead.take(|t| (*t <= sys.horizon) & form.jammed(t)),
            None => match (attack.frozen_answers(), live.as_mut()) {
                (FrozenAnswers::Pure(p), _) => ahead.take(|t| *t <= sys.horizon && p.jammed_at(t)),
                (FrozenAnswers::Steps(src), Some(live)) => {
                    let mut c = live.cursor();
                    ahead.take(|t| {
                        *t <= sys.horizon && live.jammed_ahead(src, &sys.horizon, &mut c, t)
                    })
                }
                _ => return,
            },
        };
        if len > 0 {
            // What the last of them leaves for the next attempt (eq:uhat-def).
            a.set_prev(kept[len - 1].clone(), 0);
            if *blocked_ahead {
                // (`answers`, which borrows the attack, is not used after the loop)
                attack.blocked_ahead(&kept[..len]);
            }
        }
        *events += len as u64;
        skipped_len[i] = len as u8;
    }

    /// At the settling instant t: the attempts that [`Self::skip_jammed`] took after t are not
    /// attempts up to t_settle (and not events, unless the run goes on after settling, where
    /// they are the frozen phase's events, φ̂ⁱ bits included).
    pub(super) fn uncount_skipped_after(&mut self, t: &S) {
        for i in 0..self.agents.len() {
            let len = usize::from(self.skipped_len[i]);
            let kept = &self.skipped[i * self.skip_cap..i * self.skip_cap + len];
            let after = kept.iter().filter(|s| *s > t).count() as u64;
            self.agents[i].attempts -= after;
            if !self.opts.continue_after_settle {
                self.events -= after;
            }
        }
    }

    /// Queue agent i's pending attempt (none: the slot stays empty, or is emptied by the loop).
    #[inline(always)]
    fn queue_pending(&mut self, i: usize) {
        if let Some(tn) = &self.pending[i] {
            let tn = tn.clone();
            self.push(tn, EventKind::Attempt, i);
        }
    }

    /// φₖ into φ̂ of the current Δ̂ⁱ-window (eq:phi_hat_def), when windows are recorded.
    #[inline(always)]
    fn window_bit(&mut self, i: usize, phi: bool) {
        if let Some(w) = &mut self.windows {
            push_window_bit(&mut self.agents[i], w, self.sys.gammas[i], i, phi);
        }
    }

    /// An attempt after settling (`RunOptions::continue_after_settle`): the state is frozen, so
    /// only the attack's answer, φ̂ and tₖ₊₁ are due (the same calls, in the same order, as
    /// [`Self::attempt`] makes when frozen).
    #[inline]
    pub(super) fn frozen_attempt(&mut self, i: usize, t: &S) {
        let k = self.agents[i].slot;
        let phi = !self.jammed(i, k, t);
        self.window_bit(i, phi);
        let ave = if self.times.uses_outcome() {
            self.ave_at(i, t)
        } else {
            S::zero()
        };
        if self.draw_next(i, k, t, phi, &ave).is_none() {
            self.cancel(EventKind::Attempt, i);
        } else {
            self.queue_pending(i);
        }
    }

    /// The attack's answer for agent i's attempt k at t.
    #[inline(always)]
    fn jammed(&mut self, i: usize, k: u64, t: &S) -> bool {
        if let Some(form) = &self.queue_form {
            // The attacker's own answer, evaluated here (Attack::jam_form).
            return form.jammed(t);
        }
        if self.live.is_some() {
            if let (Some(live), FrozenAnswers::Steps(src)) =
                (self.live.as_mut(), self.attack.frozen_answers())
            {
                let j = live.jammed(src, &self.sys.horizon, t);
                if j && self.blocked_ahead {
                    // The engine answered, not the attack: hand the jammed time over in order.
                    self.attack.frozen_blocked(std::slice::from_ref(t));
                }
                return j;
            }
        }
        if self.slot_answers {
            return self.jammed_by_slot(i, k, t);
        }
        let ctx = AttemptContext {
            agent: i,
            slot: k,
            pending: &self.pending,
        };
        self.attack.jammed(t, &ctx)
    }

    /// [`Self::jammed`] for an attack that fixes a slot's answers at its first attempt
    /// ([`FrozenAnswers::Slots`], the communication-aware attack of eq:wiser-h-tau-1): asked
    /// at the first attempt of each slot (`SlotAnswers::jammed_interval`, which does to the
    /// attacker what `jammed` does), the slot's later attempts answered a ≤ t ≤ e by the
    /// engine. In time order that is what `jammed` answers: the attacker's interval changes
    /// only on entering a later slot, or ends (`budget`, `finish`) at a time past e, after
    /// which no attempt is in [a, e] anyway. An attacker that wants the jammed times (`check`'s
    /// recording, which takes them in `jammed`) gets each as `jammed` would have seen it
    /// (`Attack::answered_blocked`).
    #[inline]
    fn jammed_by_slot(&mut self, i: usize, k: u64, t: &S) -> bool {
        if !matches!(&self.entered, Some((s, _)) if k <= *s) {
            let ctx = AttemptContext {
                agent: i,
                slot: k,
                pending: &self.pending,
            };
            let interval = match self.attack.frozen_answers() {
                FrozenAnswers::Slots(s) => s.jammed_interval(t, &ctx),
                // (`slot_answers` is set only for `Slots`)
                _ => return self.attack.jammed(t, &ctx),
            };
            self.entered = Some((k, interval));
        }
        let jammed = matches!(&self.entered, Some((_, Some((a, e)))) if a <= t && t <= e);
        if jammed && self.blocked_to_attack {
            self.attack.answered_blocked(t);
        }
        jammed
    }

    /// Draw tₖ₊₁ after attempt k at t with outcome φₖ (and aveⁱ(tₖ), read only by a protocol
    /// that uses the outcome) and make it agent i's pending attempt (the caller queues it).
    #[inline(always)]
    fn draw_next(&mut self, i: usize, k: u64, t: &S, phi: bool, ave: &S) -> Option<S> {
        let next = if self.times.uses_outcome() {
            self.times.next_attempt(
                i,
                k + 1,
                &AttemptOutcome {
                    time: t,
                    success: phi,
                    ave,
                    degree: self.sys.graph.degree(i),
                    epsilon: &self.sys.epsilon,
                },
            )
        } else {
            // No outcome to build (on large graphs dⁱ is one more cache line per attempt).
            self.times.attempt(i, k + 1)
        };
        self.pending[i] = next.clone();
        self.agents[i].slot = k + 1;
        next
    }

    /// gⁱ ends at πⁱ + Tⁱ. Under the hypotheses a hold expiry is scheduled at exactly that time
    /// and ends gⁱ too; only otherwise is a separate event needed.
    #[inline(always)]
    pub(super) fn sync_g_end(&mut self, i: usize) {
        let a = &self.agents[i];
        match (a.pi(), a.g_on) {
            (Some(pi), true) => {
                // (Tⁱ from the agent's record, which the event calling this has just read,
                // not from the scenario's list: on large graphs that is one cache miss less.)
                let end = pi.clone() + a.hold.clone();
                let by_expiry = matches!(self.queued(EventKind::Expiry, i), Some(k) if *k == end);
                if by_expiry {
                    self.cancel(EventKind::GEnd, i);
                } else {
                    self.push(end, EventKind::GEnd, i);
                }
            }
            _ => self.cancel(EventKind::GEnd, i),
        }
    }

    pub(super) fn expiry(&mut self, i: usize, t: &S) {
        // aveⁱ(t), for the end of agent i's piece and the input change (the monitors and the
        // end of gⁱ between them do not move it).
        let ave_i = self.ave_at(i, t);
        self.check_piece_with(i, &ave_i, t);
        self.lemma1_check(i, 0, t, "hold expiry");
        let a = &self.agents[i];
        if a.g_on && matches!(a.pi(), Some(pi) if pi.clone() + a.hold.clone() == *t) {
            self.g_end(i, t);
        }
        self.set_u(i, 0, t, ave_i);
        self.sync_g_end(i);
        // Now uⁱ = 0 with no hold pending, and agent i's queued attempt tₖ is after t (an
        // expiry is queued only before it): its next attempts, while jammed, are taken ahead as
        // after an attempt that leaves ûₖ = 0. Each of them has ũ = 0, and û = 0 because
        // either tₖ₋₁ + Tⁱ ≤ t < tₖ (ũₖ₋₁ ≠ 0, whose hold just expired) or ũₖ₋₁ = 0
        // (eq:uhat-def). This moves an attempt slot other than the queue's head: done only where
        // that is cheap (not the large queue's calendar, whose days would be searched).
        if self.skip_after_expiry {
            self.skip_jammed(i);
            if self.skipped_len[i] > 0 {
                if self.pending[i].is_some() {
                    self.queue_pending(i);
                } else {
                    #[cfg(test)]
                    super::frozen::LISTS_ENDED_AHEAD.with(|c| c.set(c.get() + 1));
                    self.cancel(EventKind::Attempt, i);
                }
            }
        }
    }

    /// A successful attempt with |aveⁱ| ≥ ε: πⁱ = t, gⁱ = 1 on [t, t + Tⁱ).
    pub(super) fn k_attempt(&mut self, i: usize, t: &S) {
        self.advance_integrals(t);
        self.dirty = true;
        let a = &mut self.agents[i];
        a.set_pi(t.clone());
        if !a.g_on {
            a.g_on = true;
            self.g_on += 1;
        }
        // gⁱ's end is scheduled by sync_g_end once the hold expiry is known.
    }

    pub(super) fn g_end(&mut self, i: usize, t: &S) {
        self.advance_integrals(t);
        self.dirty = true;
        let a = &mut self.agents[i];
        if a.g_on {
            a.g_on = false;
            self.g_on -= 1;
        }
    }

    pub(super) fn window_start(&mut self, i: usize, t: &S) {
        let w = self.agents[i].next_window;
        self.agents[i].next_window = w + 1;
        let mut b = None;
        if self.live.is_some() {
            if let (Some(live), FrozenAnswers::Steps(src)) =
                (self.live.as_mut(), self.attack.frozen_answers())
            {
                b = Some(live.budget(src, &self.sys.horizon, t));
            }
        }
        let b = b.unwrap_or_else(|| self.attack.budget(t));
        if let Some(win) = &mut self.windows {
            win.push_budget(i, b);
        }
        let next = window_time(self.sys, i, w + 1);
        self.push(next, EventKind::Window, i);
    }
}

/// One agent's look ahead ([`Engine::skip_jammed`]): what its jammed attempts change.
struct Ahead<'a, S, A> {
    i: usize,
    a: &'a mut Agent<S>,
    pending: &'a mut Option<S>,
    kept: &'a mut [S],
    /// The windows and γⁱ, when recorded.
    windows: Option<(&'a mut Windows<S>, u64)>,
    times: &'a mut A,
}

impl<S: Scalar, A: AttemptTimes<S>> Ahead<'_, S, A> {
    /// Take agent i's pending attempts while `jammed` says so, at most `kept.len()` (their
    /// times go into `kept`); how many were taken.
    #[inline(always)]
    fn take(self, mut jammed: impl FnMut(&S) -> bool) -> usize {
        let Ahead {
            i,
            a,
            pending,
            kept,
            mut windows,
            times,
        } = self;
        let Some(mut t) = pending.take() else {
            return 0;
        };
        // Agent i's stream, found once for the run of draws; the slot in a local, written back
        // once, and the pending attempt taken once and put back once (not at every draw).
        let mut draw = times.drawer(i);
        let mut k = a.slot;
        let cap = kept.len();
        let mut len = 0;
        loop {
            if len == cap || !jammed(&t) {
                *pending = Some(t);
                break;
            }
            take_jammed(a, &mut windows, i, kept, &mut len, t);
            k += 1;
            match draw(k) {
                Some(next) => t = next,
                None => break,
            }
        }
        a.slot = k;
        len
    }
}

/// Agent i's jammed attempt at `t` taken ahead ([`Ahead::take`]): counted, its φ = 0 into
/// φ̂ⁱ when windows are recorded, its time kept as the `len`-th.
#[inline(always)]
fn take_jammed<S>(
    a: &mut Agent<S>,
    windows: &mut Option<(&mut Windows<S>, u64)>,
    i: usize,
    kept: &mut [S],
    len: &mut usize,
    t: S,
) {
    a.attempts += 1;
    if let Some((w, gamma)) = windows.as_mut() {
        push_window_bit(a, w, *gamma, i, false);
    }
    kept[*len] = t;
    *len += 1;
}

/// φₖ of agent i (γⁱ = `gamma`) into φ̂ of its current Δ̂ⁱ-window (eq:phi_hat_def).
#[inline(always)]
pub(super) fn push_window_bit<S>(
    a: &mut Agent<S>,
    w: &mut Windows<S>,
    gamma: u64,
    i: usize,
    phi: bool,
) {
    a.phi_acc |= phi;
    // Attempt k closes a window when γⁱ divides k + 1: a countdown, not a division.
    a.window_left -= 1;
    if a.window_left == 0 {
        w.push_bit(i, a.phi_acc, phi);
        a.phi_acc = false;
        a.window_left = gamma;
    }
}

/// The start of agent i's window w, wΔ̂ⁱ = (wγⁱ)Δⁱ (eq:Delta-hat-def).
#[inline]
pub(super) fn window_time<S: Scalar>(sys: &System<S>, i: usize, w: u64) -> S {
    S::from_i64((w * sys.gammas[i]) as i64) * sys.deltas[i].clone()
}
