//! Sample summaries for consensus times: mean, standard deviation, quantiles and a
//! Student-t confidence interval for the mean (labelled approximate: t_C is not normal).

use statrs::distribution::{ContinuousCDF, StudentsT};

/// Summary statistics of a sample.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Sample size.
    pub n: usize,
    /// Mean.
    pub mean: f64,
    /// Sample standard deviation (n − 1 in the denominator; 0 for n < 2).
    pub sd: f64,
    /// Minimum, quartiles, maximum.
    pub quantiles: [f64; 5],
    /// Two-sided t-interval for the mean at the given level (approximate).
    pub mean_ci: (f64, f64),
}

impl Summary {
    /// Summarise `xs` (finite values) with a (1 − α) interval for the mean; `None` if empty.
    pub fn of(xs: &[f64], alpha: f64) -> Option<Self> {
        if xs.is_empty() {
            return None;
        }
        let mut v: Vec<f64> = xs.to_vec();
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let mean = v.iter().sum::<f64>() / n as f64;
        let sd = if n > 1 {
            (v.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64).sqrt()
        } else {
            0.0
        };
        let q = |p: f64| -> f64 {
            // linear interpolation between order statistics (type 7)
            let h = (n - 1) as f64 * p;
            let lo = h.floor() as usize;
            let hi = h.ceil() as usize;
            v[lo] + (h - lo as f64) * (v[hi] - v[lo])
        };
        let quantiles = [v[0], q(0.25), q(0.5), q(0.75), v[n - 1]];
        let mean_ci = if n > 1 {
            let t = StudentsT::new(0.0, 1.0, (n - 1) as f64)
                .map(|d| d.inverse_cdf(1.0 - alpha / 2.0))
                .unwrap_or(f64::NAN);
            let half = t * sd / (n as f64).sqrt();
            (mean - half, mean + half)
        } else {
            (mean, mean)
        };
        Some(Self {
            n,
            mean,
            sd,
            quantiles,
            mean_ci,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn by_hand() {
        let s = Summary::of(&[1.0, 2.0, 3.0, 4.0], 0.05).unwrap();
        assert_eq!(s.mean, 2.5);
        assert!((s.sd - (5.0f64 / 3.0).sqrt()).abs() < 1e-15);
        assert_eq!(s.quantiles, [1.0, 1.75, 2.5, 3.25, 4.0]);
        // t_{0.975, 3} = 3.182446305284263
        let half = 3.182446305284263 * s.sd / 2.0;
        assert!((s.mean_ci.1 - 2.5 - half).abs() < 1e-9);
    }
}
