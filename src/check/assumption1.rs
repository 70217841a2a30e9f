//! An independent monitor of Assumption 1 (eq:attack-duration-condition), from the attack
//! intervals alone. It shares no code with `attack::budget` (the attackers' own token bucket):
//!
//! ```text
//! E = sup_{τ ≤ t} |Ā(τ, t)| − κ − ρ(t − τ)          Assumption 1 ⇔ E ≤ 0
//! ```
//! With the intervals merged into disjoint [aₗ, eₗ] (lengths Lₗ, prefix sums Sⱼ = Σ_{l≤j} Lₗ):
//! for fixed t, τ ↦ |Ā(τ, t)| + ρτ has slope ρ − 1 ≤ 0 inside a jam and ρ > 0 in a gap, so the
//! supremum over τ is at an interval start or at τ = t; symmetrically t ↦ |Ā(τ, t)| − ρt has
//! slope 1 − ρ ≥ 0 inside a jam and −ρ in a gap, so it is at an interval end or t = τ (for
//! ρ ≥ 1 every candidate is ≤ −κ, the value at τ = t). Hence, in one sweep,
//!
//! ```text
//! E = max(−κ, max_{i ≤ j} (Sⱼ − ρeⱼ) + (ρaᵢ − S_{i−1}) − κ)
//! ```
//! in the scenario's number type: `f64` on every run (flagging above a tolerance), exact
//! rationals on the replay of a flagged run (only those violations count).
//!
//! The intervals themselves are the attacker's record, so the monitor also checks that every
//! blocked attempt lies in a recorded interval ([`uncovered_blocked`]): a recorded schedule
//! that understates the attack cannot make the sweep pass.
use crate::attack::{Attack, AttemptContext, BudgetViolation, FrozenAnswers};
use crate::exact::Scalar;

/// The maximiser of the sweep.
#[derive(Debug, Clone, PartialEq)]
pub struct Excess<S> {
    /// E = sup |Ā(τ, t)| − κ − ρ(t − τ).
    pub value: S,
    /// (τ, t) attaining it (τ = t = 0 when no interval beats −κ).
    pub window: (S, S),
}

fn merged<S: Scalar>(intervals: &[(S, S)]) -> Vec<(S, S)> {
    let mut v: Vec<(S, S)> = intervals.iter().filter(|(a, e)| a <= e).cloned().collect();
    v.sort_by(|x, y| x.0.partial_cmp(&y.0).unwrap_or(std::cmp::Ordering::Equal));
    let mut out: Vec<(S, S)> = Vec::with_capacity(v.len());
    for (a, e) in v {
        match out.last_mut() {
            Some(last) if a <= last.1 => {
                if e > last.1 {
                    last.1 = e;
                }
            }
            _ => out.push((a, e)),
        }
    }
    out
}

/// The merge of intervals already sorted by start: what [`merged`] returns for them, without a
/// copy (a stable sort leaves sorted intervals as they are).
fn merge_sorted<S: Scalar>(intervals: &[(S, S)]) -> impl Iterator<Item = (S, S)> + '_ {
    let mut it = intervals.iter().filter(|(a, e)| a <= e).peekable();
    std::iter::from_fn(move || {
        let (a, e) = it.next()?;
        let mut end = e.clone();
        while let Some((_, e2)) = it.next_if(|(a2, _)| *a2 <= end) {
            if *e2 > end {
                end = e2.clone();
            }
        }
        Some((a.clone(), end))
    })
}

/// E for the closed intervals `intervals` (any order, overlaps allowed).
pub fn sup_excess<S: Scalar>(intervals: &[(S, S)], kappa: &S, rho: &S) -> Excess<S> {
    sweep(merged(intervals), &[], kappa, rho, &S::zero()).0
}

/// Both checks in one pass over the merged intervals: E, and the blocked attempts outside every
/// interval. Intervals in the order of their starts (every attacker records them so) are
/// merged on the fly; others are sorted first.
pub fn monitor<S: Scalar>(
    intervals: &[(S, S)],
    blocked: &[S],
    kappa: &S,
    rho: &S,
    tol: &S,
) -> (Excess<S>, Vec<S>) {
    if intervals.windows(2).all(|w| w[0].0 <= w[1].0) {
        sweep(merge_sorted(intervals), blocked, kappa, rho, tol)
    } else {
        sweep(merged(intervals), blocked, kappa, rho, tol)
    }
}

