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
//! Two shortcuts leave every output as the time-ordered loop gives it (compared on every attack
//! kind by the tests of `frozen`): jammed attempts of an agent with uⁱ = 0 are taken ahead of
//! the queue when the attack's answers depend on t alone (`control::skip_jammed`; a lazily
//! generated attack's intervals are then held and answered by the engine, `live`), and after
//! settling the frozen phase runs agent by agent (`frozen`).
//!
//! The consensus status is right-continuous: agent i is *inside* at t when |aveⁱ| < ε on
//! (t, t + δ). t_C is the first instant after whose events every agent is inside (0 included),
//! which is exactly inf{t : x(t) ∈ D_ε} (subsec:Deterministic-Attacks). The run *settles* at the
//! first instant with every agent inside and every uⁱ = 0: an absorbing state.
mod control;
#[cfg(test)]
mod differential;
mod dynamics;
mod frozen;
mod live;
mod slots;

use super::monitor::{Monitors, Record};
use super::queue::{EventQueue, Part, Queue};
use super::trace::Trace;
use super::window::Windows;
use crate::attack::{Attack, FrozenAnswers, JamForm};
use crate::exact::Scalar;
use crate::graph::Graph;
use crate::protocol::AttemptTimes;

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

/// The kinds of event, in their same-time order: the queue slot of (kind, agent i) is
/// kind·n + i, so same-time events run by kind, then by agent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum EventKind {
    /// A Δ̂ⁱ-window starts (the budget is recorded).
    Window = 0,
    /// The hold of ûₖ expires at t̃ₖ (eq:ttilde-def).
    Expiry = 1,
    /// gⁱ ends at πⁱ + Tⁱ.
    GEnd = 2,
    /// Agent i attempts to communicate.
    Attempt = 3,
    /// aveⁱ crosses ±ε.
    Cross = 4,
}

impl EventKind {
    const ALL: [EventKind; 5] = [
        EventKind::Window,
        EventKind::Expiry,
        EventKind::GEnd,
        EventKind::Attempt,
        EventKind::Cross,
    ];

    /// The queue slot of this kind for agent i of n.
    #[inline]
    fn slot(self, n: usize, i: usize) -> usize {
        self as usize * n + i
    }

    /// Where this kind's slots lie against the queue's hot range, the attempts' (the slots
    /// are numbered kind by kind, and `simulate_with` gives the queue the attempts' range).
    #[inline(always)]
    fn part(self) -> Part {
        match self {
            EventKind::Window | EventKind::Expiry | EventKind::GEnd => Part::Below,
            EventKind::Attempt => Part::Hot,
            EventKind::Cross => Part::Above,
        }
    }
}

/// One agent's state, two 64-byte lines (for `f64`; 128 bytes in all: the three optional
/// times are a value and a flag among the small fields, not an `Option` of 16 bytes each,
/// which made 192). The first line is the protocol's, which only the agent's own events read:
/// its counters, (tₖ, ũₖ), Tⁱ and window. The second is the dynamics': everything a change
/// of a neighbour's input reads and writes (`set_u`: aveⁱ and its slope mⁱ, the inside
/// status, the next crossing, and uⁱ with πⁱ for the sign-consistency monitor), so that on
/// large graphs a neighbour costs one cache line, not two ([`Agent::dynamics_line`]). An
/// attempt reads uⁱ there too (does it keep its input?), so it reads both lines of its own
/// record, which the engine requests whole.
#[derive(Debug, Clone)]
#[repr(C, align(64))]
struct Agent<S> {
    // protocol (the agent's own events)
    slot: u64,
    attempts: u64,
    successes: u64,
    /// Attempts left in the current Δ̂ⁱ-window (γⁱ at its start).
    window_left: u64,
    next_window: u64,
    /// The last attempt's (tₖ, ũₖ), when `has_prev` ([`Agent::prev`]).
    prev_t: S,
    /// Tⁱ.
    hold: S,
    prev_u: i8,
    phi_acc: bool,
    g_on: bool,
    has_prev: bool,
    // dynamics (also a neighbour's input change)
    m: i64,
    ave: S,
    ave_t: S,
    /// The true next crossing of ±ε, when `has_cross` (the queue may hold an earlier, stale
    /// time: a crossing that moves later is not re-sifted, it is re-queued when the stale time
    /// pops).
    cross_t: S,
    /// πⁱ, the last input change, when `has_pi` (read by the monitors).
    pi_t: S,
    x: S,
    xt: S,
    u: i8,
    inside: bool,
    has_cross: bool,
    has_pi: bool,
    /// dⁱ, the graph's (a simple graph's degree is below n ≤ 2³², the `u32` neighbour
    /// indices): read by the sign-consistency monitor at every end of a neighbour's piece and
    /// by `set_u`, here in the line they read anyway rather than in the graph's row index
    /// (two bounds-checked loads per neighbour, and a line of the index that is not the
    /// agent's own unless the neighbour's entry shares it, as on a ring).
    degree: u32,
}

