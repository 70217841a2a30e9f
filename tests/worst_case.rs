//! The worst-case MDP of one window (`src/bounds/worst_case.rs`, proofs/worst-case.md) against
//! an independent second implementation, hand calculations and identities.
//!
//! The second implementation ([`brute_force`]) shares nothing with the library solver: no token
//! bucket, no integer units, no Markov state. It is an expectimax over the full history tree
//! (every jam/idle sequence and every attempt outcome), with probabilities as `BigRational`s and
//! Assumption 1 (eq:attack-duration-condition) checked verbatim on every cell-aligned interval
//! [τ, t] of the window: |jammed ∩ [τ, t]| ≤ κ + ρ(t − τ). (Cell-aligned intervals suffice: for a
//! union of cells, |J ∩ [τ, t]| − ρ(t − τ) is piecewise linear in τ and in t with kinks only at
//! cell boundaries.)
use jamcheck::bounds::worst_case::{irwin_hall_local, tight_c, WorstCase, WorstCaseError};
use jamcheck::bounds::Window;
use jamcheck::params::Params;
use num_bigint::BigInt;
use num_rational::BigRational;
use num_traits::{One, ToPrimitive, Zero};
use std::process::Command;

fn r(n: i64, d: i64) -> BigRational {
    BigRational::new(n.into(), d.into())
}

fn setup(k: &str, rho: &str, d: &str) -> (Params, Window) {
    let p = Params::parse(k, rho, d).unwrap();
    let w = Window::new(p.bound(), &p.deltas()[0]);
    (p, w)
}

fn solve(k: &str, rho: &str, d: &str, m: u64) -> WorstCase {
    let (p, w) = setup(k, rho, d);
    WorstCase::solve(p.bound(), &w, m).unwrap()
}

/// Expectimax over the history tree (see the file docs).
struct Brute {
    kappa: BigRational,
    rho: BigRational,
    h: BigRational,
    m: usize,
    cells: usize,
}

impl Brute {
    /// Assumption 1 on every interval of cells [i, t] ending at the last cell of `hist`.
    fn admissible(&self, hist: &[bool]) -> bool {
        let t = hist.len() - 1;
        let mut jammed = 0i64;
        for i in (0..=t).rev() {
            jammed += i64::from(hist[i]);
            let len = BigRational::from_integer(BigInt::from(t - i + 1)) * &self.h;
            let used = BigRational::from_integer(jammed.into()) * &self.h;
            if used > &self.kappa + &self.rho * len {
                return false;
            }
        }
        true
    }

    /// max P[every remaining attempt blocked] after the history `hist` (one bool per cell so
    /// far), the attempt of the current slot already seen (and blocked) or not.
    fn value(&self, hist: &mut Vec<bool>, seen: bool) -> BigRational {
        let t = hist.len();
        if t == self.cells {
            return BigRational::one();
        }
        let c = t % self.m;
        let last = c + 1 == self.m;
        let mut best = BigRational::zero();
        for jam in [false, true] {
            hist.push(jam);
            if self.admissible(hist) {
                let v = if seen {
                    let next_seen = !last;
                    self.value(hist, next_seen)
                } else {
                    // The attempt falls in this cell w.p. 1/(m − c) (uniform over the cells
                    // of the slot, given that it was not in the earlier ones).
                    let p = r(1, (self.m - c) as i64);
                    let here = if jam {
                        &p * self.value(hist, !last)
                    } else {
                        BigRational::zero()
                    };
                    let later = if last {
                        BigRational::zero()
                    } else {
                        (BigRational::one() - &p) * self.value(hist, false)
                    };
                    here + later
                };
                if v > best {
                    best = v;
                }
            }
            hist.pop();
        }
        best
    }
}

