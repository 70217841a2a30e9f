//! The event queue: one slot per (kind, agent), so rescheduling an event (a new crossing time, a
//! cancelled hold expiry) is a key update, not a stale entry. Slots are numbered kind · n + agent,
//! so comparing (time, slot) orders same-time events by kind, then agent: the engine's
//! deterministic tie-break. Three layouts, by size:
//! - at most 64 slots per part (such as the paper's 6 agents): two flat arrays scanned for their
//!   minimum (attempts, rescheduled at every event, apart from the rest), which beats a heap at
//!   that size;
//! - beyond that, an indexed 4-ary heap (O(log n) per operation, with half the levels of a
//!   binary heap);
//! - from [`PREFETCH_FROM`] attempt slots, where the heap no longer fits a core's caches, the
//!   attempts go to a calendar queue ([`Calendar`]: days of ≈ 1024 entries; the current day
//!   sorted once, [`SortedDay`], the next days in unsorted buckets, later times in an overflow
//!   heap without a position index, [`RootHeap`]), so that an attempt rescheduled a slot ahead
//!   is an append, not a sift through ≈ 10 levels of a 10⁶-entry heap, and taking the head is a
//!   pop; the rest (window starts, hold expiries, ends of gⁱ, crossings) go to a calendar of
//!   the same days with a position index ([`DayHeap`]: the current day in a small indexed
//!   heap, the next days in buckets, later times in an indexed overflow heap), whose current
//!   day follows the attempts' so that an expiry a few days ahead is filed in a bucket.
//!
//! Every layout pops the same sequence: (time, slot) is a strict total order, so the head is
//! unique (`large_queue_agrees_with_the_indexed_heap` checks it under random operations).
use crate::exact::Scalar;

const NONE: u32 = u32::MAX;

/// Where a slot lies against the hot range `lo..hi` of [`EventQueue::new`]: in it, below it or
/// above it. A caller that knows it (the engine, from an event's kind) passes it to the `_in`
/// operations, so that the small queue picks its part without comparing the slot with both
/// ends of the range; every layout gives the same results as the plain operations.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Part {
    /// `lo ≤ slot < hi`.
    Hot,
    /// `slot < lo`.
    Below,
    /// `slot ≥ hi`.
    Above,
}

#[derive(Debug, Clone)]
pub(crate) struct Heap<S, const ARITY: usize = 4> {
    /// (time, slot), an ARITY-ary min-heap (4); keys
    /// inline so that sifting touches contiguous memory.
    heap: Vec<(S, u32)>,
    pos: Vec<u32>,
}

/// [`less`] without short-circuits for floats (three compares, no branch); exact numbers keep
/// the short-circuit, whose comparisons are the expensive part.
#[inline(always)]
fn less_hot<S: Scalar>(a: &(S, u32), b: &(S, u32)) -> bool {
    if S::EXACT {
        less(a, b)
    } else {
        (a.0 < b.0) | ((a.0 == b.0) & (a.1 < b.1))
    }
}

#[inline]
fn less<S: Scalar>(a: &(S, u32), b: &(S, u32)) -> bool {
    // Times are never NaN, so the partial order is total here.
    a.0 < b.0 || (a.1 < b.1 && a.0 == b.0)
}

impl<S: Scalar, const ARITY: usize> Heap<S, ARITY> {
    pub(crate) fn new(slots: usize) -> Self {
        Self {
            heap: Vec::with_capacity(slots),
            pos: vec![NONE; slots],
        }
    }

    fn sift_up(&mut self, i: usize) {
        let pos = &mut self.pos;
        sift_up::<S, ARITY>(&mut self.heap, i, |slot, i| pos[slot as usize] = i as u32);
    }

    fn sift_down(&mut self, i: usize) {
        let pos = &mut self.pos;
        sift_down::<S, ARITY>(&mut self.heap, i, |slot, i| pos[slot as usize] = i as u32);
    }

    /// Schedule (or reschedule) `slot` at `t`.
    #[inline]
    pub(crate) fn set(&mut self, slot: usize, t: S) {
        let p = self.pos[slot];
        if p == NONE {
            self.heap.push((t, slot as u32));
            let i = self.heap.len() - 1;
            self.sift_up(i);
        } else {
            let p = p as usize;
            let up = t < self.heap[p].0;
            self.heap[p].0 = t;
            if up {
                self.sift_up(p);
            } else {
                self.sift_down(p);
            }
        }
    }

    /// Cancel `slot` if scheduled.
    #[inline]
    pub(crate) fn remove(&mut self, slot: usize) {
        let p = self.pos[slot];
        if p == NONE {
            return;
        }
        self.pos[slot] = NONE;
        let last = self.heap.pop().expect("non-empty");
        let i = p as usize;
        if i < self.heap.len() {
            let moved = last.1 as usize;
            self.heap[i] = last;
            self.sift_up(i);
            let j = self.pos[moved] as usize;
            self.sift_down(j);
        }
    }

    /// The earliest (time, slot).
    #[inline]
    pub(crate) fn peek(&self) -> Option<(&S, usize)> {
        self.heap.first().map(|(t, s)| (t, *s as usize))
    }

    /// The time `slot` is scheduled at, if it is.
    #[inline]
    pub(crate) fn key(&self, slot: usize) -> Option<&S> {
        let p = self.pos[slot];
        (p != NONE).then(|| &self.heap[p as usize].0)
    }

    /// Remove and return the earliest slot.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<(S, usize)> {
        let last = self.heap.pop()?;
        let top = if self.heap.is_empty() {
            last
        } else {
            let top = std::mem::replace(&mut self.heap[0], last);
            self.sift_down(0);
            top
        };
        self.pos[top.1 as usize] = NONE;
        Some((top.0, top.1 as usize))
    }
}

/// Move the entry at `i` of an ARITY-ary min-heap up to its place, telling `place` the new
/// position of every entry it moves (itself included): the sift of the indexed heaps.
#[inline(always)]
fn sift_up<S: Scalar, const ARITY: usize>(
    heap: &mut [(S, u32)],
    mut i: usize,
    mut place: impl FnMut(u32, usize),
) {
    while i > 0 {
        let parent = (i - 1) / ARITY;
        if !less(&heap[i], &heap[parent]) {
            break;
        }
        heap.swap(i, parent);
        place(heap[i].1, i);
        i = parent;
    }
    place(heap[i].1, i);
}

/// Move the entry at `i` of an ARITY-ary min-heap down to its place, as [`sift_up`].
#[inline(always)]
fn sift_down<S: Scalar, const ARITY: usize>(
    heap: &mut [(S, u32)],
    mut i: usize,
    mut place: impl FnMut(u32, usize),
) {
    let len = heap.len();
    loop {
        let first = ARITY * i + 1;
        if first >= len {
            break;
        }
        let c = least_child::<S, ARITY>(heap, first, len);
        if !less(&heap[c], &heap[i]) {
            break;
        }
        heap.swap(i, c);
        place(heap[i].1, i);
        i = c;
    }
    place(heap[i].1, i);
}

/// One bit per slot: which slots are queued (1 bit where a position index takes 4 bytes, so
/// that "is it queued?" usually stays in cache at n = 10⁶).
#[derive(Debug, Clone)]
struct Presence(Vec<u64>);

impl Presence {
    fn new(slots: usize) -> Self {
        Self(vec![0; slots.div_ceil(64)])
    }

    #[inline(always)]
    fn get(&self, slot: usize) -> bool {
        self.0[slot / 64] >> (slot % 64) & 1 == 1
    }

    #[inline(always)]
    fn set(&mut self, slot: usize, on: bool) {
        let bit = 1u64 << (slot % 64);
        if on {
            self.0[slot / 64] |= bit;
        } else {
            self.0[slot / 64] &= !bit;
        }
    }
}

/// A 4-ary min-heap of (time, slot) without a position index, for slots that are rescheduled or
/// removed while they are the head (the calendar's overflow: entries leave it from the top). Other
/// updates stay correct but cost a linear search; a bit set records which slots are present,
/// so that a first insertion needs no search. Four children share one 64-byte line for f64
/// keys, so a sift down touches one line per level, over half the levels of a binary heap.
#[derive(Debug, Clone)]
pub(crate) struct RootHeap<S> {
    heap: Vec<(S, u32)>,
    /// Bit `slot` (local) set when the slot is in the heap.
    present: Presence,
}

/// Children per node of [`RootHeap`] and of the mid-size [`Heap`]: half the levels of a binary
/// heap, and four f64 children fill one 64-byte line, so a sift down touches about one line per
/// level. (So are the heaps of [`Large`]'s cold part, [`TaggedHeap`]: 2.7% fewer instructions
/// in the event loop than binary ones at ring:100000. When that part was one binary heap of
/// every cold entry, four children per level measured no faster at 10⁶ agents: its sifts were
/// bound by the position index's cache misses.)
const ARITY: usize = 4;

/// The least of the children `first..` of a node of an ARITY-ary heap (a full group of four: a
/// tree of three selects, since which child is least is as random as the keys; the order is
/// strict, so the shape of the comparisons does not matter).
#[inline(always)]
fn least_child<S: Scalar, const ARITY: usize>(
    heap: &[(S, u32)],
    first: usize,
    len: usize,
) -> usize {
    if ARITY == 4 && first + 4 <= len {
        let q = &heap[first..first + 4];
        let lo = std::hint::select_unpredictable(less_hot(&q[1], &q[0]), 1, 0);
        let hi = std::hint::select_unpredictable(less_hot(&q[3], &q[2]), 3, 2);
        first + std::hint::select_unpredictable(less_hot(&q[hi], &q[lo]), hi, lo)
    } else {
        let mut c = first;
        for k in first + 1..(first + ARITY).min(len) {
            if less(&heap[k], &heap[c]) {
                c = k;
            }
        }
        c
    }
}

/// Attempt slots from which the queue is [`Large`] (attempts in a [`Calendar`]) and the engine
/// prefetches (2¹⁶ · 16 B = 1 MiB of keys: a heap of them no longer fits a core's caches).
pub(crate) const PREFETCH_FROM: usize = 1 << 16;

impl<S: Scalar> RootHeap<S> {
    pub(crate) fn new(slots: usize) -> Self {
        Self {
            heap: Vec::with_capacity(slots),
            present: Presence::new(slots),
        }
    }

    fn sift_up(&mut self, mut i: usize) {
        while i > 0 {
            let parent = (i - 1) / ARITY;
            if !less(&self.heap[i], &self.heap[parent]) {
                break;
            }
            self.heap.swap(i, parent);
            i = parent;
        }
    }

    #[inline]
    fn sift_down(&mut self, mut i: usize) {
        let len = self.heap.len();
        loop {
            let first = ARITY * i + 1;
            if first >= len {
                break;
            }
            let c = least_child::<S, ARITY>(&self.heap, first, len);
            if !less(&self.heap[c], &self.heap[i]) {
                break;
            }
            self.heap.swap(i, c);
            i = c;
        }
    }

