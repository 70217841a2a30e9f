//! `jamcheck reproduce`: the shape of Table 1 on a reduced run, the figures' key numbers, and
//! SVGs that parse as XML and contain the series they claim.
use jamcheck::attack::first_budget_violation;
use jamcheck::protocol::ProtocolKind;
use jamcheck::reproduce::{self, baseline, fig5, fig6, table1, Experiment, NoProgress, Options};
use jamcheck::scenario::run_f64;
use jamcheck::scenario::Scenario;
use jamcheck::sim::{Claim, RunOptions};
use num_rational::BigRational;
use std::process::Command;

const SEED: u64 = 1;
const RUNS: u64 = 8;

fn reduced_table() -> table1::Table {
    table1::simulate(&table1::rhos(), &table1::sigmas(), RUNS, SEED, &NoProgress).unwrap()
}

fn means(t: &table1::Table) -> Vec<Vec<f64>> {
    t.cells
        .iter()
        .map(|r| r.iter().map(|c| c.summary().unwrap().mean).collect())
        .collect()
}

/// The paper's reading of Table 1, on 8 runs per cell with seed 1.
///
/// False-alarm reasoning: the test is deterministic (fixed seed), so a failure means a change of
/// behaviour or of the random streams. Under a change of streams alone, a failure needs an
/// estimate many standard errors away from the 50-run values: the rises in ρ are ≥ 100 standard
/// errors wide at 50 runs (≥ 40 at 8) and we ask for 6 (a normal tail of 10⁻⁹); the ratios have
/// relative standard errors below 1 % at 8 runs while the thresholds sit 10–20 % above the
/// 50-run values (1.15 → 1.3, 1.12 → 1.25, 1.006 → 1.05).
#[test]
fn table1_shape_rises_in_rho_flat_in_sigma_and_one_minus_rho_scaling() {
    let t = reduced_table();
    assert!(t.cells.iter().flatten().count() > 0);
    assert!(t
        .cells
        .iter()
        .flatten()
        .all(|c| c.reached().len() == RUNS as usize));
    for row in table1::rises(&t) {
        for (d, z) in row {
            assert!(d > 0.0 && z > 6.0, "m_C must rise with ρ: diff {d}, z {z}");
        }
    }
    let rho = [0.2, 0.5, 0.8];
    let s = table1::shape(&rho, &means(&t));
    for r in &s.sigma_ratio {
        assert!(*r < 1.3, "m_C nearly flat in σ: max/min {r}");
    }
    for r in &s.scaled_ratio {
        assert!(*r < 1.25, "(1 − ρ)·m_C nearly constant: max/min {r}");
    }
    assert!(s.scaled_ratio[0] < 1.05, "at σ = 10: {}", s.scaled_ratio[0]);
}

#[test]
fn table1_does_not_depend_on_the_number_of_threads() {
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
        .install(|| {
            table1::simulate(
                &table1::rhos()[..1],
                &table1::sigmas()[..2],
                4,
                SEED,
                &NoProgress,
            )
            .unwrap()
        });
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap()
        .install(|| {
            table1::simulate(
                &table1::rhos()[..1],
                &table1::sigmas()[..2],
                4,
                SEED,
                &NoProgress,
            )
            .unwrap()
        });
    for (a, b) in one.cells.iter().flatten().zip(two.cells.iter().flatten()) {
        assert_eq!(a.times, b.times);
    }
}

fn svg_of<'a>(out: &'a reproduce::Output, name: &str) -> &'a str {
    &out.files.iter().find(|(n, _)| n == name).unwrap().1
}

fn texts(doc: &roxmltree::Document<'_>) -> Vec<String> {
    doc.descendants()
        .filter(|n| n.has_tag_name("text"))
        .map(|n| n.text().unwrap_or("").trim().to_string())
        .collect()
}

fn polylines(doc: &roxmltree::Document<'_>) -> usize {
    doc.descendants()
        .filter(|n| n.has_tag_name("polyline"))
        .count()
}

