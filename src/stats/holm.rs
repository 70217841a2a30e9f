//! Holm's step-down procedure: controls the family-wise error rate at α over all checks of a
//! report. Sort the m p-values increasingly, reject H₍ᵢ₎ while p₍ᵢ₎ ≤ α/(m − i + 1) (i = 1..m),
//! and stop at the first failure.

/// For each p-value, whether Holm's procedure at family-wise level `alpha` rejects it, and the
/// per-hypothesis level α/(m − rank + 1) it was compared with.
///
/// # Example
/// ```
/// use jamcheck::stats::holm_reject;
/// let r = holm_reject(&[0.01, 0.04, 0.03], 0.05);
/// // sorted: 0.01 ≤ 0.05/3 → reject; 0.03 > 0.05/2 → stop.
/// assert_eq!(r.iter().map(|x| x.0).collect::<Vec<_>>(), [true, false, false]);
/// ```
pub fn holm_reject(pvalues: &[f64], alpha: f64) -> Vec<(bool, f64)> {
    let m = pvalues.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| pvalues[a].total_cmp(&pvalues[b]).then(a.cmp(&b)));
    let mut out = vec![(false, alpha); m];
    let mut still = true;
    for (rank, &i) in order.iter().enumerate() {
        let level = alpha / (m - rank) as f64;
        out[i].1 = level;
        // The f64 quotient may round up by half an ulp: compare with a value rounded down, so
        // a p-value that is an upper bound is rejected only when it certainly is ≤ α/(m − i + 1).
        if still && pvalues[i] <= level * (1.0 - 2.0 * f64::EPSILON) {
            out[i].0 = true;
        } else {
            still = false;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_nothing_when_all_large() {
        assert!(holm_reject(&[0.5, 0.2, 0.9], 0.05).iter().all(|r| !r.0));
    }

    #[test]
    fn rejects_everything_when_all_tiny() {
        assert!(holm_reject(&[1e-9, 1e-8, 1e-7], 0.001).iter().all(|r| r.0));
    }

    /// Holm is at least as powerful as Bonferroni and never rejects more than α·m allows.
    #[test]
    fn between_bonferroni_and_unadjusted() {
        let p = [0.004, 0.006, 0.012, 0.3];
        let r = holm_reject(&p, 0.02);
        // Bonferroni (0.005) rejects only the first; Holm: 0.004 ≤ 0.005, 0.006 ≤ 0.00667,
        // 0.012 ≤ 0.01? no → stop.
        assert_eq!(
            r.iter().map(|x| x.0).collect::<Vec<_>>(),
            [true, true, false, false]
        );
    }
}
