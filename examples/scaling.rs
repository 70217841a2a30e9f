//! Cost per attempt of the f64 engine on large graphs (ring, grid, random regular), as a plain
//! loop with best-of-N timing in CPU time of the thread (criterion is too slow at n = 10⁶).
//!
//! ```text
//! cargo run --release --example scaling -- [ATTEMPTS] [REPEATS] [CASE ...]
//!   CASE: ring:N, grid:RxC, regular:N,D,SEED (as --graph), grid:N (square), regular:N (D = 10)
//! cargo run --release --example scaling -- one CASE SLOTS
//! ```
//! Per case: the whole run (set-up included) for ATTEMPTS total attempts (default 2·10⁶), and the
//! marginal cost (run with 3·ATTEMPTS minus run with ATTEMPTS, over the extra attempts), which
//! leaves out the O(n) set-up that dominates when each agent attempts only a few times.
//!
//! `one CASE SLOTS` makes a single run of the case's system (x(0) and the attempt times from
//! seed 0) to the horizon SLOTS·Δ and prints its attempts, for a profiler: the difference of two
//! runs (say to 2Δ and to 4Δ) is the cost of the slots between them. With cachegrind's last
//! level set to 2048 lines of 4096 bytes (the reach of the second-level data TLB of the machine
//! the README's figures come from), its last-level misses model the TLB misses, which
//! cachegrind does not simulate (nor does it model software prefetches):
//!
//! ```text
//! valgrind --tool=cachegrind --cache-sim=yes --I1=32768,8,64 --D1=32768,8,64 \
//!     --LL=8388608,8,4096 target/release/examples/scaling one ring:300000 4
//! ```
//!
//! `memory [MB] [REPEATS]` measures what a cache line read at random costs this machine in a
//! buffer of MB MiB (default 512, about a 10⁶-agent run's state): one after the other
//! (a chain of dependent loads: the latency, page walks included), independent loads (as many
//! in flight as the core allows: the throughput a perfectly prefetched engine could reach),
//! and independent read-modify-writes. At n = 10⁶ an attempt touches a few such lines (its
//! agent's record, generator and pending time, its neighbours' records on a success, queue
//! entries), which no layout of a random attempt order keeps in cache; their count times the
//! independent cost is a floor under the cost per attempt beyond the n = 10² one.
//! ```text
//! cargo run --release --example scaling -- memory 512 3
//! ```
use jamcheck::attack::Periodic;
use jamcheck::graph::{Graph, GraphSpec};
use jamcheck::protocol::RandomizedAttempts;
use jamcheck::sim::{simulate, RunOptions, System};
use rand_chacha::rand_core::{RngCore, SeedableRng};

/// This thread's time on a CPU, in seconds (`/proc/thread-self/schedstat`, ns): on a machine
/// shared with other jobs, less noisy than wall time.
fn cpu_seconds() -> f64 {
    let text = std::fs::read_to_string("/proc/thread-self/schedstat").expect("Linux schedstat");
    let ns: u64 = text.split_whitespace().next().unwrap().parse().unwrap();
    ns as f64 * 1e-9
}

fn system(graph: Graph, horizon_attempts: u64) -> System<f64> {
    system_seeded(graph, horizon_attempts, 42)
}