/// The sweep for E over the merged intervals `m` (disjoint, in order), and with it the blocked
/// attempts (nondecreasing) that lie in no interval, widened by `tol` on both sides: each
/// attempt is matched with the first interval whose end + tol is not before it.
fn sweep<S: Scalar>(
    m: impl IntoIterator<Item = (S, S)>,
    blocked: &[S],
    kappa: &S,
    rho: &S,
    tol: &S,
) -> (Excess<S>, Vec<S>) {
    let mut best = Excess {
        value: -kappa.clone(),
        window: (S::zero(), S::zero()),
    };
    let mut uncovered = Vec::new();
    let mut next_blocked = 0;
    let mut s_prev = S::zero();
    // max over i ≤ j of ρaᵢ − S_{i−1}, and its τ = aᵢ.
    let mut left: Option<(S, S)> = None;
    for (a, e) in m {
        let reach = e.clone() + tol.clone();
        let from = a.clone() - tol.clone();
        while let Some(t) = blocked.get(next_blocked) {
            if reach < *t {
                break;
            }
            let inside = from <= *t;
            if !inside {
                uncovered.push(t.clone());
            }
            next_blocked += 1;
        }
        let cand = rho.clone() * a.clone() - s_prev.clone();
        if left.as_ref().is_none_or(|(v, _)| cand > *v) {
            left = Some((cand, a.clone()));
        }
        let s_j = s_prev.clone() + (e.clone() - a.clone());
        if let Some((lv, tau)) = &left {
            let value = s_j.clone() - rho.clone() * e.clone() + lv.clone() - kappa.clone();
            if value > best.value {
                best = Excess {
                    value,
                    window: (tau.clone(), e),
                };
            }
        }
        s_prev = s_j;
    }
    uncovered.extend(blocked[next_blocked.min(blocked.len())..].iter().cloned());
    (best, uncovered)
}

/// The blocked attempts a recording of `intervals` can speak for: all of them, or, when the
/// recording stopped at `cap` intervals, those up to the end of the last recorded one (later
/// attempts may lie in intervals that were not recorded: flagging them would be a false
/// refutation from a capacity limit, not from the attack).
pub fn covered_prefix<'a, S: Scalar>(
    blocked: &'a [S],
    intervals: &[(S, S)],
    cap: usize,
) -> &'a [S] {
    match intervals.last() {
        Some((_, end)) if intervals.len() >= cap => {
            let k = blocked.partition_point(|t| t <= end);
            &blocked[..k]
        }
        _ => blocked,
    }
}

/// [`monitor`] for blocked times given as sorted runs (`blocked[run_starts[r]..]` up to the next
/// start, the first run from 0), in any order of the runs: E, and how many blocked times lie
/// in no interval widened by `tol` (only those ≤ `limit`, when given: [`covered_prefix`]'s cut).
/// Each run finds its first candidate interval by a search from where the last run ended
/// ([`first_not_before`]), and each time by one onward from the last time's, so the agents'
/// runs of the frozen phase need no merge into time order. For disjoint intervals in the order of
/// their starts (the lazily generated attacks) the merge is the list itself; others are merged
/// first.
pub fn monitor_runs<S: Scalar>(
    intervals: &[(S, S)],
    blocked: &[S],
    run_starts: &[usize],
    limit: Option<&S>,
    kappa: &S,
    rho: &S,
    tol: &S,
) -> (Excess<S>, usize) {
    let disjoint =
        intervals.iter().all(|(a, e)| a <= e) && intervals.windows(2).all(|w| w[0].1 < w[1].0);
    let owned;
    let m: &[(S, S)] = if disjoint {
        intervals
    } else {
        owned = merged(intervals);
        &owned
    };
    let excess = sweep(m.iter().cloned(), &[], kappa, rho, tol).0;
    let mut uncovered = 0;
    let mut from = 0;
    // The first interval whose end + tol is not before the current time.
    let mut c = 0;
    // Interval c widened by tol, [a − tol, e + tol] (none past the last interval): computed
    // when c moves, not for every time.
    let widened = |c: usize| {
        m.get(c)
            .map(|(a, e)| (a.clone() - tol.clone(), e.clone() + tol.clone()))
    };
    for to in run_starts.iter().copied().chain([blocked.len()]) {
        let run = &blocked[from.min(to)..to];
        from = to;
        let Some(first) = run.first() else { continue };
        // From where the last run ended, either way.
        c = first_not_before(m, c, first, tol);
        let mut w = widened(c);
        for t in run {
            // (a run is sorted, so the rest is past the limit too; skipping, not stopping,
            // keeps every time within the limit counted even if one were not)
            if limit.is_some_and(|l| t > l) {
                continue;
            }
            // Forward only: a run is sorted. Interval c ends before t, so the next one is the
            // first candidate: mostly the answer (one blocked time per period of a periodic
            // attack with σΔ ≫ 1), its widened end computed once for the test and for `w`.
            if matches!(&w, Some((_, hi)) if hi < t) {
                c += 1;
                w = match m.get(c) {
                    Some((a, e)) => {
                        let hi = e.clone() + tol.clone();
                        if hi < *t {
                            c = first_not_before(m, c, t, tol);
                            widened(c)
                        } else {
                            Some((a.clone() - tol.clone(), hi))
                        }
                    }
                    None => None,
                };
            }
            let inside = matches!(&w, Some((lo, _)) if lo <= t);
            uncovered += usize::from(!inside);
        }
    }
    (excess, uncovered)
}

