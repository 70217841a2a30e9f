//! A per-agent list of a scenario (xⁱ(0), Δⁱ, Tⁱ) in its short form: the values a `--graph`
//! lays over the N agents cyclically, kept once instead of N times.
//!
//! ```text
//! entry i (0-based, i < n) = values[i mod m],   1 ≤ m = values.len() ≤ n  (or m = n = 0)
//! ```
//! A scenario file gives m = n (one value per agent, or one value repeated by the reader); a
//! scenario on another graph (`Scenario::with_graph`) keeps the file's m values for its N
//! agents. At 10⁶ agents the three lists took 192 MB of `BigRational`s (64 bytes each, before
//! their digits); now they take what the file wrote. Every reader sees the n entries
//! ([`PerAgent::iter`], indexing), so no output depends on the form.
use num_rational::BigRational;

/// The n entries `values[i mod values.len()]`, i < n (see the module doc).
#[derive(Debug, Clone)]
pub struct PerAgent {
    values: Vec<BigRational>,
    n: usize,
}

impl PerAgent {
    /// The list of one value per agent, as given (n = `values.len()`).
    pub fn new(values: Vec<BigRational>) -> Self {
        let n = values.len();
        Self { values, n }
    }

    /// The same entries laid over `n` agents cyclically: entry i is `self[i mod self.len()]`
    /// (`Scenario::with_graph`'s rule), keeping the short form when it allows. An empty list
    /// stays empty (it has no entry to repeat; the scenario's check of the lengths refuses it).
    pub fn cycled(&self, n: usize) -> Self {
        let m = self.values.len();
        if n <= m || m == 0 {
            let n = n.min(m);
            // Entries 0..n are the first n values (n ≤ m ≤ self.n).
            return Self {
                values: self.values[..n].to_vec(),
                n,
            };
        }
        // self[i mod self.n] = values[(i mod self.n) mod m] = values[i mod m] when m divides
        // self.n; otherwise the n₀ = self.n entries are the period.
        let values = if self.n.is_multiple_of(m) {
            self.values.clone()
        } else {
            self.iter().cloned().collect()
        };
        Self { values, n }
    }

    /// n, the number of entries.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether there is no entry.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    /// Entry `i`, if i < n.
    pub fn get(&self, i: usize) -> Option<&BigRational> {
        (i < self.n).then(|| &self.values[i % self.values.len()])
    }

    /// The n entries in agent order.
    pub fn iter(&self) -> impl ExactSizeIterator<Item = &BigRational> + Clone + '_ {
        self.lay(&self.values)
    }

    /// The stored values, in order (entry i is `values()[i mod values().len()]`; a file's list
    /// may repeat a value): they are entries 0..m and every entry is one of them, so a property
    /// of every entry is a property of these, and the first of them to fail a test of values
    /// is the first entry to fail it, at the same index.
    pub fn values(&self) -> &[BigRational] {
        &self.values
    }

    /// The n entries as a vector.
    pub fn to_vec(&self) -> Vec<BigRational> {
        self.iter().cloned().collect()
    }

    /// The entries mapped by `f`, laid out in full: f is computed once per stored value (then
    /// copied), so the result is the same as mapping every entry with a pure `f`.
    pub fn map_full<T: Clone>(&self, f: impl FnMut(&BigRational) -> T) -> Vec<T> {
        let short: Vec<T> = self.values.iter().map(f).collect();
        self.lay(&short).cloned().collect()
    }

    /// `per_value` (one item per stored value, in order) laid over the n entries as the values
    /// are: entry i's item is `per_value[i mod m]`.
    ///
    /// # Panics
    /// When `per_value` does not have one item per stored value.
    pub fn lay<'a, T>(
        &self,
        per_value: &'a [T],
    ) -> impl ExactSizeIterator<Item = &'a T> + Clone + 'a {
        assert_eq!(
            per_value.len(),
            self.values.len(),
            "one item per stored value"
        );
        let m = per_value.len().max(1);
        (0..self.n).map(move |i| &per_value[i % m])
    }
}

impl From<Vec<BigRational>> for PerAgent {
    fn from(values: Vec<BigRational>) -> Self {
        Self::new(values)
    }
}

impl std::ops::Index<usize> for PerAgent {
    type Output = BigRational;

