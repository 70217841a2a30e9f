//! The window-optimal attacker: the solved worst case of one Δ̂-window (`proofs/worst-case.md`)
//! played in the simulator against one target agent.
//!
//! The target i has slots [kΔ, (k+1)Δ) (its own Δ = Δⁱ) and windows of γ slots starting at
//! wΔ̂, Δ̂ = γΔ (eq:gamma-def, eq:Delta-hat-def, eq:phi_hat_def). Every slot is cut into m cells
//! of width h = Δ/m; the bucket of Assumption 1 is kept as an integer in the units
//! u = gcd(κ, ρh, h) of the table:
//!
//! ```text
//! K = κ/u, R = ρh/u, H = h/u
//! jam cell [c_start, c_end]:  b ↦ b + R − H      (only when ≥ 0: the table never jams otherwise)
//! idle cell:                  b ↦ min(K, b + R)
//! ```
//!
//! which is exactly the token bucket b(t) of Assumption 1 (eq:attack-duration-condition) at the
//! cell boundaries: while jamming b′ = ρ − 1 < 0, idle b′ = ρ capped at κ, so after a whole cell
//! the real-time bucket is (b + R − H)·u resp. min(K, b + R)·u. Consecutive jammed cells form one
//! closed attack interval [start of the first, end of the last].
//!
//! **Rule.** At each window start wΔ̂ of the target: if b = K (full budget) the attacker plays
//! the window policy [`JamTable::jam`] on the cells of that window — jam cell c of slot s iff
//! the table says so for (s, c, b, the target's attempt of this slot is already made) — and
//! records w in [`Attack::attacked_windows`]; otherwise it idles for the whole window. So every
//! attacked window starts at full budget, the decision to attack it depends only on the past,
//! and the target's attempts are uniform in their slots and independent of that past
//! (Def:Communication): P[φ̂_w = 1 | attacked, past] = V_m, the value of the table.
//!
//! **Causality.** The attacker only uses whether the target's attempt of the current slot lies
//! before the current cell's start — knowledge it has at that instant (it is
//! communication-aware, AttackClass::CommunicationAware, and knows less than eq:wiser-h-tau-1,
//! which sees the slot's attempt times at its start). Cells are decided lazily when the engine
//! asks about a time at or after their start; all attempts before that time have been reported
//! through [`Attack::jammed`] by then.
//!
//! **After settling.** The intervals depend on the target's attempts alone, so the engine may
//! hand the attacker the target's attempts to the horizon at once ([`Attack::drive_frozen`]):
//! it decides every cell as the time-ordered queries would and then answers from the intervals
//! as [`Step`]s, agent by agent (`sim::engine::frozen`).
//!
//! **Exactness.** Decisions depend only on the integer bucket, the cell index and the comparison
//! "attempt < cell start", so f64 and exact runs decide alike (up to an attempt within rounding
//! of a cell boundary). In exact arithmetic the real-time bucket is compared with K·u… at every
//! cell boundary ([`Optimal::level_mismatches`] counts disagreements: always 0).
use super::{
    recorded_until, Attack, AttemptContext, Bucket, BudgetViolation, FrozenAnswers, Step,
    StepSource,
};
use crate::exact::{tolerance, Scalar};
use num_bigint::BigInt;
use num_rational::BigRational;
use std::fmt;
use std::sync::Arc;

/// Largest number of states γ·m·(K+1)·2 of a [`JamTable`] (one bit each: 32 MiB).
pub const MAX_TABLE_STATES: u64 = 1 << 28;

/// Why a [`JamTable`] cannot be built.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum JamTableError {
    /// γ = 0, m = 0, u ≤ 0, or R ≥ H (ρ ≥ 1).
    #[error(
        "the window policy needs γ ≥ 1 slots, m ≥ 1 cells, a unit u > 0 and refill R < drain H \
         (ρ < 1, Assumption 1); got γ = {gamma}, m = {cells}, R = {refill}, H = {cost}"
    )]
    Shape {
        /// γ.
        gamma: u64,
        /// m.
        cells: u64,
        /// R.
        refill: u64,
        /// H.
        cost: u64,
    },
    /// γ·m·(K+1)·2 > [`MAX_TABLE_STATES`].
    #[error(
        "the window policy has too many states: γ·m·(K+1)·2 > {MAX_TABLE_STATES} (use fewer \
         cells; bounds::worst_case::MAX_STATES is the solver's own, smaller limit)"
    )]
    TooLarge,
    /// The policy jams where the bucket cannot pay for the cell.
    #[error(
        "the policy jams cell {cell} of slot {slot} at bucket level {bucket} (seen = {seen}), \
         but b + R − H < 0: that cell would break Assumption 1 (eq:attack-duration-condition)"
    )]
    Inadmissible {
        /// Slot in the window.
        slot: u64,
        /// Cell in the slot.
        cell: u64,
        /// Bucket level (units).
        bucket: u64,
        /// Attempt already seen.
        seen: bool,
    },
}

