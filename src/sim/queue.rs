//! The event queue: one slot per (kind, agent), so rescheduling an event (a new crossing time, a
//! cancelled hold expiry) is a key update, not a stale entry. Slots are numbered kind · n + agent,
//! so comparing (time, slot) orders same-time events by kind, then agent: the engine's
//! deterministic tie-break. For small systems (such as the paper's 6 agents) the queue is two
//! flat arrays scanned for their minimum (attempts, rescheduled at every event, apart from the
//! rest), which beats a heap at that size; beyond 64 slots per part, an indexed binary heap
//! (O(log n) per operation).
use crate::exact::Scalar;

const NONE: u32 = u32::MAX;

#[derive(Debug, Clone)]
pub(crate) struct Heap<S> {
    /// (time, slot), a binary min-heap; keys inline so that sifting touches contiguous memory.
    heap: Vec<(S, u32)>,
    pos: Vec<u32>,
}

#[inline]
fn less<S: Scalar>(a: &(S, u32), b: &(S, u32)) -> bool {
    // Times are never NaN, so the partial order is total here.
    a.0 < b.0 || (a.1 < b.1 && a.0 == b.0)
}

impl<S: Scalar> Heap<S> {
    pub(crate) fn new(slots: usize) -> Self {
        Self {
            heap: Vec::with_capacity(slots),
            pos: vec![NONE; slots],
        }
    }

    fn sift_up(&mut self, mut i: usize) {
        while i > 0 {
            let parent = (i - 1) / 2;
            if !less(&self.heap[i], &self.heap[parent]) {
                break;
            }
            self.heap.swap(i, parent);
            self.pos[self.heap[i].1 as usize] = i as u32;
            i = parent;
        }
        self.pos[self.heap[i].1 as usize] = i as u32;
    }

