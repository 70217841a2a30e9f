//! The worst case of one window at full budget, as an exactly solved discretized MDP.
//!
//! The tight bound (beyond the paper) says that every admissible attacker that does not know the
//! attempt times in advance leaves
//!
//! ```text
//! P[φ̂ = 1 | past] ≥ c^γ/γ!,   c = γ(1−ρ) − κ/Δ = (γ+1)q        (eq:gamma-def, eq:qdef)
//! ```
//!
//! This module computes the matching worst case from the attacker's side. One window
//! (eq:Delta-hat-def: γ slots of length Δ, eq:phi_hat_def) is split into γ·m cells of width
//! h = Δ/m. The attempt of slot s falls in a uniform cell of that slot, independently of the other
//! slots (Def:Communication, discretized). Before each cell the attacker decides jam / idle,
//! knowing the slot, the cell, its budget and whether this slot's attempt already happened
//! (attempts that happened were blocked, otherwise the window is lost for it). The budget is the
//! token bucket of Assumption 1 (`proofs/assumption1.md`, A1.1) in exact integer units
//! u = gcd(κ, ρh, h):
//!
//! ```text
//! K = κ/u, R = ρh/u, H = h/u          (integers, R < H)
//! jam a cell:   b ↦ b + R − H         allowed iff b + R − H ≥ 0 (paid in full)
//! idle a cell:  b ↦ min(K, b + R)
//! start:        b = K                 (full budget)
//! ```
//!
//! An attempt is blocked iff its cell is jammed. Backward induction over
//! (slot, cell, bucket, attempt seen) gives
//!
//! ```text
//! V_m = 1 − max_policies P[all γ attempts of the window blocked]
//! ```
//!
//! exactly. Every cell-level policy is an admissible, causal attacker of Assumption 1 (jam whole
//! cells; the bucket is exact), so V_m ≥ inf_attackers P[φ̂ = 1] ≥ c^γ/γ!; refining the cells
//! (m → km) only adds policies, so V_km ≤ V_m. `proofs/worst-case.md` proves that for κ > 0 the
//! continuous supremum of P[φ̂ = 0] is exactly 1 − c^γ/γ! (so V_m → c^γ/γ!), and that for κ = 0
//! no set of positive measure can be jammed at all (V_m = 1 for every m).
//!
//! # The integer DP
//! All probabilities are multiples of 1/m^γ. Let N(s, c, b, seen) be the largest number of
//! attempt-cell tuples (cells of slot s in c..m when the attempt is not seen yet, cells of the
//! later slots) that the attacker blocks from this state. Then
//!
//! ```text
//! N(s, c, b, false) = max_a [a = jam]·N(s, c+1, b′, true) + N(s, c+1, b′, false)
//! N(s, c, b, true)  = max_a N(s, c+1, b′, true)
//! N(s, m, b, false) = 0,  N(s, m, b, true) = N(s+1, 0, b, false),  N(γ, 0, b, false) = 1
//! ```
//!
//! and N(s,c,b,false) = (m−c)·m^(γ−s−1)·P(s,c,b,false), N(s,c,b,true) = m^(γ−s−1)·P(s,c,b,true),
//! where P is the probability-valued Bellman equation (the attempt lands in cell c with
//! conditional probability 1/(m−c)). Multiplying by a positive constant keeps every argmax, so
//! the integer DP has the same optimal policies and max P[blocked] = N(0, 0, K, false)/m^γ.

use super::window::Window;
use crate::exact::certified::Certified;
use crate::exact::rational_string;
use crate::params::DurationBound;
use num_bigint::{BigInt, BigUint};
use num_integer::Integer;
use num_rational::BigRational;
use num_traits::{One, ToPrimitive};
use serde_json::{json, Value};

/// Largest number of MDP states γ·m·(K+1)·2 that [`WorstCase::solve`] accepts (the policy is
/// one bit per state: 16 MiB at the limit; ≈ 0.5 s in release).
pub const MAX_STATES: u64 = 1 << 27;
/// Largest number of bucket levels K + 1 (the solver keeps four rows of K + 1 `u128`s: 64 MiB at
/// the limit).
pub const MAX_BUCKET_LEVELS: u64 = 1 << 20;
/// Largest log2 of m^γ (the tuple counts are `u128`).
pub const MAX_COUNT_BITS: u64 = 127;

