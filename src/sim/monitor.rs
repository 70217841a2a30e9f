//! The claims checked on every simulated path, and the record of their violations.
//!
//! With πⁱ(t) the latest attempt time tₖⁱ ≤ t with φₖⁱ = 1 and |aveⁱ(tₖⁱ)| ≥ ε (the set Kⁱ of
//! Theorem:consensus's proof) and gⁱ(t) = 1[t − πⁱ(t) < Tⁱ] (= 1[t ∈ 𝒯ⁱ]):
//!
//! ```text
//! lemma1            |uⁱ| = 1 on [πⁱ, πⁱ + Tⁱ)                                     (KeyLemma)
//! sign_consistency  uⁱ ≠ 0 ⇒ uⁱ = sign(aveⁱ) and |aveⁱ(t)| ≥ ε − 2dⁱ(t − πⁱ(t))    (eq:res1)
//! lyapunov          V(x(t)) ≤ V(x(0)) − α ∫₀ᵗ Σ gⁱ,  α = minᵢ(ε − 2dⁱTⁱ)      (eq:integral-ineq)
//! active_time       ∫₀ᵗ Σ gⁱ ≤ V(x(0))/α                                    (eq:epsilon-integral)
//! assumption1       b(t) ≥ 0 at the end of every attack interval    (eq:attack-duration-condition)
//! consensus         at t_C and at settle, aveⁱ recomputed from x satisfies |aveⁱ| ≤ ε  (eq:finalset)
//! ```
//! Both sides of sign_consistency are linear on each piece where no uʲ (j ∈ Nᵢ ∪ {i}) changes, so
//! it is checked at the ends of the pieces; V + αG is convex on each piece between events (V'' =
//! uᵀLu ≥ 0), so the Lyapunov inequality is checked at event times.
use crate::exact::{tolerance, Scalar};
use std::cmp::Ordering;
use std::fmt;

/// A claim of the paper checked by a monitor.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Claim {
    /// KeyLemma.
    Lemma1,
    /// Sign consistency in Theorem:consensus's proof (eq:res1).
    SignConsistency,
    /// eq:integral-ineq.
    Lyapunov,
    /// eq:epsilon-integral.
    ActiveTime,
    /// Assumption 1.
    Assumption1,
    /// The consensus bookkeeping (x ∈ D_ε at t_C and at settle).
    Consensus,
}

impl Claim {
    /// Every claim, in report order.
    pub const ALL: [Claim; 6] = [
        Claim::Lemma1,
        Claim::SignConsistency,
        Claim::Lyapunov,
        Claim::ActiveTime,
        Claim::Assumption1,
        Claim::Consensus,
    ];

    /// The monitor's name (`lemma1`, `sign_consistency`, …).
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Lemma1 => "lemma1",
            Self::SignConsistency => "sign_consistency",
            Self::Lyapunov => "lyapunov",
            Self::ActiveTime => "active_time",
            Self::Assumption1 => "assumption1",
            Self::Consensus => "consensus",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

impl fmt::Display for Claim {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// One violation: which claim, when, which agent (0-based), and the values involved.
#[derive(Debug, Clone, PartialEq)]
pub struct Violation<S> {
    /// The claim.
    pub claim: Claim,
    /// When.
    pub time: S,
    /// The agent (0-based), when the claim is about one agent.
    pub agent: Option<usize>,
    /// The values involved.
    pub detail: String,
}

/// Violations kept (at most `cap` per claim) and counted (all of them).
#[derive(Debug, Clone)]
pub struct Record<S> {
    cap: usize,
    kept: Vec<Violation<S>>,
    counts: [u64; 6],
}

impl<S> Record<S> {
    /// Keep at most `cap` violations of each claim.
    pub fn new(cap: usize) -> Self {
        Self {
            cap,
            kept: Vec::new(),
            counts: [0; 6],
        }
    }

    /// Record a violation.
    pub fn push(
        &mut self,
        claim: Claim,
        time: S,
        agent: Option<usize>,
        detail: impl FnOnce() -> String,
    ) {
        let c = &mut self.counts[claim.index()];
        *c += 1;
        if *c as usize <= self.cap {
            self.kept.push(Violation {
                claim,
                time,
                agent,
                detail: detail(),
            });
        }
    }