    fn sift_down(&mut self, mut i: usize) {
        let len = self.heap.len();
        loop {
            let l = 2 * i + 1;
            if l >= len {
                break;
            }
            let r = l + 1;
            let c = if r < len && less(&self.heap[r], &self.heap[l]) {
                r
            } else {
                l
            };
            if !less(&self.heap[c], &self.heap[i]) {
                break;
            }
            self.heap.swap(i, c);
            self.pos[self.heap[i].1 as usize] = i as u32;
            i = c;
        }
        self.pos[self.heap[i].1 as usize] = i as u32;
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

/// A flat queue for at most 64 slots: keys in an array, presence in a bit mask, the minimum
/// cached between updates.
#[derive(Debug, Clone)]
pub(crate) struct Scan<S> {
    keys: Vec<S>,
    present: u64,
    min: Option<usize>,
}

impl<S: Scalar> Scan<S> {
    fn new(slots: usize) -> Self {
        assert!(slots <= 64);
        Self {
            keys: vec![S::far_future(); slots],
            present: 0,
            min: None,
        }
    }

    #[inline]
    fn set(&mut self, slot: usize, t: S) {
        match self.min {
            // The minimum moving earlier (or staying) is still the minimum; only a later key
            // forces a rescan.
            Some(m) if m == slot => {
                if !matches!(
                    t.partial_cmp(&self.keys[slot]),
                    Some(std::cmp::Ordering::Less | std::cmp::Ordering::Equal)
                ) {
                    self.min = None;
                }
                self.keys[slot] = t;
            }
            Some(m) => {
                self.keys[slot] = t;
                let (k, km) = (&self.keys[slot], &self.keys[m]);
                if k < km || (k == km && slot < m) {
                    self.min = Some(slot);
                }
            }
            None => self.keys[slot] = t,
        }
        self.present |= 1 << slot;
    }

    #[inline]
    fn remove(&mut self, slot: usize) {
        if self.present >> slot & 1 == 1 {
            self.present &= !(1 << slot);
            self.keys[slot] = S::far_future();
            if self.min == Some(slot) {
                self.min = None;
            }
        }
    }

    #[inline]
    fn key(&self, slot: usize) -> Option<&S> {
        (self.present >> slot & 1 == 1).then(|| &self.keys[slot])
    }

    #[inline]
    fn find_min(&mut self) -> Option<usize> {
        if self.present == 0 {
            return None;
        }
        if self.min.is_none() {
            // Empty slots hold far_future(), so a branch-free scan of the whole array works;
            // strict < keeps the smallest slot among equal times.
            let mut best = 0;
            let mut best_key = &self.keys[0];
            for (s, k) in self.keys.iter().enumerate().skip(1) {
                if k < best_key {
                    best = s;
                    best_key = k;
                }
            }
            self.min = Some(best);
        }
        self.min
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
    #[inline]
    fn place(&mut self, slot: usize) -> (&mut Scan<S>, usize) {
        if (self.lo..self.hi).contains(&slot) {
            (&mut self.hot, slot - self.lo)
        } else if slot < self.lo {
            (&mut self.cold, slot)
        } else {
            (&mut self.cold, slot - (self.hi - self.lo))
        }
    }

    #[inline]
    fn global(&self, hot: bool, local: usize) -> usize {
        if hot {
            local + self.lo
        } else if local < self.lo {
            local
        } else {
            local + (self.hi - self.lo)
        }
    }

    #[inline]
    fn key(&self, slot: usize) -> Option<&S> {
        if (self.lo..self.hi).contains(&slot) {
            self.hot.key(slot - self.lo)
        } else if slot < self.lo {
            self.cold.key(slot)
        } else {
            self.cold.key(slot - (self.hi - self.lo))
        }
    }

    #[inline]
    fn find_min(&mut self) -> Option<(bool, usize)> {
        match (self.hot.find_min(), self.cold.find_min()) {
            (None, None) => None,
            (Some(h), None) => Some((true, h)),
            (None, Some(c)) => Some((false, c)),
            (Some(h), Some(c)) => {
                let (kh, kc) = (&self.hot.keys[h], &self.cold.keys[c]);
                let hot_first =
                    kh < kc || (kh == kc && self.global(true, h) < self.global(false, c));
                Some(if hot_first { (true, h) } else { (false, c) })
            }
        }
    }
}

/// Where a slot of the [`Calendar`] is.
const FRONT: u32 = u32::MAX - 1;
const OVERFLOW: u32 = u32::MAX - 2;

/// A slot of the [`Calendar`]: its key, where it is (`NONE`, `FRONT`, `OVERFLOW` or a ring
/// bucket) and its index there; one 16-byte record, so that locating a slot is one cache line.
#[derive(Debug, Clone)]
struct Entry<S> {
    key: S,
    place: u32,
    idx: u32,
}

/// Smallest number of agents (hot slots) for which `EventQueue::new` picks the [`Calendar`]
/// over the [`Heap`] (f64 only): below it the heap fits in the caches and is as fast.
pub(crate) const CALENDAR_MIN_HOT: usize = 1024;

/// The queue for many agents (f64 times): a calendar of buckets of width w over the near future,
/// a small binary heap for the current bucket and one for the far future.
///
/// ```text
/// bucket(t) = ⌊(t − origin)/w⌋          (monotone in t: equal times share a bucket)
/// front     = the entries with bucket ≤ cur, a binary heap on (time, slot)
/// ring[b mod B] = the entries with cur < bucket < cur + B, unsorted
/// overflow  = the entries with bucket ≥ cur + B, a binary heap on (time, slot)
/// ```
/// Every entry of a later bucket is strictly later in time, so the front's minimum is the
/// queue's minimum and the order is exactly the heap's: time, then slot. Each agent has one
/// pending attempt within about 2Δⁱ, so rescheduling an attempt is an append to a bucket
/// instead of a sift through log₂(5n) levels of a heap that does not fit in the caches (the
/// cause of the super-logarithmic cost per attempt at large n). w is chosen from the keys present
/// (about two entries per bucket) when the queue is first read and again whenever the front
/// and the ring run empty; a poor w only makes the front or the overflow heap larger, never
/// changes the order.
#[derive(Debug, Clone)]
pub(crate) struct Calendar<S> {
    /// The records, agent-major: slot kind·n + i is record i·kinds + kind, so that the events
    /// of one agent share cache lines (the slot number itself still orders ties).
    slots: Vec<Entry<S>>,
    layout: Layout,
    front: Vec<(S, u32)>,
    ring: Vec<Vec<(S, u32)>>,
    in_ring: usize,
    overflow: Vec<(S, u32)>,
    cur: i64,
    origin: f64,
    inv_width: f64,
    tuned: bool,
}

/// Slot kind·n + i ↦ record i·kinds + kind.
#[derive(Debug, Clone, Copy)]
struct Layout {
    n: usize,
    kinds: usize,
}

impl Layout {
    #[inline]
    fn of(self, slot: usize) -> usize {
        (slot % self.n) * self.kinds + slot / self.n
    }
}

/// A binary min-heap on (time, slot) whose positions are written back into the slots' records.
mod ranked {
    use super::{less, Entry, Layout};
    use crate::exact::Scalar;

    pub(super) fn push<S: Scalar>(
        h: &mut Vec<(S, u32)>,
        slots: &mut [Entry<S>],
        at: Layout,
        e: (S, u32),
    ) {
        h.push(e);
        let i = h.len() - 1;
        sift_up(h, slots, at, i);
    }

    pub(super) fn remove_at<S: Scalar>(
        h: &mut Vec<(S, u32)>,
        slots: &mut [Entry<S>],
        at: Layout,
        i: usize,
    ) -> (S, u32) {
        let last = h.pop().expect("non-empty");
        if i == h.len() {
            return last;
        }
        let out = std::mem::replace(&mut h[i], last);
        let i = sift_up(h, slots, at, i);
        sift_down(h, slots, at, i);
        out
    }

    pub(super) fn sift_up<S: Scalar>(
        h: &mut [(S, u32)],
        slots: &mut [Entry<S>],
        at: Layout,
        mut i: usize,
    ) -> usize {
        while i > 0 {
            let parent = (i - 1) / 2;
            if !less(&h[i], &h[parent]) {
                break;
            }
            h.swap(i, parent);
            slots[at.of(h[i].1 as usize)].idx = i as u32;
            i = parent;
        }
        slots[at.of(h[i].1 as usize)].idx = i as u32;
        i
    }

    pub(super) fn sift_down<S: Scalar>(
        h: &mut [(S, u32)],
        slots: &mut [Entry<S>],
        at: Layout,
        mut i: usize,
    ) {
        let len = h.len();
        loop {
            let l = 2 * i + 1;
            if l >= len {
                break;
            }
            let r = l + 1;
            let c = if r < len && less(&h[r], &h[l]) { r } else { l };
            if !less(&h[c], &h[i]) {
                break;
            }
            h.swap(i, c);
            slots[at.of(h[i].1 as usize)].idx = i as u32;
            i = c;
        }
        slots[at.of(h[i].1 as usize)].idx = i as u32;
    }
}

impl<S: Scalar> Calendar<S> {
    pub(crate) fn new(slots: usize, hot: usize) -> Self {
        let buckets = (2 * hot).next_power_of_two().max(64);
        let n = hot.max(1);
        Self {
            layout: Layout {
                n,
                kinds: slots.div_ceil(n),
            },
            slots: (0..slots.div_ceil(n) * n)
                .map(|_| Entry {
                    key: S::zero(),
                    place: NONE,
                    idx: 0,
                })
                .collect(),
            front: Vec::new(),
            ring: vec![Vec::new(); buckets],
            in_ring: 0,
            overflow: Vec::new(),
            cur: 0,
            origin: 0.0,
            inv_width: 0.0,
            tuned: false,
        }
    }

    /// Where a key goes: `FRONT`, `OVERFLOW` or its ring bucket.
    #[inline]
    fn place_of(&self, t: &S) -> u32 {
        if !self.tuned {
            return OVERFLOW;
        }
        let b = ((t.to_f64() - self.origin) * self.inv_width).floor();
        let span = self.ring.len() as i64;
        // NaN (an infinite time) goes to the overflow too.
        if b.is_nan() || b >= (self.cur + span) as f64 {
            OVERFLOW
        } else if b <= self.cur as f64 {
            FRONT
        } else {
            (b as i64 & (span - 1)) as u32
        }
    }

    #[inline]
    fn insert(&mut self, slot: usize, t: S) {
        let place = self.place_of(&t);
        self.slots[self.layout.of(slot)].key = t.clone();
        self.slots[self.layout.of(slot)].place = place;
        match place {
            FRONT => ranked::push(
                &mut self.front,
                &mut self.slots,
                self.layout,
                (t, slot as u32),
            ),
            OVERFLOW => ranked::push(
                &mut self.overflow,
                &mut self.slots,
                self.layout,
                (t, slot as u32),
            ),
            r => {
                let bucket = &mut self.ring[r as usize];
                self.slots[self.layout.of(slot)].idx = bucket.len() as u32;
                bucket.push((t, slot as u32));
                self.in_ring += 1;
            }
        }
    }

    /// Take `slot` out of wherever it is (it must be present).
    #[inline]
    fn detach(&mut self, slot: usize) {
        let Entry { place, idx, .. } = self.slots[self.layout.of(slot)];
        let idx = idx as usize;
        match place {
            FRONT => {
                ranked::remove_at(&mut self.front, &mut self.slots, self.layout, idx);
            }
            OVERFLOW => {
                ranked::remove_at(&mut self.overflow, &mut self.slots, self.layout, idx);
            }
            r => {
                let bucket = &mut self.ring[r as usize];
                bucket.swap_remove(idx);
                if let Some(moved) = bucket.get(idx) {
                    self.slots[self.layout.of(moved.1 as usize)].idx = idx as u32;
                }
                self.in_ring -= 1;
            }
        }
        self.slots[self.layout.of(slot)].place = NONE;
    }

    #[inline]
    pub(crate) fn set(&mut self, slot: usize, t: S) {
        let place = self.slots[self.layout.of(slot)].place;
        if place == NONE {
            self.insert(slot, t);
        } else if place == FRONT && self.place_of(&t) == FRONT {
            let i = self.slots[self.layout.of(slot)].idx as usize;
            let up = t < self.front[i].0;
            self.front[i].0 = t.clone();
            self.slots[self.layout.of(slot)].key = t;
            if up {
                ranked::sift_up(&mut self.front, &mut self.slots, self.layout, i);
            } else {
                ranked::sift_down(&mut self.front, &mut self.slots, self.layout, i);
            }
        } else {
            self.detach(slot);
            self.insert(slot, t);
        }
    }

    #[inline]
    pub(crate) fn remove(&mut self, slot: usize) {
        if self.slots[self.layout.of(slot)].place != NONE {
            self.detach(slot);
        }
    }

    #[inline]
    pub(crate) fn key(&self, slot: usize) -> Option<&S> {
        let e = &self.slots[self.layout.of(slot)];
        (e.place != NONE).then_some(&e.key)
    }

    /// Make the front hold the queue's minimum (unless the queue is empty).
    #[inline]
    fn fill_front(&mut self) {
        if self.front.is_empty() {
            self.advance();
        }
    }

    fn advance(&mut self) {
        let span = self.ring.len() as i64;
        while self.front.is_empty() {
            if self.in_ring == 0 {
                if self.overflow.is_empty() {
                    return;
                }
                self.retune();
                continue;
            }
            self.cur += 1;
            // Bucket cur + B − 1 has just entered the ring: bring in its entries.
            while let Some(top) = self.overflow.first() {
                if self.place_of(&top.0) == OVERFLOW {
                    break;
                }
                let (t, slot) =
                    ranked::remove_at(&mut self.overflow, &mut self.slots, self.layout, 0);
                self.insert(slot as usize, t);
            }
            let r = (self.cur & (span - 1)) as usize;
            if !self.ring[r].is_empty() {
                let mut bucket = std::mem::take(&mut self.ring[r]);
                self.in_ring -= bucket.len();
                for e in bucket.drain(..) {
                    self.slots[self.layout.of(e.1 as usize)].place = FRONT;
                    ranked::push(&mut self.front, &mut self.slots, self.layout, e);
                }
                // Keep the bucket's allocation for its next use.
                self.ring[r] = bucket;
            }
        }
    }

    /// Choose w and the origin from the keys present (all in the overflow heap) and place them
    /// again: w is twice the mean gap between the keys below their 90th percentile.
    fn retune(&mut self) {
        debug_assert!(self.front.is_empty() && self.in_ring == 0);
        let entries = std::mem::take(&mut self.overflow);
        let mut times: Vec<f64> = entries.iter().map(|e| e.0.to_f64()).collect();
        let k = (times.len() * 9 / 10).min(times.len() - 1);
        let (_, &mut q, _) = times.select_nth_unstable_by(k, f64::total_cmp);
        let lo = entries[0].0.to_f64(); // the heap's minimum
        let width = 2.0 * (q - lo) / (k.max(1) as f64);
        self.inv_width = if width > 0.0 && width.is_finite() {
            1.0 / width
        } else {
            0.0
        };
        self.origin = lo;
        self.cur = 0;
        self.tuned = true;
        for (t, slot) in entries {
            self.insert(slot as usize, t);
        }
    }

    #[inline]
    pub(crate) fn peek(&mut self) -> Option<(S, usize)> {
        self.fill_front();
        self.front.first().map(|(t, s)| (t.clone(), *s as usize))
    }

    #[inline]
    pub(crate) fn pop(&mut self) -> Option<(S, usize)> {
        self.fill_front();
        if self.front.is_empty() {
            return None;
        }
        let (t, slot) = ranked::remove_at(&mut self.front, &mut self.slots, self.layout, 0);
        self.slots[self.layout.of(slot as usize)].place = NONE;
        Some((t, slot as usize))
    }
}

/// The engine's event queue.
#[derive(Debug, Clone)]
pub(crate) enum EventQueue<S> {
    /// At most 64 slots in each part.
    Split(Split<S>),
    /// Any number of slots.
    Heap(Heap<S>),
    /// Many agents, f64 times.
    Calendar(Calendar<S>),
}

impl<S: Scalar> EventQueue<S> {
    /// `slots` slots of which `hot` (a range) are rescheduled most often.
    pub(crate) fn new(slots: usize, hot: std::ops::Range<usize>) -> Self {
        let h = hot.end - hot.start;
        if h <= 64 && slots - h <= 64 {
            Self::Split(Split {
                hot: Scan::new(h),
                cold: Scan::new(slots - h),
                lo: hot.start,
                hi: hot.end,
            })
        } else if !S::EXACT && h >= CALENDAR_MIN_HOT {
            Self::Calendar(Calendar::new(slots, h))
        } else {
            Self::Heap(Heap::new(slots))
        }
    }

    /// Schedule (or reschedule) `slot` at `t`.
    #[inline]
    pub(crate) fn set(&mut self, slot: usize, t: S) {
        match self {
            Self::Split(q) => {
                let (part, local) = q.place(slot);
                part.set(local, t)
            }
            Self::Heap(q) => q.set(slot, t),
            Self::Calendar(q) => q.set(slot, t),
        }
    }

    /// Cancel `slot` if scheduled.
    #[inline]
    pub(crate) fn remove(&mut self, slot: usize) {
        match self {
            Self::Split(q) => {
                let (part, local) = q.place(slot);
                part.remove(local)
            }
            Self::Heap(q) => q.remove(slot),
            Self::Calendar(q) => q.remove(slot),
        }
    }

    /// The time `slot` is scheduled at, if it is.
    #[inline]
    pub(crate) fn key(&self, slot: usize) -> Option<&S> {
        match self {
            Self::Split(q) => q.key(slot),
            Self::Heap(q) => q.key(slot),
            Self::Calendar(q) => q.key(slot),
        }
    }

    /// The earliest (time, slot).
    #[inline]
    pub(crate) fn peek(&mut self) -> Option<(S, usize)> {
        match self {
            Self::Split(q) => q.find_min().map(|(hot, m)| {
                let t = if hot { &q.hot.keys[m] } else { &q.cold.keys[m] };
                (t.clone(), q.global(hot, m))
            }),
            Self::Heap(q) => q.peek().map(|(t, s)| (t.clone(), s)),
            Self::Calendar(q) => q.peek(),
        }
    }

    /// Remove and return the earliest slot.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<(S, usize)> {
        match self {
            Self::Split(q) => {
                let (hot, m) = q.find_min()?;
                let part = if hot { &mut q.hot } else { &mut q.cold };
                let t = part.keys[m].clone();
                part.remove(m);
                Some((t, q.global(hot, m)))
            }
            Self::Heap(q) => q.pop(),
            Self::Calendar(q) => q.pop(),
        }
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
            EventQueue::<f64>::Calendar(Calendar::new(8, 3)),
        ] {
            check(&mut q);
        }
    }

    /// The calendar and the heap agree on every answer over long random runs: event-driven
    /// (new keys at or after the last popped time, as the engine makes them), arbitrary keys,
    /// many ties, far-future keys, cancellations and re-keying of present slots.
    #[test]
    fn calendar_matches_the_heap_exactly() {
        use rand_chacha::rand_core::{RngCore, SeedableRng};
        for (seed, ties, event_driven) in [
            (1u64, false, true),
            (2, true, true),
            (3, false, false),
            (4, true, false),
        ] {
            let slots = 5 * 2000;
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
            let mut unif = move || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
            let mut cal = EventQueue::<f64>::new(slots, 6000..8000);
            assert!(matches!(cal, EventQueue::Calendar(_)));
            let mut heap = EventQueue::<f64>::Heap(Heap::new(slots));
            let mut now = 0.0;
            for step in 0..200_000 {
                let slot = (unif() * slots as f64) as usize;
                let r = unif();
                let mut t = if event_driven {
                    now + if r < 0.01 {
                        1e3 * unif()
                    } else {
                        2e-3 * unif()
                    }
                } else {
                    1e2 * unif()
                };
                if ties {
                    t = (t * 2048.0).floor() / 2048.0;
                }
                match (step % 7, unif()) {
                    (0, _) => {
                        cal.remove(slot);
                        heap.remove(slot);
                    }
                    (1 | 2, _) => {
                        let (a, b) = (cal.pop(), heap.pop());
                        assert_eq!(a, b, "seed {seed}, step {step}");
                        if let Some((t, _)) = a {
                            now = t;
                        }
                    }
                    (_, u) if u < 0.3 => {
                        // Reschedule the head (the engine's attempt path).
                        if let Some((_, s)) = heap.peek() {
                            cal.set(s, t);
                            heap.set(s, t);
                        }
                    }
                    _ => {
                        cal.set(slot, t);
                        heap.set(slot, t);
                    }
                }
                assert_eq!(cal.key(slot), heap.key(slot), "seed {seed}, step {step}");
                assert_eq!(cal.peek(), heap.peek(), "seed {seed}, step {step}");
            }
            while let Some(b) = heap.pop() {
                assert_eq!(cal.pop(), Some(b));
            }
            assert_eq!(cal.pop(), None);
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
