//! Explicit attack intervals [aₖ, aₖ + τₖ] (inline in a scenario or from a CSV file), a
//! deterministic attack in the sense of Assumption:deterministic_sync.
//!
//! At load the intervals are checked exactly: aₖ ≥ 0, τₖ ≥ 0, aₖ₊₁ > aₖ + τₖ
//! (subsec:Jamming-Attacks), and Assumption 1 via the budget ([`first_budget_violation`]).
//!
//! [`first_budget_violation`]: super::first_budget_violation
use super::lazy::{IntervalGen, Lazy};
use super::{Attack, AttemptContext, Bucket, BudgetViolation, FrozenAnswers, Step, StepSource};
use crate::exact::Scalar;
use crate::exact::{parse_rational, rational_string};
use num_rational::BigRational;
use num_traits::Signed;
use std::fmt;

/// An explicit interval list that is not a valid attack.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ScheduleError {
    /// A negative start or duration.
    Negative {
        /// The interval, 1-based.
        interval: usize,
    },
    /// aₖ₊₁ ≤ aₖ + τₖ.
    Overlap {
        /// The later interval, 1-based.
        interval: usize,
    },
    /// A CSV line that is not `a,tau`.
    Csv {
        /// The line, 1-based.
        line: usize,
        /// Why.
        message: String,
    },
}

impl fmt::Display for ScheduleError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Negative { interval } => {
                write!(f, "interval {interval} has a negative start or duration")
            }
            Self::Overlap { interval } => write!(
                f,
                "interval {interval} starts before the previous one ends \
                 (subsec:Jamming-Attacks requires a_(k+1) > a_k + tau_k)"
            ),
            Self::Csv { line, message } => write!(f, "line {line}: {message}"),
        }
    }
}

impl std::error::Error for ScheduleError {}

/// Check aₖ ≥ 0, τₖ ≥ 0 and aₖ₊₁ > aₖ + τₖ.
///
/// # Errors
/// [`ScheduleError`] naming the first bad interval (1-based).
pub fn check_intervals(intervals: &[(BigRational, BigRational)]) -> Result<(), ScheduleError> {
    for (k, (a, tau)) in intervals.iter().enumerate() {
        if a.is_negative() || tau.is_negative() {
            return Err(ScheduleError::Negative { interval: k + 1 });
        }
        if k > 0 {
            let (pa, pt) = &intervals[k - 1];
            if *a <= pa + pt {
                return Err(ScheduleError::Overlap { interval: k + 1 });
            }
        }
    }
    Ok(())
}

/// Read `a,tau` lines (a header line `a,tau`, blank lines and `#` comments are skipped).
///
/// # Errors
/// [`ScheduleError::Csv`] naming the line.
pub fn parse_csv(text: &str) -> Result<Vec<(BigRational, BigRational)>, ScheduleError> {
    let mut out = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != 2 {
            return Err(ScheduleError::Csv {
                line: i + 1,
                message: format!("expected two fields 'a,tau', found {}", fields.len()),
            });
        }
        if out.is_empty() && fields[0].eq_ignore_ascii_case("a") {
            continue;
        }
        let num = |s: &str| {
            parse_rational(s).map_err(|e| ScheduleError::Csv {
                line: i + 1,
                message: format!("{} cannot be read: {e}", crate::exact::quote_input(s)),
            })
        };
        out.push((num(fields[0])?, num(fields[1])?));
    }
    Ok(out)
}

/// Render intervals as the CSV [`parse_csv`] reads.
pub fn to_csv(intervals: &[(BigRational, BigRational)]) -> String {
    let mut s = String::from("a,tau\n");
    for (a, t) in intervals {
        s.push_str(&format!("{},{}\n", rational_string(a), rational_string(t)));
    }
    s
}

struct ListGen<S> {
    items: std::vec::IntoIter<(S, S)>,
}

impl<S: Scalar> IntervalGen<S> for ListGen<S> {
    fn next(&mut self, bucket: &super::Bucket<S>) -> Option<(S, S, S)> {
        let (a, e) = self.items.next()?;
        let b_a = bucket.at(&a);
        Some((a, e, b_a))
    }
}

/// The attacker of an explicit schedule.
pub struct Schedule<S: Scalar> {
    lazy: Lazy<S, ListGen<S>>,
}

impl<S: Scalar> Schedule<S> {
    /// From (start, end) pairs in increasing order.
    pub fn new(kappa: S, rho: S, intervals: Vec<(S, S)>) -> Self {
        Self {
            lazy: Lazy::new(
                ListGen {
                    items: intervals.into_iter(),
                },
                kappa,
                rho,
            ),
        }
    }
}

