//! Shared helpers of the integration tests: the real binary, exact numbers, hand-built systems.
#![allow(dead_code)]
use jamcheck::attack::{Attack, Schedule};
use jamcheck::graph::Graph;
use jamcheck::protocol::ExplicitAttempts;
use jamcheck::scenario::PRESETS;
use jamcheck::sim::{simulate, Outcome, RunOptions, System};
use num_rational::BigRational;
use std::process::{Command, Output};

/// Run the `jamcheck` binary with `args`.
pub fn jamcheck(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args(args)
        .output()
        .expect("run jamcheck")
}

/// Its standard output as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Its standard error as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn r(p: i64, q: i64) -> BigRational {
    BigRational::new(p.into(), q.into())
}

pub fn two_agents(
    x0: [BigRational; 2],
    delta: BigRational,
    hold: BigRational,
    eps: BigRational,
) -> System<BigRational> {
    System {
        graph: Graph::path(2),
        x0: x0.to_vec(),
        deltas: vec![delta.clone(), delta],
        holds: vec![hold.clone(), hold],
        epsilon: eps,
        gammas: vec![1, 1],
        horizon: r(1, 1),
    }
}

/// Run with explicit attempt times; agent 2 (index 1) attempts at `t2`.
pub fn run_explicit(
    sys: &System<BigRational>,
    t1: &[BigRational],
    t2: &[BigRational],
    attack: &mut dyn Attack<BigRational>,
    horizon: BigRational,
) -> Outcome<BigRational> {
    let times = ExplicitAttempts::new(vec![t1.to_vec(), t2.to_vec()]);
    let sys = System {
        horizon,
        ..sys.clone()
    };
    let opts = RunOptions {
        trace: true,
        ..RunOptions::default()
    };
    simulate(&sys, times, attack, &opts)
}

/// uⁱ as a step function: the (time, u) rows of the trace for `agent`, without repeats.
pub fn steps(o: &Outcome<BigRational>, agent: u32) -> Vec<(BigRational, i8)> {
    let mut v: Vec<(BigRational, i8)> = Vec::new();
    for (t, i, _, u) in &o.trace.as_ref().unwrap().states {
        if *i == agent && !matches!(v.last(), Some((_, p)) if p == u) {
            v.push((t.clone(), *u));
        }
    }
    v
}

/// ε = 1, Δ = 1, T = 2/5 (< min(ε/2, Δ)); agent 2 sits at 10 and never attempts, so agent 1
/// always sees ave = 10 − x¹ ≥ ε and every success gives ũ = 1.
pub fn branch_system() -> System<BigRational> {
    two_agents([r(0, 1), r(10, 1)], r(1, 1), r(2, 5), r(1, 1))
}

/// A schedule of closed intervals given as (start, end), with a budget that never binds.
pub fn jam(intervals: &[(BigRational, BigRational)]) -> Schedule<BigRational> {
    Schedule::new(r(1000, 1), r(1, 2), intervals.to_vec())
}

pub fn preset_text(name: &str) -> String {
    PRESETS
        .iter()
        .find(|(n, _)| *n == name)
        .unwrap()
        .1
        .to_string()
}

/// What a run of the binary under a deadline gave: its output, or `None` when it had to be
/// killed (a hang).
pub struct Timed {
    pub output: Option<Output>,
    pub seconds: f64,
}

/// Run `jamcheck args` and kill it after `limit` seconds.
pub fn jamcheck_timed(args: &[&str], limit: f64) -> Timed {
    use std::io::Read;
    use std::process::Stdio;
    let start = std::time::Instant::now();
    let mut child = Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("run jamcheck");
    // Drain the pipes on threads so that a chatty child cannot block on a full pipe.
    let mut out = child.stdout.take().expect("stdout");
    let mut err = child.stderr.take().expect("stderr");
    let t_out = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = out.read_to_end(&mut v);
        v
    });
    let t_err = std::thread::spawn(move || {
        let mut v = Vec::new();
        let _ = err.read_to_end(&mut v);
        v
    });
    loop {
        if let Some(status) = child.try_wait().expect("wait") {
            let stdout = t_out.join().unwrap_or_default();
            let stderr = t_err.join().unwrap_or_default();
            return Timed {
                output: Some(Output {
                    status,
                    stdout,
                    stderr,
                }),
                seconds: start.elapsed().as_secs_f64(),
            };
        }
        if start.elapsed().as_secs_f64() > limit {
            let _ = child.kill();
            let _ = child.wait();
            return Timed {
                output: None,
                seconds: start.elapsed().as_secs_f64(),
            };
        }
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
}

/// A fresh scratch directory for one test.
pub fn scratch(tag: &str) -> std::path::PathBuf {
    use std::sync::atomic::{AtomicUsize, Ordering};
    static N: AtomicUsize = AtomicUsize::new(0);
    let d = std::env::temp_dir().join(format!(
        "jamcheck-{tag}-{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::Relaxed)
    ));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).expect("scratch dir");
    d
}

/// A scenario file with `text` in a scratch directory.
pub fn scenario_file(tag: &str, text: &str) -> std::path::PathBuf {
    let p = scratch(tag).join("s.toml");
    std::fs::write(&p, text).expect("write scenario");
    p
}

/// The checks every run on hostile input must pass: it ended (no hang), with status 0, 1 or
/// 2 (no signal: no abort, no out-of-memory kill), without a panic, and its error message
/// quotes no long piece of the input.
pub fn assert_clean(args: &[&str], t: &Timed, limit: f64) {
    let Some(o) = &t.output else {
        panic!("hang: jamcheck {args:?} still running after {limit} s");
    };
    let err = stderr(o);
    assert!(
        matches!(o.status.code(), Some(0..=2)),
        "jamcheck {args:?}: status {:?}, stderr {err}",
        o.status
    );
    assert!(
        !err.contains("internal error") && !err.contains("panicked"),
        "jamcheck {args:?}: {err}"
    );
    if o.status.code() == Some(2) {
        assert!(err.starts_with("error: "), "jamcheck {args:?}: {err}");
        assert!(
            err.len() < 1500,
            "jamcheck {args:?}: message of {} bytes",
            err.len()
        );
    }
}