impl<S> Agent<S> {
    /// The last attempt's (tₖ, ũₖ) (eq:uhat-def), if any.
    #[inline(always)]
    fn prev(&self) -> Option<(&S, i8)> {
        self.has_prev.then_some((&self.prev_t, self.prev_u))
    }

    #[inline(always)]
    fn set_prev(&mut self, t: S, u: i8) {
        (self.prev_t, self.prev_u, self.has_prev) = (t, u, true);
    }

    /// The true next crossing of ±ε, if one is due.
    #[inline(always)]
    fn cross(&self) -> Option<&S> {
        self.has_cross.then_some(&self.cross_t)
    }

    #[inline(always)]
    fn set_cross(&mut self, c: Option<S>) {
        self.has_cross = c.is_some();
        if let Some(t) = c {
            self.cross_t = t;
        }
    }

    /// πⁱ, if uⁱ has changed.
    #[inline(always)]
    fn pi(&self) -> Option<&S> {
        self.has_pi.then_some(&self.pi_t)
    }

    #[inline(always)]
    fn set_pi(&mut self, t: S) {
        (self.pi_t, self.has_pi) = (t, true);
    }

    /// The start of the dynamics' line: what a prefetch of a neighbour's state requests.
    #[inline(always)]
    fn dynamics_line(&self) -> &i64 {
        &self.m
    }
}

struct Engine<'a, S: Scalar, A, Q> {
    sys: &'a System<S>,
    opts: &'a RunOptions,
    times: A,
    attack: &'a mut dyn Attack<S>,
    agents: Vec<Agent<S>>,
    pending: Vec<Option<S>>,
    /// The event queue: [`EventQueue`], or its small layout alone (`simulate_with`).
    queue: Q,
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
    monitors: Monitors<S>,
    windows: Option<Windows<S>>,
    trace: Option<Trace<S>>,
    t_c: Option<S>,
    t_settle: Option<S>,
    events: u64,
    /// May the frozen phase run agent by agent (`frozen`)? Only the tests that compare it with
    /// the in-order loop turn it off.
    frozen_by_agent: bool,
    /// Are jammed attempts with uⁱ = 0 taken ahead of the queue (`control::skip_jammed`)?
    skip_jammed: bool,
    /// [`Attack::jam_form`]: the attacker's `jammed` as data, answered by the engine.
    queue_form: Option<JamForm<S>>,
    /// The closed form of the answers taken ahead ([`crate::attack::PureAnswers::jam_form`]
    /// of [`FrozenAnswers::Pure`]), when `skip_jammed`.
    ahead_form: Option<JamForm<S>>,
    /// Are they also taken ahead right after a hold expiry (`control::expiry`: where the
    /// queue reschedules a slot other than its head cheaply)?
    skip_after_expiry: bool,
    /// Does the attack want the jammed times of those attempts ([`Attack::blocked_ahead`])?
    blocked_ahead: bool,
    /// The times of each agent's last attempts taken ahead, `skip_cap` per agent.
    skipped: Vec<S>,
    /// How many of them.
    skipped_len: Vec<u8>,
    /// The most attempts one agent takes ahead at once ([`skip_cap`]).
    skip_cap: usize,
    /// The cold head whose state is being requested and the stage reached
    /// ([`Engine::prefetch_cold_head`]; a hint's bookkeeping, read by no value).
    cold_prefetch: std::cell::Cell<(usize, u8)>,
    /// A lazily generated attack's intervals, answered by the engine (with `skip_jammed`).
    live: Option<live::LiveSteps<S>>,
    /// May the aware attack's slots be played slot by slot (`slots`): quiet ones before
    /// settling, and every one after?
    by_slot: bool,
    /// The first slot `slots::play_quiet_slots` may try next.
    quiet_from: u64,
    /// Does the attack fix each slot's answers at the slot's first attempt
    /// ([`FrozenAnswers::Slots`])? Then the queue's attempts ask it once per slot
    /// (`control::jammed_by_slot`).
    slot_answers: bool,
    /// [`Attack::wants_blocked`]: the jammed attempts the engine answers go to the attack.
    blocked_to_attack: bool,
    /// The slot the queue's attempts last asked the attack about and its interval [a, e]
    /// (`SlotAnswers::jammed_interval`); none after the slot-by-slot path has asked it.
    entered: Option<(u64, Option<(S, S)>)>,
    /// The slot-by-slot phases' buffer of jammed times.
    slot_blocked: slots::Blocked<S>,
}

