//! Exact numbers: parsing literals into rationals ([`parse_rational`]), the engine's number type
//! ([`Scalar`]), exact-or-certified values ([`certified::Certified`]), binomial tails
//! ([`binomial`]), and certified interval arithmetic on dyadic numbers: [`dyadic`], [`decimal`]
//! (printing), [`interval`] and [`elementary`] (series).
//!
//! ## Certified enclosures
//!
//! ### Guarantee
//!
//! Every [`Interval`] produced by this module is a closed interval
//! `[lo, hi]` of dyadic numbers (`m·2^e`, `m` a `BigInt`, `e` an `i64`) such
//! that `lo ≤ true value ≤ hi`, **always**: for every operation, the returned
//! interval contains the exact mathematical result of that operation applied
//! to *every* point of the input intervals. No `f64` is used on any certified
//! path; the only floating-point functions are the ones named `*_approx`,
//! which are for display and diagnostics only.
//!
//! ### How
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
//! `±2^61` ([`dyadic::EXP_LIMIT`]) are handled conservatively: underflowing
//! non-negative results of [`Interval::exp`] and [`Interval::powu`] become
//! `[0, 2^(−2^61)]` (still a valid enclosure); overflow panics. Exponent
//! arithmetic is checked everywhere and panics instead of wrapping.
//!
//! [`Dyadic::to_sci`] prints a dyadic number in decimal scientific notation
//! with directed rounding (the printed number is `≤` or `≥` the value, as
//! requested), far outside the `f64` range (e.g. `5.80051297447106156e-3704`).
pub mod binomial;
pub mod certified;
pub mod decimal;
pub mod dyadic;
pub mod elementary;
#[cfg(test)]
mod enclosure_tests;
pub mod interval;
mod parse;
pub mod scalar;
pub mod tolerance;

pub use dyadic::{Dyadic, Round};
pub use elementary::{ln10, ln2};
pub use interval::Interval;
pub use parse::{
    parse_natural, parse_rational, quote_input, rational_string, ParseNumberError, MAX_DIGITS,
    MAX_EXPONENT, QUOTE_CHARS,
};
pub(crate) use parse::{push_decimal, push_rational};
pub use scalar::Scalar;

/// Equal numerators and denominators: the same rational, cheaply. Rationals are kept reduced,
/// so this is equality of values; an unreduced operand can only compare unequal (a cache miss,
/// never a wrong hit). `Ratio`'s own `==` cross-multiplies.
/// Numerators and denominators that fit in `i64` (every ordinary input) are compared as
/// machine integers, without `BigInt`'s digit vectors.
pub fn same_repr(a: &num_rational::BigRational, b: &num_rational::BigRational) -> bool {
    use num_traits::ToPrimitive;
    let small = |r: &num_rational::BigRational| Some((r.numer().to_i64()?, r.denom().to_i64()?));
    match (small(a), small(b)) {
        (Some(x), Some(y)) => x == y,
        _ => a.numer() == b.numer() && a.denom() == b.denom(),
    }
}
