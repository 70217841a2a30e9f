//! Dyadic numbers m·2^e with directed rounding: the ground of the certified interval
//! arithmetic ([`super::interval`]), the decimal printing ([`super::decimal`]) and the
//! elementary functions ([`super::elementary`]) of `exact`.
//!
//! # Guarantee
//!
//! Every [`Interval`] produced by this module is a closed interval
//! `[lo, hi]` of dyadic numbers (`m·2^e`, `m` a `BigInt`, `e` an `i64`) such
//! that `lo ≤ true value ≤ hi`, **always**: for every operation, the returned
//! interval contains the exact mathematical result of that operation applied
//! to *every* point of the input intervals. No `f64` is used on any certified
//! path; the only floating-point functions are the ones named `*_approx`,
//! which are for display and diagnostics only.
//!
//! # How
//!
//! * **Directed rounding.** [`Dyadic::round`] rounds a mantissa to at most
//!   `prec` significant bits toward −∞ ([`Round::Down`]) or +∞
//!   ([`Round::Up`]). Rounding is done on magnitudes (a `Down` rounding of a
//!   negative number rounds its magnitude up), never through the semantics
//!   of `>>` on negative `BigInt`s. Inexact quotients use a *sticky bit*
//!   (the exact value is known to lie strictly between two consecutive
//!   integers at a position below the rounding position), which yields the
//!   same directed rounding as the exact value.
//! * **No materialisation of huge alignments.** Additions whose operands
//!   differ enormously in magnitude (e.g. `1 + 2^(−10^10)`) and comparisons
//!   are decided from exponents and bit lengths first; only bounded-size
//!   integers are ever built.
//! * **Outward interval operations.** Lower endpoints are rounded down, upper
//!   endpoints rounded up; products and quotients take the extreme corners.
//! * **Rigorous series remainders.** `exp`, `ln`, `atanh`, `ln(1−p)` and
//!   `1 − e^y` are evaluated by truncated power series in interval arithmetic
//!   at a working precision with guard bits, and the truncation error is
//!   added as an explicit interval bounded by a geometric majorant of the
//!   tail (e.g. `|Σ_{j≥J} a^j/j!| ≤ 2|a|^J/J!` for `|a| ≤ 1/2`). Range
//!   reductions (`x = k·ln2 + r`, `x = y·2^t`) are carried out with certified
//!   enclosures of `ln 2` at enough extra precision to absorb the
//!   cancellation. Monotonicity is used to evaluate functions of intervals
//!   from their endpoints.
//!
//! Exponents are `i64`, so values as small as `2^(−1.4·10^10)` (e.g.
//! `exp(−10^10)`) are ordinary. Results whose binary exponent would leave
//! `±2^61` ([`EXP_LIMIT`]) are handled conservatively: underflowing
//! non-negative results of [`Interval::exp`] and [`Interval::powu`] become
//! `[0, 2^(−2^61)]` (still a valid enclosure); overflow panics. Exponent
//! arithmetic is checked everywhere and panics instead of wrapping.
//!
//! [`Dyadic::to_sci`] prints a dyadic number in decimal scientific notation
//! with directed rounding (the printed number is `≤` or `≥` the value, as
//! requested), far outside the `f64` range (e.g. `5.80051297447106156e-3704`).
#[allow(unused_imports)]
use super::decimal::*;
#[allow(unused_imports)]
use super::elementary::*;
#[allow(unused_imports)]
use super::interval::*;
use std::cmp::Ordering;

use num_bigint::{BigInt, BigUint, Sign};
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};

/// Direction of a directed rounding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Round {
    /// Toward −∞ (the result is `≤` the exact value).
    Down,
    /// Toward +∞ (the result is `≥` the exact value).
    Up,
}

impl Round {
    /// The opposite direction.
    pub fn flip(self) -> Round {
        match self {
            Round::Down => Round::Up,
            Round::Up => Round::Down,
        }
    }
}

/// Largest `|exponent|` for which [`Dyadic::to_rational`],
/// [`Dyadic::floor_to_bigint`] and [`Dyadic::ceil_to_bigint`] materialise the
/// value (`2^22`).
pub const MATERIALISE_LIMIT: i64 = 1 << 22;

/// Bound on binary exponents of results of [`Interval::exp`] and
/// [`Interval::powu`] (`2^61`). A non-negative result known to be below
/// `2^(−EXP_LIMIT)` is enclosed by `[0, 2^(−EXP_LIMIT)]`; a result above
/// `2^EXP_LIMIT` makes those functions panic.
pub const EXP_LIMIT: i64 = 1 << 61;

/// Smallest precision (in bits) used; smaller `prec` arguments are raised to
/// this value.
pub const MIN_PREC: u32 = 2;

/// Guard bits used by the transcendental functions.
pub(super) const GUARD: u32 = 24;

