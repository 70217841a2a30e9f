//! An indexed binary heap of events: one slot per (kind, agent), so rescheduling an event
//! (a new crossing time, a cancelled hold expiry) is a key update, not a stale entry. Slots are
//! numbered kind · n + agent, so comparing (time, slot) orders same-time events by kind, then
//! agent: the engine's deterministic tie-break.
use super::Scalar;

const NONE: u32 = u32::MAX;

#[derive(Debug, Clone)]
pub(crate) struct EventQueue<S> {
    /// (time, slot), a binary min-heap; keys inline so that sifting touches contiguous memory.
    heap: Vec<(S, u32)>,
    pos: Vec<u32>,
}

#[inline]
fn less<S: Scalar>(a: &(S, u32), b: &(S, u32)) -> bool {
    // Times are never NaN, so the partial order is total here.
    a.0 < b.0 || (a.1 < b.1 && a.0 == b.0)
}

impl<S: Scalar> EventQueue<S> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orders_by_time_then_slot_and_updates_keys() {
        let mut q = EventQueue::<f64>::new(8);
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
