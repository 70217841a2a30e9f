//! `jamcheck reproduce`: runs the experiments of [`jamcheck::reproduce`], writes per experiment
//! `<name>.json`, CSV data and SVG figures into `--out`, and prints the reports (or, with
//! `--json`, one JSON object keyed by experiment).
use crate::progress::Bars;
use anyhow::Context;
use clap::Args;
use jamcheck::reproduce::{self, Experiment, Options};
use std::path::PathBuf;
use std::process::ExitCode;
use std::time::Instant;

/// Arguments of `jamcheck reproduce`.
#[derive(Args, Debug)]
pub struct ReproduceArgs {
    /// Which experiment: table1, fig5, fig6, fig7, hold, baseline or all.
    #[arg(default_value = "all")]
    experiment: String,
    /// Monte Carlo runs per Table 1 cell (fig7 and hold use min(runs, 10) seeds).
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
    if args.runs == 0 {
        anyhow::bail!("--runs must be at least 1");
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
    for exp in exps {
        let t0 = Instant::now();
        let out = reproduce::run(exp, &opts)?;
        let secs = t0.elapsed().as_secs_f64();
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
            println!("{}", out.text);
            println!("  wrote {} ({secs:.1} s)\n", written.join(", "));
        }
    }
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&serde_json::Value::Object(all))?
        );
    } else {
        println!("total {:.1} s", start.elapsed().as_secs_f64());
    }
    Ok(ExitCode::SUCCESS)
}
