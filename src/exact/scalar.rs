//! The number type of the engine: `f64` for the fast path, [`BigRational`] for exact replay.
//!
//! Every quantity of the simulation (times, states, aveⁱ, budgets, V, G) is an `S: Scalar`.
//! The engine never converts to `f64` except for reporting, so a run in `BigRational` with the
//! same attempt times is the exact trajectory of the paper's model.
//!
//! ```text
//! from_dyadic(m, e) = m / 2^e      (exact in both types for |m| < 2^53)
//! ```
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use std::cmp::Ordering;
use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// An ordered field the engine can compute in.
pub trait Scalar:
    Clone
    + Debug
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Whether arithmetic is exact (monitors then use no tolerance).
    const EXACT: bool;
    /// 0.
    fn zero() -> Self;
    /// 1.
    fn one() -> Self;
    /// An integer.
    fn from_i64(v: i64) -> Self;
    /// A rational (rounded to nearest for `f64`).
    fn from_ratio(r: &BigRational) -> Self;
    /// m / 2^e, exact in both implementations for |m| < 2^53.
    fn from_dyadic(m: i64, e: u32) -> Self;
    /// A float, converted exactly (every finite `f64` is a dyadic rational).
    ///
    /// # Panics
    /// If `v` is not finite.
    fn from_f64_exact(v: f64) -> Self;
    /// Nearest `f64` (for reports and for drawing random durations).
    fn to_f64(&self) -> f64;
    /// Exact rational value (for `f64`, the exact value of the float).
    ///
    /// # Panics
    /// If the `f64` is not finite.
    fn to_ratio(&self) -> BigRational;
    /// |x|.
    fn abs(&self) -> Self;
    /// ⌊x⌋ as an integer (saturating for `f64`).
    fn floor_i64(&self) -> i64;
    /// A total order (IEEE total order for `f64`).
    fn total_cmp(&self, other: &Self) -> Ordering;
    /// A time later than any event (∞ for `f64`, 2²⁰⁴⁸ for rationals): marks empty queue slots.
    fn far_future() -> Self;
    /// The tolerance `abs` for inexact types, 0 for exact ones.
    fn tolerance(abs: f64) -> Self {
        if Self::EXACT {
            Self::zero()
        } else {
            Self::from_f64_exact(abs)
        }
    }
    /// Whether the value is 0.
    fn is_zero_value(&self) -> bool {
        self.total_cmp(&Self::zero()) == Ordering::Equal
    }
    /// The first index of a least key among the slots whose bit is set in `present` (≠ 0):
    /// the event queue's rescan of a sparse part, visiting the present slots only.
    #[inline]
    fn argmin_present(keys: &[Self], present: u64) -> usize {
        let mut bits = present;
        let mut best = bits.trailing_zeros() as usize;
        bits &= bits - 1;
        while bits != 0 {
            let s = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            if keys[s] < keys[best] {
                best = s;
            }
        }
        best
    }
    /// The first index of a least key of `keys` (non-empty): the event queue's rescan of a
    /// dense part, whose absent slots hold [`Scalar::far_future`]. `f64` finds it without
    /// unpredictable branches: a tournament of selects unrolled for lengths up to 16, a scan
    /// beyond.
    #[inline]
    fn argmin(keys: &[Self]) -> usize {
        let mut best = 0;
        for (s, k) in keys.iter().enumerate().skip(1) {
            if *k < keys[best] {
                best = s;
            }
        }
        best
    }
    /// [`Scalar::argmin`] for keys of length `len` (≥ 1), chosen once: the event queue's
    /// dense part keeps it, so that a rescan need not ask the length again. Default:
    /// `argmin` itself.
    fn argmin_of_len(len: usize) -> fn(&[Self]) -> usize {
        let _ = len;
        Self::argmin
    }
    /// `base + slope·(t − t0)`, exactly `base` when `slope` = 0: an affine function of time
    /// (the engine's aveⁱ). `f64` computes both and takes one with `select_unpredictable`; on
    /// baseline x86-64, which has no conditional move for floats, LLVM still makes that a
    /// branch on the slope, and the branch-free forms measured cost more instructions than
    /// their fewer mispredictions save (benches/PERFORMANCE.md, rounds 20 and 27).
    #[inline]
    fn affine(base: &Self, slope: i64, t: &Self, t0: &Self) -> Self {
        if slope == 0 {
            base.clone()
        } else {
            base.clone() + Self::from_i64(slope) * (t.clone() - t0.clone())
        }
    }
    /// min(self, other).
    fn min_of(self, other: Self) -> Self {
        if other < self {
            other
        } else {
            self
        }
    }
    /// max(self, other).
    fn max_of(self, other: Self) -> Self {
        if other > self {
            other
        } else {
            self
        }
    }
}

