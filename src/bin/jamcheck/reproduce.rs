//! `jamcheck reproduce`: runs the experiments of [`jamcheck::reproduce`], writes per experiment
//! `<name>.json`, CSV data and SVG figures into `--out`, and prints the reports (or, with
//! `--json`, one JSON object keyed by experiment).
use crate::progress::Bars;
use anyhow::Context;
use clap::Args;
use jamcheck::reproduce::{self, Experiment, Options};
use rayon::prelude::*;
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Largest `--runs` accepted (Table 1 keeps about 64 bytes per run and cell).
pub const MAX_RUNS: u64 = 1_000_000;

/// Arguments of `jamcheck reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Which experiment: table1, fig5, fig6, fig7, hold, baseline, tightness, targeted or all.
    #[arg(default_value = "all")]
    experiment: String,
    /// Monte Carlo runs per Table 1 cell, 1 to 10^6 (fig7 and hold use min(runs, 10) seeds).
    #[arg(long, default_value_t = 50)]
    runs: u64,
    /// First seed S (replicate r uses S + r).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Output directory.
    #[arg(long, default_value = "reproduce-out")]
    out: PathBuf,
    /// Print one JSON object with every summary instead of the text reports.
    #[arg(long)]
    json: bool,
}

/// Run `jamcheck reproduce`.
///
/// # Errors
/// An unknown experiment, an invalid scenario, or a file that cannot be written.
pub fn run(args: ReproduceArgs) -> anyhow::Result<ExitCode> {
    let exps: Vec<Experiment> = if args.experiment == "all" {
        Experiment::ALL.to_vec()
    } else {
        vec![args.experiment.parse()?]
    };
    if args.runs == 0 || args.runs > MAX_RUNS {
        anyhow::bail!(
            "--runs {}: must be between 1 and {MAX_RUNS} (Table 1 keeps every run of its cells)",
            args.runs
        );
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("cannot create {}", args.out.display()))?;
    let bars = Bars::on_stderr(false);
    let opts = Options {
        runs: args.runs,
        seed: args.seed,
        progress: &bars,
    };
    let mut all = serde_json::Map::new();
    let start = Instant::now();
    // The experiments run concurrently (each also runs its replicates in parallel), so that the
    // sequential parts of one (exact bounds, figures, its last long runs) overlap the others;
    // their outputs are written and printed in order, as far as the first error, as before.
    let outputs: Vec<_> = exps
        .par_iter()
        .map(|&exp| {
            let t0 = Instant::now();
            let out = reproduce::run(exp, &opts);
            (out, t0.elapsed().as_secs_f64())
        })
        .collect();
    for (exp, (out, secs)) in exps.into_iter().zip(outputs) {
        let out = out?;
        let mut summary = out.summary.clone();
        if let Some(obj) = summary.as_object_mut() {
            obj.insert("wall_seconds".into(), secs.into());
        }
        let json_path = args.out.join(format!("{}.json", exp.name()));
        jamcheck::output::write_atomic(
            &json_path,
            serde_json::to_string_pretty(&summary)?.as_bytes(),
        )
        .with_context(|| format!("cannot write {}", json_path.display()))?;
        let mut written = vec![json_path.display().to_string()];
        for (name, contents) in &out.files {
            let path = args.out.join(name);
            jamcheck::output::write_atomic(&path, contents.as_bytes())
                .with_context(|| format!("cannot write {}", path.display()))?;
            written.push(path.display().to_string());
        }
        if args.json {
            all.insert(exp.name().into(), summary);
        } else {
            outln!("{}", out.text)?;
            outln!("  wrote {} ({secs:.1} s)\n", written.join(", "))?;
        }
    }
    if args.json {
        outln!(
            "{}",
            serde_json::to_string_pretty(&serde_json::Value::Object(all))?
        )?;
    } else {
        outln!("total {:.1} s", start.elapsed().as_secs_f64())?;
    }
    Ok(ExitCode::SUCCESS)
}
