//! The analysis windows of subsec:Consensus-Under-Deterministic: agent i's attempts grouped by
//! γⁱ into Δ̂ⁱ-windows, with φ̂ and the attacker's budget at each window start.
//!
//! ```text
//! γⁱ = min{k ∈ ℕ : kΔⁱ > κ/(1 − ρ)} = ⌊Δ̲/Δⁱ⌋ + 1      (eq:gamma-def)
//! Δ̂ⁱ = γⁱΔⁱ                                            (eq:Delta-hat-def)
//! φ̂ₖⁱ = 0 iff φ_{kγ}ⁱ = … = φ_{(k+1)γ−1}ⁱ = 0             (eq:phi_hat_def)
//! ```

/// A compact bit vector.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Bits {
    words: Vec<u64>,
    len: usize,
}

impl Bits {
    /// Append a bit.
    pub fn push(&mut self, b: bool) {
        if self.len.is_multiple_of(64) {
            self.words.push(0);
        }
        if b {
            *self.words.last_mut().expect("word") |= 1 << (self.len % 64);
        }
        self.len += 1;
    }

    /// Bit k.
    ///
    /// # Panics
    /// If k ≥ len.
    pub fn get(&self, k: usize) -> bool {
        assert!(k < self.len, "bit {k} of {}", self.len);
        self.words[k / 64] >> (k % 64) & 1 == 1
    }

    /// Number of bits.
    pub fn len(&self) -> usize {
        self.len
    }

    /// Whether there are no bits.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// Number of ones.
    pub fn count_ones(&self) -> usize {
        self.words.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// The bits in order.
    pub fn iter(&self) -> impl Iterator<Item = bool> + '_ {
        (0..self.len).map(|k| self.get(k))
    }

    fn truncate(&mut self, len: usize) {
        if len < self.len {
            self.len = len;
            self.words.truncate(len.div_ceil(64));
            if !len.is_multiple_of(64) {
                if let Some(w) = self.words.last_mut() {
                    *w &= (1u64 << (len % 64)) - 1;
                }
            }
        }
    }
}

/// φ̂ⁱ per completed window and b at each window start, per agent.
#[derive(Debug, Clone)]
pub struct Windows<S> {
    /// γⁱ.
    pub gamma: Vec<u64>,
    /// φ̂ₖⁱ for the completed windows k = 0, 1, ….
    pub phi_hat: Vec<Bits>,
    /// φ of the last attempt of each window, φ_{(k+1)γ−1}ⁱ (the event of eq:last-prob in the
    /// appendix proof of Lemma 2).
    pub last_phi: Vec<Bits>,
    /// b(kΔ̂ⁱ) for the same windows.
    pub budgets: Vec<Vec<S>>,
}

impl<S> Windows<S> {
    /// Empty windows for the given γⁱ.
    pub fn new(gamma: Vec<u64>) -> Self {
        let n = gamma.len();
        Self {
            gamma,
            phi_hat: vec![Bits::default(); n],
            last_phi: vec![Bits::default(); n],
            budgets: (0..n).map(|_| Vec::new()).collect(),
        }
    }

    pub(crate) fn push_bit(&mut self, i: usize, b: bool, last: bool) {
        self.phi_hat[i].push(b);
        self.last_phi[i].push(last);
    }

    pub(crate) fn push_budget(&mut self, i: usize, b: S) {
        self.budgets[i].push(b);
    }

    /// Keep only windows that are complete and have a budget.
    pub(crate) fn truncate_to_complete(&mut self) {
        for i in 0..self.gamma.len() {
            let k = self.phi_hat[i].len().min(self.budgets[i].len());
            self.phi_hat[i].truncate(k);
            self.last_phi[i].truncate(k);
            self.budgets[i].truncate(k);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bits() {
        let mut b = Bits::default();
        for k in 0..130 {
            b.push(k % 3 == 0);
        }
        assert_eq!(b.len(), 130);
        assert!(b.get(129));
        assert!(!b.get(128));
        assert_eq!(b.count_ones(), 44);
        b.truncate(65);
        assert_eq!(b.len(), 65);
        assert_eq!(b.count_ones(), 22);
    }
}
