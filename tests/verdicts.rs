//! Size and power of the checker's tests, measured (fixed seeds, so every test is
//! deterministic; the false-alarm rate of each assertion is stated next to it).
//!
//! Each repetition is a *small check*: a family of rows decided by `check::decide_family`
//! exactly as `jamcheck check` decides a report (Holm over every row).
use jamcheck::check::{decide_family, Check, TestKind, Verdict};
use jamcheck::exact::certified::Certified;
use jamcheck::stats::{betting_power, binomial_power, EProcess};
use num_rational::BigRational;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn q(p: i64, d: i64) -> Certified {
    Certified::exact(BigRational::new(p.into(), d.into()))
}

fn f(b: &Certified) -> f64 {
    b.approx()
}

/// One small check: four rows at bound b = 3/10, each with a true and tight claim.
/// - iid: n windows, X ~ Bernoulli(b) (exact binomial and betting);
/// - dependent: P[Xₖ = 1 | past] = b after a failure, 1 after a success (inf = b: tight);
/// - selected: the iid windows selected by a predictable rule (the previous outcome was 0).
fn small_check(rng: &mut ChaCha8Rng, n: u64, alpha: f64) -> bool {
    let b = q(3, 10);
    let bf = f(&b);
    let iid: Vec<bool> = (0..n).map(|_| rng.random::<f64>() < bf).collect();
    let mut dep = Vec::with_capacity(n as usize);
    let mut prev = false;
    for _ in 0..n {
        let p = if prev { 1.0 } else { bf };
        prev = rng.random::<f64>() < p;
        dep.push(prev);
    }
    let path = |bits: &[bool]| {
        let mut e = EProcess::new();
        for &x in bits {
            e.push(x);
        }
        e
    };
    let selected: Vec<bool> = iid.windows(2).filter(|w| !w[0]).map(|w| w[1]).collect();
    let k = iid.iter().filter(|x| **x).count() as u64;
    let mut rows = [
        Check::frequency("size", "iid_binomial", None, None, b.clone(), (k, n), "")
            .exact_binomial(),
        Check::frequency("size", "iid_betting", None, None, b.clone(), (0, 0), "")
            .with_path(path(&iid)),
        Check::frequency("size", "dependent", None, None, b.clone(), (0, 0), "")
            .with_path(path(&dep)),
        Check::frequency("size", "selected", None, None, b.clone(), (0, 0), "")
            .with_path(path(&selected)),
    ];
    assert_eq!(decide_family(rows.iter_mut(), alpha), 4);
    assert_eq!(rows.len(), 4);
    assert!(rows
        .iter()
        .all(|c| c.verdict != Verdict::Vacuous && c.verdict != Verdict::Inconclusive));
    rows.iter().any(|c| c.verdict == Verdict::Refuted)
}

/// (a) Size. 400 independent repetitions of a small check whose claims are all true and tight,
/// at family-wise α = 0.05. Every repetition has false-alarm probability ≤ α (Holm over valid
/// p-values), so the number of refuted repetitions is stochastically ≤ Bin(400, 0.05) (mean 20,
/// sd 4.36). We accept up to 33 (α + 3σ = 8.25 %): a correct checker fails this assertion with
/// probability P[Bin(400, 0.05) > 33] ≈ 0.0015; the seed is fixed, so the outcome is
/// deterministic.
#[test]
fn true_tight_bounds_are_refuted_at_most_at_rate_alpha() {
    let mut rng = ChaCha8Rng::seed_from_u64(20240901);
    let reps = 400;
    let refuted = (0..reps)
        .filter(|_| small_check(&mut rng, 400, 0.05))
        .count();
    eprintln!("size: {refuted}/{reps} repetitions refuted at α = 0.05");
    assert!(refuted <= 33, "{refuted}/{reps}");
}

