//! The stochastic communication protocol (Def:Communication): agent i attempts once in every
//! slot [kΔⁱ, (k+1)Δⁱ), at a uniform time drawn independently of everything else.
//!
//! ```text
//! tₖⁱ = Δⁱ · (k + U),   U = u / 2^53,   u = next_u64() >> 11 of agent i's own stream
//! ```
//!
//! Randomness is explicit and portable: one stream per (seed, agent) from [`crate::rng`], so the
//! same seed gives the same attempt times whatever the attack does.
//! U is an exact dyadic, so the `f64` and the exact engines see the same U; tₖⁱ itself is exact
//! in `BigRational` and correctly rounded-twice in `f64`.
//!
//! The engine reads attempt times through [`AttemptTimes`], so tests can feed explicit sequences.
use crate::exact::Scalar;
use crate::rng::{agent_key, agent_rngs, next_u53, BlockStream, KeyedStream, StreamRng};

/// Which protocol decides the attempt times.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ProtocolKind {
    /// Def:Communication: tₖⁱ uniform on [kΔⁱ, (k+1)Δⁱ).
    #[default]
    Randomized,
    /// The deterministic self-triggered baseline ([`SelfTriggered`]); the scenario's Δⁱ are the
    /// retry intervals Δ*.
    SelfTriggered,
}

impl ProtocolKind {
    /// The name used in scenario files.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Randomized => "randomized",
            Self::SelfTriggered => "self-triggered",
        }
    }
}

/// A source of attempt times: the engine asks for agent i's slot-k time once, in increasing k.
pub trait AttemptTimes<S> {
    /// tₖⁱ, or `None` when agent i makes no more attempts.
    fn attempt(&mut self, agent: usize, slot: u64) -> Option<S>;
    /// Agent i's attempts drawn one slot after another: the returned function gives for slot
    /// k what [`AttemptTimes::attempt`]`(agent, k)` gives, the same draws in the same order
    /// (the engine's look ahead draws a run of one agent's attempts this way, so that a
    /// protocol may find the agent's state once for the run). Default: `attempt` each time.
    #[inline(always)]
    fn drawer(&mut self, agent: usize) -> impl FnMut(u64) -> Option<S> + '_ {
        move |k| self.attempt(agent, k)
    }
    /// tₖⁱ for k = `slot` ≥ 1, chosen right after attempt k − 1 with its outcome. The default
    /// ignores the outcome: [`AttemptTimes::attempt`].
    fn next_attempt(
        &mut self,
        agent: usize,
        slot: u64,
        _outcome: &AttemptOutcome<'_, S>,
    ) -> Option<S> {
        self.attempt(agent, slot)
    }
    /// Whether [`AttemptTimes::next_attempt`] reads the outcome. When false, the engine asks
    /// [`AttemptTimes::attempt`] for slot k + 1 instead (what the default `next_attempt` does)
    /// and skips computing aveⁱ at jammed attempts. Default: true.
    fn uses_outcome(&self) -> bool {
        true
    }
    /// Whether ũₖ is held until the next attempt (self-triggering) instead of the hold Tⁱ of
    /// eq:control-input. Default: false.
    fn holds_until_next_attempt(&self) -> bool {
        false
    }
    /// Whether each agent's times come from a state of its own (agent i's answers do not
    /// depend on the other agents' calls), so that the engine may ask agent by agent after the
    /// run settles instead of in time order. Default: false.
    fn streams_per_agent(&self) -> bool {
        false
    }
    /// A hint that `agent` is about to attempt: request the cache lines of its state (the
    /// engine calls it on large systems; see `crate::prefetch`). It must change nothing.
    /// Default: nothing.
    #[inline]
    fn prefetch(&self, agent: usize) {
        let _ = agent;
    }
    /// A time no later than agent i's slot-k attempt, should it make one, computed without
    /// drawing it (`None`: no bound known). The engine's slot-by-slot frozen phase plays a slot
    /// only once it knows that no attempt of the next slot comes before this slot's last.
    /// Default: `None`.
    #[inline]
    fn earliest_attempt(&self, agent: usize, slot: u64) -> Option<S> {
        let _ = (agent, slot);
        None
    }
    /// A time no later than [`AttemptTimes::earliest_attempt`]`(i, slot)` of every agent i,
    /// each of which is then `Some` (`None`: no such bound known): one comparison that may
    /// spare the engine the per-agent bounds. Default: `None`.
    #[inline]
    fn earliest_attempt_of_all(&self, slot: u64) -> Option<S> {
        let _ = slot;
        None
    }
    /// Agent i's attempts of slots `slot`, `slot` + 1, … that are ≤ `until`, as (slot, time)
    /// pairs appended to `out`, computed without changing anything (the times later
    /// [`AttemptTimes::attempt`] calls for those slots give), and true; false, with `out`
    /// unchanged, when the protocol cannot. The engine hands them to an attacker whose
    /// intervals depend on that agent alone ([`crate::attack::Attack::drive_frozen`]).
    /// Default: false.
    fn future_attempts(&self, agent: usize, slot: u64, until: &S, out: &mut Vec<(u64, S)>) -> bool {
        let _ = (agent, slot, until, out);
        false
    }
    /// Pass over agent i's attempts of slots `slot .. slot + count` without computing their
    /// times: leave its state as `count` calls of [`AttemptTimes::attempt`] for those slots
    /// would, and return true, when the protocol can and every skipped attempt is certainly no
    /// later than `until`; otherwise change nothing and return false. After settling, the
    /// engine skips the attempts whose outcome no output reads (`engine::frozen`). Default:
    /// false.
    #[inline]
    fn skip_attempts(&mut self, agent: usize, slot: u64, count: u64, until: &S) -> bool {
        let _ = (agent, slot, count, until);
        false
    }
}

