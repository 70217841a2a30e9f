//! Jamming attackers and the budget of Assumption 1.
//!
//! An attack is a sequence of closed intervals 𝒜ₖ = [aₖ, aₖ + τₖ] (subsec:Jamming-Attacks);
//! an attempt at a time inside one of them fails (φ = 0, eq:phi-i-k-def). Every attacker exposes
//! its **budget** (a token bucket of capacity κ, refilled at rate ρ, drained at rate 1 while
//! jamming):
//!
//! ```text
//! b(t) = min_{τ≤t} [κ + ρ(t − τ) − |Ā(τ, t)|]      Assumption 1 ⇔ b(t) ≥ 0 for all t
//! ```
//!
//! | kind | paper | module |
//! |---|---|---|
//! | `none` | — | [`none`] |
//! | `schedule` (explicit intervals) | Assumption:deterministic_sync | [`schedule`] |
//! | `periodic` | eq:example_attacks | [`periodic`] |
//! | `random` (budget-clipped on/off) | fig:agent-states-deterministic-attack | [`random`] |
//! | `aware` (optionally aimed at `targets`) | eq:wiser-h-tau-1 | [`aware`] |
//! | `optimal` (the solved worst case of one window, one target) | Lemma:Positive-prob, tight | [`optimal`] |
//! | `clairvoyant` (negative control, outside the model) | — | [`clairvoyant`] |
//! | `pinpoint` (against the self-triggered baseline) | Remark on senejohnny_2015 | [`pinpoint`] |
//!
//! The engine asks [`Attack::jammed`] and [`Attack::budget`] with nondecreasing times, so
//! lazily generated attacks keep a cursor and never look back. After a run settles, an attacker
//! whose answers depend on the time alone may hand them over instead ([`FrozenAnswers`]: the
//! closed forms of `periodic` and `none`, the intervals of `random` and `schedule` as
//! [`Step`]s), and the engine then visits the remaining attempts agent by agent. Cost per query (audited for
//! the issue "Simulator at the hardware limit"; `tests/allocation.rs` shows none allocates per
//! attempt): `periodic`, `clairvoyant`, `none` O(1) by arithmetic; `schedule`, `random` a cursor
//! over the intervals (`lazy`), each interval passed once; `aware` one scan of the pending
//! attempts (or of the targets) per slot, i.e. O(1) per attempt since every agent attempts once
//! per slot; `pinpoint` O(1) (the current interval only); `optimal` a cursor over the cells,
//! each decided once. No query searches the intervals or the agents.
pub mod aware;
pub mod budget;
pub mod clairvoyant;
mod lazy;
pub mod none;
pub mod optimal;
pub mod periodic;
pub mod pinpoint;
pub mod random;
pub mod schedule;

pub use aware::Aware;
pub use budget::{first_budget_violation, Bucket, Step};
pub use clairvoyant::Clairvoyant;
pub use none::NoAttack;
pub use optimal::{JamTable, JamTableError, Optimal, TableShape};
pub use periodic::Periodic;
pub use pinpoint::Pinpoint;
pub use random::RandomOnOff;
pub use schedule::{Schedule, ScheduleError};

use crate::exact::rational_string;
use crate::exact::Scalar;
use crate::params::DurationBound;
use num_rational::BigRational;
use std::sync::Arc;

/// The recorded intervals [a, a + τ] with a ≤ `until`, at most `cap` of them (what
/// [`Attack::intervals`] returns for every attacker that records as it goes).
pub fn recorded_until<S: Scalar>(recorded: &[(S, S)], until: &S, cap: usize) -> Vec<(S, S)> {
    recorded
        .iter()
        .filter(|(a, _)| a <= until)
        .take(cap)
        .cloned()
        .collect()
}