/// The integer shape of a window policy: γ slots × m cells, bucket capacity K, refill R and
/// drain H per cell in units u of time, for a slot length Δ = m·H·u.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TableShape {
    /// γ, slots per window.
    pub gamma: u64,
    /// m, cells per slot.
    pub cells: u64,
    /// K = κ/u.
    pub capacity: u64,
    /// R = ρh/u.
    pub refill: u64,
    /// H = h/u.
    pub cost: u64,
    /// u > 0 (time).
    pub unit: BigRational,
}

/// A window policy as plain data: one jam bit per (slot, cell, bucket, attempt seen), with its
/// value (blocked attempt-cell tuples out of m^γ). Built by the scenario layer from the solved
/// MDP (`bounds::worst_case`); the attacker only reads it.
#[derive(Clone, PartialEq, Eq)]
pub struct JamTable {
    shape: TableShape,
    bits: Vec<u64>,
    blocked: u128,
    total: u128,
}

impl fmt::Debug for JamTable {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("JamTable")
            .field("shape", &self.shape)
            .field("blocked", &self.blocked)
            .field("total", &self.total)
            .finish_non_exhaustive()
    }
}

impl JamTable {
    /// Tabulate `jam(slot, cell, bucket, seen)` over all states; `(blocked, total)` is the
    /// policy's value (tuples out of m^γ whose attempts are all blocked).
    ///
    /// # Errors
    /// [`JamTableError`] for a degenerate shape, more than [`MAX_TABLE_STATES`] states, or a
    /// jam that the bucket cannot pay for (b + R < H). Nothing large is allocated before the
    /// size check.
    pub fn from_fn(
        shape: TableShape,
        (blocked, total): (u128, u128),
        mut jam: impl FnMut(u64, u64, u64, bool) -> bool,
    ) -> Result<Self, JamTableError> {
        let TableShape {
            gamma,
            cells,
            capacity,
            refill,
            cost,
            ..
        } = shape;
        if gamma == 0
            || cells == 0
            || refill >= cost
            || shape.unit <= BigRational::from_integer(BigInt::from(0))
        {
            return Err(JamTableError::Shape {
                gamma,
                cells,
                refill,
                cost,
            });
        }
        let states = gamma
            .checked_mul(cells)
            .and_then(|x| x.checked_mul(capacity.checked_add(1)?))
            .and_then(|x| x.checked_mul(2))
            .filter(|&x| x <= MAX_TABLE_STATES && capacity.checked_add(refill).is_some())
            .ok_or(JamTableError::TooLarge)?;
        let mut t = Self {
            bits: vec![0; states.div_ceil(64) as usize],
            shape,
            blocked,
            total,
        };
        for s in 0..gamma {
            for c in 0..cells {
                for b in 0..=capacity {
                    for seen in [false, true] {
                        if jam(s, c, b, seen) {
                            if b + refill < cost {
                                return Err(JamTableError::Inadmissible {
                                    slot: s,
                                    cell: c,
                                    bucket: b,
                                    seen,
                                });
                            }
                            let i = t.index(s, c, b, seen);
                            t.bits[i / 64] |= 1 << (i % 64);
                        }
                    }
                }
            }
        }
        Ok(t)
    }

    fn index(&self, slot: u64, cell: u64, bucket: u64, seen: bool) -> usize {
        let sh = &self.shape;
        ((((slot * sh.cells + cell) * (sh.capacity + 1) + bucket) << 1) | u64::from(seen)) as usize
    }

    /// Jam cell `cell` of slot `slot` of the window at bucket level `bucket` (units), the slot's
    /// attempt already made (`seen`) or not? `false` out of range.
    pub fn jam(&self, slot: u64, cell: u64, bucket: u64, seen: bool) -> bool {
        let sh = &self.shape;
        if slot >= sh.gamma || cell >= sh.cells || bucket > sh.capacity {
            return false;
        }
        let i = self.index(slot, cell, bucket, seen);
        self.bits[i / 64] >> (i % 64) & 1 == 1
    }

    /// From cell `cell` of slot `slot` at level `bucket`, the cells before `end` (< m) whose
    /// decision is `jam` (the attempt seen from cell `seen_from` on), each moving the level as
    /// [`Self::next_bucket`] does: the first cell whose decision is not `jam` (or `end`) and
    /// the level at its start. The states visited are in range (slot < γ, cell < m, level ≤ K).
    #[inline]
    fn run_while(
        &self,
        slot: u64,
        mut cell: u64,
        end: u64,
        mut bucket: u64,
        seen_from: u64,
        jam: bool,
    ) -> (u64, u64) {
        let sh = &self.shape;
        let (cells, levels, refill, cost, capacity) =
            (sh.cells, sh.capacity + 1, sh.refill, sh.cost, sh.capacity);
        debug_assert!(slot < sh.gamma && end <= cells && bucket <= capacity);
        // The index of (slot, cell, level 0, not seen), [`Self::index`], moved on by one cell
        // (`levels` levels of two bits) at each step instead of computed again; the cells
        // before `seen_from` (the attempt not seen) and from it (seen) in two loops, each with
        // its bit fixed.
        let mut row = ((slot * cells + cell) * levels) << 1;
        let step = levels << 1;
        for (upto, seen) in [(end.min(seen_from.max(cell)), 0), (end, 1)] {
            while cell < upto {
                let i = ((row + (bucket << 1)) | seen) as usize;
                if (self.bits[i / 64] >> (i % 64) & 1 == 1) != jam {
                    return (cell, bucket);
                }
                bucket = if jam {
                    (bucket + refill).saturating_sub(cost)
                } else {
                    (bucket + refill).min(capacity)
                };
                cell += 1;
                row += step;
            }
        }
        (cell, bucket)
    }

