//! Exact numbers: parsing literals into rationals, and (in `enclosure`) certified enclosures
//! [lo, hi] for values too large to keep exactly.
pub mod binomial;
pub mod certified;
pub mod enclosure;
mod parse;
pub mod scalar;
pub mod tolerance;

pub use parse::{
    parse_natural, parse_rational, rational_string, ParseNumberError, MAX_DIGITS, MAX_EXPONENT,
};
pub use scalar::Scalar;
