//! `jamcheck simulate` driven through the real binary.
mod util;
use std::path::PathBuf;
use util::{jamcheck, stderr, stdout};

fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jamcheck-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

const SMALL: &str = r#"
[graph]
edges = [[1,2],[2,3],[3,1]]
[initial]
x = [0.5, -0.2, 0.1]
[protocol]
delta = "0.01"
hold_divisor = "1.01"
epsilon = "0.05"
[attack]
kind = "periodic"
rho = "0.5"
sigma = "1000"
kappa = "0.1"
[run]
horizon = "20"
seed = 5
"#;

#[test]
fn preset_json_has_the_documented_shape() {
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "paper-deterministic",
        "--runs",
        "2",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["scenario"]["name"], "paper-deterministic");
    assert_eq!(v["scenario"]["outside_hypotheses"], false);
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    assert_eq!(runs[0]["seed"], 1);
    assert_eq!(runs[1]["seed"], 2);
    for r in runs {
        assert!(r["t_consensus"].as_f64().unwrap() > 0.0);
        assert!(r["t_settle"].as_f64().unwrap() >= r["t_consensus"].as_f64().unwrap());
        assert_eq!(r["attempts"].as_array().unwrap().len(), 6);
        assert_eq!(r["successes"].as_array().unwrap().len(), 6);
        assert_eq!(r["violations"].as_array().unwrap().len(), 0);
        assert_eq!(r["outside_hypotheses"], false);
    }
}

#[test]
fn seed_option_reproduces_runs() {
    let a = jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--seed",
        "9",
        "--horizon",
        "1",
        "--json",
    ]);
    let b = jamcheck(&[
        "simulate",
        "--preset",
        "paper-aware",
        "--seed",
        "9",
        "--horizon",
        "1",
        "--json",
    ]);
    assert_eq!(a.status.code(), Some(0), "{}", stderr(&a));
    assert_eq!(stdout(&a), stdout(&b));
    let v: serde_json::Value = serde_json::from_str(&stdout(&a)).unwrap();
    assert_eq!(v["runs"][0]["seed"], 9);
    assert!(v["runs"][0]["t_consensus"].is_null());
}