/// Why the worst-case MDP cannot be solved for these inputs.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WorstCaseError {
    /// m = 0.
    #[error("cells = 0: the number m of cells per slot must be ≥ 1")]
    ZeroCells,
    /// The state space or the counts exceed the stated limits.
    #[error(
        "cells = {cells}: the worst-case MDP of one window has γ = {gamma} slots (eq:gamma-def) × \
         m = {cells} cells × K+1 = {levels} bucket levels (unit u = {unit}) × 2 = {states} \
         states and counts up to m^γ ≈ 2^{count_bits}; supported: ≤ {MAX_STATES} states, \
         ≤ {MAX_BUCKET_LEVELS} bucket levels, m^γ < 2^{MAX_COUNT_BITS}. Use fewer cells or a \
         smaller γ = ⌊κ/((1−ρ)Δ)⌋ + 1"
    )]
    TooLarge {
        /// γ (decimal).
        gamma: String,
        /// m.
        cells: u64,
        /// K + 1 (decimal).
        levels: String,
        /// The unit u, as `p/q`.
        unit: String,
        /// γ·m·(K+1)·2 (decimal).
        states: String,
        /// ⌈γ·log2 m⌉.
        count_bits: u64,
    },
}

/// The exact integer units of the bucket: u = gcd(κ, ρh, h) and κ, ρh, h as multiples of u.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnitScale {
    unit: BigRational,
    cell_width: BigRational,
    capacity: BigUint,
    refill: BigUint,
    cost: BigUint,
}

/// gcd of two non-negative rationals (gcd(0, x) = x): the largest r with a/r, b/r ∈ ℤ.
fn rational_gcd(a: &BigRational, b: &BigRational) -> BigRational {
    let l = a.denom().lcm(b.denom());
    let an = a.numer() * (&l / a.denom());
    let bn = b.numer() * (&l / b.denom());
    BigRational::new(an.gcd(&bn), l)
}

fn to_natural(r: &BigRational) -> BigUint {
    debug_assert!(r.is_integer());
    r.to_integer()
        .to_biguint()
        .expect("multiples of u are non-negative")
}

impl UnitScale {
    /// The units for the duration bound (κ, ρ), slot length Δ and m cells per slot.
    ///
    /// # Errors
    /// [`WorstCaseError::ZeroCells`] when m = 0.
    pub fn new(
        bound: &DurationBound,
        delta: &BigRational,
        cells: u64,
    ) -> Result<Self, WorstCaseError> {
        if cells == 0 {
            return Err(WorstCaseError::ZeroCells);
        }
        let h = delta / BigRational::from_integer(BigInt::from(cells));
        let rho_h = bound.rho() * &h;
        let unit = rational_gcd(&rational_gcd(bound.kappa(), &rho_h), &h);
        Ok(Self {
            capacity: to_natural(&(bound.kappa() / &unit)),
            refill: to_natural(&(&rho_h / &unit)),
            cost: to_natural(&(&h / &unit)),
            unit,
            cell_width: h,
        })
    }
    /// u = gcd(κ, ρh, h) (time, in the units of Δ).
    pub fn unit(&self) -> &BigRational {
        &self.unit
    }
    /// h = Δ/m, the cell width.
    pub fn cell_width(&self) -> &BigRational {
        &self.cell_width
    }
    /// K = κ/u, the bucket capacity in units.
    pub fn capacity(&self) -> &BigUint {
        &self.capacity
    }
    /// R = ρh/u, the refill per cell in units.
    pub fn refill(&self) -> &BigUint {
        &self.refill
    }
    /// H = h/u, the drain of one jammed cell in units (the net change is R − H < 0).
    pub fn cost(&self) -> &BigUint {
        &self.cost
    }
    /// A bucket level in units as a budget in time (b·u).
    pub fn to_time(&self, level: u64) -> BigRational {
        &self.unit * BigRational::from_integer(BigInt::from(level))
    }
}