    /// The position of `slot` in the heap, if queued (the head at once, others by a search).
    pub(crate) fn position(&self, slot: usize) -> Option<usize> {
        if !self.present.get(slot) {
            return None;
        }
        match self.heap.first() {
            Some(head) if head.1 as usize == slot => Some(0),
            _ => self.heap.iter().position(|e| e.1 as usize == slot),
        }
    }

    /// Schedule (or reschedule) `slot` at `t`.
    #[inline]
    pub(crate) fn set(&mut self, slot: usize, t: S) {
        match self.position(slot) {
            None => {
                self.heap.push((t, slot as u32));
                self.present.set(slot, true);
                let i = self.heap.len() - 1;
                self.sift_up(i);
            }
            Some(p) => {
                let up = t < self.heap[p].0;
                self.heap[p].0 = t;
                if up {
                    self.sift_up(p);
                } else {
                    self.sift_down(p);
                }
            }
        }
    }

    /// Cancel `slot` if scheduled.
    #[inline]
    pub(crate) fn remove(&mut self, slot: usize) {
        let Some(p) = self.position(slot) else {
            return;
        };
        self.present.set(slot, false);
        let last = self.heap.pop().expect("non-empty");
        if p < self.heap.len() {
            self.heap[p] = last;
            if p > 0 && less(&self.heap[p], &self.heap[(p - 1) / ARITY]) {
                self.sift_up(p);
            } else {
                self.sift_down(p);
            }
        }
    }

    /// The earliest (time, slot).
    #[inline(always)]
    pub(crate) fn peek(&self) -> Option<(&S, usize)> {
        self.heap.first().map(|(t, s)| (t, *s as usize))
    }

    /// Remove and return the earliest slot.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<(S, usize)> {
        let last = self.heap.pop()?;
        let top = if self.heap.is_empty() {
            last
        } else {
            let top = std::mem::replace(&mut self.heap[0], last);
            self.sift_down(0);
            top
        };
        self.present.set(top.1 as usize, false);
        Some((top.0, top.1 as usize))
    }

    /// The entry at position p.
    pub(crate) fn entry(&self, p: usize) -> Option<&(S, u32)> {
        self.heap.get(p)
    }
}

/// The current day of a [`Calendar`]: its entries sorted latest first, so that the head is
/// the last entry and taking it (the engine's attempt, rescheduled a slot ahead) is a pop.
/// A day's entries come unsorted from their bucket and are sorted once, when the day becomes
/// current; an entry filed into the current day later (an attempt drawn less than a day ahead,
/// an overflow entry coming within reach) goes to a small heap beside it, and the head is the
/// lesser of the two. A bit set records which slots are loaded, so that a slot elsewhere is
/// not searched for.
///
/// Against a heap of the day: no sift per event (a sift down through the ≈ 5 levels of a
/// 1024-entry 4-ary heap cost ≈ 300 instructions), and the order of the next events is known,
/// so their agents' state can be requested several events ahead ([`SortedDay::ahead`]; it
/// reads the loaded entries only, a hint).
#[derive(Debug, Clone)]
pub(crate) struct SortedDay<S> {
    /// (time, slot), in decreasing (time, slot) order: the day as loaded.
    desc: Vec<(S, u32)>,
    /// Bit `slot` (local) set when the slot is in `desc`.
    present: Presence,
    /// The entries put in after the load, in a heap: O(log) each, however large the day (a
    /// day holds every entry when the first times are all equal and the width falls back to
    /// 1). The head is the lesser of the two heads.
    late: RootHeap<S>,
    /// [`SortedDay::load`]'s buffers (kept, so that a day's sort allocates nothing once the
    /// days have reached their size): the entries in increasing order, and per entry its part
    /// of the day, then per part its count.
    sorted: Vec<(S, u32)>,
    parts: Vec<u32>,
    counts: Vec<u32>,
}

/// Sort into increasing (time, slot) order by insertion, O(n + inversions), as long as at most
/// `budget` swaps do it; past that, a comparison sort finishes (O(n log n) whatever the input:
/// many equal times in one part of the day). Either way the result is the one order.
fn insertion_sort<S: Scalar>(v: &mut [(S, u32)], mut budget: usize) {
    for i in 1..v.len() {
        let mut j = i;
        while j > 0 && less(&v[j], &v[j - 1]) {
            if budget == 0 {
                v.sort_unstable_by(order);
                return;
            }
            budget -= 1;
            v.swap(j, j - 1);
            j -= 1;
        }
    }
}

/// (time, slot) in the queue's strict order (times are never NaN).
#[inline(always)]
fn order<S: Scalar>(a: &(S, u32), b: &(S, u32)) -> std::cmp::Ordering {
    a.0.partial_cmp(&b.0)
        .unwrap_or(std::cmp::Ordering::Equal)
        .then(a.1.cmp(&b.1))
}

impl<S: Scalar> SortedDay<S> {
    pub(crate) fn new(slots: usize) -> Self {
        Self {
            desc: Vec::with_capacity(4 * PER_DAY as usize),
            present: Presence::new(slots),
            late: RootHeap::new(slots),
            sorted: Vec::with_capacity(4 * PER_DAY as usize),
            parts: Vec::with_capacity(4 * PER_DAY as usize),
            counts: Vec::with_capacity(4 * PER_DAY as usize + 1),
        }
    }

    /// The position of `slot` in `desc`, if there (the head at once, others by a search).
    fn position(&self, slot: usize) -> Option<usize> {
        if !self.present.get(slot) {
            return None;
        }
        match self.desc.last() {
            Some(head) if head.1 as usize == slot => Some(self.desc.len() - 1),
            _ => self.desc.iter().rposition(|e| e.1 as usize == slot),
        }
    }

    /// Whether `slot` is in the day.
    pub(crate) fn contains(&self, slot: usize) -> bool {
        self.present.get(slot) || self.late.position(slot).is_some()
    }

    /// The time `slot` is at, if in the day.
    pub(crate) fn key(&self, slot: usize) -> Option<&S> {
        match self.position(slot) {
            Some(p) => self.desc.get(p).map(|e| &e.0),
            None => self
                .late
                .position(slot)
                .and_then(|p| self.late.entry(p))
                .map(|e| &e.0),
        }
    }

    /// Put `slot` (not in the day) at `t`.
    #[inline]
    pub(crate) fn insert(&mut self, slot: usize, t: S) {
        self.late.set(slot, t);
    }

    /// Take `slot` out, if in the day.
    #[inline]
    pub(crate) fn remove(&mut self, slot: usize) {
        let Some(p) = self.position(slot) else {
            self.late.remove(slot);
            return;
        };
        self.present.set(slot, false);
        if p + 1 == self.desc.len() {
            self.desc.pop();
        } else {
            self.desc.remove(p);
        }
    }

    /// Make the day of `entries` (the day must be empty), sorted at once. `within` maps a
    /// time of the day to [0, 1), non-decreasing in the time (the position in the day).
    ///
    /// In f64, a distribution sort: the day cut into as many parts as it has entries, a count
    /// per part, the entries placed part by part, then an insertion sort. The insertion sort
    /// alone makes the order right; the parts make it cheap: it only reorders within parts
    /// (entries of an earlier part precede those of a later one, since `within` is
    /// non-decreasing, and equal times share a part), so for times spread over the day it
    /// costs O(1) per entry. Crowded parts (many equal times) would make it quadratic, so past
    /// 8 swaps per entry a comparison sort finishes. Exact numbers keep a comparison sort
    /// (`within` is not evaluated).
    pub(crate) fn load(
        &mut self,
        entries: impl Iterator<Item = (S, u32)>,
        within: impl Fn(&S) -> f64,
    ) {
        debug_assert!(self.is_empty());
        self.desc.extend(entries);
        for e in &self.desc {
            self.present.set(e.1 as usize, true);
        }
        let n = self.desc.len();
        if S::EXACT || n < 16 {
            self.desc.sort_unstable_by(|a, b| order(b, a));
            return;
        }
        let parts = n;
        self.parts.clear();
        self.counts.clear();
        self.counts.resize(parts + 1, 0);
        for e in &self.desc {
            // (a NaN or out-of-range position saturates into the first or last part: the
            // insertion sort below still orders whatever lands where)
            let p = ((within(&e.0) * parts as f64) as usize).min(parts - 1);
            self.parts.push(p as u32);
            self.counts[p + 1] += 1;
        }
        for p in 1..=parts {
            self.counts[p] += self.counts[p - 1];
        }
        self.sorted.clear();
        self.sorted.resize(n, self.desc[0].clone());
        for (e, &p) in self.desc.drain(..).zip(&self.parts) {
            let at = &mut self.counts[p as usize];
            self.sorted[*at as usize] = e;
            *at += 1;
        }
        insertion_sort(&mut self.sorted, 8 * n);
        self.desc.extend(self.sorted.drain(..).rev());
    }

    /// Whether the head is the late heap's (else `desc`'s, if any).
    #[inline(always)]
    fn late_first(&self) -> bool {
        match (self.desc.last(), self.late.peek()) {
            (_, None) => false,
            (None, Some(_)) => true,
            (Some(d), Some((t, s))) => t < &d.0 || (*t == d.0 && s < d.1 as usize),
        }
    }

    /// The earliest (time, slot).
    #[inline(always)]
    pub(crate) fn peek(&self) -> Option<(&S, usize)> {
        if self.late_first() {
            self.late.peek()
        } else {
            self.desc.last().map(|(t, s)| (t, *s as usize))
        }
    }

    /// Remove and return the earliest slot.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<(S, usize)> {
        if self.late_first() {
            return self.late.pop();
        }
        let (t, slot) = self.desc.pop()?;
        self.present.set(slot as usize, false);
        Some((t, slot as usize))
    }

    /// Whether the day is empty.
    #[inline(always)]
    pub(crate) fn is_empty(&self) -> bool {
        self.desc.is_empty() && self.late.peek().is_none()
    }

    /// The slot `d` entries after the head (`d = 0`: the head), if the day has it.
    #[inline(always)]
    pub(crate) fn ahead(&self, d: usize) -> Option<usize> {
        let p = self.desc.len().checked_sub(d + 1)?;
        self.desc.get(p).map(|e| e.1 as usize)
    }
}

/// The most slots a [`Scan`] holds (one bit each in its mask).
const SCAN_SLOTS: usize = 64;

/// A flat queue for at most 64 slots: keys in an array, presence in a bit mask, the minimum
/// cached between updates; absent slots below `len` hold [`Scalar::far_future`] (those beyond
/// it hold 0 and are never read). A rescan
/// ([`Scalar::argmin_present`]) keeps the smallest slot among equal times.
///
/// The keys are an array of [`SCAN_SLOTS`] held in the queue itself, read at `slot % 64`:
/// every slot is below 64 (its bit is in a `u64`), so the remainder is the slot, and the
/// compiler sees that it lies in the array (no length to load and no bound to check at
/// each look-up; in a `Vec` of the part's length they were ≈ 1% of a small system's run).
#[derive(Debug, Clone)]
pub(crate) struct Scan<S> {
    keys: [S; SCAN_SLOTS],
    /// How many slots are in use (the dense rescan reads these).
    len: usize,
    present: u64,
    /// The present slot with the least (key, slot), when known.
    min: Option<usize>,
    /// Most slots are present (the attempts): rescan every key rather than the present ones.
    dense: bool,
    /// The dense rescan, for `len` keys ([`Scalar::argmin_of_len`]).
    argmin: fn(&[S]) -> usize,
}

