//! Anytime-valid tests of a claimed lower bound on conditional success probabilities, by
//! betting (Waudby-Smith & Ramdas, *Estimating means of bounded random variables by betting*,
//! JRSS-B 2024; Ville's inequality).
//!
//! # What is tested
//! Outcomes X₁, X₂, … ∈ {0, 1} (windows of one run in time order, runs concatenated in seed
//! order) adapted to a filtration (ℱₖ), and the claim
//!
//! ```text
//! H₀:  P[Xₖ = 1 | ℱₖ₋₁] ≥ b   for every k                        (e.g. Lemma:Positive-prob)
//! ```
//! Windows may be selected by a predictable rule (the attacker's budget at the window start):
//! a selected subsequence of a supermartingale's increments is again one.
//!
//! # The test supermartingale (a fixed mixture of constant bets)
//! With odds o = b/(1 − b) and the grid rⱼ = (7/8)·2^(−j), j = 0, …, J − 1 (J = [`GRID`]):
//!
//! ```text
//! Wₙ = (1/J) Σⱼ Πₖ≤ₙ (1 + λⱼ(b − Xₖ)),   λⱼ = rⱼ/(1 − b)
//!    = (1/J) Σⱼ (1 + rⱼ·o)^{fₙ} (1 − rⱼ)^{sₙ}      (fₙ failures, sₙ successes)
//! E[1 + λ(b − Xₖ) | ℱₖ₋₁] = 1 + λ(b − P[Xₖ = 1 | ℱₖ₋₁]) ≤ 1   under H₀
//! ```
//! so each product, and the mixture, is a nonnegative supermartingale with W₀ = 1 under H₀
//! (every factor is ≥ 1 − r₀ = 1/8 > 0). Ville's inequality gives P[supₙ Wₙ ≥ 1/a] ≤ a: the
//! p-value p = min(1, 1/supₙ Wₙ) is valid across dependent windows, for a random number of
//! windows, for history-selected strata, and under optional stopping (every look of
//! `--until-decided`). rⱼ is the Kelly bet against a relative shortfall (b − μ)/b = rⱼ (the
//! fixed λ maximising E ln(1 + λ(b − X)) for X ~ Bernoulli(μ) is (b − μ)/(b(1 − b))); the
//! factor-2 grid loses at most ≈ 9 % of the optimal growth rate plus ln J nats. The bets are
//! one-sided (λ ≥ 0): only failures count as evidence, as befits a lower bound.
//!
//! # The supremum over the path, exactly
//! ln Wₙ is a convex function g(t, s) of the point (t, s) = (windows so far, successes so far)
//! (a sum of exponentials of linear functions), nondecreasing in t and nonincreasing in s. The
//! maximum of a convex function over a finite set is attained at a vertex of its convex hull,
//! and a vertex of the upper hull is dominated by the lower hull point with the same t. So
//! supₙ Wₙ is the maximum of W over the vertices of the *lower* convex hull of the path
//! {(n, sₙ)}, which [`EProcess`] maintains online (Andrew's monotone chain, O(1) amortised per
//! window, integer arithmetic). The sup is therefore exact, and independent of b, so the
//! confidence sequence needs no second pass over the data.
//!
//! # Sound arithmetic (never refute from float error)
//! - b is replaced by b* = the lower end of its certified enclosure (testing a smaller bound is
//!   valid: H₀ for b implies H₀ for b*).
//! - Aⱼ = ln(1 + rⱼo*) and Bⱼ = ln(1 − rⱼ) are certified enclosures ([`Interval::ln`], and
//!   ln(1 + x) ≥ x/(1 + x) for tiny x), converted to `f64` rounded *down* (checked exactly).
//! - ln Wⱼ(f, s) = f·Aⱼ + s·Bⱼ is evaluated in `f64`: two products and a sum, each with
//!   relative error ≤ 2⁻⁵³, so subtracting 4ε(f|Aⱼ| + s|Bⱼ|) (+ 10⁻³⁰⁰ for underflow) gives a lower
//!   bound.
//! - the mixture is m + ln Σⱼ e^{ℓⱼ − m} − ln J with m = maxⱼ ℓⱼ; the exp/ln calls of any libm
//!   in use err by < 10⁻¹⁵ relatively, J = 20 terms ≥ 0 are summed; subtracting the margin
//!   10⁻⁹(1 + |m| + ln J) — ≥ 10⁵ times the worst accumulated error — keeps it a lower bound.
//! - a rejection at level a needs this lower bound ≥ ln(1/a)(1 + 10⁻¹²); p-values handed to
//!   Holm are rounded up (`exp(−lower)·(1 + 10⁻¹²)`).
//!
//! Displays (confidence sequence, power) use the same formulas in plain `f64`: they never
//! decide a verdict.
use super::clopper_pearson::binomial_cdf;
use crate::exact::certified::Certified;
use crate::exact::{Dyadic, Interval, Round};
use num_rational::BigRational;
use std::sync::OnceLock;

/// J, the number of bets in the mixture.
pub const GRID: usize = 20;

/// Precision (bits) of the certified coefficients.
const COEF_PREC: u32 = 96;

/// Relative margin of the mixture's log-sum-exp (see the module docs).
const LSE_MARGIN: f64 = 1e-9;

/// rⱼ = (7/8)·2^(−j), exact in `f64`.
fn r(j: usize) -> f64 {
    0.875 * 2f64.powi(-(j as i32))
}

fn ln_grid() -> f64 {
    (GRID as f64).ln()
}

