//! Scenario files: errors that name the key and the hypothesis, Assumption 1 decided exactly.
use approx::assert_abs_diff_eq;
mod util;
#[allow(unused_imports)]
use util::*;

use jamcheck::protocol::ProtocolKind;
use jamcheck::scenario::run_f64;
use jamcheck::scenario::Scenario;
use jamcheck::sim::{Claim, RunOptions};
use num_rational::BigRational;

#[test]
fn schedule_breaking_assumption1_is_refused() {
    // κ = 0.2, ρ = 0.8: [0, 0.5] and [1, 1.5] leave b = 0.1 and refill to κ; [2, 3.1] lasts
    // longer than κ/(1 − ρ) = 1 and ends with b = 0.2 − 0.2 · 1.1 = −1/50.
    let dir = std::env::temp_dir().join(format!("jamcheck-sched-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("attack.csv"), "a,tau\n0,0.5\n1,0.5\n2,1.1\n").unwrap();
    let text = preset_text("paper-deterministic").replace(
        "kind = \"random\"\nkappa = \"0.2\"\nrho = \"0.8\"\n# mean number of attack intervals per unit time: 7935 / 5\nfrequency = \"1587\"\nduty = \"0.8\"",
        "kind = \"schedule\"\nkappa = \"0.2\"\nrho = \"0.8\"\nfile = \"attack.csv\"",
    ).replace("horizon = \"30\"", "horizon = \"4\"");
    let path = dir.join("s.toml");
    std::fs::write(&path, &text).unwrap();
    let e = Scenario::from_file(&path, false).unwrap_err().to_string();
    assert!(e.contains("interval 3 [a, a + tau] = [2, 31/10]"), "{e}");
    assert!(e.contains("b = -1/50 < 0"), "{e}");
    // Allowed: the assumption1 monitor reports it at the end of that interval.
    let s = Scenario::from_file(&path, true).unwrap();
    let o = run_f64(&s, 1, &RunOptions::default());
    let v: Vec<_> = o
        .record
        .violations()
        .iter()
        .filter(|v| v.claim == Claim::Assumption1)
        .collect();
    assert_eq!(v.len(), 1);
    assert_abs_diff_eq!(v[0].time, 3.1, epsilon = 1e-12);
    // Inline intervals behave the same.
    let inline = text.replace(
        "file = \"attack.csv\"",
        "intervals = [[0, 0.5], [1, 0.5], [2, 1.1]]",
    );
    let e = Scenario::parse(&inline, None, false)
        .unwrap_err()
        .to_string();
    assert!(e.contains("interval 3"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn scenario_errors_name_the_problem() {
    let t = preset_text("paper-aware");
    let e = Scenario::parse(&t.replace("[[1,2],", "[[1,2],[7,8],"), None, false).unwrap_err();
    assert!(e.to_string().contains("graph.edges"), "{e}");
    let e = Scenario::parse(
        &t.replace(
            "delta = \"0.001\"",
            "delta = [\"0.001\", \"0.001\", \"0.001\", \"0.001\", \"0.001\", \"0.002\"]",
        ),
        None,
        false,
    )
    .unwrap_err();
    assert!(e.to_string().contains("common slot length"), "{e}");
    let e = Scenario::parse(&t.replace("rho = \"0.8\"", "rho = \"1\""), None, false).unwrap_err();
    assert!(e.to_string().contains("rho = 1 is outside (0, 1)"), "{e}");
    let e =
        Scenario::parse(&t.replace("kappa = \"0.2\"", "kappa = \"-1\""), None, true).unwrap_err();
    assert!(e.to_string().contains("kappa = -1 is negative"), "{e}");
    let e = Scenario::parse(&t.replace("x = [", "x = [1, "), None, false).unwrap_err();
    assert!(
        e.to_string().starts_with("initial.x: expected 6 values"),
        "{e}"
    );
}

#[test]
fn with_graph_lays_the_lists_over_the_new_agents_cyclically_and_rechecks_the_holds() {
    use jamcheck::graph::Graph;
    let s = Scenario::preset("paper-deterministic", false).unwrap();
    let n0 = s.n();
    let big = s.with_graph(Graph::ring(20)).unwrap();
    assert_eq!(big.n(), 20);
    assert_eq!(big.edges().len(), 20);
    for i in 0..20 {
        assert_eq!(big.x0()[i], s.x0()[i % n0], "x0[{i}]");
        assert_eq!(big.deltas()[i], s.deltas()[i % n0], "delta[{i}]");
        assert_eq!(big.holds()[i], s.holds()[i % n0], "hold[{i}]");
    }
    // Stored once, not once per agent.
    for list in [big.x0(), big.deltas(), big.holds()] {
        assert_eq!((list.len(), list.values().len()), (20, n0));
    }
    // Laid over a ring of 7 again: agent i of the ring of 20, agent i mod 6 of the file.
    let again = big.with_graph(Graph::ring(7)).unwrap();
    for i in 0..7 {
        assert_eq!(again.x0()[i], s.x0()[i % n0], "x0[{i}]");
        assert_eq!(again.holds()[i], s.holds()[i % n0], "hold[{i}]");
    }
    let small = s.with_graph(Graph::ring(4)).unwrap();
    assert_eq!(small.x0().to_vec(), s.x0().to_vec()[..4]);
    // Tⁱ < ε/(2dⁱ) is checked with the new degrees: d = 10 breaks it for this preset's holds.
    let e = s
        .with_graph(Graph::regular(100, 10, 1).unwrap())
        .unwrap_err();
    assert!(
        e.to_string().contains("protocol.hold") && e.to_string().contains("d = 10"),
        "{e}"
    );
    // The self-triggered protocol's Tⁱ = ε/(4dⁱ) follow the new degrees.
    let st = s
        .with_protocol(ProtocolKind::SelfTriggered, s.deltas().to_vec())
        .unwrap()
        .with_graph(Graph::grid(3, 3))
        .unwrap();
    assert_eq!(
        st.holds()[4],
        st.epsilon() / BigRational::from_integer(16.into()),
        "the centre of a 3x3 grid has degree 4"
    );
}

#[test]
fn repeated_list_values_are_checked_once_but_a_failing_agent_is_still_named() {
    use jamcheck::graph::Graph;
    // A ring of 24 agents with the preset's six holds repeated four times; agent 18 (hold
    // T[18] = T[6] = 0.0017/1.01 ≈ 0.001683) gets degree 8 from six chords, so that
    // T < ε/(2d) = 0.02/16 = 0.00125 fails for it alone, after agents 6 and 12 (same T and Δ,
    // degree 3: 0.02/6 ≈ 0.0033) passed.
    let s = Scenario::preset("paper-deterministic", false).unwrap();
    let mut edges: Vec<(usize, usize)> = (1..=24).map(|i| (i, i % 24 + 1)).collect();
    for j in [3, 6, 9, 12, 15, 21] {
        edges.push((18, j));
    }
    let g = Graph::from_edges(&edges).unwrap();
    assert_eq!(g.degree(17), 8);
    let e = s.with_graph(g).unwrap_err().to_string();
    assert!(
        e.contains("protocol.hold") && e.contains("T[18]") && e.contains("d = 8"),
        "{e}"
    );
}
