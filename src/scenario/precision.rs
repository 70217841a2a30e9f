//! Whether the fast `f64` engine can resolve a scenario's time scales up to its horizon H, or
//! the run must be made in exact arithmetic: no verdict may rest on float error.
//!
//! ```text
//! f64 resolves t ∈ [0, H] to H·2⁻⁵³; we ask for a margin of 2¹³ below every time scale s:
//!     s ≥ H·2⁻⁴⁰   for s ∈ {Δⁱ, Tⁱ}
//! periodic (eq:example_attacks): the phase tσ mod 1 must be resolved against ρ and 1 − ρ:
//!     H·σ·2⁻⁴⁰ ≤ min(ρ, 1 − ρ)
//! random: interval ends are dyadics on the grid 2⁻⁴⁰, exact in f64 for t < 2¹², so H < 2¹²
//! pinpoint: width w = 0 or w ≥ H·2⁻⁴⁰;  schedule: every length and gap ≥ H·2⁻⁴⁰;
//! optimal: its cell width Δ/m ≥ H·2⁻⁴⁰
//! ```
//! (Found by σ = 10¹⁴ and 10¹⁵ periodic attacks on `nonvacuous`, where f64 never reaches
//! consensus while the exact run does.)
use super::{PerAgent, Scenario, Seen};
use crate::attack::AttackSpec;
use crate::exact::rational_string;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed};

/// The margin: time scales must be ≥ H·2^-RESOLUTION_BITS.
pub const RESOLUTION_BITS: u32 = 40;

impl Scenario {
    /// `None` when the f64 engine resolves every time scale of the scenario up to its horizon;
    /// otherwise the reason why the run must be exact.
    pub fn float_unresolved(&self) -> Option<String> {
        let h = self.horizon().clone();
        let floor = &h / BigRational::from_integer(BigInt::one() << RESOLUTION_BITS);
        let below = |s: &BigRational| s.is_positive() && *s < floor;
        let small = |what: &str, s: &BigRational| -> Option<String> {
            below(s).then(|| {
                format!(
                    "{what} = {} is below H·2^-{RESOLUTION_BITS} for the horizon H = {}",
                    rational_string(s),
                    rational_string(&h)
                )
            })
        };
        // The first agent whose Δⁱ (then Tⁱ) is too small, comparing each distinct value once
        // (10⁶ agents share a few) and naming only that agent. Entries 0..m of a per-agent list
        // are its m stored values, in order, and every later entry repeats one of them: the
        // first stored value below is the first entry below, at the same index.
        fn first_below(
            list: &PerAgent,
            below: impl Fn(&BigRational) -> bool,
        ) -> Option<(usize, &BigRational)> {
            let mut fine = Seen::default();
            list.values().iter().enumerate().find(|(_, v)| {
                if fine.contains(v) {
                    return false;
                }
                let b = below(v);
                if !b {
                    fine.insert(*v);
                }
                b
            })
        }
        if let Some((i, d)) = first_below(self.deltas(), below) {
            return small(&format!("Δ[{}]", i + 1), d);
        }
        // Tⁱ: the hold expiries πⁱ + Tⁱ are compared with attempt times.
        if let Some((i, t)) = first_below(self.holds(), below) {
            return small(&format!("T[{}]", i + 1), t);
        }
        match self.attack() {
            AttackSpec::Periodic { bound, sigma } => {
                let rho = bound.rho();
                let one = BigRational::one();
                if rho.is_positive() && *rho < one {
                    let margin = rho.clone().min(&one - rho);
                    // H·σ·2⁻⁴⁰ = σ·floor must stay ≤ min(ρ, 1 − ρ).
                    if sigma * &floor > margin {
                        return Some(format!(
                            "the periodic attack's phase tσ (σ = {}) is not resolved by f64 up to \
                             H = {}: H·σ·2^-{RESOLUTION_BITS} > min(ρ, 1 − ρ)",
                            rational_string(sigma),
                            rational_string(&h)
                        ));
                    }
                }
            }
            AttackSpec::Random { .. } => {
                if h >= BigRational::from_integer(BigInt::one() << 12) {
                    return Some(format!(
                        "the random attack's interval ends are exact in f64 only for t < 2^12; \
                         H = {}",
                        rational_string(&h)
                    ));
                }
            }
            AttackSpec::Pinpoint { width, .. } => {
                if let Some(r) = small("the pinpoint width", width) {
                    return Some(r);
                }
            }
            AttackSpec::Schedule { intervals, .. } => {
                let mut last_end: Option<BigRational> = None;
                for (k, (a, tau)) in intervals.iter().enumerate() {
                    if let Some(r) = small(&format!("interval {} length", k + 1), tau) {
                        return Some(r);
                    }
                    if let Some(e) = &last_end {
                        let gap = a - e;
                        if let Some(r) = small(&format!("the gap before interval {}", k + 1), &gap)
                        {
                            return Some(r);
                        }
                    }
                    last_end = Some(a + tau);
                }
            }
            AttackSpec::Optimal { table, .. } => {
                if let Some(r) = small("the optimal attacker's cell width Δ/m", &table.cell_width())
                {
                    return Some(r);
                }
            }
            AttackSpec::Aware { .. } | AttackSpec::None { .. } | AttackSpec::Clairvoyant { .. } => {
            }
        }
        None
    }
}
