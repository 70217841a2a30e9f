//! Everything `jamcheck bounds` prints, computed once: per slot length Δ the window constants,
//! Lemma 2, Proposition 1 (and its sharpening), the tails of Proposition 3 and the horizons.

use super::lemma2_tight_bound;
use super::prop3::{check_windows, horizon, tail, Horizon, TailKind};
use super::{lemma2_bound, prop1_bound, prop1_improved, Window};
use crate::exact::certified::Certified;
use crate::exact::rational_string;
use crate::params::{ParamError, Params};
use num_bigint::BigUint;
use num_rational::BigRational;
use serde_json::{json, Map, Value};

/// What to compute beyond the per-window constants.
#[derive(Debug, Clone, Default)]
pub struct Query {
    /// N windows and M successes for the tails (Proposition 3).
    pub windows: Option<(BigUint, u64)>,
    /// Confidence c and M for the horizon inversion.
    pub confidence: Option<(BigRational, u64)>,
}

/// The tails of one agent: the paper's and the binomial form with p = 2q^γ, and the binomial
/// form with the deterministic-attack bounds p_det and p_det⁺.
#[derive(Debug, Clone)]
pub struct Tails {
    /// eq:LowerBoundResult with p = 2q^γ.
    pub paper: Certified,
    /// P[Bin(N, 2q^γ) ≥ M].
    pub binomial: Certified,
    /// P[Bin(N, p_det) ≥ M].
    pub prop1: Certified,
    /// P[Bin(N, p_det⁺) ≥ M].
    pub prop1_improved: Certified,
}

/// Horizons (smallest N reaching the confidence) for each tail.
#[derive(Debug, Clone)]
pub struct Horizons {
    /// Paper's form with 2q^γ.
    pub paper: Horizon,
    /// Binomial form with 2q^γ.
    pub binomial: Horizon,
    /// Binomial form with p_det.
    pub prop1: Horizon,
    /// Binomial form with p_det⁺.
    pub prop1_improved: Horizon,
}

/// All quantities for one slot length.
#[derive(Debug, Clone)]
pub struct AgentBounds {
    /// γ, Δ̂, …
    pub window: Window,
    /// 2q^γ (Lemma 2).
    pub lemma2: Certified,
    /// c^γ/γ! (sharper Lemma 2, every attacker not knowing attempt times; per agent).
    pub lemma2_tight: Certified,
    /// p_det (Proposition 1).
    pub prop1: Certified,
    /// p_det⁺.
    pub prop1_improved: Certified,
    /// Tails when asked for.
    pub tails: Option<Tails>,
    /// Horizons when asked for.
    pub horizons: Option<Horizons>,
}

/// The whole report.
#[derive(Debug, Clone)]
pub struct BoundsReport {
    params: Params,
    query: Query,
    agents: Vec<AgentBounds>,
}

impl BoundsReport {
    /// Compute every quantity.
    ///
    /// # Errors
    /// [`ParamError`] for (N, M, c) outside Proposition 3's hypotheses.
    pub fn compute(params: Params, query: Query) -> Result<Self, ParamError> {
        if let Some((n, m)) = &query.windows {
            check_windows(n, &BigUint::from(*m))?;
        }
        let mut agents = Vec::new();
        for delta in params.deltas() {
            let window = Window::new(params.bound(), delta);
            let lemma2 = lemma2_bound(&window);
            let lemma2_tight = lemma2_tight_bound(&window);
            let prop1 = Certified::exact(prop1_bound(params.bound(), &window));
            let prop1_improved = prop1_improved(params.bound(), &window);
            let tails = match &query.windows {
                Some((n, m)) => Some(Tails {
                    paper: tail(TailKind::Paper, &lemma2, n, *m)?,
                    binomial: tail(TailKind::Binomial, &lemma2, n, *m)?,
                    prop1: tail(TailKind::Binomial, &prop1, n, *m)?,
                    prop1_improved: tail(TailKind::Binomial, &prop1_improved, n, *m)?,
                }),
                None => None,
            };
            let horizons = match &query.confidence {
                Some((c, m)) => {
                    let dh = window.delta_hat();
                    Some(Horizons {
                        paper: horizon(TailKind::Paper, &lemma2, *m, c, dh)?,
                        binomial: horizon(TailKind::Binomial, &lemma2, *m, c, dh)?,
                        prop1: horizon(TailKind::Binomial, &prop1, *m, c, dh)?,
                        prop1_improved: horizon(TailKind::Binomial, &prop1_improved, *m, c, dh)?,
                    })
                }
                None => None,
            };
            agents.push(AgentBounds {
                window,
                lemma2,
                lemma2_tight,
                prop1,
                prop1_improved,
                tails,
                horizons,
            });
        }
        Ok(Self {
            params,
            query,
            agents,
        })
    }

    /// Per-agent results (one entry for a common Δ).
    pub fn agents(&self) -> &[AgentBounds] {
        &self.agents
    }

