//! The elementary functions behind [`super::interval::Interval`]: truncated power series for
//! exp, atanh, ln(1−q) and e^y − 1 with rigorous remainders (geometric majorants of the
//! tails), range reductions with certified ln 2 and ln 10, and exact comparisons.
//!
//! ```text
//! |Σ_{j≥J} a^j/j!| ≤ 2|a|^J/J!   for |a| ≤ 1/2
//! ```
#[allow(unused_imports)]
use super::dyadic::*;
#[allow(unused_imports)]
use super::interval::*;
use std::cmp::Ordering;
use std::sync::Mutex;

use num_bigint::{BigInt, BigUint};

use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive};

/// Exact comparison of a dyadic with a rational.
pub(super) fn cmp_dyadic_rational(d: &Dyadic, r: &BigRational) -> Ordering {
    let (num, den) = if r.denom().is_negative() {
        (-r.numer(), -r.denom())
    } else {
        (r.numer().clone(), r.denom().clone())
    };
    // d ⋚ num/den  ⟺  d·den ⋚ num  (den > 0).
    let lhs = Dyadic::new(&d.mant * den, d.exp);
    lhs.cmp(&Dyadic::new(num, 0))
}

/// Directed-rounded `x^n` for `x ≥ 0`, `n ≥ 1`.
pub(super) fn pow_dir(x: &Dyadic, n: &BigUint, prec: u32, dir: Round) -> Dyadic {
    if x.is_zero() {
        return Dyadic::zero();
    }
    let one = Dyadic::one();
    if *x == one {
        return one;
    }
    let nb = n.bits();
    let w = clamp_prec(prec)
        .saturating_add(u32::try_from(nb).unwrap_or(u32::MAX))
        .saturating_add(16);
    let base = x.round(w, dir);
    let mut r = base.clone();
    for i in (0..nb - 1).rev() {
        r = r.mul_round(&r, w, dir);
        if n.bit(i) {
            r = r.mul_round(&base, w, dir);
        }
        let l = r.log2_floor().expect("positive");
        if l < -EXP_LIMIT {
            // Only possible for x < 1, where x^n ≤ x^k ≤ r_up < 2^(−EXP_LIMIT).
            return match dir {
                Round::Down => Dyadic::zero(),
                Round::Up => Dyadic::new(BigInt::one(), -EXP_LIMIT),
            };
        }
        assert!(l <= EXP_LIMIT, "Interval::powu: result exceeds 2^(2^61)");
    }
    r.round(prec, dir)
}

/// An approximation of 1/ln 2 (only used to choose the reduction integer k;
/// correctness does not depend on it).
pub(super) fn inv_ln2_approx() -> Dyadic {
    Dyadic::new(BigInt::from(0xb8aa_3b29_5c17_f0bb_u64), -63)
}

pub(super) fn negligible(bound: &Dyadic, reference: &Dyadic, w: u32) -> bool {
    match (bound.log2_floor(), reference.log2_floor()) {
        (None, _) => true,
        (Some(b), Some(r)) => b < r - i64::from(w) - 4,
        (Some(b), None) => b < -2 * i64::from(w) - 4,
    }
}

/// `Σ_{j≥0} a^j/j!` for `|a| ≤ 1/4`, with remainder `|tail| ≤ 2|a|^J/J!`.
pub(super) fn exp_series(a: &Interval, w: u32) -> Interval {
    let mut sum = Interval::one();
    let mut term = Interval::one();
    let one = Dyadic::one();
    let mut j: u64 = 1;
    loop {
        let next = term.mul(a, w).div_small(j, w);
        let bound = next.mag_hi().mul_pow2(1);
        if negligible(&bound, &one, w) {
            return sum.add(&Interval::raw(bound.neg(), bound), w);
        }
        sum = sum.add(&next, w);
        term = next;
        j += 1;
    }
}

/// `atanh z = Σ_{j≥0} z^(2j+1)/(2j+1)` for `|z| ≤ 1/2`, with remainder
/// `|tail| ≤ |z|^(2J+1)/((2J+1)(1−z²)) ≤ 2|z|^(2J+1)/(2J+1)`.
pub(super) fn atanh_series(z: &Interval, w: u32) -> Interval {
    if z.lo.is_zero() && z.hi.is_zero() {
        return Interval::zero();
    }
    let reference = z.mag_hi();
    let z2 = z.sqr(w);
    let mut pw = z.clone();
    let mut sum = z.clone();
    let mut j: u64 = 1;
    loop {
        let next = pw.mul(&z2, w);
        let k = Dyadic::from_i64(i64::try_from(2 * j + 1).expect("term index"));
        let bound = next
            .mag_hi()
            .div_round(&k, w, Round::Up)
            .expect("nonzero")
            .mul_pow2(1);
        if negligible(&bound, &reference, w) {
            return sum.add(&Interval::raw(bound.neg(), bound), w);
        }
        sum = sum.add(&next.div_small(2 * j + 1, w), w);
        pw = next;
        j += 1;
    }
}

