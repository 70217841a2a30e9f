//! Proposition 3 (PropositionLowerBound) and the tighter binomial tail, with horizon inversion.
//!
//! ```text
//! paper:     P[Σ_{k<N} φ̂ₖ ≥ M] ≥ 1 − Σ_{m<M} C(N,m)(1 − p)^(N−m)           eq:LowerBoundResult
//! binomial:  P[Σ_{k<N} φ̂ₖ ≥ M] ≥ P[Bin(N,p) ≥ M]
//!                              = 1 − Σ_{m<M} C(N,m) p^m (1 − p)^(N−m)       (beyond the paper)
//! ```
//!
//! The binomial form holds because every conditional window success probability is ≥ p, so
//! Σφ̂ stochastically dominates Binomial(N, p) (`proofs/binomial-tail.md`); it is never below
//! the paper's form (each subtracted term carries the extra factor p^m ≤ 1).
//!
//! The binomial tail is increasing in N and decreasing in M. The paper's form is decreasing in
//! M but *not* monotone in N for M ≥ 2: with S_M(N) = Σ_{m<M} C(N,m)(1−p)^(N−m),
//! S_M(N+1) − S_M(N) = S_{M−1}(N) − p·S_M(N), so it first decreases and then increases
//! (S_{M−1}/S_M decreases in N). Hence, for c > 0, {N : tail(N) ≥ c} is still an up-set and
//! "the smallest N with tail ≥ c" is found by bisection for both forms.
//!
//! N may be astronomically large (for p = 2·5010^(−1001) the 99 % horizon is ≈ 10^3704 windows):
//! such N are dyadic integers m·2^e and the horizon is then a certified enclosure.

pub use crate::exact::binomial::TailKind;
use crate::exact::binomial::{tail_exact, tail_interval};
use crate::exact::certified::{rational_bits, Certified, MAX_EXACT_BITS, PREC};
use crate::exact::{Dyadic, Interval};
use crate::params::ParamError;
use num_bigint::{BigInt, BigUint};
use num_rational::BigRational;
use num_traits::{One, ToPrimitive, Zero};

/// Largest M accepted (the tails are sums of M terms).
pub const MAX_SUCCESSES: u64 = 1_000_000;
/// Largest M accepted by the horizon inversion ([`horizon`]): every bisection step sums M
/// terms at up to 512 bits (≈ 5 s in all at M = 10⁴ in a release build, 280 s at M = 10⁶).
pub const MAX_HORIZON_SUCCESSES: u64 = 10_000;
/// The confidence c of [`horizon`] must satisfy 1 − c ≥ 10^−MAX_CONFIDENCE_NINES.
pub const MAX_CONFIDENCE_NINES: usize = 100;
/// Largest M for which tails are computed exactly.
const MAX_EXACT_SUCCESSES: u64 = 10_000;

/// Validate (N, M): 0 ≤ M ≤ N, N ≥ 1, M ≤ [`MAX_SUCCESSES`] (PropositionLowerBound).
///
/// # Errors
/// [`ParamError::Inconsistent`].
pub fn check_windows(n: &BigUint, m: &BigUint) -> Result<u64, ParamError> {
    if n.is_zero() {
        return Err(ParamError::Inconsistent {
            name: "windows".into(),
            message: "N = 0; Proposition 3 (PropositionLowerBound) needs N ∈ ℕ = {1, 2, …}".into(),
        });
    }
    if m > n {
        return Err(ParamError::Inconsistent {
            name: "successes".into(),
            message: format!(
                "M = {m} exceeds N = {n}; Proposition 3 (PropositionLowerBound) needs M ∈ {{0, …, N}}"
            ),
        });
    }
    match m.to_u64() {
        Some(m) if m <= MAX_SUCCESSES => Ok(m),
        _ => Err(ParamError::Inconsistent {
            name: "successes".into(),
            message: format!("M = {m} is above the supported maximum {MAX_SUCCESSES}"),
        }),
    }
}

