//! Theorem regression tests for the exact analysis core: every algebraic step that the proofs
//! of Lemma 2, Proposition 1 and Proposition 3 use holds exactly, on random exact parameters.
//! Each test is named in `proofs/` next to the step it checks.
use approx::{assert_abs_diff_eq, assert_relative_eq};

use jamcheck::bounds::lemma2::lemma2_interval_at;
use jamcheck::bounds::{
    horizon, lemma2_bound, prop1_bound, prop1_improved, tail, Certified, TailKind, Window,
};
use jamcheck::exact::binomial::{tail_exact, tail_interval};
use jamcheck::exact::certified::PREC;
use jamcheck::exact::Dyadic;
use jamcheck::params::{DurationBound, Params};
use num_bigint::{BigInt, BigUint};
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use proptest::prelude::*;

fn r(p: i64, q: i64) -> BigRational {
    BigRational::new(p.into(), q.into())
}

/// κ = a/b ≥ 0, ρ = c/d ∈ (0, 1), Δ = e/f > 0 with Δ̲/Δ moderate (γ ≤ ~400), mixing plain
/// fractions and decimals (denominators powers of ten).
fn params() -> impl Strategy<Value = (BigRational, BigRational, BigRational)> {
    let frac = |lo: i64, hi: i64| {
        (
            lo..hi,
            prop_oneof![1i64..60, Just(10), Just(100), Just(1000)],
        )
    };
    (frac(0, 80), (1i64..99, 100i64..101), frac(1, 60)).prop_filter_map(
        "moderate gamma",
        |((a, b), (c, d), (e, f))| {
            let kappa = r(a, b);
            let rho = r(c, d);
            let delta = r(e, f);
            let low = &kappa / (BigRational::one() - &rho);
            ((&low / &delta).to_integer() < BigInt::from(400)).then_some((kappa, rho, delta))
        },
    )
}

fn window(kappa: &BigRational, rho: &BigRational, delta: &BigRational) -> (DurationBound, Window) {
    let b = DurationBound::new(kappa.clone(), rho.clone()).unwrap();
    let w = Window::new(&b, delta);
    (b, w)
}