/// Def:Communication with slot lengths Δⁱ, one independent stream per agent.
#[derive(Debug, Clone)]
pub struct RandomizedAttempts<S> {
    /// `rand_chacha`'s `ChaCha8Rng`s, each with 4 blocks of output at hand (computed 4 at a
    /// time with SIMD: fewer instructions per draw), and the Δⁱ; both empty from
    /// [`BLOCK_STREAMS_FROM`] agents, where `blocks` holds the streams. (An agent found in
    /// `rngs` is the bounds check an index makes anyway: the small systems' draws test
    /// nothing more.)
    rngs: Vec<StreamRng>,
    deltas: Vec<S>,
    blocks: Blocks<S>,
    /// minᵢ Δⁱ (none without agents).
    least_delta: Option<S>,
}

/// The most attempts [`RandomizedAttempts`] lists ahead ([`AttemptTimes::future_attempts`]):
/// 32 MiB of `f64` (slot, time) pairs.
pub const MAX_FUTURE_ATTEMPTS: usize = 1 << 21;

/// From this many agents, [`RandomizedAttempts`] keeps one block per stream
/// ([`Blocks`]); below, `rand_chacha`'s generators. (The event queue's large layout
/// starts at the same size, where the agents' state no longer fits a core's caches.)
pub const BLOCK_STREAMS_FROM: usize = 1 << 16;

/// The agents' streams kept one block each (the same words as the `ChaCha8Rng`s:
/// `crate::rng`, agent i's is stream i + 1 of [`agent_key`]`(seed)`): per agent its position,
/// its stream's current block and Δⁱ in one record of two cache lines, the key shared
/// ([`BlockStream`]). At 10⁶ agents that is 128 bytes of state an agent where `ChaCha8Rng` and
/// Δⁱ take 328 bytes in two arrays (200 MB less memory), and two lines requested ahead of an
/// attempt instead of six.
#[derive(Debug, Clone)]
struct Blocks<S> {
    key: [u32; 8],
    records: Vec<BlockRecord<S>>,
}

