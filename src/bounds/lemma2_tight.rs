//! A sharper Lemma 2 (Lemma:Positive-prob) that holds for **every** attacker satisfying
//! Assumption 1 (Assumption:duration_sync, eq:attack-duration-condition) whose jamming at time t
//! depends only on what happened strictly before t (it may observe all past attempts of all
//! agents and randomise, but does not know an attempt time before it happens):
//!
//! ```text
//! P[φ̂ₖⁱ = 1 | ℋᵢₖ₋₁] ≥ c^γ/γ!,   c = γ(1−ρ) − κ/Δ = (γ+1)q,   0 < c ≤ 1 − ρ
//! ```
//!
//! (γ, q from eq:gamma-def and eq:qdef, per agent: it also holds for heterogeneous Δⁱ).
//! The proof (`proofs/lemma2-tight.md`) couples the γ attempt offsets of the window with
//! i.i.d. uniforms W₁..W_γ on [0, Δ) such that an all-blocked window forces
//! Σ Wⱼ ≤ κ + ρΔ̂; hence P[φ̂ = 0] ≤ P[IH_γ ≤ γ − c] and P[φ̂ = 1] ≥ P[IH_γ < c] = c^γ/γ!
//! (Irwin–Hall CDF, valid because c ≤ 1). Since (γ+1)^γ/γ! ≥ 2 with equality iff γ = 1, this
//! implies the paper's 2q^γ (eq:Phi-last-prob-1).
//!
//! For the paper's example (κ = 0.2, ρ = 0.8, Δ = 0.001) γ = 1001 and c = 1/5:
//! 5^(−1001)/1001! ≈ 10^(−3270.274), against 2q^γ ≈ 10^(−3703.237).
//!
//! The value is exact while it fits [`MAX_EXACT_BITS`]; beyond (γ up to 2^40 and more) it is a
//! certified enclosure of exp(γ ln c − ln γ!), with ln γ! from [`ln_factorial`]: the exact
//! factorial up to [`LN_FACT_EXACT_UP_TO`], else the Stirling series with its enveloping
//! remainder (DLMF §5.11(ii): for real x > 0 the remainder after a term is bounded in magnitude
//! by the first neglected term and has its sign), anchored at the exact ln(1024!) so that no
//! value of π is needed.

use super::window::Window;
use crate::exact::certified::{rational_bits, refine, Certified, MAX_EXACT_BITS};
use crate::exact::Interval;
use num_bigint::{BigInt, BigUint};
use num_rational::BigRational;
use num_traits::{pow, One, ToPrimitive, Zero};

/// Up to this n, ln n! is the logarithm of the exact n!; beyond, the Stirling series.
pub const LN_FACT_EXACT_UP_TO: u64 = 1024;

/// Stirling terms used: B₂ … B_{2·STIRLING_TERMS}; the remainder is bounded by the next one.
const STIRLING_TERMS: usize = 10;

/// c = γ(1−ρ) − κ/Δ = (γ+1)q, the sharper Lemma 2's constant (exact; 0 < c ≤ 1 − ρ).
///
/// # Example
/// ```
/// use jamcheck::bounds::{lemma2_tight::tight_constant, Window};
/// use jamcheck::params::Params;
/// use num_rational::BigRational;
/// // κ = 0.2, ρ = 0.8, Δ = 0.001: γ = 1001, c = 1001·(1/5) − 200 = 1/5.
/// let p = Params::parse("0.2", "0.8", "0.001").unwrap();
/// let w = Window::new(p.bound(), &p.deltas()[0]);
/// assert_eq!(tight_constant(&w), BigRational::new(1.into(), 5.into()));
/// ```
pub fn tight_constant(w: &Window) -> BigRational {
    (w.gamma_rational() + BigRational::one()) * w.q()
}

