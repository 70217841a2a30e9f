//! The communication-aware attack of eq:wiser-h-tau-1 (subsec:Consensus-Under-Communication-Aw):
//! with a common Δ, in each slot [kΔ, (k+1)Δ) jam from kΔ until the last agent has attempted,
//! or until the budget runs out, whichever comes first.
//!
//! ```text
//! t̄ₖ = maxᵢ tₖⁱ,   sₖ = min(Δ, b(kΔ)/(1 − ρ)),   s̲ₖ = min(t̄ₖ − kΔ, sₖ),   𝒜ₖ = [kΔ, kΔ + s̲ₖ]
//! ```
//! With a set of **targets** I (scenario key `targets`), t̄ₖ = max(kΔ, max_{i∈I} tₖⁱ): the same
//! rule aimed at the last attempt of the targets only (the paper's attacker is I = all agents,
//! the default, which keeps the original code path).
//! sₖ is the paper's max{s ∈ [0, Δ] : |Ā(τ, kΔ)| + s ≤ κ + ρ(kΔ + s − τ), τ ≤ kΔ}: the bucket
//! drains at rate 1 − ρ while jamming. All slot-k attempt times are known at kΔ (each agent
//! draws tₖ₊₁ at tₖ), so the engine hands them over as the pending attempts.
use super::{
    recorded_until, recorded_until_owned, Attack, AttemptContext, Bucket, BudgetViolation,
    FrozenAnswers, SlotAnswers,
};
use crate::exact::{tolerance, Scalar};

/// The communication-aware attacker.
#[derive(Debug, Clone)]
pub struct Aware<S> {
    bucket: Bucket<S>,
    delta: S,
    one_minus_rho: S,
    slot: Option<u64>,
    current: Option<(S, S, S)>,
    tol: S,
    violations: Vec<BudgetViolation<S>>,
    recording: bool,
    recorded: Vec<(S, S)>,
    targets: Option<Vec<usize>>,
}

impl<S: Scalar> Aware<S> {
    /// Common slot length Δ.
    pub fn new(kappa: S, rho: S, delta: S) -> Self {
        Self {
            one_minus_rho: S::one() - rho.clone(),
            bucket: Bucket::new(kappa, rho),
            delta,
            slot: None,
            current: None,
            tol: S::tolerance(tolerance::BUDGET_ABS),
            violations: Vec::new(),
            recording: false,
            recorded: Vec::new(),
            targets: None,
        }
    }

    /// Aim at the last attempt of the agents `targets` (0-based) instead of all agents.
    pub fn with_targets(mut self, targets: Vec<usize>) -> Self {
        self.targets = Some(targets);
        self
    }

    /// Finish the current interval if it ends before `t` (at `t` when `inclusive`).
    fn pass(&mut self, t: &S, inclusive: bool) {
        if let Some((a, e, b_a)) = &self.current {
            if *e < *t || (inclusive && *e <= *t) {
                let (a, e, b_a) = (a.clone(), e.clone(), b_a.clone());
                let b = self.bucket.jam_from(&b_a, &a, &e);
                if b < -self.tol.clone() {
                    self.violations.push(BudgetViolation {
                        time: e,
                        budget: b,
                        interval: self.slot.unwrap_or(0),
                    });
                }
                self.current = None;
            }
        }
    }

    /// Enter slot ctx.slot if no attempt of it (or of a later slot) has asked yet: the only
    /// place where [`Attack::jammed`] changes the attacker.
    /// `latest`: the latest of `ctx.pending`'s times, when the caller knows it. `INLINE`: the
    /// entry inlined ([`Self::enter`]) rather than called ([`Self::enter_slot`]).
    #[inline(always)]
    fn enter_if_new<const INLINE: bool>(
        &mut self,
        t: &S,
        ctx: &AttemptContext<'_, S>,
        latest: Option<&S>,
    ) {
        if !matches!(self.slot, Some(s) if ctx.slot <= s) {
            if INLINE {
                self.enter(t, ctx, latest);
            } else {
                self.enter_slot(t, ctx, latest);
            }
        }
    }

    /// [`Self::enter`] out of line, for [`Attack::jammed`]: every attempt asks it, and only a
    /// slot's first enters.
    #[inline(never)]
    fn enter_slot(&mut self, t: &S, ctx: &AttemptContext<'_, S>, latest: Option<&S>) {
        self.enter(t, ctx, latest);
    }