/// Sign consistency at an end of a linear piece of agent i (record `a`, aveⁱ(t) = `ave`):
/// [`Engine::check_piece_at`], with the monitors borrowed apart from the agents.
#[inline(always)]
fn check_piece_of<S: Scalar>(
    monitors: &mut Monitors<S>,
    sys: &System<S>,
    a: &Agent<S>,
    i: usize,
    ave: &S,
    t: &S,
) {
    let (u, Some(pi)) = (a.u, a.pi()) else {
        return;
    };
    if u == 0 {
        return;
    }
    monitors.sign_consistency(i, u, ave, pi, a.degree as usize, &sys.epsilon, t);
}

/// The most jammed attempts one agent takes ahead of the queue at once ([`skip_cap`]), on
/// systems of up to [`SKIP_SMALL_UP_TO`] agents: with the attack jamming a fraction p of the
/// attempts independently, a run of jammed attempts reaches the cap with probability p^cap,
/// and its next attempt then goes through the queue (p = 0.8: 0.17 at 8, 0.0008 at 32).
const SKIP_CAP_SMALL: usize = 32;
/// [`SKIP_CAP_SMALL`] on larger systems, where the kept times are 64 bytes per agent in f64.
const SKIP_CAP_LARGE: usize = 8;
/// The most agents for which the kept times take [`SKIP_CAP_SMALL`] slots each (1 MiB in f64).
const SKIP_SMALL_UP_TO: usize = 4096;

/// How many jammed attempts each of n agents takes ahead of the queue at once.
fn skip_cap(n: usize) -> usize {
    if n <= SKIP_SMALL_UP_TO {
        SKIP_CAP_SMALL
    } else {
        SKIP_CAP_LARGE
    }
}

/// How many events ahead the engine requests an attempt's agent state on large systems
/// (`Engine::prefetch_next`): about a memory latency's worth of events.
const PREFETCH_AHEAD: usize = 8;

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
    simulate_with(sys, times, attack, opts, true)
}

/// [`simulate`], with the shortcuts (the agent-by-agent frozen phase, jammed attempts taken
/// ahead of the queue) allowed or not: `fast = false` is the plain time-ordered loop.
fn simulate_with<S: Scalar, A: AttemptTimes<S>>(
    sys: &System<S>,
    times: A,
    attack: &mut dyn Attack<S>,
    opts: &RunOptions,
    fast: bool,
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
    // Jammed attempts may be taken ahead when the answers are functions of t alone, nobody
    // records the blocked attempts in time order, each agent's times come from its own stream
    // without the outcome, and no φ̂ bit after settling would be kept without being wanted.
    let skip_jammed = fast
        && times.streams_per_agent()
        && !times.uses_outcome()
        && !times.holds_until_next_attempt()
        // (jammed times taken ahead are handed over at once: only where nothing after the
        // settling instant is dropped from the counts)
        && (!attack.wants_blocked() || (attack.takes_blocked_runs() && opts.continue_after_settle))
        && matches!(
            attack.frozen_answers(),
            FrozenAnswers::Pure(_) | FrozenAnswers::Steps(_)
        )
        && (!opts.record_windows || opts.continue_after_settle);
    let blocked_ahead = skip_jammed && attack.wants_blocked();
    // The slots of an attack that decides at each slot's first attempt may be played slot by
    // slot (quiet ones before settling, every one after), when the times come from per-agent
    // streams that ignore the outcome and the queue takes every attempt back at O(n) (not the
    // large queue's calendar: leaving a stretch of slots reschedules every agent).
    let by_slot = fast
        && times.streams_per_agent()
        && !times.uses_outcome()
        && !times.holds_until_next_attempt()
        && matches!(attack.frozen_answers(), FrozenAnswers::Slots(_));
    let live = match attack.frozen_answers() {
        FrozenAnswers::Steps(src) if skip_jammed => {
            Some(live::LiveSteps::new(src.bucket().clone()))
        }
        _ => None,
    };
    // (the plain loop asks the attacker itself: the tests compare the two; an attacker that
    // wants the jammed times is asked too, should a recording wrapper pass a form on)
    let queue_form = if fast && !attack.wants_blocked() {
        attack.jam_form()
    } else {
        None
    };
    let ahead_form = match attack.frozen_answers() {
        FrozenAnswers::Pure(p) if skip_jammed => p.jam_form(),
        _ => None,
    };
    // (the plain loop asks the attacker at every attempt)
    let slot_answers = fast && matches!(attack.frozen_answers(), FrozenAnswers::Slots(_));
    let queue = EventQueue::new(
        EventKind::ALL.len() * n,
        EventKind::Attempt.slot(n, 0)..EventKind::Attempt.slot(n, n),
    );
    let setup = Setup {
        sys,
        opts,
        times,
        attack,
        fast,
        alpha,
        skip_jammed,
        blocked_ahead,
        by_slot,
        live,
        queue_form,
        ahead_form,
        slot_answers,
    };
    // The small queue is the engine's own type (its operations ask no layout); the others go
    // through the enum.
    match queue {
        EventQueue::Split(q) => run_on(setup, q),
        q => run_on(setup, q),
    }
}

