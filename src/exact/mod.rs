//! Exact numbers: parsing literals into rationals, and (in `enclosure`) certified enclosures
//! [lo, hi] for values too large to keep exactly.
pub mod enclosure;
mod parse;

pub use parse::{
    parse_natural, parse_rational, rational_string, ParseNumberError, MAX_DIGITS, MAX_EXPONENT,
};