fn brute_force(p: &Params, w: &Window, m: usize) -> BigRational {
    let gamma = w.gamma_u64().unwrap() as usize;
    let b = Brute {
        kappa: p.kappa().clone(),
        rho: p.rho().clone(),
        h: w.delta() / BigRational::from_integer(BigInt::from(m)),
        m,
        cells: gamma * m,
    };
    BigRational::one() - b.value(&mut Vec::new(), false)
}

const GRID_KAPPA: [&str; 6] = ["0", "1/10", "1/5", "1/3", "1/2", "7/10"];
const GRID_RHO: [&str; 3] = ["1/4", "1/2", "3/4"];
const GRID_DELTA: [&str; 3] = ["1/3", "1/2", "1"];

fn grid() -> impl Iterator<Item = (&'static str, &'static str, &'static str)> {
    GRID_KAPPA.iter().flat_map(|k| {
        GRID_RHO
            .iter()
            .flat_map(move |r| GRID_DELTA.iter().map(move |d| (*k, *r, *d)))
    })
}

#[test]
fn solver_equals_history_tree_brute_force() {
    let mut compared = 0;
    let mut gammas = std::collections::BTreeSet::new();
    for (k, rho, d) in grid().chain([("1/5", "4/5", "3/5"), ("1/5", "4/5", "2/5")]) {
        let (p, w) = setup(k, rho, d);
        let gamma = w.gamma_u64().unwrap();
        for m in 1..=8u64 {
            if gamma * m > 8 {
                break;
            }
            let wc = WorstCase::solve(p.bound(), &w, m).unwrap();
            let brute = brute_force(&p, &w, m as usize);
            assert_eq!(wc.success(), brute, "κ={k} ρ={rho} Δ={d} m={m}");
            compared += 1;
            gammas.insert(gamma);
        }
    }
    println!("compared {compared} cases, γ ∈ {gammas:?}");
    assert!(compared > 100, "{compared}");
    assert!(gammas.len() >= 3, "{gammas:?}");
}

/// γ = 1 by hand. For one slot the attacker learns nothing before the attempt, so it fixes a set
/// of n jammed cells and P[blocked] = n/m. Assumption 1 over the whole slot gives
/// nh ≤ κ + ρΔ, i.e. n ≤ ⌊m(κ/Δ + ρ)⌋ = m − ⌈mc⌉ with c = 1 − ρ − κ/Δ, so always
/// V_m ≥ ⌈mc⌉/m. When κ ≥ h the bound is attained by "jam whenever the bucket allows"
/// (the bucket after j cells is (κ + jρh) mod h < h ≤ κ, so the cap never wastes refill):
/// V_m = ⌈mc⌉/m.
#[test]
fn gamma_one_closed_form() {
    let mut exact_cases = 0;
    for (k, rho, d) in grid() {
        let (p, w) = setup(k, rho, d);
        if w.gamma_u64() != Some(1) {
            continue;
        }
        let c = tight_c(p.bound(), &w);
        for m in [1u64, 2, 3, 5, 7, 8, 16, 31, 64] {
            let mr = BigRational::from_integer(m.into());
            let closed = (&c * &mr).ceil() / &mr;
            let v = solve(k, rho, d, m).success();
            assert!(v >= closed, "κ={k} ρ={rho} Δ={d} m={m}");
            if *p.kappa() >= w.delta() / &mr {
                assert_eq!(v, closed, "κ={k} ρ={rho} Δ={d} m={m}");
                exact_cases += 1;
            }
        }
    }
    assert!(exact_cases > 20, "{exact_cases}");
}

/// κ = 1/5, ρ = 4/5, Δ = 3/5 (γ = 2), m = 4, by hand. Units u = 1/100: K = 20, R = 12, H = 15
/// (a jam nets −3, an idle +12 up to 20). Jam slot 1 until its attempt, in cell j: the bucket is
/// 20 − 3(j+1), and the 3 − j idle cells refill it to 20 when j ≤ 2 (then slot 2 is jammed
/// entirely: 4·3 ≤ 20). For j = 3 the bucket is 8: at most 3 of the 4 cells of slot 2
/// (8 → 5 → 2, idle → 14, → 11). So max P[blocked] = 3/4 + 1/4·3/4 = 15/16, V_4 = 1/16;
/// skipping a cell of slot 1 already costs 1/4.
#[test]
fn gamma_two_four_cells_by_hand() {
    assert_eq!(solve("1/5", "4/5", "3/5", 4).success(), r(1, 16));
}