/// Powers `5^k` with `k` up to this bound are computed exactly when needed by
/// decimal conversion.
pub(super) const EXACT_POW10_LIMIT: u64 = 200_000;

pub(super) fn ck_add(a: i64, b: i64) -> i64 {
    a.checked_add(b)
        .expect("jamcheck::exact::enclosure: dyadic exponent overflow")
}

pub(super) fn ck_sub(a: i64, b: i64) -> i64 {
    a.checked_sub(b)
        .expect("jamcheck::exact::enclosure: dyadic exponent overflow")
}

pub(super) fn shift_amount(k: i64) -> usize {
    usize::try_from(k).expect("jamcheck::exact::enclosure: invalid shift amount")
}

pub(super) fn bitlen_u64(v: u64) -> u32 {
    64 - v.leading_zeros()
}

pub(super) fn clamp_prec(prec: u32) -> u32 {
    prec.max(MIN_PREC)
}

/// A dyadic number `m·2^e` with `m` a `BigInt` and `e` an `i64`.
///
/// Canonical form: `m` is odd, or `m == 0` and then `e == 0`. Equality, hashing
/// and ordering are therefore by value.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Dyadic {
    pub(super) mant: BigInt,
    pub(super) exp: i64,
}

/// Directed rounding of `±mag·2^exp` to `prec` bits. With `sticky`, the exact
/// magnitude lies strictly between `mag·2^exp` and `(mag+1)·2^exp`; this
/// requires `mag` to have more than `prec` bits, so that no representable
/// number lies in that open interval and rounding `(mag + 1/2)·2^exp` gives
/// the same result as rounding the exact value.
pub(super) fn round_mag(
    neg: bool,
    mag: BigUint,
    exp: i64,
    sticky: bool,
    prec: u32,
    dir: Round,
) -> Dyadic {
    let prec = u64::from(clamp_prec(prec));
    if mag.is_zero() {
        assert!(!sticky, "sticky rounding of a zero magnitude");
        return Dyadic::zero();
    }
    let (mag, exp) = if sticky {
        assert!(
            mag.bits() > prec,
            "sticky rounding needs more than prec bits"
        );
        ((mag << 1usize) + 1u32, ck_sub(exp, 1))
    } else {
        (mag, exp)
    };
    let b = mag.bits();
    if b <= prec {
        return Dyadic::from_sign_mag(neg, mag, exp);
    }
    let shift = b - prec;
    let inexact = mag.trailing_zeros().unwrap_or(0) < shift;
    let mut q = mag >> shift_amount(shift as i64);
    // Round the magnitude away from zero for Up on positives and Down on
    // negatives; toward zero otherwise.
    if inexact && ((dir == Round::Up) != neg) {
        q += 1u32;
    }
    Dyadic::from_sign_mag(neg, q, ck_add(exp, shift as i64))
}

pub(super) fn exact_mul(a: &Dyadic, b: &Dyadic) -> Dyadic {
    if a.is_zero() || b.is_zero() {
        return Dyadic::zero();
    }
    Dyadic::new(&a.mant * &b.mant, ck_add(a.exp, b.exp))
}

/// Exact sum; only used where the exponent gap is known to be bounded by the
/// operands' bit lengths.
pub(super) fn exact_sum(a: &Dyadic, b: &Dyadic) -> Dyadic {
    if a.is_zero() {
        return b.clone();
    }
    if b.is_zero() {
        return a.clone();
    }
    let e = a.exp.min(b.exp);
    let ma = &a.mant << shift_amount(a.exp - e);
    let mb = &b.mant << shift_amount(b.exp - e);
    Dyadic::new(ma + mb, e)
}

pub(super) fn cmp_mag(a: &Dyadic, b: &Dyadic) -> Ordering {
    match (a.is_zero(), b.is_zero()) {
        (true, true) => return Ordering::Equal,
        (true, false) => return Ordering::Less,
        (false, true) => return Ordering::Greater,
        _ => {}
    }
    let (ta, tb) = (a.top(), b.top());
    if ta != tb {
        return ta.cmp(&tb);
    }
    // Equal tops: the exponent gap is at most the larger bit length.
    let e = a.exp.min(b.exp);
    let ma = a.mant.magnitude() << shift_amount(a.exp - e);
    let mb = b.mant.magnitude() << shift_amount(b.exp - e);
    ma.cmp(&mb)
}

impl PartialOrd for Dyadic {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Dyadic {
    fn cmp(&self, other: &Self) -> Ordering {
        let (sa, sb) = (self.signum(), other.signum());
        if sa != sb {
            return sa.cmp(&sb);
        }
        if sa == 0 {
            return Ordering::Equal;
        }
        let c = cmp_mag(self, other);
        if sa > 0 {
            c
        } else {
            c.reverse()
        }
    }
}

impl Dyadic {
    /// The number 0.
    pub fn zero() -> Self {
        Dyadic {
            mant: BigInt::zero(),
            exp: 0,
        }
    }