/// The tail bound of `kind` for success probability `p` per window, N windows and M successes.
///
/// Exact when the numbers stay small, a certified enclosure otherwise.
///
/// # Example
/// ```
/// use jamcheck::bounds::{tail, Certified, TailKind};
/// use num_rational::BigRational;
/// let p = Certified::exact(BigRational::new(2.into(), 5.into()));
/// // N = 2, M = 1: paper 1 − (3/5)² = 16/25, binomial the same (m = 0 term has p⁰ = 1).
/// let t = tail(TailKind::Paper, &p, &2u32.into(), 1).unwrap();
/// assert_eq!(t.exact_value(), Some(&BigRational::new(16.into(), 25.into())));
/// // N = 2, M = 2: paper 1 − (9/25 + 2·3/5) = −14/25 (vacuous), binomial (2/5)² = 4/25.
/// let t = tail(TailKind::Paper, &p, &2u32.into(), 2).unwrap();
/// assert_eq!(t.exact_value(), Some(&BigRational::new((-14).into(), 25.into())));
/// let t = tail(TailKind::Binomial, &p, &2u32.into(), 2).unwrap();
/// assert_eq!(t.exact_value(), Some(&BigRational::new(4.into(), 25.into())));
/// ```
///
/// # Errors
/// [`ParamError`] when (N, M) break the hypotheses of Proposition 3.
#[doc(alias = "Proposition 3")]
#[doc(alias = "PropositionLowerBound")]
pub fn tail(kind: TailKind, p: &Certified, n: &BigUint, m: u64) -> Result<Certified, ParamError> {
    check_windows(n, &BigUint::from(m))?;
    if let (Some(pe), Some(nn)) = (p.exact_value(), n.to_u64()) {
        if m <= MAX_EXACT_SUCCESSES && nn.saturating_mul(rational_bits(pe)) <= MAX_EXACT_BITS {
            return Ok(Certified::exact(tail_exact(kind, pe, nn, m)));
        }
    }
    let nd = Dyadic::from_bigint(&BigInt::from(n.clone()));
    Ok(Certified::enclosed(crate::exact::certified::refine(
        |prec| tail_interval(kind, p, &nd, m, prec),
    )))
}

/// The smallest N ≥ max(M, 1) with tail ≥ c, and the corresponding time N·Δ̂.
#[derive(Debug, Clone, PartialEq)]
pub struct Horizon {
    /// N: exact when the bisection could pin it down, else a certified enclosure.
    pub windows: Certified,
    /// N·Δ̂ in seconds (same exactness as `windows`).
    pub seconds: Certified,
}

