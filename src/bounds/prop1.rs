//! Proposition 1 (proposition:persistency_async), deterministic attacks
//! (Assumption:deterministic_sync): the bound inside its proof, and a sharper one.
//!
//! ```text
//! P[φ̂ₖⁱ = 1] ≥ p_det = 1 − ρ − κ/Δ̂ⁱ                       (proof of Proposition 1)
//! P[φ̂ₖⁱ = 1] ≥ p_det⁺ = 1 − (1 − p_det)^γ                   (beyond the paper)
//! ```
//!
//! The sharper bound: the γ attempts of window k are independent and attempt l fails with
//! probability a_l = |Ā ∩ slot l|/Δ, so P[φ̂ₖ = 0] = Π a_l ≤ (Σ a_l/γ)^γ (AM–GM)
//! = (|Ā ∩ window|/Δ̂)^γ ≤ ((κ + ρΔ̂)/Δ̂)^γ = (1 − p_det)^γ. See `proofs/prop1-improved.md`.
//! In both cases the windows are independent.

use super::window::Window;
use crate::exact::certified::{rational_bits, refine, Certified, MAX_EXACT_BITS};
use crate::exact::Interval;
use crate::params::DurationBound;
use num_rational::BigRational;
use num_traits::{pow, One};

/// p_det = 1 − ρ − κ/Δ̂ (exact; > 0 because Δ̂ > Δ̲).
///
/// # Example
/// ```
/// use jamcheck::bounds::{prop1_bound, Window};
/// use jamcheck::params::Params;
/// use num_rational::BigRational;
/// // κ = 0.2, ρ = 0.8, Δ = 0.001: Δ̂ = 1001/1000, p_det = 1/5 − (1/5)(1000/1001) = 1/5005.
/// let p = Params::parse("0.2", "0.8", "0.001").unwrap();
/// let w = Window::new(p.bound(), &p.deltas()[0]);
/// assert_eq!(prop1_bound(p.bound(), &w), BigRational::new(1.into(), 5005.into()));
/// ```
#[doc(alias = "Proposition 1")]
#[doc(alias = "proposition:persistency_async")]
pub fn prop1_bound(bound: &DurationBound, w: &Window) -> BigRational {
    BigRational::one() - bound.rho() - bound.kappa() / w.delta_hat()
}

/// p_det⁺ = 1 − (1 − p_det)^γ, the AM–GM sharpening of Proposition 1's window bound.
#[doc(alias = "Proposition 1 improved")]
pub fn prop1_improved(bound: &DurationBound, w: &Window) -> Certified {
    let p = prop1_bound(bound, w);
    let one = BigRational::one();
    let fail = &one - &p;
    if let Some(g) = w.gamma_u64() {
        if g.saturating_mul(rational_bits(&fail)) <= MAX_EXACT_BITS {
            return Certified::exact(&one - pow(fail, g as usize));
        }
    }
    let gamma = BigRational::from_integer(w.gamma().clone().into());
    Certified::enclosed(refine(|prec| {
        // 1 − exp(γ·ln(1 − p)), both steps without cancellation: the series for ln(1 − p)
        // when p is small, ln of the exact 1 − p otherwise (p may be within 2^−prec of 1).
        let ln = if p <= BigRational::new(1.into(), 2.into()) {
            Interval::ln_one_minus(&Interval::from_rational(&p, prec), prec)
        } else {
            Interval::from_rational(&fail, prec).ln(prec)
        }
        .expect("0 < p_det < 1");
        let y = ln.mul(&Interval::from_rational(&gamma, prec), prec);
        Interval::one_minus_exp(&y, prec)
    }))
}
