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

    /// The bits in order as maximal runs of equal bits: `f(bit, length)` for each run, read a
    /// word at a time (`trailing_ones`/`trailing_zeros`), so a run costs O(1 + length/64).
    pub fn for_each_run(&self, mut f: impl FnMut(bool, u64)) {
        let mut run: Option<(bool, u64)> = None;
        for (wi, &word) in self.words.iter().enumerate() {
            // The word's valid bits (the last word's are fewer when len is not a multiple of 64).
            let valid = (self.len - wi * 64).min(64) as u32;
            let mut pos = 0u32;
            while pos < valid {
                let rest = word >> pos;
                let bit = rest & 1 == 1;
                let same = if bit {
                    rest.trailing_ones()
                } else {
                    rest.trailing_zeros()
                }
                .min(valid - pos);
                run = match run {
                    Some((b, len)) if b == bit => Some((b, len + u64::from(same))),
                    Some((b, len)) => {
                        f(b, len);
                        Some((bit, u64::from(same)))
                    }
                    None => Some((bit, u64::from(same))),
                };
                pos += same;
            }
        }
        if let Some((b, len)) = run {
            f(b, len);
        }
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

    /// The runs read a word at a time are the maximal runs of the bits read one by one: for
    /// lengths around the word boundaries, with runs of every length from 1 to 200 (so some
    /// span several words, some end on a boundary, some at the end).
    #[test]
    fn runs_are_the_maximal_runs_of_the_bits() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for len in (0..=200).chain([255, 256, 257, 511, 512, 513, 1000]) {
            for pattern in 0..6 {
                let mut bits = Bits::default();
                let mut b = pattern % 2 == 0;
                while bits.len() < len {
                    state ^= state << 13;
                    state ^= state >> 7;
                    state ^= state << 17;
                    // Runs of length 1..=200, skewed short or long by the pattern.
                    let run = match pattern / 2 {
                        0 => 1 + state % 3,
                        1 => 1 + state % 70,
                        _ => 1 + state % 200,
                    };
                    for _ in 0..run.min((len - bits.len()) as u64) {
                        bits.push(b);
                    }
                    b = !b;
                }
                let mut want: Vec<(bool, u64)> = Vec::new();
                for x in bits.iter() {
                    match want.last_mut() {
                        Some((y, n)) if *y == x => *n += 1,
                        _ => want.push((x, 1)),
                    }
                }
                let mut got = Vec::new();
                bits.for_each_run(|x, n| got.push((x, n)));
                assert_eq!(got, want, "length {len}, pattern {pattern}");
            }
        }
        // A planted fault is seen: a bit flipped in the middle of a long run splits it.
        let mut bits = Bits::default();
        for k in 0..300 {
            bits.push(k != 150);
        }
        let mut got = Vec::new();
        bits.for_each_run(|x, n| got.push((x, n)));
        assert_eq!(got, vec![(true, 150), (false, 1), (true, 149)]);
    }
}