fn system_seeded(graph: Graph, horizon_attempts: u64, seed: u64) -> System<f64> {
    let n = graph.n();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let x0: Vec<f64> = (0..n)
        .map(|_| (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0)
        .collect();
    let delta = 0.001;
    let d = graph.max_degree() as f64;
    System {
        graph,
        x0,
        deltas: vec![delta; n],
        // Tⁱ < min(ε/(2dⁱ), Δⁱ) for every degree.
        holds: vec![(delta / 1.01).min(0.02 / (2.0 * d) / 1.01); n],
        epsilon: 0.02,
        gammas: vec![1; n],
        horizon: horizon_attempts as f64 * delta / n as f64,
    }
}

/// The slots of every agent between which `equal_slots` measures.
const EARLY: u64 = 2;
const LATE: u64 = 6;

/// The most runs (systems held at once) of an `equal_slots` measure.
const MAX_RUNS: u64 = 10_000;

/// (best seconds, attempts) over `repeats` runs.
fn time(sys: &System<f64>, repeats: usize) -> (f64, u64) {
    time_runs(&[(sys, 1)], repeats)
}

/// The systems of `runs` runs to the horizon `slots`·Δ (seeds 0, 1, …, for x(0) and the attempt
/// times), each with its attempt-time seed.
fn slot_systems(graph: &Graph, slots: u64, runs: u64) -> Vec<(System<f64>, u64)> {
    let n = graph.n() as u64;
    (0..runs)
        .map(|r| (system_seeded(graph.clone(), slots * n, r), r))
        .collect()
}

/// The runs of `slot_systems` as `time_runs` takes them.
fn as_runs(v: &[(System<f64>, u64)]) -> Vec<(&System<f64>, u64)> {
    v.iter().map(|(s, r)| (s, *r)).collect()
}

/// The cost per attempt of the slots between `early` and `late` (see `equal_slots` in the
/// output's header): for each of `repeats` tries, the runs to `late`·Δ and the runs to
/// `early`·Δ right after each other (the order alternating from try to try), and the median
/// over the tries of the differences of their CPU times, per extra attempt. A difference of
/// two back-to-back runs follows a drift of the machine's speed less than a difference of
/// two best-of-N times taken one after the other.
fn equal_slots(graph: &Graph, early: u64, late: u64, runs: u64, repeats: usize) -> String {
    let early = slot_systems(graph, early, runs);
    let late = slot_systems(graph, late, runs);
    let (early, late) = (as_runs(&early), as_runs(&late));
    let mut diffs = Vec::with_capacity(repeats);
    let mut extra = 0;
    for k in 0..repeats {
        let ((te, ae), (tl, al)) = if k % 2 == 0 {
            let l = time_runs(&late, 1);
            (time_runs(&early, 1), l)
        } else {
            let e = time_runs(&early, 1);
            (e, time_runs(&late, 1))
        };
        if al <= ae {
            return "settled".to_string();
        }
        extra = al - ae;
        diffs.push(tl - te);
    }
    diffs.sort_by(f64::total_cmp);
    let m = diffs.len();
    let median = if m % 2 == 1 {
        diffs[m / 2]
    } else {
        (diffs[m / 2 - 1] + diffs[m / 2]) / 2.0
    };
    if median <= 0.0 {
        // The thread's CPU time moves by scheduler ticks: too short a run to tell.
        "below-resolution".to_string()
    } else {
        format!("{:.0}", median * 1e9 / extra as f64)
    }
}

/// (best seconds, total attempts) of every (system, attempt-time seed) run in turn, over
/// `repeats` tries.
fn time_runs(runs: &[(&System<f64>, u64)], repeats: usize) -> (f64, u64) {
    let opts = RunOptions::default();
    let mut best = f64::INFINITY;
    let mut attempts = 0;
    for _ in 0..repeats {
        let mut total = 0;
        let start = cpu_seconds();
        for &(sys, seed) in runs {
            let mut attack = Periodic::new(0.2, 0.8, 100_000.0);
            let o = simulate(
                sys,
                RandomizedAttempts::new(seed, sys.deltas.clone()),
                &mut attack,
                &opts,
            );
            total += o.attempts.iter().sum::<u64>();
            std::hint::black_box(o);
        }
        best = best.min(cpu_seconds() - start);
        attempts = total;
    }
    (best, attempts)
}

/// ns per attempt of the longer (seconds, attempts) beyond the shorter, or why not.
fn per_extra_attempt((t1, a1): (f64, u64), (t2, a2): (f64, u64)) -> String {
    if a2 <= a1 {
        "settled".to_string()
    } else if t2 <= t1 {
        // The thread's CPU time moves by scheduler ticks: too short a run to tell.
        "below-resolution".to_string()
    } else {
        format!("{:.0}", (t2 - t1) * 1e9 / (a2 - a1) as f64)
    }
}

/// The graph of a case: what `--graph` takes (`ring:N`, `grid:RxC`, `regular:N,D,SEED`), and the
/// shorthands `grid:N` (⌊√N⌉ × ⌊√N⌉) and `regular:N` (10-regular, seed 1).
fn graph(case: &str) -> Result<Graph, String> {
    let spec = match case.split_once(':') {
        Some(("grid", n)) if !n.contains(['x', 'X']) => match n.parse::<u32>() {
            Ok(n) => {
                let side = f64::from(n).sqrt().round() as usize;
                format!("grid:{side}x{side}")
            }
            Err(_) => return Err(format!("case {case:?}: grid:N needs an integer N")),
        },
        Some(("regular", n)) if !n.contains(',') => format!("regular:{n},10,1"),
        _ => case.to_string(),
    };
    spec.parse::<GraphSpec>()
        .and_then(|g| g.build())
        .map_err(|e| format!("case {case:?}: {e}"))
}

/// `memory [MB] [REPEATS]`: ns per random cache line, dependent, independent and
/// read-modify-write, best of REPEATS, in wall time (a pass is too short for the thread's CPU
/// time, which the kernel updates at its ticks).
fn memory(args: &[String]) {
    let arg = |i: usize, default: usize, what: &str, max: usize| -> usize {
        match args.get(i) {
            None => default,
            Some(a) => a
                .parse()
                .ok()
                .filter(|&v| v > 0 && v <= max)
                .unwrap_or_else(|| {
                    eprintln!("error: {what} = {a:?} must be an integer in [1, {max}]");
                    std::process::exit(2)
                }),
        }
    };
    let mb = arg(0, 512, "MB", 8192);
    let repeats = arg(1, 3, "REPEATS", 1000);
    let lines = mb * (1 << 20) / 64;
    // Line k's first word holds the index of the next line of one random cycle through all.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let mut order: Vec<usize> = (0..lines).collect();
    for k in (1..lines).rev() {
        order.swap(k, (rng.next_u64() % (k as u64 + 1)) as usize);
    }
    let mut words = vec![0u64; lines * 8];
    for k in 0..lines {
        words[order[k] * 8] = (order[(k + 1) % lines] * 8) as u64;
    }
    let reads = 16_000_000.min(16 * lines);
    let random: Vec<usize> = (0..reads)
        .map(|_| (rng.next_u64() % lines as u64) as usize * 8)
        .collect();
    let best = |f: &mut dyn FnMut() -> u64| -> f64 {
        let mut best = f64::INFINITY;
        for _ in 0..repeats {
            let start = std::time::Instant::now();
            std::hint::black_box(f());
            best = best.min(start.elapsed().as_secs_f64());
        }
        best * 1e9 / reads as f64
    };
    let dependent = best(&mut || {
        let mut at = order[0] * 8;
        for _ in 0..reads {
            at = words[at] as usize;
        }
        at as u64
    });
    let independent = best(&mut || {
        random
            .iter()
            .fold(0u64, |sum, &at| sum.wrapping_add(words[at]))
    });
    let rmw = best(&mut || {
        for &at in &random {
            words[at + 1] = words[at + 1].wrapping_add(1);
        }
        words[1]
    });
    println!(
        "memory {mb} MiB, ns per random 64-byte line (best of {repeats}): dependent {dependent:.1}, \
         independent {independent:.1}, read-modify-write {rmw:.1}"
    );
}

/// `one CASE SLOTS`: one run to SLOTS·Δ, its attempts printed.
fn one(args: &[String]) {
    let usage = || -> ! {
        eprintln!("usage: scaling one CASE SLOTS (CASE as --graph; SLOTS a positive number)");
        std::process::exit(2)
    };
    let (Some(case), Some(slots), None) = (args.first(), args.get(1), args.get(2)) else {
        usage()
    };
    let graph = graph(case).unwrap_or_else(|e| {
        eprintln!("error: {e}");
        std::process::exit(2)
    });
    let slots: f64 = match slots.parse() {
        Ok(s) if s > 0.0 && f64::is_finite(s) => s,
        _ => usage(),
    };
    let mut sys = system_seeded(graph, 1, 0);
    sys.horizon = slots * sys.deltas.first().copied().unwrap_or(0.0);
    let mut attack = Periodic::new(0.2, 0.8, 100_000.0);
    let o = simulate(
        &sys,
        RandomizedAttempts::new(0, sys.deltas.clone()),
        &mut attack,
        &RunOptions::default(),
    );
    println!("attempts {}", o.attempts.iter().sum::<u64>());
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.first().is_some_and(|a| a == "one") {
        return one(&args[1..]);
    }
    if args.first().is_some_and(|a| a == "memory") {
        return memory(&args[1..]);
    }
    let count = |i: usize, default: u64, what: &str| -> u64 {
        match args.get(i) {
            None => default,
            Some(a) => a.parse().ok().filter(|&v| v > 0).unwrap_or_else(|| {
                eprintln!("error: {what} = {a:?} must be a positive integer");
                std::process::exit(2)
            }),
        }
    };
    // 3·ATTEMPTS attempts are run, at most 3·10¹²: hours at n = 10⁶, and no overflow.
    let total = count(0, 2_000_000, "ATTEMPTS");
    if total > 1_000_000_000_000 {
        eprintln!("error: ATTEMPTS = {total} must be at most 10^12");
        std::process::exit(2)
    }
    let repeats = count(1, 3, "REPEATS") as usize;
    let cases: Vec<String> = if args.len() > 2 {
        args[2..].to_vec()
    } else {
        ["ring", "grid"]
            .iter()
            .flat_map(|f| [100, 1_000, 10_000, 100_000, 1_000_000].map(|n| format!("{f}:{n}")))
            .chain(["regular:1000000".to_string()])
            .collect()
    };
    let graphs: Vec<Graph> = cases
        .iter()
        .map(|c| graph(c))
        .collect::<Result<_, _>>()
        .unwrap_or_else(|e| {
            eprintln!("error: {e}");
            std::process::exit(2)
        });
    println!(
        "# per-agent generator state: {} bytes (ChaCha8Rng) below {} agents, {} from there \
         (jamcheck::rng::BlockStream)",
        std::mem::size_of::<rand_chacha::ChaCha8Rng>(),
        jamcheck::protocol::BLOCK_STREAMS_FROM,
        std::mem::size_of::<jamcheck::rng::BlockStream>()
    );
    println!(
        "# marginal: \"settled\" when the run settles before ATTEMPTS (no extra attempts), \
         \"below-resolution\" when the longer run took no more CPU time"
    );
    println!(
        "# equal_slots: the cost per attempt of slots {EARLY}..{LATE} of every agent (runs to \
         {LATE}·Δ minus runs to {EARLY}·Δ, back to back, the median of the REPEATS \
         differences), as many runs (seeds 0, 1, …, at most {MAX_RUNS}) as \
         make ≈ ATTEMPTS: \
         every n in the same phase of the dynamics (the marginal compares a settled small \
         system with a large one still converging)"
    );
    println!(
        "family n attempts whole_ns_per_attempt marginal_ns_per_attempt equal_slots_ns_per_attempt \
         (whole, marginal: best of {repeats}; equal_slots: median of {repeats})"
    );
    for (case, graph) in cases.iter().zip(graphs) {
        let family = case.split_once(':').map_or(case.as_str(), |(f, _)| f);
        let (t1, a1) = time(&system(graph.clone(), total), repeats);
        let (t3, a3) = time(&system(graph.clone(), 3 * total), repeats);
        let marginal = per_extra_attempt((t1, a1), (t3, a3));
        // (at most MAX_RUNS systems are built at once: ATTEMPTS may be up to 10¹²)
        let runs = (total / (LATE * graph.n() as u64)).clamp(1, MAX_RUNS);
        let equal = equal_slots(&graph, EARLY, LATE, runs, repeats);
        println!(
            "{family} {} {a1} {:.0} {marginal} {equal}",
            graph.n(),
            t1 * 1e9 / a1.max(1) as f64,
        );
    }
}