/// The first index of an interval of `m` that does not end, widened by `tol`, before t
/// (`m.len()` if none), searched from the index `hint`: a gallop (1, 2, 4, … intervals ahead of
/// it, or back from it) and a bisection of the last step. The widened ends of disjoint
/// intervals in order are nondecreasing (a sum rounds monotonically), so "ends before t" holds
/// up to an index and not from it, and any hint gives that index. Within a run the next time's
/// index is near the last one's, and each run starts near where the previous ended (the runs
/// taken ahead of the queue come in time order): a bisection of all the intervals per run, and a
/// walk over every interval between an agent's blocked times (many for a periodic attack with
/// σΔ ≫ 1), cost more.
fn first_not_before<S: Scalar>(m: &[(S, S)], hint: usize, t: &S, tol: &S) -> usize {
    let before = |i: usize| m[i].1.clone() + tol.clone() < *t;
    let hint = hint.min(m.len());
    // Bounds with every interval before `lo` ending before t, and `hi` = m.len() or not
    // ending before t: the index is in lo..=hi.
    let (lo, hi) = if hint < m.len() && before(hint) {
        let mut lo = hint + 1;
        let mut step = 1;
        let hi = loop {
            let probe = hint + step;
            if probe >= m.len() {
                break m.len();
            }
            if !before(probe) {
                break probe;
            }
            lo = probe + 1;
            step *= 2;
        };
        (lo, hi)
    } else {
        let mut hi = hint;
        let mut step = 1;
        let lo = loop {
            let Some(probe) = hint.checked_sub(step) else {
                break 0;
            };
            if before(probe) {
                break probe + 1;
            }
            hi = probe;
            step *= 2;
        };
        (lo, hi)
    };
    lo + m[lo..hi].partition_point(|(_, e)| e.clone() + tol.clone() < *t)
}

/// Blocked attempt times (nondecreasing) that lie in no recorded interval.
pub fn uncovered_blocked<S: Scalar>(blocked: &[S], intervals: &[(S, S)], tol: &S) -> Vec<S> {
    sweep(merged(intervals), blocked, &S::zero(), &S::zero(), tol).1
}

/// An attacker wrapper that records the times of blocked attempts and keeps the inner
/// attacker's intervals (it asks for them from the start). After settling, the attempts the
/// engine passes over unanswered ([`Attack::wants_every_blocked`]: inside a Δ̂ⁱ-window that
/// already has a success, before its last attempt) are not blocked attempts of the run: no
/// output reads them, and no answer was given for them to cover.
pub struct Recording<S: Scalar> {
    inner: Box<dyn Attack<S>>,
    /// Times at which an attempt was blocked: nondecreasing, unless runs are taken
    /// ([`Recording::taking_runs`]; then sorted within each run of [`Recording::run_starts`]).
    pub blocked: Vec<S>,
    /// Take the frozen phase's jammed times as the agents' sorted runs, unmerged.
    runs: bool,
    /// Where each run after the first starts in `blocked`.
    run_starts: Vec<usize>,
    /// Times taken ahead were appended last: the next time-ordered one starts a run.
    after_ahead: bool,
    /// The inner attacker's [`Attack::wants_blocked`], asked once.
    inner_wants_blocked: bool,
}

impl<S: Scalar> Recording<S> {
    /// Wrap `inner` and ask it to keep its intervals.
    pub fn new(inner: Box<dyn Attack<S>>) -> Self {
        Self::with_buffer(inner, Vec::new())
    }