    /// How many violations of `claim` occurred (kept or not).
    pub fn count(&self, claim: Claim) -> u64 {
        self.counts[claim.index()]
    }

    /// Total number of violations.
    pub fn total(&self) -> u64 {
        self.counts.iter().sum()
    }

    /// The kept violations, in the order found.
    pub fn violations(&self) -> &[Violation<S>] {
        &self.kept
    }

    /// Take the kept violations.
    pub fn into_violations(self) -> Vec<Violation<S>> {
        self.kept
    }
}

/// The monitors of one run: the engine feeds them the quantities each claim is about (at the
/// ends of linear pieces, at input changes, at the ends of instants) and they record the
/// violations. They hold only their tolerances and what they have seen, none of the engine's
/// state, so each check reads as the claim it tests.
#[derive(Debug, Clone)]
pub struct Monitors<S> {
    record: Record<S>,
    tol_state: S,
    tol_lyap: S,
    tol_time: S,
    /// Per agent, the instant of the last sign-consistency report (one per agent and instant).
    last_sign_violation: Vec<Option<S>>,
    /// The run's V(0) and α ([`Monitors::fix_integrals`]).
    fixed: Option<FixedIntegrals<S>>,
}

/// V(0) and α of a run, given once, with the active-time threshold V(0)/α + tol when α > 0:
/// what [`Monitors::integrals`] checks against at every instant.
#[derive(Debug, Clone)]
struct FixedIntegrals<S> {
    v0: S,
    alpha: S,
    g_max: Option<S>,
}

impl<S: Scalar> Monitors<S> {
    /// Monitors for `n` agents, keeping at most `cap` violations per claim. The Lyapunov
    /// tolerance is set by [`Monitors::fix_integrals`] once V(x(0)) is known.
    pub fn new(n: usize, cap: usize) -> Self {
        Self {
            record: Record::new(cap),
            tol_state: S::tolerance(tolerance::STATE_ABS),
            tol_lyap: S::zero(),
            tol_time: S::tolerance(tolerance::TIME_ABS),
            last_sign_violation: vec![None; n],
            fixed: None,
        }
    }

    /// KeyLemma: uⁱ may not drop from ±1 (to 0 or to ∓1) before πⁱ + Tⁱ. `old_u` → `new_u` at
    /// t, `pi` = πⁱ, `hold` = Tⁱ; `cause` names the event.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn lemma1(
        &mut self,
        i: usize,
        old_u: i8,
        new_u: i8,
        pi: Option<&S>,
        hold: &S,
        t: &S,
        cause: &str,
    ) {
        if new_u == old_u || (new_u != 0 && new_u != -old_u) {
            return;
        }
        if let Some(pi) = pi {
            let until = pi.clone() + hold.clone();
            if *t < until.clone() - self.tol_time.clone() {
                self.lemma1_violation(i, old_u, new_u, pi, &until, t, cause);
            }
        }
    }

    /// [`Self::lemma1`] failed: report it (out of line, with the report's formatting).
    #[cold]
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn lemma1_violation(
        &mut self,
        i: usize,
        old_u: i8,
        new_u: i8,
        pi: &S,
        until: &S,
        t: &S,
        cause: &str,
    ) {
        let (pi_f, until_f) = (pi.to_f64(), until.to_f64());
        self.record.push(Claim::Lemma1, t.clone(), Some(i), || {
            format!(
                "u changes from {old_u} to {new_u} ({cause}) at t = {} < π + T = {until_f} \
                 (π = {pi_f})",
                t.to_f64()
            )
        });
    }

