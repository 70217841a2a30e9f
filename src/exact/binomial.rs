//! Tails of sums of window successes, in exact arithmetic or as certified enclosures: the
//! shared machinery of Proposition 3 (`bounds::prop3`) and of the certified binomial tests
//! (`stats::binomial_test`).
//!
//! ```text
//! paper:     1 − Σ_{m<M} C(N,m)(1 − p)^(N−m)               eq:LowerBoundResult
//! binomial:  P[Bin(N,p) ≥ M] = 1 − Σ_{m<M} C(N,m) p^m (1 − p)^(N−m)
//! ```
//! Terms are summed from the small side of the distribution (so 1 − sum never cancels
//! catastrophically) with a rigorous geometric bound on the neglected rest.

use super::{Dyadic, Interval};
use crate::exact::certified::Certified;
use num_bigint::{BigInt, BigUint};
use num_rational::BigRational;
use num_traits::{One, Zero};

/// Which lower bound on P[Σ_{k<N} φ̂ₖ ≥ M].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TailKind {
    /// The paper's eq:LowerBoundResult, 1 − Σ_{m<M} C(N,m)(1−p)^(N−m).
    Paper,
    /// P[Bin(N,p) ≥ M].
    Binomial,
}

/// The tail bound in exact rational arithmetic (0 < p < 1, M ≤ N).
pub fn tail_exact(kind: TailKind, p: &BigRational, n: u64, m: u64) -> BigRational {
    let one = BigRational::one();
    if m == 0 {
        return one;
    }
    let fail = &one - p;
    // term_j = C(N, j)(1−p)^(N−j) [· p^j for the binomial form], j = 0, 1, …, M−1.
    let ratio_factor = match kind {
        TailKind::Paper => one.clone() / &fail,
        TailKind::Binomial => p / &fail,
    };
    let mut term = num_traits::pow(fail.clone(), n as usize);
    let mut sum = BigRational::zero();
    for j in 0..m {
        sum += &term;
        if j + 1 < m {
            let f = BigRational::new(BigInt::from(n - j), BigInt::from(j + 1));
            term = term * f * &ratio_factor;
        }
    }
    one - sum
}

fn small(v: u64, prec: u32) -> Interval {
    Interval::from_bigint(&BigInt::from(v), prec)
}

/// The tail bound as a certified enclosure at `prec` bits, for an integer-valued dyadic N ≥ M.
pub fn tail_interval(kind: TailKind, p: &Certified, n: &Dyadic, m: u64, prec: u32) -> Interval {
    let one = Interval::point(Dyadic::one());
    if m == 0 {
        return one;
    }
    // 1 − p is exact when p is; both tails increase in p, so when an enclosure of p reaches 1
    // (p within 2^−prec of 1) evaluate at its lower end — a valid lower end of the tail — and
    // widen the upper end to 1 (both tails are ≤ 1).
    let (p, fail, widen_to_one) = match p.exact_value() {
        Some(r) => (
            Interval::from_rational(r, prec),
            Interval::from_rational(&(BigRational::one() - r), prec),
            false,
        ),
        None => {
            let pi = p.interval(prec);
            if pi.hi() >= &Dyadic::one() {
                let pl = Interval::point(pi.lo().clone());
                let f = one.sub(&pl, prec);
                (pl, f, true)
            } else {
                let f = one.sub(&pi, prec);
                (pi, f, false)
            }
        }
    };
    let n_i = Interval::point(n.clone());
    // ln(1 − p): the series for small p (no cancellation), ln of 1 − p otherwise.
    let ln_fail = if p.hi() <= &Dyadic::one().mul_pow2(-1) {
        Interval::ln_one_minus(&p, prec)
    } else {
        fail.ln(prec)
    }
    .expect("0 < p < 1");
    let result = tail_core(kind, &p, &fail, &ln_fail, &n_i, n, m, prec);
    if widen_to_one {
        Interval::new(result.lo().clone(), Dyadic::one().max(result.hi().clone()))
    } else {
        result
    }
}

#[allow(clippy::too_many_arguments)]
fn tail_core(
    kind: TailKind,
    p: &Interval,
    fail: &Interval,
    ln_fail: &Interval,
    n_i: &Interval,
    n: &Dyadic,
    m: u64,
    prec: u32,
) -> Interval {
    let one = Interval::point(Dyadic::one());
    let (p, fail, ln_fail, n_i) = (p.clone(), fail.clone(), ln_fail.clone(), n_i.clone());
    // (1−p)^(N−j) = exp((N−j)·ln(1−p)).
    let pow_fail =
        |j: u64| -> Interval { n_i.sub(&small(j, prec), prec).mul(&ln_fail, prec).exp(prec) };
    if m == 1 {
        // 1 − (1−p)^N for both forms, without cancellation.
        return Interval::one_minus_exp(&n_i.mul(&ln_fail, prec), prec);
    }
    match kind {
        TailKind::Paper => {
            let mut term = pow_fail(0);
            let mut sum = term.clone();
            for j in 0..m - 1 {
                // C(N,j+1)/C(N,j) = (N−j)/(j+1), and one less factor (1−p).
                let f = n_i
                    .sub(&small(j, prec), prec)
                    .div(&small(j + 1, prec).mul(&fail, prec), prec)
                    .expect("positive denominator");
                term = term.mul(&f, prec);
                sum = sum.add(&term, prec);
            }
            one.sub(&sum, prec)
        }
        TailKind::Binomial => binomial_tail_interval(&p, &fail, &n_i, n, m, &pow_fail, prec),
    }
}