#[test]
fn table1_chart_is_xml_with_nine_bars_and_the_papers_markers() {
    let out = table1::report(&reduced_table()).unwrap();
    let svg = svg_of(&out, "table1.svg");
    let doc = roxmltree::Document::parse(svg).expect("table1.svg is XML");
    let t = texts(&doc);
    for label in ["ρ = 0.2", "ρ = 0.5", "ρ = 0.8", "σ = 10⁵ (ours)"] {
        assert!(t.iter().any(|x| x == label), "missing {label}: {t:?}");
    }
    assert!(t.iter().any(|x| x.starts_with("paper's m_C")));
    let bars = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect") && n.attribute("opacity") == Some("0.75"))
        .count();
    assert!(bars >= 9, "{bars} bars");
    assert!(
        out.text.contains("1.143"),
        "the paper's value is printed beside ours"
    );
    let csv = svg_of(&out, "table1.csv");
    assert_eq!(csv.lines().count(), 1 + 9 * RUNS as usize);
}

#[test]
fn fig5_same_attempt_times_trajectories_per_agent_and_switch_counts() {
    let out = fig5::run(&Options::default()).unwrap();
    assert_eq!(out.summary["same_attempt_times"], true);
    let cases = out.summary["cases"].as_array().unwrap();
    let low = cases[0]["attack_intervals_in_0_5"].as_u64().unwrap();
    let high = cases[1]["attack_intervals_in_0_5"].as_u64().unwrap();
    assert!(low < 30 && high > 5000, "low {low}, high {high}");
    for c in cases {
        let tc = c["t_C"].as_f64().unwrap();
        assert!((2.0..8.0).contains(&tc), "t_C {tc}");
    }
    let doc = roxmltree::Document::parse(svg_of(&out, "fig5.svg")).expect("fig5.svg is XML");
    // Two panels, one polyline per agent each (the dashed t_C rules are polylines too).
    assert!(polylines(&doc) >= 12, "{} polylines", polylines(&doc));
    let t = texts(&doc);
    for i in 1..=6 {
        let label = format!("agent {i}");
        assert_eq!(t.iter().filter(|x| **x == label).count(), 2, "{label}");
    }
    assert!(t.iter().any(|x| x.starts_with("t_C = ")));
    assert!(t.iter().any(|x| x.starts_with("jammed")));
    // The high-frequency jamming is drawn as a density, not as ~8000 rectangles.
    let rects = doc.descendants().filter(|n| n.has_tag_name("rect")).count();
    assert!(rects < 2000, "{rects} rectangles");
}

#[test]
fn fig6_every_attempt_blocked_until_the_budget_runs_out() {
    let out = fig6::run(&Options::default()).unwrap();
    let first = out.summary["first_success"].as_f64().unwrap();
    let tc = out.summary["t_C"].as_f64().unwrap();
    assert!((2.5..4.5).contains(&first), "first success {first}");
    assert!(tc > first && tc < 20.0, "t_C {tc}");
    assert!(
        out.summary["blocked_before_first_success"]
            .as_u64()
            .unwrap()
            > 10_000
    );
    let doc = roxmltree::Document::parse(svg_of(&out, "fig6.svg")).expect("fig6.svg is XML");
    let t = texts(&doc);
    assert!(t.iter().any(|x| x == "successful attempt"));
    assert!(t.iter().any(|x| x.starts_with("Zoom on")));
}

#[test]
fn fig7_and_hold_run_with_few_seeds() {
    let opts = Options {
        runs: 2,
        ..Options::default()
    };
    let out = reproduce::run(Experiment::Fig7, &opts).unwrap();
    let doc = roxmltree::Document::parse(svg_of(&out, "fig7.svg")).expect("fig7.svg is XML");
    let t = texts(&doc);
    for k in ["κ = 0.1", "κ = 0.2", "κ = 0.4", "κ = 0.8"] {
        assert!(t.iter().any(|x| x == k), "{k}");
    }
    // t_C rises with ρ for every κ, and with κ at ρ = 0.8.
    let pts = out.summary["points"].as_array().unwrap();
    let m = |k: f64, r: f64| {
        pts.iter()
            .find(|p| p["kappa"] == k && (p["rho"].as_f64().unwrap() - r).abs() < 1e-9)
            .unwrap()["mean_t_C"]
            .as_f64()
            .unwrap()
    };
    for k in [0.1, 0.2, 0.4, 0.8] {
        assert!(m(k, 0.2) < m(k, 0.5) && m(k, 0.5) < m(k, 0.8));
    }
    assert!(m(0.1, 0.8) < m(0.8, 0.8));
    let hold = reproduce::run(Experiment::Hold, &opts).unwrap();
    let cases = hold.summary["cases"].as_array().unwrap();
    assert!(cases[1]["t_C"].as_f64().unwrap() > 1.4 * cases[0]["t_C"].as_f64().unwrap());
    let doc = roxmltree::Document::parse(svg_of(&hold, "hold.svg")).expect("hold.svg is XML");
    assert!(polylines(&doc) >= 12);
    assert!(texts(&doc).iter().any(|x| x.starts_with("Tⁱ = Δⁱ/2.1")));
}

