//! The analysis window of Proposition 1 and Lemma 2 and the constants built on it.
//!
//! ```text
//! Δ̲ = κ/(1−ρ)                          longest continuous jamming under Assumption 1
//! γ = min{k ∈ ℕ : kΔ > Δ̲} = ⌊Δ̲/Δ⌋ + 1  eq:gamma-def
//! Δ̂ = γΔ                               eq:Delta-hat-def
//! Δ̃ = (1−ρ)(Δ̂ − Δ̲)/(γ+1)              eq:qdef
//! q = Δ̃/Δ                              eq:qdef
//! ```
//!
//! Everything is an exact [`BigRational`] (γ a [`BigUint`]: it is unbounded).

use crate::params::DurationBound;
use num_bigint::BigUint;
use num_rational::BigRational;
use num_traits::{One, ToPrimitive};

/// γ, Δ̂, Δ̲, Δ̃ and q for one slot length Δ.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Window {
    delta: BigRational,
    delta_low: BigRational,
    gamma: BigUint,
    delta_hat: BigRational,
    delta_tilde: BigRational,
    q: BigRational,
}

impl Window {
    /// Compute the window of slot length `delta` (> 0) against the duration bound.
    ///
    /// # Example
    /// The paper's communication-aware example (κ = 0.2, ρ = 0.8, Δ = 0.001):
    /// ```
    /// use jamcheck::bounds::Window;
    /// use jamcheck::params::Params;
    /// use num_rational::BigRational;
    /// let p = Params::parse("0.2", "0.8", "0.001").unwrap();
    /// let w = Window::new(p.bound(), &p.deltas()[0]);
    /// assert_eq!(*w.gamma(), 1001u32.into());
    /// assert_eq!(*w.q(), BigRational::new(1.into(), 5010.into()));
    /// ```
    ///
    /// # Panics
    /// If `delta` ≤ 0 (impossible for a validated [`crate::params::Params`]).
    pub fn new(bound: &DurationBound, delta: &BigRational) -> Self {
        assert!(
            *delta > BigRational::from_integer(0.into()),
            "Δ must be > 0"
        );
        let delta_low = bound.longest_jam();
        // γ = ⌊Δ̲/Δ⌋ + 1: the least k with kΔ > Δ̲ (for k = ⌊Δ̲/Δ⌋, kΔ ≤ Δ̲).
        let ratio = &delta_low / delta;
        let gamma_int: num_bigint::BigInt = ratio.floor().to_integer() + 1;
        let gamma = gamma_int.to_biguint().expect("γ ≥ 1");
        let gamma_r = BigRational::from_integer(gamma_int);
        let delta_hat = &gamma_r * delta;
        let one = BigRational::one();
        let delta_tilde = (&one - bound.rho()) * (&delta_hat - &delta_low) / (&gamma_r + &one);
        let q = &delta_tilde / delta;
        Self {
            delta: delta.clone(),
            delta_low,
            gamma,
            delta_hat,
            delta_tilde,
            q,
        }
    }

    /// Δ, the slot length.
    pub fn delta(&self) -> &BigRational {
        &self.delta
    }
    /// Δ̲ = κ/(1−ρ).
    pub fn delta_low(&self) -> &BigRational {
        &self.delta_low
    }
    /// γ (eq:gamma-def).
    pub fn gamma(&self) -> &BigUint {
        &self.gamma
    }
    /// γ as a `u64` when it fits.
    pub fn gamma_u64(&self) -> Option<u64> {
        self.gamma.to_u64()
    }
    /// γ as an exact rational.
    pub fn gamma_rational(&self) -> BigRational {
        BigRational::from_integer(self.gamma.clone().into())
    }
    /// Δ̂ = γΔ (eq:Delta-hat-def).
    pub fn delta_hat(&self) -> &BigRational {
        &self.delta_hat
    }
    /// Δ̃ = (1−ρ)(Δ̂−Δ̲)/(γ+1) (eq:qdef).
    pub fn delta_tilde(&self) -> &BigRational {
        &self.delta_tilde
    }
    /// q = Δ̃/Δ (eq:qdef).
    pub fn q(&self) -> &BigRational {
        &self.q
    }
}