#[test]
fn at_least_tight_bound_and_monotone_under_refinement() {
    for (k, rho, d) in grid().chain([("1/5", "4/5", "3/5"), ("1/5", "4/5", "2/5")]) {
        let (p, w) = setup(k, rho, d);
        if w.gamma_u64().unwrap() > 3 {
            continue;
        }
        let tight = irwin_hall_local(p.bound(), &w).unwrap();
        let gamma = w.gamma_rational();
        let v = |m: u64| WorstCase::solve(p.bound(), &w, m).unwrap().success();
        for m in [1u64, 2, 3, 4, 6, 8, 16, 32] {
            let vm = v(m);
            assert!(vm >= tight, "κ={k} ρ={rho} Δ={d} m={m}");
            // proofs/worst-case.md, step 6: the cell greedy loses at most one cell per slot
            // once κ ≥ h, so V_m ≤ c^γ/γ! + γ/m.
            let mr = BigRational::from_integer(m.into());
            if *p.kappa() >= w.delta() / &mr {
                assert!(vm <= &tight + &gamma / &mr, "κ={k} ρ={rho} Δ={d} m={m}");
            }
            assert!(v(2 * m) <= vm, "κ={k} ρ={rho} Δ={d} m={m}");
            assert!(v(3 * m) <= vm, "κ={k} ρ={rho} Δ={d} m={m}");
        }
    }
}

/// κ = 0: |J ∩ [τ,t]| ≤ ρ(t−τ) for all τ ≤ t forces |J| = 0 (Lebesgue density), and in cells a
/// jam needs b ≥ h − ρh > 0 = K. No attempt is ever blocked, although c^γ/γ! = 1 − ρ < 1.
#[test]
fn kappa_zero_nothing_is_blocked() {
    for rho in GRID_RHO {
        for m in [1, 4, 64] {
            let wc = solve("0", rho, "1", m);
            assert_eq!(wc.success(), BigRational::one());
        }
        let (p, w) = setup("0", rho, "1");
        assert!(irwin_hall_local(p.bound(), &w).unwrap() < BigRational::one());
    }
}

#[test]
fn optimal_policy_is_consistent() {
    let wc = solve("1/5", "4/5", "2/5", 16);
    let pol = wc.policy();
    assert_eq!((pol.gamma(), pol.cells()), (3, 16));
    // Units: h = 1/40, ρh = 1/50 → u = 1/200, K = 40, R = 4, H = 5.
    assert_eq!(*pol.scale().unit(), r(1, 200));
    assert_eq!((pol.capacity(), pol.refill(), pol.cost()), (40, 4, 5));
    assert_eq!(pol.scale().to_time(pol.capacity()), r(1, 5));
    // The policy never jams where it may not, and never jams after the slot's attempt.
    for s in 0..3 {
        for c in 0..16 {
            for b in 0..=40 {
                let jam = pol.jam(s, c, b, false).unwrap();
                if jam {
                    assert!(pol.next_bucket(b, true).is_some());
                }
                assert!(!pol.jam(s, c, b, true).unwrap());
            }
        }
    }
    // From a full bucket it jams the first cell of the window.
    assert_eq!(pol.jam(0, 0, 40, false), Some(true));
    assert_eq!(pol.jam(3, 0, 0, false), None);
    assert_eq!(pol.jam(0, 16, 0, false), None);
    assert_eq!(pol.jam(0, 0, 41, false), None);
    assert_eq!(pol.next_bucket(0, true), None);
    assert_eq!(pol.next_bucket(38, false), Some(40));
    assert_eq!(pol.blocked_tuples(), wc.blocked_tuples());
    assert_eq!(wc.total_tuples(), 16u128.pow(3));
}