impl<S: Scalar> Scan<S> {
    fn new(slots: usize, dense: bool) -> Self {
        assert!(slots <= SCAN_SLOTS);
        Self {
            // (the slots beyond `slots` are never read: 0, which costs a rational nothing)
            keys: std::array::from_fn(|s| {
                if s < slots {
                    S::far_future()
                } else {
                    S::zero()
                }
            }),
            len: slots,
            present: 0,
            min: None,
            dense,
            argmin: S::argmin_of_len(slots),
        }
    }

    /// The key of `slot` (< [`SCAN_SLOTS`], present or not).
    #[inline(always)]
    fn at(&self, slot: usize) -> &S {
        debug_assert!(slot < self.len, "slot {slot} of {}", self.len);
        &self.keys[slot % SCAN_SLOTS]
    }

    #[inline(always)]
    fn set(&mut self, slot: usize, t: S) {
        match self.min {
            // The minimum moving earlier (or staying) is still the minimum; only a later key
            // forces a rescan.
            Some(m) if m == slot && t > *self.at(slot) => self.min = None,
            Some(m) if m != slot && (t < *self.at(m) || (slot < m && t == *self.at(m))) => {
                self.min = Some(slot)
            }
            Some(_) => {}
            // An empty queue gets its only key, which is its minimum.
            None if self.present == 0 => self.min = Some(slot),
            None => {}
        }
        debug_assert!(slot < self.len, "slot {slot} of {}", self.len);
        self.keys[slot % SCAN_SLOTS] = t;
        self.present |= 1u64 << slot;
    }

    #[inline(always)]
    fn remove(&mut self, slot: usize) {
        debug_assert!(slot < self.len, "slot {slot} of {}", self.len);
        let bit = 1u64 << slot;
        if self.present & bit != 0 {
            self.present &= !bit;
            self.keys[slot % SCAN_SLOTS] = S::far_future();
            if self.min == Some(slot) {
                self.min = None;
            }
        }
    }

    #[inline(always)]
    fn key(&self, slot: usize) -> Option<&S> {
        (self.present >> slot & 1 == 1).then(|| self.at(slot))
    }

    #[inline(always)]
    fn find_min(&mut self) -> Option<usize> {
        if self.present == 0 {
            return None;
        }
        if let Some(m) = self.min {
            return Some(m);
        }
        // Absent slots hold far_future() and event times are finite, so a scan of every key
        // of a dense part finds a present one.
        let best = if self.dense {
            (self.argmin)(&self.keys[..self.len])
        } else {
            S::argmin_present(&self.keys, self.present)
        };
        self.min = Some(best);
        Some(best)
    }
}

/// Two flat queues: the hot slots (one kind: attempts) and all the others, so that the
/// frequent rescheduling of an attempt rescans only n keys.
#[derive(Debug, Clone)]
pub(crate) struct Split<S> {
    hot: Scan<S>,
    cold: Scan<S>,
    lo: usize,
    hi: usize,
}

impl<S: Scalar> Split<S> {
    /// The part holding `slot` and its place there (the tests' operations without a part).
    #[cfg(test)]
    fn place(&mut self, slot: usize) -> (&mut Scan<S>, usize) {
        self.place_in(self.part_of(slot), slot)
    }

    /// Where `slot` lies against the hot range.
    #[inline(always)]
    fn part_of(&self, slot: usize) -> Part {
        if slot < self.lo {
            Part::Below
        } else if slot < self.hi {
            Part::Hot
        } else {
            Part::Above
        }
    }

    /// [`Self::place`] for a slot known to lie in `part` (checked in debug builds).
    #[inline(always)]
    fn place_in(&mut self, part: Part, slot: usize) -> (&mut Scan<S>, usize) {
        debug_assert_eq!(part, self.part_of(slot), "slot {slot}");
        match part {
            Part::Hot => (&mut self.hot, slot - self.lo),
            Part::Below => (&mut self.cold, slot),
            Part::Above => (&mut self.cold, slot - (self.hi - self.lo)),
        }
    }

    /// [`Self::key`] for a slot known to lie in `part`.
    #[inline(always)]
    fn key_in(&self, part: Part, slot: usize) -> Option<&S> {
        debug_assert_eq!(part, self.part_of(slot), "slot {slot}");
        match part {
            Part::Hot => self.hot.key(slot - self.lo),
            Part::Below => self.cold.key(slot),
            Part::Above => self.cold.key(slot - (self.hi - self.lo)),
        }
    }

    #[inline(always)]
    fn cold_global(&self, local: usize) -> usize {
        if local < self.lo {
            local
        } else {
            local + (self.hi - self.lo)
        }
    }

    #[inline(always)]
    fn key(&self, slot: usize) -> Option<&S> {
        if slot >= self.lo && slot < self.hi {
            self.hot.key(slot - self.lo)
        } else if slot < self.lo {
            self.cold.key(slot)
        } else {
            self.cold.key(slot - (self.hi - self.lo))
        }
    }

    /// The least (time, global slot).
    #[inline(always)]
    fn find_min(&mut self) -> Option<(&S, usize)> {
        let h = self.hot.find_min();
        let c = self.cold.find_min();
        match (h, c) {
            (None, None) => None,
            (Some(h), None) => Some((self.hot.at(h), h + self.lo)),
            (None, Some(c)) => Some((self.cold.at(c), self.cold_global(c))),
            (Some(h), Some(c)) => {
                let (kh, kc) = (self.hot.at(h), self.cold.at(c));
                let (gh, gc) = (h + self.lo, self.cold_global(c));
                if kh < kc || (kh == kc && gh < gc) {
                    Some((kh, gh))
                } else {
                    Some((kc, gc))
                }
            }
        }
    }
}

/// Where a [`Calendar`] holds a slot: the current day, bucket b, the overflow heap (positions)
/// or the keys waiting for the first look (index).
#[derive(Debug, Clone, Copy)]
enum Place {
    Front,
    Bucket(usize, usize),
    Overflow(usize),
    Waiting(usize),
}

/// Entries per day that [`Calendar`] aims at (its current day stays in a core's caches).
const PER_DAY: f64 = 1024.0;

/// Days of buckets ahead of the current one.
const DAYS: usize = 4096;

/// A calendar queue for the hot slots of a large system: time is cut into days of equal width
/// (≈ [`PER_DAY`] entries each, fixed at the first look from the keys present); the current
/// day's entries are sorted (`front`, a [`SortedDay`]), each of the next [`DAYS`] days' in an
/// unsorted bucket that a new attempt is appended to, and later ones in an overflow heap. The
/// day of a time is monotone in it, so every entry of an earlier day precedes every entry of a
/// later one and the head is the current day's first: the (time, slot) order, and so the pops,
/// are the indexed heap's. A rescheduled attempt (a slot ahead) is one append instead of a sift
/// through ≈ 10 levels of a 10⁶-entry heap; only the current day and the bucket ends are
/// touched.
#[derive(Debug, Clone)]
pub(crate) struct Calendar<S> {
    front: SortedDay<S>,
    buckets: Vec<Vec<(S, u32)>>,
    /// Entries in `buckets`.
    in_buckets: usize,
    overflow: RootHeap<S>,
    /// Keys pushed before the first look (the width is not known yet).
    waiting: Vec<(S, u32)>,
    /// 1 / day width, once known.
    per_unit: Option<f64>,
    /// The current day.
    day: i64,
    /// Bit `slot` set when queued.
    present: Presence,
    prefetch: bool,
}

impl<S: Scalar> Calendar<S> {
    pub(crate) fn new(slots: usize) -> Self {
        Self {
            front: SortedDay::new(slots),
            buckets: vec![Vec::new(); DAYS],
            in_buckets: 0,
            overflow: RootHeap::new(slots),
            waiting: Vec::with_capacity(slots),
            per_unit: None,
            day: 0,
            present: Presence::new(slots),
            prefetch: slots >= PREFETCH_FROM,
        }
    }

    /// The day of `t` (monotone in t: a product by a positive constant and a floor, both
    /// monotone; saturating for huge or infinite times).
    #[inline(always)]
    fn day_of(per_unit: f64, t: &S) -> i64 {
        let x = t.to_f64() * per_unit;
        if x >= 0.0 {
            x as i64
        } else {
            x.floor() as i64
        }
    }

    /// Where in day `day` the time t lies, in [0, 1) for a time of that day: t·(1/width) − day,
    /// non-decreasing in t (a product by a positive constant and a difference, each rounded
    /// monotonically), as [`Self::day_of`] is.
    #[inline(always)]
    fn within(per_unit: f64, day: i64, t: &S) -> f64 {
        t.to_f64() * per_unit - day as f64
    }

    /// File an entry by its day (the width known).
    #[inline(always)]
    fn file(&mut self, per_unit: f64, t: S, slot: u32) {
        let d = Self::day_of(per_unit, &t);
        if d <= self.day {
            self.front.insert(slot as usize, t);
        } else if d - self.day <= DAYS as i64 {
            let b = d.rem_euclid(DAYS as i64) as usize;
            self.buckets[b].push((t, slot));
            self.in_buckets += 1;
        } else {
            self.overflow.set(slot as usize, t);
        }
    }

    /// Fix the width from the waiting keys and file them.
    fn calibrate(&mut self) {
        let waiting = std::mem::take(&mut self.waiting);
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for (t, _) in &waiting {
            let x = t.to_f64();
            if x.is_finite() {
                lo = lo.min(x);
                hi = hi.max(x);
            }
        }
        let span = hi - lo;
        let per_unit = if span.is_finite() && span > 0.0 {
            waiting.len() as f64 / span / PER_DAY
        } else {
            1.0
        };
        let per_unit = if per_unit.is_finite() && per_unit > 0.0 {
            per_unit
        } else {
            1.0
        };
        self.per_unit = Some(per_unit);
        self.day = if lo.is_finite() {
            Self::day_of(per_unit, &S::from_f64_exact(lo))
        } else {
            0
        };
        // The first day's entries are sorted at once, not put in place one by one.
        let mut today = Vec::new();
        for (t, slot) in waiting {
            if Self::day_of(per_unit, &t) <= self.day {
                today.push((t, slot));
            } else {
                self.file(per_unit, t, slot);
            }
        }
        let day = self.day;
        self.front
            .load(today.into_iter(), |t| Self::within(per_unit, day, t));
    }