/// `Σ_{j≥1} q^j/j = −ln(1 − q)` for `0 ≤ q ≤ 1/2`, with remainder
/// `0 ≤ tail ≤ q^J/(J(1−q)) ≤ 2q^J/J`.
pub(super) fn ln1m_series(q: &Interval, w: u32) -> Interval {
    let reference = q.mag_hi();
    let mut sum = q.clone();
    let mut pw = q.clone();
    let mut j: u64 = 2;
    loop {
        let next = pw.mul(q, w);
        let k = Dyadic::from_i64(i64::try_from(j).expect("term index"));
        let bound = next
            .hi
            .div_round(&k, w, Round::Up)
            .expect("nonzero")
            .mul_pow2(1);
        if negligible(&bound, &reference, w) {
            return sum.add(&Interval::raw(Dyadic::zero(), bound), w);
        }
        sum = sum.add(&next.div_small(j, w), w);
        pw = next;
        j += 1;
    }
}

/// `Σ_{j≥1} y^j/j! = e^y − 1` for `|y| ≤ 1/2`, with remainder
/// `|tail| ≤ |y|^J/J!·1/(1 − |y|/(J+1)) ≤ 2|y|^J/J!`.
pub(super) fn expm1_series(y: &Interval, w: u32) -> Interval {
    let reference = y.mag_hi();
    let mut sum = y.clone();
    let mut term = y.clone();
    let mut j: u64 = 2;
    loop {
        let next = term.mul(y, w).div_small(j, w);
        let bound = next.mag_hi().mul_pow2(1);
        if negligible(&bound, &reference, w) {
            return sum.add(&Interval::raw(bound.neg(), bound), w);
        }
        sum = sum.add(&next, w);
        term = next;
        j += 1;
    }
}

pub(super) fn isqrt_u32(v: u32) -> u32 {
    let mut r = 0u32;
    while (r + 1).saturating_mul(r + 1) <= v {
        r += 1;
    }
    r
}

/// Enclosure of `e^x` for a point `x`, working precision `w` (not rounded to
/// a final precision).
pub(super) fn exp_point(x: &Dyadic, w: u32) -> Interval {
    if x.is_zero() {
        return Interval::one();
    }
    if x.top() > 61 {
        // |x| ≥ 2^61.
        assert!(
            x.signum() < 0,
            "Interval::exp: argument too large (result exceeds 2^(2^61))"
        );
        // e^x < 2^x ≤ 2^(−2^61).
        return Interval::raw(Dyadic::zero(), Dyadic::new(BigInt::one(), -EXP_LIMIT));
    }
    // k ≈ x / ln 2 (any integer near it is fine).
    let k: i64 = if x.top() <= -2 {
        0
    } else {
        let q = x
            .round(64, Round::Down)
            .mul_round(&inv_ln2_approx(), 64, Round::Down)
            .add_round(&Dyadic::new(BigInt::one(), -1), 64, Round::Down);
        q.floor_to_bigint()
            .and_then(|v| v.to_i64())
            .expect("reduction integer fits i64")
    };
    let r = if k == 0 {
        Interval::point(x.clone())
    } else {
        let w1 = w + bitlen_u64(k.unsigned_abs()) + 8;
        let l2 = ln2(w1 + 4);
        Interval::point(x.clone()).sub(&l2.mul(&Interval::from_i64(k), w1), w1)
    };
    let rm = r.mag_hi();
    let s0 = i64::from(isqrt_u32(w).max(2));
    let s = if rm.is_zero() {
        0
    } else {
        (rm.top() + s0).max(0)
    };
    // |a| < 2^(top(rm) − s) ≤ 2^(−s0) ≤ 1/4.
    let w2 = w + u32::try_from(s).expect("small halving count") + 16;
    let a = r.mul_pow2(-s);
    let mut e = exp_series(&a, w2);
    for _ in 0..s {
        e = e.sqr(w2);
    }
    e.mul_pow2(k)
}

