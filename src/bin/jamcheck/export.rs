//! `jamcheck export prism`: write the m-cell worst-case MDP of one window
//! ([`jamcheck::export::prism`]) and its property `Pmax=? [F "blocked"]` (= 1 − V_m,
//! eq:phi_hat_def) for PRISM / Storm. Both files are written atomically with
//! [`jamcheck::output::write_atomic`] (temporary file in the same directory, then rename).
use anyhow::{bail, Context, Result};
use jamcheck::bounds::Window;
use jamcheck::exact::parse_natural;
use jamcheck::export::prism::worst_case_prism;
use jamcheck::output::write_atomic;
use jamcheck::params::{ParamError, Params};
use std::path::PathBuf;
use std::process::ExitCode;

/// `jamcheck export <format>`.
#[derive(clap::Subcommand, Debug)]
pub enum ExportCommand {
    /// The worst-case MDP of one window in the PRISM language, plus a `.props` file beside it.
    Prism(PrismArgs),
}

/// Arguments of `jamcheck export prism`.
#[derive(clap::Args, Debug)]
pub struct PrismArgs {
    /// κ ≥ 0 of Assumption 1 (exact: 0.2, 1/5 …).
    #[arg(long, allow_hyphen_values = true)]
    kappa: String,
    /// ρ ∈ (0, 1) of Assumption 1.
    #[arg(long, allow_hyphen_values = true)]
    rho: String,
    /// The (common) slot length Δ > 0.
    #[arg(long, allow_hyphen_values = true)]
    delta: String,
    /// m, the cells per slot.
    #[arg(long, allow_hyphen_values = true)]
    cells: String,
    /// Model file; the properties go to the same path with extension `.props`.
    #[arg(long, default_value = "worst-case.prism")]
    out: PathBuf,
}

/// Run the command.
pub fn run(cmd: ExportCommand) -> Result<ExitCode> {
    let ExportCommand::Prism(args) = cmd;
    let params = Params::parse(&args.kappa, &args.rho, &args.delta)?;
    let [delta] = params.deltas() else {
        return Err(ParamError::Inconsistent {
            name: "delta".into(),
            message: "export prism takes one slot length Δ (one window of one agent)".into(),
        }
        .into());
    };
    let cells = parse_natural(&args.cells).map_err(|source| ParamError::Parse {
        name: "cells".into(),
        input: args.cells.clone(),
        source,
    })?;
    let m = crate::worst_case::cells_u64("cells", "m", &cells)?;
    let window = Window::new(params.bound(), delta);
    let export = worst_case_prism(params.bound(), &window, m).context("--cells")?;
    let props = args.out.with_extension("props");
    if props == args.out {
        bail!(
            "--out {}: the model file must not have the extension .props (the properties go there)",
            args.out.display()
        );
    }
    write_atomic(&args.out, export.model.as_bytes())
        .with_context(|| format!("cannot write {}", args.out.display()))?;
    write_atomic(&props, export.properties.as_bytes())
        .with_context(|| format!("cannot write {}", props.display()))?;
    outln!("wrote model {}", args.out.display())?;
    outln!("wrote properties {}", props.display())?;
    Ok(ExitCode::SUCCESS)
}