    /// Whether Lemma 2 is a theorem here (it needs a common Δ).
    pub fn lemma2_applies(&self) -> bool {
        self.params.common_delta().is_some()
    }

    fn notes(&self) -> Vec<String> {
        let mut notes = Vec::new();
        if !self.lemma2_applies() {
            notes.push(
                "the Δⁱ differ: Lemma 2 (Lemma:Positive-prob) and Proposition 3 are proved only \
                 for a common Δ (subsec:Consensus-Under-Communication-Aw); their values below \
                 are per-agent evaluations of the formula, not guarantees"
                    .to_string(),
            );
        }
        notes.push(
            "lemma2_tight = c^γ/γ! (c = γ(1−ρ) − κ/Δ) bounds every attacker satisfying \
             Assumption 1 that does not know attempt times in advance (it may observe past \
             attempts and randomise), per agent and so also for different Δⁱ \
             (proofs/lemma2-tight.md); it implies 2q^γ. For attacks that do not depend on the \
             attempts, p_det⁺ remains the larger bound"
                .to_string(),
        );
        notes.push(
            "lemma2/prop3 bound communication-aware attacks (eq:wiser-h-tau-1); prop1/\
             prop1_improved and their tails bound deterministic attacks \
             (Assumption:deterministic_sync)"
                .to_string(),
        );
        if let Some(a) = self.agents.first() {
            if let Some(t) = &a.tails {
                if t.paper.is_nonpositive() {
                    notes.push(
                        "the paper's tail (eq:LowerBoundResult) is ≤ 0 here: vacuous".to_string(),
                    );
                }
            }
        }
        notes
    }

    /// The JSON object of `jamcheck bounds --json`.
    pub fn to_json(&self) -> Value {
        let mut top = Map::new();
        top.insert("kappa".into(), json!(rational_string(self.params.kappa())));
        top.insert("rho".into(), json!(rational_string(self.params.rho())));
        top.insert(
            "delta".into(),
            json!(self
                .params
                .deltas()
                .iter()
                .map(rational_string)
                .collect::<Vec<_>>()),
        );
        top.insert("lemma2_applies".into(), json!(self.lemma2_applies()));
        if let Some((n, m)) = &self.query.windows {
            top.insert("windows".into(), json!(n.to_string()));
            top.insert("successes".into(), json!(m));
        }
        if let Some((c, m)) = &self.query.confidence {
            top.insert("confidence".into(), json!(rational_string(c)));
            top.insert("horizon_successes".into(), json!(m));
        }
        top.insert("notes".into(), json!(self.notes()));
        let per_agent: Vec<Map<String, Value>> = self.agents.iter().map(agent_json).collect();
        if per_agent.len() == 1 {
            for (k, v) in per_agent.into_iter().next().expect("one") {
                top.insert(k, v);
            }
        } else {
            let list: Vec<Value> = per_agent
                .into_iter()
                .enumerate()
                .map(|(i, mut a)| {
                    a.insert("agent".into(), json!(i + 1));
                    Value::Object(a)
                })
                .collect();
            top.insert("agents".into(), Value::Array(list));
        }
        Value::Object(top)
    }