/// [`recorded_until`] of `recorded`, in place: the same intervals in the same order, in the
/// same vector ([`Attack::take_intervals`]).
pub fn recorded_until_owned<S: Scalar>(
    mut recorded: Vec<(S, S)>,
    until: &S,
    cap: usize,
) -> Vec<(S, S)> {
    recorded.retain(|(a, _)| a <= until);
    recorded.truncate(cap);
    recorded
}

/// What the attacker may see when an attempt is made.
#[derive(Debug)]
pub struct AttemptContext<'a, S> {
    /// The attempting agent (0-based).
    pub agent: usize,
    /// Its slot k (the attempt lies in [kΔⁱ, (k+1)Δⁱ)).
    pub slot: u64,
    /// Every agent's pending (already drawn, not yet made) attempt time; the attempting agent's
    /// entry is the current attempt. `None` when an agent makes no more attempts.
    pub pending: &'a [Option<S>],
}

/// The budget went negative at the end of an attack interval (Assumption 1 broken).
#[derive(Debug, Clone, PartialEq)]
pub struct BudgetViolation<S> {
    /// The end of the interval, aₖ + τₖ.
    pub time: S,
    /// b(aₖ + τₖ) < 0.
    pub budget: S,
    /// k, 0-based.
    pub interval: u64,
}