#[test]
fn human_summary_and_trace_csv() {
    let dir = temp_dir("trace");
    let scen = dir.join("small.toml");
    std::fs::write(&scen, SMALL).unwrap();
    let trace = dir.join("out.csv");
    let o = jamcheck(&[
        "simulate",
        "--scenario",
        scen.to_str().unwrap(),
        "--trace",
        trace.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let out = stdout(&o);
    assert!(out.contains("seed 5: t_C = "), "{out}");
    assert!(out.contains("total: 1 runs"), "{out}");
    let csv = std::fs::read_to_string(&trace).unwrap();
    let mut lines = csv.lines();
    assert_eq!(lines.next(), Some("record,t,agent,x,u,end"));
    assert!(csv.lines().any(|l| l.starts_with("state,0,1,0.5,0,")));
    assert!(csv.lines().any(|l| l.starts_with("attack,")));
    // No temporary file is left behind.
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp-"))
        .collect();
    assert!(leftovers.is_empty());
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn bad_keys_exit_2_naming_the_key() {
    let dir = temp_dir("badkey");
    let scen = dir.join("bad.toml");
    std::fs::write(
        &scen,
        SMALL.replace("epsilon = \"0.05\"", "epsilon = \"0.05\"\nepsilom = 1"),
    )
    .unwrap();
    let o = jamcheck(&["simulate", "--scenario", scen.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("protocol.epsilom: unknown key"),
        "{}",
        stderr(&o)
    );
    std::fs::write(&scen, SMALL.replace("delta = \"0.01\"", "delta = \"abc\"")).unwrap();
    let o = jamcheck(&["simulate", "--scenario", scen.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("protocol.delta: delta = \"abc\" cannot be read"),
        "{}",
        stderr(&o)
    );
    let o = jamcheck(&["simulate", "--preset", "no-such-preset"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("unknown preset"), "{}", stderr(&o));
    let o = jamcheck(&[
        "simulate",
        "--scenario",
        dir.join("missing.toml").to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn outside_hypotheses_refused_then_marked_with_violations() {
    let dir = temp_dir("outside");
    let scen = dir.join("lemma1.toml");
    // Tⁱ = 1.5 Δⁱ.
    std::fs::write(
        &scen,
        SMALL.replace("hold_divisor = \"1.01\"", "hold = \"0.015\""),
    )
    .unwrap();
    let o = jamcheck(&["simulate", "--scenario", scen.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(
        e.contains("T[1] = 3/200 must satisfy 0 < T < min(ε/(2d), Δ)"),
        "{e}"
    );
    assert!(e.contains("--allow-outside-hypotheses"), "{e}");
    let o = jamcheck(&[
        "simulate",
        "--scenario",
        scen.to_str().unwrap(),
        "--allow-outside-hypotheses",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(v["scenario"]["outside_hypotheses"], true);
    assert_eq!(v["runs"][0]["outside_hypotheses"], true);
    let viol = v["runs"][0]["violations"].as_array().unwrap();
    assert!(viol.iter().any(|x| x["claim"] == "lemma1"), "{viol:?}");
    let first = &viol[0];
    assert!(first["time"].as_f64().is_some());
    assert!(first["agent"].as_u64().unwrap() >= 1);
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn schedule_breaking_assumption1_exits_2_then_reports_assumption1() {
    let dir = temp_dir("sched");
    let scen = dir.join("s.toml");
    let text = SMALL.replace(
        "kind = \"periodic\"\nrho = \"0.5\"\nsigma = \"1000\"\nkappa = \"0.1\"",
        "kind = \"schedule\"\nrho = \"0.5\"\nkappa = \"0.1\"\nintervals = [[1, 0.1], [2, 0.3]]",
    );
    std::fs::write(&scen, text).unwrap();
    let o = jamcheck(&["simulate", "--scenario", scen.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("interval 2 [a, a + tau] = [2, 23/10]"),
        "{}",
        stderr(&o)
    );
    let o = jamcheck(&[
        "simulate",
        "--scenario",
        scen.to_str().unwrap(),
        "--allow-outside-hypotheses",
        "--json",
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let viol = v["runs"][0]["violations"].as_array().unwrap();
    assert!(viol.iter().any(|x| x["claim"] == "assumption1"), "{viol:?}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Regression (issue "No false verdicts" #1): every run says which arithmetic produced it, and
/// a scenario whose time scales f64 cannot resolve (σ = 10¹⁵ periodic attack on `nonvacuous`)
/// is simulated exactly without being asked, reaching consensus as the exact engine does.
#[test]
fn simulate_names_its_arithmetic_and_goes_exact_where_f64_cannot_resolve() {
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "nonvacuous",
        "--seed",
        "1",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(j["runs"][0]["arithmetic"], "f64");
    let text = std::fs::read_to_string(
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("presets/nonvacuous.toml"),
    )
    .unwrap()
    .replace("sigma = \"5\"", "sigma = \"1000000000000000\"");
    let dir = std::env::temp_dir().join(format!("jamcheck-sigma-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("s15.toml");
    std::fs::write(&path, text).unwrap();
    let o = jamcheck(&[
        "simulate",
        "--scenario",
        path.to_str().unwrap(),
        "--seed",
        "1",
        "--horizon",
        "20",
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("running in exact arithmetic"),
        "{}",
        stderr(&o)
    );
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert_eq!(j["runs"][0]["arithmetic"], "exact");
    assert!(
        j["runs"][0]["t_consensus"].is_number(),
        "the exact run reaches D_ε"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn graph_shorthand_overrides_the_scenario_graph() {
    for (spec, n, edges) in [("ring:12", 12, 12), ("grid:3x5", 15, 3 * 4 + 5 * 2)] {
        let o = jamcheck(&[
            "simulate",
            "--preset",
            "paper-deterministic",
            "--graph",
            spec,
            "--horizon",
            "0.05",
            "--json",
        ]);
        assert_eq!(o.status.code(), Some(0), "{spec}: {}", stderr(&o));
        let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
        assert_eq!(v["scenario"]["n"], n, "{spec}");
        assert_eq!(v["scenario"]["edges"].as_array().unwrap().len(), edges);
        assert_eq!(v["runs"][0]["attempts"].as_array().unwrap().len(), n);
    }
    let o = jamcheck(&[
        "simulate",
        "--preset",
        "nonvacuous",
        "--graph",
        "regular:30,3,4",
        "--horizon",
        "3",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(stdout(&o).contains("n = 30"), "{}", stdout(&o));
}

#[test]
fn bad_graph_shorthand_is_refused_with_exit_2_naming_the_flag() {
    for (spec, says) in [
        ("torus:5", "expected ring:N, grid:RxC or regular:N,D,SEED"),
        ("ring:2", "at least 3 agents"),
        ("grid:2000x1000", "between 2 and 1000000 agents"),
        ("regular:7,3,1", "is odd"),
        ("regular:10,10,1", "1 ≤ D < N"),
        ("regular:1000,10,1", "protocol.hold"),
    ] {
        for cmd in ["simulate", "check"] {
            let mut args = vec![cmd, "--preset", "paper-deterministic", "--graph", spec];
            if cmd == "check" {
                args.extend(["--replicates", "1"]);
            }
            let o = jamcheck(&args);
            assert_eq!(o.status.code(), Some(2), "{cmd} {spec}: {}", stderr(&o));
            let err = stderr(&o);
            assert!(
                err.starts_with(&format!("error: --graph \"{spec}\"")) && err.contains(says),
                "{cmd} {spec}: {err}"
            );
        }
    }
}