    /// Make the current day hold the head (if any entry is queued).
    #[inline]
    fn settle_front(&mut self) {
        if self.per_unit.is_none() {
            if self.waiting.is_empty() {
                return;
            }
            self.calibrate();
        }
        let per_unit = self.per_unit.unwrap_or(1.0);
        while self.front.is_empty() {
            if self.in_buckets == 0 {
                // Jump to the overflow's first day, if any.
                let Some((t, _)) = self.overflow.peek() else {
                    return;
                };
                self.day = Self::day_of(per_unit, t) - 1;
            }
            self.day += 1;
            let b = self.day.rem_euclid(DAYS as i64) as usize;
            let mut bucket = std::mem::take(&mut self.buckets[b]);
            self.in_buckets -= bucket.len();
            let day = self.day;
            self.front
                .load(bucket.drain(..), |t| Self::within(per_unit, day, t));
            self.buckets[b] = bucket;
            // Overflow entries whose day is now within reach go to their buckets.
            while let Some((t, _)) = self.overflow.peek() {
                if Self::day_of(per_unit, t) - self.day > DAYS as i64 {
                    break;
                }
                let Some((t, slot)) = self.overflow.pop() else {
                    break;
                };
                self.file(per_unit, t, slot as u32);
            }
        }
    }

    /// Where `slot` is queued.
    fn locate(&self, slot: usize) -> Option<Place> {
        if !self.present.get(slot) {
            return None;
        }
        if self.front.contains(slot) {
            return Some(Place::Front);
        }
        for (b, v) in self.buckets.iter().enumerate() {
            if let Some(p) = v.iter().position(|e| e.1 as usize == slot) {
                return Some(Place::Bucket(b, p));
            }
        }
        if let Some(p) = self.overflow.position(slot) {
            return Some(Place::Overflow(p));
        }
        self.waiting
            .iter()
            .position(|e| e.1 as usize == slot)
            .map(Place::Waiting)
    }

    /// Take a queued `slot` out wherever it is (the usual case, the head of the current day, is
    /// found at once: [`SortedDay::position`] tries the head first).
    fn take(&mut self, slot: usize) {
        match self.locate(slot) {
            None => {}
            Some(Place::Front) => self.front.remove(slot),
            Some(Place::Bucket(b, p)) => {
                self.buckets[b].swap_remove(p);
                self.in_buckets -= 1;
            }
            Some(Place::Overflow(_)) => self.overflow.remove(slot),
            Some(Place::Waiting(p)) => {
                self.waiting.swap_remove(p);
            }
        }
    }

    /// Schedule (or reschedule) `slot` at `t`.
    #[inline]
    pub(crate) fn set(&mut self, slot: usize, t: S) {
        self.take(slot);
        self.present.set(slot, true);
        match self.per_unit {
            None => self.waiting.push((t, slot as u32)),
            Some(per_unit) => self.file(per_unit, t, slot as u32),
        }
    }

    /// Cancel `slot` if scheduled.
    pub(crate) fn remove(&mut self, slot: usize) {
        self.take(slot);
        self.present.set(slot, false);
    }

    /// The time `slot` is scheduled at, if it is.
    pub(crate) fn key(&self, slot: usize) -> Option<&S> {
        let entry = match self.locate(slot)? {
            Place::Front => return self.front.key(slot),
            Place::Bucket(b, p) => self.buckets[b].get(p),
            Place::Overflow(p) => self.overflow.entry(p),
            Place::Waiting(p) => self.waiting.get(p),
        };
        entry.map(|e| &e.0)
    }

    /// Remove and return the earliest slot.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<(S, usize)> {
        self.settle_front();
        let (t, slot) = self.front.pop()?;
        self.present.set(slot, false);
        Some((t, slot))
    }

    /// When prefetching, the slot `d` entries after the head in the current day
    /// ([`SortedDay::ahead`]): the one due `d` events from now if the events before it are
    /// attempts rescheduled beyond the day, the usual case.
    #[inline(always)]
    pub(crate) fn ahead(&self, d: usize) -> Option<usize> {
        if self.prefetch {
            self.front.ahead(d)
        } else {
            None
        }
    }
}

/// [`DayHeap::loc`] of a slot in the current day's heap (its index in the low 32 bits).
const LOC_FRONT: u64 = (u32::MAX as u64 - 1) << 32;
/// [`DayHeap::loc`] of a slot in the overflow heap.
const LOC_FAR: u64 = (u32::MAX as u64 - 2) << 32;
/// [`DayHeap::loc`] of a slot not queued.
const LOC_NONE: u64 = u64::MAX;

/// An indexed 4-ary min-heap over part of a shared position index: `loc[slot]` is `tag | i`
/// for the entry at `heap[i]` ([`DayHeap`]'s current day and overflow).
#[derive(Debug, Clone)]
struct TaggedHeap<S> {
    heap: Vec<(S, u32)>,
    tag: u64,
}

impl<S: Scalar> TaggedHeap<S> {
    fn new(tag: u64) -> Self {
        Self {
            heap: Vec::new(),
            tag,
        }
    }

    #[inline(always)]
    fn place(&self, loc: &mut [u64], i: usize) {
        loc[self.heap[i].1 as usize] = self.tag | i as u64;
    }

    fn sift_up(&mut self, loc: &mut [u64], i: usize) {
        let tag = self.tag;
        sift_up::<S, ARITY>(&mut self.heap, i, |slot, i| {
            loc[slot as usize] = tag | i as u64
        });
    }

    fn sift_down(&mut self, loc: &mut [u64], i: usize) {
        let tag = self.tag;
        sift_down::<S, ARITY>(&mut self.heap, i, |slot, i| {
            loc[slot as usize] = tag | i as u64
        });
    }

    /// Move the entry at `i` to time `t`, its slot staying in this heap: one sift, up if `t`
    /// is earlier and down otherwise, where taking it out and pushing it back would sift twice.
    /// Returns `t` if there is no entry at `i` (nothing changed).
    fn update_at(&mut self, loc: &mut [u64], i: usize, t: S) -> Option<S> {
        let Some(entry) = self.heap.get_mut(i) else {
            return Some(t);
        };
        let up = t < entry.0;
        entry.0 = t;
        if up {
            self.sift_up(loc, i);
        } else {
            self.sift_down(loc, i);
        }
        None
    }

    /// Put a slot that is in no part at `t`.
    fn push(&mut self, loc: &mut [u64], t: S, slot: u32) {
        self.heap.push((t, slot));
        let i = self.heap.len() - 1;
        self.sift_up(loc, i);
    }

    /// Take out the entry at `i` (its slot's `loc` is left to the caller).
    fn remove_at(&mut self, loc: &mut [u64], i: usize) -> Option<(S, u32)> {
        let last = self.heap.pop()?;
        if i >= self.heap.len() {
            return Some(last);
        }
        let taken = std::mem::replace(&mut self.heap[i], last);
        if i > 0 && less(&self.heap[i], &self.heap[(i - 1) / ARITY]) {
            self.sift_up(loc, i);
        } else {
            self.sift_down(loc, i);
        }
        Some(taken)
    }

    #[inline(always)]
    fn peek(&self) -> Option<&(S, u32)> {
        self.heap.first()
    }

    /// Make a heap of the entries as they are (O(len)), every `loc` set.
    fn heapify(&mut self, loc: &mut [u64]) {
        let len = self.heap.len();
        for i in 0..len {
            self.place(loc, i);
        }
        for i in (0..len / 2).rev() {
            self.sift_down(loc, i);
        }
    }
}

/// Where a [`DayHeap`] holds a slot: the entries of its part, its index among them, and
/// whether the part is a heap.
type Spot<'a, S> = (&'a [(S, u32)], usize, bool);

/// A calendar queue with a position index, for the cold slots of a large system (window
/// starts, hold expiries, ends of gⁱ, crossings): rescheduled and cancelled anywhere, not only
/// at the head, so every entry's place is kept (`loc`) and taking any slot out is O(1) in a
/// bucket, O(log) in a heap. Time is cut into days of the hot [`Calendar`]'s width (fixed when
/// that one fixes its own; until then everything is in the current day's heap, a plain indexed
/// heap); the current day's entries are in a 4-ary heap (`front`), each of the next [`DAYS`]
/// days' in an unsorted bucket, later ones in an overflow heap (`far`). The day of a time is
/// monotone in it, so every entry outside `front` comes after every entry in it: the (time,
/// slot) order, and so the pops, are the indexed heap's.
///
/// The current day is moved on by [`Large::head`] to the hot part's current day (never beyond
/// it while an attempt is queued): were it moved on to its own first entry, a far crossing
/// would bring every expiry filed before it into `front`. Against one heap of every cold entry
/// (≈ 10⁶ at n = 10⁶): a pop sifts through the ≈ 5 levels of the current day's few hundred
/// entries, which stay in cache, instead of ≈ 20 levels whose every step is a cache miss in
/// the heap and another in its position index.
#[derive(Debug, Clone)]
pub(crate) struct DayHeap<S> {
    front: TaggedHeap<S>,
    buckets: Vec<Vec<(S, u32)>>,
    /// Entries in `buckets`.
    in_buckets: usize,
    far: TaggedHeap<S>,
    /// Per slot: [`LOC_NONE`], `LOC_FRONT | i`, `LOC_FAR | i`, or `b << 32 | p` for
    /// `buckets[b][p]`.
    loc: Vec<u64>,
    /// 1 / day width, once known.
    per_unit: Option<f64>,
    /// The current day: `front` holds every entry of a day ≤ it, the buckets those of the next
    /// [`DAYS`] days, `far` the later ones.
    day: i64,
}

impl<S: Scalar> DayHeap<S> {
    pub(crate) fn new(slots: usize) -> Self {
        Self {
            front: TaggedHeap::new(LOC_FRONT),
            buckets: Vec::new(),
            in_buckets: 0,
            far: TaggedHeap::new(LOC_FAR),
            loc: vec![LOC_NONE; slots],
            per_unit: None,
            day: 0,
        }
    }

    /// Whether the width is fixed.
    #[inline(always)]
    fn calibrated(&self) -> bool {
        self.per_unit.is_some()
    }

    /// Fix the day width (`per_unit` = 1 / width, finite and positive) and the current day, and
    /// file the entries by their days.
    fn calibrate(&mut self, per_unit: f64, day: i64) {
        debug_assert!(self.per_unit.is_none() && self.in_buckets == 0 && self.far.heap.is_empty());
        self.per_unit = Some(per_unit);
        self.buckets = vec![Vec::new(); DAYS];
        self.day = day;
        let entries = std::mem::take(&mut self.front.heap);
        for (t, slot) in entries {
            let d = Calendar::<S>::day_of(per_unit, &t);
            if d <= self.day {
                self.front.heap.push((t, slot));
            } else {
                self.file_later(d, t, slot);
            }
        }
        self.front.heapify(&mut self.loc);
    }

    /// File an entry of day `d` > the current day in its bucket or the overflow.
    #[inline(always)]
    fn file_later(&mut self, d: i64, t: S, slot: u32) {
        if d.saturating_sub(self.day) <= DAYS as i64 {
            let b = d.rem_euclid(DAYS as i64) as usize;
            let bucket = &mut self.buckets[b];
            self.loc[slot as usize] = (b as u64) << 32 | bucket.len() as u64;
            bucket.push((t, slot));
            self.in_buckets += 1;
        } else {
            self.far.push(&mut self.loc, t, slot);
        }
    }

