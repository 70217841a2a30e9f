//! Decimal scientific notation of dyadic numbers with directed rounding: the printed number is
//! `≤` or `≥` the value, as requested, far outside the `f64` range
//! (e.g. `5.80051297447106156e-3704`).
#[allow(unused_imports)]
use super::dyadic::*;
#[allow(unused_imports)]
use super::interval::*;
use std::cmp::Ordering;

use num_bigint::{BigInt, BigUint};
use num_integer::Integer;
use num_traits::{One, ToPrimitive, Zero};

impl Dyadic {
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
        // A function of (value, digits, direction) alone; a report prints the same numbers on
        // many rows (a bound per agent and stratum, the trials it needs), and each costs a
        // logarithm to decide the exponent: computed once per distinct number, remembered.
        type Memo = std::collections::HashMap<(Dyadic, usize, bool), String>;
        static MEMO: std::sync::OnceLock<std::sync::Mutex<Memo>> = std::sync::OnceLock::new();
        let memo = MEMO.get_or_init(Default::default);
        let lock = || memo.lock().unwrap_or_else(|e| e.into_inner());
        let key = (self.clone(), digits, up);
        if let Some(hit) = lock().get(&key) {
            return hit.clone();
        }
        let out = self.to_sci_uncached(digits, neg, up);
        let mut m = lock();
        if m.len() >= 4096 {
            m.clear();
        }
        m.insert(key, out.clone());
        out
    }

    /// [`Dyadic::to_sci`] of a nonzero value, computed.
    fn to_sci_uncached(&self, digits: usize, neg: bool, up: bool) -> String {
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
pub(super) fn cmp_pow10(a: &Dyadic, c: i64) -> Ordering {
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
pub(super) fn floor_log10(a: &Dyadic) -> i64 {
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
pub(super) fn scaled_int_exact(a: &Dyadic, f: i64, up: bool) -> BigInt {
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
pub(super) fn scaled_int_approx(a: &Dyadic, f: i64, digits: usize, up: bool) -> BigInt {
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
pub(super) fn sci_mantissa(a: &Dyadic, e10: i64, digits: usize, up: bool) -> (BigInt, i64) {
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

#[cfg(test)]
mod memo_tests {
    use super::*;
    use num_bigint::BigInt;

    /// The remembered decimal strings are the computed ones, for numbers asked in turn and
    /// again with either rounding and several digit counts (a memo keyed on less would hand
    /// an upward rounding a downward one's digits, or a 4-digit string a 17-digit one).
    #[test]
    fn remembered_decimals_are_the_computed_ones() {
        let values = [
            Dyadic::new(BigInt::from(1), -3),
            Dyadic::new(BigInt::from(-5), 7),
            Dyadic::new(BigInt::from(12345), -40),
            Dyadic::new(BigInt::from(3), 12_000),
        ];
        for _ in 0..2 {
            for v in &values {
                for digits in [1, 4, 17] {
                    for dir in [Round::Down, Round::Up] {
                        let neg = v.signum() < 0;
                        let up = (dir == Round::Up) != neg;
                        assert_eq!(
                            v.to_sci(digits, dir),
                            v.to_sci_uncached(digits, neg, up),
                            "{v:?}, {digits} digits, {dir:?}"
                        );
                    }
                }
            }
        }
        let third = &values[2];
        assert_ne!(third.to_sci(4, Round::Down), third.to_sci(4, Round::Up));
    }
}
