//! The exact minimum over the budget b ∈ [0, κ] of a piecewise polynomial (the success
//! probability of [`super::aware_exact`]): candidates at the breakpoints and at the real roots
//! of each piece's derivative, isolated by Descartes' rule of signs with exact rational
//! bisection, and certified enclosures where a root is irrational.
#[allow(unused_imports)]
use super::*;

/// A candidate for the minimum: value in [v_lo, v_hi] attained somewhere in [b_lo, b_hi].
pub(super) struct Candidate {
    v_lo: Q,
    v_hi: Q,
    b_lo: Q,
    b_hi: Q,
}

pub(super) fn certified_range(lo: &Q, hi: &Q) -> Certified {
    if lo == hi {
        return Certified::exact(lo.clone());
    }
    Certified::enclosed(Interval::new(
        Dyadic::from_rational(lo, PREC, Round::Down),
        Dyadic::from_rational(hi, PREC, Round::Up),
    ))
}

/// The minimum of a piecewise polynomial and its (smallest) minimiser.
pub(super) fn minimum(p: &Piecewise) -> (Certified, Certified) {
    let mut cands: Vec<Candidate> = Vec::new();
    for piece in &p.pieces {
        for b in [&piece.lo, &piece.hi] {
            let v = piece.poly.eval(b);
            cands.push(Candidate {
                v_lo: v.clone(),
                v_hi: v,
                b_lo: b.clone(),
                b_hi: b.clone(),
            });
        }
        local_minima(&piece.poly, &piece.lo, &piece.hi, &mut cands);
    }
    let best_hi = cands
        .iter()
        .map(|c| c.v_hi.clone())
        .min()
        .expect("at least one piece");
    let winners: Vec<&Candidate> = cands.iter().filter(|c| c.v_lo <= best_hi).collect();
    let v_lo = winners.iter().map(|c| c.v_lo.clone()).min().expect("≥ 1");
    let b_lo = winners.iter().map(|c| c.b_lo.clone()).min().expect("≥ 1");
    if v_lo == best_hi {
        // All winners are exact points with the same value: report the smallest minimiser.
        (Certified::exact(v_lo), Certified::exact(b_lo))
    } else {
        let b_hi = winners.iter().map(|c| c.b_hi.clone()).max().expect("≥ 1");
        (
            certified_range(&v_lo, &best_hi),
            certified_range(&b_lo, &b_hi),
        )
    }
}

pub(super) fn sign(x: &Q) -> i32 {
    if x.is_positive() {
        1
    } else if x.is_negative() {
        -1
    } else {
        0
    }
}

/// A positive multiple of `p` with coprime integer coefficients (same signs and roots,
/// smaller numbers).
pub(super) fn primitive(p: &Poly) -> Poly {
    use num_integer::Integer;
    if p.is_zero() {
        return Poly::zero();
    }
    let lcm = p.0.iter().fold(BigInt::one(), |acc, c| acc.lcm(c.denom()));
    let ints: Vec<BigInt> = p.0.iter().map(|c| (c * &lcm).to_integer()).collect();
    let g = ints.iter().fold(BigInt::zero(), |acc, c| acc.gcd(c));
    Poly::new(ints.into_iter().map(|c| Q::from_integer(c / &g)).collect())
}

/// The integer coefficients of a polynomial with integer coefficients (see [`primitive`]).
pub(super) fn int_coeffs(p: &Poly) -> Vec<BigInt> {
    p.0.iter().map(|c| c.to_integer()).collect()
}

/// sign p(x) for integer coefficients `pi` and rational x = N/D (D > 0): the sign of
/// Σ pₖ N^k D^{n−k}, by Horner in integers (no gcds).
pub(super) fn sign_at(pi: &[BigInt], x: &Q) -> i32 {
    let Some((top, rest)) = pi.split_last() else {
        return 0;
    };
    let (num, den) = (x.numer(), x.denom());
    let mut acc = top.clone();
    let mut dpow = BigInt::one();
    for c in rest.iter().rev() {
        dpow *= den;
        acc = acc * num + c * &dpow;
    }
    sign(&Q::from_integer(acc))
}