/// How an attacker's answers may be asked once a run has settled (the engine's frozen phase,
/// `RunOptions::continue_after_settle`), where only the attempts, φ̂ and the window budgets
/// remain: when the answers depend on the query time alone, the engine visits the attempts
/// agent by agent instead of through its event queue.
pub enum FrozenAnswers<'a, S> {
    /// Ask [`Attack::jammed`] and [`Attack::budget`] in time order (the default; every attacker
    /// that sees the attempts or keeps order-dependent state).
    InOrder,
    /// "Jammed at t?" and b(t) are functions of t alone, asked in any order (closed forms).
    Pure(&'a dyn PureAnswers<S>),
    /// Lazily generated intervals, handed over in chunks of [`Step`]s.
    Steps(&'a mut dyn StepSource<S>),
    /// A slot's answers are fixed by its first attempt, which sees every agent's attempt of the
    /// slot (the communication-aware attack of eq:wiser-h-tau-1): the engine then visits the
    /// remaining attempts slot by slot, asking once per slot ([`SlotAnswers`]).
    Slots(&'a mut dyn SlotAnswers<S>),
}

/// An attacker whose state changes only at the first attempt of each slot
/// ([`FrozenAnswers::Slots`]). For time-ordered queries:
///
/// ```text
/// jammed(t, ctx) with ctx.slot above every slot asked so far:  enter slot k = ctx.slot
///                                                               (the attacker's state changes)
/// jammed(t', ctx') later in the same slot (ctx'.slot = k):      a ≤ t' ≤ e, no state change
/// ```
/// where [a, e] is the interval [`SlotAnswers::jammed_interval`] returns on entering (none: no
/// attempt of the slot is jammed). [`Attack::budget`] calls between them may finish the
/// interval, but only at a time past e, so the later answers are the same.
pub trait SlotAnswers<S> {
    /// Do what [`Attack::jammed`]`(t, ctx)` does to the attacker (enter slot `ctx.slot` when it
    /// is new) and return the slot's jammed interval [a, e]: the attempt at t, and every later
    /// attempt t' of the slot, is jammed iff a ≤ t' ≤ e.
    fn jammed_interval(&mut self, t: &S, ctx: &AttemptContext<'_, S>) -> Option<(S, S)>;

    /// [`SlotAnswers::jammed_interval`] from a caller that knows `latest`, the latest of the
    /// times in `ctx.pending` (the slot-by-slot path has it from its own pass over them): the
    /// attacker may use it instead of a pass of its own. Default: `jammed_interval`.
    fn jammed_interval_knowing(
        &mut self,
        t: &S,
        ctx: &AttemptContext<'_, S>,
        latest: &S,
    ) -> Option<(S, S)> {
        let _ = latest;
        self.jammed_interval(t, ctx)
    }
}

/// An attacker whose answers are closed-form functions of the query time
/// ([`FrozenAnswers::Pure`]).
pub trait PureAnswers<S> {
    /// Whether an attempt at t falls in an attack interval (what [`Attack::jammed`] answers).
    fn jammed_at(&self, t: &S) -> bool;
    /// b(t) (what [`Attack::budget`] answers).
    fn budget_at(&self, t: &S) -> S;
    /// [`PureAnswers::jammed_at`] as plain data, when it is one of the [`JamForm`]s: the engine
    /// may then evaluate it in its own loop, without a call through the attacker. Default: none.
    fn jam_form(&self) -> Option<JamForm<S>> {
        None
    }
}

/// A closed form of "is an attempt at t jammed?", as data the engine can hold and evaluate
/// inline ([`PureAnswers::jam_form`], [`Attack::jam_form`]). The attackers that hand one out
/// answer through [`JamForm::jammed`] themselves, so there is one formula, not two.
#[derive(Debug, Clone, PartialEq)]
pub enum JamForm<S> {
    /// Never jammed ([`NoAttack`]).
    Never,
    /// eq:example_attacks ([`Periodic`]): jammed iff frac(σt) ≥ 1 − ρ, or σt ∈ ℕ with σt ≥ 1.
    Periodic {
        /// σ.
        sigma: S,
        /// 1 − ρ, the off part of each period.
        off: S,
    },
}

impl<S: Scalar> JamForm<S> {
    /// Whether an attempt at t is jammed.
    #[inline(always)]
    pub fn jammed(&self, t: &S) -> bool {
        match self {
            Self::Never => false,
            Self::Periodic { sigma, off } => Self::periodic_jammed(sigma, off, t),
        }
    }

    /// [`JamForm::Periodic`]'s answer.
    #[inline(always)]
    pub(crate) fn periodic_jammed(sigma: &S, off: &S, t: &S) -> bool {
        let (k, f) = periodic::phase(sigma, t);
        // Both sides evaluated (no short circuit): whether an attempt falls in a jam is as
        // random as its time, so a branch here would be mispredicted.
        (f >= *off) | (f.is_zero_value() & (k >= 1))
    }
}

/// A lazily generated attack that hands its intervals over in chunks ([`FrozenAnswers::Steps`]).
pub trait StepSource<S: Scalar> {
    /// Push the next intervals as [`Step`]s (at most `max` of them, whatever `out` already
    /// holds) onto `out`, leaving the attacker as
    /// time-ordered queries up to each step's end and [`Attack::finish`]`(until)` would (the
    /// same intervals generated and recorded, the same violations); true when the last step
    /// pushed covers every time up to `until`, false when there may be more.
    fn next_steps(&mut self, until: &S, max: usize, out: &mut Vec<Step<S>>) -> bool;
    /// The bucket (κ and ρ for [`Step::budget`]).
    fn bucket(&self) -> &Bucket<S>;
}

/// A jamming attacker.
pub trait Attack<S: Scalar>: Send {
    /// The scenario name of the kind (`periodic`, …).
    fn kind(&self) -> &'static str;
    /// Whether an attempt at `t` falls in an attack interval. Times are nondecreasing.
    fn jammed(&mut self, t: &S, ctx: &AttemptContext<'_, S>) -> bool;
    /// b(t). Times are nondecreasing (and not before the last [`Attack::jammed`] call).
    fn budget(&mut self, t: &S) -> S;
    /// Assumption 1 violations found since the last call (b < 0 at an interval end, beyond the
    /// budget tolerance for inexact S).
    fn take_violations(&mut self) -> Vec<BudgetViolation<S>>;
    /// Check Assumption 1 at every interval end ≤ `until` not yet checked (end of a run).
    fn finish(&mut self, until: &S);
    /// Start keeping the generated intervals (for traces).
    fn record(&mut self);
    /// The intervals [a, a + τ] with a ≤ `until` known so far (at most `cap` of them).
    fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)>;
    /// [`Attack::record`], keeping the intervals in `buffer` (cleared first): a caller that runs
    /// many replicates hands the allocation of one run's intervals
    /// ([`Attack::take_intervals`]) to the next instead of growing a new one (≈ 5·10⁴ random
    /// intervals per paper-deterministic run: reallocations and page faults). Default:
    /// [`Attack::record`].
    fn record_into(&mut self, buffer: Vec<(S, S)>) {
        let _ = buffer;
        self.record();
    }
    /// What [`Attack::intervals`] returns, handing over the recorded vector itself where the
    /// attacker keeps one (no copy); the attacker records nothing more afterwards. Default:
    /// [`Attack::intervals`].
    fn take_intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.intervals(until, cap)
    }
    /// Whether the whole attack is given in advance (an explicit schedule): it is then checked
    /// against Assumption 1 up to the horizon, not only as far as the run went.
    fn given_in_advance(&self) -> bool {
        false
    }
    /// The target's windows (0-based indices w of [wΔ̂, (w+1)Δ̂)) on which a window-policy
    /// attacker started its policy from a full bucket ([`optimal`]); empty for the others.
    fn attacked_windows(&self) -> &[u64] {
        &[]
    }
    /// How the answers may be asked after the run settles ([`FrozenAnswers`]). Default:
    /// [`FrozenAnswers::InOrder`], always correct.
    fn frozen_answers(&mut self) -> FrozenAnswers<'_, S> {
        FrozenAnswers::InOrder
    }
    /// For [`FrozenAnswers::Slots`]: [`SlotAnswers::jammed_interval_knowing`] with `latest`
    /// given, else [`SlotAnswers::jammed_interval`], asked in one call (the engine asks once
    /// per slot; a wrapper forwards it to the attacker it wraps, and the attacker answers it
    /// itself, without building the enum). `None` for the other kinds, with nothing asked.
    /// Default: through [`Attack::frozen_answers`], always the same answer.
    fn slot_jammed_interval(
        &mut self,
        t: &S,
        ctx: &AttemptContext<'_, S>,
        latest: Option<&S>,
    ) -> Option<Option<(S, S)>> {
        match self.frozen_answers() {
            FrozenAnswers::Slots(s) => Some(match latest {
                Some(latest) => s.jammed_interval_knowing(t, ctx, latest),
                None => s.jammed_interval(t, ctx),
            }),
            _ => None,
        }
    }
    /// For an attacker answered in time order ([`FrozenAnswers::InOrder`]) whose intervals
    /// depend on the attempts of one agent alone (the window-optimal attacker's target,
    /// [`optimal`]): that agent (0-based), when [`Attack::drive_frozen`] to `horizon` with
    /// `queried_at_horizon` would be exact. After settling the engine may then hand it that
    /// agent's attempts to the horizon at once. Default: none.
    fn frozen_target(&self, horizon: &S, queried_at_horizon: bool) -> Option<usize> {
        let _ = (horizon, queried_at_horizon);
        None
    }
    /// Agent [`Attack::frozen_target`]'s attempts (slot, time) from now to `horizon`, in order
    /// (every later one, and only those ≤ `horizon`): decide the intervals as time-ordered
    /// queries up to the horizon would, and from then on answer [`Attack::frozen_answers`] as
    /// [`FrozenAnswers::Steps`], returning true. (The other agents' queries do not change such
    /// an attacker: only their answers, which the steps give.) `queried_at_horizon`: the
    /// time-ordered run certainly asks at exactly the horizon (a window start there), where
    /// its answer may decide more than [`Attack::finish`] does. False, with nothing changed,
    /// where that cannot be done exactly. Default: false.
    fn drive_frozen(
        &mut self,
        attempts: &[(u64, S)],
        horizon: &S,
        queried_at_horizon: bool,
    ) -> bool {
        let _ = (attempts, horizon, queried_at_horizon);
        false
    }
    /// [`Attack::jammed`] as a [`JamForm`], for an attacker whose `jammed(t, ctx)` is exactly
    /// `form.jammed(t)` with no effect on the attacker (nothing recorded, no state): the engine
    /// may then answer the attempts itself. Default: none (a wrapper that records must keep it).
    fn jam_form(&self) -> Option<JamForm<S>> {
        None
    }
    /// Whether [`Attack::frozen_blocked`] is wanted: the engine then collects the times of the
    /// jammed attempts it answers from [`FrozenAnswers`] (without calling [`Attack::jammed`]).
    fn wants_blocked(&self) -> bool {
        false
    }
    /// The jammed attempt times answered from [`FrozenAnswers`], nondecreasing, in chunks
    /// following each other in time (what [`Attack::jammed`] would have seen as `true`).
    fn frozen_blocked(&mut self, times: &[S]) {
        let _ = times;
    }
    /// One jammed attempt at t that the engine answered from its slot's interval
    /// ([`FrozenAnswers::Slots`], asked at the slot's first attempt), in time order with those
    /// [`Attack::jammed`] answers, when [`Attack::wants_blocked`]: what `jammed` would have
    /// seen as `true`. Default: [`Attack::frozen_blocked`] of the one time.
    fn answered_blocked(&mut self, t: &S) {
        self.frozen_blocked(std::slice::from_ref(t));
    }
    /// Whether, after settling, [`Attack::frozen_blocked`] (or [`Attack::frozen_blocked_runs`])
    /// must see the jammed time of every attempt, also of those whose outcome no output reads:
    /// once a Δ̂ⁱ-window has a success, φ̂ⁱ = 1 whatever its next attempts give
    /// (eq:phi_hat_def), and of them only the window's last one is recorded, so the engine
    /// may pass over the others without answering them (`engine::frozen`; `engine::slots`
    /// still draws them, for an attack that reads the pending attempts). When false, the
    /// jammed times handed over are those of the attempts the engine answered. Default: true
    /// (every attempt answered).
    fn wants_every_blocked(&self) -> bool {
        true
    }
    /// Whether the jammed times of [`Attack::wants_blocked`] may come as the agents' sorted
    /// runs ([`Attack::frozen_blocked_runs`]) instead of merged into time order. Default: false.
    fn takes_blocked_runs(&self) -> bool {
        false
    }
    /// A span's jammed times as sorted runs `times[bounds[r]..bounds[r + 1]]` (one per agent,
    /// the spans following each other in time), when [`Attack::takes_blocked_runs`]. Default:
    /// nothing.
    fn frozen_blocked_runs(&mut self, times: &[S], bounds: &[usize]) {
        let _ = (times, bounds);
    }
    /// One agent's jammed attempts taken ahead of the time-ordered queries before settling
    /// (nondecreasing; later time-ordered ones may come before them), when
    /// [`Attack::takes_blocked_runs`]: the engine may then take them ahead (`skip_jammed`).
    /// Default: nothing.
    fn blocked_ahead(&mut self, times: &[S]) {
        let _ = times;
    }
}

/// What an attacker may know of the attempts, which decides the claims of the paper that apply
/// to it (subsec:Jamming-Attacks).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum AttackClass {
    /// Independent of the attempts (Assumption:deterministic_sync): Proposition 1 applies.
    AttemptIndependent,
    /// Sees the attempts of the current slot as they are drawn, not ahead (eq:wiser-h-tau-1):
    /// Lemma 2 applies.
    CommunicationAware,
    /// Knows the attempt times in advance: outside the paper's model (a negative control).
    KnowsAttemptTimes,
}

