//! Values that are either exact rationals or certified enclosures [lo, hi].
//!
//! A number shown to the user is exact, or an enclosure guaranteed to contain the true value,
//! or explicitly labelled approximate (`≈`). Enclosures are computed with outward rounding at
//! [`PREC`] bits and refined (Ziv's strategy: double the precision) until they carry at least
//! 16 significant digits or [`MAX_PREC`] bits are reached.

use crate::exact::rational_string;
use crate::exact::{Dyadic, Interval};
use num_rational::BigRational;
use num_traits::Signed;
use serde_json::{json, Value};

/// Working precision of enclosures, in bits.
pub const PREC: u32 = 128;
/// Largest precision the refinement loop goes to, in bits.
pub const MAX_PREC: u32 = 1024;
/// Relative width at which an enclosure counts as refined enough (≥ 16 significant digits).
pub const TARGET_REL_WIDTH: f64 = 1e-17;
/// Significant digits of the decimal `lo`/`hi` strings.
pub const SIG_DIGITS: usize = 17;
/// Largest exact result we are willing to materialise, in bits (numerator + denominator).
pub const MAX_EXACT_BITS: u64 = 1 << 14;

/// An exact rational, or a certified enclosure when the exact value would be too large.
#[derive(Debug, Clone, PartialEq)]
pub struct Certified {
    exact: Option<BigRational>,
    enclosure: Interval,
}

/// At most this many logarithms are remembered ([`Certified::log10`]); the memo starts afresh
/// when full.
pub const LOG10_MEMO: usize = 1024;

/// (numerator, denominator) of the exact value (a reduced ratio: equal values, equal pairs;
/// `Ratio`'s own hash walks a continued fraction, far slower for 10⁴-bit values), and the
/// enclosure.
type Log10Key = (Option<(num_bigint::BigInt, num_bigint::BigInt)>, Interval);