    /// eq:res1 at an end t of a linear piece of agent i with uⁱ = `u` ≠ 0, aveⁱ(t) = `ave`,
    /// πⁱ = `pi` and dⁱ = `degree`: uⁱaveⁱ ≥ ε − 2dⁱ(t − πⁱ) and uⁱaveⁱ > 0.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    pub fn sign_consistency(
        &mut self,
        i: usize,
        u: i8,
        ave: &S,
        pi: &S,
        degree: usize,
        eps: &S,
        t: &S,
    ) {
        let ua = if u > 0 { ave.clone() } else { -ave.clone() };
        let bound = eps.clone() - S::from_i64(2 * degree as i64) * (t.clone() - pi.clone());
        let ok = ua >= bound.clone() - self.tol_state.clone()
            && !(ua < -self.tol_state.clone() || (S::EXACT && ua.is_zero_value()));
        if ok {
            return;
        }
        self.sign_violation(i, u, ave, pi, t, ua, bound);
    }

    /// [`Self::sign_consistency`] failed: report it (out of line, with the report's formatting).
    #[cold]
    #[inline(never)]
    #[allow(clippy::too_many_arguments)]
    fn sign_violation(&mut self, i: usize, u: i8, ave: &S, pi: &S, t: &S, ua: S, bound: S) {
        // One report per agent and instant (a piece end is seen from both sides).
        if let Some(last) = &self.last_sign_violation[i] {
            if last.total_cmp(t) == Ordering::Equal {
                return;
            }
        }
        self.last_sign_violation[i] = Some(t.clone());
        if ua < bound.clone() - self.tol_state.clone() {
            let (ave_f, bound_f) = (ave.to_f64(), bound.to_f64());
            self.record
                .push(Claim::SignConsistency, t.clone(), Some(i), || {
                    format!(
                    "u = {u}, ave = {ave_f} but |ave| >= ε − 2d(t − π) = {bound_f} with the sign \
                     of u is required (π = {})",
                    pi.to_f64()
                )
                });
        } else if ua < -self.tol_state.clone() || (S::EXACT && ua.is_zero_value()) {
            let ave_f = ave.to_f64();
            self.record
                .push(Claim::SignConsistency, t.clone(), Some(i), || {
                    format!("u = {u} but ave = {ave_f}: agent moves away from its neighbours")
                });
        }
    }

    /// Fix the run's V(0) = `v0` and α = `alpha` for [`Self::integrals`] (they do not change
    /// during a run; a later call replaces them), and scale the Lyapunov tolerance to V(0).
    pub fn fix_integrals(&mut self, v0: &S, alpha: &S) {
        self.tol_lyap = S::tolerance(tolerance::LYAPUNOV_REL) * (S::one() + v0.clone());
        let g_max =
            (*alpha > S::zero()).then(|| v0.clone() / alpha.clone() + self.tol_lyap.clone());
        self.fixed = Some(FixedIntegrals {
            v0: v0.clone(),
            alpha: alpha.clone(),
            g_max,
        });
    }

    /// eq:integral-ineq V ≤ V(0) − αG and eq:epsilon-integral G ≤ V(0)/α at t, with the V(0)
    /// and α given to [`Self::fix_integrals`] (eq:epsilon-integral only when α > 0). Before
    /// `fix_integrals` there is nothing to check against, and nothing is checked.
    #[inline]
    pub fn integrals(&mut self, v: &S, g: &S, t: &S) {
        let Some(c) = &self.fixed else {
            return;
        };
        let rhs = c.v0.clone() - c.alpha.clone() * g.clone();
        let v_ok = *v <= rhs.clone() + self.tol_lyap.clone();
        if v_ok && matches!(&c.g_max, Some(b) if *g <= *b) {
            return;
        }
        let (v0, alpha) = (c.v0.clone(), c.alpha.clone());
        self.integrals_slow(v, &v0, &alpha, g, t, rhs);
    }

    #[cold]
    fn integrals_slow(&mut self, v: &S, v0: &S, alpha: &S, g: &S, t: &S, rhs: S) {
        if *v > rhs.clone() + self.tol_lyap.clone() {
            let (v, r, g) = (v.to_f64(), rhs.to_f64(), g.to_f64());
            self.record.push(Claim::Lyapunov, t.clone(), None, || {
                format!("V = {v} > V(0) − αG = {r} (G = {g})")
            });
        }
        if *alpha > S::zero() {
            let bound = v0.clone() / alpha.clone();
            if *g > bound.clone() + self.tol_lyap.clone() {
                let (g, b) = (g.to_f64(), bound.to_f64());
                self.record.push(Claim::ActiveTime, t.clone(), None, || {
                    format!("∫Σg = {g} > V(0)/α = {b}")
                });
            }
        }
    }

