//! `jamcheck reproduce`: the shape of Table 1 on a reduced run, the figures' key numbers, and
//! SVGs that parse as XML and contain the series they claim.
use jamcheck::reproduce::{self, fig5, fig6, table1, Experiment, NoProgress, Options};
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
}

#[test]
fn write_atomic_leaves_only_the_target() {
    let dir = std::env::temp_dir().join(format!("jamcheck-atomic-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let p = dir.join("a.json");
    reproduce::write_atomic(&p, b"{}").unwrap();
    reproduce::write_atomic(&p, b"{\"x\": 1}").unwrap();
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