    /// The aligned human table.
    pub fn to_human(&self) -> String {
        let mut out = String::new();
        out.push_str(&format!(
            "jamcheck bounds: κ = {}, ρ = {}, Δ = {}\n",
            rational_string(self.params.kappa()),
            rational_string(self.params.rho()),
            self.params
                .deltas()
                .iter()
                .map(rational_string)
                .collect::<Vec<_>>()
                .join(", ")
        ));
        for note in self.notes() {
            out.push_str(&format!("note: {note}\n"));
        }
        for (i, a) in self.agents.iter().enumerate() {
            out.push('\n');
            if self.agents.len() > 1 {
                out.push_str(&format!(
                    "agent {} (Δ = {})\n",
                    i + 1,
                    rational_string(a.window.delta())
                ));
            }
            let w = &a.window;
            let mut rows: Vec<(String, String)> = vec![
                (
                    "Δ̲ = κ/(1−ρ)".into(),
                    Certified::exact(w.delta_low().clone()).human(),
                ),
                ("γ (eq:gamma-def)".into(), w.gamma().to_string()),
                (
                    "Δ̂ = γΔ".into(),
                    Certified::exact(w.delta_hat().clone()).human(),
                ),
                (
                    "Δ̃ (eq:qdef)".into(),
                    Certified::exact(w.delta_tilde().clone()).human(),
                ),
                ("q = Δ̃/Δ".into(), Certified::exact(w.q().clone()).human()),
                ("Lemma 2: 2q^γ".into(), with_log(&a.lemma2)),
                (
                    "sharper Lemma 2: c^γ/γ! (any attacker)".into(),
                    format!(
                        "{}{}",
                        with_log(&a.lemma2_tight),
                        gain_decades(&a.lemma2_tight, &a.lemma2)
                            .map(|g| format!("  (+{g:.2} decades over 2q^γ)"))
                            .unwrap_or_default()
                    ),
                ),
                ("Prop. 1: p_det = 1−ρ−κ/Δ̂".into(), with_log(&a.prop1)),
                ("p_det⁺ = 1−(1−p_det)^γ".into(), with_log(&a.prop1_improved)),
            ];
            if let (Some(t), Some((n, m))) = (&a.tails, &self.query.windows) {
                let tag = format!("N = {n}, M = {m}");
                rows.push((format!("Prop. 3 paper ({tag})"), vacuity(&t.paper)));
                rows.push(("P[Bin(N,2q^γ) ≥ M]".to_string(), vacuity(&t.binomial)));
                rows.push(("P[Bin(N,p_det) ≥ M]".to_string(), vacuity(&t.prop1)));
                rows.push((
                    "P[Bin(N,p_det⁺) ≥ M]".to_string(),
                    vacuity(&t.prop1_improved),
                ));
            }
            if let (Some(h), Some((c, m))) = (&a.horizons, &self.query.confidence) {
                let tag = format!("c = {}, M = {m}", rational_string(c));
                for (name, hz) in [
                    ("paper", &h.paper),
                    ("binomial 2q^γ", &h.binomial),
                    ("binomial p_det", &h.prop1),
                    ("binomial p_det⁺", &h.prop1_improved),
                ] {
                    rows.push((
                        format!("horizon N, {name} ({tag})"),
                        format!("{}  = {} s", hz.windows.human(), hz.seconds.human()),
                    ));
                }
            }
            let width = rows
                .iter()
                .map(|(k, _)| k.chars().count())
                .max()
                .unwrap_or(0);
            for (k, v) in rows {
                let pad = width - k.chars().count();
                out.push_str(&format!("  {k}{}  {v}\n", " ".repeat(pad)));
            }
        }
        out
    }
}

fn with_log(c: &Certified) -> String {
    match c.log10_approx() {
        Some(l) if c.exact_value().is_none() || l < -6.0 => {
            format!("{}  (log10 ≈ {l:.4})", c.human())
        }
        _ => c.human(),
    }
}

/// log10(tight) − log10(2q^γ) (approximate: midpoint of the certified difference).
fn gain_decades(tight: &Certified, paper: &Certified) -> Option<f64> {
    let (t, p) = (tight.log10()?, paper.log10()?);
    Some(t.sub(&p, crate::exact::certified::PREC).mid_approx())
}

fn vacuity(c: &Certified) -> String {
    if c.is_nonpositive() {
        format!("{}  VACUOUS (≤ 0)", c.human())
    } else {
        with_log(c)
    }
}

fn tail_json(c: &Certified) -> Value {
    let mut v = c.to_json();
    v["vacuous"] = json!(c.is_nonpositive());
    v
}

fn horizon_json(h: &Horizon) -> Value {
    json!({"windows": h.windows.to_json(), "seconds": h.seconds.to_json()})
}

fn agent_json(a: &AgentBounds) -> Map<String, Value> {
    let w = &a.window;
    let mut m = Map::new();
    m.insert("delta_value".into(), json!(rational_string(w.delta())));
    m.insert(
        "gamma".into(),
        match w.gamma_u64() {
            Some(g) => json!(g),
            None => json!(w.gamma().to_string()),
        },
    );
    m.insert("delta_low".into(), json!(rational_string(w.delta_low())));
    m.insert("delta_hat".into(), json!(rational_string(w.delta_hat())));
    m.insert(
        "delta_tilde".into(),
        json!(rational_string(w.delta_tilde())),
    );
    m.insert("q".into(), json!(rational_string(w.q())));
    m.insert("lemma2".into(), a.lemma2.to_json());
    m.insert("lemma2_tight".into(), a.lemma2_tight.to_json());
    if let Some(g) = gain_decades(&a.lemma2_tight, &a.lemma2) {
        m.insert("lemma2_tight_gain_decades".into(), json!(g));
    }
    m.insert("prop1".into(), a.prop1.to_json());
    m.insert("prop1_improved".into(), a.prop1_improved.to_json());
    if let Some(t) = &a.tails {
        m.insert(
            "prop3".into(),
            json!({"paper": tail_json(&t.paper), "binomial": tail_json(&t.binomial)}),
        );
        m.insert("prop1_tail".into(), tail_json(&t.prop1));
        m.insert("prop1_improved_tail".into(), tail_json(&t.prop1_improved));
    }
    if let Some(h) = &a.horizons {
        m.insert(
            "horizon".into(),
            json!({
                "paper": horizon_json(&h.paper),
                "binomial": horizon_json(&h.binomial),
                "prop1": horizon_json(&h.prop1),
                "prop1_improved": horizon_json(&h.prop1_improved),
            }),
        );
    }
    m
}
