//! Exact window success probabilities under the communication-aware attack eq:wiser-h-tau-1
//! (subsec:Consensus-Under-Communication-Aw), as a function of the budget at the window start;
//! their minimum over the budget is the exact constant of Lemma:Positive-prob for this attacker.
//!
//! Setting (common Δ, as in the simulator's `attack::aware`): in slot [lΔ, (l+1)Δ) with budget
//! b at lΔ the attacker jams the closed interval [lΔ, lΔ + min(t̄ₗ − lΔ, s(b))], where t̄ₗ is the
//! last attempt of the K *target* agents in the slot (K = N: the paper's attacker) and
//! s(b) = min(Δ, b/(1−ρ)); the budget is a token bucket of capacity κ, drained at rate 1 − ρ
//! while jamming and refilled at rate ρ otherwise. Offsets are i.i.d. U[0, Δ). For a target
//! agent i with offset U (t̄ ≥ its attempt):
//!
//! ```text
//! blocked  ⇔  U ≤ s(b),          b' = min(κ, b + ρΔ − L),   L = min(T̄, s(b)),
//! P[blocked, L ≤ x] = (x/Δ)^K (x < s),   P[blocked, L = s] = s/Δ − (s/Δ)^K.
//! ```
//!
//! So fₘ(b) = P[the next m attempts of agent i are all blocked | budget b] satisfies f₀ = 1 and
//!
//! ```text
//! fₘ(b) = ∫₀^{s} K x^{K−1} Δ^{−K} fₘ₋₁(min(κ, b+ρΔ−x)) dx + (s/Δ − (s/Δ)^K) fₘ₋₁(min(κ, b+ρΔ−s))
//! ```
//!
//! and P[φ̂ₖⁱ = 1 | b(kΔ̂) = b] = 1 − f_γ(b). Every fₘ is a piecewise polynomial in b with
//! rational breakpoints and coefficients; [`aware_exact`] computes it exactly with
//! [`BigRational`]s, reports the value at full budget b = κ and the minimum over b ∈ [0, κ]
//! (exact when attained at a breakpoint or endpoint, else a certified enclosure obtained by
//! Descartes-rule isolation of the critical points), and refuses sizes beyond [`MAX_GAMMA`],
//! [`MAX_DEGREE`], [`MAX_KERNEL_WORK`], [`MAX_PIECES`] or [`MAX_BITS`] with
//! [`AwareExactError::OutOfReach`]. By
//! `proofs/lemma2-tight.md` the minimum is ≥ c^γ/γ! ([`super::lemma2_tight`]).

use super::window::Window;
use crate::exact::certified::{rational_bits, Certified, PREC};
use crate::exact::rational_string;
use crate::exact::{Dyadic, Interval, Round};
use crate::params::DurationBound;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, Signed, Zero};
use serde_json::{json, Value};

mod minimum;
mod report;

use minimum::minimum;
pub use report::{describe_targets, status, AwareSection};

type Q = BigRational;

/// Largest γ handled exactly.
pub const MAX_GAMMA: u64 = 12;
/// Largest polynomial degree (≈ γ·K) handled exactly.
pub const MAX_DEGREE: usize = 160;
/// Largest number of polynomial pieces of one fₘ.
pub const MAX_PIECES: usize = 4096;
/// Largest total size (numerator + denominator bits of all coefficients) of one fₘ: a
/// deterministic work limit (a few seconds in release at the limit).
pub const MAX_BITS: u64 = 1 << 17;

/// Largest K³·B², B = bits of κ + bits of ρ + 2·bits of Δ (numerator and denominator bits of
/// each): a work limit checked before the kernel K Δ^{−K} (b + ρΔ − y)^{K−1} is expanded,
/// whose ≈ K²/2 coefficients have ≈ K·B bits each and are reduced by gcds, quadratic in their
/// size. Measured in release: K = 160 with κ = 1/10, ρ = 1/2, Δ = 1 (B = 10) is 4.1·10⁸, 14 s;
/// K = 64 with Δ = 10⁵, ρ = 10⁻⁵ (B = 59) is 9.1·10⁸, 5–8 s; K = 64 with Δ = 10¹², ρ = 10⁻¹⁰
/// (B = 122, 3.9·10⁹) took 18 s, and with ρ = 10⁻³⁰⁰ (found by `tests/hostile.rs`) had not
/// ended after 60 s.
pub const MAX_KERNEL_WORK: u64 = 1 << 30;