#[test]
fn limits_are_typed_errors() {
    let (p, w) = setup("0.2", "0.8", "0.001"); // γ = 1001
    assert!(matches!(
        WorstCase::solve(p.bound(), &w, 64),
        Err(WorstCaseError::TooLarge { .. })
    ));
    // m = 2: 2^1001 tuples do not fit the counts.
    let e = WorstCase::solve(p.bound(), &w, 2).unwrap_err();
    assert!(e.to_string().contains("2^1001"), "{e}");
    // m = 1 is small: every slot is one cell; 1001·1001·2 states.
    let one = WorstCase::solve(p.bound(), &w, 1).unwrap();
    assert!(one.success() >= BigRational::zero());
}

/// Convergence table of proofs/worst-case.md:
/// `cargo test --release --test worst_case convergence_table -- --ignored --nocapture`.
#[test]
#[ignore = "slow in debug; prints the table of proofs/worst-case.md"]
fn convergence_table() {
    for (k, rho, d, max_m) in [
        ("1/5", "1/2", "1/2", 4096u64),
        ("1/100", "1/2", "1/2", 4096),
        ("1/5", "4/5", "3/5", 4096),
        ("1/2", "1/2", "1/3", 4096),
        ("1/5", "4/5", "2/5", 4096),
        ("1/3", "1/4", "1/5", 4096),
    ] {
        let (p, w) = setup(k, rho, d);
        let tight = irwin_hall_local(p.bound(), &w).unwrap();
        println!(
            "κ={k} ρ={rho} Δ={d} γ={} c={} c^γ/γ!={} ≈ {:.6e}",
            w.gamma(),
            tight_c(p.bound(), &w),
            tight,
            tight.to_f64().unwrap()
        );
        let mut m = 1;
        let mut prev: Option<BigRational> = None;
        while m <= max_m {
            let t0 = std::time::Instant::now();
            let v = match WorstCase::solve(p.bound(), &w, m) {
                Ok(wc) => wc.success(),
                Err(e @ WorstCaseError::TooLarge { .. }) => {
                    println!("  m={m:5}  {e}");
                    break;
                }
                Err(e) => panic!("{e}"),
            };
            let gap = (&v - &tight).to_f64().unwrap();
            println!(
                "  m={m:5}  V_m={:<28} ≈ {:.6e}  V_m−bound ≈ {gap:.3e}  m·gap ≈ {:.4}  ({:.2?})",
                jamcheck::exact::rational_string(&v),
                v.to_f64().unwrap(),
                gap * m as f64,
                t0.elapsed()
            );
            if let Some(pv) = &prev {
                assert!(v <= *pv);
            }
            assert!(v >= tight);
            prev = Some(v);
            m *= 2;
        }
    }
}

fn jamcheck(args: &[&str], dir: &std::path::Path) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_jamcheck"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