    /// The level after one cell: b + R − H after a jam, min(K, b + R) after an idle cell.
    pub fn next_bucket(&self, bucket: u64, jam: bool) -> u64 {
        let sh = &self.shape;
        if jam {
            // from_fn refused every jam with b + R < H.
            (bucket + sh.refill).saturating_sub(sh.cost)
        } else {
            (bucket + sh.refill).min(sh.capacity)
        }
    }

    /// The integer shape.
    pub fn shape(&self) -> &TableShape {
        &self.shape
    }
    /// γ.
    pub fn gamma(&self) -> u64 {
        self.shape.gamma
    }
    /// m.
    pub fn cells(&self) -> u64 {
        self.shape.cells
    }
    /// K, the capacity in units.
    pub fn capacity(&self) -> u64 {
        self.shape.capacity
    }
    /// κ = K·u.
    pub fn kappa(&self) -> BigRational {
        self.to_time(self.shape.capacity)
    }
    /// ρ = R/H.
    pub fn rho(&self) -> BigRational {
        BigRational::new(self.shape.refill.into(), self.shape.cost.into())
    }
    /// h = H·u, the cell width.
    pub fn cell_width(&self) -> BigRational {
        self.to_time(self.shape.cost)
    }
    /// Δ = m·h, the target's slot length.
    pub fn delta(&self) -> BigRational {
        self.cell_width() * BigRational::from_integer(self.shape.cells.into())
    }
    /// A level in units as time (b·u).
    pub fn to_time(&self, level: u64) -> BigRational {
        &self.shape.unit * BigRational::from_integer(level.into())
    }
    /// (blocked tuples, m^γ): the policy's value from a full bucket.
    pub fn value(&self) -> (u128, u128) {
        (self.blocked, self.total)
    }
    /// V_m = 1 − blocked/m^γ, the success probability of an attacked window.
    pub fn success(&self) -> BigRational {
        BigRational::from_integer(1.into())
            - BigRational::new(BigInt::from(self.blocked), BigInt::from(self.total.max(1)))
    }

    /// The largest distance between consecutive attacked windows: 1 + ⌈K/(γ·m·R)⌉. After an
    /// attacked window the bucket is ≥ 0 and each idle window refills γ·m·R units (capped at
    /// K), so a full bucket is back at the start of one of the next 1 + ⌈K/(γmR)⌉ windows.
    /// Window 0 starts full (b(0) = κ), so among windows 0..W at least ⌊(W−1)/spacing⌋ + 1
    /// are attacked: a count fixed in advance.
    pub fn max_attack_spacing(&self) -> u64 {
        let sh = &self.shape;
        let per_window = (sh.gamma * sh.cells).saturating_mul(sh.refill).max(1);
        1 + sh.capacity.div_ceil(per_window)
    }

    /// The attacked windows guaranteed among the first `windows` complete ones (see
    /// [`JamTable::max_attack_spacing`]).
    pub fn guaranteed_attacks(&self, windows: u64) -> u64 {
        if windows == 0 {
            0
        } else {
            (windows - 1) / self.max_attack_spacing() + 1
        }
    }
}

#[derive(Debug, Clone)]
struct Cell<S> {
    start: S,
    jam: bool,
}

/// The window-optimal attacker against one target (module docs).
pub struct Optimal<S> {
    table: Arc<JamTable>,
    target: usize,
    delta: S,
    h: S,
    bucket: Bucket<S>,
    unit: S,
    // The next cell to decide: (slot k of the target, cell c), and the level at its start.
    slot: u64,
    cell: u64,
    /// k mod γ, the slot's place in its window (kept, not divided per cell).
    in_window: u64,
    level: u64,
    attacking: bool,
    last: Option<Cell<S>>,
    /// Open run of jammed cells: (start a, b(a)).
    run: Option<(S, S)>,
    last_run_end: Option<S>,
    /// The target's most recent attempt (slot, time).
    target_attempt: Option<(u64, S)>,
    attacked: Vec<u64>,
    tol: S,
    violations: Vec<BudgetViolation<S>>,
    intervals_done: u64,
    recording: bool,
    recorded: Vec<(S, S)>,
    mismatches: u64,
    /// Take the cells of an idle window a slot at a time (`decide_until`); off only in the
    /// tests that compare it with the cell-by-cell loop.
    fast_forward: bool,
    /// While [`Attack::drive_frozen`] decides the cells: the closed runs as [`Step`]s.
    recording_steps: Option<Vec<Step<S>>>,
    /// After it: every interval to the horizon as steps, the end marker last, and the next one
    /// to hand over ([`StepSource::next_steps`]).
    frozen_steps: Vec<Step<S>>,
    frozen_next: usize,
    /// Driven to the horizon: the answers are `frozen_steps` ([`FrozenAnswers::Steps`]).
    driven: bool,
}

