//! The engine's shortcuts against its plain time-ordered loop, on random systems.
//!
//! ```text
//! for each of CASES random systems (graph, x(0), Δⁱ, Tⁱ, ε, horizon) × attack × options:
//!   simulate_with(…, fast = true)  ==  simulate_with(…, fast = false)
//!   (the whole Outcome, and every jammed time the attack was told of: none recorded, each in
//!   time order, or as sorted runs like `check`'s recording)
//! ```
//! The shortcuts (jammed attempts taken ahead of the queue, the engine's window of a lazy
//! attack's intervals, quiet slots, the agent-by-agent and slot-by-slot frozen phases, the
//! attempts passed over after settling) each have tests on chosen systems; this one draws the
//! systems, so that their combinations and edge cases are met too: budget-starved attackers
//! (duty > ρ), slots of different lengths, holds longer than a slot, targets, self-triggered
//! times, windows and runs past settling; window-optimal attackers of random admissible
//! policies (`optimal_case`: driven to the horizon after settling, or kept in time order where
//! a cell starts at the horizon); and, from 2¹⁶ agents, the large queue's calendar,
//! prefetches and one-block streams, with every attack kind. Every case runs in a worker thread
//! with a time limit, so a shortcut that does not end fails the test instead of stalling it:
//! with the loop in `live` that `benches/difffuzz.py` found put back, the random systems stop at
//! case 20 (`a_look_ahead_past_several_chunks_returns` regresses that loop itself).
use super::frozen::tests::{assert_same, both_with, both_with_runs, MakeAttack};
use super::frozen::DRIVEN;
use super::{RunOptions, System};
use crate::attack::{
    Aware, Clairvoyant, JamTable, NoAttack, Optimal, Periodic, Pinpoint, RandomOnOff, Schedule,
    TableShape,
};
use crate::graph::Graph;
use crate::protocol::{AttemptTimes, RandomizedAttempts, SelfTriggered};
use num_rational::BigRational;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::Arc;

/// Random systems drawn (each with one attack and one set of options).
const CASES: u64 = 1000;

/// A connected graph on n agents: a random tree (or a path, ring or star) and a few chords.
fn graph(rng: &mut ChaCha8Rng, n: usize) -> Graph {
    let mut edges = Vec::new();
    let shape = rng.random_range(0..4);
    for i in 2..=n {
        let parent = match shape {
            0 | 1 => i - 1,
            2 => 1,
            _ => rng.random_range(1..i),
        };
        edges.push((parent, i));
    }
    if shape == 1 && n > 2 {
        edges.push((1, n));
    }
    for _ in 0..rng.random_range(0..=n.min(4)) {
        let (a, b) = (rng.random_range(1..=n), rng.random_range(1..=n));
        if a != b
            && !edges.contains(&(a.min(b), a.max(b)))
            && !edges.contains(&(a.max(b), a.min(b)))
        {
            edges.push((a.min(b), a.max(b)));
        }
    }
    Graph::from_edges(&edges).expect("a connected simple graph")
}

/// One random case: the system, its attack (made afresh for each run), the options, and
/// whether the attempt times are self-triggered.
struct Case {
    sys: System<f64>,
    attack: Box<MakeAttack>,
    what: String,
    opts: RunOptions,
    self_triggered: bool,
    seed: u64,
}

