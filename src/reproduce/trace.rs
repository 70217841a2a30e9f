//! Runs that also log every attempt (time, agent, jammed), and trajectories resampled for
//! plotting.
//!
//! The engine's [`Trace`] has a row whenever some uⁱ changes; xⁱ is linear in between, so
//! xⁱ(τ) = xⁱ(t) + uⁱ(t)(τ − t) for the last row t ≤ τ, exactly. Agents move at speed ≤ 1, so a
//! uniform grid of step h draws every trajectory within h of the truth.
use super::plot::{color, Line};
use crate::attack::{Attack, AttemptContext, BudgetViolation};
use crate::scenario::{run_against, Scenario};
use crate::sim::{Outcome, RunOptions, Trace};

/// One communication attempt as the channel saw it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AttemptLog {
    /// tₖⁱ.
    pub time: f64,
    /// i, 0-based.
    pub agent: usize,
    /// Whether it fell in an attack interval (φ = 0).
    pub jammed: bool,
}

/// An attacker wrapper that logs every attempt it is asked about.
pub struct Observed {
    inner: Box<dyn Attack<f64>>,
    /// The attempts, in time order.
    pub log: Vec<AttemptLog>,
}

impl Observed {
    /// Wrap an attacker.
    pub fn new(inner: Box<dyn Attack<f64>>) -> Self {
        Self {
            inner,
            log: Vec::new(),
        }
    }
}

impl Attack<f64> for Observed {
    fn kind(&self) -> &'static str {
        self.inner.kind()
    }
    fn jammed(&mut self, t: &f64, ctx: &AttemptContext<'_, f64>) -> bool {
        let j = self.inner.jammed(t, ctx);
        self.log.push(AttemptLog {
            time: *t,
            agent: ctx.agent,
            jammed: j,
        });
        j
    }
    fn budget(&mut self, t: &f64) -> f64 {
        self.inner.budget(t)
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<f64>> {
        self.inner.take_violations()
    }
    fn finish(&mut self, until: &f64) {
        self.inner.finish(until)
    }
    fn record(&mut self) {
        self.inner.record()
    }
    fn intervals(&mut self, until: &f64, cap: usize) -> Vec<(f64, f64)> {
        self.inner.intervals(until, cap)
    }
    fn given_in_advance(&self) -> bool {
        self.inner.given_in_advance()
    }
}

/// A run of `scenario` with `seed` exactly as [`crate::scenario::run_f64`] makes it (the same
/// attempt times and attacker), with the trajectories traced and every attempt logged.
pub fn observed_run(scenario: &Scenario, seed: u64) -> (Outcome<f64>, Vec<AttemptLog>) {
    let mut attack = Observed::new(scenario.build_attack::<f64>(seed));
    let opts = RunOptions {
        trace: true,
        ..RunOptions::default()
    };
    let out = run_against(scenario, seed, &mut attack, &opts);
    (out, attack.log)
}

/// xⁱ at each time of `grid` (increasing), from the trace rows of agent i.
pub fn resample(trace: &Trace<f64>, agent: usize, grid: &[f64]) -> Vec<(f64, f64)> {
    let rows: Vec<(f64, f64, i8)> = trace
        .states
        .iter()
        .filter(|r| r.1 as usize == agent)
        .map(|r| (r.0, r.2, r.3))
        .collect();
    grid.iter()
        .map(|&tau| {
            let k = rows.partition_point(|r| r.0 <= tau);
            let x = match k {
                0 => rows.first().map_or(0.0, |r| r.1),
                _ => {
                    let (t, x, u) = rows[k - 1];
                    if k == rows.len() {
                        // The last row is the end of the run: the state stays there.
                        x
                    } else {
                        x + f64::from(u) * (tau - t)
                    }
                }
            };
            (tau, x)
        })
        .collect()
}

/// `samples` + 1 equally spaced times covering [t0, t1].
pub fn grid((t0, t1): (f64, f64), samples: usize) -> Vec<f64> {
    let n = samples.max(1);
    (0..=n)
        .map(|k| t0 + (t1 - t0) * k as f64 / n as f64)
        .collect()
}

/// One polyline per agent ("agent 1" … "agent n") over [t0, t1].
pub fn agent_lines(trace: &Trace<f64>, n: usize, range: (f64, f64), samples: usize) -> Vec<Line> {
    let g = grid(range, samples);
    (0..n)
        .map(|i| Line {
            label: format!("agent {}", i + 1),
            points: resample(trace, i, &g),
            color: color(i),
        })
        .collect()
}

/// The y range of the lines, padded by 8 %.
pub fn y_range(lines: &[Line]) -> (f64, f64) {
    let (lo, hi) = lines
        .iter()
        .flat_map(|l| l.points.iter().map(|p| p.1))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), y| {
            (a.min(y), b.max(y))
        });
    if !lo.is_finite() {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-3);
    (lo - pad, hi + pad)
}