fn gamma(w: &Window) -> BigRational {
    w.gamma_rational()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    /// eq:gamma-def: γ is the least k ∈ ℕ with kΔ > Δ̲.
    #[test]
    fn gamma_is_minimal((kappa, rho, delta) in params()) {
        let (_, w) = window(&kappa, &rho, &delta);
        let g = gamma(&w);
        prop_assert!(g >= BigRational::one());
        prop_assert!((&g - BigRational::one()) * &delta <= *w.delta_low());
        prop_assert!(*w.delta_low() < &g * &delta);
    }

    /// eq:Delta-hat-def: Δ̂ = γΔ > Δ̲ (used in Proposition 1 and eq:qdef).
    #[test]
    fn delta_hat_exceeds_delta_low((kappa, rho, delta) in params()) {
        let (_, w) = window(&kappa, &rho, &delta);
        prop_assert_eq!(w.delta_hat().clone(), gamma(&w) * &delta);
        prop_assert!(w.delta_hat() > w.delta_low());
    }

    /// 0 < 2Δ̃ < Δ (used to define F_k and in eq:event-relation).
    #[test]
    fn two_delta_tilde_in_open_interval((kappa, rho, delta) in params()) {
        let (_, w) = window(&kappa, &rho, &delta);
        let two_tilde = w.delta_tilde() * BigRational::from_integer(2.into());
        prop_assert!(two_tilde.is_positive());
        prop_assert!(two_tilde < delta);
        // and Δ̃ < Δ, i.e. q < 1/2, so 2q^γ < 1.
        prop_assert!(*w.q() < r(1, 2));
    }

    /// eq:event-relation: κ + ρΔ̂ − Δ + 2Δ̃ = (γ−1)(Δ − Δ̃).
    #[test]
    fn event_relation_identity((kappa, rho, delta) in params()) {
        let (_, w) = window(&kappa, &rho, &delta);
        let two = BigRational::from_integer(2.into());
        let lhs = &kappa + &rho * w.delta_hat() - &delta + two * w.delta_tilde();
        let rhs = (gamma(&w) - BigRational::one()) * (&delta - w.delta_tilde());
        prop_assert_eq!(lhs, rhs);
    }

    /// eq:FirstLowerBound-1-1: when γ = 1, (Δ − Δ̲)/Δ ≥ (1−ρ)(Δ̂ − Δ̲)/Δ = 2q.
    #[test]
    fn gamma_one_slack_at_least_two_q((kappa, rho, delta) in params()) {
        let (_, w) = window(&kappa, &rho, &delta);
        if w.gamma_u64() == Some(1) {
            let slack = (&delta - w.delta_low()) / &delta;
            let two_q = w.q() * BigRational::from_integer(2.into());
            prop_assert!(slack >= two_q);
            prop_assert_eq!(two_q, (BigRational::one() - &rho) * (w.delta_hat() - w.delta_low()) / &delta);
        }
    }

    /// Proof of Proposition 1: 0 < p_det = 1 − ρ − κ/Δ̂ ≤ 1 − ρ.
    #[test]
    fn p_det_in_zero_one_minus_rho((kappa, rho, delta) in params()) {
        let (b, w) = window(&kappa, &rho, &delta);
        let p = prop1_bound(&b, &w);
        prop_assert!(p.is_positive());
        prop_assert!(p <= BigRational::one() - &rho);
    }

    /// p_det⁺ = 1 − (1 − p_det)^γ ≥ p_det (Bernoulli's inequality), and p_det⁺ < 1.
    #[test]
    fn p_det_improved_at_least_p_det((kappa, rho, delta) in params()) {
        let (b, w) = window(&kappa, &rho, &delta);
        let p = prop1_bound(&b, &w);
        let imp = prop1_improved(&b, &w);
        prop_assert_eq!(imp.at_least(&p), Some(true));
        prop_assert_eq!(imp.at_least(&BigRational::one()), Some(false));
        if let Some(e) = imp.exact_value() {
            // second formula: 1 − (1−p)^γ by repeated multiplication
            let mut fail = BigRational::one();
            for _ in 0..w.gamma_u64().unwrap() { fail *= BigRational::one() - &p; }
            prop_assert_eq!(e.clone(), BigRational::one() - fail);
            prop_assert!(imp.enclosure().contains_rational(e));
        }
    }

    /// The AM–GM step of `proofs/prop1-improved.md`, derived independently of its algebra: for a
    /// random attack schedule on one window [0, Δ̂) that satisfies Assumption 1 (checked by the
    /// independent sweep of `check::assumption1`), an attack independent of the attempts blocks
    /// the window's γ uniform attempts with probability Π_l |Ā ∩ I_l|/Δ exactly (one attempt per
    /// slot I_l, independent); 1 minus that must be ≥ the crate's p_det⁺ (κ = 1/5, ρ = 1/2,
    /// Δ = 1/4: γ = 2, Δ̂ = 1/2, p_det = 1/10).
    #[test]
    fn am_gm_window_bound(cuts in prop::collection::vec(0i64..=100, 2..12)) {
        let p = Params::parse("0.2", "0.5", "0.25").unwrap();
        let w = Window::new(p.bound(), &p.deltas()[0]);
        prop_assert_eq!(w.gamma_u64(), Some(2));
        // Sorted cut points on [0, 1/2] paired into closed intervals.
        let mut c: Vec<BigRational> = cuts.iter().map(|&x| r(x, 200)).collect();
        c.sort();
        let iv: Vec<(BigRational, BigRational)> = c.chunks(2).filter(|p| p.len() == 2).map(|p| (p[0].clone(), p[1].clone())).collect();
        let e = jamcheck::check::assumption1::sup_excess(&iv, p.bound().kappa(), p.bound().rho());
        prop_assume!(e.value <= BigRational::zero());
        let delta = r(1, 4);
        let mut blocked = BigRational::one();
        for l in 0..2i64 {
            let (lo, hi) = (&delta * BigRational::from_integer(l.into()), &delta * BigRational::from_integer((l + 1).into()));
            let meas: BigRational = iv.iter().map(|(a, b)| {
                let (x, y) = (a.max(&lo).clone(), b.min(&hi).clone());
                if y > x { y - x } else { BigRational::zero() }
            }).sum();
            blocked *= meas / &delta;
        }
        let pp = prop1_improved(p.bound(), &w);
        let exact = pp.exact_value().unwrap().clone();
        prop_assert_eq!(&exact, &(BigRational::one() - r(81, 100)));
        prop_assert!(BigRational::one() - blocked >= exact);
    }

    /// P[Bin(N,p) ≥ M] ≥ the paper's eq:LowerBoundResult, exactly.
    #[test]
    fn binomial_tail_at_least_paper_tail(p in (1i64..99).prop_map(|x| r(x, 100)), n in 1u64..40, m in 0u64..40) {
        prop_assume!(m <= n);
        let bin = tail_exact(TailKind::Binomial, &p, n, m);
        let paper = tail_exact(TailKind::Paper, &p, n, m);
        prop_assert!(bin >= paper);
        // second formula for the binomial tail: Σ_{j≥M} C(N,j) p^j (1−p)^(N−j)
        let mut upper = BigRational::zero();
        for j in m..=n {
            upper += binom(n, j) * num_traits::pow(p.clone(), j as usize) * num_traits::pow(BigRational::one() - &p, (n - j) as usize);
        }
        prop_assert_eq!(bin, upper);
    }

    /// The binomial tail increases in N and decreases in M.
    #[test]
    fn binomial_tail_monotone(p in (1i64..99).prop_map(|x| r(x, 100)), n in 1u64..30, m in 0u64..30) {
        prop_assume!(m <= n);
        let t = tail_exact(TailKind::Binomial, &p, n, m);
        prop_assert!(tail_exact(TailKind::Binomial, &p, n + 1, m) >= t);
        if m < n { prop_assert!(tail_exact(TailKind::Binomial, &p, n, m + 1) <= t); }
    }

    /// The paper's tail decreases in M (one more non-negative term is subtracted).
    #[test]
    fn paper_tail_monotone_in_m(p in (1i64..99).prop_map(|x| r(x, 100)), n in 1u64..30, m in 0u64..30) {
        prop_assume!(m < n);
        prop_assert!(tail_exact(TailKind::Paper, &p, n, m + 1) <= tail_exact(TailKind::Paper, &p, n, m));
    }

    /// The paper's tail is not monotone in N for M ≥ 2, but decreasing-then-increasing:
    /// its differences change sign at most once, from − to +; and the difference identity
    /// S_M(N+1) − S_M(N) = S_{M−1}(N) − p·S_M(N) holds exactly.
    /// Slow certification (≈ 10 s in release): run with `--include-ignored`, as CI does.
    #[test]
    #[ignore = "slow certification (≈ 10 s): cargo test --release -- --include-ignored"]
    fn paper_tail_unimodal_in_n(p in (1i64..60).prop_map(|x| r(x, 1000)), m in 1u64..6) {
        let one = BigRational::one();
        let s = |n: u64, m: u64| one.clone() - tail_exact(TailKind::Paper, &p, n, m);
        let mut seen_increase = false;
        for n in m.max(1)..(m + 60) {
            let d = s(n + 1, m) - s(n, m);
            let expected = if m >= 1 { s(n, m - 1) - &p * s(n, m) } else { BigRational::zero() };
            prop_assert_eq!(&d, &expected);
            let tail_increases = d.is_negative();
            if seen_increase { prop_assert!(tail_increases || d.is_zero()); }
            if tail_increases { seen_increase = true; }
        }
    }

    /// Enclosures contain the exact values wherever both are computable.
    #[test]
    fn enclosures_contain_exact_values((kappa, rho, delta) in params(), n in 1u64..25, m in 0u64..25) {
        prop_assume!(m <= n);
        let (b, w) = window(&kappa, &rho, &delta);
        let g = w.gamma_u64().unwrap();
        let exact2 = BigRational::from_integer(2.into()) * num_traits::pow(w.q().clone(), g as usize);
        prop_assert!(lemma2_interval_at(&w, PREC).contains_rational(&exact2));
        let p = prop1_bound(&b, &w);
        let pc = Certified::exact(p.clone());
        let nd = Dyadic::from_i64(n as i64);
        for kind in [TailKind::Paper, TailKind::Binomial] {
            let e = tail_exact(kind, &p, n, m);
            prop_assert!(tail_interval(kind, &pc, &nd, m, PREC).contains_rational(&e), "{kind:?}");
        }
    }
}

