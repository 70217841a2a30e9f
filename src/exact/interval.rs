//! Closed intervals [lo, hi] of dyadic numbers, guaranteed to contain the exact result of the
//! computation that produced them: outward-rounded arithmetic, powers, and the interval forms
//! of exp, ln, log10, ln(1−p) and 1 − e^y (series in [`super::elementary`]).
#[allow(unused_imports)]
use super::dyadic::*;
#[allow(unused_imports)]
use super::elementary::*;
use std::cmp::Ordering;

use num_bigint::{BigInt, BigUint};

use num_rational::BigRational;
use num_traits::Zero;

/// A closed interval `[lo, hi]` of dyadic numbers, guaranteed to contain a
/// real number (the exact result of the computation that produced it).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct Interval {
    pub(super) lo: Dyadic,
    pub(super) hi: Dyadic,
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

    pub(super) fn raw(lo: Dyadic, hi: Dyadic) -> Self {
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

    pub(super) fn div_small(&self, j: u64, prec: u32) -> Self {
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