/// The lower bound c^γ/γ! on P[φ̂ₖⁱ = 1 | ℋᵢₖ₋₁] for every attacker that does not know attempt
/// times in advance (see the module docs): exact when small enough, else a certified enclosure.
///
/// # Example
/// ```
/// use jamcheck::bounds::{lemma2_tight_bound, Window};
/// use jamcheck::params::Params;
/// use num_rational::BigRational;
/// // κ = 1/5, ρ = 4/5, Δ = 3/5: Δ̲ = 1, γ = 2, c = 2/5 − 1/3 = 1/15, c²/2! = 1/450.
/// let p = Params::parse("1/5", "4/5", "3/5").unwrap();
/// let w = Window::new(p.bound(), &p.deltas()[0]);
/// assert_eq!(lemma2_tight_bound(&w).exact_value(), Some(&BigRational::new(1.into(), 450.into())));
/// ```
#[doc(alias = "Lemma 2")]
#[doc(alias = "Lemma:Positive-prob")]
pub fn lemma2_tight_bound(w: &Window) -> Certified {
    let c = tight_constant(w);
    if let Some(g) = w.gamma_u64() {
        let per_factor = rational_bits(&c).saturating_add(64 - g.leading_zeros() as u64);
        if g.saturating_mul(per_factor) <= MAX_EXACT_BITS {
            let fact: BigInt = (1..=g).map(BigInt::from).product();
            return Certified::exact(pow(c, g as usize) / BigRational::from_integer(fact));
        }
    }
    Certified::enclosed(lemma2_tight_interval(w))
}

/// A certified enclosure of c^γ/γ! (refined to ≥ 16 significant digits), always through the
/// logarithm (also where the exact value is available: the tests compare the two paths).
pub fn lemma2_tight_interval(w: &Window) -> Interval {
    refine(|prec| lemma2_tight_interval_at(w, prec))
}

/// A certified enclosure of c^γ/γ! = exp(γ ln c − ln γ!) at `prec` bits.
pub fn lemma2_tight_interval_at(w: &Window, prec: u32) -> Interval {
    let wp = prec + 64;
    let c = Interval::from_rational(&tight_constant(w), wp);
    let ln_c = c.ln(wp).expect("c > 0 (eq:gamma-def: γΔ > Δ̲)");
    let gamma = Interval::from_bigint(&BigInt::from(w.gamma().clone()), wp);
    let y = gamma.mul(&ln_c, wp).sub(&ln_factorial(w.gamma(), wp), wp);
    y.exp(prec)
}

/// The Bernoulli numbers B₀ … B_m, exactly (Σ_{k≤j} C(j+1, k) B_k = 0 for j ≥ 1).
fn bernoulli(m: usize) -> Vec<BigRational> {
    let mut b: Vec<BigRational> = vec![BigRational::one()];
    for j in 1..=m {
        // B_j = −(1/(j+1)) Σ_{k<j} C(j+1, k) B_k
        let mut s = BigRational::zero();
        let mut binom = BigInt::one(); // C(j+1, 0)
        for (k, bk) in b.iter().enumerate() {
            s += BigRational::from_integer(binom.clone()) * bk;
            binom = binom * BigInt::from(j + 1 - k) / BigInt::from(k + 1);
        }
        b.push(-s / BigRational::from_integer(BigInt::from(j + 1)));
    }
    b
}

/// Term j of the Stirling series, B_{2j}/(2j(2j−1)x^{2j−1}), exactly.
fn stirling_term(bern: &[BigRational], j: usize, x: &BigInt) -> BigRational {
    let den = BigInt::from(2 * j * (2 * j - 1)) * pow(x.clone(), 2 * j - 1);
    &bern[2 * j] / BigRational::from_integer(den)
}

/// S(x) = (x + ½) ln x − x + Σ_{j ≤ STIRLING_TERMS} B_{2j}/(2j(2j−1)x^{2j−1}): ln x! minus
/// ½ ln 2π minus the remainder.
fn stirling_main(bern: &[BigRational], x: &BigInt, prec: u32) -> Interval {
    let xi = Interval::from_bigint(x, prec);
    let half = BigRational::new(1.into(), 2.into());
    let x_half = Interval::from_rational(&(BigRational::from_integer(x.clone()) + half), prec);
    let ln_x = xi.ln(prec).expect("x ≥ 1");
    let series: BigRational = (1..=STIRLING_TERMS)
        .map(|j| stirling_term(bern, j, x))
        .sum();
    x_half
        .mul(&ln_x, prec)
        .sub(&xi, prec)
        .add(&Interval::from_rational(&series, prec), prec)
}