/// The most cells [`Attack::drive_frozen`] decides ahead (more: the engine asks in time order).
const MAX_DRIVEN_CELLS: f64 = (1u64 << 21) as f64;

impl<S> fmt::Debug for Optimal<S> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.debug_struct("Optimal")
            .field("table", &self.table)
            .field("target", &self.target)
            .field("slot", &self.slot)
            .field("cell", &self.cell)
            .field("level", &self.level)
            .finish_non_exhaustive()
    }
}

impl<S: Scalar> Optimal<S> {
    /// The attacker following `table` against agent `target` (0-based), whose slot length is
    /// the table's Δ. The bucket starts full.
    pub fn new(table: Arc<JamTable>, target: usize) -> Self {
        let kappa = S::from_ratio(&table.kappa());
        let rho = S::from_ratio(&table.rho());
        Self {
            delta: S::from_ratio(&table.delta()),
            h: S::from_ratio(&table.cell_width()),
            unit: S::from_ratio(&table.shape().unit),
            bucket: Bucket::new(kappa, rho),
            level: table.capacity(),
            table,
            target,
            slot: 0,
            cell: 0,
            in_window: 0,
            attacking: false,
            last: None,
            run: None,
            last_run_end: None,
            target_attempt: None,
            attacked: Vec::new(),
            tol: S::tolerance(tolerance::BUDGET_ABS),
            violations: Vec::new(),
            intervals_done: 0,
            recording: false,
            recorded: Vec::new(),
            mismatches: 0,
            fast_forward: true,
            recording_steps: None,
            frozen_steps: Vec::new(),
            frozen_next: 0,
            driven: false,
        }
    }

    /// Cells at whose boundary the real-time bucket differed from the integer level ·u (checked
    /// in exact arithmetic only; always 0).
    pub fn level_mismatches(&self) -> u64 {
        self.mismatches
    }

    /// The start of cell c of slot k: kΔ + c·h (kΔ itself for c = 0, so that the grid meets the
    /// engine's slot and window boundaries exactly).
    fn cell_start(&self, k: u64, c: u64) -> S {
        let slot_start = S::from_i64(k as i64) * self.delta.clone();
        if c == 0 {
            slot_start
        } else {
            slot_start + S::from_i64(c as i64) * self.h.clone()
        }
    }

    /// The bucket at `t` from the closed intervals and the open run.
    fn bucket_at(&self, t: &S) -> S {
        match &self.run {
            Some((a, b_a)) => self.bucket.during(b_a, a, t),
            None => self.bucket.at(t),
        }
    }

    fn close_run(&mut self, end: S) {
        if let Some((a, b_a)) = self.run.take() {
            if let Some(steps) = &mut self.recording_steps {
                // (the bucket is as it was when the run opened: only closing a run moves it)
                steps.push(Step::after(&self.bucket, a.clone(), end.clone(), b_a));
            }
            let b = self.bucket.jam(&a, &end);
            if b < -self.tol.clone() {
                self.violations.push(BudgetViolation {
                    time: end.clone(),
                    budget: b,
                    interval: self.intervals_done,
                });
            }
            self.intervals_done += 1;
            if self.recording {
                self.recorded.push((a, end.clone()));
            }
            self.last_run_end = Some(end);
        }
    }

