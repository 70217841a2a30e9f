//! Issue 12 ("no false verdicts, no crashes, no destroyed files"): every defect found by the
//! hostile tester, as a regression test of the real binary.
mod util;
#[allow(unused_imports)]
use util::*;

use std::os::unix::fs::FileTypeExt;

fn code(o: &std::process::Output) -> Option<i32> {
    o.status.code()
}

/// A refused input: status 2, a message naming `what`, no panic, quickly.
fn refused(args: &[&str], what: &[&str]) -> String {
    let t = jamcheck_timed(args, 60.0);
    assert_clean(args, &t, 60.0);
    let o = t.output.expect("finished");
    let err = stderr(&o);
    assert_eq!(code(&o), Some(2), "jamcheck {args:?}: {err}");
    for w in what {
        assert!(err.contains(w), "jamcheck {args:?}: {w:?} not in {err}");
    }
    err
}

fn paper_aware_with(from: &str, to: &str) -> String {
    let text = preset_text("paper-aware");
    assert!(text.contains(from), "{from}");
    text.replace(from, to)
}

// ---- output files -------------------------------------------------------------------------

#[test]
fn trace_to_dev_null_writes_through_and_keeps_the_device() {
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--trace",
        "/dev/null",
    ]);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let m = std::fs::symlink_metadata("/dev/null").unwrap();
    assert!(m.file_type().is_char_device(), "/dev/null was replaced");
}

#[test]
fn trace_to_dev_full_is_an_error_with_the_os_message() {
    let err = refused(
        &[
            "simulate",
            "--preset",
            "paper-aware",
            "--trace",
            "/dev/full",
        ],
        &["/dev/full", "No space left on device"],
    );
    assert!(!err.contains("outside the supported range"), "{err}");
    let m = std::fs::symlink_metadata("/dev/full").unwrap();
    assert!(m.file_type().is_char_device(), "/dev/full was replaced");
}

#[test]
fn trace_through_a_symlink_replaces_the_target_and_keeps_the_link() {
    let d = scratch("link");
    let target = d.join("target.csv");
    std::fs::write(&target, "old").unwrap();
    let link = d.join("link.csv");
    std::os::unix::fs::symlink("target.csv", &link).unwrap();
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--trace",
        link.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    assert!(std::fs::symlink_metadata(&link)
        .unwrap()
        .file_type()
        .is_symlink());
    let text = std::fs::read_to_string(&target).unwrap();
    assert!(
        text.starts_with("record,t,agent,x,u,end\n"),
        "{}",
        &text[..20]
    );
    // A dangling link gets its target created.
    let dangling = d.join("dangling.csv");
    std::os::unix::fs::symlink("new.csv", &dangling).unwrap();
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--trace",
        dangling.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    assert!(d.join("new.csv").is_file());
    assert!(std::fs::symlink_metadata(&dangling)
        .unwrap()
        .file_type()
        .is_symlink());
}

#[test]
fn trace_into_a_fifo_writes_through() {
    let d = scratch("fifo");
    let fifo = d.join("pipe");
    let made = std::process::Command::new("mkfifo").arg(&fifo).status();
    if !matches!(made, Ok(s) if s.success()) {
        eprintln!("no mkfifo: skipped");
        return;
    }
    let f2 = fifo.clone();
    let reader = std::thread::spawn(move || std::fs::read_to_string(f2).unwrap());
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--trace",
        fifo.to_str().unwrap(),
    ]);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let text = reader.join().unwrap();
    assert!(text.starts_with("record,t,agent,x,u,end\n"));
    assert!(std::fs::symlink_metadata(&fifo)
        .unwrap()
        .file_type()
        .is_fifo());
}

#[test]
fn a_directory_is_refused_as_a_trace() {
    let d = scratch("dir");
    refused(
        &[
            "simulate",
            "--preset",
            "paper-aware",
            "--trace",
            d.to_str().unwrap(),
        ],
        &["is a directory"],
    );
}

#[test]
fn a_full_stdout_is_an_error_with_the_os_message() {
    let full = std::fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let o = std::process::Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .arg("bounds")
        .stdout(full)
        .output()
        .unwrap();
    let err = stderr(&o);
    assert_eq!(code(&o), Some(2), "{err}");
    assert!(err.contains("No space left on device"), "{err}");
    assert!(!err.contains("outside the supported range"), "{err}");
    assert_eq!(err.matches("No space left").count(), 1, "{err}");
}