    /// File a slot that is in no part.
    #[inline(always)]
    fn file(&mut self, t: S, slot: u32) {
        match self.per_unit {
            Some(per_unit) => {
                let d = Calendar::<S>::day_of(per_unit, &t);
                if d <= self.day {
                    self.front.push(&mut self.loc, t, slot);
                } else {
                    self.file_later(d, t, slot);
                }
            }
            None => self.front.push(&mut self.loc, t, slot),
        }
    }

    /// Take `slot` out wherever it is, returning its entry.
    #[inline]
    fn take(&mut self, slot: usize) -> Option<(S, u32)> {
        let at = self.loc[slot];
        if at == LOC_NONE {
            return None;
        }
        self.loc[slot] = LOC_NONE;
        let i = (at & u32::MAX as u64) as usize;
        match at & !(u32::MAX as u64) {
            LOC_FRONT => self.front.remove_at(&mut self.loc, i),
            LOC_FAR => self.far.remove_at(&mut self.loc, i),
            tag => {
                let b = (tag >> 32) as usize;
                let bucket = &mut self.buckets[b];
                let taken = bucket.swap_remove(i);
                if let Some(moved) = bucket.get(i) {
                    self.loc[moved.1 as usize] = (b as u64) << 32 | i as u64;
                }
                self.in_buckets -= 1;
                Some(taken)
            }
        }
    }

    /// Schedule (or reschedule) `slot` at `t`. A slot already in a heap whose new day keeps it
    /// there (the current day's, or beyond the buckets: a crossing that moves earlier but stays
    /// far ahead, the frequent case at n = 10⁶) is moved within that heap.
    #[inline]
    pub(crate) fn set(&mut self, slot: usize, mut t: S) {
        if let (Some(per_unit), Some(&at)) = (self.per_unit, self.loc.get(slot)) {
            let i = (at & u32::MAX as u64) as usize;
            let part = at & !(u32::MAX as u64);
            if at != LOC_NONE && (part == LOC_FRONT || part == LOC_FAR) {
                let ahead = Calendar::<S>::day_of(per_unit, &t).saturating_sub(self.day);
                let kept = if part == LOC_FRONT && ahead <= 0 {
                    self.front.update_at(&mut self.loc, i, t)
                } else if part == LOC_FAR && ahead > DAYS as i64 {
                    self.far.update_at(&mut self.loc, i, t)
                } else {
                    Some(t)
                };
                let Some(back) = kept else {
                    return;
                };
                t = back;
            }
        }
        self.take(slot);
        self.file(t, slot as u32);
    }

    /// Cancel `slot` if scheduled.
    #[inline]
    pub(crate) fn remove(&mut self, slot: usize) {
        self.take(slot);
    }

    /// The time `slot` is scheduled at, if it is.
    pub(crate) fn key(&self, slot: usize) -> Option<&S> {
        self.entry(slot).map(|e| &e.0)
    }

    /// The entry `slot` is queued at, if it is, where its position entry says.
    #[inline(always)]
    fn entry(&self, slot: usize) -> Option<&(S, u32)> {
        let (part, i, _) = self.place_of(slot)?;
        part.get(i)
    }

    /// Where `slot` is queued, if it is: the entries of its part, its index among them, and
    /// whether the part is a heap (`front`, `far`) rather than a bucket.
    #[inline(always)]
    fn place_of(&self, slot: usize) -> Option<Spot<'_, S>> {
        let at = *self.loc.get(slot)?;
        if at == LOC_NONE {
            return None;
        }
        let i = (at & u32::MAX as u64) as usize;
        match at & !(u32::MAX as u64) {
            LOC_FRONT => Some((&self.front.heap, i, true)),
            LOC_FAR => Some((&self.far.heap, i, true)),
            tag => Some((self.buckets.get((tag >> 32) as usize)?, i, false)),
        }
    }

    /// Make the current day `day`, or the first day with an entry if `day` is `None`:
    /// the buckets of the days passed are moved into the current day's heap, and overflow
    /// entries that come within [`DAYS`] days into their buckets. The day never goes back: a
    /// `day` before the current one changes nothing.
    fn advance(&mut self, day: Option<i64>) {
        let Some(per_unit) = self.per_unit else {
            return;
        };
        loop {
            let done = match day {
                Some(target) => self.day >= target,
                None => !self.front.heap.is_empty(),
            };
            if done {
                return;
            }
            let mut next = self.day.saturating_add(1);
            if self.in_buckets == 0 {
                // Only the overflow holds later entries: pass over the empty days up to the
                // one before its first (or to the target).
                let Some((t, _)) = self.far.peek() else {
                    if let Some(target) = day {
                        self.day = target;
                    }
                    return;
                };
                let before_far = Calendar::<S>::day_of(per_unit, t).saturating_sub(1);
                next = next.max(day.map_or(before_far, |target| before_far.min(target)));
            }
            self.day = next;
            let b = self.day.rem_euclid(DAYS as i64) as usize;
            let mut bucket = std::mem::take(&mut self.buckets[b]);
            self.in_buckets -= bucket.len();
            if bucket.len() > self.front.heap.len() {
                self.front.heap.append(&mut bucket);
                self.front.heapify(&mut self.loc);
            } else {
                for (t, slot) in bucket.drain(..) {
                    self.front.push(&mut self.loc, t, slot);
                }
            }
            self.buckets[b] = bucket;
            // Overflow entries whose day is now within reach go to their buckets (or, of
            // this day, to its heap).
            while let Some((t, _)) = self.far.peek() {
                let d = Calendar::<S>::day_of(per_unit, t);
                if d.saturating_sub(self.day) > DAYS as i64 {
                    break;
                }
                let Some((t, slot)) = self.far.remove_at(&mut self.loc, 0) else {
                    break;
                };
                if d <= self.day {
                    self.front.push(&mut self.loc, t, slot);
                } else {
                    self.file_later(d, t, slot);
                }
            }
        }
    }

    /// The current day's earliest (time, slot): the head of the queue when the current day
    /// holds an entry (every other is of a later day).
    #[inline(always)]
    fn front_peek(&self) -> Option<(&S, usize)> {
        self.front.peek().map(|(t, s)| (t, *s as usize))
    }

    /// Remove and return the current day's earliest slot.
    #[inline]
    fn front_pop(&mut self) -> Option<(S, usize)> {
        let (t, slot) = self.front.remove_at(&mut self.loc, 0)?;
        self.loc[slot as usize] = LOC_NONE;
        Some((t, slot as usize))
    }

    /// The earliest (time, slot).
    #[cfg(test)]
    pub(crate) fn peek(&mut self) -> Option<(&S, usize)> {
        self.advance(None);
        self.front_peek()
    }

    /// Remove and return the earliest slot.
    #[cfg(test)]
    pub(crate) fn pop(&mut self) -> Option<(S, usize)> {
        self.advance(None);
        self.front_pop()
    }

    /// Request the position entry of `slot` (a hint).
    #[inline(always)]
    pub(crate) fn prefetch(&self, slot: usize) {
        if let Some(p) = self.loc.get(slot) {
            crate::prefetch::prefetch(p);
        }
    }

    /// Request the entry `slot` is queued at, if it is, and in a heap its parent, which
    /// taking the entry out compares with (a hint; it reads the position entry, which
    /// [`Self::prefetch`] should have requested some events before).
    #[inline(always)]
    pub(crate) fn prefetch_entry(&self, slot: usize) {
        let Some((part, i, heap)) = self.place_of(slot) else {
            return;
        };
        if let Some(e) = part.get(i) {
            crate::prefetch::prefetch(e);
        }
        if heap && i > 0 {
            if let Some(parent) = part.get((i - 1) / ARITY) {
                crate::prefetch::prefetch(parent);
            }
        }
    }
}

/// Any number of slots: the hot ones (attempts) in a [`Calendar`], the others in a
/// [`DayHeap`] of the same day width (numbered globally).
#[derive(Debug, Clone)]
pub(crate) struct Large<S> {
    hot: Calendar<S>,
    cold: DayHeap<S>,
    /// Bit `slot` set when a cold slot is queued: 1 bit against the heap's 4-byte position, so
    /// that the frequent "cancel if queued" and "when is it queued" of an absent slot (a hold
    /// expiry that was never scheduled) usually stay in cache at n = 10⁶.
    cold_present: Presence,
    lo: usize,
    hi: usize,
}

impl<S: Scalar> Large<S> {
    pub(crate) fn new(slots: usize, hot: std::ops::Range<usize>) -> Self {
        Self {
            hot: Calendar::new(hot.end - hot.start),
            cold: DayHeap::new(slots),
            cold_present: Presence::new(slots),
            lo: hot.start,
            hi: hot.end,
        }
    }

    #[inline(always)]
    fn is_hot(&self, slot: usize) -> bool {
        slot >= self.lo && slot < self.hi
    }

    // The large queue's operations stay out of line: at its sizes a call is nothing next to
    // the cache misses, and inlined they would crowd the small-system path of every caller.
    #[cold]
    #[inline(never)]
    fn set(&mut self, slot: usize, t: S) {
        if self.is_hot(slot) {
            self.hot.set(slot - self.lo, t)
        } else {
            self.cold_present.set(slot, true);
            self.cold.set(slot, t)
        }
    }

    #[cold]
    #[inline(never)]
    fn remove(&mut self, slot: usize) {
        if self.is_hot(slot) {
            self.hot.remove(slot - self.lo)
        } else if self.cold_present.get(slot) {
            self.cold_present.set(slot, false);
            self.cold.remove(slot)
        }
    }

    #[cold]
    #[inline(never)]
    fn key(&self, slot: usize) -> Option<&S> {
        if self.is_hot(slot) {
            self.hot.key(slot - self.lo)
        } else if self.cold_present.get(slot) {
            self.cold.key(slot)
        } else {
            None
        }
    }

    /// The least (time, global slot), and whether it is in the hot part.
    #[cold]
    #[inline(never)]
    fn head(&mut self) -> Option<(&S, usize, bool)> {
        let lo = self.lo;
        self.hot.settle_front();
        let hot_day = self.hot.front.peek().map(|_| self.hot.day);
        if !self.cold.calibrated() {
            // The cold days are the hot ones' width and follow its current day, once that is
            // fixed (at the hot part's first look).
            if let (Some(per_unit), Some(day)) = (self.hot.per_unit, hot_day) {
                self.cold.calibrate(per_unit, day);
            }
        }
        // With a hot head, the cold part's current day is made the hot one's (never later), so
        // that an expiry filed a few days ahead of now goes to a bucket, not to a heap of every
        // day up to some far crossing. Every cold entry of a later day comes after the hot head
        // (the day of a time is monotone in it, and the hot head's day is at most the hot
        // current day), so only the cold current day competes. With no hot head, the cold part
        // goes on to its first day with an entry.
        self.cold.advance(hot_day);
        let hot = self.hot.front.peek();
        let cold = self.cold.front_peek();
        match (hot, cold) {
            (None, None) => None,
            (Some((t, h)), None) => Some((t, h + lo, true)),
            (None, Some((t, c))) => Some((t, c, false)),
            (Some((th, h)), Some((tc, c))) => {
                let h = h + lo;
                if th < tc || (th == tc && h < c) {
                    Some((th, h, true))
                } else {
                    Some((tc, c, false))
                }
            }
        }
    }