fn binom(n: u64, k: u64) -> BigRational {
    let mut c = BigRational::one();
    for i in 0..k {
        c = c * BigRational::from_integer((n - i).into())
            / BigRational::from_integer((i + 1).into());
    }
    c
}

/// Lemma 3 (LemmaIntersection) and Proposition 3, derived by brute force instead of by the
/// product identity: over *every* adapted process on N ≤ 3 steps whose conditional success
/// probability after each history is p or 1 (every one of the 2^(2^N − 1) policies), the exact
/// P[Σ_{j<N} Xⱼ ≥ M] is ≥ the crate's paper tail (eq:LowerBoundResult), and its minimum equals
/// the crate's binomial tail P[Bin(N, p) ≥ M] (attained by the constant policy p).
#[test]
fn lemma3_product_bound_exhaustive() {
    let p = r(2, 7);
    for n in 1..=3u32 {
        let nodes = (1u32 << n) - 1; // histories of length 0..n−1, heap-indexed
        for m in 0..=n as u64 {
            let paper = tail_exact(TailKind::Paper, &p, n as u64, m);
            let bin = tail_exact(TailKind::Binomial, &p, n as u64, m);
            let mut min: Option<BigRational> = None;
            for policy in 0u32..(1 << nodes) {
                // Sum over outcome sequences of their probability under the policy.
                let mut total = BigRational::zero();
                for seq in 0u32..(1 << n) {
                    let mut prob = BigRational::one();
                    let mut node = 0u32;
                    for j in 0..n {
                        let q = if (policy >> node) & 1 == 1 {
                            BigRational::one()
                        } else {
                            p.clone()
                        };
                        let x = (seq >> j) & 1 == 1;
                        prob *= if x { q } else { BigRational::one() - q };
                        node = 2 * node + 1 + u32::from(x);
                    }
                    if u64::from(seq.count_ones()) >= m {
                        total += prob;
                    }
                }
                assert!(total >= paper, "N = {n}, M = {m}, policy {policy:b}");
                if min.as_ref().is_none_or(|v| total < *v) {
                    min = Some(total);
                }
            }
            assert_eq!(min.unwrap(), bin, "N = {n}, M = {m}");
        }
    }
}