/// An attack as written in a scenario, in exact numbers; [`AttackSpec::build`] makes the
/// attacker in any number type.
#[derive(Debug, Clone, PartialEq)]
pub enum AttackSpec {
    /// No jamming.
    None {
        /// (κ, ρ), used only for the analysis windows (γ) when given.
        bound: Option<DurationBound>,
    },
    /// Explicit intervals (start, duration).
    Schedule {
        /// (κ, ρ).
        bound: DurationBound,
        /// (aₖ, τₖ), increasing, aₖ₊₁ > aₖ + τₖ.
        intervals: Vec<(BigRational, BigRational)>,
    },
    /// eq:example_attacks: aₖ = k/σ + (1 − ρ)/σ, τₖ = ρ/σ.
    Periodic {
        /// (κ, ρ).
        bound: DurationBound,
        /// σ, the number of attack intervals per unit time.
        sigma: BigRational,
    },
    /// Alternating exponential off/on durations, each on-duration clipped by the budget.
    Random {
        /// (κ, ρ).
        bound: DurationBound,
        /// Target number of attack intervals per unit time.
        frequency: BigRational,
        /// Target fraction of time jammed before clipping (≤ ρ to stay mostly unclipped).
        duty: BigRational,
    },
    /// eq:wiser-h-tau-1 (common Δ).
    Aware {
        /// (κ, ρ).
        bound: DurationBound,
        /// The agents (0-based, distinct) whose last attempt of each slot ends the jamming;
        /// `None`: all agents (the paper's attacker).
        targets: Option<Vec<usize>>,
    },
    /// Jams exactly each attempt instant with [t, t] (measure zero): every attempt fails.
    Clairvoyant {
        /// (κ, ρ), for the windows only.
        bound: Option<DurationBound>,
    },
    /// The window-optimal attacker of `bounds::worst_case` against one agent ([`optimal`]).
    Optimal {
        /// (κ, ρ).
        bound: DurationBound,
        /// The target agent (0-based).
        target: usize,
        /// The solved window policy (m = its cells), for the target's Δ.
        table: Arc<JamTable>,
    },
    /// Jams an interval of length ≤ `width` centred on every attempt, within the budget (the
    /// attacker of the self-triggering Remark, which knows the deterministic attempt times).
    Pinpoint {
        /// (κ, ρ).
        bound: DurationBound,
        /// w ≥ 0.
        width: BigRational,
    },
}