/// The exact dyadic value of a finite `f64`.
fn dyadic_of(f: f64) -> Option<Dyadic> {
    BigRational::from_float(f).map(|q| Dyadic::from_rational(&q, 64, Round::Down))
}

/// The next `f64` towards −∞ (finite, non-NaN `f`).
fn next_down(f: f64) -> f64 {
    if f == 0.0 {
        -f64::from_bits(1)
    } else if f > 0.0 {
        f64::from_bits(f.to_bits() - 1)
    } else {
        f64::from_bits(f.to_bits() + 1)
    }
}

/// The largest `f64` ≤ d (exactly checked); −∞ when none is finite.
pub(crate) fn f64_down(d: &Dyadic) -> f64 {
    let mut f = d.to_f64_approx();
    if f.is_nan() {
        return f64::NEG_INFINITY;
    }
    if f == f64::INFINITY {
        f = f64::MAX;
    }
    for _ in 0..8 {
        match dyadic_of(f) {
            Some(x) if x <= *d => return f,
            Some(_) => f = next_down(f),
            None => return f64::NEG_INFINITY,
        }
    }
    f64::NEG_INFINITY
}

/// Certified lower bounds of Bⱼ = ln(1 − rⱼ) < 0 (they do not depend on b).
fn b_coeffs() -> &'static [f64; GRID] {
    static B: OnceLock<[f64; GRID]> = OnceLock::new();
    B.get_or_init(|| {
        let mut out = [0.0; GRID];
        for (j, o) in out.iter_mut().enumerate() {
            let one_minus = dyadic_of(1.0 - r(j)).unwrap_or_else(Dyadic::zero);
            *o = Interval::point(one_minus)
                .ln(COEF_PREC)
                .map(|l| f64_down(l.lo()))
                .unwrap_or(f64::NEG_INFINITY);
        }
        out
    })
}

/// Certified lower bounds of Aⱼ = ln(1 + rⱼ·o*), o* = b*/(1 − b*), for 0 < b* < 1 (cached per
/// thread for the last few bounds: a report tests the same bound on many rows).
fn a_coeffs(b_star: &Dyadic) -> [f64; GRID] {
    thread_local! {
        static CACHE: std::cell::RefCell<Vec<(Dyadic, [f64; GRID])>> =
            const { std::cell::RefCell::new(Vec::new()) };
    }
    if let Some(a) = CACHE.with(|c| {
        c.borrow()
            .iter()
            .find(|(d, _)| d == b_star)
            .map(|(_, a)| *a)
    }) {
        return a;
    }
    let a = a_coeffs_uncached(b_star);
    CACHE.with(|c| {
        let mut c = c.borrow_mut();
        if c.len() >= 16 {
            c.remove(0);
        }
        c.push((b_star.clone(), a));
    });
    a
}

fn a_coeffs_uncached(b_star: &Dyadic) -> [f64; GRID] {
    let mut out = [0.0; GRID];
    let b = Interval::point(b_star.clone());
    let Some(odds) = b.div(&Interval::one().sub(&b, COEF_PREC), COEF_PREC) else {
        return out;
    };
    for (j, o) in out.iter_mut().enumerate() {
        let rj = Interval::point(dyadic_of(r(j)).unwrap_or_else(Dyadic::zero));
        let x = rj.mul(&odds, COEF_PREC);
        let one_x = Interval::one().add(&x, COEF_PREC);
        // ln(1 + x) ≥ x/(1 + x): accurate in relative terms for tiny x (e.g. 10^(−3703)).
        let ratio = x
            .div(&one_x, COEF_PREC)
            .map(|q| f64_down(q.lo()))
            .unwrap_or(0.0);
        let ln = one_x.ln(COEF_PREC).map(|l| f64_down(l.lo())).unwrap_or(0.0);
        *o = ratio.max(ln).max(0.0);
    }
    out
}

/// A certified lower bound of ln Wₙ at a point with `f` failures and `s` successes.
fn log_wealth_lo(a: &[f64; GRID], b: &[f64; GRID], f: u64, s: u64) -> f64 {
    let (ff, ss) = (f as f64, s as f64);
    let mut terms = [0.0f64; GRID];
    let mut m = f64::NEG_INFINITY;
    for j in 0..GRID {
        let exact_ish = ff * a[j] + ss * b[j];
        let err = 4.0 * f64::EPSILON * (ff * a[j].abs() + ss * b[j].abs()) + 1e-300;
        terms[j] = exact_ish - err;
        m = m.max(terms[j]);
    }
    if !m.is_finite() {
        return f64::NEG_INFINITY;
    }
    let sum: f64 = terms.iter().map(|t| (t - m).exp()).sum();
    m + sum.ln() - ln_grid() - LSE_MARGIN * (1.0 + m.abs() + ln_grid())
}

/// ln Wₙ in plain `f64` against a bound `b` ∈ (0, 1) (displays only), its coefficients
/// computed at the point: the reference for [`log_wealth_with`].
#[cfg(test)]
fn log_wealth_approx(b: f64, f: u64, s: u64) -> f64 {
    let o = b / (1.0 - b);
    let mut m = f64::NEG_INFINITY;
    let mut terms = [0.0f64; GRID];
    for (j, t) in terms.iter_mut().enumerate() {
        *t = f as f64 * (r(j) * o).ln_1p() + s as f64 * (-r(j)).ln_1p();
        m = m.max(*t);
    }
    m + terms.iter().map(|t| (t - m).exp()).sum::<f64>().ln() - ln_grid()
}

