//! Reading numbers exactly: `0.001`, `1/1000`, `1e-3`, `2.5E-4`, `-3`, `.5` all become the
//! exact [`BigRational`] they denote, never passing through `f64`.
//!
//! ```text
//! number   := sign? literal ( '/' sign? literal )?
//! literal  := digits ( '.' digits? )? exponent? | '.' digits exponent?
//! exponent := ('e' | 'E') sign? digits
//! ```
//!
//! Inputs are bounded so that no string can make us allocate without limit: at most
//! [`MAX_DIGITS`] digits in a literal and a decimal exponent of magnitude at most
//! [`MAX_EXPONENT`]; the value of a literal has at most [`MAX_DIGITS`] digits in its numerator
//! and in its denominator (so `1e4095` is accepted and `1e4096` is not), which makes every
//! accepted literal readable again from its `p/q` form.

use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Zero};
use std::fmt;

/// Largest number of digits accepted in one literal.
pub const MAX_DIGITS: usize = 4096;
/// Largest magnitude of a decimal exponent accepted in one literal.
pub const MAX_EXPONENT: i64 = 4096;

/// Most characters of a user's input quoted back in a message.
pub const QUOTE_CHARS: usize = 80;

/// `s` as a quoted string for messages, cut to its first [`QUOTE_CHARS`] characters (with the
/// full length stated) so that a 100 kB input is not echoed back whole.
pub fn quote_input(s: &str) -> String {
    let n = s.chars().count();
    if n <= QUOTE_CHARS {
        format!("{s:?}")
    } else {
        let head: String = s.chars().take(QUOTE_CHARS).collect();
        format!("{head:?}… ({n} characters)")
    }
}

/// Why a string is not an exact number.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ParseNumberError {
    /// Nothing but white space.
    Empty,
    /// A character that cannot appear at that place.
    Invalid {
        /// The offending input.
        input: String,
        /// What was wrong.
        reason: &'static str,
    },
    /// `p/0`.
    ZeroDenominator,
    /// Too many digits or too large an exponent.
    TooLong,
    /// Not an integer where an integer is required.
    NotInteger,
    /// Negative where a natural number is required.
    Negative,
}

impl fmt::Display for ParseNumberError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Empty => write!(f, "empty number"),
            Self::Invalid { input, reason } => {
                write!(f, "{} is not a number ({reason})", quote_input(input))
            }
            Self::ZeroDenominator => write!(f, "division by zero"),
            Self::TooLong => write!(
                f,
                "number too long (at most {MAX_DIGITS} digits and |exponent| <= {MAX_EXPONENT})"
            ),
            Self::NotInteger => write!(f, "not an integer"),
            Self::Negative => write!(f, "negative"),
        }
    }
}

impl std::error::Error for ParseNumberError {}

/// Parse a decimal, scientific or fractional literal into the exact rational it denotes.
///
/// # Example
/// ```
/// use jamcheck::exact::parse_rational;
/// use num_rational::BigRational;
/// let r = |p: i64, q: i64| BigRational::new(p.into(), q.into());
/// assert_eq!(parse_rational("0.001").unwrap(), r(1, 1000));
/// assert_eq!(parse_rational("1/1000").unwrap(), r(1, 1000));
/// assert_eq!(parse_rational("1e-3").unwrap(), r(1, 1000));
/// assert_eq!(parse_rational("2.5E-4").unwrap(), r(1, 4000));
/// assert!(parse_rational("1/0").is_err());
/// assert!(parse_rational("NaN").is_err());
/// ```
///
/// # Errors
/// [`ParseNumberError`] for empty, malformed, over-long input and zero denominators.
pub fn parse_rational(s: &str) -> Result<BigRational, ParseNumberError> {
    let t = s.trim();
    if t.is_empty() {
        return Err(ParseNumberError::Empty);
    }
    if t.len() > 2 * MAX_DIGITS + 64 {
        return Err(ParseNumberError::TooLong);
    }
    match t.split_once('/') {
        Some((num, den)) => {
            let n = parse_literal(num.trim(), t)?;
            let d = parse_literal(den.trim(), t)?;
            if d.is_zero() {
                return Err(ParseNumberError::ZeroDenominator);
            }
            Ok(n / d)
        }
        None => parse_literal(t, t),
    }
}

/// Parse a natural number given in any exact form (`1000`, `1e3`, `2000/2`).
///
/// # Errors
/// [`ParseNumberError::NotInteger`] / [`ParseNumberError::Negative`] besides the parse errors.
pub fn parse_natural(s: &str) -> Result<num_bigint::BigUint, ParseNumberError> {
    let r = parse_rational(s)?;
    if !r.is_integer() {
        return Err(ParseNumberError::NotInteger);
    }
    r.to_integer()
        .to_biguint()
        .ok_or(ParseNumberError::Negative)
}

