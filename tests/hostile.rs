//! Hostile-input tests (issue 12), proptest-driven so that they run on the stable toolchain:
//!
//! - `parse_rational` on arbitrary and number-like strings;
//! - `Scenario::parse` on the presets with one hostile edit (a value replaced, a key renamed,
//!   a line dropped or duplicated), and a short run of what it accepts;
//! - the `bounds` command line (the real binary, under a deadline).
//!
//! CI runs a few cases of each (seconds). A longer local session sets
//! `JAMCHECK_FUZZ_CASES=<n>`; the inputs that found bugs are pinned in `regressions` below.
mod util;
#[allow(unused_imports)]
use util::*;

use jamcheck::exact::{parse_rational, rational_string};
use jamcheck::scenario::{run_f64, Scenario, PRESETS};
use jamcheck::sim::RunOptions;
use num_rational::BigRational;
use proptest::prelude::*;

fn cases(ci: u32) -> u32 {
    std::env::var("JAMCHECK_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(ci)
}

/// Tokens a hostile user types where a number is expected.
fn hostile_number() -> impl Strategy<Value = String> {
    prop_oneof![
        Just("0".to_string()),
        Just("-0".to_string()),
        Just("-1".to_string()),
        Just("1/0".to_string()),
        Just("0/0".to_string()),
        Just("NaN".to_string()),
        Just("inf".to_string()),
        Just("-inf".to_string()),
        Just("1e4096".to_string()),
        Just("1e-4096".to_string()),
        Just("1e4097".to_string()),
        Just("1e999999999999".to_string()),
        Just("1e300".to_string()),
        Just("1e-300".to_string()),
        Just("1e-400".to_string()),
        Just("1e18".to_string()),
        Just("1e12".to_string()),
        Just("18446744073709551616".to_string()),
        Just("9".repeat(5000)),
        Just(format!("0.{}1", "0".repeat(4100))),
        Just("0.999999999999999999999999".to_string()),
        Just("1-1e-9".to_string()),
        Just("½".to_string()),
        Just("2".to_string()),
        Just("6".to_string()),
        Just("64".to_string()),
        Just("3/5".to_string()),
        Just("1/5".to_string()),
        Just("0.3".to_string()),
        Just("".to_string()),
        Just(" ".to_string()),
        (-1e6f64..1e6).prop_map(|f| f.to_string()),
        (any::<i64>(), 1..1000i64).prop_map(|(p, q)| format!("{p}/{q}")),
        (1..9u32, -5000i32..5000).prop_map(|(m, e)| format!("{m}e{e}")),
        "[-+]?[0-9]{0,6}(\\.[0-9]{0,6})?([eE][-+]?[0-9]{0,5})?(/[-+]?[0-9]{0,4})?",
        "\\PC{0,12}",
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(256), ..ProptestConfig::default() })]

    /// Target 1: number parsing. Never panics; what it accepts prints back to itself; what it
    /// refuses is explained in a short message.
    #[test]
    fn parse_rational_never_panics(s in prop_oneof![hostile_number(), "\\PC{0,40}", any::<String>()]) {
        match parse_rational(&s) {
            // A single literal is readable again from its p/q form (a quotient of two long
            // literals may have twice the digits).
            Ok(r) if !s.contains('/') => {
                let back = parse_rational(&rational_string(&r)).expect("own output parses");
                prop_assert_eq!(back, r);
            }
            Ok(_) => {}
            Err(e) => prop_assert!(e.to_string().chars().count() < 200, "{}", e),
        }
    }
}