/// The plain-`f64` coefficients of ln Wₙ against `b`: ln(1 + rⱼo) and ln(1 − rⱼ), computed
/// once for all the points of a path.
fn approx_coeffs(b: f64) -> [(f64, f64); GRID] {
    let o = b / (1.0 - b);
    let fail = approx_fail_coeffs();
    std::array::from_fn(|j| ((r(j) * o).ln_1p(), fail[j]))
}

/// ln(1 − rⱼ) in plain `f64`: the half of [`approx_coeffs`] that does not depend on b,
/// computed once (the same operation on the same value).
fn approx_fail_coeffs() -> &'static [f64; GRID] {
    static FAIL: OnceLock<[f64; GRID]> = OnceLock::new();
    FAIL.get_or_init(|| std::array::from_fn(|j| (-r(j)).ln_1p()))
}

/// Whether max(0, maxₚ ln Wₚ) < `thr` over the points p = (failures, successes) of `points`,
/// given by [`approx_coeffs`]: the confidence sequences' bisection test. It stops at the first
/// point that reaches `thr`, and tries first the point that reached it last (`hint`); a NaN
/// wealth is ignored, as `f64::max` ignores it, so the answer is that of the maximum.
fn below(
    coeffs: &[(f64, f64); GRID],
    points: &[(u64, u64)],
    point: impl Fn(&(u64, u64)) -> (u64, u64),
    thr: f64,
    hint: &std::cell::Cell<usize>,
) -> bool {
    let reaches = |p: &(u64, u64)| {
        let (f, s) = point(p);
        let v = log_wealth_with(coeffs, f, s);
        !(v.is_nan() || v < thr)
    };
    // (max(0, …) < thr needs 0 < thr)
    if thr.is_nan() || thr <= 0.0 {
        return false;
    }
    let first = hint.get().min(points.len().saturating_sub(1));
    if points.get(first).is_some_and(reaches) {
        return false;
    }
    match points
        .iter()
        .enumerate()
        .find(|&(k, p)| k != first && reaches(p))
    {
        Some((k, _)) => {
            hint.set(k);
            false
        }
        None => true,
    }
}

/// ln Wₙ at `f` failures and `s` successes from [`approx_coeffs`] (the same operations, in
/// the same order, as computing the coefficients at each point).
fn log_wealth_with(coeffs: &[(f64, f64); GRID], f: u64, s: u64) -> f64 {
    let mut m = f64::NEG_INFINITY;
    let mut terms = [0.0f64; GRID];
    for (t, &(a, b)) in terms.iter_mut().zip(coeffs) {
        *t = f as f64 * a + s as f64 * b;
        m = m.max(*t);
    }
    m + terms.iter().map(|t| (t - m).exp()).sum::<f64>().ln() - ln_grid()
}

/// ln W′ₙ of the mirrored test of P ≤ b (successes are the evidence), plain `f64`.
#[cfg(test)]
fn log_wealth_mirror_approx(b: f64, f: u64, s: u64) -> f64 {
    log_wealth_approx(1.0 - b, s, f)
}

/// ln(1/level), rounded up with margin.
fn threshold_up(level: f64) -> f64 {
    let t = (1.0 / level).ln();
    t + 1e-12 * (1.0 + t.abs())
}

fn cross(o: (u64, u64), a: (u64, u64), p: (u64, u64)) -> i128 {
    let (ox, oy) = (o.0 as i128, o.1 as i128);
    (a.0 as i128 - ox) * (p.1 as i128 - oy) - (a.1 as i128 - oy) * (p.0 as i128 - ox)
}

/// [`cross`] in i64, exact when every coordinate is below 2³¹: each difference is then below
/// 2³¹ in magnitude, each product below 2⁶², and their difference below 2⁶³.
fn cross_small(o: (u64, u64), a: (u64, u64), p: (u64, u64)) -> i64 {
    let (ox, oy) = (o.0 as i64, o.1 as i64);
    (a.0 as i64 - ox) * (p.1 as i64 - oy) - (a.1 as i64 - oy) * (p.0 as i64 - ox)
}

/// The sign of [`cross`] (−1, 0, 1), in i64 below 2³¹ (`max` bounds every coordinate).
#[inline]
fn turn(o: (u64, u64), a: (u64, u64), p: (u64, u64), max: u64) -> i8 {
    if max < 1 << 31 {
        cross_small(o, a, p).signum() as i8
    } else {
        cross(o, a, p).signum() as i8
    }
}

/// The running test of one claim: the lower and upper convex hulls of the path (n, sₙ).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EProcess {
    lower: Vec<(u64, u64)>,
    upper: Vec<(u64, u64)>,
    n: u64,
    k: u64,
    path: bool,
}

impl Default for EProcess {
    fn default() -> Self {
        Self::new()
    }
}

/// The conclusion of a betting test at a bound.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BettingEvidence {
    /// A certified lower bound of ln supₙ Wₙ (≥ 0: W₀ = 1).
    pub log_e_lo: f64,
    /// An upper bound of the p-value min(1, 1/supₙ Wₙ), safe for Holm.
    pub pvalue_up: f64,
}

impl EProcess {
    /// An empty path (W₀ = 1).
    pub fn new() -> Self {
        Self {
            lower: vec![(0, 0)],
            upper: vec![(0, 0)],
            n: 0,
            k: 0,
            path: true,
        }
    }

