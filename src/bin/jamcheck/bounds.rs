//! `jamcheck bounds`: the paper's analytic quantities, exactly or as certified enclosures.
use anyhow::Result;
use jamcheck::bounds::aware_exact::AwareSection;
use jamcheck::bounds::report::{BoundsReport, Query};
use jamcheck::exact::parse_natural;
use jamcheck::params::{parse_param, ParamError, Params};
use num_traits::ToPrimitive;
use std::process::ExitCode;

/// Arguments of `jamcheck bounds`. Defaults: the paper's communication-aware example
/// (κ = 0.2, ρ = 0.8, Δ = 0.001; subsec:Communication-Aware-Attacks).
#[derive(clap::Args, Debug)]
pub struct BoundsArgs {
    /// κ ≥ 0 of Assumption 1 (exact: 0.2, 1/5, 2e-1 …).
    #[arg(long, default_value = "0.2", allow_hyphen_values = true)]
    kappa: String,
    /// ρ ∈ (0, 1) of Assumption 1.
    #[arg(long, default_value = "0.8", allow_hyphen_values = true)]
    rho: String,
    /// Slot length Δ, or one per agent separated by commas (Δⁱ).
    #[arg(long, default_value = "0.001", allow_hyphen_values = true)]
    delta: String,
    /// Number N of Δ̂-windows for the tails of Proposition 3.
    #[arg(long, allow_hyphen_values = true)]
    windows: Option<String>,
    /// Number M of successful windows (default 1).
    #[arg(long, allow_hyphen_values = true)]
    successes: Option<String>,
    /// Confidence c ∈ (0, 1): print the smallest N whose tail bound reaches c.
    #[arg(long, allow_hyphen_values = true)]
    confidence: Option<String>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Also solve the worst-case MDP of one window with M cells per slot exactly: V_M =
    /// 1 − max P[φ̂ = 0] (JSON key `worst_case`), shown next to c^γ/γ!.
    #[arg(long, value_name = "M", allow_hyphen_values = true)]
    worst_case_cells: Option<String>,
    /// `aware`: also compute the exact window probabilities under the communication-aware
    /// attack eq:wiser-h-tau-1 (needs a common Δ and --agents).
    #[arg(long, value_parser = ["aware"])]
    attack: Option<String>,
    /// Number N ≥ 1 of agents, for --attack aware.
    #[arg(long)]
    agents: Option<u64>,
    /// Number K (1 ≤ K ≤ N) of targeted agents, for --attack aware (default N).
    #[arg(long)]
    targets: Option<u64>,
}

fn natural(name: &str, s: &str) -> Result<num_bigint::BigUint, ParamError> {
    parse_natural(s).map_err(|source| ParamError::Parse {
        name: name.into(),
        input: s.into(),
        source,
    })
}

/// Run the command.
pub fn run(args: BoundsArgs) -> Result<ExitCode> {
    let params = Params::parse(&args.kappa, &args.rho, &args.delta)?;
    let m = match &args.successes {
        Some(s) => {
            let m = natural("successes", s)?;
            m.to_u64().ok_or_else(|| ParamError::Inconsistent {
                name: "successes".into(),
                message: format!("M = {m} is too large"),
            })?
        }
        None => 1,
    };
    if args.successes.is_some() && args.windows.is_none() && args.confidence.is_none() {
        anyhow::bail!("--successes needs --windows N or --confidence C");
    }
    let windows = match &args.windows {
        Some(s) => Some((natural("windows", s)?, m)),
        None => None,
    };
    let confidence = match &args.confidence {
        Some(s) => Some((parse_param("confidence", s)?, m)),
        None => None,
    };
    let worst = match &args.worst_case_cells {
        Some(s) => Some(crate::worst_case::compute(
            &params,
            &natural("worst-case-cells", s)?,
        )?),
        None => None,
    };
    let aware = match (&args.attack, args.agents) {
        (Some(_), Some(n)) => Some(AwareSection::compute(&params, n, args.targets)?),
        (Some(_), None) => anyhow::bail!("--attack aware needs --agents N (N ≥ 1)"),
        (None, _) if args.agents.is_some() || args.targets.is_some() => {
            anyhow::bail!("--agents/--targets need --attack aware")
        }
        (None, _) => None,
    };
    let report = BoundsReport::compute(
        params,
        Query {
            windows,
            confidence,
        },
    )?;
    if args.json {
        let mut json = report.to_json();
        if let Some(w) = &worst {
            crate::worst_case::add_json(&mut json, w);
        }
        if let Some(a) = &aware {
            json["aware_exact"] = a.to_json();
        }
        println!("{}", serde_json::to_string_pretty(&json)?);
    } else {
        print!("{}", report.to_human());
        if let Some(w) = &worst {
            print!("{}", crate::worst_case::human(w));
        }
        if let (Some(a), Some(first)) = (&aware, report.agents().first()) {
            let v_m = worst.as_ref().and_then(|w| w.first()).map(|w| w.success());
            print!(
                "{}",
                a.ladder(&first.lemma2, &first.lemma2_tight, v_m.as_ref())
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}