/// Find the smallest number of windows N for which the tail bound of `kind` reaches the
/// confidence `c` ∈ (0, 1) for `m` successes.
///
/// # Errors
/// [`ParamError`] when c ∉ (0, 1) or M is too large.
pub fn horizon(
    kind: TailKind,
    p: &Certified,
    m: u64,
    c: &BigRational,
    delta_hat: &BigRational,
) -> Result<Horizon, ParamError> {
    if *c <= BigRational::zero() || *c >= BigRational::one() {
        return Err(ParamError::Hypothesis {
            name: "confidence".into(),
            value: crate::params::short_rational(c),
            requirement: "must be in (0, 1)".into(),
        });
    }
    // Near 1 the tails cannot be told from c at the working precision (512 bits at most).
    let gap = BigRational::one() - c;
    let min_gap = BigRational::new(
        BigInt::one(),
        num_traits::pow(BigInt::from(10u32), MAX_CONFIDENCE_NINES),
    );
    if gap < min_gap {
        return Err(ParamError::Hypothesis {
            name: "confidence".into(),
            value: format!("1 − {}", crate::params::short_rational(&gap)),
            requirement: format!(
                "is too close to 1: at most 1 − 10^-{MAX_CONFIDENCE_NINES} is supported (the \
                 tails are compared with c at up to 512 bits)"
            ),
        });
    }
    if m > MAX_HORIZON_SUCCESSES {
        return Err(ParamError::Inconsistent {
            name: "successes".into(),
            message: format!(
                "M = {m} is above the maximum {MAX_HORIZON_SUCCESSES} supported with --confidence \
                 (each step of the horizon search sums M terms; --windows N accepts M up to \
                 {MAX_SUCCESSES})"
            ),
        });
    }
    // Some(true): certainly ≥ c; Some(false): certainly < c; None: undecided.
    let pred = |n: &Dyadic| -> Option<bool> {
        let mut prec = PREC;
        loop {
            let t = tail_interval(kind, p, n, m, prec);
            let ci = Interval::from_rational(c, prec);
            if t.lo() >= ci.hi() {
                return Some(true);
            }
            if t.hi() < ci.lo() {
                return Some(false);
            }
            if prec >= 512 {
                return None;
            }
            prec *= 2;
        }
    };
    let start = Dyadic::from_i64(m.max(1) as i64);
    let exact_windows = |n: &Dyadic| -> Horizon {
        let int = n.floor_to_bigint().expect("small integer");
        let r = BigRational::from_integer(int);
        Horizon {
            seconds: Certified::exact(&r * delta_hat),
            windows: Certified::exact(r),
        }
    };
    if pred(&start) == Some(true) {
        return Ok(exact_windows(&start));
    }
    // Invariant: tail(lo) < c certainly (lo = start − 1 < M gives tail 0 when M ≥ 1).
    let mut lo = Dyadic::from_i64(m.max(1) as i64 - 1);
    let mut hi: Option<Dyadic>;
    // Gallop on the exponent N = 2^k, starting from the guess N ≈ 2^(−log2 p + bitlen M)
    // (the mean Np is then of the order of M). Every candidate 2^k is > start:
    // k_lo = ⌊log2 start⌋.
    let mut k_lo: i64 = 63 - (m.max(1)).leading_zeros() as i64;
    let log2_p = p.interval(PREC).lo().log2_floor().unwrap_or(0);
    let guess = (-log2_p)
        .saturating_add(64 - (m.max(1)).leading_zeros() as i64)
        .max(k_lo + 1);
    let limit = 1i64 << 60;
    let too_far = || ParamError::Inconsistent {
        name: "confidence".into(),
        message: "the horizon search found no N ≤ 2^(2^60) windows whose tail certainly \
                  reaches c"
            .into(),
    };
    let mut k = guess;
    let mut step = 1i64;
    loop {
        if k > limit {
            return Err(too_far());
        }
        let cand = Dyadic::new(BigInt::one(), k);
        match pred(&cand) {
            Some(true) => {
                hi = Some(cand);
                break;
            }
            Some(false) => {
                lo = cand;
                k_lo = k;
            }
            None => {}
        }
        k = k.saturating_add(step);
        step = step.saturating_mul(2);
    }
    let mut k_hi = k;
    // If the very first guess succeeded, gallop downwards for a failing exponent.
    if k_hi == guess {
        let mut step = 1i64;
        loop {
            let kd = k_hi - step;
            if kd <= k_lo {
                break;
            }
            let cand = Dyadic::new(BigInt::one(), kd);
            match pred(&cand) {
                Some(true) => {
                    hi = Some(cand);
                    k_hi = kd;
                }
                Some(false) => {
                    lo = cand;
                    k_lo = kd;
                    break;
                }
                None => break,
            }
            step = step.saturating_mul(2);
        }
    }
    // Bisect the exponent while the bracket spans more than a factor 4.
    while k_hi - k_lo > 1 {
        let km = k_lo + (k_hi - k_lo) / 2;
        let cand = Dyadic::new(BigInt::one(), km);
        match pred(&cand) {
            Some(true) => {
                hi = Some(cand);
                k_hi = km;
            }
            Some(false) => {
                lo = cand;
                k_lo = km;
            }
            None => break,
        }
    }
    let mut hi = hi.expect("bracketed");
    // Bisect N itself.
    let wide = 256 + 2 * PREC;
    loop {
        let gap = Interval::point(hi.clone())
            .sub(&Interval::point(lo.clone()), wide)
            .lo()
            .clone();
        if gap <= Dyadic::one() {
            return Ok(exact_windows(&hi));
        }
        // 2^−60 relative: beyond the 17 significant digits we print.
        if gap.mul_pow2(60) < hi {
            break;
        }
        let sum = Interval::point(hi.clone())
            .add(&Interval::point(lo.clone()), wide)
            .lo()
            .mul_pow2(-1);
        let mid = if sum.exponent() >= 0 {
            sum
        } else {
            Dyadic::from_bigint(&sum.floor_to_bigint().expect("small"))
        };
        match pred(&mid) {
            Some(true) => hi = mid,
            Some(false) => lo = mid,
            None => break,
        }
    }
    // N* ∈ (lo, hi]; lo itself is a valid (non-strict) lower end.
    let windows = Interval::new(lo, hi);
    let seconds = windows.mul(&Interval::from_rational(delta_hat, PREC), PREC);
    Ok(Horizon {
        windows: Certified::enclosed(windows),
        seconds: Certified::enclosed(seconds),
    })
}