/// Why the exact window probabilities are not available.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum AwareExactError {
    /// N = 0.
    #[error(
        "--agents: N = 0, but the communication-aware attack (eq:wiser-h-tau-1) needs at least \
         one agent (N ≥ 1)"
    )]
    NoAgents,
    /// K outside 1..=N.
    #[error(
        "--targets: K = {targets} must satisfy 1 ≤ K ≤ N = {agents} (the attack eq:wiser-h-tau-1 \
         jams until the last attempt of K of the N agents, including the agent analysed)"
    )]
    Targets {
        /// K.
        targets: u64,
        /// N.
        agents: u64,
    },
    /// The Δⁱ differ.
    #[error(
        "--attack aware: the communication-aware attack (eq:wiser-h-tau-1) is defined for a \
         common slot length Δ (subsec:Consensus-Under-Communication-Aw), {0} slot lengths Δⁱ \
         that are not all equal were given"
    )]
    NoCommonDelta(usize),
    /// The computation is too large.
    #[error("out of reach for exact computation: {0}")]
    OutOfReach(String),
}

/// A polynomial with rational coefficients (ascending powers, no trailing zeros).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Poly(Vec<Q>);

impl Poly {
    fn new(mut c: Vec<Q>) -> Self {
        while c.last().is_some_and(Zero::is_zero) {
            c.pop();
        }
        Poly(c)
    }
    fn zero() -> Self {
        Poly(Vec::new())
    }
    fn constant(c: Q) -> Self {
        Poly::new(vec![c])
    }
    /// αx + β.
    fn affine(alpha: &Q, beta: &Q) -> Self {
        Poly::new(vec![beta.clone(), alpha.clone()])
    }
    /// The coefficients, constant term first.
    pub fn coefficients(&self) -> &[Q] {
        &self.0
    }
    /// The degree (`None` for the zero polynomial).
    pub fn degree(&self) -> Option<usize> {
        self.0.len().checked_sub(1)
    }
    fn is_zero(&self) -> bool {
        self.0.is_empty()
    }
    /// p(x), exactly (Horner).
    pub fn eval(&self, x: &Q) -> Q {
        let mut acc = Q::zero();
        for c in self.0.iter().rev() {
            acc = acc * x + c;
        }
        acc
    }
    fn add(&self, o: &Poly) -> Poly {
        let n = self.0.len().max(o.0.len());
        let z = Q::zero();
        Poly::new(
            (0..n)
                .map(|i| self.0.get(i).unwrap_or(&z) + o.0.get(i).unwrap_or(&z))
                .collect(),
        )
    }
    fn sub(&self, o: &Poly) -> Poly {
        self.add(&o.scale(&-Q::one()))
    }
    fn scale(&self, k: &Q) -> Poly {
        Poly::new(self.0.iter().map(|c| c * k).collect())
    }
    fn mul(&self, o: &Poly) -> Poly {
        if self.is_zero() || o.is_zero() {
            return Poly::zero();
        }
        let mut c = vec![Q::zero(); self.0.len() + o.0.len() - 1];
        for (i, a) in self.0.iter().enumerate() {
            for (j, b) in o.0.iter().enumerate() {
                c[i + j] += a * b;
            }
        }
        Poly::new(c)
    }
    fn derivative(&self) -> Poly {
        Poly::new(
            self.0
                .iter()
                .enumerate()
                .skip(1)
                .map(|(i, c)| c * Q::from_integer(BigInt::from(i)))
                .collect(),
        )
    }
    /// p(αx + β).
    fn compose_affine(&self, alpha: &Q, beta: &Q) -> Poly {
        let lin = Poly::affine(alpha, beta);
        let mut acc = Poly::zero();
        for c in self.0.iter().rev() {
            acc = acc.mul(&lin).add(&Poly::constant(c.clone()));
        }
        acc
    }
    /// A bound on |p(x)| for |x| ≤ m.
    fn abs_bound(&self, m: &Q) -> Q {
        let mut acc = Q::zero();
        for c in self.0.iter().rev() {
            acc = acc * m + c.abs();
        }
        acc
    }
}

/// One piece of a piecewise polynomial: `poly` on [lo, hi].
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Piece {
    /// Left end.
    pub lo: Q,
    /// Right end.
    pub hi: Q,
    /// The polynomial on [lo, hi].
    pub poly: Poly,
}