#[test]
fn self_triggered_scenarios_need_retry_and_pinpoint_needs_a_width() {
    let base = |proto: &str, attack: &str| {
        format!(
            "[graph]\nedges = [[1,2]]\n[initial]\nx = [0, 1]\n[protocol]\n{proto}\nepsilon = \"0.1\"\n\
             [attack]\n{attack}\n[run]\nhorizon = \"5\"\n"
        )
    };
    let e = Scenario::parse(
        &base("kind = \"self-triggered\"", "kind = \"none\""),
        None,
        false,
    )
    .unwrap_err();
    assert!(e.to_string().contains("protocol.retry: missing key"), "{e}");
    let e = Scenario::parse(
        &base(
            "kind = \"self-triggered\"\nretry = \"0.1\"",
            "kind = \"pinpoint\"\nkappa = \"0.1\"\nrho = \"0.1\"",
        ),
        None,
        false,
    )
    .unwrap_err();
    assert!(e.to_string().contains("attack.width: missing key"), "{e}");
    let e =
        Scenario::parse(&base("kind = \"gossip\"", "kind = \"none\""), None, false).unwrap_err();
    assert!(e.to_string().contains("self-triggered"), "{e}");
    // Two agents 1 apart with ε = 0.1 and no attack: the self-triggered protocol settles.
    let s = Scenario::parse(
        &base(
            "kind = \"self-triggered\"\nretry = \"0.1\"",
            "kind = \"none\"",
        ),
        None,
        false,
    )
    .unwrap();
    let o = run_f64(&s, 0, &RunOptions::default());
    assert!(
        o.t_consensus.is_some_and(|t| t < 1.0),
        "{:?}",
        o.t_consensus
    );
    assert_eq!(o.successes.len(), s.n());
    assert!(o.successes.iter().all(|&k| k >= 1));
}

