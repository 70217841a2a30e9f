//! The real `jamcheck` binary: exact JSON for the paper's examples (derived by hand in the
//! comments), and clean errors with exit status 2 on bad input.
mod util;
use util::jamcheck;

use jamcheck::exact::parse_rational;
use num_bigint::BigInt;
use num_rational::BigRational;
use serde_json::Value;

fn json(args: &[&str]) -> Value {
    let out = jamcheck(args);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("valid JSON")
}

fn q(v: &Value) -> BigRational {
    parse_rational(v.as_str().expect("string")).expect("rational")
}

/// lo ≤ exact ≤ hi, comparing the decimal strings exactly.
fn encloses(c: &Value, exact: &BigRational) {
    assert!(q(&c["lo"]) <= *exact, "lo {} > exact", c["lo"]);
    assert!(q(&c["hi"]) >= *exact, "hi {} < exact", c["hi"]);
}

/// Paper's communication-aware example, κ = 0.2, ρ = 0.8, Δ = 0.001 (the defaults):
/// Δ̲ = κ/(1−ρ) = 0.2/0.2 = 1; γ = ⌊1/0.001⌋ + 1 = 1001 (1000·0.001 = 1 is not > 1);
/// Δ̂ = 1001/1000; Δ̃ = (1/5)(1001/1000 − 1)/1002 = 1/5010000; q = Δ̃/Δ = 1/5010;
/// 2q^γ = 2/5010^1001 with log10 = log10 2 − 1001 log10 5010 = −3703.2365335974…;
/// p_det = 1 − 4/5 − (1/5)/(1001/1000) = 1/5 − 200/1001 = 1/5005.
#[test]
fn bounds_default_json_matches_hand_derivation() {
    let v = json(&["bounds", "--json"]);
    assert_eq!(v["gamma"], 1001);
    assert_eq!(v["delta_low"], "1");
    assert_eq!(v["delta_hat"], "1001/1000");
    assert_eq!(v["delta_tilde"], "1/5010000");
    assert_eq!(v["q"], "1/5010");
    assert_eq!(v["lemma2_applies"], true);
    let l2 = BigRational::new(2.into(), num_traits::pow(BigInt::from(5010), 1001));
    assert_eq!(q(&v["lemma2"]["exact"]), l2);
    encloses(&v["lemma2"], &l2);
    let log = v["lemma2"]["log10"].as_f64().unwrap();
    assert!((log + 3703.2365335974).abs() < 1e-9, "{log}");
    // 10^(−3703.2365335974…) = 10^0.7634664025… · 10^(−3704) = 5.8005129744710…e-3704.
    assert!(v["lemma2"]["lo"]
        .as_str()
        .unwrap()
        .starts_with("5.800512974471"));
    assert!(v["lemma2"]["lo"].as_str().unwrap().ends_with("e-3704"));
    assert_eq!(v["prop1"]["exact"], "1/5005");
    encloses(&v["prop1"], &BigRational::new(1.into(), 5005.into()));
    // p_det⁺ = 1 − (5004/5005)^1001 ≈ 1 − e^(−0.2) ≈ 0.1813 (e^(−1001/5005) = e^(−0.2)).
    let imp = v["prop1_improved"]["lo"].as_str().unwrap();
    let imp = parse_rational(imp).unwrap();
    assert!(
        imp > BigRational::new(18.into(), 100.into())
            && imp < BigRational::new(19.into(), 100.into())
    );
}

/// The deterministic example Δⁱ = 0.001 + 0.0001(i+1), i = 1..6 (subsec:Deterministic-Attacks):
/// γⁱ = ⌊1/Δⁱ⌋ + 1 = 834, 770, 715, 667, 626, 589 (625·0.0016 = 1 exactly, so 626);
/// p_det = 1/5 − (1/5)/Δ̂ⁱ: 1/6255, 1/5005, 1/5005, 1/10005, 1/3130, 13/50065
/// (Python `fractions`); p_det⁺ = 1 − (1 − p_det)^γ ∈ [0.064, 0.182].
#[test]
fn bounds_per_agent_deterministic_example() {
    let v = json(&[
        "bounds",
        "--delta",
        "0.0012,0.0013,0.0014,0.0015,0.0016,0.0017",
        "--json",
    ]);
    assert_eq!(v["lemma2_applies"], false);
    assert!(v["notes"][0].as_str().unwrap().contains("common Δ"));
    let agents = v["agents"].as_array().unwrap();
    let gammas: Vec<u64> = agents
        .iter()
        .map(|a| a["gamma"].as_u64().unwrap())
        .collect();
    assert_eq!(gammas, [834, 770, 715, 667, 626, 589]);
    let pdet: Vec<&str> = agents
        .iter()
        .map(|a| a["prop1"]["exact"].as_str().unwrap())
        .collect();
    assert_eq!(
        pdet,
        ["1/6255", "1/5005", "1/5005", "1/10005", "1/3130", "13/50065"]
    );
    for a in agents {
        let lo = parse_rational(a["prop1_improved"]["lo"].as_str().unwrap()).unwrap();
        assert!(lo > BigRational::new(6.into(), 100.into()));
        assert!(lo < BigRational::new(19.into(), 100.into()));
    }
}