#[test]
fn a_closed_stdout_pipe_ends_quietly() {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args(["bounds", "--json"])
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let o = child.wait_with_output().unwrap();
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    assert_eq!(stderr(&o), "");
}

// ---- sizes ----------------------------------------------------------------------------------

#[test]
fn huge_run_counts_are_refused_with_their_limit() {
    refused(
        &[
            "simulate",
            "--preset",
            "paper-aware",
            "--runs",
            "1000000000000",
        ],
        &["--runs", "1000000000"],
    );
    refused(
        &["check", "--preset", "paper-aware", "--replicates", "10^12"],
        &["replicates"],
    );
    refused(
        &["check", "--preset", "paper-aware", "--replicates", "1e12"],
        &["replicates", "10000000"],
    );
    refused(
        &["reproduce", "table1", "--runs", "1000000000000"],
        &["--runs", "1000000"],
    );
    refused(
        &[
            "check",
            "--preset",
            "paper-aware",
            "--windows",
            "1e9",
            "--successes",
            "1",
        ],
        &["windows", "1000000"],
    );
    // 10⁷ replicates of six agents do not fit in 1 GiB: refused before anything runs.
    refused(
        &["check", "--preset", "paper-aware", "--replicates", "1e7"],
        &["1 GiB", "at most"],
    );
    // 10⁶ agents fit two replicates in 1 GiB, but their report's 2.2·10⁷ rows do not fit in
    // 4 GiB (22 rows of 2 KB per agent: ⌊2³²/(2048·22)⌋ = 95 325 agents at most): refused before
    // anything runs.
    refused(
        &[
            "check",
            "--preset",
            "paper-aware",
            "--graph",
            "ring:1000000",
            "--replicates",
            "2",
        ],
        &["2.200e7 rows", "4 GiB", "at most 95325 agents", "--graph"],
    );
}

/// The report's rows stay quiet up to their limit and fire just past it: 95 325 agents of
/// paper-aware (communication-aware: 22 rows of 2 KB each) is the most allowed, so it passes
/// that check (and is then refused by the replicates' 1 GiB with 10⁴ replicates, a check that
/// comes after it), and 95 326 is refused by the rows; an attempt-independent preset has 3 rows
/// per agent, so 95 326 of its agents pass; with `--until-decided`, half as many.
#[test]
fn rows_below_their_limit_pass() {
    // `check --preset P --graph ring:N --replicates 10000 [extra]`, refused with `expect`.
    let check = |preset: &str, n: u64, extra: &[&str], expect: &[&str]| {
        let graph = format!("ring:{n}");
        let mut args = vec![
            "check",
            "--preset",
            preset,
            "--graph",
            &graph,
            "--replicates",
            "10000",
        ];
        args.extend_from_slice(extra);
        refused(&args, expect);
    };
    let replicates = ["replicates = 10000", "1 GiB"];
    check("paper-aware", 95_325, &[], &replicates);
    check("paper-deterministic", 95_326, &[], &replicates);
    check(
        "paper-aware",
        95_326,
        &[],
        &[
            "rows",
            "4 GiB",
            "scenario paper-aware: 95326 agents, up to 22 rows each",
        ],
    );
    // --until-decided decides a copy of the rows at each look: half as many agents,
    // ⌊2³²/(2·2048·22)⌋ = 47 662.
    let sequential = ["--until-decided"];
    check("paper-aware", 47_662, &sequential, &replicates);
    check(
        "paper-aware",
        47_663,
        &sequential,
        &["rows", "--until-decided", "at most 47662 agents"],
    );
}

#[test]
fn huge_agent_numbers_are_refused_cheaply() {
    for (agent, what) in [
        ("1000000000000000000", "at most 1000000 agents"),
        ("100000000", "at most 1000000 agents"),
        ("100000", "agent 7 appears in no edge"),
    ] {
        let text = paper_aware_with("[1,4]]", &format!("[1,4],[6,{agent}]]"));
        let p = scenario_file("agents", &text);
        let t = std::time::Instant::now();
        refused(
            &["simulate", "--scenario", p.to_str().unwrap()],
            &["graph.edges", what],
        );
        assert!(t.elapsed().as_secs_f64() < 10.0);
    }
}

#[test]
fn long_traces_and_window_records_are_refused_with_their_limit() {
    refused(
        &[
            "simulate",
            "--preset",
            "paper-aware",
            "--horizon",
            "1e4",
            "--trace",
            "/dev/null",
        ],
        &["--trace", "5e6", "--horizon"],
    );
    // Without an attack γ = 1: one window per attempt, 6·10⁷ of them.
    let text = paper_aware_with(
        "kind = \"aware\"\nkappa = \"0.2\"\nrho = \"0.8\"",
        "kind = \"none\"",
    );
    let p = scenario_file("windows", &text);
    refused(
        &[
            "simulate",
            "--scenario",
            p.to_str().unwrap(),
            "--horizon",
            "1e4",
            "--windows",
        ],
        &["--windows", "2e7"],
    );
}

