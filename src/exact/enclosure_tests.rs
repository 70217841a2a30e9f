//! Tests of the certified dyadic interval arithmetic (dyadic, decimal, interval, elementary).
use super::dyadic::*;
use super::elementary::*;
use super::interval::*;
use num_bigint::{BigInt, BigUint};
use num_rational::BigRational;
use num_traits::{One, Signed, Zero};
#[allow(unused_imports)]
use std::cmp::Ordering;

mod cases {
    use super::*;
    use proptest::prelude::*;
    use std::time::Instant;

    /// Parses a decimal string ("-12.34", "5.8e-3704") into an exact rational.
    fn dec(s: &str) -> BigRational {
        let s = s.trim();
        let (neg, s) = match s.strip_prefix('-') {
            Some(r) => (true, r),
            None => (false, s),
        };
        let (mant, exp) = match s.find(['e', 'E']) {
            Some(i) => (&s[..i], s[i + 1..].parse::<i64>().unwrap()),
            None => (s, 0),
        };
        let (ip, fp) = match mant.find('.') {
            Some(i) => (&mant[..i], &mant[i + 1..]),
            None => (mant, ""),
        };
        let digits: BigInt = format!("{ip}{fp}").parse().unwrap();
        let e = exp - fp.len() as i64;
        let ten = BigInt::from(10);
        let r = if e >= 0 {
            BigRational::from_integer(digits * ten.pow(e as u32))
        } else {
            BigRational::new(digits, ten.pow((-e) as u32))
        };
        if neg {
            -r
        } else {
            r
        }
    }

    fn rat(n: i64, d: i64) -> BigRational {
        BigRational::new(BigInt::from(n), BigInt::from(d))
    }

    /// Asserts that `iv` contains `[L − δ, L + δ]` with `δ = |L|·10^(−rel)`,
    /// where the literal `L` is known to be within `δ` of the true value.
    fn assert_encloses(iv: &Interval, lit: &str, rel: u32) {
        let l = dec(lit);
        let delta = l.abs() / BigRational::from_integer(BigInt::from(10).pow(rel));
        assert!(
            iv.contains_rational(&(&l - &delta)) && iv.contains_rational(&(&l + &delta)),
            "{iv:?} does not enclose {lit}"
        );
    }

    /// Approximately −log2 of the relative width.
    fn rel_bits(iv: &Interval) -> i64 {
        let width = iv.hi().sub_round(iv.lo(), 64, Round::Up);
        if width.is_zero() {
            return i64::MAX;
        }
        let m = iv.lo().abs().min(iv.hi().abs());
        m.log2_floor().unwrap() - width.log2_floor().unwrap() - 1
    }

    const LN2: &str = "0.6931471805599453094172321214581765680755001343602552541206800094933936219696947156058633269964186875420014810205706857336855202358";
    const LN10: &str = "2.302585092994045684017991454684364207601101488628772976033327900967572609677352480235997205089598298341967784042286248633409525465";
    const E: &str = "2.718281828459045235360287471352662497757247093699959574966967627724076630353547594571382178525166427427466391932003059921817413597";
    const INV_E: &str = "0.3678794411714423215955237701614608674458111310317678345078368016974614957448998033571472743459196437466273252768439952082469757928";
    const LOG10_2: &str = "0.3010299956639811952137388947244930267681898814621085413104274611271081892744245094869272521181861720406844771914309953790947678811";

    #[test]
    fn constants_enclose_and_are_tight() {
        // Literals: Python `decimal` at 130 digits (ln, exp, log10).
        for &prec in &[64u32, 128, 300] {
            let checks: Vec<(Interval, &str)> = vec![
                (ln2(prec), LN2),
                (ln10(prec), LN10),
                (Interval::one().exp(prec), E),
                (Interval::from_i64(-1).exp(prec), INV_E),
                (Interval::from_i64(10).ln(prec).unwrap(), LN10),
                (Interval::from_i64(2).log10(prec).unwrap(), LOG10_2),
                (Interval::from_i64(2).ln(prec).unwrap(), LN2),
            ];
            for (iv, lit) in checks {
                assert_encloses(&iv, lit, 125);
                assert!(rel_bits(&iv) >= i64::from(prec) - 16, "{prec}: {iv:?}");
            }
        }
    }