    /// Entry `i`.
    ///
    /// # Panics
    /// When i ≥ n, as a slice does.
    fn index(&self, i: usize) -> &BigRational {
        match self.get(i) {
            Some(v) => v,
            None => panic!("agent index {i} out of range for {} agents", self.n),
        }
    }
}

/// Equal when the entries are (whatever the stored form).
impl PartialEq for PerAgent {
    fn eq(&self, other: &Self) -> bool {
        self.n == other.n && self.iter().eq(other.iter())
    }
}

impl PartialEq<[BigRational]> for PerAgent {
    fn eq(&self, other: &[BigRational]) -> bool {
        self.n == other.len() && self.iter().eq(other.iter())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(k: i64) -> BigRational {
        BigRational::from_integer(k.into())
    }

    fn full(list: &PerAgent) -> Vec<i64> {
        list.iter()
            .map(|v| v.to_integer().try_into().unwrap())
            .collect()
    }

    /// Cycling is `i mod n₀` of the full list, whatever the stored form, against the
    /// definition computed on the full lists.
    #[test]
    fn cycled_is_index_mod_length() {
        for n0 in 1..7usize {
            let base: Vec<i64> = (0..n0 as i64).map(|k| 10 + k * k).collect();
            let l = PerAgent::new(base.iter().map(|&k| r(k)).collect());
            for n1 in 0..15usize {
                let c = l.cycled(n1);
                let want: Vec<i64> = (0..n1).map(|i| base[i % n0]).collect();
                assert_eq!(full(&c), want, "n0 = {n0}, n1 = {n1}");
                assert!(c.values().len() <= n1.max(1));
                for n2 in 0..15usize {
                    let cc = c.cycled(n2);
                    if n1 == 0 {
                        continue;
                    }
                    let want2: Vec<i64> = (0..n2).map(|i| want[i % n1]).collect();
                    assert_eq!(full(&cc), want2, "n0 = {n0}, n1 = {n1}, n2 = {n2}");
                    assert_eq!(cc.to_vec().len(), n2);
                    for (i, w) in want2.iter().enumerate() {
                        assert_eq!(cc[i], r(*w));
                        assert_eq!(cc.get(i), Some(&r(*w)));
                    }
                    assert_eq!(cc.get(n2), None);
                    let names: Vec<String> = cc.values().iter().map(|v| v.to_string()).collect();
                    let laid: Vec<&String> = cc.lay(&names).collect();
                    let want_names: Vec<String> = want2.iter().map(|k| k.to_string()).collect();
                    assert_eq!(laid, want_names.iter().collect::<Vec<_>>());
                    let doubled = cc.map_full(|v| v * r(2));
                    let want_doubled: Vec<BigRational> = want2.iter().map(|&k| r(2 * k)).collect();
                    assert_eq!(doubled, want_doubled);
                }
            }
        }
    }

    /// Equality is of the entries: a short form equals its full form, and a different entry
    /// (or length) makes them differ.
    #[test]
    fn equality_is_of_the_entries() {
        let short = PerAgent::new(vec![r(1), r(2)]).cycled(6);
        assert_eq!(short.values().len(), 2);
        let long = PerAgent::new(short.to_vec());
        assert_eq!(long.values().len(), 6);
        assert_eq!(short, long);
        assert!(short == *long.to_vec().as_slice());
        let mut other = long.to_vec();
        other[5] = r(3);
        assert_ne!(short, PerAgent::new(other.clone()));
        assert!(short != *other.as_slice());
        assert_ne!(short, PerAgent::new(vec![r(1), r(2)]).cycled(5));
    }

    /// An empty list stays empty (the scenario's length check then refuses it: no panic).
    #[test]
    fn an_empty_list_stays_empty() {
        let e = PerAgent::new(Vec::new()).cycled(4);
        assert!(e.is_empty());
        assert_eq!(e.get(0), None);
        assert_eq!(e.iter().count(), 0);
        assert!(e.map_full(|v| v.clone()).is_empty());
    }

    #[test]
    #[should_panic(expected = "out of range")]
    fn indexing_past_the_end_panics() {
        let _ = &PerAgent::new(vec![r(1)]).cycled(3)[3];
    }
}
