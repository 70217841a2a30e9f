//! The engine's dynamics between events: xⁱ and aveⁱ as affine functions of time, the ±ε
//! crossings, input changes with their effect on the neighbours' slopes, and the Lyapunov
//! bookkeeping.
//!
//! ```text
//! ẋⁱ = uⁱ,  aveⁱ = Σ_{j∈Nᵢ}(xʲ − xⁱ),  (aveⁱ)' = mⁱ = Σ_{j∈Nᵢ} uʲ − dⁱuⁱ       (eq:scalar-dynamics)
//! V = ½ xᵀLx,  V' = P = −Σ uⁱaveⁱ,  V'' = Q = uᵀLu,  G = ∫ Σ gⁱ
//! ```
use super::{check_piece_of, Agent, Engine, EventKind};
use crate::exact::Scalar;
use crate::protocol::AttemptTimes;
use crate::sim::queue::Queue;

impl<S: Scalar, A: AttemptTimes<S>, Q: Queue<S>> Engine<'_, S, A, Q> {
    #[inline]
    pub(super) fn x_at(&self, i: usize, t: &S) -> S {
        let a = &self.agents[i];
        match a.u {
            0 => a.x.clone(),
            1 => a.x.clone() + (t.clone() - a.xt.clone()),
            _ => a.x.clone() - (t.clone() - a.xt.clone()),
        }
    }

    #[inline]
    pub(super) fn ave_at(&self, i: usize, t: &S) -> S {
        let a = &self.agents[i];
        S::affine(&a.ave, a.m, t, &a.ave_t)
    }

    /// aveⁱ from the states (O(dⁱ)); before `init` completes it reads x0.
    pub(super) fn ave_from_x(&self, i: usize, t: &S) -> S {
        let xi = if self.agents.len() == self.sys.graph.n() {
            self.x_at(i, t)
        } else {
            self.sys.x0[i].clone()
        };
        let mut s = S::zero();
        for &j in self.sys.graph.neighbors(i) {
            let xj = if self.agents.len() == self.sys.graph.n() {
                self.x_at(j as usize, t)
            } else {
                self.sys.x0[j as usize].clone()
            };
            s = s + (xj - xi.clone());
        }
        s
    }

    /// Rebase aveⁱ at t, recompute the inside status and schedule the next crossing of ±ε.
    pub(super) fn refresh_status(&mut self, i: usize, t: &S) {
        let ave = self.ave_at(i, t);
        self.refresh_status_at(i, ave, t);
    }

    /// [`Self::refresh_status`] with aveⁱ(t) already known (its slope mⁱ may have changed at t).
    #[inline(always)]
    pub(super) fn refresh_status_at(&mut self, i: usize, ave: S, t: &S) {
        let mut parts = StatusParts {
            agents: &mut self.agents,
            queue: &mut self.queue,
            inside: &mut self.inside,
            dirty: &mut self.dirty,
        };
        parts.refresh(&self.sys.epsilon, i, ave, t);
    }

    pub(super) fn crossing(&mut self, i: usize, t: &S) {
        // Snap aveⁱ to the boundary it reaches (exact for BigRational, removes drift in f64).
        let eps = self.eps().clone();
        let a = &self.agents[i];
        let boundary = if a.inside {
            if a.m > 0 {
                eps
            } else {
                -eps
            }
        } else if a.m < 0 {
            eps
        } else {
            -eps
        };
        let a = &mut self.agents[i];
        a.ave = boundary;
        a.ave_t = t.clone();
        self.refresh_status(i, t);
    }

    /// Change uⁱ at t, updating the slopes of aveʲ for j ∈ Nᵢ ∪ {i} and the Lyapunov terms;
    /// `ave_i` is aveⁱ(t) ([`Self::ave_at`], which both callers have computed already for the
    /// end of agent i's piece).
    #[inline(always)]
    pub(super) fn set_u(&mut self, i: usize, new_u: i8, t: &S, ave_i: S) {
        let old = self.agents[i].u;
        if old == new_u {
            return;
        }
        self.advance_integrals(t);
        self.dirty = true;
        let delta = (new_u - old) as i64;
        let d = i64::from(self.agents[i].degree);
        // Lyapunov: P = −Σ uʲ aveʲ, Q = uᵀLu.
        let ave_i_now = ave_i.clone();
        self.p = self.p.clone() - S::from_i64(delta) * ave_i;
        self.q += -2 * delta * self.agents[i].m + delta * delta * d;
        // State.
        let x = self.x_at(i, t);
        {
            let a = &mut self.agents[i];
            a.x = x.clone();
            a.xt = t.clone();
            a.u = new_u;
        }
        if old == 0 {
            self.moving += 1;
        } else if new_u == 0 {
            self.moving -= 1;
        }
        let sys = self.sys;
        // (the engine's parts borrowed apart: the compiler then knows that a store to an agent
        // does not move the agents' slice or the queue, and need not load them again)
        let mut parts = StatusParts {
            agents: &mut self.agents,
            queue: &mut self.queue,
            inside: &mut self.inside,
            dirty: &mut self.dirty,
        };
        for &j in sys.graph.neighbors(i) {
            let j = j as usize;
            // aveʲ(t) ends agent j's piece (old slope) and starts the next (slope + Δu).
            let a = &parts.agents[j];
            let ave = S::affine(&a.ave, a.m, t, &a.ave_t);
            check_piece_of(&mut self.monitors, sys, a, j, &ave, t);
            parts.agents[j].m += delta;
            parts.refresh(&sys.epsilon, j, ave, t);
        }
        self.agents[i].m -= d * delta;
        self.refresh_status_at(i, ave_i_now, t);
        if let Some(tr) = &mut self.trace {
            tr.states.push((t.clone(), i as u32, x, new_u));
        }
        if !S::EXACT {
            self.changes_since_recompute += 1;
            if self.changes_since_recompute >= self.recompute_every {
                self.recompute_lyapunov(t);
            }
        }
    }

    /// V, P and G brought from their last time to t. Nothing to do when they are at t already
    /// (gⁱ's time `gt` is t after every call, and V's `vt` equals it: each call sets both to
    /// t, and `recompute_lyapunov` sets `vt` to a t they were just brought to); an instant
    /// with an input change brings them to it two or three times (its πⁱ, the input, the end
    /// of the instant).
    #[inline(always)]
    pub(super) fn advance_integrals(&mut self, t: &S) {
        if *t == self.gt {
            return;
        }
        let s = t.clone() - self.vt.clone();
        if !s.is_zero_value() {
            let q = S::from_i64(self.q);
            self.v = self.v.clone()
                + s.clone() * self.p.clone()
                + s.clone() * s.clone() * q.clone() / S::from_i64(2);
            self.p = self.p.clone() + s * q;
            self.vt = t.clone();
        }
        let s = t.clone() - self.gt.clone();
        if self.g_on != 0 && !s.is_zero_value() {
            self.g = self.g.clone() + S::from_i64(self.g_on) * s;
        }
        self.gt = t.clone();
    }

    pub(super) fn recompute_lyapunov(&mut self, t: &S) {
        let mut v = S::zero();
        let mut q = 0i64;
        for &(a, b) in self.sys.graph.edges() {
            let d = self.x_at(a as usize, t) - self.x_at(b as usize, t);
            v = v + d.clone() * d;
            let du = (self.agents[a as usize].u - self.agents[b as usize].u) as i64;
            q += du * du;
        }
        let mut p = S::zero();
        for i in 0..self.agents.len() {
            match self.agents[i].u {
                0 => {}
                1 => p = p - self.ave_at(i, t),
                _ => p = p + self.ave_at(i, t),
            }
        }
        self.v = v / S::from_i64(2);
        self.p = p;
        self.q = q;
        self.vt = t.clone();
        self.changes_since_recompute = 0;
    }
}