// ---- hangs ----------------------------------------------------------------------------------

#[test]
fn a_random_attack_of_frequency_1e12_is_refused() {
    let text =
        preset_text("paper-deterministic").replace("frequency = \"1587\"", "frequency = \"1e12\"");
    let p = scenario_file("freq", &text);
    refused(
        &["simulate", "--scenario", p.to_str().unwrap()],
        &["attack.frequency", "10000000"],
    );
}

#[test]
fn a_horizon_for_a_million_successes_is_refused_quickly() {
    refused(
        &["bounds", "--confidence", "0.5", "--successes", "1000000"],
        &["successes", "10000"],
    );
    refused(
        &["bounds", "--confidence", &format!("0.{}", "9".repeat(300))],
        &["confidence", "1 − 10^-100"],
    );
}

// ---- masked panics ------------------------------------------------------------------------

#[test]
fn a_tiny_alpha_is_refused_up_front() {
    refused(
        &["check", "--preset", "paper-aware", "--alpha", "1e-300"],
        &["alpha", "1e-15"],
    );
    refused(
        &["check", "--preset", "paper-aware", "--alpha", "NaN"],
        &["alpha"],
    );
}

#[test]
fn seeds_near_the_end_of_u64_do_not_overflow() {
    let max = u64::MAX.to_string();
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--seed",
        &max,
        "--runs",
        "2",
    ]);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let d = scratch("seed");
    let o = jamcheck(&[
        "reproduce",
        "table1",
        "--runs",
        "2",
        "--seed",
        &max,
        "--out",
        d.to_str().unwrap(),
    ]);
    assert!(matches!(code(&o), Some(0 | 1)), "{}", stderr(&o));
}

// ---- the ignored key ----------------------------------------------------------------------

#[test]
fn self_triggered_refuses_a_hold() {
    let text = paper_aware_with(
        "kind = \"randomized\"\ndelta = \"0.001\"\nhold_divisor = \"1.01\"",
        "kind = \"self-triggered\"\nretry = \"0.001\"\nhold = \"0.0005\"",
    );
    let p = scenario_file("st", &text);
    refused(
        &["simulate", "--scenario", p.to_str().unwrap()],
        &["protocol.hold", "self-triggered"],
    );
}

// ---- degenerate numbers ---------------------------------------------------------------------

#[test]
fn tiny_bounds_print_their_magnitude_not_zero() {
    let o = jamcheck(&["bounds"]);
    let out = stdout(&o);
    let line = out.lines().find(|l| l.contains("Lemma 2")).unwrap();
    assert!(line.contains("e-3704"), "{line}");
    assert!(line.contains("3704 digits"), "{line}");
    assert!(!out.contains("0.000e0"), "{out}");
}

#[test]
fn one_run_has_no_standard_error() {
    let d = scratch("one-run");
    let o = jamcheck(&[
        "reproduce",
        "table1",
        "--runs",
        "1",
        "--out",
        d.to_str().unwrap(),
    ]);
    let out = stdout(&o);
    assert!(out.contains("n/a (one run)"), "{out}");
    assert!(!out.contains("e307"), "{out}");
}

#[test]
fn states_beyond_f64_are_refused_at_input() {
    for x in ["\"1e300\"", "1e300", "\"1e400\"", "\"-1e101\""] {
        let text = paper_aware_with("x = [\"0.9\"", &format!("x = [{x}"));
        let p = scenario_file("big-x", &text);
        refused(
            &["simulate", "--scenario", p.to_str().unwrap()],
            &["initial.x"],
        );
    }
    let text = paper_aware_with("epsilon = \"0.02\"", "epsilon = \"1e-400\"");
    let p = scenario_file("tiny-eps", &text);
    refused(
        &["simulate", "--scenario", p.to_str().unwrap()],
        &["protocol.epsilon", "1e-300"],
    );
}

// ---- messages -------------------------------------------------------------------------------