    /// [`Recording::new`], keeping the blocked times in `buffer` (cleared first): a caller
    /// that runs many replicates hands the same buffer from one to the next
    /// ([`Recording::into_buffer`]) instead of growing a new one each time.
    pub fn with_buffer(inner: Box<dyn Attack<S>>, buffer: Vec<S>) -> Self {
        Self::with_buffers(inner, buffer, Vec::new())
    }

    /// [`Recording::with_buffer`], the inner attacker keeping its intervals in `intervals`
    /// (cleared first; [`Attack::record_into`]): hand back the vector that
    /// [`Recording::take_intervals_until`] returned for the previous replicate.
    pub fn with_buffers(
        mut inner: Box<dyn Attack<S>>,
        mut buffer: Vec<S>,
        intervals: Vec<(S, S)>,
    ) -> Self {
        inner.record_into(intervals);
        buffer.clear();
        Self {
            inner_wants_blocked: inner.wants_blocked(),
            inner,
            blocked: buffer,
            runs: false,
            run_starts: Vec::new(),
            after_ahead: false,
        }
    }

    /// A time-ordered jammed attempt at t (after times taken ahead, it starts a run).
    fn push_time_ordered(&mut self, t: &S) {
        if self.after_ahead {
            self.after_ahead = false;
            self.run_starts.push(self.blocked.len());
        }
        self.blocked.push(t.clone());
    }

    /// Take the frozen phase's jammed times as the agents' sorted runs
    /// ([`Attack::takes_blocked_runs`]) instead of merged into time order: for a monitor that
    /// reads them with [`Recording::run_starts`] ([`monitor_runs`]).
    pub fn taking_runs(mut self) -> Self {
        self.runs = true;
        self
    }

    /// Where each sorted run of `blocked` after the first starts (empty: one run).
    pub fn run_starts(&self) -> &[usize] {
        &self.run_starts
    }

    /// The buffer of the blocked times, for the next [`Recording::with_buffer`].
    pub fn into_buffer(self) -> Vec<S> {
        self.blocked
    }

    /// The intervals with start ≤ `until` (at most `cap`).
    pub fn intervals_until(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.inner.intervals(until, cap)
    }

    /// [`Recording::intervals_until`], handing over the inner attacker's own vector where it
    /// keeps one ([`Attack::take_intervals`]): the last question of a run.
    pub fn take_intervals_until(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.inner.take_intervals(until, cap)
    }
}

