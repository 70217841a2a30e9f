//! The event queue: one slot per (kind, agent), so rescheduling an event (a new crossing time, a
//! cancelled hold expiry) is a key update, not a stale entry. Slots are numbered kind · n + agent,
//! so comparing (time, slot) orders same-time events by kind, then agent: the engine's
//! deterministic tie-break. Up to 64 slots (small systems such as the paper's 6 agents) the
//! queue is a flat array scanned for its minimum, which beats a heap at that size; beyond, an
//! indexed binary heap (O(log n) per operation).
use super::Scalar;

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
        self.keys[slot] = t;
        self.present |= 1 << slot;
        match self.min {
            Some(m) if m == slot => self.min = None,
            Some(m) => {
                let (k, km) = (&self.keys[slot], &self.keys[m]);
                if k < km || (k == km && slot < m) {
                    self.min = Some(slot);
                }
            }
            None => {}
        }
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
            for (s, k) in self.keys.iter().enumerate().skip(1) {
                if *k < self.keys[best] {
                    best = s;
                }
            }
            self.min = Some(best);
        }
        self.min
    }
}

/// The engine's event queue.
#[derive(Debug, Clone)]
pub(crate) enum EventQueue<S> {
    /// At most 64 slots.
    Scan(Scan<S>),
    /// Any number of slots.
    Heap(Heap<S>),
}

impl<S: Scalar> EventQueue<S> {
    pub(crate) fn new(slots: usize) -> Self {
        if slots <= 64 {
            Self::Scan(Scan::new(slots))
        } else {
            Self::Heap(Heap::new(slots))
        }
    }

    /// Schedule (or reschedule) `slot` at `t`.
    #[inline]
    pub(crate) fn set(&mut self, slot: usize, t: S) {
        match self {
            Self::Scan(q) => q.set(slot, t),
            Self::Heap(q) => q.set(slot, t),
        }
    }

    /// Cancel `slot` if scheduled.
    #[inline]
    pub(crate) fn remove(&mut self, slot: usize) {
        match self {
            Self::Scan(q) => q.remove(slot),
            Self::Heap(q) => q.remove(slot),
        }
    }

    /// The time `slot` is scheduled at, if it is.
    #[inline]
    pub(crate) fn key(&self, slot: usize) -> Option<&S> {
        match self {
            Self::Scan(q) => q.key(slot),
            Self::Heap(q) => q.key(slot),
        }
    }

    /// The earliest (time, slot).
    #[inline]
    pub(crate) fn peek(&mut self) -> Option<(S, usize)> {
        match self {
            Self::Scan(q) => q.find_min().map(|m| (q.keys[m].clone(), m)),
            Self::Heap(q) => q.peek().map(|(t, s)| (t.clone(), s)),
        }
    }

    /// Remove and return the earliest slot.
    #[inline]
    pub(crate) fn pop(&mut self) -> Option<(S, usize)> {
        match self {
            Self::Scan(q) => {
                let m = q.find_min()?;
                let t = q.keys[m].clone();
                q.remove(m);
                Some((t, m))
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
            EventQueue::<f64>::Scan(Scan::new(8)),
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