    /// The first attempt of a new slot (ctx.slot): finish the previous slot's interval and
    /// compute this one's from the pending attempts. Inlined where it is asked once per slot
    /// ([`SlotAnswers`]: the slot-by-slot path, and the queue's first attempt of each slot).
    #[inline(always)]
    fn enter(&mut self, t: &S, ctx: &AttemptContext<'_, S>, latest: Option<&S>) {
        let start = S::from_i64(ctx.slot as i64) * self.delta.clone();
        self.pass(&start, false);
        if let Some((a, e, b_a)) = self.current.take() {
            // A slot without attempts cannot happen with a common Δ; finish it anyway.
            self.bucket.jam_from(&b_a, &a, &e);
        }
        let next = start.clone() + self.delta.clone();
        let t_bar = match (&self.targets, latest) {
            // Every pending attempt is at most `latest`, which is before the next slot: the
            // running maximum of latest_before is `latest`, or t if it is later (the same
            // value, whichever entry holds it).
            (None, Some(m)) if *m < next => {
                std::hint::select_unpredictable(*m > *t, m.clone(), t.clone())
            }
            (None, _) => latest_before(t, ctx.pending.iter().flatten(), &next),
            (Some(targets), _) => {
                // The targets' attempts of this slot (the attempting agent's entry is t).
                let pending = targets.iter().filter_map(|&j| ctx.pending.get(j)).flatten();
                latest_before(&start, pending, &next)
            }
        };
        // b(kΔ), once: the interval's start and its budget there.
        let b_a = self.bucket.at(&start);
        let e = self.interval_end(&start, &b_a, &t_bar);
        let a = start;
        if self.recording {
            self.recorded.push((a.clone(), e.clone()));
        }
        self.current = Some((a, e, b_a));
        self.slot = Some(ctx.slot);
    }

    /// Enter ctx.slot if it is new (`latest`: as [`Self::enter_if_new`]; the entry inlined,
    /// [`SlotAnswers`] being asked once per slot) and return its interval [a, e].
    #[inline(always)]
    fn slot_interval_entered(
        &mut self,
        t: &S,
        ctx: &AttemptContext<'_, S>,
        latest: Option<&S>,
    ) -> Option<(S, S)> {
        self.enter_if_new::<true>(t, ctx, latest);
        self.current
            .as_ref()
            .map(|(a, e, _)| (a.clone(), e.clone()))
    }

    /// The interval of slot k: [kΔ, kΔ + s̲ₖ] given t̄ₖ.
    pub fn slot_interval(&self, k: u64, t_bar: &S) -> (S, S) {
        let start = S::from_i64(k as i64) * self.delta.clone();
        let b = self.bucket.at(&start);
        let end = self.interval_end(&start, &b, t_bar);
        (start, end)
    }

    /// kΔ + s̲ₖ, from kΔ, b(kΔ) and t̄ₖ ([`Aware::slot_interval`]'s end).
    #[inline]
    fn interval_end(&self, start: &S, b_start: &S, t_bar: &S) -> S {
        let start = start.clone();
        let b0 = b_start.clone().max_of(S::zero());
        let s = if self.one_minus_rho > S::zero() {
            (b0 / self.one_minus_rho.clone()).min_of(self.delta.clone())
        } else {
            self.delta.clone()
        };
        // End exactly at t̄ₖ when the budget allows it (no rounding in f64 either). Whether it
        // does is as random as t̄ₖ: both ends are computed and one is selected.
        let fits = t_bar.clone() - start.clone() <= s;
        std::hint::select_unpredictable(
            fits,
            t_bar.clone().max_of(start.clone()),
            start.clone() + s,
        )
    }
}

/// The maximum of `from` and the `pending` times before `next` (what a running maximum in
/// their order gives: a pending p replaces t̄ when p < next and p > t̄). The choice is a
/// select, not a branch (which p is latest is as random as the attempt times), of the values:
/// selecting references would make each step wait for a load through the previous one.
#[inline]
fn latest_before<'a, S: Scalar + 'a>(
    from: &'a S,
    pending: impl Iterator<Item = &'a S>,
    next: &S,
) -> S {
    // Two running maxima, of the odd and the even entries (half the chain of dependent
    // selects), then the larger: the maximum does not depend on the order, and a tie is the
    // same value whichever side keeps it.
    let (mut odd, mut even) = (from.clone(), from.clone());
    let mut pending = pending;
    while let Some(p) = pending.next() {
        let take = (p < next) & (*p > odd);
        odd = std::hint::select_unpredictable(take, p.clone(), odd);
        let Some(q) = pending.next() else { break };
        let take = (q < next) & (*q > even);
        even = std::hint::select_unpredictable(take, q.clone(), even);
    }
    let later = even > odd;
    std::hint::select_unpredictable(later, even, odd)
}

