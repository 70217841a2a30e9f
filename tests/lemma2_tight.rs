//! Regression tests of the sharper Lemma 2 (`proofs/lemma2-tight.md`, Lemma:Positive-prob):
//! P[φ̂ₖⁱ = 1 | ℋ] ≥ c^γ/γ!, c = γ(1−ρ) − κ/Δ = (γ+1)q, for every attacker that does not know
//! attempt times in advance. Every expectation is derived independently of the implementation:
//! by hand, by the Irwin–Hall alternating sum, by a counting (Riemann) bracket of the simplex
//! volume, by exact factorials, or by Stirling in f64 (labelled approximate, with a tolerance).

use jamcheck::bounds::lemma2_tight::{
    lemma2_tight_bound, lemma2_tight_interval, ln_factorial, tight_constant,
};
use jamcheck::bounds::{lemma2_bound, Window};
use jamcheck::exact::Interval;
use jamcheck::params::{DurationBound, Params};
use num_bigint::{BigInt, BigUint};
use num_rational::BigRational;
use num_traits::{One, Signed, ToPrimitive, Zero};
use proptest::prelude::*;
use std::process::Command;

fn r(p: i64, q: i64) -> BigRational {
    BigRational::new(p.into(), q.into())
}

fn win(kappa: &str, rho: &str, delta: &str) -> (Params, Window) {
    let p = Params::parse(kappa, rho, delta).unwrap();
    let w = Window::new(p.bound(), &p.deltas()[0]);
    (p, w)
}

fn factorial(n: u64) -> BigInt {
    (1..=n).map(BigInt::from).product()
}

fn binom(n: u64, k: u64) -> BigInt {
    factorial(n) / (factorial(k) * factorial(n - k))
}

/// Irwin–Hall CDF by the alternating sum P[IH_n ≤ x] = Σ_{k ≤ x} (−1)^k C(n,k)(x−k)^n / n!.
fn irwin_hall_cdf(n: u64, x: &BigRational) -> BigRational {
    let mut s = BigRational::zero();
    let mut k = 0u64;
    while BigRational::from_integer(k.into()) < *x && k <= n {
        let term = num_traits::pow(x - BigRational::from_integer(k.into()), n as usize)
            * BigRational::from_integer(binom(n, k));
        if k.is_multiple_of(2) {
            s += term;
        } else {
            s -= term;
        }
        k += 1;
    }
    s / BigRational::from_integer(factorial(n))
}

/// A rigorous bracket of vol{v ∈ [0,1]^n : Σv < c} (n ≤ 3, c ≤ 1) by counting grid cells of
/// side 1/m: cells with Σ(iⱼ+1) ≤ cm lie inside (lower sum), cells with Σiⱼ < cm meet it.
fn simplex_volume_bracket(n: u32, c: &BigRational, m: i64) -> (BigRational, BigRational) {
    let cm = c * BigRational::from_integer(m.into());
    // count of (i_1..i_n) ∈ [0,m)^n with Σ i ≤ t  (t an integer ≥ −1)
    let count_le = |t: i64| -> i64 {
        if t < 0 {
            return 0;
        }
        let t = t.min(n as i64 * (m - 1));
        let mut total = 0i64;
        match n {
            1 => total = (t + 1).min(m),
            2 => {
                for i in 0..m.min(t + 1) {
                    total += (t - i + 1).min(m);
                }
            }
            3 => {
                for i in 0..m.min(t + 1) {
                    for j in 0..m.min(t - i + 1) {
                        total += (t - i - j + 1).min(m);
                    }
                }
            }
            _ => unreachable!("n ≤ 3"),
        }
        total
    };
    // inside: Σ(i+1) ≤ cm ⇔ Σi ≤ ⌊cm⌋ − n;  meets: Σi < cm ⇔ Σi ≤ ⌈cm⌉ − 1.
    let fl = cm.floor().to_integer().to_i64().unwrap();
    let ce = cm.ceil().to_integer().to_i64().unwrap();
    let cell = BigRational::new(BigInt::one(), BigInt::from(m).pow(n));
    let lo = BigRational::from_integer(count_le(fl - n as i64).into()) * &cell;
    let hi = BigRational::from_integer(count_le(ce - 1).into()) * &cell;
    (lo, hi)
}

