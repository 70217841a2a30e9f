//! Certified interval arithmetic on dyadic numbers with outward (directed)
//! rounding.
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

use std::cmp::Ordering;
use std::sync::Mutex;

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
const GUARD: u32 = 24;

/// Powers `5^k` with `k` up to this bound are computed exactly when needed by
/// decimal conversion.
const EXACT_POW10_LIMIT: u64 = 200_000;

fn ck_add(a: i64, b: i64) -> i64 {
    a.checked_add(b)
        .expect("jamcheck::exact::enclosure: dyadic exponent overflow")
}

fn ck_sub(a: i64, b: i64) -> i64 {
    a.checked_sub(b)
        .expect("jamcheck::exact::enclosure: dyadic exponent overflow")
}

fn shift_amount(k: i64) -> usize {
    usize::try_from(k).expect("jamcheck::exact::enclosure: invalid shift amount")
}

fn bitlen_u64(v: u64) -> u32 {
    64 - v.leading_zeros()
}

fn clamp_prec(prec: u32) -> u32 {
    prec.max(MIN_PREC)
}

/// A dyadic number `m·2^e` with `m` a `BigInt` and `e` an `i64`.
///
/// Canonical form: `m` is odd, or `m == 0` and then `e == 0`. Equality, hashing
/// and ordering are therefore by value.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Dyadic {
    mant: BigInt,
    exp: i64,
}