fn invalid(input: &str, reason: &'static str) -> ParseNumberError {
    ParseNumberError::Invalid {
        input: input.to_string(),
        reason,
    }
}

fn parse_literal(s: &str, whole: &str) -> Result<BigRational, ParseNumberError> {
    let bytes = s.as_bytes();
    let mut i = 0;
    let mut negative = false;
    if i < bytes.len() && (bytes[i] == b'+' || bytes[i] == b'-') {
        negative = bytes[i] == b'-';
        i += 1;
    }
    let mut digits = String::new();
    let mut frac_len: i64 = 0;
    let mut seen_digit = false;
    while i < bytes.len() && bytes[i].is_ascii_digit() {
        digits.push(bytes[i] as char);
        seen_digit = true;
        i += 1;
    }
    if i < bytes.len() && bytes[i] == b'.' {
        i += 1;
        while i < bytes.len() && bytes[i].is_ascii_digit() {
            digits.push(bytes[i] as char);
            frac_len += 1;
            seen_digit = true;
            i += 1;
        }
    }
    if !seen_digit {
        return Err(invalid(whole, "expected digits"));
    }
    let mut exp: i64 = 0;
    if i < bytes.len() && (bytes[i] == b'e' || bytes[i] == b'E') {
        i += 1;
        let mut eneg = false;
        if i < bytes.len() && (bytes[i] == b'+' || bytes[i] == b'-') {
            eneg = bytes[i] == b'-';
            i += 1;
        }
        let start = i;
        while i < bytes.len() && bytes[i].is_ascii_digit() {
            i += 1;
        }
        if start == i {
            return Err(invalid(whole, "expected exponent digits"));
        }
        let etext = s[start..i].trim_start_matches('0');
        if etext.len() > 6 {
            return Err(ParseNumberError::TooLong);
        }
        exp = if etext.is_empty() {
            0
        } else {
            etext
                .parse::<i64>()
                .map_err(|_| ParseNumberError::TooLong)?
        };
        if eneg {
            exp = -exp;
        }
    }
    if i != bytes.len() {
        return Err(invalid(whole, "unexpected character"));
    }
    let significant = digits.trim_start_matches('0');
    if significant.len() > MAX_DIGITS {
        return Err(ParseNumberError::TooLong);
    }
    let exp10 = exp - frac_len;
    if exp.abs() > MAX_EXPONENT || exp10.abs() > MAX_EXPONENT + MAX_DIGITS as i64 {
        return Err(ParseNumberError::TooLong);
    }
    // The value itself keeps within MAX_DIGITS digits on each side of its fraction, so that
    // what is accepted in one notation is accepted written out as p/q (`rational_string`).
    if !significant.is_empty()
        && (significant.len() as i64 + exp10.max(0) > MAX_DIGITS as i64
            || 1 - exp10.min(0) > MAX_DIGITS as i64)
    {
        return Err(ParseNumberError::TooLong);
    }
    let mant: BigInt = if significant.is_empty() {
        BigInt::zero()
    } else {
        significant
            .parse()
            .map_err(|_| invalid(whole, "bad digits"))?
    };
    let mant = if negative { -mant } else { mant };
    let ten = BigInt::from(10u32);
    let value = if exp10 >= 0 {
        BigRational::from_integer(mant * num_traits::pow(ten, exp10 as usize))
    } else {
        BigRational::new(mant, num_traits::pow(ten, (-exp10) as usize))
    };
    Ok(value)
}

/// Render a rational as `"p/q"`, or `"n"` for integers (the JSON form of exact values).
///
/// A numerator and denominator that fit in 64 bits (every input of ordinary size) are written
/// digit by digit from machine integers: the same decimal digits as `BigInt`'s formatting
/// (`rational_string_agrees_with_the_bigint_digits`), without its general radix conversion and
/// formatting machinery. A scenario of 10⁶ agents prints three such lists.
pub fn rational_string(r: &BigRational) -> String {
    let mut out = String::with_capacity(42);
    push_rational(&mut out, r);
    out
}

/// Append [`rational_string`]`(r)` to `out`.
pub(crate) fn push_rational(out: &mut String, r: &BigRational) {
    use num_traits::ToPrimitive;
    let (Some(p), Some(q)) = (r.numer().to_i64(), r.denom().to_u64()) else {
        out.push_str(&bigint_rational_string(r));
        return;
    };
    if p < 0 {
        out.push('-');
    }
    push_decimal(out, p.unsigned_abs());
    if q != 1 {
        out.push('/');
        push_decimal(out, q);
    }
}