/// One agent's record of [`Blocks`].
#[derive(Debug, Clone)]
#[repr(C, align(64))]
struct BlockRecord<S> {
    words: BlockStream,
    delta: S,
}

impl<S: Scalar> RandomizedAttempts<S> {
    /// Streams for `seed`, one per Δⁱ.
    pub fn new(seed: u64, deltas: Vec<S>) -> Self {
        let blocks = deltas.len() >= BLOCK_STREAMS_FROM;
        Self::with_layout(seed, deltas, blocks)
    }

    /// [`Self::new`] with the layout chosen (`blocks`: [`Blocks`]), for the tests that compare
    /// the two.
    fn with_layout(seed: u64, deltas: Vec<S>, blocks: bool) -> Self {
        let least_delta = deltas.iter().cloned().reduce(|a, b| a.min_of(b));
        // Each layout seeds only what it reads: the buffered one its generators, the other
        // the shared key (the unused part is empty).
        let (rngs, deltas, blocks) = if blocks {
            let records = deltas
                .into_iter()
                .map(|delta| BlockRecord {
                    words: BlockStream::new(),
                    delta,
                })
                .collect();
            let key = agent_key(seed);
            (Vec::new(), Vec::new(), Blocks { key, records })
        } else {
            let rngs = agent_rngs(seed, deltas.len());
            let none = Blocks {
                key: [0; 8],
                records: Vec::new(),
            };
            (rngs, deltas, none)
        };
        Self {
            rngs,
            deltas,
            blocks,
            least_delta,
        }
    }

    /// Agent i's Δⁱ.
    #[inline(always)]
    fn delta(&self, agent: usize) -> Option<&S> {
        match self.deltas.get(agent) {
            Some(d) => Some(d),
            None => self.blocks.records.get(agent).map(|r| &r.delta),
        }
    }
}

/// [`AttemptTimes::attempt`] of [`Blocks`], out of line: used only on large systems,
/// where a call is nothing next to the cache misses, and inlined it would crowd the small
/// systems' attempt path (a first version with both layouts inlined took 4% more instructions
/// until settle on `periodic-1e5.toml`).
#[inline(never)]
fn block_attempt<S: Scalar>(blocks: &mut Blocks<S>, agent: usize, slot: u64) -> S {
    let Blocks { key, records } = blocks;
    let r = &mut records[agent];
    let u = next_u53(&mut KeyedStream {
        words: &mut r.words,
        key,
        stream: agent as u64 + 1,
    });
    slot_time(slot, u, &r.delta)
}

/// [`AttemptTimes::future_attempts`] of one stream: the (slot, time) pairs from `slot` on while
/// the time is at most `until`, each time from the next 53-bit draw `next_u53`; true, or false
/// with `out` as it was beyond [`MAX_FUTURE_ATTEMPTS`] of them.
fn list_ahead<S: Scalar>(
    mut next_u53: impl FnMut() -> u64,
    delta: &S,
    slot: u64,
    until: &S,
    out: &mut Vec<(u64, S)>,
) -> bool {
    let first = out.len();
    for k in slot.. {
        let t = slot_time(k, next_u53(), delta);
        if t > *until {
            return true;
        }
        if out.len() - first == MAX_FUTURE_ATTEMPTS {
            out.truncate(first);
            return false;
        }
        out.push((k, t));
    }
    out.truncate(first);
    false
}