/// What a status refresh changes, borrowed apart from the engine ([`StatusParts::refresh`]).
struct StatusParts<'e, S, Q> {
    agents: &'e mut [Agent<S>],
    queue: &'e mut Q,
    /// How many agents are inside.
    inside: &'e mut usize,
    /// Some status changed in the current instant.
    dirty: &'e mut bool,
}

impl<S: Scalar, Q: Queue<S>> StatusParts<'_, S, Q> {
    /// Rebase aveⁱ at t to `ave` (aveⁱ(t); its slope mⁱ may have changed at t), recompute the
    /// inside status and schedule the next crossing of ±ε.
    #[inline(always)]
    fn refresh(&mut self, eps: &S, i: usize, ave: S, t: &S) {
        let eps = eps.clone();
        let m = self.agents[i].m;
        // On the boundary, inside iff the slope points inward (total_cmp's Equal is ==).
        let inside = if ave.abs() < eps {
            true
        } else if ave == eps {
            m < 0
        } else if ave == -eps.clone() {
            m > 0
        } else {
            false
        };
        let a = &mut self.agents[i];
        a.ave = ave.clone();
        a.ave_t = t.clone();
        if inside != a.inside {
            *self.dirty = true;
            a.inside = inside;
            if inside {
                *self.inside += 1;
            } else {
                *self.inside -= 1;
            }
        }
        if m == 0 {
            self.agents[i].set_cross(None);
            return;
        }
        let target = if inside {
            if m > 0 {
                eps
            } else {
                -eps
            }
        } else if ave >= eps && m < 0 {
            eps
        } else if ave <= -eps.clone() && m > 0 {
            -eps
        } else {
            self.agents[i].set_cross(None);
            return;
        };
        let dt = (target - ave) / S::from_i64(m);
        let tc = t.clone() + dt.max_of(S::zero());
        let slot = EventKind::Cross.slot(self.agents.len(), i);
        let part = EventKind::Cross.part();
        let earlier = !matches!(self.queue.key_in(part, slot), Some(k) if tc >= *k);
        if earlier {
            self.queue.set_in(part, slot, tc.clone());
        }
        self.agents[i].set_cross(Some(tc));
    }
}