/// The p_det⁺ enclosure path at the paper's parameters (κ = 0.2, ρ = 0.8, Δ = 0.001: p_det =
/// 1/5005, γ = 1001, so (5004/5005)^1001 has ≈ 26 000 bits and the crate takes the enclosure
/// path) against the exact rational 1 − (5004/5005)^1001, to full width: the enclosure contains
/// it and is at most 10⁻¹⁶ wide relatively, and the 17-digit decimal ends bracket the exact
/// value's own 20-digit expansion.
#[test]
fn p_det_improved_enclosure_to_full_width() {
    let p = Params::parse("0.2", "0.8", "0.001").unwrap();
    let w = Window::new(p.bound(), &p.deltas()[0]);
    let pp = prop1_improved(p.bound(), &w);
    assert!(pp.exact_value().is_none(), "expected the enclosure path");
    let exact = BigRational::one() - num_traits::pow(r(5004, 5005), 1001);
    assert!(pp.enclosure().contains_rational(&exact));
    assert!(
        pp.enclosure().rel_width_approx() <= 1e-16,
        "{}",
        pp.enclosure().rel_width_approx()
    );
    // 20 exact decimal digits of the rational: ⌊exact·10^20⌋.
    let scaled =
        (&exact * BigRational::from_integer(num_traits::pow(BigInt::from(10), 20))).floor();
    let digits = scaled.to_integer().to_string();
    let lo: f64 = pp.lo_string().parse().unwrap();
    let hi: f64 = pp.hi_string().parse().unwrap();
    let mid: f64 = format!("0.{digits}").parse().unwrap();
    assert!(lo <= mid && mid <= hi, "{lo} {mid} {hi}");
    // The same 20 digits from Python: `from fractions import Fraction as F;
    // x = 1 - F(5004, 5005)**1001; x.numerator * 10**20 // x.denominator`.
    assert_eq!(digits, "18128560719460984108");
}