    #[cold]
    #[inline(never)]
    fn pop(&mut self) -> Option<(S, usize)> {
        let (_, _, hot) = self.head()?;
        if hot {
            self.hot.pop().map(|(t, s)| (t, s + self.lo))
        } else {
            let popped = self.cold.front_pop();
            if let Some((_, s)) = popped {
                self.cold_present.set(s, false);
            }
            popped
        }
    }
}

/// What the engine asks of its queue: [`EventQueue`] (any size), or the small queue
/// [`Split`] alone, which the engine takes as its own type when the system is small, so that
/// none of its operations asks which layout it is.
pub(crate) trait Queue<S: Scalar> {
    /// Schedule (or reschedule) `slot`, which lies in `part`, at `t`.
    fn set_in(&mut self, part: Part, slot: usize, t: S);
    /// Cancel `slot`, which lies in `part`, if scheduled.
    fn remove_in(&mut self, part: Part, slot: usize);
    /// The time `slot`, which lies in `part`, is scheduled at, if it is.
    fn key_in(&self, part: Part, slot: usize) -> Option<&S>;
    /// The time `slot` is scheduled at, if it is.
    fn key(&self, slot: usize) -> Option<&S>;
    /// The earliest (time, slot).
    fn peek(&mut self) -> Option<(S, usize)>;
    /// Remove and return the earliest slot (the engine, which has always read the head
    /// first, uses [`Queue::pop_head`]).
    #[cfg(test)]
    fn pop(&mut self) -> Option<(S, usize)>;
    /// Remove the earliest slot, which the caller has just read with [`Queue::peek`] as `slot`
    /// (lying in `part`) and has changed nothing since: the small queue removes it where it
    /// is, without looking for the minimum again; the others pop.
    fn pop_head(&mut self, part: Part, slot: usize);
    /// Whether the queue is large enough for the engine to prefetch (from [`PREFETCH_FROM`]
    /// hot slots; the smaller queues' data is in cache anyway).
    fn prefetches(&self) -> bool;
    /// Whether rescheduling every attempt slot at once costs O(n) (false for the calendar of
    /// the large queue, where rescheduling a slot not in its current day searches the days).
    fn reschedules_cheaply(&self) -> bool;
    /// When [`Queue::prefetches`], the hot slot `d` entries after the hot part's head
    /// ([`Calendar::ahead`]).
    fn hot_ahead(&self, d: usize) -> Option<usize>;
    /// When [`Queue::prefetches`], the slot at the head of the cold part's current day (the
    /// next hold expiry, end of gⁱ, crossing or window start, unless an attempt comes first).
    fn cold_head(&self) -> Option<usize>;
    /// When large, request the cold part's position entry of `slot` (a hint).
    fn prefetch_cold(&self, slot: usize);
    /// When large, request the cold part's entry of `slot`, where its time is (a hint that
    /// reads the position entry: [`Queue::prefetch_cold`] it some events before).
    fn prefetch_cold_entry(&self, slot: usize);
}

/// The small queue on its own: [`EventQueue`]'s `Split` case, operation by operation.
impl<S: Scalar> Queue<S> for Split<S> {
    #[inline(always)]
    fn set_in(&mut self, part: Part, slot: usize, t: S) {
        let (scan, local) = self.place_in(part, slot);
        scan.set(local, t)
    }
    #[inline(always)]
    fn remove_in(&mut self, part: Part, slot: usize) {
        let (scan, local) = self.place_in(part, slot);
        scan.remove(local)
    }
    #[inline(always)]
    fn key_in(&self, part: Part, slot: usize) -> Option<&S> {
        Split::key_in(self, part, slot)
    }
    #[inline(always)]
    fn key(&self, slot: usize) -> Option<&S> {
        Split::key(self, slot)
    }
    #[inline(always)]
    fn peek(&mut self) -> Option<(S, usize)> {
        self.find_min().map(|(t, s)| (t.clone(), s))
    }
    #[cfg(test)]
    fn pop(&mut self) -> Option<(S, usize)> {
        let (t, s) = self.find_min().map(|(t, s)| (t.clone(), s))?;
        let (part, local) = self.place(s);
        part.remove(local);
        Some((t, s))
    }
    #[inline(always)]
    fn pop_head(&mut self, part: Part, slot: usize) {
        debug_assert_eq!(self.find_min().map(|(_, s)| s), Some(slot), "not the head");
        self.remove_in(part, slot);
    }
    #[inline(always)]
    fn prefetches(&self) -> bool {
        false
    }
    #[inline(always)]
    fn reschedules_cheaply(&self) -> bool {
        true
    }
    #[inline(always)]
    fn hot_ahead(&self, _: usize) -> Option<usize> {
        None
    }
    #[inline(always)]
    fn cold_head(&self) -> Option<usize> {
        None
    }
    #[inline(always)]
    fn prefetch_cold(&self, _: usize) {}
    #[inline(always)]
    fn prefetch_cold_entry(&self, _: usize) {}
}

/// Every layout: the small one through its own [`Queue`] operations, the others through
/// theirs.
impl<S: Scalar> Queue<S> for EventQueue<S> {
    #[inline(always)]
    fn set_in(&mut self, part: Part, slot: usize, t: S) {
        match self {
            Self::Split(q) => q.set_in(part, slot, t),
            Self::Heap(q) => q.set(slot, t),
            Self::Large(q) => q.set(slot, t),
        }
    }
    #[inline(always)]
    fn remove_in(&mut self, part: Part, slot: usize) {
        match self {
            Self::Split(q) => q.remove_in(part, slot),
            Self::Heap(q) => q.remove(slot),
            Self::Large(q) => q.remove(slot),
        }
    }
    #[inline(always)]
    fn key_in(&self, part: Part, slot: usize) -> Option<&S> {
        match self {
            Self::Split(q) => Queue::key_in(q, part, slot),
            Self::Heap(q) => q.key(slot),
            Self::Large(q) => q.key(slot),
        }
    }
    #[inline(always)]
    fn key(&self, slot: usize) -> Option<&S> {
        match self {
            Self::Split(q) => Queue::key(q, slot),
            Self::Heap(q) => q.key(slot),
            Self::Large(q) => q.key(slot),
        }
    }
    #[inline(always)]
    fn peek(&mut self) -> Option<(S, usize)> {
        match self {
            Self::Split(q) => Queue::peek(q),
            Self::Heap(q) => q.peek().map(|(t, s)| (t.clone(), s)),
            Self::Large(q) => q.head().map(|(t, s, _)| (t.clone(), s)),
        }
    }
    #[cfg(test)]
    fn pop(&mut self) -> Option<(S, usize)> {
        match self {
            Self::Split(q) => Queue::pop(q),
            Self::Heap(q) => q.pop(),
            Self::Large(q) => q.pop(),
        }
    }
    #[inline(always)]
    fn pop_head(&mut self, part: Part, slot: usize) {
        match self {
            Self::Split(q) => q.pop_head(part, slot),
            Self::Heap(q) => {
                let popped = q.pop();
                debug_assert_eq!(popped.map(|(_, s)| s), Some(slot), "not the head");
            }
            Self::Large(q) => {
                let popped = q.pop();
                debug_assert_eq!(popped.map(|(_, s)| s), Some(slot), "not the head");
            }
        }
    }
    #[inline(always)]
    fn prefetches(&self) -> bool {
        matches!(self, Self::Large(q) if q.hot.prefetch)
    }
    #[inline]
    fn reschedules_cheaply(&self) -> bool {
        !matches!(self, Self::Large(_))
    }
    #[inline(always)]
    fn hot_ahead(&self, d: usize) -> Option<usize> {
        match self {
            Self::Split(_) | Self::Heap(_) => None,
            Self::Large(q) => q.hot.ahead(d).map(|s| s + q.lo),
        }
    }
    #[inline(always)]
    fn cold_head(&self) -> Option<usize> {
        match self {
            Self::Split(_) | Self::Heap(_) => None,
            Self::Large(q) => q.cold.front_peek().map(|(_, s)| s),
        }
    }
    #[inline(always)]
    fn prefetch_cold(&self, slot: usize) {
        if let Self::Large(q) = self {
            q.cold.prefetch(slot);
        }
    }
    #[inline(always)]
    fn prefetch_cold_entry(&self, slot: usize) {
        if let Self::Large(q) = self {
            q.cold.prefetch_entry(slot);
        }
    }
}

/// The engine's event queue.
#[derive(Debug, Clone)]
pub(crate) enum EventQueue<S> {
    /// At most 64 slots in each part.
    Split(Split<S>),
    /// Any number of slots.
    Heap(Heap<S>),
    /// From [`PREFETCH_FROM`] hot slots (boxed: the smaller paths keep their layout).
    Large(Box<Large<S>>),
}

impl<S: Scalar> EventQueue<S> {
    /// `slots` slots of which `hot` (a range) are rescheduled most often.
    pub(crate) fn new(slots: usize, hot: std::ops::Range<usize>) -> Self {
        let h = hot.end - hot.start;
        if h <= 64 && slots - h <= 64 {
            Self::Split(Split {
                hot: Scan::new(h, true),
                cold: Scan::new(slots - h, false),
                lo: hot.start,
                hi: hot.end,
            })
        } else if h >= PREFETCH_FROM {
            Self::Large(Box::new(Large::new(slots, hot)))
        } else {
            Self::Heap(Heap::new(slots))
        }
    }

    /// Schedule (or reschedule) `slot` at `t` (the engine uses [`Queue::set_in`]).
    #[cfg(test)]
    #[inline(always)]
    pub(crate) fn set(&mut self, slot: usize, t: S) {
        match self {
            Self::Split(q) => {
                let (part, local) = q.place(slot);
                part.set(local, t)
            }
            Self::Heap(q) => q.set(slot, t),
            Self::Large(q) => q.set(slot, t),
        }
    }

    /// Cancel `slot` if scheduled (the engine uses [`Queue::remove_in`]).
    #[cfg(test)]
    #[inline(always)]
    pub(crate) fn remove(&mut self, slot: usize) {
        match self {
            Self::Split(q) => {
                let (part, local) = q.place(slot);
                part.remove(local)
            }
            Self::Heap(q) => q.remove(slot),
            Self::Large(q) => q.remove(slot),
        }
    }

