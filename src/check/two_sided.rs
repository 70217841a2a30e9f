//! A certified two-sided exact binomial test of a claimed *value* p₀ (not a bound): the
//! `worst_case_exact` row, which says the optimal attacker's windows succeed with probability
//! exactly V_m (proofs/worst-case.md).
//!
//! ```text
//! H₀: P[success] = p₀,   data: k successes in n trials
//! p-value = min(1, 2·min(P[Bin(n, p₀) ≤ k], P[Bin(n, p₀) ≥ k]))        (doubled smaller tail)
//! P[Bin(n, p₀) ≥ k] = P[Bin(n, 1 − p₀) ≤ n − k]
//! ```
//!
//! Doubling the smaller tail is a valid (conservative) two-sided test: under H₀ the event
//! {2·min tails ≤ a} is the union of {lower ≤ a/2} and {upper ≤ a/2}, each of probability
//! ≤ a/2. Both tails are certified enclosures (`stats::lower_tail_pvalue`, summed with rigorous
//! error bounds), and the f64 handed to Holm is their certified upper end times 2 (exact in
//! binary), so rounding can never manufacture a refutation.
use crate::bounds::Certified;
use crate::exact::binomial::{tail_exact, TailKind};
use crate::stats::{lower_tail_pvalue, PValue};
use num_rational::BigRational;
use num_traits::One;

/// The two tails of a two-sided exact binomial test.
#[derive(Debug, Clone)]
pub struct TwoSided {
    lower: PValue,
    upper: PValue,
}

impl TwoSided {
    /// P[Bin(n, p₀) ≤ k], certified.
    pub fn lower(&self) -> &PValue {
        &self.lower
    }
    /// P[Bin(n, p₀) ≥ k], certified.
    pub fn upper(&self) -> &PValue {
        &self.upper
    }
    /// The smaller tail (the one the p-value doubles).
    pub fn smaller(&self) -> &PValue {
        if self.upper.hi_up() < self.lower.hi_up() {
            &self.upper
        } else {
            &self.lower
        }
    }
    /// An f64 certainly ≥ the two-sided p-value min(1, 2·min(tails)).
    pub fn hi_up(&self) -> f64 {
        (2.0 * self.lower.hi_up().min(self.upper.hi_up())).min(1.0)
    }
    /// Whether the two-sided p-value is certainly ≤ `level`.
    pub fn certainly_at_most(&self, level: f64) -> bool {
        self.hi_up() <= level
    }
}

/// The two-sided test of P[success] = p₀ (exact p₀ ∈ [0, 1]) on k successes in n trials.
pub fn two_sided(p0: &BigRational, k: u64, n: u64) -> TwoSided {
    let k = k.min(n);
    let lower = lower_tail_pvalue(&Certified::exact(p0.clone()), k, n);
    let upper = lower_tail_pvalue(&Certified::exact(BigRational::one() - p0), n - k, n);
    TwoSided { lower, upper }
}

/// The two-sided p-value min(1, 2·min(P[X ≤ k], P[X ≥ k])) in exact rationals (for small n and
/// 0 < p₀ < 1: the cost grows with n·k digits), a reference for [`two_sided`].
pub fn two_sided_exact(p0: &BigRational, k: u64, n: u64) -> BigRational {
    let one = BigRational::one();
    let k = k.min(n);
    let upper = tail_exact(TailKind::Binomial, p0, n, k);
    let lower = if k == n {
        one.clone()
    } else {
        &one - tail_exact(TailKind::Binomial, p0, n, k + 1)
    };
    let two = BigRational::from_integer(2.into());
    (two * lower.min(upper)).min(one)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    /// Bin(10, 1/2): P[X ≥ 9] = (10 + 1)/1024, P[X ≤ 1] = 11/1024; two-sided 22/1024 each.
    #[test]
    fn by_hand() {
        for k in [1, 9] {
            let t = two_sided(&r(1, 2), k, 10);
            let exact = two_sided_exact(&r(1, 2), k, 10);
            assert_eq!(exact, r(22, 1024));
            assert!(t.smaller().enclosure().contains_rational(&r(11, 1024)));
            assert!(t.hi_up() >= 22.0 / 1024.0);
            assert!(t.certainly_at_most(0.0216) && !t.certainly_at_most(0.021));
        }
        // The median is never significant.
        assert_eq!(two_sided_exact(&r(1, 2), 5, 10), r(1, 1));
        assert!(!two_sided(&r(1, 2), 5, 10).certainly_at_most(0.5));
    }

    /// The certified p-value encloses the exact one (both tails), on a grid.
    #[test]
    fn certified_upper_end_is_above_the_exact_value() {
        for (p, n) in [(r(1, 7), 30u64), (r(45, 4096), 120), (r(9, 10), 25)] {
            for k in (0..=n).filter(|k| k % 3 == 0 || *k < 6 || *k + 3 > n) {
                let e = two_sided_exact(&p, k, n);
                let hi = BigRational::from_float(two_sided(&p, k, n).hi_up()).unwrap();
                assert!(hi >= e, "p = {p}, k = {k}, n = {n}");
            }
        }
    }

    /// Fires on a planted wrong value, quiet on the right one: 110 hits in 10⁴ trials is what
    /// p₀ = 110/10⁴ predicts (p ≥ 1/2 … ≈ 1), while p₀ = 1/2·110/10⁴ (mean 55, sd ≈ 7.4) is
    /// 7.4 sd away.
    #[test]
    fn fires_on_a_wrong_value() {
        let right = r(110, 10_000);
        assert!(!two_sided(&right, 110, 10_000).certainly_at_most(0.5));
        assert!(two_sided(&(right.clone() / r(2, 1)), 110, 10_000).certainly_at_most(1e-9));
        assert!(two_sided(&(right * r(2, 1)), 110, 10_000).certainly_at_most(1e-9));
        // Degenerate values: p₀ = 1 is refuted by one failure, p₀ = 0 by one success.
        assert!(two_sided(&r(1, 1), 9, 10).certainly_at_most(1e-300));
        assert!(two_sided(&r(0, 1), 1, 10).certainly_at_most(1e-300));
        assert!(!two_sided(&r(1, 1), 10, 10).certainly_at_most(0.5));
    }
}