    #[test]
    fn directed_rounding_of_round() {
        let five = Dyadic::from_i64(5);
        assert_eq!(five.round(2, Round::Down), Dyadic::from_i64(4));
        assert_eq!(five.round(2, Round::Up), Dyadic::from_i64(6));
        let m5 = Dyadic::from_i64(-5);
        assert_eq!(m5.round(2, Round::Down), Dyadic::from_i64(-6));
        assert_eq!(m5.round(2, Round::Up), Dyadic::from_i64(-4));
        let m7 = Dyadic::from_i64(-7);
        assert_eq!(m7.round(2, Round::Down), Dyadic::from_i64(-8));
        assert_eq!(m7.round(2, Round::Up), Dyadic::from_i64(-6));
        // Exact values are unchanged.
        assert_eq!(
            Dyadic::from_i64(-6).round(2, Round::Down),
            Dyadic::from_i64(-6)
        );
        // Canonical form.
        let d = Dyadic::new(BigInt::from(-12), 3);
        assert_eq!(d.mantissa(), &BigInt::from(-3));
        assert_eq!(d.exponent(), 5);
        assert_eq!(Dyadic::new(BigInt::zero(), 17), Dyadic::zero());
        assert_eq!(Dyadic::zero().exponent(), 0);
        // from_rational of a negative non-dyadic.
        let r = rat(-1, 3);
        let lo = Dyadic::from_rational(&r, 10, Round::Down);
        let hi = Dyadic::from_rational(&r, 10, Round::Up);
        assert!(lo.to_rational().unwrap() < r && r < hi.to_rational().unwrap());
        assert!(lo.mantissa().bits() <= 10 && hi.mantissa().bits() <= 10);
    }

    #[test]
    fn huge_exponent_gaps() {
        let one = Dyadic::one();
        let tiny = Dyadic::new(BigInt::one(), -10_000_000_000);
        assert_eq!(one.add_round(&tiny, 128, Round::Down), one);
        assert_eq!(
            one.add_round(&tiny, 128, Round::Up),
            Dyadic::new((BigInt::one() << 127usize) + 1, -127)
        );
        assert_eq!(one.sub_round(&tiny, 128, Round::Up), one);
        assert_eq!(
            one.sub_round(&tiny, 128, Round::Down),
            Dyadic::new((BigInt::one() << 128usize) - 1, -128)
        );
        assert!(tiny < one && tiny.neg() < tiny && tiny.neg() > one.neg());
        let big = Dyadic::new(BigInt::one(), 10_000_000_000);
        assert!(big > one);
        assert_eq!(big.floor_to_bigint(), None);
        assert_eq!(tiny.to_rational(), None);
        assert_eq!(tiny.floor_to_bigint(), Some(BigInt::zero()));
        assert_eq!(tiny.ceil_to_bigint(), Some(BigInt::one()));
        assert_eq!(tiny.neg().floor_to_bigint(), Some(BigInt::from(-1)));
        assert_eq!(tiny.neg().ceil_to_bigint(), Some(BigInt::zero()));
        assert_eq!(tiny.log2_floor(), Some(-10_000_000_000));
        assert_eq!(tiny.to_f64_approx(), 0.0);
        assert_eq!(Dyadic::new(BigInt::from(3), -1).to_f64_approx(), 1.5);
        assert_eq!(
            Dyadic::new(BigInt::from(-7), -2).floor_to_bigint(),
            Some(BigInt::from(-2))
        );
    }