/// What `simulate_with` decided before building the engine.
struct Setup<'a, S: Scalar, A> {
    sys: &'a System<S>,
    opts: &'a RunOptions,
    times: A,
    attack: &'a mut dyn Attack<S>,
    fast: bool,
    alpha: S,
    skip_jammed: bool,
    blocked_ahead: bool,
    by_slot: bool,
    live: Option<live::LiveSteps<S>>,
    queue_form: Option<JamForm<S>>,
    ahead_form: Option<JamForm<S>>,
    slot_answers: bool,
}

/// Build the engine on `queue` and run it.
fn run_on<S: Scalar, A: AttemptTimes<S>, Q: Queue<S>>(
    setup: Setup<'_, S, A>,
    queue: Q,
) -> Outcome<S> {
    let (sys, opts, skip_jammed) = (setup.sys, setup.opts, setup.skip_jammed);
    let n = sys.graph.n();
    let mut e = Engine {
        sys,
        opts,
        times: setup.times,
        attack: setup.attack,
        agents: Vec::with_capacity(n),
        pending: vec![None; n],
        queue,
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
        alpha: setup.alpha,
        changes_since_recompute: 0,
        dirty: false,
        recompute_every: 4 * sys.graph.edges().len() as u64 + 64,
        monitors: Monitors::new(n, opts.max_violations_per_claim),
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
        frozen_by_agent: setup.fast,
        skip_jammed,
        skip_after_expiry: false,
        queue_form: setup.queue_form,
        ahead_form: setup.ahead_form,
        blocked_ahead: setup.blocked_ahead,
        skipped: if skip_jammed {
            vec![S::zero(); n * skip_cap(n)]
        } else {
            Vec::new()
        },
        skipped_len: vec![0; if skip_jammed { n } else { 0 }],
        skip_cap: skip_cap(n),
        cold_prefetch: std::cell::Cell::new((usize::MAX, 0)),
        live: setup.live,
        by_slot: setup.by_slot,
        quiet_from: 0,
        slot_blocked: slots::Blocked::default(),
        slot_answers: setup.slot_answers,
        entered: None,
        blocked_to_attack: false,
    };
    e.blocked_to_attack = e.attack.wants_blocked();
    e.by_slot &= e.queue.reschedules_cheaply();
    e.skip_after_expiry = e.skip_jammed && e.queue.reschedules_cheaply();
    e.init();
    e.run();
    e.finish()
}

