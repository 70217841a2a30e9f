//! The exact event-driven engine: states are piecewise linear, so it jumps from event to event
//! (attempts, hold expiries t̃ₖ, crossings of ±ε by some aveⁱ, ends of gⁱ, analysis-window
//! starts) with no time step.
//!
//! ```text
//! ẋⁱ = uⁱ                                                     (eq:scalar-dynamics)
//! ũₖ = φₖ sign_ε(aveⁱ(tₖ))                                     (eq:utilde-def)
//! ûₖ = ũₖ if ũₖ ≠ 0;  ũₖ₋₁ if ũₖ = 0, tₖ < tₖ₋₁ + T;  0 otherwise;  û₀ = ũ₀   (eq:uhat-def)
//! t̃ₖ = tₖ + T if ũₖ ≠ 0;  tₖ₋₁ + T if ũₖ = 0, tₖ < tₖ₋₁ + T;  tₖ + T otherwise (eq:ttilde-def)
//! u = ûₖ on [tₖ, min(tₖ₊₁, t̃ₖ)), 0 on [min(tₖ₊₁, t̃ₖ), tₖ₊₁), 0 on [0, t₀)   (eq:control-input)
//! ```
//!
//! Per agent the engine keeps xⁱ at its last change, uⁱ, and aveⁱ as an affine function
//! (value at a reference time plus an integer slope mⁱ = Σ_{j∈Nᵢ} uʲ − dⁱuⁱ), so an attempt
//! costs O(dⁱ) plus O(log n) queue work. Same-time events run in a fixed order (window start,
//! hold expiry, end of gⁱ, attempt, crossing; then agent index), so runs are deterministic.
//!
//! The consensus status is right-continuous: agent i is *inside* at t when |aveⁱ| < ε on
//! (t, t + δ). t_C is the first instant after whose events every agent is inside (0 included),
//! which is exactly inf{t : x(t) ∈ D_ε} (subsec:Deterministic-Attacks). The run *settles* at the
//! first instant with every agent inside and every uⁱ = 0: an absorbing state.
use super::monitor::{Claim, Record};
use super::queue::EventQueue;
use super::trace::Trace;
use super::window::Windows;
use crate::attack::{Attack, AttemptContext};
use crate::exact::{tolerance, Scalar};
use crate::graph::Graph;
use crate::protocol::{AttemptOutcome, AttemptTimes};
use std::cmp::Ordering;

/// The deterministic data of a run, in the engine's number type.
#[derive(Debug, Clone)]
pub struct System<S> {
    /// The topology.
    pub graph: Graph,
    /// x(0).
    pub x0: Vec<S>,
    /// Δⁱ.
    pub deltas: Vec<S>,
    /// Tⁱ.
    pub holds: Vec<S>,
    /// ε.
    pub epsilon: S,
    /// γⁱ = min{k ∈ ℕ : kΔⁱ > κ/(1 − ρ)} (eq:gamma-def), computed exactly by the caller.
    pub gammas: Vec<u64>,
    /// Stop at this time at the latest.
    pub horizon: S,
}

/// What to record in a run: the one run-options type of the engine and of the scenario-level
/// entry points (`scenario::run`). The horizon belongs to the scenario ([`System::horizon`]).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RunOptions {
    /// Record φ̂ per Δ̂ⁱ-window with the budget at each window start (eq:phi_hat_def).
    pub record_windows: bool,
    /// After settling, keep simulating attempts and the attack (no state updates) up to the
    /// horizon, so that every run contributes all its windows.
    pub continue_after_settle: bool,
    /// Record the trajectories for a trace.
    pub trace: bool,
    /// Keep at most this many violations per claim (all are counted).
    pub max_violations_per_claim: usize,
}

impl Default for RunOptions {
    /// No windows, stop at settle, no trace, 100 violations per claim.
    fn default() -> Self {
        Self {
            record_windows: false,
            continue_after_settle: false,
            trace: false,
            max_violations_per_claim: 100,
        }
    }
}