/// The non-vacuous scenario κ = 0.1, ρ = 0.5, Δ = 1: by hand Δ̲ = 1/5, γ = 1, Δ̂ = 1,
/// Δ̃ = (1/2)(1 − 1/5)/2 = 1/5, q = 1/5, 2q^γ = 2/5, p_det = 1 − 1/2 − 1/10 = 2/5,
/// and the 0.99 horizon for M = 1 is the least N with (3/5)^N ≤ 1/100: N = 10
/// ((3/5)^9 ≈ 0.0101, (3/5)^10 ≈ 0.00605).
#[test]
fn nonvacuous_scenario_by_hand() {
    let p = Params::parse("0.1", "0.5", "1").unwrap();
    let w = Window::new(p.bound(), &p.deltas()[0]);
    assert_eq!(w.gamma_u64(), Some(1));
    assert_eq!(*w.delta_tilde(), r(1, 5));
    assert_eq!(lemma2_bound(&w).exact_value(), Some(&r(2, 5)));
    assert_eq!(prop1_bound(p.bound(), &w), r(2, 5));
    let l2 = lemma2_bound(&w);
    for kind in [TailKind::Paper, TailKind::Binomial] {
        let h = horizon(kind, &l2, 1, &r(99, 100), w.delta_hat()).unwrap();
        assert_eq!(h.windows.exact_value(), Some(&r(10, 1)), "{kind:?}");
        assert_eq!(h.seconds.exact_value(), Some(&r(10, 1)));
    }
}

/// Horizons are minimal: tail(N*) ≥ c > tail(N* − 1), checked exactly on small cases.
#[test]
fn horizon_is_the_least_n() {
    for (pn, pd) in [(1, 3), (2, 5), (1, 20), (7, 9)] {
        let p = r(pn, pd);
        let pc = Certified::exact(p.clone());
        for m in 1..5u64 {
            for c in [r(1, 2), r(9, 10), r(99, 100)] {
                for kind in [TailKind::Paper, TailKind::Binomial] {
                    let h = horizon(kind, &pc, m, &c, &BigRational::one()).unwrap();
                    let n = h
                        .windows
                        .exact_value()
                        .unwrap()
                        .to_integer()
                        .to_u64()
                        .unwrap();
                    assert!(
                        tail_exact(kind, &p, n, m) >= c,
                        "{kind:?} p={p} m={m} c={c}"
                    );
                    if n > m {
                        assert!(
                            tail_exact(kind, &p, n - 1, m) < c,
                            "{kind:?} p={p} m={m} c={c} n={n}"
                        );
                    }
                }
            }
        }
    }
}

