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

/// The engine's event queue.
#[derive(Debug, Clone)]
pub(crate) enum EventQueue<S> {
    /// At most 64 slots in each part.
    Split(Split<S>),
    /// Any number of slots.
    Heap(Heap<S>),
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
        }
    }

    /// The time `slot` is scheduled at, if it is.
    #[inline]
    pub(crate) fn key(&self, slot: usize) -> Option<&S> {
        match self {
            Self::Split(q) => q.key(slot),
            Self::Heap(q) => q.key(slot),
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
        ] {
            check(&mut q);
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