impl Scalar for f64 {
    const EXACT: bool = false;
    #[inline]
    fn zero() -> Self {
        0.0
    }
    #[inline]
    fn one() -> Self {
        1.0
    }
    #[inline]
    fn from_i64(v: i64) -> Self {
        v as f64
    }
    fn from_ratio(r: &BigRational) -> Self {
        ratio_to_f64(r)
    }
    #[inline]
    fn from_dyadic(m: i64, e: u32) -> Self {
        // 2^-e built from its bits (no libm call; exact for e ≤ 1022).
        let scale = if e <= 1022 {
            f64::from_bits((1023 - e as u64) << 52)
        } else {
            (-(e as f64)).exp2()
        };
        (m as f64) * scale
    }
    fn from_f64_exact(v: f64) -> Self {
        assert!(v.is_finite(), "non-finite value {v}");
        v
    }
    #[inline]
    fn far_future() -> Self {
        f64::INFINITY
    }
    #[inline]
    fn affine(base: &Self, slope: i64, t: &Self, t0: &Self) -> Self {
        let moved = *base + (slope as f64) * (*t - *t0);
        std::hint::select_unpredictable(slope == 0, *base, moved)
    }
    #[inline]
    fn argmin(keys: &[Self]) -> usize {
        // The small queue's hot part holds one key per agent: up to 16, a tournament unrolled
        // for the length (the queue itself takes the function for its length once).
        Self::argmin_of_len(keys.len())(keys)
    }
    fn argmin_of_len(len: usize) -> fn(&[Self]) -> usize {
        match len {
            0 | 1 => |_| 0,
            2 => tournament::<2>,
            3 => tournament::<3>,
            4 => tournament::<4>,
            5 => tournament::<5>,
            6 => tournament::<6>,
            7 => tournament::<7>,
            8 => tournament::<8>,
            9 => tournament::<9>,
            10 => tournament::<10>,
            11 => tournament::<11>,
            12 => tournament::<12>,
            13 => tournament::<13>,
            14 => tournament::<14>,
            15 => tournament::<15>,
            16 => tournament::<16>,
            _ => argmin_scan,
        }
    }
    #[inline]
    fn argmin_present(keys: &[Self], present: u64) -> usize {
        // The same visit as the default, with the comparison selected rather than branched on
        // (which of the few present slots holds the least time is as random as the times).
        // (a slot is below 64, its bit's place: `% 64` is the slot, and tells the compiler that
        // it lies in the queue's array of 64 keys)
        let mut bits = present;
        let mut best = bits.trailing_zeros() as usize % 64;
        let mut best_key = keys[best];
        bits &= bits - 1;
        // The lowest slot left in `bits`, visited and taken out.
        let mut visit = |bits: &mut u64| {
            let s = bits.trailing_zeros() as usize % 64;
            *bits &= *bits - 1;
            let k = keys[s];
            let less = k < best_key;
            best = std::hint::select_unpredictable(less, s, best);
            best_key = std::hint::select_unpredictable(less, k, best_key);
        };
        // Two present slots per turn of the loop (the same visits, in the same order): one
        // per turn, the loop copied the least key and the bits between registers each time.
        while bits != 0 {
            visit(&mut bits);
            if bits == 0 {
                break;
            }
            visit(&mut bits);
        }
        best
    }
    #[inline]
    fn to_f64(&self) -> f64 {
        *self
    }
    fn to_ratio(&self) -> BigRational {
        BigRational::from_float(*self).expect("finite f64")
    }
    #[inline]
    fn abs(&self) -> Self {
        f64::abs(*self)
    }
    #[inline]
    fn floor_i64(&self) -> i64 {
        // Truncation is ⌊x⌋ for x ≥ 0 and avoids a libm call on baseline x86-64.
        if *self >= 0.0 {
            *self as i64
        } else {
            self.floor() as i64
        }
    }
    /// The default's `total_cmp(&0) == Equal`, which holds exactly for ±0.0 (`==`; NaN is
    /// not 0), without the ordering.
    #[inline]
    fn is_zero_value(&self) -> bool {
        *self == 0.0
    }
    #[inline]
    fn total_cmp(&self, other: &Self) -> Ordering {
        // -0.0 and 0.0 must compare equal so that ties are ties.
        if self == other {
            Ordering::Equal
        } else {
            f64::total_cmp(self, other)
        }
    }
}