/// Enclosure of `ln x` for a point `x > 0` at working precision `w`.
pub(super) fn ln_point(x: &Dyadic, w: u32) -> Interval {
    let mut t = x.top();
    // y = x·2^(−t) ∈ [1/2, 1), then moved to [181/256, 362/256).
    let mut y = x.mul_pow2(-t);
    if y < Dyadic::new(BigInt::from(181), -8) {
        y = y.mul_pow2(1);
        t -= 1;
    }
    let d = exact_sum(&y, &Dyadic::from_i64(-1));
    let wz = w + 8;
    let mut res = if d.is_zero() {
        Interval::zero()
    } else {
        // z = d/(2 + d) is increasing in d; |z| < 0.18.
        let two = Interval::from_i64(2);
        let dl = Interval::point(d.round(wz, Round::Down));
        let dh = Interval::point(d.round(wz, Round::Up));
        let zl = dl.div(&dl.add(&two, wz), wz).expect("2 + d > 0").lo;
        let zh = dh.div(&dh.add(&two, wz), wz).expect("2 + d > 0").hi;
        atanh_series(&Interval::raw(zl, zh), wz).mul_pow2(1)
    };
    if t != 0 {
        let wt = w + bitlen_u64(t.unsigned_abs()) + 8;
        let l2 = ln2(wt);
        res = res.add(&l2.mul(&Interval::from_i64(t), wz), wz);
    }
    res
}

/// Enclosure of `ln(1 − q)` for a point `0 ≤ q < 1`.
pub(super) fn ln1m_point(q: &Dyadic, w: u32) -> Interval {
    if q.is_zero() {
        return Interval::zero();
    }
    let half = Dyadic::new(BigInt::one(), -1);
    if *q <= half {
        ln1m_series(&Interval::point(q.clone()), w + 8).neg()
    } else {
        ln_point(&exact_sum(&Dyadic::one(), &q.neg()), w + 8)
    }
}

/// Enclosure of `1 − e^y` for a point `y`.
pub(super) fn ome_point(y: &Dyadic, w: u32) -> Interval {
    if y.is_zero() {
        return Interval::zero();
    }
    let half = Dyadic::new(BigInt::one(), -1);
    if y.abs() < half {
        expm1_series(&Interval::point(y.clone()), w + 8).neg()
    } else {
        Interval::one().sub(&exp_point(y, w + 8), w + 8)
    }
}

/// Cache of (precision, ln 2, ln 10) at the highest precision computed so far.
pub(super) static CONST_CACHE: Mutex<Option<(u32, Interval, Interval)>> = Mutex::new(None);

pub(super) fn ln2_raw(w: u32) -> Interval {
    let z = Interval::from_rational(&BigRational::new(BigInt::one(), BigInt::from(3)), w + 8);
    // ln 2 = 2·atanh(1/3).
    atanh_series(&z, w + 8).mul_pow2(1).round_out(w)
}

pub(super) fn ln10_raw(w: u32) -> Interval {
    // ln 10 = 3·ln 2 + ln(5/4) = 3·ln 2 + 2·atanh(1/9).
    let l2 = ln2_raw(w + 4);
    let z = Interval::from_rational(&BigRational::new(BigInt::one(), BigInt::from(9)), w + 8);
    let a = atanh_series(&z, w + 8).mul_pow2(1);
    l2.mul(&Interval::from_i64(3), w + 8)
        .add(&a, w + 8)
        .round_out(w)
}

pub(super) fn constants(prec: u32) -> (Interval, Interval) {
    let prec = clamp_prec(prec);
    {
        let guard = CONST_CACHE.lock().unwrap_or_else(|e| e.into_inner());
        if let Some((p, l2, l10)) = guard.as_ref() {
            if *p >= prec {
                return (l2.round_out(prec), l10.round_out(prec));
            }
        }
    }
    let w = prec.max(256);
    let l2 = ln2_raw(w);
    let l10 = ln10_raw(w);
    let out = (l2.round_out(prec), l10.round_out(prec));
    let mut guard = CONST_CACHE.lock().unwrap_or_else(|e| e.into_inner());
    let better = match guard.as_ref() {
        Some((p, _, _)) => *p < w,
        None => true,
    };
    if better {
        *guard = Some((w, l2, l10));
    }
    out
}

/// Certified enclosure of `ln 2` at `prec` bits (width about one ulp).
pub fn ln2(prec: u32) -> Interval {
    constants(prec).0
}

/// Certified enclosure of `ln 10` at `prec` bits (width about one ulp).
pub fn ln10(prec: u32) -> Interval {
    constants(prec).1
}