impl<S: Scalar> Attack<S> for Schedule<S> {
    fn given_in_advance(&self) -> bool {
        true
    }
    fn kind(&self) -> &'static str {
        "schedule"
    }
    fn jammed(&mut self, t: &S, _: &AttemptContext<'_, S>) -> bool {
        self.lazy.jammed(t)
    }
    fn budget(&mut self, t: &S) -> S {
        self.lazy.budget(t)
    }
    fn take_violations(&mut self) -> Vec<BudgetViolation<S>> {
        self.lazy.take_violations()
    }
    fn finish(&mut self, until: &S) {
        self.lazy.finish(until)
    }
    fn record(&mut self) {
        self.lazy.record()
    }
    fn intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.lazy.intervals(until, cap)
    }
    fn record_into(&mut self, buffer: Vec<(S, S)>) {
        self.lazy.record_into(buffer)
    }
    fn take_intervals(&mut self, until: &S, cap: usize) -> Vec<(S, S)> {
        self.lazy.take_intervals(until, cap)
    }
    fn frozen_answers(&mut self) -> FrozenAnswers<'_, S> {
        FrozenAnswers::Steps(self)
    }
}

impl<S: Scalar> StepSource<S> for Schedule<S> {
    fn next_steps(&mut self, until: &S, max: usize, out: &mut Vec<Step<S>>) -> bool {
        self.lazy.next_steps(until, max, out)
    }
    fn bucket(&self) -> &Bucket<S> {
        self.lazy.bucket()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn r(p: i64, q: i64) -> BigRational {
        BigRational::new(p.into(), q.into())
    }

    #[test]
    fn the_generator_gives_the_budget_at_each_start() {
        // IntervalGen's contract: b(a) is the bucket's own b(a) when the interval is made (the
        // cursor passes it to Bucket::jam_from instead of computing it again). κ = 1/5, ρ = 4/5.
        let iv = vec![
            (r(0, 1), r(1, 2)),
            (r(11, 20), r(1, 1)),
            (r(21, 20), r(11, 10)),
        ];
        let mut gen = ListGen {
            items: iv.clone().into_iter(),
        };
        let mut bucket = super::super::Bucket::new(r(1, 5), r(4, 5));
        // b(0) = 1/5; b(1/2) = 1/5 − (1/5)(1/2) = 1/10, b(11/20) = 1/10 + (4/5)(1/20) = 7/50;
        // b(1) = 7/50 − (1/5)(9/20) = 1/20, b(21/20) = 1/20 + (4/5)(1/20) = 9/100.
        let expected = [r(1, 5), r(7, 50), r(9, 100)];
        for ((a, e), want) in iv.iter().zip(expected) {
            let (ga, ge, b_a) = gen.next(&bucket).expect("an interval");
            assert_eq!((&ga, &ge), (a, e));
            assert_eq!(b_a, bucket.at(a));
            assert_eq!(b_a, want);
            bucket.jam(a, e);
        }
        assert!(gen.next(&bucket).is_none());
    }

    #[test]
    fn csv_round_trip_and_checks() {
        let iv = vec![(r(0, 1), r(1, 2)), (r(1, 1), r(1, 10))];
        assert_eq!(parse_csv(&to_csv(&iv)).unwrap(), iv);
        assert!(check_intervals(&iv).is_ok());
        assert_eq!(
            check_intervals(&[(r(0, 1), r(1, 1)), (r(1, 1), r(1, 1))]),
            Err(ScheduleError::Overlap { interval: 2 })
        );
        assert!(matches!(
            parse_csv("a,tau\n0,1\n2\n"),
            Err(ScheduleError::Csv { line: 3, .. })
        ));
    }

    #[test]
    fn jammed_on_closed_intervals_and_budget() {
        let mut s = Schedule::<BigRational>::new(
            r(1, 5),
            r(4, 5),
            vec![(r(1, 1), r(2, 1)), (r(3, 1), r(3, 1))],
        );
        let ctx = AttemptContext {
            agent: 0,
            slot: 0,
            pending: &[],
        };
        assert!(!s.jammed(&r(1, 2), &ctx));
        assert!(s.jammed(&r(1, 1), &ctx));
        assert_eq!(s.budget(&r(3, 2)), r(1, 5) - r(1, 10));
        assert!(s.jammed(&r(2, 1), &ctx));
        assert!(s.jammed(&r(3, 1), &ctx));
        assert!(!s.jammed(&r(4, 1), &ctx));
        assert!(s.take_violations().is_empty());
    }
}