impl<S: Scalar> AttemptTimes<S> for RandomizedAttempts<S> {
    // Always inlined: the engine's loops of attempts taken ahead draw here.
    #[inline(always)]
    fn attempt(&mut self, agent: usize, slot: u64) -> Option<S> {
        match (self.rngs.get_mut(agent), self.deltas.get(agent)) {
            (Some(rng), Some(delta)) => Some(slot_time(slot, next_u53(rng), delta)),
            _ => Some(block_attempt(&mut self.blocks, agent, slot)),
        }
    }
    /// Agent i's generator and Δⁱ found once for the run of draws (on large systems, whose
    /// one-block streams are the other layout, only the layout is chosen once: each draw
    /// finds the agent's record).
    #[inline(always)]
    fn drawer(&mut self, agent: usize) -> impl FnMut(u64) -> Option<S> + '_ {
        let Self {
            rngs,
            deltas,
            blocks,
            ..
        } = self;
        let mut own = match (rngs.get_mut(agent), deltas.get(agent)) {
            (Some(rng), Some(delta)) => Some((rng, delta)),
            _ => None,
        };
        move |k| match &mut own {
            Some((rng, delta)) => Some(slot_time(k, next_u53(rng), delta)),
            None => Some(block_attempt(blocks, agent, k)),
        }
    }
    #[inline]
    fn uses_outcome(&self) -> bool {
        false
    }
    fn streams_per_agent(&self) -> bool {
        // One ChaCha8 stream per agent.
        true
    }
    #[inline(always)]
    fn prefetch(&self, agent: usize) {
        if let (Some(rng), Some(delta)) = (self.rngs.get(agent), self.deltas.get(agent)) {
            crate::prefetch::prefetch(rng);
            crate::prefetch::prefetch(delta);
        } else if let Some(r) = self.blocks.records.get(agent) {
            crate::prefetch::prefetch(r);
        }
    }
    /// kΔⁱ as [`slot_time`] computes it with u = 0: every draw gives k + u/2⁵³ ≥ k, and both
    /// the sum and the product by Δⁱ > 0 round monotonically (exactly, in rationals), so
    /// [`slot_time`]`(k, u, Δⁱ) ≥ slot_time(k, 0, Δⁱ)`.
    #[inline]
    fn earliest_attempt(&self, agent: usize, slot: u64) -> Option<S> {
        self.delta(agent).map(|d| slot_time(slot, 0, d))
    }
    /// kΔ with Δ = minᵢ Δⁱ, as [`slot_time`] computes it with u = 0: the product of the same
    /// k + 0 ≥ 0 by a smaller Δ rounds to no more (exactly, in rationals), so it is at most
    /// every agent's [`AttemptTimes::earliest_attempt`], each of which is known.
    #[inline]
    fn earliest_attempt_of_all(&self, slot: u64) -> Option<S> {
        self.least_delta.as_ref().map(|d| slot_time(slot, 0, d))
    }
    /// A copy of agent i's stream draws them, in either layout (its `ChaCha8Rng`, or its
    /// one-block stream from [`BLOCK_STREAMS_FROM`] agents); false beyond
    /// [`MAX_FUTURE_ATTEMPTS`] of them.
    fn future_attempts(&self, agent: usize, slot: u64, until: &S, out: &mut Vec<(u64, S)>) -> bool {
        if let (Some(rng), Some(delta)) = (self.rngs.get(agent), self.deltas.get(agent)) {
            let mut rng = rng.clone();
            return list_ahead(|| next_u53(&mut rng), delta, slot, until, out);
        }
        let Some(r) = self.blocks.records.get(agent) else {
            return false;
        };
        let mut words = r.words.clone();
        let key = &self.blocks.key;
        let draw = || {
            next_u53(&mut KeyedStream {
                words: &mut words,
                key,
                stream: agent as u64 + 1,
            })
        };
        list_ahead(draw, &r.delta, slot, until, out)
    }
    /// Each [`AttemptTimes::attempt`] takes one `next_u64` of agent i's ChaCha8 stream, which
    /// is two 32-bit words of it whatever the position (`rand_core`'s `BlockRng`), so `count`
    /// attempts are the stream moved on by 2·`count` words (`set_word_pos`: ChaCha is a
    /// counter-mode generator, so this is the same state, reached without the draws). The
    /// skipped attempt of slot j is at most [`slot_time`]`(j + 1, 0, Δⁱ)` (the bound of
    /// [`AttemptTimes::earliest_attempt`], one slot on), so all of them are at most
    /// `slot_time(slot + count, 0, Δⁱ)`, which must be ≤ `until`.
    fn skip_attempts(&mut self, agent: usize, slot: u64, count: u64, until: &S) -> bool {
        let Some(delta) = self.delta(agent) else {
            return false;
        };
        let Some(after) = slot.checked_add(count).filter(|s| *s < 1 << 53) else {
            return false;
        };
        if count == 0 || slot_time(after, 0, delta) > *until {
            return false;
        }
        if let Some(rng) = self.rngs.get_mut(agent) {
            rng.set_word_pos(rng.get_word_pos() + 2 * u128::from(count));
        } else {
            // (< 2⁶⁴: two words per slot, and every slot number is below 2⁵³)
            let words = &mut self.blocks.records[agent].words;
            words.set_word_pos(words.word_pos() + 2 * count);
        }
        true
    }
}