    /// The number 1.
    pub fn one() -> Self {
        Dyadic {
            mant: BigInt::one(),
            exp: 0,
        }
    }

    /// The exact number `mant·2^exp`, normalised to canonical form.
    ///
    /// Panics if normalisation overflows the exponent.
    pub fn new(mant: BigInt, exp: i64) -> Self {
        match mant.trailing_zeros() {
            None => Self::zero(),
            Some(0) => Dyadic { mant, exp },
            Some(tz) => {
                let (sign, mag) = mant.into_parts();
                Dyadic {
                    mant: BigInt::from_biguint(sign, mag >> shift_amount(tz as i64)),
                    exp: ck_add(exp, tz as i64),
                }
            }
        }
    }

    pub(super) fn from_sign_mag(neg: bool, mag: BigUint, exp: i64) -> Self {
        let sign = if neg { Sign::Minus } else { Sign::Plus };
        Self::new(BigInt::from_biguint(sign, mag), exp)
    }

    /// The exact integer `v`.
    pub fn from_i64(v: i64) -> Self {
        Self::new(BigInt::from(v), 0)
    }

    /// The exact integer `v`.
    pub fn from_bigint(v: &BigInt) -> Self {
        Self::new(v.clone(), 0)
    }

    /// The (odd, or zero) mantissa `m` of `m·2^e`.
    pub fn mantissa(&self) -> &BigInt {
        &self.mant
    }

    /// The exponent `e` of `m·2^e` (0 for zero).
    pub fn exponent(&self) -> i64 {
        self.exp
    }

    /// −1, 0 or 1.
    pub fn signum(&self) -> i32 {
        match self.mant.sign() {
            Sign::Minus => -1,
            Sign::NoSign => 0,
            Sign::Plus => 1,
        }
    }

    /// Whether the value is 0.
    pub fn is_zero(&self) -> bool {
        self.mant.is_zero()
    }

    /// The absolute value (exact).
    pub fn abs(&self) -> Self {
        Dyadic {
            mant: self.mant.abs(),
            exp: self.exp,
        }
    }

    /// The negation (exact).
    pub fn neg(&self) -> Self {
        Dyadic {
            mant: -&self.mant,
            exp: self.exp,
        }
    }

    /// `e + bitlen(m)`: for nonzero values `2^(top−1) ≤ |x| < 2^top`.
    pub(super) fn top(&self) -> i64 {
        ck_add(self.exp, self.mant.bits() as i64)
    }

    /// Rounds to at most `prec` significant bits (`prec < 2` is treated as 2),
    /// toward −∞ for [`Round::Down`] and toward +∞ for [`Round::Up`].
    /// Values that already fit are returned unchanged.
    pub fn round(&self, prec: u32, dir: Round) -> Self {
        if self.mant.bits() <= u64::from(clamp_prec(prec)) {
            return self.clone();
        }
        round_mag(
            self.mant.is_negative(),
            self.mant.magnitude().clone(),
            self.exp,
            false,
            prec,
            dir,
        )
    }

    /// The exact product `self·2^k`.
    pub fn mul_pow2(&self, k: i64) -> Self {
        if self.is_zero() {
            return Self::zero();
        }
        Dyadic {
            mant: self.mant.clone(),
            exp: ck_add(self.exp, k),
        }
    }

    /// The exact value as a rational, or `None` if `|exponent| > 2^22`
    /// ([`MATERIALISE_LIMIT`]) so that the rational would be too big.
    pub fn to_rational(&self) -> Option<BigRational> {
        if self.exp.abs() > MATERIALISE_LIMIT {
            return None;
        }
        if self.exp >= 0 {
            Some(BigRational::from_integer(
                &self.mant << shift_amount(self.exp),
            ))
        } else {
            Some(BigRational::new(
                self.mant.clone(),
                BigInt::one() << shift_amount(-self.exp),
            ))
        }
    }

    /// Directed rounding of the rational `r` to `prec` bits.
    pub fn from_rational(r: &BigRational, prec: u32, dir: Round) -> Self {
        let n = Dyadic::from_bigint(r.numer());
        let d = Dyadic::from_bigint(r.denom());
        n.div_round(&d, prec, dir)
            .expect("a rational has a nonzero denominator")
    }

    /// `floor(self)` as an integer, or `None` if the exponent exceeds `2^22`.
    pub fn floor_to_bigint(&self) -> Option<BigInt> {
        self.to_integer(false)
    }

    /// `ceil(self)` as an integer, or `None` if the exponent exceeds `2^22`.
    pub fn ceil_to_bigint(&self) -> Option<BigInt> {
        self.to_integer(true)
    }