fn case(c: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(c);
    let n = rng.random_range(2..=12usize);
    let graph = graph(&mut rng, n);
    let kind = rng.random_range(0..8u32);
    // The aware attack needs a common Δ; the others get one a third of the time.
    let common = kind == 5 || rng.random_bool(1.0 / 3.0);
    let base = [0.001, 0.002, 0.005, 0.01][rng.random_range(0..4)];
    let deltas: Vec<f64> = (0..n)
        .map(|_| {
            if common {
                base
            } else {
                base * rng.random_range(1.0..3.0)
            }
        })
        .collect();
    let divisor = [1.01, 1.5, 3.0, 0.7][rng.random_range(0..4)];
    let holds = deltas.iter().map(|d| d / divisor).collect();
    let (kappa, rho) = (
        [0.2, 0.05, 0.5][rng.random_range(0..3)],
        [0.8, 0.5, 0.3, 0.9][rng.random_range(0..4)],
    );
    let gammas = deltas
        .iter()
        .map(|d| (kappa / ((1.0 - rho) * d)).floor() as u64 + 1)
        .collect();
    let sys = System {
        graph,
        x0: (0..n).map(|_| rng.random_range(-1.0..1.0)).collect(),
        deltas: deltas.clone(),
        holds,
        epsilon: [0.02, 0.05, 0.1, 0.2][rng.random_range(0..4)],
        gammas,
        horizon: [0.5, 1.0, 3.0][rng.random_range(0..3)],
    };
    let seed = rng.random();
    let (what, attack): (String, Box<MakeAttack>) = match kind {
        0 => (
            "none".into(),
            Box::new(move || Box::new(NoAttack::new(kappa))),
        ),
        1 | 2 => {
            let f = [20.0, 500.0, 1587.0, 5000.0][rng.random_range(0..4)];
            let duty = [0.3, 0.8, 0.95, 0.99][rng.random_range(0..4)];
            let s = rng.random();
            (
                format!("random f = {f}, duty = {duty}"),
                Box::new(move || Box::new(RandomOnOff::new(kappa, rho, f, duty, s))),
            )
        }
        3 => {
            let sigma = [37.0, 1000.0, 1e5][rng.random_range(0..3)];
            (
                format!("periodic σ = {sigma}"),
                Box::new(move || Box::new(Periodic::new(kappa, rho, sigma))),
            )
        }
        4 => {
            let (mut t, mut list) = (0.0, Vec::new());
            for _ in 0..rng.random_range(1..200) {
                t += rng.random_range(0.0..0.02);
                let e = t + rng.random_range(0.0..0.01);
                list.push((t, e));
                t = e + 1e-6;
            }
            (
                format!("schedule of {}", list.len()),
                Box::new(move || Box::new(Schedule::new(kappa, rho, list.clone()))),
            )
        }
        5 => {
            let targets: Option<Vec<usize>> = rng
                .random_bool(0.5)
                .then(|| (0..n).filter(|_| rng.random_bool(0.4)).collect())
                .filter(|t: &Vec<usize>| !t.is_empty());
            let delta = base;
            (
                format!("aware, targets {targets:?}"),
                Box::new(move || {
                    let a = Aware::new(kappa, rho, delta);
                    Box::new(match &targets {
                        Some(t) => a.with_targets(t.clone()),
                        None => a,
                    })
                }),
            )
        }
        6 => {
            let width = [1e-5, 1e-4][rng.random_range(0..2)];
            (
                format!("pinpoint {width}"),
                Box::new(move || Box::new(Pinpoint::new(kappa, rho, width))),
            )
        }
        _ => (
            "clairvoyant".into(),
            Box::new(move || Box::new(Clairvoyant::new(kappa))),
        ),
    };
    let windows = rng.random_bool(0.5);
    Case {
        sys,
        attack,
        what,
        opts: RunOptions {
            record_windows: windows,
            continue_after_settle: windows || rng.random_bool(0.3),
            ..RunOptions::default()
        },
        self_triggered: kind != 5 && rng.random_bool(0.15),
        seed,
    }
}

/// Case `c` with the shortcuts and with the plain loop, under the three recordings of the
/// jammed times (none, so that jammed attempts may be taken ahead; every one in time order;
/// `check`'s sorted runs); panics where they differ.
fn compare(c: u64, case: Case) {
    let what = format!(
        "case {c} ({}, n = {}, {:?})",
        case.what,
        case.sys.graph.n(),
        case.opts
    );
    if case.self_triggered {
        compare_with(&what, &case, SelfTriggered::new(case.sys.deltas.clone()));
    } else {
        compare_with(
            &what,
            &case,
            RandomizedAttempts::new(case.seed, case.sys.deltas.clone()),
        );
    }
}

/// [`compare`] with the attempt times `times`.
fn compare_with<A: AttemptTimes<f64> + Clone>(what: &str, case: &Case, times: A) {
    let (sys, attack, opts) = (&case.sys, &*case.attack, &case.opts);
    for record in [false, true] {
        let runs = both_with(sys, times.clone(), attack, opts, record);
        assert_same(&format!("{what}, recorded {record}"), runs);
    }
    let (outcomes, blocked, _) = both_with_runs(sys, times, attack, opts);
    assert!(
        outcomes[0] == outcomes[1],
        "{what}, as runs: outcomes differ"
    );
    assert!(
        blocked[0] == blocked[1],
        "{what}, as runs: blocked times differ"
    );
}