    #[test]
    fn to_sci_directed_and_formats() {
        let v = Dyadic::from_i64(-350);
        assert_eq!(v.to_sci(2, Round::Down), "-3.5e2");
        assert_eq!(v.to_sci(2, Round::Up), "-3.5e2");
        assert_eq!(v.to_sci(1, Round::Down), "-4e2");
        assert_eq!(v.to_sci(1, Round::Up), "-3e2");
        let p = Dyadic::from_i64(350);
        assert_eq!(p.to_sci(1, Round::Down), "3e2");
        assert_eq!(p.to_sci(1, Round::Up), "4e2");
        assert_eq!(Dyadic::zero().to_sci(5, Round::Up), "0");
        assert_eq!(Dyadic::one().to_sci(3, Round::Down), "1.00e0");
        assert_eq!(Dyadic::from_i64(10).to_sci(3, Round::Up), "1.00e1");
        assert_eq!(Dyadic::from_i64(1000).to_sci(1, Round::Down), "1e3");
        // 999.5: carry on the upward rounding.
        let x = Dyadic::new(BigInt::from(1999), -1);
        assert_eq!(x.to_sci(3, Round::Up), "1.00e3");
        assert_eq!(x.to_sci(3, Round::Down), "9.99e2");
        assert_eq!(x.neg().to_sci(3, Round::Down), "-1.00e3");
        assert_eq!(x.neg().to_sci(3, Round::Up), "-9.99e2");
        // 1/5005 = 1.998001998001998001...e-4 (Python decimal).
        let iv = Interval::from_rational(&rat(1, 5005), 128);
        assert_eq!(iv.sci_lo(18), "1.99800199800199800e-4");
        assert_eq!(iv.sci_hi(18), "1.99800199800199801e-4");
        // Powers of two just below/above powers of ten.
        assert_eq!(
            Dyadic::new(BigInt::one(), -1).to_sci(2, Round::Down),
            "5.0e-1"
        );
        assert_eq!(Dyadic::from_i64(1024).to_sci(2, Round::Down), "1.0e3");
        assert_eq!(Dyadic::from_i64(1024).to_sci(2, Round::Up), "1.1e3");
    }

    #[test]
    fn to_sci_far_outside_f64_range() {
        // 2^(−1.2·10^10) = 1.07702468538979768615...e-3612359948 (Python decimal).
        let x = Dyadic::new(BigInt::one(), -12_000_000_000);
        let t = Instant::now();
        let lo = x.to_sci(18, Round::Down);
        let hi = x.to_sci(18, Round::Up);
        eprintln!("to_sci(2^-1.2e10) x2: {:?}", t.elapsed());
        assert_eq!(lo, "1.07702468538979768e-3612359948");
        assert_eq!(hi, "1.07702468538979769e-3612359948");
        // exp(10^6) = 3.03321539680208754508...e434294 (Python decimal).
        let e = Interval::from_i64(1_000_000).exp(128);
        assert_eq!(e.sci_lo(18), "3.03321539680208754e434294");
        assert_eq!(e.sci_hi(18), "3.03321539680208755e434294");
        // 10^(10^6) enclosed by powu, and exactly.
        let p = Interval::from_i64(10).powu(&BigUint::from(1_000_000u32), 128);
        let hi = p.sci_hi(17);
        assert!(
            hi.starts_with("1.00000000000000") && hi.ends_with("e1000000"),
            "{hi}"
        );
        let lo = p.sci_lo(17);
        assert!(
            (lo.starts_with("9.9999999999999") && lo.ends_with("e999999"))
                || lo == "1.0000000000000000e1000000",
            "{lo}"
        );
        let exact = Dyadic::new(BigInt::from(5).pow(1_000_000), 1_000_000);
        let t = Instant::now();
        assert_eq!(exact.to_sci(17, Round::Down), "1.0000000000000000e1000000");
        assert_eq!(exact.to_sci(17, Round::Up), "1.0000000000000000e1000000");
        eprintln!("to_sci(exact 10^1e6) x2: {:?}", t.elapsed());
        let below = exact.sub_round(&Dyadic::one(), 3_000_000, Round::Down);
        assert_eq!(below.to_sci(3, Round::Down), "9.99e999999");
        assert_eq!(below.to_sci(3, Round::Up), "1.00e1000000");
    }

    #[test]
    fn tiny_p_paper_value() {
        // p = 2·5010^(−1001).
        let prec = 128;
        let base = Interval::from_rational(&rat(1, 5010), prec);
        let p = base
            .powu(&BigUint::from(1001u32), prec)
            .mul(&Interval::from_i64(2), prec);
        let exact = BigRational::new(BigInt::from(2), BigInt::from(5010).pow(1001));
        assert!(p.contains_rational(&exact));
        assert!(rel_bits(&p) >= 128 - 16);
        // log10 p = log10 2 − 1001·log10 5010 (Python decimal, 70 digits):
        // -3703.236533597448981801169178094033933478360542906013939289255569678337
        let l = p.log10(prec).unwrap();
        assert_encloses(
            &l,
            "-3703.236533597448981801169178094033933478360542906013939289255569678337",
            60,
        );
        assert!(l.rel_width_approx() < 1e-33);
        // p·10^3704 = 5.800512974471061565089343538334148409127460195106... (Python decimal)
        let t = Instant::now();
        let lo = p.sci_lo(18);
        let hi = p.sci_hi(18);
        eprintln!("sci_lo+sci_hi of p≈10^-3703: {:?}", t.elapsed());
        assert_eq!(lo, "5.80051297447106156e-3704");
        assert_eq!(hi, "5.80051297447106157e-3704");
        assert!(dec(&lo) <= exact && exact <= dec(&hi));
        // Far below f64 range: the approximate midpoint underflows.
        assert_eq!(p.mid_approx(), 0.0);
    }