/// Agent indices (0-based) as the 1-based list of a scenario, e.g. `1,3`.
fn one_based(agents: &[usize]) -> String {
    agents
        .iter()
        .map(|i| (i + 1).to_string())
        .collect::<Vec<_>>()
        .join(",")
}

impl AttackSpec {
    /// The scenario name of the kind.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::None { .. } => "none",
            Self::Schedule { .. } => "schedule",
            Self::Periodic { .. } => "periodic",
            Self::Random { .. } => "random",
            Self::Aware { .. } => "aware",
            Self::Optimal { .. } => "optimal",
            Self::Clairvoyant { .. } => "clairvoyant",
            Self::Pinpoint { .. } => "pinpoint",
        }
    }

    /// What the attacker may know of the attempts.
    pub fn class(&self) -> AttackClass {
        match self {
            Self::None { .. }
            | Self::Schedule { .. }
            | Self::Periodic { .. }
            | Self::Random { .. } => AttackClass::AttemptIndependent,
            Self::Aware { .. } | Self::Optimal { .. } => AttackClass::CommunicationAware,
            Self::Clairvoyant { .. } | Self::Pinpoint { .. } => AttackClass::KnowsAttemptTimes,
        }
    }

    /// Whether the attacker knows the attempt times in advance (outside the paper's model).
    pub fn knows_attempt_times(&self) -> bool {
        self.class() == AttackClass::KnowsAttemptTimes
    }

    /// Whether every attempt is blocked by construction, whatever the budget (the clairvoyant
    /// control jams each attempt instant with a measure-zero interval): a run that starts
    /// outside D_ε then never moves, so t_C = ∞ is certain.
    pub fn blocks_every_attempt(&self) -> bool {
        matches!(self, Self::Clairvoyant { .. })
    }

    /// (κ, ρ) when the attack has them.
    pub fn bound(&self) -> Option<&DurationBound> {
        match self {
            Self::None { bound } | Self::Clairvoyant { bound } => bound.as_ref(),
            Self::Schedule { bound, .. }
            | Self::Periodic { bound, .. }
            | Self::Random { bound, .. }
            | Self::Aware { bound, .. }
            | Self::Optimal { bound, .. }
            | Self::Pinpoint { bound, .. } => Some(bound),
        }
    }

    /// The parameters as exact strings, for reports.
    pub fn describe(&self) -> Vec<(&'static str, String)> {
        let mut v = Vec::new();
        if let Some(b) = self.bound() {
            v.push(("kappa", rational_string(b.kappa())));
            v.push(("rho", rational_string(b.rho())));
        }
        match self {
            Self::Periodic { sigma, .. } => v.push(("sigma", rational_string(sigma))),
            Self::Random {
                frequency, duty, ..
            } => {
                v.push(("frequency", rational_string(frequency)));
                v.push(("duty", rational_string(duty)));
            }
            Self::Schedule { intervals, .. } => v.push(("intervals", intervals.len().to_string())),
            Self::Pinpoint { width, .. } => v.push(("width", rational_string(width))),
            Self::Aware {
                targets: Some(t), ..
            } => v.push(("targets", one_based(t))),
            Self::Optimal { target, table, .. } => {
                v.push(("target", (target + 1).to_string()));
                v.push(("cells", table.cells().to_string()));
            }
            _ => {}
        }
        v
    }

    /// Make the attacker. `seed` is the run's seed (only `random` uses it, through its own
    /// stream); `delta` is the common Δ (only `aware` uses it; `optimal` carries the target's Δ in
    /// its table).
    ///
    /// # Panics
    /// For `aware` without a common Δ (the scenario refuses that before).
    pub fn build<S: Scalar>(&self, seed: u64, delta: Option<&BigRational>) -> Box<dyn Attack<S>> {
        let kr = |b: &Option<DurationBound>| {
            b.as_ref()
                .map(|b| S::from_ratio(b.kappa()))
                .unwrap_or_else(S::zero)
        };
        match self {
            Self::None { bound } => Box::new(NoAttack::new(kr(bound))),
            Self::Clairvoyant { bound } => Box::new(Clairvoyant::new(kr(bound))),
            Self::Schedule { bound, intervals } => Box::new(Schedule::new(
                S::from_ratio(bound.kappa()),
                S::from_ratio(bound.rho()),
                intervals
                    .iter()
                    .map(|(a, tau)| (S::from_ratio(a), S::from_ratio(&(a + tau))))
                    .collect(),
            )),
            Self::Periodic { bound, sigma } => Box::new(Periodic::new(
                S::from_ratio(bound.kappa()),
                S::from_ratio(bound.rho()),
                S::from_ratio(sigma),
            )),
            Self::Random {
                bound,
                frequency,
                duty,
            } => Box::new(RandomOnOff::new(
                S::from_ratio(bound.kappa()),
                S::from_ratio(bound.rho()),
                crate::exact::scalar::ratio_to_f64(frequency),
                crate::exact::scalar::ratio_to_f64(duty),
                seed,
            )),
            Self::Pinpoint { bound, width } => Box::new(Pinpoint::new(
                S::from_ratio(bound.kappa()),
                S::from_ratio(bound.rho()),
                S::from_ratio(width),
            )),
            Self::Optimal { target, table, .. } => {
                Box::new(Optimal::<S>::new(Arc::clone(table), *target))
            }
            Self::Aware { bound, targets } => {
                let a = Aware::new(
                    S::from_ratio(bound.kappa()),
                    S::from_ratio(bound.rho()),
                    S::from_ratio(delta.expect("aware attack needs a common delta")),
                );
                Box::new(match targets {
                    Some(t) => a.with_targets(t.clone()),
                    None => a,
                })
            }
        }
    }
}
