//! The m-cell worst-case MDP of one window (see [`crate::bounds::worst_case`]) in the PRISM
//! language.
//!
//! ```text
//! state    s ∈ [0..γ] (slot; s = γ: all γ attempts blocked), c ∈ [0..m−1] (cell),
//!          b ∈ [0..K] (bucket in units u = gcd(κ, ρh, h)), seen (attempt of slot s happened),
//!          lost (an attempt succeeded, φ̂ = 1)
//! choices  jam  (guard b + R ≥ H):  b′ = b + R − H
//!          idle:                    b′ = min(K, b + R)
//! chance   attempt not yet seen: it falls in cell c w.p. 1/(m − c); blocked iff jam
//! property Pmax=? [F "blocked"]  =  1 − V_m
//! ```
//!
//! In the file the constants are `slots` = γ, `cells` = m, `cap` = K, `refill` = R and
//! `cost` = H (single letters such as `G` and `R` are reserved words in Storm's property parser).
//!
//! Each cell gets its own commands so that every probability is a literal fraction (exact in
//! Storm's `--exact` mode; no division of variables).
use crate::bounds::worst_case::{StateSpace, WorstCaseError};
use crate::bounds::Window;
use crate::exact::rational_string;
use crate::params::DurationBound;
use std::fmt::Write;

/// A PRISM model and its properties file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PrismExport {
    /// The `.prism` (or `.nm`) model text.
    pub model: String,
    /// The `.props` text: `Pmax=? [F "blocked"];`.
    pub properties: String,
}

/// The property whose value is max P[φ̂ = 0] = 1 − V_m.
pub const PROPERTY: &str = "Pmax=? [F \"blocked\"]";

/// Write the m-cell MDP of one window at full budget in the PRISM language.
///
/// # Errors
/// The limits of [`StateSpace::new`] (the same as the exact solver).
pub fn worst_case_prism(
    bound: &DurationBound,
    window: &Window,
    cells: u64,
) -> Result<PrismExport, WorstCaseError> {
    let sp = StateSpace::new(bound, window, cells)?;
    let m = sp.cells;
    let mut t = String::new();
    // Writing to a String cannot fail.
    let mut w = |line: String| {
        t.push_str(&line);
        t.push('\n');
    };
    w(
        "// jamcheck export prism: the worst case of one window at full budget (eq:phi_hat_def),"
            .into(),
    );
    w("// discretized into m cells per slot (proofs/worst-case.md).".into());
    w(format!(
        "// kappa = {}, rho = {}, Delta = {}, gamma = {} (eq:gamma-def), m = {m}, h = Delta/m = {}",
        rational_string(bound.kappa()),
        rational_string(bound.rho()),
        rational_string(window.delta()),
        sp.gamma,
        rational_string(sp.scale.cell_width()),
    ));
    w(format!(
        "// unit u = gcd(kappa, rho*h, h) = {}; K = kappa/u, R = rho*h/u, H = h/u",
        rational_string(sp.scale.unit())
    ));
    w(format!("// {PROPERTY} = max P[phi_hat = 0] = 1 - V_m"));
    w("mdp".into());
    w(String::new());
    w(format!(
        "const int slots = {}; // gamma, slots per window",
        sp.gamma
    ));
    w(format!("const int cells = {m}; // cells per slot"));
    w(format!(
        "const int cap = {}; // K = kappa/u, bucket capacity",
        sp.capacity
    ));
    w(format!(
        "const int refill = {}; // R = rho*h/u, refill per cell",
        sp.refill
    ));
    w(format!(
        "const int cost = {}; // H = h/u, drain per jammed cell",
        sp.cost
    ));
    w(String::new());
    w("module window".into());
    w("  s : [0..slots] init 0; // slot in the window; s = slots: every attempt blocked".into());
    w("  c : [0..cells-1] init 0; // cell in the slot".into());
    w("  b : [0..cap] init cap; // token bucket of Assumption 1, in units (full budget)".into());
    w("  seen : bool init false; // the attempt of slot s happened (and was blocked)".into());
    w("  lost : bool init false; // an attempt succeeded: phi_hat = 1".into());
    let jam = "(b'=b+refill-cost)";
    let idle = "(b'=min(cap,b+refill))";
    let lose = "(lost'=true) & (s'=0) & (c'=0) & (b'=0) & (seen'=false)";
    for c in 0..m {
        w(format!("  // cell {c}"));
        let live = format!("!lost & s<slots & c={c}");
        if c + 1 < m {
            let next = format!("(c'={})", c + 1);
            let (p, q) = (format!("1/{}", m - c), format!("{}/{}", m - c - 1, m - c));
            w(format!(
                "  [jam] {live} & !seen & b+refill>=cost -> {p} : (seen'=true) & {next} & {jam} + {q} : {next} & {jam};"
            ));
            w(format!(
                "  [idle] {live} & !seen -> {p} : {lose} + {q} : {next} & {idle};"
            ));
            w(format!(
                "  [jam] {live} & seen & b+refill>=cost -> {next} & {jam};"
            ));
            w(format!("  [idle] {live} & seen -> {next} & {idle};"));
        } else {
            // Last cell: an unseen attempt falls here for sure; then the slot ends.
            let next_slot = "(s'=s+1) & (c'=0) & (seen'=false)";
            let done = "(s'=slots) & (c'=0) & (seen'=false) & (b'=0)";
            for (when, to) in [("s<slots-1", next_slot), ("s=slots-1", done)] {
                let b_jam = if when == "s<slots-1" {
                    format!(" & {jam}")
                } else {
                    String::new()
                };
                let b_idle = if when == "s<slots-1" {
                    format!(" & {idle}")
                } else {
                    String::new()
                };
                w(format!(
                    "  [jam] {live} & {when} & !seen & b+refill>=cost -> {to}{b_jam};"
                ));
                w(format!(
                    "  [jam] {live} & {when} & seen & b+refill>=cost -> {to}{b_jam};"
                ));
                w(format!("  [idle] {live} & {when} & seen -> {to}{b_idle};"));
            }
            w(format!("  [idle] {live} & !seen -> {lose};"));
        }
    }
    w("  // absorbing".into());
    w("  [done] lost | s=slots -> true;".into());
    w("endmodule".into());
    w(String::new());
    w("label \"blocked\" = s=slots;".into());
    let mut properties = String::new();
    let _ = writeln!(
        properties,
        "// max over attackers of P[all gamma attempts of the window blocked] = 1 - V_m"
    );
    let _ = writeln!(properties, "{PROPERTY};");
    Ok(PrismExport {
        model: t,
        properties,
    })
}