/// Hand cases (γ = 1, 2, 3).
#[test]
fn hand_cases() {
    // κ = 0.1, ρ = 0.5, Δ = 1: Δ̲ = 1/5, γ = 1, c = 1/2 − 1/10 = 2/5; c/1! = 2/5 = 2q.
    let (_, w) = win("0.1", "0.5", "1");
    assert_eq!(tight_constant(&w), r(2, 5));
    assert_eq!(lemma2_tight_bound(&w).exact_value(), Some(&r(2, 5)));
    assert_eq!(lemma2_bound(&w).exact_value(), Some(&r(2, 5)));
    // aware-gamma2: κ = 1/5, ρ = 4/5, Δ = 3/5: Δ̲ = 1, γ = 2, c = 2/5 − 1/3 = 1/15, c²/2 = 1/450.
    let (_, w) = win("1/5", "4/5", "3/5");
    assert_eq!(lemma2_tight_bound(&w).exact_value(), Some(&r(1, 450)));
    // κ = 1/5, ρ = 4/5, Δ = 2/5: Δ̲ = 1, γ = 3, c = 3/5 − 1/2 = 1/10, c³/6 = 1/6000.
    let (_, w) = win("1/5", "4/5", "2/5");
    assert_eq!(*w.gamma(), BigUint::from(3u32));
    assert_eq!(lemma2_tight_bound(&w).exact_value(), Some(&r(1, 6000)));
    // The paper's example: c = 1001/5 − 200 = 1/5.
    let (_, w) = win("0.2", "0.8", "0.001");
    assert_eq!(tight_constant(&w), r(1, 5));
}

/// (γ+1)^γ/γ! ≥ 2 with equality iff γ = 1 (so c^γ/γ! ≥ 2q^γ), exactly for γ ≤ 300.
#[test]
fn implies_the_paper_constant_with_equality_iff_gamma_one() {
    let two = BigRational::from_integer(2.into());
    for g in 1u64..=300 {
        let ratio = BigRational::new(BigInt::from(g + 1).pow(g as u32), factorial(g));
        if g == 1 {
            assert_eq!(ratio, two);
        } else {
            assert!(ratio > two, "γ = {g}");
        }
    }
}

/// Step (4) of the proof: P[IH_γ ≤ γ − c] = 1 − c^γ/γ! (alternating sum and symmetry), and the
/// alternating sum at c itself.
#[test]
fn irwin_hall_alternating_sum_agrees() {
    for (k, rho, d) in [
        ("1/5", "4/5", "3/5"),
        ("1/5", "4/5", "2/5"),
        ("0.1", "0.5", "1"),
        ("0.3", "0.3", "0.05"),
        ("7/3", "2/7", "1/3"),
    ] {
        let (_, w) = win(k, rho, d);
        let g = w.gamma_u64().unwrap();
        let c = tight_constant(&w);
        let exact = lemma2_tight_bound(&w).exact_value().unwrap().clone();
        assert_eq!(irwin_hall_cdf(g, &c), exact);
        let upper = BigRational::from_integer(g.into()) - &c;
        assert_eq!(BigRational::one() - irwin_hall_cdf(g, &upper), exact);
    }
}

/// A brute-force integral for γ ≤ 3: the counting bracket of the simplex volume contains c^γ/γ!
/// and is narrow.
#[test]
fn riemann_bracket_contains_the_bound() {
    for (k, rho, d, m) in [
        ("0.1", "0.5", "1", 1000),
        ("1/5", "4/5", "3/5", 15_000),
        ("1/5", "4/5", "2/5", 3000),
        ("0.3", "0.3", "0.2", 400),
    ] {
        let (_, w) = win(k, rho, d);
        let g = w.gamma_u64().unwrap() as u32;
        assert!(g <= 3);
        let c = tight_constant(&w);
        let (lo, hi) = simplex_volume_bracket(g, &c, m);
        let v = lemma2_tight_bound(&w).exact_value().unwrap().clone();
        assert!(lo <= v && v <= hi, "γ = {g}: {lo} ≤ {v} ≤ {hi}");
        assert!((&hi - &lo) < &v * r(1, 10), "bracket too wide");
    }
}

/// The enclosure path (logarithms, Stirling) contains the exact value computed here.
#[test]
fn enclosure_contains_exact_value() {
    // moderate γ (exact-factorial path of ln γ!), and γ = 1200 > 1024 (Stirling path).
    for (k, rho, d) in [
        ("7/3", "2/7", "1/3"),
        ("0.2", "0.8", "0.001"),
        ("599.5", "1/2", "1"),
        ("600.25", "1/2", "1"),
    ] {
        let (_, w) = win(k, rho, d);
        let g = w.gamma_u64().unwrap();
        let c = tight_constant(&w);
        let exact = num_traits::pow(c, g as usize) / BigRational::from_integer(factorial(g));
        let enc = lemma2_tight_interval(&w);
        assert!(enc.contains_rational(&exact), "γ = {g}");
        assert!(enc.rel_width_approx() < 1e-16, "γ = {g}");
        let cert = lemma2_tight_bound(&w);
        assert!(cert.enclosure().contains_rational(&exact));
        if let Some(e) = cert.exact_value() {
            assert_eq!(*e, exact);
        }
    }
    // ln n! on the Stirling path against the exact factorial.
    for n in [1025u64, 1500, 5000] {
        let l = ln_factorial(&BigUint::from(n), 160);
        let e = Interval::from_bigint(&factorial(n), 400).ln(300).unwrap();
        assert!(l.lo() <= e.lo() && e.hi() <= l.hi(), "n = {n}");
    }
}