    #[test]
    fn gamma_1e9_power_is_accurate() {
        let prec = 128;
        let base = Interval::from_rational(&rat(1, 5010), prec);
        let n = BigUint::from(1_000_000_000u32);
        let t = Instant::now();
        let v = base.powu(&n, prec);
        let el = t.elapsed();
        eprintln!("powu(1/5010, 1e9) at 128 bits: {el:?}");
        // Timing is measured by `benches/bounds.rs`, never asserted in tests.
        // The base's own width (one ulp at 128 bits) is amplified 10^9 ≈ 2^30
        // times; powu itself must lose only a few more bits.
        assert!(rel_bits(&v) >= 128 - 30 - 8, "{}", rel_bits(&v));
        let fine = Interval::from_rational(&rat(1, 5010), prec + 40).powu(&n, prec);
        assert!(rel_bits(&fine) >= 128 - 8, "{}", rel_bits(&fine));
        // log10 = −10^9·log10(5010) (Python decimal):
        // -3699837725.867245717279103813175582843661467265521954093736829167971493
        let l = v.log10(prec).unwrap();
        assert_encloses(
            &l,
            "-3699837725.867245717279103813175582843661467265521954093736829167971493",
            60,
        );
        assert!(l.rel_width_approx() < 1e-30);
        let lo = l.sci_lo(17);
        let hi = l.sci_hi(17);
        assert!(
            lo.starts_with("-3.699837725867245") && lo.ends_with("e9"),
            "{lo}"
        );
        assert!(
            hi.starts_with("-3.699837725867245") && hi.ends_with("e9"),
            "{hi}"
        );
        // Sci strings of the value itself.
        let s = v.sci_lo(17);
        assert!(s.ends_with("e-3699837726"), "{s}");
    }

    #[test]
    fn big_power_of_near_one() {
        // (1 − 10^(−40))^(10^41) ≈ e^(−10) with a 137-bit exponent.
        let prec = 128;
        let p = Interval::from_rational(&dec("1e-40"), prec + 200);
        let base = Interval::one().sub(&p, prec + 200);
        let n = BigInt::from(10).pow(41).to_biguint().unwrap();
        let v = base.powu(&n, prec);
        // Python decimal (80 digits): (1 - Decimal('1e-40'))**(10**41)
        assert_encloses(
            &v,
            "4.5399929762484851535591515560550610237895388901683726833303509893219146309e-5",
            70,
        );
        // The base was enclosed at prec + 200 bits, so only powu's own
        // rounding counts here.
        assert!(rel_bits(&v) >= 128 - 16, "{}", rel_bits(&v));
    }