impl<S: Scalar> Attack<S> for Aware<S> {
    fn kind(&self) -> &'static str {
        "aware"
    }
    fn jammed(&mut self, t: &S, ctx: &AttemptContext<'_, S>) -> bool {
        self.enter_if_new::<false>(t, ctx, None);
        matches!(&self.current, Some((a, e, _)) if a <= t && t <= e)
    }
    fn budget(&mut self, t: &S) -> S {
        self.pass(t, false);
        match &self.current {
            Some((a, _, b_a)) if a <= t => self.bucket.during(b_a, a, t),
            _ => self.bucket.at(t),
        }
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
        std::mem::take(&mut self.violations)
    }
    fn finish(&mut self, until: &S) {
        self.pass(until, true);
    }
    fn record(&mut self) {
        self.recording = true;
    }
    fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        recorded_until(&self.recorded, until, cap)
    }
    fn record_into(&mut self, mut buffer: Vec<(S, S)>) {
        buffer.clear();
        self.recorded = buffer;
        self.recording = true;
    }
    fn take_intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.recording = false;
        recorded_until_owned(std::mem::take(&mut self.recorded), until, cap)
    }
    fn frozen_answers(&mut self) -> FrozenAnswers<'_, S> {
        FrozenAnswers::Slots(self)
    }
    /// What the default asks of [`SlotAnswers`], without the enum in between.
    fn slot_jammed_interval(
        &mut self,
        t: &S,
        ctx: &AttemptContext<'_, S>,
        latest: Option<&S>,
    ) -> Option<Option<(S, S)>> {
        Some(self.slot_interval_entered(t, ctx, latest))
    }
}

impl<S: Scalar> SlotAnswers<S> for Aware<S> {
    /// [`Attack::jammed`]'s slot entry; the slot's interval is [kΔ, kΔ + s̲ₖ], and `jammed`
    /// answers a ≤ t ≤ e from it until the next slot (or until `budget` finishes it past e).
    fn jammed_interval(&mut self, t: &S, ctx: &AttemptContext<'_, S>) -> Option<(S, S)> {
        self.slot_interval_entered(t, ctx, None)
    }
    fn jammed_interval_knowing(
        &mut self,
        t: &S,
        ctx: &AttemptContext<'_, S>,
        latest: &S,
    ) -> Option<(S, S)> {
        self.slot_interval_entered(t, ctx, Some(latest))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::check::assumption1::Recording;
    use rand::{Rng, SeedableRng};

    /// The slot interval asked in one call (`Attack::slot_jammed_interval`, which the engine
    /// asks once per slot) is what `frozen_answers`' `SlotAnswers` give, with and without
    /// `latest`, for the attacker itself and through `check`'s recording wrapper, and leaves
    /// the attacker as they do (the budget and the recorded intervals after each slot are the
    /// same).
    #[test]
    fn slot_interval_in_one_call_is_what_the_slot_answers_give() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(31);
        let delta = 0.001;
        for targets in [None, Some(vec![0, 2])] {
            let make = || {
                let a = Aware::new(0.2, 0.7, delta);
                match &targets {
                    Some(t) => a.with_targets(t.clone()),
                    None => a,
                }
            };
            let mut by_enum = make();
            by_enum.record();
            let mut direct = make();
            direct.record();
            let mut wrapped = Recording::new(Box::new(make()));
            let mut jammed_slots = 0;
            for k in 0..400u64 {
                // Four agents' attempts of slot k (one sometimes makes no more).
                let pending: Vec<Option<f64>> = (0..4)
                    .map(|_| {
                        (rng.random::<f64>() > 0.05)
                            .then(|| (k as f64 + rng.random::<f64>()) * delta)
                    })
                    .collect();
                let Some((agent, t)) = pending
                    .iter()
                    .enumerate()
                    .filter_map(|(i, p)| p.map(|p| (i, p)))
                    .min_by(|a, b| a.1.total_cmp(&b.1))
                else {
                    continue;
                };
                let latest = pending.iter().flatten().fold(t, |m, &p| m.max(p));
                let ctx = AttemptContext {
                    agent,
                    slot: k,
                    pending: &pending,
                };
                let knowing = k % 2 == 0;
                let want = match by_enum.frozen_answers() {
                    FrozenAnswers::Slots(s) if knowing => {
                        s.jammed_interval_knowing(&t, &ctx, &latest)
                    }
                    FrozenAnswers::Slots(s) => s.jammed_interval(&t, &ctx),
                    _ => panic!("the aware attack answers by slot"),
                };
                let latest = knowing.then_some(&latest);
                assert_eq!(
                    direct.slot_jammed_interval(&t, &ctx, latest),
                    Some(want),
                    "slot {k}"
                );
                assert_eq!(
                    wrapped.slot_jammed_interval(&t, &ctx, latest),
                    Some(want),
                    "slot {k}"
                );
                jammed_slots += usize::from(want.is_some_and(|(a, e)| a < e));
                let after = t + 0.5 * delta;
                let b = by_enum.budget(&after);
                assert_eq!(direct.budget(&after), b, "slot {k}");
                assert_eq!(wrapped.budget(&after), b, "slot {k}");
            }
            assert!(jammed_slots > 100, "the slots are jammed: {jammed_slots}");
            let until = 400.0 * delta;
            let recorded = by_enum.intervals(&until, usize::MAX);
            assert_eq!(direct.intervals(&until, usize::MAX), recorded);
            assert_eq!(wrapped.intervals(&until, usize::MAX), recorded);
        }
    }
}