/// κ = 0.1, ρ = 0.5, Δ = 1: 2q = 2/5 = p_det; N = 3, M = 2: paper tail
/// 1 − [(3/5)³ + 3(3/5)²] = 1 − (27 + 135)/125 = −37/125 (vacuous);
/// binomial 1 − [(3/5)³ + 3(2/5)(3/5)²] = 1 − (27 + 54)/125 = 44/125.
/// Horizon c = 0.99, M = 1: least N with (3/5)^N ≤ 1/100 is 10.
#[test]
fn bounds_tails_and_horizon_nonvacuous() {
    let v = json(&[
        "bounds",
        "--kappa",
        "0.1",
        "--rho",
        "1/2",
        "--delta",
        "1",
        "--windows",
        "3",
        "--successes",
        "2",
        "--json",
    ]);
    assert_eq!(v["prop3"]["paper"]["exact"], "-37/125");
    assert_eq!(v["prop3"]["paper"]["vacuous"], true);
    assert_eq!(v["prop3"]["binomial"]["exact"], "44/125");
    assert_eq!(v["prop1_tail"]["exact"], "44/125");
    let v = json(&[
        "bounds",
        "--kappa",
        "0.1",
        "--rho",
        "0.5",
        "--delta",
        "1",
        "--confidence",
        "0.99",
        "--json",
    ]);
    assert_eq!(v["horizon"]["binomial"]["windows"]["exact"], "10");
    assert_eq!(v["horizon"]["paper"]["seconds"]["exact"], "10");
}

#[test]
fn bounds_human_table_shows_exact_and_decimal() {
    let out = jamcheck(&["bounds"]);
    assert!(out.status.success());
    let s = String::from_utf8(out.stdout).unwrap();
    assert!(s.contains("1/5005 (≈ 1.998e-4)"), "{s}");
    assert!(s.contains("1001"), "{s}");
}

#[test]
fn bounds_rejects_rho_outside_unit_interval() {
    let out = jamcheck(&["bounds", "--rho", "1"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains(
            "rho = 1 is outside (0, 1) required by Assumption 1 (eq:attack-duration-condition)"
        ),
        "{err}"
    );
}

/// Whatever the input, a clear message and status 2, never a panic.
#[test]
fn bounds_bad_input_exits_2_without_panic() {
    let long = "9".repeat(100_000);
    let cases: Vec<Vec<&str>> = vec![
        vec!["bounds", "--kappa", ""],
        vec!["bounds", "--rho", "NaN"],
        vec!["bounds", "--delta", "1/0"],
        vec!["bounds", "--delta", "-0.001"],
        vec!["bounds", "--delta", "0.001,,0.002"],
        vec!["bounds", "--kappa", "-1"],
        vec!["bounds", "--rho", "0"],
        vec!["bounds", "--kappa", &long],
        vec!["bounds", "--windows", "3", "--successes", "4"],
        vec!["bounds", "--windows", "1.5"],
        vec!["bounds", "--windows", "0"],
        vec!["bounds", "--confidence", "1"],
        vec!["bounds", "--confidence", "0"],
        vec!["bounds", "--successes", "2"],
        vec!["bounds", "--bogus"],
    ];
    for args in cases {
        let out = jamcheck(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
        assert!(!err.trim().is_empty(), "{args:?}");
    }
}

/// Extreme but valid inputs either compute (exit 0) or are refused with a message naming the
/// parameter (exit 2) — never a panic.
#[test]
fn bounds_extreme_inputs_never_panic() {
    let refused: Vec<Vec<&str>> = vec![
        vec!["bounds", "--kappa", "1e4000", "--delta", "1e-4000"],
        vec![
            "bounds", "--kappa", "1", "--rho", "0.999999", "--delta", "1e-30",
        ],
    ];
    for args in refused {
        let out = jamcheck(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(
            err.contains("delta") && err.contains("eq:gamma-def"),
            "{err}"
        );
        assert!(!err.contains("panicked"), "{err}");
    }
    let computed: Vec<Vec<&str>> = vec![
        vec![
            "bounds",
            "--kappa",
            "1e-4000",
            "--rho",
            "1e-4000",
            "--delta",
            "1e4000",
            "--windows",
            "1000",
            "--confidence",
            "1e-4000",
        ],
        vec![
            "bounds",
            "--kappa",
            "1",
            "--rho",
            "0.5",
            "--delta",
            "2e-12",
            "--windows",
            "1e4000",
            "--successes",
            "3",
            "--confidence",
            "0.99",
        ],
        vec![
            "bounds",
            "--kappa",
            "0",
            "--rho",
            "0.5",
            "--delta",
            "1",
            "--windows",
            "5",
            "--successes",
            "5",
            "--confidence",
            "0.5",
        ],
    ];
    for args in computed {
        let out = jamcheck(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
}