    pub(super) fn to_integer(&self, ceil: bool) -> Option<BigInt> {
        if self.exp > MATERIALISE_LIMIT {
            return None;
        }
        if self.is_zero() {
            return Some(BigInt::zero());
        }
        if self.exp >= 0 {
            return Some(&self.mant << shift_amount(self.exp));
        }
        // Canonical form: odd mantissa and negative exponent, so the value is
        // never an integer; q = floor(|x|).
        let k = self.exp.unsigned_abs();
        let mag = self.mant.magnitude();
        let q = if k >= mag.bits() {
            BigUint::zero()
        } else {
            mag >> shift_amount(k as i64)
        };
        let q = BigInt::from(q);
        let neg = self.mant.is_negative();
        Some(match (neg, ceil) {
            (false, false) => q,
            (false, true) => q + 1u32,
            (true, false) => -(q + 1u32),
            (true, true) => -q,
        })
    }

    /// `floor(log2 |x|)`, `None` for 0.
    pub fn log2_floor(&self) -> Option<i64> {
        if self.is_zero() {
            None
        } else {
            Some(self.top() - 1)
        }
    }

    /// An approximate `f64` value (underflows to ±0, overflows to ±∞).
    /// Not certified.
    pub fn to_f64_approx(&self) -> f64 {
        if self.is_zero() {
            return 0.0;
        }
        let mag = self.mant.magnitude();
        let shift = mag.bits().saturating_sub(64);
        let top = (mag >> shift_amount(shift as i64))
            .to_u64()
            .unwrap_or(u64::MAX);
        let f = top as f64;
        let e2 = self.exp.saturating_add(shift as i64);
        let v = if e2 > 1100 {
            f64::INFINITY
        } else if e2 < -1250 {
            0.0
        } else {
            let h = (e2 / 2) as i32;
            let r = e2 as i32 - h;
            f * 2f64.powi(h) * 2f64.powi(r)
        };
        if self.mant.is_negative() {
            -v
        } else {
            v
        }
    }

    /// `self + o` rounded to `prec` bits in direction `dir`.
    ///
    /// Operands far below the rounding position of the other are never
    /// aligned explicitly; a sticky correction gives the exact directed
    /// rounding.
    pub fn add_round(&self, o: &Dyadic, prec: u32, dir: Round) -> Dyadic {
        if self.is_zero() {
            return o.round(prec, dir);
        }
        if o.is_zero() {
            return self.round(prec, dir);
        }
        let precc = i64::from(clamp_prec(prec));
        let (x, y) = if self.top() >= o.top() {
            (self, o)
        } else {
            (o, self)
        };
        // Position P: x is a multiple of 2^(P+2), and representable numbers
        // near x at `prec` bits are multiples of 2^(P+1).
        let p = ck_sub(x.exp.min(x.top() - precc), 2);
        if y.top() <= p {
            // 0 < |y| < 2^P: x + y and x ± 2^(P−1) lie in the same open
            // interval (x, x ± 2^P), which contains no representable number.
            let shift = x.exp - (p - 1);
            let mut m = &x.mant << shift_amount(shift);
            if y.mant.is_negative() {
                m -= 1;
            } else {
                m += 1;
            }
            return Dyadic::new(m, p - 1).round(prec, dir);
        }
        exact_sum(x, y).round(prec, dir)
    }

    /// `self − o` rounded to `prec` bits in direction `dir`.
    pub fn sub_round(&self, o: &Dyadic, prec: u32, dir: Round) -> Dyadic {
        self.add_round(&o.neg(), prec, dir)
    }

    /// `self·o` rounded to `prec` bits in direction `dir`.
    pub fn mul_round(&self, o: &Dyadic, prec: u32, dir: Round) -> Dyadic {
        exact_mul(self, o).round(prec, dir)
    }

    /// `self / o` rounded to `prec` bits in direction `dir`; `None` if `o`
    /// is 0.
    pub fn div_round(&self, o: &Dyadic, prec: u32, dir: Round) -> Option<Dyadic> {
        if o.is_zero() {
            return None;
        }
        if self.is_zero() {
            return Some(Dyadic::zero());
        }
        let precc = i64::from(clamp_prec(prec));
        let neg = self.signum() != o.signum();
        let a = self.mant.magnitude();
        let b = o.mant.magnitude();
        let s = (precc + 2 + b.bits() as i64 - a.bits() as i64).max(0);
        let num = a << shift_amount(s);
        let (q, r) = num.div_rem(b);
        // bitlen(q) ≥ prec + 2, as round_mag's sticky mode requires.
        let exp = ck_sub(ck_sub(self.exp, o.exp), s);
        Some(round_mag(neg, q, exp, !r.is_zero(), prec, dir))
    }
}
