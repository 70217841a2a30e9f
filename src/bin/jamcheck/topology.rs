//! `--graph SPEC`: replace the scenarios' topology by a named family (ring, grid, random
//! regular), so that large systems need no huge TOML file.
use anyhow::Context;
use jamcheck::graph::GraphSpec;
use jamcheck::scenario::Scenario;

/// The `--graph` help text.
pub const HELP: &str = "Replace the scenario's graph: ring:N, grid:RxC (4-neighbour, not \
    periodic, R·C agents) or regular:N,D,SEED (a random D-regular simple connected graph, \
    ChaCha8 from SEED); at most 10^6 agents, for every scenario of the run. The per-agent lists (initial x, delta, hold) are \
    laid over the N agents cyclically (agent i gets entry i mod their length) and every \
    hypothesis is checked again with the new degrees";

/// The scenarios on the graph `spec` names (unchanged without `--graph`).
///
/// # Errors
/// A malformed or impossible `spec`, or a scenario that breaks a hypothesis on that graph;
/// the message starts with `--graph`.
pub fn apply(spec: Option<&str>, scenarios: Vec<Scenario>) -> anyhow::Result<Vec<Scenario>> {
    let Some(spec) = spec else {
        return Ok(scenarios);
    };
    let quoted = jamcheck::exact::quote_input(spec);
    let graph = spec
        .parse::<GraphSpec>()
        .and_then(|g| g.build())
        .map_err(|e| anyhow::anyhow!("--graph {quoted}: {e}"))?;
    scenarios
        .iter()
        .map(|s| {
            s.with_graph(graph.clone())
                .with_context(|| format!("--graph {quoted}: scenario {}", s.name()))
        })
        .collect()
}