/// The size of the MDP of one window, checked against the limits, with its integer units.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct StateSpace {
    /// γ, slots per window.
    pub gamma: u64,
    /// m, cells per slot.
    pub cells: u64,
    /// K = κ/u.
    pub capacity: u64,
    /// R = ρh/u.
    pub refill: u64,
    /// H = h/u.
    pub cost: u64,
    /// The exact units.
    pub scale: UnitScale,
}

impl StateSpace {
    /// Units and sizes of the m-cell MDP of one window.
    ///
    /// # Errors
    /// [`WorstCaseError::ZeroCells`] for m = 0, [`WorstCaseError::TooLarge`] when
    /// γ·m·(K+1)·2 > [`MAX_STATES`], K + 1 > [`MAX_BUCKET_LEVELS`] or m^γ ≥ 2^127. Nothing
    /// large is allocated.
    pub fn new(bound: &DurationBound, window: &Window, cells: u64) -> Result<Self, WorstCaseError> {
        let scale = UnitScale::new(bound, window.delta(), cells)?;
        let gamma_big = window.gamma().clone();
        let levels_big = scale.capacity() + 1u32;
        let states_big = &gamma_big * BigUint::from(cells) * &levels_big * 2u32;
        // ⌊log2 m^γ⌋ exactly when γ is small enough to form m^γ; otherwise (γ > 4096, m ≥ 2)
        // γ itself, a lower bound that is already far above the limit.
        let count_bits = match gamma_big.to_u32() {
            _ if cells == 1 => 0,
            Some(g) if g <= 4096 => BigUint::from(cells).pow(g).bits() - 1,
            _ => gamma_big.to_u64().unwrap_or(u64::MAX),
        };
        let too_large = || WorstCaseError::TooLarge {
            gamma: gamma_big.to_string(),
            cells,
            levels: levels_big.to_string(),
            unit: rational_string(scale.unit()),
            states: states_big.to_string(),
            count_bits,
        };
        if states_big > BigUint::from(MAX_STATES)
            || levels_big > BigUint::from(MAX_BUCKET_LEVELS)
            || count_bits >= MAX_COUNT_BITS
        {
            return Err(too_large());
        }
        let gamma = gamma_big.to_u64().expect("checked");
        let capacity = scale.capacity().to_u64().expect("checked");
        // R < H, but H = h/u need not be small when κ ≪ h: check that b + R fits.
        let (Some(refill), Some(cost)) = (scale.refill().to_u64(), scale.cost().to_u64()) else {
            return Err(too_large());
        };
        if refill.checked_add(capacity).is_none() {
            return Err(too_large());
        }
        Ok(Self {
            gamma,
            cells,
            capacity,
            refill,
            cost,
            scale,
        })
    }

    /// γ·m·(K+1)·2 (≤ [`MAX_STATES`]).
    pub fn states(&self) -> u64 {
        self.gamma * self.cells * (self.capacity + 1) * 2
    }
}

/// The optimal attacker of the discretized window: one decision bit per state.
///
/// States: slot in window `s < γ`, cell in slot `c < m`, bucket level `b ≤ K` (in units of
/// [`OptimalPolicy::scale`]), and whether this slot's attempt was already seen (and blocked).
/// The bucket starts at K (full budget) and moves by [`OptimalPolicy::next_bucket`]. Ties are
/// broken towards idle. The policy is optimal from every state (backward induction), so it can
/// also be followed from a non-full bucket; it maximises the probability that the *current*
/// window is entirely blocked.
///
/// A simulator attacker follows it cell by cell, with time measured from the window start
/// (b_k = kΔ̂) in cells of width [`UnitScale::cell_width`]:
///
/// ```
/// use jamcheck::bounds::worst_case::WorstCase;
/// use jamcheck::bounds::Window;
/// use jamcheck::params::Params;
/// let p = Params::parse("1/5", "4/5", "3/5").unwrap(); // γ = 2
/// let w = Window::new(p.bound(), &p.deltas()[0]);
/// let wc = WorstCase::solve(p.bound(), &w, 8).unwrap();
/// let pol = wc.policy();
/// let attempt_cells = [5, 2]; // where this window's two attempts fall
/// let mut b = pol.capacity(); // full budget, in units of pol.scale().unit()
/// let mut all_blocked = true;
/// for (slot, &a) in attempt_cells.iter().enumerate() {
///     for cell in 0..pol.cells() {
///         let jam = pol.jam(slot as u64, cell, b, cell > a).unwrap();
///         if cell == a && !jam {
///             all_blocked = false;
///         }
///         b = pol.next_bucket(b, jam).unwrap();
///     }
/// }
/// assert!(all_blocked); // 63 of the 64 attempt pairs are blocked (V_8 = 1/64)
/// assert_eq!(wc.blocked_tuples(), 63);
/// ```
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct OptimalPolicy {
    gamma: u64,
    cells: u64,
    capacity: u64,
    refill: u64,
    cost: u64,
    scale: UnitScale,
    bits: Vec<u64>,
}