#[test]
fn write_atomic_leaves_only_the_target() {
    let dir = std::env::temp_dir().join(format!("jamcheck-atomic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("a.json");
    jamcheck::output::write_atomic(&p, b"{}").unwrap();
    jamcheck::output::write_atomic(&p, b"{\"x\": 1}").unwrap();
    assert_eq!(std::fs::read_to_string(&p).unwrap(), "{\"x\": 1}");
    let names: Vec<_> = std::fs::read_dir(&dir).unwrap().collect();
    assert_eq!(names.len(), 1);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn cli_writes_json_csv_and_prints_one_json_object() {
    let dir = std::env::temp_dir().join(format!("jamcheck-repro-cli-{}", std::process::id()));
    let out = Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args(["reproduce", "hold", "--runs", "1", "--json", "--out"])
        .arg(&dir)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert!(v["hold"]["cases"].is_array());
    assert!(dir.join("hold.json").exists() && dir.join("hold.csv").exists());
    std::fs::remove_dir_all(&dir).unwrap();
    let bad = Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args(["reproduce", "table9"])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("unknown experiment"));
}

/// `reproduce --help` names every experiment `all` runs (the list is written by hand in the
/// argument's doc comment, so it could fall behind `Experiment::ALL`).
#[test]
fn reproduce_help_names_every_experiment() {
    let out = Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args(["reproduce", "--help"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let help = String::from_utf8_lossy(&out.stdout);
    let line = help
        .lines()
        .find(|l| l.contains("Which experiment"))
        .expect("the EXPERIMENT argument's help line");
    for e in Experiment::ALL {
        assert!(line.contains(e.name()), "{} missing from: {line}", e.name());
    }
}

/// The pinpoint attacker against the deterministic self-triggered protocol: every attempt is
/// blocked, the budget monitor stays quiet, and the exact re-check of Assumption 1 on the
/// intervals it produced holds; its frequency breaks eq:condition-for-duration-and-freq.
#[test]
fn pinpoint_respects_assumption1_and_blocks_every_self_triggered_attempt() {
    let p = baseline::pinpoint_run(5).unwrap();
    assert!(p.attempts > 1000, "{} attempts", p.attempts);
    assert_eq!(p.successes, 0);
    assert!(!p.log.is_empty());
    assert!(p.log.iter().all(|l| l.jammed));
    assert_eq!(p.t_consensus, None);
    assert_eq!(p.monitor_violations, 0);
    assert_eq!(p.exact_violation, None);
    let sigma = p.intervals.len() as f64 / 5.0;
    assert!(0.05 + sigma * 0.01 >= 1.0, "σ = {sigma}");
}

/// A budget that binds (w = Δ*: the retries would need the channel jammed all the time while
/// ρ = 0.05): the intervals shrink, down to [t, t], but still cover every attempt, and
/// Assumption 1 holds exactly.
#[test]
fn pinpoint_with_a_binding_budget_still_blocks_everything_within_assumption1() {
    let text = r#"
        [graph]
        edges = [[1,2],[2,3],[3,4],[4,5],[5,6],[6,1],[1,4]]
        [initial]
        x = ["0.9", "-0.4", "0.6", "-0.8", "0.3", "-0.1"]
        [protocol]
        kind = "self-triggered"
        retry = "0.01"
        epsilon = "0.02"
        [attack]
        kind = "pinpoint"
        kappa = "0.2"
        rho = "0.05"
        width = "0.01"
        [run]
        horizon = "10"
        seed = 1
    "#;
    let s = Scenario::parse(text, None, false).unwrap();
    assert_eq!(s.protocol(), ProtocolKind::SelfTriggered);
    // Without a hold the monitors read Tⁱ = ε/(4dⁱ).
    assert_eq!(
        s.holds()[0],
        s.epsilon().clone() / BigRational::from_integer(12.into())
    );
    let cfg = RunOptions {
        trace: true,
        ..RunOptions::default()
    };
    let o = run_f64(&s, 1, &cfg);
    assert_eq!(o.successes.iter().sum::<u64>(), 0);
    assert_eq!(o.t_consensus, None);
    assert_eq!(o.record.count(Claim::Assumption1), 0);
    let iv = &o.trace.as_ref().unwrap().attacks;
    let lens: Vec<f64> = iv.iter().map(|(a, e)| e - a).collect();
    assert!(
        lens[0] > 0.009 && lens.iter().any(|l| *l < 0.001),
        "{lens:?}"
    );
    let exact: Vec<(BigRational, BigRational)> = iv
        .iter()
        .map(|&(a, e)| {
            let a = BigRational::from_float(a).unwrap();
            let tau = BigRational::from_float(e).unwrap() - &a;
            (a, tau)
        })
        .collect();
    let b = baseline::pinpoint_bound();
    // Float rounding of the clipped ends may leave the exact budget a few ulps below 0; the
    // monitor's tolerance (tolerance::BUDGET_ABS) allows that, and so does this check.
    if let Some((k, v)) = first_budget_violation(b.kappa(), b.rho(), &exact) {
        assert!(
            v > BigRational::new((-1).into(), 1_000_000_000_000i64.into()),
            "{k}: {v}"
        );
    }
}

#[test]
fn baseline_randomized_reaches_consensus_where_self_triggered_cannot() {
    let out = baseline::run(&Options {
        runs: 3,
        ..Options::default()
    })
    .unwrap();
    let s = &out.summary;
    assert_eq!(s["pinpoint"]["all_blocked"], true);
    assert!(s["pinpoint"]["rho_plus_sigma_retry"].as_f64().unwrap() >= 1.0);
    for case in s["randomized_same_budget"].as_array().unwrap() {
        assert_eq!(case["reached"], case["runs"], "{case}");
    }
    // Without attack the self-triggered protocol needs far fewer transmissions.
    let t = s["tradeoff"].as_array().unwrap();
    let st = t[0]["self_triggered"]["attempts"].as_f64().unwrap();
    let rnd = t[0]["randomized"]["mean_attempts"].as_f64().unwrap();
    assert!(st * 3.0 < rnd, "{st} vs {rnd}");
    for name in [
        "baseline-trajectories.svg",
        "baseline-tc.svg",
        "baseline-attempts.svg",
    ] {
        let doc = roxmltree::Document::parse(svg_of(&out, name)).expect("SVG is XML");
        assert!(
            texts(&doc)
                .iter()
                .any(|x| x.contains("self-triggered") || x.contains("Self-triggered")),
            "{name}"
        );
    }
}

#[test]
fn tightness_ladder_holds_at_every_rho_and_the_optimal_attacker_meets_v_m() {
    use jamcheck::reproduce::tightness;
    // The ladder, from the proofs (not from our output): 2q^γ ≤ c^γ/γ! ((γ+1)^γ/γ! ≥ 2,
    // proofs/lemma2-tight.md) ≤ V_M (a realizable attacker cannot beat the tight bound,
    // proofs/worst-case.md), all in (0, 1].
    let pts = tightness::points().unwrap();
    assert_eq!(pts.len(), tightness::RHO_HUNDREDTHS.len());
    for p in &pts {
        let (a, b, c) = (
            p.paper.enclosure().hi().clone(),
            p.tight.enclosure().lo().clone(),
            p.worst_case.enclosure().lo().clone(),
        );
        assert!(a <= b, "ρ = {}: 2q^γ > c^γ/γ!", p.rho);
        assert!(
            p.tight.enclosure().hi() <= &c,
            "ρ = {}: c^γ/γ! > V_M",
            p.rho
        );
        assert!(p.worst_case.exact_value().is_some(), "V_M is exact");
    }
    let out = reproduce::run(
        Experiment::Tightness,
        &Options {
            runs: 4,
            ..Options::default()
        },
    )
    .unwrap();
    let doc = roxmltree::Document::parse(svg_of(&out, "tightness.svg")).unwrap();
    assert!(polylines(&doc) >= 4, "four curves");
    // The simulated frequency where it is measurable (≥ 50 successes) is within 5 binomial
    // standard errors of V_M (false-alarm rate < 10⁻⁵ per point, 17 points).
    let mut compared = 0;
    for (p, j) in pts.iter().zip(out.summary["points"].as_array().unwrap()) {
        let Some(sim) = j["simulated"].as_object() else {
            continue;
        };
        let (h, n) = (
            sim["successes"].as_u64().unwrap(),
            sim["windows"].as_u64().unwrap(),
        );
        if h < 50 {
            continue;
        }
        let v = p.worst_case.approx();
        let se = (v * (1.0 - v) / n as f64).sqrt();
        assert!(
            (h as f64 / n as f64 - v).abs() < 5.0 * se,
            "ρ = {}: {h}/{n} vs V_M = {v}",
            p.rho
        );
        compared += 1;
    }
    assert!(compared >= 5, "only {compared} points were measurable");
}

#[test]
fn targeted_attack_blocks_k_targets_exactly_when_rho_exceeds_k_over_k_plus_one() {
    // The drift argument (src/reproduce/targeted.rs): the k targets cost k/(k+1)·Δ per slot on
    // average, the budget refills ρΔ, so for ρ > k/(k+1) (with margin) the targets never get
    // through by the horizon, and for ρ < k/(k+1) (with margin) they do.
    let out = reproduce::run(
        Experiment::Targeted,
        &Options {
            runs: 1,
            ..Options::default()
        },
    )
    .unwrap();
    let pts = out.summary["points"].as_array().unwrap();
    assert_eq!(pts.len(), 4 * (6 + 10));
    let mut decided = 0;
    for p in pts {
        let (rho, k) = (
            p["rho"].as_f64().unwrap(),
            p["targets"].as_u64().unwrap() as f64,
        );
        let edge = k / (k + 1.0);
        let succ = p["target_successes"].as_u64().unwrap();
        if rho > edge + 0.05 {
            assert_eq!(succ, 0, "{p}");
            assert_eq!(p["reached"], 0, "{p}");
            decided += 1;
        } else if rho < edge - 0.05 {
            assert!(succ > 0, "{p}");
            decided += 1;
        }
    }
    assert!(decided >= 40, "{decided}");
    let doc = roxmltree::Document::parse(svg_of(&out, "targeted.svg")).unwrap();
    assert!(polylines(&doc) >= 8);
}