    /// Only the totals are known (k successes in n windows): the e-value is the final wealth Wₙ
    /// (a stopped nonnegative supermartingale, still valid under dependence), without the
    /// supremum over the path.
    pub fn from_counts(k: u64, n: u64) -> Self {
        let mut e = Self::new();
        if n > 0 {
            e.lower.push((n, k.min(n)));
            e.upper.push((n, k.min(n)));
        }
        e.n = n;
        e.k = k.min(n);
        e.path = false;
        e
    }

    /// Append the next outcome.
    pub fn push(&mut self, success: bool) {
        self.push_run(success, 1);
    }

    /// Append `count` equal outcomes at once. The path's points in between lie on the segment
    /// from its last point to the new one (slope 1 for successes, 0 for failures), so they are
    /// never vertices of the strict hulls, which the monotone chain keeps: the hulls are the
    /// ones `count` single pushes leave (`runs_push_what_single_outcomes_push`).
    pub(crate) fn push_run(&mut self, success: bool, count: u64) {
        if count == 0 {
            return;
        }
        self.n += count;
        self.k += if success { count } else { 0 };
        let p = (self.n, self.k);
        // Every vertex is (t, sₜ) with sₜ ≤ t ≤ n.
        let max = self.n;
        while self.lower.len() >= 2
            && turn(
                self.lower[self.lower.len() - 2],
                self.lower[self.lower.len() - 1],
                p,
                max,
            ) <= 0
        {
            self.lower.pop();
        }
        self.lower.push(p);
        while self.upper.len() >= 2
            && turn(
                self.upper[self.upper.len() - 2],
                self.upper[self.upper.len() - 1],
                p,
                max,
            ) >= 0
        {
            self.upper.pop();
        }
        self.upper.push(p);
    }

    /// Windows seen.
    pub fn trials(&self) -> u64 {
        self.n
    }

    /// Successes seen.
    pub fn successes(&self) -> u64 {
        self.k
    }

    /// Whether the whole path was seen (else only the totals).
    pub fn has_path(&self) -> bool {
        self.path
    }

    /// Vertices of the lower hull (t, sₜ), for tests.
    pub fn lower_hull(&self) -> &[(u64, u64)] {
        &self.lower
    }

    /// The certified evidence against H₀: P[Xₖ = 1 | ℱₖ₋₁] ≥ `bound`.
    pub fn evidence(&self, bound: &Certified) -> BettingEvidence {
        let b_star = bound.enclosure().lo().clone();
        if b_star.signum() <= 0 || self.n == 0 {
            return BettingEvidence {
                log_e_lo: 0.0,
                pvalue_up: 1.0,
            };
        }
        if b_star >= Dyadic::one() {
            // "always": one failure is a certain refutation.
            let fails = self.n > self.k;
            return BettingEvidence {
                log_e_lo: if fails { f64::INFINITY } else { 0.0 },
                pvalue_up: if fails { 0.0 } else { 1.0 },
            };
        }
        let a = a_coeffs(&b_star);
        let b = b_coeffs();
        let sup = self
            .lower
            .iter()
            .map(|&(t, s)| log_wealth_lo(&a, b, t - s, s))
            .fold(0.0f64, f64::max);
        BettingEvidence {
            log_e_lo: sup,
            pvalue_up: ((-sup).exp() * (1.0 + 1e-12)).clamp(f64::MIN_POSITIVE, 1.0),
        }
    }

    /// Whether `evidence` rejects at `level` (with the margin of the module docs).
    pub fn rejects(evidence: &BettingEvidence, level: f64) -> bool {
        evidence.log_e_lo >= threshold_up(level)
    }

    /// Whether *some* outcome of n windows could make this test reject at `level`: all n
    /// windows failing maximises the supremum.
    pub fn refutable(bound: &Certified, n: u64, level: f64) -> bool {
        let mut e = EProcess::new();
        e.lower.push((n, 0));
        e.n = n;
        n > 0 && Self::rejects(&e.evidence(bound), level)
    }

    /// The upper end of the (1 − level) confidence sequence for the average conditional success
    /// probability at the end of the path: sup{b′ : supₙ Wₙ(b′) < 1/level} (W increases in b′;
    /// approximate `f64`, for display). The test rejects b exactly when b is above it.
    pub fn upper_confidence(&self, level: f64) -> f64 {
        let thr = (1.0 / level).ln();
        // (whether supₙ ln Wₙ(b), at least 0, is below thr: the wealth at every vertex)
        let hint = std::cell::Cell::new(0);
        let is_below = |b: f64| {
            below(
                &approx_coeffs(b),
                &self.lower,
                |&(t, s)| (t - s, s),
                thr,
                &hint,
            )
        };
        if self.n == self.k || is_below(1.0 - 1e-15) {
            return 1.0;
        }
        bisect_increasing(is_below)
    }

    /// The lower end of the mirrored one-sided confidence sequence (successes as evidence
    /// against P ≤ b′), approximate `f64`, for display.
    pub fn lower_confidence(&self, level: f64) -> f64 {
        let thr = (1.0 / level).ln();
        // (log_wealth_mirror_approx(b, t − s, s) at every vertex, its coefficients computed once)
        let hint = std::cell::Cell::new(0);
        let is_below = |b: f64| {
            below(
                &approx_coeffs(1.0 - b),
                &self.upper,
                |&(t, s)| (s, t - s),
                thr,
                &hint,
            )
        };
        if self.k == 0 || is_below(1e-15) {
            return 0.0;
        }
        // sup decreases in b: the lower end is where it crosses thr.
        1.0 - bisect_increasing(|x| is_below(1.0 - x))
    }
}