impl OptimalPolicy {
    fn index(&self, slot: u64, cell: u64, bucket: u64, seen: bool) -> usize {
        ((((slot * self.cells + cell) * (self.capacity + 1) + bucket) << 1) | u64::from(seen))
            as usize
    }

    fn set(&mut self, slot: u64, cell: u64, bucket: u64, seen: bool) {
        let i = self.index(slot, cell, bucket, seen);
        self.bits[i / 64] |= 1 << (i % 64);
    }

    /// Jam cell `cell` of slot `slot` of the window, with bucket `bucket` (units) and the slot's
    /// attempt already seen or not? `None` when the state is out of range
    /// (slot ≥ γ, cell ≥ m or bucket > K). Always `false` when jamming is not allowed
    /// (bucket + R < H).
    pub fn jam(&self, slot: u64, cell: u64, bucket: u64, attempt_seen: bool) -> Option<bool> {
        if slot >= self.gamma || cell >= self.cells || bucket > self.capacity {
            return None;
        }
        let i = self.index(slot, cell, bucket, attempt_seen);
        Some(self.bits[i / 64] >> (i % 64) & 1 == 1)
    }

    /// The bucket after one cell: `Some(b + R − H)` after a jam (`None` if that is negative, or
    /// b > K), `Some(min(K, b + R))` after an idle cell.
    pub fn next_bucket(&self, bucket: u64, jam: bool) -> Option<u64> {
        if bucket > self.capacity {
            return None;
        }
        if jam {
            (bucket + self.refill).checked_sub(self.cost)
        } else {
            Some((bucket + self.refill).min(self.capacity))
        }
    }

    /// γ, the slots of the window.
    pub fn gamma(&self) -> u64 {
        self.gamma
    }
    /// m, the cells per slot.
    pub fn cells(&self) -> u64 {
        self.cells
    }
    /// K, the capacity (and the initial level) in units.
    pub fn capacity(&self) -> u64 {
        self.capacity
    }
    /// R, the refill per cell in units.
    pub fn refill(&self) -> u64 {
        self.refill
    }
    /// H, the drain per jammed cell in units.
    pub fn cost(&self) -> u64 {
        self.cost
    }
    /// The exact unit scaling (u, h, K, R, H as rationals / naturals).
    pub fn scale(&self) -> &UnitScale {
        &self.scale
    }