/// A piecewise polynomial on [0, κ] with rational breakpoints.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Piecewise {
    pieces: Vec<Piece>,
}

impl Piecewise {
    /// The pieces, left to right, contiguous.
    pub fn pieces(&self) -> &[Piece] {
        &self.pieces
    }
    /// The value at x (the left-most piece containing x); `None` outside the domain.
    pub fn eval(&self, x: &Q) -> Option<Q> {
        self.pieces
            .iter()
            .find(|p| p.lo <= *x && *x <= p.hi)
            .map(|p| p.poly.eval(x))
    }
    fn merged(pieces: Vec<Piece>) -> Self {
        let mut out: Vec<Piece> = Vec::new();
        for p in pieces {
            match out.last_mut() {
                Some(last) if last.poly == p.poly && last.hi == p.lo => last.hi = p.hi,
                _ => out.push(p),
            }
        }
        Piecewise { pieces: out }
    }
}

/// A polynomial in (b, y): `coef[j]` is the coefficient of y^j, a polynomial in b.
type Bivariate = Vec<Poly>;

/// The model of one slot: κ, ρ, Δ, K.
struct Model {
    kappa: Q,
    rho: Q,
    /// (1 − ρ)Δ: the budget at which s(b) reaches Δ.
    r_delta: Q,
    /// ρΔ.
    rho_delta: Q,
    /// 1 − ρ.
    r: Q,
    /// K, the number of targets.
    k: usize,
    /// K Δ^{−K} (b + ρΔ − y)^{K−1}.
    kernel: Bivariate,
    /// The weight s/Δ − (s/Δ)^K of the atom L = s when s = b/(1−ρ).
    atom_weight: Poly,
}

impl Model {
    fn new(bound: &DurationBound, delta: &Q, k: usize) -> Self {
        let one = Q::one();
        let rho = bound.rho().clone();
        let r = &one - &rho;
        let rho_delta = &rho * delta;
        let r_delta = &r * delta;
        let kq = Q::from_integer(BigInt::from(k));
        let mut kernel: Bivariate = vec![Poly::constant(kq / num_traits::pow(delta.clone(), k))];
        let z = Poly::affine(&one, &rho_delta);
        for _ in 1..k {
            let mut next: Bivariate = vec![Poly::zero(); kernel.len() + 1];
            for (j, c) in kernel.iter().enumerate() {
                next[j] = next[j].add(&c.mul(&z));
                next[j + 1] = next[j + 1].sub(c);
            }
            kernel = next;
        }
        let t = Poly::affine(&(&one / &r_delta), &Q::zero());
        let mut tk = Poly::constant(one.clone());
        for _ in 0..k {
            tk = tk.mul(&t);
        }
        Self {
            kappa: bound.kappa().clone(),
            rho,
            r_delta,
            rho_delta,
            r,
            k,
            kernel,
            atom_weight: t.sub(&tk),
        }
    }

    /// (α, β) with lo(b) = b + ρΔ − s(b) = αb + β, in regime A (b ≤ (1−ρ)Δ) or B.
    fn lo_affine(&self, regime_a: bool) -> (Q, Q) {
        if regime_a {
            (-(&self.rho / &self.r), self.rho_delta.clone())
        } else {
            (Q::one(), -self.r_delta.clone())
        }
    }

    /// ∫ kernel(b, y) p(y) dy as a bivariate antiderivative in y.
    fn antiderivative(&self, p: &Poly) -> Bivariate {
        let n = self.kernel.len() + p.0.len();
        let mut prod: Bivariate = vec![Poly::zero(); n];
        for (j, kc) in self.kernel.iter().enumerate() {
            for (l, pc) in p.0.iter().enumerate() {
                prod[j + l] = prod[j + l].add(&kc.scale(pc));
            }
        }
        let mut out: Bivariate = vec![Poly::zero(); n + 1];
        for (j, c) in prod.into_iter().enumerate() {
            out[j + 1] = c.scale(&Q::new(BigInt::one(), BigInt::from(j + 1)));
        }
        out
    }

