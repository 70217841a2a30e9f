//! Certified one-sided binomial tests of a claimed lower bound b on a success probability.
//!
//! ```text
//! H₀: P[success] ≥ b,   data: k successes in n trials
//! p-value = P[Bin(n, b) ≤ k]            (the most favourable point of H₀ is P = b)
//! ```
//!
//! The p-value is computed as a certified enclosure (it can be astronomically close to 1 for
//! bounds like 10^(−3703)), and a hypothesis is rejected only when the *upper* end of the
//! enclosure is below the level, so rounding can never manufacture a violation. Rejection at
//! level a is equivalent to the one-sided exact (Clopper–Pearson) upper confidence limit at
//! level a lying below b.
//!
//! A bound b > 0 is untestable with n trials at level a when even k = 0 is not significant:
//! (1 − b)^n > a, i.e. n < ln(a)/ln(1 − b); [`trials_to_refute`] gives that threshold.

use crate::exact::binomial::{tail_interval, TailKind};
use crate::exact::certified::{Certified, PREC};
use crate::exact::{Dyadic, Interval};
use num_bigint::BigInt;
use num_rational::BigRational;

/// A certified enclosure of a p-value.
#[derive(Debug, Clone)]
pub struct PValue {
    enclosure: Interval,
}

impl PValue {
    /// The enclosure.
    pub fn enclosure(&self) -> &Interval {
        &self.enclosure
    }
    /// Upper end as f64 (approximate).
    pub fn hi_approx(&self) -> f64 {
        self.enclosure.hi().to_f64_approx().clamp(0.0, 1.0)
    }

    /// An f64 that is certainly ≥ the p-value (the upper end, nudged up past any rounding of
    /// the conversion), for multiple-testing procedures that work on f64.
    pub fn hi_up(&self) -> f64 {
        let h = self.hi_approx();
        (h * (1.0 + 4.0 * f64::EPSILON) + f64::MIN_POSITIVE).min(1.0)
    }
    /// Whether the p-value is certainly ≤ `level`.
    pub fn certainly_at_most(&self, level: f64) -> bool {
        match BigRational::from_float(level) {
            Some(l) => {
                let li = Interval::from_rational(&l, PREC);
                self.enclosure.hi() <= li.lo()
            }
            None => false,
        }
    }
}

/// P[Bin(n, b) ≤ k] for the exact or certified bound `b` (0 < b < 1).
///
/// When k ≥ ⌈n·b⌉ the p-value is at least 1/2 (the median of Bin(n, b) is ⌊nb⌋ or ⌈nb⌉, and
/// P[X ≤ median] ≥ 1/2; Kaas & Buhrman 1980), and the enclosure [1/2, 1] is returned without
/// summing the distribution: such an outcome can never reject.
///
/// The p-value decreases in b, so it is evaluated at the lower end b_lo of the bound's
/// enclosure: the returned upper end is then a valid upper end for every b in the enclosure,
/// which is all a rejection needs (the lower end is only meaningful for exact bounds).
pub fn lower_tail_pvalue(b: &Certified, k: u64, n: u64) -> PValue {
    let one = Interval::point(Dyadic::one());
    if k >= n {
        return PValue { enclosure: one };
    }
    let b_lo = b.enclosure().lo().clone();
    if b_lo.signum() <= 0 {
        return PValue { enclosure: one };
    }
    if b_lo >= Dyadic::one() {
        // b = 1 and k < n: the claim "always" is contradicted by any failure.
        return PValue {
            enclosure: Interval::point(Dyadic::zero()),
        };
    }
    let point = Certified::enclosed(Interval::point(b_lo));
    let b = &point;
    let nb = Interval::from_bigint(&BigInt::from(n), PREC).mul(&b.interval(PREC), PREC);
    if let Some(ceil) = nb.hi().ceil_to_bigint() {
        if BigInt::from(k) >= ceil {
            return PValue {
                enclosure: Interval::new(Dyadic::one().mul_pow2(-1), Dyadic::one()),
            };
        }
    }
    let nd = Dyadic::from_bigint(&BigInt::from(n));
    let upper = tail_interval(TailKind::Binomial, b, &nd, k + 1, PREC);
    let p = one.sub(&upper, PREC);
    // Clip to [0, 1]: it is a probability.
    let lo = if p.lo().signum() < 0 {
        Dyadic::zero()
    } else {
        p.lo().clone()
    };
    let hi = if p.hi() > &Dyadic::one() {
        Dyadic::one()
    } else {
        p.hi().clone()
    };
    PValue {
        enclosure: Interval::new(lo, hi),
    }
}

/// The least n for which k = 0 successes would be significant at `level`:
/// ⌈ln(level)/ln(1 − b)⌉, as a certified enclosure (an integer range).
pub fn trials_to_refute(b: &Certified, level: f64) -> Option<Interval> {
    let l = BigRational::from_float(level)?;
    let prec = PREC;
    let ln_level = Interval::from_rational(&l, prec).ln(prec)?;
    let ln_fail = Interval::ln_one_minus(&b.interval(prec), prec)?;
    ln_level.div(&ln_fail, prec)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c(p: i64, q: i64) -> Certified {
        Certified::exact(BigRational::new(p.into(), q.into()))
    }

    /// p = P[Bin(10, 1/2) ≤ 2] = (1 + 10 + 45)/1024 = 56/1024.
    #[test]
    fn pvalue_by_hand() {
        let p = lower_tail_pvalue(&c(1, 2), 2, 10);
        assert!(p
            .enclosure()
            .contains_rational(&BigRational::new(56.into(), 1024.into())));
        assert!(p.certainly_at_most(0.06));
        assert!(!p.certainly_at_most(0.05));
    }

    /// A planted violation fires: 0 successes in 100 trials against b = 1/5 has
    /// p = (4/5)^100 ≈ 2.0e-10; and a true bound stays quiet.
    #[test]
    fn fires_on_planted_violation_and_stays_quiet_otherwise() {
        assert!(lower_tail_pvalue(&c(1, 5), 0, 100).certainly_at_most(1e-6));
        assert!(!lower_tail_pvalue(&c(1, 5), 20, 100).certainly_at_most(0.01));
    }

    /// b = 2·5010^(−1001): no outcome of 10⁶ trials can refute it; ≈ 1.19·10^3704 needed at 10⁻³.
    #[test]
    fn astronomically_small_bound_is_untestable() {
        let b = Certified::exact(BigRational::new(
            2.into(),
            num_traits::pow(BigInt::from(5010), 1001),
        ));
        let p = lower_tail_pvalue(&b, 0, 1_000_000);
        assert!(!p.certainly_at_most(0.999));
        let need = trials_to_refute(&b, 1e-3).unwrap();
        // ln(1000)/p with log10 p = −3703.2365336…: log10 = log10(6.907755…) + 3703.2365336 ≈ 3704.0759
        let l = need.log10(PREC).unwrap().mid_approx();
        assert!(
            (l - 6.907_755_278_982_137_f64.log10() - 3_703.236_533_597_449).abs() < 1e-9,
            "{l}"
        );
    }
}
