//! Criterion benches of a large `check` report's rows: the family's verdicts
//! (`decide_family`) and the JSON written row by row (`CheckReport::write_json`), for the
//! 20 rows per agent of a communication-aware scenario (Lemma 2 on all 300 windows and on 16
//! strata of a few windows each, Proposition 3 twice, Lemma 2 tight) on 1000 agents. On large
//! graphs these, not the runs, are most of `check`'s cost (benches/PERFORMANCE.md, round 19).
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use jamcheck::check::{decide_family, Check, CheckReport, ScenarioReport};
use jamcheck::exact::certified::Certified;
use jamcheck::stats::EProcess;
use num_rational::BigRational;

/// A path of n windows, every third one failing from window `skip` on.
fn path(n: u64, skip: u64) -> EProcess {
    let mut e = EProcess::new();
    (0..n).for_each(|i| e.push(i < skip || i % 3 != 0));
    e
}

fn rows(agents: usize) -> Vec<Check> {
    let bound = Certified::exact(BigRational::new(9.into(), 2048.into()));
    let tight = Certified::exact(BigRational::new(81.into(), 8192.into()));
    let mut out = Vec::new();
    for i in 0..agents {
        let row = |claim: &str, bound: &Certified, e: EProcess| {
            Check::frequency("bench", claim, Some(i + 1), None, bound.clone(), (0, 0), "")
                .with_path(e)
        };
        out.push(row("lemma2", &bound, path(300, (i % 7) as u64)));
        for s in 0..16u64 {
            out.push(row(
                "lemma2_stratified",
                &bound,
                path(1 + (s * 5 + i as u64) % 30, 40),
            ));
        }
        for claim in ["prop3_paper", "prop3_binomial"] {
            out.push(
                Check::frequency(claim, claim, Some(i + 1), None, bound.clone(), (2, 2), "")
                    .exact_binomial(),
            );
        }
        out.push(row("lemma2_tight", &tight, path(300, (i % 5) as u64)));
    }
    out
}

fn bench(c: &mut Criterion) {
    let undecided = rows(1000);
    let mut g = c.benchmark_group("check_rows");
    g.sample_size(10);
    g.bench_function("decide_family/20000 rows", |b| {
        b.iter_batched(
            || undecided.clone(),
            |mut r| black_box(decide_family(r.iter_mut(), 1e-3)),
            criterion::BatchSize::LargeInput,
        )
    });
    let mut decided = undecided.clone();
    let m = decide_family(decided.iter_mut(), 1e-3);
    let report = CheckReport::new(
        1e-3,
        m,
        vec![ScenarioReport {
            name: "bench".into(),
            attack: "aware".into(),
            seed: 1,
            replicates: 2,
            windows: (299, 1),
            checks: decided,
            consensus: None,
            outside: Vec::new(),
            family_size: m,
        }],
    );
    g.bench_function("write_json/20000 rows", |b| {
        b.iter(|| {
            let mut sink = std::io::sink();
            report.write_json(&mut sink).unwrap();
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