    #[test]
    fn ln_one_minus_values() {
        let prec = 128;
        let p = Interval::from_rational(&dec("1e-3703"), prec);
        let l = Interval::ln_one_minus(&p, prec).unwrap();
        let pr = dec("1e-3703");
        // ln(1 − p) ∈ (−p − p², −p).
        assert!(cmp_dyadic_rational(l.lo(), &-&pr) == Ordering::Less);
        assert!(cmp_dyadic_rational(l.hi(), &(-&pr - &pr * &pr)) == Ordering::Greater);
        assert!(l.rel_width_approx() < 1e-30, "{}", l.rel_width_approx());
        let half = Interval::from_rational(&rat(1, 2), prec);
        let l = Interval::ln_one_minus(&half, prec).unwrap();
        assert_encloses(&l.neg(), LN2, 125);
        assert!(rel_bits(&l) >= 128 - 16);
        let tq = Interval::from_rational(&rat(3, 4), prec);
        let l = Interval::ln_one_minus(&tq, prec).unwrap();
        assert!(l
            .mul_pow2(-1)
            .neg()
            .contains_rational(&(dec(LN2) + dec("1e-125"))));
        assert!(l
            .mul_pow2(-1)
            .neg()
            .contains_rational(&(dec(LN2) - dec("1e-125"))));
        assert!(rel_bits(&l) >= 128 - 16);
        assert!(Interval::ln_one_minus(&Interval::one(), prec).is_none());
        assert!(Interval::ln_one_minus(&Interval::from_i64(-1), prec).is_none());
        assert_eq!(
            Interval::ln_one_minus(&Interval::zero(), prec).unwrap(),
            Interval::zero()
        );
        // A wide interval [1/10, 9/10].
        let w = Interval::new(
            Dyadic::from_rational(&rat(1, 10), 64, Round::Down),
            Dyadic::from_rational(&rat(9, 10), 64, Round::Up),
        );
        let l = Interval::ln_one_minus(&w, prec).unwrap();
        // ln(0.1) = −2.302585..., ln(0.9) = −0.1053605156578263...
        assert!(l.contains_rational(&-dec(LN10)));
        assert!(l.contains_rational(&dec(
            "-0.10536051565782630122750098083931279830612037298327"
        )));
    }

    #[test]
    fn one_minus_exp_values() {
        let prec = 128;
        // Python decimal, 70 digits: 1 − exp(y).
        let cases = [
            (
                "-1e-3",
                "0.0009995001666250083319446428323440252976440976399179409479714888039132",
            ),
            (
                "-0.7",
                "0.5034146962085904852951999066024710382923328342881837379452885029827564",
            ),
            (
                "-50",
                "0.9999999999999999999998071250152036082216982657183472987425247167348770",
            ),
            (
                "0.3",
                "-0.349858807576003103983744313328007330378299697359365803049917989939613",
            ),
        ];
        for (y, lit) in cases {
            let yi = Interval::from_rational(&dec(y), prec);
            let v = Interval::one_minus_exp(&yi, prec);
            assert_encloses(&v, lit, 60);
            assert!(
                v.rel_width_approx() < 1e-30,
                "{y}: {}",
                v.rel_width_approx()
            );
        }
        // y = −10^(−50): 1 − e^y = 10^(−50) − 10^(−100)/2 + ... ∈ (10^(−50) − 10^(−100), 10^(−50)).
        let yi = Interval::from_rational(&dec("-1e-50"), prec);
        let v = Interval::one_minus_exp(&yi, prec);
        assert!(v.contains_rational(&(dec("1e-50") - dec("5e-101"))));
        assert!(v.rel_width_approx() < 1e-30);
        assert_eq!(
            Interval::one_minus_exp(&Interval::zero(), prec),
            Interval::zero()
        );
    }

    #[test]
    fn exp_of_minus_1e10() {
        let prec = 128;
        let t = Instant::now();
        let v = Interval::from_i64(-10_000_000_000).exp(prec);
        eprintln!("exp(-1e10) at 128 bits: {:?}", t.elapsed());
        let e2 = v.lo().log2_floor().unwrap();
        // log2 e^(−10^10) = −1.4426950408889634·10^10.
        assert!((-14_426_950_410..=-14_426_950_407).contains(&e2), "{e2}");
        assert!(rel_bits(&v) >= 128 - 16);
        // −10^10/ln 10 (Python decimal):
        let l = v.log10(prec).unwrap();
        assert_encloses(
            &l,
            "-4342944819.032518276511289189166050822943970058036665661144537831658646",
            60,
        );
        // e^(−10^10) = 9.27858442032487257807314229893022289...e-4342944820 (Python decimal).
        let t = Instant::now();
        assert_eq!(v.sci_lo(18), "9.27858442032487257e-4342944820");
        assert_eq!(v.sci_hi(18), "9.27858442032487258e-4342944820");
        eprintln!("sci_lo+sci_hi of exp(-1e10): {:?}", t.elapsed());
        // Underflow sentinel and overflow.
        let u = Interval::point(Dyadic::new(BigInt::from(-1), 62)).exp(prec);
        assert!(u.lo().is_zero() && u.hi() > &Dyadic::zero());
    }

    #[test]
    #[should_panic(expected = "2^(2^61)")]
    fn exp_overflow_panics() {
        let _ = Interval::point(Dyadic::new(BigInt::one(), 62)).exp(64);
    }

