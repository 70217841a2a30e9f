//! Criterion benches of `jamcheck reproduce`: one Table 1 cell (8 replicates, ρ = 0.8,
//! σ = 10⁵, the slowest row) and the figure experiments with their SVGs. `reproduce all` must
//! stay within 2 minutes on 2 cores; it takes about 2 s.
use criterion::{criterion_group, criterion_main, Criterion};
use jamcheck::reproduce::{self, table1, Experiment, NoProgress, Options};

fn table1_cell(c: &mut Criterion) {
    let rho = [table1::rhos()[2].clone()];
    let sigma = [table1::sigmas()[2].clone()];
    c.bench_function("table1 cell rho=0.8 sigma=1e5, 8 runs", |b| {
        b.iter(|| table1::simulate(&rho, &sigma, 8, 1, &NoProgress).unwrap())
    });
}

fn figures(c: &mut Criterion) {
    let mut g = c.benchmark_group("figures");
    g.sample_size(10);
    for exp in [Experiment::Fig5, Experiment::Fig6] {
        g.bench_function(exp.name(), |b| {
            b.iter(|| reproduce::run(exp, &Options::default()).unwrap())
        });
    }
    g.finish();
}

criterion_group!(benches, table1_cell, figures);
criterion_main!(benches);