#[test]
fn bounds_cli_worst_case_key_and_errors() {
    let dir = std::env::temp_dir();
    let out = jamcheck(
        &[
            "bounds",
            "--kappa",
            "1/5",
            "--rho",
            "4/5",
            "--delta",
            "3/5",
            "--worst-case-cells",
            "4",
            "--json",
        ],
        &dir,
    );
    assert!(out.status.success(), "{out:?}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let wc = &v["worst_case"];
    assert_eq!(wc["cells"], 4);
    assert_eq!(wc["exact"], "1/16"); // gamma_two_four_cells_by_hand
    for key in ["lo", "hi", "log10"] {
        assert!(!wc[key].is_null(), "{key}");
    }
    // c = 2/5 − 1/3 = 1/15, c²/2 = 1/450.
    assert_eq!(wc["irwin_hall"]["exact"], "1/450");
    let text = jamcheck(
        &[
            "bounds",
            "--kappa",
            "1/5",
            "--rho",
            "4/5",
            "--delta",
            "3/5",
            "--worst-case-cells",
            "4",
        ],
        &dir,
    );
    let s = String::from_utf8(text.stdout).unwrap();
    assert!(s.contains("V_M = 1 − max P[φ̂=0] = 1/16"), "{s}");
    assert!(s.contains("c^γ/γ!"), "{s}");
    for bad in [
        vec!["--worst-case-cells", "0"],
        vec!["--worst-case-cells", "x"],
    ] {
        let mut args = vec!["bounds"];
        args.extend(bad);
        let o = jamcheck(&args, &dir);
        assert_eq!(o.status.code(), Some(2), "{o:?}");
        let e = String::from_utf8(o.stderr).unwrap();
        assert!(e.contains("worst-case-cells") || e.contains("cells"), "{e}");
        assert!(!e.contains("panicked"), "{e}");
    }
    // The paper's γ = 1001 example: a typed error, exit 2, quickly.
    let o = jamcheck(&["bounds", "--worst-case-cells", "64"], &dir);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8(o.stderr).unwrap();
    assert!(e.contains("γ = 1001") && e.contains("states"), "{e}");
}

#[test]
fn export_prism_writes_model_and_properties_atomically() {
    let dir = std::env::temp_dir().join(format!("jamcheck-export-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = jamcheck(
        &[
            "export", "prism", "--kappa", "1/5", "--rho", "4/5", "--delta", "3/5", "--cells", "4",
            "--out", "w.prism",
        ],
        &dir,
    );
    assert!(out.status.success(), "{out:?}");
    let stdout = String::from_utf8(out.stdout).unwrap();
    assert!(
        stdout.contains("w.prism") && stdout.contains("w.props"),
        "{stdout}"
    );
    let model = std::fs::read_to_string(dir.join("w.prism")).unwrap();
    let props = std::fs::read_to_string(dir.join("w.props")).unwrap();
    assert!(model.contains("\nmdp\n") && model.contains("module window"));
    assert!(model.contains("label \"blocked\" = s=slots;"));
    assert!(model.contains("const int cap = 20;") && model.contains("const int refill = 12;"));
    assert!(model.contains("const int cost = 15;") && model.contains("const int slots = 2;"));
    // The uniform attempt: cell c of 4 gets 1/(4 − c).
    for p in ["1/4 :", "3/4 :", "1/3 :", "2/3 :", "1/2 :"] {
        assert!(model.contains(p), "{p}");
    }
    assert!(props.contains("Pmax=? [F \"blocked\"];"));
    // No temporary files left behind.
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");
    // Bad input: exit 2 naming the parameter.
    for (args, name) in [
        (
            vec![
                "--kappa", "1/5", "--rho", "1", "--delta", "1", "--cells", "2",
            ],
            "rho",
        ),
        (
            vec![
                "--kappa", "1/5", "--rho", "1/2", "--delta", "1", "--cells", "0",
            ],
            "cells",
        ),
        (
            vec![
                "--kappa", "1/5", "--rho", "1/2", "--delta", "1,2", "--cells", "2",
            ],
            "delta",
        ),
        (
            vec![
                "--kappa", "0.2", "--rho", "0.8", "--delta", "0.001", "--cells", "64",
            ],
            "cells",
        ),
    ] {
        let mut a = vec!["export", "prism"];
        a.extend(args);
        a.extend(["--out", "bad.prism"]);
        let o = jamcheck(&a, &dir);
        assert_eq!(o.status.code(), Some(2), "{a:?}");
        let e = String::from_utf8(o.stderr).unwrap();
        assert!(e.contains(name), "{e}");
    }
    assert!(!dir.join("bad.prism").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}