impl<S: Scalar> Attack<S> for Recording<S> {
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }
    fn jammed(&mut self, t: &S, ctx: &AttemptContext<'_, S>) -> bool {
        let j = self.inner.jammed(t, ctx);
        if j {
            self.push_time_ordered(t);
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
        self.inner.finish(until);
    }
    fn record(&mut self) {
        self.inner.record();
    }
    fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.inner.intervals(until, cap)
    }
    fn given_in_advance(&self) -> bool {
        self.inner.given_in_advance()
    }
    fn attacked_windows(&self) -> &[u64] {
        self.inner.attacked_windows()
    }
    fn frozen_answers(&mut self) -> FrozenAnswers<'_, S> {
        self.inner.frozen_answers()
    }
    fn slot_jammed_interval(
        &mut self,
        t: &S,
        ctx: &AttemptContext<'_, S>,
        latest: Option<&S>,
    ) -> Option<Option<(S, S)>> {
        self.inner.slot_jammed_interval(t, ctx, latest)
    }
    fn frozen_target(&self, horizon: &S, at_horizon: bool) -> Option<usize> {
        self.inner.frozen_target(horizon, at_horizon)
    }
    fn drive_frozen(&mut self, attempts: &[(u64, S)], horizon: &S, at_horizon: bool) -> bool {
        self.inner.drive_frozen(attempts, horizon, at_horizon)
    }
    fn wants_blocked(&self) -> bool {
        true
    }
    /// As [`Attack::jammed`] records a jammed attempt (and the inner attacker, if it wants
    /// the jammed times, is told as `jammed` would have told it).
    fn answered_blocked(&mut self, t: &S) {
        self.push_time_ordered(t);
        if self.inner_wants_blocked {
            self.inner.answered_blocked(t);
        }
    }
    fn frozen_blocked(&mut self, times: &[S]) {
        if self.after_ahead && !times.is_empty() {
            self.after_ahead = false;
            self.run_starts.push(self.blocked.len());
        }
        self.blocked.extend_from_slice(times);
        if self.inner.wants_blocked() {
            self.inner.frozen_blocked(times);
        }
    }
    fn takes_blocked_runs(&self) -> bool {
        self.runs && !self.inner.wants_blocked()
    }
    /// The coverage check reads the jammed attempts the engine answered; after settling it
    /// need not answer the ones no output reads (unless the inner attacker wants them).
    fn wants_every_blocked(&self) -> bool {
        self.inner.wants_blocked() && self.inner.wants_every_blocked()
    }
    fn blocked_ahead(&mut self, times: &[S]) {
        self.run_starts.push(self.blocked.len());
        self.blocked.extend_from_slice(times);
        self.after_ahead = true;
    }
    fn frozen_blocked_runs(&mut self, times: &[S], bounds: &[usize]) {
        let base = self.blocked.len();
        for w in bounds.windows(2) {
            if w[0] < w[1] {
                self.run_starts.push(base + w[0]);
            }
        }
        self.blocked.extend_from_slice(times);
        // A time-ordered time after these (the engine's queue after a stretch of slots played
        // slot by slot) starts a run of its own.
        self.after_ahead = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    /// Brute force over every pair of end points (τ a start or end, t a start or end), exact.
    fn brute(
        iv: &[(BigRational, BigRational)],
        kappa: &BigRational,
        rho: &BigRational,
    ) -> BigRational {
        let mut pts: Vec<BigRational> = iv
            .iter()
            .flat_map(|(a, e)| [a.clone(), e.clone()])
            .collect();
        pts.sort();
        let mut best = -kappa.clone();
        for tau in &pts {
            for t in pts.iter().filter(|t| *t >= tau) {
                let meas: BigRational = iv
                    .iter()
                    .map(|(a, e)| {
                        let lo = a.max(tau).clone();
                        let hi = e.min(t).clone();
                        if hi > lo {
                            hi - lo
                        } else {
                            r(0, 1)
                        }
                    })
                    .sum();
                let v = meas - kappa - rho * (t - tau);
                if v > best {
                    best = v;
                }
            }
        }
        best
    }

    /// The sweep equals the brute-force supremum on disjoint schedules.
    #[test]
    fn sweep_matches_brute_force() {
        let schedules = [
            vec![(r(0, 1), r(1, 2)), (r(1, 1), r(7, 5)), (r(3, 2), r(2, 1))],
            vec![(r(1, 10), r(1, 10)), (r(1, 5), r(9, 10))],
            vec![(r(0, 1), r(3, 1))],
            vec![],
        ];
        for iv in &schedules {
            for (k, rho) in [(r(1, 5), r(4, 5)), (r(1, 10), r(1, 2)), (r(1, 1), r(3, 2))] {
                assert_eq!(
                    sup_excess(iv, &k, &rho).value,
                    brute(iv, &k, &rho),
                    "{iv:?}"
                );
            }
        }
    }

    /// The paper's periodic attack (eq:example_attacks) with κ = 2/125 = ρ(1 − ρ)/σ, ρ = 4/5,
    /// σ = 10 meets Assumption 1 with equality: the worst window is one jam, of length ρ/σ:
    /// 2/25 − 2/125 − (4/5)(2/25) = 0.
    #[test]
    fn periodic_attack_is_tight() {
        let iv: Vec<_> = (0..20)
            .map(|k| (r(k, 10) + r(1, 50), r(k + 1, 10)))
            .collect();
        let e = sup_excess(&iv, &r(2, 125), &r(4, 5));
        assert_eq!(e.value, r(0, 1));
        let e = sup_excess(&iv, &r(1, 125), &r(4, 5));
        assert_eq!(e.value, r(1, 125));
    }

    #[test]
    fn coverage() {
        let iv = vec![(1.0, 2.0), (3.0, 3.0)];
        assert!(uncovered_blocked(&[1.0, 1.5, 3.0], &iv, &0.0).is_empty());
        assert_eq!(
            uncovered_blocked(&[0.5, 2.5, 3.0, 4.0], &iv, &0.0),
            [0.5, 2.5, 4.0]
        );
    }

    #[test]
    fn a_truncated_recording_speaks_only_for_its_prefix() {
        let iv = [(1.0, 2.0), (3.0, 4.0)];
        let blocked = [1.5, 3.5, 5.0];
        // Complete recording: the attempt at 5 is uncovered (a real violation).
        assert_eq!(covered_prefix(&blocked, &iv, 10), &blocked[..]);
        assert_eq!(
            uncovered_blocked(covered_prefix(&blocked, &iv, 10), &iv, &0.0),
            vec![5.0]
        );
        // Stopped at cap = 2 intervals: nothing is known after t = 4.
        assert_eq!(covered_prefix(&blocked, &iv, 2), &blocked[..2]);
        assert!(uncovered_blocked(covered_prefix(&blocked, &iv, 2), &iv, &0.0).is_empty());
    }

    /// A system on `edges` with holds Δⁱ/1.01, γⁱ = 5 and ε = 0.02, for the recording tests.
    fn system(
        edges: &[(usize, usize)],
        x0: Vec<f64>,
        deltas: Vec<f64>,
        horizon: f64,
    ) -> Result<crate::sim::System<f64>, crate::graph::GraphError> {
        Ok(crate::sim::System {
            graph: crate::graph::Graph::from_edges(edges)?,
            x0,
            holds: deltas.iter().map(|d| d / 1.01).collect(),
            gammas: vec![5; deltas.len()],
            deltas,
            epsilon: 0.02,
            horizon,
        })
    }

    /// What `check` runs: windows recorded, on after settling to the horizon.
    fn to_the_horizon() -> crate::sim::RunOptions {
        crate::sim::RunOptions {
            record_windows: true,
            continue_after_settle: true,
            ..crate::sim::RunOptions::default()
        }
    }

    /// A recording handed the previous run's vector of intervals ([`Recording::with_buffers`])
    /// records what a fresh one records, and [`Recording::take_intervals_until`] hands over
    /// what [`Recording::intervals_until`] returns: for the lazily generated attacks and the
    /// aware one, cut at several ends and caps.
    #[test]
    fn reused_interval_buffers_record_what_fresh_ones_do() -> Result<(), crate::graph::GraphError> {
        use crate::attack::{Aware, RandomOnOff, Schedule};
        use crate::protocol::RandomizedAttempts;
        use crate::sim::simulate;
        let sys = system(
            &[(1, 2), (2, 3), (3, 1)],
            vec![0.5, -0.3, 0.1],
            vec![0.001; 3],
            2.0,
        )?;
        let opts = to_the_horizon();
        type Make = Box<dyn Fn(u64) -> Box<dyn Attack<f64>>>;
        let attacks: [(&str, Make); 3] = [
            (
                "random",
                Box::new(|s| Box::new(RandomOnOff::new(0.2, 0.8, 1587.0, 0.8, s))),
            ),
            (
                "schedule",
                Box::new(|_| {
                    let iv = (0..900).map(|k| (0.002 * k as f64, 0.002 * k as f64 + 0.0015));
                    Box::new(Schedule::new(0.2, 0.8, iv.collect()))
                }),
            ),
            ("aware", Box::new(|_| Box::new(Aware::new(0.2, 0.8, 0.001)))),
        ];
        for (name, make) in &attacks {
            // A used vector: another run's intervals, to be cleared and reused.
            let mut used = vec![(0.0, 0.5); 5000];
            for seed in 1..=3 {
                let run = |buffer: Option<Vec<(f64, f64)>>| {
                    let mut rec = match buffer {
                        Some(b) => Recording::with_buffers(make(seed), Vec::new(), b),
                        None => Recording::new(make(seed)),
                    };
                    simulate(
                        &sys,
                        RandomizedAttempts::new(seed, sys.deltas.clone()),
                        &mut rec,
                        &opts,
                    );
                    rec
                };
                let mut fresh = run(None);
                let mut reused = run(Some(std::mem::take(&mut used)));
                for (until, cap) in [(2.0, usize::MAX), (1.0, usize::MAX), (2.0, 17), (0.0, 5)] {
                    let want = fresh.intervals_until(&until, cap);
                    assert!(!want.is_empty() || until == 0.0, "{name}: the run records");
                    assert_eq!(
                        reused.intervals_until(&until, cap),
                        want,
                        "{name}, seed {seed}"
                    );
                }
                let (until, cap) = if seed == 2 {
                    (2.0, 17)
                } else {
                    (0.5, usize::MAX)
                };
                let want = fresh.intervals_until(&until, cap);
                let taken = reused.take_intervals_until(&until, cap);
                assert_eq!(taken, want, "{name}, seed {seed}: handed over");
                used = taken;
            }
        }
        Ok(())
    }

    /// The search from a hint finds the first interval not ending before t (by its definition,
    /// a linear scan from 0) from every hint, before, at and past the answer and past the end.
    #[test]
    fn search_from_any_hint_finds_the_first_interval_not_ending_before() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let grid = |k: u32| f64::from(k) / 64.0;
        for case in 0..300 {
            let mut m = Vec::new();
            let mut a = 0u32;
            for _ in 0..rng.random_range(0..40) {
                a += rng.random_range(1..4);
                let len = rng.random_range(0..3);
                m.push((grid(a), grid(a + len)));
                a += len;
            }
            let tol = grid(rng.random_range(0..2));
            for k in 0..a + 4 {
                let t = grid(k);
                let want = m.iter().position(|(_, e)| e + tol >= t).unwrap_or(m.len());
                for hint in 0..m.len() + 3 {
                    assert_eq!(
                        first_not_before(&m, hint, &t, &tol),
                        want,
                        "case {case}, t = {t}, hint {hint}"
                    );
                }
            }
        }
    }

    /// The runs monitor finds what the merged one does (E, and the count of uncovered blocked
    /// times), for blocked times cut into sorted runs handed in any order: disjoint, touching
    /// and overlapping intervals, on a grid of 1/64 so that times meet interval ends and ends
    /// ± tol exactly, with and without tolerance and with the cap's limit.
    #[test]
    fn runs_monitor_finds_what_the_merged_one_does() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let grid = |k: u32| f64::from(k) / 64.0;
        let mut uncovered_seen = 0;
        for case in 0..400 {
            let overlapping = case % 3 == 0;
            let mut iv = Vec::new();
            let mut a = 0u32;
            // Some cases with many intervals between the blocked times (long gallops).
            let count = if case % 4 == 1 { 300 } else { 30 };
            for _ in 0..rng.random_range(0..count) {
                a += if overlapping {
                    rng.random_range(0..6)
                } else {
                    rng.random_range(1..6)
                };
                let len = rng.random_range(0..5);
                iv.push((grid(a), grid(a + len)));
                if !overlapping {
                    a += len;
                }
            }
            if case % 11 == 0 {
                // An empty interval (a > e): no interval at all.
                iv.push((grid(150), grid(149)));
            }
            if case % 7 == 0 {
                // Out of the order of their starts: merged first.
                for j in (1..iv.len()).rev() {
                    iv.swap(j, rng.random_range(0..=j));
                }
            }
            let blocked: Vec<f64> = (0..rng.random_range(0..80))
                .map(|_| grid(rng.random_range(0..(a + 20).max(200))))
                .collect();
            // Runs: the times dealt to k groups, each sorted, the groups in random order.
            let k = rng.random_range(1..6);
            let mut groups = vec![Vec::new(); k];
            for &t in &blocked {
                groups[rng.random_range(0..k)].push(t);
            }
            let mut concat = Vec::new();
            let mut starts = Vec::new();
            for mut g in groups {
                g.sort_by(f64::total_cmp);
                if !concat.is_empty() {
                    starts.push(concat.len());
                }
                concat.extend(g);
            }
            let mut sorted = blocked.clone();
            sorted.sort_by(f64::total_cmp);
            let tol = grid(rng.random_range(0..2));
            let cap = if case % 5 == 0 {
                iv.len().max(1)
            } else {
                usize::MAX
            };
            let limit = iv.last().filter(|_| iv.len() >= cap).map(|l| &l.1);
            let want = monitor(&iv, covered_prefix(&sorted, &iv, cap), &0.2, &0.8, &tol);
            let got = monitor_runs(&iv, &concat, &starts, limit, &0.2, &0.8, &tol);
            assert_eq!(got.0, want.0, "case {case}: E");
            assert_eq!(got.1, want.1.len(), "case {case}: uncovered");
            uncovered_seen += want.1.len();
        }
        assert!(
            uncovered_seen > 100,
            "the cases have uncovered times to find"
        );
    }

    /// A recording taking runs (`check`'s) holds the time-ordered recording's blocked times,
    /// each of its runs sorted (the engine takes jammed attempts ahead of the queue, the frozen
    /// phase hands the agents' runs), and the runs monitor finds them all covered, as the
    /// merged monitor does on the time-ordered list. With windows, where the attempts no output
    /// reads are passed over after settling, each recording holds a part of the full list.
    #[test]
    fn recorded_runs_are_sorted_and_hold_the_time_ordered_times(
    ) -> Result<(), crate::graph::GraphError> {
        use crate::attack::{NoAttack, Periodic, RandomOnOff, Schedule};
        use crate::protocol::RandomizedAttempts;
        use crate::sim::simulate;
        // The paper's six-agent example graph, Δⁱ spread so that the agents' windows differ.
        let edges = [(1, 2), (2, 3), (3, 4), (4, 5), (5, 6), (6, 1), (1, 4)];
        let deltas: Vec<f64> = (1..=6).map(|i| 0.001 + 0.0001 * (i + 1) as f64).collect();
        let x0 = vec![0.9, -0.4, 0.6, -0.8, 0.3, -0.1];
        let sys = system(&edges, x0, deltas, 10.0)?;
        // Without windows every attempt after settling is answered; with them, the ones no
        // output reads are passed over (`Attack::wants_every_blocked`), differently by the two
        // recordings' paths, so each then holds a part of the full list.
        let every = crate::sim::RunOptions {
            record_windows: false,
            ..to_the_horizon()
        };
        type Make = Box<dyn Fn() -> Box<dyn Attack<f64>>>;
        let attacks: [(&str, Make); 4] = [
            (
                "random",
                Box::new(|| Box::new(RandomOnOff::new(0.2, 0.8, 1587.0, 0.8, 3))),
            ),
            (
                "periodic",
                Box::new(|| Box::new(Periodic::new(0.2, 0.8, 100_000.0))),
            ),
            (
                "schedule",
                Box::new(|| {
                    let iv = (0..3000).map(|k| (0.003 * k as f64, 0.003 * k as f64 + 0.002));
                    Box::new(Schedule::new(0.2, 0.8, iv.collect()))
                }),
            ),
            ("none", Box::new(|| Box::new(NoAttack::new(0.2)))),
        ];
        // Whether the sorted `part` is a sub-multiset of the sorted `whole`.
        let within = |part: &[f64], whole: &[f64]| {
            let mut w = whole.iter();
            part.iter().all(|t| w.any(|x| x == t))
        };
        let mut runs_seen = 0;
        let mut passed_over = 0;
        for (name, make) in &attacks {
            for seed in 1..=3 {
                let mut full = Vec::new();
                for (skips, opts) in [(false, every.clone()), (true, to_the_horizon())] {
                    let name = format!("{name}, seed {seed}, windows {skips}");
                    let times = || RandomizedAttempts::new(seed, sys.deltas.clone());
                    let mut ordered = Recording::new(make());
                    let mut taking = Recording::new(make()).taking_runs();
                    let a = simulate(&sys, times(), &mut ordered, &opts);
                    let b = simulate(&sys, times(), &mut taking, &opts);
                    assert_eq!(format!("{a:?}"), format!("{b:?}"), "{name}: outcomes");
                    let mut from = 0;
                    for to in taking
                        .run_starts()
                        .iter()
                        .copied()
                        .chain([taking.blocked.len()])
                    {
                        let run = &taking.blocked[from..to];
                        assert!(
                            run.windows(2).all(|w| w[0] <= w[1]),
                            "{name}: a run out of order"
                        );
                        from = to;
                    }
                    runs_seen += taking.run_starts().len();
                    let mut sorted = taking.blocked.clone();
                    sorted.sort_by(f64::total_cmp);
                    if skips {
                        assert!(within(&sorted, &full), "{name}: runs within the full list");
                        assert!(
                            within(&ordered.blocked, &full),
                            "{name}: time-ordered list within the full list"
                        );
                        passed_over += full.len() - ordered.blocked.len();
                    } else {
                        assert!(sorted == ordered.blocked, "{name}: blocked times");
                        full = sorted;
                    }
                    let iv = taking.intervals_until(&10.0, usize::MAX);
                    let (_, uncovered) = monitor_runs(
                        &iv,
                        &taking.blocked,
                        taking.run_starts(),
                        None,
                        &0.2,
                        &0.8,
                        &1e-9,
                    );
                    assert_eq!(uncovered, 0, "{name}: the runs are covered");
                    let (_, merged) = monitor(&iv, &ordered.blocked, &0.2, &0.8, &1e-9);
                    assert!(
                        merged.is_empty(),
                        "{name}: the time-ordered list is covered"
                    );
                }
            }
        }
        assert!(
            passed_over > 10_000,
            "attempts were passed over ({passed_over})"
        );
        assert!(
            runs_seen > 1000,
            "jammed attempts were taken ahead ({runs_seen} runs)"
        );
        Ok(())
    }
}