/// Everything a run produced.
#[derive(Debug, Clone)]
pub struct Outcome<S> {
    /// First entry time into D_ε (None if not reached by the end).
    pub t_consensus: Option<S>,
    /// First time in D_ε with all inputs zero (absorbing).
    pub t_settle: Option<S>,
    /// Where the simulated state stops: t_settle, or the horizon.
    pub end_time: S,
    /// Attempts per agent up to t_settle (or the horizon).
    pub attempts: Vec<u64>,
    /// Successful attempts (φ = 1) per agent up to t_settle (or the horizon).
    pub successes: Vec<u64>,
    /// The monitors' findings.
    pub record: Record<S>,
    /// φ̂ per window and budgets, when asked.
    pub windows: Option<Windows<S>>,
    /// Trajectories, when asked.
    pub trace: Option<Trace<S>>,
    /// x(end_time).
    pub final_x: Vec<S>,
    /// V(x(0)) = ½ x(0)ᵀ L x(0).
    pub v0: S,
    /// ∫₀^end Σ gⁱ.
    pub active_time: S,
    /// α = minᵢ(ε − 2dⁱTⁱ).
    pub alpha: S,
    /// Events processed.
    pub events: u64,
}

// Event kinds, in their same-time order.
const K_WINDOW: usize = 0;
const K_EXPIRY: usize = 1;
const K_GEND: usize = 2;
const K_ATTEMPT: usize = 3;
const K_CROSS: usize = 4;
const KINDS: usize = 5;

#[derive(Debug, Clone)]
struct Agent<S> {
    // dynamics
    x: S,
    xt: S,
    u: i8,
    ave: S,
    ave_t: S,
    m: i64,
    inside: bool,
    // protocol
    slot: u64,
    prev: Option<(S, i8)>,
    next_window: u64,
    /// The true next crossing of ±ε (the queue may hold an earlier, stale time: a crossing that
    /// moves later is not re-sifted, it is re-queued when the stale time pops).
    cross: Option<S>,
    // monitors
    pi: Option<S>,
    g_on: bool,
    phi_acc: bool,
    last_sign_violation: Option<S>,
}

struct Engine<'a, S: Scalar, A> {
    sys: &'a System<S>,
    opts: &'a RunOptions,
    times: A,
    attack: &'a mut dyn Attack<S>,
    agents: Vec<Agent<S>>,
    pending: Vec<Option<S>>,
    queue: EventQueue<S>,
    inside: usize,
    moving: usize,
    frozen: bool,
    // Lyapunov bookkeeping: V, P = V', Q = V'' at time vt.
    v: S,
    p: S,
    q: i64,
    vt: S,
    v0: S,
    g: S,
    g_on: i64,
    gt: S,
    alpha: S,
    changes_since_recompute: u64,
    /// Some uⁱ, gⁱ or inside status changed in the current instant (checks are due).
    dirty: bool,
    recompute_every: u64,
    tol_state: S,
    tol_lyap: S,
    tol_time: S,
    record: Record<S>,
    attempts: Vec<u64>,
    successes: Vec<u64>,
    windows: Option<Windows<S>>,
    trace: Option<Trace<S>>,
    t_c: Option<S>,
    t_settle: Option<S>,
    events: u64,
}