/// Descartes' bound on the number of roots of `pi` (integer coefficients) in (lo, hi): the
/// sign changes of the coefficients of (1+x)^n p((lo + hi·x)/(1+x)), computed in integers as
/// the Taylor shift by 1 of the reversal of D^n p((A + Bt)/D), A/D = lo, (A+B)/D = hi.
/// 0 proves there is no root; 1 proves there is exactly one.
pub(super) fn descartes_bound(pi: &[BigInt], lo: &Q, hi: &Q) -> usize {
    use num_integer::Integer;
    let Some(n) = pi.len().checked_sub(1) else {
        return 0;
    };
    let dd = lo.denom().lcm(hi.denom());
    let a = (lo * Q::from_integer(dd.clone())).to_integer();
    let b = ((hi - lo) * Q::from_integer(dd.clone())).to_integer();
    // Horner: H = p_n; H ← H·(A + Bt) + p_k D^{n−k}.
    let mut h: Vec<BigInt> = vec![pi[n].clone()];
    let mut dpow = BigInt::one();
    for k in (0..n).rev() {
        dpow *= &dd;
        let mut next = vec![BigInt::zero(); h.len() + 1];
        for (j, c) in h.iter().enumerate() {
            next[j] += c * &a;
            next[j + 1] += c * &b;
        }
        next[0] += &pi[k] * &dpow;
        h = next;
    }
    h.reverse();
    let m = h.len() - 1;
    for i in 0..m {
        for j in (i..m).rev() {
            let add = h[j + 1].clone();
            h[j] += add;
        }
    }
    let mut last = 0;
    let mut changes = 0;
    for c in &h {
        let s = if c.is_positive() {
            1
        } else if c.is_negative() {
            -1
        } else {
            0
        };
        if s != 0 {
            if last != 0 && s != last {
                changes += 1;
            }
            last = s;
        }
    }
    changes
}

/// Push certified enclosures of the interior local minima of `poly` on (lo, hi).
///
/// The roots of p′ are isolated by Descartes' rule of signs with bisection (Vincent–Collins–
/// Akritas): an interval whose bound is 0 holds no root, one whose bound is 1 exactly one; a
/// root where p′ goes from − to + is a local minimum, refined by bisection on the sign of p′.
/// Each minimum on [u, v] is enclosed by [m − L(v−u), m], m = min(p(u), p(v)), L ≥ |p′| on
/// [u, v] (mean-value theorem); intervals that stay ambiguous past the depth limit are emitted
/// with the same (valid, if loose) enclosure.
pub(super) fn local_minima(poly: &Poly, lo: &Q, hi: &Q, out: &mut Vec<Candidate>) {
    let dp = poly.derivative();
    if dp.is_zero() {
        return;
    }
    let d = int_coeffs(&primitive(&dp));
    let emit = |u: Q, v: Q, out: &mut Vec<Candidate>| {
        let lip = dp.abs_bound(&u.abs().max(v.abs()));
        let best = poly.eval(&u).min(poly.eval(&v));
        out.push(Candidate {
            v_lo: &best - lip * (&v - &u),
            v_hi: best,
            b_lo: u,
            b_hi: v,
        });
    };
    let two = Q::from_integer(2.into());
    // A split point of (u, v) where p′ ≠ 0.
    let split = |u: &Q, v: &Q| -> Q {
        let mut m = (u + v) / &two;
        let mut t = 3i64;
        while sign_at(&d, &m) == 0 {
            m = u + (v - u) / Q::from_integer(t.into());
            t += 1;
        }
        m
    };
    let mut stack = vec![(lo.clone(), hi.clone(), 0u32)];
    while let Some((u, v, depth)) = stack.pop() {
        match descartes_bound(&d, &u, &v) {
            0 => {}
            1 => {
                // One simple root in (u, v); p′ may vanish at u or v themselves.
                let (mut a, mut b) = (u, v);
                if sign_at(&d, &a) == 0 || sign_at(&d, &b) == 0 {
                    let m = split(&a, &b);
                    stack.push((a, m.clone(), depth + 1));
                    stack.push((m, b, depth + 1));
                    continue;
                }
                let (sa, sb) = (sign_at(&d, &a), sign_at(&d, &b));
                if !(sa < 0 && sb > 0) {
                    continue; // a local maximum of p
                }
                // Bisect until L·(b − a) ≤ 2^−80·|p| (L, |p| evaluated every 16 steps).
                let lip = dp.abs_bound(&a.abs().max(b.abs()));
                for step in 0..400 {
                    if step % 16 == 0 {
                        let best = poly.eval(&a).min(poly.eval(&b));
                        let slack = &lip * (&b - &a);
                        if slack <= best.abs() * Q::new(1.into(), BigInt::one() << 80u32) {
                            break;
                        }
                    }
                    let m = split(&a, &b);
                    if sign_at(&d, &m) < 0 {
                        a = m;
                    } else {
                        b = m;
                    }
                }
                emit(a, b, out);
            }
            _ if depth >= 80 => emit(u, v, out),
            _ => {
                let m = split(&u, &v);
                stack.push((u, m.clone(), depth + 1));
                stack.push((m, v, depth + 1));
            }
        }
    }
}