/// A certified enclosure of ln n! at `prec` bits (n ≥ 0; ln 0! = 0).
///
/// n ≤ [`LN_FACT_EXACT_UP_TO`]: ln of the exact n!. Otherwise, with S the truncated Stirling
/// series and N₀ = [`LN_FACT_EXACT_UP_TO`],
/// `ln n! = ln N₀! + S(n) − S(N₀) + R(n) − R(N₀)`, where each remainder R lies between 0 and
/// the first neglected term T(x) = B₂₂/(22·21·x²¹) > 0 (DLMF §5.11(ii)); so
/// `ln n! ∈ ln N₀! + S(n) − S(N₀) + [−T(N₀), T(n)]`. The constant ½ ln 2π cancels.
///
/// # Example
/// ```
/// use jamcheck::bounds::lemma2_tight::ln_factorial;
/// use jamcheck::exact::Interval;
/// use num_bigint::BigUint;
/// // ln 5! = ln 120.
/// let l = ln_factorial(&BigUint::from(5u32), 128);
/// let ln120 = Interval::from_i64(120).ln(128).unwrap();
/// assert!(l.lo() <= ln120.hi() && ln120.lo() <= l.hi());
/// ```
pub fn ln_factorial(n: &BigUint, prec: u32) -> Interval {
    let n0 = LN_FACT_EXACT_UP_TO;
    if let Some(small) = n.to_u64().filter(|&v| v <= n0) {
        if small <= 1 {
            return Interval::zero();
        }
        let fact: BigInt = (2..=small).map(BigInt::from).product();
        return Interval::from_bigint(&fact, prec + 16)
            .ln(prec)
            .expect("n! ≥ 1");
    }
    let wp = prec + 32;
    let bern = bernoulli(2 * STIRLING_TERMS + 2);
    let x = BigInt::from(n.clone());
    let x0 = BigInt::from(n0);
    let anchor = ln_factorial(&BigUint::from(n0), wp);
    let next = STIRLING_TERMS + 1;
    let t_n = stirling_term(&bern, next, &x);
    let t_n0 = stirling_term(&bern, next, &x0);
    debug_assert!(t_n0 > BigRational::zero(), "B₂₂ > 0");
    let rem = Interval::new(
        Interval::from_rational(&-t_n0, wp).lo().clone(),
        Interval::from_rational(&t_n, wp).hi().clone(),
    );
    anchor
        .add(&stirling_main(&bern, &x, wp), wp)
        .sub(&stirling_main(&bern, &x0, wp), wp)
        .add(&rem, wp)
        .round_out(prec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    #[test]
    fn bernoulli_numbers_match_the_table() {
        // B₁ = −1/2, B₂ = 1/6, B₄ = −1/30, B₆ = 1/42, B₁₂ = −691/2730, B₂₂ = 854513/138.
        let b = bernoulli(22);
        assert_eq!(b[1], r(-1, 2));
        assert_eq!(b[2], r(1, 6));
        assert_eq!(b[4], r(-1, 30));
        assert_eq!(b[6], r(1, 42));
        assert_eq!(b[12], r(-691, 2730));
        assert_eq!(b[22], r(854513, 138));
        assert!(b[3].is_zero() && b[21].is_zero());
    }

    #[test]
    fn ln_factorial_stirling_contains_the_exact_value_just_above_the_switch() {
        // n = 1025..1030 and 4000: compare the Stirling path with ln of the exact n!.
        for n in [1025u64, 1026, 1030, 4000] {
            let st = ln_factorial(&BigUint::from(n), 200);
            let fact: BigInt = (2..=n).map(BigInt::from).product();
            let exact = Interval::from_bigint(&fact, 400).ln(300).unwrap();
            assert!(st.lo() <= exact.lo() && exact.hi() <= st.hi(), "n = {n}");
            assert!(st.rel_width_approx() < 1e-40, "n = {n}: too wide");
        }
    }

    #[test]
    fn paper_example_is_exact_and_matches_the_log() {
        let p = Params::parse("0.2", "0.8", "0.001").unwrap();
        let w = Window::new(p.bound(), &p.deltas()[0]);
        let t = lemma2_tight_bound(&w);
        let exact = t.exact_value().expect("≈ 11 000 bits: exact");
        // The enclosure path contains it.
        assert!(lemma2_tight_interval(&w).contains_rational(exact));
        // log10 = −1001·log10 5 − log10 1001!: compare with an independent sum of logs.
        let l = t.log10().unwrap();
        let mut s = Interval::from_rational(&r(1, 5), 128).log10(128).unwrap();
        s = s.mul(&Interval::from_i64(1001), 128);
        for k in 2..=1001i64 {
            s = s.sub(&Interval::from_i64(k).log10(128).unwrap(), 128);
        }
        assert!(l.lo() <= s.hi() && s.lo() <= l.hi());
    }
}