    /// One DP step: fₘ from fₘ₋₁ (see the module docs).
    fn step(&self, f: &Piecewise) -> Result<Piecewise, AwareExactError> {
        let f_kappa = f.eval(&self.kappa).expect("κ is in the domain");
        // h(y) = fₘ₋₁(min(κ, y)) on [0, κ + ρΔ].
        let mut h: Vec<(Q, Q, Poly, Bivariate)> = f
            .pieces
            .iter()
            .map(|p| {
                (
                    p.lo.clone(),
                    p.hi.clone(),
                    p.poly.clone(),
                    self.antiderivative(&p.poly),
                )
            })
            .collect();
        let c = Poly::constant(f_kappa);
        let top = &self.kappa + &self.rho_delta;
        if top > self.kappa {
            h.push((self.kappa.clone(), top, c.clone(), self.antiderivative(&c)));
        }
        let mut bps = vec![Q::zero(), self.kappa.clone()];
        if self.r_delta < self.kappa {
            bps.push(self.r_delta.clone());
        }
        let ratio = &self.r / &self.rho;
        for (a, b, _, _) in &h {
            for y in [a, b] {
                bps.push(y - &self.rho_delta);
                let ba = (&self.rho_delta - y) * &ratio;
                if ba <= self.r_delta {
                    bps.push(ba);
                }
                let bb = y + &self.r_delta;
                if bb >= self.r_delta {
                    bps.push(bb);
                }
            }
        }
        let zero = Q::zero();
        bps.retain(|b| *b >= zero && *b <= self.kappa);
        bps.sort();
        bps.dedup();
        if bps.len() > MAX_PIECES {
            return Err(AwareExactError::OutOfReach(format!(
                "more than {MAX_PIECES} polynomial pieces"
            )));
        }
        let hi_aff = (Q::one(), self.rho_delta.clone());
        let mut pieces = Vec::new();
        let mut bits = 0u64;
        for pair in bps.windows(2) {
            let (bl, br) = (&pair[0], &pair[1]);
            let mid = (bl + br) / Q::from_integer(2.into());
            let regime_a = mid < self.r_delta;
            let lo_aff = self.lo_affine(regime_a);
            let lo_mid = &lo_aff.0 * &mid + &lo_aff.1;
            let hi_mid = &mid + &self.rho_delta;
            let mut poly = Poly::zero();
            for (ya, yb, p, anti) in &h {
                let lower = if *ya > lo_mid {
                    (Q::zero(), ya.clone())
                } else {
                    lo_aff.clone()
                };
                let upper = if *yb < hi_mid {
                    (Q::zero(), yb.clone())
                } else {
                    hi_aff.clone()
                };
                let l_mid = &lower.0 * &mid + &lower.1;
                let u_mid = &upper.0 * &mid + &upper.1;
                if l_mid < u_mid {
                    poly = poly
                        .add(&substitute(anti, &upper))
                        .sub(&substitute(anti, &lower));
                }
                if regime_a && self.k > 1 && *ya <= lo_mid && lo_mid < *yb {
                    let at_lo = p.compose_affine(&lo_aff.0, &lo_aff.1);
                    poly = poly.add(&at_lo.mul(&self.atom_weight));
                }
            }
            if poly.degree().unwrap_or(0) > MAX_DEGREE {
                return Err(AwareExactError::OutOfReach(format!(
                    "polynomial degree above {MAX_DEGREE}"
                )));
            }
            bits += poly.0.iter().map(rational_bits).sum::<u64>();
            if bits > MAX_BITS {
                return Err(AwareExactError::OutOfReach(format!(
                    "the exact piecewise polynomial exceeds {MAX_BITS} coefficient bits \
                     (it grows with γ and the number K of targets)"
                )));
            }
            pieces.push(Piece {
                lo: bl.clone(),
                hi: br.clone(),
                poly,
            });
        }
        Ok(Piecewise::merged(pieces))
    }
}

/// Σⱼ Gⱼ(b)·(αb + β)^j.
fn substitute(g: &Bivariate, aff: &(Q, Q)) -> Poly {
    let lin = Poly::affine(&aff.0, &aff.1);
    let mut acc = Poly::zero();
    for c in g.iter().rev() {
        acc = acc.mul(&lin).add(c);
    }
    acc
}