/// The remembered logarithms, behind a lock shared by the threads of a run.
struct Log10Memo(std::sync::MutexGuard<'static, std::collections::HashMap<Log10Key, Interval>>);

impl Log10Memo {
    fn get(&self, key: &Log10Key) -> Option<&Interval> {
        self.0.get(key)
    }
    fn insert(mut self, key: Log10Key, value: Interval) {
        if self.0.len() >= LOG10_MEMO {
            self.0.clear();
        }
        self.0.insert(key, value);
    }
}

fn log10_memo() -> Log10Memo {
    static MEMO: std::sync::OnceLock<
        std::sync::Mutex<std::collections::HashMap<Log10Key, Interval>>,
    > = std::sync::OnceLock::new();
    let m = MEMO.get_or_init(Default::default);
    // A panic while holding the lock cannot leave a wrong entry (an insert is all or nothing).
    Log10Memo(m.lock().unwrap_or_else(|e| e.into_inner()))
}

/// Bits of numerator plus denominator.
pub fn rational_bits(r: &BigRational) -> u64 {
    r.numer().bits() + r.denom().bits()
}

/// Evaluate `f` at increasing precision until the enclosure is tight (see the module docs).
pub fn refine(mut f: impl FnMut(u32) -> Interval) -> Interval {
    let mut prec = PREC;
    loop {
        let i = f(prec);
        if i.rel_width_approx() <= TARGET_REL_WIDTH || prec >= MAX_PREC {
            return i;
        }
        prec *= 2;
    }
}

impl Certified {
    /// An exact value (its enclosure is computed from it).
    pub fn exact(r: BigRational) -> Self {
        let enclosure = refine(|prec| Interval::from_rational(&r, prec));
        Self {
            exact: Some(r),
            enclosure,
        }
    }

    /// A value known only through an enclosure.
    pub fn enclosed(enclosure: Interval) -> Self {
        Self {
            exact: None,
            enclosure,
        }
    }

    /// The exact value, when it was computed.
    pub fn exact_value(&self) -> Option<&BigRational> {
        self.exact.as_ref()
    }

    /// The certified enclosure (a point when the value is exactly representable).
    pub fn enclosure(&self) -> &Interval {
        &self.enclosure
    }

    /// An enclosure at precision `prec` (recomputed from the exact value when there is one).
    pub fn interval(&self, prec: u32) -> Interval {
        match &self.exact {
            Some(r) => Interval::from_rational(r, prec),
            None => self.enclosure.clone(),
        }
    }

    /// Certainly > 0.
    pub fn is_positive(&self) -> bool {
        self.enclosure.lo().signum() > 0
    }

    /// Certainly ≤ 0: as a probability lower bound, vacuous.
    pub fn is_nonpositive(&self) -> bool {
        self.enclosure.hi().signum() <= 0
    }

    /// Decimal lower end, rounded down.
    pub fn lo_string(&self) -> String {
        self.enclosure.sci_lo(SIG_DIGITS)
    }

    /// Decimal upper end, rounded up.
    pub fn hi_string(&self) -> String {
        self.enclosure.sci_hi(SIG_DIGITS)
    }

    /// Certified enclosure of log10 of the value, when it is certainly positive.
    ///
    /// A function of (exact value, enclosure) alone, so it is computed once per distinct value
    /// and remembered ([`LOG10_MEMO`] entries): a report shows the same bound on many rows
    /// (one per agent and stratum), and each costs a series to 10³ bits.
    pub fn log10(&self) -> Option<Interval> {
        if !self.is_positive() {
            return None;
        }
        let key = (
            self.exact
                .as_ref()
                .map(|r| (r.numer().clone(), r.denom().clone())),
            self.enclosure.clone(),
        );
        if let Some(hit) = log10_memo().get(&key) {
            return Some(hit.clone());
        }
        let l = self.log10_computed();
        log10_memo().insert(key, l.clone());
        Some(l)
    }

    /// [`Certified::log10`] of a positive value, computed (not remembered).
    fn log10_computed(&self) -> Interval {
        refine(|prec| {
            self.interval(prec)
                .log10(prec)
                .expect("positive enclosure has a logarithm")
        })
    }

    /// log10 of the value as an `f64` (approximate: the midpoint of the certified enclosure).
    pub fn log10_approx(&self) -> Option<f64> {
        self.log10().map(|i| i.mid_approx())
    }

    /// The value as an `f64` (approximate; may underflow to 0).
    pub fn approx(&self) -> f64 {
        self.enclosure.mid_approx()
    }

    /// Compare with an exact rational: `Some(true)` if certainly ≥ c, `Some(false)` if certainly
    /// < c, `None` if the enclosure straddles c.
    pub fn at_least(&self, c: &BigRational) -> Option<bool> {
        if let Some(r) = &self.exact {
            return Some(r >= c);
        }
        let lo = self.enclosure.lo().to_rational();
        let hi = self.enclosure.hi().to_rational();
        match (lo, hi) {
            (Some(lo), _) if lo >= *c => Some(true),
            (_, Some(hi)) if hi < *c => Some(false),
            (Some(_), Some(_)) => None,
            // Exponents too large to materialise: the value is astronomically far from any
            // reasonable c; decide by magnitude.
            _ => {
                let c_i = Interval::from_rational(c, PREC);
                if self.enclosure.lo() >= c_i.hi() {
                    Some(true)
                } else if self.enclosure.hi() < c_i.lo() {
                    Some(false)
                } else {
                    None
                }
            }
        }
    }

    /// Human form: `1/5005 (≈ 1.998e-4)`, or `[lo, hi]` for enclosures, or a digit count for
    /// very long exact values.
    pub fn human(&self) -> String {
        match &self.exact {
            Some(r) => {
                let s = rational_string(r);
                let approx = short_sci(&self.enclosure);
                if s.len() <= 40 {
                    if r.is_integer() && s.len() <= 12 {
                        s
                    } else {
                        format!("{s} (≈ {approx})")
                    }
                } else {
                    format!(
                        "exact ({} + {} digits; see --json) ≈ {approx}",
                        r.numer().abs().to_string().len(),
                        r.denom().to_string().len()
                    )
                }
            }
            None => format!(
                "[{}, {}]",
                self.enclosure.sci_lo(SIG_DIGITS),
                self.enclosure.sci_hi(SIG_DIGITS)
            ),
        }
    }

    /// JSON form: `{"exact": "p/q"|null, "lo": "...", "hi": "...", "log10": number|null,
    /// "log10_enclosure": ["lo", "hi"]|null}`.
    pub fn to_json(&self) -> Value {
        let log = self.log10();
        json!({
            "exact": self.exact.as_ref().map(rational_string),
            "lo": self.lo_string(),
            "hi": self.hi_string(),
            "log10": log.as_ref().map(|l| l.mid_approx()),
            "log10_enclosure": log.as_ref().map(|l| vec![l.sci_lo(SIG_DIGITS), l.sci_hi(SIG_DIGITS)]),
        })
    }
}

/// Four-digit approximation of an enclosure, e.g. `1.998e-4` (rounded to nearest through f64
/// when the value is in f64's normal range, else the four-digit lower end).
pub fn short_sci(i: &Interval) -> String {
    let f = i.mid_approx();
    // tight: an f64 underflow of a non-zero value is not shown as 0.
    let zero = i.lo().is_zero() && i.hi().is_zero();
    if f.is_finite() && ((f == 0.0 && zero) || f.abs() > 1e-300) && f.abs() < 1e300 {
        format!("{f:.3e}")
    } else {
        i.sci_lo(4)
    }
}

/// An integer-valued dyadic as an exact integer when it is small enough to print.
pub fn dyadic_integer(d: &Dyadic) -> Option<num_bigint::BigInt> {
    if d.exponent() > 4096 {
        return None;
    }
    d.floor_to_bigint()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The remembered logarithm is the computed one, for values asked in turn and again:
    /// exact values, an enclosure without one, and two enclosures with the same lower end (a
    /// memo keyed on less than the whole value would hand one the other's logarithm).
    #[test]
    fn remembered_logarithms_are_the_computed_ones() {
        let r = |p: i64, q: i64| BigRational::new(p.into(), q.into());
        let third = Certified::exact(r(1, 3));
        let lo = Dyadic::from_rational(&r(1, 3), 64, crate::exact::Round::Down);
        let narrow = Interval::new(
            lo.clone(),
            Dyadic::from_rational(&r(1, 2), 64, crate::exact::Round::Up),
        );
        let wide = Interval::new(lo, Dyadic::one());
        let values = [
            third.clone(),
            Certified::enclosed(third.enclosure().clone()),
            Certified::exact(num_traits::pow(r(1, 3), 3000)),
            Certified::enclosed(narrow),
            Certified::enclosed(wide),
            Certified::exact(r(7, 2)),
        ];
        for _ in 0..2 {
            for v in &values {
                assert_eq!(v.log10(), Some(v.log10_computed()), "{v:?}");
            }
        }
        assert_ne!(values[3].log10(), values[4].log10());
        assert_eq!(Certified::exact(r(0, 1)).log10(), None);
    }
}