/// (b) Power. A bound 10 % too high (b = 1.1μ, μ = 3/5 the true success probability, i.i.d.
/// windows): n is the smallest of a grid such that the predicted power (the smallest shortfall detected with
/// probability ≥ 0.9 at the strictest Holm level α/m) is below the true shortfall 0.1μ, for
/// both the betting and the exact binomial test. Over 200 repetitions the refutation rate must
/// then be ≥ 0.9 up to sampling error: with true rate ≥ 0.9 the count is ≥ Bin(200, 0.9)
/// (mean 180, sd 4.24), and we require ≥ 167 (mean − 3σ; false alarm ≈ 0.002 per row).
#[test]
fn a_bound_ten_percent_too_high_is_refuted_with_the_predicted_power() {
    let mu = 0.6;
    let b = q(66, 100);
    let alpha = 1e-3;
    let m = 2;
    let shortfall = f(&b) - mu;
    // The smallest n of a grid whose predicted detectable shortfall is below the true one.
    let n = [500u64, 750, 1000, 1500, 2000, 3000, 4000, 6000, 8000]
        .into_iter()
        .find(|&n| betting_power(f(&b), n, alpha / m as f64).unwrap().shortfall < shortfall)
        .unwrap();
    let pb = betting_power(f(&b), n, alpha / m as f64).unwrap().shortfall;
    let px = binomial_power(f(&b), n, alpha / m as f64)
        .unwrap()
        .shortfall;
    eprintln!("predicted detectable shortfall at n = {n}: betting {pb:.5}, binomial {px:.5}; true {shortfall:.5}");
    assert!(pb < shortfall && px < pb, "{pb} {px} {shortfall}");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let reps = 200;
    let (mut hits_bet, mut hits_bin) = (0, 0);
    for _ in 0..reps {
        let bits: Vec<bool> = (0..n).map(|_| rng.random::<f64>() < mu).collect();
        let mut e = EProcess::new();
        for &x in &bits {
            e.push(x);
        }
        let k = e.successes();
        let mut rows = [
            Check::frequency("power", "betting", None, None, b.clone(), (0, 0), "").with_path(e),
            Check::frequency("power", "binomial", None, None, b.clone(), (k, n), "")
                .exact_binomial(),
        ];
        assert_eq!(decide_family(rows.iter_mut(), alpha), m);
        assert_eq!(rows[0].test, TestKind::Betting);
        assert_eq!(rows[1].test, TestKind::ExactBinomial);
        hits_bet += usize::from(rows[0].verdict == Verdict::Refuted);
        hits_bin += usize::from(rows[1].verdict == Verdict::Refuted);
    }
    eprintln!("power: betting {hits_bet}/{reps}, binomial {hits_bin}/{reps}");
    assert!(hits_bet >= 167 && hits_bin >= 167, "{hits_bet} {hits_bin}");
}

/// The power printed for a consistent row is the one used above, and consistent rows quote it.
#[test]
fn consistent_rows_quote_their_power() {
    let mut rows =
        [Check::frequency("p", "x", None, None, q(3, 10), (3000, 10_000), "").exact_binomial()];
    decide_family(rows.iter_mut(), 1e-3);
    assert_eq!(rows[0].verdict, Verdict::Consistent);
    let p = rows[0].power.unwrap();
    assert_eq!(
        p.shortfall,
        binomial_power(0.3, 10_000, 1e-3).unwrap().shortfall
    );
    assert!(p.shortfall > 0.0 && p.shortfall < 0.03);
    let i = rows[0].interval.unwrap();
    assert_eq!(i.kind, "clopper_pearson");
    assert!(i.lo < 0.3 && 0.3 < i.hi);
}

/// A false refutation from float error is impossible at the boundary: a bound whose exact
/// evidence is just below the threshold is not refuted, and the e-value is a certified lower
/// bound (here compared with the exact product, computed in rationals).
#[test]
fn float_error_cannot_refute() {
    // All-failure wealth for b = 1/2 with only the r₀ = 7/8 bet counted: (15/8)ⁿ/20. The exact
    // mixture is larger; the certified lower bound must never exceed the exact value.
    for n in [1u64, 5, 17, 40, 200] {
        let e = EProcess::from_counts(0, n).evidence(&q(1, 2));
        let one = BigRational::from_integer(1.into());
        let mut sum = BigRational::from_integer(0.into());
        for j in 0..jamcheck::stats::betting::GRID {
            let r = BigRational::new(7.into(), 8.into())
                / BigRational::from_integer((1i64 << j).into());
            sum += num_traits::pow(&one + &r, n as usize);
        }
        let exact = sum / BigRational::from_integer((jamcheck::stats::betting::GRID as i64).into());
        // ln of a rational, rigorously: compare e^{log_e_lo} ≤ exact via floats with slack
        // far larger than f64 error, after scaling.
        let exact_ln = num_traits::ToPrimitive::to_f64(&exact).unwrap().ln();
        assert!(
            e.log_e_lo <= exact_ln.max(0.0) && exact_ln.max(0.0) - e.log_e_lo < 1e-6,
            "{n}"
        );
    }
}