/// Random systems against the window-optimal attacker of a random admissible policy (a jam
/// bit per slot, cell, bucket level and attempt seen, set only where the bucket can pay for
/// it): a common Δ = 2⁻ᵏ split into m cells, ρ = R/H, κ = Ku, γ slots per window, any target,
/// and horizons off the cell grid, on window starts and on cell starts that are not window
/// starts (where the frozen phase must keep the queue).
fn optimal_case(c: u64) -> Case {
    let mut rng = ChaCha8Rng::seed_from_u64(c ^ 0x0b7a_11ed);
    let n = rng.random_range(2..=10usize);
    let graph = graph(&mut rng, n);
    let delta = 1.0 / f64::from(1u32 << rng.random_range(7..=10));
    let cells = [1u64, 2, 4, 8][rng.random_range(0..4)];
    let cost = rng.random_range(2..=4u64);
    let refill = rng.random_range(1..cost);
    let capacity = rng.random_range(cost..=40);
    let gamma = rng.random_range(1..=3u64);
    let h = delta / cells as f64;
    let shape = TableShape {
        gamma,
        cells,
        capacity,
        refill,
        cost,
        // u = h/H = Δ/(mH), exact: Δ is a power of two
        unit: BigRational::from_float(h).expect("finite") / BigRational::from_integer(cost.into()),
    };
    let p = [0.3, 0.7, 0.95][rng.random_range(0..3)];
    let bits: Vec<bool> = (0..(gamma * cells * (capacity + 1) * 2))
        .map(|_| rng.random_bool(p))
        .collect();
    let table = Arc::new(
        JamTable::from_fn(shape, (0, 1), |s, cell, b, seen| {
            b + refill >= cost
                && bits
                    [(((s * cells + cell) * (capacity + 1) + b) * 2) as usize + usize::from(seen)]
        })
        .expect("an admissible policy"),
    );
    let target = rng.random_range(0..n);
    let divisor = [1.01, 1.5, 3.0, 0.7][rng.random_range(0..4)];
    let window = gamma as f64 * delta;
    let base = [0.5, 1.0, 3.0][rng.random_range(0..3)];
    let horizon = match rng.random_range(0..4) {
        // a window start, a cell start that is not one, or off the grid
        0 => (base / window).floor() * window,
        1 if cells > 1 || gamma > 1 => (base / window).floor() * window + h,
        _ => base + h * rng.random_range(0.01..0.99),
    };
    let sys = System {
        graph,
        x0: (0..n).map(|_| rng.random_range(-1.0..1.0)).collect(),
        deltas: vec![delta; n],
        holds: vec![delta / divisor; n],
        epsilon: [0.02, 0.05, 0.1, 0.2][rng.random_range(0..4)],
        gammas: vec![gamma; n],
        horizon,
    };
    let windows = rng.random_bool(0.5);
    Case {
        sys,
        attack: Box::new(move || Box::new(Optimal::<f64>::new(table.clone(), target))),
        what: format!(
            "optimal, target {target}, γ = {gamma}, m = {cells}, H = {cost}, R = {refill}, \
             K = {capacity}, p = {p}"
        ),
        opts: RunOptions {
            record_windows: windows,
            continue_after_settle: windows || rng.random_bool(0.5),
            // (a trace holds the attacker's intervals: a cell decided at the horizon shows)
            trace: rng.random_bool(0.3),
            ..RunOptions::default()
        },
        self_triggered: rng.random_bool(0.1),
        seed: rng.random(),
    }
}

/// Run `cases` in a worker thread, each within `limit` seconds (a case that does not end
/// fails the test, naming it, instead of stalling it).
fn within_limit(cases: impl Iterator<Item = (u64, Case)> + Send + 'static, limit: u64) {
    within_limit_then(cases, limit, || ());
}

/// [`within_limit`], then `after` in the worker thread (to read its thread-local counters).
fn within_limit_then<R: Send + 'static>(
    cases: impl Iterator<Item = (u64, Case)> + Send + 'static,
    limit: u64,
    after: impl FnOnce() -> R + Send + 'static,
) -> R {
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        for (c, case) in cases {
            let _ = tx.send(Err(c));
            compare(c, case);
        }
        let _ = tx.send(Ok(after()));
    });
    let mut last = None;
    loop {
        match rx.recv_timeout(std::time::Duration::from_secs(limit)) {
            Ok(Ok(r)) => return r,
            Ok(Err(c)) => last = Some(c),
            Err(std::sync::mpsc::RecvTimeoutError::Timeout) => {
                panic!("case {last:?} does not end")
            }
            Err(std::sync::mpsc::RecvTimeoutError::Disconnected) => {
                panic!("case {last:?} failed (the worker's message is above)")
            }
        }
    }
}