/// f64's [`Scalar::argmin`] as a scan: strict < keeps the first of equal keys (cmov, no
/// unpredictable branch).
#[inline]
fn argmin_scan(keys: &[f64]) -> usize {
    let mut best = 0;
    let mut best_key = keys[0];
    for (s, &k) in keys.iter().enumerate().skip(1) {
        let less = k < best_key;
        best = std::hint::select_unpredictable(less, s, best);
        best_key = std::hint::select_unpredictable(less, k, best_key);
    }
    best
}

/// f64's [`Scalar::argmin`] for N keys (`keys.len()` = N) as a knock-out tournament: adjacent
/// winners meet, the right one going on only when its key is strictly less, so every match
/// keeps the first of equal keys, as the scan does (the left side's slots are the lower ones).
/// With N known the rounds unroll into ⌈log₂N⌉ levels of selects on values in registers,
/// N − 1 comparisons but a chain of ⌈log₂N⌉ instead of N − 1. On keys without NaN (a queue's
/// keys are event times or ∞) it returns what the scan returns.
#[inline(always)]
fn tournament<const N: usize>(keys: &[f64]) -> usize {
    let Ok(keys) = <&[f64; N]>::try_from(keys) else {
        debug_assert_eq!(keys.len(), N, "the caller matched on the length");
        return argmin_scan(keys);
    };
    let mut val = *keys;
    let mut at: [usize; N] = std::array::from_fn(|s| s);
    let mut len = N;
    while len > 1 {
        let half = len / 2;
        for j in 0..half {
            let (l, r) = (2 * j, 2 * j + 1);
            let less = val[r] < val[l];
            at[j] = std::hint::select_unpredictable(less, at[r], at[l]);
            val[j] = std::hint::select_unpredictable(less, val[r], val[l]);
        }
        if len % 2 == 1 {
            at[half] = at[len - 1];
            val[half] = val[len - 1];
        }
        len = half + len % 2;
    }
    at[0]
}

impl Scalar for BigRational {
    const EXACT: bool = true;
    fn zero() -> Self {
        Zero::zero()
    }
    fn one() -> Self {
        One::one()
    }
    fn from_i64(v: i64) -> Self {
        BigRational::from_integer(v.into())
    }
    fn from_ratio(r: &BigRational) -> Self {
        r.clone()
    }
    fn from_dyadic(m: i64, e: u32) -> Self {
        BigRational::new(BigInt::from(m), BigInt::one() << e as usize)
    }
    fn from_f64_exact(v: f64) -> Self {
        BigRational::from_float(v).expect("finite f64")
    }
    fn far_future() -> Self {
        BigRational::from_integer(BigInt::one() << 2048usize)
    }
    fn to_f64(&self) -> f64 {
        ratio_to_f64(self)
    }
    fn to_ratio(&self) -> BigRational {
        self.clone()
    }
    fn abs(&self) -> Self {
        Signed::abs(self)
    }
    fn floor_i64(&self) -> i64 {
        self.floor()
            .to_integer()
            .to_i64()
            .unwrap_or(if self.is_negative() {
                i64::MIN
            } else {
                i64::MAX
            })
    }
    fn total_cmp(&self, other: &Self) -> Ordering {
        self.cmp(other)
    }
}