    /// How many of slot k's cells c, c + 1, …, cells − 1 start at or before `t` (strictly
    /// before when `strict`), given that cell c does: the starts kΔ + c·h are nondecreasing in
    /// c (a fixed kΔ plus a rounded c·h, and rounding is monotone), so those cells are a prefix.
    fn idle_cells_by(&self, k: u64, c: u64, cells: u64, t: &S, strict: bool) -> u64 {
        let starts_by = |j: u64| {
            let start = self.cell_start(k, j);
            !(start > *t || (strict && start == *t))
        };
        // Cells c..c + lo start by t; c + hi does not (or is past the slot).
        let (mut lo, mut hi) = (1, cells - c);
        if starts_by(c + hi - 1) {
            return hi;
        }
        hi -= 1;
        while lo < hi {
            let mid = lo + (hi - lo) / 2;
            if starts_by(c + mid) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        lo
    }

    /// In an attacked window: decide slot k's cells c, c + 1, … (slot `s` of the window) that
    /// start at or before `t` (strictly before when `strict`), cell c (starting at `start`)
    /// being due, as [`Self::decide_until`] does one by one. Leaves the next cell to decide.
    ///
    /// Those cells are a prefix of the slot's rest, and the ones after the target's attempt of
    /// slot k (seen) a suffix of them, both found by bisection over the nondecreasing starts
    /// ([`Self::idle_cells_by`]). In between, a cell's decision needs only the table and the
    /// integer level; its start only where a jammed run opens or closes (a jam with no run
    /// open, an idle cell with one open: every other cell leaves the run as it is), and for
    /// the last cell decided.
    fn attacked_cells_by(&mut self, k: u64, c: u64, s: u64, start: S, t: &S, strict: bool) {
        let cells = self.table.cells();
        let end = c + self.idle_cells_by(k, c, cells, t, strict);
        let seen_from = match &self.target_attempt {
            Some((ks, x)) if *ks == k => self.first_start_after(k, c, end, &start, x),
            _ => end,
        };
        // From cell j at `level`: cells whose decision leaves the run as it is are taken in
        // the table alone; at the first that opens or closes one (or at `end`), back here.
        let (mut j, mut level) = (c, self.level);
        loop {
            let open = self.run.is_some();
            (j, level) = self.table.run_while(s, j, end, level, seen_from, open);
            if j == end {
                break;
            }
            // Cell j's decision is !open: a jammed run opens at its start, or the open one
            // closes there.
            let at = if j == c {
                start.clone()
            } else {
                self.cell_start(k, j)
            };
            self.cell_decided(&at, !open);
            level = self.table.next_bucket(level, !open);
            j += 1;
        }
        // The last cell's decision is the run's state after it (a cell that left the run as
        // it was has the decision "open").
        let jam = self.run.is_some();
        let last = end - 1;
        let last_start = if last == c {
            start
        } else {
            self.cell_start(k, last)
        };
        self.level = level;
        self.last = Some(Cell {
            start: last_start,
            jam,
        });
        self.move_to_cell(s, end);
    }

    /// The first of slot k's cells c..end (cell c starting at `start`) that starts after `x`
    /// (`end` if none): the cells whose start is after x are a suffix, as the starts do not
    /// decrease.
    fn first_start_after(&self, k: u64, c: u64, end: u64, start: &S, x: &S) -> u64 {
        if *x < *start {
            return c;
        }
        let after = |j: u64| *x < self.cell_start(k, j);
        // Cell lo does not start after x; cell hi does (or hi = end).
        let (mut lo, mut hi) = (c, end);
        while hi - lo > 1 {
            let mid = lo + (hi - lo) / 2;
            if after(mid) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        hi
    }

    /// Whether some cell starts exactly at `t` (its slot is within one of ⌊t/Δ⌋, as the cells'
    /// starts are kΔ + c·h rounded).
    fn starts_a_cell_at(&self, t: &S) -> bool {
        let cells = self.table.cells();
        let q = (t.to_f64() / self.delta.to_f64()).floor();
        if !(0.0..1e15).contains(&q) {
            return false;
        }
        let k0 = q as u64;
        (k0.saturating_sub(1)..=k0 + 1).any(|k| {
            // The first of slot k's cells that starts at or after t.
            let (mut lo, mut hi) = (0, cells);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if self.cell_start(k, mid) < *t {
                    lo = mid + 1;
                } else {
                    hi = mid;
                }
            }
            lo < cells && self.cell_start(k, lo) == *t
        })
    }

    /// Decide every cell that starts at or before `t` (strictly before when `strict`).
    fn decide_until(&mut self, t: &S, strict: bool) {
        let gamma = self.table.gamma();
        let cells = self.table.cells();
        loop {
            let (k, c) = (self.slot, self.cell);
            let start = self.cell_start(k, c);
            if start > *t || (strict && start == *t) {
                return;
            }
            if S::EXACT
                && self.bucket_at(&start) != self.unit.clone() * S::from_i64(self.level as i64)
            {
                self.mismatches += 1;
            }
            let s = self.in_window;
            debug_assert_eq!(s, k % gamma);
            if c == 0 && s == 0 {
                self.attacking = self.level == self.table.capacity();
                if self.attacking {
                    self.attacked.push(k / gamma);
                }
            }
            if !self.attacking && !S::EXACT && self.fast_forward {
                // An idle window: every cell is idle. Take the rest of this slot's cells that
                // start by t at once (their starts kΔ + c·h grow with c, so those that do are
                // a prefix, found by bisection): the first closes the open run, the level
                // refills by R per cell, and the last one is the last decided cell.
                let m = self.idle_cells_by(k, c, cells, t, strict);
                self.close_run(start);
                let refill = m.saturating_mul(self.table.shape().refill);
                self.level = self.level.saturating_add(refill).min(self.table.capacity());
                let last = c + m - 1;
                self.last = Some(Cell {
                    start: self.cell_start(k, last),
                    jam: false,
                });
                self.move_to_cell(s, last + 1);
                continue;
            }
            if self.attacking && !S::EXACT && self.fast_forward {
                self.attacked_cells_by(k, c, s, start, t, strict);
                continue;
            }
            let jam = self.attacking && {
                let seen = matches!(&self.target_attempt, Some((ks, x)) if *ks == k && *x < start);
                self.table.jam(s, c, self.level, seen)
            };
            self.cell_decided(&start, jam);
            self.level = self.table.next_bucket(self.level, jam);
            self.last = Some(Cell { start, jam });
            self.move_to_cell(s, c + 1);
        }
    }

    /// A cell starting at `start` is decided: a jammed one opens a run (if none is open), an
    /// idle one closes the open run.
    #[inline]
    fn cell_decided(&mut self, start: &S, jam: bool) {
        if jam {
            if self.run.is_none() {
                let b_a = self.bucket.at(start);
                self.run = Some((start.clone(), b_a));
            }
        } else {
            self.close_run(start.clone());
        }
    }

    /// The next cell to decide is cell c of the current slot (place `s` in its window), or,
    /// when c is past the slot's last cell, the first cell of the next slot.
    #[inline]
    fn move_to_cell(&mut self, s: u64, c: u64) {
        if c == self.table.cells() {
            self.slot += 1;
            self.in_window = if s + 1 == self.table.gamma() {
                0
            } else {
                s + 1
            };
            self.cell = 0;
        } else {
            self.cell = c;
        }
    }
}

impl<S: Scalar> Attack<S> for Optimal<S> {
    fn kind(&self) -> &'static str {
        "optimal"
    }
    fn jammed(&mut self, t: &S, ctx: &AttemptContext<'_, S>) -> bool {
        // Cells starting at or before t do not depend on this attempt (it is not before their
        // start); decide them before it replaces the target's previous attempt.
        self.decide_until(t, false);
        if ctx.agent == self.target {
            self.target_attempt = Some((ctx.slot, t.clone()));
        }
        // t lies in the last decided cell [start, next start]; the end of the previous jammed
        // run is also in the closed interval.
        matches!(&self.last, Some(cell) if cell.jam && cell.start <= *t)
            || matches!(&self.last_run_end, Some(e) if e == t)
    }
    fn budget(&mut self, t: &S) -> S {
        self.decide_until(t, false);
        self.bucket_at(t)
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
        std::mem::take(&mut self.violations)
    }
    fn finish(&mut self, until: &S) {
        // No new interval starts at the end of the run.
        self.decide_until(until, true);
        if self.run.is_some() {
            // The open run ends with the last decided cell.
            let end = self.cell_start(self.slot, self.cell);
            self.close_run(end);
        }
    }
    fn record(&mut self) {
        self.recording = true;
    }
    fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        recorded_until(&self.recorded, until, cap)
    }
    fn attacked_windows(&self) -> &[u64] {
        &self.attacked
    }
    fn frozen_answers(&mut self) -> FrozenAnswers<'_, S> {
        if self.driven {
            FrozenAnswers::Steps(self)
        } else {
            FrozenAnswers::InOrder
        }
    }
    /// Not where a cell starts exactly at the horizon with no query there certain (a query
    /// there decides that cell, `finish` does not, and one may come or not), in exact
    /// arithmetic (the bucket is compared with the level at every cell,
    /// `Optimal::level_mismatches`), in the tests' cell-by-cell runs, once driven, or beyond
    /// [`MAX_DRIVEN_CELLS`] cells.
    fn frozen_target(&self, horizon: &S, queried_at_horizon: bool) -> Option<usize> {
        let cells_left = (horizon.to_f64() / self.delta.to_f64() - self.slot as f64 + 1.0)
            * self.table.cells() as f64;
        let exact = !S::EXACT
            && self.fast_forward
            && !self.driven
            && cells_left <= MAX_DRIVEN_CELLS
            && (queried_at_horizon || !self.starts_a_cell_at(horizon));
        exact.then_some(self.target)
    }
    /// The cells are decided as the time-ordered queries decide them: a cell's decision reads
    /// only the target's attempts before its start, which [`Attack::jammed`] reports before it
    /// decides the cells after them; the other agents' queries and [`Attack::budget`] only
    /// decide cells earlier, which changes no decision. So the target's attempts to the
    /// horizon, then every cell starting before it (as [`Attack::finish`] decides them), give
    /// the intervals, the attacked windows and the violations of the in-order run. A query at
    /// t then reads the first interval ending at or after t ([`Step`]): jammed iff it starts
    /// by t, which is what `jammed` answers after deciding the cells starting by t (the last of
    /// them jammed, or t the end of the run just closed); b(t) by the bucket's own formulas.
    ///
    /// A cell starting exactly at the horizon is decided by a query there, not by `finish`:
    /// here iff `queried_at_horizon` ([`Attack::frozen_target`] refuses the other case).
    fn drive_frozen(
        &mut self,
        attempts: &[(u64, S)],
        horizon: &S,
        queried_at_horizon: bool,
    ) -> bool {
        if self.frozen_target(horizon, queried_at_horizon).is_none() {
            return false;
        }
        self.recording_steps = Some(Vec::new());
        for (k, t) in attempts {
            self.decide_until(t, false);
            self.target_attempt = Some((*k, t.clone()));
        }
        // (as a query at the horizon, then `finish`, decide)
        self.decide_until(horizon, !queried_at_horizon);
        let mut steps = self.recording_steps.take().unwrap_or_default();
        // The run still open ends where `finish` will close it: at the next cell's start,
        // after the horizon.
        let (last_end, b_end) = match &self.run {
            Some((a, b_a)) => {
                let end = self.cell_start(self.slot, self.cell);
                let b = self.bucket.during(b_a, a, &end);
                steps.push(Step::after(
                    &self.bucket,
                    a.clone(),
                    end.clone(),
                    b_a.clone(),
                ));
                (end, b)
            }
            None => (self.bucket.last_end().clone(), self.bucket.b_end().clone()),
        };
        steps.push(Step {
            a: S::far_future(),
            end: S::far_future(),
            b_a: self.bucket.kappa().clone(),
            last_end,
            b_end,
        });
        self.frozen_steps = steps;
        self.frozen_next = 0;
        self.driven = true;
        true
    }
}