/// γ = 2^40 − 1, the largest γ `Params` accepts (c = 1/2): a certified enclosure whose log10 agrees with Stirling in f64
/// (approximate, relative tolerance 1e-12), and which is fast.
#[test]
fn huge_gamma_enclosure() {
    // ρ = 1/2, Δ = 1, κ = (2^40 − 2)/2: Δ̲ = 2^40 − 2, γ = 2^40 − 1, c = γ/2 − κ = 1/2.
    let kappa = format!("{}/2", (1u64 << 40) - 2);
    let (_, w) = win(&kappa, "1/2", "1");
    assert_eq!(w.gamma_u64(), Some((1 << 40) - 1));
    assert_eq!(tight_constant(&w), r(1, 2));
    let t0 = std::time::Instant::now();
    let b = lemma2_tight_bound(&w);
    assert!(b.exact_value().is_none() && b.is_positive());
    let l = b.log10_approx().unwrap();
    let n = ((1u64 << 40) - 1) as f64;
    let ln_fact = n * n.ln() - n + 0.5 * (2.0 * std::f64::consts::PI * n).ln();
    let approx = n * 0.5f64.log10() - ln_fact / std::f64::consts::LN_10;
    assert!(((l - approx) / approx).abs() < 1e-12, "{l} vs {approx}");
    assert!(t0.elapsed().as_secs() < 20);
    // and it still dominates 2q^γ
    let paper = lemma2_bound(&w).log10_approx().unwrap();
    assert!(l > paper);
}

fn params() -> impl Strategy<Value = (BigRational, BigRational, BigRational)> {
    (0i64..80, 1i64..40, 1i64..99, 1i64..60, 1i64..40).prop_filter_map(
        "moderate gamma",
        |(a, b, c, e, f)| {
            let kappa = r(a, b);
            let rho = r(c, 100);
            let delta = r(e, f);
            let low = &kappa / (BigRational::one() - &rho);
            ((&low / &delta).to_integer() < BigInt::from(300)).then_some((kappa, rho, delta))
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(128))]

    /// c = γ(1−ρ) − κ/Δ = (γ+1)q ∈ (0, 1−ρ], and c^γ/γ! ≥ 2q^γ with equality iff γ = 1.
    #[test]
    fn dominates_paper_bound((kappa, rho, delta) in params()) {
        let bound = DurationBound::new(kappa.clone(), rho.clone()).unwrap();
        let w = Window::new(&bound, &delta);
        let c = tight_constant(&w);
        let one = BigRational::one();
        prop_assert_eq!(c.clone(), w.gamma_rational() * (&one - &rho) - &kappa / &delta);
        prop_assert!(c.is_positive() && c <= &one - &rho);
        let t = lemma2_tight_bound(&w);
        let p = lemma2_bound(&w);
        match (t.exact_value(), p.exact_value()) {
            (Some(t), Some(p)) => {
                if w.gamma_u64() == Some(1) {
                    prop_assert_eq!(t, p);
                } else {
                    prop_assert!(t > p);
                }
                prop_assert!(*t <= one);
            }
            _ => {
                prop_assert!(t.enclosure().hi() >= p.enclosure().lo());
            }
        }
    }
}

fn jamcheck(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args(args)
        .output()
        .expect("run jamcheck")
}

/// `jamcheck bounds --json`: `lemma2_tight` has the shape of `lemma2`; per agent under
/// `agents` for several Δⁱ; the paper example's log10 values.
#[test]
fn cli_json_keys() {
    let out = jamcheck(&["bounds", "--json"]);
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let t = &v["lemma2_tight"];
    for key in ["exact", "lo", "hi", "log10"] {
        assert!(t.get(key).is_some(), "{key}");
    }
    let keys = |x: &serde_json::Value| {
        let mut k: Vec<String> = x.as_object().unwrap().keys().cloned().collect();
        k.sort();
        k
    };
    assert_eq!(keys(t), keys(&v["lemma2"]));
    // log10(5^−1001/1001!) and log10(2·5010^−1001) from an independent sum of f64 logs
    // (approximate, tolerance 1e-6).
    let lf: f64 = (2..=1001).map(|k| (k as f64).log10()).sum();
    let tight = -1001.0 * 5f64.log10() - lf;
    let paper = 2f64.log10() - 1001.0 * 5010f64.log10();
    assert!((t["log10"].as_f64().unwrap() - tight).abs() < 1e-6);
    assert!((v["lemma2"]["log10"].as_f64().unwrap() - paper).abs() < 1e-6);
    let out = jamcheck(&["bounds", "--json", "--delta", "0.001,0.002"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let agents = v["agents"].as_array().unwrap();
    assert_eq!(agents.len(), 2);
    for a in agents {
        assert!(a["lemma2_tight"]["log10"].as_f64().is_some());
    }
    let human = String::from_utf8(jamcheck(&["bounds"]).stdout).unwrap();
    assert!(human.contains("c^γ/γ!") && human.contains("decades over 2q^γ"));
    assert!(human.contains("p_det⁺ remains the larger bound"));
}