/// The `f64` nearest to a rational (close enough for reporting; exact for dyadics).
pub fn ratio_to_f64(r: &BigRational) -> f64 {
    // The first case of `ratio_to_f64_by_bigint` for machine integers, without `BigInt`'s
    // general conversion: a value under 9·10¹⁵ < 2⁵³ in magnitude is the same `f64` whichever
    // way it is converted.
    if let (Some(n), Some(d)) = (r.numer().to_i64(), r.denom().to_i64()) {
        if n.unsigned_abs() < 9_000_000_000_000_000 && d.unsigned_abs() < 9_000_000_000_000_000 {
            return n as f64 / d as f64;
        }
    }
    ratio_to_f64_by_bigint(r)
}

/// [`ratio_to_f64`] for any size, through `BigInt`'s conversions.
fn ratio_to_f64_by_bigint(r: &BigRational) -> f64 {
    if let (Some(n), Some(d)) = (r.numer().to_f64(), r.denom().to_f64()) {
        if n.is_finite() && d.is_finite() && n.abs() < 9.0e15 && d < 9.0e15 {
            return n / d;
        }
    }
    // Scale so that numerator and denominator fit.
    let nb = r.numer().bits() as i64;
    let db = r.denom().bits() as i64;
    let shift = 60 - (nb - db);
    let scaled = if shift >= 0 {
        (r.numer() << shift as usize) / r.denom()
    } else {
        r.numer() / (r.denom() << (-shift) as usize)
    };
    scaled.to_f64().unwrap_or(f64::NAN) * (-(shift as f64)).exp2()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Numerators around the edges of the machine-integer paths (0, ±(9·10¹⁵ ± 1), ±2⁵³,
    /// i64's ends, past 64 bits) and a spread of others, over denominators of the same kinds.
    fn edge_ratios() -> Vec<BigRational> {
        let big = |v: i128| BigInt::from(v);
        let mut nums: Vec<BigInt> = [
            0i128,
            1,
            -1,
            8_999_999_999_999_999,
            9_000_000_000_000_000,
            -9_000_000_000_000_001,
            1 << 53,
            (1 << 53) + 1,
            -(1 << 53) - 1,
            i64::MAX as i128,
            i64::MIN as i128,
            i64::MIN as i128 - 1,
            1 << 70,
        ]
        .into_iter()
        .map(big)
        .collect();
        let mut x: u64 = 0x2545_F491_4F6C_DD1D;
        for _ in 0..300 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            nums.push(big((x as i64 >> (x % 64)) as i128));
        }
        let dens: Vec<BigInt> = [
            1i128,
            3,
            1000,
            8_999_999_999_999_999,
            9 << 50,
            1 << 53,
            1 << 64,
        ]
        .into_iter()
        .map(big)
        .collect();
        nums.iter()
            .flat_map(|p| {
                dens.iter()
                    .map(move |q| BigRational::new(p.clone(), q.clone()))
            })
            .collect()
    }

    #[test]
    fn machine_integer_conversion_is_the_bigint_one() {
        for r in edge_ratios() {
            // (`ratio_to_f64_by_bigint` is the function as it was before its machine-integer
            // case)
            let (fast, slow) = (ratio_to_f64(&r), ratio_to_f64_by_bigint(&r));
            assert_eq!(fast.to_bits(), slow.to_bits(), "{r}");
        }
    }

    /// `same_repr` is equality of (numerator, denominator) as stored, whether they fit in `i64`
    /// or not, reduced or not.
    #[test]
    fn same_repr_is_equality_of_the_stored_integers() {
        let rs = edge_ratios();
        let raw = |r: &BigRational, k: i64| {
            BigRational::new_raw(r.numer() * BigInt::from(k), r.denom() * BigInt::from(k))
        };
        let mut all: Vec<BigRational> = rs.iter().step_by(7).cloned().collect();
        all.extend(rs.iter().step_by(11).map(|r| raw(r, 2)));
        all.extend(rs.iter().step_by(13).map(|r| raw(r, 1 << 40)));
        for a in &all {
            for b in &all {
                let want = a.numer() == b.numer() && a.denom() == b.denom();
                assert_eq!(crate::exact::same_repr(a, b), want, "{a:?} {b:?}");
            }
        }
    }

    #[test]
    fn dyadics_are_exact_in_both() {
        let m = (1i64 << 53) - 1;
        assert_eq!(
            <f64 as Scalar>::from_dyadic(m, 53).to_ratio(),
            <BigRational as Scalar>::from_dyadic(m, 53)
        );
        assert_eq!(<f64 as Scalar>::from_dyadic(3, 2), 0.75);
    }

    #[test]
    fn conversions() {
        let r = BigRational::new(1.into(), 1000.into());
        assert_eq!(<f64 as Scalar>::from_ratio(&r), 0.001);
        assert_eq!(
            ratio_to_f64(&BigRational::new(1.into(), 3.into())),
            1.0 / 3.0
        );
        assert_eq!(
            <BigRational as Scalar>::floor_i64(&BigRational::new((-3).into(), 2.into())),
            -2
        );
        assert_eq!(Scalar::total_cmp(&-0.0f64, &0.0), Ordering::Equal);
    }

    /// f64's `is_zero_value` is the trait's definition, `total_cmp(&0) == Equal`.
    #[test]
    fn f64_zero_test_is_the_total_order_one() {
        let specials = [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            f64::from_bits(1),
            f64::from_bits(1 | 1 << 63),
            1.0,
            -1.0,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
            -f64::NAN,
        ];
        for x in specials {
            let by_order = Scalar::total_cmp(&x, &0.0) == Ordering::Equal;
            assert_eq!(Scalar::is_zero_value(&x), by_order, "{x:?}");
        }
    }

    /// f64's `argmin` (a tournament unrolled per length up to 16, a scan beyond), and the one
    /// `argmin_of_len` chooses for the length, pick what a plain scan picks: the first index of
    /// a least key, on keys with many ties, ±0 and ∞.
    #[test]
    fn f64_argmin_is_the_first_least_key() {
        use rand::{RngCore, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(6);
        for _ in 0..40_000 {
            let len = 1 + (rng.next_u64() % 20) as usize;
            let keys: Vec<f64> = (0..len)
                .map(|_| match rng.next_u64() % 5 {
                    0 => f64::INFINITY,
                    1 => -0.0,
                    2 => 0.0,
                    _ => (rng.next_u64() % 4) as f64 * 0.25,
                })
                .collect();
            let mut want = 0;
            for s in 1..len {
                if keys[s] < keys[want] {
                    want = s;
                }
            }
            assert_eq!(<f64 as Scalar>::argmin(&keys), want, "{keys:?}");
            assert_eq!(<f64 as Scalar>::argmin_of_len(len)(&keys), want, "{keys:?}");
        }
    }

    /// f64's branch-free `argmin_present` picks what a plain scan of the present slots picks:
    /// the first slot of a least key (ties by slot order), on keys with many ties.
    #[test]
    fn f64_argmin_present_is_the_first_least_present_key() {
        use rand::{RngCore, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let mut next = move || rng.next_u64();
        for _ in 0..20_000 {
            let len = 1 + (next() % 64) as usize;
            let keys: Vec<f64> = (0..len)
                .map(|_| match next() % 5 {
                    0 => f64::INFINITY,
                    1 => -0.0,
                    2 => 0.0,
                    _ => (next() % 7) as f64 * 0.25,
                })
                .collect();
            let mask = if len == 64 {
                u64::MAX
            } else {
                (1u64 << len) - 1
            };
            let present = next() & mask;
            if present == 0 {
                continue;
            }
            let mut want = None::<usize>;
            for s in (0..len).filter(|s| present >> s & 1 == 1) {
                if want.is_none_or(|w| keys[s] < keys[w]) {
                    want = Some(s);
                }
            }
            assert_eq!(
                <f64 as Scalar>::argmin_present(&keys, present),
                want.unwrap(),
                "{keys:?} {present:#b}"
            );
        }
    }
}