/// Run the engine once.
///
/// `times` gives the attempt times (the randomized protocol or explicit ones); `attack` answers
/// whether each attempt is jammed and what the budget is.
pub fn simulate<S: Scalar, A: AttemptTimes<S>>(
    sys: &System<S>,
    times: A,
    attack: &mut dyn Attack<S>,
    opts: &RunOptions,
) -> Outcome<S> {
    let n = sys.graph.n();
    assert_eq!(sys.x0.len(), n, "x0 has one entry per agent");
    assert_eq!(sys.deltas.len(), n, "one Δ per agent");
    assert_eq!(sys.holds.len(), n, "one T per agent");
    assert_eq!(sys.gammas.len(), n, "one γ per agent");
    if opts.trace {
        attack.record();
    }
    let alpha = (0..n)
        .map(|i| {
            sys.epsilon.clone() - S::from_i64(2 * sys.graph.degree(i) as i64) * sys.holds[i].clone()
        })
        .reduce(|a, b| a.min_of(b))
        .expect("n ≥ 1");
    let mut e = Engine {
        sys,
        opts,
        times,
        attack,
        agents: Vec::with_capacity(n),
        pending: vec![None; n],
        queue: EventQueue::new(KINDS * n, K_ATTEMPT * n..(K_ATTEMPT + 1) * n),
        inside: 0,
        moving: 0,
        frozen: false,
        v: S::zero(),
        p: S::zero(),
        q: 0,
        vt: S::zero(),
        v0: S::zero(),
        g: S::zero(),
        g_on: 0,
        gt: S::zero(),
        alpha,
        changes_since_recompute: 0,
        dirty: false,
        recompute_every: 4 * sys.graph.edges().len() as u64 + 64,
        tol_state: S::tolerance(tolerance::STATE_ABS),
        tol_lyap: S::zero(),
        tol_time: S::tolerance(tolerance::TIME_ABS),
        record: Record::new(opts.max_violations_per_claim),
        attempts: vec![0; n],
        successes: vec![0; n],
        windows: opts
            .record_windows
            .then(|| Windows::new(sys.gammas.clone())),
        trace: opts.trace.then(|| Trace {
            states: Vec::new(),
            attacks: Vec::new(),
        }),
        t_c: None,
        t_settle: None,
        events: 0,
    };
    e.init();
    e.run();
    e.finish()
}