/// A preset with one hostile edit.
fn mutated_scenario() -> impl Strategy<Value = String> {
    let preset = (0..PRESETS.len()).prop_map(|k| PRESETS[k].1.to_string());
    (
        preset,
        0..6u8,
        any::<prop::sample::Index>(),
        hostile_number(),
        "[a-z_]{1,10}",
    )
        .prop_map(|(text, kind, at, token, key)| {
            let lines: Vec<&str> = text.lines().collect();
            let k = at.index(lines.len());
            let mut out: Vec<String> = lines.iter().map(|l| l.to_string()).collect();
            let line = out[k].clone();
            match kind {
                // Replace the value of a `key = value` line by a hostile number (quoted or not).
                0 | 1 => {
                    if let Some((lhs, _)) = line.split_once('=') {
                        out[k] = if kind == 0 {
                            format!("{lhs}= \"{token}\"")
                        } else {
                            format!("{lhs}= {token}")
                        };
                    }
                }
                // Rename a key.
                2 => {
                    if let Some((_, rhs)) = line.split_once('=') {
                        out[k] = format!("{key} ={rhs}");
                    }
                }
                3 => {
                    out.remove(k);
                }
                4 => out.insert(k, line),
                // A hostile number inside an array (edges, x, per-agent values).
                _ => {
                    if let Some(p) = line.find('[') {
                        out[k] = format!("{}{token}, {}", &line[..=p], &line[p + 1..]);
                    }
                }
            }
            out.join("\n")
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(128), ..ProptestConfig::default() })]

    /// Target 2: scenario TOML. Never panics; errors are short and name a key; an accepted
    /// scenario runs (briefly) without panicking and with finite numbers.
    #[test]
    fn scenario_parse_never_panics(text in mutated_scenario()) {
        match Scenario::parse(&text, None, true) {
            Err(e) => {
                let m = e.to_string();
                prop_assert!(m.chars().count() < 1000, "{} characters: {}", m.len(), m);
            }
            Ok(s) => {
                // A short horizon keeps the run cheap whatever Δ is (at most ~10⁴ attempts).
                let per_attempt: f64 = s.expected_attempts() / jamcheck::scenario::approx(s.horizon());
                let h = (1e4 / per_attempt).min(0.05);
                let short = BigRational::from_float(h).expect("finite");
                if let Ok(s) = s.with_horizon(short) {
                    let o = run_f64(&s, 1, &RunOptions::default());
                    prop_assert!(o.v0.is_finite(), "V(x(0)) = {}", o.v0);
                }
            }
        }
    }
}

const BOUNDS_FLAGS: &[&str] = &[
    "--kappa",
    "--rho",
    "--delta",
    "--windows",
    "--successes",
    "--confidence",
    "--worst-case-cells",
    "--agents",
    "--targets",
];

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(48), ..ProptestConfig::default() })]

    /// Target 3: the `bounds` command line, through the real binary. Every run ends (20 s in a
    /// debug build), with status 0 or 2, no panic, a short message.
    #[test]
    fn bounds_cli_never_crashes_or_hangs(
        picks in prop::collection::vec((0..BOUNDS_FLAGS.len(), hostile_number()), 0..4),
        json in any::<bool>(),
        aware in any::<bool>(),
    ) {
        let mut args: Vec<String> = vec!["bounds".into()];
        if aware {
            args.extend(["--attack".into(), "aware".into()]);
        }
        for (f, v) in &picks {
            args.push(BOUNDS_FLAGS[*f].to_string());
            args.push(v.clone());
        }
        if json {
            args.push("--json".into());
        }
        let argv: Vec<&str> = args.iter().map(String::as_str).collect();
        let limit = 20.0;
        let t = jamcheck_timed(&argv, limit);
        let short: Vec<String> = argv.iter().map(|a| a.chars().take(40).collect()).collect();
        assert_clean(&short.iter().map(String::as_str).collect::<Vec<_>>(), &t, limit);
        let o = t.output.expect("finished");
        prop_assert!(matches!(o.status.code(), Some(0 | 2)), "{:?}", short);
    }
}

/// Inputs the fuzz targets found bugs with (each was a crash, a hang or a wrong message).
mod regressions {
    use super::*;

    #[test]
    fn a_literal_at_the_digit_limit_reads_back_from_its_fraction() {
        // Found by parse_rational_never_panics: "1e4096" was accepted, but its p/q form (4097
        // digits) was not.
        for s in ["1e4095", "1e-4095", "1.5e-4094"] {
            let r = parse_rational(s).unwrap();
            assert_eq!(parse_rational(&rational_string(&r)).unwrap(), r, "{s}");
        }
        assert!(parse_rational("1e4096").is_err());
    }

    #[test]
    fn unknown_kinds_are_quoted_short() {
        // Found by scenario_parse_never_panics: `attack.kind = "999…"` (5000 characters) was
        // echoed whole in "unknown attack …".
        for (from, to) in [
            ("kind = \"aware\"", "kind = \"X\""),
            ("kind = \"randomized\"", "kind = \"X\""),
        ] {
            let text = PRESETS[2]
                .1
                .replace(from, &to.replace('X', &"9".repeat(5000)));
            let e = Scenario::parse(&text, None, false).unwrap_err().to_string();
            assert!(e.len() < 400, "{} bytes: {}", e.len(), &e[..100]);
            assert!(e.contains("5000 characters"), "{}", &e[..100]);
        }
    }