impl<S: Scalar, A: AttemptTimes<S>, Q: Queue<S>> Engine<'_, S, A, Q> {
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
                prev_t: zero.clone(),
                prev_u: 0,
                has_prev: false,
                next_window: 0,
                cross_t: zero.clone(),
                has_cross: false,
                pi_t: zero.clone(),
                has_pi: false,
                g_on: false,
                phi_acc: false,
                window_left: self.sys.gammas[i],
                attempts: 0,
                successes: 0,
                hold: self.sys.holds[i].clone(),
                degree: u32::try_from(self.sys.graph.degree(i)).unwrap_or(u32::MAX),
            });
        }
        for i in 0..n {
            self.refresh_status(i, &zero);
            if let Some(t0) = self.times.attempt(i, 0) {
                self.pending[i] = Some(t0.clone());
                self.push(t0, EventKind::Attempt, i);
            }
            if self.windows.is_some() {
                self.push(S::zero(), EventKind::Window, i);
            }
            if let Some(tr) = &mut self.trace {
                tr.states
                    .push((zero.clone(), i as u32, self.sys.x0[i].clone(), 0));
            }
        }
        self.recompute_lyapunov(&zero);
        self.v0 = self.v.clone();
        self.monitors.fix_integrals(&self.v0, &self.alpha);
        self.end_of_instant(&zero);
    }

    #[inline(always)]
    fn push(&mut self, t: S, kind: EventKind, agent: usize) {
        let slot = kind.slot(self.agents.len(), agent);
        self.queue.set_in(kind.part(), slot, t);
    }

    #[inline(always)]
    fn cancel(&mut self, kind: EventKind, agent: usize) {
        let slot = kind.slot(self.agents.len(), agent);
        self.queue.remove_in(kind.part(), slot);
    }

    /// When the event of this kind of agent i is queued, if it is.
    #[inline(always)]
    fn queued(&self, kind: EventKind, agent: usize) -> Option<&S> {
        let slot = kind.slot(self.agents.len(), agent);
        self.queue.key_in(kind.part(), slot)
    }

    /// On a large queue (from `queue::PREFETCH_FROM` attempt slots), request the state of the
    /// agent whose attempt most likely comes right after the head's event
    /// ([`crate::prefetch`]; no effect on any value).
    ///
    /// The calendar's day is sorted, so the attempt [`PREFETCH_AHEAD`] events from now is
    /// known: requested that far ahead, several agents' state is in flight at once. (The first
    /// ones of a day are requested late; the head's successor is requested too.)
    ///
    /// A success changes the neighbours' slopes (`set_u`), so their records' dynamics lines
    /// are requested too, in three stages: the row index [`PREFETCH_AHEAD`]·3 events ahead,
    /// the row ·2, the neighbours' lines and their crossings' positions in the cold queue at
    /// [`PREFETCH_AHEAD`] (each stage reads what the one before requested), and at
    /// [`PREFETCH_AHEAD`]/2 the cold queue's entries those positions point to (the times
    /// `refresh_status_at` compares with, and the attempt's own hold expiry and end of gⁱ).
    /// The cold queue's head event is requested too ([`Self::prefetch_cold_head`]).
    #[inline(always)]
    fn prefetch_next(&self, attempts: &std::ops::Range<usize>) {
        let agent = |d: usize| {
            self.queue
                .hot_ahead(d)
                .filter(|slot| *slot >= attempts.start && *slot < attempts.end)
                .map(|slot| slot - attempts.start)
        };
        let graph = &self.sys.graph;
        if let Some(j) = agent(1) {
            self.prefetch_agent(j);
        }
        if let Some(j) = agent(PREFETCH_AHEAD) {
            self.prefetch_agent(j);
            self.prefetch_cold_slots(j);
            self.prefetch_neighbours(j);
        }
        if let Some(j) = agent(PREFETCH_AHEAD / 2) {
            // The queued times that the attempt compares with or moves: its own hold expiry
            // and end of gⁱ, and its neighbours' crossings, whose positions were requested at
            // PREFETCH_AHEAD.
            self.prefetch_cold_entries(j);
        }
        if let Some(j) = agent(2 * PREFETCH_AHEAD) {
            graph.prefetch_row(j);
        }
        if let Some(j) = agent(3 * PREFETCH_AHEAD) {
            graph.prefetch_offsets(j);
        }
        self.prefetch_cold_head();
    }

    /// Request the state the cold part's head event will read: a hold expiry, end of gⁱ or
    /// crossing of agent j reads j's record and Tʲ (Lemma 1's monitor), an expiry changes uʲ
    /// (`set_u`: its neighbours' dynamics lines and their crossings' queue positions). The cold
    /// queue tells only its head, a few events before it is due, so the requests are staged
    /// over the events while it stays the head, each stage reading only what the one before
    /// requested: j's record, Tʲ, its row index and its slots' positions; then its row; then
    /// its neighbours' lines and positions; then the entries those positions point to.
    #[inline(always)]
    fn prefetch_cold_head(&self) {
        // (the cold part holds no attempt slot)
        let Some(slot) = self.queue.cold_head() else {
            return;
        };
        let n = self.agents.len();
        if n == 0 {
            return;
        }
        let j = slot % n;
        let (last, stage) = self.cold_prefetch.get();
        let stage = if last == slot { stage } else { 0 };
        let graph = &self.sys.graph;
        match stage {
            0 => {
                if let Some(a) = self.agents.get(j) {
                    crate::prefetch::prefetch(a);
                }
                if let Some(h) = self.sys.holds.get(j) {
                    crate::prefetch::prefetch(h);
                }
                graph.prefetch_offsets(j);
                self.prefetch_cold_slots(j);
            }
            1 => graph.prefetch_row(j),
            2 => self.prefetch_neighbours(j),
            3 => self.prefetch_cold_entries(j),
            _ => {}
        }
        self.cold_prefetch.set((slot, stage.saturating_add(1)));
    }

    /// Request the cold part's position entries of agent j's hold expiry, end of gʲ and
    /// crossing (hints).
    #[inline(always)]
    fn prefetch_cold_slots(&self, j: usize) {
        let n = self.agents.len();
        for kind in [EventKind::Expiry, EventKind::GEnd, EventKind::Cross] {
            self.queue.prefetch_cold(kind.slot(n, j));
        }
    }

    /// Request what a change of uʲ reads of j's neighbours k (`set_u`): their records'
    /// dynamics lines ([`Agent::dynamics_line`]), the cold part's position entries of their
    /// crossings, and dᵏ (their row index entries), which the monitor at the end of k's piece
    /// reads (hints that read j's row).
    #[inline(always)]
    fn prefetch_neighbours(&self, j: usize) {
        let (n, graph) = (self.agents.len(), &self.sys.graph);
        for &k in graph.neighbors(j) {
            if let Some(a) = self.agents.get(k as usize) {
                crate::prefetch::prefetch(a.dynamics_line());
                self.queue
                    .prefetch_cold(EventKind::Cross.slot(n, k as usize));
                graph.prefetch_offsets(k as usize);
            }
        }
    }

    /// Request the cold part's entries of agent j's hold expiry, end of gʲ and crossing, and
    /// of its neighbours' crossings (hints that read the position entries and j's row).
    #[inline(always)]
    fn prefetch_cold_entries(&self, j: usize) {
        let n = self.agents.len();
        for kind in [EventKind::Expiry, EventKind::GEnd, EventKind::Cross] {
            self.queue.prefetch_cold_entry(kind.slot(n, j));
        }
        for &k in self.sys.graph.neighbors(j) {
            if (k as usize) < n {
                self.queue
                    .prefetch_cold_entry(EventKind::Cross.slot(n, k as usize));
            }
        }
    }

    /// Request what an attempt of agent j reads: its record, pending attempt, generator and
    /// Δʲ, and the times it took ahead.
    #[inline(always)]
    fn prefetch_agent(&self, j: usize) {
        crate::prefetch::prefetch(&self.agents[j]);
        crate::prefetch::prefetch(&self.pending[j]);
        self.times.prefetch(j);
        if let Some(kept) = self.skipped.get(j * self.skip_cap) {
            crate::prefetch::prefetch(kept);
            crate::prefetch::prefetch(&self.skipped_len[j]);
        }
    }

    fn run(&mut self) {
        if self.t_settle.is_some() && !self.opts.continue_after_settle {
            return;
        }
        let n = self.agents.len();
        let attempts = EventKind::Attempt.slot(n, 0)..EventKind::Attempt.slot(n, n);
        // The queue's head, carried from the end-of-instant test of one event to the next
        // (end_of_instant does not touch the queue).
        let prefetching = self.queue.prefetches();
        let mut head = self.queue.peek();
        while let Some((t, slot)) = head {
            if t > self.sys.horizon {
                break;
            }
            if prefetching {
                self.prefetch_next(&attempts);
            }
            if self.by_slot && self.moving == 0 && slot >= attempts.start && slot < attempts.end {
                let k = self.agents[slot - attempts.start].slot;
                if k >= self.quiet_from && self.play_quiet_slots(k) {
                    head = self.queue.peek();
                    continue;
                }
            }
            // An attempt reschedules its own slot (tₖ₊₁ replaces tₖ at the top of the queue,
            // one sift instead of a pop and a push); every other event is popped.
            let (kind, i) = if slot >= attempts.start && slot < attempts.end {
                (EventKind::Attempt, slot - attempts.start)
            } else {
                // (the head read by the last peek: nothing has changed the queue since)
                let kind = EventKind::ALL[slot / n];
                self.queue.pop_head(kind.part(), slot);
                (kind, slot % n)
            };
            // A crossing that was moved or cancelled by another event of this instant is
            // stale: skip its handler, but still fall through to the end-of-instant block
            // below, which may be due for the changes made earlier at this very instant.
            let mut stale = false;
            if kind == EventKind::Cross {
                match self.agents[i].cross() {
                    None => stale = true,
                    Some(c) if *c > t => {
                        let c = c.clone();
                        self.push(c, EventKind::Cross, i);
                        stale = true;
                    }
                    _ => {}
                }
            }
            if !stale {
                self.events += 1;
                // (frozen: only attempts and window starts are handled)
                match kind {
                    EventKind::Attempt => self.attempt(i, &t),
                    EventKind::Window => self.window_start(i, &t),
                    _ if self.frozen => {}
                    EventKind::Expiry => self.expiry(i, &t),
                    EventKind::GEnd => self.g_end(i, &t),
                    EventKind::Cross => self.crossing(i, &t),
                }
            }
            if kind == EventKind::Attempt && self.pending[i].is_none() {
                self.cancel(EventKind::Attempt, i);
            }
            head = self.queue.peek();
            let instant_over = head.as_ref().map(|(next, _)| *next != t).unwrap_or(true);
            if instant_over && !self.frozen && self.dirty {
                self.dirty = false;
                self.end_of_instant(&t);
                if self.t_settle.is_some() {
                    if self.skip_jammed {
                        self.uncount_skipped_after(&t);
                    }
                    if !self.opts.continue_after_settle {
                        return;
                    }
                    self.frozen = true;
                    self.run_frozen();
                    return;
                }
            }
        }
    }

    /// The events after settling, with the state frozen, in time order through the queue:
    /// attempts (the attack is still asked, φ̂ recorded, tₖ₊₁ drawn) and window starts, counted
    /// as [`Self::run`] counts them; hold expiries, ends of gⁱ and crossings still queued are
    /// popped and counted (a stale crossing is re-queued or dropped, as in `run`) but change
    /// nothing. (`frozen::run_frozen` takes the agent-by-agent path when it may.)
    ///
    /// With `until_slot = Some(k)`, stop before the first attempt of an agent's slot k or later
    /// and return true (`slots`: the phase then goes on slot by slot); false at the end.
    fn run_frozen_in_order(&mut self, until_slot: Option<u64>) -> bool {
        let n = self.agents.len();
        let attempts = EventKind::Attempt.slot(n, 0)..EventKind::Attempt.slot(n, n);
        let prefetching = self.queue.prefetches();
        while let Some((t, slot)) = self.queue.peek() {
            if t > self.sys.horizon {
                break;
            }
            if prefetching {
                self.prefetch_next(&attempts);
            }
            if slot >= attempts.start && slot < attempts.end {
                let i = slot - attempts.start;
                if until_slot.is_some_and(|k| self.agents[i].slot >= k) {
                    return true;
                }
                self.events += 1;
                self.frozen_attempt(i, &t);
                continue;
            }
            let (kind, i) = (EventKind::ALL[slot / n], slot % n);
            self.queue.pop_head(kind.part(), slot);
            match kind {
                EventKind::Cross => match self.agents[i].cross() {
                    None => {}
                    Some(c) if *c > t => {
                        let c = c.clone();
                        self.push(c, EventKind::Cross, i);
                    }
                    _ => self.events += 1,
                },
                EventKind::Window => {
                    self.events += 1;
                    self.window_start(i, &t);
                }
                _ => self.events += 1,
            }
        }
        false
    }

    fn lemma1_check(&mut self, i: usize, new_u: i8, t: &S, cause: &str) {
        let a = &self.agents[i];
        let hold = &self.sys.holds[i];
        self.monitors.lemma1(i, a.u, new_u, a.pi(), hold, t, cause);
    }

    /// Whether agent i is on a linear piece whose end the sign-consistency monitor checks
    /// (uⁱ ≠ 0 since a success with |aveⁱ| ≥ ε).
    #[inline(always)]
    fn piece_checked(&self, i: usize) -> bool {
        self.agents[i].u != 0 && self.agents[i].pi().is_some()
    }

    /// Sign consistency at an end of a linear piece of agent i.
    #[inline(always)]
    fn check_piece(&mut self, i: usize, t: &S) {
        if self.piece_checked(i) {
            let ave = self.ave_at(i, t);
            self.check_piece_at(i, &ave, t);
        }
    }

    /// [`Self::check_piece`] with aveⁱ(t) already known.
    #[inline(always)]
    fn check_piece_with(&mut self, i: usize, ave: &S, t: &S) {
        if self.piece_checked(i) {
            self.check_piece_at(i, ave, t);
        }
    }

    /// [`Self::check_piece`] with aveⁱ(t) already known, once a piece of agent i is known to
    /// end.
    #[inline]
    fn check_piece_at(&mut self, i: usize, ave: &S, t: &S) {
        check_piece_of(&mut self.monitors, self.sys, &self.agents[i], i, ave, t);
    }

    fn check_integrals(&mut self, t: &S) {
        self.monitors.integrals(&self.v, &self.g, t);
    }

    fn check_consensus_from_x(&mut self, t: &S, what: &str) {
        for i in 0..self.agents.len() {
            let ave = self.ave_from_x(i, t);
            self.monitors.consensus(i, &ave, &self.sys.epsilon, t, what);
        }
        if what == "settle" && self.agents.iter().any(|a| a.u != 0) {
            self.monitors.settled_with_nonzero_input(t);
        }
    }

    /// At the end of an instant at which something changed: the integrals brought to t and
    /// checked (eq:integral-ineq), and, once every agent is inside, t_C and t_settle.
    // Inlined into the event loop: the integrals' update and check are a few operations, and
    // the call's saved registers cost as much; the rare part is out of line.
    #[inline(always)]
    fn end_of_instant(&mut self, t: &S) {
        self.advance_integrals(t);
        self.check_integrals(t);
        if self.inside == self.agents.len() {
            self.all_inside(t);
        }
    }

    /// [`Self::end_of_instant`] with every agent inside: t_C, and t_settle once none moves.
    #[inline(never)]
    fn all_inside(&mut self, t: &S) {
        if self.t_c.is_none() {
            self.t_c = Some(t.clone());
            self.check_consensus_from_x(t, "t_C");
        }
        if self.moving == 0 && self.t_settle.is_none() {
            self.t_settle = Some(t.clone());
            self.check_consensus_from_x(t, "settle");
        }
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
                if let (true, Some(pi)) = (a.g_on, a.pi()) {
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
        let attack_end = if self.opts.continue_after_settle || self.attack.given_in_advance() {
            self.sys.horizon.clone()
        } else {
            state_end.clone()
        };
        self.attack.finish(&attack_end);
        for v in self.attack.take_violations() {
            if v.time > attack_end {
                continue;
            }
            self.monitors.assumption1(v.time, &v.budget, v.interval);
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
            attempts: self.agents.iter().map(|a| a.attempts).collect(),
            successes: self.agents.iter().map(|a| a.successes).collect(),
            record: self.monitors.into_record(),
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

#[cfg(test)]
mod layout_tests {
    use super::Agent;
    use std::mem::{offset_of, size_of};

    /// An agent's `f64` state is two cache lines: the protocol's first (the fields only the
    /// agent's own events read), then the dynamics' (every field a neighbour's input change
    /// reads or writes in `set_u`: `ave_at`, `check_piece_at`, `refresh_status_at`), which
    /// starts where `dynamics_line` points, the one line the engine requests per neighbour.
    #[test]
    fn agent_record_is_two_lines_with_what_a_neighbour_reads_in_the_second() {
        assert_eq!(size_of::<Agent<f64>>(), 128);
        assert_eq!(std::mem::align_of::<Agent<f64>>(), 64);
        let protocol = [
            offset_of!(Agent<f64>, slot),
            offset_of!(Agent<f64>, attempts),
            offset_of!(Agent<f64>, successes),
            offset_of!(Agent<f64>, window_left),
            offset_of!(Agent<f64>, next_window),
            offset_of!(Agent<f64>, prev_t),
            offset_of!(Agent<f64>, hold),
            offset_of!(Agent<f64>, prev_u),
            offset_of!(Agent<f64>, phi_acc),
            offset_of!(Agent<f64>, g_on),
            offset_of!(Agent<f64>, has_prev),
        ];
        assert!(protocol.iter().all(|&o| o < 64), "{protocol:?}");
        let dynamics = [
            (offset_of!(Agent<f64>, m), 8),
            (offset_of!(Agent<f64>, ave), 8),
            (offset_of!(Agent<f64>, ave_t), 8),
            (offset_of!(Agent<f64>, cross_t), 8),
            (offset_of!(Agent<f64>, pi_t), 8),
            (offset_of!(Agent<f64>, u), 1),
            (offset_of!(Agent<f64>, inside), 1),
            (offset_of!(Agent<f64>, has_cross), 1),
            (offset_of!(Agent<f64>, has_pi), 1),
            (offset_of!(Agent<f64>, degree), 4),
        ];
        assert!(
            dynamics.iter().all(|&(o, len)| o >= 64 && o + len <= 128),
            "{dynamics:?}"
        );
        let a = Agent::<f64> {
            slot: 0,
            attempts: 0,
            successes: 0,
            window_left: 0,
            next_window: 0,
            prev_t: 0.0,
            hold: 0.0,
            prev_u: 0,
            phi_acc: false,
            g_on: false,
            has_prev: false,
            m: 0,
            ave: 0.0,
            ave_t: 0.0,
            cross_t: 0.0,
            pi_t: 0.0,
            x: 0.0,
            xt: 0.0,
            u: 0,
            inside: false,
            has_cross: false,
            has_pi: false,
            degree: 0,
        };
        let start = std::ptr::from_ref(&a) as usize;
        assert_eq!(std::ptr::from_ref(a.dynamics_line()) as usize - start, 64);
    }
}

#[cfg(test)]
mod part_tests {
    use super::EventKind;
    use crate::sim::queue::{EventQueue, PREFETCH_FROM};

    /// Each kind's [`EventKind::part`] is where the queue the engine builds (its hot range the
    /// attempts' slots) finds that kind's slots: on the small queue and on the large one (the
    /// indexed heap keeps no range).
    #[test]
    fn each_kind_lies_where_the_queue_finds_it() {
        let mut ranged = 0;
        for n in [1, 2, 6, 12, 16, 17, PREFETCH_FROM] {
            let attempts = EventKind::Attempt.slot(n, 0)..EventKind::Attempt.slot(n, n);
            let q = EventQueue::<f64>::new(EventKind::ALL.len() * n, attempts);
            for kind in EventKind::ALL {
                for i in [0, n / 2, n - 1] {
                    if let Some(part) = q.part_of(kind.slot(n, i)) {
                        assert_eq!(part, kind.part(), "{kind:?} of agent {i} of {n}");
                        ranged += 1;
                    }
                }
            }
        }
        // (n = 1, 2, 6, 12, 16 on the small queue, 2¹⁶ on the large one; 17 on the heap)
        assert_eq!(ranged, 6 * 5 * 3);
    }
}