impl<S: Scalar, A: AttemptTimes<S>> Engine<'_, S, A> {
    fn eps(&self) -> &S {
        &self.sys.epsilon
    }

    fn init(&mut self) {
        let n = self.sys.graph.n();
        let zero = S::zero();
        for i in 0..n {
            let ave = self.ave_from_x(i, &zero);
            self.agents.push(Agent {
                x: self.sys.x0[i].clone(),
                xt: zero.clone(),
                u: 0,
                ave,
                ave_t: zero.clone(),
                m: 0,
                inside: false,
                slot: 0,
                prev: None,
                next_window: 0,
                cross: None,
                pi: None,
                g_on: false,
                phi_acc: false,
                last_sign_violation: None,
            });
        }
        for i in 0..n {
            self.refresh_status(i, &zero);
            if let Some(t0) = self.times.attempt(i, 0) {
                self.pending[i] = Some(t0.clone());
                self.push(t0, K_ATTEMPT, i);
            }
            if self.windows.is_some() {
                self.push(S::zero(), K_WINDOW, i);
            }
            if let Some(tr) = &mut self.trace {
                tr.states
                    .push((zero.clone(), i as u32, self.sys.x0[i].clone(), 0));
            }
        }
        self.recompute_lyapunov(&zero);
        self.v0 = self.v.clone();
        self.tol_lyap = S::tolerance(tolerance::LYAPUNOV_REL) * (S::one() + self.v0.clone());
        self.end_of_instant(&zero);
    }

    #[inline]
    fn push(&mut self, t: S, kind: usize, agent: usize) {
        self.queue.set(kind * self.agents.len() + agent, t);
    }

    #[inline]
    fn cancel(&mut self, kind: usize, agent: usize) {
        self.queue.remove(kind * self.agents.len() + agent);
    }

    fn run(&mut self) {
        if self.t_settle.is_some() && !self.opts.continue_after_settle {
            return;
        }
        let n = self.agents.len();
        // The queue's head, carried from the end-of-instant test of one event to the next
        // (end_of_instant does not touch the queue).
        let mut head = self.queue.peek();
        while let Some((t, slot)) = head {
            if t > self.sys.horizon {
                break;
            }
            let (kind, i) = (slot / n, slot % n);
            // An attempt reschedules its own slot (tₖ₊₁ replaces tₖ at the top of the queue,
            // one sift instead of a pop and a push); every other event is popped.
            if kind != K_ATTEMPT {
                self.queue.pop();
            }
            // A crossing that was moved or cancelled by another event of this instant is
            // stale: skip its handler, but still fall through to the end-of-instant block
            // below, which may be due for the changes made earlier at this very instant.
            let mut stale = false;
            if kind == K_CROSS {
                match &self.agents[i].cross {
                    None => stale = true,
                    Some(c) if *c > t => {
                        let c = c.clone();
                        self.queue.set(slot, c);
                        stale = true;
                    }
                    _ => {}
                }
            }
            if !stale {
                self.events += 1;
                if !self.frozen {
                    match kind {
                        K_ATTEMPT => self.attempt(i, &t),
                        K_EXPIRY => self.expiry(i, &t),
                        K_GEND => self.g_end(i, &t),
                        K_CROSS => self.crossing(i, &t),
                        _ => self.window_start(i, &t),
                    }
                } else {
                    match kind {
                        K_ATTEMPT => self.attempt(i, &t),
                        K_WINDOW => self.window_start(i, &t),
                        _ => {}
                    }
                }
            }
            if kind == K_ATTEMPT && self.pending[i].is_none() {
                self.cancel(K_ATTEMPT, i);
            }
            head = self.queue.peek();
            let instant_over = head
                .as_ref()
                .map(|(next, _)| next.total_cmp(&t) != Ordering::Equal)
                .unwrap_or(true);
            if instant_over && !self.frozen && self.dirty {
                self.dirty = false;
                self.end_of_instant(&t);
                if self.t_settle.is_some() {
                    if !self.opts.continue_after_settle {
                        return;
                    }
                    self.frozen = true;
                }
            }
        }
    }

    // ---- dynamics -------------------------------------------------------------------------

    #[inline]
    fn x_at(&self, i: usize, t: &S) -> S {
        let a = &self.agents[i];
        match a.u {
            0 => a.x.clone(),
            1 => a.x.clone() + (t.clone() - a.xt.clone()),
            _ => a.x.clone() - (t.clone() - a.xt.clone()),
        }
    }

    #[inline]
    fn ave_at(&self, i: usize, t: &S) -> S {
        let a = &self.agents[i];
        if a.m == 0 {
            a.ave.clone()
        } else {
            a.ave.clone() + S::from_i64(a.m) * (t.clone() - a.ave_t.clone())
        }
    }

    /// aveⁱ from the states (O(dⁱ)); before `init` completes it reads x0.
    fn ave_from_x(&self, i: usize, t: &S) -> S {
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
    fn refresh_status(&mut self, i: usize, t: &S) {
        let ave = self.ave_at(i, t);
        let eps = self.eps().clone();
        let m = self.agents[i].m;
        let inside = if ave.abs() < eps {
            true
        } else if ave.total_cmp(&eps) == Ordering::Equal {
            m < 0
        } else if ave.total_cmp(&-eps.clone()) == Ordering::Equal {
            m > 0
        } else {
            false
        };
        let a = &mut self.agents[i];
        a.ave = ave.clone();
        a.ave_t = t.clone();
        if inside != a.inside {
            self.dirty = true;
            a.inside = inside;
            if inside {
                self.inside += 1;
            } else {
                self.inside -= 1;
            }
        }
        if m == 0 {
            self.agents[i].cross = None;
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
            self.agents[i].cross = None;
            return;
        };
        let dt = (target - ave) / S::from_i64(m);
        let tc = t.clone() + dt.max_of(S::zero());
        let slot = K_CROSS * self.agents.len() + i;
        let earlier = !matches!(self.queue.key(slot), Some(k) if tc >= *k);
        if earlier {
            self.queue.set(slot, tc.clone());
        }
        self.agents[i].cross = Some(tc);
    }

    fn crossing(&mut self, i: usize, t: &S) {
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

    /// Change uⁱ at t, updating the slopes of aveʲ for j ∈ Nᵢ ∪ {i} and the Lyapunov terms.
    fn set_u(&mut self, i: usize, new_u: i8, t: &S) {
        let old = self.agents[i].u;
        if old == new_u {
            return;
        }
        self.advance_integrals(t);
        self.dirty = true;
        let delta = (new_u - old) as i64;
        let d = self.sys.graph.degree(i) as i64;
        // Lyapunov: P = −Σ uʲ aveʲ, Q = uᵀLu.
        let ave_i = self.ave_at(i, t);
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
        let graph = &self.sys.graph;
        for k in 0..graph.degree(i) {
            let j = graph.neighbors(i)[k] as usize;
            self.check_piece(j, t);
            let ave = self.ave_at(j, t);
            let aj = &mut self.agents[j];
            aj.ave = ave;
            aj.ave_t = t.clone();
            aj.m += delta;
            self.refresh_status(j, t);
        }
        let ave = self.ave_at(i, t);
        {
            let a = &mut self.agents[i];
            a.ave = ave;
            a.ave_t = t.clone();
            a.m -= d * delta;
        }
        self.refresh_status(i, t);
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

    // ---- protocol and control law -----------------------------------------------------------

    fn attempt(&mut self, i: usize, t: &S) {
        let k = self.agents[i].slot;
        let jammed = {
            let ctx = AttemptContext {
                agent: i,
                slot: k,
                pending: &self.pending,
            };
            self.attack.jammed(t, &ctx)
        };
        let phi = !jammed;
        if !self.frozen {
            self.attempts[i] += 1;
            self.successes[i] += phi as u64;
        }
        if let Some(w) = &mut self.windows {
            let a = &mut self.agents[i];
            a.phi_acc |= phi;
            let gamma = self.sys.gammas[i];
            if (k + 1) % gamma == 0 {
                w.push_bit(i, a.phi_acc, phi);
                a.phi_acc = false;
            }
        }
        // Draw tₖ₊₁ now (the agent selects it at tₖ; a self-triggered agent from φₖ and aveⁱ(tₖ)).
        let ave = self.ave_at(i, t);
        let next = self.times.next_attempt(
            i,
            k + 1,
            &AttemptOutcome {
                time: t,
                success: phi,
                ave: &ave,
                degree: self.sys.graph.degree(i),
                epsilon: &self.sys.epsilon,
            },
        );
        self.pending[i] = next.clone();
        self.agents[i].slot = k + 1;
        if let Some(tn) = &next {
            self.push(tn.clone(), K_ATTEMPT, i);
        }
        if self.frozen {
            return;
        }
        let hold = self.sys.holds[i].clone();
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
                let until = tp.clone() + hold.clone();
                if *t < until {
                    (*utp, until)
                } else {
                    (0, t.clone() + hold.clone())
                }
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
            self.push(t_tilde, K_EXPIRY, i);
        } else {
            self.cancel(K_EXPIRY, i);
        }
        if !fast {
            self.sync_g_end(i);
        }
    }

    /// gⁱ ends at πⁱ + Tⁱ. Under the hypotheses a hold expiry is scheduled at exactly that time
    /// and ends gⁱ too; only otherwise is a separate event needed.
    fn sync_g_end(&mut self, i: usize) {
        let n = self.agents.len();
        let a = &self.agents[i];
        match (&a.pi, a.g_on) {
            (Some(pi), true) => {
                let end = pi.clone() + self.sys.holds[i].clone();
                let by_expiry = matches!(self.queue.key(K_EXPIRY * n + i), Some(k) if *k == end);
                if by_expiry {
                    self.cancel(K_GEND, i);
                } else {
                    self.push(end, K_GEND, i);
                }
            }
            _ => self.cancel(K_GEND, i),
        }
    }

    fn expiry(&mut self, i: usize, t: &S) {
        self.check_piece(i, t);
        self.lemma1_check(i, 0, t, "hold expiry");
        let a = &self.agents[i];
        if a.g_on && matches!(&a.pi, Some(pi) if pi.clone() + self.sys.holds[i].clone() == *t) {
            self.g_end(i, t);
        }
        self.set_u(i, 0, t);
        self.sync_g_end(i);
    }

    // ---- monitors ----------------------------------------------------------------------------

    /// A successful attempt with |aveⁱ| ≥ ε: πⁱ = t, gⁱ = 1 on [t, t + Tⁱ).
    fn k_attempt(&mut self, i: usize, t: &S) {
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

    fn g_end(&mut self, i: usize, t: &S) {
        self.advance_integrals(t);
        self.dirty = true;
        let a = &mut self.agents[i];
        if a.g_on {
            a.g_on = false;
            self.g_on -= 1;
        }
    }

    fn lemma1_check(&mut self, i: usize, new_u: i8, t: &S, cause: &str) {
        let a = &self.agents[i];
        if new_u == a.u || (new_u != 0 && new_u != -a.u) {
            return;
        }
        if let Some(pi) = &a.pi {
            let until = pi.clone() + self.sys.holds[i].clone();
            if *t < until.clone() - self.tol_time.clone() {
                let (old, pi_f, until_f) = (a.u, pi.to_f64(), until.to_f64());
                self.record.push(Claim::Lemma1, t.clone(), Some(i), || {
                    format!(
                        "u changes from {old} to {new_u} ({cause}) at t = {} < π + T = {until_f} \
                         (π = {pi_f})",
                        t.to_f64()
                    )
                });
            }
        }
    }

    /// Sign consistency at an end of a linear piece of agent i.
    fn check_piece(&mut self, i: usize, t: &S) {
        let a = &self.agents[i];
        if a.u == 0 {
            return;
        }
        let Some(pi) = a.pi.clone() else {
            return;
        };
        let u = a.u;
        let ave = self.ave_at(i, t);
        let ua = if u > 0 { ave.clone() } else { -ave.clone() };
        let d = self.sys.graph.degree(i) as i64;
        let bound = self.eps().clone() - S::from_i64(2 * d) * (t.clone() - pi.clone());
        let ok = ua >= bound.clone() - self.tol_state.clone()
            && !(ua < -self.tol_state.clone() || (S::EXACT && ua.is_zero_value()));
        if ok {
            return;
        }
        // One report per agent and instant (a piece end is seen from both sides).
        if let Some(last) = &self.agents[i].last_sign_violation {
            if last.total_cmp(t) == Ordering::Equal {
                return;
            }
        }
        self.agents[i].last_sign_violation = Some(t.clone());
        if ua < bound.clone() - self.tol_state.clone() {
            let (ave_f, bound_f) = (ave.to_f64(), bound.to_f64());
            self.record
                .push(Claim::SignConsistency, t.clone(), Some(i), || {
                    format!(
                    "u = {u}, ave = {ave_f} but |ave| >= ε − 2d(t − π) = {bound_f} with the sign \
                     of u is required (π = {})",
                    pi.to_f64()
                )
                });
        } else if ua < -self.tol_state.clone() || (S::EXACT && ua.is_zero_value()) {
            let ave_f = ave.to_f64();
            self.record
                .push(Claim::SignConsistency, t.clone(), Some(i), || {
                    format!("u = {u} but ave = {ave_f}: agent moves away from its neighbours")
                });
        }
    }

    fn advance_integrals(&mut self, t: &S) {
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

    fn recompute_lyapunov(&mut self, t: &S) {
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

    fn check_integrals(&mut self, t: &S) {
        let rhs = self.v0.clone() - self.alpha.clone() * self.g.clone();
        if self.v > rhs.clone() + self.tol_lyap.clone() {
            let (v, r, g) = (self.v.to_f64(), rhs.to_f64(), self.g.to_f64());
            self.record.push(Claim::Lyapunov, t.clone(), None, || {
                format!("V = {v} > V(0) − αG = {r} (G = {g})")
            });
        }
        if self.alpha > S::zero() {
            let bound = self.v0.clone() / self.alpha.clone();
            if self.g > bound.clone() + self.tol_lyap.clone() {
                let (g, b) = (self.g.to_f64(), bound.to_f64());
                self.record.push(Claim::ActiveTime, t.clone(), None, || {
                    format!("∫Σg = {g} > V(0)/α = {b}")
                });
            }
        }
    }

    fn check_consensus_from_x(&mut self, t: &S, what: &str) {
        let eps = self.eps().clone();
        for i in 0..self.agents.len() {
            let ave = self.ave_from_x(i, t);
            if ave.abs() > eps.clone() + self.tol_state.clone() {
                let a = ave.to_f64();
                self.record.push(Claim::Consensus, t.clone(), Some(i), || {
                    format!("at {what}: |ave| = {} > ε recomputed from x", a.abs())
                });
            }
        }
        if what == "settle" && self.agents.iter().any(|a| a.u != 0) {
            self.record.push(Claim::Consensus, t.clone(), None, || {
                "settled with a nonzero input".to_string()
            });
        }
    }

    fn end_of_instant(&mut self, t: &S) {
        self.advance_integrals(t);
        self.check_integrals(t);
        let n = self.agents.len();
        if self.inside == n {
            if self.t_c.is_none() {
                self.t_c = Some(t.clone());
                self.check_consensus_from_x(t, "t_C");
            }
            if self.moving == 0 && self.t_settle.is_none() {
                self.t_settle = Some(t.clone());
                self.check_consensus_from_x(t, "settle");
            }
        }
    }

    fn window_start(&mut self, i: usize, t: &S) {
        let w = self.agents[i].next_window;
        self.agents[i].next_window = w + 1;
        let b = self.attack.budget(t);
        if let Some(win) = &mut self.windows {
            win.push_budget(i, b);
        }
        let next = S::from_i64(((w + 1) * self.sys.gammas[i]) as i64) * self.sys.deltas[i].clone();
        self.push(next, K_WINDOW, i);
    }

    fn finish(mut self) -> Outcome<S> {
        let end = self
            .t_settle
            .clone()
            .unwrap_or_else(|| self.sys.horizon.clone());
        let state_end = if self.frozen || self.t_settle.is_some() {
            end.clone()
        } else {
            self.sys.horizon.clone()
        };
        if self.t_settle.is_none() {
            self.advance_integrals(&state_end);
            self.check_integrals(&state_end);
            for i in 0..self.agents.len() {
                self.check_piece(i, &state_end);
            }
        } else {
            // After settling x is constant, but gⁱ = 1[t − πⁱ < Tⁱ] may still be on (only
            // outside KeyLemma's hypothesis Tⁱ < Δⁱ): add the rest of it to ∫Σg and check
            // eq:integral-ineq once more, since V + αG only grows from here.
            self.advance_integrals(&state_end);
            let mut rest = S::zero();
            for i in 0..self.agents.len() {
                let a = &self.agents[i];
                if let (true, Some(pi)) = (a.g_on, &a.pi) {
                    let left = pi.clone() + self.sys.holds[i].clone() - state_end.clone();
                    if left > S::zero() {
                        rest = rest + left;
                    }
                }
            }
            if rest > S::zero() {
                self.g = self.g.clone() + rest;
                self.check_integrals(&state_end);
            }
        }
        // An explicit schedule is checked against Assumption 1 up to the horizon even when the
        // state settled earlier (it is a property of the attack, and cheap to finish); lazily
        // generated attacks only as far as the run went.
        let attack_end = if self.opts.continue_after_settle || self.attack.kind() == "schedule" {
            self.sys.horizon.clone()
        } else {
            state_end.clone()
        };
        self.attack.finish(&attack_end);
        for v in self.attack.take_violations() {
            if v.time > attack_end {
                continue;
            }
            let (b, k) = (v.budget.to_f64(), v.interval);
            self.record.push(Claim::Assumption1, v.time, None, || {
                format!("budget b = {b} < 0 at the end of attack interval {}", k + 1)
            });
        }
        let final_x: Vec<S> = (0..self.agents.len())
            .map(|i| self.x_at(i, &state_end))
            .collect();
        if let Some(tr) = &mut self.trace {
            for (i, x) in final_x.iter().enumerate() {
                tr.states
                    .push((state_end.clone(), i as u32, x.clone(), self.agents[i].u));
            }
            tr.attacks = self.attack.intervals(&attack_end, 2_000_000);
        }
        let windows = self.windows.take().map(|mut w| {
            w.truncate_to_complete();
            w
        });
        Outcome {
            t_consensus: self.t_c,
            t_settle: self.t_settle,
            end_time: state_end,
            attempts: self.attempts,
            successes: self.successes,
            record: self.record,
            windows,
            trace: self.trace,
            final_x,
            v0: self.v0,
            active_time: self.g,
            alpha: self.alpha,
            events: self.events,
        }
    }
}
