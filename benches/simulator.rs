//! Criterion benches of the event-driven engine (f64 hot path).
//!
//! - the paper's deterministic setting with the periodic attack σ = 10⁵ until settle (the
//!   scenario of `benches/data/periodic-1e5.toml`), plus the paper presets;
//! - scaling on rings (d = 2) and grids (d = 4) with n = 10²…10⁵ agents for a fixed number of
//!   attempts (≈ 2·10⁵). Beyond 10⁵ agents criterion is too slow: `examples/scaling.rs` measures
//!   the cost per attempt up to 10⁶ (ring, grid, random regular).
//!
//! The whole-process figures of the README (`simulate`, `check`, `reproduce`) come from
//! `benches/hardware-limit.sh`.
//!
//! Throughput is reported in attempts per second.
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use jamcheck::attack::AttackSpec;
use jamcheck::attack::Periodic;
use jamcheck::graph::Graph;
use jamcheck::params::DurationBound;
use jamcheck::protocol::RandomizedAttempts;
use jamcheck::scenario::{run_f64, Scenario};
use jamcheck::sim::{simulate, RunOptions, System};
use num_rational::BigRational;
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// paper-deterministic with the periodic attack of eq:example_attacks, σ = 10⁵ (κ = 0.2, ρ = 0.8),
/// built with the validated builder (Assumption 1 re-checked).
fn periodic_paper_deterministic() -> Scenario {
    let base = Scenario::preset("paper-deterministic", false).expect("preset");
    let bound = DurationBound::new(ratio(1, 5), ratio(4, 5)).expect("κ, ρ");
    let s = base
        .with_attack(AttackSpec::Periodic {
            bound,
            sigma: ratio(100_000, 1),
        })
        .expect("within Assumption 1");
    assert_eq!(s.attack().kind(), "periodic");
    s
}

fn ratio(p: i64, q: i64) -> BigRational {
    BigRational::new(p.into(), q.into())
}

fn presets(c: &mut Criterion) {
    let mut g = c.benchmark_group("until-settle");
    let cfg = RunOptions::default();
    let mut cases = vec![(
        "paper-deterministic-periodic-1e5".to_string(),
        periodic_paper_deterministic(),
    )];
    for (name, kind) in [("paper-deterministic", "random"), ("paper-aware", "aware")] {
        let s = Scenario::preset(name, false).unwrap();
        assert_eq!(s.attack().kind(), kind, "{name}");
        cases.push((name.to_string(), s));
    }
    for (name, s) in &cases {
        let o = run_f64(s, 1, &cfg);
        assert!(o.t_settle.is_some() && o.record.total() == 0, "{name}");
        g.throughput(Throughput::Elements(o.attempts.iter().sum()));
        g.bench_function(name.as_str(), |b| {
            let mut seed = 0;
            b.iter(|| {
                seed += 1;
                black_box(run_f64(s, seed % 16 + 1, &cfg))
            })
        });
    }
    g.finish();
}

fn scaling(c: &mut Criterion) {
    let mut g = c.benchmark_group("scaling");
    g.sample_size(10);
    let target_attempts = 200_000u64;
    for (family, make) in [
        ("ring", (|n: usize| Graph::ring(n)) as fn(usize) -> Graph),
        ("grid", |n: usize| {
            let side = (n as f64).sqrt().round() as usize;
            Graph::grid(side, side)
        }),
    ] {
        for n in [100usize, 1_000, 10_000, 100_000] {
            let graph = make(n);
            let n = graph.n();
            let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(42);
            let x0: Vec<f64> = (0..n)
                .map(|_| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
                .collect();
            let delta = 0.001;
            let sys = System {
                graph,
                x0,
                deltas: vec![delta; n],
                holds: vec![delta / 1.01; n],
                epsilon: 0.02,
                gammas: vec![1; n],
                horizon: target_attempts as f64 * delta / n as f64,
            };
            let opts = RunOptions::default();
            let once = || {
                let mut attack = Periodic::new(0.2, 0.8, 100_000.0);
                simulate(
                    &sys,
                    RandomizedAttempts::new(1, sys.deltas.clone()),
                    &mut attack,
                    &opts,
                )
            };
            let attempts: u64 = once().attempts.iter().sum();
            g.throughput(Throughput::Elements(attempts));
            g.bench_with_input(BenchmarkId::new(family, n), &n, |b, _| {
                b.iter(|| black_box(once()))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, presets, scaling);
criterion_main!(benches);
