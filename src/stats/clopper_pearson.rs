//! Exact (Clopper–Pearson) confidence intervals for a binomial proportion.
//!
//! ```text
//! lower = B⁻¹(α/2; k, n − k + 1)      (0 when k = 0)
//! upper = B⁻¹(1 − α/2; k + 1, n − k)  (1 when k = n)
//! k = 0:  upper = 1 − (α/2)^(1/n);    k = n:  lower = (α/2)^(1/n)
//! ```
//!
//! Beta quantiles come from `statrs`; each end is then polished by bisection on the defining
//! identity P[Bin(n, upper) ≤ k] = α/2 (resp. P[Bin(n, lower) ≥ k] = α/2) evaluated with the
//! regularised incomplete beta function, so the returned ends are accurate to ~1e-12 relative.
//! These intervals are for display (the `interval` of exact_binomial rows); the decision
//! itself uses the certified p-values of [`super::binomial_test`].

use statrs::distribution::{Beta, ContinuousCDF};
use statrs::function::beta::beta_reg;

/// A two-sided confidence interval [lo, hi] for a proportion (approximate f64 ends).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ConfidenceInterval {
    /// Lower end.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Two-sided level α (the interval has coverage ≥ 1 − α).
    pub alpha: f64,
}

/// P[Bin(n, p) ≤ k] = I_{1−p}(n − k, k + 1) for k < n.
pub fn binomial_cdf(n: u64, k: u64, p: f64) -> f64 {
    if k >= n {
        return 1.0;
    }
    if p <= 0.0 {
        return 1.0;
    }
    if p >= 1.0 {
        return 0.0;
    }
    beta_reg((n - k) as f64, (k + 1) as f64, 1.0 - p)
}