    /// eq:finalset for agent i at `what` (t_C or settle): aveⁱ recomputed from x has
    /// |aveⁱ| ≤ ε.
    pub fn consensus(&mut self, i: usize, ave_from_x: &S, eps: &S, t: &S, what: &str) {
        if ave_from_x.abs() > eps.clone() + self.tol_state.clone() {
            let a = ave_from_x.to_f64();
            self.record.push(Claim::Consensus, t.clone(), Some(i), || {
                format!("at {what}: |ave| = {} > ε recomputed from x", a.abs())
            });
        }
    }

    /// The run settled (every agent inside D_ε) while some input was nonzero.
    pub fn settled_with_nonzero_input(&mut self, t: &S) {
        self.record.push(Claim::Consensus, t.clone(), None, || {
            "settled with a nonzero input".to_string()
        });
    }

    /// Assumption 1: the attacker's budget `budget` < 0 at the end (`time`) of interval k.
    pub fn assumption1(&mut self, time: S, budget: &S, interval: u64) {
        let b = budget.to_f64();
        self.record.push(Claim::Assumption1, time, None, || {
            format!(
                "budget b = {b} < 0 at the end of attack interval {}",
                interval + 1
            )
        });
    }

    /// The record of what fired.
    pub fn into_record(self) -> Record<S> {
        self.record
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use num_rational::BigRational;

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    /// The `consensus` monitor (eq:finalset) fires on a planted violation — aveⁱ recomputed from
    /// x outside [−ε, ε] at t_C, or a nonzero input at settle — and stays quiet on the boundary
    /// |aveⁱ| = ε (exact arithmetic, no tolerance).
    #[test]
    fn consensus_monitor_fires_on_a_planted_violation_and_not_on_the_boundary() {
        let mut m = Monitors::<BigRational>::new(2, 10);
        let eps = r(1, 50);
        m.consensus(0, &r(1, 50), &eps, &r(1, 1), "t_C");
        m.consensus(1, &r(-1, 50), &eps, &r(1, 1), "t_C");
        assert_eq!(m.clone().into_record().count(Claim::Consensus), 0);
        m.consensus(1, &r(21, 1000), &eps, &r(2, 1), "t_C");
        m.settled_with_nonzero_input(&r(3, 1));
        let rec = m.into_record();
        assert_eq!(rec.count(Claim::Consensus), 2);
        assert_eq!(rec.violations()[0].agent, Some(1));
        assert!(
            rec.violations()[0].detail.contains("> ε"),
            "{}",
            rec.violations()[0].detail
        );
    }

    /// The engine's check of eq:integral-ineq and eq:epsilon-integral, with V(0) and α fixed
    /// once: quiet at and below V(0)/α, firing above it and when V exceeds V(0) − αG; a later
    /// `fix_integrals` replaces the threshold; with α = 0 only eq:integral-ineq is checked;
    /// before `fix_integrals` nothing is.
    #[test]
    fn integrals_monitor_fires_and_stays_quiet() {
        let (v0, alpha) = (r(1, 1), r(1, 10));
        let mut m = Monitors::<BigRational>::new(1, 10);
        m.integrals(&r(5, 1), &r(50, 1), &r(1, 1));
        assert_eq!(m.clone().into_record().total(), 0, "nothing fixed yet");
        m.fix_integrals(&v0, &alpha);
        // V(0)/α = 10; V = 0 ≤ V(0) − αG = 1 − G/10 while G ≤ 10.
        m.integrals(&r(0, 1), &r(9, 1), &r(1, 1));
        m.integrals(&r(0, 1), &r(10, 1), &r(2, 1));
        assert_eq!(m.clone().into_record().total(), 0);
        // G = 11 > 10 breaks both (V = 0 > 1 − 11/10).
        m.integrals(&r(0, 1), &r(11, 1), &r(3, 1));
        let rec = m.clone().into_record();
        assert_eq!(rec.count(Claim::ActiveTime), 1);
        assert_eq!(rec.count(Claim::Lyapunov), 1);
        // V = 1/2 > V(0) − αG = 1 − 6/10 = 2/5 breaks eq:integral-ineq alone.
        m.integrals(&r(1, 2), &r(6, 1), &r(4, 1));
        // G = 12 > 10 with V = −1 ≤ 1 − 12/10 breaks eq:epsilon-integral alone.
        m.integrals(&r(-1, 1), &r(12, 1), &r(5, 1));
        let rec = m.clone().into_record();
        assert_eq!(rec.count(Claim::ActiveTime), 2);
        assert_eq!(rec.count(Claim::Lyapunov), 2);
        // α = 1/20 gives V(0)/α = 20: G = 11 is fine now (V = −1 ≤ 1 − 11/20), G = 21 is not.
        m.fix_integrals(&v0, &r(1, 20));
        m.integrals(&r(-1, 1), &r(11, 1), &r(6, 1));
        assert_eq!(m.clone().into_record().count(Claim::ActiveTime), 2);
        m.integrals(&r(-1, 1), &r(21, 1), &r(7, 1));
        let rec = m.into_record();
        assert_eq!(rec.count(Claim::ActiveTime), 3);
        assert_eq!(rec.count(Claim::Lyapunov), 2);
        // α = 0: no active-time threshold; V > V(0) still breaks eq:integral-ineq.
        let mut m = Monitors::<BigRational>::new(1, 10);
        m.fix_integrals(&v0, &r(0, 1));
        m.integrals(&r(1, 1), &r(1000, 1), &r(1, 1));
        assert_eq!(m.clone().into_record().total(), 0);
        m.integrals(&r(2, 1), &r(1000, 1), &r(2, 1));
        let rec = m.into_record();
        assert_eq!(rec.count(Claim::Lyapunov), 1);
        assert_eq!(rec.count(Claim::ActiveTime), 0);
    }

    /// In f64 near both thresholds and tolerances, the check reports exactly where the two
    /// inequalities, evaluated here as written (V > V(0) − αG + tol, G > V(0)/α + tol with
    /// tol = LYAPUNOV_REL·(1 + V(0))), fail.
    #[test]
    fn integrals_monitor_reports_where_the_inequalities_fail() {
        let (v0, alpha) = (4.955, 0.011089108910891089);
        let mut m = Monitors::<f64>::new(1, 1000);
        m.fix_integrals(&v0, &alpha);
        let tol = tolerance::LYAPUNOV_REL * (1.0 + v0);
        let g_max = v0 / alpha;
        let (mut lyapunov, mut active) = (Vec::new(), Vec::new());
        let mut t = 0.0;
        for k in 0..400 {
            let g = g_max * (0.99 + 0.0001 * f64::from(k % 200));
            let off = [-1e-3, -1e-9, 0.0, 1e-13, 1e-9, 1e-3][k as usize % 6];
            let v = v0 - alpha * g + off;
            t += 0.5;
            m.integrals(&v, &g, &t);
            if v > v0 - alpha * g + tol {
                lyapunov.push(t);
            }
            if g > g_max + tol {
                active.push(t);
            }
        }
        assert!(!lyapunov.is_empty() && !active.is_empty() && lyapunov.len() < 400);
        let rec = m.into_record();
        let at = |c: Claim| {
            rec.violations()
                .iter()
                .filter(|v| v.claim == c)
                .map(|v| v.time)
                .collect::<Vec<_>>()
        };
        assert_eq!(at(Claim::Lyapunov), lyapunov);
        assert_eq!(at(Claim::ActiveTime), active);
    }

    /// The float tolerance keeps a rounding-size excess quiet in f64 but not a real one.
    #[test]
    fn consensus_monitor_tolerance_in_f64() {
        let mut m = Monitors::<f64>::new(1, 10);
        m.consensus(0, &(0.02 + 1e-12), &0.02, &1.0, "settle");
        assert_eq!(m.clone().into_record().count(Claim::Consensus), 0);
        m.consensus(0, &0.021, &0.02, &1.0, "settle");
        assert_eq!(m.into_record().count(Claim::Consensus), 1);
    }
}
