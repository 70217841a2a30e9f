//! No allocation per event in the f64 engine (issue "Simulator at the hardware limit", item 3).
//!
//! A counting global allocator counts, on the current thread only (a thread-local switch, so
//! the other test threads do not disturb it), every `alloc`, `alloc_zeroed` and `realloc`.
//! For each attack kind one scenario runs with the default [`RunOptions`] (no trace, no
//! windows) except that it goes on after settling, so that the number of events grows with the
//! horizon: horizon H, then 10H. The engine allocates per run (the system in f64, the queue,
//! the outcome's vectors), never per event, so both runs make the same number of allocations
//! although the second processes ≥ 5× the events — equality, which even the amortized growth
//! of a vector would break. The one exception is the `optimal` attacker's list of attacked
//! windows (an output, a few reallocations for 10× the windows). Planted checks show that the
//! counter fires where allocation grows with the events: an attacker that allocates at every
//! attempt (one allocation per attempt counted through the engine), and runs with
//! `trace: true`, which record the states.
use jamcheck::attack::{Attack, AttackSpec, AttemptContext, BudgetViolation};
use jamcheck::params::DurationBound;
use jamcheck::scenario::{run_against, run_f64, Scenario};
use jamcheck::sim::RunOptions;
use num_rational::BigRational;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

/// `System`, counting the allocations of the threads that switched counting on.
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

fn note() {
    // `try_with`: the thread-locals may be gone while a thread exits.
    let _ = COUNTING.try_with(|on| {
        if on.get() {
            let _ = COUNT.try_with(|c| c.set(c.get() + 1));
        }
    });
}

// SAFETY: every call is forwarded unchanged to `System`; the counter is a thread-local `Cell`
// with a const initialiser, which never allocates.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: the caller's contract is `System`'s.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        note();
        // SAFETY: as above.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        note();
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The allocations `f` makes on this thread, and its result.
fn allocations<R>(f: impl FnOnce() -> R) -> (u64, R) {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|on| on.set(true));
    let r = f();
    COUNTING.with(|on| on.set(false));
    (COUNT.with(Cell::get), r)
}

fn ratio(p: i64, q: i64) -> BigRational {
    BigRational::new(p.into(), q.into())
}

/// (allocations, events) of one run of `scenario` to `horizon`, after a warm-up run (lazy
/// statics, the first use of a thread-local). Both runs of [`scaled`] must settle, or neither:
/// the phase after settling has a set-up of its own (the agent-by-agent loop's buffers, once
/// per run), which a run that never settles does not make.
fn run_cost(scenario: &Scenario, horizon: BigRational, trace: bool) -> (u64, u64, bool) {
    let s = scenario.with_horizon(horizon).expect("horizon");
    let opts = RunOptions {
        continue_after_settle: true,
        trace,
        ..RunOptions::default()
    };
    run_f64(&s, 1, &opts);
    let (n, out) = allocations(|| run_f64(&s, 1, &opts));
    (n, out.events, out.t_settle.is_some())
}

/// Runs to H and 10H: the allocation counts (H, 10H) and the events (H, 10H).
fn scaled(scenario: &Scenario, h: BigRational, trace: bool) -> ((u64, u64), (u64, u64)) {
    let (a1, e1, settled1) = run_cost(scenario, h.clone(), trace);
    let (a10, e10, settled10) = run_cost(scenario, h * BigRational::from_integer(10.into()), trace);
    assert_eq!(
        settled1,
        settled10,
        "{}: only one of the runs settles",
        scenario.name()
    );
    assert!(
        e10 >= 5 * e1 && e1 >= 1000,
        "{}: events {e1} → {e10} do not grow with the horizon",
        scenario.name()
    );
    ((a1, a10), (e1, e10))
}

fn preset(name: &str) -> Scenario {
    Scenario::preset(name, false).expect("preset")
}

/// The allocations of a run do not grow with its events.
fn assert_flat(scenario: &Scenario, h: BigRational) {
    let ((a1, a10), (e1, e10)) = scaled(scenario, h, false);
    assert_eq!(
        a1,
        a10,
        "{}: {a1} allocations for {e1} events, {a10} for {e10}",
        scenario.name()
    );
}

#[test]
fn periodic_attack_allocates_nothing_per_event() {
    assert_flat(&preset("nonvacuous"), ratio(2000, 1));
}

#[test]
fn random_attack_allocates_nothing_per_event() {
    // Seed 1 settles at t ≈ 4.44: both runs continue after settling.
    assert_flat(&preset("paper-deterministic"), ratio(5, 1));
}

#[test]
fn aware_attack_allocates_nothing_per_event() {
    assert_flat(&preset("paper-aware"), ratio(1, 1));
}

#[test]
fn targeted_aware_attack_allocates_nothing_per_event() {
    let s = preset("paper-aware")
        .with_attack(AttackSpec::Aware {
            bound: DurationBound::new(ratio(1, 5), ratio(4, 5)).expect("bound"),
            targets: Some(vec![0, 2]),
        })
        .expect("targets");
    assert_flat(&s, ratio(1, 1));
}

#[test]
fn schedule_attack_allocates_nothing_per_event() {
    // 2000 intervals of length 1/4 every unit of time up to t = 2000 (κ = 1/2, ρ = 1/2): the
    // schedule is built before the run (the same for H and 10H), the engine walks it.
    let intervals = (0..2000).map(|k| (ratio(k, 1), ratio(1, 4))).collect();
    let s = preset("nonvacuous")
        .with_attack(AttackSpec::Schedule {
            bound: DurationBound::new(ratio(1, 2), ratio(1, 2)).expect("bound"),
            intervals,
        })
        .expect("schedule");
    assert_flat(&s, ratio(200, 1));
}

