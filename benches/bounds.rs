//! Criterion benches for the analytic quantities and bounds at γ = 10³, 10⁶, 10⁹
//! (κ = 1, ρ = 1/2 so Δ̲ = 2, and Δ slightly above 2/γ).
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use jamcheck::bounds::report::{BoundsReport, Query};
use jamcheck::bounds::{horizon, lemma2_bound, prop1_improved, tail, TailKind, Window};
use jamcheck::params::Params;
use num_rational::BigRational;

fn params_for_gamma(gamma: u64) -> Params {
    // Δ = (2·10¹² + 1)/(γ·10¹²) gives Δ̲/Δ = γ(1 − 1/(2·10¹² + 1)), so ⌊Δ̲/Δ⌋ = γ − 1 and the
    // least k with kΔ > Δ̲ is exactly γ.
    let delta = format!("2000000000001/{}", gamma as u128 * 1_000_000_000_000);
    Params::parse("1", "0.5", &delta).expect("valid")
}

fn bench(c: &mut Criterion) {
    for gamma in [1_000u64, 1_000_000, 1_000_000_000] {
        let p = params_for_gamma(gamma);
        let w = Window::new(p.bound(), &p.deltas()[0]);
        assert_eq!(w.gamma_u64(), Some(gamma));
        c.bench_function(&format!("window/gamma={gamma}"), |b| {
            b.iter(|| Window::new(black_box(p.bound()), black_box(&p.deltas()[0])))
        });
        c.bench_function(&format!("lemma2/gamma={gamma}"), |b| {
            b.iter(|| lemma2_bound(black_box(&w)))
        });
        c.bench_function(&format!("prop1_improved/gamma={gamma}"), |b| {
            b.iter(|| prop1_improved(black_box(p.bound()), black_box(&w)))
        });
        let l2 = lemma2_bound(&w);
        c.bench_function(
            &format!("prop3_binomial_tail_N1e6_M10/gamma={gamma}"),
            |b| b.iter(|| tail(TailKind::Binomial, &l2, &1_000_000u32.into(), 10).unwrap()),
        );
        let conf = BigRational::new(99.into(), 100.into());
        c.bench_function(&format!("horizon_binomial_M10/gamma={gamma}"), |b| {
            b.iter(|| horizon(TailKind::Binomial, &l2, 10, &conf, w.delta_hat()).unwrap())
        });
        let q = Query {
            windows: Some((1_000_000u32.into(), 10)),
            confidence: Some((conf.clone(), 10)),
        };
        let mut g = c.benchmark_group("full_report");
        g.sample_size(10);
        g.bench_function(format!("gamma={gamma}"), |b| {
            b.iter(|| BoundsReport::compute(p.clone(), q.clone()).unwrap())
        });
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