    /// The number of attempt-cell tuples (out of m^γ) whose γ attempts are all blocked when the
    /// attacker follows this policy from a full bucket, by forward propagation (independent of
    /// the backward induction that built the policy).
    pub fn blocked_tuples(&self) -> u128 {
        let levels = (self.capacity + 1) as usize;
        // not_seen[b]: tuples of the earlier slots (all blocked) reaching (s, c, b) before the
        // attempt of slot s; each of the m − c remaining cells of slot s extends them.
        // seen[b]: tuples of slots ≤ s (all blocked) reaching (s, c, b) after the attempt.
        let mut not_seen = vec![0u128; levels];
        not_seen[self.capacity as usize] = 1;
        let mut seen = vec![0u128; levels];
        for s in 0..self.gamma {
            for c in 0..self.cells {
                let mut ns = vec![0u128; levels];
                let mut se = vec![0u128; levels];
                for b in 0..levels as u64 {
                    for (flag, w) in [(false, not_seen[b as usize]), (true, seen[b as usize])] {
                        if w == 0 {
                            continue;
                        }
                        let jam = self.jam(s, c, b, flag).expect("in range");
                        let nb = self
                            .next_bucket(b, jam)
                            .expect("policy jams only when allowed")
                            as usize;
                        if flag {
                            se[nb] += w;
                        } else {
                            // attempt in cell c: blocked iff jammed; otherwise it stays unseen.
                            if jam {
                                se[nb] += w;
                            }
                            ns[nb] += w;
                        }
                    }
                }
                not_seen = ns;
                seen = se;
            }
            // End of the slot: an unseen attempt has no cell left; seen ones start the next slot.
            not_seen = seen;
            seen = vec![0u128; levels];
        }
        not_seen.iter().sum()
    }
}

/// The solved worst case of one window at full budget.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WorstCase {
    blocked_tuples: u128,
    total_tuples: u128,
    policy: OptimalPolicy,
}

impl WorstCase {
    /// Solve the m-cell MDP of one window of `window` (γ, Δ) under `bound` (κ, ρ) exactly.
    ///
    /// # Errors
    /// [`WorstCaseError::ZeroCells`] for m = 0, [`WorstCaseError::TooLarge`] when
    /// γ·m·(K+1)·2 > [`MAX_STATES`], K + 1 > [`MAX_BUCKET_LEVELS`] or m^γ ≥ 2^127 (e.g. the paper's
    /// γ = 1001 example with m = 64). Nothing large is allocated before the check.
    pub fn solve(
        bound: &DurationBound,
        window: &Window,
        cells: u64,
    ) -> Result<Self, WorstCaseError> {
        let space = StateSpace::new(bound, window, cells)?;
        let StateSpace {
            gamma,
            cells,
            capacity,
            refill,
            cost,
            ..
        } = space;
        let total_tuples = u128::from(cells).pow(gamma as u32);
        let mut policy = OptimalPolicy {
            gamma,
            cells,
            capacity,
            refill,
            cost,
            bits: vec![0u64; space.states().div_ceil(64) as usize],
            scale: space.scale,
        };
        let levels = (capacity + 1) as usize;
        // Rows at cell c + 1 of the current slot (see the module docs for the recurrences).
        let mut next_false = vec![0u128; levels];
        let mut next_true = vec![1u128; levels]; // N(γ−1, m, b, true) = 1
        let mut cur_false = vec![0u128; levels];
        let mut cur_true = vec![0u128; levels];
        for s in (0..gamma).rev() {
            for c in (0..cells).rev() {
                for b in 0..=capacity {
                    let idle_b = (b + refill).min(capacity) as usize;
                    let jam_b = (b + refill).checked_sub(cost).map(|x| x as usize);
                    // seen = true: jamming after the attempt only spends budget, but both
                    // actions are in the MDP.
                    let t_idle = next_true[idle_b];
                    let f_idle = next_false[idle_b];
                    let (t, f) = match jam_b {
                        Some(j) => {
                            let t_jam = next_true[j];
                            let f_jam = next_true[j] + next_false[j];
                            if t_jam > t_idle {
                                policy.set(s, c, b, true);
                            }
                            if f_jam > f_idle {
                                policy.set(s, c, b, false);
                            }
                            (t_idle.max(t_jam), f_idle.max(f_jam))
                        }
                        None => (t_idle, f_idle),
                    };
                    cur_true[b as usize] = t;
                    cur_false[b as usize] = f;
                }
                std::mem::swap(&mut cur_true, &mut next_true);
                std::mem::swap(&mut cur_false, &mut next_false);
            }
            // Now next_false = N(s, 0, ·, false) = N(s−1, m, ·, true); N(s−1, m, ·, false) = 0.
            std::mem::swap(&mut next_true, &mut next_false);
            next_false.iter_mut().for_each(|x| *x = 0);
        }
        let blocked_tuples = next_true[capacity as usize];
        Ok(Self {
            blocked_tuples,
            total_tuples,
            policy,
        })
    }