/// The exact window probabilities of one target agent under eq:wiser-h-tau-1.
#[derive(Debug, Clone)]
pub struct AwareExact {
    /// N, the number of agents.
    pub agents: u64,
    /// K, the number of targets (the attack jams until the last target has attempted).
    pub targets: u64,
    /// γ.
    pub gamma: u64,
    /// b ↦ P[φ̂ₖⁱ = 1 | b(kΔ̂) = b] on [0, κ].
    pub success: Piecewise,
    /// P[φ̂ₖⁱ = 1 | b = κ].
    pub at_full_budget: Certified,
    /// min over b ∈ [0, κ] of P[φ̂ₖⁱ = 1 | b]: the exact Lemma-2 constant of this attacker.
    pub min_over_budget: Certified,
    /// The (smallest) minimising budget, or an enclosure of the minimisers.
    pub argmin: Certified,
}

/// The exact P[φ̂ₖⁱ = 1 | b] for γ = `w.gamma()` slots against eq:wiser-h-tau-1 with N =
/// `agents` agents of which K = `targets` are targeted (agent i among them).
///
/// # Errors
/// [`AwareExactError::NoAgents`], [`AwareExactError::Targets`] for K ∉ 1..=N, and
/// [`AwareExactError::OutOfReach`] beyond [`MAX_GAMMA`], [`MAX_DEGREE`], [`MAX_KERNEL_WORK`],
/// [`MAX_PIECES`], [`MAX_BITS`].
///
/// # Example
/// ```
/// use jamcheck::bounds::aware_exact::aware_exact;
/// use jamcheck::bounds::Window;
/// use jamcheck::params::Params;
/// use num_rational::BigRational;
/// // γ = 1 (κ = 0.1, ρ = 0.5, Δ = 1): blocked iff U ≤ b/(1−ρ), so at b = κ the success
/// // probability is 1 − κ/((1−ρ)Δ) = 4/5 whatever N and K.
/// let p = Params::parse("0.1", "0.5", "1").unwrap();
/// let w = Window::new(p.bound(), &p.deltas()[0]);
/// let a = aware_exact(p.bound(), &w, 3, 3).unwrap();
/// assert_eq!(a.at_full_budget.exact_value(), Some(&BigRational::new(4.into(), 5.into())));
/// ```
#[doc(alias = "Lemma:Positive-prob")]
#[doc(alias = "eq:wiser-h-tau-1")]
pub fn aware_exact(
    bound: &DurationBound,
    w: &Window,
    agents: u64,
    targets: u64,
) -> Result<AwareExact, AwareExactError> {
    if agents == 0 {
        return Err(AwareExactError::NoAgents);
    }
    if targets == 0 || targets > agents {
        return Err(AwareExactError::Targets { targets, agents });
    }
    let gamma = match w.gamma_u64() {
        Some(g) if g <= MAX_GAMMA => g,
        _ => {
            return Err(AwareExactError::OutOfReach(format!(
                "γ = {} > {MAX_GAMMA} (the piecewise-polynomial DP over the budget grows with γ)",
                w.gamma()
            )))
        }
    };
    let k = targets as usize;
    if (gamma as usize).saturating_mul(k) > MAX_DEGREE {
        return Err(AwareExactError::OutOfReach(format!(
            "γ·K = {} > {MAX_DEGREE} (polynomial degree)",
            gamma.saturating_mul(targets)
        )));
    }
    if bound.kappa().is_zero() {
        // No budget: s(0) = 0, so nothing is ever blocked (the jam [lΔ, lΔ] has measure zero
        // and catches an attempt with probability 0).
        let one = Certified::exact(Q::one());
        return Ok(AwareExact {
            agents,
            targets,
            gamma,
            success: Piecewise {
                pieces: vec![Piece {
                    lo: Q::zero(),
                    hi: Q::zero(),
                    poly: Poly::constant(Q::one()),
                }],
            },
            at_full_budget: one.clone(),
            min_over_budget: one,
            argmin: Certified::exact(Q::zero()),
        });
    }
    let input_bits =
        rational_bits(bound.kappa()) + rational_bits(bound.rho()) + 2 * rational_bits(w.delta());
    let work = (k as u64)
        .pow(3)
        .saturating_mul(input_bits.saturating_mul(input_bits));
    if work > MAX_KERNEL_WORK {
        return Err(AwareExactError::OutOfReach(format!(
            "K³·B² = {work} > {MAX_KERNEL_WORK}, B = {input_bits} bits of κ, ρ and 2Δ (the \
             kernel's exact coefficients)"
        )));
    }
    let model = Model::new(bound, w.delta(), k);
    let mut f = Piecewise {
        pieces: vec![Piece {
            lo: Q::zero(),
            hi: model.kappa.clone(),
            poly: Poly::constant(Q::one()),
        }],
    };
    for _ in 0..gamma {
        f = model.step(&f)?;
    }
    let one = Poly::constant(Q::one());
    let success = Piecewise {
        pieces: f
            .pieces
            .into_iter()
            .map(|p| Piece {
                lo: p.lo,
                hi: p.hi,
                poly: one.sub(&p.poly),
            })
            .collect(),
    };
    let full = success.eval(&model.kappa).expect("κ in domain");
    let (min_over_budget, argmin) = minimum(&success);
    Ok(AwareExact {
        agents,
        targets,
        gamma,
        success,
        at_full_budget: Certified::exact(full),
        min_over_budget,
        argmin,
    })
}