/// C(N, j) p^j (1−p)^(N−j) as an enclosure.
fn pmf(
    p: &Interval,
    n_i: &Interval,
    j: u64,
    pow_fail: &dyn Fn(u64) -> Interval,
    prec: u32,
) -> Interval {
    let mut c = Interval::point(Dyadic::one());
    for i in 0..j {
        c = c
            .mul(&n_i.sub(&small(i, prec), prec), prec)
            .div(&small(i + 1, prec), prec)
            .expect("positive");
    }
    c.mul(&p.powu(&BigUint::from(j), prec), prec)
        .mul(&pow_fail(j), prec)
}

fn binomial_tail_interval(
    p: &Interval,
    fail: &Interval,
    n_i: &Interval,
    n: &Dyadic,
    m: u64,
    pow_fail: &dyn Fn(u64) -> Interval,
    prec: u32,
) -> Interval {
    let one = Interval::point(Dyadic::one());
    let odds = p.div(fail, prec).expect("1 − p > 0");
    // Approximate log2 of the mean Np decides which side of the distribution to sum, so that
    // the sum we form is the small one and 1 − sum never cancels catastrophically.
    let log2_mean = n.log2_floor().unwrap_or(0) as f64 + p.mid_approx().log2().max(-1e300);
    let log2_mean = if p.mid_approx() > 0.0 {
        log2_mean
    } else {
        // p underflows f64: use the dyadic exponent.
        n.log2_floor().unwrap_or(0) as f64 + p.lo().log2_floor().unwrap_or(i64::MIN / 4) as f64
    };
    let stop = |term: &Interval, r: &Interval, sum: &Interval| -> Option<Interval> {
        // Remaining terms ≤ term·r/(1−r) when every later ratio is ≤ r < 1.
        if r.hi() >= &Dyadic::one() {
            return None;
        }
        let rest = term.mul(r, prec).div(&one.sub(r, prec), prec)?;
        let negligible = rest.hi().mul_pow2(prec as i64 + 8) < *sum.lo();
        negligible.then(|| Interval::new(Dyadic::zero(), rest.hi().clone()))
    };
    if ((m - 1) as f64) < log2_mean.exp2() {
        // Lower sum Σ_{j<M} pmf(j), from j = M−1 downwards; ratios pmf(j−1)/pmf(j) =
        // j(1−p)/((N−j+1)p) decrease as j decreases.
        let mut term = pmf(p, n_i, m - 1, pow_fail, prec);
        let mut sum = term.clone();
        let mut j = m - 1;
        while j > 0 {
            let r = small(j, prec)
                .div(&n_i.sub(&small(j - 1, prec), prec).mul(&odds, prec), prec)
                .expect("positive");
            term = term.mul(&r, prec);
            sum = sum.add(&term, prec);
            j -= 1;
            if j > 0 {
                let r_next = small(j, prec)
                    .div(&n_i.sub(&small(j - 1, prec), prec).mul(&odds, prec), prec)
                    .expect("positive");
                if let Some(rest) = stop(&term, &r_next, &sum) {
                    sum = sum.add(&rest, prec);
                    break;
                }
            }
        }
        one.sub(&sum, prec)
    } else {
        // Upper sum Σ_{j≥M} pmf(j); ratios pmf(j+1)/pmf(j) = (N−j)p/((j+1)(1−p)) decrease in j.
        let n_int = n.floor_to_bigint();
        let mut term = pmf(p, n_i, m, pow_fail, prec);
        let mut sum = term.clone();
        let mut j = m;
        loop {
            if let Some(nn) = &n_int {
                if BigInt::from(j) >= *nn {
                    break;
                }
            }
            let s = n_i
                .sub(&small(j, prec), prec)
                .mul(&odds, prec)
                .div(&small(j + 1, prec), prec)
                .expect("positive");
            if let Some(rest) = stop(&term, &s, &sum) {
                sum = sum.add(&rest, prec);
                break;
            }
            term = term.mul(&s, prec);
            sum = sum.add(&term, prec);
            j += 1;
        }
        // Each term is ≤ 1, the sum is a probability: clip the enclosure to [0, 1].
        Interval::min_of(&sum, &one)
    }
}