/// Δ · (k + u/2^53), computed in S.
#[inline]
pub fn slot_time<S: Scalar>(slot: u64, u53: u64, delta: &S) -> S {
    (S::from_i64(slot as i64) + S::from_dyadic(u53 as i64, 53)) * delta.clone()
}

/// What the engine tells the protocol right after agent i's attempt at tₖ, before it asks for
/// tₖ₊₁ (a self-triggered protocol chooses tₖ₊₁ from it).
#[derive(Debug)]
pub struct AttemptOutcome<'a, S> {
    /// tₖ.
    pub time: &'a S,
    /// φₖ = 1: the attempt was not jammed.
    pub success: bool,
    /// aveⁱ(tₖ).
    pub ave: &'a S,
    /// dⁱ.
    pub degree: usize,
    /// ε.
    pub epsilon: &'a S,
}

/// The self-triggered ternary protocol of de_persis_ternary_2013 / senejohnny_2015 (the
/// baseline of the paper's first Remark), with retry interval Δ* per agent:
///
/// ```text
/// t₀ⁱ = 0
/// success at tₖ:  uⁱ = sign_ε(aveⁱ(tₖ)) on [tₖ, tₖ₊₁),  tₖ₊₁ = tₖ + max(|aveⁱ(tₖ)|, ε)/(4dⁱ)
/// jammed at tₖ:   uⁱ = 0 on [tₖ, tₖ₊₁),                 tₖ₊₁ = tₖ + Δ*
/// ```
/// The input is held until the next attempt ([`AttemptTimes::holds_until_next_attempt`]), not
/// for Tⁱ. Nothing is random: the attempt times are a function of the states, which is what a
/// knowledgeable attacker exploits (`attack.kind = "pinpoint"`).
#[derive(Debug, Clone)]
pub struct SelfTriggered<S> {
    retry: Vec<S>,
}

impl<S: Scalar> SelfTriggered<S> {
    /// Retry intervals Δ*, one per agent.
    pub fn new(retry: Vec<S>) -> Self {
        Self { retry }
    }
}

impl<S: Scalar> AttemptTimes<S> for SelfTriggered<S> {
    fn attempt(&mut self, _agent: usize, slot: u64) -> Option<S> {
        (slot == 0).then(S::zero)
    }
    fn next_attempt(&mut self, agent: usize, _slot: u64, o: &AttemptOutcome<'_, S>) -> Option<S> {
        let wait = if o.success {
            o.ave.abs().max_of(o.epsilon.clone()) / S::from_i64(4 * o.degree.max(1) as i64)
        } else {
            self.retry[agent].clone()
        };
        Some(o.time.clone() + wait)
    }
    fn holds_until_next_attempt(&self) -> bool {
        true
    }
    fn streams_per_agent(&self) -> bool {
        // tₖ₊₁ⁱ from tₖⁱ, the outcome and retry[i] alone.
        true
    }
}