fn bisect(mut lo: f64, mut hi: f64, f: impl Fn(f64) -> f64) -> f64 {
    // f increasing in p, find the root of f(p) = 0.
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mid <= lo || mid >= hi {
            break;
        }
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The exact two-sided Clopper–Pearson interval for `k` successes in `n` trials at level α.
///
/// # Example
/// ```
/// use jamcheck::stats::clopper_pearson;
/// let ci = clopper_pearson(0, 10, 0.05);
/// assert_eq!(ci.lo, 0.0);
/// assert!((ci.hi - (1.0 - 0.025f64.powf(0.1))).abs() < 1e-12);
/// ```
///
/// # Panics
/// If `k > n` or α ∉ (0, 1).
pub fn clopper_pearson(k: u64, n: u64, alpha: f64) -> ConfidenceInterval {
    assert!(k <= n, "k ≤ n");
    assert!(alpha > 0.0 && alpha < 1.0, "α ∈ (0, 1)");
    if n == 0 {
        return ConfidenceInterval {
            lo: 0.0,
            hi: 1.0,
            alpha,
        };
    }
    let half = alpha / 2.0;
    let nf = n as f64;
    let lo = if k == 0 {
        0.0
    } else if k == n {
        half.powf(1.0 / nf)
    } else {
        let guess = Beta::new(k as f64, (n - k + 1) as f64)
            .map(|b| b.inverse_cdf(half))
            .unwrap_or(0.5);
        // P[Bin(n, p) ≥ k] = 1 − cdf(k − 1) increases in p; solve = α/2.
        let g = |p: f64| (1.0 - binomial_cdf(n, k - 1, p)) - half;
        polish(guess, g)
    };
    let hi = if k == n {
        1.0
    } else if k == 0 {
        -(half.ln() / nf).exp_m1()
    } else {
        let guess = Beta::new((k + 1) as f64, (n - k) as f64)
            .map(|b| b.inverse_cdf(1.0 - half))
            .unwrap_or(0.5);
        // P[Bin(n, p) ≤ k] decreases in p; solve = α/2.
        let g = |p: f64| half - binomial_cdf(n, k, p);
        polish(guess, g)
    };
    ConfidenceInterval { lo, hi, alpha }
}

fn polish(guess: f64, g: impl Fn(f64) -> f64) -> f64 {
    let guess = if guess.is_finite() {
        guess.clamp(0.0, 1.0)
    } else {
        0.5
    };
    // Bracket around the guess, then bisect.
    let mut lo = (guess * (1.0 - 1e-6)).max(0.0);
    let mut hi = (guess * (1.0 + 1e-6)).min(1.0);
    if g(lo) > 0.0 {
        lo = 0.0;
    }
    if g(hi) < 0.0 {
        hi = 1.0;
    }
    bisect(lo, hi, g)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The edges k = 0 and k = n, checked against the *definition* of the interval in exact
    /// rational arithmetic rather than the closed form the implementation uses: the upper end u
    /// for k = 0 is the p where P[Bin(n, p) = 0] = (1 − p)^n crosses α/2, so (1 − p)^n is > α/2
    /// just below u and < α/2 just above (p = u(1 ∓ 10⁻⁹), powers computed exactly); likewise
    /// pⁿ for the lower end at k = n.
    #[test]
    fn closed_forms_at_the_edges() {
        use num_rational::BigRational;
        let q = |x: f64| BigRational::from_float(x).unwrap();
        let half = q(0.001) / BigRational::from_integer(2.into());
        let one = BigRational::from_integer(1.into());
        for n in [1u64, 2, 10, 300] {
            let ci = clopper_pearson(0, n, 0.001);
            assert_eq!(ci.lo, 0.0);
            let below = num_traits::pow(&one - q(ci.hi * (1.0 - 1e-9)), n as usize);
            let above = num_traits::pow(&one - q(ci.hi * (1.0 + 1e-9)), n as usize);
            assert!(below > half && above < half, "{n}");
            let ci = clopper_pearson(n, n, 0.001);
            assert_eq!(ci.hi, 1.0);
            let below = num_traits::pow(q(ci.lo * (1.0 - 1e-9)), n as usize);
            let above = num_traits::pow(q(ci.lo * (1.0 + 1e-9)), n as usize);
            assert!(below < half && above > half, "{n}");
        }
    }

    /// `statrs`'s regularised incomplete beta (behind [`binomial_cdf`]) against the exact sum
    /// Σ_{j≤k} C(n, j) pʲ(1 − p)^(n−j) in rationals, for p exactly representable in f64.
    #[test]
    fn statrs_binomial_cdf_matches_exact_sum() {
        use num_rational::BigRational;
        use num_traits::ToPrimitive;
        for (n, k, p) in [
            (10u64, 3u64, 0.25f64),
            (50, 10, 0.375),
            (120, 50, 0.4375),
            (500, 3, 0.0078125),
            (300, 290, 0.96875),
        ] {
            let pr = BigRational::from_float(p).unwrap();
            let one = BigRational::from_integer(1.into());
            let mut c = BigRational::from_integer(1.into());
            let mut sum = BigRational::from_integer(0.into());
            for j in 0..=k {
                if j > 0 {
                    c = c * BigRational::from_integer((n - j + 1).into())
                        / BigRational::from_integer(j.into());
                }
                sum += &c
                    * num_traits::pow(pr.clone(), j as usize)
                    * num_traits::pow(&one - &pr, (n - j) as usize);
            }
            let exact = sum.to_f64().unwrap();
            let got = binomial_cdf(n, k, p);
            assert!(
                (got - exact).abs() <= 1e-10 * exact.max(1e-300),
                "n = {n}, k = {k}, p = {p}: {got} vs {exact}"
            );
        }
    }

    /// The ends satisfy their defining identities (the Beta quantiles are accurate).
    #[test]
    fn ends_satisfy_the_binomial_identities() {
        for (k, n) in [
            (1u64, 10u64),
            (5, 10),
            (3, 1000),
            (500, 1000),
            (7, 100_000),
            (99_990, 100_000),
        ] {
            let a = 0.01;
            let ci = clopper_pearson(k, n, a);
            let upper_tail = binomial_cdf(n, k, ci.hi);
            assert!(
                (upper_tail - a / 2.0).abs() < 1e-9 * (a / 2.0) + 1e-14,
                "{k}/{n}: {upper_tail}"
            );
            let lower_tail = 1.0 - binomial_cdf(n, k - 1, ci.lo);
            assert!(
                (lower_tail - a / 2.0).abs() < 1e-9 * (a / 2.0) + 1e-14,
                "{k}/{n}: {lower_tail}"
            );
            assert!(ci.lo < k as f64 / n as f64 && (k as f64 / n as f64) < ci.hi);
        }
    }

    /// Second formula: for n = 1, k = 0 the upper end is 1 − α/2.
    #[test]
    fn single_trial() {
        let ci = clopper_pearson(0, 1, 0.1);
        assert!((ci.hi - 0.95).abs() < 1e-12);
    }
}