/// The b ∈ (0, 1) where an increasing f crosses a threshold, given `below(b)`: whether f(b) is
/// below it (60 bisection steps).
///
/// A step is a function of (lo, hi) alone, so once a step leaves them as they were (lo and hi
/// adjacent `f64`s, or equal: the midpoint rounds to one of them), every later step repeats it,
/// and the loop stops there with the same lo. That saves up to 6 of the 60 steps (for results
/// in [1/2, 1)), none below 2⁻⁶.
fn bisect_increasing(below: impl Fn(f64) -> bool) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        let (l, h) = if below(mid) { (mid, hi) } else { (lo, mid) };
        if l.to_bits() == lo.to_bits() && h.to_bits() == hi.to_bits() {
            break;
        }
        (lo, hi) = (l, h);
    }
    lo
}

/// The bisection as it was before [`bisect_increasing`] stopped at a fixed point and took
/// `below` instead of f: all 60 steps, `f(mid) < thr` (the reference of its tests).
#[cfg(test)]
fn bisect_plain(f: impl Fn(f64) -> f64, thr: f64) -> f64 {
    let (mut lo, mut hi) = (0.0f64, 1.0f64);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < thr {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// The power of a one-sided lower-bound test, against i.i.d. windows.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Power {
    /// δ: windows with success probability b − δ (or less) are refuted with probability ≥
    /// [`POWER_PROBABILITY`].
    pub shortfall: f64,
    /// The level the power was computed at.
    pub level: f64,
}

/// The detection probability of [`Power`].
pub const POWER_PROBABILITY: f64 = 0.9;

/// The smallest shortfall δ such that n i.i.d. Bernoulli(b − δ) trials give at most `k_c`
/// successes with probability ≥ 0.9, i.e. are rejected by a test whose rejection region
/// contains {k ≤ k_c}.
fn shortfall_for(b: f64, n: u64, k_c: u64) -> f64 {
    if binomial_cdf(n, k_c, b) >= POWER_PROBABILITY {
        return 0.0;
    }
    // P[Bin(n, μ) ≤ k_c] decreases in μ; find the largest μ with value ≥ 0.9.
    let (mut lo, mut hi) = (0.0f64, b);
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if binomial_cdf(n, k_c, mid) >= POWER_PROBABILITY {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    b - lo
}

/// The largest k in [0, n] with `rejects(k)` (monotone: true up to some k), if any.
fn critical(n: u64, rejects: impl Fn(u64) -> bool) -> Option<u64> {
    if !rejects(0) {
        return None;
    }
    let (mut lo, mut hi) = (0u64, n);
    while lo < hi {
        let mid = lo + (hi - lo).div_ceil(2);
        if rejects(mid) {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    Some(lo)
}

/// Power of the betting test with n windows at `level` against bound b (approximate `f64`):
/// rejection at the last window alone (k ≤ k_c with Wₙ(k) ≥ 1/level) is a subset of the
/// rejection region supₜ Wₜ ≥ 1/level, so the returned shortfall is conservative.
pub fn betting_power(b: f64, n: u64, level: f64) -> Option<Power> {
    if !(b > 0.0 && b < 1.0) || n == 0 {
        return None;
    }
    let thr = threshold_up(level);
    let coeffs = approx_coeffs(b);
    let k_c = critical(n, |k| log_wealth_with(&coeffs, n - k, k) >= thr)?;
    Some(Power {
        shortfall: shortfall_for(b, n, k_c),
        level,
    })
}

/// Power of the exact binomial test with n trials at `level` against bound b (approximate
/// `f64`): rejection iff P[Bin(n, b) ≤ k] ≤ level.
pub fn binomial_power(b: f64, n: u64, level: f64) -> Option<Power> {
    if !(b > 0.0 && b < 1.0) || n == 0 {
        return None;
    }
    let k_c = critical(n, |k| binomial_cdf(n, k, b) <= level)?;
    Some(Power {
        shortfall: shortfall_for(b, n, k_c),
        level,
    })
}

/// The windows the betting test needs before any outcome could reject at `level`: with
/// x = r₀·o = (7/8)b/(1 − b), all-failure wealth satisfies (1 + x)ⁿ/J ≤ Wₙ ≤ (1 + x)ⁿ, and
/// x/(1 + x) ≤ ln(1 + x) ≤ x, so the threshold n* lies in
/// [ln(1/level)/x, ln(J/level)(1 + x)/x] (certified enclosure).
pub fn betting_windows_needed(bound: &Certified, level: f64) -> Option<Interval> {
    let prec = crate::exact::certified::PREC;
    let (ln_inv, ln_j_inv) = ln_levels(level)?;
    let b = bound.interval(prec);
    let odds = b.div(&Interval::one().sub(&b, prec), prec)?;
    let x = odds.mul(
        &Interval::point(dyadic_of(r(0)).unwrap_or_else(Dyadic::one)),
        prec,
    );
    let lo = ln_inv.div(&x, prec)?;
    let hi = ln_j_inv
        .mul(&Interval::one().add(&x, prec), prec)
        .div(&x, prec)?;
    Some(Interval::new(lo.lo().clone(), hi.hi().clone()))
}

/// ln(1/level) and ln(J/level) at [`crate::exact::certified::PREC`] bits, for
/// [`betting_windows_needed`]: functions of the level alone, which every row of a run shares,
/// so each level's pair is computed once and remembered.
fn ln_levels(level: f64) -> Option<(Interval, Interval)> {
    type Memo = std::collections::HashMap<u64, Option<(Interval, Interval)>>;
    static MEMO: std::sync::OnceLock<std::sync::Mutex<Memo>> = std::sync::OnceLock::new();
    let memo = MEMO.get_or_init(Default::default);
    let lock = || memo.lock().unwrap_or_else(|e| e.into_inner());
    if let Some(hit) = lock().get(&level.to_bits()) {
        return hit.clone();
    }
    let pair = ln_levels_computed(level);
    let mut m = lock();
    if m.len() >= 1024 {
        m.clear();
    }
    m.insert(level.to_bits(), pair.clone());
    pair
}

/// [`ln_levels`], computed (not remembered).
fn ln_levels_computed(level: f64) -> Option<(Interval, Interval)> {
    let prec = crate::exact::certified::PREC;
    let l = BigRational::from_float(level)?;
    let inv = Interval::from_rational(&l, prec).recip(prec)?;
    let ln_inv = inv.ln(prec)?;
    let ln_j_inv = inv.mul(&Interval::from_i64(GRID as i64), prec).ln(prec)?;
    Some((ln_inv, ln_j_inv))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The remembered ln(1/level), ln(J/level) are the computed ones, for levels asked in turn
    /// and again (a memo keyed on anything less than the level would mix them up).
    #[test]
    fn remembered_level_logarithms_are_the_computed_ones() {
        let levels = [1e-3, 2.5e-4, 0.05, 1e-3 / 7.0, 0.05];
        for _ in 0..2 {
            for &l in &levels {
                assert_eq!(ln_levels(l), ln_levels_computed(l), "level {l}");
            }
        }
        assert_ne!(ln_levels(1e-3), ln_levels(2.5e-4));
    }

    fn c(p: i64, q: i64) -> Certified {
        Certified::exact(BigRational::new(p.into(), q.into()))
    }

    /// The i64 cross product is the i128 one wherever `turn` uses it (every coordinate below
    /// 2³¹), at the extremes and on random points; past 2³¹ `turn` keeps the i128 one, where
    /// i64 would overflow.
    #[test]
    fn small_cross_is_the_wide_one() {
        let top = (1u64 << 31) - 1;
        let extremes = [0, 1, top / 2, top - 1, top];
        for &o0 in &extremes {
            for &a0 in &extremes {
                for &p1 in &extremes {
                    for &a1 in &extremes {
                        let (o, a, p) = ((o0, 0), (a0, a1), (top, p1));
                        assert_eq!(cross_small(o, a, p) as i128, cross(o, a, p));
                        assert_eq!(turn(o, a, p, top) as i128, cross(o, a, p).signum());
                    }
                }
            }
        }
        let mut state = 11u64;
        let mut next = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            (state >> 33) & top
        };
        for _ in 0..100_000 {
            let (o, a, p) = ((next(), next()), (next(), next()), (next(), next()));
            assert_eq!(cross_small(o, a, p) as i128, cross(o, a, p));
        }
        // Past 2³¹ the i64 products would overflow (2³² · 2³² = 2⁶⁴); `turn` stays exact.
        let big = 1u64 << 32;
        let (o, a, p) = ((0, 0), (big, 0), (0, big));
        assert_eq!(cross(o, a, p), 1i128 << 64);
        assert_eq!(turn(o, a, p, big), 1);
        // From ⌈√(2⁶³)⌉ = 3037000500 on, c² overflows i64 (below it i64 is still exact, so a
        // threshold up to there would be as right as 2³¹): a threshold past c turns the wrong
        // way at one of these.
        for c in [3_037_000_500u64, 3_500_000_000, (1 << 32) - 1] {
            let (o, a, p) = ((0, 0), (c, 0), (0, c));
            assert!(cross(o, a, p) > i128::from(i64::MAX));
            assert_eq!(turn(o, a, p, c), 1, "{c}");
        }
    }

    /// The hull keeps exactly the lower/upper convex hull vertices of the path (brute force:
    /// a point is a lower-hull vertex iff no chord between other points passes below it).
    #[test]
    fn hull_matches_brute_force_maximum() {
        let bits: Vec<bool> = (0..300u64)
            .map(|k| (k * 2654435761 % 97) < 30 || (k / 40) % 3 == 0)
            .collect();
        let mut e = EProcess::new();
        let mut path = vec![(0u64, 0u64)];
        for &x in &bits {
            e.push(x);
            path.push((e.trials(), e.successes()));
        }
        let (a, b) = (a_coeffs(&dyadic_of(0.3).unwrap()), b_coeffs());
        let brute = path
            .iter()
            .map(|&(t, s)| log_wealth_lo(&a, b, t - s, s))
            .fold(0.0f64, f64::max);
        let hull = e
            .lower_hull()
            .iter()
            .map(|&(t, s)| log_wealth_lo(&a, b, t - s, s))
            .fold(0.0f64, f64::max);
        assert_eq!(brute, hull);
        assert!(e.lower_hull().len() < path.len() / 4);
    }

    /// Runs of equal outcomes pushed at once leave the hulls (and counts) that pushing them one
    /// by one leaves, for paths of short and long runs; and the order of the runs matters (a
    /// planted fault: the same runs reversed give other hulls).
    #[test]
    fn runs_push_what_single_outcomes_push() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        for case in 0..400u64 {
            let mut one_by_one = EProcess::new();
            let mut by_runs = EProcess::new();
            let mut runs = Vec::new();
            let mut x = case % 2 == 0;
            for _ in 0..(1 + case % 40) {
                state = state
                    .wrapping_mul(6_364_136_223_846_793_005)
                    .wrapping_add(1_442_695_040_888_963_407);
                let len = match case % 4 {
                    0 => (state >> 60) % 3,
                    1 => (state >> 56) % 20,
                    _ => (state >> 50) % 500,
                };
                for _ in 0..len {
                    one_by_one.push(x);
                }
                by_runs.push_run(x, len);
                runs.push((x, len));
                // Sometimes the same outcome again: a run split in two is still one segment.
                if state >> 63 == 1 {
                    one_by_one.push(x);
                    by_runs.push_run(x, 1);
                    runs.push((x, 1));
                }
                x = !x;
            }
            assert_eq!(by_runs, one_by_one, "case {case}");
            let mut reversed = EProcess::new();
            for &(x, len) in runs.iter().rev() {
                reversed.push_run(x, len);
            }
            if case == 3 {
                assert!(
                    reversed.lower_hull() != one_by_one.lower_hull(),
                    "case {case}"
                );
            }
        }
    }

    /// The displays computed with the coefficients once per bound, the bisection stopped at its
    /// fixed point and the sup's test stopped at the first vertex that reaches the threshold
    /// are the ones computed at every point over all 60 steps, bit for bit: the confidence
    /// sequence's two ends (a bisection over b of the sup over the hull) and the power's
    /// critical count. The paths: long ones with success frequencies from 0.05 to 0.95, and
    /// short ones (1–40 windows, mostly or all successes, as a report's strata are), at levels
    /// from 0.5 to the Holm levels of a family of 10⁶ rows, and at 1, 2 and NaN.
    #[test]
    fn coefficients_once_give_the_per_point_wealth() {
        let mut state = 0x2545_f491_4f6c_dd1d_u64;
        for case in 0..260u64 {
            let mut e = EProcess::new();
            let (len, hits) = if case < 60 {
                (50 + 40 * case, 1 + case % 19)
            } else {
                (1 + case % 40, [20, 19, 17, 10][(case % 4) as usize])
            };
            for _ in 0..len {
                state ^= state << 13;
                state ^= state >> 7;
                state ^= state << 17;
                // Success frequencies from ≈ 0.05 to ≈ 0.95 (long paths), ≥ 0.5 (short).
                e.push(state % 20 < hits);
            }
            let levels = [
                1e-3,
                2e-5,
                0.05,
                0.5,
                1e-9,
                1.0 / (1e6 - 17.0) * 1e-3,
                1.0,
                2.0,
                f64::NAN,
            ];
            let level: f64 = levels[(case % levels.len() as u64) as usize];
            let thr = (1.0 / level).ln();
            let sup_lower = |b: f64| {
                e.lower_hull()
                    .iter()
                    .map(|&(t, s)| log_wealth_approx(b, t - s, s))
                    .fold(0.0f64, f64::max)
            };
            let want_hi = if e.trials() == e.successes() || sup_lower(1.0 - 1e-15) < thr {
                1.0
            } else {
                bisect_plain(sup_lower, thr)
            };
            assert_eq!(
                e.upper_confidence(level).to_bits(),
                want_hi.to_bits(),
                "{case}"
            );
            let sup_upper = |b: f64| {
                e.upper
                    .iter()
                    .map(|&(t, s)| log_wealth_mirror_approx(b, t - s, s))
                    .fold(0.0f64, f64::max)
            };
            let want_lo = if e.successes() == 0 || sup_upper(1e-15) < thr {
                0.0
            } else {
                1.0 - bisect_plain(|x| sup_upper(1.0 - x), thr)
            };
            assert_eq!(
                e.lower_confidence(level).to_bits(),
                want_lo.to_bits(),
                "{case}"
            );
            let b = 0.05 + 0.9 * ((case % 60) as f64 / 60.0);
            let n = e.trials();
            let thr = threshold_up(level);
            let k_c = critical(n, |k| log_wealth_approx(b, n - k, k) >= thr);
            let want = k_c.map(|k| shortfall_for(b, n, k));
            assert_eq!(
                betting_power(b, n, level).map(|p| p.shortfall.to_bits()),
                want.map(f64::to_bits),
                "{case}"
            );
        }
    }

    /// The sup's test stopped at the first vertex that reaches the threshold, from whatever
    /// hint, is the test of the maximum: max(0, maxₚ ln Wₚ) < thr, with NaN wealths ignored
    /// (as `f64::max` ignores them), over random points, bounds (one NaN) and thresholds
    /// around the wealths (and NaN, 0, negative).
    #[test]
    fn below_is_the_test_of_the_maximum() {
        let mut state = 0x9e37_79b9_7f4a_7c15_u64;
        let mut next = |m: u64| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state % m
        };
        let (mut hits, mut misses) = (0, 0);
        for case in 0..4000 {
            let len = 1 + next(8) as usize;
            let points: Vec<(u64, u64)> = (0..len).map(|_| (next(60), next(60))).collect();
            let b = if case % 97 == 5 {
                f64::NAN
            } else {
                (1 + next(999)) as f64 / 1000.0
            };
            let coeffs = approx_coeffs(b);
            let values: Vec<f64> = points
                .iter()
                .map(|&(f, s)| log_wealth_with(&coeffs, f, s))
                .collect();
            let sup = values.iter().copied().fold(0.0f64, f64::max);
            let pick = values[next(len as u64) as usize];
            let pick = if pick.is_nan() { 1.0 } else { pick };
            let thr = match case % 7 {
                0 => f64::NAN,
                1 => -0.5,
                2 => 0.0,
                3 => sup,
                4 if sup > 0.0 => f64::from_bits(sup.to_bits() + 1),
                _ => pick + (next(2001) as f64 - 1000.0) / 500.0,
            };
            let hint = std::cell::Cell::new(next(len as u64 + 2) as usize);
            let got = below(&coeffs, &points, |&p| p, thr, &hint);
            assert_eq!(got, sup < thr, "case {case}: {points:?} b {b} thr {thr}");
            if got {
                hits += 1;
            } else {
                misses += 1;
            }
        }
        assert!(hits > 400 && misses > 400, "{hits} {misses}");
    }

    /// Independent derivation of the wealth: the direct product over the outcomes in exact
    /// rationals, for a short path; the certified lower bound is below it and within 10⁻⁸.
    #[test]
    fn certified_log_wealth_against_exact_product() {
        let b = BigRational::new(1.into(), 5.into());
        let bits = [
            false, false, true, false, false, false, true, false, false, false,
        ];
        let one = BigRational::from_integer(1.into());
        let mut sum = BigRational::from_integer(0.into());
        for j in 0..GRID {
            let rj = BigRational::from_float(r(j)).unwrap();
            let lambda = &rj / (&one - &b);
            let mut w = one.clone();
            for &x in &bits {
                let xv = if x {
                    one.clone()
                } else {
                    BigRational::from_integer(0.into())
                };
                w *= &one + &lambda * (&b - xv);
            }
            sum += w;
        }
        let exact = num_traits::ToPrimitive::to_f64(
            &(sum / BigRational::from_integer((GRID as i64).into())),
        )
        .unwrap()
        .ln();
        let b_star = Certified::exact(b).enclosure().lo().clone();
        let lower = log_wealth_lo(&a_coeffs(&b_star), b_coeffs(), 8, 2);
        assert!(lower <= exact && exact - lower < 1e-8, "{lower} {exact}");
        // The reported e-value is the sup over the path, floored at W₀ = 1.
        let ev = EProcess::from_counts(2, 10).evidence(&c(1, 5));
        assert_eq!(ev.log_e_lo, lower.max(0.0));
    }

    /// All failures: Wₙ = (1/J) Σ (1 + rⱼ b/(1−b))ⁿ; at b = 1/2, n = 40: the r₀ term alone is
    /// (15/8)^40/20, so ln W ≥ 40 ln(15/8) − ln 20 ≈ 22.15.
    #[test]
    fn all_failures_grow_and_successes_do_not() {
        let e = EProcess::from_counts(0, 40);
        let ev = e.evidence(&c(1, 2));
        let lower = 40.0 * (15.0f64 / 8.0).ln() - 20f64.ln();
        assert!(
            ev.log_e_lo >= lower - 1e-6 && ev.log_e_lo < lower + 0.1,
            "{ev:?}"
        );
        assert!(EProcess::rejects(&ev, 1e-6));
        let e = EProcess::from_counts(40, 40);
        assert_eq!(e.evidence(&c(1, 2)).log_e_lo, 0.0);
        assert_eq!(e.evidence(&c(1, 2)).pvalue_up, 1.0);
    }

    /// A tiny bound (10^(−3703)-like) never produces evidence, and the windows needed are
    /// ≈ ln(1/α)/(7/8 b).
    #[test]
    fn astronomically_small_bound_is_untestable() {
        let b = Certified::exact(BigRational::new(
            2.into(),
            num_traits::pow(num_bigint::BigInt::from(5010), 1001),
        ));
        assert!(!EProcess::refutable(&b, 1 << 40, 0.999));
        let need = betting_windows_needed(&b, 1e-3).unwrap();
        let lo = Interval::point(need.lo().clone())
            .log10(64)
            .unwrap()
            .mid_approx();
        // log10(ln(1000)/(0.875·2)) + 1001·log10(5010) = 0.596… + 3703.54…
        let expect = (1000f64.ln() / 1.75).log10() + 1001.0 * 5010f64.log10();
        assert!((lo - expect).abs() < 0.01, "{lo} {expect}");
    }

    /// Both confidence ends bracket the empirical frequency, and the test rejects a bound
    /// above the upper end.
    #[test]
    fn confidence_sequence_brackets_the_frequency() {
        let mut e = EProcess::new();
        for k in 0..5000u64 {
            e.push(k % 10 < 3);
        }
        let (lo, hi) = (e.lower_confidence(1e-3), e.upper_confidence(1e-3));
        assert!(lo < 0.3 && 0.3 < hi && hi < 0.35 && lo > 0.25, "{lo} {hi}");
        let above = BigRational::from_float(hi + 0.005).unwrap();
        assert!(EProcess::rejects(
            &e.evidence(&Certified::exact(above)),
            1e-3
        ));
        let below = BigRational::from_float(hi - 0.005).unwrap();
        assert!(!EProcess::rejects(
            &e.evidence(&Certified::exact(below)),
            1e-3
        ));
    }

    /// Power is monotone: more windows detect smaller shortfalls; binomial beats betting.
    #[test]
    fn power_shrinks_with_more_windows() {
        let p1 = betting_power(0.4, 1000, 1e-3).unwrap().shortfall;
        let p2 = betting_power(0.4, 10_000, 1e-3).unwrap().shortfall;
        let q2 = binomial_power(0.4, 10_000, 1e-3).unwrap().shortfall;
        assert!(p2 < p1 && q2 < p2 && q2 > 0.0, "{p1} {p2} {q2}");
        assert!(betting_power(0.4, 3, 1e-3).is_none());
    }
}