    /// m, the cells per slot.
    pub fn cells(&self) -> u64 {
        self.policy.cells
    }
    /// The largest number of blocked attempt-cell tuples, out of m^γ.
    pub fn blocked_tuples(&self) -> u128 {
        self.blocked_tuples
    }
    /// m^γ.
    pub fn total_tuples(&self) -> u128 {
        self.total_tuples
    }
    /// max over cell-level attackers of P[φ̂ = 0] (all γ attempts blocked), exactly.
    pub fn blocked(&self) -> BigRational {
        BigRational::new(self.blocked_tuples.into(), self.total_tuples.into())
    }
    /// V_m = 1 − max P[φ̂ = 0], the worst-case success probability of the window, exactly.
    pub fn success(&self) -> BigRational {
        BigRational::one() - self.blocked()
    }
    /// V_m as a [`Certified`] (exact, with its enclosure).
    pub fn success_certified(&self) -> Certified {
        Certified::exact(self.success())
    }
    /// The optimal policy.
    pub fn policy(&self) -> &OptimalPolicy {
        &self.policy
    }

    /// JSON `{cells, exact, lo, hi, log10, log10_enclosure}` of V_m.
    pub fn to_json(&self) -> Value {
        let mut v = self.success_certified().to_json();
        v["cells"] = json!(self.cells());
        v
    }
}

/// c = γ(1−ρ) − κ/Δ = (γ+1)q (eq:qdef), the Irwin–Hall argument of the tight bound (from
/// [`super::lemma2_tight::tight_constant`], its one home).
pub fn tight_c(_bound: &DurationBound, window: &Window) -> BigRational {
    super::lemma2_tight::tight_constant(window)
}

/// c^γ/γ! exactly (the bound of [`super::lemma2_tight`]), for comparison with V_m; `None` when
/// it is known only as a certified enclosure (large γ).
pub fn irwin_hall_local(_bound: &DurationBound, window: &Window) -> Option<BigRational> {
    super::lemma2_tight::lemma2_tight_bound(window)
        .exact_value()
        .cloned()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn solve(k: &str, r: &str, d: &str, m: u64) -> WorstCase {
        let p = Params::parse(k, r, d).unwrap();
        let w = Window::new(p.bound(), &p.deltas()[0]);
        WorstCase::solve(p.bound(), &w, m).unwrap()
    }

    #[test]
    fn units_by_hand() {
        // κ = 1/5, ρ = 4/5, Δ = 3/5, m = 64: h = 3/320, ρh = 3/400; over 1600: 320, 12, 15.
        let p = Params::parse("1/5", "4/5", "3/5").unwrap();
        let s = UnitScale::new(p.bound(), &p.deltas()[0], 64).unwrap();
        assert_eq!(*s.unit(), BigRational::new(1.into(), 1600.into()));
        assert_eq!(
            (s.capacity(), s.refill(), s.cost()),
            (&320u32.into(), &12u32.into(), &15u32.into())
        );
    }

    #[test]
    fn forward_evaluation_of_the_policy_matches_the_solver() {
        for (k, r, d) in [
            ("1/5", "4/5", "3/5"),
            ("1/5", "1/2", "1/2"),
            ("1/3", "1/4", "1/5"),
        ] {
            for m in [1, 2, 3, 5, 8] {
                let wc = solve(k, r, d, m);
                assert_eq!(wc.policy().blocked_tuples(), wc.blocked_tuples());
            }
        }
    }

    #[test]
    fn gamma_1001_with_64_cells_is_refused_cleanly() {
        let p = Params::parse("0.2", "0.8", "0.001").unwrap();
        let w = Window::new(p.bound(), &p.deltas()[0]);
        let e = WorstCase::solve(p.bound(), &w, 64).unwrap_err();
        assert!(matches!(e, WorstCaseError::TooLarge { .. }), "{e}");
        assert!(e.to_string().contains("γ = 1001"), "{e}");
        assert_eq!(
            WorstCase::solve(p.bound(), &w, 0).unwrap_err(),
            WorstCaseError::ZeroCells
        );
    }
}