/// The default options exactly (stop at settle): paper-aware settles at t ≈ 12.8, so the run
/// to horizon 30 makes ~13× the attempts of the run stopped at t = 1.
#[test]
fn until_settle_runs_allocate_nothing_per_event() {
    let count = |h: i64| {
        let s = preset("paper-aware")
            .with_horizon(ratio(h, 1))
            .expect("horizon");
        run_f64(&s, 1, &RunOptions::default());
        let (n, out) = allocations(|| run_f64(&s, 1, &RunOptions::default()));
        (n, out.events, out.t_settle)
    };
    let (a1, e1, _) = count(1);
    let (a30, e30, settle) = count(30);
    assert!(settle.is_some() && e30 >= 5 * e1, "{e1} → {e30} events");
    assert_eq!(a1, a30, "{a1} allocations for {e1} events, {a30} for {e30}");
}

#[test]
fn pinpoint_attack_on_the_self_triggered_baseline_allocates_nothing_per_event() {
    use jamcheck::reproduce::baseline::{pinpoint, retry, self_triggered};
    let s = self_triggered(&retry())
        .expect("baseline")
        .with_attack(pinpoint())
        .expect("pinpoint");
    assert_flat(&s, ratio(2, 1));
}

#[test]
fn clairvoyant_attack_allocates_nothing_per_event() {
    let s = preset("nonvacuous")
        .with_attack(AttackSpec::Clairvoyant { bound: None })
        .expect("clairvoyant");
    assert_flat(&s, ratio(2000, 1));
}

#[test]
fn no_attack_allocates_nothing_per_event() {
    let s = preset("nonvacuous")
        .with_attack(AttackSpec::None { bound: None })
        .expect("none");
    assert_flat(&s, ratio(2000, 1));
}

#[test]
fn optimal_attack_allocates_only_its_window_list() {
    // The attacker keeps the target's attacked windows (`Attack::attacked_windows`, read by
    // `check` and `reproduce tightness`), one u64 per attacked window, in a vector that grows
    // by doubling, so 10× the windows add at most ⌈log₂ 10⌉ + 1 = 5 reallocations. Driven to
    // the horizon after settling (`Attack::drive_frozen`) it also keeps its intervals as steps,
    // a second such vector: at most 2·5 = 10 (the target's attempts are listed in one
    // allocation). One allocation per event would add thousands.
    // Horizons on the cell grid (200, 2000: in time order after settling) and off it (601/3,
    // 6010/3: driven).
    for (h, lists) in [(ratio(200, 1), 1), (ratio(601, 3), 2)] {
        let ((a1, a10), (e1, e10)) = scaled(&preset("worst-case"), h.clone(), false);
        assert!(
            a10 >= a1 && a10 - a1 <= 5 * lists,
            "worst-case to {h}: {a1} allocations for {e1} events, {a10} for {e10}"
        );
    }
}

/// An attacker that allocates at every attempt it is asked about: what the test must catch.
struct Leaky(Box<dyn Attack<f64>>);

impl Attack<f64> for Leaky {
    fn kind(&self) -> &'static str {
        self.0.kind()
    }
    fn jammed(&mut self, t: &f64, ctx: &AttemptContext<'_, f64>) -> bool {
        std::hint::black_box(Box::new(*t));
        self.0.jammed(t, ctx)
    }
    fn budget(&mut self, t: &f64) -> f64 {
        self.0.budget(t)
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<f64>> {
        self.0.take_violations()
    }
    fn finish(&mut self, until: &f64) {
        self.0.finish(until)
    }
    fn record(&mut self) {
        self.0.record()
    }
    fn intervals(&mut self, until: &f64, cap: usize) -> Vec<(f64, f64)> {
        self.0.intervals(until, cap)
    }
}

/// The planted checks: the counter sees one allocation per attempt when the attacker makes
/// one (through the same engine path), and the amortized growth of a trace, which records the
/// states (a vector that doubles: a few reallocations more for 10× the events).
#[test]
fn the_counter_fires_on_allocations_that_grow_with_the_events() {
    let opts = RunOptions {
        continue_after_settle: true,
        ..RunOptions::default()
    };
    let leaky = |s: &Scenario| {
        let mut attack = Leaky(s.build_attack::<f64>(1));
        allocations(|| run_against(s, 1, &mut attack, &opts))
    };
    let base = preset("paper-deterministic");
    let s1 = base.with_horizon(ratio(1, 1)).expect("horizon");
    let s10 = base.with_horizon(ratio(10, 1)).expect("horizon");
    let ((a1, o1), (a10, o10)) = (leaky(&s1), leaky(&s10));
    let (n1, n10): (u64, u64) = (o1.attempts.iter().sum(), o10.attempts.iter().sum());
    assert!(
        a10 - a1 >= n10 - n1,
        "a leaky attacker: {a1} allocations for {n1} attempts, {a10} for {n10}"
    );
    for (name, h) in [
        ("nonvacuous", ratio(2000, 1)),
        ("paper-deterministic", ratio(5, 1)),
    ] {
        let ((a1, a10), (e1, e10)) = scaled(&preset(name), h, true);
        assert!(
            a1 > 0 && a10 > a1,
            "{name} with a trace: {a1} allocations for {e1} events, {a10} for {e10}"
        );
    }
}
