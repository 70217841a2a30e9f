//! The protocol and the control law at the engine's events: an attempt (jammed or not, ũₖ,
//! ûₖ, t̃ₖ and the next attempt time), the hold expiry, πⁱ and gⁱ, and window starts.
//!
//! ```text
//! ũₖ = φₖ sign_ε(aveⁱ(tₖ))                                     (eq:utilde-def)
//! ûₖ = ũₖ if ũₖ ≠ 0;  ũₖ₋₁ if ũₖ = 0, tₖ < tₖ₋₁ + T;  0 otherwise   (eq:uhat-def)
//! t̃ₖ = tₖ + T if ũₖ ≠ 0;  tₖ₋₁ + T if ũₖ = 0, tₖ < tₖ₋₁ + T;  tₖ + T otherwise (eq:ttilde-def)
//! ```
use super::{Agent, Engine, EventKind, System};
use crate::attack::AttemptContext;
use crate::exact::Scalar;
use crate::protocol::{AttemptOutcome, AttemptTimes};
use crate::sim::window::Windows;

impl<S: Scalar, A: AttemptTimes<S>> Engine<'_, S, A> {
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
        let (u_hat, t_tilde) = match (&self.agents[i].prev, u_tilde) {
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
                let u = std::hint::select_unpredictable(within, *utp, 0);
                (u, std::hint::select_unpredictable(within, until, own))
            }
        };
        // Fast path: a failed (or in-band) attempt that keeps uⁱ changes no piece, and leaves
        // the end of gⁱ as it was (with uⁱ ≠ 0 kept, ũₖ₋₁ = uⁱ ≠ 0, so πⁱ = tₖ₋₁ and the hold
        // expiry is at πⁱ + Tⁱ; a redundant end-of-g event would be harmless).
        let fast = u_tilde == 0 && u_hat == self.agents[i].u;
        if !fast {
            // End of the current piece of agent i (old u, old π).
            self.check_piece(i, t);
            if u_tilde != 0 {
                self.k_attempt(i, t);
            } else {
                self.lemma1_check(i, u_hat, t, "attempt");
            }
            self.set_u(i, u_hat, t);
            self.check_piece(i, t);
        }
        self.agents[i].prev = Some((t.clone(), u_tilde));
        if u_hat != 0 && !hold_next && !matches!(&next, Some(tn) if t_tilde >= *tn) {
            self.push(t_tilde, EventKind::Expiry, i);
        } else {
            self.cancel(EventKind::Expiry, i);
        }
        if !fast {
            self.sync_g_end(i);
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
        }
    }

    /// The attack's answer for agent i's attempt k at t.
    #[inline(always)]
    fn jammed(&mut self, i: usize, k: u64, t: &S) -> bool {
        let ctx = AttemptContext {
            agent: i,
            slot: k,
            pending: &self.pending,
        };
        self.attack.jammed(t, &ctx)
    }

    /// Draw tₖ₊₁ after attempt k at t with outcome φₖ (and aveⁱ(tₖ), read only by a protocol
    /// that uses the outcome), make it agent i's pending attempt and queue it.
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
        if let Some(tn) = &next {
            self.push(tn.clone(), EventKind::Attempt, i);
        }
        next
    }

    /// gⁱ ends at πⁱ + Tⁱ. Under the hypotheses a hold expiry is scheduled at exactly that time
    /// and ends gⁱ too; only otherwise is a separate event needed.
    pub(super) fn sync_g_end(&mut self, i: usize) {
        let n = self.agents.len();
        let a = &self.agents[i];
        match (&a.pi, a.g_on) {
            (Some(pi), true) => {
                let end = pi.clone() + self.sys.holds[i].clone();
                let by_expiry =
                    matches!(self.queue.key(EventKind::Expiry.slot(n, i)), Some(k) if *k == end);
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
        self.check_piece(i, t);
        self.lemma1_check(i, 0, t, "hold expiry");
        let a = &self.agents[i];
        if a.g_on && matches!(&a.pi, Some(pi) if pi.clone() + self.sys.holds[i].clone() == *t) {
            self.g_end(i, t);
        }
        self.set_u(i, 0, t);
        self.sync_g_end(i);
    }

    /// A successful attempt with |aveⁱ| ≥ ε: πⁱ = t, gⁱ = 1 on [t, t + Tⁱ).
    pub(super) fn k_attempt(&mut self, i: usize, t: &S) {
        self.advance_integrals(t);
        self.dirty = true;
        let a = &mut self.agents[i];
        a.pi = Some(t.clone());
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
        let b = self.attack.budget(t);
        if let Some(win) = &mut self.windows {
            win.push_budget(i, b);
        }
        let next = window_time(self.sys, i, w + 1);
        self.push(next, EventKind::Window, i);
    }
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
