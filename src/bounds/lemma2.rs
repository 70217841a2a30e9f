//! Lemma 2 (Lemma:Positive-prob): under the communication-aware attack eq:wiser-h-tau-1 with a
//! common Δ,
//!
//! ```text
//! P[φ̂ₖⁱ = 1 | H_{k−1}ⁱ] ≥ 2q^γ,   q = Δ̃/Δ   (eq:Phi-last-prob-1, eq:qdef)
//! ```
//!
//! For the paper's example (κ = 0.2, ρ = 0.8, Δ = 0.001) γ = 1001, q = 1/5010 and
//! 2q^γ = 2·5010^(−1001) ≈ 10^(−3703.2365): exact here (≈ 12 300 bits), but for γ = 10⁹ only a
//! certified enclosure is feasible.

use super::window::Window;
use crate::exact::certified::{rational_bits, refine, Certified, MAX_EXACT_BITS};
use crate::exact::Interval;
use num_rational::BigRational;
use num_traits::pow;

/// The lower bound 2q^γ of Lemma 2.
///
/// # Example
/// ```
/// use jamcheck::bounds::{lemma2_bound, Window};
/// use jamcheck::params::Params;
/// use num_rational::BigRational;
/// // κ = 0.1, ρ = 0.5, Δ = 1: Δ̲ = 1/5, γ = 1, Δ̃ = (1/2)(4/5)/2 = 1/5, 2q = 2/5.
/// let p = Params::parse("0.1", "0.5", "1").unwrap();
/// let w = Window::new(p.bound(), &p.deltas()[0]);
/// assert_eq!(lemma2_bound(&w).exact_value(), Some(&BigRational::new(2.into(), 5.into())));
/// ```
#[doc(alias = "Lemma 2")]
#[doc(alias = "Lemma:Positive-prob")]
pub fn lemma2_bound(w: &Window) -> Certified {
    let two = BigRational::from_integer(2.into());
    if let Some(g) = w.gamma_u64() {
        if g.saturating_mul(rational_bits(w.q())) <= MAX_EXACT_BITS {
            return Certified::exact(two * pow(w.q().clone(), g as usize));
        }
    }
    Certified::enclosed(lemma2_interval(w))
}

/// A certified enclosure of 2q^γ (refined to ≥ 16 significant digits).
pub fn lemma2_interval(w: &Window) -> Interval {
    refine(|prec| lemma2_interval_at(w, prec))
}

/// A certified enclosure of 2q^γ at `prec` bits.
pub fn lemma2_interval_at(w: &Window, prec: u32) -> Interval {
    let q = Interval::from_rational(w.q(), prec);
    let two = Interval::from_rational(&BigRational::from_integer(2.into()), prec);
    q.powu(w.gamma(), prec).mul(&two, prec)
}