/// The intervals decided by [`Attack::drive_frozen`], handed over in order.
impl<S: Scalar> StepSource<S> for Optimal<S> {
    fn next_steps(&mut self, until: &S, max: usize, out: &mut Vec<Step<S>>) -> bool {
        let limit = out.len() + max;
        while out.len() < limit {
            let Some(step) = self.frozen_steps.get(self.frozen_next) else {
                return true;
            };
            self.frozen_next += 1;
            let covers = step.end > *until || self.frozen_next == self.frozen_steps.len();
            out.push(step.clone());
            if covers {
                return true;
            }
        }
        false
    }
    fn bucket(&self) -> &Bucket<S> {
        &self.bucket
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    /// γ = 1, m = 2, K = 2, R = 1, H = 2, u = 1/4: κ = 1/2, ρ = 1/2, h = 1/2, Δ = 1.
    fn shape() -> TableShape {
        TableShape {
            gamma: 1,
            cells: 2,
            capacity: 2,
            refill: 1,
            cost: 2,
            unit: r(1, 4),
        }
    }

    #[test]
    fn inadmissible_jams_are_refused() {
        // Jamming at b = 0 would need b + R − H = −1 ≥ 0.
        let e = JamTable::from_fn(shape(), (0, 2), |_, _, _, _| true).unwrap_err();
        assert!(
            matches!(e, JamTableError::Inadmissible { bucket: 0, .. }),
            "{e}"
        );
        let t = JamTable::from_fn(shape(), (0, 2), |_, _, b, seen| !seen && b >= 1).unwrap();
        assert_eq!(
            (t.kappa(), t.rho(), t.cell_width(), t.delta()),
            (r(1, 2), r(1, 2), r(1, 2), r(1, 1))
        );
        assert_eq!(
            (
                t.next_bucket(2, true),
                t.next_bucket(1, false),
                t.next_bucket(2, false)
            ),
            (1, 2, 2)
        );
        // ⌈K/(γmR)⌉ = ⌈2/2⌉ = 1: attacked windows at most 2 apart; 5 windows hold ≥ 3.
        assert_eq!((t.max_attack_spacing(), t.guaranteed_attacks(5)), (2, 3));
        let e = JamTable::from_fn(
            TableShape {
                refill: 2,
                ..shape()
            },
            (0, 2),
            |_, _, _, _| false,
        );
        assert!(matches!(e, Err(JamTableError::Shape { .. })));
    }

    /// By hand: jam while the target's attempt is unseen and the bucket pays.
    /// Slot 0 (full, attacked): cells [0, 1/2] and [1/2, 1] jammed (b: 2 → 1 → 0), the attempt at
    /// 3/4 is blocked. Slot 1 (b = 0 ≠ K): idle (b → 1 → 2), the attempt at 5/4 gets through.
    /// Slot 2 (full, attacked): the attempt at 21/10 lies in the jammed cell [2, 5/2]; after it
    /// the cell [5/2, 3] is idle.
    #[test]
    fn follows_the_table_by_hand() {
        let t = JamTable::from_fn(shape(), (0, 2), |_, _, b, seen| !seen && b >= 1).unwrap();
        let mut a = Optimal::<BigRational>::new(Arc::new(t), 0);
        a.record();
        let mut ask = |slot: u64, t: BigRational| {
            let pending = [Some(t.clone())];
            a.jammed(
                &t,
                &AttemptContext {
                    agent: 0,
                    slot,
                    pending: &pending,
                },
            )
        };
        assert!(ask(0, r(3, 4)));
        assert!(!ask(1, r(5, 4)));
        assert!(ask(2, r(21, 10)));
        // b(2) = min(κ, 0 + ρ·1) = 1/2; jamming drains at 1 − ρ = 1/2: b(21/10) = 1/2 − 1/20,
        // b(5/2) = 1/4 = level 1 · u.
        assert_eq!(a.budget(&r(21, 10)), r(9, 20));
        assert_eq!(a.budget(&r(5, 2)), r(1, 4));
        a.finish(&r(3, 1));
        assert_eq!(
            a.intervals(&r(3, 1), 10),
            vec![(r(0, 1), r(1, 1)), (r(2, 1), r(5, 2))]
        );
        assert_eq!(a.attacked_windows(), &[0, 2]);
        assert_eq!(a.level_mismatches(), 0);
        assert!(a.take_violations().is_empty());
    }

    /// The first cell starting after a time, by bisection, is the first a scan finds: every
    /// slot range c..end of a 64-cell slot, times at cell starts (the attacker's own values),
    /// just before and after them, and between. (In a run the attacked cells are decided after
    /// the target's attempt is reported only if they start after it, so the bisection is not
    /// reached through `jammed`: this is its test.)
    #[test]
    fn the_first_cell_after_a_time_is_the_first_a_scan_finds() {
        let shape = TableShape {
            gamma: 2,
            cells: 64,
            capacity: 100,
            refill: 1,
            cost: 3,
            unit: r(1, 19_200),
        };
        let a = Optimal::<f64>::new(
            Arc::new(JamTable::from_fn(shape, (0, 1), |_, _, _, _| false).unwrap()),
            0,
        );
        let mut checked = 0;
        for k in [0u64, 1, 7, 1_000_003] {
            for c in 0..64 {
                for end in c + 1..=64 {
                    let start = a.cell_start(k, c);
                    for j in c..end {
                        let at = a.cell_start(k, j);
                        for x in [at, at.next_down(), at.next_up(), at + 0.3 * (a.h)] {
                            let want = (c..end).find(|&i| x < a.cell_start(k, i)).unwrap_or(end);
                            assert_eq!(
                                a.first_start_after(k, c, end, &start, &x),
                                want,
                                "k {k} c {c} end {end} x {x}"
                            );
                            checked += 1;
                        }
                    }
                }
            }
        }
        assert!(checked > 100_000);
    }

    /// The idle windows taken a slot at a time give what the cell-by-cell loop gives: random
    /// admissible tables (jams only where the bucket pays, attacked or idle windows by the
    /// level at their start), several agents' attempts at random times, on the cell grid and
    /// between cells, budgets asked in between and a strict finish (at a slot start or at a
    /// cell start inside the next slot): every answer, budget,
    /// interval, attacked window and violation is the same, f64 for f64.
    #[test]
    fn idle_windows_taken_at_once_decide_what_cells_one_by_one_do() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        for case in 0..60 {
            let cells = [1, 2, 5, 16, 64][case % 5];
            let shape = TableShape {
                gamma: rng.random_range(1..4),
                cells,
                capacity: rng.random_range(3..40),
                refill: 1,
                cost: rng.random_range(2..5),
                unit: r(1, rng.random_range(50..400)),
            };
            let p = rng.random_range(0.2..0.9);
            let bits: Vec<bool> = (0..4096).map(|_| rng.random_bool(p)).collect();
            let (refill, cost) = (shape.refill, shape.cost);
            let table = JamTable::from_fn(shape.clone(), (0, 1), |s, c, b, seen| {
                b + refill >= cost
                    && bits[((s * 64 + c) * 7 + b * 2 + u64::from(seen)) as usize % 4096]
            })
            .unwrap();
            let table = Arc::new(table);
            let delta = <f64 as crate::exact::Scalar>::from_ratio(&table.delta());
            let mut fast = Optimal::<f64>::new(table.clone(), 0);
            let mut slow = Optimal::<f64>::new(table, 0);
            slow.fast_forward = false;
            fast.record();
            slow.record();
            let (agents, slots) = (3usize, 300u64);
            let mut t = 0.0f64;
            for k in 0..slots {
                // A fifth of the attempts exactly at a cell start (the attacker's own f64
                // value, so that a time equals a cell's start).
                let mut times: Vec<f64> = (0..agents)
                    .map(|_| {
                        if rng.random_bool(0.2) {
                            fast.cell_start(k, rng.random_range(0..cells))
                        } else {
                            (k as f64 + rng.random::<f64>()) * delta
                        }
                    })
                    .collect();
                times.sort_by(f64::total_cmp);
                for (j, &x) in times.iter().enumerate() {
                    if x < t {
                        continue;
                    }
                    t = x;
                    let pending: Vec<Option<f64>> = times.iter().map(|&y| Some(y)).collect();
                    let ctx = AttemptContext {
                        agent: j,
                        slot: k,
                        pending: &pending,
                    };
                    assert_eq!(
                        fast.jammed(&x, &ctx),
                        slow.jammed(&x, &ctx),
                        "case {case} t {x}"
                    );
                    // The same cells decided, to the last one.
                    let state = |a: &Optimal<f64>| {
                        let last = a.last.as_ref().map(|c| (c.start, c.jam));
                        (a.slot, a.cell, a.level, a.attacking, last, a.run)
                    };
                    assert_eq!(state(&fast), state(&slow), "case {case} t {x}");
                    if rng.random_bool(0.1) {
                        assert_eq!(fast.budget(&x), slow.budget(&x), "case {case} t {x}");
                    }
                }
            }
            // The run ends at a cell start inside the next slot (half the cases) or at its
            // start: a strict finish leaves that cell undecided.
            let h = <f64 as crate::exact::Scalar>::from_ratio(&fast.table.cell_width());
            let j = if case % 2 == 0 {
                rng.random_range(0..cells)
            } else {
                0
            };
            let end = if j == 0 {
                slots as f64 * delta
            } else {
                slots as f64 * delta + j as f64 * h
            };
            fast.finish(&end);
            slow.finish(&end);
            assert_eq!(
                fast.intervals(&end, 1 << 20),
                slow.intervals(&end, 1 << 20),
                "case {case}"
            );
            assert_eq!(
                fast.attacked_windows(),
                slow.attacked_windows(),
                "case {case}"
            );
            let (vf, vs) = (fast.take_violations(), slow.take_violations());
            assert_eq!(
                vf.iter()
                    .map(|v| (v.time, v.budget, v.interval))
                    .collect::<Vec<_>>(),
                vs.iter()
                    .map(|v| (v.time, v.budget, v.interval))
                    .collect::<Vec<_>>()
            );
            assert_eq!(
                (fast.slot, fast.cell, fast.level),
                (slow.slot, slow.cell, slow.level)
            );
            assert!(
                !slow.attacked_windows().is_empty(),
                "case {case}: some window is attacked"
            );
        }
    }
}