/// Append the decimal digits of `v` (no sign, no leading zeros; "0" for 0), by `itoa`: two
/// digits per step from a table, and no UTF-8 check of the digits (`str::from_utf8` was a
/// third of the cost here).
pub(crate) fn push_decimal(out: &mut String, v: u64) {
    out.push_str(itoa::Buffer::new().format(v));
}

/// [`rational_string`] through `BigInt`'s own formatting, for any size.
fn bigint_rational_string(r: &BigRational) -> String {
    if r.denom().is_one() {
        r.numer().to_string()
    } else {
        format!("{}/{}", r.numer(), r.denom())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 64-bit path prints what `BigInt` prints, at the boundaries of both integer types
    /// and on a spread of values (and the path for larger ones is `BigInt`'s itself).
    #[test]
    fn rational_string_agrees_with_the_bigint_digits() {
        use num_bigint::BigInt;
        let mut nums: Vec<BigInt> = [0i64, 1, -1, 7, -10, 999, i64::MAX, i64::MIN, i64::MIN + 1]
            .into_iter()
            .map(BigInt::from)
            .collect();
        nums.push(BigInt::from(i64::MAX) + 1); // past i64: the BigInt path
        nums.push(BigInt::from(i64::MIN) - 1);
        let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
        for _ in 0..2000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let shift = (x % 64) as u32;
            nums.push(BigInt::from((x as i64) >> shift));
        }
        let dens: Vec<BigInt> = [1u64, 2, 3, 10, 1000, u64::MAX, u64::MAX - 1, 1 << 63]
            .into_iter()
            .map(BigInt::from)
            .chain([BigInt::from(u64::MAX) + 1])
            .collect();
        for p in &nums {
            for q in &dens {
                // Built raw (not reduced), as both paths print whatever the ratio holds.
                let r = BigRational::new_raw(p.clone(), q.clone());
                let want = if q == &BigInt::from(1) {
                    format!("{p}")
                } else {
                    format!("{p}/{q}")
                };
                assert_eq!(rational_string(&r), want, "{p}/{q}");
                assert_eq!(bigint_rational_string(&r), want);
            }
        }
        assert_eq!(rational_string(&r(-3, 4)), "-3/4");
        assert_eq!(rational_string(&r(6, 3)), "2");
        assert_eq!(rational_string(&r(0, 5)), "0");
    }

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    #[test]
    fn the_same_number_in_every_notation() {
        for s in [
            "0.001", "1/1000", "1e-3", "1E-3", "0.1e-2", ".001", "10/10000", "1.0e-3",
        ] {
            assert_eq!(parse_rational(s).unwrap(), r(1, 1000), "{s}");
        }
        assert_eq!(parse_rational("2.5E-4").unwrap(), r(1, 4000));
        assert_eq!(parse_rational("-3").unwrap(), r(-3, 1));
        assert_eq!(parse_rational("5.").unwrap(), r(5, 1));
        assert_eq!(parse_rational("+0.8").unwrap(), r(4, 5));
        assert_eq!(parse_rational("1/-2").unwrap(), r(-1, 2));
        assert_eq!(parse_rational(" 0.2 ").unwrap(), r(1, 5));
        assert_eq!(parse_rational("0.1").unwrap(), r(1, 10));
    }

    #[test]
    fn garbage_is_refused_without_panicking() {
        for s in [
            "", " ", "NaN", "nan", "inf", "-inf", "1/0", "0/0", "1e", "e3", ".", "1..2", "1/2/3",
            "0x10", "1,5", "--1", "1e+", "½", "1 2",
        ] {
            assert!(parse_rational(s).is_err(), "{s:?} accepted");
        }
        assert_eq!(
            parse_rational("1e999999999"),
            Err(ParseNumberError::TooLong)
        );
        assert!(parse_rational("1e4095").is_ok());
        assert_eq!(parse_rational("1e4096"), Err(ParseNumberError::TooLong));
        assert!(parse_rational("1e-4095").is_ok());
        assert_eq!(parse_rational("1e-4096"), Err(ParseNumberError::TooLong));
        assert_eq!(
            parse_rational(&"9".repeat(MAX_DIGITS + 1)),
            Err(ParseNumberError::TooLong)
        );
        assert_eq!(
            parse_rational(&"9".repeat(100_000)),
            Err(ParseNumberError::TooLong)
        );
    }

    #[test]
    fn naturals() {
        assert_eq!(parse_natural("1e3").unwrap(), 1000u32.into());
        assert_eq!(parse_natural("2000/2").unwrap(), 1000u32.into());
        assert_eq!(parse_natural("1.5"), Err(ParseNumberError::NotInteger));
        assert_eq!(parse_natural("-1"), Err(ParseNumberError::Negative));
    }

    #[test]
    fn rational_strings() {
        assert_eq!(rational_string(&r(1, 5010)), "1/5010");
        assert_eq!(rational_string(&r(4, 2)), "2");
    }
}