impl AwareExact {
    /// The JSON object `aware_exact` of `jamcheck bounds --attack aware`.
    pub fn to_json(&self) -> Value {
        let mut min = self.min_over_budget.to_json();
        let b = self.argmin.to_json();
        min["budget"] = json!({"exact": b["exact"], "lo": b["lo"], "hi": b["hi"]});
        json!({
            "agents": self.agents,
            "targets": self.targets,
            "gamma": self.gamma,
            "pieces": self.success.pieces().len(),
            "at_full_budget": self.at_full_budget.to_json(),
            "min_over_budget": min,
        })
    }

    /// The minimising budget in words.
    pub fn argmin_human(&self) -> String {
        match self.argmin.exact_value() {
            Some(b) => rational_string(b),
            None => self.argmin.human(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;

    fn r(p: i64, q: i64) -> Q {
        Q::new(p.into(), q.into())
    }

    #[test]
    fn poly_helpers() {
        let p = Poly::new(vec![r(1, 1), r(-3, 1), r(2, 1)]); // 2x² − 3x + 1 = (2x − 1)(x − 1)
        assert_eq!(p.eval(&r(1, 2)), r(0, 1));
        assert_eq!(p.compose_affine(&r(1, 1), &r(1, 1)).eval(&r(0, 1)), r(0, 1));
        assert_eq!(p.derivative(), Poly::new(vec![r(-3, 1), r(4, 1)]));
    }

    /// One polynomial piece on [0, 1].
    fn on_unit_interval(poly: Poly) -> Piecewise {
        Piecewise {
            pieces: vec![Piece {
                lo: r(0, 1),
                hi: r(1, 1),
                poly,
            }],
        }
    }

    #[test]
    fn interior_minimum_is_enclosed() {
        // (x − 1/3)² + 1/7 on [0, 1]: minimum 1/7 at the rational 1/3 (found exactly? no: it is
        // an interior critical point, so enclosed).
        let p = Poly::new(vec![r(1, 9) + r(1, 7), r(-2, 3), r(1, 1)]);
        let pw = on_unit_interval(p);
        let (m, b) = minimum(&pw);
        assert!(m.enclosure().contains_rational(&r(1, 7)));
        assert!(b.enclosure().contains_rational(&r(1, 3)));
        // (x − √2/2)² on [0, 1]: irrational minimiser.
        let p = Poly::new(vec![r(1, 4), r(0, 1), r(-1, 1), r(0, 1), r(1, 1)]); // (x² − 1/2)²
        let pw = on_unit_interval(p);
        let (m, b) = minimum(&pw);
        assert!(m.enclosure().contains_rational(&r(0, 1)));
        let lo = b.enclosure().lo().to_rational().unwrap();
        let hi = b.enclosure().hi().to_rational().unwrap();
        assert!(&lo * &lo <= r(1, 2) && r(1, 2) <= &hi * &hi);
    }

    #[test]
    fn pieces_are_contiguous_and_continuous() {
        let p = Params::parse("1/5", "4/5", "3/5").unwrap();
        let w = Window::new(p.bound(), &p.deltas()[0]);
        for k in 1..=6 {
            let a = aware_exact(p.bound(), &w, 6, k).unwrap();
            let ps = a.success.pieces();
            assert_eq!(ps[0].lo, r(0, 1));
            assert_eq!(ps.last().unwrap().hi, r(1, 5));
            for pair in ps.windows(2) {
                assert_eq!(pair[0].hi, pair[1].lo);
                assert_eq!(
                    pair[0].poly.eval(&pair[0].hi),
                    pair[1].poly.eval(&pair[1].lo),
                    "K = {k}: discontinuity at {}",
                    pair[0].hi
                );
            }
        }
    }
}