/// The paper's communication-aware example (κ = 0.2, ρ = 0.8, Δ = 0.001), by hand:
/// Δ̲ = 0.2/0.2 = 1, γ = 1001 (1000·0.001 = 1 is not > 1), Δ̂ = 1001/1000,
/// Δ̃ = 0.2·(1/1000)/1002 = 1/5010000, q = 1/5010, 2q^γ = 2·5010^(−1001), whose log10 is
/// log10 2 − 1001·log10 5010 = −3703.23653359744898180116917809… (Python `decimal`, 50 digits).
#[test]
fn paper_aware_example_by_hand() {
    let p = Params::parse("0.2", "0.8", "0.001").unwrap();
    let w = Window::new(p.bound(), &p.deltas()[0]);
    assert_eq!(w.gamma_u64(), Some(1001));
    assert_eq!(*w.delta_low(), r(1, 1));
    assert_eq!(*w.delta_hat(), r(1001, 1000));
    assert_eq!(*w.delta_tilde(), r(1, 5_010_000));
    assert_eq!(*w.q(), r(1, 5010));
    let l2 = lemma2_bound(&w);
    let expected = BigRational::new(2.into(), num_traits::pow(BigInt::from(5010), 1001));
    assert_eq!(l2.exact_value(), Some(&expected));
    assert!(l2.enclosure().contains_rational(&expected));
    let log = l2.log10().unwrap();
    let lo = log.lo().to_f64_approx();
    let hi = log.hi().to_f64_approx();
    assert!(
        lo <= -3703.236533597448 + 1e-9 && hi >= -3703.236533597449 - 1e-9,
        "{lo} {hi}"
    );
    assert!(l2.lo_string().ends_with("e-3704"), "{}", l2.lo_string());
    // The 0.99 horizon for M = 1: N ≥ ln(100)/(−ln(1−p)) ≈ 4.605170185988091/p, so
    // log10 N ≈ log10(4.605170185988091) + 3703.2365335974490 = 3703.899785.
    let h = horizon(TailKind::Binomial, &l2, 1, &r(99, 100), w.delta_hat()).unwrap();
    let hl = h.windows.log10().unwrap().mid_approx();
    let expected_log = 4.605170185988091f64.log10() + 3703.236533597449;
    assert_abs_diff_eq!(hl, expected_log, epsilon = 1e-9);
    assert!(h.windows.exact_value().is_none());
    assert!(h.windows.enclosure().rel_width_approx() < 1e-15);
}

/// γ = 10⁹ stays cheap and certified: κ = 1, ρ = 1/2, Δ = 2·10⁻⁹ + tiny → Δ̲ = 2, γ = 10⁹.
#[test]
fn gamma_one_billion_is_certified() {
    let p = Params::parse("1", "0.5", "2.0000000000000001e-9").unwrap();
    let w = Window::new(p.bound(), &p.deltas()[0]);
    assert_eq!(w.gamma_u64(), Some(1_000_000_000));
    let l2 = lemma2_bound(&w);
    assert!(l2.exact_value().is_none());
    assert!(l2.is_positive());
    let log = l2.log10_approx().unwrap();
    // log10(2q^γ) = log10 2 + γ·log10 q with q = Δ̃/Δ ≈ (1/2)(Δ̂ − 2)/(10⁹+1)/Δ
    let q = w.q().to_f64().unwrap();
    let expected = 2f64.log10() + 1e9 * q.log10();
    assert_relative_eq!(log, expected, max_relative = 1e-12,);
    let n = BigUint::from(1000u32);
    let t = tail(TailKind::Binomial, &l2, &n, 1).unwrap();
    assert!(t.is_positive());
    let h = horizon(TailKind::Binomial, &l2, 1, &r(99, 100), w.delta_hat()).unwrap();
    assert!(h.windows.log10_approx().unwrap() > 1e9);
}