#[test]
fn long_inputs_are_quoted_short() {
    let long = "1".repeat(100_000);
    let err = refused(
        &["bounds", "--kappa", &long],
        &["kappa", "100000 characters"],
    );
    assert!(err.len() < 400, "{} bytes", err.len());
    let text = paper_aware_with("epsilon = \"0.02\"", &format!("epsilon = \"{long}x\""));
    let p = scenario_file("long", &text);
    let err = refused(
        &["simulate", "--scenario", p.to_str().unwrap()],
        &["epsilon"],
    );
    assert!(err.len() < 400, "{} bytes", err.len());
}

#[test]
fn typos_get_a_did_you_mean() {
    let p = scenario_file("typo", &paper_aware_with("[run]", "[runn]"));
    refused(
        &["simulate", "--scenario", p.to_str().unwrap()],
        &["run: missing key", "did you mean run?"],
    );
    let p = scenario_file("typo2", &paper_aware_with("epsilon =", "epsilom ="));
    refused(
        &["simulate", "--scenario", p.to_str().unwrap()],
        &["protocol.epsilon", "did you mean"],
    );
    let p = scenario_file(
        "typo3",
        &paper_aware_with("seed = 1", "seed = 1\nhorizn = 3"),
    );
    refused(
        &["simulate", "--scenario", p.to_str().unwrap()],
        &["run.horizn: unknown key; did you mean run.horizon?"],
    );
}

#[test]
fn a_negative_seed_says_it_must_be_at_least_zero() {
    let p = scenario_file("seed", &paper_aware_with("seed = 1", "seed = -1"));
    refused(
        &["simulate", "--scenario", p.to_str().unwrap()],
        &["run.seed", "must be ≥ 0", "-1"],
    );
}

#[test]
fn limits_are_stated_where_they_are_enforced() {
    refused(
        &["bounds", "--windows", "1e31", "--successes", "1e30"],
        &["successes", "1000000"],
    );
}

#[test]
fn an_edge_beyond_initial_x_is_blamed_on_the_edge() {
    let p = scenario_file("edge", &paper_aware_with("[1,4]]", "[1,4],[1,7]]"));
    let err = refused(
        &["simulate", "--scenario", p.to_str().unwrap()],
        &["graph.edges[8]", "[1, 7]", "agent 7"],
    );
    assert!(!err.starts_with("error: initial.x"), "{err}");
}

#[test]
fn simulate_windows_prints_its_summary_in_text_mode() {
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--windows",
        "--runs",
        "2",
    ]);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("φ̂ = 1 windows: agent 1 (γ = "), "{out}");
    assert!(out.contains("φ̂ over all runs"), "{out}");
}

#[test]
fn labels_stay_short_for_huge_arguments() {
    for args in [
        &["bounds", "--windows", "1e3000", "--successes", "2"][..],
        &["bounds", "--confidence", "1e-4000"][..],
    ] {
        let o = jamcheck(args);
        assert_eq!(code(&o), Some(0), "{}", stderr(&o));
        // The table rows (the notes are prose).
        let widest = stdout(&o)
            .lines()
            .filter(|l| !l.starts_with("note:"))
            .map(|l| l.chars().count())
            .max()
            .unwrap();
        assert!(widest < 200, "{args:?}: a line of {widest} characters");
    }
}

#[test]
fn simulate_json_streams_the_same_document() {
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--seed",
        "1",
        "--runs",
        "3",
        "--json",
    ]);
    assert_eq!(code(&o), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(v["runs"].as_array().unwrap().len(), 3);
    assert_eq!(v["runs"][2]["seed"], 3);
    // The streamed document holds what single runs give.
    for k in 0..3u64 {
        let seed = (k + 1).to_string();
        let one = jamcheck(&[
            "simulate",
            "--preset",
            "paper-aware",
            "--seed",
            &seed,
            "--json",
        ]);
        let w: serde_json::Value = serde_json::from_slice(&one.stdout).unwrap();
        assert_eq!(v["runs"][k as usize], w["runs"][0]);
        assert_eq!(v["scenario"], w["scenario"]);
    }
}

#[test]
fn absurd_thread_counts_are_refused() {
    refused(
        &["check", "--preset", "paper-aware", "--threads", "100000"],
        &["threads", "1024"],
    );
}

#[test]
fn long_command_line_values_are_quoted_short() {
    let seed = "9".repeat(500);
    let err = refused(
        &["simulate", "--preset", "paper-aware", "--seed", &seed],
        &["--seed", "500 characters"],
    );
    assert!(err.len() < 400, "{err}");
}

#[test]
fn plain_runs_past_the_attempt_limit_are_refused() {
    refused(
        &["simulate", "--preset", "paper-aware", "--horizon", "1e12"],
        &["attempts", "1e10"],
    );
}