    /// Where `slot` lies against the hot range, as the queue's own operations find it (None
    /// for the indexed heap, which keeps no range: every part is the same to it).
    #[cfg(test)]
    pub(crate) fn part_of(&self, slot: usize) -> Option<Part> {
        let (lo, hi) = match self {
            Self::Split(q) => (q.lo, q.hi),
            Self::Large(q) => (q.lo, q.hi),
            Self::Heap(_) => return None,
        };
        Some(if slot < lo {
            Part::Below
        } else if slot < hi {
            Part::Hot
        } else {
            Part::Above
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_by_time_then_slot_and_updates_keys() {
        for mut q in [
            EventQueue::<f64>::new(8, 1..4),
            EventQueue::<f64>::new(8, 0..0),
            EventQueue::<f64>::Heap(Heap::new(8)),
            EventQueue::<f64>::Large(Box::new(Large::new(8, 1..4))),
            EventQueue::<f64>::Large(Box::new(Large::new(8, 0..8))),
            EventQueue::<f64>::Large(Box::new(Large::new(8, 0..0))),
        ] {
            check(&mut q);
        }
    }

    /// The large queue (a [`Calendar`] for the hot slots, prefetching or not) against the
    /// indexed heap alone, under random operations on every slot, ties included: the
    /// same keys, heads and pops at every step.
    #[test]
    fn large_queue_agrees_with_the_indexed_heap() {
        use rand::{Rng, SeedableRng};
        for (slots, hot, steps) in [
            (40, 8..32, 20_000),
            (12, 0..12, 5_000),
            (5 * PREFETCH_FROM, PREFETCH_FROM..2 * PREFETCH_FROM, 300_000),
        ] {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(slots as u64);
            let mut large = Large::<f64>::new(slots, hot.clone());
            let mut heap = Heap::<f64>::new(slots);
            for step in 0..steps {
                // Mostly the engine's pattern (reschedule the head later), then anything.
                let head = heap.peek().map(|(t, s)| (*t, s));
                let op = rng.random_range(0..10);
                match (op, head) {
                    (0..=4, Some((t, s))) => {
                        let later = t + rng.random_range(0..4) as f64 * 0.25;
                        large.set(s, later);
                        heap.set(s, later);
                    }
                    (5, Some(_)) => assert_eq!(large.pop(), heap.pop(), "step {step}"),
                    (6, _) => {
                        let s = rng.random_range(0..slots);
                        large.remove(s);
                        heap.remove(s);
                    }
                    (7, _) => {
                        // Far beyond the buckets' days, over more days than they hold, and
                        // moved there again (earlier or later) among a few slots: the
                        // overflow heap's moves in place, whose order matters across days.
                        let s = rng.random_range(0..slots.min(64));
                        let now = head.map_or(0.0, |(t, _)| t);
                        let t = now + 1e4 + rng.random_range(0..100_000) as f64 * 0.5;
                        large.set(s, t);
                        heap.set(s, t);
                    }
                    _ => {
                        let s = rng.random_range(0..slots);
                        let t = rng.random_range(0..64) as f64 * 0.5;
                        large.set(s, t);
                        heap.set(s, t);
                    }
                }
                let probe = rng.random_range(0..slots);
                assert_eq!(large.key(probe), heap.key(probe), "step {step}");
                let lh = large.head().map(|(t, s, _)| (*t, s));
                assert_eq!(lh, heap.peek().map(|(t, s)| (*t, s)), "step {step}");
            }
            while let Some(p) = heap.pop() {
                assert_eq!(large.pop(), Some(p));
            }
            assert_eq!(large.pop(), None);
        }
    }

    /// A day loaded from an unsorted bucket pops in (time, slot) order whatever its positions
    /// in the day say: spread, all in one part, out of range or NaN (the insertion sort orders
    /// what the parts leave), with ties between slots; entries put in later keep the order.
    #[test]
    fn sorted_day_pops_in_queue_order() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
        let positions: [fn(&f64) -> f64; 4] = [|t| *t, |_| 0.5, |t| 3.0 - 7.0 * t, |_| f64::NAN];
        for (case, within) in positions.iter().enumerate() {
            for len in [0, 1, 15, 16, 17, 1000, 3000] {
                let slots = 4096;
                let mut day = SortedDay::<f64>::new(slots);
                let mut chosen: Vec<usize> = (0..slots).collect();
                for k in 0..len {
                    let j = rng.random_range(k..slots);
                    chosen.swap(k, j);
                }
                // Times in [0, 1) on a coarse grid: many ties.
                let entries: Vec<(f64, u32)> = chosen[..len]
                    .iter()
                    .map(|&s| (rng.random_range(0..200) as f64 / 200.0, s as u32))
                    .collect();
                day.load(entries.iter().cloned(), within);
                let mut expected: Vec<(f64, usize)> =
                    entries.iter().map(|&(t, s)| (t, s as usize)).collect();
                // A few more put in place, one taken out.
                for &s in &chosen[len..(len + 5).min(slots)] {
                    let t = rng.random_range(0..200) as f64 / 200.0;
                    day.insert(s, t);
                    expected.push((t, s));
                }
                if let Some(&(_, s)) = expected.get(expected.len() / 2) {
                    day.remove(s);
                    assert!(!day.contains(s));
                    expected.retain(|e| e.1 != s);
                }
                expected.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                let mut popped = Vec::new();
                while let Some(e) = day.pop() {
                    popped.push(e);
                }
                assert_eq!(popped, expected, "positions {case}, {len} entries");
            }
        }
    }

    /// The calendar's width is fixed from a dense first burst; later keys far beyond its days
    /// go to the overflow heap, empty stretches are jumped, and keys before the current day go
    /// to the front: still the indexed heap's order.
    #[test]
    fn calendar_overflow_and_jumps_keep_the_order() {
        use rand::{Rng, SeedableRng};
        let (slots, hot) = (3 * PREFETCH_FROM, PREFETCH_FROM..2 * PREFETCH_FROM);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        let mut large = Large::<f64>::new(slots, hot.clone());
        let mut heap = Heap::<f64>::new(slots);
        for s in hot.clone().step_by(7) {
            let t = rng.random_range(0..1000) as f64 * 1e-6;
            large.set(s, t);
            heap.set(s, t);
        }
        for step in 0..200_000 {
            let head = heap.peek().map(|(t, s)| (*t, s));
            match (rng.random_range(0..10), head) {
                (0..=5, Some((t, s))) => {
                    // Mostly a slot ahead, sometimes far beyond the calendar's days.
                    let later = if rng.random_range(0..50) == 0 {
                        t + rng.random_range(1..100) as f64
                    } else {
                        t + rng.random_range(0..2000) as f64 * 1e-6
                    };
                    large.set(s, later);
                    heap.set(s, later);
                }
                (6, Some(_)) => assert_eq!(large.pop(), heap.pop(), "step {step}"),
                (7, _) => {
                    let s = rng.random_range(hot.clone());
                    large.remove(s);
                    heap.remove(s);
                }
                _ => {
                    let s = rng.random_range(0..slots);
                    let t = rng.random_range(0..100_000) as f64 * 1e-3;
                    large.set(s, t);
                    heap.set(s, t);
                }
            }
            if step % 64 == 0 {
                let probe = rng.random_range(0..slots);
                assert_eq!(large.key(probe), heap.key(probe), "step {step}");
            }
            let lh = large.head().map(|(t, s, _)| (*t, s));
            assert_eq!(lh, heap.peek().map(|(t, s)| (*t, s)), "step {step}");
        }
        while let Some(p) = heap.pop() {
            assert_eq!(large.pop(), Some(p));
        }
        assert_eq!(large.pop(), None);
    }

    /// The cold part of the large queue ([`DayHeap`]) as the engine uses it: attempts popped
    /// and rescheduled up to a slot ahead; expiries a fraction of a slot ahead, rescheduled or
    /// cancelled anywhere in the queue; crossings far ahead, at +∞, or before the current time
    /// (a stale key); stretches with no attempt queued (the cold days go on alone, and the hot
    /// ones then start behind them); ties. Against the indexed heap alone: the same keys, heads
    /// and pops at every step.
    #[test]
    fn cold_days_follow_the_hot_day() {
        use rand::{Rng, SeedableRng};
        let n = PREFETCH_FROM;
        let (slots, hot) = (5 * n, 3 * n..4 * n);
        for seed in 0..3u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(100 + seed);
            let mut large = Large::<f64>::new(slots, hot.clone());
            let mut heap = Heap::<f64>::new(slots);
            let slot_len = 1e-3;
            let grid = |x: f64| (x * 1e7).round() * 1e-7;
            // A few cold entries before any attempt (window starts at 0, crossings from 1 on),
            // and for the first steps no other: the cold part then holds only far entries, as
            // in the engine before the first success.
            for i in 0..2000 {
                let t = if i % 2 == 0 {
                    0.0
                } else {
                    1.0 + rng.random_range(0..100) as f64
                };
                large.set(i, t);
                heap.set(i, t);
            }
            let mut now = 0.0f64;
            for step in 0..250_000u64 {
                // Every 60 000 steps, 10 000 steps without attempts.
                let attempts_on = step % 60_000 < 50_000;
                if step % 60_000 == 50_000 {
                    for s in hot.clone() {
                        large.remove(s);
                        heap.remove(s);
                    }
                }
                if step % 60_000 == 0 {
                    for s in hot.clone() {
                        let t = grid(now + rng.random_range(0.0..slot_len));
                        large.set(s, t);
                        heap.set(s, t);
                    }
                }
                let i = rng.random_range(0..n);
                let op = match rng.random_range(0..12) {
                    6 | 7 | 10 if step < 3000 => 9,
                    op => op,
                };
                match op {
                    0..=5 => match heap.peek().map(|(t, s)| (*t, s)) {
                        Some((t, s)) if hot.contains(&s) && attempts_on => {
                            now = t;
                            let later = grid(t + rng.random_range(0.0..slot_len));
                            large.set(s, later);
                            heap.set(s, later);
                        }
                        Some(_) => {
                            let popped = heap.pop();
                            if let Some((t, _)) = popped {
                                now = t;
                            }
                            assert_eq!(large.pop(), popped, "seed {seed} step {step}");
                        }
                        None => {}
                    },
                    6 | 7 => {
                        // An expiry (slots n..2n) or an end of gⁱ (2n..3n) a fraction of a
                        // slot ahead, on a grid coarse enough for ties.
                        let s = n * rng.random_range(1..3) + i;
                        let t = grid(now + rng.random_range(0.0..0.9 * slot_len));
                        large.set(s, t);
                        heap.set(s, t);
                    }
                    8 => {
                        let s = n * rng.random_range(0..5) + i;
                        if !hot.contains(&s) || attempts_on {
                            large.remove(s);
                            heap.remove(s);
                        }
                    }
                    9 => {
                        // A crossing (slots 4n..5n): far ahead, at +∞, or stale.
                        let s = 4 * n + i;
                        let t = match rng.random_range(0..4) {
                            0 => f64::INFINITY,
                            1 => now - rng.random_range(0.0..slot_len),
                            _ => now + rng.random_range(0.0..50.0),
                        };
                        large.set(s, t);
                        heap.set(s, t);
                    }
                    10 => {
                        // A window start (slots 0..n) a few slots ahead.
                        let t = grid(now + rng.random_range(0.0..8.0 * slot_len));
                        large.set(i, t);
                        heap.set(i, t);
                    }
                    _ => {
                        let probe = rng.random_range(0..slots);
                        assert_eq!(large.key(probe), heap.key(probe), "seed {seed} step {step}");
                    }
                }
                let lh = large.head().map(|(t, s, _)| (*t, s));
                assert_eq!(
                    lh,
                    heap.peek().map(|(t, s)| (*t, s)),
                    "seed {seed} step {step}"
                );
                // The cost the design is for: while attempts are queued, the cold current day
                // is the hot one, so its heap holds that day's few entries (and stale ones),
                // not every expiry before some far crossing.
                if attempts_on && step % 1000 == 999 {
                    let front = large.cold.front.heap.len();
                    assert!(
                        front < 2000,
                        "seed {seed} step {step}: {front} in the cold day"
                    );
                }
            }
            for s in 0..slots {
                assert_eq!(large.key(s), heap.key(s), "seed {seed} slot {s}");
            }
            while let Some(p) = heap.pop() {
                assert_eq!(large.pop(), Some(p), "seed {seed}");
            }
            assert_eq!(large.pop(), None);
        }
    }

    /// [`DayHeap`] alone, its width fixed at a random step and its current day from then on
    /// the first with an entry: the indexed heap's keys, heads and pops, with removals anywhere,
    /// times before the current day, beyond its days and infinite.
    #[test]
    fn day_heap_agrees_with_the_indexed_heap() {
        use rand::{Rng, SeedableRng};
        let slots = 3000;
        for seed in 0..6u64 {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mut days = DayHeap::<f64>::new(slots);
            let mut heap = Heap::<f64>::new(slots);
            let calibrate_at = rng.random_range(0..2000);
            let per_unit = [1.0, 1e3, 1e6][seed as usize % 3];
            let mut now = 0.0f64;
            for step in 0..40_000 {
                if step == calibrate_at {
                    let day = Calendar::<f64>::day_of(per_unit, &now);
                    days.calibrate(per_unit, day);
                }
                let s = rng.random_range(0..slots);
                match rng.random_range(0..8) {
                    0..=2 => {
                        let popped = heap.pop();
                        if let Some((t, _)) = popped {
                            now = t;
                        }
                        assert_eq!(days.pop(), popped, "seed {seed} step {step}");
                    }
                    3 => {
                        days.remove(s);
                        heap.remove(s);
                    }
                    4 => {
                        let t = match rng.random_range(0..4) {
                            0 => f64::INFINITY,
                            1 => now - rng.random_range(0.0..1.0),
                            2 => now + rng.random_range(0.0..1e4),
                            _ => -rng.random_range(0.0..1e3),
                        };
                        days.set(s, t);
                        heap.set(s, t);
                    }
                    _ => {
                        let t = now + (rng.random_range(0..1000) as f64) * 1e-5;
                        days.set(s, t);
                        heap.set(s, t);
                    }
                }
                let probe = rng.random_range(0..slots);
                assert_eq!(days.key(probe), heap.key(probe), "seed {seed} step {step}");
                // The entry a position points to (what `prefetch_entry` requests) is the
                // slot's own; a slot beyond the queue has none.
                assert_eq!(
                    days.entry(probe).map(|e| (e.0, e.1 as usize)),
                    heap.key(probe).map(|k| (*k, probe)),
                    "seed {seed} step {step}"
                );
                days.prefetch_entry(probe);
                assert!(days.entry(slots + step).is_none());
                days.prefetch_entry(slots + step);
                let dh = days.peek().map(|(t, s)| (*t, s));
                assert_eq!(
                    dh,
                    heap.peek().map(|(t, s)| (*t, s)),
                    "seed {seed} step {step}"
                );
            }
            while let Some(p) = heap.pop() {
                assert_eq!(days.pop(), Some(p), "seed {seed}");
            }
            assert_eq!(days.pop(), None);
        }
    }

    /// The queue's specification, independently: the least (time, slot) of an ordered set.
    /// (Times here are ≥ 0, whose bit patterns order as the numbers do.)
    struct Reference {
        keys: Vec<Option<f64>>,
        set: std::collections::BTreeSet<(u64, usize)>,
    }

    impl Reference {
        fn new(slots: usize) -> Self {
            Self {
                keys: vec![None; slots],
                set: Default::default(),
            }
        }
        fn remove(&mut self, slot: usize) {
            if let Some(t) = self.keys[slot].take() {
                self.set.remove(&(t.to_bits(), slot));
            }
        }
        fn set(&mut self, slot: usize, t: f64) {
            assert!(t >= 0.0);
            self.remove(slot);
            self.keys[slot] = Some(t);
            self.set.insert((t.to_bits(), slot));
        }
        fn peek(&self) -> Option<(f64, usize)> {
            self.set.first().map(|&(b, s)| (f64::from_bits(b), s))
        }
        fn pop(&mut self) -> Option<(f64, usize)> {
            let (t, s) = self.peek()?;
            self.remove(s);
            Some((t, s))
        }
    }

    /// The indexed heap (4-ary, and binary) against the ordered set, under random operations on every slot
    /// (ties, moves earlier and later, removals of absent and present slots, slots at every
    /// depth) and at sizes that fill its last level partly and wholly: the same keys, heads
    /// and pops at every step.
    #[test]
    fn indexed_heap_agrees_with_an_ordered_set() {
        agrees_with_an_ordered_set::<4>();
        agrees_with_an_ordered_set::<2>();
    }

    fn agrees_with_an_ordered_set<const ARITY: usize>() {
        use rand::{Rng, SeedableRng};
        for (slots, steps) in [
            (1, 200),
            (5, 2_000),
            (21, 5_000),
            (85, 20_000),
            (1000, 50_000),
        ] {
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(slots as u64 + 1);
            let mut heap = Heap::<f64, ARITY>::new(slots);
            let mut reference = Reference::new(slots);
            for step in 0..steps {
                let s = rng.random_range(0..slots);
                match rng.random_range(0..10) {
                    0..=5 => {
                        let t = rng.random_range(0..32) as f64 * 0.25;
                        heap.set(s, t);
                        reference.set(s, t);
                    }
                    6 | 7 => {
                        heap.remove(s);
                        reference.remove(s);
                    }
                    _ => assert_eq!(heap.pop(), reference.pop(), "step {step}"),
                }
                let probe = rng.random_range(0..slots);
                assert_eq!(
                    heap.key(probe).copied(),
                    reference.keys[probe],
                    "step {step}"
                );
                assert_eq!(
                    heap.peek().map(|(t, s)| (*t, s)),
                    reference.peek(),
                    "step {step}"
                );
            }
            while let Some(p) = reference.pop() {
                assert_eq!(heap.pop(), Some(p));
            }
            assert_eq!(heap.pop(), None);
        }
    }

    /// The small queue as the engine's own type (`Queue for Split`, whose operations repeat
    /// `EventQueue`'s `Split` case), that case itself and the large layout against the indexed
    /// heap through `EventQueue`, under random operations on every slot given with their
    /// parts, ties included, and the head removed as the engine removes it
    /// (`Queue::pop_head`): the same keys, heads and pops at every step.
    #[test]
    fn small_queue_as_its_own_type_agrees_with_the_indexed_heap() {
        use rand::{Rng, SeedableRng};
        for (slots, hot) in [
            (30, 18..24),
            (5, 3..4),
            (8, 0..8),
            (8, 0..0),
            (128, 48..112),
        ] {
            let EventQueue::Split(mut small) = EventQueue::<f64>::new(slots, hot.clone()) else {
                panic!("{slots} slots, hot {hot:?}: not the small layout");
            };
            let mut via_enum = EventQueue::<f64>::new(slots, hot.clone());
            let mut large = EventQueue::Large(Box::new(Large::new(slots, hot.clone())));
            let mut heap = EventQueue::Heap(Heap::new(slots));
            let part = |s: usize| {
                if s < hot.start {
                    Part::Below
                } else if s < hot.end {
                    Part::Hot
                } else {
                    Part::Above
                }
            };
            let seed = (slots * 10_000 + hot.start * 100 + hot.end) as u64;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            for step in 0..20_000 {
                let s = rng.random_range(0..slots);
                match rng.random_range(0..8) {
                    0..=3 => {
                        // a coarse grid of times, so that ties are frequent
                        let t = rng.random_range(0..40) as f64 * 0.25;
                        Queue::set_in(&mut small, part(s), s, t);
                        Queue::set_in(&mut via_enum, part(s), s, t);
                        Queue::set_in(&mut large, part(s), s, t);
                        Queue::set_in(&mut heap, part(s), s, t);
                    }
                    4 => {
                        Queue::remove_in(&mut small, part(s), s);
                        Queue::remove_in(&mut via_enum, part(s), s);
                        Queue::remove_in(&mut large, part(s), s);
                        Queue::remove_in(&mut heap, part(s), s);
                    }
                    5 => {
                        let popped = Queue::pop(&mut heap);
                        assert_eq!(Queue::pop(&mut small), popped, "step {step}");
                        assert_eq!(Queue::pop(&mut via_enum), popped, "step {step}");
                        assert_eq!(Queue::pop(&mut large), popped, "step {step}");
                    }
                    6 => {
                        // The engine's way: the head read, then removed as the known slot
                        // (the heads were compared after the step before).
                        if let Some((_, h)) = Queue::peek(&mut heap) {
                            for q in [&mut via_enum, &mut large, &mut heap] {
                                Queue::pop_head(q, part(h), h);
                            }
                            Queue::pop_head(&mut small, part(h), h);
                        }
                    }
                    _ => {}
                }
                assert_eq!(
                    Queue::key_in(&small, part(s), s),
                    Queue::key_in(&heap, part(s), s),
                    "step {step}"
                );
                assert_eq!(
                    Queue::key_in(&via_enum, part(s), s),
                    Queue::key_in(&heap, part(s), s),
                    "step {step}"
                );
                assert_eq!(Queue::key(&small, s), Queue::key(&heap, s), "step {step}");
                assert_eq!(
                    Queue::peek(&mut via_enum),
                    Queue::peek(&mut heap),
                    "step {step}"
                );
                assert_eq!(
                    Queue::peek(&mut small),
                    Queue::peek(&mut heap),
                    "step {step}"
                );
                assert_eq!(
                    Queue::peek(&mut large),
                    Queue::peek(&mut heap),
                    "step {step}"
                );
            }
            while let Some(p) = Queue::pop(&mut heap) {
                assert_eq!(Queue::pop(&mut small), Some(p));
                assert_eq!(Queue::pop(&mut via_enum), Some(p));
                assert_eq!(Queue::pop(&mut large), Some(p));
            }
            assert_eq!(Queue::pop(&mut small), None);
            assert_eq!(Queue::pop(&mut via_enum), None);
            assert_eq!(Queue::pop(&mut large), None);
        }
    }

    fn check(q: &mut EventQueue<f64>) {
        q.set(3, 2.0);
        q.set(1, 2.0);
        q.set(5, 1.0);
        q.set(7, 3.0);
        q.set(7, 0.5);
        q.remove(5);
        q.set(2, 9.0);
        q.set(2, 2.5);
        let mut out = Vec::new();
        while let Some((t, s)) = q.pop() {
            out.push((t, s));
        }
        assert_eq!(out, vec![(0.5, 7), (2.0, 1), (2.0, 3), (2.5, 2)]);
    }
}