    #[test]
    #[should_panic(expected = "Interval::new: lo > hi")]
    fn new_panics_on_reversed() {
        let _ = Interval::new(Dyadic::one(), Dyadic::zero());
    }

    #[test]
    fn powu_signs_and_misc() {
        let p = 64;
        let iv = |a: i64, b: i64| Interval::new(Dyadic::from_i64(a), Dyadic::from_i64(b));
        let n2 = BigUint::from(2u32);
        let n3 = BigUint::from(3u32);
        assert_eq!(iv(-2, 1).powu(&n2, p), iv(0, 4));
        assert_eq!(iv(-2, 1).powu(&n3, p), iv(-8, 1));
        assert_eq!(iv(-3, -2).powu(&n2, p), iv(4, 9));
        assert_eq!(iv(-3, -2).powu(&n3, p), iv(-27, -8));
        assert_eq!(iv(-3, 5).powu(&BigUint::zero(), p), iv(1, 1));
        assert_eq!(iv(0, 0).powu(&n3, p), iv(0, 0));
        assert!(iv(-1, 1).div(&iv(-1, 2), p).is_none());
        assert!(iv(0, 1).recip(p).is_none());
        assert_eq!(
            iv(2, 4).recip(p).unwrap(),
            Interval::new(
                Dyadic::new(BigInt::one(), -2),
                Dyadic::new(BigInt::one(), -1)
            )
        );
        assert_eq!(Interval::min_of(&iv(1, 5), &iv(2, 3)), iv(1, 3));
        assert_eq!(Interval::max_of(&iv(1, 5), &iv(2, 3)), iv(2, 5));
        assert_eq!(iv(1, 2).hull(&iv(4, 5)), iv(1, 5));
        assert_eq!(iv(1, 1).rel_width_approx(), 0.0);
        assert!(iv(-1, 1).rel_width_approx().is_infinite());
        assert!((iv(99, 101).rel_width_approx() - 0.02).abs() < 1e-12);
        assert!((iv(1, 2).mid_approx() - 1.5).abs() < 1e-15);
        assert!(iv(1, 2).ln(p).is_some() && iv(0, 2).ln(p).is_none());
        assert!(iv(-1, 2).log10(p).is_none());
        assert!(Interval::from_bigint(&BigInt::from(12345), 64).is_point());
        let b = Interval::from_bigint(&(BigInt::from(10).pow(40) + 1), 64);
        assert!(!b.is_point());
        assert!(b.contains_rational(&BigRational::from_integer(BigInt::from(10).pow(40) + 1)));
        // Underflowing power gives the sentinel enclosure.
        let h = Interval::from_rational(&rat(1, 4), 64);
        let big = BigInt::from(10).pow(30).to_biguint().unwrap();
        let u = h.powu(&big, 64);
        assert!(u.lo().is_zero() && u.hi().log2_floor() == Some(-EXP_LIMIT));
    }

    fn small_rat() -> impl Strategy<Value = BigRational> {
        prop_oneof![
            (-1000i64..1000, 1i64..1000).prop_map(|(n, d)| rat(n, d)),
            (-1_000_000i64..1_000_000, -20i32..20).prop_map(|(m, e)| {
                let ten = BigInt::from(10);
                if e >= 0 {
                    BigRational::from_integer(BigInt::from(m) * ten.pow(e as u32))
                } else {
                    BigRational::new(BigInt::from(m), ten.pow((-e) as u32))
                }
            }),
        ]
    }

    fn any_prec() -> impl Strategy<Value = u32> {
        prop_oneof![
            Just(2u32),
            Just(8),
            Just(24),
            Just(53),
            Just(128),
            Just(200)
        ]
    }

    fn exp_arg() -> impl Strategy<Value = BigRational> {
        prop_oneof![
            (-1000i64..1000, 1i64..1000).prop_map(|(n, d)| rat(n, d)),
            (-700_000_000i64..700_000_000, 6u32..30)
                .prop_map(|(m, k)| { BigRational::new(BigInt::from(m), BigInt::from(10).pow(k)) }),
        ]
    }