/// The hold Tⁱ = ε/(4dⁱ) that the self-triggered protocol is given when a scenario names none:
/// the least time an input is held after a success (the monitors read it).
pub fn self_triggered_hold(
    epsilon: &num_rational::BigRational,
    degree: usize,
) -> num_rational::BigRational {
    epsilon / num_rational::BigRational::from_integer((4 * degree).into())
}

/// Explicit attempt times, per agent (for tests and hand-checked examples).
#[derive(Debug, Clone)]
pub struct ExplicitAttempts<S> {
    times: Vec<Vec<S>>,
}

impl<S> ExplicitAttempts<S> {
    /// `times[i][k]` is tₖⁱ; an agent stops attempting when its list ends.
    pub fn new(times: Vec<Vec<S>>) -> Self {
        Self { times }
    }
}

impl<S: Clone> AttemptTimes<S> for ExplicitAttempts<S> {
    fn attempt(&mut self, agent: usize, slot: u64) -> Option<S> {
        self.times[agent].get(slot as usize).cloned()
    }
    fn uses_outcome(&self) -> bool {
        false
    }
    fn streams_per_agent(&self) -> bool {
        true
    }
    /// The time itself (known in advance); `None` once the list has ended.
    fn earliest_attempt(&self, agent: usize, slot: u64) -> Option<S> {
        self.times.get(agent)?.get(slot as usize).cloned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;
    use rand::RngCore;

    #[test]
    fn self_triggered_waits_by_the_rule() {
        let mut p = SelfTriggered::<BigRational>::new(vec![BigRational::new(1.into(), 100.into())]);
        let r = |a: i64, b: i64| BigRational::new(a.into(), b.into());
        assert_eq!(p.attempt(0, 0), Some(r(0, 1)));
        let (t, eps) = (r(1, 1), r(1, 50));
        // success, |ave| = 0.3 ≥ ε, d = 3: wait 0.3/12
        let ave = r(-3, 10);
        let o = AttemptOutcome {
            time: &t,
            success: true,
            ave: &ave,
            degree: 3,
            epsilon: &eps,
        };
        assert_eq!(p.next_attempt(0, 1, &o), Some(r(1, 1) + r(1, 40)));
        // success inside the band: wait ε/(4d)
        let ave = r(1, 100);
        let o = AttemptOutcome {
            time: &t,
            success: true,
            ave: &ave,
            degree: 2,
            epsilon: &eps,
        };
        assert_eq!(p.next_attempt(0, 1, &o), Some(r(1, 1) + r(1, 400)));
        // jammed: retry after Δ*
        let o = AttemptOutcome {
            time: &t,
            success: false,
            ave: &ave,
            degree: 2,
            epsilon: &eps,
        };
        assert_eq!(p.next_attempt(0, 1, &o), Some(r(101, 100)));
        assert!(p.holds_until_next_attempt());
    }

    #[test]
    fn same_u_for_both_number_types() {
        let d = BigRational::new(1.into(), 1000.into());
        let mut a = RandomizedAttempts::<f64>::new(7, vec![0.001]);
        let mut b = RandomizedAttempts::<BigRational>::new(7, vec![d]);
        for k in 0..100 {
            let x = a.attempt(0, k).unwrap();
            let y = b.attempt(0, k).unwrap();
            assert!((x - y.to_f64()).abs() < 1e-15);
            assert!(y >= BigRational::new((k as i64).into(), 1000.into()));
            assert!(y < BigRational::new((k as i64 + 1).into(), 1000.into()));
        }
    }

    impl RandomizedAttempts<f64> {
        /// One 32-bit word taken from agent i's stream.
        fn take_word(&mut self, agent: usize) -> u32 {
            match self.rngs.get_mut(agent) {
                Some(rng) => rng.next_u32(),
                None => {
                    let Blocks { key, records } = &mut self.blocks;
                    records[agent].words.next_u32(key, agent as u64 + 1)
                }
            }
        }
    }

    /// The two layouts are the same protocol: the same attempt times for every agent, drawn in
    /// a random order of agents (the streams are independent), with words taken at odd
    /// positions and attempts skipped in between; and `new` picks the blocks from
    /// [`BLOCK_STREAMS_FROM`] agents on.
    #[test]
    fn block_streams_are_the_buffered_ones() {
        use rand::{Rng, SeedableRng};
        let mut order = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        for seed in [0u64, 1, 77, u64::MAX] {
            let deltas: Vec<f64> = (0..40).map(|i| 0.001 + 1e-5 * f64::from(i)).collect();
            let mut buffered = RandomizedAttempts::with_layout(seed, deltas.clone(), false);
            let mut blocks = RandomizedAttempts::with_layout(seed, deltas.clone(), true);
            let mut slot = vec![0u64; deltas.len()];
            for step in 0..20_000 {
                let i = order.random_range(0..deltas.len());
                match step % 97 {
                    13 => assert_eq!(buffered.take_word(i), blocks.take_word(i)),
                    // The attempts listed ahead by a copy are the ones drawn next, in both
                    // layouts (the draws below check them against each other).
                    47 => {
                        // (mid-slot: some attempts of that slot are listed, some not)
                        let until =
                            slot_time(slot[i] + order.random_range(0..30), 1 << 52, &deltas[i]);
                        let (mut a, mut b) = (Vec::new(), Vec::new());
                        assert!(buffered.future_attempts(i, slot[i], &until, &mut a));
                        assert!(blocks.future_attempts(i, slot[i], &until, &mut b));
                        assert_eq!(a, b, "seed {seed} step {step} agent {i}: listed ahead");
                        for &(k, t) in &a {
                            assert_eq!(k, slot[i]);
                            assert!(t <= until);
                            assert_eq!(blocks.attempt(i, k), Some(t));
                            assert_eq!(buffered.attempt(i, k), Some(t));
                            slot[i] += 1;
                        }
                        // ... up to the first one past `until`, which is not listed.
                        let next = blocks.attempt(i, slot[i]);
                        assert!(next.is_some_and(|t| t > until));
                        assert_eq!(buffered.attempt(i, slot[i]), next);
                        slot[i] += 1;
                    }
                    29 => {
                        let count = order.random_range(1..40);
                        let until = slot_time(slot[i] + count, 0, &deltas[i]);
                        assert!(buffered.skip_attempts(i, slot[i], count, &until));
                        assert!(blocks.skip_attempts(i, slot[i], count, &until));
                        slot[i] += count;
                    }
                    _ => {
                        let (a, b) = (buffered.attempt(i, slot[i]), blocks.attempt(i, slot[i]));
                        assert_eq!(a, b, "seed {seed} step {step} agent {i}");
                        slot[i] += 1;
                    }
                }
                assert_eq!(
                    buffered.earliest_attempt(i, slot[i]),
                    blocks.earliest_attempt(i, slot[i])
                );
            }
        }
        let layout = |n: usize| {
            let p = RandomizedAttempts::new(1, vec![0.001; n]);
            assert_eq!(p.rngs.len() + p.blocks.records.len(), n);
            p.rngs.is_empty()
        };
        assert!(!layout(BLOCK_STREAMS_FROM - 1) && layout(BLOCK_STREAMS_FROM));
    }

    /// A `drawer` gives the attempts `attempt` gives slot by slot, and leaves each stream
    /// where those calls leave it: the randomized protocol in both layouts (its own drawer)
    /// and explicit times (the default, past the end of a list too), for runs of 1 to 40
    /// draws.
    #[test]
    fn a_drawer_draws_what_attempt_draws() {
        use rand::{Rng, SeedableRng};
        fn compare<S: Clone + PartialEq + std::fmt::Debug, A: AttemptTimes<S>>(
            mut by_run: A,
            mut one_by_one: A,
            agents: usize,
            order: &mut rand_chacha::ChaCha8Rng,
        ) -> usize {
            let mut ended = 0;
            let mut slot = vec![0u64; agents];
            for step in 0..3000 {
                let i = order.random_range(0..agents);
                let count = order.random_range(1..=40u64);
                let drawn: Vec<Option<S>> = {
                    let mut draw = by_run.drawer(i);
                    (slot[i]..slot[i] + count).map(&mut draw).collect()
                };
                let expected: Vec<Option<S>> = (slot[i]..slot[i] + count)
                    .map(|k| one_by_one.attempt(i, k))
                    .collect();
                assert_eq!(drawn, expected, "step {step} agent {i}");
                ended += drawn.iter().filter(|t| t.is_none()).count();
                slot[i] += count;
                assert_eq!(by_run.attempt(i, slot[i]), one_by_one.attempt(i, slot[i]));
                slot[i] += 1;
            }
            ended
        }
        let mut order = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let deltas: Vec<f64> = (0..7).map(|i| 0.001 + 1e-4 * f64::from(i)).collect();
        for blocks in [false, true] {
            let make = || RandomizedAttempts::with_layout(5, deltas.clone(), blocks);
            assert_eq!(compare(make(), make(), deltas.len(), &mut order), 0);
        }
        let lists: Vec<Vec<f64>> = (0..3)
            .map(|i| (0..20_000 * (i + 1)).map(|k| k as f64 * 1e-3).collect())
            .collect();
        let make = || ExplicitAttempts::new(lists.clone());
        // (the shortest list ends within the draws: some are past its end)
        assert!(compare(make(), make(), lists.len(), &mut order) > 0);
    }

    /// Skipping `count` attempts leaves the stream where drawing them leaves it, from every
    /// position in the generator's 64-word buffer (odd ones included, though `attempt` only
    /// reaches even ones) and across buffer refills; the times skipped are all ≤ `until`.
    #[test]
    fn skipping_attempts_is_drawing_them() {
        let deltas = vec![0.0013, 0.001];
        for (start, blocks) in (0..70u64).flat_map(|s| [(s, false), (s, true)]) {
            for count in [1u64, 2, 3, 31, 32, 33, 64, 100, 1001] {
                let mut drawn = RandomizedAttempts::<f64>::with_layout(5, deltas.clone(), blocks);
                let mut skipped = drawn.clone();
                // An odd offset: one u32 taken from the stream first, in both.
                if start % 2 == 1 {
                    drawn.take_word(1);
                    skipped.take_word(1);
                }
                for k in 0..start {
                    assert_eq!(drawn.attempt(1, k), skipped.attempt(1, k));
                }
                let mut last = 0.0;
                for k in start..start + count {
                    last = drawn.attempt(1, k).unwrap();
                }
                let until = slot_time(start + count, 0, &0.001);
                assert!(last <= until);
                assert!(!skipped.skip_attempts(1, start, count, &(until - 1e-12)));
                assert!(skipped.skip_attempts(1, start, count, &until));
                for k in start + count..start + count + 70 {
                    assert_eq!(
                        drawn.attempt(1, k),
                        skipped.attempt(1, k),
                        "{start} {count} {k}"
                    );
                }
                // The other agent's stream is untouched.
                assert_eq!(drawn.attempt(0, 0), skipped.attempt(0, 0));
            }
        }
        let mut p = RandomizedAttempts::<f64>::new(5, vec![0.001]);
        assert!(!p.skip_attempts(0, 3, 0, &1.0), "nothing to skip");
        assert!(!p.skip_attempts(1, 3, 2, &1.0), "no such agent");
        assert!(
            !p.skip_attempts(0, 1 << 53, 2, &f64::INFINITY),
            "slots past 2⁵³"
        );
        let mut e = ExplicitAttempts::new(vec![vec![0.5, 0.7]]);
        assert!(!AttemptTimes::<f64>::skip_attempts(&mut e, 0, 0, 1, &1.0));
    }
}