/// The shortcuts give what the plain loop gives, on every case, and every case ends (each
/// within a minute: they take milliseconds).
#[test]
fn shortcuts_equal_the_plain_loop_on_random_systems() {
    within_limit((0..CASES).map(|c| (c, case(c))), 60);
}

/// The shortcuts give what the plain loop gives against window-optimal attackers of random
/// admissible policies ([`optimal_case`]), driven to the horizon after settling or kept in time
/// order; some cases are driven.
#[test]
fn shortcuts_equal_the_plain_loop_against_random_window_policies() {
    let driven = within_limit_then((0..OPTIMAL_CASES).map(|c| (c, optimal_case(c))), 60, || {
        DRIVEN.with(|d| d.get())
    });
    assert!(driven >= 20, "runs driven to the horizon: {driven}");
}

/// Large system `k`'s graph (from 2¹⁶ agents): a ring, a grid or a random 4-regular graph
/// (from `seed`), by k mod 3.
fn large_graph(k: u64, seed: u64) -> Graph {
    match k % 3 {
        0 => Graph::ring(70_000),
        1 => Graph::grid(260, 260),
        _ => Graph::regular(66_000, 4, seed).expect("a 4-regular graph"),
    }
}

/// Random systems against window-optimal attackers.
const OPTIMAL_CASES: u64 = 1000;

/// The same on large systems (from 2¹⁶ agents, where the attempt times are one-block streams):
/// random window-optimal cases laid over a ring, a grid and a random regular graph, every agent
/// starting at 0 (settled at once, so that the frozen phase is the whole run and the attacker
/// is driven from its start), to a horizon of up to 40 slots.
#[test]
fn optimal_attackers_equal_the_plain_loop_on_large_systems() {
    let large = (0..6u64).map(|c| {
        let mut case = optimal_case(c);
        let graph = large_graph(c, c);
        let n = graph.n();
        let sys = &mut case.sys;
        sys.x0 = vec![0.0; n];
        sys.deltas = vec![sys.deltas[0]; n];
        sys.holds = vec![sys.holds[0]; n];
        sys.gammas = vec![sys.gammas[0]; n];
        sys.horizon = sys.horizon.min(40.0 * sys.deltas[0]);
        sys.graph = graph;
        case.self_triggered = false;
        case.opts.continue_after_settle = true;
        (c, case)
    });
    let driven = within_limit_then(large, 600, || DRIVEN.with(|d| d.get()));
    assert!(driven >= 1, "runs driven to the horizon: {driven}");
}

/// The same on large systems (from 2¹⁶ agents: the calendar queue, the prefetches and the
/// one-block streams): a random case of each attack kind (a budget-starved random one too),
/// its Δⁱ, Tⁱ and x(0) laid over a ring, a grid or a random regular graph of 66 000–70 000
/// agents, to a horizon of a few slots.
#[test]
fn shortcuts_equal_the_plain_loop_on_large_systems() {
    let kinds = [
        "none",
        "random",
        "starved",
        "periodic",
        "schedule",
        "aware",
        "pinpoint",
        "clairvoyant",
    ];
    // (the seeds only: a case holds its attack's maker, which stays in the worker thread)
    let mut chosen: Vec<Option<u64>> = kinds.iter().map(|_| None).collect();
    for c in 1_000_000.. {
        let case = case(c);
        let kind = match case.what.split(' ').next() {
            Some("random") if case.what.ends_with("0.95") || case.what.ends_with("0.99") => {
                "starved"
            }
            Some(k) => k.trim_end_matches(','),
            None => continue,
        };
        let k = kinds.iter().position(|&w| w == kind).expect("a known kind");
        if chosen[k].is_none() {
            chosen[k] = Some(c);
        }
        if chosen.iter().all(Option::is_some) {
            break;
        }
    }
    let large = chosen.into_iter().flatten().enumerate().map(|(k, c)| {
        let mut case = case(c);
        let graph = large_graph(k as u64, c);
        let (n, m) = (graph.n(), case.sys.graph.n());
        let sys = &mut case.sys;
        let lay = |v: &[f64]| (0..n).map(|i| v[i % m]).collect::<Vec<_>>();
        sys.x0 = lay(&sys.x0);
        sys.deltas = lay(&sys.deltas);
        sys.holds = lay(&sys.holds);
        sys.gammas = (0..n).map(|i| sys.gammas[i % m]).collect();
        let longest = sys.deltas.iter().cloned().fold(0.0, f64::max);
        sys.horizon = sys.horizon.min(4.0 * longest);
        sys.graph = graph;
        (c, case)
    });
    within_limit(large, 600);
}