    fn pos_rat() -> impl Strategy<Value = BigRational> {
        (1i64..100_000, 1i64..100_000).prop_map(|(n, d)| rat(n, d))
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(200))]

        #[test]
        fn arithmetic_encloses(a in small_rat(), b in small_rat(), prec in any_prec()) {
            let ia = Interval::from_rational(&a, prec);
            let ib = Interval::from_rational(&b, prec);
            prop_assert!(ia.contains_rational(&a));
            prop_assert!(ia.add(&ib, prec).contains_rational(&(&a + &b)));
            prop_assert!(ia.sub(&ib, prec).contains_rational(&(&a - &b)));
            prop_assert!(ia.mul(&ib, prec).contains_rational(&(&a * &b)));
            prop_assert!(ia.neg().contains_rational(&-&a));
            prop_assert!(ia.sqr(prec).contains_rational(&(&a * &a)));
            if !b.is_zero() {
                if let Some(q) = ia.div(&ib, prec) {
                    prop_assert!(q.contains_rational(&(&a / &b)));
                } else {
                    prop_assert!(ib.contains_zero());
                }
            }
            // Tightness of from_rational: at most one ulp apart.
            if !a.is_zero() && prec >= 8 {
                prop_assert!(rel_bits(&ia) >= i64::from(prec) - 2);
            }
        }

        #[test]
        fn dyadic_rounding_is_directed(a in small_rat(), b in small_rat(), prec in any_prec()) {
            let da = Dyadic::from_rational(&a, 300, Round::Down);
            let db = Dyadic::from_rational(&b, 300, Round::Up);
            let (ra, rb) = (da.to_rational().unwrap(), db.to_rational().unwrap());
            let exact = [(&ra + &rb), (&ra * &rb)];
            let got = [
                (da.add_round(&db, prec, Round::Down), da.add_round(&db, prec, Round::Up)),
                (da.mul_round(&db, prec, Round::Down), da.mul_round(&db, prec, Round::Up)),
            ];
            for (e, (lo, hi)) in exact.iter().zip(got.iter()) {
                prop_assert!(lo.to_rational().unwrap() <= *e && *e <= hi.to_rational().unwrap());
                prop_assert!(lo.mantissa().bits() <= u64::from(prec.max(2)));
                prop_assert!(hi.mantissa().bits() <= u64::from(prec.max(2)));
                // Optimality: lo and hi are equal or adjacent at prec bits.
                if lo != hi {
                    let next = lo.add_round(&Dyadic::new(BigInt::one(), lo.log2_floor().unwrap_or(0) - 200), prec, Round::Up);
                    let prev = hi.sub_round(&Dyadic::new(BigInt::one(), hi.log2_floor().unwrap_or(0) - 200), prec, Round::Down);
                    prop_assert!(next >= *hi || prev <= *lo);
                }
            }
            let c = ra.cmp(&rb);
            prop_assert_eq!(da.cmp(&db), c);
        }

        #[test]
        fn rounding_paths_agree(
            m1 in -(1i64 << 40)..(1i64 << 40),
            m2 in -(1i64 << 40)..(1i64 << 40),
            e1 in -50i64..50,
            gap in -700i64..700,
            prec in prop_oneof![Just(2u32), Just(5), Just(53), Just(128)],
        ) {
            // add/sub/mul/div directed roundings equal from_rational of the
            // exact result (an independent code path), also across huge gaps.
            let x = Dyadic::new(BigInt::from(m1), e1);
            let y = Dyadic::new(BigInt::from(m2), e1 + gap);
            let (rx, ry) = (x.to_rational().unwrap(), y.to_rational().unwrap());
            for dir in [Round::Down, Round::Up] {
                prop_assert_eq!(x.add_round(&y, prec, dir), Dyadic::from_rational(&(&rx + &ry), prec, dir));
                prop_assert_eq!(x.sub_round(&y, prec, dir), Dyadic::from_rational(&(&rx - &ry), prec, dir));
                prop_assert_eq!(x.mul_round(&y, prec, dir), Dyadic::from_rational(&(&rx * &ry), prec, dir));
                prop_assert_eq!(x.round(prec, dir), Dyadic::from_rational(&rx, prec, dir));
                if !y.is_zero() {
                    let q = x.div_round(&y, prec, dir).unwrap();
                    let e = &rx / &ry;
                    let rq = q.to_rational().unwrap();
                    let ok = if dir == Round::Down { rq <= e } else { rq >= e };
                    prop_assert!(ok);
                    prop_assert!(q.mantissa().bits() <= u64::from(prec.max(2)));
                }
            }
            prop_assert_eq!(x.cmp(&y), rx.cmp(&ry));
        }

        #[test]
        fn sci_bounds_wide_exponents(m in -(1i64 << 50)..(1i64 << 50), e in -6000i64..6000, digits in 1usize..30) {
            prop_assume!(m != 0);
            let x = Dyadic::new(BigInt::from(m), e);
            let r = x.to_rational().unwrap();
            let lo = x.to_sci(digits, Round::Down);
            let hi = x.to_sci(digits, Round::Up);
            prop_assert!(dec(&lo) <= r && r <= dec(&hi), "{} {}", lo, hi);
            // Optimal: no digits-digit decimal strictly between lo and value.
            let ulp_lo = {
                let ex: i64 = lo.split('e').nth(1).unwrap().parse().unwrap();
                let k = ex - (digits as i64 - 1);
                let ten = BigInt::from(10);
                if k >= 0 { BigRational::from_integer(ten.pow(k as u32)) } else { BigRational::new(BigInt::one(), ten.pow((-k) as u32)) }
            };
            prop_assert!(&r - dec(&lo) < ulp_lo);
        }

        #[test]
        fn powu_matches_exact(a in small_rat(), n in 0u32..200, prec in prop_oneof![Just(16u32), Just(64), Just(128)]) {
            let ia = Interval::from_rational(&a, prec);
            let v = ia.powu(&BigUint::from(n), prec);
            let exact = a.pow(n as i32);
            prop_assert!(v.contains_rational(&exact));
            if !a.is_zero() && n > 0 {
                prop_assert!(rel_bits(&v) >= i64::from(prec) - 12 - i64::from(32 - n.leading_zeros()));
            }
        }

        #[test]
        fn sci_bounds(a in small_rat(), digits in 1usize..25) {
            prop_assume!(!a.is_zero());
            let ia = Interval::from_rational(&a, 96);
            let lo = ia.sci_lo(digits);
            let hi = ia.sci_hi(digits);
            prop_assert!(dec(&lo) <= a && a <= dec(&hi), "{} {} {}", lo, a, hi);
            for s in [&lo, &hi] {
                let m = s.trim_start_matches('-').split('e').next().unwrap().replace('.', "");
                prop_assert_eq!(m.len(), digits);
                prop_assert!(!m.starts_with('0'));
            }
            // The two strings are adjacent or equal at `digits` digits when
            // the enclosure is narrower than one decimal ulp.
            let d = &dec(&hi) - &dec(&lo);
            let ulp = dec(&lo).abs() * BigRational::new(BigInt::from(11), BigInt::from(10).pow(digits as u32 - 1));
            prop_assert!(d <= ulp || digits > 25);
        }

        #[test]
        fn exp_ln_round_trip(a in exp_arg(), b in pos_rat()) {
            let prec = 128;
            let x = Interval::from_rational(&a, prec);
            let e = x.exp(prec);
            prop_assert!(e.lo() > &Dyadic::zero());
            let back = e.ln(prec).unwrap();
            prop_assert!(back.contains_rational(&a));
            prop_assert!(back.contains(x.lo()) && back.contains(x.hi()));
            let y = Interval::from_rational(&b, prec);
            let l = y.ln(prec).unwrap();
            let back = l.exp(prec);
            prop_assert!(back.contains_rational(&b));
            prop_assert!(rel_bits(&back) >= 128 - 24);
            if !l.contains_zero() {
                prop_assert!(rel_bits(&l) >= 128 - 24);
            }
        }

        #[test]
        fn ln1m_and_ome_consistent(n in 1i64..999, d in prop_oneof![Just(1000i64), Just(1_000_000_000)]) {
            let prec = 128;
            let p = Interval::from_rational(&rat(n, d), prec);
            let a = Interval::ln_one_minus(&p, prec).unwrap();
            let b = Interval::one().sub(&p, prec + 64).ln(prec).unwrap();
            prop_assert!(a.lo() <= b.hi() && b.lo() <= a.hi());
            // 1 − e^(ln(1−p)) ∋ p.
            let back = Interval::one_minus_exp(&a, prec);
            prop_assert!(back.contains_rational(&rat(n, d)));
            prop_assert!(rel_bits(&back) >= 128 - 24);
        }
    }
}