/// Directed rounding of `±mag·2^exp` to `prec` bits. With `sticky`, the exact
/// magnitude lies strictly between `mag·2^exp` and `(mag+1)·2^exp`; this
/// requires `mag` to have more than `prec` bits, so that no representable
/// number lies in that open interval and rounding `(mag + 1/2)·2^exp` gives
/// the same result as rounding the exact value.
fn round_mag(neg: bool, mag: BigUint, exp: i64, sticky: bool, prec: u32, dir: Round) -> Dyadic {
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

fn exact_mul(a: &Dyadic, b: &Dyadic) -> Dyadic {
    if a.is_zero() || b.is_zero() {
        return Dyadic::zero();
    }
    Dyadic::new(&a.mant * &b.mant, ck_add(a.exp, b.exp))
}

/// Exact sum; only used where the exponent gap is known to be bounded by the
/// operands' bit lengths.
fn exact_sum(a: &Dyadic, b: &Dyadic) -> Dyadic {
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

fn cmp_mag(a: &Dyadic, b: &Dyadic) -> Ordering {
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

    fn from_sign_mag(neg: bool, mag: BigUint, exp: i64) -> Self {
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
    fn top(&self) -> i64 {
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

    fn to_integer(&self, ceil: bool) -> Option<BigInt> {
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

    /// Decimal scientific representation with exactly `digits` significant
    /// digits (`digits = 0` is treated as 1), rounded in direction `dir`:
    /// for [`Round::Down`] the printed number is `≤ self`, for [`Round::Up`]
    /// it is `≥ self` (rigorously; for negative numbers `Down` means more
    /// negative). Format: optional `-`, mantissa in `[1, 10)`, `e`, decimal
    /// exponent (also `e0`), e.g. `"1.99800199800199800e-4"`, `"-3.5e2"`;
    /// zero prints as `"0"`.
    pub fn to_sci(&self, digits: usize, dir: Round) -> String {
        if self.is_zero() {
            return "0".to_string();
        }
        let digits = digits.max(1);
        let neg = self.signum() < 0;
        let up = (dir == Round::Up) != neg;
        let a = self.abs();
        let e10 = floor_log10(&a);
        let (d, e10) = sci_mantissa(&a, e10, digits, up);
        let s = d.to_string();
        debug_assert_eq!(s.len(), digits);
        let mut out = String::with_capacity(digits + 24);
        if neg {
            out.push('-');
        }
        out.push_str(&s[..1]);
        if digits > 1 {
            out.push('.');
            out.push_str(&s[1..]);
        }
        out.push('e');
        out.push_str(&e10.to_string());
        out
    }
}

/// Exact comparison of `a > 0` with `10^c`.
fn cmp_pow10(a: &Dyadic, c: i64) -> Ordering {
    let g = u32::try_from(c.unsigned_abs()).expect("decimal exponent too large");
    let five = BigInt::from(5u32).pow(g);
    if c >= 0 {
        a.cmp(&Dyadic::new(five, c))
    } else {
        // a < 10^c  ⟺  a·5^g < 2^c.
        Dyadic::new(&a.mant * five, a.exp).cmp(&Dyadic::new(BigInt::one(), c))
    }
}

/// `floor(log10 a)` for `a > 0`, decided rigorously.
fn floor_log10(a: &Dyadic) -> i64 {
    let l2 = a.log2_floor().expect("nonzero");
    let mut w = 64 + bitlen_u64(l2.unsigned_abs());
    loop {
        let l = Interval::point(a.clone())
            .log10(w)
            .expect("log10 of a positive number");
        let fl =
            l.lo.floor_to_bigint()
                .and_then(|v| v.to_i64())
                .expect("decimal exponent fits i64");
        let fh =
            l.hi.floor_to_bigint()
                .and_then(|v| v.to_i64())
                .expect("decimal exponent fits i64");
        if fl == fh {
            return fl;
        }
        let size = fh.unsigned_abs();
        let feasible =
            size <= EXACT_POW10_LIMIT.max(a.mant.bits()) || (w >= 4096 && size <= 10_000_000);
        if fh == fl + 1 && feasible {
            return if cmp_pow10(a, fh) == Ordering::Less {
                fl
            } else {
                fh
            };
        }
        w = w.saturating_mul(2);
    }
}

/// `floor(a·10^f)` (or `ceil` when `up`), exactly.
fn scaled_int_exact(a: &Dyadic, f: i64, up: bool) -> BigInt {
    let g = u32::try_from(f.unsigned_abs()).expect("decimal exponent too large");
    if f >= 0 {
        let v = Dyadic::new(&a.mant * BigInt::from(5u32).pow(g), ck_add(a.exp, f));
        let r = if up {
            v.ceil_to_bigint()
        } else {
            v.floor_to_bigint()
        };
        r.expect("scaled mantissa is small")
    } else {
        let five = BigUint::from(5u32).pow(g);
        let m = a.mant.magnitude().clone();
        let sh = ck_add(a.exp, f);
        let (n, d) = if sh >= 0 {
            (m << shift_amount(sh), five)
        } else {
            (m, five << shift_amount(-sh))
        };
        let (q, r) = n.div_rem(&d);
        let q = if up && !r.is_zero() { q + 1u32 } else { q };
        BigInt::from(q)
    }
}

/// `floor(a·10^f)` (or `ceil`), via certified enclosures of `a·10^f` at
/// increasing precision until floor/ceil of both endpoints agree.
fn scaled_int_approx(a: &Dyadic, f: i64, digits: usize, up: bool) -> BigInt {
    let g = BigUint::from(f.unsigned_abs());
    let dg = u32::try_from(digits)
        .unwrap_or(u32::MAX / 8)
        .min(u32::MAX / 8);
    let mut w = dg * 4 + 64 + 2 * bitlen_u64(f.unsigned_abs());
    loop {
        let p = Interval::from_i64(10).powu(&g, w);
        let x = Interval::point(a.clone());
        let y = if f > 0 {
            x.mul(&p, w)
        } else {
            x.div(&p, w).expect("10^g > 0")
        };
        let (l, h) = if up {
            (y.lo.ceil_to_bigint(), y.hi.ceil_to_bigint())
        } else {
            (y.lo.floor_to_bigint(), y.hi.floor_to_bigint())
        };
        let l = l.expect("scaled mantissa is small");
        let h = h.expect("scaled mantissa is small");
        if l == h {
            return l;
        }
        if w > 1 << 16 {
            return scaled_int_exact(a, f, up);
        }
        w *= 2;
    }
}

/// Decimal mantissa `D ∈ [10^(digits−1), 10^digits)` and exponent for `a > 0`
/// with `floor(log10 a) = e10`.
fn sci_mantissa(a: &Dyadic, e10: i64, digits: usize, up: bool) -> (BigInt, i64) {
    let dg = i64::try_from(digits).expect("digits fits i64");
    let f = ck_sub(ck_sub(dg, 1), e10);
    let d = if f.unsigned_abs() <= EXACT_POW10_LIMIT.max(a.mant.bits()) {
        scaled_int_exact(a, f, up)
    } else {
        scaled_int_approx(a, f, digits, up)
    };
    let ten_d = BigInt::from(10u32).pow(u32::try_from(digits).expect("digits fits u32"));
    if d == ten_d {
        (ten_d / 10u32, e10 + 1)
    } else {
        assert!(
            d >= &ten_d / 10u32 && d < ten_d,
            "decimal mantissa out of range"
        );
        (d, e10)
    }
}

/// A closed interval `[lo, hi]` of dyadic numbers, guaranteed to contain a
/// real number (the exact result of the computation that produced it).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Interval {
    lo: Dyadic,
    hi: Dyadic,
}

impl Interval {
    /// The interval `[lo, hi]`.
    ///
    /// # Panics
    /// Panics if `lo > hi`.
    pub fn new(lo: Dyadic, hi: Dyadic) -> Self {
        assert!(lo <= hi, "Interval::new: lo > hi");
        Interval { lo, hi }
    }

    fn raw(lo: Dyadic, hi: Dyadic) -> Self {
        debug_assert!(lo <= hi);
        Interval { lo, hi }
    }

    /// The point interval `[x, x]`.
    pub fn point(x: Dyadic) -> Self {
        Interval {
            lo: x.clone(),
            hi: x,
        }
    }

    /// `[0, 0]`.
    pub fn zero() -> Self {
        Self::point(Dyadic::zero())
    }

    /// `[1, 1]`.
    pub fn one() -> Self {
        Self::point(Dyadic::one())
    }

    /// The exact integer `v` as a point interval.
    pub fn from_i64(v: i64) -> Self {
        Self::point(Dyadic::from_i64(v))
    }

    /// Enclosure of the rational `r`: a point interval when `r` is dyadic with
    /// at most `prec` significant bits, else `[r rounded down, r rounded up]`.
    pub fn from_rational(r: &BigRational, prec: u32) -> Self {
        Interval {
            lo: Dyadic::from_rational(r, prec, Round::Down),
            hi: Dyadic::from_rational(r, prec, Round::Up),
        }
    }

    /// Enclosure of the integer `v` at `prec` bits (a point when it fits).
    pub fn from_bigint(v: &BigInt, prec: u32) -> Self {
        let d = Dyadic::from_bigint(v);
        Interval {
            lo: d.round(prec, Round::Down),
            hi: d.round(prec, Round::Up),
        }
    }

    /// The lower endpoint.
    pub fn lo(&self) -> &Dyadic {
        &self.lo
    }

    /// The upper endpoint.
    pub fn hi(&self) -> &Dyadic {
        &self.hi
    }

    /// Whether `lo ≤ x ≤ hi`.
    pub fn contains(&self, x: &Dyadic) -> bool {
        &self.lo <= x && x <= &self.hi
    }

    /// Whether `lo ≤ r ≤ hi`, compared exactly.
    pub fn contains_rational(&self, r: &BigRational) -> bool {
        cmp_dyadic_rational(&self.lo, r) != Ordering::Greater
            && cmp_dyadic_rational(&self.hi, r) != Ordering::Less
    }

    /// Whether `lo == hi`.
    pub fn is_point(&self) -> bool {
        self.lo == self.hi
    }

    /// Whether `lo ≤ 0 ≤ hi`.
    pub fn contains_zero(&self) -> bool {
        self.lo.signum() <= 0 && self.hi.signum() >= 0
    }

    /// Rounds the endpoints outward to `prec` bits.
    pub fn round_out(&self, prec: u32) -> Self {
        Interval {
            lo: self.lo.round(prec, Round::Down),
            hi: self.hi.round(prec, Round::Up),
        }
    }

    /// The exact product `self·2^k`.
    pub fn mul_pow2(&self, k: i64) -> Self {
        Interval {
            lo: self.lo.mul_pow2(k),
            hi: self.hi.mul_pow2(k),
        }
    }

    /// `max(|lo|, |hi|)`.
    pub fn mag_hi(&self) -> Dyadic {
        let (a, b) = (self.lo.abs(), self.hi.abs());
        if a >= b {
            a
        } else {
            b
        }
    }

    /// `{x + y}` enclosure, endpoints rounded outward to `prec` bits.
    pub fn add(&self, o: &Self, prec: u32) -> Self {
        Interval::raw(
            self.lo.add_round(&o.lo, prec, Round::Down),
            self.hi.add_round(&o.hi, prec, Round::Up),
        )
    }

    /// `{x − y}` enclosure, endpoints rounded outward to `prec` bits.
    pub fn sub(&self, o: &Self, prec: u32) -> Self {
        Interval::raw(
            self.lo.sub_round(&o.hi, prec, Round::Down),
            self.hi.sub_round(&o.lo, prec, Round::Up),
        )
    }

    /// `{x·y}` enclosure for operands of any signs.
    pub fn mul(&self, o: &Self, prec: u32) -> Self {
        if self.lo.signum() >= 0 && o.lo.signum() >= 0 {
            return Interval::raw(
                self.lo.mul_round(&o.lo, prec, Round::Down),
                self.hi.mul_round(&o.hi, prec, Round::Up),
            );
        }
        if self.is_point() && o.is_point() {
            let p = exact_mul(&self.lo, &o.lo);
            return Interval::raw(p.round(prec, Round::Down), p.round(prec, Round::Up));
        }
        let prods = [
            exact_mul(&self.lo, &o.lo),
            exact_mul(&self.lo, &o.hi),
            exact_mul(&self.hi, &o.lo),
            exact_mul(&self.hi, &o.hi),
        ];
        let mn = prods.iter().min().expect("four products");
        let mx = prods.iter().max().expect("four products");
        Interval::raw(mn.round(prec, Round::Down), mx.round(prec, Round::Up))
    }

    /// `{x²}` enclosure (tighter than `mul(self, self)` for intervals
    /// containing 0).
    pub fn sqr(&self, prec: u32) -> Self {
        if self.lo.signum() >= 0 {
            Interval::raw(
                self.lo.mul_round(&self.lo, prec, Round::Down),
                self.hi.mul_round(&self.hi, prec, Round::Up),
            )
        } else if self.hi.signum() <= 0 {
            Interval::raw(
                self.hi.mul_round(&self.hi, prec, Round::Down),
                self.lo.mul_round(&self.lo, prec, Round::Up),
            )
        } else {
            let m = self.mag_hi();
            Interval::raw(Dyadic::zero(), m.mul_round(&m, prec, Round::Up))
        }
    }

    /// `{x / y}` enclosure; `None` if `o` contains 0.
    pub fn div(&self, o: &Self, prec: u32) -> Option<Self> {
        if o.contains_zero() {
            return None;
        }
        if o.is_point() {
            let d = &o.lo;
            let (a, b) = if d.signum() > 0 {
                (&self.lo, &self.hi)
            } else {
                (&self.hi, &self.lo)
            };
            return Some(Interval::raw(
                a.div_round(d, prec, Round::Down)?,
                b.div_round(d, prec, Round::Up)?,
            ));
        }
        let mut lo: Option<Dyadic> = None;
        let mut hi: Option<Dyadic> = None;
        for a in [&self.lo, &self.hi] {
            for b in [&o.lo, &o.hi] {
                let dn = a.div_round(b, prec, Round::Down)?;
                let up = a.div_round(b, prec, Round::Up)?;
                lo = Some(match lo {
                    None => dn,
                    Some(l) => l.min(dn),
                });
                hi = Some(match hi {
                    None => up,
                    Some(h) => h.max(up),
                });
            }
        }
        Some(Interval::raw(lo?, hi?))
    }

    fn div_small(&self, j: u64, prec: u32) -> Self {
        let d = Interval::from_i64(i64::try_from(j).expect("small divisor"));
        self.div(&d, prec).expect("nonzero divisor")
    }

    /// `{−x}` (exact).
    pub fn neg(&self) -> Self {
        Interval {
            lo: self.hi.neg(),
            hi: self.lo.neg(),
        }
    }

    /// `{|x|}` (exact).
    pub fn abs(&self) -> Self {
        if self.lo.signum() >= 0 {
            self.clone()
        } else if self.hi.signum() <= 0 {
            self.neg()
        } else {
            Interval::raw(Dyadic::zero(), self.mag_hi())
        }
    }

    /// `{1/x}` enclosure; `None` if `self` contains 0.
    pub fn recip(&self, prec: u32) -> Option<Self> {
        Interval::one().div(self, prec)
    }

    /// `{x^n}` enclosure for `n ≥ 0` (`x^0 = 1`, also for `x = 0`), any sign
    /// of `x`, by binary powering with directed rounding at
    /// `prec + bitlen(n) + 16` bits, so the relative error stays about
    /// `2^(−prec)` even for `n` with thousands of digits.
    ///
    /// Non-negative results below `2^(−2^61)` give the enclosure
    /// `[0, 2^(−2^61)]`.
    ///
    /// # Panics
    /// Panics if the result exceeds `2^(2^61)` ([`EXP_LIMIT`]).
    pub fn powu(&self, n: &BigUint, prec: u32) -> Self {
        if n.is_zero() {
            return Interval::one();
        }
        let odd = n.bit(0);
        let d = Round::Down;
        let u = Round::Up;
        if self.lo.signum() >= 0 {
            return Interval::raw(pow_dir(&self.lo, n, prec, d), pow_dir(&self.hi, n, prec, u));
        }
        if self.hi.signum() <= 0 {
            let small = self.hi.abs();
            let big = self.lo.abs();
            return if odd {
                Interval::raw(
                    pow_dir(&big, n, prec, u).neg(),
                    pow_dir(&small, n, prec, d).neg(),
                )
            } else {
                Interval::raw(pow_dir(&small, n, prec, d), pow_dir(&big, n, prec, u))
            };
        }
        let neg_part = pow_dir(&self.lo.abs(), n, prec, u);
        let pos_part = pow_dir(&self.hi, n, prec, u);
        if odd {
            Interval::raw(neg_part.neg(), pos_part)
        } else {
            Interval::raw(Dyadic::zero(), neg_part.max(pos_part))
        }
    }

    /// `{e^x}` enclosure for any argument (e.g. `−10^10`, whose result is
    /// about `2^(−1.44·10^10)`). Arguments `≤ −2^61` give
    /// `[0, 2^(−2^61)]`.
    ///
    /// # Panics
    /// Panics if `hi ≥ 2^61` (the result would exceed `2^(2^61)`).
    pub fn exp(&self, prec: u32) -> Self {
        let w = clamp_prec(prec) + GUARD;
        let lo_enc = exp_point(&self.lo, w);
        let hi = if self.is_point() {
            lo_enc.hi
        } else {
            exp_point(&self.hi, w).hi
        };
        Interval::raw(lo_enc.lo, hi).round_out(prec)
    }

    /// `{ln x}` enclosure; `None` unless `lo > 0`.
    pub fn ln(&self, prec: u32) -> Option<Self> {
        if self.lo.signum() <= 0 {
            return None;
        }
        let w = clamp_prec(prec) + GUARD;
        let (lo, hi) = if self.is_point() {
            let l = ln_point(&self.lo, w);
            (l.lo, l.hi)
        } else {
            (ln_point(&self.lo, w).lo, ln_point(&self.hi, w).hi)
        };
        Some(Interval::raw(lo, hi).round_out(prec))
    }

    /// `{log10 x}` enclosure; `None` unless `lo > 0`.
    pub fn log10(&self, prec: u32) -> Option<Self> {
        let w = clamp_prec(prec) + 8;
        let l = self.ln(w)?;
        let l10 = ln10(w + 8);
        Some(l.div(&l10, w)?.round_out(prec))
    }

    /// `{ln(1 − p)}` enclosure for `p ⊂ [0, 1)`; `None` otherwise. Accurate in
    /// relative terms even for tiny `p` (e.g. `10^(−3703)`): for `p ≤ 1/2` it
    /// sums `−Σ p^j/j` with a rigorous remainder, else it takes `ln` of the
    /// exactly computed `1 − p`.
    pub fn ln_one_minus(p: &Interval, prec: u32) -> Option<Self> {
        if p.lo.signum() < 0 || p.hi >= Dyadic::one() {
            return None;
        }
        let w = clamp_prec(prec) + GUARD;
        // ln(1 − p) is decreasing in p.
        let lo = ln1m_point(&p.hi, w).lo;
        let hi = ln1m_point(&p.lo, w).hi;
        Some(Interval::raw(lo, hi).round_out(prec))
    }

    /// `{1 − e^y}` enclosure, accurate in relative terms for tiny `|y|`
    /// (series `−Σ_{j≥1} y^j/j!` with rigorous remainder for `|y| < 1/2`,
    /// else `1 − exp(y)`).
    pub fn one_minus_exp(y: &Interval, prec: u32) -> Self {
        let w = clamp_prec(prec) + GUARD;
        // 1 − e^y is decreasing in y.
        let lo = ome_point(&y.hi, w).lo;
        let hi = ome_point(&y.lo, w).hi;
        Interval::raw(lo, hi).round_out(prec)
    }

    /// Enclosure of `{min(x, y) : x ∈ a, y ∈ b}`.
    pub fn min_of(a: &Self, b: &Self) -> Self {
        Interval::raw(
            a.lo.clone().min(b.lo.clone()),
            a.hi.clone().min(b.hi.clone()),
        )
    }

    /// Enclosure of `{max(x, y) : x ∈ a, y ∈ b}`.
    pub fn max_of(a: &Self, b: &Self) -> Self {
        Interval::raw(
            a.lo.clone().max(b.lo.clone()),
            a.hi.clone().max(b.hi.clone()),
        )
    }

    /// The smallest interval containing both.
    pub fn hull(&self, o: &Self) -> Self {
        Interval::raw(
            self.lo.clone().min(o.lo.clone()),
            self.hi.clone().max(o.hi.clone()),
        )
    }

    /// Approximately `(hi − lo)/|mid|` (not certified): 0 for a point, `∞` if
    /// the interval contains 0 and is not a point.
    pub fn rel_width_approx(&self) -> f64 {
        if self.is_point() {
            return 0.0;
        }
        if self.contains_zero() {
            return f64::INFINITY;
        }
        let width = self.hi.sub_round(&self.lo, 64, Round::Up);
        let mid = self.lo.add_round(&self.hi, 64, Round::Down).abs();
        width
            .mul_pow2(1)
            .div_round(&mid, 64, Round::Up)
            .map(|d| d.to_f64_approx())
            .unwrap_or(f64::INFINITY)
    }

    /// Approximate midpoint as `f64` (not certified; may under/overflow).
    pub fn mid_approx(&self) -> f64 {
        self.lo
            .add_round(&self.hi, 64, Round::Down)
            .mul_pow2(-1)
            .to_f64_approx()
    }

    /// `lo.to_sci(digits, Round::Down)`: a decimal lower bound.
    pub fn sci_lo(&self, digits: usize) -> String {
        self.lo.to_sci(digits, Round::Down)
    }

    /// `hi.to_sci(digits, Round::Up)`: a decimal upper bound.
    pub fn sci_hi(&self, digits: usize) -> String {
        self.hi.to_sci(digits, Round::Up)
    }
}

/// Exact comparison of a dyadic with a rational.
fn cmp_dyadic_rational(d: &Dyadic, r: &BigRational) -> Ordering {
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
fn pow_dir(x: &Dyadic, n: &BigUint, prec: u32, dir: Round) -> Dyadic {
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
fn inv_ln2_approx() -> Dyadic {
    Dyadic::new(BigInt::from(0xb8aa_3b29_5c17_f0bb_u64), -63)
}

fn negligible(bound: &Dyadic, reference: &Dyadic, w: u32) -> bool {
    match (bound.log2_floor(), reference.log2_floor()) {
        (None, _) => true,
        (Some(b), Some(r)) => b < r - i64::from(w) - 4,
        (Some(b), None) => b < -2 * i64::from(w) - 4,
    }
}

/// `Σ_{j≥0} a^j/j!` for `|a| ≤ 1/4`, with remainder `|tail| ≤ 2|a|^J/J!`.
fn exp_series(a: &Interval, w: u32) -> Interval {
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
fn atanh_series(z: &Interval, w: u32) -> Interval {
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
fn ln1m_series(q: &Interval, w: u32) -> Interval {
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
fn expm1_series(y: &Interval, w: u32) -> Interval {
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

fn isqrt_u32(v: u32) -> u32 {
    let mut r = 0u32;
    while (r + 1).saturating_mul(r + 1) <= v {
        r += 1;
    }
    r
}

/// Enclosure of `e^x` for a point `x`, working precision `w` (not rounded to
/// a final precision).
fn exp_point(x: &Dyadic, w: u32) -> Interval {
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
fn ln_point(x: &Dyadic, w: u32) -> Interval {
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
fn ln1m_point(q: &Dyadic, w: u32) -> Interval {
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
fn ome_point(y: &Dyadic, w: u32) -> Interval {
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
static CONST_CACHE: Mutex<Option<(u32, Interval, Interval)>> = Mutex::new(None);

fn ln2_raw(w: u32) -> Interval {
    let z = Interval::from_rational(&BigRational::new(BigInt::one(), BigInt::from(3)), w + 8);
    // ln 2 = 2·atanh(1/3).
    atanh_series(&z, w + 8).mul_pow2(1).round_out(w)
}

fn ln10_raw(w: u32) -> Interval {
    // ln 10 = 3·ln 2 + ln(5/4) = 3·ln 2 + 2·atanh(1/9).
    let l2 = ln2_raw(w + 4);
    let z = Interval::from_rational(&BigRational::new(BigInt::one(), BigInt::from(9)), w + 8);
    let a = atanh_series(&z, w + 8).mul_pow2(1);
    l2.mul(&Interval::from_i64(3), w + 8)
        .add(&a, w + 8)
        .round_out(w)
}

fn constants(prec: u32) -> (Interval, Interval) {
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

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;
    use std::time::Instant;

    /// Parses a decimal string ("-12.34", "5.8e-3704") into an exact rational.
    fn dec(s: &str) -> BigRational {
        let s = s.trim();
        let (neg, s) = match s.strip_prefix('-') {
            Some(r) => (true, r),
            None => (false, s),
        };
        let (mant, exp) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], s[i + 1..].parse::<i64>().unwrap()),
            None => (s, 0),
        };
        let (ip, fp) = match mant.find('.') {
            Some(i) => (&mant[..i], &mant[i + 1..]),
            None => (mant, ""),
        };
        let digits: BigInt = format!("{ip}{fp}").parse().unwrap();
        let e = exp - fp.len() as i64;
        let ten = BigInt::from(10);
        let r = if e >= 0 {
            BigRational::from_integer(digits * ten.pow(e as u32))
        } else {
            BigRational::new(digits, ten.pow((-e) as u32))
        };
        if neg {
            -r
        } else {
            r
        }
    }

    fn rat(n: i64, d: i64) -> BigRational {
        BigRational::new(BigInt::from(n), BigInt::from(d))
    }

    /// Asserts that `iv` contains `[L − δ, L + δ]` with `δ = |L|·10^(−rel)`,
    /// where the literal `L` is known to be within `δ` of the true value.
    fn assert_encloses(iv: &Interval, lit: &str, rel: u32) {
        let l = dec(lit);
        let delta = l.abs() / BigRational::from_integer(BigInt::from(10).pow(rel));
        assert!(
            iv.contains_rational(&(&l - &delta)) && iv.contains_rational(&(&l + &delta)),
            "{iv:?} does not enclose {lit}"
        );
    }

    /// Approximately −log2 of the relative width.
    fn rel_bits(iv: &Interval) -> i64 {
        let width = iv.hi().sub_round(iv.lo(), 64, Round::Up);
        if width.is_zero() {
            return i64::MAX;
        }
        let m = iv.lo().abs().min(iv.hi().abs());
        m.log2_floor().unwrap() - width.log2_floor().unwrap() - 1
    }

    const LN2: &str = "0.6931471805599453094172321214581765680755001343602552541206800094933936219696947156058633269964186875420014810205706857336855202358";
    const LN10: &str = "2.302585092994045684017991454684364207601101488628772976033327900967572609677352480235997205089598298341967784042286248633409525465";
    const E: &str = "2.718281828459045235360287471352662497757247093699959574966967627724076630353547594571382178525166427427466391932003059921817413597";
    const INV_E: &str = "0.3678794411714423215955237701614608674458111310317678345078368016974614957448998033571472743459196437466273252768439952082469757928";
    const LOG10_2: &str = "0.3010299956639811952137388947244930267681898814621085413104274611271081892744245094869272521181861720406844771914309953790947678811";

    #[test]
    fn constants_enclose_and_are_tight() {
        // Literals: Python `decimal` at 130 digits (ln, exp, log10).
        for &prec in &[64u32, 128, 300] {
            let checks: Vec<(Interval, &str)> = vec![
                (ln2(prec), LN2),
                (ln10(prec), LN10),
                (Interval::one().exp(prec), E),
                (Interval::from_i64(-1).exp(prec), INV_E),
                (Interval::from_i64(10).ln(prec).unwrap(), LN10),
                (Interval::from_i64(2).log10(prec).unwrap(), LOG10_2),
                (Interval::from_i64(2).ln(prec).unwrap(), LN2),
            ];
            for (iv, lit) in checks {
                assert_encloses(&iv, lit, 125);
                assert!(rel_bits(&iv) >= i64::from(prec) - 16, "{prec}: {iv:?}");
            }
        }
    }

    #[test]
    fn directed_rounding_of_round() {
        let five = Dyadic::from_i64(5);
        assert_eq!(five.round(2, Round::Down), Dyadic::from_i64(4));
        assert_eq!(five.round(2, Round::Up), Dyadic::from_i64(6));
        let m5 = Dyadic::from_i64(-5);
        assert_eq!(m5.round(2, Round::Down), Dyadic::from_i64(-6));
        assert_eq!(m5.round(2, Round::Up), Dyadic::from_i64(-4));
        let m7 = Dyadic::from_i64(-7);
        assert_eq!(m7.round(2, Round::Down), Dyadic::from_i64(-8));
        assert_eq!(m7.round(2, Round::Up), Dyadic::from_i64(-6));
        // Exact values are unchanged.
        assert_eq!(
            Dyadic::from_i64(-6).round(2, Round::Down),
            Dyadic::from_i64(-6)
        );
        // Canonical form.
        let d = Dyadic::new(BigInt::from(-12), 3);
        assert_eq!(d.mantissa(), &BigInt::from(-3));
        assert_eq!(d.exponent(), 5);
        assert_eq!(Dyadic::new(BigInt::zero(), 17), Dyadic::zero());
        assert_eq!(Dyadic::zero().exponent(), 0);
        // from_rational of a negative non-dyadic.
        let r = rat(-1, 3);
        let lo = Dyadic::from_rational(&r, 10, Round::Down);
        let hi = Dyadic::from_rational(&r, 10, Round::Up);
        assert!(lo.to_rational().unwrap() < r && r < hi.to_rational().unwrap());
        assert!(lo.mantissa().bits() <= 10 && hi.mantissa().bits() <= 10);
    }

    #[test]
    fn huge_exponent_gaps() {
        let one = Dyadic::one();
        let tiny = Dyadic::new(BigInt::one(), -10_000_000_000);
        assert_eq!(one.add_round(&tiny, 128, Round::Down), one);
        assert_eq!(
            one.add_round(&tiny, 128, Round::Up),
            Dyadic::new((BigInt::one() << 127usize) + 1, -127)
        );
        assert_eq!(one.sub_round(&tiny, 128, Round::Up), one);
        assert_eq!(
            one.sub_round(&tiny, 128, Round::Down),
            Dyadic::new((BigInt::one() << 128usize) - 1, -128)
        );
        assert!(tiny < one && tiny.neg() < tiny && tiny.neg() > one.neg());
        let big = Dyadic::new(BigInt::one(), 10_000_000_000);
        assert!(big > one);
        assert_eq!(big.floor_to_bigint(), None);
        assert_eq!(tiny.to_rational(), None);
        assert_eq!(tiny.floor_to_bigint(), Some(BigInt::zero()));
        assert_eq!(tiny.ceil_to_bigint(), Some(BigInt::one()));
        assert_eq!(tiny.neg().floor_to_bigint(), Some(BigInt::from(-1)));
        assert_eq!(tiny.neg().ceil_to_bigint(), Some(BigInt::zero()));
        assert_eq!(tiny.log2_floor(), Some(-10_000_000_000));
        assert_eq!(tiny.to_f64_approx(), 0.0);
        assert_eq!(Dyadic::new(BigInt::from(3), -1).to_f64_approx(), 1.5);
        assert_eq!(
            Dyadic::new(BigInt::from(-7), -2).floor_to_bigint(),
            Some(BigInt::from(-2))
        );
    }

    #[test]
    fn to_sci_directed_and_formats() {
        let v = Dyadic::from_i64(-350);
        assert_eq!(v.to_sci(2, Round::Down), "-3.5e2");
        assert_eq!(v.to_sci(2, Round::Up), "-3.5e2");
        assert_eq!(v.to_sci(1, Round::Down), "-4e2");
        assert_eq!(v.to_sci(1, Round::Up), "-3e2");
        let p = Dyadic::from_i64(350);
        assert_eq!(p.to_sci(1, Round::Down), "3e2");
        assert_eq!(p.to_sci(1, Round::Up), "4e2");
        assert_eq!(Dyadic::zero().to_sci(5, Round::Up), "0");
        assert_eq!(Dyadic::one().to_sci(3, Round::Down), "1.00e0");
        assert_eq!(Dyadic::from_i64(10).to_sci(3, Round::Up), "1.00e1");
        assert_eq!(Dyadic::from_i64(1000).to_sci(1, Round::Down), "1e3");
        // 999.5: carry on the upward rounding.
        let x = Dyadic::new(BigInt::from(1999), -1);
        assert_eq!(x.to_sci(3, Round::Up), "1.00e3");
        assert_eq!(x.to_sci(3, Round::Down), "9.99e2");
        assert_eq!(x.neg().to_sci(3, Round::Down), "-1.00e3");
        assert_eq!(x.neg().to_sci(3, Round::Up), "-9.99e2");
        // 1/5005 = 1.998001998001998001...e-4 (Python decimal).
        let iv = Interval::from_rational(&rat(1, 5005), 128);
        assert_eq!(iv.sci_lo(18), "1.99800199800199800e-4");
        assert_eq!(iv.sci_hi(18), "1.99800199800199801e-4");
        // Powers of two just below/above powers of ten.
        assert_eq!(
            Dyadic::new(BigInt::one(), -1).to_sci(2, Round::Down),
            "5.0e-1"
        );
        assert_eq!(Dyadic::from_i64(1024).to_sci(2, Round::Down), "1.0e3");
        assert_eq!(Dyadic::from_i64(1024).to_sci(2, Round::Up), "1.1e3");
    }

    #[test]
    fn to_sci_far_outside_f64_range() {
        // 2^(−1.2·10^10) = 1.07702468538979768615...e-3612359948 (Python decimal).
        let x = Dyadic::new(BigInt::one(), -12_000_000_000);
        let t = Instant::now();
        let lo = x.to_sci(18, Round::Down);
        let hi = x.to_sci(18, Round::Up);
        eprintln!("to_sci(2^-1.2e10) x2: {:?}", t.elapsed());
        assert_eq!(lo, "1.07702468538979768e-3612359948");
        assert_eq!(hi, "1.07702468538979769e-3612359948");
        // exp(10^6) = 3.03321539680208754508...e434294 (Python decimal).
        let e = Interval::from_i64(1_000_000).exp(128);
        assert_eq!(e.sci_lo(18), "3.03321539680208754e434294");
        assert_eq!(e.sci_hi(18), "3.03321539680208755e434294");
        // 10^(10^6) enclosed by powu, and exactly.
        let p = Interval::from_i64(10).powu(&BigUint::from(1_000_000u32), 128);
        let hi = p.sci_hi(17);
        assert!(
            hi.starts_with("1.00000000000000") && hi.ends_with("e1000000"),
            "{hi}"
        );
        let lo = p.sci_lo(17);
        assert!(
            (lo.starts_with("9.9999999999999") && lo.ends_with("e999999"))
                || lo == "1.0000000000000000e1000000",
            "{lo}"
        );
        let exact = Dyadic::new(BigInt::from(5).pow(1_000_000), 1_000_000);
        let t = Instant::now();
        assert_eq!(exact.to_sci(17, Round::Down), "1.0000000000000000e1000000");
        assert_eq!(exact.to_sci(17, Round::Up), "1.0000000000000000e1000000");
        eprintln!("to_sci(exact 10^1e6) x2: {:?}", t.elapsed());
        let below = exact.sub_round(&Dyadic::one(), 3_000_000, Round::Down);
        assert_eq!(below.to_sci(3, Round::Down), "9.99e999999");
        assert_eq!(below.to_sci(3, Round::Up), "1.00e1000000");
    }

    #[test]
    fn tiny_p_paper_value() {
        // p = 2·5010^(−1001).
        let prec = 128;
        let base = Interval::from_rational(&rat(1, 5010), prec);
        let p = base
            .powu(&BigUint::from(1001u32), prec)
            .mul(&Interval::from_i64(2), prec);
        let exact = BigRational::new(BigInt::from(2), BigInt::from(5010).pow(1001));
        assert!(p.contains_rational(&exact));
        assert!(rel_bits(&p) >= 128 - 16);
        // log10 p = log10 2 − 1001·log10 5010 (Python decimal, 70 digits):
        // -3703.236533597448981801169178094033933478360542906013939289255569678337
        let l = p.log10(prec).unwrap();
        assert_encloses(
            &l,
            "-3703.236533597448981801169178094033933478360542906013939289255569678337",
            60,
        );
        assert!(l.rel_width_approx() < 1e-33);
        // p·10^3704 = 5.800512974471061565089343538334148409127460195106... (Python decimal)
        let t = Instant::now();
        let lo = p.sci_lo(18);
        let hi = p.sci_hi(18);
        eprintln!("sci_lo+sci_hi of p≈10^-3703: {:?}", t.elapsed());
        assert_eq!(lo, "5.80051297447106156e-3704");
        assert_eq!(hi, "5.80051297447106157e-3704");
        assert!(dec(&lo) <= exact && exact <= dec(&hi));
        // Far below f64 range: the approximate midpoint underflows.
        assert_eq!(p.mid_approx(), 0.0);
    }

    #[test]
    fn gamma_1e9_power_is_accurate() {
        let prec = 128;
        let base = Interval::from_rational(&rat(1, 5010), prec);
        let n = BigUint::from(1_000_000_000u32);
        let t = Instant::now();
        let v = base.powu(&n, prec);
        let el = t.elapsed();
        eprintln!("powu(1/5010, 1e9) at 128 bits: {el:?}");
        // Timing is measured by `benches/bounds.rs`, never asserted in tests.
        // The base's own width (one ulp at 128 bits) is amplified 10^9 ≈ 2^30
        // times; powu itself must lose only a few more bits.
        assert!(rel_bits(&v) >= 128 - 30 - 8, "{}", rel_bits(&v));
        let fine = Interval::from_rational(&rat(1, 5010), prec + 40).powu(&n, prec);
        assert!(rel_bits(&fine) >= 128 - 8, "{}", rel_bits(&fine));
        // log10 = −10^9·log10(5010) (Python decimal):
        // -3699837725.867245717279103813175582843661467265521954093736829167971493
        let l = v.log10(prec).unwrap();
        assert_encloses(
            &l,
            "-3699837725.867245717279103813175582843661467265521954093736829167971493",
            60,
        );
        assert!(l.rel_width_approx() < 1e-30);
        let lo = l.sci_lo(17);
        let hi = l.sci_hi(17);
        assert!(
            lo.starts_with("-3.699837725867245") && lo.ends_with("e9"),
            "{lo}"
        );
        assert!(
            hi.starts_with("-3.699837725867245") && hi.ends_with("e9"),
            "{hi}"
        );
        // Sci strings of the value itself.
        let s = v.sci_lo(17);
        assert!(s.ends_with("e-3699837726"), "{s}");
    }

    #[test]
    fn big_power_of_near_one() {
        // (1 − 10^(−40))^(10^41) ≈ e^(−10) with a 137-bit exponent.
        let prec = 128;
        let p = Interval::from_rational(&dec("1e-40"), prec + 200);
        let base = Interval::one().sub(&p, prec + 200);
        let n = BigInt::from(10).pow(41).to_biguint().unwrap();
        let v = base.powu(&n, prec);
        // Python decimal (80 digits): (1 - Decimal('1e-40'))**(10**41)
        assert_encloses(
            &v,
            "4.5399929762484851535591515560550610237895388901683726833303509893219146309e-5",
            70,
        );
        // The base was enclosed at prec + 200 bits, so only powu's own
        // rounding counts here.
        assert!(rel_bits(&v) >= 128 - 16, "{}", rel_bits(&v));
    }

    #[test]
    fn ln_one_minus_values() {
        let prec = 128;
        let p = Interval::from_rational(&dec("1e-3703"), prec);
        let l = Interval::ln_one_minus(&p, prec).unwrap();
        let pr = dec("1e-3703");
        // ln(1 − p) ∈ (−p − p², −p).
        assert!(cmp_dyadic_rational(l.lo(), &-&pr) == Ordering::Less);
        assert!(cmp_dyadic_rational(l.hi(), &(-&pr - &pr * &pr)) == Ordering::Greater);
        assert!(l.rel_width_approx() < 1e-30, "{}", l.rel_width_approx());
        let half = Interval::from_rational(&rat(1, 2), prec);
        let l = Interval::ln_one_minus(&half, prec).unwrap();
        assert_encloses(&l.neg(), LN2, 125);
        assert!(rel_bits(&l) >= 128 - 16);
        let tq = Interval::from_rational(&rat(3, 4), prec);
        let l = Interval::ln_one_minus(&tq, prec).unwrap();
        assert!(l
            .mul_pow2(-1)
            .neg()
            .contains_rational(&(dec(LN2) + dec("1e-125"))));
        assert!(l
            .mul_pow2(-1)
            .neg()
            .contains_rational(&(dec(LN2) - dec("1e-125"))));
        assert!(rel_bits(&l) >= 128 - 16);
        assert!(Interval::ln_one_minus(&Interval::one(), prec).is_none());
        assert!(Interval::ln_one_minus(&Interval::from_i64(-1), prec).is_none());
        assert_eq!(
            Interval::ln_one_minus(&Interval::zero(), prec).unwrap(),
            Interval::zero()
        );
        // A wide interval [1/10, 9/10].
        let w = Interval::new(
            Dyadic::from_rational(&rat(1, 10), 64, Round::Down),
            Dyadic::from_rational(&rat(9, 10), 64, Round::Up),
        );
        let l = Interval::ln_one_minus(&w, prec).unwrap();
        // ln(0.1) = −2.302585..., ln(0.9) = −0.1053605156578263...
        assert!(l.contains_rational(&-dec(LN10)));
        assert!(l.contains_rational(&dec(
            "-0.10536051565782630122750098083931279830612037298327"
        )));
    }

    #[test]
    fn one_minus_exp_values() {
        let prec = 128;
        // Python decimal, 70 digits: 1 − exp(y).
        let cases = [
            (
                "-1e-3",
                "0.0009995001666250083319446428323440252976440976399179409479714888039132",
            ),
            (
                "-0.7",
                "0.5034146962085904852951999066024710382923328342881837379452885029827564",
            ),
            (
                "-50",
                "0.9999999999999999999998071250152036082216982657183472987425247167348770",
            ),
            (
                "0.3",
                "-0.349858807576003103983744313328007330378299697359365803049917989939613",
            ),
        ];
        for (y, lit) in cases {
            let yi = Interval::from_rational(&dec(y), prec);
            let v = Interval::one_minus_exp(&yi, prec);
            assert_encloses(&v, lit, 60);
            assert!(
                v.rel_width_approx() < 1e-30,
                "{y}: {}",
                v.rel_width_approx()
            );
        }
        // y = −10^(−50): 1 − e^y = 10^(−50) − 10^(−100)/2 + ... ∈ (10^(−50) − 10^(−100), 10^(−50)).
        let yi = Interval::from_rational(&dec("-1e-50"), prec);
        let v = Interval::one_minus_exp(&yi, prec);
        assert!(v.contains_rational(&(dec("1e-50") - dec("5e-101"))));
        assert!(v.rel_width_approx() < 1e-30);
        assert_eq!(
            Interval::one_minus_exp(&Interval::zero(), prec),
            Interval::zero()
        );
    }

    #[test]
    fn exp_of_minus_1e10() {
        let prec = 128;
        let t = Instant::now();
        let v = Interval::from_i64(-10_000_000_000).exp(prec);
        eprintln!("exp(-1e10) at 128 bits: {:?}", t.elapsed());
        let e2 = v.lo().log2_floor().unwrap();
        // log2 e^(−10^10) = −1.4426950408889634·10^10.
        assert!((-14_426_950_410..=-14_426_950_407).contains(&e2), "{e2}");
        assert!(rel_bits(&v) >= 128 - 16);
        // −10^10/ln 10 (Python decimal):
        let l = v.log10(prec).unwrap();
        assert_encloses(
            &l,
            "-4342944819.032518276511289189166050822943970058036665661144537831658646",
            60,
        );
        // e^(−10^10) = 9.27858442032487257807314229893022289...e-4342944820 (Python decimal).
        let t = Instant::now();
        assert_eq!(v.sci_lo(18), "9.27858442032487257e-4342944820");
        assert_eq!(v.sci_hi(18), "9.27858442032487258e-4342944820");
        eprintln!("sci_lo+sci_hi of exp(-1e10): {:?}", t.elapsed());
        // Underflow sentinel and overflow.
        let u = Interval::point(Dyadic::new(BigInt::from(-1), 62)).exp(prec);
        assert!(u.lo().is_zero() && u.hi() > &Dyadic::zero());
    }

    #[test]
    #[should_panic]
    fn exp_overflow_panics() {
        let _ = Interval::point(Dyadic::new(BigInt::one(), 62)).exp(64);
    }

    #[test]
    #[should_panic]
    fn new_panics_on_reversed() {
        let _ = Interval::new(Dyadic::one(), Dyadic::zero());
    }

    #[test]
    fn powu_signs_and_misc() {
        let p = 64;
        let iv = |a: i64, b: i64| Interval::new(Dyadic::from_i64(a), Dyadic::from_i64(b));
        let n2 = BigUint::from(2u32);
        let n3 = BigUint::from(3u32);
        assert_eq!(iv(-2, 1).powu(&n2, p), iv(0, 4));
        assert_eq!(iv(-2, 1).powu(&n3, p), iv(-8, 1));
        assert_eq!(iv(-3, -2).powu(&n2, p), iv(4, 9));
        assert_eq!(iv(-3, -2).powu(&n3, p), iv(-27, -8));
        assert_eq!(iv(-3, 5).powu(&BigUint::zero(), p), iv(1, 1));
        assert_eq!(iv(0, 0).powu(&n3, p), iv(0, 0));
        assert!(iv(-1, 1).div(&iv(-1, 2), p).is_none());
        assert!(iv(0, 1).recip(p).is_none());
        assert_eq!(
            iv(2, 4).recip(p).unwrap(),
            Interval::new(
                Dyadic::new(BigInt::one(), -2),
                Dyadic::new(BigInt::one(), -1)
            )
        );
        assert_eq!(Interval::min_of(&iv(1, 5), &iv(2, 3)), iv(1, 3));
        assert_eq!(Interval::max_of(&iv(1, 5), &iv(2, 3)), iv(2, 5));
        assert_eq!(iv(1, 2).hull(&iv(4, 5)), iv(1, 5));
        assert_eq!(iv(1, 1).rel_width_approx(), 0.0);
        assert!(iv(-1, 1).rel_width_approx().is_infinite());
        assert!((iv(99, 101).rel_width_approx() - 0.02).abs() < 1e-12);
        assert!((iv(1, 2).mid_approx() - 1.5).abs() < 1e-15);
        assert!(iv(1, 2).ln(p).is_some() && iv(0, 2).ln(p).is_none());
        assert!(iv(-1, 2).log10(p).is_none());
        assert!(Interval::from_bigint(&BigInt::from(12345), 64).is_point());
        let b = Interval::from_bigint(&(BigInt::from(10).pow(40) + 1), 64);
        assert!(!b.is_point());
        assert!(b.contains_rational(&BigRational::from_integer(BigInt::from(10).pow(40) + 1)));
        // Underflowing power gives the sentinel enclosure.
        let h = Interval::from_rational(&rat(1, 4), 64);
        let big = BigInt::from(10).pow(30).to_biguint().unwrap();
        let u = h.powu(&big, 64);
        assert!(u.lo().is_zero() && u.hi().log2_floor() == Some(-EXP_LIMIT));
    }

    fn small_rat() -> impl Strategy<Value = BigRational> {
        prop_oneof![
            (-1000i64..1000, 1i64..1000).prop_map(|(n, d)| rat(n, d)),
            (-1_000_000i64..1_000_000, -20i32..20).prop_map(|(m, e)| {
                let ten = BigInt::from(10);
                if e >= 0 {
                    BigRational::from_integer(BigInt::from(m) * ten.pow(e as u32))
                } else {
                    BigRational::new(BigInt::from(m), ten.pow((-e) as u32))
                }
            }),
        ]
    }

    fn any_prec() -> impl Strategy<Value = u32> {
        prop_oneof![
            Just(2u32),
            Just(8),
            Just(24),
            Just(53),
            Just(128),
            Just(200)
        ]
    }

    fn exp_arg() -> impl Strategy<Value = BigRational> {
        prop_oneof![
            (-1000i64..1000, 1i64..1000).prop_map(|(n, d)| rat(n, d)),
            (-700_000_000i64..700_000_000, 6u32..30)
                .prop_map(|(m, k)| { BigRational::new(BigInt::from(m), BigInt::from(10).pow(k)) }),
        ]
    }

    fn pos_rat() -> impl Strategy<Value = BigRational> {
        (1i64..100_000, 1i64..100_000).prop_map(|(n, d)| rat(n, d))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn arithmetic_encloses(a in small_rat(), b in small_rat(), prec in any_prec()) {
            let ia = Interval::from_rational(&a, prec);
            let ib = Interval::from_rational(&b, prec);
            prop_assert!(ia.contains_rational(&a));
            prop_assert!(ia.add(&ib, prec).contains_rational(&(&a + &b)));
            prop_assert!(ia.sub(&ib, prec).contains_rational(&(&a - &b)));
            prop_assert!(ia.mul(&ib, prec).contains_rational(&(&a * &b)));
            prop_assert!(ia.neg().contains_rational(&-&a));
            prop_assert!(ia.sqr(prec).contains_rational(&(&a * &a)));
            if !b.is_zero() {
                if let Some(q) = ia.div(&ib, prec) {
                    prop_assert!(q.contains_rational(&(&a / &b)));
                } else {
                    prop_assert!(ib.contains_zero());
                }
            }
            // Tightness of from_rational: at most one ulp apart.
            if !a.is_zero() && prec >= 8 {
                prop_assert!(rel_bits(&ia) >= i64::from(prec) - 2);
            }
        }

        #[test]
        fn dyadic_rounding_is_directed(a in small_rat(), b in small_rat(), prec in any_prec()) {
            let da = Dyadic::from_rational(&a, 300, Round::Down);
            let db = Dyadic::from_rational(&b, 300, Round::Up);
            let (ra, rb) = (da.to_rational().unwrap(), db.to_rational().unwrap());
            let exact = [(&ra + &rb), (&ra * &rb)];
            let got = [
                (da.add_round(&db, prec, Round::Down), da.add_round(&db, prec, Round::Up)),
                (da.mul_round(&db, prec, Round::Down), da.mul_round(&db, prec, Round::Up)),
            ];
            for (e, (lo, hi)) in exact.iter().zip(got.iter()) {
                prop_assert!(lo.to_rational().unwrap() <= *e && *e <= hi.to_rational().unwrap());
                prop_assert!(lo.mantissa().bits() <= u64::from(prec.max(2)));
                prop_assert!(hi.mantissa().bits() <= u64::from(prec.max(2)));
                // Optimality: lo and hi are equal or adjacent at prec bits.
                if lo != hi {
                    let next = lo.add_round(&Dyadic::new(BigInt::one(), lo.log2_floor().unwrap_or(0) - 200), prec, Round::Up);
                    let prev = hi.sub_round(&Dyadic::new(BigInt::one(), hi.log2_floor().unwrap_or(0) - 200), prec, Round::Down);
                    prop_assert!(next >= *hi || prev <= *lo);
                }
            }
            let c = ra.cmp(&rb);
            prop_assert_eq!(da.cmp(&db), c);
        }

        #[test]
        fn rounding_paths_agree(
            m1 in -(1i64 << 40)..(1i64 << 40),
            m2 in -(1i64 << 40)..(1i64 << 40),
            e1 in -50i64..50,
            gap in -700i64..700,
            prec in prop_oneof![Just(2u32), Just(5), Just(53), Just(128)],
        ) {
            // add/sub/mul/div directed roundings equal from_rational of the
            // exact result (an independent code path), also across huge gaps.
            let x = Dyadic::new(BigInt::from(m1), e1);
            let y = Dyadic::new(BigInt::from(m2), e1 + gap);
            let (rx, ry) = (x.to_rational().unwrap(), y.to_rational().unwrap());
            for dir in [Round::Down, Round::Up] {
                prop_assert_eq!(x.add_round(&y, prec, dir), Dyadic::from_rational(&(&rx + &ry), prec, dir));
                prop_assert_eq!(x.sub_round(&y, prec, dir), Dyadic::from_rational(&(&rx - &ry), prec, dir));
                prop_assert_eq!(x.mul_round(&y, prec, dir), Dyadic::from_rational(&(&rx * &ry), prec, dir));
                prop_assert_eq!(x.round(prec, dir), Dyadic::from_rational(&rx, prec, dir));
                if !y.is_zero() {
                    let q = x.div_round(&y, prec, dir).unwrap();
                    let e = &rx / &ry;
                    let rq = q.to_rational().unwrap();
                    let ok = if dir == Round::Down { rq <= e } else { rq >= e };
                    prop_assert!(ok);
                    prop_assert!(q.mantissa().bits() <= u64::from(prec.max(2)));
                }
            }
            prop_assert_eq!(x.cmp(&y), rx.cmp(&ry));
        }

        #[test]
        fn sci_bounds_wide_exponents(m in -(1i64 << 50)..(1i64 << 50), e in -6000i64..6000, digits in 1usize..30) {
            prop_assume!(m != 0);
            let x = Dyadic::new(BigInt::from(m), e);
            let r = x.to_rational().unwrap();
            let lo = x.to_sci(digits, Round::Down);
            let hi = x.to_sci(digits, Round::Up);
            prop_assert!(dec(&lo) <= r && r <= dec(&hi), "{} {}", lo, hi);
            // Optimal: no digits-digit decimal strictly between lo and value.
            let ulp_lo = {
                let ex: i64 = lo.split('e').nth(1).unwrap().parse().unwrap();
                let k = ex - (digits as i64 - 1);
                let ten = BigInt::from(10);
                if k >= 0 { BigRational::from_integer(ten.pow(k as u32)) } else { BigRational::new(BigInt::one(), ten.pow((-k) as u32)) }
            };
            prop_assert!(&r - dec(&lo) < ulp_lo);
        }

        #[test]
        fn powu_matches_exact(a in small_rat(), n in 0u32..200, prec in prop_oneof![Just(16u32), Just(64), Just(128)]) {
            let ia = Interval::from_rational(&a, prec);
            let v = ia.powu(&BigUint::from(n), prec);
            let exact = a.pow(n as i32);
            prop_assert!(v.contains_rational(&exact));
            if !a.is_zero() && n > 0 {
                prop_assert!(rel_bits(&v) >= i64::from(prec) - 12 - i64::from(32 - n.leading_zeros()));
            }
        }

        #[test]
        fn sci_bounds(a in small_rat(), digits in 1usize..25) {
            prop_assume!(!a.is_zero());
            let ia = Interval::from_rational(&a, 96);
            let lo = ia.sci_lo(digits);
            let hi = ia.sci_hi(digits);
            prop_assert!(dec(&lo) <= a && a <= dec(&hi), "{} {} {}", lo, a, hi);
            for s in [&lo, &hi] {
                let m = s.trim_start_matches('-').split('e').next().unwrap().replace('.', "");
                prop_assert_eq!(m.len(), digits);
                prop_assert!(!m.starts_with('0'));
            }
            // The two strings are adjacent or equal at `digits` digits when
            // the enclosure is narrower than one decimal ulp.
            let d = &dec(&hi) - &dec(&lo);
            let ulp = dec(&lo).abs() * BigRational::new(BigInt::from(11), BigInt::from(10).pow(digits as u32 - 1));
            prop_assert!(d <= ulp || digits > 25);
        }

        #[test]
        fn exp_ln_round_trip(a in exp_arg(), b in pos_rat()) {
            let prec = 128;
            let x = Interval::from_rational(&a, prec);
            let e = x.exp(prec);
            prop_assert!(e.lo() > &Dyadic::zero());
            let back = e.ln(prec).unwrap();
            prop_assert!(back.contains_rational(&a));
            prop_assert!(back.contains(x.lo()) && back.contains(x.hi()));
            let y = Interval::from_rational(&b, prec);
            let l = y.ln(prec).unwrap();
            let back = l.exp(prec);
            prop_assert!(back.contains_rational(&b));
            prop_assert!(rel_bits(&back) >= 128 - 24);
            if !l.contains_zero() {
                prop_assert!(rel_bits(&l) >= 128 - 24);
            }
        }

        #[test]
        fn ln1m_and_ome_consistent(n in 1i64..999, d in prop_oneof![Just(1000i64), Just(1_000_000_000)]) {
            let prec = 128;
            let p = Interval::from_rational(&rat(n, d), prec);
            let a = Interval::ln_one_minus(&p, prec).unwrap();
            let b = Interval::one().sub(&p, prec + 64).ln(prec).unwrap();
            prop_assert!(a.lo() <= b.hi() && b.lo() <= a.hi());
            // 1 − e^(ln(1−p)) ∋ p.
            let back = Interval::one_minus_exp(&a, prec);
            prop_assert!(back.contains_rational(&rat(n, d)));
            prop_assert!(rel_bits(&back) >= 128 - 24);
        }
    }
}