    #[test]
    fn a_duty_within_rounding_of_one_is_refused() {
        // Found by scenario_parse_never_panics: duty = 0.999999999999999999999999 is in (0, 1)
        // exactly but 1.0 in f64, and the random attacker asserted duty < 1.
        let text = PRESETS[0]
            .1
            .replace("duty = \"0.8\"", "duty = \"0.999999999999999999999999\"");
        assert_ne!(text, PRESETS[0].1);
        let e = Scenario::parse(&text, None, true).unwrap_err().to_string();
        assert!(e.contains("attack.duty"), "{e}");
    }

    #[test]
    fn the_optimal_attackers_size_limit_quotes_short_numbers() {
        // Found by scenario_parse_never_panics: with a tiny Δ the worst-case MDP's refusal
        // printed γ (and the state count) with hundreds of digits.
        let (_, text) = PRESETS.iter().find(|(n, _)| *n == "worst-case").unwrap();
        let text = text.replace("delta = \"1\"", "delta = \"1e-200\"");
        let e = Scenario::parse(&text, None, true).unwrap_err().to_string();
        assert!(e.len() < 1000, "{} bytes: {}", e.len(), &e[..200]);
        assert!(e.contains("cells"), "{e}");
        // The same target: an agent number of 5000 digits was echoed whole.
        let text = PRESETS
            .iter()
            .find(|(n, _)| *n == "worst-case")
            .unwrap()
            .1
            .replace("target = 1", &format!("target = \"{}\"", "9".repeat(5000)));
        let e = Scenario::parse(&text, None, true).unwrap_err().to_string();
        assert!(e.len() < 400, "{} bytes: {}", e.len(), &e[..200]);
    }

    #[test]
    fn a_long_toml_line_is_quoted_short() {
        // Found by scenario_parse_never_panics: the TOML parser quotes the offending line
        // whole (a 5000-digit bare key value gave a 5 kB message).
        let text = PRESETS[0]
            .1
            .replace("name = ", &format!("name = {}\nx = ", "9".repeat(5000)));
        let e = Scenario::parse(&text, None, false).unwrap_err().to_string();
        assert!(e.len() < 1000, "{} bytes", e.len());
    }

    #[test]
    fn confidence_close_to_one_is_refused_not_searched_for_ever() {
        let c = format!("0.{}", "9".repeat(300));
        let t = jamcheck_timed(&["bounds", "--confidence", &c], 20.0);
        assert_clean(&["bounds", "--confidence", "0.999…"], &t, 20.0);
        let err = stderr(t.output.as_ref().unwrap());
        assert!(err.contains("too close to 1"), "{err}");
    }

    #[test]
    fn the_aware_kernel_of_huge_numbers_is_out_of_reach_not_expanded() {
        // Found by bounds_cli_never_crashes_or_hangs: 64 targets with ρ = 10⁻³⁰⁰ expanded a
        // kernel of ≈ 2000 coefficients of ≈ 80 000 bits each (not done after 60 s). It is now refused by
        // its work estimate K³·B² (B: the bits of κ, ρ and 2Δ), and reported as out of reach.
        let args = [
            "bounds", "--attack", "aware", "--delta", "57.E+45", "--agents", "64", "--rho",
            "1e-300", "--json",
        ];
        let t = jamcheck_timed(&args, 20.0);
        assert_clean(&args, &t, 20.0);
        let o = t.output.as_ref().unwrap();
        assert_eq!(o.status.code(), Some(0));
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(out.contains("the kernel's exact coefficients"), "{out}");
        // With κ = 0 nothing is expanded (nothing is ever blocked): still the exact 1.
        let mut zero = args.to_vec();
        zero.extend(["--kappa", "0"]);
        let t = jamcheck_timed(&zero, 20.0);
        assert_clean(&zero, &t, 20.0);
        let out = String::from_utf8_lossy(&t.output.as_ref().unwrap().stdout).into_owned();
        assert!(!out.contains("the kernel's exact coefficients"), "{out}");
        let v: serde_json::Value = serde_json::from_str(&out).unwrap();
        assert_eq!(v["aware_exact"]["at_full_budget"]["exact"], "1", "{out}");
    }
}
